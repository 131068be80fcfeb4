"""GridIndex on hand-made meshes: layers, degenerate and vertical triangles, cells, bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial import Delaunay

from surfwalk.errors import SurfaceError
from surfwalk.surface import _kernels
from surfwalk.surface.grid_index import GridIndex
from surfwalk.surface.reference import ground_reference


def square(x0, y0, size, z, first_vertex=0):
    """Two CCW triangles covering [x0, x0+size] x [y0, y0+size] at constant height z."""
    v = np.array(
        [[x0, y0, z], [x0 + size, y0, z], [x0 + size, y0 + size, z], [x0, y0 + size, z]], float
    )
    f = np.array([[0, 1, 2], [0, 2, 3]]) + first_vertex
    return v, f


def test_bridge_over_a_valley_is_ground_above_and_below():
    ground_v, ground_f = square(0.0, 0.0, 10.0, 0.0)
    bridge_v, bridge_f = square(3.0, 3.0, 2.0, 5.0, first_vertex=4)
    index = GridIndex(np.vstack([ground_v, bridge_v]), np.vstack([ground_f, bridge_f]))
    z, nx, ny, nz, face = index.query(4.0, 4.5)  # under the bridge, from above
    assert (z, face) == (5.0, 3) and (nx, ny, nz) == (0.0, 0.0, 1.0)
    assert index.query(4.0, 4.5, 4.9)[:1] == (0.0,)  # walking under the bridge
    assert index.query(4.0, 4.5, 4.9)[4] in (0, 1)
    assert index.query(4.0, 4.5, 5.0)[0] == 5.0  # exactly at the deck
    assert index.query(4.0, 4.5, -0.1)[4] == -1  # below everything
    assert index.query(8.0, 8.0)[0] == 0.0  # beside the bridge


def test_vertical_and_degenerate_triangles_are_never_ground():
    ground_v, ground_f = square(0.0, 0.0, 4.0, 1.0)
    wall = np.array([[1.0, 1.0, 0.0], [3.0, 3.0, 0.0], [2.0, 2.0, 9.0]])  # vertical, above
    sliver_line = np.array([[0.0, 0.0, 7.0], [4.0, 4.0, 7.0], [2.0, 2.0, 8.0]])  # collinear xy
    point = np.array([[2.0, 2.0, 6.0], [2.0, 2.0, 6.0], [2.0, 2.0, 6.0]])
    v = np.vstack([ground_v, wall, sliver_line, point])
    f = np.vstack([ground_f, [[4, 5, 6], [7, 8, 9], [10, 11, 12]]])
    index = GridIndex(v, f)
    for x, y in [(2.0, 2.0), (1.5, 1.5), (3.0, 3.0), (1.0, 1.0)]:
        z, *_, face = index.query(x, y)
        assert z == 1.0 and face in (0, 1), (x, y, z, face)
    only_bad = GridIndex(v[4:], f[2:] - 4)
    assert only_bad.query(2.0, 2.0)[4] == -1
    z, n, face = only_bad.query_batch([2.0, 1.0], [2.0, 1.0], np.inf)
    assert (face == -1).all() and np.isnan(z).all() and np.isnan(n).all()


def test_sliver_triangles_match_the_reference():
    rng = np.random.default_rng(11)
    # a fan of very thin triangles around the origin, apex heights random
    k = 200
    angles = np.sort(rng.uniform(0.0, 2.0 * np.pi, k))
    angles = np.append(angles, angles[0] + 2.0 * np.pi)
    rim = np.column_stack([np.cos(angles), np.sin(angles), rng.normal(size=k + 1)])
    v = np.vstack([[0.0, 0.0, 3.0], rim])
    f = np.column_stack([np.zeros(k, int), np.arange(1, k + 1), np.arange(2, k + 2)])
    index = GridIndex(v, f)
    r = np.sqrt(rng.uniform(0.0, 0.95, 3000))
    t = rng.uniform(0.0, 2.0 * np.pi, 3000)
    pts = np.column_stack([r * np.cos(t), r * np.sin(t)])
    pts = np.vstack([pts, 0.5 * v[1:-1, :2], [[0.0, 0.0]]])  # spokes and the apex
    rz, _, rf = ground_reference(v, f, pts)
    bz, _, bf = index.query_batch(pts[:, 0], pts[:, 1], np.inf)
    assert (bf >= 0).all() and (rf >= 0).all()
    assert np.abs(bz - rz).max() < 1e-9
    assert (bf[:3000] == rf[:3000]).mean() > 0.999  # random points: the same triangle


def test_points_on_cell_boundaries_always_hit():
    # a 10 x 10 unit grid with cells of 0.5 m: many points lie exactly on cell edges
    n = 11
    xs, ys = np.meshgrid(np.arange(n, dtype=float), np.arange(n, dtype=float))
    v = np.column_stack([xs.ravel(), ys.ravel(), (xs * 0.3 + ys * 0.1).ravel()])
    q = (np.arange(n - 1)[:, None] * n + np.arange(n - 1)).ravel()
    f = np.vstack([np.column_stack([q, q + 1, q + n + 1]), np.column_stack([q, q + n + 1, q + n])])
    for cell_size in (0.5, 1.0, 2.5, 0.37):
        index = GridIndex(v, f, cell_size=cell_size)
        g = np.arange(0.0, 10.0 + 1e-9, 0.125)
        px, py = np.meshgrid(g, g)
        z, _, face = index.query_batch(px.ravel(), py.ravel(), np.inf)
        assert (face >= 0).all(), cell_size
        np.testing.assert_allclose(z, 0.3 * px.ravel() + 0.1 * py.ravel(), rtol=0, atol=1e-12)
    outside = index.query_batch([-1e-9, 10.0 + 1e-9, 5.0], [5.0, 5.0, 10.000001], np.inf)[2]
    assert (outside == -1).all()


def test_index_reports_its_size():
    v, f = square(0.0, 0.0, 1.0, 0.0)
    index = GridIndex(v, f)
    # its own arrays and its copy of the vertices (a Surface shares its own: not counted)
    assert index.nbytes == index.ints.nbytes + index.params.nbytes + index.vertices.nbytes
    assert index.corners.shape == (2, 3)
    shared = GridIndex(index.vertices, f, share_vertices=True)
    assert shared.vertices is index.vertices
    assert shared.nbytes == index.nbytes - index.vertices.nbytes
    # every triangle is listed in every cell its box touches, and nowhere else
    assert index.cell_counts().sum() == index.n_refs >= 2
    assert sorted(index.face_id.tolist()) == [0, 1]
    assert index.n_faces == 2


def test_bad_input():
    v, f = square(0.0, 0.0, 1.0, 0.0)
    with pytest.raises(SurfaceError, match="outside the vertex array"):
        GridIndex(v, f + 3)
    with pytest.raises(SurfaceError, match="NaN"):
        GridIndex(np.where(v == 1.0, math.nan, v), f)
    with pytest.raises(SurfaceError, match="shape"):
        GridIndex(v[:, :2], f)
    with pytest.raises(SurfaceError, match="cell_size"):
        GridIndex(v, f, cell_size=-1.0)


def test_cells_list_exactly_the_triangles_whose_padded_box_they_touch():
    # an independent numpy construction of the lists from the documented layout
    rng = np.random.default_rng(5)
    xy = rng.uniform(0.0, 30.0, size=(300, 2))
    f = Delaunay(xy).simplices
    v = np.column_stack([xy + np.array([500_000.0, 4_000_000.0]), rng.normal(size=300)])
    index = GridIndex(v, f)
    p = index.params
    gx0, gy0, inv_s = p[0], p[1], p[2]
    ny, nx = index.shape
    face_id = index.face_id
    assert sorted(face_id.tolist()) == list(range(len(f)))
    # rows are the triangles' vertex indices, in face_id order; the vertices are a copy
    np.testing.assert_array_equal(index.corners, f[face_id])
    np.testing.assert_array_equal(index.vertices, v)
    assert not np.shares_memory(index.vertices, v)
    rel = v[f[face_id]] - np.array([index.cx, index.cy, 0.0])
    # rows are sorted by the cell of their centroid
    centroid = rel[:, :, :2].mean(axis=1)
    key = np.floor((centroid[:, 1] - gy0) * inv_s) * nx + np.floor((centroid[:, 0] - gx0) * inv_s)
    assert (np.diff(key) >= 0).all()
    # decode every cell's list (uint16 offsets from its base row) and compare with box overlap
    n_cells = nx * ny + 1
    cells = index.ints[: 2 * n_cells + 2]
    ids16 = index.ints[int(p[_kernels.P_IDS]) :].view(np.uint16)
    pad = 1e-9 * 30.0 * 2  # any pad below a cell's fraction: boxes are compared with slack
    lo = rel[:, :, :2].min(axis=1)
    hi = rel[:, :, :2].max(axis=1)
    for c in range(nx * ny):
        i, j = c % nx, c // nx
        base = cells[2 * c + 1] & _kernels.BASE_MASK  # the top bit: SINGLE_LAYER
        rows = base - ids16[cells[2 * c] : cells[2 * c + 2]].astype(np.int64)
        assert (np.diff(rows) < 0).all()  # descending from the base row
        x0, y0 = gx0 + i / inv_s, gy0 + j / inv_s
        x1, y1 = x0 + 1 / inv_s, y0 + 1 / inv_s
        surely = (lo[:, 0] < x1 - pad) & (hi[:, 0] > x0 + pad)
        surely &= (lo[:, 1] < y1 - pad) & (hi[:, 1] > y0 + pad)
        maybe = (lo[:, 0] <= x1 + pad) & (hi[:, 0] >= x0 - pad)
        maybe &= (lo[:, 1] <= y1 + pad) & (hi[:, 1] >= y0 - pad)
        assert set(np.flatnonzero(surely)) <= set(rows.tolist()) <= set(np.flatnonzero(maybe))
    assert cells[2 * (n_cells - 1)] == cells[2 * n_cells]  # the 'outside' cell is empty
