"""armkit demo: bad arguments give one line and exit code 2; the task planner puts the table where the tool
reaches it; the phase metrics are what their definitions say (checked on hand-made arrays)."""

import json
import re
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
    (["--out", "/proc/armkit-demo"], "cannot write the output folder /proc/armkit-demo"),
    (["--robot", "planar2r"], "needs 6 or more"),
    (["--integrator", "leapfrog"], "unknown integrator 'leapfrog'"),
    (["--dt", "0.5"], "--dt 0.5 s is outside"),
    (["--dt", "fast"], "argument --dt: invalid float value"),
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
    assert "reaches no table" in line and "--tip" in line


@pytest.mark.parametrize("name", ["panda", "ur5", "iiwa14"])
def test_the_planned_task_is_reachable_within_limits(name):
    robot = armkit.models.load(name)
    scene = demo.plan_scene(robot)
    # Every IK solution of the task puts the tool at its pose (independent check: FK), within the limits.
    assert len(scene.q_task) == 6
    for q, point in zip(scene.q_task, scene.points()):
        np.testing.assert_allclose(robot.fk(q), scene.pose(point), atol=1e-5)
        assert np.all(q >= robot.lower + demo.scene.LIMIT_MARGIN) and np.all(q <= robot.upper - demo.scene.LIMIT_MARGIN)
    # The tool points into the table, the slide lies on the table, 15 cm long, the pre-contact pose 12 cm above.
    np.testing.assert_allclose(scene.rotation[:, 2], -scene.normal, atol=1e-12)
    np.testing.assert_allclose(scene.rotation.T @ scene.rotation, np.eye(3), atol=1e-12)
    for p in (scene.slide_start, scene.slide_end):
        assert np.dot(p - scene.contact, scene.normal) == pytest.approx(0.0, abs=1e-12)
    assert np.linalg.norm(scene.slide_end - scene.slide_start) == pytest.approx(demo.SLIDE_M)
    assert np.dot(scene.pre - scene.contact, scene.normal) == pytest.approx(demo.PRE_HEIGHT)


