"""Which faces of a surface are walkable: the mask, and the ways to give it.

A Surface's ``walkable`` is None (every face is walkable: only the ground rules apply) or an
(m,) bool array: ground queries only ever answer with faces where it is True, and the other faces
are obstacles (surface/obstacles.py). The ways to give it:

- an (m,) bool array-like (numpy bool, or Python ``True``/``False`` values);
- a ``range`` or ``slice`` of face indices (e.g. ``range(2040)``: the first 2,040 faces);
- from a file (``Surface.load(path, walkable=...)``): a face range written ``"START:STOP"``
  (either end may be left out, as in Python), or the name of a scene node or mesh (glTF, GLB,
  OBJ objects), several separated by commas; see :func:`surfwalk.surface.loaders.load_surface`.
"""

from __future__ import annotations

import re
from typing import Any

import numpy as np
from numpy.typing import NDArray

from surfwalk.errors import SurfaceError

Walkable = Any
"""What the ``walkable`` arguments take: None, an (m,) bool mask, a range or a slice."""

_RANGE_TEXT = re.compile(r"^\s*(-?\d*)\s*:\s*(-?\d*)\s*$")


def face_range_text(text: str) -> slice | None:
    """The slice written ``"START:STOP"`` (e.g. ``"0:2040"``, ``":2040"``), or None."""
    match = _RANGE_TEXT.match(text)
    if match is None:
        return None
    start, stop = (int(g) if g else None for g in match.groups())
    return slice(start, stop)


def walkable_mask(walkable: Walkable, n_faces: int, label: str) -> NDArray[np.bool_] | None:
    """The (n_faces,) read-only bool mask for a ``walkable`` argument (None stays None)."""
    if walkable is None:
        return None
    if isinstance(walkable, str):
        raise SurfaceError(
            f"{label}: walkable={walkable!r}: node names apply to files (Surface.load); "
            "give a bool mask or a range of faces"
        )
    if isinstance(walkable, range | slice):
        rows = np.arange(n_faces)[walkable if isinstance(walkable, slice) else _as_slice(walkable)]
        if isinstance(walkable, range) and (
            len(walkable) and (min(walkable) < 0 or max(walkable) >= n_faces)
        ):
            raise SurfaceError(
                f"{label}: walkable {walkable!r} is outside the {n_faces:,} faces (0..{n_faces - 1})"
            )
        mask = np.zeros(n_faces, dtype=bool)
        mask[rows] = True
    else:
        try:
            arr = np.asarray(walkable)
        except (TypeError, ValueError):
            arr = np.asarray(None)
        if arr.dtype != np.bool_:
            raise SurfaceError(
                f"{label}: walkable must be an ({n_faces},) bool mask or a range of faces, "
                f"got {'dtype ' + str(arr.dtype) if arr.ndim else type(walkable).__name__}"
            )
        if arr.shape != (n_faces,):
            raise SurfaceError(
                f"{label}: walkable mask must have shape ({n_faces},) (one per face), "
                f"got {arr.shape}"
            )
        mask = arr.copy()
    mask.setflags(write=False)
    return mask


def _as_slice(r: range) -> slice:
    return slice(r.start, r.stop, r.step)


def partial(mask: NDArray[np.bool_] | None) -> bool:
    """True when a mask leaves some face out (None and all-True masks walk everywhere)."""
    return mask is not None and not bool(mask.all())
