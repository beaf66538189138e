"""Course section "Statics": by virtual work, tau^T dq = F^T dx = F^T J dq for every dq, so the joint
torques balancing an end-effector wrench are tau = J^T F; at a singularity the forces along the lost
directions, N(J^T), need no torque at all (the structure carries them). Wrenches change frame by
[f_b; n_b] = [R 0; S(p) R R] [f_a; n_a].

On the Panda: virtual work along random displacements, tau = J^T F against the inverse dynamics with an
external wrench (gravity off), a wrench moved between frames; on the UR5 stretched out, a force the
structure carries.

    python examples/06_statics.py [OUT_DIR]
"""

import os
import sys
import tempfile

import numpy as np

import armkit

FAST = os.environ.get("ARMKIT_FAST") == "1"
OUT = sys.argv[1] if len(sys.argv) > 1 else os.environ.get("ARMKIT_EXAMPLES_OUT") or tempfile.mkdtemp(prefix="armkit-ex-")
os.makedirs(OUT, exist_ok=True)  # a folder given on the command line may not exist yet

robot = armkit.models.load("panda")
rng = np.random.default_rng(6)
q = robot.random_configurations(1, seed=6)[0]
force = np.array([5.0, -3.0, 10.0, 0.2, 0.0, -0.4])  # N, N m at the tool, world axes
tau = robot.joint_torques_from_wrench(q, force)
work = []
for _ in range(20):
    dq = 1e-6 * rng.standard_normal(robot.nq)
    t1, t0 = robot.fk(q + dq), robot.fk(q - dq)
    dx = (t1[:3, 3] - t0[:3, 3]) / 2
    s = (t1[:3, :3] - t0[:3, :3]) / 2 @ robot.fk(q)[:3, :3].T
    dth = 0.5 * np.array([s[2, 1] - s[1, 2], s[0, 2] - s[2, 0], s[1, 0] - s[0, 1]])
    work.append(abs(tau @ dq - force @ np.concatenate([dx, dth])) / abs(tau @ dq))
print("claim: virtual work tau^T dq = F^T dx gives tau = J^T F")
print(f"  Panda: relative mismatch of the two virtual works over 20 displacements: {max(work):.1e}")
assert max(work) < 1e-6

robot.gravity = [0.0, 0.0, 0.0]
tau_id = robot.inverse_dynamics(q, np.zeros(7), np.zeros(7), f_ext={robot.end_effector: -force})
print("  inverse dynamics at rest with the environment pushing -F on the tool (gravity off): "
      f"|tau_ID - J^T F| = {np.abs(tau_id - tau).max():.1e} N m")
assert np.abs(tau_id - tau).max() < 1e-10

# Moving a wrench to another point: the same physical load, expressed about the flange origin.
poses = robot.fk_all(q)
p_tool, p_flange = poses[robot.frame_index("panda_hand_tcp")][:3, 3], poses[robot.frame_index("panda_link8")][:3, 3]
f, n = force[:3], force[3:]
n_flange = n + np.cross(p_tool - p_flange, f)  # n_b = n_a + (p_a - p_b) x f: the S(p) R block
tau_flange = robot.joint_torques_from_wrench(q, np.concatenate([f, n_flange]), frame="panda_link8")
print("claim: a wrench moves between frames with [R 0; S(p) R R]; the joint torques do not change")
print(f"  |tau(F at tool) - tau(F moved to the flange)| = {np.abs(tau_flange - tau).max():.1e} N m")
assert np.abs(tau_flange - tau).max() < 1e-10

ur5 = armkit.models.load("ur5")
q_s = np.array([0.0, -np.pi / 2, 0.0, -np.pi / 2, 0.5, 0.0])  # elbow straight: an elbow singularity
dirs, _ = ur5.singular_directions(q_s, tol=1e-9)
u = dirs[:, 0]
tau_u = ur5.joint_torques_from_wrench(q_s, 100.0 * u)
print("claim: at a singularity a force along N(J^T) needs no joint torque")
print(f"  UR5 with the elbow straight: a 100 N wrench along the lost direction needs |tau| = "
      f"{np.abs(tau_u).max():.1e} N m; a random 100 N wrench needs "
      f"{np.abs(ur5.joint_torques_from_wrench(q_s, 100.0 * rng.standard_normal(6) / np.sqrt(6))).max():.1f} N m")
assert np.abs(tau_u).max() < 1e-6
f_axes, f_len = ur5.force_ellipsoid(q_s)
print(f"  its force ellipsoid {{F : |J^T F| <= 1}} is unbounded along that direction: semi-axes "
      f"{np.array2string(f_len, precision=3)}")
assert np.isinf(f_len).any()

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 3.5))
    idx = np.arange(robot.nq)
    ax.bar(idx - 0.2, tau, 0.4, label="J^T F")
    ax.bar(idx + 0.2, tau_id, 0.4, label="inverse dynamics with f_ext")
    ax.set_xticks(idx, robot.joint_names, rotation=30, fontsize=7)
    ax.set_ylabel("tau [N m]")
    ax.set_title("Panda: torques balancing F = (5, -3, 10) N, (0.2, 0, -0.4) N m")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(OUT, "06_statics.png"), dpi=100)
    plt.close(fig)
    print(f"  plot: {os.path.join(OUT, '06_statics.png')}")
except ImportError:
    pass
