"""The compiled ground-query paths against the plain numpy reference, on adversarial inputs."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import Delaunay

import surfwalk.surface.grid_index as grid_index
from surfwalk.surface import _kernels
from surfwalk.surface.grid_index import GridIndex
from surfwalk.surface.heightfield import HeightfieldIndex, heightfield_mesh
from surfwalk.surface.reference import ground_reference
from surfwalk.surface.watertight import vertical_hit_numpy

HEIGHT_TOL_M = 1e-9
UTM_OFFSETS = [(0.0, 0.0), (500_000.0, 4_000_000.0), (4_000_000.25, 500_000.5)]


def delaunay_mesh(offset=(0.0, 0.0), n=400, seed=2):
    """A Delaunay triangulation of random points in a 50 m square, smooth heights."""
    rng = np.random.default_rng(seed)
    xy = rng.uniform(0.0, 50.0, size=(n, 2))
    xy = np.vstack([xy, [[0.0, 0.0], [50.0, 0.0], [50.0, 50.0], [0.0, 50.0]]])
    faces = Delaunay(xy).simplices.astype(np.int64)
    z = 10.0 * np.sin(xy[:, 0] / 7.0) * np.cos(xy[:, 1] / 5.0)
    return np.column_stack([xy + np.asarray(offset), z]), faces


def adversarial_points(v, f, rng, n_random=1000):
    """Random points, every vertex, every edge midpoint, points a third along edges."""
    lo, hi = v[:, :2].min(axis=0), v[:, :2].max(axis=0)
    e = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    a, b = v[e[:, 0], :2], v[e[:, 1], :2]
    return np.concatenate(
        [rng.uniform(lo, hi, size=(n_random, 2)), v[:, :2], 0.5 * (a + b), a + (b - a) / 3.0]
    )


def contains(v, f, face, p, tol_m=1e-9):
    """Whether the triangle contains p up to tol_m: a point an ulp off a shared edge may be
    classified on either side depending on how coordinates were rounded (a tie)."""
    a, b, c = (v[f[face, k], :2] - p for k in range(3))
    hit, _ = vertical_hit_numpy(v[f[face, 0]], v[f[face, 1]], v[f[face, 2]], np.asarray(p))
    if hit:
        return True
    area2 = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
    sign = 1.0 if area2 > 0 else -1.0
    for s, e in ((a, b), (b, c), (c, a)):
        length = float(np.hypot(*(e - s)))
        if sign * (s[0] * e[1] - s[1] * e[0]) / length < -tol_m:  # signed distance of p
            return False
    return True


def check_against_reference(v, f, index, pts, z_ref, n_random):
    rz, rn, rf = ground_reference(v, f, pts, z_ref)
    bz, bn, bf = index.query_batch(pts[:, 0], pts[:, 1], z_ref)
    assert ((bf < 0) == (rf < 0)).all(), "a point found ground in one path only"
    hit = rf >= 0
    assert np.abs(bz[hit] - rz[hit]).max() <= HEIGHT_TOL_M
    assert (bf[:n_random] == rf[:n_random]).all()
    same = hit & (bf == rf)
    assert np.abs(bn[same] - rn[same]).max() < 1e-9
    for i in np.flatnonzero(hit & (bf != rf)):
        assert contains(v, f, bf[i], pts[i])
    return bz, bn, bf


@pytest.mark.parametrize("offset", UTM_OFFSETS)
def test_grid_index_matches_reference_on_delaunay(offset):
    v, f = delaunay_mesh(offset)
    rng = np.random.default_rng(4)
    pts = adversarial_points(v, f, rng)
    index = GridIndex(v, f)
    z_ref = np.full(len(pts), np.inf)
    _, _, bf = check_against_reference(v, f, index, pts, z_ref, 1000)
    # the domain is the convex hull: every point here is inside or on its boundary
    assert (bf >= 0).all()
    # z_ref below everything: no ground anywhere
    assert (index.query_batch(pts[:, 0], pts[:, 1], -100.0)[2] == -1).all()
    # random z_ref: ground only where z <= z_ref
    z_ref = rng.uniform(-12.0, 12.0, len(pts))
    check_against_reference(v, f, index, pts, z_ref, 1000)


def test_heights_do_not_depend_on_the_offset():
    rng = np.random.default_rng(8)
    v0, f = delaunay_mesh()
    pts = rng.uniform(1.0, 49.0, size=(2000, 2))
    z0, _, f0 = GridIndex(v0, f).query_batch(pts[:, 0], pts[:, 1], np.inf)
    for off in UTM_OFFSETS[1:]:
        v = v0.copy()
        v[:, :2] += off
        z, _, face = GridIndex(v, f).query_batch(pts[:, 0] + off[0], pts[:, 1] + off[1], np.inf)
        # moving the mesh rounds each coordinate by up to half an ulp of the offset
        assert np.abs(z - z0).max() < 1e-8
        assert (face == f0).mean() > 0.999


@pytest.mark.parametrize("offset", UTM_OFFSETS)
def test_heightfield_grid_and_reference_agree_on_one_heightmap(offset):
    rng = np.random.default_rng(6)
    z = rng.normal(scale=15.0, size=(12, 17))
    dx, dy = 0.9, 1.7
    v, f = heightfield_mesh(z, dx, dy, *offset)
    hf = HeightfieldIndex(z, dx, dy, *offset)
    grid = GridIndex(v, f)
    pts = adversarial_points(v, f, rng, n_random=800)
    z_ref = np.where(rng.random(len(pts)) < 0.5, np.inf, rng.uniform(-30.0, 30.0, len(pts)))
    hz, hn, hfc = check_against_reference(v, f, hf, pts, z_ref, 800)
    gz, gn, gfc = check_against_reference(v, f, grid, pts, z_ref, 800)
    assert (hfc[:800] == gfc[:800]).all()
    hit = hfc >= 0
    assert np.abs(hz[hit] - gz[hit]).max() <= HEIGHT_TOL_M
    np.testing.assert_allclose(hn[:800][hit[:800]], gn[:800][hit[:800]], atol=1e-12)


def test_scalar_batch_serial_parallel_and_ordered_paths_agree(monkeypatch):
    v, f = delaunay_mesh(UTM_OFFSETS[1], n=300, seed=9)
    index = GridIndex(v, f)
    rng = np.random.default_rng(10)
    n = 4000
    pts = np.concatenate([rng.uniform(v[:, :2].min(0) - 1, v[:, :2].max(0) + 1, (n, 2)), v[:, :2]])
    z_ref = rng.uniform(-12.0, 12.0, len(pts))
    z_ref[::3] = np.inf
    serial = index.query_batch(pts[:, 0], pts[:, 1], z_ref, parallel=False)
    monkeypatch.setattr(grid_index, "SORT_MIN_BATCH", 10**9)
    parallel = index.query_batch(pts[:, 0], pts[:, 1], z_ref, parallel=True)
    monkeypatch.setattr(grid_index, "SORT_MIN_BATCH", 1)
    monkeypatch.setattr(grid_index, "SORT_MIN_INDEX_BYTES", 0)
    ordered = index.query_batch(pts[:, 0], pts[:, 1], z_ref, parallel=True)
    ordered_serial = index.query_batch(pts[:, 0], pts[:, 1], z_ref, parallel=False)
    # the same index with absolute int32 rows instead of uint16 offsets ("wide")
    monkeypatch.setattr(_kernels, "UINT16_SPAN", 0)
    wide_index = GridIndex(v, f)
    assert wide_index.params[_kernels.P_WIDE] == 1.0 and index.params[_kernels.P_WIDE] == 0.0
    wide = wide_index.query_batch(pts[:, 0], pts[:, 1], z_ref, parallel=False)
    for other in (parallel, ordered, ordered_serial, wide):
        for a, b in zip(serial, other, strict=True):
            np.testing.assert_array_equal(a, b)
    for i in range(0, len(pts), 7):
        q = index.query(float(pts[i, 0]), float(pts[i, 1]), float(z_ref[i]))
        assert q[4] == serial[2][i]
        if q[4] >= 0:
            assert q[0] == serial[0][i] and np.array_equal(q[1:4], serial[1][i])
    assert (serial[2] == -1).any() and (serial[2] >= 0).any()


@pytest.mark.parametrize("n_chunks", [1, 2, 3])
def test_bucketing_is_a_permutation_grouped_by_tile(n_chunks):
    v, f = delaunay_mesh()
    index = GridIndex(v, f)
    rng = np.random.default_rng(12)
    s = index.cell_size
    gx0, gy0 = index.params[0] + index.cx, index.params[1] + index.cy
    ny, nx = index.shape
    margin = 1e-6
    xs = rng.uniform(gx0 + margin, gx0 + nx * s - margin, 3000)
    ys = rng.uniform(gy0 + margin, gy0 + ny * s - margin, 3000)
    zr = rng.normal(size=3000)
    xs[::10] = gx0 - 1.0  # outside: key 0, first
    bx, by, bz = np.empty(3000), np.empty(3000), np.empty(3000)
    idx = np.empty(3000, dtype=np.int64)
    _kernels.grid_bucket(index.params, xs, ys, zr, 4, n_chunks, bx, by, bz, idx)
    assert np.array_equal(np.sort(idx), np.arange(3000))
    assert np.array_equal(bx, xs[idx]) and np.array_equal(by, ys[idx])
    assert np.array_equal(bz, zr[idx])
    tiles_x = -(-nx // 4)
    key = (np.floor((ys - gy0) / s) // 4) * tiles_x + np.floor((xs - gx0) / s) // 4 + 1
    key[::10] = 0
    assert (np.diff(key[idx]) >= 0).all()
    # within a tile the input order is kept (a stable sort)
    same = np.diff(key[idx]) == 0
    assert (np.diff(idx)[same] > 0).all()


def test_shared_edges_are_watertight_at_large_offsets():
    # two triangles sharing the edge (P, Q); points on and next to the edge
    bx, by = 500_000.0, 4_000_000.0
    p, q = np.array([bx, by]), np.array([bx + 3.0, by + 1.0])
    left, right = np.array([bx + 0.5, by + 2.0]), np.array([bx + 2.5, by - 1.0])
    v = np.array([[*p, 1.0], [*q, 2.0], [*left, 3.0], [*right, 0.0]])
    f = np.array([[0, 1, 2], [1, 0, 3]])
    index = GridIndex(v, f)
    t = np.linspace(0.01, 0.99, 2001)  # the two triangles cover only the edge's interior
    on_edge = p + t[:, None] * (q - p)  # rounded: on, or an ulp beside, the edge
    near = on_edge.copy()
    near[:, 1] = np.nextafter(near[:, 1], np.inf)
    for pts in (on_edge, near, np.column_stack([on_edge[:, 0], np.nextafter(on_edge[:, 1], 0)])):
        z, _, face = index.query_batch(pts[:, 0], pts[:, 1], np.inf)
        assert (face >= 0).all()
        np.testing.assert_allclose(z, 1.0 + t, atol=1e-9)
    # the numpy twin of the test: an exact vertex hits both triangles
    hits = [vertical_hit_numpy(v[f[k, 0]], v[f[k, 1]], v[f[k, 2]], q)[0] for k in range(2)]
    assert all(hits)
