"""Joint and Cartesian trajectories, evaluated in Rust (`traj(t)`, `traj.sample(ts)`, `traj.duration`)."""

from armkit._core import CartesianTrajectory, JointTrajectory

__all__ = ["JointTrajectory", "CartesianTrajectory"]
