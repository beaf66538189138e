"""Rotations and rigid motions over numpy arrays.

Conventions (as in the core): 6-vectors are ``[linear; angular]`` (twists ``[v; w]``, wrenches ``[f; n]``);
a transform ``T = a_from_b`` maps coordinates in frame b to frame a and composes right to left;
roll-pitch-yaw is URDF's ``R = Rz(yaw) Ry(pitch) Rx(roll)``; quaternions are ``[w, x, y, z]``. Every
function accepts a leading batch axis (``(n, 3, 3)`` rotations, ``(n, 4, 4)`` transforms, ...). Inputs that
must be rotations or rigid transforms are checked to 1e-6 and rejected with ``armkit.ArmkitError``.
"""

from armkit import _core

_NAMES = [
    "rpy_to_matrix",
    "matrix_to_rpy",
    "zyz_to_matrix",
    "matrix_to_zyz",
    "axis_angle_to_matrix",
    "rotvec_to_matrix",
    "matrix_to_rotvec",
    "quat_to_matrix",
    "matrix_to_quat",
    "quat_multiply",
    "quat_conjugate",
    "quat_normalize",
    "axis_angle_to_quat",
    "rotvec_to_quat",
    "quat_to_rotvec",
    "interpolate_rotation",
    "nearest_rotation",
    "exp_so3",
    "log_so3",
    "left_jacobian_so3",
    "left_jacobian_inv_so3",
    "exp_se3",
    "log_se3",
    "skew",
    "unskew",
    "adjoint",
    "transform_twist",
    "transform_wrench",
    "inverse_transform",
]

globals().update({n: getattr(_core, n) for n in _NAMES})


def matrix_to_axis_angle(R):
    """(axis (3,), angle) of the rotation matrix ``R`` ((3, 3) or a batch (n, 3, 3)), angle in [0, pi] (axis +x at
    angle 0). Batched: (n, 3), (n,)."""
    out = _core._matrix_to_axis_angle(R)
    return out[..., :3], out[..., 3]


def quat_to_axis_angle(quat):
    """(axis (3,), angle) of the quaternion ``quat`` (``[w, x, y, z]``, (4,) or a batch (n, 4); normalised
    first), angle in [0, pi]."""
    out = _core._quat_to_axis_angle(quat)
    return out[..., :3], out[..., 3]


__all__ = _NAMES + ["matrix_to_axis_angle", "quat_to_axis_angle"]
