"""The headless crowd drive: N walkers driven by one key script, sampled into a compact .npz.

Every walker of a :class:`surfwalk.motion.crowd.Crowd` gets the script's key events at their own
times (the same keys for all; the walkers differ by their random start and heading). Frames run at
t = i / fps as in :func:`surfwalk.headless.drive.run_drive`; every ``every``-th frame (and the last) is kept.
Positions and headings are stored as float32 (millimetres are kept up to ±16 km from the origin;
the built-in terrains are centred on it), so 100,000 walkers cost 1.6 MB per kept frame.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from surfwalk.headless.checks import check_count
from surfwalk.headless.feed import feed_events, script_events
from surfwalk.headless.frame_times import frame_times
from surfwalk.motion.params import STATUSES, MotionParams, params_from
from surfwalk.motion.script import Script, ScriptEvent
from surfwalk.outputs import atomic_path

#: Keep every this many frames by default (10 samples per second at 60 fps).
DEFAULT_SAMPLE_EVERY = 6

ProgressFn = Callable[[int, int], None]


@dataclass
class CrowdTrajectory:
    """Kept frames of a crowd drive: ``t`` (S,), ``position`` (S, N, 3) float32 metres,
    ``heading`` (S, N) float32 radians (yaw of the body's x axis), ``status`` (S, N) int8 codes
    into ``surfwalk.STATUSES`` (``statuses`` in the .npz), ``tick_ms`` (F,) wall time of each
    ``update`` call (every frame, kept or not)."""

    t: NDArray[np.float64]
    position: NDArray[np.float32]
    heading: NDArray[np.float32]
    status: NDArray[np.int8]
    tick_ms: NDArray[np.float64]
    info: dict[str, Any] = field(default_factory=dict)

    def write_npz(self, path: str | Path) -> Path:
        """Write the arrays (and ``info`` as 0-d entries) to an uncompressed .npz; no pickle."""
        p = Path(path)
        arrays: dict[str, NDArray[Any]] = {
            "t": self.t,
            "position": self.position,
            "heading": self.heading,
            "status": self.status,
            "statuses": np.asarray(STATUSES),
            "tick_ms": self.tick_ms,
        }
        arrays.update({f"info_{k}": np.asarray(v) for k, v in self.info.items()})
        with atomic_path(p) as tmp:
            np.savez(tmp, **arrays)  # type: ignore[arg-type]  # numpy stubs: **kwds could be allow_pickle
        return p


def _heading_of(q: NDArray[np.float64]) -> NDArray[np.float64]:
    """Yaw (rad) of orientations (n, 4) w,x,y,z: the direction of the rotated body x axis in XY
    (for an upright one, its rotation about +Z)."""
    w, x, y, z = q.T
    return np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def run_crowd_drive(
    surface: Any,
    script: Script | Sequence[ScriptEvent],
    starts: int | ArrayLike,
    fps: float = 60.0,
    *,
    params: MotionParams | None = None,
    every: int = DEFAULT_SAMPLE_EVERY,
    duration: float | None = None,
    progress: ProgressFn | None = None,
    clock: Callable[[], float] | None = None,
    **options: Any,
) -> CrowdTrajectory:
    """Drive ``Crowd(surface, starts, params)`` (``options``: MotionParams fields on top) with
    ``script`` at ``fps``; keep every ``every``-th frame. ``clock`` (seconds, default
    ``time.perf_counter``) only times the ticks."""
    from surfwalk.motion.crowd import Crowd
    from surfwalk.motion.timing import Clock

    if isinstance(starts, int):
        check_count("crowd size", starts, 1)
    check_count("every", every, 1)
    queue, duration = script_events(script, duration)
    times = frame_times(duration, fps)
    keep = np.zeros(times.shape[0], dtype=bool)
    keep[::every] = True
    keep[-1] = True
    s = int(np.count_nonzero(keep))
    crowd = Crowd(surface, starts, params=params_from(params, options, "run_crowd_drive"))
    n = len(crowd)
    position = np.empty((s, n, 3), dtype=np.float32)
    heading = np.empty((s, n), dtype=np.float32)
    status = np.empty((s, n), dtype=np.int8)
    tick_ms = np.empty(times.shape[0])
    now = clock if clock is not None else Clock().now
    k = j = 0
    for i, t in enumerate(times):
        k = feed_events(crowd, queue, k, float(t))
        t0 = now()
        crowd.update(float(t))
        tick_ms[i] = (now() - t0) * 1e3
        if keep[i]:
            position[j] = crowd.positions
            heading[j] = _heading_of(crowd.orientations)
            status[j] = crowd.status_codes
            j += 1
        if progress is not None:
            progress(i + 1, times.shape[0])
    info = {"n": n, "fps": fps, "every": every, "duration": float(times[-1])}
    return CrowdTrajectory(
        times[keep].copy(),
        position,
        heading,
        status,
        tick_ms,
        info=info,
    )


def median_tick_ms(traj: CrowdTrajectory) -> float:
    """Median wall time of the ticks after the first (which compiles or loads kernels), in ms."""
    ticks = traj.tick_ms[1:] if traj.tick_ms.shape[0] > 1 else traj.tick_ms
    return float(np.median(ticks)) if ticks.size else math.nan
