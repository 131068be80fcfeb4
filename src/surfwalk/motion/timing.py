"""Timing: key repeat at a fixed event rate, a frame-rate meter, and the one wall clock.

Time is always an argument here (seconds, float). Only :class:`Clock` reads the wall clock, and its
time function is injectable, so a whole session replays exactly in tests.

The lecture: while a key is held the program receives key events at a constant rate (12 per
second), independent of the frame rate (60 per second). :class:`KeyRepeat` produces those events
itself from press/release times, so the rate does not depend on the operating system's repeat.
"""

from __future__ import annotations

import math
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from surfwalk.errors import UsageError

#: Length of the window over which :class:`FpsMeter` averages (seconds).
FPS_WINDOW_S = 1.0


def _check_rate(event_rate_hz: float) -> float:
    rate = float(event_rate_hz)
    if not (math.isfinite(rate) and rate > 0.0):
        raise UsageError(f"event_rate: must be a positive number of events per second, got {rate}")
    return rate


def event_time(t_press: float, k: int, event_rate_hz: float) -> float:
    """Time of the k-th event (k = 0 at the press) of a key pressed at ``t_press``: t_press + k/rate.

    Every event time is computed by this one formula, so scripts, walkers and crowds agree to the bit.
    """
    return t_press + k / event_rate_hz


def events_between(t_press: float, t_release: float, event_rate_hz: float) -> NDArray[np.float64]:
    """The event times of a key held from ``t_press`` to ``t_release`` (seconds).

    The first event is at the press; then one every 1/rate while the key is still down: the times
    t_press + k/rate that are strictly before t_release. A key held from 0 to 1.0 s at 12 Hz gives
    the 12 events 0, 1/12, ..., 11/12 (the 13th would fall at the release and is not emitted).
    A press always yields its first event, even when released at the same instant (a tap is one
    step).
    """
    rate = _check_rate(event_rate_hz)
    end = _hold_end(t_press, t_release)
    n_max = math.ceil((end - t_press) * rate) + 1
    times = [event_time(t_press, k, rate) for k in range(n_max)]
    return np.array([t for t in times if t < end], dtype=np.float64)


def _hold_end(t_press: float, t_release: float) -> float:
    """The effective release time: never before just after the press (so the press event counts)."""
    return max(float(t_release), math.nextafter(float(t_press), math.inf))


@dataclass
class _Hold:
    t_press: float
    t_release: float | None  # None while the key is down
    k: int = 0  # index of the next event to emit

    def next_time(self, rate: float) -> float:
        return event_time(self.t_press, self.k, rate)

    def ended_before(self, te: float) -> bool:
        return self.t_release is not None and te >= self.t_release


class KeyRepeat:
    """Turns press/release times of one key into key events at ``event_rate_hz``.

    ``press(t)`` starts a hold (a press while already held is ignored, like an OS auto-repeat);
    ``release(t)`` ends it. ``pop_until(t)`` returns, in order, every event time <= t not returned
    before — each event carries its own exact time t_press + k/rate, whenever pop_until is called.
    A key held through a long hitch yields exactly the events it would have had (bounded by
    duration·rate); holds that ended before their events were popped still deliver them.
    """

    def __init__(self, event_rate_hz: float) -> None:
        self.event_rate_hz = _check_rate(event_rate_hz)
        self._holds: deque[_Hold] = deque()

    @property
    def held(self) -> bool:
        """True while the key is down (pressed and not yet released)."""
        return bool(self._holds) and self._holds[-1].t_release is None

    def press(self, t: float) -> None:
        """The key went down at time t (s)."""
        if not self.held:
            self._holds.append(_Hold(float(t), None))

    def release(self, t: float) -> None:
        """The key went up at time t (s); events at or after t are not emitted."""
        if self.held:
            hold = self._holds[-1]
            # A release at or before the press (a tap, or clock noise) still keeps the press event.
            hold.t_release = _hold_end(hold.t_press, t)

    def reset(self) -> None:
        """Forget every hold (the key is up, no events pending)."""
        self._holds.clear()

    def pop_until(self, t: float) -> list[float]:
        """Event times <= t (s) not returned before, in increasing order."""
        out: list[float] = []
        rate = self.event_rate_hz
        while self._holds:
            hold = self._holds[0]
            te = hold.next_time(rate)
            while te <= t and not hold.ended_before(te):
                out.append(te)
                hold.k += 1
                te = hold.next_time(rate)
            if hold.ended_before(te):
                self._holds.popleft()
                continue
            break
        return out

    def next_event_time(self) -> float:
        """Time (s) of the next event that will be emitted; math.inf when none is pending."""
        for hold in self._holds:
            te = hold.next_time(self.event_rate_hz)
            if not hold.ended_before(te):
                return te
        return math.inf


class FpsMeter:
    """Frames per second over a sliding window: call ``tick(t)`` once per frame.

    ``fps`` is (frames in the window − 1) / (time they span); ``last_frame_time`` is the time between
    the last two ticks (s). Both are 0.0 until there are two ticks.
    """

    def __init__(self, window_s: float = FPS_WINDOW_S) -> None:
        if not (math.isfinite(window_s) and window_s > 0.0):
            raise UsageError(f"window_s: must be a positive number of seconds, got {window_s}")
        self.window_s = float(window_s)
        self._times: deque[float] = deque()
        self.last_frame_time = 0.0

    def tick(self, t: float) -> None:
        """A frame was shown at time t (s). A time before the previous tick is ignored."""
        t = float(t)
        if self._times and t < self._times[-1]:
            return
        if self._times:
            self.last_frame_time = t - self._times[-1]
        self._times.append(t)
        while len(self._times) > 2 and t - self._times[0] > self.window_s:
            self._times.popleft()

    @property
    def fps(self) -> float:
        """Mean frame rate (1/s) over the window."""
        if len(self._times) < 2:
            return 0.0
        span = self._times[-1] - self._times[0]
        return (len(self._times) - 1) / span if span > 0.0 else 0.0


class Clock:
    """The application's one wall clock: seconds since it was made, from an injectable time function.

    ``Clock(time_fn=fake)`` lets tests drive time by hand; the default reads time.perf_counter.
    """

    def __init__(self, time_fn: Callable[[], float] = time.perf_counter) -> None:
        self._time_fn = time_fn
        self._t0 = float(time_fn())

    def now(self) -> float:
        """Seconds since the clock was made."""
        return float(self._time_fn()) - self._t0
