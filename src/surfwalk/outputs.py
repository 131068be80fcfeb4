"""Output files written whole or not at all: a temporary file in the same folder, renamed into place.

Every file surfwalk writes (CSV, PNG, GIF, npz, ``--record``, screenshots, frames) goes through
here, with these promises:

- The new content is written to a hidden temporary file next to the output (``.NAME.XXXXXXXX.tmp``
  with the output's suffix, so writers that pick a format by suffix still work), flushed to disk,
  and renamed over the output name in one step. Until then the previous file is untouched, so
  Ctrl-C, a crash, a full disk or a permission error leave it exactly as it was, and the
  temporary file is removed.
- A symbolic link at the output name is refused, never followed and never replaced: a link in an
  output folder is either somebody's deliberate choice (replacing it silently would lose it) or a
  trap pointing outside the folder (following it would overwrite its target). The error says to
  remove it or choose another name. (The rename itself never follows a link either, so a link
  that appears while writing is replaced, not written through.)
- A directory, a device or a FIFO at the output name (``--record /dev/null`` would have replaced
  the device with a file), a missing folder, no space, no permission: one
  :class:`~surfwalk.errors.OutputError` line naming the output and what is wrong.
- The new file gets the permissions any new file gets (0666 less the umask).

Streams that readers watch while they grow (``--record``) use :class:`AtomicStream`: the lines go
to ``NAME.partial`` and replace ``NAME`` when the stream is closed.
"""

from __future__ import annotations

import contextlib
import errno
import os
import secrets
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from types import TracebackType
from typing import IO

from surfwalk.errors import OutputError

#: Suffix of a stream's file while it is being written (``record.jsonl.partial``).
PARTIAL_SUFFIX = ".partial"

#: Hex digits of randomness in a temporary file's name.
_TOKEN_BYTES = 4

#: Permission bits asked for a new file (the umask then applies, as for any new file).
_NEW_FILE_MODE = 0o666


def _label(path: Path, label: str | None) -> str:
    return f"{label} {path}" if label else str(path)


def _reason(exc: OSError) -> str:
    if exc.errno in (errno.ENOSPC, errno.EDQUOT):
        return "no space left on the device"
    if exc.errno in (errno.EACCES, errno.EPERM, errno.EROFS):
        return "permission denied" if exc.errno != errno.EROFS else "read-only file system"
    return (exc.strerror or str(exc)).lower()


def check_output(path: str | Path, *, label: str | None = None) -> Path:
    """``path`` if a file can be written there; else :class:`OutputError` saying why.

    Cheap and up front, so a command can refuse a bad output name before its work. ``label``
    (e.g. ``"--record"``) starts the message; it names only the path when None.
    """
    if not str(path):
        raise OutputError(f"{label or 'output'}: empty file name")
    p = Path(path)
    what = _label(p, label)
    if p.is_symlink():
        raise OutputError(
            f"{what}: is a symbolic link; surfwalk never writes through one "
            "(remove it or choose another name)"
        )
    if p.is_dir():
        raise OutputError(f"{what}: is a directory")
    if p.exists() and not p.is_file():
        raise OutputError(
            f"{what}: is not a regular file (a device, FIFO or socket); surfwalk replaces only "
            "regular files (choose another name)"
        )
    folder = p.parent
    if not folder.exists():
        raise OutputError(f"{what}: no such directory {folder}")
    if not folder.is_dir():
        raise OutputError(f"{what}: {folder} is not a directory")
    return p


def _new_temporary(p: Path) -> Path:
    """Create an empty, new (never pre-existing) hidden file next to ``p``; its path."""
    while True:
        tmp = p.with_name(f".{p.stem}.{secrets.token_hex(_TOKEN_BYTES)}.tmp{p.suffix}")
        try:
            fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW, _NEW_FILE_MODE)
        except FileExistsError:
            continue
        os.close(fd)
        return tmp


