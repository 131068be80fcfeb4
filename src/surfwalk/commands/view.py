"""``surfwalk view`` (also ``surfwalk`` with no subcommand): the real-time window.

The viewer (moderngl, glfw) is imported inside ``run`` only, so ``surfwalk --help`` and
``surfwalk drive`` work on a machine without OpenGL.
"""

from __future__ import annotations

import argparse
import math
import os
import re
from pathlib import Path
from typing import Any

from surfwalk.commands._motion_options import add_motion_arguments, motion_params_from_args
from surfwalk.commands._terrain import add_file_options, file_options
from surfwalk.errors import UsageError

#: The terrain opened by default (surfwalk.surface.terrains.DEFAULT_TERRAIN; spelled out here so
#: building the CLI parser does not import the surface package).
DEFAULT_TERRAIN = "hills"
#: Default window size, "WxH" in screen coordinates.
DEFAULT_SIZE = "1280x720"
#: Smallest window side accepted by --size (pixels).
MIN_SIDE_PX = 16
#: Slowest --fps-cap (frames per second): below it the window answers keys (Esc too) only after
#: seconds (``--fps-cap 1e-300`` slept for ever).
MIN_FPS_CAP_HZ = 1.0
#: Largest window or frame side (pixels): the framebuffer limit of Mesa's llvmpipe and of most GPUs
#: (GL_MAX_VIEWPORT_DIMS 16384); X itself stops at 32767 with a raw BadValue.
MAX_SIDE_PX = 16384


def parse_size(text: str) -> tuple[int, int]:
    """'1280x720' → (1280, 720); argparse reports anything else."""
    m = re.fullmatch(r"\s*(\d+)\s*[xX×]\s*(\d+)\s*", text)
    if m is None:
        raise argparse.ArgumentTypeError(f"expected WIDTHxHEIGHT like 1280x720, got {text!r}")
    w, h = int(m[1]), int(m[2])
    if w < MIN_SIDE_PX or h < MIN_SIDE_PX:
        raise argparse.ArgumentTypeError(f"each side must be at least {MIN_SIDE_PX}, got {text!r}")
    if w > MAX_SIDE_PX or h > MAX_SIDE_PX:
        raise argparse.ArgumentTypeError(f"each side must be at most {MAX_SIDE_PX}, got {text!r}")
    return w, h


def _number(kind: type, minimum: float, *, strict: bool) -> Any:
    def parse(text: str) -> float | int:
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
        if not math.isfinite(value) or value < minimum or (strict and value == minimum):
            rel = ">" if strict else ">="
            raise argparse.ArgumentTypeError(f"must be {rel} {minimum:g}, got {text!r}")
        return value

    return parse


def _fps_cap(text: str) -> float:
    """--fps-cap: 0 (uncapped) or at least MIN_FPS_CAP_HZ."""
    cap = float(_number(float, 0.0, strict=False)(text))
    if 0.0 < cap < MIN_FPS_CAP_HZ:
        raise argparse.ArgumentTypeError(
            f"must be 0 (uncapped) or at least {MIN_FPS_CAP_HZ:g} frame per second, got {text!r}"
        )
    return cap


def register(subparsers: Any) -> None:
    """Add the ``view`` parser and set its ``func``."""
    p = subparsers.add_parser(
        "view",
        help="open the real-time window (the default)",
        description="The lecture's navigation program in a window: W/S forward/back, A/D turn, "
        "1 interpolation, M mode, 2 camera, V vsync, H help, F12 screenshot, R reset, Esc quit.",
    )
    p.add_argument(
        "--terrain",
        default=None,
        metavar="hills|jacksboro|PATH",
        help=f"a built-in terrain name or a mesh / heightmap file (default {DEFAULT_TERRAIN}, or "
        "a replay's own)",
    )
    p.add_argument(
        "--camera",
        choices=("spring", "lecture"),
        default="spring",
        metavar="spring|lecture",
        help="the follow camera: spring = a spring arm that the terrain shortens, with lag "
        "(default); lecture = the lecture's fixed camera_delta · camera_transformation · "
        "inverse(object_transformation)",
    )
    p.add_argument(
        "--size",
        type=parse_size,
        default=parse_size(DEFAULT_SIZE),
        metavar="WxH",
        help=f"window size (default {DEFAULT_SIZE})",
    )
    p.add_argument(
        "--vsync",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="wait for the display refresh (default on; V toggles)",
    )
    p.add_argument(
        "--fps-cap",
        type=_fps_cap,
        default=0.0,
        metavar="HZ",
        help="sleep to hold at most HZ frames per second (for displays where vsync does nothing, "
        "such as Xvfb); 0 = uncapped (default)",
    )
    p.add_argument(
        "--record", metavar="REC.jsonl", help="write one JSON line per frame to REC.jsonl"
    )
    p.add_argument(
        "--script",
        metavar="TEXT|@FILE",
        help='drive the window with a key script, as `surfwalk drive` ("w 3s, a 0.5s" or @FILE)',
    )
    p.add_argument(
        "--exit-after-script",
        action="store_true",
        help="close the window when the script (and the motion settled) or the replay is over",
    )
    p.add_argument(
        "--crowd",
        type=_number(int, 0, strict=False),
        default=0,
        metavar="N",
        help="also N walkers around the start, driven by the same keys",
    )
    p.add_argument(
        "--max-frames",
        type=_number(int, 0, strict=True),
        metavar="N",
        help="close after N frames",
    )
    p.add_argument(
        "--max-seconds",
        type=_number(float, 0.0, strict=True),
        metavar="S",
        help="close after S seconds",
    )
    p.add_argument(
        "--screenshot-dir",
        default=".",
        metavar="DIR",
        help="where F12 saves screenshots, made if missing (default: the current directory)",
    )
    p.add_argument(
        "--no-lod", dest="lod", action="store_false", help="draw the terrain at full detail"
    )
    lab = p.add_argument_group("the lab (compare the lecture's modes)")
    lab.add_argument(
        "--compare",
        nargs="?",
        const="all",
        metavar="MODES",
        help="start with one walker per mode, driven by the same keys (key C): all (default) or "
        "some of none, linear-per-frame, linear, exponential-per-frame, exponential, "
        "comma-separated",
    )
    lab.add_argument(
        "--side-by-side",
        action="store_true",
        help="compared walkers side by side across the heading (default: overlaid)",
    )
    lab.add_argument("--plots", action="store_true", help="start with the live plots shown (key P)")
    lab.add_argument(
        "--sim-fps",
        metavar="HZ|jitter",
        help="step the walkers at a simulated frame rate: 15, 30, 60, 144, 240 or jitter "
        "(keys [ and ]; default: the display's own)",
    )
    lab.add_argument(
        "--replay",
        metavar="REC.jsonl",
        help="replay a --record file: its key events at their times, the walker updated at the "
        "recorded times (its terrain, start and options unless given here)",
    )
    add_file_options(p)
    add_motion_arguments(
        p,
        note="lengths not given follow the terrain's suggested scale (the defaults shown are "
        "those of hills)",
    )
    p.set_defaults(func=run)


