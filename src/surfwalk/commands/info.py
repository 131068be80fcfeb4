"""``surfwalk info PATH|NAME``: size, bounds, triangle count and the problems of a surface.

A file is read raw (before the checks a Surface makes), so NaN vertices or faces past the vertex
array are reported, not fatal to the command. Exit status: 0 when the surface can be used
(problems such as open edges are only listed), 1 when it cannot (NaN vertices, bad face indices,
a bad heightmap, or no ground to stand on: ``Surface.ground_problem``, the rule ``drive`` and
``view`` apply). A file that cannot be read at all (missing, unknown format, corrupt) is a
one-line error (exit 2, from the CLI).
"""

from __future__ import annotations

import argparse
import math
import sys
import warnings
from pathlib import Path
from typing import Any, TextIO

import numpy as np

from surfwalk.commands._terrain import add_file_options, file_options
from surfwalk.errors import SurfaceError
from surfwalk.surface.surface import Surface

EXIT_OK = 0
EXIT_UNUSABLE = 1

#: Width of the label column in the report.
LABEL_WIDTH = 14


def register(subparsers: Any) -> None:
    """Add the ``info`` subcommand to the CLI's subparsers."""
    p = subparsers.add_parser(
        "info",
        help="size, bounds, triangle count and problems of a terrain or mesh/heightmap file",
        description="Print the size, bounds and triangle count of a surface and the problems "
        "found in it (degenerate triangles, NaN vertices, boundary edges, unreferenced vertices, "
        "...). Exit status 0 when the surface is usable, 1 when it is not.",
    )
    p.add_argument("terrain", metavar="PATH|NAME", help="a built-in terrain name or a file")
    add_file_options(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace, out: TextIO | None = None) -> int:
    """Print the report for ``args.terrain``; return the exit status."""
    stream = sys.stdout if out is None else out
    options = file_options(args)  # checked as drive and view check them
    lines, usable = report_lines(
        args.terrain,
        cell_size=getattr(args, "cell_size", None),
        z_scale=options.get("z_scale", 1.0),
        up=options.get("up"),
        key=options.get("key"),
        walkable=options.get("walkable"),
        origin=options.get("origin"),
        max_memory=options.get("max_memory"),
    )
    stream.write("\n".join(lines) + "\n")
    return EXIT_OK if usable else EXIT_UNUSABLE


def _row(label: str, value: str) -> str:
    return f"  {label:<{LABEL_WIDTH}}{value}"


def _bounds_rows(bounds: Any) -> list[str]:
    if bounds is None:
        return [_row("bounds", "none (no finite vertices in faces)")]
    lo, hi = bounds
    return [
        _row(f"{axis}", f"{lo[i]:.6g} … {hi[i]:.6g}  ({hi[i] - lo[i]:.6g} m)")
        for i, axis in enumerate("xyz")
    ]


def report_lines(
    arg: str,
    *,
    cell_size: list[float] | None = None,
    z_scale: float = 1.0,
    up: str | None = None,
    key: str | None = None,
    walkable: str | None = None,
    origin: tuple[float, float] | None = None,
    max_memory: float | None = None,
) -> tuple[list[str], bool]:
    """The report's lines for a terrain name or file, and whether the surface is usable."""
    from surfwalk.surface import loaders, terrains
    from surfwalk.surface.diagnostics import diagnose

    surface = None
    heightmap_problem = None
    mask = None  # the walkable faces of a mesh file
    if arg in terrains.TERRAINS:
        surface = terrains.terrain(arg)
        title = f"{arg} (built-in terrain)"
        vertices, faces = surface.vertices, surface.faces
    else:
        path = Path(arg)
        suffix = path.suffix.lower()
        if not path.exists() and suffix == "":
            raise SurfaceError(
                f"{arg}: not a built-in terrain ({', '.join(terrains.TERRAINS)}) and no such file"
            )
        title = str(path)
        if cell_size is not None and len(cell_size) not in (1, 2):
            raise SurfaceError(f"--cell-size: give DX or DX DY, got {len(cell_size)} numbers")
        if suffix in loaders.HEIGHTMAP_SUFFIXES:
            z = loaders.read_heightmap(path, key=key, max_memory=max_memory)
            if z.ndim != 2 or min(z.shape) < 2:
                heightmap_problem = f"heightmap must be 2-D and at least 2x2, got shape {z.shape}"
            elif not np.isfinite(z).all():
                bad = int(np.count_nonzero(~np.isfinite(z)))
                heightmap_problem = f"{bad:,} NaN or infinite heights (cannot be used)"
            if heightmap_problem is not None:
                lines = [title, _row("heightmap", f"shape {z.shape}"), "  problems:"]
                return [*lines, f"    - {heightmap_problem}"], False
            size = None if cell_size is None else (cell_size * 2)[:2]
            surface = loaders.load_surface(
                path,
                cell_size=size,
                z_scale=z_scale,
                key=key,
                walkable=walkable,
                origin=origin,
                max_memory=max_memory,
            )
            vertices, faces = surface.vertices, surface.faces
        elif suffix in loaders.MESH_SUFFIXES:
            vertices, faces, parts = loaders.read_scene(path, up=up)
            mask = loaders.walkable_from_file(walkable, parts, len(faces), path)
            if z_scale != 1.0:
                vertices = vertices * np.array([1.0, 1.0, z_scale])
        else:
            loaders.load_surface(path)  # raises: unknown format
            raise AssertionError("unreachable")
    report = diagnose(vertices, faces)
    if surface is None and not report.fatal:
        start = loaders.known_start(arg) if z_scale == 1.0 and up is None else None
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # degenerate triangles are listed below instead
            surface = Surface(vertices, faces, name=title, default_start=start, walkable=mask)
    mask = None if surface is None else surface.walkable

    lines = [
        title,
        _row("vertices", f"{report.n_vertices:,}"),
        _row("triangles", f"{report.n_faces:,}"),
        *_bounds_rows(report.bounds),
    ]
    grid = None if surface is None else surface.heightfield
    if grid is not None:
        lines.append(
            _row(
                "heightfield",
                f"{grid.rows} rows x {grid.cols} columns, cells {grid.dx:.6g} x {grid.dy:.6g} m",
            )
        )
    else:
        lines.append(_row("heightfield", "no (triangle mesh)"))
    if mask is not None:
        walk = int(mask.sum())
        lines.append(
            _row(
                "walkable", f"{walk:,} of {len(mask):,} triangles ({len(mask) - walk:,} obstacles)"
            )
        )
    ground_problem = None if surface is None else surface.ground_problem()
    if surface is not None and ground_problem is None:
        x, y, heading = surface.default_start
        lines.append(_row("start", f"({x:.6g}, {y:.6g}), heading {math.degrees(heading):.4g}°"))
    problems = report.problems()
    if ground_problem is not None:  # the rule drive and view apply (Surface.check_usable)
        problems.insert(0, f"{ground_problem} (cannot be used)")
    if problems:
        lines.append("  problems:")
        lines.extend(f"    - {p}" for p in problems)
    else:
        lines.append("  problems:     none found")
    return lines, not report.fatal and ground_problem is None
