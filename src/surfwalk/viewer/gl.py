"""OpenGL contexts and the one place matrices are converted for the GPU.

``offscreen_context()`` makes a headless EGL context (no display needed);
``window_context()`` wraps the current glfw window's context. Both raise a one-line
``DisplayError`` naming ``surfwalk drive`` when no OpenGL 3.3 core context can be had.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike


def matrix_bytes(m: ArrayLike) -> bytes:
    """A float64 (4, 4) column-vector matrix as column-major float32 bytes for a GLSL ``mat4``."""
    raise NotImplementedError


def offscreen_context() -> object:
    """A standalone EGL OpenGL >= 3.3 core context (no display needed)."""
    raise NotImplementedError


def window_context() -> object:
    """The moderngl context of the glfw window current on this thread (OpenGL >= 3.3)."""
    raise NotImplementedError
