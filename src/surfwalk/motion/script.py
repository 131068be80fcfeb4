"""Key scripts: ``"w 3s, a 0.5s, w 2s, d 1s"`` → timed press / release events.

Grammar. Items are separated by commas or newlines; ``#`` starts a comment to the end of the line.
Each item is ``KEYS DURATION``:

- KEYS: ``w`` (forward), ``s`` (back), ``a`` (left), ``d`` (right), or the action names; several
  held together joined by ``+`` (``w+a``); ``wait`` or ``-`` for a pause with no key held.
- DURATION: a number with ``s`` or ``ms`` (``3s``, ``500ms``, ``0.5 s``), or a bare number of
  seconds. It must be finite and > 0.

Items run one after another from t = 0. A key held in two consecutive items stays held across the
boundary (no release / press in between): ``w 2s, w+a 1s`` is forward for 3 s with left for the
last second. Events at the same time are ordered releases first, then presses.
"""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Literal, NamedTuple

from surfwalk.errors import ScriptError

#: Key → walker action (the lecture's w/s/a/d).
KEY_ACTIONS: dict[str, str] = {"w": "forward", "s": "back", "a": "left", "d": "right"}
#: Spellings of "no key held for this long".
PAUSE_WORDS = frozenset({"wait", "-", "pause"})
#: Milliseconds per second, for the ``ms`` suffix.
MS_PER_S = 1000.0

EventKind = Literal["press", "release"]

_ITEM = re.compile(r"^(?P<keys>\S+)\s+(?P<num>[^\s]+?)\s*(?P<unit>ms|s)?$", re.IGNORECASE)


class ScriptEvent(NamedTuple):
    """One key event: at time ``t`` (s), ``kind`` ("press" | "release") of ``action``."""

    t: float
    kind: EventKind
    action: str


class ScriptItem(NamedTuple):
    """One parsed item: the actions held (empty for a pause) for ``duration`` seconds."""

    actions: frozenset[str]
    duration: float
    text: str


class Script(NamedTuple):
    """A parsed key script: its items, its events in time order, and its total duration (s)."""

    items: tuple[ScriptItem, ...]
    events: tuple[ScriptEvent, ...]
    duration: float


def parse_script(text: str, source: str = "--script") -> Script:
    """Parse script text; ``source`` names it in error messages (an argument or a file name)."""
    items: list[ScriptItem] = []
    number = 0
    for line_no, line in enumerate(text.splitlines(), start=1):
        body = line.split("#", 1)[0]
        for raw in body.split(","):
            chunk = raw.strip()
            if not chunk:
                continue
            number += 1
            where = f"{source}: item {number}"
            if "\n" in text.strip():
                where += f" (line {line_no})"
            items.append(_parse_item(chunk, where))
    if not items:
        raise ScriptError(f"{source}: empty script (expected items like 'w 3s, a 0.5s')")
    return Script(tuple(items), tuple(_events(items)), math.fsum(i.duration for i in items))


def load_script(arg: str) -> Script:
    """The ``--script`` argument: ``@FILE`` reads the script from FILE, anything else is the text."""
    if arg.startswith("@"):
        path = Path(arg[1:])
        if not arg[1:]:
            raise ScriptError("--script: '@' must be followed by a file name")
        try:
            text = path.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
            raise ScriptError(f"--script {path}: cannot read the script file: {reason}") from None
        return parse_script(text, source=str(path))
    return parse_script(arg)


def _parse_item(chunk: str, where: str) -> ScriptItem:
    m = _ITEM.match(chunk)
    if m is None and len(chunk.split()) == 1:
        raise ScriptError(f"{where} {chunk!r}: missing duration (e.g. '{chunk} 1s')")
    if m is None:
        raise ScriptError(
            f"{where} {chunk!r}: expected KEYS DURATION, e.g. 'w 3s', 'w+a 500ms' or 'wait 1s'"
        )
    keys = m["keys"].lower()
    actions: set[str] = set()
    if keys not in PAUSE_WORDS:
        for key in keys.split("+"):
            if key in KEY_ACTIONS:
                actions.add(KEY_ACTIONS[key])
            elif key in KEY_ACTIONS.values():
                actions.add(key)
            else:
                raise ScriptError(
                    f"{where} {chunk!r}: unknown key {key!r} "
                    f"(keys: w, s, a, d, or forward/back/left/right, joined by '+'; 'wait' or '-')"
                )
    try:
        value = float(m["num"])
    except ValueError:
        raise ScriptError(f"{where} {chunk!r}: bad duration {m['num']!r}") from None
    if not math.isfinite(value):
        raise ScriptError(f"{where} {chunk!r}: duration must be finite, got {m['num']!r}")
    if value <= 0.0:
        raise ScriptError(f"{where} {chunk!r}: duration must be > 0, got {m['num']!r}")
    unit = (m["unit"] or "s").lower()
    duration = value / MS_PER_S if unit == "ms" else value
    return ScriptItem(frozenset(actions), duration, chunk)


def _events(items: list[ScriptItem]) -> list[ScriptEvent]:
    events: list[ScriptEvent] = []
    held: frozenset[str] = frozenset()
    t = 0.0
    elapsed: list[float] = []
    for item in items:
        for action in sorted(held - item.actions):
            events.append(ScriptEvent(t, "release", action))
        for action in sorted(item.actions - held):
            events.append(ScriptEvent(t, "press", action))
        held = item.actions
        elapsed.append(item.duration)
        t = math.fsum(elapsed)  # exact sums: "w 0.1s" x 10 ends at 1.0, not 0.9999999999999999
    for action in sorted(held):
        events.append(ScriptEvent(t, "release", action))
    return events
