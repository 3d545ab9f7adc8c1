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
  last confidence is kept.

At run time the networks are evaluated with numpy copies of their weights and
the history is carried from step to step, so :meth:`SariAssistant.act` does a
constant amount of work per control step.
"""

from __future__ import annotations

import json
import time
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import torch
from torch import nn
from tqdm import tqdm

from assist.arbitration import Arbiter, ArbitrationConfig
from assist.base import Assistant, FitReport
from assist.data import Interaction
from assist.deform import DeformConfig, negatives_with_onset
from assist.errors import AssistError
from assist.history import FEATURES, History, Normalizer, batch_features
from assist.networks import MLP, Encoder, NumpyMLP, auc, save_checkpoint, set_seed_locally

FORMAT_VERSION = 1


@dataclass(frozen=True)
class SariConfig:
    """Sizes and training settings of the learned assistant.

    Attributes:
        latent: Dimension of the latent task space.
        hidden: Width of the encoder's and discriminator's hidden layers.
        decoder_hidden: Width of the decoder's hidden layers.
        steps: Gradient steps of the encoder-decoder per training round.
        disc_steps: Gradient steps of the discriminator per training round.
        batch: Minibatch size [samples].
        lr: Adam learning rate.
        lr_final: The learning rate decays (cosine) to this share of ``lr`` by the
            last step of each network's training (1: constant).
        kl_weight: Weight of the latent's KL divergence to the unit Gaussian.
        earlier_prefix: Share of samples whose latent comes from an earlier prefix.
        negatives_per_interaction: Deformed copies per recorded interaction.
        holdout: Share of interactions held out to measure the discriminator's AUC.
        warm_steps: Gradient steps of a warm-started round (each network).
        state_noise: Std of the perturbation of training states (normalized units) for
            corrective labels; 0 trains on the recorded states only.
        correction_gain: Gain [1/s] of the corrective pull back to the recorded state.
        positive_noise: Largest std of the noise [rad/s] on the human commands of the
            extra, noisier copy of each recorded interaction shown to the
            discriminator as seen behaviour.
        seed: Seed of every random choice in training.
        deform: How negatives are made.
        arbitration: How confidence becomes beta.
    """

    latent: int = 4
    hidden: int = 64
    decoder_hidden: int = 128
    steps: int = 2500
    disc_steps: int = 1000
    batch: int = 128
    lr: float = 3e-3
    lr_final: float = 0.05
    kl_weight: float = 1e-3
    earlier_prefix: float = 0.5
    negatives_per_interaction: int = 3
    holdout: float = 0.2
    warm_steps: int = 400
    state_noise: float = 0.15
    correction_gain: float = 2.0
    positive_noise: float = 0.1
    seed: int = 0
    deform: DeformConfig = field(default_factory=DeformConfig)
    arbitration: ArbitrationConfig = field(default_factory=ArbitrationConfig)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form."""
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> SariConfig:
        """Inverse of :meth:`to_dict`."""
        data = dict(data)
        fields: dict[str, Any] = {
            k: tuple(v) if isinstance(v, list) else v for k, v in data.pop("deform").items()
        }
        deform = DeformConfig(**fields)
        arbitration = ArbitrationConfig(**data.pop("arbitration"))
        return cls(**data, deform=deform, arbitration=arbitration)


@dataclass
class _Steps:
    """Stacked training steps of several interactions."""

    features: np.ndarray  # (N, F) history before each step
    q: np.ndarray  # (N, 7) normalized
    a: np.ndarray  # (N, 7) normalized human action
    active: np.ndarray  # (N,) bool
    start: np.ndarray  # (N,) index of the first row of the step's interaction


def _annealed(opt: torch.optim.Optimizer, steps: int, final: float) -> Any:
    """Cosine decay of the learning rate to ``final`` times its start over ``steps``.

    Ending at the full rate leaves the weights wherever the last noisy steps put
    them, and fits of the same data with different seeds then assist very
    differently; annealing makes the result depend on the data, not the seed.
    """
    if final >= 1.0:
        return torch.optim.lr_scheduler.LambdaLR(opt, lambda _: 1.0)
    start = opt.param_groups[0]["lr"]
    return torch.optim.lr_scheduler.CosineAnnealingLR(
        opt, T_max=max(1, steps), eta_min=start * final
    )


