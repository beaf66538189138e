"""Where the demo's task happens: the robot and its tool frame, the table (a plane), and the poses of the task.

`load_robot` reads an embedded robot or a URDF; for a URDF without ``--tip`` it picks the tool frame with
`choose_tip` (the last link of the arm before a gripper's fingers, preferring a link named like a TCP, tool,
flange, end effector or hand; never a finger). `plan_scene` searches the workspace for a table pose and a tool
direction that the tool reaches within the joint limits at every pose of the task.
"""

import os
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field

import numpy as np

import armkit

__all__ = ["DemoError", "Scene", "TipChoice", "choose_tip", "load_robot", "plan_scene", "check_out_dir",
           "FORCE_N", "SLIDE_M", "PRE_HEIGHT", "APPROACH_HEIGHT"]

FORCE_N = 10.0  # the contact force to hold (N)
SLIDE_M = 0.15  # the sliding distance along the table (m)
PRE_HEIGHT = 0.12  # the pre-contact pose above the table (m)
APPROACH_HEIGHT = 0.02  # where the task-space descent ends (m)
RETRACT_M = 0.10  # the retract lifts the tool this far off the table (m)
LIMIT_MARGIN = 0.05  # rad (or m): how far every IK solution of the task stays from the joint limits
# The largest share of a joint's effort limit that holding a task pose may take: |g(q)| plus, in contact,
# |J^T F| for the FORCE_N contact force (the rest is left to the motion and the controllers' corrections).
STATIC_EFFORT_SHARE = 0.6


class DemoError(Exception):
    """A bad argument or an impossible task: the command prints its message on one line and exits with 2."""


# ------------------------------------------------------------------------------------------ the tool frame

# A finger, a jaw or a gripper's moving part is never the tool frame; nor is a sensor or accessory link.
_FINGER = re.compile(r"finger|jaw|knuckle|thumb|claw|pad|mover|fingertip", re.I)
_ACCESSORY = re.compile(r"camera|sonar|display|screen|range|accelerometer|imu|laser|lidar|head|itb|visual|"
                        r"collision|torso|pedestal|mount_plate|^base$", re.I)
# Preferred names, best first: a TCP, a tool flange, an end effector, a hand, a gripper's base.
_PREFERRED = [(re.compile(p, re.I), label) for p, label in (
    (r"tcp", "TCP"), (r"tool", "tool"), (r"flange", "flange"), (r"(^|_)(ee|eef)(_|$)|end_?effector", "end effector"),
    (r"hand", "hand"), (r"gripper", "gripper"))]


@dataclass
class TipChoice:
    """The tool frame `choose_tip` picked: ``tip`` (a link name), ``joints`` (movable joints from the root to
    it), ``reason`` (one phrase: why this link)."""

    tip: str
    joints: int
    reason: str


def _rank(name):
    for k, (pattern, _) in enumerate(_PREFERRED):
        if pattern.search(name):
            return k
    return len(_PREFERRED)


