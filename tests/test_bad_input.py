"""The audit's bad inputs (issue 9) through the real command line, each in its own process.

Every case must end with exit status 2, exactly one line on stderr naming the argument or file
and what is wrong, no traceback, and nothing changed outside --out (and inside it, every file
that was there before is still there, unchanged, with no temporary file left behind).
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import re
import signal
import subprocess
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from cli_fork import Run, run_cli

REPO = Path(__file__).resolve().parents[1]
#: Seconds before a case that blocks (the FIFO of old) fails instead of hanging the suite.
CASE_TIMEOUT_S = 120
PREVIOUS_CSV = "t,x\n0.0,1.0\n"  # a previous run's output, which every failure must keep

Entry = tuple[str, ...]


def _env() -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k != "DISPLAY"}
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(REPO / "src"), env.get("PYTHONPATH")]))
    return env


def surfwalk(
    cwd: Path, *args: str, prefix: tuple[str, ...] = ()
) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [*prefix, sys.executable, "-m", "surfwalk", *args],
        cwd=cwd,
        env=_env(),
        capture_output=True,
        text=True,
        timeout=CASE_TIMEOUT_S,
    )


def _tree(root: Path) -> dict[str, Entry]:
    """Every path under ``root`` (links not followed) with its kind and content digest."""
    out: dict[str, Entry] = {}
    for dirpath, dirnames, filenames in os.walk(root):
        for name in dirnames + filenames:
            p = Path(dirpath) / name
            rel = str(p.relative_to(root))
            if p.is_symlink():
                out[rel] = ("link", os.readlink(p))
            elif p.is_dir():
                out[rel] = ("dir", oct(p.stat().st_mode & 0o777))
            elif p.is_file():
                out[rel] = ("file", hashlib.sha256(p.read_bytes()).hexdigest())
            else:
                out[rel] = ("other",)
    return out


def assert_one_line_error(run: Run | subprocess.CompletedProcess[str], words: list[str]) -> None:
    assert "Traceback" not in run.stderr, run.stderr
    lines = run.stderr.splitlines()
    assert len(lines) == 1, run.stderr
    assert run.returncode == 2, run.stderr
    assert lines[0].startswith("surfwalk"), lines[0]
    assert " error: " in lines[0]
    for word in words:
        assert word in lines[0], (word, lines[0])


def assert_nothing_else_touched(before: dict[str, Entry], after: dict[str, Entry]) -> None:
    """Everything that was there is unchanged; new entries only inside out/ and none hidden."""
    changed = {k: (v, after.get(k)) for k, v in before.items() if after.get(k) != v}
    assert not changed, changed
    new = sorted(set(after) - set(before))
    assert all(k == "out" or k.startswith("out/") for k in new), new
    assert not [k for k in new if Path(k).name.startswith(".")], new


@dataclass(frozen=True)
class Case:
    """A command line, the files it needs (made by ``setup`` in the case's folder), the words."""

    args: tuple[str, ...]
    words: tuple[str, ...]
    setup: Callable[[Path], None] | None = None


def _previous_out(tmp: Path) -> Path:
    out = tmp / "out"
    out.mkdir()
    (out / "trajectory.csv").write_text(PREVIOUS_CSV)
    return out


def _link_at_csv(tmp: Path) -> None:
    (tmp / "precious.csv").write_text("not yours\n")
    out = tmp / "out"
    out.mkdir()
    (out / "trajectory.csv").symlink_to(tmp / "precious.csv")


def _dir_at(name: str) -> Callable[[Path], None]:
    def setup(tmp: Path) -> None:
        out = _previous_out(tmp)
        if name == "trajectory.csv":
            (out / name).unlink()
        (out / name).mkdir()
        (out / name / "kept.txt").write_text("kept")

    return setup


def _file_at_frames(tmp: Path) -> None:
    (_previous_out(tmp) / "frames").write_text("a file where frames/ would go")


def _fifo(tmp: Path) -> None:
    os.mkfifo(tmp / "keys.fifo")


def _heightmap(tmp: Path) -> None:
    np.save(tmp / "hm.npy", np.arange(16.0).reshape(4, 4))


def _triangle(tmp: Path) -> None:
    (tmp / "tri.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")


def _gltf_with_buffer(uri: str) -> Callable[[Path], None]:
    """models/model.gltf whose one buffer is ``uri``; secret.bin outside models/ would parse."""

    def setup(tmp: Path) -> None:
        (tmp / "secret.bin").write_bytes(np.array([0, 0, 0, 1, 0, 0, 0, 0, -1], "<f4").tobytes())
        (tmp / "models").mkdir()
        (tmp / "models" / "outside.bin").symlink_to(tmp / "secret.bin")
        accessor = {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                    "min": [0, 0, -1], "max": [1, 0, 0]}  # fmt: skip
        doc = {
            "asset": {"version": "2.0"},
            "scenes": [{"nodes": [0]}],
            "nodes": [{"mesh": 0}],
            "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
            "buffers": [{"uri": uri, "byteLength": 36}],
            "bufferViews": [{"buffer": 0, "byteLength": 36}],
            "accessors": [accessor],
        }
        (tmp / "models" / "model.gltf").write_text(json.dumps(doc))

    return setup


def _link_to_precious(name: str) -> Callable[[Path], None]:
    def setup(tmp: Path) -> None:
        (tmp / "precious.csv").write_text("not yours\n")
        (tmp / name).symlink_to(tmp / "precious.csv")

    return setup


def _fifo_at(name: str) -> Callable[[Path], None]:
    return lambda tmp: os.mkfifo(tmp / name)


def _dir_named(name: str) -> Callable[[Path], None]:
    return lambda tmp: (tmp / name).mkdir()


def _bytes_at(name: str, data: bytes) -> Callable[[Path], None]:
    return lambda tmp: (tmp / name).write_bytes(data)


#: A record line as the viewer writes it (the fields a replay reads).
RECORD_LINE = {"t": 0.0, "events": [], "mode": "linear", "per_frame": False,
               "interpolating": True, "position": [0.0, 0.0, 1.0]}  # fmt: skip


def _record_with(line: int = 2, replace: bool = False, **fields: object) -> Callable[[Path], None]:
    """A two-line record whose line ``line`` has ``fields`` (only ``t`` if ``replace``); the
    file is named after the first field's name (ev.jsonl, start.jsonl, ...)."""
    names = {"events": "ev", "start": "start", "params": "params", "t": "nan"}
    name = "t.jsonl" if replace else names[next(iter(fields))] + ".jsonl"

    def setup(tmp: Path) -> None:
        lines = [dict(RECORD_LINE), {**RECORD_LINE, "t": 0.1}]
        lines[line - 1] = {"t": 0.1} if replace else {**lines[line - 1], **fields}
        (tmp / name).write_text("".join(json.dumps(x) + "\n" for x in lines))

    return setup


def _record_of(frames: int) -> Callable[[Path], None]:
    """rec.jsonl: ``frames`` record lines at 60 fps (some 125 B each)."""
    lines = [{**RECORD_LINE, "t": i / 60.0} for i in range(frames)]
    return lambda tmp: (tmp / "rec.jsonl").write_text("".join(json.dumps(x) + "\n" for x in lines))


def _empty(name: str) -> Callable[[Path], None]:
    return lambda tmp: (tmp / name).write_bytes(b"")


DRIVE = ("drive", "--out", "out", "--no-plot", "--quiet")
#: A day of frames, --max-frames raised past them, a 2 GB memory limit (the fps is the case's).
A_DAY_IN_2_GB = ("--duration", "86400", "--max-frames", "100000000", "--max-memory", "2")
OUTSIDE = ("model.gltf", "outside the file's folder")

CASES: dict[str, Case] = {
    # 1. glTF reads only its own folder (the surface engineer's fix)
    "glTF buffer /etc/passwd": Case(
        ("info", "models/model.gltf"), (*OUTSIDE, "/etc/passwd"), _gltf_with_buffer("/etc/passwd")
    ),
    "glTF buffer ../secret.bin": Case(
        (*DRIVE, "--terrain", "models/model.gltf"), OUTSIDE, _gltf_with_buffer("../secret.bin")
    ),
    "glTF buffer file://": Case(
        ("info", "models/model.gltf"), OUTSIDE, _gltf_with_buffer("file:///etc/passwd")
    ),
    "glTF buffer through a symlink out": Case(
        ("info", "models/model.gltf"), OUTSIDE, _gltf_with_buffer("outside.bin")
    ),
    # 11. messages that name the file
    "an empty .gltf": Case(
        ("info", "model.gltf"), ("model.gltf", "empty file"), _empty("model.gltf")
    ),
    # 2. outputs
    "symlink at trajectory.csv": Case(
        DRIVE, ("trajectory.csv", "symbolic link", "remove it"), _link_at_csv
    ),
    "directory at trajectory.csv": Case(
        DRIVE, ("trajectory.csv", "is a directory"), _dir_at("trajectory.csv")
    ),
    "directory at trajectory.png": Case(
        ("drive", "--out", "out", "--quiet"),
        ("trajectory.png", "is a directory"),
        _dir_at("trajectory.png"),
    ),
    "directory at crowd.npz": Case(
        (*DRIVE, "--crowd", "10"), ("crowd.npz", "is a directory"), _dir_at("crowd.npz")
    ),
    "a file at frames/": Case(
        (*DRIVE, "--frames"), ("--frames", "not a directory"), _file_at_frames
    ),
    # 4. crowd memory
    "--crowd 100000000": Case(
        (*DRIVE, "--crowd", "100000000"),
        ("--crowd 100000000", "GB of memory", "of the memory available now", "--max-memory GB"),
    ),
    "--crowd 10000000 with 2 GB": Case(
        (*DRIVE, "--crowd", "10000000", "--max-memory", "2"),
        ("--crowd 10000000", "more than 2 GB (the --max-memory limit)", "fewer walkers"),
    ),
    # 5. rates
    "--event-rate 1e9": Case(
        (*DRIVE, "--event-rate", "1e9"), ("--event-rate 1e9: must be in (0, 1000] Hz",)
    ),
    "--fps 1e6": Case((*DRIVE, "--fps", "1e6"), ("--fps", "at most 1000 Hz")),
    "--fps 1000 for a day": Case(
        (*DRIVE, "--fps", "1000", "--duration", "86400"),
        ("86,400,001 frames", "limit 1,000,000", "--max-frames"),
    ),
    # 6. scripts
    "--script @FIFO": Case(
        (*DRIVE, "--script", "@keys.fifo"), ("keys.fifo", "not a regular file"), _fifo
    ),
    "--script @/dev/zero": Case((*DRIVE, "--script", "@/dev/zero"), ("not a regular file",)),
    "--script 'w 1e12s'": Case((*DRIVE, "--script", "w 1e12s"), ("item 1", "at most 86400 s")),
    "--duration 1e12": Case((*DRIVE, "--duration", "1e12"), ("--duration", "at most 86400 s")),
    # 9. huge values
    "--height 1e308": Case((*DRIVE, "--height", "1e308"), ("--height 1e308", "1e+09] m")),
    "--step 1e300": Case((*DRIVE, "--step", "1e300"), ("--step 1e300", "1e+09] m")),
    # leftovers: motion options said in the flag's words and unit; meaningless signs and sizes
    "--max-slope-deg 95": Case(
        (*DRIVE, "--max-slope-deg", "95"), ("--max-slope-deg 95: must be in (0, 90] deg",)
    ),
    "view --turn-deg -10": Case(
        ("view", "--turn-deg", "-10"), ("--turn-deg -10: must be in (0, 180] deg",)
    ),
    "--step 0": Case((*DRIVE, "--step", "0"), ("--step 0: must be in (0, 1e+09] m",)),
    "--step -0.5": Case((*DRIVE, "--step", "-0.5"), ("--step -0.5: must be in (0, 1e+09] m",)),
    "view --step -1": Case(("view", "--step", "-1"), ("--step -1: must be in (0",)),
    "--turn-deg 0": Case((*DRIVE, "--turn-deg", "0"), ("--turn-deg 0: must be in (0, 180] deg",)),
    "--height -1": Case((*DRIVE, "--height", "-1"), ("--height -1: must be in (0, 1e+09] m",)),
    "--radius 1e300": Case((*DRIVE, "--radius", "1e300"), ("--radius 1e300: must be in [0",)),
    "--assumed-fps 5e-324 (NaN poses)": Case(
        (*DRIVE, "--per-frame", "--assumed-fps", "5e-324"),
        ("--assumed-fps 5e-324: must be in [1, 1000] Hz",),
    ),
    "--event-tolerance 1e9 (16x too far)": Case(
        (*DRIVE, "--event-tolerance", "1e9"), ("--event-tolerance 1e9: must be in [0, 0.001] s",)
    ),
    # leftovers: one record reader for both replays, one strictness, the file and line named
    **{
        f"{cmd} --replay {label}": Case(
            (*args, "--replay", name), (f"--replay {name}: ", *words), setup
        )
        for cmd, args in (("drive", DRIVE), ("view", ("view",)))
        for label, name, words, setup in (
            ("FIFO", "rec.fifo", ("not a regular file",), _fifo_at("rec.fifo")),
            ("/dev/zero", "/dev/zero", ("not a regular file",), None),
            ("a directory", "recs", ("not a regular file",), _dir_named("recs")),
            ("binary", "bin.jsonl", ("not UTF-8 text",), _bytes_at("bin.jsonl", b"\xff\xfe{")),
            (
                "event without t",
                "ev.jsonl",
                ("line 2: event 1 must be",),
                _record_with(events=[{"command": "forward"}]),
            ),
            (
                "start 'abc'",
                "start.jsonl",
                ("line 1: start must be three finite numbers",),
                _record_with(start="abc", line=1),
            ),
            (
                "params step -1",
                "params.jsonl",
                ("line 1: params: step: must be in (0",),
                _record_with(params={"step": -1}, line=1),
            ),
            (
                "a frame of {t} only",
                "t.jsonl",
                ("line 2: no events, mode",),
                _record_with(replace=True),
            ),
            (
                "t NaN",
                "nan.jsonl",
                ("line 2: frame time t nan is not a finite number",),
                _record_with(t=math.nan),
            ),
        )
    },
    # leftovers: view's crowd and outputs, refused before a terrain is loaded or a window opened
    "view --crowd 100000000": Case(
        ("view", "--crowd", "100000000"),
        ("--crowd 100000000", "GB of memory", "of the memory available now", "--max-memory GB"),
    ),
    "view --crowd 10000000 with 2 GB": Case(
        ("view", "--crowd", "10000000", "--max-memory", "2"),
        ("--crowd 10000000", "more than 2 GB (the --max-memory limit)", "fewer walkers"),
    ),
    **{
        f"view --record at {label}": Case(
            ("view", "--terrain", "missing.obj", "--record", name),
            (f"--record {name}", *words),
            setup,
        )
        for label, name, words, setup in (
            ("a symlink", "rec.jsonl", ("symbolic link",), _link_to_precious("rec.jsonl")),
            ("a directory", "recs", ("is a directory",), _dir_named("recs")),
            ("a FIFO", "rec.fifo", ("not a regular file",), _fifo_at("rec.fifo")),
            ("/dev/null", "/dev/null", ("not a regular file",), None),
            (
                "a symlinked .partial",
                "r.jsonl",
                (".partial", "symbolic link"),
                _link_to_precious("r.jsonl.partial"),
            ),
            ("a missing folder", "no/r.jsonl", ("no such directory no",), None),
        )
    },
    "view --screenshot-dir a file": Case(
        ("view", "--terrain", "missing.obj", "--screenshot-dir", "tri.obj"),
        ("--screenshot-dir tri.obj", "not a directory"),
        _triangle,
    ),
    "view --screenshot-dir ''": Case(
        ("view", "--terrain", "missing.obj", "--screenshot-dir", ""), ("--screenshot-dir", "empty")
    ),
    # leftovers: the audit of every option (silent defaults, names, second lines)
    "drive --terrain '' (was hills)": Case((*DRIVE, "--terrain", ""), ("--terrain ''", "empty")),
    "info ''": Case(("info", ""), ("PATH|NAME ''", "empty")),
    "drive --out '' (wrote into .)": Case(
        ("drive", "--out", "", "--no-plot", "--quiet"), ("--out", "empty folder name")
    ),
    "--sim-fps 1e9 names --sim-fps": Case(
        ("drive", "--out", "out", "--quiet", "--sim-fps", "1e9"), ("--sim-fps: must be at most",)
    ),
    "--z-scale 1e308 (a warning line too)": Case(
        (*DRIVE, "--terrain", "hm.npy", "--z-scale", "1e308"), ("hm.npy", "overflows"), _heightmap
    ),
    "--frame-size 1x1 (view's rule)": Case(
        (*DRIVE, "--frames", "--frame-size", "1x1"), ("--frame-size", "at least 16")
    ),
    "--start 0,0,1e308 (a heading of no digits)": Case(
        (*DRIVE, "--start", "0,0,1e308"), ("--start '0,0,1e308'", "within ±360 degrees")
    ),
    "view --fps-cap 1e-300 (slept for ever)": Case(
        ("view", "--fps-cap", "1e-300"), ("--fps-cap", "0 (uncapped) or at least 1")
    ),
    "--max-frames raised past the memory": Case(
        (*DRIVE, "--fps", "1000", *A_DAY_IN_2_GB),
        (
            "86,400,001 frames",
            "more than 2 GB (the --max-memory limit)",
            "lower --fps or --duration",
        ),
    ),
    # leftovers of the leftovers: stated ranges, no silent clamping, one limit on every path
    "--fps 1e-300 (a frame or two)": Case(
        (*DRIVE, "--fps", "1e-300"), ("--fps", "must be at least 1 Hz", "1e-300")
    ),
    "--walkable 0:HUGE (clamped to the faces)": Case(
        (*DRIVE, "--terrain", "tri.obj", "--walkable", "0:99999999"),
        ("tri.obj", "--walkable", "'0:99999999'", "goes past the end", "has 1 face"),
        _triangle,
    ),
    "info --walkable -5: (clamped to the faces)": Case(
        ("info", "tri.obj", "--walkable=-5:"), ("--walkable", "'-5:'", "has 1 face"), _triangle
    ),
    "--sim-fps 30,60,30.0 (a rate twice)": Case(
        ("drive", "--out", "out", "--quiet", "--sim-fps", "30,60,30.0"),
        ("--sim-fps '30,60,30.0'", "30 given more than once"),
    ),
    "--compare with --max-frames raised past the memory": Case(
        (*DRIVE, "--compare", "--fps", "1000", *A_DAY_IN_2_GB),
        ("86,400,001 frames × 5 modes", "more than 2 GB (the --max-memory limit)"),
    ),
    "--sim-fps with --max-frames raised past the memory": Case(
        ("drive", "--out", "out", "--quiet", "--sim-fps", "30,1000", *A_DAY_IN_2_GB),
        ("at 1000 fps: 86,400,001 frames", "more than 2 GB (the --max-memory limit)"),
    ),
    # 100 frames x 5 modes x 400 B = 0.2 MB of trajectories; the record itself plans 6 x 12.5 KB
    "--replay --compare past the memory": Case(
        (*DRIVE, "--replay", "rec.jsonl", "--compare", "--max-memory", "0.0001"),
        ("--replay rec.jsonl: 100 frames × 5 modes", "(the --max-memory limit)"),
        _record_of(100),
    ),
    "--replay past --max-frames": Case(
        (*DRIVE, "--replay", "rec.jsonl", "--max-frames", "50"),
        ("--replay rec.jsonl: 100 frames", "more than the limit 50", "raise --max-frames"),
        _record_of(100),
    ),
    # 10. options that do not apply
    "info --z-scale 0": Case(
        ("info", "hm.npy", "--z-scale", "0"), ("--z-scale", "non-zero"), _heightmap
    ),
    "drive hills --cell-size 5": Case(
        (*DRIVE, "--terrain", "hills", "--cell-size", "5"),
        ("--cell-size", "not the built-in terrain 'hills'"),
    ),
    "info hills --z-scale 2": Case(
        ("info", "hills", "--z-scale", "2"), ("--z-scale", "not the built-in terrain 'hills'")
    ),
    "view hills --origin 1 2": Case(
        ("view", "--terrain", "hills", "--origin", "1", "2"),
        ("--origin", "not the built-in terrain 'hills'"),
    ),
    "mesh --cell-size 5": Case(
        (*DRIVE, "--terrain", "tri.obj", "--cell-size", "5"), ("tri.obj", "cell_size"), _triangle
    ),
    "heightmap --up y": Case(
        (*DRIVE, "--terrain", "hm.npy", "--up", "y"),
        ("hm.npy", "up applies to mesh files"),
        _heightmap,
    ),
    # 11. messages
    "view --size 100000x100000": Case(
        ("view", "--size", "100000x100000"), ("--size", "at most 16384")
    ),
    "drive --frame-size 100000x100000": Case(
        (*DRIVE, "--frames", "--frame-size", "100000x100000"), ("--frame-size", "at most 16384")
    ),
    "an unknown option": Case((*DRIVE, "--no-such-option"), ("--no-such-option", "--help")),
}


@dataclass(frozen=True)
class Outcome:
    """A case's run and its folder's tree before and after."""

    run: Run
    before: dict[str, Entry]
    after: dict[str, Entry]


@pytest.fixture(scope="module")
def outcomes(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Outcome]:
    """Every case of CASES run once, each in its own folder and its own process (cli_fork)."""
    folders = {name: tmp_path_factory.mktemp("case") for name in CASES}
    for name, folder in folders.items():
        if CASES[name].setup is not None:
            CASES[name].setup(folder)  # type: ignore[misc]
    before = {name: _tree(folder) for name, folder in folders.items()}
    runs = run_cli([(folders[n], CASES[n].args) for n in CASES], _env(), CASE_TIMEOUT_S)
    return {
        name: Outcome(run, before[name], _tree(folders[name]))
        for name, run in zip(CASES, runs, strict=True)
    }


@pytest.mark.parametrize("name", list(CASES))
def test_bad_input_is_one_line_exit_2_and_touches_nothing(
    name: str, outcomes: dict[str, Outcome]
) -> None:
    case, outcome = CASES[name], outcomes[name]
    assert_one_line_error(outcome.run, list(case.words))
    assert "display" not in outcome.run.stderr  # refused before any window was tried
    assert_nothing_else_touched(outcome.before, outcome.after)


def test_the_link_target_outside_out_is_untouched(tmp_path: Path) -> None:
    _link_at_csv(tmp_path)
    run = surfwalk(tmp_path, *DRIVE)
    assert run.returncode == 2
    assert (tmp_path / "precious.csv").read_text() == "not yours\n"


def test_a_full_disk_keeps_the_previous_csv(
    tiny_disk: Callable[[Path], Path], tmp_path: Path
) -> None:
    (tiny_disk(tmp_path / "out") / "trajectory.csv").write_text(PREVIOUS_CSV)
    before = _tree(tmp_path)
    run = surfwalk(tmp_path, *DRIVE)  # the default tour: 1,201 rows, some 230 KB of CSV
    assert_one_line_error(run, ["trajectory.csv", "cannot write: no space left on the device"])
    assert_nothing_else_touched(before, _tree(tmp_path))


def test_no_permission_in_out_is_one_line(tmp_path: Path) -> None:
    out = _previous_out(tmp_path)
    out.chmod(0o555)
    before = _tree(tmp_path)
    # root writes anywhere: the child drops the capability that lets it (util-linux setpriv)
    prefix = ("setpriv", "--bounding-set=-dac_override,-fowner") if os.geteuid() == 0 else ()
    run = surfwalk(tmp_path, *DRIVE, prefix=prefix)
    assert_one_line_error(run, ["--out out", "ermission denied"])
    assert_nothing_else_touched(before, _tree(tmp_path))
    out.chmod(0o755)


def test_ctrl_c_during_a_drive_keeps_the_previous_outputs(tmp_path: Path) -> None:
    out = _previous_out(tmp_path)
    (out / "trajectory.png").write_bytes(b"previous plot")
    before = _tree(tmp_path)
    # A test run in the background (``./scripts/test.sh &``) ignores SIGINT, and a child that
    # starts with SIGINT ignored never turns it into KeyboardInterrupt: the child gets the default
    # back, as a terminal's Ctrl-C would find it.
    child = subprocess.Popen(
        [sys.executable, "-m", "surfwalk", "drive", "--out", "out", "--duration", "3000",
         "--progress"],
        cwd=tmp_path, env=_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )  # fmt: skip
    assert child.stderr is not None
    # Interrupt once frames are being computed (the first 10 % line: the kernels are loaded and
    # the loop is running), not at the bar's 0 % line, which comes before the first frame: a
    # condition the child reports, whatever the load. 180,001 frames leave ~90 % of the drive.
    line = "not yet"
    while line and not re.match(r"driving:\s*[1-9]\d*%", line):
        line = child.stderr.readline()
    assert line.startswith("driving"), "the drive never got under way"
    child.send_signal(signal.SIGINT)
    _, err = child.communicate(timeout=CASE_TIMEOUT_S)
    assert child.returncode == 130, err
    assert err.strip().splitlines()[-1] == "surfwalk drive: interrupted", err
    assert "Traceback" not in err
    assert_nothing_else_touched(before, _tree(tmp_path))


@pytest.mark.parametrize(
    ("name", "data"),
    [
        ("latin1.obj", "# café\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n".encode("latin-1")),
        ("bom.obj", b"\xef\xbb\xbfv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"),
    ],
)
def test_valid_obj_text_in_other_encodings_loads(name: str, data: bytes, tmp_path: Path) -> None:
    """Not bad input at all (item 8): Latin-1 text and a UTF-8 byte-order mark both load."""
    (tmp_path / name).write_bytes(data)
    run = surfwalk(tmp_path, "info", name)
    assert run.returncode == 0 and run.stderr == "", run.stderr
    assert "triangles     1" in run.stdout
