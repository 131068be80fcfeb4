"""OpenGL contexts, shader sources, and the one place matrices are converted for the GPU.

``offscreen_context()`` makes a headless EGL context (no display needed);
``window_context()`` wraps the current glfw window's context. Both raise a one-line
``DisplayError`` naming ``surfwalk drive`` when no OpenGL 3.3 core context can be had.
"""

from __future__ import annotations

import re
from importlib import resources
from typing import Any

import moderngl
import numpy as np
from numpy.typing import ArrayLike

from surfwalk.errors import DisplayError

#: The OpenGL version the shaders need (``#version 330 core``), as moderngl's version code.
REQUIRED_GL_VERSION = 330

_HEADLESS_HINT = "use `surfwalk drive` for the headless alternative"


def matrix_bytes(m: ArrayLike) -> bytes:
    """A float64 (4, 4) column-vector matrix as column-major float32 bytes for a GLSL ``mat4``.

    This is the only place a matrix is converted for the GPU: numpy is row-major, GLSL's mat4 is
    column-major, so the transpose's rows are the matrix's columns.
    """
    a = np.asarray(m, dtype=np.float64)
    if a.shape != (4, 4):
        raise ValueError(f"matrix_bytes: expected a (4, 4) matrix, got shape {a.shape}")
    return np.ascontiguousarray(a.T, dtype=np.float32).tobytes()


#: A shader line ``#include "file.glsl"``: replaced by that file of ``viewer/shaders/`` (GLSL has
#: no include of its own; shared functions live in one file so the programs cannot drift apart).
_INCLUDE = re.compile(r'^#include "([\w.]+)"[ \t]*$', re.MULTILINE)


def shader_source(name: str) -> str:
    """The text of ``viewer/shaders/<name>`` (a package resource), its ``#include`` lines replaced
    by the files they name."""
    text = resources.files("surfwalk.viewer").joinpath("shaders", name).read_text("utf-8")
    return _INCLUDE.sub(lambda m: shader_source(m.group(1)), text)


def set_uniform(prog: moderngl.Program, name: str, value: Any) -> None:
    """Set a uniform the compiler kept (unused uniforms are optimized away); bytes are written
    as they are (a ``matrix_bytes`` matrix)."""
    try:
        uniform = prog[name]
    except KeyError:
        return
    if isinstance(value, bytes):
        uniform.write(value)  # type: ignore[union-attr]
    else:
        uniform.value = value  # type: ignore[union-attr]


def program(ctx: moderngl.Context, vertex: str, fragment: str) -> moderngl.Program:
    """A shader program from two files in ``viewer/shaders/``."""
    return ctx.program(vertex_shader=shader_source(vertex), fragment_shader=shader_source(fragment))


def _check_version(ctx: moderngl.Context, what: str) -> moderngl.Context:
    if ctx.version_code < REQUIRED_GL_VERSION:
        found = ctx.version_code
        ctx.release()
        raise DisplayError(
            f"{what}: OpenGL {found // 100}.{found % 100 // 10} found, 3.3 needed; {_HEADLESS_HINT}"
        )
    return ctx


def offscreen_context() -> moderngl.Context:
    """A standalone EGL OpenGL >= 3.3 core context (no display needed)."""
    try:
        # moderngl's stub types ``backend`` as a dict; it takes a name (documented usage).
        ctx = moderngl.create_standalone_context(
            backend="egl",  # type: ignore[arg-type]
            require=REQUIRED_GL_VERSION,
        )
    except Exception as exc:  # moderngl raises plain Exception for every EGL failure
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise DisplayError(
            f"offscreen OpenGL: no EGL OpenGL 3.3 context ({first}); {_HEADLESS_HINT}"
        ) from None
    return _check_version(ctx, "offscreen OpenGL")


def window_context() -> moderngl.Context:
    """The moderngl context of the glfw window current on this thread (OpenGL >= 3.3)."""
    try:
        ctx = moderngl.create_context(require=REQUIRED_GL_VERSION)
    except Exception as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise DisplayError(
            f"window OpenGL: no OpenGL 3.3 context ({first}); {_HEADLESS_HINT}"
        ) from None
    return _check_version(ctx, "window OpenGL")
