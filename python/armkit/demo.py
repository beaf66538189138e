"""``armkit demo``: a URDF to a simulated, plotted, force-controlled task in one command.

    armkit demo [--robot NAME|URDF] [--tip FRAME] [--out DIR] [--controller osc|jt-pd|ik-ct]
                [--laws auto|builtin|python] [--quiet] [--json] [--view] [--port N]

On the embedded Panda by default, in one simulated run (`armkit.Simulation`, 1 kHz):

1. joint space: IK finds a pre-contact pose 12 cm above a table; a synchronised quintic takes the arm there
   under computed torque;
2. task space: the tool descends 10 cm along a straight line under operational-space control with a
   null-space posture task (``--controller`` swaps the law: ``osc``, ``jt-pd`` = J^T PD + gravity,
   ``ik-ct`` = IK + joint computed torque);
3. contact: impedance control makes contact with the table and holds 10 N, hybrid force/motion slides the
   tool 15 cm along the table at 10 N, then the tool retracts.

The table is a compliant plane (`armkit.sim.Plane`: 2e4 N/m, Hunt-Crossley damping, friction 0.1) under
the tool, which carries an F/T sensor (`armkit.sim.ForceTorqueSensor`). The laws are `armkit.control`'s
(``ComputedTorque``, ``OperationalSpace`` / ``TaskSpacePD`` / ``IKComputedTorque``, ``Impedance``,
``HybridForceMotion``, run in Rust inside the simulator) over `armkit.trajectory` references; where a build
lacks them, the numpy laws of `armkit.demo_laws` run instead (marked "(py)" in the table).

It prints a table per phase measured from the run (duration, RMS and max position and orientation
tracking errors, contact force mean and standard deviation against 10 N, peak torque against the limits,
saturations, actuator work, simulated time / wall time) and writes ``--out`` (default ``armkit-demo/``):
PNG plots, ``report.html`` (the plots and the table), ``log.npz`` (the raw arrays) and ``summary.json``.
Bad arguments give one line on standard error and exit code 2 (`DemoError`).
"""

import argparse
import json
import os
import sys
import time
from dataclasses import dataclass, field

import numpy as np

import armkit

__all__ = ["DemoError", "Scene", "plan_scene", "run_demo", "format_table", "write_outputs", "main"]

FORCE_N = 10.0  # the contact force to hold (N)
SLIDE_M = 0.15  # the sliding distance along the table (m)
PRE_HEIGHT = 0.12  # the pre-contact pose above the table (m)
APPROACH_HEIGHT = 0.02  # where the task-space descent ends (m)
TABLE_STIFFNESS = 2.0e4  # N/m
TABLE_DAMPING = 2.0  # s/m: Hunt-Crossley, F_n = k d (1 + c d_dot)
TABLE_FRICTION = 0.1  # Coulomb coefficient
CONTROLLERS = ("osc", "jt-pd", "ik-ct")


class DemoError(Exception):
    """A bad argument or an impossible task: `main` prints its message on one line and exits with code 2."""


@dataclass
class Scene:
    """Where the task happens (world frame, m): the table plane ``z = table_z`` (normal +z), the contact point
    ``contact`` on it, the tool orientation ``rotation`` (its z axis pointing down into the table), the start
    configuration ``q0`` and the IK solution ``q_pre`` of the pre-contact pose."""

    robot: object
    table_z: float
    contact: np.ndarray
    rotation: np.ndarray
    q0: np.ndarray
    q_pre: np.ndarray
    slide_dir: np.ndarray = field(default_factory=lambda: np.array([0.0, 1.0, 0.0]))

    def pose(self, point):
        """``world_from_tool`` with the task orientation at ``point``."""
        out = np.eye(4)
        out[:3, :3] = self.rotation
        out[:3, 3] = point
        return out

    @property
    def pre(self):
        """The pre-contact point, ``PRE_HEIGHT`` above the start of the slide."""
        return self.slide_start + np.array([0.0, 0.0, PRE_HEIGHT])

    @property
    def approach(self):
        """Where the task-space descent ends, ``APPROACH_HEIGHT`` above the start of the slide."""
        return self.slide_start + np.array([0.0, 0.0, APPROACH_HEIGHT])

    @property
    def slide_start(self):
        return self.contact - 0.5 * SLIDE_M * self.slide_dir

    @property
    def slide_end(self):
        return self.contact + 0.5 * SLIDE_M * self.slide_dir


