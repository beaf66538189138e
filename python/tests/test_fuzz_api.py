"""Fuzz (issue 20): the robot API, DH and URDF-free model construction, user frames, gravity, every
trajectory constructor and truncated / byte-flipped pickles, with hostile shapes, dtypes, huge, tiny and
non-finite values and unknown frame names. Each case runs in a worker subprocess with a timeout and a
memory limit (fuzz_harness.py): it returns finite numbers or raises an ArmkitError / MemoryError /
TypeError; it never hangs, aborts, panics or returns a silent NaN."""

from conftest import require

require("hypothesis")

from hypothesis import given  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from fuzz_harness import check  # noqa: E402

NQ = 7
HOSTILE = [0.0, -0.0, 5e-324, 1e-300, -1e-300, 1e-150, 1e150, -1e150, 1e300, -1e300, 1e308, -1.7e308,
           float("nan"), float("inf"), float("-inf")]
ordinary = st.floats(-4.0, 4.0)
hostile = st.one_of(st.sampled_from(HOSTILE), st.floats(allow_nan=True, allow_infinity=True))
#: A float: ordinary three times in four, else hostile (tiny, huge, NaN, infinite, any float).
num = st.one_of(ordinary, ordinary, ordinary, hostile)
DTYPES = ["float64"] * 6 + ["float32", "int64", "bool", "complex128", "float16"]


def _spoil(values, where):
    """`values` with the hostile value `where = (index, value)` put in (None: left clean)."""
    if where is not None and values:
        values = list(values)
        values[where[0] % len(values)] = where[1]
    return values


def numbers(k):
    """k floats: ordinary, with one hostile entry half of the time."""
    return st.builds(_spoil, st.lists(ordinary, min_size=k, max_size=k),
                     st.one_of(st.none(), st.tuples(st.integers(0, 10**6), hostile)))


def vec(n=NQ):
    """An array spec: mostly length n float64 with at most one hostile entry, sometimes another length,
    dtype or a batch of 1-3 rows."""
    length = st.one_of(st.just(n), st.just(n), st.just(n), st.sampled_from([0, 1, n - 1, n + 1]))
    flat = length.flatmap(numbers)
    batch = st.integers(1, 3).flatmap(lambda b: st.lists(numbers(n), min_size=b, max_size=b))
    data = st.one_of(flat, flat, flat, batch)
    return st.builds(lambda d, t: {"data": d, "dtype": t}, data, st.sampled_from(DTYPES))


def pose():
    """A (4, 4) spec: a rigid transform with hostile translations, or a hostile matrix."""
    rigid = numbers(3).map(
        lambda p: [[1.0, 0.0, 0.0, p[0]], [0.0, 0.0, -1.0, p[1]], [0.0, 1.0, 0.0, p[2]], [0.0, 0.0, 0.0, 1.0]]
    )
    junk = st.lists(st.lists(num, min_size=4, max_size=4), min_size=4, max_size=4)
    return st.builds(lambda d: {"data": d}, st.one_of(rigid, rigid, junk))


frame = st.sampled_from([None, "panda_link7", "panda_hand", "no_such_frame", "", 0, 9, 10**6, -1, 2**63, 3.5])

Q_METHODS = ["fk", "fk_all", "jacobian", "mass_matrix", "gravity_torques", "singular_values", "condition_number",
             "null_space", "is_singular", "manipulability", "velocity_ellipsoid", "force_ellipsoid", "center_of_mass",
             "potential_energy", "inverse_mass_matrix", "task_space_inertia", "singular_directions",
             "analytic_jacobian", "center_of_mass_jacobian"]
FRAME_METHODS = {"fk", "jacobian", "singular_values", "condition_number", "null_space", "is_singular", "manipulability",
                 "velocity_ellipsoid", "force_ellipsoid", "task_space_inertia", "singular_directions",
                 "analytic_jacobian"}
QQD_METHODS = ["coriolis_matrix", "kinetic_energy", "nonlinear_effects", "jacobian_dot", "frame_velocity"]
QQDQDD_METHODS = ["inverse_dynamics", "forward_dynamics", "frame_acceleration"]


@given(st.sampled_from(Q_METHODS), vec(), frame)
def test_fuzz_configuration_methods(method, q, f):
    kwargs = {"frame": f} if method in FRAME_METHODS and f is not None else {}
    check("robot", method, [q], kwargs)


