"""The real window on a virtual screen: `surfwalk view` on Xvfb, driven by real key presses.

One viewer process runs for the whole module (``viewer`` fixture); each test sends its keys with
xdotool (XTEST, after focusing the window: see tests/viewer/xvfb.py) and reads the effect from the
``--record`` file the viewer flushes every frame, or from its F12 screenshots. Expected values are
derived here from the recorded key times and the documented rules (a held key gives one event at
the press and one every 1/rate s while still held; a forward event moves the target ``step`` m
along the heading; the orbit camera turns ORBIT_RAD_PER_PX per pixel), never copied from output.
The tests run in file order and leave the walker settled for the next one.
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from PIL import Image
from xvfb import Xdo, die_with_parent, read_records, viewer_command, wait_for, xvfb

from surfwalk.motion import MODES
from surfwalk.surface.reference import ground_reference
from surfwalk.surface.terrains import resolve_terrain
from surfwalk.viewer import hud
from surfwalk.viewer.app import ORBIT_RAD_PER_PX, ZOOM_PER_STEP

REPO = Path(__file__).resolve().parents[2]
#: The viewer's options in these tests (the walker's defaults: step 0.5 m, turn 10°, 12 Hz).
SIZE = (800, 450)
FPS_CAP = 60
STEP_M = 0.5
TURN_DEG = 10.0
EVENT_RATE_HZ = 12.0
HEIGHT_M = 1.0
#: How long a test waits for the viewer to show a change (s); generous for a loaded 2-core CI box.
WAIT_S = 15.0
#: Position agreement (m) and angle agreement (rad): float64 arithmetic, far below one step.
POS_TOL_M = 1e-6
ANGLE_TOL_RAD = 1e-6
#: A screenshot pixel is the walker's colour (WALKER_RGB = 0.90, 0.30, 0.15, lit) when red
#: dominates green and blue by this factor; terrain (green), sky (blue) and trail (yellow) do not.
RED_DOMINANCE = 2.0
MIN_RED = 40


def env_for(display: str | None) -> dict[str, str]:
    """The environment for a viewer subprocess: this checkout's src on the path, DISPLAY set."""
    env = {k: v for k, v in os.environ.items() if k != "DISPLAY"}
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(REPO / "src"), env.get("PYTHONPATH")]))
    if display is not None:
        env["DISPLAY"] = display
    return env


@dataclass
class Viewer:
    """A running `surfwalk view` and the means to poke it."""

    proc: subprocess.Popen[bytes]
    xdo: Xdo
    window: str
    record: Path
    shots: Path
    stdout: Path
    stderr: Path

    def records(self) -> list[dict[str, Any]]:
        return read_records(self.record)

    def last(self) -> dict[str, Any]:
        return self.records()[-1]

    def wait(self, condition: Any, what: str) -> list[dict[str, Any]]:
        """Wait until ``condition(records)`` is true; return the records."""

        def check() -> list[dict[str, Any]] | None:
            if self.proc.poll() is not None:
                raise AssertionError(f"viewer exited ({self.proc.returncode}): {self.err()}")
            recs = self.records()
            return recs if recs and condition(recs) else None

        return wait_for(check, WAIT_S, what)  # type: ignore[no-any-return]

    def settled_after(self, frame: int) -> list[dict[str, Any]]:
        """Wait until a frame after ``frame`` has no key down and its pose equals its target."""

        def settled(recs: list[dict[str, Any]]) -> bool:
            r = recs[-1]
            return (
                r["frame"] > frame
                and not r["keys_down"]
                and np.allclose(r["position"], r["target_position"], atol=POS_TOL_M)
                and abs(abs(np.dot(r["orientation"], r["target_orientation"])) - 1) < 1e-12
            )

        return self.wait(settled, f"the walker to settle after frame {frame}")

    def steady(self, field: str, after: int, frames: int = 5) -> dict[str, Any]:
        """The last record once ``frames`` records after frame ``after`` agree on ``field``."""

        def still(recs: list[dict[str, Any]]) -> bool:
            tail = recs[-frames:]
            return tail[0]["frame"] > after and all(r[field] == tail[0][field] for r in tail)

        return self.wait(still, f"{field} to stop changing after frame {after}")[-1]

    def hold(self, key: str, seconds: float) -> None:
        self.xdo.key_down(key)
        time.sleep(seconds)
        self.xdo.key_up(key)

    def tap(self, key: str) -> list[dict[str, Any]]:
        """Tap ``key`` and wait for the frame that received it; return the records."""
        before = self.last()["frame"]
        self.xdo.tap(key)
        return self.wait(
            lambda recs: any(r["frame"] > before and r["events"] for r in recs),
            f"the key {key!r} to arrive",
        )

    def err(self) -> str:
        return self.stderr.read_text(errors="replace") if self.stderr.exists() else ""


