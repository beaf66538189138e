"""Teaching example: the references and control laws of `armkit demo` written again in plain numpy over the
`Robot`'s kinematics and dynamics, as callables ``tau = law(t, q, qd, sensors)`` that `armkit.Simulation.run`
calls at each control instant. The package runs the Rust laws of `armkit.control`; these are here to be read
beside the textbook, each docstring giving its equation (Siciliano, Sciavicco, Villani, Oriolo, *Robotics:
Modelling, Planning and Control*, Springer 2009: ch. 8.5 computed torque, 8.6 operational space, 9.3
impedance, 9.4-9.6 force and hybrid force/motion; Khatib 1987 for the operational-space formulation).
python/tests/test_demo_laws.py checks each law through the forward dynamics and against the built-in one.

Run: ``python examples/teaching_laws.py`` drives the Panda's tool down the demo's straight descent with the
numpy operational-space law and with `armkit.control.OperationalSpace`, and prints how far apart the two
tool paths are.

Conventions: world frame, 6-vectors ``[linear; angular]``, pose error ``e = [p_d - p; log(R_d R^T)]`` (the
rotation vector of the orientation error, world axes), SI units.
"""

import numpy as np

import armkit
from armkit import spatial

__all__ = ["quintic_profile", "JointQuintic", "PoseLine", "pose_error", "ComputedTorqueLaw", "TaskLaw",
           "ImpedanceLaw", "HybridLaw", "ft_world"]


def quintic_profile(t, duration):
    """``s(t) = 10 tau^3 - 15 tau^4 + 6 tau^5`` with ``tau = t / duration`` clipped to [0, 1]: ``(s, ds/dt,
    d2s/dt2)``, rest to rest."""
    tau = np.clip(t / duration, 0.0, 1.0)
    s = tau**3 * (10 - 15 * tau + 6 * tau**2)
    ds = 30 * tau**2 * (1 - tau) ** 2 / duration
    dds = 60 * tau * (1 - tau) * (1 - 2 * tau) / duration**2
    if t < 0 or t > duration:
        ds, dds = 0.0, 0.0
    return s, ds, dds


class JointQuintic:
    """The synchronised rest-to-rest quintic ``q(t) = q0 + s(t) (q1 - q0)`` (every joint starts and stops
    together); ``ref(t) -> (q, qd, qdd)`` (rad, rad/s, rad/s^2)."""

    def __init__(self, q0, q1, duration):
        self.q0, self.q1, self.duration = np.asarray(q0, float), np.asarray(q1, float), float(duration)

    def __call__(self, t):
        s, ds, dds = quintic_profile(t, self.duration)
        d = self.q1 - self.q0
        return self.q0 + s * d, ds * d, dds * d


class PoseLine:
    """A straight line with a quintic time law between two poses: position ``p0 + s (p1 - p0)``, orientation
    the geodesic ``exp(s log(R1 R0^T)) R0``; ``ref(t) -> (T (4, 4), twist (6,), acc (6,))`` in world axes."""

    def __init__(self, pose0, pose1, duration):
        self.pose0, self.pose1, self.duration = np.asarray(pose0, float), np.asarray(pose1, float), float(duration)
        self.dp = self.pose1[:3, 3] - self.pose0[:3, 3]
        self.w = spatial.log_so3(self.pose1[:3, :3] @ self.pose0[:3, :3].T)

    def __call__(self, t):
        s, ds, dds = quintic_profile(t, self.duration)
        pose = np.eye(4)
        pose[:3, 3] = self.pose0[:3, 3] + s * self.dp
        pose[:3, :3] = spatial.exp_so3(s * self.w) @ self.pose0[:3, :3]
        return pose, np.concatenate([ds * self.dp, ds * self.w]), np.concatenate([dds * self.dp, dds * self.w])


def pose_error(pose_d, pose):
    """``[p_d - p; log(R_d R^T)]`` (m, rad; world axes)."""
    return np.concatenate([pose_d[:3, 3] - pose[:3, 3], spatial.log_so3(pose_d[:3, :3] @ pose[:3, :3].T)])


