"""Type stub of armkit.spatial: the rotation and rigid-motion helpers of armkit._core, re-exported
(spatial.py copies them into its namespace at import, which a type checker cannot follow)."""

from typing import Tuple

from numpy.typing import ArrayLike, NDArray
import numpy as np

from armkit._core import rpy_to_matrix as rpy_to_matrix
from armkit._core import matrix_to_rpy as matrix_to_rpy
from armkit._core import zyz_to_matrix as zyz_to_matrix
from armkit._core import matrix_to_zyz as matrix_to_zyz
from armkit._core import axis_angle_to_matrix as axis_angle_to_matrix
from armkit._core import rotvec_to_matrix as rotvec_to_matrix
from armkit._core import matrix_to_rotvec as matrix_to_rotvec
from armkit._core import quat_to_matrix as quat_to_matrix
from armkit._core import matrix_to_quat as matrix_to_quat
from armkit._core import quat_multiply as quat_multiply
from armkit._core import quat_conjugate as quat_conjugate
from armkit._core import quat_normalize as quat_normalize
from armkit._core import axis_angle_to_quat as axis_angle_to_quat
from armkit._core import rotvec_to_quat as rotvec_to_quat
from armkit._core import quat_to_rotvec as quat_to_rotvec
from armkit._core import interpolate_rotation as interpolate_rotation
from armkit._core import nearest_rotation as nearest_rotation
from armkit._core import exp_so3 as exp_so3
from armkit._core import log_so3 as log_so3
from armkit._core import left_jacobian_so3 as left_jacobian_so3
from armkit._core import left_jacobian_inv_so3 as left_jacobian_inv_so3
from armkit._core import exp_se3 as exp_se3
from armkit._core import log_se3 as log_se3
from armkit._core import skew as skew
from armkit._core import unskew as unskew
from armkit._core import adjoint as adjoint
from armkit._core import transform_twist as transform_twist
from armkit._core import transform_wrench as transform_wrench
from armkit._core import inverse_transform as inverse_transform

def matrix_to_axis_angle(R: ArrayLike) -> Tuple[NDArray[np.float64], NDArray[np.float64]]: ...
def quat_to_axis_angle(quat: ArrayLike) -> Tuple[NDArray[np.float64], NDArray[np.float64]]: ...

__all__ = ["rpy_to_matrix", "matrix_to_rpy", "zyz_to_matrix", "matrix_to_zyz", "axis_angle_to_matrix", "rotvec_to_matrix", "matrix_to_rotvec", "quat_to_matrix", "matrix_to_quat", "quat_multiply", "quat_conjugate", "quat_normalize", "axis_angle_to_quat", "rotvec_to_quat", "quat_to_rotvec", "interpolate_rotation", "nearest_rotation", "exp_so3", "log_so3", "left_jacobian_so3", "left_jacobian_inv_so3", "exp_se3", "log_se3", "skew", "unskew", "adjoint", "transform_twist", "transform_wrench", "inverse_transform", "matrix_to_axis_angle", "quat_to_axis_angle"]
