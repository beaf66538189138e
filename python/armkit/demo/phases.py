"""The demo's phases: the laws of `armkit.control` over `armkit.trajectory` references, gains designed from the
robot's own inertia and limits, the simulator with the table and the F/T sensor, and the run.

Phases (each with a written spec, checked by `armkit.demo.metrics.verdict`):

1. ``joint space``: a synchronised quintic from the start configuration to the pre-contact pose under
   computed torque (``u = H (qdd_d + Kd e' + Kp e) + h``);
2. ``task descent``: a straight line down to 2 cm above the table under operational-space control with a
   null-space posture task (``--controller`` swaps the law);
3a. ``contact``: impedance control (``F = K (x_d - x) + D (x_d' - x')``) with a reference below the table
    so that the spring holds 10 N at rest;
3b. ``slide``: hybrid force/motion control: 10 N along the table's normal, the slide along the table;
3c. ``retract``: the tool lifts 10 cm off the table.
"""

import sys
import time

import numpy as np

import armkit
from armkit.demo.scene import FORCE_N, DemoError

__all__ = ["PHASES", "CONTROLLERS", "INTEGRATORS", "Gains", "choose_dt", "design_gains", "build_phases",
           "make_simulation", "simulate", "TABLE_STIFFNESS", "TABLE_DAMPING", "TABLE_FRICTION", "DT_CHOICES",
           "DAMPING_STEP_MAX"]

TABLE_STIFFNESS = 2.0e4  # N/m
TABLE_DAMPING = 2.0  # s/m: Hunt-Crossley, F_n = k d (1 + c d_dot)
TABLE_FRICTION = 0.1  # Coulomb coefficient
CONTROLLERS = ("osc", "jt-pd", "ik-ct")
INTEGRATORS = ("semi_implicit_euler", "euler", "rk4", "rk45")

# name, kind ("motion" or "contact"), nominal duration (s), force window (s, phase-local) or None
PHASES = (
    ("1 joint space", "motion", 2.0, None),
    ("2 task descent", "motion", 1.5, None),
    ("3a contact", "contact", 2.0, (1.5, 2.0)),
    ("3b slide", "contact", 3.0, (0.3, 3.0)),
    ("3c retract", "motion", 1.0, None),
)

# What each phase does and what to look at (report.html).
EXPLAIN = {
    "1 joint space": "Computed torque drives every joint along one synchronised quintic from the start "
                     "configuration to the IK solution of the pre-contact pose. Look at the joint plot: the "
                     "solid lines sit on the dashed references; the torques stay inside their limits.",
    "2 task descent": "The tool moves 10 cm straight down toward the table under task-space control, a "
                      "null-space task holding the posture of a redundant arm. Look at the path: a straight "
                      "line; the errors stay below 2 mm and 20 mrad.",
    "3a contact": "Impedance control pushes the reference below the surface so that the spring settles at "
                  "10 N. Look at the force plot: the impact peak, then the settling on the 10 N line.",
    "3b slide": "Hybrid force/motion control slides the tool 15 cm along the table while it regulates 10 N "
                "along the normal. Look at the force (flat at 10 N) and the tangential error.",
    "3c retract": "Task-space control lifts the tool 10 cm off the table. Look at the force dropping to zero "
                  "and the path leaving the table along the normal.",
}


# The simulation and control periods `choose_dt` picks from (s), and the largest D_k dt / H_kk it accepts.
DT_CHOICES = (1e-3, 5e-4, 2e-4, 1e-4, 5e-5, 2e-5, 1e-5)
DAMPING_STEP_MAX = 3.0


