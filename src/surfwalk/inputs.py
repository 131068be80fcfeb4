"""Text input files read whole, safely: regular files only, their size checked first, UTF-8.

A FIFO, a device (``/dev/zero``) or a directory is refused before any byte is read (opened with
``O_NONBLOCK``, so a FIFO without a writer never blocks), the size is checked against the caller's
limit before reading, and undecodable bytes are one line naming the byte, not a traceback.
"""

from __future__ import annotations

import os
import stat
from collections.abc import Callable
from pathlib import Path

from surfwalk.errors import SurfwalkError, UsageError


def read_text(
    path: str | Path,
    what: str,
    check_size: Callable[[int], None],
    error: type[SurfwalkError] = UsageError,
) -> str:
    """The text of the regular file ``path``; ``error("{what}: ...")`` saying why it cannot be.

    ``check_size(bytes)`` is called before reading and raises to refuse a file that is too big.
    """
    p = Path(path)
    if not str(path):
        raise error(f"{what}: empty file name")
    try:
        # O_NONBLOCK: opening a FIFO returns at once instead of waiting for a writer.
        fd = os.open(p, os.O_RDONLY | os.O_NONBLOCK)
    except OSError as exc:
        raise error(f"{what}: {exc.strerror or exc}") from None
    info = os.fstat(fd)
    if not stat.S_ISREG(info.st_mode):
        os.close(fd)
        raise error(f"{what}: not a regular file (FIFOs, devices and directories are refused)")
    with os.fdopen(fd, "rb") as f:
        check_size(info.st_size)
        try:
            data = f.read(info.st_size + 1)
        except OSError as exc:
            raise error(f"{what}: {exc.strerror or exc}") from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise error(f"{what}: not UTF-8 text ({exc.reason} at byte {exc.start})") from None
