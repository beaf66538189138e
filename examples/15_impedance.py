"""Course section "Impedance control": indirect force control that imposes a mass-spring-damper between
the tool's deviation from its reference and the external force, M e'' + D e' + K e = -F_ext (Hogan).
In free space a constant push F deflects the tool by K^-1 F; against an environment of stiffness k_e a
reference beyond its surface gives a force of two springs in series, F = K k_e / (K + k_e) delta.

On the simulated Panda with `armkit.control.Impedance` (gains from `armkit.control.impedance_gains`), a
constant push (`armkit.sim.Pulse`) and a table (`armkit.sim.Plane`).

    python examples/15_impedance.py [OUT_DIR]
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

robot = armkit.models.load("panda")
scene = plan_scene(robot)
q0 = scene.q_pre
pose0 = robot.fk(q0)
k = np.array([800.0, 800.0, 400.0, 40.0, 40.0, 40.0])
# M_d = Lambda(q) (no inertia given, so no force feedback: the law never reads the F/T sensor, and the push
# below acts on the robot as an unmeasured disturbance). The damping is designed for a 2 kg / 0.05 kg m^2
# apparent inertia.
gains = control.impedance_gains(k, damping_ratio=1.0, inertia=[2.0] * 3 + [0.05] * 3)
gains.pop("inertia")
push = np.array([6.0, -4.0, 8.0, 0.0, 0.0, 0.0])  # N on the tool, world axes
duration = 2.0 if FAST else 3.0
s = armkit.Simulation(robot, dt=1e-3, disturbances=[sim.Pulse(robot.end_effector, push, 0.2, 10.0)],
                      sensor=sim.ForceTorqueSensor(robot.end_effector))
imp = control.Impedance(robot, **gains, reference=pose0, posture=q0)
log = s.run(duration, controller=imp, q0=q0, qd0=np.zeros(7))
defl = log.ee_pose[-1, :3, 3] - pose0[:3, 3]
pred = push[:3] / k[:3]
print("claim: in free space the impedance deflects by K^-1 F under a constant external force")
print(f"  push {push[:3]} N: deflection {np.array2string(defl * 1e3, precision=3)} mm, "
      f"K^-1 F = {np.array2string(pred * 1e3, precision=3)} mm")
assert np.abs(defl - pred).max() < 0.02 * np.abs(pred).max()

rows = []
for k_env in (2e3, 2e4):
    table = sim.Plane(point=(0, 0, scene.table_z), normal=(0, 0, 1), stiffness=k_env, damping=2.0, friction=0.0)
    s = armkit.Simulation(robot, dt=1e-3, contacts=[table], sensor=sim.ForceTorqueSensor(robot.end_effector))
    ref = scene.pose(scene.contact + [0.0, 0.0, -0.02])  # 2 cm below the surface
    start = scene.pose(scene.contact + [0.0, 0.0, 0.003])
    q_start = robot.ik(start, seed=q0).q
    log_c = s.run(duration, controller=control.Impedance(robot, **gains, reference=ref, posture=q_start),
                  q0=q_start, qd0=np.zeros(7))
    f = log_c.contact_wrench[log_c.t >= duration - 0.5, 2].mean()
    rows.append((k_env, f, control.predicted_contact_force(k[2], k_env, 0.02)["force"]))
print("claim: against an environment, F = K k_e / (K + k_e) delta (springs in series)")
for k_env, f, fp in rows:
    print(f"  table {k_env:.0e} N/m, reference 2 cm below: force {f:.3f} N, predicted {fp:.3f} N")
    assert abs(f - fp) < 0.02 * fp

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 3.5))
    for i, c in enumerate("xyz"):
        ax.plot(log.t, (log.ee_pose[:, i, 3] - pose0[i, 3]) * 1e3, label=f"{c}")
        ax.axhline(pred[i] * 1e3, color=f"C{i}", linestyle=":")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("deflection [mm]")
    ax.set_title("impedance under a constant push (dotted: K^-1 F)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(OUT, "15_impedance.png"), dpi=100)
    plt.close(fig)
    print(f"  plot: {os.path.join(OUT, '15_impedance.png')}")
except ImportError:
    pass
