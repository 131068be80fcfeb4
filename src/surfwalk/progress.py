"""A one-line progress display on stderr, redrawn in place; only on a terminal unless asked.

It never reads the clock: it redraws when the shown percentage changes, so a run of any length
writes at most ``100 / PERCENT_STEP`` updates.
"""

from __future__ import annotations

import sys
from typing import TextIO

#: On a terminal, redraw in place when the percentage done has advanced by at least this much ...
PERCENT_STEP = 1
#: ... elsewhere (a log file, a pipe with --progress), write a new line every this many percent.
LOG_PERCENT_STEP = 10
#: Runs with fewer items than this show no progress at all (they finish at once).
MIN_ITEMS = 200


class Progress:
    """``Progress("driving", stream=sys.stderr)(done, total)`` draws ``driving:  42% (420/1000)``.

    ``enabled=None`` shows it only when ``stream`` is a terminal, redrawn in place; enabled on
    anything else it writes a line every ``LOG_PERCENT_STEP`` percent. Call ``close()`` (or use it
    as a context manager) to end the line.
    """

    def __init__(self, label: str, stream: TextIO | None = None, enabled: bool | None = None):
        self.label = label
        self.stream = sys.stderr if stream is None else stream
        self.tty = _isatty(self.stream)
        self.enabled = self.tty if enabled is None else enabled
        self.step = PERCENT_STEP if self.tty else LOG_PERCENT_STEP
        self._shown = -self.step
        self._drawn = False

    def __call__(self, done: int, total: int) -> None:
        if not self.enabled or total < MIN_ITEMS:
            return
        pct = (100 * done) // total
        if pct == self._shown or (pct - self._shown < self.step and done < total):
            return
        self._shown = pct
        line = f"{self.label}: {pct:3d}% ({done}/{total})"
        self.stream.write(f"\r{line}" if self.tty else f"{line}\n")
        self.stream.flush()
        self._drawn = self.tty

    def close(self) -> None:
        """End the progress line (a newline), if anything was drawn."""
        if self._drawn:
            self.stream.write("\n")
            self.stream.flush()
            self._drawn = False
        self._shown = -self.step

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _isatty(stream: TextIO) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):
        return False
