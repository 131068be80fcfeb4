"""One headless OpenGL context for the viewer tests (EGL, no display), as moderngl's own tests do.

No skip: a machine without EGL / Mesa fails these tests (CI installs Mesa)."""

from __future__ import annotations

from collections.abc import Iterator

import moderngl
import pytest


@pytest.fixture(scope="session")
def gl_ctx() -> Iterator[moderngl.Context]:
    """A standalone EGL OpenGL 3.3+ core context, shared by the whole session."""
    ctx = moderngl.create_standalone_context(backend="egl", require=330)
    yield ctx
    ctx.release()
