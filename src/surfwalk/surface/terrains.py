"""Built-in terrains by name: ``hills`` (procedural, the default) and ``jacksboro`` (a real DEM).

Both are heightfields centred on the world origin (x east, y north, Z up, metres), so their
ground queries are O(1). ``terrain(name)`` caches each per process and returns the same
Surface object every time (a Surface is immutable).
"""

from __future__ import annotations

import functools
import math
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from surfwalk.errors import SurfaceError
from surfwalk.surface.surface import Surface

TERRAINS = ("hills", "jacksboro")
DEFAULT_TERRAIN = "hills"

# --- hills -------------------------------------------------------------------------------------
#: Vertices per side of the hills grid (127 x 127 cells, 32,258 triangles).
HILLS_VERTICES = 128
#: Cell size (m): 127 cells x 3 m = 381 m across, about a minute for the default walker (6 m/s).
HILLS_CELL_M = 3.0
#: Seed of the default hills.
HILLS_SEED = 7
#: Heights are scaled so the steepest triangle has exactly this slope (degrees).
HILLS_MAX_SLOPE_DEG = 40.0
#: Large rolling hills: count of Gaussian bumps, their sigma range (m) and relative amplitude.
HILLS_BIG = (24, 30.0, 80.0, 1.0)
#: Small detail bumps: count, sigma range (m), relative amplitude.
HILLS_SMALL = (40, 8.0, 20.0, 0.15)
#: A wavy ridge with steep flanks: relative height and half-width (m, Gaussian e-folding).
HILLS_RIDGE_HEIGHT = 0.5
HILLS_RIDGE_WIDTH_M = 16.0
#: Bump centres are drawn from the square enlarged by this fraction of its size on each side.
HILLS_MARGIN = 0.1

# --- jacksboro ---------------------------------------------------------------------------------
JACKSBORO_FILE = "jacksboro_fault_dem.npz"
#: Metres per degree of latitude: 60 nautical miles (1852 m per arc-minute), so 3" = 92.6 m.
METRES_PER_DEGREE_LAT = 111_120.0


def _gaussian_bumps(
    rng: np.random.Generator,
    x: NDArray[np.float64],
    y: NDArray[np.float64],
    half_size: float,
    spec: tuple[int, float, float, float],
) -> NDArray[np.float64]:
    """Sum of random Gaussian bumps (random sign) over the grid x (C,), y (R,)."""
    count, sigma_lo, sigma_hi, amplitude = spec
    reach = half_size * (1.0 + 2.0 * HILLS_MARGIN)
    cx = rng.uniform(-reach, reach, count)
    cy = rng.uniform(-reach, reach, count)
    sigma = rng.uniform(sigma_lo, sigma_hi, count)
    height = rng.uniform(-amplitude, amplitude, count)
    z = np.zeros((y.size, x.size))
    for k in range(count):
        # separable: exp(-(dx² + dy²) / 2σ²) = exp(-dy²/2σ²) ⊗ exp(-dx²/2σ²)
        gx = np.exp(-((x - cx[k]) ** 2) / (2.0 * sigma[k] ** 2))
        gy = np.exp(-((y - cy[k]) ** 2) / (2.0 * sigma[k] ** 2))
        z += height[k] * np.outer(gy, gx)
    return z


def _max_slope_tan(z: NDArray[np.float64], dx: float, dy: float) -> float:
    """tan of the steepest triangle's slope in the heightfield triangulation of z."""
    # Along the cell edges and the SW-NE diagonal each triangle's gradient is set by two
    # differences: (SW, SE, NE): gx = SE - SW, gy = NE - SE; (SW, NE, NW): gx = NE - NW, gy = NW - SW.
    nw, ne = z[:-1, :-1], z[:-1, 1:]
    sw, se = z[1:, :-1], z[1:, 1:]
    lower = np.hypot((se - sw) / dx, (ne - se) / dy)
    upper = np.hypot((ne - nw) / dx, (nw - sw) / dy)
    return float(max(lower.max(), upper.max()))


