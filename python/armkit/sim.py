"""The simulator: `Simulation` (the core's, in Rust), its environment and sensor (`Plane`,
`ContactPoint`, `ForceTorqueSensor`), disturbances (`Pulse`, `WrenchFunction`) and the `Log` of a run.

    >>> import numpy as np, armkit
    >>> robot = armkit.models.load("panda")
    >>> sim = armkit.Simulation(robot, dt=1e-3, integrator="rk4")
    >>> log = sim.run(0.01, q0=robot.neutral())
    >>> log.q.shape
    (10, 7)

Simulation(robot, dt=1e-3, integrator="semi_implicit_euler", contacts=None, contact_frames=None,
contact_radius=0.0, sensor=None, disturbances=None, control_every=1, rtol=1e-10, atol=1e-12,
damping=None, friction=None, friction_velocity=0.01, limits=True, saturate=True,
limit_time_constant=0.02, limit_damping_ratio=1.0, max_velocity=1e4)

- ``integrator``: ``"semi_implicit_euler"`` (order 1, symplectic, the default; implicit in the viscous joint
  damping as MuJoCo's Euler is, ``(H + A + dt D) qdd = tau - h - D qd``, so stiff stock-URDF damping is
  stable at any dt), ``"euler"`` (order 1, gains energy; for comparisons), ``"rk4"`` (order 4; accurate free
  motion; explicit in the damping, so the wrong choice when ``dt D / H_kk`` exceeds about 2: the run stops
  with a `SimulationError` saying so), ``"rk45"`` (Dormand-Prince 5(4) with adaptive sub-steps inside each
  ``dt`` to ``rtol``/``atol``, the control held: the accuracy reference).
- Joint effects: viscous ``damping`` and Coulomb ``friction`` (scalars or ``(nq,)``; default the URDF's
  ``<dynamics>``), the Coulomb law regularised as ``-F tanh(qd / friction_velocity)``; torque saturation
  at the effort limits; position limits as one-sided spring-dampers
  ``H_kk (w^2 d - 2 zeta w qd)``, ``w = 1 / limit_time_constant`` (scaled by the joint's diagonal
  inertia, as MuJoCo's solref, so stable at dt = 1 ms on every joint).
- ``contacts``: a list of `Plane`; ``contact_frames``: frames (names, indices) or `ContactPoint`s that
  touch them (default: the end effector, a sphere of ``contact_radius``).
- ``sensor``: a `ForceTorqueSensor`; ``disturbances``: `Pulse` and `WrenchFunction` objects.
- ``control_every``: the control period in steps (zero-order hold).

Methods: ``run(duration, controller=None, q0=None, qd0=None, record_every=1, record="full") -> Log``
(``record="state"`` keeps only ``t``, ``q``, ``qd``, ``phase`` and the counts, what ``mujoco.rollout`` records;
``run(phases=[(duration, controller), ...], q0=..., qd0=...)`` runs the phases back to back with one clock and
one state, each controller reset at the start of its phase and run at its first step, and returns one Log whose
``phase (n,)`` holds each row's phase index; a controller is
an `armkit.control.Controller`, run in Rust with the GIL released, or a callable
``tau = f(t, q, qd, sensors)`` with ``sensors = {"ft": (6,)}`` when a sensor is mounted; the controller is
reset at the start of each run); ``run_batch(duration, q0 (B, nq), qd0=None, controller=None,
record_every=1, record="full")`` (B runs on
all cores, a Log with a leading B axis and ``len()`` B; a list of B controllers may mix laws and ``None``: the
``reference``/``error`` columns are NaN-padded to the widest); ``step(tau)``; ``reset(q0=None, qd0=None)``; settable ``q``,
``qd``, ``t``; ``last_log``. A failure raises `armkit.SimulationError` naming the time, the step and the
joint, with the log up to there as ``e.log`` (and ``sim.last_log``), and a Python callback's exception as
``__cause__`` (``KeyboardInterrupt`` and ``SystemExit`` propagate as themselves; Ctrl-C stops a long built-in
run). A log larger than memory is refused with ``MemoryError`` before anything is allocated.
"""

from dataclasses import dataclass, field
from typing import Callable, Optional, Union

import numpy as np

from armkit._core import Simulation, SimulationError

__all__ = [
    "Simulation",
    "SimulationError",
    "Plane",
    "ContactPoint",
    "ForceTorqueSensor",
    "Pulse",
    "WrenchFunction",
    "Log",
]


