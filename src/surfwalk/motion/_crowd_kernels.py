"""Compiled kernels of the Crowd (numba, cache=True): one loop each over walkers.

Each mirrors the Walker's numpy / pose code operation for operation (same formulas, same order), so a
crowd and separate Walkers agree to ~1e-15. Every kernel comes twice: ``*_serial`` and
``*_parallel`` (prange over walkers, both cores); :func:`pick` chooses by batch size, since starting
the thread pool costs more than a small batch (and much more when the machine is busy).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numba

#: Batches at least this large (walkers) use the parallel kernels.
PARALLEL_MIN_WALKERS = 8192

# The lecture's constants, as literals numba can fold (interpolation.py names them):
# LECTURE_POSITION_FACTOR = 0.08, LECTURE_SLERP_FACTOR = 0.25, LECTURE_STOP_DISTANCE = 0.01,
# LECTURE_STOP_QUAT_DISTANCE = 0.01, LECTURE_FPS = 60.0; pose.SLERP_LERP_THRESHOLD = 1e-6.
_POS_FACTOR = 0.08
_SLERP_FACTOR = 0.25
_STOP_DIST = 0.01
_STOP_QUAT = 0.01
_FPS = 60.0
_LERP_BELOW_SIN = 1e-6


def pick(serial: Callable[..., Any], parallel: Callable[..., Any], n: int) -> Callable[..., Any]:
    """The parallel kernel for n >= PARALLEL_MIN_WALKERS, else the serial one."""
    return parallel if n >= PARALLEL_MIN_WALKERS else serial


@numba.njit(cache=True, inline="always")
def _slerp_into(a: Any, b: Any, t: float, out: Any) -> None:
    """pose.slerp(a[0:4], b[0:4], t) written into out[0:4]; out may be a."""
    na = math.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2] + a[3] * a[3])
    nb = math.sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2] + b[3] * b[3])
    a0, a1, a2, a3 = a[0] / na, a[1] / na, a[2] / na, a[3] / na
    b0, b1, b2, b3 = b[0] / nb, b[1] / nb, b[2] / nb, b[3] / nb
    d = a0 * b0 + a1 * b1 + a2 * b2 + a3 * b3
    if d < 0.0:
        b0, b1, b2, b3, d = -b0, -b1, -b2, -b3, -d
    d = min(1.0, d)
    theta = math.acos(d)
    s = math.sin(theta)
    if s < _LERP_BELOW_SIN:
        r0 = a0 + (b0 - a0) * t
        r1 = a1 + (b1 - a1) * t
        r2 = a2 + (b2 - a2) * t
        r3 = a3 + (b3 - a3) * t
    else:
        wa = math.sin((1.0 - t) * theta) / s
        wb = math.sin(t * theta) / s
        r0 = wa * a0 + wb * b0
        r1 = wa * a1 + wb * b1
        r2 = wa * a2 + wb * b2
        r3 = wa * a3 + wb * b3
    n = math.sqrt(r0 * r0 + r1 * r1 + r2 * r2 + r3 * r3)
    out[0], out[1], out[2], out[3] = r0 / n, r1 / n, r2 / n, r3 / n


@numba.njit(cache=True, inline="always")
def _fractions(mode: int, dt: float, rate: float) -> tuple[float, float]:
    """interpolation.segment_fractions: mode 0 none, 1 linear, 2 exponential."""
    if mode == 0:
        return 1.0, 1.0
    if mode == 1:
        v = min(max(dt * rate, 0.0), 1.0)
        return v, v
    e = _FPS * max(dt, 0.0)
    return 1.0 - (1.0 - _POS_FACTOR) ** e, 1.0 - (1.0 - _SLERP_FACTOR) ** e


@numba.njit(cache=True, inline="always")
def _segment_pose(
    i: int, t: float, mode: int, rate: float, t0: Any, p0: Any, q0: Any, pt: Any, qt: Any,
    out_p: Any, out_q: Any,
) -> None:  # fmt: skip
    vp, vq = _fractions(mode, t - t0[i], rate)
    for c in range(3):
        out_p[c] = p0[i, c] + (pt[i, c] - p0[i, c]) * vp
    _slerp_into(q0[i], qt[i], vq, out_q)


@numba.njit(cache=True)
def segment_pose_at_serial(
    idx: Any, t: Any, mode: int, rate: float, t0: Any, p0: Any, q0: Any, pt: Any, qt: Any,
    out_p: Any, out_q: Any,
) -> None:  # fmt: skip
    """out[j] = pose of walker idx[j]'s time-based segment at time t[j]."""
    for j in range(idx.shape[0]):
        _segment_pose(idx[j], t[j], mode, rate, t0, p0, q0, pt, qt, out_p[j], out_q[j])


