"""The motion model, once: one walker's tick, compiled (numba), run by Walker (n = 1) and Crowd.

Conventions (docs/CONVENTIONS.md): Z up; body x forward; metres, seconds, radians; quaternions
(w, x, y, z). motion/reference.py is the same model (rules off) in plain Python, the
specification the tests hold this against.

A walker's tick to time t (:func:`tick`, per walker):

1. **events**: its key events with time <= t, in (time, action) order (each at its own time
   t_press + k/rate; at most ``max_events_per_update`` per key, the oldest dropped);
2. for each event, a **candidate step** from the previous target (forward/back ±step along the
   heading, left/right ±turn), its **acceptance** by the rules (:func:`_accept`: ground, slope
   limit, step up, ledge, footprint radius; a refused step **slides**, :func:`_move`), the
   **orientation** (upright, or tilted to the ground normal) and a new **segment** from the pose
   at the event time to the new target;
3. the **shown pose** at t (:func:`_pose`): the interpolation mode's pose on the segment, a fall
   under gravity, the on-ground re-projection, the smoothing of vertical pops.

The state of every walker is two arrays: ``F`` (n, NF) float64 and ``ints`` (n, NI) int64, columns
named by the ``F_*`` / ``I_*`` constants below; the keys are (8, n) arrays (rows 0-3 the current
hold of each action, rows 4-7 an older released hold still delivering events) and one (n,) array
(each walker's earliest next event time, a lower bound); ``prm`` holds the options (``P_*``).
The ground is queried inline: the heightfield query or the grid index's (surface/_kernels.py); obstacles (non-walkable faces) through the obstacle index
(surface/_obstacle_kernels.py). numba's cache is keyed on a hash of this file *and* those two
(motion/_numba_cache.py), so an edit to any of them recompiles.
"""

from __future__ import annotations

import math
from typing import Any

import numba
import numpy as np
from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

from surfwalk.motion import _numba_cache

_numba_cache.register()

from surfwalk.surface._kernels import _hf_point, grid_ground  # noqa: E402 (after the locator)
from surfwalk.surface._obstacle_kernels import obstacle_nearest  # noqa: E402

#: Options of the small per-walker helpers: inlined by LLVM (``forceinline``; numba's own
#: ``inline="always"`` compiles for minutes), and numba's private ``_nrt=False``: no reference
#: counting of the array arguments once per walker and helper (atomic operations on one counter
#: shared by both threads, which doubled the tick). Nothing in the tick allocates (the ground's
#: exact edge test, which does, is compiled with its own reference counting).
_INLINE: dict[str, Any] = {
    "cache": True,
    "error_model": "numpy",
    "forceinline": True,
    "_nrt": False,
}
#: The rules' and the event's functions, called (not inlined) from the tick: each is compiled
#: once, not inlined at every call site (inlining the whole tree into the tick's parallel loop
#: made the first compile take minutes); they run for the walkers that take an event only.
_CALLED: dict[str, Any] = {"cache": True, "error_model": "numpy", "_nrt": False}

# The lecture's constants as literals numba folds (interpolation.py names them):
_POS_FACTOR = 0.08  # LECTURE_POSITION_FACTOR
_SLERP_FACTOR = 0.25  # LECTURE_SLERP_FACTOR
_STOP_DIST = 0.01  # LECTURE_STOP_DISTANCE (m)
_STOP_QUAT = 0.01  # LECTURE_STOP_QUAT_DISTANCE
_FPS = 60.0  # LECTURE_FPS (Hz)
_LERP_BELOW_SIN = 1e-6  # pose.SLERP_LERP_THRESHOLD
_LN_KEEP_POS = math.log(1.0 - _POS_FACTOR)

#: A vertical discontinuity smaller than this (m) is not a pop (z_smoothing ignores it).
POP_MIN_M = 1e-3
#: The pop's place along a segment is found to this fraction of the step (bisection).
POP_BISECT_TOL = 1e-12
#: The contact point of a refused step is found to 2^-CONTACT_BISECTIONS of the step.
CONTACT_BISECTIONS = 10
#: A refused step's remainder slides along directions this far apart (rad), up to 90 degrees.
SLIDE_ANGLE_STEP = math.radians(5.0)
SLIDE_TRIES = 17  # 5, 10, ..., 85 degrees
#: Ground this much (in n_z) less steep than the slope limit still passes it (rounding: a 45°
#: plane's n_z is 1 ulp under cos(45°)).
SLOPE_TOLERANCE = 1e-12

# ---------------------------------------------------------------------------------- layouts
# statuses: codes into params.STATUSES
ST_OK, ST_NO_GROUND, ST_TOO_STEEP, ST_STEP_TOO_HIGH, ST_LEDGE, ST_BLOCKED, ST_FALLING = range(7)

# float state F (n, NF)
F_HEAD = 0  # (4) heading: the yaw-only body frame of the target
F_TP = 4  # (3) target position
F_TQ = 7  # (4) target orientation
F_TGZ = 11  # ground z under the target
F_TN = 12  # (3) ground normal under the target
F_CP = 15  # (3) current position on the segment (the lecture's straight line)
F_CQ = 18  # (4) current orientation
F_SH = 22  # (3) shown position
F_SEG_T0 = 25  # segment start time
F_SEG_P0 = 26  # (3) segment start position
F_SEG_Q0 = 29  # (4) segment start orientation
F_ROT = 33  # (6) the segment's prepared slerp (_rot_setup)
F_FLOOR = 39  # events are processed no earlier than this
F_FALL_T0 = 40  # a fall: start time,
F_FALL_Z0 = 41  # start z,
F_FALL_LAND = 42  # landing time (-inf: not falling)
F_ZOFF = 43  # z smoothing: the offset's value
F_ZOFF_T = 44  # at this time (it decays as exp(-(t - F_ZOFF_T) / z_smoothing))
F_POP_U = 45  # a pending pop: where on the segment (fraction; inf: none),
F_POP_DZ = 46  # its height (m),
F_POP_T = 47  # its time (time-based modes; inf in frame-counted ones)
NF = 48
#: F_ROT's theta when the segment's slerp is one quaternion for every t (it does not turn).
ROT_FIXED = -1.0
# int state ints (n, NI)
I_FRAMES = 0  # the lecture's i: updates after the one that started the segment
I_FRESH = 1  # no update has run since the segment started
I_STATUS = 2
I_EVENTS = 3  # events processed
I_HINT = 4  # the grid index's row of the shown pose's last ground (a hint: any value is safe)
NI = 5

