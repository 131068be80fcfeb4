"""GPU terrain: the surface split into chunks, frustum culling, and level of detail.

Software OpenGL (llvmpipe) runs the vertex stage on one thread, so the lever is fewer vertices.

- **Heightfields** (vertices in the grid order of ``docs/ARCHITECTURE.md``, faces of its SW–NE
  triangulation) are split into ``CHUNK_CELLS`` x ``CHUNK_CELLS`` chunks. Each chunk has index
  ranges at the strides ``LOD_STRIDES`` (the grid subsampled every s-th row and column, the same
  SW–NE split), all into one shared vertex buffer. Stride 1 is exactly the surface's triangles.
  The stride of a chunk is chosen per frame by its geometric error seen from the eye (geomipmapping,
  de Boer 2000): the largest stride whose maximum vertical error, projected to the screen, stays
  under ``LOD_MAX_ERROR_PX`` pixels. The chunk under the walker, and any neighbour within
  ``full_detail_m`` of it, are always at stride 1, so the sphere stands visually on the very
  triangles the ground query used. Cracks between chunks at different strides are hidden by
  skirts: a strip hanging down from an inner chunk edge (deeper than the largest edge error),
  drawn only where the chunks on the two sides of the edge differ in stride.
- **Other meshes** (Roaming Ralph's scene) are binned by triangle centroid into an XY grid of
  chunks of about ``MESH_TRIANGLES_PER_CHUNK`` triangles, drawn at full detail.

Every chunk is frustum culled by its bounding box. Positions are float32 relative to the terrain's
centre (``TerrainChunks.centre``, float64 world) so large world coordinates keep their precision.
The chunking and selection are numpy only; ``GpuTerrain`` holds the GL buffers.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

if TYPE_CHECKING:
    import moderngl

#: Heightfield chunk size in grid cells per side (a multiple of the largest LOD stride), at most.
CHUNK_CELLS = 32
#: Grid strides of the detail levels, finest first (each divides CHUNK_CELLS).
LOD_STRIDES = (1, 2, 4, 8)
#: A chunk drawn coarser may be off by at most this many pixels on screen (vertical error).
LOD_MAX_ERROR_PX = 2.0
#: Skirts hang this many times the largest edge error below a chunk edge (margin for safety).
SKIRT_DEPTH_FACTOR = 1.5
#: Smallest skirt depth, as a fraction of a grid cell (a flat terrain still gets a skirt).
SKIRT_MIN_CELLS = 0.05
#: Non-heightfield meshes: aim for about this many triangles per chunk ...
MESH_TRIANGLES_PER_CHUNK = 1024
#: ... with at most this many chunks along x and along y.
MESH_MAX_CHUNKS_PER_AXIS = 32
#: Relative tolerance when recognising a regular grid in the vertex positions.
GRID_RTOL = 1e-9
#: Floats per terrain vertex: position 3, normal 3, skirt drop 1.
TERRAIN_VERTEX_FLOATS = 7
#: Small grids get smaller chunks, so that at least this many fit along the shorter side (the
#: walker's 3 x 3 full-detail chunks should not cover the whole terrain).
MIN_CHUNKS_PER_SIDE = 6


@dataclass
class TerrainChunks:
    """The terrain ready for the GPU (numpy arrays; no GL).

    vertices: (n, 7) float32 rows (local position 3, unit normal 3, drop 1): a skirt vertex is
    drawn ``drop`` metres below its position (which is the surface vertex it hangs from, so it is
    coloured like it); indices: (i,) uint32 into vertices; centre: (3,) float64, world = local +
    centre; lo, hi: (k, 3) float64 local bounding box of each chunk (skirts included); first, count:
    (L, k) int64, the index range of chunk j's triangles at level l (level-major, so neighbouring
    chunks at one level are contiguous); skirt_first, skirt_count: (L, k, 4) int64, the index range
    of chunk j's skirt on its north, south, west, east edge at level l (count 0: no skirt);
    neighbour: (k, 4) int64 the chunk across each of those edges, -1 for none; error: (L, k)
    float64 largest vertical error (m) of chunk j drawn at level l (0 at level 0); chunk_rc: (k, 2)
    int64 chunk row/column in the chunk grid (heightfields) or XY bin (meshes); grid: (rows, cols)
    of the heightfield vertex grid, or None for a mesh; cell: (dx, dy) grid cell (m), or None.
    """

    vertices: NDArray[np.float32]
    indices: NDArray[np.uint32]
    centre: NDArray[np.float64]
    lo: NDArray[np.float64]
    hi: NDArray[np.float64]
    first: NDArray[np.int64]
    count: NDArray[np.int64]
    skirt_first: NDArray[np.int64]
    skirt_count: NDArray[np.int64]
    neighbour: NDArray[np.int64]
    error: NDArray[np.float64]
    chunk_rc: NDArray[np.int64]
    grid: tuple[int, int] | None
    cell: tuple[float, float] | None
    triangles: int  #: triangles of the surface itself (stride 1, no skirts)

    @property
    def levels(self) -> int:
        """Number of detail levels (1 for a mesh)."""
        return int(self.first.shape[0])

    @property
    def chunks(self) -> int:
        """Number of chunks."""
        return int(self.first.shape[1])


def heightfield_faces(rows: int, cols: int) -> NDArray[np.int64]:
    """The faces of the ARCHITECTURE.md grid triangulation: (2·(rows-1)·(cols-1), 3)."""
    r, c = np.meshgrid(np.arange(rows - 1), np.arange(cols - 1), indexing="ij")
    nw = r * cols + c
    sw = nw + cols
    f = np.stack([np.stack([sw, sw + 1, nw + 1], -1), np.stack([sw, nw + 1, nw], -1)], axis=2)
    return f.reshape(-1, 3)


def grid_shape(vertices: ArrayLike, faces: ArrayLike) -> tuple[int, int] | None:
    """(rows, cols) when vertices and faces are a heightfield in the ARCHITECTURE.md grid
    convention (any face order, any winding), else None."""
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces)
    n = len(v)
    if n < 4:
        return None
    same_y = np.flatnonzero(v[:, 1] != v[0, 1])
    cols = int(same_y[0]) if len(same_y) else n
    if cols < 2 or n % cols:
        return None
    rows = n // cols
    if rows < 2 or len(f) != 2 * (rows - 1) * (cols - 1):
        return None
    x = v[:, 0].reshape(rows, cols)
    y = v[:, 1].reshape(rows, cols)
    dx = x[0, 1] - x[0, 0]
    dy = y[0, 0] - y[1, 0]
    if not (dx > 0 and dy > 0):
        return None
    tol_x = GRID_RTOL * max(1.0, float(np.abs(x).max()))
    tol_y = GRID_RTOL * max(1.0, float(np.abs(y).max()))
    expect_x = x[0, 0] + dx * np.arange(cols)
    expect_y = y[0, 0] - dy * np.arange(rows)
    if np.abs(x - expect_x[None, :]).max() > tol_x * cols:
        return None
    if np.abs(y - expect_y[:, None]).max() > tol_y * rows:
        return None
    expect = heightfield_faces(rows, cols)
    if not np.array_equal(f, expect):
        canon = np.sort(f, axis=1)
        canon = canon[np.lexsort(canon.T[::-1])]
        ref = np.sort(expect, axis=1)
        ref = ref[np.lexsort(ref.T[::-1])]
        if not np.array_equal(canon, ref):
            return None
    return rows, cols


def _samples(start: int, end: int, stride: int) -> NDArray[np.int64]:
    """Grid lines start, start+stride, ... and always the last line ``end``."""
    return np.unique(np.concatenate([np.arange(start, end, stride), [end]]))


def _coarse_error(z: NDArray[np.float64], stride: int) -> NDArray[np.float64]:
    """|z - the surface of the grid subsampled every ``stride`` lines| at every vertex (R, C)."""
    rows, cols = z.shape
    rs = _samples(0, rows - 1, stride)
    cs = _samples(0, cols - 1, stride)
    a = np.clip(np.searchsorted(rs, np.arange(rows), side="right") - 1, 0, len(rs) - 2)
    b = np.clip(np.searchsorted(cs, np.arange(cols), side="right") - 1, 0, len(cs) - 2)
    r_n, r_s = rs[a], rs[a + 1]  # north and south sample rows of each row's coarse cell
    c_w, c_e = cs[b], cs[b + 1]
    # u runs east from the west line, v north from the south line, both in [0, 1].
    u = ((np.arange(cols) - c_w) / (c_e - c_w))[None, :]
    v = ((r_s - np.arange(rows)) / (r_s - r_n))[:, None]
    z_nw = z[np.ix_(r_n, c_w)]
    z_ne = z[np.ix_(r_n, c_e)]
    z_sw = z[np.ix_(r_s, c_w)]
    z_se = z[np.ix_(r_s, c_e)]
    # Split along SW–NE: triangle (SW, SE, NE) where u >= v, (SW, NE, NW) where v > u.
    lower = z_sw + u * (z_se - z_sw) + v * (z_ne - z_se)
    upper = z_sw + v * (z_nw - z_sw) + u * (z_ne - z_nw)
    coarse = np.where(u >= v, lower, upper)
    return np.abs(z - coarse)


def _chunk_triangles(
    rows_s: NDArray[np.int64], cols_s: NDArray[np.int64], cols: int
) -> NDArray[np.int64]:
    """Triangles of the sub-grid on sample rows ``rows_s`` x columns ``cols_s`` (SW–NE split)."""
    r, c = np.meshgrid(rows_s, cols_s, indexing="ij")
    idx = r * cols + c
    nw, ne = idx[:-1, :-1], idx[:-1, 1:]
    sw, se = idx[1:, :-1], idx[1:, 1:]
    f = np.stack([np.stack([sw, se, ne], -1), np.stack([sw, ne, nw], -1)], axis=2)
    return f.reshape(-1, 3)


def _skirt(edge: NDArray[np.int64], skirt_of: NDArray[np.int64]) -> NDArray[np.int64]:
    """Triangles of the strip between an edge polyline and its lowered copy."""
    e0, e1 = edge[:-1], edge[1:]
    s0, s1 = skirt_of[e0], skirt_of[e1]
    return np.concatenate([np.stack([e0, s0, e1], -1), np.stack([e1, s0, s1], -1)])


def chunk_cells_for(rows: int, cols: int) -> int:
    """Chunk size (cells) for a grid: CHUNK_CELLS, halved while the grid would have fewer than
    MIN_CHUNKS_PER_SIDE chunks on its shorter side (never below the largest LOD stride)."""
    cells = CHUNK_CELLS
    while cells > LOD_STRIDES[-1] and (min(rows, cols) - 1) / cells < MIN_CHUNKS_PER_SIDE:
        cells //= 2
    return cells


def chunk_heightfield(
    vertices: NDArray[np.float64], normals: NDArray[np.float64], rows: int, cols: int
) -> TerrainChunks:
    """Chunks with LOD levels and skirts for a grid-ordered heightfield (see module docstring)."""
    z = vertices[:, 2].reshape(rows, cols)
    centre = 0.5 * (vertices.min(axis=0) + vertices.max(axis=0))
    cell = (float(vertices[1, 0] - vertices[0, 0]), float(vertices[0, 1] - vertices[cols, 1]))
    size = chunk_cells_for(rows, cols)
    strides = [s for s in LOD_STRIDES if s <= size]
    errors = [np.zeros_like(z)] + [_coarse_error(z, s) for s in strides[1:]]

    # Chunk boundary lines (inner ones carry skirts) and the skirt vertices below them.
    r_lines = _samples(0, rows - 1, size)
    c_lines = _samples(0, cols - 1, size)
    on_line = np.zeros((rows, cols), dtype=bool)
    on_line[r_lines[1:-1], :] = True
    on_line[:, c_lines[1:-1]] = True
    edge_error = max((float(e[on_line].max()) for e in errors if on_line.any()), default=0.0)
    depth = max(SKIRT_DEPTH_FACTOR * edge_error, SKIRT_MIN_CELLS * min(cell))
    flat_line = np.flatnonzero(on_line.reshape(-1))
    skirt_of = np.full(rows * cols, -1, dtype=np.int64)
    skirt_of[flat_line] = rows * cols + np.arange(len(flat_line))
    all_pos = np.concatenate([vertices, vertices[flat_line]]) - centre
    all_nrm = np.concatenate([normals, normals[flat_line]])
    drop = np.concatenate([np.zeros(rows * cols), np.full(len(flat_line), depth)])

    n_cr, n_cc = len(r_lines) - 1, len(c_lines) - 1
    k = n_cr * n_cc
    levels = len(strides)
    interiors: list[list[NDArray[np.int64]]] = [[] for _ in range(levels)]
    skirts: list[list[list[NDArray[np.int64]]]] = [[] for _ in range(levels)]
    error = np.zeros((levels, k))
    lo = np.empty((k, 3))
    hi = np.empty((k, 3))
    chunk_rc = np.empty((k, 2), dtype=np.int64)
    neighbour = np.full((k, 4), -1, dtype=np.int64)
    none = np.zeros((0, 3), dtype=np.int64)
    for i in range(n_cr):
        r0, r1 = int(r_lines[i]), int(r_lines[i + 1])
        for j in range(n_cc):
            c0, c1 = int(c_lines[j]), int(c_lines[j + 1])
            ch = i * n_cc + j
            chunk_rc[ch] = (i, j)
            inner = (r0 > 0, r1 < rows - 1, c0 > 0, c1 < cols - 1)  # north, south, west, east
            for e, (di, dj) in enumerate(((-1, 0), (1, 0), (0, -1), (0, 1))):
                if inner[e]:
                    neighbour[ch, e] = (i + di) * n_cc + (j + dj)
            block = z[r0 : r1 + 1, c0 : c1 + 1]
            lo[ch] = (
                vertices[r0 * cols + c0, 0],
                vertices[r1 * cols + c0, 1],
                block.min() - (depth if any(inner) else 0.0),
            )
            hi[ch] = (vertices[r0 * cols + c1, 0], vertices[r0 * cols + c0, 1], block.max())
            for lvl, s in enumerate(strides):
                rs, cs = _samples(r0, r1, s), _samples(c0, c1, s)
                interiors[lvl].append(_chunk_triangles(rs, cs, cols))
                edges = (r0 * cols + cs, r1 * cols + cs, rs * cols + c0, rs * cols + c1)
                skirts[lvl].append(
                    [_skirt(edges[e], skirt_of) if inner[e] else none for e in range(4)]
                )
                error[lvl, ch] = errors[lvl][r0 : r1 + 1, c0 : c1 + 1].max()
    return _pack(
        np.concatenate([all_pos, all_nrm, drop[:, None]], axis=1),
        interiors,
        skirts,
        centre,
        lo - centre,
        hi - centre,
        error,
        chunk_rc,
        neighbour,
        grid=(rows, cols),
        cell=cell,
        triangles=2 * (rows - 1) * (cols - 1),
    )


def chunk_mesh(
    vertices: NDArray[np.float64], faces: NDArray[np.int64], normals: NDArray[np.float64]
) -> TerrainChunks:
    """Chunks (full detail only) of any triangle mesh, binned by centroid on an XY grid."""
    centre = 0.5 * (vertices.min(axis=0) + vertices.max(axis=0))
    m = len(faces)
    per_axis = int(
        np.clip(np.ceil(np.sqrt(m / MESH_TRIANGLES_PER_CHUNK)), 1, MESH_MAX_CHUNKS_PER_AXIS)
    )
    tri = vertices[faces]  # (m, 3, 3)
    cen = tri.mean(axis=1)
    xy_lo = vertices[:, :2].min(axis=0)
    span = np.maximum(vertices[:, :2].max(axis=0) - xy_lo, 1e-12)
    bins = np.clip(((cen[:, :2] - xy_lo) / span * per_axis).astype(np.int64), 0, per_axis - 1)
    key = bins[:, 1] * per_axis + bins[:, 0]
    order = np.argsort(key, kind="stable")
    used, starts = np.unique(key[order], return_index=True)
    lo = np.minimum.reduceat(tri.min(axis=1)[order], starts, axis=0)
    hi = np.maximum.reduceat(tri.max(axis=1)[order], starts, axis=0)
    ends = np.append(starts[1:], m)
    sorted_faces = faces[order]
    none = np.zeros((0, 3), dtype=np.int64)
    k = len(used)
    return _pack(
        np.concatenate([vertices - centre, normals, np.zeros((len(vertices), 1))], axis=1),
        [[sorted_faces[a:b] for a, b in zip(starts, ends, strict=True)]],
        [[[none] * 4 for _ in range(k)]],
        centre,
        lo - centre,
        hi - centre,
        np.zeros((1, k)),
        np.stack([used // per_axis, used % per_axis], axis=1),
        np.full((k, 4), -1, dtype=np.int64),
        grid=None,
        cell=None,
        triangles=m,
    )


def _pack(
    verts: NDArray[np.float64],
    interiors: list[list[NDArray[np.int64]]],
    skirts: list[list[list[NDArray[np.int64]]]],
    centre: NDArray[np.float64],
    lo: NDArray[np.float64],
    hi: NDArray[np.float64],
    error: NDArray[np.float64],
    chunk_rc: NDArray[np.int64],
    neighbour: NDArray[np.int64],
    *,
    grid: tuple[int, int] | None,
    cell: tuple[float, float] | None,
    triangles: int,
) -> TerrainChunks:
    """One index buffer, per level: all chunk interiors in chunk order, then all skirts."""
    levels, k = len(interiors), len(interiors[0])
    parts: list[NDArray[np.int64]] = []
    first = np.zeros((levels, k), dtype=np.int64)
    count = np.zeros((levels, k), dtype=np.int64)
    skirt_first = np.zeros((levels, k, 4), dtype=np.int64)
    skirt_count = np.zeros((levels, k, 4), dtype=np.int64)
    offset = 0
    for lvl in range(levels):
        for ch in range(k):
            t = interiors[lvl][ch]
            first[lvl, ch], count[lvl, ch] = offset, 3 * len(t)
            parts.append(t.reshape(-1))
            offset += 3 * len(t)
        for ch in range(k):
            for e in range(4):
                t = skirts[lvl][ch][e]
                skirt_first[lvl, ch, e], skirt_count[lvl, ch, e] = offset, 3 * len(t)
                parts.append(t.reshape(-1))
                offset += 3 * len(t)
    return TerrainChunks(
        vertices=np.ascontiguousarray(verts, dtype=np.float32),
        indices=np.concatenate(parts).astype(np.uint32),
        centre=centre.astype(np.float64),
        lo=lo,
        hi=hi,
        first=first,
        count=count,
        skirt_first=skirt_first,
        skirt_count=skirt_count,
        neighbour=neighbour,
        error=error,
        chunk_rc=chunk_rc,
        grid=grid,
        cell=cell,
        triangles=triangles,
    )


def build_chunks(vertices: ArrayLike, faces: ArrayLike, normals: ArrayLike) -> TerrainChunks:
    """Heightfield chunks with LOD when the arrays are a grid heightfield, else mesh chunks."""
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64)
    n = np.asarray(normals, dtype=np.float64)
    shape = grid_shape(v, f)
    if shape is not None:
        return chunk_heightfield(v, n, *shape)
    return chunk_mesh(v, f, n)


def frustum_visible(
    lo: NDArray[np.float64], hi: NDArray[np.float64], clip_from_local: NDArray[np.float64]
) -> NDArray[np.bool_]:
    """(k,) True where the box [lo, hi] may intersect the view frustum of ``clip_from_local``.

    A box is culled when all 8 corners lie outside one of the 6 clip planes (-w <= x, y, z <= w);
    the test is linear in the corners, so it holds for corners behind the eye too.
    """
    sel = np.array([[(i >> a) & 1 for a in range(3)] for i in range(8)], dtype=bool)  # (8, 3)
    corners = np.where(sel[None, :, :], hi[:, None, :], lo[:, None, :])  # (k, 8, 3)
    clip = corners @ clip_from_local[:3, :3].T + clip_from_local[:3, 3]
    w = corners @ clip_from_local[3, :3] + clip_from_local[3, 3]
    outside = np.zeros(len(lo), dtype=bool)
    for axis in range(3):
        outside |= np.all(clip[:, :, axis] > w, axis=1)
        outside |= np.all(clip[:, :, axis] < -w, axis=1)
    return ~outside


def box_distance(
    lo: NDArray[np.float64], hi: NDArray[np.float64], p: ArrayLike
) -> NDArray[np.float64]:
    """(k,) Euclidean distance from point p (3,) to each box [lo, hi] (0 inside)."""
    q = np.asarray(p, dtype=np.float64)
    d = np.maximum(np.maximum(lo - q, q - hi), 0.0)
    return np.sqrt((d * d).sum(axis=1))


def select_levels(
    chunks: TerrainChunks,
    clip_from_local: NDArray[np.float64],
    eye_local: ArrayLike,
    focal_px: float,
    walker_local: ArrayLike | None,
    *,
    lod: bool = True,
    cull: bool = True,
    max_error_px: float = LOD_MAX_ERROR_PX,
    full_detail_m: float = 0.0,
) -> NDArray[np.int64]:
    """The level to draw each chunk at this frame, -1 where the chunk is culled (``cull=False``:
    no chunk is, for comparisons).

    focal_px: the projection's focal length in pixels (proj[1, 1] · viewport height / 2), so an
    error e (m) at distance d (m) covers e / d · focal_px pixels.
    """
    visible = (
        frustum_visible(chunks.lo, chunks.hi, clip_from_local)
        if cull
        else np.ones(chunks.chunks, dtype=bool)
    )
    level = np.zeros(chunks.chunks, dtype=np.int64)
    if lod and chunks.levels > 1:
        dist = np.maximum(box_distance(chunks.lo, chunks.hi, eye_local), 1e-9)
        ok = chunks.error / dist[None, :] * focal_px <= max_error_px  # (L, k)
        # The coarsest level whose error is small enough (level 0 always is: error 0).
        level = chunks.levels - 1 - np.argmax(ok[::-1], axis=0)
        if walker_local is not None:
            # Full detail where the walker stands: every chunk whose XY box is within
            # full_detail_m of it (its own chunk, and a neighbour when it is near an edge).
            w = np.asarray(walker_local, dtype=np.float64)[:2]
            gap = np.maximum(np.maximum(chunks.lo[:, :2] - w, w - chunks.hi[:, :2]), 0.0)
            level[np.hypot(gap[:, 0], gap[:, 1]) <= full_detail_m] = 0
    level[~visible] = -1
    return level


def draw_ranges(
    chunks: TerrainChunks, level: NDArray[np.int64], eye_local: ArrayLike | None = None
) -> tuple[list[tuple[int, int]], list[tuple[int, int]]]:
    """(interiors, skirts): (first, count) index ranges for the chosen levels.

    Interiors: chunk triangles nearest the eye first (so the depth test rejects hidden pixels
    before they are shaded), neighbours in the buffer merged into one range. Skirts: only on edges
    whose neighbour is drawn at another level (equal levels share their edge vertices exactly, so
    no crack can open there).
    """
    chosen = np.flatnonzero(level >= 0)
    if len(chosen) == 0:
        return [], []
    if eye_local is not None:
        chosen = chosen[np.argsort(box_distance(chunks.lo[chosen], chunks.hi[chosen], eye_local))]
    lv = level[chosen]
    interiors: list[tuple[int, int]] = []
    firsts = chunks.first[lv, chosen].tolist()
    for f, c in zip(firsts, chunks.count[lv, chosen].tolist(), strict=True):
        if interiors and interiors[-1][0] + interiors[-1][1] == f:
            interiors[-1] = (interiors[-1][0], interiors[-1][1] + c)
        elif c:
            interiors.append((f, c))
    nb = chunks.neighbour[chosen]  # (n, 4)
    nb_level = np.where(nb >= 0, level[np.maximum(nb, 0)], -1)
    need = (nb_level >= 0) & (nb_level != lv[:, None])
    rows, edges = np.nonzero(need)
    skirts: list[tuple[int, int]] = []
    for ch, lvl, e in zip(chosen[rows].tolist(), lv[rows].tolist(), edges.tolist(), strict=True):
        c = int(chunks.skirt_count[lvl, ch, e])
        if c:
            skirts.append((int(chunks.skirt_first[lvl, ch, e]), c))
    return interiors, skirts


def faces_near(chunks: TerrainChunks, xy: ArrayLike, half: float) -> NDArray[np.uint32]:
    """(m, 3) full-detail triangles whose XY box overlaps the square ``xy`` (2,) +- ``half`` (m),
    local frame (the walker's shadow is drawn on these)."""
    c = np.asarray(xy, dtype=np.float64)[:2]
    lo, hi = c - half, c + half
    hit = np.flatnonzero(np.all((chunks.lo[:, :2] <= hi) & (chunks.hi[:, :2] >= lo), axis=1))
    parts = []
    for ch in hit.tolist():
        f, n = int(chunks.first[0, ch]), int(chunks.count[0, ch])
        tri = chunks.indices[f : f + n].reshape(-1, 3)
        p = chunks.vertices[tri, :2]  # (m, 3, 2)
        keep = np.all((p.min(axis=1) <= hi) & (p.max(axis=1) >= lo), axis=1)
        parts.append(tri[keep])
    if not parts:
        return np.zeros((0, 3), dtype=np.uint32)
    return np.ascontiguousarray(np.concatenate(parts), dtype=np.uint32)


class GpuTerrain:
    """The chunks' buffers (positions with skirt drop, colours, indices) and one vertex array.

    colors: (n, 4) uint8 RGBA per vertex (the renderer's lit height ramp). ``program`` reads
    ``in_position`` (vec3), ``in_drop`` (float) and ``in_color`` (vec4, normalized).
    """

    def __init__(
        self,
        ctx: moderngl.Context,
        chunks: TerrainChunks,
        colors: NDArray[np.uint8],
        program: moderngl.Program,
    ):
        self.chunks = chunks
        self._ctx = ctx
        pos_drop = np.ascontiguousarray(chunks.vertices[:, [0, 1, 2, 6]], dtype=np.float32)
        self._vbo = ctx.buffer(pos_drop.tobytes())
        self._cbo = ctx.buffer(np.ascontiguousarray(colors, dtype=np.uint8).tobytes())
        self._ibo = ctx.buffer(chunks.indices.tobytes())
        self.vao = ctx.vertex_array(
            program,
            [(self._vbo, "3f 1f", "in_position", "in_drop"), (self._cbo, "4f1", "in_color")],
            self._ibo,
            index_element_size=4,
            skip_errors=True,  # a shader may not use every attribute
        )

    @property
    def vertex_buffer(self) -> moderngl.Buffer:
        """Positions and drops, rows of 4 float32 (x, y, z, drop)."""
        return self._vbo

    def render(
        self, interiors: list[tuple[int, int]], skirts: list[tuple[int, int]], cull_back: bool
    ) -> int:
        """Draw the index ranges; returns the number of triangles submitted.

        cull_back: skip triangles seen from below (a heightfield's faces all wind
        counter-clockwise seen from above; skirts are seen from either side and never culled).
        """
        import moderngl

        ctx = self._ctx
        if cull_back:
            ctx.enable(moderngl.CULL_FACE)
        total = 0
        for first, count in interiors:
            self.vao.render(moderngl.TRIANGLES, vertices=count, first=first)
            total += count // 3
        ctx.disable(moderngl.CULL_FACE)
        for first, count in skirts:
            self.vao.render(moderngl.TRIANGLES, vertices=count, first=first)
            total += count // 3
        return total

    def release(self) -> None:
        """Free the GL objects."""
        self.vao.release()
        for buf in (self._vbo, self._cbo, self._ibo):
            buf.release()
