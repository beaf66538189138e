"""Benchmark group ``optimize`` (issue 18): ``armkit.optimize.ddp`` against Crocoddyl's box-FDDP on the same
problem, side by side, and the MPC update time against its real-time budget.

The problem (``reach_problem``): example-robot-data's Panda (fingers locked) reaching a tool pose 0.47 m away
in 1 s, 100 knots of 10 ms, the effort limits as torque bounds; running costs tool position (10), tool
orientation (1), joint-state regularisation (1, weights 1e-2 on q and 1e-1 on qd), control regularisation
about the initial gravity torque (1e-3) and a joint-limit barrier (1e3); terminal costs position (1e4),
orientation (1e3), state (10), barrier (1e3).

Crocoddyl's side is the same problem written with Crocoddyl's classes and solved by its
``SolverBoxFDDP``. The installed Crocoddyl wheel (3.2.1) was built against an older Pinocchio than the one
installed (4.1): its own multibody models then compute wrong accelerations and crash in the frame costs, so
its action model here is a ``DifferentialActionModelAbstract`` written in Python on Pinocchio's Python
functions (``aba``, ``computeABADerivatives``, ``framesForwardKinematics``, ``computeFrameJacobian``,
``log3``/``Jlog3``) over a Euclidean ``StateVector``; the solver, its integrator and the costs' bookkeeping are
Crocoddyl's. Its solve times therefore include Python callbacks and are not Crocoddyl's native speed.
"""

import os
import time

import numpy as np

from armkit.bench.common import Table

#: The reach: the Panda's ready pose, the tool displacement (m, world) and the rotation applied to it.
Q0 = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
DISPLACEMENT = np.array([0.25, 0.3, -0.25])
RPY = (0.6, -0.4, 0.8)
HORIZON, DT = 100, 0.01
TIP = "panda_hand_tcp"
W_POS, W_ROT, W_X, W_U, W_LIM = (10.0, 1e4), (1.0, 1e3), (1.0, 10.0), 1e-3, 1e3
X_WEIGHTS = np.r_[np.full(7, 1e-2), np.full(7, 1e-1)]


def panda_path():
    """example-robot-data's stock ``panda.urdf``."""
    import example_robot_data as erd

    rel = "panda_description/urdf/panda.urdf"
    return os.path.join(erd.getModelPath(rel), rel)


def pin_panda(path):
    """Pinocchio's Panda from the URDF at `path` with both finger joints locked at 0."""
    import pinocchio as pin

    full = pin.buildModelFromUrdf(path)
    fingers = [full.getJointId(n) for n in full.names if "finger" in n]
    return pin.buildReducedModel(full, fingers, pin.neutral(full))


def reach_target(model):
    """The target ``(position (3,), rotation (3, 3))`` of the reach, from the tool pose of the Pinocchio
    `model` at `Q0`."""
    import pinocchio as pin

    data = model.createData()
    pin.framesForwardKinematics(model, data, Q0)
    m0 = data.oMf[model.getFrameId(TIP)]
    return m0.translation + DISPLACEMENT, pin.utils.rpyToMatrix(*RPY) @ m0.rotation


def armkit_costs(model):
    """The reach's cost terms for ``armkit.optimize.ddp`` (targets from `reach_target(model)`)."""
    import pinocchio as pin

    from armkit.optimize import ControlCost, FrameOrientationCost, FramePositionCost, JointLimitCost, StateCost

    p, rot = reach_target(model)
    u_ref = pin.computeGeneralizedGravity(model, model.createData(), Q0)
    return [
        FramePositionCost(TIP, p, weight=W_POS[0], terminal_weight=W_POS[1]),
        FrameOrientationCost(TIP, rot, weight=W_ROT[0], terminal_weight=W_ROT[1]),
        StateCost(Q0, weights=X_WEIGHTS, weight=W_X[0], terminal_weight=W_X[1]),
        ControlCost(reference=u_ref, weight=W_U),
        JointLimitCost(weight=W_LIM, terminal_weight=W_LIM),
    ]


