"""One ``surfwalk drive`` run as data: what to drive and what to write, then ``run_session``.

Everything is checked before the first change on disk (the output directory is created last,
just before the drive); the files written are trajectory.csv, trajectory.png, crowd.npz, frames/.
"""

from __future__ import annotations

from collections.abc import Callable
from contextlib import AbstractContextManager, nullcontext
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from surfwalk.errors import UsageError
from surfwalk.headless.checks import MAX_FRAMES
from surfwalk.headless.crowd import (
    DEFAULT_SAMPLE_EVERY,
    CrowdTrajectory,
    check_crowd_resources,
    run_crowd_drive,
)
from surfwalk.headless.drive import ProgressFn, run_drive
from surfwalk.headless.feed import script_events
from surfwalk.headless.frame_times import frame_count
from surfwalk.headless.out_dir import check_out_dir, prepare_out_dir
from surfwalk.headless.trajectory import Trajectory
from surfwalk.motion.params import MotionParams
from surfwalk.motion.script import Script
from surfwalk.outputs import check_output
from surfwalk.resources import check_memory

CSV_NAME = "trajectory.csv"
PNG_NAME = "trajectory.png"
FRAMES_DIR = "frames"
CROWD_NAME = "crowd.npz"
GLB_NAME = "drive.glb"
#: Planned memory of one frame of a drive (B): the trajectory's rows (measured: 180 B at the peak
#: of a 60,000-frame drive) twice over, for the plot's copies of the path. Checked when
#: --max-frames is raised past its default (1,000,000 frames: 0.4 GB).
TRAJECTORY_BYTES_PER_FRAME = 400


def check_drive_memory(
    frames: int, what: str, lower: str, max_memory: float | None, drives: int = 1
) -> None:
    """Refuse ``drives`` trajectories of ``frames`` rows held at once past the memory limit
    (``TRAJECTORY_BYTES_PER_FRAME`` a row; ``max_memory`` bytes, None: the default)."""
    check_memory(drives * frames * TRAJECTORY_BYTES_PER_FRAME, what, lower, max_memory)


ProgressFactory = Callable[[str], AbstractContextManager[ProgressFn | None]]
"""progress(label) → a context manager giving a ``ProgressFn`` (or None) for that stage."""


@dataclass(frozen=True)
class FrameSpec:
    """Offscreen frames: ``size`` (width, height) pixels, every ``every``-th trajectory row."""

    size: tuple[int, int]
    every: int


@dataclass(frozen=True)
class DriveSession:
    """A drive and its outputs: ``params`` the walker's options, the rest the drive's."""

    surface: Any
    terrain: str
    script: Script
    out: Path
    fps: float = 60.0
    params: MotionParams = field(default_factory=MotionParams)
    duration: float | None = None
    start: tuple[float, float, float] | None = None
    jitter: float = 0.0
    seed: int = 0
    plot: bool = True
    crowd: int = 0
    crowd_every: int = DEFAULT_SAMPLE_EVERY
    frames: FrameSpec | None = None
    max_frames: int = MAX_FRAMES
    max_memory: float | None = None
    """Bytes the crowd may plan to use (None: ``resources.memory_limit``'s default)."""
    gltf: bool = False
    """Also write drive.glb (``Trajectory.to_gltf``: terrain, walker, target, sampled crowd)."""
    gltf_crowd_cap: int | None = None
    """At most this many crowd walkers in drive.glb (None: ``export.gltf.DEFAULT_CROWD_CAP``)."""


@dataclass
class SessionResult:
    """The drive, the crowd drive (or None), the files written (CSV first) and the frames."""

    trajectory: Trajectory
    crowd: CrowdTrajectory | None
    written: list[Path]
    frames: list[Path]


def _no_progress(label: str) -> AbstractContextManager[ProgressFn | None]:
    return nullcontext(None)


def _frames_writer() -> Any:
    try:
        from surfwalk.viewer.frames import write_frames
    except ImportError as exc:
        raise UsageError(f"--frames: the offscreen frame writer is not available ({exc})") from None
    return write_frames


def _check_outputs(s: DriveSession) -> None:
    """Refuse too many frames, or a directory or link at an output's name, before the drive."""
    _, duration = script_events(s.script, s.duration)
    frames = frame_count(duration, s.fps, s.max_frames)
    check_drive_memory(
        frames,
        f"duration {duration:g} s at {s.fps:g} fps: {frames:,} frames",
        "lower --fps or --duration",
        s.max_memory,
    )
    check_out_dir(s.out)
    if s.crowd:
        check_crowd_resources(
            s.surface,
            s.crowd,
            frames,
            s.crowd_every,
            scratch=s.out,
            params=s.params,
            max_memory=s.max_memory,
        )
    if s.frames is not None:
        check_out_dir(s.out / FRAMES_DIR, "--frames")
    if s.out.is_dir():
        names = [CSV_NAME, *([PNG_NAME] if s.plot else []), *([CROWD_NAME] if s.crowd else [])]
        names += [GLB_NAME] if s.gltf else []
        for name in names:
            check_output(s.out / name)


def run_session(session: DriveSession, progress: ProgressFactory = _no_progress) -> SessionResult:
    """Drive, then write the CSV, the plot, crowd.npz and the frames that ``session`` asks for."""
    s = session
    write_frames = _frames_writer() if s.frames is not None else None
    _check_outputs(s)
    out = prepare_out_dir(s.out)  # the first change on disk: everything above is checked
    drive_options: dict[str, Any] = dict(
        duration=s.duration,
        start=s.start,
        jitter=s.jitter,
        seed=s.seed,
        max_frames=s.max_frames,
    )
    with progress("driving") as p:
        traj = run_drive(s.surface, s.script, s.fps, params=s.params, progress=p, **drive_options)
    traj.info["terrain"] = s.terrain
    written = [traj.write_csv(out / CSV_NAME)]
    if s.plot:
        from surfwalk.headless.plot import write_plot

        compare = None
        if s.params.on_ground:
            # the same drive on the lecture's straight lines, to show what on-ground changes
            straight = s.params.replace(on_ground=False)
            compare = run_drive(s.surface, s.script, s.fps, params=straight, **drive_options)
        written.append(
            write_plot(
                traj,
                s.surface,
                out / PNG_NAME,
                title_terrain=s.terrain,
                compare=compare,
                compare_label="straight line between targets (--no-on-ground, the lecture)",
            )
        )
    crowd = None
    if s.crowd:
        with progress("crowd") as p:
            crowd = run_crowd_drive(
                s.surface,
                s.script,
                s.crowd,
                s.fps,
                params=s.params,
                every=s.crowd_every,
                duration=s.duration,
                progress=p,
                max_frames=s.max_frames,
                scratch=out,
            )
        crowd.info["terrain"] = s.terrain
        written.append(crowd.write_npz(out / CROWD_NAME))
    if s.gltf:
        written.append(
            traj.to_gltf(out / GLB_NAME, s.surface, crowd=crowd, crowd_cap=s.gltf_crowd_cap)
        )
    frames: list[Path] = []
    if write_frames is not None and s.frames is not None:
        with progress("rendering") as p:
            frames = list(
                write_frames(
                    s.surface,
                    traj,
                    out / FRAMES_DIR,
                    size=s.frames.size,
                    every=s.frames.every,
                    progress=p,
                )
            )
    return SessionResult(traj, crowd, written, frames)
