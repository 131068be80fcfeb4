"""The output directory of a headless run: checked before any work, created just before writing."""

from __future__ import annotations

import tempfile
from pathlib import Path

from surfwalk.errors import UsageError


def check_out_dir(path: str | Path, what: str = "--out") -> Path:
    """``path`` must be a directory or creatable as one (checked without creating anything)."""
    if not str(path):
        raise UsageError(f"{what}: empty folder name (give a folder, e.g. {what} .)")
    out = Path(path)
    if out.exists() and not out.is_dir():
        raise UsageError(f"{what} {path}: exists and is not a directory")
    parent = out
    while not parent.exists() and parent != parent.parent:
        parent = parent.parent
    if parent.exists() and not parent.is_dir():
        raise UsageError(f"{what} {path}: cannot create it, {parent} is not a directory")
    return out


def prepare_out_dir(path: str | Path, what: str = "--out") -> Path:
    """Create ``path`` (with parents) and check that a file can be written in it."""
    out = check_out_dir(path, what)
    try:
        out.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=out):
            pass
    except OSError as exc:
        raise UsageError(f"{what} {path}: cannot write there: {exc.strerror or exc}") from None
    return out
