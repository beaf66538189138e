"""Course section "Decentralised control vs computed torque". A decentralised controller treats each joint
alone (gains from its reflected inertia H_kk), so the coupling torques of the other joints act as
disturbances and a fast motion is tracked with errors; computed torque u = H(q) (qdd_d + Kd e_dot + Kp e)
+ h(q, qd) cancels the non-linear coupled dynamics (feedback linearisation): the error then obeys the
linear, decoupled e_ddot + Kd e_dot + Kp e = 0 at every configuration.

On the simulated Panda following a fast synchronised quintic (`armkit.trajectory.quintic`), with
`armkit.control.Decentralized`, `armkit.control.InverseDynamicsFeedForward` and
`armkit.control.ComputedTorque` at the same bandwidth; the
closed-loop error of computed torque against the closed-form critically damped response
e(t) = e0 (1 + w t) exp(-w t).

    python examples/11_decentralized_vs_computed_torque.py [OUT_DIR]
"""

import os
import sys
import tempfile

import numpy as np

import armkit
from armkit import control, trajectory

FAST = os.environ.get("ARMKIT_FAST") == "1"
OUT = sys.argv[1] if len(sys.argv) > 1 else os.environ.get("ARMKIT_EXAMPLES_OUT") or tempfile.mkdtemp(prefix="armkit-ex-")
os.makedirs(OUT, exist_ok=True)  # a folder given on the command line may not exist yet

robot = armkit.models.load("panda")
q0 = np.array([-0.8, -0.4, 0.3, -2.2, -0.3, 1.6, 0.2])
q1 = np.array([0.9, 0.5, -0.3, -1.2, 0.4, 2.4, 1.2])
duration = 1.0
traj = trajectory.quintic(q0, q1, duration)
w = 15.0  # rad/s
sim = armkit.Simulation(robot, dt=1e-3)
dec = control.Decentralized(robot, omega_n=w, zeta=1.0, reference=traj)
kp, kd = control.gains(w, 1.0)
ct = control.ComputedTorque(robot, kp=kp, kd=kd, reference=traj)
t_end = duration + 0.5
log_dec = sim.run(t_end, controller=dec, q0=q0, qd0=np.zeros(7))
log_ct = sim.run(t_end, controller=ct, q0=q0, qd0=np.zeros(7))
q_ref = traj.sample(log_ct.t)[0]  # (q, qd, qdd) at every time
e_dec = np.abs(q_ref - log_dec.q).max(axis=0)
e_ct = np.abs(q_ref - log_ct.q).max(axis=0)
print("claim: decentralised control sees the coupling as a disturbance: tracking errors on a fast motion")
print(f"  {duration:.0f} s quintic over up to {np.abs(q1 - q0).max():.1f} rad, w_n = {w:.0f} rad/s on every joint:")
print(f"  decentralised PD: max |e| per joint [rad] {np.array2string(e_dec, precision=4)}")
# The residual of computed torque is the sampling (torques held over each 1 ms step): halve dt, halve it.
log_ct2 = armkit.Simulation(robot, dt=5e-4).run(t_end, controller=ct, q0=q0, qd0=np.zeros(7))
e_ct2 = np.abs(traj.sample(log_ct2.t)[0] - log_ct2.q).max()
print("claim: computed torque cancels the coupled non-linear dynamics (feedback linearisation)")
print(f"  computed torque:  max |e| per joint [rad] {np.array2string(e_ct, precision=5)}; the residual is the "
      f"zero-order hold: {e_ct.max():.2e} rad at dt = 1 ms, {e_ct2:.2e} rad at 0.5 ms")
assert e_ct.max() < 0.01 * e_dec.max() and e_ct2 < 0.6 * e_ct.max()

# Feed-forward of the reference's inverse dynamics plus PD (no model in the feedback): between the two.
kp_t, kd_t = control.gains(w, 1.0, robot=robot, q=q0)
ff = control.InverseDynamicsFeedForward(robot, kp=kp_t, kd=kd_t, reference=traj)
log_ff = sim.run(t_end, controller=ff, q0=q0, qd0=np.zeros(7))
e_ff = np.abs(traj.sample(log_ff.t)[0] - log_ff.q).max(axis=0)
print("claim: inverse-dynamics feed-forward (computed along the reference) removes most of the coupling")
print(f"  RNEA(q_d, qd_d, qdd_d) + PD: max |e| per joint [rad] {np.array2string(e_ff, precision=4)}")
assert e_ct.max() < e_ff.max() < e_dec.max()

# The linearised error dynamics: from an initial error e0 the response is e0 (1 + w t) exp(-w t).
e0 = np.array([0.05, -0.04, 0.03, 0.05, -0.05, 0.04, 0.05])
hold = control.ComputedTorque(robot, kp=kp, kd=kd, reference=q1)
log_h = sim.run(0.6 if FAST else 1.0, controller=hold, q0=q1 - e0, qd0=np.zeros(7))
predicted = np.outer((1 + w * log_h.t) * np.exp(-w * log_h.t), e0)
dev = np.abs((q1 - log_h.q) - predicted).max()
print("claim: with computed torque the error obeys e_ddot + Kd e_dot + Kp e = 0, decoupled")
print(f"  from e0 = 0.03-0.05 rad on every joint: max |e(t) - e0 (1 + w t) exp(-w t)| = {dev:.1e} rad "
      "(the integrator's discretisation)")
assert dev < 2e-3

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10, 3.5))
    for k in range(7):
        axes[0].plot(log_dec.t, q_ref[:, k] - log_dec.q[:, k], label=f"q{k + 1}")
        axes[1].plot(log_ct.t, q_ref[:, k] - log_ct.q[:, k])
    axes[0].set_title("decentralised PD")
    axes[1].set_title("computed torque")
    for ax in axes:
        ax.set_xlabel("t [s]")
        ax.set_ylabel("q_d - q [rad]")
    axes[0].legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(os.path.join(OUT, "11_decentralized_vs_computed_torque.png"), dpi=100)
    plt.close(fig)
    print(f"  plot: {os.path.join(OUT, '11_decentralized_vs_computed_torque.png')}")
except ImportError:
    pass
