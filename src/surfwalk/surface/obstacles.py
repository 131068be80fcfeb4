"""The obstacle index: the non-walkable triangles of a surface near a point.

Non-walkable faces (``Surface.walkable`` False) are never ground; they block a walker. This index
answers "which of them come within r of this point, and where is their closest point", for
Python callers (:meth:`ObstacleIndex.near`, :meth:`ObstacleIndex.nearest`) and for compiled
ones (``surfwalk.surface._obstacle_kernels.obstacles_near(index.buf, ...)``: the signature is in
that module's docstring, with what numba's cache means for callers in other files).

Layout: like the ground index (grid_index.py), a uniform XY grid whose cells list every triangle
their xy bounding box touches (vertical walls included: they have an xy extent), x and y stored
relative to the centre of the triangles' xy bounds. The cell size is the triangles' mean xy
extent, limited to ``MAX_CELLS_PER_TRIANGLE`` cells per triangle. Triangles of zero area (no
side to block with) are left out; without a walkable mask there are no obstacles at all.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from surfwalk.errors import SurfaceError, UsageError
from surfwalk.surface import _obstacle_kernels as ok

MAX_CELLS_PER_TRIANGLE = 4.0
"""Upper bound on the grid cells per obstacle triangle (cells)."""

BOX_PAD_REL = 1e-9
"""The grid reaches this times its xy extent (m/m) past the triangles on every side."""

INITIAL_CAPACITY = 64
"""Hits the Python ``near`` makes room for before asking again with more (triangles)."""


class ObstacleIndex:
    """Non-walkable triangles in an XY grid, for "what is within r of this point" queries.

    Parameters
    ----------
    vertices : (n, 3) float
        The surface's vertices (m), finite.
    faces : (m, 3) int
        The surface's faces.
    obstacle : (m,) bool
        Which faces are obstacles (the complement of the walkable mask).

    Attributes
    ----------
    buf : (L,) float64
        The whole index in one array: the argument of the compiled queries.
    n_obstacles : int
        Triangles stored (obstacle faces of non-zero area).
    """

    def __init__(self, vertices: ArrayLike, faces: ArrayLike, obstacle: ArrayLike) -> None:
        v = np.asarray(vertices, dtype=np.float64)
        f = np.asarray(faces, dtype=np.int64)
        mask = np.asarray(obstacle, dtype=bool)
        if mask.shape != (len(f),):
            raise SurfaceError(f"ObstacleIndex: obstacle mask must have shape ({len(f)},)")
        corners = v[f[mask]]  # (k, 3, 3)
        ids = np.flatnonzero(mask)
        cross = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
        keep = np.any(cross != 0.0, axis=1)
        corners, ids = corners[keep], ids[keep]
        k = len(ids)
        self.n_obstacles = k
        params = np.zeros(ok.O_PARAMS)
        if k:
            lo = corners[:, :, :2].min(axis=(0, 1))
            hi = corners[:, :, :2].max(axis=(0, 1))
            cx, cy = 0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])
        else:
            lo = hi = np.zeros(2)
            cx = cy = 0.0
        tri = np.empty((k, 9))
        tri[:, 0::3] = corners[:, :, 0] - cx
        tri[:, 1::3] = corners[:, :, 1] - cy
        tri[:, 2::3] = corners[:, :, 2]
        if k:
            x0, y0 = float(tri[:, 0::3].min()), float(tri[:, 1::3].min())
            w = float(tri[:, 0::3].max()) - x0
            h = float(tri[:, 1::3].max()) - y0
            pad = BOX_PAD_REL * max(w, h, 1.0)
            ext = 0.5 * (np.ptp(tri[:, 0::3], axis=1) + np.ptp(tri[:, 1::3], axis=1))
            s = float(ext.mean())
            s = max(s, math.sqrt((w + 2 * pad) * (h + 2 * pad) / (MAX_CELLS_PER_TRIANGLE * k)))
            if not (s > 0.0 and math.isfinite(s)):
                s = 1.0
            nx = max(1, math.ceil((w + 2 * pad) / s))
            ny = max(1, math.ceil((h + 2 * pad) / s))
            params[[ok.O_GX0, ok.O_GY0, ok.O_INV_S]] = (x0 - pad, y0 - pad, 1.0 / s)
        else:
            nx = ny = 1
            pad = 0.0
            params[ok.O_INV_S] = 1.0
        params[[ok.O_NX, ok.O_NY, ok.O_CX, ok.O_CY, ok.O_K, ok.O_PAD]] = (nx, ny, cx, cy, k, pad)
        refs = int(
            ok.obstacle_count_refs(
                tri, params[ok.O_GX0], params[ok.O_GY0], params[ok.O_INV_S], nx, ny
            )
        )
        n_cells = nx * ny + 1
        n_ints = n_cells + k + refs
        params[ok.O_FACE] = n_cells
        params[ok.O_LIST] = n_cells + k
        buf = np.zeros(ok.O_PARAMS + 9 * k + (n_ints + 1) // 2)
        buf[: ok.O_PARAMS] = params
        buf[ok.O_PARAMS : ok.O_PARAMS + 9 * k] = tri.ravel()
        ints = buf[ok.O_PARAMS + 9 * k :].view(np.int32)
        ints[n_cells : n_cells + k] = ids
        ok.obstacle_build(buf)
        buf.setflags(write=False)
        self.buf = buf
        self.shape = (ny, nx)
        self.cell_size = 1.0 / float(params[ok.O_INV_S])

    @property
    def nbytes(self) -> int:
        """Bytes held by the index."""
        return int(self.buf.nbytes)

    def near(
        self, x: float, y: float, z: float, radius: float
    ) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
        """Obstacle triangles within ``radius`` (m) of (x, y, z): (faces (k,), closest points
        (k, 3)), sorted by face index."""
        px, py, pz, r = _point(x, y, z, radius)
        cap = INITIAL_CAPACITY
        while True:
            faces = np.empty(cap, dtype=np.int64)
            points = np.empty((cap, 3))
            n = int(ok.obstacles_near(self.buf, px, py, pz, r, faces, points))
            if n <= cap:
                order = np.argsort(faces[:n], kind="stable")
                return faces[:n][order], points[:n][order]
            cap = n

    def nearest(
        self, x: float, y: float, z: float, radius: float = math.inf
    ) -> tuple[float, NDArray[np.float64], int] | None:
        """(distance, closest point (3,), face) of the nearest obstacle within ``radius`` (m)
        of (x, y, z), or None."""
        px, py, pz, r = _point(x, y, z, radius)
        d, qx, qy, qz, face = ok.obstacle_nearest(self.buf, px, py, pz, r)
        if face < 0:
            return None
        return float(d), np.array([qx, qy, qz]), int(face)


def _point(x: float, y: float, z: float, radius: float) -> tuple[float, float, float, float]:
    try:
        px, py, pz, r = float(x), float(y), float(z), float(radius)
    except (TypeError, ValueError):
        raise UsageError(
            f"obstacles: x, y, z and radius must be numbers, got {(x, y, z, radius)!r}"
        ) from None
    if not (math.isfinite(px) and math.isfinite(py) and math.isfinite(pz)):
        raise UsageError(f"obstacles: the point must be finite, got {(x, y, z)!r}")
    if not r >= 0.0:
        raise UsageError(f"obstacles: radius must be >= 0 (m), got {radius!r}")
    return px, py, pz, r
