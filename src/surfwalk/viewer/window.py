"""The glfw window: an OpenGL 3.3 core context, input callbacks, vsync and sizes.

The window knows nothing of walkers or cameras: it forwards glfw's callbacks to a handler object
(``surfwalk.viewer.input.Input``) and answers questions about sizes. Sizes come in two units:
the *window* size in screen coordinates (what cursor positions are in) and the *framebuffer* size
in pixels (what the viewport, the projection's aspect and screenshots use); they differ on HiDPI
screens. A minimised window has a 0 x 0 framebuffer: ``drawable`` is then False.

Every failure to get a window raises :class:`surfwalk.errors.DisplayError` with one line that
carries glfw's own error text and names ``surfwalk drive`` as the headless alternative.
"""

from __future__ import annotations

import os
import re
from types import TracebackType
from typing import Any, Protocol

import glfw

from surfwalk.errors import DisplayError

#: The OpenGL version the renderer's shaders need (core profile).
GL_VERSION = (3, 3)
#: The first glfw version that lets the platform (X11 / Wayland) be chosen.
PLATFORM_HINT_GLFW = (3, 4, 0)
#: What a user without a display can run instead (named in every DisplayError).
HEADLESS_HINT = "use `surfwalk drive` to run without a window"


class InputHandler(Protocol):
    """What the window forwards glfw's callbacks to (``surfwalk.viewer.input.Input``)."""

    def on_key(self, key: int, scancode: int, action: int, mods: int) -> None: ...
    def on_mouse_button(self, button: int, action: int, mods: int) -> None: ...
    def on_cursor(self, x: float, y: float) -> None: ...
    def on_scroll(self, dx: float, dy: float) -> None: ...


class Window:
    """A resizable glfw window with a current OpenGL >= 3.3 core context.

    ``size`` is the requested window size in screen coordinates (scaled to the monitor's content
    scale on HiDPI screens). Use as a context manager, or call ``close()``.
    """

    def __init__(self, title: str, size: tuple[int, int], *, vsync: bool = True) -> None:
        self._errors: list[str] = []
        # Our callback replaces pyGLFW's default one (which would print Python warnings): glfw's
        # messages are collected and end up in the one-line DisplayError.
        glfw.set_error_callback(self._on_error)
        if os.environ.get("DISPLAY") and glfw.get_version() >= PLATFORM_HINT_GLFW:
            # On a Wayland desktop with XWayland, take X11: moderngl finds a GLX context there.
            glfw.init_hint(glfw.PLATFORM, glfw.PLATFORM_X11)
        if not glfw.init():
            raise DisplayError(self._message("no display: cannot initialise glfw"))
        glfw.default_window_hints()
        glfw.window_hint(glfw.CONTEXT_VERSION_MAJOR, GL_VERSION[0])
        glfw.window_hint(glfw.CONTEXT_VERSION_MINOR, GL_VERSION[1])
        glfw.window_hint(glfw.OPENGL_PROFILE, glfw.OPENGL_CORE_PROFILE)
        glfw.window_hint(glfw.OPENGL_FORWARD_COMPAT, True)
        glfw.window_hint(glfw.RESIZABLE, True)
        glfw.window_hint(glfw.SCALE_TO_MONITOR, True)
        width, height = size
        handle = glfw.create_window(width, height, title, None, None)
        if not handle:
            glfw.terminate()
            gl = ".".join(map(str, GL_VERSION))
            raise DisplayError(self._message(f"cannot open a window with OpenGL {gl} core"))
        self.handle: Any = handle
        self.title = title
        glfw.make_context_current(handle)
        self._vsync = bool(vsync)
        glfw.swap_interval(1 if self._vsync else 0)
        self._handler: InputHandler | None = None

    # -- errors -----------------------------------------------------------------------------------

    def _on_error(self, code: int, description: bytes | str) -> None:
        text = (
            description.decode(errors="replace") if isinstance(description, bytes) else description
        )
        self._errors.append(re.sub(r"\s+", " ", text).strip())

    def _message(self, what: str) -> str:
        detail = f" (glfw: {'; '.join(self._errors)})" if self._errors else ""
        return f"{what}{detail}; {HEADLESS_HINT}"

    @property
    def errors(self) -> list[str]:
        """glfw error messages reported so far, one line each."""
        return list(self._errors)

    # -- input ------------------------------------------------------------------------------------

    def set_handler(self, handler: InputHandler) -> None:
        """Forward key, mouse button, cursor and scroll callbacks to ``handler``."""
        self._handler = handler
        h = self.handle
        glfw.set_key_callback(h, lambda _w, k, sc, a, m: handler.on_key(k, sc, a, m))
        glfw.set_mouse_button_callback(h, lambda _w, b, a, m: handler.on_mouse_button(b, a, m))
        glfw.set_cursor_pos_callback(h, lambda _w, x, y: handler.on_cursor(x, y))
        glfw.set_scroll_callback(h, lambda _w, dx, dy: handler.on_scroll(dx, dy))

    def poll(self) -> None:
        """Process pending window-system events (the handler's callbacks run in here)."""
        glfw.poll_events()

    # -- state ------------------------------------------------------------------------------------

    @property
    def should_close(self) -> bool:
        """True once the user closed the window or ``request_close()`` was called."""
        return bool(glfw.window_should_close(self.handle))

    def request_close(self) -> None:
        """Ask the main loop to end (Esc)."""
        glfw.set_window_should_close(self.handle, True)

    @property
    def vsync(self) -> bool:
        """Whether buffer swaps wait for the display's refresh (glfw swap interval 1, else 0)."""
        return self._vsync

    @vsync.setter
    def vsync(self, on: bool) -> None:
        self._vsync = bool(on)
        glfw.swap_interval(1 if self._vsync else 0)

    @property
    def framebuffer_size(self) -> tuple[int, int]:
        """(width, height) of the drawable area in pixels (HiDPI-aware; 0 x 0 when minimised)."""
        w, h = glfw.get_framebuffer_size(self.handle)
        return int(w), int(h)

    @property
    def window_size(self) -> tuple[int, int]:
        """(width, height) in screen coordinates, the unit of cursor positions."""
        w, h = glfw.get_window_size(self.handle)
        return int(w), int(h)

    @property
    def pixel_ratio(self) -> float:
        """Framebuffer pixels per screen coordinate (1.0 on ordinary screens, 2.0 on Retina)."""
        fw, _ = self.framebuffer_size
        ww, _ = self.window_size
        return fw / ww if ww > 0 and fw > 0 else 1.0

    @property
    def content_scale(self) -> float:
        """The monitor's content scale (the HUD scales its font by it)."""
        sx, sy = glfw.get_window_content_scale(self.handle)
        return max(1.0, float(max(sx, sy)))

    @property
    def drawable(self) -> bool:
        """False while the framebuffer is 0 x 0 (minimised): skip drawing, keep the loop running."""
        w, h = self.framebuffer_size
        return w > 0 and h > 0

    @property
    def focused(self) -> bool:
        """Whether the window has keyboard focus."""
        return bool(glfw.get_window_attrib(self.handle, glfw.FOCUSED))

    def swap(self) -> None:
        """Show the frame just drawn (waits for the refresh when vsync is on and honoured)."""
        glfw.swap_buffers(self.handle)

    def close(self) -> None:
        """Destroy the window and end glfw (safe to call twice)."""
        if self.handle is not None:
            glfw.destroy_window(self.handle)
            self.handle = None
            glfw.terminate()

    def __enter__(self) -> Window:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()
