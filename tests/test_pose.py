"""Pose math checked along independent paths (axis-angle, rotated vectors, Rodrigues)."""

import math

import numpy as np
import pytest

from surfwalk import pose

RNG = np.random.default_rng(7)


def rodrigues(axis, angle):
    """Rotation matrix from axis-angle, computed independently of quaternions."""
    k = np.asarray(axis, float) / np.linalg.norm(axis)
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(angle) * kx + (1 - math.cos(angle)) * kx @ kx


def random_axis_angles(n):
    axes = RNG.normal(size=(n, 3))
    angles = RNG.uniform(-math.pi, math.pi, size=n)
    return zip(axes, angles, strict=True)


def test_matrix_from_quat_matches_rodrigues():
    for axis, angle in random_axis_angles(50):
        q = pose.quat_from_axis_angle(axis, angle)
        np.testing.assert_allclose(
            pose.matrix_from_quat(q)[:3, :3], rodrigues(axis, angle), atol=1e-12
        )


def test_quat_rotate_matches_matrix_on_vectors():
    for axis, angle in random_axis_angles(20):
        q = pose.quat_from_axis_angle(axis, angle)
        v = RNG.normal(size=3)
        np.testing.assert_allclose(pose.quat_rotate(q, v), rodrigues(axis, angle) @ v, atol=1e-12)


def test_yaw_rotates_x_to_y():
    q = pose.quat_from_yaw(math.pi / 2)
    np.testing.assert_allclose(pose.quat_rotate(q, [1, 0, 0]), [0, 1, 0], atol=1e-15)
    assert pose.yaw_of(pose.quat_from_yaw(2.5)) == pytest.approx(2.5)


def test_hamilton_product_composes_b_then_a():
    a = pose.quat_from_axis_angle([0, 0, 1], 0.7)
    b = pose.quat_from_axis_angle([1, 0, 0], -1.1)
    v = np.array([0.3, -2.0, 1.5])
    np.testing.assert_allclose(
        pose.quat_rotate(pose.quat_multiply(a, b), v),
        rodrigues([0, 0, 1], 0.7) @ (rodrigues([1, 0, 0], -1.1) @ v),
        atol=1e-12,
    )


def test_quat_from_matrix_round_trip_up_to_sign():
    for axis, angle in random_axis_angles(200):
        q = pose.quat_from_axis_angle(axis, angle)
        m = np.eye(4)
        m[:3, :3] = rodrigues(axis, angle)
        back = pose.quat_from_matrix(m)
        assert min(np.abs(back - q).max(), np.abs(back + q).max()) < 1e-12
        assert back[0] >= 0.0


def test_quat_from_matrix_near_180_degrees_is_accurate():
    for axis in ([1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 0], [1, -2, 3]):
        for angle in (math.pi, math.pi - 1e-9, -math.pi + 1e-7):
            m = np.eye(4)
            m[:3, :3] = rodrigues(axis, angle)
            q = pose.quat_from_matrix(m)
            np.testing.assert_allclose(pose.matrix_from_quat(q)[:3, :3], m[:3, :3], atol=1e-12)


def test_quat_from_matrix_strips_scale():
    # glm::quat_cast on a matrix scaled by 2 gives the wrong angle (1.156 rad instead of 1.0).
    axis, angle = np.array([0.2, -0.5, 1.0]), 1.0
    for scale in ([2, 2, 2], [0.5, 3, 7]):
        m = np.eye(4)
        m[:3, :3] = rodrigues(axis, angle) @ np.diag(scale)
        m[:3, 3] = [5, 6, 7]
        q = pose.quat_from_matrix(m)
        assert pose.quat_angle(q, pose.quat_from_axis_angle(axis, angle)) < 1e-12
        assert 2 * math.acos(abs(q[0])) == pytest.approx(angle, abs=1e-12)


def test_quat_from_matrix_keeps_previous_hemisphere():
    # yaw 269° and 271° straddle the place where the canonical sign (w >= 0) flips.
    q269 = pose.quat_from_matrix(pose.matrix_from_quat(pose.quat_from_yaw(math.radians(179))))
    m271 = pose.matrix_from_quat(pose.quat_from_yaw(math.radians(181)))
    canonical = pose.quat_from_matrix(m271)
    assert np.dot(canonical, q269) < 0  # the trap: without `previous` the sign jumps
    continuous = pose.quat_from_matrix(m271, previous=q269)
    assert np.dot(continuous, q269) > 0.99
    assert pose.quat_angle(continuous, canonical) < 1e-12