def load_robot(spec, tip=None):
    """The robot named ``spec`` (embedded) or read from the URDF file ``spec``; `DemoError` when neither."""
    if spec.endswith(".urdf") or os.path.sep in spec or os.path.exists(spec):
        if not os.path.isfile(spec):
            raise DemoError(f"no such URDF file: {spec}")
        try:
            return armkit.Robot.from_urdf(spec, tip=tip)
        except (armkit.ArmkitError, OSError) as e:
            raise DemoError(f"cannot load {spec}: {e}") from None
    if spec not in armkit.models.names():
        raise DemoError(f"unknown robot '{spec}' (embedded: {', '.join(armkit.models.names())}; or a URDF path)")
    robot = armkit.models.load(spec)
    if tip is not None:
        try:
            robot.end_effector = tip
        except armkit.ArmkitError as e:
            raise DemoError(f"unknown tip frame '{tip}': {e}") from None
    return robot


def _start_configuration(robot):
    q = np.clip(np.asarray(robot.neutral(), dtype=float), robot.lower, robot.upper)
    mid = np.where(np.isfinite(robot.lower + robot.upper), (robot.lower + robot.upper) / 2, 0.0)
    return np.where(np.isfinite(q), q, mid)


def _near(robot, q, ref):
    """``q`` with each joint moved by whole turns (2 pi) toward ``ref`` while it stays within the limits (a
    joint with a +-2 pi range has two equivalent angles; the quintic should not take the long way)."""
    q = q.copy()
    for k in range(len(q)):
        for _ in range(3):
            step = -2 * np.pi * np.sign(q[k] - ref[k])
            if abs(q[k] + step - ref[k]) < abs(q[k] - ref[k]) and robot.lower[k] <= q[k] + step <= robot.upper[k]:
                q[k] += step
    return q


def plan_scene(robot):
    """Places the table and the task in the robot's workspace and checks, by IK within the joint limits,
    that the tool reaches every pose of the task pointing down (pre-contact, approach, contact, both ends
    of the slide). Candidates: the contact point at 35-65 % of the arm's reach in front of the shoulder,
    20-50 % of the reach below it. Raises `DemoError` when none is reachable (or the robot has fewer than
    6 joints: the task needs the full tool pose)."""
    if robot.nq < 6:
        raise DemoError(f"robot {robot.name} has {robot.nq} joints: the demo needs 6 or more (a full tool pose)")
    q0 = _start_configuration(robot)
    samples = robot.random_configurations(2000, seed=0)
    shoulder = np.asarray(robot.fk_all(q0), dtype=float)[min(1, len(robot.frame_names) - 1), :3, 3]
    tips = np.asarray(robot.fk(samples), dtype=float)[:, :3, 3]
    reach = float(np.max(np.linalg.norm(tips - shoulder, axis=1)))
    down = np.diag([1.0, -1.0, -1.0])  # Rx(pi): the tool z axis along -z
    for a in (0.55, 0.45, 0.65, 0.35):
        for b in (0.25, 0.35, 0.5, 0.15):
            contact = shoulder + np.array([a * reach, 0.0, -b * reach])
            scene = Scene(robot, float(contact[2]), contact, down, q0, q0)
            seed = q0
            ok = True
            for k, point in enumerate((scene.pre, scene.approach, scene.slide_start, scene.contact, scene.slide_end)):
                res = robot.ik(scene.pose(point), seed=seed, max_time=0.05)
                margin = np.minimum(res.q - robot.lower, robot.upper - res.q)
                if not res.success or np.any(margin < 0.05):
                    ok = False
                    break
                q = _near(robot, np.asarray(res.q, dtype=float), seed)
                if k == 0:
                    scene.q_pre = q
                seed = q
            if ok:
                return scene
    raise DemoError(f"the tip {robot.end_effector} of {robot.name} cannot reach a table in front of it with the "
                    "tool pointing down (tried contact points at 35-65 % of its reach)")


def check_out_dir(out):
    """The absolute output folder; its parent must exist (`DemoError` otherwise). Not created here."""
    out = os.path.abspath(out)
    parent = os.path.dirname(out)
    if not os.path.isdir(parent):
        raise DemoError(f"the output folder's parent does not exist: {parent}")
    if os.path.exists(out) and not os.path.isdir(out):
        raise DemoError(f"the output path exists and is not a folder: {out}")
    return out


# ------------------------------------------------------------------------------------------- metrics