@numba.njit(cache=True, parallel=True)
def segment_pose_at_parallel(
    idx: Any, t: Any, mode: int, rate: float, t0: Any, p0: Any, q0: Any, pt: Any, qt: Any,
    out_p: Any, out_q: Any,
) -> None:  # fmt: skip
    """out[j] = pose of walker idx[j]'s time-based segment at time t[j]."""
    for j in numba.prange(idx.shape[0]):
        _segment_pose(idx[j], t[j], mode, rate, t0, p0, q0, pt, qt, out_p[j], out_q[j])


@numba.njit(cache=True)
def advance_time_based_serial(
    t: float, mode: int, rate: float, t0: Any, p0: Any, q0: Any, pt: Any, qt: Any,
    cur_p: Any, cur_q: Any,
) -> None:  # fmt: skip
    """Every walker's current pose = its segment pose at time t."""
    for i in range(t0.shape[0]):
        _segment_pose(i, t, mode, rate, t0, p0, q0, pt, qt, cur_p[i], cur_q[i])


@numba.njit(cache=True, parallel=True)
def advance_time_based_parallel(
    t: float, mode: int, rate: float, t0: Any, p0: Any, q0: Any, pt: Any, qt: Any,
    cur_p: Any, cur_q: Any,
) -> None:  # fmt: skip
    """Every walker's current pose = its segment pose at time t."""
    for i in numba.prange(t0.shape[0]):
        _segment_pose(i, t, mode, rate, t0, p0, q0, pt, qt, cur_p[i], cur_q[i])


@numba.njit(cache=True, inline="always")
def _linear_frame(
    i: int, ratio: float, frames: Any, fresh: Any, p0: Any, q0: Any, pt: Any, qt: Any,
    cur_p: Any, cur_q: Any,
) -> None:  # fmt: skip
    if fresh[i]:
        fresh[i] = False
    else:
        frames[i] += 1
    v = min(max(frames[i] * ratio, 0.0), 1.0)
    for c in range(3):
        cur_p[i, c] = p0[i, c] + (pt[i, c] - p0[i, c]) * v
    _slerp_into(q0[i], qt[i], v, cur_q[i])


@numba.njit(cache=True)
def linear_frame_serial(
    idx: Any, ratio: float, frames: Any, fresh: Any, p0: Any, q0: Any, pt: Any, qt: Any,
    cur_p: Any, cur_q: Any,
) -> None:  # fmt: skip
    """One frame of the lecture's frame-counted split (v = i·rate/fps) for walkers idx."""
    for j in range(idx.shape[0]):
        _linear_frame(idx[j], ratio, frames, fresh, p0, q0, pt, qt, cur_p, cur_q)


@numba.njit(cache=True, parallel=True)
def linear_frame_parallel(
    idx: Any, ratio: float, frames: Any, fresh: Any, p0: Any, q0: Any, pt: Any, qt: Any,
    cur_p: Any, cur_q: Any,
) -> None:  # fmt: skip
    """One frame of the lecture's frame-counted split (v = i·rate/fps) for walkers idx."""
    for j in numba.prange(idx.shape[0]):
        _linear_frame(idx[j], ratio, frames, fresh, p0, q0, pt, qt, cur_p, cur_q)


