"""The learned assistant: networks, run-time step, fitting rounds and checkpoints.

:class:`SariAssistant` holds the encoder, decoder and discriminator (see
:mod:`assist.sari` for what each does), their numpy twins for the control loop,
the normalizer and the history of the interaction in progress. A fitting round
draws every random choice from generators seeded by ``SariConfig.seed`` and the
number of interactions, so the same data gives the same weights.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import torch

from assist.arbitration import Arbiter, ArbitrationConfig
from assist.base import Assistant, FitReport
from assist.data import Interaction
from assist.errors import AssistError
from assist.history import FEATURES, History, Normalizer
from assist.networks import MLP, Encoder, NumpyMLP, save_checkpoint, set_seed_locally
from assist.recipe import fit_policy
from assist.sari.checkpoint import checkpoint_metadata, read_checkpoint
from assist.sari.config import SariConfig
from assist.sari.departures import departure_inputs
from assist.sari.positions import WIDTH, position_features, position_inputs
from assist.sari.rollouts import shared_rollouts
from assist.sari.samples import discriminator_samples
from assist.sari.training import (
    discriminator_auc,
    discriminator_inputs,
    fit_discriminator,
    input_groups,
)
from assist.steps import Pair, Steps, stack


class SariAssistant(Assistant):
    """Learned shared autonomy from repeated interaction (the paper's method).

    Args:
        config: Network sizes, training and arbitration settings.
    """

    name = "sari"

    def __init__(self, config: SariConfig | None = None) -> None:
        self.config = config or SariConfig()
        self.arbiter = Arbiter(self.config.arbitration)
        self._build()
        self.norm: Normalizer | None = None
        self.trained_on = 0
        self._fast: tuple[NumpyMLP, NumpyMLP, NumpyMLP] | None = None
        self._history: History | None = None
        self.confidence = 0.0
        self.dt: float | None = None  # control period of the data of the last fit [s]
        self._start: np.ndarray | None = None  # the interaction's first pose (positions input)
        self._logit: float | None = None
        # the encoder's output for the history summary it was computed from, reused until the
        # summary changes (idle steps leave it as it is): (features, encoder, latent mean)
        self._latent: tuple[np.ndarray, NumpyMLP, np.ndarray] | None = None

    def _build(self) -> None:
        cfg = self.config
        with torch.random.fork_rng(devices=[]):
            torch.manual_seed(cfg.seed)
            self.encoder = Encoder(FEATURES, cfg.latent, cfg.hidden)
            self.decoder = MLP(
                [7 + cfg.latent, cfg.decoder_hidden, cfg.decoder_hidden, 7], dropout=cfg.dropout
            )
            width = WIDTH if cfg.disc_input == "positions" else FEATURES + 21
            self.discriminator = MLP([width, cfg.hidden, cfg.hidden, 1])

    @property
    def trained(self) -> bool:
        """Whether :meth:`fit` has run (an untrained assistant never takes control)."""
        return self._fast is not None

    def reset(self) -> None:
        """Start a new interaction: empty history, no control."""
        self.arbiter.reset()
        self.confidence = 0.0
        self._logit = None
        self._latent = None
        self._start = None
        if self.norm is not None:
            self._history = History(self.norm)

    def act(self, q: np.ndarray, a_h: np.ndarray) -> tuple[np.ndarray, float]:
        """Recognize, replicate, arbitrate (see the module docstring)."""
        if self._fast is None or self.norm is None or self._history is None:
            return np.zeros(7), 0.0
        disc = self._fast[2]
        norm, hist = self.norm, self._history
        if self._start is None:
            self._start = np.array(q, dtype=float)
        qn, predicted = self._predict(q)
        a_r = predicted * norm.a_scale
        active = any(x != 0.0 for x in np.asarray(a_h).tolist())
        cosine: float | None = None
        if active:
            an = norm.a(a_h)
            logit = float(disc(self._disc_row(q, qn, an, predicted))[0])
            window = self.config.confidence_window
            if window > 0:  # judge the interaction so far, not this step alone
                last = logit if self._logit is None else self._logit
                logit = self._logit = last + (logit - last) / window
            self.confidence = 1.0 / (1.0 + float(np.exp(-logit)))  # numpy exp; float arithmetic
            # agreement in the normalized action space (two dot products: cheaper than norm)
            size = math.sqrt(float(an.dot(an))) * math.sqrt(float(predicted.dot(predicted)))
            cosine = float(an @ predicted) / size if size > 1e-12 else None
            hist.update_normalized(qn, an)  # = hist.update(q, a_h), reusing the scaling
        return a_r, self.arbiter.step(self.confidence, active, cosine)

    def _predict(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The normalized state and the decoder's normalized proposal at ``q``."""
        if self._fast is None or self.norm is None or self._history is None:
            raise AssistError("the assistant is not trained")
        enc, dec = self._fast[0], self._fast[1]
        h = self._history.features
        qn = self.norm.q(q)
        cached = self._latent
        if cached is None or cached[0] is not h or cached[1] is not enc:
            cached = self._latent = (h, enc, enc(h)[: self.config.latent])
        z = cached[2]  # the latent's mean: deterministic assistance
        return qn, dec(np.concatenate([qn, z]))

    def _disc_row(
        self, q: np.ndarray, qn: np.ndarray, an: np.ndarray, predicted: np.ndarray
    ) -> np.ndarray:
        """The discriminator's input at this step (``SariConfig.disc_input``)."""
        if self.config.disc_input == "positions":
            if self.norm is None or self._start is None:  # pragma: no cover - act sets both
                raise AssistError("the assistant is not trained")
            return position_features(self._start, np.asarray(q, dtype=float), self.norm)
        if self._history is None:  # pragma: no cover - act checks it
            raise AssistError("the assistant is not trained")
        gap = an - predicted if self.config.disc_residual else np.zeros_like(an)
        return np.concatenate([self._history.features, qn, an, gap])

    def input_groups(self) -> dict[str, slice]:
        """Where each group of inputs sits in the discriminator's input vector."""
        return input_groups(self.config.disc_input)

    def discriminator_input(self, q: np.ndarray, a_h: np.ndarray) -> np.ndarray:
        """The discriminator's input for ``(q, a_h)`` now, before :meth:`act` takes the step.

        Changes nothing (for analysis: :mod:`study.experiments.return_probe`).
        """
        if self.norm is None:
            raise AssistError("discriminator_input: the assistant is not trained")
        if self._start is None:
            self._start = np.array(q, dtype=float)
        qn, predicted = self._predict(q)
        return self._disc_row(q, qn, self.norm.a(np.asarray(a_h, dtype=float)), predicted)

    def proposal(self, q: np.ndarray) -> np.ndarray:
        """The robot's action a_R [rad/s] at ``q`` for the interaction so far (changes nothing)."""
        if self.norm is None:
            raise AssistError("proposal: the assistant is not trained")
        return self._predict(np.asarray(q, dtype=float))[1] * self.norm.a_scale

    def discriminator_logit(self, x: np.ndarray) -> float:
        """The discriminator's logit (positive: seen) of input rows ``x``."""
        if self._fast is None:
            raise AssistError("discriminator_logit: the assistant is not trained")
        return float(self._fast[2](np.asarray(x, dtype=float))[0])

    def training_inputs(self, interactions: Sequence[Interaction]) -> np.ndarray:
        """The discriminator's inputs on the active steps of recorded ``interactions``."""
        if self.norm is None:
            raise AssistError("training_inputs: the assistant is not trained")
        data = stack(self.norm, [(np.asarray(i.q), np.asarray(i.a_h)) for i in interactions])
        return self._inputs(data).numpy().astype(float)

    def _inputs(self, data: Steps) -> torch.Tensor:
        """The discriminator's inputs on the active steps of ``data``."""
        if self.norm is None:  # pragma: no cover - fit sets it first
            raise AssistError("fit: no normalizer")
        if self.config.disc_input == "positions":
            return position_inputs(data, self.norm)
        return discriminator_inputs(self.encoder, self.decoder, data, self.config.disc_residual)

    def latent(self) -> np.ndarray:
        """Mean of the latent for the history so far (for analysis)."""
        if self._fast is None or self._history is None:
            raise AssistError("latent: the assistant is not trained")
        return self._fast[0](self._history.features)[: self.config.latent]

    def continue_from(self, previous: SariAssistant) -> None:
        """Take a trained assistant's weights and normalizer, to warm-start the next fit.

        The networks' sizes must match; the own config (seed, steps) is kept.

        Raises:
            AssistError: If ``previous`` is not trained or its networks differ in size.
        """
        if not previous.trained or previous.norm is None:
            raise AssistError("continue_from: the previous assistant is not trained")
        try:
            self.encoder.load_state_dict(previous.encoder.state_dict())
            self.decoder.load_state_dict(previous.decoder.state_dict())
            self.discriminator.load_state_dict(previous.discriminator.state_dict())
        except RuntimeError as exc:
            raise AssistError(f"continue_from: the networks differ in size ({exc})") from exc
        self.norm = previous.norm
        self.trained_on = previous.trained_on
        self._freeze()

    def fit(
        self, interactions: Sequence[Interaction], warm_start: bool = False, progress: bool = False
    ) -> FitReport:
        """Train on ``interactions`` (from scratch, or continuing from the current weights).

        Args:
            interactions: The dataset D; task labels are not read.
            warm_start: Keep the weights and normalizer and train ``warm_steps`` more.
            progress: Show tqdm progress bars.

        Returns:
            Losses, wall time and the discriminator's held-out AUC.
        """
        if not interactions:
            raise AssistError("fit: no interactions to learn from")
        t0 = time.perf_counter()
        cfg = self.config
        pairs = [(np.asarray(i.q), np.asarray(i.a_h)) for i in interactions]
        warm = warm_start and self.trained
        if not warm:
            self._build()
            q_all = np.concatenate([p[0] for p in pairs])
            a_all = np.concatenate([p[1] for p in pairs])
            self.norm = Normalizer.fit(q_all, a_all)
        norm = self.norm
        if norm is None:  # pragma: no cover - set just above
            raise AssistError("fit: no normalizer")
        rng = np.random.default_rng(cfg.seed + len(interactions))
        dt = interactions[0].dt
        self.dt = dt
        with torch.random.fork_rng(devices=[]):
            gen = set_seed_locally(cfg.seed + len(interactions))
            steps = cfg.warm_steps if warm else cfg.steps
            data = stack(norm, pairs)
            losses = fit_policy(
                self.encoder, self.decoder, norm, data, cfg.recipe, steps, gen, progress
            )
            metrics = self._fit_return(pairs, rng, dt, warm, gen, progress)
        self._freeze()
        self.trained_on = len(interactions)
        metrics["decoder_loss"] = losses[-1] if losses else float("nan")
        return FitReport(
            interactions=len(interactions),
            seconds=time.perf_counter() - t0,
            losses=tuple(losses),
            metrics=metrics,
        )

    def _fit_return(
        self,
        pairs: list[Pair],
        rng: np.random.Generator,
        dt: float,
        warm: bool,
        gen: torch.Generator,
        progress: bool,
    ) -> dict[str, float]:
        """Train the discriminator (paper Eq. 6) after the encoder-decoder; its metrics."""
        cfg = self.config
        self.encoder.eval()
        self.decoder.eval()
        n_hold = int(round(cfg.holdout * len(pairs))) if len(pairs) >= 5 else 0
        order = rng.permutation(len(pairs))
        train_ids, hold_ids = order[n_hold:], order[:n_hold]
        train = [pairs[i] for i in train_ids]
        d_steps = cfg.warm_steps if warm else cfg.disc_steps
        xp, xn = self._disc_data(train, rng, dt)
        disc_loss = fit_discriminator(self.discriminator, xp, xn, cfg, d_steps, gen, progress)
        metrics = {"disc_loss": disc_loss}
        if n_hold:
            hold = [pairs[i] for i in hold_ids]
            xp, xn = self._disc_data(hold, rng, dt, augment=False)
            metrics["auc"] = discriminator_auc(self.discriminator, xp, xn)
            # then learn from the held-out interactions too
            xp, xn = self._disc_data(pairs, rng, dt)
            fit_discriminator(self.discriminator, xp, xn, cfg, cfg.warm_steps, gen, False)
        return metrics

    def _disc_data(
        self,
        pairs: list[Pair],
        rng: np.random.Generator,
        dt: float,
        augment: bool = True,
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """The discriminator's inputs for the positives and negatives made from ``pairs``."""
        norm = self.norm
        if norm is None:  # pragma: no cover - fit sets it first
            raise AssistError("fit: no normalizer")
        cfg = self.config
        pos, neg = discriminator_samples(pairs, norm, cfg, rng, dt, augment)
        xp, xn = self._inputs(pos), self._inputs(neg)
        if augment and cfg.rollouts > 0:
            seen, unseen = shared_rollouts(
                pairs,
                int(round(cfg.rollouts * len(pairs))),
                NumpyMLP(self.encoder.mlp),
                NumpyMLP(self.decoder),
                norm,
                cfg.latent,
                cfg.rollout_beta,
                cfg.recipe.correction_gain,
                cfg.deform,
                rng,
                dt,
            )
            if seen:
                more_pos = stack(norm, seen)
                more_neg = stack(norm, [(q, a) for q, a, _ in unseen], [o for _, _, o in unseen])
                xp = torch.cat([xp, self._inputs(more_pos)])
                xn = torch.cat([xn, self._inputs(more_neg)])
        if augment and cfg.departures > 0:
            count = int(round(cfg.departures * len(xn)))
            xd = departure_inputs(
                self.encoder,
                self.decoder,
                stack(norm, pairs),
                count,
                cfg.departure_bound,
                cfg.departure_mode,
                rng,
                cfg.disc_residual,
            )
            xn = torch.cat([xn, xd])
        return xp, xn

    def _freeze(self) -> None:
        self.encoder.eval()
        self.decoder.eval()
        self.discriminator.eval()
        self._fast = (
            NumpyMLP(self.encoder.mlp),
            NumpyMLP(self.decoder),
            NumpyMLP(self.discriminator),
        )
        if self.dt is not None:
            self.arbiter.set_period(self.dt)
        self.reset()

    def metadata(self) -> dict[str, Any]:
        """Everything needed to rebuild the networks, without the weights."""
        return checkpoint_metadata(self.name, self.config, self.norm, self.trained_on, self.dt)

    def save(self, path: str | Path) -> Path:
        """Write ``path`` (weights, ``.pt``) and ``path`` with suffix ``.json`` (metadata)."""
        if not self.trained:
            raise AssistError("save: the assistant is not trained")
        state = {name: net.state_dict() for name, net in self._networks().items()}
        return save_checkpoint(path, state, self.metadata())

    def _networks(self) -> dict[str, torch.nn.Module]:
        """The networks a checkpoint holds, by name."""
        nets = (self.encoder, self.decoder, self.discriminator)
        return dict(zip(("encoder", "decoder", "discriminator"), nets, strict=True))

    @classmethod
    def load(cls, path: str | Path) -> SariAssistant:
        """Read a checkpoint written by :meth:`save` (:func:`assist.sari.checkpoint.read`).

        Raises:
            AssistError: If a file is missing, corrupt, of another kind or format,
                or its weights do not fit the recorded sizes.
        """
        saved = read_checkpoint(path, cls.name)
        assistant = cls(saved.config)
        try:
            for name, net in assistant._networks().items():
                net.load_state_dict(saved.state[name])
        except (KeyError, RuntimeError, TypeError) as exc:
            raise AssistError(
                f"{path}: weights do not match the recorded network sizes ({exc})"
            ) from exc
        assistant.norm, assistant.trained_on, assistant.dt = saved.norm, saved.trained_on, saved.dt
        assistant._freeze()
        return assistant

    def with_arbitration(self, arbitration: ArbitrationConfig) -> SariAssistant:
        """The same trained networks with other arbitration settings (shares the weights)."""
        other = type(self).__new__(type(self))
        other.__dict__.update(self.__dict__)
        other.config = replace(self.config, arbitration=arbitration)
        other.arbiter = Arbiter(arbitration, self.dt)
        other.reset()
        return other
