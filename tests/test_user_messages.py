"""Messages a new user meets first (found by trying the CLI from the README)."""

from __future__ import annotations

import pytest

from surfwalk.cli import main


@pytest.mark.parametrize(
    ("args", "wanted"),
    [
        # a directory as --terrain: said so, not "unknown file format '(none)'"
        (["--terrain", "{tmp}"], "is a directory"),
        (["--terrain", "{tmp}/meshes.ply"], "is a directory"),
        # a file option with a built-in terrain names the option (as `info` does), not the field
        (
            ["--cell-size", "5"],
            "--cell-size: for terrain files only, not the built-in terrain 'hills'",
        ),
        (["--walkable", "0:10"], "--walkable: for terrain files only"),
    ],
)
def test_drive_bad_terrain_is_one_line_naming_it(tmp_path, capsys, args, wanted):
    (tmp_path / "meshes.ply").mkdir()
    args = [a.replace("{tmp}", str(tmp_path)) for a in args]
    assert main(["drive", "--out", str(tmp_path / "out"), "--no-plot", *args]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert wanted in err
    assert not (tmp_path / "out" / "trajectory.csv").exists()


def test_degree_options_help_does_not_speak_radians(capsys):
    with pytest.raises(SystemExit):
        main(["drive", "--help"])
    text = capsys.readouterr().out
    assert "pi/2" not in text
    assert "None:" not in text