def rotation_angle(r_ref, r):
    """The angle (rad) of ``R_ref^T R`` for batches of rotations (n, 3, 3)."""
    rel = np.einsum("nji,njk->nik", r_ref, r)
    c = (np.trace(rel, axis1=1, axis2=2) - 1.0) / 2.0
    return np.arccos(np.clip(c, -1.0, 1.0))


def _rms(x):
    return float(np.sqrt(np.mean(np.square(x)))) if len(x) else float("nan")


def phase_metrics(name, law, t, q, qd, tau, ee_pose, force_z, p_ref, r_ref, effort, saturations, wall,
                  position_axes=(0, 1, 2), force_window=None):
    """The table row of one phase: duration (s); RMS and max position error (m, over ``position_axes``) and
    orientation error (rad) against the reference ``p_ref (n, 3)``, ``r_ref (n, 3, 3)``; the contact force
    ``force_z (n,)`` (N, the normal force the tool exerts on the table) mean and standard deviation over
    ``force_window`` (a boolean mask; None: no force target); peak ``|tau| / effort limit``; saturations;
    actuator work ``sum_k int |tau_k qd_k| dt`` (J, no regeneration); simulated time / wall time."""
    dt = np.diff(t, prepend=t[0])
    pos_err = np.linalg.norm((p_ref - ee_pose[:, :3, 3])[:, list(position_axes)], axis=1)
    ori_err = rotation_angle(r_ref, ee_pose[:, :3, :3])
    ratio = np.abs(tau) / np.where(np.isfinite(effort), effort, np.inf)
    peak_joint = int(np.argmax(np.max(ratio, axis=0)))
    row = {
        "phase": name,
        "controller": law,
        "duration_s": round(float(t[-1] - t[0] + (dt[1] if len(dt) > 1 else 0.0)), 9),
        "pos_rms_m": _rms(pos_err),
        "pos_max_m": float(np.max(pos_err)),
        "pos_axes": "".join("xyz"[k] for k in position_axes),
        "ori_rms_rad": _rms(ori_err),
        "ori_max_rad": float(np.max(ori_err)),
        "force_mean_N": None,
        "force_std_N": None,
        "force_error_pct": None,
        "peak_torque_ratio": float(np.max(ratio)),
        "peak_torque_joint": peak_joint,
        "peak_torque_Nm": float(np.max(np.abs(tau[:, peak_joint]))),
        "saturations": int(saturations),
        "work_J": float(np.sum(np.sum(np.abs(tau * qd), axis=1) * dt)),
        "realtime_factor": float((t[-1] - t[0]) / wall) if wall > 0 else float("inf"),
        "wall_s": float(wall),
    }
    if force_window is not None and np.any(force_window):
        f = force_z[force_window]
        row["force_mean_N"] = float(np.mean(f))
        row["force_std_N"] = float(np.std(f))
        row["force_error_pct"] = float(100.0 * abs(np.mean(f) - FORCE_N) / FORCE_N)
    return row


def format_table(rows):
    """The phase table as fixed-width text (one line per phase)."""
    head = (f"{'phase':<18} {'law':<22} {'T [s]':>6} {'pos RMS/max [mm]':>17} {'ori RMS/max [mrad]':>19} "
            f"{'force mean+-std [N]':>20} {'err %':>6} {'peak |tau|/limit':>17} {'sat':>4} {'work [J]':>8} "
            f"{'sim/wall':>8}")
    lines = [head, "-" * len(head)]
    for r in rows:
        force = "-" if r["force_mean_N"] is None else f"{r['force_mean_N']:.3f} +- {r['force_std_N']:.3f}"
        err = "-" if r["force_error_pct"] is None else f"{r['force_error_pct']:.2f}"
        pos = f"{1e3 * r['pos_rms_m']:.2f}/{1e3 * r['pos_max_m']:.2f}"
        if r["pos_axes"] != "xyz":
            pos = f"({r['pos_axes']}) " + pos
        lines.append(
            f"{r['phase']:<18} {r['controller']:<22} {r['duration_s']:>6.2f} {pos:>17} "
            f"{1e3 * r['ori_rms_rad']:>8.2f}/{1e3 * r['ori_max_rad']:<10.2f} {force:>20} {err:>6} "
            f"{100 * r['peak_torque_ratio']:>6.1f} % (j{r['peak_torque_joint'] + 1:<2}) {r['saturations']:>4} "
            f"{r['work_J']:>8.2f} {r['realtime_factor']:>7.1f}x")
    return "\n".join(lines)


# ------------------------------------------------------------------------------------------- outputs


