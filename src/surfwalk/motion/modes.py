"""The (mode, per_frame) pairs a comparison, a study or the viewer's compare drives, by their labels.

``linear-per-frame`` is the lecture's frame-counted linear split, ``linear`` the time-based one;
``none`` has no frame-counted form. The order is the viewer's M-key cycle (``motion.MODES``).
"""

from __future__ import annotations

from surfwalk.errors import UsageError
from surfwalk.motion.interpolation import MODES

#: Suffix of a frame-counted mode's label.
PER_FRAME_SUFFIX = "-per-frame"
#: The word for every mode.
ALL = "all"

ModePair = tuple[str, bool]


def mode_label(mode: str, per_frame: bool) -> str:
    """``"linear-per-frame"``, ``"exponential"``, ``"none"`` (as in trajectory-<label>.csv)."""
    return mode + (PER_FRAME_SUFFIX if per_frame and mode != "none" else "")


def mode_labels() -> tuple[str, ...]:
    """The labels of every pair of ``MODES``, in its order."""
    return tuple(mode_label(m, p) for m, p in MODES)


def parse_modes(text: str, what: str = "--modes") -> list[ModePair]:
    """``"all"`` or comma-separated labels → (mode, per_frame) pairs, in the order given."""
    words = [w.strip().lower() for w in text.split(",") if w.strip()]
    if words == [ALL]:
        return [(m, bool(p)) for m, p in MODES]
    by_label = {mode_label(m, p): (m, bool(p)) for m, p in MODES}
    pairs: list[ModePair] = []
    for w in words:
        if w not in by_label:
            raise UsageError(
                f"{what} {text!r}: unknown mode {w!r} (expected {ALL} or some of "
                f"{', '.join(by_label)})"
            )
        if by_label[w] not in pairs:
            pairs.append(by_label[w])
    if not pairs:
        raise UsageError(f"{what} {text!r}: no mode given")
    return pairs
