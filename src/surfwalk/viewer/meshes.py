"""Small meshes built on the CPU (numpy only, no GL): the walker sphere with its heading nose, and
the trail ribbon.

Every mesh is in the body frame (x forward, y left, z up), at unit radius; the renderer scales it.
Vertex layout of ``walker_mesh``: float32 rows ``(px, py, pz, nx, ny, nz, mark)`` where ``mark``
is 0 on the sphere and 1 on the heading nose.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

#: Sphere tessellation: segments around the z axis (longitude) and rings pole to pole (latitude).
SPHERE_SEGMENTS = 32
SPHERE_RINGS = 16
#: The crowd's two mesh levels of detail (viewer/crowd_lod.py): (sphere segments, sphere rings,
#: nose segments) of the full one, drawn near, and of the coarse one, drawn farther away.
CROWD_SPHERE_MESH = (20, 10, 12)
CROWD_LOW_MESH = (10, 5, 6)
#: Heading nose: a cone along body +x, from inside the sphere (base at this x, unit radii) ...
NOSE_BASE_X = 0.75
#: ... with this base radius ...
NOSE_BASE_RADIUS = 0.38
#: ... to its tip at this x (it sticks out of the sphere by NOSE_TIP_X - 1 radii).
NOSE_TIP_X = 1.55
#: Segments around the nose cone.
NOSE_SEGMENTS = 16
#: Floats per walker-mesh vertex: position 3, normal 3, mark 1.
WALKER_VERTEX_FLOATS = 7


def uv_sphere(segments: int, rings: int) -> tuple[NDArray[np.float32], NDArray[np.uint32]]:
    """A unit sphere: vertices (n, 3) float32 (each also its own outward normal), triangles
    (m, 3) uint32 wound counter-clockwise seen from outside."""
    theta = np.linspace(0.0, np.pi, rings + 1)  # polar angle from +z
    phi = np.linspace(0.0, 2.0 * np.pi, segments + 1)  # azimuth, seam duplicated
    st, ct = np.sin(theta)[:, None], np.cos(theta)[:, None]
    sp, cp = np.sin(phi)[None, :], np.cos(phi)[None, :]
    pos = np.stack(np.broadcast_arrays(st * cp, st * sp, ct), axis=-1).reshape(-1, 3)
    cols = segments + 1
    r, c = np.meshgrid(np.arange(rings), np.arange(segments), indexing="ij")
    a = r * cols + c  # upper-left (towards +z)
    b = a + cols  # lower-left
    quads_1 = np.stack([a, b, a + 1], axis=-1)
    quads_2 = np.stack([a + 1, b, b + 1], axis=-1)
    tris = np.concatenate([quads_1.reshape(-1, 3), quads_2.reshape(-1, 3)])
    # Drop the zero-area triangles at the poles (two of their corners coincide).
    p = pos[tris]
    area2 = np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1)
    tris = tris[area2 > 1e-9]
    return pos.astype(np.float32), tris.astype(np.uint32)


def _nose_cone(segments: int = NOSE_SEGMENTS) -> tuple[NDArray[np.float32], NDArray[np.float32]]:
    """The heading nose as unindexed triangles: positions (3k, 3) and normals (3k, 3)."""
    ang = np.linspace(0.0, 2.0 * np.pi, segments + 1)
    ring = np.stack(
        [
            np.full_like(ang, NOSE_BASE_X),
            NOSE_BASE_RADIUS * np.cos(ang),
            NOSE_BASE_RADIUS * np.sin(ang),
        ],
        axis=1,
    )
    tip = np.array([NOSE_TIP_X, 0.0, 0.0])
    length = NOSE_TIP_X - NOSE_BASE_X
    # The cone's surface normal at azimuth a: (radius, length·cos a, length·sin a), normalized.
    slant = np.hypot(NOSE_BASE_RADIUS, length)
    normal = np.stack(
        [
            np.full_like(ang, NOSE_BASE_RADIUS / slant),
            length / slant * np.cos(ang),
            length / slant * np.sin(ang),
        ],
        axis=1,
    )
    pos, nrm = [], []
    for i in range(segments):
        # Counter-clockwise seen from outside: ring[i], ring[i+1] then the tip.
        pos += [ring[i], ring[i + 1], tip]
        mid = normal[i] + normal[i + 1]
        nrm += [normal[i], normal[i + 1], mid / np.linalg.norm(mid)]
    return np.asarray(pos, np.float32), np.asarray(nrm, np.float32)


def walker_mesh() -> NDArray[np.float32]:
    """The walker (unit sphere + heading nose) as unindexed triangles, rows of
    ``WALKER_VERTEX_FLOATS`` float32: position, normal, mark (0 sphere, 1 nose)."""
    sp, st = uv_sphere(SPHERE_SEGMENTS, SPHERE_RINGS)
    sphere_pos = sp[st.reshape(-1)]
    sphere = np.concatenate(
        [sphere_pos, sphere_pos, np.zeros((len(sphere_pos), 1), np.float32)], axis=1
    )
    npos, nnrm = _nose_cone()
    nose = np.concatenate([npos, nnrm, np.ones((len(npos), 1), np.float32)], axis=1)
    return np.ascontiguousarray(np.concatenate([sphere, nose]), dtype=np.float32)


def indexed_walker_mesh(
    segments: int, rings: int, nose_segments: int
) -> tuple[NDArray[np.float32], NDArray[np.uint32]]:
    """The walker as an indexed mesh for instancing: vertices (n, ``WALKER_VERTEX_FLOATS``) float32
    in ``walker_mesh``'s layout (a sphere of ``segments`` x ``rings`` and a nose cone of
    ``nose_segments``), and triangle indices (3m,) uint32, counter-clockwise from outside."""
    sp, st = uv_sphere(segments, rings)
    sphere = np.concatenate([sp, sp, np.zeros((len(sp), 1), np.float32)], axis=1)
    npos, nnrm = _nose_cone(nose_segments)
    nose = np.concatenate([npos, nnrm, np.ones((len(npos), 1), np.float32)], axis=1)
    indices = np.concatenate([st.reshape(-1), len(sp) + np.arange(len(npos))])
    vertices = np.ascontiguousarray(np.concatenate([sphere, nose]), dtype=np.float32)
    return vertices, indices.astype(np.uint32)


def trail_ribbon(points: ArrayLike, half_width: float) -> NDArray[np.float32]:
    """A flat ribbon along ``points`` (N, 3) for a TRIANGLE_STRIP: (2N, 4) float32 rows
    ``(x, y, z, age)``, two vertices per point offset ``half_width`` (m) sideways in XY, with
    age 0 at the oldest point and 1 at the newest. Fewer than 2 distinct points: empty."""
    p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    if len(p) >= 2:
        # Drop repeated points (the walker standing still): they have no direction.
        keep = np.concatenate([[True], np.linalg.norm(np.diff(p[:, :2], axis=0), axis=1) > 1e-9])
        p = p[keep]
    n = len(p)
    if n < 2:
        return np.zeros((0, 4), np.float32)
    # Tangent at each point: central difference (one-sided at the ends), in XY.
    t = np.empty_like(p[:, :2])
    t[1:-1] = p[2:, :2] - p[:-2, :2]
    t[0] = p[1, :2] - p[0, :2]
    t[-1] = p[-1, :2] - p[-2, :2]
    length = np.linalg.norm(t, axis=1, keepdims=True)
    t = np.divide(t, length, out=np.zeros_like(t), where=length > 0)
    side = np.stack([-t[:, 1], t[:, 0]], axis=1) * half_width  # left of the direction of travel
    age = np.linspace(0.0, 1.0, n)
    out = np.empty((2 * n, 4), np.float64)
    out[0::2, :2] = p[:, :2] + side
    out[1::2, :2] = p[:, :2] - side
    out[0::2, 2] = out[1::2, 2] = p[:, 2]
    out[0::2, 3] = out[1::2, 3] = age
    return out.astype(np.float32)
