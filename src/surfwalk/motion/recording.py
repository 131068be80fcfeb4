"""A ``surfwalk view --record`` file read back, for both replays (the window's and the drive's).

One reader, one strictness: the file must be a regular UTF-8 file whose parsed size fits the memory
limit (``--max-memory``), and every non-blank line a JSON object with

- ``t``: the frame time (s), finite, increasing from line to line;
- ``events``: a list of ``{"t": finite s, "command": str, "kind": "press" | "release", "key": str}``;
- ``updates`` (optional): a list of finite times (s) the walkers were updated at;
- ``mode`` (one of ``MODE_NAMES``), ``per_frame`` and ``interpolating`` (true / false);
- ``position``: three finite numbers (m);
- ``compare`` (optional, null or a list of ``{"mode": label, ...}``);

and the first line may carry the session: ``terrain`` (str), ``start`` (three finite numbers) and
``params`` (MotionParams fields; an infinite number as "inf" / "-inf" or null). Anything else is one
``UsageError`` naming the file, the line and what is wrong. The writer is ``viewer/record.py``.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from surfwalk.errors import UsageError
from surfwalk.inputs import read_text
from surfwalk.motion.params import MODE_NAMES, MotionParams
from surfwalk.resources import check_memory

#: Memory a record needs once parsed, per byte of the file (measured: ~5x for the dicts and
#: floats of 20,000 viewer frames at the peak of parsing, plus the text itself).
MEMORY_PER_RECORD_BYTE = 6
#: The fields every line has (the viewer writes them all).
REQUIRED_FIELDS = ("t", "events", "mode", "per_frame", "interpolating", "position")
EVENT_KINDS = ("press", "release")


@dataclass(frozen=True)
class Recording:
    """The frames of a record file, and the session of its first line (None where absent)."""

    path: Path
    frames: list[dict[str, Any]]
    terrain: str | None = None
    start: tuple[float, float, float] | None = None
    params: dict[str, Any] = field(default_factory=dict)
    """The recorded MotionParams fields (infinities restored), checked; {} if none."""

    @property
    def times(self) -> list[float]:
        return [float(f["t"]) for f in self.frames]


def load_recording(
    path: str | Path, what: str = "--replay", max_memory: float | None = None
) -> Recording:
    """Read and check a record file (see the module); ``UsageError`` naming it and the line."""
    p = Path(path)
    where = f"{what} {path}"

    def fits(size: int) -> None:
        check_memory(
            size * MEMORY_PER_RECORD_BYTE, f"{where}: {size:,} bytes", "record fewer frames",
            max_memory,
        )  # fmt: skip

    text = read_text(path, f"{where}: cannot read", fits)
    frames: list[dict[str, Any]] = []
    session: dict[str, Any] = {}
    for number, line in enumerate(text.splitlines(), start=1):
        if not line.strip():
            continue
        try:
            record = json.loads(line)
            _check_frame(record, frames[-1]["t"] if frames else None)
            if not frames:
                session = _session(record)
        except json.JSONDecodeError as exc:
            raise UsageError(f"{where}: line {number}: not JSON ({exc.msg})") from None
        except _Bad as exc:
            raise UsageError(f"{where}: line {number}: {exc}") from None
        frames.append(record)
    if not frames:
        raise UsageError(f"{where}: no frames recorded")
    return Recording(p, frames, **session)


def recorded_params(recording: Recording, base: MotionParams | None = None) -> MotionParams:
    """``base`` (None: the defaults) with the recording's params on top."""
    return (MotionParams() if base is None else base).replace(**recording.params)


class _Bad(Exception):
    """What is wrong with one line (the caller adds the file and line)."""


def _finite(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)


def _point(value: Any) -> bool:
    return isinstance(value, list) and len(value) == 3 and all(map(_finite, value))


def _check_frame(record: Any, previous_t: float | None) -> None:
    if not isinstance(record, dict):
        raise _Bad(f"not a --record frame (a JSON object), got {type(record).__name__}")
    missing = [k for k in REQUIRED_FIELDS if k not in record]
    if missing:
        raise _Bad(f"no {', '.join(missing)}")
    t = record["t"]
    if not _finite(t):
        raise _Bad(f"frame time t {t!r} is not a finite number")
    if previous_t is not None and t <= previous_t:
        raise _Bad(f"frame time t {t!r} does not increase (the line before: {previous_t!r})")
    updates = record.get("updates", [t])
    if not (isinstance(updates, list) and all(map(_finite, updates))):
        raise _Bad("updates must be a list of times (s)")
    if not isinstance(record["events"], list):
        raise _Bad("events must be a list")
    for k, e in enumerate(record["events"], start=1):
        if not (
            isinstance(e, dict)
            and _finite(e.get("t"))
            and isinstance(e.get("command"), str)
            and e.get("kind") in EVENT_KINDS
            and isinstance(e.get("key"), str)
        ):
            raise _Bad(
                f'event {k} must be {{"t": s, "command": str, "kind": press|release, '
                f'"key": str}}, got {json.dumps(e)[:80]}'
            )
    if record["mode"] not in MODE_NAMES:
        raise _Bad(f"mode must be one of {', '.join(MODE_NAMES)}, got {record['mode']!r}")
    for name in ("per_frame", "interpolating"):
        if not isinstance(record[name], bool):
            raise _Bad(f"{name} must be true or false, got {record[name]!r}")
    if not _point(record["position"]):
        raise _Bad("position must be three finite numbers (m)")
    compare = record.get("compare")
    if compare is not None and not (
        isinstance(compare, list) and all(isinstance(c, dict) and "mode" in c for c in compare)
    ):
        raise _Bad('compare must be null or a list of {"mode": label, ...}')


def _session(first: dict[str, Any]) -> dict[str, Any]:
    """The Recording fields of the first line's session (terrain, start, params), checked."""
    terrain, start, params = first.get("terrain"), first.get("start"), first.get("params")
    if terrain is not None and not isinstance(terrain, str):
        raise _Bad(f"terrain must be a name or path, got {terrain!r}")
    if start is not None and not _point(start):
        raise _Bad(f"start must be three finite numbers (x, y, heading), got {start!r}")
    if params is not None and not isinstance(params, dict):
        raise _Bad(f"params must be an object of motion options, got {params!r}")
    values = _params_values(params or {})
    try:
        MotionParams().replace(**values)
    except UsageError as exc:  # a field out of range, or not a motion option
        raise _Bad(f"params: {exc}") from None
    return {
        "terrain": terrain,
        "start": None if start is None else (float(start[0]), float(start[1]), float(start[2])),
        "params": values,
    }


def _params_values(params: dict[str, Any]) -> dict[str, Any]:
    """The recorded params: an infinite number is recorded as "inf" / "-inf", or as null (JSON
    has no infinity) where the field's default is a number."""
    defaults = MotionParams()
    out: dict[str, Any] = {}
    for k, v in params.items():
        if v in ("inf", "-inf"):
            v = float(v)
        elif v is None and isinstance(getattr(defaults, k, None), float):
            v = math.inf
        out[k] = v
    return out
