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
    kw = dict(max_restarts=5, rng_seed=7)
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
    with pytest.raises(ChunkError, match=r"chunk 2 \(items 20:30\) failed after 1 attempt.*NonFiniteError") as info:
        map_batch(robot, "fk", q, chunk_size=10, progress=False)
    assert isinstance(info.value.__cause__, armkit.NonFiniteError)


def test_argument_errors(robot):
    q = robot.random_configurations(10, seed=8)
    with pytest.raises(ValueError, match="same leading length"):
        map_batch(robot, "inverse_dynamics", q, q[:5], q, progress=False)
    with pytest.raises(ValueError, match="chunk_size"):
        map_batch(robot, "fk", q, chunk_size=0, progress=False)
    empty = map_batch(robot, "fk", q[:0], progress=False)
    assert empty.shape == robot.fk(q[:0]).shape


def test_bad_arguments_fail_before_any_task_is_sent(robot, monkeypatch):
    """Issue 20 item 12: no retries, no waiting; nothing reaches Ray (its submission is made to fail)."""
    import time

    import armkit.distributed as dist

    def no_tasks(_ray):
        raise AssertionError("a task was submitted")

    monkeypatch.setattr(dist, "_remote", no_tasks)
    q = robot.random_configurations(10, seed=9)
    t0 = time.perf_counter()
    with pytest.raises(AttributeError, match="has no method 'no_such_method'"):
        map_batch(robot, "no_such_method", q, progress=False)
    with pytest.raises(ValueError, match="cpus_per_task = 1000000: no node"):
        map_batch(robot, "fk", q, cpus_per_task=10**6, progress=False)
    with pytest.raises(ValueError, match="cpus_per_task = 3: no node"):
        map_batch(robot, "fk", q, cpus_per_task=3, progress=False)  # the local Ray has 2 CPUs
    with pytest.raises(ValueError, match="max_retries must be >= 0, got -1"):
        map_batch(robot, "fk", q, max_retries=-1, progress=False)
    with pytest.raises(ValueError, match="cpus_per_task must be >= 0"):
        map_batch(robot, "fk", q, cpus_per_task=-1, progress=False)
    with pytest.raises(TypeError, match="chunk_size must be an integer"):
        map_batch(robot, "fk", q, chunk_size=2.5, progress=False)
    with pytest.raises(TypeError, match="method must be a method name or a callable"):
        map_batch(robot, 42, q, progress=False)
    assert time.perf_counter() - t0 < 5.0  # each one is refused at once (the issue measured 3 s and > 60 s)


def test_an_empty_batch_returns_the_local_empty_result_and_keeps_the_thread_count(robot):
    before = armkit.get_num_threads()
    for method in ("fk", "ik_batch"):
        arr = robot.random_configurations(1, seed=10)[:0] if method == "fk" else np.zeros((0, 4, 4))
        out = map_batch(robot, method, arr, progress=False)
        local = getattr(robot, method)(arr)
        if isinstance(local, dict):
            assert out.keys() == local.keys() and all(out[k].shape == local[k].shape for k in local)
        else:
            assert out.shape == local.shape == (0, 4, 4)
    assert armkit.get_num_threads() == before


def _threads_used(robot, q):
    return np.full(len(q), armkit.get_num_threads(), dtype=float)


def test_cpus_per_task_sets_the_armkit_threads_of_each_task(robot):
    q = robot.random_configurations(6, seed=11)
    for cpus, expected in ((1, 1), (2, 2)):
        out = map_batch(robot, _threads_used, q, chunk_size=3, cpus_per_task=cpus, progress=False)
        assert np.array_equal(out, np.full(6, expected, dtype=float)), (cpus, out)


def test_the_progress_bar_counts_every_chunk(robot, capfd):
    q = robot.random_configurations(50, seed=12)
    out = map_batch(robot, "fk", q, chunk_size=10, progress=True)
    assert np.array_equal(out, robot.fk(q))
    err = capfd.readouterr().err
    # tqdm when installed ("5/5"), else the plain line "armkit.map_batch: 5/5 chunks"
    assert "5/5" in err, err[-500:]
    map_batch(robot, "fk", q, chunk_size=10, progress=False)
    assert "map_batch" not in capfd.readouterr().err


def test_a_simulation_batch_runs_through_a_callable_equal_to_the_local_run_batch(robot):
    """A Simulation does not pickle (the docstring says so); a callable that builds one in the task does,
    and its chunks equal the local run_batch."""
    q0 = np.stack([robot.neutral() + 0.05 * k for k in range(6)])
    local = _simulate(robot, q0)
    dist = map_batch(robot, _simulate, q0, chunk_size=4, progress=False)
    assert dist.shape == local.shape == (6, 20, robot.nq)
    assert np.array_equal(dist, local)


def _simulate(robot, q0):
    log = armkit.Simulation(robot, dt=1e-3, integrator="rk4").run_batch(0.02, q0=q0)
    return np.asarray(log.q)


def test_address_local_starts_its_own_ray_in_a_fresh_process(tmp_path):
    """`address` is handed to ray.init when Ray is not running yet: "local" starts a new local instance."""
    import subprocess
    import sys

    code = (
        "import numpy as np, ray, armkit\n"
        "from armkit.distributed import map_batch\n"
        "r = armkit.models.load('planar2r')\n"
        "q = r.random_configurations(8, seed=1)\n"
        "assert not ray.is_initialized()\n"
        "out = map_batch(r, 'fk', q, chunk_size=3, address='local', progress=False)\n"
        "assert ray.is_initialized() and np.array_equal(out, r.fk(q))\n"
        "print('ok')\n"
        "ray.shutdown()\n"
    )
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert res.returncode == 0 and res.stdout.strip().endswith("ok"), res.stderr[-3000:]


def test_ik_batch_under_load_equals_the_local_call_for_every_chunk_size(robot):
    """Issue 16 item 21: 2,000 targets, some unreachable, on a busy machine (a spinning process per core
    besides the Ray workers): the default budget counts iterations, so every chunking gives the local
    answer bit for bit."""
    import subprocess
    import sys

    targets = robot.fk(robot.random_configurations(2000, seed=13))
    targets[::97, 0, 3] += 5.0  # 5 m beyond the reach: unreachable for every configuration
    local = robot.ik_batch(targets)
    spinners = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(2)]
    try:
        for chunk_size in (300, 777, 2000):
            dist = map_batch(robot, "ik_batch", targets, chunk_size=chunk_size, progress=False)
            for k in local:
                assert np.array_equal(dist[k], local[k]), (chunk_size, k)
    finally:
        for p in spinners:
            p.kill()
            p.wait()
    assert local["success"].sum() >= 1970 and not local["success"][::97].all()
