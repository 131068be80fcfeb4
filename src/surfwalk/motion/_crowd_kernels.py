"""Compiled kernels of the Crowd (numba, cache=True): one loop each over walkers.

Each mirrors the Walker's numpy / pose code operation for operation (same formulas, same order), so a
crowd and separate Walkers agree to ~1e-15. Every kernel comes twice: ``*_serial`` and
``*_parallel`` (prange over walkers, both cores); :func:`pick` chooses by batch size, since starting
the thread pool costs more than a small batch (and much more when the machine is busy).

On a heightfield, :func:`tick_heightfield` does a whole tick instead (events, steps with their
ground queries, pose, on-ground re-projection), walker by walker, from the same helpers.
"""

from __future__ import annotations

import math

# OMP_WAIT_POLICY=PASSIVE is set in surfwalk/__init__.py (before numba's first parallel kernel).
from collections.abc import Callable
from typing import Any

import numba
import numpy as np

#: Options of the per-walker helpers and the tick: numba's private ``_nrt=False`` (no reference
#: counting of arrays in functions that allocate none; without it, numba increfs and decrefs every
#: array argument of every helper once per walker, atomic operations that doubled the tick: 14
#: -> 7 ms, 100k walkers, one thread). The helpers are ``forceinline`` (LLVM inlines them), not
#: numba's ``inline="always"``, which gave the same speed but a 60 s first compile (now 5 s).
_NO_REFCOUNT: dict[str, Any] = {"_nrt": False}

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
_LERP_ABOVE_COS = math.cos(_LERP_BELOW_SIN)
_LN_KEEP_POS = math.log(1.0 - _POS_FACTOR)
_LN_KEEP_ROT = math.log(1.0 - _SLERP_FACTOR)


def pick(serial: Callable[..., Any], parallel: Callable[..., Any], n: int) -> Callable[..., Any]:
    """The parallel kernel for n >= PARALLEL_MIN_WALKERS, else the serial one."""
    return parallel if n >= PARALLEL_MIN_WALKERS else serial


@numba.njit(cache=True, error_model="numpy", forceinline=True, **_NO_REFCOUNT)
def _slerp4(
    a0: float, a1: float, a2: float, a3: float, b0: float, b1: float, b2: float, b3: float,
    t: float,
) -> tuple[float, float, float, float]:  # fmt: skip
    """pose.slerp((a0..a3), (b0..b3), t): shortest path, normalized lerp when nearly parallel.

    Scalars in and out (array views in the inner loop cost more than the arithmetic);
    reciprocals instead of divisions (equal to pose.slerp within an ulp, and cheaper).
    """
    ia = 1.0 / math.sqrt(a0 * a0 + a1 * a1 + a2 * a2 + a3 * a3)
    ib = 1.0 / math.sqrt(b0 * b0 + b1 * b1 + b2 * b2 + b3 * b3)
    a0, a1, a2, a3 = a0 * ia, a1 * ia, a2 * ia, a3 * ia
    b0, b1, b2, b3 = b0 * ib, b1 * ib, b2 * ib, b3 * ib
    d = a0 * b0 + a1 * b1 + a2 * b2 + a3 * b3
    if d < 0.0:
        b0, b1, b2, b3, d = -b0, -b1, -b2, -b3, -d
    d = min(1.0, d)
    # nearly parallel (the common case of a walker that is not turning): the normalized lerp,
    # without acos/sin. d >= cos(1e-6) is where pose.slerp's sin(theta) < 1e-6 picks it too.
    if d >= _LERP_ABOVE_COS:
        s = 0.0
        theta = 0.0
    else:
        theta = math.acos(d)
        s = math.sin(theta)
    if s < _LERP_BELOW_SIN:
        r0 = a0 + (b0 - a0) * t
        r1 = a1 + (b1 - a1) * t
        r2 = a2 + (b2 - a2) * t
        r3 = a3 + (b3 - a3) * t
    else:
        inv_s = 1.0 / s
        wa = math.sin((1.0 - t) * theta) * inv_s
        wb = math.sin(t * theta) * inv_s
        r0 = wa * a0 + wb * b0
        r1 = wa * a1 + wb * b1
        r2 = wa * a2 + wb * b2
        r3 = wa * a3 + wb * b3
    inv = 1.0 / math.sqrt(r0 * r0 + r1 * r1 + r2 * r2 + r3 * r3)
    return r0 * inv, r1 * inv, r2 * inv, r3 * inv


@numba.njit(cache=True, error_model="numpy", forceinline=True, **_NO_REFCOUNT)
def _slerp_rows(qa: Any, i: int, qb: Any, k: int, t: float, out: Any, m: int) -> None:
    """out[m] = slerp(qa[i], qb[k], t) for (n, 4) arrays (out may be qa with m = i)."""
    r0, r1, r2, r3 = _slerp4(
        qa[i, 0], qa[i, 1], qa[i, 2], qa[i, 3], qb[k, 0], qb[k, 1], qb[k, 2], qb[k, 3], t
    )
    out[m, 0] = r0
    out[m, 1] = r1
    out[m, 2] = r2
    out[m, 3] = r3


