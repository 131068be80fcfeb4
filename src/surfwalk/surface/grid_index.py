"""A uniform XY grid of triangles for vertical-ray ground queries on any triangle mesh.

Each grid cell lists (CSR layout: a start per cell, then the lists) every triangle whose xy
bounding box, padded by a small relative margin, overlaps the cell. A query visits the one cell
holding (x, y), tests each listed triangle with the watertight vertical-ray test (watertight.py)
and keeps the highest hit at or below z_ref (equal heights: the lowest face index). A point on a
cell boundary is safe: the cell coordinate is computed by the same monotone formula at build and
at query time, so a triangle containing the point is listed in whichever cell the point falls
in, and the padding covers the rest.

The cell size is the mean xy extent of the triangles times ``CELL_SIZE_PER_EXTENT`` (a cell then
holds a handful of triangles and a triangle lands in about four cells), limited to at most
``MAX_CELLS_PER_TRIANGLE`` cells per triangle for meshes with a few huge and many tiny triangles.

Storage (about 28 bytes per triangle: 12 for its vertex indices, 4 for face_id, 2 per list
entry (about four), and 8 per cell): the index keeps no copy of the coordinates. A triangle is a row of
three int32 vertex indices into the mesh's own vertex array (shared with the Surface, which
never changes it), and the rows are sorted by the cell of the triangle's centroid, so a cell's
candidates are a few contiguous reads; ``face_id`` maps a row back to the caller's face index.
The cell lists hold 2-byte offsets below a per-cell base row, the cell's largest (4-byte rows
when a cell spans more than 65,535 rows), so that the first candidate is read from the cell
itself. ``mark_single_layers`` (asked for by crowds, not part of the build) marks every cell
none of whose triangles overlaps another seen from above (SINGLE_LAYER, an exact pairwise test):
a query there stops at the first triangle that certainly holds the point in its interior.

The cells are laid over coordinates relative to the centre (cx, cy) of the mesh's xy bounds,
used only where that subtraction is exact for every coordinate in the grid (Sterbenz's lemma:
c / 2 <= x <= 2 c, true of any mesh far from the origin compared with its size), else 0. The
triangle test takes the caller's own coordinates and query point: its edge functions work on
the differences vertex - point, small numbers even at UTM offsets (and equal to those of the
centred coordinates, both subtractions being exact), and the inclusion test is the exact one
(edge functions within their rounding bound of 0 are recomputed exactly), so a point exactly on
the outer boundary, a shared edge or a vertex always hits a triangle that contains it.
Degenerate triangles (zero xy-area, vertical ones included) are left out: they are never ground.

Large batches are grouped by tiles of ``SORT_TILE_CELLS`` x ``SORT_TILE_CELLS`` cells into
contiguous copies first (a counting sort), then answered on all cores and written back to their
places: random points then read the index almost sequentially.

The build is four passes in four kernels (checks and statistics; storage keys and list lengths;
the counting sort and the triangle rows, on all threads; the cell lists), writing straight into
the final arrays: fresh memory is the dearest part of a first build (page faults, about 1-2 ms
per MB on a virtual machine), so there are no intermediate copies, and the biggest array is
written from all threads, which takes its pages about twice as fast.

All work is in numba kernels (surface/_kernels.py), compiled on first use and cached on disk.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from surfwalk.errors import SurfaceError
from surfwalk.surface.heightfield import PARALLEL_MIN_BATCH, Hit, _as_batch, one_thread_unless

CELL_SIZE_PER_EXTENT = 1.0
"""Grid cell size as a multiple of the triangles' mean xy extent ((width + height) / 2)."""

MAX_CELLS_PER_TRIANGLE = 4.0
"""Upper bound on the number of grid cells per (non-degenerate) triangle."""

BOX_PAD_REL = 1e-9
"""Triangle boxes are padded by this times the mesh's xy extent (m/m) before binning."""

INT32_LIMIT = 2**31 - 1
"""The packed cell lists are int32."""

