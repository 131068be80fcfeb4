"""Test support for the motion tests: analytic stand-in surfaces and a session driver.

The analytic stand-ins have the one method a Walker needs (``ground(x, y, z_ref)``, plus
``ground_batch`` for the crowd) and answer from a closed formula, so tests have an independent
reference for the ground height.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import NamedTuple

import numpy as np

from surfwalk.surface import Surface


class Hit(NamedTuple):
    z: float
    normal: np.ndarray
    face: int


class AnalyticSurface:
    """Ground z = f(x, y) on the rectangle [x0, x1] x [y0, y1] (closed); nothing outside.

    ``z_ref`` is honoured: a point whose ground is above z_ref has no ground (one layer only).
    """

    def __init__(
        self,
        f: Callable[[np.ndarray, np.ndarray], np.ndarray],
        grad: Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]],
        bounds: tuple[float, float, float, float],
        default_start: tuple[float, float, float] = (0.0, 0.0, 0.0),
    ) -> None:
        self.f, self.grad, self.rect = f, grad, bounds
        x0, x1, y0, y1 = bounds
        self.bounds = ((x0, y0, -math.inf), (x1, y1, math.inf))
        self.default_start = default_start
        self.calls = 0

    def _inside(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        x0, x1, y0, y1 = self.rect
        return (x >= x0) & (x <= x1) & (y >= y0) & (y <= y1)

    def ground(self, x: float, y: float, z_ref: float = math.inf) -> Hit | None:
        self.calls += 1
        xa, ya = np.array([x]), np.array([y])
        if not self._inside(xa, ya)[0]:
            return None
        z = float(self.f(xa, ya)[0])
        if z > z_ref:
            return None
        gx, gy = self.grad(xa, ya)
        n = np.array([-gx[0], -gy[0], 1.0])
        return Hit(z, n / np.linalg.norm(n), 0)

    def ground_batch(
        self, xy: np.ndarray, z_ref: float | np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        xy = np.asarray(xy, dtype=np.float64)
        x, y = xy[:, 0], xy[:, 1]
        zr = np.full(len(x), math.inf) if z_ref is None else np.broadcast_to(z_ref, x.shape)
        z = self.f(x, y).astype(np.float64)
        ok = self._inside(x, y) & (z <= zr)
        gx, gy = self.grad(x, y)
        n = np.column_stack([-gx, -gy, np.ones_like(x)])
        n /= np.linalg.norm(n, axis=1)[:, None]
        z = np.where(ok, z, np.nan)
        n[~ok] = np.nan
        return z, n, np.where(ok, 0, -1).astype(np.int64)


class GridSurface(Surface):
    """A heightmap Surface that also keeps its closed formula ``f(x, y)`` (for the tests)."""

    f: Callable[[np.ndarray, np.ndarray], np.ndarray]


def sampled(
    f: Callable[[np.ndarray, np.ndarray], np.ndarray], half: float, cells: int
) -> GridSurface:
    """f sampled on a (cells + 1)² heightmap over [-half, half]² (a heightfield Surface)."""
    xs = np.linspace(-half, half, cells + 1)
    ys = xs[::-1]  # row 0 is the north edge
    z = f(xs[None, :], ys[:, None])
    d = 2.0 * half / cells
    s = GridSurface.from_heightmap(z, (d, d), (-half, -half), default_start=(0.0, 0.0, 0.0))
    s.f = f
    return s


def plane(slope_x: float = 0.0, half: float = 100.0) -> GridSurface:
    """z = slope_x · x on [-half, half]² (exact: a plane is its own triangulation)."""
    return sampled(lambda x, y: slope_x * x + 0.0 * y, half, 8)


#: Radius of curvature of the dome stand-in (m).
DOME_RADIUS_M = 20.0
#: Heightmap cells per metre of the dome.
DOME_CELLS_PER_M = 10
#: How far the sampled dome is below the sphere at most (m): the sag of a cell's diagonal chord.
DOME_SAG_M = (math.sqrt(2.0) / DOME_CELLS_PER_M) ** 2 / (8.0 * DOME_RADIUS_M)


def dome(radius: float = DOME_RADIUS_M, half: float = 10.0) -> GridSurface:
    """A spherical cap z = sqrt(R² − x² − y²) − R (convex: chords cut under it) on [-half, half]²,
    sampled every 0.1 m."""

    def f(x: np.ndarray, y: np.ndarray) -> np.ndarray:
        return np.sqrt(radius**2 - x**2 - y**2) - radius

    return sampled(f, half, round(2 * half * DOME_CELLS_PER_M))


#: An input of a scripted session: (time s, "press" | "release", action).
Input = tuple[float, str, str]


def run_session(
    walker: object, inputs: list[Input], frames: list[float] | np.ndarray
) -> dict[float, tuple[np.ndarray, np.ndarray]]:
    """Feed inputs and frames in time order (inputs at a frame's time first) and record the pose.

    Returns {frame time: (position, orientation)} for every frame.
    """
    todo = sorted(inputs)
    out: dict[float, tuple[np.ndarray, np.ndarray]] = {}
    i = 0
    for tf in sorted(set(float(t) for t in frames)):
        while i < len(todo) and todo[i][0] <= tf:
            t, kind, action = todo[i]
            getattr(walker, kind)(action, t)
            i += 1
        walker.update(tf)  # type: ignore[attr-defined]
        out[tf] = (walker.position, walker.orientation)  # type: ignore[attr-defined]
    return out


def hold(action: str, t0: float, t1: float) -> list[Input]:
    """Press at t0, release at t1."""
    return [(t0, "press", action), (t1, "release", action)]


#: Tolerance when counting frames up to t_end (frames), against float noise in t_end·fps.
FRAME_COUNT_SLACK = 1e-9


def frame_times(fps: float, t_end: float) -> np.ndarray:
    """0, 1/fps, 2/fps, ... up to t_end (each computed as i/fps, no accumulated drift)."""
    n = math.floor(t_end * fps + FRAME_COUNT_SLACK)
    return np.arange(n + 1) / fps


def angle_between(a: np.ndarray, b: np.ndarray) -> float:
    """Rotation angle (rad) from a to b, precise for tiny angles (atan2, not acos)."""
    from surfwalk import pose

    r = pose.quat_multiply(b, pose.quat_conjugate(a))
    return 2.0 * math.atan2(float(np.linalg.norm(r[1:])), abs(float(r[0])))
