"""armkit and Pinocchio side by side, in one process:
``python -m armkit.bench [kin|dyn|ik|all] [--repeat N] [--json PATH] [--quick]``.

Robots: example-robot-data's ``panda.urdf`` with the fingers locked (armkit ``tip="panda_hand_tcp"``,
Pinocchio ``buildReducedModel`` locking both finger joints) and ``ur5_robot.urdf``.

For each case it prints medians of:

- per call from Python: one call on one configuration (``timeit``, statements without a lambda so both
  libraries pay only their own call overhead), the median over repeats;
- a batch of 10,000 configurations: armkit's batched call on 1 thread against Pinocchio's fastest
  1-thread path (a Python loop over the configurations), then armkit's batch on 2 threads as its scaling
  (not a ratio to Pinocchio: the thread-count table of ``dyn`` compares both libraries on 1 and 2 threads);
- native per-call figures, when JSON files are present: armkit's (``$ARMKIT_NATIVE_JSON``, default
  ``bench-results/armkit-native*.json`` as written by
  ``cargo bench -p armkit --bench native -- ROBOT.urdf TIP bench-results/armkit-native-ROBOT.json``, or the medians of the core's criterion benches named ``ROBOT/ALGO``
  found under ``target/criterion/``, e.g. after
  ``cargo bench -p armkit --bench kinematics -- --warm-up-time 1 --measurement-time 2``) and
  Pinocchio's C++ figures (``$PINOCCHIO_NATIVE_JSON``, a glob, default ``bench-results/pinocchio-native*.json``,
  as written by ``OUT=bench-results/pinocchio-native-ROBOT.json bash shared/bench/pinocchio-native/run.sh``).

Both JSON files use the layout ``{"robots": {ROBOT: {"algos": {ALGO: {"median_us": x}}}}}``.

Sections: ``kin`` (FK, Jacobians; Pinocchio's FK is its one-call ``framesForwardKinematics``, which places
all of its frames, a frame per joint besides one per link: more work than armkit's link frames, said in the
printed note), ``dyn`` (inverse/forward dynamics, mass matrix, gravity; Pinocchio's ABA in its faster
``pin.Convention.WORLD``; then the batch of inverse and forward dynamics on 1 and 2 threads against
``pin.rneaInParallel``/``pin.abaInParallel``),
``ik`` (``robot.ik`` against Pinocchio's textbook CLIK loop and, when ``roboticstoolbox`` is importable,
the Robotics Toolbox's C++ ``ik_LM``: success rates and times per solve; ``ik_batch`` throughput).

Sections are pluggable: ``SECTIONS[name]`` is a function ``(ctx) -> list[Case | Table]``; ``run`` times
the ``Case`` objects itself, a ``Table`` holds figures the section measured (``ctx["repeat"]`` and the sizes
in ``ctx``). ``--json PATH`` writes every printed figure (and the run's circumstances: versions, cores, load
average); ``--quick`` runs tiny sizes once, a smoke test whose figures are not measurements.
"""

import os

# Pinocchio's *InParallel calls run on OpenMP, whose idle workers spin for a while after each call and keep
# the other core busy for whatever is timed next (armkit's batches or Pinocchio's own). Passive waiting,
# set before Pinocchio is first imported, lets both libraries use both cores (README's tables use it).
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

import argparse
import contextlib
import glob
import json
import statistics
import sys
import timeit
from dataclasses import dataclass, field
from typing import Callable, Dict, List, Optional

import numpy as np

import armkit

BATCH = 10_000
IK_TARGETS = 200
QUICK_BATCH = 40


@dataclass
class Arm:
    """One robot loaded in both libraries, with shared random inputs."""

    name: str
    robot: "armkit.Robot"
    pin_model: object
    pin_data: object
    frame: str
    pin_frame_id: int
    q: np.ndarray  # (BATCH, nq) random configurations within limits
    qd: np.ndarray  # (BATCH, nq) in [-1, 1]
    qdd: np.ndarray  # (BATCH, nq) in [-1, 1]


@dataclass
class Case:
    """One timed operation.

    ``armkit_stmt``/``pin_stmt`` are timeit statements run on one configuration with the names in ``env``
    (``q``, ``qd``, ``qdd`` are bound to the first configuration); ``armkit_batch``/``pin_batch`` take the
    whole ``(BATCH, nq)`` arrays. ``native`` names the algorithm in the native JSON files:
    ``(armkit key or tuple of candidate keys, pinocchio key)``; armkit's criterion benches name them
    ``ROBOT/ALGO`` (e.g. ``panda/fk_frames``).
    """

    arm: str
    what: str
    armkit_stmt: str
    pin_stmt: Optional[str]
    env: Dict[str, object]
    armkit_batch: Optional[Callable] = None
    pin_batch: Optional[Callable] = None
    native: tuple = (None, None)
    notes: List[str] = field(default_factory=list)


@dataclass
class Table:
    """Figures a section measured itself, printed under the section's cases: ``rows`` are dicts,
    ``columns`` are ``(key, header, width, kind)`` with kind ``s`` (text), ``d`` (integer), ``us``/``ms``
    (times), ``pct`` (percent), ``x`` (a ratio in the row) or ``ratio`` (key is ``(armkit key, pin key)``:
    pin / armkit, > 1 means armkit is faster)."""

    title: str
    note: str
    columns: list
    rows: List[dict]


def erd_robots_dir():
    import sysconfig

    for base in [sysconfig.get_paths()["purelib"], *sys.path]:
        d = os.path.join(base, "cmeel.prefix", "share", "example-robot-data", "robots")
        if os.path.isdir(d):
            return d
    raise SystemExit("example-robot-data is not installed: pip install example-robot-data")


def load_arms(seed=0, n=None):
    """Both robots in both libraries, with `n` (default ``BATCH``) shared random states."""
    import pinocchio as pin

    root = erd_robots_dir()
    specs = [
        ("panda", "panda_description/urdf/panda.urdf", "panda_hand_tcp", ["panda_finger_joint1", "panda_finger_joint2"]),
        ("ur5", "ur_description/urdf/ur5_robot.urdf", None, []),
    ]
    arms = []
    rng = np.random.default_rng(seed)
    for name, rel, tip, lock in specs:
        path = os.path.join(root, rel)
        robot = armkit.Robot.from_urdf(path, tip=tip)
        model = pin.buildModelFromUrdf(path)
        if lock:
            model = pin.buildReducedModel(model, [model.getJointId(j) for j in lock], pin.neutral(model))
        assert list(model.names)[1:] == robot.joint_names, (list(model.names), robot.joint_names)
        frame = robot.end_effector
        fid = model.getFrameId(frame, pin.FrameType.BODY)
        q = robot.random_configurations(n or BATCH, seed=seed)
        qd = rng.uniform(-1, 1, size=q.shape)
        qdd = rng.uniform(-1, 1, size=q.shape)
        arms.append(Arm(name, robot, model, model.createData(), frame, fid, q, qd, qdd))
    return arms


