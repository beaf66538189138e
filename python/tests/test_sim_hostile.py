"""The simulator under hostile input (issue 20): logs too large for memory are refused before allocating
(MemoryError, never an abort), absurd step counts and clocks that cannot advance are clear ArmkitErrors,
Ctrl-C and SystemExit propagate as themselves (also from a long built-in run), batches keep the Python
exception as __cause__, mixed controllers keep their own columns (NaN-padded), an empty batch is an empty
Log. Where a hang or an abort is possible the case runs in a subprocess with a timeout and a memory limit."""

import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

import armkit


@pytest.fixture(scope="module")
def panda():
    return armkit.models.load("panda")


def child(code, limit_gb=4, timeout=60):
    """Runs `code` in a fresh Python with an address-space limit; returns the completed process."""
    prelude = textwrap.dedent(f"""
        import resource
        lim = {int(limit_gb * 2**30)}
        resource.setrlimit(resource.RLIMIT_AS, (lim, lim))
        import numpy as np, armkit
        P = armkit.models.load("panda")
    """)
    return subprocess.run([sys.executable, "-c", prelude + textwrap.dedent(code)], capture_output=True, text=True,
                          timeout=timeout)


CASES = [
    "armkit.Simulation(P).run(1e6, q0=P.neutral(), record='state')",
    "armkit.Simulation(P, dt=1e-9).run(1.0)",
    "armkit.Simulation(P).run_batch(1.0, q0=np.zeros((10**6, 7)))",
    "armkit.Simulation(P).run(2e4, q0=P.neutral())",  # 20 M full rows: fits the machine, not the 4 GB limit
]


def test_a_log_too_large_is_a_memory_error_not_an_abort():
    code = "\n".join(f"""
try:
    {case}
except MemoryError as e:
    print("MemoryError:", e)
""" for case in CASES)
    r = child(code)
    assert r.returncode == 0, r.stderr[-2000:]
    lines = [line for line in r.stdout.splitlines() if line.startswith("MemoryError:")]
    assert len(lines) == len(CASES) and all("record_every" in line for line in lines), r.stdout


def test_absurd_step_counts_and_a_stuck_clock_are_clear_errors(panda):
    with pytest.raises(armkit.ArmkitError, match="steps"):
        armkit.Simulation(panda, dt=1e-300).run(0.01)
    with pytest.raises(armkit.ArmkitError, match="steps"):
        armkit.Simulation(panda).run(1e18)
    with pytest.raises(armkit.ArmkitError, match="steps"):
        armkit.Simulation(panda).run_batch(1e18, q0=np.zeros((2, 7)))
    sim = armkit.Simulation(panda)
    with pytest.raises(armkit.ArmkitError, match=r"t \+ dt == t"):
        sim.t = 1e17
    sim.t = 1e3
    assert sim.t == 1e3
    sim.run(0.002)
    assert sim.t > 1e3


def test_mixed_controllers_in_a_batch_keep_their_own_columns(panda):
    q0 = np.stack([panda.neutral(), panda.neutral() + 0.1])
    pd = armkit.control.PD(panda, 50.0, 5.0, reference=panda.neutral())
    osc = armkit.control.OperationalSpace(panda, 100.0, 20.0, reference=panda.fk(panda.neutral()))
    for pair in [[pd, None], [None, pd], [osc, pd], [pd, osc]]:
        log = armkit.Simulation(panda).run_batch(0.01, q0=q0, controller=pair)
        assert len(log) == 2
        for i, c in enumerate(pair):
            one = armkit.Simulation(panda).run(0.01, c, q0=q0[i])
            np.testing.assert_array_equal(log.q[i], one.q)
            k = one.error.shape[1]
            np.testing.assert_array_equal(log.error[i, :, :k], one.error)
            np.testing.assert_array_equal(log.reference[i, :, :one.reference.shape[1]], one.reference)
            assert np.all(np.isnan(log.error[i, :, k:]))


def test_an_empty_batch_is_an_empty_log(panda):
    for record in ["full", "state"]:
        log = armkit.Simulation(panda).run_batch(0.01, q0=np.zeros((0, 7)), record=record)
        assert len(log) == 0 and log.q.shape == (0, 10, 7) and log.phase.shape == (0, 10)
        assert log.saturation_count.shape == (0, 7)
    pd = armkit.control.PD(panda, 50.0, 5.0)
    log = armkit.Simulation(panda).run_batch(0.01, q0=np.zeros((0, 7)), controller=[])
    assert len(log) == 0 and log.error.shape[:2] == (0, 10)
    log = armkit.Simulation(panda).run_batch(0.01, q0=np.zeros((0, 7)), controller=pd)
    assert len(log) == 0 and log.error.shape[:2] == (0, 10)


def test_len_of_a_batch_log_is_the_batch_size(panda):
    log = armkit.Simulation(panda).run_batch(0.01, q0=np.zeros((3, 7)))
    assert len(log) == 3 and log.q.shape == (3, 10, 7)


def test_run_batch_keeps_the_python_exception_as_cause(panda):
    def law(t, q, qd, sensors):
        if t > 0.004:
            raise ZeroDivisionError("boom")
        return np.zeros(7)

    with pytest.raises(armkit.SimulationError, match="batch item 0") as e:
        armkit.Simulation(panda).run_batch(0.01, q0=np.zeros((2, 7)), controller=law)
    assert isinstance(e.value.__cause__, ZeroDivisionError)
    assert len(e.value.log) == 5

    def wrench(t):
        raise KeyError("w")

    sim = armkit.Simulation(panda, disturbances=[armkit.sim.WrenchFunction(None, wrench)])
    with pytest.raises(armkit.SimulationError) as e:
        sim.run_batch(0.01, q0=np.zeros((2, 7)))
    assert isinstance(e.value.__cause__, KeyError)


