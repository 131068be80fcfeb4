"""``Trajectory``: one row per frame of a headless drive, and its CSV (trajectory.csv)."""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from surfwalk.outputs import atomic_open

Vec = NDArray[np.float64]

#: A frame within this of a time (s) counts as at that time (frame times are i / fps in float64).
FRAME_TIME_TOLERANCE_S = 1e-9

#: Columns of trajectory.csv, in order.
CSV_COLUMNS = (
    "t",
    "x",
    "y",
    "z",
    "qw",
    "qx",
    "qy",
    "qz",
    "target_x",
    "target_y",
    "target_z",
    "ground_z",
    "height_error",
    "mode",
    "per_frame",
    "keys",
    "status",
)


@dataclass
class Trajectory:
    """One row per frame: times (N,), positions (N, 3), orientations (N, 4) w,x,y,z, targets
    (N, 3), ground height under the object (N,) (NaN where none), and per-row mode, keys, status.

    ``height`` is the wanted height over ground (m); ``height_error = z - ground_z - height``.
    """

    t: Vec
    position: Vec
    orientation: Vec
    target_position: Vec
    ground_z: Vec
    height: float
    mode: list[str]
    per_frame: list[bool]
    keys: list[str]
    status: list[str]
    target_orientation: Vec | None = None
    """(N, 4) target orientations w,x,y,z (None if not recorded)."""
    start_position: Vec | None = None
    """(3,) where the walker was before the first frame's events (None: the first row)."""
    info: dict[str, Any] = field(default_factory=dict)

    def __len__(self) -> int:
        return int(self.t.shape[0])

    @property
    def height_error(self) -> Vec:
        """z − ground_z − height (m), NaN where there is no ground."""
        err: Vec = self.position[:, 2] - self.ground_z - self.height
        return err

    @property
    def distance_travelled(self) -> float:
        """Length of the path (m): 3-D segments from the start position through every frame."""
        return self.distance_until(math.inf)

    def distance_until(self, t_end: float) -> float:
        """Length of the path (m) from the start position through the frames with t <= t_end
        (within ``FRAME_TIME_TOLERANCE_S``)."""
        n = int(np.searchsorted(self.t, t_end + FRAME_TIME_TOLERANCE_S, side="right"))
        pts = self.position[:n]
        if self.start_position is not None:
            pts = np.vstack((self.start_position, pts))
        if len(pts) < 2:
            return 0.0
        return float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum())

    @property
    def speed(self) -> Vec:
        """(N,) speed (m/s) over the frame ending at each row: |p_i - p_(i-1)| / (t_i - t_(i-1));
        NaN on the first row (no frame before it)."""
        v = np.full(len(self), np.nan)
        if len(self) > 1:
            step = np.linalg.norm(np.diff(self.position, axis=0), axis=1)
            v[1:] = step / np.diff(self.t)
        return v

    @property
    def lag(self) -> Vec:
        """(N,) distance (m) from the shown position to the target: how far it trails the keys."""
        lag: Vec = np.linalg.norm(self.target_position - self.position, axis=1)
        return lag

    @property
    def frames_without_ground(self) -> int:
        """How many frames found no ground under the object (ground_z NaN)."""
        return int(np.count_nonzero(np.isnan(self.ground_z)))

    @property
    def max_abs_height_error(self) -> float:
        """max |height_error| over the frames that have ground (m); NaN if none has."""
        err = np.abs(self.height_error)
        return float(np.nanmax(err)) if np.any(np.isfinite(err)) else math.nan

    def to_gltf(
        self,
        path: str | Path,
        surface: Any,
        *,
        target: bool = True,
        crowd: Any = None,
        crowd_cap: int | None = None,
    ) -> Path:
        """Write the drive as binary glTF (drive.glb: the terrain of ``surface``, the walker and,
        with ``target``, its target animated; ``crowd``: a ``CrowdTrajectory`` whose walkers, at
        most ``crowd_cap`` of them (default ``export.gltf.DEFAULT_CROWD_CAP``), get a node each);
        atomically."""
        from surfwalk.export.gltf import DEFAULT_CROWD_CAP, write_trajectory_glb

        cap = DEFAULT_CROWD_CAP if crowd_cap is None else crowd_cap
        return write_trajectory_glb(
            path, self, surface, target=target, crowd=crowd, crowd_cap=cap
        ).path

    def write_csv(self, path: str | Path) -> Path:
        """Write trajectory.csv (columns ``CSV_COLUMNS``, floats round-trip exactly; atomically)."""
        p = Path(path)
        err = self.height_error
        with atomic_open(p, newline="") as f:
            w = csv.writer(f)
            w.writerow(CSV_COLUMNS)
            for i in range(len(self)):
                nums = (
                    self.t[i],
                    *self.position[i],
                    *self.orientation[i],
                    *self.target_position[i],
                    self.ground_z[i],
                    err[i],
                )
                w.writerow(
                    [
                        *(repr(float(v)) for v in nums),
                        self.mode[i],
                        int(self.per_frame[i]),
                        self.keys[i],
                        self.status[i],
                    ]
                )
        return p