def kin_cases(ctx):
    import pinocchio as pin

    cases = []
    for arm in ctx["arms"]:
        m, d, r, fid = arm.pin_model, arm.pin_data, arm.robot, arm.pin_frame_id
        lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        env = dict(r=r, pin=pin, m=m, d=d, fid=fid, lwa=lwa, q=arm.q[0], qd=arm.qd[0], qdd=arm.qdd[0],
                   ffk=pin.framesForwardKinematics, jac=pin.computeFrameJacobian)

        def pin_fk_loop(Q, m=m, d=d):
            ffk = pin.framesForwardKinematics
            for q in Q:
                ffk(m, d, q)

        def pin_jac_loop(Q, m=m, d=d, fid=fid):
            jac = pin.computeFrameJacobian
            for q in Q:
                jac(m, d, q, fid, lwa)

        nbody = sum(f.type == pin.FrameType.BODY for f in m.frames)
        cases.append(Case(arm.name, "fk + all frames", "r.fk_all(q)", "ffk(m, d, q)", env,
                          armkit_batch=r.fk_all, pin_batch=pin_fk_loop,
                          native=(("fk_all", "fk_frames"), "fk+updateFramePlacements"),
                          notes=[f"fk + all frames: armkit's fk_all places its {len(r.frame_names)} link frames "
                                 f"and returns them as an array; pin.framesForwardKinematics (one call, its "
                                 f"fastest Python path) places all {m.nframes} of its frames ({nbody} BODY "
                                 "frames, one per link, and one per joint besides): Pinocchio does more work "
                                 "here; the native column times its BODY frames only (equal work)"]))
        cases.append(Case(arm.name, "fk, one frame", "r.fk(q)", None, env, armkit_batch=r.fk,
                          native=(("fk", "fk_frame"), None)))
        cases.append(Case(arm.name, "jacobian (world / LWA)", "r.jacobian(q)", "jac(m, d, q, fid, lwa)", env,
                          armkit_batch=r.jacobian, pin_batch=pin_jac_loop,
                          native=(("jacobian", "frame_jacobian"), "computeFrameJacobian")))
    return cases


@contextlib.contextmanager
def armkit_threads(n):
    """armkit's batches on `n` threads inside the block (0: the default pool), then the default again."""
    armkit.set_num_threads(n)
    try:
        yield
    finally:
        armkit.set_num_threads(0)


def dyn_cases(ctx):
    """inverse_dynamics vs pin.rnea, mass_matrix vs pin.crba, forward_dynamics vs pin.aba, gravity_torques
    vs pin.computeGeneralizedGravity: per call, and a batch against a Python loop; then the batch of
    inverse (forward) dynamics against ``pin.rneaInParallel`` (``pin.abaInParallel``) on 1 and 2 threads,
    armkit on as many (``armkit.set_num_threads``). Pinocchio's batches take its own ``(nq, n)``
    column-major layout, prepared outside the timing."""
    import pinocchio as pin

    cases, rows = [], []
    for arm in ctx["arms"]:
        m, d, r = arm.pin_model, arm.pin_data, arm.robot
        Q, QD, QDD = arm.q, arm.qd, arm.qdd
        TAU = r.inverse_dynamics(Q, QD, QDD)
        world = pin.Convention.WORLD
        env = dict(r=r, m=m, d=d, q=Q[0], qd=QD[0], qdd=QDD[0], tau=TAU[0], rnea=pin.rnea, crba=pin.crba,
                   aba=pin.aba, grav=pin.computeGeneralizedGravity, world=world)

        def aba_world(m, d, q, qd, tau, world=world):
            return pin.aba(m, d, q, qd, tau, world)

        def loop(f, *arrays, m=m, d=d):
            def run_loop(_):
                for xs in zip(*arrays):
                    f(m, d, *xs)

            return run_loop

        cases.append(Case(arm.name, "inverse dynamics", "r.inverse_dynamics(q, qd, qdd)", "rnea(m, d, q, qd, qdd)",
                          env, armkit_batch=lambda _, r=r, QD=QD, QDD=QDD, Q=Q: r.inverse_dynamics(Q, QD, QDD),
                          pin_batch=loop(pin.rnea, Q, QD, QDD), native=(("inverse_dynamics", "rnea"), "rnea")))
        cases.append(Case(arm.name, "mass matrix", "r.mass_matrix(q)", "crba(m, d, q)", env,
                          armkit_batch=r.mass_matrix, pin_batch=loop(pin.crba, Q),
                          native=(("mass_matrix", "crba"), "crba"),
                          notes=["pin.crba's Python binding returns the full symmetric matrix (pin 4.1: the C++ "
                                 "fills the upper triangle, the binding copies it down), as armkit does: same "
                                 "work"]))
        cases.append(Case(arm.name, "forward dynamics", "r.forward_dynamics(q, qd, tau)",
                          "aba(m, d, q, qd, tau, world)", env,
                          armkit_batch=lambda _, r=r, Q=Q, QD=QD, TAU=TAU: r.forward_dynamics(Q, QD, TAU),
                          pin_batch=loop(aba_world, Q, QD, TAU), native=(("forward_dynamics", "aba"), "aba"),
                          notes=["forward dynamics: pin.aba with pin.Convention.WORLD, its faster convention "
                                 "(the native column is the faster of LOCAL and WORLD)"]))
        cases.append(Case(arm.name, "gravity torques", "r.gravity_torques(q)", "grav(m, d, q)", env,
                          armkit_batch=r.gravity_torques, pin_batch=loop(pin.computeGeneralizedGravity, Q),
                          native=(("gravity_torques", "gravity"), "computeGeneralizedGravity")))

        # the batch on a given number of threads, both libraries
        pool = pin.ModelPool(m, 2)
        Qc, QDc, QDDc, TAUc = (np.asfortranarray(x.T) for x in (Q, QD, QDD, TAU))
        pairs = [("inverse dynamics", "rneaInParallel", lambda: r.inverse_dynamics(Q, QD, QDD),
                  lambda k: pin.rneaInParallel(k, pool, Qc, QDc, QDDc)),
                 ("forward dynamics", "abaInParallel", lambda: r.forward_dynamics(Q, QD, TAU),
                  lambda k: pin.abaInParallel(k, pool, Qc, QDc, TAUc))]
        for what, pin_name, ak_fn, pin_fn in pairs:
            for k in (1, 2):
                with armkit_threads(k):
                    ak_fn()  # warm-up: the pool's threads start
                    akb = batch_ms(lambda _: ak_fn(), None, ctx["repeat"])
                pin_fn(k)
                pnb = batch_ms(lambda _: pin_fn(k), None, ctx["repeat"])
                rows.append(dict(robot=arm.name, what=what, pin_call=f"pin.{pin_name}", threads=k, n=len(Q),
                                 armkit_batch_ms=akb, pin_batch_ms=pnb))
    table = Table("batch by thread count", f"a batch of {len(ctx['arms'][0].q)} states; armkit threads set with "
                  "armkit.set_num_threads(k); Pinocchio's own parallel batch on a ModelPool",
                  [("robot", "robot", 6, "s"), ("what", "operation", 18, "s"), ("pin_call", "Pinocchio call", 20, "s"),
                   ("threads", "threads", 7, "d"), ("armkit_batch_ms", "armkit", 12, "ms"),
                   ("pin_batch_ms", "pin", 12, "ms"), (("armkit_batch_ms", "pin_batch_ms"), "ratio", 7, "ratio")],
                  rows)
    return cases + [table]


