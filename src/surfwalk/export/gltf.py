"""A drive as one binary glTF 2.0 file (``drive.glb``) that Blender, three.js or any glTF viewer opens.

The file holds the terrain (its triangles with the viewer's height colours as vertex colours),
the walker (a sphere with its heading nose) animated by one translation and one rotation channel
with one LINEAR keyframe per frame, optionally the target pose as a second, translucent animated
node, and optionally up to ``crowd_cap`` walkers of a crowd, one node each (sampled evenly when the
crowd is larger).

Axes: surfwalk's world is Z-up (x, y, z); glTF's is Y-up. Every position, normal and rotation goes
through the one adapter below, ``GLTF_FROM_WORLD`` (a -90 degree rotation about x:
(x, y, z) -> (x, z, -y)), and quaternions go from surfwalk's (w, x, y, z) to glTF's (x, y, z, w) in
``quat_to_gltf``. The meshes are built in the body frame (x forward) and go through the same
adapter, so a node's rotation is the walker's orientation conjugated by it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from surfwalk.errors import UsageError
from surfwalk.outputs import atomic_path, check_output

#: The one axis adapter: glTF (Y-up) coordinates = GLTF_FROM_WORLD @ surfwalk (Z-up) coordinates.
GLTF_FROM_WORLD = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])
#: At most this many walkers of a crowd get a node (more are sampled evenly down to it).
DEFAULT_CROWD_CAP = 100
#: Name of the file ``surfwalk drive --gltf`` writes in its output directory.
GLB_NAME = "drive.glb"
#: Colours (linear RGBA 0..1) of the walker, its heading nose, the target ghost and the crowd.
WALKER_RGBA = (0.90, 0.30, 0.15, 1.0)
NOSE_RGBA = (1.00, 0.93, 0.35, 1.0)
TARGET_RGBA = (0.85, 0.92, 1.00, 0.35)
CROWD_RGBA = (0.20, 0.45, 0.90, 1.0)
#: A crowd walker's sphere radius (m) when none is given.
DEFAULT_CROWD_RADIUS_M = 0.5
#: The animation's name (Blender shows it as the action's name).
ANIMATION_NAME = "drive"

# glTF enums (spec 3.6.2 and 3.7.2)
_FLOAT = 5126
_UNSIGNED_INT = 5125
_ARRAY_BUFFER = 34962
_ELEMENT_ARRAY_BUFFER = 34963

F32 = NDArray[np.float32]


def to_gltf_axes(v: ArrayLike) -> NDArray[np.float64]:
    """Points or directions (..., 3) in surfwalk's Z-up world, in glTF's Y-up axes."""
    a = np.asarray(v, dtype=np.float64)
    out: NDArray[np.float64] = a @ GLTF_FROM_WORLD.T
    return out


def quat_to_gltf(q: ArrayLike) -> NDArray[np.float64]:
    """Rotations (..., 4) (w, x, y, z) in the Z-up world as glTF rotations (x, y, z, w) in its
    Y-up axes: the vector part goes through ``to_gltf_axes`` (conjugation by the axis change)."""
    a = np.asarray(q, dtype=np.float64)
    out = np.empty_like(a)
    out[..., :3] = to_gltf_axes(a[..., 1:])
    out[..., 3] = a[..., 0]
    return out


@dataclass(frozen=True)
class GltfSummary:
    """What ``write_drive_glb`` wrote: the path, frames, nodes, and how much of the crowd."""

    path: Path
    frames: int
    nodes: int
    triangles: int
    crowd_total: int
    crowd_written: int


class _Builder:
    """Collects the binary chunk (4-byte aligned views) and the JSON lists of a glTF file."""

    def __init__(self) -> None:
        import pygltflib as g

        self.g = g
        self.blob = bytearray()
        self.gltf = g.GLTF2(asset=g.Asset(generator="surfwalk", version="2.0"))

    def view(self, data: NDArray[Any], target: int | None = None) -> int:
        raw = np.ascontiguousarray(data).tobytes()
        self.blob.extend(b"\0" * (-len(self.blob) % 4))
        self.gltf.bufferViews.append(
            self.g.BufferView(
                buffer=0, byteOffset=len(self.blob), byteLength=len(raw), target=target
            )
        )
        self.blob.extend(raw)
        return len(self.gltf.bufferViews) - 1

    def accessor(
        self, data: NDArray[Any], kind: str, target: int | None = None, bounds: bool = False
    ) -> int:
        """An accessor over a new view of ``data`` (float32 or uint32); ``bounds``: with min/max."""
        ctype = _UNSIGNED_INT if data.dtype == np.uint32 else _FLOAT
        flat = data.reshape(len(data), -1)
        acc = self.g.Accessor(
            bufferView=self.view(data, target),
            componentType=ctype,
            count=len(data),
            type=kind,
        )
        if bounds:
            cast = int if ctype == _UNSIGNED_INT else float
            acc.min = [cast(v) for v in flat.min(axis=0)]
            acc.max = [cast(v) for v in flat.max(axis=0)]
        self.gltf.accessors.append(acc)
        return len(self.gltf.accessors) - 1

    def material(self, name: str, rgba: tuple[float, float, float, float], **kw: Any) -> int:
        g = self.g
        pbr = g.PbrMetallicRoughness(
            baseColorFactor=list(rgba), metallicFactor=0.0, roughnessFactor=1.0
        )
        blend = {"alphaMode": "BLEND"} if rgba[3] < 1.0 else {}
        self.gltf.materials.append(g.Material(name=name, pbrMetallicRoughness=pbr, **blend, **kw))
        return len(self.gltf.materials) - 1

    def primitive(
        self,
        positions: F32,
        normals: F32,
        indices: NDArray[np.uint32],
        material: int,
        colors: F32 | None = None,
    ) -> Any:
        g = self.g
        attrs = g.Attributes(
            POSITION=self.accessor(positions, "VEC3", _ARRAY_BUFFER, bounds=True),
            NORMAL=self.accessor(normals, "VEC3", _ARRAY_BUFFER),
        )
        if colors is not None:
            attrs.COLOR_0 = self.accessor(colors, "VEC3", _ARRAY_BUFFER)
        return g.Primitive(
            attributes=attrs,
            indices=self.accessor(
                indices.reshape(-1), "SCALAR", _ELEMENT_ARRAY_BUFFER, bounds=True
            ),
            material=material,
        )

    def mesh(self, name: str, primitives: list[Any]) -> int:
        self.gltf.meshes.append(self.g.Mesh(name=name, primitives=primitives))
        return len(self.gltf.meshes) - 1

    def node(self, name: str, mesh: int, **trs: Any) -> int:
        self.gltf.nodes.append(self.g.Node(name=name, mesh=mesh, **trs))
        return len(self.gltf.nodes) - 1

    def finish(self) -> bytes:
        g = self.g
        self.blob.extend(b"\0" * (-len(self.blob) % 4))
        self.gltf.buffers.append(g.Buffer(byteLength=len(self.blob)))
        self.gltf.set_binary_blob(bytes(self.blob))
        return b"".join(self.gltf.save_to_bytes())


def _f32(a: ArrayLike) -> F32:
    return np.ascontiguousarray(np.asarray(a, dtype=np.float64), dtype=np.float32)


def _check_track(name: str, a: ArrayLike, frames: int, width: int) -> NDArray[np.float64]:
    arr = np.asarray(a, dtype=np.float64)
    if arr.shape != (frames, width):
        raise UsageError(f"{name}: expected shape ({frames}, {width}), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise UsageError(f"{name}: holds NaN or infinite values")
    return arr


def _check_times(name: str, t: ArrayLike) -> NDArray[np.float32]:
    arr = np.asarray(t, dtype=np.float64)
    if arr.ndim != 1 or len(arr) == 0 or not np.all(np.isfinite(arr)) or arr[0] < 0.0:
        raise UsageError(f"{name}: must be a non-empty 1-D array of finite times >= 0 s")
    t32 = arr.astype(np.float32)
    if np.any(np.diff(t32) <= 0.0):
        raise UsageError(f"{name}: times must increase strictly (also as float32, glTF's type)")
    return t32


def _unit_quats(name: str, q: NDArray[np.float64]) -> F32:
    """glTF rotations (x, y, z, w) float32, each normalized again after the cast."""
    norm = np.linalg.norm(q, axis=-1, keepdims=True)
    if np.any(norm < 0.5):
        raise UsageError(f"{name}: not unit quaternions (w, x, y, z)")
    out = quat_to_gltf(q / norm).astype(np.float32)
    out /= np.linalg.norm(out, axis=-1, keepdims=True)
    return out


def _terrain_primitive(b: _Builder, surface: Any) -> Any:
    from surfwalk.viewer.colors import terrain_albedo

    v = np.asarray(surface.vertices, dtype=np.float64)
    n = np.asarray(surface.vertex_normals, dtype=np.float64)
    (_, _, z_lo), (_, _, z_hi) = surface.bounds
    colors = terrain_albedo(v[:, 2], n, (z_lo, z_hi))
    material = b.material("terrain", (1.0, 1.0, 1.0, 1.0), doubleSided=True)
    faces = np.asarray(surface.faces, dtype=np.uint32)
    return b.primitive(_f32(to_gltf_axes(v)), _f32(to_gltf_axes(n)), faces, material, _f32(colors))


def _sphere_mesh(
    b: _Builder, name: str, radius: float, rgba: tuple[float, float, float, float], nose: bool
) -> int:
    """A sphere of ``radius`` (m) in the body frame, with the heading nose along body x."""
    from surfwalk.viewer import meshes

    tris = meshes.walker_mesh()  # unindexed rows (position, normal, mark)
    prims = []
    parts = [(tris[:, 6] == 0.0, rgba)]
    if nose:
        parts.append((tris[:, 6] == 1.0, NOSE_RGBA))
    for k, (rows, colour) in enumerate(parts):
        part = tris[rows]
        pos = _f32(to_gltf_axes(part[:, :3] * radius))
        nrm = _f32(to_gltf_axes(part[:, 3:6]))
        mat = b.material(f"{name}_{k}", colour)
        prims.append(b.primitive(pos, nrm, np.arange(len(part), dtype=np.uint32), mat))
    return b.mesh(name, prims)


def _animate(
    b: _Builder, anim: Any, node: int, times: int, position: NDArray[np.float64], q: F32
) -> None:
    g = b.g
    for path, data in (
        ("translation", _f32(to_gltf_axes(position))),
        ("rotation", q),
    ):
        out = b.accessor(data, "VEC4" if path == "rotation" else "VEC3")
        anim.samplers.append(g.AnimationSampler(input=times, output=out, interpolation="LINEAR"))
        anim.channels.append(
            g.AnimationChannel(
                sampler=len(anim.samplers) - 1,
                target=g.AnimationChannelTarget(node=node, path=path),
            )
        )


def crowd_sample(total: int, cap: int) -> NDArray[np.int64]:
    """Indices of the crowd walkers that get a node: all when ``total <= cap``, else ``cap`` of
    them evenly spread over 0 .. total - 1 (the first and the last included)."""
    if cap < 0:
        raise UsageError(f"crowd_cap: must be >= 0, got {cap}")
    if total <= cap:
        return np.arange(total, dtype=np.int64)
    if cap == 1:
        return np.zeros(1, dtype=np.int64)
    return np.unique(np.round(np.linspace(0, total - 1, cap)).astype(np.int64))


def write_drive_glb(
    path: str | Path,
    t: ArrayLike,
    position: ArrayLike,
    orientation: ArrayLike,
    surface: Any,
    *,
    radius: float = 1.0,
    target_position: ArrayLike | None = None,
    target_orientation: ArrayLike | None = None,
    crowd_t: ArrayLike | None = None,
    crowd_position: ArrayLike | None = None,
    crowd_orientation: ArrayLike | None = None,
    crowd_cap: int = DEFAULT_CROWD_CAP,
    crowd_radius: float = DEFAULT_CROWD_RADIUS_M,
) -> GltfSummary:
    """Write a drive as binary glTF to ``path`` and say what went in.

    t: (F,) frame times (s), increasing; position: (F, 3) m; orientation: (F, 4) w, x, y, z;
    surface: a ``Surface`` (vertices, faces, vertex_normals, bounds); radius: the walker sphere's
    radius (m). target_position (F, 3) and target_orientation (F, 4): the target node (both or
    neither). crowd_t (S,), crowd_position (S, N, 3), crowd_orientation (S, N, 4): a crowd, of
    which ``crowd_sample(N, crowd_cap)`` walkers get a node. The file is written atomically
    (``surfwalk.outputs``): a previous file stays whole until the new one replaces it.
    """
    p = check_output(path)
    t32 = _check_times("t", t)
    frames = len(t32)
    pos = _check_track("position", position, frames, 3)
    quat = _unit_quats("orientation", _check_track("orientation", orientation, frames, 4))
    if not (math.isfinite(radius) and radius > 0.0):
        raise UsageError(f"radius: must be a positive number of metres, got {radius}")
    if (target_position is None) != (target_orientation is None):
        raise UsageError("target_position and target_orientation: give both or neither")

    b = _Builder()
    g = b.g
    terrain = b.mesh("terrain", [_terrain_primitive(b, surface)])
    nodes = [b.node("terrain", terrain)]
    anim = g.Animation(name=ANIMATION_NAME)
    times = b.accessor(t32, "SCALAR", bounds=True)

    walker = b.node("walker", _sphere_mesh(b, "walker", radius, WALKER_RGBA, nose=True))
    nodes.append(walker)
    _animate(b, anim, walker, times, pos, quat)

    if target_position is not None and target_orientation is not None:
        tpos = _check_track("target_position", target_position, frames, 3)
        tq = _check_track("target_orientation", target_orientation, frames, 4)
        target = b.node("target", _sphere_mesh(b, "target", radius, TARGET_RGBA, nose=False))
        nodes.append(target)
        _animate(b, anim, target, times, tpos, _unit_quats("target_orientation", tq))

    crowd_total = crowd_written = 0
    if crowd_position is not None or crowd_orientation is not None or crowd_t is not None:
        if crowd_t is None or crowd_position is None or crowd_orientation is None:
            raise UsageError("crowd_t, crowd_position and crowd_orientation: give all or none")
        ct32 = _check_times("crowd_t", crowd_t)
        cpos = np.asarray(crowd_position, dtype=np.float64)
        cq = np.asarray(crowd_orientation, dtype=np.float64)
        if cpos.ndim != 3 or cpos.shape[0] != len(ct32) or cpos.shape[2] != 3:
            raise UsageError(
                f"crowd_position: expected shape ({len(ct32)}, N, 3), got {cpos.shape}"
            )
        crowd_total = cpos.shape[1]
        if cq.shape != (len(ct32), crowd_total, 4):
            raise UsageError(
                f"crowd_orientation: expected shape ({len(ct32)}, {crowd_total}, 4), got {cq.shape}"
            )
        picked = crowd_sample(crowd_total, crowd_cap)
        crowd_written = len(picked)
        if crowd_written:
            if not (math.isfinite(crowd_radius) and crowd_radius > 0.0):
                raise UsageError(
                    f"crowd_radius: must be a positive number of metres, got {crowd_radius}"
                )
            mesh = _sphere_mesh(b, "crowd", crowd_radius, CROWD_RGBA, nose=True)
            ctimes = b.accessor(ct32, "SCALAR", bounds=True)
            for i in picked.tolist():
                cp = cpos[:, i]
                if not (np.all(np.isfinite(cp)) and np.all(np.isfinite(cq[:, i]))):
                    raise UsageError(f"crowd walker {i}: holds NaN or infinite values")
                node = b.node(f"crowd_{i:06d}", mesh)
                nodes.append(node)
                _animate(b, anim, node, ctimes, cp, _unit_quats(f"crowd walker {i}", cq[:, i]))

    b.gltf.animations.append(anim)
    b.gltf.scenes.append(g.Scene(name="drive", nodes=nodes))
    b.gltf.scene = 0
    if crowd_total > crowd_written:
        b.gltf.asset.extras = {
            "crowd": f"{crowd_written} of {crowd_total} walkers, sampled evenly (crowd_cap)"
        }
    data = b.finish()
    with atomic_path(p) as tmp:
        tmp.write_bytes(data)
    return GltfSummary(
        path=p,
        frames=frames,
        nodes=len(nodes),
        triangles=len(surface.faces),
        crowd_total=crowd_total,
        crowd_written=crowd_written,
    )


def write_trajectory_glb(
    path: str | Path,
    trajectory: Any,
    surface: Any,
    *,
    target: bool = True,
    crowd: Any = None,
    crowd_cap: int = DEFAULT_CROWD_CAP,
) -> GltfSummary:
    """``write_drive_glb`` for a headless drive: ``trajectory`` has ``t``, ``position``,
    ``orientation``, ``target_position``, ``target_orientation`` and ``height`` (the sphere's
    radius, m); ``crowd`` (optional) has ``t`` (S,), ``position`` (S, N, 3) and ``heading``
    (S, N) radians (upright walkers), as ``surfwalk.headless.crowd.CrowdTrajectory``."""
    options: dict[str, Any] = {}
    if target and trajectory.target_orientation is not None:
        options.update(
            target_position=trajectory.target_position,
            target_orientation=trajectory.target_orientation,
        )
    radius = float(trajectory.height)
    if crowd is not None:
        half = 0.5 * np.asarray(crowd.heading, dtype=np.float64)
        q = np.zeros((*half.shape, 4))
        q[..., 0], q[..., 3] = np.cos(half), np.sin(half)  # yaw about +Z: (cos, 0, 0, sin)
        options.update(
            crowd_t=crowd.t,
            crowd_position=crowd.position,
            crowd_orientation=q,
            crowd_cap=crowd_cap,
            crowd_radius=radius,
        )
    return write_drive_glb(
        path,
        trajectory.t,
        trajectory.position,
        trajectory.orientation,
        surface,
        radius=radius,
        **options,
    )
