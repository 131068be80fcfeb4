"""Loaders: mesh files round trip through trimesh, scenes keep node transforms, glTF becomes Z-up,
heightmaps from .npy/.npz/PNG, the Roaming Ralph data loads exactly, and every bad file gives a
one-line SurfaceError that starts with the file's path."""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest
import trimesh
from PIL import Image

from surfwalk.errors import SurfaceError
from surfwalk.surface import Surface, load_surface
from surfwalk.surface.loaders import read_mesh

# A small mesh with float32-exact coordinates (STL stores float32), not flat, not symmetric.
VERTICES = np.array(
    [[0, 0, 0], [2, 0, 0.5], [2, 1.5, 1], [0, 1.5, 0.25], [1, 0.75, 2]], dtype=np.float64
)
FACES = np.array([[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]], dtype=np.int64)


def soup(vertices, faces):
    """The triangles as a sorted list of 9 coordinates each (order-free comparison)."""
    tris = np.asarray(vertices)[np.asarray(faces)].reshape(-1, 9)
    return tris[np.lexsort(tris.T[::-1])]


def y_up_to_z_up(v):
    """glTF's Y-up (x, y, z) seen in surfwalk's Z-up world: (x, -z, y)."""
    v = np.asarray(v)
    return np.column_stack([v[:, 0], -v[:, 2], v[:, 1]])


def export(tmp_path, suffix, vertices=VERTICES, faces=FACES):
    path = tmp_path / f"mesh{suffix}"
    trimesh.Trimesh(vertices, faces, process=False).export(path)
    return path


@pytest.mark.parametrize("suffix", [".obj", ".ply", ".off", ".glb", ".gltf"])
def test_mesh_round_trip_keeps_vertices_and_faces(tmp_path, suffix) -> None:
    path = export(tmp_path, suffix)
    s = Surface.load(path, up="z")  # as written (trimesh writes glTF without an axis change)
    np.testing.assert_array_equal(s.vertices, VERTICES)
    np.testing.assert_array_equal(s.faces, FACES)
    assert s.name == path.name


def test_stl_round_trip_keeps_the_triangles(tmp_path) -> None:
    path = export(tmp_path, ".stl")  # STL has no shared vertices: compare triangles
    s = Surface.load(path)
    assert len(s.faces) == len(FACES)
    np.testing.assert_array_equal(soup(s.vertices, s.faces), soup(VERTICES, FACES))


@pytest.mark.parametrize("suffix", [".glb", ".gltf"])
def test_gltf_is_read_as_y_up_by_default(tmp_path, suffix) -> None:
    path = export(tmp_path, suffix)
    s = Surface.load(path)
    np.testing.assert_array_equal(s.vertices, y_up_to_z_up(VERTICES))
    # a rotation keeps the winding: face normals turn with the mesh
    original = Surface.from_arrays(VERTICES, FACES)
    np.testing.assert_allclose(s.face_normals, y_up_to_z_up(original.face_normals), atol=1e-15)


def test_up_option_on_other_formats(tmp_path) -> None:
    path = export(tmp_path, ".ply")
    np.testing.assert_array_equal(Surface.load(path, up="y").vertices, y_up_to_z_up(VERTICES))
    with pytest.raises(SurfaceError, match="up must be one of y, z"):
        Surface.load(path, up="x")


def test_scene_is_flattened_with_node_transforms(tmp_path) -> None:
    scene = trimesh.Scene()
    mesh = trimesh.Trimesh(VERTICES, FACES, process=False)
    shift = np.array([10.0, -4.0, 3.0])
    scene.add_geometry(mesh, node_name="here", geom_name="g")
    scene.add_geometry(
        mesh,
        node_name="there",
        geom_name="g",
        transform=trimesh.transformations.translation_matrix(shift),
    )
    turn = trimesh.transformations.rotation_matrix(math.pi / 2, [0, 0, 1])  # +90° about z
    scene.add_geometry(mesh, node_name="turned", geom_name="g", transform=turn)
    path = tmp_path / "scene.glb"
    scene.export(path)
    s = Surface.load(path, up="z")
    assert len(s.faces) == 3 * len(FACES)
    rotated = np.column_stack([-VERTICES[:, 1], VERTICES[:, 0], VERTICES[:, 2]])
    expected = np.vstack(
        [soup(VERTICES, FACES), soup(VERTICES + shift, FACES), soup(rotated, FACES)]
    )
    got = soup(s.vertices, s.faces)
    np.testing.assert_allclose(got, expected[np.lexsort(expected.T[::-1])], atol=1e-12)


