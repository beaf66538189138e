"""Task-space controllers of `armkit.control`: `TaskSpacePD`, `OperationalSpace`, `IKComputedTorque`.

Every task-space controller regulates one frame (``frame=None``: the robot's end effector) towards a
``reference``: a pose ``(4, 4)`` (``world_from_target``) or an `armkit.trajectory` Cartesian trajectory.
Conventions: 6-vectors ``[linear; angular]`` in world axes, the pose error ``e = [p_d - p; e_O]``.

Common keyword arguments:

- ``kp``, ``kd``: gains, a scalar, a 6-vector (diagonal) or a ``(6, 6)`` matrix (``(3, 3)`` or 3-vectors for
  ``mask="position"``); ``kd`` defaults to ``2 sqrt(kp)`` (critical damping of the designed error dynamics).
- ``orientation_error``: ``"quaternion"`` (default; ``2 eps`` of ``q_d q^-1`` with ``eta >= 0``, the short
  way: ``q`` and ``-q`` are the same orientation), ``"angle_axis"`` (``theta a``), ``"rotation_matrix"``
  (``1/2 sum n x n_d = sin(theta) a``), ``"euler_rpy"``, ``"euler_zyz"`` (angle differences with the
  analytic Jacobian; a clear ``ArmkitError`` when the current or desired orientation is within
  ``euler_tolerance`` (default 0.02) of the representation singularity, ``|cos pitch|`` or ``|sin b|``).
- ``mask``: ``None`` (six axes), ``"position"``, ``"orientation"`` or six booleans (world axes).
- ``posture`` (``(nq,)``), ``posture_gain`` (scalar/vector/matrix, default 10), ``posture_damping``
  (default ``2 sqrt(posture_gain)``): a joint posture ``tau_0 = K (q_0 - q) - D qd`` (N m) for redundant arms,
  projected by ``projector="dynamic"`` (``I - J^T Jbar^T``: no effect on the task) or ``"kinematic"``
  (``I - J^T J^+T``: disturbs the task, as the course notes warn).
- ``damping_max`` and ``damping_threshold`` (default 0.01 both): near singularities the task inertia
  ``Lambda = (J H^-1 J^T)^-1`` is damped, ``V diag(s / (s^2 + d^2)) V^T`` with
  ``d^2 = d_max^2 (1 - (s_min / threshold)^2)`` when ``s_min < threshold``; ``ctrl.task_diagnostics()``
  reports the damping applied.
"""

from armkit._core import Controller

__all__ = ["TaskSpacePD", "OperationalSpace", "IKComputedTorque"]


def task_params(reference, frame, orientation_error, mask, posture, posture_gain, posture_damping, projector,
                damping_max, damping_threshold, euler_tolerance, **extra):
    """The parameter dict shared by every task-space controller (``None`` entries are defaults)."""
    if mask is not None and not isinstance(mask, str):
        mask = [bool(x) for x in mask]
    return dict(reference=reference, frame=frame, orientation_error=orientation_error, mask=mask,
                posture=posture, posture_gain=posture_gain, posture_damping=posture_damping,
                projector=projector, damping_max=damping_max, damping_threshold=damping_threshold,
                euler_tolerance=euler_tolerance, **extra)


class TaskSpacePD(Controller):
    """Jacobian-transpose PD plus gravity: ``u = J^T (Kp e + Kd e_dot) + g(q) + N^T tau_0``.

    The common "Cartesian impedance" of industrial controllers, without the task inertia: ``kp`` in N/m and
    N m/rad, ``kd`` in N s/m and N m s/rad. The tool converges to the reference but, because the
    configuration-dependent ``Lambda(q)`` is not compensated, not along a straight line.
    """

    def __new__(cls, robot, kp, kd=None, reference=None, frame=None, orientation_error="quaternion",
                posture=None, posture_gain=None, projector="dynamic", mask=None, posture_damping=None,
                damping_max=None, damping_threshold=None, euler_tolerance=None):
        p = task_params(reference, frame, orientation_error, mask, posture, posture_gain, posture_damping,
                        projector, damping_max, damping_threshold, euler_tolerance, kp=kp, kd=kd)
        return super().__new__(cls, "task_space_pd", robot, p)


class OperationalSpace(Controller):
    """Operational-space control: ``u = J^T [Lambda_hat (xdd_d + Kd e_dot + Kp e) + mu_hat] + N^T tau_0``.

    Cartesian computed torque (Khatib 1987): ``Lambda_hat`` the (damped) task inertia of the believed robot,
    ``mu_hat = Jbar^T h - Lambda Jdot qd`` the Cartesian bias (the null-space part of ``h = C qd + g`` is
    compensated too). With an exact model the error obeys ``e'' + Kd e' + Kp e = 0`` on every axis,
    decoupled: a step is followed along a straight line. ``kp`` in 1/s^2, ``kd`` in 1/s.
    """

    def __new__(cls, robot, kp, kd=None, reference=None, frame=None, orientation_error="quaternion",
                posture=None, posture_gain=None, projector="dynamic", mask=None, posture_damping=None,
                damping_max=None, damping_threshold=None, euler_tolerance=None):
        p = task_params(reference, frame, orientation_error, mask, posture, posture_gain, posture_damping,
                        projector, damping_max, damping_threshold, euler_tolerance, kp=kp, kd=kd)
        return super().__new__(cls, "operational_space", robot, p)


class IKComputedTorque(Controller):
    """Second-order IK plus joint computed torque.

    ``qdd_d = J^# (xdd_d + Kd e_dot + Kp e - Jdot qd) + (I - J^# J) qdd_0``, ``u = H qdd_d + h`` (RNEA), with
    ``J^#`` the dynamically consistent inverse ``Jbar`` (``projector="dynamic"``) or the pseudo-inverse
    (``"kinematic"``), damped near singularities, and ``qdd_0 = posture_gain (q_0 - q) - posture_damping qd``
    a posture *acceleration* (1/s^2, 1/s). The tracking error follows ``e'' + Kd e' + Kp e = 0``.
    """

    def __new__(cls, robot, kp, kd=None, reference=None, frame=None, orientation_error="quaternion",
                posture=None, posture_gain=None, projector="dynamic", mask=None, posture_damping=None,
                damping_max=None, damping_threshold=None, euler_tolerance=None):
        p = task_params(reference, frame, orientation_error, mask, posture, posture_gain, posture_damping,
                        projector, damping_max, damping_threshold, euler_tolerance, kp=kp, kd=kd)
        return super().__new__(cls, "ik_computed_torque", robot, p)