def choose_dt(robot, scene):
    """The simulation and control period (s) for the task of ``scene`` on ``robot``, and a note saying why
    when it is not 1 ms (None otherwise).

    The controllers compensate the joint damping ``D qd`` of the robot they believe with the velocity measured
    at each control instant, held for the period ``dt``; the simulator's semi-implicit Euler integrates the
    damping implicitly, ``(H + A + dt D) qdd = tau - h - D qd``. The compensation then cancels ``D qd`` but
    leaves ``dt D`` as an inertia the controllers do not know: a joint whose ``D_k dt / H_kk`` is large (a
    light link with strong damping, e.g. the stock xarm7's last joint, 2 N m s on 1.4e-4 kg m^2) follows its
    commands ``1 + D_k dt / H_kk`` times more slowly. The period is the largest of `DT_CHOICES` with
    ``max_k D_k dt / H_kk <= DAMPING_STEP_MAX`` (3: each joint keeps at least half its bandwidth), ``H_kk``
    the smallest diagonal of the mass matrix (armature included) over the task's configurations; 1e-5 s
    when none is enough.
    """
    damping = np.asarray(robot.damping, dtype=float)
    if not np.any(damping > 0.0):
        return DT_CHOICES[0], None
    configurations = [scene.q0, scene.q_pre, *scene.q_task]
    h_min = np.min([np.diag(robot.mass_matrix(q)) for q in configurations], axis=0)
    rate = damping / h_min  # D_k / H_kk (1/s)
    dt = next((d for d in DT_CHOICES if np.max(rate) * d <= DAMPING_STEP_MAX), DT_CHOICES[-1])
    if dt == DT_CHOICES[0]:
        return dt, None
    k = int(np.argmax(rate))
    note = (f"dt {dt:g} s: joint {robot.joint_names[k]}'s damping {damping[k]:.3g} N m s on {h_min[k]:.3g} kg m^2 "
            f"is D dt / H = {rate[k] * DT_CHOICES[0]:.3g} at 1 ms, more than the controllers' period can cancel "
            f"(change it with --dt)")
    return dt, note


class Gains:
    """The gains of the run (SI units): ``joint_kp``, ``joint_kd`` (computed torque, 1/s^2, 1/s), ``task_kp``,
    ``task_kd`` (task space, 1/s^2, 1/s), ``posture_gain`` (1/s^2), ``stiffness`` and ``damping`` (6x6, the
    impedance in world axes, N/m and N m/rad; N s/m and N m s/rad), and ``joint_duration`` (s, the quintic
    of the first phase)."""

    def __init__(self, **kw):
        self.__dict__.update(kw)

    def summary(self):
        """One line: the bandwidths and the first phase's duration."""
        return (f"gains: joint w = {np.sqrt(self.joint_kp):.1f} rad/s, task w = {np.sqrt(self.task_kp):.1f} rad/s, "
                f"impedance {self.stiffness[0, 0]:.0f} N/m; joint-space phase {self.joint_duration:.1f} s")


def design_gains(robot, scene, dt):
    """Gains for ``robot`` on the task of ``scene`` at the control period ``dt`` (s), from the robot's own
    inertia and limits.

    - Bandwidths: joint ``w_j = 10`` rad/s and task ``w_t = 30`` rad/s, both at most ``0.05 / dt`` (a
      discrete loop at ``dt`` needs ``w dt << 1``), critically damped (``kd = 2 w``).
    - The joint-space quintic lasts the shortest whole half second (at least 2 s) in which every joint's peak
      speed ``1.875 |dq| / T`` stays under 3/4 of its velocity limit and its peak torque
      ``H_kk 5.774 |dq| / T^2 + |g_k|`` under 3/4 of its effort limit (``H``, ``g`` the larger of both ends;
      the acceleration gets at least a tenth of the limit).
    - Impedance: ``K = 1000`` N/m and 50 N m/rad, damping ``D = 2 sqrt(Lambda_kk K_kk)`` (critical, from the
      task inertia ``Lambda`` at the contact), limited so that the contact's apparent stiffness stays
      under the table's.
    """
    w_joint = min(10.0, 0.05 / dt)
    w_task = min(30.0, 0.05 / dt)
    dq = np.abs(scene.q_pre - scene.q0)
    vlim = np.where(np.isfinite(robot.velocity_limits), robot.velocity_limits, np.inf)
    elim = np.where(np.isfinite(robot.effort_limits), robot.effort_limits, np.inf)
    h_diag = np.maximum(np.diag(robot.mass_matrix(scene.q0)), np.diag(robot.mass_matrix(scene.q_pre)))
    g = np.maximum(np.abs(robot.gravity_torques(scene.q0)), np.abs(robot.gravity_torques(scene.q_pre)))
    t_vel = np.max(1.875 * dq / (0.75 * vlim))
    if np.any(g > 0.9 * elim):
        k = int(np.argmax(g / elim))
        raise DemoError(f"joint {robot.joint_names[k]} needs {g[k]:.3g} N m to hold the task's configuration against "
                        f"gravity, more than 90 % of its effort limit {elim[k]:.3g} N m")
    spare = np.maximum(0.75 * elim - g, 0.1 * elim)
    t_acc = np.max(np.sqrt(5.774 * h_diag * dq / spare))
    duration = max(2.0, np.ceil(2.0 * max(t_vel, t_acc)) / 2.0)
    lam = robot.task_space_inertia(scene.q_task[3])
    k_lin, k_rot = 1000.0, 50.0
    stiffness = np.diag([k_lin] * 3 + [k_rot] * 3)
    damping = np.diag(2.0 * np.sqrt(np.maximum(np.diag(lam), 1e-6) * np.diag(stiffness)))
    return Gains(joint_kp=w_joint ** 2, joint_kd=2.0 * w_joint, task_kp=w_task ** 2, task_kd=2.0 * w_task,
                 posture_gain=25.0, stiffness=stiffness, damping=damping, joint_duration=float(duration))