def test_mirroring_node_keeps_normals_outward(tmp_path) -> None:
    scene = trimesh.Scene()
    mirror = np.diag([-1.0, 1.0, 1.0, 1.0])
    scene.add_geometry(trimesh.Trimesh(VERTICES, FACES, process=False), transform=mirror)
    path = tmp_path / "mirror.glb"
    scene.export(path)
    s = Surface.load(path, up="z")
    original = Surface.from_arrays(VERTICES, FACES).face_normals
    np.testing.assert_allclose(s.face_normals, original * [-1.0, 1.0, 1.0], atol=1e-15)


# --------------------------------------------------------------------------------- Ralph


def test_ralph_ground_loads_exactly(ralph_ground_path, read_ply) -> None:
    s = Surface.load(ralph_ground_path)
    v, f = read_ply(ralph_ground_path)
    assert s.vertices.shape == (1089, 3) and s.faces.shape == (2040, 3)
    np.testing.assert_array_equal(s.vertices, v)
    np.testing.assert_array_equal(s.faces, f)
    (x0, y0, z0), (x1, y1, z1) = s.bounds  # the README's table, to its 6 significant digits
    assert (x0, x1) == (pytest.approx(-128.224, abs=5e-4), pytest.approx(46.1926, abs=5e-5))
    assert (y0, y1) == (pytest.approx(-71.7998, abs=5e-5), pytest.approx(51.4531, abs=5e-5))
    assert (z0, z1) == (pytest.approx(-1.69277, abs=5e-6), pytest.approx(9.87325, abs=5e-6))
    assert (s.face_normals[:, 2] > 0).all()  # README: every face winds counter-clockwise


def test_ralph_start_point_is_known_and_on_the_ground(ralph_ground_path, ralph_all_path) -> None:
    for path in (ralph_ground_path, ralph_all_path):
        s = Surface.load(path)
        assert s.default_start == (-107.575, 26.6066, 0.0)
        for method in ("auto", "reference"):
            hit = s.ground(-107.575, 26.6066, method=method)
            assert hit is not None
            corners = s.vertices[s.faces[hit.face]]
            assert corners[:, 2].min() <= hit.z <= corners[:, 2].max()


def test_ralph_all_loads_exactly(ralph_all_path, read_ply) -> None:
    s = Surface.load(ralph_all_path)
    v, f = read_ply(ralph_all_path)
    assert s.vertices.shape == (33573, 3) and s.faces.shape == (33684, 3)
    np.testing.assert_array_equal(s.vertices, v)
    np.testing.assert_array_equal(s.faces, f)
    # the terrain is faces [0, 2040): the same ground as the ground-only file under the start
    hit = s.ground(-107.575, 26.6066)
    assert hit is not None and hit.face < 2040


def test_changed_file_has_no_known_start(tmp_path, ralph_ground_path) -> None:
    copy = tmp_path / "ralph.ply"
    copy.write_bytes(ralph_ground_path.read_bytes() + b"")
    assert Surface.load(copy).default_start == (-107.575, 26.6066, 0.0)  # same bytes
    v, f = read_mesh(ralph_ground_path)
    trimesh.Trimesh(v + np.array([1.0, 0.0, 0.0]), f, process=False).export(copy)
    assert Surface.load(copy).default_start != (-107.575, 26.6066, 0.0)


# --------------------------------------------------------------------------------- heightmaps


def test_npy_heightmap_with_cell_size_origin_and_scale(tmp_path) -> None:
    z = np.array([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]])
    path = tmp_path / "z.npy"
    np.save(path, z)
    s = Surface.load(path, cell_size=(2.0, 4.0), origin=(1.0, -1.0), z_scale=10.0)
    g = s.heightfield
    assert g is not None and (g.dx, g.dy, g.x0, g.y0) == (2.0, 4.0, 1.0, -1.0)
    np.testing.assert_array_equal(g.z, 10.0 * z)
    # row 0 is north: z[0, 2] = 3 at the north-east corner (max x, max y)
    assert s.ground(5.0, 3.0).z == 30.0
    assert s.ground(1.0, -1.0).z == 40.0  # south-west corner: z[1, 0]


def test_npz_first_array_or_named_key(tmp_path) -> None:
    path = tmp_path / "z.npz"
    np.savez(path, first=np.zeros((2, 3)), second=np.ones((4, 2)))
    assert Surface.load(path).heightfield.z.shape == (2, 3)
    assert Surface.load(path, key="second").heightfield.z.shape == (4, 2)
    with pytest.raises(
        SurfaceError, match=r"no array 'third' in the archive \(it has: first, second\)"
    ):
        Surface.load(path, key="third")


