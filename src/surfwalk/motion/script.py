"""Key scripts: ``"w 3s, a 0.5s, w 2s, d 1s"`` → timed press / release events.

Grammar. Items are separated by commas or newlines; ``#`` starts a comment to the end of the line.
Each item is ``KEYS DURATION``:

- KEYS: ``w`` (forward), ``s`` (back), ``a`` (left), ``d`` (right), or the action names; several
  held together joined by ``+`` (``w+a``); ``wait`` or ``-`` for a pause with no key held.
- DURATION: a number with ``s`` or ``ms`` (``3s``, ``500ms``, ``0.5 s``), or a bare number of
  seconds. It must be > 0 and at most ``MAX_DURATION_S`` (one day), as must the whole script.

Items run one after another from t = 0. A key held in two consecutive items stays held across the
boundary (no release / press in between): ``w 2s, w+a 1s`` is forward for 3 s with left for the
last second. Events at the same time are ordered releases first, then presses. Event times are
the exactly rounded sums of the durations before them (``w 0.1s`` ten times ends at 1.0), and
parsing takes time linear in the script's length.

``--script @FILE`` reads a regular file of at most ``MAX_SCRIPT_BYTES``; a FIFO, device or
directory is refused (reading one could block forever or never end).
"""

from __future__ import annotations

import contextlib
import gc
import math
import re
from collections.abc import Iterator
from pathlib import Path
from typing import Literal, NamedTuple

from surfwalk.errors import ScriptError
from surfwalk.inputs import read_text

#: Key → walker action (the lecture's w/s/a/d).
KEY_ACTIONS: dict[str, str] = {"w": "forward", "s": "back", "a": "left", "d": "right"}
#: Spellings of "no key held for this long".
PAUSE_WORDS = frozenset({"wait", "-", "pause"})
#: Milliseconds per second, for the ``ms`` suffix.
MS_PER_S = 1000.0
#: Longest item and longest whole script (s): one day. A longer run is a loop around surfwalk.
MAX_DURATION_S = 86_400.0
#: Largest script file read by ``@FILE`` (bytes): 16 MiB, some two million items.
MAX_SCRIPT_BYTES = 16 * 1024 * 1024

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
    with _no_cyclic_gc():
        return _parse(text, source)


def _parse(text: str, source: str) -> Script:
    items: list[ScriptItem] = []
    parsed: dict[str, ScriptItem] = {}  # a repeated item is parsed once (items are immutable)
    number = 0
    several_lines = "\n" in text.strip()
    for line_no, line in enumerate(text.splitlines(), start=1):
        body = line.split("#", 1)[0]
        for raw in body.split(","):
            chunk = raw.strip()
            if not chunk:
                continue
            number += 1
            item = parsed.get(chunk)
            if item is None:
                where = f"{source}: item {number}"
                if several_lines:
                    where += f" (line {line_no})"
                item = parsed[chunk] = _parse_item(chunk, where)
            items.append(item)
    if not items:
        raise ScriptError(f"{source}: empty script (expected items like 'w 3s, a 0.5s')")
    duration = math.fsum(i.duration for i in items)
    if duration > MAX_DURATION_S:
        raise ScriptError(
            f"{source}: lasts {duration:g} s, longer than the maximum {MAX_DURATION_S:g} s (one day)"
        )
    return Script(tuple(items), tuple(_events(items)), duration)


def load_script(arg: str) -> Script:
    """The ``--script`` argument: ``@FILE`` reads the script from FILE, anything else is the text."""
    if arg.startswith("@"):
        if not arg[1:]:
            raise ScriptError("--script: '@' must be followed by a file name")
        path = Path(arg[1:])
        return parse_script(_read_script_file(path), source=str(path))
    return parse_script(arg)


def _read_script_file(path: Path) -> str:
    """The text of a regular script file, checked before reading (never blocks on a FIFO)."""
    what = f"--script {path}: cannot read the script file"

    def fits(size: int) -> None:
        if size > MAX_SCRIPT_BYTES:
            raise ScriptError(
                f"{what}: {size:,} bytes, more than the maximum {MAX_SCRIPT_BYTES:,} "
                "(MAX_SCRIPT_BYTES in surfwalk.motion.script)"
            )

    return read_text(path, what, fits, ScriptError)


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
    if duration > MAX_DURATION_S:
        raise ScriptError(
            f"{where} {chunk!r}: duration must be at most {MAX_DURATION_S:g} s (one day)"
        )
    return ScriptItem(frozenset(actions), duration, chunk)


def _events(items: list[ScriptItem]) -> list[ScriptEvent]:
    events: list[ScriptEvent] = []
    held: frozenset[str] = frozenset()
    t = 0.0
    elapsed = _RunningSum()
    for item in items:
        if item.actions != held:
            for action in sorted(held - item.actions):
                events.append(ScriptEvent(t, "release", action))
            for action in sorted(item.actions - held):
                events.append(ScriptEvent(t, "press", action))
            held = item.actions
        t = elapsed.add(item.duration)  # exact: "w 0.1s" x 10 ends at 1.0, not 0.9999999999999999
    for action in sorted(held):
        events.append(ScriptEvent(t, "release", action))
    return events


@contextlib.contextmanager
def _no_cyclic_gc() -> Iterator[None]:
    """Pause the cyclic garbage collector: a parse makes only acyclic tuples and strings, and
    the collector's passes over them (hundreds of thousands for a 1 MB script) took more than
    half of the parse."""
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was_enabled:
            gc.enable()


class _RunningSum:
    """``math.fsum`` of the values added so far, in O(1) per value (not O(n): fsum of a prefix).

    Keeps the sum as a short list of non-overlapping partials (Shewchuk's algorithm, the recipe
    ``math.fsum`` implements; the list holds one or two floats for durations like these).
    """

    def __init__(self) -> None:
        self._partials: list[float] = []

    def add(self, x: float) -> float:
        """Add ``x``; the correctly rounded sum of everything added."""
        i = 0
        for y in self._partials:
            if abs(x) < abs(y):
                x, y = y, x
            hi = x + y
            lo = y - (hi - x)
            if lo:
                self._partials[i] = lo
                i += 1
            x = hi
        self._partials[i:] = [x]
        return math.fsum(self._partials)
