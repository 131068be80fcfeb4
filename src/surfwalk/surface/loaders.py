"""Read surfaces from files: triangle meshes through trimesh, heightmaps through numpy or Pillow.

The format follows the file's suffix (case-insensitive):

- meshes ``.obj .ply .stl .off .glb .gltf``, read with trimesh and ``process=False``, so the
  file's vertices and faces are kept as they are (no welding, no reordering, no faces dropped).
  A scene is flattened: every mesh node's geometry is mapped through its node transform, in
  the scene graph's order (a mirroring transform also reverses the winding, so normals stay
  outward). Non-triangle faces are triangulated by trimesh; points and lines are ignored.
- OBJ text is read as UTF-8 (a byte-order mark is dropped) or, when it is not UTF-8, Latin-1.
- Axes: surfwalk is Z-up. glTF is Y-up by specification, so for ``.glb``/``.gltf`` the default
  is ``up="y"``, converted to Z-up by ``(x, y, z) -> (x, -z, y)`` (a +90° rotation about x, as
  Panda3D maps Y-up models). Every other format defaults to ``up="z"`` (kept as is). Pass
  ``up`` to override.
- heightmaps ``.npy .npz .png``: ``.npy`` one array; ``.npz`` the array named ``key`` or else
  the first one; always ``allow_pickle=False`` (loading never executes data). PNG must be
  grayscale, 8-bit (mode L) or 16-bit (I;16); the height is ``z_scale * pixel value`` (raw
  integers 0..255 or 0..65535, not normalised). An RGB(A) or palette PNG is accepted only when
  its three channels are equal (gray stored as colour); alpha is ignored; a real colour image
  is an error. A heightmap with NaN or inf values is an error. Its size is checked from the
  file's header against a memory limit before it is decoded (surface/heightmaps.py, limits.py).
- ``walkable``: which faces are ground (the others are obstacles): a face range
  ``"START:STOP"`` for any file, or, for glTF/GLB, the name of a node or mesh (its child nodes
  included; several names comma-separated). See surface/walkable.py.

Every problem with a file raises a one-line :class:`~surfwalk.errors.SurfaceError` that starts
with the file's path.
"""

from __future__ import annotations

import hashlib
import io
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from surfwalk.errors import SurfaceError
from surfwalk.surface.files import check_file, one_line
from surfwalk.surface.gltf_uris import check_gltf_uris
from surfwalk.surface.heightmaps import HEIGHTMAP_SUFFIXES, read_heightmap
from surfwalk.surface.surface import Start, Surface
from surfwalk.surface.walkable import Walkable, face_range_text

MESH_SUFFIXES = (".obj", ".ply", ".stl", ".off", ".glb", ".gltf")
Y_UP_SUFFIXES = (".glb", ".gltf")
UP_AXES = ("y", "z")
UTF8_BOM = b"\xef\xbb\xbf"

#: Default heightmap cell size when none is given (m per pixel).
DEFAULT_CELL_SIZE_M = 1.0

#: Start poses (x, y, heading) of files we know, by the file's sha256: Roaming Ralph's
#: `start_point` from its egg file (see shared/data/README.md), heading 0.
KNOWN_STARTS: dict[str, Start] = {
    # ralph_world_ground.ply
    "5f3f79ece0d676da50641db5e9d70a7c8af1eec2abab9ea0f679b20d94e8cb0e": (-107.575, 26.6066, 0.0),
    # ralph_world_all.ply
    "77d4eee7aa59b9a0ac6660eaa500e61a70aaec271fc1ca426036d6c068db5419": (-107.575, 26.6066, 0.0),
}


def default_up(path: str | Path) -> str:
    """The up axis a mesh file is read with by default: "y" for glTF/GLB, else "z"."""
    return "y" if Path(path).suffix.lower() in Y_UP_SUFFIXES else "z"


