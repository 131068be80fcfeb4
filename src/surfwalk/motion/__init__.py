"""Motion: key repeat and timing, interpolation modes, the Walker (and the Crowd).

``MODES`` is the viewer's M-key cycle of (mode, per_frame) pairs:
("none", False), ("linear", True), ("linear", False), ("exponential", True), ("exponential", False).
"""

from surfwalk.motion.interpolation import (
    LECTURE_EVENT_RATE_HZ,
    LECTURE_FPS,
    LECTURE_POSITION_FACTOR,
    LECTURE_SLERP_FACTOR,
    LECTURE_STOP_DISTANCE,
    LECTURE_STOP_QUAT_DISTANCE,
    MODE_NAMES,
    MODES,
)
from surfwalk.motion.params import STATUSES, MotionParams
from surfwalk.motion.timing import Clock, FpsMeter, KeyRepeat, events_between
from surfwalk.motion.walker import (
    ACTIONS,
    DEFAULT_STEP_HEIGHT_M,
    STATUS_NO_GROUND,
    STATUS_OK,
    Walker,
)


def __getattr__(name: str) -> object:
    """``Crowd`` is imported on first use (it brings numba's compiled kernels)."""
    if name == "Crowd":
        from surfwalk.motion.crowd import Crowd

        return Crowd
    raise AttributeError(f"module 'surfwalk.motion' has no attribute {name!r}")


__all__ = [
    "ACTIONS",
    "DEFAULT_STEP_HEIGHT_M",
    "LECTURE_EVENT_RATE_HZ",
    "LECTURE_FPS",
    "LECTURE_POSITION_FACTOR",
    "LECTURE_SLERP_FACTOR",
    "LECTURE_STOP_DISTANCE",
    "LECTURE_STOP_QUAT_DISTANCE",
    "MODES",
    "MODE_NAMES",
    "STATUSES",
    "STATUS_NO_GROUND",
    "STATUS_OK",
    "Clock",
    "Crowd",
    "FpsMeter",
    "KeyRepeat",
    "MotionParams",
    "Walker",
    "events_between",
]
