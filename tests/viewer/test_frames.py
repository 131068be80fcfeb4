"""`write_frames`: a drive rendered offscreen (EGL) to PNG frames and an animated GIF."""

from __future__ import annotations

import math
from pathlib import Path
from types import SimpleNamespace

import moderngl
import numpy as np
import pytest
from PIL import Image

from surfwalk.errors import OutputError
from surfwalk.headless import run_drive
from surfwalk.motion.script import parse_script
from surfwalk.pose import quat_from_yaw
from surfwalk.surface import terrain
from surfwalk.viewer.frames import GIF_NAME, write_frames


def test_frames_and_gif_of_a_moving_walker(tmp_path: Path, gl_ctx: moderngl.Context) -> None:
    surface = terrain("hills")
    n = 5
    t = np.arange(n) * 0.1  # 10 frames per second -> 100 ms per GIF frame
    xs = np.linspace(0.0, 4.0, n)
    pos = np.array([[x, 2.0, surface.ground(x, 2.0).z + 1.0] for x in xs])
    q = np.array([quat_from_yaw(0.2 * k) for k in range(n)])
    traj = SimpleNamespace(t=t, position=pos, orientation=q, target_position=pos, height=1.0)
    calls: list[tuple[int, int]] = []
    paths = write_frames(
        surface, traj, tmp_path, size=(96, 64), progress=lambda i, m: calls.append((i, m))
    )
    pngs, gif = paths[:-1], paths[-1]
    assert [p.name for p in pngs] == [f"frame_{i:05d}.png" for i in range(n)]
    assert gif == tmp_path / GIF_NAME
    for p in pngs:
        with Image.open(p) as im:
            assert im.size == (96, 64)
    with Image.open(gif) as im:
        assert im.n_frames == n
        assert im.info["duration"] == 100
    assert calls == [(i + 1, n) for i in range(n)]


def test_every_second_row_of_a_real_drive(tmp_path: Path, gl_ctx: moderngl.Context) -> None:
    surface = terrain("hills")
    traj = run_drive(surface, parse_script("w 0.5s, a 0.3s"), fps=20.0, duration=1.0)
    rows = len(traj.t)
    paths = write_frames(surface, traj, tmp_path, size=(64, 36), every=2)
    expect = math.ceil(rows / 2)
    assert [p.name for p in paths[:-1]] == [f"frame_{i:05d}.png" for i in range(0, rows, 2)]
    assert len(paths) - 1 == expect
    with Image.open(paths[-1]) as im:
        # Identical consecutive frames (the walker at rest) are merged by the GIF writer, so at
        # most one GIF frame per PNG, and the whole GIF lasts as long as the drive.
        assert 1 <= im.n_frames <= expect
        total = 0
        for k in range(im.n_frames):
            im.seek(k)
            total += im.info["duration"]
    assert abs(total - 1000.0 * 2 * (1.0 / 20.0) * expect) <= 10 * im.n_frames


def test_a_link_at_a_frame_name_is_refused_and_its_target_untouched(
    tmp_path: Path, gl_ctx: moderngl.Context
) -> None:
    surface = terrain("hills")
    pos = np.array([[0.0, 0.0, surface.ground(0.0, 0.0).z + 1.0]])
    traj = SimpleNamespace(
        t=np.zeros(1),
        position=pos,
        orientation=np.array([[1.0, 0, 0, 0]]),
        target_position=pos,
        height=1.0,
    )
    outside = tmp_path / "outside.png"
    outside.write_bytes(b"precious")
    frames = tmp_path / "frames"
    frames.mkdir()
    (frames / "frame_00000.png").symlink_to(outside)
    with pytest.raises(OutputError, match=r"--frames .*frame_00000\.png: is a symbolic link"):
        write_frames(surface, traj, frames, size=(32, 18))
    assert outside.read_bytes() == b"precious"
