"""The interpolation modes as pure functions, against the lecture's numbers computed by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest

from surfwalk import pose
from surfwalk.motion import interpolation as interp


def angle_between(a: np.ndarray, b: np.ndarray) -> float:
    """Rotation angle from a to b, precise for tiny angles (atan2, not acos)."""
    r = pose.quat_multiply(b, pose.quat_conjugate(a))
    return 2.0 * math.atan2(float(np.linalg.norm(r[1:])), abs(float(r[0])))


def test_lecture_constants() -> None:
    assert interp.LECTURE_POSITION_FACTOR == 0.08
    assert interp.LECTURE_SLERP_FACTOR == 0.25
    assert interp.LECTURE_STOP_DISTANCE == 0.01
    assert interp.LECTURE_FPS == 60.0
    assert interp.LECTURE_EVENT_RATE_HZ == 12.0


def test_lecture_linear_split_is_i_over_5() -> None:
    # 12 events/s at 60 frames/s: 60/12 = 5 frames per event, v = i/5, clamped at 1.
    for i in range(0, 8):
        v = interp.linear_fraction_per_frame(i, 12.0, 60.0)
        assert v == pytest.approx(min(i / 5.0, 1.0), abs=1e-15)
    frames = np.arange(7)
    np.testing.assert_allclose(
        interp.linear_fraction_per_frame(frames, 12.0, 60.0), [0, 0.2, 0.4, 0.6, 0.8, 1, 1]
    )


def test_linear_timed_fraction() -> None:
    assert interp.linear_fraction_timed(0.0, 12.0) == 0.0
    assert interp.linear_fraction_timed(1 / 24, 12.0) == pytest.approx(0.5)
    assert interp.linear_fraction_timed(1.0, 12.0) == 1.0
    assert interp.linear_fraction_timed(-0.1, 12.0) == 0.0


def test_exponential_remaining_is_the_per_frame_factor_compounded() -> None:
    # n frames at 60 fps of "8 % of the rest" leave 0.92**n; the time-based form must agree at
    # frame times and interpolate between them.
    for n in (1, 2, 5, 60):
        expected = 1.0
        for _ in range(n):
            expected *= 1.0 - 0.08
        assert interp.exponential_remaining(n / 60.0) == pytest.approx(expected, rel=1e-12)
    # half a frame: sqrt(0.92); negative time: nothing has happened
    assert interp.exponential_remaining(1 / 120.0) == pytest.approx(math.sqrt(0.92), rel=1e-12)
    assert interp.exponential_remaining(-1.0) == 1.0
    # exp(-lambda t) with lambda = -60 ln 0.92
    lam = -60.0 * math.log(0.92)
    assert interp.exponential_remaining(0.37) == pytest.approx(math.exp(-lam * 0.37), rel=1e-12)


def test_segment_fractions_per_mode() -> None:
    assert interp.segment_fractions("none", 0.0, 12.0) == (1.0, 1.0)
    vp, vq = interp.segment_fractions("linear", 0.05, 12.0)
    assert vp == vq == pytest.approx(0.6)
    vp, vq = interp.segment_fractions("exponential", 2 / 60.0, 12.0)
    assert vp == pytest.approx(1 - 0.92**2)
    assert vq == pytest.approx(1 - 0.75**2)
    with pytest.raises(ValueError, match="unknown"):
        interp.segment_fractions("cubic", 0.1, 12.0)


def test_repeated_slerp_25_percent_equals_one_slerp_by_one_minus_075_to_the_n() -> None:
    # Why the time-based exponential mode may evaluate rotation analytically.
    q0 = pose.quat_from_axis_angle((0.3, -0.2, 1.0), 0.4)
    qt = pose.quat_from_axis_angle((1.0, 0.5, 0.2), 2.1)
    q = q0
    for n in range(1, 9):
        q = pose.slerp(q, qt, 0.25)
        assert angle_between(q, pose.slerp(q0, qt, 1 - 0.75**n)) < 1e-12


def test_lecture_exponential_step_hand_sequence() -> None:
    # From p = 0 toward p_t = (1, 0, 0), with a 40° yaw to turn: each frame 8 % of the rest,
    # slerp 25 % of the rest.
    p, q = np.zeros(3), pose.IDENTITY_QUAT.copy()
    pt, qt = np.array([1.0, 0.0, 0.0]), pose.quat_from_yaw(math.radians(40.0))
    expected_x = [0.08, 0.1536, 0.221312]  # 1 - 0.92, 1 - 0.92², 1 - 0.92³
    expected_yaw = [10.0, 17.5, 23.125]  # 40·(1 - 0.75^n) degrees
    for ex, ey in zip(expected_x, expected_yaw, strict=True):
        p, q, moved = interp.lecture_exponential_step(p, q, pt, qt)
        assert moved
        assert p[0] == pytest.approx(ex, abs=1e-15)
        assert math.degrees(pose.yaw_of(q)) == pytest.approx(ey, abs=1e-9)


def test_lecture_stop_condition_both_within_001() -> None:
    qt = pose.quat_from_yaw(0.0)
    pt = np.zeros(3)
    # distance 0.0105 > 0.01: it steps
    p, _, moved = interp.lecture_exponential_step([0.0105, 0, 0], qt, pt, qt)
    assert moved and p[0] == pytest.approx(0.0105 * 0.92)
    # distance exactly 0.01 and equal rotation: it stops (the lecture's test is "> 0.01")
    p, _, moved = interp.lecture_exponential_step([0.01, 0, 0], qt, pt, qt)
    assert not moved and p[0] == 0.01
    # position close but rotation far (component distance of a 10° yaw ≈ 0.087): both still move
    q_far = pose.quat_from_yaw(math.radians(10.0))
    p, q, moved = interp.lecture_exponential_step([0.005, 0, 0], q_far, pt, qt)
    assert moved
    assert p[0] == pytest.approx(0.005 * 0.92)
    assert math.degrees(pose.yaw_of(q)) == pytest.approx(7.5, abs=1e-9)
    # the quaternion component distance, as the lecture's delta_angle
    d = interp.quat_component_distance(q_far, qt)
    assert d == pytest.approx(
        math.sqrt((math.cos(math.radians(5)) - 1) ** 2 + math.sin(math.radians(5)) ** 2)
    )


def test_interpolate_pose_midpoint() -> None:
    p, q = interp.interpolate_pose(
        [0, 0, 0], pose.quat_from_yaw(0.0), [2, 4, 6], pose.quat_from_yaw(1.0), 0.5, 0.5
    )
    np.testing.assert_allclose(p, [1, 2, 3])
    assert pose.yaw_of(q) == pytest.approx(0.5, abs=1e-12)


def test_modes_cycle() -> None:
    assert interp.MODES == (
        ("none", False),
        ("linear", True),
        ("linear", False),
        ("exponential", True),
        ("exponential", False),
    )
    assert {m for m, _ in interp.MODES} == set(interp.MODE_NAMES)
