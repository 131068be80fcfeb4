"""Cameras (math only): the lecture's follow camera, a free orbit camera, and the rig that switches.

Conventions (docs/CONVENTIONS.md): world right-handed, Z up; body x forward, y left, z up; metres,
radians. View matrices are camera_from_world (4, 4) float64, OpenGL style: the camera looks down its
own -z with y up; ``pose.perspective`` gives the projection.

The follow camera is main_navigation.cpp's line::

    camera_matrix = camera_delta * camera_transformation * glm::inverse(object_transformation);

``inverse(object_transformation)`` takes world points into the object's body frame,
``camera_transformation`` is a view matrix expressed in that body frame (where the camera sits
relative to the object), and ``camera_delta`` is an extra camera-space adjustment (identity unless
the user nudges the view). The object therefore stays at a fixed place on screen however it moves.
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from surfwalk.pose import look_at

Mat = NDArray[np.float64]

#: Default follow camera, in the body frame: the eye this far behind the object (m) ...
FOLLOW_DISTANCE_M = 6.0
#: ... this far above it (m) ...
FOLLOW_HEIGHT_M = 2.5
#: ... looking at the point this far ahead of the object (m), on its body z = 0 plane.
FOLLOW_LOOK_AHEAD_M = 2.0

#: The orbit camera's elevation stays this far (rad) short of straight up / down, where the view
#: direction would be parallel to the up vector and look_at would be undefined.
ORBIT_POLE_MARGIN_RAD = math.radians(1.0)
#: Nearest and farthest the orbit camera may be from its target (m).
ORBIT_MIN_DISTANCE_M = 0.5
ORBIT_MAX_DISTANCE_M = 20_000.0

WORLD_UP = np.array([0.0, 0.0, 1.0])

CameraName = Literal["follow", "orbit"]


def default_camera_transformation() -> Mat:
    """The follow camera's view matrix in the body frame: behind, above, looking ahead, up +z."""
    return look_at(
        (-FOLLOW_DISTANCE_M, 0.0, FOLLOW_HEIGHT_M), (FOLLOW_LOOK_AHEAD_M, 0.0, 0.0), WORLD_UP
    )


def _as_matrix(m: ArrayLike, name: str) -> Mat:
    a = np.array(m, dtype=np.float64)
    if a.shape != (4, 4) or not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be a finite (4, 4) matrix, got shape {a.shape}")
    return a


class FollowCamera:
    """The camera attached to the object (the lecture's formula).

    ``camera_transformation`` (4, 4): camera_from_body, a view matrix in the body frame
    (default: ``default_camera_transformation()``). ``camera_delta`` (4, 4): camera-space
    adjustment applied last (default identity).
    """

    def __init__(
        self, camera_transformation: ArrayLike | None = None, camera_delta: ArrayLike | None = None
    ) -> None:
        self.camera_transformation: Mat = (
            default_camera_transformation()
            if camera_transformation is None
            else _as_matrix(camera_transformation, "camera_transformation")
        )
        self.camera_delta: Mat = (
            np.eye(4) if camera_delta is None else _as_matrix(camera_delta, "camera_delta")
        )

    def view_matrix(self, model_matrix: ArrayLike) -> Mat:
        """camera_from_world = camera_delta @ camera_transformation @ inverse(model_matrix)."""
        m = _as_matrix(model_matrix, "model_matrix")
        view: Mat = self.camera_delta @ self.camera_transformation @ np.linalg.inv(m)
        return view


