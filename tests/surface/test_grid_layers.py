"""The grid index's SINGLE_LAYER cells and the hinted query built on them (grid_ground).

A cell is marked when no two of its triangles overlap seen from above; there a point certainly
inside one triangle is the answer without testing the rest, and a walker's face of its last
query (the hint) is tried first. Both must give exactly the full query's answer: checked here
against an independent exact construction (rational clipping) and against grid_query, for
every hint, on single- and two-layer meshes, at UTM offsets, on vertices and edges.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np
from scipy.spatial import Delaunay

from surfwalk.surface import _kernels
from surfwalk.surface.grid_index import GridIndex

UTM = np.array([500_000.0, 4_000_000.0])


def _overlap_area(a, b) -> Fraction:
    """Area of the intersection of two xy triangles (exact: Fractions, Sutherland-Hodgman)."""

    def orient(p, q, r):
        return (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])

    def area(poly):
        n = len(poly)
        return abs(sum(orient((0, 0), poly[i], poly[(i + 1) % n]) for i in range(n))) / 2

    if orient(*b) < 0:
        b = b[::-1]
    poly = list(a)
    for i in range(3):
        p, q = b[i], b[(i + 1) % 3]
        out = []
        for k in range(len(poly)):
            s, e = poly[k], poly[(k + 1) % len(poly)]
            ds, de = orient(p, q, s), orient(p, q, e)
            if ds >= 0:
                out.append(s)
            if (ds > 0 > de) or (ds < 0 < de):
                t = ds / (ds - de)
                out.append((s[0] + t * (e[0] - s[0]), s[1] + t * (e[1] - s[1])))
        poly = out
        if len(poly) < 3:
            return Fraction(0)
    return area(poly)


def _cell_rows(index: GridIndex) -> list[list[int]]:
    p = index.params
    ny, nx = index.shape
    cells = index.ints[: int(p[_kernels.P_FACE_ID])]
    ids16 = index.ints[int(p[_kernels.P_IDS]) :].view(np.uint16)
    assert p[_kernels.P_WIDE] == 0.0
    out = []
    for c in range(nx * ny):
        base = int(cells[2 * c + 1]) & _kernels.BASE_MASK
        out.append([base - int(k) for k in ids16[cells[2 * c] : cells[2 * c + 2]]])
    return out


def _flags(index: GridIndex) -> np.ndarray:
    ny, nx = index.shape
    cells = index.ints[: int(index.params[_kernels.P_FACE_ID])]
    return cells[1 : 2 * nx * ny : 2] < 0


def _two_sheets(seed: int) -> tuple[np.ndarray, np.ndarray]:
    """A Delaunay sheet at a UTM offset, and a smaller one above part of it (a bridge deck)."""
    rng = np.random.default_rng(seed)
    xy = rng.uniform(0.0, 40.0, size=(200, 2))
    xy2 = rng.uniform(10.0, 20.0, size=(30, 2))
    f = Delaunay(xy).simplices
    f2 = Delaunay(xy2).simplices + len(xy)
    z = np.concatenate([rng.normal(size=200), 5.0 + rng.normal(size=30)])
    v = np.column_stack([np.vstack([xy, xy2]) + UTM, z])
    return v, np.vstack([f, f2])


def test_cells_are_marked_exactly_where_no_two_of_their_triangles_overlap():
    v, f = _two_sheets(3)
    index = GridIndex(v, f)
    assert not _flags(index).any()  # not part of the build
    assert index.mark_single_layers() == index.mark_single_layers()  # once
    xy = [[tuple(Fraction(c) for c in v[k, :2]) for k in tri] for tri in index.corners]
    expected = []
    for rows in _cell_rows(index):
        expected.append(
            all(_overlap_area(xy[a], xy[b]) == 0 for i, a in enumerate(rows) for b in rows[i + 1 :])
        )
    flags = _flags(index)
    np.testing.assert_array_equal(flags, expected)
    assert index.mark_single_layers() == int(np.count_nonzero(flags))
    assert 0 < np.count_nonzero(flags) < flags.size  # both kinds occur


def test_a_mesh_with_shared_edges_and_vertices_only_is_one_layer():
    rng = np.random.default_rng(8)
    xy = rng.uniform(0.0, 30.0, size=(300, 2))
    v = np.column_stack([xy + UTM, rng.normal(size=300)])
    index = GridIndex(v, Delaunay(xy).simplices)
    index.mark_single_layers()
    assert _flags(index).all()


def _points(v: np.ndarray, f: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Random points, every vertex, every edge's midpoint, points a rounding error off them."""
    lo, hi = v[:, :2].min(axis=0), v[:, :2].max(axis=0)
    pts = [rng.uniform(lo - 1.0, hi + 1.0, size=(400, 2)), v[:, :2]]
    for i in range(3):
        pts.append(0.5 * (v[f[:, i], :2] + v[f[:, (i + 1) % 3], :2]))
    p = np.vstack(pts)
    return np.vstack([p, np.nextafter(p, p + 1.0), np.nextafter(p, p - 1.0)])


def test_the_hinted_query_is_the_full_query_for_any_hint():
    rng = np.random.default_rng(11)
    z_refs = (np.inf, 2.0, -0.5)
    for v, f in (_two_sheets(5), _two_sheets(6)):
        index = GridIndex(v, f)
        rows = index.n_faces
        pts = _points(v, f, rng)
        # the answers of the unmarked index: every candidate of the cell tested
        wants = [[index.query(x, y, z_ref) for z_ref in z_refs] for x, y in pts]
        assert index.mark_single_layers() > 0
        for (x, y), want_xy in zip(pts, wants, strict=True):
            for z_ref, want in zip(z_refs, want_xy, strict=True):
                assert index.query(x, y, z_ref) == want or np.isnan(want[0])
                _, _, _, _, row = _kernels.grid_ground(index._buf, index.vertices, x, y, z_ref, -1)
                hints = (-1, row, rows, rows + 7, -5, *rng.integers(0, rows, 3))
                for hint in hints:
                    got = _kernels.grid_ground(index._buf, index.vertices, x, y, z_ref, hint)
                    assert np.array_equal(got[:4], want[:4], equal_nan=True), (x, y, z_ref, hint)
                    face = int(index.face_id[got[4]]) if got[4] >= 0 else -1
                    assert face == want[4]


def test_the_hint_is_tried_first_and_found_again():
    # a walk of small steps: each query's row is the next one's hint; where the cell is one
    # layer and the point inside its triangle, that row is the answer again
    v, f = _two_sheets(9)
    index = GridIndex(v, f)
    index.mark_single_layers()
    t = np.linspace(0.0, 1.0, 2000)
    xs, ys = UTM[0] + 6.0 + 28.0 * t, UTM[1] + 8.0 + 24.0 * t  # under the deck and beside it
    hint = -1
    kept = 0
    for x, y in zip(xs, ys, strict=True):
        z, *_, row = _kernels.grid_ground(index._buf, index.vertices, x, y, 3.0, hint)
        assert np.array_equal(z, index.query(x, y, 3.0)[0], equal_nan=True)
        kept += row == hint
        hint = row
    assert kept > 0.8 * len(xs)
