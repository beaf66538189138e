"""Controllers under hostile use (issue 20 and issue 14): no deadlock when a running simulation holds a
controller (read-only properties work, the rest raises "in use" at once, naming a re-entrant call), pickles
and copies are snapshots of the inputs, a non-finite torque from finite inputs raises, a non-finite state
is refused, text is refused where numbers are expected, and a law that needs a force/torque sensor is
refused by a Simulation without one."""

import copy
import pickle
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import armkit
from armkit.control import (PD, PID, Admittance, ComputedTorque, Decentralized, DirectForce, HybridForceMotion,
                            IKComputedTorque, Impedance, InverseDynamicsFeedForward, OperationalSpace, PDGravity,
                            TaskSpacePD)
from armkit.sim import ForceTorqueSensor, WrenchFunction

# the class non-finite values raise (ShapeError until NonFiniteError exists, a subclass either way)
NONFINITE = getattr(armkit, "NonFiniteError", armkit.ShapeError)


@pytest.fixture(scope="module")
def panda():
    return armkit.models.load("panda")


def pose(panda):
    return panda.fk(panda.neutral())


def every_law(panda, **override):
    """One instance of every law (keyword `override` replaces an argument of the laws that take it)."""
    T = pose(panda)
    k6 = np.full(6, 100.0)
    out = {
        "PD": lambda kp=100.0: PD(panda, kp, 10.0),
        "PDGravity": lambda kp=100.0: PDGravity(panda, kp, 10.0),
        "PID": lambda kp=100.0: PID(panda, kp, 1.0, 10.0),
        "Decentralized": lambda kp=100.0: Decentralized(panda, kp=kp, kd=10.0),
        "ComputedTorque": lambda kp=100.0: ComputedTorque(panda, kp, 20.0),
        "InverseDynamicsFeedForward": lambda kp=100.0: InverseDynamicsFeedForward(panda, kp, 10.0),
        "TaskSpacePD": lambda kp=k6: TaskSpacePD(panda, kp, reference=T),
        "OperationalSpace": lambda kp=k6: OperationalSpace(panda, kp, reference=T),
        "IKComputedTorque": lambda kp=k6: IKComputedTorque(panda, kp, reference=T),
        "DirectForce": lambda kp=k6: DirectForce(panda, 10.0, [0, 0, 1], reference=T, kp=kp),
        "HybridForceMotion": lambda kp=k6: HybridForceMotion(panda, 10.0, reference=T, kp=kp),
        "Impedance": lambda kp=k6: Impedance(panda, kp, 20.0, reference=T),
        "Admittance": lambda kp=k6: Admittance(panda, 100.0, 20.0, 1.0, reference=T, kp=kp),
    }
    return out


LAWS = ["PD", "PDGravity", "PID", "Decentralized", "ComputedTorque", "InverseDynamicsFeedForward", "TaskSpacePD",
        "OperationalSpace", "IKComputedTorque", "DirectForce", "HybridForceMotion", "Impedance", "Admittance"]


@pytest.mark.parametrize("name", LAWS)
def test_a_gain_given_as_text_is_a_type_error(panda, name):
    make = every_law(panda)[name]
    assert make().name == name
    with pytest.raises(TypeError):
        make(kp="100")
    with pytest.raises(TypeError):
        make(kp=["100"] * (panda.nq if name in LAWS[:6] else 6))


@pytest.mark.parametrize("name", LAWS)
def test_gains_of_1e308_raise_instead_of_returning_inf(panda, name):
    c = every_law(panda)[name](kp=1e308 if name in LAWS[:6] else np.full(6, 1e308))
    q = panda.neutral() + 3.0  # |e| of a few units: 1e308 |e| overflows
    with pytest.raises(NONFINITE, match="torque"):
        c(0.0, q, np.zeros(panda.nq), ft=np.ones(6))


def test_osc_at_qd_1e200_and_a_reading_of_1e308_raise(panda):
    osc = OperationalSpace(panda, 100.0, reference=pose(panda))
    with pytest.raises(NONFINITE):
        osc(0.0, panda.neutral(), np.full(panda.nq, 1e200))
    imp = Impedance(panda, 100.0, 20.0, inertia=1.0, reference=pose(panda))
    with pytest.raises(NONFINITE):
        imp(0.0, panda.neutral(), np.zeros(panda.nq), ft=np.full(6, 1e308))


def test_a_non_finite_state_is_refused_by_pid_and_admittance(panda):
    pid = PID(panda, 100.0, 1.0, 10.0)
    s = pid.get_state()
    assert np.isnan(s[-1])  # no call yet: the time of the last call is NaN, and that is accepted
    pid.set_state(s)
    bad = s.copy()
    bad[0] = np.nan
    with pytest.raises(NONFINITE):
        pid.set_state(bad)
    adm = Admittance(panda, 100.0, 20.0, 1.0, reference=pose(panda))
    s = adm.get_state()
    bad = s.copy()
    bad[7] = np.inf
    with pytest.raises(NONFINITE):
        adm.set_state(bad)
    adm.set_state(s)


