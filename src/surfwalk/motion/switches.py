"""What a Walker and a Crowd share: their options (a MotionParams) and the interpolation switches.

``_set_params`` stores the options (MotionParams validates them). The switches (mode, per_frame, interpolating) are settable at any
time; a change starts the motion toward the target afresh from the pose the object has at the
last update (``_switched``, which each class implements).
"""

from __future__ import annotations

import math

from surfwalk.errors import UsageError
from surfwalk.motion import interpolation as interp
from surfwalk.motion.interpolation import check_mode
from surfwalk.motion.params import MotionParams


def check_finite(name: str, value: float) -> float:
    """``value`` as a float if finite, else UsageError naming ``name``."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise UsageError(f"{name}: must be a finite number, got {value!r}") from None
    if not math.isfinite(v):
        raise UsageError(f"{name}: must be a finite number, got {value!r}")
    return v


def check_positive(name: str, value: float) -> float:
    """``value`` as a float if finite and > 0, else UsageError naming ``name``."""
    v = check_finite(name, value)
    if v <= 0.0:
        raise UsageError(f"{name}: must be positive, got {value!r}")
    return v


class InterpolationSwitches:
    """Mixin: the options (``params``, a MotionParams); ``mode``, ``per_frame``, ``interpolating``,
    ``effective_mode``, ``time``; the options as read-only attributes (``height``, ``step``, ...)."""

    params: MotionParams
    _with_interpolation: bool
    _t: float

    def _set_params(self, params: MotionParams) -> None:
        """Store the checked options; interpolation on."""
        self.params = params
        self._with_interpolation = True

    @property
    def _mode(self) -> str:
        return self.params.mode

    @property
    def _per_frame(self) -> bool:
        return self.params.per_frame

    height = property(lambda self: self.params.height, doc="height over ground (m)")
    step = property(lambda self: self.params.step, doc="step per forward/back event (m)")
    turn = property(lambda self: self.params.turn, doc="turn per left/right event (rad)")
    event_rate = property(lambda self: self.params.event_rate, doc="key events per second (Hz)")
    assumed_fps = property(
        lambda self: self.params.assumed_fps, doc="frame rate of the frame-counted split (Hz)"
    )
    on_ground = property(lambda self: self.params.on_ground, doc="on-ground re-projection")
    step_height = property(lambda self: self.params.step_height, doc="step height (m)")

    def _switched(self) -> None:
        """Called after any switch changes: restart the running segment(s)."""
        raise NotImplementedError

    @property
    def mode(self) -> str:
        """Interpolation mode: "none", "linear" or "exponential"; settable at any time."""
        return self._mode

    @mode.setter
    def mode(self, value: str) -> None:
        self.params = self.params.replace(mode=check_mode(value))
        self._switched()

    @property
    def per_frame(self) -> bool:
        """True: the lecture's frame-counted form; False: time-based. Settable at any time."""
        return self._per_frame

    @per_frame.setter
    def per_frame(self, value: bool) -> None:
        self.params = self.params.replace(per_frame=bool(value))
        self._switched()

    @property
    def interpolating(self) -> bool:
        """The lecture's ``_with_interpolation`` (key 1): False behaves like mode "none"."""
        return self._with_interpolation

    @interpolating.setter
    def interpolating(self, value: bool) -> None:
        self._with_interpolation = bool(value)
        self._switched()

    @property
    def effective_mode(self) -> str:
        """The mode in force: ``mode``, or "none" while interpolation is off."""
        return self._mode if self._with_interpolation else interp.MODE_NONE

    @property
    def time(self) -> float:
        """Time (s) of the last update (-inf before the first)."""
        return self._t
