"""Which crowd walkers to draw, and how: frustum culling and a level of detail by size on screen.

No GL here (the drawing is in :mod:`surfwalk.viewer.crowd_draw`). Every walker is a sphere of radius
R whose heading nose reaches ``meshes.NOSE_TIP_X`` R from its centre, so a sphere of
``BOUND_RADII`` R bounds it. Per frame and per walker:

1. Culling: the bounding sphere against the six planes of the view frustum (Gribb & Hartmann's
   planes of ``clip_from_world``, normalized): culled when it lies wholly outside one of them.
2. Size on screen: r_px = focal_px · R / w, w the centre's clip-space w (its distance in front of
   the eye along the view axis).
3. Level: ``LEVELS[0]`` ("sphere", the full mesh) from ``SPHERE_MIN_PX`` up, "low" (a coarse mesh)
   from ``LOW_MIN_PX`` up, "sprite" (a point sprite shaded as the sphere, nose and stripe
   included) from ``SPRITE_MIN_PX`` up, "dot" (a round point of one colour) below. Hysteresis: a
   walker keeps last frame's level until its size is ``HYSTERESIS`` (a ratio) beyond the threshold
   it crossed, so one that hovers at a threshold while the camera bobs does not flicker.
4. A sprite or dot whose centre is outside the viewport would be dropped whole by OpenGL (points
   are clipped by their centre) and its visible part would pop away at the screen's edge: such
   walkers are drawn "low" instead. A sprite is centred on the box around the sphere and its nose,
   up to ``SPRITE_SHIFT_RADII`` R from the sphere's centre, so the sphere's centre must be that far
   inside the screen's sides.

In the same pass (``select``) each drawn walker's row goes to its level's part of one float32
array (centre - origin, quaternion w x y z, walker index; each level in walker order), so the
crowd's state is read once per frame, row by row as it lies in memory, and the drawing code copies
each level's rows to the GPU as they are.

The pass is a compiled loop over the walkers (numba, cached; for crowds of more than
``PARALLEL_MIN_WALKERS``, on all cores: one equal chunk of walkers per thread, since numba's prange
hands each thread one block of iterations, and chunks of a fixed size left one thread two of
100,000 walkers' four chunks of 32,768 and the other one and a bit): the same steps in
vectorized numpy made a dozen (n, 9) temporaries and measured 20-100 ms for 100,000 walkers on the
shared 2-core machine. A Crowd's positions and orientations are columns of a wider per-walker state
array; the loop reads those views as they are (one pass touches each walker's cache lines once).
"""

from __future__ import annotations

import numba
import numpy as np
from numpy.typing import NDArray

from surfwalk.surface.heightfield import one_thread_unless
from surfwalk.viewer.meshes import NOSE_TIP_X

#: The levels of detail, finest first; ``CULLED`` marks a walker outside the view.
LEVELS = ("sphere", "low", "sprite", "dot")
SPHERE, LOW, SPRITE, DOT = 0, 1, 2, 3
CULLED = -1
#: A walker is drawn as the full sphere mesh from this radius on screen (pixels) up ...
SPHERE_MIN_PX = 32.0
#: ... as the coarse mesh from this radius (pixels) up (on llvmpipe a sprite below it costs less
#: than the mesh's triangles: at 2,000 walkers 12 px made the crowd's draw about 20 % dearer) ...
LOW_MIN_PX = 24.0
#: ... as a point sprite shaded as the sphere from this radius (pixels) up, and below it as a dot.
SPRITE_MIN_PX = 2.0
#: Hysteresis of the level thresholds (a ratio of the size on screen): a walker changes level only
#: when its size is this fraction beyond the threshold between its old and new level.
HYSTERESIS = 0.15
#: Radius of the sphere that bounds a walker and its nose, in sphere radii.
BOUND_RADII = NOSE_TIP_X
#: A point sprite's centre lies at most this far (sphere radii, in the view plane) from the sphere's:
#: the middle of the box around the unit disc and the nose reaching NOSE_TIP_X along the heading.
SPRITE_SHIFT_RADII = 0.5 * (NOSE_TIP_X - 1.0)
#: Floats per row of the instance array: centre 3, quaternion 4, walker index 1.
INSTANCE_FLOATS = 8
#: Crowds of more walkers than this are passed on all cores, one chunk per thread (smaller ones on
#: the calling thread).
PARALLEL_MIN_WALKERS = 32768


def frustum_planes(clip_from_world: NDArray[np.float64]) -> NDArray[np.float64]:
    """(6, 4) planes (a, b, c, d) of the view frustum of ``clip_from_world`` (4, 4), normalized so
    that a·x + b·y + c·z + d is the signed distance (m) of a point, positive inside
    (Gribb & Hartmann: w ± x, w ± y, w ± z >= 0 inside)."""
    m = np.asarray(clip_from_world, dtype=np.float64)
    planes = np.array(
        [m[3] + m[0], m[3] - m[0], m[3] + m[1], m[3] - m[1], m[3] + m[2], m[3] - m[2]]
    )
    norm = np.linalg.norm(planes[:, :3], axis=1, keepdims=True)
    return planes / np.where(norm > 0.0, norm, 1.0)  # an infinite far plane has no normal


