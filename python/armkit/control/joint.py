"""Joint-space controllers of `armkit.control`, the PD equilibrium and the gain-design helper.

Every controller takes, as its first argument, the robot model it *believes* (`robot`; pass
``robot.with_scaled_link(link, 1.2)`` to study a 20 % model error), gains as scalars, per-joint vectors
``(nq,)`` or matrices ``(nq, nq)``, and a `reference`: a configuration ``(nq,)`` or an
`armkit.trajectory.JointTrajectory` (default: ``robot.neutral()``). Each runs inside
`armkit.Simulation.run` with no Python in the loop, and on its own as ``tau = ctrl(t, q, qd)``
(N m, ``(nq,)``). Errors are ``e = q_d - q`` and ``e_dot = qd_d - qd``.

Laws (course notes, joint-space control; Siciliano et al., *Robotics*, ch. 8):

- `PD`: ``u = Kp e + Kd e_dot``; settles where ``g(q) = Kp (q_d - q)`` (`pd_equilibrium`).
- `PDGravity`: ``u = Kp e + Kd e_dot + g_hat(q)``; settles at ``q_d``.
- `PID`: ``u = Kp e + Ki int e dt + Kd e_dot`` with anti-windup, integral limit, derivative filter.
- `Decentralized`: independent joint PD/PID, gains from each joint's reflected inertia ``H_kk``.
- `ComputedTorque`: ``u = H_hat(q) (qdd_d + Kd e_dot + Kp e) + h_hat(q, qd)`` (acceleration gains).
- `InverseDynamicsFeedForward`: ``u = RNEA_hat(q_d, qd_d, qdd_d) + Kp e + Kd e_dot``.
"""

import numpy as np

from armkit._core import ArmkitError, Controller
from armkit._core import pd_equilibrium as _pd_equilibrium

__all__ = [
    "PD",
    "PDGravity",
    "PID",
    "Decentralized",
    "ComputedTorque",
    "InverseDynamicsFeedForward",
    "pd_equilibrium",
    "gains",
]


class PD(Controller):
    """PD control ``u = Kp (q_d - q) + Kd (qd_d - qd)`` (N m).

    `kp` (N m/rad), `kd` (N m s/rad): scalar, ``(nq,)`` or ``(nq, nq)``. With a constant reference the
    robot settles at ``pd_equilibrium(robot, kp, q_d)``, where ``g(q) = Kp (q_d - q)``: a steady-state
    error largest at the joints that carry most weight.
    """

    def __new__(cls, robot, kp, kd, reference=None):
        return super().__new__(cls, "pd", robot, dict(kp=kp, kd=kd, reference=reference))


class PDGravity(Controller):
    """PD control with gravity compensation ``u = Kp e + Kd e_dot + g_hat(q)`` (N m).

    `g_hat` is the gravity of the believed `robot`; with ``g_hat = g`` the robot settles at a constant
    reference with no steady-state error. Gains as in `PD`.
    """

    def __new__(cls, robot, kp, kd, reference=None):
        return super().__new__(cls, "pd_gravity", robot, dict(kp=kp, kd=kd, reference=reference))


class PID(Controller):
    """PID control ``u = Kp e + Ki z + Kd d`` (N m), ``z = int e dt``, ``d`` the (filtered) ``e_dot``.

    The integral removes PD's steady-state error (at equilibrium ``Ki z = g(q_d)``). It integrates
    over the time difference between successive calls (the first call integrates nothing; `reset()`
    restarts), by the rectangle rule.

    - `anti_windup`: ``"none"``; ``"clamping"`` (joint k stops integrating while ``|u_k| > tau_max_k``
      and ``e_k`` pushes further out); ``"back_calculation"`` (``z_dot = e + Kb (sat(u) - u)``,
      ``Kb = 1 / (tracking_time Ki)``, default ``tracking_time = sqrt(Kd / Ki)`` per joint).
    - `tau_max` ``(nq,)`` or scalar (N m): the output is saturated to it; the anti-windup schemes need
      it (default there: the robot's effort limits).
    - `integral_limit` ``(nq,)`` or scalar (rad s): ``|z_k| <= limit_k``.
    - `derivative_filter` (s): time constant ``T_f`` of ``T_f d_dot + d = e_dot``; 0 = no filter.
    """

    def __new__(
        cls,
        robot,
        kp,
        ki=None,
        kd=None,
        reference=None,
        anti_windup="none",
        tau_max=None,
        integral_limit=None,
        derivative_filter=0.0,
        tracking_time=None,
    ):
        params = dict(
            kp=kp,
            ki=ki,
            kd=kd,
            reference=reference,
            anti_windup=anti_windup,
            tau_max=tau_max,
            integral_limit=integral_limit,
            derivative_filter=derivative_filter,
            tracking_time=tracking_time,
        )
        return super().__new__(cls, "pid", robot, params)


