"""Type stubs of ``armkit._core``, the compiled half of armkit (checked by ``mypy.stubtest``:
``python -m mypy.stubtest armkit._core``, see ``python/tests/test_stubs.py``).

Results whose type depends on whether an input is batched (a float for one configuration, an array for
a batch) are typed ``Any``; their docstrings give both shapes. Conventions: arrays are float64; ``q``,
``qd``, ``qdd``, ``tau`` are ``(nq,)`` or a batch ``(n, nq)`` and
every result gains the same leading axis ``n`` when an input is batched. Transforms are 4x4 homogeneous
``a_from_b``; 6-vectors are ``[linear; angular]`` (twists ``[v; w]``, wrenches ``[f; n]``); quaternions are
``[w, x, y, z]``; SI units and radians. Frames are named by string, by index, or ``None`` (the end
effector). Errors: ``ArmkitError`` (a ``ValueError``) and its subclasses.
"""

from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union, final

import numpy as np
from numpy.typing import ArrayLike, NDArray

__version__: str
__all__ = [
    "__version__", "ArmkitError", "UrdfError", "ModelError", "ShapeError", "NonFiniteError", "UnknownNameError",
    "SimulationError", "Robot", "IkResult", "load_model", "model_names", "_robot_from_state",
    "rpy_to_matrix", "matrix_to_rpy", "zyz_to_matrix", "matrix_to_zyz", "axis_angle_to_matrix",
    "rotvec_to_matrix", "matrix_to_rotvec", "_matrix_to_axis_angle", "_quat_to_axis_angle",
    "quat_to_matrix", "matrix_to_quat", "quat_multiply", "quat_conjugate", "quat_normalize",
    "axis_angle_to_quat", "rotvec_to_quat", "quat_to_rotvec", "interpolate_rotation", "nearest_rotation",
    "exp_so3", "log_so3", "left_jacobian_so3", "left_jacobian_inv_so3", "exp_se3", "log_se3", "skew",
    "unskew", "adjoint", "transform_twist", "transform_wrench", "inverse_transform", "JointTrajectory",
    "CartesianTrajectory", "_joint_profile", "_joint_polynomial", "_joint_spline", "_joint_lspb_via",
    "_cartesian_line", "_cartesian_arc", "_cartesian_via_poses", "_state_to_state", "_retime", "_state_to_state_via",
    "Controller", "pd_equilibrium",
    "PD", "PDGravity", "PID", "Decentralized", "ComputedTorque", "InverseDynamicsFeedForward", "TaskSpacePD",
    "OperationalSpace", "IKComputedTorque", "DirectForce", "HybridForceMotion", "Impedance", "Admittance",
    "_design_gains", "_reflected_inertia",
    "Simulation", "set_num_threads", "get_num_threads",
    "_base_parameters", "_excitation", "_identify", "_identify_payload", "_predict",
    "solve_continuous_are", "solve_discrete_are", "_LQR", "_lqr_gain", "_lqr_riccati", "_lqr_linearization", "_lqr_poles",
    "TargetFollower",
]

_Array = NDArray[np.float64]
_Frame = Union[str, int, None]
_Rows = Union[str, Sequence[int], None]

# ------------------------------------------------------------------------------------------------
# Errors

class ArmkitError(ValueError):
    """Base class of every error armkit raises (a ValueError)."""

class UrdfError(ArmkitError):
    """A URDF document could not be turned into a robot (names the line and the element)."""

class ModelError(ArmkitError):
    """A robot description (DH table, frame, model) is inconsistent, or above armkit's size limits."""

class ShapeError(ArmkitError):
    """An array has the wrong shape or cannot be read as float64 numbers."""

class NonFiniteError(ArmkitError):
    """An input contains NaN or infinity, or finite inputs gave a non-finite result (an overflow)."""

class UnknownNameError(ArmkitError):
    """A frame, joint, link or robot name the model does not have."""

class SimulationError(ArmkitError):
    """A simulation could not go on (controller failure, NaN, divergence)."""

# ------------------------------------------------------------------------------------------------
# Robot

@final
class IkResult:
    """The outcome of ``Robot.ik``."""

    @property
    def q(self) -> _Array:
        """The configuration found, ``(nq,)``, within the limits (the best one when ``success`` is False)."""
    @property
    def success(self) -> bool:
        """True when both tolerances are met."""
    @property
    def iterations(self) -> int:
        """Solver iterations, all runs together."""
    @property
    def restarts(self) -> int:
        """Random restarts used."""
    @property
    def position_error(self) -> float:
        """Norm of the masked position error (m)."""
    @property
    def rotation_error(self) -> float:
        """Norm of the masked rotation error (rad)."""

