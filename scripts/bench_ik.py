"""armkit's IK against Pinocchio's textbook CLIK loop (written in Python, as in Pinocchio's
"inverse kinematics" example: damped pseudo-inverse steps on the LOCAL log6 error) and, when installed,
the Robotics Toolbox's C++ ``ik_LM``. Same example-robot-data URDFs, same targets (FK of random
configurations within limits), same mid-limit seed, 1e-5 tolerance:

    python scripts/bench_ik.py [N]

Prints per-solve mean and median (ms or us), success rate and limit violations of each solver. The CLIK
loop has no joint limits and no restarts (as in the textbook): its limit violations are reported, not
fixed. ``ik_batch`` times the whole batch in parallel (all cores).
"""

import os
import statistics
import sys
import sysconfig
import time

import numpy as np

import armkit


def erd(rel):
    for base in [sysconfig.get_paths()["purelib"], *sys.path]:
        d = os.path.join(base, "cmeel.prefix", "share", "example-robot-data", "robots", rel)
        if os.path.exists(d):
            return d
    raise SystemExit("example-robot-data is not installed")


def clik(pin, model, data, fid, target, q0, eps=1e-5, it_max=1000, dt=1e-1, damp=1e-12):
    """Pinocchio's textbook CLIK on a frame: err = log6(oMf^-1 oMdes) in LOCAL, v = -J^T (J J^T + damp I)^-1 err."""
    q = q0.copy()
    for i in range(it_max):
        pin.framesForwardKinematics(model, data, q)
        dmf = data.oMf[fid].actInv(target)
        err = pin.log(dmf).vector
        if np.linalg.norm(err) < eps:
            return q, True, i
        J = pin.computeFrameJacobian(model, data, q, fid, pin.ReferenceFrame.LOCAL)
        J = -np.dot(pin.Jlog6(dmf.inverse()), J)
        v = -J.T.dot(np.linalg.solve(J.dot(J.T) + damp * np.eye(6), err))
        q = pin.integrate(model, q, v * dt)
    return q, False, it_max


def stats(name, times, ok, viol, n):
    t = np.array(times) * 1e6
    print(f"  {name:34s} success {100 * ok / n:6.2f} %  limit violations {viol:4d}  "
          f"mean {t.mean():9.1f} us  median {np.median(t):9.1f} us")


def main():
    import pinocchio as pin

    n = int(sys.argv[1]) if len(sys.argv) > 1 else 200
    specs = [("panda", "panda_description/urdf/panda.urdf", "panda_hand_tcp",
              ["panda_finger_joint1", "panda_finger_joint2"]),
             ("ur5", "ur_description/urdf/ur5_robot.urdf", None, [])]
    try:
        import roboticstoolbox as rtb  # noqa: F401
    except Exception:
        rtb = None
    for name, rel, tip, lock in specs:
        path = erd(rel)
        robot = armkit.Robot.from_urdf(path, tip=tip)
        model = pin.buildModelFromUrdf(path)
        if lock:
            model = pin.buildReducedModel(model, [model.getJointId(j) for j in lock], pin.neutral(model))
        data = model.createData()
        fid = model.getFrameId(robot.end_effector)
        qs = robot.random_configurations(n, seed=42)
        targets = robot.fk(qs)
        lo, hi = robot.lower, robot.upper
        seed = np.where(np.isfinite(lo) & np.isfinite(hi), 0.5 * (lo + hi), 0.0)
        print(f"{name}: {n} targets, tolerance 1e-5, mid-limit seed")
        times, ok, viol = [], 0, 0
        for i in range(n):
            t0 = time.perf_counter()
            r = robot.ik(targets[i], seed=seed, position_tolerance=1e-5, rotation_tolerance=1e-5, rng_seed=i)
            times.append(time.perf_counter() - t0)
            ok += r.success
            viol += not (np.all(r.q >= lo) and np.all(r.q <= hi))
        stats("armkit robot.ik (per call)", times, ok, viol, n)
        t0 = time.perf_counter()
        out = robot.ik_batch(targets, seeds=seed, position_tolerance=1e-5, rotation_tolerance=1e-5)
        dt = time.perf_counter() - t0
        viol = int(np.sum(~np.all((out["q"] >= lo) & (out["q"] <= hi), axis=1)))
        stats("armkit robot.ik_batch (per item)", [dt / n] * n, int(out["success"].sum()), viol, n)
        times, ok, viol = [], 0, 0
        for i in range(n):
            target = pin.SE3(targets[i][:3, :3].copy(), targets[i][:3, 3].copy())
            t0 = time.perf_counter()
            q, success, _ = clik(pin, model, data, fid, target, seed)
            times.append(time.perf_counter() - t0)
            ok += success
            viol += not (np.all(q >= lo - 1e-12) and np.all(q <= hi + 1e-12))
        stats("Pinocchio CLIK loop (Python)", times, ok, viol, n)
        if rtb is not None:
            rtb_compare(rtb, name, n)
        else:
            print("  (roboticstoolbox-python not importable: ik_LM not compared)")


def rtb_compare(rtb, name, n):
    """ik_LM on the Toolbox's own model of the same arm (its Panda, its DH UR5 as an ETS), on targets
    from its own FK of random configurations within its limits, from its mid-limit seed. The residual
    tolerance E = e^T e / 2 = 5e-11 matches |e| = 1e-5."""
    bot = rtb.models.Panda() if name == "panda" else rtb.models.DH.UR5().ets()
    lo, hi = bot.qlim[0], bot.qlim[1]
    rng = np.random.default_rng(42)
    qs = rng.uniform(lo, hi, size=(n, bot.n))
    seed = 0.5 * (lo + hi)
    times, ok, viol = [], 0, 0
    for q in qs:
        T = bot.fkine(q)
        T = T.A if hasattr(T, "A") else np.asarray(T)
        t0 = time.perf_counter()
        sol = bot.ik_LM(T, q0=seed, tol=5e-11, joint_limits=True)
        times.append(time.perf_counter() - t0)
        ok += bool(sol.success)
        viol += not (np.all(sol.q >= lo - 1e-12) and np.all(sol.q <= hi + 1e-12))
    stats("Robotics Toolbox ik_LM (C++, own model)", times, ok, viol, n)


if __name__ == "__main__":
    main()
