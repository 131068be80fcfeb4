"""Frame times of a headless drive: t_i = i / fps, optionally jittered (seeded)."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from surfwalk.headless.checks import check_duration, check_jitter, check_positive

#: A frame count within this of an integer counts as that integer (duration·fps in float64).
FRAME_COUNT_TOLERANCE = 1e-9


def frame_times(
    duration: float, fps: float, jitter: float = 0.0, seed: int = 0
) -> NDArray[np.float64]:
    """Frame times t_i = i / fps for i = 0 .. ceil(duration·fps): the first at 0, the last >= duration.

    That is ``ceil(duration·fps) + 1`` frames. With ``jitter`` (a fraction of the frame period in
    [0, 1)), every frame except the first and the last moves by a seeded uniform offset in
    ±jitter/2 periods; times stay strictly increasing.
    """
    fps = check_positive("fps", fps)
    duration = check_duration("duration", duration)
    jitter = check_jitter("jitter", jitter)
    n = math.ceil(duration * fps - FRAME_COUNT_TOLERANCE)
    t = np.arange(n + 1, dtype=np.float64) / fps
    if jitter > 0.0 and n >= 2:
        rng = np.random.default_rng(seed)
        t[1:-1] += rng.uniform(-jitter / 2.0, jitter / 2.0, n - 1) / fps
    return t
