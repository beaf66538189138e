"""Course section "Newton-Euler": inverse dynamics by the recursive Newton-Euler algorithm. A forward pass
propagates the velocities and accelerations from the base to the tip,
    w_i = w_(i-1) + qd_i z_i,   wd_i = wd_(i-1) + qdd_i z_i + w_(i-1) x qd_i z_i,
    a_i = a_(i-1) + wd_(i-1) x r_(i-1,i) + w_(i-1) x (w_(i-1) x r_(i-1,i)),
a backward pass the forces and moments from the tip to the base (Newton and Euler for each link),
    f_i = f_(i+1) + m_i (a_ci - g),
    n_i = n_(i+1) + r_(i,i+1) x f_(i+1) + r_(i,ci) x m_i (a_ci - g) + I_i wd_i + w_i x (I_i w_i),
and tau_i = z_i^T n_i (revolute).

The recursion is written here in numpy in world axes (Siciliano et al., ch. 7.5), reading the link
inertias from models/panda.urdf, and compared with `robot.inverse_dynamics` (armkit's spatial-algebra RNEA)
on the same file.

    python examples/07_newton_euler.py [OUT_DIR]
"""

import os
import pathlib
import sys
import tempfile
import xml.etree.ElementTree as ET

import numpy as np

import armkit

FAST = os.environ.get("ARMKIT_FAST") == "1"
OUT = sys.argv[1] if len(sys.argv) > 1 else os.environ.get("ARMKIT_EXAMPLES_OUT") or tempfile.mkdtemp(prefix="armkit-ex-")
os.makedirs(OUT, exist_ok=True)  # a folder given on the command line may not exist yet
URDF = pathlib.Path(__file__).resolve().parents[1] / "models" / "panda.urdf"


def rpy_matrix(r, p, y):
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def read_inertials(path):
    """{link: (mass, com in link frame (3,), inertia about the com in link axes (3, 3))} and the parents."""
    root = ET.parse(path).getroot()
    inertials, parent = {}, {}
    for link in root.findall("link"):
        ine = link.find("inertial")
        if ine is None:
            continue
        o = ine.find("origin")
        xyz = np.array([float(v) for v in (o.get("xyz") if o is not None else "0 0 0").split()])
        rot = rpy_matrix(*[float(v) for v in (o.get("rpy", "0 0 0") if o is not None else "0 0 0").split()])
        i = ine.find("inertia").attrib
        tensor = np.array([[float(i["ixx"]), float(i["ixy"]), float(i["ixz"])],
                           [float(i["ixy"]), float(i["iyy"]), float(i["iyz"])],
                           [float(i["ixz"]), float(i["iyz"]), float(i["izz"])]])
        inertials[link.get("name")] = (float(ine.find("mass").get("value")), xyz, rot @ tensor @ rot.T)
    for j in root.findall("joint"):
        parent[j.find("child").get("link")] = (j.find("parent").get("link"), j.get("type"))
    return inertials, parent