@pytest.fixture(scope="module")
def display() -> Iterator[str]:
    with xvfb() as d:
        yield d


@contextmanager
def running_viewer(display: str, tmp: Path, *extra: str) -> Iterator[Viewer]:
    """A `surfwalk view` with --record and F12 shots in ``tmp``, focused, its first frames shown."""
    shots = tmp / "shots" / "new"  # missing: the viewer makes it at the first F12
    record, out, err = tmp / "record.jsonl", tmp / "stdout.txt", tmp / "stderr.txt"
    args = [
        "--record", str(record), "--size", f"{SIZE[0]}x{SIZE[1]}", "--fps-cap", str(FPS_CAP),
        "--screenshot-dir", str(shots), "--no-vsync", *extra,
    ]  # fmt: skip
    with out.open("wb") as fo, err.open("wb") as fe:
        proc = subprocess.Popen(
            viewer_command(args), env=env_for(display), stdout=fo, stderr=fe,
            preexec_fn=die_with_parent,
        )  # fmt: skip
    xdo = Xdo(display)
    try:
        window = xdo.find_window("surfwalk")
        xdo.focus(window)
        v = Viewer(proc, xdo, window, record, shots, out, err)
        v.wait(lambda recs: len(recs) >= 3, "the first frames")
        yield v
    finally:
        if proc.poll() is None:
            proc.kill()
        proc.wait(timeout=10)


@pytest.fixture(scope="module")
def viewer(display: str, tmp_path_factory: pytest.TempPathFactory) -> Iterator[Viewer]:
    with running_viewer(display, tmp_path_factory.mktemp("viewer")) as v:
        yield v


def key_times(recs: list[dict[str, Any]], command: str) -> tuple[float, float]:
    """(press t, release t) of the last hold of ``command`` in the records."""
    evs = [e for r in recs for e in r["events"] if e["command"] == command]
    presses = [e["t"] for e in evs if e["kind"] == "press"]
    releases = [e["t"] for e in evs if e["kind"] == "release"]
    assert presses and releases, f"no press/release of {command} recorded"
    return presses[-1], releases[-1]


def events_held(t_press: float, t_release: float, rate_hz: float) -> int:
    """Events of a hold, by the rule: one at the press, one every 1/rate while still held."""
    n = 0
    while t_press + n / rate_hz < t_release:
        n += 1
    return max(n, 1)


def yaw(q: list[float]) -> float:
    """Heading of an upright orientation (w, x, y, z): rotation about +Z = 2·atan2(z, w)."""
    return 2.0 * math.atan2(q[3], q[0])


def frame_of(recs: list[dict[str, Any]], command: str, kind: str = "press") -> dict[str, Any]:
    """The last record that received ``command``."""
    hits = [
        r for r in recs if any(e["command"] == command and e["kind"] == kind for e in r["events"])
    ]
    assert hits, f"{command} never arrived"
    return hits[-1]


def project(rec: dict[str, Any], p: list[float]) -> tuple[float, float, float]:
    """(column, row, depth m) of world point p on the recorded frame's screenshot."""
    view, proj = np.array(rec["view"]), np.array(rec["proj"])
    cam = view @ np.r_[p, 1.0]
    clip = proj @ cam
    ndc = clip[:3] / clip[3]
    w, h = rec["viewport"]
    return (ndc[0] + 1.0) / 2.0 * w, (1.0 - ndc[1]) / 2.0 * h, -cam[2]


# -- the window ----------------------------------------------------------------------------------


