"""drive.glb: valid for the Khronos validator, and its animation is the drive, read back with pygltflib.

The read-back below uses only pygltflib and numpy (no surfwalk code), and checks the axes along an
independent path: the glTF node's rotation, as a matrix from its own (x, y, z, w) formula, turns
the node's local +x into the walker's forward axis (its model matrix's first column) in Y-up axes.
"""

from __future__ import annotations

import json
import math
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pygltflib
import pytest

from surfwalk.errors import UsageError
from surfwalk.export.gltf import crowd_sample, write_drive_glb
from surfwalk.motion.walker import Walker
from surfwalk.pose import quat_from_yaw
from surfwalk.surface.surface import Surface

ROOT = Path(__file__).resolve().parents[1]
VALIDATOR = ROOT / "tools" / "gltf-validator"
FPS = 30.0
FRAMES = 61
#: float32 keeps 24 bits: positions within hills' few hundred metres round by < 3e-5 m.
POSITION_TOL_M = 1e-4
QUAT_TOL = 1e-6


def _accessor(gltf: pygltflib.GLTF2, index: int) -> np.ndarray:
    acc = gltf.accessors[index]
    view = gltf.bufferViews[acc.bufferView]
    dtype = {5126: np.float32, 5125: np.uint32}[acc.componentType]
    size = {"SCALAR": 1, "VEC3": 3, "VEC4": 4}[acc.type]
    start = (view.byteOffset or 0) + (acc.byteOffset or 0)
    blob = gltf.binary_blob()
    data = np.frombuffer(blob, dtype=dtype, count=acc.count * size, offset=start)
    return data.reshape(acc.count, size) if size > 1 else data


def _channels(gltf: pygltflib.GLTF2, node_name: str) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    node = next(i for i, n in enumerate(gltf.nodes) if n.name == node_name)
    out = {}
    for ch in gltf.animations[0].channels:
        if ch.target.node == node:
            s = gltf.animations[0].samplers[ch.sampler]
            assert s.interpolation == "LINEAR"
            out[ch.target.path] = (_accessor(gltf, s.input), _accessor(gltf, s.output))
    return out


