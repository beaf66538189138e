"""Course section "Selection of impedance parameters": the stiffness K low against a stiff environment
(the contact force of a reference delta beyond the surface is K k_e / (K + k_e) delta, bounded by K delta),
higher against a compliant one; the inertia M high where contact is expected (gentle accelerations on
impact), low in free motion; the damping D regulates the transient (D = 2 zeta sqrt(M K): the overshoot of a
step is exp(-zeta pi / sqrt(1 - zeta^2))).

On the simulated Panda with `armkit.control.Impedance` (with `inertia`: the apparent inertia shaped by
force feedback), `armkit.control.impedance_gains` and `armkit.control.predicted_contact_force`.

    python examples/17_impedance_parameters.py [OUT_DIR]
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

# 1. Stiffness against a stiff table: the force for a 1 cm reference penetration.
print("claim: choose K low against a stiff environment: the force K k_e / (K + k_e) delta is bounded by K delta")
for k_env in (1e3, 1e5):
    line = []
    for k in (300.0, 3000.0):
        line.append(f"K = {k:.0f}: {control.predicted_contact_force(k, k_env, 0.01)['force']:.2f} N")
    print(f"  table {k_env:.0e} N/m, 1 cm: " + ", ".join(line))

# 2. Damping: a 5 cm step in free space; overshoot against the closed form.
sensor = sim.ForceTorqueSensor(robot.end_effector)
s = armkit.Simulation(robot, dt=1e-3, sensor=sensor)
goal = pose0.copy()
goal[2, 3] += 0.05
over = []
duration = 1.5 if FAST else 2.5
for zeta in (0.2, 0.5, 1.0):
    g = control.impedance_gains([400.0] * 3 + [40.0] * 3, zeta, [2.0] * 3 + [0.05] * 3)
    log = s.run(duration, controller=control.Impedance(robot, **g, reference=goal, posture=q0), q0=q0, qd0=np.zeros(7))
    z = log.ee_pose[:, 2, 3] - pose0[2, 3]
    measured = max(z.max() / 0.05 - 1.0, 0.0)
    predicted = np.exp(-zeta * np.pi / np.sqrt(1 - zeta**2)) if zeta < 1 else 0.0
    over.append((zeta, measured, predicted))
print("claim: the damping D = 2 zeta sqrt(M K) sets the transient (overshoot exp(-zeta pi / sqrt(1 - zeta^2)))")
for zeta, m, p in over:
    print(f"  zeta {zeta:.1f}: overshoot {100 * m:.1f} %, predicted {100 * p:.1f} %")
    assert abs(m - p) < 0.03

# 3. Inertia: the peak force of an impact at 0.2 m/s with a light and a heavy apparent inertia.
table = sim.Plane(point=(0, 0, scene.table_z), normal=(0, 0, 1), stiffness=2e4, damping=2.0, friction=0.0)
s = armkit.Simulation(robot, dt=1e-3, contacts=[table], sensor=sim.ForceTorqueSensor(robot.end_effector))
start = scene.pose(scene.contact + [0.0, 0.0, 0.03])
q_start = robot.ik(start, seed=q0).q
peaks = {}
for m in (0.5, 5.0):
    g = control.impedance_gains([300.0] * 3 + [40.0] * 3, 1.0, [m] * 3 + [0.05] * 3)
    ref = scene.pose(scene.contact + [0.0, 0.0, -0.02])
    log = s.run(1.0, controller=control.Impedance(robot, **g, reference=ref, posture=q_start), q0=q_start,
                qd0=np.zeros(7))
    peaks[m] = log.contact_wrench[:, 2].max()
print("claim: a high inertia M where contact is expected makes the impact gentler")
print(f"  peak contact force: M = 0.5 kg {peaks[0.5]:.1f} N, M = 5 kg {peaks[5.0]:.1f} N")
assert peaks[5.0] < peaks[0.5]

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 3.5))
    zs = np.linspace(0.05, 0.99, 50)
    ax.plot(zs, 100 * np.exp(-zs * np.pi / np.sqrt(1 - zs**2)), "k-", label="exp(-zeta pi / sqrt(1 - zeta^2))")
    ax.plot([o[0] for o in over], [100 * o[1] for o in over], "o", label="simulated")
    ax.set_xlabel("damping ratio zeta [-]")
    ax.set_ylabel("overshoot [%]")
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(OUT, "17_impedance_parameters.png"), dpi=100)
    plt.close(fig)
    print(f"  plot: {os.path.join(OUT, '17_impedance_parameters.png')}")
except ImportError:
    pass
