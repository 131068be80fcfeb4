"""Progress bars on stderr for long runs, drawn by tqdm (rate, elapsed time, ETA).

Only on a terminal unless asked; never with ``--quiet`` (the commands pass ``enabled=False``).
On anything that is not a terminal (a log file, a pipe with ``--progress``), each update is its
own line, at most one every ``LOG_PERCENT_STEP`` percent. tqdm reads the wall clock for its
rates: that is display only, nothing of the motion or the drive depends on it.
"""

from __future__ import annotations

import math
import re
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any, TextIO

#: Elsewhere than a terminal (a log, a pipe with --progress), write a line every this many percent.
LOG_PERCENT_STEP = 10
#: Runs with fewer items than this show no progress at all (they finish at once).
MIN_ITEMS = 200
#: A stage (a load, an index build) is shown only when it took at least this long (s).
STAGE_MIN_S = 0.5
#: On a terminal, redraw at most this often (s): tqdm's own default.
TTY_MIN_INTERVAL_S = 0.1


class _Lines:
    """A stream wrapper that turns tqdm's in-place redraws into one line per redraw (a redraw
    at the same count as the line before, as tqdm's close makes, is dropped)."""

    def __init__(self, stream: TextIO) -> None:
        self.stream = stream
        self._last = ""

    def write(self, text: str) -> None:
        line = text.replace("\r", "").replace("\x1b[A", "").strip()
        # label, percentage and n/total, without the bar (its width follows the length of the
        # timings, which ncols leaves it) and without the timings
        count = re.sub(r"\|.*\|", "|", line.split(" [")[0])
        if line and count != self._last:
            self.stream.write(line + "\n")
            self._last = count

    def flush(self) -> None:
        self.stream.flush()


class Progress:
    """``Progress("driving", stream=sys.stderr)(done, total)`` draws a tqdm bar for ``total`` items.

    ``enabled=None`` shows it only when ``stream`` is a terminal; ``unit`` names the items
    (tqdm shows the rate as ``unit/s``). Call ``close()`` (or use it as a context manager) to end
    the bar. Runs of fewer than ``MIN_ITEMS`` items show nothing.
    """

    def __init__(
        self,
        label: str,
        stream: TextIO | None = None,
        enabled: bool | None = None,
        unit: str = "frame",
    ):
        self.label = label
        self.unit = unit
        self.stream = sys.stderr if stream is None else stream
        self.tty = _isatty(self.stream)
        self.enabled = self.tty if enabled is None else enabled
        self._bar: Any = None

    def __call__(self, done: int, total: int) -> None:
        if not self.enabled or total < MIN_ITEMS:
            return
        if self._bar is None or self._bar.total != total:
            self.close()
            self._bar = _bar(self.label, total, self.unit, self.stream, self.tty)
        bar = self._bar
        if done > bar.n:
            before = bar.n
            bar.update(done - before)
            if not self.tty:  # a log: a line at each LOG_PERCENT_STEP, whatever the timing
                step = _log_step(total)
                if done // step > before // step or done == total:
                    bar.refresh()

    def close(self) -> None:
        """End the bar (its last state stays on screen), if one was drawn."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


@contextmanager
def stage(
    label: str,
    stream: TextIO | None = None,
    enabled: bool | None = None,
    min_seconds: float = STAGE_MIN_S,
) -> Iterator[None]:
    """A one-step bar around a long call that reports no progress of its own (a big mesh load,
    an index build): ``label`` and the time it took, shown when it took ``min_seconds`` or more."""
    out = sys.stderr if stream is None else stream
    tty = _isatty(out)
    if not (tty if enabled is None else enabled):
        yield
        return
    bar = _bar(
        label, 1, "step", out, tty, bar_format="{desc}: {elapsed}{postfix}", delay=min_seconds
    )
    try:
        yield
        bar.set_postfix_str("done", refresh=False)
        bar.update(1)
        if not tty and bar.format_dict["elapsed"] >= min_seconds:
            bar.refresh()
    finally:
        bar.close()


def _bar(label: str, total: int, unit: str, stream: TextIO, tty: bool, **options: Any) -> Any:
    from tqdm import tqdm

    if tty:
        return tqdm(
            total=total,
            desc=label,
            unit=unit,
            file=stream,
            mininterval=TTY_MIN_INTERVAL_S,
            dynamic_ncols=True,
            **options,
        )
    # In a log the caller refreshes at each step; tqdm's own timed redraws (and its monitor
    # thread's, after maxinterval) are switched off, so the lines do not depend on the clock.
    return tqdm(
        total=total,
        desc=label,
        unit=unit,
        file=_Lines(stream),
        ncols=80,
        mininterval=math.inf,
        maxinterval=math.inf,
        **options,
    )


def _log_step(total: int) -> int:
    """Items per LOG_PERCENT_STEP percent of ``total`` (at least 1)."""
    return max(1, total * LOG_PERCENT_STEP // 100)


def _isatty(stream: TextIO) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):
        return False
