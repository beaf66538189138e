"""Trajectory generation beyond the course's rest-to-rest laws: time-optimal jerk-limited motion from any
state (re-planned online whenever the target moves) and the time-optimal retiming of a Cartesian path under
torque limits.

1. `armkit.control.TargetFollower` in `Simulation.run`: a 7-DoF target that jumps three times mid-motion;
   each time the motion is re-planned (`state_to_state`) from the current reference state (position,
   velocity, acceleration), so the reference stays continuous and every limit holds throughout (jerk in
   {-J, 0, +J}) while computed torque tracks it; then the same targets as waypoints (`via=`), stopping at
   each or passing through.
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

# --- 1. online re-planning towards a moving target, in the simulation loop ------------------------------
robot = armkit.models.load("panda")
v_max = np.asarray(robot.velocity_limits, dtype=float)
a_max = np.full(7, 6.0)
j_max = np.full(7, 60.0)
q = np.array([0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8])
rng = np.random.default_rng(20)
targets = [q + rng.uniform(-0.8, 0.8, 7) for _ in range(4)]
switch = [0.0, 0.35, 0.7, 1.1]  # the target jumps at these times (s)
dt = 1e-3
# TargetFollower: a reference source around a joint law; each new target (scheduled here; set_target(q, qd)
# works from any thread while run() is going) is re-planned with state_to_state from the current reference
# state (position, velocity, acceleration), so the reference stays continuous and within every limit.
follower = armkit.control.TargetFollower(
    robot, armkit.control.ComputedTorque(robot, kp=400.0, kd=40.0), v_max=v_max, a_max=a_max, j_max=j_max,
    q0=q, schedule=list(zip(switch, targets)))
sim = armkit.Simulation(robot, dt=dt, integrator="rk4", damping=0.0, friction=0.0, limits=False, saturate=False)
log = sim.run(3.0, controller=follower, q0=q)
ts = np.asarray(log.t)
R = np.asarray(log.reference)  # [q_d, qd_d, qdd_d]
Q, QD, QDD = R[:, :7], R[:, 7:14], R[:, 14:]
jerk = np.diff(QDD, axis=0) / dt
assert follower.replans == 4
assert np.all(np.abs(QD) <= v_max * (1 + 1e-9)), "velocity limit"
assert np.all(np.abs(QDD) <= a_max * (1 + 1e-9)), "acceleration limit"
assert np.all(np.abs(jerk) <= j_max * (1 + 1e-6)), "jerk limit (and no jump at a re-plan)"
np.testing.assert_allclose(Q[-1], targets[-1], atol=1e-9)
np.testing.assert_allclose(sim.q, targets[-1], atol=1e-6)
err = np.max(np.abs(np.asarray(log.q) - Q))
print(f"claim: the follower re-planned 3 times mid-motion from its reference state inside Simulation.run; the "
      f"arm reached the last target with |qd| <= v_max, |qdd| <= a_max, |jerk| <= j_max at every 1 ms sample "
      f"of the reference, tracking error at most {err:.1e} rad")

# waypoints: stopping at each, or passing through with chosen velocities (never slower than stopping)
via = np.stack(targets[:3])
stop = tr.state_to_state(q, targets[3], via=via, v_max=v_max, a_max=a_max, j_max=j_max)
through = tr.state_to_state(q, targets[3], via=via, v_max=v_max, a_max=a_max, j_max=j_max, pass_through=True)
assert through.duration <= stop.duration
print(f"claim: through 3 waypoints, stopping at each takes {stop.duration:.3f} s, passing through "
      f"{through.duration:.3f} s")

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
