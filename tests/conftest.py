"""Fixtures shared by the top-level tests."""

from __future__ import annotations

import os
import subprocess
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest

#: Size of the file system ``tiny_disk`` mounts: a few rows of CSV fit, a drive's output does not.
TINY_DISK = "64k"


@pytest.fixture
def tiny_disk() -> Iterator[Callable[[Path], Path]]:
    """``tiny_disk(folder)`` mounts a real 64 KiB file system (tmpfs) on ``folder`` (created if
    needed) for the test and unmounts it after. Mounting needs root, as CI runs the tests."""
    if os.geteuid() != 0:
        pytest.skip("mounting a tmpfs needs root (CI runs the tests as root)")
    mounted: list[Path] = []

    def mount(folder: Path) -> Path:
        folder.mkdir(parents=True, exist_ok=True)
        subprocess.run(
            ["mount", "-t", "tmpfs", "-o", f"size={TINY_DISK}", "tmpfs", str(folder)], check=True
        )
        mounted.append(folder)
        return folder

    try:
        yield mount
    finally:
        for folder in reversed(mounted):
            subprocess.run(["umount", str(folder)], check=True)