@given(st.sampled_from(QQD_METHODS + QQDQDD_METHODS), vec(), vec(), vec())
def test_fuzz_state_methods(method, q, qd, qdd):
    args = [q, qd] if method in QQD_METHODS else [q, qd, qdd]
    check("robot", method, args, {})


@given(vec(), st.builds(lambda d: {"data": d}, st.lists(num, min_size=6, max_size=6)), st.one_of(st.just(0.0), num),
       st.sampled_from([None, "posture", "joint_limits", "manipulability"]))
def test_fuzz_diff_ik(q, v, damping, nullspace):
    kwargs = {"damping": damping}
    if nullspace:
        kwargs["nullspace"] = nullspace
    check("robot", "diff_ik", [q, v], kwargs)


@given(pose(), st.one_of(st.none(), vec()), st.sampled_from([{}, {"max_restarts": 2}, {"mode": "position"},
                                                             {"max_iterations": 0}, {"max_time": 1e-9}]))
def test_fuzz_ik(target, seed, options):
    kwargs = dict(options, max_restarts=min(options.get("max_restarts", 20), 20))
    if seed is not None:
        kwargs["seed"] = seed
    check("robot", "ik", [target], kwargs)


@given(st.integers(1, 4).flatmap(lambda n: st.lists(st.lists(num, min_size=4, max_size=4), min_size=n, max_size=n)),
       st.sampled_from(["singular_values", "condition_number", "null_space", "is_singular", "fk",
                        "mass_matrix", "velocity_ellipsoid", "force_ellipsoid"]),
       st.sampled_from([0.0, 0.3, 1e300]))
def test_fuzz_dh_models(rows, method, q_scale):
    check("dh", rows, method, q_scale)


@given(pose(), st.sampled_from(["fk", "jacobian", "singular_values", "velocity_ellipsoid", "manipulability"]), vec())
def test_fuzz_user_frames(placement, method, q):
    check("frame", placement, method, q)


@given(st.builds(lambda d: {"data": d}, st.lists(num, min_size=3, max_size=3)), vec())
def test_fuzz_gravity(g, q):
    check("gravity", g, q)


times = st.lists(st.one_of(st.floats(-1.0, 3.0), st.sampled_from(HOSTILE)), min_size=1, max_size=4)
duration = st.one_of(st.none(), st.floats(1e-3, 5.0), st.sampled_from(HOSTILE))
limit = st.one_of(st.none(), st.floats(0.1, 10.0), st.sampled_from(HOSTILE))


@given(st.sampled_from(["cubic", "quintic", "minimum_jerk", "trapezoidal", "double_s", "point_to_point"]),
       vec(), vec(), duration, limit, limit, limit, times)
def test_fuzz_joint_trajectories(name, q0, q1, T, v_max, a_max, j_max, ts):
    kwargs = {k: v for k, v in (("v_max", v_max), ("a_max", a_max)) if v is not None}
    if name in ("double_s", "point_to_point") and j_max is not None:
        kwargs["j_max"] = j_max
    check("trajectory", name, [q0, q1, T], kwargs, ts)


@given(st.sampled_from(["spline", "lspb_via"]), st.lists(num, min_size=2, max_size=4),
       st.integers(2, 4).flatmap(lambda n: st.lists(st.lists(num, min_size=2, max_size=2), min_size=n, max_size=n)),
       limit, times)
def test_fuzz_via_point_trajectories(name, t_knots, waypoints, a_max, ts):
    args = [{"data": t_knots}, {"data": waypoints}]
    if name == "lspb_via":
        args.append(1.0 if a_max is None else a_max)
    check("trajectory", name, args, {}, ts)


@given(st.sampled_from(["line", "arc", "via_poses"]), pose(), pose(), duration, limit, times)
def test_fuzz_cartesian_trajectories(name, t0, t1, T, v_max, ts):
    kwargs = {"v_max": v_max} if v_max is not None else {}
    if name == "via_poses":
        check("trajectory", name, [{"data": [t0["data"], t1["data"]]}], kwargs, ts)
    elif name == "arc":
        centre = {"data": [0.3, 0.0, 0.5]}
        check("trajectory", name, [t0, t1, T], dict(kwargs, centre=centre), ts)
    else:
        check("trajectory", name, [t0, t1, T], kwargs, ts)


@given(st.sampled_from(["robot", "pid", "quintic", "line"]), st.sampled_from(["truncate", "flip", "flip"]),
       st.integers(0, 10**6), st.integers(0, 255))
def test_fuzz_mutated_pickles(kind, mutation, position, value):
    check("pickle", kind, mutation, position, value, pickle_case=True)