def choose_tip(urdf):
    """The tool frame of the arm in the URDF file or text ``urdf`` (`TipChoice`), or `DemoError` (one line).

    Rules: links reached through a mimic joint, or through the master joint of a mimic (a gripper's drive),
    links named like a finger or jaw and everything below them, and accessory links (cameras, sensors, a
    head, a torso) are not candidates. Among the rest, those with the most movable joints from the root, and
    of those the last ones along their branch (no candidate below them), are the arm's ends; the best
    preferred name (TCP, tool, flange, ee/end effector, hand, gripper) wins. Two ends on different branches
    with equal rank (two arms) are refused with the option ``--tip``.
    """
    text = str(urdf)
    try:
        root = ET.fromstring(text) if text.lstrip().startswith("<") else ET.parse(text).getroot()
    except (ET.ParseError, OSError) as e:
        raise DemoError(f"cannot read the URDF: {e}") from None
    links = [link.get("name") for link in root.findall("link")]
    parent_of, joint_to = {}, {}
    masters = {m.get("joint") for m in root.iter("mimic")}
    for j in root.findall("joint"):
        p, c = j.find("parent"), j.find("child")
        if p is None or c is None:
            continue
        parent_of[c.get("link")] = p.get("link")
        joint_to[c.get("link")] = j
    excluded = set()

    def blocked(link):
        j = joint_to.get(link)
        if j is None:
            return False
        return (j.find("mimic") is not None or j.get("name") in masters or bool(_FINGER.search(link))
                or j.get("type") == "prismatic")

    movable = {}
    for link in links:
        n, cur, bad = 0, link, False
        while cur in joint_to:
            if blocked(cur):
                bad = True
            if joint_to[cur].get("type") in ("revolute", "continuous", "prismatic"):
                n += 1
            cur = parent_of[cur]
        movable[link] = n
        if bad or _FINGER.search(link) or _ACCESSORY.search(link):
            excluded.add(link)
    candidates = [link for link in links if link not in excluded and movable[link] > 0]
    if not candidates:
        raise DemoError("found no arm in the URDF (no link below a movable joint that is not a finger): give --tip")
    most = max(movable[c] for c in candidates)
    deepest = [c for c in candidates if movable[c] == most]

    def ancestors(link):
        out = set()
        while link in parent_of:
            link = parent_of[link]
            out.add(link)
        return out

    ends = [c for c in deepest if not any(c in ancestors(o) for o in deepest if o != c)]
    best = min(_rank(c) for c in ends)
    top = sorted(c for c in ends if _rank(c) == best)
    if len(top) > 1:
        raise DemoError(f"the URDF has several arm ends ({', '.join(top)}): choose the tool frame with --tip "
                        f"{top[0]}")
    if best < len(_PREFERRED):
        reason = f"the {_PREFERRED[best][1]} link at the end of the {most}-joint chain"
    else:
        reason = f"the last link of the {most}-joint chain"
    return TipChoice(top[0], most, reason)


def load_robot(spec, tip=None):
    """``(robot, note)``: the robot named ``spec`` (embedded) or read from the URDF file ``spec`` with the tool
    frame ``tip`` (default: `choose_tip`), and a one-line note saying which tool frame is used and how to
    change it. `DemoError` when neither loads."""
    if spec.endswith(".urdf") or os.path.sep in spec or os.path.exists(spec):
        if not os.path.isfile(spec):
            raise DemoError(f"no such URDF file: {spec}")
        if tip is None:
            choice = choose_tip(spec)
            tip, note = choice.tip, f"tool frame {choice.tip}: {choice.reason} (change it with --tip FRAME)"
        else:
            note = f"tool frame {tip} (from --tip)"
        try:
            robot = armkit.Robot.from_urdf(spec, tip=tip)
        except (armkit.ArmkitError, OSError) as e:
            raise DemoError(f"cannot load {spec} with the tool frame {tip}: {_one_line(e)}") from None
        return robot, note
    if spec not in armkit.models.names():
        raise DemoError(f"unknown robot '{spec}' (embedded: {', '.join(armkit.models.names())}; or a URDF path)")
    robot = armkit.models.load(spec)
    if tip is not None:
        try:
            robot.end_effector = tip
        except armkit.ArmkitError as e:
            raise DemoError(f"unknown tip frame '{tip}': {_one_line(e)}") from None
        return robot, f"tool frame {tip} (from --tip)"
    return robot, f"tool frame {robot.end_effector} (the model's end effector; change it with --tip FRAME)"


def _one_line(e):
    return " ".join(str(e).split())


def check_out_dir(out):
    """The absolute path of the output folder ``out``, created (with its parents); `DemoError` in one line when it cannot be."""
    out = os.path.abspath(out)
    if os.path.exists(out) and not os.path.isdir(out):
        raise DemoError(f"the output path exists and is not a folder: {out}")
    parent = os.path.dirname(out)
    if not os.path.isdir(parent):
        raise DemoError(f"the output folder's parent does not exist: {parent}")
    try:
        os.makedirs(out, exist_ok=True)
        probe = os.path.join(out, ".armkit-write-test")
        with open(probe, "w"):
            pass
        os.remove(probe)
    except OSError as e:
        raise DemoError(f"cannot write the output folder {out}: {e.strerror or e}") from None
    return out


# ------------------------------------------------------------------------------------------------ the scene


