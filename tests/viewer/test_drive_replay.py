"""`surfwalk view --record` in a real window on Xvfb, then `surfwalk drive --replay`: the replayed
trajectory is the recorded one, frame by frame (real key presses, a mode switch, the 1 key)."""

from __future__ import annotations

import csv
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
from test_window import env_for
from xvfb import Xdo, die_with_parent, read_records, viewer_command, wait_for, xvfb

#: Recorded and replayed positions agree within this (m): the issue's bound.
REPLAY_TOL_M = 1e-9
WAIT_S = 20.0


def _rows(path: Path) -> list[dict[str, str]]:
    with path.open(newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def _drive(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "surfwalk", "drive", *args],
        capture_output=True, text=True, env=env_for(None), cwd=cwd, timeout=120,
    )  # fmt: skip


def test_recorded_window_session_replays_exactly(tmp_path: Path) -> None:
    record = tmp_path / "rec.jsonl"
    args = ["--record", str(record), "--size", "320x240", "--fps-cap", "60", "--no-vsync"]
    with xvfb() as display:
        proc = subprocess.Popen(
            viewer_command(args), env=env_for(display), stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE, preexec_fn=die_with_parent,
        )  # fmt: skip
        try:
            xdo = Xdo(display)
            xdo.focus(xdo.find_window("surfwalk"))
            wait_for(lambda: len(read_records(record)) >= 3, WAIT_S, "the first frames")
            xdo.key_down("w")  # forward, in the default linear time-based mode
            time.sleep(0.4)
            xdo.key_down("a")  # a left curve
            time.sleep(0.3)
            xdo.tap("m")  # the next mode in the M cycle: exponential, frame-counted
            time.sleep(0.4)
            xdo.key_up("a")
            xdo.tap("1")  # interpolation off (jumps), then on again
            time.sleep(0.3)
            xdo.tap("1")
            time.sleep(0.3)
            xdo.key_up("w")
            time.sleep(0.8)  # let it settle
            xdo.tap("Escape")
            proc.wait(timeout=WAIT_S)
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.wait(timeout=10)
    assert proc.returncode == 0
    recs = read_records(record)
    commands = {e["command"] for r in recs for e in r["events"]}
    assert {"forward", "left", "cycle_mode", "toggle_interpolation"} <= commands
    assert len({(r["mode"], r["per_frame"]) for r in recs}) == 2  # the M key took effect
    assert recs[0]["terrain"] == "hills" and recs[0]["params"]["step"] == 0.5

    out = tmp_path / "replayed"
    done = _drive("--replay", str(record), "--out", str(out), "--no-plot", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    rows = _rows(out / "trajectory.csv")
    assert len(rows) == len(recs)
    t = np.array([float(r["t"]) for r in rows])
    np.testing.assert_array_equal(t, [r["t"] for r in recs])  # at the recorded frame times
    replayed = np.array([[float(r["x"]), float(r["y"]), float(r["z"])] for r in rows])
    recorded = np.array([r["position"] for r in recs])
    assert np.max(np.linalg.norm(replayed - recorded, axis=1)) <= REPLAY_TOL_M
    assert np.ptp(recorded[:, 0]) > 1.0  # it did walk
    assert [r["mode"] for r in rows] == [r["mode"] for r in recs]

    # the same keys replayed in another mode: the same frames, another path
    other = tmp_path / "none"
    done = _drive("--replay", str(record), "--mode", "none", "--out", str(other), "--no-plot",
                  "--quiet", cwd=tmp_path)  # fmt: skip
    assert done.returncode == 0, done.stderr
    rows = _rows(other / "trajectory.csv")
    assert {r["mode"] for r in rows} == {"none"}
    moved = np.array([[float(r["x"]), float(r["y"])] for r in rows])
    assert np.max(np.linalg.norm(moved - recorded[:, :2], axis=1)) > 0.05
