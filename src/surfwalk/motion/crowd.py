"""The Crowd: N walkers, the state arrays of the one motion model (motion/_kernels.py).

Conventions as in :mod:`surfwalk.motion.walker` (Z up, body x forward, metres, seconds, radians,
quaternions (w, x, y, z)). A :class:`~surfwalk.motion.walker.Walker` is a Crowd of one, so a
crowd and N Walkers run the same compiled code and give the same poses.

A tick (``update(t)``) is one compiled pass over the walkers (``_kernels.tick``, on all cores
from PARALLEL_MIN_WALKERS walkers): for each walker its due key events in (time, action) order,
each step with its ground queries and rules inline, then its shown pose at t. The ground is the
surface's own compiled query: the heightfield one on a surface made from a heightmap, else the
grid index's. When no event is due and every pose is final (mode "none", or every linear split
arrived, nothing falling or settling), a tick costs nothing.

Keys: each walker has, per action, its current hold (press time, release time, next event index)
and one older released hold still delivering events (a tap and a new press between two updates).
A third hold of one key between two updates drops the oldest's undelivered events.
"""

from __future__ import annotations

import math
import os
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray

from surfwalk.errors import UsageError
from surfwalk.motion import _kernels as kern
from surfwalk.motion import interpolation as interp
from surfwalk.motion.coverage import coverage_of
from surfwalk.motion.params import STATUSES, MotionParams, params_from
from surfwalk.motion.switches import InterpolationSwitches, check_finite
from surfwalk.motion.timing import FpsMeter

Vec = NDArray[np.float64]

#: The actions, in the order events at equal times are processed (the kernels' codes 0..3).
ACTIONS: tuple[str, ...] = ("forward", "back", "left", "right")
#: Status strings by code (``Crowd.status`` holds codes into this): the one enumeration.
STATUS_NAMES: tuple[str, ...] = STATUSES
assert STATUS_NAMES[kern.ST_FALLING] == "falling" and STATUS_NAMES[kern.ST_LEDGE] == "ledge"

#: Seed of the random placement of ``Crowd(surface, n)``.
CROWD_SEED = 557
#: Random placement draws this many candidate points per walker before giving up on ground.
PLACEMENT_TRIES = 20

_POOL: list[ThreadPoolExecutor] = []


def tick_threads() -> int:
    """Threads a large crowd's tick runs on: numba's thread count (NUMBA_NUM_THREADS)."""
    return max(1, int(getattr(numba.config, "NUMBA_NUM_THREADS", os.cpu_count() or 1)))


def _pool() -> ThreadPoolExecutor:
    """The one thread pool of the crowds' ticks (made on first use, and again in a forked child,
    which has none of its parent's threads)."""
    if not _POOL:
        _POOL.append(ThreadPoolExecutor(tick_threads(), thread_name_prefix="surfwalk-tick"))
    return _POOL[0]


os.register_at_fork(after_in_child=_POOL.clear)


_MODE_CODE = {interp.MODE_NONE: 0, interp.MODE_LINEAR: 1, interp.MODE_EXPONENTIAL: 2}


def check_action(action: str) -> str:
    """``action`` if it is one of ACTIONS, else UsageError."""
    if action not in ACTIONS:
        raise UsageError(
            f"action: unknown action {action!r} (expected one of {', '.join(ACTIONS)})"
        )
    return action


