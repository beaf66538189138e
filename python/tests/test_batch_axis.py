"""The leading batch axis on the redundancy, singularity and statics methods (README: every call that takes
`q` accepts `(n, nq)`): a batched call equals the single calls bit for bit, on 1 thread and on 2 (batches
past the parallel threshold run with the GIL released on the pool), and broadcasting works both ways.

Exceptions, by design: `null_space` and `singular_directions` return a list of per-item results for a
batch (their width varies with q); `ik`, `ik_all` and `ik_analytic` take one target (`ik_batch` is the
batched IK)."""

import numpy as np
import pytest

import armkit

N = 600  # above the parallel threshold of the cheap calls (512)


@pytest.fixture(scope="module", params=["panda", "ur5", "planar3r"])
def robot(request):
    return armkit.models.load(request.param)


@pytest.fixture(params=[1, 2])
def threads(request):
    before = armkit.get_num_threads()
    armkit.set_num_threads(request.param)
    yield request.param
    armkit.set_num_threads(before)


def states(robot, n, seed):
    rng = np.random.default_rng(seed)
    return robot.random_configurations(n, seed=seed), rng.uniform(-1, 1, (n, 6)), rng


def check_rows(batched, single_calls):
    assert len(batched) == len(single_calls)
    for b, s in zip(batched, single_calls):
        np.testing.assert_array_equal(b, s)


def test_array_methods_batched_equal_single_calls(robot, threads):
    q, v, rng = states(robot, N, 1)
    nq = robot.nq
    idx = [0, 1, N // 2, N - 1]
    for name, call, shape in [
        ("singular_values", lambda x: robot.singular_values(x), (min(6, nq),)),
        ("singular_values_local", lambda x: robot.singular_values(x, reference="local"), (min(6, nq),)),
        ("joint_torques_from_wrench", lambda x: robot.joint_torques_from_wrench(x, v[0]), (nq,)),
        ("diff_ik", lambda x: robot.diff_ik(x, v[0]), (nq,)),
        ("diff_ik_damped", lambda x: robot.diff_ik(x, v[0], damping=1e-2, reference="local"), (nq,)),
        ("diff_ik_limits", lambda x: robot.diff_ik(x, v[0], nullspace="joint_limits"), (nq,)),
        ("diff_ik_posture", lambda x: robot.diff_ik(x, v[0], nullspace="posture", gain=0.5), (nq,)),
    ]:
        out = call(q)
        assert out.shape == (N, *shape), name
        check_rows(out[idx], [call(q[i]) for i in idx])


def test_scalar_methods_batched_equal_single_calls(robot, threads):
    q, _, _ = states(robot, N, 2)
    for call in (robot.manipulability, robot.condition_number, lambda x: robot.condition_number(x, reference="local")):
        out = call(q)
        assert isinstance(out, np.ndarray) and out.shape == (N,)
        single = call(q[3])
        assert isinstance(single, float)
        assert out[3] == single
    flags = robot.is_singular(q)
    assert flags.dtype == bool and flags.shape == (N,)
    assert isinstance(robot.is_singular(q[0]), bool)
    np.testing.assert_array_equal(flags[:5], [robot.is_singular(x) for x in q[:5]])


def test_ellipsoids_batched(robot, threads):
    q, _, _ = states(robot, N, 3)
    for call in (robot.velocity_ellipsoid, robot.force_ellipsoid):
        axes, lengths = call(q)
        assert axes.shape == (N, 6, 6) and lengths.shape == (N, 6)
        for i in (0, N - 1):
            a, ln = call(q[i])
            np.testing.assert_array_equal(axes[i], a)
            np.testing.assert_array_equal(lengths[i], ln)


def test_variable_width_results_are_lists(robot, threads):
    q, _, _ = states(robot, N, 4)
    # a singular configuration in the batch too (a stretched arm, or the neutral one)
    q[5] = 0.0
    bases = robot.null_space(q)
    assert isinstance(bases, list) and len(bases) == N
    dirs = robot.singular_directions(q)
    assert isinstance(dirs, list) and len(dirs) == N
    for i in (0, 5, N - 1):
        np.testing.assert_array_equal(bases[i], robot.null_space(q[i]))
        t, j = robot.singular_directions(q[i])
        np.testing.assert_array_equal(dirs[i][0], t)
        np.testing.assert_array_equal(dirs[i][1], j)
        # the basis is a null space of J: J N = 0, N^T N = I
        jac = robot.jacobian(q[i])
        k = bases[i].shape[1]
        assert bases[i].shape == (robot.nq, k)
        np.testing.assert_allclose(jac @ bases[i], 0, atol=1e-6)
        np.testing.assert_allclose(bases[i].T @ bases[i], np.eye(k), atol=1e-12)


def test_batched_secondary_inputs_and_broadcast(robot):
    q, v, rng = states(robot, 20, 5)
    nq = robot.nq
    z = rng.uniform(-1, 1, (20, nq))
    w = rng.uniform(0.5, 2.0, (20, nq))
    qref = robot.random_configurations(20, seed=99)
    out = robot.diff_ik(q, v, weights=w, nullspace=z)
    check_rows(out, [robot.diff_ik(q[i], v[i], weights=w[i], nullspace=z[i]) for i in range(20)])
    out = robot.diff_ik(q, v, nullspace="posture", q_ref=qref)
    check_rows(out, [robot.diff_ik(q[i], v[i], nullspace="posture", q_ref=qref[i]) for i in range(20)])
    # one q, many twists; many q, one twist
    check_rows(robot.diff_ik(q[0], v), [robot.diff_ik(q[0], x) for x in v])
    tau = robot.joint_torques_from_wrench(q[0], v)
    assert tau.shape == (20, nq)
    check_rows(tau, [robot.joint_torques_from_wrench(q[0], x) for x in v])
    # tau = J^T F, against numpy's product (another summation order: to rounding)
    np.testing.assert_allclose(robot.joint_torques_from_wrench(q, v), np.einsum("nji,nj->ni", robot.jacobian(q), v),
                               atol=1e-13)
    # manipulability gradient as the secondary task, batched
    out = robot.diff_ik(q[:4], v[0], nullspace="manipulability")
    check_rows(out, [robot.diff_ik(x, v[0], nullspace="manipulability") for x in q[:4]])


def test_batch_errors(robot):
    q, v, _ = states(robot, 4, 6)
    with pytest.raises(armkit.ShapeError, match="batch lengths differ"):
        robot.diff_ik(q, v[:3])
    with pytest.raises(armkit.ShapeError, match="batch lengths differ"):
        robot.joint_torques_from_wrench(q[:2], v)
    bad = q.copy()
    bad[2, 0] = np.nan
    with pytest.raises(armkit.NonFiniteError, match="non-finite"):
        robot.manipulability(bad)
    with pytest.raises(armkit.ShapeError):
        robot.singular_values(q[:, :-1])
    with pytest.raises(armkit.ShapeError):
        robot.null_space(np.zeros((2, 3, robot.nq)))
