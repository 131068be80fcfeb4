"""What a Walker and a Crowd share: their checked options and the interpolation switches.

``_set_options`` validates and stores height, step, turn, event rate, assumed fps, on_ground,
step height and the switches. The switches (mode, per_frame, interpolating) are settable at any
time; a change starts the motion toward the target afresh from the pose the object has at the
last update (``_switched``, which each class implements).
"""

from __future__ import annotations

import math

from surfwalk.errors import UsageError
from surfwalk.motion import interpolation as interp
from surfwalk.motion.interpolation import check_mode


def check_finite(name: str, value: float) -> float:
    """``value`` as a float if finite, else UsageError naming ``name``."""
    v = float(value)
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
    """Mixin: checked options; ``mode``, ``per_frame``, ``interpolating``, ``effective_mode``, ``time``."""

    _mode: str
    _per_frame: bool
    _with_interpolation: bool
    _t: float

    def _set_options(
        self,
        *,
        height: float,
        step: float,
        turn: float,
        event_rate: float,
        assumed_fps: float,
        on_ground: bool,
        step_height: float,
        mode: str,
        per_frame: bool,
    ) -> None:
        """Check and store the options (metres, radians, hertz); interpolation on."""
        self.height = check_finite("height", height)
        self.step = check_finite("step", step)
        self.turn = check_finite("turn", turn)
        self.event_rate = check_positive("event_rate", event_rate)
        self.assumed_fps = check_positive("assumed_fps", assumed_fps)
        sh = float(step_height)
        if math.isnan(sh) or sh < 0.0:
            raise UsageError(f"step_height: must be >= 0 (math.inf allowed), got {step_height!r}")
        self.step_height = sh
        self.on_ground = bool(on_ground)
        self._mode = check_mode(mode)
        self._per_frame = bool(per_frame)
        self._with_interpolation = True

    def _switched(self) -> None:
        """Called after any switch changes: restart the running segment(s)."""
        raise NotImplementedError

    @property
    def mode(self) -> str:
        """Interpolation mode: "none", "linear" or "exponential"; settable at any time."""
        return self._mode

    @mode.setter
    def mode(self, value: str) -> None:
        self._mode = check_mode(value)
        self._switched()

    @property
    def per_frame(self) -> bool:
        """True: the lecture's frame-counted form; False: time-based. Settable at any time."""
        return self._per_frame

    @per_frame.setter
    def per_frame(self, value: bool) -> None:
        self._per_frame = bool(value)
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
