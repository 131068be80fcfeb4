"""surfwalk: smooth, ground-hugging locomotion over any triangle surface.

The public API, re-exported; see README.md and docs/CONVENTIONS.md.
"""

import os

# numba's OpenMP threads spin-wait between parallel kernels by default; with 2 cores and a render
# loop beside them that doubled a crowd tick (47 ms instead of 11 at 100,000 walkers). It takes
# effect only if set before numba's first parallel kernel runs, so it is set here, on import.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

from surfwalk.camera import CameraRig, FollowCamera, OrbitCamera, SpringArmCamera
from surfwalk.errors import DisplayError, ScriptError, SurfaceError, SurfwalkError, UsageError
from surfwalk.export.gltf import write_drive_glb
from surfwalk.motion import (
    ACTIONS,
    MODES,
    STATUSES,
    Clock,
    FpsMeter,
    KeyRepeat,
    MotionParams,
    Walker,
)
from surfwalk.motion.script import Script, load_script, parse_script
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
from surfwalk.surface import TERRAINS, GroundHit, Surface, resolve_terrain, terrain

__version__ = "0.1.0"


def __getattr__(name: str) -> object:
    """``Crowd`` is imported on first use (it compiles or loads numba kernels)."""
    if name == "Crowd":
        from surfwalk.motion.crowd import Crowd

        return Crowd
    raise AttributeError(f"module 'surfwalk' has no attribute {name!r}")


__all__ = [
    "ACTIONS",
    "MODES",
    "STATUSES",
    "TERRAINS",
    "CameraRig",
    "Clock",
    "Crowd",
    "DisplayError",
    "FollowCamera",
    "FpsMeter",
    "GroundHit",
    "KeyRepeat",
    "MotionParams",
    "OrbitCamera",
    "Script",
    "ScriptError",
    "SpringArmCamera",
    "Surface",
    "SurfaceError",
    "SurfwalkError",
    "UsageError",
    "Walker",
    "__version__",
    "lerp",
    "load_script",
    "matrix_from_quat",
    "matrix_to_pose",
    "parse_script",
    "pose_to_matrix",
    "quat_from_axis_angle",
    "quat_from_matrix",
    "quat_from_yaw",
    "quat_multiply",
    "quat_rotate",
    "resolve_terrain",
    "slerp",
    "terrain",
    "write_drive_glb",
]
