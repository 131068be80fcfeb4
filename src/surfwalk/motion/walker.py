"""The Walker: the lecture's SphereInt3D moving on a Surface — a scalar view of a Crowd of one.

Conventions (docs/CONVENTIONS.md): world right-handed, Z up; body x forward, y left, z up; metres,
seconds, radians; quaternions (w, x, y, z); matrices (4, 4) world_from_body, translation in M[:3, 3].

The motion model is written once, in motion/_kernels.py (see its docstring for the steps of a
tick and the rules; MotionParams for the options); a Walker holds a Crowd of one walker and reads
row 0 of its state, so a Walker and a Crowd give the same poses. motion/reference.py is the same
model with the rules off in plain Python, the specification the tests hold both to.

How it moves (the lecture, "Locomotion on a Surface"): a held action produces key events at
``event_rate`` (the first at the press, then every 1/event_rate s, each at its own exact time);
each event makes a new target from the previous target (forward/back ±``step`` along the heading,
left/right ±``turn``); ``update(t)`` processes every event with time <= t in time order, then
moves the current pose toward the target in the chosen mode (see motion/interpolation.py). A
refused step leaves the target (or slides, MotionParams.slide) and ``status`` says why.

Mapping from the lecture's GLSphereInt3D:

=======================  ======================================================
lecture                  Walker
=======================  ======================================================
``_target_matrix``       :attr:`target_matrix` (rigid, from the target pose)
``_target_position``     :attr:`target_position`
``_target_quat``         :attr:`target_orientation`
``_current_quat``        :attr:`orientation`
``_modelMatrix``         :attr:`model_matrix`
``_with_interpolation``  :attr:`interpolating` (the lecture's key 1)
``setMatrix(m)``         :meth:`set_matrix`
``interpolateMat()``     :meth:`interpolate_mat`
=======================  ======================================================

Frame times: ``update(t)`` with t before the previous update is ignored. With t equal to the
previous, time-based modes change nothing; frame-counted modes count it as a frame. After a long
gap, time-based modes process each event at its own time (at most ``max_events_per_update`` per
key: a key held through a 10^9 s gap does bounded work, the oldest events are dropped).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from surfwalk import pose
from surfwalk.errors import UsageError
from surfwalk.motion import _kernels as kern
from surfwalk.motion import interpolation as interp
from surfwalk.motion.crowd import (
    ACTIONS,
    STATUS_NAMES,
    Crowd,
    check_action,
    grounded_start,
)
from surfwalk.motion.params import STATUSES, MotionParams, params_from
from surfwalk.motion.pose_views import PoseViews
from surfwalk.motion.switches import check_finite

Vec = NDArray[np.float64]

#: MotionParams' default height and step height (m), for the command line until it reads MotionParams.
DEFAULT_HEIGHT_M = MotionParams().height
DEFAULT_STEP_HEIGHT_M = MotionParams().step_height

STATUS_OK = STATUSES[0]  # "ok"
STATUS_NO_GROUND = STATUSES[1]  # "no ground"

__all__ = ["ACTIONS", "DEFAULT_STEP_HEIGHT_M", "STATUS_NO_GROUND", "STATUS_OK", "Walker"]


class Walker(PoseViews):
    """An object walking on a surface, driven by key actions, as in the lecture (see module doc).

    ``start`` is (x m, y m, heading rad; None = ``surface.default_start``); ``params`` a
    MotionParams (None: the defaults); keyword ``options`` (any MotionParams field: ``height``,
    ``step``, ``mode``, ...) apply on top of it.
    """

    def __init__(
        self,
        surface: Any,
        start: ArrayLike | None = None,
        params: MotionParams | None = None,
        **options: Any,
    ) -> None:
        p = params_from(params, options, "Walker")
        s = grounded_start(surface, start)
        self._c = Crowd(surface, s[None, :], params=p)
        self._position_initialized = False

    # ------------------------------------------------------------------ options and switches

    @property
    def params(self) -> MotionParams:
        """The options (a MotionParams)."""
        return self._c.params

    @property
    def surface(self) -> Any:
        """The surface walked on."""
        return self._c.surface

    @surface.setter
    def surface(self, value: Any) -> None:
        self._c.surface = value

    def __getattr__(self, name: str) -> Any:
        """The options as attributes: ``walker.height``, ``walker.step_height``, ..."""
        if name.startswith("_"):
            raise AttributeError(name)
        params = self.__dict__["_c"].params
        if hasattr(params, name):
            return getattr(params, name)
        raise AttributeError(f"'Walker' object has no attribute {name!r}")

    mode = property(
        lambda self: self._c.mode,
        lambda self, v: setattr(self._c, "mode", v),
        doc='Interpolation mode: "none", "linear" or "exponential"; settable at any time.',
    )
    per_frame = property(
        lambda self: self._c.per_frame,
        lambda self, v: setattr(self._c, "per_frame", v),
        doc="True: the lecture's frame-counted form; False: time-based. Settable at any time.",
    )
    interpolating = property(
        lambda self: self._c.interpolating,
        lambda self, v: setattr(self._c, "interpolating", v),
        doc='The lecture\'s ``_with_interpolation`` (key 1): False behaves like mode "none".',
    )

    @property
    def effective_mode(self) -> str:
        """The mode in force: ``mode``, or "none" while interpolation is off."""
        return self._c.effective_mode

    @property
    def time(self) -> float:
        """Time (s) of the last update (-inf before the first)."""
        return self._c.time

    # ------------------------------------------------------------------ state

    def reset(self) -> None:
        """Back to the start pose: keys up, no pending events, status "ok", time forgotten."""
        self._c.reset()
        self._position_initialized = False

    def _row(self, start: int, width: int) -> Vec:
        return self._c._F[0, start : start + width].copy()

    @property
    def status(self) -> str:
        """What the last step did: one of STATUSES ("ok", "no ground", "too steep", ...)."""
        return STATUS_NAMES[int(self._c._I[0, kern.I_STATUS])]

    @property
    def events_processed(self) -> int:
        """Key events processed since the start (or reset)."""
        return int(self._c._I[0, kern.I_EVENTS])

    @property
    def falling(self) -> bool:
        """Whether the walker is in a fall at the last update's time."""
        return bool(self._c.falling[0])

    @property
    def actions_down(self) -> frozenset[str]:
        """The actions whose keys are held."""
        return frozenset(a for a in ACTIONS if self._c.held(a)[0])

    @property
    def position(self) -> Vec:
        """Current shown position (3,) (m): on the ground when ``on_ground``."""
        return self._row(kern.F_SH, 3)

    @property
    def orientation(self) -> Vec:
        """Current orientation (4,) (w, x, y, z): the lecture's ``_current_quat``."""
        return self._row(kern.F_CQ, 4)

    @property
    def target_position(self) -> Vec:
        """Target position p_t (3,) (m): the lecture's ``_target_position``."""
        return self._row(kern.F_TP, 3)

    @property
    def target_orientation(self) -> Vec:
        """Target orientation q_t (4,): the lecture's ``_target_quat``."""
        return self._row(kern.F_TQ, 4)

    @property
    def ground(self) -> Any:
        """The ground under the current position (a GroundHit; None where there is none)."""
        p = self._c._F[0, kern.F_SH : kern.F_SH + 3]
        z_ref = (p[2] - self.params.height) + self.params.step_height
        return self.surface.ground(float(p[0]), float(p[1]), float(z_ref))

    # ------------------------------------------------------------------ input and time

    def press(self, action: str, t: float) -> None:
        """Key for ``action`` went down at time t (s): its first event is at t."""
        self._c.press(check_action(action), _time(t))

    def release(self, action: str, t: float) -> None:
        """Key for ``action`` went up at time t (s): no events at or after t."""
        self._c.release(check_action(action), _time(t))

    def release_all(self, t: float) -> None:
        """Every held key went up at time t (s) (e.g. the window lost focus)."""
        t = _time(t)
        for a in ACTIONS:
            self._c.release(a, t)

    def update(self, t: float) -> None:
        """Advance to time t (s): process the events with time <= t in order, then interpolate.

        A t before the previous update's is ignored (nothing changes).
        """
        self._c.update(t)

    # ------------------------------------------------------------------ the lecture's pair

    def set_matrix(self, m: ArrayLike) -> None:
        """The lecture's setMatrix: make ``m`` (4, 4) the target; the first call places the object.

        Target quaternion = quat_from_matrix(m) with the scale stripped, kept in the hemisphere of
        the current one; target position = m[:3, 3]. While interpolation is off the object goes
        there at once (the lecture then sets the model matrix directly).
        """
        a = np.asarray(m, dtype=np.float64)
        if a.shape != (4, 4) or not np.all(np.isfinite(a)):
            raise UsageError("set_matrix: expected a finite (4, 4) matrix")
        F = self._c._F
        try:
            q = pose.quat_from_matrix(a, previous=F[0, kern.F_CQ : kern.F_CQ + 4])
        except ValueError as exc:
            raise UsageError(f"set_matrix: {exc}") from None
        F[0, kern.F_TQ : kern.F_TQ + 4] = q
        F[0, kern.F_HEAD : kern.F_HEAD + 4] = pose.quat_from_yaw(pose.yaw_of(q))
        F[0, kern.F_TP : kern.F_TP + 3] = a[:3, 3]
        F[0, kern.F_TGZ] = a[2, 3] - self.params.height
        if not self._position_initialized or not self.interpolating:
            F[0, kern.F_CQ : kern.F_CQ + 4] = q
            F[0, kern.F_CP : kern.F_CP + 3] = a[:3, 3]
            F[0, kern.F_SH : kern.F_SH + 3] = a[:3, 3]
            self._position_initialized = True
        self._c._restart_segments()

    def interpolate_mat(self) -> bool:
        """The lecture's interpolateMat: one frame of its exponential step; True if it moved.

        Position += 8 % of the remaining vector, q = slerp(q, q_t, 0.25), unless within 0.01 m and
        0.01 quaternion component distance. The lecture's straight line (no ground re-projection).
        """
        F = self._c._F
        p, q, moved = interp.lecture_exponential_step(
            F[0, kern.F_CP : kern.F_CP + 3],
            F[0, kern.F_CQ : kern.F_CQ + 4],
            self.target_position,
            self.target_orientation,
        )
        F[0, kern.F_CP : kern.F_CP + 3] = p
        F[0, kern.F_CQ : kern.F_CQ + 4] = q
        F[0, kern.F_SH : kern.F_SH + 3] = p
        self._c._restart_segments()  # a later time-based update() continues from here
        return moved


def _time(t: float) -> float:
    return check_finite("t", t)
