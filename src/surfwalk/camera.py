"""Cameras (math only): the lecture's follow camera, a free orbit camera, and the rig that switches.

Conventions (docs/CONVENTIONS.md): world right-handed, Z up; body x forward, y left, z up; metres,
radians. View matrices are camera_from_world (4, 4) float64, OpenGL style: the camera looks down its
own -z with y up; ``pose.perspective`` gives the projection.

``FollowCamera`` is main_navigation.cpp's line::

    camera_matrix = camera_delta * camera_transformation * glm::inverse(object_transformation);

``inverse(object_transformation)`` takes world points into the object's body frame,
``camera_transformation`` is a view matrix expressed in that body frame (where the camera sits
relative to the object), and ``camera_delta`` is an extra camera-space adjustment (identity unless
the user nudges the view). The object therefore stays at a fixed place on screen however it moves.

``SpringArmCamera`` (the viewer's default follow camera, as Unreal's USpringArmComponent) puts the
same wanted eye behind and above the object, then shortens the arm from the object to that eye
where the terrain is in the way and keeps the eye a clearance over the ground; its position and
rotation lag are time-based (see ``surfwalk.smoothing``). With no lag on open ground it is the
lecture's formula.
"""

from __future__ import annotations

import math
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from surfwalk.errors import UsageError
from surfwalk.pose import look_at
from surfwalk.smoothing import ExponentialFollower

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

#: Spring arm defaults (as Unreal's: probe radius 12 cm; Cinemachine's camera radius 0.1 m).
SPRING_CLEARANCE_M = 0.3
SPRING_PROBE_RADIUS_M = 0.12
#: Position and rotation lag: time constants (s) of the exponential approach; 0 = no lag.
SPRING_LAG_S = 0.1
SPRING_ROTATION_LAG_S = 0.05
#: The arm is probed at this fraction of the probe radius apart (0.06 m at the default) ...
SPRING_SAMPLE_SPACING = 0.5
#: ... with at most this many samples (a very long arm is probed more coarsely) ...
SPRING_MAX_SAMPLES = 256
#: ... and the blocked point refined by this many bisection steps (the arm shortens smoothly).
SPRING_BISECTION_STEPS = 10
#: The orbit camera's eye stays at least this far (m) above the ground under it.
ORBIT_CLEARANCE_M = 0.3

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

    def view_matrix(self, model_matrix: ArrayLike, t: float | None = None) -> Mat:
        """camera_from_world = camera_delta @ camera_transformation @ inverse(model_matrix).

        ``t`` (s) is accepted for the same call as SpringArmCamera's and has no effect.
        """
        m = _as_matrix(model_matrix, "model_matrix")
        view: Mat = self.camera_delta @ self.camera_transformation @ np.linalg.inv(m)
        return view


def _finite(value: float, name: str, minimum: float | None = 0.0, *, strict: bool = False) -> float:
    v = float(value)
    low_ok = minimum is None or (v > minimum if strict else v >= minimum)
    if not (math.isfinite(v) and low_ok):
        bound = "" if minimum is None else f" {'>' if strict else '>='} {minimum:g}"
        raise UsageError(f"SpringArmCamera: {name} must be a finite number{bound}, got {value!r}")
    return v


def _heading(m: Mat) -> float:
    """Yaw (rad) of the body's x axis projected on the XY plane."""
    return math.atan2(m[1, 0], m[0, 0])


