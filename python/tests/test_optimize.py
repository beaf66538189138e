"""Issue 18: control-limited DDP (`armkit.optimize.ddp`) against Crocoddyl's box-FDDP on the same problem
(example-robot-data's stock Panda reaching a tool pose in 1 s, 100 knots of 10 ms, its effort limits),
the Python contract of `ddp` and its cost terms, and `armkit.control.MPC` in the simulator.

Crocoddyl's side is written with Crocoddyl's own classes (its box-FDDP solver, Euler integrator and
shooting problem) over an action model on Pinocchio's Python functions (see armkit.bench.optimize: the
installed Crocoddyl wheel's compiled multibody models disagree with the installed Pinocchio), so the two
costs are computed independently, term by term, and must agree exactly on the same trajectory.
"""

import pickle

import numpy as np
import pytest

import armkit
from armkit.control import MPC
from armkit.optimize import (
    ControlCost,
    DDPResult,
    FrameOrientationCost,
    FramePositionCost,
    JointLimitCost,
    StateCost,
    ddp,
)
from conftest import require

pin = require("pinocchio")
crocoddyl = require("crocoddyl")
require("example_robot_data")

from armkit.bench import optimize as reach  # noqa: E402


@pytest.fixture(scope="module")
def panda():
    path = reach.panda_path()
    return armkit.Robot.from_urdf(path, tip=reach.TIP), reach.pin_panda(path)


@pytest.fixture(scope="module")
def solved(panda):
    robot, model = panda
    costs = reach.armkit_costs(model)
    res = ddp(robot, reach.Q0, np.zeros(7), reach.HORIZON, reach.DT, costs, iterations=200)
    return robot, model, costs, res


def test_ddp_cost_and_dynamics_equal_crocoddyls_on_the_same_trajectory(solved):
    robot, model, costs, res = solved
    problem = reach.crocoddyl_problem(model)
    # the same controls rolled out by Crocoddyl's integrator over Pinocchio's ABA: the same states
    xs = np.array(problem.rollout(list(res.tau)))
    assert np.abs(xs - res.states).max() < 1e-9
    # and Crocoddyl's cost of that trajectory is ours
    assert abs(problem.calc(list(res.states), list(res.tau)) - res.cost) < 1e-10 * res.cost


def test_ddp_reaches_crocoddyls_cost_and_is_stationary_for_it(solved):
    robot, model, costs, res = solved
    assert res.reason == "converged", res.reason
    assert np.all(np.diff(res.costs) <= 1e-12), "the cost never rises"
    limits = np.asarray(robot.effort_limits)
    assert np.all(np.abs(res.tau) <= limits + 1e-12)
    problem = reach.crocoddyl_problem(model)
    # from the same static guess, Crocoddyl's box-FDDP ends no lower than 1 % below our cost
    solver = reach.crocoddyl_solve(problem, model)
    assert res.cost <= 1.01 * solver.cost, (res.cost, solver.cost)
    # started at our solution, Crocoddyl finds nothing to improve (a first-order stationary point)
    again = crocoddyl.SolverBoxFDDP(problem)
    again.solve(list(res.states), list(res.tau), 20, True)
    assert again.cost >= res.cost * (1 - 1e-6), (again.cost, res.cost)
    # and our tool ends at the target
    p_target, r_target = reach.reach_target(model)
    pose = robot.fk(res.q[-1], reach.TIP)
    assert np.linalg.norm(pose[:3, 3] - p_target) < 5e-3
    assert np.linalg.norm(pin.log3(r_target.T @ pose[:3, :3])) < 2e-2


