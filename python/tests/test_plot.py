"""armkit.plot renders headless (Agg) and draws what it is given: the tests check the axes, their labels,
the number of lines and the data carried by each artist against arrays built here (hand-made logs, no
simulator needed) and independent oracles (finite-difference Jacobians for the ellipsoids, a numpy
manipulability for the workspace)."""

import types

import numpy as np
import pytest

from conftest import require

matplotlib = require("matplotlib")
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # noqa: E402

import armkit  # noqa: E402
from armkit import plot  # noqa: E402
from conftest import fd_jacobian_world  # noqa: E402


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def fake_log(robot, n=200, contact=True):
    """A log-shaped object: a sinusoidal joint motion, its reference, errors, torques, a force ramp."""
    t = np.linspace(0.0, 2.0, n)
    q0 = robot.neutral()
    q = q0 + 0.2 * np.sin(np.outer(t, np.arange(1, robot.nq + 1)))
    ref = q + 0.01
    err = np.zeros((n, 6))
    err[:, 0] = 0.003 * np.cos(t)
    err[:, 5] = 0.02 * t
    tau = np.outer(np.sin(t), np.linspace(1.0, 5.0, robot.nq))
    wrench = np.zeros((n, 6))
    if contact:
        wrench[:, 2] = np.clip(t - 1.0, 0.0, None) * 10.0
    ee = np.asarray(robot.fk(q), dtype=float)
    return types.SimpleNamespace(t=t, q=q, reference=ref, error=err, tau=tau, contact_wrench=wrench,
                                 energy=np.cos(t), ee_pose=ee, qd=np.gradient(q, t, axis=0))


def test_plot_log_panels_lines_labels_and_data(tmp_path):
    robot = armkit.models.load("panda")
    log = fake_log(robot)
    out = tmp_path / "log.png"
    fig = plot.plot_log(log, robot=robot, save=out)
    assert out.stat().st_size > 10_000
    main_axes = [ax for ax in fig.axes if ax.get_ylabel() != "orientation [rad]"]
    assert [ax.get_ylabel() for ax in main_axes] == ["q [rad]", "position [m]", "tau [N m]", "force [N]",
                                                     "energy [J]"]
    assert main_axes[-1].get_xlabel() == "t [s]"
    ax_q, ax_e, ax_tau, ax_f, ax_en = main_axes
    # 7 joints + 7 dashed references, each line carrying exactly its column.
    lines = ax_q.get_lines()
    assert len(lines) == 14
    for k in range(7):
        np.testing.assert_array_equal(lines[k].get_xdata(), log.t)
        np.testing.assert_array_equal(lines[k].get_ydata(), log.q[:, k])
        np.testing.assert_array_equal(lines[7 + k].get_ydata(), log.reference[:, k])
        assert lines[7 + k].get_linestyle() == "--"
    # Pose error: norm of the linear part on the left axis, of the angular part on the twin axis.
    np.testing.assert_allclose(ax_e.get_lines()[0].get_ydata(), np.abs(log.error[:, 0]))
    twin = next(ax for ax in fig.axes if ax.get_ylabel() == "orientation [rad]")
    np.testing.assert_allclose(twin.get_lines()[0].get_ydata(), np.abs(log.error[:, 5]))
    # Torques: 7 lines and a pair of limit lines per finite effort limit (the Panda's are all finite).
    tau_lines = ax_tau.get_lines()
    assert len(tau_lines) == 7 + 2 * 7
    limit_levels = sorted({abs(ln.get_ydata()[0]) for ln in tau_lines[7:]})
    assert limit_levels == sorted(set(robot.effort_limits.tolist()))
    # The dotted limits are on the axis range (issue 14 item 5: they were drawn off the visible range).
    lo, hi = ax_tau.get_ylim()
    assert lo <= -max(robot.effort_limits) and hi >= max(robot.effort_limits)
    # Force: x, y, z and the norm.
    f_lines = ax_f.get_lines()
    assert len(f_lines) == 4
    np.testing.assert_allclose(f_lines[3].get_ydata(), np.abs(log.contact_wrench[:, 2]))
    assert ax_f.get_ylim()[1] >= log.contact_wrench[:, 2].max()
    np.testing.assert_array_equal(ax_en.get_lines()[0].get_ydata(), log.energy)


