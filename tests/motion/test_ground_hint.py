"""The per-walker ground hint (ints column I_HINT): the row of the shown pose's last ground on a
general mesh, tried first by the next query. Any value must give the same motion."""

from __future__ import annotations

import numpy as np

from surfwalk.motion import MotionParams
from surfwalk.motion import _kernels as kern
from surfwalk.motion.crowd import Crowd
from surfwalk.surface import Surface, terrain


def _drive(scramble: np.random.Generator | None) -> tuple[list[np.ndarray], np.ndarray]:
    hills = terrain("hills")
    mesh = Surface.from_arrays(hills.vertices, hills.faces)  # the grid index's query
    n = 300
    crowd = Crowd(mesh, n, params=MotionParams())
    rng = np.random.default_rng(4)
    crowd.press("forward", rng.uniform(0.0, 0.08, n))
    crowd.press("left", rng.uniform(0.0, 0.08, n // 3), which=np.arange(n // 3))
    too_many = 2 * len(crowd._ground[2])  # twice the index's buffer: more than its rows
    poses = []
    hints = crowd._I[:, kern.I_HINT]
    for k in range(90):
        if scramble is not None:  # any int, in or out of the index's rows
            hints[:] = scramble.integers(-3, too_many, n)
        crowd.update(k / 60.0)
        poses.append(np.hstack([crowd.positions, crowd.orientations]))
    return poses, hints.copy()


def test_any_hint_gives_the_same_motion_bit_for_bit():
    kept, hints = _drive(None)
    scrambled, _ = _drive(np.random.default_rng(7))
    for a, b in zip(kept, scrambled, strict=True):
        np.testing.assert_array_equal(a, b)
    assert (hints >= 0).all()  # kept: every walker's shown pose found ground
