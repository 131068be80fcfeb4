"""Deterministic benchmark meshes for the ground-query benchmark (benchmarks/ground.py).

Every mesh is a pure function of its arguments (fixed seeds), so runs on different machines and
days measure the same thing. Heights come from one smooth function of (x, y).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from surfwalk.surface.heightfield import heightfield_mesh

SEED = 20_131_127
"""Seed of every random choice in the benchmark meshes."""

GRID_SPACING_M = 1.0
"""Cell size of the regular grids (m)."""

HILL_AMPLITUDE_M = 25.0
"""Amplitude of the smooth height function (m)."""

HILL_WAVELENGTH_M = 180.0
"""Wavelength of the smooth height function (m)."""

JITTER_FRACTION = 0.3
"""Delaunay points are a grid jittered by up to this fraction of the spacing."""


@dataclass(frozen=True)
class BenchMesh:
    """A benchmark mesh; ``heightfield`` is (z (R, C), dx, dy, x0, y0) when it is a regular grid."""

    name: str
    vertices: NDArray[np.float64]
    faces: NDArray[np.int64]
    heightfield: tuple[NDArray[np.float64], float, float, float, float] | None


def smooth_height(x: NDArray[np.float64], y: NDArray[np.float64]) -> NDArray[np.float64]:
    """Rolling hills: a sum of two sine products (m)."""
    k = 2.0 * np.pi / HILL_WAVELENGTH_M
    return HILL_AMPLITUDE_M * (
        np.sin(k * x) * np.cos(0.7 * k * y) + 0.3 * np.sin(2.3 * k * x + 1.1 * k * y)
    )


def regular_grid(n_vertices_side: int, name: str) -> BenchMesh:
    """A square heightfield of n x n vertices (2 (n-1)^2 triangles), spacing GRID_SPACING_M."""
    d = GRID_SPACING_M
    rows = cols = n_vertices_side
    xs = np.arange(cols, dtype=np.float64) * d
    ys = np.arange(rows - 1, -1, -1, dtype=np.float64) * d  # row 0 is the north edge
    z = smooth_height(xs[None, :], ys[:, None])
    vertices, faces = heightfield_mesh(z, d, d, 0.0, 0.0)
    return BenchMesh(name, vertices, faces, (z, d, d, 0.0, 0.0))


def jittered_delaunay(n_vertices_side: int, name: str) -> BenchMesh:
    """Delaunay triangulation of an n x n grid of jittered points (about 2 (n-1)^2 triangles)."""
    from scipy.spatial import Delaunay

    rng = np.random.default_rng(SEED)
    d = GRID_SPACING_M
    gx, gy = np.meshgrid(np.arange(n_vertices_side) * d, np.arange(n_vertices_side) * d)
    xy = np.column_stack([gx.ravel(), gy.ravel()])
    inner = (
        (xy[:, 0] > 0) & (xy[:, 0] < xy[:, 0].max()) & (xy[:, 1] > 0) & (xy[:, 1] < xy[:, 1].max())
    )
    jitter = rng.uniform(-JITTER_FRACTION, JITTER_FRACTION, size=xy.shape) * d
    xy[inner] += jitter[inner]  # the border stays straight, so the domain is a square
    tri = Delaunay(xy)
    faces = tri.simplices.astype(np.int64)
    vertices = np.column_stack([xy, smooth_height(xy[:, 0], xy[:, 1])])
    # counter-clockwise seen from above
    a, b, c = vertices[faces[:, 0]], vertices[faces[:, 1]], vertices[faces[:, 2]]
    cw = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]) < 0
    faces[cw] = faces[cw][:, [0, 2, 1]]
    return BenchMesh(name, vertices, faces, None)


def benchmark_meshes(quick: bool = False) -> list[BenchMesh]:
    """The three meshes of issue 4 (20k grid, 2M grid, 500k Delaunay), or small ones for --quick."""
    if quick:
        return [
            regular_grid(101, "grid 20k"),
            regular_grid(201, "grid 80k (quick stand-in for 2M)"),
            jittered_delaunay(101, "delaunay 20k (quick stand-in for 500k)"),
        ]
    return [
        regular_grid(101, "grid 20k"),
        regular_grid(1001, "grid 2M"),
        jittered_delaunay(501, "delaunay 500k"),
    ]