def ft_world(sensors, pose):
    """The F/T reading of ``sensors`` (the wrench the environment exerts on the tool, sensor = tool frame)
    rotated to world axes; zeros when there is no reading."""
    reading = None
    if sensors is None:
        return np.zeros(6)
    if isinstance(sensors, dict):
        reading = sensors.get("ft")
    elif hasattr(sensors, "ft"):
        reading = sensors.ft
    else:
        reading = sensors
    if reading is None:
        return np.zeros(6)
    w = np.asarray(reading, dtype=float).reshape(6)
    r = pose[:3, :3]
    return np.concatenate([r @ w[:3], r @ w[3:]])


class ComputedTorqueLaw:
    """Joint-space computed torque ``u = H(q) (qdd_d + Kd (qd_d - qd) + Kp (q_d - q)) + C(q, qd) qd + g(q)``;
    ``kp``, ``kd`` in 1/s^2 and 1/s. ``reference``: a `JointQuintic`."""

    name = "ComputedTorque (py)"

    def __init__(self, robot, kp, kd, reference):
        self.robot, self.kp, self.kd, self.ref = robot, kp, kd, reference

    def __call__(self, t, q, qd, sensors=None):
        q_d, qd_d, qdd_d = self.ref(t)
        v = qdd_d + self.kd * (qd_d - qd) + self.kp * (q_d - q)
        return self.robot.mass_matrix(q) @ v + self.robot.nonlinear_effects(q, qd)


class TaskLaw:
    """Task-space motion control of the tool along a `PoseLine` (``kp`` 1/s^2, ``kd`` 1/s), three laws:

    - ``"osc"`` (operational space): ``u = J^T Lambda (a_d + Kd e_dot + Kp e - Jdot qd) + h + N^T u_0``,
      ``Lambda = (J H^-1 J^T)^-1``, ``N^T = I - J^T Jbar^T`` with ``Jbar = H^-1 J^T Lambda``; the task
      acceleration is then exactly the commanded one, and the posture torque
      ``u_0 = H (Kp_n (q_post - q) - Kd_n qd)`` acts in the null space only.
    - ``"jt-pd"``: ``u = J^T (Lambda_0 (Kp e + Kd e_dot)) + g(q) + N^T u_0`` with a constant ``Lambda_0``
      (the task inertia at the start): a PD on the pose error through the Jacobian transpose.
    - ``"ik-ct"``: IK at the acceleration level, then joint computed torque:
      ``qdd_d = J^# (a_d + Kd e_dot + Kp e - Jdot qd) + (I - J^# J)(Kp_n (q_post - q) - Kd_n qd)``,
      ``u = H qdd_d + h``.
    """

    def __init__(self, robot, kind, kp, kd, reference, posture, posture_gain=25.0):
        self.robot, self.kind, self.kp, self.kd, self.ref = robot, kind, kp, kd, reference
        self.posture = np.asarray(posture, float)
        self.kpn, self.kdn = posture_gain, 2 * np.sqrt(posture_gain)
        self.name = {"osc": "OperationalSpace (py)", "jt-pd": "TaskSpacePD (py)", "ik-ct": "IKComputedTorque (py)"}[kind]
        self.lambda0 = None

    def __call__(self, t, q, qd, sensors=None):
        r = self.robot
        pose_d, v_d, a_d = self.ref(t)
        pose = r.fk(q)
        jac = r.jacobian(q)
        e = pose_error(pose_d, pose)
        e_dot = v_d - jac @ qd
        hmat = r.mass_matrix(q)
        u0_acc = self.kpn * (self.posture - q) - self.kdn * qd
        if self.kind == "ik-ct":
            a_cmd = a_d + self.kd * e_dot + self.kp * e - r.jacobian_dot(q, qd) @ qd
            jpinv = np.linalg.pinv(jac)
            qdd_d = jpinv @ a_cmd + (np.eye(r.nq) - jpinv @ jac) @ u0_acc
            return hmat @ qdd_d + r.nonlinear_effects(q, qd)
        lam = r.task_space_inertia(q)
        jbar = np.linalg.solve(hmat, jac.T @ lam)
        null_t = np.eye(r.nq) - jac.T @ jbar.T
        if self.kind == "osc":
            a_cmd = a_d + self.kd * e_dot + self.kp * e - r.jacobian_dot(q, qd) @ qd
            return jac.T @ (lam @ a_cmd) + r.nonlinear_effects(q, qd) + null_t @ (hmat @ u0_acc)
        if self.lambda0 is None:
            self.lambda0 = lam
        return jac.T @ (self.lambda0 @ (self.kp * e + self.kd * e_dot)) + r.gravity_torques(q) + null_t @ (hmat @ u0_acc)


