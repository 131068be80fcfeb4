"""The compiled model (Crowd; a Walker is a Crowd of one) against its plain-Python specification
(motion/reference.py, rules off): the same poses in every mode, with different keys per walker."""

from __future__ import annotations

import math

import numpy as np
import pytest
from motion_support import AnalyticSurface, Input, angle_between, dome, frame_times, hold, plane

from surfwalk.errors import UsageError
from surfwalk.motion import MODES, STATUS_NO_GROUND, STATUS_OK, MotionParams
from surfwalk.motion import _kernels as kern
from surfwalk.motion.crowd import STATUS_NAMES, Crowd
from surfwalk.motion.crowd import ground_of as crowd_ground
from surfwalk.motion.reference import ReferenceWalker
from surfwalk.surface import Surface, terrain

#: The reference knows the lecture's rules only: these tests switch the others off.
BEFORE_RULES = MotionParams.lecture(on_ground=True, step_height=1.0)

#: Per-walker scripts: different keys, overlapping holds, taps, a release/press within one frame.
SCRIPTS: list[list[Input]] = [
    hold("forward", 0.0, 1.2) + hold("left", 0.3, 0.71),
    hold("back", 0.05, 0.6) + hold("right", 0.05, 0.4) + hold("forward", 1.0, 1.5),
    hold("forward", 0.2, 0.2)
    + hold("forward", 0.21, 0.9)
    + hold("left", 0.9, 1.3)
    # a tap and a new press of the same key between two frames (6/60 and 7/60 s)
    + hold("left", 0.101, 0.102)
    + hold("left", 0.105, 0.3),
    hold("right", 0.0, 2.0),
    [],  # stands still
    hold("forward", 0.013, 3.0) + hold("left", 0.5, 0.55) + hold("right", 1.7, 2.4),
    hold("forward", 0.4, 2.5),  # walks off the edge of the small surface: refused
]
STARTS = np.array(
    [
        [-4.0, -1.0, 0.2],
        [0.0, 0.0, 0.0],
        [1.0, 2.0, 2.5],
        [-2.0, 3.0, -1.0],
        [0.5, -0.5, 1.0],
        [-3.0, 0.0, 0.0],
        [4.0, 4.0, math.pi / 4],
    ]
)


def run_both(
    surface: object, mode: str, per_frame: bool, frames: np.ndarray, **options: object
) -> tuple[list[ReferenceWalker], Crowd, list[tuple[float, list[np.ndarray], np.ndarray]]]:
    p = BEFORE_RULES.replace(mode=mode, per_frame=per_frame, **options)
    walkers = [ReferenceWalker(surface, start=s, params=p) for s in STARTS]  # type: ignore[arg-type]
    crowd = Crowd(surface, STARTS, params=p)
    inputs = sorted((t, kind, action, i) for i, sc in enumerate(SCRIPTS) for t, kind, action in sc)
    j = 0
    record = []
    for tf in frames:
        while j < len(inputs) and inputs[j][0] <= tf:
            t, kind, action, i = inputs[j]
            getattr(walkers[i], kind)(action, t)
            getattr(crowd, kind)(action, t, which=[i])
            j += 1
        for w in walkers:
            w.update(float(tf))
        crowd.update(float(tf))
        record.append((float(tf), [w.position for w in walkers], crowd.positions.copy()))
        for i, w in enumerate(walkers):
            assert np.linalg.norm(crowd.positions[i] - w.position) < 1e-9, (tf, i)
            assert angle_between(crowd.orientations[i], w.orientation) < 1e-9, (tf, i)
            assert np.linalg.norm(crowd.target_positions[i] - w.target_position) < 1e-9
    return walkers, crowd, record


@pytest.mark.parametrize(("mode", "per_frame"), list(MODES))
@pytest.mark.parametrize("on_ground", [True, False])
def test_crowd_equals_separate_walkers(mode: str, per_frame: bool, on_ground: bool) -> None:
    rng = np.random.default_rng(11)
    jitter = np.cumsum(rng.uniform(0.002, 0.06, size=120))
    frames = np.concatenate([frame_times(60.0, 1.0), 1.0 + jitter[jitter < 2.5]])
    walkers, crowd, record = run_both(dome(half=5.0), mode, per_frame, frames, on_ground=on_ground)
    assert all(np.all(np.isfinite(p)) for _, _, p in record)
    for i, w in enumerate(walkers):
        assert STATUS_NAMES[crowd.status[i]] == w.status
        assert crowd.events_processed[i] == w.events_processed
    assert STATUS_NO_GROUND in crowd.status_names  # the scripts reach the edge
    assert STATUS_OK in crowd.status_names
    # the walkers did move, differently
    moved = np.linalg.norm(crowd.positions - record[0][2], axis=1)
    assert np.count_nonzero(moved > 0.5) >= 4


