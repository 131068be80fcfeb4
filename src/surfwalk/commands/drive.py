"""``surfwalk drive``: drive a walker headless with a key script; write trajectory.csv and .png.

This module parses the arguments and prints; the drives and their outputs are
``surfwalk.headless`` (``session`` for a plain drive, ``compare``, ``study``, ``replay``). The motion
options come from ``MotionParams`` (``commands._motion_options``); the ranges are checked by
``MotionParams`` and ``headless.checks``. Every argument is checked before anything is written; a
bad value raises ``UsageError`` / ``ScriptError`` (the CLI prints one line and exits 2).
"""

from __future__ import annotations

import argparse
import math
import os
from pathlib import Path
from typing import Any

from surfwalk.commands._motion_options import (
    add_motion_arguments,
    motion_changes_from_args,
    motion_params_from_args,
)
from surfwalk.commands._terrain import add_file_options, file_options
from surfwalk.commands.view import parse_size
from surfwalk.errors import UsageError
from surfwalk.export.gltf import DEFAULT_CROWD_CAP
from surfwalk.headless.checks import (
    MAX_FPS_HZ,
    MAX_FRAMES,
    MIN_FPS_HZ,
    check_count,
    check_duration,
    check_fps,
    check_jitter,
    check_positive,
)
from surfwalk.headless.crowd import DEFAULT_SAMPLE_EVERY
from surfwalk.headless.feed import SETTLE_S
from surfwalk.motion.modes import ALL, mode_labels, parse_modes
from surfwalk.motion.script import MAX_DURATION_S

#: The default tour of ``hills`` (19 s of keys, 20 s with the settle time), from the terrain's start
#: (0, 0) facing east: forward down the slope, back up, a 180 degree turn left in place, forward
#: west, a small right turn, a left and a right curve, then the long climb north-west up the hill.
DEFAULT_SCRIPT = "w 2s, s 1s, a 1.5s, w 3s, d 0.25s, w+a 0.5s, w 1s, w+d 0.75s, w 9s"
DEFAULT_TERRAIN = "hills"
#: Largest |heading| of --start (degrees): one turn either way; more is a typo, not an angle (the
#: radians of 1e308 degrees keep no digit of the direction).
MAX_HEADING_DEG = 360.0
DEFAULT_OUT = "surfwalk-drive"
DEFAULT_FPS = 60.0
#: The frame rates of ``--sim-fps`` with no list: the lecture's 60 and two it warns about.
DEFAULT_SIM_FPS = "30,60,144"
#: Default size (pixels) of rendered frames, and every how many frames one is rendered.
DEFAULT_FRAME_SIZE = "640x360"
DEFAULT_FRAME_EVERY = 2
#: The options that do nothing in a lab run, by the option that starts it (argument dests).
_PLAIN_ONLY = ("crowd", "crowd_every", "frames", "frame_size", "frame_every")
NOT_WITH: dict[str, tuple[str, ...]] = {
    "compare": _PLAIN_ONLY,
    "sim_fps": (*_PLAIN_ONLY, "fps", "no_plot"),
    "replay": (*_PLAIN_ONLY, "script", "fps", "duration", "jitter", "seed"),
}