def _flush_to_disk(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY | os.O_NOFOLLOW)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _publish(tmp: Path, p: Path, what: str) -> None:
    """Flush ``tmp`` to disk and rename it over ``p`` (refusing a link or folder that appeared)."""
    _flush_to_disk(tmp)
    if p.is_symlink():
        raise OutputError(f"{what}: became a symbolic link while writing; not replaced")
    if p.is_dir():
        raise OutputError(f"{what}: is a directory")
    os.replace(tmp, p)
    with contextlib.suppress(OSError):  # the rename reaches the disk (where the folder allows it)
        fd = os.open(p.parent, os.O_RDONLY | os.O_DIRECTORY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


@contextmanager
def atomic_path(path: str | Path, *, label: str | None = None) -> Iterator[Path]:
    """Yield a temporary path to write; on success it replaces ``path``.

    ``with atomic_path(out / "trajectory.png") as tmp: fig.savefig(tmp)``. An exception in the
    block (KeyboardInterrupt included) removes the temporary file and leaves ``path`` as it was;
    an OSError becomes one :class:`OutputError` line, anything else propagates unchanged.
    """
    p = check_output(path, label=label)
    what = _label(p, label)
    try:
        tmp = _new_temporary(p)
    except OSError as exc:
        raise OutputError(f"{what}: cannot write: {_reason(exc)}") from None
    try:
        yield tmp
        _publish(tmp, p, what)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise OutputError(
            f"{what}: cannot write: {_reason(exc)} (any previous file is unchanged)"
        ) from None
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def atomic_write(
    path: str | Path, write_fn: Callable[[Path], object], *, label: str | None = None
) -> Path:
    """Call ``write_fn(temporary_path)`` and rename the result over ``path``; return ``path``.

    ``atomic_write(out / "frame.png", image.save)``. Failures as in :func:`atomic_path`.
    """
    with atomic_path(path, label=label) as tmp:
        write_fn(tmp)
    return Path(path)


@contextmanager
def atomic_open(
    path: str | Path,
    mode: str = "w",
    *,
    label: str | None = None,
    encoding: str | None = "utf-8",
    newline: str | None = None,
) -> Iterator[IO[str]]:
    """``open()`` for writing text, atomically: the file replaces ``path`` when the block ends."""
    if mode not in ("w", "x"):
        raise ValueError(f"atomic_open writes text: mode 'w', not {mode!r}")
    with (
        atomic_path(path, label=label) as tmp,
        tmp.open("w", encoding=encoding, newline=newline) as f,
    ):
        yield f


class AtomicStream:
    """A text file written line by line to ``NAME.partial``, readable as it grows.

    :meth:`close` (also on leaving a ``with`` block, whatever ended it: every line written is
    complete) renames it over ``NAME``. If the process is killed, ``NAME`` keeps its previous
    content and ``NAME.partial`` holds what was flushed.
    """

    def __init__(self, path: str | Path, *, label: str | None = None) -> None:
        self.path = check_output(path, label=label)
        self.partial = partial_path(self.path)
        self._what = _label(self.path, label)
        check_output(self.partial, label=label)
        try:
            fd = os.open(
                self.partial,
                os.O_WRONLY | os.O_CREAT | os.O_TRUNC | os.O_NOFOLLOW,
                _NEW_FILE_MODE,
            )
        except OSError as exc:
            raise OutputError(f"{self._what}: cannot write: {_reason(exc)}") from None
        self._file: IO[str] | None = os.fdopen(fd, "w", encoding="utf-8")

    def write_line(self, line: str) -> None:
        """Append ``line`` and a newline, and flush (a reader sees whole lines only)."""
        if self._file is None:
            raise ValueError(f"{self._what}: stream is closed")
        try:
            self._file.write(line + "\n")
            self._file.flush()
        except OSError as exc:
            raise OutputError(
                f"{self._what}: cannot write: {_reason(exc)} (the frames so far are in "
                f"{self.partial})"
            ) from None

    def close(self) -> None:
        """Flush and rename the partial file over the output (safe to call twice)."""
        if self._file is None:
            return
        f, self._file = self._file, None
        try:
            f.close()
            _publish(self.partial, self.path, self._what)
        except OSError as exc:
            raise OutputError(f"{self._what}: cannot write: {_reason(exc)}") from None

    def __enter__(self) -> AtomicStream:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()


def partial_path(path: str | Path) -> Path:
    """Where a stream for ``path`` is written until it is closed (``NAME.partial``)."""
    p = Path(path)
    return p.with_name(p.name + PARTIAL_SUFFIX)
