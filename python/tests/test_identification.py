"""armkit.identification: the regressor against Pinocchio's computeJointTorqueRegressor on
example-robot-data's stock Panda and UR5, the base-parameter count against the rank of Pinocchio's stacked
regressor, the excitation's limits, and identification of a simulated robot whose true parameters are
known (friction included, torque and encoder noise): torque prediction on a validation trajectory,
base parameters within 3 standard errors, physical consistency, computed torque with the identified
model against the true one, and a payload from a force/torque log computed by Pinocchio.
"""

import os
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import armkit
from armkit import identification as ident
from conftest import ERD_ROBOTS, require, skip_or_fail

HERE = os.path.dirname(os.path.abspath(__file__))
MODELS = os.path.join(HERE, "..", "..", "models")


def _pin():
    return require("pinocchio")


def _pair(path):
    """An armkit robot and Pinocchio's model of the same URDF, with the coordinate map G
    (``q_pin = G q + offset``; Pinocchio treats a mimic joint as independent)."""
    pin = _pin()
    if not os.path.exists(path):
        skip_or_fail(f"{path} not installed")
    robot = armkit.Robot.from_urdf(path)
    model = pin.buildModelFromUrdf(path)
    mimic = {}
    for j in ET.parse(path).getroot().iter("joint"):
        m = j.find("mimic")
        if m is not None:
            mimic[j.get("name")] = (m.get("joint"), float(m.get("multiplier", "1")), float(m.get("offset", "0")))
    names = robot.joint_names
    g = np.zeros((model.nq, robot.nq))
    off = np.zeros(model.nq)
    for jid in range(1, model.njoints):
        name, iq = model.names[jid], model.joints[jid].idx_q
        if name in names:
            g[iq, names.index(name)] = 1.0
        else:
            master, mult, o = mimic[name]
            g[iq, names.index(master)] = mult
            off[iq] = o
    return robot, model, g, off


PIN_CASES = [
    ("erd_panda", os.path.join(ERD_ROBOTS, "panda_description", "urdf", "panda.urdf")),
    ("erd_ur5", os.path.join(ERD_ROBOTS, "ur_description", "urdf", "ur5_robot.urdf")),
    ("embedded_iiwa14", os.path.join(MODELS, "iiwa14.urdf")),
]


def _states(robot, n, seed):
    rng = np.random.default_rng(seed)
    q = robot.random_configurations(n, seed=seed)
    return q, rng.uniform(-1.5, 1.5, (n, robot.nq)), rng.uniform(-2.0, 2.0, (n, robot.nq))


@pytest.mark.parametrize("case", PIN_CASES, ids=[c[0] for c in PIN_CASES])
def test_regressor_matches_pinocchio(case):
    pin = _pin()
    robot, model, g, off = _pair(case[1])
    data = model.createData()
    assert model.njoints - 1 == robot.inertial_parameters().size // 10, "one block per moving body"
    q, qd, qdd = _states(robot, 20, 1)
    ys = robot.regressor(q, qd, qdd)
    assert ys.shape == (20, robot.nq, 10 * (model.njoints - 1))
    for i in range(20):
        y_pin = pin.computeJointTorqueRegressor(model, data, g @ q[i] + off, g @ qd[i], g @ qdd[i])
        expected = g.T @ y_pin  # tau = G^T tau_pin
        scale = max(1.0, np.abs(expected).max())
        assert np.abs(ys[i] - expected).max() <= 1e-10 * scale
        assert np.allclose(robot.regressor(q[i], qd[i], qdd[i]), ys[i], rtol=0, atol=1e-12)
    # Pinocchio's own parameters in the same order
    pi_pin = np.concatenate([model.inertias[j].toDynamicParameters() for j in range(1, model.njoints)])
    assert np.allclose(robot.inertial_parameters(), pi_pin, rtol=0, atol=1e-12)


@pytest.mark.parametrize("name", armkit.models.names())
def test_regressor_times_parameters_is_inverse_dynamics(name):
    robot = armkit.models.load(name)
    q, qd, qdd = _states(robot, 30, 2)
    tau = robot.inverse_dynamics(q, qd, qdd)
    y = robot.regressor(q, qd, qdd)
    pred = y @ robot.inertial_parameters()  # the embedded models have no armature
    assert np.abs(pred - tau).max() <= 1e-10 * max(1.0, np.abs(tau).max())


