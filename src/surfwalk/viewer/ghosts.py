"""The compared walkers of the lab (viewer/lab.py), drawn as coloured spheres.

Drawn after the scene into the same framebuffer (so the terrain hides them where it is in front),
in one instanced draw of an indexed mesh with the scene's object shading: each walker a sphere with
its heading nose, in its colour, a little larger per walker so walkers that stand in one place nest
as shells instead of flickering through each other (the outermost shows). Opaque, one draw call
and one instance-buffer write per frame, and a coarser sphere than the scene's walker
(GHOST_MESH): a software rasteriser shades every vertex of every instance on the CPU.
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
#: Most walkers drawn at once, and floats per instance (a column-major mat4, an RGB colour).
MAX_GHOSTS = 16
INSTANCE_FLOATS = 19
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
        self._colors: list[tuple[float, float, float]] = []  # those in _data
        self._radii_key: tuple[float, int] | None = None
        self._radii_of = np.ones((0, 1, 1))
        self._vao = ctx.vertex_array(
            self.program,
            [
                (self._vbo, "3f 3f 1f", "in_position", "in_normal", "in_mark"),
                (self._instances, "16f 3f/i", "in_local_from_body", "in_color"),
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

    def _radii(self, radius: float, n: int) -> NDArray[np.float64]:
        """(n, 1, 1): the k-th walker's radius, radius x (1 + GHOST_SHELL_STEP x (k + 1))."""
        key = (radius, n)
        if self._radii_key != key:
            k = np.arange(1, n + 1, dtype=np.float64)[:, None, None]
            self._radii_of, self._radii_key = radius * (1.0 + GHOST_SHELL_STEP * k), key
        return self._radii_of

    def _set(self, name: str, value: object) -> None:
        set_uniform(self.program, name, value)

    def draw(
        self,
        view: Mat,
        proj: Mat,
        models: Sequence[Mat],
        colors: Sequence[tuple[float, float, float]],
        radius: float,
    ) -> None:
        """Each (4, 4) world_from_body in ``models`` as a sphere of ``radius`` m in its colour."""
        n = min(len(models), MAX_GHOSTS)
        if n == 0:
            return
        m = np.array(models[:n], dtype=np.float64)  # (n, 4, 4), a copy
        # GPU coordinates relative to the first walker: float32 keeps millimetres far from 0.
        origin = m[0, :3, 3].copy()
        clip_from_local = proj @ view
        clip_from_local[:, 3] += clip_from_local[:, :3] @ origin  # @ translation(origin)
        self._set("u_clip_from_local", matrix_bytes(clip_from_local))
        eye = -view[:3, :3].T @ view[:3, 3] - origin  # the view is rigid (a camera's pose)
        self._set("u_eye", tuple(eye.tolist()))
        m[:, :3, :3] *= self._radii(radius, n)  # world_from_body @ diag(r, r, r, 1)
        m[:, :3, 3] -= origin
        data = self._data[:n]
        # outermost first (reversed): the inner shells then fail the depth test early
        data[:, :16] = m[::-1].transpose(0, 2, 1).reshape(n, 16)  # column-major, as GLSL's
        if self._colors != (colors := list(colors[:n])):
            data[:, 16:] = np.asarray(colors, dtype=np.float64)[::-1]
            self._colors = colors
        self._instances.write(data.tobytes())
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
