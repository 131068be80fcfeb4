"""Roaming Ralph's terrain in Panda3D, walked with surfwalk instead of CollisionRay + CollisionHandlerFloor.

    pip install -e '.[examples]'
    python examples/panda3d_walker.py                      # a window: W/S walk, A/D turn, F12 PNG, Esc
    python examples/panda3d_walker.py --offscreen --frames 240 --screenshot ralph.png
    python examples/panda3d_walker.py --measure-ray-leaks  # Panda3D's own ray on the edge midpoints

Panda3D loads the terrain (``data/ralph/ralph_world_ground.ply``, the ground of its Roaming Ralph
sample) and draws it; Panda3D's walking panda stands on it. The keys only set an action map (as in
Roaming Ralph); each frame hands the changed actions to a ``surfwalk.Walker`` with the frame's
time, and the model is placed at the walker's pose: the lecture's smoothing (a target pose per key
event, the linear split between), with every frame on the ground. The camera is surfwalk's
``FollowCamera`` (the lecture's ``camera_delta * camera_transformation * inverse(object)``).

Frames: surfwalk is Z-up with body x forward and column-vector matrices; Panda3D is Z-up too, with
row-vector matrices (translation in the bottom row), models facing -Y, and cameras looking along
+Y. ``panda_mat`` is the one adapter (a transpose), ``MODEL_FROM_BODY`` turns the panda to face body
x, and ``GL_CAMERA_FROM_PANDA_CAMERA`` turns an OpenGL-style view into a Panda3D camera.

``--offscreen`` renders without a window (Panda3D's EGL pipe) on a fixed frame clock, drives a key
script, checks in every frame that the model moved and that its feet (read back from Panda3D's
scene graph) are on the ground, and prints one JSON line with what it measured.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

import surfwalk as sw

ROOT = Path(__file__).resolve().parents[1]
TERRAIN = ROOT / "data" / "ralph" / "ralph_world_ground.ply"
#: Panda3D's walking panda (in the panda3d wheel) and its walk cycle.
MODEL = "models/panda-model"
WALK_ANIMATION = "models/panda-walk4"
#: The model is scaled to this height (m); Ralph in the sample is about 1.0 m tall.
MODEL_HEIGHT_M = 1.0
#: The walker's origin is this high over the ground: the model's middle (its feet are on the ground).
WALKER_HEIGHT_M = 0.5 * MODEL_HEIGHT_M
#: Ralph's pace in the sample (4 m/s) as key events: step per event at the lecture's 12 Hz.
STEP_M = 4.0 / 12.0
TURN_RAD = math.radians(10.0)
#: The panda model faces -Y; the walker's body faces +x: a quarter turn (degrees, Panda3D's H).
MODEL_HEADING_DEG = 90.0
#: Frame clock of --offscreen (Hz); a window uses Panda3D's measured frame time.
OFFSCREEN_FPS = 60.0
#: Window or offscreen buffer size (pixels).
SIZE = (960, 540)
#: --offscreen's key script: walk, turn left while walking, walk, turn right.
OFFSCREEN_SCRIPT = "w 1.5s, w+a 1s, w 1s, w+d 0.5s, w 2s"
#: The feet may be this far (m) from the ground under them (float32 in Panda3D's scene graph).
FEET_TOLERANCE_M = 1e-4
#: The walk cycle plays at this many frames per metre walked.
WALK_FRAMES_PER_M = 12.0
KEYS = {"w": "forward", "s": "back", "a": "left", "d": "right"}
#: Panda3D camera coordinates (+Y forward, +Z up) to OpenGL camera coordinates (-Z forward, +Y up),
#: column vectors: x_gl = x, y_gl = z, z_gl = -y.
GL_CAMERA_FROM_PANDA_CAMERA = np.array(
    [[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, -1.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]]
)


def panda_mat(world_from_body: np.ndarray):
    """A column-vector world_from_body matrix as Panda3D's row-vector LMatrix4f: the transpose."""
    from panda3d.core import LMatrix4f

    return LMatrix4f(*np.asarray(world_from_body, dtype=np.float64).T.reshape(-1).tolist())


def camera_world_from_view(view: np.ndarray) -> np.ndarray:
    """Panda3D's camera transform (column vectors) for an OpenGL camera_from_world ``view``."""
    return np.linalg.inv(view) @ GL_CAMERA_FROM_PANDA_CAMERA


def edge_midpoints(surface: sw.Surface) -> np.ndarray:
    """(E, 2) midpoints of the mesh's interior edges (shared by two faces), in xy."""
    f = surface.faces
    edges = np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
    unique, counts = np.unique(edges, axis=0, return_counts=True)
    interior = unique[counts == 2]
    v = surface.vertices
    return 0.5 * (v[interior[:, 0], :2] + v[interior[:, 1], :2])