EDGE_ERROR_PER_REACH2 = 2.0**-46
"""Rounding-error bound of an edge function (m^2) per squared reach of the grid (m^2: the largest
relative coordinate of a vertex or a query point in the grid). The edge function of translated
points |a - p| <= 2 M is a difference of two products, each at most 4 M^2 with relative error
<= 3 u (u = 2^-53), and rounds once more: at most about 32 u M^2 = 2^-48 M^2; this is four times
that. An edge function within it of 0 is recomputed exactly."""

SORT_MIN_BATCH = 200_000
"""Batches of at least this many queries are visited tile by tile (better cache use)."""

SORT_MIN_INDEX_BYTES = 8_000_000
"""...and only when the index is bigger than a typical last-level cache (bytes); a smaller one
stays in cache and grouping would only cost time."""

SORT_TILE_CELLS = 8
"""Side of the square tiles of grid cells that large batches are grouped by (cells)."""

NO_GROUND: Hit = (math.nan, math.nan, math.nan, math.nan, -1)


class GridIndex:
    """Ground queries on any triangle mesh through a uniform XY grid.

    Parameters
    ----------
    vertices : (n, 3) float
        Vertex positions (m), finite.
    faces : (m, 3) int
        Vertex indices of each triangle.
    cell_size : float, optional
        Grid cell size (m); chosen from the triangles when omitted.
    face_ids : (m,) int, optional
        The index each face reports (ascending, e.g. the caller's indices of a subset of its
        faces); default 0..m-1.
    share_vertices : bool
        Keep ``vertices`` itself (float64, C-contiguous, never to be changed while the index
        lives: the Surface's own array) instead of a copy.

    Attributes
    ----------
    centre : (2,) float64
        The (cx, cy) the grid's cells are laid out about.
    vertices : (n, 3) float64
        The vertices the triangles index (shared or copied).
    cell_size : float
        The grid's cell size (m); ``shape`` is (ny, nx) cells.
    """

    def __init__(
        self,
        vertices: ArrayLike,
        faces: ArrayLike,
        cell_size: float | None = None,
        face_ids: ArrayLike | None = None,
        share_vertices: bool = False,
    ):
        from surfwalk.surface import _kernels

        v = np.asarray(vertices)
        if not (
            share_vertices
            and v.dtype == np.float64
            and v.flags.c_contiguous
            and v.flags.writeable  # numba types read-only arrays apart: one compile more
        ):
            v = np.array(v, dtype=np.float64, order="C")
        f = np.ascontiguousarray(faces, dtype=np.int64)
        if v.ndim != 2 or v.shape[1] != 3:
            raise SurfaceError(f"GridIndex: vertices must have shape (n, 3), got {v.shape}")
        if f.ndim != 2 or f.shape[1] != 3:
            raise SurfaceError(f"GridIndex: faces must have shape (m, 3), got {f.shape}")
        if cell_size is not None and not (math.isfinite(cell_size) and cell_size > 0.0):
            raise SurfaceError(f"GridIndex: cell_size must be positive, got {cell_size}")
        self._k = _kernels
        self._shared = v is vertices
        self.vertices = v
        # checks, centre and triangle statistics: one pass in one kernel
        status, cx, cy, total, count, xmin, xmax, ymin, ymax = _kernels.grid_prepare(v, f)
        if status == _kernels.BUILD_FACE_RANGE:
            raise SurfaceError("GridIndex: faces point outside the vertex array")
        if status == _kernels.BUILD_NOT_FINITE:
            raise SurfaceError("GridIndex: vertices contain NaN or inf")
        m = int(f.shape[0])
        self.n_faces = m
        self.cx = float(cx)
        self.cy = float(cy)
        self.centre = np.array([self.cx, self.cy])
        params = np.zeros(_kernels.N_PARAMS, dtype=np.float64)
        if count == 0:  # nothing can ever be ground: one empty cell
            self.cell_size = 1.0
            params[:5] = (0.0, 0.0, 1.0, 1, 1)
            pad = 0.0
        else:
            extent = max(xmax - xmin, ymax - ymin)
            pad = BOX_PAD_REL * max(extent, 1.0)
            w = xmax - xmin + 2.0 * pad
            h = ymax - ymin + 2.0 * pad
            if cell_size is None:
                s = CELL_SIZE_PER_EXTENT * total / count
                s = max(s, math.sqrt(w * h / (MAX_CELLS_PER_TRIANGLE * count)))
            else:
                s = float(cell_size)
            self.cell_size = s
            params[:5] = (xmin - pad, ymin - pad, 1.0 / s, max(1, math.ceil(w / s)), 1)
            params[_kernels.P_NY] = max(1, math.ceil(h / s))
        params[_kernels.P_CX] = self.cx
        params[_kernels.P_CY] = self.cy
        reach = max(
            abs(params[_kernels.P_GX0]) + (params[_kernels.P_NX] + 1) / params[_kernels.P_INV_S],
            abs(params[_kernels.P_GY0]) + (params[_kernels.P_NY] + 1) / params[_kernels.P_INV_S],
        )
        params[_kernels.P_BOUND] = EDGE_ERROR_PER_REACH2 * reach * reach
        ny, nx = int(params[_kernels.P_NY]), int(params[_kernels.P_NX])
        self.shape = (ny, nx)
        # count: storage order keys and list lengths; then fill the final arrays directly
        # (no intermediate copies: fresh memory costs page faults, about 1 ms per MB here)
        n_cells = nx * ny + 1  # + the empty 'outside' cell
        keys = np.empty(m, dtype=np.int32)
        key_count = np.zeros(n_cells + 1, dtype=np.int32)
        ref_count = np.zeros(n_cells + 1, dtype=np.int32)
        refs = _kernels.grid_count(v, f, params, pad, keys, key_count, ref_count)
        n_cell_ints = 2 * n_cells + 2
        if refs + n_cell_ints + 4 * m > INT32_LIMIT:
            raise SurfaceError(f"GridIndex: {self.n_faces} triangles need too many grid entries")
        params[_kernels.P_FACE_ID] = n_cell_ints
        params[_kernels.P_CORNERS] = n_cell_ints + m
        params[_kernels.P_IDS] = n_cell_ints + 4 * m
        self._allocate(params, n_cell_ints + 4 * m + (refs + 1) // 2)
        _kernels.grid_sort_pack(f, keys, key_count, self.face_id, self.corners.reshape(-1))
        span = _kernels.grid_lists(v, self.params, pad, ref_count, self.ints, False)
        if span > _kernels.UINT16_SPAN:  # absolute int32 rows (a cell spans too many rows)
            params[_kernels.P_WIDE] = 1.0
            rows = self.ints[n_cell_ints : n_cell_ints + 4 * m]  # face_id and corners
            key_count[:] = 0
            ref_count[:] = 0
            _kernels.grid_count(v, f, params, pad, keys, key_count, ref_count)
            self._allocate(params, n_cell_ints + 4 * m + refs)
            self.ints[n_cell_ints : n_cell_ints + 4 * m] = rows
            _kernels.grid_lists(v, self.params, pad, ref_count, self.ints, True)
        if face_ids is not None:  # ascending: ties (lowest index) still go the same way
            rows = self.face_id
            rows[:] = np.asarray(face_ids, dtype=np.int64)[rows]
        self.n_refs = int(refs)
        self._single_cells: int | None = None
        self.query = self._make_query()

    def mark_single_layers(self) -> int:
        """Mark the cells none of whose triangles overlaps another seen from above (SINGLE_LAYER,
        an exact pairwise test: about 0.2 s per million triangles on this machine's two cores),
        so that a query there stops at the first triangle that certainly holds the point in its
        interior; every answer stays the same. Once per index (later calls return at once);
        returns the number of cells marked. Not part of the build (the build's time is a goal):
        the motion kernel's crowds ask for it, for their hinted queries (grid_ground)."""
        if self._single_cells is None:
            self._single_cells = int(self._k.grid_layers(self.vertices, self.ints, self.params))
        return self._single_cells

    def _allocate(self, params: NDArray[np.float64], n_ints: int) -> None:
        """One float64 buffer [params | ints (n_ints int32)], and its two views.

        The scalar query takes the buffer and the vertices alone: numba's dispatcher spends
        about 50 ns on every array argument of a call, a fifth of a query from Python."""
        k = self._k
        buf = np.empty(k.N_PARAMS + (n_ints + 1) // 2, dtype=np.float64)
        buf[-1:] = 0.0  # the unused half of an odd number of int32 slots
        self._buf = buf
        self.params = buf[: k.N_PARAMS]
        self.params[:] = params
        self.ints = buf[k.N_PARAMS :].view(np.int32)[:n_ints]

    @property
    def nbytes(self) -> int:
        """Bytes held by the index's own arrays (a copy of the vertices included, a shared
        vertex array not)."""
        own = 0 if self._shared else self.vertices.nbytes
        return int(self.ints.nbytes + self.params.nbytes + own)

    def cell_counts(self) -> NDArray[np.int64]:
        """(nx*ny,) number of triangles listed in each grid cell (row-major, x fastest)."""
        cells = self.ints[: int(self.params[self._k.P_FACE_ID])]
        starts: NDArray[np.int64] = cells[0::2].astype(np.int64)
        return np.diff(starts)[:-1]

    @property
    def face_id(self) -> NDArray[np.int32]:
        """Original face index of each row."""
        p = self.params
        return self.ints[int(p[self._k.P_FACE_ID]) : int(p[self._k.P_CORNERS])]

    @property
    def corners(self) -> NDArray[np.int32]:
        """(m, 3) vertex indices of each row's triangle (rows sorted by cell)."""
        p = self.params
        return self.ints[int(p[self._k.P_CORNERS]) : int(p[self._k.P_IDS])].reshape(-1, 3)

    def _make_query(self) -> Callable[..., Hit]:
        """The scalar query as a closure: no attribute lookups, one array argument."""
        kernel = self._k.grid_query
        buf = self._buf
        verts = self.vertices

        def query(x: float, y: float, z_ref: float = math.inf) -> Hit:
            """Ground under (x, y) at or below z_ref: (z, nx, ny, nz, face), NaN/-1 for none."""
            return kernel(buf, verts, x, y, z_ref)

        return query

    def query_batch(
        self, x: ArrayLike, y: ArrayLike, z_ref: ArrayLike, *, parallel: bool | None = None
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.int64]]:
        """Ground under many points.

        Parameters
        ----------
        x, y, z_ref : (N,) float
            Query points and reference heights (z_ref may be +inf).
        parallel : bool, optional
            Force the threaded (True) or the one-thread (False) kernel; by default large
            batches use all cores and very large ones are visited in cell order.

        Returns
        -------
        z : (N,) float64, NaN where there is no ground
        normal : (N, 3) float64, unit, n_z > 0; NaN where there is no ground
        face : (N,) int64, -1 where there is no ground
        """
        k = self._k
        xa, ya, za = _as_batch(x, y, z_ref)
        n = xa.shape[0]
        oz = np.empty(n, dtype=np.float64)
        on = np.empty((n, 3), dtype=np.float64)
        of = np.empty(n, dtype=np.int64)
        args = (self.vertices, self.ints, self.params)
        if parallel is None:
            parallel = n >= PARALLEL_MIN_BATCH
        with one_thread_unless(parallel) as threads:
            if n >= SORT_MIN_BATCH and self.nbytes >= SORT_MIN_INDEX_BYTES:
                # group the points by tile (copies: contiguous reads beat indirect ones 3:1)
                xs, ys, zs = np.empty(n), np.empty(n), np.empty(n)  # numpy asks for huge pages
                idx = np.empty(n, dtype=np.int64)
                k.grid_bucket(self.params, xa, ya, za, SORT_TILE_CELLS, threads, xs, ys, zs, idx)
                k.grid_batch_scatter(*args, xs, ys, zs, idx, oz, on, of)
            else:
                k.grid_batch_parallel(*args, xa, ya, za, oz, on, of)
        return oz, on, of
