"""The viewer's main loop: the lecture's navigation program in a real window.

One frame, as in the lecture's main_navigation.cpp (``App.frame``)::

    poll input → key events to the walker → update(t) → camera → draw → HUD → swap (+ frame cap)

The app owns the one wall clock (``surfwalk.motion.timing.Clock``). Key events are stamped with it
when glfw delivers them and handed to the walker with that time; the walker makes its own key
events at its event rate from the press and release times, so in the time-based modes the frame
rate never changes how far or how fast the object moves. ``--fps-cap`` sleeps to hold a frame rate
where vsync does nothing (Xvfb, some drivers); 0 renders as fast as it can.

The mouse acts on the orbit camera only (press 2 first): a drag in the follow camera does nothing,
so the lecture's attached camera can never be knocked off by accident. Each switch to the orbit
camera centres it on the walker, keeping its last distance and angles.
"""

from __future__ import annotations

import datetime as dt
import math
import time
import warnings
from collections import deque
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import moderngl
import numpy as np
from numpy.typing import NDArray
from PIL import Image

from surfwalk import pose
from surfwalk.camera import (
    ORBIT_CLEARANCE_M,
    CameraRig,
    FollowCamera,
    OrbitCamera,
    SpringArmCamera,
)
from surfwalk.errors import OutputError, UsageError
from surfwalk.motion import MODES, Clock, FpsMeter, Walker
from surfwalk.motion.crowd import Crowd, default_start_of
from surfwalk.motion.crowd_memory import check_crowd_memory
from surfwalk.motion.params import MotionParams
from surfwalk.motion.script import Script, ScriptEvent
from surfwalk.outputs import atomic_write
from surfwalk.pose import look_at
from surfwalk.scale import WalkerScale, scaled_params, suggested_scale
from surfwalk.surface.terrains import DEFAULT_TERRAIN, resolve_terrain
from surfwalk.viewer import gl
from surfwalk.viewer import input as keys
from surfwalk.viewer.crowd_tick import CrowdTicker
from surfwalk.viewer.hud import Hud
from surfwalk.viewer.lab_view import LabView
from surfwalk.viewer.record import Recorder, session_fields
from surfwalk.viewer.renderer import Renderer
from surfwalk.viewer.replay import ReplayPlayer, frame_events, frame_updates
from surfwalk.viewer.window import Window

Mat = NDArray[np.float64]

#: Default window size (screen coordinates).
DEFAULT_SIZE = (1280, 720)
#: The HUD's text is rebuilt at most this often (s) unless a command changed something.
HUD_REFRESH_S = 0.1
#: Orbit camera: radians of azimuth / elevation per screen coordinate dragged.
ORBIT_RAD_PER_PX = 0.005
#: Orbit camera: distance factor per wheel step towards the scene (< 1 comes closer).
ZOOM_PER_STEP = 0.9
#: Orbit camera when first used: distance (m) and elevation (rad) around the walker.
ORBIT_START_DISTANCE_M = 30.0
ORBIT_START_ELEVATION_RAD = math.radians(40.0)
#: Trail: a new point when the walker is this far (m) from the last one; at most this many points.
TRAIL_SPACING_M = 0.25
TRAIL_POINTS = 200
#: With ``--exit-after-script`` the window stays this long (s) after the script's last event,
#: so the last interpolation settles on screen.
SCRIPT_SETTLE_S = 1.0
#: While the window is minimised (0 x 0 framebuffer) each loop pass sleeps this long (s).
MINIMISED_IDLE_S = 0.05
#: Crowd members stand about this far apart (m, for a walker of radius 1 m: times its radius)
#: around the start ...
CROWD_SPACING_M = 3.0
#: ... or closer, to stay within this fraction of the surface's smaller half-extent ...
CROWD_REACH = 0.8
#: ... and none nearer to the walker than this (m, times the radius), so none stands between it and
#: the follow camera.
CROWD_CLEAR_RADIUS_M = 8.0