def clik(pin, model, data, fid, target, q0, eps=1e-5, it_max=1000, dt=1e-1, damp=1e-12):
    """Pinocchio's textbook CLIK on a frame, as in its "inverse kinematics" example: err = log6(oMf^-1 oMdes)
    in LOCAL, v = -J^T (J J^T + damp I)^-1 err with J = -Jlog6(dMf^-1) J_frame, q <- integrate(q, v dt). No
    joint limits, no restarts. Returns (q, converged)."""
    q = q0.copy()
    for _ in range(it_max):
        pin.framesForwardKinematics(model, data, q)
        dmf = data.oMf[fid].actInv(target)
        err = pin.log(dmf).vector
        if np.linalg.norm(err) < eps:
            return q, True
        J = pin.computeFrameJacobian(model, data, q, fid, pin.ReferenceFrame.LOCAL)
        J = -np.dot(pin.Jlog6(dmf.inverse()), J)
        v = -J.T.dot(np.linalg.solve(J.dot(J.T) + damp * np.eye(6), err))
        q = pin.integrate(model, q, v * dt)
    return q, False


def _import_rtb():
    try:
        import roboticstoolbox as rtb

        return rtb, None
    except Exception as e:  # optional: any import failure means "not compared"
        return None, f"{type(e).__name__}: {e}"


def _within(q, lo, hi):
    return bool(np.all(q >= lo - 1e-12) and np.all(q <= hi + 1e-12))


def _ik_row(arm, solver, seeding, times, ok, ok_in, n):
    t = np.asarray(times) * 1e6
    return dict(robot=arm, solver=solver, seed=seeding, n=n, success_pct=100.0 * ok / n,
                success_within_limits_pct=100.0 * ok_in / n, mean_us=float(t.mean()), median_us=float(np.median(t)))


