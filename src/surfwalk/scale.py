"""The walker scale a terrain suggests: how big the walker is, how far it steps, where the camera is.

The default walker (a 1 m sphere, 0.5 m steps at 12 events/s = 6 m/s, the camera 6 m behind)
suits a terrain from about 40 m to 1 km across: it crosses 1 km in under 3 minutes. On a bigger
terrain everything of length scales by ``factor`` = extent / 1 km (the walker crosses any such
terrain in the same ~2.8 minutes and the camera sees its relief); on a smaller one by
extent / 40 m. ``extent`` is the larger horizontal side of the surface's bounds. A built-in
terrain may carry its own suggestion (``BUILT_IN``); a mesh file gets one from its size.
Turn angles and times never scale: ``scaled_params`` multiplies every MotionParams field in
metres (height, step, step heights, radius) by the factor.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

from surfwalk.motion.params import MotionParams

#: Terrains this wide or narrower (m) keep the default walker ...
DEFAULT_SCALE_MAX_EXTENT_M = 1000.0
#: ... and so do terrains this wide or wider (m); smaller ones shrink it.
DEFAULT_SCALE_MIN_EXTENT_M = 40.0

#: Suggested (walker, camera) scale factors of the built-in terrains. hills (381 m): the default
#: walker crosses it in about a minute. jacksboro (29.9 km x 31.8 km, cells of 74 x 93 m,
#: 236-1076 m): a 20 m walker with 10 m steps (120 m/s) crosses it in about 4 minutes, and the
#: camera, CAMERA_FACTOR m behind and up per metre of the default's, sees the ridges and valleys.
BUILT_IN: dict[str, tuple[float, float]] = {"hills": (1.0, 1.0), "jacksboro": (20.0, 50.0)}


@dataclass(frozen=True)
class WalkerScale:
    """A walker scale: the default walker's lengths times ``factor``, the camera's times
    ``camera_factor`` (None: ``factor``)."""

    factor: float = 1.0
    camera_factor: float | None = None

    def __post_init__(self) -> None:
        for v in (self.factor, self.camera_factor):
            if v is not None and not (math.isfinite(v) and v > 0.0):
                raise ValueError(f"scale factor must be a positive number, got {v}")

    def length(self, metres: float) -> float:
        """A default length (m) at this scale (m)."""
        return metres * self.factor

    def camera(self) -> dict[str, float]:
        """SpringArmCamera's lengths (m) at this scale: arm, height, look_ahead, clearance, probe."""
        from surfwalk import camera as cam

        k = self.factor if self.camera_factor is None else self.camera_factor
        return {
            "arm": k * cam.FOLLOW_DISTANCE_M,
            "height": k * cam.FOLLOW_HEIGHT_M,
            "look_ahead": k * cam.FOLLOW_LOOK_AHEAD_M,
            "clearance": k * cam.SPRING_CLEARANCE_M,
            "probe_radius": k * cam.SPRING_PROBE_RADIUS_M,
        }


def factor_from_extent(extent_m: float) -> float:
    """The scale factor for a terrain ``extent_m`` m across (see the module docstring)."""
    if not (math.isfinite(extent_m) and extent_m > 0.0):
        return 1.0
    if extent_m > DEFAULT_SCALE_MAX_EXTENT_M:
        return extent_m / DEFAULT_SCALE_MAX_EXTENT_M
    if extent_m < DEFAULT_SCALE_MIN_EXTENT_M:
        return extent_m / DEFAULT_SCALE_MIN_EXTENT_M
    return 1.0


def suggested_scale(surface: Any, name: str | None = None) -> WalkerScale:
    """The scale for ``surface``: a built-in terrain's own (by ``name``), else from its size."""
    if name is not None and name in BUILT_IN:
        return WalkerScale(*BUILT_IN[name])
    (x0, y0, _), (x1, y1, _) = surface.bounds
    return WalkerScale(factor_from_extent(max(x1 - x0, y1 - y0)))


def scaled_params(base: MotionParams, walker_scale: WalkerScale) -> MotionParams:
    """``base`` with every finite length field (unit "m") times the scale's factor."""
    k = walker_scale.factor
    changes = {
        f.name: getattr(base, f.name) * k
        for f in dataclasses.fields(base)
        if f.metadata.get("unit") == "m"
        and isinstance(getattr(base, f.name), float)
        and math.isfinite(getattr(base, f.name))
    }
    return base.replace(**changes)