@dataclass
class ViewOptions:
    """What ``surfwalk view`` was asked for (the CLI's options, parsed)."""

    terrain: str = DEFAULT_TERRAIN
    terrain_options: dict[str, Any] = field(default_factory=dict)  # load_surface keywords
    # The user's motion options on top of a base (the terrain's scaled defaults); None: the base.
    motion: Callable[[MotionParams], MotionParams] | None = None
    camera: str = "spring"  # the follow camera: "spring" (SpringArmCamera) | "lecture"
    size: tuple[int, int] = DEFAULT_SIZE
    vsync: bool = True
    fps_cap: float = 0.0
    record: Path | None = None
    script: Script | None = None
    exit_after_script: bool = False
    crowd: int = 0
    max_frames: int | None = None
    max_seconds: float | None = None
    screenshot_dir: Path = Path(".")
    lod: bool = True
    # The lab (surfwalk.viewer.lab): compared modes (None: all), compare / plots on at the start,
    # side by side instead of overlaid, the simulated frame rate (0: the display's), a replay.
    compare_modes: list[tuple[str, bool]] | None = None
    compare: bool = False
    side_by_side: bool = False
    plots: bool = False
    sim_fps: float | str = 0.0
    replay: list[dict[str, Any]] | None = None
    start: tuple[float, float, float] | None = None  # None: the surface's default start
    base_params: MotionParams | None = None  # None: the terrain's scaled defaults


class FrameCap:
    """Sleeps so that frames start at most ``fps`` times per second (0: never sleeps).

    Frame start times advance by exactly one period, so the average rate is held even when single
    sleeps overshoot or a frame runs a little long; after a stall of more than a period the
    schedule restarts from now instead of racing to catch up.
    """

    def __init__(
        self, fps: float, clock: Clock, sleep: Callable[[float], None] = time.sleep
    ) -> None:
        if not (math.isfinite(fps) and fps >= 0.0):
            raise UsageError(f"--fps-cap: must be a number >= 0, got {fps}")
        self.fps = float(fps)
        self.clock = clock
        self._sleep = sleep
        self._deadline: float | None = None

    def start(self, t: float) -> None:
        """The first frame starts at time t (s); the schedule counts from there."""
        self._deadline = float(t)

    def wait(self) -> None:
        """Sleep until the next frame may start (call at the end of each frame)."""
        if self.fps <= 0.0:
            return
        period = 1.0 / self.fps
        now = self.clock.now()
        start = now if self._deadline is None else self._deadline  # when this frame could start
        nxt = start + period
        if now - nxt > period:  # more than a frame behind (a stall): restart the schedule
            nxt = now
        self._deadline = nxt
        if nxt > now:
            self._sleep(nxt - now)


class ScriptPlayer:
    """A key script's events, played from time ``t0`` (s) on the app's clock."""

    def __init__(self, script: Script, t0: float) -> None:
        self.script = script
        self.t0 = t0
        self._next = 0

    def due(self, t: float) -> Iterator[ScriptEvent]:
        """The events with t0 + event.t <= t not yet returned, with absolute times."""
        events = self.script.events
        while self._next < len(events) and self.t0 + events[self._next].t <= t:
            ev = events[self._next]
            self._next += 1
            yield ScriptEvent(self.t0 + ev.t, ev.kind, ev.action)

    @property
    def done_at(self) -> float:
        """Absolute time (s) of the script's end."""
        return self.t0 + self.script.duration


def screenshot_name(now: dt.datetime) -> str:
    """``surfwalk-YYYYmmdd-HHMMSS-ffff.png`` (ffff: ten-thousandths of a second)."""
    return f"surfwalk-{now:%Y%m%d-%H%M%S}-{now.microsecond // 100:04d}.png"


def mode_label(mode: str, per_frame: bool) -> str:
    """'linear, time-based' / 'exponential, frame-counted' / 'none'."""
    if mode == "none":
        return "none"
    return f"{mode}, {'frame-counted' if per_frame else 'time-based'}"


def next_mode(mode: str, per_frame: bool) -> tuple[str, bool]:
    """The (mode, per_frame) after this one in ``MODES`` (the M key); MODES[0] if not listed."""
    pairs = [(m, bool(p)) for m, p in MODES]
    try:
        i = pairs.index((mode, bool(per_frame)))
    except ValueError:
        return pairs[0]
    return pairs[(i + 1) % len(pairs)]


