"""Course section "Singularities": at a singular configuration the Jacobian loses rank (det J = 0 for a
non-redundant arm, det(J J^T) = 0 for a redundant one), the end effector loses mobility along a direction,
and the pseudo-inverse asks for huge joint velocities near it; damped least squares
min |J qd - v|^2 / 2 + lambda |qd|^2 / 2 keeps them bounded at the price of a task error.

On the UR5 approaching its wrist singularity (q5 -> 0: the axes of joints 4 and 6 align), and the velocity
and force manipulability ellipsoids at a regular configuration (`armkit.plot.plot_ellipsoids`).

    python examples/05_singularities.py [OUT_DIR]
"""

import os
import sys
import tempfile

import numpy as np

import armkit

FAST = os.environ.get("ARMKIT_FAST") == "1"
OUT = sys.argv[1] if len(sys.argv) > 1 else os.environ.get("ARMKIT_EXAMPLES_OUT") or tempfile.mkdtemp(prefix="armkit-ex-")
os.makedirs(OUT, exist_ok=True)  # a folder given on the command line may not exist yet

ur5 = armkit.models.load("ur5")
base = np.array([0.2, -1.3, 1.5, -0.8, 0.0, 0.3])
q5s = np.geomspace(0.5, 1e-6, 12 if FAST else 60)
v = np.array([0.0, 0.05, 0.0, 0.3, 0.0, 0.0])  # 5 cm/s and an angular rate the wrist loses
dets, smin, pinv_norm, dls_norm, dls_err = [], [], [], [], []
for q5 in q5s:
    q = base.copy()
    q[4] = q5
    jac = ur5.jacobian(q)
    dets.append(abs(np.linalg.det(jac)))
    smin.append(ur5.singular_values(q)[-1])
    qd_pinv = np.linalg.pinv(jac, rcond=1e-15) @ v
    qd_dls = ur5.diff_ik(q, v, damping=0.05)
    pinv_norm.append(np.linalg.norm(qd_pinv))
    dls_norm.append(np.linalg.norm(qd_dls))
    dls_err.append(np.linalg.norm(jac @ qd_dls - v))
q = base.copy()
task_dirs, _ = ur5.singular_directions(q)
print("claim: at a singularity det J = 0 and J loses rank; the lost task direction is in N(J^T)")
print(f"  UR5, q5 from 0.5 to 1e-6 rad: |det J| {dets[0]:.2e} -> {dets[-1]:.1e}, sigma_min {smin[0]:.3f} -> "
      f"{smin[-1]:.1e}; at q5 = 0 rank {np.linalg.matrix_rank(ur5.jacobian(q), tol=1e-9)}, "
      f"{task_dirs.shape[1]} lost direction(s), |J^T u| = {np.abs(ur5.jacobian(q).T @ task_dirs).max():.1e}")
assert dets[-1] < 1e-5 * dets[0] and task_dirs.shape[1] >= 1 and ur5.is_singular(q)
print("claim: near a singularity J^-1 v needs huge joint velocities; damped least squares bounds them")
print(f"  |J^+ v| {pinv_norm[0]:.2f} -> {pinv_norm[-1]:.2e} rad/s; DLS (lambda 0.05) stays <= {max(dls_norm):.2f} "
      f"rad/s with task error {dls_err[-1]:.3f} at q5 = 1e-6 rad")
assert pinv_norm[-1] > 1e4 * pinv_norm[0] and max(dls_norm) < 20

q = base.copy()
q[4] = 0.5
axes6, lengths = ur5.velocity_ellipsoid(q)
sv = np.linalg.svd(ur5.jacobian(q), compute_uv=False)
print("claim: the velocity ellipsoid's semi-axes are the singular values; manipulability = prod sigma_i")
print(f"  UR5 at q5 = 0.5: |lengths - svd(J)| = {np.abs(lengths - sv).max():.1e}, manipulability "
      f"{ur5.manipulability(q):.5f} = prod sigma {np.prod(sv):.5f}")
assert np.abs(lengths - sv).max() < 1e-12 and abs(ur5.manipulability(q) - np.prod(sv)) < 1e-12

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from armkit.plot import plot_ellipsoids

    fig, ax = plt.subplots(figsize=(7, 3.5))
    ax.loglog(q5s, pinv_norm, label="|J^+ v| (pseudo-inverse)")
    ax.loglog(q5s, dls_norm, label="|qd_DLS| (lambda = 0.05)")
    ax.loglog(q5s, smin, "k--", label="sigma_min(J)")
    ax.set_xlabel("q5 [rad] (0 = wrist singularity)")
    ax.set_ylabel("joint speed [rad/s]; sigma [-]")
    ax.invert_xaxis()
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(OUT, "05_singularities.png"), dpi=100)
    plt.close(fig)
    panda = armkit.models.load("panda")
    fig = plot_ellipsoids(panda, panda.random_configurations(1, seed=5)[0],
                          save=os.path.join(OUT, "05_ellipsoids.png"))
    plt.close(fig)
    print(f"  plots: {os.path.join(OUT, '05_singularities.png')}, {os.path.join(OUT, '05_ellipsoids.png')}")
except ImportError:
    pass
