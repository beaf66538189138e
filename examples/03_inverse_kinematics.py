"""Course section "Inverse kinematics": find q with f(q) = x_d. Numerically: minimise C(q) = |e(q)|^2 / 2 by
Gauss-Newton steps dq = -(J^T J + lambda I)^-1 J^T e (the damped pseudo-inverse keeps the step a descent
direction) with a line search; symbolically: a closed form with several solutions; and a target out of
reach has none.

Here: the notes' damped Gauss-Newton loop written in numpy on the Panda's position, against armkit's
`robot.ik` (box-constrained Levenberg-Marquardt within the limits, with restarts); the UR5's closed-form
branches (`ik_analytic`); an unreachable target (`success=False`).

    python examples/03_inverse_kinematics.py [OUT_DIR]
"""

import os
import sys
import tempfile

import numpy as np

import armkit

FAST = os.environ.get("ARMKIT_FAST") == "1"
OUT = sys.argv[1] if len(sys.argv) > 1 else os.environ.get("ARMKIT_EXAMPLES_OUT") or tempfile.mkdtemp(prefix="armkit-ex-")
os.makedirs(OUT, exist_ok=True)  # a folder given on the command line may not exist yet


def gauss_newton(robot, p_des, q0, lam=1e-3, tol=1e-10, iters=100):
    """The notes' loop on the position error e = p(q) - p_d: damped step, halving line search."""
    q = q0.copy()
    history = []
    for _ in range(iters):
        e = robot.fk(q)[:3, 3] - p_des
        history.append(np.linalg.norm(e))
        if history[-1] < tol:
            break
        j = robot.jacobian(q)[:3]
        dq = -np.linalg.solve(j.T @ j + lam * np.eye(robot.nq), j.T @ e)
        alpha = 1.0
        while alpha > 1e-4 and np.linalg.norm(robot.fk(q + alpha * dq)[:3, 3] - p_des) >= history[-1]:
            alpha /= 2  # reduction <= 0: shorter step
        q = q + alpha * dq
    return q, history


robot = armkit.models.load("panda")
targets = robot.random_configurations(10 if FAST else 200, seed=4)
seed = (robot.lower + robot.upper) / 2
gn_ok, gn_iters, ak_ok, within = 0, [], 0, 0
histories = []
for qt in targets:
    p = robot.fk(qt)[:3, 3]
    q, hist = gauss_newton(robot, p, seed)
    histories.append(hist)
    if hist[-1] < 1e-10:
        gn_ok += 1
        gn_iters.append(len(hist))
    res = robot.ik(robot.fk(qt), mode="position")
    ak_ok += bool(res.success)
    within += bool(np.all(res.q >= robot.lower) and np.all(res.q <= robot.upper))
n = len(targets)
print("claim: damped Gauss-Newton with a line search drives e(q) to 0 from a guess (non-convex: not always)")
print(f"  numpy Gauss-Newton from mid-limits: {gn_ok}/{n} position targets to 1e-10 m, "
      f"median {np.median(gn_iters):.0f} iterations (it ignores the joint limits)")
print(f"  robot.ik (within limits, restarts): {ak_ok}/{n} converged, {within}/{n} within the limits")
assert gn_ok >= 0.8 * n and ak_ok == n and within == n

ur5 = armkit.models.load("ur5")
q_ur = np.array([0.3, -1.2, 1.4, -0.7, 1.1, 0.4])
branches = ur5.ik_analytic(ur5.fk(q_ur))  # every solution within the +-2 pi limits
distinct = np.unique(np.round(np.angle(np.exp(1j * branches)), 9), axis=0)  # modulo 2 pi
err = max(np.abs(ur5.fk(b) - ur5.fk(q_ur)).max() for b in branches)
print("claim: a closed-form IK has several solutions (shoulder, elbow, wrist branches)")
print(f"  UR5: {len(distinct)} distinct branches (modulo 2 pi; {len(branches)} within the +-2 pi limits) reach "
      f"the same pose, max pose error {err:.1e}")
assert len(distinct) == 8 and err < 1e-9

far = np.eye(4)
far[:3, 3] = [2.0, 0.0, 0.5]  # the Panda reaches about 0.85 m
res = robot.ik(far, mode="position", max_time=0.01)
print("claim: a target out of the workspace has no solution")
print(f"  target 2 m away: success={res.success}, closest position error "
      f"{np.linalg.norm(robot.fk(res.q)[:3, 3] - far[:3, 3]):.3f} m")
assert not res.success

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 3.5))
    for h in histories[:20]:
        ax.semilogy(np.maximum(h, 1e-16), alpha=0.6)
    ax.set_xlabel("iteration [-]")
    ax.set_ylabel("|e| [m]")
    ax.set_title("damped Gauss-Newton on the Panda's position (20 targets)")
    fig.tight_layout()
    fig.savefig(os.path.join(OUT, "03_inverse_kinematics.png"), dpi=100)
    plt.close(fig)
    print(f"  plot: {os.path.join(OUT, '03_inverse_kinematics.png')}")
except ImportError:
    pass
