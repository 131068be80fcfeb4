"""The `surfwalk` command: view (the default), drive, info.

Each subcommand lives in ``surfwalk.commands.<name>`` with ``register(subparsers)``, which adds its
parser and sets ``func`` to a ``run(args) -> int``. Errors meant for the user (SurfwalkError) print
as one line and exit 2; nothing else is caught, so a real bug still shows its traceback.
"""

from __future__ import annotations

import argparse
import sys
import warnings
from collections.abc import Sequence
from typing import NoReturn

from surfwalk.commands import drive, info, view
from surfwalk.errors import SurfwalkError

#: Exit status for a user error (bad file, bad argument, no display): argparse uses the same.
EXIT_USAGE = 2


class _OneLineParser(argparse.ArgumentParser):
    """An argument error is one line on stderr (no usage block above it), then exit 2."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _OneLineParser(
        prog="surfwalk",
        description="Smooth, ground-hugging locomotion over any triangle surface. "
        "With no subcommand, opens the viewer on the built-in 'hills' terrain.",
    )
    sub = parser.add_subparsers(dest="command", metavar="{view,drive,info}")
    view.register(sub)
    drive.register(sub)
    info.register(sub)
    return parser


def _one_line_warning(
    message: Warning | str,
    category: type[Warning],
    filename: str,
    lineno: int,
    line: str | None = None,
) -> str:
    return f"surfwalk: warning: {message}\n"


def main(argv: Sequence[str] | None = None) -> int:
    warnings.formatwarning = _one_line_warning
    args_list = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser()
    if not args_list or args_list[0] not in {"view", "drive", "info", "-h", "--help"}:
        args_list = ["view", *args_list]
    args = parser.parse_args(args_list)
    try:
        return int(args.func(args))
    except SurfwalkError as exc:
        print(f"surfwalk {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print(f"surfwalk {args.command}: interrupted", file=sys.stderr)
        return 130
