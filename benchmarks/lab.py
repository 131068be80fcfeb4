"""Lab benchmark: the viewer's own share of a frame with compare (5 walkers) and plots on.

    python benchmarks/lab.py [--frames 300] [--size 1280x720] [--out PATH]

The real viewer (``viewer.app.App``, its ``frame()`` whole) on ``hills`` at 1280x720, offscreen
(EGL; the window is a stand-in whose poll and swap do nothing, the renderer draws into its own
framebuffer), with all five modes compared and the live plots on, driven by W held with A and D
in turn, at 60 frames per simulated second (the app's clock is stepped by 1/60 s per frame, the
walkers are updated once per frame). Per frame it times:

- ``viewer share``: the whole ``App.frame()`` but the renderer's scene (``Renderer.draw``),
  which the parts below are a breakdown of:
- ``walker+camera``: the main walker's update and the camera (spring arm, projection);
- ``lab update``: the five compared walkers' update, their probes and the history;
- ``ghosts``: drawing the five compared walkers and placing their name tags;
- ``plots``: the plots' vertices from the history, their upload and draw, and their labels;
- ``hud``: the HUD's text (the viewer's own lines, re-set at its HUD rate) and its draw;
- ``rest``: the share minus the parts (input, the fps meter, the trail, the frame's own
  bookkeeping);
- ``scene``: ``Renderer.draw`` of the same frame, for scale (not part of the share).

Two passes: "submit" times the work of issuing each part (what a real GPU overlaps with the next
frame), as wall time and as the main thread's CPU time (``time.thread_time``, which the other
processes of a loaded machine do not inflate); "with raster" ends each part with
``ctx.finish()``, so the rasterisation is included (on llvmpipe, the software OpenGL of a machine
without a GPU, that is CPU time too). The scene is finished before the lab draws over it, in both
passes. Prints a table (medians and 90th percentiles, ms) and writes
``benchmarks/results/lab.json``. Goals (issue 8): plots <= 1 ms per frame, viewer share with
compare and plots <= 2 ms.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "src"))

DEFAULT_FRAMES = 300
WARMUP_FRAMES = 20
SIM_FPS = 60.0
#: A and D are held in turn, each this long (s), W all along.
TURN_S = 2.0
PARTS = ("walker+camera", "lab update", "ghosts", "plots", "hud")
ROWS = (*PARTS, "rest", "viewer share", "scene")


class OffscreenWindow:
    """What ``App`` asks of its window, for a frame drawn offscreen: a fixed size, no input."""

    content_scale = 1.0
    should_close = False
    vsync = False

    def __init__(self, size: tuple[int, int]) -> None:
        self.framebuffer_size = self.window_size = size

    def set_handler(self, handler: object) -> None:
        pass

    def poll(self) -> None:
        pass

    def swap(self) -> None:
        pass

    def request_close(self) -> None:
        pass


class Timers:
    """Per part, the wall and thread-CPU time (s) of the calls wrapped by ``wrap`` this frame."""

    def __init__(self, finish: Callable[[], None] | None) -> None:
        self.finish = finish
        self.wall: dict[str, float] = {}
        self.cpu: dict[str, float] = {}

    def clear(self) -> None:
        self.wall = dict.fromkeys(ROWS, 0.0)
        self.cpu = dict.fromkeys(ROWS, 0.0)

    def wrap(self, obj: Any, name: str, part: str, *, finish_before: bool = False) -> None:
        """Replace ``obj.name`` (a bound method) by one that adds its time to ``part``."""
        f = getattr(obj, name)

        def timed(*args: Any, **kwargs: Any) -> Any:
            if finish_before and self.finish is not None:
                self.finish()
            w0, c0 = time.perf_counter(), time.thread_time()
            out = f(*args, **kwargs)
            if self.finish is not None:
                self.finish()
            self.wall[part] += time.perf_counter() - w0
            self.cpu[part] += time.thread_time() - c0
            return out

        setattr(obj, name, timed)


def _app(size: tuple[int, int]) -> tuple[Any, list[float]]:
    """The viewer on ``hills`` with compare (all modes) and plots on, on a stepped clock."""
    from surfwalk.motion import Walker
    from surfwalk.motion.timing import Clock
    from surfwalk.surface.terrains import resolve_terrain
    from surfwalk.viewer.app import App, ViewOptions
    from surfwalk.viewer.gl import offscreen_context
    from surfwalk.viewer.renderer import Renderer

    surface = resolve_terrain("hills")
    ctx = offscreen_context()
    options = ViewOptions(size=size, vsync=False, compare=True, plots=True)
    app = App(OffscreenWindow(size), ctx, surface, Walker(surface), options, terrain_name="hills")
    app.renderer.release()  # the window's renderer: this one draws into its own framebuffer
    app.renderer = Renderer(ctx, surface, offscreen=True, size=size)
    now = [0.0]
    app.clock = Clock(lambda: now[0])
    return app, now


def run(frames: int, size: tuple[int, int], finish: bool) -> dict[str, dict[str, list[float]]]:
    """Per row, the wall ("wall") and thread-CPU ("cpu") times (ms) of each measured frame."""
    from surfwalk.viewer import input as keys

    app, now = _app(size)
    ctx = app.ctx
    timers = Timers(ctx.finish if finish else None)
    scene = Timers(ctx.finish)  # the scene is finished before the lab draws, in both passes
    scene.wrap(app.renderer, "draw", "scene", finish_before=True)
    timers.wrap(app.walker, "update", "walker+camera")
    timers.wrap(app, "camera", "walker+camera")
    timers.wrap(app.lab, "update", "lab update")
    timers.wrap(app.lab, "draw", "ghosts")
    timers.wrap(app.lab, "draw_plots", "plots")
    timers.wrap(app, "update_hud", "hud")
    timers.wrap(app.hud, "draw", "hud")
    out: dict[str, dict[str, list[float]]] = {"wall": {r: [] for r in ROWS}}
    out["cpu"] = {r: [] for r in ROWS}
    turn: str | None = None
    for i in range(WARMUP_FRAMES + frames):
        t = now[0] = i / SIM_FPS
        key = (keys.LEFT, keys.RIGHT)[int(t // TURN_S) % 2]
        if i == 0:
            app.input.inject(keys.KeyEvent(t, keys.FORWARD, "press", "W"))
        if key != turn:  # A and D in turn
            if turn is not None:
                app.input.inject(keys.KeyEvent(t, turn, "release", turn))
            app.input.inject(keys.KeyEvent(t, key, "press", key))
            turn = key
        ctx.finish()  # the previous frame's GPU work ends before this one starts
        timers.clear()
        scene.clear()
        w0, c0 = time.perf_counter(), time.thread_time()
        app.frame()
        wall, cpu = time.perf_counter() - w0, time.thread_time() - c0
        ctx.finish()  # "submit": the lab's rasterisation is not part of issuing it
        if i < WARMUP_FRAMES:
            continue
        for kind, total, parts in (("wall", wall, timers.wall), ("cpu", cpu, timers.cpu)):
            share = total - (scene.wall if kind == "wall" else scene.cpu)["scene"]
            row = {p: parts[p] for p in PARTS}
            row["rest"] = share - sum(row.values())
            row["viewer share"] = share
            row["scene"] = (scene.wall if kind == "wall" else scene.cpu)["scene"]
            for r, v in row.items():
                out[kind][r].append(1000.0 * v)
    app.lab.release()
    app.hud.release()
    app.renderer.release()
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=DEFAULT_FRAMES)
    ap.add_argument("--size", default="1280x720")
    ap.add_argument("--out", type=Path, default=REPO / "benchmarks" / "results" / "lab.json")
    args = ap.parse_args()
    size = tuple(int(v) for v in args.size.lower().split("x"))
    load = os.getloadavg()
    wh = (size[0], size[1])
    submit, raster = run(args.frames, wh, finish=False), run(args.frames, wh, finish=True)
    rows: list[dict[str, Any]] = []
    print(
        f"{'part':<14} {'submit median':>14} {'p90':>7} {'cpu median':>11} {'p90':>7} "
        f"{'with raster median':>19} {'p90':>7}"
    )
    for part in ROWS:
        a, c, b = (np.array(x[part]) for x in (submit["wall"], submit["cpu"], raster["wall"]))
        row = {
            "part": part,
            "submit_median_ms": float(np.median(a)),
            "submit_p90_ms": float(np.percentile(a, 90)),
            "submit_cpu_median_ms": float(np.median(c)),
            "submit_cpu_p90_ms": float(np.percentile(c, 90)),
            "raster_median_ms": float(np.median(b)),
            "raster_p90_ms": float(np.percentile(b, 90)),
        }
        rows.append(row)
        print(
            f"{part:<14} {row['submit_median_ms']:14.3f} {row['submit_p90_ms']:7.3f} "
            f"{row['submit_cpu_median_ms']:11.3f} {row['submit_cpu_p90_ms']:7.3f} "
            f"{row['raster_median_ms']:19.3f} {row['raster_p90_ms']:7.3f}"
        )
    after = os.getloadavg()
    print(
        f"(load average {load[0]:.2f} before, {after[0]:.2f} after; {args.frames} frames at "
        f"{args.size}; the parts and 'rest' make up the share, 'scene' is not part of it)"
    )
    result = {
        "frames": args.frames,
        "size": args.size,
        "load_before": load,
        "load_after": after,
        "machine": {"python": platform.python_version(), "cpus": os.cpu_count()},
        "rows": rows,
    }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=2) + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()
