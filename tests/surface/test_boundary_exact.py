"""Points exactly on the outer boundary (hull edges and vertices) always hit a triangle that
contains them exactly (issue 9 item 7): checked with fractions.Fraction, at the origin and at UTM
offsets, through the grid index's batch and scalar queries and the reference."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
from scipy.spatial import Delaunay

from surfwalk.surface import Surface

HULL_VERTICES = 20_000
POINTS_PER_MESH = 25_000  # 4 meshes: 10^5 boundary points in all


def orient(ax, ay, bx, by, px, py) -> int:
    """Exact sign of (B - A) x (P - A)."""
    d = (Fraction(bx) - Fraction(ax)) * (Fraction(py) - Fraction(ay)) - (
        Fraction(by) - Fraction(ay)
    ) * (Fraction(px) - Fraction(ax))
    return (d > 0) - (d < 0)


def on_segment(a, b, p) -> bool:
    return (
        orient(a[0], a[1], b[0], b[1], p[0], p[1]) == 0
        and min(a[0], b[0]) <= p[0] <= max(a[0], b[0])
        and min(a[1], b[1]) <= p[1] <= max(a[1], b[1])
    )


def contains(corners, p) -> bool:
    """Exactly: p in the closed triangle (either winding)."""
    s = [orient(*corners[i, :2], *corners[(i + 1) % 3, :2], *p) for i in range(3)]
    return (min(s) >= 0 or max(s) <= 0) and any(s)


def exact_sum(a: np.ndarray, b: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Whether s == a + b exactly, elementwise (Fraction)."""
    return np.array(
        [Fraction(x) + Fraction(y) == Fraction(z) for x, y, z in zip(a, b, s, strict=True)]
    )


def convex_mesh(offset, seed, n_hull=HULL_VERTICES, n_inside=2_000, radius=400.0):
    """A Delaunay mesh of n_hull points on a circle (arbitrary floats: full mantissas, mixed
    binades near the axes) around ``offset`` and n_inside inside; and the points exactly on its
    boundary: the hull vertices and the midpoints of hull edges (and of their halves) whose
    coordinates are exact, checked with Fraction."""
    rng = np.random.default_rng(seed)
    # jittered angles: no two neighbours nearly collinear (qhull would merge them)
    angles = 2.0 * np.pi * (np.arange(n_hull) + 0.3 * rng.random(n_hull)) / n_hull
    ring = radius * np.column_stack([np.cos(angles), np.sin(angles)])
    r = 0.9 * radius * np.sqrt(rng.uniform(0.0, 1.0, n_inside))
    t = rng.uniform(0.0, 2.0 * np.pi, n_inside)
    inside = np.column_stack([r * np.cos(t), r * np.sin(t)])
    xy = np.vstack([ring, inside]) + np.array(offset)
    tri = Delaunay(xy - np.array(offset))  # exact (Sterbenz), and qhull is slow at UTM offsets
    hull = tri.convex_hull
    points = [xy[np.unique(hull)]]
    segments = [(xy[hull[:, 0]], xy[hull[:, 1]])]
    for _ in range(2):  # midpoints, then midpoints of the two halves
        next_segments = []
        for a, b in segments:
            m = (a + b) * 0.5
            ok = exact_sum(a[:, 0], b[:, 0], 2.0 * m[:, 0]) & exact_sum(
                a[:, 1], b[:, 1], 2.0 * m[:, 1]
            )
            points.append(m[ok])
            next_segments += [(a[ok], m[ok]), (m[ok], b[ok])]
        segments = next_segments
    z = rng.uniform(0.0, 10.0, len(xy))
    return np.column_stack([xy, z]), tri.simplices, np.vstack(points), hull


@pytest.mark.parametrize("offset", [(0.0, 0.0), (500_000.0, 4_000_000.0)])
@pytest.mark.parametrize("seed", [1, 2])
def test_points_on_the_hull_always_hit_a_face_containing_them(offset, seed) -> None:
    v, faces, pts, hull = convex_mesh(offset, seed)
    assert len(pts) >= POINTS_PER_MESH
    rng = np.random.default_rng(seed + 10)
    s = Surface.from_arrays(v, faces)
    z, _, face = s.ground_batch(pts, method="grid")
    assert (face >= 0).all(), f"{np.count_nonzero(face < 0)} of {len(pts)} boundary points missed"
    edge_points = np.arange(len(np.unique(hull)), len(pts))
    assert len(edge_points) > 3_000
    checked = np.concatenate([edge_points[:2_000], rng.choice(len(pts), 500, replace=False)])
    for i in checked:  # Fraction is slow: the first edge points and a sample
        assert contains(v[s.faces[face[i]]], pts[i]), pts[i]
    for i in checked[::5]:
        hit = s.ground(*pts[i])
        assert hit is not None and hit.face == face[i] and hit.z == z[i]
    ref = s.ground_batch(pts[checked], method="reference")[2]
    assert (ref >= 0).all()
    for i, f in zip(checked, ref, strict=True):
        assert contains(v[s.faces[f]], pts[i])


def test_issue_triangle_is_hit_on_its_edge() -> None:
    s = Surface.from_arrays(
        [[364.376, -221.304, 0], [-158.325, 428.113, 0], [-442.741, -497.255, 0]], [[0, 1, 2]]
    )
    for method in ("grid", "reference"):
        hit = s.ground(102.0255, 103.4045, method=method)
        assert hit is not None and hit.face == 0