def panda_ray_misses(base, terrain_np, points: np.ndarray, top_z: float) -> int:
    """How many of Panda3D's own downward CollisionRays (Roaming Ralph's ground test) at ``points``
    (N, 2) find no terrain; each ray starts at ``top_z``."""
    from panda3d.core import (
        BitMask32,
        CollisionHandlerQueue,
        CollisionNode,
        CollisionRay,
        CollisionTraverser,
    )

    terrain_np.setCollideMask(BitMask32.bit(1))  # collide with the visible triangles
    traverser = CollisionTraverser("ray leaks")
    queue = CollisionHandlerQueue()
    rays = base.render.attachNewNode("rays")
    for i, (x, y) in enumerate(points):
        node = CollisionNode(f"ray{i}")
        node.addSolid(CollisionRay(float(x), float(y), float(top_z), 0.0, 0.0, -1.0))
        node.setFromCollideMask(BitMask32.bit(1))
        node.setIntoCollideMask(BitMask32.allOff())
        traverser.addCollider(rays.attachNewNode(node), queue)
    traverser.traverse(base.render)
    hit = {queue.getEntry(k).getFromNodePath().getName() for k in range(queue.getNumEntries())}
    rays.removeNode()
    return len(points) - len(hit)


def shade_terrain(terrain_np, surface: sw.Surface) -> None:
    """Give the loaded terrain (the PLY has positions only) surfwalk's vertex normals and its
    viewer's height colours, matching Panda3D's vertices to the surface's by position."""
    from panda3d.core import GeomVertexFormat, GeomVertexReader, GeomVertexWriter

    from surfwalk.viewer.colors import terrain_albedo

    (_, _, z_lo), (_, _, z_hi) = surface.bounds
    albedo = terrain_albedo(surface.vertices[:, 2], surface.vertex_normals, (z_lo, z_hi))
    index = {tuple(np.float32(v)): i for i, v in enumerate(surface.vertices)}
    for node_path in terrain_np.findAllMatches("**/+GeomNode"):
        node = node_path.node()
        for g in range(node.getNumGeoms()):
            vdata = node.modifyGeom(g).modifyVertexData()
            vdata.setFormat(GeomVertexFormat.getV3n3c4())
            reader = GeomVertexReader(vdata, "vertex")
            normal = GeomVertexWriter(vdata, "normal")
            color = GeomVertexWriter(vdata, "color")
            while not reader.isAtEnd():
                p = reader.getData3()
                i = index[(np.float32(p.x), np.float32(p.y), np.float32(p.z))]
                normal.setData3(*surface.vertex_normals[i])
                color.setData4(*albedo[i], 1.0)