# options prm
(
    P_T, P_RATE, P_RATIO, P_TURN, P_STEP, P_HEIGHT, P_STEP_HEIGHT, P_MODE, P_PER_FRAME,
    P_ON_GROUND, P_SLOPE_LIMIT, P_COS_SLOPE, P_MAX_UP, P_MAX_DOWN, P_LEDGE_FALL, P_GRAVITY,
    P_ZTAU, P_RADIUS, P_SLIDE, P_TILT, P_CONST_SPEED, P_MAX_EVENTS, P_GROUND_KIND, P_EVENT_TOL,
    P_COLLIDE, P_COV_X0, P_COV_Y0, P_COV_INV_S, P_COV_NX, P_COV_NY,
) = range(30)  # fmt: skip
N_PARAMS = 30
# P_COV_*: the coverage grid of a general mesh (motion/coverage.py): its corner (m), 1 / cell
# size (1/m; 0: none) and cells; its cells (1.0: covered) follow the options in prm, row by row
GROUND_HEIGHTFIELD, GROUND_GRID = 0, 1

#: The tick asks for walker i + PREFETCH_AHEAD's state row while it computes walker i's (a
#: software prefetch: the rows' cache misses overlap the work instead of stalling it; 1.17x less
#: CPU per tick at 100,000 walkers, about the same for 2 to 12 ahead).
PREFETCH_AHEAD = 4


def _prefetch_row_impl(typingctx: Any, arr: Any, i: Any) -> Any:  # pragma: no cover
    """Code of LLVM's prefetch (to write) of every cache line of the state row arr[i, :NF]."""

    def codegen(context: Any, builder: Any, signature: Any, args: Any) -> Any:
        ary = context.make_array(signature.args[0])(context, builder, args[0])
        zero = context.get_constant(types.intp, 0)
        ptr = cgutils.get_item_pointer(
            context, builder, signature.args[0], ary, [args[1], zero], wraparound=False
        )
        i8p = ir.IntType(8).as_pointer()
        i32 = ir.IntType(32)
        fnty = ir.FunctionType(ir.VoidType(), [i8p, i32, i32, i32])
        fn = cgutils.get_or_insert_function(builder.module, fnty, "llvm.prefetch.p0")
        base = builder.bitcast(ptr, i8p)
        write, locality, data = ir.Constant(i32, 1), ir.Constant(i32, 3), ir.Constant(i32, 1)
        for off in range(0, NF * 8 + 64, 64):  # the row need not start on a cache line
            line = builder.gep(base, [ir.Constant(ir.IntType(64), off)])
            builder.call(fn, [line, write, locality, data])
        return context.get_dummy_value()

    return types.void(arr, i), codegen


_prefetch_row: Any = intrinsic(_prefetch_row_impl)
"""_prefetch_row(F, i): ask for the cache lines of F[i] (compiled code only; a hint, never
faults, even past the end)."""

# ------------------------------------------------------------------------------- rotations
# The lecture path does numpy's operations in numpy's order (motion/reference.py; the lecture
# fixtures are bit for bit): a quaternion is normalized as q / sqrt(np.dot(q, q)) and np.dot of
# 3- and 4-vectors is OpenBLAS's ddot, a chain of fused multiply-adds from 0 (x86-64 with FMA).


def _fma_typing(typingctx: Any, a: Any, b: Any, c: Any) -> Any:
    """fma(a, b, c) = a·b + c rounded once (llvm.fma.f64), as C's fma and Python 3.13's math.fma."""
    sig = types.float64(types.float64, types.float64, types.float64)

    def codegen(context: Any, builder: Any, signature: Any, args: Any) -> Any:
        return builder.fma(*args)

    return sig, codegen


_fma: Any = intrinsic(_fma_typing)


@numba.njit(**_INLINE)
def _dot3(a0: float, a1: float, a2: float, b0: float, b1: float, b2: float) -> float:
    """np.dot of two 3-vectors (OpenBLAS ddot: fused multiply-adds in order from 0)."""
    return _fma(a2, b2, _fma(a1, b1, _fma(a0, b0, 0.0)))


@numba.njit(**_INLINE)
def _dot4(
    a0: float, a1: float, a2: float, a3: float, b0: float, b1: float, b2: float, b3: float
) -> float:
    """np.dot of two 4-vectors (OpenBLAS ddot: fused multiply-adds in order from 0)."""
    return _fma(a3, b3, _fma(a2, b2, _fma(a1, b1, _fma(a0, b0, 0.0))))


def _div4_typing(typingctx: Any, w: Any, x: Any, y: Any, z: Any, n: Any) -> Any:
    """(w/n, x/n, y/n, z/n) as one vector division (each lane IEEE-rounded: the same bits)."""
    f8 = types.float64
    sig = types.UniTuple(f8, 4)(f8, f8, f8, f8, f8)

    def codegen(context: Any, builder: Any, signature: Any, args: Any) -> Any:
        vt = ir.VectorType(ir.DoubleType(), 4)
        v = ir.Constant(vt, ir.Undefined)
        d = ir.Constant(vt, ir.Undefined)
        for k in range(4):
            v = builder.insert_element(v, args[k], ir.Constant(ir.IntType(32), k))
            d = builder.insert_element(d, args[4], ir.Constant(ir.IntType(32), k))
        q = builder.fdiv(v, d)
        out = [builder.extract_element(q, ir.Constant(ir.IntType(32), k)) for k in range(4)]
        return context.make_tuple(builder, signature.return_type, out)

    return sig, codegen


_div4: Any = intrinsic(_div4_typing)


@numba.njit(**_INLINE)
def _unit4(w: float, x: float, y: float, z: float) -> tuple[float, float, float, float]:
    """pose.normalize_quat: q / np.linalg.norm(q) (a division, not a product by 1/|q|)."""
    n = math.sqrt(_dot4(w, x, y, z, w, x, y, z))
    return _div4(w, x, y, z, n)


@numba.njit(**_INLINE)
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


@numba.njit(**_INLINE)
def _slerp_prep(
    a0: float, a1: float, a2: float, a3: float, b0: float, b1: float, b2: float, b3: float
) -> tuple[float, float, float, float, float, float, float, float, float, float]:
    """The part of pose.slerp(a, b, ·) that does not depend on t: (a (4) normalized, b (4)
    normalized and turned to the short way, theta, sin(theta) or 0 for the normalized lerp)."""
    a0, a1, a2, a3 = _unit4(a0, a1, a2, a3)
    b0, b1, b2, b3 = _unit4(b0, b1, b2, b3)
    d = _dot4(a0, a1, a2, a3, b0, b1, b2, b3)
    if d < 0.0:
        b0, b1, b2, b3, d = -b0, -b1, -b2, -b3, -d
    theta = math.acos(min(1.0, d))
    s = math.sin(theta)
    return a0, a1, a2, a3, b0, b1, b2, b3, theta, (s if s >= _LERP_BELOW_SIN else 0.0)


