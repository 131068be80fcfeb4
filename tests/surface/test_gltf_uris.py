"""glTF buffers and images may only come from the file's own folder (issue 9 item 1)."""

from __future__ import annotations

import base64
import json
import struct
from pathlib import Path

import numpy as np
import pytest

from surfwalk.errors import SurfaceError
from surfwalk.surface import Surface

TRIANGLE = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]], dtype="<f4")  # Y-up


def triangle_bin() -> bytes:
    return TRIANGLE.tobytes() + struct.pack("<3H", 0, 1, 2) + b"\0\0"


def gltf_doc(uri: str, image_uri: str | None = None) -> dict:
    doc = {
        "asset": {"version": "2.0"},
        "scenes": [{"nodes": [0]}],
        "scene": 0,
        "nodes": [{"mesh": 0, "name": "ground"}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
        "buffers": [{"uri": uri, "byteLength": 44}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 36},
            {"buffer": 0, "byteOffset": 36, "byteLength": 6},
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
             "min": [0, 0, -1], "max": [1, 0, 0]},
            {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"},
        ],
    }  # fmt: skip
    if image_uri is not None:
        doc["images"] = [{"uri": image_uri}]
    return doc


def write_gltf(folder: Path, uri: str, image_uri: str | None = None) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "model.gltf"
    path.write_text(json.dumps(gltf_doc(uri, image_uri)))
    return path


def write_glb(folder: Path, uri: str) -> Path:
    """A .glb whose JSON names an external buffer (allowed by the format)."""
    folder.mkdir(parents=True, exist_ok=True)
    body = json.dumps(gltf_doc(uri)).encode()
    body += b" " * (-len(body) % 4)
    data = struct.pack("<I4s", len(body), b"JSON") + body
    path = folder / "model.glb"
    path.write_bytes(struct.pack("<4sII", b"glTF", 2, 12 + len(data)) + data)
    return path


@pytest.fixture
def secret(tmp_path) -> Path:
    """A file outside the model's folder that parses as the triangle's buffer."""
    path = tmp_path / "secret.bin"
    path.write_bytes(triangle_bin())
    return path


def test_buffers_next_to_the_file_and_data_uris_load(tmp_path) -> None:
    folder = tmp_path / "models"
    folder.mkdir()
    (folder / "tri.bin").write_bytes(triangle_bin())
    (folder / "sub").mkdir()
    (folder / "sub" / "tri_b.bin").write_bytes(triangle_bin())
    data_uri = "data:application/octet-stream;base64," + base64.b64encode(triangle_bin()).decode()
    for uri in ("tri.bin", "sub/tri_b.bin", "./sub/../tri.bin", data_uri):
        s = Surface.load(write_gltf(folder, uri))
        np.testing.assert_array_equal(s.vertices, [[0, 0, 0], [1, 0, 0], [0, 1, 0]])


@pytest.mark.parametrize("make", [write_gltf, write_glb])
def test_uris_outside_the_folder_are_refused(tmp_path, secret, make) -> None:
    folder = tmp_path / "models"
    folder.mkdir()
    (folder / "link.bin").symlink_to(secret)
    for uri in (
        str(secret),  # absolute
        "../secret.bin",
        "sub/../../secret.bin",
        "%2e%2e/secret.bin",  # percent-encoded ..
        f"file://{secret}",
        "link.bin",  # a symlink out of the folder
        "http://example.com/secret.bin",
    ):
        path = make(folder, uri)
        with pytest.raises(SurfaceError) as err:
            Surface.load(path)
        message = str(err.value)
        assert message.startswith(f"{path}: buffer 0 refers to {uri!r}, outside the file's folder")
        assert "\n" not in message


def test_image_uris_outside_are_refused(tmp_path, secret) -> None:
    folder = tmp_path / "models"
    (tmp_path / "models").mkdir()
    (folder / "tri.bin").write_bytes(triangle_bin())
    path = write_gltf(folder, "tri.bin", image_uri="../secret.png")
    with pytest.raises(SurfaceError, match=r"image 0 refers to '\.\./secret\.png', outside"):
        Surface.load(path)


def test_empty_gltf_names_the_file(tmp_path) -> None:
    for name in ("model.gltf", "model.glb"):
        path = tmp_path / name
        path.write_bytes(b"")
        with pytest.raises(SurfaceError, match=rf"^{path}: empty file$"):
            Surface.load(path)
