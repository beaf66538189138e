"""The Python contract of armkit.Simulation: shapes and dtypes of the Log, step/reset/settable state,
callable controllers and disturbances, batches identical to single runs, and every failure as a clear
SimulationError (time, step, joint) with the log so far and the callback's exception as __cause__."""

import pickle

import numpy as np
import pytest

import armkit
from armkit.sim import ContactPoint, ForceTorqueSensor, Log, Plane, Pulse, WrenchFunction


@pytest.fixture(scope="module")
def panda():
    return armkit.models.load("panda")


def passive(robot, **kw):
    args = dict(dt=1e-3, integrator="rk4", damping=0.0, friction=0.0, limits=False, saturate=False)
    args.update(kw)
    return armkit.Simulation(robot, **args)


def pd(q_ref, kp=50.0, kd=5.0):
    def law(t, q, qd, sensors):
        return kp * (q_ref - q) - kd * qd

    return law


def test_log_shapes_and_pickling(panda):
    sim = armkit.Simulation(panda)
    log = sim.run(0.05, controller=pd(panda.neutral()), q0=panda.neutral(), record_every=2)
    n, nq = 25, panda.nq
    assert isinstance(log, Log) and len(log) == n
    for name, shape in [("t", (n,)), ("q", (n, nq)), ("qd", (n, nq)), ("qdd", (n, nq)), ("tau_cmd", (n, nq)),
                        ("tau", (n, nq)), ("ee_pose", (n, 4, 4)), ("ee_twist", (n, 6)),
                        ("contact_wrench", (n, 6)), ("ft", (n, 6)), ("energy", (n,)), ("reference", (n, 0)),
                        ("error", (n, 0))]:
        a = getattr(log, name)
        assert a.shape == shape and a.dtype == np.float64, name
    for name in ["saturation_count", "limit_count", "velocity_count"]:
        assert getattr(log, name).shape == (nq,)
    np.testing.assert_allclose(np.diff(log.t), 2e-3, atol=1e-12)
    back = pickle.loads(pickle.dumps(log))
    np.testing.assert_array_equal(back.q, log.q)
    assert sim.last_log is not None


def test_log_derived_quantities_match_the_robot(panda):
    sim = passive(panda)
    rng = np.random.default_rng(0)
    log = sim.run(0.02, q0=rng.uniform(-1, 1, 7), qd0=rng.uniform(-1, 1, 7))
    np.testing.assert_allclose(log.ee_pose, panda.fk(log.q), atol=1e-12)
    twist = np.einsum("nij,nj->ni", panda.jacobian(log.q), log.qd)
    np.testing.assert_allclose(log.ee_twist, twist, atol=1e-10)
    ke = 0.5 * np.einsum("ni,nij,nj->n", log.qd, panda.mass_matrix(log.q), log.qd)
    # the log's energy is T + V, T from the mass matrix here, V from the centre of mass (issue 16 item 12)
    np.testing.assert_allclose(log.energy, ke + panda.potential_energy(log.q), rtol=0, atol=1e-12 * ke.max() + 1e-12)
    # RK4 at 1 ms keeps it: the drift is relative to the kinetic energy (the potential has an arbitrary origin)
    assert np.ptp(log.energy) < 3e-11 * ke.max()  # measured 2.6e-12
    # the accelerations are the forward dynamics of the recorded state and torque
    np.testing.assert_allclose(log.qdd, panda.forward_dynamics(log.q, log.qd, log.tau), atol=1e-9)


def test_step_reset_and_settable_state(panda):
    sim = passive(panda, integrator="semi_implicit_euler")
    q0 = panda.neutral() + 0.1
    sim.reset(q0)
    assert sim.t == 0.0 and np.array_equal(sim.q, q0) and np.all(sim.qd == 0)
    tau = np.linspace(-1, 1, 7)
    qdd = panda.forward_dynamics(q0, np.zeros(7), tau)
    sim.step(tau)
    # semi-implicit Euler: qd = dt qdd, q = q0 + dt qd
    np.testing.assert_allclose(sim.qd, 1e-3 * qdd, atol=1e-12)
    np.testing.assert_allclose(sim.q, q0 + 1e-6 * qdd, atol=1e-12)
    assert abs(sim.t - 1e-3) < 1e-15 and sim.steps == 1
    sim.q = q0
    sim.qd = np.zeros(7)
    sim.t = 2.0
    assert sim.t == 2.0
    log = sim.run(0.003)
    np.testing.assert_allclose(log.t, [2.0, 2.001, 2.002])


