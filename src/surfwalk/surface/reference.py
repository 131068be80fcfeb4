"""The exact reference ground query: plain numpy, brute force over candidate triangles.

Every faster path (the heightfield's O(1) lookup, the XY grid index, compiled kernels) is tested
against this function. It is meant to be simple and obviously right, not fast.

Conventions (docs/ARCHITECTURE.md, "Ground query contract"): world Z up, metres. The ground at
(x, y) for a reference height z_ref is the highest point of the surface on the vertical line
through (x, y) with height ``<= z_ref``. Its normal is the unit face normal turned to point up
(n_z > 0). Triangles with zero xy-projected area (degenerate or vertical) are never ground.

Inclusion is exact: the triangle's vertices are translated so the query point is the origin,
each edge's 2-D edge function is ``cross(P, Q) = Px * Qy - Py * Qx`` of its two translated end
points (after Woop, Benthin, Wald, JCGT 2013), and where a rounded edge function is within its
error bound of 0 its sign is recomputed with ``fractions.Fraction`` from the untranslated
coordinates. A point is inside when all three signs are ``>= 0`` (counter-clockwise seen from
above) or all ``<= 0`` (clockwise), so a point on a shared edge or vertex is inside every
triangle that contains it, and so is a point exactly on the outer boundary.

Ties (several triangles give the same highest z, e.g. on a shared edge) go to the lowest face
index.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np
from numpy.typing import ArrayLike, NDArray

#: Query points handled together (sorted by x, so a chunk covers a narrow x-range).
POINT_CHUNK = 1024
#: Triangles tested against one point chunk at a time; with POINT_CHUNK this bounds the
#: candidate (point, triangle) pairs held in memory to about 2M (a few hundred MB worst case).
TRIANGLE_CHUNK = 2048


def _cross2(px: NDArray, py: NDArray, qx: NDArray, qy: NDArray) -> NDArray:
    """2-D cross product (edge function) of translated points P and Q."""
    return px * qy - py * qx


ERROR_PER_PRODUCTS = 2.0**-50
"""Rounding-error bound of a translated edge function Px*Qy - Py*Qx relative to
|Px*Qy| + |Py*Qx| (each translated coordinate, product and the difference rounds once: about
4 * 2^-53; this is twice that)."""


def _exact_signs(
    w: NDArray, translated: tuple[NDArray, ...], p: NDArray, q: NDArray, x: NDArray, y: NDArray
) -> NDArray[np.int64]:
    """The sign of each edge function w = Px*Qy - Py*Qx of the translated end points (the
    ``translated`` (Px, Py, Qx, Qy)); where |w| is within its rounding bound, the exact sign of
    (P - x) x (Q - y) computed with fractions from the corners p, q (k, 3) and points x, y."""
    px, py, qx, qy = translated
    bound = ERROR_PER_PRODUCTS * (np.abs(px * qy) + np.abs(py * qx)) + np.finfo(float).tiny
    sign = np.sign(w).astype(np.int64)
    for i in np.flatnonzero(np.abs(w) <= bound):
        fx, fy = Fraction(x[i]), Fraction(y[i])
        exact = (Fraction(p[i, 0]) - fx) * (Fraction(q[i, 1]) - fy) - (Fraction(p[i, 1]) - fy) * (
            Fraction(q[i, 0]) - fx
        )
        sign[i] = (exact > 0) - (exact < 0)
    return sign


def ground_reference(
    vertices: ArrayLike,
    faces: ArrayLike,
    xy: ArrayLike,
    z_ref: ArrayLike | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.int64]]:
    """Exact brute-force ground query for many points.

    Parameters
    ----------
    vertices : (n, 3) float
        Vertex positions (finite).
    faces : (m, 3) int
        Vertex indices of each triangle, valid for ``vertices``.
    xy : (N, 2) float
        Query points.
    z_ref : None, float or (N,) float
        Highest admissible ground height per point; None means +inf (the topmost surface).

    Returns
    -------
    z : (N,) float64
        Ground height, NaN where there is no ground.
    normal : (N, 3) float64
        Unit face normal with n_z > 0, NaN where there is no ground.
    face : (N,) int64
        Index into ``faces`` of the triangle hit, -1 where there is no ground.
    """
    verts = np.asarray(vertices, dtype=np.float64).reshape(-1, 3)
    tris_idx = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
    points = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    n_points = len(points)
    if z_ref is None:
        z_limit = np.full(n_points, np.inf)
    else:
        z_limit = np.broadcast_to(np.asarray(z_ref, dtype=np.float64), (n_points,))

    best_z = np.full(n_points, -np.inf)
    best_face = np.full(n_points, -1, dtype=np.int64)

    # Per triangle: corners, and whether it can be ground at all (non-zero xy-projected area).
    corners = verts[tris_idx]  # (m, 3 corners, 3 coords)
    e1 = corners[:, 1, :2] - corners[:, 0, :2]
    e2 = corners[:, 2, :2] - corners[:, 0, :2]
    xy_area2 = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
    usable = np.flatnonzero(np.isfinite(xy_area2) & (xy_area2 != 0.0))
    corners = corners[usable]
    lo = corners[:, :, :2].min(axis=1)  # (k, 2) xy bounding boxes
    hi = corners[:, :, :2].max(axis=1)

    # Sort points by x so each chunk spans a narrow x-range and meets few triangles.
    order = np.argsort(points[:, 0], kind="stable")
    for start in range(0, n_points, POINT_CHUNK):
        idx = order[start : start + POINT_CHUNK]
        px, py = points[idx, 0], points[idx, 1]
        finite = np.isfinite(px) & np.isfinite(py)
        if not finite.any():
            continue
        # Triangles whose bounding box meets the chunk's bounding box.
        near = np.flatnonzero(
            (hi[:, 0] >= px[finite].min())
            & (lo[:, 0] <= px[finite].max())
            & (hi[:, 1] >= py[finite].min())
            & (lo[:, 1] <= py[finite].max())
        )
        for t_start in range(0, len(near), TRIANGLE_CHUNK):
            tri = near[t_start : t_start + TRIANGLE_CHUNK]
            # Candidate pairs: point inside the triangle's bounding box (inclusive).
            in_box = (
                (px[:, None] >= lo[tri, 0])
                & (px[:, None] <= hi[tri, 0])
                & (py[:, None] >= lo[tri, 1])
                & (py[:, None] <= hi[tri, 1])
            )
            pi, ti = np.nonzero(in_box)
            if len(pi) == 0:
                continue
            k = tri[ti]
            c = corners[k]  # (pairs, 3, 3)
            qx, qy = px[pi], py[pi]
            # Translate so the query point is the origin (the watertight step).
            ax, ay = c[:, 0, 0] - qx, c[:, 0, 1] - qy
            bx, by = c[:, 1, 0] - qx, c[:, 1, 1] - qy
            cx, cy = c[:, 2, 0] - qx, c[:, 2, 1] - qy
            # Edge functions; w_i is the one opposite corner i (its barycentric weight).
            w0 = _cross2(bx, by, cx, cy)
            w1 = _cross2(cx, cy, ax, ay)
            w2 = _cross2(ax, ay, bx, by)
            signs = [
                _exact_signs(w0, (bx, by, cx, cy), c[:, 1], c[:, 2], qx, qy),
                _exact_signs(w1, (cx, cy, ax, ay), c[:, 2], c[:, 0], qx, qy),
                _exact_signs(w2, (ax, ay, bx, by), c[:, 0], c[:, 1], qx, qy),
            ]
            s0, s1, s2 = signs
            inside = ((s0 >= 0) & (s1 >= 0) & (s2 >= 0)) | ((s0 <= 0) & (s1 <= 0) & (s2 <= 0))
            inside &= (s0 != 0) | (s1 != 0) | (s2 != 0)
            det = w0 + w1 + w2
            inside &= det != 0.0
            if not inside.any():
                continue
            pi, k = pi[inside], k[inside]
            w0, w1, w2, det, c = w0[inside], w1[inside], w2[inside], det[inside], c[inside]
            # Barycentric interpolation of the corner heights.
            z = (w0 * c[:, 0, 2] + w1 * c[:, 1, 2] + w2 * c[:, 2, 2]) / det
            face = usable[k]
            target = idx[pi]
            ok = z <= z_limit[target]
            z, face, target = z[ok], face[ok], target[ok]
            # Best per point: highest z, then lowest face index.
            sort = np.lexsort((face, -z, target))
            z, face, target = z[sort], face[sort], target[sort]
            first = np.ones(len(target), dtype=bool)
            first[1:] = target[1:] != target[:-1]
            z, face, target = z[first], face[first], target[first]
            better = (z > best_z[target]) | (
                (z == best_z[target]) & ((best_face[target] < 0) | (face < best_face[target]))
            )
            best_z[target[better]] = z[better]
            best_face[target[better]] = face[better]

    hit = best_face >= 0
    z_out = np.where(hit, best_z, np.nan)
    normal = np.full((n_points, 3), np.nan)
    normal[hit] = upward_face_normals(verts, tris_idx[best_face[hit]])
    return z_out, normal, best_face


def upward_face_normals(vertices: ArrayLike, faces: ArrayLike) -> NDArray[np.float64]:
    """Unit normals (m, 3) of the given triangles, each turned so that n_z >= 0.

    Zero-area triangles get NaN (callers only ask for triangles that can be ground).
    """
    verts = np.asarray(vertices, dtype=np.float64)
    c = verts[np.asarray(faces, dtype=np.int64).reshape(-1, 3)]
    n = np.cross(c[:, 1] - c[:, 0], c[:, 2] - c[:, 0])
    n[n[:, 2] < 0] *= -1.0
    return unit_rows(n, np.nan)


def unit_rows(a: NDArray[np.float64], zero: float) -> NDArray[np.float64]:
    """Each row of a (k, 3) divided by its length, computed without overflow or underflow
    (divided by its largest component first); rows of zeros become ``zero``."""
    scale = np.abs(a).max(axis=1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        b = a / scale
        out = b / np.sqrt(np.einsum("ij,ij->i", b, b))[:, None]
    out[scale[:, 0] == 0] = zero
    return out
