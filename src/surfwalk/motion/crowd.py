"""The Crowd: N walkers at once, with the Walker's modes and options, vectorized and compiled.

Conventions as in :mod:`surfwalk.motion.walker` (Z up, body x forward, metres, seconds, radians,
quaternions (w, x, y, z)). Every walker of a crowd follows exactly the Walker's rules — events at
their own times t_press + k/rate, targets from the previous target, the step refused where there is
no ground, the same interpolation modes and the on-ground re-projection — so a crowd gives the same
poses as N separate Walkers (tests/motion/test_crowd.py checks it). What differs: the policy hooks
(``_accept_target``, ``_orient_target``) are not there (upright walkers, no slope limit), and the
lecture's set_matrix / interpolate_mat pair is the Walker's alone.

How a tick works (``update(t)``), never a Python loop over walkers:

1. Key events with time <= t come out of per-action arrays of holds (press time, release time,
   next event index) as arithmetic sequences.
2. They are processed in *rounds*: round r takes, for every walker that has one, its r-th event in
   time order (ties in ACTIONS order, as the Walker sorts them), so each round is one vectorized
   step over distinct walkers; a held key gives one round per 1/rate, a 5 s hitch as many rounds
   as events.
3. Steps query ``surface.ground_batch`` once per round; the interpolation to t is one compiled
   kernel over all walkers; the on-ground re-projection is one more ``ground_batch``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from surfwalk.errors import UsageError
from surfwalk.motion import _crowd_kernels as kern
from surfwalk.motion import interpolation as interp
from surfwalk.motion.walker import (
    ACTIONS,
    DEFAULT_HEIGHT_M,
    DEFAULT_STEP_HEIGHT_M,
    STATUS_NO_GROUND,
    STATUS_OK,
    check_action,
    check_mode,
    default_start_of,
)

Vec = NDArray[np.float64]

#: Status strings by code (``Crowd.status_codes`` indexes this).
STATUS_NAMES: tuple[str, ...] = (STATUS_OK, STATUS_NO_GROUND)
_OK, _NO_GROUND = 0, 1

#: Seed of the random placement of ``Crowd(surface, n)``.
CROWD_SEED = 557
#: Random placement draws this many candidate points per walker before giving up on ground.
PLACEMENT_TRIES = 20

_MODE_CODE = {interp.MODE_NONE: 0, interp.MODE_LINEAR: 1, interp.MODE_EXPONENTIAL: 2}
_TURN_SIGN = {"forward": 0.0, "back": 0.0, "left": 1.0, "right": -1.0}
_MOVE_SIGN = {"forward": 1.0, "back": -1.0, "left": 0.0, "right": 0.0}


def _as_index(which: ArrayLike | None, n: int) -> NDArray[np.int64]:
    """An index array from None (all), a bool mask (n,) or indices."""
    if which is None:
        return np.arange(n, dtype=np.int64)
    w = np.asarray(which)
    if w.dtype == np.bool_:
        if w.shape != (n,):
            raise UsageError(f"which: a mask must have shape ({n},), got {w.shape}")
        return np.flatnonzero(w).astype(np.int64)
    idx = w.astype(np.int64).reshape(-1)
    if idx.size and (idx.min() < -n or idx.max() >= n):
        raise UsageError(f"which: indices must be in [0, {n}), got {idx.min()}..{idx.max()}")
    return idx % n


def _quat_mul_yaw(h: Vec, half: Vec) -> Vec:
    """pose.quat_multiply(h, quat_from_yaw(2·half)) for (m, 4) h, normalized (as the Walker does)."""
    bw, bz = np.cos(half), np.sin(half)
    aw, ax, ay, az = h[:, 0], h[:, 1], h[:, 2], h[:, 3]
    out = np.column_stack(
        (
            aw * bw - ax * 0.0 - ay * 0.0 - az * bz,
            aw * 0.0 + ax * bw + ay * bz - az * 0.0,
            aw * 0.0 - ax * bz + ay * bw + az * 0.0,
            aw * bz + ax * 0.0 - ay * 0.0 + az * bw,
        )
    )
    return out / np.linalg.norm(out, axis=1)[:, None]


def _forward_of(h: Vec) -> Vec:
    """Body x axis of (m, 4) unit quaternions (the first column of their rotation matrices)."""
    w, x, y, z = h[:, 0], h[:, 1], h[:, 2], h[:, 3]
    return np.column_stack(
        (1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y + w * z), 2.0 * (x * z - w * y))
    )


class _Keys:
    """The holds of one action for every walker: press time, release time, next event index.

    One hold per walker; a new press while an older released hold still has unpopped events
    moves those events to ``stash`` (rare: a tap and a new press within one frame).
    """

    def __init__(self, n: int, rate: float) -> None:
        self.rate = rate
        self.t_press = np.zeros(n)
        self.t_release = np.full(n, -math.inf)  # +inf while held; -inf: no hold
        self.k = np.zeros(n, dtype=np.int64)
        self.held = np.zeros(n, dtype=bool)
        self.pending = np.zeros(n, dtype=bool)  # the hold may still have events to emit
        self.stash: list[tuple[NDArray[np.int64], Vec]] = []  # (walker, time) events
        self.next_time = math.inf  # no pending event before this (a lower bound)

    def event_time(self, idx: NDArray[np.int64], k: NDArray[np.int64]) -> Vec:
        # timing.event_time: t_press + k / rate, the same operations
        return self.t_press[idx] + k / self.rate

    def press(self, idx: NDArray[np.int64], t: Vec) -> None:
        new = idx[~self.held[idx]]
        tn = t[~self.held[idx]]
        old = new[self.pending[new]]
        if old.size:  # a released hold with events not yet popped: keep them
            w, te = self._emit(old, math.inf)
            if w.size:
                self.stash.append((w, te))
        self.t_press[new] = tn
        self.t_release[new] = math.inf
        self.k[new] = 0
        self.held[new] = True
        self.pending[new] = True
        if tn.size:
            self.next_time = min(self.next_time, float(tn.min()))

    def release(self, idx: NDArray[np.int64], t: Vec) -> None:
        m = self.held[idx]
        sel, ts = idx[m], t[m]
        # timing._hold_end: never before just after the press, so the press event counts
        self.t_release[sel] = np.maximum(ts, np.nextafter(self.t_press[sel], math.inf))
        self.held[sel] = False

    def _emit(self, idx: NDArray[np.int64], t: float) -> tuple[NDArray[np.int64], Vec]:
        """All events of holds idx with time <= t (and before their release), as flat arrays."""
        k0 = self.k[idx]
        tp, tr = self.t_press[idx], self.t_release[idx]
        limit = np.minimum(t, tr)
        # count of k with t_press + k/rate <= t and < t_release: estimate, then fix exactly
        with np.errstate(invalid="ignore"):
            est = np.floor((np.minimum(limit, 1e300) - tp) * self.rate) + 1.0
        kend = np.clip(np.nan_to_num(est, nan=0.0, posinf=0.0), 0, None).astype(np.int64)
        kend = np.maximum(kend, k0)
        for _ in range(3):
            te = tp + kend / self.rate
            up = (te <= t) & (te < tr)
            kend[up] += 1
            te_prev = tp + (kend - 1) / self.rate
            down = (kend > k0) & ((te_prev > t) | (te_prev >= tr))
            kend[down] -= 1
        count = kend - k0
        self.k[idx] = kend
        done = tp + kend / self.rate >= tr
        self.pending[idx[done]] = False
        total = int(count.sum())
        if total == 0:
            return np.empty(0, dtype=np.int64), np.empty(0)
        walker = np.repeat(idx, count)
        start = np.repeat(np.cumsum(count) - count, count)
        kk = np.repeat(k0, count) + (np.arange(total) - start)
        return walker, self.t_press[walker] + kk / self.rate

    def pop_until(self, t: float) -> tuple[NDArray[np.int64], Vec]:
        """(walker, time) of every event with time <= t not returned before."""
        if t < self.next_time and not self.stash:
            return np.empty(0, dtype=np.int64), np.empty(0)
        idx = np.flatnonzero(self.pending)
        w, te = self._emit(idx, t)
        still = np.flatnonzero(self.pending)
        self.next_time = (
            float((self.t_press[still] + self.k[still] / self.rate).min())
            if still.size
            else math.inf
        )
        if self.stash:
            ws = [s[0] for s in self.stash] + [w]
            ts = [s[1] for s in self.stash] + [te]
            self.stash = []
            return np.concatenate(ws), np.concatenate(ts)
        return w, te

    def reset(self) -> None:
        self.t_release[:] = -math.inf
        self.held[:] = False
        self.pending[:] = False
        self.k[:] = 0
        self.stash = []
        self.next_time = math.inf


class Crowd:
    """N walkers moved at once; the Walker's options, one mode for all.

    ``starts`` is an int n (placed at random where there is ground, seeded, random headings) or an
    (n, 3) array of (x, y, heading). ``press(action, t, which)`` / ``release(action, t, which)``
    act on the walkers ``which`` selects (index array or bool mask; None = all); t is a time (s)
    or one per selected walker. Properties are read-only views, valid until the next update.
    """

    def __init__(
        self,
        surface: Any,
        starts: int | ArrayLike | None = None,
        height: float = DEFAULT_HEIGHT_M,
        step: float = interp.DEFAULT_STEP_M,
        turn: float = interp.DEFAULT_TURN_RAD,
        event_rate: float = interp.LECTURE_EVENT_RATE_HZ,
        mode: str = interp.MODE_LINEAR,
        per_frame: bool = False,
        assumed_fps: float = interp.LECTURE_FPS,
        on_ground: bool = True,
        step_height: float = DEFAULT_STEP_HEIGHT_M,
    ) -> None:
        for name, v in (("height", height), ("step", step), ("turn", turn)):
            if not math.isfinite(float(v)):
                raise UsageError(f"{name}: must be a finite number, got {v!r}")
        for name, v in (("event_rate", event_rate), ("assumed_fps", assumed_fps)):
            if not (math.isfinite(float(v)) and float(v) > 0.0):
                raise UsageError(f"{name}: must be positive, got {v!r}")
        if math.isnan(float(step_height)) or float(step_height) < 0.0:
            raise UsageError(f"step_height: must be >= 0 (math.inf allowed), got {step_height!r}")
        self.surface = surface
        self.height, self.step, self.turn = float(height), float(step), float(turn)
        self.event_rate, self.assumed_fps = float(event_rate), float(assumed_fps)
        self.step_height = float(step_height)
        self.on_ground = bool(on_ground)
        self._mode = check_mode(mode)
        self._per_frame = bool(per_frame)
        self._with_interpolation = True
        self._starts = self._resolve_starts(surface, starts)
        n = self._n = self._starts.shape[0]
        z, _, face = surface.ground_batch(self._starts[:, :2], None)
        bad = np.flatnonzero(face < 0)
        if bad.size:
            i = int(bad[0])
            raise UsageError(
                f"starts: no ground under {bad.size} of {n} starts "
                f"(first: #{i} at x={self._starts[i, 0]:g}, y={self._starts[i, 1]:g})"
            )
        self._start_ground_z = np.asarray(z, dtype=np.float64).copy()
        # buffers reused every tick
        self._all = np.arange(n, dtype=np.int64)
        self._xy = np.empty((n, 2))
        self._zref = np.empty(n)
        self._keys = {a: _Keys(n, self.event_rate) for a in ACTIONS}
        self.reset()

    @staticmethod
    def _resolve_starts(surface: Any, starts: int | ArrayLike | None) -> Vec:
        if starts is None:
            return np.array([default_start_of(surface)], dtype=np.float64)
        if isinstance(starts, (int, np.integer)):
            n = int(starts)
            if n < 1:
                raise UsageError(f"starts: need at least one walker, got {n}")
            return _random_starts(surface, n)
        s = np.array(starts, dtype=np.float64)
        if s.ndim != 2 or s.shape[1] != 3 or s.shape[0] < 1:
            raise UsageError(f"starts: expected an (n, 3) array of (x, y, heading), got {s.shape}")
        if not np.all(np.isfinite(s)):
            raise UsageError("starts: must be finite")
        return s

    # ------------------------------------------------------------------ state

    def __len__(self) -> int:
        return self._n

    def reset(self) -> None:
        """Every walker back to its start: keys up, no events pending, status ok, time forgotten."""
        n = self._n
        yaw = self._starts[:, 2]
        self._heading = np.zeros((n, 4))
        self._heading[:, 0] = np.cos(yaw / 2.0)
        self._heading[:, 3] = np.sin(yaw / 2.0)
        nrm = np.linalg.norm(self._heading, axis=1)[:, None]
        self._target_q = self._heading / nrm
        self._target_p = np.column_stack(
            (self._starts[:, 0], self._starts[:, 1], self._start_ground_z + self.height)
        )
        self._target_ground_z = self._start_ground_z.copy()
        self._cur_p = self._target_p.copy()
        self._cur_q = self._target_q.copy()
        self._shown = self._cur_p.copy()
        self._seg_t0 = np.full(n, -math.inf)
        self._seg_p0 = self._cur_p.copy()
        self._seg_q0 = self._cur_q.copy()
        self._frames = np.zeros(n, dtype=np.int64)
        self._fresh = np.ones(n, dtype=bool)
        self._t = -math.inf
        self._t_floor = np.full(n, -math.inf)
        self._status = np.zeros(n, dtype=np.int8)
        self.events_processed = np.zeros(n, dtype=np.int64)
        self._segment_starts_at_update = False
        for k in self._keys.values():
            k.reset()

    @property
    def mode(self) -> str:
        """Interpolation mode of every walker; settable at any time."""
        return self._mode

    @mode.setter
    def mode(self, value: str) -> None:
        self._mode = check_mode(value)
        self._restart_segments()

    @property
    def per_frame(self) -> bool:
        """The lecture's frame-counted form (True) or time-based (False); settable at any time."""
        return self._per_frame

    @per_frame.setter
    def per_frame(self, value: bool) -> None:
        self._per_frame = bool(value)
        self._restart_segments()

    @property
    def interpolating(self) -> bool:
        """The lecture's key 1: False behaves like mode "none"."""
        return self._with_interpolation

    @interpolating.setter
    def interpolating(self, value: bool) -> None:
        self._with_interpolation = bool(value)
        self._restart_segments()

    @property
    def effective_mode(self) -> str:
        return self._mode if self._with_interpolation else interp.MODE_NONE

    @property
    def time(self) -> float:
        """Time (s) of the last update (-inf before the first)."""
        return self._t

    @staticmethod
    def _ro(a: NDArray[Any]) -> NDArray[Any]:
        v = a.view()
        v.flags.writeable = False
        return v

    @property
    def positions(self) -> Vec:
        """(n, 3) current positions (m), on the ground when ``on_ground``."""
        return self._ro(self._shown)

    @property
    def orientations(self) -> Vec:
        """(n, 4) current orientations (w, x, y, z)."""
        return self._ro(self._cur_q)

    @property
    def target_positions(self) -> Vec:
        """(n, 3) target positions p_t (m)."""
        return self._ro(self._target_p)

    @property
    def target_orientations(self) -> Vec:
        """(n, 4) target orientations q_t."""
        return self._ro(self._target_q)

    @property
    def model_matrices(self) -> Vec:
        """(n, 4, 4) world_from_body of the current poses (a new array)."""
        w, x, y, z = (self._cur_q[:, i] for i in range(4))
        m = np.zeros((self._n, 4, 4))
        m[:, 0, 0] = 1 - 2 * (y * y + z * z)
        m[:, 0, 1] = 2 * (x * y - w * z)
        m[:, 0, 2] = 2 * (x * z + w * y)
        m[:, 1, 0] = 2 * (x * y + w * z)
        m[:, 1, 1] = 1 - 2 * (x * x + z * z)
        m[:, 1, 2] = 2 * (y * z - w * x)
        m[:, 2, 0] = 2 * (x * z - w * y)
        m[:, 2, 1] = 2 * (y * z + w * x)
        m[:, 2, 2] = 1 - 2 * (x * x + y * y)
        m[:, :3, 3] = self._shown
        m[:, 3, 3] = 1.0
        return m

    @property
    def status_codes(self) -> NDArray[np.int8]:
        """(n,) index into STATUS_NAMES of each walker's last step."""
        return self._ro(self._status)

    @property
    def status(self) -> NDArray[np.str_]:
        """(n,) "ok" or why the walker's last step was refused ("no ground ahead")."""
        return np.array(STATUS_NAMES)[self._status]

    def held(self, action: str) -> NDArray[np.bool_]:
        """(n,) whether each walker's key for ``action`` is down."""
        return self._ro(self._keys[check_action(action)].held)

    # ------------------------------------------------------------------ input

    def _times(self, t: ArrayLike, m: int) -> Vec:
        ta = np.broadcast_to(np.asarray(t, dtype=np.float64), (m,)).copy()
        if not np.all(np.isfinite(ta)):
            raise UsageError("t: must be finite")
        return ta

    def press(self, action: str, t: ArrayLike, which: ArrayLike | None = None) -> None:
        """Key for ``action`` down at time t (s) for the walkers ``which`` selects (None = all)."""
        idx = _as_index(which, self._n)
        self._keys[check_action(action)].press(idx, self._times(t, idx.size))

    def release(self, action: str, t: ArrayLike, which: ArrayLike | None = None) -> None:
        """Key for ``action`` up at time t (s) for the walkers ``which`` selects (None = all)."""
        idx = _as_index(which, self._n)
        self._keys[check_action(action)].release(idx, self._times(t, idx.size))

    # ------------------------------------------------------------------ time

    def update(self, t: float) -> None:
        """Advance every walker to time t (s), as Walker.update does; earlier t is ignored."""
        t = float(t)
        if not math.isfinite(t):
            raise UsageError(f"t: must be a finite number, got {t!r}")
        if t < self._t:
            return
        if self._segment_starts_at_update:
            self._seg_t0[:] = t
            np.maximum(self._t_floor, t, out=self._t_floor)
            self._segment_starts_at_update = False
        rounds = self._event_rounds(t)
        mode = self.effective_mode
        if rounds and self._per_frame and mode == interp.MODE_LINEAR:
            # as the Walker: this frame first ends its share of the running split
            has_event = np.unique(np.concatenate([r[0] for r in rounds]))
            self._linear_frame(has_event)
        for idx, te, act in rounds:
            self._process_round(idx, te, act)
        self._t = t
        self._advance_all(t)

    def _event_rounds(self, t: float) -> list[tuple[NDArray[np.int64], Vec, NDArray[np.int64]]]:
        """The events with time <= t as rounds of distinct walkers, each in time order."""
        parts = []
        for a, action in enumerate(ACTIONS):
            w, te = self._keys[action].pop_until(t)
            if w.size:
                parts.append((w, te, np.full(w.size, a, dtype=np.int64)))
        if not parts:
            return []
        w = np.concatenate([p[0] for p in parts])
        te = np.concatenate([p[1] for p in parts])
        act = np.concatenate([p[2] for p in parts])
        counts = np.bincount(w, minlength=self._n)
        if counts.max() <= 1:
            return [(w, te, act)]
        # order by (walker, time, action), then the r-th event of each walker goes to round r
        order = np.lexsort((act, te, w))
        w, te, act = w[order], te[order], act[order]
        first = np.cumsum(counts) - counts
        rank = np.arange(w.size) - first[w]
        return [(w[rank == r], te[rank == r], act[rank == r]) for r in range(int(rank.max()) + 1)]

    def _process_round(self, idx: NDArray[np.int64], te: Vec, act: NDArray[np.int64]) -> None:
        """One event for each walker idx (distinct), at times te: the Walker's _process_event."""
        te = np.maximum(te, self._t_floor[idx])
        self._t_floor[idx] = te
        self.events_processed[idx] += 1
        turn_sign = np.array([_TURN_SIGN[a] for a in ACTIONS])[act]
        move_sign = np.array([_MOVE_SIGN[a] for a in ACTIONS])[act]
        heading = self._heading[idx]
        is_turn = turn_sign != 0.0
        if is_turn.any():
            heading[is_turn] = _quat_mul_yaw(heading[is_turn], turn_sign[is_turn] * self.turn / 2.0)
        new_p = self._target_p[idx]
        new_gz = self._target_ground_z[idx]
        accepted = np.ones(idx.size, dtype=bool)
        mv = np.flatnonzero(~is_turn)
        if mv.size:
            fwd = _forward_of(heading[mv])
            xy = np.empty((mv.size, 2))
            xy[:, 0] = new_p[mv, 0] + move_sign[mv] * self.step * fwd[:, 0]
            xy[:, 1] = new_p[mv, 1] + move_sign[mv] * self.step * fwd[:, 1]
            gz, _, face = self.surface.ground_batch(xy, new_gz[mv] + self.step_height)
            ok = face >= 0
            self._status[idx[mv]] = np.where(ok, _OK, _NO_GROUND)
            accepted[mv[~ok]] = False
            good = mv[ok]
            new_p[good, 0] = xy[ok, 0]
            new_p[good, 1] = xy[ok, 1]
            new_p[good, 2] = gz[ok] + self.height
            new_gz[good] = gz[ok]
        sel = np.flatnonzero(accepted)
        if sel.size == 0:
            return
        i_acc = idx[sel]
        p0, q0 = self._line_pose_at(i_acc, te[sel])
        q_t = heading[sel] / np.linalg.norm(heading[sel], axis=1)[:, None]
        flip = np.einsum("ij,ij->i", q_t, q0) < 0.0
        q_t[flip] *= -1.0
        self._heading[i_acc] = heading[sel]
        self._target_q[i_acc] = q_t
        self._target_p[i_acc] = new_p[sel]
        self._target_ground_z[i_acc] = new_gz[sel]
        self._seg_t0[i_acc] = te[sel]
        self._seg_p0[i_acc] = p0
        self._seg_q0[i_acc] = q0
        self._frames[i_acc] = 0
        self._fresh[i_acc] = True

    def _line_pose_at(self, idx: NDArray[np.int64], te: Vec) -> tuple[Vec, Vec]:
        """The straight-line pose of walkers idx at times te (the Walker's _line_pose_at)."""
        mode = self.effective_mode
        if mode == interp.MODE_NONE:
            return self._target_p[idx], self._target_q[idx]
        if self._per_frame:
            return self._cur_p[idx], self._cur_q[idx]
        p = np.empty((idx.size, 3))
        q = np.empty((idx.size, 4))
        kernel = kern.pick(kern.segment_pose_at_serial, kern.segment_pose_at_parallel, idx.size)
        kernel(
            idx, te, _MODE_CODE[mode], self.event_rate, self._seg_t0, self._seg_p0,
            self._seg_q0, self._target_p, self._target_q, p, q,
        )  # fmt: skip
        return p, q

    def _linear_frame(self, idx: NDArray[np.int64]) -> None:
        kernel = kern.pick(kern.linear_frame_serial, kern.linear_frame_parallel, idx.size)
        kernel(
            idx, self.event_rate / self.assumed_fps, self._frames, self._fresh, self._seg_p0,
            self._seg_q0, self._target_p, self._target_q, self._cur_p, self._cur_q,
        )  # fmt: skip

    def _advance_all(self, t: float) -> None:
        """Every walker's current pose at t in the mode in force, then the shown positions."""
        mode = self.effective_mode
        if mode == interp.MODE_NONE:
            np.copyto(self._cur_p, self._target_p)
            np.copyto(self._cur_q, self._target_q)
        elif not self._per_frame:
            kernel = kern.pick(
                kern.advance_time_based_serial, kern.advance_time_based_parallel, self._n
            )
            kernel(
                t, _MODE_CODE[mode], self.event_rate, self._seg_t0, self._seg_p0, self._seg_q0,
                self._target_p, self._target_q, self._cur_p, self._cur_q,
            )  # fmt: skip
        elif mode == interp.MODE_LINEAR:
            self._linear_frame(self._all)
        else:
            kernel = kern.pick(kern.lecture_step_serial, kern.lecture_step_parallel, self._n)
            kernel(self._target_p, self._target_q, self._cur_p, self._cur_q)
        self._show()

    def _show(self) -> None:
        if not self.on_ground:
            np.copyto(self._shown, self._cur_p)
            return
        n = self._n
        kern.pick(kern.ground_inputs_serial, kern.ground_inputs_parallel, n)(
            self._cur_p, self.height, self.step_height, self._xy, self._zref
        )
        gz, _, _ = self.surface.ground_batch(self._xy, self._zref)
        kern.pick(kern.show_serial, kern.show_parallel, n)(
            self.height, self._cur_p, np.ascontiguousarray(gz, dtype=np.float64), self._shown
        )

    def _restart_segments(self) -> None:
        """New segments from the current poses at the last update time (mode changes)."""
        if self.effective_mode == interp.MODE_NONE:
            np.copyto(self._cur_p, self._target_p)
            np.copyto(self._cur_q, self._target_q)
            self._show()
        self._seg_t0[:] = self._t
        np.copyto(self._seg_p0, self._cur_p)
        np.copyto(self._seg_q0, self._cur_q)
        self._frames[:] = 0
        self._fresh[:] = True
        np.maximum(self._t_floor, self._t, out=self._t_floor)
        self._segment_starts_at_update = self._t == -math.inf


def _random_starts(surface: Any, n: int) -> Vec:
    """n (x, y, heading) uniformly at random over the surface's xy bounds where there is ground."""
    bounds = getattr(surface, "bounds", None)
    if bounds is None:
        raise UsageError("starts: this surface has no bounds; pass an (n, 3) array of starts")
    (x0, y0, _), (x1, y1, _) = bounds
    rng = np.random.default_rng(CROWD_SEED)
    out = np.empty((n, 3))
    todo = np.arange(n)
    for _ in range(PLACEMENT_TRIES):
        xy = np.column_stack((rng.uniform(x0, x1, todo.size), rng.uniform(y0, y1, todo.size)))
        _, _, face = surface.ground_batch(xy, None)
        ok = face >= 0
        out[todo[ok], :2] = xy[ok]
        todo = todo[~ok]
        if todo.size == 0:
            break
    if todo.size:
        raise UsageError(f"starts: found ground for only {n - todo.size} of {n} random starts")
    out[:, 2] = rng.uniform(-math.pi, math.pi, n)
    return out
