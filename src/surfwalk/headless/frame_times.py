"""Frame times of a headless drive: t_i = i / fps, optionally jittered (seeded)."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from surfwalk.headless.checks import (
    MAX_FRAMES,
    check_count,
    check_duration,
    check_fps,
    check_frame_count,
    check_jitter,
)

#: A frame count within this of an integer counts as that integer (duration·fps in float64).
FRAME_COUNT_TOLERANCE = 1e-9


def frame_count(duration: float, fps: float, max_frames: int = MAX_FRAMES) -> int:
    """How many frames :func:`frame_times` gives; a UsageError past ``max_frames`` (or a bad
    ``duration`` / ``fps``)."""
    fps = check_fps("fps", fps)
    duration = check_duration("duration", duration)
    max_frames = check_count("max_frames", max_frames, 1)
    n = math.ceil(duration * fps - FRAME_COUNT_TOLERANCE) + 1
    check_frame_count(n, duration, fps, max_frames)
    return n


def frame_times(
    duration: float, fps: float, jitter: float = 0.0, seed: int = 0, max_frames: int = MAX_FRAMES
) -> NDArray[np.float64]:
    """Frame times t_i = i / fps for i = 0 .. ceil(duration·fps): the first at 0, the last >= duration.

    That is ``ceil(duration·fps) + 1`` frames. With ``jitter`` (a fraction of the frame period in
    [0, 1)), every frame except the first and the last moves by a seeded uniform offset in
    ±jitter/2 periods; times stay strictly increasing. More than ``max_frames`` frames is a
    UsageError, raised before anything is allocated.
    """
    jitter = check_jitter("jitter", jitter)
    n = frame_count(duration, fps, max_frames) - 1
    t = np.arange(n + 1, dtype=np.float64) / fps
    if jitter > 0.0 and n >= 2:
        rng = np.random.default_rng(seed)
        t[1:-1] += rng.uniform(-jitter / 2.0, jitter / 2.0, n - 1) / fps
    return t