def test_pose_matrix_round_trip():
    p = np.array([500_000.25, 4_000_000.5, 312.0])
    q = pose.quat_from_axis_angle([1, 2, 3], 0.4)
    m = pose.pose_to_matrix(p, q)
    np.testing.assert_array_equal(m[:3, 3], p)
    np.testing.assert_allclose(
        m[:3, :3] @ [1.0, 0, 0], pose.quat_rotate(q, [1.0, 0, 0]), atol=1e-15
    )
    p2, q2 = pose.matrix_to_pose(m)
    np.testing.assert_array_equal(p2, p)
    assert pose.quat_angle(q2, q) < 1e-12


def test_slerp_endpoints_and_midpoint():
    q0 = pose.quat_from_axis_angle([0, 0, 1], 0.2)
    q1 = pose.quat_from_axis_angle([0, 0, 1], 1.4)
    np.testing.assert_allclose(pose.slerp(q0, q1, 0.0), q0, atol=1e-15)
    np.testing.assert_allclose(pose.slerp(q0, q1, 1.0), q1, atol=1e-15)
    np.testing.assert_allclose(
        pose.slerp(q0, q1, 0.5), pose.quat_from_axis_angle([0, 0, 1], 0.8), atol=1e-14
    )
    np.testing.assert_allclose(
        pose.slerp(q0, q1, 0.25), pose.quat_from_axis_angle([0, 0, 1], 0.5), atol=1e-14
    )


def test_slerp_takes_shortest_path():
    q0 = pose.quat_from_yaw(math.radians(170))
    q1 = -pose.quat_from_yaw(math.radians(-170))  # 20° away the short way, stored with flipped sign
    mid = pose.slerp(q0, q1, 0.5)
    assert pose.quat_angle(mid, pose.quat_from_yaw(math.pi)) < 1e-12


@pytest.mark.parametrize(
    "q1",
    [
        pose.quat_from_yaw(0.3),
        pose.quat_from_yaw(0.3 + 1e-12),
        -pose.quat_from_yaw(0.3),
        pose.quat_from_yaw(0.3 + math.pi),
    ],
    ids=["identical", "nearly identical", "negated", "opposite rotation"],
)
def test_slerp_never_nan(q1):
    q0 = pose.quat_from_yaw(0.3)
    for t in np.linspace(0, 1, 11):
        r = pose.slerp(q0, q1, float(t))
        assert np.all(np.isfinite(r))
        assert np.linalg.norm(r) == pytest.approx(1.0)


def test_lerp():
    np.testing.assert_allclose(pose.lerp([0, 0, 0], [2, 4, 6], 0.25), [0.5, 1, 1.5])


def test_look_at_and_perspective_put_target_at_screen_centre():
    view = pose.look_at([10, 0, 5], [0, 0, 0], [0, 0, 1])
    proj = pose.perspective(math.radians(60), 16 / 9, 0.1, 1000)
    clip = proj @ view @ np.array([0, 0, 0, 1.0])
    ndc = clip[:3] / clip[3]
    np.testing.assert_allclose(ndc[:2], [0, 0], atol=1e-12)
    assert -1 < ndc[2] < 1
    # Looking along -x with z up, the camera's right is forward × up = (-x) × z = +y.
    right = proj @ view @ np.array([0, 1.0, 0, 1.0])
    assert right[0] / right[3] > 0


def test_invert_rigid_matches_inverse():
    m = pose.pose_to_matrix([1, 2, 3], pose.quat_from_axis_angle([1, 1, 0], 0.9))
    np.testing.assert_allclose(pose.invert_rigid(m), np.linalg.inv(m), atol=1e-12)


def test_bad_inputs_raise():
    with pytest.raises(ValueError):
        pose.normalize_quat([0, 0, 0, 0])
    with pytest.raises(ValueError):
        pose.quat_from_matrix(np.zeros((4, 4)))
    with pytest.raises(ValueError):
        pose.quat_from_matrix(np.full((4, 4), np.nan))
