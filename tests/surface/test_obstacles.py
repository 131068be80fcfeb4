"""The obstacle index (non-walkable triangles near a point) against brute force."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from numba import njit

from surfwalk.errors import UsageError
from surfwalk.surface import Surface
from surfwalk.surface._obstacle_kernels import obstacle_nearest, obstacles_near

RALPH_TERRAIN_FACES = 2040  # data/ralph/README.md: terrain is faces [0, 2040)


def brute_distances(corners: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Distance from p to each triangle (k, 3, 3), by a different route than the kernel: the
    projection onto the plane when it falls inside, else the nearest of the three edges."""
    a, b, c = corners[:, 0], corners[:, 1], corners[:, 2]
    n = np.cross(b - a, c - a)
    nn = np.einsum("ij,ij->i", n, n)
    t = np.einsum("ij,ij->i", p - a, n) / nn
    q = p - t[:, None] * n
    inside = np.ones(len(a), bool)
    for u, v in ((a, b), (b, c), (c, a)):
        inside &= np.einsum("ij,ij->i", np.cross(v - u, q - u), n) >= 0
    d_plane = np.abs(t) * np.sqrt(nn)
    best = np.full(len(a), np.inf)
    for u, v in ((a, b), (b, c), (c, a)):
        e = v - u
        s = np.clip(np.einsum("ij,ij->i", p - u, e) / np.einsum("ij,ij->i", e, e), 0, 1)
        best = np.minimum(best, np.linalg.norm(p - (u + s[:, None] * e), axis=1))
    return np.where(inside, np.minimum(d_plane, best), best)


@pytest.fixture(scope="module")
def ralph_all() -> Surface:
    path = Path(__file__).resolve().parents[2] / "data" / "ralph" / "ralph_world_all.ply"
    return Surface.load(path, walkable=f"0:{RALPH_TERRAIN_FACES}")


def test_ralph_near_queries_match_brute_force(ralph_all) -> None:
    s = ralph_all
    obstacles = ~s.walkable
    area = np.linalg.norm(
        np.cross(
            s.vertices[s.faces[:, 1]] - s.vertices[s.faces[:, 0]],
            s.vertices[s.faces[:, 2]] - s.vertices[s.faces[:, 0]],
        ),
        axis=1,
    )
    ids = np.flatnonzero(obstacles & (area > 0))
    corners = s.vertices[s.faces[ids]]
    rng = np.random.default_rng(5)
    (x0, y0, z0), (x1, y1, z1) = s.bounds
    checked = found = 0
    for _ in range(300):
        p = rng.uniform([x0 - 5, y0 - 5, z0], [x1 + 5, y1 + 5, z1])
        r = float(rng.choice([0.0, 0.5, 1.0, 3.0, 12.0]))
        d = brute_distances(corners, p)
        faces, points = s.obstacles.near(*p, r)
        clear = np.abs(d - r) > 1e-9  # leave out the triangles at the radius to rounding
        want = set(ids[(d <= r) & clear].tolist())
        got = set(faces.tolist())
        assert want <= got, p
        assert got - want <= set(ids[~clear].tolist())
        assert len(set(faces.tolist())) == len(faces)  # each triangle once
        # the reported closest points are on the triangles, at the brute-force distance
        by_face = dict(zip(ids.tolist(), d, strict=True))
        for f, q in zip(faces, points, strict=True):
            assert abs(np.linalg.norm(q - p) - by_face[int(f)]) < 1e-9
        nearest = s.obstacles.nearest(*p, r)
        if want:
            assert nearest is not None
            assert abs(nearest[0] - d[d <= r].min()) < 1e-9
        elif not (~clear).any():
            assert nearest is None
        checked += 1
        found += len(want)
    assert checked == 300 and found > 200  # the test met many obstacles


def test_no_mask_no_obstacles_and_walls_count() -> None:
    ground = np.array([[0, 0, 0], [10, 0, 0], [10, 10, 0], [0, 10, 0]], float)
    wall = np.array([[5, 0, 0], [5, 10, 0], [5, 5, 3]], float)  # vertical: zero xy area
    v = np.vstack([ground, wall])
    f = np.array([[0, 1, 2], [0, 2, 3], [4, 5, 6]])
    assert Surface.from_arrays(v, f).obstacles.near(5.0, 5.0, 1.0, 100.0)[0].size == 0
    s = Surface.from_arrays(v, f, walkable=np.array([True, True, False]))
    faces, points = s.obstacles.near(4.5, 5.0, 1.0, 0.6)
    assert faces.tolist() == [2]
    np.testing.assert_allclose(points[0], [5.0, 5.0, 1.0], atol=1e-12)
    assert s.obstacles.near(4.0, 5.0, 1.0, 0.9)[0].size == 0
    d, _q, face = s.obstacles.nearest(2.0, 5.0, 1.0)
    assert (face, d) == (2, 3.0)
    # the wall is never ground: the ground under it is the floor
    assert s.ground(5.0, 5.0).face in (0, 1)


def test_bad_query_arguments() -> None:
    s = Surface.from_arrays(np.eye(3), [[0, 1, 2]], walkable=np.array([False]))
    with pytest.raises(UsageError, match="radius"):
        s.obstacles.near(0, 0, 0, -1.0)
    with pytest.raises(UsageError, match="finite"):
        s.obstacles.near(math.nan, 0, 0, 1.0)
    with pytest.raises(UsageError, match="numbers"):
        s.obstacles.near("a", 0, 0, 1.0)  # type: ignore[arg-type]


@njit(cache=False)
def _count_from_a_kernel(buf, xs, ys, zs, radius):  # pragma: no cover
    """What a caller's compiled code does: the kernels called from inside njit."""
    out_f = np.empty(16, dtype=np.int64)
    out_p = np.empty((16, 3))
    total = 0
    nearest = np.empty(xs.shape[0], dtype=np.int64)
    for i in range(xs.shape[0]):
        total += obstacles_near(buf, xs[i], ys[i], zs[i], radius, out_f, out_p)
        nearest[i] = obstacle_nearest(buf, xs[i], ys[i], zs[i], radius)[4]
    return total, nearest


def test_kernels_are_callable_from_compiled_code(ralph_all) -> None:
    rng = np.random.default_rng(9)
    xs = rng.uniform(-120, 70, 200)
    ys = rng.uniform(-70, 50, 200)
    zs = np.array(
        [
            ralph_all.ground(x, y).z + 1.0 if ralph_all.ground(x, y) else 0.0
            for x, y in zip(xs, ys, strict=True)
        ]
    )
    total, nearest = _count_from_a_kernel(ralph_all.obstacles.buf, xs, ys, zs, 1.0)
    want = sum(
        len(ralph_all.obstacles.near(x, y, z, 1.0)[0]) for x, y, z in zip(xs, ys, zs, strict=True)
    )
    assert total == want
    for x, y, z, f in zip(xs, ys, zs, nearest, strict=True):
        hit = ralph_all.obstacles.nearest(x, y, z, 1.0)
        assert f == (-1 if hit is None else hit[2])