@numba.njit(**_INLINE)
def _slerp_eval(
    a0: float, a1: float, a2: float, a3: float, b0: float, b1: float, b2: float, b3: float,
    theta: float, s: float, t: float,
) -> tuple[float, float, float, float]:  # fmt: skip
    """slerp at t from _slerp_prep's (a, b, theta, s), normalized: pose.slerp's expressions."""
    if s == 0.0:
        r0 = a0 + (b0 - a0) * t
        r1 = a1 + (b1 - a1) * t
        r2 = a2 + (b2 - a2) * t
        r3 = a3 + (b3 - a3) * t
    else:
        if t == 1.0:  # arrived: sin(0·theta) / s and sin(theta) / s are 0 and 1, exactly
            wa, wb = 0.0, 1.0
        else:
            wa = math.sin((1.0 - t) * theta) / s
            wb = math.sin(t * theta) / s
        r0 = wa * a0 + wb * b0
        r1 = wa * a1 + wb * b1
        r2 = wa * a2 + wb * b2
        r3 = wa * a3 + wb * b3
    return _unit4(r0, r1, r2, r3)


@numba.njit(**_INLINE)
def _slerp4(
    a0: float, a1: float, a2: float, a3: float, b0: float, b1: float, b2: float, b3: float,
    t: float,
) -> tuple[float, float, float, float]:  # fmt: skip
    """pose.slerp((a0..a3), (b0..b3), t): shortest path, normalized lerp when nearly parallel."""
    p0, p1, p2, p3, q0, q1, q2, q3, theta, s = _slerp_prep(a0, a1, a2, a3, b0, b1, b2, b3)
    return _slerp_eval(p0, p1, p2, p3, q0, q1, q2, q3, theta, s, t)


@numba.njit(**_INLINE)
def _rot_setup(F: Any, i: int) -> None:
    """Prepare the segment's slerp(q0, q_t, ·) once (_slerp_prep): q0 normalized in place;
    F_ROT = (b (4), theta, sin(theta) or 0), or (the slerp (4), ROT_FIXED, 0) when it is the
    same for every t."""
    q0, r = F_SEG_Q0, F_ROT
    p = _slerp_prep(
        F[i, q0], F[i, q0 + 1], F[i, q0 + 2], F[i, q0 + 3],
        F[i, F_TQ], F[i, F_TQ + 1], F[i, F_TQ + 2], F[i, F_TQ + 3],
    )  # fmt: skip
    F[i, q0], F[i, q0 + 1], F[i, q0 + 2], F[i, q0 + 3] = p[0], p[1], p[2], p[3]
    F[i, r], F[i, r + 1], F[i, r + 2], F[i, r + 3] = p[4], p[5], p[6], p[7]
    F[i, r + 4], F[i, r + 5] = p[8], p[9]
    if p[9] == 0.0 and p[0] == p[4] and p[1] == p[5] and p[2] == p[6] and p[3] == p[7]:
        # a segment that does not turn: the normalized lerp's a + (b − a)·t is a (a zero as
        # +0) for every t, so its slerp is one quaternion, computed once (theta = −1 says so)
        c = _unit4(p[0] + 0.0, p[1] + 0.0, p[2] + 0.0, p[3] + 0.0)  # _slerp_eval's lerp at t = 0
        F[i, r], F[i, r + 1], F[i, r + 2], F[i, r + 3] = c[0], c[1], c[2], c[3]
        F[i, r + 4] = ROT_FIXED


@numba.njit(cache=True)
def rot_setup_all(F: Any) -> None:
    """_rot_setup for every walker (after a reset or a mode change)."""
    for i in range(F.shape[0]):
        _rot_setup(F, i)


@numba.njit(**_INLINE)
def _rot_at(F: Any, i: int, t: float, out: int) -> None:
    """F[i, out:out+4] = slerp(q0, q_t, t) from the prepared F_ROT."""
    q0, r = F_SEG_Q0, F_ROT
    if F[i, r + 4] == ROT_FIXED:  # a segment that does not turn (_rot_setup)
        for c in range(4):
            F[i, out + c] = F[i, r + c]
        return
    r0, r1, r2, r3 = _slerp_eval(
        F[i, q0], F[i, q0 + 1], F[i, q0 + 2], F[i, q0 + 3],
        F[i, r], F[i, r + 1], F[i, r + 2], F[i, r + 3], F[i, r + 4], F[i, r + 5], t,
    )  # fmt: skip
    F[i, out], F[i, out + 1], F[i, out + 2], F[i, out + 3] = r0, r1, r2, r3


@numba.njit(**_INLINE)
def _orient(
    tilt: bool, hw: float, hx: float, hy: float, hz: float, nx: float, ny: float, nz: float
) -> tuple[float, float, float, float]:
    """The target orientation: the heading (upright), or the heading tilted so that the body's
    up axis is the ground normal n (the shortest rotation of +Z onto n, after the heading)."""
    qw, qx, qy, qz = _unit4(hw, hx, hy, hz)
    if not tilt or (nx == 0.0 and ny == 0.0) or nz != nz:
        return qw, qx, qy, qz
    # the rotation taking +Z to n: axis z × n, angle acos(n_z); as a quaternion (1 + n_z, z × n)
    tw, tx, ty = 1.0 + nz, -ny, nx
    tn = math.sqrt(tw * tw + tx * tx + ty * ty)
    rw, rx, ry, rz = _qmul(tw / tn, tx / tn, ty / tn, 0.0, qw, qx, qy, qz)
    rn = math.sqrt(rw * rw + rx * rx + ry * ry + rz * rz)
    return rw / rn, rx / rn, ry / rn, rz / rn


# --------------------------------------------------------------------------- interpolation


@numba.njit(**_INLINE)
def _fractions(mode: int, dt: float, rate: float) -> tuple[float, float]:
    """interpolation.segment_fractions: mode 0 none, 1 linear, 2 exponential."""
    if mode == 0:
        return 1.0, 1.0
    if mode == 1:
        v = min(max(dt * rate, 0.0), 1.0)
        return v, v
    e = _FPS * max(dt, 0.0)
    # (1 − f)^e with the C library's pow, as np.power computes it (on AVX-512, numpy's own SVML
    # pow rounds ~5 % of these differently: tests/motion/test_lecture_fixtures.py)
    return 1.0 - (1.0 - _POS_FACTOR) ** e, 1.0 - (1.0 - _SLERP_FACTOR) ** e


@numba.njit(**_INLINE)
def _segment_pose(F: Any, i: int, t: float, mode: int, rate: float, out_p: int, out_q: int) -> None:
    """F[i, out_p:+3], F[i, out_q:+4] = the time-based segment's pose at t (out may be the
    segment start: each component is read before it is written)."""
    vp, vq = _fractions(mode, t - F[i, F_SEG_T0], rate)
    for c in range(3):
        F[i, out_p + c] = F[i, F_SEG_P0 + c] + (F[i, F_TP + c] - F[i, F_SEG_P0 + c]) * vp
    _rot_at(F, i, vq, out_q)