def register(subparsers: Any) -> None:
    """Add the ``drive`` subcommand to the CLI's subparsers."""
    p = subparsers.add_parser(
        "drive",
        help="drive a walker headless with a key script; write trajectory.csv and trajectory.png",
        description="Drive a walker over a surface with a key script, without a window, and write "
        "DIR/trajectory.csv (one row per frame) and DIR/trajectory.png (the path over a shaded "
        "height map; height over ground against time). With no options: a ~20 s tour of hills "
        "into ./surfwalk-drive/. --compare, --sim-fps and --replay are the lecture's lab.",
    )
    d = " (default: %(default)s)"
    opt = p.add_argument
    opt(
        "--terrain",
        default=None,
        metavar="hills|jacksboro|PATH",
        help="a built-in terrain name or a mesh / heightmap file (default: the --replay "
        f"recording's, else {DEFAULT_TERRAIN})",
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
        help=f"frames per second, {MIN_FPS_HZ:g} to {MAX_FPS_HZ:g}" + d,
    )
    opt(
        "--start",
        default=None,
        metavar="X,Y[,HEADING_DEG]",
        help="start position (m) and heading (degrees counter-clockwise from +x; default: the "
        "terrain's start)",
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
        help="output directory, created if needed; only the files named here are written in it" + d,
    )
    opt("--no-plot", action="store_true", help="write the CSV files only")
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
        help="also drive N walkers (random starts, the same keys) and write DIR/crowd.npz "
        "(positions, headings, status codes into surfwalk.STATUSES)" + d,
    )
    opt(
        "--crowd-every",
        default=str(DEFAULT_SAMPLE_EVERY),
        metavar="K",
        help="keep every K-th frame of the crowd in crowd.npz" + d,
    )
    opt(
        "--gltf",
        action="store_true",
        help="also write DIR/drive.glb (binary glTF 2.0 for Blender, three.js, ...): the terrain "
        "with its height colours, the walker and its target animated, one keyframe per frame; "
        "with --crowd, up to --gltf-crowd-cap of the walkers",
    )
    opt(
        "--gltf-crowd-cap",
        default=None,
        metavar="N",
        help="at most N crowd walkers in drive.glb, sampled evenly (one node each; default: "
        f"{DEFAULT_CROWD_CAP})",
    )
    opt(
        "--progress",
        action="store_true",
        help="show progress on stderr even when it is not a terminal",
    )
    opt("--quiet", action="store_true", help="print nothing but errors")
    lab = p.add_argument_group(
        "the lecture's lab", "compare the modes, measure the frame-rate dependence, replay"
    )
    one = lab.add_mutually_exclusive_group()
    one.add_argument(
        "--compare",
        action="store_true",
        help="drive one walker per mode with the same keys and write "
        "DIR/trajectory-<mode>.csv each and DIR/compare.png (paths, speed, lag)",
    )
    one.add_argument(
        "--sim-fps",
        nargs="?",
        const=DEFAULT_SIM_FPS,
        default=None,
        metavar="HZ,HZ,...",
        help="drive at each of these frame rates (the modes of --modes, or --mode all) and write "
        "DIR/study.csv (and print it): distance, mean speed, max lag, max height error "
        f"(no list: {DEFAULT_SIM_FPS})",
    )
    lab.add_argument(
        "--replay",
        default=None,
        metavar="REC.jsonl",
        help="replay a `surfwalk view --record` file (its key events at their times, its frame "
        "times) and write DIR/trajectory.csv; with --compare, in every mode",
    )
    lab.add_argument(
        "--modes",
        default=None,
        metavar="LIST",
        help=f"the modes of --compare / --sim-fps: {ALL} (the default for --compare) or some of "
        f"{','.join(mode_labels())}; --mode {ALL} is the same as --modes {ALL}",
    )
    add_motion_arguments(p, note="with --replay, the recording's options")
    add_file_options(p)
    p.set_defaults(func=run)
    p.set_defaults(drive_defaults=vars(p.parse_args([])))  # to tell which options were given


