"""armkit.distributed.map_batch on a local Ray instance (ray.init(num_cpus=2)): results bit-identical to
the local batched call, in input order, with the same shapes; transient task failures retried; a chunk
that keeps failing (or gets bad input) raises ChunkError with its index. Skipped without Ray (a failure when CI is set)."""

import os

import numpy as np
import pytest

from conftest import require

ray = require("ray")  # in the test extra: CI runs these on a local Ray instance

import armkit  # noqa: E402
from armkit.distributed import ChunkError, chunks_of, map_batch  # noqa: E402


@pytest.fixture(scope="module", autouse=True)
def local_ray():
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, ignore_reinit_error=True)
    yield
    ray.shutdown()


@pytest.fixture(scope="module")
def robot():
    r = armkit.models.load("panda")
    t = np.eye(4)
    t[:3, 3] = [0.0, 0.02, 0.1]
    r.add_frame("tool", r.end_effector, t)
    r.gravity = [0.0, 0.1, -9.8]
    return r


def test_dynamics_and_kinematics_match_the_local_batch(robot):
    q = robot.random_configurations(2503, seed=1)  # not a multiple of the chunk size
    rng = np.random.default_rng(2)
    qd, qdd = rng.normal(size=q.shape), rng.normal(size=q.shape)
    for method, args, kw in [
        ("inverse_dynamics", (q, qd, qdd), {}),
        ("forward_dynamics", (q, qd, qdd), {}),
        ("jacobian", (q,), {"frame": "tool", "reference": "local"}),
        ("fk", (q,), {}),
        ("mass_matrix", (q,), {}),
    ]:
        local = getattr(robot, method)(*args, **kw)
        dist = map_batch(robot, method, *args, chunk_size=400, progress=False, **kw)
        assert dist.shape == local.shape, method
        assert np.array_equal(dist, local), method


def test_ik_batch_dict_results_equal_the_local_call(robot):
    targets = robot.fk(robot.random_configurations(60, seed=3))
    targets[::7] = robot.fk(robot.upper + 1.0)  # some unreachable-within-limits targets, with restarts
    # iterations and restarts, not time, bound each solve: the local result is deterministic
    kw = dict(max_time=30.0, max_restarts=5, rng_seed=7)
    local = robot.ik_batch(targets, **kw)
    # item i uses rng_seed + i locally; map_batch offsets each chunk's seed to match
    dist = map_batch(robot, "ik_batch", targets, chunk_size=7, progress=False, **kw)
    assert dist.keys() == local.keys()
    for k in local:
        assert dist[k].shape == local[k].shape, k
        assert np.array_equal(dist[k], local[k]), k
    assert local["restarts"].max() > 0  # the seeds mattered


def test_order_is_kept_with_many_small_chunks(robot):
    q = robot.random_configurations(97, seed=4)
    assert np.array_equal(map_batch(robot, "fk", q, chunk_size=1, progress=False), robot.fk(q))
    assert len(chunks_of(97, 10)) == 10 and chunks_of(97, 10)[-1] == (90, 97)


def _flaky(robot, q, *, marker_dir, fail_chunk_first_row):
    # fails on the first attempt of the chunk whose first row is `fail_chunk_first_row`
    # (attempts counted in a file: each attempt may run in another worker process)
    if np.array_equal(q[0], fail_chunk_first_row):
        path = os.path.join(marker_dir, "attempts")
        n = int(open(path).read()) if os.path.exists(path) else 0
        with open(path, "w") as f:
            f.write(str(n + 1))
        if n == 0:
            raise RuntimeError("transient failure")
    return robot.gravity_torques(q)


def test_a_transient_failure_is_retried(robot, tmp_path):
    q = robot.random_configurations(100, seed=5)
    out = map_batch(
        robot, _flaky, q, chunk_size=25, progress=False, marker_dir=str(tmp_path), fail_chunk_first_row=q[50]
    )
    assert np.array_equal(out, robot.gravity_torques(q))
    assert open(tmp_path / "attempts").read() == "2"


def _always_fails(robot, q):
    if len(q) and q[0, 0] == 123.0:
        raise RuntimeError("this chunk is broken")
    return robot.fk(q)


def test_a_chunk_that_keeps_failing_raises_with_its_index(robot):
    q = robot.random_configurations(40, seed=6)
    q[30, 0] = 123.0  # first row of chunk 3 (chunk_size 10)
    with pytest.raises(ChunkError, match=r"chunk 3 \(items 30:40\) failed after 3 attempt") as info:
        map_batch(robot, _always_fails, q, chunk_size=10, max_retries=2, progress=False)
    assert info.value.index == 3 and info.value.attempts == 3
    assert isinstance(info.value.__cause__, RuntimeError)


def test_bad_input_fails_at_once_with_the_armkit_error(robot):
    q = robot.random_configurations(40, seed=7)
    q[25, 2] = np.nan
    with pytest.raises(ChunkError, match=r"chunk 2 \(items 20:30\) failed after 1 attempt.*ShapeError") as info:
        map_batch(robot, "fk", q, chunk_size=10, progress=False)
    assert isinstance(info.value.__cause__, armkit.ShapeError)


def test_argument_errors(robot):
    q = robot.random_configurations(10, seed=8)
    with pytest.raises(ValueError, match="same leading length"):
        map_batch(robot, "inverse_dynamics", q, q[:5], q, progress=False)
    with pytest.raises(ValueError, match="chunk_size"):
        map_batch(robot, "fk", q, chunk_size=0, progress=False)
    empty = map_batch(robot, "fk", q[:0], progress=False)
    assert empty.shape == robot.fk(q[:0]).shape
