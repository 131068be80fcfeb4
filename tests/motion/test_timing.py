"""KeyRepeat, events_between, FpsMeter, Clock — with hand-computed times, fake clocks, no sleeping."""

from __future__ import annotations

import math

import numpy as np
import pytest

from surfwalk.errors import UsageError
from surfwalk.motion.timing import Clock, FpsMeter, KeyRepeat, events_between


def test_one_second_at_12_hz_is_12_events_starting_at_the_press() -> None:
    ev = events_between(0.0, 1.0, 12.0)
    assert len(ev) == 12
    np.testing.assert_allclose(ev, np.arange(12) / 12.0, rtol=0, atol=1e-15)
    assert ev[0] == 0.0


def test_events_are_strictly_before_the_release() -> None:
    # 0.25 s at 12 Hz: 0, 1/12, 2/12 (3/12 = 0.25 is the release instant: not emitted).
    assert len(events_between(0.0, 0.25, 12.0)) == 3
    assert len(events_between(0.0, 0.2500001, 12.0)) == 4
    np.testing.assert_allclose(events_between(2.0, 2.3, 10.0), [2.0, 2.1, 2.2], atol=1e-12)


def test_a_tap_is_one_event() -> None:
    assert events_between(3.0, 3.0, 12.0).tolist() == [3.0]


def test_bad_rate_is_a_usage_error() -> None:
    for bad in (0.0, -1.0, math.nan, math.inf):
        with pytest.raises(UsageError, match="event_rate"):
            KeyRepeat(bad)


def test_pop_until_gives_each_event_once_with_its_own_time_whatever_the_polling() -> None:
    k = KeyRepeat(12.0)
    k.press(0.5)
    got: list[float] = []
    for t in (0.4, 0.5, 0.51, 0.6, 0.6, 0.9):  # irregular polling, a repeat, one before the press
        got += k.pop_until(t)
    k.release(1.0)
    got += k.pop_until(100.0)
    expected = events_between(0.5, 1.0, 12.0)
    assert len(got) == 6
    np.testing.assert_array_equal(got, expected)  # the exact same formula: bit-identical times
    assert k.pop_until(200.0) == []
    assert not k.held


def test_hitch_catches_up_exactly_without_a_burst_beyond_the_hold() -> None:
    k = KeyRepeat(12.0)
    k.press(0.0)
    first = k.pop_until(0.0)
    after_hitch = k.pop_until(5.0)
    assert first == [0.0]
    # events at k/12 for k = 1..60 (60/12 = 5.0 is <= 5.0): exactly those, no more
    assert len(after_hitch) == 60
    assert after_hitch[-1] == 5.0


def test_release_before_polling_still_delivers_the_held_events_and_then_stops() -> None:
    k = KeyRepeat(12.0)
    k.press(0.0)
    k.release(0.5)
    assert len(k.pop_until(10.0)) == 6  # 0 .. 5/12
    assert k.next_event_time() == math.inf


def test_second_press_while_held_is_ignored_and_a_new_hold_restarts_the_phase() -> None:
    k = KeyRepeat(10.0)
    k.press(0.0)
    k.press(0.05)  # OS auto-repeat: ignored
    k.release(0.25)
    k.press(0.32)
    k.release(0.45)
    got = k.pop_until(1.0)
    np.testing.assert_allclose(got, [0.0, 0.1, 0.2, 0.32, 0.42], atol=1e-12)


def test_next_event_time() -> None:
    k = KeyRepeat(4.0)
    assert k.next_event_time() == math.inf
    k.press(1.0)
    assert k.next_event_time() == 1.0
    k.pop_until(1.0)
    assert k.next_event_time() == 1.25


def test_fps_meter_over_its_window() -> None:
    m = FpsMeter(window_s=1.0)
    assert m.fps == 0.0
    for i in range(121):  # 2 s at 60 fps
        m.tick(i / 60.0)
    assert m.fps == pytest.approx(60.0, rel=1e-9)
    assert m.last_frame_time == pytest.approx(1 / 60.0, rel=1e-9)
    # slow down to 20 fps: after a full window only the slow frames count
    for i in range(1, 41):
        m.tick(2.0 + i / 20.0)
    assert m.fps == pytest.approx(20.0, rel=1e-9)
    assert m.last_frame_time == pytest.approx(0.05, rel=1e-9)


def test_fps_meter_ignores_time_going_backwards() -> None:
    m = FpsMeter(0.5)
    m.tick(1.0)
    m.tick(1.1)
    m.tick(0.9)
    assert m.last_frame_time == pytest.approx(0.1)
    assert m.fps == pytest.approx(10.0)


def test_clock_reads_only_its_injected_time_function() -> None:
    now = [100.0]
    c = Clock(time_fn=lambda: now[0])
    assert c.now() == 0.0
    now[0] = 102.5
    assert c.now() == 2.5
