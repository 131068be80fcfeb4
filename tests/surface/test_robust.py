"""No NaN from extreme coordinates (issue 9 item 9); one usability rule for info, drive and view
(item 10); clear messages for bad ground arguments (item 11)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from surfwalk.cli import main
from surfwalk.errors import SurfaceError, UsageError
from surfwalk.surface import GROUND_METHODS, Surface, resolve_terrain

TRIANGLE = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.3], [0.0, 1.0, 0.2]])
# its unit normal: (-0.3, -0.2, 1) / |.|
NORMAL = np.array([-0.3, -0.2, 1.0]) / np.linalg.norm([-0.3, -0.2, 1.0])


@pytest.mark.parametrize("scale", [1e-150, 1e-100, 1e90, 1e100])
def test_extreme_scales_give_unit_normals(scale) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        s = Surface.from_arrays(TRIANGLE * scale, [[0, 1, 2]])
    for method in ("grid", "reference"):
        hit = s.ground(0.2 * scale, 0.2 * scale, method=method)
        assert hit is not None, method
        np.testing.assert_allclose(hit.normal, NORMAL, rtol=1e-12)
        _, n, _ = s.ground_batch([[0.2 * scale, 0.2 * scale]], method=method)
        np.testing.assert_allclose(n[0], NORMAL, rtol=1e-12)
    np.testing.assert_allclose(s.face_normals[0], NORMAL, rtol=1e-12)
    np.testing.assert_allclose(s.vertex_normals, np.tile(NORMAL, (3, 1)), rtol=1e-12)


@pytest.mark.parametrize(("z", "cell"), [(1e99, 1e99), (1e-99, 1e-100), (1e99, 1e-100)])
def test_extreme_heightfields_give_unit_normals(z, cell) -> None:
    s = Surface.from_heightmap(np.array([[0.0, z], [3 * z, -z]]), cell_size=cell)
    for method in GROUND_METHODS:
        hit = s.ground(0.5 * cell, 0.2 * cell, method=method)
        assert hit is not None and np.isfinite(hit.normal).all(), method
        assert abs(np.linalg.norm(hit.normal) - 1.0) < 1e-12 and hit.normal[2] > 0
    python = s._index("heightfield").query_python(0.5 * cell, 0.2 * cell)
    assert python[1:4] == tuple(s.ground(0.5 * cell, 0.2 * cell).normal)


def test_coordinates_whose_products_overflow_are_refused() -> None:
    with pytest.raises(
        SurfaceError, match=r"^big: vertex 1 has x = 1e\+308 m, beyond the ±1e\+100 m"
    ):
        Surface.from_arrays([[0, 0, 0], [1e308, 0, 0], [0, 1, 0]], [[0, 1, 2]], name="big")
    with pytest.raises(SurfaceError, match="beyond the ±1e"):
        Surface.from_heightmap([[0.0, 1e101], [0.0, 0.0]])
    with pytest.raises(SurfaceError, match="cell_size must be at least 1e-100 m"):
        Surface.from_heightmap([[0.0, 1.0], [0.0, 0.0]], cell_size=1e-200)


@pytest.mark.parametrize(
    ("text", "problem"),
    [
        ("v 0 0 0\nv 1 0 0\nv 0 0 1\nf 1 2 3\n", "are all vertical or degenerate"),  # a wall
        ("v 0 0 0\nf 1 1 1\n", "are all vertical or degenerate"),  # one vertex
        ("v 0 0 0\nv 1 1 0\nv 2 2 0\nf 1 2 3\n", "are all vertical or degenerate"),  # collinear
    ],
)
def test_info_drive_and_view_apply_one_rule(tmp_path, capsys, text, problem) -> None:
    path = tmp_path / "bad.obj"
    path.write_text(text)
    assert main(["info", str(path)]) == 1
    out = capsys.readouterr().out
    assert f"no ground: its 1 triangle(s) {problem}" in out and "start" not in out
    code = main(["drive", "--terrain", str(path), "--script", "wait 0.1s", "--no-plot", "--quiet",
                 "--out", str(tmp_path / "out")])  # fmt: skip
    assert code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"{path}: no ground: its 1 triangle(s) {problem}" in err
    with pytest.raises(SurfaceError, match=rf"^{path}: no ground"):
        resolve_terrain(str(path))  # what view loads its terrain with


def test_a_mask_with_no_ground_is_unusable(tmp_path, capsys) -> None:
    path = tmp_path / "two.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\n")
    assert Surface.load(path).ground_problem() is None
    nothing = Surface.from_arrays(np.eye(3), [[0, 1, 2]], walkable=np.array([False]))
    assert nothing.ground_problem() == "no ground: none of the 1 triangles is walkable"
    problem = Surface.load(path, walkable="1:2").ground_problem()
    assert (
        problem
        == "no ground: its 1 walkable triangle(s) are all vertical or degenerate (no area seen from above)"
    )
    assert main(["info", str(path), "--walkable", "1:2"]) == 1
    assert main(["info", str(path), "--walkable", "0:1"]) == 0
    capsys.readouterr()


def test_ground_arguments_that_are_not_numbers() -> None:
    s = Surface.from_arrays(TRIANGLE, [[0, 1, 2]])
    for args in (("a", 0), (0, None), (0, 0, "top")):
        with pytest.raises(UsageError, match=r"^ground: x, y and z_ref must be numbers, got x="):
            s.ground(*args)
