"""Regressions of issue 20 items 2, 7 and 9 (the core's parts): each reproducer of the issue, verbatim, runs
in a subprocess with a timeout and a memory limit, since before the fix it held the GIL forever (an SVD or a
Schur iteration on NaN) or panicked; it must now return finite numbers or raise its exact ArmkitError
subclass promptly."""

import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import armkit

#: Seconds a reproducer may take, import included (the machine is shared and loaded; a hang is forever).
TIMEOUT = 120


def run_isolated(code):
    """Runs `code` in a fresh interpreter (4 GB address space) and returns its standard output; fails on a
    timeout or a non-zero exit (an abort, a panic that escaped, an uncaught exception)."""
    prelude = "import resource; resource.setrlimit(resource.RLIMIT_AS, (4 << 30, 4 << 30))\n"
    try:
        res = subprocess.run([sys.executable, "-c", prelude + textwrap.dedent(code)], capture_output=True,
                             text=True, timeout=TIMEOUT, env=dict(os.environ, RAYON_NUM_THREADS="2"))
    except subprocess.TimeoutExpired:
        pytest.fail(f"did not return within {TIMEOUT} s (a hang):\n{code}")
    assert res.returncode == 0, f"exit {res.returncode}\n{res.stderr[-3000:]}"
    return res.stdout


def test_issue20_2_closed_loop_poles_at_1e308_raise_promptly():
    out = run_isolated(
        """
        import numpy as np, armkit
        P = armkit.models.load("panda")
        for c in [armkit.control.PD(P, 10.0, 1.0), armkit.control.PDGravity(P, 10.0, 1.0)]:
            q = P.neutral(); q[0] = 1e308
            for f in (c.closed_loop_poles, c.closed_loop_matrix):
                try:
                    r = f(q)
                    print("finite" if np.isfinite(np.asarray(r, dtype=complex)).all() else "NAN")
                except armkit.ArmkitError as e:
                    print(type(e).__name__)
        """
    )
    assert "NAN" not in out and len(out.split()) == 4, out


def test_issue20_2_overflowing_dh_geometry_is_refused_at_construction():
    with pytest.raises(armkit.ModelError, match="1e308"):
        armkit.Robot.from_dh([(1e308, 1e308, 1e308, 0)] * 3)
    with pytest.raises(armkit.ModelError, match="above the 1e100"):
        armkit.Robot.from_dh([(1e150, 0.0, 0.0, 0.0)])
    # the bound is what it says: 1e100 m is accepted (absurd, but every product of two lengths is finite)
    assert armkit.Robot.from_dh([(1e100, 0.0, 0.0, 0.0)]).nq == 1


def test_issue20_2_overflowing_urdf_geometry_and_frames_are_refused():
    urdf = """<robot name="big"><link name="a"/><link name="b"/>
      <joint name="j" type="revolute"><parent link="a"/><child link="b"/><origin xyz="1e200 0 0"/>
      <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"""
    with pytest.raises(armkit.ModelError, match="origin has the value 1e200"):
        armkit.Robot.from_urdf(urdf)
    p = armkit.models.load("panda")
    t = np.eye(4)
    t[0, 3] = 1e308
    with pytest.raises(armkit.ModelError, match="placement"):
        p.add_frame("far", p.end_effector, t)


def test_issue20_2_singularity_analysis_on_huge_configurations_returns_promptly():
    # the reproducer's robot is refused now; a prismatic arm at q = 1e300 still overflows J J^T inside
    # the analysis: every call returns finite values or raises, and none loops
    out = run_isolated(
        """
        import numpy as np, armkit
        r = armkit.Robot.from_dh([dict(a=0.0, alpha=0.0, d=0.0, theta=0.0, type="prismatic"),
                                  dict(a=1e100, alpha=1.0, d=1e100, theta=0.0), dict(a=0.3, alpha=0.5, d=0.0, theta=0.0)])
        q = np.array([1e300, 1e300, 0.2])
        for name in ["singular_values", "null_space", "condition_number", "is_singular", "velocity_ellipsoid",
                     "force_ellipsoid", "manipulability", "singular_directions"]:
            try:
                getattr(r, name)(q)
                print(name, "returned")
            except armkit.ArmkitError as e:
                print(name, type(e).__name__)
        try:
            r.diff_ik(q, np.ones(6))
            print("diff_ik returned")
        except armkit.ArmkitError as e:
            print("diff_ik", type(e).__name__)
        """
    )
    assert len(out.splitlines()) == 9, out


