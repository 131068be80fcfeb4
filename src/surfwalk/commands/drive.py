"""``surfwalk drive``: drive a walker headless with a key script; write trajectory.csv and .png.

This module parses the arguments and prints; the drive and its outputs are
``surfwalk.headless.session``. Every argument is checked before anything is written; a bad value
raises ``UsageError`` / ``ScriptError`` (the CLI prints one line and exits 2).
"""

from __future__ import annotations

import argparse
import math
import os
from pathlib import Path
from typing import Any

from surfwalk.commands._terrain import add_file_options, file_options
from surfwalk.commands.view import MAX_SIDE_PX
from surfwalk.errors import UsageError
from surfwalk.headless.checks import MAX_FPS_HZ, MAX_FRAMES, check_duration, check_fps
from surfwalk.headless.crowd import DEFAULT_SAMPLE_EVERY
from surfwalk.headless.feed import SETTLE_S
from surfwalk.headless.out_dir import check_out_dir
from surfwalk.motion.script import MAX_DURATION_S
from surfwalk.motion.walker import DEFAULT_STEP_HEIGHT_M
from surfwalk.resources import MEMORY_USE_FRACTION

#: The default tour of ``hills`` (19 s of keys, 20 s with the settle time), from the terrain's start
#: (0, 0) facing east: forward down the slope, back up, a 180 degree turn left in place, forward
#: west, a small right turn, a left and a right curve, then the long climb north-west up the hill.
DEFAULT_SCRIPT = "w 2s, s 1s, a 1.5s, w 3s, d 0.25s, w+a 0.5s, w 1s, w+d 0.75s, w 9s"
DEFAULT_TERRAIN = "hills"
DEFAULT_OUT = "surfwalk-drive"
DEFAULT_FPS = 60.0
DEFAULT_EVENT_RATE_HZ = 12.0
DEFAULT_HEIGHT_M = 1.0
DEFAULT_STEP_M = 0.5
DEFAULT_TURN_DEG = 10.0
#: Default size (pixels) of rendered frames, and every how many frames one is rendered.
DEFAULT_FRAME_SIZE = "640x360"
DEFAULT_FRAME_EVERY = 2
MODES = ("none", "linear", "exponential")


