"""Course section "Task-space control". Operational-space control (Cartesian computed torque)
u = J^T [Lambda (xdd_d + Kd e_dot + Kp e) + mu] makes the tool error obey the linear, decoupled
e'' + Kd e' + Kp e = 0 (so a step is followed along a straight line), while the Jacobian-transpose PD
u = J^T (Kp e + Kd e_dot) + g does not compensate the configuration-dependent inertia Lambda(q) (it converges,
not along a line); IK at the acceleration level plus joint computed torque is equivalent. A redundant arm
keeps an internal motion, stabilised by a posture task projected into the null space: the dynamically
consistent projector I - J^T Jbar^T does not disturb the task, the kinematic one I - J^T J^+T does.

On the simulated Panda with `armkit.control.OperationalSpace`, `TaskSpacePD`, `IKComputedTorque` and a
straight-line reference (`armkit.trajectory.line`).

    python examples/12_task_space_control.py [OUT_DIR]
"""

import os
import sys
import tempfile

import numpy as np

import armkit
from armkit import control

FAST = os.environ.get("ARMKIT_FAST") == "1"
OUT = sys.argv[1] if len(sys.argv) > 1 else os.environ.get("ARMKIT_EXAMPLES_OUT") or tempfile.mkdtemp(prefix="armkit-ex-")
os.makedirs(OUT, exist_ok=True)  # a folder given on the command line may not exist yet

robot = armkit.models.load("panda")
q0 = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8])
start = robot.fk(q0)
goal = start.copy()
goal[:3, 3] += [0.15, 0.15, -0.1]  # a 24 cm step
sim = armkit.Simulation(robot, dt=1e-3)
w = 10.0
lam0 = np.diag(robot.task_space_inertia(q0))
duration = 1.5 if FAST else 2.5
laws = {
    "OperationalSpace": control.OperationalSpace(robot, kp=w * w, kd=2 * w, reference=goal, posture=q0),
    "IKComputedTorque": control.IKComputedTorque(robot, kp=w * w, kd=2 * w, reference=goal, posture=q0),
    "TaskSpacePD": control.TaskSpacePD(robot, kp=w * w * lam0, kd=2 * w * lam0, reference=goal, posture=q0),
}
logs = {n: sim.run(duration, controller=c, q0=q0, qd0=np.zeros(7)) for n, c in laws.items()}


def line_deviation(log):
    """Largest distance of the tool path from the straight segment start -> goal (m)."""
    p = log.ee_pose[:, :3, 3]
    a, b = start[:3, 3], goal[:3, 3]
    u = (b - a) / np.linalg.norm(b - a)
    rel = p - a
    return np.max(np.linalg.norm(rel - np.outer(rel @ u, u), axis=1))


dev = {n: line_deviation(lg) for n, lg in logs.items()}
final = {n: np.linalg.norm(lg.ee_pose[-1, :3, 3] - goal[:3, 3]) for n, lg in logs.items()}
# The designed error dynamics: e(t) = e0 (1 + w t) exp(-w t) along the step.
t = logs["OperationalSpace"].t
e0 = goal[:3, 3] - start[:3, 3]
pred = np.outer((1 + w * t) * np.exp(-w * t), e0)
e_osc = goal[:3, 3] - logs["OperationalSpace"].ee_pose[:, :3, 3]
print("claim: operational-space control makes the tool error follow e'' + Kd e' + Kp e = 0: a straight line")
print(f"  24 cm step, w = {w:.0f} rad/s: max |e(t) - e0 (1 + w t) exp(-w t)| = {np.abs(e_osc - pred).max() * 1e3:.2f} mm; "
      f"deviation from the straight line: OSC {dev['OperationalSpace'] * 1e3:.2f} mm, IK + CT "
      f"{dev['IKComputedTorque'] * 1e3:.2f} mm")
print("claim: the Jacobian-transpose PD converges but not along the line (Lambda(q) uncompensated)")
print(f"  J^T PD: deviation {dev['TaskSpacePD'] * 1e3:.1f} mm; final errors [mm]: "
      + ", ".join(f"{n} {e * 1e3:.3f}" for n, e in final.items()))
assert dev["OperationalSpace"] < 1e-3 and dev["IKComputedTorque"] < 1e-3
assert dev["TaskSpacePD"] > 3 * dev["OperationalSpace"]

# Tracking a moving reference: a straight line with a quintic time law (armkit.trajectory.line).
from armkit import trajectory  # noqa: E402

line = trajectory.line(start, goal, 1.0, profile="quintic")
osc = control.OperationalSpace(robot, kp=w * w, kd=2 * w, reference=line, posture=q0)
log_l = sim.run(1.2, controller=osc, q0=q0, qd0=np.zeros(7))
ref_p = np.array([line(t)[0][:3, 3] for t in log_l.t])
e_line = np.linalg.norm(ref_p - log_l.ee_pose[:, :3, 3], axis=1).max()
print("claim: with the reference's acceleration fed forward, OSC tracks a moving line (e stays ~0)")
print(f"  24 cm line in 1 s (peak speed {1.875 * np.linalg.norm(goal[:3, 3] - start[:3, 3]):.2f} m/s): max tracking "
      f"error {e_line * 1e3:.3f} mm")
assert e_line < 1e-3

# Null-space posture: dynamically consistent vs kinematic projection, the tool held still.
posture = q0 + np.array([0.6, 0.0, -0.6, 0.0, 0.0, 0.0, 0.0])
hold = {}
for proj in ("dynamic", "kinematic"):
    c = control.OperationalSpace(robot, kp=w * w, kd=2 * w, reference=start, posture=posture, posture_gain=40.0,
                                 projector=proj)
    lg = sim.run(1.0, controller=c, q0=q0, qd0=np.zeros(7))
    hold[proj] = (np.abs(lg.ee_pose[:, :3, 3] - start[:3, 3]).max(), np.linalg.norm(lg.q[-1] - lg.q[0]))
print("claim: a null-space posture task moves the redundant arm without disturbing the tool (dynamic projector)")
print(f"  posture moved {hold['dynamic'][1]:.2f} rad: tool moved {hold['dynamic'][0] * 1e3:.3f} mm with I - J^T Jbar^T, "
      f"{hold['kinematic'][0] * 1e3:.2f} mm with the kinematic I - J^T J^+T")
assert hold["dynamic"][0] < 0.2 * hold["kinematic"][0] and hold["dynamic"][1] > 0.1

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(6, 5))
    ax = fig.add_subplot(111, projection="3d")
    for n, lg in logs.items():
        p = lg.ee_pose[:, :3, 3]
        ax.plot(p[:, 0], p[:, 1], p[:, 2], label=n)
    seg = np.stack([start[:3, 3], goal[:3, 3]])
    ax.plot(seg[:, 0], seg[:, 1], seg[:, 2], "k--", label="straight line")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.legend(fontsize=7)
    fig.savefig(os.path.join(OUT, "12_task_space_control.png"), dpi=100)
    plt.close(fig)
    print(f"  plot: {os.path.join(OUT, '12_task_space_control.png')}")
except ImportError:
    pass