def test_default_cell_size_is_one_metre(tmp_path) -> None:
    path = tmp_path / "z.npy"
    np.save(path, np.zeros((3, 4)))
    assert Surface.load(path).bounds == ((0.0, 0.0, 0.0), (3.0, 2.0, 0.0))


def test_pickled_data_is_never_loaded(tmp_path) -> None:
    marker = tmp_path / "executed"

    class Payload:
        def __reduce__(self):
            return (marker.write_text, ("pwned",))

    npy = tmp_path / "obj.npy"
    np.save(npy, np.array([Payload()], dtype=object), allow_pickle=True)
    npz = tmp_path / "obj.npz"
    np.savez(npz, z=np.array([Payload()], dtype=object))
    raw = tmp_path / "raw.npy"
    raw.write_bytes(pickle.dumps(Payload()))
    for path in (npy, npz, raw):
        with pytest.raises(SurfaceError) as info:
            Surface.load(path)
        assert str(info.value).startswith(str(path))
    assert not marker.exists()


@pytest.mark.parametrize("bits", [8, 16])
def test_grayscale_png_values_are_heights(tmp_path, write_png, bits) -> None:
    top = 255 if bits == 8 else 65535
    pixels = np.array([[0, top, 7], [1, 2, top // 3]])
    path = tmp_path / f"h{bits}.png"
    write_png(path, pixels, bits)
    s = Surface.load(path, cell_size=0.5, z_scale=0.01)
    np.testing.assert_allclose(s.heightfield.z, 0.01 * pixels, rtol=1e-15)
    assert s.bounds[1][:2] == (1.0, 0.5)  # 3 columns x 0.5 m, 2 rows x 0.5 m
    assert s.ground(0.5, 0.5).z == pytest.approx(0.01 * top)  # row 0, column 1: north edge


def test_png_written_by_pillow_in_16_bit(tmp_path) -> None:
    pixels = np.array([[0, 40000], [65535, 3]], dtype=np.uint16)
    path = tmp_path / "p.png"
    Image.fromarray(pixels).save(path)
    np.testing.assert_array_equal(Surface.load(path).heightfield.z, pixels)


def test_gray_stored_as_rgb_is_accepted_colour_is_not(tmp_path) -> None:
    gray = np.array([[10, 20], [30, 40]], dtype=np.uint8)
    path = tmp_path / "rgb.png"
    Image.fromarray(np.dstack([gray, gray, gray])).save(path)
    np.testing.assert_array_equal(Surface.load(path).heightfield.z, gray)
    colour = tmp_path / "colour.png"
    Image.fromarray(np.dstack([gray, gray + 1, gray])).save(colour)
    with pytest.raises(SurfaceError, match=r"colour\.png: PNG is a colour image \(mode RGB\)"):
        Surface.load(colour)


# --------------------------------------------------------------------------------- bad input


def write(path, text):
    path.write_bytes(text if isinstance(text, bytes) else text.encode())
    return path


def bad_files(tmp_path):
    nan_ply = (
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
        "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
        "0 0 0\n1 0 nan\n0 1 0\n3 0 1 2\n"
    )
    past_ply = nan_ply.replace("1 0 nan", "1 0 0").replace("3 0 1 2", "3 0 1 5")
    return [
        (tmp_path / "missing.ply", "no such file"),
        (tmp_path / "missing.png", "no such file"),
        (write(tmp_path / "mesh.xyz", "1 2 3"), "unknown file format '.xyz'"),
        (write(tmp_path / "noext", "1 2 3"), "unknown file format '(none)'"),
        (
            write(
                tmp_path / "junk.ply",
                b"ply\nformat binary_little_endian 1.0\nelement vertex 9\n"
                b"property double x\nend_header\n\x00\x01",
            ),
            "cannot read as PLY",
        ),
        (write(tmp_path / "junk.glb", b"glTF garbage" * 10), "cannot read as GLB"),
        (write(tmp_path / "junk.gltf", "{not json"), "cannot read as GLTF"),
        (write(tmp_path / "junk.stl", b"\x00" * 50), "empty mesh"),
        (write(tmp_path / "empty.obj", "# nothing here\n"), "empty mesh"),
        (
            write(
                tmp_path / "points.ply",
                nan_ply.replace("element face 1", "element face 0").replace("3 0 1 2\n", ""),
            ),
            "empty mesh",
        ),
        (write(tmp_path / "nan.ply", nan_ply), "NaN or infinite"),
        (write(tmp_path / "past.ply", past_ply), "past the 3 vertices"),
        (
            write(tmp_path / "past.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n"),
            "cannot read as OBJ",
        ),
        (
            write(tmp_path / "past.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n"),
            ("cannot read as OFF", "point past the 3 vertices"),  # trimesh < 4.7 reads it
        ),
        (write(tmp_path / "junk.png", b"\x89PNG\r\n\x1a\nnot really"), "cannot read as PNG"),
        (write(tmp_path / "junk.npy", b"\x93NUMPY garbage"), "cannot read as npy"),
        (write(tmp_path / "junk.npz", b"PK\x03\x04 garbage"), "cannot read as npz"),
    ]


def test_every_bad_file_gives_a_one_line_error_naming_it(tmp_path) -> None:
    (tmp_path / "adir.ply").mkdir()
    cases = [*bad_files(tmp_path), (tmp_path / "adir.ply", "is a directory")]
    for path, message in cases:
        with pytest.raises(SurfaceError) as info:
            Surface.load(path)
        text = str(info.value)
        assert text.startswith(f"{path}: "), text
        assert any(m in text for m in ((message,) if isinstance(message, str) else message)), text
        assert "\n" not in text


@pytest.mark.parametrize(
    ("array", "message"),
    [
        (np.zeros(5), "heightmap must be 2-D, got shape (5,)"),
        (np.zeros((3, 3, 3)), "heightmap must be 2-D, got shape (3, 3, 3)"),
        (np.array([[0.0, np.nan], [1.0, 2.0]]), "1 NaN or infinite value(s)"),
        (np.array([["a", "b"], ["c", "d"]]), "heightmap must hold numbers"),
    ],
)
def test_bad_heightmap_arrays(tmp_path, array, message) -> None:
    path = tmp_path / "bad.npy"
    np.save(path, array)
    with pytest.raises(SurfaceError) as info:
        Surface.load(path)
    assert str(info.value).startswith(f"{path}: ")
    assert message in str(info.value)


def test_options_that_do_not_apply_to_the_format(tmp_path) -> None:
    mesh = export(tmp_path, ".ply")
    grid = tmp_path / "z.npy"
    np.save(grid, np.zeros((2, 2)))
    with pytest.raises(SurfaceError, match="apply to heightmaps only"):
        load_surface(mesh, cell_size=2.0)
    with pytest.raises(SurfaceError, match="up applies to mesh files only"):
        load_surface(grid, up="y")
    with pytest.raises(SurfaceError, match=r"key applies to \.npz files only"):
        load_surface(grid, key="z")
    with pytest.raises(SurfaceError, match="z_scale must be a finite number"):
        load_surface(grid, z_scale=math.nan)


def test_mesh_z_scale(tmp_path) -> None:
    s = Surface.load(export(tmp_path, ".ply"), z_scale=2.0)
    np.testing.assert_array_equal(s.vertices, VERTICES * [1.0, 1.0, 2.0])


def test_quads_are_triangulated(tmp_path) -> None:
    path = write(tmp_path / "quad.obj", "v 0 0 0\nv 2 0 0\nv 2 2 2\nv 0 2 2\nf 1 2 3 4\n")
    s = Surface.load(path)
    assert s.faces.shape == (2, 3)
    assert s.ground(1.0, 1.0).z == pytest.approx(1.0)  # the plane z = y
    assert s.ground(0.5, 1.5).z == pytest.approx(1.5)


@pytest.mark.parametrize(
    "header",
    [
        b"# caf\xe9 au lait (Latin-1)\no caf\xe9\n",  # not UTF-8
        b"\xef\xbb\xbf",  # a UTF-8 byte-order mark before the first vertex
        b"\xef\xbb\xbf# terrain \xc3\xa9t\xc3\xa9\n",  # BOM, then UTF-8 text
    ],
)
def test_obj_text_encodings_load(tmp_path, header) -> None:
    path = tmp_path / "enc.obj"
    path.write_bytes(header + b"v 0 0 0\nv 2 0 0\nv 0 3 1\nvt 0 0\nf 1 2 3\n")
    s = Surface.load(path)
    np.testing.assert_array_equal(s.vertices, [[0, 0, 0], [2, 0, 0], [0, 3, 1]])
    np.testing.assert_array_equal(s.faces, [[0, 1, 2]])


def test_obj_with_an_mtllib_still_loads(tmp_path) -> None:
    (tmp_path / "m.mtl").write_text("newmtl red\nKd 1 0 0\n")
    path = tmp_path / "mat.obj"
    path.write_text("mtllib m.mtl\nusemtl red\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    import trimesh

    scene = trimesh.load_scene(path, process=False)
    (geom,) = scene.geometry.values()
    assert Surface.load(path).faces.tolist() == geom.faces.tolist()