def ik_cases(ctx):
    """armkit's ``robot.ik`` (projected Levenberg-Marquardt within limits, random restarts within 5 ms) vs
    Pinocchio's textbook CLIK loop in Python (``clik``) vs, when importable, the Robotics Toolbox's C++
    ``ik_LM`` (joint limits on, on the Toolbox's own model of the arm: its Panda, its DH UR5). Targets are
    the FK of random configurations within limits; each solver starts from the mid-limit seed, then from
    a random configuration within limits; tolerance 1e-5 (armkit: position and rotation; CLIK: |log6|;
    ik_LM: E = e^T e / 2 = 5e-11). Success is each solver's own verdict; "within limits" also asks the
    answer to respect the joint limits. Then ``ik_batch`` throughput on 1 thread and all cores."""
    import pinocchio as pin

    n, nb, repeat = ctx["ik_targets"], ctx["ik_batch"], ctx["repeat"]
    rtb, why = _import_rtb()
    rows, brows = [], []
    for arm in ctx["arms"]:
        r, m, d, fid = arm.robot, arm.pin_model, arm.pin_data, arm.pin_frame_id
        lo, hi = r.lower, r.upper
        mid = np.where(np.isfinite(lo) & np.isfinite(hi), 0.5 * (lo + hi), 0.0)
        targets = r.fk(r.random_configurations(n, seed=42))
        rand_seeds = r.random_configurations(n, seed=7)
        seedings = [("mid-limit", lambda i: mid), ("random", lambda i: rand_seeds[i])]
        for seeding, seed_of in seedings:
            times, ok, ok_in = [], 0, 0
            for i in range(n):
                t0 = timeit.default_timer()
                res = r.ik(targets[i], seed=seed_of(i), position_tolerance=1e-5, rotation_tolerance=1e-5,
                           rng_seed=i)
                times.append(timeit.default_timer() - t0)
                ok += res.success
                ok_in += res.success and _within(res.q, lo, hi)
            rows.append(_ik_row(arm.name, "armkit robot.ik", seeding, times, ok, ok_in, n))
            times, ok, ok_in = [], 0, 0
            for i in range(n):
                target = pin.SE3(targets[i][:3, :3].copy(), targets[i][:3, 3].copy())
                t0 = timeit.default_timer()
                q, success = clik(pin, m, d, fid, target, seed_of(i))
                times.append(timeit.default_timer() - t0)
                ok += success
                ok_in += success and _within(q, lo, hi)
            rows.append(_ik_row(arm.name, "pin CLIK (Python)", seeding, times, ok, ok_in, n))
            if rtb is not None:
                rows.append(_rtb_row(rtb, arm.name, seeding, n))
        targets_b = r.fk(r.random_configurations(nb, seed=43))
        for k in (1, 0):
            times = []
            with armkit_threads(k):
                threads = armkit.get_num_threads()
                for _ in range(max(1, repeat // 3)):
                    t0 = timeit.default_timer()
                    out = r.ik_batch(targets_b, seeds=mid, position_tolerance=1e-5, rotation_tolerance=1e-5)
                    times.append(timeit.default_timer() - t0)
            ms = 1e3 * statistics.median(times)
            inside = np.all((out["q"] >= lo - 1e-12) & (out["q"] <= hi + 1e-12), axis=1)
            brows.append(dict(robot=arm.name, threads=threads, n=nb, batch_ms=ms, per_target_us=1e3 * ms / nb,
                              targets_per_s=nb / (ms * 1e-3), success_pct=100.0 * out["success"].mean(),
                              success_within_limits_pct=100.0 * (out["success"] & inside).mean()))
    # ratios against armkit with the same robot and seeding
    for row in rows:
        ak = next(x for x in rows if x["robot"] == row["robot"] and x["seed"] == row["seed"]
                  and x["solver"] == "armkit robot.ik")
        row["mean_ratio"] = row["mean_us"] / ak["mean_us"]
        row["median_ratio"] = row["median_us"] / ak["median_us"]
    notes = [f"{n} targets per robot and seeding; ratio = solver time / armkit time (> 1: armkit faster)"]
    if rtb is None:
        notes.append(f"Robotics Toolbox ik_LM not compared: roboticstoolbox not importable ({why}); "
                     "put it on PYTHONPATH to include it")
    else:
        notes.append("Robotics Toolbox ik_LM runs on its own model and its own targets and seeds (same recipe)")
    t1 = Table("inverse kinematics, per solve from Python", "; ".join(notes),
               [("robot", "robot", 6, "s"), ("solver", "solver", 28, "s"), ("seed", "seed", 9, "s"),
                ("success_pct", "success", 8, "pct"), ("success_within_limits_pct", "in limits", 9, "pct"),
                ("mean_us", "mean", 12, "us"), ("median_us", "median", 12, "us"),
                ("mean_ratio", "mean ratio", 10, "x"), ("median_ratio", "median ratio", 12, "x")], rows)
    t2 = Table("ik_batch throughput", f"{nb} targets from the mid-limit seed, 1 thread and all cores",
               [("robot", "robot", 6, "s"), ("threads", "threads", 7, "d"), ("batch_ms", "batch", 12, "ms"),
                ("per_target_us", "per target", 12, "us"), ("targets_per_s", "targets/s", 10, "d"),
                ("success_pct", "success", 8, "pct"), ("success_within_limits_pct", "in limits", 9, "pct")],
               brows)
    return [t1, t2]


def _rtb_row(rtb, name, seeding, n):
    """ik_LM on the Toolbox's own model of the arm (its Panda, its DH UR5 as an ETS), on targets from its
    own FK of random configurations within its limits, from its mid-limit or a random seed."""
    bot = rtb.models.Panda() if name == "panda" else rtb.models.DH.UR5().ets()
    lo, hi = bot.qlim[0], bot.qlim[1]
    rng = np.random.default_rng(42)
    qs = rng.uniform(lo, hi, size=(n, bot.n))
    seeds = rng.uniform(lo, hi, size=(n, bot.n)) if seeding == "random" else np.tile(0.5 * (lo + hi), (n, 1))
    times, ok, ok_in = [], 0, 0
    for q, seed in zip(qs, seeds):
        T = bot.fkine(q)
        T = T.A if hasattr(T, "A") else np.asarray(T)
        t0 = timeit.default_timer()
        sol = bot.ik_LM(T, q0=seed, tol=5e-11, joint_limits=True)
        times.append(timeit.default_timer() - t0)
        ok += bool(sol.success)
        ok_in += bool(sol.success) and _within(sol.q, lo, hi)
    return _ik_row(name, "Robotics Toolbox ik_LM (C++)", seeding, times, ok, ok_in, n)



# ---- sim: armkit.Simulation against MuJoCo (the sim engineer's group) ----

SIM_STEPS = 1000
SIM_BATCH = 16


def _sim_urdf(rel="panda_description/urdf/panda.urdf"):
    """example-robot-data's URDF prepared for both simulators: visuals, collisions and <dynamics> removed,
    the Panda's fingers locked (fixed joints), so both read the same rigid 7-DoF chain."""
    import re

    with open(os.path.join(erd_robots_dir(), rel)) as f:
        xml = f.read()
    xml = re.sub(r"<visual.*?</visual>", "", xml, flags=re.S)
    xml = re.sub(r"<collision.*?</collision>", "", xml, flags=re.S)
    xml = re.sub(r"<dynamics[^>]*/>", "", xml)
    xml = re.sub(r'(<joint[^>]*name="panda_finger_joint\d"[^>]*type=")prismatic(")', r"\1fixed\2", xml)
    return re.sub(r"<mimic[^>]*/>", "", xml)


def _sim_mujoco(xml, integrator):
    import mujoco

    compiler = '<mujoco><compiler discardvisual="true" balanceinertia="false" fusestatic="false"/></mujoco>'
    m = mujoco.MjModel.from_xml_string(xml.replace("</robot>", compiler + "</robot>", 1))
    m.opt.timestep = 1e-3
    m.opt.integrator = integrator
    m.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT | mujoco.mjtDisableBit.mjDSBL_CONSTRAINT
    return m


def _sim_pair_ms(fa, fb, repeat):
    """The median wall times (ms) of `fa(None)` and `fb(None)`, called alternately `repeat` times each
    (after one untimed call of each), so that both see the same machine load."""
    fa(None)
    fb(None)
    ta, tb = [], []
    for _ in range(repeat):
        for fn, times in ((fa, ta), (fb, tb)):
            t0 = timeit.default_timer()
            fn(None)
            times.append(timeit.default_timer() - t0)
    return 1e3 * statistics.median(ta), 1e3 * statistics.median(tb)


def sim_cases(ctx):
    """armkit.Simulation against MuJoCo on the same Panda URDF (fingers locked), contacts and limits off,
    no damping, dt = 1 ms, in microseconds per step. Each row says what it records:

    - open loop, 1 thread: ``sim.run(record="state")`` (t, q, qd per step, the equal work) and the default
      full log (also qdd, torques, wrenches, sensor, ee pose and twist, energy per step) against
      ``mujoco.rollout`` (the state per step);
    - closed loop: the built-in ``PDGravity`` and ``ComputedTorque`` run in Rust (state log), and a
      numpy PD + bias law called back from each library's loop (armkit: full log; MuJoCo: no record),
      all against MuJoCo's numpy PD + bias loop around ``mj_step``;
    - a batch of 16 x 1000 steps on 2 threads, ``sim.run_batch(record="state")`` against ``rollout``
      with 2 MjData;
    - ``sim.step(tau)`` from a Python loop against ``mj_step`` (neither records)."""
    try:
        import mujoco
        from mujoco import rollout
    except ImportError:
        return [Table("sim", "mujoco not importable: nothing to compare", [("what", "what", 10, "s")], [])]
    steps = 50 if ctx["quick"] else SIM_STEPS
    nb = 4 if ctx["quick"] else SIM_BATCH
    repeat = ctx["repeat"]
    xml = _sim_urdf()
    robot = armkit.Robot.from_urdf(xml)
    nq = robot.nq
    rng = np.random.default_rng(0)
    q0 = rng.uniform(-0.5, 0.5, nq)
    Q0 = rng.uniform(-0.5, 0.5, (nb, nq))
    kp, kd = 100.0, 10.0
    rows = []
    for name, mj_int in [("semi_implicit_euler", mujoco.mjtIntegrator.mjINT_EULER),
                         ("rk4", mujoco.mjtIntegrator.mjINT_RK4)]:
        m = _sim_mujoco(xml, mj_int)
        d = mujoco.MjData(m)
        spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
        state = np.zeros(mujoco.mj_stateSize(m, spec))
        d.qpos[:] = q0
        mujoco.mj_getState(m, d, state, spec)
        states = np.zeros((nb, state.size))
        for i in range(nb):
            d.qpos[:] = Q0[i]
            d.qvel[:] = 0
            mujoco.mj_getState(m, d, states[i], spec)
        sim = armkit.Simulation(robot, integrator=name, damping=0.0, friction=0.0, limits=False, saturate=False)
        per = lambda ms, n=steps: 1e3 * ms / n  # noqa: E731  (ms per run -> us per step)

        def row(what, fa, fb, note, n=steps):
            """A row from armkit's `fa` and MuJoCo's `fb`, timed alternately (the same load for both)."""
            ak, mj = _sim_pair_ms(fa, fb, repeat)
            rows.append(dict(integrator=name, what=what, armkit_us=per(ak, n), mujoco_us=per(mj, n), note=note))

        def mj_open(_):
            rollout.rollout(m, d, state[None], nstep=steps)

        # open loop, 1 thread: the state log (rollout's work), then the full log
        row("open loop, 1 thread", lambda _: sim.run(steps * 1e-3, q0=q0, qd0=np.zeros(nq), record="state"), mj_open,
            "both record the state (t, q, qd) per step")
        row("open loop, full log", lambda _: sim.run(steps * 1e-3, q0=q0, qd0=np.zeros(nq)), mj_open,
            "armkit records more (full log + ee pose/twist, energy); not a goal row")

        # closed loop: a numpy PD + bias law called back from each library's loop
        def law(t, q, qd, sensors, g=robot.gravity_torques):
            return kp * (q0 - q) - kd * qd + g(q)

        def mj_loop(_):
            mujoco.mj_setState(m, d, state, spec)
            for _k in range(steps):
                d.qfrc_applied[:] = kp * (q0 - d.qpos) - kd * d.qvel + d.qfrc_bias
                mujoco.mj_step(m, d)

        row("closed loop, numpy PD",
            lambda _: sim.run(steps * 1e-3, controller=law, q0=q0, qd0=np.zeros(nq), record="state"), mj_loop,
            "armkit: callable in sim.run, state log (gravity by robot.gravity_torques); MuJoCo: qfrc_applied = "
            "PD + qfrc_bias, mj_step, no record; not a goal row")

        # closed loop with the built-in controllers (run in Rust, no Python per step), state log
        for cname, gains in [("PDGravity", dict(kp=kp, kd=kd)), ("ComputedTorque", dict(kp=kp, kd=2.0 * kd))]:
            builtin = getattr(armkit.control, cname, None)
            if builtin is None:
                rows.append(dict(integrator=name, what=f"closed loop, {cname}", note="not on this branch"))
                continue
            try:
                ctrl = builtin(robot, reference=q0, **gains)
            except Exception as e:  # noqa: BLE001  (the constructor's keywords are another engineer's)
                rows.append(dict(integrator=name, what=f"closed loop, {cname}", note=f"not run: {e}"))
                continue
            row(f"closed loop, {cname}",
                lambda _, c=ctrl: sim.run(steps * 1e-3, controller=c, q0=q0, qd0=np.zeros(nq), record="state"),
                mj_loop, "in Rust, state log; against MuJoCo's numpy PD + bias loop (no record)")

        # batch of nb x steps on 2 threads
        datas = [mujoco.MjData(m) for _ in range(2)]
        rollout.rollout(m, datas, states, nstep=steps)
        with armkit_threads(2):
            sim.run_batch(steps * 1e-3, q0=Q0, record="state")
            row(f"batch {nb} x {steps}, 2 thr", lambda _: sim.run_batch(steps * 1e-3, q0=Q0, record="state"),
                lambda _: rollout.rollout(m, datas, states, nstep=steps), "both record the state per step",
                n=nb * steps)

        # sim.step(tau) from a Python loop against mj_step
        tau = np.zeros(nq)

        def ak_steps(_):
            sim.reset(q0)
            for _k in range(steps):
                sim.step(tau)

        def mj_steps(_):
            mujoco.mj_setState(m, d, state, spec)
            for _k in range(steps):
                d.qfrc_applied[:] = tau
                mujoco.mj_step(m, d)

        row("step(tau) from Python", ak_steps, mj_steps, "neither records")
    for r in rows:
        if r.get("armkit_us") and r.get("mujoco_us"):
            if "full log" in r["what"] or "numpy PD" in r["what"]:
                continue  # unequal work: shown, not judged
            r["goal"] = "met" if r["armkit_us"] <= (0.5 if "step(tau)" not in r["what"] else 1.0) * r["mujoco_us"] \
                else "missed"
    return [Table("sim vs MuJoCo", f"us per step, medians of {repeat} (armkit and MuJoCo alternated); Panda 7 "
                  f"DoF, dt = 1 ms, contacts and limits off; goal: armkit <= 1/2 MuJoCo (step(tau): <= MuJoCo); "
                  f"mujoco {mujoco.__version__}",
                  [("integrator", "integrator", 19, "s"), ("what", "case", 29, "s"), ("armkit_us", "armkit", 11, "us"),
                   ("mujoco_us", "mujoco", 11, "us"), (("armkit_us", "mujoco_us"), "ratio", 7, "ratio"),
                   ("goal", "goal", 6, "s"), ("note", "note", 1, "s")], rows)]


# A comfortable Panda configuration for the control cases (tool down, elbow up).
CONTROL_Q0 = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785])


