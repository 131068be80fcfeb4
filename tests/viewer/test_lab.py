"""The lab's logic without a window (surfwalk.viewer.lab, the plots' geometry)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import surfwalk as sw
from surfwalk.viewer import lab
from surfwalk.viewer.plots import _decimate, layout, nice_ceiling, plot_vertices

STEP_M, RATE_HZ = 0.5, 12.0


def _flat() -> sw.Surface:
    return sw.Surface.from_heightmap(np.zeros((81, 81)), cell_size=2.0, origin=(-80.0, -80.0))


def test_sim_rate_gives_the_simulated_frames_due_by_each_displayed_frame() -> None:
    sim = lab.SimRate(30.0)
    due = [u for i in range(61) for u in sim.times(i / 60.0)]  # 1 s of 60 Hz display frames
    np.testing.assert_allclose(due, np.arange(31) / 30.0, atol=1e-12)
    sim.set_rate(240.0)
    due = [u for i in range(61) for u in sim.times(1.0 + i / 60.0)]
    assert len(due) == 241 and np.allclose(np.diff(due), 1 / 240.0)
    assert lab.SimRate(0.0).times(0.37) == [0.37]  # the display's own rate
    sim.set_rate(lab.JITTER)
    due = [u for i in range(600) for u in sim.times(i / 60.0)]
    gaps = np.diff(due)
    lo, hi = lab.JITTER_INTERVAL_S
    assert gaps.min() >= lo - 1e-12 and gaps.max() <= hi + 1e-12 and np.std(gaps) > 1e-3
    # Keys [ and ]: through SIM_RATES, stopping at the ends.
    sim.set_rate(0.0)
    assert [sim.step(+1) for _ in range(8)] == [*lab.SIM_RATES[1:], lab.JITTER, lab.JITTER]
    assert sim.step(-1) == 240.0


def _compare_after_w(sim_fps: float, seconds: float) -> lab.CompareSet:
    s = _flat()
    c = lab.CompareSet(s, (0.0, 0.0, 0.0), sw.MotionParams(), lab.parse_compare("all"))
    for w in c.walkers:
        w.press("forward", 0.0)
        w.release("forward", 2.0)
    sim = lab.SimRate(sim_fps)
    for i in range(round(seconds * 60) + 1):  # 60 Hz display
        for t in sim.times(i / 60.0):
            c.update(t)
    return c


def test_frame_counted_modes_depend_on_the_simulated_rate_and_time_based_do_not() -> None:
    slow, fast = _compare_after_w(30.0, 1.0), _compare_after_w(144.0, 1.0)
    labels = slow.labels
    lags = {k: (slow.probes[i].lag_m, fast.probes[i].lag_m) for i, k in enumerate(labels)}
    # time-based: the pose at a time is the same whatever the frame rate
    for k in ("linear", "exponential", "none"):
        a, b = (slow.walkers[labels.index(k)], fast.walkers[labels.index(k)])
        np.testing.assert_allclose(a.position, b.position, atol=1e-9)
    # frame-counted (the lecture's v = i·12/60 and 8 % per frame): slower at 30 Hz, so it lags more
    for k in ("linear-per-frame", "exponential-per-frame"):
        assert lags[k][0] > lags[k][1] + 0.1, (k, lags[k])
    # Every walker's target is the same (the keys are one set): the events at k/12 s up to the
    # last update at 1 s, k = 0 .. 12, each 0.5 m.
    for w in slow.walkers:
        assert w.target_position[0] == pytest.approx(13 * STEP_M)


def test_probe_measures_speed_lag_and_the_split_fraction() -> None:
    s = _flat()
    w = sw.Walker(s, start=(0.0, 0.0, 0.0), params=sw.MotionParams(mode="linear"))
    probe = lab.Probe()
    w.press("forward", 0.0)
    for i in range(31):  # 0.5 s at 60 Hz
        t = i / 60.0
        w.update(t)
        probe.update(w, t)
    # time-based linear: 0.5 m per 1/12 s = 6 m/s; at t = 0.5 s an event just started (v ≈ 0)
    assert probe.speed_m_s == pytest.approx(STEP_M * RATE_HZ, rel=1e-9)
    assert probe.lag_m == pytest.approx(STEP_M, abs=1e-9)
    w.update(0.5 + 1 / 48)  # a quarter of the way to the next event
    probe.update(w, 0.5 + 1 / 48)
    assert probe.v == pytest.approx(0.25, abs=1e-9)  # a quarter of the 1/12 s split
    assert probe.height_m == pytest.approx(1.0)


def test_parse_compare() -> None:
    assert lab.parse_compare(None) == [(m, bool(p)) for m, p in sw.MODES]
    assert lab.parse_compare("linear, linear-per-frame") == [("linear", False), ("linear", True)]
    with pytest.raises(sw.UsageError, match="unknown mode 'fast'"):
        lab.parse_compare("linear,fast")
    with pytest.raises(sw.UsageError, match="--sim-fps"):
        lab.check_sim_rate(50.0)


def test_history_window_and_plot_lines_land_in_their_rectangles() -> None:
    h = lab.History(2)
    probe = lab.Probe()
    for i in range(600):  # 10 s at 60 Hz: only the last HISTORY_S seconds are kept in view
        probe.speed_m_s, probe.lag_m, probe.v, probe.height_m = i % 7, 0.5, (i % 5) / 5, 1.0
        h.add(0, i / 60.0, probe)
        h.add(1, i / 60.0, probe)
        h.add_frame(i / 60.0, 1 / 60.0)
    now = 599 / 60.0
    t, _ = h.series(0, 1, now)
    assert t.min() >= now - lab.HISTORY_S and len(t) == round(lab.HISTORY_S * 60) + 1
    t_v, _ = h.series(0, 0, now)
    assert t_v.min() >= now - lab.V_HISTORY_S
    rects = layout((1280, 720))
    lines = plot_vertices(h, [(1.0, 0.0, 0.0), (0.0, 1.0, 0.0)], now, rects)
    assert len(lines.lines) == 2 * 4 + 1  # two walkers' four series, and the frame time
    for first, count, _ in lines.lines:
        pts = lines.vertices[first : first + count]
        inside = [
            r
            for r in rects
            if np.all(pts[:, 0] >= r.left - 1e-3) and np.all(pts[:, 0] <= r.left + r.width + 1e-3)
            and np.all(pts[:, 1] >= r.top - 1e-3) and np.all(pts[:, 1] <= r.top + r.height + 1e-3)
        ]  # fmt: skip
        assert len(inside) >= 1
    assert lines.ranges[1] == (0.0, 10.0)  # speeds up to 6 m/s: the axis to 10
    assert lines.ranges[0] == (0.0, 1.0)


def test_decimation_keeps_each_bins_largest_sample_and_nice_ceilings() -> None:
    t = np.arange(1000) / 100.0
    v = np.zeros(1000)
    v[337] = 9.0  # a one-sample spike
    tb, vb = _decimate(t, v, 0.0, 10.0, 100)
    assert len(tb) == 100 and vb.max() == 9.0 and np.all(np.diff(tb) > 0)
    assert [nice_ceiling(x) for x in (0.07, 1.0, 1.01, 3.0, 7.5, 120.0)] == [
        0.1, 1.0, 2.0, 5.0, 10.0, 200.0,
    ]  # fmt: skip
    assert math.isclose(nice_ceiling(0.0), 1.0)