def test_window_title_size_and_aspect(viewer: Viewer) -> None:
    name = viewer.xdo.run("getwindowname", viewer.window).strip()
    assert name == "surfwalk — hills"
    r = viewer.last()
    assert r["viewport"] == list(SIZE)
    proj = np.array(r["proj"])
    assert proj[1, 1] / proj[0, 0] == pytest.approx(SIZE[0] / SIZE[1], rel=1e-12)
    assert r["camera"] == "follow" and r["interpolating"] and r["vsync"] is False


def test_w_held_moves_forward_step_times_events_along_the_ground(viewer: Viewer) -> None:
    start = viewer.settled_after(-1)[-1]
    viewer.hold("w", 1.0)
    recs = viewer.settled_after(start["frame"])
    t_press, t_release = key_times(recs, "forward")
    n = events_held(t_press, t_release, EVENT_RATE_HZ)
    assert 10 <= n <= 24  # 1 s to 2 s at 12 Hz; the exact n comes from the recorded times
    held = [r for r in recs if t_press < r["t"] < t_release]
    assert held and all(r["keys_down"] == ["forward"] for r in held)
    end = recs[-1]
    heading = yaw(start["target_orientation"])
    expected_xy = np.array(start["target_position"][:2]) + n * STEP_M * np.array(
        [math.cos(heading), math.sin(heading)]
    )
    np.testing.assert_allclose(end["target_position"][:2], expected_xy, atol=POS_TOL_M)
    # On the ground: z is the height over the exact (brute-force) ground under the new x, y.
    hills = resolve_terrain("hills")
    z, _, face = ground_reference(hills.vertices, hills.faces, [expected_xy])
    assert end["target_position"][2] == pytest.approx(z[0] + HEIGHT_M, abs=POS_TOL_M)
    assert end["face"] == int(face[0])
    assert end["status"] == "ok"


def test_a_held_turns_left_turn_times_events(viewer: Viewer) -> None:
    start = viewer.settled_after(-1)[-1]
    viewer.hold("a", 0.5)
    recs = viewer.settled_after(start["frame"])
    t_press, t_release = key_times(recs, "left")
    n = events_held(t_press, t_release, EVENT_RATE_HZ)
    turned = yaw(recs[-1]["target_orientation"]) - yaw(start["target_orientation"])
    assert math.remainder(turned - n * math.radians(TURN_DEG), math.tau) == pytest.approx(
        0.0, abs=ANGLE_TOL_RAD
    )
    np.testing.assert_allclose(recs[-1]["target_position"], start["target_position"], atol=1e-12)


def test_key_1_toggles_interpolation_and_without_it_the_pose_jumps(viewer: Viewer) -> None:
    recs = viewer.tap("1")
    assert frame_of(recs, "toggle_interpolation")["interpolating"] is False
    before = viewer.settled_after(-1)[-1]
    viewer.tap("w")
    recs = viewer.settled_after(before["frame"])
    r = frame_of(recs, "forward")  # the very frame of the press: already at the new target
    assert r["position"] == r["target_position"]
    moved = np.linalg.norm(np.subtract(r["target_position"][:2], before["target_position"][:2]))
    assert moved == pytest.approx(STEP_M, abs=POS_TOL_M)
    recs = viewer.tap("1")
    assert frame_of(recs, "toggle_interpolation")["interpolating"] is True


def test_key_m_cycles_the_modes_in_order(viewer: Viewer) -> None:
    first = viewer.last()
    i0 = list(MODES).index((first["mode"], first["per_frame"]))
    seen = []
    for _ in MODES:
        before = viewer.last()["frame"]
        viewer.xdo.tap("m")
        recs = viewer.wait(
            lambda rs, b=before: any(r["frame"] > b and r["events"] for r in rs), "M"
        )
        r = next(r for r in recs if r["frame"] > before and r["events"])
        seen.append((r["mode"], r["per_frame"]))
    assert seen == [MODES[(i0 + k) % len(MODES)] for k in range(1, len(MODES) + 1)]


def test_key_v_toggles_vsync(viewer: Viewer) -> None:
    assert frame_of(viewer.tap("v"), "toggle_vsync")["vsync"] is True
    assert frame_of(viewer.tap("v"), "toggle_vsync")["vsync"] is False


def count_rgb(image: Image.Image, rgb: tuple[int, int, int]) -> int:
    """Pixels of exactly this colour (glyph cores of the HUD's text are drawn opaque)."""
    a = np.asarray(image.convert("RGB"))
    return int(np.all(a == np.array(rgb, dtype=np.uint8), axis=-1).sum())


