"""The lecture's way stays one switch away (issue 7 §3): today's default tour, bit for bit.

The fixtures (fixtures/lecture/*.csv.gz) were written by fixtures/lecture/write_lecture_fixtures.py
with the code as it was before the motion model was restructured: the ``surfwalk drive`` default
tour of ``hills`` at 60 fps in every (mode, per_frame) of MODES, ``on_ground=False``,
``step_height=inf``. A walker driven the lecture's way must give the same floats, every frame.
"""

from __future__ import annotations

import csv
import gzip
import io
import sys
from pathlib import Path

import numpy as np
import pytest

from surfwalk.headless import drive_walker, frame_times, script_events
from surfwalk.motion import MODES, MotionParams, Walker
from surfwalk.motion.reference import ReferenceWalker
from surfwalk.motion.script import parse_script
from surfwalk.surface import terrain

FIXTURES = Path(__file__).parent / "fixtures" / "lecture"
sys.path.insert(0, str(FIXTURES))
from write_lecture_fixtures import COLUMNS, FPS, TOUR, fixture_name  # noqa: E402


def _read(name: str) -> np.ndarray:
    text = gzip.decompress((FIXTURES / name).read_bytes()).decode("utf-8")
    rows = list(csv.reader(io.StringIO(text)))
    assert tuple(rows[0]) == COLUMNS
    return np.array([[float(v) for v in r] for r in rows[1:]])


@pytest.fixture(scope="module")
def hills():  # type: ignore[no-untyped-def]
    return terrain("hills")


def _drive(walker_class: type, surface: object, mode: str, per_frame: bool) -> np.ndarray:
    """The default tour at 60 fps, the lecture's way: (t, position, orientation, target) rows."""
    params = MotionParams.lecture(mode=mode, per_frame=per_frame)
    walker = walker_class(surface, params=params)
    events, duration = script_events(parse_script(TOUR))
    traj = drive_walker(walker, events, frame_times(duration, FPS), params.height)
    return np.column_stack((traj.t, traj.position, traj.orientation, traj.target_position))


@pytest.mark.parametrize(("mode", "per_frame"), MODES)
def test_the_reference_model_reproduces_the_lecture_tour_bit_for_bit(  # type: ignore[no-untyped-def]
    hills, mode: str, per_frame: bool
) -> None:
    expected = _read(fixture_name(mode, per_frame))
    got = _drive(ReferenceWalker, hills, mode, per_frame)
    assert got.shape == expected.shape
    differing = np.flatnonzero(np.any(got != expected, axis=1))
    assert differing.size == 0, (
        f"{differing.size} frames differ, first at t={expected[differing[0], 0]}"
    )


@pytest.mark.parametrize(("mode", "per_frame"), MODES)
def test_walker_with_motion_params_lecture_reproduces_the_lecture_tour(  # type: ignore[no-untyped-def]
    hills, mode: str, per_frame: bool
) -> None:
    # The compiled model's arithmetic is not numpy's (BLAS sums 4-vectors in its own order, with
    # fused multiply-adds): bit for bit in mode "none", within a few ulps elsewhere.
    expected = _read(fixture_name(mode, per_frame))
    got = _drive(Walker, hills, mode, per_frame)
    assert got.shape == expected.shape
    if mode == "none":
        np.testing.assert_array_equal(got, expected)
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-12)
