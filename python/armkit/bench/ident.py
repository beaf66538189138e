"""Benchmark group ``ident`` (issue 17): the joint-torque regressor against Pinocchio's and against one
RNEA, and `armkit.identification.identify` on 10 s of 1 kHz data."""

import copy
import statistics
import timeit

import numpy as np

from armkit import identification as ident
from armkit.bench.common import Case, Table, load_native, per_call_us


def _synthetic_log(robot, duration, seed=0):
    """A log of `robot` with friction (the "truth") along an excitation trajectory at 1 kHz: exact torques
    plus 0.5 N m noise, positions plus 1e-5 rad noise.

    Parameters
    ----------
    robot : Robot
        The nominal model (the truth adds viscous 0.5 and Coulomb 0.8 friction on every joint).
    duration : float
        Seconds of data.
    seed : int
        The excitation's and the noise's seed.
    """
    traj = ident.excitation_trajectory(robot, duration=duration, seed=seed, iterations=5)
    t = np.arange(int(round(traj.duration * 1000.0)) + 1) * 1e-3
    q, qd, qdd = traj.sample(t)
    truth = copy.copy(robot)
    truth.damping = np.full(robot.nq, 0.5)
    truth.friction = np.full(robot.nq, 0.8)
    tau = ident.predict(truth, q, qd, qdd)
    rng = np.random.default_rng(seed)
    return t, q + 1e-5 * rng.standard_normal(q.shape), tau + 0.5 * rng.standard_normal(tau.shape)


def ident_cases(ctx):
    """Section ``ident``: ``robot.regressor`` (inertial columns only, as Pinocchio's) against
    ``pin.computeJointTorqueRegressor`` per call and batched; the regressor-to-RNEA time ratio natively
    (criterion's ``ROBOT/regressor`` and ``ROBOT/rnea`` from ``cargo bench -p armkit --bench
    identification``, Pinocchio's C++ figures when present; issue 17's goal: at most 3x) and from Python;
    and ``identify`` on 10 s of 1 kHz data of the 7-DoF Panda (issue 17's goal: under 1 s). `ctx` is the
    run's context (``ctx["arms"]``, ``ctx["repeat"]``, ``ctx["quick"]``)."""
    import pinocchio as pin

    cases = []
    native_ak, native_pin = load_native()
    ratios = []
    for arm in ctx["arms"]:
        m, d, r = arm.pin_model, arm.pin_data, arm.robot
        Q, QD, QDD = arm.q, arm.qd, arm.qdd
        env = dict(r=r, m=m, d=d, q=Q[0], qd=QD[0], qdd=QDD[0], reg=pin.computeJointTorqueRegressor, rnea=pin.rnea)

        def loop(_, m=m, d=d, Q=Q, QD=QD, QDD=QDD):
            for x in zip(Q, QD, QDD):
                pin.computeJointTorqueRegressor(m, d, *x)

        cases.append(Case(arm.name, "regressor", "r.regressor(q, qd, qdd)", "reg(m, d, q, qd, qdd)", env,
                          armkit_batch=lambda _, r=r, Q=Q, QD=QD, QDD=QDD: r.regressor(Q, QD, QDD),
                          pin_batch=loop, native=(("regressor",), "computeJointTorqueRegressor"),
                          notes=["regressor: armkit returns a fresh (nq, 10 nb) array (a batch (n, nq, 10 nb)); "
                                 "Pinocchio fills its data's matrix"]))
        number = 20 if ctx["quick"] else None
        reg_py = per_call_us("r.regressor(q, qd, qdd)", env, ctx["repeat"], number=number)
        rnea_py = per_call_us("r.inverse_dynamics(q, qd, qdd)", env, ctx["repeat"], number=number)
        ak, pn = native_ak.get(arm.name, {}), native_pin.get(arm.name, {})
        ratios.append(dict(robot=arm.name, py_reg=reg_py, py_rnea=rnea_py, py_x=reg_py / rnea_py,
                           ak_reg=ak.get("regressor"), ak_rnea=ak.get("rnea"),
                           ak_x=ak["regressor"] / ak["rnea"] if "regressor" in ak and "rnea" in ak else None,
                           pin_reg=pn.get("computeJointTorqueRegressor"), pin_rnea=pn.get("rnea"),
                           pin_x=(pn["computeJointTorqueRegressor"] / pn["rnea"]
                                  if "computeJointTorqueRegressor" in pn and "rnea" in pn else None)))
    tables = [Table("regressor / RNEA", "time of one regressor over one RNEA (issue 17: <= 3x natively); native "
                    "armkit from criterion (target/criterion), native Pinocchio from its C++ JSON",
                    [("robot", "robot", 6, "s"), ("ak_reg", "native ak reg", 13, "us"),
                     ("ak_rnea", "native ak rnea", 14, "us"), ("ak_x", "ak reg/rnea", 11, "x"),
                     ("pin_reg", "native pin reg", 14, "us"), ("pin_rnea", "native pin rnea", 15, "us"),
                     ("pin_x", "pin reg/rnea", 12, "x"), ("py_reg", "py ak reg", 11, "us"),
                     ("py_rnea", "py ak rnea", 11, "us"), ("py_x", "py reg/rnea", 11, "x")], ratios)]
    panda = next(a for a in ctx["arms"] if a.name == "panda").robot
    duration = 2.0 if ctx["quick"] else 10.0
    t, q, tau = _synthetic_log(panda, duration)
    ident.identify(panda, t=t, q=q, tau=tau)  # warm-up
    times = []
    for _ in range(ctx["repeat"]):
        t0 = timeit.default_timer()
        res = ident.identify(panda, t=t, q=q, tau=tau)
        times.append(timeit.default_timer() - t0)
    tables.append(Table("identify", f"ident.identify(panda, t, q, tau) on {duration:g} s of 1 kHz data, 7 joints, "
                        "friction and consistent=True (the defaults); issue 17: under 1 s",
                        [("robot", "robot", 6, "s"), ("samples", "samples", 8, "d"), ("base", "base params", 11, "d"),
                         ("median_ms", "median", 12, "ms"), ("min_ms", "min", 12, "ms")],
                        [dict(robot="panda", samples=len(t), base=len(res.names),
                              median_ms=1e3 * statistics.median(times), min_ms=1e3 * min(times))]))
    return cases + tables