@dataclass
class Scene:
    """Where the task of ``robot`` happens (world frame, m): the table, a plane through ``contact`` with the unit outward
    ``normal``; the tool orientation ``rotation`` (``world_from_tool``'s rotation: its z axis along
    ``-normal``, into the table); the slide direction ``slide_dir`` (unit, in the table's plane); the start
    configuration ``q0`` and ``q_task`` (the IK solutions of `poses`, in order)."""

    robot: object
    contact: np.ndarray
    normal: np.ndarray
    rotation: np.ndarray
    slide_dir: np.ndarray
    q0: np.ndarray
    q_task: list = field(default_factory=list)

    def pose(self, point):
        """``world_from_tool`` with the task orientation at ``point`` (3,)."""
        out = np.eye(4)
        out[:3, :3] = self.rotation
        out[:3, 3] = point
        return out

    @property
    def table_z(self):
        """The height of the contact point (m): the table's height for a horizontal table."""
        return float(self.contact[2])

    @property
    def slide_start(self):
        """The start of the slide on the table (3,)."""
        return self.contact - 0.5 * SLIDE_M * self.slide_dir

    @property
    def slide_end(self):
        """The end of the slide on the table (3,)."""
        return self.contact + 0.5 * SLIDE_M * self.slide_dir

    @property
    def pre(self):
        """The pre-contact point, ``PRE_HEIGHT`` above the start of the slide."""
        return self.slide_start + PRE_HEIGHT * self.normal

    @property
    def approach(self):
        """Where the task-space descent ends, ``APPROACH_HEIGHT`` above the start of the slide."""
        return self.slide_start + APPROACH_HEIGHT * self.normal

    @property
    def retract(self):
        """Where the retract ends, ``RETRACT_M`` above the end of the slide."""
        return self.slide_end + RETRACT_M * self.normal

    @property
    def q_pre(self):
        """The IK solution of the pre-contact pose (where the joint-space phase ends)."""
        return self.q_task[0]

    def points(self):
        """The task's points in order: pre-contact, approach, slide start, contact (mid-slide), slide end,
        retract."""
        return [self.pre, self.approach, self.slide_start, self.contact, self.slide_end, self.retract]

    def describe(self):
        """One line: the table's point and normal, the tool's direction and the slide's direction."""
        f = lambda v: "(" + ", ".join(f"{x:+.3f}" for x in v) + ")"  # noqa: E731
        return (f"table through {f(self.contact)} m with normal {f(self.normal)}, tool z {f(self.rotation[:, 2])}, "
                f"slide {SLIDE_M * 100:.0f} cm along {f(self.slide_dir)}")


def _start_configuration(robot):
    """The neutral configuration (clipped to the limits) when every joint holds it against gravity with at most
    half its effort limit; otherwise, of 500 random configurations within the limits (seeded), the one with
    the smallest largest ratio ``|g_k(q)| / effort_k`` (a start the arm can hold: some URDFs' neutral pose,
    the arm stretched out sideways, needs more than its motors give)."""
    lo, hi = np.asarray(robot.lower, float), np.asarray(robot.upper, float)
    q = np.clip(np.asarray(robot.neutral(), dtype=float), lo, hi)
    both = np.isfinite(lo) & np.isfinite(hi)
    mid = np.where(both, 0.5 * (np.where(both, lo, 0.0) + np.where(both, hi, 0.0)), 0.0)
    q = np.where(np.isfinite(q), q, mid)
    effort = np.where(np.isfinite(robot.effort_limits), robot.effort_limits, np.inf)

    def load(qs):
        return np.max(np.abs(np.atleast_2d(robot.gravity_torques(qs))) / effort, axis=-1)

    if load(q)[0] <= 0.5:
        return q
    samples = np.asarray(robot.random_configurations(500, seed=1), dtype=float)
    return samples[int(np.argmin(load(samples)))]


def _near(robot, q, ref):
    """``q`` with each joint moved by whole turns (2 pi) toward ``ref`` while it stays within the limits."""
    q = q.copy()
    for k in range(len(q)):
        for _ in range(3):
            step = -2 * np.pi * np.sign(q[k] - ref[k])
            if abs(q[k] + step - ref[k]) < abs(q[k] - ref[k]) and robot.lower[k] <= q[k] + step <= robot.upper[k]:
                q[k] += step
    return q


