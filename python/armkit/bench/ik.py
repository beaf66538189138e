"""Section ``ik``: ``robot.ik`` against Pinocchio's CLIK and the Robotics Toolbox's ``ik_LM``."""

import numpy as np

import armkit
from armkit.bench.common import *  # noqa: F401,F403
from armkit.bench.common import Case, Table


def clik(pin, model, data, fid, target, q0, eps=1e-5, it_max=1000, dt=1e-1, damp=1e-12):
    """Pinocchio's textbook CLIK on a frame, as in its "inverse kinematics" example: err = log6(oMf^-1 oMdes)
    in LOCAL, v = -J^T (J J^T + damp I)^-1 err with J = -Jlog6(dMf^-1) J_frame, q <- integrate(q, v dt). No
    joint limits, no restarts. Returns (q, converged).

    pin: the pinocchio module; model, data: its model and data; fid: the frame id; target: the goal
    ``pin.SE3``; q0: the seed (nq,); eps: the tolerance on |err|; it_max: the iteration cap; dt: the step
    (s); damp: the damping of the least-squares solve."""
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
    answer to respect the joint limits. Then ``ik_batch`` throughput on 1 thread and all cores.

    ctx: the run's context (arms, repeat count, quick flag) from `armkit.bench.common.run`."""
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
