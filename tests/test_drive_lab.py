"""`surfwalk drive --compare` and `--sim-fps`: one walker per mode, and the frame-rate study."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from surfwalk.cli import main
from surfwalk.headless import CSV_COLUMNS, run_drive
from surfwalk.headless.compare_plot import windowed_mean
from surfwalk.headless.study import STUDY_COLUMNS, run_study
from surfwalk.motion.modes import mode_labels, parse_modes
from surfwalk.motion.script import parse_script
from surfwalk.surface.surface import Surface

PLANE_Z = 2.0
START = "20,20,0"
#: Forward 1 s: key events at 0, 1/12, ..., 11/12 s, 12 steps of 0.5 m = 6 m along +x.
SCRIPT = "w 1s"


@pytest.fixture(scope="module")
def plane_npy(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("terrain") / "plane.npy"
    np.save(path, np.full((41, 41), PLANE_Z))
    return path


@pytest.fixture(scope="module")
def plane() -> Surface:
    return Surface.from_heightmap(np.full((41, 41), PLANE_Z), cell_size=1.0, name="plane")


def _rows(path: Path) -> list[dict[str, str]]:
    with path.open(newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def test_compare_writes_one_csv_per_mode_and_a_plot(
    plane_npy: Path, plane: Surface, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "cmp"
    rc = main(["drive", "--compare", "--modes", "linear-per-frame,exponential,none",
               "--terrain", str(plane_npy), "--script", "w 1s, a 0.5s, w 0.5s", "--start", START,
               "--fps", "30", "--out", str(out)])  # fmt: skip
    assert rc == 0
    printed = capsys.readouterr().out
    names = {"trajectory-linear-per-frame.csv", "trajectory-exponential.csv", "trajectory-none.csv"}
    assert {p.name for p in out.iterdir()} == names | {"compare.png"}
    for name in names:
        assert str(out / name) in printed
    script = parse_script("w 1s, a 0.5s, w 0.5s")
    for (mode, per_frame), label in zip(
        [("linear", True), ("exponential", False), ("none", False)],
        ["linear-per-frame", "exponential", "none"],
        strict=True,
    ):
        path = out / f"trajectory-{label}.csv"
        with path.open(newline="", encoding="utf-8") as f:
            assert tuple(next(csv.reader(f))) == CSV_COLUMNS  # the columns of trajectory.csv
        rows = _rows(path)
        assert {r["mode"] for r in rows} == {mode}
        assert {r["per_frame"] for r in rows} == {str(int(per_frame))}
        # each CSV is the single drive of its mode, frame by frame
        single = run_drive(plane, script, 30.0, start=(20.0, 20.0, 0.0), mode=mode,
                           per_frame=per_frame)  # fmt: skip
        xyz = np.array([[float(r["x"]), float(r["y"]), float(r["z"])] for r in rows])
        np.testing.assert_array_equal(xyz, single.position)
    # the modes differ where the lecture says they do: none never lags, the others do
    lag_none = [np.hypot(float(r["target_x"]) - float(r["x"]), float(r["target_y"]) - float(r["y"]))
                for r in _rows(out / "trajectory-none.csv")]  # fmt: skip
    assert max(lag_none) == 0.0
    with Image.open(out / "compare.png") as im:
        assert im.size == (1600, 900)
        pixels = np.asarray(im.convert("RGB"), dtype=np.int16)
    assert pixels.std() > 20.0  # a drawn figure, not a blank page


def test_compare_defaults_to_every_mode(plane_npy: Path, tmp_path: Path) -> None:
    out = tmp_path / "all"
    rc = main(["drive", "--compare", "--no-plot", "--quiet", "--terrain", str(plane_npy),
               "--script", "w 0.2s", "--start", START, "--out", str(out)])  # fmt: skip
    assert rc == 0
    assert sorted(p.name for p in out.iterdir()) == sorted(
        f"trajectory-{label}.csv" for label in mode_labels()
    )
    assert len(mode_labels()) == 5


def test_study_csv_and_table(
    plane_npy: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "study"
    rc = main(["drive", "--sim-fps", "30,60,144", "--mode", "all", "--terrain", str(plane_npy),
               "--script", SCRIPT, "--start", START, "--out", str(out)])  # fmt: skip
    assert rc == 0
    printed = capsys.readouterr().out
    with (out / "study.csv").open(newline="", encoding="utf-8") as f:
        header = next(csv.reader(f))
    assert header == ["mode", "per_frame", "fps", "distance_m", "mean_speed_m_s", "max_lag_m",
                      "max_height_error_m"]  # fmt: skip
    assert tuple(header) == STUDY_COLUMNS
    rows = _rows(out / "study.csv")
    assert len(rows) == 5 * 3  # one row per mode x fps
    assert {(r["mode"], r["per_frame"]) for r in rows} == {
        ("none", "0"), ("linear", "1"), ("linear", "0"), ("exponential", "1"),
        ("exponential", "0"),
    }  # fmt: skip
    assert {r["fps"] for r in rows} == {"30.0", "60.0", "144.0"}
    # printed as a table: a header, a rule, a line per row
    lines = printed.splitlines()
    head = next(i for i, line in enumerate(lines) if line.startswith("mode"))
    assert set(lines[head + 1].replace(" ", "")) == {"-"}
    table = lines[head + 2 : head + 2 + len(rows)]
    assert all(line.split()[0] in ("none", "linear", "exponential") for line in table)
    assert str(out / "study.csv") in printed
    by = {(r["mode"], r["per_frame"], float(r["fps"])): r for r in rows}
    for fps in (30.0, 60.0, 144.0):
        # none and the time-based linear split reach each target by the next event: 12 events of
        # 0.5 m by the end of the keys (t = 1 s), 6 m/s, on the flat plane no height error
        for key in (("none", "0", fps), ("linear", "0", fps)):
            assert float(by[key]["distance_m"]) == pytest.approx(6.0, abs=1e-9)
            assert float(by[key]["mean_speed_m_s"]) == pytest.approx(6.0, abs=1e-9)
            assert abs(float(by[key]["max_height_error_m"])) < 1e-9
        assert float(by[("none", "0", fps)]["max_lag_m"]) == 0.0
        assert 0.0 < float(by[("linear", "0", fps)]["max_lag_m"]) <= 0.5 + 1e-12  # < one step


def test_study_frame_counted_depends_on_fps_time_based_does_not(plane: Surface) -> None:
    modes = parse_modes("all")
    rows = run_study(plane, parse_script(SCRIPT), [30.0, 60.0, 144.0], modes,
                     start=(20.0, 20.0, 0.0))  # fmt: skip
    dist = {(r.mode, r.per_frame, r.fps): r.distance_m for r in rows}
    for mode in ("linear", "exponential"):
        timed = [dist[(mode, False, f)] for f in (30.0, 60.0, 144.0)]
        assert max(timed) - min(timed) < 1e-9  # the same at any frame rate
    # the lecture's frame-counted forms believe 60 fps: at 30 fps they fall behind the keys ...
    counted = {f: dist[("exponential", True, f)] for f in (30.0, 60.0, 144.0)}
    assert counted[30.0] < counted[60.0] - 0.1 < counted[144.0] - 0.2
    assert dist[("linear", True, 30.0)] < dist[("linear", True, 60.0)] - 0.1
    # ... and at their assumed 60 fps the frame-counted linear split is the time-based one
    assert dist[("linear", True, 60.0)] == pytest.approx(dist[("linear", False, 60.0)], abs=1e-9)
    lag = {(r.mode, r.per_frame, r.fps): r.max_lag_m for r in rows}
    assert lag[("exponential", True, 30.0)] > lag[("exponential", True, 144.0)]


def test_sim_fps_with_one_mode(plane_npy: Path, tmp_path: Path) -> None:
    out = tmp_path / "one"
    rc = main(["drive", "--sim-fps", "24,48", "--mode", "exponential", "--per-frame", "--quiet",
               "--terrain", str(plane_npy), "--script", SCRIPT, "--start", START,
               "--out", str(out)])  # fmt: skip
    assert rc == 0
    rows = _rows(out / "study.csv")
    assert [(r["mode"], r["per_frame"], r["fps"]) for r in rows] == [
        ("exponential", "1", "24.0"), ("exponential", "1", "48.0"),
    ]  # fmt: skip


def test_windowed_mean_of_a_constant_and_a_ramp() -> None:
    t = np.arange(0, 61) / 60.0
    np.testing.assert_allclose(windowed_mean(t, np.full_like(t, 3.0), 0.25)[1:], 3.0)
    # y_i holds over (t_(i-1), t_i]: y = t gives, over (t - w, t], the mean of the step values
    w = 0.25
    mean = windowed_mean(t, t.copy(), w)
    k = round(w * 60)
    expected = [np.mean(t[i - k + 1 : i + 1]) for i in range(k, len(t))]
    np.testing.assert_allclose(mean[k:], expected, atol=1e-12)
    assert math.isnan(mean[0])


def test_sim_fps_alone_is_the_lectures_three_rates(plane_npy: Path, tmp_path: Path) -> None:
    out = tmp_path / "default"
    rc = main(["drive", "--sim-fps", "--quiet", "--terrain", str(plane_npy), "--script", "w 0.2s",
               "--start", START, "--out", str(out)])  # fmt: skip
    assert rc == 0
    assert [float(r["fps"]) for r in _rows(out / "study.csv")] == [30.0, 60.0, 144.0]