def test_ddp_warm_start_and_result_contract(solved):
    robot, model, costs, res = solved
    assert isinstance(res, DDPResult)
    t = reach.HORIZON
    assert res.q.shape == (t + 1, 7) and res.qd.shape == (t + 1, 7) and res.tau.shape == (t, 7)
    assert res.gains.shape == (t, 7, 14) and res.t[-1] == pytest.approx(t * reach.DT)
    assert res.costs[0] > res.costs[-1] == res.cost
    np.testing.assert_array_equal(res.q[0], reach.Q0)
    # warm-started from its own solution it is converged at once, with the same plan
    again = ddp(robot, reach.Q0, np.zeros(7), t, reach.DT, costs, iterations=5, warm_start=res)
    assert again.iterations <= 1 and again.cost <= res.cost * (1 + 1e-9)
    np.testing.assert_allclose(again.tau, res.tau, atol=1e-6)
    # an open-loop torque guess is rolled out from x0
    open_loop = ddp(robot, reach.Q0, np.zeros(7), t, reach.DT, costs, iterations=0, warm_start=res.tau)
    np.testing.assert_allclose(open_loop.q, res.q, atol=1e-9)
    assert open_loop.reason == "max_iterations" and open_loop.iterations == 0


def test_ddp_unbounded_is_a_stationary_point_of_the_rolled_out_cost():
    robot = armkit.models.load("planar2r")
    q0 = np.array([0.3, -0.4])
    costs = [FramePositionCost(None, [0.6, 0.9, 0.0], weight=1.0, terminal_weight=100.0),
             StateCost(q0, weights=0.1), ControlCost(weights=1e-2)]
    res = ddp(robot, q0, np.zeros(2), 30, 0.02, costs, tau_limits=False, iterations=500, tolerance=1e-14)
    assert res.converged

    def total(u):
        return ddp(robot, q0, np.zeros(2), 30, 0.02, costs, tau_limits=False, iterations=0,
                   warm_start=u.reshape(30, 2)).cost

    u, h = res.tau.ravel(), 1e-5
    grad = np.array([(total(u + h * e) - total(u - h * e)) / (2 * h) for e in np.eye(u.size)])
    first = ddp(robot, q0, np.zeros(2), 30, 0.02, costs, tau_limits=False, iterations=0)
    u0 = first.tau.ravel()
    grad0 = np.array([(total(u0 + h * e) - total(u0 - h * e)) / (2 * h) for e in np.eye(u.size)])
    assert np.abs(grad).max() < 1e-6 * np.abs(grad0).max()


def test_ddp_rejects_bad_input(panda):
    robot, _ = panda
    q0, z = reach.Q0, np.zeros(7)
    good = [StateCost(q0)]
    with pytest.raises(armkit.NonFiniteError):
        ddp(robot, np.full(7, np.nan), z, 10, 0.01, good)
    with pytest.raises(armkit.ShapeError):
        ddp(robot, q0[:3], z, 10, 0.01, good)
    with pytest.raises(armkit.ArmkitError, match="horizon"):
        ddp(robot, q0, z, 0, 0.01, good)
    with pytest.raises(armkit.ArmkitError, match="dt"):
        ddp(robot, q0, z, 10, -0.01, good)
    with pytest.raises(armkit.UnknownNameError):
        ddp(robot, q0, z, 10, 0.01, [FramePositionCost("no_such_frame", [0, 0, 0])])
    with pytest.raises(TypeError, match="cost"):
        ddp(robot, q0, z, 10, 0.01, ["state"])
    with pytest.raises(armkit.ArmkitError, match="at least one"):
        ddp(robot, q0, z, 10, 0.01, [])
    with pytest.raises(armkit.ArmkitError, match="rotation"):
        ddp(robot, q0, z, 10, 0.01, [FrameOrientationCost(reach.TIP, 2 * np.eye(3))])
    with pytest.raises(armkit.ArmkitError, match=">= 0"):
        ddp(robot, q0, z, 10, 0.01, [StateCost(q0, weights=-1.0)])
    with pytest.raises(armkit.ShapeError):
        ddp(robot, q0, z, 10, 0.01, [JointLimitCost(lower=np.zeros(3))])
    with pytest.raises(armkit.ShapeError):
        ddp(robot, q0, z, 10, 0.01, good, tau_limits=np.ones(3))
    with pytest.raises(armkit.ShapeError):
        ddp(robot, q0, z, 10, 0.01, good, warm_start=np.zeros((9, 7)))
    with pytest.raises(armkit.ArmkitError, match="diverged"):
        ddp(robot, q0, z, 10, 0.01, good, tau_limits=False, warm_start=np.full((10, 7), 1e200))
    # Negative counts are an ArmkitError naming the count (pyo3's usize conversion raised OverflowError).
    with pytest.raises(armkit.ArmkitError, match="horizon must be >= 0"):
        ddp(robot, q0, z, -5, 0.01, good)
    with pytest.raises(armkit.ArmkitError, match="iterations must be >= 0"):
        ddp(robot, q0, z, 10, 0.01, good, iterations=-1)
    for kw in (dict(horizon=-5), dict(iterations=-1), dict(first_iterations=-2)):
        args = dict(horizon=10, iterations=1) | kw
        with pytest.raises(armkit.ArmkitError, match=f"{next(iter(kw))} must be >= 0"):
            armkit.control.MPC(robot, good, args.pop("horizon"), 0.01, **args)


