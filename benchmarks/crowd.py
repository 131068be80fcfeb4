"""Crowd benchmark: milliseconds per tick for 1k, 10k, 100k and 1M walkers on ``hills``.

Keys are held so events fire: every walker holds forward (pressed at a random phase within one
event period, so each tick a fifth of them take a step), a third also hold left and a sixth right.
A tick is ``Crowd.update(t)`` at 60 frames per second: one compiled pass over the walkers (key
events, steps with their ground queries and the rules, interpolation, the on-ground
re-projection, the smoothing), in chunks on a thread pool (one thread per core).

Rules: "default" is ``MotionParams()`` (slope limit, step up/down, ledges, footprint radius,
slide, z smoothing on); "none" is ``MotionParams.lecture(on_ground=True, step_height=1.0)``, the
motion the crowd had before the rules. Paths: "heightfield" (``hills`` itself, its heightfield
query inline) and "grid" (the same mesh as a plain Surface: the grid index's query inline).

    PYTHONPATH=src python benchmarks/crowd.py [--quick] [--json PATH]

Prints a table and writes JSON (default benchmarks/results/crowd.json): median, min and p90 wall
ms per tick, CPU ms per tick (both threads; on a machine busy with other work the wall time waits
for a core, the CPU time does not), events per tick. The machine is shared with whatever else
runs: the JSON records the load average before and after.

OMP_WAIT_POLICY=PASSIVE is set before numba starts (unless already set): with GNU OpenMP's default
spin-waiting, the idle worker threads of one parallel kernel spin on the cores the next serial step
needs (the tick runs on Python threads now, but the crowd's placement uses numba's parallel ground
queries).
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

import argparse
import json
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "src"))

SIZES = (1_000, 10_000, 100_000, 1_000_000)
"""Crowd sizes (walkers)."""
FPS = 60.0
"""Tick rate (ticks per second)."""
WARMUP_TICKS = 15
"""Ticks run before timing (compiled kernels loaded, buffers sized)."""
TIMED_TICKS = {1_000: 120, 10_000: 120, 100_000: 60, 1_000_000: 20}
"""Timed ticks per size."""
QUICK_TICKS = 10
"""Timed ticks per size with --quick."""
LEFT_SHARE = 1 / 3
"""Share of walkers also holding left."""
RIGHT_SHARE = 1 / 6
"""Share of walkers also holding right (the last sixth)."""
MODES_AT = 100_000
"""The size at which every mode is measured."""
GOAL_MS = 5.0
"""The goal: one tick of 100,000 walkers, default rules, on a heightfield in at most this (ms)."""
GOAL_GRID_MS = 10.0
"""... and on the grid path (any mesh) in at most this (ms), on 2 cores."""
SEED = 2026
"""Seed of the press phases."""


def rules(name: str) -> Any:
    """The MotionParams of a rules label: "default" or "none"."""
    from surfwalk.motion import MotionParams

    return (
        MotionParams()
        if name == "default"
        else MotionParams.lecture(on_ground=True, step_height=1.0)
    )


def run_size(
    surface: Any, n: int, mode: str, per_frame: bool, ticks: int, rule_set: str, path: str
) -> dict[str, Any]:
    """Build a crowd of n, hold keys, time ``ticks`` ticks after a warm-up."""
    from surfwalk.motion.crowd import Crowd

    t0 = time.perf_counter()
    crowd = Crowd(surface, n, params=rules(rule_set).replace(mode=mode, per_frame=per_frame))
    build_s = time.perf_counter() - t0
    rng = np.random.default_rng(SEED)
    period = 1.0 / crowd.event_rate
    crowd.press("forward", rng.uniform(0.0, period, n))
    n_left = int(n * LEFT_SHARE)
    n_right = int(n * RIGHT_SHARE)
    crowd.press("left", rng.uniform(0.0, period, n_left), which=np.arange(n_left))
    crowd.press("right", rng.uniform(0.0, period, n_right), which=np.arange(n - n_right, n))
    for i in range(WARMUP_TICKS):
        crowd.update(i / FPS)
    events0 = int(crowd.events_processed.sum())
    times = []
    cpu0 = time.process_time()
    for i in range(WARMUP_TICKS, WARMUP_TICKS + ticks):
        t = time.perf_counter()
        crowd.update(i / FPS)
        times.append(time.perf_counter() - t)
    cpu_ms = (time.process_time() - cpu0) / ticks * 1e3
    ms = np.array(times) * 1e3
    assert np.all(np.isfinite(crowd.positions))
    return {
        "walkers": n,
        "mode": mode,
        "per_frame": per_frame,
        "rules": rule_set,
        "path": path,
        "ticks": ticks,
        "build_s": build_s,
        "median_ms": float(np.median(ms)),
        "min_ms": float(ms.min()),
        "cpu_ms_per_tick": cpu_ms,
        "mean_ms": float(ms.mean()),
        "p90_ms": float(np.percentile(ms, 90)),
        "events_per_tick": (int(crowd.events_processed.sum()) - events0) / ticks,
        "refused": int(np.count_nonzero(crowd.status)),
    }


START_SCRIPT = """
import time
t0 = time.perf_counter()
from surfwalk.motion.crowd import Crowd
from surfwalk.surface import terrain
from surfwalk.motion import MODES
s = terrain("hills")
for mode, per_frame in MODES:
    c = Crowd(s, 50, mode=mode, per_frame=per_frame)
    c.press("forward", 0.0)
    c.press("left", 0.0, which=[0, 1])
    for i in range(3):
        c.update(i / 60)
