"""The lecture's way stays one switch away (issue 7 §3): today's default tour, bit for bit.

The fixtures (fixtures/lecture/*.csv.gz) were written by fixtures/lecture/write_lecture_fixtures.py
with the code as it was before the motion model was restructured: the ``surfwalk drive`` default
tour of ``hills`` at 60 fps in every (mode, per_frame) of MODES, ``on_ground=False``,
``step_height=inf``. A walker driven the lecture's way must give the same floats, every frame:
the same 64 bits (the CSV's ``repr`` round-trips; the sign of a zero counts).

The compiled model (motion/_kernels.py) does numpy's operations in numpy's order for this
(np.linalg.norm and np.dot of 3- and 4-vectors are OpenBLAS's ddot, a chain of fused
multiply-adds; q / |q| is a division; pose.slerp's sin(·)/sin(theta)). Two exceptions, exact:

* ``exponential`` time-based: the fixtures' 1 − 0.92^(60·dt) is numpy's ``np.power``, which on
  AVX-512 machines is SVML's, not the C library's ``pow``: np.power(0.92, 1.0000000000000007) is
  0.9199999999999999 there, math.pow gives 0.92 (correctly rounded; the first event's segment at
  t = 0.1 s); the two differ in about 5 % of such calls. The kernel calls ``pow``, so: it is bit for
  bit the reference model with math.pow, and within 2 units in the last place of the fixtures
  (of max(|value|, 1)). No compiled code can call numpy's SVML loop per walker.
* item 11's rounding fix (``event_tolerance``) is off in ``MotionParams.lecture()``, so the
  frame-counted linear mode needs no exception; switched on (its default 1e-9 s) the tour is the
  same up to the first frame that has an event within the tolerance after its time (t = 395/60 s:
  4.5 + 25/12 s lands 1 ulp late), which it processes one frame earlier.

The fixtures themselves hold bit for bit on the kind of machine they were written on (x86-64 with
AVX-512, where numpy's exp and sin are SVML's): with NPY_DISABLE_CPU_FEATURES="AVX512_SPR AVX512_ICL
X86_V4" the ``hills`` terrain's heights differ in the last bits, and the reference model and the
Walker leave the fixtures by up to 3.6e-15 m (measured). On such a machine (FIXTURE_MACHINE false)
the fixture comparisons allow OTHER_MACHINE_ULPS; the Walker against the reference model, driven on
the same machine, stays bit for bit everywhere.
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

from surfwalk.headless import drive_walker, frame_times, script_events
from surfwalk.motion import MODES, MotionParams, Walker
from surfwalk.motion import _kernels as K
from surfwalk.motion import interpolation as interp
from surfwalk.motion.reference import ReferenceWalker
from surfwalk.motion.script import parse_script
from surfwalk.motion.timing import event_time
from surfwalk.surface import terrain

try:  # numpy >= 2
    from numpy._core._multiarray_umath import __cpu_features__
except ImportError:  # pragma: no cover
    from numpy.core._multiarray_umath import __cpu_features__

FIXTURES = Path(__file__).parent / "fixtures" / "lecture"
sys.path.insert(0, str(FIXTURES))
from write_lecture_fixtures import COLUMNS, FPS, TOUR, fixture_name  # noqa: E402

#: The one mode whose fixture uses np.power (module doc), and how far from it the kernel may be:
#: units in the last place of max(|value|, 1).
POWER_MODE = ("exponential", False)
POWER_ULPS = 2.0
#: Whether numpy here dispatches to the AVX-512 (SVML) loops the fixtures were written with.
FIXTURE_MACHINE = bool(__cpu_features__.get("AVX512_SKX", False))
#: Elsewhere, how far (units in the last place of max(|value|, 1)) the fixtures may be.
OTHER_MACHINE_ULPS = 4.0


def _read(name: str) -> np.ndarray:
    text = gzip.decompress((FIXTURES / name).read_bytes()).decode("utf-8")
    rows = list(csv.reader(io.StringIO(text)))
    assert tuple(rows[0]) == COLUMNS
    return np.array([[float(v) for v in r] for r in rows[1:]])


@pytest.fixture(scope="module")
def hills():  # type: ignore[no-untyped-def]
    return terrain("hills")


def _drive(
    walker_class: type, surface: object, mode: str, per_frame: bool, **changes: float
) -> np.ndarray:
    """The default tour at 60 fps, the lecture's way: (t, position, orientation, target) rows."""
    params = MotionParams.lecture(mode=mode, per_frame=per_frame, **changes)
    walker = walker_class(surface, params=params)
    events, duration = script_events(parse_script(TOUR))
    traj = drive_walker(walker, events, frame_times(duration, FPS), params.height)
    return np.column_stack((traj.t, traj.position, traj.orientation, traj.target_position))