class App:
    """The running viewer: a window, a walker, the camera rig, the renderer and the HUD."""

    def __init__(
        self,
        window: Window,
        ctx: moderngl.Context,
        surface: Any,
        walker: Walker,
        options: ViewOptions,
        *,
        terrain_name: str,
        crowd: Crowd | None = None,
        scale: WalkerScale | None = None,
        params: MotionParams | None = None,
    ) -> None:
        self.window, self.ctx, self.surface, self.walker = window, ctx, surface, walker
        self.options, self.terrain_name, self.crowd = options, terrain_name, crowd
        self.scale = WalkerScale() if scale is None else scale
        self.clock = Clock()
        self._offset = 0.0  # app time = clock + offset (a replay runs on the recorded times)
        self.fps = FpsMeter()
        self.cap = FrameCap(options.fps_cap, self.clock)
        self.input = keys.Input(self.now)
        window.set_handler(self.input)
        self.rig = CameraRig(
            follow=follow_camera(options.camera, surface, self.scale),
            orbit=OrbitCamera(
                walker.position,
                self.scale.length(ORBIT_START_DISTANCE_M),
                walker.heading - math.pi,
                ORBIT_START_ELEVATION_RAD,
                surface=surface,
                clearance=self.scale.length(ORBIT_CLEARANCE_M),
            ),
        )
        self.renderer = Renderer(ctx, surface, lod=options.lod)
        self.ticker = None if crowd is None else CrowdTicker(crowd)
        if crowd is not None:  # compile the crowd's culling now, not in the first frame
            self.renderer.crowd.lod.warm_up()
        self.hud = Hud(ctx, scale=window.content_scale)
        self.params = MotionParams() if params is None else params
        self.start = default_start_of(surface) if options.start is None else options.start
        self.lab = LabView(
            ctx,
            surface,
            walker,
            self.params,
            pairs=options.compare_modes or list(MODES),
            compare=options.compare,
            side_by_side=options.side_by_side,
            plots=options.plots,
            sim_rate=options.sim_fps,
            scale=window.content_scale,
        )
        self.replay = None if options.replay is None else ReplayPlayer(options.replay)
        self._last_frame_t: float | None = None
        self.recorder = Recorder(options.record) if options.record else None
        self.script: ScriptPlayer | None = None
        self.sphere_radius = max(walker.height, 0.0) or 1.0
        self.trail: deque[Mat] = deque(maxlen=TRAIL_POINTS)
        self.show_help = False
        self.frame_index = 0
        self._fb_size = (0, 0)
        self._hud_t = -math.inf
        self._screenshot_wanted = False
        self._t_start = 0.0

    # -- the loop ----------------------------------------------------------------------------------

    def now(self) -> float:
        """The app's time (s): the clock's, shifted onto the recording's times in a replay."""
        return self.clock.now() + self._offset

    def run(self) -> int:
        """Show frames until Esc, the window's close button, or a --max-* / script limit; 0."""
        if self.replay is not None:
            self._offset = self.replay.t0 - self.clock.now()
        self._t_start = self.now()
        self.cap.start(self.clock.now())
        if self.options.script is not None:
            self.script = ScriptPlayer(self.options.script, self._t_start)
        try:
            while not self.window.should_close and not self._limit_reached():
                self.frame()
        finally:
            if self.ticker is not None:
                self.ticker.close()
            if self.recorder is not None:
                self.recorder.close()
            self.lab.release()
            self.hud.release()
            self.renderer.release()
        return 0

    def frame(self) -> None:
        """One frame: input → walker → camera → draw → HUD → record → swap → cap."""
        self.window.poll()  # glfw runs the input callbacks here, stamping each key with the clock
        got = self.input.drain()
        t, events, updates = self._frame_input(got.events)
        changed = self.apply(events, got)  # key events to the walker (with their own times)
        if self.ticker is not None:  # the crowd ticks while the frame goes on (crowd_tick)
            self.ticker.start(updates)
        for tu in updates:  # once at t, or the simulated frames due by t
            self.walker.update(tu)
            self.lab.update(tu)
        self.fps.tick(t)
        if self._last_frame_t is not None:
            self.lab.frame_done(t, t - self._last_frame_t)
        self._last_frame_t = t
        self._extend_trail()
        size = self.window.framebuffer_size  # pixels (HiDPI-aware); 0 x 0 when minimised
        view, proj, eye = self.camera(size, t)
        screenshot = None
        if size[0] > 0 and size[1] > 0:
            self.draw(view, proj, eye)
            self.lab.draw(view, proj, self.sphere_radius)
            self.lab.draw_plots(self.hud, t, self._fb_size)
            self.update_hud(t, force=changed)
            self.hud.draw(self._fb_size)
            if self._screenshot_wanted:
                screenshot = self.save_screenshot()
        else:
            time.sleep(MINIMISED_IDLE_S)  # nothing to show: don't spin
        if self.ticker is not None:
            self.ticker.wait()  # (the draw waited already, unless there was none)
        self._screenshot_wanted = False
        self.record(t, events, view, proj, eye, screenshot, updates)
        self.window.swap()
        self.frame_index += 1
        self.cap.wait()

    def _limit_reached(self) -> bool:
        o = self.options
        if o.max_frames is not None and self.frame_index >= o.max_frames:
            return True
        t = self.now() - self._t_start
        if o.max_seconds is not None and t >= o.max_seconds:
            return True
        if o.exit_after_script and self.replay is not None:
            return self.replay.done
        if o.exit_after_script and self.script is not None:
            return self.now() >= self.script.done_at + SCRIPT_SETTLE_S
        return False

    def _frame_input(
        self, live: list[keys.KeyEvent]
    ) -> tuple[float, list[keys.KeyEvent], list[float]]:
        """(frame time, events, walker update times): live, or the next recorded frame."""
        if self.replay is None or self.replay.done:
            t = self.now()
            return t, [*self._script_events(t), *live], self.lab.sim.times(t)
        frame = self.replay.next_frame()
        t = float(frame["t"])
        wait = t - self.now()  # the recorded pace
        if wait > 0.0:
            time.sleep(wait)
        if self.replay.done:  # live time goes on from the last recorded frame
            self._offset = t - self.clock.now()
        # Live keys during a replay: only the one-shot commands, at the frame's time.
        one_shot = [
            keys.KeyEvent(t, e.command, e.kind, e.key)
            for e in live
            if e.command not in keys.HELD_COMMANDS
        ]
        return t, [*frame_events(frame), *one_shot], frame_updates(frame)

    def _script_events(self, t: float) -> list[keys.KeyEvent]:
        if self.script is None:
            return []
        return [
            keys.KeyEvent(ev.t, ev.action, ev.kind, f"script:{ev.action}")
            for ev in self.script.due(t)
        ]

    # -- input → commands ---------------------------------------------------------------------------

    def apply(self, events: Sequence[keys.KeyEvent], got: keys.FrameInput) -> bool:
        """Carry out the commands and mouse motion; True if anything the HUD shows changed."""
        w = self.walker
        for ev in events:
            if ev.command in keys.HELD_COMMANDS:
                for member in self._walkers():
                    if ev.kind == "press":
                        member.press(ev.command, ev.t)
                    else:
                        member.release(ev.command, ev.t)
            elif ev.command == keys.TOGGLE_INTERPOLATION:
                interpolating = not w.interpolating
                for member in self._walkers():
                    member.interpolating = interpolating
            elif ev.command == keys.CYCLE_MODE:
                mode, per_frame = next_mode(w.mode, w.per_frame)
                for member in self._walkers():
                    member.mode, member.per_frame = mode, per_frame
            elif ev.command == keys.TOGGLE_CAMERA:
                if self.rig.toggle() == "orbit":
                    self.rig.orbit.target = w.position
                else:
                    self._reset_follow()
            elif ev.command == keys.TOGGLE_COMPARE:
                self.lab.toggle_compare()
            elif ev.command == keys.TOGGLE_PLOTS:
                self.lab.toggle_plots()
            elif ev.command in (keys.SIM_SLOWER, keys.SIM_FASTER):
                self.lab.sim.step(1 if ev.command == keys.SIM_FASTER else -1)
            elif ev.command == keys.TOGGLE_VSYNC:
                self.window.vsync = not self.window.vsync
            elif ev.command == keys.TOGGLE_HELP:
                self.show_help = not self.show_help
            elif ev.command == keys.SCREENSHOT:
                self._screenshot_wanted = True
            elif ev.command == keys.RESET:
                for member in self._walkers():
                    member.reset()
                self.lab.reset()
                self._reset_follow()
                self.trail.clear()
            elif ev.command == keys.QUIT:
                self.window.request_close()
        self._mouse(got)
        return bool(events)

    def _reset_follow(self) -> None:
        """A spring arm starts afresh (no swoop from where it was)."""
        if isinstance(self.rig.follow, SpringArmCamera):
            self.rig.follow.reset()

    def _walkers(self) -> list[Any]:
        """The walker, the crowd and the compared walkers (all driven by the same keys)."""
        crowd = [] if self.crowd is None else [self.crowd]
        return [self.walker, *crowd, *self.lab.walkers()]

    def _mouse(self, got: keys.FrameInput) -> None:
        if self.rig.active != "orbit":
            return
        orbit = self.rig.orbit
        dx, dy = got.orbit_px
        if dx or dy:
            orbit.orbit(-dx * ORBIT_RAD_PER_PX, dy * ORBIT_RAD_PER_PX)
        px, py = got.pan_px
        if px or py:
            # The picture moves with the cursor: the visible height at the target's distance is
            # 2·tan(fovy/2)·distance, spread over the window's height in screen coordinates.
            _, height = self.window.window_size
            per_px = 2.0 / self._projection()[1, 1] / max(height, 1)
            orbit.pan(-px * per_px, py * per_px)
        if got.scroll:
            orbit.zoom(ZOOM_PER_STEP**got.scroll)

    # -- camera and drawing ------------------------------------------------------------------------

    def _projection(self) -> Mat:
        """The renderer's perspective for the framebuffer's aspect (the window's until known)."""
        w, h = self._fb_size if self._fb_size[1] > 0 else self.options.size
        return np.asarray(self.renderer.projection(w, h), dtype=np.float64)

    def camera(self, size: tuple[int, int], t: float) -> tuple[Mat, Mat, Mat]:
        """(view, projection, eye) for a framebuffer of ``size`` pixels (its aspect is kept)."""
        if size != self._fb_size and size[0] > 0 and size[1] > 0:
            self._fb_size = size
            self.renderer.resize(*size)
        view = self.rig.view_matrix(self.walker.model_matrix, t)
        eye = pose.invert_rigid(view)[:3, 3]
        return view, self._projection(), eye

    def _extend_trail(self) -> None:
        p = self.walker.position
        if not self.trail or math.dist(p, self.trail[-1]) >= TRAIL_SPACING_M:
            self.trail.append(p)

    def draw(self, view: Mat, proj: Mat, eye: Mat) -> None:
        """The scene: terrain, walker, ghost of the target while interpolating, trail, crowd."""
        w = self.walker
        comparing = self.lab.compare is not None  # the compared walkers stand in for it
        self.renderer.draw(
            view,
            proj,
            model=w.model_matrix,
            target=None if w.settled or comparing else w.target_matrix,
            trail=np.array(self.trail) if len(self.trail) >= 2 else None,
            sphere_radius=0.0 if comparing else self.sphere_radius,
            crowd_source=None if self.ticker is None else self.ticker.result,
            eye=eye,
        )

    def hud_lines(self) -> list[str]:
        """The HUD's text: fps, mode, interpolation, vsync, camera, pose, ground, status."""
        w = self.walker
        x, y, z = w.position
        ground = w.ground
        cap = f" (cap {self.options.fps_cap:g})" if self.options.fps_cap > 0 else ""
        fps = self.fps.fps
        frame_ms = f"{1000.0 / fps:5.1f} ms" if fps > 0.0 else "  -  ms"
        lines = [
            f"fps       {fps:6.1f}  ({frame_ms} per frame)",
            f"terrain   {self.terrain_name}{self._triangles_label()}",
            f"mode      {mode_label(w.mode, w.per_frame)}",
            f"interp    {'on' if w.interpolating else 'off'}",
            f"vsync     {'on' if self.window.vsync else 'off'}{cap}",
            f"camera    {self._camera_label()}",
            f"position  {x:8.2f} {y:8.2f} {z:8.2f} m",
            f"heading   {math.degrees(w.heading):6.1f} deg",
        ]
        if ground is None:
            lines.append("ground    none")
        else:
            lines.append(f"ground    {w.height_over_ground:5.2f} m over triangle {ground.face}")
        if self.crowd is not None:
            lines.append(f"crowd     {len(self.crowd):,} walkers")
            lines.append(f"drawn     {self.renderer.stats.crowd_text()}")
        lines.append(f"status    {w.status}")
        lines.append(self.lab.hud_line(fps))
        lines.append("H / F1    help")
        return lines

    def _camera_label(self) -> str:
        if self.rig.active == "orbit":
            return "orbit"
        return f"follow ({self.options.camera})"

    def _triangles_label(self) -> str:
        return f", {self.renderer.stats.triangles:,} triangles drawn"

    def update_hud(self, t: float, *, force: bool) -> None:
        """Rebuild the HUD's text (at most every HUD_REFRESH_S unless ``force``)."""
        if force or t - self._hud_t >= HUD_REFRESH_S:
            self.hud.set_status(self.hud_lines())
            self.hud.set_lab(self.lab.hud_rows())
            self._hud_t = t
        self.hud.set_help(keys.help_lines() if self.show_help else None)

    def save_screenshot(self) -> Path | None:
        """Write the frame just drawn (scene and HUD) as a PNG; print and return its path.

        A screenshot that cannot be written is a one-line warning (None), not the session's end.
        """
        fw, fh = self._fb_size
        data = self.ctx.screen.read(viewport=(0, 0, fw, fh), components=3, alignment=1)
        image = Image.frombytes("RGB", (fw, fh), data).transpose(Image.Transpose.FLIP_TOP_BOTTOM)
        directory = self.options.screenshot_dir
        try:
            directory.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            warnings.warn(
                f"screenshot: cannot make {directory}: {exc.strerror or exc}", stacklevel=1
            )
            return None
        path = directory / screenshot_name(dt.datetime.now())
        n = 1
        while path.exists():
            path = directory / f"{path.stem.rsplit('~', 1)[0]}~{n}.png"
            n += 1
        try:
            atomic_write(path, image.save, label="screenshot")
        except OutputError as exc:
            warnings.warn(str(exc), stacklevel=1)
            return None
        print(f"screenshot: {path}", flush=True)
        return path

    def record(
        self,
        t: float,
        events: Sequence[keys.KeyEvent],
        view: Mat,
        proj: Mat,
        eye: Mat,
        screenshot: Path | None,
        updates: Sequence[float] = (),
    ) -> None:
        """One line of --record (see surfwalk.viewer.record for the fields)."""
        if self.recorder is None:
            return
        w = self.walker
        ground = w.ground
        session: dict[str, Any] = {}
        if self.frame_index == 0:
            session = {"start": self.start, **session_fields(self.options.terrain, w.params)}
        self.recorder.write(
            {
                **session,
                "updates": list(updates),
                **self.lab.record_fields(),
                "frame": self.frame_index,
                "t": t,
                "position": w.position,
                "orientation": w.orientation,
                "target_position": w.target_position,
                "target_orientation": w.target_orientation,
                "mode": w.mode,
                "per_frame": w.per_frame,
                "interpolating": w.interpolating,
                "camera": self.rig.active,
                "fps": self.fps.fps,
                "vsync": self.window.vsync,
                "fps_cap": self.options.fps_cap,
                "keys_down": sorted(w.actions_down),
                "events": [
                    {"t": e.t, "command": e.command, "kind": e.kind, "key": e.key} for e in events
                ],
                "height_over_ground": None if ground is None else w.height_over_ground,
                "face": None if ground is None else int(ground.face),
                "status": w.status,
                "view": view,
                "proj": proj,
                "eye": eye,
                "viewport": list(self._fb_size),
                "sphere_radius": self.sphere_radius,
                "help": self.show_help,
                "screenshot": None if screenshot is None else str(screenshot),
                "crowd": 0 if self.crowd is None else len(self.crowd),
                "crowd_levels": self.renderer.stats.crowd_levels,
                "crowd_mean_position": (
                    None if self.crowd is None else mean_row(self.crowd.positions)
                ),
            }
        )