@final
class Robot:
    """A robot: an immutable model (copy-on-write, shared by threads) and scratch buffers.

    Not constructible directly: use ``Robot.from_urdf``, ``Robot.from_dh`` or ``load_model``. Picklable
    (source + mutations), copyable (``copy.copy``/``deepcopy`` share the immutable model).
    """

    @staticmethod
    def from_urdf(path_or_xml: Any, base: Optional[str] = None, tip: Optional[str] = None, *,
                  armature: Any = None, damping: Any = None, friction: Any = None) -> Robot:
        """A robot from URDF text or a path; ``base``/``tip`` extract a chain (the rest locked);
        ``armature``/``damping``/``friction``: a number, (nq,) or {joint: value}.
        Raises UrdfError/ModelError, FileNotFoundError. Documents above 16 MiB and models above 100,000
        links are refused."""
    @staticmethod
    def from_dh(rows: Any, convention: str = "standard", name: str = "dh_robot") -> Robot:
        """A serial robot from DH rows ``(a, alpha, d, theta)`` or dicts (see the docstring at runtime);
        ``convention``: 'standard' or 'modified'."""
    # ---- model description
    @property
    def nq(self) -> int:
        """Number of independent joint coordinates (the length of ``q``)."""
    @property
    def name(self) -> str: ...
    @property
    def joint_names(self) -> List[str]:
        """Coordinate names, in the order of ``q``."""
    @property
    def frame_names(self) -> List[str]:
        """Every frame name, in frame-index order."""
    @property
    def lower(self) -> _Array:
        """``(nq,)`` lower position limits (rad or m), -inf where unbounded."""
    @property
    def upper(self) -> _Array:
        """``(nq,)`` upper position limits (rad or m), +inf where unbounded."""
    @property
    def velocity_limits(self) -> _Array:
        """``(nq,)`` (rad/s or m/s), +inf where not given."""
    @property
    def effort_limits(self) -> _Array:
        """``(nq,)`` (N m or N), +inf where not given."""
    @property
    def end_effector(self) -> str:
        """The default frame of ``fk``/``jacobian``; settable by frame name."""
    @end_effector.setter
    def end_effector(self, name: str) -> None: ...
    @property
    def armature(self) -> _Array:
        """``(nq,)`` reflected rotor inertia G^2 J_m (kg m^2), in H; settable (number, (nq,), {joint: value})."""
    @armature.setter
    def armature(self, x: Any) -> None: ...
    @property
    def damping(self) -> _Array:
        """``(nq,)`` viscous joint friction (N m s/rad); settable like ``armature``."""
    @damping.setter
    def damping(self, x: Any) -> None: ...
    @property
    def friction(self) -> _Array:
        """``(nq,)`` Coulomb joint friction (N m); settable like ``armature``."""
    @friction.setter
    def friction(self, x: Any) -> None: ...
    @property
    def urdf_path(self) -> Optional[str]:
        """The absolute path of the URDF file the robot came from (None for XML text and other sources)."""
    @property
    def package_roots(self) -> Dict[str, str]:
        """``{package: folder}`` of the ROS packages the URDF's meshes name, as found at load time."""
    @property
    def gravity(self) -> _Array:
        """``(3,)`` gravity acceleration in the world frame (m/s^2); settable."""
    @gravity.setter
    def gravity(self, g: ArrayLike) -> None: ...
    @property
    def total_mass(self) -> float:
        """Total mass of the moving bodies (kg)."""
    def frame_index(self, name: str) -> int: ...
    def neutral(self) -> _Array:
        """``(nq,)``: 0 where the limits allow it, else the mid-limit."""
    def random_configurations(self, n: int, seed: int = 0) -> _Array:
        """``(n, nq)`` uniform samples within the limits."""
    def add_frame(self, name: str, parent: str, transform: ArrayLike) -> int:
        """Attach frame ``name`` to ``parent`` at ``parent_from_frame`` (4, 4); returns its index."""
    def __copy__(self) -> Robot: ...
    def __deepcopy__(self, _memo: Any) -> Robot: ...
    def __reduce__(self) -> Tuple[Any, Tuple[Dict[str, Any]]]: ...
    # ---- kinematics
    def fk(self, q: ArrayLike, frame: _Frame = None) -> _Array:
        """``world_from_frame``: (4, 4) or (n, 4, 4)."""
    def fk_all(self, q: ArrayLike) -> _Array:
        """Every frame: (nframes, 4, 4) or (n, nframes, 4, 4)."""
    def jacobian(self, q: ArrayLike, frame: _Frame = None, reference: str = "world") -> _Array:
        """(6, nq) or (n, 6, nq), rows [linear; angular]; reference 'world', 'local' or 'spatial'."""
    def jacobian_dot(self, q: ArrayLike, qd: ArrayLike, frame: _Frame = None, reference: str = "world") -> _Array:
        """dJ/dt along qd: (6, nq) or (n, 6, nq)."""
    def frame_velocity(self, q: ArrayLike, qd: ArrayLike, frame: _Frame = None, reference: str = "world") -> _Array:
        """Twist ``J qd``: (6,) or (n, 6)."""
    def frame_acceleration(
        self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, frame: _Frame = None, reference: str = "world"
    ) -> _Array:
        """``J qdd + Jdot qd``: (6,) or (n, 6)."""
    def analytic_jacobian(self, q: ArrayLike, frame: _Frame = None, euler: str = "rpy") -> _Array:
        """Origin velocity and Euler-angle rates ('rpy' or 'zyz'): (6, nq) or (n, 6, nq)."""
    # ---- dynamics
    def inverse_dynamics(
        self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, f_ext: Optional[Mapping[Any, ArrayLike]] = None
    ) -> _Array:
        """RNEA ``tau = H qdd + C qd + g - sum J_f^T F_f``: (nq,) or (n, nq)."""
    def rnea(
        self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, f_ext: Optional[Mapping[Any, ArrayLike]] = None
    ) -> _Array: ...
    def forward_dynamics(
        self, q: ArrayLike, qd: ArrayLike, tau: ArrayLike, f_ext: Optional[Mapping[Any, ArrayLike]] = None
    ) -> _Array:
        """ABA ``qdd = H^-1 (tau - C qd - g + sum J_f^T F_f)``: (nq,) or (n, nq)."""
    def aba(
        self, q: ArrayLike, qd: ArrayLike, tau: ArrayLike, f_ext: Optional[Mapping[Any, ArrayLike]] = None
    ) -> _Array: ...
    def inverse_dynamics_derivatives(
        self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, f_ext: Optional[Mapping[Any, ArrayLike]] = None
    ) -> Tuple[_Array, _Array]:
        """Analytical ``(dtau_dq, dtau_dqd)`` of inverse dynamics: (nq, nq) each or (n, nq, nq)."""
    def forward_dynamics_derivatives(
        self, q: ArrayLike, qd: ArrayLike, tau: ArrayLike, f_ext: Optional[Mapping[Any, ArrayLike]] = None
    ) -> Tuple[_Array, _Array, _Array]:
        """Analytical ``(dqdd_dq, dqdd_dqd, dqdd_dtau)`` of forward dynamics: (nq, nq) each or (n, nq, nq)."""
    def mass_matrix(self, q: ArrayLike) -> _Array:
        """CRBA ``H(q)``: (nq, nq) or (n, nq, nq)."""
    def crba(self, q: ArrayLike) -> _Array: ...
    def inverse_mass_matrix(self, q: ArrayLike) -> _Array:
        """``H^-1``: (nq, nq) or (n, nq, nq)."""
    def coriolis_matrix(self, q: ArrayLike, qd: ArrayLike) -> _Array:
        """Christoffel ``C(q, qd)``, ``Hdot - 2C`` skew: (nq, nq) or (n, nq, nq)."""
    def state_space(
        self, q: ArrayLike, qd: Optional[ArrayLike] = None, tau: Optional[ArrayLike] = None
    ) -> Tuple[_Array, _Array]:
        """``(A (2nq, 2nq), B (2nq, nq))`` of ``x_dot = f(x) + g(x) u``, ``x = [q; qd]`` (tau: gravity)."""
    def with_scaled_link(self, link: str, factor: float) -> Robot:
        """A copy whose link ``link`` has its inertia scaled by ``factor`` (a heavier or lighter link)."""
    def regressor(
        self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, friction: bool = False, armature: bool = False,
        friction_velocity: float = 0.01,
    ) -> _Array:
        """The joint-torque regressor ``Y``: (nq, 10 nb [+ 2 nq] [+ nq]) or (n, nq, ...)."""
    def inertial_parameters(self) -> _Array:
        """The ten inertial parameters of every body (Pinocchio's order): (10 nb,)."""
    def with_inertial_parameters(self, pi: ArrayLike) -> Robot:
        """A copy with the inertial parameters ``pi`` (checked physical, else ``ModelError``)."""
    def with_payload(
        self, mass: float, com: ArrayLike, inertia: Optional[ArrayLike] = None,
        frame: Union[str, int, None] = None,
    ) -> Robot:
        """A copy carrying a rigid payload on ``frame``."""
    def nonlinear_effects(self, q: ArrayLike, qd: ArrayLike) -> _Array:
        """``C qd + g``: (nq,) or (n, nq)."""
    def gravity_torques(self, q: ArrayLike) -> _Array:
        """``g(q)``: (nq,) or (n, nq)."""
    def kinetic_energy(self, q: ArrayLike, qd: ArrayLike) -> Any:
        """``qd^T H qd / 2`` (J): float or (n,)."""
    def potential_energy(self, q: ArrayLike) -> Any:
        """``-sum m_i g . c_i`` (J): float or (n,)."""
    def center_of_mass(self, q: ArrayLike) -> _Array:
        """World-frame centre of mass (m): (3,) or (n, 3)."""
    def center_of_mass_jacobian(self, q: ArrayLike) -> _Array:
        """``dc/dq``: (3, nq) or (n, 3, nq)."""
    def task_space_inertia(
        self, q: ArrayLike, frame: _Frame = None, rows: _Rows = None, reference: str = "world", damping: float = 0.0
    ) -> _Array:
        """``Lambda = (J_s H^-1 J_s^T)^-1``: (m, m) or (n, m, m) for the m selected rows."""
    def dynamically_consistent_inverse(
        self, q: ArrayLike, frame: _Frame = None, rows: _Rows = None, reference: str = "world", damping: float = 0.0
    ) -> _Array:
        """``J-bar = H^-1 J_s^T Lambda``: (nq, m) or (n, nq, m)."""
    # ---- inverse kinematics
    def ik(
        self,
        target: ArrayLike,
        frame: _Frame = None,
        seed: Optional[ArrayLike] = None,
        *,
        mode: str = "pose",
        position_tolerance: float = 1e-6,
        rotation_tolerance: float = 1e-6,
        max_time: Optional[float] = None,
        max_restarts: int = 1000,
        max_iterations: int = 10000,
        rng_seed: int = 0,
        weights: Optional[Sequence[float]] = None,
        error_frame: str = "world",
    ) -> IkResult:
        """Box-constrained LM with restarts for a (4, 4) ``world_from_frame`` target."""
    def ik_batch(
        self,
        targets: ArrayLike,
        seeds: Optional[ArrayLike] = None,
        frame: _Frame = None,
        *,
        mode: str = "pose",
        position_tolerance: float = 1e-6,
        rotation_tolerance: float = 1e-6,
        max_time: Optional[float] = None,
        max_restarts: int = 1000,
        max_iterations: int = 10000,
        rng_seed: int = 0,
        weights: Optional[Sequence[float]] = None,
        error_frame: str = "world",
    ) -> Dict[str, NDArray[Any]]:
        """``targets`` (n, 4, 4) -> dict: q (n, nq), success (n,) bool, iterations, restarts,
        position_error, rotation_error (n,); item i uses ``rng_seed + i``."""
    def ik_all(
        self,
        target: ArrayLike,
        frame: _Frame = None,
        *,
        attempts: int = 200,
        cluster_tolerance: float = 1e-3,
        position_tolerance: float = 1e-6,
        rotation_tolerance: float = 1e-6,
        rng_seed: int = 0,
    ) -> _Array:
        """Every distinct solution found: (k, nq)."""
    def ik_analytic(
        self, target: ArrayLike, frame: _Frame = None, *, aliases: bool = False, copies: Optional[bool] = None
    ) -> _Array:
        """Closed-form branches of a 6R arm: (k, 6) (``aliases=True``: with the 2 pi copies)."""
    def diff_ik(
        self,
        q: ArrayLike,
        v: ArrayLike,
        frame: _Frame = None,
        reference: str = "world",
        *,
        damping: float = 0.0,
        weights: Optional[ArrayLike] = None,
        nullspace: Any = None,
        gain: float = 1.0,
        q_ref: Optional[ArrayLike] = None,
        qd0: Optional[ArrayLike] = None,
    ) -> _Array:
        """Joint velocity ``J# v + (I - J+ J) qd0`` (nq,) for a twist ``v`` (6,)."""
    # ---- redundancy, singularities, statics
    def condition_number(self, q: ArrayLike, frame: _Frame = None, reference: str = "world") -> Any:
        """float, or (n,) for a batch."""
    def manipulability(self, q: ArrayLike, frame: _Frame = None) -> Any:
        """float, or (n,) for a batch."""
    def is_singular(self, q: ArrayLike, frame: _Frame = None, tol: float = 1e-6) -> Any:
        """bool, or (n,) bool for a batch."""
    def null_space(self, q: ArrayLike, frame: _Frame = None, tol: float = 1e-6) -> Any:
        """Orthonormal basis (nq, k), or a list of n such arrays for a batch."""
    def singular_values(self, q: ArrayLike, frame: _Frame = None, reference: str = "world") -> _Array:
        """(min(6, nq),), decreasing."""
    def singular_directions(
        self, q: ArrayLike, frame: _Frame = None, reference: str = "world", tol: float = 1e-6
    ) -> Any:
        """(task directions (6, k), joint motions (nq, l)), or a list of n such pairs for a batch."""
    def velocity_ellipsoid(self, q: ArrayLike, frame: _Frame = None, reference: str = "world") -> Tuple[_Array, _Array]:
        """(axes (6, 6), lengths (6,))."""
    def force_ellipsoid(self, q: ArrayLike, frame: _Frame = None, reference: str = "world") -> Tuple[_Array, _Array]:
        """(axes (6, 6), lengths (6,))."""
    def joint_torques_from_wrench(
        self, q: ArrayLike, wrench: ArrayLike, frame: _Frame = None, reference: str = "world"
    ) -> _Array:
        """``tau = J^T F`` (nq,) or (n, nq) for a wrench (6,)."""