def _rotation_matrix_xyzw(q: np.ndarray) -> np.ndarray:
    x, y, z, w = (float(v) for v in q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


@pytest.fixture(scope="module")
def ramp() -> Surface:
    """A 60 m x 60 m plane tilted along x (z = 0.2 x), 2 m cells: the walker climbs as it goes."""
    x = np.arange(31) * 2.0 - 30.0
    z = np.tile(0.2 * x, (31, 1))
    return Surface.from_heightmap(z, cell_size=2.0, origin=(-30.0, -30.0), name="ramp")


@pytest.fixture(scope="module")
def drive(ramp: Surface) -> dict[str, np.ndarray]:
    """A walker going forward and turning left, sampled at 30 fps: pose and target per frame."""
    w = Walker(ramp, start=(0.0, 0.0, 0.3), height=1.0, step=0.5, turn=math.radians(10))
    w.press("forward", 0.0)
    w.press("left", 0.5)
    w.release("left", 1.2)
    rows: dict[str, list[np.ndarray]] = {k: [] for k in ("p", "q", "tp", "tq", "fwd")}
    for i in range(FRAMES):
        w.update(i / FPS)
        rows["p"].append(w.position.copy())
        rows["q"].append(w.orientation.copy())
        rows["tp"].append(w.target_position.copy())
        rows["tq"].append(w.target_orientation.copy())
        rows["fwd"].append(w.model_matrix[:3, 0].copy())
    out = {k: np.array(v) for k, v in rows.items()}
    out["t"] = np.arange(FRAMES) / FPS
    return out


@pytest.fixture(scope="module")
def glb(tmp_path_factory: pytest.TempPathFactory, ramp: Surface, drive: dict) -> Path:
    path = tmp_path_factory.mktemp("gltf") / "drive.glb"
    rng = np.random.default_rng(1)
    n = 7
    ct = drive["t"][::3]
    cpos = drive["p"][::3, None, :] + np.array([0.0, 3.0, 0.0]) * np.arange(n)[None, :, None]
    yaw = rng.uniform(-math.pi, math.pi, n)
    cq = np.broadcast_to(np.array([quat_from_yaw(a) for a in yaw]), (len(ct), n, 4))
    summary = write_drive_glb(
        path,
        drive["t"],
        drive["p"],
        drive["q"],
        ramp,
        radius=1.0,
        target_position=drive["tp"],
        target_orientation=drive["tq"],
        crowd_t=ct,
        crowd_position=cpos,
        crowd_orientation=cq,
        crowd_cap=3,
    )
    assert summary.crowd_total == 7 and summary.crowd_written == 3
    assert summary.nodes == 1 + 1 + 1 + 3
    return path


def test_khronos_validator_reports_no_errors(glb: Path) -> None:
    node = shutil.which("node")
    assert node, "node is needed for the glTF validator (Debian: nodejs)"
    assert (VALIDATOR / "node_modules" / "gltf-validator").is_dir(), (
        "gltf-validator is not installed: ./scripts/test.sh installs it "
        "(npm install --prefix tools/gltf-validator)"
    )
    run = subprocess.run(
        [node, str(VALIDATOR / "validate.js"), str(glb)],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    report = json.loads(run.stdout)
    assert report["issues"]["numErrors"] == 0, report["issues"]["messages"]
    assert report["issues"]["numWarnings"] == 0, report["issues"]["messages"]
    assert run.returncode == 0
    assert report["info"]["animationCount"] == 1


def test_animation_samples_are_the_drive_in_y_up(glb: Path, drive: dict) -> None:
    gltf = pygltflib.GLTF2().load(str(glb))
    for name, p_key, q_key in (("walker", "p", "q"), ("target", "tp", "tq")):
        ch = _channels(gltf, name)
        t, trans = ch["translation"]
        t_rot, rot = ch["rotation"]
        np.testing.assert_array_equal(t, t_rot)
        np.testing.assert_allclose(t, drive["t"], rtol=0, atol=1e-6)
        p = drive[p_key]
        # Y-up: glTF (x, y, z) = surfwalk (x, z, -y)
        np.testing.assert_allclose(
            trans, np.column_stack([p[:, 0], p[:, 2], -p[:, 1]]), atol=POSITION_TOL_M
        )
        q = drive[q_key]  # w, x, y, z
        expect = np.column_stack([q[:, 1], q[:, 3], -q[:, 2], q[:, 0]])
        sign = np.sign(np.sum(expect * rot, axis=1))[:, None]
        np.testing.assert_allclose(rot, sign * expect, atol=QUAT_TOL)
    # the walker really climbed and turned, so the comparison above compared something
    assert np.ptp(drive["p"][:, 2]) > 1.0
    assert np.ptp(np.degrees(2 * np.arctan2(drive["q"][:, 3], drive["q"][:, 0]))) > 30.0


def test_node_rotation_turns_local_x_into_the_walker_forward(glb: Path, drive: dict) -> None:
    gltf = pygltflib.GLTF2().load(str(glb))
    _, rot = _channels(gltf, "walker")["rotation"]
    for k in (0, FRAMES // 2, FRAMES - 1):
        f = drive["fwd"][k]
        got = _rotation_matrix_xyzw(rot[k]) @ [1.0, 0.0, 0.0]
        np.testing.assert_allclose(got, [f[0], f[2], -f[1]], atol=1e-6)


def test_terrain_mesh_with_vertex_colours(glb: Path, ramp: Surface) -> None:
    gltf = pygltflib.GLTF2().load(str(glb))
    terrain = gltf.meshes[next(n.mesh for n in gltf.nodes if n.name == "terrain")]
    prim = terrain.primitives[0]
    pos = _accessor(gltf, prim.attributes.POSITION)
    v = ramp.vertices
    np.testing.assert_allclose(pos, np.column_stack([v[:, 0], v[:, 2], -v[:, 1]]), atol=1e-5)
    np.testing.assert_array_equal(_accessor(gltf, prim.indices).reshape(-1, 3), ramp.faces)
    colours = _accessor(gltf, prim.attributes.COLOR_0)
    assert colours.shape == (len(v), 3)
    assert colours.min() >= 0.0 and colours.max() <= 1.0
    # the ramp's low and high ends get different colours
    lo, hi = np.argmin(v[:, 2]), np.argmax(v[:, 2])
    assert np.abs(colours[lo] - colours[hi]).sum() > 0.1


def test_crowd_is_sampled_to_the_cap_and_says_so(glb: Path, drive: dict) -> None:
    gltf = pygltflib.GLTF2().load(str(glb))
    names = [n.name for n in gltf.nodes if n.name.startswith("crowd_")]
    assert names == ["crowd_000000", "crowd_000003", "crowd_000006"]
    assert "3 of 7" in gltf.asset.extras["crowd"]
    t, trans = _channels(gltf, "crowd_000003")["translation"]
    np.testing.assert_allclose(t, drive["t"][::3], atol=1e-6)
    p = drive["p"][::3] + np.array([0.0, 9.0, 0.0])  # walker 3 of the fixture, 3 m apart along y
    np.testing.assert_allclose(trans, np.column_stack([p[:, 0], p[:, 2], -p[:, 1]]), atol=1e-4)


def test_crowd_sample_spreads_evenly() -> None:
    assert crowd_sample(5, 10).tolist() == [0, 1, 2, 3, 4]
    assert crowd_sample(100, 5).tolist() == [0, 25, 50, 74, 99]
    assert crowd_sample(100, 0).tolist() == []


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"position": np.full((FRAMES, 3), np.nan)}, "position: holds NaN"),
        ({"t": np.zeros(FRAMES)}, "t: times must increase"),
        ({"orientation": np.zeros((FRAMES, 4))}, "orientation: not unit"),
        ({"position": np.zeros((3, 3))}, "position: expected shape"),
        ({"radius": -1.0}, "radius: must be a positive"),
    ],
)
def test_bad_input_is_one_clear_error(
    tmp_path: Path, ramp: Surface, drive: dict, change: dict, message: str
) -> None:
    args = {"t": drive["t"], "position": drive["p"], "orientation": drive["q"], "radius": 1.0}
    args.update(change)
    with pytest.raises(UsageError, match=message):
        write_drive_glb(tmp_path / "x.glb", surface=ramp, **args)
    assert not (tmp_path / "x.glb").exists()


