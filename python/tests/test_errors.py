"""Bad input raises the right armkit.ArmkitError (ValueError) subclass with a message that says what
was expected and what came; nothing crashes."""

import numpy as np
import pytest

import armkit
from conftest import planar3r


@pytest.fixture
def robot():
    return planar3r()


def test_hierarchy():
    for cls in (armkit.UrdfError, armkit.ModelError, armkit.ShapeError, armkit.NonFiniteError,
                armkit.UnknownNameError):
        assert issubclass(cls, armkit.ArmkitError)
        assert issubclass(cls, ValueError)
    assert issubclass(armkit.ArmkitError, ValueError)
    assert armkit.ShapeError.__module__ == "armkit"
    assert armkit.NonFiniteError.__module__ == "armkit"
    assert not issubclass(armkit.NonFiniteError, armkit.ShapeError)


@pytest.mark.parametrize(
    "q, expected",
    [
        (np.zeros(2), r"q: expected shape \(3,\) or \(n, 3\), got \(2,\)"),
        (np.zeros((4, 2)), r"got \(4, 2\)"),
        (np.zeros((2, 3, 3)), r"got \(2, 3, 3\)"),
        (np.float64(1.0), r"got \(\)"),
        ([[0.0, 1.0, 2.0], [0.0, 1.0]], r"q: cannot be read as a float64 array"),
        ("abc", r"q: cannot be read as a float64 array"),
    ],
)
def test_wrong_shapes(robot, q, expected):
    for call in (robot.fk, robot.fk_all, robot.jacobian, robot.analytic_jacobian):
        with pytest.raises(armkit.ShapeError, match=expected):
            call(q)


def test_non_finite(robot):
    for bad in (np.nan, np.inf, -np.inf):
        q = np.zeros((5, 3))
        q[3, 1] = bad
        with pytest.raises(armkit.NonFiniteError, match=r"q contains a non-finite value .* at index \(3, 1\)"):
            robot.fk(q)
        with pytest.raises(armkit.NonFiniteError, match=r"qd contains a non-finite value"):
            robot.frame_velocity(np.zeros(3), q)
        with pytest.raises(armkit.NonFiniteError, match=r"qdd contains"):
            robot.frame_acceleration(np.zeros(3), np.zeros(3), q)


def test_mismatched_batches(robot):
    with pytest.raises(armkit.ShapeError, match=r"batch lengths differ: q has 4 items, qd has 5"):
        robot.jacobian_dot(np.zeros((4, 3)), np.zeros((5, 3)))


def test_unknown_names(robot):
    with pytest.raises(armkit.UnknownNameError, match=r"unknown frame 'link9' \(known: .*link1"):
        robot.fk(np.zeros(3), frame="link9")
    with pytest.raises(armkit.UnknownNameError):
        robot.jacobian(np.zeros(3), frame="nope")
    with pytest.raises(armkit.UnknownNameError):
        robot.end_effector = "nope"
    with pytest.raises(armkit.UnknownNameError):
        robot.add_frame("x", "nope", np.eye(4))
    with pytest.raises(armkit.UnknownNameError, match=r"planar2r"):
        armkit.models.load("no_such_robot")
    with pytest.raises(IndexError):
        robot.fk(np.zeros(3), frame=99)
    with pytest.raises(TypeError):
        robot.fk(np.zeros(3), frame=1.5)


def test_bad_options(robot):
    with pytest.raises(armkit.ArmkitError, match=r"'wrld': expected 'world', 'local' or 'spatial'"):
        robot.jacobian(np.zeros(3), reference="wrld")
    with pytest.raises(armkit.ArmkitError, match=r"expected 'rpy' or 'zyz'"):
        robot.analytic_jacobian(np.zeros(3), euler="xyz")
    with pytest.raises(armkit.ArmkitError, match=r"'standard' or 'modified'"):
        armkit.Robot.from_dh([(1, 0, 0, 0)], convention="craig")


def test_analytic_jacobian_singularity():
    # ZYZ is singular whenever the frame's z axis is vertical: always, for a planar arm
    with pytest.raises(armkit.ArmkitError, match="representation singularity"):
        planar3r().analytic_jacobian(np.zeros(3), euler="zyz")
    # R = Rz(q1) Rx(pi/2) Rz(q2): pitch = -pi/2 (RPY singular) at q2 = pi/2
    robot = armkit.Robot.from_dh([(0.0, np.pi / 2, 0.0, 0.0), (0.1, 0.0, 0.0, 0.0)])
    robot.analytic_jacobian([0.0, 0.3])
    q = np.array([[0.1, 0.3], [0.0, np.pi / 2], [0.3, 0.2]])
    with pytest.raises(armkit.ArmkitError, match=r"batch item 1: .*representation singularity"):
        robot.analytic_jacobian(q)