def _base_parameters(
    robot: Robot, friction: bool = True, armature: bool = False, friction_velocity: float = 0.01,
    samples: int = 200, seed: int = 0,
) -> Dict[str, Any]: ...
def _excitation(
    robot: Robot, duration: float, harmonics: int = 5, base_frequency: Optional[float] = None, seed: int = 0,
    velocity_limits: Optional[ArrayLike] = None, acceleration_limits: Optional[ArrayLike] = None,
    margin: float = 0.05, iterations: int = 120, friction: bool = True,
) -> Tuple[JointTrajectory, Dict[str, Any]]: ...
def _identify(
    robot: Robot, t: ArrayLike, q: ArrayLike, tau: ArrayLike, qd: Optional[ArrayLike] = None,
    friction: bool = True, armature: bool = False, consistent: bool = True, weights: Optional[ArrayLike] = None,
    cutoff: Optional[float] = None, decimate: Optional[int] = None, friction_velocity: float = 0.01,
    regularization: float = 1e-6,
) -> Dict[str, Any]: ...
def _identify_payload(
    robot: Robot, t: ArrayLike, q: ArrayLike, wrench: ArrayLike, frame: Union[str, int, None] = None,
    cutoff: float = 10.0,
) -> Dict[str, Any]: ...
def _predict(robot: Robot, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, friction_velocity: float = 0.01) -> _Array: ...
def load_model(name: str) -> Robot:
    """An embedded robot (see ``model_names()``)."""