def test_issue20_7_ellipsoids_never_unwrap():
    p = armkit.models.load("panda")
    q = p.neutral()
    q[1] = 1e308
    for f in (p.velocity_ellipsoid, p.force_ellipsoid):
        axes, lengths = f(q)  # cos/sin of 1e308 are ordinary numbers: a finite, ordinary answer
        assert np.isfinite(axes).all() and not np.isnan(lengths).any()


def test_issue20_9_time_laws_whose_accelerations_overflow_are_refused():
    q0, q1 = np.zeros(7), np.ones(7)
    with pytest.raises(armkit.ArmkitError, match="not finite"):
        armkit.trajectory.quintic(q0, q1, 1e-300)
    with pytest.raises(armkit.ArmkitError, match="not finite"):
        armkit.trajectory.cubic(q0, q1, 1e-160)
    with pytest.raises(armkit.ArmkitError, match="not finite"):
        armkit.trajectory.quintic(q0, q1, v_max=1e300)
    with pytest.raises(armkit.ArmkitError, match="not finite"):
        armkit.trajectory.cubic(q0, q1, v_max=1e300)
    with pytest.raises(armkit.ArmkitError, match="not finite"):
        armkit.trajectory.trapezoidal(q0, q1, 1e-200)
    # limits of 1e300 whose law stays finite (a triangular trapezoid peaking at 1e300 rad/s^2) are kept
    _, _, qdd = armkit.trajectory.trapezoidal(q0, q1, v_max=1e300, a_max=1e300).sample([0.0, 1e-151])
    assert np.isfinite(qdd).all() and qdd.max() == pytest.approx(1e300, rel=1e-9)
    with pytest.raises(armkit.ArmkitError, match="overflows"):
        armkit.trajectory.quintic(np.full(7, -1.7e308), np.full(7, 1.7e308), 1.0)
    # the boundary: a short motion with finite accelerations is kept, and its samples are finite
    traj = armkit.trajectory.quintic(q0, q1, 1e-100)
    # the quintic's peak acceleration 10 / sqrt(3) h / T^2 at tau = 1/2 - sqrt(3)/6
    _, qd, qdd = traj.sample(np.array([0.0, 0.5 - np.sqrt(3) / 6, 0.5, 1.0]) * 1e-100)
    assert np.isfinite(qd).all() and np.isfinite(qdd).all()
    np.testing.assert_allclose(qdd[1], 10 / np.sqrt(3) / 1e-200, rtol=1e-9)


def test_issue20_9_ik_refuses_a_target_beyond_the_model_range_and_reports_far_ones_honestly():
    p = armkit.models.load("panda")
    far = np.eye(4)
    far[:3, 3] = [1e155, 0.0, 0.0]
    with pytest.raises(armkit.ArmkitError, match="from the origin"):
        p.ik(far)
    # 1e50 m away: within range, unreachable, and the reported error is the true distance of the best q
    far[:3, 3] = [1e50, 0.0, 0.0]
    res = p.ik(far, max_restarts=2)
    assert not res.success
    reached = p.fk(res.q)[:3, 3]
    np.testing.assert_allclose(res.position_error, np.linalg.norm(far[:3, 3] - reached), rtol=1e-12)
    assert res.position_error > 9.9e49


def test_issue16_15_a_scaled_robot_refuses_to_pickle_with_a_type_error():
    import pickle

    heavy = armkit.models.load("panda").with_scaled_link("panda_link7", 1.2)
    with pytest.raises(TypeError, match="not built by from_urdf, from_dh or load_model") as info:
        pickle.dumps(heavy)
    assert type(info.value) is TypeError