def test_bad_transforms(robot):
    with pytest.raises(armkit.ShapeError, match=r"transform: expected shape \(4, 4\)"):
        robot.add_frame("x", "link1", np.eye(3))
    not_rigid = np.eye(4)
    not_rigid[0, 0] = 2.0
    with pytest.raises(armkit.ArmkitError, match="not a rotation"):
        robot.add_frame("x", "link1", not_rigid)
    robot.add_frame("x", "link1", np.eye(4))
    with pytest.raises(armkit.ModelError, match="exists"):
        robot.add_frame("x", "link1", np.eye(4))


@pytest.mark.parametrize(
    "rows, expected",
    [
        ([], "no row"),
        ([(1.0, 0.0, 0.0)], r"DH row 1: expected 4 numbers"),
        ([(1.0, 0.0, 0.0, 0.0), "abcd"], r"DH row 2"),
        ([dict(a=1.0, alfa=0.0)], r"unknown key 'alfa'"),
        ([dict(a=1.0, type="spherical")], r"'revolute' or 'prismatic'"),
        ([dict(a=1.0, lower=1.0, upper=-1.0)], r"DH row 1"),
        ([dict(a=1.0, com=[0, 0, 0])], r"need a 'mass'"),
        ([dict(a=1.0, mass=1.0, inertia=[1, 2])], r"6 numbers"),
        ([(np.nan, 0.0, 0.0, 0.0)], r"finite"),
    ],
)
def test_bad_dh_tables(rows, expected):
    with pytest.raises(armkit.ModelError, match=expected):
        armkit.Robot.from_dh(rows)


def test_urdf_file_not_found():
    with pytest.raises(FileNotFoundError, match=r"URDF file not found: '/no/such/robot.urdf'"):
        armkit.Robot.from_urdf("/no/such/robot.urdf")
    with pytest.raises(TypeError):
        armkit.Robot.from_urdf(42)


LIMIT = "<limit lower='0' upper='1' effort='1' velocity='1'/>"
AB = "<robot name='r'><link name='a'/><link name='b'/>"


@pytest.mark.parametrize(
    "xml, cls, names",
    [
        ("<robot name='r'><link name='a'>", armkit.UrdfError, ["malformed XML"]),
        ("<notarobot/>", armkit.UrdfError, ["root element", "<notarobot>"]),
        ("<robot name='r'><link name='a'/><joint name='j' type='revolute'><parent link='a'/>"
         f"<child link='missing'/><axis xyz='0 0 1'/>{LIMIT}</joint></robot>",
         armkit.UrdfError, ["joint 'j' <child link>", "'missing'"]),
        (AB + f"<joint name='j' type='revolute'><parent link='ghost'/><child link='b'/>{LIMIT}</joint></robot>",
         armkit.UrdfError, ["joint 'j' <parent link>", "'ghost'"]),
        (AB + "<joint name='j' type='hinge'><parent link='a'/><child link='b'/></joint></robot>",
         armkit.UrdfError, ["joint 'j'", "'hinge'"]),
        (AB + "<joint name='j' type='revolute'><parent link='a'/><child link='b'/></joint></robot>",
         armkit.UrdfError, ["joint 'j'", "<limit>"]),
        ("<robot name='r'><link name='a'/><link name='a'/></robot>", armkit.UrdfError, ["link 'a'", "twice"]),
        (AB + "<joint name='j' type='revolute'><parent link='a'/><child link='b'/><origin xyz='0 0 abc'/>"
         f"{LIMIT}</joint></robot>", armkit.UrdfError, ["joint 'j' <origin xyz>", "'0 0 abc'"]),
        ("<robot name='r'><link name='a'><inertial><mass value='1'/></inertial></link></robot>",
         armkit.UrdfError, ["link 'a' <inertial>", "<inertia>"]),
        (AB + f"<joint name='j' type='revolute'><parent link='a'/><child link='b'/><axis xyz='0 0 0'/>{LIMIT}"
         "</joint></robot>", armkit.ModelError, ["joint 'j'", "axis"]),
        (AB + "<joint name='j' type='revolute'><parent link='a'/><child link='b'/><axis xyz='0 0 1'/>"
         "<limit lower='2' upper='1' effort='1' velocity='1'/></joint></robot>",
         armkit.ModelError, ["joint 'j'", "lower = 2 > upper = 1"]),
        (AB + f"<joint name='j' type='revolute'><parent link='a'/><child link='b'/><axis xyz='0 0 1'/>{LIMIT}"
         "<mimic joint='zz'/></joint></robot>", armkit.ModelError, ["joint 'j'", "'zz'"]),
        (AB + "<link name='c'/><joint name='j1' type='fixed'><parent link='a'/><child link='c'/></joint>"
         "<joint name='j2' type='fixed'><parent link='b'/><child link='c'/></joint></robot>",
         armkit.ModelError, ["link 'c'", "'j1'", "'j2'"]),
        # every link is a child: no root at all
        (AB + "<joint name='j1' type='fixed'><parent link='a'/><child link='b'/></joint>"
         "<joint name='j2' type='fixed'><parent link='b'/><child link='a'/></joint></robot>",
         armkit.ModelError, ["no root link", "cycle"]),
        # a root exists (a) but b and c form a cycle beside it: the builder's "lies on a cycle" branch
        (AB + "<link name='c'/><joint name='j1' type='fixed'><parent link='b'/><child link='c'/></joint>"
         "<joint name='j2' type='fixed'><parent link='c'/><child link='b'/></joint></robot>",
         armkit.ModelError, ["link 'b'", "lies on a cycle"]),
    ],
)
def test_malformed_urdf(xml, cls, names):
    with pytest.raises(armkit.ArmkitError) as info:
        armkit.Robot.from_urdf(xml)
    # the exact class, not a sibling: UrdfError (the text) vs ModelError (the structure it describes)
    assert type(info.value) is cls, f"{type(info.value).__name__}: {info.value}"
    for n in names:
        assert n in str(info.value), (n, str(info.value))