def _frame(z, x_hint):
    """A rotation with z axis ``z`` and x axis the part of ``x_hint`` orthogonal to it."""
    z = z / np.linalg.norm(z)
    x = x_hint - np.dot(x_hint, z) * z
    if np.linalg.norm(x) < 1e-6:
        x = np.cross(z, [0.0, 1.0, 0.0]) if abs(z[1]) < 0.9 else np.cross(z, [1.0, 0.0, 0.0])
    x /= np.linalg.norm(x)
    return np.stack([x, np.cross(z, x), z], axis=1)


KINDS = ("table", "wall", "tilted")


def _candidates(shoulder, reach, kind):
    """Candidate scenes ``(contact, normal, rotation, slide_dir)`` of one ``kind``, most natural first:
    ``"table"`` a horizontal table with the tool pointing down, ``"wall"`` a wall facing the base with the tool
    horizontal, ``"tilted"`` a table tilted 30 degrees toward the base; in front of the shoulder, then around
    the base (every 45 degrees of azimuth), at 35-65 % of the arm's reach, with four turns of the tool about
    its axis."""
    out = []
    up = np.array([0.0, 0.0, 1.0])
    for az in np.radians([0, 90, -90, 45, -45, 180, 135, -135]):
        radial = np.array([np.cos(az), np.sin(az), 0.0])
        side = np.array([-np.sin(az), np.cos(az), 0.0])
        for a in (0.5, 0.4, 0.6):
            for b in (0.25, 0.4, 0.1):
                if kind == "table":
                    normal, contact = up, shoulder + a * reach * radial - b * reach * up
                elif kind == "wall":
                    normal, contact = -radial, shoulder + a * reach * radial + (0.25 - b) * reach * up
                else:
                    normal = np.cos(np.radians(30)) * up - np.sin(np.radians(30)) * radial
                    contact = shoulder + a * reach * radial - b * reach * up
                slide = side - np.dot(side, normal) * normal
                slide /= np.linalg.norm(slide)
                for yaw in (0.0, np.pi / 2, np.pi, -np.pi / 2):
                    hint = np.cos(yaw) * radial + np.sin(yaw) * side
                    out.append((contact, normal, _frame(-normal, hint), slide))
    return out


def plan_scene(robot, max_checks=40):
    """Places the table and the task in the robot's workspace (`Scene`), or `DemoError` in one line.

    For each kind of surface in turn (`KINDS`: a table with the tool pointing down, a wall, a tilted table),
    the candidates of `_candidates` are screened at once by IK of their contact pose (``robot.ik_batch``,
    within the joint limits); those that reach it are ranked by the smallest singular value of the tool
    Jacobian there (far from singular first, the natural order breaking near-ties), and the first
    ``max_checks`` are checked in full: every pose of the task (pre-contact, approach, both ends of the
    slide, the retract) reached by IK seeded from its neighbour, at least ``LIMIT_MARGIN`` from every joint
    limit, with no joint moving more than 1 rad between neighbouring poses (no jump between IK branches), and
    the joint-space motion from the start keeping the tool 2 cm above the table. The robot needs 6 or more
    joints (a full tool pose).
    """
    if robot.nq < 6:
        raise DemoError(f"robot {robot.name} has {robot.nq} joints to its tool frame {robot.end_effector}: the demo "
                        "needs 6 or more (a full tool pose; choose another tool frame with --tip)")
    q0 = _start_configuration(robot)
    samples = robot.random_configurations(2000, seed=0)
    frames = np.asarray(robot.fk_all(q0), dtype=float)[:, :3, 3]
    shoulder = frames[min(1, len(frames) - 1)]
    tips = np.asarray(robot.fk(samples), dtype=float)[:, :3, 3]
    reach = float(np.max(np.linalg.norm(tips - shoulder, axis=1)))
    tried, reached, weak = 0, 0, []
    for kind in KINDS:
        cands = _candidates(shoulder, reach, kind)
        tried += len(cands)
        res = robot.ik_batch(np.array([_pose(rot, c) for c, _, rot, _ in cands]), seeds=q0, max_time=0.02,
                             max_restarts=10)
        ok = np.flatnonzero(res["success"])
        reached += len(ok)
        if len(ok) == 0:
            continue
        sigma = np.array([np.min(robot.singular_values(res["q"][k])) for k in ok])
        order = ok[np.lexsort((ok, -np.round(sigma / max(sigma.max(), 1e-12), 1)))]
        for k in order[:max_checks]:
            contact, normal, rot, slide = cands[k]
            scene = Scene(robot, contact, normal, rot, slide, q0)
            why = _check(robot, scene, np.asarray(res["q"][k], dtype=float))
            if why is None:
                return scene
            if isinstance(why, tuple):
                weak.append(why)
    if reached == 0:
        raise DemoError(f"the tool frame {robot.end_effector} of {robot.name} reaches no table, wall or tilted "
                        f"table around the base within its joint limits (tried {tried} poses at 35-65 % of its "
                        "reach; choose another tool frame with --tip)")
    if weak:
        share, joint, need, limit = min(weak)
        raise DemoError(f"{robot.name} cannot hold any reachable task pose within its effort limits: at best joint "
                        f"{joint} needs {need:.3g} N m against gravity and the {FORCE_N:g} N contact, {100 * share:.0f} % "
                        f"of its {limit:.3g} N m limit (the demo allows {100 * STATIC_EFFORT_SHARE:.0f} %; the URDF's "
                        "effort limits are what it reads)")
    raise DemoError(f"the tool frame {robot.end_effector} of {robot.name} reaches {reached} contact poses but no "
                    "whole task (approach, slide, retract) within its joint limits without a jump between IK "
                    "branches or a joint-space path through the table (choose another tool frame with --tip)")


