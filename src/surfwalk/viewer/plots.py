"""The lab's live plots (key P): the last seconds of v, speed, lag, height over ground and frame
time, one line per walker in its colour, drawn with OpenGL lines (no matplotlib per frame).

``layout`` and ``plot_vertices`` need no window (tested without one): every line of every plot
as points with their colours and the index pairs of the segments to draw (both ends sampled),
from the History's already binned rings in one compiled pass (viewer/plot_lines.py). ``Plots``
writes them into one vertex and one index buffer per frame and draws all the lines in one
indexed call, each point shaded once (the backgrounds, in a buffer written when the layout
changes, in another).
Axis ranges are rounded up to 1, 2 or 5 x 10^k so the labels (drawn by the HUD) change rarely.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from dataclasses import dataclass

import moderngl
import numpy as np
from numpy.typing import NDArray

from surfwalk.viewer.gl import program, set_uniform
from surfwalk.viewer.lab import HISTORY_S, SERIES, V_HISTORY_S, History
from surfwalk.viewer.plot_lines import (
    RANGE_AROUND,
    RANGE_FROM_ZERO,
    RANGE_UNIT,
    fill_lines,
)

Vec = NDArray[np.float64]

#: Size of one plot, the gap between plots and their distance from the window's right edge and
#: top (pixels at content scale 1).
PLOT_SIZE_PX = (330, 64)
PLOT_GAP_PX = 22
PLOT_MARGIN_PX = 10
#: Plot background (RGBA 0..1) and the frame-time line's colour.
PLOT_BACKGROUND_RGBA = (0.0, 0.0, 0.0, 0.55)
FRAME_TIME_RGB = (1.0, 1.0, 1.0)
#: Titles, in panel order: the walkers' SERIES, then the frame time.
TITLES: tuple[str, ...] = (
    *(f"{name} ({unit})" if unit else name for name, unit in SERIES),
    "frame time (ms)",
)
#: Floats per plot vertex: x, y (framebuffer pixels, origin top-left), RGBA.
VERTEX_FLOATS = 6


@dataclass(frozen=True)
class Rect:
    """A plot's rectangle in framebuffer pixels, origin top-left."""

    left: float
    top: float
    width: float
    height: float


@functools.lru_cache(maxsize=8)
def layout(framebuffer: tuple[int, int], scale: float = 1.0) -> tuple[Rect, ...]:
    """One Rect per plot (TITLES order), stacked down the right edge of the framebuffer (the
    same tuple for the same arguments: the frame's plots find their cached rows by it)."""
    w, h = PLOT_SIZE_PX[0] * scale, PLOT_SIZE_PX[1] * scale
    gap, margin = PLOT_GAP_PX * scale, PLOT_MARGIN_PX * scale
    left = framebuffer[0] - margin - w
    return tuple(Rect(left, margin + gap + k * (h + gap), w, h) for k in range(len(TITLES)))


@dataclass
class PlotLines:
    """What one frame of plots draws: the points (N, VERTEX_FLOATS) float32, the line segments
    as index pairs into them (M, 2) uint32 (GL_LINES), the plot ranges (lo, hi) per plot, and the
    rectangles."""

    points: NDArray[np.float32]
    segments: NDArray[np.uint32]
    ranges: list[tuple[float, float]]
    rects: list[Rect]

    def segment_vertices(self) -> NDArray[np.float32]:
        """(M, 2, VERTEX_FLOATS): both ends of every segment."""
        return self.points[self.segments]


#: Per plot (TITLES order), the kind of its range: v [0, 1], height around its values, the others
#: from 0 (plot_lines.RANGE_*).
RANGE_KINDS = np.array(
    [
        RANGE_UNIT,
        *(RANGE_AROUND if name == "height" else RANGE_FROM_ZERO for name, _ in SERIES[1:]),
        RANGE_FROM_ZERO,
    ]
)


@functools.lru_cache(maxsize=8)
def _rows(
    walkers: int, rects: tuple[Rect, ...], colors: tuple[tuple[float, float, float], ...]
) -> tuple[NDArray[np.int64], Vec, NDArray[np.float32]]:
    """Per History row (plot order): its plot, its (right, px per s, bottom, height) and its
    colour (RGBA float32)."""
    counts = [walkers] * len(SERIES) + [1]
    plot = np.repeat(np.arange(len(counts)), counts)
    seconds = np.array([V_HISTORY_S] + [HISTORY_S] * (len(counts) - 1))[plot]
    geometry = np.array([(r.left + r.width, r.width, r.top + r.height, r.height) for r in rects])[
        plot
    ]
    geometry[:, 1] /= seconds
    rgba = np.array([(*c, 1.0) for c in (*(colors * len(SERIES)), FRAME_TIME_RGB)], np.float32)
    return plot, geometry, rgba


