"""Where a surface certainly has ground: the cells of an XY grid that its walkable triangles cover.

The footprint rule (motion/_kernels.py, ``_footprint``) asks whether there is ground, at any
height, under 8 points around a step's target. On a general mesh each answer is a ground query;
most steps are far from any edge, where the answer is known: inside a cell of this grid that is
marked covered, every point has ground, so the probes there need no query.

Why a marked cell is covered: the set of points with ground is the union of the walkable
triangles seen from above (those with an area seen from above; the ground query is watertight,
so no point on an edge shared by two triangles falls between them). Its boundary lies on the
**boundary edges**: edges not shared by exactly two such triangles lying on opposite sides of
them (the mesh's outer and hole edges, folds, non-manifold edges, edges next to vertical or
excluded triangles). A cell that no boundary edge's box touches is therefore all inside or all
outside the union; it is marked when its centre has ground. Vertices are merged by position
first, so a mesh whose triangles do not share vertex indices is covered the same.
"""

from __future__ import annotations

import math
import weakref
from typing import Any

import numpy as np
from numpy.typing import NDArray

#: At most this many cells (the grid's cell is made larger instead).
MAX_CELLS = 1_000_000
#: The cell size, in median xy edge lengths of the walkable triangles.
CELL_EDGES = 1.0
#: A boundary edge's box is widened by this fraction of the surface's xy extent (plus 1e-9 m),
#: far more than the rounding of a point's cell coordinate.
PAD_FRACTION = 1e-9
#: A triangle whose xy area (doubled) is at most this fraction of its longest xy edge squared
#: counts as vertical (its edges become boundary edges: the safe side).
SLIVER = 1e-12
#: More (cell, edge) pairs than this: no coverage grid (every probe is queried).
MAX_MARKS = 50_000_000

_cache: weakref.WeakKeyDictionary[Any, tuple[NDArray[np.float64], tuple[float, float, float]]]
_cache = weakref.WeakKeyDictionary()


def coverage_of(surface: Any) -> tuple[NDArray[np.float64], tuple[float, float, float]]:
    """(covered, (x0, y0, inv_s)): covered[j, i] = 1.0 where the cell [x0 + i s, x0 + (i+1) s)
    x [y0 + j s, ...) certainly has ground everywhere (s = 1 / inv_s), else 0.0. Cached per
    surface. inv_s = 0: no grid (nothing marked)."""
    hit = _cache.get(surface)
    if hit is None:
        hit = _cache[surface] = _build(surface)
    return hit


def _none() -> tuple[NDArray[np.float64], tuple[float, float, float]]:
    return np.zeros((1, 1)), (0.0, 0.0, 0.0)


def _build(surface: Any) -> tuple[NDArray[np.float64], tuple[float, float, float]]:
    v = np.asarray(surface.vertices, dtype=np.float64)
    f = np.asarray(surface.faces, dtype=np.int64)
    mask = surface.walkable
    if mask is not None:
        f = f[np.asarray(mask, dtype=bool)]
    if f.shape[0] == 0:
        return _none()
    _, vid = np.unique(v, axis=0, return_inverse=True)  # merged by position
    vid = vid.reshape(-1)
    xy = v[:, :2]
    a, b, c = xy[f[:, 0]], xy[f[:, 1]], xy[f[:, 2]]
    area2 = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    lengths = np.stack(
        [np.hypot(*(q - p).T) for p, q in ((a, b), (b, c), (c, a))], axis=1
    )  # (m, 3) xy edge lengths
    real = np.abs(area2) > SLIVER * lengths.max(axis=1) ** 2
    # every face's three edges, directed as the face lists them
    u = vid[f[:, [0, 1, 2]]].reshape(-1)
    w = vid[f[:, [1, 2, 0]]].reshape(-1)
    fu, fw = f[:, [0, 1, 2]].reshape(-1), f[:, [1, 2, 0]].reshape(-1)
    face_real = np.repeat(real, 3)
    lo, hi = np.minimum(u, w), np.maximum(u, w)
    # side: +1 when the face lies left of the edge directed lo -> hi (seen from above)
    side = np.where(u < w, 1, -1) * np.sign(np.repeat(area2, 3)).astype(np.int64)
    key = lo * (int(vid.max()) + 1) + hi
    order = np.argsort(key, kind="stable")
    key_s = key[order]
    first = np.flatnonzero(np.r_[True, key_s[1:] != key_s[:-1]])
    group = np.repeat(np.arange(first.size), np.diff(np.r_[first, key_s.size]))
    n_real = np.bincount(group, weights=face_real[order], minlength=first.size)
    n_all = np.bincount(group, minlength=first.size)
    side_sum = np.bincount(group, weights=(side * face_real)[order], minlength=first.size)
    interior = (n_all == 2) & (n_real == 2) & (side_sum == 0)
    bnd = order[first[~interior]]  # one directed copy of every boundary edge
    p, q = xy[fu[bnd]], xy[fw[bnd]]
    (x0, y0, _), (x1, y1, _) = surface.bounds
    extent = max(x1 - x0, y1 - y0)
    med = float(np.median(lengths[real])) if real.any() else extent
    s = max(CELL_EDGES * med, extent / math.sqrt(MAX_CELLS), 1e-9)
    nx = math.floor((x1 - x0) / s) + 1
    ny = math.floor((y1 - y0) / s) + 1
    inv_s = 1.0 / s
    pad = PAD_FRACTION * extent + 1e-9
    i0 = np.floor((np.minimum(p[:, 0], q[:, 0]) - pad - x0) * inv_s).astype(np.int64)
    i1 = np.floor((np.maximum(p[:, 0], q[:, 0]) + pad - x0) * inv_s).astype(np.int64)
    j0 = np.floor((np.minimum(p[:, 1], q[:, 1]) - pad - y0) * inv_s).astype(np.int64)
    j1 = np.floor((np.maximum(p[:, 1], q[:, 1]) + pad - y0) * inv_s).astype(np.int64)
    i0, i1 = np.clip(i0, 0, nx - 1), np.clip(i1, 0, nx - 1)
    j0, j1 = np.clip(j0, 0, ny - 1), np.clip(j1, 0, ny - 1)
    wi, wj = i1 - i0 + 1, j1 - j0 + 1
    counts = wi * wj
    if int(counts.sum()) > MAX_MARKS:
        return _none()
    touched = np.zeros((ny, nx), dtype=bool)
    e = np.repeat(np.arange(counts.size), counts)
    k = np.arange(e.size) - np.repeat(np.cumsum(counts) - counts, counts)
    touched[j0[e] + k // wi[e], i0[e] + k % wi[e]] = True
    jj, ii = np.nonzero(~touched)
    centres = np.column_stack((x0 + (ii + 0.5) * s, y0 + (jj + 0.5) * s))
    covered = np.zeros((ny, nx))
    if centres.shape[0]:
        _, _, face = surface.ground_batch(centres, None)
        covered[jj[face >= 0], ii[face >= 0]] = 1.0
    return covered, (float(x0), float(y0), inv_s)
