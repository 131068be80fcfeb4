"""Lab benchmark: the viewer's own share of a frame with compare (5 walkers) and plots on.

    python benchmarks/lab.py [--frames 300] [--size 1280x720] [--out PATH]

Offscreen (EGL) at 1280x720 on ``hills``: a main walker and the lab (``viewer.lab_view.LabView``
with all five modes compared and the live plots on) driven by W held with A and D in turn at
60 simulated frames per second. Per frame it times, separately:

- ``lab update``: the five compared walkers' update, their probes and the history;
- ``ghosts``: drawing the five compared walkers;
- ``plots``: the plots' vertices from the history, their upload and draw, and their labels;
- ``hud``: the HUD's text (as many lines as the viewer's, the fps, pose and ground numbers
  changing) and the lab's coloured panel, re-rendered at the viewer's HUD rate, and their draw;
- ``viewer share``: all of the above plus the main walker's update and the spring-arm camera
  (everything of the frame except the renderer's scene and the swap);
- ``scene``: ``Renderer.draw`` of the same frame, for scale (not part of the share).

Two passes: "submit" times the CPU work of each part (what a real GPU overlaps with the next
frame); "with raster" ends each part with ``ctx.finish()``, so the rasterisation is included
(on llvmpipe, the software OpenGL of a machine without a GPU, that is CPU time too). Prints a
table (medians and 90th percentiles, ms) and writes ``benchmarks/results/lab.json``.
Goals (issue 8): plots <= 1 ms per frame, viewer share with compare and plots <= 2 ms.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "src"))

DEFAULT_FRAMES = 300
WARMUP_FRAMES = 20
SIM_FPS = 60.0
PARTS = ("lab update", "ghosts", "plots", "hud", "viewer share", "scene")


def status_lines(walker: Any, frame_ms: float, lab_line: str) -> list[str]:
    """As many HUD lines as the viewer's (viewer/app.py ``hud_lines``), the changing ones too."""
    x, y, z = walker.position
    return [
        f"fps       {60.0:6.1f}  ({frame_ms:5.1f} ms per frame)",
        "terrain   hills, 123,456 triangles drawn",
        "mode      linear",
        "interp    on",
        "vsync     off",
        "camera    follow (spring)",
        f"position  {x:8.2f} {y:8.2f} {z:8.2f} m",
        f"heading   {walker.heading:6.3f} rad",
        f"ground    {walker.height_over_ground:5.2f} m over triangle {walker.ground.face}",
        f"status    {walker.status}",
        lab_line,
        "H / F1    help",
    ]


def run(frames: int, size: tuple[int, int], finish: bool) -> dict[str, list[float]]:
    from surfwalk.camera import SpringArmCamera
    from surfwalk.motion import MODES, Walker
    from surfwalk.motion.params import MotionParams
    from surfwalk.surface.terrains import terrain
    from surfwalk.viewer.app import HUD_REFRESH_S
    from surfwalk.viewer.gl import offscreen_context
    from surfwalk.viewer.hud import Hud
    from surfwalk.viewer.lab_view import LabView
    from surfwalk.viewer.renderer import Renderer

    surface = terrain("hills")
    ctx = offscreen_context()
    renderer = Renderer(ctx, surface, offscreen=True, size=size)
    params = MotionParams()
    walker = Walker(surface, params=params)
    lab = LabView(ctx, surface, walker, params, pairs=list(MODES), compare=True, plots=True)
    hud = Hud(ctx)
    camera = SpringArmCamera(surface)
    proj = renderer.projection(*size)
    for w in [walker, *lab.walkers()]:
        w.press("forward", 0.0)
    times: dict[str, list[float]] = {p: [] for p in PARTS}
    hud_t = -1.0
    turn = None
    t0_prev = t6_prev = 0.0

    def end() -> None:
        if finish:
            ctx.finish()

    for i in range(WARMUP_FRAMES + frames):
        t = i / SIM_FPS
        key = ("left", "right")[int(t // 2.0) % 2]
        if key != turn:  # A and D in turn, every 2 s
            for w in [walker, *lab.walkers()]:
                if turn is not None:
                    w.release(turn, t)
                w.press(key, t)
            turn = key
        ctx.finish()
        t0 = time.perf_counter()
        walker.update(t)
        view = camera.view_matrix(walker.model_matrix, t)
        t1 = time.perf_counter()
        lab.update(t)
        lab.frame_done(t, 1.0 / SIM_FPS)
        t2 = time.perf_counter()
        renderer.draw(view, proj, model=walker.model_matrix, sphere_radius=1.0)
        ctx.finish()
        t3 = time.perf_counter()
        lab.draw(view, proj, 1.0)
        end()
        t4 = time.perf_counter()
        lab.draw_plots(hud, t, size)
        end()
        t5 = time.perf_counter()
        if t - hud_t >= HUD_REFRESH_S:
            hud.set_status(status_lines(walker, 1000.0 * (t6_prev - t0_prev), lab.hud_line(60.0)))
            hud.set_lab(lab.hud_rows())
            hud_t = t
        hud.draw(size)
        end()
        t6 = time.perf_counter()
        ctx.finish()  # the frame's GPU work ends before the next one starts, in both passes
        t0_prev, t6_prev = t0, t6
        if i < WARMUP_FRAMES:
            continue
        ms = {
            "lab update": t2 - t1,
            "ghosts": t4 - t3,
            "plots": t5 - t4,
            "hud": t6 - t5,
            "scene": t3 - t2,
        }
        ms["viewer share"] = (t1 - t0) + (t2 - t1) + (t6 - t3)
        for k, v in ms.items():
            times[k].append(1000.0 * v)
    return times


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
    print(f"{'part':<14} {'submit median':>14} {'p90':>7} {'with raster median':>19} {'p90':>7}")
    for part in PARTS:
        a, b = np.array(submit[part]), np.array(raster[part])
        row = {
            "part": part,
            "submit_median_ms": float(np.median(a)),
            "submit_p90_ms": float(np.percentile(a, 90)),
            "raster_median_ms": float(np.median(b)),
            "raster_p90_ms": float(np.percentile(b, 90)),
        }
        rows.append(row)
        print(
            f"{part:<14} {row['submit_median_ms']:14.3f} {row['submit_p90_ms']:7.3f} "
            f"{row['raster_median_ms']:19.3f} {row['raster_p90_ms']:7.3f}"
        )
    after = os.getloadavg()
    print(
        f"(load average {load[0]:.2f} before, {after[0]:.2f} after; {args.frames} frames at "
        f"{args.size}; 'scene' is not part of the share)"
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
