"""Section ``sim``: ``armkit.Simulation`` against MuJoCo on the same URDF."""

import numpy as np

import armkit
from armkit.bench.common import *  # noqa: F401,F403
from armkit.bench.common import Case, Table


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
    no damping, dt = 1 ms, in microseconds per step (`ctx`: the run's context). Each row says what it records:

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
    goals = _goal_rows(robot, xml, steps, nb, repeat)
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
                   ("goal", "goal", 6, "s"), ("note", "note", 1, "s")], rows),
            Table("sim goals (issue 14 item 6)", f"medians of {repeat}, each pair timed alternately; the machine's "
                  f"load (uptime) when measured: {_load()}",
                  [("what", "ratio", 58, "s"), ("value", "value", 8, "x"), ("goal", "goal", 8, "s"),
                   ("met", "met", 6, "s"), ("note", "note", 1, "s")], goals)]


def _load():
    """The 1-minute load average, as text."""
    try:
        return f"{os.getloadavg()[0]:.2f} on {os.cpu_count()} cores"
    except OSError:
        return "unknown"


def _goal_rows(robot, xml, steps, nb, repeat):
    """The issue's four ratios, each from one pair of runs timed alternately (`_sim_pair_ms`), all recording
    the state (t, q, qd) per step, no damping, contacts and limits off:

    - run_batch speed-up on 2 threads over 1 thread (nb x steps, semi-implicit Euler; goal >= 1.8x);
    - per-step time of 4 nb runs over nb runs on 2 threads (goal <= 1.10x: no growth with the batch);
    - an open-loop RK4 run, armkit over MuJoCo's RK4 ``rollout`` (goal <= 0.5x);
    - the nb x steps batch on 2 threads, armkit's semi-implicit Euler over MuJoCo's Euler ``rollout`` with
      2 MjData (2 threads; goal <= 0.5x)."""
    import mujoco
    from mujoco import rollout

    nq = robot.nq
    rng = np.random.default_rng(1)
    q0 = rng.uniform(-0.5, 0.5, nq)
    Q0 = rng.uniform(-0.5, 0.5, (nb, nq))
    Q0_big = rng.uniform(-0.5, 0.5, (4 * nb, nq))
    duration = steps * 1e-3
    kw = dict(damping=0.0, friction=0.0, limits=False, saturate=False)
    euler = armkit.Simulation(robot, **kw)
    rk4 = armkit.Simulation(robot, integrator="rk4", **kw)
    out = []

    def batch(sim, q, threads):
        def f(_):
            with armkit_threads(threads):
                sim.run_batch(duration, q0=q, record="state")
        return f

    one, two = _sim_pair_ms(batch(euler, Q0, 1), batch(euler, Q0, 2), repeat)
    out.append(dict(what=f"run_batch {nb} x {steps}: 1 thread / 2 threads (speed-up)", value=one / two,
                    goal=">= 1.80", met="yes" if one / two >= 1.8 else "no"))
    small, big = _sim_pair_ms(batch(euler, Q0, 2), batch(euler, Q0_big, 2), repeat)
    per = (big / (4 * nb)) / (small / nb)
    out.append(dict(what=f"run_batch per step, {4 * nb} runs / {nb} runs, 2 threads", value=per, goal="<= 1.10",
                    met="yes" if per <= 1.1 else "no"))

    def mj_states(m, qs):
        d = mujoco.MjData(m)
        spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
        st = np.zeros((len(qs), mujoco.mj_stateSize(m, spec)))
        for i, q in enumerate(qs):
            d.qpos[:] = q
            d.qvel[:] = 0.0
            mujoco.mj_getState(m, d, st[i], spec)
        return st

    m4 = _sim_mujoco(xml, mujoco.mjtIntegrator.mjINT_RK4)
    d4, s4 = mujoco.MjData(m4), mj_states(m4, [q0])
    ak, mj = _sim_pair_ms(lambda _: rk4.run(duration, q0=q0, qd0=np.zeros(nq), record="state"),
                          lambda _: rollout.rollout(m4, d4, s4, nstep=steps), repeat)
    out.append(dict(what=f"RK4 open loop {steps} steps, 1 thread: armkit / MuJoCo", value=ak / mj, goal="<= 0.50",
                    met="yes" if ak / mj <= 0.5 else "no", note="rollout records the state too"))
    me = _sim_mujoco(xml, mujoco.mjtIntegrator.mjINT_EULER)
    datas, se = [mujoco.MjData(me) for _ in range(2)], mj_states(me, Q0)
    ak, mj = _sim_pair_ms(batch(euler, Q0, 2), lambda _: rollout.rollout(me, datas, se, nstep=steps), repeat)
    out.append(dict(what=f"batch {nb} x {steps}, 2 threads: armkit / MuJoCo rollout", value=ak / mj, goal="<= 0.50",
                    met="yes" if ak / mj <= 0.5 else "no", note="semi-implicit Euler vs MuJoCo's Euler, 2 MjData"))
    return out