def test_key_h_shows_and_hides_help_and_the_hud_is_drawn(viewer: Viewer) -> None:
    _, plain = screenshot(viewer)
    assert frame_of(viewer.tap("h"), "toggle_help")["help"] is True
    _, helped = screenshot(viewer)
    assert frame_of(viewer.tap("F1"), "toggle_help")["help"] is False
    # The HUD's white text is in the top-left corner; the help's keys are in the key colour.
    w, h = plain.size
    corner = plain.crop((0, 0, w // 2, h // 2))
    assert count_rgb(corner, hud.TEXT_RGB) > 200
    assert count_rgb(plain, hud.KEY_RGB) == 0
    assert count_rgb(helped, hud.KEY_RGB) > 100


def walker_pixels(image: Image.Image, col: float, row: float, radius: float) -> float:
    """Fraction of the pixels within ``radius`` of (col, row) that have the walker's colour."""
    a = np.asarray(image.convert("RGB"), dtype=np.int32)
    rows, cols = np.mgrid[0 : a.shape[0], 0 : a.shape[1]]
    inside = (rows - row) ** 2 + (cols - col) ** 2 <= radius**2
    r, g, b = a[..., 0], a[..., 1], a[..., 2]
    red = (r >= MIN_RED) & (r > RED_DOMINANCE * g) & (r > RED_DOMINANCE * b)
    return float(red[inside].mean()) if inside.any() else 0.0


def screenshot(viewer: Viewer) -> tuple[dict[str, Any], Image.Image]:
    recs = viewer.tap("F12")
    r = frame_of(recs, "screenshot")
    assert r["screenshot"] is not None
    path = Path(r["screenshot"])
    assert path.parent == viewer.shots and path.name.startswith("surfwalk-")
    assert len(path.stem.split("-")) == 4  # surfwalk-YYYYmmdd-HHMMSS-ffff
    return r, Image.open(path)


def check_sphere_where_projected(rec: dict[str, Any], image: Image.Image) -> None:
    assert image.size == tuple(rec["viewport"])
    col, row, depth = project(rec, rec["position"])
    proj = np.array(rec["proj"])
    radius_px = rec["sphere_radius"] * proj[1, 1] / depth * rec["viewport"][1] / 2.0
    assert radius_px > 5  # big enough to check
    assert walker_pixels(image, col, row, 0.5 * radius_px) > 0.8
    for side in (-1, 1):  # beside the sphere, two and a half radii away: terrain, not walker
        assert walker_pixels(image, col + side * 2.5 * radius_px, row, 0.3 * radius_px) < 0.2


def test_f12_screenshot_shows_the_sphere_where_the_follow_projection_puts_it(
    viewer: Viewer,
) -> None:
    viewer.settled_after(-1)
    rec, image = screenshot(viewer)
    assert rec["camera"] == "follow"
    check_sphere_where_projected(rec, image)


def test_key_2_orbit_camera_centred_on_walker_and_its_screenshot(viewer: Viewer) -> None:
    recs = viewer.tap("2")
    r = frame_of(recs, "toggle_camera")
    assert r["camera"] == "orbit"
    col, row, _ = project(r, r["position"])
    assert (col, row) == pytest.approx((SIZE[0] / 2, SIZE[1] / 2), abs=1e-6)
    rec, image = screenshot(viewer)
    check_sphere_where_projected(rec, image)


def test_mouse_drag_orbits_and_wheel_zooms_the_orbit_camera(viewer: Viewer) -> None:
    target = np.array(viewer.last()["position"])
    before = viewer.last()
    viewer.xdo.drag(viewer.window, (500, 300), (400, 300), button=1)  # 100 px to the left
    after = viewer.steady("eye", viewer.last()["frame"])
    d0, d1 = np.array(before["eye"]) - target, np.array(after["eye"]) - target
    assert np.linalg.norm(d1) == pytest.approx(np.linalg.norm(d0), rel=1e-9)
    turned = math.atan2(d1[1], d1[0]) - math.atan2(d0[1], d0[0])
    assert math.remainder(turned - 100 * ORBIT_RAD_PER_PX, math.tau) == pytest.approx(0, abs=1e-9)
    assert d1[2] == pytest.approx(d0[2], abs=1e-9)  # elevation kept: no vertical motion
    viewer.xdo.run("click", "4")  # wheel up: one step closer
    zoomed = viewer.wait(lambda rs: rs[-1]["eye"] != after["eye"], "the wheel")[-1]
    d2 = np.array(zoomed["eye"]) - target
    assert np.linalg.norm(d2) == pytest.approx(ZOOM_PER_STEP * np.linalg.norm(d1), rel=1e-9)


def test_right_drag_pans_so_the_walker_follows_the_cursor(viewer: Viewer) -> None:
    before = viewer.last()
    col0, row0, _ = project(before, before["position"])
    viewer.xdo.drag(viewer.window, (300, 200), (380, 240), button=3)
    after = viewer.steady("eye", viewer.last()["frame"])
    col1, row1, _ = project(after, after["position"])
    assert (col1 - col0, row1 - row0) == pytest.approx((80, 40), abs=0.5)


def test_key_2_back_to_the_follow_camera(viewer: Viewer) -> None:
    r = frame_of(viewer.tap("2"), "toggle_camera")
    assert r["camera"] == "follow"
    view = np.array(r["view"])
    model = np.eye(4)
    q = r["orientation"]
    model[:3, :3] = _rotation(q)
    model[:3, 3] = r["position"]
    # The follow camera is rigidly attached: the walker sits at a fixed place in camera space.
    body_in_camera = view @ model
    r2 = viewer.last()
    model2 = np.eye(4)
    model2[:3, :3] = _rotation(r2["orientation"])
    model2[:3, 3] = r2["position"]
    np.testing.assert_allclose(np.array(r2["view"]) @ model2, body_in_camera, atol=1e-9)


def _rotation(q: list[float]) -> np.ndarray:
    """3x3 rotation of a unit quaternion (w, x, y, z), written out here independently."""
    w, x, y, z = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def test_resize_keeps_the_aspect(viewer: Viewer) -> None:
    viewer.xdo.run("windowsize", "--sync", viewer.window, "640", "480")
    r = viewer.wait(lambda rs: rs[-1]["viewport"] == [640, 480], "the resize")[-1]
    proj = np.array(r["proj"])
    assert proj[1, 1] / proj[0, 0] == pytest.approx(640 / 480, rel=1e-12)
    viewer.xdo.run("windowsize", "--sync", viewer.window, str(SIZE[0]), str(SIZE[1]))
    viewer.wait(lambda rs: rs[-1]["viewport"] == list(SIZE), "the resize back")


def test_key_r_resets_to_the_start(viewer: Viewer) -> None:
    first = viewer.records()[0]
    assert viewer.last()["target_position"] != first["target_position"]  # earlier tests moved it
    r = frame_of(viewer.tap("r"), "reset")
    assert r["target_position"] == first["target_position"]
    assert r["position"] == first["position"]


def test_escape_closes_cleanly(viewer: Viewer) -> None:
    viewer.xdo.tap("Escape")
    assert viewer.proc.wait(timeout=WAIT_S) == 0
    assert "Traceback" not in viewer.err()
    shots = sorted(viewer.shots.glob("surfwalk-*.png"))
    printed = viewer.stdout.read_text().splitlines()
    assert [f"screenshot: {p}" for p in shots] == sorted(printed)


# -- separate runs -------------------------------------------------------------------------------


def run_viewer(
    args: list[str], display: str | None, **env: str
) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        viewer_command(args), env={**env_for(display), **env}, capture_output=True, text=True,
        timeout=60,
    )  # fmt: skip


def assert_one_line_naming_drive(proc: subprocess.CompletedProcess[str], *words: str) -> None:
    assert proc.returncode != 0
    assert "Traceback" not in proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert "surfwalk drive" in lines[0]
    for word in words:
        assert word in lines[0]


def test_no_display_is_one_line_naming_drive() -> None:
    assert_one_line_naming_drive(run_viewer(["--max-frames", "1"], None), "display")


def test_dead_display_is_one_line_naming_drive(display: str) -> None:
    dead = f":{int(display[1:]) + 1000}"  # no server there
    assert_one_line_naming_drive(run_viewer(["--max-frames", "1"], dead), dead)


def test_no_opengl_33_is_one_line_naming_drive(display: str) -> None:
    # Mesa can be told to offer OpenGL 3.0 only: the 3.3 core context then cannot be had.
    proc = run_viewer(["--max-frames", "1"], display, MESA_GL_VERSION_OVERRIDE="3.0")
    assert_one_line_naming_drive(proc, "OpenGL 3.3")


def test_display_without_glx_is_one_line_naming_drive() -> None:
    with xvfb("-extension", "GLX") as no_gl:
        assert_one_line_naming_drive(run_viewer(["--max-frames", "1"], no_gl), "OpenGL 3.3")


def test_script_drives_the_window_at_any_frame_rate(display: str, tmp_path: Path) -> None:
    # "w 1s" at 12 Hz: events at 0, 1/12, ..., 11/12 s (12 of them) → 12 x 0.5 m = 6 m, whatever
    # the frame rate (15 here) in the time-based mode.
    record = tmp_path / "script.jsonl"
    proc = run_viewer(
        ["--script", "w 1s", "--exit-after-script", "--fps-cap", "15", "--record", str(record),
         "--size", "320x180", "--mode", "linear"],
        display,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    recs = read_records(record)
    last = recs[-1]
    press, release = key_times(recs, "forward")
    assert release - press == pytest.approx(1.0, abs=1e-12)
    x0, y0, heading = resolve_terrain("hills").default_start  # where the walker starts
    expected = np.array([x0, y0]) + 12 * STEP_M * np.array([math.cos(heading), math.sin(heading)])
    np.testing.assert_allclose(last["target_position"][:2], expected, atol=POS_TOL_M)
    np.testing.assert_allclose(last["position"], last["target_position"], atol=1e-3)


def test_no_subcommand_is_view_and_max_frames_stops_after_that_many(
    display: str, tmp_path: Path
) -> None:
    record = tmp_path / "frames.jsonl"
    args = ["--max-frames", "5", "--record", str(record), "--size", "320x180"]
    proc = subprocess.run(
        [sys.executable, "-m", "surfwalk", *args], env=env_for(display), capture_output=True,
        text=True, timeout=60,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert [r["frame"] for r in read_records(record)] == [0, 1, 2, 3, 4]


def test_minimised_window_skips_drawing_and_keeps_running(display: str, tmp_path: Path) -> None:
    # The real App on a window that reads 0 x 0 (tests/viewer/minimised_app.py says why), with
    # F12 pressed while minimised, then restored.
    record = tmp_path / "min.jsonl"
    script = Path(__file__).with_name("minimised_app.py")
    proc = subprocess.run(
        [sys.executable, str(script), str(record), str(tmp_path)], env=env_for(display),
        capture_output=True, text=True, timeout=60,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    recs = read_records(record)
    assert len(recs) == 5
    assert all(r["screenshot"] is None for r in recs)
    assert [r["viewport"] for r in recs] == [[0, 0]] * 4 + [[320, 180]]
    assert sum(e["command"] == "screenshot" for r in recs for e in r["events"]) == 4
    # The walker kept walking while nothing was drawn.
    assert recs[-1]["target_position"] != recs[0]["target_position"]
    assert list(tmp_path.glob("surfwalk-*.png")) == []


def test_crowd_walks_with_the_same_keys(display: str, tmp_path: Path) -> None:
    # Every member faces the walker's heading and gets the walker's key events, so at every frame
    # each member (and so the crowd's mean) has moved exactly as far as the walker since the start:
    # "w 1s" (12 events) moves both 12 x 0.5 m along the heading. The crowd's mean start is the
    # first frame's mean less the walker's own progress by then (nothing, unless a loaded machine
    # began the first frame after the press). The viewer runs until a frame shows the walker
    # settled 12 steps on (a condition, not a fixed time), then is stopped.
    record = tmp_path / "crowd.jsonl"
    proc = subprocess.Popen(
        viewer_command(["--crowd", "20", "--script", "wait 0.3s, w 1s", "--record", str(record),
                        "--size", "320x180", "--fps-cap", "30", "--max-seconds", "60"]),
        env=env_for(display), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
        preexec_fn=die_with_parent,
    )  # fmt: skip

    def twelve_steps(r: dict[str, Any]) -> Any:
        heading = r["start"][2]
        return 12 * STEP_M * np.array([math.cos(heading), math.sin(heading)])

    def settled(recs: list[dict[str, Any]]) -> list[dict[str, Any]] | None:
        if proc.poll() is not None:
            raise AssertionError(f"viewer exited ({proc.returncode}): {proc.stderr}")
        if not recs:
            return None
        start, last = np.array(recs[0]["start"][:2]), recs[-1]
        done = np.allclose(np.subtract(last["position"][:2], start), twelve_steps(recs[0]),
                           atol=POS_TOL_M)  # fmt: skip
        return recs if done and not last["keys_down"] else None

    try:
        recs = wait_for(lambda: settled(read_records(record)), 4 * WAIT_S, "12 steps walked")
    finally:
        proc.terminate()  # (not SIGINT: a test run in the background ignores it, and so would the viewer)
        _, err = proc.communicate(timeout=WAIT_S)
    assert "Traceback" not in err, err
    first = recs[0]
    assert first["crowd"] == 20 and len(first["start"]) == 3
    start_xy = np.array(first["start"][:2])
    crowd_start = np.subtract(
        first["crowd_mean_position"][:2], np.subtract(first["position"][:2], start_xy)
    )
    for r in recs:  # the crowd kept pace with the walker, frame for frame ...
        np.testing.assert_allclose(
            np.subtract(r["crowd_mean_position"][:2], crowd_start),
            np.subtract(r["position"][:2], start_xy),
            atol=POS_TOL_M,
        )
    # ... to 12 steps on, settled
    np.testing.assert_allclose(
        np.subtract(recs[-1]["crowd_mean_position"][:2], crowd_start),
        twelve_steps(first),
        atol=POS_TOL_M,
    )


def test_spring_arm_camera_stays_over_a_40_degree_slope_walking_down(
    display: str, tmp_path: Path
) -> None:
    # A 40° plane falling towards +x (the walker starts in the middle facing +x, downhill). The
    # lecture's eye, 6 m back and 2.5 m over the object, would be under it in every frame.
    slope = math.tan(math.radians(40.0))
    cols, rows = 121, 41
    z = np.tile(slope * (cols - 1 - np.arange(cols, dtype=float)), (rows, 1))
    terrain = tmp_path / "slope40.npy"
    np.save(terrain, z)
    record = tmp_path / "slope.jsonl"
    proc = run_viewer(
        ["--terrain", str(terrain), "--cell-size", "1", "--script", "w 2.5s",
         "--exit-after-script", "--record", str(record), "--size", "320x180", "--fps-cap", "30"],
        display,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    recs = read_records(record)
    surface = resolve_terrain(terrain, cell_size=1.0)
    moved = np.subtract(recs[-1]["position"], recs[0]["position"])
    assert moved[0] > 10.0 and moved[2] < -8.0  # it did walk down the slope
    lecture_under = 0
    for r in recs:
        assert r["camera"] == "follow"
        eye, obj = np.array(r["eye"]), np.array(r["position"])
        hit = surface.ground(eye[0], eye[1])
        assert hit is not None and eye[2] >= hit.z + 0.1
        n = math.ceil(np.linalg.norm(obj - eye) / 0.25) + 1
        pts = eye + np.linspace(0.0, 1.0, n)[:, None] * (obj - eye)
        zg, _, face = surface.ground_batch(pts[:, :2])
        assert np.all(pts[face >= 0, 2] >= zg[face >= 0])
        heading = yaw(r["orientation"])
        lecture_eye = obj + np.array([-6.0 * math.cos(heading), -6.0 * math.sin(heading), 2.5])
        lecture_under += lecture_eye[2] < surface.ground(lecture_eye[0], lecture_eye[1]).z
    assert lecture_under == len(recs)


# -- the lab (issue 8 §2) -------------------------------------------------------------------------


def near_rgb(image: Image.Image, rgb: tuple[int, int, int], box: tuple[int, int, int, int]) -> int:
    """Pixels within 3 levels of ``rgb`` in ``box`` (left, top, right, bottom)."""
    a = np.asarray(image.convert("RGB").crop(box), dtype=np.int32)
    return int(np.all(np.abs(a - np.array(rgb)) <= 3, axis=-1).sum())


def test_lab_keys_compare_simulated_rate_and_plots(display: str, tmp_path: Path) -> None:
    from surfwalk.viewer.hud import rgb255
    from surfwalk.viewer.lab import COMPARE_RGB
    from surfwalk.viewer.plots import layout

    with running_viewer(display, tmp_path) as v:
        r = frame_of(v.tap("c"), "toggle_compare")
        labels = [c["mode"] for c in r["compare"]]
        assert labels == ["none", "linear-per-frame", "linear", "exponential-per-frame",
                          "exponential"]  # fmt: skip
        v.tap("bracketright")
        r = frame_of(v.tap("bracketright"), "sim_faster")
        assert r["sim_fps"] == 30.0
        start = v.settled_after(r["frame"])[-1]
        v.hold("w", 1.0)
        recs = v.settled_after(start["frame"])
        held = [x for x in recs if x["frame"] > start["frame"]]
        # Simulated frames at exactly 30 Hz, whatever the display's rate.
        ups = [u for x in held for u in x["updates"]]
        np.testing.assert_allclose(np.diff(ups), 1 / 30.0, atol=1e-9)
        # One set of keys: every compared walker has the main walker's target; the time-based
        # linear one is the main walker itself (same mode), frame for frame.
        for x in held:
            by = {c["mode"]: c for c in x["compare"]}
            for c in x["compare"]:
                np.testing.assert_allclose(c["target_position"], x["target_position"], atol=1e-9)
            np.testing.assert_allclose(by["linear"]["position"], x["position"], atol=1e-12)
        # The lecture's warning: at 30 Hz the frame-counted split (v = i·12/60) falls behind.
        max_lag = {k: max(next(c["lag"] for c in x["compare"] if c["mode"] == k) for x in held)
                   for k in labels}  # fmt: skip
        assert max_lag["linear-per-frame"] > max_lag["linear"] + 0.3
        assert max_lag["none"] == 0.0
        # P: the plots, each walker's line in its colour in the plots' column; the HUD's legend.
        assert frame_of(v.tap("p"), "toggle_plots")["plots"] is True
        _, image = screenshot(v)
        rects = layout(image.size)
        column = (round(rects[0].left), 0, image.size[0], round(rects[-1].top + rects[-1].height))
        for label in ("linear", "exponential-per-frame"):
            assert near_rgb(image, rgb255(COMPARE_RGB[label]), column) > 30, label
        legend = (0, image.size[1] // 2, image.size[0] // 2, image.size[1])
        assert count_rgb(image.crop(legend), rgb255(COMPARE_RGB["linear-per-frame"])) > 30
        r = frame_of(v.tap("bracketleft"), "sim_slower")
        assert r["sim_fps"] == 15.0
        v.xdo.tap("Escape")
        assert v.proc.wait(timeout=WAIT_S) == 0
        assert "Traceback" not in v.err()


def test_replay_retraces_a_recording_exactly(display: str, tmp_path: Path) -> None:
    original, replayed = tmp_path / "original.jsonl", tmp_path / "replayed.jsonl"
    proc = run_viewer(
        ["--script", "w 1s, w+a 0.5s, d 0.3s", "--exit-after-script", "--record", str(original),
         "--size", "320x180", "--fps-cap", "40", "--compare", "--sim-fps", "jitter",
         "--per-frame"],
        display,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    proc = run_viewer(
        ["--replay", str(original), "--exit-after-script", "--record", str(replayed),
         "--size", "320x180"],
        display,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    a, b = read_records(original), read_records(replayed)
    assert len(a) == len(b) and len(a) > 20
    assert a[0]["params"]["per_frame"] is True and b[0]["params"] == a[0]["params"]
    moved = np.linalg.norm(np.subtract(a[-1]["position"], a[0]["position"]))
    assert moved > 5.0
    for x, y in zip(a, b, strict=True):
        assert y["t"] == x["t"] and y["updates"] == x["updates"]
        np.testing.assert_allclose(y["position"], x["position"], rtol=0, atol=1e-9)
        np.testing.assert_allclose(y["orientation"], x["orientation"], rtol=0, atol=1e-12)
        for cx, cy in zip(x["compare"], y["compare"], strict=True):
            np.testing.assert_allclose(cy["position"], cx["position"], rtol=0, atol=1e-9)
