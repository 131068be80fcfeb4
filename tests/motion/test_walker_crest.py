"""Long steps over a crest: the straight line between two targets dips under the ground by more
than the step height, and on_ground must still put every frame on the ground."""

import math

import numpy as np

from surfwalk.headless import run_drive
from surfwalk.motion.crowd import Crowd
from surfwalk.motion.script import parse_script
from surfwalk.surface import Surface


def ridge() -> Surface:
    # z = 30 - |x| (a 45° roof, crest at x = 0), sampled every 1 m over x, y in [-40, 40].
    x = np.arange(-40.0, 41.0)
    z = np.tile(30.0 - np.abs(x), (81, 1))
    return Surface.from_heightmap(z, cell_size=(1.0, 1.0), origin=(-40.0, -40.0))


def test_long_steps_over_a_crest_stay_on_the_ground():
    # From x = -10 (z 20) a 20 m step lands at x = 10 (z 20): the line between them runs 10 m
    # under the crest, far more than the 1 m step height.
    script = parse_script("w 0.05s")
    traj = run_drive(ridge(), script, 60.0, start=(-10.0, 0.0, 0.0), step=20.0, duration=0.5)
    assert traj.frames_without_ground == 0
    expected = 30.0 - np.abs(traj.position[:, 0]) + 1.0
    np.testing.assert_allclose(traj.position[:, 2], expected, atol=1e-9)
    assert math.isclose(traj.position[-1, 0], 10.0, abs_tol=1e-9)


def test_crowd_does_the_same():
    crowd = Crowd(ridge(), np.array([[-10.0, 0.0, 0.0], [-10.0, 5.0, 0.0]]), step=20.0)
    crowd.press("forward", 0.0)
    crowd.release("forward", 0.05)
    for t in np.arange(0, 31) / 60:
        crowd.update(float(t))
        p = crowd.positions
        np.testing.assert_allclose(p[:, 2], 30.0 - np.abs(p[:, 0]) + 1.0, atol=1e-9)
