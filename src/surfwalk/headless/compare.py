"""The comparison drive: one key script (or a recording), one walker per mode, the same frames.

``surfwalk drive --compare`` writes ``trajectory-<mode>[-per-frame].csv`` per mode (the columns of
trajectory.csv) and ``compare.png`` (``compare_plot``).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from surfwalk.headless.drive import ProgressFn, run_drive
from surfwalk.headless.trajectory import Trajectory
from surfwalk.motion.modes import ModePair, mode_label
from surfwalk.motion.params import MotionParams
from surfwalk.motion.script import Script, ScriptEvent

PLOT_NAME = "compare.png"


def csv_name(label: str) -> str:
    """``trajectory-<label>.csv``."""
    return f"trajectory-{label}.csv"


def compare_modes(
    drive: Callable[[MotionParams], Trajectory],
    modes: Sequence[ModePair],
    params: MotionParams | None = None,
    progress: ProgressFn | None = None,
) -> dict[str, Trajectory]:
    """``drive(params with each (mode, per_frame))``: {mode label: trajectory}, in order."""
    base = MotionParams() if params is None else params
    out: dict[str, Trajectory] = {}
    for i, (mode, per_frame) in enumerate(modes):
        out[mode_label(mode, per_frame)] = drive(base.replace(mode=mode, per_frame=per_frame))
        if progress is not None:
            progress(i + 1, len(modes))
    return out


def run_compare(
    surface: Any,
    script: Script | Sequence[ScriptEvent],
    fps: float,
    modes: Sequence[ModePair],
    *,
    params: MotionParams | None = None,
    progress: ProgressFn | None = None,
    **drive_options: Any,
) -> dict[str, Trajectory]:
    """One ``run_drive`` of ``script`` per (mode, per_frame), ``params`` otherwise."""
    return compare_modes(
        lambda p: run_drive(surface, script, fps, params=p, **drive_options),
        modes,
        params,
        progress,
    )


def write_compare(
    runs: dict[str, Trajectory], surface: Any, out: Path, title: str = "", plot: bool = True
) -> list[Path]:
    """Write one CSV per mode into ``out`` and, if ``plot``, compare.png; the paths written."""
    written = [traj.write_csv(out / csv_name(label)) for label, traj in runs.items()]
    if plot:
        from surfwalk.headless.compare_plot import write_compare_plot

        written.append(write_compare_plot(runs, surface, out / PLOT_NAME, title=title))
    return written