def newton_euler(robot, inertials, parent, q, qd, qdd, g):
    """tau (nq,) by the textbook recursion; every moving joint turns about the z axis of its child link."""
    poses = robot.fk_all(q)
    idx = {n: k for k, n in enumerate(robot.frame_names)}
    moving = [child for child, (_, kind) in parent.items() if kind != "fixed"]
    moving.sort(key=lambda n: idx[n])

    def body_of(link):  # the moving link a (possibly fixed-attached) link rides on
        while link not in moving and link in parent:
            link = parent[link][0]
        return link if link in moving else None

    bodies = {m: [] for m in moving}
    for link, (mass, com, inertia) in inertials.items():
        b = body_of(link)
        if b is None or mass == 0.0:
            continue
        t = poses[idx[link]]
        bodies[b].append((mass, t[:3, :3] @ com + t[:3, 3], t[:3, :3] @ inertia @ t[:3, :3].T))
    n = len(moving)
    z = [poses[idx[m]][:3, 2] for m in moving]
    p = [poses[idx[m]][:3, 3] for m in moving]
    w, wd, a = np.zeros((n, 3)), np.zeros((n, 3)), np.zeros((n, 3))
    w_prev, wd_prev, a_prev, p_prev = np.zeros(3), np.zeros(3), np.zeros(3), p[0]
    # Forward pass: base to tip.
    for i in range(n):
        r = p[i] - p_prev
        a[i] = a_prev + np.cross(wd_prev, r) + np.cross(w_prev, np.cross(w_prev, r))
        w[i] = w_prev + qd[i] * z[i]
        wd[i] = wd_prev + qdd[i] * z[i] + np.cross(w_prev, qd[i] * z[i])
        w_prev, wd_prev, a_prev, p_prev = w[i], wd[i], a[i], p[i]
    # Backward pass: tip to base, forces and moments about each joint origin.
    tau = np.zeros(n)
    f_next, n_next, p_next = np.zeros(3), np.zeros(3), None
    for i in reversed(range(n)):
        f_i, n_i = f_next.copy(), n_next.copy()
        if p_next is not None:
            n_i += np.cross(p_next - p[i], f_next)
        for mass, c, inertia in bodies[moving[i]]:
            rc = c - p[i]
            a_c = a[i] + np.cross(wd[i], rc) + np.cross(w[i], np.cross(w[i], rc))
            f_c = mass * (a_c - g)
            f_i += f_c
            n_i += np.cross(rc, f_c) + inertia @ wd[i] + np.cross(w[i], inertia @ w[i])
        tau[i] = z[i] @ n_i
        f_next, n_next, p_next = f_i, n_i, p[i]
    return tau


robot = armkit.Robot.from_urdf(str(URDF))
inertials, parent = read_inertials(URDF)
g = np.asarray(robot.gravity)
rng = np.random.default_rng(7)
qs = robot.random_configurations(20 if FAST else 300, seed=7)
errs, scale = [], []
for q in qs:
    qd, qdd = rng.uniform(-2, 2, 7), rng.uniform(-5, 5, 7)
    tau_ne = newton_euler(robot, inertials, parent, q, qd, qdd, g)
    tau_ak = robot.inverse_dynamics(q, qd, qdd)
    errs.append(np.abs(tau_ne - tau_ak).max())
    scale.append(np.abs(tau_ak).max())
print("claim: the recursive Newton-Euler algorithm (forward kinematics pass, backward force pass) gives "
      "the inverse dynamics tau = H qdd + C qd + g")
print(f"  Panda, {len(qs)} random (q, qd, qdd): max |tau_numpy_NE - robot.inverse_dynamics| = {max(errs):.1e} N m "
      f"(torques up to {max(scale):.0f} N m)")
assert max(errs) < 1e-9

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = np.linspace(0, 2, 80)
    q_t = qs[0] + 0.5 * np.sin(np.outer(t, np.ones(7)) * 2)
    qd_t = np.cos(np.outer(t, np.ones(7)) * 2)
    qdd_t = -2 * np.sin(np.outer(t, np.ones(7)) * 2)
    ne = np.array([newton_euler(robot, inertials, parent, a, b, c, g) for a, b, c in zip(q_t, qd_t, qdd_t)])
    ak = robot.inverse_dynamics(q_t, qd_t, qdd_t)
    fig, ax = plt.subplots(figsize=(7, 3.5))
    for k in range(4):
        ax.plot(t, ak[:, k], label=f"joint {k + 1}: armkit")
        ax.plot(t, ne[:, k], "k:", linewidth=1)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("tau [N m]")
    ax.set_title("inverse dynamics along a trajectory (dotted: numpy Newton-Euler)")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(OUT, "07_newton_euler.png"), dpi=100)
    plt.close(fig)
    print(f"  plot: {os.path.join(OUT, '07_newton_euler.png')}")
except ImportError:
    pass
