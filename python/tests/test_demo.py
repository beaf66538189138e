"""armkit demo: bad arguments give one line and exit code 2; the task planner puts the table where the tool
reaches it; the phase metrics are what their definitions say (checked on hand-made arrays)."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest

import armkit
from armkit import demo
from conftest import require


def run_cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "armkit", "demo", *args], capture_output=True, text=True,
                          cwd=cwd, timeout=300)


@pytest.mark.parametrize("args, message", [
    (["--robot", "no_such_robot"], "unknown robot 'no_such_robot'"),
    (["--robot", "/no/such/arm.urdf"], "no such URDF file"),
    (["--controller", "pid"], "unknown controller 'pid'"),
    (["--out", "/no/such/parent/out"], "the output folder's parent does not exist"),
    (["--robot", "planar2r"], "needs 6 or more"),
    (["--frobnicate"], "unrecognized arguments"),
])
def test_bad_arguments_give_one_line_and_exit_code_2(args, message, tmp_path):
    res = run_cli(*args, "--out", str(tmp_path / "out"), cwd=tmp_path) if "--out" not in args else run_cli(*args)
    assert res.returncode == 2, res.stderr
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1, res.stderr
    assert message in lines[0] and lines[0].startswith("armkit demo: error:")
    assert not (tmp_path / "out").exists()


def test_a_urdf_whose_tip_cannot_reach_the_table(tmp_path):
    # Six revolute joints about parallel z axes: the tool can never point down at a table.
    joints = []
    for k in range(6):
        joints.append(
            f'<joint name="j{k}" type="revolute"><parent link="l{k}"/><child link="l{k + 1}"/>'
            f'<origin xyz="{0.2 if k else 0} 0 0"/><axis xyz="0 0 1"/>'
            '<limit lower="-3" upper="3" effort="50" velocity="2"/></joint>')
    links = "".join(
        f'<link name="l{k}"><inertial><mass value="1"/><origin xyz="0.1 0 0"/>'
        '<inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>' for k in range(7))
    path = tmp_path / "flat.urdf"
    path.write_text(f'<robot name="flat">{links}{"".join(joints)}</robot>')
    res = run_cli("--robot", str(path), "--out", str(tmp_path / "out"))
    assert res.returncode == 2
    (line,) = res.stderr.strip().splitlines()
    assert "cannot reach a table" in line


@pytest.mark.parametrize("name", ["panda", "ur5", "iiwa14"])
def test_the_planned_task_is_reachable_within_limits(name):
    robot = armkit.models.load(name)
    scene = demo.plan_scene(robot)
    # The pre-contact configuration puts the tool at the pre-contact pose (independent check: FK).
    np.testing.assert_allclose(robot.fk(scene.q_pre), scene.pose(scene.pre), atol=1e-5)
    assert np.all(scene.q_pre >= robot.lower) and np.all(scene.q_pre <= robot.upper)
    # The tool points down, the slide lies on the table, 15 cm long.
    np.testing.assert_allclose(scene.pose(scene.pre)[:3, 2], [0, 0, -1], atol=1e-12)
    assert scene.slide_start[2] == pytest.approx(scene.table_z) and scene.slide_end[2] == pytest.approx(scene.table_z)
    assert np.linalg.norm(scene.slide_end - scene.slide_start) == pytest.approx(demo.SLIDE_M)
    assert scene.pre[2] - scene.table_z == pytest.approx(demo.PRE_HEIGHT)


def test_phase_metrics_follow_their_definitions():
    n = 1001
    t = np.linspace(0.0, 1.0, n)
    nq = 3
    q = np.zeros((n, nq))
    qd = np.ones((n, nq)) * 0.5
    tau = np.zeros((n, nq))
    tau[:, 1] = 40.0 * np.sin(2 * np.pi * t)
    tau[:, 2] = 2.0
    effort = np.array([100.0, 80.0, np.inf])
    ee = np.tile(np.eye(4), (n, 1, 1))
    ee[:, 0, 3] = 0.003 * np.sin(2 * np.pi * t)  # a 3 mm sine on x
    angle = 0.01 * t
    ee[:, :3, :3] = [[[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]] for a in angle]
    p_ref = np.zeros((n, 3))
    r_ref = np.tile(np.eye(3), (n, 1, 1))
    force = 10.0 + 0.2 * np.sin(20 * np.pi * t)
    window = t >= 0.5
    row = demo.phase_metrics("p", "law", t, q, qd, tau, ee, force, p_ref, r_ref, effort, 3, wall=0.5,
                             force_window=window)
    assert row["pos_max_m"] == pytest.approx(0.003, rel=1e-4)
    assert row["pos_rms_m"] == pytest.approx(0.003 / np.sqrt(2), rel=1e-3)
    assert row["ori_max_rad"] == pytest.approx(0.01, rel=1e-6)
    assert row["ori_rms_rad"] == pytest.approx(0.01 / np.sqrt(3), rel=1e-3)
    assert row["peak_torque_ratio"] == pytest.approx(0.5, rel=1e-4) and row["peak_torque_joint"] == 1
    assert row["force_mean_N"] == pytest.approx(np.mean(force[window]))
    assert row["force_std_N"] == pytest.approx(0.2 / np.sqrt(2), rel=2e-2)
    assert row["force_error_pct"] == pytest.approx(100 * abs(np.mean(force[window]) - 10) / 10)
    assert row["saturations"] == 3
    # Work: |tau . qd| integrated: 0.5 (|40 sin| + 2) over 1 s = 0.5 (80 / pi + 2).
    assert row["work_J"] == pytest.approx(0.5 * (80 / np.pi + 2), rel=2e-3)
    assert row["realtime_factor"] == pytest.approx(2.0)
    # Tangential errors only: a z offset does not count when the axes are x and y.
    ee2 = ee.copy()
    ee2[:, 2, 3] = -0.001
    row2 = demo.phase_metrics("p", "law", t, q, qd, tau, ee2, force, p_ref, r_ref, effort, 0, wall=1.0,
                              position_axes=(0, 1))
    assert row2["pos_max_m"] == pytest.approx(0.003, rel=1e-4) and row2["force_mean_N"] is None
    table = demo.format_table([row, row2])
    assert table.count("\n") == 3 and "50.0 %" in table and "(xy)" in table


def test_rotation_angle_is_the_geodesic_distance():
    rng = np.random.default_rng(0)
    axes = rng.standard_normal((20, 3))
    angles = rng.uniform(0, np.pi, 20)
    rots = np.array([armkit.spatial.axis_angle_to_matrix(a, th) for a, th in zip(axes, angles)])
    base = np.array([armkit.spatial.axis_angle_to_matrix(a, 0.4) for a in rng.standard_normal((20, 3))])
    got = demo.rotation_angle(base, base @ rots)
    np.testing.assert_allclose(got, angles, atol=1e-7)


def test_demo_end_to_end_writes_the_folder_and_meets_the_targets(tmp_path):
    require("matplotlib")
    out = tmp_path / "armkit-demo"
    res = run_cli("--json", "--out", str(out), cwd=tmp_path)
    assert res.returncode == 0, res.stderr[-2000:]
    table = json.loads(res.stdout)
    assert "simulating" in res.stderr and "100%" in res.stderr  # the progress bar, on standard error
    assert [p["duration_s"] for p in table["phases"]] == [d for _, d in demo.PHASES]
    assert [p["phase"] for p in table["phases"]] == [name for name, _ in demo.PHASES]
    for name in ("joints.png", "errors.png", "path.png", "force.png", "torques.png", "manipulability.png"):
        png = (out / name).read_bytes()
        assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 5000, name
    html = (out / "report.html").read_text()
    assert all(f'src="{n}"' in html for n in ("joints.png", "path.png", "force.png")) and html.count("<tr>") == 6
    summary = json.loads((out / "summary.json").read_text())
    assert summary["phases"] == table["phases"]
    # Independent checks on the raw arrays of log.npz (not on the table).
    log = np.load(out / "log.npz")
    t, f, ee, bounds = log["t"], log["force_z"], log["ee_pose"], log["phase_bounds"]
    assert np.all(np.diff(t) > 0), "time runs forward across the phases"
    robot = armkit.models.load("panda")
    scene = demo.plan_scene(robot)
    # Phase 1 ends at the pre-contact pose (FK of the simulated q).
    end1 = bounds[1] - 1
    np.testing.assert_allclose(robot.fk(log["q"][end1])[:3, 3], scene.pre, atol=2e-3)
    # Contact holds 10 N within 1 %: the mean normal force of the hold windows, from the contact wrench.
    for k, (a, b) in ((2, (1.5, 2.0)), (3, (0.3, 3.0))):
        lo, hi = bounds[k], bounds[k + 1]
        t_local = t[lo:hi] - t[lo]
        window = (t_local >= a) & (t_local <= b)
        mean = f[lo:hi][window].mean()
        assert abs(mean - demo.FORCE_N) < 0.01 * demo.FORCE_N, (k, mean)
        assert table["phases"][k]["force_mean_N"] == pytest.approx(mean, rel=1e-4)  # window edges may round
        assert np.all(log["contact_wrench"][lo:hi][window][:, 2] > 0), "the tool stays in contact"
    # The slide moves the tool 15 cm along the table; the retract lifts it off (no force at the end).
    lo, hi = bounds[3], bounds[4]
    assert np.linalg.norm(ee[hi - 1, :2, 3] - ee[lo, :2, 3]) == pytest.approx(demo.SLIDE_M, abs=3e-3)
    assert f[-1] == 0.0 and ee[-1, 2, 3] > scene.table_z + 0.05
    # Tracking targets in free motion: a few millimetres and milliradians at most.
    for row in table["phases"][:2] + table["phases"][4:]:
        assert row["pos_max_m"] < 5e-3 and row["ori_max_rad"] < 2e-2, row
    assert all(row["peak_torque_ratio"] <= 1.0 for row in table["phases"])