def mean_row(a: NDArray[np.float64]) -> NDArray[np.float64]:
    """The mean of the rows of ``a`` (n, k), n > 0, as one matrix-vector product: a Crowd's
    positions are columns of a wider array, whose ``mean(axis=0)`` took 10 ms a frame for 100,000
    walkers under load, the product 1.6 ms."""
    return np.ones(len(a)) @ a / len(a)


def terrain_label(arg: str) -> str:
    """The terrain's name for the title: a built-in name as given, a file by its name."""
    return Path(arg).name if ("/" in arg or "." in arg) else arg


def crowd_starts(
    surface: Any, centre: tuple[float, float], heading: float, n: int, radius: float = 1.0
) -> Mat:
    """(m, 3) starts (x, y, heading) of up to ``n`` crowd members around ``centre``, on ground.

    A sunflower spiral (radius ∝ sqrt(k), golden-angle turns: even spacing, one member per
    π·spacing² of area) outside CROWD_CLEAR_RADIUS_M, CROWD_SPACING_M apart (both times the
    walkers' ``radius`` in m, so that bigger walkers do not overlap), or closer so it stays within
    CROWD_REACH of the surface's smaller half-extent; members that would stand where there is no
    ground are left out. All face ``heading``.
    """
    (bx0, by0, _), (bx1, by1, _) = surface.bounds
    reach = CROWD_REACH * 0.5 * min(bx1 - bx0, by1 - by0)
    clear = min(CROWD_CLEAR_RADIUS_M * radius, 0.5 * reach)
    # r_k = spacing·sqrt(k + k0): k0 members' worth of area is left empty inside ``clear``.
    spacing = min(CROWD_SPACING_M * radius, math.sqrt((reach**2 - clear**2) / n))
    k0 = (clear / spacing) ** 2
    k = np.arange(n, dtype=np.float64)
    r = spacing * np.sqrt(k + k0)
    angle = k * math.pi * (3.0 - math.sqrt(5.0))
    xy = np.column_stack((centre[0] + r * np.cos(angle), centre[1] + r * np.sin(angle)))
    _, _, face = surface.ground_batch(xy, None)
    xy = xy[face >= 0]
    return np.column_stack((xy, np.full(len(xy), heading)))