@numba.njit(**_INLINE)
def _linear_frame(F: Any, ints: Any, i: int, ratio: float) -> None:
    """One frame of the lecture's frame-counted split v = i·rate/fps."""
    if ints[i, I_FRESH]:
        ints[i, I_FRESH] = 0
    else:
        ints[i, I_FRAMES] += 1
    v = min(max(ints[i, I_FRAMES] * ratio, 0.0), 1.0)
    for c in range(3):
        F[i, F_CP + c] = F[i, F_SEG_P0 + c] + (F[i, F_TP + c] - F[i, F_SEG_P0 + c]) * v
    _rot_at(F, i, v, F_CQ)


@numba.njit(**_INLINE)
def _lecture_step(F: Any, i: int) -> None:
    """One frame of GLSphereInt3D::interpolateMat."""
    d0 = F[i, F_TP] - F[i, F_CP]
    d1 = F[i, F_TP + 1] - F[i, F_CP + 1]
    d2 = F[i, F_TP + 2] - F[i, F_CP + 2]
    dist = math.sqrt(_dot3(d0, d1, d2, d0, d1, d2))
    e0 = F[i, F_TQ] - F[i, F_CQ]
    e1 = F[i, F_TQ + 1] - F[i, F_CQ + 1]
    e2 = F[i, F_TQ + 2] - F[i, F_CQ + 2]
    e3 = F[i, F_TQ + 3] - F[i, F_CQ + 3]
    dq = math.sqrt(_dot4(e0, e1, e2, e3, e0, e1, e2, e3))
    if dist <= _STOP_DIST and dq <= _STOP_QUAT:
        return
    F[i, F_CP] += d0 * _POS_FACTOR
    F[i, F_CP + 1] += d1 * _POS_FACTOR
    F[i, F_CP + 2] += d2 * _POS_FACTOR
    r0, r1, r2, r3 = _slerp4(
        F[i, F_CQ], F[i, F_CQ + 1], F[i, F_CQ + 2], F[i, F_CQ + 3],
        F[i, F_TQ], F[i, F_TQ + 1], F[i, F_TQ + 2], F[i, F_TQ + 3], _SLERP_FACTOR,
    )  # fmt: skip
    F[i, F_CQ], F[i, F_CQ + 1], F[i, F_CQ + 2], F[i, F_CQ + 3] = r0, r1, r2, r3


@numba.njit(**_INLINE)
def _mode_pose(F: Any, ints: Any, i: int, t: float, prm: Any) -> None:
    """F_CP, F_CQ = the pose at t in the mode in force (one frame if frame-counted)."""
    mode = int(prm[P_MODE])
    if mode == 0:
        for c in range(3):
            F[i, F_CP + c] = F[i, F_TP + c]
        for c in range(4):
            F[i, F_CQ + c] = F[i, F_TQ + c]
    elif prm[P_PER_FRAME] == 0.0:
        _segment_pose(F, i, t, mode, prm[P_RATE], F_CP, F_CQ)
    elif mode == 1:
        _linear_frame(F, ints, i, prm[P_RATIO])
    else:
        _lecture_step(F, i)


# ----------------------------------------------------------------------------------- ground


@numba.njit(**_INLINE)
def _ground(
    kind: int, hz: Any, gb: Any, x: float, y: float, z_ref: float
) -> tuple[float, float, float, float]:
    """(z, nx, ny, nz) of the ground under (x, y) at or below z_ref; NaN where there is none.
    ``kind`` GROUND_HEIGHTFIELD: hz the heights, gb = (dx, dy, x0, y0); GROUND_GRID: hz the
    vertices, gb the grid index's buffer."""
    z, nx, ny, nz, _ = _ground_hinted(kind, hz, gb, x, y, z_ref, -1)
    return z, nx, ny, nz


@numba.njit(**_INLINE)
def _ground_hinted(
    kind: int, hz: Any, gb: Any, x: float, y: float, z_ref: float, hint: int
) -> tuple[float, float, float, float, int]:
    """_ground and the grid index's row of the face found (-1: none; on a heightfield its
    face), which the next query of the same walker takes as its ``hint``: the face tried first
    (surface/_kernels.py grid_ground; the answer is the same for any hint)."""
    if kind == GROUND_HEIGHTFIELD:
        return _hf_point(hz, gb[0], gb[1], gb[2], gb[3], x, y, z_ref)
    return grid_ground(gb, hz, x, y, z_ref, hint)


@numba.njit(cache=True)
def ground_z(kind: int, hz: Any, gb: Any, x: float, y: float, z_ref: float) -> float:
    """The z of _ground (for the tests)."""
    return _ground(kind, hz, gb, x, y, z_ref)[0]


@numba.njit(**_INLINE)
def _tan(nz: float) -> float:
    """tan of the slope of ground with unit normal z-component nz."""
    return math.sqrt(max(0.0, 1.0 - nz * nz)) / nz


# ----------------------------------------------------------------------------------- rules


@numba.njit(**_CALLED)
def _accept(
    prm: Any, kind: int, hz: Any, gb: Any, ob: Any, px: float, py: float, gp: float,
    tan_p: float, qx: float, qy: float, hint: int,
) -> tuple[int, float, float, float, float, bool]:  # fmt: skip
    """Whether a step from (px, py) (ground gp, slope tan_p) to (qx, qy) is taken, by the rules.

    Returns (status, ground z, normal (3) at q, falls): status ST_OK (falls: the step goes over
    a ledge and the walker falls) or why it is refused. ``hint``: the walker's ground hint
    (I_HINT; any value gives the same answer).
    """
    z_ref = gp + prm[P_STEP_HEIGHT]
    gq, nx, ny, nz, row = _ground_hinted(kind, hz, gb, qx, qy, z_ref, hint)
    if gq != gq:
        if (prm[P_MAX_UP] < math.inf or prm[P_SLOPE_LIMIT] != 0.0) and z_ref < math.inf:
            above, _, _, anz, _ = _ground_hinted(kind, hz, gb, qx, qy, math.inf, hint)
            if above == above:  # ground, but higher than the step height: a slope or a wall
                if prm[P_SLOPE_LIMIT] != 0.0 and anz < prm[P_COS_SLOPE] - SLOPE_TOLERANCE:
                    return ST_TOO_STEEP, gq, nx, ny, nz, False
                return ST_STEP_TOO_HIGH, gq, nx, ny, nz, False
        return ST_NO_GROUND, gq, nx, ny, nz, False
    if prm[P_SLOPE_LIMIT] != 0.0 and nz < prm[P_COS_SLOPE] - SLOPE_TOLERANCE:
        return ST_TOO_STEEP, gq, nx, ny, nz, False
    dist = math.sqrt((qx - px) ** 2 + (qy - py) ** 2)
    tan_q = _tan(nz)
    smooth = dist * max(tan_p, tan_q)  # what the slopes at both ends explain of a rise or drop
    if (gq - gp) - smooth > prm[P_MAX_UP]:
        return ST_STEP_TOO_HIGH, gq, nx, ny, nz, False
    falls = False
    if (gp - gq) - smooth > prm[P_MAX_DOWN]:
        if prm[P_LEDGE_FALL] == 0.0:
            return ST_LEDGE, gq, nx, ny, nz, False
        falls = True
    r = prm[P_RADIUS]
    if r > 0.0:
        code = _footprint(prm, kind, hz, gb, qx, qy, gq, tan_q, r, row)
        if code != ST_OK:
            return code, gq, nx, ny, nz, False
        if prm[P_COLLIDE] != 0.0:
            # the sphere (centre height over the ground, the footprint's radius) touches no
            # non-walkable triangle
            d = obstacle_nearest(ob, qx, qy, gq + prm[P_HEIGHT], r)[0]
            if d < r:
                return ST_BLOCKED, gq, nx, ny, nz, False
    return ST_OK, gq, nx, ny, nz, falls


