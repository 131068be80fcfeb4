"""The headless runner: frame times, exact distances on a plane, height over ground, CSV, PNG."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import surfwalk as sw
from surfwalk.errors import UsageError
from surfwalk.headless import CSV_COLUMNS, SETTLE_S, frame_times, run_drive
from surfwalk.headless.plot import FIGURE_DPI, FIGURE_SIZE_IN, write_plot
from surfwalk.motion.script import parse_script
from surfwalk.pose import yaw_of
from surfwalk.surface.surface import Surface

PLANE_Z = 3.0


@pytest.fixture(scope="module")
def plane() -> Surface:
    """A flat 100 m x 100 m plane at z = PLANE_Z, 1 m cells."""
    return Surface.from_heightmap(np.full((101, 101), PLANE_Z), cell_size=1.0, name="plane")


@pytest.fixture(scope="module")
def bumps() -> Surface:
    """Rolling bumps, 120 m x 80 m: z = 4 sin(x/9) cos(y/7), 1 m cells."""
    yy, xx = np.mgrid[0:81, 0:121].astype(float)
    north_y = 80.0 - yy  # row 0 is the north edge
    z = 4.0 * np.sin(xx / 9.0) * np.cos(north_y / 7.0)
    return Surface.from_heightmap(z, cell_size=1.0, name="bumps")


def test_frame_times_definition() -> None:
    # ceil(duration * fps) + 1 frames at i / fps: the first at 0, the last at or after the end.
    t = frame_times(1.0, 60.0)
    assert len(t) == 61 and t[0] == 0.0 and t[-1] == 1.0
    np.testing.assert_array_equal(t, np.arange(61) / 60.0)
    assert len(frame_times(0.5, 30.0)) == 16
    short = frame_times(0.01, 60.0)  # 0.6 of a frame: one frame after the start
    np.testing.assert_array_equal(short, [0.0, 1.0 / 60.0])
    assert len(frame_times(0.0, 60.0)) == 1


def test_jittered_frame_times_stay_ordered_and_near_the_grid() -> None:
    jitter = 0.8
    t = frame_times(2.0, 60.0, jitter=jitter, seed=7)
    grid = np.arange(121) / 60.0
    assert t[0] == 0.0 and t[-1] == 2.0
    assert np.all(np.diff(t) > 0.0)
    assert np.max(np.abs(t - grid)) <= jitter / 2.0 / 60.0 + 1e-15
    assert np.max(np.abs(t - grid)) > 0.1 / 60.0  # it did move frames
    np.testing.assert_array_equal(t, frame_times(2.0, 60.0, jitter=jitter, seed=7))
    for bad in (-0.1, 1.0, math.nan):
        with pytest.raises(UsageError):
            frame_times(1.0, 60.0, jitter=bad)
    with pytest.raises(UsageError):
        frame_times(1.0, 0.0)


@pytest.mark.parametrize("heading_deg", [0.0, 90.0, -135.0])
def test_straight_drive_on_plane_moves_step_times_events(
    plane: Surface, heading_deg: float
) -> None:
    # "w 1s" at 12 events/s: events at 0, 1/12, ..., 11/12 -> 12 steps of 0.5 m = 6 m.
    h = math.radians(heading_deg)
    traj = run_drive(
        plane,
        parse_script("w 1s"),
        60.0,
        start=(50.0, 50.0, h),
        step=0.5,
        event_rate=12.0,
        mode="none",
    )
    expected = np.array([50.0 + 6.0 * math.cos(h), 50.0 + 6.0 * math.sin(h), PLANE_Z + 1.0])
    np.testing.assert_allclose(traj.position[-1], expected, atol=1e-12)
    assert traj.distance_travelled == pytest.approx(6.0, abs=1e-12)
    # 12 distinct targets after the start, one per key event (the first, at t = 0, is applied
    # before the first frame is recorded)
    targets = np.vstack((traj.start_position, traj.target_position))
    assert np.count_nonzero(np.any(np.diff(targets, axis=0) != 0.0, axis=1)) == 12


def test_turning_in_place_turns_by_events_times_turn(plane: Surface) -> None:
    # "a 0.5s" at 12 events/s: 6 events of 10 degrees = 60 degrees left; then "d 250ms": 3 right.
    traj = run_drive(
        plane, parse_script("a 0.5s, d 250ms"), 60.0, start=(50.0, 50.0, 0.0), mode="none"
    )
    assert math.degrees(yaw_of(traj.orientation[-1])) == pytest.approx(30.0, abs=1e-9)
    np.testing.assert_allclose(traj.position[-1], [50.0, 50.0, PLANE_Z + 1.0], atol=1e-12)
    # the last frame before 0.5 s (at 0.5 s the first right-turn event has already happened)
    left = np.searchsorted(traj.t, 0.5) - 1
    assert math.degrees(yaw_of(traj.orientation[left])) == pytest.approx(60.0, abs=1e-9)


@pytest.mark.parametrize("mode", ["linear", "exponential"])
def test_on_ground_keeps_height_over_ground(bumps: Surface, mode: str) -> None:
    script = parse_script("w 3s, a 1s, w 2s")
    traj = run_drive(bumps, script, 60.0, start=(20.0, 40.0, 0.0), mode=mode, height=1.5)
    assert traj.max_abs_height_error < 1e-9
    # The lecture's straight line between targets cuts through the bumps: off the ground.
    loose = run_drive(
        bumps, script, 60.0, start=(20.0, 40.0, 0.0), mode=mode, height=1.5, on_ground=False
    )
    assert loose.max_abs_height_error > 1e-3
    # Both follow the same x, y path.
    np.testing.assert_allclose(loose.position[:, :2], traj.position[:, :2], atol=1e-9)


def test_time_based_pose_independent_of_frame_rate_and_jitter(bumps: Surface) -> None:
    script = parse_script("w 1.3s, a 0.4s, w+d 0.7s")
    kw = dict(start=(20.0, 40.0, 0.3), mode="exponential", duration=2.5)
    ref = run_drive(bumps, script, 60.0, **kw)
    # 1/6 s is a frame time at 30, 60 and 144 fps
    common = np.arange(16) / 6.0
    for fps in (30.0, 144.0):
        other = run_drive(bumps, script, fps, **kw)
        i_ref = np.searchsorted(ref.t, common - 1e-12)
        i_other = np.searchsorted(other.t, common - 1e-12)
        np.testing.assert_allclose(other.position[i_other], ref.position[i_ref], atol=1e-9)
    jittered = run_drive(bumps, script, 60.0, jitter=0.9, seed=3, **kw)
    assert jittered.t[-1] == ref.t[-1]
    np.testing.assert_allclose(jittered.position[-1], ref.position[-1], atol=1e-9)
    np.testing.assert_allclose(jittered.orientation[-1], ref.orientation[-1], atol=1e-9)


def test_csv_columns_rows_and_values(plane: Surface, tmp_path: Path) -> None:
    script = parse_script("w 0.5s, d 0.25s")
    fps = 30.0
    traj = run_drive(plane, script, fps, start=(10.0, 20.0, 0.0), height=2.0)
    path = traj.write_csv(tmp_path / "trajectory.csv")
    with path.open(newline="", encoding="utf-8") as f:
        rows = list(csv.reader(f))
    assert tuple(rows[0]) == CSV_COLUMNS
    body = rows[1:]
    # duration = script (0.75 s) + settle; rows = ceil(duration * fps) + 1
    assert len(body) == math.ceil((0.75 + SETTLE_S) * fps) + 1
    col = {name: i for i, name in enumerate(CSV_COLUMNS)}
    for i, r in enumerate(body):
        t = float(r[col["t"]])
        assert t == i / fps
        z, gz, err = (float(r[col[k]]) for k in ("z", "ground_z", "height_error"))
        assert gz == PLANE_Z
        assert err == z - gz - 2.0
        q = np.array([float(r[col[k]]) for k in ("qw", "qx", "qy", "qz")])
        assert np.linalg.norm(q) == pytest.approx(1.0, abs=1e-12)
        assert r[col["mode"]] == "linear" and r[col["per_frame"]] == "0"
    assert body[0][col["keys"]] == "forward"
    assert body[-1][col["keys"]] == ""
    # floats round-trip exactly
    assert float(body[-1][col["x"]]) == traj.position[-1, 0]


def test_png_is_a_real_picture(bumps: Surface, tmp_path: Path) -> None:
    traj = run_drive(bumps, parse_script("w 2s, a 0.5s, w 1s"), 30.0, start=(20.0, 40.0, 0.0))
    out = write_plot(traj, bumps, tmp_path / "trajectory.png", title_terrain="bumps")
    with Image.open(out) as im:
        assert im.format == "PNG"
        w_in, h_in = FIGURE_SIZE_IN
        assert im.size == (round(w_in * FIGURE_DPI), round(h_in * FIGURE_DPI))
        rgb = np.asarray(im.convert("RGB"))
    colours = np.unique(rgb.reshape(-1, 3), axis=0)
    assert len(colours) > 500  # shaded relief, not a flat fill
    # The path colour (crimson, 220/20/60) is drawn.
    crimson = np.all(np.abs(rgb.astype(int) - [220, 20, 60]) < 30, axis=2)
    assert crimson.sum() > 200


def test_plot_of_mesh_without_grid(tmp_path: Path) -> None:
    # A plain mesh (no heightfield): two triangles over [0, 40] x [0, 40], tilted plane z = x / 10.
    v = np.array([[0, 0, 0], [40, 0, 4], [40, 40, 4], [0, 40, 0]], dtype=float)
    f = np.array([[0, 1, 2], [0, 2, 3]])
    mesh = Surface.from_arrays(v, f, name="tilted")
    traj = run_drive(mesh, parse_script("w 1s"), 30.0, start=(5.0, 20.0, 0.0))
    assert traj.position[-1, 0] == pytest.approx(11.0)
    assert traj.max_abs_height_error < 1e-9
    out = write_plot(traj, mesh, tmp_path / "mesh.png")
    with Image.open(out) as im:
        assert im.size[0] > 0


def test_bad_arguments(plane: Surface) -> None:
    s = parse_script("w 1s")
    for kw in ({"fps": 0.0}, {"fps": -60.0}, {"fps": math.inf}):
        with pytest.raises(UsageError, match="fps"):
            run_drive(plane, s, **kw)
    with pytest.raises(UsageError, match="step"):
        run_drive(plane, s, step=math.nan)  # MotionParams checks the motion options
    with pytest.raises(UsageError, match="event_rate"):
        run_drive(plane, s, event_rate=-1.0)


def test_driving_off_the_edge_stops_on_the_boundary(plane: Surface, tmp_path: Path) -> None:
    # From x = 98 east: steps to 98.5, 99, 99.5, 100 (the boundary is ground); 100.5 is refused
    # (footprint radius 0: the centre may reach the boundary).
    traj = run_drive(
        plane, parse_script("w 1s"), 60.0, start=(98.0, 50.0, 0.0), mode="none", radius=0.0
    )
    np.testing.assert_allclose(traj.position[-1], [100.0, 50.0, PLANE_Z + 1.0], atol=1e-12)
    assert np.all(np.isfinite(traj.position)) and np.all(np.isfinite(traj.ground_z))
    assert traj.status[0] == "ok" and traj.status[-1] != "ok"
    with traj.write_csv(tmp_path / "t.csv").open(newline="", encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    assert rows[-1]["status"] == traj.status[-1]
    # the status column holds the names of the one enumeration shared with Crowd
    assert {r["status"] for r in rows} <= set(sw.STATUSES) and rows[-1]["status"] == "no ground"


def test_lecture_frame_counted_form_drifts_when_fps_differs_from_assumed(plane: Surface) -> None:
    s = parse_script("w 1s")
    kw = dict(start=(50.0, 50.0, 0.0), mode="linear")
    timed = run_drive(plane, s, 60.0, **kw)
    counted = run_drive(plane, s, 60.0, per_frame=True, assumed_fps=60.0, **kw)
    # At the assumed 60 fps the lecture's v = i * 12/60 is the time-based v = (t - t_e) * 12.
    np.testing.assert_allclose(counted.position, timed.position, atol=1e-12)
    # At 30 fps the lecture's split still takes 5 frames per event: after the first frame
    # (1/30 s) it has gone v = 1 * 12/60 = 0.2 of the 0.5 m step, the time-based form
    # v = (1/30) * 12 = 0.4.
    slow = run_drive(plane, s, 30.0, per_frame=True, assumed_fps=60.0, **kw)
    slow_timed = run_drive(plane, s, 30.0, **kw)
    assert slow.position[1, 0] == pytest.approx(50.0 + 0.2 * 0.5, abs=1e-12)
    assert slow_timed.position[1, 0] == pytest.approx(50.0 + 0.4 * 0.5, abs=1e-12)
