"""The headless drive: a surface, a walker, a key script and a frame rate → a ``Trajectory``.

One frame at each time t_i (``frame_times``): first every script event with time in
(t_{i-1}, t_i] is handed to the walker with its own time (``walker.press(action, t_event)``), then
``walker.update(t_i)``, then a row is recorded. Because events carry their own times, the
time-based modes give the same pose at the same time whatever the frame rate or jitter.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from typing import Any, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from surfwalk.headless.checks import MAX_FRAMES, check_frame_times, check_positive
from surfwalk.headless.feed import event_order, feed_events, script_events
from surfwalk.headless.frame_times import frame_times
from surfwalk.headless.trajectory import Trajectory
from surfwalk.motion.params import MotionParams, params_from
from surfwalk.motion.script import Script, ScriptEvent

Vec = NDArray[np.float64]

ProgressFn = Callable[[int, int], None]
"""progress(frames_done, frames_total)."""


class WalkerLike(Protocol):
    """What the runner needs of a walker (``surfwalk.motion.walker.Walker`` has it)."""

    mode: str
    per_frame: bool

    def press(self, action: str, t: float) -> None: ...
    def release(self, action: str, t: float) -> None: ...
    def update(self, t: float) -> None: ...
    @property
    def position(self) -> Vec: ...
    @property
    def orientation(self) -> Vec: ...
    @property
    def target_position(self) -> Vec: ...
    @property
    def target_orientation(self) -> Vec: ...
    @property
    def ground(self) -> Any: ...
    @property
    def status(self) -> str: ...
    @property
    def actions_down(self) -> frozenset[str]: ...


Advance = Callable[[Any, int, float], None]
"""advance(walker, frame_index, t): the frame's input to the walker, then its update(s)."""


def record_drive(
    walker: WalkerLike,
    times: ArrayLike,
    advance: Advance,
    height: float,
    progress: ProgressFn | None = None,
) -> Trajectory:
    """Run ``walker`` through the frames at ``times`` (increasing): each frame ``advance`` it, then
    record a row."""
    ts = check_frame_times(times)
    n = int(ts.shape[0])
    pos = np.empty((n, 3))
    quat = np.empty((n, 4))
    target = np.empty((n, 3))
    target_q = np.empty((n, 4))
    ground = np.full(n, np.nan)
    modes: list[str] = []
    per_frame: list[bool] = []
    keys: list[str] = []
    status: list[str] = []
    start = np.array(walker.position, dtype=np.float64)
    for i, t in enumerate(ts):
        advance(walker, i, float(t))
        pos[i] = walker.position
        quat[i] = walker.orientation
        target[i] = walker.target_position
        target_q[i] = walker.target_orientation
        hit = walker.ground
        if hit is not None:
            ground[i] = hit.z
        modes.append(str(walker.mode))
        per_frame.append(bool(walker.per_frame))
        keys.append("+".join(sorted(walker.actions_down)))
        status.append(str(walker.status))
        if progress is not None:
            progress(i + 1, n)
    return Trajectory(
        ts.copy(),
        pos,
        quat,
        target,
        ground,
        float(height),
        modes,
        per_frame,
        keys,
        status,
        target_orientation=target_q,
        start_position=start,
    )


def drive_walker(
    walker: WalkerLike,
    events: Sequence[ScriptEvent],
    times: ArrayLike,
    height: float,
    progress: ProgressFn | None = None,
) -> Trajectory:
    """Run ``walker`` through the frames at ``times`` (increasing), feeding it ``events``: before
    each frame's update, every event up to the frame time, each with its own time."""
    queue = sorted(events, key=event_order)
    k = 0

    def advance(w: Any, i: int, t: float) -> None:
        nonlocal k
        k = feed_events(w, queue, k, t)  # the script's key events up to t, each at its own time
        w.update(t)

    return record_drive(walker, times, advance, height, progress)


def run_drive(
    surface: Any,
    script: Script | Sequence[ScriptEvent],
    fps: float = 60.0,
    *,
    params: MotionParams | None = None,
    duration: float | None = None,
    start: tuple[float, float, float] | None = None,
    jitter: float = 0.0,
    seed: int = 0,
    progress: ProgressFn | None = None,
    max_frames: int = MAX_FRAMES,
    **options: Any,
) -> Trajectory:
    """Drive a new ``Walker(surface, start, params)`` with ``script`` at ``fps`` frames/s.

    ``params`` (None: the defaults) with any ``MotionParams`` field in ``options`` on top
    (``mode="exponential"``, ``step=1.0``, ...). ``duration`` (s) defaults to the script's length
    plus ``SETTLE_S``; ``start`` is (x, y, heading rad) or None for the surface's default. The
    frame-counted forms (``per_frame=True``) believe in ``assumed_fps``: drive at another ``fps``
    to see the lecture's frame-rate dependence. Returns one row per frame (``frame_times``).
    """
    from surfwalk.motion.walker import Walker

    fps = check_positive("fps", fps)
    p = params_from(params, options, "run_drive")
    events, duration = script_events(script, duration)
    times = frame_times(duration, fps, jitter, seed, max_frames)
    walker = Walker(surface, start=start, params=p)
    traj = drive_walker(walker, events, times, p.height, progress)
    traj.info.update(
        dataclasses.asdict(p), fps=fps, duration=float(times[-1]), jitter=jitter, seed=seed
    )
    return traj