class Decentralized(Controller):
    """Independent joint control: per-joint PD/PID, the coupling torques acting as disturbances.

    ``u_k = [J_k qdd_d,k] + [F_k qd_d,k] + Kp_k e_k + Ki_k int e_k dt + Kd_k e_dot_k`` with
    ``J_k = H_kk(q_nominal)`` (the reflected inertia, armature included; `q_nominal` defaults to the
    reference at t = 0) and ``F_k`` the joint's viscous damping. Give either `kp` and `kd` (scalars or
    ``(nq,)``, N m/rad, N m s/rad) or `omega_n` (rad/s) and `zeta` (default 1), which design
    ``Kp_k = J_k omega_n^2``, ``Kd_k = 2 J_k zeta omega_n``. `ki` per joint (default 0);
    `feedforward`: ``"none"``, ``"velocity"``, ``"acceleration"`` or ``"both"``; the PID options of `PID`.
    """

    def __new__(
        cls,
        robot,
        kp=None,
        kd=None,
        ki=None,
        reference=None,
        omega_n=None,
        zeta=None,
        q_nominal=None,
        feedforward="none",
        anti_windup="none",
        tau_max=None,
        integral_limit=None,
        derivative_filter=0.0,
        tracking_time=None,
    ):
        params = dict(
            kp=kp,
            kd=kd,
            ki=ki,
            reference=reference,
            omega_n=omega_n,
            zeta=zeta,
            q_nominal=q_nominal,
            feedforward=feedforward,
            anti_windup=anti_windup,
            tau_max=tau_max,
            integral_limit=integral_limit,
            derivative_filter=derivative_filter,
            tracking_time=tracking_time,
        )
        return super().__new__(cls, "decentralized", robot, params)


class ComputedTorque(Controller):
    """Computed torque (feedback linearisation) ``u = H_hat(q) nu + h_hat(q, qd)``,
    ``nu = qdd_d + Kd e_dot + Kp e``, computed as one RNEA at ``(q, qd, nu)``.

    `kp` (1/s^2) and `kd` (1/s) are acceleration-level gains (``gains(omega_n, zeta)``). With the
    exact model the error obeys ``e_ddot + Kd e_dot + Kp e = 0``; the closed-loop poles are the roots
    of ``s^2 + Kd s + Kp`` at every configuration.
    """

    def __new__(cls, robot, kp, kd, reference=None):
        return super().__new__(cls, "computed_torque", robot, dict(kp=kp, kd=kd, reference=reference))


class InverseDynamicsFeedForward(Controller):
    """Inverse-dynamics feed-forward plus PD ``u = RNEA_hat(q_d, qd_d, qdd_d) + Kp e + Kd e_dot``.

    The feed-forward is computed open loop from the reference; `kp`, `kd` are torque-level gains
    (as in `PD`; ``gains(omega_n, zeta, robot=robot)`` scales them by the inertia).
    """

    def __new__(cls, robot, kp, kd, reference=None):
        params = dict(kp=kp, kd=kd, reference=reference)
        return super().__new__(cls, "inverse_dynamics_feed_forward", robot, params)


def pd_equilibrium(robot, kp, q_ref, q0=None, tol=1e-10, max_iter=100):
    """The configuration ``q`` (``(nq,)``, rad) where PD control settles: ``g(q) = Kp (q_ref - q)``.

    Newton's method on ``r(q) = g(q) - Kp (q_ref - q)`` (Jacobian ``dg/dq + Kp``, ``dg/dq`` by central
    differences) from `q0` (default `q_ref`), with a backtracking line search, to ``max |r| <= tol``
    (N m). ``q_ref - q`` is PD's steady-state error. `kp`: scalar, ``(nq,)`` or ``(nq, nq)``.
    Raises `armkit.ShapeError` for bad shapes and `armkit.ArmkitError` when Newton does not converge.
    """
    return _pd_equilibrium(robot, kp, q_ref, q0, tol, max_iter)


def gains(omega_n, zeta=1.0, robot=None, q=None, inertia=None):
    """Gains ``(kp, kd)`` placing each joint's poles at ``s^2 + 2 zeta omega_n s + omega_n^2``.

    Without `robot`/`inertia`: acceleration-level gains ``kp = omega_n^2``, ``kd = 2 zeta omega_n``
    (for `ComputedTorque`). With `inertia` (``(nq,)``, kg m^2) or `robot` (``J = diag H(q)``, the
    reflected inertia at `q`, default ``robot.neutral()``): torque-level gains ``kp = J omega_n^2``,
    ``kd = 2 J zeta omega_n`` (for `PD`, `PDGravity`, `PID`, `InverseDynamicsFeedForward`).
    `omega_n` (rad/s) and `zeta` are scalars or per-joint vectors. Returns two float64 arrays, ``(nq,)``
    when a per-joint quantity is given, else of the broadcast shape of `omega_n` and `zeta`.
    """
    w = np.asarray(omega_n, dtype=float)
    z = np.asarray(zeta, dtype=float)
    if not (np.all(np.isfinite(w)) and np.all(w > 0)):
        raise ArmkitError("omega_n must be finite and > 0")
    if not (np.all(np.isfinite(z)) and np.all(z >= 0)):
        raise ArmkitError("zeta must be finite and >= 0")
    if inertia is not None and robot is not None:
        raise ArmkitError("give robot or inertia, not both")
    j = np.ones(())
    if robot is not None:
        q = robot.neutral() if q is None else q
        j = np.diag(robot.mass_matrix(q)).copy()
    elif inertia is not None:
        j = np.asarray(inertia, dtype=float)
        if not (np.all(np.isfinite(j)) and np.all(j > 0)):
            raise ArmkitError("inertia must be finite and > 0")
    kp = j * w * w
    kd = 2.0 * j * z * w
    kp, kd = np.broadcast_arrays(kp, kd)
    return np.array(kp, dtype=float), np.array(kd, dtype=float)
