"""Course section "Admittance control": for robots that are only position controlled, the measured contact
force (a force sensor is needed) is mapped into a displacement of the reference, dx = K^-1 F_ext in
Cartesian space, which the position loop then tracks; in joint space dq = J^-1(q) K^-1 F_ext.

On the simulated UR5 (6 joints: J square) with `armkit.control.Admittance` pressing on a table
(`armkit.sim.Plane`), the F/T sensor at the tool (`armkit.sim.ForceTorqueSensor`).

    python examples/16_admittance.py [OUT_DIR]
"""

import os
import sys
import tempfile

import numpy as np

import armkit
from armkit import control, sim
from armkit.demo import plan_scene

FAST = os.environ.get("ARMKIT_FAST") == "1"
OUT = sys.argv[1] if len(sys.argv) > 1 else os.environ.get("ARMKIT_EXAMPLES_OUT") or tempfile.mkdtemp(prefix="armkit-ex-")
os.makedirs(OUT, exist_ok=True)  # a folder given on the command line may not exist yet

robot = armkit.models.load("ur5")
scene = plan_scene(robot)  # a table in front of the UR5, the tool pointing down
k = np.array([1000.0, 1000.0, 1000.0, 30.0, 30.0, 30.0])
m = np.array([3.0] * 3 + [0.05] * 3)
k_env = 5e3
table = sim.Plane(point=(0, 0, scene.table_z), normal=(0, 0, 1), stiffness=k_env, damping=2.0, friction=0.0)
s = armkit.Simulation(robot, dt=1e-3, contacts=[table], sensor=sim.ForceTorqueSensor(robot.end_effector))
ref = scene.pose(scene.contact + [0.0, 0.0, -0.01])  # the position reference 1 cm inside the table
q_ref = robot.ik(ref, seed=scene.q_pre).q
start = scene.pose(scene.contact + [0.0, 0.0, 0.005])
q_start = robot.ik(start, seed=scene.q_pre).q
adm = control.Admittance(robot, stiffness=k, damping=2 * np.sqrt(k * m), inertia=m, reference=ref)
duration = 2.0 if FAST else 3.0
log = s.run(duration, controller=adm, q0=q_start, qd0=np.zeros(6))
tail = log.t >= duration - 0.3
f_ext = log.contact_wrench[tail].mean(axis=0)  # the table's wrench on the tool (world axes)
dx = log.ee_pose[-1, :3, 3] - ref[:3, 3]  # where the compliant reference put the tool
pred_dx = f_ext[:3] / k[:3]
dq = log.q[-1] - q_ref
pred_dq = np.linalg.solve(robot.jacobian(q_ref), f_ext / k)
print("claim: admittance maps the measured force into a displacement of the reference, dx = K^-1 F_ext")
print(f"  UR5, reference 1 cm inside a {k_env:.0e} N/m table: contact force {f_ext[2]:.3f} N, displacement "
      f"{dx[2] * 1e3:.3f} mm, K^-1 F = {pred_dx[2] * 1e3:.3f} mm (force predicted for springs in series "
      f"{control.predicted_contact_force(k[2], k_env, 0.01)['force']:.3f} N)")
print("claim: in joint space dq = J^-1(q) K^-1 F_ext (to first order in the displacement)")
print(f"  |dq - J^-1 K^-1 F| = {np.abs(dq - pred_dq).max():.1e} rad for |dq| = {np.abs(dq).max():.4f} rad")
assert np.abs(dx - pred_dx).max() < 0.03 * np.abs(pred_dx).max()
assert np.abs(dq - pred_dq).max() < 0.05 * np.abs(dq).max()

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 3.5))
    ax.plot(log.t, (log.ee_pose[:, 2, 3] - ref[2, 3]) * 1e3, label="z - z_ref")
    ax.plot(log.t, log.contact_wrench[:, 2] / k[2] * 1e3, ":", label="K^-1 F_z")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("displacement [mm]")
    ax.set_title("UR5 admittance against a table")
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(OUT, "16_admittance.png"), dpi=100)
    plt.close(fig)
    print(f"  plot: {os.path.join(OUT, '16_admittance.png')}")
except ImportError:
    pass
