"""The shaded height map under a path: ground heights on a grid, hillshade, contours, colour bar.

A surface made from a heightmap shows its own grid; any other mesh is sampled with
``ground_batch`` (NaN, white, where there is no ground). matplotlib's object API only.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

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
#: Contour lines on the map, about this many between the lowest and highest ground shown.
MAP_CONTOURS = 12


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


def map_window(surface: Any, points: ArrayLike) -> tuple[float, float, float, float]:
    """(xmin, xmax, ymin, ymax) around the finite rows of ``points`` (n, >= 2), grown by
    ``MAP_MARGIN_FRACTION`` of their extent (at least ``MAP_MIN_MARGIN_M``), clipped to the
    surface."""
    (sx0, sy0, _), (sx1, sy1, _) = (np.asarray(b, dtype=np.float64) for b in surface.bounds)
    pts = np.asarray(points, dtype=np.float64)[:, :2]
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


def draw_relief(fig: Any, ax: Any, surface: Any, window: tuple[float, float, float, float]) -> None:
    """Draw the hillshade, contours and a colour bar of ``surface`` over ``window`` into ``ax``
    and fix its limits and equal aspect."""
    from matplotlib import colormaps
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import LightSource, Normalize

    z, extent, dx, dy = height_grid(surface, window)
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
        ax.imshow(rgb, extent=edges, origin="upper", interpolation="bilinear")
        if z.shape[0] >= 2 and z.shape[1] >= 2:
            cs = ax.contour(
                np.ma.masked_invalid(z),
                levels=MAP_CONTOURS,
                extent=extent,
                origin="upper",
                colors="black",
                linewidths=0.4,
                alpha=0.45,
            )
            ax.clabel(cs, fontsize=7, fmt="%g m", inline=True)
        sm = ScalarMappable(norm=norm, cmap=cmap)
        cbar = fig.colorbar(sm, ax=ax, fraction=0.04, pad=0.02)
        cbar.set_label("ground height (m)")
    ax.set_xlim(window[0], window[1])
    ax.set_ylim(window[2], window[3])
    ax.set_aspect("equal")
    ax.set_xlabel("x east (m)")
    ax.set_ylabel("y north (m)")
