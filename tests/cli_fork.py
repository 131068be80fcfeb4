"""Many command lines through the real CLI, each in its own process, for the price of one import.

``run_cli(cases, env)`` starts one Python (``python cli_fork.py``) that imports surfwalk once and
then forks a child per case: the child changes to the case's folder, points its stdout and stderr
at files, runs ``surfwalk.cli.main(argv)`` as ``python -m surfwalk`` does (an exception nobody
caught prints its traceback, exit 1) and exits with its status. Each case is a separate process
with its own exit status, output and memory, as a user's run is; only the ~1 s of imports is
shared. A child that runs longer than ``timeout_s`` is killed by its own alarm (exit -14).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

#: Modules the runner imports before forking (what most cases would import on their own).
PRELOAD = (
    "surfwalk.cli",
    "surfwalk.headless.session",
    "surfwalk.surface.terrains",
    "surfwalk.motion.script",
    "surfwalk.viewer.lab",
    "surfwalk.viewer.replay",
)


@dataclass(frozen=True)
class Run:
    """What one case did (the fields of ``subprocess.CompletedProcess`` the tests read)."""

    args: tuple[str, ...]
    returncode: int
    stdout: str
    stderr: str


def run_cli(
    cases: Sequence[tuple[Path, Sequence[str]]], env: dict[str, str], timeout_s: int
) -> list[Run]:
    """Run each ``(folder, argv)`` as ``surfwalk *argv`` in ``folder``; the runs in order."""
    request = {"timeout_s": timeout_s, "cases": [[str(d), list(a)] for d, a in cases]}
    done = subprocess.run(
        [sys.executable, __file__],
        input=json.dumps(request),
        env=env,
        capture_output=True,
        text=True,
        timeout=timeout_s * max(len(cases), 1),
        check=True,
    )
    results = json.loads(done.stdout)
    return [Run(tuple(a), *r) for (_, a), r in zip(cases, results, strict=True)]


def _child(folder: str, argv: list[str], out: str, err: str, timeout_s: int) -> None:
    import signal
    import traceback

    import surfwalk.cli

    code = 1
    try:
        os.chdir(folder)
        for fd, name in ((1, out), (2, err)):
            target = os.open(name, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
            os.dup2(target, fd)
            os.close(target)
        signal.alarm(timeout_s)
        code = surfwalk.cli.main(argv)
    except SystemExit as exc:  # argparse's exits
        if isinstance(exc.code, int) or exc.code is None:
            code = exc.code or 0
        else:
            print(exc.code, file=sys.stderr)
    except BaseException:
        traceback.print_exc()
    finally:
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)


def _serve() -> None:
    import importlib
    import tempfile

    request = json.load(sys.stdin)
    for name in PRELOAD:
        importlib.import_module(name)
    results = []
    with tempfile.TemporaryDirectory() as scratch:
        for i, (folder, argv) in enumerate(request["cases"]):
            out, err = (os.path.join(scratch, f"{i}.{kind}") for kind in ("out", "err"))
            sys.stdout.flush()
            sys.stderr.flush()
            pid = os.fork()
            if pid == 0:
                _child(folder, argv, out, err, request["timeout_s"])
            _, status = os.waitpid(pid, 0)
            texts = [Path(p).read_text() if os.path.exists(p) else "" for p in (out, err)]
            results.append([os.waitstatus_to_exitcode(status), *texts])
    json.dump(results, sys.stdout)


if __name__ == "__main__":
    _serve()
