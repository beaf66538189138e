"""Rotations and rigid motions (placeholder)."""
