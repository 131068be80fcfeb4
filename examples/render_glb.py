"""Render one moment of a drive.glb with pyrender (EGL, no display), without any surfwalk code.

    python examples/render_glb.py surfwalk-drive/drive.glb --time 6 --out drive-glb.png

The file is read with pygltflib only: meshes, materials and vertex colours from its accessors,
node poses from its animation (LINEAR samplers, evaluated at ``--time``), so the picture shows
what any glTF viewer would show. The camera sits behind and above the node named ``walker``.
Needs ``pip install -e '.[examples]'`` (pyrender, pygltflib).
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

os.environ.setdefault("PYOPENGL_PLATFORM", "egl")

import numpy as np

#: numpy dtypes of glTF component types, and component counts of accessor types.
COMPONENT_DTYPES = {
    5120: np.int8,
    5121: np.uint8,
    5122: np.int16,
    5123: np.uint16,
    5125: np.uint32,
    5126: np.float32,
}
TYPE_SIZES = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}
#: The camera: this far behind the walker, to its left and above it (m), vertical field of view.
CAMERA_BACK_M = 20.0
CAMERA_LEFT_M = 14.0
CAMERA_UP_M = 22.0
CAMERA_FOV_RAD = np.radians(55.0)
#: Directional light (pyrender units) and ambient light (RGB 0..1).
SUN_INTENSITY = 2.5
AMBIENT_RGB = (0.30, 0.30, 0.30)


def read_accessor(gltf, blob: bytes, index: int) -> np.ndarray:
    """An accessor's data as a (count, size) or (count,) numpy array (tightly packed views)."""
    acc = gltf.accessors[index]
    view = gltf.bufferViews[acc.bufferView]
    dtype = np.dtype(COMPONENT_DTYPES[acc.componentType])
    size = TYPE_SIZES[acc.type]
    start = (view.byteOffset or 0) + (acc.byteOffset or 0)
    data = np.frombuffer(blob, dtype=dtype, count=acc.count * size, offset=start)
    return data.reshape(acc.count, size) if size > 1 else data


def sample(times: np.ndarray, values: np.ndarray, t: float, rotation: bool) -> np.ndarray:
    """A LINEAR sampler at time t (slerp approximated by normalized lerp for rotations)."""
    k = int(np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(times) - 1))
    if k == len(times) - 1:
        return values[k].astype(np.float64)
    a = (t - times[k]) / (times[k + 1] - times[k])
    v0, v1 = values[k].astype(np.float64), values[k + 1].astype(np.float64)
    if rotation and np.dot(v0, v1) < 0.0:
        v1 = -v1
    v = (1.0 - a) * v0 + a * v1
    return v / np.linalg.norm(v) if rotation else v


def matrix(translation: np.ndarray, rotation_xyzw: np.ndarray) -> np.ndarray:
    x, y, z, w = rotation_xyzw
    m = np.eye(4)
    m[:3, :3] = [
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ]
    m[:3, 3] = translation
    return m


def look_at(eye: np.ndarray, target: np.ndarray) -> np.ndarray:
    """A camera pose (world_from_camera, camera looking down its -z, +Y up)."""
    f = target - eye
    f /= np.linalg.norm(f)
    r = np.cross(f, [0.0, 1.0, 0.0])
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    m = np.eye(4)
    m[:3, 0], m[:3, 1], m[:3, 2], m[:3, 3] = r, u, -f, eye
    return m


def render(glb: Path, t: float, size: tuple[int, int]) -> np.ndarray:
    import pygltflib
    import pyrender

    gltf = pygltflib.GLTF2().load(str(glb))
    blob = gltf.binary_blob()
    poses = {i: np.eye(4) for i in range(len(gltf.nodes))}
    parts: dict[int, dict[str, np.ndarray]] = {}
    for anim in gltf.animations:
        for ch in anim.channels:
            s = anim.samplers[ch.sampler]
            times = read_accessor(gltf, blob, s.input)
            values = read_accessor(gltf, blob, s.output)
            parts.setdefault(ch.target.node, {})[ch.target.path] = sample(
                times, values, t, ch.target.path == "rotation"
            )
    for node, trs in parts.items():
        poses[node] = matrix(trs.get("translation", np.zeros(3)), trs.get("rotation", [0, 0, 0, 1]))

    scene = pyrender.Scene(bg_color=[0.62, 0.76, 0.90, 1.0], ambient_light=AMBIENT_RGB)
    for i, node in enumerate(gltf.nodes):
        if node.mesh is None:
            continue
        prims = []
        for p in gltf.meshes[node.mesh].primitives:
            mat = gltf.materials[p.material]
            a = p.attributes
            colors = None if a.COLOR_0 is None else read_accessor(gltf, blob, a.COLOR_0)
            prims.append(
                pyrender.Primitive(
                    positions=read_accessor(gltf, blob, a.POSITION),
                    normals=read_accessor(gltf, blob, a.NORMAL),
                    color_0=colors,
                    indices=read_accessor(gltf, blob, p.indices).reshape(-1, 3),
                    material=pyrender.MetallicRoughnessMaterial(
                        baseColorFactor=mat.pbrMetallicRoughness.baseColorFactor,
                        metallicFactor=0.0,
                        roughnessFactor=1.0,
                        alphaMode=mat.alphaMode,
                        doubleSided=bool(mat.doubleSided),
                    ),
                )
            )
        scene.add(pyrender.Mesh(prims), pose=poses[i], name=node.name)
    walker = next(i for i, n in enumerate(gltf.nodes) if n.name == "walker")
    p = poses[walker][:3, 3]
    forward = poses[walker][:3, 0].copy()  # body x is the node's local x
    forward[1] = 0.0
    forward /= max(np.linalg.norm(forward), 1e-9)
    left = np.cross([0.0, 1.0, 0.0], forward)  # body y: up (glTF +Y) cross forward
    eye = p - CAMERA_BACK_M * forward + CAMERA_LEFT_M * left + [0.0, CAMERA_UP_M, 0.0]
    width, height = size
    cam = pyrender.PerspectiveCamera(yfov=CAMERA_FOV_RAD, aspectRatio=width / height)
    scene.add(cam, pose=look_at(eye, p))
    sun = pyrender.DirectionalLight(color=[1.0, 0.95, 0.85], intensity=SUN_INTENSITY)
    scene.add(sun, pose=look_at(np.array([-1.0, 2.0, -1.0]), np.zeros(3)))
    r = pyrender.OffscreenRenderer(width, height)
    try:
        rgb, _ = r.render(scene)
    finally:
        r.delete()
    return rgb


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("glb", type=Path, help="a drive.glb written by surfwalk drive --gltf")
    ap.add_argument("--time", type=float, default=0.0, help="seconds into the animation")
    ap.add_argument("--out", type=Path, default=Path("drive-glb.png"), help="PNG to write")
    ap.add_argument("--size", default="960x540", help="WIDTHxHEIGHT pixels")
    args = ap.parse_args(argv)
    if not args.glb.is_file():
        print(f"{args.glb}: no such file", file=sys.stderr)
        return 2
    w, h = (int(v) for v in args.size.lower().split("x"))
    from PIL import Image

    Image.fromarray(render(args.glb, args.time, (w, h))).save(args.out)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
