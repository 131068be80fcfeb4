"""The compared walkers of the lab (viewer/lab.py), drawn as coloured spheres.

Drawn after the scene into the same framebuffer (so the terrain hides them where it is in front),
in one instanced draw with the scene's object shading: each walker a sphere with its heading
nose, in its colour, a little larger per walker so walkers that stand in one place nest as
shells instead of flickering through each other (the outermost shows). Opaque and one draw
call: on a software rasteriser each draw call and each blended layer costs about as much as the
scene's own walker.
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


class Ghosts:
    """Draws walkers (model matrices, colours) of one radius over the current framebuffer."""

    def __init__(self, ctx: moderngl.Context, fog_distance_m: float) -> None:
        self.ctx = ctx
        self.program = program(ctx, "ghost.vert.glsl", "object.frag.glsl")
        mesh = meshes.walker_mesh()
        self._vbo = ctx.buffer(mesh.tobytes())
        self._vertices = len(mesh)
        self._instances = ctx.buffer(reserve=MAX_GHOSTS * INSTANCE_FLOATS * 4)
        self._vao = ctx.vertex_array(
            self.program,
            [
                (self._vbo, "3f 3f 1f", "in_position", "in_normal", "in_mark"),
                (self._instances, "16f 3f/i", "in_local_from_body", "in_color"),
            ],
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
        models: Sequence[Mat],
        colors: Sequence[tuple[float, float, float]],
        radius: float,
    ) -> None:
        """Each (4, 4) world_from_body in ``models`` as a sphere of ``radius`` m in its colour."""
        if not models:
            return
        # GPU coordinates relative to the first walker: float32 keeps millimetres far from 0.
        origin = np.asarray(models[0], dtype=np.float64)[:3, 3].copy()
        world_from_local = np.eye(4)
        world_from_local[:3, 3] = origin
        self._set("u_clip_from_local", matrix_bytes(proj @ view @ world_from_local))
        eye = np.linalg.inv(view)[:3, 3] - origin
        self._set("u_eye", tuple(float(v) for v in eye))
        data = np.zeros((min(len(models), MAX_GHOSTS), INSTANCE_FLOATS), dtype=np.float32)
        for k, (m, rgb) in enumerate(zip(models[:MAX_GHOSTS], colors, strict=False)):
            r = radius * (1.0 + GHOST_SHELL_STEP * (k + 1))
            local = np.asarray(m, dtype=np.float64) @ np.diag([r, r, r, 1.0])
            local[:3, 3] -= origin
            row = len(data) - 1 - k  # outermost first: the inner shells then fail depth early
            data[row, :16] = local.T.reshape(-1)  # column-major, as GLSL's mat4
            data[row, 16:] = rgb
        self._instances.write(data.tobytes())
        ctx = self.ctx
        ctx.enable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
        ctx.disable(moderngl.BLEND)
        ctx.fbo.depth_mask = True
        self._vao.render(moderngl.TRIANGLES, vertices=self._vertices, instances=len(data))
        ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)

    def release(self) -> None:
        """Free the GPU objects."""
        self._vao.release()
        self._vbo.release()
        self._instances.release()
        self.program.release()