@pytest.mark.parametrize(("mode", "per_frame"), list(MODES))
def test_crowd_after_a_hitch_mode_switches_and_reset(mode: str, per_frame: bool) -> None:
    s = plane(slope_x=0.2, half=50.0)
    frames = np.concatenate([frame_times(60.0, 0.5), [3.0], 3.0 + frame_times(30.0, 1.0)])
    walkers, crowd, _ = run_both(s, mode, per_frame, frames, step_height=math.inf)
    for m, pf in MODES:  # switching modes mid-motion keeps them equal
        for w in walkers:
            w.mode, w.per_frame = m, pf
        crowd.mode, crowd.per_frame = m, pf
        for w in walkers:
            w.press("forward", 4.1)
            w.update(4.2)
        crowd.press("forward", 4.1)
        crowd.update(4.2)
        for i, w in enumerate(walkers):
            assert np.linalg.norm(crowd.positions[i] - w.position) < 1e-9
    for w in walkers:
        w.interpolating = False
    crowd.interpolating = False
    np.testing.assert_allclose(crowd.positions, [w.position for w in walkers], atol=1e-9)
    crowd.reset()
    np.testing.assert_allclose(crowd.positions[:, :2], STARTS[:, :2])
    assert not crowd.held("forward").any()


def test_model_matrices_and_which_selection(flat: AnalyticSurface) -> None:
    c = Crowd(flat, STARTS[:3], mode="none")
    mask = np.array([True, False, True])
    c.press("left", 0.0, which=mask)
    c.press("forward", 0.0, which=[1])
    c.update(0.0)
    np.testing.assert_array_equal(c.held("left"), mask)
    m = c.model_matrices
    np.testing.assert_allclose(m[:, :3, 3], c.positions)
    for i in range(3):
        yaw = STARTS[i, 2] + (math.radians(10.0) if mask[i] else 0.0)
        np.testing.assert_allclose(m[i, :3, 0], [math.cos(yaw), math.sin(yaw), 0.0], atol=1e-12)
        np.testing.assert_allclose(m[i, :3, :3].T @ m[i, :3, :3], np.eye(3), atol=1e-12)
    assert c.positions[1, 0] == pytest.approx(0.5)
    with pytest.raises(ValueError):
        c.positions[0, 0] = 1.0  # read-only views


def test_random_placement_and_bad_input(flat: AnalyticSurface) -> None:
    c = Crowd(flat, 500)
    assert len(c) == 500
    assert np.all(np.abs(c.positions[:, :2]) <= 100.0)
    np.testing.assert_allclose(c.positions[:, 2], 1.0)
    assert np.ptp(c.positions[:, 0]) > 100.0  # spread over the surface
    with pytest.raises(UsageError, match="no ground under 1 of 2 starts"):
        Crowd(flat, [[0.0, 0.0, 0.0], [500.0, 0.0, 0.0]])
    with pytest.raises(UsageError, match="starts"):
        Crowd(flat, np.zeros((3, 2)))
    with pytest.raises(UsageError, match="mode"):
        Crowd(flat, 3, mode="cubic")
    with pytest.raises(UsageError, match="action"):
        c.press("jump", 0.0)
    with pytest.raises(UsageError, match="which"):
        c.press("forward", 0.0, which=[500])


# ------------------------------------------------------------------ heightfield surfaces
# On a Surface made from a heightmap the tick queries the heightfield inline; on any other Surface
# the grid index (the same model, another ground query).


