"""The renderer on a real (EGL, offscreen) OpenGL context: pixels where the projection says.

Expected pixel positions come from ``proj @ view @ p`` computed here in float64; colours are
checked against the documented palette (walker red, heading mark yellow, sky cleared to SKY_RGB),
and by comparing a render with the object against one without it.
"""

from __future__ import annotations

import math

import moderngl
import numpy as np
import pytest

from surfwalk.camera import FollowCamera, OrbitCamera
from surfwalk.errors import DisplayError
from surfwalk.pose import pose_to_matrix, quat_from_yaw
from surfwalk.surface import Surface, terrain
from surfwalk.viewer import gl
from surfwalk.viewer.renderer import SKY_RGB, Renderer
from surfwalk.viewer.terrain_mesh import (
    LOD_STRIDES,
    build_chunks,
    chunk_heightfield,
    frustum_visible,
    grid_shape,
)

W, H = 320, 180
RADIUS = 1.0
FAR_AWAY = np.array([1e5, 1e5, -1e5])  # a walker position outside every view used here


@pytest.fixture(scope="module")
def hills() -> Surface:
    return terrain("hills")


@pytest.fixture(scope="module")
def renderer(gl_ctx: moderngl.Context, hills: Surface) -> Renderer:
    return Renderer(gl_ctx, hills, offscreen=True, size=(W, H))


def walker_matrix(surface: Surface, x: float, y: float, yaw: float) -> np.ndarray:
    hit = surface.ground(x, y)
    assert hit is not None
    return pose_to_matrix((x, y, hit.z + RADIUS), quat_from_yaw(yaw))


def project(proj: np.ndarray, view: np.ndarray, p: np.ndarray) -> tuple[float, float]:
    """Pixel (column, row from the top) of world point p."""
    c = proj @ view @ np.append(p, 1.0)
    ndc = c[:3] / c[3]
    return (ndc[0] + 1.0) / 2.0 * W, (1.0 - ndc[1]) / 2.0 * H


def render(r: Renderer, view: np.ndarray, proj: np.ndarray, model: np.ndarray, **kw) -> np.ndarray:
    r.draw(view, proj, model=model, sphere_radius=RADIUS, **kw)
    return r.read_pixels().astype(np.int32)


