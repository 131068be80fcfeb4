"""MotionParams: every option of a walker, once — frozen, validated, each field with its unit.

Units: metres, seconds, radians, hertz (docs/CONVENTIONS.md). Every field is declared with
``field(default=..., metadata={"unit": ..., "help": ..., "cli"?: "deg"})``; the command line builds
its options from these (``metadata["cli"] == "deg"``: the CLI takes degrees, as ``--NAME-deg``;
``metadata["choices"]``: the words a string field takes; ``metadata["words"]``: the words a number
field also takes, e.g. ``assumed_fps`` "measured").
A default is written here and nowhere else.

The character-controller rules (issue 7 §2) are fields too, each with the value that switches it
off (``MotionParams.lecture()`` switches all of them off: the lecture's behaviour):

=================  ==============  ==========================================================
field              off             rule
=================  ==============  ==========================================================
max_slope          π/2             a step onto ground steeper than this is "too steep"
max_step_up        inf             a rise that is a discontinuity, above this: "step too high"
max_step_down      inf             a drop larger than this is a ledge (``ledge``: block | fall)
z_smoothing        0               vertical pops shown rising over this time constant
radius             0               the centre keeps this far inside the outer edge and ledges
slide              False           a refused step takes its part along the blocking boundary
collide            False           non-walkable faces block the sphere (collide-and-slide)
orient             "upright"       "surface": the up axis follows the ground normal
constant_speed     False           a step's length is measured along the surface
event_tolerance    0               an event a rounding error after a frame is that frame's
=================  ==============  ==========================================================

``STATUSES`` is the one enumeration of a walker's status, shared by Walker (a name) and Crowd
((n,) int codes into it).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from surfwalk.errors import UsageError

#: What a walker's last step did; Crowd.status holds codes into this tuple.
STATUSES: tuple[str, ...] = (
    "ok",
    "no ground",
    "too steep",
    "step too high",
    "ledge",
    "blocked",
    "falling",
)
STATUS_CODE: dict[str, int] = {name: code for code, name in enumerate(STATUSES)}

MODE_NAMES: tuple[str, ...] = ("none", "linear", "exponential")
LEDGE_POLICIES: tuple[str, ...] = ("fall", "block")
ORIENT_POLICIES: tuple[str, ...] = ("upright", "surface")
#: Highest key event rate (Hz): far above any keyboard's repeat (30 Hz) and the lecture's 12; more
#: only multiplies the work of every held key (``--event-rate 1e9`` grew to 1.9 GB on frame 2).
MAX_EVENT_RATE_HZ = 1000.0
#: Largest |height| and |step| (m). Positions stay far from overflow (squares of coordinates are
#: formed in camera and distance maths) and a step still resolves to 1e-7 m.
MAX_LENGTH_M = 1e9
#: Slowest frame rate the frame-counted split may assume (Hz): a slide show. Near 0 the split's
#: fraction per frame overflows (``--assumed-fps 5e-324`` made NaN poses).
MIN_ASSUMED_FPS_HZ = 1.0
#: Largest ``event_tolerance`` (s): a frame at the highest rate (1 ms); it absorbs rounding, and
#: more moves events across frames (``--event-tolerance 1e9`` drove 16 times too far).
MAX_EVENT_TOLERANCE_S = 1e-3
#: ``assumed_fps`` may be this word: the frame-counted split uses the measured frame rate.
MEASURED = "measured"


class ParamError(UsageError):
    """A MotionParams field with a bad value: ``str()`` names the field (``max_slope: must be in
    (0, 1.5708] rad, got 2.0``); :meth:`requirement` says the rule alone, an angle's bounds in
    degrees if asked (the command line names its own option and the value as typed)."""

    def __init__(
        self, name: str, value: Any, rule: str, bounds: tuple[float, ...] = (), unit: str = ""
    ) -> None:
        self.name, self.value, self.rule, self.bounds, self.unit = name, value, rule, bounds, unit
        super().__init__(f"{name}: {self.requirement()}, got {value!r}")

    def requirement(self, degrees: bool = False) -> str:
        """The rule with its bounds (``{0}``, ``{1}``, ``{unit}`` in ``rule``), in degrees if
        ``degrees``: ``must be in (0, 90] deg``."""
        shown = [f"{math.degrees(b) if degrees else b:g}" for b in self.bounds]
        text = self.rule.format(*shown, unit="deg" if degrees else self.unit)
        return " ".join(text.split())


def _f(default: Any, unit: str, help: str, **extra: Any) -> Any:
    return field(default=default, metadata={"unit": unit, "help": help, **extra})


@dataclass(frozen=True)
class MotionParams:
    """A walker's options (units in each field's metadata). Frozen: ``p.replace(**changes)``."""

    height: float = _f(1.0, "m", "height of the object's origin over the ground")
    step: float = _f(0.5, "m", "distance moved per forward/back key event")
    turn: float = _f(math.radians(10.0), "rad", "turn per left/right key event", cli="deg")
    event_rate: float = _f(12.0, "Hz", "key events per second while a key is held")
    mode: str = _f(
        "linear",
        "",
        "interpolation between key events: none, linear, exponential",
        choices=MODE_NAMES,
    )
    per_frame: bool = _f(False, "", "the lecture's frame-counted interpolation (else time-based)")
    assumed_fps: float | str = _f(
        60.0,
        "Hz",
        "frame rate the frame-counted linear split assumes, or 'measured'",
        words=(MEASURED,),
    )
    on_ground: bool = _f(True, "", "re-project interpolated positions onto the ground")
    step_height: float = _f(
        1.0, "m", "ground is searched at most this far above the previous ground (inf: from above)"
    )
    max_slope: float = _f(
        math.radians(45.0), "rad", "steepest walkable ground (a right angle: no limit)", cli="deg"
    )
    max_step_up: float = _f(0.45, "m", "highest discontinuous rise climbed (inf: no limit)")
    max_step_down: float = _f(0.45, "m", "largest drop followed; larger is a ledge (inf: none)")
    ledge: str = _f("fall", "", "at a ledge: fall (under gravity) or block", choices=LEDGE_POLICIES)
    gravity: float = _f(9.81, "m/s^2", "acceleration of a fall")
    z_smoothing: float = _f(0.1, "s", "time constant of vertical pops (0: shown at once)")
    radius: float | None = _f(
        None, "m", "footprint radius kept from edges, ledges and obstacles (none: the height)"
    )
    slide: bool = _f(True, "", "a refused step slides along the blocking boundary")
    collide: bool = _f(True, "", "non-walkable faces block the walker's sphere")
    orient: str = _f(
        "upright",
        "",
        "body up axis: upright, or surface (the ground normal)",
        choices=ORIENT_POLICIES,
    )
    constant_speed: bool = _f(False, "", "a step's length is measured along the surface")
    event_tolerance: float = _f(
        1e-9, "s", "an event this little after a frame time is that frame's (rounding; 0: off)"
    )
    max_events_per_update: int = _f(
        1000, "", "most key events one update processes per key (older ones are dropped)"
    )

    def __post_init__(self) -> None:
        for name in ("height", "step"):
            _check_range(self, name, 0.0, MAX_LENGTH_M, low_open=True)
        _check_range(self, "turn", 0.0, math.pi, low_open=True)
        _check_range(self, "event_rate", 0.0, MAX_EVENT_RATE_HZ, low_open=True)
        _check_choice(self, "mode", MODE_NAMES)
        _check_bool(self, "per_frame")
        if self.assumed_fps != MEASURED:
            if isinstance(self.assumed_fps, str):
                raise ParamError(
                    "assumed_fps",
                    self.assumed_fps,
                    f"must be a frame rate in [{{0}}, {{1}}] Hz or {MEASURED!r}",
                    (MIN_ASSUMED_FPS_HZ, MAX_EVENT_RATE_HZ),
                )
            _check_range(self, "assumed_fps", MIN_ASSUMED_FPS_HZ, MAX_EVENT_RATE_HZ)
        _check_bool(self, "on_ground")
        _check_at_least(self, "step_height", 0.0, inf_ok=True)
        _check_range(self, "max_slope", 0.0, math.pi / 2, low_open=True)
        _check_at_least(self, "max_step_up", 0.0, inf_ok=True)
        _check_at_least(self, "max_step_down", 0.0, inf_ok=True)
        _check_choice(self, "ledge", LEDGE_POLICIES)
        _check_positive(self, "gravity")
        _check_at_least(self, "z_smoothing", 0.0)
        if self.radius is not None:
            _check_range(self, "radius", 0.0, MAX_LENGTH_M)
        _check_bool(self, "slide")
        _check_bool(self, "collide")
        _check_choice(self, "orient", ORIENT_POLICIES)
        _check_bool(self, "constant_speed")
        _check_range(self, "event_tolerance", 0.0, MAX_EVENT_TOLERANCE_S)
        n = self.max_events_per_update
        if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 1:
            raise ParamError("max_events_per_update", n, "must be an integer >= {0}", (1,))

    def replace(self, **changes: Any) -> MotionParams:
        """A copy with ``changes`` (field names), validated."""
        names = {f.name for f in dataclasses.fields(self)}
        unknown = sorted(set(changes) - names)
        if unknown:
            raise UsageError(
                f"{unknown[0]}: not a motion option (expected one of {', '.join(sorted(names))})"
            )
        return dataclasses.replace(self, **changes)

    @classmethod
    def lecture(cls, **changes: Any) -> MotionParams:
        """The lecture's behaviour: every rule off, the ray from above, no on-ground re-projection,
        upright (``changes`` apply on top). Today's default tour is reproduced bit for bit."""
        off: dict[str, Any] = {
            "on_ground": False,
            "step_height": math.inf,
            "max_slope": math.pi / 2,
            "max_step_up": math.inf,
            "max_step_down": math.inf,
            "z_smoothing": 0.0,
            "radius": 0.0,
            "slide": False,
            "collide": False,
            "orient": "upright",
            "constant_speed": False,
            "event_tolerance": 0.0,
        }
        return cls(**{**off, **changes})

    @property
    def footprint_radius(self) -> float:
        """``radius`` in metres (None: the height, the sphere's radius)."""
        return float(self.height if self.radius is None else self.radius)

    @property
    def measured_fps(self) -> bool:
        """Whether the frame-counted linear split uses the measured frame rate."""
        return self.assumed_fps == MEASURED


