"""Learned shared autonomy and its baselines: arrays in, arrays out (no simulator).

Inside: ``base`` (the :class:`Assistant` interface, :class:`FitReport`,
:class:`NoAssist`), ``data`` (a recorded :class:`Interaction`), ``networks`` (MLPs, the
encoder, their numpy twins, checkpoints), ``history`` (the summary of the human's inputs
so far and the :class:`Normalizer`), ``steps`` and ``recipe`` (the training steps every
learner is fit with; ``recipe_config``, the one :class:`Recipe` of settings nested in
each learner's config; ``lean`` and ``minibatches``, its gradient step without autograd
and the draws of a chunk of steps at once), ``deform`` (unseen behaviour made from
seen), ``arbitration`` (confidence to beta), ``kinematics`` (the :class:`Kinematics` an
end-effector assistant asks), ``sari`` (the paper's method, :class:`SariAssistant`), and
the baselines ``bayes`` (:class:`Bayes`), ``dagger`` (:class:`DAgger`, the same recipe
without the latent) and ``dropout`` (:class:`DropoutDAgger`, the learned encoder-decoder
with MC dropout); ``authors`` holds the second recipe of every method, what the paper's
authors' public code ran (:mod:`assist.authors`); ``errors`` holds the root
:class:`AssistError`.
"""

from assist.arbitration import Arbiter, ArbitrationConfig
from assist.base import Assistant, FitReport, NoAssist
from assist.bayes import Bayes, BayesConfig
from assist.dagger import DAgger, DaggerConfig
from assist.data import Interaction
from assist.deform import DeformConfig, DeformError, deformed, redirected
from assist.dropout import DropoutDAgger
from assist.errors import AssistError
from assist.history import History, Normalizer
from assist.kinematics import Kinematics
from assist.recipe_config import Recipe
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
    "Kinematics",
    "NoAssist",
    "Normalizer",
    "Recipe",
    "SariAssistant",
    "SariConfig",
    "deformed",
    "redirected",
]
