"""glTF files may only use files in their own folder: the URI check made before trimesh reads one.

A glTF (``.gltf`` JSON, or the JSON chunk of a ``.glb``) names its buffers and images by URI.
Some trimesh versions resolve any URI (an absolute path, ``..``, ``file://``), so a file could
make surfwalk read ``/etc/passwd`` as vertex data. Before trimesh sees the file, every buffer and
image URI is checked here, whatever trimesh version is installed: ``data:`` URIs are kept; any
other scheme, an absolute path, or a path that resolves (``..`` and symlinks followed, also after
percent-decoding) outside the folder of the file is refused with a one-line SurfaceError.
"""

from __future__ import annotations

import json
import re
import struct
from pathlib import Path
from typing import Any
from urllib.parse import unquote

from surfwalk.errors import SurfaceError

GLB_MAGIC = b"glTF"
GLB_JSON_CHUNK = b"JSON"
_SCHEME = re.compile(r"^[A-Za-z][A-Za-z0-9+.\-]*:")


def gltf_json(path: Path) -> dict[str, Any] | None:
    """The JSON document of a .gltf or .glb file; None when the file is not valid glTF (trimesh
    then reports what is wrong with it). An empty file is a SurfaceError."""
    data = path.read_bytes()
    if not data:
        raise SurfaceError(f"{path}: empty file")
    if path.suffix.lower() == ".glb":
        if len(data) < 20 or data[:4] != GLB_MAGIC or data[16:20] != GLB_JSON_CHUNK:
            return None
        (length,) = struct.unpack_from("<I", data, 12)
        data = data[20 : 20 + length]
    try:
        doc = json.loads(data.decode("utf-8-sig"))
    except (UnicodeDecodeError, ValueError):
        return None
    return doc if isinstance(doc, dict) else None


def check_gltf_uris(path: Path) -> None:
    """Refuse a glTF whose buffers or images refer to anything outside its own folder."""
    doc = gltf_json(path)
    if doc is None:
        return
    folder = path.resolve().parent
    for kind in ("buffers", "images"):
        items = doc.get(kind)
        if not isinstance(items, list):
            continue
        for i, item in enumerate(items):
            uri = item.get("uri") if isinstance(item, dict) else None
            if uri is None or (isinstance(uri, str) and uri.startswith("data:")):
                continue
            what = f"{kind[:-1]} {i}"
            if not isinstance(uri, str):
                raise SurfaceError(f"{path}: {what} has a uri that is not a string")
            for text in {uri, unquote(uri)}:
                _check_one(path, folder, what, uri, text)


def _check_one(path: Path, folder: Path, what: str, uri: str, text: str) -> None:
    outside = f"{path}: {what} refers to {uri!r}, outside the file's folder"
    rule = "(a glTF file may only use files next to it, or data: URIs)"
    if _SCHEME.match(text) or text.startswith(("/", "\\")) or "\x00" in text:
        raise SurfaceError(f"{outside} {rule}")
    target = (folder / text).resolve()
    if not target.is_relative_to(folder):
        raise SurfaceError(f"{outside} {rule}")