@numba.njit(**_INLINE)
def _covered(prm: Any, inv_s: float, x: float, y: float) -> bool:
    """Whether (x, y) is in a cell the coverage grid (in prm) marks: ground everywhere in it."""
    fi = (x - prm[P_COV_X0]) * inv_s
    fj = (y - prm[P_COV_Y0]) * inv_s
    nx = prm[P_COV_NX]
    if not (0.0 <= fi < nx and 0.0 <= fj < prm[P_COV_NY]):
        return False
    return prm[N_PARAMS + int(fj) * int(nx) + int(fi)] != 0.0


@numba.njit(**_CALLED)
def _footprint(
    prm: Any, kind: int, hz: Any, gb: Any, x: float, y: float, g: float, tan_g: float, r: float,
    hint: int,
) -> int:  # fmt: skip
    """Whether a footprint of radius r at (x, y) (ground g) has ground all round: probes (rays
    from above) at the radius in 8 directions (world-fixed: the shape does not turn with the step). ST_NO_GROUND
    at the outer edge; ST_LEDGE where a probe finds a drop beyond max_step_down and ``ledge`` is
    "block". On a heightfield without "block" the probes reduce to the grid's rectangle shrunk
    by r (the same answer, without the queries); on a mesh without "block" a probe in a cell of
    the coverage grid (in prm, motion/coverage.py) has ground without a query."""
    block = prm[P_LEDGE_FALL] == 0.0
    if kind == GROUND_HEIGHTFIELD:
        rows, cols = hz.shape
        x0, y0 = gb[2], gb[3]
        if not (
            x0 <= x - r
            and x + r <= x0 + (cols - 1) * gb[0]
            and y0 <= y - r
            and y + r <= y0 + (rows - 1) * gb[1]
        ):
            return ST_NO_GROUND
        if not block:
            return ST_OK
    # on a mesh without "block", a probe in a cell the coverage grid marks has ground: no query
    inv_s = prm[P_COV_INV_S] if not block else 0.0
    d = r * math.sqrt(0.5)
    for k in range(8):
        if k < 4:
            dx = r if k == 0 else (-r if k == 1 else 0.0)
            dy = r if k == 2 else (-r if k == 3 else 0.0)
        else:
            dx = d if k % 2 == 0 else -d
            dy = d if k < 6 else -d
        if inv_s != 0.0 and _covered(prm, inv_s, x + dx, y + dy):
            continue
        g2, _, _, n2z, _ = _ground_hinted(kind, hz, gb, x + dx, y + dy, math.inf, hint)
        if g2 != g2:
            return ST_NO_GROUND
        if block and (g - g2) - r * max(tan_g, _tan(n2z)) > prm[P_MAX_DOWN]:
            return ST_LEDGE
    return ST_OK


@numba.njit(**_CALLED)
def _move(
    prm: Any, kind: int, hz: Any, gb: Any, ob: Any, px: float, py: float, gp: float,
    tan_p: float, dx: float, dy: float, hint: int,
) -> tuple[int, float, float, float, float, float, float, bool]:  # fmt: skip
    """The step (dx, dy) from (px, py), with slide: (status, x, y, ground z, normal (3), falls).

    A refused step (status says why) with ``slide`` on goes as far as it may (the contact, by
    bisection), then takes the rest of the step along the blocking boundary, as move_and_slide
    does: the rest projected on directions turned ±5°, ±10°, ... ±85° from it, the first that is
    accepted. x, y = px, py (and z NaN) when it does not move at all.
    """
    code, g, nx, ny, nz, falls = _accept(
        prm, kind, hz, gb, ob, px, py, gp, tan_p, px + dx, py + dy, hint
    )
    if code == ST_OK:
        return code, px + dx, py + dy, g, nx, ny, nz, falls
    if prm[P_SLIDE] == 0.0:
        return code, px, py, math.nan, nx, ny, nz, False
    lo, hi = 0.0, 1.0
    cg, cnx, cny, cnz = math.nan, math.nan, math.nan, math.nan
    for _ in range(CONTACT_BISECTIONS):
        mid = 0.5 * (lo + hi)
        c2, g2, n2x, n2y, n2z, f2 = _accept(
            prm, kind, hz, gb, ob, px, py, gp, tan_p, px + mid * dx, py + mid * dy, hint
        )
        if c2 == ST_OK and not f2:
            lo = mid
            cg, cnx, cny, cnz = g2, n2x, n2y, n2z
        else:
            hi = mid
    cx = px + lo * dx
    cy = py + lo * dy
    if lo == 0.0:
        cg = gp
        tan_c = tan_p
    else:
        tan_c = _tan(cnz)
    rx = (1.0 - lo) * dx
    ry = (1.0 - lo) * dy
    for k in range(1, SLIDE_TRIES + 1):
        phi = k * SLIDE_ANGLE_STEP
        c = math.cos(phi)
        s = math.sin(phi)
        for side in range(2):
            sn = s if side == 0 else -s
            sx = c * (c * rx - sn * ry)
            sy = c * (sn * rx + c * ry)
            c2, g2, n2x, n2y, n2z, f2 = _accept(
                prm, kind, hz, gb, ob, cx, cy, cg, tan_c, cx + sx, cy + sy, hint
            )
            if c2 == ST_OK and not f2:
                return code, cx + sx, cy + sy, g2, n2x, n2y, n2z, False
    if lo > 0.0:
        return code, cx, cy, cg, cnx, cny, cnz, False
    return code, px, py, math.nan, nx, ny, nz, False


