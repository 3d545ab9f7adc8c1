"""The learned assistant: recognize the task, replicate the person, return control when unsure.

- **Recognize** (paper Eq. 3): the human's history so far, summarized by
  :class:`assist.history.History` (idle steps leave it untouched), is encoded
  into a Gaussian over a small latent task space.
- **Replicate** (Eq. 4-5): a decoder maps the state and a latent sample to the
  robot's action. Training predicts the human's action at step ``k`` from the
  state at ``k`` and a latent encoded from the history before step ``j``;
  half the samples use ``j = k`` (Eq. 5 as written) and half an earlier ``j``
  drawn uniformly, so the latent must carry what the task is rather than how
  far along it is. That is what lets the robot finish a task on its own once
  the person lets go and the history stops growing.
- **Return** (Eq. 6): a discriminator scores the history plus the current
  human input as seen behaviour (recorded interactions) or unseen (smooth
  deformations of them, with noise and time warps); beta follows its
  confidence through :class:`assist.arbitration.Arbiter`. On idle steps the
  last confidence is kept. ``SariConfig.confidence_window`` (off by default)
  judges the interaction so far: the step logits' exponential mean.
  ``SariConfig.disc_input = "positions"`` (off by default) makes the
  discriminator read only where the hand started and where it is
  (:mod:`assist.sari.positions`, the paper's authors' choice);
  ``SariConfig.neg_home`` keeps the negatives' shared start, and
  ``ArbitrationConfig.start_delay`` leaves the first seconds to the person.

At run time the networks are evaluated with numpy copies of their weights and
the history is carried from step to step, so :meth:`SariAssistant.act` does a
constant amount of work per control step.

Inside: ``config`` (:class:`SariConfig`, sizes and training settings),
``samples`` (training steps stacked from interactions; the discriminator's seen
and unseen examples), ``departures`` and ``rollouts`` (optional extra negatives:
the person pushing away from the robot's proposal; shared-control rollouts),
``positions`` (the positions-only discriminator input),
``training`` (the gradient loops of the encoder-decoder
and the discriminator) and ``assistant`` (:class:`SariAssistant`: run time,
fitting rounds, checkpoints).
"""

from assist.sari.assistant import SariAssistant
from assist.sari.config import FORMAT_VERSION, SariConfig

__all__ = ["FORMAT_VERSION", "SariAssistant", "SariConfig"]
