"""Ground-query benchmark: surfwalk's indexes against Embree, Open3D and a numpy lookup.

Prints one table row per (mesh, method) and writes JSON (default benchmarks/results/ground.json):
build s, rays/s for 1,000 and 1,000,000 fresh random vertical rays from above, one call from
Python (median µs, random points and a walk of nearby points), memory, misses (rays inside the
surface that found no ground, including rays aimed exactly at vertices and edge midpoints) and
the max height error against the exact brute-force reference (surface/reference.py, on a
subsample). Embree (embreex) and Open3D are used when importable; nothing is installed here.
Also: compile and start-up times in fresh processes (cold and warm numba cache), the 2M-grid
build as the first build of a fresh process, and a row for Surface.ground, the per-frame call
a user makes (a GroundHit with a normal array).

Issue 9's measurement, for every engine on the two big meshes: resident growth and build
(construction + first query) in a fresh process per run, the engine's libraries (numba's
runtime and surfwalk's kernels; embreex; Open3D) loaded and used once on a small mesh before
measuring; and the four goals as same-run ratios (memory vs Embree, build vs Open3D, 1M-ray
throughput vs the best peer, single call vs Embree; surfwalk's figures are those of the calls
a user makes, Surface.ground / ground_batch).

    PYTHONPATH=src python benchmarks/ground.py [--quick] [--json PATH]

The machine is shared with whatever else runs: the JSON records the load average before and
after, and every rate is the best (1M rays) or median (1k rays, single calls) of repeats.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent / "src"))

from meshes import BenchMesh, benchmark_meshes  # noqa: E402

BIG_BATCH = 1_000_000
"""Rays in the large batch."""
SMALL_BATCH = 1_000
"""Rays in the small batch."""
BIG_REPEATS = 3
"""Fresh 1M-ray batches per method (the best is reported)."""
SMALL_REPEATS = 200
"""Fresh 1k-ray batches per method (the median is reported)."""
SINGLE_CALLS = 20_000
"""Single calls per method (timed in groups of SINGLE_GROUP; the median per call is reported)."""
SINGLE_GROUP = 100
"""Calls per timed group for the single-call figure."""
SINGLE_ROUNDS = 3
"""Rounds of SINGLE_CALLS calls; the lowest median is reported."""
WALK_STEP_M = 0.05
"""Distance between consecutive points of the walk (m): an agent moving a few cm per frame."""
SPECIAL_POINTS = 200_000
"""Vertices and edge midpoints (each) aimed at exactly, for the miss count."""
REFERENCE_POINTS = 400
"""Points (random, vertices, edge midpoints) checked against the exact brute-force reference."""
RAY_START_ABOVE_M = 10.0
"""Rays start this far above the highest vertex (m)."""
SEED = 7
"""Seed of the query points."""


@dataclass
class Row:
    mesh: str
    method: str
    build_s: float | None = None
    mrays_1k: float | None = None
    mrays_1m: float | None = None
    single_us: float | None = None
    walk_us: float | None = None
    memory_mb: float | None = None
    memory_kind: str = ""
    misses: int | None = None
    max_err_m: float | None = None
    note: str = ""


class Method:
    """A ground-query method: build once, then batch(xs, ys) -> (z, face) and single(x, y)."""

    name = ""
    memory_kind = "RSS delta"
    note = ""

    def build(self, mesh: BenchMesh) -> None:
        raise NotImplementedError

    def batch(self, xs: NDArray[np.float64], ys: NDArray[np.float64]) -> NDArray[np.float64]:
        raise NotImplementedError

    def single(self) -> Callable[[float, float], Any]:
        raise NotImplementedError

    def memory_bytes(self) -> int | None:
        return None


class SurfwalkGrid(Method):
    memory_kind = "index arrays"

    def __init__(self, name: str, parallel: bool | None, sort: bool = True) -> None:
        self.name = name
        self.parallel = parallel
        self.sort = sort

    def build(self, mesh: BenchMesh) -> None:
        from surfwalk.surface.grid_index import GridIndex

        self.index = GridIndex(mesh.vertices, mesh.faces)

    def batch(self, xs: NDArray[np.float64], ys: NDArray[np.float64]) -> NDArray[np.float64]:
        import surfwalk.surface.grid_index as gi

        keep = gi.SORT_MIN_INDEX_BYTES
        if not self.sort:
            gi.SORT_MIN_INDEX_BYTES = sys.maxsize
        try:
            z, _, _ = self.index.query_batch(xs, ys, np.inf, parallel=self.parallel)
        finally:
            gi.SORT_MIN_INDEX_BYTES = keep
        return z

    def single(self) -> Callable[[float, float], Any]:
        q = self.index.query
        inf = math.inf
        return lambda x, y: q(x, y, inf)

    def memory_bytes(self) -> int | None:
        return self.index.nbytes


class SurfwalkSurface(Method):
    """What a user calls: Surface.ground per frame (a GroundHit), Surface.ground_batch."""

    memory_kind = "index arrays"
    name = "surfwalk Surface.ground (grid index)"
    note = "build s: Surface.from_arrays (its mesh checks) + the index"

    def build(self, mesh: BenchMesh) -> None:
        from surfwalk.surface.surface import Surface

        self.surface = Surface.from_arrays(mesh.vertices, mesh.faces)
        self.surface.ground(*mesh.vertices[0, :2])  # the index is built on the first query

    def batch(self, xs: NDArray[np.float64], ys: NDArray[np.float64]) -> NDArray[np.float64]:
        z, _, _ = self.surface.ground_batch(np.column_stack([xs, ys]))
        return z

    def single(self) -> Callable[[float, float], Any]:
        return self.surface.ground

    def memory_bytes(self) -> int | None:
        return int(self.surface._index("grid").nbytes)


class SurfwalkHeightfield(Method):
    memory_kind = "index arrays"

    def __init__(self, python_scalar: bool = False) -> None:
        self.python_scalar = python_scalar
        self.name = "surfwalk heightfield" + (" (plain-Python scalar)" if python_scalar else "")

    def build(self, mesh: BenchMesh) -> None:
        from surfwalk.surface.heightfield import HeightfieldIndex

        assert mesh.heightfield is not None
        self.index = HeightfieldIndex(*mesh.heightfield)

    def batch(self, xs: NDArray[np.float64], ys: NDArray[np.float64]) -> NDArray[np.float64]:
        z, _, _ = self.index.query_batch(xs, ys, np.inf)
        return z

    def single(self) -> Callable[[float, float], Any]:
        q = self.index.query_python if self.python_scalar else self.index.query
        inf = math.inf
        return lambda x, y: q(x, y, inf)

    def memory_bytes(self) -> int | None:
        return int(self.index.z.nbytes)


class NumpyHeightfield(Method):
    """The plain vectorized numpy lookup a user would write (cell, triangle, barycentric)."""

    name = "numpy heightfield lookup"
    memory_kind = "index arrays"

    def build(self, mesh: BenchMesh) -> None:
        assert mesh.heightfield is not None
        self.z, self.dx, self.dy, self.x0, self.y0 = mesh.heightfield
        self.rows, self.cols = self.z.shape

    def batch(self, xs: NDArray[np.float64], ys: NDArray[np.float64]) -> NDArray[np.float64]:
        z = self.z
        u = (xs - self.x0) / self.dx
        v = (ys - self.y0) / self.dy
        c = np.clip(np.floor(u).astype(np.int64), 0, self.cols - 2)
        j = np.clip(np.floor(v).astype(np.int64), 0, self.rows - 2)
        fu = u - c
        fv = v - j
        r = self.rows - 2 - j
        z_sw = z[r + 1, c]
        z_ne = z[r, c + 1]
        lower = fu >= fv
        z_other = np.where(lower, z[r + 1, c + 1], z[r, c])  # SE below the diagonal, NW above
        out = np.where(
            lower,
            z_sw + fu * (z_other - z_sw) + fv * (z_ne - z_other),
            z_sw + fv * (z_other - z_sw) + fu * (z_ne - z_other),
        )
        outside = (u < 0) | (u > self.cols - 1) | (v < 0) | (v > self.rows - 1)
        out[outside] = np.nan
        return out

    def single(self) -> Callable[[float, float], Any]:
        def one(x: float, y: float) -> Any:
            return self.batch(np.array([x]), np.array([y]))[0]

        return one

    def memory_bytes(self) -> int | None:
        return int(self.z.nbytes)


class Embree(Method):
    def __init__(self, threads: int) -> None:
        self.threads = threads
        self.name = f"Embree (embreex), {threads} Python thread{'s' if threads > 1 else ''}"

    def build(self, mesh: BenchMesh) -> None:
        from embreex import rtcore_scene
        from embreex.mesh_construction import TriangleMesh

        self.z_top = float(mesh.vertices[:, 2].max()) + RAY_START_ABOVE_M
        self.scene = rtcore_scene.EmbreeScene()
        # the indexed form (shared float32 vertices, int32 indices): Embree's lean one
        TriangleMesh(self.scene, mesh.vertices.astype(np.float32), mesh.faces.astype(np.int32))
        self._run(np.zeros(1), np.zeros(1))  # Embree builds its BVH on the first query

    def _run(self, xs: NDArray[np.float64], ys: NDArray[np.float64]) -> NDArray[np.float64]:
        n = xs.shape[0]
        origins = np.empty((n, 3), dtype=np.float32)
        origins[:, 0] = xs
        origins[:, 1] = ys
        origins[:, 2] = self.z_top
        directions = np.zeros((n, 3), dtype=np.float32)
        directions[:, 2] = -1.0
        if self.threads == 1 or n < 2:
            res = self.scene.run(origins, directions, output=1)
            prim, tfar = res["primID"], res["tfar"]
        else:
            parts = np.array_split(np.arange(n), self.threads)
            outs: list[Any] = [None] * self.threads

            def work(k: int) -> None:
                sl = slice(parts[k][0], parts[k][-1] + 1)
                outs[k] = self.scene.run(origins[sl], directions[sl], output=1)

            threads = [threading.Thread(target=work, args=(k,)) for k in range(self.threads)]
            for t in threads:
                t.start()
            for t in threads:
                t.join()
            prim = np.concatenate([o["primID"] for o in outs])
            tfar = np.concatenate([o["tfar"] for o in outs])
        return np.where(prim >= 0, self.z_top - tfar.astype(np.float64), np.nan)

    def batch(self, xs: NDArray[np.float64], ys: NDArray[np.float64]) -> NDArray[np.float64]:
        return self._run(xs, ys)

    def single(self) -> Callable[[float, float], Any]:
        scene = self.scene
        z_top = self.z_top
        direction = np.array([[0.0, 0.0, -1.0]], dtype=np.float32)

        def one(x: float, y: float) -> Any:
            res = scene.run(np.array([[x, y, z_top]], dtype=np.float32), direction, output=1)
            return z_top - res["tfar"][0]

        return one


class Open3D(Method):
    name = "Open3D RaycastingScene"

    def build(self, mesh: BenchMesh) -> None:
        import open3d as o3d

        self.o3d: Any = o3d  # its stubs know no Tensor(ndarray) without dtype and device
        self.z_top = float(mesh.vertices[:, 2].max()) + RAY_START_ABOVE_M
        self.scene = o3d.t.geometry.RaycastingScene()
        self.scene.add_triangles(
            self.o3d.core.Tensor(mesh.vertices.astype(np.float32)),
            self.o3d.core.Tensor(mesh.faces.astype(np.uint32)),
        )
        self.batch(np.zeros(1), np.zeros(1))  # the BVH is built on the first query

    def batch(self, xs: NDArray[np.float64], ys: NDArray[np.float64]) -> NDArray[np.float64]:
        n = xs.shape[0]
        rays = np.zeros((n, 6), dtype=np.float32)
        rays[:, 0] = xs
        rays[:, 1] = ys
        rays[:, 2] = self.z_top
        rays[:, 5] = -1.0
        t = self.scene.cast_rays(self.o3d.core.Tensor(rays))["t_hit"].numpy()
        return np.where(np.isfinite(t), self.z_top - t.astype(np.float64), np.nan)

    def single(self) -> Callable[[float, float], Any]:
        scene = self.scene
        tensor = self.o3d.core.Tensor
        z_top = self.z_top

        def one(x: float, y: float) -> Any:
            ray = tensor(np.array([[x, y, z_top, 0.0, 0.0, -1.0]], dtype=np.float32))
            return z_top - scene.cast_rays(ray)["t_hit"].numpy()[0]

        return one


def _rss_bytes() -> int:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def _special_points(mesh: BenchMesh, rng: np.random.Generator) -> NDArray[np.float64]:
    """Vertices and edge midpoints (computed in float64 from the vertex coordinates)."""
    v = mesh.vertices
    iv = rng.choice(v.shape[0], size=min(SPECIAL_POINTS, v.shape[0]), replace=False)
    faces = mesh.faces[
        rng.choice(mesh.faces.shape[0], size=min(SPECIAL_POINTS, mesh.faces.shape[0]))
    ]
    k = rng.integers(0, 3, size=faces.shape[0])
    a = v[faces[np.arange(faces.shape[0]), k], :2]
    b = v[faces[np.arange(faces.shape[0]), (k + 1) % 3], :2]
    return np.concatenate([v[iv, :2], 0.5 * (a + b)])


def _median_single(fn: Callable[[float, float], Any], pts: NDArray[np.float64]) -> float:
    """Median µs per call over groups of SINGLE_GROUP calls at the given points."""
    xs = pts[:, 0].tolist()
    ys = pts[:, 1].tolist()
    fn(xs[0], ys[0])
    per_call = []
    for g in range(0, len(xs) - SINGLE_GROUP + 1, SINGLE_GROUP):
        gx = xs[g : g + SINGLE_GROUP]
        gy = ys[g : g + SINGLE_GROUP]
        t0 = time.perf_counter()
        for x, y in zip(gx, gy, strict=True):
            fn(x, y)
        per_call.append((time.perf_counter() - t0) / SINGLE_GROUP)
    return float(np.median(per_call) * 1e6)


def _walk(lo: NDArray[np.float64], hi: NDArray[np.float64], n: int) -> NDArray[np.float64]:
    """A smooth loop of n points WALK_STEP_M apart inside the box [lo, hi]."""
    centre = 0.5 * (lo + hi)
    radius = 0.3 * float(np.min(hi - lo))
    angle = np.arange(n) * WALK_STEP_M / radius
    return centre + radius * np.column_stack([np.cos(angle), np.sin(angle)])


def bench_method(mesh: BenchMesh, method: Method, reference: dict[str, Any]) -> Row:
    row = Row(mesh.name, method.name, memory_kind=method.memory_kind, note=method.note)
    rng = np.random.default_rng(SEED)
    lo = mesh.vertices[:, :2].min(axis=0)
    hi = mesh.vertices[:, :2].max(axis=0)
    rss0 = _rss_bytes()
    t0 = time.perf_counter()
    method.build(mesh)
    row.build_s = time.perf_counter() - t0
    own = method.memory_bytes()
    row.memory_mb = (own if own is not None else max(_rss_bytes() - rss0, 0)) / 1e6

    def fresh(n: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        p = rng.uniform(lo, hi, size=(n, 2))
        return np.ascontiguousarray(p[:, 0]), np.ascontiguousarray(p[:, 1])

    method.batch(*fresh(SMALL_BATCH))  # warm-up (compiled kernels load here)
    times = []
    for _ in range(SMALL_REPEATS):
        xs, ys = fresh(SMALL_BATCH)
        t0 = time.perf_counter()
        method.batch(xs, ys)
        times.append(time.perf_counter() - t0)
    row.mrays_1k = SMALL_BATCH / float(np.median(times)) / 1e6

    misses = 0
    best = math.inf
    for rep in range(BIG_REPEATS):
        xs, ys = fresh(BIG_BATCH)
        t0 = time.perf_counter()
        z = method.batch(xs, ys)
        best = min(best, time.perf_counter() - t0)
        if rep == 0:
            misses += int(np.isnan(z).sum())
    row.mrays_1m = BIG_BATCH / best / 1e6

    special = reference["special"]
    misses += int(np.isnan(method.batch(special[:, 0].copy(), special[:, 1].copy())).sum())
    row.misses = misses

    # the best of SINGLE_ROUNDS medians: other processes on a shared machine only add time
    random_pts = rng.uniform(lo, hi, size=(SINGLE_CALLS, 2))
    walk_pts = _walk(lo, hi, SINGLE_CALLS)
    row.single_us = min(_median_single(method.single(), random_pts) for _ in range(SINGLE_ROUNDS))
    row.walk_us = min(_median_single(method.single(), walk_pts) for _ in range(SINGLE_ROUNDS))

    ref_xy = reference["xy"]
    z = method.batch(ref_xy[:, 0].copy(), ref_xy[:, 1].copy())
    row.max_err_m = float(np.nanmax(np.abs(z - reference["z"])))
    if np.isnan(z).any():
        row.note = f"{int(np.isnan(z).sum())} reference points missed {row.note}".strip()
    return row


def methods_for(mesh: BenchMesh) -> list[Method | str]:
    out: list[Method | str] = [
        SurfwalkGrid("surfwalk grid index", None),
        SurfwalkGrid("surfwalk grid index, 1 thread", False),
        SurfwalkGrid("surfwalk grid index, 2 threads, no tile sort", True, sort=False),
        SurfwalkSurface(),
    ]
    if mesh.heightfield is not None:
        out += [SurfwalkHeightfield(), SurfwalkHeightfield(python_scalar=True), NumpyHeightfield()]
    try:
        import embreex  # noqa: F401

        out += [Embree(1), Embree(2)]
    except ImportError:
        out.append("Embree (embreex): not installed")
    try:
        import open3d  # noqa: F401

        out.append(Open3D())
    except ImportError:
        out.append("Open3D: not installed")
    return out


def reference_for(mesh: BenchMesh) -> dict[str, Any]:
    from surfwalk.surface.reference import ground_reference

    rng = np.random.default_rng(SEED + 1)
    lo = mesh.vertices[:, :2].min(axis=0)
    hi = mesh.vertices[:, :2].max(axis=0)
    special = _special_points(mesh, rng)
    k = REFERENCE_POINTS // 4
    xy = np.concatenate(
        [
            rng.uniform(lo, hi, size=(2 * k, 2)),
            special[rng.choice(special.shape[0] // 2, size=k)],
            special[special.shape[0] // 2 + rng.choice(special.shape[0] // 2, size=k)],
        ]
    )
    t0 = time.perf_counter()
    z, _, _ = ground_reference(mesh.vertices, mesh.faces, xy)
    return {"special": special, "xy": xy, "z": z, "seconds": time.perf_counter() - t0}


PROBE = r"""
import time, json, math, sys
t0 = time.perf_counter()
import surfwalk.surface.heightfield as hfm
import surfwalk.surface.grid_index as gim
t_import = time.perf_counter() - t0
import numpy as np
z = np.add.outer(np.arange(50.0), np.arange(60.0)) * 0.1
v, f = hfm.heightfield_mesh(z, 1.0, 1.0, 0.0, 0.0)
t0 = time.perf_counter()
g = gim.GridIndex(v, f)
g.query(3.3, 4.4, math.inf)
t_grid_first = time.perf_counter() - t0
t0 = time.perf_counter()
x = np.random.default_rng(0).uniform(0, 49, 300_000)
g.query_batch(x[:10], x[:10], np.inf)
g.query_batch(x[:30_000], x[:30_000], np.inf)
g.query_batch(x, x, np.inf)
g.query_batch(x, x, np.inf, parallel=False)
t_grid_batches = time.perf_counter() - t0
t0 = time.perf_counter()
h = hfm.HeightfieldIndex(z, 1.0, 1.0, 0.0, 0.0)
h.query(3.3, 4.4)
t_hf_first = time.perf_counter() - t0
t0 = time.perf_counter()
h.query_batch(x[:10], x[:10], np.inf)
h.query_batch(x, x, np.inf)
t_hf_batches = time.perf_counter() - t0
print(json.dumps({"import_s": t_import, "grid_build_and_first_query_s": t_grid_first,
                  "grid_all_batch_kernels_s": t_grid_batches,
                  "heightfield_first_query_s": t_hf_first,
                  "heightfield_batch_kernels_s": t_hf_batches}))