def model_names() -> List[str]: ...

def pd_equilibrium(
    robot: Robot, kp: ArrayLike, q_ref: ArrayLike, q0: Optional[ArrayLike] = None, tol: float = 1e-10,
    max_iter: int = 100,
) -> _Array:
    """The configuration where PD control settles: ``g(q) = Kp (q_ref - q)`` (Newton's method)."""
def _design_gains(omega_n: Sequence[float], zeta: Sequence[float], inertia: Sequence[float]) -> Tuple[List[float], List[float]]:
    """Per-joint ``(Kp, Kd) = (J omega_n^2, 2 J zeta omega_n)`` (the core's gain design)."""
def _reflected_inertia(robot: Robot, q: Optional[ArrayLike] = None) -> _Array:
    """``diag H(q)`` (nq,), armature included."""
def _robot_from_state(state: Dict[str, Any]) -> Robot:
    """The inverse of ``Robot.__reduce__`` (used by pickle)."""


def set_num_threads(n: int) -> None:
    """Batched calls run on ``n`` threads (0: one per core)."""

def get_num_threads() -> int: ...

# ------------------------------------------------------------------------------------------------
# Spatial helpers (each takes one item; shapes in the docstrings)

def skew(v: ArrayLike) -> _Array:
    """(3,) -> (3, 3) cross-product matrix."""

