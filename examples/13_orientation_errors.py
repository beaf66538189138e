"""Course section "Orientation error": the end-effector orientation error has several representations:
the rotation matrix (e_o = 1/2 vee(R_d R^T - R R_d^T) = r sin(theta)), angle and axis, Euler angles
(e_o = phi_d - phi, mapped to torques by the analytic Jacobian, which has representation singularities),
and the unit quaternion (e_o = eta eps_d - eta_d eps - eps_d x eps, from Q_d * Q^-1). They agree for small
errors; far from the target the sin(theta) error vanishes again at theta = pi, the quaternion's
sin(theta / 2) does not.

Errors computed with `armkit.spatial` (quaternions [w, x, y, z], RPY as in URDF) and the Panda's
`robot.analytic_jacobian`; the regulation comparison integrates R' = S(w) R with w = K e_o, then runs
`armkit.control.OperationalSpace(orientation_error=...)` on the simulated Panda.

    python examples/13_orientation_errors.py [OUT_DIR]
"""

import os
import sys
import tempfile

import numpy as np

import armkit
from armkit import spatial

FAST = os.environ.get("ARMKIT_FAST") == "1"
OUT = sys.argv[1] if len(sys.argv) > 1 else os.environ.get("ARMKIT_EXAMPLES_OUT") or tempfile.mkdtemp(prefix="armkit-ex-")
os.makedirs(OUT, exist_ok=True)  # a folder given on the command line may not exist yet


def e_matrix(r_d, r):
    """1/2 vee(R_d R^T - R R_d^T) = r sin(theta) (world axes)."""
    m = r_d @ r.T
    return 0.5 * np.array([m[2, 1] - m[1, 2], m[0, 2] - m[2, 0], m[1, 0] - m[0, 1]])


def e_quaternion(r_d, r):
    """eta eps_d - eta_d eps - eps_d x eps: the vector part of Q_d * Q^-1 = r sin(theta / 2)."""
    qd, q = spatial.matrix_to_quat(r_d), spatial.matrix_to_quat(r)
    eta_d, eps_d, eta, eps = qd[0], qd[1:], q[0], q[1:]
    return eta * eps_d - eta_d * eps - np.cross(eps_d, eps)


def e_euler(r_d, r):
    """phi_d - phi (RPY angles)."""
    return spatial.matrix_to_rpy(r_d) - spatial.matrix_to_rpy(r)


rng = np.random.default_rng(13)
# 1. Small errors: every representation gives the rotation vector (to first order; Euler: through T(phi)).
worst = 0.0
for _ in range(50):
    r = spatial.rotvec_to_matrix(rng.uniform(-1, 1, 3))
    dw = 1e-4 * rng.standard_normal(3)
    r_d = spatial.rotvec_to_matrix(dw) @ r
    worst = max(worst, np.abs(e_matrix(r_d, r) - dw).max() / 1e-4, np.abs(2 * e_quaternion(r_d, r) - dw).max() / 1e-4)
print("claim: for small errors the matrix, angle-axis and quaternion errors coincide (with the rotation vector)")
print(f"  50 random errors of ~1e-4 rad: largest relative disagreement {worst:.1e}")
assert worst < 1e-3

# 2. Large errors: r sin(theta) against 2 r sin(theta / 2).
theta = np.linspace(0, np.pi, 7)
axis = np.array([0.0, 0.0, 1.0])
e_m = [np.linalg.norm(e_matrix(spatial.axis_angle_to_matrix(axis, th), np.eye(3))) for th in theta]
e_q = [np.linalg.norm(2 * e_quaternion(spatial.axis_angle_to_matrix(axis, th), np.eye(3))) for th in theta]
print("claim: the angle-axis error r sin(theta) vanishes again at theta = pi; the quaternion error does not")
print("  theta [deg]      " + " ".join(f"{np.degrees(t):6.0f}" for t in theta))
print("  |r sin th|       " + " ".join(f"{x:6.3f}" for x in e_m))
print("  |2 r sin(th/2)|  " + " ".join(f"{x:6.3f}" for x in e_q))
assert e_m[-1] < 1e-12 and abs(e_q[-1] - 2.0) < 1e-12


def regulate(err, theta0, k=5.0, dt=1e-3, duration=3.0):
    """R' = S(w) R with w = K e_o(R_d, R): the angle to the target over time (rad)."""
    r_d = np.eye(3)
    r = spatial.axis_angle_to_matrix([1.0, 1.0, 0.0], theta0)
    out = []
    for _ in range(int(duration / dt)):
        r = spatial.exp_so3(dt * k * err(r_d, r)) @ r
        out.append(np.linalg.norm(spatial.matrix_to_rotvec(r_d.T @ r)))
    return np.array(out)