def _stack(
    norm: Normalizer,
    pairs: Sequence[tuple[np.ndarray, np.ndarray]],
    onsets: Sequence[int] | None = None,
) -> _Steps:
    """Stack interactions; with ``onsets``, steps before each onset count as inactive."""
    feats, qs, acts, active, start = [], [], [], [], []
    offset = 0
    for i, (q, a_h) in enumerate(pairs):
        feats.append(batch_features(norm, q, a_h))
        qs.append(norm.q(q))
        acts.append(norm.a(a_h))
        mask = np.any(a_h != 0.0, axis=1)
        if onsets is not None:
            mask[: onsets[i]] = False
        active.append(mask)
        start.append(np.full(len(q), offset))
        offset += len(q)
    return _Steps(*(np.concatenate(x) for x in (feats, qs, acts, active, start)))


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

    def _build(self) -> None:
        cfg = self.config
        with torch.random.fork_rng(devices=[]):
            torch.manual_seed(cfg.seed)
            self.encoder = Encoder(FEATURES, cfg.latent, cfg.hidden)
            self.decoder = MLP([7 + cfg.latent, cfg.decoder_hidden, cfg.decoder_hidden, 7])
            self.discriminator = MLP([FEATURES + 21, cfg.hidden, cfg.hidden, 1])

    # ------------------------------------------------------------------ run time
    @property
    def trained(self) -> bool:
        """Whether :meth:`fit` has run (an untrained assistant never takes control)."""
        return self._fast is not None

    def reset(self) -> None:
        """Start a new interaction: empty history, no control."""
        self.arbiter.reset()
        self.confidence = 0.0
        if self.norm is not None:
            self._history = History(self.norm)

    def act(self, q: np.ndarray, a_h: np.ndarray) -> tuple[np.ndarray, float]:
        """Recognize, replicate, arbitrate (see the module docstring)."""
        if self._fast is None or self.norm is None or self._history is None:
            return np.zeros(7), 0.0
        enc, dec, disc = self._fast
        norm, hist = self.norm, self._history
        h = hist.features
        qn = norm.q(q)
        z = enc(h)[: self.config.latent]  # the latent's mean: deterministic assistance
        predicted = dec(np.concatenate([qn, z]))
        a_r = predicted * norm.a_scale
        active = bool(np.any(a_h != 0.0))
        cosine: float | None = None
        if active:
            an = norm.a(a_h)
            logit = float(disc(np.concatenate([h, qn, an, an - predicted]))[0])
            self.confidence = 1.0 / (1.0 + np.exp(-logit))
            # agreement in the normalized action space the networks work in
            size = float(np.linalg.norm(an) * np.linalg.norm(predicted))
            cosine = float(an @ predicted) / size if size > 1e-12 else None
        hist.update(q, a_h)
        return a_r, self.arbiter.step(self.confidence, active, cosine)

    def latent(self) -> np.ndarray:
        """Mean of the latent for the history so far (for analysis)."""
        if self._fast is None or self._history is None:
            raise AssistError("latent: the assistant is not trained")
        return self._fast[0](self._history.features)[: self.config.latent]

    # ------------------------------------------------------------------ training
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
        with torch.random.fork_rng(devices=[]):
            gen = set_seed_locally(cfg.seed + len(interactions))
            steps = cfg.warm_steps if warm else cfg.steps
            losses = self._fit_policy(_stack(norm, pairs), steps, gen, progress)
            n_hold = int(round(cfg.holdout * len(pairs))) if len(pairs) >= 5 else 0
            order = rng.permutation(len(pairs))
            train_ids, hold_ids = order[n_hold:], order[:n_hold]
            train = [pairs[i] for i in train_ids]
            d_steps = cfg.warm_steps if warm else cfg.disc_steps
            pos_train, neg_train = self._disc_data(train, rng, dt)
            disc_loss = self._fit_discriminator(pos_train, neg_train, d_steps, gen, progress)
            metrics = {"disc_loss": disc_loss}
            if n_hold:
                hold = [pairs[i] for i in hold_ids]
                pos_hold, neg_hold = self._disc_data(hold, rng, dt, augment=False)
                metrics["auc"] = self._auc(pos_hold, neg_hold)
                # then learn from the held-out interactions too
                pos_all, neg_all = self._disc_data(pairs, rng, dt)
                self._fit_discriminator(pos_all, neg_all, cfg.warm_steps, gen, False)
        self._freeze()
        self.trained_on = len(interactions)
        metrics["decoder_loss"] = losses[-1] if losses else float("nan")
        return FitReport(
            interactions=len(interactions),
            seconds=time.perf_counter() - t0,
            losses=tuple(losses),
            metrics=metrics,
        )

    def _fit_policy(
        self, data: _Steps, steps: int, gen: torch.Generator, progress: bool
    ) -> list[float]:
        cfg = self.config
        rows = np.flatnonzero(data.active)
        if len(rows) == 0:
            raise AssistError("fit: the interactions contain no human input")
        feats = torch.as_tensor(data.features, dtype=torch.float32)
        q = torch.as_tensor(data.q, dtype=torch.float32)
        a = torch.as_tensor(data.a, dtype=torch.float32)
        rows_t = torch.as_tensor(rows)
        norm = self.norm
        if norm is None:  # pragma: no cover - fit sets it first
            raise AssistError("fit: no normalizer")
        self._q_over_a = torch.as_tensor(norm.q_scale / norm.a_scale, dtype=torch.float32)
        start = torch.as_tensor(data.start[rows])
        params = list(self.encoder.parameters()) + list(self.decoder.parameters())
        opt = torch.optim.Adam(params, lr=cfg.lr)
        sched = _annealed(opt, steps, cfg.lr_final)
        losses: list[float] = []
        running = 0.0
        for it in tqdm(range(steps), desc="encoder/decoder", disable=not progress, leave=False):
            pick = torch.randint(len(rows), (cfg.batch,), generator=gen)
            k = rows_t[pick]
            # the latent comes from the history before k, or before an earlier step j
            s = start[pick]
            earlier = torch.rand(cfg.batch, generator=gen) < cfg.earlier_prefix
            frac = torch.rand(cfg.batch, generator=gen)
            j = torch.where(earlier, s + (frac * (k - s + 1).float()).long(), k)
            mean, log_var = self.encoder(feats[j])
            z = mean + torch.randn(mean.shape, generator=gen) * torch.exp(0.5 * log_var)
            q_in, target = q[k], a[k]
            if cfg.state_noise > 0:
                # Corrective labels: from a state pushed off the demonstration by delta, the
                # person's action plus a pull back towards it (gain [1/s], in physical units).
                delta = torch.randn(q_in.shape, generator=gen) * cfg.state_noise
                q_in = q_in + delta
                target = target - cfg.correction_gain * delta * self._q_over_a
            pred = self.decoder(torch.cat([q_in, z], dim=1))
            recon = ((pred - target) ** 2).sum(dim=1).mean()
            kl = 0.5 * (mean**2 + log_var.exp() - 1.0 - log_var).sum(dim=1).mean()
            loss = recon + cfg.kl_weight * kl
            opt.zero_grad()
            loss.backward()
            opt.step()
            sched.step()
            value = float(recon.detach())
            running = value if it == 0 else 0.98 * running + 0.02 * value
            if (it + 1) % 100 == 0 or it == steps - 1:
                losses.append(running)
        return losses

    def _disc_data(
        self,
        pairs: list[tuple[np.ndarray, np.ndarray]],
        rng: np.random.Generator,
        dt: float,
        augment: bool = True,
    ) -> tuple[_Steps, _Steps]:
        """Positives (recorded, plus noisier copies) and negatives (deformed, from their onset)."""
        cfg, norm = self.config, self.norm
        if norm is None:  # pragma: no cover - fit sets it first
            raise AssistError("fit: no normalizer")
        positives = list(pairs)
        if augment and cfg.positive_noise > 0:
            # A noisier repetition of a seen task is still the seen task.
            for q, a_h in pairs:
                active = np.any(a_h != 0.0, axis=1)
                noisy = a_h.copy()
                level = rng.uniform(0.0, cfg.positive_noise)
                noisy[active] += rng.normal(0.0, level, size=(int(active.sum()), 7))
                positives.append((q, noisy))
        made = negatives_with_onset(
            pairs, cfg.negatives_per_interaction * len(pairs), rng, cfg.deform, dt
        )
        neg = _stack(norm, [(q, a) for q, a, _ in made], [onset for _, _, onset in made])
        return _stack(norm, positives), neg

    def _disc_inputs(self, data: _Steps) -> torch.Tensor:
        """History, state, human action and how far it is from what the decoder predicts.

        The last part makes a person who pushes against the replicated behaviour
        look unseen, whatever the state: that is what returns control when the
        robot replicates the wrong task.
        """
        rows = data.active
        feats = torch.as_tensor(data.features[rows], dtype=torch.float32)
        q = torch.as_tensor(data.q[rows], dtype=torch.float32)
        a = torch.as_tensor(data.a[rows], dtype=torch.float32)
        with torch.no_grad():
            mean, _ = self.encoder(feats)
            predicted = self.decoder(torch.cat([q, mean], dim=1))
        return torch.cat([feats, q, a, a - predicted], dim=1)

    def _fit_discriminator(
        self, pos: _Steps, neg: _Steps, steps: int, gen: torch.Generator, progress: bool
    ) -> float:
        cfg = self.config
        xp, xn = self._disc_inputs(pos), self._disc_inputs(neg)
        if len(xp) == 0 or len(xn) == 0:
            raise AssistError("fit: no human input steps to train the discriminator on")
        opt = torch.optim.Adam(self.discriminator.parameters(), lr=cfg.lr)
        sched = _annealed(opt, steps, cfg.lr_final)
        bce = nn.BCEWithLogitsLoss()
        half = cfg.batch // 2
        targets = torch.cat([torch.ones(half), torch.zeros(half)])
        running = 0.0
        for it in tqdm(range(steps), desc="discriminator", disable=not progress, leave=False):
            ip = torch.randint(len(xp), (half,), generator=gen)
            ineg = torch.randint(len(xn), (half,), generator=gen)
            logits = self.discriminator(torch.cat([xp[ip], xn[ineg]])).squeeze(1)
            loss = bce(logits, targets)
            opt.zero_grad()
            loss.backward()
            opt.step()
            sched.step()
            value = float(loss.detach())
            running = value if it == 0 else 0.98 * running + 0.02 * value
        return running

    def _auc(self, pos: _Steps, neg: _Steps) -> float:
        with torch.no_grad():
            sp = self.discriminator(self._disc_inputs(pos)).squeeze(1).numpy()
            sn = self.discriminator(self._disc_inputs(neg)).squeeze(1).numpy()
        return auc(sp, sn)

    def _freeze(self) -> None:
        self.encoder.eval()
        self.decoder.eval()
        self.discriminator.eval()
        self._fast = (
            NumpyMLP(self.encoder.mlp),
            NumpyMLP(self.decoder),
            NumpyMLP(self.discriminator),
        )
        self.reset()

    # ------------------------------------------------------------------ checkpoints
    def metadata(self) -> dict[str, Any]:
        """Everything needed to rebuild the networks, without the weights."""
        return {
            "kind": self.name,
            "format": FORMAT_VERSION,
            "config": self.config.to_dict(),
            "normalizer": self.norm.to_dict() if self.norm else None,
            "trained_on": self.trained_on,
            "torch": torch.__version__,
        }

    def save(self, path: str | Path) -> Path:
        """Write ``path`` (weights, ``.pt``) and ``path`` with suffix ``.json`` (metadata)."""
        if not self.trained:
            raise AssistError("save: the assistant is not trained")
        state = {
            "encoder": self.encoder.state_dict(),
            "decoder": self.decoder.state_dict(),
            "discriminator": self.discriminator.state_dict(),
        }
        return save_checkpoint(path, state, self.metadata())

    @classmethod
    def load(cls, path: str | Path) -> SariAssistant:
        """Read a checkpoint written by :meth:`save`.

        Raises:
            AssistError: If a file is missing, corrupt, of another kind or format,
                or its weights do not fit the recorded sizes.
        """
        weights, meta_path = Path(path), Path(path).with_suffix(".json")
        try:
            meta = json.loads(meta_path.read_text())
        except (OSError, ValueError) as exc:
            raise AssistError(f"cannot read checkpoint metadata {meta_path}: {exc}") from exc
        if meta.get("kind") != cls.name or meta.get("format") != FORMAT_VERSION:
            raise AssistError(
                f"{meta_path}: a {meta.get('kind')!r} checkpoint of format {meta.get('format')}, "
                f"expected {cls.name!r} format {FORMAT_VERSION}"
            )
        try:
            config = SariConfig.from_dict(meta["config"])
            norm = Normalizer.from_dict(meta["normalizer"])
        except (KeyError, TypeError, ValueError) as exc:
            raise AssistError(f"{meta_path}: malformed metadata ({exc})") from exc
        try:
            state = torch.load(weights, weights_only=True)
        except Exception as exc:  # torch raises many kinds on corrupt files
            raise AssistError(f"cannot read checkpoint weights {weights}: {exc}") from exc
        assistant = cls(config)
        try:
            assistant.encoder.load_state_dict(state["encoder"])
            assistant.decoder.load_state_dict(state["decoder"])
            assistant.discriminator.load_state_dict(state["discriminator"])
        except (KeyError, RuntimeError, TypeError) as exc:
            raise AssistError(
                f"{weights}: weights do not match the recorded network sizes ({exc})"
            ) from exc
        assistant.norm = norm
        assistant.trained_on = int(meta.get("trained_on", 0))
        assistant._freeze()
        return assistant

    def with_arbitration(self, arbitration: ArbitrationConfig) -> SariAssistant:
        """The same trained networks with other arbitration settings (shares the weights)."""
        other = SariAssistant.__new__(SariAssistant)
        other.__dict__.update(self.__dict__)
        other.config = replace(self.config, arbitration=arbitration)
        other.arbiter = Arbiter(arbitration)
        other.reset()
        return other
