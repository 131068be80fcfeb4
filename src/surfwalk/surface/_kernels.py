"""Compiled (numba) kernels for the ground-query indexes. Private: use HeightfieldIndex/GridIndex.

Importing this module imports numba but compiles nothing; each kernel compiles on its first call
(or loads from numba's on-disk cache, ``cache=True``). The indexes import it lazily so that
``import surfwalk.surface`` stays cheap.
"""

from __future__ import annotations

import math
import warnings
from typing import Any

import numpy as np
from llvmlite import ir
from numba import njit, prange, types
from numba.core import cgutils
from numba.core.errors import NumbaWarning
from numba.extending import intrinsic

from surfwalk.surface.heightfield import UNIT_FAST_MAX, UNIT_FAST_MIN

# numba tries TBB first and warns when the installed TBB is too old, then uses OpenMP or its
# own work queue anyway; the warning says nothing a surfwalk user can act on.
warnings.filterwarnings("ignore", message=".*TBB threading layer", category=NumbaWarning)


def _prefetch_codegen(rw):  # pragma: no cover
    """Code of LLVM's prefetch of the cache line of arr[idx] (rw 0: to read, 1: to write)."""

    def codegen(context, builder, signature, args):
        ary = context.make_array(signature.args[0])(context, builder, args[0])
        ptr = cgutils.get_item_pointer(
            context, builder, signature.args[0], ary, [args[1]], wraparound=False
        )
        i8p = ir.IntType(8).as_pointer()
        i32 = ir.IntType(32)
        fnty = ir.FunctionType(ir.VoidType(), [i8p, i32, i32, i32])
        fn = cgutils.get_or_insert_function(builder.module, fnty, "llvm.prefetch.p0")
        locality, data = ir.Constant(i32, 3), ir.Constant(i32, 1)
        builder.call(fn, [builder.bitcast(ptr, i8p), ir.Constant(i32, rw), locality, data])
        return context.get_dummy_value()

    return codegen


def _prefetch_read(typingctx, arr, idx):  # pragma: no cover
    return types.void(arr, idx), _prefetch_codegen(0)


def _prefetch_write(typingctx, arr, idx):  # pragma: no cover
    return types.void(arr, idx), _prefetch_codegen(1)


prefetch_read: Any = intrinsic(_prefetch_read)
"""prefetch_read(arr, idx): ask for the cache line of arr[idx] (1-D), to be read (compiled
code only; a hint, it never faults)."""
prefetch_write: Any = intrinsic(_prefetch_write)
"""prefetch_write(arr, idx): the same, for a line about to be written."""


# ---------------------------------------------------------------------------------------------
# The watertight vertical-ray / triangle test: see watertight.py for the derivation. It lives here
# because numba's cache only tracks the file a kernel is defined in.
# ---------------------------------------------------------------------------------------------


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def vertical_hit(ax, ay, az, bx, by, bz, cx, cy, cz, px, py, bound):  # pragma: no cover
    """(hit, z) of the vertical line through (px, py) and the triangle ABC (numba, inlined).

    ``bound`` (m^2) bounds the rounding error of the three edge functions (watertight.py): a
    sign farther than it from 0 is certain; when one that decides is not, the signs are
    computed exactly (``_exact_edge_sign``), so the inclusion is the exact one."""
    hit, z, _ = vertical_hit_inside(ax, ay, az, bx, by, bz, cx, cy, cz, px, py, bound)
    return hit, z


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def vertical_hit_inside(ax, ay, az, bx, by, bz, cx, cy, cz, px, py, bound):  # pragma: no cover
    """(hit, z, inside) of vertical_hit, inside True when (px, py) is certainly in the open
    triangle (every edge function farther than ``bound`` from 0, all of one sign): on no edge
    or vertex, where another triangle could also hold the point."""
    tax = ax - px
    tay = ay - py
    tbx = bx - px
    tby = by - py
    tcx = cx - px
    tcy = cy - py
    u = tcx * tby - tcy * tbx
    v = tax * tcy - tay * tcx
    w = tbx * tay - tby * tax
    # the smallest and the largest edge function decide: one branch per triangle, few compares
    lo = min(u, v, w)
    hi = max(u, v, w)
    if (lo < -bound) & (hi > bound):
        return False, 0.0, False  # two signs certainly differ
    inside = (lo > bound) | (hi < -bound)
    if not inside:  # some sign is uncertain
        su = _exact_edge_sign(bx, by, cx, cy, px, py)
        sv = _exact_edge_sign(cx, cy, ax, ay, px, py)
        sw = _exact_edge_sign(ax, ay, bx, by, px, py)
        if ((su < 0) | (sv < 0) | (sw < 0)) & ((su > 0) | (sv > 0) | (sw > 0)):
            return False, 0.0, False
        if (su == 0) & (sv == 0) & (sw == 0):
            return False, 0.0, False  # zero xy-area: never ground
    det = u + v + w
    if det == 0.0:  # a sliver whose rounded edge functions cancel (as the reference skips it)
        return False, 0.0, False
    return True, (u * az + v * bz + w * cz) / det, inside


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _two_product(a, b):  # pragma: no cover
    """(x, e) with x + e == a * b exactly (Dekker's product; |a|, |b| well inside the range)."""
    x = a * b
    c = 134217729.0 * a  # 2^27 + 1: Veltkamp's split
    a_hi = c - (c - a)
    a_lo = a - a_hi
    c = 134217729.0 * b
    b_hi = c - (c - b)
    b_lo = b - b_hi
    return x, ((a_hi * b_hi - x) + a_hi * b_lo + a_lo * b_hi) + a_lo * b_lo