@numba.njit(cache=True, error_model="numpy", forceinline=True, **_NO_REFCOUNT)
def _rot_setup(q0: Any, i: int, qt: Any, rot: Any) -> None:
    """Prepare slerp(q0[i], qt[i], ·) of a segment once (the part of pose.slerp without t).

    q0[i] is normalized in place; rot[i] = (b (4): qt[i] normalized, sign flipped to the short
    way; theta; 1/sin(theta), or 0 where pose.slerp uses the normalized lerp).
    """
    ia = 1.0 / math.sqrt(q0[i, 0] ** 2 + q0[i, 1] ** 2 + q0[i, 2] ** 2 + q0[i, 3] ** 2)
    ib = 1.0 / math.sqrt(qt[i, 0] ** 2 + qt[i, 1] ** 2 + qt[i, 2] ** 2 + qt[i, 3] ** 2)
    d = 0.0
    for c in range(4):
        q0[i, c] *= ia
        rot[i, c] = qt[i, c] * ib
        d += q0[i, c] * rot[i, c]
    if d < 0.0:
        for c in range(4):
            rot[i, c] = -rot[i, c]
        d = -d
    d = min(1.0, d)
    if d >= _LERP_ABOVE_COS:
        rot[i, 4] = 0.0
        rot[i, 5] = 0.0
        return
    theta = math.acos(d)
    s = math.sin(theta)
    rot[i, 4] = theta
    rot[i, 5] = 1.0 / s if s >= _LERP_BELOW_SIN else 0.0


@numba.njit(cache=True, error_model="numpy", forceinline=True, **_NO_REFCOUNT)
def _rot_at(q0: Any, i: int, rot: Any, t: float, out: Any, m: int) -> None:
    """out[m] = slerp(q0[i], target, t) from the prepared rot[i] (see _rot_setup)."""
    if t == 1.0:  # the segment has arrived (a held key's next event, a clamped split): b itself
        for c in range(4):
            out[m, c] = rot[i, c]
        return
    a0, a1, a2, a3 = q0[i, 0], q0[i, 1], q0[i, 2], q0[i, 3]
    b0, b1, b2, b3 = rot[i, 0], rot[i, 1], rot[i, 2], rot[i, 3]
    inv_s = rot[i, 5]
    if inv_s == 0.0:
        r0 = a0 + (b0 - a0) * t
        r1 = a1 + (b1 - a1) * t
        r2 = a2 + (b2 - a2) * t
        r3 = a3 + (b3 - a3) * t
    else:
        theta = rot[i, 4]
        wa = math.sin((1.0 - t) * theta) * inv_s
        wb = math.sin(t * theta) * inv_s
        r0 = wa * a0 + wb * b0
        r1 = wa * a1 + wb * b1
        r2 = wa * a2 + wb * b2
        r3 = wa * a3 + wb * b3
    inv = 1.0 / math.sqrt(r0 * r0 + r1 * r1 + r2 * r2 + r3 * r3)
    out[m, 0] = r0 * inv
    out[m, 1] = r1 * inv
    out[m, 2] = r2 * inv
    out[m, 3] = r3 * inv


@numba.njit(cache=True)
def rot_setup_all(q0: Any, qt: Any, rot: Any) -> None:
    """_rot_setup for every walker (after a mode change or a reset)."""
    for i in range(q0.shape[0]):
        _rot_setup(q0, i, qt, rot)


@numba.njit(cache=True, error_model="numpy", forceinline=True, **_NO_REFCOUNT)
def _fractions(mode: int, dt: float, rate: float) -> tuple[float, float]:
    """interpolation.segment_fractions: mode 0 none, 1 linear, 2 exponential."""
    if mode == 0:
        return 1.0, 1.0
    if mode == 1:
        v = min(max(dt * rate, 0.0), 1.0)
        return v, v
    e = _FPS * max(dt, 0.0)
    # (1 − factor)^e as exp(e·ln(1 − factor)): equal within a few ulps, cheaper than pow
    return 1.0 - math.exp(e * _LN_KEEP_POS), 1.0 - math.exp(e * _LN_KEEP_ROT)


@numba.njit(cache=True, error_model="numpy", forceinline=True, **_NO_REFCOUNT)
def _segment_pose(
    i: int, t: float, mode: int, rate: float, t0: Any, p0: Any, q0: Any, pt: Any, rot: Any,
    out_p: Any, out_q: Any, m: int,
) -> None:  # fmt: skip
    """out_p[m], out_q[m] = walker i's segment pose at time t (out may be p0/q0 with m = i).

    ``rot`` is the segment's prepared rotation (_rot_setup of q0 toward the target).
    """
    vp, vq = _fractions(mode, t - t0[i], rate)
    for c in range(3):
        out_p[m, c] = p0[i, c] + (pt[i, c] - p0[i, c]) * vp
    _rot_at(q0, i, rot, vq, out_q, m)


