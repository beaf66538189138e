"""The subprocess side of the fuzz harness (python/tests/fuzz_harness.py): reads cases from standard input,
runs each against armkit and writes back its outcome. A case that hangs, aborts or exhausts memory only
takes this process down; the harness sees the timeout or the exit status and starts a new worker.

Protocol: each message is an 8-byte little-endian length and a pickle. A case is ``(op, args)``; the
reply is ``(kind, detail)`` with kind one of

- ``"ok"``: the call returned and every number in its result is finite (``inf`` where the op allows it);
- ``"nonfinite"``: it returned NaN (or an infinity where none is allowed) from the finite-or-not inputs;
- ``"raised"``: it raised; detail = (class name, module, the names of its classes' MRO, message).

The memory limit is set by the harness through ``ARMKIT_FUZZ_MEMORY_BYTES`` (RLIMIT_AS).
"""

import os
import pickle
import resource
import struct
import sys

import numpy as np

limit = int(os.environ.get("ARMKIT_FUZZ_MEMORY_BYTES", "0"))
if limit:
    resource.setrlimit(resource.RLIMIT_AS, (limit, limit))

import armkit  # noqa: E402
from armkit import control, trajectory  # noqa: E402
from armkit.sim import ContactPoint, ForceTorqueSensor, Plane, Pulse, WrenchFunction  # noqa: E402

P = armkit.models.load("panda")
P2 = armkit.models.load("planar2r")


def array(spec):
    """A numpy array from ``{"data": nested lists, "dtype": str}``, or the value itself. The numbers are
    read as float64 and cast (NaN and 1e308 become whatever numpy's cast makes of them in an int or bool
    array), so that every dtype reaches armkit."""
    if isinstance(spec, dict) and "data" in spec:
        dtype = np.dtype(spec.get("dtype", "float64"))
        with np.errstate(all="ignore"):
            return np.asarray(spec["data"], dtype=float).astype(dtype)
    return spec


def finite(x, allow_inf=False):
    """True when every number in `x` (arrays, scalars, tuples, lists, dicts, result objects) is finite
    (or infinite, with `allow_inf`; NaN never passes)."""
    if isinstance(x, (bool, np.bool_, str, bytes, type(None))):
        return True
    if isinstance(x, (int, np.integer)):
        return True
    if isinstance(x, (float, np.floating)):
        return not np.isnan(x) if allow_inf else bool(np.isfinite(x))
    if isinstance(x, np.ndarray):
        if x.dtype.kind not in "fc":
            return True
        return not np.isnan(x).any() if allow_inf else bool(np.isfinite(x).all())
    if isinstance(x, dict):
        return all(finite(v, allow_inf) for v in x.values())
    if isinstance(x, (tuple, list)):
        return all(finite(v, allow_inf) for v in x)
    fields = [f for f in ("q", "qd", "tau", "t", "position_error", "rotation_error", "ft", "error") if hasattr(x, f)]
    return all(finite(getattr(x, f), allow_inf) for f in fields)


# ---- the ops: each takes the case's plain-data arguments and returns a result to check ----------------


def op_robot(method, args, kwargs):
    """`P.method(*args, **kwargs)` on the Panda (arrays from their specs)."""
    return getattr(P, method)(*[array(a) for a in args], **{k: array(v) for k, v in kwargs.items()})


def op_dh(rows, method, q_scale):
    """A DH arm from `rows` (a, alpha, d, theta), then `method` at `q_scale * ones`."""
    r = armkit.Robot.from_dh([tuple(row) for row in rows])
    return getattr(r, method)(np.full(r.nq, q_scale))


def op_frame(placement, method, q):
    """A user frame on the Panda's flange at `placement` (4, 4), then `method` of that frame at `q`."""
    r = P.__copy__()
    r.add_frame("fuzz", "panda_link8", array(placement))
    return getattr(r, method)(array(q), "fuzz")


def op_gravity(g, q):
    """Gravity set to `g` (3,), then the gravity torques and the forward dynamics at rest at `q`."""
    r = P.__copy__()
    r.gravity = array(g)
    q = array(q)
    return r.gravity_torques(q), r.forward_dynamics(q, np.zeros(r.nq), np.zeros(r.nq))


def op_trajectory(name, args, kwargs, ts):
    """`armkit.trajectory.name(*args, **kwargs)` sampled at `ts` and called at each of them."""
    traj = getattr(trajectory, name)(*[array(a) for a in args], **{k: array(v) for k, v in kwargs.items()})
    out = [traj.sample(np.asarray(ts, dtype=float))]
    for t in ts:
        out.append(traj(t))
    out.append(traj.duration)
    return out


def make_controller(law, params, reference):
    """`armkit.control.<law>(P, reference=..., **params)` on the Panda (no reference: the law's default)."""
    kw = {k: array(v) for k, v in params.items()}
    if reference is not None:
        kw["reference"] = array(reference)
    return getattr(control, law)(P, **kw)


def op_controller(law, params, reference, calls):
    """A controller built from `params`, then called at each `(t, q, qd)` of `calls`."""
    c = make_controller(law, params, reference)
    out = []
    for t, q, qd in calls:
        out.append(c(t, array(q), array(qd)))
    out.append(c.error)
    return out


