"""HeightfieldIndex and heightfield_mesh against hand-derived values and the exact reference."""

from __future__ import annotations

import math

import numpy as np
import pytest

from surfwalk.errors import UsageError
from surfwalk.surface.heightfield import HeightfieldIndex, heightfield_mesh
from surfwalk.surface.reference import ground_reference
from surfwalk.surface.watertight import vertical_hit_numpy

HEIGHT_TOL_M = 1e-9


def contains(vertices, faces, face, p) -> bool:
    """Whether triangle `face` contains the point p (inclusive, world coordinates)."""
    a, b, c = (vertices[faces[face, k]] for k in range(3))
    hit, _ = vertical_hit_numpy(a, b, c, np.asarray(p, dtype=np.float64))
    return bool(hit)


def test_mesh_follows_the_convention_on_a_2x3_grid():
    z = np.array([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]])
    v, f = heightfield_mesh(z, 2.0, 3.0, 10.0, 20.0, z_scale=0.5)
    # vertex row*C + col at x = x0 + col*dx, y = y0 + (R-1-row)*dy, z = z_scale * z
    assert v.tolist() == [
        [10.0, 23.0, 0.5], [12.0, 23.0, 1.0], [14.0, 23.0, 1.5],
        [10.0, 20.0, 2.0], [12.0, 20.0, 2.5], [14.0, 20.0, 3.0],
    ]  # fmt: skip
    # cell (0, c): NW = c, NE = c+1, SW = 3+c, SE = 4+c; faces (SW, SE, NE), (SW, NE, NW)
    assert f.tolist() == [[3, 4, 1], [3, 1, 0], [4, 5, 2], [4, 2, 1]]
    assert f.dtype == np.int64 and v.dtype == np.float64
    # every face counter-clockwise seen from above
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    area2 = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    assert (area2 > 0).all()


@pytest.mark.parametrize("path", ["query", "query_python"])
def test_one_cell_by_hand(path):
    # NW = 0, NE = 1, SW = 2, SE = 5 at (0,1), (1,1), (0,0), (1,0)
    hf = HeightfieldIndex(np.array([[0.0, 1.0], [2.0, 5.0]]), 1.0, 1.0, 0.0, 0.0)
    query = getattr(hf, path)
    # above the diagonal: the plane through (0,0,2), (1,1,1), (0,1,0) is z = 2 + x - 2y
    z, nx, ny, nz, face = query(0.25, 0.5)
    assert face == 1
    assert z == pytest.approx(1.25, abs=1e-15)
    assert (nx, ny, nz) == pytest.approx(np.array([-1.0, 2.0, 1.0]) / math.sqrt(6), abs=1e-15)
    # below it: the plane through (0,0,2), (1,0,5), (1,1,1) is z = 2 + 3x - 4y
    z, nx, ny, nz, face = query(0.75, 0.25)
    assert face == 0
    assert z == pytest.approx(3.25, abs=1e-15)
    assert (nx, ny, nz) == pytest.approx(np.array([-3.0, 4.0, 1.0]) / math.sqrt(26), abs=1e-15)
    # on the diagonal both planes give 2 - x; the lower face index wins the tie
    z, *_, face = query(0.5, 0.5)
    assert face == 0 and z == pytest.approx(1.5, abs=1e-15)


@pytest.mark.parametrize("path", ["query", "query_python"])
def test_z_ref_and_outside(path):
    hf = HeightfieldIndex(np.array([[0.0, 1.0], [2.0, 5.0]]), 1.0, 1.0, 0.0, 0.0)
    query = getattr(hf, path)
    assert query(0.25, 0.5, 1.25)[4] == 1  # z == z_ref is ground
    miss = query(0.25, 0.5, np.nextafter(1.25, -np.inf))
    assert miss[4] == -1 and math.isnan(miss[0])
    for x, y in [(-1e-12, 0.5), (0.5, 1.0 + 1e-12), (np.nextafter(1.0, 2.0), 0.5), (0.5, -1e-300)]:
        assert query(x, y)[4] == -1
    for x, y in [(0.0, 0.0), (1.0, 1.0), (0.0, 0.5), (1.0, 0.3), (0.5, 0.0), (0.5, 1.0)]:
        assert query(x, y)[4] >= 0, (x, y)


