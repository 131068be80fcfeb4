"""Mesh diagnostics and `surfwalk info`: counts on hand-made meshes whose answers are known, the
Roaming Ralph files against their README, and bad input reported rather than crashing."""

from __future__ import annotations

import argparse
import io
import warnings

import numpy as np
import pytest
import trimesh

from surfwalk.commands import info
from surfwalk.errors import SurfaceError
from surfwalk.surface.diagnostics import diagnose


def run_info(target, **options) -> tuple[int, str]:
    out = io.StringIO()
    args = argparse.Namespace(terrain=str(target), cell_size=None, z_scale=None, up=None, key=None)
    for key, value in options.items():
        setattr(args, key, value)
    return info.run(args, out=out), out.getvalue()


def test_two_triangles_sharing_an_edge() -> None:
    v = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [5, 5, 5]]
    r = diagnose(v, [[0, 1, 2], [0, 2, 3]])
    assert (r.n_vertices, r.n_faces) == (5, 2)
    assert r.boundary_edges == 4  # the square's rim; the diagonal is shared
    assert r.unreferenced_vertices == 1  # vertex 4
    assert r.bounds == ((0.0, 0.0, 0.0), (1.0, 1.0, 0.0))  # vertex 4 is not in a face
    assert (r.non_manifold_edges, r.inconsistent_edges, r.duplicate_faces) == (0, 0, 0)
    assert (r.degenerate_faces, r.vertical_faces, r.downward_faces) == (0, 0, 0)
    assert not r.fatal
    assert r.problems() == ["4 boundary edges (open surface)", "1 unreferenced vertices"]


def test_closed_tetrahedron_has_no_boundary_and_one_face_down() -> None:
    v = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]
    f = [[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]]  # outward winding; the base faces -z
    r = diagnose(v, f)
    assert r.boundary_edges == 0 and r.inconsistent_edges == 0
    assert r.downward_faces == 1
    assert r.vertical_faces == 2  # the faces in the planes x = 0 and y = 0
    flipped = diagnose(v, [[0, 1, 2], *f[1:]])  # base wound the wrong way
    assert flipped.inconsistent_edges == 3


def test_degenerate_duplicate_and_non_manifold() -> None:
    v = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [2, 0, 0], [0, 0, 1]]
    f = [
        [0, 1, 2],
        [2, 1, 0],  # the same triangle wound the other way: a duplicate
        [0, 1, 3],  # collinear: degenerate, and a third face on edge 0-1
        [0, 0, 4],  # repeated index: degenerate
    ]
    r = diagnose(v, f)
    assert r.degenerate_faces == 2
    assert r.duplicate_faces == 1
    assert r.non_manifold_edges == 1  # edge 0-1 is in faces 0, 1 and 2
    assert r.inconsistent_edges == 1  # 0 -> 1 is walked by faces 0 and 2


def test_nan_vertices_and_bad_indices_are_counted_not_fatal_to_diagnose() -> None:
    v = [[0, 0, 0], [1, 0, np.nan], [0, 1, 0], [1, 1, 0]]
    r = diagnose(v, [[0, 1, 2], [0, 2, 3], [0, 3, 9], [-1, 0, 2]])
    assert r.nonfinite_vertices == 1 and r.bad_faces == 2
    assert r.fatal
    assert r.problems()[:2] == [
        "1 NaN or infinite vertices (cannot be used)",
        "2 faces index past the vertex array or below 0",
    ]
    assert r.bounds == ((0.0, 0.0, 0.0), (1.0, 1.0, 0.0))  # the finite vertices in faces


def test_ralph_files_match_their_readme(ralph_ground_path, ralph_all_path) -> None:
    code, text = run_info(ralph_ground_path)
    assert code == 0
    assert "vertices      1,089" in text and "triangles     2,040" in text
    assert "136 boundary edges" in text  # one outer boundary loop of 136 edges
    assert "start         (-107.575, 26.6066)" in text
    assert "heightfield   no" in text
    assert "downward" not in text and "degenerate" not in text and "duplicate" not in text
    code, text = run_info(ralph_all_path)
    assert code == 0
    assert "vertices      33,573" in text and "triangles     33,684" in text
    for line in [
        "14,217 downward-facing triangles",
        "5 duplicate faces",
        "5 non-manifold edges",
        "10 edges whose faces disagree on winding",
        "270 vertical triangles",  # the wall: 270 of its 272 faces
    ]:
        assert line in text