def motion_params(options: ViewOptions, walker_scale: WalkerScale) -> MotionParams:
    """The walker's options: the terrain's scaled defaults, then what the user asked for."""
    base = options.base_params or scaled_params(MotionParams(), walker_scale)
    return base if options.motion is None else options.motion(base)


def follow_camera(kind: str, surface: Any, scale: WalkerScale) -> FollowCamera | SpringArmCamera:
    """The follow camera ``kind`` ("spring" | "lecture") at this walker scale."""
    lengths = scale.camera()
    if kind == "lecture":
        return FollowCamera(
            look_at(
                (-lengths["arm"], 0.0, lengths["height"]),
                (lengths["look_ahead"], 0.0, 0.0),
                (0.0, 0.0, 1.0),
            )
        )
    if kind != "spring":
        raise UsageError(f"--camera: expected spring or lecture, got {kind!r}")
    return SpringArmCamera(surface, **lengths)


def make_crowd(
    surface: Any, walker: Walker, options: ViewOptions, params: MotionParams
) -> Crowd | None:
    """``options.crowd`` walkers in a Crowd around the walker's start (None for 0); a crowd that
    does not fit in memory is refused first (``surfwalk.motion.crowd_memory``)."""
    if options.crowd <= 0:
        return None
    # the rule of ``surfwalk drive --crowd``, before the starts are even laid out
    check_crowd_memory(surface, options.crowd, params, options.terrain_options.get("max_memory"))
    x, y, _ = walker.position
    starts = crowd_starts(surface, (x, y), walker.heading, options.crowd, params.height)
    if len(starts) == 0:
        raise UsageError(f"--crowd {options.crowd}: no ground around the start for a crowd")
    return Crowd(surface, starts, params=params)


def run_view(options: ViewOptions) -> int:
    """Open the window on ``options.terrain`` and run until Esc; the exit status (0)."""
    surface = resolve_terrain(options.terrain, **options.terrain_options)
    scale = suggested_scale(surface, options.terrain)
    params = motion_params(options, scale)
    walker = Walker(surface, start=options.start, params=params)
    crowd = make_crowd(surface, walker, options, params)
    name = terrain_label(options.terrain)
    with Window(f"surfwalk — {name}", options.size, vsync=options.vsync) as window:
        ctx = gl.window_context()
        app = App(
            window,
            ctx,
            surface,
            walker,
            options,
            terrain_name=name,
            crowd=crowd,
            scale=scale,
            params=params,
        )
        return app.run()
