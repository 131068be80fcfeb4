"""Small helpers of the file readers: checking a path, one-line error text."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from surfwalk.errors import SurfaceError


def one_line(exc: BaseException) -> str:
    """An exception as one short line (trimesh and numpy messages can span lines)."""
    text = str(exc).strip().splitlines()
    first = text[0] if text else ""
    return f"{type(exc).__name__}: {first}" if first else type(exc).__name__


def check_file(path: Path, suffixes: Sequence[str]) -> str:
    """The lower-case suffix of an existing regular file, or a SurfaceError."""
    suffix = path.suffix.lower()
    if suffix not in suffixes:
        known = " ".join(suffixes)
        shown = suffix or "(none)"
        raise SurfaceError(f"{path}: unknown file format {shown!r} (known: {known})")
    if not path.exists():
        raise SurfaceError(f"{path}: no such file")
    if not path.is_file():
        raise SurfaceError(f"{path}: not a file")
    return suffix
