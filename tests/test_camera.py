"""Cameras: the lecture's follow formula, the orbit camera, the rig; checked against hand geometry."""

from __future__ import annotations

import math

import numpy as np
import pytest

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
