"""Cameras: the lecture's follow formula, the orbit camera, the rig; checked against hand geometry."""

from __future__ import annotations

import math

import numpy as np
import pytest

import surfwalk as sw
from surfwalk import camera as cam
from surfwalk.pose import pose_to_matrix, quat_from_axis_angle, quat_from_yaw, translation


def _model(x: float, y: float, z: float, yaw: float) -> np.ndarray:
    return pose_to_matrix((x, y, z), quat_from_yaw(yaw))


def _to_camera(view: np.ndarray, p_world) -> np.ndarray:
    return (view @ np.append(np.asarray(p_world, dtype=float), 1.0))[:3]


def test_object_origin_lands_where_hand_geometry_says() -> None:
    # Eye at (-D, 0, H) in the body frame looking at (A, 0, 0): by hand, the forward vector is
    # f = (A + D, 0, -H)/n, the camera's right is body -y, its up u = (H, 0, A + D)/n; the object
    # origin, seen from the eye at rel = (D, 0, -H), is at (0, u.rel, -f.rel) in camera space.
    d, h, a = cam.FOLLOW_DISTANCE_M, cam.FOLLOW_HEIGHT_M, cam.FOLLOW_LOOK_AHEAD_M
    n = math.hypot(a + d, h)
    expected = np.array([0.0, (h * d - (a + d) * h) / n, -((a + d) * d + h * h) / n])
    follow = cam.FollowCamera()
    for m in (_model(0, 0, 0, 0), _model(12.5, -3.0, 40.0, 2.1), _model(-7, 8, -1, -0.4)):
        view = follow.view_matrix(m)
        np.testing.assert_allclose(_to_camera(view, m[:3, 3]), expected, atol=1e-12)
        # The eye is D behind and H above the object, in the world.
        eye = np.linalg.inv(view)[:3, 3]
        np.testing.assert_allclose(eye, (m @ np.array([-d, 0.0, h, 1.0]))[:3], atol=1e-12)


def test_point_ahead_of_object_is_in_front_of_camera() -> None:
    follow = cam.FollowCamera()
    yaw = math.radians(135.0)
    m = _model(3.0, 4.0, 5.0, yaw)
    ahead = np.array([3.0, 4.0, 5.0]) + 10.0 * np.array([math.cos(yaw), math.sin(yaw), 0.0])
    p = _to_camera(follow.view_matrix(m), ahead)
    assert p[2] < -cam.FOLLOW_DISTANCE_M  # farther than the object, in front (-z)
    assert abs(p[0]) < 1e-12  # straight ahead: centred left-right
    # A point to the object's left (+y body) appears on the camera's left (-x).
    left = np.array([3.0, 4.0, 5.0]) + np.array([-math.sin(yaw), math.cos(yaw), 0.0])
    assert _to_camera(follow.view_matrix(m), left)[0] < 0.0


def test_object_frame_is_fixed_in_camera_space_when_object_moves_and_turns() -> None:
    follow = cam.FollowCamera()
    body_points = np.array([[1.0, 0.0, 0.0, 1.0], [0.0, 2.0, 0.5, 1.0], [-1.0, -1.0, 3.0, 1.0]]).T
    m1 = _model(0.0, 0.0, 0.0, 0.0)
    tilt = quat_from_axis_angle((1.0, 2.0, 0.5), 0.7)
    m2 = pose_to_matrix((50.0, -20.0, 7.0), tilt)
    seen1 = follow.view_matrix(m1) @ (m1 @ body_points)
    seen2 = follow.view_matrix(m2) @ (m2 @ body_points)
    np.testing.assert_allclose(seen1, seen2, atol=1e-10)
    # ...but a world-fixed point moves in camera space when the object turns.
    m3 = _model(0.0, 0.0, 0.0, math.radians(90.0))
    world_point = np.array([5.0, 0.0, 0.0])
    assert not np.allclose(
        _to_camera(follow.view_matrix(m1), world_point),
        _to_camera(follow.view_matrix(m3), world_point),
    )


def test_camera_delta_is_applied_last_in_camera_space() -> None:
    base = cam.FollowCamera()
    pushed = cam.FollowCamera(camera_delta=translation((0.0, 0.0, -1.0)))
    m = _model(1.0, 2.0, 3.0, 0.3)
    p0 = _to_camera(base.view_matrix(m), m[:3, 3])
    p1 = _to_camera(pushed.view_matrix(m), m[:3, 3])
    np.testing.assert_allclose(p1 - p0, [0.0, 0.0, -1.0], atol=1e-12)