@numba.njit(cache=True)
def segment_pose_at_serial(
    idx: Any, t: Any, mode: int, rate: float, t0: Any, p0: Any, q0: Any, pt: Any, qt: Any,
    out_p: Any, out_q: Any,
) -> None:  # fmt: skip
    """out[j] = pose of walker idx[j]'s time-based segment at time t[j]."""
    for j in range(idx.shape[0]):
        _segment_pose(idx[j], t[j], mode, rate, t0, p0, q0, pt, qt, out_p, out_q, j)


@numba.njit(cache=True, parallel=True)
def segment_pose_at_parallel(
    idx: Any, t: Any, mode: int, rate: float, t0: Any, p0: Any, q0: Any, pt: Any, qt: Any,
    out_p: Any, out_q: Any,
) -> None:  # fmt: skip
    """out[j] = pose of walker idx[j]'s time-based segment at time t[j]."""
    for j in numba.prange(idx.shape[0]):
        _segment_pose(idx[j], t[j], mode, rate, t0, p0, q0, pt, qt, out_p, out_q, j)


@numba.njit(cache=True, error_model="numpy", forceinline=True, **_NO_REFCOUNT)
def _advance_time_based(
    i: int, t: float, mode: int, rate: float, t0: Any, p0: Any, q0: Any, pt: Any, qt: Any,
    cur_p: Any, cur_q: Any, height: float, step_height: float, xy: Any, z_ref: Any,
) -> None:  # fmt: skip
    _segment_pose(i, t, mode, rate, t0, p0, q0, pt, qt, cur_p, cur_q, i)
    xy[i, 0] = cur_p[i, 0]
    xy[i, 1] = cur_p[i, 1]
    z_ref[i] = (cur_p[i, 2] - height) + step_height


@numba.njit(cache=True)
def advance_time_based_serial(
    t: float, mode: int, rate: float, t0: Any, p0: Any, q0: Any, pt: Any, qt: Any,
    cur_p: Any, cur_q: Any, height: float, step_height: float, xy: Any, z_ref: Any,
) -> None:  # fmt: skip
    """Every walker's current pose = its segment pose at time t; and the on-ground query's
    inputs (as ground_inputs_serial)."""
    for i in range(t0.shape[0]):
        _advance_time_based(
            i, t, mode, rate, t0, p0, q0, pt, qt, cur_p, cur_q, height, step_height, xy, z_ref
        )


@numba.njit(cache=True, parallel=True)
def advance_time_based_parallel(
    t: float, mode: int, rate: float, t0: Any, p0: Any, q0: Any, pt: Any, qt: Any,
    cur_p: Any, cur_q: Any, height: float, step_height: float, xy: Any, z_ref: Any,
) -> None:  # fmt: skip
    """advance_time_based_serial over both cores."""
    for i in numba.prange(t0.shape[0]):
        _advance_time_based(
            i, t, mode, rate, t0, p0, q0, pt, qt, cur_p, cur_q, height, step_height, xy, z_ref
        )


@numba.njit(cache=True, error_model="numpy", forceinline=True, **_NO_REFCOUNT)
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
    _rot_at(q0, i, qt, v, cur_q, i)  # qt: the segment's prepared rotation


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


@numba.njit(cache=True, error_model="numpy", forceinline=True, **_NO_REFCOUNT)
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
    _slerp_rows(cur_q, i, qt, i, _SLERP_FACTOR, cur_q, i)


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


# ---------------------------------------------------------------------------------------- events


@numba.njit(cache=True)
def emit_events(
    cand: Any, t: float, rate: float, t_press: Any, t_release: Any, k: Any, pending: Any,
    next_te: Any, out_w: Any, out_t: Any, next_time: Any,
) -> tuple[int, int]:  # fmt: skip
    """Write those events (walker, time) into out_w/out_t, advance k, clear finished holds.

    ``next_te[i]`` is walker i's next event time (t_press + k/rate; inf when none is pending), so
    walkers with nothing due cost one comparison. Returns (written, missing). When out_w is
    full, the walkers from the first one that does not fit on are left untouched and ``missing``
    counts their events: call again with room (the walkers already done emit nothing twice).
    next_time[0] gets the earliest next event time left (a lower bound while some are missing).
    """
    cap = out_w.shape[0]
    best = math.inf
    m = 0
    missing = 0
    for j in range(cand.shape[0]):
        i = cand[j]
        if next_te[i] > t:
            if next_te[i] < best:
                best = next_te[i]
            continue
        if not pending[i]:
            next_te[i] = math.inf
            continue
        kk = k[i]
        while True:
            te = t_press[i] + kk / rate  # timing.event_time
            if te > t or te >= t_release[i]:
                break
            kk += 1
        c = kk - k[i]
        if missing > 0 or m + c > cap:
            missing += c
            best = min(best, next_te[i])
            continue
        for q in range(k[i], kk):
            out_w[m] = i
            out_t[m] = t_press[i] + q / rate
            m += 1
        k[i] = kk
        if te >= t_release[i]:
            pending[i] = False
            next_te[i] = math.inf
        else:
            next_te[i] = te
            if te < best:
                best = te
    next_time[0] = best
    return m, missing


