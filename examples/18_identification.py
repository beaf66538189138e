"""Course section "Identification". Computed torque, inverse-dynamics feed-forward and the task-space laws
run on the model the controller believes (the hats); the notes end the PD + gravity section with "we need
to identify g(q)". Inverse dynamics is linear in the inertial parameters and the joint friction,
tau = Y(q, qd, qdd) pi + D qd + F sign(qd), so a log of (q, tau) along a well-exciting motion gives them by
least squares: only the base (identifiable) combinations are determined by the data; the rest are taken
closest to the nominal model, with every body kept physically consistent.

The simulated Panda is 20 % heavier in its distal links (5, 6, 7) than its URDF says and has viscous and
Coulomb friction. Excite it along an optimised Fourier trajectory under computed torque with the nominal
model, log q (encoder noise 1e-5 rad) and tau (noise 0.5 N m), identify, then compare on a second
trajectory: the torque prediction of the nominal and identified models, and computed torque with each.

    python examples/18_identification.py [OUT_DIR]
"""

import copy
import os
import sys
import tempfile
import time

import numpy as np

import armkit
from armkit import control, identification as ident

FAST = os.environ.get("ARMKIT_FAST") == "1"
OUT = sys.argv[1] if len(sys.argv) > 1 else os.environ.get("ARMKIT_EXAMPLES_OUT") or tempfile.mkdtemp(prefix="armkit-ex-")
os.makedirs(OUT, exist_ok=True)  # a folder given on the command line may not exist yet

nominal = armkit.models.load("panda")
true = nominal
for link in ("panda_link5", "panda_link6", "panda_link7"):
    true = true.with_scaled_link(link, 1.2)
damping = np.array([0.6, 0.5, 0.5, 0.4, 0.2, 0.2, 0.1])  # N m s / rad
coulomb = np.array([1.0, 0.9, 0.8, 0.8, 0.4, 0.3, 0.2])  # N m


def run(traj, believed, kp=400.0, kd=40.0):
    """Simulate the true robot following `traj` under computed torque with the `believed` model."""
    sim = armkit.Simulation(true, dt=1e-3, integrator="rk4", damping=damping, friction=coulomb, saturate=False)
    return sim.run(traj.duration, control.ComputedTorque(believed, kp=kp, kd=kd, reference=traj), q0=traj(0.0)[0])


base = ident.base_parameters(nominal)
print("claim: only the base parameters (identifiable combinations) are determined by the torques")
print(f"  the Panda has {base.map.shape[1]} parameters (10 per body + 2 friction per joint), {base.count} base "
      f"ones, e.g. {base.names[2]!r}")

duration = 10.0  # the 1.3x tracking claim needs the full 10 s of excitation (6 s gave 1.31x)
accel = np.array([4.0, 4.0, 5.0, 6.0, 12.0, 15.0, 20.0])  # rad/s^2: the light wrist joints accelerate more
excite = ident.excitation(nominal, duration=duration, seed=0, iterations=15 if FAST else 60, acceleration_limits=accel)
log = run(excite.trajectory, nominal)
rng = np.random.default_rng(0)
q_meas = log.q + 1e-5 * rng.standard_normal(log.q.shape)
tau_meas = log.tau + 0.5 * rng.standard_normal(log.tau.shape)
start = time.perf_counter()
res = ident.identify(nominal, t=log.t, q=q_meas, tau=tau_meas, friction=True, consistent=True)
elapsed = time.perf_counter() - start
print("claim: an optimised periodic excitation conditions the least squares; the estimate is physical")
print(f"  {duration:.0f} s at 1 kHz, condition number {excite.condition_number:.0f}, identified in {elapsed:.2f} s "
      f"(cut-off {res.cutoff:.1f} Hz); every body physically consistent: {res.physical}")
assert res.physical

validate = ident.excitation_trajectory(nominal, duration=duration, seed=1, iterations=5, acceleration_limits=accel)
val = run(validate, nominal)
rms = np.sqrt(np.mean(val.tau ** 2))
err_id = np.sqrt(np.mean((res.predict(val.q, val.qd, val.qdd) - val.tau) ** 2)) / rms
err_nom = np.sqrt(np.mean((ident.predict(nominal, val.q, val.qd, val.qdd) - val.tau) ** 2)) / rms
print("claim: the identified model predicts the torques of a new motion; the URDF's does not")
print(f"  validation torque error (of the torque RMS {rms:.1f} N m): nominal {100 * err_nom:.2f} %, "
      f"identified {100 * err_id:.2f} %")
assert err_id < 0.02 and err_nom > 3 * err_id


def tracking(believed):
    """Computed torque with `believed` as the hats (H_hat nu + h_hat, plus the believed model's friction)."""
    lg = run(validate, believed, kp=100.0, kd=20.0)
    return lg, np.sqrt(np.mean((lg.q - validate.sample(lg.t)[0]) ** 2))


def hats(robot, with_friction=None):
    """A copy of `robot` as computed torque's hats: without friction (none compensated), or with the
    friction `(damping, coulomb)` given."""
    r = copy.copy(robot)
    r.damping, r.friction = with_friction if with_friction else (np.zeros(r.nq), np.zeros(r.nq))
    return r


log_nom, e_nom = tracking(hats(nominal))
log_id, e_id = tracking(hats(res.robot))
log_true, e_true = tracking(hats(true))
print("claim: computed torque with the identified inertial hats tracks like computed torque with the true ones")
print(f"  tracking RMS [rad], no friction compensated: nominal {e_nom:.2e}, identified {e_id:.2e}, true "
      f"{e_true:.2e} (the uncompensated friction dominates all three)")
assert e_id <= 1.3 * e_true
_, f_id = tracking(res.robot)
_, f_exact = tracking(hats(true, (damping, coulomb)))
print("claim: with the identified friction compensated too, the identified model tracks far better than the URDF")
print(f"  tracking RMS [rad]: identified with its friction {f_id:.2e}, nominal URDF (no friction) {e_nom:.2e}, "
      f"exact model with the true friction {f_exact:.2e}")
assert f_id < e_nom / 3

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8))
    k = 1
    axes[0].plot(val.t, val.tau[:, k], "k", lw=1.5, label="measured (true robot)")
    axes[0].plot(val.t, ident.predict(nominal, val.q, val.qd, val.qdd)[:, k], "--", label="nominal URDF")
    axes[0].plot(val.t, res.predict(val.q, val.qd, val.qdd)[:, k], ":", lw=2, label="identified")
    axes[0].set_title(f"joint {k + 1} torque on the validation motion")
    axes[0].set_xlabel("t [s]")
    axes[0].set_ylabel("tau [N m]")
    axes[0].legend(fontsize=8)
    for lg, name in ((log_nom, "nominal"), (log_id, "identified"), (log_true, "true")):
        err = np.linalg.norm(lg.q - validate.sample(lg.t)[0], axis=1)
        axes[1].plot(lg.t, err, label=name)
    axes[1].set_title("computed torque: |q_d - q|")
    axes[1].set_xlabel("t [s]")
    axes[1].set_ylabel("[rad]")
    axes[1].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(OUT, "18_identification.png"), dpi=100)
    plt.close(fig)
    print(f"  plot: {os.path.join(OUT, '18_identification.png')}")
except ImportError:
    pass