@numba.njit(cache=True, inline="always")
def _level_of(size_px: float, sphere_px: float, low_px: float, sprite_px: float) -> int:
    """The level by size alone (no hysteresis)."""
    if size_px >= sphere_px:
        return SPHERE
    if size_px >= low_px:
        return LOW
    if size_px >= sprite_px:
        return SPRITE
    return DOT


# Indices into the pass's scalar parameters.
_FOCAL, _RADIUS, _EDGE_X, _EDGE_Y, _SPHERE_PX, _LOW_PX, _SPRITE_PX = range(7)


@numba.njit(cache=True, nogil=True, parallel=True)
def _select(
    p: NDArray[np.float64],
    q: NDArray[np.float64],
    has_q: bool,
    origin: NDArray[np.float64],
    m: NDArray[np.float64],
    planes: NDArray[np.float64],
    prm: NDArray[np.float64],
    prev: NDArray[np.int8],
    use_prev: bool,
    level: NDArray[np.int8],
    counts: NDArray[np.int64],
    rows: NDArray[np.float32],
    write_rows: bool,
    chunk: int,
) -> None:
    """Walkers [c·chunk, (c+1)·chunk) for each row c of ``counts`` (chunks, levels), on all
    threads: their levels, the chunk's counts per level, and the rows of chunk c's walkers at
    level lv in ``rows[lv, c·chunk : c·chunk + counts[c, lv]]``."""
    focal_px, radius = prm[_FOCAL], prm[_RADIUS]
    edge_x, edge_y = prm[_EDGE_X], prm[_EDGE_Y]
    sphere_px, low_px, sprite_px = prm[_SPHERE_PX], prm[_LOW_PX], prm[_SPRITE_PX]
    h = 1.0 + HYSTERESIS
    margin = -BOUND_RADII * radius
    for c in numba.prange(counts.shape[0]):
        lo = c * chunk
        for lv in range(counts.shape[1]):
            counts[c, lv] = 0
        for i in range(lo, min(p.shape[0], lo + chunk)):
            x, y, z = p[i, 0], p[i, 1], p[i, 2]
            visible = True
            for k in range(6):
                if planes[k, 0] * x + planes[k, 1] * y + planes[k, 2] * z + planes[k, 3] < margin:
                    visible = False
                    break
            if not visible:
                level[i] = CULLED
                continue
            w = m[3, 0] * x + m[3, 1] * y + m[3, 2] * z + m[3, 3]
            s = focal_px * radius / w if w > 0.0 else np.inf
            lv = _level_of(s, sphere_px, low_px, sprite_px)
            if use_prev and prev[i] >= 0:
                # Keep last frame's level while this size is within the band around the threshold.
                finest = _level_of(s * h, sphere_px, low_px, sprite_px)
                coarsest = _level_of(s / h, sphere_px, low_px, sprite_px)
                lv = min(max(int(prev[i]), finest), coarsest)
            if lv >= SPRITE:
                cx = m[0, 0] * x + m[0, 1] * y + m[0, 2] * z + m[0, 3]
                cy = m[1, 0] * x + m[1, 1] * y + m[1, 2] * z + m[1, 3]
                if abs(cx) + edge_x > w or abs(cy) + edge_y > w:  # a point would be dropped
                    lv = LOW
            level[i] = lv
            r = lo + counts[c, lv]
            counts[c, lv] += 1
            if write_rows:
                rows[lv, r, 0] = x - origin[0]
                rows[lv, r, 1] = y - origin[1]
                rows[lv, r, 2] = z - origin[2]
                if has_q:
                    for a in range(4):
                        rows[lv, r, 3 + a] = q[i, a]
                else:
                    rows[lv, r, 3] = 1.0
                    rows[lv, r, 4] = rows[lv, r, 5] = rows[lv, r, 6] = 0.0
                rows[lv, r, 7] = i


