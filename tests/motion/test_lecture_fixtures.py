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
import math
import sys
from pathlib import Path

import numpy as np
import pytest

from surfwalk.headless import run_drive
from surfwalk.motion import MODES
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


@pytest.mark.parametrize(("mode", "per_frame"), MODES)
def test_lecture_tour_reproduced_bit_for_bit(hills, mode: str, per_frame: bool) -> None:  # type: ignore[no-untyped-def]
    expected = _read(fixture_name(mode, per_frame))
    traj = run_drive(
        hills,
        parse_script(TOUR),
        FPS,
        mode=mode,
        per_frame=per_frame,
        on_ground=False,
        step_height=math.inf,
    )
    got = np.column_stack((traj.t, traj.position, traj.orientation, traj.target_position))
    assert got.shape == expected.shape
    differing = np.flatnonzero(np.any(got != expected, axis=1))
    assert differing.size == 0, (
        f"{differing.size} frames differ, first at t={expected[differing[0], 0]}"
    )
