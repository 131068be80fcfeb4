"""Regular-grid heightfields: their triangulation and an O(1) ground query.

Conventions (docs/ARCHITECTURE.md, "Heightfield convention"): ``z[row, col]`` with R rows and
C columns; columns run along +x (east), rows along -y (row 0 is the north edge). ``(x0, y0)`` is
the south-west corner, so vertex ``v = row * C + col`` is at ``x = x0 + col * dx``,
``y = y0 + (R - 1 - row) * dy``. Cell ``(r, c)`` has corners NW = r*C+c, NE = r*C+c+1,
SW = (r+1)*C+c, SE = (r+1)*C+c+1 and is split along its SW-NE diagonal into face
``2*(r*(C-1)+c)`` = (SW, SE, NE) (below the diagonal) and face ``2*(r*(C-1)+c)+1`` =
(SW, NE, NW) (above it), both counter-clockwise seen from above.

The query needs no search: the cell follows from ``(x - x0) / dx`` and ``(y - y0) / dy``, and the
diagonal decides the triangle. That division can round a point onto the wrong side of a cell
edge by an ulp, so the cell is then corrected with exact comparisons against the vertex
coordinates (computed exactly as the mesh computes them): the chosen cell always contains the
point, and a point on the outer boundary is inside. On a shared edge or vertex the query picks
the incident face with the lowest index, as the brute-force reference does for equal heights
(up to the rounding of the diagonal test, which only matters on the diagonal itself, where both
triangles give the same height).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from surfwalk.errors import UsageError

Hit = tuple[float, float, float, float, int]
"""(z, nx, ny, nz, face); z is NaN and face -1 where there is no ground."""

NO_GROUND: Hit = (math.nan, math.nan, math.nan, math.nan, -1)

PARALLEL_MIN_BATCH = 20_000
"""Batches with at least this many queries run on all cores (smaller ones: threading costs more)."""


@contextmanager
def one_thread_unless(parallel: bool) -> Iterator[int]:
    """Run the numba parallel kernels inside on all cores, or on one thread; yields the count.

    One-thread batches use the same prange kernels as parallel ones: numba compiles a prange
    loop better than the equivalent plain loop (measured 2-3x faster on one thread), so there
    is no separate serial kernel."""
    import numba

    before = numba.get_num_threads()
    if not parallel:
        numba.set_num_threads(1)
    try:
        yield numba.get_num_threads()
    finally:
        numba.set_num_threads(before)


UNIT_FAST_MIN = 1e-290
UNIT_FAST_MAX = 1e290
"""unit_vector uses a squared length between these as it is; outside, the vector is first divided
by its largest component (no underflow to 0, no overflow to inf: never a NaN normal)."""


def unit_vector(x: float, y: float, z: float) -> tuple[float, float, float]:
    """_kernels.unit_vector in plain Python, operation for operation."""
    l2 = x * x + y * y + z * z
    if not (UNIT_FAST_MIN < l2 < UNIT_FAST_MAX):
        m = max(abs(x), abs(y), abs(z))
        x /= m
        y /= m
        z /= m
        l2 = x * x + y * y + z * z
    inv = 1.0 / math.sqrt(l2)
    return x * inv, y * inv, z * inv


def _check_grid(z: NDArray[Any], dx: float, dy: float, x0: float, y0: float) -> None:
    if z.ndim != 2 or z.shape[0] < 2 or z.shape[1] < 2:
        raise UsageError(f"heightfield: z must be a 2-D array of at least 2x2, got shape {z.shape}")
    for name, value in (("dx", dx), ("dy", dy)):
        if not (math.isfinite(value) and value > 0.0):
            raise UsageError(f"heightfield: {name} must be a positive finite number, got {value}")
    for name, value in (("x0", x0), ("y0", y0)):
        if not math.isfinite(value):
            raise UsageError(f"heightfield: {name} must be finite, got {value}")


def heightfield_mesh(
    z: ArrayLike, dx: float, dy: float, x0: float, y0: float, z_scale: float = 1.0
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Triangulate a heightmap by the heightfield convention.

    Parameters
    ----------
    z : (R, C) float
        Heights, row 0 at the north (max y) edge.
    dx, dy : float
        Cell size along x and y (m), positive.
    x0, y0 : float
        South-west corner (m).
    z_scale : float
        Vertical scale applied to z.

    Returns
    -------
    vertices : (R*C, 3) float64
    faces : (2*(R-1)*(C-1), 3) int64
    """
    zz = np.asarray(z, dtype=np.float64)
    dx, dy, x0, y0 = float(dx), float(dy), float(x0), float(y0)
    _check_grid(zz, dx, dy, x0, y0)
    rows, cols = zz.shape
    xs = x0 + np.arange(cols, dtype=np.float64) * dx
    ys = y0 + np.arange(rows - 1, -1, -1, dtype=np.float64) * dy
    vertices = np.empty((rows * cols, 3), dtype=np.float64)
    vertices[:, 0] = np.tile(xs, rows)
    vertices[:, 1] = np.repeat(ys, cols)
    vertices[:, 2] = (zz * float(z_scale)).ravel()
    # corners of every cell, cell (r, c) at position r*(C-1)+c
    nw = (np.arange(rows - 1, dtype=np.int64)[:, None] * cols + np.arange(cols - 1)).ravel()
    ne = nw + 1
    sw = nw + cols
    se = sw + 1
    faces = np.empty((2 * nw.size, 3), dtype=np.int64)
    faces[0::2, 0], faces[0::2, 1], faces[0::2, 2] = sw, se, ne
    faces[1::2, 0], faces[1::2, 1], faces[1::2, 2] = sw, ne, nw
    return vertices, faces