def read_mesh(
    path: str | Path, up: str | None = None
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Raw triangles of a mesh file, Z-up, not validated (may hold NaN; see :func:`load_surface`).

    Returns
    -------
    vertices : (n, 3) float64
    faces : (m, 3) int64, m >= 1
    """
    vertices, faces, _parts = read_scene(path, up)
    return vertices, faces


class MeshPart(NamedTuple):
    """The faces one scene node contributes to a mesh read by :func:`read_scene`."""

    names: tuple[str, ...]
    """The node's name, its mesh's name and the names of the node's ancestors."""
    start: int
    """First face of the part."""
    stop: int
    """One past its last face."""


def read_scene(
    path: str | Path, up: str | None = None
) -> tuple[NDArray[np.float64], NDArray[np.int64], list[MeshPart]]:
    """:func:`read_mesh`, and which faces came from which scene node (one part per node)."""
    import trimesh

    p = Path(path)
    suffix = check_file(p, MESH_SUFFIXES)
    axis = default_up(p) if up is None else up
    if axis not in UP_AXES:
        raise SurfaceError(f"{p}: up must be one of {', '.join(UP_AXES)}, got {up!r}")
    if p.stat().st_size == 0:
        raise SurfaceError(f"{p}: empty file")
    if suffix in Y_UP_SUFFIXES:
        check_gltf_uris(p)  # whatever trimesh would resolve: only files next to this one
    source: Any = str(p)
    resolver = None
    if suffix == ".obj":  # decoded here: trimesh's guess needs chardet or charset_normalizer
        source = io.BytesIO(obj_text(p).encode("utf-8"))
        resolver = trimesh.resolvers.FilePathResolver(str(p.parent))  # for its mtllib
    try:
        scene = trimesh.load_scene(source, file_type=suffix[1:], resolver=resolver, process=False)
    except Exception as exc:  # trimesh raises many kinds on a corrupt file
        raise SurfaceError(f"{p}: cannot read as {suffix[1:].upper()}: {one_line(exc)}") from exc
    parts_v: list[NDArray[np.float64]] = []
    parts_f: list[NDArray[np.int64]] = []
    parts: list[MeshPart] = []
    parents = scene.graph.transforms.parents
    offset = 0
    n_faces = 0
    for node in scene.graph.nodes_geometry:
        transform, geom_name = scene.graph[node]
        geom = scene.geometry.get(geom_name)
        if not isinstance(geom, trimesh.Trimesh) or len(geom.faces) == 0:
            continue
        v = np.array(geom.vertices, dtype=np.float64)
        f = np.array(geom.faces, dtype=np.int64).reshape(-1, 3)
        m = np.asarray(transform, dtype=np.float64)
        if not np.array_equal(m, np.eye(4)):  # identity: keep the file's values bit for bit
            v = v @ m[:3, :3].T + m[:3, 3]
            if np.linalg.det(m[:3, :3]) < 0:  # a mirror reverses the winding
                f = f[:, ::-1]
        parts_v.append(v)
        parts_f.append(f + offset)
        offset += len(v)
        names = [str(node), str(geom_name)]
        up_node = parents.get(node)
        while up_node is not None and up_node != scene.graph.base_frame:
            names.append(str(up_node))
            up_node = parents.get(up_node)
        parts.append(MeshPart(tuple(names), n_faces, n_faces + len(f)))
        n_faces += len(f)
    if not parts_f:
        raise SurfaceError(f"{p}: empty mesh (no triangles)")
    vertices = np.concatenate(parts_v) if len(parts_v) > 1 else parts_v[0]
    faces = np.concatenate(parts_f) if len(parts_f) > 1 else parts_f[0]
    if axis == "y":
        vertices = np.column_stack([vertices[:, 0], -vertices[:, 2], vertices[:, 1]])
    return vertices, faces, parts


def walkable_from_file(
    walkable: Walkable, parts: list[MeshPart], n_faces: int, path: Path
) -> Walkable:
    """A load's ``walkable`` as what Surface takes: a face range "START:STOP" becomes a slice,
    node names (comma-separated) the mask of their faces; anything else is passed on."""
    if not isinstance(walkable, str):
        return walkable
    face_range = face_range_text(walkable)
    if face_range is not None:
        start, stop, _ = face_range.indices(n_faces)
        if start >= stop:
            raise SurfaceError(f"{path}: walkable {walkable!r} selects no face of the {n_faces:,}")
        if any(
            end is not None and abs(end) > n_faces for end in (face_range.start, face_range.stop)
        ):
            raise SurfaceError(
                f"{path}: walkable (--walkable) {walkable!r} goes past the end: the mesh has "
                f"{n_faces:,} face{'' if n_faces == 1 else 's'} (0:{n_faces} is all of them)"
            )
        return face_range
    wanted = [w.strip() for w in walkable.split(",") if w.strip()]
    if not wanted:
        raise SurfaceError(f"{path}: walkable: give a node name or a face range START:STOP")
    if path.suffix.lower() not in Y_UP_SUFFIXES:
        raise SurfaceError(
            f"{path}: walkable {walkable!r}: {path.suffix} files have no named nodes; "
            "give a face range START:STOP (e.g. 0:2040)"
        )
    mask = np.zeros(n_faces, dtype=bool)
    for name in wanted:
        hits = [part for part in parts if name in part.names]
        if not hits:
            known = sorted({part.names[0] for part in parts})
            shown = ", ".join(known[:12]) + (", ..." if len(known) > 12 else "")
            raise SurfaceError(f"{path}: no node or mesh named {name!r} (nodes: {shown})")
        for part in hits:
            mask[part.start : part.stop] = True
    return mask


def obj_text(path: Path) -> str:
    """An OBJ file's text: UTF-8 (a byte-order mark dropped), else Latin-1 (any bytes)."""
    data = path.read_bytes()
    if data.startswith(UTF8_BOM):
        data = data[len(UTF8_BOM) :]
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        return data.decode("latin-1")


def known_start(path: str | Path) -> Start | None:
    """The start pose recorded for this exact file (by sha256), or None."""
    digest = hashlib.sha256(Path(path).read_bytes()).hexdigest()
    return KNOWN_STARTS.get(digest)


def load_surface(
    path: str | Path,
    *,
    cell_size: float | Sequence[float] | None = None,
    origin: Sequence[float] | None = None,
    z_scale: float = 1.0,
    up: str | None = None,
    key: str | None = None,
    name: str | None = None,
    walkable: Walkable = None,
    max_memory: float | None = None,
) -> Surface:
    """A Surface from a file; the suffix decides mesh or heightmap (see the module docstring).

    Parameters
    ----------
    path : file path
    cell_size : float or (dx, dy), heightmaps only
        Metres per pixel along x and y (default 1.0).
    origin : (x0, y0), heightmaps only
        South-west corner in metres (default (0, 0)).
    z_scale : float
        Vertical scale, for heightmaps and meshes (mesh z is multiplied by it).
    up : "y" or "z", meshes only
        The file's up axis (default "y" for glTF/GLB, "z" otherwise).
    key : str, .npz only
        The array to read (default: the first).
    name : str
        The surface's name (default: the file name).
    walkable : str, (m,) bool, range or slice
        The faces that are ground; the others are obstacles (surface/walkable.py). A string is a
        face range ``"START:STOP"`` or the name of a glTF/GLB node or mesh (a node's children
        included; several names separated by commas). Default: every face.
    max_memory : float, heightmaps only
        Bytes a heightmap may need (default: half the available memory; surface/limits.py).
    """
    p = Path(path)
    label = str(p)
    display = p.name if name is None else name
    suffix = p.suffix.lower()
    if suffix not in MESH_SUFFIXES + HEIGHTMAP_SUFFIXES:
        check_file(p, MESH_SUFFIXES + HEIGHTMAP_SUFFIXES)
    try:
        scale = float(z_scale)
    except (TypeError, ValueError):
        scale = math.nan
    if not math.isfinite(scale):
        raise SurfaceError(f"{label}: z_scale must be a finite number, got {z_scale!r}")
    if suffix in HEIGHTMAP_SUFFIXES:
        if up is not None:
            raise SurfaceError(f"{label}: up applies to mesh files only")
        z = read_heightmap(p, key=key, max_memory=max_memory)
        n_faces = 2 * max(z.shape[0] - 1, 0) * max(z.shape[1] - 1, 0) if z.ndim == 2 else 0
        return Surface.from_heightmap(
            z,
            cell_size=DEFAULT_CELL_SIZE_M if cell_size is None else cell_size,
            origin=(0.0, 0.0) if origin is None else origin,
            z_scale=scale,
            name=display,
            label=label,
            walkable=walkable_from_file(walkable, [], n_faces, p),
        )
    if cell_size is not None or origin is not None or key is not None or max_memory is not None:
        check_file(p, MESH_SUFFIXES)
        raise SurfaceError(
            f"{label}: cell_size, origin, key and max_memory apply to heightmaps only"
        )
    vertices, faces, parts = read_scene(p, up=up)
    if scale != 1.0:
        vertices = vertices * np.array([1.0, 1.0, scale])
    start = known_start(p) if scale == 1.0 and (up is None or up == default_up(p)) else None
    mask = walkable_from_file(walkable, parts, len(faces), p)
    return Surface(vertices, faces, name=display, default_start=start, label=label, walkable=mask)
