"""Learned shared autonomy and its baselines: arrays in, arrays out (no simulator)."""

from assist.base import Assistant, FitReport, NoAssist
from assist.data import Interaction
from assist.errors import AssistError

__all__ = ["AssistError", "Assistant", "FitReport", "Interaction", "NoAssist"]
