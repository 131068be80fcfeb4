"""The coverage grid (motion/coverage.py): every point of a marked cell has ground."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from surfwalk.motion.coverage import coverage_of
from surfwalk.surface import Surface, terrain

RALPH = Path(__file__).resolve().parents[2] / "data" / "ralph" / "ralph_world_all.ply"


def _points_in_marked_cells(surface: Surface, n: int = 50_000) -> tuple[np.ndarray, float]:
    """n random points in the marked cells, and the share of cells marked."""
    cov, (x0, y0, inv_s) = coverage_of(surface)
    jj, ii = np.nonzero(cov)
    assert ii.size > 0
    rng = np.random.default_rng(7)
    k = rng.integers(0, ii.size, n)
    u = rng.random((n, 2))
    pts = np.column_stack((x0 + (ii[k] + u[:, 0]) / inv_s, y0 + (jj[k] + u[:, 1]) / inv_s))
    return pts, float(cov.mean())


def _hills_mesh() -> Surface:
    h = terrain("hills")
    return Surface.from_arrays(h.vertices, h.faces)


def test_marked_cells_of_a_terrain_mesh_have_ground_and_most_cells_are_marked() -> None:
    s = _hills_mesh()
    pts, share = _points_in_marked_cells(s)
    face = s.ground_batch(pts, None)[2]
    assert np.all(face >= 0)
    assert share > 0.9  # only the cells along the outer edge are not


def test_a_hole_and_unshared_vertices_are_not_marked() -> None:
    h = terrain("hills")
    v, f = h.vertices, h.faces
    centre = v[f].mean(axis=1)
    hole = np.hypot(centre[:, 0] - 20.0, centre[:, 1] + 30.0) < 25.0
    f = f[~hole]
    # every face its own three vertices: no index shared, only positions
    s = Surface.from_arrays(v[f].reshape(-1, 3), np.arange(3 * len(f)).reshape(-1, 3))
    pts, share = _points_in_marked_cells(s)
    assert np.all(s.ground_batch(pts, None)[2] >= 0)
    assert share > 0.85
    cov, (x0, y0, inv_s) = coverage_of(s)
    j, i = int((-30.0 - y0) * inv_s), int((20.0 - x0) * inv_s)
    assert cov[j, i] == 0.0  # the middle of the hole


def test_only_walkable_faces_count_on_ralphs_scene() -> None:
    s = Surface.load(RALPH, walkable="0:2040")
    pts, share = _points_in_marked_cells(s, 20_000)
    assert np.all(s.ground_batch(pts, None)[2] >= 0)
    assert share > 0.3