def hills(seed: int = HILLS_SEED) -> Surface:
    """Procedural rolling hills with a steep wavy ridge; the same seed gives the same terrain.

    128 x 128 vertices at 3 m (381 m x 381 m, 32,258 triangles), centred on the origin.
    Heights: a sum of Gaussian bumps plus a ridge, shifted so the lowest point is z = 0 and
    scaled so the steepest triangle is 40°. Measured for the default seed: heights 0-42.2 m,
    median slope 10°, 99th percentile 33°, 3 % of the triangles steeper than 25°. Pure numpy,
    about 5 ms (11 ms on a first call).
    """
    rng = np.random.default_rng(seed)
    n = HILLS_VERTICES
    d = HILLS_CELL_M
    half = 0.5 * (n - 1) * d
    x = -half + np.arange(n, dtype=np.float64) * d  # columns, west to east
    y = half - np.arange(n, dtype=np.float64) * d  # rows, north (row 0) to south
    z = _gaussian_bumps(rng, x, y, half, HILLS_BIG)
    z += _gaussian_bumps(rng, x, y, half, HILLS_SMALL)
    # the ridge: a band around the wavy line y = yc + a sin(2πx/λ + φ), its height varying along x
    yc = half * rng.uniform(-0.4, 0.4)
    wave = half * 0.24
    wavelength = 2.0 * half * rng.uniform(0.6, 1.0)
    phase = rng.uniform(0.0, 2.0 * math.pi)
    across = y[:, None] - (yc + wave * np.sin(2.0 * math.pi * x[None, :] / wavelength + phase))
    along = 0.6 + 0.4 * np.sin(2.0 * math.pi * 1.5 * x[None, :] / (2.0 * half) + phase)
    z += HILLS_RIDGE_HEIGHT * np.exp(-((across / HILLS_RIDGE_WIDTH_M) ** 2)) * along
    z -= z.min()
    z *= math.tan(math.radians(HILLS_MAX_SLOPE_DEG)) / _max_slope_tan(z, d, d)
    return Surface.from_heightmap(
        z, cell_size=(d, d), origin=(-half, -half), name="hills", default_start=(0.0, 0.0, 0.0)
    )


def jacksboro() -> Surface:
    """The Jacksboro fault DEM from matplotlib's sample data, in metres.

    344 x 403 elevations (int16, 236-1076 m), 3 arc-second cells: dy = 92.6 m (north-south) and
    dx = 92.6 m x cos(36.59°) = 74.35 m (east-west), so 29.9 km x 31.8 km, 275,772 triangles,
    centred on the origin; row 0 is the north edge, x east, y north. About 10 ms (100 ms on
    a first call, which imports matplotlib).
    """
    import matplotlib.cbook

    try:
        path = matplotlib.cbook.get_sample_data(JACKSBORO_FILE, asfileobj=False)
        with np.load(path, allow_pickle=False) as data:
            elevation = np.asarray(data["elevation"], dtype=np.float64)
            dx_deg, dy_deg = float(data["dx"]), float(data["dy"])
            # the file's "ymin" is the north edge and "ymax" the south one: use their mean only
            lat_deg = 0.5 * (float(data["ymin"]) + float(data["ymax"]))
    except (OSError, KeyError, ValueError) as exc:
        raise SurfaceError(f"jacksboro: cannot read matplotlib's {JACKSBORO_FILE}: {exc}") from exc
    dy = dy_deg * METRES_PER_DEGREE_LAT
    dx = dx_deg * METRES_PER_DEGREE_LAT * math.cos(math.radians(lat_deg))
    rows, cols = elevation.shape
    origin = (-0.5 * (cols - 1) * dx, -0.5 * (rows - 1) * dy)
    return Surface.from_heightmap(
        elevation,
        cell_size=(dx, dy),
        origin=origin,
        name="jacksboro",
        default_start=(0.0, 0.0, 0.0),
    )


_BUILDERS: dict[str, Any] = {"hills": hills, "jacksboro": jacksboro}


@functools.cache
def _cached(name: str, options: tuple[tuple[str, Any], ...]) -> Surface:
    return _BUILDERS[name](**dict(options))


def terrain(name: str, **options: Any) -> Surface:
    """A built-in terrain by name (see TERRAINS), cached per process; ``hills`` takes ``seed``."""
    if name not in _BUILDERS:
        raise SurfaceError(f"unknown terrain {name!r} (built-in: {', '.join(TERRAINS)})")
    try:
        return _cached(name, tuple(sorted(options.items())))
    except TypeError as exc:
        raise SurfaceError(f"terrain {name!r}: bad option ({exc})") from None


def resolve_terrain(arg: str | Path, **load_options: Any) -> Surface:
    """A built-in terrain name or a file path (as the CLI's ``--terrain`` takes) as a Surface.

    ``load_options`` go to :func:`surfwalk.surface.loaders.load_surface` for a path. A file on
    which a walker can stand nowhere (``Surface.ground_problem``) is a SurfaceError naming it.
    """
    from surfwalk.surface.loaders import load_surface

    if isinstance(arg, str) and arg in _BUILDERS:
        # max_memory is a budget (for a crowd too), not a file option
        given = sorted(k for k, v in load_options.items() if v is not None and k != "max_memory")
        if given:
            raise SurfaceError(f"{arg}: {', '.join(given)} apply to terrain files, not built-ins")
        return terrain(arg)
    path = Path(arg)
    if not path.exists() and path.suffix == "":
        raise SurfaceError(
            f"--terrain {arg}: not a built-in terrain ({', '.join(TERRAINS)}) and no such file"
        )
    surface = load_surface(path, **load_options)
    surface.check_usable()  # the rule info applies: a walker must be able to stand somewhere
    return surface