@numba.njit(cache=True)
def build_rounds(ws: Any, ts: Any, acts: Any, counts: Any) -> tuple[Any, Any, Any, Any, Any]:
    """Order events into rounds: round r holds each walker's r-th event by (time, action).

    ``counts`` is an all-zero (n,) int64 scratch array and is left all zero. Returns
    (walker, time, action) in round order, the round offsets (n_rounds + 1,), and the distinct
    walkers that have events.
    """
    e = ws.shape[0]
    # counting sort by walker
    walkers = np.empty(e, dtype=np.int64)
    nw = 0
    for j in range(e):
        if counts[ws[j]] == 0:
            walkers[nw] = ws[j]
            nw += 1
        counts[ws[j]] += 1
    start = np.empty(nw + 1, dtype=np.int64)
    start[0] = 0
    for a in range(nw):
        start[a + 1] = start[a] + counts[walkers[a]]
        counts[walkers[a]] = start[a]  # now the write cursor of walker a's block
    slot = np.empty(nw, dtype=np.int64)  # block number of each walker, via a second pass
    by_w = np.empty(e, dtype=np.int64)
    for j in range(e):
        w = ws[j]
        by_w[counts[w]] = j
        counts[w] += 1
    max_rank = 0
    for a in range(nw):
        slot[a] = start[a + 1] - start[a]
        if slot[a] > max_rank:
            max_rank = slot[a]
        # insertion sort of the block by (time, action)
        for x in range(start[a] + 1, start[a + 1]):
            cur = by_w[x]
            y = x - 1
            while y >= start[a] and (
                ts[by_w[y]] > ts[cur] or (ts[by_w[y]] == ts[cur] and acts[by_w[y]] > acts[cur])
            ):
                by_w[y + 1] = by_w[y]
                y -= 1
            by_w[y + 1] = cur
        counts[walkers[a]] = 0
    # rounds: rank r of every block, r = 0 .. max_rank-1
    offsets = np.zeros(max_rank + 1, dtype=np.int64)
    for a in range(nw):
        for r in range(slot[a]):
            offsets[r + 1] += 1
    for r in range(max_rank):
        offsets[r + 1] += offsets[r]
    cursor = offsets[:-1].copy()
    out_w = np.empty(e, dtype=np.int64)
    out_t = np.empty(e, dtype=np.float64)
    out_a = np.empty(e, dtype=np.int64)
    for a in range(nw):
        for r in range(slot[a]):
            j = by_w[start[a] + r]
            c = cursor[r]
            out_w[c] = ws[j]
            out_t[c] = ts[j]
            out_a[c] = acts[j]
            cursor[r] += 1
    return out_w, out_t, out_a, offsets, walkers[:nw]


# ---------------------------------------------------------------------------------------- one round

# action codes, in ACTIONS order: 0 forward, 1 back, 2 left, 3 right


@numba.njit(cache=True, error_model="numpy", forceinline=True, **_NO_REFCOUNT)
def _qmul(
    aw: float, ax: float, ay: float, az: float, bw: float, bx: float, by: float, bz: float
) -> tuple[float, float, float, float]:
    """pose.quat_multiply, the same expression."""
    return (
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    )


@numba.njit(cache=True, error_model="numpy", forceinline=True, **_NO_REFCOUNT)
def _yaw_halves(turn: float) -> tuple[float, float, float, float]:
    """cos and sin of yaw/2 for a left (yaw = turn) and a right (yaw = -turn) event, computed as
    _event_begin did per event: once per kernel call instead."""
    yl = 1.0 * turn
    yr = -1.0 * turn
    return math.cos(yl / 2.0), math.sin(yl / 2.0), math.cos(yr / 2.0), math.sin(yr / 2.0)


