"""The Walker: actions, steps on the ground, refusal at the edge, frame times, frame-rate independence.

Expected values come from hand geometry and from the analytic stand-in surfaces (motion_support.py),
not from the walker's own output.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from motion_support import (
    DOME_SAG_M,
    AnalyticSurface,
    Input,
    angle_between,
    dome,
    frame_times,
    hold,
    plane,
    run_session,
    sampled,
)

from surfwalk import pose
from surfwalk.errors import UsageError
from surfwalk.motion import ACTIONS, MODES, STATUS_NO_GROUND, STATUS_OK, MotionParams
from surfwalk.motion import Walker as _Walker

#: The lecture's model with the defaults it had before the rules (issue 7): these tests are about
#: it; the rules have their own tests (test_rules.py).
BEFORE_RULES = MotionParams.lecture(on_ground=True, step_height=1.0)


def Walker(surface, start=None, **options):  # type: ignore[no-untyped-def]
    """A Walker with BEFORE_RULES and ``options`` on top."""
    return _Walker(surface, start, params=BEFORE_RULES, **options)


ALL_MODES = [(m, pf) for m, pf in MODES]
TIME_BASED = [(m, pf) for m, pf in MODES if not pf]


def settle(w: Walker, t0: float, seconds: float = 3.0, fps: float = 60.0) -> None:
    for t in t0 + frame_times(fps, seconds):
        w.update(float(t))


# ---------------------------------------------------------------------------------------- actions


@pytest.mark.parametrize(("mode", "per_frame"), ALL_MODES)
def test_forward_held_one_second_at_12_hz_is_12_steps(
    flat: AnalyticSurface, mode: str, per_frame: bool
) -> None:
    # Events at 0, 1/12, ..., 11/12 (release at 1.0 emits none): 12 steps of 0.5 m = 6.0 m.
    w = Walker(flat, start=(0.0, 0.0, 0.0), mode=mode, per_frame=per_frame)
    run_session(w, hold("forward", 0.0, 1.0), frame_times(60.0, 1.0))
    assert w.events_processed == 12
    np.testing.assert_allclose(w.target_position, [6.0, 0.0, 1.0], atol=1e-12)
    settle(w, 1.0, seconds=5.0)
    # the lecture's exponential code stops within 0.01 m of the target; the others arrive
    tol = 0.0101 if (mode, per_frame) == ("exponential", True) else 1e-9
    np.testing.assert_allclose(w.position, [6.0, 0.0, 1.0], atol=tol)
    assert w.status == STATUS_OK


def test_forward_follows_heading_and_back_reverses(flat: AnalyticSurface) -> None:
    w = Walker(flat, start=(1.0, 2.0, math.pi / 2), mode="none")
    inputs: list[Input] = []
    for k in range(3):  # three taps forward: +y (heading 90°)
        inputs += hold("forward", k * 0.5, k * 0.5)
    inputs += hold("back", 2.0, 2.0)
    run_session(w, inputs, [0.0, 0.5, 1.0, 2.0])
    np.testing.assert_allclose(w.position, [1.0, 2.0 + 1.0, 1.0], atol=1e-12)
    np.testing.assert_allclose(w.model_matrix[:3, 0], [0.0, 1.0, 0.0], atol=1e-12)  # body x


def test_turns_10_degrees_per_event_about_the_up_axis(flat: AnalyticSurface) -> None:
    w = Walker(flat, start=(0.0, 0.0, 0.0), mode="none")
    # left held 0.5 s: events at 0 .. 5/12 = 6 events = +60°; then one right tap: 50°.
    run_session(w, hold("left", 0.0, 0.5) + hold("right", 1.0, 1.0), [0.0, 0.25, 0.5, 1.0])
    assert math.degrees(pose.yaw_of(w.target_orientation)) == pytest.approx(50.0, abs=1e-9)
    assert math.degrees(w.heading) == pytest.approx(50.0, abs=1e-9)
    np.testing.assert_allclose(w.position, [0.0, 0.0, 1.0], atol=1e-12)  # turning does not move
    # the body z axis stays up (rotation about Z only)
    np.testing.assert_allclose(w.model_matrix[:3, 2], [0.0, 0.0, 1.0], atol=1e-12)
    # then forward goes along the new heading
    run_session(w, hold("forward", 2.0, 2.0), [2.0])
    c, s = math.cos(math.radians(50.0)), math.sin(math.radians(50.0))
    np.testing.assert_allclose(w.position, [0.5 * c, 0.5 * s, 1.0], atol=1e-12)


def test_targets_accumulate_from_the_previous_target_so_lag_never_changes_speed(
    flat: AnalyticSurface,
) -> None:
    # The lecture's exponential mode lags far behind a held key; the target must not.
    w = Walker(flat, start=(0.0, 0.0, 0.0), mode="exponential", per_frame=True)
    run_session(w, hold("forward", 0.0, 2.0), frame_times(60.0, 2.0))
    assert w.target_position[0] == pytest.approx(24 * 0.5, abs=1e-12)
    assert w.position[0] < w.target_position[0] - 0.5  # it does lag


def test_target_stands_height_over_the_ground(flat: AnalyticSurface) -> None:
    s = plane(slope_x=0.5)
    w = Walker(s, start=(0.0, 0.0, 0.0), height=1.7, mode="none")
    run_session(w, hold("forward", 0.0, 0.5), [0.0, 0.5])  # 6 steps to x = 3
    np.testing.assert_allclose(w.target_position, [3.0, 0.0, 0.5 * 3.0 + 1.7], atol=1e-12)
    assert w.height_over_ground == pytest.approx(1.7, abs=1e-12)
    assert w.ground is not None and w.ground.z == pytest.approx(1.5, abs=1e-12)


def test_default_step_height_climbs_45_degrees_but_not_a_wall() -> None:
    # 45°: 0.5 m step rises 0.5 m <= 1.0 m step height. Slope 3: rises 1.5 m > 1.0 m: refused,
    # the ground there is above z_ref (this stand-in has one layer, so nothing is found).
    w = Walker(plane(slope_x=1.0), start=(0.0, 0.0, 0.0), mode="none")
    run_session(w, hold("forward", 0.0, 1.0), [0.0, 1.0])
    assert w.status == STATUS_OK
    assert w.position[0] == pytest.approx(6.0) and w.position[2] == pytest.approx(7.0)
    steep = Walker(plane(slope_x=3.0), start=(0.0, 0.0, 0.0), mode="none")
    run_session(steep, hold("forward", 0.0, 0.0), [0.0])
    assert steep.status == STATUS_NO_GROUND
    np.testing.assert_allclose(steep.position, [0.0, 0.0, 1.0])
    # math.inf is the lecture's ray from above: any height is found
    lecture = Walker(plane(slope_x=3.0), start=(0.0, 0.0, 0.0), mode="none", step_height=math.inf)
    run_session(lecture, hold("forward", 0.0, 0.0), [0.0])
    np.testing.assert_allclose(lecture.position, [0.5, 0.0, 2.5], atol=1e-12)


# ---------------------------------------------------------------------------------------- ground


@pytest.mark.parametrize(("mode", "per_frame"), [m for m in ALL_MODES if m[0] != "none"])
def test_on_ground_keeps_height_over_a_curved_surface_and_the_straight_line_cuts_under(
    mode: str, per_frame: bool
) -> None:
    s = dome()
    inputs = hold("forward", 0.0, 1.0) + hold("left", 0.3, 0.6)
    frames = frame_times(60.0, 2.0)
    on = Walker(s, start=(-4.0, -1.0, 0.2), mode=mode, per_frame=per_frame, on_ground=True)
    off = Walker(s, start=(-4.0, -1.0, 0.2), mode=mode, per_frame=per_frame, on_ground=False)
    gaps = []
    for tf in frames:
        for t, kind, action in [x for x in inputs if x[0] <= tf]:
            getattr(on, kind)(action, t)
            getattr(off, kind)(action, t)
        inputs = [x for x in inputs if x[0] > tf]
        on.update(float(tf))
        off.update(float(tf))
        x, y, z = on.position
        assert z - s.f(np.array([x]), np.array([y]))[0] == pytest.approx(1.0, abs=DOME_SAG_M)
        assert on.height_over_ground == pytest.approx(1.0, abs=1e-9)
        xo, yo, zo = off.position
        gaps.append(zo - s.f(np.array([xo]), np.array([yo]))[0] - 1.0)
        # the x, y path is the lecture's either way
        np.testing.assert_allclose(on.position[:2], off.position[:2], atol=1e-12)
    gaps_a = np.array(gaps)
    assert np.all(gaps_a <= DOME_SAG_M)  # a chord of a convex cap never rises above it
    # and mid-motion it is clearly below: a 0.5 m chord on R = 20 m sags up to 0.5²/(8·20) m
    assert gaps_a.min() < -0.5 * 0.5**2 / (8 * 20.0)


def test_refused_at_the_edge_without_nan_and_says_why() -> None:
    s = plane(half=2.0)
    w = Walker(s, start=(1.0, 0.0, 0.0), mode="linear")
    # forward held: x 1.5, 2.0 (on the closed boundary: ground), then 2.5: no ground -> refused
    run_session(w, hold("forward", 0.0, 0.5), frame_times(60.0, 1.5))
    assert w.status == STATUS_NO_GROUND == "no ground"
    np.testing.assert_allclose(w.target_position, [2.0, 0.0, 1.0], atol=1e-12)
    np.testing.assert_allclose(w.position, [2.0, 0.0, 1.0], atol=1e-9)
    assert np.all(np.isfinite(w.model_matrix)) and np.all(np.isfinite(w.target_matrix))
    # turning around (18 events of 10° in 1.5 s) and walking back is fine again
    run_session(w, hold("left", 2.0, 3.5) + hold("forward", 4.0, 4.0), frame_times(60.0, 5.0)[120:])
    assert w.status == STATUS_OK
    np.testing.assert_allclose(w.target_position, [1.5, 0.0, 1.0], atol=1e-9)


# ---------------------------------------------------------------------------------------- time


@pytest.mark.parametrize(("mode", "per_frame"), TIME_BASED)
def test_time_based_modes_give_the_same_pose_at_any_frame_rate_and_jitter(
    mode: str, per_frame: bool
) -> None:
    s = dome(half=12.0)
    inputs = (
        hold("forward", 0.013, 1.3)
        + hold("left", 0.4, 0.91)
        + hold("back", 1.52, 1.8)
        + hold("right", 1.61, 2.07)
        + hold("forward", 2.2, 2.21)
    )
    samples = [0.02, 0.05, 0.13, 0.41, 0.77, 1.01, 1.3, 1.55, 1.9, 2.15, 2.3, 3.5]
    rng = np.random.default_rng(7)
    jitter = np.cumsum(rng.uniform(0.001, 0.05, size=200))
    runs = {}
    for name, frames in {
        "30": frame_times(30.0, 3.5),
        "60": frame_times(60.0, 3.5),
        "144": frame_times(144.0, 3.5),
        "jitter": jitter[jitter < 3.5],
    }.items():
        w = Walker(s, start=(-5.0, -0.5, 0.1), mode=mode, per_frame=per_frame)
        poses = run_session(w, inputs, np.concatenate([frames, samples]))
        runs[name] = [poses[t] for t in samples]
    ref = runs["60"]
    moving = [np.linalg.norm(ref[i + 1][0] - ref[i][0]) for i in range(len(ref) - 1)]
    assert max(moving) > 0.1  # the samples are mid-motion, not only settled
    for name, got in runs.items():
        for (p_ref, q_ref), (p, q), t in zip(ref, got, samples, strict=True):
            assert np.linalg.norm(p - p_ref) < 1e-6, (name, t)
            assert angle_between(q, q_ref) < 1e-9, (name, t)


def test_time_based_pose_is_a_function_of_time_hand_checked(flat: AnalyticSurface) -> None:
    # One forward tap at 0.1 s; linear time-based: x(t) = 0.5·(t − 0.1)·12 until 1/12 s later.
    w = Walker(flat, start=(0.0, 0.0, 0.0), mode="linear")
    run_session(w, hold("forward", 0.1, 0.1), [0.0, 0.12])
    assert w.position[0] == pytest.approx(0.5 * 0.02 * 12, abs=1e-12)
    w.mode = "exponential"  # switching keeps the pose at the switch time ...
    assert w.position[0] == pytest.approx(0.12, abs=1e-12)
    w.update(0.12 + 0.5)  # ... and continues from there: the rest decays as 0.92^(60·0.5)
    assert w.position[0] == pytest.approx(0.5 - (0.5 - 0.12) * 0.92**30, abs=1e-12)


@pytest.mark.parametrize(("mode", "per_frame"), ALL_MODES)
def test_repeated_and_backward_times(flat: AnalyticSurface, mode: str, per_frame: bool) -> None:
    w = Walker(flat, start=(0.0, 0.0, 0.0), mode=mode, per_frame=per_frame)
    run_session(w, hold("forward", 0.0, 0.3) + hold("left", 0.1, 0.2), frame_times(60.0, 0.2))
    p, q, pt = w.position, w.orientation, w.target_position
    w.update(0.1)  # backwards: ignored, nothing changes
    np.testing.assert_array_equal(w.position, p)
    np.testing.assert_array_equal(w.orientation, q)
    np.testing.assert_array_equal(w.target_position, pt)
    assert w.time == pytest.approx(0.2)
    w.update(0.2)  # the same time again
    if not per_frame:
        np.testing.assert_array_equal(w.position, p)
    assert np.all(np.isfinite(w.position)) and np.all(np.isfinite(w.orientation))


@pytest.mark.parametrize(("mode", "per_frame"), TIME_BASED)
def test_a_5_second_hitch_catches_up_exactly(mode: str, per_frame: bool) -> None:
    s = plane()
    inputs = hold("forward", 0.0, 6.0) + hold("left", 2.0, 2.5)
    smooth = Walker(s, start=(0.0, 0.0, 0.0), mode=mode, per_frame=per_frame)
    hitch = Walker(s, start=(0.0, 0.0, 0.0), mode=mode, per_frame=per_frame)
    f = frame_times(60.0, 7.0)
    a = run_session(smooth, inputs, f)
    b = run_session(hitch, inputs, np.concatenate([f[f <= 0.5], f[f >= 5.5]]))
    # events up to 5.5 s: k/12 <= 5.5 -> 67 of them, processed at their own times in one frame
    for t in f[f >= 5.5]:
        assert np.linalg.norm(a[t][0] - b[t][0]) < 1e-9
        assert angle_between(a[t][1], b[t][1]) < 1e-9
    assert hitch.events_processed == smooth.events_processed == 72 + 6


def test_frame_counted_hitch_is_one_frame(flat: AnalyticSurface) -> None:
    w = Walker(flat, start=(0.0, 0.0, 0.0), mode="linear", per_frame=True)
    w.press("forward", 0.0)
    w.update(0.0)
    w.update(1 / 60)
    x_before = w.position[0]
    assert x_before == pytest.approx(0.1)  # v = 1/5 of the first 0.5 m step
    # The hitch: this one frame advances the running split by one frame (v = 2/5), then takes
    # the events 1/12 .. 60/12 and shows their p_0 (i = 0).
    w.update(5.0)
    assert w.events_processed == 61
    assert w.target_position[0] == pytest.approx(61 * 0.5)
    assert w.position[0] == pytest.approx(0.2)
    w.update(5.0 + 1 / 60)  # the next frame: one fifth of the way
    assert w.position[0] == pytest.approx(0.2 + (61 * 0.5 - 0.2) / 5.0)


def test_never_nan_under_random_input_on_a_small_surface() -> None:
    rng = np.random.default_rng(3)
    s = dome(half=3.0)
    for mode, per_frame in ALL_MODES:
        w = Walker(s, start=(0.0, 0.0, 0.0), mode=mode, per_frame=per_frame)
        t = 0.0
        for _ in range(300):
            t += float(rng.choice([0.0, 0.004, 0.016, 0.04, -0.01, 0.7]))
            a = str(rng.choice(ACTIONS))
            getattr(w, str(rng.choice(["press", "release"])))(a, t)
            w.update(t)
            if rng.random() < 0.05:
                w.interpolating = not w.interpolating
            assert np.all(np.isfinite(w.model_matrix))
            assert np.all(np.isfinite(w.target_matrix))
            assert abs(w.position[0]) <= 3.0 and abs(w.position[1]) <= 3.0


# ---------------------------------------------------------------------------------------- switches


def test_interpolating_off_jumps_and_keeps_the_mode(flat: AnalyticSurface) -> None:
    w = Walker(flat, start=(0.0, 0.0, 0.0), mode="exponential")
    run_session(w, hold("forward", 0.0, 0.0), [0.0, 0.01])
    assert 0.0 < w.position[0] < 0.5
    w.interpolating = False
    assert w.mode == "exponential" and w.effective_mode == "none"
    assert w.position[0] == pytest.approx(0.5)
    run_session(w, hold("forward", 0.1, 0.1), [0.1])
    assert w.position[0] == pytest.approx(1.0)
    w.interpolating = True
    run_session(w, hold("forward", 0.2, 0.2), [0.2, 0.2 + 1 / 60])
    assert w.position[0] == pytest.approx(1.5 - 0.5 * 0.92, abs=1e-12)


def test_model_matrix_is_the_pose(flat: AnalyticSurface) -> None:
    w = Walker(flat, start=(3.0, -2.0, 0.7), mode="linear")
    run_session(w, hold("forward", 0.0, 0.2) + hold("right", 0.05, 0.1), [0.0, 0.07, 0.11])
    m = w.model_matrix
    np.testing.assert_allclose(m[:3, 3], w.position, atol=1e-15)
    np.testing.assert_allclose(m[:3, 0], pose.quat_rotate(w.orientation, [1, 0, 0]), atol=1e-12)
    np.testing.assert_allclose(m[:3, :3] @ m[:3, :3].T, np.eye(3), atol=1e-12)
    t = w.target_matrix
    np.testing.assert_allclose(t[:3, 3], w.target_position)


def test_actions_down_and_reset(flat: AnalyticSurface) -> None:
    w = Walker(flat, start=(1.0, 1.0, 0.0))
    w.press("forward", 0.0)
    w.press("left", 0.0)
    assert w.actions_down == frozenset({"forward", "left"})
    w.update(0.5)
    w.release("left", 0.5)
    assert w.actions_down == frozenset({"forward"})
    w.reset()
    assert w.actions_down == frozenset()
    np.testing.assert_allclose(w.position, [1.0, 1.0, 1.0])
    w.update(0.0)  # time was forgotten: an earlier time is fine after reset
    np.testing.assert_allclose(w.position, [1.0, 1.0, 1.0])


def test_default_start_comes_from_the_surface() -> None:
    s = sampled(lambda x, y: 0.0 * x + 0.0 * y, 10.0, 2)
    s = type(s).from_heightmap(
        np.zeros((3, 3)), 10.0, (-10.0, -10.0), default_start=(5, 6, math.pi)
    )
    w = Walker(s)
    np.testing.assert_allclose(w.position, [5.0, 6.0, 1.0])
    assert abs(w.heading) == pytest.approx(math.pi)


def test_bad_arguments_are_usage_errors(flat: AnalyticSurface) -> None:
    with pytest.raises(UsageError, match="start: no ground"):
        Walker(flat, start=(500.0, 0.0, 0.0))
    with pytest.raises(UsageError, match="mode"):
        Walker(flat, mode="cubic")
    with pytest.raises(UsageError, match="event_rate"):
        Walker(flat, event_rate=0.0)
    with pytest.raises(UsageError, match="height"):
        Walker(flat, height=math.nan)
    with pytest.raises(UsageError, match="step_height"):
        Walker(flat, step_height=-1.0)
    with pytest.raises(UsageError, match="start"):
        Walker(flat, start=(0.0, math.nan, 0.0))
    w = Walker(flat)
    with pytest.raises(UsageError, match="action: unknown action 'jump'"):
        w.press("jump", 0.0)
    with pytest.raises(UsageError, match="t:"):
        w.update(math.nan)
    with pytest.raises(UsageError, match="mode"):
        w.mode = "fast"


# ---------------------------------------------------------------------------------------- real Surface

#: The roof test surface: a ridge along y at x = 0, falling 0.5 m per metre to both sides (m).
ROOF_TOP_M = 5.0
ROOF_SLOPE = 0.5
ROOF_CELL_M = 0.5


def roof_surface() -> tuple[object, object]:
    """A heightmap whose triangles are exactly z = 5 − 0.5·|x| (the ridge is a grid line)."""
    from surfwalk.surface import Surface

    xs = np.arange(-10, 11) * ROOF_CELL_M  # columns: x from -5 to 5
    z = np.tile(ROOF_TOP_M - ROOF_SLOPE * np.abs(xs), (9, 1))  # 9 rows: y from 0 to 4
    s = Surface.from_heightmap(z, cell_size=ROOF_CELL_M, origin=(-5.0, 0.0))

    def roof(x: float) -> float:
        return ROOF_TOP_M - ROOF_SLOPE * abs(x)

    return s, roof


@pytest.mark.parametrize("on_ground", [True, False])
def test_crossing_a_ridge_on_a_real_surface(on_ground: bool) -> None:
    s, roof = roof_surface()
    # from x = -0.25 one step to x = +0.25: both targets 4.875 + 1 m; the ridge between is 5.0
    w = Walker(s, start=(-0.25, 2.0, 0.0), mode="linear", on_ground=on_ground)  # type: ignore[arg-type]
    run_session(w, hold("forward", 0.0, 0.0), [0.0, 1 / 24])  # halfway: x = 0, on the ridge
    x, _, z = w.position
    assert x == pytest.approx(0.0, abs=1e-12)
    if on_ground:
        assert z - roof(x) == pytest.approx(1.0, abs=1e-9)
    else:  # the lecture's straight line passes 0.125 m too low over the ridge
        assert z == pytest.approx(roof(0.25) + 1.0, abs=1e-12)
        assert w.height_over_ground == pytest.approx(1.0 - 0.125, abs=1e-9)
    w.update(1 / 12)
    assert w.position[2] - roof(0.25) == pytest.approx(1.0, abs=1e-9)


def test_walking_off_a_real_heightmap_is_refused() -> None:
    s, roof = roof_surface()
    w = Walker(s, start=(4.0, 2.0, 0.0), mode="exponential")  # type: ignore[arg-type]
    run_session(w, hold("forward", 0.0, 1.0), frame_times(60.0, 3.0))
    # steps to 4.5, 5.0 (the boundary is ground), then 5.5: refused
    assert w.status == STATUS_NO_GROUND
    assert w.target_position[0] == pytest.approx(5.0, abs=1e-12)
    assert w.target_position[2] == pytest.approx(roof(5.0) + 1.0, abs=1e-12)
    assert np.all(np.isfinite(w.model_matrix))


@pytest.mark.parametrize(("mode", "per_frame"), ALL_MODES)
def test_a_tour_of_hills_stays_on_the_ground(mode: str, per_frame: bool) -> None:
    from surfwalk.surface import ground_reference, terrain

    s = terrain("hills")
    w = Walker(s, mode=mode, per_frame=per_frame)
    inputs = hold("forward", 0.0, 8.0) + hold("left", 2.0, 3.0) + hold("right", 5.0, 5.5)
    poses = run_session(w, inputs, frame_times(60.0, 9.0))
    pts = np.array([p for p, _ in poses.values()])
    assert np.all(np.isfinite(pts))
    # the ground under sampled positions from the brute-force reference: height is exact
    sample = pts[::37]
    z, _, face = ground_reference(s.vertices, s.faces, sample[:, :2], sample[:, 2])
    assert np.all(face >= 0)
    np.testing.assert_allclose(sample[:, 2] - z, 1.0, atol=1e-9)
    assert w.target_position[0] ** 2 + w.target_position[1] ** 2 > 10.0**2  # it went somewhere


def test_step_height_walks_under_a_bridge_and_the_lecture_ray_climbs_onto_it() -> None:
    from surfwalk.surface import Surface

    # ground z = 0 on [0, 10]², a bridge deck z = 3 over 4 <= x <= 6 (two layers)
    v = np.array(
        [
            [0, 0, 0],
            [10, 0, 0],
            [10, 10, 0],
            [0, 10, 0],
            [4, 0, 3],
            [6, 0, 3],
            [6, 10, 3],
            [4, 10, 3],
        ],
        dtype=float,
    )
    f = np.array([[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7]])
    s = Surface.from_arrays(v, f)
    under = Walker(s, start=(2.0, 5.0, 0.0), mode="none")  # type: ignore[arg-type]
    run_session(under, hold("forward", 0.0, 0.5), [0.0, 0.5])  # 6 steps: x = 5, below the deck
    np.testing.assert_allclose(under.position, [5.0, 5.0, 1.0], atol=1e-12)
    assert under.ground is not None and under.ground.z == 0.0
    ray = Walker(s, start=(2.0, 5.0, 0.0), mode="none", step_height=math.inf)  # type: ignore[arg-type]
    run_session(ray, hold("forward", 0.0, 0.5), [0.0, 0.5])
    np.testing.assert_allclose(ray.position, [5.0, 5.0, 4.0], atol=1e-12)