def test_matrix_bytes_are_column_major_float32() -> None:
    m = np.arange(16, dtype=np.float64).reshape(4, 4)  # m[r, c] = 4 r + c
    flat = np.frombuffer(gl.matrix_bytes(m), dtype=np.float32)
    # Column-major: element k is row k % 4 of column k // 4.
    expect = [4 * (k % 4) + k // 4 for k in range(16)]
    assert flat.tolist() == expect


def test_no_egl_is_one_line_display_error(monkeypatch: pytest.MonkeyPatch) -> None:
    def fail(**_: object) -> None:
        raise Exception("eglGetDisplay failed\nmore detail")

    monkeypatch.setattr(moderngl, "create_standalone_context", fail)
    with pytest.raises(DisplayError) as err:
        gl.offscreen_context()
    msg = str(err.value)
    assert "\n" not in msg and "surfwalk drive" in msg and "eglGetDisplay failed" in msg


def test_sphere_is_drawn_where_the_projection_puts_it(renderer: Renderer, hills: Surface) -> None:
    model = walker_matrix(hills, 10.0, -5.0, 0.3)
    centre = model[:3, 3]
    orbit = OrbitCamera(
        centre, distance=12.0, azimuth=math.radians(-70), elevation=math.radians(35)
    )
    view, proj = orbit.view_matrix(), renderer.projection()
    renderer.lod = False  # LOD follows the walker: keep the terrain the same in both renders
    try:
        with_sphere = render(renderer, view, proj, model)
        without = render(renderer, view, proj, pose_to_matrix(FAR_AWAY, quat_from_yaw(0.0)))
    finally:
        renderer.lod = True
    u, v = project(proj, view, centre)
    col, row = int(u), int(v)
    px = with_sphere[row, col]
    assert px[0] > 2 * px[1] and px[0] > 2 * px[2]  # the walker's red (lit or in shade)
    assert np.abs(px - without[row, col]).sum() > 100  # and not the terrain's colour
    # Far from the sphere (more than 3 projected radii) nothing changed.
    edge = project(proj, view, centre + RADIUS * orbit_right(view))
    radius_px = math.hypot(edge[0] - u, edge[1] - v)
    rr, cc = np.mgrid[0:H, 0:W]
    far = np.hypot(cc + 0.5 - u, rr + 0.5 - v) > 3.0 * radius_px
    assert np.array_equal(with_sphere[far], without[far])


def orbit_right(view: np.ndarray) -> np.ndarray:
    """The camera's right axis in world coordinates (first row of the view rotation)."""
    return view[0, :3]


def test_follow_camera_terrain_below_sky_above(renderer: Renderer, hills: Surface) -> None:
    model = walker_matrix(hills, 0.0, 0.0, 0.0)
    view = FollowCamera().view_matrix(model)
    img = render(renderer, view, renderer.projection(), model)
    sky = np.round(np.array(SKY_RGB) * 255).astype(np.int32)
    assert np.all(np.abs(img[0] - sky) <= 1)  # top row: cleared sky
    assert np.all(np.abs(img[-1] - sky).sum(axis=1) > 30)  # bottom row: terrain everywhere
    # The terrain's colour ramp is not the sky: more than half the image is terrain.
    terrain_px = np.abs(img - sky).sum(axis=2) > 30
    assert terrain_px.mean() > 0.5


@pytest.mark.parametrize("yaw_deg", [30.0, 210.0, -100.0])
def test_heading_mark_is_on_the_body_x_side(
    renderer: Renderer, hills: Surface, yaw_deg: float
) -> None:
    yaw = math.radians(yaw_deg)
    model = walker_matrix(hills, -20.0, 15.0, yaw)
    centre = model[:3, 3]
    top = OrbitCamera(centre, distance=8.0, azimuth=math.radians(-90), elevation=math.radians(89))
    view, proj = top.view_matrix(), renderer.projection()
    img = render(renderer, view, proj, model)
    without = render(renderer, view, proj, pose_to_matrix(FAR_AWAY, quat_from_yaw(0.0)))
    changed = np.abs(img - without).sum(axis=2) > 40
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    yellow = changed & (r > 150) & (g > 130) & (b < 0.7 * g)
    assert yellow.sum() > 20
    rows, cols = np.nonzero(yellow)
    u, v = project(proj, view, centre)
    nose = project(proj, view, centre + RADIUS * model[:3, 0])  # body +x, 1 radius out
    got = np.array([cols.mean() + 0.5 - u, rows.mean() + 0.5 - v])
    want = np.array([nose[0] - u, nose[1] - v])
    cos = got @ want / (np.linalg.norm(got) * np.linalg.norm(want))
    assert cos > math.cos(math.radians(15.0))


def test_lod_keeps_the_image_near_the_walker(gl_ctx: moderngl.Context) -> None:
    surface = terrain("jacksboro")
    r = Renderer(gl_ctx, surface, offscreen=True, size=(W, H))
    (x0, y0, _), (x1, y1, _) = surface.bounds
    model = walker_matrix(surface, 0.5 * (x0 + x1), 0.5 * (y0 + y1), math.radians(40))
    view = FollowCamera().view_matrix(model)
    proj = r.projection()
    r.lod = True
    with_lod = render(r, view, proj, model)
    lod_triangles = r.stats.triangles
    r.lod = False
    full = render(r, view, proj, model)
    full_triangles = r.stats.triangles
    r.release()
    assert lod_triangles < 0.8 * full_triangles  # LOD did drop detail somewhere ...
    u, v = project(proj, view, model[:3, 3])
    box = (slice(int(v) - 40, int(v) + 40), slice(int(u) - 60, int(u) + 60))
    assert np.array_equal(with_lod[box], full[box])  # ... but not near the walker
    assert np.abs(with_lod - full).mean() < 2.0  # and hardly anywhere on screen


def test_ghost_trail_and_crowd_show(renderer: Renderer, hills: Surface) -> None:
    model = walker_matrix(hills, 30.0, 30.0, 0.0)
    ahead = walker_matrix(hills, 33.0, 30.0, 0.0)
    orbit = OrbitCamera(
        model[:3, 3], distance=14.0, azimuth=math.radians(-90), elevation=math.radians(50)
    )
    view, proj = orbit.view_matrix(), renderer.projection()
    plain = render(renderer, view, proj, model)
    ghost = render(renderer, view, proj, model, target=ahead)
    u, v = project(proj, view, ahead[:3, 3])
    assert np.abs(ghost[int(v), int(u)] - plain[int(v), int(u)]).sum() > 30
    behind = np.array([walker_matrix(hills, 30.0 - k, 30.0, 0.0)[:3, 3] for k in range(6, -1, -1)])
    trail = render(renderer, view, proj, model, trail=behind)
    u, v = project(proj, view, behind[1] - np.array([0.0, 0.0, RADIUS]))
    assert np.abs(trail[int(v), int(u)] - plain[int(v), int(u)]).sum() > 30
    crowd_xy = [(26.0, 34.0), (35.0, 26.0)]
    crowd = np.array([walker_matrix(hills, x, y, 0.0)[:3, 3] for x, y in crowd_xy])
    quats = np.array([quat_from_yaw(1.0), quat_from_yaw(-2.0)])
    many = render(renderer, view, proj, model, crowd_positions=crowd, crowd_orientations=quats)
    for p in crowd:
        u, v = project(proj, view, p)
        assert np.abs(many[int(v), int(u)] - plain[int(v), int(u)]).sum() > 30


def test_resize_to_zero_does_not_crash(renderer: Renderer, hills: Surface) -> None:
    model = walker_matrix(hills, 0.0, 0.0, 0.0)
    view = FollowCamera().view_matrix(model)
    renderer.resize(0, 0)
    renderer.draw(view, renderer.projection(), model=model)
    assert renderer.read_pixels().shape == (0, 0, 3)
    renderer.resize(W, H)
    renderer.draw(view, renderer.projection(), model=model)
    assert renderer.read_pixels().shape == (H, W, 3)


# ---------------------------------------------------------------- chunks (numpy, no GL)


def canonical(faces: np.ndarray) -> np.ndarray:
    f = np.sort(np.asarray(faces).reshape(-1, 3), axis=1)
    return f[np.lexsort(f.T[::-1])]


def test_full_detail_chunks_are_exactly_the_surface_triangles(hills: Surface) -> None:
    ch = build_chunks(hills.vertices, hills.faces, hills.vertex_normals)
    assert ch.grid == (128, 128)
    level0 = np.concatenate(
        [ch.indices[f : f + c] for f, c in zip(ch.first[0], ch.count[0], strict=True)]
    )
    assert np.array_equal(canonical(level0), canonical(hills.faces))
    # Positions are relative to the centre and come back exactly (float32 of small numbers).
    back = ch.vertices[: len(hills.vertices), :3].astype(np.float64) + ch.centre
    assert np.abs(back - hills.vertices).max() < 1e-4


def test_coarse_levels_have_no_error_on_a_plane() -> None:
    rows, cols = 41, 37
    yy, xx = np.mgrid[0:rows, 0:cols]
    z = 0.3 * xx - 0.7 * yy + 5.0  # linear interpolation reproduces a plane exactly
    s = Surface.from_heightmap(z, cell_size=(2.0, 3.0))
    ch = chunk_heightfield(s.vertices, s.vertex_normals, rows, cols)
    assert ch.levels == len(LOD_STRIDES)
    assert np.abs(ch.error).max() < 1e-9


def test_a_dropped_spike_is_the_coarse_error() -> None:
    rows = cols = 33
    z = np.zeros((rows, cols))
    z[5, 7] = 2.5  # odd row and column: gone at every stride >= 2
    s = Surface.from_heightmap(z, cell_size=(1.0, 1.0))
    ch = chunk_heightfield(s.vertices, s.vertex_normals, rows, cols)
    holder = next(k for k in range(ch.chunks) if np.all(ch.chunk_rc[k] == (0, 0)))
    assert ch.error[0, holder] == 0.0
    assert np.allclose(ch.error[1:, holder], 2.5)


def test_grid_shape_rejects_a_non_grid_mesh(hills: Surface) -> None:
    assert grid_shape(hills.vertices, hills.faces) == (128, 128)
    rng = np.random.default_rng(3)
    assert grid_shape(hills.vertices, hills.faces[rng.permutation(len(hills.faces))]) == (128, 128)
    perm = rng.permutation(len(hills.vertices))
    inverse = np.argsort(perm)
    assert grid_shape(hills.vertices[perm], inverse[hills.faces]) is None


def test_frustum_culls_boxes_behind_and_beside() -> None:
    from surfwalk.pose import look_at, perspective

    view = look_at((0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 0.0, 1.0))  # looking along +x
    clip = perspective(math.radians(60.0), 1.0, 0.1, 100.0) @ view
    centres = np.array([[10.0, 0.0, 0.0], [-10.0, 0.0, 0.0], [10.0, 30.0, 0.0], [200.0, 0, 0]])
    lo, hi = centres - 1.0, centres + 1.0
    assert frustum_visible(lo, hi, clip).tolist() == [True, False, False, False]


def test_terrain_colours_ramp_rock_and_two_sided() -> None:
    from surfwalk.viewer.renderer import terrain_colors

    up = np.array([0.0, 0.0, 1.0])
    steep = np.array([math.sin(math.radians(60)), 0.0, math.cos(math.radians(60))])
    c = terrain_colors([0.0, 100.0, 0.0, 0.0], np.array([up, up, steep, -up]), (0.0, 100.0)).astype(
        int
    )
    low, high, rock, down = c[:, :3]
    assert low[1] > low[0] and low[1] > low[2]  # low ground is green
    assert high.min() > 200  # the top of the range is snow
    assert (rock[1] - rock[0]) < (low[1] - low[0]) / 2  # steep ground is mostly rock, not green
    assert np.array_equal(down, low)  # a face pointing down is lit like one pointing up
    assert np.all(c[:, 3] == 255)


def test_read_pixels_into_a_given_array(renderer: Renderer, hills: Surface) -> None:
    model = walker_matrix(hills, 0.0, 0.0, 0.0)
    renderer.draw(FollowCamera().view_matrix(model), renderer.projection(), model=model)
    fresh = renderer.read_pixels()
    out = np.zeros((H, W, 3), dtype=np.uint8)
    assert renderer.read_pixels(out=out) is out
    assert np.array_equal(out, fresh)
    with pytest.raises(ValueError):
        renderer.read_pixels(out=np.zeros((H, W + 1, 3), dtype=np.uint8))


def _cracks(r: Renderer, view: np.ndarray, model: np.ndarray) -> int:
    """Sky pixels in the LOD render that lie 3+ pixels inside the terrain of the full render."""
    sky = np.round(np.array(SKY_RGB) * 255)
    r.lod = True
    r.draw(view, r.projection(), model=model)
    coarse = r.read_pixels()
    r.lod = False
    r.draw(view, r.projection(), model=model)
    full = r.read_pixels()
    r.lod = True
    terrain_full = np.abs(full - sky).sum(axis=2) > 3
    inside = np.lib.stride_tricks.sliding_window_view(terrain_full, (7, 7)).all(axis=(2, 3))
    sky_coarse = (np.abs(coarse - sky).sum(axis=2) <= 3)[3:-3, 3:-3]
    return int((sky_coarse & inside).sum())


def test_lod_levels_meet_without_cracks(
    gl_ctx: moderngl.Context, monkeypatch: pytest.MonkeyPatch
) -> None:
    surface = terrain("jacksboro")
    r = Renderer(gl_ctx, surface, offscreen=True, size=(640, 360))
    (x0, y0, _), (x1, y1, _) = surface.bounds
    centre = np.array([0.5 * (x0 + x1), 0.5 * (y0 + y1), 600.0])
    # The walker far above the terrain: no chunk is forced to full detail.
    model = pose_to_matrix(centre + np.array([0.0, 0.0, 1e4]), quat_from_yaw(0.0))
    views = [
        OrbitCamera(centre, 9000.0, math.radians(-60), math.radians(el)).view_matrix()
        for el in (20.0, 60.0)
    ]
    assert [_cracks(r, v, model) for v in views] == [0, 0]
    # Without the skirts the same views do show the sky through cracks (the check can fail).
    import surfwalk.viewer.renderer as renderer_module

    ranges = renderer_module.draw_ranges
    monkeypatch.setattr(
        renderer_module, "draw_ranges", lambda ch, lv, eye=None: (ranges(ch, lv, eye)[0], [])
    )
    assert all(_cracks(r, v, model) > 20 for v in views)
    r.release()


def test_mesh_chunks_hold_every_triangle_once(hills: Surface) -> None:
    # The hills with shuffled vertices is no longer a grid: it is chunked as a plain mesh.
    rng = np.random.default_rng(5)
    perm = rng.permutation(len(hills.vertices))
    inverse = np.argsort(perm)
    vertices, faces = hills.vertices[perm], inverse[hills.faces]
    ch = build_chunks(vertices, faces, hills.vertex_normals[perm])
    assert ch.grid is None and ch.levels == 1 and ch.chunks > 1
    tris = np.concatenate(
        [ch.indices[f : f + c] for f, c in zip(ch.first[0], ch.count[0], strict=True)]
    )
    assert np.array_equal(canonical(tris), canonical(faces))
    # Every triangle lies inside its chunk's bounding box.
    for k in range(ch.chunks):
        f, c = ch.first[0, k], ch.count[0, k]
        p = ch.vertices[ch.indices[f : f + c], :3]
        assert np.all(p >= ch.lo[k] - 1e-4) and np.all(p <= ch.hi[k] + 1e-4)