def test_a_run_equals_the_same_steps_by_hand(panda):
    law = pd(panda.neutral())
    a = passive(panda)
    q0 = panda.neutral() + 0.2
    log = a.run(0.02, controller=law, q0=q0)
    b = passive(panda)
    b.reset(q0)
    for _ in range(20):
        b.step(law(b.t, b.q, b.qd, {}))
    np.testing.assert_array_equal(a.q, b.q)
    np.testing.assert_array_equal(log.tau[-1], b.tau)


def test_saturation_and_limits_are_counted(panda):
    sim = armkit.Simulation(panda, integrator="rk4", damping=0.0, friction=0.0)
    effort = panda.effort_limits
    log = sim.run(2.0, controller=lambda t, q, qd, s: np.full(7, 1e3), q0=panda.neutral())
    assert np.all(log.saturation_count == 2000)
    np.testing.assert_allclose(log.tau, np.broadcast_to(effort, log.tau.shape))
    assert np.all(log.tau_cmd == 1e3)
    # every joint is pushed beyond its upper limit and comes to rest where the limit spring
    # H_kk w^2 (q - upper) balances effort - gravity (w = 1 / limit_time_constant = 50 / s)
    q, upper = sim.q, panda.upper
    assert np.all(q > upper) and np.all(log.limit_count > 1000)
    assert np.abs(sim.qd).max() < 1e-6
    h = np.diag(panda.mass_matrix(q))
    expected = (effort - panda.gravity_torques(q)) / (h * 50.0**2)
    np.testing.assert_allclose(q - upper, expected, rtol=1e-6)


def test_a_pulse_and_a_wrench_function_push_the_robot(panda):
    push = [0.0, 0.0, -40.0, 0.0, 0.0, 0.0]
    base = passive(panda)
    free = base.run(0.2, q0=panda.neutral())
    for dist in [Pulse(None, push, 0.05, 0.1), WrenchFunction(None, lambda t: np.array(push) * (0.05 <= t < 0.1))]:
        sim = passive(panda, disturbances=[dist])
        log = sim.run(0.2, q0=panda.neutral())
        np.testing.assert_array_equal(log.q[:51], free.q[:51])
        assert np.abs(log.q[-1] - free.q[-1]).max() > 1e-3
    # the pulse is J^T F on the torques: qdd jumps by H^-1 J^T F at its start
    sim = passive(panda, disturbances=[Pulse(None, push, 0.0, 1.0)])
    log = sim.run(0.001, q0=panda.neutral())
    q = panda.neutral()
    expected = panda.forward_dynamics(q, np.zeros(7), panda.jacobian(q).T @ np.array(push))
    np.testing.assert_allclose(log.qdd[0], expected, atol=1e-9)


def test_contact_and_sensor_from_python(panda):
    q = panda.neutral()
    z = panda.fk(q)[2, 3]
    table = Plane([0, 0, z + 0.01], [0, 0, 1], 1e4, 5.0, 0.5)
    sim = passive(panda, contacts=[table], contact_frames=[ContactPoint(None, (0, 0, 0), 0.0)],
                  sensor=ForceTorqueSensor(None))
    log = sim.run(0.01, q0=q)
    assert log.contact_wrench[0, 2] == pytest.approx(1e4 * 0.01, rel=1e-9)
    T = log.ee_pose[0]
    # the sensor on the ee frame: the world wrench at its origin, rotated into its axes
    world_from_sensor_axes = np.eye(4)
    world_from_sensor_axes[:3, :3] = T[:3, :3]
    ft = armkit.spatial.transform_wrench(np.linalg.inv(world_from_sensor_axes), log.contact_wrench[0])
    np.testing.assert_allclose(log.ft[0], ft, atol=1e-9)


