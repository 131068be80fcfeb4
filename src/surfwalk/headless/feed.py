"""Script feeding: a key script's events in processing order, handed out frame by frame."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from surfwalk.motion.script import Script, ScriptEvent

#: After the script's last release the drive goes on this long (s), so the last interpolation
#: settles and shows in the trajectory.
SETTLE_S = 1.0


def event_order(e: ScriptEvent) -> tuple[float, bool]:
    """Sort key: by time, releases before presses at equal times."""
    return (e.t, e.kind != "release")


def script_events(
    script: Script | Sequence[ScriptEvent], duration: float | None = None
) -> tuple[list[ScriptEvent], float]:
    """The script's events in processing order (``event_order``) and the drive's duration (s):
    ``duration``, or the script's length plus ``SETTLE_S``."""
    events = sorted(script.events if isinstance(script, Script) else script, key=event_order)
    if duration is None:
        length = (
            script.duration
            if isinstance(script, Script)
            else max((e.t for e in events), default=0.0)
        )
        duration = length + SETTLE_S
    return events, duration


def feed_events(target: Any, queue: Sequence[ScriptEvent], k: int, t: float) -> int:
    """Hand ``queue[k:]``'s events with time <= t to ``target.press`` / ``target.release`` (a
    Walker or a Crowd), each with its own time; return the index of the first event not handed."""
    while k < len(queue) and queue[k].t <= t:
        e = queue[k]
        (target.press if e.kind == "press" else target.release)(e.action, e.t)
        k += 1
    return k
