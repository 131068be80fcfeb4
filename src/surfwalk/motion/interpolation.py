"""Interpolation modes: how the current pose follows the target pose between key events.

Pure functions of numbers (no surface, no walker state). Positions are (3,) float64 metres,
quaternions (4,) (w, x, y, z); the fraction functions accept floats or numpy arrays alike (the
crowd uses them on (n,) arrays).

Every key event starts a *segment*: from the pose p_0, q_0 the object has at the event's time to the
new target p_t, q_t. The modes, as in the lecture ("Locomotion on a Surface"):

``none``
    jump: the pose is the target.
``linear``
    p = p_0 + (p_t − p_0)·v, q = slerp(q_0, q_t, v). ``per_frame=True`` is the lecture's
    frame-counted split v = i·event_rate/fps (i = update calls after the one that processed the
    event, which shows p_0; 5 frames per event at 60 fps and 12 Hz, so v = i/5 and the target is
    reached on the 5th frame, as in the lecture's figure); ``per_frame=False`` is
    v = (t − t_event)·event_rate. Both clamp v at 1; at exactly 60 fps with events on frame times
    the two agree.
``exponential``
    ``per_frame=True`` is GLSphereInt3D::interpolateMat exactly: every frame the position moves
    8 % of the remaining vector and q = slerp(q, q_t, 0.25), while distance > 0.01 or the
    quaternion component distance > 0.01. ``per_frame=False`` is the same decay made frame-rate
    independent and evaluated analytically from the event time: the remaining position vector is
    (1 − 0.08)^(60·(t − t_event)) of what it was at the event, the remaining rotation
    (1 − 0.25)^(60·(t − t_event)) (slerps along one arc compose: n steps of slerp(·, q_t, 0.25)
    are slerp(q_0, q_t, 1 − 0.75^n)). The time-based mode has **no stop threshold**: the pose at
    time t depends only on the event times and t, never on where frames fell; it converges to the
    target (0.92^60 ≈ 0.7 % left after one second). :func:`settled` tells when it is within the
    lecture's tolerances.
"""

from __future__ import annotations

import math
from typing import TypeVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from surfwalk import pose
from surfwalk.errors import UsageError
from surfwalk.motion.params import MODE_NAMES, MotionParams

Vec = NDArray[np.float64]
Num = TypeVar("Num", float, NDArray[np.float64])

#: Fraction of the remaining position vector the lecture's interpolateMat moves per frame.
LECTURE_POSITION_FACTOR = 0.08
#: Slerp fraction of the remaining rotation the lecture's interpolateMat moves per frame.
LECTURE_SLERP_FACTOR = 0.25
#: interpolateMat stops when the position distance is at most this (metres) ...
LECTURE_STOP_DISTANCE = 0.01
#: ... and the quaternion component distance |q_t − q| is at most this (unitless).
LECTURE_STOP_QUAT_DISTANCE = 0.01
#: Frame rate the lecture assumes (frames per second).
LECTURE_FPS = 60.0
#: Key events per second while a key is held, in the lecture.
LECTURE_EVENT_RATE_HZ = 12.0
#: The lecture's position step (m) and turn (rad) per event are not given; ours (MotionParams').
DEFAULT_STEP_M = MotionParams().step
DEFAULT_TURN_RAD = MotionParams().turn

MODE_NONE = "none"
MODE_LINEAR = "linear"
MODE_EXPONENTIAL = "exponential"
#: The interpolation mode names (MotionParams'): none, linear, exponential.
assert (MODE_NONE, MODE_LINEAR, MODE_EXPONENTIAL) == MODE_NAMES

#: The viewer's M-key cycle: (mode, per_frame) pairs. The lecture's two behaviours are
#: ("linear", True) (its slides) and ("exponential", True) (its code); the time-based ones are ours.
MODES: tuple[tuple[str, bool], ...] = (
    (MODE_NONE, False),
    (MODE_LINEAR, True),
    (MODE_LINEAR, False),
    (MODE_EXPONENTIAL, True),
    (MODE_EXPONENTIAL, False),
)


def linear_fraction_per_frame(frames: Num, event_rate_hz: float, assumed_fps: float) -> Num:
    """The lecture's v = i·(events per second / frame rate), clamped to [0, 1]; i = ``frames``."""
    return np.clip(frames * (event_rate_hz / assumed_fps), 0.0, 1.0)


