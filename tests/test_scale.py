"""The walker scale a terrain suggests (surfwalk.scale) and how the viewer takes it."""

from __future__ import annotations

import math

import numpy as np
import pytest

import surfwalk as sw
from surfwalk import scale
from surfwalk.camera import FOLLOW_DISTANCE_M
from surfwalk.viewer.app import ViewOptions, motion_params

#: The default walker's speed: 0.5 m per event x 12 events/s.
DEFAULT_SPEED_M_S = 6.0


def _crossing_s(surface: sw.Surface, p: sw.MotionParams) -> float:
    (x0, y0, _), (x1, y1, _) = surface.bounds
    return max(x1 - x0, y1 - y0) / (p.step * p.event_rate)


def test_hills_keeps_the_default_walker() -> None:
    s = sw.terrain("hills")
    p = motion_params(ViewOptions(), scale.suggested_scale(s, "hills"))
    assert p == sw.MotionParams()
    assert 50.0 < _crossing_s(s, p) < 90.0  # about a minute


def test_jacksboro_is_crossed_in_a_few_minutes_and_the_camera_sees_its_cells() -> None:
    s = sw.terrain("jacksboro")
    suggested = scale.suggested_scale(s, "jacksboro")
    p = motion_params(ViewOptions(), suggested)
    assert 2 * 60 < _crossing_s(s, p) < 6 * 60  # not the 80 minutes of the 1 m walker
    # The camera's arm spans several of the DEM's 74 x 93 m cells, so relief shows around it.
    assert suggested.camera()["arm"] > 3 * 93.0
    # Every length scales (the big steps could not climb its slopes with a 1 m step height);
    # angles and times do not.
    default = sw.MotionParams()
    k = p.height / default.height
    assert k > 10.0
    for name in ("step", "step_height", "max_step_up", "max_step_down"):
        assert getattr(p, name) == pytest.approx(k * getattr(default, name))
    for name in ("turn", "max_slope", "event_rate", "z_smoothing", "gravity"):
        assert getattr(p, name) == getattr(default, name)


def test_a_mesh_file_gets_a_scale_from_its_size_and_flags_override() -> None:
    def square(side: float) -> sw.Surface:
        z = np.zeros((3, 3))
        return sw.Surface.from_heightmap(z, cell_size=side / 2.0, origin=(0.0, 0.0))

    assert scale.suggested_scale(square(400.0)).factor == 1.0
    assert scale.suggested_scale(square(5000.0)).factor == pytest.approx(5.0)
    assert scale.suggested_scale(square(4.0)).factor == pytest.approx(0.1)
    big = scale.suggested_scale(square(5000.0))
    user = ViewOptions(motion=lambda base: base.replace(height=2.0, turn=math.radians(5.0)))
    p = motion_params(user, big)
    assert p.height == 2.0 and p.turn == pytest.approx(math.radians(5.0))
    assert p.step == pytest.approx(5.0 * 0.5)
    assert big.camera()["arm"] == pytest.approx(5.0 * FOLLOW_DISTANCE_M)
