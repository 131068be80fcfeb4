"""Run the real App on a window that reads 0 x 0 on demand (see test_window.py's minimise test).

    python tests/viewer/minimised_app.py RECORD SHOT_DIR

X11 never reports a 0 x 0 framebuffer (other platforms do when a window is minimised), so this
subclass of the real Window answers 0 x 0 while ``minimised``; everything else is real (glfw, the
GL context, renderer, walker, recorder). It runs in its own process: a GLX window context in the
pytest process next to the renderer tests' EGL contexts is asking for trouble.
"""

from __future__ import annotations

import sys
from pathlib import Path

from surfwalk.motion import Walker
from surfwalk.surface.terrains import resolve_terrain
from surfwalk.viewer import gl
from surfwalk.viewer import input as keys
from surfwalk.viewer.app import App, ViewOptions
from surfwalk.viewer.window import Window

#: Frames shown minimised, then one restored.
MINIMISED_FRAMES = 4


class MinimisableWindow(Window):
    minimised = False

    @property
    def framebuffer_size(self) -> tuple[int, int]:
        return (0, 0) if self.minimised else super().framebuffer_size


def main(record: Path, shots: Path) -> int:
    options = ViewOptions(size=(320, 180), record=record, screenshot_dir=shots)
    surface = resolve_terrain("hills")
    walker = Walker(surface)
    with MinimisableWindow("surfwalk — minimise test", options.size) as window:
        app = App(window, gl.window_context(), surface, walker, options, terrain_name="hills")
        window.minimised = True  # from the very first frame: no size has ever been seen
        walker.press("forward", app.clock.now())
        for _ in range(MINIMISED_FRAMES):  # F12 meanwhile: there is nothing to read back
            app.input.inject(keys.KeyEvent(app.clock.now(), keys.SCREENSHOT, "press", "F12"))
            app.frame()
        walker.release("forward", app.clock.now())
        window.minimised = False
        app.frame()
        assert app.recorder is not None
        app.recorder.close()
    return 0


if __name__ == "__main__":
    raise SystemExit(main(Path(sys.argv[1]), Path(sys.argv[2])))