def unskew(s: ArrayLike) -> _Array:
    """(3, 3) -> (3,)."""

def exp_so3(w: ArrayLike) -> _Array:
    """Rotation vector (3,) -> (3, 3)."""

def log_so3(r: ArrayLike) -> _Array:
    """(3, 3) -> rotation vector (3,), norm in [0, pi]."""

def left_jacobian_so3(w: ArrayLike) -> _Array: ...
def left_jacobian_inv_so3(w: ArrayLike) -> _Array: ...
def exp_se3(xi: ArrayLike) -> _Array:
    """Twist [v; w] (6,) -> (4, 4)."""

def log_se3(t: ArrayLike) -> _Array:
    """(4, 4) -> twist [v; w] (6,)."""

def adjoint(t: ArrayLike) -> _Array:
    """(4, 4) -> (6, 6) twist adjoint."""

def inverse_transform(t: ArrayLike) -> _Array: ...
def transform_twist(t: ArrayLike, twist: ArrayLike) -> _Array: ...
def transform_wrench(t: ArrayLike, wrench: ArrayLike) -> _Array: ...
def rpy_to_matrix(rpy: ArrayLike) -> _Array:
    """(roll, pitch, yaw) -> Rz Ry Rx (3, 3)."""

def matrix_to_rpy(r: ArrayLike) -> _Array: ...
def zyz_to_matrix(zyz: ArrayLike) -> _Array: ...
def matrix_to_zyz(r: ArrayLike) -> _Array: ...
def quat_to_matrix(q: ArrayLike) -> _Array:
    """[w, x, y, z] (4,) -> (3, 3)."""

def matrix_to_quat(r: ArrayLike) -> _Array: ...
def quat_multiply(a: ArrayLike, b: ArrayLike) -> _Array: ...
def quat_conjugate(q: ArrayLike) -> _Array: ...
def quat_normalize(q: ArrayLike) -> _Array: ...
def quat_to_rotvec(q: ArrayLike) -> _Array: ...
def rotvec_to_quat(w: ArrayLike) -> _Array: ...
def rotvec_to_matrix(w: ArrayLike) -> _Array: ...
def matrix_to_rotvec(r: ArrayLike) -> _Array: ...
def axis_angle_to_matrix(axis: ArrayLike, angle: Union[float, ArrayLike]) -> _Array: ...
def axis_angle_to_quat(axis: ArrayLike, angle: float) -> _Array: ...
def _quat_to_axis_angle(q: ArrayLike) -> _Array: ...
def _matrix_to_axis_angle(r: ArrayLike) -> _Array: ...
def interpolate_rotation(ra: ArrayLike, rb: ArrayLike, t: float) -> _Array:
    """Geodesic ``Ra exp(t log(Ra^T Rb))`` (3, 3)."""

def nearest_rotation(m: ArrayLike) -> _Array: ...

# ------------------------------------------------------------------------------------------------
# Control half: controllers, trajectories, simulation

class Controller:
    """The base class of every armkit controller (its laws below, re-exported by ``armkit.control``).
    Picklable and copyable with its internal state. Not shareable while running: a call while a
    simulation runs it raises ArmkitError (never waits)."""

    def __call__(
        self, t: float, q: ArrayLike, qd: ArrayLike, ft: Optional[ArrayLike] = None, ft_frame: _Frame = None
    ) -> _Array:
        """One control instant: ``tau`` (nq,) for time ``t`` (s), ``q``, ``qd`` (nq,), F/T ``[f; n]`` (6,)."""
    def __reduce__(self) -> Any: ...
    @property
    def name(self) -> str: ...
    @property
    def nq(self) -> int: ...
    @property
    def needs_ft_sensor(self) -> bool: ...
    @property
    def reference(self) -> _Array:
        """The reference of the last call ((nq,) for a joint-space law)."""
    @property
    def error(self) -> _Array:
        """The tracking error of the last call."""
    def reset(self) -> None: ...
    def get_state(self) -> _Array:
        """The internal state, flat (e.g. a PID's integral, filtered rate, t_last)."""
    def set_state(self, state: ArrayLike) -> None: ...
    def closed_loop_matrix(self, q: ArrayLike, t: float = 0.0, robot: Optional[Robot] = None) -> _Array:
        """Linearised closed loop about (q, 0): (2nq, 2nq), (3nq, 3nq) for a PID."""
    def closed_loop_poles(
        self, q: ArrayLike, t: float = 0.0, robot: Optional[Robot] = None
    ) -> NDArray[np.complex128]:
        """Eigenvalues of ``closed_loop_matrix`` (1/s), sorted."""
    def task_compute(
        self, t: float, q: ArrayLike, qd: ArrayLike, wrench: Optional[ArrayLike] = None,
        sensor_frame: Optional[int] = None
    ) -> _Array:
        """A task-space or interaction law's ``tau`` (nq,)."""
    def task_diagnostics(self) -> Dict[str, Any]:
        """The last evaluation of a task-space law (arrays and floats)."""