@numba.njit(cache=True, error_model="numpy", forceinline=True, **_NO_REFCOUNT)
def _event_begin(
    i: int, te: float, a: int, yaw: Any, step: float, step_height: float, t_floor: Any,
    events_processed: Any, heading: Any, target_p: Any, target_gz: Any,
) -> tuple[float, float, float, float, float, float, float, float]:  # fmt: skip
    """First half of the Walker's _process_event for walker i's event (action a, time te).

    Clamps the time to the walker's floor, counts the event, turns the heading (left/right;
    ``yaw`` is _yaw_halves(turn)).
    Returns (clamped time, new heading (4), candidate x, y, the ground query's z_ref (NaN for a
    turn)).
    """
    t = max(te, t_floor[i])
    t_floor[i] = t
    events_processed[i] += 1
    hw, hx, hy, hz = heading[i, 0], heading[i, 1], heading[i, 2], heading[i, 3]
    if a >= 2:
        c, sn = (yaw[0], yaw[1]) if a == 2 else (yaw[2], yaw[3])
        rw, rx, ry, rz = _qmul(hw, hx, hy, hz, c, 0.0, 0.0, sn)
        nn = math.sqrt(rw * rw + rx * rx + ry * ry + rz * rz)
        return t, rw / nn, rx / nn, ry / nn, rz / nn, target_p[i, 0], target_p[i, 1], math.nan
    # pose.quat_rotate(h, (1, 0, 0)): (h · (0, 1, 0, 0)) · conj(h), vector part
    tw, tx, ty, tz = _qmul(hw, hx, hy, hz, 0.0, 1.0, 0.0, 0.0)
    _, fx, fy, _ = _qmul(tw, tx, ty, tz, hw, -hx, -hy, -hz)
    sign = 1.0 if a == 0 else -1.0
    x = target_p[i, 0] + sign * step * fx
    y = target_p[i, 1] + sign * step * fy
    return t, hw, hx, hy, hz, x, y, target_gz[i] + step_height


@numba.njit(cache=True, error_model="numpy", forceinline=True, **_NO_REFCOUNT)
def _round_begin(
    j: int, idx: Any, te: Any, act: Any, yaw: Any, step: float, step_height: float,
    t_floor: Any, events_processed: Any, heading: Any, target_p: Any, target_gz: Any,
    out_te: Any, out_h: Any, out_xy: Any, out_zref: Any,
) -> None:  # fmt: skip
    t, hw, hx, hy, hz, x, y, zref = _event_begin(
        idx[j], te[j], act[j], yaw, step, step_height, t_floor, events_processed, heading,
        target_p, target_gz,
    )  # fmt: skip
    out_te[j] = t
    out_h[j, 0], out_h[j, 1], out_h[j, 2], out_h[j, 3] = hw, hx, hy, hz
    out_xy[j, 0] = x
    out_xy[j, 1] = y
    out_zref[j] = zref


@numba.njit(cache=True)
def round_begin_serial(
    idx: Any, te: Any, act: Any, turn: float, step: float, step_height: float,
    t_floor: Any, events_processed: Any, heading: Any, target_p: Any, target_gz: Any,
    out_te: Any, out_h: Any, out_xy: Any, out_zref: Any,
) -> None:  # fmt: skip
    """First half of the Walker's _process_event for one event per walker idx[j] (distinct).

    Clamps the time to the walker's floor, counts the event, turns the heading (left/right), and
    for forward/back writes the candidate xy and the ground query's z_ref.
    """
    yaw = _yaw_halves(turn)
    for j in range(idx.shape[0]):
        _round_begin(
            j, idx, te, act, yaw, step, step_height, t_floor, events_processed, heading,
            target_p, target_gz, out_te, out_h, out_xy, out_zref,
        )  # fmt: skip


@numba.njit(cache=True, parallel=True)
def round_begin_parallel(
    idx: Any, te: Any, act: Any, turn: float, step: float, step_height: float,
    t_floor: Any, events_processed: Any, heading: Any, target_p: Any, target_gz: Any,
    out_te: Any, out_h: Any, out_xy: Any, out_zref: Any,
) -> None:  # fmt: skip
    """round_begin_serial over both cores (the walkers of a round are distinct)."""
    yaw = _yaw_halves(turn)
    for j in numba.prange(idx.shape[0]):
        _round_begin(
            j, idx, te, act, yaw, step, step_height, t_floor, events_processed, heading,
            target_p, target_gz, out_te, out_h, out_xy, out_zref,
        )  # fmt: skip


