"""Shared helpers for the surface tests: the Roaming Ralph data, hand-made meshes, a PNG writer.

The Ralph meshes ship in the repository, in ``data/ralph/`` (Panda3D's Roaming Ralph terrain, BSD
licence; see its README). They are required: a missing file fails the tests that use them, it does
not skip them.
"""

from __future__ import annotations

import struct
import zlib
from pathlib import Path

import numpy as np
import pytest
from numpy.typing import NDArray

RALPH_DATA = Path(__file__).resolve().parents[2] / "data" / "ralph"
RALPH_GROUND = RALPH_DATA / "ralph_world_ground.ply"
RALPH_ALL = RALPH_DATA / "ralph_world_all.ply"


def shared_file(path: Path) -> Path:
    """The path, or a test failure that says where the shared data was looked for."""
    if not path.is_file():
        pytest.fail(f"test data missing: {path} (it ships in <repo>/data/ralph)")
    return path


@pytest.fixture
def ralph_ground_path() -> Path:
    return shared_file(RALPH_GROUND)


@pytest.fixture
def ralph_all_path() -> Path:
    return shared_file(RALPH_ALL)


@pytest.fixture
def read_ply():
    """The independent binary PLY reader below."""
    return read_binary_ply


@pytest.fixture
def make_grid_mesh():
    """The independent grid builder below."""
    return grid_mesh


@pytest.fixture
def write_png():
    """The hand-made grayscale PNG writer below."""
    return write_png_gray


def read_binary_ply(path: Path) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """An independent reader for the Ralph files' exact layout (double xyz, uchar+int faces)."""
    data = path.read_bytes()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode("ascii").splitlines()
    assert "format binary_little_endian 1.0" in header
    n_vertices = int(next(h for h in header if h.startswith("element vertex")).split()[-1])
    n_faces = int(next(h for h in header if h.startswith("element face")).split()[-1])
    vertices = np.frombuffer(data, dtype="<f8", count=3 * n_vertices, offset=end).reshape(-1, 3)
    record = np.dtype([("n", "u1"), ("idx", "<i4", (3,))])
    faces = np.frombuffer(data, dtype=record, count=n_faces, offset=end + 24 * n_vertices)
    assert (faces["n"] == 3).all()
    return vertices.astype(np.float64), faces["idx"].astype(np.int64)


def grid_mesh(
    nx: int, ny: int, dx: float = 1.0, dy: float = 1.0, z=None
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """A regular grid of (nx+1) x (ny+1) vertices, each cell split along its (i,j)-(i+1,j+1)
    diagonal, built here independently of the heightfield code. z(x, y) gives heights."""
    xs, ys = np.meshgrid(np.arange(nx + 1) * dx, np.arange(ny + 1) * dy)
    zs = np.zeros_like(xs) if z is None else z(xs, ys)
    vertices = np.column_stack([xs.ravel(), ys.ravel(), zs.ravel()])
    faces = []
    for j in range(ny):
        for i in range(nx):
            a = j * (nx + 1) + i
            b, c, d = a + 1, a + nx + 2, a + nx + 1
            faces += [(a, b, c), (a, c, d)]
    return vertices, np.array(faces, dtype=np.int64)


def write_png_gray(path: Path, pixels: NDArray, bit_depth: int) -> None:
    """A grayscale PNG written by hand (zlib + struct), so the PNG test does not trust Pillow's
    writer: colour type 0, filter 0 on every row, big-endian samples for 16 bit."""
    rows, cols = pixels.shape
    sample = ">u2" if bit_depth == 16 else "u1"
    raw = b"".join(b"\x00" + pixels[r].astype(sample).tobytes() for r in range(rows))

    def chunk(kind: bytes, body: bytes) -> bytes:
        crc = zlib.crc32(kind + body) & 0xFFFFFFFF
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", crc)

    ihdr = struct.pack(">IIBBBBB", cols, rows, bit_depth, 0, 0, 0, 0)
    path.write_bytes(
        b"\x89PNG\r\n\x1a\n"
        + chunk(b"IHDR", ihdr)
        + chunk(b"IDAT", zlib.compress(raw))
        + chunk(b"IEND", b"")
    )
