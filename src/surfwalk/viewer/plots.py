"""The lab's live plots (key P): the last seconds of v, speed, lag, height over ground and frame
time, one line per walker in its colour, drawn with OpenGL lines (no matplotlib per frame).

``layout`` and ``plot_vertices`` are plain numpy (tested without a window); ``Plots`` uploads the
vertices into one buffer and draws each plot's background and lines. Axis ranges are rounded up
to 1, 2 or 5 x 10^k so the labels (drawn by the HUD) change rarely.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import cast

import moderngl
import numpy as np
from numpy.typing import NDArray

from surfwalk.viewer.gl import program
from surfwalk.viewer.lab import HISTORY_S, SERIES, V_HISTORY_S, History

Vec = NDArray[np.float64]

#: Size of one plot, the gap between plots and their distance from the window's right edge and
#: top (pixels at content scale 1).
PLOT_SIZE_PX = (330, 64)
PLOT_GAP_PX = 22
PLOT_MARGIN_PX = 10
#: A line has at most one point per this many pixels: the largest sample of each bin (spikes of
#: speed, lag and frame time stay visible); a software rasteriser pays per line segment.
PLOT_BIN_PX = 3
#: Plot background (RGBA 0..1) and the frame-time line's colour.
PLOT_BACKGROUND_RGBA = (0.0, 0.0, 0.0, 0.55)
FRAME_TIME_RGB = (1.0, 1.0, 1.0)
#: Titles, in panel order: the walkers' SERIES, then the frame time.
TITLES: tuple[str, ...] = (
    *(f"{name} ({unit})" if unit else name for name, unit in SERIES),
    "frame time (ms)",
)


def nice_ceiling(x: float) -> float:
    """The smallest 1, 2 or 5 x 10^k >= x (x > 0); 1 for x <= 0 or not finite."""
    if not (math.isfinite(x) and x > 0.0):
        return 1.0
    k = math.floor(math.log10(x))
    for m in (1.0, 2.0, 5.0, 10.0):
        if m * 10.0**k >= x * (1.0 - 1e-12):
            return m * 10.0**k
    return 10.0 ** (k + 1)


@dataclass(frozen=True)
class Rect:
    """A plot's rectangle in framebuffer pixels, origin top-left."""

    left: float
    top: float
    width: float
    height: float


def layout(framebuffer: tuple[int, int], scale: float = 1.0) -> list[Rect]:
    """One Rect per plot (TITLES order), stacked down the right edge of the framebuffer."""
    w, h = PLOT_SIZE_PX[0] * scale, PLOT_SIZE_PX[1] * scale
    gap, margin = PLOT_GAP_PX * scale, PLOT_MARGIN_PX * scale
    left = framebuffer[0] - margin - w
    return [Rect(left, margin + gap + k * (h + gap), w, h) for k in range(len(TITLES))]


@dataclass
class PlotLines:
    """What one frame of plots draws: the vertices (N, 2) of every line, each line's
    (first, count, rgb), the plot ranges (lo, hi) per plot, and the rectangles."""

    vertices: NDArray[np.float32]
    lines: list[tuple[int, int, tuple[float, float, float]]]
    ranges: list[tuple[float, float]]
    rects: list[Rect]


def _range(values: Sequence[Vec], k: int) -> tuple[float, float]:
    """The plot range of series ``k`` (v: [0, 1]; height: around its values; else [0, nice])."""
    finite = [v[np.isfinite(v)] for v in values]
    finite = [v for v in finite if len(v)]
    if k == 0:
        return 0.0, 1.0
    if not finite:
        return 0.0, 1.0
    lo = min(float(v.min()) for v in finite)
    hi = max(float(v.max()) for v in finite)
    if SERIES[min(k, len(SERIES) - 1)][0] == "height" and k < len(SERIES):
        span = nice_ceiling(max(hi - lo, 1e-3))
        base = math.floor(lo / span) * span
        return base, base + 2.0 * span if hi > base + span else base + span
    return 0.0, nice_ceiling(hi)


