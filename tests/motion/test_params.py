"""MotionParams: one frozen, validated options object; every field with a unit; Walker and Crowd
take it (and their old keyword arguments)."""

from __future__ import annotations

import dataclasses
import math

import pytest

import surfwalk as sw
from surfwalk.errors import UsageError
from surfwalk.motion.params import MotionParams

UNITS = {"m", "s", "rad", "Hz", "m/s^2", ""}


def test_every_field_has_a_unit_and_a_help_line() -> None:
    for f in dataclasses.fields(MotionParams):
        assert f.metadata["unit"] in UNITS, f.name
        assert f.metadata["help"] and "\n" not in f.metadata["help"], f.name
        if f.metadata.get("cli") == "deg":
            assert f.metadata["unit"] == "rad", f.name


def test_the_api_names_of_issue_7_exist_with_their_defaults() -> None:
    p = MotionParams()
    assert (p.height, p.step, p.turn, p.event_rate) == (1.0, 0.5, math.radians(10), 12.0)
    assert (p.mode, p.per_frame, p.on_ground, p.step_height) == ("linear", False, True, 1.0)
    assert p.max_slope == math.radians(45) and p.max_step_up == 0.45 and p.max_step_down == 0.45
    assert (p.ledge, p.gravity, p.z_smoothing, p.radius) == ("fall", 9.81, 0.1, None)
    assert (p.slide, p.orient, p.constant_speed) == (True, "upright", False)
    assert p.footprint_radius == p.height
    assert sw.STATUSES == (
        "ok", "no ground", "too steep", "step too high", "ledge", "blocked", "falling",
    )  # fmt: skip


def test_frozen_and_replace_validates() -> None:
    p = MotionParams()
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.height = 2.0  # type: ignore[misc]
    assert p.replace(height=2.0).height == 2.0 and p.height == 1.0
    with pytest.raises(UsageError, match=r"^max_slope: "):
        p.replace(max_slope=math.radians(91))
    with pytest.raises(UsageError, match=r"^nonsense: not a motion option"):
        p.replace(nonsense=1)


@pytest.mark.parametrize(
    ("name", "value"),
    [
        ("height", math.nan), ("step", math.inf), ("event_rate", 0.0), ("mode", "fast"),
        ("assumed_fps", "guess"), ("assumed_fps", -1.0), ("step_height", -0.1),
        ("max_slope", 0.0), ("max_step_up", -1.0), ("ledge", "jump"), ("gravity", 0.0),
        ("z_smoothing", -1.0), ("radius", -0.5), ("orient", "sideways"), ("per_frame", "yes"),
        ("max_events_per_update", 0), ("height", "1"),
        # meaningless signs and sizes: a step or turn of nothing or backwards, a walker at or under
        # the ground, a footprint past any terrain, a frame rate near 0 (NaN poses), a tolerance
        # that moves events across frames
        ("step", 0.0), ("step", -0.5), ("turn", 0.0), ("turn", -0.1), ("turn", 4.0),
        ("height", 0.0), ("height", -1.0), ("radius", 1e10), ("radius", math.inf),
        ("assumed_fps", 5e-324), ("assumed_fps", 1e6), ("event_tolerance", 1.0),
        ("event_rate", -12.0),
    ],
)  # fmt: skip
def test_a_bad_value_is_one_error_naming_the_field(name: str, value: object) -> None:
    with pytest.raises(UsageError, match=f"^{name}: "):
        MotionParams(**{name: value})


def test_lecture_switches_every_rule_off() -> None:
    p = MotionParams.lecture()
    assert p.on_ground is False and p.step_height == math.inf
    assert p.max_slope == math.pi / 2 and p.max_step_up == math.inf == p.max_step_down
    assert p.z_smoothing == 0.0 and p.footprint_radius == 0.0
    assert not (p.slide or p.collide or p.constant_speed) and p.orient == "upright"
    assert MotionParams.lecture(mode="none").mode == "none"


def test_walker_and_crowd_take_params_and_the_old_keywords() -> None:
    s = sw.terrain("hills")
    p = MotionParams(height=2.0, mode="exponential")
    w = sw.Walker(s, params=p)
    assert w.params is p and w.height == 2.0 and w.mode == "exponential"
    w2 = sw.Walker(s, None, params=p, step=0.25)  # keywords apply on top of params
    assert (w2.height, w2.step, w2.mode) == (2.0, 0.25, "exponential")
    assert sw.Walker(s, height=3.0).params == MotionParams(height=3.0)
    c = sw.Crowd(s, 3, params=p)
    assert c.params is p
    assert sw.Crowd(s, 3, turn=0.5).params == MotionParams(turn=0.5)
    w.mode = "none"  # a switch is a new MotionParams
    assert w.params == p.replace(mode="none")
    with pytest.raises(UsageError, match=r"^heigth: not a motion option"):
        sw.Walker(s, heigth=1.0)


def test_start_and_starts_messages_name_the_argument() -> None:
    s = sw.terrain("hills")
    with pytest.raises(UsageError, match=r"^start: expected three finite numbers .*'abc'"):
        sw.Walker(s, start="abc")
    with pytest.raises(UsageError, match=r"^starts: expected a number of walkers .*got 1\.5$"):
        sw.Crowd(s, 1.5)