_Opt = Optional[ArrayLike]
_JRef = Union[ArrayLike, "JointTrajectory", None]
_PRef = Union[ArrayLike, "CartesianTrajectory", None]

class PD(Controller):
    def __new__(cls, robot: Robot, kp: ArrayLike, kd: ArrayLike, reference: _JRef = None) -> PD: ...

class PDGravity(Controller):
    def __new__(cls, robot: Robot, kp: ArrayLike, kd: ArrayLike, reference: _JRef = None) -> PDGravity: ...

class ComputedTorque(Controller):
    def __new__(cls, robot: Robot, kp: ArrayLike, kd: ArrayLike, reference: _JRef = None) -> ComputedTorque: ...

class InverseDynamicsFeedForward(Controller):
    def __new__(
        cls, robot: Robot, kp: ArrayLike, kd: ArrayLike, reference: _JRef = None
    ) -> InverseDynamicsFeedForward: ...

class PID(Controller):
    def __new__(
        cls, robot: Robot, kp: ArrayLike, ki: _Opt = None, kd: _Opt = None, reference: _JRef = None,
        anti_windup: str = "none", tau_max: _Opt = None, integral_limit: _Opt = None,
        derivative_filter: Optional[float] = None, tracking_time: _Opt = None,
    ) -> PID: ...

class Decentralized(Controller):
    def __new__(
        cls, robot: Robot, kp: _Opt = None, kd: _Opt = None, ki: _Opt = None, reference: _JRef = None,
        omega_n: _Opt = None, zeta: _Opt = None, q_nominal: _Opt = None, feedforward: str = "none",
        anti_windup: str = "none", tau_max: _Opt = None, integral_limit: _Opt = None,
        derivative_filter: Optional[float] = None, tracking_time: _Opt = None,
    ) -> Decentralized: ...

class TaskSpacePD(Controller):
    def __new__(
        cls, robot: Robot, kp: ArrayLike, kd: _Opt = None, reference: _PRef = None, frame: _Frame = None,
        orientation_error: str = "quaternion", posture: _Opt = None, posture_gain: _Opt = None,
        projector: str = "dynamic", mask: Any = None, posture_damping: _Opt = None,
        damping_max: Optional[float] = None, damping_threshold: Optional[float] = None,
        euler_tolerance: Optional[float] = None,
    ) -> TaskSpacePD: ...

class OperationalSpace(Controller):
    def __new__(
        cls, robot: Robot, kp: ArrayLike, kd: _Opt = None, reference: _PRef = None, frame: _Frame = None,
        orientation_error: str = "quaternion", posture: _Opt = None, posture_gain: _Opt = None,
        projector: str = "dynamic", mask: Any = None, posture_damping: _Opt = None,
        damping_max: Optional[float] = None, damping_threshold: Optional[float] = None,
        euler_tolerance: Optional[float] = None,
    ) -> OperationalSpace: ...

class IKComputedTorque(Controller):
    def __new__(
        cls, robot: Robot, kp: ArrayLike, kd: _Opt = None, reference: _PRef = None, frame: _Frame = None,
        orientation_error: str = "quaternion", posture: _Opt = None, posture_gain: _Opt = None,
        projector: str = "dynamic", mask: Any = None, posture_damping: _Opt = None,
        damping_max: Optional[float] = None, damping_threshold: Optional[float] = None,
        euler_tolerance: Optional[float] = None,
    ) -> IKComputedTorque: ...

class DirectForce(Controller):
    def __new__(
        cls, robot: Robot, force: float, direction: ArrayLike, reference: _PRef = None, kp: _Opt = None,
        kd: _Opt = None, frame: _Frame = None, orientation_error: str = "quaternion",
        force_kp: Optional[float] = None, force_ki: Optional[float] = None, force_damping: Optional[float] = None,
        integral_limit: Optional[float] = None, force_filter: Optional[float] = None, force_bias: _Opt = None,
        posture: _Opt = None, posture_gain: _Opt = None, projector: str = "dynamic", mask: Any = None,
        posture_damping: _Opt = None, decouple: bool = True,
    ) -> DirectForce: ...

class HybridForceMotion(Controller):
    def __new__(
        cls, robot: Robot, force: ArrayLike, reference: _PRef = None, task_frame: _Opt = None,
        force_axes: Optional[Sequence[Any]] = None, kp: _Opt = None, kd: _Opt = None, frame: _Frame = None,
        orientation_error: str = "quaternion", force_kp: Optional[float] = None, force_ki: Optional[float] = None,
        force_damping: Optional[float] = None, integral_limit: Optional[float] = None,
        force_filter: Optional[float] = None, force_bias: _Opt = None, posture: _Opt = None,
        posture_gain: _Opt = None, projector: str = "dynamic", mask: Any = None, posture_damping: _Opt = None,
        decouple: bool = True,
    ) -> HybridForceMotion: ...