def osc_peer_step(pin, model, data, fid, q, qd, target, kp, kd, q0, kn, dn):
    """One operational-space step as a course user writes it in Python + numpy over Pinocchio's calls:
    ``u = J^T Lambda (kp e + kd e_dot - Jdot qd) + h + (I - J^T Jbar^T) (kn (q0 - q) - dn qd)`` with
    ``Lambda = (J M^-1 J^T)^-1``, ``Jbar = M^-1 J^T Lambda`` and the quaternion orientation error (short way,
    ``2 eps``) -- the same law as ``armkit.control.OperationalSpace`` (the test suite checks they agree)."""
    pin.computeAllTerms(model, data, q, qd)
    pin.updateFramePlacements(model, data)
    pin.computeJointJacobiansTimeVariation(model, data, q, qd)
    lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    J = pin.getFrameJacobian(model, data, fid, lwa)
    Jdot = pin.getFrameJacobianTimeVariation(model, data, fid, lwa)
    M, h = data.M, data.nle
    oMf = data.oMf[fid]
    Minv = np.linalg.inv(M)
    Lam = np.linalg.inv(J @ Minv @ J.T)
    Jbar = Minv @ J.T @ Lam
    qe = pin.Quaternion(oMf.rotation).coeffs()
    qdes = pin.Quaternion(target[:3, :3]).coeffs()
    eta_e, eps_e, eta_d, eps_d = qe[3], qe[:3], qdes[3], qdes[:3]
    eo = eta_e * eps_d - eta_d * eps_e - np.cross(eps_d, eps_e)
    if eta_d * eta_e + eps_d @ eps_e < 0:
        eo = -eo
    e = np.concatenate([target[:3, 3] - oMf.translation, 2.0 * eo])
    F = Lam @ (kp * e - kd * (J @ qd) - Jdot @ qd)
    tau0 = kn * (q0 - q) - dn * qd
    return J.T @ F + h + (np.eye(len(q)) - J.T @ Jbar.T) @ tau0