#: numba's private option to keep reference counting: _exact_edge_sign allocates, and a caller
#: compiled without it (motion's tick) would otherwise make it inherit theirs
_REFCOUNTED: dict[str, Any] = {"_nrt": True}
#: ...and to drop it (grid_query, grid_ground: their views of the caller's arrays need none)
_UNCOUNTED: dict[str, Any] = {"_nrt": False}


@njit(cache=True, nogil=True, error_model="numpy", **_REFCOUNTED)
def _exact_edge_sign(p1x, p1y, p2x, p2y, px, py):  # pragma: no cover
    """The exact sign (-1, 0, 1) of (p2x - px)(p1y - py) - (p2y - py)(p1x - px).

    Written as six products of the inputs, each split exactly in two (Dekker), and summed
    exactly into a non-overlapping expansion (Shewchuk's Grow-Expansion, 1997); the sign of the
    sum is the sign of the expansion's largest component. Called only where the rounded edge
    function is within its error bound of 0 (points on or beside an edge)."""
    terms = np.empty(12)
    k = 0
    for a, b, sign in (
        (p2x, p1y, 1.0), (p2y, p1x, -1.0), (p2x, py, -1.0),
        (p2y, px, 1.0), (px, p1y, -1.0), (py, p1x, 1.0),
    ):  # fmt: skip
        x, e = _two_product(a, b)
        terms[k] = sign * x
        terms[k + 1] = sign * e
        k += 2
    h = np.zeros(12)
    n = 0
    for t in terms:
        q = t
        for i in range(n):  # Two-Sum of q and h[i]: h[i] keeps the error
            s = q + h[i]
            bv = s - q
            h[i] = (q - (s - bv)) + (h[i] - bv)
            q = s
        h[n] = q
        n += 1
    for i in range(n - 1, -1, -1):
        if h[i] > 0.0:
            return 1
        if h[i] < 0.0:
            return -1
    return 0


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def unit_vector(x, y, z):  # pragma: no cover
    """(x, y, z) / |(x, y, z)| for a non-zero finite vector, without overflow or underflow: a
    squared length outside (UNIT_FAST_MIN, UNIT_FAST_MAX) is first divided by the largest
    component (heightfield.unit_vector is the same in plain Python)."""
    l2 = x * x + y * y + z * z
    if not (UNIT_FAST_MIN < l2 < UNIT_FAST_MAX):
        m = max(abs(x), abs(y), abs(z))
        x /= m
        y /= m
        z /= m
        l2 = x * x + y * y + z * z
    inv = 1.0 / math.sqrt(l2)
    return x * inv, y * inv, z * inv


@njit(cache=True, nogil=True, error_model="numpy")
def face_flags(v, f, area, seen):  # pragma: no cover
    """area[t] = the cross product (v1 - v0) x (v2 - v0) of face t is not 0, seen[t] = its z
    is not 0 (an area seen from above): Surface._face_flags in one pass, no temporaries. The
    same operations as Surface._face_cross, so the same numbers."""
    for t in range(f.shape[0]):
        ia, ib, ic = f[t, 0], f[t, 1], f[t, 2]
        ax, ay, az = v[ia, 0], v[ia, 1], v[ia, 2]
        e1x, e1y, e1z = v[ib, 0] - ax, v[ib, 1] - ay, v[ib, 2] - az
        e2x, e2y, e2z = v[ic, 0] - ax, v[ic, 1] - ay, v[ic, 2] - az
        cz = e1x * e2y - e1y * e2x
        seen[t] = cz != 0.0
        area[t] = (cz != 0.0) | (e1y * e2z - e1z * e2y != 0.0) | (e1z * e2x - e1x * e2z != 0.0)


# ---------------------------------------------------------------------------------------------
# Heightfield (see heightfield.py for the convention and the reasoning; the same steps here)
# ---------------------------------------------------------------------------------------------


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _hf_point(z, dx, dy, x0, y0, x, y, z_ref):  # pragma: no cover
    """(z, nx, ny, nz, face) of the heightfield under (x, y); NaN and -1 for no ground."""
    rows, cols = z.shape
    x_max = x0 + (cols - 1) * dx
    y_max = y0 + (rows - 1) * dy
    if not (x0 <= x <= x_max and y0 <= y <= y_max):
        return np.nan, np.nan, np.nan, np.nan, -1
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
        return np.nan, np.nan, np.nan, np.nan, -1
    nx, ny, nz = unit_vector(-gx * wy, -gy * wx, wx * wy)
    return zz, nx, ny, nz, face


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _hf_one(z, dx, dy, x0, y0, x, y, z_ref, out_z, out_n, out_f, i):  # pragma: no cover
    zz, nx, ny, nz, face = _hf_point(z, dx, dy, x0, y0, x, y, z_ref)
    out_z[i] = zz
    out_n[i, 0] = nx
    out_n[i, 1] = ny
    out_n[i, 2] = nz
    out_f[i] = face


@njit(cache=True, nogil=True, error_model="numpy")
def hf_query(z, grid, x, y, z_ref):  # pragma: no cover
    """One heightfield query; grid = [dx, dy, x0, y0] (one array argument, not four floats)."""
    return _hf_point(z, grid[0], grid[1], grid[2], grid[3], x, y, z_ref)