def register(subparsers: Any) -> None:
    """Add the ``drive`` subcommand to the CLI's subparsers."""
    p = subparsers.add_parser(
        "drive",
        help="drive a walker headless with a key script; write trajectory.csv and trajectory.png",
        description="Drive a walker over a surface with a key script, without a window, and write "
        "DIR/trajectory.csv (one row per frame) and DIR/trajectory.png (the path over a shaded "
        "height map; height over ground against time). With no options: a ~20 s tour of hills "
        "into ./surfwalk-drive/.",
    )
    d = " (default: %(default)s)"
    opt = p.add_argument
    opt(
        "--terrain",
        default=DEFAULT_TERRAIN,
        metavar="hills|jacksboro|PATH",
        help="a built-in terrain name or a mesh / heightmap file" + d,
    )
    opt(
        "--script",
        default=DEFAULT_SCRIPT,
        metavar="TEXT|@FILE",
        help="keys held for durations: 'w 3s, a 500ms, w+d 2s, wait 1s' (w/s forward/back, a/d "
        "turn left/right, '+' holds keys together, 'wait' or '-' pauses; s, ms or bare seconds). "
        "@FILE reads the script from FILE (commas or newlines between items, '#' comments); "
        "without '@' the argument is always the script text itself" + d,
    )
    opt(
        "--fps",
        default=f"{DEFAULT_FPS:g}",
        metavar="HZ",
        help=f"frames per second, at most {MAX_FPS_HZ:g}" + d,
    )
    opt(
        "--event-rate",
        default=f"{DEFAULT_EVENT_RATE_HZ:g}",
        metavar="HZ",
        help="key events per second while a key is held" + d,
    )
    opt(
        "--mode",
        default="linear",
        metavar="none|linear|exponential",
        help="interpolation between key events" + d,
    )
    opt(
        "--per-frame",
        action="store_true",
        help="the lecture's frame-counted interpolation (default: time-based, frame-rate "
        "independent)",
    )
    opt(
        "--assumed-fps",
        default=f"{DEFAULT_FPS:g}",
        metavar="HZ",
        help="the frame rate the --per-frame forms assume (the lecture's constant); with a "
        "different --fps they drift, as the lecture's code would" + d,
    )
    opt("--height", default=f"{DEFAULT_HEIGHT_M:g}", metavar="M", help="height over ground" + d)
    opt(
        "--step",
        default=f"{DEFAULT_STEP_M:g}",
        metavar="M",
        help="forward/back step per key event" + d,
    )
    opt("--turn-deg", default=f"{DEFAULT_TURN_DEG:g}", metavar="DEG", help="turn per key event" + d)
    opt(
        "--step-height",
        default=None,
        metavar="M",
        help="how far above the ground under the previous target a step may find ground; 'inf' "
        f"is the lecture's ray from above (default: the walker's, {DEFAULT_STEP_HEIGHT_M:g} m)",
    )
    opt(
        "--start",
        default=None,
        metavar="X,Y[,HEADING_DEG]",
        help="start position (m) and heading (degrees counter-clockwise from +x; default: the "
        "terrain's start)",
    )
    opt(
        "--no-on-ground",
        action="store_true",
        help="interpolate on the straight line between targets (the lecture) instead of keeping "
        "every frame on the ground",
    )
    opt(
        "--duration",
        default=None,
        metavar="S",
        help=f"seconds to drive, at most {MAX_DURATION_S:g} (one day; default: the script's "
        f"length + {SETTLE_S:g} s to settle)",
    )
    opt(
        "--max-frames",
        default=str(MAX_FRAMES),
        metavar="N",
        help="refuse a drive of more frames than this (duration x fps)" + d,
    )
    opt(
        "--memory-limit",
        default=None,
        metavar="GB",
        help="memory a --crowd drive may plan to use (default: "
        f"{MEMORY_USE_FRACTION:.0%}% of the memory available)",
    )
    opt(
        "--jitter",
        default="0",
        metavar="FRACTION",
        help="shift frame times randomly by up to ±FRACTION/2 frame periods, 0 <= FRACTION < 1, "
        "to show frame-rate independence" + d,
    )
    opt("--seed", default="0", metavar="N", help="seed of the --jitter offsets" + d)
    opt(
        "--out",
        default=DEFAULT_OUT,
        metavar="DIR",
        help="output directory, created if needed; only trajectory.csv, trajectory.png and "
        "frames/ in it are written" + d,
    )
    opt("--no-plot", action="store_true", help="write the CSV only")
    opt(
        "--frames",
        action="store_true",
        help="also render PNG frames and an animated GIF into DIR/frames (offscreen OpenGL)",
    )
    opt(
        "--frame-size",
        default=DEFAULT_FRAME_SIZE,
        metavar="WxH",
        help="size of rendered frames in pixels" + d,
    )
    opt(
        "--frame-every",
        default=str(DEFAULT_FRAME_EVERY),
        metavar="N",
        help="render every N-th frame" + d,
    )
    opt(
        "--crowd",
        default="0",
        metavar="N",
        help="also drive N walkers (random starts, the same keys) and write DIR/crowd.npz" + d,
    )
    opt(
        "--crowd-every",
        default=str(DEFAULT_SAMPLE_EVERY),
        metavar="K",
        help="keep every K-th frame of the crowd in crowd.npz" + d,
    )
    opt(
        "--progress",
        action="store_true",
        help="show progress on stderr even when it is not a terminal",
    )
    opt("--quiet", action="store_true", help="print nothing but errors")
    add_file_options(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Parse every argument, run the session (``surfwalk.headless.session``), print the summary."""
    from surfwalk.headless.session import DriveSession, FrameSpec, run_session
    from surfwalk.headless.start import resolve_start
    from surfwalk.headless.summary import drive_summary
    from surfwalk.motion.script import load_script
    from surfwalk.progress import Progress

    fps = check_fps("--fps", _number("--fps", args.fps))
    mode = args.mode.strip().lower()
    if mode not in MODES:
        raise UsageError(f"--mode {args.mode!r}: expected one of {', '.join(MODES)}")
    motion: dict[str, Any] = dict(
        height=_number("--height", args.height),
        step=_number("--step", args.step, positive=True),
        turn=math.radians(_number("--turn-deg", args.turn_deg)),
        event_rate=_number("--event-rate", args.event_rate, positive=True),
        mode=mode,
        per_frame=args.per_frame,
        assumed_fps=_number("--assumed-fps", args.assumed_fps, positive=True),
        on_ground=not args.no_on_ground,
        step_height=None if args.step_height is None else _step_height(args.step_height),
    )
    duration = (
        None
        if args.duration is None
        else check_duration("--duration", _number("--duration", args.duration, positive=True))
    )
    max_frames = _integer("--max-frames", args.max_frames, minimum=1)
    memory_gb = (
        None
        if args.memory_limit is None
        else _number("--memory-limit", args.memory_limit, positive=True)
    )
    jitter = _number("--jitter", args.jitter)
    if not 0.0 <= jitter < 1.0:
        raise UsageError(f"--jitter {args.jitter!r}: must be in [0, 1) (a fraction of a frame)")
    seed = _integer("--seed", args.seed, minimum=0)
    frame_size = _frame_size(args.frame_size) if args.frames else None
    frame_every = _integer("--frame-every", args.frame_every, minimum=1)
    crowd_n = _integer("--crowd", args.crowd, minimum=0)
    crowd_every = _integer("--crowd-every", args.crowd_every, minimum=1)
    script = load_script(args.script)
    start_arg = None if args.start is None else _start(args.start)
    check_out_dir(args.out)
    surface, terrain_name = _terrain(args.terrain, file_options(args))
    start = None if start_arg is None else resolve_start(surface, *start_arg, what="--start")
    session = DriveSession(
        surface,
        terrain_name,
        script,
        Path(args.out),
        fps,
        motion=motion,
        duration=duration,
        start=start,
        jitter=jitter,
        seed=seed,
        plot=not args.no_plot,
        crowd=crowd_n,
        crowd_every=crowd_every,
        frames=None if frame_size is None else FrameSpec(frame_size, frame_every),
        max_frames=max_frames,
        memory_limit_gb=memory_gb,
    )
    enabled = False if args.quiet else (args.progress or None)
    result = run_session(session, lambda label: Progress(label, enabled=enabled))
    if not args.quiet:
        lines = drive_summary(
            result.trajectory, terrain_name, result.written, result.frames, result.crowd
        )
        print("\n".join(lines))
    return 0


def _number(name: str, text: str, positive: bool = False) -> float:
    try:
        v = float(text)
    except (TypeError, ValueError):
        raise UsageError(f"{name} {text!r}: not a number") from None
    if not math.isfinite(v):
        raise UsageError(f"{name} {text!r}: must be finite")
    if positive and v <= 0.0:
        raise UsageError(f"{name} {text!r}: must be > 0")
    return v


def _step_height(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise UsageError(f"--step-height {text!r}: not a number") from None
    if math.isnan(v) or v < 0.0:
        raise UsageError(f"--step-height {text!r}: must be >= 0 (or inf)")
    return v


def _integer(name: str, text: str, minimum: int) -> int:
    try:
        v = int(text)
    except (TypeError, ValueError):
        raise UsageError(f"{name} {text!r}: not an integer") from None
    if v < minimum:
        raise UsageError(f"{name} {text!r}: must be >= {minimum}")
    return v


def _frame_size(text: str) -> tuple[int, int]:
    parts = text.lower().split("x")
    try:
        w, h = (int(p) for p in parts)
    except ValueError:
        raise UsageError(f"--frame-size {text!r}: expected WIDTHxHEIGHT, e.g. 640x360") from None
    if w <= 0 or h <= 0:
        raise UsageError(f"--frame-size {text!r}: width and height must be > 0")
    if w > MAX_SIDE_PX or h > MAX_SIDE_PX:
        raise UsageError(f"--frame-size {text!r}: width and height must be at most {MAX_SIDE_PX}")
    return w, h


def _start(text: str) -> tuple[float, float, float | None]:
    parts = [p.strip() for p in text.split(",")]
    if len(parts) not in (2, 3):
        raise UsageError(f"--start {text!r}: expected X,Y or X,Y,HEADING_DEG")
    try:
        vals = [float(p) for p in parts]
    except ValueError:
        raise UsageError(f"--start {text!r}: expected numbers X,Y[,HEADING_DEG]") from None
    if not all(math.isfinite(v) for v in vals):
        raise UsageError(f"--start {text!r}: values must be finite")
    heading = math.radians(vals[2]) if len(vals) == 3 else None
    return vals[0], vals[1], heading


def _terrain(arg: str, load_options: dict[str, Any]) -> tuple[Any, str]:
    from surfwalk.surface.terrains import resolve_terrain

    surface = resolve_terrain(arg, **load_options)
    name = arg if not (os.sep in arg or Path(arg).suffix) else Path(arg).name
    return surface, name
