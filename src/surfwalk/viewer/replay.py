"""``surfwalk view --replay FILE``: a ``--record`` file played back in the window, exactly.

Each recorded frame gives the events that arrived for it (their own times) and the times the
walkers were updated at (``updates``, or the frame time ``t``); the replay hands the same events
to the app and updates at the same times, so the walker retraces the recorded positions (within
float64 rounding: the same operations in the same order). The first line carries the session
(``terrain``, ``start``, ``params``): the replay starts from it unless the user overrides it.
Frames are shown at the recorded pace (each waits until its recorded time since the first). The
file is read and checked by ``surfwalk.motion.recording.load_recording``, as for
``surfwalk drive --replay``.
"""

from __future__ import annotations

from typing import Any

from surfwalk.viewer import input as keys

#: Commands a replay does not repeat: it would write files or close the window.
NOT_REPLAYED = (keys.SCREENSHOT, keys.QUIT)


def frame_events(frame: dict[str, Any]) -> list[keys.KeyEvent]:
    """The frame's events to replay (not screenshots or quit)."""
    out = []
    for e in frame.get("events", []):
        if e["command"] in NOT_REPLAYED:
            continue
        out.append(keys.KeyEvent(float(e["t"]), e["command"], e["kind"], f"replay:{e['key']}"))
    return out


def frame_updates(frame: dict[str, Any]) -> list[float]:
    """The times (s) the walkers were updated at in this frame."""
    updates = frame.get("updates")
    return [float(frame["t"])] if updates is None else [float(u) for u in updates]


class ReplayPlayer:
    """The recorded frames one by one; ``done`` after the last."""

    def __init__(self, frames: list[dict[str, Any]]) -> None:
        self.frames = frames
        self.t0 = float(frames[0]["t"])
        self._next = 0

    @property
    def done(self) -> bool:
        return self._next >= len(self.frames)

    def next_frame(self) -> dict[str, Any]:
        """The next recorded frame."""
        frame = self.frames[self._next]
        self._next += 1
        return frame
