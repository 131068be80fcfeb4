"""Replay a ``surfwalk view --record`` file headless: the recorded key events at their own times,
the walker updated at the recorded frame times, so the trajectory equals the recorded one.

The file is read and checked by ``surfwalk.motion.recording.load_recording`` (re-exported here).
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
from typing import Any

import numpy as np

from surfwalk.headless.drive import ProgressFn, record_drive
from surfwalk.headless.trajectory import Trajectory
from surfwalk.motion.params import MotionParams
from surfwalk.motion.recording import Recording, load_recording, recorded_params
from surfwalk.motion.walker import ACTIONS

__all__ = ["Recording", "load_recording", "max_replay_error", "recorded_params", "replay"]

#: The viewer's reset command (``surfwalk.viewer.input.RESET``): the walker back to its start.
RESET_COMMAND = "reset"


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
    recorded = recorded_params(recording)
    last = {"mode": recorded.mode, "per_frame": recorded.per_frame,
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