@numba.njit(**_CALLED)
def _find_pop(F: Any, i: int, tc: float, prm: Any, kind: int, hz: Any, gb: Any, hint: int) -> None:
    """Where on the new segment the ground rises by a discontinuity (a step climbed), and by how
    much: bisection on the segment for the jump; sets the pending pop (F_POP_*) if there is one.

    The ground is queried as the on-ground re-projection will query it (the line's z − height
    + step_height), so the frames see the jump where it was found.
    """
    h = prm[P_HEIGHT]
    sh = prm[P_STEP_HEIGHT]
    x0, y0, z0 = F[i, F_SEG_P0], F[i, F_SEG_P0 + 1], F[i, F_SEG_P0 + 2]
    ex_, ey_, ez_ = F[i, F_TP] - x0, F[i, F_TP + 1] - y0, F[i, F_TP + 2] - z0
    length = math.sqrt(ex_ * ex_ + ey_ * ey_)
    ga, _, _, nza, _ = _ground_hinted(kind, hz, gb, x0, y0, (z0 - h) + sh, hint)
    if ga != ga:
        return
    xb, yb, zb_ref = x0 + ex_, y0 + ey_, (z0 + ez_ - h) + sh
    if kind == GROUND_HEIGHTFIELD and xb == F[i, F_TP] and yb == F[i, F_TP + 1] and xb * yb != 0.0:
        # the target's own point (not a signed zero): a heightfield's ground there is the
        # step's (F_TGZ, F_TN), whatever z_ref, which only says whether it counts
        gbb = F[i, F_TGZ] if F[i, F_TGZ] <= zb_ref else math.nan
        nzb = F[i, F_TN + 2]
    else:
        gbb, _, _, nzb, _ = _ground_hinted(kind, hz, gb, xb, yb, zb_ref, hint)
    if gbb != gbb:
        return
    ta = _tan(nza)
    tb = _tan(nzb)
    if (gbb - ga) - length * max(ta, tb) <= POP_MIN_M:
        return
    a, b = 0.0, 1.0
    while (b - a) > POP_BISECT_TOL:
        m = 0.5 * (a + b)
        xm, ym, zm = x0 + ex_ * m, y0 + ey_ * m, (z0 + ez_ * m - h) + sh
        gm, _, _, nzm, _ = _ground_hinted(kind, hz, gb, xm, ym, zm, hint)
        if gm != gm:
            return
        tm = _tan(nzm)
        left = (gm - ga) - length * (m - a) * max(ta, tm)
        right = (gbb - gm) - length * (b - m) * max(tm, tb)
        if max(left, right) <= POP_MIN_M:
            return  # no jump: the rise is the slopes'
        if left >= right:
            b, gbb, tb = m, gm, tm
        else:
            a, ga, ta = m, gm, tm
    jump = gbb - ga
    if jump <= POP_MIN_M:
        return
    # the jump is in (a, b], a within POP_BISECT_TOL of it: a frame at or past a shows it
    F[i, F_POP_U] = a
    F[i, F_POP_DZ] = jump
    mode = int(prm[P_MODE])
    if mode == 0:
        F[i, F_POP_T] = tc
    elif prm[P_PER_FRAME] != 0.0:
        F[i, F_POP_T] = math.inf  # dated at the frame that passes a
    elif mode == 1:
        F[i, F_POP_T] = tc + a / prm[P_RATE]
    else:  # 1 − 0.92^(60·dt) = a
        F[i, F_POP_T] = tc + math.log(1.0 - a) / (_FPS * _LN_KEEP_POS)


@numba.njit(**_INLINE)
def _fraction_along(F: Any, i: int) -> float:
    """How far (0..1) the current position is along the segment, in x, y (1: no length)."""
    ex_ = F[i, F_TP] - F[i, F_SEG_P0]
    ey_ = F[i, F_TP + 1] - F[i, F_SEG_P0 + 1]
    ll = ex_ * ex_ + ey_ * ey_
    if ll == 0.0:
        return 1.0
    return ((F[i, F_CP] - F[i, F_SEG_P0]) * ex_ + (F[i, F_CP + 1] - F[i, F_SEG_P0 + 1]) * ey_) / ll


@numba.njit(**_INLINE)
def _apply_pop(F: Any, i: int, t_pop: float, prm: Any) -> None:
    """The pending pop happens at t_pop: the shown z keeps where it was and decays to the ground."""
    z = F[i, F_ZOFF]
    if z != 0.0:
        z *= math.exp(-(t_pop - F[i, F_ZOFF_T]) / prm[P_ZTAU])
    F[i, F_ZOFF] = z - F[i, F_POP_DZ]
    F[i, F_ZOFF_T] = t_pop
    F[i, F_POP_U] = math.inf


# ----------------------------------------------------------------------------------- events


