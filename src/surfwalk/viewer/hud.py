"""The HUD and the help overlay: text set in a real font with Pillow, shown as textured screen quads.

Each panel is one RGBA image (a semi-transparent rounded rectangle with the text on it) in a
texture, drawn as a quad at whole-pixel positions with nearest filtering, so glyphs stay exactly
as Pillow rasterised them. It is set again only when its text changes, and then only its changed
lines when the panel keeps its size (the viewer re-sets its changing numbers at most 10 times a
second, viewer/app.py ``HUD_REFRESH_S``: a refresh costs those few lines, not whole panels). The font is DejaVu Sans
Mono from matplotlib's bundled fonts (matplotlib is a dependency, so it is always there): a
monospaced face keeps the changing numbers from jittering sideways, and lets every character be
rasterised by Pillow once (``Glyphs``) and a line be set by placing the cached glyphs on a grid of
whole-pixel advances (setting a line with FreeType took about 0.4 ms, so a changing HUD's panels
cost milliseconds each refresh; placing cached glyphs costs microseconds).
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import cast

import matplotlib
import moderngl
import numpy as np
from numpy.typing import NDArray
from PIL import Image, ImageDraw, ImageFont

from surfwalk.viewer import gl

#: The HUD's font files, in order of preference, inside matplotlib's data directory.
FONT_FILES = ("fonts/ttf/DejaVuSansMono.ttf", "fonts/ttf/DejaVuSans.ttf")
#: Font size in framebuffer pixels at content scale 1.
FONT_PX = 15
#: Line pitch as a multiple of the font's height (ascent + descent).
LINE_SPACING = 1.2
#: Inner padding of a panel and its distance from the window's corner (pixels at scale 1).
PADDING_PX = 10
MARGIN_PX = 10
#: Corner radius of the panel's rounded rectangle (pixels at scale 1).
CORNER_RADIUS_PX = 6
#: Gap between the help overlay's key column and its description column (pixels at scale 1).
COLUMN_GAP_PX = 24
#: Panel background (RGBA 0..255): black at 60 % opacity, so the scene shows through (the help
#: overlay at 80 %, as it covers the middle of the scene).
PANEL_RGBA = (0, 0, 0, 153)
HELP_PANEL_RGBA = (0, 0, 0, 204)
#: No background (labels drawn straight over a plot).
CLEAR = (0, 0, 0, 0)
#: Lines whose glyph masks are kept (the help overlay's, the unchanged HUD lines): a few MB at most.
LINE_CACHE = 256
#: Text colour (RGB 0..255) and the help overlay's key colour.
TEXT_RGB = (255, 255, 255)
KEY_RGB = (255, 214, 102)


def font_path() -> Path:
    """The TTF file the HUD uses (from matplotlib's bundled DejaVu fonts)."""
    data = Path(matplotlib.get_data_path())
    for name in FONT_FILES:
        if (data / name).is_file():
            return data / name
    raise FileNotFoundError(f"no DejaVu font under {data}")


def load_font(scale: float = 1.0) -> ImageFont.FreeTypeFont:
    """The HUD font at ``FONT_PX`` times ``scale`` pixels."""
    return ImageFont.truetype(str(font_path()), size=max(1, round(FONT_PX * scale)))


@dataclass(frozen=True)
class Colored:
    """A HUD row in its own colour (RGB 0..255): the lab's compared walkers."""

    text: str
    rgb: tuple[int, int, int]


Row = str | tuple[str, str] | Colored
#: A rectangle in framebuffer pixels: (left, top, right, bottom).
Box = tuple[float, float, float, float]


@dataclass(frozen=True)
class Tag:
    """A name tag: its coloured lines on a small panel, centred on x and standing on ``above``
    or, where that is taken, hanging from ``below`` (framebuffer pixels, y down)."""

    rows: tuple[Colored, ...]
    x: float
    above: float
    below: float


def rgb255(rgb: tuple[float, float, float]) -> tuple[int, int, int]:
    """An RGB colour 0..1 as 0..255."""
    r, g, b = (min(255, max(0, round(255 * c))) for c in rgb)
    return r, g, b


class Glyphs:
    """The characters of a monospaced ``font`` as coverage masks, each rasterised once, and lines
    set from them on a grid of ``advance`` pixels (the font's advance, rounded)."""

    def __init__(self, font: ImageFont.FreeTypeFont) -> None:
        self.font = font
        ascent, descent = font.getmetrics()
        self.height = ascent + descent
        self.advance = max(1, round(font.getlength("M")))
        self._index: dict[str, int] = {}
        self._atlas = np.zeros((0, self.height, 3 * self.advance), dtype=np.uint8)
        self._lines: dict[str, NDArray[np.uint8]] = {}

    def _indices(self, text: str) -> list[int]:
        """Each character's cell in the atlas; a new character is drawn at x = advance in a
        (height, 3 x advance) cell (one advance of room for ink left and right of its own)."""
        new = [ch for ch in dict.fromkeys(text) if ch not in self._index]
        if new:
            a = self.advance
            cells: list[NDArray[np.uint8]] = []
            for ch in new:
                image = Image.new("L", (3 * a, self.height), 0)
                ImageDraw.Draw(image).text((a, 0), ch, font=self.font, fill=255)
                self._index[ch] = len(self._atlas) + len(cells)
                cells.append(np.asarray(image))
            self._atlas = np.concatenate([self._atlas, np.stack(cells)])
        index = self._index
        return [index[ch] for ch in text]

    def width(self, text: str) -> int:
        """The advance width of ``text`` (pixels)."""
        return len(text) * self.advance

    def line(self, text: str) -> NDArray[np.uint8]:
        """``text``'s coverage mask, (height, width(text) + 2 x advance): the text starts at
        x = advance (ink may spill into the margins). The last LINE_CACHE lines are kept."""
        cached = self._lines.get(text)
        if cached is not None:
            return cached
        if len(self._lines) >= LINE_CACHE:
            self._lines.clear()
        a, n = self.advance, len(text)
        indices = self._indices(text)  # may grow the atlas: before reading it
        cells = self._atlas[indices]
        blocks = np.zeros((n + 2, self.height, a), dtype=np.uint8)  # one per advance, margins too
        blocks[1 : n + 1] = cells[:, :, a : 2 * a]
        np.maximum(blocks[:n], cells[:, :, :a], out=blocks[:n])
        np.maximum(blocks[2:], cells[:, :, 2 * a :], out=blocks[2:])
        line = self._lines[text] = blocks.transpose(1, 0, 2).reshape(self.height, (n + 2) * a)
        return line


@functools.lru_cache(maxsize=8)
def glyphs(font: ImageFont.FreeTypeFont) -> Glyphs:
    """The glyph cache of ``font`` (one per font object)."""
    return Glyphs(font)


Piece = tuple[int, str, tuple[int, int, int]]


@dataclass(frozen=True)
class PanelLayout:
    """Where a panel's text goes: its size (pixels), line pitch and padding, and per line its
    pieces (x, text, colour); line ``i`` owns the band of ``pitch`` pixel rows from
    ``row_top(i)`` (the panel's background there is flat: the corners are in the padding)."""

    width: int
    height: int
    pitch: int
    pad: int
    pieces: tuple[tuple[Piece, ...], ...]

    def row_top(self, i: int) -> int:
        return self.pad + i * self.pitch


def panel_layout(
    rows: Sequence[Row],
    font: ImageFont.FreeTypeFont,
    *,
    scale: float = 1.0,
    title: str | None = None,
) -> PanelLayout:
    """The layout of a panel with one line per row (and the title first); a (key, text) row is
    set in two aligned columns."""
    g = glyphs(font)
    pad = round(PADDING_PX * scale)
    gap = round(COLUMN_GAP_PX * scale)
    lines: list[Row] = [title] if title else []
    lines.extend(rows)
    key_w = max((g.width(r[0]) for r in lines if isinstance(r, tuple)), default=0)
    pieces: list[tuple[Piece, ...]] = []
    for row in lines:
        if isinstance(row, Colored):
            pieces.append(((pad, row.text, row.rgb),))
        elif isinstance(row, tuple):
            pieces.append(((pad, row[0], KEY_RGB), (pad + key_w + gap, row[1], TEXT_RGB)))
        else:
            pieces.append(((pad, row, TEXT_RGB),))
    width = max((x + g.width(text) for p in pieces for x, text, _ in p), default=0) + pad
    pitch = round(g.height * LINE_SPACING)
    return PanelLayout(width, pitch * len(lines) + 2 * pad, pitch, pad, tuple(pieces))


def _text_layer(
    layout: PanelLayout, g: Glyphs, lines: Sequence[int], top: int, height: int
) -> Image.Image:
    """The text of ``lines`` (indices) in the band of panel rows [top, top + height), as one
    RGBA layer: solid colour with the glyphs' coverage as alpha (drawing anti-aliased text
    straight onto a transparent image would darken its edges)."""
    width = layout.width
    coverage = np.zeros((height, width), dtype=np.uint8)
    text = Image.new("RGB", (width, height), TEXT_RGB)
    draw = ImageDraw.Draw(text)
    a = g.advance
    for i in lines:
        y = layout.row_top(i) - top
        bottom = min(height, y + g.height)
        for x, s, rgb in layout.pieces[i]:
            mask = g.line(s)
            x0 = x - a  # the mask's left margin
            lo, hi = max(0, x0), min(width, x0 + mask.shape[1])
            cov = coverage[y:bottom, lo:hi]
            np.maximum(cov, mask[: bottom - y, lo - x0 : hi - x0], out=cov)
            if rgb != TEXT_RGB:  # a later piece's colour wins where margins overlap
                draw.rectangle((lo, y, hi - 1, bottom - 1), fill=rgb)
    text.putalpha(Image.fromarray(coverage, "L"))
    return text.convert("RGBA")


def render_panel(
    rows: Sequence[Row],
    font: ImageFont.FreeTypeFont,
    *,
    scale: float = 1.0,
    title: str | None = None,
    background: tuple[int, int, int, int] = PANEL_RGBA,
) -> Image.Image:
    """An RGBA panel with one line per row; a (key, text) row is set in two aligned columns.

    Straight (not premultiplied) alpha: blend with SRC_ALPHA, ONE_MINUS_SRC_ALPHA.
    """
    layout = panel_layout(rows, font, scale=scale, title=title)
    w, h = layout.width, layout.height
    panel = Image.new("RGBA", (w, h), (0, 0, 0, 0))
    ImageDraw.Draw(panel).rounded_rectangle(
        (0, 0, w - 1, h - 1), radius=round(CORNER_RADIUS_PX * scale), fill=background
    )
    text = _text_layer(layout, glyphs(font), range(len(layout.pieces)), 0, h)
    return Image.alpha_composite(panel, text)


@functools.lru_cache(maxsize=64)
def _over(background: tuple[int, int, int, int], rgb: tuple[int, int, int]) -> NDArray[np.uint8]:
    """(256, 4): text of colour ``rgb`` at each coverage 0..255 composited over ``background``,
    by Pillow (as ``render_panel`` composites it)."""
    text = Image.new("RGB", (256, 1), rgb)
    text.putalpha(Image.fromarray(np.arange(256, dtype=np.uint8)[None, :], "L"))
    under = Image.new("RGBA", (256, 1), background)
    return np.asarray(Image.alpha_composite(under, text.convert("RGBA")))[0]


def render_line(
    layout: PanelLayout,
    font: ImageFont.FreeTypeFont,
    i: int,
    background: tuple[int, int, int, int] = PANEL_RGBA,
) -> NDArray[np.uint8]:
    """Line ``i`` of a panel of this layout: its band (``layout.pitch`` rows from
    ``layout.row_top(i)``) as RGBA (pitch, width, 4), the same pixels as ``render_panel``'s there.

    The band's background is flat, so each pixel is a function of its coverage and colour: a
    table lookup per colour (no image compositing).
    """
    g = glyphs(font)
    width, a = layout.width, g.advance
    coverage = np.zeros((layout.pitch, width), dtype=np.uint8)
    spans: list[tuple[int, int, tuple[int, int, int]]] = []
    for x, s, rgb in layout.pieces[i]:
        mask = g.line(s)
        x0 = x - a  # the mask's left margin
        lo, hi = max(0, x0), min(width, x0 + mask.shape[1])
        cov = coverage[: g.height, lo:hi]
        np.maximum(cov, mask[:, lo - x0 : hi - x0], out=cov)
        if rgb != TEXT_RGB:
            spans.append((lo, hi, rgb))
    out: NDArray[np.uint8] = np.take(_over(background, TEXT_RGB), coverage, axis=0)
    for lo, hi, rgb in spans:  # a later piece's colour wins where margins overlap
        out[:, lo:hi] = np.take(_over(background, rgb), coverage[:, lo:hi], axis=0)
    return out


@dataclass
class _Panel:
    key: tuple[object, ...] | None = None
    texture: moderngl.Texture | None = None
    size: tuple[int, int] = (0, 0)
    layout: PanelLayout | None = None


class Hud:
    """The status panel (top-left) and the help overlay, drawn over the scene.

    The help overlay stands beside the status panel when the window is wide enough, else centred.

    ``set_status(lines)`` and ``set_help(rows | None)`` change the text (re-rendered only when it
    differs); ``draw(framebuffer_size)`` draws both with blending on and depth test off, restoring
    the context's previous enable flags.
    """

    def __init__(self, ctx: moderngl.Context, *, scale: float = 1.0) -> None:
        self.ctx = ctx
        self.scale = float(scale)
        self.font = load_font(self.scale)
        self.program = gl.program(ctx, "hud.vert.glsl", "hud.frag.glsl")
        self.vao = ctx.vertex_array(self.program, [])
        self._rect = cast(moderngl.Uniform, self.program["rect_px"])
        self._viewport = cast(moderngl.Uniform, self.program["viewport_px"])
        cast(moderngl.Uniform, self.program["panel"]).value = 0  # texture unit 0
        self._status = _Panel()
        self._help = _Panel()
        self._status_lines: tuple[str, ...] = ()
        self._help_rows: tuple[tuple[str, str], ...] | None = None
        self.help_title = "keys"
        self._lab = _Panel()
        self._lab_rows: tuple[Colored, ...] = ()
        self._labels: list[_Panel] = []
        self._label_rows: tuple[tuple[str, int, int], ...] = ()
        self._tags: list[_Panel] = []
        self._drawn: list[Box] = []  # what this frame's draw covered so far
        self._covered: list[Box] = []
        self._tag_rows: tuple[Tag, ...] = ()

    def set_lab(self, rows: Sequence[Colored]) -> None:
        """The lab's coloured rows (bottom-left panel); empty hides it."""
        self._lab_rows = tuple(rows)

    def set_labels(
        self, labels: Sequence[tuple[str, int, int]], covered: Sequence[Box] = ()
    ) -> None:
        """Small text labels (text, left px, top px) without a panel (the plots' titles), and the
        boxes drawn by others (the plots) that name tags keep clear of."""
        self._label_rows = tuple(labels)
        self._covered = list(covered)

    def set_tags(self, tags: Sequence[Tag]) -> None:
        """Name tags (the lab's walkers), drawn by ``draw`` where they cover nothing else."""
        self._tag_rows = tuple(tags)

    def set_status(self, lines: Sequence[str]) -> None:
        """The HUD's lines (top-left panel)."""
        self._status_lines = tuple(lines)

    def set_help(self, rows: Sequence[tuple[str, str]] | None, title: str = "keys") -> None:
        """The help overlay's (keys, meaning) rows; None hides it."""
        self._help_rows = None if rows is None else tuple(rows)
        self.help_title = title

    @property
    def help_visible(self) -> bool:
        """Whether the help overlay is shown."""
        return self._help_rows is not None

    def _upload(
        self,
        panel: _Panel,
        rows: Sequence[Row],
        *,
        title: str | None = None,
        background: tuple[int, int, int, int] = PANEL_RGBA,
    ) -> None:
        """Set the panel's image to these rows unless they are unchanged: when its size stays,
        only the changed lines are rendered and written (a refresh of changing numbers costs
        its few lines, not the panel), else the whole panel."""
        key = (title, background, *rows)
        if panel.key == key:
            return
        layout = panel_layout(rows, self.font, scale=self.scale, title=title)
        old = panel.layout
        size = (layout.width, layout.height)
        if old is not None and panel.texture is not None and panel.size == size:
            for i, (new, was) in enumerate(zip(layout.pieces, old.pieces, strict=True)):
                if new != was:
                    line = render_line(layout, self.font, i, background)
                    viewport = (0, layout.row_top(i), layout.width, layout.pitch)
                    panel.texture.write(line, viewport=viewport)
        else:
            image = render_panel(
                rows, self.font, scale=self.scale, title=title, background=background
            )
            if panel.texture is None or panel.size != size:
                if panel.texture is not None:
                    panel.texture.release()
                panel.texture = self.ctx.texture(size, 4)
                panel.texture.filter = (moderngl.NEAREST, moderngl.NEAREST)
                panel.size = size
            panel.texture.write(image.tobytes())
        panel.key, panel.layout = key, layout

    def _quad(self, panel: _Panel, left: int, top: int) -> None:
        assert panel.texture is not None
        w, h = panel.size
        self._drawn.append((left, top, left + w, top + h))
        self._rect.value = (float(left), float(top), float(left + w), float(top + h))
        panel.texture.use(location=0)
        self.vao.render(moderngl.TRIANGLE_STRIP, vertices=4)

    def draw(self, framebuffer_size: tuple[int, int]) -> None:
        """Draw the panels into the current framebuffer of ``framebuffer_size`` pixels."""
        fw, fh = framebuffer_size
        if fw <= 0 or fh <= 0:
            return
        margin = round(MARGIN_PX * self.scale)
        self._drawn[:] = self._covered
        lines = self._status_lines
        rows = self._help_rows
        with self.ctx.scope(self.ctx.fbo, enable_only=moderngl.BLEND):
            self.ctx.blend_func = moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA
            self.ctx.viewport = (0, 0, fw, fh)
            self._viewport.value = (float(fw), float(fh))
            if lines:
                self._upload(self._status, lines)
                self._quad(self._status, margin, margin)
            if rows is not None:
                self._upload(self._help, rows, title=self.help_title, background=HELP_PANEL_RGBA)
                w, h = self._help.size
                left = max(0, (fw - w) // 2)
                if lines:  # beside the status panel when there is room, so both stay readable
                    beside = margin + self._status.size[0] + margin
                    if beside + w + margin <= fw:
                        left = max(left, beside)
                self._quad(self._help, left, max(margin, (fh - h) // 2))
            self._draw_lab(margin, fh)

    def _draw_lab(self, margin: int, fh: int) -> None:
        rows = self._lab_rows
        if rows:
            self._upload(self._lab, rows)
            self._quad(self._lab, margin, fh - margin - self._lab.size[1])
        while len(self._labels) < len(self._label_rows):
            self._labels.append(_Panel())
        pad = round(PADDING_PX * self.scale)
        for panel, (text, left, top) in zip(self._labels, self._label_rows, strict=False):
            self._upload(panel, (text,), background=CLEAR)
            self._quad(panel, left - pad, top - pad)
        self._draw_tags()

    def _draw_tags(self) -> None:
        """Each tag above its thing, else below it, else left out: a tag never covers a panel or
        an earlier tag."""
        while len(self._tags) < len(self._tag_rows):
            self._tags.append(_Panel())
        for panel, tag in zip(self._tags, self._tag_rows, strict=False):
            self._upload(panel, tag.rows)
            w, h = panel.size
            left = round(tag.x - w / 2)
            for top in (round(tag.above - h), round(tag.below)):
                if not any(
                    b[0] < left + w and left < b[2] and b[1] < top + h and top < b[3]
                    for b in self._drawn
                ):
                    self._quad(panel, left, top)
                    break

    def release(self) -> None:
        """Free the GPU objects."""
        for panel in (self._status, self._help, self._lab, *self._labels, *self._tags):
            if panel.texture is not None:
                panel.texture.release()
                panel.texture = None
        self.vao.release()
        self.program.release()