"""


FRESH_BUILD = r"""
import json, sys, time
sys.path.insert(0, sys.argv[1])
from meshes import regular_grid
mesh = regular_grid(int(sys.argv[2]), "fresh")
if sys.argv[3] == "numba-started":
    import numba
    numba.njit(lambda: 0)()  # numba's runtime starts here (not cached: no surfwalk kernel)
from surfwalk.surface.grid_index import GridIndex
t0 = time.perf_counter()
GridIndex(mesh.vertices, mesh.faces)
first = time.perf_counter() - t0
t0 = time.perf_counter()
GridIndex(mesh.vertices, mesh.faces)
print(json.dumps({"first_s": first, "second_s": time.perf_counter() - t0}))
"""
FRESH_BUILD_RUNS = 3
"""Fresh processes per variant of the fresh-process build (min and median reported)."""


def fresh_builds(side: int) -> dict[str, Any]:
    """The 2M-grid build as the first build of a fresh process (numba cache warm), two ways:
    numba's runtime started by that build (its one-time start-up, ~0.3 s whatever the mesh,
    included) and started before it by an unrelated function (the build's own first-use
    costs only: loading its kernels from the cache, fresh memory)."""
    env = dict(os.environ)
    env["PYTHONPATH"] = str(HERE.parent / "src") + os.pathsep + env.get("PYTHONPATH", "")
    out: dict[str, Any] = {"triangles": 2 * (side - 1) ** 2, "runs": FRESH_BUILD_RUNS}
    cmd = [sys.executable, "-c", FRESH_BUILD, str(HERE), str(side)]
    subprocess.run([*cmd, "numba-started"], env=env, check=True, capture_output=True)  # cache
    for variant in ("numba-started", "numba-starts-in-build"):
        runs = []
        for _ in range(FRESH_BUILD_RUNS):
            res = subprocess.run(
                [*cmd, variant], env=env, capture_output=True, text=True, check=True
            )
            runs.append(json.loads(res.stdout.strip().splitlines()[-1]))
        first = [r["first_s"] for r in runs]
        out[variant] = {
            "first_build_s_min": min(first),
            "first_build_s_median": float(np.median(first)),
            "second_build_s_median": float(np.median([r["second_s"] for r in runs])),
            "first_build_s_all": first,
        }
    return out


FRESH_RUNS = 3
"""Fresh processes per (mesh, engine) for resident growth and build (medians reported)."""
FRESH_MIN_FACES = 100_000
"""Meshes with at least this many triangles get the fresh-process measurement (--quick: all)."""
WARM_UP_SIDE = 11
"""Vertices per side of the grid each engine builds and queries before the measurement."""


def _engine(name: str) -> Method:
    """The engine of a fresh-process measurement: what a user builds."""
    if name == "surfwalk":
        return SurfwalkSurface()
    if name == "embree":
        return Embree(1)
    return Open3D()


def _peak_rss_reset() -> None:
    """Reset the process's peak resident size (VmHWM) to its current one (Linux >= 4.0)."""
    with open("/proc/self/clear_refs", "w") as f:
        f.write("5")