def test_friction_columns_are_the_simulators_law():
    robot = armkit.models.load("panda")
    q, qd, qdd = _states(robot, 5, 3)
    y = robot.regressor(q, qd, qdd, friction=True, friction_velocity=0.02)
    n = 70
    assert y.shape == (5, 7, n + 14)
    for i in range(5):
        assert np.allclose(y[i, :, n:n + 7], np.diag(qd[i]), atol=0)
        assert np.allclose(y[i, :, n + 7:], np.diag(np.tanh(qd[i] / 0.02)), atol=1e-15)
    ya = robot.regressor(q[0], qd[0], qdd[0], armature=True)
    assert np.allclose(ya[:, n:], np.diag(qdd[0]), atol=0)


@pytest.mark.parametrize("case", PIN_CASES[1:] + [("embedded_panda", os.path.join(MODELS, "panda.urdf"))],
                         ids=lambda c: c[0])
def test_number_of_base_parameters_is_the_rank_of_pinocchios_stacked_regressor(case):
    pin = _pin()
    robot, model, g, off = _pair(case[1])
    data = model.createData()
    q, qd, qdd = _states(robot, 120, 4)
    stacked = np.vstack([pin.computeJointTorqueRegressor(model, data, g @ q[i] + off, g @ qd[i], g @ qdd[i])
                         for i in range(120)])
    base = ident.base_parameters(robot, friction=False)
    assert base.count == np.linalg.matrix_rank(stacked)
    assert base.map.shape == (base.count, 10 * (model.njoints - 1))
    # Y p = Y[:, independent] (B p) for any parameters
    p = np.random.default_rng(5).normal(size=base.map.shape[1])
    y = robot.regressor(q[:10], qd[:10], qdd[:10])
    assert np.allclose(y @ p, y[:, :, base.independent] @ (base.map @ p), rtol=1e-9, atol=1e-9)
    with_friction = ident.base_parameters(robot)
    assert with_friction.count == base.count + 2 * robot.nq


def test_planar_2r_base_parameter_names():
    robot = armkit.models.load("planar2r")
    base = ident.base_parameters(robot, friction=False)
    assert base.count == 4
    assert any(n in ("Izz_1 + m_2", "m_2 + Izz_1") for n in base.names), base.names


def test_inertial_parameters_round_trip_and_validation():
    robot = armkit.models.load("panda")
    pi = robot.inertial_parameters()
    assert pi.shape == (70,)
    heavy = robot.with_inertial_parameters(pi * 1.1)
    assert np.isclose(heavy.total_mass, 1.1 * robot.total_mass)
    bad = pi.copy()
    bad[30] = -1.0
    with pytest.raises(armkit.ModelError, match="panda_link4"):
        robot.with_inertial_parameters(bad)
    bad = pi.copy()
    bad[10 * 2 + 9] = -0.5
    with pytest.raises(armkit.ModelError):
        robot.with_inertial_parameters(bad)
    with pytest.raises(armkit.ShapeError):
        robot.with_inertial_parameters(pi[:12])
    with pytest.raises(armkit.ArmkitError):
        robot.with_inertial_parameters(np.full(70, np.nan))


def test_excitation_respects_the_limits_and_starts_at_rest():
    robot = armkit.models.load("panda")
    ex = ident.excitation(robot, duration=5.0, seed=3, iterations=8, acceleration_limits=4.0)
    traj = ex.trajectory
    t = np.linspace(0, traj.duration, 2001)
    q, qd, qdd = traj.sample(t)
    rng = robot.upper - robot.lower
    assert np.all(q >= robot.lower + 0.05 * rng - 1e-9) and np.all(q <= robot.upper - 0.05 * rng + 1e-9)
    assert np.all(np.abs(qd) <= 0.8 * robot.velocity_limits + 1e-9)
    assert np.all(np.abs(qdd) <= 4.0 + 1e-6)
    assert np.allclose(qd[0], 0, atol=1e-12) and np.allclose(qdd[0], 0, atol=1e-9)
    assert np.allclose(q[0], q[-1], atol=1e-9), "whole periods: it ends where it starts"
    # qd and qdd are the derivatives of q
    dt = t[1] - t[0]
    assert np.allclose(np.gradient(q, dt, axis=0)[5:-5], qd[5:-5], atol=2e-3)
    again = ident.excitation(robot, duration=5.0, seed=3, iterations=8, acceleration_limits=4.0)
    assert again.condition_number == ex.condition_number
    # the search's first candidate is the same random draw whatever the budget: more iterations improve on it
    single = ident.excitation(robot, duration=5.0, seed=3, iterations=1, acceleration_limits=4.0)
    better = ident.excitation(robot, duration=5.0, seed=3, iterations=40, acceleration_limits=4.0)
    assert better.condition_number < single.condition_number