class ImpedanceLaw:
    """Cartesian impedance with the robot's own inertia (``M_d = Lambda(q)``), gravity compensated:
    ``u = J^T (K (x_d - x) + D (v_d - v)) + g(q) + N^T u_0``, ``K`` (6, 6) in N/m and N m/rad, ``D`` in
    N s/m and N m s/rad. At rest against the environment the contact wrench balances the spring exactly:
    ``F_env = -K e`` (the null-space posture torque produces no task force), so a reference ``delta`` below a
    surface of stiffness ``k_s`` presses with ``F = K_z k_s / (K_z + k_s) delta``."""

    name = "Impedance (py)"

    def __init__(self, robot, stiffness, damping, reference, posture, posture_gain=25.0):
        self.robot, self.k, self.d, self.ref = robot, np.asarray(stiffness, float), np.asarray(damping, float), reference
        self.posture = np.asarray(posture, float)
        self.kpn, self.kdn = posture_gain, 2 * np.sqrt(posture_gain)

    def __call__(self, t, q, qd, sensors=None):
        r = self.robot
        pose_d, v_d, _ = self.ref(t)
        jac = r.jacobian(q)
        e = pose_error(pose_d, r.fk(q))
        hmat = r.mass_matrix(q)
        lam = r.task_space_inertia(q)
        null_t = np.eye(r.nq) - jac.T @ np.linalg.solve(hmat, jac.T @ lam).T
        u0 = hmat @ (self.kpn * (self.posture - q) - self.kdn * qd)
        return jac.T @ (self.k @ e + self.d @ (v_d - jac @ qd)) + r.gravity_torques(q) + null_t @ u0