@numba.njit(**_CALLED)
def _event(
    i: int, te: float, a: int, prm: Any, yaw: Any, F: Any, ints: Any, kind: int, hz: Any,
    gb: Any, ob: Any,
) -> None:  # fmt: skip
    """One key event (action a: 0 forward, 1 back, 2 left, 3 right) of walker i at time te."""
    tc = max(te, F[i, F_FLOOR])
    F[i, F_FLOOR] = tc
    ints[i, I_EVENTS] += 1
    if tc < F[i, F_FALL_LAND]:
        ints[i, I_STATUS] = ST_FALLING  # no air control: keys during a fall do nothing
        return
    if F[i, F_POP_U] <= 1.0:
        mode = int(prm[P_MODE])
        if mode == 0:
            u = 1.0
        elif prm[P_PER_FRAME] != 0.0:
            u = _fraction_along(F, i)
        else:
            u = _fractions(mode, tc - F[i, F_SEG_T0], prm[P_RATE])[0]
        if u >= F[i, F_POP_U]:
            _apply_pop(F, i, min(F[i, F_POP_T], tc), prm)
        else:
            F[i, F_POP_U] = math.inf  # not reached: the new segment looks for it again
    hw, hx, hy, hz_ = F[i, F_HEAD], F[i, F_HEAD + 1], F[i, F_HEAD + 2], F[i, F_HEAD + 3]
    gp = F[i, F_TGZ]
    x, y, g = F[i, F_TP], F[i, F_TP + 1], gp
    nx, ny, nz = F[i, F_TN], F[i, F_TN + 1], F[i, F_TN + 2]
    move = a < 2
    falls = False
    if not move:
        c, sn = (yaw[0], yaw[1]) if a == 2 else (yaw[2], yaw[3])
        hw, hx, hy, hz_ = _unit4(*_qmul(hw, hx, hy, hz_, c, 0.0, 0.0, sn))
    else:
        # pose.quat_rotate(h, (1, 0, 0)): (h · (0, 1, 0, 0)) · conj(h), vector part
        tw, tx, ty, tz = _qmul(hw, hx, hy, hz_, 0.0, 1.0, 0.0, 0.0)
        _, fx, fy, _ = _qmul(tw, tx, ty, tz, hw, -hx, -hy, -hz_)
        sign = 1.0 if a == 0 else -1.0
        step = prm[P_STEP]
        if prm[P_CONST_SPEED] != 0.0 and nz == nz:
            # the step's length along the surface: the horizontal part of it on the slope ahead
            slope = -(nx * sign * fx + ny * sign * fy) / nz
            step = step / math.sqrt(1.0 + slope * slope)
        dx = sign * step * fx
        dy = sign * step * fy
        code, x, y, g, nx, ny, nz, falls = _move(
            prm,
            kind,
            hz,
            gb,
            ob,
            F[i, F_TP],
            F[i, F_TP + 1],
            gp,
            _tan(F[i, F_TN + 2]),
            dx,
            dy,
            ints[i, I_HINT],
        )
        ints[i, I_STATUS] = ST_FALLING if falls else code
        if g != g:
            return  # refused, nowhere to slide: the target stays
    # the new segment starts at the pose the object has at tc, written over the old start
    mode = int(prm[P_MODE])
    if mode == 0:
        for c in range(3):
            F[i, F_SEG_P0 + c] = F[i, F_TP + c]
        for c in range(4):
            F[i, F_SEG_Q0 + c] = F[i, F_TQ + c]
    elif prm[P_PER_FRAME] != 0.0:
        for c in range(3):
            F[i, F_SEG_P0 + c] = F[i, F_CP + c]
        for c in range(4):
            F[i, F_SEG_Q0 + c] = F[i, F_CQ + c]
    else:
        _segment_pose(F, i, tc, mode, prm[P_RATE], F_SEG_P0, F_SEG_Q0)
    qw, qx, qy, qz = _orient(prm[P_TILT] != 0.0, hw, hx, hy, hz_, nx, ny, nz)
    q0 = F_SEG_Q0
    if _dot4(qw, qx, qy, qz, F[i, q0], F[i, q0 + 1], F[i, q0 + 2], F[i, q0 + 3]) < 0.0:
        qw, qx, qy, qz = -qw, -qx, -qy, -qz
    F[i, F_HEAD], F[i, F_HEAD + 1], F[i, F_HEAD + 2], F[i, F_HEAD + 3] = hw, hx, hy, hz_
    F[i, F_TQ], F[i, F_TQ + 1], F[i, F_TQ + 2], F[i, F_TQ + 3] = qw, qx, qy, qz
    if move:
        if falls:
            F[i, F_FALL_T0] = tc
            F[i, F_FALL_Z0] = gp + prm[P_HEIGHT]
            F[i, F_FALL_LAND] = tc + math.sqrt(2.0 * (gp - g) / prm[P_GRAVITY])
        F[i, F_TP] = x
        F[i, F_TP + 1] = y
        F[i, F_TP + 2] = g + prm[P_HEIGHT]
        F[i, F_TGZ] = g
        F[i, F_TN], F[i, F_TN + 1], F[i, F_TN + 2] = nx, ny, nz
    F[i, F_SEG_T0] = tc
    _rot_setup(F, i)
    ints[i, I_FRAMES] = 0
    ints[i, I_FRESH] = 1
    if (
        move
        and not falls
        and prm[P_ZTAU] > 0.0
        and g > gp
        and (prm[P_ON_GROUND] != 0.0 or mode == 0)
    ):
        _find_pop(F, i, tc, prm, kind, hz, gb, ints[i, I_HINT])


# ------------------------------------------------------------------------------------- pose


@numba.njit(**_INLINE)
def _pose(i: int, t: float, prm: Any, F: Any, ints: Any, kind: int, hz: Any, gb: Any) -> None:
    """The shown pose at t: the mode's pose, a fall, the on-ground re-projection, smoothing."""
    _mode_pose(F, ints, i, t, prm)
    F[i, F_SH] = F[i, F_CP]
    F[i, F_SH + 1] = F[i, F_CP + 1]
    F[i, F_SH + 2] = F[i, F_CP + 2]
    land = F[i, F_FALL_LAND]
    if land > -math.inf:
        if t < land:  # z = z0 − ½·g·t²
            dt = t - F[i, F_FALL_T0]
            F[i, F_SH + 2] = F[i, F_FALL_Z0] - 0.5 * prm[P_GRAVITY] * dt * dt
            return
        F[i, F_FALL_LAND] = -math.inf
        if ints[i, I_STATUS] == ST_FALLING:
            ints[i, I_STATUS] = ST_OK
    h = prm[P_HEIGHT]
    if prm[P_ON_GROUND] != 0.0:
        x = F[i, F_CP]
        y = F[i, F_CP + 1]
        z_ref = (F[i, F_CP + 2] - h) + prm[P_STEP_HEIGHT]
        g, _, _, _, row = _ground_hinted(kind, hz, gb, x, y, z_ref, ints[i, I_HINT])
        if g != g:  # a straight line more than step_height under a crest takes the top
            g, _, _, _, row = _ground_hinted(kind, hz, gb, x, y, math.inf, ints[i, I_HINT])
        if kind != GROUND_HEIGHTFIELD:  # (a heightfield needs no hint: no store per walker)
            ints[i, I_HINT] = row
        if g == g:
            F[i, F_SH + 2] = g + h
    tau = prm[P_ZTAU]
    if tau > 0.0:
        # the pop happens at the first frame whose pose is past it (where the re-projection
        # above found the upper ground), dated at its exact time in the time-based modes
        if F[i, F_POP_U] <= 1.0 and _fraction_along(F, i) >= F[i, F_POP_U]:
            _apply_pop(F, i, min(F[i, F_POP_T], t), prm)
        z = F[i, F_ZOFF]
        if z != 0.0:
            off = z * math.exp(-(t - F[i, F_ZOFF_T]) / tau)
            F[i, F_SH + 2] += off


# ------------------------------------------------------------------------------------- tick


@numba.njit(**_INLINE)
def _cap_events(
    i: int, t: float, rate: float, cap: int, kp: Any, kr: Any, kk: Any, kpend: Any, knext: Any
) -> None:
    """At most ``cap`` due events per key: older ones are dropped (bounded work after a gap)."""
    for r in range(8):
        if knext[r, i] > t or not kpend[r, i]:
            continue
        tp = kp[r, i]
        last = math.floor((t - tp) * rate)
        if last - kk[r, i] + 1 <= cap:
            continue
        k = int(last)
        while k > kk[r, i] and (tp + k / rate > t or tp + k / rate >= kr[r, i]):
            k -= 1
        first = k - cap + 1
        if first > kk[r, i]:
            kk[r, i] = first
            knext[r, i] = tp + first / rate


@numba.njit(**_INLINE)
def _yaw_halves(turn: float) -> tuple[float, float, float, float]:
    """cos and sin of yaw/2 for a left (yaw = turn) and a right (yaw = −turn) event."""
    yl = 1.0 * turn
    yr = -1.0 * turn
    return math.cos(yl / 2.0), math.sin(yl / 2.0), math.cos(yr / 2.0), math.sin(yr / 2.0)


