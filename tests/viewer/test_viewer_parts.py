"""The viewer's parts that need no display: key table, input queue, HUD text, record, frame cap.

(The window itself, with real key presses, is tests/viewer/test_window.py.)
"""

from __future__ import annotations

import datetime as dt
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import glfw
import moderngl
import numpy as np
import pytest
from PIL import ImageFont

from surfwalk.errors import OutputError, UsageError
from surfwalk.motion import MODES, Clock
from surfwalk.surface.surface import Surface
from surfwalk.viewer import hud
from surfwalk.viewer import input as keys
from surfwalk.viewer.app import (
    CROWD_CLEAR_RADIUS_M,
    FrameCap,
    crowd_starts,
    mode_label,
    next_mode,
    screenshot_name,
)
from surfwalk.viewer.record import Recorder, read_records

REPO = Path(__file__).resolve().parents[2]

# -- keys ----------------------------------------------------------------------------------------


def test_key_table_binds_every_key_of_the_issue_once() -> None:
    wanted = {
        glfw.KEY_W: keys.FORWARD,
        glfw.KEY_S: keys.BACK,
        glfw.KEY_A: keys.LEFT,
        glfw.KEY_D: keys.RIGHT,
        glfw.KEY_1: keys.TOGGLE_INTERPOLATION,
        glfw.KEY_M: keys.CYCLE_MODE,
        glfw.KEY_2: keys.TOGGLE_CAMERA,
        glfw.KEY_V: keys.TOGGLE_VSYNC,
        glfw.KEY_H: keys.TOGGLE_HELP,
        glfw.KEY_F1: keys.TOGGLE_HELP,
        glfw.KEY_F12: keys.SCREENSHOT,
        glfw.KEY_R: keys.RESET,
        glfw.KEY_ESCAPE: keys.QUIT,
        glfw.KEY_C: keys.TOGGLE_COMPARE,  # the lab (issue 8)
        glfw.KEY_P: keys.TOGGLE_PLOTS,
        glfw.KEY_LEFT_BRACKET: keys.SIM_SLOWER,
        glfw.KEY_RIGHT_BRACKET: keys.SIM_FASTER,
    }
    bound = [(k, b.command) for b in keys.BINDINGS for k in b.keys]
    assert dict(bound) == wanted
    assert len(bound) == len(wanted)  # no key bound twice
    # The help overlay lists every binding and the three mouse controls.
    rows = keys.help_lines()
    assert [r[0] for r in rows[: len(keys.BINDINGS)]] == [b.label for b in keys.BINDINGS]
    assert len(rows) == len(keys.BINDINGS) + 3


def make_input() -> tuple[keys.Input, list[float]]:
    now = [0.0]
    return keys.Input(lambda: now[0]), now


def test_held_keys_give_press_and_release_with_the_clock_time_and_os_repeat_is_ignored() -> None:
    inp, now = make_input()
    now[0] = 1.25
    inp.on_key(glfw.KEY_W, 25, glfw.PRESS, 0)
    now[0] = 1.5
    inp.on_key(glfw.KEY_W, 25, glfw.REPEAT, 0)  # the OS's auto-repeat: the walker repeats itself
    now[0] = 2.0
    inp.on_key(glfw.KEY_W, 25, glfw.RELEASE, 0)
    inp.on_key(glfw.KEY_Q, 24, glfw.PRESS, 0)  # not bound
    got = inp.drain()
    assert got.events == [
        keys.KeyEvent(1.25, keys.FORWARD, "press", "W"),
        keys.KeyEvent(2.0, keys.FORWARD, "release", "W"),
    ]
    assert inp.drain().events == []


def test_one_shot_keys_fire_on_press_only() -> None:
    inp, _ = make_input()
    for key in (glfw.KEY_F1, glfw.KEY_F12):
        inp.on_key(key, 0, glfw.PRESS, 0)
        inp.on_key(key, 0, glfw.RELEASE, 0)
    got = inp.drain().events
    assert [(e.command, e.kind, e.key) for e in got] == [
        (keys.TOGGLE_HELP, "press", "F1"),
        (keys.SCREENSHOT, "press", "F12"),
    ]