def test_plot_log_draws_a_pose_reference_as_a_task_reference_and_no_empty_contact_panel():
    """A task-space controller's log.reference is the pose [x, y, z, qw, qx, qy, qz] (7 columns, as many as the
    Panda's joints): it is drawn against the tool position, not as dashed joint references; a log without
    contact has no force panel."""
    robot = armkit.models.load("panda")
    log = fake_log(robot, contact=False)
    pos = log.ee_pose[:, :3, 3] + 0.01
    quat = np.tile([1.0, 0.0, 0.0, 0.0], (len(log.t), 1))
    log.reference = np.hstack([pos, quat])
    fig = plot.plot_log(log, robot=robot)
    labels = [ax.get_ylabel() for ax in fig.axes if ax.get_ylabel() != "orientation [rad]"]
    assert labels == ["q [rad]", "tool position [m]", "position [m]", "tau [N m]", "energy [J]"]
    ax_q, ax_pose = fig.axes[0], fig.axes[1]
    assert len(ax_q.get_lines()) == 7 and all(ln.get_linestyle() == "-" for ln in ax_q.get_lines())
    lines = ax_pose.get_lines()
    assert len(lines) == 6
    for k in range(3):
        np.testing.assert_array_equal(lines[2 * k].get_ydata(), log.ee_pose[:, k, 3])
        np.testing.assert_array_equal(lines[2 * k + 1].get_ydata(), pos[:, k])
        assert lines[2 * k + 1].get_linestyle() == "--"
    # Forced the other way, the same array is a joint reference again.
    fig = plot.plot_log(log, robot=robot, reference_kind="joint")
    assert len(fig.axes[0].get_lines()) == 14
    # A joint reference of 7 columns stays a joint reference under "auto" (its rows are not unit quaternions).
    log.reference = log.q + 0.01
    fig = plot.plot_log(log, robot=robot)
    assert len(fig.axes[0].get_lines()) == 14 and "tool position [m]" not in [a.get_ylabel() for a in fig.axes]


def test_plot_log_leaves_out_what_the_log_lacks():
    robot = armkit.models.load("planar2r")
    t = np.linspace(0, 1, 50)
    log = types.SimpleNamespace(t=t, q=np.zeros((50, 2)), energy=None, error=np.zeros((50, 2)))
    fig = plot.plot_log(log)
    assert [ax.get_ylabel() for ax in fig.axes] == ["q [rad]", "error [rad or m]"]
    assert len(fig.axes[0].get_lines()) == 2  # no reference: log.reference absent
    assert len(fig.axes[1].get_lines()) == 2  # a 2-column error: one line per column
    del robot
    with pytest.raises(ValueError, match="no time array"):
        plot.plot_log(types.SimpleNamespace(q=np.zeros((3, 2))))
    with pytest.raises(ValueError, match="none of"):
        plot.plot_log(types.SimpleNamespace(t=t))


def test_plot_path_draws_the_path_and_the_planes(tmp_path):
    robot = armkit.models.load("panda")
    log = fake_log(robot)
    table = types.SimpleNamespace(point=np.array([0.5, 0.0, 0.1]), normal=np.array([0.0, 0.0, 1.0]))
    fig = plot.plot_path(log, planes=[table], robot=robot, save=tmp_path / "path.png")
    (ax,) = fig.axes
    assert (ax.get_xlabel(), ax.get_ylabel(), ax.get_zlabel()) == ("x [m]", "y [m]", "z [m]")
    path_line = ax.get_lines()[0]
    xs, ys, zs = path_line.get_data_3d()
    np.testing.assert_allclose(np.stack([xs, ys, zs], axis=1), log.ee_pose[:, :3, 3])
    planes = [c for c in ax.collections if isinstance(c, Poly3DCollection)]
    assert len(planes) == 1
    # The square lies in the table plane: every corner at z = 0.1.
    # The square's corners, read from the drawn collection (its 3-D faces).
    (corners,) = getattr(planes[0], "_faces", None)
    np.testing.assert_allclose(corners[:, 2], 0.1, atol=1e-12)
    # ... centred under the path, and wider than it.
    np.testing.assert_allclose(corners[:, :2].mean(axis=0), log.ee_pose[:, :2, 3].mean(axis=0), atol=1e-12)
    assert np.ptp(corners[:, 0]) > np.ptp(xs)
    # The view contains both the path and the table.
    assert ax.get_zlim()[0] <= 0.1 <= ax.get_zlim()[1]
    assert ax.get_zlim()[1] >= zs.max()
    with pytest.raises(ValueError, match="ee_pose"):
        plot.plot_path(types.SimpleNamespace(t=log.t))


