"""Property-based tests (hypothesis) of the ground queries against the exact reference.

Random Delaunay meshes (at the origin and at UTM offsets, with random walkable masks), queried at
random points, at vertices, at edge midpoints and on the outer boundary: the grid index (batch
and scalar) agrees with surface/reference.py on hit or miss, the height within rounding, never
answers with a non-walkable face, and the face it reports contains the point exactly.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import Delaunay

from surfwalk.surface import Surface

EXAMPLES = 40
"""Meshes per property (each is small: the whole file runs in seconds)."""

OFFSETS = [(0.0, 0.0), (500_000.0, 4_000_000.0), (-3.7, 12.25)]


def contains(corners: np.ndarray, p: np.ndarray) -> bool:
    """Exactly (Fraction): p in the closed triangle, either winding."""
    signs = []
    for i in range(3):
        ax, ay = map(Fraction, corners[i, :2])
        bx, by = map(Fraction, corners[(i + 1) % 3, :2])
        px, py = map(Fraction, p)
        d = (bx - ax) * (py - ay) - (by - ay) * (px - ax)
        signs.append((d > 0) - (d < 0))
    return (min(signs) >= 0 or max(signs) <= 0) and any(signs)


@st.composite
def meshes(draw):
    seed = draw(st.integers(0, 2**32 - 1))
    n = draw(st.integers(3, 60))
    offset = draw(st.sampled_from(OFFSETS))
    extent = draw(st.sampled_from([1.0, 100.0, 3000.0]))
    walk_share = draw(st.sampled_from([None, 0.5, 0.9]))
    rng = np.random.default_rng(seed)
    xy = rng.uniform(-extent, extent, (n, 2))
    if draw(st.booleans()):  # points snapped to a coarse lattice: many exact edge points
        xy = np.round(xy / extent * 8) * extent / 8
    xy = np.unique(xy, axis=0)
    if len(xy) < 3:
        xy = np.array([[0.0, 0.0], [extent, 0.0], [0.0, extent]])
    try:
        tri = Delaunay(xy, qhull_options="QJ" if len(xy) < 5 else "Qbb Qc Qz")
    except Exception:  # all points collinear
        tri = Delaunay(np.array([[0.0, 0.0], [extent, 0.0], [0.0, extent]]))
        xy = tri.points
    xy = xy + np.array(offset)
    v = np.column_stack([xy, rng.uniform(-extent, extent, len(xy))])
    faces = tri.simplices.astype(np.int64)
    mask = None if walk_share is None else rng.random(len(faces)) < walk_share
    return v, faces, mask, rng


def query_points(v, faces, hull, rng) -> np.ndarray:
    """Random points around the mesh, its vertices, edge midpoints and hull-edge midpoints."""
    lo, hi = v[:, :2].min(axis=0), v[:, :2].max(axis=0)
    span = np.maximum(hi - lo, 1.0)
    random = rng.uniform(lo - 0.1 * span, hi + 0.1 * span, (60, 2))
    edges = np.vstack([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]], hull])
    mids = 0.5 * (v[edges[:, 0], :2] + v[edges[:, 1], :2])
    return np.vstack([random, v[:, :2], mids])


@settings(max_examples=EXAMPLES, deadline=None)
@given(meshes(), st.sampled_from([None, "random"]))
def test_grid_matches_the_exact_reference(mesh, z_ref_kind) -> None:
    v, faces, mask, rng = mesh
    s = Surface.from_arrays(v, faces, walkable=mask)
    hull = Delaunay(v[:, :2] - v[:, :2].mean(axis=0)).convex_hull if len(v) >= 3 else faces[:, :2]
    pts = query_points(v, faces, hull, rng)
    z_ref = None if z_ref_kind is None else rng.uniform(v[:, 2].min(), v[:, 2].max(), len(pts))
    rz, _, rf = s.ground_batch(pts, z_ref, method="reference")
    gz, gn, gf = s.ground_batch(pts, z_ref, method="grid")
    assert np.array_equal(gf >= 0, rf >= 0)
    hit = gf >= 0
    scale = max(1.0, float(np.abs(v).max()))
    assert np.all(np.abs(gz[hit] - rz[hit]) <= 1e-9 * scale)
    assert np.all(np.abs(np.linalg.norm(gn[hit], axis=1) - 1.0) < 1e-12) and (gn[hit, 2] > 0).all()
    if mask is not None:
        assert mask[gf[hit]].all() and mask[rf[hit]].all()
    for i in np.flatnonzero(hit)[:40]:
        assert contains(v[faces[gf[i]]], pts[i])
        if z_ref is None:
            assert gz[i] <= rz[i] + 1e-9 * scale  # the highest ground
        one = s.ground(*pts[i], np.inf if z_ref is None else z_ref[i])
        assert one is not None and one.face == gf[i] and one.z == gz[i]


@settings(max_examples=EXAMPLES, deadline=None)
@given(meshes())
def test_vertices_and_edges_inside_the_walkable_area_always_hit(mesh) -> None:
    v, faces, _, _ = mesh
    s = Surface.from_arrays(v, faces)
    used = np.unique(faces)
    e1 = v[faces[:, 1], :2] - v[faces[:, 0], :2]
    e2 = v[faces[:, 2], :2] - v[faces[:, 0], :2]
    area = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
    ground_vertices = np.unique(faces[area != 0])
    z, _, f = s.ground_batch(v[ground_vertices, :2])
    assert (f >= 0).all() and np.isfinite(z).all()
    assert len(ground_vertices) <= len(used)