class Impedance(Controller):
    def __new__(
        cls, robot: Robot, stiffness: ArrayLike, damping: _Opt, inertia: _Opt = None, reference: _PRef = None,
        frame: _Frame = None, orientation_error: str = "quaternion", force_filter: Optional[float] = None,
        force_bias: _Opt = None, posture: _Opt = None, posture_gain: _Opt = None, projector: str = "dynamic",
        mask: Any = None, posture_damping: _Opt = None,
    ) -> Impedance: ...

class _LQR(Controller):
    def __new__(
        cls, robot: Robot, reference: ArrayLike, Q: ArrayLike, R: ArrayLike, dt: Optional[float] = None
    ) -> _LQR: ...

class TargetFollower(Controller):
    def __new__(
        cls, robot: Robot, inner: Controller, v_max: ArrayLike, a_max: ArrayLike, j_max: ArrayLike,
        q0: _Opt = None, schedule: Optional[Sequence[Any]] = None,
    ) -> TargetFollower: ...
    def set_target(self, q: ArrayLike, qd: _Opt = None) -> None: ...
    @property
    def time(self) -> float: ...
    @property
    def replans(self) -> int: ...
    @property
    def targets_posted(self) -> int: ...

class Admittance(Controller):
    def __new__(
        cls, robot: Robot, stiffness: ArrayLike, damping: ArrayLike, inertia: ArrayLike, reference: _PRef = None,
        kp: _Opt = None, kd: _Opt = None, frame: _Frame = None, orientation_error: str = "quaternion",
        compensate: bool = True, force_filter: Optional[float] = None, force_bias: _Opt = None,
        posture: _Opt = None, posture_gain: _Opt = None, projector: str = "dynamic", mask: Any = None,
        posture_damping: _Opt = None,
    ) -> Admittance: ...


@final
class JointTrajectory:
    """An immutable joint-space trajectory (shareable by threads, picklable): ``traj(t) -> (q, qd, qdd)``."""

    def __call__(self, t: float) -> Tuple[_Array, _Array, _Array]: ...
    def __reduce__(self) -> Any: ...
    def _set_recipe(self, recipe: Any) -> None: ...
    @property
    def dof(self) -> int: ...
    @property
    def duration(self) -> float:
        """The time (s) at which the motion ends."""
    def sample(self, ts: ArrayLike) -> Tuple[_Array, _Array, _Array]:
        """(q, qd, qdd), each (len(ts), dof)."""

@final
class CartesianTrajectory:
    """An immutable Cartesian trajectory (shareable, picklable): ``traj(t) -> (T (4, 4), twist (6,), acc (6,))``."""

    def __call__(self, t: float) -> Tuple[_Array, _Array, _Array]: ...
    def __reduce__(self) -> Any: ...
    def _set_recipe(self, recipe: Any) -> None: ...
    @property
    def duration(self) -> float: ...
    def sample(self, ts: ArrayLike) -> Tuple[_Array, _Array, _Array]:
        """(T (n, 4, 4), twist (n, 6), acc (n, 6))."""