@dataclass
class Plane:
    """A plane of the environment (a wall, a table); the environment fills ``normal . (x - point) < 0``.

    ``point`` (3,) m and ``normal`` (3,) (outward, normalised by the simulator), world frame. Normal force
    (Hunt-Crossley, never pulls) ``F_n = max(0, stiffness d^exponent (1 + damping d_dot))`` with ``d`` the
    penetration (m) and ``d_dot`` its rate (m/s): ``stiffness`` in N/m^exponent, ``damping`` in s/m.
    Tangential force: regularised Coulomb, ``|F_t| <= friction F_n``.
    """

    point: object
    normal: object
    stiffness: float
    damping: float = 0.0
    friction: float = 0.0
    exponent: float = 1.0


@dataclass
class ContactPoint:
    """A sphere on a robot frame that can touch the planes: ``offset`` (3,) m in the frame's axes,
    ``radius`` m."""

    frame: Union[str, int, None]
    offset: object = (0.0, 0.0, 0.0)
    radius: float = 0.0


@dataclass
class ForceTorqueSensor:
    """A six-axis force/torque sensor on ``frame``: the wrench ``[f; n]`` (N, N m) the environment exerts
    on the tool (contacts and disturbances, `Pulse` / `WrenchFunction`, on the bodies at or beyond the
    sensor), in the sensor frame, moment about its
    origin; plus ``bias`` (6,), Gaussian noise of std ``noise_std`` (scalar or (6,), seeded by ``seed``),
    then a first-order low-pass filter of cutoff ``cutoff_hz`` (None: no filter). ``load``: the tool it
    carries, ``(mass, com (3,), inertia (3, 3) about the centre of mass)`` in the sensor frame; the sensor
    then also reads the tool's weight and inertial wrench, ``-(L a_s + v_s x* L v_s)``, with the last
    step's acceleration (a one-step latency). The simulated robot must carry the same tool
    (``robot.with_payload(mass, com, inertia, frame=frame)``)."""

    frame: Union[str, int, None] = None
    bias: object = (0.0,) * 6
    noise_std: object = 0.0
    cutoff_hz: Optional[float] = None
    seed: int = 0
    load: object = None


@dataclass
class Pulse:
    """A constant wrench ``[f; n]`` (6,) (world axes, moment about the frame's origin; N, N m) on
    ``frame`` during ``start <= t < end`` (s)."""

    frame: Union[str, int, None]
    wrench: object
    start: float
    end: float


@dataclass
class WrenchFunction:
    """A wrench ``fn(t) -> (6,)`` (world axes, moment about the frame's origin) on ``frame``."""

    frame: Union[str, int, None]
    fn: Callable[[float], object]


class Log:
    """The record of a run: numpy arrays, one row per recorded step (the state at the start of the
    step and what acted during it).

    ``t (n,)``, ``q, qd, qdd, tau_cmd, tau (n, nq)`` (``tau`` applied, after saturation),
    ``ee_pose (n, 4, 4)``, ``ee_twist (n, 6)`` (world reference: origin velocity and angular velocity,
    world axes), ``contact_wrench (n, 6)`` (the environment's wrench on the robot, world axes, moment
    about the end-effector origin), ``ft (n, 6)`` (the sensor's reading, zeros without sensor),
    ``energy (n,)`` (kinetic + potential, J), ``reference (n, k)`` and ``error (n, m)`` (the
    controller's; ``(n, 0)`` without controller), and per-joint counts over the run
    ``saturation_count``, ``limit_count``, ``velocity_count`` (nq,), and ``phase (n,)`` (int64, the
    phase index of each row; 0 for a one-phase run). With phases whose controllers report references or
    errors of different widths, ``reference`` and ``error`` are as wide as the widest and the narrower
    phases' rows are NaN beyond their width. A batch log has a leading B axis and ``len()`` is the batch
    size. A ``record="state"`` log has only ``t``, ``q``, ``qd``, ``phase`` and the counts. Picklable.

    Parameters: ``arrays`` (dict of name -> numpy array, as the simulator builds it).
    """

    def __init__(self, arrays):
        self.__dict__.update(arrays)

    def __len__(self):
        # rows of a single run's log, runs of a batch log (t is (B, n))
        return int(self.t.shape[0])

    def keys(self):
        """The names of the arrays."""
        return list(self.__dict__)

    def __repr__(self):
        return f"Log(rows={len(self)}, q={self.q.shape})"
