"""The lab's logic without a window (surfwalk.viewer.lab, the plots' geometry)."""

from __future__ import annotations

import math

import moderngl
import numpy as np
import pytest

import surfwalk as sw
from surfwalk.viewer import lab
from surfwalk.viewer.plot_lines import nice_ceiling
from surfwalk.viewer.plots import VERTEX_FLOATS, layout, plot_vertices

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
    slow, fast = lab.Probe(), lab.Probe()
    for i in range(600):  # 10 s at 60 Hz: only the last HISTORY_S seconds are kept in view
        slow.speed_m_s, slow.lag_m, slow.v, slow.height_m = i % 7, 0.5, (i % 5) / 5, 1.0
        fast.speed_m_s, fast.lag_m, fast.v, fast.height_m = 2.0, 0.5, 0.5, math.nan
        h.add(i / 60.0, [slow, fast])
        h.add_frame(i / 60.0, 1 / 60.0)
    now = 599 / 60.0
    t, _ = h.series(0, 1, now)  # 300 samples in 5 s: one point per bin
    assert t.min() >= now - lab.HISTORY_S and np.all(np.diff(t) > 0)
    assert lab.HISTORY_BINS - 1 <= len(t) <= lab.HISTORY_BINS + 1
    t_v, _ = h.series(0, 0, now)  # fewer samples than bins in 1 s: every one kept
    assert t_v.min() >= now - lab.V_HISTORY_S and len(t_v) == round(lab.V_HISTORY_S * 60) + 1
    assert len(h.series(1, 3, now)[0]) == 0  # no height: no points
    red, green = (1.0, 0.0, 0.0), (0.0, 1.0, 0.0)
    rects = layout((1280, 720))
    lines = plot_vertices(h, [red, green], now, rects)
    segments = lines.segment_vertices()
    assert segments.shape[1:] == (2, VERTEX_FLOATS)
    for seg in segments:  # both ends of every segment in one plot's rectangle
        inside = [
            r
            for r in rects
            if np.all(seg[:, 0] >= r.left - 1e-3) and np.all(seg[:, 0] <= r.left + r.width + 1e-3)
            and np.all(seg[:, 1] >= r.top - 1e-3) and np.all(seg[:, 1] <= r.top + r.height + 1e-3)
        ]  # fmt: skip
        assert len(inside) == 1
    # The red walker's speed line: its points, one segment fewer, in the speed plot.
    speed = rects[1]
    in_speed = (segments[:, 0, 1] >= speed.top) & (segments[:, 0, 1] <= speed.top + speed.height)
    is_red = np.all(segments[:, 0, 2:5] == red, axis=1)
    assert np.count_nonzero(in_speed & is_red) == len(t) - 1
    # The green walker has no height line; the frame time is drawn in white.
    height = rects[3]
    in_height = (segments[:, 0, 1] >= height.top) & (
        segments[:, 0, 1] <= height.top + height.height
    )
    assert np.count_nonzero(in_height & np.all(segments[:, 0, 2:5] == green, axis=1)) == 0
    assert np.any(np.all(segments[:, 0, 2:5] == (1.0, 1.0, 1.0), axis=1))
    assert lines.ranges[1] == (0.0, 10.0)  # speeds up to 6 m/s: the axis to 10
    assert lines.ranges[0] == (0.0, 1.0)


def test_history_keeps_each_bins_largest_sample_at_its_time_and_nice_ceilings() -> None:
    h = lab.History(1)
    probe = lab.Probe()
    for i in range(1000):  # 10 s at 100 Hz, one 9 m/s spike at 7.37 s
        probe.speed_m_s = 9.0 if i == 737 else 1.0 + 0.001 * i
        h.add(i / 100.0, [probe])
    t, v = h.series(0, 1, 9.99)
    assert v.max() == 9.0 and t[np.argmax(v)] == 7.37
    bins = np.floor(t / (lab.HISTORY_S / lab.HISTORY_BINS))
    assert len(np.unique(bins)) == len(t) and np.all(np.diff(t) > 0)  # one point per bin
    others = v != 9.0  # each the last sample of its bin: the largest of a rising speed
    last_of_bin = np.floor((t[others] + 0.01) / (lab.HISTORY_S / lab.HISTORY_BINS)) != bins[others]
    assert np.all(last_of_bin[:-1])
    assert [nice_ceiling(x) for x in (0.07, 1.0, 1.01, 3.0, 7.5, 120.0)] == [
        0.1, 1.0, 2.0, 5.0, 10.0, 200.0,
    ]  # fmt: skip
    assert math.isclose(nice_ceiling(0.0), 1.0)


def test_name_tags_stand_over_their_point_else_hang_under_it_and_never_overlap(
    gl_ctx: moderngl.Context,
) -> None:
    from surfwalk.viewer.hud import Colored, Hud, Tag

    size = (400, 300)
    fbo = gl_ctx.simple_framebuffer(size)
    fbo.use()
    hud = Hud(gl_ctx)
    red, green, blue = (255, 0, 0), (0, 255, 0), (0, 0, 255)
    # Three tags at one point: the first over it, the second under it, the third left out.
    hud.set_tags([Tag((Colored("aaaa", c),), 200.0, 150.0, 170.0) for c in (red, green, blue)])
    fbo.clear(0.0, 0.0, 0.0, 1.0)
    hud.draw(size)
    image = np.frombuffer(fbo.read(components=3), np.uint8).reshape(size[1], size[0], 3)[::-1]

    def rows_of(rgb: tuple[int, int, int]) -> np.ndarray:
        close = np.all(np.abs(image.astype(int) - rgb) <= 40, axis=-1)
        return np.flatnonzero(close.any(axis=1))

    assert len(rows_of(red)) and rows_of(red).max() < 150  # over the point
    assert len(rows_of(green)) and rows_of(green).min() >= 170  # under it
    assert len(rows_of(blue)) == 0  # no room left: not drawn over the others
    # A tag that would cover a panel (here the plots' area, as LabView passes it) goes under it.
    hud.set_labels([], covered=[(0.0, 0.0, 400.0, 150.0)])
    hud.set_tags([Tag((Colored("aaaa", red),), 200.0, 150.0, 170.0)])
    fbo.clear(0.0, 0.0, 0.0, 1.0)
    hud.draw(size)
    image = np.frombuffer(fbo.read(components=3), np.uint8).reshape(size[1], size[0], 3)[::-1]
    assert rows_of(red).min() >= 170
    hud.release()
    fbo.release()
