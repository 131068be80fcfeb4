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
from surfwalk.motion.script import MAX_DURATION_S

#: Highest frame rate of a headless drive (Hz): ten times a fast monitor's. Frames are computed,
#: not shown, so more only costs time (``--fps 1e6`` ran past a minute for a 20 s script).
MAX_FPS_HZ = 1000.0
#: Lowest frame rate of a headless drive (Hz): one frame a second. Below it a drive is a frame or
#: two (``--fps 1e-300`` gave the start and one frame a day later), not a trajectory.
MIN_FPS_HZ = 1.0

#: Most frames one headless drive computes (duration · fps + 1): about 4.6 h at 60 fps, some
#: 200 MB of trajectory and a minute or two of work. ``max_frames=`` (``--max-frames``) raises it.
MAX_FRAMES = 1_000_000

#: Largest ``jitter`` fraction: with offsets of at most ±jitter/2 frame periods, consecutive frame
#: times stay strictly increasing as long as jitter < 1.
MAX_JITTER = 1.0


def check_positive(name: str, value: Any) -> float:
    """``value`` as a float if it is a finite number > 0."""
    if not (isinstance(value, int | float) and math.isfinite(value) and value > 0.0):
        raise UsageError(f"{name}: must be a positive finite number, got {value}")
    return float(value)


def check_duration(name: str, value: Any) -> float:
    """``value`` as a float if it is a number of seconds in [0, ``MAX_DURATION_S``] (one day)."""
    if not (isinstance(value, int | float) and math.isfinite(value) and value >= 0.0):
        raise UsageError(f"{name}: must be a finite number >= 0 seconds, got {value}")
    if value > MAX_DURATION_S:
        raise UsageError(f"{name}: must be at most {MAX_DURATION_S:g} s (one day), got {value:g}")
    return float(value)


def check_fps(name: str, value: Any) -> float:
    """``value`` as a float if it is a frame rate in [``MIN_FPS_HZ``, ``MAX_FPS_HZ``] Hz."""
    fps = check_positive(name, value)
    if fps > MAX_FPS_HZ:
        raise UsageError(f"{name}: must be at most {MAX_FPS_HZ:g} Hz, got {value:g}")
    if fps < MIN_FPS_HZ:
        raise UsageError(f"{name}: must be at least {MIN_FPS_HZ:g} Hz, got {value:g}")
    return fps


def check_frame_count(frames: int, duration: float, fps: float, max_frames: int) -> None:
    """Refuse a drive of more than ``max_frames`` frames, saying how to shorten it or raise it."""
    if frames > max_frames:
        raise UsageError(
            f"duration {duration:g} s at {fps:g} fps: {frames:,} frames, more than the limit "
            f"{max_frames:,} (lower --fps or --duration, or raise --max-frames)"
        )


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
