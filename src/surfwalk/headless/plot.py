"""trajectory.png: the path over a shaded height map, and height over ground against time.

Left: the path over the shaded height map (``surfwalk.headless.relief``) with the targets, start,
end and time marks. Right: elevation, the keys held, and height over ground against time
(optionally with a second drive to compare). matplotlib's object API with the Agg canvas: no
pyplot, no global backend, no display.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from surfwalk.headless.relief import draw_relief, map_window
from surfwalk.headless.trajectory import Trajectory
from surfwalk.outputs import atomic_write

#: Figure size (inches) and resolution (dots per inch): 1500 x 750 pixels.
FIGURE_SIZE_IN = (15.0, 7.5)
FIGURE_DPI = 100
#: The map marks the path's position every this many seconds, labelled with the time.
TIME_MARK_EVERY_S = 5.0
#: The height-over-ground axis spans at least this much (m) around the wanted height, so float
#: noise around an exact height does not fill the plot.
HEIGHT_AXIS_MIN_SPAN_M = 0.01
#: Colours of the held keys along the time axis.
KEY_COLOURS = {"forward": "tab:green", "back": "tab:red", "left": "tab:blue", "right": "tab:orange"}
KEY_LABELS = {"forward": "w", "back": "s", "left": "a", "right": "d"}


def write_plot(
    trajectory: Trajectory,
    surface: Any,
    path: str | Path,
    title_terrain: str = "",
    compare: Trajectory | None = None,
    compare_label: str = "",
) -> Path:
    """Draw the figure for ``trajectory`` on ``surface`` into ``path`` (PNG) and return the path.

    ``compare``: another drive (e.g. the same script without on-ground interpolation) whose height
    over ground is drawn in grey for comparison, labelled ``compare_label``.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    traj = trajectory
    fig = Figure(figsize=FIGURE_SIZE_IN, dpi=FIGURE_DPI)
    FigureCanvasAgg(fig)
    grid = fig.add_gridspec(
        3,
        2,
        width_ratios=(1.05, 1.0),
        height_ratios=(3.0, 1.0, 3.0),
        hspace=0.45,
        wspace=0.25,
        bottom=0.2,
        top=0.9,
    )
    ax_map = fig.add_subplot(grid[:, 0])
    ax_z = fig.add_subplot(grid[0, 1])
    ax_k = fig.add_subplot(grid[1, 1], sharex=ax_z)
    ax_h = fig.add_subplot(grid[2, 1], sharex=ax_z)

    view = map_window(surface, np.vstack((traj.position, traj.target_position)))
    draw_relief(fig, ax_map, surface, view)
    xy = traj.position[:, :2]
    ax_map.plot(xy[:, 0], xy[:, 1], color="crimson", lw=2.5, label="path", zorder=3)
    targets = _distinct_rows(traj.target_position[:, :2])
    ax_map.plot(
        targets[:, 0],
        targets[:, 1],
        ".",
        color="black",
        ms=1.5,
        label="targets (one per key event)",
        zorder=4,
    )
    _time_marks(ax_map, traj)
    ax_map.plot(*xy[0], "o", ms=12, mfc="lime", mec="black", label="start", zorder=5)
    ax_map.plot(*xy[-1], "s", ms=7, mfc="red", mec="black", label="end", zorder=6)
    ax_map.legend(loc="upper left", fontsize=8, framealpha=0.85)
    ax_map.set_title("path over the shaded height map", fontsize=11)

    # --- elevation against time ---
    t = traj.t
    ax_z.fill_between(
        t,
        np.nanmin(traj.ground_z) - 1.0,
        traj.ground_z,
        color="tan",
        alpha=0.6,
        label="ground under the object",
    )
    ax_z.plot(t, traj.position[:, 2], color="crimson", lw=1.5, label="object z")
    ax_z.plot(t, traj.target_position[:, 2], color="black", lw=0.8, ls="--", label="target z")
    ax_z.set_ylabel("height (m)")
    ax_z.legend(loc="best", fontsize=8)
    ax_z.set_title("elevation", fontsize=11)
    ax_z.grid(alpha=0.3)
    _key_bars(ax_k, traj)

    # --- height over ground against time ---
    hog = traj.position[:, 2] - traj.ground_z
    tgt_ground = _ground_under(surface, traj.target_position)
    ax_h.axhline(
        traj.height, color="black", ls=":", lw=1.2, label=f"wanted height {traj.height:g} m"
    )
    ax_h.plot(
        t,
        traj.target_position[:, 2] - tgt_ground,
        color="tab:blue",
        lw=1.0,
        ls="--",
        label="target over its ground",
    )
    shown = [hog]
    if compare is not None:
        cmp_hog = compare.position[:, 2] - compare.ground_z
        ax_h.plot(compare.t, cmp_hog, color="grey", lw=1.0, label=compare_label or "compare")
        shown.append(cmp_hog)
    ax_h.plot(t, hog, color="crimson", lw=1.5, label="object over ground")
    _height_limits(ax_h, traj.height, np.concatenate(shown))
    ax_h.set_xlabel("time (s)")
    ax_h.set_ylabel("height over ground (m)")
    ax_h.grid(alpha=0.3)
    ax_h.legend(loc="upper center", bbox_to_anchor=(0.5, -0.3), ncol=2, fontsize=8)
    err = traj.max_abs_height_error
    ax_h.set_title(f"height over ground (max |error| {err:.3g} m)", fontsize=11)

    info = traj.info
    timing = "per frame" if info.get("per_frame") else "time-based"
    name = f"terrain {title_terrain}, " if title_terrain else ""
    fig.suptitle(
        f"surfwalk drive — {name}mode {info.get('mode', traj.mode[0])} ({timing}), "
        f"{traj.t[-1]:.1f} s at {info.get('fps', math.nan):g} fps, "
        f"{traj.distance_travelled:.1f} m travelled",
        fontsize=13,
    )
    return atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=FIGURE_DPI))