def test_orbit_eye_from_azimuth_and_elevation() -> None:
    target = np.array([10.0, -5.0, 2.0])
    d = 20.0
    cases = {
        (0.0, 0.0): (d, 0.0, 0.0),
        (90.0, 30.0): (0.0, d * math.sqrt(3.0) / 2.0, d / 2.0),
        (180.0, -45.0): (-d / math.sqrt(2.0), 0.0, -d / math.sqrt(2.0)),
    }
    for (az_deg, el_deg), offset in cases.items():
        orbit = cam.OrbitCamera(target, d, math.radians(az_deg), math.radians(el_deg))
        view = orbit.view_matrix()
        np.testing.assert_allclose(np.linalg.inv(view)[:3, 3], target + offset, atol=1e-12)
        # The target is straight ahead at the distance.
        np.testing.assert_allclose(_to_camera(view, target), [0.0, 0.0, -d], atol=1e-12)


def test_orbit_pan_moves_target_in_view_plane() -> None:
    d = 10.0
    # Looking from -y towards +y, level: the camera's right is +x and its up is +z.
    orbit = cam.OrbitCamera((0.0, 0.0, 0.0), d, math.radians(-90.0), 0.0)
    orbit.pan(0.1, 0.0)
    np.testing.assert_allclose(orbit.target, [1.0, 0.0, 0.0], atol=1e-12)
    orbit.pan(0.0, 0.2)
    np.testing.assert_allclose(orbit.target, [1.0, 0.0, 2.0], atol=1e-12)
    np.testing.assert_allclose(orbit.eye, [1.0, -d, 2.0], atol=1e-12)


def test_orbit_zoom_and_elevation_clamp() -> None:
    orbit = cam.OrbitCamera((0.0, 0.0, 0.0), 40.0, 0.0, 0.0)
    orbit.zoom(0.5)
    assert orbit.distance == pytest.approx(20.0)
    orbit.zoom(1e-9)
    assert orbit.distance == cam.ORBIT_MIN_DISTANCE_M
    orbit.zoom(1e12)
    assert orbit.distance == cam.ORBIT_MAX_DISTANCE_M
    with pytest.raises(ValueError):
        orbit.zoom(0.0)
    orbit.orbit(0.0, 10.0)
    assert orbit.elevation == pytest.approx(math.pi / 2 - cam.ORBIT_POLE_MARGIN_RAD)
    orbit.orbit(0.0, -20.0)
    assert orbit.elevation == pytest.approx(-(math.pi / 2 - cam.ORBIT_POLE_MARGIN_RAD))
    assert np.all(np.isfinite(orbit.view_matrix()))


def test_rig_toggles_between_follow_and_orbit() -> None:
    rig = cam.CameraRig(cam.FollowCamera(), cam.OrbitCamera((0.0, 0.0, 0.0), 30.0, 0.0, 0.0))
    m = _model(4.0, 5.0, 6.0, 1.0)
    assert rig.active == "follow"
    np.testing.assert_allclose(rig.view_matrix(m), rig.follow.view_matrix(m))
    np.testing.assert_allclose(
        rig.eye_position(m), (m @ np.array([-cam.FOLLOW_DISTANCE_M, 0, cam.FOLLOW_HEIGHT_M, 1]))[:3]
    )
    assert rig.toggle() == "orbit"
    np.testing.assert_allclose(rig.eye_position(m), [30.0, 0.0, 0.0], atol=1e-12)
    assert rig.toggle() == "follow"


# -- the spring arm (issue 8 §1) -------------------------------------------------------------------

#: Frames per second and walking speed of the generated paths (the default walker: 0.5 m x 12/s).
FPS = 60.0
SPEED_M_S = 6.0
#: What every frame must show: the eye this far (m) over the ground at least, and the segment from
#: the eye to the object clear of the ground, checked at points at most this far (m) apart.
MIN_EYE_CLEARANCE_M = 0.1
SEGMENT_SAMPLE_M = 0.25


def _plane(slope_deg: float) -> sw.Surface:
    """z = -tan(slope)·x on [-60, 60] x [-20, 20] (downhill towards +x), 1 m cells."""
    x = np.arange(-60.0, 60.0 + 1e-9, 1.0)
    y = np.arange(-20.0, 20.0 + 1e-9, 1.0)
    z = np.tile(-math.tan(math.radians(slope_deg)) * x, (y.size, 1))
    return sw.Surface.from_heightmap(z, cell_size=1.0, origin=(-60.0, -20.0))


def _path_models(
    surface: sw.Surface, start_xy, heading: float, seconds: float, height: float = 1.0
) -> list[tuple[float, np.ndarray]]:
    """(t, model matrix) per frame of an object walking straight at SPEED_M_S, ``height`` over
    the ground (found independently of the camera, by the surface's own query)."""
    out = []
    d = np.array([math.cos(heading), math.sin(heading)])
    for i in range(round(seconds * FPS) + 1):
        t = i / FPS
        x, y = np.asarray(start_xy, dtype=float) + SPEED_M_S * t * d
        hit = surface.ground(x, y)
        assert hit is not None, "the path left the surface"
        out.append((t, _model(x, y, hit.z + height, heading)))
    return out


