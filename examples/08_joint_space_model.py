"""Course section "Joint-space dynamic model": H(q) qdd + C(q, qd) qd + g(q) = u, with H symmetric positive
definite, its columns the inverse dynamics of unit accelerations without velocity and gravity, C in the
Christoffel form so that Hdot - 2C is skew-symmetric (passivity), the kinetic energy qd^T H qd / 2 and
g = dV/dq. The scalar form: u_k = sum_j h_kj qdd_j + sum_ij c_kij qd_i qd_j + g_k.

On the Panda: every identity against an independent computation (inverse dynamics, finite differences).

    python examples/08_joint_space_model.py [OUT_DIR]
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
rng = np.random.default_rng(8)
qs = robot.random_configurations(10 if FAST else 100, seed=8)
e_cols = e_sym = e_model = e_skew = e_kin = e_grav = 0.0
min_eig = np.inf
for q in qs:
    qd, qdd = rng.uniform(-1.5, 1.5, 7), rng.uniform(-3, 3, 7)
    H = robot.mass_matrix(q)
    g = robot.gravity_torques(q)
    # Columns of H: RNEA(q, 0, e_j) - g(q).
    cols = np.stack([robot.inverse_dynamics(q, np.zeros(7), np.eye(7)[j]) - g for j in range(7)], axis=1)
    e_cols = max(e_cols, np.abs(cols - H).max())
    e_sym = max(e_sym, np.abs(H - H.T).max())
    min_eig = min(min_eig, np.linalg.eigvalsh(H).min())
    C = robot.coriolis_matrix(q, qd)
    e_model = max(e_model, np.abs(H @ qdd + C @ qd + g - robot.inverse_dynamics(q, qd, qdd)).max())
    h = 1e-6
    hdot = (robot.mass_matrix(q + h * qd) - robot.mass_matrix(q - h * qd)) / (2 * h)
    n = hdot - 2 * C
    e_skew = max(e_skew, np.abs(n + n.T).max())
    e_kin = max(e_kin, abs(robot.kinetic_energy(q, qd) - 0.5 * qd @ H @ qd))
    dv = np.array([(robot.potential_energy(q + h * e) - robot.potential_energy(q - h * e)) / (2 * h) for e in np.eye(7)])
    e_grav = max(e_grav, np.abs(dv - g).max())
print("claim: H(q) is the inverse dynamics of unit accelerations (no velocity, no gravity), symmetric, positive definite")
print(f"  {len(qs)} Panda configurations: |H - [RNEA(q, 0, e_j) - g]| {e_cols:.1e}, |H - H^T| {e_sym:.1e}, "
      f"smallest eigenvalue {min_eig:.3f} kg m^2")
print("claim: H qdd + C qd + g = u (the model reproduces the inverse dynamics)")
print(f"  |H qdd + C qd + g - RNEA(q, qd, qdd)| = {e_model:.1e} N m")
print("claim: with C in the Christoffel form, Hdot - 2C is skew-symmetric")
print(f"  |N + N^T| with N = Hdot - 2C (Hdot by finite differences): {e_skew:.1e}")
print("claim: kinetic energy qd^T H qd / 2, gravity torque g = dV/dq")
print(f"  |T - qd^T H qd / 2| {e_kin:.1e} J, |dV/dq (finite differences) - g| {e_grav:.1e} N m")
assert e_cols < 1e-10 and e_sym < 1e-12 and min_eig > 0 and e_model < 1e-10 and e_skew < 1e-6
assert e_kin < 1e-12 and e_grav < 1e-6

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(9, 4))
    im = axes[0].imshow(robot.mass_matrix(qs[0]), cmap="coolwarm")
    fig.colorbar(im, ax=axes[0], label="H_ij [kg m^2]")
    axes[0].set_title("mass matrix H(q) of the Panda")
    axes[0].set_xlabel("j [-]")
    axes[0].set_ylabel("i [-]")
    q1s = np.linspace(robot.lower[1], robot.upper[1], 60)
    qq = np.tile(qs[0], (60, 1))
    qq[:, 1] = q1s
    axes[1].plot(q1s, [robot.mass_matrix(x)[0, 0] for x in qq], label="H_11")
    axes[1].plot(q1s, [robot.mass_matrix(x)[1, 1] for x in qq], label="H_22")
    axes[1].set_xlabel("q2 [rad]")
    axes[1].set_ylabel("[kg m^2]")
    axes[1].legend()
    axes[1].set_title("configuration dependence")
    fig.tight_layout()
    fig.savefig(os.path.join(OUT, "08_joint_space_model.png"), dpi=100)
    plt.close(fig)
    print(f"  plot: {os.path.join(OUT, '08_joint_space_model.png')}")
except ImportError:
    pass