def test_cli_drive_gltf_matches_the_csv(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    import csv

    from surfwalk.cli import main

    out = tmp_path / "run"
    script = "w 1s, a 0.5s, w+d 1s"
    assert main(["drive", "--gltf", "--no-plot", "--script", script, "--out", str(out)]) == 0
    assert "drive.glb" in capsys.readouterr().out
    with (out / "trajectory.csv").open(newline="") as f:
        rows = list(csv.DictReader(f))
    col = {
        k: np.array([float(r[k]) for r in rows])
        for k in ("t", "x", "y", "z", "qw", "qx", "qy", "qz")
    }
    gltf = pygltflib.GLTF2().load(str(out / "drive.glb"))
    ch = _channels(gltf, "walker")
    t, trans = ch["translation"]
    _, rot = ch["rotation"]
    assert len(t) == len(rows) > 100
    np.testing.assert_allclose(t, col["t"], rtol=1e-7, atol=1e-6)
    expect_p = np.column_stack([col["x"], col["z"], -col["y"]])
    np.testing.assert_allclose(trans, expect_p, rtol=0, atol=np.abs(expect_p).max() * 2.0**-23)
    expect_q = np.column_stack([col["qx"], col["qz"], -col["qy"], col["qw"]])
    sign = np.sign(np.sum(expect_q * rot, axis=1))[:, None]
    np.testing.assert_allclose(rot, sign * expect_q, atol=QUAT_TOL)
    assert {n.name for n in gltf.nodes} == {"terrain", "walker", "target"}


def test_cli_drive_gltf_says_how_much_of_the_crowd_it_holds(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from surfwalk.cli import main

    out = tmp_path / "run"
    argv = ["drive", "--gltf", "--no-plot", "--script", "w 0.5s", "--out", str(out)]
    assert main([*argv, "--crowd", "12", "--gltf-crowd-cap", "5"]) == 0
    assert "drive.glb holds 5 of the 12 crowd walkers (sampled evenly)" in capsys.readouterr().out
    gltf = pygltflib.GLTF2().load(str(out / "drive.glb"))
    assert sum(n.name.startswith("crowd_") for n in gltf.nodes) == 5
    assert main([*argv, "--gltf-crowd-cap", "-1"]) == 2
    assert "--gltf-crowd-cap: must be an integer >= 0, got -1" in capsys.readouterr().err
    assert main(["drive", "--gltf-crowd-cap", "5", "--out", str(tmp_path / "no")]) == 2
    assert "--gltf-crowd-cap: only with --gltf" in capsys.readouterr().err
    assert main(["drive", "--gltf", "--compare", "--out", str(tmp_path / "no")]) == 2
    assert "--gltf: only for a plain drive" in capsys.readouterr().err
    assert not (tmp_path / "no").exists()