def test_drags_accumulate_per_button_and_the_wheel_sums() -> None:
    inp, _ = make_input()
    inp.on_cursor(100.0, 100.0)
    inp.on_cursor(110.0, 90.0)  # no button: nothing
    inp.on_mouse_button(glfw.MOUSE_BUTTON_LEFT, glfw.PRESS, 0)
    inp.on_cursor(120.0, 95.0)
    inp.on_cursor(100.0, 105.0)
    inp.on_mouse_button(glfw.MOUSE_BUTTON_LEFT, glfw.RELEASE, 0)
    inp.on_mouse_button(glfw.MOUSE_BUTTON_RIGHT, glfw.PRESS, 0)
    inp.on_cursor(103.0, 101.0)
    inp.on_mouse_button(glfw.MOUSE_BUTTON_RIGHT, glfw.RELEASE, 0)
    inp.on_scroll(0.0, 1.0)
    inp.on_scroll(0.0, -3.0)
    got = inp.drain()
    assert got.orbit_px == (100.0 - 110.0, 105.0 - 90.0)
    assert got.pan_px == (3.0, -4.0)
    assert got.scroll == -2.0
    again = inp.drain()
    assert (again.orbit_px, again.pan_px, again.scroll) == ((0.0, 0.0), (0.0, 0.0), 0.0)


def test_m_cycles_through_all_modes_and_back() -> None:
    state = MODES[0]
    seen = [state]
    for _ in MODES:
        state = next_mode(*state)
        seen.append(state)
    assert seen[:-1] == list(MODES) and seen[-1] == MODES[0]
    assert next_mode("no such", True) == MODES[0]
    assert mode_label("none", True) == "none"
    assert mode_label("linear", True) == "linear, frame-counted"
    assert mode_label("exponential", False) == "exponential, time-based"


def test_screenshot_name_has_date_time_and_ten_thousandths() -> None:
    when = dt.datetime(2026, 3, 4, 5, 6, 7, 891_234)
    assert screenshot_name(when) == "surfwalk-20260304-050607-8912.png"


# -- HUD text ------------------------------------------------------------------------------------


def test_hud_font_is_a_real_truetype_file() -> None:
    path = hud.font_path()
    assert path.suffix == ".ttf" and path.stat().st_size > 100_000
    assert isinstance(hud.load_font(2.0), ImageFont.FreeTypeFont)
    assert hud.load_font(2.0).size == 2 * hud.FONT_PX


def _text_columns(panel: np.ndarray, top: int, bottom: int) -> np.ndarray:
    """Columns holding bright text pixels (white or key colour) between rows top and bottom."""
    band = panel[top:bottom]
    bright = (band[..., :3].max(axis=-1) > 200) & (band[..., 3] > 200)
    return np.flatnonzero(bright.any(axis=0))