@numba.njit(cache=True, error_model="numpy", forceinline=True, **_NO_REFCOUNT)
def _event_commit(
    i: int, te: float, move: bool, hw: float, hx: float, hy: float, hz: float, x: float,
    y: float, g: float, mode: int, per_frame: bool, rate: float, height: float,
    status: Any, heading: Any, target_p: Any, target_q: Any, target_gz: Any, cur_p: Any,
    cur_q: Any, seg_t0: Any, seg_p0: Any, seg_q0: Any, seg_rot: Any, frames: Any, fresh: Any,
) -> None:  # fmt: skip
    """Second half of _process_event: refuse a move where no ground (g NaN: status 1), else
    take the new target (heading h, for a move x, y and ground z g) and start its segment."""
    if move:
        if g != g:
            status[i] = 1
            return
        status[i] = 0
    # the pose at te, where the new segment starts, written over the old segment's start
    # (each component is read before it is written)
    if mode == 0:
        for c in range(3):
            seg_p0[i, c] = target_p[i, c]
        for c in range(4):
            seg_q0[i, c] = target_q[i, c]
    elif per_frame:
        for c in range(3):
            seg_p0[i, c] = cur_p[i, c]
        for c in range(4):
            seg_q0[i, c] = cur_q[i, c]
    else:
        _segment_pose(
            i, te, mode, rate, seg_t0, seg_p0, seg_q0, target_p, seg_rot, seg_p0, seg_q0, i
        )
    nn = math.sqrt(hw * hw + hx * hx + hy * hy + hz * hz)
    qw, qx, qy, qz = hw / nn, hx / nn, hy / nn, hz / nn
    if qw * seg_q0[i, 0] + qx * seg_q0[i, 1] + qy * seg_q0[i, 2] + qz * seg_q0[i, 3] < 0.0:
        qw, qx, qy, qz = -qw, -qx, -qy, -qz
    heading[i, 0], heading[i, 1], heading[i, 2], heading[i, 3] = hw, hx, hy, hz
    target_q[i, 0], target_q[i, 1], target_q[i, 2], target_q[i, 3] = qw, qx, qy, qz
    if move:
        target_p[i, 0] = x
        target_p[i, 1] = y
        target_p[i, 2] = g + height
        target_gz[i] = g
    seg_t0[i] = te
    _rot_setup(seg_q0, i, target_q, seg_rot)
    frames[i] = 0
    fresh[i] = True


@numba.njit(cache=True, error_model="numpy", forceinline=True, **_NO_REFCOUNT)
def _round_commit(
    j: int, idx: Any, te: Any, act: Any, new_h: Any, xy: Any, gz: Any, mode: int,
    per_frame: bool, rate: float, height: float,
    status: Any, heading: Any, target_p: Any, target_q: Any, target_gz: Any, cur_p: Any,
    cur_q: Any, seg_t0: Any, seg_p0: Any, seg_q0: Any, seg_rot: Any, frames: Any, fresh: Any,
) -> None:  # fmt: skip
    _event_commit(
        idx[j], te[j], act[j] < 2, new_h[j, 0], new_h[j, 1], new_h[j, 2], new_h[j, 3],
        xy[j, 0], xy[j, 1], gz[j], mode, per_frame, rate, height, status, heading, target_p,
        target_q, target_gz, cur_p, cur_q, seg_t0, seg_p0, seg_q0, seg_rot, frames, fresh,
    )  # fmt: skip


@numba.njit(cache=True)
def round_commit_serial(
    idx: Any, te: Any, act: Any, new_h: Any, xy: Any, gz: Any, mode: int, per_frame: bool,
    rate: float, height: float,
    status: Any, heading: Any, target_p: Any, target_q: Any, target_gz: Any, cur_p: Any,
    cur_q: Any, seg_t0: Any, seg_p0: Any, seg_q0: Any, seg_rot: Any, frames: Any, fresh: Any,
) -> None:  # fmt: skip
    """Second half of _process_event: refuse where no ground (status 1), else take the target.

    ``gz`` is the ground z of each forward/back candidate (NaN where there is none).
    """
    for j in range(idx.shape[0]):
        _round_commit(
            j, idx, te, act, new_h, xy, gz, mode, per_frame, rate, height, status, heading,
            target_p, target_q, target_gz, cur_p, cur_q, seg_t0, seg_p0, seg_q0, seg_rot, frames,
            fresh,
        )  # fmt: skip


@numba.njit(cache=True, parallel=True)
def round_commit_parallel(
    idx: Any, te: Any, act: Any, new_h: Any, xy: Any, gz: Any, mode: int, per_frame: bool,
    rate: float, height: float,
    status: Any, heading: Any, target_p: Any, target_q: Any, target_gz: Any, cur_p: Any,
    cur_q: Any, seg_t0: Any, seg_p0: Any, seg_q0: Any, seg_rot: Any, frames: Any, fresh: Any,
) -> None:  # fmt: skip
    """round_commit_serial over both cores (the walkers of a round are distinct)."""
    for j in numba.prange(idx.shape[0]):
        _round_commit(
            j, idx, te, act, new_h, xy, gz, mode, per_frame, rate, height, status, heading,
            target_p, target_q, target_gz, cur_p, cur_q, seg_t0, seg_p0, seg_q0, seg_rot, frames,
            fresh,
        )  # fmt: skip


# ------------------------------------------------------------------- one tick on a heightfield