def control_cases(ctx):
    """Section ``control``: one step of each task-space and interaction controller on the Panda, called
    from Python, with the OSC step side by side with its numpy + Pinocchio peer (`osc_peer_step`); native
    figures from ``cargo bench -p armkit --bench control_task`` (``panda/operational_space``, ...)."""
    import pinocchio as pin

    from armkit import control

    arm = next(a for a in ctx["arms"] if a.name == "panda")
    r, m, d, fid = arm.robot, arm.pin_model, arm.pin_data, arm.pin_frame_id
    q0 = CONTROL_Q0
    q = q0 + 0.1 * arm.qdd[0]
    qd = arm.qd[0]
    target = np.asarray(r.fk(q0 + 0.2 * arm.qd[1]))
    wrench = np.array([1.0, -2.0, 5.0, 0.1, 0.0, -0.1])
    common = dict(reference=target, posture=q0, posture_gain=10.0, posture_damping=3.0)
    laws = [
        ("operational_space", control.OperationalSpace(r, kp=64.0, kd=16.0, **common), False),
        ("task_space_pd", control.TaskSpacePD(r, kp=500.0, kd=50.0, **common), False),
        ("ik_computed_torque", control.IKComputedTorque(r, kp=64.0, kd=16.0, **common), False),
        ("impedance", control.Impedance(r, **control.impedance_gains(500.0, 0.7, 2.0), **common), True),
        ("admittance", control.Admittance(r, **control.impedance_gains(1000.0, 1.0, 2.0), **common), True),
        ("direct_force", control.DirectForce(r, force=10.0, direction=[0, 0, -1], **common), True),
    ]
    cases = []
    for name, c, needs_ft in laws:
        env = dict(c=c, q=q, qd=qd, w=wrench, pin=pin, m=m, d=d, fid=fid, target=target, q0=q0,
                   peer=osc_peer_step)
        # the controller's call as a robot loop makes it (`Controller.__call__`; `task_compute` before it existed)
        call = "c" if callable(c) else "c.task_compute"
        stmt = f"{call}(0.0, q, qd, w)" if needs_ft else f"{call}(0.0, q, qd)"
        peer = "peer(pin, m, d, fid, q, qd, target, 64.0, 16.0, q0, 10.0, 3.0)" if name == "operational_space" else None
        notes = ["control: the Pinocchio column of operational_space is the numpy + Pinocchio peer step "
                 "(armkit.bench.osc_peer_step); one step includes Lambda, the posture projection and the "
                 "quaternion error"]
        cases.append(Case(arm.name, f"ctrl {name}", stmt, peer, env, native=((name,), None), notes=notes))
    if hasattr(armkit, "Simulation"):
        cases.append(contact_task_table(r, q0, 1 if ctx["quick"] else ctx["repeat"], 1.0 if ctx["quick"] else 10.0))
    return cases


def contact_task_table(r, q0, repeat, duration):
    """The contact task of the issue, simulated with ``Impedance`` at 1 kHz: approach a table 1 cm below
    the tool, impact, hold 10 N (stiffness chosen with `predicted_contact_force`: ``k k_e / (k + k_e) *
    0.02 m = 10 N``), ``duration`` s of simulated time; wall time of ``sim.run`` (median of ``repeat``)."""
    from armkit import control
    from armkit.sim import ForceTorqueSensor, Plane

    p0 = np.asarray(r.fk(q0))
    z0, k_e, pen = p0[2, 3] - 0.01, 1e4, 0.02
    k = 10.0 * k_e / (k_e * pen - 10.0)
    ref = p0.copy()
    ref[2, 3] = z0 - pen
    rows = []
    for integrator in ["semi_implicit_euler", "rk4"]:
        sim = armkit.Simulation(r, dt=1e-3, integrator=integrator, sensor=ForceTorqueSensor(frame=r.end_effector),
                                contacts=[Plane(point=[0, 0, z0], normal=[0, 0, 1], stiffness=k_e, damping=0.5)])
        ctrl = control.Impedance(r, reference=ref, posture=q0,
                                 **control.impedance_gains(np.r_[[k] * 3, [50.0] * 3], 0.8, np.r_[[2.0] * 3, [0.05] * 3]))
        times = []
        for _ in range(repeat):
            t0 = timeit.default_timer()
            log = sim.run(duration, ctrl, q0=q0)
            times.append(timeit.default_timer() - t0)
        rows.append(dict(robot="panda", integrator=integrator, steps=len(log.t), wall_ms=1e3 * statistics.median(times),
                         final_force=float(log.contact_wrench[-1, 2]),
                         final_force_s=f"{float(log.contact_wrench[-1, 2]):.3f}"))
    return Table(f"contact task with Impedance: {duration:g} s at 1 kHz (approach, impact, 10 N hold)",
                 "wall time of sim.run; final_force is the simulated contact force (N), the design is 10 N",
                 [("robot", "robot", 6, "s"), ("integrator", "integrator", 20, "s"), ("steps", "steps", 7, "d"),
                  ("wall_ms", "wall time", 11, "ms"), ("final_force_s", "force N", 9, "s")], rows)


