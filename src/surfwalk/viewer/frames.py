"""Offscreen frames of a drive: PNGs and an animated GIF through the viewer's renderer (EGL).

``write_frames(surface, trajectory, out_dir)`` renders every ``every``-th row of a trajectory
(``surfwalk.headless.Trajectory`` or any object with ``t (N,)``, ``position (N, 3)``,
``orientation (N, 4)`` w,x,y,z, ``target_position (N, 3)`` and optionally
``target_orientation (N, 4)`` and ``height``) from the follow camera, into
``out_dir/frame_00000.png``, ... and ``out_dir/drive.gif``. No display is needed.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray
from PIL import Image

from surfwalk.errors import UsageError
from surfwalk.outputs import atomic_write, check_output
from surfwalk.pose import pose_to_matrix

#: Frame file names (index = trajectory row) and the GIF's name.
FRAME_PATTERN = "frame_{:05d}.png"
GIF_NAME = "drive.gif"
#: The trail behind the walker shows this many seconds of its past path.
TRAIL_SECONDS = 4.0
#: GIF frame durations are whole milliseconds, and players treat very short ones as "slow"
#: (many show frames under 20 ms for 100 ms), so no frame is shorter than this (ms).
GIF_MIN_FRAME_MS = 20
#: Sphere radius (m) when the trajectory does not say its height over ground.
DEFAULT_RADIUS_M = 1.0

ProgressFn = Callable[[int, int], None]


def _rows(trajectory: Any, every: int) -> NDArray[np.int64]:
    n = len(np.asarray(trajectory.t))
    return np.arange(0, n, every, dtype=np.int64)


def write_frames(
    surface: Any,
    trajectory: Any,
    out_dir: str | Path,
    size: tuple[int, int] = (640, 360),
    every: int = 1,
    progress: ProgressFn | None = None,
) -> list[Path]:
    """Render the drive to ``out_dir`` and return the PNG paths followed by the GIF's path.

    size: (width, height) pixels; every: render every n-th trajectory row; progress(i, n) is
    called after each rendered frame. The GIF shows each frame for the time to the next rendered
    row (at least ``GIF_MIN_FRAME_MS``).
    """
    from surfwalk.camera import FollowCamera
    from surfwalk.viewer.gl import offscreen_context
    from surfwalk.viewer.renderer import Renderer

    width, height = int(size[0]), int(size[1])
    if width <= 0 or height <= 0:
        raise UsageError(f"frame size: must be positive, got {width}x{height}")
    if int(every) < 1:
        raise UsageError(f"every: must be a positive whole number, got {every}")
    t = np.asarray(trajectory.t, dtype=np.float64)
    position = np.asarray(trajectory.position, dtype=np.float64)
    orientation = np.asarray(trajectory.orientation, dtype=np.float64)
    target_position = np.asarray(trajectory.target_position, dtype=np.float64)
    target_q = getattr(trajectory, "target_orientation", None)
    target_orientation = orientation if target_q is None else np.asarray(target_q, np.float64)
    radius = float(getattr(trajectory, "height", DEFAULT_RADIUS_M) or DEFAULT_RADIUS_M)
    rows = _rows(trajectory, int(every))
    if len(rows) == 0:
        raise UsageError("trajectory: has no rows to render")

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    gif = check_output(out / GIF_NAME, label="--frames")
    ctx = offscreen_context()
    paths: list[Path] = []
    images: list[Image.Image] = []
    try:
        renderer = Renderer(ctx, surface, offscreen=True, size=(width, height))
        camera = FollowCamera()
        proj = renderer.projection(width, height)
        for k, i in enumerate(rows.tolist()):
            model = pose_to_matrix(position[i], orientation[i])
            target = pose_to_matrix(target_position[i], target_orientation[i])
            first = int(np.searchsorted(t, t[i] - TRAIL_SECONDS, side="left"))
            renderer.draw(
                camera.view_matrix(model),
                proj,
                model=model,
                target=target,
                trail=position[first : i + 1],
                sphere_radius=radius,
            )
            image = Image.fromarray(renderer.read_pixels())
            path = out / FRAME_PATTERN.format(i)
            atomic_write(path, image.save, label="--frames")
            paths.append(path)
            images.append(image)
            if progress is not None:
                progress(k + 1, len(rows))
        renderer.release()
    finally:
        ctx.release()

    # Each frame lasts until the next rendered row; the last one as long as the one before.
    times = t[rows]
    if len(times) > 1:
        gaps = np.diff(times)
        gaps = np.append(gaps, gaps[-1])
    else:
        gaps = np.array([0.0])
    durations = [max(GIF_MIN_FRAME_MS, round(1000.0 * g)) for g in gaps.tolist()]
    atomic_write(
        gif,
        lambda p: images[0].save(
            p, save_all=True, append_images=images[1:], duration=durations, loop=0, optimize=False
        ),
        label="--frames",
    )
    return [*paths, gif]
