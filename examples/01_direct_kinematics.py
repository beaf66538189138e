"""Course section "Direct kinematics": the end-effector pose is the product of the homogeneous transforms
of the chain, T_0e = A_01(q1) A_12(q2) ... A_(n-1)n(qn) A_ne, and a transform both describes a pose and
maps vectors between frames.

Demonstrated on the embedded Panda: its modified (Craig) Denavit-Hartenberg table from Franka's
documentation (the source of models/panda.urdf), multiplied out here in numpy, against `robot.fk`.

    python examples/01_direct_kinematics.py [OUT_DIR]      (ARMKIT_FAST=1: fewer samples)
"""

import os
import sys
import tempfile

import numpy as np

import armkit

FAST = os.environ.get("ARMKIT_FAST") == "1"
OUT = sys.argv[1] if len(sys.argv) > 1 else os.environ.get("ARMKIT_EXAMPLES_OUT") or tempfile.mkdtemp(prefix="armkit-ex-")
os.makedirs(OUT, exist_ok=True)  # a folder given on the command line may not exist yet

# Franka's modified DH rows (a_{i-1} [m], d_i [m], alpha_{i-1} [rad]); the flange is d = 0.107 m further,
# the TCP 0.1034 m beyond it, rotated -45 deg about z (Franka Control Interface documentation).
DH = [(0, 0.333, 0), (0, 0, -np.pi / 2), (0, 0.316, np.pi / 2), (0.0825, 0, np.pi / 2),
      (-0.0825, 0.384, -np.pi / 2), (0, 0, np.pi / 2), (0.088, 0, np.pi / 2)]


def rot_x(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])


def rot_z(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def trans(x, y, z):
    out = np.eye(4)
    out[:3, 3] = [x, y, z]
    return out


def dh_fk(q):
    """T_0e = prod_i Rx(alpha_{i-1}) Tx(a_{i-1}) Tz(d_i) Rz(q_i), then flange and TCP (Craig's convention)."""
    t = np.eye(4)
    frames = [t]
    for (a, d, alpha), qi in zip(DH, q):
        t = t @ rot_x(alpha) @ trans(a, 0, 0) @ trans(0, 0, d) @ rot_z(qi)
        frames.append(t)
    t = t @ trans(0, 0, 0.107) @ rot_z(-np.pi / 4) @ trans(0, 0, 0.1034)
    return t, frames


robot = armkit.models.load("panda")
qs = robot.random_configurations(50 if FAST else 2000, seed=1)
err = max(np.abs(dh_fk(q)[0] - robot.fk(q)).max() for q in qs)
print("claim: the tool pose is the product of the joint transforms A_01 A_12 ... A_7e")
print(f"  max |T_DH - robot.fk| over {len(qs)} random configurations: {err:.2e}")
assert err < 1e-12

# A transform maps coordinates: a point given in the TCP frame, expressed in the world frame.
q = qs[0]
world_from_tcp = robot.fk(q)
p_tcp = np.array([0.0, 0.0, 0.05])  # 5 cm ahead of the tool, in tool axes
p_world = world_from_tcp @ np.append(p_tcp, 1.0)
# ... equals composing through an intermediate frame: world_from_link7 @ link7_from_tcp.
poses = robot.fk_all(q)
i7, itcp = robot.frame_index("panda_link7"), robot.frame_index("panda_hand_tcp")
link7_from_tcp = np.linalg.inv(poses[i7]) @ poses[itcp]
comp = np.abs(poses[i7] @ link7_from_tcp @ np.append(p_tcp, 1.0) - p_world).max()
print("claim: transforms compose right to left (world_from_tcp = world_from_link7 link7_from_tcp)")
print(f"  |difference| {comp:.1e} m; the point is {np.linalg.norm(p_world[:3] - world_from_tcp[:3, 3]):.4f} m "
      "from the tool origin, as in tool coordinates (0.0500 m)")
assert comp < 1e-12

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(6, 6))
    ax = fig.add_subplot(111, projection="3d")
    _, frames = dh_fk(q)
    pos = poses[:, :3, 3]
    ax.plot(pos[:, 0], pos[:, 1], pos[:, 2], "o-", color="0.3", label="robot.fk_all")
    for f in frames:
        for k, c in enumerate("rgb"):
            end = f[:3, 3] + 0.08 * f[:3, k]
            ax.plot(*np.stack([f[:3, 3], end]).T, c)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.set_title("Panda DH frames (x red, y green, z blue)")
    fig.savefig(os.path.join(OUT, "01_direct_kinematics.png"), dpi=100)
    plt.close(fig)
    print(f"  plot: {os.path.join(OUT, '01_direct_kinematics.png')}")
except ImportError:
    pass