def bumpy() -> Surface:
    """A heightfield on a 0.5 m grid over [-5, 5]²: two bumps and a 45° roof along x = 1.5."""
    x = np.linspace(-5.0, 5.0, 21)
    gx, gy = np.meshgrid(x, x[::-1])  # row 0 is the north edge
    z = (
        0.8 * np.exp(-((gx + 2.0) ** 2 + (gy - 1.0) ** 2))
        + 0.5 * np.sin(1.3 * gx) * np.cos(0.7 * gy)
        + np.maximum(0.0, 1.0 - np.abs(gx - 1.5))
    )
    return Surface.from_heightmap(z, cell_size=0.5, origin=(-5.0, -5.0))


def test_the_kernels_ground_is_the_surfaces_ground() -> None:
    s = bumpy()
    mesh = Surface.from_arrays(s.vertices, s.faces)
    rng = np.random.default_rng(5)
    pts = np.column_stack([rng.uniform(-5.5, 5.5, 300), rng.uniform(-5.5, 5.5, 300)])
    for surface in (s, mesh):
        kind, hz, gb = crowd_ground(surface)
        for z_ref in (np.inf, 0.2):
            expected, _, _ = surface.ground_batch(pts, z_ref)
            got = np.array([kern.ground_z(kind, hz, gb, x, y, z_ref) for x, y in pts])
            np.testing.assert_array_equal(got, expected)  # NaN where face < 0, in the same places
            assert np.isnan(got).any() and not np.isnan(got).all()


@pytest.mark.parametrize(("mode", "per_frame"), list(MODES))
@pytest.mark.parametrize(("on_ground", "step_height"), [(True, 1.0), (True, 0.1), (False, 1.0)])
def test_crowd_on_a_heightfield_equals_separate_walkers(
    mode: str, per_frame: bool, on_ground: bool, step_height: float
) -> None:
    # step_height 0.1: steps up the bumps are refused, and lines between targets dip under the
    # ground by more than the step height (the on-ground query falls back to the top)
    rng = np.random.default_rng(12)
    jitter = np.cumsum(rng.uniform(0.002, 0.06, size=120))
    frames = np.concatenate([frame_times(60.0, 1.0), [1.7], 1.7 + jitter[jitter < 2.0]])
    walkers, crowd, _ = run_both(
        bumpy(), mode, per_frame, frames, on_ground=on_ground, step_height=step_height
    )
    assert crowd._ground[0] == kern.GROUND_HEIGHTFIELD
    for i, w in enumerate(walkers):
        assert STATUS_NAMES[crowd.status[i]] == w.status
        assert crowd.events_processed[i] == w.events_processed
    assert STATUS_NO_GROUND in crowd.status_names


def test_heightfield_and_grid_ground_give_the_same_crowd_on_many_walkers() -> None:
    # 20,000 walkers: the compiled tick runs in several chunks on all threads; the same terrain
    # as a heightfield and as a plain mesh (the grid index)
    s = terrain("hills")
    n = 20_000
    fast, general = Crowd(s, n), Crowd(Surface.from_arrays(s.vertices, s.faces), n)
    assert fast._ground[0] == kern.GROUND_HEIGHTFIELD and general._ground[0] == kern.GROUND_GRID
    rng = np.random.default_rng(3)
    period = 1.0 / fast.event_rate
    phase = rng.uniform(0.0, period, n)
    left = rng.random(n) < 0.4
    right = rng.random(n) < 0.2
    back = np.flatnonzero(rng.random(n) < 0.1)
    times = np.concatenate([frame_times(60.0, 0.6), [2.5], 2.5 + frame_times(30.0, 0.5)])
    for c in (fast, general):
        c.press("forward", phase)
        c.press("left", phase[left], which=left)
        c.press("right", 0.01, which=right)
    for j, t in enumerate(times):
        for c in (fast, general):
            if j == 10:
                c.release("forward", t - 0.001, which=back)
                c.press("back", t - 0.001, which=back)
            if j == 20:
                c.release("left", t)
            if j == 30:
                c.mode = "exponential"
            if j == 45:
                c.per_frame = True
            if j == 55:
                c.mode = "none"
            c.update(float(t))
        for name in ("positions", "orientations", "target_positions", "target_orientations"):
            np.testing.assert_allclose(getattr(fast, name), getattr(general, name), atol=1e-9)
        np.testing.assert_array_equal(fast.status, general.status)
        np.testing.assert_array_equal(fast.events_processed, general.events_processed)
    assert fast.events_processed.sum() > 5 * n
    assert np.count_nonzero(fast.status) > 0  # some were refused (the edge, the slope limit)
