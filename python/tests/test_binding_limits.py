"""Issue 20's binding findings, each pinned: batch outputs that do not fit are a MemoryError (never a
PanicException or an abort), the URDF size limit applies while reading, finite inputs that overflow give
NonFiniteError instead of silent NaN, a tampered pickle is refused like the setter, add_frame is O(1),
complex input is a TypeError, and a frame is read one way everywhere (name: UnknownNameError, index:
IndexError)."""

import os
import pickle
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

import armkit

MEMORY_SCRIPT = textwrap.dedent(
    """
    import resource, sys
    import numpy as np
    import armkit
    resource.setrlimit(resource.RLIMIT_AS, (3 << 30, 3 << 30))
    P = armkit.models.load("panda")
    Q = np.zeros((10**7, 7))
    calls = {
        "random_configurations": lambda: P.random_configurations(10**9),
        "jacobian": lambda: P.jacobian(Q),
        "fk_all": lambda: P.fk_all(Q),
        "mass_matrix": lambda: P.mass_matrix(Q),
    }
    for name, call in calls.items():
        try:
            call()
        except MemoryError as e:
            print(name, "MemoryError")
        except BaseException as e:
            print(name, type(e).__name__, e)
    """
)


def test_outputs_that_do_not_fit_raise_memory_error():
    r = subprocess.run([sys.executable, "-c", MEMORY_SCRIPT], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr[-2000:]
    lines = r.stdout.split("\n")
    for name in ("random_configurations", "jacobian", "fk_all", "mass_matrix"):
        assert f"{name} MemoryError" in lines, r.stdout


def test_oversized_shape_is_memory_error():
    with pytest.raises(MemoryError):
        armkit.models.load("planar2r").random_configurations(2**62)


def test_urdf_limit_applies_while_reading():
    if not os.path.exists("/dev/zero"):
        pytest.skip("no /dev/zero on this system")
    t0 = time.perf_counter()
    with pytest.raises(armkit.UrdfError, match="16 MiB"):
        armkit.Robot.from_urdf("/dev/zero")
    assert time.perf_counter() - t0 < 20.0  # a bounded read (16 MiB), not 2 GB


def test_overflowing_dynamics_raise_non_finite():
    P = armkit.models.load("panda")
    q, big = P.neutral(), np.full(7, 1e300)
    for call in (lambda: P.inverse_dynamics(q, big, np.zeros(7)),
                 lambda: P.forward_dynamics(q, big, np.zeros(7)),
                 lambda: P.nonlinear_effects(q, big),
                 lambda: P.kinetic_energy(q, big)):
        with pytest.raises(armkit.NonFiniteError, match="not finite"):
            call()
    qd = np.zeros((3, 7))
    qd[1] = 1e300
    with pytest.raises(armkit.NonFiniteError, match="batch item 1"):
        P.nonlinear_effects(np.tile(q, (3, 1)), qd)
    # the batched inverse dynamics (its own lane kernel) checks its output too
    with pytest.raises(armkit.NonFiniteError):
        P.inverse_dynamics(np.tile(q, (3, 1)), qd, np.zeros((3, 7)))
    # finite results stay results
    assert np.isfinite(P.fk(np.full(7, 1e300))).all()


def test_tampered_pickle_with_nan_gravity_is_refused():
    func, (state,) = armkit.models.load("panda").__reduce__()
    state["gravity"] = [0.0, float("nan"), -9.81]
    with pytest.raises(armkit.NonFiniteError, match="gravity"):
        func(state)
    state["gravity"] = [0.0, 0.0, -9.81]
    state["armature"] = [-1.0] * 7
    with pytest.raises(armkit.ArmkitError, match="armature"):
        func(state)
    with pytest.raises(armkit.NonFiniteError):
        armkit.models.load("panda").gravity = [0.0, np.nan, 0.0]


def test_add_frame_is_constant_time():
    robot = armkit.models.load("panda")
    eye = np.eye(4)
    t0 = time.perf_counter()
    for i in range(20_000):
        robot.add_frame(f"tool{i}", "panda_link7", eye)
    elapsed = time.perf_counter() - t0
    # O(n) per call took > 30 s; O(1) takes about 0.1 s on a quiet machine (bound for a loaded one)
    assert elapsed < 5.0, elapsed
    assert robot.frame_index("tool19999") == len(robot.frame_names) - 1
    assert np.array_equal(robot.fk(robot.neutral(), "tool123"), robot.fk(robot.neutral(), "panda_link7"))
    with pytest.raises(armkit.ModelError, match="exists"):
        robot.add_frame("tool5", "panda_link7", eye)
    # a robot whose model is shared (a copy) still gets its own frame, copy-on-write
    other = __import__("copy").copy(robot)
    robot.add_frame("only_here", "panda_link7", eye)
    assert "only_here" in robot.frame_names and "only_here" not in other.frame_names
    back = pickle.loads(pickle.dumps(robot))
    assert back.frame_names == robot.frame_names


def test_complex_input_is_a_type_error():
    P = armkit.models.load("panda")
    q = P.neutral() + 0.5j
    for call in (lambda: P.fk(q), lambda: P.jacobian(q), lambda: P.mass_matrix(q),
                 lambda: P.add_frame("c", "panda_link7", np.eye(4) + 0j),
                 lambda: setattr(P, "gravity", [0, 0, -9.81 + 1j]),
                 lambda: P.fk([0, 0, 0, 0, 0, 0, 1j])):
        with pytest.raises(TypeError, match="complex"):
            call()


def test_frames_read_one_way_everywhere():
    P = armkit.models.load("panda")
    q = P.neutral()
    target = P.fk(q)
    calls = {
        "fk": lambda f: P.fk(q, f),
        "jacobian": lambda f: P.jacobian(q, f),
        "task_space_inertia": lambda f: P.task_space_inertia(q, f),
        "f_ext": lambda f: P.inverse_dynamics(q, q * 0, q * 0, f_ext={f: np.zeros(6)}),
        "ik": lambda f: P.ik(target, f, max_time=0.01),
        "diff_ik": lambda f: P.diff_ik(q, np.zeros(6), f),
    }
    n = len(P.frame_names)
    for name, call in calls.items():
        with pytest.raises(armkit.UnknownNameError, match="unknown frame 'nope'"):
            call("nope")
        with pytest.raises(IndexError, match=f"frame index {n} out of range for {n} frames"):
            call(n)
        with pytest.raises(TypeError):
            call(1.5)
        call(-1)  # negative indices count from the end


def test_reference_argument():
    P = armkit.models.load("panda")
    q = P.random_configurations(1, seed=0)[0]
    built = "".join(["wor", "ld"])  # equal text, not the interned object
    assert np.array_equal(P.jacobian(q, reference=built), P.jacobian(q, reference="world"))
    assert np.array_equal(P.jacobian(q, None, "local"), P.jacobian(q, reference="local"))
    with pytest.raises(armkit.ArmkitError, match="expected 'world', 'local' or 'spatial'"):
        P.jacobian(q, reference="wrld")
    with pytest.raises(TypeError):
        P.jacobian(q, reference=3)


def test_every_float64_layout_reads_the_same_values():
    """The per-call reader takes an exact, aligned, native-order, C-contiguous float64 ndarray in place and
    everything else through numpy.asarray: a byte-swapped, a strided, an unaligned, a read-only, a
    subclassed, an integer and a list input give the same result, and a non-finite value is refused
    whichever path reads it (issue 15 item 3: the fast path must not change what is accepted)."""
    robot = armkit.models.load("panda")
    q = robot.random_configurations(1, seed=3)[0]
    want = robot.jacobian(q)
    raw = np.zeros(8 * 7 + 1, dtype=np.uint8)
    unaligned = raw[1:].view(np.float64)
    unaligned[:] = q
    assert not unaligned.flags.aligned
    readonly = q.copy()
    readonly.flags.writeable = False

    class Sub(np.ndarray):
        pass

    layouts = {
        "byte-swapped": q.astype(q.dtype.newbyteorder(">" if np.little_endian else "<")),
        "strided": np.repeat(q, 2)[::2],
        "unaligned": unaligned,
        "read-only": readonly,
        "subclass": q.copy().view(Sub),
        "list": list(q),
        "float32": q.astype(np.float32),
    }
    for name, x in layouts.items():
        got = robot.jacobian(x)
        tol = 1e-6 if name == "float32" else 0.0
        np.testing.assert_allclose(got, robot.jacobian(np.asarray(x, dtype=np.float64)), rtol=0, atol=tol,
                                   err_msg=name)
        if name != "float32":
            np.testing.assert_array_equal(got, want, err_msg=name)
    np.testing.assert_array_equal(robot.jacobian(np.zeros(7, dtype=np.int64)), robot.jacobian(np.zeros(7)))
    for bad in (np.inf, -np.inf, np.nan):
        for k in (0, 3, 6):  # the first, a middle and the last entry (the 4-wide sums and their tail)
            x = q.copy()
            x[k] = bad
            for name, arr in (("plain", x), ("byte-swapped", x.astype(x.dtype.newbyteorder(">"))),
                              ("strided", np.repeat(x, 2)[::2])):
                with pytest.raises(armkit.NonFiniteError, match=rf"q contains a non-finite value .* at index \({k},\)"):
                    robot.fk(arr)
    out = robot.inverse_dynamics(q, np.zeros(7), np.zeros(7))
    big = np.full(7, 1e300)
    with pytest.raises(armkit.NonFiniteError, match="not finite"):
        robot.inverse_dynamics(q, big, np.zeros(7))
    assert np.isfinite(out).all()
