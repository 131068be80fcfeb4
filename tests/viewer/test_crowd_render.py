"""The crowd's culling and levels of detail, on a real (EGL, offscreen) OpenGL context.

Expected levels come from the camera here, by another route than the code under test: the
walker's camera-space position from ``view``, its size on screen from the projection's focal length,
and the frustum as four side planes through the eye (angles from ``proj``) plus near and far.
"""

from __future__ import annotations

import math

import moderngl
import numba
import numpy as np
import pytest

from surfwalk.camera import OrbitCamera
from surfwalk.motion.crowd import Crowd
from surfwalk.pose import perspective, pose_to_matrix, quat_from_yaw
from surfwalk.surface import Surface, terrain
from surfwalk.viewer import meshes
from surfwalk.viewer.app import mean_row
from surfwalk.viewer.crowd_lod import (
    HYSTERESIS,
    LEVELS,
    LOW_MIN_PX,
    PARALLEL_MIN_WALKERS,
    SPHERE_MIN_PX,
    SPRITE_MIN_PX,
    SPRITE_SHIFT_RADII,
    CrowdLod,
)
from surfwalk.viewer.crowd_tick import CrowdTicker
from surfwalk.viewer.renderer import Renderer

W, H = 320, 180
RADIUS = 1.0
#: The bounding sphere of a walker and its nose (sphere radii), from the mesh's own numbers.
BOUND = meshes.NOSE_TIP_X
#: Walkers this close (relative) to a level threshold, or this close (m) to a frustum plane, are
#: left out of the scene: which side they fall on is a matter of rounding.
SIZE_MARGIN = 0.2
PLANE_MARGIN_M = 0.3


@pytest.fixture(scope="module")
def hills() -> Surface:
    return terrain("hills")


@pytest.fixture(scope="module")
def renderer(gl_ctx: moderngl.Context, hills: Surface) -> Renderer:
    return Renderer(gl_ctx, hills, offscreen=True, size=(W, H))


def on_ground(surface: Surface, xy: np.ndarray) -> np.ndarray:
    z, _, face = surface.ground_batch(xy, None)
    assert np.all(face >= 0)
    return np.column_stack([xy, z + RADIUS])


def expected_levels(p: np.ndarray, view: np.ndarray, proj: np.ndarray) -> tuple[np.ndarray, ...]:
    """(level name per walker or 'culled', ambiguous mask) from the camera, independently."""
    cam = (np.column_stack([p, np.ones(len(p))]) @ view.T)[:, :3]
    depth = -cam[:, 2]  # metres in front of the eye
    tan_x, tan_y = 1.0 / proj[0, 0], 1.0 / proj[1, 1]
    near = proj[2, 3] / (proj[2, 2] - 1.0)
    far = proj[2, 3] / (proj[2, 2] + 1.0)
    bound = BOUND * RADIUS
    # Signed distances (m) outside each side plane through the eye, and beyond near and far.
    outside = np.column_stack(
        [
            (cam[:, 0] - tan_x * depth) / math.hypot(1.0, tan_x),
            (-cam[:, 0] - tan_x * depth) / math.hypot(1.0, tan_x),
            (cam[:, 1] - tan_y * depth) / math.hypot(1.0, tan_y),
            (-cam[:, 1] - tan_y * depth) / math.hypot(1.0, tan_y),
            near - depth,
            depth - far,
        ]
    )
    culled = np.any(outside > bound, axis=1)
    size_px = RADIUS * (H / 2.0) / (tan_y * np.maximum(depth, 1e-9))
    level = np.select(
        [size_px >= SPHERE_MIN_PX, size_px >= LOW_MIN_PX, size_px >= SPRITE_MIN_PX],
        ["sphere", "low", "sprite"],
        "dot",
    )
    # A sprite or dot whose point would have its centre off screen is drawn as the coarse mesh: the
    # point is centred up to SPRITE_SHIFT_RADII radii off the walker's centre, in the view plane.
    shift = SPRITE_SHIFT_RADII * RADIUS
    off_screen = (np.abs(cam[:, 0]) + shift > tan_x * depth) | (
        np.abs(cam[:, 1]) + shift > tan_y * depth
    )
    level = np.where(np.isin(level, ["sprite", "dot"]) & off_screen, "low", level)
    level = np.where(culled, "culled", level)
    near_threshold = np.zeros(len(p), dtype=bool)
    for t in (SPHERE_MIN_PX, LOW_MIN_PX, SPRITE_MIN_PX):
        near_threshold |= np.abs(size_px / t - 1.0) < SIZE_MARGIN
    near_plane = np.any(np.abs(outside - bound) < PLANE_MARGIN_M, axis=1)
    centre_at_edge = (np.abs(np.abs(cam[:, 0]) + shift - tan_x * depth) < PLANE_MARGIN_M) | (
        np.abs(np.abs(cam[:, 1]) + shift - tan_y * depth) < PLANE_MARGIN_M
    )
    return level, near_threshold | near_plane | centre_at_edge