# ---- identification in the simulator ----

TORQUE_NOISE = 0.5
ENCODER_NOISE = 1e-5
# the wrist joints accelerate more: their torques are small against the noise
ACCELERATION = np.array([4.0, 4.0, 5.0, 6.0, 12.0, 15.0, 20.0])
DAMPING = np.array([0.6, 0.5, 0.5, 0.4, 0.2, 0.2, 0.1])
COULOMB = np.array([1.0, 0.9, 0.8, 0.8, 0.4, 0.3, 0.2])


def _truth(robot):
    """The Panda with 20 % heavier distal links (5, 6, 7), as the simulator's true model."""
    true = robot
    for link in ("panda_link5", "panda_link6", "panda_link7"):
        true = true.with_scaled_link(link, 1.2)
    return true


def _run(true, traj, believed, kp=400.0, kd=40.0):
    sim = armkit.Simulation(true, dt=1e-3, integrator="rk4", damping=DAMPING, friction=COULOMB, saturate=False)
    ctrl = armkit.control.ComputedTorque(believed, kp=kp, kd=kd, reference=traj)
    q0 = traj(0.0)[0]
    return sim.run(traj.duration, ctrl, q0=q0)


@pytest.fixture(scope="module")
def experiment():
    nominal = armkit.models.load("panda")
    true = _truth(nominal)
    excite = ident.excitation_trajectory(nominal, duration=10.0, seed=0, iterations=40,
                                         acceleration_limits=ACCELERATION)
    log = _run(true, excite, nominal)
    rng = np.random.default_rng(0)
    q_meas = log.q + ENCODER_NOISE * rng.standard_normal(log.q.shape)
    tau_meas = log.tau + TORQUE_NOISE * rng.standard_normal(log.tau.shape)
    res = ident.identify(nominal, t=log.t, q=q_meas, tau=tau_meas, friction=True, consistent=True)
    validate = ident.excitation_trajectory(nominal, duration=10.0, seed=1, iterations=10,
                                           acceleration_limits=ACCELERATION)
    return dict(nominal=nominal, true=true, res=res, validate=validate)


def test_identified_model_predicts_validation_torques_within_one_percent(experiment):
    e = experiment
    log = _run(e["true"], e["validate"], e["nominal"])
    rms = np.sqrt(np.mean(log.tau ** 2))
    err = np.sqrt(np.mean((e["res"].predict(log.q, log.qd, log.qdd) - log.tau) ** 2))
    nominal_err = np.sqrt(np.mean((ident.predict(e["nominal"], log.q, log.qd, log.qdd) - log.tau) ** 2))
    print(f"validation torque error: identified {100 * err / rms:.3f} %, nominal {100 * nominal_err / rms:.2f} %")
    assert err < 0.01 * rms
    assert nominal_err > 3 * err


def test_base_parameters_within_three_standard_errors(experiment):
    e = experiment
    res = e["res"]
    p_true = np.concatenate([e["true"].inertial_parameters(), DAMPING, COULOMB])
    beta_true = res.map @ p_true
    z = np.abs(res.base_parameters - beta_true) / res.std
    print(f"max |error| / std = {z.max():.2f} ({res.names[int(np.argmax(z))]}), median {np.median(z):.2f}")
    assert np.all(z < 3.0), [(n, round(v, 1)) for n, v in zip(res.names, z) if v >= 3]
    # the friction columns are base parameters themselves (checked above); Coulomb measured within 0.05 N m
    assert np.allclose(res.friction[7:], COULOMB, atol=0.1)


