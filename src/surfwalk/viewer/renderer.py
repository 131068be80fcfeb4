"""The scene renderer: terrain, walker sphere with heading mark, target ghost, trail, crowd.

Interface (viewer/app.py and viewer/frames.py use it so):

    ctx = gl.offscreen_context()          # or gl.window_context() inside a glfw window
    r = Renderer(ctx, surface, lod=True, offscreen=False)   # offscreen=True: own framebuffer
    r.resize(width, height)               # 0 x 0 (minimised) is allowed: draw() then does nothing
    proj = r.projection(width, height)    # perspective with near/far suited to the terrain
    r.draw(view, proj, model=w.model_matrix, target=w.target_matrix, trail=xyz, sphere_radius=1.0)
    rgb = r.read_pixels()                 # (H, W, 3) uint8, top row first (or read_pixels(out=a))
    r.lod = False                         # settable at any time
    r.stats.triangles                     # terrain triangles drawn in the last frame
    r.stats.crowd_levels                  # crowd walkers drawn per level, and culled (crowd_draw)

All matrices are float64 (4, 4) column-vector matrices (camera_from_world for ``view``,
world_from_body for ``model`` / ``target``); they reach the GPU only through ``gl.matrix_bytes``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import moderngl
import numpy as np
from numpy.typing import ArrayLike, NDArray

from surfwalk.pose import perspective
from surfwalk.viewer import meshes
from surfwalk.viewer.colors import terrain_albedo
from surfwalk.viewer.crowd_draw import CrowdDrawer, CrowdSource
from surfwalk.viewer.gl import matrix_bytes, program
from surfwalk.viewer.gl import set_uniform as _set
from surfwalk.viewer.terrain_mesh import (
    LOD_MAX_ERROR_PX,
    GpuTerrain,
    build_chunks,
    draw_ranges,
    faces_near,
    select_levels,
)

if TYPE_CHECKING:
    from surfwalk.surface import Surface

Mat = NDArray[np.float64]

#: Background colour (RGB 0..1): a pale sky blue, also the colour fog fades to.
SKY_RGB = (0.62, 0.76, 0.90)
#: Direction towards the sun (world, normalized below): from the north-west, 50 degrees up, the
#: hill-shading convention, so slopes facing north-west are lit.
SUN_AZIMUTH_RAD = math.radians(135.0)
SUN_ELEVATION_RAD = math.radians(50.0)
#: Vertical field of view of ``Renderer.projection`` (radians).
FOV_Y_RAD = math.radians(60.0)
#: Near clip plane (m) of ``Renderer.projection``: the follow camera is metres from the sphere.
NEAR_M = 0.1
#: Far clip plane: this many terrain diagonals (m) ...
FAR_DIAGONALS = 2.0
#: ... and never nearer than this (m).
FAR_MIN_M = 100.0
#: Fog reaches 1 - 1/e of its maximum at this many terrain diagonals from the eye ...
FOG_DIAGONALS = 1.5
#: ... and never hides more than this fraction of a colour (subtle).
FOG_MAX = 0.6
#: Grid lines on the terrain every this many metres, darkening by this fraction.
GRID_SPACING_M = 10.0
GRID_STRENGTH = 0.12
#: Blob shadow under the walker: darkens the ground by up to this fraction ...
SHADOW_STRENGTH = 0.45
#: ... on the terrain triangles within this many sphere radii of it (the shader's disc fades out
#: at sqrt(1.3) = 1.14 radii) ...
SHADOW_EXTENT_RADII = 1.2
#: ... drawn again with this polygon offset (factor, units) towards the eye, so they win the
#: depth test against themselves.
SHADOW_POLYGON_OFFSET = (-1.0, -2.0)
#: Hemisphere light (sky above, bounced light from the ground below) and the sun, RGB 0..1.
SKY_LIGHT_RGB = (0.60, 0.70, 0.85)
GROUND_LIGHT_RGB = (0.35, 0.30, 0.25)
AMBIENT_GAIN = 0.55
SUN_RGB = (1.0, 0.95, 0.85)
SUN_GAIN = 0.75
#: Colours (RGB 0..1) of the walker, its heading nose and stripe, the ghost, the trail.
WALKER_RGB = (0.90, 0.30, 0.15)
MARK_RGB = (1.00, 0.93, 0.35)
GHOST_RGB = (0.85, 0.92, 1.00)
TRAIL_RGB = (1.00, 0.85, 0.20)
#: The ghost's opacity.
GHOST_ALPHA = 0.35
#: The heading stripe's half width on the unit sphere (body y).
STRIPE_HALF_WIDTH = 0.16
#: The ghost is drawn only when the target is this far from the current pose: metres, in units of
#: the sphere radius, or radians of rotation (else it would z-fight with the sphere).
GHOST_MIN_OFFSET_RADII = 0.02
#: The ghost is drawn this much larger than the sphere (a ratio), so that when both share a centre
#: (a turn in place) it is a shell around the sphere instead of z-fighting with it in stripes.
GHOST_SCALE = 1.04
GHOST_MIN_ANGLE_RAD = math.radians(0.5)
#: The trail lies this many sphere radii above the ground (the centre is one radius above it).
TRAIL_LIFT_RADII = 0.06
#: Trail ribbon half width in sphere radii.
TRAIL_HALF_WIDTH_RADII = 0.12
#: Trail opacity at its oldest and newest points.
TRAIL_ALPHA_RANGE = (0.05, 0.85)
#: Terrain chunks within this many sphere radii of the walker are always drawn at full detail
#: (its shadow, its next step and the ground it touches are then the surface's own triangles).
FULL_DETAIL_RADII = 8.0


@dataclass
class FrameStats:
    """What the last ``draw`` drew (for the HUD and the benchmark)."""

    triangles: int = 0  #: terrain triangles submitted (skirts included)
    chunks: int = 0  #: terrain chunks drawn (after frustum culling)
    chunks_total: int = 0  #: terrain chunks in the mesh
    #: crowd walkers drawn per level of detail (crowd_lod.LEVELS) and "culled"; empty: no crowd
    crowd_levels: dict[str, int] = field(default_factory=dict)

    def crowd_text(self) -> str:
        """'12 sphere, 340 low, 5,120 sprite, 2,000 culled' (the HUD's crowd line)."""
        return ", ".join(f"{n:,} {name}" for name, n in self.crowd_levels.items())


def _sun_direction() -> tuple[float, float, float]:
    ce = math.cos(SUN_ELEVATION_RAD)
    return (
        ce * math.cos(SUN_AZIMUTH_RAD),
        ce * math.sin(SUN_AZIMUTH_RAD),
        math.sin(SUN_ELEVATION_RAD),
    )


def terrain_colors(
    z: ArrayLike, normals: ArrayLike, z_range: tuple[float, float], *, two_sided: bool = False
) -> NDArray[np.uint8]:
    """Lit terrain colours (n, 4) uint8 RGBA for vertices at heights z (n,) with unit normals
    (n, 3): the height ramp over ``z_range``, rock on steep slopes, hemisphere light plus the sun.
    Normals pointing down are lit as if they pointed up; ``two_sided``: the sun also lights a face
    from behind (meshes such as walls and trees whose winding says nothing about the viewer's
    side)."""
    zz = np.asarray(z, dtype=np.float64)
    n = np.asarray(normals, dtype=np.float64).copy()
    n[n[:, 2] < 0.0] *= -1.0
    albedo = terrain_albedo(zz, n, z_range)
    up = (0.5 + 0.5 * n[:, 2])[:, None]
    ambient = AMBIENT_GAIN * (
        np.array(GROUND_LIGHT_RGB) * (1.0 - up) + np.array(SKY_LIGHT_RGB) * up
    )
    facing = n @ np.array(_sun_direction())
    facing = np.abs(facing) if two_sided else np.maximum(facing, 0.0)
    sun = SUN_GAIN * np.array(SUN_RGB) * facing[:, None]
    rgb = np.clip(np.round(255.0 * albedo * (ambient + sun)), 0, 255)
    out = np.full((len(zz), 4), 255, dtype=np.uint8)
    out[:, :3] = rgb.astype(np.uint8)
    return out


def _translation(v: ArrayLike) -> Mat:
    m = np.eye(4)
    m[:3, 3] = np.asarray(v, dtype=np.float64)
    return m


class Renderer:
    """Draws a Surface and the walker(s) into the context's screen or into its own framebuffer.

    ``offscreen=False`` draws into ``ctx.screen`` (the glfw window's default framebuffer; call
    ``read_pixels`` before swapping buffers); ``offscreen=True`` draws into a framebuffer the
    renderer owns (sized by ``resize``), as for EGL standalone contexts, frames and benchmarks.
    ``lod`` (settable): level of detail for heightfield terrains; ``lod_error_px``: the largest
    screen error (pixels) a coarser chunk may show; ``cull``: frustum culling of chunks (on; off
    only for comparisons).
    """

    def __init__(
        self,
        ctx: moderngl.Context,
        surface: Surface,
        *,
        lod: bool = True,
        offscreen: bool = False,
        size: tuple[int, int] = (1280, 720),
    ) -> None:
        self.ctx = ctx
        self.lod = lod
        self.lod_error_px = LOD_MAX_ERROR_PX
        self.cull = True
        self.stats = FrameStats()
        self._offscreen = offscreen
        self._fbo: moderngl.Framebuffer | None = None
        self._size = (0, 0)
        self._read_buffer = np.empty((0, 0, 3), dtype=np.uint8)

        vertices = np.asarray(surface.vertices, dtype=np.float64)
        self.chunks = build_chunks(vertices, surface.faces, surface.vertex_normals)
        self._centre = self.chunks.centre
        lo, hi = vertices.min(axis=0), vertices.max(axis=0)
        self._diagonal = float(np.linalg.norm(hi - lo))
        self._z_range = (float(lo[2] - self._centre[2]), float(hi[2] - self._centre[2]))

        self._terrain_prog = program(ctx, "terrain.vert.glsl", "terrain.frag.glsl")
        self._object_prog = program(ctx, "object.vert.glsl", "object.frag.glsl")
        self._trail_prog = program(ctx, "trail.vert.glsl", "trail.frag.glsl")
        self._shadow_prog = program(ctx, "shadow.vert.glsl", "shadow.frag.glsl")
        colors = terrain_colors(
            self.chunks.vertices[:, 2],
            self.chunks.vertices[:, 3:6],
            self._z_range,
            two_sided=self.chunks.grid is None,
        )
        self._terrain = GpuTerrain(ctx, self.chunks, colors, self._terrain_prog)
        self._shadow_capacity = 0
        self._shadow_ibo: moderngl.Buffer | None = None
        self._shadow_vao: moderngl.VertexArray | None = None
        self._shadow_key: tuple[float, ...] = ()
        self._shadow_indices = 0

        walker = meshes.walker_mesh()
        self._walker_vbo = ctx.buffer(walker.tobytes())
        self._walker_vertices = len(walker)
        self._walker_vao = ctx.vertex_array(
            self._object_prog,
            [(self._walker_vbo, "3f 3f 1f", "in_position", "in_normal", "in_mark")],
        )
        self.crowd = CrowdDrawer(ctx)
        self._trail_capacity = 0
        self._trail_vbo: moderngl.Buffer | None = None
        self._trail_vao: moderngl.VertexArray | None = None

        self._set_common_uniforms()
        self.resize(*size)

    # ------------------------------------------------------------------ set-up

    def _set_common_uniforms(self) -> None:
        sun = _sun_direction()
        fog_distance = max(FOG_DIAGONALS * self._diagonal, 1.0)
        for prog in (self._terrain_prog, self._object_prog, *self.crowd.programs):
            _set(prog, "u_sun", sun)
            _set(prog, "u_sky", SKY_RGB)
            _set(prog, "u_fog_distance", fog_distance)
            _set(prog, "u_fog_max", FOG_MAX)
        t = self._terrain_prog
        offset = np.mod(self._centre[:2], GRID_SPACING_M)
        _set(t, "u_grid_offset", (float(offset[0]), float(offset[1])))
        _set(t, "u_grid_spacing", GRID_SPACING_M)
        _set(t, "u_grid_strength", GRID_STRENGTH)
        _set(self._shadow_prog, "u_shadow_strength", SHADOW_STRENGTH)
        for prog in (self._object_prog, *self.crowd.programs):
            _set(prog, "u_mark_color", MARK_RGB)
            _set(prog, "u_stripe_half_width", STRIPE_HALF_WIDTH)
        _set(self._trail_prog, "u_color", TRAIL_RGB)
        _set(self._trail_prog, "u_alpha_range", TRAIL_ALPHA_RANGE)

    @property
    def size(self) -> tuple[int, int]:
        """(width, height) of the viewport in pixels."""
        return self._size

    @property
    def centre(self) -> NDArray[np.float64]:
        """World position (3,) of the terrain's local origin (GPU positions are relative to it)."""
        return self._centre.copy()

    def resize(self, width: int, height: int) -> None:
        """Set the viewport (and the offscreen framebuffer) size; 0 x 0 is allowed."""
        width, height = max(0, int(width)), max(0, int(height))
        if (width, height) == self._size and (self._fbo is not None or not self._offscreen):
            return
        self._size = (width, height)
        if self._offscreen:
            if self._fbo is not None:
                for att in (*self._fbo.color_attachments, self._fbo.depth_attachment):
                    if att is not None:
                        att.release()
                self._fbo.release()
                self._fbo = None
            if width > 0 and height > 0:
                color = self.ctx.renderbuffer((width, height), components=4)
                depth = self.ctx.depth_renderbuffer((width, height))
                self._fbo = self.ctx.framebuffer(color_attachments=[color], depth_attachment=depth)

    def _target(self) -> moderngl.Framebuffer:
        if self._offscreen:
            assert self._fbo is not None
            return self._fbo
        return self.ctx.screen if self.ctx.screen is not None else self.ctx.detect_framebuffer()

    def projection(self, width: int | None = None, height: int | None = None) -> Mat:
        """A perspective projection for this terrain (near/far from its size), aspect width/height."""
        w = self._size[0] if width is None else width
        h = self._size[1] if height is None else height
        aspect = w / h if w > 0 and h > 0 else 1.0
        far = max(FAR_MIN_M, FAR_DIAGONALS * self._diagonal)
        return perspective(FOV_Y_RAD, aspect, NEAR_M, far)

    # ------------------------------------------------------------------ drawing

    def draw(
        self,
        view: Mat,
        proj: Mat,
        *,
        model: Mat,
        target: Mat | None = None,
        trail: NDArray[np.float64] | None = None,
        sphere_radius: float = 1.0,
        crowd_positions: NDArray[np.float64] | None = None,
        crowd_orientations: NDArray[np.float64] | None = None,
        crowd_radius: float | None = None,
        crowd_source: CrowdSource | None = None,
        eye: NDArray[np.float64] | None = None,
    ) -> None:
        """Clear to sky and draw one frame.

        view: (4, 4) camera_from_world; proj: (4, 4) clip_from_camera; model / target: (4, 4)
        world_from_body of the walker and of its target pose (the ghost; None: no ghost);
        trail: (N, 3) past centre positions (a ribbon on the ground; None or N < 2: none);
        sphere_radius (m): the sphere's centre is ``model``'s origin; crowd_positions (N, 3) /
        crowd_orientations (N, 4) (w, x, y, z): spheres with heading noses of ``crowd_radius``
        (default: sphere_radius), culled and drawn at a level of detail each (crowd_draw);
        crowd_source: instead of the two arrays, a function returning them, called only after the
        terrain and the walker are drawn (a crowd ticking on another thread meanwhile:
        ``crowd_tick.CrowdTicker.result``); eye (3,): camera position in world (default: from
        ``view``), for level of detail and fog.
        """
        width, height = self._size
        if width == 0 or height == 0:
            self.stats = FrameStats(chunks_total=self.chunks.chunks)
            return
        ctx = self.ctx
        fbo = self._target()
        fbo.use()
        fbo.viewport = (0, 0, width, height)
        fbo.depth_mask = True
        ctx.disable(moderngl.BLEND | moderngl.CULL_FACE)
        ctx.enable(moderngl.DEPTH_TEST)
        fbo.clear(*SKY_RGB, 1.0, depth=1.0)

        view = np.asarray(view, dtype=np.float64)
        proj = np.asarray(proj, dtype=np.float64)
        model = np.asarray(model, dtype=np.float64)
        world_from_local = _translation(self._centre)
        local_from_world = _translation(-self._centre)
        clip_from_local = proj @ view @ world_from_local
        clip_bytes = matrix_bytes(clip_from_local)
        eye_world = np.linalg.inv(view)[:3, 3] if eye is None else np.asarray(eye, np.float64)
        eye_local = tuple(float(v) for v in eye_world - self._centre)
        walker_local = model[:3, 3] - self._centre
        radius = float(sphere_radius)

        focal_px = float(proj[1, 1]) * height / 2.0
        # The crowd's pass (cull, levels, rows) runs on its own thread while the terrain is drawn.
        source = crowd_source
        if source is None and crowd_positions is not None and len(crowd_positions) > 0:
            arrays = (crowd_positions, crowd_orientations)
            source = lambda: arrays  # noqa: E731
        r_crowd = radius if crowd_radius is None else float(crowd_radius)
        if source is not None:
            self.crowd.start(source, self._centre, proj @ view, focal_px, r_crowd)

        # Terrain: culled chunks at their level of detail.
        level = select_levels(
            self.chunks,
            clip_from_local,
            eye_local,
            focal_px,
            walker_local,
            lod=self.lod,
            cull=self.cull,
            max_error_px=self.lod_error_px,
            full_detail_m=FULL_DETAIL_RADII * radius,
        )
        t = self._terrain_prog
        _set(t, "u_clip_from_local", clip_bytes)
        _set(t, "u_eye", eye_local)
        interiors, skirts = draw_ranges(self.chunks, level, eye_local)
        triangles = self._terrain.render(interiors, skirts, cull_back=self.chunks.grid is not None)
        self.stats = FrameStats(
            triangles=triangles,
            chunks=int(np.count_nonzero(level >= 0)),
            chunks_total=self.chunks.chunks,
        )

        self._draw_shadow(fbo, clip_from_local, clip_bytes, walker_local, radius)

        # Opaque objects: the walker and the crowd.
        scale = np.diag([radius, radius, radius, 1.0])
        o = self._object_prog
        _set(o, "u_clip_from_local", clip_bytes)
        _set(o, "u_eye", eye_local)
        ctx.enable(moderngl.CULL_FACE)
        self._draw_walker(local_from_world @ model @ scale, WALKER_RGB, 1.0)
        if source is not None:
            self.crowd.upload()
            self.crowd.draw(view @ world_from_local, proj, focal_px, r_crowd, eye_local)
            self.stats.crowd_levels = self.crowd.level_counts()

        # Translucent: the trail, then the ghost; they test depth but do not write it.
        ctx.enable(moderngl.BLEND)
        ctx.blend_func = moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA
        fbo.depth_mask = False
        if trail is not None and len(trail) >= 2:
            ctx.disable(moderngl.CULL_FACE)
            self._draw_trail(clip_bytes, np.asarray(trail, dtype=np.float64), radius)
            ctx.enable(moderngl.CULL_FACE)
        if target is not None and self._ghost_visible(
            model, np.asarray(target, np.float64), radius
        ):
            ghost_scale = np.diag([GHOST_SCALE, GHOST_SCALE, GHOST_SCALE, 1.0]) @ scale
            self._draw_walker(
                local_from_world @ np.asarray(target, np.float64) @ ghost_scale,
                GHOST_RGB,
                GHOST_ALPHA,
            )
        fbo.depth_mask = True
        ctx.disable(moderngl.BLEND | moderngl.CULL_FACE)

    def _draw_shadow(
        self,
        fbo: moderngl.Framebuffer,
        clip_from_local: Mat,
        clip_bytes: bytes,
        walker_local: NDArray[np.float64],
        radius: float,
    ) -> None:
        """The blob shadow: the terrain triangles under the walker drawn again, multiplying the
        colour, inside a scissor box around the shadow (so big triangles cost little)."""
        half = SHADOW_EXTENT_RADII * radius
        key = (*walker_local.tolist(), radius)
        if key != self._shadow_key:
            faces = faces_near(self.chunks, walker_local[:2], half).reshape(-1)
            self._shadow_key, self._shadow_indices = key, len(faces)
            if len(faces) > self._shadow_capacity:
                if self._shadow_vao is not None and self._shadow_ibo is not None:
                    self._shadow_vao.release()
                    self._shadow_ibo.release()
                self._shadow_capacity = max(len(faces), 2 * self._shadow_capacity)
                self._shadow_ibo = self.ctx.buffer(reserve=4 * self._shadow_capacity, dynamic=True)
                self._shadow_vao = self.ctx.vertex_array(
                    self._shadow_prog,
                    [(self._terrain.vertex_buffer, "3f 4x", "in_position")],
                    self._shadow_ibo,
                    index_element_size=4,
                )
            if len(faces):
                assert self._shadow_ibo is not None
                self._shadow_ibo.write(faces.tobytes())
        if self._shadow_indices == 0 or self._shadow_vao is None:
            return
        # Scissor: the screen box of the shadow's 3-D box (the whole view if it reaches behind
        # the eye).
        feet = walker_local[2] - radius
        corners = np.array(
            [
                [walker_local[0] + sx * half, walker_local[1] + sy * half, feet + sz * half, 1.0]
                for sx in (-1, 1)
                for sy in (-1, 1)
                for sz in (-1, 1)
            ]
        )
        clip = corners @ clip_from_local.T
        width, height = self._size
        scissor: tuple[int, int, int, int] | None = None
        if np.all(clip[:, 3] > 0.0):
            ndc = clip[:, :2] / clip[:, 3:4]
            x0, y0 = np.floor((ndc.min(axis=0) + 1.0) / 2.0 * (width, height)) - 1
            x1, y1 = np.ceil((ndc.max(axis=0) + 1.0) / 2.0 * (width, height)) + 1
            x0, x1 = int(max(0, x0)), int(min(width, x1))
            y0, y1 = int(max(0, y0)), int(min(height, y1))
            if x1 <= x0 or y1 <= y0:
                return
            scissor = (x0, y0, x1 - x0, y1 - y0)
        s = self._shadow_prog
        _set(s, "u_clip_from_local", clip_bytes)
        _set(s, "u_walker", tuple(float(v) for v in walker_local))
        _set(s, "u_walker_radius", radius)
        ctx = self.ctx
        ctx.enable(moderngl.BLEND)
        ctx.blend_func = moderngl.ZERO, moderngl.SRC_COLOR  # colour = colour · shadow multiplier
        ctx.depth_func = "<="
        ctx.polygon_offset = SHADOW_POLYGON_OFFSET
        fbo.depth_mask = False
        fbo.scissor = scissor  # type: ignore[assignment]  # None (whole view) is allowed
        self._shadow_vao.render(moderngl.TRIANGLES, vertices=self._shadow_indices)
        fbo.scissor = None  # type: ignore[assignment]
        fbo.depth_mask = True
        ctx.polygon_offset = (0.0, 0.0)
        ctx.depth_func = "<"
        ctx.disable(moderngl.BLEND)

    @staticmethod
    def _ghost_visible(model: Mat, target: Mat, radius: float) -> bool:
        offset = float(np.linalg.norm(target[:3, 3] - model[:3, 3]))
        r = model[:3, :3].T @ target[:3, :3]
        angle = math.acos(max(-1.0, min(1.0, (float(np.trace(r)) - 1.0) / 2.0)))
        return offset > GHOST_MIN_OFFSET_RADII * radius or angle > GHOST_MIN_ANGLE_RAD

    def _draw_walker(
        self, local_from_body: Mat, color: tuple[float, float, float], alpha: float
    ) -> None:
        o = self._object_prog
        _set(o, "u_local_from_body", matrix_bytes(local_from_body))
        _set(o, "u_color", color)
        _set(o, "u_alpha", alpha)
        self._walker_vao.render(moderngl.TRIANGLES, vertices=self._walker_vertices)

    def _draw_trail(self, clip_bytes: bytes, trail: NDArray[np.float64], radius: float) -> None:
        # The centres are one radius above the ground: lay the ribbon just above the ground.
        ground = trail - np.array([0.0, 0.0, radius * (1.0 - TRAIL_LIFT_RADII)]) - self._centre
        ribbon = meshes.trail_ribbon(ground, TRAIL_HALF_WIDTH_RADII * radius)
        if len(ribbon) < 4:
            return
        if len(ribbon) > self._trail_capacity:
            if self._trail_vao is not None and self._trail_vbo is not None:
                self._trail_vao.release()
                self._trail_vbo.release()
            self._trail_capacity = max(len(ribbon), 2 * self._trail_capacity)
            self._trail_vbo = self.ctx.buffer(reserve=self._trail_capacity * 4 * 4, dynamic=True)
            self._trail_vao = self.ctx.vertex_array(
                self._trail_prog, [(self._trail_vbo, "3f 1f", "in_position", "in_age")]
            )
        assert self._trail_vbo is not None and self._trail_vao is not None
        self._trail_vbo.write(ribbon.tobytes())
        _set(self._trail_prog, "u_clip_from_local", clip_bytes)
        self._trail_vao.render(moderngl.TRIANGLE_STRIP, vertices=len(ribbon))

    def read_pixels(self, out: NDArray[np.uint8] | None = None) -> NDArray[np.uint8]:
        """The framebuffer drawn into, as (H, W, 3) uint8 RGB, top row first.

        out: an (H, W, 3) uint8 array to fill and return instead of a new one (a caller reading
        every frame then allocates nothing per frame).
        """
        width, height = self._size
        if out is not None and out.shape != (height, width, 3):
            raise ValueError(f"read_pixels: out has shape {out.shape}, need {(height, width, 3)}")
        if width == 0 or height == 0:
            return np.zeros((height, width, 3), dtype=np.uint8) if out is None else out
        # Into a kept buffer (no new bytes object per frame), then flip rows: GL's first row is
        # the bottom one.
        if self._read_buffer.shape != (height, width, 3):
            self._read_buffer = np.empty((height, width, 3), dtype=np.uint8)
        self._target().read_into(
            self._read_buffer, viewport=(0, 0, width, height), components=3, alignment=1
        )
        if out is None:
            return self._read_buffer[::-1].copy()
        np.copyto(out, self._read_buffer[::-1])
        return out

    def release(self) -> None:
        """Free the GPU objects (the context stays)."""
        self._terrain.release()
        self.crowd.release()
        for obj in (
            self._walker_vao,
            self._walker_vbo,
            self._trail_vao,
            self._trail_vbo,
            self._shadow_vao,
            self._shadow_ibo,
        ):
            if obj is not None:
                obj.release()
        for prog in (
            self._terrain_prog,
            self._object_prog,
            self._trail_prog,
            self._shadow_prog,
        ):
            prog.release()
        self.resize(0, 0)
