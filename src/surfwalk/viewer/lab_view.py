"""The lab in the window: what keys C, P, [ and ] switch, and what it adds to a frame.

``LabView`` owns the compared walkers (viewer/lab.py ``CompareSet``), the simulated frame rate
(``SimRate``), the history of the plotted quantities, and their drawing (viewer/ghosts.py,
viewer/plots.py); the app calls it at fixed points of its frame (update, draw, HUD, record).
The plots show the compared walkers when compare is on, else the main walker (in its colour).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import moderngl
import numpy as np
from numpy.typing import NDArray

from surfwalk.motion import Walker
from surfwalk.motion.modes import PER_FRAME_SUFFIX
from surfwalk.motion.params import MotionParams
from surfwalk.viewer.ghosts import Ghosts
from surfwalk.viewer.hud import Colored, Hud, Tag, rgb255
from surfwalk.viewer.lab import (
    CompareSet,
    History,
    ModePair,
    Probe,
    SimRate,
    sim_rate_label,
)
from surfwalk.viewer.plots import TITLES, Plots, layout, plot_vertices, range_label
from surfwalk.viewer.renderer import WALKER_RGB

Mat = NDArray[np.float64]

#: A compared walker's name tag stands (or hangs) this many of its radii from its centre on screen.
TAG_GAP_RADII = 1.25


def _tag_rows(label: str, rgb: tuple[float, float, float]) -> tuple[Colored, ...]:
    """A compared walker's name tag: its mode on one or two lines ("exponential", "per frame")."""
    name = label.removesuffix(PER_FRAME_SUFFIX)
    return tuple(
        Colored(line, rgb255(rgb)) for line in ([name] if name == label else [name, "per frame"])
    )


