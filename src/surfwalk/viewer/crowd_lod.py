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
   walkers are drawn "low" instead.

Then the drawn walkers are written, grouped by level (finest first, each group in walker order),
into one float32 array of rows (centre - origin, quaternion w x y z, walker index).

Both passes are compiled loops over the walkers (numba, cached, one thread): the same steps in
vectorized numpy made a dozen (n, 9) temporaries and measured 20-100 ms for 100,000 walkers on the
shared 2-core machine, the loops well under a millisecond unloaded.
"""

from __future__ import annotations

import numba
import numpy as np
from numpy.typing import NDArray

from surfwalk.viewer.meshes import NOSE_TIP_X

#: The levels of detail, finest first; ``CULLED`` marks a walker outside the view.
LEVELS = ("sphere", "low", "sprite", "dot")
SPHERE, LOW, SPRITE, DOT = 0, 1, 2, 3
CULLED = -1
#: A walker is drawn as the full sphere mesh from this radius on screen (pixels) up ...
SPHERE_MIN_PX = 32.0
#: ... as the coarse mesh from this radius (pixels) up ...
LOW_MIN_PX = 12.0
#: ... as a point sprite shaded as the sphere from this radius (pixels) up, and below it as a dot.
SPRITE_MIN_PX = 2.0
#: Hysteresis of the level thresholds (a ratio of the size on screen): a walker changes level only
#: when its size is this fraction beyond the threshold between its old and new level.
HYSTERESIS = 0.15
#: Radius of the sphere that bounds a walker and its nose, in sphere radii.
BOUND_RADII = NOSE_TIP_X
#: Floats per row of the instance array: centre 3, quaternion 4, walker index 1.
INSTANCE_FLOATS = 8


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


@numba.njit(cache=True, nogil=True)
def _classify(
    p: NDArray[np.float64],
    m: NDArray[np.float64],
    planes: NDArray[np.float64],
    focal_px: float,
    radius: float,
    sphere_px: float,
    low_px: float,
    sprite_px: float,
    prev: NDArray[np.int8],
    use_prev: bool,
    level: NDArray[np.int8],
    size: NDArray[np.float64],
    counts: NDArray[np.int64],
) -> None:
    h = 1.0 + HYSTERESIS
    margin = -BOUND_RADII * radius
    counts[:] = 0
    for i in range(p.shape[0]):
        x, y, z = p[i, 0], p[i, 1], p[i, 2]
        visible = True
        for k in range(6):
            if planes[k, 0] * x + planes[k, 1] * y + planes[k, 2] * z + planes[k, 3] < margin:
                visible = False
                break
        w = m[3, 0] * x + m[3, 1] * y + m[3, 2] * z + m[3, 3]
        s = focal_px * radius / w if w > 0.0 else np.inf
        size[i] = s
        if not visible:
            level[i] = CULLED
            continue
        lv = _level_of(s, sphere_px, low_px, sprite_px)
        if use_prev and prev[i] >= 0:
            # Keep last frame's level while this size is within the band around the threshold.
            finest = _level_of(s * h, sphere_px, low_px, sprite_px)
            coarsest = _level_of(s / h, sphere_px, low_px, sprite_px)
            lv = min(max(int(prev[i]), finest), coarsest)
        if lv >= SPRITE:
            cx = m[0, 0] * x + m[0, 1] * y + m[0, 2] * z + m[0, 3]
            cy = m[1, 0] * x + m[1, 1] * y + m[1, 2] * z + m[1, 3]
            if abs(cx) > w or abs(cy) > w:  # centre off screen: a point would be dropped
                lv = LOW
        level[i] = lv
        counts[lv] += 1


@numba.njit(cache=True, nogil=True)
def _gather(
    p: NDArray[np.float64],
    q: NDArray[np.float64],
    has_q: bool,
    origin: NDArray[np.float64],
    level: NDArray[np.int8],
    counts: NDArray[np.int64],
    out: NDArray[np.float32],
) -> None:
    cursor = np.zeros(len(counts), dtype=np.int64)
    for lv in range(1, len(counts)):
        cursor[lv] = cursor[lv - 1] + counts[lv - 1]
    for i in range(p.shape[0]):
        lv = level[i]
        if lv < 0:
            continue
        r = cursor[lv]
        cursor[lv] = r + 1
        for a in range(3):
            out[r, a] = p[i, a] - origin[a]
        if has_q:
            for a in range(4):
                out[r, 3 + a] = q[i, a]
        else:
            out[r, 3] = 1.0
            out[r, 4] = out[r, 5] = out[r, 6] = 0.0
        out[r, 7] = i


class CrowdLod:
    """Per-walker levels of detail, frame after frame (it keeps the last frame's levels for the
    hysteresis; a crowd of another size starts afresh). ``sphere_min_px`` / ``low_min_px`` /
    ``sprite_min_px``: the level thresholds (pixels of radius on screen), settable."""

    def __init__(self) -> None:
        self.sphere_min_px = SPHERE_MIN_PX
        self.low_min_px = LOW_MIN_PX
        self.sprite_min_px = SPRITE_MIN_PX
        self.levels = np.empty(0, dtype=np.int8)  #: last frame's level per walker, CULLED = -1
        self.size_px = np.empty(0)  #: last frame's radius on screen per walker (pixels)
        self.counts = np.zeros(len(LEVELS), dtype=np.int64)  #: walkers per level, last frame
        self._prev = np.empty(0, dtype=np.int8)

    def classify(
        self,
        positions: NDArray[np.float64],
        clip_from_world: NDArray[np.float64],
        focal_px: float,
        radius: float,
    ) -> NDArray[np.int8]:
        """(n,) level per walker (``SPHERE``, ``LOW``, ``SPRITE`` or ``CULLED``) for centres
        ``positions`` (n, 3) (world), the view ``clip_from_world`` (4, 4), ``focal_px`` pixels per
        unit of y / distance (the projection's y scale times half the viewport's height) and
        spheres of ``radius`` (m). Also kept as ``self.levels``, with the sizes and counts."""
        p = _rows(positions, 3)
        m = np.ascontiguousarray(clip_from_world, dtype=np.float64)
        n = len(p)
        use_prev = len(self.levels) == n
        # Two arrays, swapped each frame: last frame's levels stay readable while these are made.
        self._prev, level = self.levels, self._prev
        if len(level) != n:
            level = np.empty(n, dtype=np.int8)
        if len(self.size_px) != n:
            self.size_px = np.empty(n)
        _classify(
            p,
            m,
            frustum_planes(m),
            float(focal_px),
            float(radius),
            float(self.sphere_min_px),
            float(self.low_min_px),
            float(self.sprite_min_px),
            self._prev if use_prev else level,
            use_prev,
            level,
            self.size_px,
            self.counts,
        )
        self.levels = level
        return level

    def warm_up(self) -> None:
        """Compile (or load from numba's cache) both passes now, on one walker, so that the first
        frame with a crowd does not stall (the viewer calls it while it sets up; about a second
        from the cache on this machine)."""
        lod = CrowdLod()
        out = np.empty((1, INSTANCE_FLOATS), np.float32)
        # Contiguous arrays, and strided views such as a Crowd's (rows of a wider state array).
        for row in (np.zeros((1, 3)), np.zeros((1, 8))[:, :3]):
            lod.classify(row, np.eye(4), 1.0, 1.0)
            lod.gather(row, None, np.zeros(3), out)
            lod.gather(row, np.zeros((1, 8))[:, 3:7], np.zeros(3), out)

    def gather(
        self,
        positions: NDArray[np.float64],
        orientations: NDArray[np.float64] | None,
        origin: NDArray[np.float64],
        out: NDArray[np.float32],
    ) -> int:
        """Write the rows of the walkers drawn in the last ``classify`` into ``out`` (k,
        ``INSTANCE_FLOATS``) float32, grouped by level: centre - ``origin`` (3,), quaternion
        (w, x, y, z; None: all facing +x), walker index. Returns k, the walkers drawn."""
        p = _rows(positions, 3)
        has_q = orientations is not None
        q = _rows(orientations, 4) if orientations is not None else np.zeros((1, 4))
        k = int(self.counts.sum())
        if out.shape[0] < k or out.shape[1] != INSTANCE_FLOATS or out.dtype != np.float32:
            raise ValueError(f"gather: out must be (>= {k}, {INSTANCE_FLOATS}) float32")
        _gather(p, q, has_q, np.asarray(origin, np.float64), self.levels, self.counts, out)
        return k


def _rows(a: NDArray[np.float64], width: int) -> NDArray[np.float64]:
    """``a`` as (n, width) float64, without a copy when it already is one: the passes read strided
    views as they are (a Crowd's positions are columns of a wider per-walker array; copying
    100,000 of those rows took longer than both passes)."""
    arr = np.asarray(a, dtype=np.float64)
    return arr if arr.ndim == 2 and arr.shape[1] == width else arr.reshape(-1, width)
