"""`Simulation.run(phases=[(duration, controller), ...])`: the phases run back to back with one clock and
one state, and equal the same runs made one after the other on one Simulation (each controller reset at the
start of its phase); one Log whose `phase` column says which phase each row belongs to."""

import numpy as np
import pytest

import armkit


@pytest.fixture(scope="module")
def panda():
    return armkit.models.load("panda")


def test_phases_equal_consecutive_runs(panda):
    q0 = panda.neutral()
    q1 = q0 + 0.2
    hold = armkit.control.PDGravity(panda, 100.0, 20.0, reference=q0)
    move = armkit.control.PD(panda, 80.0, 10.0, reference=q1)
    law = lambda t, q, qd, sensors: -2.0 * qd  # noqa: E731  a Python phase between two built-in ones
    phases = [(0.05, hold), (0.03, law), (0.04, move), (0.02, None), (0.01, hold)]
    sim = armkit.Simulation(panda, dt=1e-3)
    log = sim.run(phases=phases, q0=q0, qd0=np.full(7, 0.1))

    ref = armkit.Simulation(panda, dt=1e-3)
    parts = [ref.run(d, c, q0=q0, qd0=np.full(7, 0.1)) if i == 0 else ref.run(d, c)
             for i, (d, c) in enumerate(phases)]
    assert len(log) == sum(len(p) for p in parts) == 150
    np.testing.assert_array_equal(log.phase, np.concatenate([np.full(len(p), i) for i, p in enumerate(parts)]))
    assert log.phase.dtype == np.int64
    for name in ["t", "q", "qd", "qdd", "tau", "ee_pose", "energy"]:
        np.testing.assert_array_equal(getattr(log, name), np.concatenate([getattr(p, name) for p in parts]), name)
    # one clock: the time advances by dt over the phase boundaries
    np.testing.assert_allclose(np.diff(log.t), 1e-3, atol=1e-12)
    np.testing.assert_array_equal(sim.q, ref.q)
    assert sim.t == pytest.approx(0.15, abs=1e-12)
    # the PD phases' reference and error are their own; the phases without a controller are NaN
    rows = log.phase == 2
    np.testing.assert_array_equal(log.reference[rows], parts[2].reference)
    np.testing.assert_array_equal(log.error[rows], parts[2].error)
    assert np.all(np.isnan(log.error[log.phase == 3]))


def test_phases_with_different_widths_pad_with_nan(panda):
    pose = panda.fk(panda.neutral())
    osc = armkit.control.OperationalSpace(panda, 100.0, 20.0, reference=pose)
    pd = armkit.control.PDGravity(panda, 100.0, 20.0, reference=panda.neutral())
    sim = armkit.Simulation(panda)
    log = sim.run(phases=[(0.01, pd), (0.01, osc)], q0=panda.neutral(), record="full")
    one = armkit.Simulation(panda).run(0.01, osc, q0=panda.neutral())
    k = one.error.shape[1]
    assert log.error.shape == (20, max(7, k))
    assert np.all(np.isfinite(log.error[:10, :7]))
    np.testing.assert_allclose(log.error[10:, :k], one.error, atol=1e-9)
    assert np.all(np.isnan(log.error[10:, k:]))


def test_control_and_record_periods_over_phases(panda):
    seen = []

    def law(t, q, qd, sensors):
        seen.append(round(t * 1e3))
        return np.zeros(7)

    sim = armkit.Simulation(panda, control_every=4)
    log = sim.run(phases=[(0.006, law), (0.006, law)], q0=panda.neutral(), record_every=5)
    # each phase's controller runs at its first step, then every control_every steps
    assert seen == [0, 4, 6, 10]
    np.testing.assert_allclose(log.t, [0.0, 0.005, 0.010], atol=1e-12)
    np.testing.assert_array_equal(log.phase, [0, 0, 1])


def test_state_logs_and_bad_phases(panda):
    sim = armkit.Simulation(panda)
    log = sim.run(phases=[(0.002, None), (0.003, None)], q0=panda.neutral(), record="state")
    np.testing.assert_array_equal(log.phase, [0, 0, 1, 1, 1])
    pd = armkit.control.PD(panda, 1.0, 1.0)
    for bad in [[], [(0.1,)], [(0.1, pd, 3)], [("x", pd)], 5]:
        with pytest.raises(armkit.ArmkitError):
            sim.run(phases=bad)
    with pytest.raises(armkit.ArmkitError, match="not both"):
        sim.run(0.1, phases=[(0.1, pd)])
    with pytest.raises(armkit.ArmkitError, match="controller= must be None"):
        sim.run(controller=pd, phases=[(0.1, pd)])
    with pytest.raises(armkit.ArmkitError, match="duration or phases"):
        sim.run()
    with pytest.raises(armkit.ArmkitError, match="duration"):
        sim.run(phases=[(0.1, pd), (-1.0, None)])
