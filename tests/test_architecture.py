"""docs/ARCHITECTURE.md's layer table is what the code does: every import in src/ points to a layer
the table lets its layer import from (or within its own layer)."""

from __future__ import annotations

import ast
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src" / "surfwalk"
DOC = ROOT / "docs" / "ARCHITECTURE.md"
#: The one lazy import the table names as an exception: ``drive --frames`` renders offscreen.
EXCEPTIONS = {("headless", "viewer.frames")}


def _layers() -> dict[str, tuple[set[str], set[str]]]:
    """{layer: (its modules and packages, the layers it may import from)} from the doc's table."""
    text = DOC.read_text(encoding="utf-8")
    section = text.split("## Layers", 1)[1].split("\n## ", 1)[0]
    layers: dict[str, tuple[set[str], set[str]]] = {}
    for line in section.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) != 3 or cells[0] in ("layer", "---"):
            continue
        name, members, uses = cells
        units = {
            u.removesuffix(".py").rstrip("/")
            for u in re.findall(r"`([^`]+)`", members.split(":")[0])
        }
        layers[name] = (units, {w.strip() for w in uses.split(";")[0].split(",")})
    return layers


def _unit(module: str) -> str:
    """``surfwalk.motion.walker`` → ``motion``; ``surfwalk.pose`` → ``pose``."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    found: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("surfwalk"):
            if node.module == "surfwalk":
                found |= {f"surfwalk.{a.name}" for a in node.names}
            else:
                found.add(node.module)
        elif isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.startswith("surfwalk")}
    return found


def test_every_import_follows_the_documented_layers() -> None:
    layers = _layers()
    layer_of: dict[str, str] = {}
    for name, (units, _) in layers.items():
        for u in units:
            layer_of[u] = name
    assert {"headless", "viewer", "motion", "surface", "commands", "camera"} <= set(layer_of)
    wrong = []
    for path in SRC.rglob("*.py"):
        rel = path.relative_to(SRC)
        unit = rel.parts[0].removesuffix(".py")
        if unit == "__init__":
            continue  # the package re-exports the public API
        src_layer = layer_of[unit]
        allowed = layers[src_layer][1] | {src_layer}
        for module in _imports(path):
            target = _unit(module)
            if target in ("__init__", unit):
                continue
            dst_layer = layer_of[target]
            dotted = ".".join(module.split(".")[1:3])
            ok = dst_layer in allowed or (unit, dotted) in EXCEPTIONS
            if not ok:
                wrong.append(f"{rel} imports {module} ({src_layer} -> {dst_layer})")
    assert not wrong, "\n".join(wrong)
