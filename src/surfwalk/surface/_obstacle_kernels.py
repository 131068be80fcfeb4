"""Compiled (numba) kernels of the obstacle index: the non-walkable triangles near a point.

Public for compiled callers (motion's kernels call them from their own ``@njit`` code); Python
code uses :class:`surfwalk.surface.obstacles.ObstacleIndex`. The index is one float64 array,
``buf`` (``ObstacleIndex.buf``), so a compiled caller needs one argument for it::

    n = obstacles_near(buf, x, y, z, radius, out_face, out_point)
        # buf: float64 (ObstacleIndex.buf); x, y, z: float (world, m); radius: float (m);
        # out_face: int64 (cap,); out_point: float64 (cap, 3) (or larger)
        # -> int: the number of obstacle triangles whose closest point is within `radius` of
        #    (x, y, z) (distance <= radius, 3-D). The first min(n, cap) are written: face index
        #    into Surface.faces and the closest point on that triangle (world coordinates), in
        #    a fixed order (by grid cell, then by storage row); n > cap means the buffers were
        #    too small (nothing is lost: call again with bigger ones).
    d, qx, qy, qz, face = obstacle_nearest(buf, x, y, z, radius)
        # the nearest obstacle triangle within `radius` (ties: the lowest face index);
        # (inf, nan, nan, nan, -1) when there is none.

Both are thread-safe (no scratch state: call them from ``prange`` loops) and treat NaN
arguments as "nothing near". A triangle is found through the same kind of uniform XY grid as the
ground index (every cell its xy bounding box touches lists it, vertical walls included); a query
visits the cells of the square ``[x - r, x + r] x [y - r, y + r]`` and reports each triangle once
(from the first of its cells in that square).

Numba's on-disk cache tracks only the file a kernel is defined in: a cached kernel in another file
that calls these keeps the machine code it was compiled with when this file changes. After editing
this file, delete the callers' cache files (``find src -name '*.nbi' -delete``, or touch the
caller's file). CI starts from a clean checkout, so it always compiles the current code.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

# params at the start of buf: the grid (corner relative to the centre, 1 / cell size, cells),
# the centre subtracted from every stored x and y, the triangle count, the padding, and where
# the int32 parts start (counted in int32 slots from the start of the ints view)
(O_GX0, O_GY0, O_INV_S, O_NX, O_NY, O_CX, O_CY, O_K, O_PAD, O_FACE, O_LIST) = range(11)
O_PARAMS = 11
"""buf = [params (O_PARAMS) | tri (k, 9): (ax, ay, az, bx, by, bz, cx, cy, cz), x and y
relative to the centre | int32 view: cells (nx*ny + 1 starts) | face (k) | lists]."""


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _coord(v, g0, inv_s, n):  # pragma: no cover
    """Cell coordinate of v along one axis, clamped to [0, n - 1] (monotone in v)."""
    f = (v - g0) * inv_s
    if not f >= 0.0:
        return 0
    if f >= n:
        return n - 1
    return int(f)


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _views(buf):  # pragma: no cover
    """(params, tri, cells, face, lists) views of the buffer."""
    params = buf[:O_PARAMS]
    k = int(params[O_K])
    tri = buf[O_PARAMS : O_PARAMS + 9 * k].reshape((k, 9))
    ints = buf[O_PARAMS + 9 * k :].view(np.int32)
    fo = int(params[O_FACE])
    lo = int(params[O_LIST])
    return params, tri, ints[:fo], ints[fo:lo], ints[lo:]


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _tri_box_cells(tri, r, g0x, g0y, inv_s, nx, ny):  # pragma: no cover
    """(i0, i1, j0, j1): the cells of row r's xy bounding box."""
    x0 = min(tri[r, 0], tri[r, 3], tri[r, 6])
    x1 = max(tri[r, 0], tri[r, 3], tri[r, 6])
    y0 = min(tri[r, 1], tri[r, 4], tri[r, 7])
    y1 = max(tri[r, 1], tri[r, 4], tri[r, 7])
    return (
        _coord(x0, g0x, inv_s, nx),
        _coord(x1, g0x, inv_s, nx),
        _coord(y0, g0y, inv_s, ny),
        _coord(y1, g0y, inv_s, ny),
    )


@njit(cache=True, nogil=True, error_model="numpy")
def obstacle_build(buf):  # pragma: no cover
    """Fill the cells, faces-in-cells lists of buf from its params and tri (face ids are written
    by the caller). Two passes: count per cell, then prefix sums and fill."""
    params, tri, cells, _face, lists = _views(buf)
    g0x, g0y, inv_s = params[O_GX0], params[O_GY0], params[O_INV_S]
    nx, ny = int(params[O_NX]), int(params[O_NY])
    cells[:] = 0
    for r in range(tri.shape[0]):
        i0, i1, j0, j1 = _tri_box_cells(tri, r, g0x, g0y, inv_s, nx, ny)
        for j in range(j0, j1 + 1):
            for i in range(i0, i1 + 1):
                cells[j * nx + i + 1] += 1
    for c in range(nx * ny):
        cells[c + 1] += cells[c]
    fill = cells[:-1].copy()
    for r in range(tri.shape[0]):
        i0, i1, j0, j1 = _tri_box_cells(tri, r, g0x, g0y, inv_s, nx, ny)
        for j in range(j0, j1 + 1):
            for i in range(i0, i1 + 1):
                c = j * nx + i
                lists[fill[c]] = r
                fill[c] += 1


