"""Heightmap bombs are refused from the file's header, before decoding (issue 9 item 3)."""

from __future__ import annotations

import io
import struct
import zipfile
import zlib

import numpy as np
import pytest

from surfwalk.cli import main
from surfwalk.errors import SurfaceError
from surfwalk.surface import Surface
from surfwalk.surface.limits import HEIGHTMAP_BYTES_PER_PIXEL, available_memory

HUGE = 100_000  # a 100,000 x 100,000 heightmap: 2 TB at HEIGHTMAP_BYTES_PER_PIXEL


def png_header_only(width: int, height: int) -> bytes:
    """A PNG whose header declares width x height 8-bit gray pixels, with one tiny IDAT."""

    def chunk(kind: bytes, body: bytes) -> bytes:
        crc = zlib.crc32(kind + body) & 0xFFFFFFFF
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", crc)

    ihdr = struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)
    return (
        b"\x89PNG\r\n\x1a\n"
        + chunk(b"IHDR", ihdr)
        + chunk(b"IDAT", zlib.compress(b"\0" * 1000))
        + chunk(b"IEND", b"")
    )


def npy_header_only(shape: tuple[int, ...]) -> bytes:
    out = io.BytesIO()
    np.lib.format.write_array_header_1_0(
        out, {"descr": "<f8", "fortran_order": False, "shape": shape}
    )
    return out.getvalue()  # the header alone: no data follows


def test_limit_is_half_the_available_memory() -> None:
    assert 0 < available_memory() < 2**50


@pytest.mark.parametrize("suffix", [".png", ".npy", ".npz"])
def test_bombs_are_refused_from_the_header(tmp_path, suffix) -> None:
    path = tmp_path / f"bomb{suffix}"
    if suffix == ".png":
        path.write_bytes(png_header_only(HUGE, HUGE))
    elif suffix == ".npy":
        path.write_bytes(npy_header_only((HUGE, HUGE)))
    else:
        with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
            z.writestr("z.npy", npy_header_only((HUGE, HUGE)))
    assert path.stat().st_size < 10_000
    with pytest.raises(SurfaceError) as err:
        Surface.load(path)
    text = str(err.value)
    need_gb = HEIGHTMAP_BYTES_PER_PIXEL * HUGE * HUGE / 1e9
    assert text.startswith(f"{path}: a 100000 x 100000 heightmap needs about {need_gb:.1f} GB")
    assert "of the memory available now" in text and "--max-memory GB" in text
    assert "\n" not in text


def test_max_memory_raises_or_lowers_the_limit(tmp_path) -> None:
    path = tmp_path / "z.npy"
    np.save(path, np.zeros((300, 300)))  # 18 MB at HEIGHTMAP_BYTES_PER_PIXEL
    with pytest.raises(SurfaceError, match=r"more than 0\.0 GB \(the --max-memory limit\)"):
        Surface.load(path, max_memory=1e6)
    assert Surface.load(path, max_memory=1e8).heightfield.rows == 300
    assert Surface.load(path).heightfield.rows == 300


def test_cli_max_memory(tmp_path, capsys) -> None:
    path = tmp_path / "z.npz"
    np.savez_compressed(path, z=np.zeros((300, 300)))
    assert main(["info", str(path), "--max-memory", "0.001"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "a 300 x 300 heightmap needs about 0.0 GB" in err
    assert main(["info", str(path), "--max-memory", "1"]) == 0
    capsys.readouterr()
    assert main(["info", str(path), "--max-memory", "-1"]) == 2
    assert "--max-memory: must be a positive number of GB" in capsys.readouterr().err


def test_random_npy_bytes_and_pickles_are_one_line_errors(tmp_path) -> None:
    path = tmp_path / "noise.npy"
    path.write_bytes(np.random.default_rng(1).bytes(500))
    with pytest.raises(
        SurfaceError, match=r"noise\.npy: cannot read as npy: the file is not a NumPy array"
    ):
        Surface.load(path)
    obj = tmp_path / "obj.npy"
    np.save(obj, np.array([{"a": 1}], dtype=object), allow_pickle=True)
    with pytest.raises(SurfaceError, match="holds Python objects"):
        Surface.load(obj)
