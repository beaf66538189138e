"""The Python contract of inverse kinematics, redundancy, singularity analysis and statics: shapes,
dtypes, errors, limits, determinism, batching, and identities checked against `fk` and `jacobian`."""

import numpy as np
import pytest

import armkit


@pytest.fixture(scope="module")
def panda():
    return armkit.models.load("panda")


@pytest.fixture(scope="module")
def ur5():
    return armkit.models.load("ur5")


def rot_err(a, b):
    c = np.clip((np.trace(a[:3, :3].T @ b[:3, :3]) - 1) / 2, -1, 1)
    return np.arccos(c)


def within(robot, q):
    return np.all(q >= robot.lower) and np.all(q <= robot.upper)


def test_ik_reaches_random_targets(panda):
    qs = panda.random_configurations(20, seed=1)
    for i, q in enumerate(qs):
        target = panda.fk(q)
        r = panda.ik(target, rng_seed=i, max_time=1.0)
        assert r.success and bool(r)
        assert r.q.shape == (panda.nq,) and r.q.dtype == np.float64
        assert within(panda, r.q)
        x = panda.fk(r.q)
        assert np.linalg.norm(x[:3, 3] - target[:3, 3]) <= 1e-6 and rot_err(x, target) <= 1e-6
        assert r.position_error <= 1e-6 and r.rotation_error <= 1e-6
        assert isinstance(r.iterations, int) and isinstance(r.restarts, int)
    assert "IkResult(success=True" in repr(r)


MODES = [
    ("pose", {}),
    ("position", dict(mode="position")),
    ("orientation", dict(mode="orientation")),
    ("masked", dict(weights=[1, 1, 1, 1, 1, 0], error_frame="local")),
    ("weighted", dict(weights=[3.0, 0.5, 1.0, 2.0, 0.2, 1.0])),
    ("weighted_local", dict(weights=[1.0, 2.0, 0.5, 0.0, 1.0, 1.0], error_frame="local")),
]


def test_ik_modes_and_weights(panda):
    target = panda.fk(panda.random_configurations(1, seed=3)[0])
    r = panda.ik(target, mode="position", max_time=1.0)
    assert r.success and np.linalg.norm(panda.fk(r.q)[:3, 3] - target[:3, 3]) <= 1e-6
    r = panda.ik(target, mode="orientation", max_time=1.0)
    assert r.success and rot_err(panda.fk(r.q), target) <= 1e-6
    r = panda.ik(target, weights=[1, 1, 1, 1, 1, 0], error_frame="local", max_time=1.0)
    x = panda.fk(r.q)
    assert r.success and np.allclose(x[:3, 2], target[:3, 2], atol=1e-5)


@pytest.mark.parametrize("name, kw", MODES, ids=[m[0] for m in MODES])
@pytest.mark.parametrize("robot_name", ["panda", "ur5", "iiwa14"])
def test_ik_stays_within_limits_in_every_mode(robot_name, name, kw):
    robot = armkit.models.load(robot_name)
    targets = robot.fk(robot.random_configurations(12, seed=21))
    # from seeds at and near the limits, and unreachable targets too (the best answer must stay inside)
    seeds = np.vstack([robot.lower + 1e-9, robot.upper - 1e-9, robot.random_configurations(10, seed=22)])
    far = np.eye(4)
    far[:3, 3] = [2.5, -1.0, 0.4]
    for i, t in enumerate(list(targets) + [far]):
        # no wall-clock budget binds (a loaded CI machine must not turn a solve into a failure): the
        # restarts bound the unreachable target's work
        r = robot.ik(t, seed=seeds[i % len(seeds)], rng_seed=i, max_time=30.0, max_restarts=50, **kw)
        assert within(robot, r.q), (name, i, r.q)
        if i < len(targets):
            assert r.success, (name, i)
        else:
            assert r.success == (name == "orientation"), (name, r)
    out = robot.ik_batch(np.concatenate([targets, far[None]]), seeds=seeds[:13] if len(seeds) >= 13 else None,
                         max_time=30.0, max_restarts=50, **kw)
    q = out["q"]
    assert np.all(q >= robot.lower) and np.all(q <= robot.upper), name
    # the far target is out of reach in every mode that weighs a position axis
    assert out["success"][:-1].all() and out["success"][-1] == (name == "orientation")