def _differing_frames(got: np.ndarray, expected: np.ndarray) -> np.ndarray:
    """Indices of the frames whose floats differ from the fixture's in any bit."""
    assert got.shape == expected.shape
    return np.flatnonzero(np.any(got.view(np.uint64) != expected.view(np.uint64), axis=1))


def _ulps(got: np.ndarray, expected: np.ndarray) -> float:
    """The largest difference in units in the last place of max(|value|, 1)."""
    return float((np.abs(got - expected) / np.spacing(np.maximum(np.abs(expected), 1.0))).max())


def _assert_bit_for_bit(got: np.ndarray, expected: np.ndarray) -> None:
    differing = _differing_frames(got, expected)
    assert differing.size == 0, (
        f"{differing.size} frames differ, first at t={expected[differing[0], 0]}"
    )


def _assert_fixture(got: np.ndarray, fixture: np.ndarray) -> None:
    """Bit for bit on the fixtures' kind of machine, else within OTHER_MACHINE_ULPS (module doc)."""
    if FIXTURE_MACHINE:
        _assert_bit_for_bit(got, fixture)
    else:
        assert got.shape == fixture.shape and _ulps(got, fixture) <= OTHER_MACHINE_ULPS


def _libm_power(dt: float, factor: float = 0.08, fps: float = 60.0) -> float:
    """interpolation.exponential_remaining with the C library's pow instead of np.power."""
    return math.pow(1.0 - factor, fps * max(dt, 0.0))


@pytest.mark.parametrize(("mode", "per_frame"), MODES)
def test_the_reference_model_reproduces_the_lecture_tour_bit_for_bit(  # type: ignore[no-untyped-def]
    hills, mode: str, per_frame: bool
) -> None:
    expected = _read(fixture_name(mode, per_frame))
    _assert_fixture(_drive(ReferenceWalker, hills, mode, per_frame), expected)


@pytest.mark.parametrize(("mode", "per_frame"), [m for m in MODES if m != POWER_MODE])
def test_walker_with_motion_params_lecture_reproduces_the_lecture_tour_bit_for_bit(  # type: ignore[no-untyped-def]
    hills, mode: str, per_frame: bool
) -> None:
    expected = _read(fixture_name(mode, per_frame))
    got = _drive(Walker, hills, mode, per_frame)
    _assert_fixture(got, expected)
    _assert_bit_for_bit(got, _drive(ReferenceWalker, hills, mode, per_frame))


def test_in_the_time_based_exponential_mode_only_np_power_differs(  # type: ignore[no-untyped-def]
    hills, monkeypatch
) -> None:
    got = _drive(Walker, hills, *POWER_MODE)
    expected = _read(fixture_name(*POWER_MODE))
    assert _ulps(got, expected) <= (POWER_ULPS if FIXTURE_MACHINE else OTHER_MACHINE_ULPS)
    monkeypatch.setattr(interp, "exponential_remaining", _libm_power)
    _assert_bit_for_bit(got, _drive(ReferenceWalker, hills, *POWER_MODE))


def test_item_11s_rounding_fix_changes_the_frame_counted_tour_from_its_first_use_only(  # type: ignore[no-untyped-def]
    hills,
) -> None:
    tolerance = MotionParams().event_tolerance
    assert tolerance > 0.0
    # the lecture's drive (tolerance 0; the fixture itself on the fixtures' kind of machine)
    expected = _drive(Walker, hills, "linear", True)
    got = _drive(Walker, hills, "linear", True, event_tolerance=tolerance)
    # the tour's key events: each hold's k-th repeat before its release (a press-release script)
    events, _ = script_events(parse_script(TOUR))
    rate = MotionParams().event_rate
    pressed: dict[str, float] = {}
    times: list[float] = []
    for e in events:
        if e.kind == "press":
            pressed[e.action] = e.t
            continue
        tp, k = pressed.pop(e.action), 0
        while event_time(tp, k, rate) < e.t:
            times.append(event_time(tp, k, rate))
            k += 1
    assert not pressed
    te = np.array(times)
    t = expected[:, 0]
    applies = [np.any((te > tf) & (te <= tf + tolerance)) for tf in t]
    first = int(np.argmax(applies))
    assert applies[first], "the tour has no event a rounding error after a frame"
    assert _differing_frames(got, expected)[0] == first


def test_the_kernels_dot_products_are_numpys() -> None:
    # np.dot of short vectors is OpenBLAS's ddot (fused multiply-adds in order); numpy normalizes
    # with it (np.linalg.norm), so the kernel must sum the same way
    rng = np.random.default_rng(7)
    plain = 0
    for a, b in rng.standard_normal((2000, 2, 4)):
        assert K._dot4(*a, *b) == np.dot(a, b)
        assert K._dot3(*a[:3], *b[:3]) == np.dot(a[:3], b[:3])
        plain += float(np.dot(a, b)) == a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]
    assert plain < 2000  # the plain sum is not numpy's: the test tells them apart
