"""surfwalk: smooth, ground-hugging locomotion over any triangle surface.

The public API, re-exported; see README.md and docs/CONVENTIONS.md.
"""

from surfwalk.errors import ScriptError, SurfaceError, SurfwalkError, UsageError
from surfwalk.pose import (
    lerp,
    matrix_from_quat,
    matrix_to_pose,
    pose_to_matrix,
    quat_from_axis_angle,
    quat_from_matrix,
    quat_from_yaw,
    quat_multiply,
    quat_rotate,
    slerp,
)

__version__ = "0.1.0"

__all__ = [
    "ScriptError",
    "SurfaceError",
    "SurfwalkError",
    "UsageError",
    "__version__",
    "lerp",
    "matrix_from_quat",
    "matrix_to_pose",
    "pose_to_matrix",
    "quat_from_axis_angle",
    "quat_from_matrix",
    "quat_from_yaw",
    "quat_multiply",
    "quat_rotate",
    "slerp",
]
