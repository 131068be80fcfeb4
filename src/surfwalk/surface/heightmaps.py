"""Heightmap files: ``.npy``, ``.npz`` (numpy, never pickle) and grayscale PNG (Pillow).

``.npy`` holds one array; ``.npz`` the array named ``key`` or else the first one; both are read
with ``allow_pickle=False`` (loading never executes data). PNG must be grayscale, 8-bit (mode L)
or 16-bit (I;16); the height is the raw pixel value (0..255 or 0..65535, not normalised). An
RGB(A) or palette PNG is accepted only when its three channels are equal (gray stored as colour);
alpha is ignored; a real colour image is an error.

The array's shape is read from the file's header first (the PNG header, the ``.npy`` header, or
the header of the ``.npz`` member) and checked against the memory limit (surface/limits.py)
before anything is decoded.
"""

from __future__ import annotations

import zipfile
from pathlib import Path
from typing import IO, Any

import numpy as np
from numpy.typing import NDArray

from surfwalk.errors import SurfaceError
from surfwalk.surface.files import check_file, one_line
from surfwalk.surface.limits import check_heightmap_size

HEIGHTMAP_SUFFIXES = (".npy", ".npz", ".png")

NPY_MAGIC = b"\x93NUMPY"
"""The first bytes of every .npy file (and .npz member)."""

NPY_MAX_HEADER = 100_000
"""Largest .npy header read (bytes; numpy's own default is 10,000)."""

#: PIL modes read directly as grayscale heights.
_GRAY_MODES = ("L", "I;16", "I;16B", "I;16L", "I;16N", "I", "F")
#: PIL modes accepted only when their colour channels are equal.
_COLOUR_MODES = ("RGB", "RGBA", "LA", "P", "PA")


def read_heightmap(
    path: str | Path, key: str | None = None, *, max_memory: float | None = None
) -> NDArray[np.float64]:
    """The raw array of a heightmap file as float64 (not checked for NaN; any ndim).

    ``max_memory`` (bytes) replaces the default memory limit (surface/limits.py)."""
    p = Path(path)
    suffix = check_file(p, HEIGHTMAP_SUFFIXES)
    if key is not None and suffix != ".npz":
        raise SurfaceError(f"{p}: key applies to .npz files only")
    if suffix == ".png":
        data = _read_png(p, max_memory)
    elif suffix == ".npy":
        data = _read_npy(p, max_memory)
    else:
        data = _read_npz(p, key, max_memory)
    if data.dtype.kind not in "iuf":
        raise SurfaceError(f"{p}: heightmap must hold numbers, got dtype {data.dtype}")
    return np.asarray(data, dtype=np.float64)


def _npy_header(p: Path, f: IO[bytes], what: str) -> tuple[tuple[int, ...], np.dtype[Any]]:
    """(shape, dtype) from a .npy header, leaving f at the start of the data."""
    start = f.read(len(NPY_MAGIC))
    if start != NPY_MAGIC:
        raise SurfaceError(f"{p}: cannot read as npy: {what} is not a NumPy array (no .npy header)")
    f.seek(-len(NPY_MAGIC), 1)
    try:
        version = np.lib.format.read_magic(f)
        if version == (1, 0):
            shape, _, dtype = np.lib.format.read_array_header_1_0(f, max_header_size=NPY_MAX_HEADER)
        else:
            shape, _, dtype = np.lib.format.read_array_header_2_0(f, max_header_size=NPY_MAX_HEADER)
    except Exception as exc:  # ValueError: a corrupt header
        raise SurfaceError(
            f"{p}: cannot read as npy: {what} has a corrupt header: {one_line(exc)}"
        ) from exc
    if dtype.hasobject:
        raise SurfaceError(f"{p}: {what} holds Python objects, not numbers (refused: pickle)")
    return tuple(int(n) for n in shape), dtype


def _read_npy(p: Path, max_memory: float | None) -> NDArray[Any]:
    with open(p, "rb") as f:
        shape, _ = _npy_header(p, f, "the file")
    check_heightmap_size(p, shape, max_memory)
    try:
        return np.asarray(np.load(p, allow_pickle=False))
    except Exception as exc:  # truncated data
        raise SurfaceError(f"{p}: cannot read as npy: {one_line(exc)}") from exc


def _read_npz(p: Path, key: str | None, max_memory: float | None) -> NDArray[Any]:
    try:
        archive = zipfile.ZipFile(p)
    except Exception as exc:  # zipfile.BadZipFile, OSError
        raise SurfaceError(f"{p}: cannot read as npz: {one_line(exc)}") from exc
    with archive:
        names = [n[: -len(".npy")] for n in archive.namelist() if n.endswith(".npy")]
        if not names:
            raise SurfaceError(f"{p}: .npz archive holds no arrays")
        if key is not None and key not in names:
            raise SurfaceError(f"{p}: no array {key!r} in the archive (it has: {', '.join(names)})")
        name = names[0] if key is None else key
        try:
            with archive.open(name + ".npy") as member:  # seekable: the zip file is
                shape, _ = _npy_header(p, member, f"array {name!r}")
                check_heightmap_size(p, shape, max_memory)
                member.seek(0)
                return np.asarray(np.lib.format.read_array(member, allow_pickle=False))
        except SurfaceError:
            raise
        except Exception as exc:  # corrupt members, CRC errors, truncated data
            raise SurfaceError(
                f"{p}: cannot read array {name!r} from .npz: {one_line(exc)}"
            ) from exc


def _read_png(p: Path, max_memory: float | None) -> NDArray[Any]:
    from PIL import Image

    limit = Image.MAX_IMAGE_PIXELS
    Image.MAX_IMAGE_PIXELS = None  # the size is checked below, against the memory limit
    try:
        with Image.open(p) as img:
            check_heightmap_size(p, (img.size[1], img.size[0]), max_memory)
            img.load()
            mode = img.mode
            if mode in _GRAY_MODES:
                return np.array(img)
            if mode not in _COLOUR_MODES:
                raise SurfaceError(f"{p}: PNG mode {mode} is not a grayscale heightmap")
            rgb = np.array(img.convert("RGBA" if mode in ("P", "PA") else img.mode))
    except SurfaceError:
        raise
    except Exception as exc:  # PIL.UnidentifiedImageError, truncated or corrupt data
        raise SurfaceError(f"{p}: cannot read as PNG: {one_line(exc)}") from exc
    finally:
        Image.MAX_IMAGE_PIXELS = limit
    if mode in ("LA",):
        return rgb[..., 0]
    if not (np.array_equal(rgb[..., 0], rgb[..., 1]) and np.array_equal(rgb[..., 0], rgb[..., 2])):
        raise SurfaceError(
            f"{p}: PNG is a colour image (mode {mode}); a heightmap must be grayscale (8 or 16 bit)"
        )
    return rgb[..., 0]
