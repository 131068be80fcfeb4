"""trajectory.png: the path over a shaded height map, and height over ground against time.

Left: the path over a hillshade (``matplotlib.colors.LightSource``) of the ground around it, with
contours, the targets, start, end and time marks. Right: elevation, the keys held, and height over
ground against time (optionally with a second drive to compare). A surface made from a heightmap
shows its own grid; any other mesh is sampled with ``ground_batch`` (NaN, white, where there is no
ground). matplotlib's object API with the Agg canvas: no pyplot, no global backend, no display.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from surfwalk.drive import Trajectory

#: Figure size (inches) and resolution (dots per inch): 1500 x 750 pixels.
FIGURE_SIZE_IN = (15.0, 7.5)
FIGURE_DPI = 100
#: The height map has at most this many samples along its longer side.
MAP_MAX_SAMPLES = 500
#: Hillshade light: from the north-west (azimuth, degrees clockwise from north), 45 degrees up.
LIGHT_AZIMUTH_DEG = 315.0
LIGHT_ALTITUDE_DEG = 45.0
#: Vertical exaggeration of the hillshade (1 = true relief).
HILLSHADE_VERT_EXAG = 2.0
#: The map zooms to the path's bounding box grown by this fraction of its size on each side (and
#: at least ``MAP_MIN_MARGIN_M``), clipped to the surface; the whole surface if the path covers it.
MAP_MARGIN_FRACTION = 0.6
MAP_MIN_MARGIN_M = 20.0
#: The map marks the path's position every this many seconds, labelled with the time.
TIME_MARK_EVERY_S = 5.0
#: Contour lines on the map, about this many between the lowest and highest ground shown.
MAP_CONTOURS = 12
#: The height-over-ground axis spans at least this much (m) around the wanted height, so float
#: noise around an exact height does not fill the plot.
HEIGHT_AXIS_MIN_SPAN_M = 0.01
#: Colours of the held keys along the time axis.
KEY_COLOURS = {"forward": "tab:green", "back": "tab:red", "left": "tab:blue", "right": "tab:orange"}
KEY_LABELS = {"forward": "w", "back": "s", "left": "a", "right": "d"}


def height_grid(
    surface: Any, bounds_xy: tuple[float, float, float, float], max_samples: int = MAP_MAX_SAMPLES
) -> tuple[NDArray[np.float64], tuple[float, float, float, float], float, float]:
    """Ground heights on a grid covering (xmin, xmax, ymin, ymax): (z (R, C), extent, dx, dy).

    Row 0 is the north (max y) edge, as in an image; NaN where there is no ground. ``extent`` is
    the (xmin, xmax, ymin, ymax) the grid's corner samples actually sit at. A surface made from a
    heightmap (``surface.heightfield``) shows its own grid samples (every k-th to stay within
    ``max_samples``); any other mesh is sampled with ``ground_batch`` (the highest ground).
    """
    xmin, xmax, ymin, ymax = bounds_xy
    grid = getattr(surface, "heightfield", None)
    if grid is not None:
        c0 = max(0, math.floor((xmin - grid.x0) / grid.dx))
        c1 = min(grid.cols - 1, math.ceil((xmax - grid.x0) / grid.dx))
        # rows count down from the north edge: y = y0 + (rows - 1 - row) * dy
        r0 = max(0, math.floor(grid.rows - 1 - (ymax - grid.y0) / grid.dy))
        r1 = min(grid.rows - 1, math.ceil(grid.rows - 1 - (ymin - grid.y0) / grid.dy))
        if c1 - c0 >= 1 and r1 - r0 >= 1:
            k = max(1, math.ceil(max(c1 - c0 + 1, r1 - r0 + 1) / max_samples))
            z = np.asarray(grid.z[r0 : r1 + 1 : k, c0 : c1 + 1 : k], dtype=np.float64)
            cols = c0 + k * (z.shape[1] - 1)
            rows = r0 + k * (z.shape[0] - 1)
            extent = (
                grid.x0 + c0 * grid.dx,
                grid.x0 + cols * grid.dx,
                grid.y0 + (grid.rows - 1 - rows) * grid.dy,
                grid.y0 + (grid.rows - 1 - r0) * grid.dy,
            )
            return z, extent, k * grid.dx, k * grid.dy
    w, h = max(xmax - xmin, 1e-9), max(ymax - ymin, 1e-9)
    scale = max_samples / max(w, h)
    cols = max(2, round(w * scale))
    rows = max(2, round(h * scale))
    xs = np.linspace(xmin, xmax, cols)
    ys = np.linspace(ymax, ymin, rows)
    gx, gy = np.meshgrid(xs, ys)
    z, _, _ = surface.ground_batch(np.column_stack((gx.ravel(), gy.ravel())))
    zz = np.asarray(z, dtype=np.float64).reshape(rows, cols)
    return zz, (xmin, xmax, ymin, ymax), w / (cols - 1), h / (rows - 1)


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
    from matplotlib import colormaps
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import LightSource, Normalize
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

    # --- map: shaded relief around the path ---
    view = _map_window(traj, surface)
    z, extent, dx, dy = height_grid(surface, view)
    finite = np.isfinite(z)
    cmap = colormaps["gist_earth"]
    if finite.any():
        zmin, zmax = float(np.nanmin(z)), float(np.nanmax(z))
        if zmax - zmin < 1e-9:
            zmax = zmin + 1.0
        norm = Normalize(zmin, zmax)
        filled = np.where(finite, z, zmin)
        ls = LightSource(azdeg=LIGHT_AZIMUTH_DEG, altdeg=LIGHT_ALTITUDE_DEG)
        rgb = ls.shade(
            filled,
            cmap=cmap,
            norm=norm,
            blend_mode="soft",
            vert_exag=HILLSHADE_VERT_EXAG,
            dx=dx,
            dy=dy,
        )
        rgb[~finite, :3] = 1.0  # no ground: white
        # imshow's extent is the pixel edges; the samples are pixel centres
        half_x, half_y = dx / 2.0, dy / 2.0
        edges = (
            extent[0] - half_x,
            extent[1] + half_x,
            extent[2] - half_y,
            extent[3] + half_y,
        )
        ax_map.imshow(rgb, extent=edges, origin="upper", interpolation="bilinear")
        if z.shape[0] >= 2 and z.shape[1] >= 2:
            cs = ax_map.contour(
                np.ma.masked_invalid(z),
                levels=MAP_CONTOURS,
                extent=extent,
                origin="upper",
                colors="black",
                linewidths=0.4,
                alpha=0.45,
            )
            ax_map.clabel(cs, fontsize=7, fmt="%g m", inline=True)
        sm = ScalarMappable(norm=norm, cmap=cmap)
        cbar = fig.colorbar(sm, ax=ax_map, fraction=0.04, pad=0.02)
        cbar.set_label("ground height (m)")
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
    ax_map.set_xlim(view[0], view[1])
    ax_map.set_ylim(view[2], view[3])
    ax_map.set_aspect("equal")
    ax_map.set_xlabel("x east (m)")
    ax_map.set_ylabel("y north (m)")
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
    out = Path(path)
    fig.savefig(out, dpi=FIGURE_DPI)
    return out


def _map_window(traj: Trajectory, surface: Any) -> tuple[float, float, float, float]:
    (sx0, sy0, _), (sx1, sy1, _) = (np.asarray(b, dtype=np.float64) for b in surface.bounds)
    pts = np.vstack((traj.position[:, :2], traj.target_position[:, :2]))
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    x0, y0 = pts.min(axis=0)
    x1, y1 = pts.max(axis=0)
    margin = max(MAP_MARGIN_FRACTION * max(x1 - x0, y1 - y0), MAP_MIN_MARGIN_M)
    return (
        float(max(sx0, x0 - margin)),
        float(min(sx1, x1 + margin)),
        float(max(sy0, y0 - margin)),
        float(min(sy1, y1 + margin)),
    )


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