def test_the_tool_frame_of_a_urdf_is_the_arms_end_not_a_finger():
    """choose_tip on hand-made trees: a TCP after the hand beats the hand and the fingers (prismatic, named
    finger); a gripper's drive (the master of a mimic) and what hangs below it are not the arm; two arms
    are refused with --tip."""
    def urdf(joints):
        links = {c for _, p, c, _ in joints} | {p for _, p, c, _ in joints}
        body = "".join(f'<link name="{n}"/>' for n in sorted(links))
        for kind, p, c, extra in joints:
            body += (f'<joint name="{c}_joint" type="{kind}"><parent link="{p}"/><child link="{c}"/>'
                     f'<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/>{extra}</joint>')
        return f'<robot name="t">{body}</robot>'

    arm = [("revolute", f"l{k}", f"l{k + 1}", "") for k in range(6)]
    hand = arm + [("fixed", "l6", "hand", ""), ("fixed", "hand", "hand_tcp", ""),
                  ("prismatic", "hand", "left_finger", ""), ("prismatic", "hand", "right_finger", "")]
    choice = demo.choose_tip(urdf(hand))
    assert (choice.tip, choice.joints) == ("hand_tcp", 6) and "TCP" in choice.reason
    gripper = arm + [("fixed", "l6", "gripper_base", ""), ("revolute", "gripper_base", "drive", ""),
                     ("revolute", "gripper_base", "inner", '<mimic joint="drive_joint"/>'),
                     ("fixed", "inner", "tip_link", "")]
    assert demo.choose_tip(urdf(gripper)).tip == "gripper_base"
    two = [(k, "torso", f"{side}{1}", "") for k, side in (("revolute", "a"), ("revolute", "b"))]
    two += [("revolute", f"{side}{k}", f"{side}{k + 1}", "") for side in "ab" for k in range(1, 6)]
    two += [("fixed", "a6", "left_tool", ""), ("fixed", "b6", "right_tool", "")]
    with pytest.raises(demo.DemoError, match="several arm ends .*--tip left_tool"):
        demo.choose_tip(urdf(two))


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
                             kind="contact", force_window=window)
    assert row["pos_max_m"] == pytest.approx(0.003, rel=1e-4)
    assert row["pos_rms_m"] == pytest.approx(0.003 / np.sqrt(2), rel=1e-3)
    assert row["ori_max_rad"] == pytest.approx(0.01, rel=1e-6)
    assert row["ori_rms_rad"] == pytest.approx(0.01 / np.sqrt(3), rel=1e-3)
    assert row["peak_torque_ratio"] == pytest.approx(0.5, rel=1e-4) and row["peak_torque_joint"] == 1
    assert row["force_mean_N"] == pytest.approx(np.mean(force[window]))
    assert row["force_std_N"] == pytest.approx(0.2 / np.sqrt(2), rel=2e-2)
    assert row["force_error_pct"] == pytest.approx(100 * abs(np.mean(force[window]) - 10) / 10)
    assert row["saturations"] == 3
    assert row["force_peak_N"] == pytest.approx(np.max(force))
    # The verdict: the force is within 1 % of 10 N, but 3 saturated steps fail the phase.
    assert row["pass"] is False and row["failed"] == ["3 saturated steps"]
    # Work: |tau . qd| integrated: 0.5 (|40 sin| + 2) over 1 s = 0.5 (80 / pi + 2).
    assert row["work_J"] == pytest.approx(0.5 * (80 / np.pi + 2), rel=2e-3)
    assert row["realtime_factor"] == pytest.approx(2.0)
    # Tangential errors only: an offset along the normal does not count.
    ee2 = ee.copy()
    ee2[:, 2, 3] = -0.001
    row2 = demo.phase_metrics("p", "law", t, q, qd, tau, ee2, force, p_ref, r_ref, effort, 0, wall=1.0,
                              normal=[0, 0, 1])
    assert row2["pos_max_m"] == pytest.approx(0.003, rel=1e-4) and row2["force_mean_N"] is None
    # A motion phase: 3 mm > 2 mm fails, 10 mrad <= 20 mrad passes.
    assert row2["pass"] is False and row2["failed"] == ["position max 3.00 mm > 2 mm"]
    ee3 = ee.copy()
    ee3[:, 0, 3] *= 0.5
    row3 = demo.phase_metrics("p", "law", t, q, qd, tau, ee3, force, p_ref, r_ref, effort, 0, wall=1.0)
    assert row3["pass"] is True
    table = demo.format_table([row, row2, row3], legend=False)
    lines = table.splitlines()
    assert len(lines) == 2 + 3 + 2 and "50.0 %" in table and "(t)" in lines[3]
    assert [ln.split()[-1] for ln in lines[2:5]] == ["FAIL", "FAIL", "PASS"]
    assert lines[5].startswith("FAIL p: 3 saturated steps")
    assert "peak F" in demo.format_table([row]) and "spec: PASS or FAIL" in demo.format_table([row])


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
    assert table["passed"] is True and all(p["pass"] for p in table["phases"])
    assert re.search(r"simulating [0-9.]+ s in 5 phases", res.stderr)  # the progress line, on standard error
    assert "tool frame panda_hand_tcp" in res.stderr
    assert [p["phase"] for p in table["phases"]] == [p[0] for p in demo.PHASES]
    assert [p["duration_s"] for p in table["phases"][1:]] == [p[2] for p in demo.PHASES[1:]]
    for name in demo.report.PLOTS:
        png = (out / name).read_bytes()
        assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 5000, name
    html = (out / "report.html").read_text()
    assert all(f'src="{n}"' in html for n in ("joints.png", "path.png", "force.png")) and html.count("<tr>") == 6
    assert html.count(">PASS</td>") == 5 and all(p[0] in html for p in demo.PHASES)
    assert all(demo.phases.EXPLAIN[p[0]] in html for p in demo.PHASES)  # what each phase does, what to look at
    summary = json.loads((out / "summary.json").read_text())
    assert summary["phases"] == table["phases"] and summary["passed"] is True
    for row in summary["phases"]:
        assert {"pos_max_m", "ori_max_rad", "force_mean_N", "saturations", "force_peak_N", "pass"} <= set(row)
    # Independent checks on the raw arrays of log.npz (not on the table).
    log = np.load(out / "log.npz")
    t, f, ee, bounds = log["t"], log["force_n"], log["ee_pose"], log["phase_bounds"]
    assert np.all(np.diff(t) > 0), "time runs forward across the phases"
    np.testing.assert_array_equal(np.bincount(log["phase"]), np.diff(bounds))
    robot = armkit.models.load("panda")
    scene = demo.plan_scene(robot)
    n = scene.normal
    np.testing.assert_allclose(summary["table_point_m"], scene.contact)
    # Phase 1 ends at the pre-contact pose (FK of the simulated q).
    end1 = bounds[1] - 1
    np.testing.assert_allclose(robot.fk(log["q"][end1])[:3, 3], scene.pre, atol=2e-3)
    # Contact holds 10 N within 1 %: the mean normal force of the hold windows, from the contact wrench.
    for k in (2, 3):
        a, b = demo.PHASES[k][3]
        lo, hi = bounds[k], bounds[k + 1]
        t_local = t[lo:hi] - t[lo]
        window = (t_local >= a) & (t_local <= b)
        wrench_n = log["contact_wrench"][lo:hi][window][:, :3] @ n
        mean = wrench_n.mean()
        assert abs(mean - demo.FORCE_N) < 0.01 * demo.FORCE_N, (k, mean)
        assert table["phases"][k]["force_mean_N"] == pytest.approx(mean, rel=1e-4)  # window edges may round
        assert np.all(wrench_n > 0), "the tool stays in contact"
        # Where the tool presses: into the table by the spring's compression F / k (Hunt-Crossley at rest),
        # 0.5 mm at 10 N, to 2 % (the hold window still has a small normal velocity).
        depth = -(ee[lo:hi][window][:, :3, 3] - scene.contact) @ n
        np.testing.assert_allclose(depth, f[lo:hi][window] / demo.phases.TABLE_STIFFNESS, rtol=0.02)
    # The contact (3a) holds the tool at the start of the slide; the slide (3b) ends at its end, 15 cm from
    # where it started (issue 16 item 13: at about 10x the measured errors, as the README states them:
    # 3.7e-6 m at the contact's end, 6.7e-12 m at the slide's end, 2.5e-7 m on the length).
    def tangential(p):
        d = p - scene.contact
        return d - np.dot(d, n) * n
    lo, hi = bounds[2], bounds[3]
    np.testing.assert_allclose(tangential(ee[hi - 1, :3, 3]), tangential(scene.slide_start), rtol=0, atol=4e-5)
    lo, hi = bounds[3], bounds[4]
    np.testing.assert_allclose(tangential(ee[hi - 1, :3, 3]), tangential(scene.slide_end), rtol=0, atol=1e-10)
    length = np.linalg.norm(tangential(ee[hi - 1, :3, 3]) - tangential(ee[lo, :3, 3]))
    assert length == pytest.approx(demo.SLIDE_M, rel=0, abs=3e-6)
    # The retract lifts it off (no force at the end).
    assert f[-1] == 0.0 and np.dot(ee[-1, :3, 3] - scene.contact, n) > 0.05
    # Motion phases within their spec, no saturation anywhere, torques within the limits.
    for row in table["phases"]:
        if row["kind"] == "motion":
            assert row["pos_max_m"] <= demo.SPEC["pos_max_m"] and row["ori_max_rad"] <= demo.SPEC["ori_max_rad"], row
        assert row["saturations"] == 0 and row["peak_torque_ratio"] <= 1.0


