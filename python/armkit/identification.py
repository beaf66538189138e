"""Model identification: excite, record, estimate physically consistent parameters with friction, validate,
and hand the identified `Robot` to a controller.

    >>> import armkit
    >>> from armkit import identification as ident
    >>> robot = armkit.models.load("planar2r")
    >>> ident.base_parameters(robot, friction=False).count
    4

Inverse dynamics is linear in the parameters: ``tau = Y(q, qd, qdd) pi + D qd + F tanh(qd / v_s)``
(`Robot.regressor`, ten inertial parameters per body in Pinocchio's order, then viscous and Coulomb
friction per joint). The pipeline:

- `base_parameters(robot)`: the identifiable combinations (column-pivoted QR of the regressor stacked over
  random states), their names (``Izz_1 + m_2``) and the map ``beta = B p``;
- `excitation_trajectory(robot, duration, ...)`: a periodic Fourier series per joint optimised for the
  condition number of the base regressor within the joint limits, a `JointTrajectory` the simulator and
  the controllers follow;
- `identify(robot, t, q, tau, ...)`: zero-phase filtering and differentiation, weighted least squares on the
  base parameters with standard errors, and physically consistent full parameters (a log-Cholesky
  parametrisation of each body's pseudo-inertia solved by Levenberg-Marquardt in the core, closest to the
  nominal model where the data say nothing). Its result's ``.robot`` is the identified model;
- `identify_payload(robot, t, q, wrench, frame)`: a tool's mass, centre of mass and inertia from a
  force/torque sensor; `Robot.with_payload` adds one to a model.

Everything runs in the Rust core (`armkit::identification`); this module names the results.
"""

from dataclasses import dataclass
from typing import List, Optional

import numpy as np

from armkit import _core

__all__ = [
    "BaseParameters",
    "Excitation",
    "Identification",
    "Payload",
    "base_parameters",
    "excitation",
    "excitation_trajectory",
    "identify",
    "identify_payload",
    "predict",
]


@dataclass(frozen=True)
class BaseParameters:
    """The base (identifiable) parameters of a robot for a set of regressor columns.

    Parameters
    ----------
    names : list of str
        A readable name of each combination, e.g. ``"Izz_1 + m_2"`` (bodies and joints numbered from 1;
        ``m, mx, my, mz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz`` per body, ``fv``/``fc`` viscous/Coulomb friction,
        ``ia`` armature per joint).
    independent : list of int
        The regressor columns that form the base regressor ``Y[:, independent]``.
    map : ndarray (nbase, p)
        ``beta = map @ p`` for the full parameters ``p`` (``Y @ p == Y[:, independent] @ beta``).
    columns : list of str
        The names of the ``p`` full parameters.
    nominal : ndarray (nbase,)
        The robot's own base parameters.
    """

    names: List[str]
    independent: List[int]
    map: np.ndarray
    columns: List[str]
    nominal: np.ndarray

    @property
    def count(self) -> int:
        """The number of base parameters."""
        return len(self.names)


def base_parameters(robot, friction=True, armature=False, friction_velocity=0.01, samples=200, seed=0):
    """The identifiable combinations of `robot`'s parameters.

    Parameters
    ----------
    robot : Robot
    friction, armature : bool
        Include the viscous and Coulomb friction columns, the armature columns.
    friction_velocity : float
        The Coulomb law's velocity scale (rad/s), as the simulator's.
    samples : int
        Random states stacked (``q`` within the limits, ``qd, qdd`` in ``[-2, 2]``).
    seed : int
        The random states' seed.

    Returns
    -------
    BaseParameters
    """
    d = _core._base_parameters(robot, friction, armature, friction_velocity, samples, seed)
    return BaseParameters(d["names"], d["independent"], d["map"], d["columns"], d["nominal"])


@dataclass(frozen=True)
class Excitation:
    """An optimised excitation: ``q_k(t) = q0_k + sum_l a_kl/(l w) sin(l w t) - b_kl/(l w) cos(l w t)``.

    Parameters
    ----------
    trajectory : JointTrajectory
        The series, starting and ending at rest; ``trajectory(t) -> (q, qd, qdd)``.
    condition_number : float
        The condition number of the base regressor stacked over one period.
    base_frequency : float
        ``w / 2 pi`` (Hz).
    q0, a, b : ndarray
        The offsets ``(nq,)`` and the velocity coefficients ``(nq, harmonics)``.
    """

    trajectory: object
    condition_number: float
    base_frequency: float
    q0: np.ndarray
    a: np.ndarray
    b: np.ndarray


