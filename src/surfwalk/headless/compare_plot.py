"""compare.png: one drive per mode, one colour each: the paths over the relief, speed and lag.

Left: every mode's path over the shaded height map (``relief``). Right, against time: the speed
(m/s) and the lag (m, from the shown position to the target), first over the whole drive as
running means (the motion repeats at the event rate, so frame by frame it would be a solid band),
then frame by frame over a few key events of the longest steady key hold, where the
modes' shapes show: none jumps, linear moves at a constant speed, exponential decays. Frame-counted
modes are dashed, time-based ones solid. matplotlib's object API with the Agg canvas.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from surfwalk.headless.relief import draw_relief, map_window
from surfwalk.headless.trajectory import Trajectory
from surfwalk.motion.modes import PER_FRAME_SUFFIX, mode_labels
from surfwalk.outputs import atomic_write

Vec = NDArray[np.float64]

#: Figure size (inches) and resolution: 1600 x 900 pixels.
FIGURE_SIZE_IN = (16.0, 9.0)
FIGURE_DPI = 100
#: One colour per mode label (colour-blind-friendly tab10 entries), in ``mode_labels()`` order.
MODE_COLOURS = ("black", "tab:orange", "tab:blue", "tab:red", "tab:green")
#: Path widths on the map: the first mode widest, so lines drawn over it leave it visible.
PATH_WIDTH_MAX = 5.0
PATH_WIDTH_MIN = 1.5
#: The speed axes top out at this factor times the fastest speed shown of the modes other than none
#: (none's one-frame jumps run off the top).
SPEED_HEADROOM = 1.25
#: The whole-drive panels show means over this long (s): several key-event periods, so the
#: frame-counted forms' beat between event and frame times averages out.
MEAN_WINDOW_S = 0.5
#: The frame-by-frame panels show this many key-event periods ...
ZOOM_EVENTS = 4
#: ... starting this long (s) into the longest steady key hold (or half-way, if it is shorter).
ZOOM_SETTLE_S = 1.0


def mode_colour(label: str) -> str:
    """The colour of a mode label in every compare plot."""
    labels = mode_labels()
    return MODE_COLOURS[labels.index(label) % len(MODE_COLOURS)] if label in labels else "grey"


def _style(label: str) -> str:
    return "--" if label.endswith(PER_FRAME_SUFFIX) else "-"


def windowed_mean(t: NDArray[np.float64], y: NDArray[np.float64], window: float) -> Vec:
    """At each t_i, the mean of the piecewise-constant ``y`` (y_i over (t_(i-1), t_i]) over
    (t_i - window, t_i]; over (t_0, t_i] for the first frames. NaN entries count as 0."""
    dt = np.diff(t, prepend=t[0])
    area = np.cumsum(np.nan_to_num(y) * dt)
    lo = np.maximum(t - window, t[0])
    span = t - lo
    before = np.interp(lo, t, area)
    out = np.full(t.shape, np.nan)
    ok = span > 0.0
    out[ok] = (area[ok] - before[ok]) / span[ok]
    return out


def zoom_window(traj: Trajectory, period: float) -> tuple[float, float]:
    """(t0, t1) of ``ZOOM_EVENTS`` key-event periods in the longest run of frames with the same
    keys held (the whole drive's first such stretch if no key is held)."""
    keys = traj.keys
    best, best_len, i = (0, len(keys) - 1), -1.0, 0
    while i < len(keys):
        j = i
        while j + 1 < len(keys) and keys[j + 1] == keys[i]:
            j += 1
        length = float(traj.t[j] - traj.t[i])
        if keys[i] and length > best_len:
            best, best_len = (i, j), length
        i = j + 1
    a, b = float(traj.t[best[0]]), float(traj.t[best[1]])
    t0 = a + min(ZOOM_SETTLE_S, 0.5 * (b - a))
    return t0, min(b, t0 + ZOOM_EVENTS * period) if b > t0 else t0 + ZOOM_EVENTS * period


def write_compare_plot(
    runs: dict[str, Trajectory], surface: Any, path: str | Path, title: str = ""
) -> Path:
    """Draw compare.png for ``runs`` ({mode label: trajectory}) on ``surface``; return the path."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=FIGURE_SIZE_IN, dpi=FIGURE_DPI)
    FigureCanvasAgg(fig)
    grid = fig.add_gridspec(
        3, 3, width_ratios=(1.3, 1.0, 1.0), hspace=0.45, wspace=0.28, bottom=0.07, top=0.88,
        left=0.05, right=0.98,
    )  # fmt: skip
    ax_map = fig.add_subplot(grid[:, 0])
    ax_v = fig.add_subplot(grid[0, 1:])
    ax_lag = fig.add_subplot(grid[1, 1:], sharex=ax_v)
    ax_zv = fig.add_subplot(grid[2, 1])
    ax_zlag = fig.add_subplot(grid[2, 2], sharex=ax_zv)

    trajs = list(runs.values())
    first = trajs[0]
    info = first.info
    period = 1.0 / float(info.get("event_rate", 12.0))
    points = np.vstack([np.vstack((t.position, t.target_position)) for t in trajs])
    draw_relief(fig, ax_map, surface, map_window(surface, points))
    widths = np.linspace(PATH_WIDTH_MAX, PATH_WIDTH_MIN, max(len(runs), 2))
    for (label, traj), width in zip(runs.items(), widths, strict=False):
        xy = traj.position[:, :2]
        ax_map.plot(
            xy[:, 0], xy[:, 1], _style(label), color=mode_colour(label), lw=width, label=label,
            zorder=3,
        )  # fmt: skip
    ax_map.plot(
        *first.position[0, :2], "o", ms=11, mfc="lime", mec="black", label="start", zorder=5
    )
    ax_map.legend(loc="upper left", fontsize=9, framealpha=0.85)
    ax_map.set_title("paths, one colour per mode", fontsize=11)

    z0, z1 = zoom_window(first, period)
    fastest = fastest_zoomed = 0.0
    for label, traj in reversed(runs.items()):  # the first mode's lines on top
        colour, style = mode_colour(label), _style(label)
        speed, lag = traj.speed, traj.lag
        mean_speed = windowed_mean(traj.t, speed, MEAN_WINDOW_S)
        ax_v.plot(traj.t, mean_speed, style, color=colour, lw=1.4)
        ax_lag.plot(traj.t, windowed_mean(traj.t, lag, MEAN_WINDOW_S), style, color=colour, lw=1.4)
        ax_zv.step(traj.t, speed, style, where="pre", color=colour, lw=1.3)
        ax_zlag.plot(traj.t, lag, style, color=colour, lw=1.3, marker=".", ms=3)
        zoomed = speed[(traj.t >= z0) & (traj.t <= z1)]
        if label != "none" and np.any(np.isfinite(mean_speed)):
            fastest = max(fastest, float(np.nanmax(mean_speed)))
        if label != "none" and np.any(np.isfinite(zoomed)):
            fastest_zoomed = max(fastest_zoomed, float(np.nanmax(zoomed)))
    if fastest > 0.0:
        ax_v.set_ylim(0.0, SPEED_HEADROOM * fastest)
    if fastest_zoomed > 0.0:
        ax_zv.set_ylim(0.0, SPEED_HEADROOM * fastest_zoomed)
    ax_v.set_ylabel("speed (m/s)")
    ax_v.set_title(f"speed, mean over the last {MEAN_WINDOW_S:g} s", fontsize=11)
    ax_lag.set_ylabel("lag (m)")
    ax_lag.set_xlabel("time (s)")
    ax_lag.set_title(f"lag behind the target, mean over the last {MEAN_WINDOW_S:g} s", fontsize=11)
    for ax in (ax_zv, ax_zlag):
        ax.set_xlim(z0, z1)
        ax.set_xlabel("time (s)")
        for k in range(ZOOM_EVENTS + 1):
            ax.axvline(z0 + k * period, color="grey", lw=0.6, ls=":")
    ax_zv.set_ylabel("speed (m/s)")
    ax_zv.set_title(f"speed frame by frame, {ZOOM_EVENTS} key events", fontsize=10)
    ax_zlag.set_ylabel("lag (m)")
    ax_zlag.set_title("lag frame by frame", fontsize=10)
    for ax in (ax_v, ax_lag, ax_zv, ax_zlag):
        ax.grid(alpha=0.3)
    frames = (
        f"{info['fps']:g} fps"
        if "fps" in info
        else f"recorded frames (mean {(len(first) - 1) / (first.t[-1] - first.t[0]):.1f} fps)"
    )
    fig.suptitle(
        f"surfwalk drive --compare — {title + ', ' if title else ''}"
        f"{frames}, step {info.get('step', float('nan')):g} m × "
        f"{info.get('event_rate', float('nan')):g} events/s\n"
        "dashed: frame-counted (the lecture's), solid: time-based; grey dotted: key events",
        fontsize=13,
    )
    return atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=FIGURE_DPI))