@njit(cache=True, nogil=True, error_model="numpy")
def obstacle_count_refs(tri, gx0, gy0, inv_s, nx, ny):  # pragma: no cover
    """Number of list entries the rows of tri need in a grid (to size the buffer)."""
    total = 0
    for r in range(tri.shape[0]):
        i0, i1, j0, j1 = _tri_box_cells(tri, r, gx0, gy0, inv_s, nx, ny)
        total += (i1 - i0 + 1) * (j1 - j0 + 1)
    return total


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def closest_on_triangle(px, py, pz, ax, ay, az, bx, by, bz, cx, cy, cz):  # pragma: no cover
    """The point of triangle ABC closest to P (Ericson, Real-Time Collision Detection, 5.1.5).

    Triangles of (nearly) zero area fall back to the nearest point of their three edges."""
    abx, aby, abz = bx - ax, by - ay, bz - az
    acx, acy, acz = cx - ax, cy - ay, cz - az
    apx, apy, apz = px - ax, py - ay, pz - az
    d1 = abx * apx + aby * apy + abz * apz
    d2 = acx * apx + acy * apy + acz * apz
    if d1 <= 0.0 and d2 <= 0.0:
        return ax, ay, az
    bpx, bpy, bpz = px - bx, py - by, pz - bz
    d3 = abx * bpx + aby * bpy + abz * bpz
    d4 = acx * bpx + acy * bpy + acz * bpz
    if d3 >= 0.0 and d4 <= d3:
        return bx, by, bz
    vc = d1 * d4 - d3 * d2
    if vc <= 0.0 and d1 >= 0.0 and d3 <= 0.0 and d1 - d3 > 0.0:
        t = d1 / (d1 - d3)
        return ax + t * abx, ay + t * aby, az + t * abz
    cpx, cpy, cpz = px - cx, py - cy, pz - cz
    d5 = abx * cpx + aby * cpy + abz * cpz
    d6 = acx * cpx + acy * cpy + acz * cpz
    if d6 >= 0.0 and d5 <= d6:
        return cx, cy, cz
    vb = d5 * d2 - d1 * d6
    if vb <= 0.0 and d2 >= 0.0 and d6 <= 0.0 and d2 - d6 > 0.0:
        t = d2 / (d2 - d6)
        return ax + t * acx, ay + t * acy, az + t * acz
    va = d3 * d6 - d5 * d4
    e1 = d4 - d3
    e2 = d5 - d6
    if va <= 0.0 and e1 >= 0.0 and e2 >= 0.0 and e1 + e2 > 0.0:
        t = e1 / (e1 + e2)
        return bx + t * (cx - bx), by + t * (cy - by), bz + t * (cz - bz)
    s = va + vb + vc
    if s > 0.0 and math.isfinite(s):
        v = vb / s
        w = vc / s
        return ax + abx * v + acx * w, ay + aby * v + acy * w, az + abz * v + acz * w
    # rounding left no region (a sliver): the nearest point of the edges
    qx, qy, qz, dq = _closest_on_segment(px, py, pz, ax, ay, az, bx, by, bz)
    rx, ry, rz, dr = _closest_on_segment(px, py, pz, bx, by, bz, cx, cy, cz)
    if dr < dq:
        qx, qy, qz, dq = rx, ry, rz, dr
    rx, ry, rz, dr = _closest_on_segment(px, py, pz, cx, cy, cz, ax, ay, az)
    if dr < dq:
        qx, qy, qz = rx, ry, rz
    return qx, qy, qz


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _closest_on_segment(px, py, pz, ax, ay, az, bx, by, bz):  # pragma: no cover
    """(qx, qy, qz, squared distance) of the point of segment AB closest to P."""
    dx, dy, dz = bx - ax, by - ay, bz - az
    ll = dx * dx + dy * dy + dz * dz
    t = 0.0
    if ll > 0.0:
        t = ((px - ax) * dx + (py - ay) * dy + (pz - az) * dz) / ll
        t = min(max(t, 0.0), 1.0)
    qx, qy, qz = ax + t * dx, ay + t * dy, az + t * dz
    return qx, qy, qz, (px - qx) ** 2 + (py - qy) ** 2 + (pz - qz) ** 2


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _row_closest(tri, r, px, py, pz):  # pragma: no cover
    """(qx, qy, qz, squared distance) of the point of row r closest to (px, py, pz)."""
    qx, qy, qz = closest_on_triangle(
        px, py, pz,
        tri[r, 0], tri[r, 1], tri[r, 2],
        tri[r, 3], tri[r, 4], tri[r, 5],
        tri[r, 6], tri[r, 7], tri[r, 8],
    )  # fmt: skip
    return qx, qy, qz, (px - qx) ** 2 + (py - qy) ** 2 + (pz - qz) ** 2


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _query_cells(params, px, py, radius):  # pragma: no cover
    """(qi0, qi1, qj0, qj1, ok) of the cells the query square covers; ok False: none."""
    g0x, g0y, inv_s = params[O_GX0], params[O_GY0], params[O_INV_S]
    nx, ny = int(params[O_NX]), int(params[O_NY])
    # pad: the rounding of px +- radius must not lose a cell (relative to the numbers involved)
    pad = params[O_PAD] + 4e-16 * (abs(px) + abs(py) + radius)
    lo_x, hi_x = px - radius - pad, px + radius + pad
    lo_y, hi_y = py - radius - pad, py + radius + pad
    x_end = g0x + nx / inv_s
    y_end = g0y + ny / inv_s
    ok = (
        params[O_K] > 0
        and radius >= 0.0
        and hi_x >= g0x
        and lo_x <= x_end
        and hi_y >= g0y
        and lo_y <= y_end
    )
    return (
        _coord(lo_x, g0x, inv_s, nx),
        _coord(hi_x, g0x, inv_s, nx),
        _coord(lo_y, g0y, inv_s, ny),
        _coord(hi_y, g0y, inv_s, ny),
        ok,
    )


