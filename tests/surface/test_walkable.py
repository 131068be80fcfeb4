"""Walkable masks: ground queries never answer with a face the mask leaves out."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from surfwalk.errors import SurfaceError
from surfwalk.surface import GROUND_METHODS, Surface

RALPH_TERRAIN_FACES = 2040  # data/ralph/README.md: terrain is faces [0, 2040)


def test_ralph_with_its_terrain_walkable_is_the_ground_mesh(ralph_all_path, ralph_ground_path):
    everything = Surface.load(ralph_all_path)
    walk = Surface.load(ralph_all_path, walkable=f"0:{RALPH_TERRAIN_FACES}")
    ground = Surface.load(ralph_ground_path)
    mask = np.zeros(len(everything.faces), bool)
    mask[:RALPH_TERRAIN_FACES] = True
    arrays = Surface.from_arrays(everything.vertices, everything.faces, walkable=mask)
    assert walk.walkable is not None and np.array_equal(walk.walkable, mask)
    assert not walk.walkable.flags.writeable
    assert everything.walkable is None
    rng = np.random.default_rng(3)
    (x0, y0, _), (x1, y1, _) = everything.bounds
    xy = rng.uniform([x0, y0], [x1, y1], (20_000, 2))
    # points on the terrain's vertices and edge midpoints too (shared with the wall and rocks?)
    tv = ground.vertices[ground.faces]
    xy = np.vstack([xy, tv[:, 0, :2], 0.5 * (tv[:, 0, :2] + tv[:, 1, :2])])
    z_ref = np.where(rng.random(len(xy)) < 0.5, np.inf, rng.uniform(-5, 30, len(xy)))
    gz, gn, gf = ground.ground_batch(xy, z_ref, method="reference")
    on_something = everything.ground_batch(xy, z_ref, method="reference")[2] >= RALPH_TERRAIN_FACES
    assert on_something.sum() > 2000  # without the mask, many of these points stand on props
    for s in (walk, arrays):
        for method in GROUND_METHODS:
            if method == "heightfield":
                continue
            z, n, f = s.ground_batch(xy, z_ref, method=method)
            assert (f < RALPH_TERRAIN_FACES).all()
            assert np.array_equal(f, gf), method  # the ground file keeps the face order
            np.testing.assert_array_equal(z, gz)
            np.testing.assert_allclose(n, gn, atol=1e-12)  # the paths round normals apart
        for i in range(0, len(xy), 97):  # the scalar path
            hit = s.ground(*xy[i], z_ref[i])
            if gf[i] < 0:
                assert hit is None
            else:
                assert hit is not None and hit.face == gf[i] and hit.z == gz[i]
    assert walk.default_start == ground.default_start


def test_walkable_by_gltf_node_name(tmp_path) -> None:
    scene = trimesh.Scene()
    floor = trimesh.Trimesh(
        [[0, 0, 0], [10, 0, 0], [10, 0, -10], [0, 0, -10]], [[0, 1, 2], [0, 2, 3]]
    )
    box = trimesh.creation.box([2.0, 2.0, 2.0])  # Y-up file: y is up
    scene.add_geometry(floor, node_name="terrain", geom_name="floor")
    scene.add_geometry(
        box,
        node_name="props",
        geom_name="rock_mesh",
        transform=trimesh.transformations.translation_matrix([5, 1, -5]),
    )
    path = tmp_path / "world.glb"
    scene.export(path)
    s = Surface.load(path, walkable="terrain")
    raw = Surface.load(path)
    assert s.walkable is not None and int(s.walkable.sum()) == 2
    assert raw.ground(5.0, 5.0).z == pytest.approx(2.0)  # on the box
    hit = s.ground(5.0, 5.0)
    assert hit.z == 0.0 and s.walkable[hit.face]
    near, _ = s.obstacles.near(5.0, 5.0, 1.0, 1.5)  # inside the box's side walls
    assert len(near) > 0 and not s.walkable[near].any()
    # the mesh's name and several names work too
    assert np.array_equal(Surface.load(path, walkable="floor").walkable, s.walkable)
    assert Surface.load(path, walkable="floor, rock_mesh").walkable.all()
    with pytest.raises(
        SurfaceError, match=r"world\.glb: no node or mesh named 'trees' \(nodes: .*terrain"
    ):
        Surface.load(path, walkable="trees")


def test_walkable_names_a_parent_node(tmp_path) -> None:
    scene = trimesh.Scene()
    tri = trimesh.Trimesh([[0, 0, 0], [1, 0, 0], [0, 0, -1]], [[0, 1, 2]])
    scene.graph.update(frame_to="ground", frame_from=scene.graph.base_frame)
    scene.add_geometry(tri, node_name="tile_a", parent_node_name="ground")
    scene.add_geometry(
        tri.copy(),
        node_name="tile_b",
        parent_node_name="ground",
        transform=trimesh.transformations.translation_matrix([1, 0, 0]),
    )
    scene.add_geometry(
        tri.copy(),
        node_name="rock",
        transform=trimesh.transformations.translation_matrix([3, 0, 0]),
    )
    path = tmp_path / "tiles.gltf"
    scene.export(path)
    s = Surface.load(path, walkable="ground")
    assert int(s.walkable.sum()) == 2


def test_heightfield_with_a_mask_for_every_method() -> None:
    rng = np.random.default_rng(2)
    z = rng.uniform(0, 3, (9, 12))
    m = 2 * 8 * 11
    mask = rng.random(m) < 0.6
    s = Surface.from_heightmap(z, cell_size=(0.5, 0.75), origin=(3.0, -2.0), walkable=mask)
    plain = Surface.from_heightmap(z, cell_size=(0.5, 0.75), origin=(3.0, -2.0))
    xs = 3.0 + 0.5 * np.arange(12)
    ys = -2.0 + 0.75 * np.arange(9)  # dyadic: edge points are exact
    gx, gy = np.meshgrid(
        np.concatenate([xs, xs[:-1] + 0.25]), np.concatenate([ys, ys[:-1] + 0.375])
    )
    xy = np.vstack(
        [np.column_stack([gx.ravel(), gy.ravel()]), rng.uniform([3, -2], [8.5, 4.0], (3000, 2))]
    )
    ref = s.ground_batch(xy, method="reference")
    assert (ref[2] >= 0).sum() > 1000 and (ref[2] < 0).sum() > 500
    assert mask[ref[2][ref[2] >= 0]].all()
    for method in GROUND_METHODS:
        z_b, _n, f_b = s.ground_batch(xy, method=method)
        assert np.array_equal(f_b >= 0, ref[2] >= 0), method
        assert mask[f_b[f_b >= 0]].all(), method
        np.testing.assert_allclose(z_b, ref[0], atol=1e-12)
        for (x, y), f in zip(xy[::37], f_b[::37], strict=True):
            hit = s.ground(x, y, method=method)
            assert (hit is None) == (f < 0)
            assert hit is None or mask[hit.face]
    # where the plain lookup lands on a walkable face, the masked one answers the same
    pf = plain.ground_batch(xy)[2]
    keep = mask[pf]
    assert np.array_equal(s.ground_batch(xy, method="heightfield")[2][keep], pf[keep])


@pytest.mark.parametrize(
    ("walkable", "message"),
    [
        (np.ones(3, bool), r"shape \(2,\)"),
        (np.array([1, 0]), "bool mask or a range"),
        ("terrain", "node names apply to files"),
        (range(5), "outside the 2 faces"),
        ([[True, False]], r"shape \(2,\)"),
    ],
)
def test_bad_masks_are_one_line_errors(walkable, message) -> None:
    v = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float)
    with pytest.raises(SurfaceError, match=message):
        Surface.from_arrays(v, [[0, 1, 2], [0, 2, 3]], walkable=walkable, name="sq")


def test_walkable_strings_of_files(ralph_ground_path) -> None:
    s = Surface.load(ralph_ground_path, walkable=":100")
    assert int(s.walkable.sum()) == 100 and s.walkable[:100].all()
    assert s.ground_batch(s.vertices[s.faces[150:160]].mean(axis=1)[:, :2])[2].tolist() == [-1] * 10
    with pytest.raises(
        SurfaceError,
        match=r"ralph_world_ground\.ply: walkable 'terrain': \.ply files have no named nodes",
    ):
        Surface.load(ralph_ground_path, walkable="terrain")
    with pytest.raises(SurfaceError, match="selects no face"):
        Surface.load(ralph_ground_path, walkable="5000:6000")


def test_no_walkable_face_means_no_ground_for_every_method() -> None:
    # found by tests/surface/test_ground_properties.py: the reference failed on an empty mask
    s = Surface.from_arrays(np.eye(3), [[0, 1, 2]], walkable=np.array([False]))
    for method in ("auto", "grid", "reference"):
        assert s.ground(0.2, 0.2, method=method) is None
        assert s.ground_batch([[0.2, 0.2]], method=method)[2].tolist() == [-1]
