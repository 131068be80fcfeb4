"""The motion options of ``surfwalk drive`` and ``surfwalk view``, made from ``MotionParams``.

Every field of ``MotionParams`` becomes one option, with the field's help, unit and default
(taken from the dataclass: no default is written here). ``--NAME`` is the field name with
dashes; a field with ``metadata["cli"] == "deg"`` (an angle) takes degrees as ``--NAME-deg``; a
boolean is ``--NAME`` / ``--no-NAME``; a field with ``metadata["choices"]`` takes one of them.
An option not given keeps the base's value, so a caller's base (the terrain's suggested scale,
``--lecture``) and the user's flags combine. ``--lecture`` starts from the lecture's behaviour
(``MotionParams.lecture()``: every rule off).

Values are parsed here, once; ranges are ``MotionParams``' own checks (``ParamError``), reported in
the option's own words: ``--max-slope-deg 95: must be in (0, 90] deg`` (the API says
``max_slope: must be in (0, 1.5708] rad, got 1.65806``).
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import types
import typing
from typing import Any

from surfwalk.errors import UsageError
from surfwalk.motion.params import MotionParams, ParamError

#: ``metadata["cli"]`` of an angle field given in degrees on the command line.
CLI_DEGREES = "deg"
#: The word that stands for None in an optional field (e.g. ``--radius none``: = height).
NONE_WORD = "none"
#: Metavars of the units (``metadata["unit"]``); a unitless number is ``N``.
UNIT_METAVARS = {"m": "M", "s": "S", "rad": "RAD", "Hz": "HZ", "m/s^2": "M/S^2", "": "N"}

_LECTURE = "lecture"


@dataclasses.dataclass(frozen=True)
class MotionOption:
    """One ``MotionParams`` field on the command line."""

    field: dataclasses.Field[Any]
    types: tuple[type, ...]
    """The field's types (e.g. (float, str) for ``float | str``; NoneType for an optional one)."""

    @property
    def name(self) -> str:
        return self.field.name

    @property
    def degrees(self) -> bool:
        return self.field.metadata.get("cli") == CLI_DEGREES

    @property
    def flag(self) -> str:
        """``--max-slope-deg``, ``--step``, ``--per-frame``, ..."""
        return "--" + self.name.replace("_", "-") + ("-deg" if self.degrees else "")

    @property
    def dest(self) -> str:
        return "motion_" + self.name

    @property
    def boolean(self) -> bool:
        return self.types == (bool,)

    @property
    def choices(self) -> tuple[str, ...] | None:
        choices = self.field.metadata.get("choices")
        return None if choices is None else tuple(choices)

    @property
    def unit(self) -> str:
        return "deg" if self.degrees else str(self.field.metadata.get("unit", ""))

    def shown(self, value: Any) -> str:
        """A value as the command line spells it (degrees for an angle)."""
        if value is None:
            return NONE_WORD
        if isinstance(value, bool):
            return "on" if value else "off"
        if isinstance(value, float):
            v = math.degrees(value) if self.degrees else value
            return f"{v:g}"
        return str(value)

    def help(self) -> str:
        default = self.field.default
        unit = f" {self.unit}" if self.unit and not isinstance(default, bool | str) else ""
        if default is None:
            unit = ""
        return f"{self.field.metadata.get('help', '')} (default: {self.shown(default)}{unit})"

    def metavar(self) -> str:
        if self.choices is not None:
            return "|".join(self.choices)
        number = "DEG" if self.degrees else UNIT_METAVARS.get(self.unit, self.unit.upper())
        words = [*self.field.metadata.get("words", ())]
        if type(None) in self.types:
            words.append(NONE_WORD)
        return "|".join([number, *words])

    def parse(self, text: str) -> Any:
        """The API value of the text given to the option (radians for degrees); UsageError."""
        if self.choices is not None:
            word = text.strip().lower()
            if word not in self.choices:
                raise UsageError(f"{self.flag} {text!r}: expected one of {', '.join(self.choices)}")
            return word
        word = text.strip()
        if type(None) in self.types and word.lower() == NONE_WORD:
            return None
        number_type = int if int in self.types and float not in self.types else float
        try:
            value: Any = number_type(word)
        except ValueError:
            if str in self.types:
                return word  # e.g. assumed_fps "measured": MotionParams checks the word
            kind = "an integer" if number_type is int else "a number"
            raise UsageError(f"{self.flag} {text!r}: not {kind}") from None
        if isinstance(value, float) and math.isnan(value):
            raise UsageError(f"{self.flag} {text!r}: not a number")
        return math.radians(value) if self.degrees else value


