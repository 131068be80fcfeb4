"""The crowd on the GPU: one pass over the walkers and one float32 buffer per frame, four draw calls.

Per frame (``start``, then ``upload``): :class:`~surfwalk.viewer.crowd_lod.CrowdLod` culls the
walkers to the view, gives each a level by its size on screen and writes the drawn ones' rows
(``INSTANCE_FLOATS`` float32: centre in the renderer's local frame, quaternion w, x, y, z, the
walker's index for its colour) level by level, in one pass; each level's rows are written as they
are into its part of one buffer (finest level first; a big crowd's pass runs in chunks, one per
core, each level one write per chunk). ``draw`` then makes one draw call per level, each reading its
part of that buffer: the full walker mesh instanced, the coarse one instanced, one point sprite per
far walker (shaded as the sphere) and one round dot per walker only a few pixels across.
No Python runs per walker.

The pass runs on the drawer's own thread (no GL there): ``start`` hands it the frame's view and a
source of the crowd's arrays (which may first wait for a crowd still ticking on another thread,
``crowd_tick``), the renderer draws the terrain meanwhile, and ``upload`` waits for the pass and
writes the buffer on the GL thread.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from concurrent.futures import Future, ThreadPoolExecutor
from typing import Any

import moderngl
import numpy as np
from numpy.typing import NDArray

from surfwalk.viewer import meshes
from surfwalk.viewer.crowd_lod import INSTANCE_FLOATS, LEVELS, CrowdLod
from surfwalk.viewer.gl import matrix_bytes, program, set_uniform

_STRIDE = 4 * INSTANCE_FLOATS
#: The per-walker attributes in a buffer row: (name, format, byte offset).
_INSTANCE_ATTRIBUTES = (("in_offset", "3f", 0), ("in_quat", "4f", 12), ("in_index", "1f", 28))
#: A crowd's (n, 3) centres and (n, 4) orientations (or None), asked for when the pass runs.
CrowdSource = Callable[[], tuple[NDArray[np.float64], NDArray[np.float64] | None]]
#: The buffer starts with room for this many walkers and doubles when a frame needs more.
MIN_CAPACITY = 1024


class CrowdDrawer:
    """Draws a crowd of spheres with heading noses at four levels of detail (see the module).

    ``start(...)`` and ``upload()`` once per frame, then ``draw(...)``; ``counts`` holds the walkers
    drawn per level (``LEVELS`` order) and ``culled`` those outside the view, for the last upload.
    Timings of the last frame (s): ``pass_s`` the pass on its thread (without waiting for the
    source), ``upload_s`` how long ``upload()`` held up its caller (waiting, then the buffer
    writes), ``write_s`` the buffer writes alone.
    """

    def __init__(self, ctx: moderngl.Context) -> None:
        self.ctx = ctx
        self.lod = CrowdLod()
        self.counts = np.zeros(len(LEVELS), dtype=np.int64)
        self.culled = 0
        self.pass_s = self.upload_s = self.write_s = 0.0
        self._executor = ThreadPoolExecutor(1, thread_name_prefix="surfwalk-crowd-pass")
        self._pending: Future[NDArray[np.int64]] | None = None
        self._mesh_prog = program(ctx, "crowd.vert.glsl", "crowd.frag.glsl")
        self._sprite_prog = program(ctx, "crowd_sprite.vert.glsl", "crowd_sprite.frag.glsl")
        self._dot_prog = program(ctx, "crowd_dot.vert.glsl", "crowd_dot.frag.glsl")
        nose = (meshes.NOSE_BASE_X, meshes.NOSE_BASE_RADIUS, meshes.NOSE_TIP_X)
        set_uniform(self._sprite_prog, "u_nose", nose)
        self._locations = {
            name: _location(self._mesh_prog, name) for name, _, _ in _INSTANCE_ATTRIBUTES
        }
        self._meshes: list[tuple[moderngl.Buffer, moderngl.Buffer, moderngl.VertexArray, int]] = []
        for shape in (meshes.CROWD_SPHERE_MESH, meshes.CROWD_LOW_MESH):
            vertices, indices = meshes.indexed_walker_mesh(*shape)
            vbo, ibo = ctx.buffer(vertices.tobytes()), ctx.buffer(indices.tobytes())
            vao = ctx.vertex_array(
                self._mesh_prog,
                [(vbo, "3f 3f 1f", "in_position", "in_normal", "in_mark")],
                ibo,
                index_element_size=4,
            )
            self._meshes.append((vbo, ibo, vao, len(indices)))
        self._capacity = 0
        self._buffer: moderngl.Buffer | None = None
        self._sprite_vao: moderngl.VertexArray | None = None
        self._dot_vao: moderngl.VertexArray | None = None

    @property
    def programs(self) -> tuple[moderngl.Program, ...]:
        """The shader programs (the renderer sets the shared lighting uniforms on them)."""
        return (self._mesh_prog, self._sprite_prog, self._dot_prog)

    def level_counts(self) -> dict[str, int]:
        """Walkers drawn per level in the last upload, and the culled ones: {name: count}."""
        return {**dict(zip(LEVELS, self.counts.tolist(), strict=True)), "culled": self.culled}

    def _reserve(self, n: int) -> None:
        """Room for n walkers in the buffer (grown by doubling)."""
        if n <= self._capacity:
            return
        for obj in (self._sprite_vao, self._dot_vao, self._buffer):
            if obj is not None:
                obj.release()
        capacity = self._capacity = max(n, MIN_CAPACITY, 2 * self._capacity)
        self._buffer = self.ctx.buffer(reserve=capacity * _STRIDE, dynamic=True)
        self._sprite_vao = self.ctx.vertex_array(
            self._sprite_prog,
            [(self._buffer, "3f 4f 1f", "in_offset", "in_quat", "in_index")],
        )
        self._dot_vao = self.ctx.vertex_array(
            self._dot_prog, [(self._buffer, "3f 16x 1f", "in_offset", "in_index")]
        )

    def start(
        self,
        source: CrowdSource,
        centre: NDArray[np.float64],
        clip_from_world: NDArray[np.float64],
        focal_px: float,
        radius: float,
    ) -> None:
        """Begin this frame's pass on the drawer's thread: ``source()`` gives the walkers'
        positions (n, 3) world and orientations (n, 4) (w, x, y, z; None: all facing +x), which
        are classified for ``clip_from_world`` (4, 4) and packed with centres relative to
        ``centre`` (3,) (the renderer's local origin). ``focal_px``: pixels per unit of
        y / distance; ``radius``: the spheres' radius (m). Nothing may change the arrays until
        ``upload()`` returns."""
        self.wait()
        m = np.array(clip_from_world, dtype=np.float64)
        origin = np.array(centre, dtype=np.float64)
        self._pending = self._executor.submit(self._pass, source, origin, m, focal_px, radius)

    def _pass(
        self,
        source: CrowdSource,
        origin: NDArray[np.float64],
        m: NDArray[np.float64],
        focal_px: float,
        radius: float,
    ) -> NDArray[np.int64]:
        positions, orientations = source()
        t0 = time.perf_counter()
        counts = self.lod.select(positions, orientations, origin, m, focal_px, radius)
        self.pass_s = time.perf_counter() - t0
        return counts

    def wait(self) -> NDArray[np.int64] | None:
        """The counts of the pass begun by ``start`` once it is done (re-raising its error), or
        None when none is pending."""
        pending, self._pending = self._pending, None
        return None if pending is None else pending.result()

    def upload(self) -> None:
        """Wait for the pass begun by ``start`` and write the drawn walkers' rows to the buffer."""
        t0 = time.perf_counter()
        counts = self.wait()
        t1 = time.perf_counter()
        if counts is not None:
            self._write(counts)
        t2 = time.perf_counter()
        self.upload_s, self.write_s = t2 - t0, t2 - t1

    def _write(self, counts: NDArray[np.int64]) -> None:
        lod = self.lod
        self.counts = counts.copy()
        k = int(counts.sum())
        self.culled = len(lod.levels) - k
        if k == 0:
            return
        self._reserve(k)
        assert self._buffer is not None
        row = 0
        for level in range(len(LEVELS)):
            for segment in lod.segments(level):
                self._buffer.write(segment, offset=row * _STRIDE)
                row += len(segment)

    def draw(
        self,
        view_from_local: NDArray[np.float64],
        clip_from_view: NDArray[np.float64],
        focal_px: float,
        radius: float,
        eye_local: tuple[float, ...],
    ) -> None:
        """The walkers of the last upload (``view_from_local`` / ``clip_from_view``: (4, 4), the
        local frame being the upload's ``centre``; ``eye_local``: the eye in that frame): one
        draw call per level that has any."""
        if not self.counts.any() or self._sprite_vao is None or self._dot_vao is None:
            return
        clip_from_local = np.asarray(clip_from_view) @ np.asarray(view_from_local)
        for prog in self.programs:
            set_uniform(prog, "u_eye", eye_local)
        m = self._mesh_prog
        set_uniform(m, "u_clip_from_local", matrix_bytes(clip_from_local))
        set_uniform(m, "u_radius", float(radius))
        first = 0
        for (_, _, vao, indices), count in zip(self._meshes, self.counts[:2].tolist(), strict=True):
            if count:
                self._bind_instances(vao, first)
                vao.render(moderngl.TRIANGLES, vertices=indices, instances=count)
            first += count
        local_from_view = np.asarray(view_from_local, np.float64)[:3, :3].T
        self.ctx.enable(moderngl.PROGRAM_POINT_SIZE)
        for prog, vao, count in (
            (self._sprite_prog, self._sprite_vao, int(self.counts[2])),
            (self._dot_prog, self._dot_vao, int(self.counts[3])),
        ):
            if count:
                set_uniform(prog, "u_view_from_local", matrix_bytes(view_from_local))
                set_uniform(prog, "u_clip_from_view", matrix_bytes(clip_from_view))
                set_uniform(prog, "u_radius", float(radius))
                set_uniform(prog, "u_focal_px", float(focal_px))
                # A mat3 is column-major too: the rows of the transpose are its columns.
                set_uniform(
                    prog, "u_local_from_view", local_from_view.T.astype(np.float32).tobytes()
                )
                vao.render(moderngl.POINTS, vertices=count, first=first)
            first += count
        self.ctx.disable(moderngl.PROGRAM_POINT_SIZE)

    def _bind_instances(self, vao: moderngl.VertexArray, first: int) -> None:
        """Point ``vao``'s per-instance attributes at the buffer's walkers from row ``first`` on."""
        base = first * _STRIDE
        assert self._buffer is not None
        for name, fmt, offset in _INSTANCE_ATTRIBUTES:
            location = self._locations[name]
            vao.bind(
                location, "f", self._buffer, fmt, offset=base + offset, stride=_STRIDE, divisor=1
            )

    def release(self) -> None:
        """Free the GPU objects (after the pending pass, if any; its thread ends)."""
        try:
            self.wait()
        finally:
            self._executor.shutdown()
        objects: list[Any] = [self._buffer, self._sprite_vao, self._dot_vao]
        for vbo, ibo, vao, _ in self._meshes:
            objects += [vao, vbo, ibo]
        for obj in objects:
            if obj is not None:
                obj.release()
        for prog in self.programs:
            prog.release()


def _location(prog: moderngl.Program, name: str) -> int:
    """The location of vertex attribute ``name`` of ``prog``."""
    attribute = prog[name]
    assert isinstance(attribute, moderngl.Attribute)
    return int(attribute.location)
