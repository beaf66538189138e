"""Huge models and long runs: a 20,000-link URDF loads quickly in linear memory (measured in a fresh
interpreter), oversized documents are refused, and long runs of IK and batched RNEA keep the resident
memory flat."""

import functools
import json
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import armkit
from conftest import skip_or_fail

LINK = 0.01


def chain_urdf(n):
    """A planar chain of n continuous z joints, 1 cm links, 0.1 kg at each link's midpoint."""
    parts = ['<robot name="chain"><link name="l0"/>']
    for i in range(1, n + 1):
        parts.append(
            f'<link name="l{i}"><inertial><origin xyz="{LINK / 2} 0 0"/><mass value="0.1"/>'
            '<inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial></link>'
            f'<joint name="j{i}" type="continuous"><parent link="l{i - 1}"/><child link="l{i}"/>'
            f'<origin xyz="{LINK if i > 1 else 0} 0 0"/><axis xyz="0 0 1"/></joint>'
        )
    parts.append("</robot>")
    return "\n".join(parts)


def rss_bytes():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def needs_proc(test):
    """Runs `test` only where /proc/self/statm exists (Linux): a skip elsewhere, a failure when CI is set."""

    def wrapper(*args, **kwargs):
        if not os.path.exists("/proc/self/statm"):
            skip_or_fail("needs Linux /proc")
        return test(*args, **kwargs)

    return functools.wraps(test)(wrapper)

PROBE = textwrap.dedent(
    """
    import json, os, sys, time
    import numpy as np
    import armkit
    path = sys.argv[1]
    def rss():
        with open("/proc/self/statm") as f:
            return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")
    base = rss()
    t0 = time.perf_counter()
    robot = armkit.Robot.from_urdf(path)
    load = time.perf_counter() - t0
    q = np.full(robot.nq, 1e-3)
    T = robot.fk(q)
    tau = robot.inverse_dynamics(q, 0 * q, 0 * q)
    # VmHWM: the peak of this process's own memory map (ru_maxrss would include the RSS of the parent at
    # fork time, which Linux carries across exec: the pytest process's size, not the load's)
    with open("/proc/self/status") as f:
        peak = next(int(l.split()[1]) * 1024 for l in f if l.startswith("VmHWM:"))
    print(json.dumps({"nq": robot.nq, "load_s": load, "growth": peak - base, "x": float(T[0, 3]),
                      "tau0": float(tau[0])}))
    """
)


