"""The README's API example runs as written, and says what it does."""

import math
import re
from pathlib import Path

import numpy as np

README = Path(__file__).resolve().parents[1] / "README.md"


def test_readme_api_example_runs():
    text = README.read_text(encoding="utf-8")
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert blocks, "README has no python example"
    namespace: dict = {}
    exec(compile(blocks[0], "README.md", "exec"), namespace)
    w = namespace["w"]
    # "held 1 s: 12 key events, 6 m": forward along +x from (0, 0) on hills
    assert math.isclose(w.target_position[0], 6.0, abs_tol=1e-12)
    assert math.isclose(w.position[0], 6.0, abs_tol=1e-12)
    assert namespace["crowd"].positions.shape == (10_000, 3)
    np.testing.assert_allclose(namespace["p"], w.position)


def test_readme_commands_exist():
    text = README.read_text(encoding="utf-8")
    assert "pip install -e . && surfwalk" in text
    assert "./scripts/test.sh" in text
    ci = (README.parent / ".ci" / "run").read_text(encoding="utf-8")
    assert "./scripts/test.sh" in ci
