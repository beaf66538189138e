"""Controllers: joint space (`armkit.control.joint`), task space (`armkit.control.task`) and interaction
(`armkit.control.interaction`), and the gain-design helpers.

Every controller takes, as its first argument, the robot model it *believes* (it may differ from the
simulated one), gains as scalars, per-joint vectors or matrices, and a reference (a constant or a
trajectory). It runs inside `armkit.Simulation.run` with no Python in the loop, and on its own as
``tau = ctrl(t, q, qd)``. Each law is one class of the compiled core (`armkit._core`), re-exported here:
its signature, docstring and checks come from one place. `Simulation` runs the built-in law: a Python
subclass that overrides ``__call__`` changes calls from Python only (pass a plain callable to
`Simulation.run` to simulate a Python law).
"""

from armkit._core import Controller, TargetFollower
from armkit.control.joint import *  # noqa: F401,F403
from armkit.control.joint import __all__ as _joint_all
from armkit.control.task import *  # noqa: F401,F403
from armkit.control.task import __all__ as _task_all
from armkit.control.interaction import *  # noqa: F401,F403
from armkit.control.interaction import __all__ as _interaction_all
from armkit.control.optimal import *  # noqa: F401,F403
from armkit.control.optimal import __all__ as _optimal_all

__all__ = ["Controller", "TargetFollower", *_joint_all, *_task_all, *_interaction_all, *_optimal_all]


def _rebuild(cls, robot, kwargs, state):
    """The inverse of `Controller.__reduce__`: ``cls(robot, **kwargs)`` (the class, robot and snapshot of the
    keyword arguments it was built from) with its internal state set to `state` (used by `pickle`, `copy`
    and `copy.deepcopy`)."""
    obj = cls(robot, **kwargs)
    obj.set_state(state)
    return obj
