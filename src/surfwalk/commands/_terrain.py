"""The options every subcommand shares for reading a terrain file (heightmap scale, up axis)."""

from __future__ import annotations

import argparse
import math
from typing import Any

from surfwalk.errors import UsageError
from surfwalk.surface.limits import GB


def add_file_options(parser: argparse.ArgumentParser) -> None:
    """Add --cell-size, --z-scale, --origin, --up, --key, --walkable and --max-memory (they apply
    to --terrain PATH)."""
    g = parser.add_argument_group("terrain files")
    g.add_argument(
        "--cell-size",
        type=float,
        nargs="+",
        metavar=("DX", "DY"),
        help="heightmap files: cell size (m) along x, and along y if it differs: DX or DX DY "
        "(default 1 m)",
    )
    g.add_argument(
        "--z-scale",
        type=float,
        metavar="M/UNIT",
        help="heightmap files: metres per stored height unit (default 1 m/unit)",
    )
    g.add_argument(
        "--origin",
        type=float,
        nargs=2,
        metavar=("X0", "Y0"),
        help="heightmap files: world x, y (m) of the south-west corner (default 0 0)",
    )
    g.add_argument(
        "--up",
        choices=("y", "z"),
        metavar="y|z",
        help="mesh files: the file's up axis, y or z (default z; glTF: y)",
    )
    g.add_argument(
        "--key",
        metavar="NAME",
        help=".npz files: the name of the array to read (default: the first)",
    )
    g.add_argument(
        "--max-memory",
        type=float,
        metavar="GB",
        help="memory a heightmap file or a --crowd may plan to use (default: half the available "
        "memory)",
    )
    g.add_argument(
        "--walkable",
        metavar="NODE|START:STOP",
        help="the faces that are ground; the others block the walker: a glTF/GLB node or mesh "
        "name (comma-separated for several) or a face range, e.g. 0:2040 (default: all faces)",
    )


#: The file options and their flags; none of them applies to a built-in terrain.
FILE_FLAGS = {
    "cell_size": "--cell-size",
    "z_scale": "--z-scale",
    "origin": "--origin",
    "up": "--up",
    "key": "--key",
    "walkable": "--walkable",
    "max_memory": "--max-memory",
}


#: File options that also apply elsewhere (a --crowd's memory), so a built-in terrain takes them.
GENERAL_OPTIONS = frozenset({"max_memory"})


def file_options(args: argparse.Namespace) -> dict[str, Any]:
    """The given file options as keyword arguments of ``surface.loaders.load_surface``.

    An empty terrain argument is refused (it is not "the default"); options given with a
    built-in terrain (``args.terrain``) are refused, not ignored; which
    option applies to which file format the loader checks.
    """
    from surfwalk.surface.terrains import TERRAINS

    terrain = getattr(args, "terrain", None)
    if terrain is not None and not terrain.strip():
        flag = "PATH|NAME" if getattr(args, "command", None) == "info" else "--terrain"
        raise UsageError(
            f"{flag} {terrain!r}: empty (give {', '.join(TERRAINS)} or a mesh or heightmap file)"
        )
    given = [
        flag
        for name, flag in FILE_FLAGS.items()
        if getattr(args, name, None) is not None and name not in GENERAL_OPTIONS
    ]
    if given and terrain in TERRAINS:
        raise UsageError(
            f"{', '.join(given)}: for terrain files only, not the built-in terrain {terrain!r}"
        )
    out: dict[str, Any] = {}
    cell = getattr(args, "cell_size", None)
    if cell is not None:
        if len(cell) not in (1, 2):
            raise UsageError(f"--cell-size: give DX or DX DY, got {len(cell)} numbers")
        if not all(math.isfinite(c) and c > 0 for c in cell):
            raise UsageError(f"--cell-size: must be positive, got {' '.join(map(str, cell))}")
        out["cell_size"] = (cell[0], cell[-1])
    z_scale = getattr(args, "z_scale", None)
    if z_scale is not None:
        if not (math.isfinite(z_scale) and z_scale != 0):
            raise UsageError(f"--z-scale: must be a finite non-zero number, got {z_scale}")
        out["z_scale"] = z_scale
    origin = getattr(args, "origin", None)
    if origin is not None:
        if not all(math.isfinite(o) for o in origin):
            raise UsageError(f"--origin: must be finite, got {origin[0]} {origin[1]}")
        out["origin"] = (origin[0], origin[1])
    max_memory = getattr(args, "max_memory", None)
    if max_memory is not None:
        if not (math.isfinite(max_memory) and max_memory > 0):
            raise UsageError(f"--max-memory: must be a positive number of GB, got {max_memory}")
        out["max_memory"] = max_memory * GB
    for name in ("up", "key", "walkable"):
        value = getattr(args, name, None)
        if value is not None:
            out[name] = value
    return out