@numba.njit(cache=True, error_model="numpy", forceinline=True, **_NO_REFCOUNT)
def _hf_height(z: Any, dx: float, dy: float, x0: float, y0: float, x: float, y: float,
               z_ref: float) -> float:  # fmt: skip
    """Ground height of a heightfield under (x, y) at or below z_ref, NaN where there is none.

    The z of surface/_kernels._hf_point (HeightfieldIndex.query_batch), the same operations in
    the same order (tests/motion/test_crowd.py checks it bit for bit), without the normal and
    the face. A copy, not a call: numba's cache of a kernel tracks only the file it is defined
    in, so a call into surface/_kernels.py could keep running a stale inlined copy.
    """
    rows, cols = z.shape
    x_max = x0 + (cols - 1) * dx
    y_max = y0 + (rows - 1) * dy
    if not (x0 <= x <= x_max and y0 <= y <= y_max):
        return math.nan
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
    fu = (x - xl) / (xr - xl)
    fv = (y - yb) / (yt - yb)
    r = rows - 2 - j
    z_sw = z[r + 1, c]
    z_ne = z[r, c + 1]
    if fu >= fv:
        z_se = z[r + 1, c + 1]
        zz = z_sw + fu * (z_se - z_sw) + fv * (z_ne - z_se)
    else:
        z_nw = z[r, c]
        zz = z_sw + fv * (z_nw - z_sw) + fu * (z_ne - z_nw)
    if not zz <= z_ref:
        return math.nan
    return zz


@numba.njit(cache=True)
def heights(z: Any, dx: float, dy: float, x0: float, y0: float, x: Any, y: Any, z_ref: Any,
            out: Any) -> None:  # fmt: skip
    """out[i] = _hf_height(..., x[i], y[i], z_ref[i]) (for the tests)."""
    for i in range(x.shape[0]):
        out[i] = _hf_height(z, dx, dy, x0, y0, x[i], y[i], z_ref[i])


#: Layout of the float parameters of the tick kernel (one array argument instead of eleven).
P_T, P_RATE, P_RATIO, P_TURN, P_STEP, P_HEIGHT, P_STEP_HEIGHT, P_DX, P_DY, P_X0, P_Y0 = range(11)
N_TICK_PARAMS = 11


@numba.njit(cache=True, error_model="numpy", forceinline=True, **_NO_REFCOUNT)
def _tick_walker(
    i: int, prm: Any, yaw: Any, mode: int, per_frame: bool, on_ground: bool,
    kt_press: Any, kt_release: Any, kk: Any, kpending: Any, knext: Any,
    t_floor: Any, events_processed: Any, status: Any, heading: Any, target_p: Any,
    target_q: Any, target_gz: Any, cur_p: Any, cur_q: Any, shown: Any, seg_t0: Any, seg_p0: Any,
    seg_q0: Any, seg_rot: Any, frames: Any, fresh: Any, hz: Any,
) -> None:  # fmt: skip
    """Walker i's whole tick to time prm[P_T] on the heightfield hz: its key events with time
    <= t in (time, action) order, each step's ground query, the pose at t, the on-ground
    re-projection. ``prm`` holds the float parameters (P_* layout), ``yaw`` is
    _yaw_halves(prm[P_TURN]).

    The same steps as Crowd's general path (emit_events, build_rounds, the round kernels,
    the advance kernels, show_*), one walker at a time: walkers are independent.
    """
    t, rate, ratio = prm[P_T], prm[P_RATE], prm[P_RATIO]
    step, height, step_height = prm[P_STEP], prm[P_HEIGHT], prm[P_STEP_HEIGHT]
    hdx, hdy, hx0, hy0 = prm[P_DX], prm[P_DY], prm[P_X0], prm[P_Y0]
    first = True
    while True:
        # the next due event over the four actions: earliest time, ties in ACTIONS order
        best_a = -1
        best_te = math.inf
        for a in range(4):
            if knext[a, i] > t:
                continue
            if not kpending[a, i]:
                knext[a, i] = math.inf
                continue
            te = kt_press[a, i] + kk[a, i] / rate  # timing.event_time
            if te >= kt_release[a, i]:
                kpending[a, i] = False
                knext[a, i] = math.inf
                continue
            if te < best_te:
                best_te = te
                best_a = a
        if best_a < 0:
            break
        kk[best_a, i] += 1
        te = kt_press[best_a, i] + kk[best_a, i] / rate
        if te >= kt_release[best_a, i]:
            kpending[best_a, i] = False
            knext[best_a, i] = math.inf
        else:
            knext[best_a, i] = te
        if first and per_frame and mode == 1:
            # as the Walker: this frame first ends its share of the running split
            _linear_frame(i, ratio, frames, fresh, seg_p0, seg_q0, target_p, seg_rot, cur_p, cur_q)
        first = False
        tc, hw, hx, hy, hzz, x, y, zref = _event_begin(
            i, best_te, best_a, yaw, step, step_height, t_floor, events_processed, heading,
            target_p, target_gz,
        )  # fmt: skip
        move = best_a < 2
        g = _hf_height(hz, hdx, hdy, hx0, hy0, x, y, zref) if move else math.nan
        _event_commit(
            i, tc, move, hw, hx, hy, hzz, x, y, g, mode, per_frame, rate, height, status,
            heading, target_p, target_q, target_gz, cur_p, cur_q, seg_t0, seg_p0, seg_q0,
            seg_rot, frames, fresh,
        )  # fmt: skip
    # the pose at t
    if mode == 0:
        for c in range(3):
            cur_p[i, c] = target_p[i, c]
        for c in range(4):
            cur_q[i, c] = target_q[i, c]
    elif not per_frame:
        _segment_pose(i, t, mode, rate, seg_t0, seg_p0, seg_q0, target_p, seg_rot, cur_p, cur_q, i)
    elif mode == 1:
        _linear_frame(i, ratio, frames, fresh, seg_p0, seg_q0, target_p, seg_rot, cur_p, cur_q)
    else:
        _lecture_step(i, target_p, target_q, cur_p, cur_q)
    shown[i, 0] = cur_p[i, 0]
    shown[i, 1] = cur_p[i, 1]
    shown[i, 2] = cur_p[i, 2]
    if on_ground:
        x = cur_p[i, 0]
        y = cur_p[i, 1]
        g = _hf_height(hz, hdx, hdy, hx0, hy0, x, y, (cur_p[i, 2] - height) + step_height)
        if g != g:  # a straight line more than step_height under a crest takes the top
            g = _hf_height(hz, hdx, hdy, hx0, hy0, x, y, math.inf)
        if g == g:
            shown[i, 2] = g + height


