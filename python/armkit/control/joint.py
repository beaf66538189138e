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

from armkit._core import ArmkitError
from armkit._core import (  # noqa: F401  (re-exported)
    PD,
    PID,
    ComputedTorque,
    Decentralized,
    InverseDynamicsFeedForward,
    PDGravity,
    pd_equilibrium,
)
from armkit._core import _design_gains, _reflected_inertia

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


def gains(omega_n, zeta=1.0, robot=None, q=None, inertia=None):
    """Gains ``(kp, kd)`` placing each joint's poles at ``s^2 + 2 zeta omega_n s + omega_n^2``.

    Parameters: `omega_n` (rad/s, > 0) and `zeta` (>= 0), scalars or per-joint vectors; `robot` and `q`
    (the reflected inertia ``J = diag H(q)``, armature included, `q` default ``robot.neutral()``) or
    `inertia` (``(nq,)``, kg m^2). Without `robot`/`inertia`: acceleration-level gains
    ``kp = omega_n^2``, ``kd = 2 zeta omega_n`` (for `ComputedTorque`); with them torque-level gains
    ``kp = J omega_n^2``, ``kd = 2 J zeta omega_n`` (for `PD`, `PDGravity`, `PID`,
    `InverseDynamicsFeedForward`). The design is the core's (``control::gains``). Returns two float64
    arrays, ``(nq,)`` when a per-joint quantity is given, else of the broadcast shape of `omega_n` and
    `zeta`. Raises `armkit.ArmkitError` for values out of range.
    """
    if inertia is not None and robot is not None:
        raise ArmkitError("give robot or inertia, not both")
    j = np.ones(())
    if robot is not None:
        j = np.asarray(_reflected_inertia(robot, q), dtype=float)
    elif inertia is not None:
        j = np.asarray(inertia, dtype=float)
    w, z, j = np.broadcast_arrays(np.asarray(omega_n, dtype=float), np.asarray(zeta, dtype=float), j)
    kp, kd = _design_gains(list(w.ravel()), list(z.ravel()), list(j.ravel()))
    return np.array(kp, dtype=float).reshape(w.shape), np.array(kd, dtype=float).reshape(w.shape)