def test_panel_is_semi_transparent_with_opaque_text_one_line_per_row() -> None:
    font = hud.load_font()
    one = np.asarray(hud.render_panel(["fps 60.0"], font))
    three = np.asarray(hud.render_panel(["fps 60.0", "mode linear", "camera follow"], font))
    assert three.shape[0] > one.shape[0]
    pitch = (three.shape[0] - one.shape[0]) / 2
    ascent, descent = font.getmetrics()
    assert pitch == round((ascent + descent) * hud.LINE_SPACING)
    # Background: the panel colour at its alpha; text pixels are opaque white.
    pad = hud.PADDING_PX
    assert tuple(three[pad // 2, three.shape[1] // 2]) == hud.PANEL_RGBA
    assert (three[..., 3] == 255).any()
    assert len(_text_columns(three, pad, pad + int(pitch))) > 0


def test_two_column_rows_align_the_descriptions() -> None:
    font = hud.load_font()
    rows = [("W", "forward"), ("F12", "forward")]  # same text, keys of different widths
    panel = np.asarray(hud.render_panel(rows, font))
    pad = hud.PADDING_PX
    pitch = round(sum(font.getmetrics()) * hud.LINE_SPACING)
    starts = []
    for i in range(2):
        band = panel[pad + i * pitch : pad + (i + 1) * pitch]
        white = (band[..., :3].min(axis=-1) > 200) & (band[..., 3] > 200)  # text, not keys
        starts.append(int(np.flatnonzero(white.any(axis=0))[0]))
    assert starts[0] == starts[1]
    key_w = font.getlength("F12")
    assert starts[0] >= pad + key_w + hud.COLUMN_GAP_PX - 1


# -- record --------------------------------------------------------------------------------------


def test_record_lines_are_json_flushed_per_frame_with_non_finite_as_null(tmp_path: Path) -> None:
    path = tmp_path / "r.jsonl"
    rec = Recorder(path)
    rec.write({"frame": 0, "position": np.array([1.0, 2.0, 3.0]), "hog": math.inf})
    # Flushed: readable before the recorder is closed.
    assert read_records(path) == [{"frame": 0, "position": [1.0, 2.0, 3.0], "hog": None}]
    rec.write({"frame": np.int64(1), "keys": frozenset({"left", "forward"}), "ok": np.bool_(True)})
    rec.close()
    lines = path.read_text().splitlines()
    assert json.loads(lines[1]) == {"frame": 1, "keys": ["forward", "left"], "ok": True}


def test_record_to_an_unwritable_place_is_an_output_error(tmp_path: Path) -> None:
    with pytest.raises(OutputError, match="--record"):
        Recorder(tmp_path / "no such dir" / "r.jsonl")


# -- frame cap -----------------------------------------------------------------------------------


class FakeTime:
    """A clock whose time moves only when the code sleeps or the test says a frame worked."""

    def __init__(self) -> None:
        self.t = 0.0
        self.slept: list[float] = []

    def sleep(self, s: float) -> None:
        self.slept.append(s)
        self.t += s


def test_frame_cap_holds_the_rate_and_restarts_after_a_stall() -> None:
    fake = FakeTime()
    cap = FrameCap(50.0, Clock(lambda: fake.t), sleep=fake.sleep)
    cap.start(0.0)
    starts = []
    for work in [0.004] * 10 + [0.030, 0.004, 0.004] + [0.5] + [0.004] * 3:
        starts.append(fake.t)
        fake.t += work  # the frame's own work
        cap.wait()
    period = 1 / 50
    # Steady frames start exactly one period apart.
    np.testing.assert_allclose(np.diff(starts[:11]), period, atol=1e-12)
    # A long frame (30 ms) is made up for by the next ones: the schedule holds.
    np.testing.assert_allclose(starts[13], starts[0] + 13 * period, atol=1e-12)
    # After a 0.5 s stall no burst of catch-up frames: the next starts at once, then one period.
    assert starts[14] == pytest.approx(starts[13] + 0.5)
    np.testing.assert_allclose(np.diff(starts[14:]), period, atol=1e-12)


def test_frame_cap_zero_never_sleeps() -> None:
    fake = FakeTime()
    cap = FrameCap(0.0, Clock(lambda: fake.t), sleep=fake.sleep)
    for _ in range(5):
        cap.wait()
    assert fake.slept == []
    with pytest.raises(UsageError):
        FrameCap(-1.0, Clock(lambda: fake.t))


# -- crowd placement -----------------------------------------------------------------------------


def test_crowd_starts_are_spread_clear_of_the_walker_and_on_ground() -> None:
    z = np.zeros((101, 101))
    plane = Surface.from_heightmap(z, 1.0, origin=(-50.0, -50.0))  # 100 m square around 0
    starts = crowd_starts(plane, (0.0, 0.0), 0.3, 200)
    assert starts.shape == (200, 3)
    r = np.hypot(starts[:, 0], starts[:, 1])
    assert r.min() >= CROWD_CLEAR_RADIUS_M - 1e-9
    assert np.all(np.abs(starts[:, :2]) <= 50.0)
    assert np.all(starts[:, 2] == 0.3)
    d = np.hypot(*(starts[:, None, :2] - starts[None, :, :2]).transpose(2, 0, 1))
    np.fill_diagonal(d, np.inf)
    assert d.min() > 2.0  # spheres of radius 1 do not overlap
    # Near an edge, members that would stand off the surface are left out.
    edge = crowd_starts(plane, (49.0, 0.0), 0.0, 200)
    assert 0 < len(edge) < 200 and np.all(edge[:, 0] <= 50.0)


def test_bigger_walkers_stand_farther_apart() -> None:
    # A terrain-scaled walker (radius 20 m on jacksboro) must not overlap its neighbours either.
    z = np.zeros((401, 401))
    plane = Surface.from_heightmap(z, 10.0, origin=(-2000.0, -2000.0))  # 4 km square around 0
    radius = 20.0
    starts = crowd_starts(plane, (0.0, 0.0), 0.0, 300, radius)
    assert len(starts) == 300
    assert np.hypot(starts[:, 0], starts[:, 1]).min() >= CROWD_CLEAR_RADIUS_M * radius - 1e-6
    d = np.hypot(*(starts[:, None, :2] - starts[None, :, :2]).transpose(2, 0, 1))
    np.fill_diagonal(d, np.inf)
    assert d.min() > 2.0 * radius


# -- bad arguments: one line, exit 2, before any window (so no display is needed) ----------------


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["--record", "/no/such/dir/r.jsonl"], ["--record", "no such directory"]),
        (["--screenshot-dir", "/etc/hostname/shots"], ["--screenshot-dir", "not a directory"]),
        (["--script", "q 1s"], ["--script", "unknown key 'q'"]),
        (["--exit-after-script"], ["--exit-after-script", "--script"]),
        (["--size", "10x10"], ["--size"]),
        (["--size", "wide"], ["--size", "WIDTHxHEIGHT"]),
        (["--fps-cap", "-1"], ["--fps-cap"]),
        (["--event-rate", "0"], ["--event-rate"]),
        (["--terrain", "/no/such/terrain.obj"], ["/no/such/terrain.obj"]),
    ],
)
def test_bad_arguments_are_one_line_errors(args: list[str], words: list[str]) -> None:
    env = {k: v for k, v in os.environ.items() if k != "DISPLAY"}
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(REPO / "src"), env.get("PYTHONPATH")]))
    proc = subprocess.run(
        [sys.executable, "-m", "surfwalk", "view", *args], env=env, capture_output=True,
        text=True, timeout=60,
    )  # fmt: skip
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    last = proc.stderr.strip().splitlines()[-1]  # argparse prints its usage above the error
    assert last.startswith("surfwalk view: error:")
    for word in words:
        assert word in last
    assert "display" not in last  # rejected before a window was tried