@needs_proc
def test_20000_link_urdf_loads_fast_in_linear_memory(tmp_path):
    # the regression: 20,000 links did not load in 20 s and 4,000 already took 640 MB
    path = tmp_path / "chain20000.urdf"
    path.write_text(chain_urdf(20_000))
    assert path.stat().st_size > 2_000_000
    out = subprocess.run([sys.executable, "-c", PROBE, str(path)], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    r = json.loads(out.stdout)
    assert r["nq"] == 20_000
    # target: under 2 s and 500 MB; measured 0.62-0.67 s and 63 MB. The time bound is generous (noisy CI).
    assert r["growth"] < 500e6, f"peak RSS growth {r['growth'] / 1e6:.0f} MB"
    assert r["load_s"] < 10.0, f"from_urdf took {r['load_s']:.1f} s"
    # FK at q = 1e-3 everywhere: x = sum_k LINK cos(k * 1e-3) over the 19,999 link offsets
    k = np.arange(1, 20_000)
    assert r["x"] == pytest.approx(LINK * np.cos(k * 1e-3).sum(), rel=1e-9)
    assert np.isfinite(r["tau0"])


def test_1000_link_chain_fk_and_static_torques_match_closed_forms():
    robot = armkit.Robot.from_urdf(chain_urdf(1000))
    robot.gravity = [0.0, -9.81, 0.0]
    q = 0.01 * np.sin(np.arange(1000))
    th = np.cumsum(q)
    # joint i sits at the end of link i-1 (joint 0 at the origin)
    px = np.concatenate([[0.0], np.cumsum(LINK * np.cos(th[:-1]))])
    py = np.concatenate([[0.0], np.cumsum(LINK * np.sin(th[:-1]))])
    T = robot.fk(q, frame="l1000")
    assert np.allclose(T[:2, 3], [px[-1], py[-1]], atol=1e-10)
    cx = px + 0.5 * LINK * np.cos(th)
    # holding every link against gravity -y: tau_i = m g sum_{k >= i} (c_k - p_i)_x
    suffix = np.cumsum(cx[::-1])[::-1]
    expected = 0.1 * 9.81 * (suffix - (1000 - np.arange(1000)) * px)
    tau = robot.inverse_dynamics(q, 0 * q, 0 * q)
    assert np.allclose(tau, expected, rtol=1e-9, atol=1e-9 * abs(expected[0]))
    # and the batched path agrees with the single calls bit for bit
    Q = np.stack([q, -q, 0.5 * q])
    assert np.array_equal(robot.inverse_dynamics(Q, 0 * Q, 0 * Q)[0], tau)


def test_oversized_and_overlong_descriptions_are_refused(tmp_path):
    big = tmp_path / "big.urdf"
    with open(big, "w") as f:
        f.write('<robot name="r"><link name="a"/>')
        f.write(" " * (16 << 20))
        f.write("</robot>")
    with pytest.raises(armkit.UrdfError, match="limit of 16 MiB"):
        armkit.Robot.from_urdf(big)
    with pytest.raises(armkit.UrdfError, match="limit of 16 MiB"):
        armkit.Robot.from_urdf(big.read_text())
    with pytest.raises(armkit.ModelError, match="limit of 100000"):
        armkit.Robot.from_dh([(0.01, 0.0, 0.0, 0.0)] * 100_001)


@needs_proc
def test_long_runs_keep_memory_flat():
    robot = armkit.models.load("panda")
    rng = np.random.default_rng(0)
    # warm up every path once (allocator pools, thread pool, numpy caches)
    Q = robot.random_configurations(10_000, seed=1)
    Z = np.zeros_like(Q)
    targets = robot.fk(robot.random_configurations(1000, seed=2))
    robot.inverse_dynamics(Q, Z, Z)
    robot.ik_batch(targets[:100], max_time=0.002)
    for _ in range(20):
        robot.ik(targets[0])
    before = rss_bytes()
    # 1,000,000 batched RNEA states
    for _ in range(100):
        robot.inverse_dynamics(Q, rng.normal(size=Q.shape), Z)
    # 100,000 IK solves: 99,000 in batches, 1,000 single calls
    solved = 0
    for rep in range(99):
        r = robot.ik_batch(targets, max_time=0.002, rng_seed=rep)
        solved += r["success"].sum()
    for k in range(1000):
        solved += robot.ik(targets[k], max_time=0.002).success
    growth = rss_bytes() - before
    assert solved > 0.9 * 100_000
    assert growth < 5e6, f"resident memory grew {growth / 1e6:.1f} MB"


@needs_proc
def test_a_million_simulation_steps_keep_memory_flat():
    from armkit import control

    robot = armkit.models.load("panda")
    sim = armkit.Simulation(robot, dt=1e-3)
    ctrl = control.PDGravity(robot, kp=100.0, kd=10.0, reference=robot.neutral() + 0.1)
    sim.run(20.0, controller=ctrl, q0=robot.neutral(), record_every=1000)  # warm up
    before = rss_bytes()
    log = None
    for _ in range(10):
        log = sim.run(100.0, controller=ctrl, q0=robot.neutral(), record_every=10_000)  # 100,000 steps each
    growth = rss_bytes() - before
    assert len(log) == 10 and np.all(np.isfinite(log.q))
    # the loop settled near its reference (the URDF's friction leaves a few mrad): the run really happened
    assert np.allclose(log.q[-1], robot.neutral() + 0.1, atol=5e-3)
    assert growth < 5e6, f"resident memory grew {growth / 1e6:.1f} MB over 1,000,000 steps"
