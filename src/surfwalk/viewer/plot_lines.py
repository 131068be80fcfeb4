"""The plots' lines from the History's rings in one compiled pass (viewer/plots.py draws them).

Numba, not numpy: the pass runs right after the scene's software rasteriser has taken the CPU's
caches, where each of the 30-odd small numpy calls it replaces cost several microseconds.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numpy.typing import NDArray

#: Kinds of plot range: [0, 1]; around the data (a nice span from a multiple of it); from 0 to a
#: nice ceiling of the data.
RANGE_UNIT, RANGE_AROUND, RANGE_FROM_ZERO = 0, 1, 2


@numba.njit(cache=True)
def nice_ceiling(x: float) -> float:
    """The smallest 1, 2 or 5 x 10^k >= x (x > 0); 1 for x <= 0 or not finite."""
    if not (math.isfinite(x) and x > 0.0):
        return 1.0
    k = math.floor(math.log10(x))
    for m in (1.0, 2.0, 5.0, 10.0):
        if m * 10.0**k >= x * (1.0 - 1e-12):
            return m * 10.0**k
    return 10.0 ** (k + 1)


@numba.njit(cache=True)
def plot_range(kind: int, lo: float, hi: float) -> tuple[float, float]:
    """The range of a plot of this kind with data from ``lo`` to ``hi`` (not finite: none)."""
    if kind == RANGE_UNIT or not (math.isfinite(lo) and math.isfinite(hi)):
        return 0.0, 1.0
    if kind == RANGE_AROUND:
        span = nice_ceiling(max(hi - lo, 1e-3))
        base = math.floor(lo / span) * span
        return base, base + 2.0 * span if hi > base + span else base + span
    return 0.0, nice_ceiling(hi)


@numba.njit(cache=True)
def fill_lines(
    t: NDArray[np.float64],
    v: NDArray[np.float64],
    heads: NDArray[np.int64],
    seconds: NDArray[np.float64],
    now: float,
    row_plot: NDArray[np.int64],
    kinds: NDArray[np.int64],
    geometry: NDArray[np.float64],
    rgba: NDArray[np.float32],
    ranges: NDArray[np.float64],
    points: NDArray[np.float32],
    segments: NDArray[np.uint32],
) -> int:
    """Fill ``ranges`` (plots, 2), ``points`` (rows x size, 6) and ``segments`` (M, 2) from the
    rings ``t``, ``v`` (rows, size; row r's newest sample at column heads[r], its window the last
    seconds[r] s before ``now``); per row its plot, and (right, px per s, bottom, height) in
    ``geometry`` (rows, 4); per plot its range kind. Returns M, the segments drawn: those with
    both ends sampled, finite and in the window."""
    rows, size = t.shape
    lo = np.empty(len(kinds))
    hi = np.empty(len(kinds))
    lo[:] = np.inf
    hi[:] = -np.inf
    for r in range(rows):
        start, p = now - seconds[r], row_plot[r]
        for k in range(size):
            x = v[r, k]
            if t[r, k] >= start and math.isfinite(x):
                lo[p] = min(lo[p], x)
                hi[p] = max(hi[p], x)
    for p in range(len(kinds)):
        ranges[p, 0], ranges[p, 1] = plot_range(kinds[p], lo[p], hi[p])
    m = 0
    for r in range(rows):
        p = row_plot[r]
        right, per_s, bottom, height = (
            geometry[r, 0],
            geometry[r, 1],
            geometry[r, 2],
            geometry[r, 3],
        )
        r_lo = ranges[p, 0]
        scale = height / (ranges[p, 1] - r_lo)
        start = now - seconds[r]
        previous = False
        for j in range(size):
            k = (heads[r] + 1 + j) % size  # oldest first
            i = r * size + j
            tk, x = t[r, k], v[r, k]
            ok = tk >= start and math.isfinite(x)
            points[i, 0] = (tk - now) * per_s + right if ok else right
            points[i, 1] = bottom + (r_lo - x) * scale if ok else bottom
            for c in range(4):
                points[i, 2 + c] = rgba[r, c]
            if ok and previous:
                segments[m, 0], segments[m, 1] = i - 1, i
                m += 1
            previous = ok
    return m