def build_phases(robot, scene, controller, gains):
    """The phases of the task of ``scene`` on ``robot`` with ``gains`` (`design_gains`) and the task-space law
    ``controller``, as ``(name, kind, duration, law, reference, position_axes, force_window)``: ``law`` a controller
    of `armkit.control`, ``reference(t) -> (pose_d (4, 4), q_d (nq,) or None)`` for the metrics, ``position_axes``
    the task axes whose position error counts (in the table's frame: tangential only in contact).

    The phases run back to back on one clock (`simulate`): each reference is a trajectory in the run's time
    ``t``, held at its start before its phase begins (``trajectory.via_poses`` with the phase's start time), so
    ``reference(t)`` is what the phase's controller follows at ``t``."""
    from armkit import control, trajectory

    posture = scene.q_pre
    posture_kw = dict(posture=posture, posture_gain=gains.posture_gain) if robot.nq > 6 else {}
    n = scene.normal
    surface = -FORCE_N / TABLE_STIFFNESS * n  # where the tool's sphere sits when the table holds FORCE_N
    durations = [gains.joint_duration] + [p[2] for p in PHASES[1:]]
    starts = np.concatenate([[0.0], np.cumsum(durations)[:-1]])
    # 1. joint space: a synchronised quintic from q0 to q_pre under computed torque.
    d1 = gains.joint_duration
    quintic = trajectory.quintic(scene.q0, scene.q_pre, d1)
    ct = control.ComputedTorque(robot, kp=gains.joint_kp, kd=gains.joint_kd, reference=quintic)

    def line(p0, p1, start, duration):
        # a quintic straight line on [start, start + duration] of the run's clock, held before and after
        return trajectory.via_poses(np.array([scene.pose(p0), scene.pose(p1)]), times=[start, start + duration],
                                    profile="quintic")

    def task(ref):
        kp, kd = gains.task_kp, gains.task_kd
        if controller == "jt-pd":  # gains in N/m, N m/rad: the task inertia at the contact times kp, kd
            lam = np.diag(robot.task_space_inertia(scene.q_task[3]))
            return control.TaskSpacePD(robot, kp=kp * lam, kd=kd * lam, reference=ref, **posture_kw)
        cls = control.OperationalSpace if controller == "osc" else control.IKComputedTorque
        return cls(robot, kp=kp, kd=kd, reference=ref, **posture_kw)

    # 2. descent along the normal to APPROACH_HEIGHT above the slide's start.
    down = line(scene.pre, scene.approach, starts[1], durations[1])
    # 3a. impedance: the reference goes below the surface so that the spring holds FORCE_N at rest:
    #     K (x_s - x_ref) = F with x_s the compressed surface.
    k_lin = gains.stiffness[0, 0]
    press = line(scene.approach, scene.slide_start + surface - FORCE_N / k_lin * n, starts[2], 1.0)
    imp = control.Impedance(robot, stiffness=gains.stiffness, damping=gains.damping, reference=press, **posture_kw)
    # 3b. hybrid force/motion: FORCE_N along the tool's z axis (into the table), the slide in the plane.
    slide = line(scene.slide_start + surface, scene.slide_end + surface, starts[3], durations[3] - 0.5)
    hyb = control.HybridForceMotion(robot, force=FORCE_N, reference=slide, task_frame=scene.rotation,
                                    kp=gains.task_kp, kd=gains.task_kd, **posture_kw)
    # 3c. retract along the normal.
    up = line(scene.slide_end + surface, scene.retract, starts[4], durations[4])

    def joint_ref(t):
        q_d = quintic(t)[0]
        return robot.fk(q_d), q_d

    def pose_ref(traj):
        return lambda t: (traj(t)[0], None)

    laws = [(ct, joint_ref), (task(down), pose_ref(down)), (imp, pose_ref(press)), (hyb, pose_ref(slide)),
            (task(up), pose_ref(up))]
    out = []
    for (name, kind, _, window), (law, ref), duration in zip(PHASES, laws, durations):
        axes = "tangential" if kind == "contact" else "xyz"
        out.append((name, kind, float(duration), law, ref, axes, window))
    return out