def op_closed_loop(law, params, q):
    """The closed-loop poles of a joint-space law about `q`."""
    c = make_controller(law, params, None)
    return c.closed_loop_poles(array(q))


def op_set_state(law, params, state, q):
    """`set_state(state)` then one call at `q`."""
    c = make_controller(law, params, None)
    c.set_state(array(state))
    return c(0.01, array(q), np.zeros(P.nq))


def op_sim(options, run, env):
    """A Simulation of the Panda with `options`, planes, a sensor and disturbances from `env`, then
    `run(**run)` (its controller from ``run["controller"]``: None or a (law, params) pair)."""
    contacts = [Plane(**{k: array(v) for k, v in p.items()}) for p in env.get("planes", [])]
    sensor = ForceTorqueSensor(**{k: array(v) for k, v in env["sensor"].items()}) if "sensor" in env else None
    disturbances = [Pulse(**{k: array(v) for k, v in d.items()}) for d in env.get("pulses", [])]
    if "wrench_fn" in env:
        w = np.asarray(env["wrench_fn"], dtype=float)
        disturbances.append(WrenchFunction(None, lambda t: w))
    frames = [ContactPoint(**c) for c in env["contact_points"]] if "contact_points" in env else None
    sim = armkit.Simulation(
        P,
        contacts=contacts,
        contact_frames=frames,
        sensor=sensor,
        disturbances=disturbances,
        **{k: array(v) for k, v in options.items()},
    )
    run = dict(run)
    law = run.pop("controller", None)
    ctrl = make_controller(law[0], law[1], None) if law else None
    batch = run.pop("batch", False)
    args = {k: array(v) for k, v in run.items()}
    if batch:
        return sim.run_batch(controller=ctrl, **args)
    return sim.run(controller=ctrl, **args)


def op_sim_step(options, q0, taus):
    """`reset(q0)` then `step(tau)` for each of `taus`, and the state after."""
    sim = armkit.Simulation(P, **{k: array(v) for k, v in options.items()})
    sim.reset(q0=array(q0))
    for tau in taus:
        sim.step(array(tau))
    return sim.q, sim.qd, sim.t


def pickled(kind):
    """The pickle of one armkit object of `kind`."""
    if kind == "robot":
        r = P.__copy__()
        t = np.eye(4)
        t[:3, 3] = [0.0, 0.0, 0.1]
        r.add_frame("tool", "panda_link8", t)
        return pickle.dumps(r)
    if kind == "pid":
        c = control.PID(P, kp=50.0, ki=5.0, kd=5.0, reference=P.neutral())
        c(0.0, P.neutral(), np.zeros(7))
        c(0.01, P.neutral() + 0.1, np.zeros(7))
        return pickle.dumps(c)
    if kind == "quintic":
        return pickle.dumps(trajectory.quintic(P.neutral(), P.neutral() + 0.5, 1.0))
    if kind == "line":
        t0 = P.fk(P.neutral())
        t1 = t0.copy()
        t1[:3, 3] += [0.1, 0.0, 0.0]
        return pickle.dumps(trajectory.line(t0, t1, 1.0))
    raise ValueError(kind)


def use(obj):
    """Exercises an unpickled object once (its evaluation must be finite or raise cleanly)."""
    if isinstance(obj, armkit.Robot):
        return obj.fk(obj.neutral()), obj.gravity_torques(obj.neutral())
    if isinstance(obj, control.Controller):
        return obj(0.02, P.neutral(), np.zeros(P.nq))
    if isinstance(obj, (trajectory.JointTrajectory, trajectory.CartesianTrajectory)):
        return obj(0.5)
    return None


def op_pickle(kind, mutation, position, value):
    """The pickle of `kind`, truncated at `position` or with the byte there replaced by `value`, loaded and used."""
    data = bytearray(pickled(kind))
    position = position % max(1, len(data))
    if mutation == "truncate":
        data = data[:position]
    else:
        data[position] = value
    return use(pickle.loads(bytes(data)))


OPS = {name[3:]: f for name, f in globals().items() if name.startswith("op_")}
ALLOW_INF = {("robot", "condition_number"), ("robot", "force_ellipsoid"), ("dh", "condition_number")}


def run_case(op, args):
    try:
        result = OPS[op](*args)
    except BaseException as e:  # noqa: B036 - a PanicException is a BaseException: it is what we look for
        mro = [c.__name__ for c in type(e).__mro__]
        return "raised", (type(e).__name__, type(e).__module__, mro, str(e)[:300])
    allow = (op, args[0] if args and isinstance(args[0], str) else None) in ALLOW_INF or (
        op == "dh" and args[1] in ("condition_number", "force_ellipsoid")
    )
    return ("ok", None) if finite(result, allow) else ("nonfinite", repr(result)[:300])


def main():
    # the protocol keeps the real standard output; anything armkit or numpy prints goes to standard error
    stdin, stdout = sys.stdin.buffer, os.fdopen(os.dup(1), "wb")
    os.dup2(2, 1)
    while True:
        head = stdin.read(8)
        if len(head) < 8:
            return
        (n,) = struct.unpack("<Q", head)
        op, args = pickle.loads(stdin.read(n))
        reply = pickle.dumps(run_case(op, args))
        stdout.write(struct.pack("<Q", len(reply)) + reply)
        stdout.flush()


if __name__ == "__main__":
    main()