def test_a_state_log_keeps_the_full_logs_states(panda):
    rng = np.random.default_rng(2)
    q0 = rng.uniform(-1, 1, (3, 7))
    law = pd(panda.neutral())
    full = passive(panda).run(0.05, controller=law, q0=q0[0], record_every=2)
    state = passive(panda).run(0.05, controller=law, q0=q0[0], record_every=2, record="state")
    assert len(state) == len(full) == 25
    assert sorted(state.keys()) == sorted(["t", "phase", "q", "qd", "saturation_count", "limit_count",
                                          "velocity_count"])
    for name in ["t", "q", "qd", "limit_count"]:
        np.testing.assert_array_equal(getattr(state, name), getattr(full, name))
    batch = passive(panda).run_batch(0.05, q0=q0, record="state")
    one = passive(panda).run_batch(0.05, q0=q0)
    assert batch.q.shape == (3, 50, 7) and not hasattr(batch, "ee_pose")
    np.testing.assert_array_equal(batch.qd, one.qd)
    with pytest.raises(armkit.ArmkitError, match="record"):
        passive(panda).run(0.01, record="states")
    # a failed run keeps its state rows
    sim = armkit.Simulation(panda, dt=0.05, integrator="euler", limits=False, saturate=False)
    with pytest.raises(armkit.SimulationError, match="diverged") as e:
        sim.run(100.0, controller=pd(panda.neutral(), kp=5e3, kd=0.0), q0=panda.neutral() + 0.1, record="state")
    assert len(e.value.log) > 0 and np.all(np.isfinite(e.value.log.q))


def test_batch_equals_single_runs(panda):
    rng = np.random.default_rng(1)
    q0 = rng.uniform(-1, 1, (4, 7))
    qd0 = rng.uniform(-1, 1, (4, 7))
    law = pd(panda.neutral())
    sim = passive(panda)
    batch = sim.run_batch(0.05, q0=q0, qd0=qd0, controller=law)
    assert batch.q.shape == (4, 50, 7) and batch.ee_pose.shape == (4, 50, 4, 4)
    for i in range(4):
        one = passive(panda).run(0.05, controller=law, q0=q0[i], qd0=qd0[i])
        np.testing.assert_array_equal(batch.q[i], one.q)
        np.testing.assert_array_equal(batch.tau[i], one.tau)
    free = sim.run_batch(0.05, q0=q0, qd0=qd0)
    for i in range(4):
        one = passive(panda).run(0.05, q0=q0[i], qd0=qd0[i])
        np.testing.assert_array_equal(free.q[i], one.q)


def test_a_built_in_controller_runs_in_rust_and_batches_equal_single_runs(panda):
    q_ref = panda.neutral()
    ctrl = armkit.control.PDGravity(panda, kp=50.0, kd=5.0, reference=q_ref)
    rng = np.random.default_rng(2)
    q0 = rng.uniform(-1, 1, (6, 7))
    batch = passive(panda).run_batch(0.1, q0=q0, controller=ctrl)
    for i in range(6):
        one = passive(panda).run(0.1, controller=ctrl, q0=q0[i])
        np.testing.assert_array_equal(batch.q[i], one.q)
    # the same law as a Python callable gives the same run; reference and error are logged
    law = lambda t, q, qd, s: 50.0 * (q_ref - q) - 5.0 * qd + panda.gravity_torques(q)  # noqa: E731
    by_hand = passive(panda).run(0.1, controller=law, q0=q0[0])
    np.testing.assert_allclose(one.q, passive(panda).run(0.1, controller=law, q0=q0[5]).q, atol=1e-12)
    assert by_hand.q.shape == one.q.shape
    assert one.reference.shape[0] == 100 and one.error.shape == (100, 7)
    np.testing.assert_allclose(one.error, q_ref - one.q, atol=1e-12)


# ---- errors ----