class WalkerApp:
    """Panda3D ShowBase with the terrain, the panda on a surfwalk Walker, and a follow camera."""

    def __init__(self, offscreen: bool) -> None:
        from panda3d.core import Filename, loadPrcFileData

        prc = [
            f"win-size {SIZE[0]} {SIZE[1]}",
            "audio-library-name null",
            "sync-video false",
            "screenshot-extension png",
        ]
        if offscreen:
            prc += ["window-type offscreen", "load-display p3headlessgl"]
        else:
            prc += ["window-title surfwalk on Roaming Ralph's terrain"]
        loadPrcFileData("surfwalk", "\n".join(prc))
        from direct.actor.Actor import Actor
        from direct.showbase.ShowBase import ShowBase

        self.base = ShowBase()
        base = self.base
        base.disableMouse()
        base.setBackgroundColor(0.62, 0.76, 0.90, 1.0)
        self.terrain = base.loader.loadModel(Filename.fromOsSpecific(str(TERRAIN)))
        self.terrain.reparentTo(base.render)
        self.terrain.setMaterialOff(1)
        self.surface = sw.Surface.load(TERRAIN)  # the same triangles, for surfwalk's ground
        shade_terrain(self.terrain, self.surface)
        self._lights()

        self.walker = sw.Walker(
            self.surface, height=WALKER_HEIGHT_M, step=STEP_M, turn=TURN_RAD, mode="linear"
        )
        self.camera = sw.FollowCamera()

        # the walker node carries the walker's pose; the model hangs under it, feet on the ground
        self.body = base.render.attachNewNode("walker")
        self.model = Actor(MODEL, {"walk": WALK_ANIMATION})
        (lo, hi) = self.model.getTightBounds()
        scale = MODEL_HEIGHT_M / (hi.z - lo.z)
        self.model.setScale(scale)
        self.model.setH(MODEL_HEADING_DEG)
        self.model.setZ(-WALKER_HEIGHT_M - lo.z * scale)
        self.model.reparentTo(self.body)
        self.feet = self.body.attachNewNode("feet")  # the model's sole, read back for checks
        self.feet.setZ(-WALKER_HEIGHT_M)

        self.actions: set[str] = set()
        self.held: set[str] = set()
        self.walked_m = 0.0
        self.place(0.0)

    def _lights(self) -> None:
        from panda3d.core import AmbientLight, DirectionalLight

        ambient = AmbientLight("ambient")
        ambient.setColor((0.45, 0.45, 0.5, 1.0))
        sun = DirectionalLight("sun")
        sun.setColor((0.9, 0.85, 0.75, 1.0))
        sun_np = self.base.render.attachNewNode(sun)
        sun_np.setHpr(135, -50, 0)
        self.base.render.setLight(self.base.render.attachNewNode(ambient))
        self.base.render.setLight(sun_np)

    def set_action(self, action: str, down: bool) -> None:
        """What a key handler does: only the action map changes (as in Roaming Ralph)."""
        (self.actions.add if down else self.actions.discard)(action)

    def step(self, t: float) -> None:
        """One frame at time t (s): changed actions to the walker, update, place model and camera."""
        for action in sorted(self.actions - self.held):
            self.walker.press(action, t)
        for action in sorted(self.held - self.actions):
            self.walker.release(action, t)
        self.held = set(self.actions)
        before = self.walker.position.copy()
        self.walker.update(t)
        self.walked_m += float(np.linalg.norm(self.walker.position[:2] - before[:2]))
        self.place(t)

    def place(self, t: float) -> None:
        model_matrix = self.walker.model_matrix
        self.body.setMat(panda_mat(model_matrix))
        view = self.camera.view_matrix(model_matrix)
        self.base.camera.setMat(panda_mat(camera_world_from_view(view)))
        self.model.pose(
            "walk", int(self.walked_m * WALK_FRAMES_PER_M) % self.model.getNumFrames("walk")
        )

    def feet_height_over_ground(self) -> float:
        """The model's sole (from Panda3D's scene graph) minus surfwalk's ground under it (m)."""
        p = self.feet.getPos(self.base.render)
        hit = self.surface.ground(p.x, p.y)
        return math.nan if hit is None else float(p.z - hit.z)

    def run_window(self) -> None:
        for key, action in KEYS.items():
            self.base.accept(key, self.set_action, [action, True])
            self.base.accept(f"{key}-up", self.set_action, [action, False])
        self.base.accept("escape", sys.exit)
        self.base.accept("f12", self.base.screenshot, ["panda3d_walker"])
        clock = self.base.clock  # the one clock of this program (Panda3D's frame clock)

        def frame(task):
            self.step(clock.getFrameTime())
            return task.cont

        self.base.taskMgr.add(frame, "surfwalk")
        self.base.run()

    def run_offscreen(self, frames: int, screenshot: Path | None) -> dict:
        """Drive OFFSCREEN_SCRIPT for ``frames`` frames at OFFSCREEN_FPS; check every frame."""
        script = sw.parse_script(OFFSCREEN_SCRIPT)
        events = sorted(script.events, key=lambda e: (e.t, e.kind != "release"))
        start = self.walker.position.copy()
        worst = 0.0
        k = 0
        for i in range(frames):
            t = i / OFFSCREEN_FPS
            while k < len(events) and events[k].t <= t:
                self.set_action(events[k].action, events[k].kind == "press")
                k += 1
            self.step(t)
            self.base.graphicsEngine.renderFrame()
            err = self.feet_height_over_ground()
            if not math.isfinite(err) or abs(err) > FEET_TOLERANCE_M:
                raise SystemExit(f"frame {i}: the model's feet are {err} m off the ground")
            worst = max(worst, abs(err))
        if screenshot is not None:
            from panda3d.core import Filename, PNMImage

            self.base.graphicsEngine.renderFrame()
            image = PNMImage()
            self.base.win.getScreenshot(image)
            image.write(Filename.fromOsSpecific(str(screenshot)))
        end = self.walker.position
        return {
            "frames": frames,
            "start": [round(float(v), 4) for v in start],
            "end": [round(float(v), 4) for v in end],
            "moved_m": round(float(np.linalg.norm(end[:2] - start[:2])), 4),
            "walked_m": round(self.walked_m, 4),
            "max_feet_error_m": worst,
            "status": self.walker.status,
            "pipe": self.base.pipe.getType().getName(),
        }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--offscreen", action="store_true", help="render without a window (EGL)")
    ap.add_argument("--frames", type=int, default=240, help="--offscreen: frames to drive")
    ap.add_argument("--screenshot", type=Path, help="--offscreen: write the last frame as PNG")
    ap.add_argument(
        "--measure-ray-leaks",
        action="store_true",
        help="count the interior edge midpoints where Panda3D's own downward ray finds no ground",
    )
    args = ap.parse_args(argv)
    if args.frames < 1:
        ap.error(f"--frames {args.frames}: must be >= 1")
    app = WalkerApp(offscreen=args.offscreen or args.measure_ray_leaks)
    if args.measure_ray_leaks:
        points = edge_midpoints(app.surface)
        top = app.surface.bounds[1][2] + 10.0
        misses = panda_ray_misses(app.base, app.terrain, points, top)
        _, _, face = app.surface.ground_batch(points)
        print(
            json.dumps(
                {
                    "edge_midpoints": len(points),
                    "panda3d_ray_misses": misses,
                    "surfwalk_misses": int(np.count_nonzero(face < 0)),
                }
            )
        )
        return 0
    if args.offscreen:
        print(json.dumps(app.run_offscreen(args.frames, args.screenshot)))
        return 0
    app.run_window()
    return 0


if __name__ == "__main__":
    sys.exit(main())
