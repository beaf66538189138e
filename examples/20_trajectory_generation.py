"""Trajectory generation beyond the course's rest-to-rest laws: time-optimal jerk-limited motion from any
state (re-planned online whenever the target moves) and the time-optimal retiming of a Cartesian path under
torque limits.

1. `armkit.trajectory.state_to_state`: a 7-DoF target that jumps three times mid-motion; each time the
   motion is re-planned from the current state (position, velocity, acceleration), so the velocity and the
   acceleration stay continuous and every limit holds throughout (jerk in {-J, 0, +J}).
2. `armkit.trajectory.retime`: a straight tool line of the Panda (IK at the grid, a spline in between)
   timed as fast as the velocity limits and 80 % of the torque limits allow (reachability analysis,
   tau = m(s) sdd + c(s) sd^2 + g(s) from RNEA), checked at 1 kHz.

    python examples/20_trajectory_generation.py [OUT_DIR]
"""

import importlib.util
import os
import sys
import tempfile

import numpy as np

import armkit
from armkit import trajectory as tr

FAST = os.environ.get("ARMKIT_FAST") == "1"
OUT = sys.argv[1] if len(sys.argv) > 1 else os.environ.get("ARMKIT_EXAMPLES_OUT") or tempfile.mkdtemp(prefix="armkit-ex-")
os.makedirs(OUT, exist_ok=True)  # a folder given on the command line may not exist yet

# --- 1. online re-planning towards a moving target --------------------------------------------------------
robot = armkit.models.load("panda")
v_max = np.asarray(robot.velocity_limits, dtype=float)
a_max = np.full(7, 6.0)
j_max = np.full(7, 60.0)
q = np.array([0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8])
qd = np.zeros(7)
qdd = np.zeros(7)
rng = np.random.default_rng(20)
targets = [q + rng.uniform(-0.8, 0.8, 7) for _ in range(4)]
switch = [0.0, 0.35, 0.7, 1.1]  # the target jumps at these times (s)
dt = 1e-3
parts: list = [[], [], [], []]  # times, q, qd, qdd of each plan until the next jump
t_now = 0.0
for k, target in enumerate(targets):
    plan = tr.state_to_state(q, target, qd0=qd, qdd0=qdd, v_max=v_max, a_max=a_max, j_max=j_max)
    t_end = switch[k + 1] - switch[k] if k + 1 < len(switch) else plan.duration
    local = np.arange(0.0, t_end, dt)
    a, b, c = plan.sample(local)
    for store, x in zip(parts, (t_now + local, a, b, c)):
        store.append(x)
    t_now += t_end
    q, qd, qdd = (x.copy() for x in plan(t_end))  # the current state when the target jumps
ts, Q, QD, QDD = (np.concatenate(x) for x in parts)
jerk = np.diff(QDD, axis=0) / dt
assert np.all(np.abs(QD) <= v_max * (1 + 1e-9)), "velocity limit"
assert np.all(np.abs(QDD) <= a_max * (1 + 1e-9)), "acceleration limit"
assert np.all(np.abs(jerk) <= j_max * (1 + 1e-6)), "jerk limit (and no jump at a re-plan)"
np.testing.assert_allclose(Q[-1], targets[-1], atol=1e-6)
print(f"claim: re-planned 3 times mid-motion from the current state; reached the last target at {ts[-1]:.3f} s "
      f"with |qd| <= v_max, |qdd| <= a_max, |dddq| <= j_max at every 1 ms sample")

# --- 2. a Cartesian line retimed under torque limits ------------------------------------------------------
q0 = np.array([0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8])
T0 = robot.fk(q0)
T1 = T0.copy()
T1[:3, 3] += [0.25, 0.15, -0.1]
line = tr.line(T0, T1, 1.0)
tau_max = 0.8 * np.asarray(robot.effort_limits, dtype=float)
timed = tr.retime(line, robot=robot, v_max=v_max, tau_max=tau_max, grid=40 if FAST else 100)
tt = np.arange(0.0, timed.duration, 1e-3)
Qr, QDr, QDDr = timed.sample(tt)
tau = np.array([robot.inverse_dynamics(Qr[i], QDr[i], QDDr[i]) for i in range(len(tt))])
assert np.all(np.abs(tau) <= tau_max * (1 + 1e-6)), "torque limit at 1 kHz"
assert np.all(np.abs(QDr) <= v_max * (1 + 1e-6)), "velocity limit at 1 kHz"
print(f"claim: the {np.linalg.norm(T1[:3, 3] - T0[:3, 3]):.2f} m tool line takes {timed.duration:.3f} s at 80 % of the Panda's torque limits, every "
      f"1 kHz sample within |tau| <= tau_max (largest ratio {np.max(np.abs(tau) / tau_max):.4f})")

if importlib.util.find_spec("matplotlib") is not None:
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(5, 1, figsize=(8, 12), sharex=False)
    series = [Q, QD, QDD, jerk]
    limits = [None, v_max, a_max, j_max]
    names = ["q (rad)", "qd (rad/s)", "qdd (rad/s^2)", "jerk (rad/s^3)"]
    for i in range(4):
        x, lim, name, axis = series[i], limits[i], names[i], ax[i]
        tx = ts[: x.shape[0]]
        axis.plot(tx, x, lw=1)
        if lim is not None:
            axis.axhline(lim.min(), color="k", ls="--", lw=0.8)
            axis.axhline(-lim.min(), color="k", ls="--", lw=0.8)
        for s in switch[1:]:
            axis.axvline(s, color="r", lw=0.6)
        axis.set_ylabel(name)
    ax[4].plot(tt, tau / tau_max, lw=1)
    ax[4].axhline(1.0, color="k", ls="--")
    ax[4].axhline(-1.0, color="k", ls="--")
    ax[4].set_ylabel("tau / tau_max (retimed line)")
    ax[4].set_xlabel("t (s)")
    fig.tight_layout()
    path = os.path.join(OUT, "20_trajectory_generation.png")
    fig.savefig(path, dpi=80)
    print("plot:", path)