def run(args: argparse.Namespace) -> int:
    """Parse every argument, drive (plain, compare, study or replay), print what was written."""
    from surfwalk.headless.out_dir import check_out_dir
    from surfwalk.motion.script import load_script

    _check_applies(args)
    modes = _modes(args)  # before the motion options: --mode all is not a MotionParams mode
    fps = check_fps("--fps", _float("--fps", args.fps))
    duration = None
    if args.duration is not None:
        duration = check_duration(
            "--duration", check_positive("--duration", _float("--duration", args.duration))
        )
    max_frames = check_count("--max-frames", _int("--max-frames", args.max_frames), 1)
    jitter = check_jitter("--jitter", _float("--jitter", args.jitter))
    seed = check_count("--seed", _int("--seed", args.seed), 0)
    frame_size = _frame_size(args.frame_size) if args.frames else None
    frame_every = check_count("--frame-every", _int("--frame-every", args.frame_every), 1)
    crowd_n = check_count("--crowd", _int("--crowd", args.crowd), 0)
    crowd_every = check_count("--crowd-every", _int("--crowd-every", args.crowd_every), 1)
    sim_fps = None if args.sim_fps is None else _fps_list(args.sim_fps)
    gltf_cap = _gltf_crowd_cap(args)
    start_arg = None if args.start is None else _start(args.start)
    motion_params_from_args(args)  # every motion option checked before any loading
    check_out_dir(args.out)
    file_options(args)  # the terrain argument and its file options, before any loading
    common: dict[str, Any] = dict(
        duration=duration, jitter=jitter, seed=seed, max_frames=max_frames
    )

    if args.replay is not None:
        if sim_fps is not None:
            raise UsageError("--sim-fps: not with --replay (a recording has its own frame times)")
        return _run_replay(args, start_arg, modes, max_frames)
    script = load_script(args.script)
    if args.compare or sim_fps is not None:  # the frames every mode drives, before any loading
        _check_lab_frames(
            script, duration, max([fps] if sim_fps is None else sim_fps), max_frames,
            file_options(args).get("max_memory"), _drives_held(args, modes),
        )  # fmt: skip
    surface, terrain_name = _terrain(
        DEFAULT_TERRAIN if args.terrain is None else args.terrain,
        file_options(args),
        _progress_enabled(args),
    )
    start = _start_on(surface, start_arg)
    params = motion_params_from_args(args)
    if args.compare:
        return _run_compare(args, surface, terrain_name, script, fps, modes, params, start, common)
    if sim_fps is not None:
        if modes is None:
            modes = [(params.mode, params.per_frame)]
        return _run_study(
            args, surface, terrain_name, script, sim_fps, modes, params, start, common
        )
    if modes is not None:
        raise UsageError(f"--modes / --mode {ALL}: only with --compare or --sim-fps")
    from surfwalk.headless.session import DriveSession, FrameSpec, run_session
    from surfwalk.headless.summary import drive_summary

    session = DriveSession(
        surface,
        terrain_name,
        script,
        Path(args.out),
        fps,
        params=params,
        start=start,
        plot=not args.no_plot,
        crowd=crowd_n,
        crowd_every=crowd_every,
        frames=None if frame_size is None else FrameSpec(frame_size, frame_every),
        max_memory=file_options(args).get("max_memory"),
        gltf=args.gltf,
        gltf_crowd_cap=gltf_cap,
        **common,
    )
    result = run_session(session, _progress_factory(args))
    _say(args, drive_summary(result.trajectory, terrain_name, result.written, result.frames,
                             result.crowd))  # fmt: skip
    if args.gltf and crowd_n > gltf_cap:
        _say(
            args,
            [f"  drive.glb holds {gltf_cap:,} of the {crowd_n:,} crowd walkers (sampled evenly)"],
        )
    return 0


def _run_compare(
    args: argparse.Namespace,
    surface: Any,
    terrain: str,
    script: Any,
    fps: float,
    modes: list[tuple[str, bool]] | None,
    params: Any,
    start: Any,
    common: dict[str, Any],
) -> int:
    from surfwalk.headless.compare import run_compare

    pairs = parse_modes(ALL) if modes is None else modes
    with _progress_factory(args)("comparing") as progress:
        runs = run_compare(
            surface, script, fps, pairs, params=params, start=start, progress=progress, **common
        )
    _write_compare(args, runs, surface, f"{terrain}, {len(runs)} modes at {fps:g} fps", terrain)
    return 0


def _check_lab_frames(
    script: Any,
    duration: float | None,
    fps: float,
    max_frames: int,
    max_memory: float | None,
    drives: int,
) -> None:
    """Refuse a --compare / --sim-fps drive of more than ``max_frames`` frames at ``fps`` (the
    highest rate), or whose ``drives`` trajectories held at once pass the memory limit."""
    from surfwalk.headless.feed import script_events
    from surfwalk.headless.frame_times import frame_count
    from surfwalk.headless.session import check_drive_memory

    _, length = script_events(script, duration)
    frames = frame_count(length, fps, max_frames)
    what = f"duration {length:g} s at {fps:g} fps: {frames:,} frames"
    check_drive_memory(
        frames, what + (f" × {drives} modes" if drives > 1 else ""),
        "lower --fps or --duration" + (", or fewer --modes" if drives > 1 else ""),
        max_memory, drives,
    )  # fmt: skip


def _drives_held(args: argparse.Namespace, modes: list[tuple[str, bool]] | None) -> int:
    """How many trajectories a run holds at once: one per mode with --compare, else one."""
    return len(parse_modes(ALL) if modes is None else modes) if args.compare else 1


def _write_compare(
    args: argparse.Namespace, runs: dict[str, Any], surface: Any, what: str, title: str
) -> None:
    from surfwalk.headless.compare import write_compare
    from surfwalk.headless.out_dir import prepare_out_dir

    out = prepare_out_dir(args.out)
    written = write_compare(runs, surface, out, title=title, plot=not args.no_plot)
    lines = [f"surfwalk drive --compare: {what}"]
    lines += [f"  wrote {p}" for p in written]
    for label, traj in runs.items():
        lines.append(
            f"  {label:22s} distance {traj.distance_travelled:8.2f} m, "
            f"max lag {float(traj.lag.max()):6.3f} m"
        )
    _say(args, lines)