class HeightfieldIndex:
    """O(1) ground queries on a regular heightfield (no search).

    Parameters
    ----------
    z_world : (R, C) float
        Heights in metres (already scaled), row 0 at the north edge.
    dx, dy, x0, y0 : float
        Cell size and south-west corner, as for :func:`heightfield_mesh`.

    The face index of a hit is the face index of :func:`heightfield_mesh` on the same grid.
    ``query`` calls a numba kernel with two array arguments (about 0.6 µs from Python);
    ``query_python`` is the same arithmetic in plain Python (about 1.2 µs, no compiled code);
    ``query_batch`` runs a numba kernel, on all cores for large batches.
    """

    def __init__(self, z_world: ArrayLike, dx: float, dy: float, x0: float, y0: float) -> None:
        z = np.ascontiguousarray(z_world, dtype=np.float64)
        dx, dy, x0, y0 = float(dx), float(dy), float(x0), float(y0)
        _check_grid(z, dx, dy, x0, y0)
        self.z = z
        self.rows, self.cols = z.shape
        self.dx, self.dy, self.x0, self.y0 = dx, dy, x0, y0
        # the mesh's outer boundary, computed exactly as heightfield_mesh computes vertices
        self.x_max = x0 + float(self.cols - 1) * dx
        self.y_max = y0 + float(self.rows - 1) * dy
        self._zflat = z.reshape(-1).data  # memoryview: fast scalar reads from Python, no copy
        self._grid = np.array([dx, dy, x0, y0], dtype=np.float64)
        self.query = self._make_query()

    def _make_query(self) -> Callable[..., Hit]:
        """The compiled scalar query as a closure (the kernel compiles on the first call)."""
        z, grid = self.z, self._grid
        kernel: Callable[..., Hit] | None = None

        def query(x: float, y: float, z_ref: float = math.inf) -> Hit:
            """Ground under (x, y) at or below z_ref: (z, nx, ny, nz, face), NaN/-1 for none."""
            nonlocal kernel
            if kernel is None:
                from surfwalk.surface import _kernels

                kernel = _kernels.hf_query
            return kernel(z, grid, float(x), float(y), float(z_ref))  # no int compiles

        return query

    @property
    def n_faces(self) -> int:
        """Number of triangles of the equivalent mesh."""
        return 2 * (self.rows - 1) * (self.cols - 1)

    def query_python(self, x: float, y: float, z_ref: float = math.inf) -> Hit:
        """``query`` in plain Python: the same arithmetic, operation for operation."""
        x0 = self.x0
        y0 = self.y0
        if not (x0 <= x <= self.x_max and y0 <= y <= self.y_max):
            return NO_GROUND
        dx = self.dx
        dy = self.dy
        cols = self.cols
        # column: ceil(u) - 1 puts a point on a vertical cell edge into the left cell
        # (the lower face index); row from the bottom: floor(v) puts a point on a
        # horizontal edge into the upper cell (lower index too).
        c = math.ceil((x - x0) / dx) - 1
        if c < 0:
            c = 0
        elif c > cols - 2:
            c = cols - 2
        j = int((y - y0) / dy)  # y >= y0, so int() is floor()
        if j > self.rows - 2:
            j = self.rows - 2
        # exact correction: the cell [xl, xr] x [yb, yt] (the mesh's own vertex coordinates,
        # whose spacing differs from dx by rounding) must contain the point
        xl = x0 + c * dx
        if x <= xl and c > 0:
            c -= 1
            xl = x0 + c * dx
        xr = x0 + (c + 1) * dx
        if x > xr:
            c += 1
            xl = xr
            xr = x0 + (c + 1) * dx
        yb = y0 + j * dy
        if y < yb:
            j -= 1
            yb = y0 + j * dy
        yt = y0 + (j + 1) * dy
        if y >= yt and j < self.rows - 2:
            j += 1
            yb = yt
            yt = y0 + (j + 1) * dy
        wx = xr - xl
        wy = yt - yb
        fu = (x - xl) / wx
        fv = (y - yb) / wy
        r = self.rows - 2 - j
        nw = r * cols + c
        zf = self._zflat
        z_sw = zf[nw + cols]
        z_ne = zf[nw + 1]
        face = 2 * (r * (cols - 1) + c)
        if fu >= fv:  # (SW, SE, NE)
            z_se = zf[nw + cols + 1]
            gx = z_se - z_sw
            gy = z_ne - z_se
            z = z_sw + fu * gx + fv * gy
        else:  # (SW, NE, NW)
            z_nw = zf[nw]
            gx = z_ne - z_nw
            gy = z_nw - z_sw
            z = z_sw + fv * gy + fu * gx
            face += 1
        if not z <= z_ref:
            return NO_GROUND
        # normal of the plane z = gx/wx * x + gy/wy * y, scaled by wx*wy
        return (z, *unit_vector(-gx * wy, -gy * wx, wx * wy), face)

    def query_batch(
        self, x: ArrayLike, y: ArrayLike, z_ref: ArrayLike, *, parallel: bool | None = None
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.int64]]:
        """Ground under many points.

        Parameters
        ----------
        x, y, z_ref : (N,) float
            Query points and reference heights (z_ref may be +inf).
        parallel : bool, optional
            All cores (True) or one thread (False); by default all cores from
            PARALLEL_MIN_BATCH queries on.

        Returns
        -------
        z : (N,) float64, NaN where there is no ground
        normal : (N, 3) float64, unit, n_z > 0; NaN where there is no ground
        face : (N,) int64, -1 where there is no ground
        """
        from surfwalk.surface import _kernels

        xa, ya, za = _as_batch(x, y, z_ref)
        n = xa.shape[0]
        z_out = np.empty(n, dtype=np.float64)
        normal = np.empty((n, 3), dtype=np.float64)
        face = np.empty(n, dtype=np.int64)
        if parallel is None:
            parallel = n >= PARALLEL_MIN_BATCH
        with one_thread_unless(parallel):
            _kernels.hf_batch(
                self.z, self.dx, self.dy, self.x0, self.y0, xa, ya, za, z_out, normal, face
            )
        return z_out, normal, face


def _as_batch(
    x: ArrayLike, y: ArrayLike, z_ref: ArrayLike
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Contiguous float64 copies (or views) of the batch inputs, z_ref broadcast to x's shape."""
    xa = np.ascontiguousarray(x, dtype=np.float64).reshape(-1)
    ya = np.ascontiguousarray(y, dtype=np.float64).reshape(-1)
    if xa.shape != ya.shape:
        raise UsageError(f"query_batch: x and y differ in length ({xa.size} vs {ya.size})")
    za = np.ascontiguousarray(np.broadcast_to(np.asarray(z_ref, dtype=np.float64), xa.shape))
    return xa, ya, za
