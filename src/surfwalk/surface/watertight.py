"""The watertight vertical-ray / triangle test (Woop, Benthin, Wald, JCGT 2(1), 2013).

For a ray pointing straight down the paper's shear is the identity (k_z = z, S_x = S_y = 0), so
the test reduces to three 2-D edge functions of the triangle's vertices translated by -p:

    a = A - p, b = B - p, c = C - p          (x and y only)
    U = c.x*b.y - c.y*b.x                    (edge B-C)
    V = a.x*c.y - a.y*c.x                    (edge C-A)
    W = b.x*a.y - b.y*a.x                    (edge A-B)

The point is inside (inclusive) when U, V, W are all >= 0 or all <= 0, and the triangle is not
degenerate (det = U + V + W != 0; zero xy-area and vertical triangles never hit). The height is
the barycentric interpolation z = (U*A.z + V*B.z + W*C.z) / det.

Why it is watertight: a vertex is translated by -p the same way in every triangle that uses it,
and an edge's function is a difference of two products of those translated coordinates, so the
two triangles sharing an edge compute exactly opposite values (products commute exactly in IEEE
arithmetic). A point on the shared edge gets exactly 0 from both, a point just beside it the
same sign from one and the opposite from the other: no crack, no double miss. Everything is in
double precision (the paper's fallback, always on).

Large coordinates: the indexes store x and y relative to the mesh's own centre (subtracted once,
in float64), so the translated coordinates a - p stay small numbers wherever the mesh sits
(UTM offsets of 500,000 m or 4,000,000 m). That subtraction moves a vertex by at most half an ulp
of the offset (about 3e-11 m at 500 km), the same for every triangle sharing it, so the test stays
watertight and heights stay within 1e-9 m of the exact barycentric value.

Exact inclusion: the test above is watertight, but rounding in the translation a - p can still
move a point that lies exactly on the outer boundary just outside (no neighbour catches it
there). So the compiled test also takes a bound on the rounding error of the edge functions: a
sign farther than that from 0 is certain, and when a sign that decides the answer is not, the
three signs are computed exactly from the untranslated coordinates (Dekker's exact product and
Shewchuk's exact expansion sum). The grid index tests the caller's own coordinates (it keeps
no copy of them: grid_index.py), so the inclusion is the exact one: a point on an edge or vertex is
inside every triangle that contains it, on the boundary too. ``reference.py`` does the same with
``fractions.Fraction``.

The compiled form of this test is ``vertical_hit`` in ``_kernels.py``, next to the kernels that
inline it (numba's on-disk cache only notices edits to the file a kernel is defined in, so the
compiled test lives in that file); ``vertical_hit_numpy`` below is the same arithmetic in plain
numpy, operation for operation, without the exact step (points on an edge may go either way).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray


def vertical_hit_numpy(
    a: NDArray[np.float64], b: NDArray[np.float64], c: NDArray[np.float64], p: NDArray[np.float64]
) -> tuple[NDArray[np.bool_], NDArray[np.float64]]:
    """The same test in plain numpy, broadcast over triangles and points.

    Parameters
    ----------
    a, b, c : (..., 3) float
        Triangle vertices.
    p : (..., 2) float
        Query points (x, y).

    Returns
    -------
    hit : (...) bool
    z : (...) float64, NaN where there is no hit
    """
    ax, ay = a[..., 0] - p[..., 0], a[..., 1] - p[..., 1]
    bx, by = b[..., 0] - p[..., 0], b[..., 1] - p[..., 1]
    cx, cy = c[..., 0] - p[..., 0], c[..., 1] - p[..., 1]
    u = cx * by - cy * bx
    v = ax * cy - ay * cx
    w = bx * ay - by * ax
    det = u + v + w
    inside = ((u >= 0) & (v >= 0) & (w >= 0)) | ((u <= 0) & (v <= 0) & (w <= 0))
    hit = inside & (det != 0)
    with np.errstate(invalid="ignore", divide="ignore"):
        z = (u * a[..., 2] + v * b[..., 2] + w * c[..., 2]) / det
    return hit, np.where(hit, z, np.nan)