def _peak_rss_bytes() -> int:
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) * 1024
    return 0


def fresh_child(engine: str, folder: Path) -> dict[str, Any]:
    """One fresh-process measurement (run by main in a child process): load the mesh, build
    and query the engine once on a small grid (libraries and kernels loaded), then resident
    growth and time of the build (construction + first query) on the mesh."""
    import gc

    from meshes import regular_grid

    mesh = BenchMesh("fresh", np.load(folder / "vertices.npy"), np.load(folder / "faces.npy"), None)
    warm = _engine(engine)
    warm.build(regular_grid(WARM_UP_SIDE, "warm-up"))
    warm.single()(1.5, 2.5)
    del warm
    method = _engine(engine)
    gc.collect()
    rss0 = _rss_bytes()
    _peak_rss_reset()
    t0 = time.perf_counter()
    method.build(mesh)
    build_s = time.perf_counter() - t0
    return {
        "build_s": build_s,
        "growth_mb": (_rss_bytes() - rss0) / 1e6,
        "peak_growth_mb": (_peak_rss_bytes() - rss0) / 1e6,
    }


def fresh_engines(mesh: BenchMesh, engines: list[str]) -> dict[str, Any]:
    """Resident growth and build of every engine on the mesh, FRESH_RUNS fresh processes each
    (interleaved: engine after engine, so a change of load hits them alike)."""
    env = dict(os.environ)
    env["PYTHONPATH"] = str(HERE.parent / "src") + os.pathsep + env.get("PYTHONPATH", "")
    runs: dict[str, list[dict[str, Any]]] = {e: [] for e in engines}
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        np.save(folder / "vertices.npy", mesh.vertices)
        np.save(folder / "faces.npy", mesh.faces)
        for _ in range(FRESH_RUNS):
            for e in engines:
                res = subprocess.run(
                    [sys.executable, __file__, "--fresh-child", e, str(folder)],
                    env=env,
                    capture_output=True,
                    text=True,
                    check=True,
                )
                runs[e].append(json.loads(res.stdout.strip().splitlines()[-1]))
    out: dict[str, Any] = {}
    for e, rs in runs.items():
        out[e] = {
            key: float(np.median([r[key] for r in rs]))
            for key in ("build_s", "growth_mb", "peak_growth_mb")
        }
        out[e]["build_s_min"] = min(r["build_s"] for r in rs)
        out[e]["runs"] = rs
    return out