def start_array(start: ArrayLike) -> Vec:
    """``start`` as a finite (3,) array (x m, y m, heading rad), else UsageError naming it."""
    try:
        s = np.asarray(start, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        s = np.empty(0)
    if s.shape != (3,) or not np.all(np.isfinite(s)):
        raise UsageError(
            f"start: expected three finite numbers (x m, y m, heading rad), got {start!r}"
        )
    return s


def default_start_of(surface: object) -> tuple[float, float, float]:
    """The surface's ``default_start`` (x, y, heading) — an attribute or a method."""
    ds = getattr(surface, "default_start", None)
    if callable(ds):
        ds = ds()
    if ds is None:
        raise UsageError("start: the surface has no default start; pass start=(x, y, heading)")
    x, y, h = (float(v) for v in ds)
    return x, y, h


def grounded_start(surface: Any, start: ArrayLike | None) -> Vec:
    """One walker's ``start`` (None: the surface's default) as (3,), with ground under it, else
    UsageError naming it."""
    s = start_array(default_start_of(surface) if start is None else start)
    hit = surface.ground(float(s[0]), float(s[1]), math.inf)
    if hit is None or not math.isfinite(hit.z):
        raise UsageError(f"start: no ground under x={s[0]:g}, y={s[1]:g}")
    return s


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


class _Keys:
    """The holds of every walker: rows a (the current hold of ACTIONS[a]) and a + 4 (an older
    released hold of it still delivering events), (8, n) arrays read by the tick kernel.

    Event times are t_press + k/rate, the formula of timing.KeyRepeat, bit for bit.
    """

    def __init__(self, n: int) -> None:
        self.t_press = np.zeros((8, n))
        self.t_release = np.full((8, n), -math.inf)  # +inf while held; -inf: no hold
        self.k = np.zeros((8, n), dtype=np.int64)
        self.pending = np.zeros((8, n), dtype=np.bool_)  # the hold may still have events
        self.next_te = np.full((8, n), math.inf)  # next event time of a pending hold, else inf
        self.next_any = np.full(n, math.inf)  # per walker: at most its least next_te
        self.held = np.zeros((4, n), dtype=np.bool_)
        self.next_time = math.inf  # no pending event before this (a lower bound)

    def press(self, a: int, idx: NDArray[np.int64], t: Vec) -> None:
        up = ~self.held[a, idx]
        new, tn = idx[up], t[up]
        old = new[self.pending[a, new]]
        if old.size:  # a released hold with events not yet delivered: it becomes the older one
            for arr in (self.t_press, self.t_release, self.k, self.pending, self.next_te):
                arr[a + 4, old] = arr[a, old]
        self.t_press[a, new] = tn
        self.t_release[a, new] = math.inf
        self.k[a, new] = 0
        self.held[a, new] = True
        self.pending[a, new] = True
        self.next_te[a, new] = tn  # t_press + 0/rate
        self.next_any[new] = np.minimum(self.next_any[new], tn)
        if tn.size:
            self.next_time = min(self.next_time, float(tn.min()))

    def release(self, a: int, idx: NDArray[np.int64], t: Vec) -> None:
        m = self.held[a, idx]
        sel, ts = idx[m], t[m]
        # timing._hold_end: never before just after the press, so the press event counts
        self.t_release[a, sel] = np.maximum(ts, np.nextafter(self.t_press[a, sel], math.inf))
        self.held[a, sel] = False

    def reset(self) -> None:
        self.t_release[:] = -math.inf
        self.held[:] = False
        self.pending[:] = False
        self.next_te[:] = math.inf
        self.next_any[:] = math.inf
        self.k[:] = 0
        self.next_time = math.inf


def ground_of(surface: Any) -> tuple[int, Vec, Vec]:
    """(kind, heights, buffer) of the surface's compiled ground query for the tick kernel.

    A Surface whose ground query is the heightfield one (made from a heightmap, no walkable
    mask): GROUND_HEIGHTFIELD, its heights and (dx, dy, x0, y0); any other Surface: GROUND_GRID,
    its vertices and its grid index's buffer (the walkable faces only).
    """
    from surfwalk.surface import Surface
    from surfwalk.surface.heightfield import HeightfieldIndex

    if not isinstance(surface, Surface):
        raise UsageError(f"surface: expected a surfwalk Surface, got {type(surface).__name__}")
    hf = surface.heightfield
    if hf is not None and isinstance(surface._index("auto"), HeightfieldIndex):
        z = np.ascontiguousarray(hf.z, dtype=np.float64)  # as HeightfieldIndex stores it
        grid = np.array([hf.dx, hf.dy, hf.x0, hf.y0], dtype=np.float64)
        return kern.GROUND_HEIGHTFIELD, z, grid
    index = surface._index("grid")
    index.mark_single_layers()  # where the hinted query may trust its hint (grid_ground)
    return kern.GROUND_GRID, index.vertices, index._buf


class Crowd(InterpolationSwitches):
    """N walkers moved at once by the one motion model; one MotionParams for all.

    ``starts`` is an int n (placed at random where there is ground, seeded, random headings) or an
    (n, 3) array of (x, y, heading); ``params`` a MotionParams (None: the defaults), keyword
    ``options`` on top. ``press(action, t, which)`` / ``release(action, t, which)`` act on the
    walkers ``which`` selects (index array or bool mask; None = all); t is a time (s) or one per
    selected walker. Properties are read-only views, valid until the next update.
    """

    def __init__(
        self,
        surface: Any,
        starts: int | ArrayLike | None = None,
        params: MotionParams | None = None,
        **options: Any,
    ) -> None:
        self._set_params(params_from(params, options, "Crowd"))
        self._bind(surface)
        self._starts = self._resolve_starts(surface, starts)
        n = self._n = self._starts.shape[0]
        z, normal, face = surface.ground_batch(self._starts[:, :2], None)
        bad = np.flatnonzero(face < 0)
        if bad.size:
            i = int(bad[0])
            raise UsageError(
                f"starts: no ground under {bad.size} of {n} starts "
                f"(first: #{i} at x={self._starts[i, 0]:g}, y={self._starts[i, 1]:g})"
            )
        self._start_ground = (np.array(z, dtype=np.float64), np.array(normal, dtype=np.float64))
        self._F = np.zeros((n, kern.NF))
        self._I = np.zeros((n, kern.NI), dtype=np.int64)
        self._keys = _Keys(n)
        chunks = 1
        if n >= kern.PARALLEL_MIN_WALKERS:
            chunks = max(tick_threads(), n // kern.TICK_CHUNK)
        self._summary = np.empty((kern.N_SUMMARY, chunks))
        self._fps = FpsMeter()
        self.reset()

    def _bind(self, surface: Any) -> None:
        self._ground = ground_of(surface)
        # the options, then (on a mesh) the coverage grid's cells (motion/coverage.py)
        cells, (x0, y0, inv_s) = np.zeros((0, 0)), (0.0, 0.0, 0.0)
        if self._ground[0] == kern.GROUND_GRID:
            cells, (x0, y0, inv_s) = coverage_of(surface)
        self._prm = np.concatenate((np.zeros(kern.N_PARAMS), cells.reshape(-1)))
        K = kern
        self._prm[[K.P_COV_X0, K.P_COV_Y0, K.P_COV_INV_S]] = x0, y0, inv_s
        self._prm[[K.P_COV_NX, K.P_COV_NY]] = cells.shape[1], cells.shape[0]
        obstacles = surface.obstacles
        self._obstacles = obstacles.buf
        self._has_obstacles = obstacles.n_obstacles > 0
        self._surface = surface

    @property
    def surface(self) -> Any:
        """The surface walked on (settable: the next update walks on the new one)."""
        return self._surface

    @surface.setter
    def surface(self, value: Any) -> None:
        self._bind(value)

    @staticmethod
    def _resolve_starts(surface: Any, starts: int | ArrayLike | None) -> Vec:
        if starts is None:
            return np.array([default_start_of(surface)], dtype=np.float64)
        if isinstance(starts, int | np.integer) and not isinstance(starts, bool):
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
        F, K = self._F, kern
        F[:] = 0.0
        self._I[:] = 0
        yaw = self._starts[:, 2]
        gz, normal = self._start_ground
        head = F[:, K.F_HEAD : K.F_HEAD + 4]
        head[:, 0] = np.cos(yaw / 2.0)
        head[:, 3] = np.sin(yaw / 2.0)
        F[:, K.F_TN : K.F_TN + 3] = normal
        kern.orient_targets(F, self.params.orient == "surface")  # as every event orients
        F[:, K.F_TP] = self._starts[:, 0]
        F[:, K.F_TP + 1] = self._starts[:, 1]
        F[:, K.F_TP + 2] = gz + self.height
        F[:, K.F_TGZ] = gz
        F[:, K.F_CP : K.F_CP + 3] = F[:, K.F_TP : K.F_TP + 3]
        F[:, K.F_CQ : K.F_CQ + 4] = F[:, K.F_TQ : K.F_TQ + 4]
        F[:, K.F_SH : K.F_SH + 3] = F[:, K.F_TP : K.F_TP + 3]
        F[:, K.F_SEG_T0] = -math.inf
        F[:, K.F_SEG_P0 : K.F_SEG_P0 + 3] = F[:, K.F_CP : K.F_CP + 3]
        F[:, K.F_SEG_Q0 : K.F_SEG_Q0 + 4] = F[:, K.F_CQ : K.F_CQ + 4]
        kern.rot_setup_all(F)
        F[:, K.F_FLOOR] = -math.inf
        F[:, K.F_FALL_LAND] = -math.inf
        F[:, K.F_POP_U] = math.inf
        self._I[:, K.I_FRESH] = 1
        self._t = -math.inf
        self._segment_starts_at_update = False
        self._at_rest = False
        self._keys.reset()
        self._fps = FpsMeter()

    def _switched(self) -> None:
        self._restart_segments()

    @staticmethod
    def _ro(a: NDArray[Any]) -> NDArray[Any]:
        v = a.view()
        v.flags.writeable = False
        return v

    def _cols(self, start: int, width: int) -> Vec:
        return self._ro(self._F[:, start : start + width])

    @property
    def positions(self) -> Vec:
        """(n, 3) shown positions (m): on the ground when ``on_ground``, falling, smoothed."""
        return self._cols(kern.F_SH, 3)

    @property
    def orientations(self) -> Vec:
        """(n, 4) current orientations (w, x, y, z)."""
        return self._cols(kern.F_CQ, 4)

    @property
    def target_positions(self) -> Vec:
        """(n, 3) target positions p_t (m)."""
        return self._cols(kern.F_TP, 3)

    @property
    def target_orientations(self) -> Vec:
        """(n, 4) target orientations q_t."""
        return self._cols(kern.F_TQ, 4)

    @property
    def model_matrices(self) -> Vec:
        """(n, 4, 4) world_from_body of the current poses (a new array)."""
        q = self._F[:, kern.F_CQ : kern.F_CQ + 4]
        w, x, y, z = (q[:, i] for i in range(4))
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
        m[:, :3, 3] = self._F[:, kern.F_SH : kern.F_SH + 3]
        m[:, 3, 3] = 1.0
        return m

    @property
    def status(self) -> NDArray[np.int64]:
        """(n,) each walker's status: codes into STATUSES ("ok", "no ground", ...)."""
        return self._ro(self._I[:, kern.I_STATUS])

    @property
    def status_codes(self) -> NDArray[np.int64]:
        """(n,) the same codes as ``status`` (the older name)."""
        return self.status

    @property
    def status_names(self) -> NDArray[np.str_]:
        """(n,) each walker's status as its name in STATUSES."""
        return np.array(STATUS_NAMES)[self._I[:, kern.I_STATUS]]

    @property
    def events_processed(self) -> NDArray[np.int64]:
        """(n,) key events each walker has processed."""
        return self._ro(self._I[:, kern.I_EVENTS])

    @property
    def falling(self) -> NDArray[np.bool_]:
        """(n,) whether each walker is in a fall at the last update's time."""
        return self._F[:, kern.F_FALL_LAND] > self._t

    def held(self, action: str) -> NDArray[np.bool_]:
        """(n,) whether each walker's key for ``action`` is down."""
        return self._ro(self._keys.held[ACTIONS.index(check_action(action))])

    @property
    def measured_fps(self) -> float:
        """The frame rate measured over the updates (FpsMeter's window), 0 before two updates."""
        return self._fps.fps

    # ------------------------------------------------------------------ input

    def _times(self, t: ArrayLike, m: int) -> Vec:
        try:
            ta = np.broadcast_to(np.asarray(t, dtype=np.float64), (m,)).copy()
        except (TypeError, ValueError):
            raise UsageError(f"t: expected a time (s) or one per walker, got {t!r}") from None
        if not np.all(np.isfinite(ta)):
            raise UsageError("t: must be finite")
        return ta

    def press(self, action: str, t: ArrayLike, which: ArrayLike | None = None) -> None:
        """Key for ``action`` down at time t (s) for the walkers ``which`` selects (None = all)."""
        a = ACTIONS.index(check_action(action))
        idx = _as_index(which, self._n)
        self._keys.press(a, idx, self._times(t, idx.size))

    def release(self, action: str, t: ArrayLike, which: ArrayLike | None = None) -> None:
        """Key for ``action`` up at time t (s) for the walkers ``which`` selects (None = all)."""
        a = ACTIONS.index(check_action(action))
        idx = _as_index(which, self._n)
        self._keys.release(a, idx, self._times(t, idx.size))

    # ------------------------------------------------------------------ time

    def update(self, t: float) -> None:
        """Advance every walker to time t (s): due events in order, then the poses at t.

        A t before the previous update's is ignored (nothing changes).
        """
        t = check_finite("t", t)
        if t < self._t:
            return
        self._fps.tick(t)
        if self._segment_starts_at_update:
            self._F[:, kern.F_SEG_T0] = t
            np.maximum(self._F[:, kern.F_FLOOR], t, out=self._F[:, kern.F_FLOOR])
            self._segment_starts_at_update = False
        keys = self._keys
        if self._at_rest and t + self.params.event_tolerance < keys.next_time:
            self._t = t  # every pose is final until the next event: nothing to compute
            return
        kind, hz, gb = self._ground
        prm = self._fill_params(t, kind)
        args = (
            prm, keys.t_press, keys.t_release, keys.k, keys.pending, keys.next_te, keys.next_any,
            self._F, self._I, hz, gb, self._obstacles, self._summary,
        )  # fmt: skip
        chunks = self._summary.shape[1]
        if chunks == 1:
            kern.tick(*args, 0)
        else:  # the chunks on threads (the kernel releases the GIL), each takes the next free
            for _ in _pool().map(lambda k: kern.tick(*args, k), range(chunks)):
                pass
        keys.next_time = float(self._summary[kern.S_NEXT].min())
        self._t = t
        self._at_rest = self._poses_final(t)

    def _fill_params(self, t: float, kind: int) -> Vec:
        p, prm, K = self.params, self._prm, kern
        fps = interp.LECTURE_FPS
        if p.measured_fps:
            fps = self._fps.fps or interp.LECTURE_FPS
        else:
            fps = float(p.assumed_fps)
        prm[K.P_T] = t
        prm[K.P_RATE] = p.event_rate
        prm[K.P_RATIO] = p.event_rate / fps
        prm[K.P_TURN] = p.turn
        prm[K.P_STEP] = p.step
        prm[K.P_HEIGHT] = p.height
        prm[K.P_STEP_HEIGHT] = p.step_height
        prm[K.P_MODE] = _MODE_CODE[self.effective_mode]
        prm[K.P_PER_FRAME] = p.per_frame
        prm[K.P_ON_GROUND] = p.on_ground
        prm[K.P_SLOPE_LIMIT] = p.max_slope < math.pi / 2
        prm[K.P_COS_SLOPE] = math.cos(p.max_slope)
        prm[K.P_MAX_UP] = p.max_step_up
        prm[K.P_MAX_DOWN] = p.max_step_down
        prm[K.P_LEDGE_FALL] = p.ledge == "fall"
        prm[K.P_GRAVITY] = p.gravity
        prm[K.P_ZTAU] = p.z_smoothing
        prm[K.P_RADIUS] = p.footprint_radius
        prm[K.P_SLIDE] = p.slide
        prm[K.P_COLLIDE] = p.collide and self._has_obstacles
        prm[K.P_TILT] = p.orient == "surface"
        prm[K.P_CONST_SPEED] = p.constant_speed
        prm[K.P_MAX_EVENTS] = p.max_events_per_update
        prm[K.P_GROUND_KIND] = kind
        prm[K.P_EVENT_TOL] = p.event_tolerance
        return prm

    def _poses_final(self, t: float) -> bool:
        """Whether no pose can change before the next event (then ticks are skipped).

        Exact: "none" shows the targets; the linear split's v is clamped at 1 once past one
        event period (time-based) or 1/ratio frames (frame-counted); and nothing falls, no pop is
        pending and no smoothing offset is left. The exponential modes never finish exactly.
        Read from the tick's summary (valid right after a tick).
        """
        mode = self.effective_mode
        summary, K = self._summary, kern
        if mode == interp.MODE_EXPONENTIAL:
            return False
        if mode == interp.MODE_LINEAR:
            if self._per_frame:
                if self.params.measured_fps:
                    return False
                ratio = self.event_rate / float(self.params.assumed_fps)
                if summary[K.S_FRAMES_MIN].min() * ratio < 1.0:  # -1: a split just started
                    return False
            elif (t - summary[K.S_SEG_T0_MAX].max()) * self.event_rate < 1.0:
                return False
        return not summary[K.S_BUSY].any()

    def _restart_segments(self) -> None:
        """New segments from the current poses at the last update time (mode changes, ...).

        Before the first update the segments start at the first update's time.
        """
        mode = _MODE_CODE[self.effective_mode]
        kern.restart_segments(self._F, self._I, self._t, mode)
        if mode == 0:
            self._F[:, kern.F_SH : kern.F_SH + 3] = self._F[:, kern.F_CP : kern.F_CP + 3]
        self._segment_starts_at_update = self._t == -math.inf
        self._at_rest = False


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
