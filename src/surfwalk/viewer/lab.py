"""The lecture as a lab: compared walkers, a simulated frame rate, and the plots' history.

No OpenGL here (viewer/ghosts.py and viewer/plots.py draw what this module computes), so it is
tested without a window.

* ``CompareSet``: one walker per (mode, per_frame) pair, all driven by the same keys, overlaid on
  the main walker's start (or side by side), each with a colour; per walker the lag behind its
  target (m), its speed (m/s) and the lecture's split fraction v of the current key event.
* ``SimRate``: the walkers are stepped at a simulated frame rate (15, 30, 60, 144, 240 Hz or
  jittered) instead of once per displayed frame: each displayed frame runs the simulated frames
  due by its time, so the frame-counted modes speed up and slow down as the lecture warns while
  the time-based ones do not.
* ``History``: the last few seconds of each walker's v, speed, lag and height over ground, and of
  the frame time, as the plots draw them: the largest sample of each time bin (HISTORY_BINS per
  window), kept in fixed ring buffers as the samples come (nothing grows or is re-binned per frame).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numba
import numpy as np
from numpy.typing import NDArray

from surfwalk.errors import UsageError
from surfwalk.motion import Walker
from surfwalk.motion.modes import ALL, ModePair, mode_label, parse_modes
from surfwalk.motion.params import MotionParams
from surfwalk.pose import quat_angle

Vec = NDArray[np.float64]

#: The simulated frame rates keys [ and ] step through (Hz); 0 is "the display's own rate" and
#: JITTER a rate that varies per frame.
JITTER = "jitter"
SIM_RATES: tuple[float | str, ...] = (0.0, 15.0, 30.0, 60.0, 144.0, 240.0, JITTER)
#: The jittered rate: frame intervals uniform in this range (s): 30-120 Hz, 60 Hz on average.
JITTER_INTERVAL_S = (1.0 / 120.0, 1.0 / 40.0)
#: Seed of the jittered intervals (a run replays the same jitter).
JITTER_SEED = 8
#: At most this many simulated frames run in one displayed frame (after a stall the rest are
#: dropped and the schedule restarts, as a game loop caps its catch-up steps).
MAX_SIM_FRAMES_PER_FRAME = 64
#: Colours (RGB 0..1) of the compared walkers, by mode label: distinct on green and sky.
COMPARE_RGB: dict[str, tuple[float, float, float]] = {
    "none": (0.95, 0.95, 0.95),
    "linear-per-frame": (0.20, 0.45, 1.00),
    "linear": (0.10, 0.90, 0.95),
    "exponential-per-frame": (0.95, 0.30, 0.90),
    "exponential": (1.00, 0.72, 0.10),
}
#: Side by side: compared walkers stand this many walker heights apart, across the heading.
SIDE_SPACING_HEIGHTS = 3.0
#: Seconds of history the plots show (v: a few key events, so each split's shape shows), and the
#: points per line: the window is cut into this many time bins, each keeping its largest sample
#: (so spikes of speed, lag and frame time stay visible): one per 3 pixels of a 330-pixel plot (a
#: software rasteriser pays per line segment).
HISTORY_S = 5.0
V_HISTORY_S = 1.0
HISTORY_BINS = 110


def parse_compare(text: str | None) -> list[ModePair]:
    """``--compare`` [LABELS]: None or "all" → every pair of MODES; else comma-separated labels."""
    return parse_modes(ALL if text is None else text, "--compare")


def sim_rate_label(rate: float | str) -> str:
    """'display', '144 Hz', 'jitter 40-120 Hz'."""
    if rate == JITTER:
        lo, hi = JITTER_INTERVAL_S
        return f"jitter {1.0 / hi:.0f}-{1.0 / lo:.0f} Hz"
    return "display" if rate == 0.0 else f"{float(rate):g} Hz"


def check_sim_rate(rate: float | str) -> float | str:
    """A simulated rate as given to --sim-fps: one of SIM_RATES other than 0 (display)."""
    if rate in SIM_RATES and rate != 0.0:
        return rate
    choices = ", ".join(f"{r:g}" if isinstance(r, float) else r for r in SIM_RATES[1:])
    raise UsageError(f"--sim-fps {rate!r}: expected one of {choices}")


class SimRate:
    """When the walkers are updated: once per displayed frame (rate 0) or at a simulated rate.

    ``times(t)`` gives the simulated frame times due at the displayed frame of time ``t`` (s):
    ``[t]`` at rate 0; else the schedule's times <= t (none when the next is still ahead).
    """

    def __init__(self, rate: float | str = 0.0) -> None:
        self._rng = np.random.default_rng(JITTER_SEED)
        self.rate: float | str = 0.0
        self._next: float | None = None
        self.set_rate(rate)

    def set_rate(self, rate: float | str) -> None:
        """Switch to ``rate`` (one of SIM_RATES); the schedule restarts at the next frame."""
        if rate not in SIM_RATES:
            raise UsageError(f"simulated frame rate {rate!r}: expected one of {SIM_RATES}")
        self.rate = rate
        self._next = None

    def step(self, direction: int) -> float | str:
        """The next (+1, key ]) or previous (-1, key [) rate of SIM_RATES, clamped at the ends."""
        i = SIM_RATES.index(self.rate) + direction
        self.set_rate(SIM_RATES[min(max(i, 0), len(SIM_RATES) - 1)])
        return self.rate

    def _interval(self) -> float:
        if self.rate == JITTER:
            return float(self._rng.uniform(*JITTER_INTERVAL_S))
        return 1.0 / float(self.rate)

    def times(self, t: float) -> list[float]:
        """The simulated frame times due by ``t`` (s), in order."""
        if self.rate == 0.0:
            return [t]
        if self._next is None:
            self._next = t
        out: list[float] = []
        while self._next <= t and len(out) < MAX_SIM_FRAMES_PER_FRAME:
            out.append(self._next)
            self._next += self._interval()
        if self._next <= t:  # a stall: drop what is left and restart from now
            self._next = t + self._interval()
        return out


@dataclass
class Probe:
    """What the HUD and the plots show of one walker, updated after each of its updates.

    ``v`` is the lecture's split fraction of the current key event: 1 - (distance left to the
    target) / (distance from the previous target to this one), clamped to [0, 1] (by angle for a
    turn); a walker that falls behind its targets shows 0.
    """

    lag_m: float = 0.0
    speed_m_s: float = 0.0
    v: float = 1.0
    height_m: float = math.nan  # over the ground
    _t: float | None = None
    _position: list[float] | None = None
    _target: tuple[list[float], list[float]] | None = None
    _previous: tuple[list[float], list[float]] | None = None

    def reset(self) -> None:
        """Forget the last update (after the walker was reset)."""
        self._t = self._position = self._target = self._previous = None

    def update(self, walker: Any, t: float) -> None:
        """Measure ``walker`` (a Walker) just updated to time ``t`` (s)."""
        # Plain floats: for 3-vectors Python's math is several times faster than numpy calls.
        p, q = walker.position.tolist(), walker.orientation.tolist()
        target = (walker.target_position.tolist(), walker.target_orientation.tolist())
        pt, qt = target
        if self._t is not None and self._position is not None and t > self._t:
            self.speed_m_s = math.dist(p, self._position) / (t - self._t)
        if self._target is None:
            self._previous = target
        elif target != self._target:
            self._previous = self._target  # a new event: the split runs from the old target
        self._target = target
        self.lag_m = math.dist(pt, p)
        self.v = self._split(p, q, pt, qt)
        ground = walker.ground  # one ground query
        self.height_m = p[2] - float(ground.z) if ground is not None else math.nan
        self._t, self._position = t, p

    def _split(self, p: list[float], q: list[float], pt: list[float], qt: list[float]) -> float:
        assert self._previous is not None
        p0, q0 = self._previous
        total = math.dist(pt, p0)
        if total > 1e-12:
            return min(max(1.0 - math.dist(pt, p) / total, 0.0), 1.0)
        angle = quat_angle(q0, qt)
        if angle > 1e-12:
            return min(max(1.0 - quat_angle(q, qt) / angle, 0.0), 1.0)
        return 1.0


class CompareSet:
    """Walkers, one per (mode, per_frame) pair, each a copy of ``params`` in that mode."""

    def __init__(
        self,
        surface: Any,
        start: tuple[float, float, float],
        params: MotionParams,
        pairs: Sequence[ModePair],
        *,
        side_by_side: bool = False,
    ) -> None:
        x, y, heading = start
        spacing = SIDE_SPACING_HEIGHTS * max(params.height, 1e-3)
        self.labels = [mode_label(m, p) for m, p in pairs]
        self.colors = [COMPARE_RGB[label] for label in self.labels]
        self.walkers: list[Walker] = []
        for k, (mode, per_frame) in enumerate(pairs):
            off = (k - 0.5 * (len(pairs) - 1)) * spacing if side_by_side else 0.0
            s = (x - off * math.sin(heading), y + off * math.cos(heading), heading)
            self.walkers.append(
                Walker(surface, start=s, params=params.replace(mode=mode, per_frame=per_frame))
            )
        self.probes = [Probe() for _ in self.walkers]

    def __len__(self) -> int:
        return len(self.walkers)

    def update(self, t: float) -> None:
        """Every walker to time ``t`` (s), then its probe."""
        for w, probe in zip(self.walkers, self.probes, strict=True):
            w.update(t)
            probe.update(w, t)

    def reset(self) -> None:
        """Every walker back to its start."""
        for w, probe in zip(self.walkers, self.probes, strict=True):
            w.reset()
            probe.reset()

    def hud_rows(self) -> list[tuple[str, tuple[float, float, float]]]:
        """One (text, colour) row per walker: its mode, lag (m) and speed (m/s)."""
        width = max(len(label) for label in self.labels)
        return [
            (f"{label:<{width}}  lag {p.lag_m:6.2f} m  speed {p.speed_m_s:6.2f} m/s", rgb)
            for label, p, rgb in zip(self.labels, self.probes, self.colors, strict=True)
        ]


#: The plotted quantities of a walker, in panel order (name, unit).
SERIES: tuple[tuple[str, str], ...] = (
    ("v", ""),
    ("speed", "m/s"),
    ("lag", "m"),
    ("height", "m"),
)


@numba.njit(cache=True)
def _keep_largest(t: Vec, v: Vec, column: int, new: bool, time: float, values: Vec) -> None:
    """Column ``column`` of the rings ``t``, ``v`` (n, size) takes ``values`` (n,) at ``time``:
    all of them in a new bin, else each that is larger than the bin's (or the bin has none).
    One compiled call: the viewer adds samples every frame, and a dozen small numpy calls per
    sample cost more than the samples."""
    for i in range(values.shape[0]):
        x, current = values[i], v[i, column]
        if new or x > current or (math.isnan(current) and not math.isnan(x)):
            v[i, column] = x
            t[i, column] = time


class _BinnedRing:
    """``n`` series sampled at the same times: per time bin of ``seconds / bins`` (bins counted
    from t = 0, so a bin's point stays put as the window moves) the largest sample of each series
    at its own time, in a ring of the last ``bins + 2`` bins (a window touches at most bins + 1)."""

    def __init__(self, t: Vec, v: Vec, heads: NDArray[np.int64], seconds: float, bins: int) -> None:
        """The ring fills ``t`` and ``v`` (n, bins + 2) and keeps the column of the newest bin
        in ``heads`` (n,): views of the History's arrays."""
        self.seconds = seconds
        self.bin_s = seconds / bins
        self.t, self.v, self._heads = t, v, heads
        t.fill(-math.inf)
        v.fill(math.nan)
        heads.fill(0)
        self._head = 0
        self._bin: int | None = None
        self._order = np.arange(1, bins + 3) % (bins + 2)  # oldest first, for head 0

    def add(self, t: float, values: Vec) -> None:
        """One sample of every series (``values`` (n,), NaN for none) at time ``t`` (s)."""
        b = math.floor(t / self.bin_s)
        new = b != self._bin
        if new:
            self._head = (self._head + 1) % self.t.shape[1]
            self._heads[:] = self._head
            self._bin = b
        _keep_largest(self.t, self.v, self._head, new, t, values)

    def window(self, now: float) -> tuple[Vec, Vec]:
        """(times, values), each (n, bins + 2), oldest first; NaN values outside the window of
        ``seconds`` ending at ``now`` (s) and where there was no sample."""
        order = (self._order + self._head) % self.t.shape[1]
        t, v = self.t[:, order], self.v[:, order]
        v[t < now - self.seconds] = math.nan
        return t, v


class History:
    """What the plots show: per walker the SERIES, and the frame time, over the last HISTORY_S
    seconds (v: V_HISTORY_S), binned to HISTORY_BINS points per window as they come.

    Rows of ``window``, in plot order: v of every walker, speed of every walker, lag, height, and
    last the frame time (ms). The rings as stored, for a pass over all of them at once: ``t`` and
    ``v`` (rows, HISTORY_BINS + 2), per row ``heads`` (the column of its newest bin) and
    ``seconds`` (its window).
    """

    def __init__(self, walkers: int, bins: int = HISTORY_BINS) -> None:
        self.walkers = walkers
        rows = walkers * len(SERIES) + 1
        self.t, self.v = np.empty((rows, bins + 2)), np.empty((rows, bins + 2))
        self.heads = np.zeros(rows, dtype=np.int64)
        self.seconds = np.full(rows, HISTORY_S)
        self.seconds[:walkers] = V_HISTORY_S
        blocks = (slice(0, walkers), slice(walkers, rows - 1), slice(rows - 1, rows))
        self._v, self._rest, self._frames = (
            _BinnedRing(self.t[b], self.v[b], self.heads[b], seconds, bins)
            for b, seconds in zip(blocks, (V_HISTORY_S, HISTORY_S, HISTORY_S), strict=True)
        )
        self._sample = np.empty((len(SERIES), walkers))
        self._frame = np.empty(1)

    def add(self, t: float, probes: Sequence[Probe]) -> None:
        """One sample of every walker's probe (in walker order) at time ``t`` (s)."""
        if len(probes) != self.walkers:
            raise ValueError(f"History.add: {len(probes)} probes for {self.walkers} walkers")
        s = self._sample
        for w, p in enumerate(probes):
            s[:, w] = (p.v, p.speed_m_s, p.lag_m, p.height_m)
        self._v.add(t, s[0])
        self._rest.add(t, s[1:].reshape(-1))

    def add_frame(self, t: float, frame_s: float) -> None:
        """The displayed frame at time ``t`` (s) took ``frame_s`` s since the previous one."""
        self._frame[0] = 1000.0 * frame_s
        self._frames.add(t, self._frame)

    def window(self, now: float) -> tuple[Vec, Vec]:
        """(times, values), each (walkers x len(SERIES) + 1, HISTORY_BINS + 2): the rows in plot
        order, each oldest first, NaN values outside its window ending at ``now`` (s)."""
        parts = [r.window(now) for r in (self._v, self._rest, self._frames)]
        return np.concatenate([t for t, _ in parts]), np.concatenate([v for _, v in parts])

    def series(self, walker: int, k: int, now: float) -> tuple[Vec, Vec]:
        """(times, values) of series ``k`` of ``walker`` within its window ending at ``now``."""
        t, v = self.window(now)
        row = k * self.walkers + walker
        ok = ~np.isnan(v[row])
        return t[row, ok], v[row, ok]

    def frames(self, now: float) -> tuple[Vec, Vec]:
        """(times, frame times in ms) within the window ending at ``now``."""
        t, v = self._frames.window(now)
        ok = ~np.isnan(v[0])
        return t[0, ok], v[0, ok]