def goals(rows: list[Row], fresh: dict[str, Any], mesh: str) -> dict[str, Any]:
    """Issue 9's four ratios on one mesh, all from this run (None where a peer is missing)."""
    by = {r.method: r for r in rows if r.mesh == mesh}
    ours = by.get(SurfwalkSurface.name)
    peers = [r for r in by.values() if r.method.startswith(("Embree", "Open3D"))]
    embree1 = by.get(Embree(1).name)

    def ratio(a: float | None, b: float | None) -> float | None:
        return None if a is None or not b else a / b

    best_peer = max((r.mrays_1m or 0.0 for r in peers), default=0.0)
    return {
        "memory_vs_embree": ratio(
            fresh.get("surfwalk", {}).get("growth_mb"), fresh.get("embree", {}).get("growth_mb")
        ),
        "build_vs_open3d": ratio(
            fresh.get("surfwalk", {}).get("build_s"), fresh.get("open3d", {}).get("build_s")
        ),
        "throughput_vs_best_peer": ratio(ours.mrays_1m if ours else None, best_peer),
        "single_call_vs_embree": ratio(
            ours.single_us if ours else None, embree1.single_us if embree1 else None
        ),
        "goals": {
            "memory_vs_embree": "<= 1",
            "build_vs_open3d": "<= 0.5",
            "throughput_vs_best_peer": ">= 3",
            "single_call_vs_embree": "<= 0.5",
        },
    }