def test_mpc_reaches_the_pose_within_torque_limits_computed_torque_would_violate(panda):
    robot, model = panda
    costs = reach.mpc_costs(model)
    limits = np.asarray(robot.effort_limits)
    mpc = MPC(robot, costs=costs, horizon=reach.HORIZON, dt=reach.DT, iterations=1, rate=100.0)
    sim = armkit.Simulation(robot, dt=1e-3, damping=0.0, friction=0.0, limits=False, saturate=True)
    log = sim.run(1.5, controller=mpc, q0=reach.Q0)
    stats = mpc.solve_stats
    assert stats["solves"] == pytest.approx(150, abs=2)
    # the commanded torques never exceed the limits (nothing was saturated) ...
    assert np.all(np.abs(log.tau_cmd) <= limits + 1e-9)
    assert np.all(log.saturation_count == 0)
    # ... and the tool settles at the target (to 6 mm / 0.02 rad here: the cost's compromise between the
    # position, orientation and joint-limit terms; the one-shot solve ends within the same bounds)
    p_target, r_target = reach.reach_target(model)
    pose = robot.fk(sim.q, reach.TIP)
    assert np.linalg.norm(pose[:3, 3] - p_target) < 1e-2
    assert np.linalg.norm(pin.log3(r_target.T @ pose[:3, :3])) < 5e-2
    # the MPC drives its torques into the limits: computed torque moving the arm as fast (a quintic to the
    # same final configuration in the time the MPC took to bring the tool within 2 cm) needs more
    err = np.linalg.norm(log.ee_pose[:, :3, 3] - p_target, axis=1)
    duration = log.t[np.argmax(err < 2e-2)]
    assert 0.1 < duration < 1.0 and np.any(np.isclose(np.abs(log.tau_cmd).max(axis=0), limits))
    q1 = sim.q
    s = np.linspace(0.0, 1.0, 1001)[:, None]
    shape = 10 * s**3 - 15 * s**4 + 6 * s**5
    dshape, ddshape = (30 * s**2 - 60 * s**3 + 30 * s**4) / duration, (60 * s - 180 * s**2 + 120 * s**3) / duration**2
    dq = q1 - reach.Q0
    tau = robot.inverse_dynamics(reach.Q0 + shape * dq, dshape * dq, ddshape * dq)
    assert np.any(np.abs(tau).max(axis=0) > limits), np.abs(tau).max(axis=0) / limits
    # the MPC pickles into an independent controller that plans the same first torque
    again = pickle.loads(pickle.dumps(mpc))
    assert type(again) is MPC
    fresh = MPC(robot, costs=costs, horizon=reach.HORIZON, dt=reach.DT)
    np.testing.assert_allclose(again(0.0, reach.Q0, np.zeros(7)), fresh(0.0, reach.Q0, np.zeros(7)), atol=1e-9)
    with pytest.raises(armkit.ArmkitError, match="rate"):
        MPC(robot, costs=costs, horizon=10, dt=0.01, rate=0.0)