class HybridLaw:
    """Hybrid force/motion in world axes: force along ``z`` (the table's normal), motion along ``x``, ``y``
    and the orientation. With the selection ``S_m = diag(1, 1, 0, 1, 1, 1)``, ``S_f = I - S_m``:
    ``u = J^T (Lambda S_m (a_d + Kd e_dot + Kp e - Jdot qd) + S_f f_cmd - S_m F_env) + h + N^T u_0`` (the
    measured contact wrench ``F_env`` cancelled along the motion directions) with the force
    command (the push on the table along -z) ``f_z = -(F_d + Kp_f (F_d - F) + Ki_f int (F_d - F) dt) -
    D_f v_z``, ``F`` the measured normal force (the F/T reading) and ``F_d`` the target (N)."""

    name = "HybridForceMotion (py)"

    def __init__(self, robot, kp, kd, reference, force, posture, kp_force=0.5, ki_force=20.0, damping_force=None,
                 posture_gain=25.0):
        self.robot, self.kp, self.kd, self.ref, self.force = robot, kp, kd, reference, float(force)
        self.kpf, self.kif = kp_force, ki_force
        self.df = damping_force
        self.posture = np.asarray(posture, float)
        self.kpn, self.kdn = posture_gain, 2 * np.sqrt(posture_gain)
        self.integral, self.t_last = 0.0, None
        self.sm = np.diag([1.0, 1.0, 0.0, 1.0, 1.0, 1.0])

    def __call__(self, t, q, qd, sensors=None):
        r = self.robot
        pose_d, v_d, a_d = self.ref(t)
        pose = r.fk(q)
        jac = r.jacobian(q)
        v = jac @ qd
        e = pose_error(pose_d, pose)
        wrench = ft_world(sensors, pose)  # the environment's wrench on the tool, world axes
        f_meas = wrench[2]  # the table pushes the tool up: the normal force
        err = self.force - f_meas
        if self.t_last is not None:
            self.integral += err * (t - self.t_last)
        self.t_last = t
        hmat = r.mass_matrix(q)
        lam = r.task_space_inertia(q)
        df = self.df if self.df is not None else 2.0 * np.sqrt(lam[2, 2] * 2e4) * 0.5
        f_cmd = np.zeros(6)
        f_cmd[2] = -(self.force + self.kpf * err + self.kif * self.integral) - df * v[2]
        a_cmd = a_d + self.kd * (v_d - v) + self.kp * e - r.jacobian_dot(q, qd) @ qd
        null_t = np.eye(r.nq) - jac.T @ np.linalg.solve(hmat, jac.T @ lam).T
        u0 = hmat @ (self.kpn * (self.posture - q) - self.kdn * qd)
        # The measured contact wrench is cancelled along the motion directions (friction, moments), so that
        # Lambda^-1 does not couple it into the motion: x_ddot = S_m a_cmd + Lambda^-1 e_z (f_z + F_z).
        return (jac.T @ (lam @ (self.sm @ a_cmd) + f_cmd - self.sm @ wrench) + r.nonlinear_effects(q, qd)
                + null_t @ u0)


def compare_with_builtin(robot, kind):
    """Drives ``robot``'s tool down the demo's straight descent with the numpy `TaskLaw` ``kind`` (``"osc"``,
    ``"ik-ct"``) and with the built-in law the demo runs; returns ``(names, position gap (m), rotation gap)``,
    the largest differences of the two simulated tool positions and rotation matrices. The null-space
    postures of the two laws differ, which the task never feels."""
    from armkit import demo

    scene = demo.plan_scene(robot)
    gains = demo.design_gains(robot, scene, 1e-3)
    phases = demo.build_phases(robot, scene, kind, gains)
    _, _, duration, builtin, _, _, _ = phases[1]
    start = phases[0][2]  # the descent follows the joint-space phase on the demo's one clock
    line = PoseLine(scene.pose(scene.pre), scene.pose(scene.approach), duration)
    numpy_law = TaskLaw(robot, kind, gains.task_kp, gains.task_kd, lambda t: line(t - start), scene.q_pre)
    poses = []
    for law in (numpy_law, builtin):
        sim = armkit.Simulation(robot, dt=1e-3)
        sim.t = start
        poses.append(sim.run(duration, controller=law, q0=scene.q_pre, qd0=np.zeros(robot.nq)).ee_pose)
    gap_p = float(np.max(np.abs(poses[0][:, :3, 3] - poses[1][:, :3, 3])))
    gap_r = float(np.max(np.abs(poses[0][:, :3, :3] - poses[1][:, :3, :3])))
    return (numpy_law.name, builtin.name), gap_p, gap_r


def main():
    """Compares the numpy and the built-in task-space laws on the Panda (operational space; IK + computed torque
    too outside fast mode)."""
    import os

    robot = armkit.models.load("panda")
    for kind in ("osc",) if os.environ.get("ARMKIT_FAST") else ("osc", "ik-ct"):
        names, gap_p, gap_r = compare_with_builtin(robot, kind)
        print(f"{names[0]} vs {names[1]}: tool positions at most {gap_p * 1e3:.2e} mm apart, rotations {gap_r:.1e}")
        assert gap_p < 2e-5 and gap_r < 2e-4, (gap_p, gap_r)


if __name__ == "__main__":
    main()