def excitation(robot, duration, harmonics=5, base_frequency=None, seed=0, velocity_limits=None,
               acceleration_limits=None, margin=0.05, iterations=120, friction=True):
    """An excitation trajectory optimised for the condition number of the base regressor.

    A finite Fourier series per joint (periodic, starting and ending at rest) whose coefficients minimise
    the condition number of the base regressor over one period (random starts, then a (1+1) evolution
    strategy), each joint scaled to the tightest of its position range (less `margin`), velocity and
    acceleration bounds.

    Parameters
    ----------
    robot : Robot
    duration : float
        Seconds, rounded up to whole periods.
    harmonics : int
        Harmonics per joint (>= 2).
    base_frequency : float, optional
        Hz; default about 0.2 Hz (a whole number of periods in `duration`).
    seed : int
        The search's seed (the same seed gives the same trajectory).
    velocity_limits, acceleration_limits : float or (nq,), optional
        Bounds (rad/s, rad/s^2); default 80 % of the robot's velocity limits and 5 rad/s^2.
    margin : float
        Clearance from each position limit, a fraction of the range.
    iterations : int
        Candidates evaluated (more is slower and better conditioned).
    friction : bool
        Condition the base regressor with the friction columns.

    Returns
    -------
    Excitation
    """
    traj, d = _core._excitation(robot, duration, harmonics, base_frequency, seed, velocity_limits,
                                acceleration_limits, margin, iterations, friction)
    return Excitation(traj, d["condition_number"], d["base_frequency"], d["q0"], d["a"], d["b"])


def excitation_trajectory(robot, duration, harmonics=5, base_frequency=None, seed=0, **options):
    """The `JointTrajectory` of `excitation` (same parameters; `options` are its keyword arguments).

    Parameters
    ----------
    robot : Robot
    duration : float
        Seconds.
    harmonics : int
        Harmonics per joint.
    base_frequency : float, optional
        Hz.
    seed : int
        The search's seed.
    **options
        ``velocity_limits``, ``acceleration_limits``, ``margin``, ``iterations``, ``friction``.

    Returns
    -------
    JointTrajectory
    """
    return excitation(robot, duration, harmonics, base_frequency, seed, **options).trajectory


def predict(robot, q, qd, qdd, friction_velocity=0.01):
    """The torques `robot` predicts with its joint effects (batched like every call).

    ``inverse_dynamics(q, qd, qdd) + damping * qd + friction * tanh(qd / friction_velocity)``.

    Parameters
    ----------
    robot : Robot
    q, qd, qdd : (nq,) or (n, nq)
    friction_velocity : float
        The Coulomb law's velocity scale (rad/s).

    Returns
    -------
    ndarray (nq,) or (n, nq)
    """
    return _core._predict(robot, q, qd, qdd, friction_velocity)


class Identification:
    """The result of `identify`.

    Attributes
    ----------
    robot : Robot
        The identified model (inertias, and friction ``damping``/``friction`` when identified), usable as
        the believed model of every controller.
    base_parameters, std : ndarray (nbase,)
        The weighted least-squares estimate of the base parameters and its standard errors.
    names : list of str
        The base parameters' names.
    map : ndarray (nbase, p)
        ``beta = map @ p``.
    columns : list of str
        The names of the full parameters ``p``.
    parameters : ndarray (p,)
        The full parameters (physically consistent with ``consistent=True``).
    friction : ndarray
        The friction (and armature) part of ``parameters``: viscous ``(nq,)`` then Coulomb ``(nq,)``.
    residual_rms : ndarray (nq,)
        Torque residual per joint on the fitted data (N m).
    weights : ndarray (nq,)
        The least-squares weights per joint.
    condition_number : float
        Of the base regressor of the fitted data.
    cutoff : float
        The low-pass cut-off used (Hz).
    samples : int
        Samples fitted.
    physical : bool
        Every body of ``robot`` is physically consistent.
    friction_velocity : float
        The Coulomb law's velocity scale used.
    """

    def __init__(self, d, friction_velocity):
        """Wraps the core's result dict `d` (see `identify`).

        Parameters
        ----------
        d : dict
            The fields of the result.
        friction_velocity : float
            The Coulomb law's velocity scale (rad/s).
        """
        self.robot = d["robot"]
        self.base_parameters = d["base_parameters"]
        self.std = d["std"]
        self.names = d["names"]
        self.map = d["map"]
        self.columns = d["columns"]
        self.parameters = d["parameters"]
        self.friction = d["friction"]
        self.residual_rms = d["residual_rms"]
        self.weights = d["weights"]
        self.condition_number = d["condition_number"]
        self.cutoff = d["cutoff"]
        self.samples = d["samples"]
        self.physical = d["physical"]
        self.friction_velocity = friction_velocity

    def predict(self, q, qd, qdd):
        """The torques the identified model predicts, friction included.

        Parameters
        ----------
        q, qd, qdd : (nq,) or (n, nq)

        Returns
        -------
        ndarray (nq,) or (n, nq)
        """
        return predict(self.robot, q, qd, qdd, self.friction_velocity)

    def __repr__(self):
        return (f"Identification({len(self.names)} base parameters, condition number "
                f"{self.condition_number:.3g}, residual RMS {np.round(self.residual_rms, 3).tolist()}, "
                f"physical={self.physical})")


