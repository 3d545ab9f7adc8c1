"""The authors' recipe: what their public code ran, as a second recipe of every method.

Inside: ``config`` (:class:`AuthorsConfig` of the learned assistant and its
behaviour-cloning and dropout forms, :class:`AuthorsBayesConfig`), ``geometry``
(the Panda's hand position, the minimum-acceleration deformation), ``samples``
(logged states, lookahead labels, deformed negatives), ``assistant``
(:class:`AuthorsAssistant`), ``dropout`` (:class:`AuthorsDropout`, their Dropout
baseline judging itself by its sampled spread) and ``bayes`` (:class:`AuthorsBayes`).
"""

from assist.authors.assistant import AuthorsAssistant
from assist.authors.bayes import AuthorsBayes, belief
from assist.authors.config import AuthorsBayesConfig, AuthorsConfig
from assist.authors.dropout import AuthorsDropout
from assist.authors.geometry import deform, hand_position, impulse_profile

__all__ = [
    "AuthorsAssistant",
    "AuthorsBayes",
    "AuthorsBayesConfig",
    "AuthorsConfig",
    "AuthorsDropout",
    "belief",
    "deform",
    "hand_position",
    "impulse_profile",
]
