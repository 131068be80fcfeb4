"""Compiled (numba) kernels for the ground-query indexes. Private: use HeightfieldIndex/GridIndex.

Importing this module imports numba but compiles nothing; each kernel compiles on its first call
(or loads from numba's on-disk cache, ``cache=True``). The indexes import it lazily so that
``import surfwalk.surface`` stays cheap.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from surfwalk.surface.watertight import vertical_hit

# ---------------------------------------------------------------------------------------------
# Heightfield (see heightfield.py for the convention and the reasoning; the same steps here)
# ---------------------------------------------------------------------------------------------


@njit(cache=True, nogil=True, inline="always")
def _hf_one(z, dx, dy, x0, y0, x, y, z_ref, out_z, out_n, out_f, i):  # pragma: no cover
    rows, cols = z.shape
    x_max = x0 + (cols - 1) * dx
    y_max = y0 + (rows - 1) * dy
    if not (x0 <= x <= x_max and y0 <= y <= y_max):
        out_z[i] = np.nan
        out_n[i, 0] = np.nan
        out_n[i, 1] = np.nan
        out_n[i, 2] = np.nan
        out_f[i] = -1
        return
    c = int(math.ceil((x - x0) / dx)) - 1  # noqa: RUF046 (numba: make the int explicit)
    if c < 0:
        c = 0
    elif c > cols - 2:
        c = cols - 2
    j = int((y - y0) / dy)
    if j > rows - 2:
        j = rows - 2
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
    if y >= yt and j < rows - 2:
        j += 1
        yb = yt
        yt = y0 + (j + 1) * dy
    wx = xr - xl
    wy = yt - yb
    fu = (x - xl) / wx
    fv = (y - yb) / wy
    r = rows - 2 - j
    z_sw = z[r + 1, c]
    z_ne = z[r, c + 1]
    face = 2 * (r * (cols - 1) + c)
    if fu >= fv:
        z_se = z[r + 1, c + 1]
        gx = z_se - z_sw
        gy = z_ne - z_se
        zz = z_sw + fu * gx + fv * gy
    else:
        z_nw = z[r, c]
        gx = z_ne - z_nw
        gy = z_nw - z_sw
        zz = z_sw + fv * gy + fu * gx
        face += 1
    if not zz <= z_ref:
        out_z[i] = np.nan
        out_n[i, 0] = np.nan
        out_n[i, 1] = np.nan
        out_n[i, 2] = np.nan
        out_f[i] = -1
        return
    nx = -gx * wy
    ny = -gy * wx
    nz = wx * wy
    inv = 1.0 / math.sqrt(nx * nx + ny * ny + nz * nz)
    out_z[i] = zz
    out_n[i, 0] = nx * inv
    out_n[i, 1] = ny * inv
    out_n[i, 2] = nz * inv
    out_f[i] = face


@njit(cache=True, nogil=True)
def hf_batch_serial(z, dx, dy, x0, y0, xs, ys, zr, out_z, out_n, out_f):  # pragma: no cover
    """Heightfield ground for every point, one thread."""
    for i in range(xs.shape[0]):
        _hf_one(z, dx, dy, x0, y0, xs[i], ys[i], zr[i], out_z, out_n, out_f, i)


@njit(cache=True, nogil=True, parallel=True)
def hf_batch_parallel(z, dx, dy, x0, y0, xs, ys, zr, out_z, out_n, out_f):  # pragma: no cover
    """Heightfield ground for every point, all cores."""
    for i in prange(xs.shape[0]):
        _hf_one(z, dx, dy, x0, y0, xs[i], ys[i], zr[i], out_z, out_n, out_f, i)


# ---------------------------------------------------------------------------------------------
# Uniform XY grid of triangles (see grid_index.py). Vertices are stored as (x - cx, y - cy, z);
# params P = [gx0, gy0, inv_s, nx, ny]: the grid's corner (relative), 1 / cell size, cell counts.
# ---------------------------------------------------------------------------------------------

P_GX0, P_GY0, P_INV_S, P_NX, P_NY = 0, 1, 2, 3, 4
N_PARAMS = 5


@njit(cache=True, nogil=True, inline="always")
def _cell_coord(v, g0, inv_s, n):  # pragma: no cover
    """Cell coordinate of v along one axis, -1 outside; the same formula at build and query,
    so (being monotone in v) a point inside a triangle's box lands in one of the box's cells."""
    f = (v - g0) * inv_s
    if not f >= 0.0:
        return -1
    i = int(f)
    if i >= n:
        if i > n:
            return -1
        i = n - 1
    return i


@njit(cache=True, nogil=True)
def grid_stats(vxyz, faces):  # pragma: no cover
    """(sum of (width + height) / 2, count, xmin, xmax, ymin, ymax) of non-degenerate triangles."""
    total = 0.0
    count = 0
    xmin = np.inf
    xmax = -np.inf
    ymin = np.inf
    ymax = -np.inf
    for t in range(faces.shape[0]):
        ia, ib, ic = faces[t, 0], faces[t, 1], faces[t, 2]
        ax, ay = vxyz[ia, 0], vxyz[ia, 1]
        bx, by = vxyz[ib, 0], vxyz[ib, 1]
        cx, cy = vxyz[ic, 0], vxyz[ic, 1]
        if (bx - ax) * (cy - ay) - (by - ay) * (cx - ax) == 0.0:
            continue
        x0 = min(ax, bx, cx)
        x1 = max(ax, bx, cx)
        y0 = min(ay, by, cy)
        y1 = max(ay, by, cy)
        total += 0.5 * ((x1 - x0) + (y1 - y0))
        count += 1
        xmin = min(xmin, x0)
        xmax = max(xmax, x1)
        ymin = min(ymin, y0)
        ymax = max(ymax, y1)
    return total, count, xmin, xmax, ymin, ymax


@njit(cache=True, nogil=True, inline="always")
def _tri_cells(vxyz, faces, t, pad, gx0, gy0, inv_s, nx, ny):  # pragma: no cover
    """Cell range (i0, i1, j0, j1) of triangle t's padded box; i0 = -1 for a degenerate one."""
    ia, ib, ic = faces[t, 0], faces[t, 1], faces[t, 2]
    ax, ay = vxyz[ia, 0], vxyz[ia, 1]
    bx, by = vxyz[ib, 0], vxyz[ib, 1]
    cx, cy = vxyz[ic, 0], vxyz[ic, 1]
    if (bx - ax) * (cy - ay) - (by - ay) * (cx - ax) == 0.0:
        return -1, -1, -1, -1
    i0 = max(_cell_coord(min(ax, bx, cx) - pad, gx0, inv_s, nx), 0)
    i1 = _cell_coord(max(ax, bx, cx) + pad, gx0, inv_s, nx)
    j0 = max(_cell_coord(min(ay, by, cy) - pad, gy0, inv_s, ny), 0)
    j1 = _cell_coord(max(ay, by, cy) + pad, gy0, inv_s, ny)
    if i1 < 0:
        i1 = nx - 1
    if j1 < 0:
        j1 = ny - 1
    return i0, i1, j0, j1


