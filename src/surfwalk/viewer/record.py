"""``--record FILE``: one JSON object per frame, one line each, flushed as it is written.

While the window runs the lines go to ``FILE.partial`` (a test or a plot can read it as it grows:
:func:`read_records` does); when the viewer ends (closed, Esc, an error or Ctrl-C: every line is
complete) it replaces ``FILE``. If the process is killed, ``FILE`` keeps the previous session's
record (see :mod:`surfwalk.outputs`). Fields of each line:

``frame`` (int, from 0), ``t`` (s, the app's clock, when the frame's update ran),
``position`` / ``orientation`` (current pose: (3,) m and (4,) w, x, y, z),
``target_position`` / ``target_orientation`` (the lecture's p_t, q_t), ``mode``, ``per_frame``,
``interpolating``, ``camera`` ("follow" | "orbit"), ``fps`` (measured), ``vsync``, ``fps_cap``,
``keys_down`` (held walker actions, sorted), ``events`` (commands that arrived for this frame:
``{"t", "command", "kind", "key"}``), ``height_over_ground`` (m or null), ``face`` (triangle
under the walker or null), ``status``, ``view`` / ``proj`` (4 x 4 camera_from_world and
clip_from_camera, row-major nested lists: ``p_clip = proj @ view @ p_world``), ``eye`` (3,),
``viewport`` ([width, height] framebuffer pixels), ``sphere_radius`` (m), ``help`` (overlay shown),
``screenshot`` (path of the PNG saved from this frame, or null), ``crowd`` (walkers in the crowd),
``crowd_levels`` (crowd walkers drawn per level of detail and culled in this frame, e.g.
``{"sphere": 11, "low": 106, "sprite": 420, "culled": 1463}``; {} without a crowd),
``crowd_mean_position`` ((3,) mean of the crowd's current positions, or null).

The first line also has the session (``session_fields``): ``terrain`` (the --terrain argument) and
``params`` (the walker's MotionParams as a dict; non-finite numbers as the strings "inf", "-inf"),
so that ``surfwalk drive --replay`` can replay the key events with the same walker.
"""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from surfwalk.outputs import AtomicStream, partial_path


def _jsonable(value: Any) -> Any:
    """numpy arrays and scalars as lists and numbers; non-finite floats as null (valid JSON)."""
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, (np.floating, float)):
        f = float(value)
        return f if math.isfinite(f) else None
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.bool_):
        return bool(value)
    if isinstance(value, Mapping):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, (frozenset, set)):
        return sorted(_jsonable(v) for v in value)
    if isinstance(value, Path):
        return str(value)
    return value


class Recorder(AtomicStream):
    """Writes frame records to ``path`` (JSON lines, flushed per line; see the module).

    ``close()`` (or leaving a ``with`` block) puts the file in place of ``path``.
    """

    def __init__(self, path: str | Path) -> None:
        super().__init__(path, label="--record")
        self.frames = 0

    def write(self, record: Mapping[str, Any]) -> None:
        """Append one frame's record as a line and flush it."""
        self.write_line(json.dumps(_jsonable(record), allow_nan=False))
        self.frames += 1


def session_fields(terrain: str, params: Any) -> dict[str, Any]:
    """The first line's extra fields: the terrain argument and the walker's params (a dataclass)."""
    values = {
        k: (repr(v) if isinstance(v, float) and not math.isfinite(v) else v)
        for k, v in dataclasses.asdict(params).items()
    }
    return {"terrain": terrain, "params": values}


def read_records(path: str | Path) -> list[dict[str, Any]]:
    """The complete lines of a record (a line still being written is left out).

    Reads ``path.partial`` while a viewer is writing it, ``path`` once it has closed; ``[]`` if
    there is neither yet.
    """
    out: list[dict[str, Any]] = []
    for candidate in (partial_path(path), Path(path)):
        try:
            text = candidate.read_text(encoding="utf-8")
            break
        except FileNotFoundError:
            continue
    else:
        return out
    for line in text.splitlines(keepends=True):
        if line.endswith("\n"):
            out.append(json.loads(line))
    return out