@pytest.mark.parametrize("offset", [(0.0, 0.0), (500_000.1, 4_000_000.3)])
def test_matches_reference_everywhere(offset):
    rng = np.random.default_rng(3)
    rows, cols, dx, dy = 9, 11, 0.7, 1.3
    z = rng.normal(scale=20.0, size=(rows, cols))
    x0, y0 = offset
    v, f = heightfield_mesh(z, dx, dy, x0, y0)
    hf = HeightfieldIndex(z, dx, dy, x0, y0)
    lo, hi = v[:, :2].min(axis=0), v[:, :2].max(axis=0)
    edges = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    pts = np.concatenate(
        [
            rng.uniform(lo, hi, size=(500, 2)),  # interior (never on an edge)
            v[:, :2],  # every vertex, boundary ones included
            0.5 * (v[edges[:, 0], :2] + v[edges[:, 1], :2]),  # every edge midpoint
            0.25 * v[edges[:, 0], :2] + 0.75 * v[edges[:, 1], :2],  # other points on edges
        ]
    )
    z_ref = rng.uniform(-40.0, 40.0, size=len(pts))
    z_ref[: len(pts) // 2] = np.inf
    rz, rn, rf = ground_reference(v, f, pts, z_ref)
    bz, bn, bf = hf.query_batch(pts[:, 0], pts[:, 1], z_ref)
    assert ((bf < 0) == (rf < 0)).all()
    hit = rf >= 0
    assert np.abs(bz[hit] - rz[hit]).max() <= HEIGHT_TOL_M
    # random points: exactly the reference's triangle and normal
    assert (bf[:500] == rf[:500]).all()
    assert np.abs(bn[:500][hit[:500]] - rn[:500][hit[:500]]).max() < 1e-12
    # points on edges and vertices: a triangle that contains the point (ties)
    for i in np.flatnonzero(hit & (bf != rf)):
        assert contains(v, f, bf[i], pts[i]), (i, pts[i], bf[i], rf[i])
    # the scalar compiled and plain-Python paths give the same answers, bit for bit
    for query in (hf.query, hf.query_python):
        for i in range(len(pts)):
            q = query(float(pts[i, 0]), float(pts[i, 1]), float(z_ref[i]))
            assert q[4] == bf[i]
            if bf[i] >= 0:
                assert q[0] == bz[i] and np.array_equal(q[1:4], bn[i])


def test_one_thread_and_all_cores_agree():
    rng = np.random.default_rng(5)
    z = rng.normal(size=(30, 40))
    hf = HeightfieldIndex(z, 1.0, 1.0, 0.0, 0.0)
    n = 5000
    xs = rng.uniform(-1.0, 40.0, n)
    ys = rng.uniform(-1.0, 30.0, n)
    zr = rng.uniform(-2.0, 2.0, n)
    one = hf.query_batch(xs, ys, zr, parallel=False)
    all_cores = hf.query_batch(xs, ys, zr, parallel=True)
    for a, b in zip(one, all_cores, strict=True):
        np.testing.assert_array_equal(a, b)
    assert (one[2] == -1).any() and (one[2] >= 0).any()


def test_bad_arguments():
    with pytest.raises(UsageError, match="2-D"):
        HeightfieldIndex(np.zeros(5), 1.0, 1.0, 0.0, 0.0)
    with pytest.raises(UsageError, match="dx"):
        HeightfieldIndex(np.zeros((2, 2)), 0.0, 1.0, 0.0, 0.0)
    with pytest.raises(UsageError, match="dy"):
        heightfield_mesh(np.zeros((2, 2)), 1.0, math.nan, 0.0, 0.0)
    with pytest.raises(UsageError, match="length"):
        HeightfieldIndex(np.zeros((2, 2)), 1.0, 1.0, 0.0, 0.0).query_batch([0.5], [0.5, 0.2], 1.0)
