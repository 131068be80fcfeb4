"""The headless drive's argument checks, in one place: each raises ``UsageError`` naming the value.

The motion options are checked by ``MotionParams`` itself; these are the drive's own (frame rate,
duration, jitter, seed, sampling) and the frame times.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from surfwalk.errors import UsageError

#: Largest ``jitter`` fraction: with offsets of at most ±jitter/2 frame periods, consecutive frame
#: times stay strictly increasing as long as jitter < 1.
MAX_JITTER = 1.0


def check_positive(name: str, value: Any) -> float:
    """``value`` as a float if it is a finite number > 0."""
    if not (isinstance(value, int | float) and math.isfinite(value) and value > 0.0):
        raise UsageError(f"{name}: must be a positive finite number, got {value}")
    return float(value)


def check_duration(name: str, value: Any) -> float:
    """``value`` as a float if it is a finite number >= 0 (seconds)."""
    if not (isinstance(value, int | float) and math.isfinite(value) and value >= 0.0):
        raise UsageError(f"{name}: must be a finite number >= 0 seconds, got {value}")
    return float(value)


def check_jitter(name: str, value: Any) -> float:
    """``value`` as a float if it is a fraction of a frame period in [0, ``MAX_JITTER``)."""
    if not (isinstance(value, int | float) and math.isfinite(value) and 0.0 <= value < MAX_JITTER):
        raise UsageError(f"{name}: must be a fraction in [0, 1) of a frame period, got {value}")
    return float(value)


def check_count(name: str, value: Any, minimum: int) -> int:
    """``value`` if it is an integer >= ``minimum``."""
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < minimum:
        raise UsageError(f"{name}: must be an integer >= {minimum}, got {value}")
    return int(value)


def check_frame_times(times: ArrayLike) -> NDArray[np.float64]:
    """``times`` as float64 if it is a non-empty, finite, strictly increasing sequence (s)."""
    ts = np.asarray(times, dtype=np.float64)
    if ts.ndim != 1 or ts.shape[0] == 0 or not np.all(np.isfinite(ts)) or np.any(np.diff(ts) <= 0):
        raise UsageError("frame times must be a non-empty, finite, strictly increasing sequence")
    return ts
