"""MkDocs hooks for surfwalk's docs (mkdocs.yml ``hooks:``).

- ``index.md`` is the README, with its links made relative to docs/ (``docs/X`` -> ``X``; links to
  files outside docs/, such as ``examples/...``, become code spans naming the file).
- ``reference.md`` is generated from ``surfwalk.__all__``: one mkdocstrings entry per public name,
  grouped by the module that defines it, so a name added to ``__all__`` is documented without
  editing any page. A public name, or a public method or property of a public class, without a
  docstring is logged as a warning, which ``mkdocs build --strict`` turns into a failure.
"""

from __future__ import annotations

import importlib
import inspect
import logging
import re
from pathlib import Path
from typing import Any

from mkdocs.structure.files import File, Files

log = logging.getLogger("mkdocs.hooks.surfwalk")

ROOT = Path(__file__).resolve().parents[1]
#: Reference sections: (module prefix, title), first match wins; the rest go under OTHER.
SECTIONS = (
    ("surfwalk.surface", "Surfaces and ground queries"),
    ("surfwalk.motion", "Motion: walkers, crowds, timing, key scripts"),
    ("surfwalk.camera", "Cameras"),
    ("surfwalk.pose", "Poses: quaternions (w, x, y, z) and 4x4 matrices"),
    ("surfwalk.headless", "Headless drives"),
    ("surfwalk.drive", "Headless drives"),
    ("surfwalk.export", "Exports"),
    ("surfwalk.errors", "Errors"),
)
#: The section of names whose module is not known here (constants such as ACTIONS, MODES).
OTHER = "Constants"
_LINK = re.compile(r"(!?)\[([^\]]*)\]\(([^)\s]+)\)")


def _readme_for_docs(text: str) -> str:
    def fix(m: re.Match[str]) -> str:
        bang, label, target = m.groups()
        if re.match(r"[a-z]+:|#", target):
            return m.group(0)
        if target.startswith("docs/"):
            return f"{bang}[{label}]({target[len('docs/') :]})"
        return f"{label} (`{target}`)" if label != target else f"`{target}`"

    return _LINK.sub(fix, text)


def _defining_path(name: str, obj: Any) -> str:
    """The dotted path mkdocstrings should render for ``surfwalk.<name>``."""
    if inspect.isclass(obj) or inspect.isfunction(obj):
        return f"{obj.__module__}.{obj.__qualname__}"
    return f"surfwalk.{name}"


def _section(path: str) -> str:
    return next((title for prefix, title in SECTIONS if path.startswith(prefix)), OTHER)


def _missing_docstrings(name: str, obj: Any) -> list[str]:
    if not (inspect.isclass(obj) or inspect.isfunction(obj)):
        return []
    missing = [] if inspect.getdoc(obj) else [name]
    if inspect.isclass(obj):
        for attr, value in vars(obj).items():
            if attr.startswith("_"):
                continue
            fn = value.fget if isinstance(value, property) else value
            if isinstance(fn, staticmethod | classmethod):
                fn = fn.__func__
            if inspect.isfunction(fn) and not (fn.__doc__ or "").strip():
                missing.append(f"{name}.{attr}")
    return missing


def reference_markdown() -> str:
    """The API reference page: every name of ``surfwalk.__all__`` under its module's section."""
    sw = importlib.import_module("surfwalk")
    groups: dict[str, list[str]] = {}
    for name in sw.__all__:
        if name.startswith("__"):
            continue
        obj = getattr(sw, name)
        for missing in _missing_docstrings(name, obj):
            log.warning("surfwalk.%s: public API without a docstring", missing)
        path = _defining_path(name, obj)
        groups.setdefault(_section(path), []).append(f"::: {path}\n")
    lines = [
        "# API reference\n",
        "Everything `import surfwalk as sw` exports (`surfwalk.__all__`), from the docstrings. "
        "Conventions: Z up, metres, seconds, radians, quaternions (w, x, y, z); see "
        "[Conventions](CONVENTIONS.md).\n",
    ]
    order = [title for _, title in SECTIONS] + [OTHER]
    for title in dict.fromkeys(order):
        if title in groups:
            lines.append(f"## {title}\n")
            lines.extend(groups[title])
    return "\n".join(lines)


def on_files(files: Files, config: Any) -> Files:
    """Add the generated pages (the README as index.md, reference.md)."""
    readme = _readme_for_docs((ROOT / "README.md").read_text(encoding="utf-8"))
    for uri, content in (("index.md", readme), ("reference.md", reference_markdown())):
        old = files.get_file_from_path(uri)
        if old is not None:
            files.remove(old)
        files.append(File.generated(config, uri, content=content))
    return files
