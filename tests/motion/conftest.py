"""Fixtures for the motion tests (helpers live in motion_support.py, importable by name)."""

from __future__ import annotations

import pytest
from motion_support import AnalyticSurface, dome, plane


@pytest.fixture
def flat() -> AnalyticSurface:
    """z = 0 on [-100, 100]²."""
    return plane()


@pytest.fixture
def curved() -> AnalyticSurface:
    """A convex spherical cap of radius 20 m on [-10, 10]²."""
    return dome()
