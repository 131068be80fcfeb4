"""Problems of a triangle mesh, for `surfwalk info`: counted on raw arrays, before validation.

``diagnose`` accepts what a file holds, NaN vertices and out-of-range faces included, so it can
report them instead of failing on them. Geometric counts (degenerate, vertical, downward faces,
edges) use only the faces whose three vertices exist and are finite.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

Bounds = tuple[tuple[float, float, float], tuple[float, float, float]]


@dataclass(frozen=True)
class MeshReport:
    """Counts of a mesh's parts and problems."""

    n_vertices: int
    n_faces: int
    bounds: Bounds | None
    """Bounds of the finite vertices that faces use; None when there are none."""
    nonfinite_vertices: int
    """Vertices with a NaN or infinite coordinate (fatal: a Surface refuses them)."""
    bad_faces: int
    """Faces with a negative index or one past the vertex array (fatal)."""
    degenerate_faces: int
    """Faces of zero area (repeated or collinear vertices): skipped by ground queries."""
    vertical_faces: int
    """Faces of non-zero area but zero xy-projected area (walls): never ground."""
    downward_faces: int
    """Faces wound clockwise seen from above (normal by winding has n_z < 0)."""
    boundary_edges: int
    """Edges used by exactly one face (the rim of an open surface)."""
    non_manifold_edges: int
    """Edges used by more than two faces."""
    inconsistent_edges: int
    """Directed edges (a -> b) walked by more than one face: their faces disagree on winding."""
    duplicate_faces: int
    """Faces with the same three vertices as an earlier face (in any order)."""
    unreferenced_vertices: int
    """Vertices no face uses."""

    @property
    def fatal(self) -> bool:
        """True when the mesh cannot be a Surface (no faces, NaN/inf vertices, bad indices)."""
        return self.n_faces == 0 or self.nonfinite_vertices > 0 or self.bad_faces > 0

    def problems(self) -> list[str]:
        """One line per problem found, the fatal ones first; empty when there are none."""
        lines = []
        if self.n_faces == 0:
            lines.append("no triangles (empty mesh)")
        if self.nonfinite_vertices:
            lines.append(f"{self.nonfinite_vertices:,} NaN or infinite vertices (cannot be used)")
        if self.bad_faces:
            lines.append(f"{self.bad_faces:,} faces index past the vertex array or below 0")
        counts = (
            (self.degenerate_faces, "degenerate triangles (zero area, skipped by ground queries)"),
            (self.vertical_faces, "vertical triangles (never ground)"),
            (self.downward_faces, "downward-facing triangles (clockwise seen from above)"),
            (self.boundary_edges, "boundary edges (open surface)"),
            (self.non_manifold_edges, "non-manifold edges (more than 2 faces)"),
            (self.inconsistent_edges, "edges whose faces disagree on winding"),
            (self.duplicate_faces, "duplicate faces"),
            (self.unreferenced_vertices, "unreferenced vertices"),
        )
        lines.extend(f"{count:,} {what}" for count, what in counts if count)
        return lines


def diagnose(vertices: ArrayLike, faces: ArrayLike) -> MeshReport:
    """Count the parts and problems of raw mesh arrays (vertices (n, 3), faces (m, 3))."""
    v = np.asarray(vertices, dtype=np.float64).reshape(-1, 3)
    f = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
    n, m = len(v), len(f)
    finite_vertex: NDArray[np.bool_] = np.all(np.isfinite(v), axis=1)
    in_range = ((f >= 0) & (f < n)).all(axis=1)
    good = f[in_range]
    good = good[finite_vertex[good].all(axis=1)]  # faces with three existing, finite vertices

    used = np.zeros(n, dtype=bool)
    used[f[in_range].ravel()] = True
    bounds: Bounds | None = None
    use_for_bounds = used & finite_vertex
    if use_for_bounds.any():
        lo = v[use_for_bounds].min(axis=0)
        hi = v[use_for_bounds].max(axis=0)
        bounds = (
            (float(lo[0]), float(lo[1]), float(lo[2])),
            (float(hi[0]), float(hi[1]), float(hi[2])),
        )

    c = v[good]
    cross = np.cross(c[:, 1] - c[:, 0], c[:, 2] - c[:, 0])
    zero_area = ~np.any(cross != 0.0, axis=1)
    vertical = ~zero_area & (cross[:, 2] == 0.0)

    # edges: directed (a, b) of each face, self-edges (repeated index) left out
    directed = good[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)
    directed = directed[directed[:, 0] != directed[:, 1]]
    lo_idx = directed.min(axis=1)
    hi_idx = directed.max(axis=1)
    key = lo_idx * np.int64(max(n, 1)) + hi_idx
    _, counts = np.unique(key, return_counts=True)
    # faces that agree on winding walk a shared edge in opposite directions, so in a
    # consistently wound mesh every directed edge (a -> b) occurs at most once
    _, directed_counts = np.unique(
        directed[:, 0] * np.int64(max(n, 1)) + directed[:, 1], return_counts=True
    )
    sorted_faces = np.sort(good, axis=1)
    unique_faces = len(np.unique(sorted_faces, axis=0)) if len(good) else 0

    return MeshReport(
        n_vertices=n,
        n_faces=m,
        bounds=bounds,
        nonfinite_vertices=int(np.count_nonzero(~finite_vertex)),
        bad_faces=int(np.count_nonzero(~in_range)),
        degenerate_faces=int(np.count_nonzero(zero_area)),
        vertical_faces=int(np.count_nonzero(vertical)),
        downward_faces=int(np.count_nonzero(cross[:, 2] < 0.0)),
        boundary_edges=int(np.count_nonzero(counts == 1)),
        non_manifold_edges=int(np.count_nonzero(counts > 2)),
        inconsistent_edges=int(np.count_nonzero(directed_counts > 1)),
        duplicate_faces=len(good) - unique_faces,
        unreferenced_vertices=int(np.count_nonzero(~used)),
    )