@numba.njit(cache=True, error_model="numpy", forceinline=True, **_NO_REFCOUNT)
def _tick_range(
    lo: int, hi: int, prm: Any, mode: int, per_frame: bool, on_ground: bool,
    kt_press: Any, kt_release: Any, kk: Any, kpending: Any, knext: Any,
    t_floor: Any, events_processed: Any, status: Any, heading: Any, target_p: Any,
    target_q: Any, target_gz: Any, cur_p: Any, cur_q: Any, shown: Any, seg_t0: Any, seg_p0: Any,
    seg_q0: Any, seg_rot: Any, frames: Any, fresh: Any, hz: Any, next_min: Any, col: int,
) -> None:  # fmt: skip
    """_tick_walker for walkers lo..hi-1; next_min[a, col] = their earliest next event time of
    action a."""
    m0 = math.inf
    m1 = math.inf
    m2 = math.inf
    m3 = math.inf
    yaw = _yaw_halves(prm[P_TURN])
    for i in range(lo, hi):
        _tick_walker(
            i, prm, yaw, mode, per_frame, on_ground, kt_press, kt_release, kk, kpending, knext,
            t_floor, events_processed, status, heading, target_p, target_q, target_gz, cur_p,
            cur_q, shown, seg_t0, seg_p0, seg_q0, seg_rot, frames, fresh, hz,
        )  # fmt: skip
        m0 = min(m0, knext[0, i])
        m1 = min(m1, knext[1, i])
        m2 = min(m2, knext[2, i])
        m3 = min(m3, knext[3, i])
    next_min[0, col] = m0
    next_min[1, col] = m1
    next_min[2, col] = m2
    next_min[3, col] = m3


#: Walkers per work item of tick_heightfield, about (the walkers are split into equal chunks).
TICK_CHUNK = 4096


@numba.njit(cache=True, parallel=True, error_model="numpy")
def tick_heightfield(
    prm: Any, mode: int, per_frame: bool, on_ground: bool,
    kt_press: Any, kt_release: Any, kk: Any, kpending: Any, knext: Any,
    t_floor: Any, events_processed: Any, status: Any, heading: Any, target_p: Any,
    target_q: Any, target_gz: Any, cur_p: Any, cur_q: Any, shown: Any, seg_t0: Any, seg_p0: Any,
    seg_q0: Any, seg_rot: Any, frames: Any, fresh: Any, hz: Any, next_min: Any,
) -> None:  # fmt: skip
    """_tick_walker for every walker, in next_min.shape[1] equal chunks spread over numba's
    threads; next_min[a, k] is chunk k's earliest next event time of action a.

    Always a prange loop, on one thread for small crowds (Crowd sets numba's thread count):
    the same per-walker code runs 2.7x faster called from a prange body than from a plain
    call (measured on this kernel, 100k walkers; surface/heightfield.py saw the same).
    """
    n = cur_p.shape[0]
    chunks = next_min.shape[1]
    for k in numba.prange(chunks):
        _tick_range(
            k * n // chunks, (k + 1) * n // chunks, prm, mode, per_frame, on_ground, kt_press, kt_release, kk,
            kpending, knext, t_floor, events_processed, status, heading, target_p, target_q,
            target_gz, cur_p, cur_q, shown, seg_t0, seg_p0, seg_q0, seg_rot, frames, fresh, hz,
            next_min, k,
        )  # fmt: skip
