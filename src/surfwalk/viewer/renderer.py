"""The scene renderer: terrain, walker sphere with heading mark, target ghost, trail, crowd.

Interface (C2 codes against this):

    ctx = gl.offscreen_context()          # or gl.window_context() inside a glfw window
    r = Renderer(ctx, surface, lod=True, offscreen=False)   # offscreen=True: own framebuffer
    r.resize(width, height)               # 0 x 0 (minimised) is allowed: draw() then does nothing
    proj = r.projection(width, height)    # perspective with near/far suited to the terrain
    r.draw(view, proj, model=w.model_matrix, target=w.target_matrix, trail=xyz, sphere_radius=1.0)
    rgb = r.read_pixels()                 # (H, W, 3) uint8, top row first
    r.lod = False                         # settable at any time
    r.stats.triangles                     # terrain triangles drawn in the last frame

All matrices are float64 (4, 4) column-vector matrices (camera_from_world for ``view``,
world_from_body for ``model`` / ``target``); they reach the GPU only through ``gl.matrix_bytes``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    import moderngl

    from surfwalk.surface import Surface

#: Background colour (linear RGB 0..1): a pale sky blue, also the colour fog fades to.
SKY_RGB = (0.62, 0.76, 0.90)


@dataclass
class FrameStats:
    """What the last ``draw`` drew (for the HUD and the benchmark)."""

    triangles: int = 0  #: terrain triangles submitted
    chunks: int = 0  #: terrain chunks drawn (after frustum culling)
    chunks_total: int = 0  #: terrain chunks in the mesh


class Renderer:
    """Draws a Surface and the walker(s) into the context's screen or into its own framebuffer.

    ``offscreen=False`` draws into ``ctx.screen`` (the glfw window's default framebuffer);
    ``offscreen=True`` draws into a framebuffer the renderer owns (sized by ``resize``), as for
    EGL standalone contexts, frames and benchmarks.
    """

    def __init__(
        self,
        ctx: moderngl.Context,
        surface: Surface,
        *,
        lod: bool = True,
        offscreen: bool = False,
        size: tuple[int, int] = (1280, 720),
    ) -> None:
        raise NotImplementedError

    @property
    def size(self) -> tuple[int, int]:
        """(width, height) of the viewport in pixels."""
        raise NotImplementedError

    def resize(self, width: int, height: int) -> None:
        """Set the viewport (and the offscreen framebuffer) size; 0 x 0 is allowed."""
        raise NotImplementedError

    def projection(self, width: int | None = None, height: int | None = None) -> NDArray[np.float64]:
        """A perspective projection for this terrain (near/far from its size), aspect width/height."""
        raise NotImplementedError

    def draw(
        self,
        view: NDArray[np.float64],
        proj: NDArray[np.float64],
        *,
        model: NDArray[np.float64],
        target: NDArray[np.float64] | None = None,
        trail: NDArray[np.float64] | None = None,
        sphere_radius: float = 1.0,
        crowd_positions: NDArray[np.float64] | None = None,
        crowd_orientations: NDArray[np.float64] | None = None,
        crowd_radius: float | None = None,
        eye: NDArray[np.float64] | None = None,
    ) -> None:
        """Clear to sky and draw one frame.

        view: (4, 4) camera_from_world; proj: (4, 4) clip_from_camera; model / target: (4, 4)
        world_from_body of the walker and of its target pose (the ghost; None: no ghost);
        trail: (N, 3) past positions (a line strip; None or N < 2: none); sphere_radius (m): the
        sphere's centre is ``model``'s origin; crowd_positions (N, 3) / crowd_orientations (N, 4)
        (w, x, y, z): instanced small spheres of ``crowd_radius`` (default: sphere_radius); eye (3,):
        camera position in world (default: from ``view``), for LOD and fog.
        """
        raise NotImplementedError

    def read_pixels(self) -> NDArray[np.uint8]:
        """The framebuffer drawn into, as (H, W, 3) uint8 RGB, top row first."""
        raise NotImplementedError

    def release(self) -> None:
        """Free the GPU objects (the context stays)."""
        raise NotImplementedError
