"""The motion model with every rule off, in plain Python: the specification of motion/_kernels.py.

``ReferenceWalker`` is the Walker as it was before the one compiled model (numpy and pose.py,
one event at a time); tests hold the compiled model (Walker, Crowd) to it, and it reproduces the
lecture fixtures (tests/motion/fixtures/lecture) bit for bit. It knows the lecture's rules only
(MotionParams' character-controller rules are the kernels'): ground under every step (searched
at most ``step_height`` above the previous ground), the interpolation modes, the on-ground
re-projection.

Conventions (docs/CONVENTIONS.md): world right-handed, Z up; body x forward, y left, z up; metres,
seconds, radians; quaternions (w, x, y, z); matrices (4, 4) world_from_body, translation in M[:3, 3].

How it moves (the lecture, "Locomotion on a Surface"):

* A held action produces key events at ``event_rate`` (the first at the press, then every
  1/event_rate s, each with its own exact time; see :class:`surfwalk.motion.timing.KeyRepeat`).
* Each event makes a new target from the previous target (M_t = M_t_prev · ΔM, so smoothing lag never
  changes the speed): forward/back add ±``step`` along the target's forward axis, left/right rotate
  by ±``turn`` about its up axis. A step queries ``surface.ground(x, y, z_ref)`` with z_ref = the
  ground under the previous target + ``step_height`` (``math.inf`` gives the lecture's ray from
  above) and sets p_t.z = ground z + ``height``. Where there is no ground the step is refused: the
  target stays and ``status`` says why.
* ``update(t)`` processes every event with time <= t in time order, then moves the current pose
  toward the target in the chosen mode (see :mod:`surfwalk.motion.interpolation`).
* ``on_ground=True`` re-projects each interpolated position onto the ground (z = ground z at the
  interpolated x, y + height): the straight line between two targets cuts through hilltops.
  It changes only the shown z; the x, y path is the lecture's. ``on_ground=False`` shows the
  lecture's straight line.

Mapping from the lecture's GLSphereInt3D:

=======================  ======================================================
lecture                  Walker
=======================  ======================================================
``_target_matrix``       :attr:`target_matrix` (rigid, from the target pose)
``_target_position``     :attr:`target_position` (``_target_position``)
``_target_quat``         :attr:`target_orientation` (``_target_quat``)
``_current_position``    ``_current_position`` (the straight-line position);
                         :attr:`position` is it re-projected when ``on_ground``
``_current_quat``        :attr:`orientation` (``_current_quat``)
``_modelMatrix``         :attr:`model_matrix`
``_with_interpolation``  :attr:`interpolating` (the lecture's key 1)
``setMatrix(m)``         :meth:`set_matrix`
``interpolateMat()``     :meth:`interpolate_mat`
=======================  ======================================================

Frame times: ``update(t)`` with t before the previous update is ignored (no change at all).
With t equal to the previous, time-based modes change nothing; frame-counted modes count it as a
frame (the lecture counts draw calls, not time). After a long hitch time-based modes process each
event at its own time, so they catch up exactly; frame-counted modes advance one frame.

Choices made here: a step moves along the heading (the target's yaw; with the default upright
orientation that is exactly M_t_prev · ΔM); ``status`` is set by forward/back events only (a turn
never fails). An event whose time is before an already processed event (a press stamped late) is
processed at that earlier event's time, so segments stay in order. The time-based exponential mode
has no stop threshold (see :mod:`surfwalk.motion.interpolation`).

The rules of MotionParams beyond the lecture's (slope, step up and down, footprint, slide,
obstacles, tilt, constant speed, the event tolerance and cap) are not here: this is the model with
them off. ``assumed_fps`` must be a number.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, NamedTuple, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from surfwalk import pose
from surfwalk.errors import UsageError
from surfwalk.motion import interpolation as interp
from surfwalk.motion.crowd import ACTIONS, check_action, grounded_start
from surfwalk.motion.params import STATUSES, MotionParams, params_from
from surfwalk.motion.pose_views import PoseViews
from surfwalk.motion.switches import InterpolationSwitches, check_finite
from surfwalk.motion.timing import KeyRepeat

Vec = NDArray[np.float64]

STATUS_OK = STATUSES[0]  # "ok"
STATUS_NO_GROUND = STATUSES[1]  # "no ground"


class GroundHitLike(Protocol):
    """What ``Surface.ground`` returns (surfwalk.surface.GroundHit): z, unit up normal, face."""

    @property
    def z(self) -> float: ...
    @property
    def normal(self) -> Any: ...
    @property
    def face(self) -> int: ...


class GroundSurface(Protocol):
    """The one thing a Walker needs of a surface (surfwalk.surface.Surface has it)."""

    def ground(self, x: float, y: float, z_ref: float = ...) -> GroundHitLike | None: ...


class StepCandidate(NamedTuple):
    """A proposed target."""

    action: str
    position: Vec  # (3,) x, y from the step, z = ground z + height (NaN when no ground)
    heading: Vec  # (4,) the yaw-only body frame after the event
    hit: GroundHitLike | None  # the ground under the new position, None where there is none
    previous_position: Vec  # (3,) the previous target


@dataclass
class _Segment:
    """The current interpolation: from (p0, q0) at time t0 toward the target."""

    t0: float
    p0: Vec
    q0: Vec
    frames: int = 0  # the lecture's i: update() calls after the one that started the segment
    fresh: bool = True  # no update() has run since the segment started


class ReferenceWalker(PoseViews, InterpolationSwitches):
    """An object walking on a surface, driven by key actions, as in the lecture (see module doc).

    ``start`` is (x m, y m, heading rad; None = ``surface.default_start``); ``params`` a
    MotionParams (None: the defaults); keyword ``options`` (any MotionParams field: ``height``,
    ``step``, ``mode``, ...) apply on top of it.
    """

    def __init__(
        self,
        surface: GroundSurface,
        start: ArrayLike | None = None,
        params: MotionParams | None = None,
        **options: Any,
    ) -> None:
        self.surface = surface
        self._set_params(params_from(params, options, "Walker"))
        s = grounded_start(surface, start)
        self._start = (float(s[0]), float(s[1]), float(s[2]))
        self._keys = {a: KeyRepeat(self.event_rate) for a in ACTIONS}
        self.reset()

    # ------------------------------------------------------------------ state

    def reset(self) -> None:
        """Back to the start pose: keys up, no pending events, status "ok", time forgotten."""
        x, y, heading = self._start
        hit = self.surface.ground(x, y, math.inf)
        assert hit is not None  # checked in __init__; the surface does not change
        self._target_heading = pose.quat_from_yaw(heading)
        self._target_quat = pose.normalize_quat(self._target_heading)
        self._target_position = np.array([x, y, hit.z + self.height])
        self._target_ground_z = float(hit.z)
        self._current_position = self._target_position.copy()
        self._current_quat = self._target_quat.copy()
        self._shown_position = self._current_position.copy()
        self._ground_cache: tuple[GroundHitLike | None] | None = (hit,)
        self._t = -math.inf  # time of the last update()
        self._t_floor = -math.inf  # events are processed no earlier than this
        self._segment = _Segment(
            -math.inf, self._current_position.copy(), self._current_quat.copy()
        )
        self._segment_starts_at_update = False
        self._position_initialized = False
        self.status = STATUS_OK
        self.events_processed = 0
        for k in self._keys.values():
            k.reset()

    def _switched(self) -> None:
        self._restart_segment()

    @property
    def actions_down(self) -> frozenset[str]:
        """The actions whose keys are held."""
        return frozenset(a for a, k in self._keys.items() if k.held)

    @property
    def position(self) -> Vec:
        """Current position (3,) (m), on the ground when ``on_ground``."""
        return self._shown_position.copy()

    @property
    def orientation(self) -> Vec:
        """Current orientation (4,) (w, x, y, z): the lecture's ``_current_quat``."""
        return self._current_quat.copy()

    @property
    def target_position(self) -> Vec:
        """Target position p_t (3,) (m): the lecture's ``_target_position``."""
        return self._target_position.copy()

    @property
    def target_orientation(self) -> Vec:
        """Target orientation q_t (4,): the lecture's ``_target_quat``."""
        return self._target_quat.copy()

    @property
    def ground(self) -> GroundHitLike | None:
        """The ground under the current position (None where there is none)."""
        if self._ground_cache is None:
            p = self._shown_position
            self._ground_cache = (self._query_ground(p[0], p[1], p[2] - self.height),)
        return self._ground_cache[0]

    # ------------------------------------------------------------------ input

    def press(self, action: str, t: float) -> None:
        """Key for ``action`` went down at time t (s): its first event is at t."""
        self._keys[check_action(action)].press(check_finite("t", t))

    def release(self, action: str, t: float) -> None:
        """Key for ``action`` went up at time t (s): no events at or after t."""
        self._keys[check_action(action)].release(check_finite("t", t))

    def release_all(self, t: float) -> None:
        """Every held key went up at time t (s) (e.g. the window lost focus)."""
        for k in self._keys.values():
            k.release(check_finite("t", t))

    # ------------------------------------------------------------------ time

    def update(self, t: float) -> None:
        """Advance to time t (s): process the events with time <= t in order, then interpolate.

        A t before the previous update's is ignored (nothing changes).
        """
        t = check_finite("t", t)
        if t < self._t:
            return
        if self._segment_starts_at_update:
            self._segment.t0 = t
            self._t_floor = max(self._t_floor, t)
            self._segment_starts_at_update = False
        events: list[tuple[float, int, str]] = []
        for i, action in enumerate(ACTIONS):
            events.extend((te, i, action) for te in self._keys[action].pop_until(t))
        events.sort()
        if events and self._per_frame and self.effective_mode == interp.MODE_LINEAR:
            # This frame first ends its share of the running split (so with events every 5th
            # frame, the 5th shows p_t as in the lecture's figure); the new segments start there.
            self._advance_to(t)
        for te, _, action in events:
            self._process_event(te, action)
        self._t = t
        self._advance_to(t)

    def _process_event(self, te: float, action: str) -> None:
        """One key event at time te (s): propose a target, take it if it has ground, start a
        segment."""
        te = max(te, self._t_floor)
        self._t_floor = te
        self.events_processed += 1
        prev = self._target_position
        heading = self._target_heading
        if action in ("left", "right"):
            sign = 1.0 if action == "left" else -1.0
            heading = pose.normalize_quat(
                pose.quat_multiply(heading, pose.quat_from_yaw(sign * self.turn))
            )
            hit = self._ground_hit_at_target()
            candidate = StepCandidate(action, prev.copy(), heading, hit, prev.copy())
        else:
            sign = 1.0 if action == "forward" else -1.0
            forward = pose.quat_rotate(heading, (1.0, 0.0, 0.0))
            x = float(prev[0] + sign * self.step * forward[0])
            y = float(prev[1] + sign * self.step * forward[1])
            hit = self._query_ground(x, y, self._target_ground_z)
            z = hit.z + self.height if hit is not None else math.nan
            candidate = StepCandidate(action, np.array([x, y, z]), heading, hit, prev.copy())
            if candidate.hit is None:
                self.status = STATUS_NO_GROUND
                return
            self.status = STATUS_OK
        # The new segment starts at the pose the object has at te.
        p0, q0 = self._line_pose_at(te)
        q_t = pose.normalize_quat(candidate.heading)  # upright
        self._target_heading = candidate.heading
        self._target_quat = pose.same_hemisphere(q_t, q0)
        self._target_position = candidate.position
        if candidate.hit is not None:
            self._target_ground_z = float(candidate.hit.z)
        self._segment = _Segment(te, p0, q0)

    def _advance_to(self, t: float) -> None:
        """Move the current pose to time t (s) in the mode in force; one frame if frame-counted."""
        mode = self.effective_mode
        seg = self._segment
        pt, qt = self._target_position, self._target_quat
        if mode == interp.MODE_NONE:
            p, q = pt.copy(), qt.copy()
        elif not self._per_frame:
            p, q = self._line_pose_at(t)
        elif mode == interp.MODE_LINEAR:
            # The update that starts a segment shows p_0 (i = 0); the i-th after it v = i·rate/fps.
            if seg.fresh:
                seg.fresh = False
            else:
                seg.frames += 1
            v = float(
                interp.linear_fraction_per_frame(seg.frames, self.event_rate, self.assumed_fps)
            )
            p, q = interp.interpolate_pose(seg.p0, seg.q0, pt, qt, v, v)
        else:
            p, q, _ = interp.lecture_exponential_step(
                self._current_position, self._current_quat, pt, qt
            )
        self._current_position, self._current_quat = p, q
        self._show(p)

    def _line_pose_at(self, t: float) -> tuple[Vec, Vec]:
        """The straight-line (lecture) pose at time t (s) of a time-based segment.

        In frame-counted modes (and for "none") the pose does not depend on t: the current one.
        """
        mode = self.effective_mode
        if mode == interp.MODE_NONE:
            return self._target_position.copy(), self._target_quat.copy()
        if self._per_frame:
            return self._current_position.copy(), self._current_quat.copy()
        seg = self._segment
        vp, vq = interp.segment_fractions(mode, t - seg.t0, self.event_rate)
        return interp.interpolate_pose(
            seg.p0, seg.q0, self._target_position, self._target_quat, float(vp), float(vq)
        )

    def _restart_segment(self) -> None:
        """Start a new segment from the current pose at the last update time (mode changes, ...).

        Before the first update the segment starts at the first update's time.
        """
        if self.effective_mode == interp.MODE_NONE:
            self._current_position = self._target_position.copy()
            self._current_quat = self._target_quat.copy()
            self._show(self._current_position)
        self._segment = _Segment(self._t, self._current_position.copy(), self._current_quat.copy())
        self._t_floor = max(self._t_floor, self._t)
        self._segment_starts_at_update = self._t == -math.inf

    def _show(self, p: Vec) -> None:
        """Set the shown position from the straight-line one: re-projected when ``on_ground``."""
        self._shown_position = p.copy()
        self._ground_cache = None
        if self.on_ground:
            hit = self._query_ground(p[0], p[1], p[2] - self.height)
            if hit is None:
                # The straight line dips under the ground by more than step_height (long steps
                # over a crest): it is inside the terrain, so the surface above it is the ground.
                hit = self.surface.ground(float(p[0]), float(p[1]), math.inf)
            if hit is not None:
                self._shown_position[2] = hit.z + self.height
                self._ground_cache = (hit,)

    # ------------------------------------------------------------------ ground and hooks

    def _query_ground(self, x: float, y: float, ground_z_ref: float) -> GroundHitLike | None:
        """Ground under (x, y) at most ``step_height`` above ``ground_z_ref`` (m); None if none."""
        hit = self.surface.ground(float(x), float(y), float(ground_z_ref) + self.step_height)
        if hit is None or not math.isfinite(hit.z):
            return None
        return hit

    def _ground_hit_at_target(self) -> GroundHitLike | None:
        p = self._target_position
        return self._query_ground(p[0], p[1], self._target_ground_z)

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
        try:
            q = pose.quat_from_matrix(a, previous=self._current_quat)
        except ValueError as exc:
            raise UsageError(f"set_matrix: {exc}") from None
        self._target_quat = q
        self._target_heading = pose.quat_from_yaw(pose.yaw_of(q))
        self._target_position = a[:3, 3].copy()
        self._target_ground_z = float(self._target_position[2] - self.height)
        if not self._position_initialized or not self._with_interpolation:
            self._current_quat = q.copy()
            self._current_position = self._target_position.copy()
            self._shown_position = self._current_position.copy()
            self._ground_cache = None
            self._position_initialized = True
        self._restart_segment()

    def interpolate_mat(self) -> bool:
        """The lecture's interpolateMat: one frame of its exponential step; True if it moved.

        Position += 8 % of the remaining vector, q = slerp(q, q_t, 0.25), unless within 0.01 m and
        0.01 quaternion component distance. The lecture's straight line (no ground re-projection).
        """
        p, q, moved = interp.lecture_exponential_step(
            self._current_position, self._current_quat, self._target_position, self._target_quat
        )
        self._current_position, self._current_quat = p, q
        self._shown_position = p.copy()
        self._ground_cache = None
        self._restart_segment()  # a later time-based update() continues from here
        return moved
