"""The headless drive: a surface, a walker, a key script and a frame rate → a ``Trajectory``.

One frame at each time t_i (``frame_times``): first every script event with time in
(t_{i-1}, t_i] is handed to the walker with its own time (``walker.press(action, t_event)``), then
``walker.update(t_i)``, then a row is recorded. Because events carry their own times, the
time-based modes give the same pose at the same time whatever the frame rate or jitter.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from surfwalk.headless.checks import MAX_FRAMES, check_frame_times, check_positive
from surfwalk.headless.feed import event_order, feed_events, script_events
from surfwalk.headless.frame_times import frame_times
from surfwalk.headless.trajectory import Trajectory
from surfwalk.motion.interpolation import LECTURE_FPS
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


def drive_walker(
    walker: WalkerLike,
    events: Sequence[ScriptEvent],
    times: ArrayLike,
    height: float,
    progress: ProgressFn | None = None,
) -> Trajectory:
    """Run ``walker`` through the frames at ``times`` (increasing), feeding it ``events``."""
    ts = check_frame_times(times)
    n = int(ts.shape[0])
    queue = sorted(events, key=event_order)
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
    k = 0
    for i, t in enumerate(ts):
        # 1. the script's key events up to this frame, each at its own time
        k = feed_events(walker, queue, k, float(t))
        # 2. advance the walker to the frame time
        walker.update(float(t))
        # 3. record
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


def run_drive(
    surface: Any,
    script: Script | Sequence[ScriptEvent],
    fps: float = 60.0,
    *,
    duration: float | None = None,
    start: tuple[float, float, float] | None = None,
    height: float = 1.0,
    step: float = 0.5,
    turn: float = math.radians(10.0),
    event_rate: float = 12.0,
    mode: str = "linear",
    per_frame: bool = False,
    assumed_fps: float = LECTURE_FPS,
    on_ground: bool = True,
    step_height: float | None = None,
    jitter: float = 0.0,
    seed: int = 0,
    progress: ProgressFn | None = None,
    max_frames: int = MAX_FRAMES,
) -> Trajectory:
    """Drive a new ``Walker`` on ``surface`` with ``script`` at ``fps`` frames per second.

    ``duration`` (s) defaults to the script's length plus ``SETTLE_S``; ``step_height`` (m) None
    keeps the walker's default. ``assumed_fps`` is the frame rate the frame-counted forms
    (``per_frame=True``) believe in, the lecture's 60 by default: drive at another ``fps`` to see
    the lecture's frame-rate dependence. ``start`` is
    (x, y, heading rad) or None for the walker's default. The walker options mean what they mean
    for ``surfwalk.motion.walker.Walker``. Returns the trajectory, one row per frame
    (``frame_times``).
    """
    from surfwalk.motion.walker import Walker

    checks = (
        ("fps", fps),
        ("event_rate", event_rate),
        ("step", step),
        ("assumed_fps", assumed_fps),
    )
    for name, value in checks:
        check_positive(name, value)
    events, duration = script_events(script, duration)
    times = frame_times(duration, fps, jitter, seed, max_frames)
    extra: dict[str, Any] = {} if step_height is None else {"step_height": step_height}
    walker = Walker(
        surface,
        start=start,
        height=height,
        step=step,
        turn=turn,
        event_rate=event_rate,
        mode=mode,
        per_frame=per_frame,
        assumed_fps=assumed_fps,
        on_ground=on_ground,
        **extra,
    )
    traj = drive_walker(walker, events, times, height, progress)
    traj.info.update(
        fps=fps,
        event_rate=event_rate,
        mode=mode,
        per_frame=per_frame,
        assumed_fps=assumed_fps,
        duration=float(times[-1]),
        height=height,
        step=step,
        turn=turn,
        on_ground=on_ground,
        step_height=walker.step_height,
        jitter=jitter,
    )
    return traj