def _lab_options(args: argparse.Namespace) -> dict[str, Any]:
    """The ViewOptions of the lab and the replay (a replay brings terrain, start, options)."""
    from surfwalk.motion.recording import load_recording, recorded_params
    from surfwalk.viewer.lab import check_sim_rate, parse_compare

    out: dict[str, Any] = {
        "compare": args.compare is not None,
        "compare_modes": parse_compare(args.compare),
        "side_by_side": args.side_by_side,
        "plots": args.plots,
        "terrain": DEFAULT_TERRAIN if args.terrain is None else args.terrain,
    }
    if args.sim_fps is not None:
        word = args.sim_fps.strip().lower()
        try:
            out["sim_fps"] = check_sim_rate(float(word))
        except ValueError:
            out["sim_fps"] = check_sim_rate(word)
    if args.replay is not None:
        recording = load_recording(args.replay, max_memory=file_options(args).get("max_memory"))
        out["replay"] = recording.frames
        if args.terrain is None and recording.terrain is not None:
            out["terrain"] = recording.terrain
        if recording.start is not None:
            out["start"] = recording.start
        out["base_params"] = recorded_params(recording) if recording.params else None
        compared = recording.frames[0].get("compare")
        if args.compare is None and compared:
            out["compare"] = True
            out["compare_modes"] = parse_compare(",".join(str(c["mode"]) for c in compared))
    return out


def _outputs(args: argparse.Namespace) -> tuple[Path | None, Path]:
    """--record FILE and --screenshot-dir DIR, checked before a terrain is loaded or a window
    opened: the record and its ``.partial`` file as any output (no link, directory, device or
    FIFO at the name; an existing folder), the screenshot folder a writable one or one that can be
    made (it is made at the first screenshot)."""
    from surfwalk.headless.out_dir import check_out_dir
    from surfwalk.outputs import check_output, partial_path

    record = None
    if args.record is not None:
        record = check_output(args.record, label="--record")
        check_output(partial_path(record), label="--record")
    folder = args.screenshot_dir
    screenshot_dir = check_out_dir(folder, "--screenshot-dir")  # made at the first screenshot
    existing = screenshot_dir
    while not existing.exists() and existing != existing.parent:
        existing = existing.parent
    if not os.access(existing, os.W_OK | os.X_OK):
        raise UsageError(f"--screenshot-dir {folder}: permission denied (cannot write there)")
    return record, screenshot_dir


def run(args: argparse.Namespace) -> int:
    """Open the window; 0 on a clean exit (Esc, close button, --max-*, script end)."""
    from surfwalk.motion.script import load_script

    if args.exit_after_script and args.script is None and args.replay is None:
        raise UsageError("--exit-after-script: needs --script or --replay")
    record, screenshot_dir = _outputs(args)
    script = load_script(args.script) if args.script is not None else None
    lab = _lab_options(args)
    motion_params_from_args(args)  # every motion option checked before the window opens
    terrain_options = file_options(args)

    from surfwalk.viewer.app import ViewOptions, run_view  # imports moderngl and glfw

    options = ViewOptions(
        **lab,
        terrain_options=terrain_options,
        motion=lambda base: motion_params_from_args(args, base),
        camera=args.camera,
        size=args.size,
        vsync=args.vsync,
        fps_cap=args.fps_cap,
        record=record,
        script=script,
        exit_after_script=args.exit_after_script,
        crowd=args.crowd,
        max_frames=args.max_frames,
        max_seconds=args.max_seconds,
        screenshot_dir=screenshot_dir,
        lod=args.lod,
    )
    return run_view(options)
