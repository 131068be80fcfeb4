"""The frame-rate study: every mode driven at every simulated frame rate, measured.

The lecture warns that its frame-counted forms depend on the frame rate ("measure the frames per
sec, typically 60, but it can deviate"): driven at 30 or 144 fps they believe 60, so they trail
or lead the keys, and the distance covered by the end of the keys changes with the rate; the
time-based forms agree. One row per (mode, fps):

- ``distance_m``: path length from the start to the end of the keys (the script's length), m;
- ``mean_speed_m_s``: ``distance_m`` over the script's length, m/s;
- ``max_lag_m``: the largest distance from the shown position to the target over the drive, m;
- ``max_height_error_m``: the largest |z − ground − height| over the drive, m.
"""

from __future__ import annotations

import csv
from collections.abc import Sequence
from dataclasses import astuple, dataclass, fields
from pathlib import Path
from typing import Any

from surfwalk.headless.drive import ProgressFn, run_drive
from surfwalk.headless.feed import script_events
from surfwalk.motion.modes import ModePair
from surfwalk.motion.params import MotionParams
from surfwalk.motion.script import Script, ScriptEvent
from surfwalk.outputs import atomic_open

CSV_NAME = "study.csv"


@dataclass(frozen=True)
class StudyRow:
    """One (mode, fps) of the study; the columns of study.csv, in order."""

    mode: str
    per_frame: bool
    fps: float
    distance_m: float
    mean_speed_m_s: float
    max_lag_m: float
    max_height_error_m: float


STUDY_COLUMNS: tuple[str, ...] = tuple(f.name for f in fields(StudyRow))


def run_study(
    surface: Any,
    script: Script | Sequence[ScriptEvent],
    fps_list: Sequence[float],
    modes: Sequence[ModePair],
    *,
    params: MotionParams | None = None,
    progress: ProgressFn | None = None,
    **drive_options: Any,
) -> list[StudyRow]:
    """Drive every mode at every fps (``run_drive`` with ``params`` otherwise); rows by mode,
    then fps, in the order given."""
    base = MotionParams() if params is None else params
    events, _ = script_events(script, drive_options.get("duration"))
    keys_end = max((e.t for e in events), default=0.0)
    rows: list[StudyRow] = []
    total = len(modes) * len(fps_list)
    for mode, per_frame in modes:
        p = base.replace(mode=mode, per_frame=per_frame)
        for fps in fps_list:
            traj = run_drive(surface, script, fps, params=p, **drive_options)
            distance = traj.distance_until(keys_end)
            rows.append(
                StudyRow(
                    mode,
                    per_frame,
                    float(fps),
                    distance,
                    distance / keys_end if keys_end > 0.0 else 0.0,
                    float(traj.lag.max()),
                    traj.max_abs_height_error,
                )
            )
            if progress is not None:
                progress(len(rows), total)
    return rows


def write_study_csv(rows: Sequence[StudyRow], path: str | Path) -> Path:
    """Write study.csv (columns ``STUDY_COLUMNS``; floats round-trip, per_frame as 0/1;
    atomically)."""
    p = Path(path)
    with atomic_open(p, newline="") as f:
        w = csv.writer(f)
        w.writerow(STUDY_COLUMNS)
        for row in rows:
            w.writerow([_cell(v) for v in astuple(row)])
    return p


def _cell(value: Any) -> str:
    if isinstance(value, bool):
        return str(int(value))
    if isinstance(value, float):
        return repr(value)
    return str(value)


def study_table(rows: Sequence[StudyRow]) -> list[str]:
    """The rows as an aligned text table (a header line, a rule, one line per row)."""
    header = ("mode", "timing", "fps", "distance m", "mean speed m/s", "max lag m", "max |h err| m")
    cells = [
        (
            r.mode,
            "-" if r.mode == "none" else ("frame-counted" if r.per_frame else "time-based"),
            f"{r.fps:g}",
            f"{r.distance_m:.3f}",
            f"{r.mean_speed_m_s:.3f}",
            f"{r.max_lag_m:.3f}",
            f"{r.max_height_error_m:.2g}",
        )
        for r in rows
    ]
    widths = [max(len(h), *(len(c[i]) for c in cells)) for i, h in enumerate(header)]
    left = 2  # mode and timing are left-aligned, numbers right-aligned

    def line(values: Sequence[str]) -> str:
        return "  ".join(
            v.ljust(w) if i < left else v.rjust(w)
            for i, (v, w) in enumerate(zip(values, widths, strict=True))
        ).rstrip()

    return [line(header), "  ".join("-" * w for w in widths), *(line(c) for c in cells)]