class OrbitCamera:
    """A free camera on a sphere around ``target`` (3,): eye = target + distance · direction.

    direction = (cos(elevation)·cos(azimuth), cos(elevation)·sin(azimuth), sin(elevation)) in the
    world, azimuth counter-clockwise from +x seen from above, elevation up from the XY plane.
    The camera looks at the target with +z up.
    """

    def __init__(
        self,
        target: ArrayLike = (0.0, 0.0, 0.0),
        distance: float = 50.0,
        azimuth: float = math.radians(-90.0),
        elevation: float = math.radians(35.0),
    ) -> None:
        t = np.array(target, dtype=np.float64)
        if t.shape != (3,) or not np.all(np.isfinite(t)):
            raise ValueError(f"target must be 3 finite numbers, got {target!r}")
        if not all(math.isfinite(v) for v in (distance, azimuth, elevation)):
            raise ValueError("distance, azimuth and elevation must be finite")
        self.target: Mat = t
        self.distance = _clamp(float(distance), ORBIT_MIN_DISTANCE_M, ORBIT_MAX_DISTANCE_M)
        self.azimuth = float(azimuth)
        self.elevation = _clamp_elevation(float(elevation))

    @property
    def direction(self) -> Mat:
        """Unit vector (3,) from the target towards the eye."""
        ce = math.cos(self.elevation)
        return np.array(
            [ce * math.cos(self.azimuth), ce * math.sin(self.azimuth), math.sin(self.elevation)]
        )

    @property
    def eye(self) -> Mat:
        """The camera position (3,) in the world."""
        return self.target + self.distance * self.direction

    def orbit(self, d_azimuth: float, d_elevation: float) -> None:
        """Turn around the target by these angles (rad); elevation stops short of the poles."""
        self.azimuth = math.remainder(self.azimuth + d_azimuth, math.tau)
        self.elevation = _clamp_elevation(self.elevation + d_elevation)

    def zoom(self, factor: float) -> None:
        """Multiply the distance by ``factor`` (> 0; < 1 comes closer), within the distance limits."""
        if not (math.isfinite(factor) and factor > 0.0):
            raise ValueError(f"zoom factor must be a positive number, got {factor}")
        self.distance = _clamp(self.distance * factor, ORBIT_MIN_DISTANCE_M, ORBIT_MAX_DISTANCE_M)

    def pan(self, dx: float, dy: float) -> None:
        """Move the target in the view plane: dx along the camera's right, dy along its up.

        Both are fractions of the distance, so a pan moves the picture by the same amount at any
        zoom.
        """
        view = self.view_matrix()
        right, up = view[0, :3], view[1, :3]  # camera x and y axes in world coordinates
        self.target = self.target + self.distance * (dx * right + dy * up)

    def view_matrix(self) -> Mat:
        """camera_from_world (4, 4), looking from ``eye`` at ``target`` with +z up."""
        return look_at(self.eye, self.target, WORLD_UP)


class CameraRig:
    """The follow and the orbit camera; ``toggle()`` switches between them (the lecture's key 2)."""

    def __init__(
        self, follow: FollowCamera | None = None, orbit: OrbitCamera | None = None
    ) -> None:
        self.follow = FollowCamera() if follow is None else follow
        self.orbit = OrbitCamera() if orbit is None else orbit
        self.active: CameraName = "follow"

    def toggle(self) -> CameraName:
        """Switch to the other camera and return the name of the one now active."""
        self.active = "orbit" if self.active == "follow" else "follow"
        return self.active

    def view_matrix(self, model_matrix: ArrayLike) -> Mat:
        """The active camera's camera_from_world; the orbit camera ignores ``model_matrix``."""
        if self.active == "follow":
            return self.follow.view_matrix(model_matrix)
        return self.orbit.view_matrix()

    def eye_position(self, model_matrix: ArrayLike) -> Mat:
        """The active camera's position (3,) in the world (the inverse view's translation)."""
        eye: Mat = np.linalg.inv(self.view_matrix(model_matrix))[:3, 3].astype(np.float64)
        return eye


def _clamp(v: float, lo: float, hi: float) -> float:
    return min(hi, max(lo, v))


def _clamp_elevation(e: float) -> float:
    limit = math.pi / 2.0 - ORBIT_POLE_MARGIN_RAD
    return _clamp(e, -limit, limit)