def _joint_profile(
    q0: ArrayLike,
    q1: ArrayLike,
    profile: str,
    duration: Optional[float] = None,
    v_max: Any = None,
    a_max: Any = None,
    j_max: Any = None,
) -> JointTrajectory: ...
def _joint_polynomial(
    q0: ArrayLike,
    q1: ArrayLike,
    duration: float,
    degree: int,
    qd0: Optional[ArrayLike] = None,
    qd1: Optional[ArrayLike] = None,
    qdd0: Optional[ArrayLike] = None,
    qdd1: Optional[ArrayLike] = None,
) -> JointTrajectory: ...
def _joint_spline(
    times: ArrayLike,
    waypoints: ArrayLike,
    kind: str,
    qd0: Optional[ArrayLike] = None,
    qd1: Optional[ArrayLike] = None,
    velocities: Optional[ArrayLike] = None,
) -> JointTrajectory: ...
def _joint_lspb_via(times: ArrayLike, waypoints: ArrayLike, a_max: Any) -> JointTrajectory: ...
def _cartesian_line(
    t0: ArrayLike,
    t1: ArrayLike,
    duration: Optional[float] = None,
    profile: str = "quintic",
    v_max: Optional[float] = None,
    a_max: Optional[float] = None,
    j_max: Optional[float] = None,
    w_max: Optional[float] = None,
    dw_max: Optional[float] = None,
) -> CartesianTrajectory: ...
def _cartesian_arc(
    t0: ArrayLike,
    t1: ArrayLike,
    duration: Optional[float] = None,
    centre: Optional[ArrayLike] = None,
    via: Optional[ArrayLike] = None,
    axis: Optional[ArrayLike] = None,
    profile: str = "quintic",
    v_max: Optional[float] = None,
    a_max: Optional[float] = None,
    j_max: Optional[float] = None,
    w_max: Optional[float] = None,
    dw_max: Optional[float] = None,
) -> CartesianTrajectory: ...
def _cartesian_via_poses(
    poses: ArrayLike,
    times: Optional[ArrayLike] = None,
    profile: str = "quintic",
    v_max: Optional[float] = None,
    a_max: Optional[float] = None,
    j_max: Optional[float] = None,
    w_max: Optional[float] = None,
    dw_max: Optional[float] = None,
) -> CartesianTrajectory: ...
def _state_to_state(
    q0: ArrayLike,
    q1: ArrayLike,
    qd0: Optional[ArrayLike] = None,
    qdd0: Optional[ArrayLike] = None,
    qd1: Optional[ArrayLike] = None,
    qdd1: Optional[ArrayLike] = None,
    *,
    v_max: Any,
    a_max: Any,
    j_max: Any,
    synchronize: str = "time",
    duration: Optional[float] = None,
) -> JointTrajectory: ...
def _state_to_state_via(
    q0: ArrayLike,
    via: ArrayLike,
    q1: ArrayLike,
    qd0: Optional[ArrayLike] = None,
    qdd0: Optional[ArrayLike] = None,
    qd1: Optional[ArrayLike] = None,
    qdd1: Optional[ArrayLike] = None,
    *,
    v_max: Any,
    a_max: Any,
    j_max: Any,
    pass_through: bool = False,
) -> JointTrajectory: ...
def _retime(
    path: JointTrajectory,
    robot: Optional[Robot] = None,
    v_max: Any = None,
    a_max: Any = None,
    tau_max: Any = None,
    grid: Optional[int] = None,
) -> JointTrajectory: ...
@final
class Simulation:
    """A simulated robot (see ``armkit.sim``). One thread at a time: a call while another thread runs it
    raises ArmkitError; not picklable (its Log is)."""

    def __new__(
        cls,
        robot: Robot,
        dt: float = 1e-3,
        integrator: str = "semi_implicit_euler",
        contacts: Any = None,
        contact_frames: Any = None,
        contact_radius: float = 0.0,
        sensor: Any = None,
        disturbances: Any = None,
        control_every: int = 1,
        rtol: float = 1e-10,
        atol: float = 1e-12,
        damping: Any = None,
        friction: Any = None,
        friction_velocity: float = 0.01,
        limits: bool = True,
        saturate: bool = True,
        limit_time_constant: float = 0.02,
        limit_damping_ratio: float = 1.0,
        max_velocity: float = 1e4,
    ) -> Simulation: ...
    @property
    def robot(self) -> Robot: ...
    @property
    def nq(self) -> int: ...
    @property
    def dt(self) -> float: ...
    @property
    def integrator(self) -> str: ...
    @property
    def t(self) -> float: ...
    @t.setter
    def t(self, t: float) -> None: ...
    @property
    def q(self) -> _Array: ...
    @q.setter
    def q(self, q: ArrayLike) -> None: ...
    @property
    def qd(self) -> _Array: ...
    @qd.setter
    def qd(self, qd: ArrayLike) -> None: ...
    @property
    def qdd(self) -> _Array: ...
    @property
    def tau(self) -> _Array: ...
    @property
    def ft(self) -> Optional[_Array]: ...
    @property
    def contact_wrench(self) -> _Array: ...
    @property
    def steps(self) -> int: ...
    @property
    def last_log(self) -> Any: ...
    def reset(self, q0: Optional[ArrayLike] = None, qd0: Optional[ArrayLike] = None) -> None: ...
    def step(self, tau: ArrayLike) -> None:
        """One step of ``dt`` with the commanded torques (nq,)."""
    def run(
        self,
        duration: Optional[float] = None,
        controller: Any = None,
        q0: Optional[ArrayLike] = None,
        qd0: Optional[ArrayLike] = None,
        record_every: int = 1,
        record: str = "full",
        phases: Optional[Sequence[Tuple[float, Any]]] = None,
    ) -> Any:
        """-> ``armkit.sim.Log`` (arrays with one row per recorded step); ``record="state"`` keeps only
        ``t``, ``q``, ``qd``, ``phase`` and the counts (what ``mujoco.rollout`` records);
        ``phases=[(duration, controller), ...]`` runs them back to back (one clock, one Log, ``log.phase``)."""
    def run_batch(
        self,
        duration: float,
        q0: ArrayLike,
        qd0: Optional[ArrayLike] = None,
        controller: Any = None,
        record_every: int = 1,
        record: str = "full",
    ) -> Any:
        """B runs from ``q0`` (B, nq) on all cores: a Log with a leading B axis."""

# optimal control (crates/armkit-py/src/optimize.rs)
def solve_continuous_are(a: ArrayLike, b: ArrayLike, q: ArrayLike, r: ArrayLike) -> _Array:
    """The stabilising solution of ``A^T P + P A - P B R^-1 B^T P + Q = 0``."""
def solve_discrete_are(a: ArrayLike, b: ArrayLike, q: ArrayLike, r: ArrayLike) -> _Array:
    """The stabilising solution of ``P = A^T P A - A^T P B (R + B^T P B)^-1 B^T P A + Q``."""
def _lqr_gain(ctrl: _LQR) -> _Array: ...
def _lqr_riccati(ctrl: _LQR) -> _Array: ...
def _lqr_linearization(ctrl: _LQR) -> Tuple[_Array, _Array]: ...
def _lqr_poles(ctrl: _LQR) -> _Array: ...
