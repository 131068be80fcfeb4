"""Memory limits for what a file asks for: a heightmap's size is checked from its header.

A 15 KB PNG can declare 4000 x 4000 pixels and a 3 MB ``.npz`` a 3 GB array. Before any pixel is
decoded, the heightmap's rows and columns (from the PNG header, the ``.npy`` header, or the
header of the ``.npz`` member) give the memory the surface will need,
``HEIGHTMAP_BYTES_PER_PIXEL`` per pixel, and a heightmap that needs more than the limit is
refused with a one-line error that says the limit and how to raise it. The default limit is
``DEFAULT_MEMORY_FRACTION`` of the memory available now (Linux: ``MemAvailable``); the
``max_memory`` argument (bytes; ``--max-memory GB`` on the command line) replaces it.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

from surfwalk.errors import SurfaceError

HEIGHTMAP_BYTES_PER_PIXEL = 200
"""Peak bytes per heightmap pixel of reading it and making a Surface (B): the decoded image,
its float64 copy, the mesh's vertices (24) and faces (48) and their temporaries, the normals
(measured: about 170 B per pixel in ``surfwalk drive``)."""

DEFAULT_MEMORY_FRACTION = 0.5
"""Share of the available memory a heightmap may take by default."""

FALLBACK_AVAILABLE_BYTES = 2 * 1024**3
"""Assumed available memory when the system does not say (B)."""

GB = 1e9


def available_memory() -> int:
    """Bytes of memory available now (MemAvailable on Linux, else physical pages free)."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    try:
        return int(os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):
        return FALLBACK_AVAILABLE_BYTES


def memory_limit(max_memory: float | None) -> tuple[float, str]:
    """(limit in bytes, where it comes from) for a ``max_memory`` argument (None: default)."""
    if max_memory is None:
        return DEFAULT_MEMORY_FRACTION * available_memory(), (
            f"{DEFAULT_MEMORY_FRACTION:.0%} of the memory available now"
        )
    return float(max_memory), "the --max-memory limit"


def check_heightmap_size(path: Path, shape: tuple[int, ...], max_memory: float | None) -> None:
    """Refuse a heightmap of this shape when it would need more memory than the limit."""
    pixels = math.prod(int(n) for n in shape) if shape else 1
    need = HEIGHTMAP_BYTES_PER_PIXEL * pixels
    limit, source = memory_limit(max_memory)
    if need > limit:
        size = " x ".join(str(int(n)) for n in shape)
        raise SurfaceError(
            f"{path}: a {size} heightmap needs about {need / GB:.1f} GB, more than "
            f"{limit / GB:.1f} GB ({source}); raise the limit with --max-memory GB "
            "(max_memory= in Python)"
        )
