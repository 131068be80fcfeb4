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
from pathlib import Path

from surfwalk.errors import SurfaceError
from surfwalk.resources import DEFAULT_MEMORY_FRACTION, GB, available_memory, memory_limit

__all__ = [
    "DEFAULT_MEMORY_FRACTION",
    "GB",
    "HEIGHTMAP_BYTES_PER_PIXEL",
    "available_memory",
    "check_heightmap_size",
    "memory_limit",
]

HEIGHTMAP_BYTES_PER_PIXEL = 200
"""Peak bytes per heightmap pixel of reading it and making a Surface (B): the decoded image,
its float64 copy, the mesh's vertices (24) and faces (48) and their temporaries, the normals
(measured: about 170 B per pixel in ``surfwalk drive``)."""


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