def test_unknown_chain_links():
    xml = ("<robot name='r'><link name='a'/><link name='b'/><joint name='j' type='continuous'>"
           "<parent link='a'/><child link='b'/><axis xyz='0 0 1'/></joint></robot>")
    assert armkit.Robot.from_urdf(xml).nq == 1
    for kw in (dict(tip="zzz"), dict(base="zzz")):
        with pytest.raises(armkit.UnknownNameError, match="unknown link 'zzz'") as info:
            armkit.Robot.from_urdf(xml, **kw)
        assert type(info.value) is armkit.UnknownNameError
    with pytest.raises(armkit.ModelError, match="link 'a'.*not below the base link 'b'") as info:
        armkit.Robot.from_urdf(xml, base="b", tip="a")
    assert type(info.value) is armkit.ModelError


def test_error_classes_of_robot_calls():
    robot = armkit.models.load("panda")
    q = robot.neutral()
    cases = [
        (lambda: robot.fk(q, "nope"), armkit.UnknownNameError, "unknown frame 'nope'"),
        (lambda: robot.jacobian(q[:3]), armkit.ShapeError, "q: expected shape (7,) or (n, 7), got (3,)"),
        (lambda: robot.diff_ik(q, np.zeros(5)), armkit.ShapeError, "v: expected shape (6,)"),
        (lambda: robot.joint_torques_from_wrench(q, np.zeros(5)), armkit.ShapeError, "wrench: expected shape (6,)"),
        (lambda: robot.manipulability(np.full(7, np.nan)), armkit.NonFiniteError, "non-finite"),
        (lambda: armkit.models.load("nope"), armkit.UnknownNameError, "unknown robot 'nope'"),
        (lambda: robot.add_frame("x", "nope", np.eye(4)), armkit.UnknownNameError, "unknown frame 'nope'"),
        (lambda: robot.add_frame("panda_hand", "panda_link0", np.eye(4)), armkit.ModelError,
         "frame 'panda_hand'"),
        (lambda: robot.ik(np.eye(3)), armkit.ShapeError, "target"),
        (lambda: robot.rnea(q, q, q, f_ext={"ghost": np.zeros(6)}), armkit.UnknownNameError, "'ghost'"),
    ]
    for call, cls, text in cases:
        with pytest.raises(armkit.ArmkitError) as info:
            call()
        assert type(info.value) is cls, f"{text}: got {type(info.value).__name__}: {info.value}"
        assert text in str(info.value), (text, str(info.value))


def test_spatial_errors():
    from armkit import spatial

    with pytest.raises(armkit.ShapeError, match=r"R: expected shape \(3, 3\) or \(n, 3, 3\)"):
        spatial.matrix_to_rpy(np.eye(4))
    with pytest.raises(armkit.ArmkitError, match="not a rotation"):
        spatial.log_so3(2 * np.eye(3))
    with pytest.raises(armkit.ArmkitError, match="not a rotation"):
        spatial.log_se3(np.diag([1.0, 1.0, -1.0, 1.0]))
    with pytest.raises(armkit.ArmkitError, match="bottom row"):
        spatial.adjoint(np.ones((4, 4)) * 0 + np.eye(4) + np.eye(4, k=-3))
    with pytest.raises(armkit.ArmkitError, match="zero length"):
        spatial.axis_angle_to_matrix([0, 0, 0], 1.0)
    with pytest.raises(armkit.NonFiniteError, match="non-finite"):
        spatial.exp_so3([0, np.nan, 0])
