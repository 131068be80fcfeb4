"""A crowd's memory, estimated before it is built, with the one rule ``surfwalk drive --crowd`` and
``surfwalk view --crowd`` share: the state a ``Crowd`` keeps per walker (measured on two small
crowds, so fixed costs cancel) times ``CROWD_UPDATE_MARGIN`` (an update's temporaries beside it),
against ``surfwalk.resources.memory_limit`` (half the memory available, or ``--max-memory``).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from surfwalk.motion.params import MotionParams
from surfwalk.resources import check_memory

#: Planned memory of a crowd = its measured state × this (an update's temporaries beside it).
CROWD_UPDATE_MARGIN = 2.0
#: Sizes of the two small crowds whose difference measures the state's bytes per walker.
PROBE_WALKERS = (256, 512)


def _array_bytes(obj: Any) -> int:
    """Bytes of the numpy buffers reachable from ``obj``'s attributes (each buffer once)."""
    seen: dict[int, int] = {}
    visited: set[int] = set()

    def walk(o: Any, depth: int) -> None:
        if id(o) in visited or depth > 4:
            return
        visited.add(id(o))
        if isinstance(o, np.ndarray):
            root = o
            while isinstance(root.base, np.ndarray):
                root = root.base
            seen[id(root)] = root.nbytes
        elif isinstance(o, dict):
            for v in o.values():
                walk(v, depth + 1)
        elif isinstance(o, list | tuple):
            for v in o:
                walk(v, depth + 1)
        elif hasattr(o, "__dict__") and not isinstance(o, type):
            walk(vars(o), depth)

    walk(obj, 0)
    return sum(seen.values())


def crowd_bytes_per_walker(surface: Any, params: MotionParams | None = None) -> float:
    """Bytes of state a ``Crowd`` keeps per walker: measured on two small crowds (the difference,
    so fixed costs cancel), after a press and an update."""
    from surfwalk.motion.crowd import Crowd

    sizes = []
    for n in PROBE_WALKERS:
        crowd = Crowd(surface, n, params=params)
        crowd.press("forward", 0.0)
        crowd.update(0.5)
        sizes.append(_array_bytes(crowd))
    return max(sizes[1] - sizes[0], 0) / (PROBE_WALKERS[1] - PROBE_WALKERS[0])


def check_crowd_memory(
    surface: Any,
    n: int,
    params: MotionParams | None = None,
    max_memory: float | None = None,
    extra_bytes: float = 0.0,
) -> None:
    """Refuse a crowd of ``n`` walkers (and ``extra_bytes`` beside it) that does not fit."""
    state = CROWD_UPDATE_MARGIN * n * crowd_bytes_per_walker(surface, params)
    check_memory(state + extra_bytes, f"--crowd {n}", "use fewer walkers", max_memory)
