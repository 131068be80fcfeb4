"""Where a headless walker starts: a given point on the ground, heading given or the terrain's."""

from __future__ import annotations

from typing import Any

from surfwalk.errors import SurfwalkError, UsageError


def resolve_start(
    surface: Any, x: float, y: float, heading: float | None = None, what: str = "start"
) -> tuple[float, float, float]:
    """(x, y, heading rad); ``UsageError`` naming ``what`` if there is no ground at (x, y). A
    missing heading is the surface's default start heading (0 if it has none)."""
    if surface.ground(x, y) is None:
        (x0, y0, _), (x1, y1, _) = surface.bounds
        raise UsageError(
            f"{what} {x:g},{y:g}: no ground there (bounds x {x0:g}..{x1:g}, y {y0:g}..{y1:g})"
        )
    if heading is None:
        from surfwalk.motion.crowd import default_start_of

        try:
            heading = default_start_of(surface)[2]
        except SurfwalkError:
            heading = 0.0
    return x, y, heading
