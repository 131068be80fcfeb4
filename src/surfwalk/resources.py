"""Memory and disk a run may plan to use, checked before the work starts.

A run estimates what it needs (bytes) and :func:`check_memory` / :func:`check_disk` refuse it up
front with one line that says the need, the limit and how to change either, instead of a
MemoryError (or the kernel's OOM killer) halfway through.

The memory limit is ``MEMORY_USE_FRACTION`` of the memory available now (Linux: ``MemAvailable``
in /proc/meminfo, and the cgroup v2 limit when one is set; elsewhere the free physical pages), or
the number of bytes the user gives (``--memory-limit GB``).
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

from surfwalk.errors import UsageError

#: Share of the available memory one run may plan to use (the rest is the system's and the
#: estimate's margin).
MEMORY_USE_FRACTION = 0.8
#: Bytes per gigabyte, as ``--memory-limit`` counts them (10^9).
BYTES_PER_GB = 1e9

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
            return 0
    return min(candidates)


def memory_limit(limit_gb: float | None = None) -> int:
    """The bytes a run may plan to use: ``limit_gb`` GB if given, else the default share."""
    if limit_gb is not None:
        return int(limit_gb * BYTES_PER_GB)
    return int(MEMORY_USE_FRACTION * available_memory())


def _gb(n: float) -> str:
    return f"{n / BYTES_PER_GB:.3g} GB"


def check_memory(need: float, what: str, lower: str, limit: int | None = None) -> None:
    """Refuse ``need`` bytes above ``limit`` (default :func:`memory_limit`).

    ``what`` names the request (``"--crowd 10000000"``), ``lower`` says how to need less.
    """
    cap = memory_limit() if limit is None else limit
    if need > cap:
        shown = (
            f"{_gb(cap)} ({MEMORY_USE_FRACTION:.0%} of the memory available)"
            if limit is None
            else f"the --memory-limit of {_gb(cap)}"
        )
        raise UsageError(
            f"{what}: needs about {_gb(need)} of memory, more than {shown}; {lower}, "
            "or raise --memory-limit GB"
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
            f"{what}: needs about {_gb(need)} of disk in {folder}, more than the {_gb(free)} "
            f"free; {lower}"
        )