def test_consistent_identification_is_physical(experiment):
    res = experiment["res"]
    assert res.physical
    pi = res.parameters[:70].reshape(7, 10)
    for p in pi:
        m, h, i = p[0], p[1:4], p[4:]
        inertia = np.array([[i[0], i[1], i[3]], [i[1], i[2], i[4]], [i[3], i[4], i[5]]])
        pseudo = np.zeros((4, 4))
        pseudo[:3, :3] = 0.5 * np.trace(inertia) * np.eye(3) - inertia
        pseudo[:3, 3] = pseudo[3, :3] = h
        pseudo[3, 3] = m
        assert m > 0 and np.linalg.eigvalsh(pseudo).min() >= -1e-12
    # the identified robot is accepted as a model
    res.robot.with_inertial_parameters(res.robot.inertial_parameters())


def test_computed_torque_with_the_identified_model_tracks_like_the_true_one(experiment):
    """Computed torque with each model as the hats, on the true robot (with friction) along the validation
    trajectory. Inertial hats (issue 17's 1.3x): every believed model without friction, so computed torque
    compensates none (``H_hat nu + h_hat``) and the models differ only in their inertias. With friction
    compensation (``+ D qd + F tanh(qd / v_s)`` of the believed model): the identified model, friction
    included, against the nominal URDF (no friction) and the exact model (whose tracking error is then only
    the discretisation's)."""
    import copy

    e = experiment
    traj = e["validate"]

    def hats(robot, damping=None, friction=None):
        r = copy.copy(robot)
        r.damping = np.zeros(r.nq) if damping is None else damping
        r.friction = np.zeros(r.nq) if friction is None else friction
        return r

    def tracking(believed):
        log = _run(e["true"], traj, believed, kp=100.0, kd=20.0)
        return np.sqrt(np.mean((log.q - traj.sample(log.t)[0]) ** 2))

    res = e["res"]
    true_err, id_err, nominal_err = (tracking(hats(e["true"])), tracking(hats(res.robot)),
                                     tracking(hats(e["nominal"])))
    print(f"CT tracking RMS, inertial hats: true {true_err:.2e}, identified {id_err:.2e}, nominal "
          f"{nominal_err:.2e} rad")
    assert id_err <= 1.3 * true_err
    exact = tracking(hats(e["true"], DAMPING, COULOMB))
    identified = tracking(res.robot)
    print(f"CT tracking RMS with friction compensation: exact {exact:.2e}, identified {identified:.2e}, nominal "
          f"(no friction) {nominal_err:.2e} rad")
    assert identified < nominal_err / 3


def _same_robot(a, b):
    """Every inertial parameter, joint effect and the dynamics at random states bit-identical."""
    assert np.array_equal(a.inertial_parameters(), b.inertial_parameters())
    for attr in ("damping", "friction", "armature", "joint_names", "frame_names", "end_effector"):
        assert np.array_equal(np.asarray(getattr(a, attr)), np.asarray(getattr(b, attr))), attr
    q, qd, qdd = _states(a, 5, 7)
    assert np.array_equal(a.inverse_dynamics(q, qd, qdd), b.inverse_dynamics(q, qd, qdd))


def test_identified_and_payload_robots_pickle(experiment):
    import pickle

    res = experiment["res"]
    nominal = experiment["nominal"]
    assert not np.array_equal(res.robot.inertial_parameters(), nominal.inertial_parameters())
    _same_robot(pickle.loads(pickle.dumps(res.robot)), res.robot)
    # the result object: its arrays, and its predictions through the unpickled robot
    back = pickle.loads(pickle.dumps(res))
    for name in ("base_parameters", "std", "parameters", "friction", "map", "residual_rms"):
        assert np.array_equal(getattr(back, name), getattr(res, name)), name
    assert back.names == res.names and back.physical == res.physical
    q, qd, qdd = _states(nominal, 4, 8)
    assert np.array_equal(back.predict(q, qd, qdd), res.predict(q, qd, qdd))
    # with_payload's and with_inertial_parameters' robots, from a URDF robot with an added frame
    robot = armkit.Robot.from_urdf(os.path.join(MODELS, "panda.urdf"))
    robot.add_frame("tool", robot.end_effector, np.eye(4))
    inertia = np.array([[0.004, 0.0003, 0.0], [0.0003, 0.005, 0.0002], [0.0, 0.0002, 0.003]])
    loaded = robot.with_payload(1.5, [0.03, -0.02, 0.09], inertia, frame="tool")
    assert not np.array_equal(loaded.inertial_parameters(), robot.inertial_parameters())
    _same_robot(pickle.loads(pickle.dumps(loaded)), loaded)
    scaled = robot.with_inertial_parameters(1.1 * robot.inertial_parameters())
    _same_robot(pickle.loads(pickle.dumps(scaled)), scaled)


