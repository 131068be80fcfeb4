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
   next event index, next event time) — a compiled scan where a walker with nothing due costs one
   comparison.
2. They are processed in *rounds*: round r takes, for every walker that has one, its r-th event of
   this tick in time order (ties in ACTIONS order, as the Walker sorts them), so each round is one
   compiled step over distinct walkers. At 60 fps and 12 Hz a tick has one or two rounds; after a
   5 s hitch, as many as the busiest walker has events.
3. Steps query ``surface.ground_batch`` once per round; the interpolation to t is one compiled
   kernel over all walkers (each segment's slerp is prepared once, at its event); the on-ground
   re-projection is one more ``ground_batch``.
4. When no event came and every pose is final (mode "none", or every linear split arrived), the
   tick costs nothing.

On a Surface made from a heightmap (``surface.heightfield``, e.g. the built-in terrains), whose
ground query is the O(1) heightfield one, a tick is instead one compiled pass over the walkers
(``_crowd_kernels.tick_heightfield``, on all cores from PARALLEL_MIN_WALKERS walkers): for each
walker its due events in (time, action) order, each step's ground query inline, its pose at t and
the on-ground re-projection, with the same arithmetic as the steps above (the same helpers; the
heightfield query is HeightfieldIndex's, heights only). Walkers are independent, so walker by
walker equals round by round. A tick with a stashed tap (below) takes the general path.
100,000 walkers on ``hills``: ~4 ms per tick on 2 cores, ~7 ms on one (benchmarks/crowd.py).

Kernels are in :mod:`surfwalk.motion._crowd_kernels` (numba, cached; parallel for large batches).
One difference from separate Walkers, in a case a window does not produce: when a key is tapped
and pressed again between two updates, the tap's events are delivered at the next update even if
the press was stamped after that update's time.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from surfwalk.errors import UsageError
from surfwalk.motion import _crowd_kernels as kern
from surfwalk.motion import interpolation as interp
from surfwalk.motion.params import STATUSES, MotionParams, params_from
from surfwalk.motion.switches import InterpolationSwitches
from surfwalk.motion.walker import (
    ACTIONS,
    STATUS_NO_GROUND,
    STATUS_OK,
    check_action,
    default_start_of,
)
from surfwalk.surface.heightfield import one_thread_unless

Vec = NDArray[np.float64]

#: Status strings by code (``Crowd.status_codes`` indexes this): the one enumeration.
STATUS_NAMES: tuple[str, ...] = STATUSES
assert STATUS_NAMES[:2] == (STATUS_OK, STATUS_NO_GROUND)
_OK, _NO_GROUND = 0, 1

#: Seed of the random placement of ``Crowd(surface, n)``.
CROWD_SEED = 557
#: Smallest event buffer per action (events); it starts at one event per walker and grows.
EVENT_BUFFER_MIN = 1024
#: Random placement draws this many candidate points per walker before giving up on ground.
PLACEMENT_TRIES = 20

_MODE_CODE = {interp.MODE_NONE: 0, interp.MODE_LINEAR: 1, interp.MODE_EXPONENTIAL: 2}
# The kernels code actions by their index in ACTIONS: 0 forward, 1 back, 2 left, 3 right.
assert ACTIONS == ("forward", "back", "left", "right")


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


class _KeyStore:
    """The hold arrays of all four actions, (4, n) each, row a for ACTIONS[a] (see _Keys)."""

    def __init__(self, n: int) -> None:
        m = len(ACTIONS)
        self.t_press = np.zeros((m, n))
        self.t_release = np.full((m, n), -math.inf)
        self.k = np.zeros((m, n), dtype=np.int64)
        self.pending = np.zeros((m, n), dtype=bool)
        self.next_te = np.full((m, n), math.inf)


class _Keys:
    """The holds of one action for every walker: press time, release time, next event index.

    One hold per walker; a new press while an older released hold still has unpopped events
    moves those events to ``stash`` (rare: a tap and a new press within one frame). Event times
    are t_press + k/rate, the formula of timing.KeyRepeat, bit for bit.
    """

    def __init__(self, store: _KeyStore, a: int, rate: float) -> None:
        n = store.k.shape[1]
        self.rate = rate
        self.all = np.arange(n, dtype=np.int64)
        # rows of the store's (4, n) arrays: the heightfield tick kernel reads all four at once
        self.t_press = store.t_press[a]
        self.t_release = store.t_release[a]  # +inf while held; -inf: no hold
        self.k = store.k[a]
        self.held = np.zeros(n, dtype=bool)
        self.pending = store.pending[a]  # the hold may still have events to emit
        self.next_te = store.next_te[a]  # next event time of a pending hold, else inf
        self.stash: list[tuple[NDArray[np.int64], Vec]] = []  # (walker, time) events
        self.next_time = math.inf  # no pending event before this (a lower bound)
        # reused output of emit_events (grows after a long hitch)
        self._buf_w = np.empty(max(EVENT_BUFFER_MIN, n), dtype=np.int64)
        self._buf_t = np.empty(self._buf_w.size)
        self._next = np.empty(1)

    def press(self, idx: NDArray[np.int64], t: Vec) -> None:
        up = ~self.held[idx]
        new, tn = idx[up], t[up]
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
        self.next_te[new] = tn  # t_press + 0/rate
        if tn.size:
            self.next_time = min(self.next_time, float(tn.min()))

    def release(self, idx: NDArray[np.int64], t: Vec) -> None:
        m = self.held[idx]
        sel, ts = idx[m], t[m]
        # timing._hold_end: never before just after the press, so the press event counts
        self.t_release[sel] = np.maximum(ts, np.nextafter(self.t_press[sel], math.inf))
        self.held[sel] = False

    def _emit(self, cand: NDArray[np.int64], t: float) -> tuple[NDArray[np.int64], Vec]:
        """The events of holds ``cand`` with time <= t (before their release), as flat arrays.

        t = inf only for released holds (finite release), so the count is finite.
        """
        args = (
            cand, t, self.rate, self.t_press, self.t_release, self.k, self.pending, self.next_te,
        )  # fmt: skip
        ws, ts = [], []
        while True:
            written, missing = kern.emit_events(*args, self._buf_w, self._buf_t, self._next)
            ws.append(self._buf_w[:written].copy())
            ts.append(self._buf_t[:written].copy())
            if missing == 0:
                break
            size = max(2 * self._buf_w.size, missing)  # a long hitch: grow, emit the rest
            self._buf_w = np.empty(size, dtype=np.int64)
            self._buf_t = np.empty(size)
        return (ws[0], ts[0]) if len(ws) == 1 else (np.concatenate(ws), np.concatenate(ts))

    def pop_until(self, t: float) -> tuple[NDArray[np.int64], Vec]:
        """(walker, time) of every event with time <= t not returned before."""
        if t < self.next_time and not self.stash:
            return np.empty(0, dtype=np.int64), np.empty(0)
        w, te = self._emit(self.all, t)
        self.next_time = float(self._next[0])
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
        self.next_te[:] = math.inf
        self.k[:] = 0
        self.stash = []
        self.next_time = math.inf


class Crowd(InterpolationSwitches):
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
        params: MotionParams | None = None,
        **options: Any,
    ) -> None:
        self.surface = surface
        self._set_params(params_from(params, options, "Crowd"))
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
        self._counts = np.zeros(n, dtype=np.int64)  # scratch of build_rounds, kept all zero
        self._xy = np.empty((n, 2))
        self._zref = np.empty(n)
        self._key_store = _KeyStore(n)
        self._keys = {a: _Keys(self._key_store, i, self.event_rate) for i, a in enumerate(ACTIONS)}
        self._hf = _heightfield_of(surface)  # the grid of the inline heightfield tick, or None
        self._hf_source = surface
        # one chunk: the kernel runs on this thread (starting the pool costs more)
        chunks = max(1, n // kern.TICK_CHUNK) if n >= kern.PARALLEL_MIN_WALKERS else 1
        self._next_min = np.empty((len(ACTIONS), chunks))
        self._tick_params = np.empty(kern.N_TICK_PARAMS)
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
        what = "a number of walkers (int >= 1) or an (n, 3) array of (x m, y m, heading rad)"
        try:
            s = np.array(starts, dtype=np.float64)
        except (TypeError, ValueError):
            raise UsageError(f"starts: expected {what}, got {starts!r}") from None
        if s.ndim != 2 or s.shape[1] != 3 or s.shape[0] < 1:
            shown = repr(starts) if s.ndim == 0 else f"shape {s.shape}"
            raise UsageError(f"starts: expected {what}, got {shown}")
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
        self._seg_rot = np.empty((n, 6))  # the segments' prepared slerps (_crowd_kernels)
        kern.rot_setup_all(self._seg_q0, self._target_q, self._seg_rot)
        self._frames = np.zeros(n, dtype=np.int64)
        self._fresh = np.ones(n, dtype=bool)
        self._t = -math.inf
        self._t_floor = np.full(n, -math.inf)
        self._status = np.zeros(n, dtype=np.int8)
        self.events_processed = np.zeros(n, dtype=np.int64)
        self._segment_starts_at_update = False
        self._at_rest = False
        for k in self._keys.values():
            k.reset()

    def _switched(self) -> None:
        self._restart_segments()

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
        if self.surface is not self._hf_source:  # the surface was replaced
            self._hf, self._hf_source = _heightfield_of(self.surface), self.surface
        if self._hf is not None and not any(k.stash for k in self._keys.values()):
            self._tick_heightfield(t)
            return
        rounds, has_event = self._event_rounds(t)
        if not rounds and self._at_rest:
            self._t = t  # every pose is final until the next event: nothing to compute
            return
        mode = self.effective_mode
        if rounds and self._per_frame and mode == interp.MODE_LINEAR:
            # as the Walker: this frame first ends its share of the running split
            self._linear_frame(has_event)
        for idx, te, act in rounds:
            self._process_round(idx, te, act)
        self._t = t
        self._advance_all(t)
        self._at_rest = self._poses_final(t)

    def _tick_heightfield(self, t: float) -> None:
        """The whole tick in one compiled pass over the walkers (a heightfield surface)."""
        keys = list(self._keys.values())
        if self._at_rest and all(t < k.next_time for k in keys):
            self._t = t  # every pose is final until the next event: nothing to compute
            return
        assert self._hf is not None
        ks, (hz, dx, dy, x0, y0) = self._key_store, self._hf
        prm = self._tick_params
        prm[kern.P_T] = t
        prm[kern.P_RATE] = self.event_rate
        prm[kern.P_RATIO] = self.event_rate / self.assumed_fps
        prm[kern.P_TURN], prm[kern.P_STEP] = self.turn, self.step
        prm[kern.P_HEIGHT], prm[kern.P_STEP_HEIGHT] = self.height, self.step_height
        prm[kern.P_DX], prm[kern.P_DY], prm[kern.P_X0], prm[kern.P_Y0] = dx, dy, x0, y0
        with one_thread_unless(self._next_min.shape[1] > 1):
            self._tick_kernel(prm, ks, hz)
        for k, row in zip(keys, self._next_min, strict=True):
            k.next_time = float(row.min())
        self._t = t
        self._at_rest = self._poses_final(t)

    def _tick_kernel(self, prm: Vec, ks: _KeyStore, hz: Vec) -> None:
        kern.tick_heightfield(
            prm, _MODE_CODE[self.effective_mode], self._per_frame, self.on_ground, ks.t_press,
            ks.t_release, ks.k, ks.pending, ks.next_te, self._t_floor, self.events_processed,
            self._status, self._heading, self._target_p, self._target_q, self._target_ground_z,
            self._cur_p, self._cur_q, self._shown, self._seg_t0, self._seg_p0, self._seg_q0,
            self._seg_rot, self._frames, self._fresh, hz, self._next_min,
        )  # fmt: skip

    def _poses_final(self, t: float) -> bool:
        """Whether no pose can change before the next event (then ticks are skipped).

        Exact: "none" shows the targets; the linear split's v is clamped at 1 once past one
        event period (time-based) or 5 frames (frame-counted). The exponential modes never
        finish exactly, so they always compute.
        """
        mode = self.effective_mode
        if mode == interp.MODE_NONE:
            return True
        if mode != interp.MODE_LINEAR:
            return False
        if self._per_frame:
            ratio = self.event_rate / self.assumed_fps
            return bool(not self._fresh.any() and self._frames.min() * ratio >= 1.0)
        return bool((t - self._seg_t0.max()) * self.event_rate >= 1.0)

    def _event_rounds(
        self, t: float
    ) -> tuple[list[tuple[NDArray[np.int64], Vec, NDArray[np.int64]]], NDArray[np.int64]]:
        """The events with time <= t as rounds of distinct walkers, each walker's in time order;
        and the walkers that have events."""
        parts = []
        for a, action in enumerate(ACTIONS):
            w, te = self._keys[action].pop_until(t)
            if w.size:
                parts.append((w, te, np.full(w.size, a, dtype=np.int64)))
        if not parts:
            return [], np.empty(0, dtype=np.int64)
        w = np.concatenate([p[0] for p in parts])
        te = np.concatenate([p[1] for p in parts])
        act = np.concatenate([p[2] for p in parts])
        w, te, act, offsets, has_event = kern.build_rounds(w, te, act, self._counts)
        rounds = [
            (
                w[offsets[r] : offsets[r + 1]],
                te[offsets[r] : offsets[r + 1]],
                act[offsets[r] : offsets[r + 1]],
            )
            for r in range(len(offsets) - 1)
        ]
        return rounds, has_event

    def _process_round(self, idx: NDArray[np.int64], te: Vec, act: NDArray[np.int64]) -> None:
        """One event for each walker idx (distinct), at times te: the Walker's _process_event."""
        m = idx.size
        te_c = np.empty(m)
        new_h = np.empty((m, 4))
        xy = np.empty((m, 2))
        zref = np.empty(m)
        kern.pick(kern.round_begin_serial, kern.round_begin_parallel, m)(
            idx, te, act, self.turn, self.step, self.step_height, self._t_floor,
            self.events_processed, self._heading, self._target_p, self._target_ground_z,
            te_c, new_h, xy, zref,
        )  # fmt: skip
        gz = np.full(m, np.nan)
        moves = np.flatnonzero(act < 2)
        if moves.size:
            z, _, face = self.surface.ground_batch(xy[moves], zref[moves])
            gz[moves] = np.where(np.asarray(face) >= 0, z, np.nan)
        kern.pick(kern.round_commit_serial, kern.round_commit_parallel, m)(
            idx, te_c, act, new_h, xy, gz, _MODE_CODE[self.effective_mode], self._per_frame,
            self.event_rate, self.height, self._status, self._heading, self._target_p,
            self._target_q, self._target_ground_z, self._cur_p, self._cur_q, self._seg_t0,
            self._seg_p0, self._seg_q0, self._seg_rot, self._frames, self._fresh,
        )  # fmt: skip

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
            self._seg_q0, self._target_p, self._seg_rot, p, q,
        )  # fmt: skip
        return p, q

    def _linear_frame(self, idx: NDArray[np.int64]) -> None:
        kernel = kern.pick(kern.linear_frame_serial, kern.linear_frame_parallel, idx.size)
        kernel(
            idx, self.event_rate / self.assumed_fps, self._frames, self._fresh, self._seg_p0,
            self._seg_q0, self._target_p, self._seg_rot, self._cur_p, self._cur_q,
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
                self._target_p, self._seg_rot, self._cur_p, self._cur_q, self.height,
                self.step_height, self._xy, self._zref,
            )  # fmt: skip
            self._show(inputs_ready=True)
            return
        elif mode == interp.MODE_LINEAR:
            self._linear_frame(self._all)
        else:
            kernel = kern.pick(kern.lecture_step_serial, kern.lecture_step_parallel, self._n)
            kernel(self._target_p, self._target_q, self._cur_p, self._cur_q)
        self._show()

    def _show(self, inputs_ready: bool = False) -> None:
        """Shown positions from the current ones: re-projected onto the ground when on_ground.

        ``inputs_ready``: the advance kernel has already written the query inputs.
        """
        if not self.on_ground:
            np.copyto(self._shown, self._cur_p)
            return
        n = self._n
        if not inputs_ready:
            kern.pick(kern.ground_inputs_serial, kern.ground_inputs_parallel, n)(
                self._cur_p, self.height, self.step_height, self._xy, self._zref
            )
        gz, _, _ = self.surface.ground_batch(self._xy, self._zref)
        under = np.flatnonzero(np.isnan(gz))
        if under.size:
            # as the Walker: a straight line more than step_height under a crest takes the top
            gz = np.array(gz, dtype=np.float64)
            gz[under] = self.surface.ground_batch(self._xy[under], None)[0]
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
        kern.rot_setup_all(self._seg_q0, self._target_q, self._seg_rot)
        self._frames[:] = 0
        self._fresh[:] = True
        np.maximum(self._t_floor, self._t, out=self._t_floor)
        self._segment_starts_at_update = self._t == -math.inf
        self._at_rest = False


def _heightfield_of(surface: Any) -> tuple[Vec, float, float, float, float] | None:
    """(z, dx, dy, x0, y0) of a Surface made from a heightmap, whose ground_batch is then the
    heightfield query the tick kernel repeats inline; None for any other surface."""
    from surfwalk.surface import Surface

    hf = surface.heightfield if isinstance(surface, Surface) else None
    if hf is None:
        return None
    z = np.ascontiguousarray(hf.z, dtype=np.float64)  # as HeightfieldIndex stores it
    return z, float(hf.dx), float(hf.dy), float(hf.x0), float(hf.y0)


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