class SpringArmCamera:
    """A follow camera on an arm that the terrain shortens, with time-based lag.

    The wanted eye is ``arm`` m behind and ``height`` m above the lagged object position, along
    its lagged heading (yaw only, so a tilted body does not swing the camera); the camera looks
    at the point ``look_ahead`` m ahead of the object. The segment from the object (not lagged,
    as Unreal's trace) to the wanted eye is probed with a sphere of ``probe_radius`` m against
    ``surface`` (its ground queries; None: no collision): the eye goes to the farthest point
    before the first contact, then at least ``clearance`` m above the ground under it. ``lag``
    and ``rotation_lag`` are time constants (s) of the position and heading's exponential
    approach (0: none); the first call and ``reset()`` put the camera where it wants to be.

    Where the object stands under another layer of the surface (a bridge), layers above it are
    ignored; elsewhere the probe keeps to the top surface.
    """

    def __init__(
        self,
        surface: Any | None,
        arm: float = FOLLOW_DISTANCE_M,
        height: float = FOLLOW_HEIGHT_M,
        look_ahead: float = FOLLOW_LOOK_AHEAD_M,
        clearance: float = SPRING_CLEARANCE_M,
        probe_radius: float = SPRING_PROBE_RADIUS_M,
        lag: float = SPRING_LAG_S,
        rotation_lag: float = SPRING_ROTATION_LAG_S,
    ) -> None:
        self.surface = surface
        self.arm = _finite(arm, "arm")
        self.height = _finite(height, "height", None)
        self.look_ahead = _finite(look_ahead, "look_ahead", strict=True)
        self.clearance = _finite(clearance, "clearance")
        self.probe_radius = _finite(probe_radius, "probe_radius")
        self._position = ExponentialFollower(_finite(lag, "lag"))
        self._yaw = ExponentialFollower(_finite(rotation_lag, "rotation_lag"))
        self._yaw_target: float | None = None
        self.eye: Mat = np.zeros(3)
        #: Arm length used in the last frame as a fraction of the wanted one (1: not shortened).
        self.arm_fraction = 1.0
        self._samples: Mat = np.zeros(0)

    @property
    def lag(self) -> float:
        """Position lag time constant (s)."""
        return self._position.tau

    @property
    def rotation_lag(self) -> float:
        """Rotation (heading) lag time constant (s)."""
        return self._yaw.tau

    def reset(self) -> None:
        """Drop the lag state: the next view is where the camera wants to be."""
        self._position.reset()
        self._yaw.reset()
        self._yaw_target = None

    def view_matrix(self, model_matrix: ArrayLike, t: float | None = None) -> Mat:
        """camera_from_world (4, 4) for the object at ``model_matrix`` at time ``t`` (s).

        ``t`` drives the lag; None means no lag for this call (the camera snaps).
        """
        m = _as_matrix(model_matrix, "model_matrix")
        obj = m[:3, 3].copy()
        yaw = _heading(m)
        if self._yaw_target is not None:  # unwrap: the heading target moves continuously
            yaw = self._yaw_target + math.remainder(yaw - self._yaw_target, math.tau)
        self._yaw_target = yaw
        if t is None:
            self.reset()
            self._yaw_target = yaw
            t = 0.0
        pivot = self._position.update(obj, t)
        yaw_shown = float(self._yaw.update(np.array([yaw]), t)[0])
        c, s = math.cos(yaw_shown), math.sin(yaw_shown)
        wanted = pivot + np.array([-self.arm * c, -self.arm * s, self.height])
        look = obj + self.look_ahead * np.array([c, s, 0.0])
        self.eye = self._probe(obj, wanted)
        return look_at(self.eye, look, WORLD_UP)

    # -- the probe ---------------------------------------------------------------------------------

    def _z_ref(self, surface: Any, obj: Mat) -> float:
        """Highest ground the probe considers: all of it, or only what is below an overhung object."""
        top = surface.ground(obj[0], obj[1])
        return float(obj[2]) if top is not None and top.z > obj[2] else math.inf

    def _blocked(self, surface: Any, points: Mat, z_ref: float) -> NDArray[np.bool_]:
        """(N,) whether the probe sphere at each point (N, 3) touches the ground."""
        z, normal, face = surface.ground_batch(points[:, :2], z_ref)
        gap = points[:, 2] - z
        # perpendicular distance to the (locally planar) ground: the vertical gap times n_z
        out: NDArray[np.bool_] = (face >= 0) & (gap * normal[:, 2] < self.probe_radius)
        return out

    def _blocked_one(self, surface: Any, p: Mat, z_ref: float) -> bool:
        hit = surface.ground(p[0], p[1], z_ref)
        return hit is not None and (p[2] - hit.z) * hit.normal[2] < self.probe_radius

    def _fractions(self, n: int) -> Mat:
        """np.linspace(0, 1, n + 1), kept while n stays (the arm's length rarely changes)."""
        if self._samples.shape[0] != n + 1:
            self._samples = np.linspace(0.0, 1.0, n + 1)
        return self._samples

    def _probe(self, obj: Mat, wanted: Mat) -> Mat:
        """The eye: along obj → wanted up to the first contact, then over the ground."""
        self.arm_fraction = 1.0
        surface = self.surface
        if surface is None:
            return wanted
        z_ref = self._z_ref(surface, obj)
        d = wanted - obj
        length = math.sqrt(float(np.dot(d, d)))  # np.linalg.norm's value, without its checks
        eye = wanted
        if length > 0.0:
            spacing = max(SPRING_SAMPLE_SPACING * self.probe_radius, length / SPRING_MAX_SAMPLES)
            n = max(1, math.ceil(length / spacing))
            s = self._fractions(n)
            blocked = self._blocked(surface, obj + s[:, None] * d, z_ref)
            if blocked.any():
                i = int(np.argmax(blocked))
                lo, hi = (0.0, 0.0) if i == 0 else (float(s[i - 1]), float(s[i]))
                for _ in range(SPRING_BISECTION_STEPS if i > 0 else 0):
                    mid = 0.5 * (lo + hi)
                    if self._blocked_one(surface, obj + mid * d, z_ref):
                        hi = mid
                    else:
                        lo = mid
                self.arm_fraction = lo
                eye = obj + lo * d
        # Lifting the eye raises every point of the segment to the object: it stays clear.
        return _lift(surface, eye, self.clearance, z_ref)


