"""The brute-force reference ground query against exact, independently computed answers.

Independent paths: planes z = a x + b y + c (linear interpolation must reproduce them), the
barycentric coordinates scipy's Delaunay computes for its own triangulation (scipy is a test
dependency only), and heights worked out by hand on small meshes.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial import Delaunay

from surfwalk.surface.reference import ground_reference

PLANE = (0.37, -1.25, 4.0)  # z = a x + b y + c


def plane_z(x, y):
    a, b, c = PLANE
    return a * x + b * y + c


def plane_normal():
    a, b, _ = PLANE
    n = np.array([-a, -b, 1.0])
    return n / np.linalg.norm(n)


def delaunay_mesh(n_points: int, seed: int):
    rng = np.random.default_rng(seed)
    pts = rng.uniform(-50.0, 50.0, (n_points, 2))
    tri = Delaunay(pts)
    z = rng.uniform(0.0, 10.0, n_points)
    return tri, np.column_stack([pts, z]), tri.simplices.astype(np.int64)


def test_plane_is_reproduced_on_a_grid(make_grid_mesh) -> None:
    v, f = make_grid_mesh(12, 9, 1.5, 2.0, plane_z)
    rng = np.random.default_rng(1)
    xy = rng.uniform([0, 0], [18, 18], (3000, 2))
    z, normal, face = ground_reference(v, f, xy)
    assert (face >= 0).all()
    np.testing.assert_allclose(z, plane_z(xy[:, 0], xy[:, 1]), rtol=0, atol=1e-12)
    np.testing.assert_allclose(normal, np.broadcast_to(plane_normal(), normal.shape), atol=1e-12)


def test_delaunay_heights_and_faces_match_scipy_barycentric() -> None:
    tri, v, f = delaunay_mesh(400, seed=2)
    rng = np.random.default_rng(3)
    xy = rng.uniform(-60.0, 60.0, (5000, 2))
    z, normal, face = ground_reference(v, f, xy)
    simplex = tri.find_simplex(xy)
    inside = simplex >= 0
    # scipy's own barycentric coordinates: b = T (x - r), third = 1 - b0 - b1
    t = tri.transform[simplex[inside]]
    b01 = np.einsum("nij,nj->ni", t[:, :2], xy[inside] - t[:, 2])
    bary = np.column_stack([b01, 1.0 - b01.sum(axis=1)])
    expected = (bary * v[f[simplex[inside]], 2]).sum(axis=1)
    np.testing.assert_allclose(z[inside], expected, rtol=0, atol=1e-9)
    assert np.array_equal(face[inside], simplex[inside])
    # outside the convex hull there is no ground (scipy's -1), reported as NaN / -1
    assert np.isnan(z[~inside]).all() and (face[~inside] == -1).all()
    assert np.isnan(normal[~inside]).all()
    # normals are unit, up, and perpendicular to the hit triangle's edges
    c = v[f[face[inside]]]
    n = normal[inside]
    np.testing.assert_allclose(np.linalg.norm(n, axis=1), 1.0, atol=1e-12)
    assert (n[:, 2] > 0).all()
    np.testing.assert_allclose(np.einsum("ij,ij->i", n, c[:, 1] - c[:, 0]), 0.0, atol=1e-9)
    np.testing.assert_allclose(np.einsum("ij,ij->i", n, c[:, 2] - c[:, 0]), 0.0, atol=1e-9)


def test_every_vertex_and_every_interior_edge_point_hits() -> None:
    """Watertight: points on shared edges (as computed in float) and at vertices never miss."""
    tri, v, f = delaunay_mesh(300, seed=4)
    z, _, face = ground_reference(v, f, v[:, :2])
    assert (face >= 0).all()
    np.testing.assert_allclose(z, v[:, 2], atol=1e-9)
    # interior edges: those with a neighbouring triangle on both sides
    edges = []
    for s, neighbours in zip(tri.simplices, tri.neighbors, strict=True):
        for k in range(3):
            if neighbours[k] >= 0:
                edges.append((s[(k + 1) % 3], s[(k + 2) % 3]))
    edges = np.array(edges)
    rng = np.random.default_rng(5)
    t = rng.uniform(0.0, 1.0, (len(edges), 1))
    a, b = v[edges[:, 0]], v[edges[:, 1]]
    pts = a + t * (b - a)
    z, _, face = ground_reference(v, f, pts[:, :2])
    assert (face >= 0).all()
    np.testing.assert_allclose(z, pts[:, 2], atol=1e-9)


def test_fan_around_an_irrational_vertex_has_no_crack() -> None:
    # 7 triangles around a centre at awkward float coordinates; query exactly at the centre and
    # at points that are on the spokes up to rounding
    centre = np.array([math.pi, math.e, 1.0])
    angles = np.linspace(0.0, 2.0 * math.pi, 8)[:-1] + 0.1
    ring = np.column_stack([centre[0] + np.cos(angles), centre[1] + np.sin(angles), np.zeros(7)])
    v = np.vstack([centre, ring])
    f = np.array([(0, 1 + k, 1 + (k + 1) % 7) for k in range(7)])
    spokes = centre[:2] + np.outer(np.geomspace(1e-15, 0.5, 40), [1.0, 0.0])
    spokes = np.vstack(
        [spokes]
        + [
            centre[:2] + s * (ring[k, :2] - centre[:2])
            for k in range(7)
            for s in (1e-13, 1e-7, 0.3)
        ]
    )
    z, _, face = ground_reference(v, f, np.vstack([centre[:2], spokes]))
    assert (face >= 0).all()
    assert z[0] == pytest.approx(1.0, abs=1e-12)


def test_points_on_the_outer_boundary_hit(make_grid_mesh) -> None:
    v, f = make_grid_mesh(4, 3, 0.5, 0.25, plane_z)  # spans [0, 2] x [0, 0.75]
    edge_t = np.linspace(0.0, 1.0, 17)
    boundary = np.vstack(
        [
            np.column_stack([2.0 * edge_t, np.zeros(17)]),
            np.column_stack([2.0 * edge_t, np.full(17, 0.75)]),
            np.column_stack([np.zeros(17), 0.75 * edge_t]),
            np.column_stack([np.full(17, 2.0), 0.75 * edge_t]),
        ]
    )
    z, _, face = ground_reference(v, f, boundary)
    assert (face >= 0).all()
    np.testing.assert_allclose(z, plane_z(boundary[:, 0], boundary[:, 1]), atol=1e-12)
    # just outside: no ground
    outside = np.array([[-1e-12, 0.3], [2.0 + 1e-12, 0.3], [1.0, -1e-12], [1.0, 0.75 + 1e-12]])
    z, _, face = ground_reference(v, f, outside)
    assert (face == -1).all() and np.isnan(z).all()


def bridge_mesh():
    """A valley floor z = 0 over [0, 10]^2 and a bridge deck z = 5 over [4, 6] x [0, 10]."""
    floor = np.array([[0, 0, 0], [10, 0, 0], [10, 10, 0], [0, 10, 0]], dtype=float)
    deck = np.array([[4, 0, 5], [6, 0, 5], [6, 10, 5], [4, 10, 5]], dtype=float)
    v = np.vstack([floor, deck])
    f = np.array([[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7]])
    return v, f


def test_multi_layer_rule_under_and_over_a_bridge() -> None:
    v, f = bridge_mesh()
    xy = np.array([[5.0, 5.0]] * 5 + [[2.0, 5.0]])
    z_ref = np.array([1.0, 4.999, 5.0, 100.0, -0.001, 100.0])
    z, _, face = ground_reference(v, f, xy, z_ref)
    # below the deck: the floor; at or above the deck height: the deck; below everything: none
    np.testing.assert_array_equal(z[:4], [0.0, 0.0, 5.0, 5.0])
    assert face[0] in (0, 1) and face[1] in (0, 1)
    assert face[2] in (2, 3) and face[3] in (2, 3)
    assert face[4] == -1 and np.isnan(z[4])
    assert z[5] == 0.0  # beside the bridge only the floor is there
    # z_ref None is +inf: the topmost layer
    z, _, _ = ground_reference(v, f, [[5.0, 5.0]])
    assert z[0] == 5.0


def test_ties_go_to_the_lowest_face_index(make_grid_mesh) -> None:
    v, f = make_grid_mesh(2, 2, 1.0, 1.0, plane_z)
    # the centre vertex (1, 1) belongs to faces 0, 1, 2, 5, 6, 7 of this grid; the lowest is 0
    incident = np.flatnonzero((f == 4).any(axis=1))
    _, _, face = ground_reference(v, f, [[1.0, 1.0]])
    assert face[0] == incident.min()
    # the shared diagonal of cell 0 (faces 0 and 1): face 0
    _, _, face = ground_reference(v, f, [[0.25, 0.25]])
    assert face[0] == 0


def test_degenerate_and_vertical_faces_are_never_ground() -> None:
    v = np.array(
        [[0, 0, 0], [1, 0, 0], [0, 1, 0], [2, 2, 0], [0.2, 0.2, 3], [0.2, 0.2, 9], [0.4, 0.4, 9]],
        dtype=float,
    )
    # face 0: real ground; 1: collinear (zero area) through the query; 2: vertical wall above it
    f = np.array([[0, 1, 2], [0, 3, 4], [4, 5, 6]])
    z, normal, face = ground_reference(v, f, [[0.2, 0.2], [0.3, 0.3]])
    assert list(face) == [0, 0]
    np.testing.assert_allclose(z, [0.0, 0.0])
    np.testing.assert_allclose(normal, [[0, 0, 1], [0, 0, 1]])


def test_clockwise_faces_are_ground_with_normal_turned_up() -> None:
    v = np.array([[0, 0, 0], [0, 1, 1], [1, 0, 0]], dtype=float)  # clockwise from above
    z, normal, face = ground_reference(v, [[0, 1, 2]], [[0.25, 0.25]])
    assert face[0] == 0 and z[0] == pytest.approx(0.25)
    np.testing.assert_allclose(normal[0], np.array([0, -1, 1]) / math.sqrt(2), atol=1e-15)


def test_chunking_gives_the_same_answer_as_small_calls() -> None:
    """Many points (several point chunks) and many triangles (several triangle chunks)."""
    _, v, f = delaunay_mesh(3000, seed=6)
    rng = np.random.default_rng(7)
    xy = rng.uniform(-50.0, 50.0, (5000, 2))
    z_ref = rng.uniform(0.0, 10.0, 5000)
    z, normal, face = ground_reference(v, f, xy, z_ref)
    for i in rng.choice(5000, 25, replace=False):
        zi, ni, fi = ground_reference(v, f, xy[i : i + 1], z_ref[i : i + 1])
        assert fi[0] == face[i]
        np.testing.assert_array_equal(zi, z[i : i + 1])
        np.testing.assert_array_equal(ni, normal[i : i + 1])
    # a single layer: a hit exists exactly where the surface is at or below z_ref
    z_top, _, _ = ground_reference(v, f, xy)
    expected_hit = np.isfinite(z_top) & (z_top <= z_ref)
    np.testing.assert_array_equal(face >= 0, expected_hit)


def test_nan_points_have_no_ground(make_grid_mesh) -> None:
    v, f = make_grid_mesh(2, 2)
    z, normal, face = ground_reference(v, f, [[np.nan, 0.5], [0.5, np.inf], [0.5, 0.5]])
    assert list(face[:2]) == [-1, -1] and np.isnan(z[:2]).all() and np.isnan(normal[:2]).all()
    assert face[2] >= 0