def _run_study(
    args: argparse.Namespace,
    surface: Any,
    terrain: str,
    script: Any,
    fps_list: list[float],
    modes: list[tuple[str, bool]],
    params: Any,
    start: Any,
    common: dict[str, Any],
) -> int:
    from surfwalk.headless.out_dir import prepare_out_dir
    from surfwalk.headless.study import CSV_NAME, run_study, study_table, write_study_csv

    with _progress_factory(args)("study") as progress:
        rows = run_study(
            surface, script, fps_list, modes, params=params, start=start, progress=progress,
            **common,
        )  # fmt: skip
    out = prepare_out_dir(args.out)
    path = write_study_csv(rows, out / CSV_NAME)
    _say(
        args,
        [
            f"surfwalk drive --sim-fps: {terrain}, {len(modes)} modes × {len(fps_list)} frame "
            f"rates (distance and mean speed up to the end of the keys)",
            *study_table(rows),
            f"  wrote {path}",
        ],
    )
    return 0


def _run_replay(
    args: argparse.Namespace,
    start_arg: Any,
    modes: list[tuple[str, bool]] | None,
    max_frames: int,
) -> int:
    from surfwalk.headless.out_dir import prepare_out_dir
    from surfwalk.headless.replay import load_recording, max_replay_error, recorded_params, replay
    from surfwalk.headless.session import CSV_NAME, PNG_NAME
    from surfwalk.headless.summary import drive_summary

    if start_arg is not None:
        raise UsageError("--start: not with --replay (the recording has its start)")
    from surfwalk.headless.session import check_drive_memory

    max_memory = file_options(args).get("max_memory")
    recording = load_recording(args.replay, max_memory=max_memory)
    frames = len(recording.times)
    what = f"--replay {args.replay}: {frames:,} frames"
    if frames > max_frames:
        raise UsageError(
            f"{what}, more than the limit {max_frames:,} (replay a shorter recording, or raise "
            "--max-frames)"
        )
    drives = _drives_held(args, modes)
    check_drive_memory(
        frames, what + (f" × {drives} modes" if drives > 1 else ""),
        "replay a shorter recording" + (" or fewer --modes" if drives > 1 else ""),
        max_memory, drives,
    )  # fmt: skip
    terrain_arg = args.terrain if args.terrain is not None else recording.terrain or DEFAULT_TERRAIN
    surface, terrain_name = _terrain(terrain_arg, file_options(args), _progress_enabled(args))
    params = motion_params_from_args(args, recorded_params(recording))
    changed = sorted(motion_changes_from_args(args))
    if args.compare:
        from surfwalk.headless.compare import compare_modes

        def one(p: Any) -> Any:
            return replay(surface, recording, p, keep_mode=True)

        with _progress_factory(args)("comparing") as progress:
            runs = compare_modes(
                one, parse_modes(ALL) if modes is None else modes, params, progress
            )
        what = f"{args.replay} replayed in {len(runs)} modes"
        _write_compare(
            args, runs, surface, what, f"{terrain_name}, replay of {recording.path.name}"
        )
        return 0
    if modes is not None:
        raise UsageError(f"--modes / --mode {ALL}: only with --compare or --sim-fps")
    keep_mode = bool({"mode", "per_frame"} & set(changed))
    with _progress_factory(args)("replaying") as progress:
        traj = replay(surface, recording, params, progress, keep_mode=keep_mode)
    traj.info["terrain"] = terrain_name
    out = prepare_out_dir(args.out)
    written = [traj.write_csv(out / CSV_NAME)]
    if not args.no_plot:
        from surfwalk.headless.plot import write_plot

        written.append(write_plot(traj, surface, out / PNG_NAME, title_terrain=terrain_name))
    lines = drive_summary(traj, terrain_name, written)
    lines[0] = f"surfwalk drive --replay {args.replay}: {terrain_name}, {len(traj)} frames"
    lines.append(
        f"  largest distance from the recorded positions {max_replay_error(traj, recording):.3g} m"
        + (f" (with {', '.join(changed)} changed)" if changed else "")
    )
    _say(args, lines)
    return 0