def _check_view(surface: sw.Surface, eye: np.ndarray, obj: np.ndarray) -> None:
    z_eye = surface.ground(eye[0], eye[1])
    assert z_eye is not None and eye[2] >= z_eye.z + MIN_EYE_CLEARANCE_M
    n = max(2, math.ceil(np.linalg.norm(obj - eye) / SEGMENT_SAMPLE_M) + 1)
    pts = eye + np.linspace(0.0, 1.0, n)[:, None] * (obj - eye)
    z, _, face = surface.ground_batch(pts[:, :2])
    on = face >= 0
    assert np.all(pts[on, 2] >= z[on]), "the line of sight goes through the ground"


def _drive_camera(camera, models) -> list[np.ndarray]:
    eyes = []
    for t, m in models:
        view = camera.view_matrix(m, t)
        eye = np.linalg.inv(view)[:3, 3]
        np.testing.assert_allclose(eye, camera.eye, atol=1e-9)
        eyes.append(eye)
    return eyes


@pytest.mark.parametrize("slope_deg", [35.0, 40.0, 45.0])
def test_spring_arm_downhill_keeps_eye_over_ground_and_object_in_sight(slope_deg: float) -> None:
    s = _plane(slope_deg)
    # The lecture's eye would be under this plane: 2.5 m up, 6 m back uphill (6·tan θ > 3.5 m).
    assert FOLLOW_HEIGHT_OVER_GROUND_M < cam.FOLLOW_DISTANCE_M * math.tan(math.radians(slope_deg))
    models = _path_models(s, (-45.0, 0.0), 0.0, 12.0)
    spring = cam.SpringArmCamera(s)
    lecture = cam.FollowCamera()
    below = 0
    for (_t, m), eye in zip(models, _drive_camera(spring, models), strict=True):
        _check_view(s, eye, m[:3, 3])
        lecture_eye = np.linalg.inv(lecture.view_matrix(m))[:3, 3]
        below += lecture_eye[2] < s.ground(*lecture_eye[:2]).z
    assert below == len(models)  # the lecture's camera is in the ground in every frame here


#: The lecture's eye over the object's own ground: 2.5 m above an object 1 m over the ground.
FOLLOW_HEIGHT_OVER_GROUND_M = cam.FOLLOW_HEIGHT_M + 1.0


def _steepest_faces(surface: sw.Surface, count: int) -> list[tuple[np.ndarray, np.ndarray]]:
    """(centroid xy, downhill unit xy) of the ``count`` steepest triangles (by their normals)."""
    v, f = surface.vertices, surface.faces
    n = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    order = np.argsort(n[:, 2])[:count]  # smallest n_z = steepest
    out = []
    for k in order:
        downhill = n[k, :2] / np.linalg.norm(n[k, :2])  # the normal leans downhill
        out.append((v[f[k]].mean(axis=0)[:2], downhill))
    return out


def test_spring_arm_across_the_steepest_faces_of_hills() -> None:
    hills = sw.terrain("hills")
    frames = 0
    for centre, downhill in _steepest_faces(hills, 6):
        for direction in (downhill, -downhill):  # down the face, and up it
            heading = math.atan2(direction[1], direction[0])
            start = centre - 1.5 * SPEED_M_S * direction  # cross the face in the middle of 3 s
            models = _path_models(hills, start, heading, 3.0)
            spring = cam.SpringArmCamera(hills)
            for (_, m), eye in zip(models, _drive_camera(spring, models), strict=True):
                _check_view(hills, eye, m[:3, 3])
                frames += 1
    assert frames == 6 * 2 * 181


def test_spring_arm_without_lag_on_flat_ground_is_the_lecture_formula() -> None:
    flat = sw.Surface.from_heightmap(np.zeros((61, 61)), cell_size=2.0, origin=(-60.0, -60.0))
    spring = cam.SpringArmCamera(flat, lag=0.0, rotation_lag=0.0)
    lecture = cam.FollowCamera()
    rng = np.random.default_rng(3)
    for i in range(50):
        x, y = rng.uniform(-40.0, 40.0, 2)
        m = _model(x, y, 1.0, rng.uniform(-math.pi, math.pi))
        np.testing.assert_allclose(
            spring.view_matrix(m, i / 60.0), lecture.view_matrix(m), rtol=0, atol=1e-12
        )
    # No surface at all: no collision, the same formula.
    free = cam.SpringArmCamera(None, lag=0.0, rotation_lag=0.0)
    m = _model(3.0, -2.0, 7.0, 0.4)
    np.testing.assert_allclose(free.view_matrix(m, 0.0), lecture.view_matrix(m), atol=1e-12)