def test_pickles_and_copies_are_snapshots_of_the_inputs(panda):
    ref = panda.neutral() + 0.2
    kp = np.full(panda.nq, 100.0)
    c = PDGravity(panda, kp, 10.0, reference=ref)
    q, qd = panda.neutral(), np.zeros(panda.nq)
    tau = c(0.0, q, qd)
    blob = pickle.dumps(c)
    dup, deep = copy.copy(c), copy.deepcopy(c)
    ref[:] = 1.0
    kp[:] = 0.0
    back = pickle.loads(blob)
    for other in (c, dup, deep, back):
        np.testing.assert_array_equal(other(0.0, q, qd), tau)
    # and after unpickling, the caller's arrays of the copy are not shared either
    ref2 = panda.neutral() + 0.2
    c2 = pickle.loads(pickle.dumps(PD(panda, 100.0, 10.0, reference=ref2)))
    tau2 = c2(0.0, q, qd)
    ref2[:] = 1.0
    np.testing.assert_array_equal(c2(0.0, q, qd), tau2)


@pytest.mark.parametrize("name", ["DirectForce", "HybridForceMotion", "Admittance"])
def test_a_law_that_needs_a_sensor_is_refused_without_one(panda, name):
    c = every_law(panda)[name]()
    assert c.needs_ft_sensor
    with pytest.raises(armkit.ArmkitError, match="force/torque sensor"):
        armkit.Simulation(panda).run(0.01, c, q0=panda.neutral())
    armkit.Simulation(panda, sensor=ForceTorqueSensor()).run(0.002, c, q0=panda.neutral())


def test_impedance_needs_a_sensor_only_with_a_desired_inertia(panda):
    T = pose(panda)
    assert not Impedance(panda, 100.0, 20.0, reference=T).needs_ft_sensor
    with_md = Impedance(panda, 100.0, 20.0, inertia=2.0, reference=T)
    assert with_md.needs_ft_sensor
    with pytest.raises(armkit.ArmkitError, match="force/torque sensor"):
        armkit.Simulation(panda).run(0.01, with_md, q0=panda.neutral())


def test_a_running_controller_answers_or_refuses_from_a_callback(panda):
    c = PD(panda, 10.0, 1.0)
    seen = {}

    def wrench(t):
        if not seen:
            seen["nq"], seen["name"], seen["repr"] = c.nq, c.name, repr(c)
            for what, call in [("reset", c.reset), ("diag", c.task_diagnostics), ("state", c.get_state),
                               ("call", lambda: c(0.0, panda.neutral(), np.zeros(panda.nq)))]:
                try:
                    call()
                    seen[what] = "ran"
                except armkit.ArmkitError as e:
                    seen[what] = str(e)
        return np.zeros(6)

    armkit.Simulation(panda, disturbances=[WrenchFunction(None, wrench)]).run(0.01, c, q0=panda.neutral())
    assert seen["nq"] == panda.nq and seen["name"] == "PD" and "PD" in seen["repr"]
    for what in ("reset", "diag", "state", "call"):
        assert "in use by a call running in this thread" in seen[what], (what, seen[what])


def test_the_deadlock_reproducer_of_issue_20_returns(tmp_path):
    """The reproducer of issue 20 item 1 (plus reset, task_diagnostics and run_batch on the running
    controller), in a subprocess with a timeout: it must finish."""
    script = textwrap.dedent(
        """
        import numpy as np, armkit
        P = armkit.models.load("panda")
        c = armkit.control.PD(P, 10.0, 1.0)
        errors = []
        def w(t):
            c.nq; c.name; repr(c)
            for f in (c.reset, c.task_diagnostics,
                      lambda: armkit.Simulation(P).run_batch(0.002, controller=c, q0=np.stack([P.neutral()] * 2))):
                try:
                    f()
                except armkit.ArmkitError as e:
                    errors.append(str(e))
            return np.zeros(6)
        armkit.Simulation(P, disturbances=[armkit.sim.WrenchFunction(None, w)]).run(0.01, c, q0=P.neutral())
        assert errors and all("in use" in e for e in errors), errors
        print("ok")
        """
    )
    r = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and "ok" in r.stdout, r.stdout + r.stderr


def test_closed_loop_poles_at_1e308_raise_and_return(panda):
    c = PDGravity(panda, 100.0, 10.0)
    q = panda.neutral()
    q[0] = 1e308
    with pytest.raises(armkit.ArmkitError):
        c.closed_loop_poles(q)


def test_hybrid_with_every_axis_force_controlled_is_refused_by_its_mask(panda):
    # force_axes=[1, 1, 1] leaves no linear motion direction: accepted (a pure force law); its selection is
    # the identity, so the motion error's linear part is zero
    c = HybridForceMotion(panda, [0.0, 0.0, 5.0], reference=pose(panda), force_axes=[1, 1, 1])
    c(0.0, panda.neutral(), np.zeros(panda.nq), ft=np.zeros(6))
    np.testing.assert_array_equal(c.error[:3], 0.0)
    with pytest.raises(armkit.ShapeError):
        HybridForceMotion(panda, 5.0, reference=pose(panda), force_axes=[1, 1])
