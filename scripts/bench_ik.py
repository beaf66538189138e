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
            bot = rtb.Robot.URDF(path) if hasattr(rtb.Robot, "URDF") else None
            if bot is not None:
                times, ok, viol = [], 0, 0
                for i in range(n):
                    t0 = time.perf_counter()
                    sol = bot.ik_LM(targets[i], q0=seed, tol=1e-10, joint_limits=True, end=robot.end_effector)
                    times.append(time.perf_counter() - t0)
                    ok += bool(sol[1])
                    viol += not (np.all(sol[0] >= lo) and np.all(sol[0] <= hi))
                stats("Robotics Toolbox ik_LM (C++)", times, ok, viol, n)
        else:
            print("  (roboticstoolbox-python not importable: ik_LM not compared)")


if __name__ == "__main__":
    main()
