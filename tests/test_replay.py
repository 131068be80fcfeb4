"""`surfwalk drive --replay`: a record file's key events at their times, checked input."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest

import surfwalk as sw
from surfwalk.cli import main
from surfwalk.errors import UsageError
from surfwalk.headless.replay import (
    RESET_COMMAND,
    load_recording,
    max_replay_error,
    recorded_params,
    replay,
)
from surfwalk.viewer.record import Recorder, session_fields

FPS = 50.0


def _record(
    path: Path,
    params: sw.MotionParams,
    presses: list[tuple[float, str, str]],
    sim_fps: float | None = None,
) -> None:
    """A record file as the viewer writes it: frames 1/FPS s apart, the key events of each frame
    handed to the walker with their own times, then its update at the frame time (or, with
    ``sim_fps``, at the simulated frame times due by then, listed as ``updates``); the first line
    with the session."""
    surface = sw.terrain("hills")
    walker = sw.Walker(surface, params=params)
    pending = sorted(presses)
    sim_next = 0.1
    with Recorder(path) as rec:
        for i in range(60):
            t = 0.1 + i / FPS
            events = [e for e in pending if e[0] <= t]
            pending = [e for e in pending if e[0] > t]
            for te, kind, command in events:
                if command == RESET_COMMAND:
                    walker.reset()
                else:
                    (walker.press if kind == "press" else walker.release)(command, te)
            updates = [t]
            if sim_fps is not None:
                updates = []
                while sim_next <= t:
                    updates.append(sim_next)
                    sim_next += 1.0 / sim_fps
            for tu in updates:
                walker.update(tu)
            rec.write(
                {
                    "frame": i, "t": t, "position": walker.position, "mode": walker.mode,
                    "per_frame": walker.per_frame, "interpolating": walker.interpolating,
                    "events": [{"t": te, "command": c, "kind": k, "key": "x"}
                               for te, k, c in events],
                    **({"updates": updates} if sim_fps is not None else {}),
                    **(session_fields("hills", walker.params) if i == 0 else {}),
                }
            )  # fmt: skip


KEYS = [(0.12, "press", "forward"), (0.5, "press", "left"), (0.7, "release", "left"),
        (0.83, "release", "forward"), (0.9, "press", RESET_COMMAND), (0.95, "press", "back"),
        (1.2, "release", "back")]  # fmt: skip


def test_replay_reproduces_the_recording_and_its_params(tmp_path: Path) -> None:
    params = sw.MotionParams(step=0.7, mode="exponential", step_height=math.inf)
    _record(tmp_path / "r.jsonl", params, KEYS)
    recording = load_recording(tmp_path / "r.jsonl")
    assert recording.terrain == "hills"
    assert recorded_params(recording) == params  # inf survives the JSON (as "inf")
    traj = replay(sw.terrain("hills"), recording, recorded_params(recording))
    assert max_replay_error(traj, recording) <= 1e-9
    assert np.ptp(traj.position[:, 0]) > 1.0


@pytest.mark.parametrize("sim_fps", [20.0, 144.0])
def test_replay_of_a_simulated_frame_rate_updates_at_the_recorded_times(
    tmp_path: Path, sim_fps: float
) -> None:
    # frames at 50 fps, the walker stepped at 20 fps (some frames without an update) or 144 fps
    # (two or three per frame), frame-counted: the number of updates decides the path
    params = sw.MotionParams(mode="exponential", per_frame=True)
    _record(tmp_path / "r.jsonl", params, KEYS, sim_fps=sim_fps)
    recording = load_recording(tmp_path / "r.jsonl")
    counts = {len(f["updates"]) for f in recording.frames}
    assert counts == {0, 1} if sim_fps < FPS else {2, 3} <= counts
    traj = replay(sw.terrain("hills"), recording, recorded_params(recording))
    assert max_replay_error(traj, recording) <= 1e-9
    np.testing.assert_array_equal(traj.t, recording.times)  # one row per recorded frame
    # the updates matter: once per frame at its time is another path
    plain = dataclasses.replace(
        recording, frames=[{k: v for k, v in f.items() if k != "updates"} for f in recording.frames]
    )
    assert (
        max_replay_error(replay(sw.terrain("hills"), plain, recorded_params(plain)), recording)
        > 0.01
    )


def test_recorded_null_for_infinity_is_read_as_infinity(tmp_path: Path) -> None:
    _record(tmp_path / "r.jsonl", sw.MotionParams.lecture(), KEYS[:2])
    lines = (tmp_path / "r.jsonl").read_text(encoding="utf-8").splitlines()
    first = json.loads(lines[0])
    first["params"] = {k: (None if v == "inf" else v) for k, v in first["params"].items()}
    lines[0] = json.dumps(first)
    (tmp_path / "n.jsonl").write_text("\n".join(lines) + "\n", encoding="utf-8")
    assert recorded_params(load_recording(tmp_path / "n.jsonl")) == sw.MotionParams.lecture()


def test_reset_event_is_the_viewers_reset() -> None:
    from surfwalk.viewer.input import RESET

    assert RESET_COMMAND == RESET


def test_cli_replay_writes_the_recorded_positions(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    _record(tmp_path / "r.jsonl", sw.MotionParams(), KEYS)
    rc = main(["drive", "--replay", str(tmp_path / "r.jsonl"), "--out", str(tmp_path / "o"),
               "--no-plot"])  # fmt: skip
    assert rc == 0
    assert "largest distance from the recorded positions 0 m" in capsys.readouterr().out
    lines = (tmp_path / "o" / "trajectory.csv").read_text(encoding="utf-8").splitlines()
    assert len(lines) == 1 + 60


@pytest.mark.parametrize(
    ("text", "named"),
    [
        ("", "no frames recorded"),
        ("{not json\n", "line 1: not JSON"),
        ('{"t": 0.1}\n', "line 1: no events"),
        (
            '{"t": 0.2, "events": [], "mode": "linear", "per_frame": false, '
            '"interpolating": true, "position": [0, 0, 1]}\n'
            '{"t": 0.1, "events": [], "mode": "linear", "per_frame": false, '
            '"interpolating": true, "position": [0, 0, 1]}\n',
            "line 2: frame time t 0.1 does not increase",
        ),
    ],
)
def test_bad_recording_is_one_line_exit_2(
    text: str, named: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    rec = tmp_path / "bad.jsonl"
    rec.write_text(text, encoding="utf-8")
    with pytest.raises(UsageError, match=named):
        load_recording(rec)
    assert main(["drive", "--replay", str(rec), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "bad.jsonl" in err and named in err
    assert not (tmp_path / "o").exists()


def test_replay_with_start_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    _record(tmp_path / "r.jsonl", sw.MotionParams(), KEYS[:2])
    assert main(["drive", "--replay", str(tmp_path / "r.jsonl"), "--start", "0,0",
                 "--out", str(tmp_path / "o")]) == 2  # fmt: skip
    assert "--start" in capsys.readouterr().err


def test_recorded_json_is_strict(tmp_path: Path) -> None:
    _record(tmp_path / "r.jsonl", sw.MotionParams.lecture(), KEYS[:2])
    first = (tmp_path / "r.jsonl").read_text(encoding="utf-8").splitlines()[0]
    data = json.loads(first)  # valid JSON: no Infinity literals
    assert data["params"]["step_height"] == "inf" and data["params"]["max_step_up"] == "inf"


def test_replay_in_every_mode(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    _record(tmp_path / "r.jsonl", sw.MotionParams(), KEYS)
    out = tmp_path / "modes"
    rc = main(["drive", "--replay", str(tmp_path / "r.jsonl"), "--compare",
               "--modes", "exponential-per-frame,none", "--out", str(out)])  # fmt: skip
    assert rc == 0
    assert "replayed in 2 modes" in capsys.readouterr().out
    names = {"trajectory-exponential-per-frame.csv", "trajectory-none.csv", "compare.png"}
    assert {p.name for p in out.iterdir()} == names
    recording = load_recording(tmp_path / "r.jsonl")
    for name, mode, per_frame in (("exponential-per-frame", "exponential", True),
                                  ("none", "none", False)):  # fmt: skip
        lines = (out / f"trajectory-{name}.csv").read_text(encoding="utf-8").splitlines()[1:]
        xyz = np.array([[float(v) for v in line.split(",")[1:4]] for line in lines])
        p = recorded_params(recording).replace(mode=mode, per_frame=per_frame)
        expected = replay(sw.terrain("hills"), recording, p, keep_mode=True)
        np.testing.assert_array_equal(xyz, expected.position)
        # the recorded keys, another path: the modes differ from the recorded linear drive
        assert max_replay_error(expected, recording) > 0.05