def linear_fraction_timed(dt: Num, event_rate_hz: float) -> Num:
    """v = (t − t_event)·event_rate clamped to [0, 1]; ``dt`` = t − t_event (s)."""
    return np.clip(dt * event_rate_hz, 0.0, 1.0)


def exponential_remaining(
    dt: Num, factor: float = LECTURE_POSITION_FACTOR, fps: float = LECTURE_FPS
) -> Num:
    """Remaining fraction (1 − factor)^(fps·dt) after dt >= 0 seconds (1 for dt <= 0).

    The frame-rate independent form of "move ``factor`` of the rest each frame at ``fps``":
    equal to 1 − (the lecture's per-frame factor) applied 60·dt times, i.e. exp(−λ·dt) with
    λ = −fps·ln(1 − factor).
    """
    return np.power(1.0 - factor, fps * np.maximum(dt, 0.0))


def segment_fractions(mode: str, dt: Num, event_rate_hz: float) -> tuple[Num, Num]:
    """(v_position, v_rotation) of a time-based segment ``dt`` seconds after its event.

    none: (1, 1); linear: v for both; exponential: 1 − 0.92^(60·dt) and 1 − 0.75^(60·dt).
    """
    if mode == MODE_NONE:
        one = np.ones_like(dt) if isinstance(dt, np.ndarray) else 1.0
        return one, one
    if mode == MODE_LINEAR:
        v = linear_fraction_timed(dt, event_rate_hz)
        return v, v
    if mode == MODE_EXPONENTIAL:
        vp = 1.0 - exponential_remaining(dt, LECTURE_POSITION_FACTOR)
        vq = 1.0 - exponential_remaining(dt, LECTURE_SLERP_FACTOR)
        return vp, vq
    raise ValueError(f"unknown interpolation mode {mode!r}")


def interpolate_pose(
    p0: ArrayLike, q0: ArrayLike, p_t: ArrayLike, q_t: ArrayLike, v_pos: float, v_rot: float
) -> tuple[Vec, Vec]:
    """(p_0 + (p_t − p_0)·v_pos, slerp(q_0, q_t, v_rot)) — the lecture's split, shortest path."""
    return pose.lerp(p0, p_t, v_pos), pose.slerp(q0, q_t, v_rot)


def quat_component_distance(a: ArrayLike, b: ArrayLike) -> float:
    """The lecture's delta_angle: sqrt of the summed squared component differences of a and b."""
    d = np.asarray(a, dtype=np.float64) - np.asarray(b, dtype=np.float64)
    return float(math.sqrt(float(np.dot(d, d))))


def settled(p: ArrayLike, q: ArrayLike, p_t: ArrayLike, q_t: ArrayLike) -> bool:
    """The lecture's stop test: distance <= 0.01 and quaternion component distance <= 0.01.

    ``q_t`` is compared as given (the lecture keeps the target in the current one's hemisphere).
    """
    d = np.asarray(p_t, dtype=np.float64) - np.asarray(p, dtype=np.float64)
    return (
        math.sqrt(float(np.dot(d, d))) <= LECTURE_STOP_DISTANCE
        and quat_component_distance(q_t, q) <= LECTURE_STOP_QUAT_DISTANCE
    )


def lecture_exponential_step(
    p: ArrayLike, q: ArrayLike, p_t: ArrayLike, q_t: ArrayLike
) -> tuple[Vec, Vec, bool]:
    """One frame of GLSphereInt3D::interpolateMat: (new p, new q, whether it moved).

    If distance > 0.01 or delta_angle > 0.01: p += (p_t − p)·0.08 and q = slerp(q, q_t, 0.25);
    otherwise nothing changes.
    """
    p_ = np.asarray(p, dtype=np.float64)
    q_ = np.asarray(q, dtype=np.float64)
    if settled(p_, q_, p_t, q_t):
        return p_.copy(), q_.copy(), False
    temp = np.asarray(p_t, dtype=np.float64) - p_
    return p_ + temp * LECTURE_POSITION_FACTOR, pose.slerp(q_, q_t, LECTURE_SLERP_FACTOR), True


def check_mode(mode: str) -> str:
    """``mode`` if it is an interpolation mode name, else UsageError."""
    if mode not in MODE_NAMES:
        raise UsageError(f"mode: unknown mode {mode!r} (expected one of {', '.join(MODE_NAMES)})")
    return mode
