"""Embedded robots that need no file: `armkit.models.load(name)`, `armkit.models.names()`."""

from armkit._core import Robot, load_model as _load, model_names as _names

__all__ = ["load", "names"]


def names() -> list:
    """The names of the embedded robots, e.g. ``['planar2r', ...]``."""
    return list(_names())


def load(name: str) -> Robot:
    """The embedded robot called `name` (raises `armkit.UnknownNameError` listing the known names)."""
    return _load(name)