@njit(cache=True, nogil=True)
def grid_build(vxyz, faces, params, pad):  # pragma: no cover
    """CSR lists (cell_start (nx*ny+1,) int64, tri_ids int32) by a counting sort over cells."""
    gx0, gy0, inv_s = params[P_GX0], params[P_GY0], params[P_INV_S]
    nx, ny = int(params[P_NX]), int(params[P_NY])
    cell_start = np.zeros(nx * ny + 1, dtype=np.int64)
    for t in range(faces.shape[0]):
        i0, i1, j0, j1 = _tri_cells(vxyz, faces, t, pad, gx0, gy0, inv_s, nx, ny)
        if i0 < 0:
            continue
        for j in range(j0, j1 + 1):
            for i in range(i0, i1 + 1):
                cell_start[j * nx + i + 1] += 1
    for c in range(nx * ny):
        cell_start[c + 1] += cell_start[c]
    fill = cell_start[:-1].copy()
    tri_ids = np.empty(cell_start[-1], dtype=np.int32)
    for t in range(faces.shape[0]):
        i0, i1, j0, j1 = _tri_cells(vxyz, faces, t, pad, gx0, gy0, inv_s, nx, ny)
        if i0 < 0:
            continue
        for j in range(j0, j1 + 1):
            for i in range(i0, i1 + 1):
                c = j * nx + i
                tri_ids[fill[c]] = t
                fill[c] += 1
    return cell_start, tri_ids


@njit(cache=True, nogil=True, inline="always")
def _grid_cell(params, px, py):  # pragma: no cover
    """Index of the cell holding the relative point (px, py), -1 outside the grid."""
    nx = int(params[P_NX])
    i = _cell_coord(px, params[P_GX0], params[P_INV_S], nx)
    j = _cell_coord(py, params[P_GY0], params[P_INV_S], int(params[P_NY]))
    if i < 0 or j < 0:
        return -1
    return j * nx + i


@njit(cache=True, nogil=True, inline="always")
def _grid_cell_hit(vxyz, faces, cell_start, tri_ids, cell, px, py, z_ref):  # pragma: no cover
    """(z, face) of the highest hit <= z_ref among the cell's triangles; ties: lowest face."""
    best = -np.inf
    best_face = -1
    for k in range(cell_start[cell], cell_start[cell + 1]):
        t = tri_ids[k]
        ia, ib, ic = faces[t, 0], faces[t, 1], faces[t, 2]
        hit, z = vertical_hit(
            vxyz[ia, 0], vxyz[ia, 1], vxyz[ia, 2],
            vxyz[ib, 0], vxyz[ib, 1], vxyz[ib, 2],
            vxyz[ic, 0], vxyz[ic, 1], vxyz[ic, 2],
            px, py,
        )  # fmt: skip
        if hit and z <= z_ref and (z > best or (z == best and t < best_face)):
            best = z
            best_face = t
    return best, best_face


