"""Course section "Direct force control": explicit force feedback on the measured contact force f: if f is
below the target f_d, push more; if above, push less (a PI law on e_f = f_d - f with velocity damping).
The integral makes the steady force equal f_d whatever the environment's stiffness, which an indirect
(impedance) scheme cannot do: its force depends on the stiffness in series.

On the simulated Panda pressing on a table (`armkit.sim.Plane`) of two stiffnesses, the F/T sensor at the
tool (`armkit.sim.ForceTorqueSensor`), with `armkit.control.DirectForce` and, for comparison,
`armkit.control.Impedance` with the force `armkit.control.predicted_contact_force` predicts.

    python examples/14_direct_force.py [OUT_DIR]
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
z_table = scene.table_z
above = scene.pose(scene.contact + [0.0, 0.0, 0.005])  # start 5 mm above the table
q_start = robot.ik(above, seed=scene.q_pre).q
f_d = 10.0
duration = 3.0
results = {}
logs = {}
for k_env in (5e3, 5e4):
    table = sim.Plane(point=(0, 0, z_table), normal=(0, 0, 1), stiffness=k_env, damping=2.0, friction=0.0)
    s = armkit.Simulation(robot, dt=1e-3, contacts=[table], sensor=sim.ForceTorqueSensor(robot.end_effector))
    # force_ki 100 1/s (below force_damping 300 1/s): settles within 3 s also on the compliant table.
    direct = control.DirectForce(robot, force=f_d, direction=(0.0, 0.0, -1.0), reference=above, posture=q_start,
                                 force_ki=100.0, force_damping=300.0)
    log = s.run(duration, controller=direct, q0=q_start, qd0=np.zeros(7))
    # Impedance whose reference is 1 cm below the surface, K = 1000 N/m: the force depends on k_env.
    below = above.copy()
    below[2, 3] = z_table - 0.01
    imp = control.Impedance(robot, **control.impedance_gains([1000.0] * 3 + [50.0] * 3, 1.0, 2.0), reference=below,
                            posture=q_start)
    log_i = s.run(duration, controller=imp, q0=q_start, qd0=np.zeros(7))
    tail = log.t >= duration - 0.5
    results[k_env] = (log.contact_wrench[tail, 2].mean(), log_i.contact_wrench[tail, 2].mean(),
                      control.predicted_contact_force(1000.0, k_env, 0.01)["force"])
    logs[k_env] = log
print("claim: direct force control (PI on the measured force) holds f_d whatever the environment stiffness")
for k_env, (f_direct, f_imp, f_pred) in results.items():
    print(f"  table {k_env:.0e} N/m: DirectForce {f_direct:.4f} N (target {f_d:.0f} N); impedance "
          f"{f_imp:.3f} N, predicted K k_e / (K + k_e) delta = {f_pred:.3f} N")
    assert abs(f_direct - f_d) < 0.01 * f_d
    assert abs(f_imp - f_pred) < 0.02 * f_pred
assert abs(results[5e3][1] - results[5e4][1]) > 0.5  # the impedance's force moved with the stiffness

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 3.5))
    for k_env, log in logs.items():
        ax.plot(log.t, log.contact_wrench[:, 2], label=f"DirectForce, table {k_env:.0e} N/m")
    ax.axhline(f_d, color="k", linestyle="--", linewidth=0.8)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("normal force [N]")
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(OUT, "14_direct_force.png"), dpi=100)
    plt.close(fig)
    print(f"  plot: {os.path.join(OUT, '14_direct_force.png')}")
except ImportError:
    pass