def _distinct_rows(a: NDArray[np.float64]) -> NDArray[np.float64]:
    """Rows of ``a`` that differ from the row before (consecutive repeats dropped)."""
    if len(a) == 0:
        return a
    keep = np.ones(len(a), dtype=bool)
    keep[1:] = np.any(a[1:] != a[:-1], axis=1)
    return a[keep]


def _ground_under(surface: Any, points: NDArray[np.float64]) -> NDArray[np.float64]:
    z, _, _ = surface.ground_batch(points[:, :2], z_ref=points[:, 2])
    return np.asarray(z, dtype=np.float64)


def _time_marks(ax: Any, traj: Trajectory) -> None:
    """Small labelled circles on the path at 5 s, 10 s, ... (to read the map against time)."""
    marks = np.arange(TIME_MARK_EVERY_S, traj.t[-1], TIME_MARK_EVERY_S)
    for tm in marks:
        i = int(np.searchsorted(traj.t, tm))
        x, y = traj.position[i, :2]
        ax.plot(x, y, "o", ms=5, mfc="white", mec="black", zorder=5)
        ax.annotate(
            f"{tm:g} s",
            (x, y),
            xytext=(5, 5),
            textcoords="offset points",
            fontsize=8,
            zorder=6,
            bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.7},
        )


def _key_bars(ax: Any, traj: Trajectory) -> None:
    """One row per action: bars over the times its key was held."""
    names = list(KEY_COLOURS)
    for row, action in enumerate(names):
        held = np.array([action in k.split("+") for k in traj.keys], dtype=np.int8)
        edges = np.flatnonzero(np.diff(np.concatenate(([0], held, [0]))))
        spans = [
            (float(traj.t[a]), float(traj.t[min(b, len(traj) - 1)] - traj.t[a]))
            for a, b in zip(edges[::2], edges[1::2], strict=True)
        ]
        ax.broken_barh(spans, (row - 0.35, 0.7), color=KEY_COLOURS[action])
    ax.set_yticks(range(len(names)), [f"{KEY_LABELS[a]} {a}" for a in names], fontsize=8)
    ax.set_ylim(len(names) - 0.5, -0.5)
    ax.set_title("keys held", fontsize=10)
    ax.grid(axis="x", alpha=0.3)
    ax.tick_params(axis="x", labelbottom=False)


def _height_limits(ax: Any, height: float, values: NDArray[np.float64]) -> None:
    """y limits covering ``values`` and at least HEIGHT_AXIS_MIN_SPAN_M around ``height``."""
    finite = values[np.isfinite(values)]
    lo = min(height - HEIGHT_AXIS_MIN_SPAN_M / 2.0, float(finite.min()) if finite.size else height)
    hi = max(height + HEIGHT_AXIS_MIN_SPAN_M / 2.0, float(finite.max()) if finite.size else height)
    pad = 0.05 * (hi - lo)
    ax.set_ylim(lo - pad, hi + pad)
    ax.ticklabel_format(axis="y", useOffset=False)
