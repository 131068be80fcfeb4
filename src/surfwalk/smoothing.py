"""Exact exponential smoothing of a moving target, independent of where the samples fall.

``x`` follows a target ``g(t)`` with one time constant ``tau`` (s): dx/dt = (g(t) - x) / tau.
Between two calls the target is taken as moving linearly from its last sample to the new one (a
first-order hold), and the equation is solved exactly over that interval::

    a = h / tau,  e = exp(-a)
    x1 = g1 + (x0 - g0)·e - (g1 - g0)·(1 - e) / a

So a target that is still or moves at a constant velocity between calls gives the same ``x(t)``
at any call rate (a ramp of speed v is followed a constant v·tau behind); a curved path differs
between call rates only by how well straight chords between the samples fit it. arcade's
``math.smerp`` is the zero-order-hold special case (still targets only).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

Vec = NDArray[np.float64]


def follow_exact(x0: Vec, g0: Vec, g1: Vec, h: float, tau: float) -> Vec:
    """x after ``h`` s, starting at ``x0``, the target moving linearly from ``g0`` to ``g1``.

    ``tau`` (s) > 0 is the time constant; ``h`` (s) >= 0. ``h == 0`` returns ``x0``.
    """
    if h <= 0.0:
        return np.array(x0, dtype=np.float64)
    a = h / tau
    e = math.exp(-a)
    ramp = -math.expm1(-a) / a  # (1 - e) / a without cancellation for small a
    out: Vec = g1 + (x0 - g0) * e - (g1 - g0) * ramp
    return out


class ExponentialFollower:
    """A value (any shape) that follows its target with time constant ``tau`` (s; 0 = at once).

    ``update(target, t)`` gives the value at time ``t`` (s). The first call, a call with ``t``
    earlier than the last one, and ``reset()`` put the value on the target.
    """

    def __init__(self, tau: float) -> None:
        if not (math.isfinite(tau) and tau >= 0.0):
            raise ValueError(f"time constant must be a finite number >= 0 s, got {tau}")
        self.tau = float(tau)
        self.value: Vec | None = None
        self._target: Vec | None = None
        self._t = 0.0

    def reset(self) -> None:
        """Forget the state: the next update puts the value on its target."""
        self.value = self._target = None

    def update(self, target: ArrayLike, t: float) -> Vec:
        """The value at time ``t`` (s) with the target at ``target`` now."""
        g = np.array(target, dtype=np.float64)
        if self.value is None or self._target is None or t < self._t or self.tau == 0.0:
            self.value = g.copy()
        else:
            self.value = follow_exact(self.value, self._target, g, t - self._t, self.tau)
        self._target, self._t = g, float(t)
        return self.value