@njit(cache=True, nogil=True, error_model="numpy", parallel=True)
def hf_batch(z, dx, dy, x0, y0, xs, ys, zr, out_z, out_n, out_f):  # pragma: no cover
    """Heightfield ground for every point, on numba's current number of threads."""
    for i in prange(xs.shape[0]):
        _hf_one(z, dx, dy, x0, y0, xs[i], ys[i], zr[i], out_z, out_n, out_f, i)


# ---------------------------------------------------------------------------------------------
# Uniform XY grid of triangles (see grid_index.py). A triangle is stored as its three vertex
# indices (``corners``, int32) into the mesh's own vertex array ``verts`` (n, 3) float64, whose
# points are read as (x - cx, y - cy, z) about the centre (cx, cy); params P = [gx0, gy0, inv_s,
# nx, ny, ...]: the grid's corner (relative), 1 / cell size, cell counts.
# ---------------------------------------------------------------------------------------------

P_GX0, P_GY0, P_INV_S, P_NX, P_NY, P_CX, P_CY, P_FACE_ID, P_CORNERS, P_IDS, P_WIDE, P_BOUND = range(
    12
)
N_PARAMS = 12
"""params also hold the centre (cx, cy), the error bound of the edge functions (P_BOUND, m^2,
see vertical_hit) and the layout of the one int32 array ``ints``:

    [cells (2 n + 2) | face_id (m) | corners (3 m) | ids]

``cells`` interleaves, per grid cell c (n = nx*ny + 1 cells, the last one the empty 'outside'
cell), the start of its list and a base row: cells[2c] = start, cells[2c + 1] = base,
cells[2c + 2] = end. Row r is the triangle ``corners[3r : 3r + 3]`` (vertex indices), face
``face_id[r]`` of the caller. ``ids`` lists the rows of every cell as uint16 offsets from the
cell's base (two per int32 slot; rows listed in one cell are close together because triangles
are stored in cell order), or, when some cell spans more than 65,535 rows (P_WIDE = 1), as
absolute int32 rows. The top bit of the base is the cell's SINGLE_LAYER flag. Few array
arguments per compiled call (numba's dispatcher unboxes each one), and 2 bytes per list entry
instead of 4."""

UINT16_SPAN = 65_535

CELL_AHEAD, ROWS_AHEAD, VERTS_AHEAD = 16, 8, 4
"""A batch asks for its memory ahead of time, in three stages (points ahead of the one being
answered): the cell entry of a point CELL_AHEAD ahead (and, grouped, its result slots), the
first triangle row and list of the point ROWS_AHEAD ahead (its cell entry has arrived), and the
first and last vertex of that row for the point VERTS_AHEAD ahead: the cache misses of several
points overlap instead of following each other (about 15 % of a grouped batch)."""


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _unpack(ints, params):  # pragma: no cover
    """(cells, (ids32, ids16, wide), face_id, corners) views of the packed int32 array; the
    corners as uint32: unsigned indices spare numba's negative-index wraparound on every vertex
    read (about a tenth of a query)."""
    b = int(params[P_FACE_ID])
    c = int(params[P_CORNERS])
    d = int(params[P_IDS])
    ids = ints[d:]
    return (
        ints[:b],
        (ids, ids.view(np.uint16), params[P_WIDE] != 0.0),
        ints[b:c],
        ints[c:d].view(np.uint32),
    )


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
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


BUILD_OK, BUILD_FACE_RANGE, BUILD_NOT_FINITE = range(3)
"""Status codes of grid_prepare."""


@njit(cache=True, nogil=True, error_model="numpy")
def grid_prepare(v, f):  # pragma: no cover
    """Check the mesh and measure it, in one kernel (one cache load at first use).

    Returns (status, cx, cy, total, count, xmin, xmax, ymin, ymax): status BUILD_OK,
    BUILD_NOT_FINITE (a NaN or inf vertex) or BUILD_FACE_RANGE (a face index outside the
    vertices); (cx, cy) the centre of the vertices' xy bounds (0 without vertices); then, over
    the non-degenerate triangles in coordinates relative to the centre, the sum of their
    (width + height) / 2, their count and their xy bounds."""
    n = v.shape[0]
    lo_x = np.inf
    hi_x = -np.inf
    lo_y = np.inf
    hi_y = -np.inf
    finite = True
    for i in range(n):
        x, y, z = v[i, 0], v[i, 1], v[i, 2]
        finite &= math.isfinite(x) & math.isfinite(y) & math.isfinite(z)
        lo_x = min(lo_x, x)
        hi_x = max(hi_x, x)
        lo_y = min(lo_y, y)
        hi_y = max(hi_y, y)
    inf = np.inf
    for t in range(f.shape[0]):
        for k in range(3):
            if not 0 <= f[t, k] < n:
                return BUILD_FACE_RANGE, 0.0, 0.0, 0.0, 0, inf, -inf, inf, -inf
    if not finite:
        return BUILD_NOT_FINITE, 0.0, 0.0, 0.0, 0, inf, -inf, inf, -inf
    cx = _exact_centre(lo_x, hi_x) if n else 0.0
    cy = _exact_centre(lo_y, hi_y) if n else 0.0
    total = 0.0
    count = 0
    xmin = inf
    xmax = -inf
    ymin = inf
    ymax = -inf
    for t in range(f.shape[0]):
        ax, ay, bx, by, ccx, ccy = _tri_xy(v, f[t, 0], f[t, 1], f[t, 2], cx, cy)
        if (bx - ax) * (ccy - ay) - (by - ay) * (ccx - ax) == 0.0:
            continue
        x0 = min(ax, bx, ccx)
        x1 = max(ax, bx, ccx)
        y0 = min(ay, by, ccy)
        y1 = max(ay, by, ccy)
        total += 0.5 * ((x1 - x0) + (y1 - y0))
        count += 1
        xmin = min(xmin, x0)
        xmax = max(xmax, x1)
        ymin = min(ymin, y0)
        ymax = max(ymax, y1)
    return BUILD_OK, cx, cy, total, count, xmin, xmax, ymin, ymax


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _exact_centre(lo, hi):  # pragma: no cover
    """The middle of [lo, hi] when subtracting it is exact for every number in between
    (Sterbenz: c / 2 <= x <= 2 c), else 0: the relative coordinates are then the file's
    exactly, and so is every query point inside the grid."""
    c = 0.5 * (lo + hi)
    if c > 0.0 and lo >= 0.5 * c and hi <= 2.0 * c:
        return c
    if c < 0.0 and hi <= 0.5 * c and lo >= 2.0 * c:
        return c
    return 0.0


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _tri_xy(v, ia, ib, ic, cx, cy):  # pragma: no cover
    """xy of the vertices ia, ib, ic relative to the centre (the same subtraction everywhere)."""
    return (
        v[ia, 0] - cx, v[ia, 1] - cy,
        v[ib, 0] - cx, v[ib, 1] - cy,
        v[ic, 0] - cx, v[ic, 1] - cy,
    )  # fmt: skip


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _tri_cells(ax, ay, bx, by, cx, cy, pad, gx0, gy0, inv_s, nx, ny):  # pragma: no cover
    """Cell range (i0, i1, j0, j1) of a triangle's padded box; i0 = -1 for a degenerate one."""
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