def test_a_failing_phase_exits_1_and_says_why(tmp_path, monkeypatch, capsys):
    """With a position spec no controller meets (1 nm), every motion phase is marked FAIL with its reason, the
    summary says so, and the command exits 1."""
    require("matplotlib")
    monkeypatch.setitem(demo.metrics.SPEC, "pos_max_m", 1e-9)
    code = demo.main(["--out", str(tmp_path / "o"), "--dt", "0.002", "--integrator", "rk4"])
    out = capsys.readouterr().out
    assert code == 1
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert summary["passed"] is False and "dt 0.002 s, integrator rk4" in summary["options"]
    verdicts = {r["phase"]: r["pass"] for r in summary["phases"]}
    assert [k for k, ok in verdicts.items() if not ok] == [p[0] for p in demo.PHASES if p[1] == "motion"]
    assert "FAIL 1 joint space: position max" in out and "out of spec (exit code 1)" in out


@pytest.mark.parametrize("name", ["z1", "xarm7"])
def test_stock_arms_with_joint_friction_pass_every_phase(name):
    """Issue 14 item 1: example-robot-data's z1 (friction 1-2 N m, damping 1-2 N m s) and xarm7 (damping
    2-10 N m s, friction 1 N m) failed their phases while the controllers did not compensate the URDF's joint
    friction. Now every phase passes its spec. The xarm7's last joint (2 N m s on 1.4e-4 kg m^2) needs a
    shorter period: `choose_dt` picks the largest of DT_CHOICES with max_k D_k dt / H_kk <= 3, recomputed
    here from the mass matrix."""
    from conftest import load_erd

    robot, path, _ = load_erd(name)
    robot, _ = demo.load_robot(path, None)
    scene = demo.plan_scene(robot)
    dt, note = demo.phases.choose_dt(robot, scene)
    configurations = [scene.q0, scene.q_pre, *scene.q_task]
    rate = np.asarray(robot.damping) / np.min([np.diag(robot.mass_matrix(q)) for q in configurations], axis=0)
    fits = [d for d in demo.phases.DT_CHOICES if np.max(rate) * d <= demo.phases.DAMPING_STEP_MAX]
    assert dt == fits[0]
    if name == "xarm7":
        assert dt == 2e-4 and "joint7" in note and "--dt" in note
    else:
        assert dt == 1e-3 and note is None
    _, rows, _, _ = demo.run_demo(robot, scene, dt=dt, progress=False)
    assert [r["phase"] for r in rows if not r["pass"]] == [], [r["failed"] for r in rows]


