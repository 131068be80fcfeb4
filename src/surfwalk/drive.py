"""The headless session runner: a surface, a walker, a key script and a frame rate → a trajectory.

One frame at each time t_i (``frame_times``): first every script event with time in
(t_{i-1}, t_i] is handed to the walker with its own time (``walker.press(action, t_event)``), then
``walker.update(t_i)``, then a row is recorded. Because events carry their own times, the
time-based modes give the same pose at the same time whatever the frame rate or jitter.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from surfwalk.errors import UsageError
from surfwalk.motion.interpolation import LECTURE_FPS
from surfwalk.motion.script import Script, ScriptEvent

Vec = NDArray[np.float64]

#: After the script's last release the drive goes on this long (s), so the last interpolation
#: settles and shows in the trajectory.
SETTLE_S = 1.0
#: A frame count within this of an integer counts as that integer (duration·fps in float64).
FRAME_COUNT_TOLERANCE = 1e-9
#: Largest ``jitter`` fraction: with offsets of at most ±jitter/2 frame periods, consecutive frame
#: times stay strictly increasing as long as jitter < 1.
MAX_JITTER = 1.0

#: Columns of trajectory.csv, in order.
CSV_COLUMNS = (
    "t",
    "x",
    "y",
    "z",
    "qw",
    "qx",
    "qy",
    "qz",
    "target_x",
    "target_y",
    "target_z",
    "ground_z",
    "height_error",
    "mode",
    "per_frame",
    "keys",
    "status",
)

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


@dataclass
class Trajectory:
    """One row per frame: times (N,), positions (N, 3), orientations (N, 4) w,x,y,z, targets
    (N, 3), ground height under the object (N,) (NaN where none), and per-row mode, keys, status.

    ``height`` is the wanted height over ground (m); ``height_error = z - ground_z - height``.
    """

    t: Vec
    position: Vec
    orientation: Vec
    target_position: Vec
    ground_z: Vec
    height: float
    mode: list[str]
    per_frame: list[bool]
    keys: list[str]
    status: list[str]
    target_orientation: Vec | None = None
    """(N, 4) target orientations w,x,y,z (None if not recorded)."""
    start_position: Vec | None = None
    """(3,) where the walker was before the first frame's events (None: the first row)."""
    info: dict[str, Any] = field(default_factory=dict)

    def __len__(self) -> int:
        return int(self.t.shape[0])

    @property
    def height_error(self) -> Vec:
        """z − ground_z − height (m), NaN where there is no ground."""
        err: Vec = self.position[:, 2] - self.ground_z - self.height
        return err

    @property
    def distance_travelled(self) -> float:
        """Length of the path (m): 3-D segments from the start position through every frame."""
        pts = self.position
        if self.start_position is not None:
            pts = np.vstack((self.start_position, pts))
        if len(pts) < 2:
            return 0.0
        return float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum())

    @property
    def frames_without_ground(self) -> int:
        """How many frames found no ground under the object (ground_z NaN)."""
        return int(np.count_nonzero(np.isnan(self.ground_z)))

    @property
    def max_abs_height_error(self) -> float:
        """max |height_error| over the frames that have ground (m); NaN if none has."""
        err = np.abs(self.height_error)
        return float(np.nanmax(err)) if np.any(np.isfinite(err)) else math.nan

    def write_csv(self, path: str | Path) -> Path:
        """Write trajectory.csv (columns ``CSV_COLUMNS``, floats round-trip exactly)."""
        p = Path(path)
        err = self.height_error
        with p.open("w", newline="", encoding="utf-8") as f:
            w = csv.writer(f)
            w.writerow(CSV_COLUMNS)
            for i in range(len(self)):
                nums = (
                    self.t[i],
                    *self.position[i],
                    *self.orientation[i],
                    *self.target_position[i],
                    self.ground_z[i],
                    err[i],
                )
                w.writerow(
                    [
                        *(repr(float(v)) for v in nums),
                        self.mode[i],
                        int(self.per_frame[i]),
                        self.keys[i],
                        self.status[i],
                    ]
                )
        return p


def frame_times(
    duration: float, fps: float, jitter: float = 0.0, seed: int = 0
) -> NDArray[np.float64]:
    """Frame times t_i = i / fps for i = 0 .. ceil(duration·fps): the first at 0, the last >= duration.

    That is ``ceil(duration·fps) + 1`` frames. With ``jitter`` (a fraction of the frame period in
    [0, 1)), every frame except the first and the last moves by a seeded uniform offset in
    ±jitter/2 periods; times stay strictly increasing.
    """
    _check_positive("fps", fps)
    if not (math.isfinite(duration) and duration >= 0.0):
        raise UsageError(f"duration: must be a finite number >= 0 seconds, got {duration}")
    if not (math.isfinite(jitter) and 0.0 <= jitter < MAX_JITTER):
        raise UsageError(f"jitter: must be a fraction in [0, 1) of a frame period, got {jitter}")
    n = math.ceil(duration * fps - FRAME_COUNT_TOLERANCE)
    t = np.arange(n + 1, dtype=np.float64) / fps
    if jitter > 0.0 and n >= 2:
        rng = np.random.default_rng(seed)
        t[1:-1] += rng.uniform(-jitter / 2.0, jitter / 2.0, n - 1) / fps
    return t


def script_events(
    script: Script | Sequence[ScriptEvent], duration: float | None = None
) -> tuple[list[ScriptEvent], float]:
    """The script's events in processing order (by time, releases before presses at equal times)
    and the drive's duration (s): ``duration``, or the script's length plus ``SETTLE_S``."""
    events = sorted(script.events if isinstance(script, Script) else script, key=_event_order)
    if duration is None:
        length = (
            script.duration
            if isinstance(script, Script)
            else max((e.t for e in events), default=0.0)
        )
        duration = length + SETTLE_S
    return events, duration


def feed_events(target: Any, queue: Sequence[ScriptEvent], k: int, t: float) -> int:
    """Hand ``queue[k:]``'s events with time <= t to ``target.press`` / ``target.release`` (a
    Walker or a Crowd), each with its own time; return the index of the first event not handed."""
    while k < len(queue) and queue[k].t <= t:
        e = queue[k]
        (target.press if e.kind == "press" else target.release)(e.action, e.t)
        k += 1
    return k


def _event_order(e: ScriptEvent) -> tuple[float, bool]:
    return (e.t, e.kind != "release")


def drive_walker(
    walker: WalkerLike,
    events: Sequence[ScriptEvent],
    times: ArrayLike,
    height: float,
    progress: ProgressFn | None = None,
) -> Trajectory:
    """Run ``walker`` through the frames at ``times`` (increasing), feeding it ``events``."""
    ts = np.asarray(times, dtype=np.float64)
    n = int(ts.shape[0])
    if n == 0 or np.any(np.diff(ts) <= 0.0) or not np.all(np.isfinite(ts)):
        raise UsageError("frame times must be a non-empty, finite, strictly increasing sequence")
    queue = sorted(events, key=_event_order)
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
        _check_positive(name, value)
    events, duration = script_events(script, duration)
    times = frame_times(duration, fps, jitter, seed)
    extra: dict[str, float] = {} if step_height is None else {"step_height": step_height}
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


def _check_positive(name: str, value: float) -> None:
    if not (isinstance(value, int | float) and math.isfinite(value) and value > 0.0):
        raise UsageError(f"{name}: must be a positive finite number, got {value}")