def motion_options() -> list[MotionOption]:
    """One ``MotionOption`` per field of ``MotionParams``, in declaration order."""
    hints = typing.get_type_hints(MotionParams)
    return [MotionOption(f, _types_of(hints[f.name])) for f in dataclasses.fields(MotionParams)]


def _types_of(hint: Any) -> tuple[type, ...]:
    if isinstance(hint, types.UnionType) or typing.get_origin(hint) is typing.Union:
        return tuple(typing.get_args(hint))
    return (hint,)


def add_motion_arguments(parser: argparse.ArgumentParser, note: str = "") -> None:
    """Add ``--lecture`` and one option per ``MotionParams`` field to ``parser`` (a group whose
    description ends with ``note``)."""
    group = parser.add_argument_group(
        "motion options",
        "the walker's options (MotionParams); an option not given keeps the default shown, or "
        "the lecture's with --lecture" + (f"; {note}" if note else ""),
    )
    group.add_argument(
        "--lecture",
        dest="motion_" + _LECTURE,
        action="store_true",
        help="the lecture's behaviour: every character-controller rule off, the ray from above, "
        "no on-ground re-projection, upright (MotionParams.lecture()); other motion options "
        "apply on top",
    )
    for opt in motion_options():
        if opt.boolean:
            group.add_argument(
                opt.flag,
                dest=opt.dest,
                action=argparse.BooleanOptionalAction,
                default=None,
                help=opt.help(),
            )
        else:
            group.add_argument(
                opt.flag, dest=opt.dest, default=None, metavar=opt.metavar(), help=opt.help()
            )


def motion_changes_from_args(args: argparse.Namespace) -> dict[str, Any]:
    """The motion fields the user gave (API units), by field name; UsageError naming the option."""
    changes: dict[str, Any] = {}
    for opt in motion_options():
        given = getattr(args, opt.dest, None)
        if given is None:
            continue
        changes[opt.name] = bool(given) if opt.boolean else opt.parse(given)
    return changes


def lecture_changes() -> dict[str, Any]:
    """What ``MotionParams.lecture()`` changes against the defaults (to apply on any base)."""
    default, lecture = MotionParams(), MotionParams.lecture()
    return {
        f.name: getattr(lecture, f.name)
        for f in dataclasses.fields(MotionParams)
        if getattr(lecture, f.name) != getattr(default, f.name)
    }


def motion_params_from_args(
    args: argparse.Namespace, base: MotionParams | None = None
) -> MotionParams:
    """``base`` (None: the defaults), switched to the lecture's rules if ``--lecture``, with the
    options the user gave on top; a bad value is a UsageError naming its option."""
    params = MotionParams() if base is None else base
    if getattr(args, "motion_" + _LECTURE, False):
        params = params.replace(**lecture_changes())
    changes = motion_changes_from_args(args)
    try:
        return params.replace(**changes)
    except ParamError as exc:
        raise UsageError(_in_the_options_words(exc, args)) from None


def _in_the_options_words(exc: ParamError, args: argparse.Namespace) -> str:
    """``max_slope: must be in (0, 1.5708] rad, got 1.65806`` → ``--max-slope-deg 95: must be in
    (0, 90] deg`` for the option the user gave (the API's words for a field not given)."""
    for opt in motion_options():
        given = getattr(args, opt.dest, None)
        if opt.name == exc.name and given is not None and not opt.boolean:
            return f"{opt.flag} {given}: {exc.requirement(degrees=opt.degrees)}"
    return str(exc)
