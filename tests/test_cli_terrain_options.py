"""The shared terrain-file options reach the loader in every subcommand."""

import csv

import numpy as np
import pytest

from surfwalk.cli import main


@pytest.fixture
def ramp(tmp_path):
    # z = col (units), 20 rows x 30 columns: a ramp rising to the east.
    z = np.tile(np.arange(30, dtype=np.float64), (20, 1))
    path = tmp_path / "ramp.npy"
    np.save(path, z)
    return path


def test_drive_uses_cell_size_z_scale_and_origin(ramp, tmp_path):
    out = tmp_path / "out"
    code = main(
        [
            "drive",
            "--terrain",
            str(ramp),
            "--cell-size",
            "2",
            "--z-scale",
            "0.5",
            "--origin",
            "100",
            "200",
            "--start",
            "110,210,0",
            "--script",
            "wait 0.1s",
            "--no-plot",
            "--quiet",
            "--out",
            str(out),
        ]
    )
    assert code == 0
    with open(out / "trajectory.csv", newline="") as f:
        row = next(csv.DictReader(f))
    # x = 110 is column (110 - 100) / 2 = 5, so ground z = 0.5 * 5; the object is 1 m above it.
    assert float(row["ground_z"]) == pytest.approx(2.5, abs=1e-12)
    assert float(row["z"]) == pytest.approx(3.5, abs=1e-12)


def test_info_reports_cell_size(ramp, capsys):
    assert main(["info", str(ramp), "--cell-size", "2", "3"]) == 0
    text = capsys.readouterr().out
    assert "cells 2 x 3 m" in text
    assert "58 m" in text  # x extent: 29 cells of 2 m


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--cell-size", "0"], "--cell-size: must be positive"),
        (["--cell-size", "1", "2", "3"], "--cell-size: give DX or DX DY"),
        (["--z-scale", "nan"], "--z-scale"),
    ],
)
def test_bad_file_options_are_one_line_errors(ramp, tmp_path, capsys, args, message):
    code = main(["drive", "--terrain", str(ramp), *args, "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 2
    assert message in err
    assert len(err.strip().splitlines()) == 1


def test_drive_reads_walkable(tmp_path):
    # a floor at z = 0 (faces 0, 1) and a 1 m platform above the start (faces 2, 3)
    v = [[0, 0, 0], [10, 0, 0], [10, 10, 0], [0, 10, 0], [2, 2, 1], [8, 2, 1], [8, 8, 1], [2, 8, 1]]
    f = [[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7]]
    path = tmp_path / "floor.obj"
    path.write_text(
        "".join(f"v {x} {y} {z}\n" for x, y, z in v)
        + "".join(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in f)
    )
    heights = {}
    for walkable in (None, "0:2"):
        out = tmp_path / f"out{walkable is None}"
        extra = [] if walkable is None else ["--walkable", walkable]
        args = ["--terrain", str(path), "--start", "5,5,0", "--script", "wait 0.1s", "--no-plot"]
        code = main(["drive", *args, "--quiet", "--out", str(out), *extra])
        assert code == 0
        with open(out / "trajectory.csv", newline="") as fh:
            heights[walkable] = float(next(csv.DictReader(fh))["ground_z"])
    assert heights == {None: 1.0, "0:2": 0.0}