def make_simulation(robot, scene, dt=1e-3, integrator="semi_implicit_euler"):
    """The simulator of ``robot`` at ``dt`` (s) with ``integrator``: the table of ``scene`` as a compliant plane (`armkit.sim.Plane`) through the contact point, touched
    by the tool frame, which carries an F/T sensor."""
    from armkit import sim as S

    table = S.Plane(point=tuple(scene.contact), normal=tuple(scene.normal), stiffness=TABLE_STIFFNESS,
                    damping=TABLE_DAMPING, friction=TABLE_FRICTION)
    try:
        return armkit.Simulation(robot, dt=dt, integrator=integrator, contacts=[table],
                                 contact_frames=[robot.end_effector], sensor=S.ForceTorqueSensor(robot.end_effector))
    except armkit.ArmkitError as e:
        raise DemoError(f"cannot build the simulation: {' '.join(str(e).split())}") from None


LOG_KEYS = ("t", "q", "qd", "tau", "tau_cmd", "ee_pose", "contact_wrench", "ft", "energy")


def simulate(sim, phases, q0, progress=True):
    """Runs ``phases`` (`build_phases`) on the simulation ``sim`` back to back from ``q0`` at rest, in one
    ``sim.run(phases=[(duration, law), ...])``: one clock, one state, each law reset at the start of its phase
    (a line on standard error when ``progress``). Returns ``(parts, wall)``: per phase a dict of the Log's
    arrays (its rows by ``log.phase``; ``t`` the run's time) with its saturation count (the steps and joints at
    which the applied torque was clipped, ``tau != tau_cmd``), and the wall time (s) of the simulation. A
    diverging simulation is a `DemoError` naming the phase, the time and the advice (``--dt``,
    ``--integrator``)."""
    import re

    total = sum(p[2] for p in phases)
    if progress:
        print(f"simulating {total:.2f} s in {len(phases)} phases ...", file=sys.stderr)
    t0 = time.perf_counter()
    try:
        log = sim.run(phases=[(p[2], p[3]) for p in phases], q0=q0, qd0=np.zeros(len(q0)))
    except armkit.ArmkitError as e:
        why = " ".join(str(e).split()).replace("try a smaller dt or another integrator",
                                               "try a smaller --dt or another --integrator")
        step = re.search(r"\(step (\d+)\)", why)
        bounds = np.cumsum([int(round(p[2] / sim.dt)) for p in phases])
        k = min(int(np.searchsorted(bounds, int(step.group(1)), side="right")), len(phases) - 1) if step else None
        raise DemoError(f"phase {phases[k][0]}: {why}" if k is not None else why) from None
    wall = time.perf_counter() - t0
    phase = np.asarray(log.phase)
    arrays = {key: np.asarray(getattr(log, key)) for key in LOG_KEYS}
    parts = []
    for k in range(len(phases)):
        rows = phase == k
        part = {key: a[rows] for key, a in arrays.items()}
        part["saturations"] = int(np.count_nonzero(part["tau"] != part["tau_cmd"]))
        parts.append(part)
    return parts, wall