def mpc_costs(model):
    """The reach's cost terms (targets from the Pinocchio `model`) for ``armkit.control.MPC``: the running tool terms 100x heavier than in
    `armkit_costs` and the state term on the velocities only, so that a plan that reaches only at the end
    of its (receding) horizon is not optimal and nothing pulls the tool back towards `Q0`."""
    import pinocchio as pin

    from armkit.optimize import ControlCost, FrameOrientationCost, FramePositionCost, JointLimitCost, StateCost

    p, rot = reach_target(model)
    u_ref = pin.computeGeneralizedGravity(model, model.createData(), Q0)
    return [
        FramePositionCost(TIP, p, weight=100 * W_POS[0], terminal_weight=W_POS[1]),
        FrameOrientationCost(TIP, rot, weight=100 * W_ROT[0], terminal_weight=W_ROT[1]),
        StateCost(Q0, weights=np.r_[np.zeros(7), X_WEIGHTS[7:]], weight=W_X[0], terminal_weight=W_X[1]),
        ControlCost(reference=u_ref, weight=W_U),
        JointLimitCost(weight=W_LIM, terminal_weight=W_LIM),
    ]


def crocoddyl_problem(model):
    """The reach as a Crocoddyl ``ShootingProblem`` (see the module docs for the action model)."""
    import crocoddyl
    import pinocchio as pin

    p_ref, r_ref = reach_target(model)
    fid = model.getFrameId(TIP)
    nv = model.nv
    u_ref = pin.computeGeneralizedGravity(model, model.createData(), Q0)
    x_ref = np.r_[Q0, np.zeros(nv)]
    lo, hi = model.lowerPositionLimit, model.upperPositionLimit

    class Reach(crocoddyl.DifferentialActionModelAbstract):
        """Forward dynamics (Pinocchio's ABA) and the reach's costs, running or terminal."""

        def __init__(self, terminal):
            crocoddyl.DifferentialActionModelAbstract.__init__(self, crocoddyl.StateVector(2 * nv), nv, 0)
            self.terminal = terminal
            self.pd = model.createData()
            self.u_lb, self.u_ub = -model.effortLimit, model.effortLimit

        def weights(self):
            k = 1 if self.terminal else 0
            return W_POS[k], W_ROT[k], W_X[k], 0.0 if self.terminal else W_U, W_LIM

        def residuals(self, x):
            q = x[:nv]
            pin.framesForwardKinematics(model, self.pd, q)
            m = self.pd.oMf[fid]
            r_rot = pin.log3(r_ref.T @ m.rotation)
            viol = q - np.clip(q, lo, hi)
            return m, m.translation - p_ref, r_rot, x - x_ref, viol

        def calc(self, data, x, u=None):
            wp, wr, wx, wu, wl = self.weights()
            _, rp, rr, rx, viol = self.residuals(x)
            cost = 0.5 * (wp * rp @ rp + wr * rr @ rr + wx * rx @ (X_WEIGHTS * rx) + wl * viol @ viol)
            if u is not None and not self.terminal:
                du = u - u_ref
                cost += 0.5 * wu * du @ du
                data.xout[:] = pin.aba(model, self.pd, x[:nv], x[nv:], u)
            data.cost = cost

        def calcDiff(self, data, x, u=None):
            wp, wr, wx, wu, wl = self.weights()
            m, rp, rr, rx, viol = self.residuals(x)
            q = x[:nv]
            jw = pin.computeFrameJacobian(model, self.pd, q, fid, pin.LOCAL_WORLD_ALIGNED)[:3]
            jl = pin.computeFrameJacobian(model, self.pd, q, fid, pin.LOCAL)[3:]
            jr = pin.Jlog3(r_ref.T @ m.rotation) @ jl
            lx = wx * X_WEIGHTS * rx
            lx[:nv] += wp * jw.T @ rp + wr * jr.T @ rr + wl * viol
            lxx = np.diag(wx * X_WEIGHTS)
            lxx[:nv, :nv] += wp * jw.T @ jw + wr * jr.T @ jr + wl * np.diag((viol != 0).astype(float))
            data.Lx[:] = lx
            data.Lxx[:, :] = lxx
            if u is not None and not self.terminal:
                data.Lu[:] = wu * (u - u_ref)
                data.Luu[:, :] = wu * np.eye(nv)
                pin.computeABADerivatives(model, self.pd, q, x[nv:], u)
                data.Fx[:, :nv] = self.pd.ddq_dq
                data.Fx[:, nv:] = self.pd.ddq_dv
                minv = np.triu(self.pd.Minv) + np.triu(self.pd.Minv, 1).T
                data.Fu[:, :] = minv

    running = crocoddyl.IntegratedActionModelEuler(Reach(False), DT)
    terminal = crocoddyl.IntegratedActionModelEuler(Reach(True), 0.0)
    return crocoddyl.ShootingProblem(x_ref, [running] * HORIZON, terminal)


