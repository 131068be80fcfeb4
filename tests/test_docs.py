"""The API reference builds with ``mkdocs build --strict``: a broken reference, a broken link or a
public name without a docstring fails it. The reference page lists ``surfwalk.__all__`` itself."""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
from pathlib import Path

import surfwalk

ROOT = Path(__file__).resolve().parents[1]


def _hooks():
    spec = importlib.util.spec_from_file_location(
        "mkdocs_hooks", ROOT / "tools" / "mkdocs_hooks.py"
    )
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_mkdocs_build_strict(tmp_path: Path) -> None:
    env = {**os.environ, "NO_MKDOCS_2_WARNING": "1", "PYTHONPATH": str(ROOT / "src")}
    run = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "-q", "-d", str(tmp_path / "site")],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert run.returncode == 0, run.stdout + run.stderr
    page = (tmp_path / "site" / "reference" / "index.html").read_text(encoding="utf-8")
    for name in ("Surface", "Walker", "Crowd", "slerp", "CameraRig"):
        assert f'id="{getattr(surfwalk, name).__module__}.{name}"' in page, name
    index = (tmp_path / "site" / "index.html").read_text(encoding="utf-8")
    assert "Locomotion on a Surface" in index


def test_reference_lists_every_public_name() -> None:
    page = _hooks().reference_markdown()
    for name in surfwalk.__all__:
        if not name.startswith("__"):
            assert f".{name}\n" in page, name


def test_a_missing_docstring_is_reported() -> None:
    class Documented:
        """Has one."""

        def method(self) -> None:
            """Has one too."""

        @property
        def bare(self) -> int:
            return 1

    def bare_function() -> None:
        pass

    hooks = _hooks()
    assert hooks._missing_docstrings("Documented", Documented) == ["Documented.bare"]
    assert hooks._missing_docstrings("f", bare_function) == ["f"]


def test_readme_links_are_made_relative_to_docs() -> None:
    fix = _hooks()._readme_for_docs
    assert fix("![a](docs/images/x.png)") == "![a](images/x.png)"
    assert fix("[CONVENTIONS](docs/CONVENTIONS.md)") == "[CONVENTIONS](CONVENTIONS.md)"
    assert (
        fix("[the notebook](examples/lecture.ipynb)") == "the notebook (`examples/lecture.ipynb`)"
    )
    assert fix("[x](https://example.org)") == "[x](https://example.org)"