def test_an_arm_too_weak_to_hold_the_task_is_refused_in_one_line(tmp_path):
    """example-robot-data's bravo7 (an underwater arm: joint2's effort limit is 9 N m) cannot hold any task
    pose in air: the scene search used to pick one anyway and the run diverged or saturated. Now the search
    screens every candidate by its static torques |g(q)| + |J^T F| (F the 10 N contact) against
    STATIC_EFFORT_SHARE of the effort limits and the CLI refuses in one line, naming the joint and its limit
    as the URDF gives it (read here by Pinocchio). The same URDF with ten times the effort limits is planned,
    so the refusal is the effort, not the reach."""
    pin = require("pinocchio")
    import os

    from conftest import require_erd

    path = os.path.join(require_erd(), "bravo7_description/urdf/bravo7_no_ee.urdf")
    assert os.path.exists(path), path
    res = run_cli("--robot", path, "--out", str(tmp_path / "out"))
    assert res.returncode == 2, res.stderr
    (line,) = res.stderr.strip().splitlines()
    m = re.search(r"joint (\w+) needs ([\d.]+) N m .* (\d+) % of its ([\d.]+) N m limit", line)
    assert m and "effort limits" in line, line
    model = pin.buildModelFromUrdf(path)
    joint = m.group(1)
    assert float(m.group(4)) == pytest.approx(model.effortLimit[model.joints[model.getJointId(joint)].idx_v])
    assert float(m.group(2)) / float(m.group(4)) > demo.scene.STATIC_EFFORT_SHARE
    strong = re.sub(r'effort="([\d.eE+-]+)"', lambda e: f'effort="{10 * float(e.group(1))}"', open(path).read())
    robot, _ = demo.load_robot(str(_write(tmp_path / "strong.urdf", strong)), None)
    scene = demo.plan_scene(robot)
    assert len(scene.q_task) == 6


def _write(path, text):
    path.write_text(text)
    return path
