"""Built-in terrains: sizes and values checked against their sources, determinism, caching, and
``resolve_terrain`` for names and paths."""

from __future__ import annotations

import math

import matplotlib.cbook
import numpy as np
import pytest

from surfwalk.errors import SurfaceError
from surfwalk.surface import TERRAINS, Surface, resolve_terrain, terrain
from surfwalk.surface.terrains import hills


def slopes_deg(s: Surface) -> np.ndarray:
    """Slope of every triangle from its 3-D normal (independent of the terrain's own code)."""
    c = s.vertices[s.faces]
    n = np.cross(c[:, 1] - c[:, 0], c[:, 2] - c[:, 0])
    return np.degrees(np.arctan2(np.hypot(n[:, 0], n[:, 1]), np.abs(n[:, 2])))


def test_names() -> None:
    assert TERRAINS == ("hills", "jacksboro")


def test_hills_size_and_shape() -> None:
    s = terrain("hills")
    g = s.heightfield
    assert g is not None and (g.rows, g.cols, g.dx, g.dy) == (128, 128, 3.0, 3.0)
    assert s.faces.shape == (2 * 127 * 127, 3)
    (x0, y0, z0), (x1, y1, z1) = s.bounds
    assert (x0, y0, x1, y1) == (-190.5, -190.5, 190.5, 190.5)  # 381 m, centred
    # a walker at 0.5 m x 12 events/s = 6 m/s crosses it in about a minute
    assert 50.0 < (x1 - x0) / (0.5 * 12.0) < 70.0
    # rolling hills tens of metres high, the steepest part 40 degrees, most of it gentle
    assert z0 == 0.0 and 20.0 < z1 < 100.0
    slope = slopes_deg(s)
    assert slope.max() == pytest.approx(40.0, abs=1e-9)
    assert np.median(slope) < 20.0
    assert np.mean(slope > 25.0) > 0.01  # some steep parts
    assert s.default_start == (0.0, 0.0, 0.0) and s.ground(0.0, 0.0) is not None


def test_hills_is_deterministic_for_a_seed() -> None:
    a, b, c = hills(seed=3), hills(seed=3), hills(seed=4)
    np.testing.assert_array_equal(a.vertices, b.vertices)
    assert not np.array_equal(a.vertices, c.vertices)
    np.testing.assert_array_equal(terrain("hills").vertices, hills().vertices)


def test_terrains_are_cached() -> None:
    assert terrain("hills") is terrain("hills")
    assert terrain("hills", seed=5) is terrain("hills", seed=5)
    assert terrain("hills", seed=5) is not terrain("hills")


def test_jacksboro_matches_the_dem_file() -> None:
    s = terrain("jacksboro")
    path = matplotlib.cbook.get_sample_data("jacksboro_fault_dem.npz", asfileobj=False)
    with np.load(path, allow_pickle=False) as data:
        dem = data["elevation"].astype(np.float64)
    assert dem.shape == (344, 403)
    g = s.heightfield
    assert g is not None and (g.rows, g.cols) == (344, 403)
    assert len(s.faces) == 2 * 343 * 402  # 275,772 triangles
    assert (s.bounds[0][2], s.bounds[1][2]) == (236.0, 1076.0)
    # 3 arc-seconds: 92.6 m north-south, times cos(latitude) east-west (centre 36.59 N)
    assert g.dy == pytest.approx(92.6, abs=1e-9)
    assert g.dx == pytest.approx(92.6 * math.cos(math.radians(36.5896)), rel=1e-5)
    # row 0 is the north edge: the file's first row is along max y, its first column at min x
    (x0, y0, _), (x1, y1, _) = s.bounds
    for row, col, x, y in [(0, 0, x0, y1), (0, 402, x1, y1), (343, 0, x0, y0), (343, 402, x1, y0)]:
        assert s.ground(x, y).z == dem[row, col]
    # centred on the origin
    assert x0 == pytest.approx(-x1) and y0 == pytest.approx(-y1)


def test_resolve_terrain_takes_names_and_paths(tmp_path, ralph_ground_path) -> None:
    assert resolve_terrain("hills") is terrain("hills")
    assert len(resolve_terrain(str(ralph_ground_path)).faces) == 2040
    assert len(resolve_terrain(ralph_ground_path).faces) == 2040
    with pytest.raises(
        SurfaceError, match=r"not a built-in terrain \(hills, jacksboro\) and no such file"
    ):
        resolve_terrain("mountains")
    with pytest.raises(SurfaceError, match="no such file"):
        resolve_terrain(str(tmp_path / "missing.ply"))
    with pytest.raises(SurfaceError, match="unknown terrain 'mountains'"):
        terrain("mountains")
    with pytest.raises(SurfaceError, match="bad option"):
        terrain("jacksboro", seed=1)
