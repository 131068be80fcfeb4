"""Terrain colours by height and slope (numpy only, no GL): the viewer's ramp, shared with exports.

``terrain_albedo`` is the unlit colour (the renderer lights it; a glTF file stores it as vertex
colours and the viewing program lights it).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

#: The terrain's height colour ramp: (fraction of the terrain's height range, RGB 0..1).
HEIGHT_RAMP = (
    (0.00, (0.22, 0.42, 0.17)),  # deep green
    (0.30, (0.40, 0.58, 0.24)),  # meadow
    (0.55, (0.58, 0.52, 0.32)),  # dry grass
    (0.72, (0.50, 0.42, 0.33)),  # earth
    (0.88, (0.62, 0.61, 0.60)),  # rock grey
    (1.00, (0.96, 0.96, 0.98)),  # snow
)
#: Steep ground shows rock: none where the normal's z is above ROCK_START_NZ (23 degrees of
#: slope), ROCK_MAX_MIX of it from ROCK_FULL_NZ (46 degrees) on.
ROCK_RGB = (0.47, 0.43, 0.39)
ROCK_START_NZ = 0.92
ROCK_FULL_NZ = 0.70
ROCK_MAX_MIX = 0.8
#: A height range narrower than this (m) counts as flat (all vertices at the ramp's start).
MIN_Z_RANGE_M = 1e-12


def terrain_albedo(
    z: ArrayLike, normals: ArrayLike, z_range: tuple[float, float]
) -> NDArray[np.float64]:
    """Unlit colours (n, 3) RGB in 0..1 for vertices at heights z (n,) with unit normals (n, 3):
    the height ramp over ``z_range`` (lo, hi) m, mixed towards rock on steep slopes. A normal
    pointing down counts as its opposite."""
    zz = np.asarray(z, dtype=np.float64)
    nz = np.abs(np.asarray(normals, dtype=np.float64)[:, 2])
    lo, hi = z_range
    h = np.clip((zz - lo) / max(hi - lo, MIN_Z_RANGE_M), 0.0, 1.0)
    stops = np.array([s for s, _ in HEIGHT_RAMP])
    ramp = np.array([c for _, c in HEIGHT_RAMP])
    albedo = np.stack([np.interp(h, stops, ramp[:, i]) for i in range(3)], axis=1)
    t = np.clip((nz - ROCK_START_NZ) / (ROCK_FULL_NZ - ROCK_START_NZ), 0.0, 1.0)
    steep = t * t * (3.0 - 2.0 * t)  # GLSL smoothstep
    albedo += (np.array(ROCK_RGB) - albedo) * (ROCK_MAX_MIX * steep)[:, None]
    return albedo