def _check_applies(args: argparse.Namespace) -> None:
    """An option that a lab run would ignore (``NOT_WITH``), given with it: UsageError."""
    defaults = getattr(args, "drive_defaults", {})
    for lab, ignored in NOT_WITH.items():
        if getattr(args, lab) in (None, False):
            continue
        for name in ignored:
            if name in defaults and getattr(args, name) != defaults[name]:
                flag, with_flag = (f"--{n.replace('_', '-')}" for n in (name, lab))
                raise UsageError(f"{flag}: does nothing with {with_flag}")


def _say(args: argparse.Namespace, lines: list[str]) -> None:
    if not args.quiet:
        print("\n".join(lines))


def _progress_enabled(args: argparse.Namespace) -> bool | None:
    """False with --quiet, True with --progress, else None (only on a terminal)."""
    return False if args.quiet else (args.progress or None)


def _progress_factory(args: argparse.Namespace) -> Any:
    from surfwalk.progress import Progress

    enabled = _progress_enabled(args)
    return lambda label: Progress(label, enabled=enabled)


def _modes(args: argparse.Namespace) -> list[tuple[str, bool]] | None:
    """--modes LIST, or --mode all (taken out of the motion options); None if neither."""

    mode = getattr(args, "motion_mode", None)
    if mode is not None and mode.strip().lower() == ALL:
        if args.modes is not None:
            raise UsageError(f"--mode {ALL}: give either --mode {ALL} or --modes, not both")
        args.motion_mode = None
        return parse_modes(ALL, "--mode")
    return None if args.modes is None else parse_modes(args.modes)


def _float(name: str, text: str) -> float:
    try:
        return float(text)
    except (TypeError, ValueError):
        raise UsageError(f"{name} {text!r}: not a number") from None


def _int(name: str, text: str) -> int:
    try:
        return int(text)
    except (TypeError, ValueError):
        raise UsageError(f"{name} {text!r}: not an integer") from None


def _fps_list(text: str) -> list[float]:
    words = [w for w in text.replace(" ", "").split(",") if w]
    if not words:
        raise UsageError(f"--sim-fps {text!r}: give frame rates, e.g. {DEFAULT_SIM_FPS}")
    rates = [check_fps("--sim-fps", _float("--sim-fps", w)) for w in words]
    twice = sorted({r for r in rates if rates.count(r) > 1})
    if twice:
        raise UsageError(
            f"--sim-fps {text!r}: {', '.join(f'{r:g}' for r in twice)} given more than once "
            "(give each frame rate once)"
        )
    return rates


def _frame_size(text: str) -> tuple[int, int]:
    """--frame-size WxH, by the rule of ``surfwalk view --size``."""
    try:
        return parse_size(text)
    except argparse.ArgumentTypeError as exc:
        raise UsageError(f"--frame-size: {exc}") from None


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
    if len(vals) == 3 and abs(vals[2]) > MAX_HEADING_DEG:
        raise UsageError(
            f"--start {text!r}: the heading must be within ±{MAX_HEADING_DEG:g} degrees"
        )
    heading = math.radians(vals[2]) if len(vals) == 3 else None
    return vals[0], vals[1], heading


def _gltf_crowd_cap(args: argparse.Namespace) -> int:
    """--gltf-crowd-cap (only with --gltf, which only a plain drive writes)."""
    if args.gltf and (args.compare or args.sim_fps is not None or args.replay is not None):
        raise UsageError(
            "--gltf: only for a plain drive, not with --compare, --sim-fps or --replay"
        )
    if args.gltf_crowd_cap is None:
        return DEFAULT_CROWD_CAP
    if not args.gltf:
        raise UsageError("--gltf-crowd-cap: only with --gltf")
    return check_count("--gltf-crowd-cap", _int("--gltf-crowd-cap", args.gltf_crowd_cap), 0)


def _start_on(surface: Any, start: tuple[float, float, float | None] | None) -> Any:
    from surfwalk.headless.start import resolve_start

    return None if start is None else resolve_start(surface, *start, what="--start")


def _terrain(
    arg: str, load_options: dict[str, Any], progress: bool | None = None
) -> tuple[Any, str]:
    from surfwalk.progress import stage
    from surfwalk.surface.terrains import resolve_terrain

    name = arg if not (os.sep in arg or Path(arg).suffix) else Path(arg).name
    with stage(f"loading {name}", enabled=progress):
        surface = resolve_terrain(arg, **load_options)
    with stage("ground index", enabled=progress):
        (x_lo, y_lo, _), (x_hi, y_hi, _) = surface.bounds
        surface.ground(0.5 * (x_lo + x_hi), 0.5 * (y_lo + y_hi))  # the first query builds it
    return surface, name