def identify(robot, t, q, tau, qd=None, friction=True, armature=False, consistent=True, weights=None,
             cutoff=None, decimate=None, friction_velocity=0.01, regularization=1e-6):
    """Identifies `robot`'s parameters from a log.

    Zero-phase low-pass filtering of ``q`` and ``tau`` (second-order Butterworth forward and backward),
    ``qd``/``qdd`` by central differences, trimming and decimation, two-step weighted least squares on the
    base parameters with standard errors, then full parameters: physically consistent ones (positive
    mass, positive definite pseudo-inertia; log-Cholesky + Levenberg-Marquardt) closest to the nominal
    model in the directions the data do not see, or with ``consistent=False`` the minimum-norm correction
    of the nominal ones (possibly non-physical).

    Parameters
    ----------
    robot : Robot
        The nominal model (its parameters are the prior).
    t : (n,)
        Uniformly sampled times (s).
    q, tau : (n, nq)
        Measured positions (rad) and applied torques (N m).
    qd : (n, nq), optional
        Measured velocities; default: differentiated from ``q``.
    friction : bool
        Identify viscous and Coulomb friction (the simulator's law); else the model's are taken as known.
    armature : bool
        Identify rotor inertias.
    consistent : bool
        Physically consistent full parameters.
    weights : (nq,), optional
        Least-squares weights per joint; default ``1 / sigma_k`` from a first fit.
    cutoff : float, optional
        Low-pass cut-off (Hz); default 10 times the motion's bandwidth.
    decimate : int, optional
        Keep every `decimate`-th sample; default about ``10 cutoff`` samples per second.
    friction_velocity : float
        The Coulomb law's velocity scale (rad/s), the simulator's.
    regularization : float
        Weight of the pull to the nominal parameters in the unidentifiable directions.

    Returns
    -------
    Identification
        Raises `ArmkitError` naming what is wrong for data that are too short, a joint that never moves,
        NaN, or mismatched lengths.
    """
    d = _core._identify(robot, t, q, tau, qd, friction, armature, consistent, weights, cutoff, decimate,
                        friction_velocity, regularization)
    return Identification(d, friction_velocity)


@dataclass(frozen=True)
class Payload:
    """An identified payload, in the sensor frame.

    Parameters
    ----------
    mass : float
        kg.
    com : ndarray (3,)
        Centre of mass in the frame (m).
    inertia : ndarray (3, 3)
        Rotational inertia about the centre of mass, frame axes (kg m^2).
    parameters, std : ndarray (10,)
        The ten parameters about the frame's origin (Pinocchio's order) and their standard errors.
    residual_rms : ndarray (6,)
        Wrench residual per axis.
    frame : str
        The sensor frame.
    """

    mass: float
    com: np.ndarray
    inertia: np.ndarray
    parameters: np.ndarray
    std: np.ndarray
    residual_rms: np.ndarray
    frame: str


def identify_payload(robot, t, q, wrench, frame=None, cutoff=10.0):
    """A payload's mass, centre of mass and inertia from a force/torque sensor log.

    The wrench the payload exerts on the sensor is ``w = -(I a + v x* I v)`` in the sensor frame (``a``
    including gravity): linear in its ten parameters, solved by least squares after zero-phase filtering
    at `cutoff` and differentiation of ``q``.

    Parameters
    ----------
    robot : Robot
        The robot without the payload.
    t : (n,)
        Uniformly sampled times (s).
    q : (n, nq)
        Positions (rad).
    wrench : (n, 6)
        ``[f; n]`` in the sensor frame's axes, moment about its origin: the wrench the payload exerts on
        the robot (at rest its weight), the simulator's sensor convention.
    frame : str or int, optional
        The sensor frame (default the end effector).
    cutoff : float
        Low-pass cut-off (Hz).

    Returns
    -------
    Payload
    """
    d = _core._identify_payload(robot, t, q, wrench, frame, cutoff)
    return Payload(d["mass"], d["com"], d["inertia"], d["parameters"], d["std"], d["residual_rms"], d["frame"])