def write_outputs(out, robot, scene, log, rows, timings, quiet=True):
    """Writes the plots, ``log.npz``, ``summary.json`` and ``report.html`` into ``out``; returns the
    wall time spent (s) and the list of files."""
    t0 = time.perf_counter()
    files = []
    np.savez(os.path.join(out, "log.npz"), **{k: v for k, v in log.items() if isinstance(v, np.ndarray)})
    files.append("log.npz")
    pngs = _write_plots(out, robot, scene, log)
    files += pngs
    summary = {"robot": robot.name, "tip": robot.end_effector, "phases": rows, "timings_s": timings,
               "table_z_m": scene.table_z, "force_target_N": FORCE_N}
    with open(os.path.join(out, "summary.json"), "w") as f:
        json.dump(summary, f, indent=2)
    files.append("summary.json")
    _write_html(out, robot, rows, pngs, timings)
    files.append("report.html")
    return time.perf_counter() - t0, files


def _write_plots(out, robot, scene, log):
    import matplotlib

    if matplotlib.get_backend().lower() != "agg":
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from armkit import plot

    # Plot at most ~2000 points per line (the arrays in log.npz keep every sample).
    stride = max(1, len(log["t"]) // 2000)
    t = log["t"][::stride]
    sub = {k: v[::stride] for k, v in log.items() if isinstance(v, np.ndarray) and len(v) == len(log["t"])}
    names = []

    def save(fig, name):
        fig.savefig(os.path.join(out, name), dpi=80)
        plt.close(fig)
        names.append(name)

    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    bounds = log["phase_bounds"] // stride

    def shade(ax):
        for k, (a, b) in enumerate(zip(bounds[:-1], bounds[1:])):
            if k % 2:
                ax.axvspan(t[a], t[min(b, len(t) - 1)], color="0.92", zorder=0)

    # Joint positions against their reference.
    fig, ax = plt.subplots(figsize=(9, 4))
    for k in range(robot.nq):
        ax.plot(t, sub["q"][:, k], color=colors[k % len(colors)], label=robot.joint_names[k])
        ax.plot(t, sub["q_ref"][:, k], "--", color=colors[k % len(colors)], linewidth=0.8)
    shade(ax)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("q [rad]")
    ax.set_title("joint positions (dashed: joint reference, where the phase has one)")
    ax.legend(fontsize=6, ncol=7)
    fig.subplots_adjust(left=0.09, right=0.98, top=0.9, bottom=0.13)
    save(fig, "joints.png")
    # Tracking errors.
    fig, axes = plt.subplots(2, 1, figsize=(9, 5), sharex=True)
    axes[0].semilogy(t, np.maximum(sub["pos_error"], 1e-9))
    axes[0].set_ylabel("position error [m]")
    axes[1].semilogy(t, np.maximum(sub["ori_error"], 1e-9), color="C3")
    axes[1].set_ylabel("orientation error [rad]")
    axes[1].set_xlabel("t [s]")
    for ax in axes:
        shade(ax)
    axes[0].set_title("task-space tracking errors (contact phases: tangential position only)")
    fig.subplots_adjust(left=0.09, right=0.98, top=0.9, bottom=0.13)
    save(fig, "errors.png")
    # Tool path with the table.
    path_log = type("PathLog", (), {"ee_pose": sub["ee_pose"]})()
    fig = plot.plot_path(path_log, planes=[((0, 0, scene.table_z), (0, 0, 1))], reference=sub["p_ref"],
                         title="tool path (dashed: reference) and the table")
    save(fig, "path.png")
    # Contact force.
    fig, ax = plt.subplots(figsize=(9, 3.5))
    ax.plot(t, sub["force_z"], label="normal force on the table")
    ax.axhline(FORCE_N, color="k", linestyle="--", linewidth=0.8, label=f"{FORCE_N:.0f} N target")
    shade(ax)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("force [N]")
    ax.legend(fontsize=8)
    fig.subplots_adjust(left=0.09, right=0.98, top=0.9, bottom=0.13)
    save(fig, "force.png")
    # Torques against the limits.
    fig, ax = plt.subplots(figsize=(9, 4))
    lim = np.asarray(robot.effort_limits, dtype=float)
    for k in range(robot.nq):
        ax.plot(t, sub["tau"][:, k] / (lim[k] if np.isfinite(lim[k]) else 1.0), color=colors[k % len(colors)],
                label=robot.joint_names[k])
    ax.axhline(1.0, color="k", linestyle=":")
    ax.axhline(-1.0, color="k", linestyle=":")
    shade(ax)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("tau / effort limit [-]")
    ax.set_title("joint torques against their limits (dotted: +-1)")
    ax.legend(fontsize=6, ncol=7)
    fig.subplots_adjust(left=0.09, right=0.98, top=0.9, bottom=0.13)
    save(fig, "torques.png")
    # Manipulability along the path.
    fig, ax = plt.subplots(figsize=(9, 3))
    ax.plot(t, sub["manipulability"])
    shade(ax)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("sqrt(det(J J^T)) [-]")
    ax.set_title("manipulability along the path")
    fig.subplots_adjust(left=0.09, right=0.98, top=0.9, bottom=0.13)
    save(fig, "manipulability.png")
    return names


def _write_html(out, robot, rows, pngs, timings):
    import html

    cols = [("phase", "phase"), ("controller", "law"), ("duration_s", "T [s]"), ("pos_rms_m", "pos RMS [mm]"),
            ("pos_max_m", "pos max [mm]"), ("ori_rms_rad", "ori RMS [mrad]"), ("ori_max_rad", "ori max [mrad]"),
            ("force_mean_N", "force mean [N]"), ("force_std_N", "force std [N]"), ("force_error_pct", "error [%]"),
            ("peak_torque_ratio", "peak |tau|/limit [%]"), ("saturations", "saturations"), ("work_J", "work [J]"),
            ("realtime_factor", "sim/wall")]
    scale = {"pos_rms_m": 1e3, "pos_max_m": 1e3, "ori_rms_rad": 1e3, "ori_max_rad": 1e3, "peak_torque_ratio": 100}
    body = ["<tr>" + "".join(f"<th>{html.escape(h)}</th>" for _, h in cols) + "</tr>"]
    for r in rows:
        cells = []
        for key, _ in cols:
            v = r[key]
            if v is None:
                cells.append("-")
            elif isinstance(v, float):
                cells.append(f"{v * scale.get(key, 1):.3g}")
            else:
                cells.append(html.escape(str(v)))
        body.append("<tr>" + "".join(f"<td>{c}</td>" for c in cells) + "</tr>")
    imgs = "\n".join(f'<figure><img src="{p}" alt="{p}"><figcaption>{p}</figcaption></figure>' for p in pngs)
    times = ", ".join(f"{k} {v:.2f} s" for k, v in timings.items())
    page = f"""<!doctype html>
<html><head><meta charset="utf-8"><title>armkit demo: {html.escape(robot.name)}</title>
<style>body{{font-family:sans-serif;margin:2em}} table{{border-collapse:collapse}}
td,th{{border:1px solid #bbb;padding:3px 8px;text-align:right}} img{{max-width:900px}}</style></head>
<body><h1>armkit demo: {html.escape(robot.name)} (tool {html.escape(robot.end_effector)})</h1>
<p>Measured from the simulated run. Wall time: {html.escape(times)}. Raw arrays: <a href="log.npz">log.npz</a>.</p>
<table>{''.join(body)}</table>
{imgs}
</body></html>
"""
    with open(os.path.join(out, "report.html"), "w") as f:
        f.write(page)


# ------------------------------------------------------------------------------------------- the run


PHASES = (
    # name, duration (s)
    ("1 joint space", 2.0),
    ("2 task descent", 1.5),
    ("3a contact", 2.0),
    ("3b slide", 3.0),
    ("3c retract", 1.0),
)


def _gains():
    """Task-space gains: 20 rad/s bandwidth, critically damped (1/s^2, 1/s)."""
    return 400.0, 40.0


JOINT_BUILTIN = ("ComputedTorque",)
TASK_BUILTIN = ("OperationalSpace", "TaskSpacePD", "IKComputedTorque", "Impedance", "HybridForceMotion")


def have_builtin_laws():
    """``(joint, task)``: whether this build has the `armkit.control` classes and `armkit.trajectory`
    constructors of the joint-space phase (``ComputedTorque``, ``quintic``) and of the task-space and contact
    phases (``OperationalSpace``, ..., ``HybridForceMotion``, ``line``)."""
    from armkit import control, trajectory

    joint = all(hasattr(control, n) for n in JOINT_BUILTIN) and hasattr(trajectory, "quintic")
    task = all(hasattr(control, n) for n in TASK_BUILTIN) and hasattr(trajectory, "line")
    return joint, task


def build_laws(robot, scene, controller, builtin=None):
    """The five phases' ``(name, duration, law, reference, position_axes, force_window)``: ``law`` a controller
    for `armkit.Simulation.run`, ``reference(t_local) -> (pose_d (4, 4), q_d (nq,) or None)`` for the metrics.
    ``builtin``: ``(joint, task)`` booleans, use the `armkit.control` classes (run in Rust, no Python per step)
    for the joint-space phase / the other phases; default: where this build has them (`have_builtin_laws`),
    the Python laws of `armkit.demo_laws` elsewhere."""
    from armkit import demo_laws as L

    joint_builtin, task_builtin = have_builtin_laws() if builtin is None else builtin

    kp, kd = _gains()
    posture = scene.q_pre
    # 1. joint space: synchronised quintic from q0 to q_pre, computed torque (omega_n = 10 rad/s).
    jq = L.JointQuintic(scene.q0, scene.q_pre, PHASES[0][1])
    ct = L.ComputedTorqueLaw(robot, 100.0, 20.0, jq)
    # 2. task space: straight descent from the pre-contact pose to the approach pose.
    down = L.PoseLine(scene.pose(scene.pre), scene.pose(scene.approach), PHASES[1][1])
    task = L.TaskLaw(robot, controller, kp, kd, down, posture)
    # 3a. impedance: the reference goes below the table so that the spring holds FORCE_N at rest:
    #     k_s delta_s = K_z (z_s - z_ref) with delta_s = F / k_s the table's compression.
    k_lin, k_rot = 1000.0, 50.0
    stiffness = np.diag([k_lin] * 3 + [k_rot] * 3)
    lam = robot.task_space_inertia(scene.q_pre)
    damping = 2.0 * np.sqrt(np.diag(lam) * np.diag(stiffness)) * 1.0
    z_surface = scene.table_z - FORCE_N / TABLE_STIFFNESS
    z_ref = z_surface - FORCE_N / k_lin
    press = L.PoseLine(scene.pose(scene.approach), scene.pose(np.r_[scene.slide_start[:2], z_ref]), 1.0)
    imp = L.ImpedanceLaw(robot, stiffness, np.diag(damping), press, posture)
    # 3b. hybrid force/motion: FORCE_N along the normal, the slide along the table (quintic, 2.5 s).
    slide = L.PoseLine(scene.pose(np.r_[scene.slide_start[:2], z_surface]),
                       scene.pose(np.r_[scene.slide_end[:2], z_surface]), PHASES[3][1] - 0.5)
    hyb = L.HybridLaw(robot, kp, kd, slide, FORCE_N, posture)
    # 3c. retract: 10 cm up from the end of the slide.
    up = L.PoseLine(scene.pose(np.r_[scene.slide_end[:2], z_surface]),
                    scene.pose(scene.slide_end + np.array([0.0, 0.0, 0.10])), PHASES[4][1])
    retract = L.TaskLaw(robot, controller, kp, kd, up, posture)

    def joint_ref(t):
        q_d = jq(t)[0]
        return robot.fk(q_d), q_d

    def pose_ref(line):
        return lambda t: (line(t)[0], None)

    if joint_builtin:
        from armkit import control, trajectory

        ct = control.ComputedTorque(robot, kp=100.0, kd=20.0,
                                    reference=trajectory.quintic(jq.q0, jq.q1, jq.duration))
    if task_builtin:
        task, imp, hyb, retract = _builtin(robot, scene, controller, (down, press, slide, up), (kp, kd), stiffness,
                                           np.diag(damping), posture)
    return [
        (PHASES[0][0], PHASES[0][1], ct, joint_ref, (0, 1, 2), None),
        (PHASES[1][0], PHASES[1][1], task, pose_ref(down), (0, 1, 2), None),
        (PHASES[2][0], PHASES[2][1], imp, pose_ref(press), (0, 1), (1.5, PHASES[2][1])),
        (PHASES[3][0], PHASES[3][1], hyb, pose_ref(slide), (0, 1), (0.3, PHASES[3][1])),
        (PHASES[4][0], PHASES[4][1], retract, pose_ref(up), (0, 1, 2), None),
    ]


def _builtin(robot, scene, controller, refs, gains, stiffness, damping, posture):
    """The task-space and contact laws from `armkit.control` over `armkit.trajectory` references (same gains)."""
    from armkit import control, trajectory

    down, press, slide, up = refs
    kp, kd = gains

    def line(ref):
        return trajectory.line(ref.pose0, ref.pose1, ref.duration, profile="quintic")

    posture_kw = dict(posture=posture, posture_gain=25.0) if robot.nq > 6 else {}

    def task(ref):
        if controller == "jt-pd":  # gains in N/m, N m/rad: the task inertia at the start times kp, kd
            lam = np.diag(robot.task_space_inertia(scene.q_pre))
            return control.TaskSpacePD(robot, kp=kp * lam, kd=kd * lam, reference=line(ref), **posture_kw)
        cls = control.OperationalSpace if controller == "osc" else control.IKComputedTorque
        return cls(robot, kp=kp, kd=kd, reference=line(ref), **posture_kw)

    imp = control.Impedance(robot, stiffness=stiffness, damping=damping, reference=line(press), **posture_kw)
    # The tool applies FORCE_N along the task z axis, pointing down into the table.
    hyb = control.HybridForceMotion(robot, force=FORCE_N, reference=line(slide), task_frame=np.diag([1.0, -1.0, -1.0]),
                                    kp=kp, kd=kd, **posture_kw)
    return task(down), imp, hyb, task(up)


def make_simulation(robot, scene):
    """The simulator: 1 kHz, the table as a compliant plane under the tool, an F/T sensor at the tool."""
    from armkit import sim as S

    table = S.Plane(point=(0.0, 0.0, scene.table_z), normal=(0.0, 0.0, 1.0), stiffness=TABLE_STIFFNESS,
                    damping=TABLE_DAMPING, friction=TABLE_FRICTION)
    return armkit.Simulation(robot, dt=1e-3, contacts=[table], contact_frames=[robot.end_effector],
                             sensor=S.ForceTorqueSensor(robot.end_effector))


LOG_KEYS = ("t", "q", "qd", "tau", "tau_cmd", "ee_pose", "contact_wrench", "ft", "energy")


def run_demo(robot, scene, controller="osc", progress=True, builtin=None):
    """Simulates the five phases (each from where the last ended; every phase's references start at its own
    t = 0); returns ``(log, rows, sim_wall_s)`` with ``log`` a dict of arrays over the whole run (time
    continuous) and ``rows`` the table (`phase_metrics` per phase). ``builtin``: as in `build_laws`."""
    if not hasattr(armkit, "Simulation"):
        raise NotImplementedError("the demo needs armkit.Simulation, which this build does not have")
    sim = make_simulation(robot, scene)
    phases = build_laws(robot, scene, controller, builtin)
    total = sum(p[1] for p in phases)
    bar = None
    if progress:
        try:
            from tqdm import tqdm

            bar = tqdm(total=total, unit="sim s", file=sys.stderr, desc="simulating",
                       bar_format="{desc}: {percentage:3.0f}%|{bar}| {n:.2f}/{total:.2f} s [{elapsed}]")
        except ImportError:
            bar = None
    parts, rows, wall_total = [], [], 0.0
    offset = 0.0
    first = True
    for name, duration, law, ref, axes, window in phases:
        t_wall = time.perf_counter()
        # One run per phase (a run resets its controller); each phase's references start at its t = 0.
        if first:
            chunks = [sim.run(duration, controller=law, q0=scene.q0, qd0=np.zeros(robot.nq))]
            first = False
        else:
            sim.t = 0.0
            chunks = [sim.run(duration, controller=law)]
        if bar is not None:
            bar.update(duration)
        wall = time.perf_counter() - t_wall
        wall_total += wall
        part = {k: np.concatenate([np.asarray(getattr(c, k)) for c in chunks]) for k in LOG_KEYS}
        sat = sum(int(np.sum(getattr(c, "saturation_count", 0))) for c in chunks)
        t_local = part["t"]
        pose_d = np.empty((len(t_local), 4, 4))
        q_ref = np.full((len(t_local), robot.nq), np.nan)
        for k, tk in enumerate(t_local):
            pose_d[k], qk = ref(tk)
            if qk is not None:
                q_ref[k] = qk
        force_z = part["contact_wrench"][:, 2]
        mask = None if window is None else (t_local >= window[0]) & (t_local <= window[1])
        label = getattr(law, "name", type(law).__name__)
        rows.append(phase_metrics(name, label, t_local, part["q"], part["qd"], part["tau"], part["ee_pose"],
                                  force_z, pose_d[:, :3, 3], pose_d[:, :3, :3], robot.effort_limits, sat, wall,
                                  position_axes=axes, force_window=mask))
        part["t"] = t_local + offset
        part["p_ref"] = pose_d[:, :3, 3]
        part["q_ref"] = q_ref
        err = pose_d[:, :3, 3] - part["ee_pose"][:, :3, 3]
        part["pos_error"] = np.linalg.norm(err[:, list(axes)], axis=1)
        part["ori_error"] = rotation_angle(pose_d[:, :3, :3], part["ee_pose"][:, :3, :3])
        part["force_z"] = force_z
        parts.append(part)
        offset += duration
    if bar is not None:
        bar.close()
    log = {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
    sizes = np.cumsum([0] + [len(p["t"]) for p in parts])
    log["phase_bounds"] = sizes
    log["manipulability"] = np.array([robot.manipulability(q) for q in log["q"][::10]]).repeat(10)[: len(log["t"])]
    return log, rows, wall_total


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (``armkit demo: error: ...``, exit code 2)."""

    def error(self, message):
        print(f"{self.prog}: error: {message}", file=sys.stderr)
        raise SystemExit(2)


def main(argv=None, prog="armkit demo"):
    """The ``armkit demo`` command (see the module docstring); returns the exit code."""
    parser = _Parser(prog=prog, description=__doc__.split("\n\n")[0])
    parser.add_argument("--robot", default="panda", help="embedded robot name or URDF path (default panda)")
    parser.add_argument("--tip", default=None, help="the tool frame (for a URDF: the chain's tip link)")
    parser.add_argument("--out", default="armkit-demo", help="output folder (default armkit-demo/)")
    parser.add_argument("--controller", default="osc", help="task-space law: osc, jt-pd or ik-ct")
    parser.add_argument("--laws", default="auto", choices=("auto", "builtin", "python"),
                        help="armkit.control's laws (builtin), the numpy laws of armkit.demo_laws (python), or "
                             "builtin where this build has them (auto, the default)")
    parser.add_argument("--quiet", action="store_true", help="no progress bar, no table")
    parser.add_argument("--json", action="store_true", help="print the table as JSON")
    parser.add_argument("--view", action="store_true", help="play the run in the browser viewer afterwards")
    parser.add_argument("--port", type=int, default=8080, help="the viewer's port (with --view)")
    try:
        args = parser.parse_args(argv)
    except SystemExit as e:
        return int(e.code or 0)
    try:
        wall0 = time.perf_counter()
        if args.controller not in CONTROLLERS:
            raise DemoError(f"unknown controller '{args.controller}' (choose from {', '.join(CONTROLLERS)})")
        out = check_out_dir(args.out)
        robot = load_robot(args.robot, args.tip)
        scene = plan_scene(robot)
        have = have_builtin_laws()
        if args.laws == "builtin" and not all(have):
            raise DemoError("this build lacks the armkit.control classes or armkit.trajectory.line (use --laws auto)")
        laws = {"auto": have, "builtin": (True, True), "python": (False, False)}[args.laws]
        log, rows, sim_wall = run_demo(robot, scene, args.controller, progress=not args.quiet, builtin=laws)
        os.makedirs(out, exist_ok=True)
        plot_wall, files = write_outputs(out, robot, scene, log, rows, {})
        total = time.perf_counter() - wall0
        timings = {"total": total, "simulation": sim_wall, "plots_and_files": plot_wall,
                   "setup": total - sim_wall - plot_wall}
        with open(os.path.join(out, "summary.json")) as f:
            summary = json.load(f)
        summary["timings_s"] = timings
        with open(os.path.join(out, "summary.json"), "w") as f:
            json.dump(summary, f, indent=2)
        _write_html(out, robot, rows, [p for p in files if p.endswith(".png")], timings)
    except DemoError as e:
        print(f"armkit demo: error: {e}", file=sys.stderr)
        return 2
    except NotImplementedError as e:
        print(f"armkit demo: error: {e}", file=sys.stderr)
        return 1
    if args.json:
        print(json.dumps({"robot": robot.name, "phases": rows, "timings_s": timings}, indent=2))
    elif not args.quiet:
        print(format_table(rows))
        print(f"wall time {timings['total']:.2f} s: simulation {sim_wall:.2f} s, plots and files {plot_wall:.2f} s, "
              f"setup {timings['setup']:.2f} s")
        print(f"wrote {out}/: " + ", ".join(files))
    if args.view:
        from armkit import viewer

        viewer.play(robot, type("Log", (), {"t": log["t"], "q": log["q"], "ee_pose": log["ee_pose"]})(),
                    planes=[((0, 0, scene.table_z), (0, 0, 1))], port=args.port)
    return 0


if __name__ == "__main__":
    sys.exit(main())
