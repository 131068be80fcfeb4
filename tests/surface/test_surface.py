"""Surface: validation, geometry (bounds, normals), the heightmap convention and ground queries.

Ground heights are checked against values worked out independently (planes, hand-computed
triangle interpolation by the documented heightfield convention, scipy's Delaunay barycentric
coordinates), and every query method (heightfield, grid, reference) must give them.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from scipy.spatial import Delaunay

from surfwalk.errors import SurfaceError, UsageError
from surfwalk.surface import GROUND_METHODS, GroundHit, Surface, SurfaceWarning

MESH_METHODS = ("auto", "grid", "reference")
HEIGHTFIELD_METHODS = ("auto", "heightfield", "grid", "reference")


def unit_square():
    v = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 1], [0, 1, 1]], dtype=float)
    f = np.array([[0, 1, 2], [0, 2, 3]])
    return v, f


# --------------------------------------------------------------------------------- validation


@pytest.mark.parametrize(
    ("vertices", "faces", "message"),
    [
        (np.zeros((0, 3)), np.zeros((0, 3), int), "empty mesh"),
        (np.eye(3), np.zeros((0, 3), int), "empty mesh"),
        (np.zeros((3, 2)), [[0, 1, 2]], "vertices must have shape (n, 3)"),
        (np.eye(3), [[0, 1, 2, 0]], "faces must have shape (m, 3)"),
        (np.eye(3), [[0.0, 1.0, 2.0]], "faces must be integer"),
        ([[0, 0, 0], [1, 0, np.nan], [0, 1, 0]], [[0, 1, 2]], "1 vertex(es) are NaN or infinite"),
        ([[0, 0, 0], [1, 0, 0], [0, np.inf, 0]], [[0, 1, 2]], "NaN or infinite (first: vertex 2)"),
        (np.eye(3), [[0, 1, 3]], "1 face(s) point past the 3 vertices (max index 3)"),
        (np.eye(3), [[0, 1, -1], [0, 1, 2]], "negative vertex indices"),
        ([["a", "b", "c"]], [[0, 0, 0]], "vertices are not an array of numbers"),
    ],
)
def test_bad_arrays_raise_one_line_errors_naming_the_surface(vertices, faces, message) -> None:
    with pytest.raises(SurfaceError) as info:
        Surface.from_arrays(vertices, faces, name="my mesh")
    text = str(info.value)
    assert text.startswith("my mesh: ")
    assert message in text
    assert "\n" not in text


def test_degenerate_triangles_are_counted_in_a_warning_and_never_ground() -> None:
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [2, 0, 0]], dtype=float)
    f = np.array([[0, 1, 2], [0, 1, 3], [1, 1, 2]])  # face 1 collinear, face 2 repeated index
    with pytest.warns(SurfaceWarning, match=r"m: 2 degenerate triangle\(s\)"):
        s = Surface.from_arrays(v, f, name="m")
    assert s.faces.shape == (3, 3)  # kept: indices stay those of the input
    np.testing.assert_array_equal(s.face_normals[1:], 0.0)
    for method in MESH_METHODS:
        hit = s.ground(0.5, 0.0, method=method)  # on face 0's edge, which face 1 overlaps
        assert hit is not None and hit.face == 0


def test_no_warning_for_a_clean_mesh() -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        Surface.from_arrays(*unit_square())


def test_arrays_are_float64_int64_copies_and_read_only() -> None:
    v, f = unit_square()
    s = Surface.from_arrays(v.astype(np.float32), f.astype(np.int32))
    assert s.vertices.dtype == np.float64 and s.faces.dtype == np.int64
    assert s.vertices.shape == (4, 3) and s.faces.shape == (2, 3)
    with pytest.raises(ValueError):
        s.vertices[0, 0] = 5.0
    with pytest.raises(ValueError):
        s.faces[0, 0] = 1
    v[0, 0] = 99.0  # the caller's array is not shared
    assert s.vertices[0, 0] == 0.0


def test_bounds_ignore_unreferenced_vertices() -> None:
    v = np.array([[0, 0, 0], [2, 0, 1], [0, 3, -1], [100, 100, 100]], dtype=float)
    s = Surface.from_arrays(v, [[0, 1, 2]])
    assert s.bounds == ((0.0, 0.0, -1.0), (2.0, 3.0, 1.0))


def test_face_and_vertex_normals() -> None:
    # a square pyramid: apex (0, 0, 1) over the square [-1, 1]^2, four faces wound outward
    v = np.array([[0, 0, 1], [1, -1, 0], [1, 1, 0], [-1, 1, 0], [-1, -1, 0]], dtype=float)
    f = np.array([[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 1]])
    s = Surface.from_arrays(v, f)
    r = 1.0 / math.sqrt(2.0)
    np.testing.assert_allclose(s.face_normals, [[r, 0, r], [0, r, r], [-r, 0, r], [0, -r, r]])
    # the apex: the four equal-area faces cancel sideways
    np.testing.assert_allclose(s.vertex_normals[0], [0, 0, 1], atol=1e-15)
    # corner (1, 1): faces 0 and 1, equal areas: the mean of their normals, normalised
    expected = np.array([r, r, 2 * r])
    np.testing.assert_allclose(s.vertex_normals[2], expected / np.linalg.norm(expected))
    np.testing.assert_allclose(np.linalg.norm(s.vertex_normals, axis=1), 1.0)


def test_vertex_normals_are_area_weighted() -> None:
    # one vertex shared by a large horizontal face and a small face tilted 90 degrees
    v = np.array([[0, 0, 0], [4, 0, 0], [0, 4, 0], [0, 0, 1], [0, -1, 0]], dtype=float)
    f = np.array([[0, 1, 2], [0, 4, 3]])  # areas 8 and 0.5
    s = Surface.from_arrays(v, f)
    # (v4 - v0) x (v3 - v0) = (0, -1, 0) x (0, 0, 1) = (-1, 0, 0)
    np.testing.assert_allclose(s.face_normals, [[0, 0, 1], [-1, 0, 0]])
    expected = 8.0 * np.array([0, 0, 1.0]) + 0.5 * np.array([-1.0, 0, 0])
    np.testing.assert_allclose(s.vertex_normals[0], expected / np.linalg.norm(expected))


def test_face_normals_follow_winding_but_ground_normals_point_up() -> None:
    v = np.array([[0, 0, 0], [0, 1, 0], [1, 0, 0]], dtype=float)  # clockwise from above
    s = Surface.from_arrays(v, [[0, 1, 2]])
    np.testing.assert_allclose(s.face_normals[0], [0, 0, -1])
    for method in MESH_METHODS:
        hit = s.ground(0.2, 0.2, method=method)
        assert hit is not None
        np.testing.assert_allclose(hit.normal, [0, 0, 1])


# --------------------------------------------------------------------------------- heightmaps


def test_heightmap_row_zero_is_north_and_origin_is_south_west() -> None:
    z = np.zeros((4, 5))
    z[0, 0] = 7.0  # one raised pixel: row 0, column 0
    s = Surface.from_heightmap(z, cell_size=(2.0, 3.0), origin=(10.0, 20.0), z_scale=0.5)
    top = int(np.argmax(s.vertices[:, 2]))
    # the bump is at the north-west corner: min x, max y
    np.testing.assert_array_equal(s.vertices[top], [10.0, 20.0 + 3 * 3.0, 3.5])
    assert s.bounds == ((10.0, 20.0, 0.0), (18.0, 29.0, 3.5))
    for method in HEIGHTFIELD_METHODS:
        hit = s.ground(10.0, 29.0, method=method)
        assert hit is not None and hit.z == 3.5
        assert s.ground(18.0, 20.0, method=method).z == 0.0  # south-east corner is flat


def test_heightfield_grid_parameters() -> None:
    z = np.arange(12.0).reshape(3, 4)
    s = Surface.from_heightmap(z, cell_size=1.5, origin=(-1.0, 2.0), z_scale=2.0)
    g = s.heightfield
    assert g is not None
    assert (g.rows, g.cols, g.dx, g.dy, g.x0, g.y0) == (3, 4, 1.5, 1.5, -1.0, 2.0)
    np.testing.assert_array_equal(g.z, 2.0 * z)
    assert s.faces.shape == (2 * 2 * 3, 3)
    assert Surface.from_arrays(*unit_square()).heightfield is None


def hand_heightfield_z(z, dx, dy, x0, y0, x, y):
    """Height at (x, y) by the documented convention, worked out directly: find the cell, then
    the triangle (SW, SE, NE) below the SW-NE diagonal or (SW, NE, NW) above it."""
    rows, cols = z.shape
    u = (x - x0) / dx
    w = (y - y0) / dy  # from the south edge
    c = min(int(u), cols - 2)
    j = min(int(w), rows - 2)
    fu, fv = u - c, w - j
    r = rows - 2 - j  # row index of the cell's north edge
    sw, se = z[r + 1, c], z[r + 1, c + 1]
    nw, ne = z[r, c], z[r, c + 1]
    if fu >= fv:
        return sw + fu * (se - sw) + fv * (ne - se)
    return sw + fu * (ne - nw) + fv * (nw - sw)


def test_heightfield_heights_match_hand_interpolation() -> None:
    rng = np.random.default_rng(11)
    z = rng.uniform(0.0, 20.0, (7, 9))
    dx, dy, x0, y0 = 2.0, 1.5, -3.0, 4.0
    s = Surface.from_heightmap(z, cell_size=(dx, dy), origin=(x0, y0))
    pts = rng.uniform([x0, y0], [x0 + 8 * dx, y0 + 6 * dy], (400, 2))
    expected = np.array([hand_heightfield_z(z, dx, dy, x0, y0, x, y) for x, y in pts])
    for method in HEIGHTFIELD_METHODS:
        zb, _, face = s.ground_batch(pts, method=method)
        assert (face >= 0).all()
        np.testing.assert_allclose(zb, expected, rtol=0, atol=1e-9)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"z": np.zeros(5)}, "heightmap must be 2-D, got shape (5,)"),
        ({"z": np.zeros((2, 2, 2))}, "heightmap must be 2-D"),
        ({"z": np.zeros((1, 5))}, "at least 2x2"),
        ({"z": [[0, np.nan], [0, 0]]}, "1 NaN or infinite value(s)"),
        ({"z": np.zeros((3, 3)), "cell_size": (1.0, 0.0)}, "cell_size must be positive"),
        (
            {"z": np.zeros((3, 3)), "cell_size": (1.0, 2.0, 3.0)},
            "cell_size must be a number or a pair",
        ),
        ({"z": np.zeros((3, 3)), "origin": (np.nan, 0.0)}, "origin must be finite"),
        ({"z": np.zeros((3, 3)), "z_scale": math.inf}, "z_scale must be finite"),
    ],
)
def test_bad_heightmaps_raise_one_line_errors(kwargs, message) -> None:
    with pytest.raises(SurfaceError) as info:
        Surface.from_heightmap(name="hm.png", **kwargs)
    assert str(info.value).startswith("hm.png: ")
    assert message in str(info.value)


# --------------------------------------------------------------------------------- ground queries


def test_ground_on_a_plane_for_every_method(make_grid_mesh) -> None:
    a, b, c = 0.2, -0.3, 1.0
    v, f = make_grid_mesh(6, 5, 2.0, 3.0, lambda x, y: a * x + b * y + c)
    s = Surface.from_arrays(v, f)
    n = np.array([-a, -b, 1.0]) / math.sqrt(a * a + b * b + 1.0)
    for method in MESH_METHODS:
        hit = s.ground(3.3, 7.1, method=method)
        assert isinstance(hit, GroundHit)
        assert hit.z == pytest.approx(a * 3.3 + b * 7.1 + c, abs=1e-12)
        np.testing.assert_allclose(hit.normal, n, atol=1e-12)
        assert hit.normal.shape == (3,)
        corners = s.vertices[s.faces[hit.face]]
        assert corners[:, 0].min() <= 3.3 <= corners[:, 0].max()
        assert s.ground(-0.1, 1.0, method=method) is None
        assert s.ground(3.3, 7.1, z_ref=-0.48, method=method) is None  # ground is at -0.47


def test_batch_matches_delaunay_barycentric_for_every_method() -> None:
    rng = np.random.default_rng(12)
    pts = rng.uniform(0.0, 100.0, (600, 2))
    tri = Delaunay(pts)
    zv = rng.uniform(-5.0, 5.0, len(pts))
    s = Surface.from_arrays(np.column_stack([pts, zv]), tri.simplices)
    q = rng.uniform(-10.0, 110.0, (4000, 2))
    simplex = tri.find_simplex(q)
    inside = simplex >= 0
    t = tri.transform[simplex[inside]]
    b01 = np.einsum("nij,nj->ni", t[:, :2], q[inside] - t[:, 2])
    bary = np.column_stack([b01, 1.0 - b01.sum(axis=1)])
    expected = (bary * zv[tri.simplices[simplex[inside]]]).sum(axis=1)
    for method in MESH_METHODS:
        z, normal, face = s.ground_batch(q, method=method)
        np.testing.assert_allclose(z[inside], expected, rtol=0, atol=1e-9)
        np.testing.assert_array_equal(face[inside], simplex[inside])
        assert (face[~inside] == -1).all() and np.isnan(z[~inside]).all()
        assert np.isnan(normal[~inside]).all()
        # the scalar call agrees with the batch
        for i in range(0, 4000, 397):
            hit = s.ground(*q[i], method=method)
            if inside[i]:
                assert hit is not None and hit.face == face[i] and hit.z == pytest.approx(z[i])
            else:
                assert hit is None


def test_vertices_and_shared_edges_always_hit(make_grid_mesh) -> None:
    v, f = make_grid_mesh(8, 8, 0.1, 0.1, lambda x, y: np.sin(x) + y)  # 0.1 is not exact in binary
    s = Surface.from_arrays(v, f)
    a, b = v[f[:, 0]], v[f[:, 2]]  # each cell's shared diagonal, and the other edges
    pts = np.vstack(
        [v[:, :2], 0.5 * (a[:, :2] + b[:, :2]), 0.5 * (v[f[:, 0], :2] + v[f[:, 1], :2])]
    )
    for method in MESH_METHODS:
        z, _, face = s.ground_batch(pts, method=method)
        assert (face >= 0).all(), method
        np.testing.assert_allclose(z[: len(v)], v[:, 2], atol=1e-12)


def bridge():
    """A valley floor z = 0 over [0, 10]^2 and a deck z = 5 over [4, 6] x [0, 10]."""
    floor = np.array([[0, 0, 0], [10, 0, 0], [10, 10, 0], [0, 10, 0]], dtype=float)
    deck = np.array([[4, 0, 5], [6, 0, 5], [6, 10, 5], [4, 10, 5]], dtype=float)
    return Surface.from_arrays(
        np.vstack([floor, deck]), [[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7]]
    )


@pytest.mark.parametrize("method", MESH_METHODS)
def test_walk_under_and_over_a_bridge(method) -> None:
    s = bridge()
    under = s.ground(5.0, 5.0, z_ref=1.0 + 0.5, method=method)  # walker at 1 m, step 0.5 m
    over = s.ground(5.0, 5.0, z_ref=6.0 + 0.5, method=method)
    assert under is not None and under.z == 0.0 and under.face in (0, 1)
    assert over is not None and over.z == 5.0 and over.face in (2, 3)
    assert s.ground(5.0, 5.0, z_ref=5.0, method=method).z == 5.0  # z <= z_ref is inclusive
    assert s.ground(5.0, 5.0, z_ref=-1.0, method=method) is None
    z, _, face = s.ground_batch(
        [[5.0, 5.0], [5.0, 5.0], [8.0, 5.0]], [1.5, 6.5, 6.5], method=method
    )
    np.testing.assert_array_equal(z, [0.0, 5.0, 0.0])
    assert face[0] in (0, 1) and face[1] in (2, 3) and face[2] in (0, 1)


def test_ground_batch_z_ref_forms_and_bad_shapes() -> None:
    s = bridge()
    xy = [[5.0, 5.0], [5.0, 5.0]]
    np.testing.assert_array_equal(s.ground_batch(xy)[0], [5.0, 5.0])
    np.testing.assert_array_equal(s.ground_batch(xy, 1.0)[0], [0.0, 0.0])
    np.testing.assert_array_equal(s.ground_batch(xy, [1.0, 9.0])[0], [0.0, 5.0])
    with pytest.raises(UsageError, match=r"xy must have shape \(N, 2\)"):
        s.ground_batch([1.0, 2.0, 3.0])
    with pytest.raises(UsageError, match=r"z_ref must be a number or have shape \(2,\)"):
        s.ground_batch(xy, [1.0, 2.0, 3.0])
    with pytest.raises(UsageError, match="ground method must be one of"):
        s.ground(5.0, 5.0, method="embree")
    with pytest.raises(UsageError, match="needs a surface made from a heightmap"):
        s.ground(5.0, 5.0, method="heightfield")
    z, normal, face = s.ground_batch(np.zeros((0, 2)))
    assert z.shape == (0,) and normal.shape == (0, 3) and face.shape == (0,)


def test_methods_agree_on_random_points_over_a_heightfield() -> None:
    rng = np.random.default_rng(13)
    s = Surface.from_heightmap(
        rng.uniform(0, 3, (20, 30)), cell_size=(0.7, 1.3), origin=(5.0, -2.0)
    )
    (x0, y0, _), (x1, y1, _) = s.bounds
    q = rng.uniform([x0 - 1, y0 - 1], [x1 + 1, y1 + 1], (3000, 2))
    z_ref = rng.uniform(0, 3, 3000)
    ref = s.ground_batch(q, z_ref, method="reference")
    for method in ("heightfield", "grid"):
        z, normal, face = s.ground_batch(q, z_ref, method=method)
        np.testing.assert_array_equal(np.isnan(z), np.isnan(ref[0]))
        np.testing.assert_allclose(z, ref[0], rtol=0, atol=1e-9)
        np.testing.assert_allclose(normal, ref[1], rtol=0, atol=1e-9)
        # faces equal except where two triangles give the same height (shared edges)
        assert np.mean(face == ref[2]) > 0.999


def test_ground_methods_are_listed() -> None:
    assert set(GROUND_METHODS) == {"auto", "heightfield", "grid", "reference"}


# --------------------------------------------------------------------------------- start


def test_default_start_is_the_middle_when_there_is_ground_there() -> None:
    s = Surface.from_arrays(*unit_square())
    assert s.default_start == (0.5, 0.5, 0.0)


def test_default_start_finds_ground_on_a_ring() -> None:
    # a square ring (hole in the middle): the middle has no ground
    outer = [(-2, -2), (2, -2), (2, 2), (-2, 2)]
    inner = [(-1, -1), (1, -1), (1, 1), (-1, 1)]
    v = np.array([(x, y, 0.0) for x, y in outer + inner])
    f = []
    for k in range(4):
        o0, o1, i0, i1 = k, (k + 1) % 4, 4 + k, 4 + (k + 1) % 4
        f += [(o0, o1, i1), (o0, i1, i0)]
    s = Surface.from_arrays(v, f)
    assert s.ground(0.0, 0.0) is None
    x, y, heading = s.default_start
    assert s.ground(x, y) is not None and heading == 0.0


def test_default_start_given_is_kept_and_checked() -> None:
    s = Surface.from_arrays(*unit_square(), default_start=(0.25, 0.75, 1.5))
    assert s.default_start == (0.25, 0.75, 1.5)
    with pytest.raises(SurfaceError, match="default_start must be finite"):
        Surface.from_arrays(*unit_square(), default_start=(0.0, math.nan, 0.0))


def test_repr_names_the_surface() -> None:
    assert "Surface('sq', 4 vertices, 2 triangles)" == repr(
        Surface.from_arrays(*unit_square(), name="sq")
    )


def test_utm_sized_coordinates_keep_heights_exact() -> None:
    """Far from the origin (UTM offsets of 500 km) every method still gives exact heights."""
    rng = np.random.default_rng(14)
    local = rng.uniform(0.0, 200.0, (300, 2))
    tri = Delaunay(local)
    zv = rng.uniform(0.0, 30.0, len(local))
    offset = np.array([500_000.0, 4_000_000.0])
    shifted = local + offset
    s = Surface.from_arrays(np.column_stack([shifted, zv]), tri.simplices)
    # the answer from scipy's barycentric coordinates on the local mesh (the offset is exact
    # to about 1e-10 m, far below the tolerance)
    q_local = rng.uniform(20.0, 180.0, (2000, 2))
    q = q_local + offset
    simplex = tri.find_simplex(q_local)
    inside = simplex >= 0
    t = tri.transform[simplex[inside]]
    b01 = np.einsum("nij,nj->ni", t[:, :2], q_local[inside] - t[:, 2])
    bary = np.column_stack([b01, 1.0 - b01.sum(axis=1)])
    expected = (bary * zv[tri.simplices[simplex[inside]]]).sum(axis=1)
    for method in MESH_METHODS:
        z, _, face = s.ground_batch(q, method=method)
        assert (face[inside] >= 0).all()
        np.testing.assert_allclose(z[inside], expected, rtol=0, atol=1e-6)
        # every vertex hits, at its own height
        zv_hit, _, fv = s.ground_batch(shifted, method=method)
        assert (fv >= 0).all()
        np.testing.assert_allclose(zv_hit, zv, rtol=0, atol=1e-9)


def test_heightfield_grid_is_read_only_and_shares_the_mesh_heights() -> None:
    s = Surface.from_heightmap(np.arange(6.0).reshape(2, 3), z_scale=3.0)
    g = s.heightfield
    assert g is not None
    with pytest.raises(ValueError):
        g.z[0, 0] = 1.0
    np.testing.assert_array_equal(g.z.ravel(), s.vertices[:, 2])
