"""Learned shared autonomy and its baselines: arrays in, arrays out (no simulator)."""

from assist.errors import AssistError

__all__ = ["AssistError"]
