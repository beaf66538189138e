"""Controllers: joint space (`armkit.control.joint`), task space (`armkit.control.task`) and interaction
(`armkit.control.interaction`), and the gain-design helpers.

Every controller takes, as its first argument, the robot model it *believes* (it may differ from the
simulated one), gains as scalars, per-joint vectors or matrices, and a reference (a constant or a
trajectory). It runs inside `armkit.Simulation.run` with no Python in the loop, and on its own as
``tau = ctrl(t, q, qd)``.
"""

from armkit._core import Controller
from armkit.control.joint import *  # noqa: F401,F403
from armkit.control.joint import __all__ as _joint_all
from armkit.control.task import *  # noqa: F401,F403
from armkit.control.task import __all__ as _task_all
from armkit.control.interaction import *  # noqa: F401,F403
from armkit.control.interaction import __all__ as _interaction_all
from armkit.control.optimal import *  # noqa: F401,F403
from armkit.control.optimal import __all__ as _optimal_all

__all__ = ["Controller", *_joint_all, *_task_all, *_interaction_all, *_optimal_all]


def _rebuild(cls, kind, robot, params, state):
    """The inverse of `Controller.__reduce__`: the controller of class `cls` built from `kind`, `robot` and
    `params`, with its internal state set to `state` (used by `pickle` and `copy.deepcopy`)."""
    obj = Controller.__new__(cls, kind, robot, params)
    obj.set_state(state)
    return obj