@njit(cache=True, nogil=True, error_model="numpy")
def obstacles_near(buf, x, y, z, radius, out_face, out_point):  # pragma: no cover
    """Obstacle triangles within `radius` (m) of the world point (x, y, z); see the module
    docstring. Returns their number; writes the first len(out_face) of them."""
    params, tri, cells, face, lists = _views(buf)
    px = x - params[O_CX]
    py = y - params[O_CY]
    if not (math.isfinite(px) and math.isfinite(py) and math.isfinite(z)) or radius != radius:
        return 0
    qi0, qi1, qj0, qj1, ok = _query_cells(params, px, py, radius)
    if not ok:
        return 0
    g0x, g0y, inv_s = params[O_GX0], params[O_GY0], params[O_INV_S]
    nx, ny = int(params[O_NX]), int(params[O_NY])
    r2 = radius * radius
    cap = min(out_face.shape[0], out_point.shape[0])
    n = 0
    for j in range(qj0, qj1 + 1):
        for i in range(qi0, qi1 + 1):
            c = j * nx + i
            for k in range(cells[c], cells[c + 1]):
                r = lists[k]
                ti0, _ti1, tj0, _tj1 = _tri_box_cells(tri, r, g0x, g0y, inv_s, nx, ny)
                if max(ti0, qi0) != i or max(tj0, qj0) != j:
                    continue  # reported from another cell of the square
                qx, qy, qz, d2 = _row_closest(tri, r, px, py, z)
                if d2 <= r2:
                    if n < cap:
                        out_face[n] = face[r]
                        out_point[n, 0] = qx + params[O_CX]
                        out_point[n, 1] = qy + params[O_CY]
                        out_point[n, 2] = qz
                    n += 1
    return n


@njit(cache=True, nogil=True, error_model="numpy")
def obstacle_nearest(buf, x, y, z, radius):  # pragma: no cover
    """(distance, qx, qy, qz, face) of the nearest obstacle triangle within `radius` of the
    world point (x, y, z) (ties: the lowest face index); (inf, nan, nan, nan, -1) for none."""
    params, tri, cells, face, lists = _views(buf)
    px = x - params[O_CX]
    py = y - params[O_CY]
    best = np.inf
    bx = by = bz = np.nan
    bf = -1
    if not (math.isfinite(px) and math.isfinite(py) and math.isfinite(z)) or radius != radius:
        return best, bx, by, bz, bf
    qi0, qi1, qj0, qj1, ok = _query_cells(params, px, py, radius)
    if not ok:
        return best, bx, by, bz, bf
    nx = int(params[O_NX])
    r2 = radius * radius
    best2 = np.inf
    for j in range(qj0, qj1 + 1):
        for i in range(qi0, qi1 + 1):
            c = j * nx + i
            for k in range(cells[c], cells[c + 1]):
                r = lists[k]
                qx, qy, qz, d2 = _row_closest(tri, r, px, py, z)
                if d2 <= r2 and (d2 < best2 or (d2 == best2 and face[r] < bf)):
                    best2 = d2
                    bx, by, bz = qx + params[O_CX], qy + params[O_CY], qz
                    bf = face[r]
    if bf >= 0:
        best = math.sqrt(best2)
    return best, bx, by, bz, bf
