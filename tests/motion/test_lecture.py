"""The lecture's behaviour through the Walker: its numbers and its setMatrix / interpolateMat code.

Lecture: 60 frames/s, 12 key events/s, so 5 frames per event and v = i/5 (linear split);
GLSphereInt3D::interpolateMat moves 8 % of the remaining vector and slerps 25 % per frame until
within 0.01.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from motion_support import AnalyticSurface, angle_between, frame_times, hold, run_session

from surfwalk import pose
from surfwalk.motion import Walker


def test_frame_counted_linear_is_5_frames_per_event_with_v_i_over_5(flat: AnalyticSurface) -> None:
    w = Walker(flat, start=(0.0, 0.0, 0.0), mode="linear", per_frame=True)
    w.press("forward", 0.0)
    w.update(0.0)  # the frame that takes the event shows p_0 (i = 0)
    assert w.position[0] == 0.0
    for i in range(1, 6):  # frames 1..5 after the event: v = i/5 of the 0.5 m step
        w.update(i / 60.0)
        assert w.position[0] == pytest.approx(0.5 * i / 5.0, abs=1e-15)
    # frame 5 is at 5/60 = 1/12 s, when the second event arrives: it starts from p_t of the first
    assert w.events_processed == 2
    assert w.target_position[0] == pytest.approx(1.0)
    w.update(6 / 60.0)
    assert w.position[0] == pytest.approx(0.5 + 0.5 / 5.0, abs=1e-15)


def test_frame_counted_linear_counts_frames_not_time(flat: AnalyticSurface) -> None:
    # At 30 fps the lecture's split still takes 5 frames per event: half the speed of time.
    w = Walker(flat, start=(0.0, 0.0, 0.0), mode="linear", per_frame=True)
    w.press("forward", 0.0)
    w.update(0.0)
    w.release("forward", 0.05)
    for i in range(1, 4):
        w.update(i / 30.0)
    assert w.position[0] == pytest.approx(0.5 * 3 / 5.0, abs=1e-15)


def test_frame_counted_turn_slerps_i_over_5_of_10_degrees(flat: AnalyticSurface) -> None:
    w = Walker(flat, start=(0.0, 0.0, 0.0), mode="linear", per_frame=True)
    w.press("left", 0.0)
    w.release("left", 0.01)
    w.update(0.0)
    for i in range(1, 6):
        w.update(i / 60.0)
        assert math.degrees(w.heading) == pytest.approx(10.0 * i / 5.0, abs=1e-9)


def test_at_exactly_60_fps_frame_counted_and_time_based_linear_agree(flat: AnalyticSurface) -> None:
    inputs = hold("forward", 0.0, 1.0) + hold("left", 0.25, 0.5)
    frames = frame_times(60.0, 1.5)
    a = run_session(Walker(flat, (0, 0, 0), mode="linear", per_frame=True), inputs, frames)
    b = run_session(Walker(flat, (0, 0, 0), mode="linear", per_frame=False), inputs, frames)
    for t in frames:
        assert np.linalg.norm(a[t][0] - b[t][0]) < 1e-12
        assert angle_between(a[t][1], b[t][1]) < 1e-9


def test_frame_counted_exponential_is_interpolate_mat(flat: AnalyticSurface) -> None:
    # One forward tap: every update (the event's frame too) moves 8 % of the rest:
    # x_n = 0.5·(1 − 0.92^n), until 0.5·0.92^n <= 0.01, i.e. n = 47 (0.5·0.92^46 = 0.0108).
    w = Walker(flat, start=(0.0, 0.0, 0.0), mode="exponential", per_frame=True)
    w.press("forward", 0.0)
    w.release("forward", 0.0)
    stop_n = math.ceil(math.log(0.01 / 0.5) / math.log(0.92))
    assert stop_n == 47
    for n in range(1, 80):
        w.update((n - 1) / 60.0)
        expected = 0.5 * (1.0 - 0.92 ** min(n, stop_n))
        assert w.position[0] == pytest.approx(expected, abs=1e-12), n
    assert 0.5 - w.position[0] <= 0.01


def test_time_based_exponential_at_60_fps_matches_the_frame_counted_one_at_frame_times(
    flat: AnalyticSurface,
) -> None:
    # The time-based mode: after the event the rest decays as 0.92^(60·dt). Frame-counted moves
    # first on the event's own frame, so at frame n (t = n/60) it has made n + 1 steps.
    w = Walker(flat, start=(0.0, 0.0, 0.0), mode="exponential", per_frame=False)
    run_session(w, hold("forward", 0.0, 0.0) + hold("left", 0.0, 0.0), [0.0])
    for n in (1, 5, 30):
        w.update(n / 60.0)
        assert w.position[0] == pytest.approx(0.5 * (1 - 0.92**n), abs=1e-12)
        assert math.degrees(w.heading) == pytest.approx(10.0 * (1 - 0.75**n), abs=1e-9)


def test_set_matrix_first_call_places_then_sets_the_target(flat: AnalyticSurface) -> None:
    w = Walker(flat, start=(0.0, 0.0, 0.0), mode="exponential", per_frame=True, on_ground=False)
    m1 = pose.pose_to_matrix([1.0, 2.0, 3.0], pose.quat_from_yaw(0.3))
    w.set_matrix(m1)  # _position_initialized was false: the object goes there at once
    np.testing.assert_allclose(w.model_matrix, m1, atol=1e-12)
    m2 = pose.pose_to_matrix([2.0, 2.0, 3.0], pose.quat_from_yaw(0.3 + math.radians(40.0)))
    w.set_matrix(m2)
    np.testing.assert_allclose(w.position, [1.0, 2.0, 3.0])  # not yet
    np.testing.assert_allclose(w.target_matrix, m2, atol=1e-12)
    # interpolateMat, three times: position 8 % of the rest, slerp 25 %
    for x, yaw_deg in [(1.08, 10.0), (1.1536, 17.5), (1.221312, 23.125)]:
        assert w.interpolate_mat()
        assert w.position[0] == pytest.approx(x, abs=1e-12)
        assert math.degrees(w.heading - 0.3) == pytest.approx(yaw_deg, abs=1e-9)
    # it stops when within 0.01 and the quaternion component distance is within 0.01
    for _ in range(200):
        w.interpolate_mat()
    assert not w.interpolate_mat()
    assert 0.0 < 2.0 - w.position[0] <= 0.01


def test_set_matrix_with_interpolation_off_jumps(flat: AnalyticSurface) -> None:
    w = Walker(flat, start=(0.0, 0.0, 0.0))
    w.set_matrix(np.eye(4))
    w.interpolating = False
    m = pose.pose_to_matrix([4.0, 0.0, 1.0], pose.quat_from_yaw(1.0))
    w.set_matrix(m)
    np.testing.assert_allclose(w.model_matrix, m, atol=1e-12)


def test_set_matrix_strips_scale(flat: AnalyticSurface) -> None:
    # glm::quat_cast of a scale-2 matrix rotated 1.0 rad gives 1.156 rad; ours gives 1.0.
    w = Walker(flat, start=(0.0, 0.0, 0.0), on_ground=False)
    m = pose.pose_to_matrix([0.0, 0.0, 1.0], pose.quat_from_axis_angle([0.0, 0.0, 1.0], 1.0))
    m[:3, :3] *= 2.0
    w.set_matrix(m)
    assert w.heading == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_allclose(np.linalg.norm(w.model_matrix[:3, :3], axis=0), 1.0)
    # a tilted, anisotropically scaled one: the body x axis points where m's x column does
    q = pose.quat_from_axis_angle([1.0, 2.0, 0.5], 0.8)
    m = pose.pose_to_matrix([0.0, 0.0, 1.0], q)
    m[:3, :3] = m[:3, :3] @ np.diag([3.0, 0.5, 1.5])
    w.set_matrix(m)
    w.interpolating = False
    w.set_matrix(m)
    assert angle_between(w.orientation, q) < 1e-9


def test_set_matrix_keeps_the_target_quat_in_the_current_hemisphere(flat: AnalyticSurface) -> None:
    # yaw 269° then 271°: quat_cast's canonical signs differ; the target must be the near one,
    # so the lecture's component distance is small and slerp is short.
    w = Walker(flat, start=(0.0, 0.0, 0.0), on_ground=False)
    w.set_matrix(pose.pose_to_matrix([0, 0, 1], pose.quat_from_yaw(math.radians(179.0))))
    w.set_matrix(pose.pose_to_matrix([0, 0, 1], pose.quat_from_yaw(math.radians(181.0))))
    assert float(np.dot(w.orientation, w.target_orientation)) > 0.99
    w.interpolate_mat()
    assert math.degrees(angle_between(w.orientation, pose.quat_from_yaw(math.radians(179.5)))) == (
        pytest.approx(0.0, abs=1e-9)
    )
