"""Memory and disk a run may plan to use, checked before the work starts.

A run estimates what it needs (bytes) and :func:`check_memory` / :func:`check_disk` refuse it up
front with one line that says the need, the limit and how to change either, instead of a
MemoryError (or the kernel's OOM killer) halfway through. Heightmaps (``surface.limits``) and
crowds (``headless.crowd``) use the same limit: ``DEFAULT_MEMORY_FRACTION`` of the memory
available now (Linux: ``MemAvailable`` in /proc/meminfo, and the cgroup v2 limit when one is set;
elsewhere the free physical pages), or ``max_memory`` bytes (``--max-memory GB``).
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

from surfwalk.errors import UsageError

DEFAULT_MEMORY_FRACTION = 0.5
"""Share of the available memory one run may plan to use by default."""

FALLBACK_AVAILABLE_BYTES = 2 * 1024**3
"""Assumed available memory when the system does not say (B)."""

GB = 1e9
"""Bytes per gigabyte, as ``--max-memory`` counts them."""

_MEMINFO = Path("/proc/meminfo")
_CGROUP = Path("/sys/fs/cgroup")


def available_memory() -> int:
    """Bytes of memory available to this process now (see the module)."""
    candidates: list[int] = []
    try:
        for line in _MEMINFO.read_text().splitlines():
            if line.startswith("MemAvailable:"):
                candidates.append(int(line.split()[1]) * 1024)
    except (OSError, ValueError, IndexError):
        pass
    try:
        limit = (_CGROUP / "memory.max").read_text().strip()
        if limit != "max":
            used = int((_CGROUP / "memory.current").read_text().strip())
            candidates.append(max(int(limit) - used, 0))
    except (OSError, ValueError):
        pass
    if not candidates:
        try:
            candidates.append(os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
        except (ValueError, OSError, AttributeError):
            return FALLBACK_AVAILABLE_BYTES
    return min(candidates)


def memory_limit(max_memory: float | None) -> tuple[float, str]:
    """(limit in bytes, where it comes from) for a ``max_memory`` argument (None: default)."""
    if max_memory is None:
        return DEFAULT_MEMORY_FRACTION * available_memory(), (
            f"{DEFAULT_MEMORY_FRACTION:.0%} of the memory available now"
        )
    return float(max_memory), "the --max-memory limit"


def check_memory(need: float, what: str, lower: str, max_memory: float | None = None) -> None:
    """Refuse ``need`` bytes above :func:`memory_limit` (``max_memory`` bytes, or the default).

    ``what`` names the request (``"--crowd 10000000"``), ``lower`` says how to need less.
    """
    limit, source = memory_limit(max_memory)
    if need > limit:
        raise UsageError(
            f"{what}: needs about {need / GB:.3g} GB of memory, more than {limit / GB:.3g} GB "
            f"({source}); {lower}, or raise the limit with --max-memory GB"
        )


def check_disk(need: float, folder: Path, what: str, lower: str) -> None:
    """Refuse writing ``need`` bytes into ``folder`` (its nearest existing ancestor) when the
    file system has less free."""
    existing = folder
    while not existing.exists() and existing != existing.parent:
        existing = existing.parent
    free = shutil.disk_usage(existing).free
    if need > free:
        raise UsageError(
            f"{what}: needs about {need / GB:.3g} GB of disk in {folder}, more than the "
            f"{free / GB:.3g} GB free; {lower}"
        )
