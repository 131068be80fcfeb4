"""What a single walker derives from its pose: heading, matrices, height over ground, settled.

A mixin for Walker and the plain-Python ReferenceWalker: each provides ``position``,
``orientation``, ``target_position``, ``target_orientation`` and ``ground``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from surfwalk import pose
from surfwalk.motion import interpolation as interp

Vec = NDArray[np.float64]


class PoseViews:
    """heading, model_matrix, target_matrix, height_over_ground, settled from the pose."""

    position: Any
    orientation: Any
    target_position: Any
    target_orientation: Any
    ground: Any

    @property
    def heading(self) -> float:
        """Yaw (rad) of the current orientation, counter-clockwise from +X."""
        return pose.yaw_of(self.orientation)

    @property
    def model_matrix(self) -> Vec:
        """world_from_body (4, 4) of the current pose: the lecture's ``_modelMatrix``."""
        return pose.pose_to_matrix(self.position, self.orientation)

    @property
    def target_matrix(self) -> Vec:
        """world_from_body (4, 4) of the target pose (rigid): the lecture's ``_target_matrix``."""
        return pose.pose_to_matrix(self.target_position, self.target_orientation)

    @property
    def height_over_ground(self) -> float:
        """Current z minus the ground z under it (m); math.inf where there is no ground."""
        g = self.ground
        return math.inf if g is None else float(self.position[2] - g.z)

    @property
    def settled(self) -> bool:
        """True when the current pose is within the lecture's stop tolerances of the target."""
        return interp.settled(
            self.position, self.orientation, self.target_position, self.target_orientation
        )
