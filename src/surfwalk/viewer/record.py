"""``--record FILE``: one JSON object per frame, one line each, flushed as it is written.

A test (or a plot) can read the file while the window is still running. Fields of each line:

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
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from pathlib import Path
from types import TracebackType
from typing import IO, Any

import numpy as np

from surfwalk.errors import UsageError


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


class Recorder:
    """Writes frame records to ``path`` (JSON lines, flushed per line)."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        try:
            self._file: IO[str] | None = self.path.open("w", encoding="utf-8")
        except OSError as exc:
            raise UsageError(f"--record {self.path}: cannot write: {exc.strerror}") from None
        self.frames = 0

    def write(self, record: Mapping[str, Any]) -> None:
        """Append one frame's record as a line and flush it."""
        if self._file is None:
            raise ValueError("recorder is closed")
        self._file.write(json.dumps(_jsonable(record), allow_nan=False) + "\n")
        self._file.flush()
        self.frames += 1

    def close(self) -> None:
        """Close the file (safe to call twice)."""
        if self._file is not None:
            self._file.close()
            self._file = None

    def __enter__(self) -> Recorder:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()


def read_records(path: str | Path) -> list[dict[str, Any]]:
    """The complete lines of a record file (a line still being written is left out)."""
    out: list[dict[str, Any]] = []
    text = Path(path).read_text(encoding="utf-8")
    for line in text.splitlines(keepends=True):
        if line.endswith("\n"):
            out.append(json.loads(line))
    return out
