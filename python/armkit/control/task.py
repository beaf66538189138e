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

from armkit._core import IKComputedTorque, OperationalSpace, TaskSpacePD  # noqa: F401  (re-exported)

__all__ = ["TaskSpacePD", "OperationalSpace", "IKComputedTorque"]