theta0 = np.radians(179.0)
dur = 2.0 if FAST else 3.0
ang_m = regulate(e_matrix, theta0, duration=dur)
ang_q = regulate(lambda a, b: 2 * e_quaternion(a, b), theta0, duration=dur)
t_m = np.argmax(ang_m < np.radians(1.0)) * 1e-3 if np.any(ang_m < np.radians(1.0)) else np.inf
t_q = np.argmax(ang_q < np.radians(1.0)) * 1e-3
print("claim: from 179 deg away the quaternion error regulates promptly; sin(theta) starts almost at rest")
print(f"  w = 5 e_o: time to within 1 deg: quaternion {t_q:.2f} s, angle-axis (matrix) "
      f"{'never' if np.isinf(t_m) else f'{t_m:.2f} s'} within {dur:.0f} s")
assert t_q < t_m

# The same comparison on the simulated Panda: operational-space control of a 170 deg turn of the tool about
# its axis (joint 7 has the range), with the law's `orientation_error=` representation.
from armkit import control  # noqa: E402

robot = armkit.models.load("panda")
q_w = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 2.0, -1.4])
start = robot.fk(q_w)
turned = start.copy()
turned[:3, :3] = start[:3, :3] @ spatial.rpy_to_matrix([0.0, 0.0, np.radians(170.0)])
sim = armkit.Simulation(robot, dt=1e-3)
t_1deg = {}
for rep in ("quaternion", "angle_axis", "rotation_matrix"):
    c = control.OperationalSpace(robot, kp=25.0, kd=10.0, reference=turned, posture=q_w, orientation_error=rep)
    lg = sim.run(3.0, controller=c, q0=q_w, qd0=np.zeros(7))
    ang = np.array([np.linalg.norm(spatial.matrix_to_rotvec(turned[:3, :3].T @ p[:3, :3])) for p in lg.ee_pose])
    t_1deg[rep] = lg.t[np.argmax(ang < np.radians(1.0))] if np.any(ang < np.radians(1.0)) else np.inf
print("  simulated Panda, OperationalSpace turning the tool 170 deg: time to within 1 deg: "
      + ", ".join(f"{k} {v:.2f} s" for k, v in t_1deg.items()))
assert t_1deg["quaternion"] < t_1deg["rotation_matrix"] and t_1deg["angle_axis"] < t_1deg["rotation_matrix"]

# 3. Euler angles: the analytic Jacobian J_A = [I 0; 0 T(phi)^-1] J, det T = cos(pitch) for RPY.
q = (robot.lower + robot.upper) / 2
norms, conds = [], []
pitches = [60.0, 85.0, 89.0, 89.9, 89.999]
for pitch in pitches:
    target = np.eye(4)
    target[:3, :3] = spatial.rpy_to_matrix([0.3, np.radians(pitch), -0.2])
    target[:3, 3] = [0.5, 0.0, 0.4]
    res = robot.ik(target, seed=q)
    assert res.success
    q = res.q
    norms.append(np.abs(robot.analytic_jacobian(q)[3:]).max())
    conds.append(np.linalg.cond(robot.jacobian(q)))
print("claim: Euler angles have representation singularities (pitch = +-90 deg for RPY); the geometric Jacobian not")
print("  tool pitch [deg]              " + " ".join(f"{p:>9}" for p in pitches))
print("  max |J_A| (angular rows)      " + " ".join(f"{x:9.3g}" for x in norms))
print("  cond(J) (geometric)           " + " ".join(f"{x:9.3g}" for x in conds))
# Near the singularity a 1e-4 rad rotation moves the roll and yaw angles by far more than 1e-4 rad.
r = spatial.rpy_to_matrix([0.3, np.radians(89.999), -0.2])
jump = np.abs(e_euler(spatial.rotvec_to_matrix([1e-4, 0.0, 0.0]) @ r, r)).max()
print(f"  a 1e-4 rad rotation about x at pitch 89.999 deg changes the RPY angles by up to {jump:.2e} rad")
assert norms[-1] > 1e3 * norms[0] and max(conds) < 1e3 and jump > 1e-3

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 3.5))
    ts = np.arange(1, len(ang_q) + 1) * 1e-3
    ax.plot(ts, np.degrees(ang_m), label="e_o = r sin(theta) (matrix / angle-axis)")
    ax.plot(ts, np.degrees(ang_q), label="e_o = 2 eps (quaternion)")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("orientation error [deg]")
    ax.set_title("regulating from 179 deg with w = 5 e_o")
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(OUT, "13_orientation_errors.png"), dpi=100)
    plt.close(fig)
    print(f"  plot: {os.path.join(OUT, '13_orientation_errors.png')}")
except ImportError:
    pass