def test_ik_unreachable_and_deterministic(panda):
    far = np.eye(4)
    far[0, 3] = 3.0
    a = panda.ik(far, max_time=10.0, max_iterations=300, rng_seed=5)
    b = panda.ik(far, max_time=10.0, max_iterations=300, rng_seed=5)
    assert not a.success and within(panda, a.q)
    np.testing.assert_array_equal(a.q, b.q)


def test_ik_bad_input(panda):
    good = panda.fk(panda.neutral())
    with pytest.raises(armkit.ShapeError):
        panda.ik(good, seed=np.zeros(3))
    with pytest.raises(armkit.ArmkitError):
        q = panda.neutral().copy()
        q[3] = 1.0
        panda.ik(good, seed=q)
    bad = good.copy()
    bad[0, 3] = np.nan
    with pytest.raises(armkit.NonFiniteError):
        panda.ik(bad)
    with pytest.raises(armkit.UnknownNameError):
        panda.ik(good, frame="no_such_frame")
    with pytest.raises(ValueError):
        panda.ik(good, mode="sideways")
    with pytest.raises(armkit.ShapeError):
        panda.ik(good, weights=[1, 1, 1])


def test_ik_batch_matches_single(panda):
    qs = panda.random_configurations(16, seed=7)
    targets = panda.fk(qs)
    out = panda.ik_batch(targets, max_time=1.0, rng_seed=10)
    assert out["q"].shape == (16, panda.nq) and out["success"].dtype == np.bool_
    assert out["success"].all()
    for i in range(16):
        r = panda.ik(targets[i], max_time=1.0, rng_seed=10 + i)
        np.testing.assert_allclose(out["q"][i], r.q, atol=1e-12)
    # shared and per-target seeds
    seed = panda.neutral()
    out2 = panda.ik_batch(targets, seeds=seed, max_time=1.0)
    out3 = panda.ik_batch(targets, seeds=np.tile(seed, (16, 1)), max_time=1.0)
    np.testing.assert_array_equal(out2["q"], out3["q"])
    with pytest.raises(armkit.ShapeError):
        panda.ik_batch(targets, seeds=np.tile(seed, (3, 1)))


def test_ik_analytic_and_ik_all_on_ur5(ur5):
    q = np.array([0.3, -1.1, 1.4, -0.6, 1.2, 0.4])
    target = ur5.fk(q)
    wrap = lambda a: (a + np.pi) % (2 * np.pi) - np.pi
    lo, hi = ur5.lower, ur5.upper
    # default: the distinct branches within limits, as many as ik_all finds (8 on a UR5)
    branches = ur5.ik_analytic(target)
    assert branches.shape == (8, 6)
    for b in branches:
        np.testing.assert_allclose(ur5.fk(b), target, atol=1e-9)
        assert np.all(b >= lo) and np.all(b <= hi)
    for i in range(8):
        for j in range(i):
            assert np.abs(wrap(branches[i] - branches[j])).max() > 1e-6  # distinct modulo 2 pi
    # the former unfiltered spelling: the same branches, wrapped to (-pi, pi]
    wrapped = ur5.ik_analytic(target, copies=False)
    assert wrapped.shape == (8, 6)
    np.testing.assert_allclose(wrap(branches), wrap(wrapped), atol=1e-12)
    # aliases=True: every in-limit 2 pi alias, each of which wraps onto one default branch
    aliases = ur5.ik_analytic(target, aliases=True)
    assert aliases.shape == (8 * 64, 6)  # limits +-2 pi: each joint has 2 aliases
    np.testing.assert_array_equal(ur5.ik_analytic(target, copies=True), aliases)
    assert np.all(aliases >= lo) and np.all(aliases <= hi)
    for a in aliases[::37]:
        np.testing.assert_allclose(ur5.fk(a), target, atol=1e-9)
        assert min(np.abs(wrap(a - b)).max() for b in branches) < 1e-9
    all_ = ur5.ik_all(target, attempts=300, rng_seed=1)
    assert all_.shape == branches.shape
    for b in branches:
        assert min(np.abs(wrap(s - b)).max() for s in all_) < 1e-3
    with pytest.raises(armkit.ArmkitError):
        armkit.models.load("panda").ik_analytic(np.eye(4))
    with pytest.raises(armkit.ShapeError):
        ur5.ik_analytic(np.stack([target, target]))


