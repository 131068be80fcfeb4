"""The compared walkers of the lab (viewer/lab.py), drawn as coloured spheres.

Drawn after the scene into the same framebuffer (so the terrain hides them where it is in front),
in one instanced draw of an indexed mesh with the scene's object shading: each walker a sphere with
its heading nose, in its colour, a little larger per walker so walkers that stand in one place nest
as shells instead of flickering through each other (the outermost shows). Opaque, one draw call
and one instance-buffer write per frame of each walker's position and quaternion (the vertex
shader turns them into its matrix: no per-walker matrix math in Python), and a coarser sphere than
the scene's walker (GHOST_MESH): a software rasteriser shades every vertex of every instance on
the CPU.
"""

from __future__ import annotations

from collections.abc import Sequence

import moderngl
import numpy as np
from numpy.typing import NDArray

from surfwalk.viewer import meshes
from surfwalk.viewer.gl import matrix_bytes, program, set_uniform
from surfwalk.viewer.renderer import (
    FOG_MAX,
    MARK_RGB,
    SKY_RGB,
    STRIPE_HALF_WIDTH,
    _sun_direction,
)

Mat = NDArray[np.float64]

#: The k-th walker is drawn at radius x (1 + GHOST_SHELL_STEP x (k + 1)).
GHOST_SHELL_STEP = 0.03
#: Most walkers drawn at once, and floats per instance: its offset from the first walker (3), its
#: orientation (a quaternion w, x, y, z: 4), its radius (1) and its RGB colour (3).
MAX_GHOSTS = 16
INSTANCE_FLOATS = 11
#: The ghosts' mesh: (sphere segments, sphere rings, nose segments), the crowd's near level of
#: detail (about 400 triangles against the scene walker's 1,000).
GHOST_MESH = meshes.CROWD_SPHERE_MESH


class Ghosts:
    """Draws walkers (model matrices, colours) of one radius over the current framebuffer."""

    def __init__(self, ctx: moderngl.Context, fog_distance_m: float) -> None:
        self.ctx = ctx
        self.program = program(ctx, "ghost.vert.glsl", "object.frag.glsl")
        vertices, indices = meshes.indexed_walker_mesh(*GHOST_MESH)
        self._vbo = ctx.buffer(vertices.tobytes())
        self._ibo = ctx.buffer(indices.tobytes())
        self._indices = len(indices)
        self._instances = ctx.buffer(reserve=MAX_GHOSTS * INSTANCE_FLOATS * 4)
        self._data = np.zeros((MAX_GHOSTS, INSTANCE_FLOATS), dtype=np.float32)
        self._style: tuple[object, ...] | None = None  # (radius, colours) in _data
        self._vao = ctx.vertex_array(
            self.program,
            [
                (self._vbo, "3f 3f 1f", "in_position", "in_normal", "in_mark"),
                (
                    self._instances,
                    "3f 4f 1f 3f/i",
                    "in_offset",
                    "in_quat",
                    "in_radius",
                    "in_color",
                ),
            ],
            self._ibo,
            index_element_size=4,
        )
        self._set("u_sun", _sun_direction())
        self._set("u_sky", SKY_RGB)
        self._set("u_fog_distance", max(float(fog_distance_m), 1.0))
        self._set("u_fog_max", FOG_MAX)
        self._set("u_mark_color", MARK_RGB)
        self._set("u_stripe_half_width", STRIPE_HALF_WIDTH)
        self._set("u_alpha", 1.0)

    def _set(self, name: str, value: object) -> None:
        set_uniform(self.program, name, value)

    def draw(
        self,
        view: Mat,
        proj: Mat,
        positions: Mat,
        quats: Mat,
        colors: Sequence[tuple[float, float, float]],
        radius: float,
    ) -> None:
        """Each walker (``positions`` (n, 3) m, ``quats`` (n, 4) w, x, y, z) as a sphere of
        ``radius`` m in its colour."""
        n = min(len(positions), MAX_GHOSTS)
        if n == 0:
            return
        # GPU coordinates relative to the first walker: float32 keeps millimetres far from 0.
        origin = positions[0]
        clip_from_local = proj @ view
        clip_from_local[:, 3] += clip_from_local[:, :3] @ origin  # @ translation(origin)
        self._set("u_clip_from_local", matrix_bytes(clip_from_local))
        eye = -view[:3, :3].T @ view[:3, 3] - origin  # the view is rigid (a camera's pose)
        self._set("u_eye", tuple(eye.tolist()))
        data = self._data[:n]
        # outermost first (reversed): the inner shells then fail the depth test early
        data[:, 0:3] = positions[n - 1 :: -1] - origin
        data[:, 3:7] = quats[n - 1 :: -1]
        if self._style != (style := (radius, n, *colors[:n])):
            shells = radius * (1.0 + GHOST_SHELL_STEP * np.arange(n, 0, -1))
            data[:, 7], data[:, 8:] = shells, np.asarray(colors[:n], np.float64)[::-1]
            self._style = style
        self._instances.write(data)
        ctx = self.ctx
        ctx.enable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
        ctx.disable(moderngl.BLEND)
        ctx.fbo.depth_mask = True
        self._vao.render(moderngl.TRIANGLES, vertices=self._indices, instances=n)
        ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)

    def release(self) -> None:
        """Free the GPU objects."""
        self._vao.release()
        self._vbo.release()
        self._ibo.release()
        self._instances.release()
        self.program.release()
