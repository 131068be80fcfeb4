"""The headless crowd drive: N walkers driven by one key script, sampled into a compact .npz.

Every walker of a :class:`surfwalk.motion.crowd.Crowd` gets the script's key events at their own
times (the same keys for all; the walkers differ by their random start and heading). Frames run at
t = i / fps as in :func:`surfwalk.headless.drive.run_drive`; every ``every``-th frame (and the last) is kept.
Positions and headings are stored as float32 (millimetres are kept up to ±16 km from the origin;
the built-in terrains are centred on it), so 100,000 walkers cost 1.6 MB per kept frame. Given a
``scratch`` folder, the kept frames live in memory-mapped temporary files there (removed when
closed, even after a crash) instead of memory, so crowd.npz is written without holding them all.

:func:`check_crowd_resources` estimates the memory (``surfwalk.motion.crowd_memory``, the rule
``surfwalk view --crowd`` follows too) and the disk (kept frames, twice with a scratch folder:
scratch and crowd.npz) up front and refuses what does not fit.
"""

from __future__ import annotations

import math
import os
import tempfile
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from surfwalk.errors import UsageError
from surfwalk.headless.checks import MAX_FRAMES, check_count
from surfwalk.headless.feed import feed_events, script_events
from surfwalk.headless.frame_times import frame_times
from surfwalk.motion.crowd_memory import check_crowd_memory
from surfwalk.motion.params import STATUSES, MotionParams, params_from
from surfwalk.motion.script import Script, ScriptEvent
from surfwalk.outputs import atomic_path

#: Keep every this many frames by default (10 samples per second at 60 fps).
DEFAULT_SAMPLE_EVERY = 6
#: Bytes of one walker in one kept frame: position (3 float32) and heading (1 float32).
KEPT_BYTES_PER_WALKER = 4 * 4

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


def kept_frame_count(frames: int, every: int) -> int:
    """How many of ``frames`` frames a crowd drive keeps: every ``every``-th, and the last."""
    return (frames - 1) // every + 1 + (1 if (frames - 1) % every else 0)


def check_crowd_resources(
    surface: Any,
    n: int,
    frames: int,
    every: int,
    *,
    scratch: Path | None,
    params: MotionParams | None = None,
    max_memory: float | None = None,
) -> None:
    """Refuse a crowd drive whose memory or disk needs (see the module) do not fit."""
    from surfwalk.resources import check_disk

    kept = float(kept_frame_count(frames, every)) * n * KEPT_BYTES_PER_WALKER
    what = f"--crowd {n}"
    check_crowd_memory(surface, n, params, max_memory, 0.0 if scratch is not None else kept)
    if scratch is not None:
        check_disk(2.0 * kept, scratch, what, "use fewer walkers or a larger --crowd-every")


def _frames_array(shape: tuple[int, ...], scratch: Path | None) -> NDArray[np.float32]:
    """An empty float32 array: in memory, or mapped from an unnamed file in ``scratch`` whose
    space is reserved first (a full disk is then an OSError here, not a SIGBUS later)."""
    if scratch is None:
        return np.empty(shape, dtype=np.float32)
    nbytes = max(math.prod(shape) * 4, 1)
    try:
        with tempfile.TemporaryFile(dir=scratch, prefix=".crowd-frames-") as f:
            os.posix_fallocate(f.fileno(), 0, nbytes)
            return np.memmap(f, dtype=np.float32, mode="r+", shape=shape)
    except OSError as exc:
        raise UsageError(
            f"crowd frames in {scratch}: cannot reserve the space: {exc.strerror}"
        ) from None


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
    max_frames: int = MAX_FRAMES,
    scratch: str | Path | None = None,
    **options: Any,
) -> CrowdTrajectory:
    """Drive ``Crowd(surface, starts, params)`` (``options``: MotionParams fields on top) with
    ``script`` at ``fps``; keep every ``every``-th frame. ``clock`` (seconds, default
    ``time.perf_counter``) only times the ticks. ``scratch``: a folder for the kept frames
    (memory-mapped, see the module); None: in memory."""
    from surfwalk.motion.crowd import Crowd
    from surfwalk.motion.timing import Clock

    if isinstance(starts, int):
        check_count("crowd size", starts, 1)
    check_count("every", every, 1)
    queue, duration = script_events(script, duration)
    times = frame_times(duration, fps, max_frames=max_frames)
    keep = np.zeros(times.shape[0], dtype=bool)
    keep[::every] = True
    keep[-1] = True
    s = int(np.count_nonzero(keep))
    crowd = Crowd(surface, starts, params=params_from(params, options, "run_crowd_drive"))
    n = len(crowd)
    folder = None if scratch is None else Path(scratch)
    position = _frames_array((s, n, 3), folder)
    heading = _frames_array((s, n), folder)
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