def test_bad_arguments_raise_clear_errors(panda):
    with pytest.raises(armkit.ArmkitError, match="dt"):
        armkit.Simulation(panda, dt=-1e-3)
    with pytest.raises(armkit.ArmkitError, match="integrator"):
        armkit.Simulation(panda, integrator="leapfrog")
    with pytest.raises(armkit.UnknownNameError):
        armkit.Simulation(panda, sensor=ForceTorqueSensor("no_such_frame"))
    with pytest.raises(armkit.UnknownNameError):
        armkit.Simulation(panda, contacts=[Plane([0, 0, 0], [0, 0, 1], 1e4)], contact_frames=["nope"])
    with pytest.raises(armkit.ArmkitError, match="normal"):
        armkit.Simulation(panda, contacts=[Plane([0, 0, 0], [0, 0, 0], 1e4)])
    sim = armkit.Simulation(panda)
    with pytest.raises(armkit.ShapeError):
        sim.step(np.zeros(6))
    with pytest.raises(armkit.NonFiniteError):
        sim.step([0, 0, np.nan, 0, 0, 0, 0])
    with pytest.raises(armkit.ShapeError):
        sim.q = np.zeros(3)
    with pytest.raises(armkit.ShapeError):
        sim.run(0.01, q0=np.zeros(8))
    with pytest.raises(armkit.ArmkitError, match="duration"):
        sim.run(-1.0)
    with pytest.raises(armkit.ArmkitError, match="controller"):
        sim.run(0.01, controller=42)
    with pytest.raises(armkit.ShapeError):
        sim.run_batch(0.01, q0=np.zeros((3, 7)), qd0=np.zeros((2, 7)))


def test_a_controller_that_returns_nan_names_the_time_step_and_joint(panda):
    sim = armkit.Simulation(panda)

    def law(t, q, qd, s):
        tau = np.zeros(7)
        if t > 0.0105:
            tau[3] = np.nan
        return tau

    with pytest.raises(armkit.SimulationError, match=r"t = 0\.011.*step 11.*joint 3 'panda_joint4'.*non-finite") as e:
        sim.run(0.05, controller=law, q0=panda.neutral())
    assert len(e.value.log) == 11 and len(sim.last_log) == 11


def test_a_controller_of_the_wrong_shape(panda):
    sim = armkit.Simulation(panda)
    with pytest.raises(armkit.SimulationError, match=r"shape \[3\]"):
        sim.run(0.01, controller=lambda t, q, qd, s: np.zeros(3))
    with pytest.raises(armkit.SimulationError, match="not an array"):
        sim.run(0.01, controller=lambda t, q, qd, s: "torques")


def test_a_python_controller_that_raises_keeps_its_traceback(panda):
    sim = armkit.Simulation(panda)

    def law(t, q, qd, s):
        if t >= 0.004:
            raise KeyError("the gains")
        return np.zeros(7)

    with pytest.raises(armkit.SimulationError, match="step 4") as e:
        sim.run(0.02, controller=law, q0=panda.neutral())
    cause = e.value.__cause__
    assert isinstance(cause, KeyError) and cause.__traceback__ is not None
    assert len(e.value.log) == 4
    np.testing.assert_allclose(e.value.log.t, [0, 1e-3, 2e-3, 3e-3], atol=1e-15)
    # the simulation stays usable, at the start of the failed step
    assert abs(sim.t - 0.004) < 1e-12
    sim.run(0.01)


def test_a_raising_wrench_function_is_the_cause(panda):
    def push(t):
        raise ZeroDivisionError("no push")

    sim = armkit.Simulation(panda, disturbances=[WrenchFunction(None, push)])
    with pytest.raises(armkit.SimulationError) as e:
        sim.run(0.01)
    assert isinstance(e.value.__cause__, ZeroDivisionError)


def test_a_diverging_state_stops_with_the_joint_named(panda):
    # explicit Euler at a huge step with a stiff PD diverges
    sim = armkit.Simulation(panda, dt=0.05, integrator="euler", limits=False, saturate=False)
    with pytest.raises(armkit.SimulationError, match="diverged") as e:
        sim.run(100.0, controller=pd(panda.neutral(), kp=5e3, kd=0.0), q0=panda.neutral() + 0.1)
    assert "joint" in str(e.value) and len(e.value.log) > 0
    assert np.all(np.isfinite(sim.q))


def test_sensors_reach_a_python_controller(panda):
    q = panda.neutral()
    z = panda.fk(q)[2, 3]
    seen = []

    def law(t, q, qd, sensors):
        seen.append(sensors["ft"].copy())
        return np.zeros(7)

    sim = passive(panda, contacts=[Plane([0, 0, z + 0.01], [0, 0, 1], 1e4)], sensor=ForceTorqueSensor(None))
    log = sim.run(0.005, controller=law, q0=q)
    np.testing.assert_array_equal(np.array(seen), log.ft)
    assert log.ft[0, 2] != 0.0
    no_sensor = passive(panda)
    no_sensor.run(0.002, controller=lambda t, q, qd, s: (np.zeros(7) if s == {} else None))
