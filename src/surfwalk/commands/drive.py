"""``surfwalk drive``: drive a walker headless with a key script; write trajectory.csv and .png.

Every argument is checked, and the output directory prepared, before any driving starts; a bad
value raises ``UsageError`` / ``ScriptError`` (the CLI prints one line and exits 2).
"""

from __future__ import annotations

import argparse
import math
import os
import tempfile
from pathlib import Path
from typing import Any

from surfwalk.commands._terrain import add_file_options, file_options
from surfwalk.drive import SETTLE_S
from surfwalk.errors import SurfwalkError, UsageError
from surfwalk.motion.walker import DEFAULT_STEP_HEIGHT_M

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
CSV_NAME = "trajectory.csv"
PNG_NAME = "trajectory.png"
FRAMES_DIR = "frames"
CROWD_NAME = "crowd.npz"
#: Keep every this many frames of a crowd (10 per second at 60 fps): 100,000 walkers cost 1.6 MB
#: per kept frame.
DEFAULT_CROWD_EVERY = 6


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
    opt("--fps", default=f"{DEFAULT_FPS:g}", metavar="HZ", help="frames per second" + d)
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
        help=f"seconds to drive (default: the script's length + {SETTLE_S:g} s to settle)",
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
        default=str(DEFAULT_CROWD_EVERY),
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
    """Validate everything, drive, write the outputs, print what was written."""
    from surfwalk.drive import run_drive
    from surfwalk.motion.script import load_script
    from surfwalk.motion.walker import STATUS_OK
    from surfwalk.progress import Progress

    # --- validate every argument before any work ---
    fps = _number("--fps", args.fps, positive=True)
    event_rate = _number("--event-rate", args.event_rate, positive=True)
    step = _number("--step", args.step, positive=True)
    assumed_fps = _number("--assumed-fps", args.assumed_fps, positive=True)
    height = _number("--height", args.height)
    turn_deg = _number("--turn-deg", args.turn_deg)
    step_height = None if args.step_height is None else _step_height(args.step_height)
    mode = args.mode.strip().lower()
    if mode not in MODES:
        raise UsageError(f"--mode {args.mode!r}: expected one of {', '.join(MODES)}")
    duration = (
        None if args.duration is None else _number("--duration", args.duration, positive=True)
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
    write_frames = _frames_writer() if args.frames else None
    _check_out(args.out)
    surface, terrain_name = _terrain(args.terrain, file_options(args))
    start = _resolve_start(surface, start_arg)
    out = _prepare_out(args.out)  # the first change on disk: everything above is checked

    # --- drive ---
    show = args.progress or None
    drive_options: dict[str, Any] = dict(
        duration=duration,
        start=start,
        height=height,
        step=step,
        turn=math.radians(turn_deg),
        event_rate=event_rate,
        mode=mode,
        per_frame=args.per_frame,
        assumed_fps=assumed_fps,
        step_height=step_height,
        jitter=jitter,
        seed=seed,
    )
    with Progress("driving", enabled=False if args.quiet else show) as progress:
        traj = run_drive(
            surface,
            script,
            fps,
            on_ground=not args.no_on_ground,
            progress=progress,
            **drive_options,
        )
    traj.info["terrain"] = terrain_name
    written = [traj.write_csv(out / CSV_NAME)]
    if not args.no_plot:
        from surfwalk.plot import write_plot

        compare = None
        if not args.no_on_ground:
            # the same drive on the lecture's straight lines, to show what on-ground changes
            compare = run_drive(surface, script, fps, on_ground=False, **drive_options)
        png = write_plot(
            traj,
            surface,
            out / PNG_NAME,
            title_terrain=terrain_name,
            compare=compare,
            compare_label="straight line between targets (--no-on-ground, the lecture)",
        )
        written.append(png)
    crowd_traj = None
    if crowd_n:
        from surfwalk.crowd_drive import run_crowd_drive

        crowd_options = {
            k: v for k, v in drive_options.items() if k not in ("start", "jitter", "seed")
        }
        if crowd_options["step_height"] is None:
            del crowd_options["step_height"]
        with Progress("crowd", enabled=False if args.quiet else show) as progress:
            crowd_traj = run_crowd_drive(
                surface,
                script,
                crowd_n,
                fps,
                every=crowd_every,
                on_ground=not args.no_on_ground,
                progress=progress,
                **crowd_options,
            )
        crowd_traj.info["terrain"] = terrain_name
        written.append(crowd_traj.write_npz(out / CROWD_NAME))
    frames: list[Path] = []
    if write_frames is not None:
        assert frame_size is not None
        with Progress("rendering", enabled=False if args.quiet else show) as progress:
            frames = list(
                write_frames(
                    surface,
                    traj,
                    out / FRAMES_DIR,
                    size=frame_size,
                    every=frame_every,
                    progress=progress,
                )
            )

    # --- report ---
    if not args.quiet:
        timing = "per frame" if args.per_frame else "time-based"
        not_ok = sorted({st for st in traj.status if st != STATUS_OK})
        print(
            f"surfwalk drive: {terrain_name}, mode {mode} ({timing}), "
            f"{traj.t[-1]:.2f} s at {fps:g} fps, {len(traj)} frames"
        )
        print(f"  wrote {written[0]} ({len(traj)} rows)")
        for p in written[1:]:
            print(f"  wrote {p}")
        if frames:
            gifs = [f for f in frames if f.suffix.lower() == ".gif"]
            print(
                f"  wrote {len(frames) - len(gifs)} frames in {out / FRAMES_DIR}"
                + "".join(f", {g}" for g in gifs)
            )
        print(
            f"  distance travelled {traj.distance_travelled:.2f} m, "
            f"end at x={traj.position[-1, 0]:.2f} y={traj.position[-1, 1]:.2f} "
            f"z={traj.position[-1, 2]:.2f}, max |height error| {traj.max_abs_height_error:.3g} m"
        )
        if crowd_traj is not None:
            from surfwalk.crowd_drive import median_tick_ms

            print(
                f"  crowd of {crowd_n:,}: {crowd_traj.t.shape[0]} kept frames, "
                f"median tick {median_tick_ms(crowd_traj):.2f} ms"
            )
        if traj.frames_without_ground:
            print(
                f"  {traj.frames_without_ground} frames found no ground under the object "
                "(height error NaN there)"
            )
        if not_ok:
            n = sum(1 for st in traj.status if st != STATUS_OK)
            print(f"  {n} frames with a refused step: {'; '.join(not_ok)}")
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


def _resolve_start(
    surface: Any, start: tuple[float, float, float | None] | None
) -> tuple[float, float, float] | None:
    if start is None:
        return None
    x, y, heading = start
    if surface.ground(x, y) is None:
        raise UsageError(f"--start {x:g},{y:g}: no ground there (bounds {_bounds_text(surface)})")
    if heading is None:
        from surfwalk.motion.walker import default_start_of

        try:
            heading = default_start_of(surface)[2]
        except SurfwalkError:
            heading = 0.0
    return x, y, heading


def _bounds_text(surface: Any) -> str:
    (x0, y0, _), (x1, y1, _) = surface.bounds
    return f"x {x0:g}..{x1:g}, y {y0:g}..{y1:g}"


def _terrain(arg: str, load_options: dict[str, Any]) -> tuple[Any, str]:
    from surfwalk.surface.terrains import resolve_terrain

    surface = resolve_terrain(arg, **load_options)
    name = arg if not (os.sep in arg or Path(arg).suffix) else Path(arg).name
    return surface, name


def _check_out(arg: str) -> None:
    """--out must be a directory or creatable as one (checked without creating anything)."""
    out = Path(arg)
    if out.exists() and not out.is_dir():
        raise UsageError(f"--out {arg}: exists and is not a directory")
    parent = out
    while not parent.exists() and parent != parent.parent:
        parent = parent.parent
    if parent.exists() and not parent.is_dir():
        raise UsageError(f"--out {arg}: cannot create it, {parent} is not a directory")


def _prepare_out(arg: str) -> Path:
    """Create --out (with parents) and check a file can be written in it."""
    out = Path(arg)
    _check_out(arg)
    try:
        out.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=out):
            pass
    except OSError as exc:
        raise UsageError(f"--out {arg}: cannot write there: {exc.strerror or exc}") from None
    return out


def _frames_writer() -> Any:
    try:
        from surfwalk.viewer.frames import write_frames
    except ImportError as exc:
        raise UsageError(f"--frames: the offscreen frame writer is not available ({exc})") from None
    return write_frames