@njit(cache=True, nogil=True, error_model="numpy")
def grid_count(v, f, params, pad, keys, key_count, ref_count):  # pragma: no cover
    """One pass over the triangles: keys[t] = the cell of t's centroid (the storage order),
    key_count[c + 1] += triangles keyed to cell c, ref_count[c + 1] += triangles listed in
    cell c (every cell the padded box touches). Returns the number of list entries."""
    gx0, gy0, inv_s = params[P_GX0], params[P_GY0], params[P_INV_S]
    nx, ny = int(params[P_NX]), int(params[P_NY])
    cx, cy = params[P_CX], params[P_CY]
    third = 1.0 / 3.0
    refs = 0
    for t in range(f.shape[0]):
        ax, ay, bx, by, ccx, ccy = _tri_xy(v, f[t, 0], f[t, 1], f[t, 2], cx, cy)
        i = max(_cell_coord((ax + bx + ccx) * third, gx0, inv_s, nx), 0)
        j = max(_cell_coord((ay + by + ccy) * third, gy0, inv_s, ny), 0)
        keys[t] = j * nx + i
        key_count[j * nx + i + 1] += 1
        i0, i1, j0, j1 = _tri_cells(ax, ay, bx, by, ccx, ccy, pad, gx0, gy0, inv_s, nx, ny)
        if i0 < 0:
            continue
        for jj in range(j0, j1 + 1):
            for ii in range(i0, i1 + 1):
                ref_count[jj * nx + ii + 1] += 1
        refs += (i1 - i0 + 1) * (j1 - j0 + 1)
    return refs


@njit(cache=True, nogil=True, error_model="numpy", parallel=True)
def grid_sort_pack(f, keys, key_count, face_id, corners):  # pragma: no cover
    """face_id = the triangles sorted by key (a stable counting sort on grid_count's counts,
    which it consumes), then, on all threads, corners[3r : 3r + 3] = the vertex indices of
    triangle face_id[r]."""
    for k in range(key_count.shape[0] - 1):  # prefix sums: key_count[k] = first row of key k
        key_count[k + 1] += key_count[k]
    for t in range(keys.shape[0]):
        k = keys[t]
        face_id[key_count[k]] = t
        key_count[k] += 1
    for r in prange(face_id.shape[0]):
        t = face_id[r]
        corners[3 * r] = f[t, 0]
        corners[3 * r + 1] = f[t, 1]
        corners[3 * r + 2] = f[t, 2]


