"""Render benchmark: frames offscreen (EGL) along a follow-camera path; median frame time.

    python benchmarks/render.py [--frames 150] [--rounds 2] [--size 1280x720] [--no-panda]
                                [--terrains hills,jacksboro] [--parts terrain,crowd,window]
                                [--crowds 0,2000,20000,100000] [--out PATH]

For each terrain (hills, jacksboro, and Roaming Ralph's ``data/ralph/ralph_world_all.ply``
when present) a walker drives a fixed key script (``PATH_SCRIPT``); the follow camera's views along
that drive are rendered at 1280x720, each frame timed from the start of the draw to the end of the
read back of its pixels (``Renderer.draw`` + ``Renderer.read_pixels``; the simulation is done
before timing starts). The surfwalk renderer runs in three configurations, interleaved frame by
frame so a changing machine load hits them alike:

- ``lod+cull``: chunks, frustum culling and level of detail (the viewer's default);
- ``cull``: chunks and frustum culling, full detail everywhere;
- ``plain``: every triangle every frame (one vertex buffer, nothing culled).

When ``panda3d`` imports (``pip install panda3d``), Panda3D renders the same meshes offscreen
(``p3headlessgl``, EGL) with the same camera path and lens and copies each frame to RAM, lit by a
directional plus an ambient light.

Every case runs in a fresh subprocess, without and with
``GLIBC_TUNABLES=glibc.malloc.trim_threshold=268435456`` (glibc reads it only at process start),
``--rounds`` times alternately; the table keeps the least disturbed run (lowest median) of each,
and also shows the CPU time of all threads per frame and the minor page faults per frame (both
barely change with the machine's load, unlike wall time on a shared 2-core machine). Prints a
table and writes ``benchmarks/results/render.json`` (every run, and the machine's description).
Set ``SURFWALK_BENCH_DUMP=DIR`` to save each case's last frame as a PNG.

Crowd rows (``--parts crowd``): on ``CROWD_TERRAIN`` the same drive with a Crowd of each size in
``--crowds`` around the walker's start (placed as ``surfwalk view --crowd N`` places it, driven by
the same keys), all sizes interleaved frame by frame in one process, so the ratio to the row
without a crowd is measured side by side. Each frame is made as the viewer makes it: the crowd's
tick (``Crowd.update``) starts on its own thread (``viewer.crowd_tick.CrowdTicker``), the renderer
starts the crowd's pass (cull, levels, rows) on another and draws the terrain meanwhile, then waits
for both, writes the crowd's buffer and draws the rest; frame = all that + read back. Per frame:
the tick's own time (on its thread), the upload's (the pass on its thread + the buffer writes), their
sum as a share of the frame ("tick+up", what they cost when they ran one after the other before
the draw), and the time the frame's thread waited for them plus the buffer writes ("waited": the
part of the frame they still hold up; its share of the frame is the 'tick + upload' that the frame
pays).

Window rows (``--parts window``): ``surfwalk view --terrain CROWD_TERRAIN --crowd N --no-vsync``
in a real window on a virtual screen (Xvfb), driven by ``WINDOW_SCRIPT``; the frame time is the
median interval between the frames of its ``--record`` file (the whole loop: input, tick, draw,
HUD, swap). The crowd sizes alternate run by run, ``--rounds`` times.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import resource
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "src"))

#: The environment setting whose effect is measured (glibc stops trimming the heap below 256 MB).
TUNABLE = "glibc.malloc.trim_threshold=268435456"
#: Frames timed per case, and untimed frames first (shader compilation, first-touch of buffers).
DEFAULT_FRAMES = 150
WARMUP_FRAMES = 8
#: Each case runs this many times, alternating with and without the tunable; the table shows the
#: least disturbed run (lowest median) of each, since other work on the machine only adds time.
DEFAULT_ROUNDS = 2
DEFAULT_SIZE = (1280, 720)
#: The walker's drive that makes the camera path: forward, turns both ways, forward again.
PATH_SCRIPT = "w 2s, a 1.5s, w 2s, d 3s, w 2s, a 0.75s, w 1s"
PATH_FPS = 60.0
#: Roaming Ralph's whole scene (terrain, trees, rocks), next to the repository.
RALPH_PLY = REPO / "data" / "ralph" / "ralph_world_all.ply"
CONFIGS = {
    "lod+cull": {"lod": True, "cull": True},
    "cull": {"lod": False, "cull": True},
    "plain": {"lod": False, "cull": False},
}
RESULTS = REPO / "benchmarks" / "results" / "render.json"
#: Crowd rows: the terrain, and the crowd sizes (walkers; 0 is the row the others are compared to).
CROWD_TERRAIN = "jacksboro"
DEFAULT_CROWDS = (0, 2000, 20000, 100000)
#: Window rows: the key script the viewer plays (walking forward with turns), and frames at the
#: start of each run left out of the median (the window appearing, first uploads).
WINDOW_SCRIPT = "w 3s, a 1s, w 3s, d 1s, w 2s"
WINDOW_SKIP_FRAMES = 10
#: Window rows: the longest a viewer run may take (s) before it is stopped and reported failed.
WINDOW_TIMEOUT_S = 600.0
PARTS = ("terrain", "crowd", "window")
#: When set, each child saves its last frame as PNG into this directory (to check the views match).
DUMP_ENV = "SURFWALK_BENCH_DUMP"


def dump(image: np.ndarray, name: str) -> None:
    """Save an (H, W, 3) top-row-first frame when DUMP_ENV names a directory."""
    folder = os.environ.get(DUMP_ENV)
    if folder:
        from PIL import Image

        Path(folder).mkdir(parents=True, exist_ok=True)
        Image.fromarray(image).save(Path(folder) / f"{name}.png")


def terrains() -> list[str]:
    names = ["hills", "jacksboro"]
    if RALPH_PLY.exists():
        names.append(str(RALPH_PLY))
    return names


def short_name(terrain: str) -> str:
    return Path(terrain).stem if terrain.endswith(".ply") else terrain


def load(terrain: str) -> Any:
    from surfwalk.surface import Surface
    from surfwalk.surface import terrain as builtin

    return Surface.load(terrain) if terrain.endswith(".ply") else builtin(terrain)


def camera_path(surface: Any, frames: int) -> tuple[np.ndarray, np.ndarray, float]:
    """(views (frames, 4, 4), models (frames, 4, 4), sphere radius) along the scripted drive."""
    from surfwalk.camera import FollowCamera
    from surfwalk.headless import run_drive
    from surfwalk.motion.script import parse_script
    from surfwalk.pose import pose_to_matrix

    traj = run_drive(surface, parse_script(PATH_SCRIPT), fps=PATH_FPS)
    rows = np.linspace(0, len(traj.t) - 1, frames).round().astype(int)
    cam = FollowCamera()
    models = np.array([pose_to_matrix(traj.position[i], traj.orientation[i]) for i in rows])
    views = np.array([cam.view_matrix(m) for m in models])
    return views, models, float(traj.height)


# ------------------------------------------------------------------------- children


def child_surfwalk(terrain: str, frames: int, size: tuple[int, int]) -> list[dict[str, Any]]:
    from surfwalk.viewer.gl import offscreen_context
    from surfwalk.viewer.renderer import Renderer

    surface = load(terrain)
    views, models, radius = camera_path(surface, frames)
    ctx = offscreen_context()
    r = Renderer(ctx, surface, offscreen=True, size=size)
    proj = r.projection()
    times: dict[str, list[float]] = {k: [] for k in CONFIGS}
    cpu: dict[str, list[float]] = {k: [] for k in CONFIGS}
    faults: dict[str, list[int]] = {k: [] for k in CONFIGS}
    tris: dict[str, list[int]] = {k: [] for k in CONFIGS}
    pixels = np.empty((size[1], size[0], 3), dtype=np.uint8)
    for i in range(-WARMUP_FRAMES, frames):
        k = max(i, 0)
        trail = models[max(0, k - 60) : k + 1, :3, 3]
        for name, cfg in CONFIGS.items():
            r.lod, r.cull = cfg["lod"], cfg["cull"]
            f0, c0, t0 = _faults(), time.process_time(), time.perf_counter()
            r.draw(views[k], proj, model=models[k], trail=trail, sphere_radius=radius)
            r.read_pixels(out=pixels)
            dt, dc, df = time.perf_counter() - t0, time.process_time() - c0, _faults() - f0
            if i >= 0:
                times[name].append(dt)
                cpu[name].append(dc)
                faults[name].append(df)
                tris[name].append(r.stats.triangles)
    info = {"gl_renderer": ctx.info["GL_RENDERER"], "gl_version": ctx.info["GL_VERSION"]}
    dump(r.read_pixels(), f"{short_name(terrain)}_surfwalk")
    r.release()
    ctx.release()
    return [
        _row(
            terrain,
            surface,
            "surfwalk " + name,
            times[name],
            cpu[name],
            faults[name],
            tris[name],
            info,
        )
        for name in CONFIGS
    ]


def crowd_scene(
    surface: Any, frames: int, sizes: list[int]
) -> tuple[np.ndarray, np.ndarray, float, np.ndarray, list[Any]]:
    """The crowd rows' scene, as ``surfwalk view --terrain CROWD_TERRAIN --crowd N`` shows it: the
    terrain's suggested walker scale, the drive of PATH_SCRIPT seen from the viewer's follow
    camera, and one Crowd per size (None for 0) placed as the viewer places it. Returns (views,
    models, sphere radius, times, crowds)."""
    from surfwalk.headless import run_drive
    from surfwalk.motion.crowd import Crowd
    from surfwalk.motion.params import MotionParams
    from surfwalk.motion.script import parse_script
    from surfwalk.pose import pose_to_matrix
    from surfwalk.scale import scaled_params, suggested_scale
    from surfwalk.viewer.app import ViewOptions, crowd_starts, follow_camera

    scale = suggested_scale(surface, CROWD_TERRAIN)
    params = scaled_params(MotionParams(), scale)
    traj = run_drive(surface, parse_script(PATH_SCRIPT), fps=PATH_FPS, params=params)
    rows = np.linspace(0, len(traj.t) - 1, frames).round().astype(int)
    times = np.asarray(traj.t, np.float64)[rows]
    models = np.array([pose_to_matrix(traj.position[i], traj.orientation[i]) for i in rows])
    camera = follow_camera(ViewOptions().camera, surface, scale)
    views = np.array([camera.view_matrix(m, t) for m, t in zip(models, times, strict=True)])
    x, y = models[0, 0, 3], models[0, 1, 3]
    heading = math.atan2(models[0, 1, 0], models[0, 0, 0])
    crowds = [
        None
        if n == 0
        else Crowd(surface, crowd_starts(surface, (x, y), heading, n, params.height), params=params)
        for n in sizes
    ]
    return views, models, params.height, times, crowds


def child_crowd(terrain: str, frames: int, size: tuple[int, int], sizes: list[int]) -> list[Any]:
    """Frames with a crowd of each size, interleaved frame by frame (see the module's docstring)."""
    from surfwalk.motion.script import parse_script
    from surfwalk.viewer.crowd_tick import CrowdTicker
    from surfwalk.viewer.gl import offscreen_context
    from surfwalk.viewer.renderer import Renderer

    surface = load(terrain)
    views, models, radius, times, crowds = crowd_scene(surface, frames, sizes)
    tickers = [None if crowd is None else CrowdTicker(crowd) for crowd in crowds]
    events = parse_script(PATH_SCRIPT).events
    ctx = offscreen_context()
    r = Renderer(ctx, surface, offscreen=True, size=size)
    proj = r.projection()
    keys = ("tick", "pass", "write", "exposed", "frame")
    rec: dict[int, dict[str, list[float]]] = {n: {k: [] for k in keys} for n in sizes}
    levels: dict[int, list[dict[str, int]]] = {n: [] for n in sizes}
    pixels = np.empty((size[1], size[0], 3), dtype=np.uint8)
    done = 0  # script events handed to the crowds so far
    for i in range(-WARMUP_FRAMES, frames):
        k = max(i, 0)
        t = float(times[k])
        due = [ev for ev in events[done:] if ev.t <= t]
        done += len(due)
        trail = models[max(0, k - 60) : k + 1, :3, 3]
        for n, crowd, ticker in zip(sizes, crowds, tickers, strict=True):
            t0 = time.perf_counter()
            if crowd is not None and ticker is not None:
                for ev in due:
                    (crowd.press if ev.kind == "press" else crowd.release)(ev.action, ev.t)
                ticker.start([t])  # as the viewer does: the tick runs while the terrain is drawn
            r.draw(
                views[k],
                proj,
                model=models[k],
                trail=trail,
                sphere_radius=radius,
                crowd_source=None if ticker is None else ticker.result,
            )
            r.read_pixels(out=pixels)
            t2 = time.perf_counter()
            if i >= 0:
                d = r.crowd
                values = (
                    (0.0, 0.0, 0.0, 0.0)
                    if ticker is None
                    else (ticker.tick_s, d.pass_s, d.write_s, d.upload_s)
                )
                for key, v in zip(keys, (*values, t2 - t0), strict=True):
                    rec[n][key].append(v)
                levels[n].append(dict(r.stats.crowd_levels))
            if i == frames - 1:
                dump(pixels, f"{short_name(terrain)}_crowd_{n}")
    info = {"gl_renderer": ctx.info["GL_RENDERER"], "gl_version": ctx.info["GL_VERSION"]}
    for ticker in tickers:
        if ticker is not None:
            ticker.close()
    r.release()
    ctx.release()
    rows = []
    for n in sizes:
        ms = {key: 1000.0 * np.asarray(v) for key, v in rec[n].items()}
        names = list(levels[n][0]) if levels[n] else []  # the renderer's order, finest first
        rows.append(
            {
                "terrain": short_name(terrain),
                "renderer": "surfwalk crowd",
                "walkers": n,
                "frames": frames,
                "frame_median_ms": float(np.median(ms["frame"])),
                "frame_p90_ms": float(np.percentile(ms["frame"], 90)),
                "fps_at_median": float(1000.0 / np.median(ms["frame"])),
                "tick_median_ms": float(np.median(ms["tick"])),
                "pass_median_ms": float(np.median(ms["pass"])),
                "write_median_ms": float(np.median(ms["write"])),
                "upload_median_ms": float(np.median(ms["pass"] + ms["write"])),
                "exposed_median_ms": float(np.median(ms["exposed"])),
                "tick_upload_share": float(
                    np.median((ms["tick"] + ms["pass"] + ms["write"]) / ms["frame"])
                ),
                "exposed_share": float(np.median(ms["exposed"] / ms["frame"])),
                "levels_median": {
                    name: int(np.median([d.get(name, 0) for d in levels[n]])) for name in names
                },
                **info,
            }
        )
    return rows


def child_window(terrain: str, walkers: int, size: str) -> dict[str, Any]:
    """One ``surfwalk view`` run in a real window on Xvfb: its frame intervals from --record."""
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        record = Path(tmp) / "record.jsonl"
        cmd = ["xvfb-run", "-a", "-s", f"-screen 0 {size}x24", sys.executable, "-m", "surfwalk"]
        cmd += ["view", "--terrain", terrain, "--crowd", str(walkers), "--no-vsync"]
        cmd += ["--size", size, "--record", str(record), "--script", WINDOW_SCRIPT]
        cmd += ["--exit-after-script"]
        env = {**os.environ, "PYTHONPATH": str(REPO / "src")}
        subprocess.run(
            cmd, env=env, capture_output=True, check=True, timeout=WINDOW_TIMEOUT_S, cwd=tmp
        )
        lines = record.read_text(encoding="utf-8").splitlines()
    t = np.array([json.loads(line)["t"] for line in lines])
    skip = min(WINDOW_SKIP_FRAMES, len(t) // 4)
    dt = 1000.0 * np.diff(t[skip:])
    return {
        "terrain": terrain,
        "renderer": "surfwalk view (Xvfb window)",
        "walkers": walkers,
        "frames": len(dt),
        "frame_median_ms": float(np.median(dt)),
        "frame_p90_ms": float(np.percentile(dt, 90)),
        "fps_at_median": float(1000.0 / np.median(dt)),
    }


def _faults() -> int:
    """Minor page faults of this process so far (a heap given back and taken again faults)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_minflt


def child_panda(terrain: str, frames: int, size: tuple[int, int]) -> list[dict[str, Any]]:
    from panda3d.core import (
        AmbientLight,
        DirectionalLight,
        Geom,
        GeomEnums,
        GeomNode,
        GeomTriangles,
        GeomVertexData,
        GeomVertexFormat,
        GraphicsOutput,
        LMatrix4f,
        PerspectiveLens,
        Texture,
        loadPrcFileData,
    )

    from surfwalk.viewer.renderer import FAR_DIAGONALS, FAR_MIN_M, FOV_Y_RAD, NEAR_M

    loadPrcFileData(
        "",
        f"window-type offscreen\nload-display p3headlessgl\naudio-library-name null\n"
        f"sync-video false\nwin-size {size[0]} {size[1]}\nframebuffer-multisample 0\n"
        "show-frame-rate-meter false\n",
    )
    from direct.showbase.ShowBase import ShowBase

    surface = load(terrain)
    views, _models, _radius = camera_path(surface, frames)
    base = ShowBase()
    v = np.asarray(surface.vertices, dtype=np.float64)
    centre = 0.5 * (v.min(axis=0) + v.max(axis=0))
    inter = np.concatenate([v - centre, surface.vertex_normals], axis=1).astype(np.float32)
    vdata = GeomVertexData("terrain", GeomVertexFormat.get_v3n3(), Geom.UH_static)
    vdata.unclean_set_num_rows(len(inter))
    memoryview(vdata.modify_array(0)).cast("B")[:] = inter.tobytes()
    prim = GeomTriangles(Geom.UH_static)
    prim.set_index_type(GeomEnums.NT_uint32)
    faces = np.asarray(surface.faces, dtype=np.uint32).reshape(-1)
    idx = prim.modify_vertices()
    idx.unclean_set_num_rows(len(faces))
    memoryview(idx).cast("B")[:] = faces.tobytes()
    geom = Geom(vdata)
    geom.add_primitive(prim)
    node = GeomNode("terrain")
    node.add_geom(geom)
    np_terrain = base.render.attach_new_node(node)
    np_terrain.set_color(0.4, 0.58, 0.24, 1.0)
    np_terrain.set_two_sided(True)
    sun = DirectionalLight("sun")
    sun_np = base.render.attach_new_node(sun)
    sun_np.set_hpr(135, -50, 0)
    amb = AmbientLight("ambient")
    amb.set_color((0.4, 0.4, 0.45, 1.0))
    base.render.set_light(sun_np)
    base.render.set_light(base.render.attach_new_node(amb))
    base.set_background_color(0.62, 0.76, 0.90, 1.0)
    base.disable_mouse()
    lens = PerspectiveLens()
    aspect = size[0] / size[1]
    vfov = math.degrees(FOV_Y_RAD)
    hfov = math.degrees(2.0 * math.atan(math.tan(FOV_Y_RAD / 2.0) * aspect))
    lens.set_fov(hfov, vfov)
    diagonal = float(np.linalg.norm(v.max(axis=0) - v.min(axis=0)))
    lens.set_near_far(NEAR_M, max(FAR_MIN_M, FAR_DIAGONALS * diagonal))
    base.cam.node().set_lens(lens)
    tex = Texture()
    base.win.add_render_texture(tex, GraphicsOutput.RTM_copy_ram)
    # Panda's camera looks along its +y with +z up; an OpenGL view looks along -z with +y up.
    gl_from_panda = np.array(
        [[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, -1.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]]
    )
    local_from_world = np.eye(4)
    local_from_world[:3, 3] = -centre
    times: list[float] = []
    cpu: list[float] = []
    faults: list[int] = []
    for i in range(-WARMUP_FRAMES, frames):
        k = max(i, 0)
        world_from_cam = local_from_world @ np.linalg.inv(views[k]) @ gl_from_panda
        f0, c0, t0 = _faults(), time.process_time(), time.perf_counter()
        # Panda multiplies row vectors: its matrix is the transpose of ours.
        base.cam.set_mat(LMatrix4f(*world_from_cam.T.reshape(-1).tolist()))
        base.graphics_engine.render_frame()
        frame = bytes(tex.get_ram_image_as("RGB"))
        dt, dc, df = time.perf_counter() - t0, time.process_time() - c0, _faults() - f0
        if i >= 0:
            times.append(dt)
            cpu.append(dc)
            faults.append(df)
    # Panda's RAM image is bottom row first.
    dump(
        np.frombuffer(frame, np.uint8).reshape(size[1], size[0], 3)[::-1],
        f"{short_name(terrain)}_panda3d",
    )
    info = {"gl_renderer": base.win.gsg.get_driver_renderer()}
    import panda3d

    info["panda3d"] = getattr(panda3d, "__version__", "")
    base.destroy()
    n = len(surface.faces)
    return [_row(terrain, surface, "panda3d", times, cpu, faults, [n] * len(times), info)]


def _row(
    terrain: str,
    surface: Any,
    renderer: str,
    times: list[float],
    cpu: list[float],
    faults: list[int],
    tris: list[int],
    info: dict[str, Any],
) -> dict[str, Any]:
    t = np.asarray(times) * 1000.0
    return {
        "terrain": short_name(terrain),
        "triangles": len(surface.faces),
        "renderer": renderer,
        "tunable": bool(os.environ.get("GLIBC_TUNABLES")),
        "frames": len(times),
        "median_ms": float(np.median(t)),
        "p90_ms": float(np.percentile(t, 90)),
        "fps_at_median": float(1000.0 / np.median(t)),
        "cpu_ms_median": float(1000.0 * np.median(cpu)),
        "minor_faults_per_frame": float(np.mean(faults)),
        "drawn_triangles_median": int(np.median(tris)),
        **info,
    }


# ------------------------------------------------------------------------- parent


def run_child(
    kind: str, terrain: str, frames: int, size: str, tunable: bool, crowds: str = ""
) -> list[Any]:
    env = dict(os.environ)
    env.pop("GLIBC_TUNABLES", None)
    if tunable:
        env["GLIBC_TUNABLES"] = TUNABLE
    cmd = [sys.executable, __file__, "--child", kind, "--terrain", terrain]
    cmd += ["--frames", str(frames), "--size", size, "--crowds", crowds]
    done = subprocess.run(cmd, env=env, capture_output=True, text=True, check=False)
    if done.returncode != 0:
        tail = (done.stderr.strip().splitlines() or ["no output"])[-1]
        print(f"  {kind} on {short_name(terrain)} failed: {tail}", file=sys.stderr)
        return []
    rows: list[Any] = json.loads(done.stdout.strip().splitlines()[-1])
    return rows


def best_runs(runs: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Per (terrain, renderer, tunable), the run with the lowest median, in first-seen order,
    with every run's median kept in ``round_medians_ms``."""
    best: dict[tuple[str, str, bool], dict[str, Any]] = {}
    medians: dict[tuple[str, str, bool], list[float]] = {}
    for r in runs:
        key = (r["terrain"], r["renderer"], r["tunable"])
        medians.setdefault(key, []).append(r["median_ms"])
        if key not in best or r["median_ms"] < best[key]["median_ms"]:
            best[key] = r
    return [{**r, "round_medians_ms": medians[k]} for k, r in best.items()]


def machine() -> dict[str, Any]:
    cpu = ""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    import moderngl

    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "platform": platform.platform(),
        "python": platform.python_version(),
        "moderngl": moderngl.__version__,
        "load_average_start": os.getloadavg(),
    }


def parse_sizes(text: str) -> list[int]:
    """'0,2000,20000' -> [0, 2000, 20000] (crowd sizes, walkers)."""
    try:
        sizes = [int(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise SystemExit(f"--crowds: comma-separated whole numbers, got {text!r}") from None
    if any(n < 0 for n in sizes):
        raise SystemExit(f"--crowds: sizes must be >= 0, got {text!r}")
    return sizes


def median_of_rounds(runs: list[dict[str, Any]], ratio_keys: tuple[str, ...]) -> list[Any]:
    """Per crowd size, the median over rounds of each number, and of each run's ratio to the run's
    own row without a crowd (``frame_ratio``; a window run's peer is the crowd-0 run of the same
    round)."""
    by_round: dict[int, dict[int, dict[str, Any]]] = {}
    for r in runs:
        by_round.setdefault(r["round"], {})[r["walkers"]] = r
    for rows in by_round.values():
        base = rows.get(0)
        for r in rows.values():
            r["frame_ratio"] = (
                None if base is None else r["frame_median_ms"] / base["frame_median_ms"]
            )
    out = []
    for n in sorted({r["walkers"] for r in runs}):
        mine = [r for r in runs if r["walkers"] == n]
        row = dict(mine[0])
        for key in (*ratio_keys, "frame_ratio"):
            vals = [r[key] for r in mine if r.get(key) is not None]
            row[key] = float(np.median(vals)) if vals else None
        row["round_frame_median_ms"] = [r["frame_median_ms"] for r in mine]
        row["round_frame_ratio"] = [r["frame_ratio"] for r in mine]
        out.append(row)
    return out


def print_crowd_table(title: str, rows: list[dict[str, Any]], offscreen: bool) -> None:
    print(f"\n{title}")
    header = f"{'walkers':>8}{'frame ms':>10}{'p90 ms':>8}{'fps':>7}{'ratio':>7}"
    if offscreen:
        header += f"{'tick ms':>9}{'upload ms':>11}{'tick+up':>9}{'waited ms':>11}{'waited':>8}"
        header += "  drawn per level"
    print(header)
    print("-" * max(len(header), 60))
    for r in rows:
        ratio = "-" if r["frame_ratio"] is None else f"{r['frame_ratio']:.2f}"
        line = (
            f"{r['walkers']:>8}{r['frame_median_ms']:>10.2f}{r['frame_p90_ms']:>8.2f}"
            f"{r['fps_at_median']:>7.1f}{ratio:>7}"
        )
        if offscreen:
            lv = ", ".join(f"{k} {v}" for k, v in r.get("levels_median", {}).items())
            line += (
                f"{r['tick_median_ms']:>9.2f}{r['upload_median_ms']:>11.2f}"
                f"{100 * r['tick_upload_share']:>8.0f}%{r['exposed_median_ms']:>11.2f}"
                f"{100 * r['exposed_share']:>7.0f}%  {lv}"
            )
        print(line)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=DEFAULT_FRAMES)
    ap.add_argument("--size", default=f"{DEFAULT_SIZE[0]}x{DEFAULT_SIZE[1]}")
    ap.add_argument("--rounds", type=int, default=DEFAULT_ROUNDS)
    ap.add_argument("--no-panda", action="store_true", help="skip the Panda3D rows")
    ap.add_argument("--terrains", default=None, help="comma-separated (default: all)")
    ap.add_argument(
        "--parts", default=",".join(PARTS), help=f"comma-separated of {', '.join(PARTS)}"
    )
    ap.add_argument(
        "--crowds",
        default=",".join(str(n) for n in DEFAULT_CROWDS),
        help="crowd sizes of the crowd and window rows (walkers, comma-separated)",
    )
    ap.add_argument("--out", default=str(RESULTS))
    ap.add_argument("--child", default=None, help=argparse.SUPPRESS)
    ap.add_argument("--terrain", default=None, help=argparse.SUPPRESS)
    args = ap.parse_args()
    w, h = (int(s) for s in args.size.lower().split("x"))
    sizes = parse_sizes(args.crowds)

    if args.child:
        if args.child == "crowd":
            print(json.dumps(child_crowd(args.terrain, args.frames, (w, h), sizes)))
            return
        fn = child_surfwalk if args.child == "surfwalk" else child_panda
        print(json.dumps(fn(args.terrain, args.frames, (w, h))))
        return

    parts = [p.strip() for p in args.parts.split(",") if p.strip()]
    unknown = sorted(set(parts) - set(PARTS))
    if unknown:
        raise SystemExit(f"--parts: unknown {', '.join(unknown)}; choose from {', '.join(PARTS)}")
    info = machine()
    out = Path(args.out)
    # The parts not run this time keep their earlier results in the file.
    payload: dict[str, Any] = {}
    if out.exists():
        try:
            payload = json.loads(out.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            payload = {}
    payload.update({"size": [w, h], "frames": args.frames, "path_script": PATH_SCRIPT})
    payload[f"machine_{'_'.join(parts)}"] = info
    if "terrain" in parts:
        payload.update(terrain_part(args, w, h, info))
    if "crowd" in parts:
        runs = []
        for round_ in range(args.rounds):
            print(f"running crowd rows on {CROWD_TERRAIN}, round {round_ + 1} ...", flush=True)
            for row in run_child(
                "crowd", CROWD_TERRAIN, args.frames, args.size, False, args.crowds
            ):
                runs.append({**row, "round": round_})
        rows = median_of_rounds(
            runs,
            (
                "frame_median_ms",
                "frame_p90_ms",
                "fps_at_median",
                "tick_median_ms",
                "pass_median_ms",
                "write_median_ms",
                "upload_median_ms",
                "exposed_median_ms",
                "tick_upload_share",
                "exposed_share",
            ),
        )
        payload["crowd_rows"], payload["crowd_runs"] = rows, runs
        print_crowd_table(
            f"crowd on {CROWD_TERRAIN}, offscreen {w}x{h}, {args.frames} frames per size "
            f"interleaved, median of {args.rounds} rounds; ratio: frame / frame without a crowd, "
            f"same run; load {os.getloadavg()[0]:.1f}",
            rows,
            offscreen=True,
        )
    if "window" in parts:
        runs = []
        for round_ in range(args.rounds):
            for n in sizes:
                print(f"running the window with --crowd {n}, round {round_ + 1} ...", flush=True)
                try:
                    runs.append({**child_window(CROWD_TERRAIN, n, args.size), "round": round_})
                except (subprocess.SubprocessError, OSError) as exc:
                    print(f"  window --crowd {n} failed: {exc}", file=sys.stderr)
        rows = median_of_rounds(runs, ("frame_median_ms", "frame_p90_ms", "fps_at_median"))
        payload["window_rows"], payload["window_runs"] = rows, runs
        print_crowd_table(
            f"crowd on {CROWD_TERRAIN} in the real window (Xvfb, --no-vsync, {args.size}), frame "
            f"= interval between --record lines, median of {args.rounds} rounds; "
            f"load {os.getloadavg()[0]:.1f}",
            rows,
            offscreen=False,
        )
    info["load_average_end"] = os.getloadavg()
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(payload, indent=2) + "\n")
    print(f"\nwrote {out}")


def terrain_part(args: argparse.Namespace, w: int, h: int, info: dict[str, Any]) -> dict[str, Any]:
    """The terrain rows (surfwalk's three configurations and Panda3D): run, print, return."""
    kinds = ["surfwalk"]
    if not args.no_panda:
        try:
            import panda3d  # noqa: F401

            kinds.append("panda3d")
        except ImportError:
            print("panda3d is not installed: no Panda3D rows (pip install panda3d)")
    names = args.terrains.split(",") if args.terrains else terrains()
    runs: list[dict[str, Any]] = []
    for terrain in names:
        for round_ in range(args.rounds):
            for tunable in (False, True):
                for kind in kinds:
                    label = f"{kind} on {short_name(terrain)}, tunable {'on' if tunable else 'off'}"
                    print(f"running {label}, round {round_ + 1} ...", flush=True)
                    runs += run_child(kind, terrain, args.frames, args.size, tunable)
    rows = best_runs(runs)
    load_end = os.getloadavg()
    header = (
        f"{'terrain':<18}{'triangles':>10}  {'renderer':<20}{'trim tunable':<13}"
        f"{'median ms':>10}{'p90 ms':>8}{'fps':>7}{'cpu ms':>8}{'faults':>8}{'drawn tris':>11}"
    )
    print(
        f"\n{w}x{h}, {args.frames} frames per case, render + read back, best of {args.rounds} "
        f"rounds; {info['cpu']}, {info['cores']} cores, load average "
        f"{info['load_average_start'][0]:.1f} at start, {load_end[0]:.1f} at end"
    )
    print("cpu ms: all threads' CPU time per frame; faults: minor page faults per frame")
    print(header)
    print("-" * len(header))
    for r in rows:
        print(
            f"{r['terrain']:<18}{r['triangles']:>10}  {r['renderer']:<20}"
            f"{'on' if r['tunable'] else 'off':<13}{r['median_ms']:>10.2f}{r['p90_ms']:>8.2f}"
            f"{r['fps_at_median']:>7.1f}{r['cpu_ms_median']:>8.2f}"
            f"{r['minor_faults_per_frame']:>8.0f}{r['drawn_triangles_median']:>11}"
        )
    return {"tunable": TUNABLE, "rows": rows, "runs": runs}


if __name__ == "__main__":
    main()
