"""Course section "Direct differential kinematics": the geometric Jacobian maps joint velocities to the
end-effector twist [v; w] = J(q) qd, column by column: a revolute joint i gives [z_i x (p_e - p_i); z_i],
a prismatic joint [z_i; 0] (z_i the joint axis, p_i a point on it, world frame).

Built here from the joint frames of `robot.fk_all` only, on the Panda (revolute) and a SCARA from a DH
table (with a prismatic joint), against `robot.jacobian(q, reference="world")` and finite differences.

    python examples/02_jacobian.py [OUT_DIR]
"""

import os
import sys
import tempfile

import numpy as np

import armkit

FAST = os.environ.get("ARMKIT_FAST") == "1"
OUT = sys.argv[1] if len(sys.argv) > 1 else os.environ.get("ARMKIT_EXAMPLES_OUT") or tempfile.mkdtemp(prefix="armkit-ex-")
os.makedirs(OUT, exist_ok=True)  # a folder given on the command line may not exist yet


def column_jacobian(robot, q, joint_frames, kinds):
    """J from the textbook columns, the joint axes being the z axes of `joint_frames`."""
    poses = robot.fk_all(q)
    p_e = robot.fk(q)[:3, 3]
    cols = []
    for name, kind in zip(joint_frames, kinds):
        t = poses[robot.frame_index(name)]
        z, p = t[:3, 2], t[:3, 3]
        cols.append(np.concatenate([np.cross(z, p_e - p), z]) if kind == "R" else np.concatenate([z, np.zeros(3)]))
    return np.stack(cols, axis=1)


def fd_twist(robot, q, qd, h=1e-6):
    """[v; w] of the tool from central differences of fk along qd."""
    tp, tm = robot.fk(q + h * qd), robot.fk(q - h * qd)
    v = (tp[:3, 3] - tm[:3, 3]) / (2 * h)
    rdot = (tp[:3, :3] - tm[:3, :3]) / (2 * h)
    s = rdot @ robot.fk(q)[:3, :3].T
    return np.concatenate([v, 0.5 * np.array([s[2, 1] - s[1, 2], s[0, 2] - s[2, 0], s[1, 0] - s[0, 1]])])


panda = armkit.models.load("panda")
scara = armkit.Robot.from_dh([
    dict(a=0.35, alpha=0.0, d=0.4, theta=0.0),
    dict(a=0.3, alpha=np.pi, d=0.0, theta=0.0),
    dict(a=0.0, alpha=0.0, d=0.1, theta=0.0, type="prismatic", lower=0.0, upper=0.3),
    dict(a=0.0, alpha=0.0, d=0.05, theta=0.0),
], name="scara")
n = 20 if FAST else 500
cases = [
    # Panda: joint i turns about the z axis of panda_link{i} (Craig's DH frames).
    (panda, [f"panda_link{i}" for i in range(1, 8)], "RRRRRRR"),
    # Standard DH: joint i moves along / about the z axis of frame i-1.
    (scara, scara.frame_names[:4], "RRPR"),
]
rng = np.random.default_rng(2)
results = {}
for robot, frames, kinds in cases:
    qs = robot.random_configurations(n, seed=3)
    e_cols = max(np.abs(column_jacobian(robot, q, frames, kinds) - robot.jacobian(q)).max() for q in qs)
    e_fd = 0.0
    for q in qs[:50]:
        qd = rng.standard_normal(robot.nq)
        e_fd = max(e_fd, np.abs(robot.jacobian(q) @ qd - fd_twist(robot, q, qd)).max())
    results[robot.name] = (e_cols, e_fd)
    print(f"claim ({robot.name}, joints {kinds}): J columns are [z_i x (p_e - p_i); z_i] (R) and [z_i; 0] (P)")
    print(f"  max |J_columns - robot.jacobian| over {len(qs)} configurations: {e_cols:.2e}")
    print(f"  max |J qd - finite-difference twist|: {e_fd:.2e} (m/s, rad/s)")
    assert e_cols < 1e-12 and e_fd < 1e-6

# Jdot qd: the time derivative of J along qd, against central differences of robot.jacobian.
q, qd = panda.random_configurations(1, seed=5)[0], rng.standard_normal(7)
h = 1e-6
jdot_fd = (panda.jacobian(q + h * qd) - panda.jacobian(q - h * qd)) / (2 * h)
e_jdot = np.abs(panda.jacobian_dot(q, qd) - jdot_fd).max()
print("claim: the derivative of the Jacobian along the motion, Jdot = dJ/dq qd (for a = J qdd + Jdot qd)")
print(f"  |robot.jacobian_dot - finite differences of J| = {e_jdot:.1e}")
assert e_jdot < 1e-6

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    # The tool speed along a joint-space line: J qd against finite differences.
    q0, q1 = panda.random_configurations(2, seed=9)
    s = np.linspace(0, 1, 60)
    qd = q1 - q0
    v_j = np.array([np.linalg.norm((panda.jacobian(q0 + si * qd) @ qd)[:3]) for si in s])
    v_fd = np.array([np.linalg.norm(fd_twist(panda, q0 + si * qd, qd)[:3]) for si in s])
    fig, ax = plt.subplots(figsize=(7, 3.5))
    ax.plot(s, v_j, label="|J_p(q) qd|")
    ax.plot(s, v_fd, "--", label="finite differences of fk")
    ax.set_xlabel("path parameter s [-] (q = q0 + s (q1 - q0), qd = q1 - q0 per unit s)")
    ax.set_ylabel("tool speed [m per unit s]")
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(OUT, "02_jacobian.png"), dpi=100)
    plt.close(fig)
    print(f"  plot: {os.path.join(OUT, '02_jacobian.png')}")
except ImportError:
    pass
