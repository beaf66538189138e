"""Course section "Direct dynamics": given the torques, the motion follows by integrating
qdd = H(q)^-1 (u - C(q, qd) qd - g(q)) numerically. The articulated-body algorithm computes the same qdd
without forming H; without torques and friction the total energy T + V is conserved, and the integrator's
energy drift shrinks with its order.

On the Panda, falling passively from rest: ABA against the linear solve, and energy conservation
under RK4 with two step sizes (a fourth-order drift: halving dt divides it by about 16), and
`armkit.Simulation(integrator="rk4")` against the numpy loop.

    python examples/09_direct_dynamics.py [OUT_DIR]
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
rng = np.random.default_rng(9)
e_aba = 0.0
for q in robot.random_configurations(20, seed=9):
    qd, u = rng.uniform(-1, 1, 7), rng.uniform(-20, 20, 7)
    solve = np.linalg.solve(robot.mass_matrix(q), u - robot.nonlinear_effects(q, qd))
    e_aba = max(e_aba, np.abs(robot.forward_dynamics(q, qd, u) - solve).max())
print("claim: direct dynamics qdd = H^-1 (u - C qd - g); the articulated-body algorithm gives it without H")
print(f"  |ABA - solve(H, u - h)| over 20 random states: {e_aba:.1e} rad/s^2")
assert e_aba < 1e-9


def energy(q, qd):
    return robot.kinetic_energy(q, qd) + robot.potential_energy(q)


def simulate(dt, duration):
    """Passive RK4 integration of (q, qd) from rest; returns times, q (n, 7), energy (n,)."""
    q = np.array([0.0, -0.3, 0.0, -1.8, 0.0, 1.6, 0.8])
    qd = np.zeros(7)
    zero = np.zeros(7)
    f = lambda q_, qd_: (qd_, robot.forward_dynamics(q_, qd_, zero))  # noqa: E731
    ts, qs, es = [0.0], [q], [energy(q, qd)]
    for k in range(int(round(duration / dt))):
        k1 = f(q, qd)
        k2 = f(q + dt / 2 * k1[0], qd + dt / 2 * k1[1])
        k3 = f(q + dt / 2 * k2[0], qd + dt / 2 * k2[1])
        k4 = f(q + dt * k3[0], qd + dt * k3[1])
        q = q + dt / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        qd = qd + dt / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
        ts.append((k + 1) * dt)
        qs.append(q)
        es.append(energy(q, qd))
    return np.array(ts), np.array(qs), np.array(es)


duration = 0.5 if FAST else 1.5
t1, q1, e1 = simulate(4e-3, duration)
t2, q2, e2 = simulate(2e-3, duration)
drift1, drift2 = np.abs(e1 - e1[0]).max(), np.abs(e2 - e2[0]).max()
swing = np.ptp(robot.potential_energy(q2))
print("claim: without torques the total energy T + V is conserved (up to the integrator's error)")
print(f"  Panda falling {duration} s (potential energy swings {swing:.2f} J): RK4 drift {drift1:.2e} J at dt = 4 ms, "
      f"{drift2:.2e} J at dt = 2 ms (ratio {drift1 / drift2:.1f}; fourth order predicts 16)")
assert drift2 < 1e-4 * swing and drift1 / drift2 > 8

# The same fall in armkit's simulator (RK4, joint limits off): the same trajectory, the same energy drift.
sim = armkit.Simulation(robot, dt=2e-3, integrator="rk4", limits=False)
log = sim.run(duration, q0=q2[0], qd0=np.zeros(7))
n = len(log.t)
print(f"  armkit.Simulation (rk4, dt = 2 ms): energy drift {np.abs(log.energy - log.energy[0]).max():.2e} J, "
      f"max |q_sim - q_numpy| = {np.abs(log.q - q2[:n]).max():.1e} rad")
assert np.abs(log.q - q2[:n]).max() < 1e-9

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 1, figsize=(7, 5), sharex=True)
    for k in range(7):
        axes[0].plot(t2, q2[:, k], label=f"q{k + 1}")
    axes[0].set_ylabel("q [rad]")
    axes[0].legend(fontsize=7, ncol=7)
    axes[1].semilogy(t1, np.abs(e1 - e1[0]) + 1e-16, label="dt = 4 ms")
    axes[1].semilogy(t2, np.abs(e2 - e2[0]) + 1e-16, label="dt = 2 ms")
    axes[1].set_ylabel("|E(t) - E(0)| [J]")
    axes[1].set_xlabel("t [s]")
    axes[1].legend()
    fig.tight_layout()
    fig.savefig(os.path.join(OUT, "09_direct_dynamics.png"), dpi=100)
    plt.close(fig)
    print(f"  plot: {os.path.join(OUT, '09_direct_dynamics.png')}")
except ImportError:
    pass