def plot_vertices(
    history: History,
    colors: Sequence[tuple[float, float, float]],
    now: float,
    rects: Sequence[Rect],
) -> PlotLines:
    """The lines of every plot for the windows ending at ``now`` (s): one per walker and series
    in its colour (``colors``, one per walker), and the frame time."""
    plot, geometry, rgba = _rows(history.walkers, tuple(rects), tuple(colors))
    rows, size = history.t.shape
    ranges = np.empty((len(TITLES), 2))
    points = np.empty((rows * size, VERTEX_FLOATS), np.float32)
    segments = np.empty((rows * (size - 1), 2), np.uint32)
    n = fill_lines(
        history.t, history.v, history.heads, history.seconds, now, plot, RANGE_KINDS,
        geometry, rgba, ranges, points, segments,
    )  # fmt: skip
    return PlotLines(points, segments[:n], [(lo, hi) for lo, hi in ranges.tolist()], list(rects))


def range_label(title: str, lo: float, hi: float) -> str:
    """'speed (m/s)  0 - 10'."""
    return f"{title}  {lo:g} - {hi:g}"


def _quad(r: Rect) -> list[tuple[float, float]]:
    """Two triangles covering ``r``."""
    x0, y0, x1, y1 = r.left, r.top, r.left + r.width, r.top + r.height
    return [(x0, y0), (x1, y0), (x0, y1), (x1, y0), (x1, y1), (x0, y1)]


class Plots:
    """Draws PlotLines over the current framebuffer (blending on, depth test off): the
    backgrounds, then every line in one draw call."""

    #: Line buffers' capacity (points, and segments) at first; it doubles when a frame needs more.
    INITIAL_CAPACITY = 8192

    def __init__(self, ctx: moderngl.Context) -> None:
        self.ctx = ctx
        self.program = program(ctx, "plot.vert.glsl", "plot.frag.glsl")
        self._capacity = 0
        self._vbo: moderngl.Buffer | None = None
        self._ibo: moderngl.Buffer | None = None
        self._vao: moderngl.VertexArray | None = None
        self._ensure(self.INITIAL_CAPACITY)
        bg = len(TITLES) * 6
        self._bg_vbo = ctx.buffer(reserve=bg * VERTEX_FLOATS * 4)
        self._bg_vao = self._vertex_array(self._bg_vbo)
        self._bg_rects: list[Rect] = []

    def _vertex_array(
        self, vbo: moderngl.Buffer, ibo: moderngl.Buffer | None = None
    ) -> moderngl.VertexArray:
        content = [(vbo, "2f 4f", "in_px", "in_color")]
        return self.ctx.vertex_array(self.program, content, ibo, index_element_size=4)

    def _release_lines(self) -> None:
        for obj in (self._vao, self._vbo, self._ibo):
            if obj is not None:
                obj.release()

    def _ensure(self, n: int) -> None:
        """Room for ``n`` points and ``n`` segments."""
        if n <= self._capacity:
            return
        self._release_lines()
        self._capacity = max(n, 2 * self._capacity)
        self._vbo = self.ctx.buffer(reserve=self._capacity * VERTEX_FLOATS * 4)
        self._ibo = self.ctx.buffer(reserve=self._capacity * 2 * 4)
        self._vao = self._vertex_array(self._vbo, self._ibo)

    def draw(self, lines: PlotLines, framebuffer: tuple[int, int]) -> None:
        """The backgrounds, then every line, into a framebuffer of this size (pixels)."""
        if lines.rects != self._bg_rects:
            quads = np.array([_quad(r) for r in lines.rects], dtype=np.float64).reshape(-1, 2)
            bg = np.empty((len(quads), VERTEX_FLOATS), dtype=np.float32)
            bg[:, :2], bg[:, 2:] = quads, PLOT_BACKGROUND_RGBA
            self._bg_vbo.write(bg.tobytes())
            self._bg_rects = list(lines.rects)
        n = len(lines.segments)
        self._ensure(max(len(lines.points), n))
        assert self._vbo is not None and self._ibo is not None and self._vao is not None
        if n:
            self._vbo.write(lines.points)
            self._ibo.write(lines.segments)
        with self.ctx.scope(self.ctx.fbo, enable_only=moderngl.BLEND):
            self.ctx.blend_func = moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA
            self.ctx.viewport = (0, 0, *framebuffer)
            set_uniform(self.program, "viewport_px", (float(framebuffer[0]), float(framebuffer[1])))
            self._bg_vao.render(moderngl.TRIANGLES, vertices=6 * len(self._bg_rects))
            if n:
                self._vao.render(moderngl.LINES, vertices=2 * n)

    def release(self) -> None:
        """Free the GPU objects."""
        self._release_lines()
        self._bg_vao.release()
        self._bg_vbo.release()
        self.program.release()
