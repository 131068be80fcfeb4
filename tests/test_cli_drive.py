"""`surfwalk drive` end to end: through cli.main and as `python -m surfwalk`; every bad argument."""

from __future__ import annotations

import csv
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from surfwalk.cli import main

SRC = str(Path(__file__).resolve().parents[1] / "src")
PLANE_Z = 2.0


@pytest.fixture(scope="module")
def plane_npy(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A flat 41 x 41 heightmap at z = PLANE_Z (1 m cells by default: 40 m x 40 m)."""
    path = tmp_path_factory.mktemp("terrain") / "plane.npy"
    np.save(path, np.full((41, 41), PLANE_Z))
    return path


def _rows(path: Path) -> list[dict[str, str]]:
    with path.open(newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def test_drive_through_main_writes_csv_and_png(
    plane_npy: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "run"
    out.mkdir()
    (out / "keep.txt").write_text("mine", encoding="utf-8")
    rc = main(
        [
            "drive",
            "--terrain",
            str(plane_npy),
            "--script",
            "w 0.5s, a 0.25s",
            "--fps",
            "30",
            "--start",
            "10,5,90",
            "--out",
            str(out),
        ]
    )
    assert rc == 0
    printed = capsys.readouterr()
    assert str(out / "trajectory.csv") in printed.out
    assert str(out / "trajectory.png") in printed.out
    assert printed.err == ""  # not a terminal: no progress line
    rows = _rows(out / "trajectory.csv")
    # script 0.75 s + 1 s settle at 30 fps: ceil(1.75 * 30) + 1 frames
    assert len(rows) == math.ceil(1.75 * 30) + 1
    last = rows[-1]
    # heading 90 degrees (north): 6 forward events x 0.5 m = 3 m along +y, then 3 left turns
    assert float(last["x"]) == pytest.approx(10.0, abs=1e-9)
    assert float(last["y"]) == pytest.approx(8.0, abs=1e-9)
    assert float(last["z"]) == pytest.approx(PLANE_Z + 1.0, abs=1e-12)
    assert abs(float(last["height_error"])) < 1e-12
    with Image.open(out / "trajectory.png") as im:
        assert im.format == "PNG" and im.size[0] > 500
    assert (out / "keep.txt").read_text(encoding="utf-8") == "mine"


def test_no_plot_and_quiet(plane_npy: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]):
    out = tmp_path / "nested" / "dir"
    rc = main(
        ["drive", "--terrain", str(plane_npy), "--script", "w 100ms", "--no-plot", "--quiet",
         "--mode", "exponential", "--per-frame", "--out", str(out)]
    )  # fmt: skip
    assert rc == 0
    printed = capsys.readouterr()
    assert printed.out == "" and printed.err == ""
    assert (out / "trajectory.csv").exists() and not (out / "trajectory.png").exists()
    rows = _rows(out / "trajectory.csv")
    assert rows[0]["mode"] == "exponential" and rows[0]["per_frame"] == "1"


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = SRC + os.pathsep + env.get("PYTHONPATH", "")
    return env


def test_python_m_surfwalk_drive_subprocess(tmp_path: Path) -> None:
    out = tmp_path / "sub"
    proc = subprocess.run(
        [sys.executable, "-m", "surfwalk", "drive", "--script", "w 0.5s", "--fps", "20",
         "--out", str(out)],
        capture_output=True, text=True, env=_env(), cwd=tmp_path, timeout=300,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert "trajectory.csv" in proc.stdout and "distance travelled" in proc.stdout
    assert len(_rows(out / "trajectory.csv")) == math.ceil(1.5 * 20) + 1
    assert (out / "trajectory.png").stat().st_size > 10_000


@pytest.fixture()
def a_file(tmp_path: Path) -> Path:
    f = tmp_path / "a_file.txt"
    f.write_text("not a directory", encoding="utf-8")
    return f


BAD_ARGS = [
    (["--fps", "0"], "--fps"),
    (["--fps", "-30"], "--fps"),
    (["--fps", "abc"], "--fps"),
    (["--fps", "inf"], "--fps"),
    (["--event-rate", "0"], "--event-rate"),
    (["--step", "inf"], "--step"),
    (["--step", "nan"], "--step"),
    (["--height", "nan"], "--height"),
    (["--turn-deg", "x"], "--turn-deg"),
    (["--mode", "fast"], "--mode"),
    (["--start", "1"], "--start"),
    (["--start", "a,b"], "--start"),
    (["--start", "1,2,3,4"], "--start"),
    (["--start", "1e6,0"], "--start"),
    (["--terrain", "no-such-terrain"], "no-such-terrain"),
    (["--terrain", "/nonexistent/ground.obj"], "ground.obj"),
    (["--script", "w 1s, x 2s"], "--script"),
    (["--script", "w -1s"], "--script"),
    (["--script", "@/nonexistent/tour.txt"], "tour.txt"),
    (["--jitter", "1.5"], "--jitter"),
    (["--duration", "0"], "--duration"),
    (["--frame-every", "0"], "--frame-every"),
    (["--seed", "-1"], "--seed"),
    # motion options, made from MotionParams: parsed here, ranges checked by MotionParams
    (["--max-slope-deg", "95"], "--max-slope-deg"),
    (["--max-slope-deg", "x"], "--max-slope-deg"),
    (["--max-step-up", "-1"], "--max-step-up"),
    (["--ledge", "jump"], "--ledge"),
    (["--orient", "sideways"], "--orient"),
    (["--assumed-fps", "fast"], "--assumed-fps"),
    (["--radius", "-0.5"], "--radius"),
    (["--max-events-per-update", "1.5"], "--max-events-per-update"),
    # the lab's options
    (["--compare", "--modes", "linear,fast"], "--modes"),
    (["--sim-fps", "30,0"], "--sim-fps"),
    (["--sim-fps", "30,x"], "--sim-fps"),
    (["--mode", "all"], "--mode"),
    (["--replay", "/nonexistent/rec.jsonl"], "rec.jsonl"),
    # options a lab run would ignore
    (["--compare", "--crowd", "5"], "--crowd: does nothing with --compare"),
    (["--compare", "--frames"], "--frames: does nothing with --compare"),
    (["--sim-fps", "--fps", "30"], "--fps: does nothing with --sim-fps"),
    (["--replay", "rec.jsonl", "--script", "w 1s"], "--script: does nothing with --replay"),
    (["--replay", "rec.jsonl", "--jitter", "0.5"], "--jitter: does nothing with --replay"),
]


@pytest.mark.parametrize(("extra", "named"), BAD_ARGS)
def test_bad_argument_is_one_line_exit_2(
    extra: list[str], named: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "never"
    rc = main(["drive", "--out", str(out), *extra])
    assert rc == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("surfwalk drive: error:")
    assert named in err
    assert "Traceback" not in err
    assert not out.exists()  # validated before any work


def test_out_that_is_a_file_or_under_a_file(
    a_file: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    for out in (a_file, a_file / "sub"):
        assert main(["drive", "--script", "w 0.1s", "--out", str(out)]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "--out" in err and str(a_file) in err
    assert a_file.read_text(encoding="utf-8") == "not a directory"


def test_bad_argument_in_subprocess_has_no_traceback(tmp_path: Path) -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "surfwalk", "drive", "--step", "inf", "--out", str(tmp_path / "o")],
        capture_output=True, text=True, env=_env(), cwd=tmp_path, timeout=120,
    )  # fmt: skip
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and "--step" in proc.stderr
    assert "Traceback" not in proc.stderr and proc.stdout == ""


def test_no_arguments_drives_the_default_tour(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    from surfwalk.commands.drive import DEFAULT_SCRIPT
    from surfwalk.motion.script import parse_script

    monkeypatch.chdir(tmp_path)
    assert main(["drive"]) == 0
    out = capsys.readouterr().out
    assert "hills" in out and "distance travelled" in out and "max |height error|" in out
    rows = _rows(tmp_path / "surfwalk-drive" / "trajectory.csv")
    tour = parse_script(DEFAULT_SCRIPT).duration
    assert 15.0 <= tour <= 25.0  # "a tour of about 20 s"
    assert len(rows) == math.ceil((tour + 1.0) * 60) + 1
    assert {"forward", "back", "left", "right"} <= {k for r in rows for k in r["keys"].split("+")}
    z = [float(r["z"]) for r in rows]
    assert max(z) - z[0] > 10.0  # the hill climb
    assert max(abs(float(r["height_error"])) for r in rows) < 1e-9
    assert (tmp_path / "surfwalk-drive" / "trajectory.png").stat().st_size > 50_000


def test_script_from_file(plane_npy: Path, tmp_path: Path) -> None:
    script = tmp_path / "tour.txt"
    script.write_text("# two steps north-east\nw 150ms\n", encoding="utf-8")
    out = tmp_path / "o"
    rc = main(["drive", "--terrain", str(plane_npy), "--script", f"@{script}", "--start",
               "20,20,45", "--mode", "none", "--no-plot", "--quiet", "--out", str(out)])  # fmt: skip
    assert rc == 0
    last = _rows(out / "trajectory.csv")[-1]
    # events at 0 and 1/12 s: 2 x 0.5 m along 45 degrees
    assert float(last["x"]) == pytest.approx(20.0 + math.sqrt(0.5), abs=1e-9)
    assert float(last["y"]) == pytest.approx(20.0 + math.sqrt(0.5), abs=1e-9)


@pytest.mark.gl
def test_frames_option_renders_pngs_and_a_gif(
    plane_npy: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "frames_run"
    rc = main(["drive", "--terrain", str(plane_npy), "--script", "w 0.5s", "--fps", "20",
               "--start", "10,10,0", "--no-plot", "--frames", "--frame-size", "96x64",
               "--frame-every", "10", "--out", str(out)])  # fmt: skip
    assert rc == 0
    assert "frames in" in capsys.readouterr().out
    pngs = sorted((out / "frames").glob("*.png"))
    assert len(pngs) >= 2 and list((out / "frames").glob("*.gif"))
    with Image.open(pngs[0]) as im:
        assert im.size == (96, 64)


def test_bad_frame_size(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    assert main(["drive", "--frames", "--frame-size", "big", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--frame-size" in err
    assert not (tmp_path / "o").exists()
