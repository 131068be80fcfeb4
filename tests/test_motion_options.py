"""The motion options of the CLI are made from MotionParams: one per field, its default, its unit."""

from __future__ import annotations

import argparse
import dataclasses
import math
import re

import pytest

import surfwalk as sw
from surfwalk.cli import build_parser
from surfwalk.commands._motion_options import (
    add_motion_arguments,
    motion_changes_from_args,
    motion_options,
    motion_params_from_args,
)
from surfwalk.errors import UsageError


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser()
    add_motion_arguments(p)
    return p


def _params(*argv: str, base: sw.MotionParams | None = None) -> sw.MotionParams:
    return motion_params_from_args(_parser().parse_args(list(argv)), base)


def _subparser(name: str) -> argparse.ArgumentParser:
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return sub.choices[name]


def _flags(parser: argparse.ArgumentParser) -> set[str]:
    return {s for a in parser._actions for s in a.option_strings}


def test_every_field_is_an_option_of_drive() -> None:
    flags = _flags(_subparser("drive"))
    for f in dataclasses.fields(sw.MotionParams):
        name = "--" + f.name.replace("_", "-")
        if f.metadata.get("cli") == "deg":
            name += "-deg"
        assert name in flags, f"{f.name} has no option {name}"
        if f.type in (bool, "bool"):
            assert "--no-" + name[2:] in flags
    assert "--lecture" in flags
    # the lecture's spellings stay: --turn-deg, --per-frame, --no-on-ground, --step-height
    assert {"--turn-deg", "--per-frame", "--no-on-ground", "--step-height"} <= flags


def test_help_shows_the_dataclass_default_with_its_unit() -> None:
    defaults = sw.MotionParams()
    for opt in motion_options():
        text = opt.help()
        shown = re.search(r"\(default: ([^)]*)\)$", text)
        assert shown, text
        value = getattr(defaults, opt.name)
        words = shown[1].split()
        if isinstance(value, bool):
            assert words == ["on" if value else "off"]
        elif isinstance(value, float):
            number = math.radians(float(words[0])) if opt.degrees else float(words[0])
            assert number == pytest.approx(value, rel=1e-5)  # %g shows 6 digits
            unit = "deg" if opt.degrees else opt.field.metadata["unit"]
            assert words[1:] == ([unit] if unit else [])
        elif value is None:
            assert words == ["none"]
        else:
            assert words[0] == str(value)
    assert "(default: 45 deg)" in next(o for o in motion_options() if o.name == "max_slope").help()


def test_no_option_given_is_the_base_unchanged() -> None:
    assert _params() == sw.MotionParams()
    base = sw.MotionParams(height=20.0, step=10.0, step_height=20.0)  # a terrain-scaled base
    assert _params(base=base) == base
    assert motion_changes_from_args(_parser().parse_args([])) == {}


def test_given_options_override_the_base_in_api_units() -> None:
    base = sw.MotionParams(height=20.0, step=10.0)
    p = _params(
        "--step", "3", "--max-slope-deg", "30", "--turn-deg", "90", "--ledge", "block",
        "--no-slide", "--per-frame", "--orient", "surface", "--assumed-fps", "measured",
        "--max-step-up", "inf", "--radius", "0.25", "--max-events-per-update", "7", base=base,
    )  # fmt: skip
    assert p.height == 20.0 and p.step == 3.0  # not given: the base's; given: the user's
    assert p.max_slope == pytest.approx(math.pi / 6, abs=1e-15)
    assert p.turn == pytest.approx(math.pi / 2, abs=1e-15)
    assert p.ledge == "block" and p.orient == "surface"
    assert p.slide is False and p.per_frame is True
    assert p.assumed_fps == "measured"
    assert p.max_step_up == math.inf and p.radius == 0.25 and p.max_events_per_update == 7
    assert _params("--no-on-ground").on_ground is False
    assert _params("--slide", base=sw.MotionParams(slide=False)).slide is True
    assert _params("--radius", "none", base=sw.MotionParams(radius=2.0)).radius is None


def test_lecture_is_motion_params_lecture_and_options_apply_on_top() -> None:
    assert _params("--lecture") == sw.MotionParams.lecture()
    assert _params("--lecture", "--step", "2") == sw.MotionParams.lecture(step=2.0)
    # on a scaled base, --lecture switches the rules off and keeps the scale
    scaled = sw.MotionParams(height=20.0, step=10.0)
    assert _params("--lecture", base=scaled) == sw.MotionParams.lecture(height=20.0, step=10.0)


@pytest.mark.parametrize(
    ("argv", "said"),
    [
        (["--max-slope-deg", "95"], "--max-slope-deg 95: must be in (0, 90] deg"),
        (["--turn-deg", "-10"], "--turn-deg -10: must be in (0, 180] deg"),
        (["--event-rate", "1e9"], "--event-rate 1e9: must be in (0, 1000] Hz"),
        (["--step", "0"], "--step 0: must be in (0, 1e+09] m"),
        (["--step-height", "-1"], "--step-height -1: must be a number >= 0 m (inf allowed)"),
        (["--max-slope-deg", "nan"], "--max-slope-deg 'nan': not a number"),
        (["--step", "x"], "--step 'x': not a number"),
        (["--mode", "fast"], "--mode 'fast'"),
        (["--gravity", "0"], "--gravity 0: must be a positive finite number"),
        (["--max-events-per-update", "2.5"], "--max-events-per-update '2.5': not an integer"),
        (["--max-events-per-update", "0"], "--max-events-per-update 0: must be an integer >= 1"),
        (["--assumed-fps", "often"], "--assumed-fps often: must be a frame rate in [1, 1000] Hz"),
    ],
)
def test_bad_value_is_said_in_the_options_words(argv: list[str], said: str) -> None:
    """The flag as typed, the value as typed, the range in the flag's unit (degrees for -deg);
    never the dataclass field's name."""
    with pytest.raises(UsageError) as exc:
        _params(*argv)
    assert str(exc.value).startswith(said), str(exc.value)
    assert "\n" not in str(exc.value)
    field = next(o.name for o in motion_options() if o.flag == argv[0])
    assert f"{field}:" not in str(exc.value) and "rad" not in str(exc.value)


def test_the_api_names_the_field_in_its_own_unit() -> None:
    with pytest.raises(UsageError, match=r"^max_slope: must be in \(0, 1\.5708\] rad, got 1\.6"):
        sw.MotionParams(max_slope=math.radians(95))
    with pytest.raises(
        UsageError, match=r"^event_rate: must be in \(0, 1000\] Hz, got 1000000000\.0$"
    ):
        sw.MotionParams(event_rate=1e9)