print(time.perf_counter() - t0)
"""


def start_times() -> dict[str, float]:
    """Seconds to import the crowd and run a few ticks in every mode: cold cache, then warm."""
    out = {}
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache, PYTHONPATH=str(HERE.parent / "src"))
        for label in ("first_start_s", "second_start_s"):
            r = subprocess.run(
                [sys.executable, "-c", START_SCRIPT], env=env, capture_output=True, text=True
            )
            if r.returncode != 0:
                raise RuntimeError(r.stderr.strip().splitlines()[-1])
            out[label] = float(r.stdout.strip().splitlines()[-1])
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help=f"{QUICK_TICKS} ticks per size")
    ap.add_argument("--json", type=Path, default=HERE / "results" / "crowd.json")
    args = ap.parse_args()

    import numba

    from surfwalk.motion import MODES
    from surfwalk.surface import Surface, terrain

    load_before = os.getloadavg()
    hills = terrain("hills")
    surfaces = {"heightfield": hills, "grid": Surface.from_arrays(hills.vertices, hills.faces)}
    rows = []
    print(
        f"{'walkers':>9} {'mode':<26} {'rules':<8} {'path':<11} {'median ms':>9} {'min ms':>7} "
        f"{'p90 ms':>7} {'cpu ms':>7} {'events/tick':>11} {'refused':>8} {'build s':>7}"
    )
    plan = [(n, "linear", False, "default", "heightfield") for n in SIZES]
    plan += [
        (MODES_AT, m, pf, "default", "heightfield")
        for m, pf in MODES
        if (m, pf) != ("linear", False)
    ]
    plan += [
        (MODES_AT, "linear", False, "none", "heightfield"),
        (MODES_AT, "linear", False, "default", "grid"),
        (MODES_AT, "linear", False, "none", "grid"),
    ]
    for n, mode, per_frame, rule_set, path in plan:
        ticks = QUICK_TICKS if args.quick else TIMED_TICKS[n]
        r = run_size(surfaces[path], n, mode, per_frame, ticks, rule_set, path)
        rows.append(r)
        label = f"{mode}, {'frame-counted' if per_frame else 'time-based'}"
        print(
            f"{n:>9,} {label:<26} {rule_set:<8} {path:<11} {r['median_ms']:>9.2f} "
            f"{r['min_ms']:>7.2f} {r['p90_ms']:>7.2f} {r['cpu_ms_per_tick']:>7.2f} "
            f"{r['events_per_tick']:>11,.0f} {r['refused']:>8,} {r['build_s']:>7.2f}"
        )
    starts = start_times()
    print(
        f"start (import + 3 ticks in each mode): first {starts['first_start_s']:.1f} s "
        f"(numba compiles), second {starts['second_start_s']:.1f} s (cache)"
    )

    def goal_row(path: str) -> dict[str, Any]:
        return next(
            r
            for r in rows
            if r["walkers"] == MODES_AT
            and (r["mode"], r["per_frame"], r["rules"], r["path"])
            == ("linear", False, "default", path)
        )

    hf, grid = goal_row("heightfield"), goal_row("grid")
    met = hf["median_ms"] <= GOAL_MS and grid["median_ms"] <= GOAL_GRID_MS
    print(
        f"goal: {MODES_AT:,} walkers, default rules, per tick <= {GOAL_MS:g} ms on the "
        f"heightfield: {hf['median_ms']:.2f} ms; <= {GOAL_GRID_MS:g} ms on the grid: "
        f"{grid['median_ms']:.2f} ms ({'met' if met else 'NOT met'}); load average "
        f"{load_before[0]:.2f} before, {os.getloadavg()[0]:.2f} after"
    )
    result = {
        "benchmark": "crowd",
        "terrain": "hills",
        "fps": FPS,
        "machine": {
            "platform": platform.platform(),
            "python": platform.python_version(),
            "cpu_count": os.cpu_count(),
            "numba": numba.__version__,
            "numba_threads": numba.get_num_threads(),
            "threading_layer": numba.threading_layer(),
            "omp_wait_policy": os.environ.get("OMP_WAIT_POLICY"),
            "load_before": load_before,
            "load_after": os.getloadavg(),
        },
        "goal_ms": GOAL_MS,
        "goal_grid_ms": GOAL_GRID_MS,
        "goal_met": met,
        "start": starts,
        "rows": rows,
    }
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(result, indent=2) + "\n")
    print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