def test_ik_analytic_respects_narrow_limits():
    # the embedded UR5 with the elbow limited to [0, pi]: of the 8 branches, those with the elbow in
    # (-pi, 0) (elbow down, mod 2 pi) have no in-limit alias and are dropped; the rest stay, one row each
    import os
    import re

    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "models", "ur5.urdf")
    with open(path) as f:
        text = f.read()
    a = text.index('<joint name="elbow_joint"')
    b = text.index("</joint>", a)
    elbow = re.sub(r'lower="[^"]*"', 'lower="0.0"', text[a:b])
    elbow = re.sub(r'upper="[^"]*"', f'upper="{np.pi}"', elbow)
    robot = armkit.Robot.from_urdf(text[:a] + elbow + text[b:], tip="tool0")
    assert robot.lower[2] == 0.0 and robot.upper[2] == np.pi
    target = robot.fk(np.array([0.3, -1.1, 1.4, -0.6, 1.2, 0.4]))
    wrapped = robot.ik_analytic(target, copies=False)
    kept = robot.ik_analytic(target)
    expect = [w for w in wrapped if 0.0 <= w[2] <= np.pi]
    assert 0 < len(kept) == len(expect) < len(wrapped)
    np.testing.assert_allclose(np.sort(kept[:, 2]), np.sort([w[2] for w in expect]), atol=1e-12)
    assert np.all(kept >= robot.lower) and np.all(kept <= robot.upper)
    for k in kept:
        np.testing.assert_allclose(robot.fk(k), target, atol=1e-9)


def test_diff_ik_nullspace(panda):
    q = panda.random_configurations(1, seed=2)[0]
    v = np.array([0.1, -0.2, 0.05, 0.3, 0.0, -0.1])
    j = panda.jacobian(q)
    qd = panda.diff_ik(q, v)
    np.testing.assert_allclose(j @ qd, v, atol=1e-10)
    qd0 = np.linspace(-1, 1, panda.nq)
    qd2 = panda.diff_ik(q, v, damping=0.01, weights=np.full(panda.nq, 2.0), qd0=qd0)
    qd1 = panda.diff_ik(q, v, damping=0.01, weights=np.full(panda.nq, 2.0))
    np.testing.assert_allclose(j @ (qd2 - qd1), 0, atol=1e-10)


def test_singularity_and_statics(ur5):
    q = np.array([0.4, -0.9, 0.0, -1.1, 0.8, 0.3])  # elbow outstretched
    s = ur5.singular_values(q)
    assert s.shape == (6,) and np.all(np.diff(s) <= 0) and s[-1] < 1e-9
    assert ur5.is_singular(q) and not ur5.is_singular(np.array([0.4, -0.9, 1.0, -1.1, 0.8, 0.3]))
    assert ur5.manipulability(q) < 1e-9
    task, joint = ur5.singular_directions(q, tol=1e-9)
    assert task.shape == (6, 1) and joint.shape == (6, 1)
    j = ur5.jacobian(q)
    np.testing.assert_allclose(j @ joint[:, 0], 0, atol=1e-9)
    tau = ur5.joint_torques_from_wrench(q, task[:, 0])
    np.testing.assert_allclose(tau, 0, atol=1e-9)
    w = np.array([1.0, -2.0, 3.0, 0.1, 0.2, -0.3])
    np.testing.assert_allclose(ur5.joint_torques_from_wrench(q, w), j.T @ w, atol=1e-12)
    np.testing.assert_allclose(
        ur5.joint_torques_from_wrench(q, w, reference="local"), ur5.jacobian(q, reference="local").T @ w, atol=1e-12
    )
    with pytest.raises(armkit.ShapeError):
        ur5.joint_torques_from_wrench(q, w[:5])


