"""The simulator's environment and sensors (`Plane`, `ForceTorqueSensor`) and the `Log` of a run."""

__all__ = []