def _lift(surface: Any, eye: Mat, clearance: float, z_ref: float = math.inf) -> Mat:
    """``eye`` moved up, if needed, to ``clearance`` m over the ground under it."""
    hit = surface.ground(eye[0], eye[1], z_ref)
    if hit is None or eye[2] >= hit.z + clearance:
        return eye
    return np.array([eye[0], eye[1], hit.z + clearance])


class OrbitCamera:
    """A free camera on a sphere around ``target`` (3,): eye = target + distance · direction.

    direction = (cos(elevation)·cos(azimuth), cos(elevation)·sin(azimuth), sin(elevation)) in the
    world, azimuth counter-clockwise from +x seen from above, elevation up from the XY plane.
    The camera looks at the target with +z up. Given a ``surface``, the eye never goes below
    ``clearance`` m over the ground under it (it is lifted straight up; the angles are kept, so
    it comes down again where the ground falls away).
    """

    def __init__(
        self,
        target: ArrayLike = (0.0, 0.0, 0.0),
        distance: float = 50.0,
        azimuth: float = math.radians(-90.0),
        elevation: float = math.radians(35.0),
        *,
        surface: Any | None = None,
        clearance: float = ORBIT_CLEARANCE_M,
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
        self.surface = surface
        self.clearance = float(clearance)

    @property
    def direction(self) -> Mat:
        """Unit vector (3,) from the target towards the eye."""
        ce = math.cos(self.elevation)
        return np.array(
            [ce * math.cos(self.azimuth), ce * math.sin(self.azimuth), math.sin(self.elevation)]
        )

    @property
    def eye(self) -> Mat:
        """The camera position (3,) in the world (over the ground, given a surface)."""
        eye: Mat = self.target + self.distance * self.direction
        if self.surface is not None:
            eye = _lift(self.surface, eye, self.clearance)
        return eye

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
    """The follow and the orbit camera; ``toggle()`` switches between them (the lecture's key 2).

    ``follow`` is the lecture's FollowCamera (default) or a SpringArmCamera.
    """

    def __init__(
        self,
        follow: FollowCamera | SpringArmCamera | None = None,
        orbit: OrbitCamera | None = None,
    ) -> None:
        self.follow = FollowCamera() if follow is None else follow
        self.orbit = OrbitCamera() if orbit is None else orbit
        self.active: CameraName = "follow"

    def toggle(self) -> CameraName:
        """Switch to the other camera and return the name of the one now active."""
        self.active = "orbit" if self.active == "follow" else "follow"
        return self.active

    def view_matrix(self, model_matrix: ArrayLike, t: float | None = None) -> Mat:
        """The active camera's camera_from_world at time ``t`` (s; drives a spring arm's lag).

        The orbit camera ignores ``model_matrix`` and ``t``.
        """
        if self.active == "follow":
            return self.follow.view_matrix(model_matrix, t)
        return self.orbit.view_matrix()

    def eye_position(self, model_matrix: ArrayLike, t: float | None = None) -> Mat:
        """The active camera's position (3,) in the world (the inverse view's translation)."""
        eye: Mat = np.linalg.inv(self.view_matrix(model_matrix, t))[:3, 3].astype(np.float64)
        return eye


def _clamp(v: float, lo: float, hi: float) -> float:
    return min(hi, max(lo, v))


def _clamp_elevation(e: float) -> float:
    limit = math.pi / 2.0 - ORBIT_POLE_MARGIN_RAD
    return _clamp(e, -limit, limit)
