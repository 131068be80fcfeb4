"""examples/panda3d_walker.py: Panda3D draws Roaming Ralph's terrain offscreen (EGL) while a
surfwalk Walker moves its model; in every frame the model's feet, read back from Panda3D's scene
graph, are on the ground. Panda3D's own downward ray misses hundreds of the edge midpoints."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
from PIL import Image

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "panda3d_walker.py"


def _run(*args: str) -> dict:
    run = subprocess.run(
        [sys.executable, str(EXAMPLE), *args],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
        env={**os.environ, "PYTHONPATH": str(ROOT / "src")},
    )
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    return json.loads(run.stdout.strip().splitlines()[-1])


def test_offscreen_walk_moves_the_model_on_the_ground(tmp_path: Path) -> None:
    shot = tmp_path / "ralph.png"
    out = _run("--offscreen", "--frames", "180", "--screenshot", str(shot))
    assert out["pipe"] == "eglGraphicsPipe"
    assert out["frames"] == 180
    assert out["moved_m"] > 5.0  # 3 s of keys at 4 m/s, part of it turning
    assert out["max_feet_error_m"] < 1e-4  # checked in every frame by the example itself
    assert out["status"] == "ok"
    rgb = np.asarray(Image.open(shot).convert("RGB"), dtype=np.float64)
    assert rgb.shape == (540, 960, 3)
    sky = np.array([0.62, 0.76, 0.90]) * 255
    not_sky = np.abs(rgb - sky).sum(axis=2) > 30
    assert not_sky.mean() > 0.5  # terrain and model, not an empty sky
    assert rgb.std(axis=(0, 1)).max() > 10  # shaded, not one flat colour


def test_panda3d_ray_misses_edge_midpoints_surfwalk_none() -> None:
    out = _run("--measure-ray-leaks")
    assert out["edge_midpoints"] == 2992  # the interior edges of Ralph's 2,040-triangle ground
    assert out["surfwalk_misses"] == 0
    assert out["panda3d_ray_misses"] > 100