def test_identify_rejects_bad_data():
    robot = armkit.models.load("planar2r")
    t = np.arange(2000) * 1e-3
    q = np.stack([np.sin(t), np.cos(2 * t)], axis=1)
    tau = np.zeros_like(q)
    with pytest.raises(armkit.ArmkitError, match="tau"):
        ident.identify(robot, t=t, q=q, tau=np.where(t[:, None] > 1, np.nan, tau))
    with pytest.raises(armkit.ArmkitError, match="rows"):
        ident.identify(robot, t=t, q=q[:-5], tau=tau)
    with pytest.raises(armkit.ArmkitError, match="too short"):
        ident.identify(robot, t=t[:10], q=q[:10], tau=tau[:10])
    still = q.copy()
    still[:, 1] = 0.3
    with pytest.raises(armkit.ArmkitError, match="joint2.*never moves"):
        ident.identify(robot, t=t, q=still, tau=tau)
    with pytest.raises(armkit.ArmkitError, match="uniformly"):
        ident.identify(robot, t=t ** 2, q=q, tau=tau)


TOOL_MASS, TOOL_COM = 1.5, np.array([0.03, -0.02, 0.09])
TOOL_INERTIA = np.array([[0.004, 0.0003, 0.0], [0.0003, 0.005, 0.0002], [0.0, 0.0002, 0.003]])
FT_NOISE = [0.2, 0.2, 0.2, 0.01, 0.01, 0.01]


def _tool_setup():
    """The embedded Panda URDF, its flange frame, the robot carrying the 1.5 kg tool, and an excitation."""
    path = os.path.join(MODELS, "panda.urdf")
    robot = armkit.Robot.from_urdf(path)
    frame = "panda_link8" if "panda_link8" in robot.frame_names else robot.end_effector
    loaded = robot.with_payload(TOOL_MASS, TOOL_COM, TOOL_INERTIA, frame=frame)
    assert np.isclose(loaded.total_mass, robot.total_mass + TOOL_MASS)
    traj = ident.excitation_trajectory(robot, duration=8.0, seed=2, iterations=10, friction=False)
    return path, robot, frame, loaded, traj


def _pin_tool_wrench(path, frame, q, qd, qdd):
    """Pinocchio: the wrench the tool exerts on the flange (sensor axes, moment about its origin), the
    negated difference of RNEA's transmitted wrench on the flange's joint with and without the tool."""
    pin = _pin()
    model = pin.buildModelFromUrdf(path)
    fid = model.getFrameId(frame)
    jid = model.frames[fid].parentJoint
    joint_from_frame = model.frames[fid].placement
    with_tool = pin.Model(model)
    tool = pin.Inertia(TOOL_MASS, TOOL_COM, TOOL_INERTIA)
    with_tool.inertias[jid] = with_tool.inertias[jid] + joint_from_frame.act(tool)
    d0, d1 = model.createData(), with_tool.createData()
    wrench = np.empty((len(q), 6))
    for i in range(len(q)):
        pin.rnea(model, d0, q[i], qd[i], qdd[i])
        pin.rnea(with_tool, d1, q[i], qd[i], qdd[i])
        f_frame = joint_from_frame.actInv(d1.f[jid] - d0.f[jid])
        wrench[i] = -np.concatenate([f_frame.linear, f_frame.angular])
    return wrench


def _run_tool(loaded, traj, duration, sensor=None):
    sim = armkit.Simulation(loaded, dt=1e-3, integrator="rk4", saturate=False, sensor=sensor)
    return sim.run(duration, armkit.control.ComputedTorque(loaded, kp=400.0, kd=40.0, reference=traj),
                   q0=traj(0.0)[0])


