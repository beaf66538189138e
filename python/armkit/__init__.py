"""armkit: robot manipulators from Python, on a Rust core.

    >>> import armkit
    >>> robot = armkit.models.load("planar2r")
    >>> robot.fk(robot.neutral()).shape
    (4, 4)

Every `Robot` method takes a configuration `q` of shape `(nq,)` or a batch `(n, nq)` and returns
float64 arrays with the same leading axis. Errors are `ArmkitError` (a ValueError) subclasses.
"""

from armkit._core import (
    ArmkitError,
    ModelError,
    NonFiniteError,
    Robot,
    ShapeError,
    SimulationError,
    UnknownNameError,
    UrdfError,
    __version__,
    get_num_threads,
    set_num_threads,
)
from armkit import control, identification, models, optimize, sim, spatial, trajectory
from armkit.sim import Simulation

__all__ = [
    "Robot",
    "Simulation",
    "ArmkitError",
    "UrdfError",
    "ModelError",
    "ShapeError",
    "NonFiniteError",
    "SimulationError",
    "UnknownNameError",
    "models",
    "spatial",
    "sim",
    "control",
    "identification",
    "optimize",
    "trajectory",
    "set_num_threads",
    "get_num_threads",
    "__version__",
]
