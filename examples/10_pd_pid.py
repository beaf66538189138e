"""Course section "PD / PD + gravity compensation / PID" (joint-space regulation). Under PD control
u = Kp (q_d - q) - Kd qd the arm settles where g(q) = Kp (q_d - q): a steady-state error, largest at the
joints that carry the most weight; adding the gravity torque, u = Kp e - Kd qd + g(q), removes it; PID
treats gravity as a constant disturbance, and at equilibrium the integral action supplies it:
Ki int e dt = g(q_d).

On the simulated Panda (`armkit.Simulation`, 1 kHz) with `armkit.control.PD`, `PDGravity`, `PID`; the PD
equilibrium predicted by Newton's method on g(q) - Kp (q_d - q) = 0 written here in numpy (and by
`armkit.control.pd_equilibrium`).

    python examples/10_pd_pid.py [OUT_DIR]
"""

import os
import sys
import tempfile

import numpy as np

import armkit
from armkit import control

FAST = os.environ.get("ARMKIT_FAST") == "1"
OUT = sys.argv[1] if len(sys.argv) > 1 else os.environ.get("ARMKIT_EXAMPLES_OUT") or tempfile.mkdtemp(prefix="armkit-ex-")
os.makedirs(OUT, exist_ok=True)  # a folder given on the command line may not exist yet

robot = armkit.models.load("panda")
q_d = np.array([0.0, 0.3, 0.0, -1.8, 0.0, 2.1, 0.8])
q0 = np.array([0.2, -0.2, 0.1, -2.2, 0.1, 1.8, 0.5])
kp, kd = control.gains(8.0, 1.0, robot=robot, q=q_d)  # torque-level: Kp = H_kk w^2, Kd = 2 H_kk w
ki = 3.0 * kp  # integral time 0.33 s


def newton_pd_equilibrium(q_ref):
    """Solves r(q) = g(q) - Kp (q_ref - q) = 0 (dg/dq by central differences)."""
    q = q_ref.copy()
    for _ in range(50):
        r = robot.gravity_torques(q) - kp * (q_ref - q)
        if np.abs(r).max() < 1e-12:
            break
        jac = np.empty((7, 7))
        for j in range(7):
            dq = np.zeros(7)
            dq[j] = 1e-6
            jac[:, j] = (robot.gravity_torques(q + dq) - robot.gravity_torques(q - dq)) / 2e-6
        q = q - np.linalg.solve(jac + np.diag(kp), r)
    return q


sim = armkit.Simulation(robot, dt=1e-3)
duration = 4.0 if FAST else 8.0
logs = {}
for name, ctrl in [
    ("PD", control.PD(robot, kp=kp, kd=kd, reference=q_d)),
    ("PD + g", control.PDGravity(robot, kp=kp, kd=kd, reference=q_d)),
    ("PID", control.PID(robot, kp=kp, ki=ki, kd=kd, reference=q_d)),
]:
    logs[name] = sim.run(duration, controller=ctrl, q0=q0, qd0=np.zeros(7))

err = {name: q_d - log.q[-1] for name, log in logs.items()}
q_pred = newton_pd_equilibrium(q_d)
q_pred_armkit = control.pd_equilibrium(robot, kp, q_d)
shoulder = 1  # panda_joint2 carries the arm
print("claim: PD settles where g(q) = Kp (q_d - q): a steady-state error, largest where the load is")
print(f"  PD steady-state error at the shoulder (joint 2): {err['PD'][shoulder]:.4f} rad, predicted "
      f"{(q_d - q_pred)[shoulder]:.4f} rad (numpy Newton) / {(q_d - q_pred_armkit)[shoulder]:.4f} rad "
      "(armkit.control.pd_equilibrium)")
print(f"  per joint |e| [rad]: {np.array2string(np.abs(err['PD']), precision=4)}")
print("claim: gravity compensation removes the steady-state error")
print(f"  PD + g: max |e| = {np.abs(err['PD + g']).max():.1e} rad after {duration:.0f} s")
print("claim: PID's integral action supplies gravity at equilibrium (Ki int e dt -> g(q_d))")
print(f"  PID: max |e| = {np.abs(err['PID']).max():.1e} rad after {duration:.0f} s; final torque vs g(q_d): "
      f"{np.abs(logs['PID'].tau[-1] - robot.gravity_torques(q_d)).max():.2e} N m")
assert abs(err["PD"][shoulder] - (q_d - q_pred)[shoulder]) < 1e-3 * max(1.0, abs(err["PD"][shoulder]))
assert np.abs(err["PD"]).max() > 1e-2
assert np.abs(err["PD + g"]).max() < 1e-6
assert np.abs(err["PID"]).max() < 0.05 * np.abs(err["PD"]).max()

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 3.5))
    for name, log in logs.items():
        ax.plot(log.t, q_d[shoulder] - log.q[:, shoulder], label=name)
    ax.axhline((q_d - q_pred)[shoulder], color="k", linestyle=":", label="predicted PD equilibrium")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("shoulder error q_d - q [rad]")
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(OUT, "10_pd_pid.png"), dpi=100)
    plt.close(fig)
    print(f"  plot: {os.path.join(OUT, '10_pd_pid.png')}")
except ImportError:
    pass
