"""MuJoCo as an independent oracle of the simulator: the same URDF (example-robot-data's Panda, fingers
locked, and UR5; visuals stripped, contacts and limits off, no joint damping on either side), the same
state, the same integrator: armkit and MuJoCo agree to 1e-8 rad after 1 s of free motion. And the stock
xarm7 with its stiff joint damping, which both treat implicitly in their (semi-implicit) Euler."""

import os
import re

import numpy as np
import pytest

import armkit
from conftest import ERD_ROBOTS, require, skip_or_fail

mujoco = require("mujoco")

ROBOTS = ["panda_description/urdf/panda.urdf", "ur_description/urdf/ur5_robot.urdf"]


def prepared_urdf(rel, keep_damping=False):
    """The URDF text with visuals, collisions (and, unless kept, <dynamics>) removed and the Panda's
    fingers locked (fixed joints), so that both libraries read the same rigid 7- or 6-DoF chain."""
    path = os.path.join(ERD_ROBOTS, rel)
    if not os.path.exists(path):
        skip_or_fail(f"example-robot-data file missing: {path}")
    xml = open(path).read()
    xml = re.sub(r"<visual.*?</visual>", "", xml, flags=re.S)
    xml = re.sub(r"<collision.*?</collision>", "", xml, flags=re.S)
    if not keep_damping:
        xml = re.sub(r"<dynamics[^>]*/>", "", xml)
    xml = re.sub(r'(<joint[^>]*name="panda_finger_joint\d"[^>]*type=")prismatic(")', r"\1fixed\2", xml)
    xml = re.sub(r"<mimic[^>]*/>", "", xml)
    return xml


def mujoco_model(xml, integrator):
    """MuJoCo's model of the URDF: no inertia balancing, no fusing, contacts and constraints (limits) off."""
    compiler = '<mujoco><compiler discardvisual="true" balanceinertia="false" fusestatic="false"/></mujoco>'
    m = mujoco.MjModel.from_xml_string(xml.replace("</robot>", compiler + "</robot>", 1))
    m.opt.timestep = 1e-3
    m.opt.integrator = integrator
    m.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT | mujoco.mjtDisableBit.mjDSBL_CONSTRAINT
    assert np.all(m.dof_armature == 0.0)
    return m


def both_runs(rel, integrator, mj_integrator, seed, keep_damping=False, armature=None):
    """1 s of free motion from a random state in both simulators; `armature` (per joint, kg m^2), when
    given, is set on both sides: armkit's `from_urdf(armature=)` and MuJoCo's `dof_armature`."""
    xml = prepared_urdf(rel, keep_damping)
    robot = armkit.Robot.from_urdf(xml) if armature is None else armkit.Robot.from_urdf(xml, armature=armature)
    m = mujoco_model(xml, mj_integrator)
    if armature is not None:
        m.dof_armature[:] = armature
    names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, i) for i in range(m.njnt)]
    assert names == list(robot.joint_names)
    rng = np.random.default_rng(seed)
    q0 = rng.uniform(-1.5, 1.5, robot.nq)
    qd0 = rng.uniform(-1.0, 1.0, robot.nq)
    d = mujoco.MjData(m)
    d.qpos[:] = q0
    d.qvel[:] = qd0
    for _ in range(1000):
        mujoco.mj_step(m, d)
    damping = None if keep_damping else 0.0
    sim = armkit.Simulation(robot, dt=1e-3, integrator=integrator, damping=damping, friction=0.0,
                            limits=False, saturate=False)
    if keep_damping:
        assert np.any(m.dof_damping > 0), "the URDF should carry damping for this test"
    sim.run(1.0, q0=q0, qd0=qd0)
    return sim.q, d.qpos.copy(), sim.t, d.time


@pytest.mark.parametrize("rel", ROBOTS)
@pytest.mark.parametrize("seed", [0, 1])
def test_rk4_agrees_with_mujoco_after_one_second(rel, seed):
    q, q_mj, t, t_mj = both_runs(rel, "rk4", mujoco.mjtIntegrator.mjINT_RK4, seed)
    assert abs(t - t_mj) < 1e-12
    assert np.abs(q - q_mj).max() < 1e-8


