"""Replay a ``surfwalk view --record`` file headless: the recorded key events at their own times,
the walker updated at the recorded frame times, so the trajectory equals the recorded one.

Each record line (``surfwalk.viewer.record``) has the frame time ``t``, the ``events`` that arrived
for that frame (``{"t", "command", "kind", "key"}``), the switches after it (``mode``,
``per_frame``, ``interpolating``) and the times the walker was updated at after the events
(``updates``: several or none at a simulated frame rate; without it, once at ``t``). The first
line also carries the session: ``terrain``, ``start`` and ``params`` (the walker's MotionParams;
an infinite number as "inf" or as null); without them the caller's terrain, the surface's default
start and the caller's params are used.
"""

from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from surfwalk.errors import UsageError
from surfwalk.headless.drive import ProgressFn, record_drive
from surfwalk.headless.trajectory import Trajectory
from surfwalk.motion.params import MotionParams
from surfwalk.motion.walker import ACTIONS

#: The viewer's reset command (``surfwalk.viewer.input.RESET``): the walker back to its start.
RESET_COMMAND = "reset"
#: Fields every record line must have for a replay.
REQUIRED_FIELDS = ("t", "events", "mode", "per_frame", "interpolating", "position")


@dataclass(frozen=True)
class Recording:
    """The frames of a record file, and the session of its first line (None where absent)."""

    path: Path
    frames: list[dict[str, Any]]
    terrain: str | None = None
    start: tuple[float, float, float] | None = None
    params: dict[str, Any] = field(default_factory=dict)

    @property
    def times(self) -> list[float]:
        return [float(f["t"]) for f in self.frames]


def load_recording(path: str | Path, what: str = "--replay") -> Recording:
    """Read and check a record file; ``UsageError`` naming it and the line at fault."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise UsageError(f"{what} {p}: cannot read: {exc.strerror or exc}") from None
    frames: list[dict[str, Any]] = []
    for number, line in enumerate(text.splitlines(), start=1):
        if not line.strip():
            continue
        try:
            record = json.loads(line)
        except json.JSONDecodeError as exc:
            raise UsageError(f"{what} {p}: line {number}: not JSON ({exc.msg})") from None
        missing = [k for k in REQUIRED_FIELDS if not isinstance(record, dict) or k not in record]
        if missing:
            raise UsageError(f"{what} {p}: line {number}: no {', '.join(missing)}")
        t = record["t"]
        if not isinstance(t, int | float) or not math.isfinite(t):
            raise UsageError(f"{what} {p}: line {number}: frame time {t!r} is not a number")
        if frames and t <= frames[-1]["t"]:
            raise UsageError(f"{what} {p}: line {number}: frame times must increase")
        updates = record.get("updates", [t])
        if not isinstance(updates, list) or not all(
            isinstance(u, int | float) and math.isfinite(u) for u in updates
        ):
            raise UsageError(f"{what} {p}: line {number}: updates must be a list of times (s)")
        frames.append(record)
    if not frames:
        raise UsageError(f"{what} {p}: no frames recorded")
    first = frames[0]
    start = first.get("start")
    return Recording(
        p,
        frames,
        terrain=first.get("terrain"),
        start=None if start is None else (float(start[0]), float(start[1]), float(start[2])),
        params=dict(first.get("params") or {}),
    )


def _params_values(recording: Recording) -> dict[str, Any]:
    """The recording's params: an infinite number is recorded as "inf" / "-inf", or as null (JSON
    has no infinity) where the field's default is a number."""
    defaults = {f.name: f.default for f in dataclasses.fields(MotionParams)}
    out: dict[str, Any] = {}
    for k, v in recording.params.items():
        if v in ("inf", "-inf"):
            v = float(v)
        elif v is None and isinstance(defaults.get(k), float):
            v = math.inf
        out[k] = v
    return out


def recorded_params(recording: Recording, base: MotionParams | None = None) -> MotionParams:
    """``base`` (None: the defaults) with the recording's params on top."""
    return (MotionParams() if base is None else base).replace(**_params_values(recording))


def replay(
    surface: Any,
    recording: Recording,
    params: MotionParams,
    progress: ProgressFn | None = None,
    *,
    keep_mode: bool = False,
) -> Trajectory:
    """Replay ``recording`` with a new ``Walker(surface, recording.start, params)``: each frame
    its events (held keys with their own times, resets), then the switches that changed in the
    recording (the M and 1 keys; mode and per_frame not if ``keep_mode``: a replay in another
    mode), then the updates at the recorded times. One row per recorded frame, at its ``t``."""
    from surfwalk.motion.walker import Walker

    frames = recording.frames
    walker = Walker(surface, start=recording.start, params=params)
    recorded_params = MotionParams().replace(**_params_values(recording))
    last = {"mode": recorded_params.mode, "per_frame": recorded_params.per_frame,
            "interpolating": True}  # fmt: skip
    switches = ("interpolating",) if keep_mode else ("mode", "per_frame", "interpolating")

    def advance(w: Any, i: int, t: float) -> None:
        record = frames[i]
        for e in record["events"]:
            command = e.get("command")
            if command in ACTIONS:
                (w.press if e.get("kind") == "press" else w.release)(command, float(e["t"]))
            elif command == RESET_COMMAND:
                w.reset()
        for name in switches:  # a setter restarts the segment: only where the recording changed
            if record[name] != last[name]:
                setattr(w, name, record[name])
                last[name] = record[name]
        for tu in record.get("updates", [t]):
            w.update(float(tu))

    traj = record_drive(walker, recording.times, advance, params.height, progress)
    traj.info.update(dataclasses.asdict(params), replay=str(recording.path))
    return traj


def max_replay_error(traj: Trajectory, recording: Recording) -> float:
    """Largest distance (m) between the replayed and the recorded positions, frame by frame."""
    recorded = np.array([f["position"] for f in recording.frames], dtype=np.float64)
    return float(np.max(np.linalg.norm(traj.position - recorded, axis=1)))