def test_builtin_terrains() -> None:
    code, text = run_info("jacksboro")
    assert code == 0
    assert "jacksboro (built-in terrain)" in text
    assert "vertices      138,632" in text and "triangles     275,772" in text
    assert "344 rows x 403 columns, cells 74.3509 x 92.6 m" in text
    assert "z             236 … 1076  (840 m)" in text
    # a grid's rim: 2 x (343 + 402) edges
    assert "1,490 boundary edges" in text
    code, text = run_info("hills")
    assert code == 0 and "128 rows x 128 columns, cells 3 x 3 m" in text
    assert "x             -190.5 … 190.5  (381 m)" in text


def test_nan_vertices_in_a_file_are_reported_with_exit_1(tmp_path) -> None:
    path = tmp_path / "nan.ply"
    v = np.array([[0, 0, 0], [1, 0, np.nan], [0, 1, 0], [1, 1, 0]])
    trimesh.Trimesh(v, [[0, 1, 2], [0, 2, 3]], process=False).export(path)
    code, text = run_info(path)
    assert code == 1
    assert "1 NaN or infinite vertices (cannot be used)" in text
    assert "vertices      4" in text


def test_heightmap_files(tmp_path) -> None:
    good = tmp_path / "z.npy"
    np.save(good, np.arange(12.0).reshape(3, 4))
    code, text = run_info(good, cell_size=[2.0])
    assert code == 0 and "3 rows x 4 columns, cells 2 x 2 m" in text
    code, text = run_info(good, cell_size=[2.0, 5.0], z_scale=10.0)
    assert "cells 2 x 5 m" in text and "z             0 … 110  (110 m)" in text
    nan = tmp_path / "nan.npy"
    np.save(nan, np.array([[0.0, np.nan], [np.nan, 1.0]]))
    code, text = run_info(nan)
    assert code == 1 and "2 NaN or infinite heights (cannot be used)" in text
    flat = tmp_path / "flat.npy"
    np.save(flat, np.zeros(4))
    code, text = run_info(flat)
    assert code == 1 and "heightmap must be 2-D and at least 2x2, got shape (4,)" in text


def test_degenerate_triangles_are_listed_without_a_python_warning(tmp_path) -> None:
    path = tmp_path / "deg.ply"
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [2, 0, 0]], dtype=float)
    trimesh.Trimesh(v, [[0, 1, 2], [0, 1, 3]], process=False).export(path)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        code, text = run_info(path)
    assert code == 0
    assert "1 degenerate triangles (zero area, skipped by ground queries)" in text


def test_unreadable_input_is_a_surface_error(tmp_path) -> None:
    with pytest.raises(SurfaceError, match=r"not a built-in terrain .* and no such file"):
        run_info("mountains")
    with pytest.raises(SurfaceError, match=r"missing\.obj: no such file"):
        run_info(tmp_path / "missing.obj")
    (tmp_path / "x.dat").write_text("1")
    with pytest.raises(SurfaceError, match=r"unknown file format '\.dat'"):
        run_info(tmp_path / "x.dat")


def test_cli_prints_the_report_and_one_line_errors(capsys, ralph_ground_path, tmp_path) -> None:
    from surfwalk.cli import main

    assert main(["info", str(ralph_ground_path)]) == 0
    assert "triangles     2,040" in capsys.readouterr().out
    assert main(["info", str(tmp_path / "missing.ply")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("surfwalk info: error: ") and err.count("\n") == 1
    assert "missing.ply: no such file" in err


def test_walkable_faces_are_reported(capsys, ralph_all_path) -> None:
    from surfwalk.cli import main

    assert main(["info", str(ralph_all_path), "--walkable", "0:2040"]) == 0
    out = capsys.readouterr().out
    assert "walkable      2,040 of 33,684 triangles (31,644 obstacles)" in out
    assert "start         (-107.575, 26.6066)" in out
    assert main(["info", str(ralph_all_path), "--walkable", "terrain"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and ".ply files have no named nodes" in err
