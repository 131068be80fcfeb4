"""The crowd's tick on a thread of its own, while the frame's other work goes on.

A frame's crowd work used to come first, alone: ``Crowd.update`` (on the motion pool's threads)
and only then the draw calls, whose CPU work (on llvmpipe: the vertex stage and binning of every
terrain triangle) runs on the main thread alone. :class:`CrowdTicker` starts the update on a
background thread as soon as the frame's times are known; the main thread meanwhile updates the
camera and issues the terrain's draw calls, and waits for the tick only when the renderer asks for
the crowd's positions (``Renderer.draw``'s ``crowd_source``), so the crowd drawn is the crowd at the
frame's time, as before. Nothing else may touch the crowd between ``start`` and ``result``.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from concurrent.futures import Future, ThreadPoolExecutor
from typing import Any

from numpy.typing import NDArray


class CrowdTicker:
    """Ticks ``crowd`` (anything with ``update(t)``, ``positions`` and ``orientations``, e.g. a
    :class:`~surfwalk.motion.crowd.Crowd`) on a background thread, one frame at a time.

    ``start(times)`` begins the frame's updates; ``result()`` waits for them and returns
    (positions, orientations). ``tick_s``: how long the last frame's updates took on their thread;
    ``wait_s``: how long the last ``result()`` (or ``wait()``) blocked its caller.
    """

    def __init__(self, crowd: Any) -> None:
        self.crowd = crowd
        self.tick_s = 0.0
        self.wait_s = 0.0
        self._executor = ThreadPoolExecutor(1, thread_name_prefix="surfwalk-crowd")
        self._pending: Future[None] | None = None

    def start(self, times: Sequence[float]) -> None:
        """Update the crowd to each of ``times`` (s, in order) on the background thread."""
        self.wait()
        self._pending = self._executor.submit(self._update, [float(t) for t in times])

    def _update(self, times: list[float]) -> None:
        t0 = time.perf_counter()
        try:
            for t in times:
                self.crowd.update(t)
        finally:
            self.tick_s = time.perf_counter() - t0

    def wait(self) -> None:
        """Block until the started updates are done (re-raising their error); at once if none."""
        pending, self._pending = self._pending, None
        t0 = time.perf_counter()
        try:
            if pending is not None:
                pending.result()
        finally:
            self.wait_s = time.perf_counter() - t0

    def result(self) -> tuple[NDArray[Any], NDArray[Any] | None]:
        """The crowd's (n, 3) positions and (n, 4) orientations once its updates are done."""
        self.wait()
        return self.crowd.positions, self.crowd.orientations

    def close(self) -> None:
        """Wait for the updates and end the background thread."""
        try:
            self.wait()
        finally:
            self._executor.shutdown()
