"""Helpers for the real-window tests: a virtual X screen (Xvfb), real key presses (xdotool).

What works on Xvfb with no window manager (checked on this machine): glfw gives its new window the
input focus when it maps it, and ``xdotool windowfocus --sync`` sets it again explicitly. Key
presses must then go through XTEST (``xdotool keydown KEY`` *without* ``--window``), which the X
server delivers to the focused window exactly like a real keyboard; ``--window`` on a window
other than the focused one makes xdotool use XSendEvent, whose synthetic events toolkits may
ignore. Mouse drags go the same way (``mousemove`` then ``mousedown``/``mouseup``).

Nothing here skips: if Xvfb or xdotool is missing the helpers raise, and the tests fail.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import shutil
import signal
import subprocess
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from surfwalk.viewer.record import read_records

#: The virtual screen (width x height x depth); bigger than any test window.
SCREEN = "1280x1024x24"
#: How long to wait for Xvfb to report its display number, for a window to appear (s).
START_TIMEOUT_S = 20.0
#: Poll interval while waiting for a file or a condition (s).
POLL_S = 0.02


#: prctl option: the signal the kernel sends this process when its parent dies (linux/prctl.h).
PR_SET_PDEATHSIG = 1


def die_with_parent() -> None:
    """``preexec_fn`` for helper processes: SIGTERM them if the test run is killed.

    Without it a pytest killed by a timeout leaves its Xvfb (and viewer) running forever.
    """
    libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
    libc.prctl(PR_SET_PDEATHSIG, signal.SIGTERM)


def require(tool: str) -> str:
    """The path of ``tool``; raises (so the test fails, not skips) when it is not installed."""
    path = shutil.which(tool)
    if path is None:
        raise RuntimeError(
            f"{tool} is not installed: the window tests need it (scripts/test.sh installs "
            "xvfb and xdotool from Debian's packages)"
        )
    return path


@contextmanager
def xvfb(*extra: str) -> Iterator[str]:
    """Start Xvfb on a free display number (``-displayfd`` lets the server pick); yield ':N'.

    ``extra`` are more server arguments (``"-extension", "GLX"`` makes a display without OpenGL).
    """
    exe = require("Xvfb")
    read_fd, write_fd = os.pipe()
    proc = subprocess.Popen(
        [exe, "-displayfd", str(write_fd), "-screen", "0", SCREEN, "-nolisten", "tcp", *extra],
        pass_fds=(write_fd,),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        preexec_fn=die_with_parent,
    )
    os.close(write_fd)
    try:
        number = b""
        deadline = time.monotonic() + START_TIMEOUT_S
        with os.fdopen(read_fd, "rb") as pipe:
            while not number.endswith(b"\n"):
                if time.monotonic() > deadline or proc.poll() is not None:
                    raise RuntimeError("Xvfb did not start")
                chunk = pipe.read(1)
                if not chunk:
                    raise RuntimeError("Xvfb exited before reporting its display")
                number += chunk
        yield f":{int(number)}"
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=5)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


class Xdo:
    """xdotool on one display."""

    def __init__(self, display: str) -> None:
        self.exe = require("xdotool")
        self.env = {**os.environ, "DISPLAY": display}

    def run(self, *args: str, timeout: float = 10.0) -> str:
        """Run ``xdotool ARGS`` and return its stdout."""
        out = subprocess.run(
            [self.exe, *args],
            env=self.env,
            capture_output=True,
            text=True,
            timeout=timeout,
            check=True,
        )
        return out.stdout

    def find_window(self, name: str, timeout: float = START_TIMEOUT_S) -> str:
        """The id of the first mapped window whose title matches ``name`` (waits for it)."""
        out = self.run("search", "--sync", "--onlyvisible", "--name", name, timeout=timeout)
        return out.split()[0]

    def focus(self, window: str, timeout: float = START_TIMEOUT_S) -> None:
        """Give ``window`` the keyboard focus (works without a window manager).

        Retried until it succeeds: X refuses the focus (BadMatch) until the window is viewable.
        """

        def focused() -> bool:
            try:
                self.run("windowfocus", "--sync", window)
            except subprocess.CalledProcessError:
                return False
            return self.run("getwindowfocus").strip() == window

        wait_for(focused, timeout, f"window {window} to take the focus", interval=0.1)

    def key_down(self, key: str) -> None:
        """Press ``key`` (an X keysym name: w, 1, F12, Escape) through XTEST."""
        self.run("keydown", key)

    def key_up(self, key: str) -> None:
        """Release ``key``."""
        self.run("keyup", key)

    def tap(self, key: str) -> None:
        """Press and release ``key``."""
        self.run("key", key)

    def drag(self, window: str, start: tuple[int, int], end: tuple[int, int], button: int) -> None:
        """Drag with mouse ``button`` (1 left, 3 right) from ``start`` to ``end`` (window coords)."""
        self.run("mousemove", "--window", window, "--sync", str(start[0]), str(start[1]))
        self.run("mousedown", str(button))
        steps = 8
        for i in range(1, steps + 1):
            x = start[0] + (end[0] - start[0]) * i // steps
            y = start[1] + (end[1] - start[1]) * i // steps
            self.run("mousemove", "--window", window, "--sync", str(x), str(y))
            time.sleep(POLL_S)
        self.run("mouseup", str(button))


def wait_for(
    condition: Callable[[], Any], timeout: float, what: str, interval: float = POLL_S
) -> Any:
    """Poll ``condition()`` until it returns something truthy; return it, or raise after timeout."""
    deadline = time.monotonic() + timeout
    while True:
        value = condition()
        if value:
            return value
        if time.monotonic() > deadline:
            raise TimeoutError(f"timed out after {timeout:g} s waiting for {what}")
        time.sleep(interval)


def records_after(path: Path, frame: int, count: int, timeout: float) -> list[dict[str, Any]]:
    """Wait until at least ``count`` records with frame index > ``frame`` exist; return all."""

    def enough() -> list[dict[str, Any]] | None:
        recs = read_records(path)
        newer = [r for r in recs if r["frame"] > frame]
        return recs if len(newer) >= count else None

    recs: list[dict[str, Any]] = wait_for(enough, timeout, f"{count} frames after {frame}")
    return recs


def viewer_command(args: Sequence[str]) -> list[str]:
    """``python -m surfwalk view ARGS`` with this interpreter."""
    import sys

    return [sys.executable, "-m", "surfwalk", "view", *args]
