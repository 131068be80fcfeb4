"""Compiled (numba) kernels for the ground-query indexes. Private: use HeightfieldIndex/GridIndex.

Importing this module imports numba but compiles nothing; each kernel compiles on its first call
(or loads from numba's on-disk cache, ``cache=True``). The indexes import it lazily so that
``import surfwalk.surface`` stays cheap.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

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