def compile_times() -> dict[str, Any]:
    """First use of every kernel in a fresh process: cache empty, then cache warm."""
    out: dict[str, Any] = {}
    env = dict(os.environ)
    env["PYTHONPATH"] = str(HERE.parent / "src") + os.pathsep + env.get("PYTHONPATH", "")
    with tempfile.TemporaryDirectory() as cache:
        env["NUMBA_CACHE_DIR"] = cache
        for label in ("cold", "warm"):
            t0 = time.perf_counter()
            res = subprocess.run(
                [sys.executable, "-c", PROBE], env=env, capture_output=True, text=True, check=True
            )
            out[label] = json.loads(res.stdout.strip().splitlines()[-1])
            out[label]["process_s"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    subprocess.run(
        [sys.executable, "-c", "import surfwalk.surface"], env=env, check=True, capture_output=True
    )
    out["import_surfwalk_surface_process_s"] = time.perf_counter() - t0
    return out


def machine() -> dict[str, Any]:
    cpu = ""
    with open("/proc/cpuinfo") as f:
        for line in f:
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    versions = {"python": platform.python_version()}
    for name in ("numpy", "numba", "scipy", "embreex", "open3d"):
        try:
            from importlib.metadata import version

            versions[name] = version(name)
        except Exception:
            versions[name] = "not installed"
    return {"cpu": cpu, "cores": os.cpu_count(), "versions": versions}


def _fmt(v: float | int | None, spec: str) -> str:
    return "-" if v is None else format(v, spec)


def print_row(r: Row) -> None:
    print(
        f"{r.mesh:<16} {r.method:<44} {_fmt(r.build_s, '8.3f')} {_fmt(r.mrays_1k, '8.2f')} "
        f"{_fmt(r.mrays_1m, '8.2f')} {_fmt(r.single_us, '8.2f')} {_fmt(r.walk_us, '8.2f')} "
        f"{_fmt(r.memory_mb, '8.1f')} {_fmt(r.misses, '7d')} {_fmt(r.max_err_m, '9.1e')} {r.note}",
        flush=True,
    )


def _importable(engine: str) -> bool:
    import importlib.util

    return importlib.util.find_spec("embreex" if engine == "embree" else "open3d") is not None


def print_fresh(fresh: dict[str, Any]) -> None:
    print(
        f"fresh process per run (median of {FRESH_RUNS}; libraries and kernels loaded first): "
        "resident growth and build = construction + first query"
    )
    print(
        f"{'mesh':<40} {'engine':<10} {'growth MB':>10} {'peak MB':>8} {'build s':>8} {'min s':>8}"
    )
    for mesh, engines in fresh.items():
        for e, r in engines.items():
            print(
                f"{mesh:<40} {e:<10} {r['growth_mb']:10.1f} {r['peak_growth_mb']:8.1f} "
                f"{r['build_s']:8.3f} {r['build_s_min']:8.3f}",
                flush=True,
            )


def print_goals(all_goals: dict[str, Any]) -> None:
    print("issue 9 goals, same-run ratios (surfwalk = Surface.ground / ground_batch):")
    for mesh, g in all_goals.items():
        parts = []
        for key, want in g["goals"].items():
            v = g[key]
            parts.append(f"{key} {'-' if v is None else f'{v:.2f}'} (goal {want})")
        print(f"  {mesh}: " + "; ".join(parts), flush=True)


def main(argv: list[str] | None = None) -> int:
    global BIG_BATCH, SMALL_REPEATS, SINGLE_CALLS, SPECIAL_POINTS, BIG_REPEATS
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="small meshes and batches")
    ap.add_argument("--json", type=Path, default=HERE / "results" / "ground.json")
    ap.add_argument(
        "--fresh-only",
        action="store_true",
        help="only the fresh-process resident growth and build of every engine",
    )
    ap.add_argument("--fresh-child", nargs=2, metavar=("ENGINE", "DIR"), help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.fresh_child:
        print(json.dumps(fresh_child(args.fresh_child[0], Path(args.fresh_child[1]))))
        return 0
    if args.quick:
        BIG_BATCH, SMALL_REPEATS, SINGLE_CALLS, SPECIAL_POINTS, BIG_REPEATS = (
            100_000,
            20,
            2_000,
            10_000,
            2,
        )
    result: dict[str, Any] = {"machine": machine(), "load_before": os.getloadavg()}
    print(
        f"machine: {result['machine']['cpu']}, {result['machine']['cores']} cores; "
        f"load average {result['load_before'][0]:.2f}",
        flush=True,
    )
    if not args.fresh_only:
        result["compile"] = compile_times()
        print("compile / start-up:", json.dumps(result["compile"]), flush=True)
        result["fresh_build"] = fresh_builds(201 if args.quick else 1001)
        fb = result["fresh_build"]
        print(
            f"first build in a fresh process ({fb['triangles']:,}-triangle grid, cache warm, "
            f"min / median of {fb['runs']}): "
            f"{fb['numba-started']['first_build_s_min']:.3f} / "
            f"{fb['numba-started']['first_build_s_median']:.3f} s with numba's runtime "
            f"started; {fb['numba-starts-in-build']['first_build_s_min']:.3f} / "
            f"{fb['numba-starts-in-build']['first_build_s_median']:.3f} s when the build "
            "starts it",
            flush=True,
        )
        print(
            f"{'mesh':<16} {'method':<44} {'build s':>8} {'M/s 1k':>8} {'M/s 1M':>8} "
            f"{'call µs':>8} {'walk µs':>8} {'mem MB':>8} {'misses':>7} {'max err':>9}"
        )
    rows: list[Row] = []
    result["fresh"] = {}
    result["goals"] = {}
    meshes = benchmark_meshes(args.quick)
    for mesh in meshes:
        if args.quick or mesh.faces.shape[0] >= FRESH_MIN_FACES:
            engines = ["surfwalk"] + [e for e in ("embree", "open3d") if _importable(e)]
            result["fresh"][mesh.name] = fresh_engines(mesh, engines)
        if args.fresh_only:
            continue
        reference = reference_for(mesh)
        for method in methods_for(mesh):
            if isinstance(method, str):
                r = Row(mesh.name, method)
            else:
                r = bench_method(mesh, method, reference)
                vars(method).clear()  # free the structure before the next method builds
            rows.append(r)
            print_row(r)
        print(
            f"  ({mesh.faces.shape[0]:,} triangles; reference: {reference['xy'].shape[0]} "
            f"points in {reference['seconds']:.1f} s)",
            flush=True,
        )
    print_fresh(result["fresh"])
    for name, fresh in result["fresh"].items():
        result["goals"][name] = goals(rows, fresh, name)
    print_goals(result["goals"])
    result["load_after"] = os.getloadavg()
    result["rows"] = [asdict(r) for r in rows]
    result["notes"] = {
        "memory": "surfwalk and numpy rows: bytes of the index's own arrays; peers: RSS delta "
        "over the build",
        "rays": "fresh uniform random (x, y) over the mesh's xy bounds, vertical rays from above",
        "misses": f"NaN results among the first {BIG_BATCH:,} random rays plus "
        f"{SPECIAL_POINTS:,} vertices and {SPECIAL_POINTS:,} edge midpoints",
        "max_err_m": f"max |z - exact reference| over {REFERENCE_POINTS} points",
    }
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(result, indent=1))
    print(f"wrote {args.json}; load average after {result['load_after'][0]:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
