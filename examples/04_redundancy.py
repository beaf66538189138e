"""Course section "Redundancy": with more joints than task coordinates (n > m) the Jacobian has a null
space, dim Row(J) + dim N(J) = n (rank-nullity); qd = J# v + (I - J# J) qd0 gives the task velocity v
exactly while the projected qd0 does a secondary task that the end effector never feels; J# v alone is the
minimum-norm solution.

On the Panda (n = 7, m = 6): rank-nullity, the minimum norm, and a joint-limit-avoidance secondary task
(`robot.diff_ik(..., nullspace="joint_limits")`) integrated while the tool holds still.

    python examples/04_redundancy.py [OUT_DIR]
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
q = robot.random_configurations(1, seed=11)[0]
jac = robot.jacobian(q)
basis = robot.null_space(q)
rank = np.linalg.matrix_rank(jac)
print("claim: rank-nullity, dim Row(J) + dim N(J) = n")
print(f"  Panda: rank {rank} + nullity {basis.shape[1]} = {rank + basis.shape[1]} = n = {robot.nq}; "
      f"|J N| = {np.abs(jac @ basis).max():.1e}")
assert rank + basis.shape[1] == robot.nq and np.abs(jac @ basis).max() < 1e-12

v = np.array([0.1, -0.05, 0.02, 0.0, 0.1, 0.0])
qd_min = robot.diff_ik(q, v)
rng = np.random.default_rng(0)
others = [qd_min + basis @ rng.standard_normal(basis.shape[1]) for _ in range(100)]
print("claim: J# v is the minimum-norm joint velocity among all with J qd = v")
excess = min(np.linalg.norm(o) - np.linalg.norm(qd_min) for o in others)
print(f"  |J# v| = {np.linalg.norm(qd_min):.4f} rad/s; 100 other exact solutions J# v + N c are all longer "
      f"(by at least {excess:.1e} rad/s); task error {np.abs(jac @ qd_min - v).max():.1e}")
assert all(np.linalg.norm(o) > np.linalg.norm(qd_min) for o in others)

# A secondary task: move away from the joint limits while the tool stays put (v = 0).
def limit_distance(qq):
    """Liegeois' joint-limit measure H = sum_i ((q_i - q_mid_i) / (q_max_i - q_min_i))^2 / (2 n)."""
    mid, span = (robot.lower + robot.upper) / 2, robot.upper - robot.lower
    return np.sum(((qq - mid) / span) ** 2) / (2 * robot.nq)


q = robot.lower + 0.06 * (robot.upper - robot.lower)  # near the lower limits
q = robot.ik(robot.fk(q), seed=q).q
pose0 = robot.fk(q)
dt, steps = 0.01, 100
hist = [limit_distance(q)]
drift = []
for _ in range(steps):
    qd = robot.diff_ik(q, np.zeros(6), nullspace="joint_limits", gain=50.0)
    q = q + dt * qd
    q = robot.ik(pose0, seed=q, max_restarts=0).q  # remove the first-order drift of the Euler step
    hist.append(limit_distance(q))
    drift.append(np.linalg.norm(robot.fk(q)[:3, 3] - pose0[:3, 3]))
print("claim: a null-space secondary task changes the posture without moving the end effector")
print(f"  joint-limit measure H {hist[0]:.4f} -> {hist[-1]:.4f} in {steps * dt:.1f} s; tool drift "
      f"{max(drift) * 1e3:.2e} mm")
assert hist[-1] < 0.8 * hist[0] and max(drift) < 1e-5

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 3.5))
    ax.plot(np.arange(len(hist)) * dt, hist)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("joint-limit measure H [-]")
    ax2 = ax.twinx()
    ax2.plot(np.arange(1, len(hist)) * dt, np.array(drift) * 1e3, "C3")
    ax2.set_ylabel("tool drift [mm]", color="C3")
    ax.set_title("Panda: joint-limit avoidance in the null space (tool still)")
    fig.tight_layout()
    fig.savefig(os.path.join(OUT, "04_redundancy.png"), dpi=100)
    plt.close(fig)
    print(f"  plot: {os.path.join(OUT, '04_redundancy.png')}")
except ImportError:
    pass