def _pose(rot, point):
    out = np.eye(4)
    out[:3, :3] = rot
    out[:3, 3] = point
    return out


def _check(robot, scene, q_contact):
    """Fills ``scene.q_task`` and returns None when every pose of the task is reachable continuously from the
    contact pose and can be held within ``STATIC_EFFORT_SHARE`` of every effort limit; otherwise returns False
    (not reachable) or ``(share, joint, torque, limit)`` (reachable, but the robot is too weak to hold it)."""
    # Contact -> slide start -> approach -> pre (backwards), then contact -> slide end -> retract.
    pts = scene.points()
    back, fwd = [pts[2], pts[1], pts[0]], [pts[4], pts[5]]
    sols = {3: q_contact}
    for chain, idx in ((back, (2, 1, 0)), (fwd, (4, 5))):
        seed = q_contact
        for point, i in zip(chain, idx):
            r = robot.ik(scene.pose(point), seed=seed, max_time=0.05, max_restarts=20)
            if not r.success:
                return False
            q = _near(robot, np.asarray(r.q, dtype=float), seed)
            margin = np.minimum(q - robot.lower, robot.upper - q)
            if np.any(margin < LIMIT_MARGIN) or np.max(np.abs(q - seed)) > 1.0:
                return False
            sols[i] = q
            seed = q
    margin = np.minimum(q_contact - robot.lower, robot.upper - q_contact)
    if np.any(margin < LIMIT_MARGIN):
        return False
    # The joint-space phase moves along the straight joint-space segment q0 -> q_pre: the tool must stay at
    # least 2 cm above the table all along it (the table is an infinite plane).
    s = np.linspace(0.0, 1.0, 41)[:, None]
    path = np.asarray(robot.fk(scene.q0 + s * (sols[0] - scene.q0)), dtype=float)[:, :3, 3]
    if np.min((path - scene.contact) @ scene.normal) < 0.02:
        return False
    # Static torques: tau = g(q) - J^T F at the poses in contact (the table pushes the tool with F = FORCE_N n
    # at slide start, contact and slide end), g(q) alone at the others; bounded by |g| + |J^T F| per joint.
    limits = np.where(np.isfinite(robot.effort_limits), robot.effort_limits, np.inf)
    wrench = np.concatenate([FORCE_N * np.asarray(scene.normal, dtype=float), np.zeros(3)])
    need = np.zeros(robot.nq)
    for i in range(6):
        tau = np.abs(robot.gravity_torques(sols[i]))
        if i in (2, 3, 4):
            tau = tau + np.abs(robot.jacobian(sols[i], reference="world").T @ wrench)
        need = np.maximum(need, tau)
    # a zero effort limit (some URDFs' placeholder) holds nothing: an infinite share, without numpy's warning
    share = np.divide(need, limits, out=np.full(robot.nq, np.inf), where=limits > 0)
    if np.max(share) > STATIC_EFFORT_SHARE:
        k = int(np.argmax(share))
        return float(share[k]), robot.joint_names[k], float(need[k]), float(limits[k])
    scene.q_task = [sols[i] for i in range(6)]
    return None