def scene(hills: Surface) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(walker model, view, crowd positions, crowd orientations): a grid of walkers around the
    walker, seen from an orbit camera so that some are near, some far, some behind or beside."""
    model = pose_to_matrix(tuple(on_ground(hills, np.array([[20.0, 20.0]]))[0]), quat_from_yaw(0.0))
    orbit = OrbitCamera(
        model[:3, 3], distance=7.0, azimuth=math.radians(-120), elevation=math.radians(15)
    )
    near, far = np.arange(-40.0, 41.0, 2.0), np.arange(-180.0, 181.0, 9.0)
    xy = np.concatenate([np.stack(np.meshgrid(g, g), axis=-1).reshape(-1, 2) for g in (near, far)])
    xy = xy + model[:2, 3]
    (x0, y0, _), (x1, y1, _) = hills.bounds
    xy = xy[(xy[:, 0] > x0) & (xy[:, 0] < x1) & (xy[:, 1] > y0) & (xy[:, 1] < y1)]
    yaw = np.random.default_rng(7).uniform(-math.pi, math.pi, len(xy))
    quats = np.array([quat_from_yaw(a) for a in yaw])
    return model, orbit.view_matrix(), on_ground(hills, xy), quats


def test_counts_per_level_and_culling_follow_the_camera(renderer: Renderer, hills: Surface) -> None:
    model, view, p, q = scene(hills)
    proj = renderer.projection()
    level, ambiguous = expected_levels(p, view, proj)
    p, q, level = p[~ambiguous], q[~ambiguous], level[~ambiguous]
    names = (*LEVELS, "culled")
    expected = {name: int(np.count_nonzero(level == name)) for name in names}
    assert all(expected[name] >= 3 for name in names), expected  # the scene has every case

    renderer.crowd.lod = CrowdLod()  # no hysteresis from an earlier test
    renderer.draw(
        view, proj, model=model, sphere_radius=RADIUS, crowd_positions=p, crowd_orientations=q
    )
    assert renderer.stats.crowd_levels == expected
    got = np.array([(*LEVELS, "culled")[v] for v in renderer.crowd.lod.levels])
    assert np.array_equal(got, level)  # and walker by walker


def test_culled_walkers_are_outside_the_view(renderer: Renderer, hills: Surface) -> None:
    model, view, p, q = scene(hills)
    proj = renderer.projection()
    renderer.crowd.lod = CrowdLod()
    renderer.draw(
        view, proj, model=model, sphere_radius=RADIUS, crowd_positions=p, crowd_orientations=q
    )
    culled = renderer.crowd.lod.levels < 0
    assert 10 < np.count_nonzero(culled) < len(p) - 10
    # Points all over each culled walker's bounding sphere: none projects inside the view volume.
    rng = np.random.default_rng(3)
    d = rng.normal(size=(400, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    pts = (p[culled][:, None, :] + BOUND * RADIUS * d[None, :, :]).reshape(-1, 3)
    clip = np.column_stack([pts, np.ones(len(pts))]) @ (proj @ view).T
    inside = np.all(np.abs(clip[:, :3]) <= clip[:, 3:4], axis=1) & (clip[:, 3] > 0)
    assert not inside.any()
    # And drawing only the culled walkers changes no pixel.
    renderer.draw(view, proj, model=model, sphere_radius=RADIUS)
    plain = renderer.read_pixels()
    renderer.draw(
        view,
        proj,
        model=model,
        sphere_radius=RADIUS,
        crowd_positions=p[culled],
        crowd_orientations=q[culled],
    )
    assert renderer.stats.crowd_levels["culled"] == np.count_nonzero(culled)
    assert np.array_equal(renderer.read_pixels(), plain)


def straight_ahead(depth: float) -> tuple[np.ndarray, np.ndarray]:
    """(view, position): an eye at the origin looking along +x, a walker ``depth`` m ahead."""
    eye_from_world = np.array(
        [[0.0, -1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [-1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]]
    )
    return eye_from_world, np.array([[depth, 0.0, 0.0]])


def test_hysteresis_keeps_a_level_until_past_the_band() -> None:
    focal_px = 100.0
    lod = CrowdLod()

    def level_at(size_px: float) -> str:
        nonlocal lod
        view, p = straight_ahead(focal_px * RADIUS / size_px)
        proj = perspective(math.radians(60.0), 1.0, 0.1, 1000.0)
        return (*LEVELS, "culled")[lod.classify(p, proj @ view, focal_px, RADIUS)[0]]

    t, h = SPHERE_MIN_PX, 1.0 + HYSTERESIS
    assert level_at(1.3 * t) == "sphere"
    assert level_at(0.95 * t / h + 0.05 * t) == "sphere"  # below the threshold, within the band
    assert level_at(0.97 * t / h) == "low"  # past the band
    assert level_at(0.97 * t * h) == "low"  # above the threshold, within the band
    assert level_at(1.03 * t * h) == "sphere"
    assert level_at(0.95 * t) == "sphere"  # within the band again: kept
    lod = CrowdLod()  # a new one has no memory: the size alone decides
    assert level_at(0.95 * t) == "low"


def one_walker_pixels(
    renderer: Renderer, hills: Surface, size_px: float, level: str | None
) -> np.ndarray:
    """The image of one walker ``size_px`` pixels in radius on screen, drawn at ``level`` (None:
    the same view without it)."""
    ground = on_ground(hills, np.array([[0.0, 0.0]]))[0]
    focal_px = renderer.projection()[1, 1] * H / 2.0
    depth = focal_px * RADIUS / size_px
    walker = ground + np.array([0.0, 0.0, 40.0])  # in the air, against the sky
    eye = walker - np.array([depth, 0.0, 0.0])
    view, _ = straight_ahead(0.0)
    view = view @ pose_to_matrix(tuple(-eye), (1.0, 0.0, 0.0, 0.0))
    lod = CrowdLod()
    lod.sphere_min_px = 0.0 if level == "sphere" else math.inf
    lod.low_min_px = 0.0 if level == "low" else math.inf
    lod.sprite_min_px = math.inf if level == "dot" else 0.0
    renderer.crowd.lod = lod
    renderer.draw(
        view,
        renderer.projection(),
        model=pose_to_matrix((1e5, 1e5, -1e5), (1.0, 0.0, 0.0, 0.0)),  # the walker: out of view
        sphere_radius=RADIUS,
        crowd_positions=None if level is None else walker[None, :],
        crowd_orientations=np.array([quat_from_yaw(math.radians(60))]),
    )
    if level is not None:
        assert renderer.stats.crowd_levels[level] == 1
    return renderer.read_pixels().astype(np.int32)


@pytest.mark.parametrize(
    ("size_px", "finer", "coarser"),
    [
        (SPHERE_MIN_PX, "sphere", "low"),
        (LOW_MIN_PX, "low", "sprite"),
        (SPRITE_MIN_PX, "sprite", "dot"),
    ],
)
def test_neighbouring_levels_look_alike_at_their_threshold(
    renderer: Renderer, hills: Surface, size_px: float, finer: str, coarser: str
) -> None:
    """No popping: at the size where a walker changes level, both levels draw nearly the same
    picture: as much colour change against the empty view, in the same place, and (big enough
    to have an outline) the same outline within a few per cent and colours within a few levels."""
    plain = one_walker_pixels(renderer, hills, size_px, None)
    a = one_walker_pixels(renderer, hills, size_px, finer)
    b = one_walker_pixels(renderer, hills, size_px, coarser)
    renderer.crowd.lod = CrowdLod()
    ink_a, ink_b = (np.abs(x - plain).sum(axis=2).astype(np.float64) for x in (a, b))
    assert abs(ink_b.sum() / ink_a.sum() - 1.0) < 0.25
    rows, cols = np.indices(ink_a.shape)
    centroid = [np.array([(rows * k).sum(), (cols * k).sum()]) / k.sum() for k in (ink_a, ink_b)]
    assert np.linalg.norm(centroid[0] - centroid[1]) < 0.1 * size_px + 0.5
    cover_a, cover_b = ink_a > 0, ink_b > 0
    area = math.pi * size_px**2
    assert 0.8 * area < cover_a.sum() < 1.6 * area + 4  # it is the walker, at about that size
    if size_px >= LOW_MIN_PX:
        xor = np.count_nonzero(cover_a ^ cover_b) / cover_a.sum()
        both = cover_a & cover_b
        assert xor < 0.12
        assert np.abs(a[both] - b[both]).mean() < 12.0


def test_select_writes_each_levels_rows_as_float32_in_walker_order() -> None:
    lod = CrowdLod()
    view, _ = straight_ahead(0.0)
    proj = perspective(math.radians(60.0), 1.0, 0.1, 1000.0)
    focal_px = 100.0
    # Sizes 200, 3, 50, 28.6, 1 px and one behind the eye, in that walker order; read as the
    # viewer reads a Crowd: strided columns of a wider array.
    depth = np.array([0.5, 33.3, 2.0, 3.5, 100.0, -4.0])
    state = np.zeros((6, 12))
    state[:, 0] = depth
    state[:, 5:9] = [quat_from_yaw(0.1 * i) for i in range(6)]
    p, q = state[:, 0:3], state[:, 5:9]
    origin = np.array([1.0, 2.0, 3.0])
    counts = lod.select(p, q, origin, proj @ view, focal_px, RADIUS)
    # sphere: walkers 0, 2 (200, 50 px); low: walker 3 (28.6 px); sprite: walker 1; dot: walker 4.
    assert counts.tolist() == [2, 1, 1, 1]
    assert lod.levels.tolist() == [0, 2, 0, 1, 3, -1]
    for level, walkers in enumerate([[0, 2], [3], [1], [4]]):
        (rows,) = lod.segments(level)
        assert rows.dtype == np.float32 and rows.shape == (len(walkers), 8)
        assert rows[:, 7].tolist() == walkers
        assert np.allclose(rows[:, :3], p[walkers] - origin)
        assert np.allclose(rows[:, 3:7], q[walkers])
    # Without orientations every walker faces +x.
    lod.select(p, None, origin, proj @ view, focal_px, RADIUS)
    assert np.array_equal(lod.segments(0)[0][:, 3:7], [[1.0, 0.0, 0.0, 0.0]] * 2)


def test_a_big_crowd_is_selected_in_chunks_in_walker_order() -> None:
    """A crowd passed on all cores, one chunk per thread, gives the same levels and, per level, the
    same rows in walker order as one small pass per walker would."""
    n = 2 * PARALLEL_MIN_WALKERS + 5
    view, _ = straight_ahead(0.0)
    proj = perspective(math.radians(60.0), 1.0, 0.1, 1000.0)
    rng = np.random.default_rng(11)
    # Ahead at 0.5-200 m (every level), some beside the view or behind the eye.
    p = np.column_stack(
        [rng.uniform(-20.0, 200.0, n), rng.uniform(-60.0, 60.0, n), rng.uniform(-5.0, 5.0, n)]
    )
    q = np.array([quat_from_yaw(a) for a in rng.uniform(-math.pi, math.pi, 64)])[np.arange(n) % 64]
    lod = CrowdLod()
    counts = lod.select(p, q, np.zeros(3), proj @ view, 100.0, RADIUS)
    single = np.array(  # each walker alone, with no memory of an earlier frame
        [CrowdLod().classify(p[i : i + 1], proj @ view, 100.0, RADIUS)[0] for i in range(0, n, 997)]
    )
    assert np.array_equal(lod.levels[::997], single)
    for level in range(len(LEVELS)):
        walkers = np.flatnonzero(lod.levels == level)
        assert counts[level] == len(walkers) > 0
        rows = np.concatenate(lod.segments(level))
        assert len(lod.segments(level)) == numba.get_num_threads()  # a part from each chunk
        assert np.array_equal(rows[:, 7], walkers.astype(np.float32))
        assert np.allclose(rows[:, :3], p[walkers]) and np.allclose(rows[:, 3:7], q[walkers])


def test_a_crowd_ticked_on_its_own_thread_is_drawn_at_the_frames_time(
    renderer: Renderer, hills: Surface
) -> None:
    """The viewer's way (CrowdTicker, crowd_source): the crowd updated on the background thread is
    the crowd updated in place, bit for bit, and the frame drawn from it is the frame drawn from
    that crowd's arrays."""
    model, view, _, _ = scene(hills)
    proj = renderer.projection()
    g = np.arange(-12.0, 13.0, 3.0)
    xy = np.stack(np.meshgrid(g, g), axis=-1).reshape(-1, 2) + model[:2, 3]
    starts = np.column_stack([xy, np.linspace(-math.pi, math.pi, len(xy))])
    ticked, direct = Crowd(hills, starts), Crowd(hills, starts)
    before = direct.positions.copy()
    times = [0.1, 0.25, 0.6]
    for crowd in (ticked, direct):
        crowd.press("forward", 0.0)
    ticker = CrowdTicker(ticked)
    try:
        ticker.start(times)
        renderer.crowd.lod = CrowdLod()
        renderer.draw(view, proj, model=model, sphere_radius=RADIUS, crowd_source=ticker.result)
        got, got_levels = renderer.read_pixels(), dict(renderer.stats.crowd_levels)
    finally:
        ticker.close()
    for t in times:
        direct.update(t)
    assert np.abs(direct.positions - before).max() > 0.5  # the walkers did move
    assert np.array_equal(ticked.positions, direct.positions)
    assert np.array_equal(ticked.orientations, direct.orientations)
    renderer.crowd.lod = CrowdLod()
    renderer.draw(
        view,
        proj,
        model=model,
        sphere_radius=RADIUS,
        crowd_positions=direct.positions,
        crowd_orientations=direct.orientations,
    )
    assert renderer.stats.crowd_levels == got_levels
    assert sum(got_levels[name] for name in LEVELS) > 10
    assert np.array_equal(renderer.read_pixels(), got)


class _BrokenCrowd:
    positions = np.zeros((1, 3))
    orientations = None

    def update(self, t: float) -> None:
        raise ValueError(f"no update to {t}")


def test_an_error_in_the_crowds_tick_reaches_the_frame(renderer: Renderer, hills: Surface) -> None:
    model, view, _, _ = scene(hills)
    ticker = CrowdTicker(_BrokenCrowd())
    try:
        ticker.start([2.5])
        with pytest.raises(ValueError, match=r"no update to 2\.5"):
            renderer.draw(
                view,
                renderer.projection(),
                model=model,
                sphere_radius=RADIUS,
                crowd_source=ticker.result,
            )
        ticker.wait()  # nothing left pending
    finally:
        ticker.close()
    renderer.draw(view, renderer.projection(), model=model, sphere_radius=RADIUS)  # draws again


def test_the_recorded_crowd_mean_is_the_mean_of_the_positions() -> None:
    state = np.random.default_rng(5).uniform(-500.0, 500.0, (1001, 12))
    p = state[:, 4:7]  # as a Crowd's positions: columns of a wider array
    assert np.allclose(mean_row(p), [p[:, k].sum() / len(p) for k in range(3)], rtol=0, atol=1e-9)