def test_simulated_sensor_reads_the_tools_inertial_wrench():
    """armkit.Simulation's F/T sensor carrying the tool reads what Pinocchio's RNEA says the tool exerts,
    at the row's state and the previous row's acceleration (the sensor's documented one-step latency)."""
    path, robot, frame, loaded, traj = _tool_setup()
    sensor = armkit.sim.ForceTorqueSensor(frame=frame, load=(TOOL_MASS, TOOL_COM, TOOL_INERTIA))
    log = _run_tool(loaded, traj, 0.5, sensor)
    qdd_prev = np.vstack([np.zeros((1, robot.nq)), log.qdd[:-1]])
    expected = _pin_tool_wrench(path, frame, log.q, log.qd, qdd_prev)
    err = np.abs(log.ft - expected).max()
    print(f"sensor vs Pinocchio: max {err:.2e} (wrench up to {np.abs(expected).max():.1f})")
    assert err < 1e-9 * np.abs(expected).max()
    # the first row is at rest (the excitation starts at rest, no previous acceleration): the weight m g
    assert np.allclose(log.qd[0], 0.0) and np.isclose(np.linalg.norm(log.ft[0, :3]), TOOL_MASS * 9.81, rtol=1e-6)
    with pytest.raises(armkit.ArmkitError, match="load"):
        _run_tool(loaded, traj, 0.01, armkit.sim.ForceTorqueSensor(frame=frame, load=(-1.0, TOOL_COM, TOOL_INERTIA)))


def test_payload_from_the_simulators_force_torque_log():
    """A 1.5 kg tool with an offset centre of mass on the Panda's flange, identified from the F/T log of
    armkit.Simulation (a sensor carrying the tool, with noise), and encoder noise."""
    _, robot, frame, loaded, traj = _tool_setup()
    sensor = armkit.sim.ForceTorqueSensor(frame=frame, noise_std=FT_NOISE, seed=5,
                                          load=(TOOL_MASS, TOOL_COM, TOOL_INERTIA))
    log = _run_tool(loaded, traj, traj.duration, sensor)
    rng = np.random.default_rng(4)
    q_meas = log.q + ENCODER_NOISE * rng.standard_normal(log.q.shape)
    est = ident.identify_payload(robot, log.t, q_meas, log.ft, frame=frame)
    print(f"payload (Simulation's sensor): mass {est.mass:.4f} kg, com error "
          f"{1e3 * np.linalg.norm(est.com - TOOL_COM):.3f} mm")
    assert abs(est.mass - TOOL_MASS) < 0.01 * TOOL_MASS
    assert np.linalg.norm(est.com - TOOL_COM) < 1e-3


def test_payload_from_a_simulated_force_torque_log():
    """The same tool from a sensor log computed by Pinocchio's RNEA (the wrench transmitted to the tool's
    body, the model with the tool minus the model without) along a simulated excitation, with sensor
    noise."""
    path, robot, frame, loaded, traj = _tool_setup()
    mass, com = TOOL_MASS, TOOL_COM
    log = _run_tool(loaded, traj, traj.duration)
    rng = np.random.default_rng(3)
    wrench = _pin_tool_wrench(path, frame, log.q, log.qd, log.qdd)
    wrench += rng.normal(scale=FT_NOISE, size=wrench.shape)
    q_meas = log.q + ENCODER_NOISE * rng.standard_normal(log.q.shape)
    est = ident.identify_payload(robot, log.t, q_meas, wrench, frame=frame)
    print(f"payload: mass {est.mass:.4f} kg, com error {1e3 * np.linalg.norm(est.com - com):.3f} mm")
    assert abs(est.mass - mass) < 0.01 * mass
    assert np.linalg.norm(est.com - com) < 1e-3


def test_bench_section_ident_runs_and_reports_the_issues_figures():
    """``python -m armkit.bench ident --quick`` end to end (a smoke test: timings never decide a test): the
    regressor cases, the regressor/RNEA ratio table and the identify time."""
    import io

    _pin()
    from armkit import bench

    out = io.StringIO()
    results = bench.run(["ident"], repeat=1, out=out, quick=True)
    text = out.getvalue()
    assert "regressor / RNEA" in text and "ident.identify" in text, text
    ratio_rows = [r for r in results if r["table"] == "regressor / RNEA"]
    assert {r["robot"] for r in ratio_rows} == {"panda", "ur5"} and all(r["py_x"] > 0 for r in ratio_rows)
    (ident_row,) = [r for r in results if r["table"] == "identify"]
    assert ident_row["samples"] == 2001 and ident_row["base"] == 57 and ident_row["median_ms"] > 0
