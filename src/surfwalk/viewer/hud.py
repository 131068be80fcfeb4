"""The HUD and the help overlay: text set in a real font with Pillow, shown as textured screen quads.

Each panel is one RGBA image (a semi-transparent rounded rectangle with the text on it), rendered
by Pillow only when its text changes, uploaded to a texture and drawn as a quad at whole-pixel
positions with nearest filtering, so glyphs stay exactly as Pillow rasterised them. The font is
DejaVu Sans Mono from matplotlib's bundled fonts (matplotlib is a dependency, so it is always
there): a monospaced face keeps the changing numbers from jittering sideways.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import cast

import matplotlib
import moderngl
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


def rgb255(rgb: tuple[float, float, float]) -> tuple[int, int, int]:
    """An RGB colour 0..1 as 0..255."""
    r, g, b = (min(255, max(0, round(255 * c))) for c in rgb)
    return r, g, b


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
    ascent, descent = font.getmetrics()
    pitch = round((ascent + descent) * LINE_SPACING)
    pad = round(PADDING_PX * scale)
    gap = round(COLUMN_GAP_PX * scale)
    lines: list[Row] = [title] if title else []
    lines.extend(rows)
    key_w = max((font.getlength(r[0]) for r in lines if isinstance(r, tuple)), default=0.0)
    widths = [
        key_w + gap + font.getlength(r[1])
        if isinstance(r, tuple)
        else font.getlength(r.text if isinstance(r, Colored) else r)
        for r in lines
    ]
    width = round(max(widths, default=0.0)) + 2 * pad
    height = pitch * len(lines) + 2 * pad
    panel = Image.new("RGBA", (width, height), (0, 0, 0, 0))
    ImageDraw.Draw(panel).rounded_rectangle(
        (0, 0, width - 1, height - 1), radius=round(CORNER_RADIUS_PX * scale), fill=background
    )
    # Text goes into coverage masks, then onto the panel as solid colour with that coverage as
    # alpha (drawing anti-aliased text straight onto a transparent image would darken its edges).
    colors = {TEXT_RGB, KEY_RGB} | {r.rgb for r in lines if isinstance(r, Colored)}
    masks = {rgb: Image.new("L", (width, height), 0) for rgb in colors}
    for i, row in enumerate(lines):
        y = pad + i * pitch
        if isinstance(row, Colored):
            ImageDraw.Draw(masks[row.rgb]).text((pad, y), row.text, font=font, fill=255)
        elif isinstance(row, tuple):
            ImageDraw.Draw(masks[KEY_RGB]).text((pad, y), row[0], font=font, fill=255)
            ImageDraw.Draw(masks[TEXT_RGB]).text(
                (pad + key_w + gap, y), row[1], font=font, fill=255
            )
        else:
            ImageDraw.Draw(masks[TEXT_RGB]).text((pad, y), row, font=font, fill=255)
    for rgb, mask in masks.items():
        layer = Image.new("RGBA", (width, height), (*rgb, 0))
        layer.putalpha(mask)
        panel = Image.alpha_composite(panel, layer)
    return panel


@dataclass
class _Panel:
    key: tuple[object, ...] | None = None
    texture: moderngl.Texture | None = None
    size: tuple[int, int] = (0, 0)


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
        self._status = _Panel()
        self._help = _Panel()
        self._status_lines: tuple[str, ...] = ()
        self._help_rows: tuple[tuple[str, str], ...] | None = None
        self.help_title = "keys"
        self._lab = _Panel()
        self._lab_rows: tuple[Colored, ...] = ()
        self._labels: list[_Panel] = []
        self._label_rows: tuple[tuple[str, int, int], ...] = ()

    def set_lab(self, rows: Sequence[Colored]) -> None:
        """The lab's coloured rows (bottom-left panel); empty hides it."""
        self._lab_rows = tuple(rows)

    def set_labels(self, labels: Sequence[tuple[str, int, int]]) -> None:
        """Small text labels (text, left px, top px) without a panel (the plots' titles)."""
        self._label_rows = tuple(labels)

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
        self, panel: _Panel, key: tuple[object, ...], make: Callable[[], Image.Image]
    ) -> None:
        """Render (``make()``) and upload the panel's image unless its text is unchanged."""
        if panel.key == key:
            return
        image = make()
        size = image.size
        if panel.texture is None or panel.size != size:
            if panel.texture is not None:
                panel.texture.release()
            panel.texture = self.ctx.texture(size, 4)
            panel.texture.filter = (moderngl.NEAREST, moderngl.NEAREST)
            panel.size = size
        panel.texture.write(image.tobytes())
        panel.key = key

    def _uniform(self, name: str, value: object) -> None:
        cast(moderngl.Uniform, self.program[name]).value = value

    def _quad(self, panel: _Panel, left: int, top: int, viewport: tuple[int, int]) -> None:
        assert panel.texture is not None
        w, h = panel.size
        self._uniform("rect_px", (float(left), float(top), float(left + w), float(top + h)))
        self._uniform("viewport_px", (float(viewport[0]), float(viewport[1])))
        panel.texture.use(location=0)
        self._uniform("panel", 0)
        self.vao.render(moderngl.TRIANGLE_STRIP, vertices=4)

    def draw(self, framebuffer_size: tuple[int, int]) -> None:
        """Draw the panels into the current framebuffer of ``framebuffer_size`` pixels."""
        fw, fh = framebuffer_size
        if fw <= 0 or fh <= 0:
            return
        margin = round(MARGIN_PX * self.scale)
        lines = self._status_lines
        rows = self._help_rows
        with self.ctx.scope(self.ctx.fbo, enable_only=moderngl.BLEND):
            self.ctx.blend_func = moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA
            self.ctx.viewport = (0, 0, fw, fh)
            if lines:
                self._upload(
                    self._status, lines, lambda: render_panel(lines, self.font, scale=self.scale)
                )
                self._quad(self._status, margin, margin, (fw, fh))
            if rows is not None:
                title = self.help_title
                self._upload(
                    self._help,
                    (title, *rows),
                    lambda: render_panel(
                        rows, self.font, scale=self.scale, title=title, background=HELP_PANEL_RGBA
                    ),
                )
                w, h = self._help.size
                left = max(0, (fw - w) // 2)
                if lines:  # beside the status panel when there is room, so both stay readable
                    beside = margin + self._status.size[0] + margin
                    if beside + w + margin <= fw:
                        left = max(left, beside)
                self._quad(self._help, left, max(margin, (fh - h) // 2), (fw, fh))
            self._draw_lab(margin, (fw, fh))

    def _label_image(self, text: str) -> Image.Image:
        return render_panel([text], self.font, scale=self.scale, background=CLEAR)

    def _draw_lab(self, margin: int, viewport: tuple[int, int]) -> None:
        rows = self._lab_rows
        if rows:
            self._upload(self._lab, rows, lambda: render_panel(rows, self.font, scale=self.scale))
            self._quad(self._lab, margin, viewport[1] - margin - self._lab.size[1], viewport)
        while len(self._labels) < len(self._label_rows):
            self._labels.append(_Panel())
        pad = round(PADDING_PX * self.scale)
        for panel, (text, left, top) in zip(self._labels, self._label_rows, strict=False):
            self._upload(panel, (text,), functools.partial(self._label_image, text))
            self._quad(panel, left - pad, top - pad, viewport)

    def release(self) -> None:
        """Free the GPU objects."""
        for panel in (self._status, self._help, self._lab, *self._labels):
            if panel.texture is not None:
                panel.texture.release()
                panel.texture = None
        self.vao.release()
        self.program.release()
