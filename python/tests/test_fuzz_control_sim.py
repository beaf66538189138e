"""Fuzz (issue 20): the controllers' inputs (gains, references, states, (t, q, qd) calls, closed-loop
poles) and the simulator's (dt, durations, q0/qd0, integrators and options, planes, contact points,
sensors, pulses and wrench functions, single and batched runs, steps), each case in a worker subprocess
with a timeout and a memory limit (fuzz_harness.py): finite results or an ArmkitError / MemoryError /
TypeError, never a hang, an abort, a PanicException or a silent NaN."""

from conftest import require

require("hypothesis")

from hypothesis import given  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from fuzz_harness import check  # noqa: E402
from test_fuzz_api import HOSTILE, NQ, num, vec  # noqa: E402

gain = st.one_of(st.floats(0.0, 200.0), st.sampled_from(HOSTILE), vec())
JOINT_LAWS = ["PD", "PDGravity", "ComputedTorque", "InverseDynamicsFeedForward"]
TASK_LAWS = ["TaskSpacePD", "OperationalSpace", "IKComputedTorque"]


def joint_params(law):
    if law == "PID":
        return st.fixed_dictionaries({"kp": gain, "ki": gain, "kd": gain},
                                     optional={"anti_windup": st.sampled_from(["none", "clamping", "back_calculation",
                                                                               "bogus"]),
                                               "tau_max": gain, "integral_limit": gain,
                                               "derivative_filter": num})
    if law == "Decentralized":
        return st.fixed_dictionaries({"omega_n": gain}, optional={"ki": gain, "feedforward": st.sampled_from(
            ["none", "acceleration", "velocity", "both", "bogus"])})
    return st.fixed_dictionaries({"kp": gain, "kd": gain})


law_and_params = st.sampled_from(JOINT_LAWS + ["PID", "Decentralized"]).flatmap(
    lambda law: st.tuples(st.just(law), joint_params(law)))
task_law_and_params = st.sampled_from(TASK_LAWS).flatmap(
    lambda law: st.tuples(st.just(law), st.fixed_dictionaries({"kp": gain}, optional={"kd": gain})))
calls = st.lists(st.tuples(st.one_of(st.floats(0.0, 1.0), st.sampled_from(HOSTILE)), vec(), vec()),
                 min_size=1, max_size=3)


@given(law_and_params, st.one_of(st.none(), vec()), calls)
def test_fuzz_joint_controllers(law_params, reference, cs):
    law, params = law_params
    check("controller", law, params, reference, cs)


@given(task_law_and_params, calls)
def test_fuzz_task_controllers(law_params, cs):
    law, params = law_params
    check("controller", law, params, None, cs)


@given(st.sampled_from([("PD", {"kp": 100.0, "kd": 10.0}), ("PDGravity", {"kp": 100.0, "kd": 10.0}),
                        ("PID", {"kp": 100.0, "ki": 10.0, "kd": 10.0})]), vec())
def test_fuzz_closed_loop_poles(law_params, q):
    check("closed_loop", law_params[0], law_params[1], q)


@given(st.sampled_from([("PID", {"kp": 50.0, "ki": 5.0, "kd": 5.0})]), vec(2 * NQ), vec())
def test_fuzz_controller_states(law_params, state, q):
    check("set_state", law_params[0], law_params[1], state, q)


dt = st.one_of(st.floats(1e-4, 1e-2), st.sampled_from(HOSTILE))
short = st.one_of(st.floats(0.0, 0.02), st.sampled_from(HOSTILE + [1e6, 1e18]))
options = st.fixed_dictionaries({"dt": dt}, optional={
    "integrator": st.sampled_from(["semi_implicit_euler", "euler", "rk4", "rk45", "bogus"]),
    "control_every": st.sampled_from([1, 2, 0, -1, 10**12]),
    "damping": num, "friction": num, "friction_velocity": num, "limits": st.booleans(), "saturate": st.booleans(),
    "limit_time_constant": num, "max_velocity": num, "rtol": num, "atol": num})
plane = st.fixed_dictionaries({"point": vec(3), "normal": vec(3), "stiffness": num},
                              optional={"damping": num, "friction": num, "exponent": num})
env = st.fixed_dictionaries({}, optional={
    "planes": st.lists(plane, max_size=2),
    "sensor": st.fixed_dictionaries({}, optional={"bias": vec(6), "noise_std": num, "cutoff_hz": num,
                                                  "frame": st.sampled_from([None, "panda_hand", "nope", 99])}),
    "pulses": st.lists(st.fixed_dictionaries({"frame": st.sampled_from([None, "panda_link5", "nope"]),
                                              "wrench": vec(6), "start": num, "end": num}), max_size=2),
    "wrench_fn": st.lists(num, min_size=6, max_size=6),
    "contact_points": st.lists(st.fixed_dictionaries({"frame": st.sampled_from([None, "panda_hand", "nope"]),
                                                      "radius": num}), max_size=2)})
run = st.fixed_dictionaries({"duration": short, "q0": st.one_of(st.none(), vec())}, optional={
    "qd0": vec(), "record_every": st.sampled_from([1, 3, 0, -2, 10**15]),
    "record": st.sampled_from(["full", "state", "bogus"]),
    "controller": st.one_of(st.none(), law_and_params)})


def _bounded(options, run):
    """Keeps ordinary cases short (an ordinary dt, at most 5e4 steps of an ordinary duration): a long but
    legitimate run is not a hang. Hostile durations and steps (1e-300, 1e18) stay as drawn."""
    d, h = run["duration"], options["dt"]
    ordinary = isinstance(d, float) and isinstance(h, float) and 1e-4 <= h <= 1e-2 and 0.0 <= d <= 1e5
    return not ordinary or d / h <= 5e4


@given(options, run, env)
def test_fuzz_simulation_runs(opts, r, e):
    if not _bounded(opts, r):
        r = dict(r, duration=0.01)
    check("sim", opts, r, e)


@given(options, st.one_of(st.floats(0.0, 0.01), st.sampled_from(HOSTILE)),
       st.one_of(vec(), st.builds(lambda n: {"data": [[0.0] * NQ] * n}, st.sampled_from([0, 1, 3]))))
def test_fuzz_simulation_batches(opts, duration, q0):
    check("sim", opts, {"duration": duration, "q0": q0, "batch": True}, {})


@given(options, vec(), st.lists(vec(), min_size=1, max_size=3))
def test_fuzz_simulation_steps(opts, q0, taus):
    check("sim_step", opts, q0, taus)
