"""Properties of the Walker and the Crowd for random key sessions (hypothesis).

For any sequence of presses and releases, any increasing frame times (hitches included) and any
interpolation mode, at every frame: no NaN, |q| = 1 within 1e-12, ground under the walker (it
never leaves the surface), and a Crowd gives the same poses as separate Walkers. Example counts
are kept small (the whole file runs in seconds); hypothesis' database replays failures first.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from surfwalk.motion import ACTIONS, Walker
from surfwalk.motion.crowd import Crowd
from surfwalk.motion.params import MODE_NAMES, STATUSES, MotionParams
from surfwalk.surface import Surface, terrain

#: Examples per property: enough to mix modes, keys and hitches; few enough for seconds.
EXAMPLES = 40
#: Walker and Crowd agree to this (m, rad): the same arithmetic, in another order at most.
SAME_POSE_TOL = 1e-9
UNIT_QUAT_TOL = 1e-12
SETTINGS = settings(
    max_examples=EXAMPLES,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)


def _bumpy_mesh() -> Surface:
    """An irregular triangulated patch (not a heightfield: the crowd's general path), 20 x 20 m."""
    from scipy.spatial import Delaunay

    rng = np.random.default_rng(5)
    xy = np.vstack(
        [rng.uniform(-10.0, 10.0, (150, 2)), [[-10, -10], [10, -10], [10, 10], [-10, 10]]]
    )
    z = 0.6 * np.sin(0.5 * xy[:, 0]) * np.cos(0.4 * xy[:, 1])
    faces = Delaunay(xy).simplices
    return Surface.from_arrays(np.column_stack([xy, z]), faces)


def _l_shaped(surface: Surface) -> Surface:
    """``surface`` without its triangles in the quadrant x > 2, y > 2: a notch to walk around."""
    centre = surface.vertices[surface.faces].mean(axis=1)
    keep = ~((centre[:, 0] > 2.0) & (centre[:, 1] > 2.0))
    return Surface.from_arrays(surface.vertices, surface.faces[keep])


SURFACES = {"hills": terrain("hills"), "mesh": _bumpy_mesh(), "notched": _l_shaped(_bumpy_mesh())}


@dataclass(frozen=True)
class Session:
    """Key events (t, kind, action) in time order and the frame times after t = 0."""

    events: tuple[tuple[float, str, str], ...]
    frames: tuple[float, ...]


#: Walking is the interesting part: forward is drawn as often as the three other actions together.
_ACTION = st.sampled_from(("forward", "forward", "forward", *ACTIONS))


@st.composite
def sessions(draw: st.DrawFn) -> Session:
    """Holds (press, then release after 0-3 s; they may overlap, repeat a held key or never be
    released), stray releases, and frame times: mostly 60 fps-ish, with hitches up to 2 s."""
    events: list[tuple[float, str, str]] = []
    t = 0.0
    for _ in range(draw(st.integers(0, 6))):
        t += draw(st.floats(0.0, 1.0))
        action = draw(_ACTION)
        events.append((t, "press", action))
        if draw(st.integers(0, 3)):  # one hold in four is never released
            events.append((t + draw(st.floats(0.0, 3.0)), "release", action))
    for _ in range(draw(st.integers(0, 2))):
        events.append((draw(st.floats(0.0, 5.0)), "release", draw(_ACTION)))
    events.sort(key=lambda e: e[0])
    steps = draw(
        st.lists(st.one_of(st.floats(0.004, 0.05), st.floats(0.05, 2.0)), min_size=1, max_size=40)
    )
    return Session(tuple(events), tuple(float(x) for x in np.cumsum(steps)))


params_strategy = st.builds(
    MotionParams,
    mode=st.sampled_from(MODE_NAMES),
    per_frame=st.booleans(),
    on_ground=st.booleans(),
    event_rate=st.sampled_from((5.0, 12.0, 60.0)),
    step=st.sampled_from((0.3, 1.0, 2.5)),
    turn=st.sampled_from((math.radians(10.0), math.radians(95.0))),
)


#: Where the walkers start (x, y m, heading rad): near the notch, facing its corner at (2, 2).
START = (0.5, 0.5, math.radians(45.0))


def _drive(surface: Surface, session: Session, params: MotionParams):  # type: ignore[no-untyped-def]
    """Yield (t, walker, crowd) after each frame's update; both got the same events."""
    start = START
    walker = Walker(surface, start=start, params=params)
    crowd = Crowd(surface, np.array([start, start]), params=params)
    k = 0
    for tf in session.frames:
        while k < len(session.events) and session.events[k][0] <= tf:
            t, kind, action = session.events[k]
            getattr(walker, kind)(action, t)
            getattr(crowd, kind)(action, t)
            k += 1
        walker.update(tf)
        crowd.update(tf)
        yield tf, walker, crowd


def _rotation_gap(a: np.ndarray, b: np.ndarray) -> float:
    """How far apart two rotations are, up to sign (about half the angle, and exact near 0
    where an arccos of the dot product is not)."""
    return float(min(np.linalg.norm(a - b), np.linalg.norm(a + b)))


def _check_pose(surface: Surface, position: np.ndarray, q: np.ndarray, where: str) -> None:
    assert np.all(np.isfinite(position)) and np.all(np.isfinite(q)), where
    assert abs(float(np.linalg.norm(q)) - 1.0) <= UNIT_QUAT_TOL, where
    assert surface.ground(float(position[0]), float(position[1])) is not None, where


@pytest.mark.parametrize("name", list(SURFACES))
@SETTINGS
@given(session=sessions(), params=params_strategy)
def test_poses_are_finite_unit_on_the_surface_and_the_same_in_a_crowd(
    name: str, session: Session, params: MotionParams
) -> None:
    surface = SURFACES[name]
    for tf, walker, crowd in _drive(surface, session, params):
        _check_pose(surface, walker.position, walker.orientation, f"t={tf}, walker")
        _check_pose(surface, walker.target_position, walker.target_orientation, f"t={tf}, target")
        for i in range(len(crowd)):
            where = f"t={tf}, crowd walker {i}"
            _check_pose(surface, crowd.positions[i], crowd.orientations[i], where)
            assert np.linalg.norm(crowd.positions[i] - walker.position) <= SAME_POSE_TOL, where
            assert _rotation_gap(crowd.orientations[i], walker.orientation) <= SAME_POSE_TOL, where
            assert STATUSES[int(crowd.status[i])] == walker.status, where