@njit(cache=True, nogil=True, inline="always")
def _face_normal(vxyz, faces, t):  # pragma: no cover
    """Unit normal of face t with n_z > 0 (only called for hits, which have xy-area)."""
    ia, ib, ic = faces[t, 0], faces[t, 1], faces[t, 2]
    e1x = vxyz[ib, 0] - vxyz[ia, 0]
    e1y = vxyz[ib, 1] - vxyz[ia, 1]
    e1z = vxyz[ib, 2] - vxyz[ia, 2]
    e2x = vxyz[ic, 0] - vxyz[ia, 0]
    e2y = vxyz[ic, 1] - vxyz[ia, 1]
    e2z = vxyz[ic, 2] - vxyz[ia, 2]
    nx = e1y * e2z - e1z * e2y
    ny = e1z * e2x - e1x * e2z
    nz = e1x * e2y - e1y * e2x
    inv = 1.0 / math.sqrt(nx * nx + ny * ny + nz * nz)
    if nz < 0.0:
        inv = -inv
    return nx * inv, ny * inv, nz * inv


@njit(cache=True, nogil=True)
def grid_query(vxyz, faces, cell_start, tri_ids, params, px, py, z_ref):  # pragma: no cover
    """One ground query at the relative point (px, py): (z, nx, ny, nz, face)."""
    cell = _grid_cell(params, px, py)
    if cell < 0:
        return np.nan, np.nan, np.nan, np.nan, -1
    z, f = _grid_cell_hit(vxyz, faces, cell_start, tri_ids, cell, px, py, z_ref)
    if f < 0:
        return np.nan, np.nan, np.nan, np.nan, -1
    nx, ny, nz = _face_normal(vxyz, faces, f)
    return z, nx, ny, nz, f


@njit(cache=True, nogil=True, inline="always")
def _grid_point(
    vxyz, faces, cell_start, tri_ids, params, cx, cy, xs, ys, zr, oz, on, of, i
):  # pragma: no cover
    px = xs[i] - cx
    py = ys[i] - cy
    cell = _grid_cell(params, px, py)
    f = -1
    z = np.nan
    if cell >= 0:
        z, f = _grid_cell_hit(vxyz, faces, cell_start, tri_ids, cell, px, py, zr[i])
    if f < 0:
        oz[i] = np.nan
        on[i, 0] = np.nan
        on[i, 1] = np.nan
        on[i, 2] = np.nan
        of[i] = -1
        return
    nx, ny, nz = _face_normal(vxyz, faces, f)
    oz[i] = z
    on[i, 0] = nx
    on[i, 1] = ny
    on[i, 2] = nz
    of[i] = f


@njit(cache=True, nogil=True)
def grid_batch_serial(
    vxyz, faces, cell_start, tri_ids, params, cx, cy, xs, ys, zr, oz, on, of
):  # pragma: no cover
    """Ground for every point (world coordinates), one thread, in input order."""
    for i in range(xs.shape[0]):
        _grid_point(vxyz, faces, cell_start, tri_ids, params, cx, cy, xs, ys, zr, oz, on, of, i)


@njit(cache=True, nogil=True, parallel=True)
def grid_batch_parallel(
    vxyz, faces, cell_start, tri_ids, params, cx, cy, xs, ys, zr, oz, on, of
):  # pragma: no cover
    """Ground for every point (world coordinates), all cores, in input order."""
    for i in prange(xs.shape[0]):
        _grid_point(vxyz, faces, cell_start, tri_ids, params, cx, cy, xs, ys, zr, oz, on, of, i)


@njit(cache=True, nogil=True)
def grid_cell_order(params, cx, cy, xs, ys):  # pragma: no cover
    """Permutation of the points sorted by grid cell (counting sort; outside points first)."""
    n = xs.shape[0]
    n_cells = int(params[P_NX]) * int(params[P_NY])
    keys = np.empty(n, dtype=np.int64)
    counts = np.zeros(n_cells + 2, dtype=np.int64)
    for i in range(n):
        k = _grid_cell(params, xs[i] - cx, ys[i] - cy) + 1
        keys[i] = k
        counts[k + 1] += 1
    for c in range(n_cells + 1):
        counts[c + 1] += counts[c]
    order = np.empty(n, dtype=np.int64)
    for i in range(n):
        k = keys[i]
        order[counts[k]] = i
        counts[k] += 1
    return order


@njit(cache=True, nogil=True, parallel=True)
def grid_batch_ordered(
    vxyz, faces, cell_start, tri_ids, params, cx, cy, xs, ys, zr, oz, on, of, order
):  # pragma: no cover
    """Ground for every point, all cores, visiting the points in the given order (by cell)."""
    for k in prange(order.shape[0]):
        _grid_point(
            vxyz, faces, cell_start, tri_ids, params, cx, cy, xs, ys, zr, oz, on, of, order[k]
        )
