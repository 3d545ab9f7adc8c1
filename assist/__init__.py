"""Learned shared autonomy and its baselines: arrays in, arrays out (no simulator)."""

from assist.arbitration import Arbiter, ArbitrationConfig
from assist.base import Assistant, FitReport, NoAssist
from assist.bayes import Bayes, BayesConfig
from assist.dagger import DAgger, DaggerConfig, DropoutDAgger
from assist.data import Interaction
from assist.deform import DeformConfig, DeformError, deformed, negatives, redirected
from assist.errors import AssistError
from assist.history import History, Normalizer
from assist.sari import SariAssistant, SariConfig

__all__ = [
    "Arbiter",
    "ArbitrationConfig",
    "AssistError",
    "Assistant",
    "Bayes",
    "BayesConfig",
    "DAgger",
    "DaggerConfig",
    "DeformConfig",
    "DeformError",
    "DropoutDAgger",
    "FitReport",
    "History",
    "Interaction",
    "NoAssist",
    "Normalizer",
    "SariAssistant",
    "SariConfig",
    "deformed",
    "negatives",
    "redirected",
]