def crocoddyl_solve(problem, model, iterations=200):
    """Crocoddyl's box-FDDP on `problem` (of the Pinocchio `model`) from the static guess (the state at rest,
    the gravity torque at `Q0`), at most `iterations` iterations."""
    import crocoddyl
    import pinocchio as pin

    solver = crocoddyl.SolverBoxFDDP(problem)
    x0 = np.r_[Q0, np.zeros(model.nv)]
    u0 = pin.computeGeneralizedGravity(model, model.createData(), Q0)
    solver.solve([x0] * (HORIZON + 1), [u0] * HORIZON, iterations, False)
    return solver


def optimize_cases(ctx):
    """Section ``optimize``: the reach solved by ``armkit.optimize.ddp`` and by Crocoddyl's box-FDDP, one
    process, medians of ``ctx["repeat"]`` solves (cost, iterations, solve time from Python)."""
    import armkit
    from armkit.optimize import ddp

    path = panda_path()
    robot = armkit.Robot.from_urdf(path, tip=TIP)
    model = pin_panda(path)
    costs = armkit_costs(model)
    problem = crocoddyl_problem(model)
    repeat = 1 if ctx.get("quick") else ctx["repeat"]
    rows = []
    times_a, times_c = [], []
    for _ in range(repeat):
        t0 = time.perf_counter()
        res = ddp(robot, Q0, np.zeros(7), HORIZON, DT, costs, iterations=200)
        times_a.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        solver = crocoddyl_solve(problem, model)
        times_c.append(time.perf_counter() - t0)
    ta, tc = 1e3 * float(np.median(times_a)), 1e3 * float(np.median(times_c))
    rows.append(dict(solver="armkit ddp", cost=f"{res.cost:.6f}", iters=res.iterations, ms=ta, x=None))
    rows.append(dict(solver="crocoddyl BoxFDDP*", cost=f"{solver.cost:.6f}", iters=solver.iter, ms=tc, x=tc / ta))
    note = (f"Panda reach, {HORIZON} knots of {DT * 1e3:.0f} ms, effort limits; median of {repeat} solves; "
            "x = Crocoddyl time / armkit time; *Crocoddyl's action model in Python (see the module docs)")
    tables = [Table("DDP: Panda reach to a tool pose", note,
                    [("solver", "solver", 20, "s"), ("cost", "cost", 12, "s"), ("iters", "iters", 6, "d"),
                     ("ms", "solve", 14, "ms"), ("x", "ratio", 8, "x")], rows)]
    return tables + [mpc_table(robot, model, 0.3 if ctx.get("quick") else 1.5)]


def mpc_table(robot, model, duration):
    """The MPC update time (1 DDP iteration, warm-started, 100 knots) against its real-time budget, on the
    armkit `robot` (costs from the Pinocchio `model`), in
    `armkit.Simulation` at 1 kHz with the MPC re-solving at 100 Hz for `duration` seconds."""
    from armkit.control import MPC

    rows = []
    import armkit

    for rate, iterations in [(100.0, 1), (50.0, 2)]:
        mpc = MPC(robot, costs=mpc_costs(model), horizon=HORIZON, dt=DT, iterations=iterations, rate=rate)
        sim = armkit.Simulation(robot, dt=1e-3, damping=0.0, friction=0.0, limits=False, saturate=True)
        sim.run(duration, controller=mpc, q0=Q0)
        st = mpc.solve_stats
        # the run's first solve (first_iterations from the static guess) is in both figures: it is the max
        rows.append(dict(what=f"{rate:.0f} Hz, {iterations} it", mean=1e3 * st["mean"], max=1e3 * st["max"],
                         budget=1e3 / rate, x=(1.0 / rate) / st["mean"] if st["mean"] > 0 else None))
    return Table("MPC update in the loop", "ms per update (mean; max = the run's first, 50-iteration solve); "
                 "x = budget / mean (> 1: faster than real time)",
                 [("what", "rate, iterations", 18, "s"), ("mean", "mean", 12, "ms"), ("max", "max", 12, "ms"),
                  ("budget", "budget", 12, "ms"), ("x", "x", 8, "x")], rows)