def plot_vertices(
    history: History,
    colors: Sequence[tuple[float, float, float]],
    now: float,
    rects: Sequence[Rect],
) -> PlotLines:
    """The lines of every plot for the window of HISTORY_S seconds ending at ``now`` (s)."""
    chunks: list[NDArray[np.float64]] = []
    lines: list[tuple[int, int, tuple[float, float, float]]] = []
    ranges: list[tuple[float, float]] = []
    first = 0
    for k, rect in enumerate(rects):
        seconds = V_HISTORY_S if k == 0 else HISTORY_S
        t0 = now - seconds
        bins = max(2, int(rect.width // PLOT_BIN_PX))
        if k < len(SERIES):
            data = [history.series(w, k, now) for w in range(history.walkers)]
            rgbs = list(colors)
        else:
            data = [history.frames(now)]
            rgbs = [FRAME_TIME_RGB]
        lo, hi = _range([v for _, v in data], k)
        ranges.append((lo, hi))
        for (t, v), rgb in zip(data, rgbs, strict=True):
            ok = np.isfinite(v)
            if np.count_nonzero(ok) < 2:
                continue
            tb, vb = _decimate(t[ok], v[ok], t0, seconds, bins)
            x = rect.left + (tb - t0) / seconds * rect.width
            frac = np.clip((vb - lo) / (hi - lo), 0.0, 1.0)
            y = rect.top + rect.height - frac * rect.height
            chunks.append(np.column_stack((x, y)))
            lines.append((first, len(x), rgb))
            first += len(x)
    verts = np.concatenate(chunks) if chunks else np.zeros((0, 2))
    return PlotLines(verts.astype(np.float32), lines, ranges, list(rects))


def _decimate(t: Vec, v: Vec, t0: float, seconds: float, bins: int) -> tuple[Vec, Vec]:
    """At most one sample per time bin: the largest of the bin, at its own time (in order)."""
    if len(t) <= bins:
        return t, v
    b = np.clip(((t - t0) / seconds * bins).astype(np.int64), 0, bins - 1)
    # the largest per bin: sort by (bin, value) and keep the last of each bin
    order = np.lexsort((v, b))
    last = np.r_[b[order][1:] != b[order][:-1], True]
    keep = np.sort(order[last])
    return t[keep], v[keep]


def range_label(title: str, lo: float, hi: float) -> str:
    """'speed (m/s)  0 - 10'."""
    return f"{title}  {lo:g} - {hi:g}"


def _quad(r: Rect) -> list[tuple[float, float]]:
    """Two triangles covering ``r``."""
    x0, y0, x1, y1 = r.left, r.top, r.left + r.width, r.top + r.height
    return [(x0, y0), (x1, y0), (x0, y1), (x1, y0), (x1, y1), (x0, y1)]


class Plots:
    """Draws PlotLines over the current framebuffer (blending on, depth test off)."""

    #: Vertex buffer capacity (vertices) at first; it doubles when a frame needs more.
    INITIAL_CAPACITY = 8192

    def __init__(self, ctx: moderngl.Context) -> None:
        self.ctx = ctx
        self.program = program(ctx, "plot.vert.glsl", "plot.frag.glsl")
        self._capacity = 0
        self._vbo: moderngl.Buffer | None = None
        self._vao: moderngl.VertexArray | None = None
        self._ensure(self.INITIAL_CAPACITY)

    def _ensure(self, n: int) -> None:
        if n <= self._capacity:
            return
        if self._vao is not None and self._vbo is not None:
            self._vao.release()
            self._vbo.release()
        self._capacity = max(n, 2 * self._capacity)
        self._vbo = self.ctx.buffer(reserve=self._capacity * 8)
        self._vao = self.ctx.vertex_array(self.program, [(self._vbo, "2f", "in_px")])

    def _set(self, name: str, value: object) -> None:
        cast(moderngl.Uniform, self.program[name]).value = value

    def draw(self, lines: PlotLines, framebuffer: tuple[int, int]) -> None:
        """The backgrounds, then every line, into a framebuffer of this size (pixels)."""
        backgrounds = np.array(
            [_quad(r) for r in lines.rects],
            dtype=np.float32,
        ).reshape(-1, 2)
        n_bg = len(backgrounds)
        self._ensure(n_bg + len(lines.vertices))
        assert self._vbo is not None and self._vao is not None
        self._vbo.write(backgrounds.tobytes())
        self._vbo.write(lines.vertices.tobytes(), offset=n_bg * 8)
        with self.ctx.scope(self.ctx.fbo, enable_only=moderngl.BLEND):
            self.ctx.blend_func = moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA
            self.ctx.viewport = (0, 0, *framebuffer)
            self._set("viewport_px", (float(framebuffer[0]), float(framebuffer[1])))
            self._set("color", PLOT_BACKGROUND_RGBA)
            self._vao.render(moderngl.TRIANGLES, vertices=n_bg)
            for first, count, rgb in lines.lines:
                self._set("color", (*rgb, 1.0))
                self._vao.render(moderngl.LINE_STRIP, vertices=count, first=n_bg + first)

    def release(self) -> None:
        """Free the GPU objects."""
        if self._vao is not None and self._vbo is not None:
            self._vao.release()
            self._vbo.release()
        self.program.release()
