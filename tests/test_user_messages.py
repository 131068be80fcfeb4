"""Messages a new user meets first (found by trying the CLI from the README)."""

from __future__ import annotations

import argparse

import pytest

from surfwalk.cli import build_parser, main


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


def _subparsers() -> dict[str, argparse.ArgumentParser]:
    root = build_parser()
    sub = next(a for a in root._actions if isinstance(a, argparse._SubParsersAction))
    return dict(sub.choices)


@pytest.mark.parametrize("command", ["drive", "view", "info"])
def test_every_value_an_option_takes_is_named_by_its_unit_or_its_words(command: str) -> None:
    # argparse's own metavars say nothing: --z-scale Z_SCALE, --up {y,z}, --key KEY
    for action in _subparsers()[command]._actions:
        if action.option_strings and action.nargs != 0:
            assert action.metavar is not None, action.option_strings


def test_the_terrain_file_options_name_their_units(capsys) -> None:
    with pytest.raises(SystemExit):
        main(["info", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    for usage in ("--z-scale M/UNIT", "--up y|z", "--key NAME", "--cell-size DX [DY ...]"):
        assert f"[{usage}]" in text
    assert "metres per stored height unit (default 1 m/unit)" in text


def test_the_view_options_name_their_units_or_words(capsys) -> None:
    with pytest.raises(SystemExit):
        main(["view", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    for usage in ("--camera spring|lecture", "--fps-cap HZ", "--sim-fps HZ|jitter",
                  "--record REC.jsonl", "--replay REC.jsonl", "--script TEXT|@FILE",
                  "--assumed-fps HZ|measured"):  # fmt: skip
        assert f"[{usage}]" in text
