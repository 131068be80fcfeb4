"""Pose math: quaternions, 4x4 rigid transforms, slerp.

Conventions (docs/CONVENTIONS.md): world right-handed, Z up; body x forward, y left, z up; metres,
seconds, radians. Matrices are numpy float64 (4, 4) acting on column vectors
(``p_world = world_from_body @ p_body``), translation in ``M[:3, 3]``. Quaternions are float64 (4,)
arrays (w, x, y, z), Hamilton product, active rotation, unit length; ``q`` and ``-q`` are the same
rotation.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

Vec = NDArray[np.float64]

#: Below this |sin(angle)| slerp falls back to a normalized lerp (the two rotations are parallel
#: to within float64 noise; the slerp formula would divide by ~0).
SLERP_LERP_THRESHOLD = 1e-6

#: A matrix column shorter than this (metres per metre) counts as zero scale: no rotation can be
#: read from it.
MIN_SCALE = 1e-12

IDENTITY_QUAT: Vec = np.array([1.0, 0.0, 0.0, 0.0])


def quat(w: float, x: float, y: float, z: float) -> Vec:
    """A quaternion array (w, x, y, z), normalized."""
    return normalize_quat(np.array([w, x, y, z], dtype=np.float64))


def normalize_quat(q: ArrayLike) -> Vec:
    """q / |q|; raises ValueError for a zero or non-finite quaternion."""
    a = np.asarray(q, dtype=np.float64)
    n = float(np.linalg.norm(a))
    if not math.isfinite(n) or n == 0.0:
        raise ValueError(f"cannot normalize quaternion {a.tolist()}")
    return a / n


def quat_from_axis_angle(axis: ArrayLike, angle: float) -> Vec:
    """The rotation by ``angle`` radians about ``axis`` (right-hand rule)."""
    a = np.asarray(axis, dtype=np.float64)
    n = float(np.linalg.norm(a))
    if n == 0.0:
        raise ValueError("rotation axis has zero length")
    s = math.sin(angle / 2.0) / n
    return np.array([math.cos(angle / 2.0), a[0] * s, a[1] * s, a[2] * s])


def quat_from_yaw(yaw: float) -> Vec:
    """Rotation about +Z by ``yaw`` radians, counter-clockwise from +X seen from above."""
    return np.array([math.cos(yaw / 2.0), 0.0, 0.0, math.sin(yaw / 2.0)])


def quat_multiply(a: ArrayLike, b: ArrayLike) -> Vec:
    """Hamilton product a·b: the rotation b first, then a."""
    aw, ax, ay, az = np.asarray(a, dtype=np.float64)
    bw, bx, by, bz = np.asarray(b, dtype=np.float64)
    return np.array(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ]
    )


def quat_conjugate(q: ArrayLike) -> Vec:
    """The inverse rotation of a unit quaternion."""
    w, x, y, z = np.asarray(q, dtype=np.float64)
    return np.array([w, -x, -y, -z])


def quat_rotate(q: ArrayLike, v: ArrayLike) -> Vec:
    """The vector v (3,) rotated by q."""
    qv = np.concatenate(([0.0], np.asarray(v, dtype=np.float64)))
    return quat_multiply(quat_multiply(q, qv), quat_conjugate(q))[1:]


def quat_angle(a: ArrayLike, b: ArrayLike) -> float:
    """The angle in radians of the rotation that takes a to b (sign of q ignored), in [0, pi]."""
    d = abs(float(np.dot(normalize_quat(a), normalize_quat(b))))
    return 2.0 * math.acos(min(1.0, d))


def same_hemisphere(q: ArrayLike, reference: ArrayLike) -> Vec:
    """q or -q, whichever is in the hemisphere of ``reference`` (dot >= 0): same rotation."""
    a = np.asarray(q, dtype=np.float64)
    return -a if float(np.dot(a, np.asarray(reference, dtype=np.float64))) < 0.0 else a.copy()


def matrix_from_quat(q: ArrayLike) -> Vec:
    """The 4x4 rotation matrix of q (glm::mat4_cast), translation zero. q need not be unit."""
    w, x, y, z = normalize_quat(q)
    m = np.eye(4)
    m[:3, :3] = [
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ]
    return m


def rotation_part(m: ArrayLike) -> Vec:
    """The rotation of a 4x4 (or 3x3) matrix with its per-axis scale removed (3, 3).

    Columns are divided by their lengths (Gram-Schmidt keeps the result orthonormal when the matrix
    has a little shear or float noise); a mirror (det < 0) keeps its rotation and drops the flip.
    """
    a = np.asarray(m, dtype=np.float64)[:3, :3]
    if not np.all(np.isfinite(a)):
        raise ValueError("matrix has non-finite entries")
    x, y = a[:, 0], a[:, 1]
    nx = float(np.linalg.norm(x))
    if nx < MIN_SCALE:
        raise ValueError("matrix has a zero-length x axis")
    x = x / nx
    y = y - np.dot(y, x) * x
    ny = float(np.linalg.norm(y))
    if ny < MIN_SCALE:
        raise ValueError("matrix x and y axes are parallel")
    y = y / ny
    return np.column_stack((x, y, np.cross(x, y)))


def quat_from_matrix(m: ArrayLike, previous: ArrayLike | None = None) -> Vec:
    """The rotation of a 4x4 (or 3x3) matrix as a unit quaternion (glm::quat_cast's meaning).

    Scale is stripped first, so a scaled model matrix gives its true rotation (glm's quat_cast would
    not). With ``previous`` the result is kept in that quaternion's hemisphere, so a sequence of
    nearly equal matrices gives a continuous sequence of quaternions.
    """
    r = rotation_part(m)
    # Shepperd's method: pick the largest of 4w², 4x², 4y², 4z² to divide by (numerically safe).
    tr = r[0, 0] + r[1, 1] + r[2, 2]
    cands = (tr, r[0, 0], r[1, 1], r[2, 2])
    k = int(np.argmax(cands))
    if k == 0:
        s = 2.0 * math.sqrt(max(0.0, 1.0 + tr))
        q = [0.25 * s, (r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s]
    elif k == 1:
        s = 2.0 * math.sqrt(max(0.0, 1.0 + r[0, 0] - r[1, 1] - r[2, 2]))
        q = [(r[2, 1] - r[1, 2]) / s, 0.25 * s, (r[0, 1] + r[1, 0]) / s, (r[0, 2] + r[2, 0]) / s]
    elif k == 2:
        s = 2.0 * math.sqrt(max(0.0, 1.0 + r[1, 1] - r[0, 0] - r[2, 2]))
        q = [(r[0, 2] - r[2, 0]) / s, (r[0, 1] + r[1, 0]) / s, 0.25 * s, (r[1, 2] + r[2, 1]) / s]
    else:
        s = 2.0 * math.sqrt(max(0.0, 1.0 + r[2, 2] - r[0, 0] - r[1, 1]))
        q = [(r[1, 0] - r[0, 1]) / s, (r[0, 2] + r[2, 0]) / s, (r[1, 2] + r[2, 1]) / s, 0.25 * s]
    out = normalize_quat(q)
    if previous is not None:
        out = same_hemisphere(out, previous)
    elif out[0] < 0.0:
        out = -out  # canonical sign: w >= 0
    return out


def pose_to_matrix(p: ArrayLike, q: ArrayLike) -> Vec:
    """world_from_body (4, 4) from position p (3,) and orientation q (w, x, y, z)."""
    m = matrix_from_quat(q)
    m[:3, 3] = np.asarray(p, dtype=np.float64)
    return m


def matrix_to_pose(m: ArrayLike, previous: ArrayLike | None = None) -> tuple[Vec, Vec]:
    """(position (3,), orientation (4,)) of a 4x4 matrix; scale is ignored (see quat_from_matrix)."""
    a = np.asarray(m, dtype=np.float64)
    return a[:3, 3].copy(), quat_from_matrix(a, previous)


def lerp(a: ArrayLike, b: ArrayLike, t: float) -> Vec:
    """a + (b - a)·t, for positions (any shape)."""
    a_ = np.asarray(a, dtype=np.float64)
    return a_ + (np.asarray(b, dtype=np.float64) - a_) * t


def slerp(q0: ArrayLike, q1: ArrayLike, t: float) -> Vec:
    """Shortest-path spherical interpolation from q0 (t=0) to q1 (t=1); unit result, never NaN.

    The sign of q1 is flipped when dot(q0, q1) < 0 so the path is the short way round; nearly
    parallel inputs fall back to a normalized lerp. (glm::slerp also takes the short path.)
    """
    a = normalize_quat(q0)
    b = normalize_quat(q1)
    d = float(np.dot(a, b))
    if d < 0.0:
        b, d = -b, -d
    d = min(1.0, d)
    theta = math.acos(d)
    s = math.sin(theta)
    if s < SLERP_LERP_THRESHOLD:
        return normalize_quat(a + (b - a) * t)
    wa = math.sin((1.0 - t) * theta) / s
    wb = math.sin(t * theta) / s
    return normalize_quat(wa * a + wb * b)


def yaw_of(q: ArrayLike) -> float:
    """Heading in radians of the body x axis projected on the XY plane, counter-clockwise from +X."""
    fwd = quat_rotate(q, (1.0, 0.0, 0.0))
    return math.atan2(fwd[1], fwd[0])


def invert_rigid(m: ArrayLike) -> Vec:
    """Inverse of a rigid transform (rotation + translation), exact and cheaper than inv()."""
    a = np.asarray(m, dtype=np.float64)
    out = np.eye(4)
    rt = a[:3, :3].T
    out[:3, :3] = rt
    out[:3, 3] = -rt @ a[:3, 3]
    return out


def translation(v: ArrayLike) -> Vec:
    """The 4x4 matrix that translates by v (3,)."""
    m = np.eye(4)
    m[:3, 3] = np.asarray(v, dtype=np.float64)
    return m


def look_at(eye: ArrayLike, center: ArrayLike, up: ArrayLike) -> Vec:
    """View matrix camera_from_world (glm::lookAt): the camera looks down its -z, y is up."""
    # Plain floats: for 3-vectors Python's arithmetic is several times faster than numpy calls
    # (the viewer's cameras call this every frame).
    ex, ey, ez = np.asarray(eye, dtype=np.float64).tolist()
    cx, cy, cz = np.asarray(center, dtype=np.float64).tolist()
    ux, uy, uz = np.asarray(up, dtype=np.float64).tolist()
    fx, fy, fz = cx - ex, cy - ey, cz - ez
    fn = math.sqrt(fx * fx + fy * fy + fz * fz)
    if fn == 0.0:
        raise ValueError("look_at: eye and center coincide")
    fx, fy, fz = fx / fn, fy / fn, fz / fn
    sx, sy, sz = fy * uz - fz * uy, fz * ux - fx * uz, fx * uy - fy * ux  # f x up
    sn = math.sqrt(sx * sx + sy * sy + sz * sz)
    if sn < MIN_SCALE:
        raise ValueError("look_at: up is parallel to the view direction")
    sx, sy, sz = sx / sn, sy / sn, sz / sn
    vx, vy, vz = sy * fz - sz * fy, sz * fx - sx * fz, sx * fy - sy * fx  # s x f
    return np.array(
        [
            [sx, sy, sz, -(sx * ex + sy * ey + sz * ez)],
            [vx, vy, vz, -(vx * ex + vy * ey + vz * ez)],
            [-fx, -fy, -fz, fx * ex + fy * ey + fz * ez],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def perspective(fovy: float, aspect: float, near: float, far: float) -> Vec:
    """OpenGL projection matrix (glm::perspective): fovy in radians, clip z in [-w, w]."""
    if not (fovy > 0 and aspect > 0 and 0 < near < far):
        raise ValueError(f"perspective: bad fovy={fovy}, aspect={aspect}, near={near}, far={far}")
    f = 1.0 / math.tan(fovy / 2.0)
    m = np.zeros((4, 4))
    m[0, 0] = f / aspect
    m[1, 1] = f
    m[2, 2] = (far + near) / (near - far)
    m[2, 3] = 2.0 * far * near / (near - far)
    m[3, 2] = -1.0
    return m