def _lagged_walker_eyes(fps: float, surface, script) -> np.ndarray:
    """Eye positions every 1/6 s (a frame time of 30, 60 and 144 fps alike) of a spring arm
    (default lags) behind a time-based Walker updated at ``fps``; ``script``: (action, press t,
    release t)."""
    w = sw.Walker(surface, start=(0.0, 0.0, 0.3), mode="linear", per_frame=False)
    for action, t0, t1 in script:
        w.press(action, t0)
        w.release(action, t1)
    spring = cam.SpringArmCamera(surface)
    eyes = []
    step = round(fps / 6.0)
    for i in range(round(2.5 * fps) + 1):
        t = i / fps
        w.update(t)
        spring.view_matrix(w.model_matrix, t)
        if i % step == 0:
            eyes.append(spring.eye.copy())
    return np.array(eyes)


def test_spring_arm_lag_is_the_same_at_30_60_and_144_fps() -> None:
    # A held 0-0.5 s (6 turn events), then W 0.5-1.5 s (12 steps): on flat ground the walker's
    # path is straight pieces whose corners fall at 0, 0.5 and 1.5 s, frame times of every rate.
    flat = sw.Surface.from_heightmap(np.zeros((61, 61)), cell_size=2.0, origin=(-60.0, -60.0))
    script = [("left", 0.0, 0.5), ("forward", 0.5, 1.5)]
    paths = [_lagged_walker_eyes(fps, flat, script) for fps in (30.0, 60.0, 144.0)]
    assert len(paths[0]) == 16  # 0, 1/6, ..., 2.5 s
    for other in paths[1:]:
        assert np.max(np.linalg.norm(other - paths[0], axis=1)) <= 1e-6
    # ...and the lag is real: half-way through the walk the eye trails the lag-free eye.
    w = sw.Walker(flat, start=(0.0, 0.0, 0.3))
    w.press("left", 0.0)
    w.release("left", 0.5)
    w.update(1.0)
    w.press("forward", 0.5)
    w.release("forward", 1.5)
    w.update(1.0)
    no_lag = cam.SpringArmCamera(flat, lag=0.0, rotation_lag=0.0)
    no_lag.view_matrix(w.model_matrix, 1.0)
    assert np.linalg.norm(paths[0][6] - no_lag.eye) > 0.3  # about 6 m/s x 0.1 s
    # On hills the walker's path bends with the ground between frames: the eye paths then
    # differ by how well straight chords between frames fit it (0.8 mm measured, 30 vs 144 fps).
    hills = sw.terrain("hills")
    script = [("forward", 0.0, 2.0), ("left", 0.5, 1.0)]
    paths = [_lagged_walker_eyes(fps, hills, script) for fps in (30.0, 144.0)]
    assert np.max(np.linalg.norm(paths[1] - paths[0], axis=1)) <= 2e-3


def test_spring_arm_lag_follows_a_ramp_a_constant_speed_times_lag_behind() -> None:
    spring = cam.SpringArmCamera(None, lag=0.2, rotation_lag=0.0)
    v = 3.0
    for fps in (30.0, 144.0):
        spring.reset()
        for i in range(int(3 * fps) + 1):
            t = i / fps
            spring.view_matrix(_model(v * t, 0.0, 0.0, 0.0), t)
        # after 3 s (15 time constants) the pivot trails the object by v·lag
        wanted = v * 3.0 - v * 0.2 - cam.FOLLOW_DISTANCE_M
        assert spring.eye[0] == pytest.approx(wanted, abs=1e-5)


def test_spring_arm_arguments_are_checked() -> None:
    with pytest.raises(sw.UsageError, match="lag"):
        cam.SpringArmCamera(None, lag=-1.0)
    with pytest.raises(sw.UsageError, match="probe_radius"):
        cam.SpringArmCamera(None, probe_radius=math.nan)
    with pytest.raises(sw.UsageError, match="look_ahead"):
        cam.SpringArmCamera(None, look_ahead=0.0)


def test_orbit_camera_never_below_the_ground() -> None:
    s = _plane(40.0)
    target = np.array([0.0, 0.0, 1.0])
    orbit = cam.OrbitCamera(target, 30.0, math.radians(180.0), math.radians(5.0), surface=s)
    # Looking from uphill (-x), low: the sphere's eye would be 20 m under the slope.
    free = target + 30.0 * orbit.direction
    assert free[2] < s.ground(free[0], free[1]).z
    for az in np.linspace(-math.pi, math.pi, 37):
        for el in (-1.2, -0.3, 0.0, 0.2, 0.6):
            orbit.azimuth, orbit.elevation = az, el
            eye = np.linalg.inv(orbit.view_matrix())[:3, 3]
            hit = s.ground(eye[0], eye[1])
            if hit is not None:
                assert eye[2] >= hit.z + cam.ORBIT_CLEARANCE_M - 1e-9
