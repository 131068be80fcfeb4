"""The crowd drive gives each walker the pose a single-walker drive gives it, and writes an npz."""

import math

import numpy as np
import pytest

import surfwalk as sw
from surfwalk.cli import main
from surfwalk.headless import run_crowd_drive, run_drive
from surfwalk.motion.script import parse_script
from surfwalk.surface import terrain

SCRIPT = parse_script("w 1s, a 0.5s, w+d 1s, s 0.3s")


@pytest.mark.parametrize(("mode", "per_frame"), [("linear", False), ("exponential", True)])
def test_each_crowd_walker_matches_its_own_drive(mode, per_frame):
    hills = terrain("hills")
    starts = np.array([[0.0, 0.0, 0.0], [30.0, -20.0, 1.0], [-50.0, 60.0, -2.5]])
    crowd = run_crowd_drive(hills, SCRIPT, starts, 60.0, every=7, mode=mode, per_frame=per_frame)
    assert crowd.position.shape == (crowd.t.shape[0], 3, 3)
    assert crowd.t[-1] == pytest.approx(SCRIPT.duration + 1.0)
    for i, (x, y, h) in enumerate(starts):
        single = run_drive(hills, SCRIPT, 60.0, start=(x, y, h), mode=mode, per_frame=per_frame)
        rows = np.searchsorted(single.t, crowd.t)
        np.testing.assert_allclose(crowd.position[:, i], single.position[rows], atol=1e-4)
        yaw = 2 * np.arctan2(single.orientation[rows, 3], single.orientation[rows, 0])
        dyaw = np.angle(np.exp(1j * (crowd.heading[:, i] - yaw)))
        assert np.abs(dyaw).max() < 1e-5


def test_cli_writes_crowd_npz(tmp_path, capsys):
    out = tmp_path / "c"
    code = main(
        [
            "drive",
            "--crowd",
            "50",
            "--crowd-every",
            "10",
            "--script",
            "w 1s",
            "--no-plot",
            "--out",
            str(out),
        ]
    )
    assert code == 0
    assert "crowd of 50" in capsys.readouterr().out
    with np.load(out / "crowd.npz", allow_pickle=False) as d:
        assert d["position"].shape == (d["t"].shape[0], 50, 3)
        assert d["position"].dtype == np.float32
        # 12 steps of 0.5 m forward each (events at 0, 1/12, ..., 11/12 s; row 0 at t = 0 still
        # shows the start, v = 0), whatever the start and heading, unless the edge refused a step
        moved = np.linalg.norm(d["position"][-1, :, :2] - d["position"][0, :, :2], axis=1)
        # status: a code into surfwalk.STATUSES per kept frame and walker, the names beside it
        assert d["status"].shape == d["position"].shape[:2] and d["status"].dtype == np.int8
        assert tuple(d["statuses"]) == sw.STATUSES
        free = d["statuses"][d["status"][-1]] == "ok"
        assert free.sum() >= 40
        np.testing.assert_allclose(moved[free], 6.0, atol=1e-3)
        assert np.all(moved[~free] < 6.0)
        assert int(d["info_n"]) == 50
        assert math.isclose(float(d["t"][-1]), 2.0)


def test_cli_bad_crowd_is_one_line(tmp_path, capsys):
    assert main(["drive", "--crowd", "-3", "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err
    assert "--crowd" in err and len(err.strip().splitlines()) == 1