def deriv_cases(ctx):
    """Section ``deriv`` (issue 18): the analytical derivatives, ``inverse_dynamics_derivatives`` vs
    ``pin.computeRNEADerivatives`` and ``forward_dynamics_derivatives`` vs ``pin.computeABADerivatives``
    (both return all their matrices), per call and a batch against a Python loop."""
    import pinocchio as pin

    cases = []
    for arm in ctx["arms"]:
        m, d, r = arm.pin_model, arm.pin_data, arm.robot
        Q, QD, QDD = arm.q, arm.qd, arm.qdd
        TAU = r.inverse_dynamics(Q, QD, QDD)
        env = dict(r=r, m=m, d=d, q=Q[0], qd=QD[0], qdd=QDD[0], tau=TAU[0], rnea_d=pin.computeRNEADerivatives,
                   aba_d=pin.computeABADerivatives)

        def loop(f, *arrays, m=m, d=d):
            def run_loop(_):
                for xs in zip(*arrays):
                    f(m, d, *xs)

            return run_loop

        cases.append(Case(arm.name, "RNEA derivatives", "r.inverse_dynamics_derivatives(q, qd, qdd)",
                          "rnea_d(m, d, q, qd, qdd)", env,
                          armkit_batch=lambda _, r=r, Q=Q, QD=QD, QDD=QDD: r.inverse_dynamics_derivatives(Q, QD, QDD),
                          pin_batch=loop(pin.computeRNEADerivatives, Q, QD, QDD),
                          native=(("computeRNEADerivatives", "rnea_derivatives"), "computeRNEADerivatives")))
        cases.append(Case(arm.name, "ABA derivatives", "r.forward_dynamics_derivatives(q, qd, tau)",
                          "aba_d(m, d, q, qd, tau)", env,
                          armkit_batch=lambda _, r=r, Q=Q, QD=QD, TAU=TAU: r.forward_dynamics_derivatives(Q, QD, TAU),
                          pin_batch=loop(pin.computeABADerivatives, Q, QD, TAU),
                          native=(("computeABADerivatives", "aba_derivatives"), "computeABADerivatives"),
                          notes=["derivatives: both libraries return every matrix (armkit two for RNEA, three for "
                                 "ABA, fresh arrays; Pinocchio its data's matrices)"]))
    return cases


SECTIONS = {"kin": kin_cases, "dyn": dyn_cases, "ik": ik_cases}
SECTIONS["control"] = control_cases
SECTIONS["sim"] = sim_cases
SECTIONS["deriv"] = deriv_cases


def per_call_us(stmt, env, repeat, target_s=0.05, number=None):
    """The median per-call time (us) of `stmt` over `repeat` timed blocks of ~target_s each (of `number`
    calls each when given)."""
    timer = timeit.Timer(stmt, globals=env)
    if number is None:
        number, _ = timer.autorange()
        number = max(1, int(number * target_s / 0.2))
    times = timer.repeat(repeat=repeat, number=number)
    return 1e6 * statistics.median(times) / number


def batch_ms(fn, x, repeat):
    times = []
    for _ in range(repeat):
        t0 = timeit.default_timer()
        fn(x)
        times.append(timeit.default_timer() - t0)
    return 1e3 * statistics.median(times)


def load_native():
    """({robot: {algo: us}} for armkit, the same for Pinocchio C++), from whatever JSON is present."""

    def read(pattern):
        """Merges every JSON file matching `pattern` (one robot per file is fine)."""
        out = {}
        for path in sorted(glob.glob(pattern)):
            try:
                with open(path) as f:
                    js = json.load(f)
            except (OSError, ValueError):
                continue
            robots = js.get("robots", {})
            # run.sh names its robot after the model file: a file NAME-ROBOT.json with one robot is ROBOT's
            stem = os.path.splitext(os.path.basename(path))[0]
            tag = stem.rsplit("-", 1)[1] if "-" in stem else None
            for rob, body in robots.items():
                algos = {a: v["median_us"] for a, v in body.get("algos", {}).items() if "median_us" in v}
                key = tag if tag and len(robots) == 1 else rob
                out.setdefault(key, {}).update(algos)
        return out

    ak = read(os.environ.get("ARMKIT_NATIVE_JSON", "bench-results/armkit-native*.json"))
    if not ak:
        # criterion's own output: target/criterion/DIR/new/{benchmark,estimates}.json, full_id ROBOT/ALGO
        for bench_json in glob.glob(os.path.join("target", "criterion", "**", "new", "benchmark.json"),
                                    recursive=True):
            try:
                with open(bench_json) as f:
                    full_id = json.load(f)["full_id"]
                with open(os.path.join(os.path.dirname(bench_json), "estimates.json")) as f:
                    ns = json.load(f)["median"]["point_estimate"]
            except (OSError, ValueError, KeyError):
                continue
            robot, _, algo = full_id.partition("/")
            if algo:
                ak.setdefault(robot, {})[algo] = ns * 1e-3
    pn = read(os.environ.get("PINOCCHIO_NATIVE_JSON", "bench-results/pinocchio-native*.json"))
    return ak, pn


def fmt(x, unit):
    return "-" if x is None else f"{x:8.3f} {unit}"


def ratio(a, b):
    return "-" if a is None or b is None or a == 0 else f"{b / a:5.2f}x"


def cell(row, key, width, kind):
    if kind == "ratio":
        return f"{ratio(row.get(key[0]), row.get(key[1])):>{width}}"
    x = row.get(key)
    if x is None:
        return f"{'-':>{width}}"
    if kind == "s":
        return f"{x:{width}}"
    if kind == "d":
        return f"{int(round(x)):>{width}d}"
    if kind == "pct":
        return f"{x:{width - 2}.1f} %"
    if kind == "x":
        return f"{x:{width - 1}.2f}x"
    return f"{fmt(x, kind):>{width}}"


