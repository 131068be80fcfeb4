"""Keys and mouse → commands: the key bindings table, and the queue the main loop drains.

Keys only produce commands (as in Panda3D's Roaming Ralph, keys set an action map and the logic
reads it); the main loop decides what a command does. Each key event is stamped with the app's one
clock at the moment glfw delivers it. The held commands (``forward``, ``back``, ``left``, ``right``)
come as a press and a release; the walker turns a held key into events at its own event rate, so
the operating system's key repeat (``GLFW_REPEAT``) is ignored. Every other command fires once, on
the press.

Keys are glfw key tokens, which name positions on a US keyboard (W/A/S/D stay where they are on
other layouts). The mouse drives the orbit camera only (dragging in the follow camera does
nothing; press 2 first): left-drag orbits, right-drag pans, the wheel zooms.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Literal

import glfw

#: Held commands, named like the walker's actions (surfwalk.motion.walker.ACTIONS).
FORWARD, BACK, LEFT, RIGHT = "forward", "back", "left", "right"
HELD_COMMANDS: tuple[str, ...] = (FORWARD, BACK, LEFT, RIGHT)
#: One-shot commands.
TOGGLE_INTERPOLATION = "toggle_interpolation"
CYCLE_MODE = "cycle_mode"
TOGGLE_CAMERA = "toggle_camera"
TOGGLE_VSYNC = "toggle_vsync"
TOGGLE_HELP = "toggle_help"
SCREENSHOT = "screenshot"
RESET = "reset"
QUIT = "quit"
#: The lab's commands (surfwalk.viewer.lab_view).
TOGGLE_COMPARE = "toggle_compare"
TOGGLE_PLOTS = "toggle_plots"
SIM_SLOWER = "sim_slower"
SIM_FASTER = "sim_faster"

EventKind = Literal["press", "release"]


@dataclass(frozen=True)
class Binding:
    """One row of the key table: glfw keys, how the help names them, the command, what it does."""

    keys: tuple[int, ...]
    label: str
    command: str
    help: str


#: The key bindings (the help overlay lists them in this order).
BINDINGS: tuple[Binding, ...] = (
    Binding((glfw.KEY_W,), "W", FORWARD, "forward (hold)"),
    Binding((glfw.KEY_S,), "S", BACK, "back (hold)"),
    Binding((glfw.KEY_A,), "A", LEFT, "turn left (hold)"),
    Binding((glfw.KEY_D,), "D", RIGHT, "turn right (hold)"),
    Binding((glfw.KEY_1,), "1", TOGGLE_INTERPOLATION, "interpolation on / off"),
    Binding((glfw.KEY_M,), "M", CYCLE_MODE, "next interpolation mode"),
    Binding((glfw.KEY_2,), "2", TOGGLE_CAMERA, "follow / orbit camera"),
    Binding((glfw.KEY_V,), "V", TOGGLE_VSYNC, "vsync on / off"),
    Binding((glfw.KEY_C,), "C", TOGGLE_COMPARE, "compare: one walker per mode, same keys"),
    Binding((glfw.KEY_P,), "P", TOGGLE_PLOTS, "live plots: v, speed, lag, height, frame time"),
    Binding((glfw.KEY_LEFT_BRACKET,), "[", SIM_SLOWER, "simulated frame rate down"),
    Binding((glfw.KEY_RIGHT_BRACKET,), "]", SIM_FASTER, "simulated frame rate up"),
    Binding((glfw.KEY_H, glfw.KEY_F1), "H, F1", TOGGLE_HELP, "this help"),
    Binding((glfw.KEY_F12,), "F12", SCREENSHOT, "save a screenshot (PNG)"),
    Binding((glfw.KEY_R,), "R", RESET, "reset to the start"),
    Binding((glfw.KEY_ESCAPE,), "Esc", QUIT, "quit"),
)

#: The mouse rows of the help overlay (the orbit camera's controls).
MOUSE_HELP: tuple[tuple[str, str], ...] = (
    ("left-drag", "orbit (orbit camera)"),
    ("right-drag", "pan (orbit camera)"),
    ("wheel", "zoom (orbit camera)"),
)

_KEY_COMMANDS: dict[int, str] = {k: b.command for b in BINDINGS for k in b.keys}
_KEY_LABELS: dict[int, str] = {
    k: b.label.split(", ")[i] for b in BINDINGS for i, k in enumerate(b.keys)
}


@dataclass(frozen=True)
class KeyEvent:
    """A command at time ``t`` (s, the app's clock): ``kind`` is "press" or "release"."""

    t: float
    command: str
    kind: EventKind
    key: str


@dataclass
class FrameInput:
    """Everything that came in since the last ``Input.drain()``.

    ``orbit_px`` / ``pan_px``: cursor motion (dx, dy) in screen coordinates while the left / right
    button was held; ``scroll``: wheel steps (positive = away from the user).
    """

    events: list[KeyEvent] = field(default_factory=list)
    orbit_px: tuple[float, float] = (0.0, 0.0)
    pan_px: tuple[float, float] = (0.0, 0.0)
    scroll: float = 0.0


class Input:
    """Receives the window's callbacks and queues commands, stamped with ``now()`` (seconds)."""

    def __init__(self, now: Callable[[], float]) -> None:
        self._now = now
        self._frame = FrameInput()
        self._buttons: set[int] = set()
        self._cursor: tuple[float, float] | None = None

    # -- callbacks (glfw.set_*_callback, through viewer.window.Window) ------------------------------

    def on_key(self, key: int, scancode: int, action: int, mods: int) -> None:
        """A key went down or up; OS repeats and unbound keys are ignored."""
        command = _KEY_COMMANDS.get(key)
        if command is None or action == glfw.REPEAT:
            return
        kind: EventKind = "press" if action == glfw.PRESS else "release"
        if kind == "release" and command not in HELD_COMMANDS:
            return
        self._frame.events.append(KeyEvent(self._now(), command, kind, _KEY_LABELS[key]))

    def on_mouse_button(self, button: int, action: int, mods: int) -> None:
        """A mouse button went down or up."""
        if action == glfw.PRESS:
            self._buttons.add(button)
        else:
            self._buttons.discard(button)

    def on_cursor(self, x: float, y: float) -> None:
        """The cursor moved to (x, y) screen coordinates; drags accumulate."""
        if self._cursor is not None:
            dx, dy = x - self._cursor[0], y - self._cursor[1]
            if glfw.MOUSE_BUTTON_LEFT in self._buttons:
                ox, oy = self._frame.orbit_px
                self._frame.orbit_px = (ox + dx, oy + dy)
            elif glfw.MOUSE_BUTTON_RIGHT in self._buttons:
                px, py = self._frame.pan_px
                self._frame.pan_px = (px + dx, py + dy)
        self._cursor = (x, y)

    def on_scroll(self, dx: float, dy: float) -> None:
        """The wheel turned by dy steps."""
        self._frame.scroll += dy

    # -- the main loop's side ----------------------------------------------------------------------

    def drain(self) -> FrameInput:
        """What came in since the last call (and start collecting anew)."""
        out, self._frame = self._frame, FrameInput()
        return out

    def inject(self, event: KeyEvent) -> None:
        """Queue an event as if a key had sent it (key scripts)."""
        self._frame.events.append(event)


def help_lines() -> list[tuple[str, str]]:
    """The help overlay's rows: (keys, what they do), keys first, then the mouse."""
    return [(b.label, b.help) for b in BINDINGS] + list(MOUSE_HELP)