@njit(cache=True, nogil=True, error_model="numpy")
def grid_lists(verts, params, pad, ref_count, ints, wide):  # pragma: no cover
    """Fill the cells and lists of ``ints`` (layout in N_PARAMS's docstring) from its rows and
    grid_count's ref_count (consumed). Rows are visited in order, so every cell lists ascending
    rows and its base is its first one. Returns the largest row span of one cell (with wide
    False the uint16 offsets are only right when it is at most UINT16_SPAN). One thread: bands
    of cells on two threads measured no faster (the time is in scattered writes)."""
    gx0, gy0, inv_s = params[P_GX0], params[P_GY0], params[P_INV_S]
    nx, ny = int(params[P_NX]), int(params[P_NY])
    cx, cy = params[P_CX], params[P_CY]
    n = nx * ny + 1  # grid cells + the empty 'outside' cell
    corners = ints[int(params[P_CORNERS]) : int(params[P_IDS])]
    ids32 = ints[int(params[P_IDS]) :]
    ids16 = ids32.view(np.uint16)
    total = 0
    for c in range(n):  # interleaved (start, base) per cell; ref_count becomes the fill pointer
        cnt = ref_count[c + 1]
        ints[2 * c] = total
        ints[2 * c + 1] = 0
        ref_count[c] = total
        total += cnt
    ints[2 * n] = total
    ints[2 * n + 1] = 0
    span = 0
    for r in range(corners.shape[0] // 3):
        ax, ay, bx, by, ccx, ccy = _tri_xy(
            verts, corners[3 * r], corners[3 * r + 1], corners[3 * r + 2], cx, cy
        )
        i0, i1, j0, j1 = _tri_cells(ax, ay, bx, by, ccx, ccy, pad, gx0, gy0, inv_s, nx, ny)
        if i0 < 0:
            continue
        for jj in range(j0, j1 + 1):
            for ii in range(i0, i1 + 1):
                c = jj * nx + ii
                k = ref_count[c]
                ref_count[c] = k + 1
                if wide:
                    ids32[k] = r
                    continue
                if k == ints[2 * c]:
                    ints[2 * c + 1] = r
                off = r - ints[2 * c + 1]
                span = max(span, off)
                ids16[k] = off
    return span


SINGLE_LAYER = -(2**31)
"""The flag bit of a cell's base row (bit 31 of cells[2c + 1], set by grid_layers): no two of
the cell's triangles overlap seen from above (their xy interiors are disjoint), so a point
certainly inside one of them (vertical_hit_inside) is in no other and the search can stop."""
BASE_MASK = 2**31 - 1
"""cells[2c + 1] & BASE_MASK: the cell's base row without the SINGLE_LAYER bit."""


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _orient_sign(p1x, p1y, p2x, p2y, px, py, bound):  # pragma: no cover
    """The exact sign of _exact_edge_sign's edge function, by the rounded one where it is
    farther than ``bound`` from 0 (vertical_hit's bound: the same kind of expression over
    points of the grid), 0 for p at an end of the edge, else exactly."""
    d = (p2x - px) * (p1y - py) - (p2y - py) * (p1x - px)
    if d > bound:
        return 1
    if d < -bound:
        return -1
    if ((px == p1x) & (py == p1y)) | ((px == p2x) & (py == p2y)):
        return 0
    return _exact_edge_sign(p1x, p1y, p2x, p2y, px, py)


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _edge_separates(p1x, p1y, p2x, p2y, side, b, bound):  # pragma: no cover
    """Whether the three points b (6 floats) lie on the line p1 p2 or on its side away from
    ``side`` (the sign of the own triangle's third vertex)."""
    return (
        _orient_sign(p1x, p1y, p2x, p2y, b[0], b[1], bound) * side <= 0
        and _orient_sign(p1x, p1y, p2x, p2y, b[2], b[3], bound) * side <= 0
        and _orient_sign(p1x, p1y, p2x, p2y, b[4], b[5], bound) * side <= 0
    )


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _separated_by_edge_of(a, b, bound):  # pragma: no cover
    """Whether an edge of triangle a (6 floats: xy of its vertices) has all of b on its outer
    side or on it (a zero-area a has no interior: True)."""
    side = _orient_sign(a[0], a[1], a[2], a[3], a[4], a[5], bound)
    if side == 0:
        return True
    return (
        _edge_separates(a[0], a[1], a[2], a[3], side, b, bound)
        or _edge_separates(a[2], a[3], a[4], a[5], side, b, bound)
        or _edge_separates(a[4], a[5], a[0], a[1], side, b, bound)
    )


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _tri_of_row(verts, corners, r):  # pragma: no cover
    """xy of row r's three vertices (the caller's coordinates)."""
    ia = corners[3 * r]
    ib = corners[3 * r + 1]
    ic = corners[3 * r + 2]
    return verts[ia, 0], verts[ia, 1], verts[ib, 0], verts[ib, 1], verts[ic, 0], verts[ic, 1]


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _interiors_disjoint(a, b, bound):  # pragma: no cover
    """Whether the open xy triangles a and b (6 floats each) do not meet: exactly (their boxes
    apart, or a line through an edge of one of them separates them: two convex polygons with
    disjoint interiors always have such an edge)."""
    if (
        max(a[0], a[2], a[4]) <= min(b[0], b[2], b[4])
        or max(b[0], b[2], b[4]) <= min(a[0], a[2], a[4])
        or max(a[1], a[3], a[5]) <= min(b[1], b[3], b[5])
        or max(b[1], b[3], b[5]) <= min(a[1], a[3], a[5])
    ):
        return True
    return _separated_by_edge_of(a, b, bound) or _separated_by_edge_of(b, a, bound)


@njit(cache=True, nogil=True, error_model="numpy")
def grid_layers(verts, ints, params):  # pragma: no cover
    """Set the SINGLE_LAYER bit of every cell whose triangles are pairwise disjoint seen from
    above (and clear it elsewhere); returns the number of cells marked."""
    cells, (ids32, ids16, wide), _face_id, corners = _unpack(ints, params)
    n = int(params[P_NX]) * int(params[P_NY])
    return _layers_impl(verts, corners, cells, ids32, ids16, wide, n, params[P_BOUND])


@njit(cache=True, nogil=True, error_model="numpy", parallel=True)
def _layers_impl(verts, corners, cells, ids32, ids16, wide, n, bound):  # pragma: no cover
    marked = 0
    for c in prange(n):
        start = cells[2 * c]
        stop = cells[2 * c + 2]
        base = cells[2 * c + 1] & BASE_MASK
        single = True
        for k in range(start, stop):
            ra = ids32[k] if wide else base + ids16[k]
            a = _tri_of_row(verts, corners, ra)
            for j in range(k + 1, stop):
                rb = ids32[j] if wide else base + ids16[j]
                if not _interiors_disjoint(a, _tri_of_row(verts, corners, rb), bound):
                    single = False
                    break
            if not single:
                break
        cells[2 * c + 1] = (base | SINGLE_LAYER) if single else base
        marked += 1 if single else 0
    return marked


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _grid_cell(params, px, py):  # pragma: no cover
    """Index of the cell holding the relative point (px, py); the empty cell nx*ny outside."""
    nx = int(params[P_NX])
    ny = int(params[P_NY])
    i = _cell_coord(px, params[P_GX0], params[P_INV_S], nx)
    j = _cell_coord(py, params[P_GY0], params[P_INV_S], ny)
    if i < 0 or j < 0:
        return nx * ny
    return j * nx + i


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _row_hit(verts, corners, t, x, y, bound):  # pragma: no cover
    """vertical_hit_inside of row t's triangle (unsigned t: no wraparound on the corner reads).

    The edge functions take differences of the caller's coordinates (vertex - point): where the
    centre is used, (v - c) - (p - c) == v - p exactly (both subtractions are exact), so this
    is the centred computation without its two subtractions per vertex."""
    ia = corners[3 * t]
    ib = corners[3 * t + 1]
    ic = corners[3 * t + 2]
    return vertical_hit_inside(
        verts[ia, 0], verts[ia, 1], verts[ia, 2],
        verts[ib, 0], verts[ib, 1], verts[ib, 2],
        verts[ic, 0], verts[ic, 1], verts[ic, 2],
        x, y, bound,
    )  # fmt: skip


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _hit_list(
    verts, corners, face_id, ids, base, start, stop, x, y, z_ref, bound, single
):  # pragma: no cover
    """(z, row) of the highest hit <= z_ref among rows base + ids[start:stop] (row -1: none);
    equal heights: the lowest original face index face_id[row].

    ``single``: the rows are pairwise disjoint seen from above (SINGLE_LAYER), so a point
    certainly inside one of them is in no other: its hit is the answer (none above z_ref) and
    the rest is not tested. They are then visited last first: a cell lists its rows in storage
    order, the triangles whose centroid is in the cell after those of the cells before it, and
    it is those that mostly hold the cell's points (the others only reach in)."""
    best = -np.inf
    best_face = -1
    for j in range(stop - start):
        k = stop - 1 - j if single else start + j
        t = np.uint32(base + ids[k])
        hit, z, inside = _row_hit(verts, corners, t, x, y, bound)
        if single and inside:
            if z <= z_ref:
                return z, int(t)
            return -np.inf, -1
        if hit and z <= z_ref and (z > best or (z == best and face_id[t] < face_id[best_face])):
            best = z
            best_face = int(t)
    return best, best_face


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _grid_cell_hit(
    verts, corners, face_id, cells, ids, cell, x, y, z_ref, bound
):  # pragma: no cover
    """(z, row) of the highest hit <= z_ref among the cell's triangles (row -1: none)."""
    start = cells[2 * cell]
    stop = cells[2 * cell + 2]
    single = cells[2 * cell + 1] < 0
    ids32, ids16, wide = ids
    if wide:
        return _hit_list(verts, corners, face_id, ids32, 0, start, stop, x, y, z_ref, bound, single)
    base = cells[2 * cell + 1] & BASE_MASK
    return _hit_list(verts, corners, face_id, ids16, base, start, stop, x, y, z_ref, bound, single)


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _face_normal(verts, corners, t):  # pragma: no cover
    """Unit normal of row t's triangle with n_z > 0 (only called for hits, which have xy-area).
    The edges are differences of the stored coordinates: the centre cancels exactly."""
    ia = corners[3 * t]
    ib = corners[3 * t + 1]
    ic = corners[3 * t + 2]
    e1x = verts[ib, 0] - verts[ia, 0]
    e1y = verts[ib, 1] - verts[ia, 1]
    e1z = verts[ib, 2] - verts[ia, 2]
    e2x = verts[ic, 0] - verts[ia, 0]
    e2y = verts[ic, 1] - verts[ia, 1]
    e2z = verts[ic, 2] - verts[ia, 2]
    nx = e1y * e2z - e1z * e2y
    ny = e1z * e2x - e1x * e2z
    nz = e1x * e2y - e1y * e2x
    if nz < 0.0:
        return unit_vector(-nx, -ny, -nz)
    return unit_vector(nx, ny, nz)


GRID_QUERY_SIGNATURE = (
    "Tuple((float64, float64, float64, float64, int64))"
    "(float64[::1], float64[:, ::1], float64, float64, float64)"
)
"""grid_query's one compiled signature: numba then converts int (and float32) arguments itself
(Surface.ground needs no float() calls) and refuses others with a TypeError, compiling nothing
new. It is compiled without numba's reference counting (the private ``_nrt=False``): its views
of the buffer need none (the caller holds the arrays), and counting them cost two thirds of a
query (atomic operations, on a counter both of the tick's threads share)."""


@njit(GRID_QUERY_SIGNATURE, cache=True, nogil=True, error_model="numpy", **_UNCOUNTED)
def grid_query(buf, verts, x, y, z_ref):  # pragma: no cover
    """One ground query at the world point (x, y): (z, nx, ny, nz, face). buf is the index's
    one float64 buffer [params | ints] (GridIndex._allocate), verts its (n, 3) vertices."""
    params = buf[:N_PARAMS]
    ints = buf[N_PARAMS:].view(np.int32)
    cells, tri_ids, face_id, corners = _unpack(ints, params)
    cell = _grid_cell(params, x - params[P_CX], y - params[P_CY])
    base = cells[2 * cell + 1] & BASE_MASK
    if cells[2 * cell] < cells[2 * cell + 2] and not tri_ids[2]:
        # a cell's first entry is its base row (offset 0): load that row, its first vertex and
        # its face id now, while the list is still on its way from memory (dependent cache
        # misses overlap). The branch is never taken (vertices are finite, indices >= 0), so
        # the loads cost nothing.
        if verts[corners[3 * base], 2] != verts[corners[3 * base], 2] or face_id[base] < 0:
            return np.nan, np.nan, np.nan, np.nan, -1
    z, f = _grid_cell_hit(
        verts, corners, face_id, cells, tri_ids, cell, x, y, z_ref, params[P_BOUND]
    )
    if f < 0:
        return np.nan, np.nan, np.nan, np.nan, -1
    nx, ny, nz = _face_normal(verts, corners, f)
    return z, nx, ny, nz, face_id[f]


GRID_GROUND_SIGNATURE = (
    "Tuple((float64, float64, float64, float64, int64))"
    "(float64[::1], float64[:, ::1], float64, float64, float64, int64)"
)
"""grid_ground's one compiled signature."""


@njit(GRID_GROUND_SIGNATURE, cache=True, nogil=True, error_model="numpy", **_UNCOUNTED)
def grid_ground(buf, verts, x, y, z_ref, hint):  # pragma: no cover
    """grid_query's answer for the motion kernel: (z, nx, ny, nz, row), ``row`` the index's row
    of the face (-1: none), tried first as the next call's ``hint`` (any int: a walker's face
    of its last query).

    The hint's row is the answer when the point is certainly inside it (vertical_hit_inside)
    and the point's cell is SINGLE_LAYER: every triangle holding the point is listed in that
    cell, and no two of those overlap, so no other holds it. The same z (vertical_hit's
    arithmetic on the same row) and normal as the full query, which answers otherwise. A
    walker's point moves a few centimetres a frame over metre-sized triangles: the hint is
    mostly right, and its test costs two dependent reads (its corners, their vertices) instead
    of four (the cell, its list, the corners, the vertices)."""
    params = buf[:N_PARAMS]
    ints = buf[N_PARAMS:].view(np.int32)
    cells, tri_ids, face_id, corners = _unpack(ints, params)
    cell = _grid_cell(params, x - params[P_CX], y - params[P_CY])
    bound = params[P_BOUND]
    if cells[2 * cell + 1] < 0 and 0 <= hint < face_id.shape[0]:
        t = np.uint32(hint)
        ia = corners[3 * t]
        ib = corners[3 * t + 1]
        ic = corners[3 * t + 2]
        _, z, inside = vertical_hit_inside(
            verts[ia, 0], verts[ia, 1], verts[ia, 2],
            verts[ib, 0], verts[ib, 1], verts[ib, 2],
            verts[ic, 0], verts[ic, 1], verts[ic, 2],
            x, y, bound,
        )  # fmt: skip
        if inside:
            if not z <= z_ref:
                return np.nan, np.nan, np.nan, np.nan, -1
            nx, ny, nz = _face_normal(verts, corners, t)
            return z, nx, ny, nz, hint
    z, f = _grid_cell_hit(verts, corners, face_id, cells, tri_ids, cell, x, y, z_ref, bound)
    if f < 0:
        return np.nan, np.nan, np.nan, np.nan, -1
    nx, ny, nz = _face_normal(verts, corners, f)
    return z, nx, ny, nz, f


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _prefetch_ahead(verts_flat, corners, cells, ids16, params, xs, ys, k):  # pragma: no cover
    """The three prefetch stages of CELL_AHEAD's docstring, for the batch xs, ys at point k
    (in wide mode the list's line is a guess: a hint only)."""
    n = xs.shape[0]
    cx = params[P_CX]
    cy = params[P_CY]
    if k + CELL_AHEAD < n:
        c = _grid_cell(params, xs[k + CELL_AHEAD] - cx, ys[k + CELL_AHEAD] - cy)
        prefetch_read(cells, 2 * c)
    if k + ROWS_AHEAD < n:
        c = _grid_cell(params, xs[k + ROWS_AHEAD] - cx, ys[k + ROWS_AHEAD] - cy)
        if cells[2 * c] < cells[2 * c + 2]:
            prefetch_read(corners, 3 * (cells[2 * c + 1] & BASE_MASK))
            prefetch_read(ids16, cells[2 * c])
    if k + VERTS_AHEAD < n:
        c = _grid_cell(params, xs[k + VERTS_AHEAD] - cx, ys[k + VERTS_AHEAD] - cy)
        if cells[2 * c] < cells[2 * c + 2]:
            b = cells[2 * c + 1] & BASE_MASK
            prefetch_read(verts_flat, 3 * corners[3 * b])
            prefetch_read(verts_flat, 3 * corners[3 * b + 2])


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _grid_point_to(
    verts, corners, face_id, cells, tri_ids, params, x, y, z_ref, oz, on, of, i
):  # pragma: no cover
    """Ground under (x, y) at or below z_ref, written to slot i of oz, on, of."""
    cell = _grid_cell(params, x - params[P_CX], y - params[P_CY])
    z, f = _grid_cell_hit(
        verts, corners, face_id, cells, tri_ids, cell, x, y, z_ref, params[P_BOUND]
    )
    if f >= 0:
        nx, ny, nz = _face_normal(verts, corners, f)
        oz[i] = z
        on[i, 0] = nx
        on[i, 1] = ny
        on[i, 2] = nz
        of[i] = face_id[f]
    else:
        oz[i] = np.nan
        on[i, 0] = np.nan
        on[i, 1] = np.nan
        on[i, 2] = np.nan
        of[i] = -1


@njit(cache=True, nogil=True, error_model="numpy")
def grid_batch_parallel(verts, ints, params, xs, ys, zr, oz, on, of):  # pragma: no cover
    """Ground for every point (world coordinates), in input order, on numba's threads."""
    cells, (ids32, ids16, wide), face_id, corners = _unpack(ints, params)
    _parallel_impl(
        verts, corners, cells, ids32, ids16, wide, face_id, params, xs, ys, zr, oz, on, of
    )


# the parallel loops take the unpacked views as arguments: numba's parfor pass cannot analyse
# the .view() inside _unpack
@njit(cache=True, nogil=True, error_model="numpy", parallel=True)
def _parallel_impl(
    verts, corners, cells, ids32, ids16, wide, face_id, params, xs, ys, zr, oz, on, of
):  # pragma: no cover
    tri_ids = (ids32, ids16, wide)
    flat = verts.reshape(-1)
    for i in prange(xs.shape[0]):
        _prefetch_ahead(flat, corners, cells, ids16, params, xs, ys, i)
        _grid_point_to(
            verts, corners, face_id, cells, tri_ids, params, xs[i], ys[i], zr[i], oz, on, of, i
        )


@njit(cache=True, nogil=True, error_model="numpy", parallel=True)
def grid_bucket(
    params, xs, ys, zr, tile_cells, n_chunks, xs_s, ys_s, zr_s, idx
):  # pragma: no cover
    """The points grouped by tiles of tile_cells x tile_cells grid cells, copied into the
    contiguous arrays xs_s, ys_s, zr_s and idx (original index); points outside come first.

    A counting sort over few buckets, in n_chunks independent parts (one per thread): each
    part counts its keys, one prefix sum over (key, part) gives every part its own slots."""
    n = xs.shape[0]
    nx = int(params[P_NX])
    ny = int(params[P_NY])
    cx, cy = params[P_CX], params[P_CY]
    gx0, gy0, inv_s = params[P_GX0], params[P_GY0], params[P_INV_S]
    tiles_x = (nx + tile_cells - 1) // tile_cells
    tiles_y = (ny + tile_cells - 1) // tile_cells
    n_keys = tiles_x * tiles_y + 1
    keys = np.empty(n, dtype=np.int32)
    chunk = (n + n_chunks - 1) // n_chunks
    counts = np.zeros((n_chunks, n_keys), dtype=np.int64)
    for c in prange(n_chunks):
        for i in range(c * chunk, min(n, (c + 1) * chunk)):
            ci = _cell_coord(xs[i] - cx, gx0, inv_s, nx)
            cj = _cell_coord(ys[i] - cy, gy0, inv_s, ny)
            k = 0
            if ci >= 0 and cj >= 0:
                k = (cj // tile_cells) * tiles_x + ci // tile_cells + 1
            keys[i] = k
            counts[c, k] += 1
    total = 0
    for k in range(n_keys):
        for c in range(n_chunks):
            m = counts[c, k]
            counts[c, k] = total
            total += m
    for c in prange(n_chunks):
        for i in range(c * chunk, min(n, (c + 1) * chunk)):
            k = keys[i]
            p = counts[c, k]
            counts[c, k] = p + 1
            xs_s[p] = xs[i]
            ys_s[p] = ys[i]
            zr_s[p] = zr[i]
            idx[p] = i


@njit(cache=True, nogil=True, error_model="numpy")
def grid_batch_scatter(verts, ints, params, xs, ys, zr, idx, oz, on, of):  # pragma: no cover
    """Ground for contiguous (grouped) points; result k goes to slot idx[k]."""
    cells, (ids32, ids16, wide), face_id, corners = _unpack(ints, params)
    _scatter_impl(
        verts, corners, cells, ids32, ids16, wide, face_id, params, xs, ys, zr, idx, oz, on, of
    )


@njit(cache=True, nogil=True, error_model="numpy", parallel=True)
def _scatter_impl(
    verts, corners, cells, ids32, ids16, wide, face_id, params, xs, ys, zr, idx, oz, on, of
):  # pragma: no cover
    tri_ids = (ids32, ids16, wide)
    n = xs.shape[0]
    flat_n = on.reshape(-1)
    flat_v = verts.reshape(-1)
    for k in prange(n):
        if k + CELL_AHEAD < n:  # the result slots: scattered writes
            j = idx[k + CELL_AHEAD]
            prefetch_write(oz, j)
            prefetch_write(flat_n, 3 * j)
            prefetch_write(of, j)
        _prefetch_ahead(flat_v, corners, cells, ids16, params, xs, ys, k)
        _grid_point_to(
            verts, corners, face_id, cells, tri_ids, params, xs[k], ys[k], zr[k], oz, on, of,
            idx[k],
        )  # fmt: skip
