"""The interpolation switches a Walker and a Crowd share: mode, per_frame, interpolating.

Each is settable at any time; a change starts the motion toward the target afresh from the pose
the object has at the last update (``_switched``, which each class implements).
"""

from __future__ import annotations

from surfwalk.motion import interpolation as interp
from surfwalk.motion.interpolation import check_mode


class InterpolationSwitches:
    """Mixin: ``mode``, ``per_frame``, ``interpolating``, ``effective_mode`` and ``time``."""

    _mode: str
    _per_frame: bool
    _with_interpolation: bool
    _t: float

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