class CrowdLod:
    """Per-walker levels of detail, frame after frame (it keeps the last frame's levels for the
    hysteresis; a crowd of another size starts afresh). ``sphere_min_px`` / ``low_min_px`` /
    ``sprite_min_px``: the level thresholds (pixels of radius on screen), settable."""

    def __init__(self) -> None:
        self.sphere_min_px = SPHERE_MIN_PX
        self.low_min_px = LOW_MIN_PX
        self.sprite_min_px = SPRITE_MIN_PX
        self.levels = np.empty(0, dtype=np.int8)  #: last frame's level per walker, CULLED = -1
        self.counts = np.zeros(len(LEVELS), dtype=np.int64)  #: walkers per level, last frame
        self._prev = np.empty(0, dtype=np.int8)
        #: (len(LEVELS), n, INSTANCE_FLOATS) float32: the last ``select``'s rows, level by level.
        self._rows = np.empty((len(LEVELS), 0, INSTANCE_FLOATS), dtype=np.float32)
        self._chunk_counts = np.zeros((1, len(LEVELS)), dtype=np.int64)
        self._chunk = 1  #: walkers per chunk in the last ``select``

    def classify(
        self,
        positions: NDArray[np.float64],
        clip_from_world: NDArray[np.float64],
        focal_px: float,
        radius: float,
    ) -> NDArray[np.int8]:
        """(n,) level per walker (``SPHERE``, ``LOW``, ``SPRITE``, ``DOT`` or ``CULLED``) for
        centres ``positions`` (n, 3) (world), the view ``clip_from_world`` (4, 4), ``focal_px``
        pixels per unit of y / distance (the projection's y scale times half the viewport's
        height) and spheres of ``radius`` (m). Also kept as ``self.levels``, with the counts."""
        self.select(positions, None, None, clip_from_world, focal_px, radius)
        return self.levels

    def select(
        self,
        positions: NDArray[np.float64],
        orientations: NDArray[np.float64] | None,
        origin: NDArray[np.float64] | None,
        clip_from_world: NDArray[np.float64],
        focal_px: float,
        radius: float,
    ) -> NDArray[np.int64]:
        """``classify`` and, in the same pass over the walkers, the drawn ones' rows (unless
        ``origin`` is None): for each level, ``segments(level)``: (count, ``INSTANCE_FLOATS``)
        float32 in walker order: centre - ``origin`` (3,), quaternion (w, x, y, z;
        ``orientations`` None: all facing +x), walker index. Returns the counts per level (also
        ``self.counts``)."""
        p = _rows(positions, 3)
        m = np.ascontiguousarray(clip_from_world, dtype=np.float64)
        n = len(p)
        use_prev = len(self.levels) == n
        # Two arrays, swapped each frame: last frame's levels stay readable while these are made.
        self._prev, level = self.levels, self._prev
        if len(level) != n:
            level = np.empty(n, dtype=np.int8)
        write_rows = origin is not None
        if write_rows and self._rows.shape[1] < n:
            self._rows = np.empty((len(LEVELS), n, INSTANCE_FLOATS), dtype=np.float32)
        has_q = orientations is not None
        q = _rows(orientations, 4) if orientations is not None else np.zeros((1, 4))
        # A sprite's centre is up to SPRITE_SHIFT_RADII R off the sphere's, in the view plane: at
        # most that times the length of clip x's (y's) gradient in clip x (y).
        shift = SPRITE_SHIFT_RADII * float(radius)
        prm = np.array(
            [
                focal_px,
                radius,
                shift * float(np.linalg.norm(m[0, :3])),
                shift * float(np.linalg.norm(m[1, :3])),
                self.sphere_min_px,
                self.low_min_px,
                self.sprite_min_px,
            ],
            dtype=np.float64,
        )
        threads = numba.get_num_threads() if n > PARALLEL_MIN_WALKERS else 1
        chunk = self._chunk = max(1, -(-n // threads))
        chunks = max(1, -(-n // chunk))
        if self._chunk_counts.shape[0] != chunks:
            self._chunk_counts = np.zeros((chunks, len(LEVELS)), dtype=np.int64)
        with one_thread_unless(chunks > 1):
            _select(
                p,
                q,
                has_q,
                np.zeros(3) if origin is None else np.asarray(origin, np.float64),
                m,
                frustum_planes(m),
                prm,
                self._prev if use_prev else level,
                use_prev,
                level,
                self._chunk_counts,
                self._rows,
                write_rows,
                chunk,
            )
        self.counts = self._chunk_counts.sum(axis=0)
        self.levels = level
        return self.counts

    def segments(self, level: int) -> list[NDArray[np.float32]]:
        """The last ``select``'s rows of the walkers drawn at ``level``, in walker order: one
        (k, ``INSTANCE_FLOATS``) float32 array per chunk of walkers that has any (views, valid
        until the next ``select``)."""
        c0 = self._chunk
        return [
            self._rows[level, c * c0 : c * c0 + k]
            for c, k in enumerate(self._chunk_counts[:, level].tolist())
            if k
        ]

    def warm_up(self) -> None:
        """Compile (or load from numba's cache) the pass now, on one walker, so that the first
        frame with a crowd does not stall (the viewer calls it while it sets up; about a second
        from the cache on this machine)."""
        lod = CrowdLod()
        # Contiguous arrays, and strided views such as a Crowd's (rows of a wider state array).
        for row in (np.zeros((1, 3)), np.zeros((1, 8))[:, :3]):
            lod.classify(row, np.eye(4), 1.0, 1.0)
            lod.select(row, None, np.zeros(3), np.eye(4), 1.0, 1.0)
            lod.select(row, np.zeros((1, 8))[:, 3:7], np.zeros(3), np.eye(4), 1.0, 1.0)


def _rows(a: NDArray[np.float64], width: int) -> NDArray[np.float64]:
    """``a`` as (n, width) float64, without a copy when it already is one: the passes read strided
    views as they are (a Crowd's positions are columns of a wider per-walker array; copying
    100,000 of those rows took longer than both passes)."""
    arr = np.asarray(a, dtype=np.float64)
    return arr if arr.ndim == 2 and arr.shape[1] == width else arr.reshape(-1, width)