@numba.njit(cache=True, inline="always")
def _lecture_step(i: int, pt: Any, qt: Any, cur_p: Any, cur_q: Any) -> None:
    d0 = pt[i, 0] - cur_p[i, 0]
    d1 = pt[i, 1] - cur_p[i, 1]
    d2 = pt[i, 2] - cur_p[i, 2]
    dist = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
    e0 = qt[i, 0] - cur_q[i, 0]
    e1 = qt[i, 1] - cur_q[i, 1]
    e2 = qt[i, 2] - cur_q[i, 2]
    e3 = qt[i, 3] - cur_q[i, 3]
    dq = math.sqrt(e0 * e0 + e1 * e1 + e2 * e2 + e3 * e3)
    if dist <= _STOP_DIST and dq <= _STOP_QUAT:
        return
    cur_p[i, 0] += d0 * _POS_FACTOR
    cur_p[i, 1] += d1 * _POS_FACTOR
    cur_p[i, 2] += d2 * _POS_FACTOR
    _slerp_into(cur_q[i], qt[i], _SLERP_FACTOR, cur_q[i])


@numba.njit(cache=True)
def lecture_step_serial(pt: Any, qt: Any, cur_p: Any, cur_q: Any) -> None:
    """One frame of GLSphereInt3D::interpolateMat for every walker."""
    for i in range(cur_p.shape[0]):
        _lecture_step(i, pt, qt, cur_p, cur_q)


@numba.njit(cache=True, parallel=True)
def lecture_step_parallel(pt: Any, qt: Any, cur_p: Any, cur_q: Any) -> None:
    """One frame of GLSphereInt3D::interpolateMat for every walker."""
    for i in numba.prange(cur_p.shape[0]):
        _lecture_step(i, pt, qt, cur_p, cur_q)


@numba.njit(cache=True)
def ground_inputs_serial(
    cur_p: Any, height: float, step_height: float, xy: Any, z_ref: Any
) -> None:
    """xy = current x, y; z_ref = (z − height) + step_height (the Walker's on-ground query)."""
    for i in range(cur_p.shape[0]):
        xy[i, 0] = cur_p[i, 0]
        xy[i, 1] = cur_p[i, 1]
        z_ref[i] = (cur_p[i, 2] - height) + step_height


@numba.njit(cache=True, parallel=True)
def ground_inputs_parallel(
    cur_p: Any, height: float, step_height: float, xy: Any, z_ref: Any
) -> None:
    """xy = current x, y; z_ref = (z − height) + step_height (the Walker's on-ground query)."""
    for i in numba.prange(cur_p.shape[0]):
        xy[i, 0] = cur_p[i, 0]
        xy[i, 1] = cur_p[i, 1]
        z_ref[i] = (cur_p[i, 2] - height) + step_height


@numba.njit(cache=True)
def show_serial(height: float, cur_p: Any, ground_z: Any, shown: Any) -> None:
    """shown = current, with z = ground + height where there is ground (ground_z not NaN)."""
    for i in range(cur_p.shape[0]):
        shown[i, 0] = cur_p[i, 0]
        shown[i, 1] = cur_p[i, 1]
        g = ground_z[i]
        shown[i, 2] = g + height if g == g else cur_p[i, 2]


@numba.njit(cache=True, parallel=True)
def show_parallel(height: float, cur_p: Any, ground_z: Any, shown: Any) -> None:
    """shown = current, with z = ground + height where there is ground (ground_z not NaN)."""
    for i in numba.prange(cur_p.shape[0]):
        shown[i, 0] = cur_p[i, 0]
        shown[i, 1] = cur_p[i, 1]
        g = ground_z[i]
        shown[i, 2] = g + height if g == g else cur_p[i, 2]