@pytest.mark.parametrize("name", ["panda", "ur5", "planar2r"])
def test_ellipsoid_axes_match_a_finite_difference_jacobian(name, rng):
    robot = armkit.models.load(name)
    q = robot.random_configurations(1, seed=3)[0]
    axes, sigma = plot.ellipsoid_axes(robot, q)
    jp = fd_jacobian_world(robot, q)[:3]
    s_fd = np.zeros(3)
    sv = np.linalg.svd(jp, compute_uv=False)
    s_fd[: len(sv)] = sv
    np.testing.assert_allclose(sigma, s_fd, atol=1e-6)
    # Principal directions: J_p J_p^T u_i = sigma_i^2 u_i.
    for i in range(3):
        np.testing.assert_allclose(jp @ jp.T @ axes[:, i], sigma[i] ** 2 * axes[:, i], atol=1e-5)


def test_plot_ellipsoids_draws_velocity_and_force_semi_axes(tmp_path):
    robot = armkit.models.load("panda")
    q = robot.random_configurations(1, seed=5)[0]
    fig = plot.plot_ellipsoids(robot, q, save=tmp_path / "ell.png")
    assert len(fig.axes) == 2
    info = fig.armkit_ellipsoids
    sigma, center, (s_vel, s_force) = info["sigma"], info["center"], info["scale"]
    np.testing.assert_allclose(center, robot.fk(q)[:3, 3])
    for ax, lengths, scale in ((fig.axes[0], sigma, s_vel), (fig.axes[1], 1 / sigma, s_force)):
        assert (ax.get_xlabel(), ax.get_ylabel(), ax.get_zlabel()) == ("x [m]", "y [m]", "z [m]")
        segs = ax.get_lines()[1:4]  # after the robot chain: the three principal semi-axes
        half = sorted(0.5 * np.linalg.norm(np.diff(np.stack(s.get_data_3d(), axis=1), axis=0)) for s in segs)
        np.testing.assert_allclose(half, sorted(scale * lengths), rtol=1e-9)
    assert "velocity ellipsoid" in fig.axes[0].get_title() and "force ellipsoid" in fig.axes[1].get_title()


def test_plot_ellipsoids_at_a_singularity_flattens_velocity_and_clips_force():
    robot = armkit.models.load("planar2r")  # planar: no z motion, a lost direction always
    q = np.array([0.3, 0.7])
    fig = plot.plot_ellipsoids(robot, q)
    assert fig.armkit_ellipsoids["sigma"][2] == 0.0
    assert "clipped" in fig.axes[1].get_title()
    assert "inf" in fig.axes[1].get_title()


def test_plot_workspace_colours_by_manipulability(tmp_path):
    robot = armkit.models.load("ur5")
    fig = plot.plot_workspace(robot, n=500, seed=2, save=tmp_path / "ws.png")
    info = fig.armkit_workspace
    ax = fig.axes[0]
    sc = ax.collections[0]
    assert len(sc.get_array()) == 500
    # Positions: the FK of the drawn samples; colours: an independent numpy manipulability per sample.
    qs = robot.random_configurations(500, seed=2)
    np.testing.assert_allclose(info["positions"], robot.fk(qs)[:, :3, 3])
    oracle = np.array([np.sqrt(max(np.linalg.det(robot.jacobian(q) @ robot.jacobian(q).T), 0.0)) for q in qs[:20]])
    np.testing.assert_allclose(np.asarray(sc.get_array())[:20], oracle, rtol=1e-6, atol=1e-12)
    np.testing.assert_allclose(oracle, [robot.manipulability(q) for q in qs[:20]], rtol=1e-6, atol=1e-12)
    assert fig.axes[1].get_ylabel().startswith("manipulability")
    # Every sample within the arm's reach from the shoulder.
    assert np.all(np.linalg.norm(info["positions"], axis=1) < 1.2)
