"""joint controllers of armkit.control."""

__all__ = []