def params_from(params: MotionParams | None, options: dict[str, Any], where: str) -> MotionParams:
    """``params`` (None: the defaults) with the keyword ``options`` of ``where`` applied."""
    if params is not None and not isinstance(params, MotionParams):
        raise UsageError(f"{where}: params must be a MotionParams, got {type(params).__name__}")
    base = MotionParams() if params is None else params
    return base.replace(**options) if options else base


def _unit(name: str) -> str:
    return str(MotionParams.__dataclass_fields__[name].metadata.get("unit", ""))


def _number(p: MotionParams, name: str) -> float:
    """The field as a float (stored back as one), else ParamError naming it."""
    v = getattr(p, name)
    if isinstance(v, bool | np.bool_) or not isinstance(v, int | float | np.integer | np.floating):
        raise ParamError(name, v, "must be a number")
    object.__setattr__(p, name, float(v))
    return float(v)


def _check_range(
    p: MotionParams, name: str, low: float, high: float, *, low_open: bool = False
) -> None:
    """The field is a number in [low, high] (``low_open``: (low, high])."""
    v = _number(p, name)
    if math.isnan(v) or v < low or (low_open and v == low) or v > high:
        bracket = "(" if low_open else "["
        raise ParamError(
            name, v, f"must be in {bracket}{{0}}, {{1}}] {{unit}}", (low, high), _unit(name)
        )


def _check_positive(p: MotionParams, name: str) -> None:
    v = _number(p, name)
    if not (math.isfinite(v) and v > 0.0):
        raise ParamError(name, v, "must be a positive finite number")


def _check_at_least(p: MotionParams, name: str, low: float, inf_ok: bool = False) -> None:
    v = _number(p, name)
    if math.isnan(v) or v < low or (v == math.inf and not inf_ok):
        rule = "must be a number >= {0} {unit}" + (" (inf allowed)" if inf_ok else "")
        raise ParamError(name, v, rule, (low,), _unit(name))


def _check_bool(p: MotionParams, name: str) -> None:
    v = getattr(p, name)
    if not isinstance(v, bool | np.bool_) and v not in (0, 1):
        raise ParamError(name, v, "must be True or False")
    object.__setattr__(p, name, bool(v))


def _check_choice(p: MotionParams, name: str, choices: tuple[str, ...]) -> None:
    v = getattr(p, name)
    if v not in choices:
        raise ParamError(name, v, f"must be one of {', '.join(choices)}")
