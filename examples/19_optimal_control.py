"""Optimal control (issue 18): PD + gravity vs LQR vs MPC on the same reach. The joint-space chapter's
state-space form ``x_dot = f(x) + g(x) u`` linearised exactly about an equilibrium gives the LQR; the same
dynamics discretised over a horizon give the DDP problem that MPC re-solves in the loop, with the torque
limits as constraints rather than as a saturation after the fact.

The Panda (embedded model, effort limits 87/12 N m) reaches a tool pose 0.47 m away and rotated by
(0.6, -0.4, 0.8) rad RPY. PD + gravity and the LQR track the joint goal found by IK (their torques are
saturated by the simulator); the MPC re-solves a 1 s DDP plan (100 knots, 1 iteration per update, 100 Hz)
on the tool-pose costs and applies its Riccati feedback at 1 kHz in between.

    python examples/19_optimal_control.py [OUT_DIR]
"""

import os
import sys
import tempfile

import numpy as np

import armkit
from armkit import control
from armkit.optimize import ControlCost, FrameOrientationCost, FramePositionCost, JointLimitCost, StateCost
from armkit.spatial import rpy_to_matrix

FAST = os.environ.get("ARMKIT_FAST") == "1"
OUT = sys.argv[1] if len(sys.argv) > 1 else os.environ.get("ARMKIT_EXAMPLES_OUT") or tempfile.mkdtemp(prefix="armkit-ex-")
os.makedirs(OUT, exist_ok=True)  # a folder given on the command line may not exist yet

robot = armkit.models.load("panda")
nq = robot.nq
limits = np.asarray(robot.effort_limits)
q0 = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
start = robot.fk(q0)
goal = np.eye(4)
goal[:3, :3] = rpy_to_matrix([0.6, -0.4, 0.8]) @ start[:3, :3]
goal[:3, 3] = start[:3, 3] + [0.25, 0.3, -0.25]
q_goal = robot.ik(goal, seed=q0).q
duration = 1.5 if FAST else 2.0  # the MPC swings out to ~0.1 m at 0.8 s before settling (see the plot)

costs = [
    FramePositionCost(None, goal[:3, 3], weight=1e3, terminal_weight=1e4),
    FrameOrientationCost(None, goal[:3, :3], weight=1e2, terminal_weight=1e3),
    StateCost(q0, weights=np.r_[np.zeros(nq), np.full(nq, 0.1)], weight=1.0, terminal_weight=10.0),
    ControlCost(reference=robot.gravity_torques(q0), weight=1e-3),
    JointLimitCost(weight=1e3, terminal_weight=1e3),
]
mpc = control.MPC(robot, costs=costs, horizon=100, dt=0.01, iterations=1, rate=100.0)
laws = {
    "PD + gravity": control.PDGravity(robot, kp=400.0, kd=40.0, reference=q_goal),
    "LQR": control.LQR(robot, reference=q_goal, Q=np.r_[np.full(nq, 1e4), np.full(nq, 1e2)], R=1.0),
    "MPC": mpc,
}

print("claim: the MPC reaches the pose with its torques inside the limits by planning with them; PD + gravity")
print("  and the LQR, designed without the limits, saturate on the same reach")
rows, logs = [], {}
for name, law in laws.items():
    sim = armkit.Simulation(robot, dt=1e-3, damping=0.0, friction=0.0, limits=False, saturate=True)
    log = sim.run(duration, controller=law, q0=q0)
    logs[name] = log
    err = np.linalg.norm(log.ee_pose[:, :3, 3] - goal[:3, 3], axis=1)
    inside = err < 1e-2
    t_reach = log.t[np.argmax(inside)] if inside.any() else float("nan")
    rows.append((name, t_reach, 1e3 * err[-1], np.abs(log.tau_cmd / limits).max(), int(log.saturation_count.sum())))
print(f"  {'law':14} {'reach 1 cm (s)':>15} {'final err (mm)':>15} {'max |tau_cmd|/limit':>20} {'saturated steps':>16}")
for name, t_reach, e_end, peak, sat in rows:
    print(f"  {name:14} {t_reach:15.3f} {e_end:15.2f} {peak:20.2f} {sat:16d}")
stats = mpc.solve_stats
print(f"  MPC: {stats['solves']} updates, mean {1e3 * stats['mean']:.2f} ms per update against a 10 ms budget "
      f"(max {1e3 * stats['max']:.1f} ms: the first, 50-iteration solve)")
mpc_row = rows[2]
assert mpc_row[3] <= 1.0 + 1e-9 and mpc_row[4] == 0, "the MPC stays within the limits"
assert mpc_row[2] < 10.0, "the MPC brings the tool within 1 cm"
assert max(rows[0][3], rows[1][3]) > 1.0, "PD + gravity or the LQR asks for more than the limits"

try:
    import matplotlib.pyplot as plt
except ImportError:
    sys.exit(0)
fig, axes = plt.subplots(1, 2, figsize=(11, 4))
for name, log in logs.items():
    axes[0].semilogy(log.t, np.linalg.norm(log.ee_pose[:, :3, 3] - goal[:3, 3], axis=1), label=name)
    axes[1].plot(log.t, np.abs(log.tau_cmd / limits).max(axis=1), label=name)
axes[0].set(xlabel="t (s)", ylabel="tool position error (m)", title="reach")
axes[1].axhline(1.0, color="k", lw=0.8, ls="--")
axes[1].set(xlabel="t (s)", ylabel="max_j |tau_cmd,j| / limit_j", title="torque demand")
for ax in axes:
    ax.legend()
fig.tight_layout()
path = os.path.join(OUT, "19_optimal_control.png")
fig.savefig(path, dpi=110)
print(f"plot: {path}")