def test_a_changed_line_rendered_alone_is_the_whole_panel_there() -> None:
    font = hud.load_font()
    blue = (50, 110, 255)
    before = ["fps 60.0", hud.Colored("lag 0.42 m", blue), "status ok"]
    after = ["fps 59.9", hud.Colored("lag 1.07 m", blue), "status ok"]
    layout = hud.panel_layout(after, font)
    assert (layout.width, layout.height) == hud.render_panel(before, font).size
    image = np.array(hud.render_panel(before, font))
    for i in (0, 1):  # the changed lines written over the old panel
        top = layout.row_top(i)
        image[top : top + layout.pitch] = np.asarray(hud.render_line(layout, font, i))
    np.testing.assert_array_equal(image, np.asarray(hud.render_panel(after, font)))


def test_hud_refreshed_in_place_shows_what_a_fresh_hud_shows(gl_ctx: moderngl.Context) -> None:
    size = (480, 200)
    fbo = gl_ctx.simple_framebuffer(size)
    fbo.use()

    def shown(h: hud.Hud) -> np.ndarray:
        fbo.clear(0.2, 0.4, 0.1, 1.0)
        h.draw(size)
        return np.frombuffer(fbo.read(components=3), np.uint8).copy()

    lines = [f"fps {60.0 + k:6.1f}" for k in range(3)]
    changed = [lines[0], "fps   12.5", lines[2]]  # the same width: only line 1 is set again
    longer = [*changed, "a new, longer last line"]  # another size: the whole panel
    refreshed = hud.Hud(gl_ctx)
    refreshed.set_status(lines)
    shown(refreshed)
    for rows in (changed, longer, lines):
        refreshed.set_status(rows)
        fresh = hud.Hud(gl_ctx)
        fresh.set_status(rows)
        np.testing.assert_array_equal(shown(refreshed), shown(fresh))
        fresh.release()
    refreshed.release()
    fbo.release()