def write_table(w, t):
    w(f"\n  -- {t.title} --\n  ({t.note})\n")
    w("  " + " ".join(f"{h:{wd}}" if k == "s" else f"{h:>{wd}}" for _, h, wd, k in t.columns) + "\n")
    for row in t.rows:
        w("  " + " ".join(cell(row, key, wd, k) for key, h, wd, k in t.columns) + "\n")


def run(sections, repeat=7, out=None, quick=False, meta=None):
    """Runs `sections`, prints the tables to `out` and returns every figure as a list of dicts. `quick`:
    tiny sizes (a smoke test: the figures are not measurements). `meta`, a dict, receives the run's
    circumstances (versions, cores, load average, sizes)."""
    import pinocchio as pin

    n = QUICK_BATCH if quick else BATCH
    ctx = {"arms": load_arms(n=n), "repeat": repeat, "quick": quick, "ik_targets": 4 if quick else IK_TARGETS,
           "ik_batch": QUICK_BATCH if quick else BATCH}
    number = 20 if quick else None
    native_ak, native_pin = load_native()
    results = []
    w = (out or sys.stdout).write
    load = os.getloadavg() if hasattr(os, "getloadavg") else None
    w(f"armkit {armkit.__version__} vs Pinocchio {pin.__version__}, one process, {os.cpu_count()} cores, "
      f"batch columns: armkit on 1 thread against Pinocchio's 1-thread loop (ratio), then armkit on 2 threads "
      f"(scaling = 1-thread time / 2-thread time), load average "
      f"{' '.join(f'{x:.2f}' for x in load) if load else '?'}{' (QUICK: not measurements)' if quick else ''}\n"
      f"medians of {repeat} repeats; ratio = Pinocchio time / armkit time (> 1: armkit faster)\n")
    for name in sections:
        items = SECTIONS[name](ctx)
        cases = [c for c in items if isinstance(c, Case)]
        tables = [t for t in items if isinstance(t, Table)]
        w(f"\n== {name} ==\n")
        if not items:
            w("  (no cases yet)\n")
            continue
        if cases:
            w(f"  {'robot':6} {'operation':24} {'armkit/call':>12} {'pin/call':>12} {'ratio':>7} "
              f"{'armkit 1 thr':>13} {'pin loop':>14} {'ratio':>7} {'armkit 2 thr':>13} {'scaling':>7} "
              f"{'native ak':>11} {'native pin':>11}\n")
        notes = []
        for c in cases:
            arm = next(a for a in ctx["arms"] if a.name == c.arm)
            ak = per_call_us(c.armkit_stmt, c.env, repeat, number=number)
            pn = per_call_us(c.pin_stmt, c.env, repeat, number=number) if c.pin_stmt else None
            # equal work and equal threads: armkit's batch on 1 thread against Pinocchio's (1-thread) loop;
            # the 2-thread figure is armkit's scaling, not a comparison
            akb = ak2 = None
            if c.armkit_batch:
                with armkit_threads(1):
                    akb = batch_ms(c.armkit_batch, arm.q, repeat)
                with armkit_threads(2):
                    c.armkit_batch(arm.q)  # warm-up: the pool's threads start
                    ak2 = batch_ms(c.armkit_batch, arm.q, repeat)
            pnb = batch_ms(c.pin_batch, arm.q, max(3, repeat // 2) if not quick else 1) if c.pin_batch else None
            keys = (c.native[0],) if isinstance(c.native[0], str) else (c.native[0] or ())
            # benches/native.rs writes Pinocchio's algorithm names (the same protocol as bench_pin.cpp)
            keys = tuple(keys) + ((c.native[1],) if c.native[1] else ())
            nak = next((native_ak[c.arm][k] for k in keys if k in native_ak.get(c.arm, {})), None)
            npn = native_pin.get(c.arm, {}).get(c.native[1]) if c.native[1] else None
            w(f"  {c.arm:6} {c.what:24} {fmt(ak, 'us'):>12} {fmt(pn, 'us'):>12} {ratio(ak, pn):>7} "
              f"{fmt(akb, 'ms'):>13} {fmt(pnb, 'ms'):>14} {ratio(akb, pnb):>7} {fmt(ak2, 'ms'):>13} "
              f"{ratio(ak2, akb):>7} {fmt(nak, 'us'):>11} {fmt(npn, 'us'):>11}\n")
            notes += [x for x in c.notes if x not in notes]
            results.append(dict(section=name, table="per call and batch", robot=c.arm, what=c.what, armkit_us=ak,
                                pin_us=pn, batch=n, armkit_batch_ms=akb, pin_batch_ms=pnb, armkit_batch_2t_ms=ak2,
                                native_armkit_us=nak, native_pin_us=npn, notes=c.notes))
        for x in notes:
            w(f"  note: {x}\n")
        for t in tables:
            write_table(w, t)
            results += [dict(section=name, table=t.title, **row) for row in t.rows]
    if not native_ak:
        w("\nnative armkit figures: none found (write bench-results/armkit-native.json or run the core's "
          "criterion benches from the repository root)\n")
    if not native_pin:
        w("native Pinocchio figures: none found (OUT=bench-results/pinocchio-native-ROBOT.json bash "
          "shared/bench/pinocchio-native/run.sh URDF FRAME [LOCKED JOINTS])\n")
    end_load = os.getloadavg() if hasattr(os, "getloadavg") else None
    if end_load:
        w(f"load average at the end: {' '.join(f'{x:.2f}' for x in end_load)}\n")
    if meta is not None:
        meta.update(armkit=armkit.__version__, pinocchio=pin.__version__, cores=os.cpu_count(), repeat=repeat,
                    batch=n, quick=quick, load_average_start=load, load_average_end=end_load)
    return results


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m armkit.bench", description=__doc__.split("\n\n")[0])
    p.add_argument("section", nargs="?", default="all", choices=[*SECTIONS, "all"])
    p.add_argument("--repeat", type=int, default=7, help="timed repeats per figure (median reported)")
    p.add_argument("--json", default=None, metavar="PATH", help="also write every figure to this JSON file")
    p.add_argument("--quick", action="store_true", help="tiny sizes, one repeat: a smoke test, not a measurement")
    args = p.parse_args(argv)
    sections = list(SECTIONS) if args.section == "all" else [args.section]
    meta = {}
    results = run(sections, repeat=1 if args.quick else args.repeat, quick=args.quick, meta=meta)
    if args.json:
        with open(args.json, "w") as f:
            json.dump({**meta, "results": results}, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