@pytest.mark.parametrize("rel", ROBOTS)
def test_semi_implicit_euler_agrees_with_mujocos_euler_without_damping(rel):
    # MuJoCo's Euler is semi-implicit (qd first, then q with the new qd); with damping it would treat
    # damping implicitly, so none here
    q, q_mj, _, _ = both_runs(rel, "semi_implicit_euler", mujoco.mjtIntegrator.mjINT_EULER, 3)
    assert np.abs(q - q_mj).max() < 1e-8


def test_rk4_with_the_urdf_damping_on_both_sides_agrees_with_mujoco():
    # MuJoCo reads <dynamics damping> as joint damping, like armkit's default; RK4 treats it explicitly
    q, q_mj, _, _ = both_runs(ROBOTS[0], "rk4", mujoco.mjtIntegrator.mjINT_RK4, 4, keep_damping=True)
    assert np.abs(q - q_mj).max() < 1e-8


XARM7 = "xarm_description/urdf/xarm7.urdf"


@pytest.mark.parametrize("rel, keep_damping", [(ROBOTS[1], False), (XARM7, True)])
def test_armature_in_the_default_integrator_agrees_with_mujocos_dof_armature(rel, keep_damping):
    # issue 14: the reflected motor inertia A joins the mass matrix on both sides, (H + A + dt D) qdd =
    # tau - h - D qd in the default integrator and MuJoCo's Euler; a stock UR5 (no damping) and the stock
    # xarm7 with its own damping, armature 0.01-0.3 kg m^2 per joint
    nq = 6 if rel == ROBOTS[1] else 7
    armature = np.linspace(0.01, 0.3, nq)
    q, q_mj, t, t_mj = both_runs(rel, "semi_implicit_euler", mujoco.mjtIntegrator.mjINT_EULER, 7,
                                 keep_damping=keep_damping, armature=armature)
    assert abs(t - t_mj) < 1e-12
    assert np.abs(q - q_mj).max() < 1e-13  # measured 3.0e-15 (UR5), 4.4e-16 (xarm7)
    # the armature matters at this precision: without it on the armkit side the runs part by far more
    q0, _, _, _ = both_runs(rel, "semi_implicit_euler", mujoco.mjtIntegrator.mjINT_EULER, 7,
                            keep_damping=keep_damping)
    assert np.abs(q0 - q_mj).max() > 1e-3


@pytest.mark.parametrize("seed", [5, 6])
def test_stock_xarm7_with_its_damping_agrees_with_mujocos_implicit_euler(seed):
    # issue 14: example-robot-data's xarm7 as shipped (damping 2-10 N m s, wrist 1.4e-4 kg m^2: dt D / H_kk
    # ~ 14, explicit damping diverges); MuJoCo's Euler and armkit's default semi-implicit Euler both
    # solve (H + dt D) qdd = tau - h - D qd. Friction (MuJoCo's frictionloss is a constraint) and limits off.
    q, q_mj, t, t_mj = both_runs(XARM7, "semi_implicit_euler", mujoco.mjtIntegrator.mjINT_EULER, seed,
                                 keep_damping=True)
    assert abs(t - t_mj) < 1e-12
    assert np.abs(q - q_mj).max() < 1e-8


def test_stock_xarm7_as_shipped_simulates_and_rk4_says_why_it_cannot():
    path = os.path.join(ERD_ROBOTS, XARM7)
    if not os.path.exists(path):
        skip_or_fail(f"example-robot-data file missing: {path}")
    robot = armkit.Robot.from_urdf(path)
    log = armkit.Simulation(robot, dt=1e-3).run(1.0, q0=robot.neutral(), record="state")
    assert np.all(np.isfinite(log.q)) and len(log) == 1000
    for integrator in ["rk4", "euler"]:
        with pytest.raises(armkit.SimulationError, match="semi_implicit_euler") as e:
            armkit.Simulation(robot, dt=1e-3, integrator=integrator).run(1.0, q0=robot.neutral())
        assert "too stiff" in str(e.value)