@pytest.mark.parametrize("task", ["posture", "joint_limits", "manipulability"])
def test_named_nullspace_tasks_keep_the_tool_still_and_improve_their_objective(panda, task):
    rng = np.random.default_rng(7)
    lo, hi = panda.lower, panda.upper
    mid = 0.5 * (lo + hi)

    def objective(q):
        if task == "posture":
            return -0.5 * np.sum((q - mid) ** 2)
        if task == "joint_limits":
            return -np.sum(((q - mid) / (hi - lo)) ** 2)
        return panda.manipulability(q)

    improved = 0
    for q in panda.random_configurations(8, seed=3):
        v = rng.uniform(-0.1, 0.1, 6)
        qd_primary = panda.diff_ik(q, v)
        qd = panda.diff_ik(q, v, nullspace=task, gain=0.5)
        J = panda.jacobian(q)
        # the secondary motion lies in the null space: the frame twist is unchanged
        np.testing.assert_allclose(J @ qd, J @ qd_primary, atol=1e-9)
        # and following only the secondary motion raises the objective
        qn = panda.diff_ik(q, np.zeros(6), nullspace=task, gain=0.5)
        assert np.linalg.norm(J @ qn) < 1e-9
        dt = 1e-3
        improved += objective(q + dt * qn) > objective(q)
    assert improved == 8


def test_nullspace_argument_errors(panda):
    q = panda.neutral()
    with pytest.raises(ValueError, match="nullspace 'centre'"):
        panda.diff_ik(q, np.zeros(6), nullspace="centre")
    with pytest.raises(ValueError, match="either"):
        panda.diff_ik(q, np.zeros(6), nullspace="posture", qd0=np.zeros(panda.nq))
    with pytest.raises(armkit.ShapeError):
        panda.diff_ik(q, np.zeros(6), nullspace=np.zeros(3))


def test_condition_number_null_space_and_ellipsoids(ur5, panda):
    # a generic UR5 pose: full rank, empty null space, ellipsoid lengths = singular values
    q = np.array([0.3, -1.2, 1.4, -0.7, 1.1, 0.4])
    s = ur5.singular_values(q)
    assert ur5.condition_number(q) == pytest.approx(s[0] / s[-1], rel=1e-12)
    assert ur5.null_space(q).shape == (6, 0)
    axes, lengths = ur5.velocity_ellipsoid(q)
    np.testing.assert_allclose(np.sort(lengths)[::-1], s, rtol=1e-9)
    np.testing.assert_allclose(axes.T @ axes, np.eye(6), atol=1e-9)
    J = ur5.jacobian(q)
    for i in range(6):  # J J^T u_i = sigma_i^2 u_i
        np.testing.assert_allclose(J @ J.T @ axes[:, i], lengths[i] ** 2 * axes[:, i], atol=1e-9)
    faxes, flengths = ur5.force_ellipsoid(q)
    np.testing.assert_allclose(flengths * lengths, np.ones(6), rtol=1e-9)
    # the UR5 with the wrist aligned (q5 = 0) is singular: one lost direction, one null-space motion
    qs = q.copy()
    qs[4] = 0.0
    assert ur5.condition_number(qs) > 1e8
    n = ur5.null_space(qs)
    assert n.shape == (6, 1)
    np.testing.assert_allclose(ur5.jacobian(qs) @ n, 0.0, atol=1e-9)
    _, fl = ur5.force_ellipsoid(qs)
    assert np.max(fl) > 1e6  # 1/sigma with sigma at rounding level (sigma^2 ~ 1e-16)
    # a redundant arm always has a null space of dimension nq - 6 away from singularities
    qp = panda.random_configurations(1, seed=11)[0]
    npan = panda.null_space(qp)
    assert npan.shape == (7, 1)
    np.testing.assert_allclose(panda.jacobian(qp) @ npan, 0.0, atol=1e-9)
