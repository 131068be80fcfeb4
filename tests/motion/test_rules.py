"""The character-controller rules of issue 7 §2, each as the issue states its test.

Surfaces are built here (inclines, terraces with vertical risers, stairs, a ledge) so every
expected number comes from the geometry: a step of 0.5 m along +x, 12 events per second.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from motion_support import Input, frame_times, hold, run_session, sampled

from surfwalk import pose
from surfwalk.headless import feed_events, run_drive, script_events
from surfwalk.motion import STATUSES, Crowd, MotionParams, Walker
from surfwalk.motion.script import parse_script
from surfwalk.surface import Surface, terrain

RALPH = Path(__file__).resolve().parents[2] / "data" / "ralph"
#: The ``surfwalk drive`` default tour of hills.
TOUR = "w 2s, s 1s, a 1.5s, w 3s, d 0.25s, w+a 0.5s, w 1s, w+d 0.75s, w 9s"
G = 9.81


def incline(deg: float, half: float = 60.0) -> Surface:
    """The plane z = tan(deg)·x on [-half, half]² (rising toward +x)."""
    k = math.tan(math.radians(deg))
    return sampled(lambda x, y: k * x + 0.0 * y, half, 8)


def quads(rects: list[tuple[float, float, float]], half_y: float = 20.0) -> Surface:
    """Flat strips (x0, x1, z) across y in [-half_y, half_y], with a vertical riser between
    neighbours at different heights (a riser is never ground)."""
    v: list[tuple[float, float, float]] = []
    f: list[tuple[int, int, int]] = []

    def quad(a: tuple, b: tuple, c: tuple, d: tuple) -> None:
        k = len(v)
        v.extend([a, b, c, d])
        f.extend([(k, k + 1, k + 2), (k, k + 2, k + 3)])

    for i, (x0, x1, z) in enumerate(rects):
        quad((x0, -half_y, z), (x1, -half_y, z), (x1, half_y, z), (x0, half_y, z))
        if i + 1 < len(rects) and rects[i + 1][2] != z:
            z1 = rects[i + 1][2]
            quad((x1, -half_y, z), (x1, -half_y, z1), (x1, half_y, z1), (x1, half_y, z))
    return Surface.from_arrays(np.array(v, dtype=np.float64), np.array(f))


def terrace(h: float) -> Surface:
    """z = 0 for x < 5, a vertical riser of h at x = 5, z = h beyond."""
    return quads([(-20.0, 5.0, 0.0), (5.0, 30.0, h)])


def drive(surface: Surface, script: str, start: tuple[float, float, float], **options: object):  # type: ignore[no-untyped-def]
    return run_drive(surface, parse_script(script), 60.0, start=start, **options)


# ------------------------------------------------------------------ 1. slope limit


@pytest.mark.parametrize("step", [0.25, 0.5, 1.0])
@pytest.mark.parametrize("step_height", [1.0, math.inf])
def test_slope_limit_44_walks_46_does_not(step: float, step_height: float) -> None:
    n = 48  # W held 4 s: events at k/12 s, k = 0..47
    ok = drive(incline(44.0), "w 4s", (-40.0, 0.0, 0.0), step=step, step_height=step_height)
    assert set(ok.status) == {"ok"}
    assert ok.target_position[-1, 0] == pytest.approx(-40.0 + n * step, abs=1e-9)
    steep = drive(incline(46.0), "w 4s", (-40.0, 0.0, 0.0), step=step, step_height=step_height)
    np.testing.assert_array_equal(steep.position[:, :2], np.tile([-40.0, 0.0], (len(steep), 1)))
    assert steep.status[-1] == "too steep"


# ------------------------------------------------------------------ 2. step up


def test_a_044_terrace_is_climbed_a_046_one_is_refused() -> None:
    up = drive(terrace(0.44), "w 2s", (3.0, 0.0, 0.0))
    assert up.target_position[-1, 0] == pytest.approx(3.0 + 24 * 0.5)
    assert up.target_position[-1, 2] == pytest.approx(1.44)
    high = drive(terrace(0.46), "w 2s", (3.0, 0.0, 0.0))
    assert np.all(high.target_position[:, 0] < 5.0)
    assert high.status[-1] == "step too high"
    assert np.all(np.isfinite(high.position))


def test_stairs_with_03_m_risers_are_climbed() -> None:
    stairs = [(-20.0, 0.0, 0.0)] + [(0.5 * k, 0.5 * (k + 1), 0.3 * (k + 1)) for k in range(10)]
    s = quads([*stairs, (5.0, 30.0, 3.3)])
    traj = drive(s, "w 3s", (-2.0, 0.0, 0.0))
    assert set(traj.status) == {"ok"}
    assert traj.target_position[-1, 2] == pytest.approx(3.3 + 1.0)


@pytest.mark.parametrize("step", [0.25, 0.5, 1.0])
def test_a_smooth_40_degree_slope_is_climbed_with_every_step_length(step: float) -> None:
    traj = drive(incline(40.0), "w 2s", (-40.0, 0.0, 0.0), step=step)
    assert set(traj.status) == {"ok"}
    assert traj.target_position[-1, 0] == pytest.approx(-40.0 + 24 * step, abs=1e-9)


# ------------------------------------------------------------------ 3. step down and ledges


def test_a_03_m_step_down_follows_the_ground_every_frame() -> None:
    s = quads([(-20.0, 5.0, 0.3), (5.0, 30.0, 0.0)])
    traj = drive(s, "w 2s", (3.2, 0.0, 0.0))
    assert traj.target_position[-1, 0] > 10.0  # it went down
    assert "falling" not in traj.status
    np.testing.assert_allclose(traj.height_error, 0.0, atol=1e-9)


def ledge() -> Surface:
    """A 5 m ledge: z = 5 for x < 5, z = 0 beyond (a vertical wall between)."""
    return quads([(-20.0, 5.0, 5.0), (5.0, 40.0, 0.0)])


def test_off_a_5_m_ledge_it_falls_and_lands_after_1_01_s() -> None:
    traj = drive(ledge(), "w 3s", (3.0, 0.0, 0.0))
    # steps to 3.5, 4, 4.5, 5 (the rim is ground), then 5.5 at t = 4/12 s: over the ledge
    te = 4 / 12
    falling = np.array([st == "falling" for st in traj.status])
    assert falling.any()
    first_fall = int(np.argmax(falling))
    landed = first_fall + int(np.argmax(~falling[first_fall:]))
    t_land = te + math.sqrt(2 * 5.0 / G)  # 1.0096 s after the step
    assert t_land == pytest.approx(te + 1.01, abs=1e-3)
    assert abs(traj.t[landed] - t_land) <= 1 / 60
    during = (traj.t >= te) & (traj.t < t_land)
    np.testing.assert_allclose(
        traj.position[during, 2], 6.0 - 0.5 * G * (traj.t[during] - te) ** 2, atol=1e-9
    )
    # no air control: the keys held during the fall do not move the target
    np.testing.assert_allclose(traj.target_position[during, 0], 5.5)
    assert traj.position[landed, 2] == pytest.approx(1.0)
    assert traj.target_position[-1, 0] > 10.0  # walking on after landing


def test_the_fall_is_the_same_at_any_frame_rate_and_jitter() -> None:
    samples = [0.40, 0.55, 0.71, 0.9, 1.1, 1.3]
    rng = np.random.default_rng(8)
    jitter = np.cumsum(rng.uniform(0.001, 0.04, size=200))
    runs = {}
    for name, frames in {
        "30": frame_times(30.0, 1.5),
        "60": frame_times(60.0, 1.5),
        "144": frame_times(144.0, 1.5),
        "jitter": jitter[jitter < 1.5],
    }.items():
        w = Walker(ledge(), start=(3.0, 0.0, 0.0))
        poses = run_session(w, hold("forward", 0.0, 1.0), np.concatenate([frames, samples]))
        runs[name] = np.array([poses[t][0][2] for t in samples])
    assert np.ptp(runs["60"]) > 3.0  # the samples are mid-fall
    for z in runs.values():
        np.testing.assert_allclose(z, runs["60"], atol=1e-9)


@pytest.mark.parametrize("radius", [0.0, 1.0])
def test_a_ledge_under_block_refuses_the_step(radius: float) -> None:
    traj = drive(ledge(), "w 2s", (2.0, 0.0, 0.0), ledge="block", radius=radius)
    assert traj.status[-1] == "ledge"
    assert traj.target_position[:, 0].max() == pytest.approx(5.0 - radius, abs=0.01)
    np.testing.assert_allclose(traj.height_error, 0.0, atol=1e-9)


# ------------------------------------------------------------------ 4. smoothing of vertical pops


def climb(fps_frames: np.ndarray, samples: list[float]) -> dict[float, tuple]:
    w = Walker(terrace(0.44), start=(3.2, 0.0, 0.0))
    return run_session(w, hold("forward", 0.0, 1.0), np.concatenate([fps_frames, samples]))


def test_a_044_m_step_is_shown_rising_over_time() -> None:
    w = Walker(terrace(0.44), start=(3.2, 0.0, 0.0))
    frames = frame_times(60.0, 1.5)
    poses = run_session(w, hold("forward", 0.0, 1.0), frames)
    z = np.array([poses[t][0][2] for t in frames])
    x = np.array([poses[t][0][0] for t in frames])
    assert np.all(np.diff(z) <= 0.1)  # no frame rises more than 0.1 m
    assert z[-1] == pytest.approx(1.44, abs=1e-5)  # 0.44·e^-12 left 1.2 s after the pop
    # the walker crosses x = 5 at t_c (time-based linear: steps of 0.5 m every 1/12 s from 3.2)
    t_c = (5.0 - 3.2) / 6.0
    after = frames >= t_c + 0.3
    assert np.all(x[after] > 5.0)
    assert np.all(np.abs(z[after] - 1.44) <= 0.05 * 0.44)  # within 5 % after 0.3 s
    assert np.any(np.abs(z[(frames > t_c) & (frames < t_c + 0.1)] - 1.44) > 0.1)  # smoothed


def test_the_smoothing_is_the_same_at_30_60_144_fps() -> None:
    samples = [0.31, 0.33, 0.36, 0.4, 0.45, 0.55, 0.7]
    ref = climb(frame_times(60.0, 1.0), samples)
    for fps in (30.0, 144.0):
        got = climb(frame_times(fps, 1.0), samples)
        for t in samples:
            assert abs(got[t][0][2] - ref[t][0][2]) < 1e-9, (fps, t)


def test_the_hills_tour_stays_within_1_mm_of_ground_plus_height() -> None:
    traj = run_drive(terrain("hills"), parse_script(TOUR), 60.0)
    assert traj.frames_without_ground == 0
    assert traj.max_abs_height_error <= 1e-3


# ------------------------------------------------------------------ 5. slide, 6. footprint radius


def test_walking_into_the_hills_edge_at_30_degrees_slides_along_it() -> None:
    traj = drive(terrain("hills"), "w 3s", (185.5, 0.0, math.radians(30.0)))
    assert traj.position[-1, 1] >= 8.5
    assert np.all(traj.position[:, 0] <= 190.5 - 1.0 + 1e-9)  # the default radius = height


def test_walking_straight_into_the_edge_stays_put() -> None:
    traj = drive(terrain("hills"), "w 3s", (185.5, 0.0, 0.0))
    assert np.all(np.isfinite(traj.position)) and np.all(np.isfinite(traj.orientation))
    np.testing.assert_allclose(traj.position[:, 1], 0.0, atol=1e-9)
    assert traj.position[-1, 0] <= 189.5 and traj.position[-1, 0] > 189.0
    assert traj.status[-1] == "no ground"


def test_the_footprint_keeps_the_radius_inside_the_east_edge() -> None:
    kept = drive(terrain("hills"), "w 3s", (185.0, 0.0, 0.0), radius=0.5)
    assert kept.position[:, 0].max() <= 190.0
    assert kept.position[:, 0].max() > 189.5
    bare = drive(terrain("hills"), "w 3s", (185.0, 0.0, 0.0), radius=0.0)
    assert bare.position[:, 0].max() == pytest.approx(190.5)  # the centre on the edge itself


# ------------------------------------------------------------------ 8. tilt, 9. constant speed


def test_tilt_to_a_30_degree_plane_and_upright_on_flat_ground() -> None:
    s = incline(30.0)
    w = Walker(s, start=(0.0, 0.0, 0.7), orient="surface")
    run_session(w, hold("forward", 0.0, 0.3), frame_times(60.0, 2.0))
    up = pose.quat_rotate(w.orientation, (0.0, 0.0, 1.0))
    normal = np.array([-math.sin(math.radians(30.0)), 0.0, math.cos(math.radians(30.0))])
    np.testing.assert_allclose(up, normal, atol=1e-9)
    fwd = pose.quat_rotate(w.orientation, (1.0, 0.0, 0.0))
    assert abs(np.dot(fwd, normal)) < 1e-9  # the body's x axis lies in the plane
    flat = sampled(lambda x, y: 0.0 * x + 0.0 * y, 20.0, 4)
    inputs: list[Input] = hold("forward", 0.0, 0.5) + hold("left", 0.2, 0.6)
    tilted = run_session(Walker(flat, (0, 0, 0.3), orient="surface"), inputs, frame_times(60, 1))
    upright = run_session(Walker(flat, (0, 0, 0.3), orient="upright"), inputs, frame_times(60, 1))
    for t in tilted:
        np.testing.assert_array_equal(tilted[t][1], upright[t][1])


def test_constant_speed_makes_12_events_6_m_along_a_40_degree_plane() -> None:
    s = incline(40.0)
    const = drive(s, "w 1s", (-30.0, 0.0, 0.0), constant_speed=True)
    assert const.distance_travelled == pytest.approx(6.0, abs=0.01)
    plain = drive(s, "w 1s", (-30.0, 0.0, 0.0))
    assert plain.distance_travelled == pytest.approx(6.0 / math.cos(math.radians(40.0)), abs=0.01)


# ------------------------------------------------------------------ 10. status, 11. event rounding


def test_one_status_enumeration_for_walker_and_crowd() -> None:
    s = ledge()
    starts = np.array([[3.0, 0.0, 0.0], [0.0, 0.0, math.pi], [4.5, 0.0, 0.0]])
    crowd = Crowd(s, starts, ledge="block", radius=0.0)
    walkers = [Walker(s, start=st, ledge="block", radius=0.0) for st in starts]
    for c in [crowd, *walkers]:
        c.press("forward", 0.0)
        c.update(0.5)
    assert crowd.status.dtype.kind == "i"
    assert [STATUSES[code] for code in crowd.status] == [w.status for w in walkers]
    assert "ledge" in [w.status for w in walkers]


def test_an_event_a_rounding_error_after_a_frame_is_processed_at_that_frame() -> None:
    # W held from 0, A pressed at 2 s, both held to 10 s, at exactly 60 fps, frame-counted
    # linear: A's events 2 + k/12 fall an ulp after some frame times (2 + 14/12 vs 190/60)
    def speeds(tolerance: float) -> np.ndarray:
        w = Walker(incline(0.0), start=(0.0, 0.0, 0.0), mode="linear", per_frame=True,
                   event_tolerance=tolerance)  # fmt: skip
        frames = frame_times(60.0, 10.0)
        poses = run_session(w, hold("forward", 0.0, 10.0) + hold("left", 2.0, 10.0), frames)
        xy = np.array([poses[t][0][:2] for t in frames])
        return np.linalg.norm(np.diff(xy, axis=0), axis=1) * 60.0

    v = speeds(MotionParams().event_tolerance)
    assert np.ptp(v[1:]) < 1e-9 and v[1] == pytest.approx(6.0)
    assert np.ptp(speeds(0.0)[1:]) > 1.0  # the bug, with the tolerance switched off


# ------------------------------------------------------------------ 7. walkable faces and obstacles


@pytest.fixture(scope="module")
def ralph() -> Surface:
    return Surface.load(RALPH / "ralph_world_all.ply", walkable="0:2040")


RALPH_START = (-107.575, 26.6066, 0.0)
RALPH_TOUR = (
    "w 6s, a 1s, w 5s, d 2s, w 8s, a 3s, w 6s, s 2s, d 1s, w 7s, a 2s, w 6s, d 3s, w 8s"  # 60 s
)


def test_ralph_never_stands_on_or_nears_a_rock_or_a_tree(ralph: Surface) -> None:
    p = MotionParams()
    traj = run_drive(ralph, parse_script(RALPH_TOUR), 60.0, start=RALPH_START, params=p)
    assert traj.t[-1] >= 60.0
    assert "blocked" in traj.status  # it met obstacles
    _, _, face = ralph.ground_batch(traj.position[:, :2], traj.position[:, 2] - p.height + 0.01)
    assert np.all((face >= 0) & (face < 2040))  # on the terrain, never on a rock or a tree
    r = p.footprint_radius
    for q in traj.target_position:  # every place it stood: no obstacle within its radius
        near = ralph.obstacles.nearest(q[0], q[1], q[2], r)
        assert near is None or near[0] >= r
    ground = Surface.load(RALPH / "ralph_world_ground.ply")
    alone = run_drive(ground, parse_script(RALPH_TOUR), 60.0, start=RALPH_START, params=p)
    first = traj.status.index("blocked")
    np.testing.assert_allclose(traj.position[:first], alone.position[:first], atol=1e-9)
    assert first > 60  # it walked a while before the first obstacle


def test_ralph_where_nothing_blocks_a_step_it_is_the_step_on_the_ground_alone(
    ralph: Surface,
) -> None:
    # Over the whole 60 s drive on the full scene, every step event that is not refused as
    # "blocked" is made again from the same state (the target and heading before it) by a walker
    # on ralph_world_ground.ply alone, the scene's first 2,040 faces without its rocks and trees:
    # the same target within 1e-9 m and the same status.
    p = MotionParams()
    ground = Surface.load(RALPH / "ralph_world_ground.ply")
    w = Walker(ralph, start=RALPH_START, params=p)
    events, duration = script_events(parse_script(RALPH_TOUR))
    pressed: dict[str, float] = {}
    step_s = 0.0  # how long W or S is held, all told
    for e in events:
        if e.kind == "press":
            pressed[e.action] = e.t
        elif e.action in ("forward", "back"):
            step_s += e.t - pressed.pop(e.action)
    k = 0  # the script's events handed to the walker
    compared, blocked = 0, 0
    for t in frame_times(60.0, duration):
        before, heading = w.target_position, pose.yaw_of(w.target_orientation)
        n = w.events_processed
        k = feed_events(w, events, k, float(t))
        w.update(float(t))
        steps = w.actions_down & {"forward", "back"}
        if w.events_processed == n or not steps:
            continue
        assert w.events_processed == n + 1 and len(w.actions_down) == 1  # one key at a time
        if w.status == "blocked":
            blocked += 1
            continue
        alone = Walker(ground, start=(before[0], before[1], heading), params=p)
        alone.press(next(iter(steps)), float(t))
        alone.update(float(t))
        assert alone.events_processed == 1
        assert np.abs(alone.target_position - w.target_position).max() <= 1e-9, t
        assert alone.status == w.status, t
        compared += 1
    assert blocked >= 10  # obstacles refused steps, and the drive went on
    assert compared >= 400
    assert compared + blocked == pytest.approx(step_s * p.event_rate)  # every step event


# ------------------------------------------------------------------ one model: Walker == Crowd


EVERY_RULE = MotionParams(orient="surface", constant_speed=True, radius=0.6, max_step_down=0.3)


@pytest.mark.parametrize("where", ["heightfield", "ralph"])
def test_walkers_equal_a_crowd_with_every_rule_on(where: str, ralph: Surface) -> None:
    if where == "heightfield":
        s = terrain("hills")
        starts = np.array([[0.0, 0.0, 0.0], [185.0, 3.0, 0.3], [-100.0, 50.0, 2.0],
                           [60.0, -120.0, -1.0], [-187.0, -187.0, 3.9]])  # fmt: skip
    else:
        s = ralph
        x, y, _ = RALPH_START
        starts = np.array([[x, y, 0.0], [x + 3, y - 2, 1.0], [x - 2, y + 4, 2.5],
                           [-60.0, 10.0, -0.5], [0.0, 0.0, 0.0]])  # fmt: skip
    scripts: list[list[Input]] = [
        hold("forward", 0.0, 4.0) + hold("left", 1.0, 1.6),
        hold("forward", 0.1, 3.0) + hold("right", 0.5, 2.2),
        hold("back", 0.0, 1.0) + hold("forward", 1.5, 4.0) + hold("left", 3.0, 3.3),
        hold("forward", 0.05, 0.06) + hold("forward", 0.2, 4.0),
        hold("left", 0.0, 0.5) + hold("forward", 0.6, 4.0) + hold("right", 2.0, 2.9),
    ]
    walkers = [Walker(s, start=st, params=EVERY_RULE) for st in starts]
    crowd = Crowd(s, starts, params=EVERY_RULE)
    inputs = sorted((t, k, a, i) for i, sc in enumerate(scripts) for t, k, a in sc)
    rng = np.random.default_rng(4)
    frames = np.cumsum(rng.uniform(0.005, 0.03, 300))
    j = 0
    for tf in frames[frames < 4.5]:
        while j < len(inputs) and inputs[j][0] <= tf:
            t, kind, action, i = inputs[j]
            getattr(walkers[i], kind)(action, t)
            getattr(crowd, kind)(action, t, which=[i])
            j += 1
        crowd.update(float(tf))
        for i, w in enumerate(walkers):
            w.update(float(tf))
            assert np.abs(crowd.positions[i] - w.position).max() <= 1e-12
            r = pose.quat_multiply(w.orientation, pose.quat_conjugate(crowd.orientations[i]))
            assert 2 * math.atan2(np.linalg.norm(r[1:]), abs(r[0])) <= 1e-12
            assert STATUSES[crowd.status[i]] == w.status
    moved = np.linalg.norm(crowd.positions[:, :2] - starts[:, :2], axis=1)
    assert np.count_nonzero(moved > 2.0) >= 3


# ------------------------------------------------------------------ issue 9.5 and issue 8


def test_an_update_after_a_huge_gap_does_bounded_work() -> None:
    w = Walker(incline(0.0), start=(0.0, 0.0, 0.0))
    w.press("left", 0.0)
    w.update(1e9)  # 1.2e10 events are due: at most max_events_per_update are processed
    assert 0 < w.events_processed <= MotionParams().max_events_per_update
    assert np.all(np.isfinite(w.model_matrix))
    w.update(1e9 + 1.0)  # and it goes on from there, one second's 12 events
    assert w.events_processed <= MotionParams().max_events_per_update + 13


def test_the_measured_frame_rate_split_moves_12_steps_per_second_at_144_fps() -> None:
    # At a steady 144 fps the split over the measured rate moves 12 events/s x 0.5 m = 6 m/s in
    # every frame; over the assumed 60 fps it arrives in 5 frames and waits (14.4 m/s, then 0).
    s = incline(0.0)
    frames = frame_times(144.0, 3.0)

    def frame_speeds(**options: object) -> np.ndarray:
        w = Walker(s, start=(-50.0, 0.0, 0.0), mode="linear", per_frame=True, **options)
        poses = run_session(w, hold("forward", 0.0, 3.0), frames)
        x = np.array([poses[t][0][0] for t in frames])
        return np.diff(x)[144:] * 144.0  # after the meter's 1 s window has filled

    np.testing.assert_allclose(frame_speeds(assumed_fps="measured"), 6.0, rtol=0.01)
    assert frame_speeds().max() > 14.0