class LabView:
    """Compare, plots and the simulated rate for one app (``surface``, main ``walker``)."""

    def __init__(
        self,
        ctx: moderngl.Context,
        surface: Any,
        walker: Walker,
        params: MotionParams,
        *,
        pairs: Sequence[ModePair],
        compare: bool = False,
        side_by_side: bool = False,
        plots: bool = False,
        sim_rate: float | str = 0.0,
        scale: float = 1.0,
    ) -> None:
        self.ctx, self.surface, self.walker, self.params = ctx, surface, walker, params
        self.pairs = list(pairs)
        self.side_by_side = side_by_side
        self.sim = SimRate(sim_rate)
        self.scale = scale
        self.compare: CompareSet | None = None
        self.probe = Probe()
        self.history = History(1)
        self.show_plots = plots
        (x0, y0, z0), (x1, y1, z1) = surface.bounds
        self._ghosts = Ghosts(ctx, 1.5 * math.dist((x0, y0, z0), (x1, y1, z1)))
        self._plots: Plots | None = None
        self._tags: list[Tag] = []
        self._tag_rows: list[tuple[Colored, ...]] = []
        self.last_plot_ms = 0.0
        if compare:
            self.toggle_compare()

    # -- switches ----------------------------------------------------------------------------------

    def toggle_compare(self) -> bool:
        """Compare on (walkers start where the main walker's target is now) or off; the new state."""
        if self.compare is not None:
            self.compare = None
            self.history = History(1)
            return False
        x, y, _ = self.walker.target_position
        start = (float(x), float(y), float(self.walker.heading))
        params = self.params.replace(
            mode=self.walker.mode, per_frame=self.walker.per_frame
        )  # other switches as the main walker's now
        self.compare = CompareSet(
            self.surface, start, params, self.pairs, side_by_side=self.side_by_side
        )
        for w in self.compare.walkers:
            w.interpolating = self.walker.interpolating
        self._tag_rows = [
            _tag_rows(label, rgb)
            for label, rgb in zip(self.compare.labels, self.compare.colors, strict=True)
        ]
        self.history = History(len(self.compare))
        return True

    def toggle_plots(self) -> bool:
        self.show_plots = not self.show_plots
        return self.show_plots

    def walkers(self) -> list[Walker]:
        """The compared walkers (empty when compare is off)."""
        return [] if self.compare is None else list(self.compare.walkers)

    def reset(self) -> None:
        """After R: the compared walkers back to their starts, the probes afresh."""
        if self.compare is not None:
            self.compare.reset()
        self.probe.reset()

    # -- a frame ----------------------------------------------------------------------------------

    def update(self, t: float) -> None:
        """After the main walker was updated to ``t`` (s): the compared walkers, probes, history."""
        self.probe.update(self.walker, t)
        if self.compare is None:
            self.history.add(t, [self.probe])
            return
        self.compare.update(t)
        self.history.add(t, self.compare.probes)

    def frame_done(self, t: float, frame_s: float) -> None:
        """The displayed frame at ``t`` (s) came ``frame_s`` s after the previous one."""
        self.history.add_frame(t, frame_s)

    def colors(self) -> list[tuple[float, float, float]]:
        return [WALKER_RGB] if self.compare is None else list(self.compare.colors)

    def draw(self, view: Mat, proj: Mat, radius: float) -> None:
        """The compared walkers over the scene just drawn (and where their name tags go)."""
        self._tags = []
        if self.compare is not None:
            walkers = self.compare.walkers
            positions = np.array([w.position for w in walkers])
            quats = np.array([w.orientation for w in walkers])
            self._ghosts.draw(view, proj, positions, quats, self.compare.colors, radius)
            self._tags = self._tag_positions(view, proj, positions, radius)

    def _tag_positions(self, view: Mat, proj: Mat, centres: Mat, radius: float) -> list[Tag]:
        """The compared walkers' name tags, just over and under each walker (``centres`` (n, 3))
        in view as drawn (its sphere's projected radius)."""
        fw, fh = self.ctx.fbo.size
        clip_from_world = proj @ view
        clip = (centres @ clip_from_world[:, :3].T + clip_from_world[:, 3]).tolist()
        gap = TAG_GAP_RADII * radius * float(proj[1, 1]) * fh / 2.0  # pixels, times 1 / w
        tags = []
        for rows, (x, y, _, w) in zip(self._tag_rows, clip, strict=True):
            if w > 1e-6 and abs(x) < w and abs(y) < w:  # in front of the eye and in view
                px, py = (x / w + 1.0) / 2.0 * fw, (1.0 - y / w) / 2.0 * fh
                tags.append(Tag(rows, px, py - gap / w, py + gap / w))
        return tags

    def draw_plots(self, hud: Hud, now: float, framebuffer: tuple[int, int]) -> None:
        """The live plots (when on) over everything but the HUD; their titles and the compared
        walkers' name tags go to the HUD."""
        hud.set_tags(self._tags)
        if not self.show_plots:
            hud.set_labels([])
            return
        if self._plots is None:
            self._plots = Plots(self.ctx)
        rects = layout(framebuffer, self.scale)
        lines = plot_vertices(self.history, self.colors(), now, rects)
        self._plots.draw(lines, framebuffer)
        hud.set_labels(
            [
                (range_label(title, lo, hi), round(r.left), round(r.top - 18 * self.scale))
                for title, (lo, hi), r in zip(TITLES, lines.ranges, rects, strict=True)
            ],
            covered=[(r.left, r.top, r.left + r.width, r.top + r.height) for r in rects],
        )

    # -- HUD and record ---------------------------------------------------------------------------

    def hud_line(self, real_fps: float) -> str:
        """'sim rate  144 Hz (real 60.1 fps)'."""
        return f"sim rate  {sim_rate_label(self.sim.rate)} (real {real_fps:.1f} fps)"

    def hud_rows(self) -> list[Colored]:
        if self.compare is None:
            return []
        return [Colored(text, rgb255(rgb)) for text, rgb in self.compare.hud_rows()]

    def record_fields(self) -> dict[str, Any]:
        """The lab's part of a --record line (see surfwalk.viewer.record)."""
        compare = None
        if self.compare is not None:
            compare = [
                {
                    "mode": label,
                    "position": w.position,
                    "target_position": w.target_position,
                    "lag": p.lag_m,
                    "speed": p.speed_m_s,
                    "v": p.v,
                }
                for label, w, p in zip(
                    self.compare.labels, self.compare.walkers, self.compare.probes, strict=True
                )
            ]
        return {
            "sim_fps": self.sim.rate,
            "compare": compare,
            "plots": self.show_plots,
            "speed": self.probe.speed_m_s,
            "lag": self.probe.lag_m,
            "v": self.probe.v,
        }

    def release(self) -> None:
        self._ghosts.release()
        if self._plots is not None:
            self._plots.release()
