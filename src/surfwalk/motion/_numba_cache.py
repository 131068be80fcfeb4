"""numba's on-disk cache for the motion kernels, keyed on the sources they are compiled from.

numba's cache checks only the file a kernel is defined in (its modification time and size): a
kernel of motion/_kernels.py that calls (and inlines) the ground queries of surface/_kernels.py
would keep running a stale copy of them after surface/_kernels.py changed. The locator below is
numba's own (``NUMBA_CACHE_DIR`` when set, else the package's ``__pycache__``) with one change: the stamp
that validates the cache is a hash of the *contents* of every file in ``SOURCES`` (the kernel
file and each file it calls into), so an edit to any of them recompiles. It applies only to
functions defined in motion/_kernels.py; every other cached function is located as numba does.

Register it (``register()``) before the kernels are decorated; motion/_kernels.py does so on
import. ``NUMBA_CACHE_LOCATOR_CLASSES`` (numba's own override) still wins when set.
"""

from __future__ import annotations

import hashlib
from pathlib import Path
from typing import Any

from numba.core import caching

_PACKAGE = Path(__file__).resolve().parent.parent
#: The kernel file and every file whose compiled functions it calls.
KERNEL_FILE = _PACKAGE / "motion" / "_kernels.py"
SOURCES: tuple[Path, ...] = (
    KERNEL_FILE,
    _PACKAGE / "surface" / "_kernels.py",
    _PACKAGE / "surface" / "_obstacle_kernels.py",
)


def sources_hash() -> str:
    """SHA-256 over the contents of ``SOURCES`` (in order)."""
    h = hashlib.sha256()
    for path in SOURCES:
        h.update(path.name.encode())
        h.update(path.read_bytes())
    return h.hexdigest()


class _SourcesHashed:
    """What both locators add to numba's: only functions of motion/_kernels.py, stamped with the
    hash of ``SOURCES``."""

    _stamp: str | None = None

    def get_source_stamp(self) -> Any:
        if _SourcesHashed._stamp is None:
            _SourcesHashed._stamp = sources_hash()
        return _SourcesHashed._stamp

    @classmethod
    def from_function(cls, py_func: Any, py_file: str) -> Any:
        if Path(py_file).resolve() != KERNEL_FILE:
            return None
        return super().from_function(py_func, py_file)  # type: ignore[misc]


class SourcesHashLocator(_SourcesHashed, caching.InTreeCacheLocator):
    """numba's in-tree locator (``__pycache__``), validated by the hash of ``SOURCES``."""


class SourcesHashUserLocator(_SourcesHashed, caching.UserProvidedCacheLocator):
    """numba's ``NUMBA_CACHE_DIR`` locator, validated by the hash of ``SOURCES``."""


def register() -> None:
    """Put the locators first in numba's list, NUMBA_CACHE_DIR's first, as numba does
    (idempotent)."""
    classes = caching.CacheImpl._locator_classes
    for cls in (SourcesHashLocator, SourcesHashUserLocator):
        if cls not in classes:
            classes.insert(0, cls)
