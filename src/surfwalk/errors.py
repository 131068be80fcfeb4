"""Errors that surfwalk reports to a user: one line, naming the file or argument and what is wrong."""

from __future__ import annotations


class SurfwalkError(Exception):
    """Base of every error meant for the user; the CLI prints it as one line and exits non-zero."""


class SurfaceError(SurfwalkError):
    """A mesh or heightmap cannot be loaded or used (missing file, bad format, NaN vertices, ...)."""


class ScriptError(SurfwalkError):
    """A key script cannot be parsed (unknown key, negative duration, ...)."""


class UsageError(SurfwalkError):
    """A command-line argument or API argument has a bad value."""


class DisplayError(SurfwalkError):
    """No display or no OpenGL 3.3 context could be had."""


class OutputError(SurfwalkError):
    """An output file cannot be written (a directory or symbolic link at its name, no space, ...)."""