@pytest.mark.parametrize("exc", [KeyboardInterrupt, SystemExit])
def test_interrupts_in_callbacks_propagate_as_themselves(panda, exc):
    def law(t, q, qd, sensors):
        if t > 0.002:
            raise exc()
        return np.zeros(7)

    def wrench(t):
        if t > 0.002:
            raise exc()
        return np.zeros(6)

    with pytest.raises(exc):
        armkit.Simulation(panda).run(0.01, law)
    with pytest.raises(exc):
        armkit.Simulation(panda).run_batch(0.01, q0=np.zeros((2, 7)), controller=law)
    pd = armkit.control.PD(panda, 50.0, 5.0)
    sim = armkit.Simulation(panda, disturbances=[armkit.sim.WrenchFunction(None, wrench)])
    with pytest.raises(exc):
        sim.run(0.01, pd)
    with pytest.raises(exc):
        sim.run(phases=[(0.001, None), (0.01, pd)])


@pytest.mark.parametrize("call", [
    "armkit.Simulation(P).run(1e4, armkit.control.PD(P, 50.0, 5.0), q0=P.neutral(), record_every=10**6)",
    "armkit.Simulation(P).run(1e4, q0=P.neutral(), record_every=10**6)",
    "armkit.Simulation(P, integrator='rk4').run_batch(500.0, q0=np.zeros((4, 7)), record_every=10**6)",
])
def test_ctrl_c_stops_a_long_built_in_run(call):
    # The child restores Python's SIGINT handler: a process started in the background by a non-interactive
    # shell (a CI runner's `cmd &`) inherits SIGINT ignored, and Python then installs no KeyboardInterrupt.
    code = textwrap.dedent(f"""
        import numpy as np, armkit, time, signal
        signal.signal(signal.SIGINT, signal.default_int_handler)
        P = armkit.models.load("panda")
        print("ready", flush=True)
        t0 = time.time()
        try:
            {call}
            print("finished")
        except KeyboardInterrupt:
            print("interrupted after", time.time() - t0, flush=True)
    """)
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert p.stdout.readline().strip() == "ready"
        time.sleep(1.0)
        sent = time.time()
        os.kill(p.pid, signal.SIGINT)
        out, err = p.communicate(timeout=30)
        waited = time.time() - sent
    finally:
        if p.poll() is None:
            p.kill()
    assert "interrupted after" in out, (out, err[-2000:])
    assert waited < 2.0, waited


NAN7 = np.full(7, np.nan)
BAD_INPUT = [
    # (what, call, exact class, message fragment): issue 16 item 15
    ("q0 NaN", lambda P: armkit.Simulation(P).run(0.01, q0=NAN7), armkit.NonFiniteError, "non-finite"),
    ("qd0 NaN", lambda P: armkit.Simulation(P).run(0.01, q0=P.neutral(), qd0=NAN7), armkit.NonFiniteError,
     "non-finite"),
    ("batch q0 NaN", lambda P: armkit.Simulation(P).run_batch(0.01, q0=np.full((2, 7), np.nan)),
     armkit.NonFiniteError, "non-finite"),
    ("dt NaN", lambda P: armkit.Simulation(P, dt=np.nan), armkit.ArmkitError, "dt"),
    ("dt 0", lambda P: armkit.Simulation(P, dt=0.0), armkit.ArmkitError, "dt"),
    ("record_every 0", lambda P: armkit.Simulation(P).run(0.01, record_every=0), armkit.ArmkitError,
     "record_every"),
    ("record_every -1", lambda P: armkit.Simulation(P).run(0.01, record_every=-1), armkit.ArmkitError,
     "record_every"),
    ("control_every 0", lambda P: armkit.Simulation(P, control_every=0), armkit.ArmkitError, "control_every"),
    ("control_every -1", lambda P: armkit.Simulation(P, control_every=-1), armkit.ArmkitError, "control_every"),
    ("plane stiffness < 0", lambda P: armkit.Simulation(P, contacts=[armkit.sim.Plane([0, 0, 0], [0, 0, 1], -1.0)]),
     armkit.ArmkitError, "stiffness"),
    ("plane friction < 0", lambda P: armkit.Simulation(
        P, contacts=[armkit.sim.Plane([0, 0, 0], [0, 0, 1], 1.0, friction=-1.0)]), armkit.ArmkitError, "friction"),
    ("noise_std < 0", lambda P: armkit.Simulation(P, sensor=armkit.sim.ForceTorqueSensor(noise_std=-1.0)),
     armkit.ArmkitError, "noise"),
    ("Pulse end < start", lambda P: armkit.Simulation(
        P, disturbances=[armkit.sim.Pulse(None, np.zeros(6), 1.0, 0.5)]), armkit.ArmkitError, "start <= end"),
    ("unknown disturbance frame", lambda P: armkit.Simulation(
        P, disturbances=[armkit.sim.Pulse("nope", np.zeros(6), 0.0, 0.5)]), armkit.UnknownNameError, "nope"),
    ("damping < 0", lambda P: armkit.Simulation(P, damping=-1.0), armkit.ArmkitError, "damping"),
    ("rtol < 0", lambda P: armkit.Simulation(P, rtol=-1.0), armkit.ArmkitError, "rtol"),
]


@pytest.mark.parametrize("what,call,cls,fragment", BAD_INPUT, ids=[c[0] for c in BAD_INPUT])
def test_bad_input_is_its_exact_class(panda, what, call, cls, fragment):
    with pytest.raises(armkit.ArmkitError) as e:
        call(panda)
    assert type(e.value) is cls and fragment in str(e.value), (type(e.value), str(e.value))
