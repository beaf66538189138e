"""Rotations and rigid motions over numpy arrays.

Conventions (as in the core): 6-vectors are ``[linear; angular]`` (twists ``[v; w]``, wrenches ``[f; n]``);
a transform ``T = a_from_b`` maps coordinates in frame b to frame a and composes right to left;
roll-pitch-yaw is URDF's ``R = Rz(yaw) Ry(pitch) Rx(roll)``. Every function accepts a leading batch axis
(``(n, 3, 3)`` rotations, ``(n, 4, 4)`` transforms, ...). Inputs that must be rotations or rigid
transforms are checked to 1e-6 and rejected with ``armkit.ArmkitError``.
"""

from armkit import _core

_NAMES = [
    "rpy_to_matrix",
    "matrix_to_rpy",
    "zyz_to_matrix",
    "matrix_to_zyz",
    "axis_angle_to_matrix",
    "matrix_to_axis_angle",
    "rotvec_to_matrix",
    "matrix_to_rotvec",
    "quat_to_matrix",
    "matrix_to_quat",
    "quat_multiply",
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

# Functions the compiled core provides (a few conversions may land later than others).
__all__ = [n for n in _NAMES if hasattr(_core, n)]
globals().update({n: getattr(_core, n) for n in __all__})