#: Rows of the tick's per-chunk summary: the earliest next event time (a lower bound: a hold
#: released since may have no event then), the latest segment start, whether any pose is
#: unsettled (falling, a smoothing offset or a pending pop), the fewest frames of a frame-counted
#: split (-1 when one has just started).
S_NEXT, S_SEG_T0_MAX, S_BUSY, S_FRAMES_MIN = 0, 1, 2, 3
N_SUMMARY = 4
#: Walkers per call of :func:`tick` on a thread, about (the walkers are split into equal chunks).
TICK_CHUNK = 16384
#: Crowds at least this large tick on all cores.
PARALLEL_MIN_WALKERS = 8192


@numba.njit(**_INLINE)
def _events(
    i: int, due: float, prm: Any, yaw: Any, kp: Any, kr: Any, kk: Any, kpend: Any, knext: Any,
    F: Any, ints: Any, kind: int, hz: Any, gb: Any, ob: Any,
) -> float:  # fmt: skip
    """Walker i's due events (time <= due) in (time, action) order; returns its earliest next
    event time (the least of its 8 key rows')."""
    rate = prm[P_RATE]
    _cap_events(i, due, rate, int(prm[P_MAX_EVENTS]), kp, kr, kk, kpend, knext)
    frame_split = prm[P_PER_FRAME] != 0.0 and int(prm[P_MODE]) == 1
    first = True
    while True:
        # the next due event: earliest time, ties in action order (an older hold first)
        best_r = -1
        best_te = math.inf
        for a in range(4):
            for slot in range(2):
                r = a + 4 * (1 - slot)
                if knext[r, i] > due:
                    continue
                if not kpend[r, i]:
                    knext[r, i] = math.inf
                    continue
                te = kp[r, i] + kk[r, i] / rate  # timing.event_time
                if te >= kr[r, i]:
                    kpend[r, i] = False
                    knext[r, i] = math.inf
                    continue
                if te < best_te:
                    best_te = te
                    best_r = r
        if best_r < 0:
            break
        kk[best_r, i] += 1
        te = kp[best_r, i] + kk[best_r, i] / rate
        if te >= kr[best_r, i]:
            kpend[best_r, i] = False
            knext[best_r, i] = math.inf
        else:
            knext[best_r, i] = te
        if first and frame_split:
            # as the lecture's figure: this frame first ends its share of the running split
            _linear_frame(F, ints, i, prm[P_RATIO])
        first = False
        _event(i, best_te, best_r % 4, prm, yaw, F, ints, kind, hz, gb, ob)
    nxt = math.inf
    for r in range(8):
        nxt = min(nxt, knext[r, i])
    return nxt


@numba.njit(nogil=True, **_CALLED)
def tick(
    prm: Any, kp: Any, kr: Any, kk: Any, kpend: Any, knext: Any, kany: Any, F: Any, ints: Any,
    hz: Any, gb: Any, ob: Any, summary: Any, k: int,
) -> None:  # fmt: skip
    """The tick of chunk k of summary.shape[1] equal chunks of the walkers (Crowd.update runs
    the chunks on threads: this releases the GIL). Per walker i: its due events in (time,
    action) order (due: time <= t + the event tolerance, so an event a rounding error after the
    frame time is this frame's; it keeps its own time), then its pose at prm[P_T].

    ``kany[i]`` is at most walker i's earliest next event time (the least of its key rows'
    ``knext``): a walker whose kany is not due has no event and goes straight to its pose; one
    whose events are looked at gets kany again from its rows.

    summary[:, k] = the chunk's summary (rows S_*), so that Crowd.update needs no pass of its own
    over the walkers.
    """
    n = F.shape[0]
    chunks = summary.shape[1]
    yaw = _yaw_halves(prm[P_TURN])
    # unsigned walker indices: no negative-index wraparound code at every access of a row
    lo = np.uint64(k * n // chunks)
    hi = np.uint64((k + 1) * n // chunks)
    t = prm[P_T]
    due = t + prm[P_EVENT_TOL]
    kind = int(prm[P_GROUND_KIND])
    next_min = math.inf
    t0_max = -math.inf
    busy = False
    frames_min = math.inf
    ahead = np.uint64(PREFETCH_AHEAD)
    for i in range(lo, hi):
        if i + ahead < hi:
            _prefetch_row(F, i + ahead)
        if kany[i] <= due:
            kany[i] = _events(i, due, prm, yaw, kp, kr, kk, kpend, knext, F, ints, kind, hz, gb, ob)
        _pose(i, t, prm, F, ints, kind, hz, gb)
        next_min = min(next_min, kany[i])
        t0_max = max(t0_max, F[i, F_SEG_T0])
        busy |= F[i, F_FALL_LAND] > -math.inf or F[i, F_ZOFF] != 0.0 or F[i, F_POP_U] <= 1.0
        frames_min = min(frames_min, -1.0 if ints[i, I_FRESH] else float(ints[i, I_FRAMES]))
    summary[S_NEXT, k] = next_min
    summary[S_SEG_T0_MAX, k] = t0_max
    summary[S_BUSY, k] = 1.0 if busy else 0.0
    summary[S_FRAMES_MIN, k] = frames_min


@numba.njit(cache=True)
def orient_targets(F: Any, tilt: bool) -> None:
    """Every walker's target orientation from its heading and target ground normal (a reset)."""
    for i in range(F.shape[0]):
        q = _orient(
            tilt, F[i, F_HEAD], F[i, F_HEAD + 1], F[i, F_HEAD + 2], F[i, F_HEAD + 3],
            F[i, F_TN], F[i, F_TN + 1], F[i, F_TN + 2],
        )  # fmt: skip
        for c in range(4):
            F[i, F_TQ + c] = q[c]


@numba.njit(cache=True)
def restart_segments(F: Any, ints: Any, t: float, mode: int) -> None:
    """Every walker's segment restarts from its current pose at t (a mode change, a reset)."""
    for i in range(F.shape[0]):
        if mode == 0:
            for c in range(3):
                F[i, F_CP + c] = F[i, F_TP + c]
            for c in range(4):
                F[i, F_CQ + c] = F[i, F_TQ + c]
        F[i, F_SEG_T0] = t
        for c in range(3):
            F[i, F_SEG_P0 + c] = F[i, F_CP + c]
        for c in range(4):
            F[i, F_SEG_Q0 + c] = F[i, F_CQ + c]
        _rot_setup(F, i)
        ints[i, I_FRAMES] = 0
        ints[i, I_FRESH] = 1
        F[i, F_FLOOR] = max(F[i, F_FLOOR], t)
        F[i, F_POP_U] = math.inf
