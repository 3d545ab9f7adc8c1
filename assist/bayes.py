"""Policy blending with a known goal set (the Bayes baseline, Dragan & Srinivasa 2013).

The robot is told the candidate goals beforehand and infers which one the
human wants, moving straight towards it and trusting itself more the surer it
is. Its best version, the default when it is given the arm's
:class:`assist.kinematics.Kinematics`, works where the person commands: goals
are end-effector points (G, 3) [m], and the evidence is the person's own
commanded direction (maximum-entropy goal inference). Under a Boltzmann policy
with a straight-line cost-to-go ``V_g(x) = ||x_g - x||``, the human's command
``u`` [m/s] over a step ``dt`` has log-likelihood, up to goal-free terms,
``lam * dt * u . (x_g - x) / ||x_g - x||``: ``lam`` [1/m] times the progress
the *human's* command makes towards ``g``. Only input steps count, and the
robot's own motion is never evidence (no feedback loop). With
``evidence = "state"`` the posterior is instead the softmax of how much closer
the arm is to each goal than at the start, ``lam * (V_g(x0) - V_g(x))``.

Without kinematics the goals are joint configurations (G, 7) [rad] and the
evidence is the state's progress in joint space (the earlier variant, kept
for its ablation). The path cost is accumulated (``path_cost``) for analysis.

Arbitration: with confidence ``c = max_g P(g | xi)``,
``beta = clip(slope * (c - c0), 0, beta_max)`` where ``c0`` is the uninformed
confidence (``1/G`` unless configured) and ``slope`` makes ``beta`` reach
``beta_max`` at ``c = confidence_full``. The first ``warmup`` steps of a trial
are the human's alone (``beta = 0``).
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from assist.base import Assistant, FitReport
from assist.data import Interaction
from assist.errors import AssistError
from assist.kinematics import Kinematics

_DOF = 7
EVIDENCE = ("command", "state")


@dataclass(frozen=True)
class BayesConfig:
    """Settings of the Bayes baseline.

    ``rationality``, ``confidence_full`` and ``beta_max`` are the values ``sari tune
    bayes`` chose (8 configurations, tuning seeds 0-2, effort on the known goals;
    log: ``study/experiments/tuned/tune_bayes.json``), rounded to three digits.
    Without kinematics (the joint-space variant) they are in other units and
    were not tuned.

    Attributes:
        rationality: Boltzmann rationality ``lam`` of the goal posterior [1/m]
            ([1/rad] without kinematics).
        speed: Speed of the robot's action away from the goal [m/s] ([rad/s]
            without kinematics).
        gain: Proportional gain that slows the robot near the goal [1/s]; the
            action is ``min(speed, gain * ||q_g - q||)`` long.
        beta_max: Largest arbitration weight, in [0, 1].
        confidence_full: Confidence at which ``beta`` reaches ``beta_max``, in (0, 1].
        warmup: Human-only steps at the start of each trial (``beta = 0``).
        prior: Prior weight per goal (positive; normalised), or None for uniform.
        confidence_zero: Confidence at which ``beta`` starts to rise, in [0, 1), or
            None for the uninformed ``1/G``.
        evidence: ``command`` (the human's commanded progress) or ``state`` (the
            arm's progress since the start; always so without kinematics).
        dt: Control period [s] (the duration of one command).
    """

    rationality: float = 91.5
    speed: float = 0.15
    gain: float = 2.0
    beta_max: float = 0.756
    confidence_full: float = 0.861
    warmup: int = 10
    prior: tuple[float, ...] | None = None
    confidence_zero: float | None = None
    evidence: str = "command"
    dt: float = 0.02

    def __post_init__(self) -> None:
        """Check every field and store the prior as a tuple of floats."""
        if self.evidence not in EVIDENCE:
            raise AssistError(
                f"BayesConfig.evidence must be one of {', '.join(EVIDENCE)}, got {self.evidence!r}"
            )
        for name in ("rationality", "speed", "gain", "dt"):
            _require(name, getattr(self, name), lambda v: math.isfinite(v) and v > 0, "> 0")
        _require("beta_max", self.beta_max, lambda v: 0.0 <= v <= 1.0, "in [0, 1]")
        _require("confidence_full", self.confidence_full, lambda v: 0.0 < v <= 1.0, "in (0, 1]")
        if isinstance(self.warmup, bool) or not isinstance(self.warmup, int | np.integer):
            raise AssistError(f"BayesConfig.warmup must be an int >= 0, got {self.warmup!r}")
        if self.warmup < 0:
            raise AssistError(f"BayesConfig.warmup must be an int >= 0, got {self.warmup}")
        object.__setattr__(self, "warmup", int(self.warmup))
        if self.confidence_zero is not None:
            _require("confidence_zero", self.confidence_zero, lambda v: 0.0 <= v < 1.0, "in [0, 1)")
            if not self.confidence_zero < self.confidence_full:
                raise AssistError(
                    f"BayesConfig.confidence_zero must be < confidence_full "
                    f"({self.confidence_full}), got {self.confidence_zero}"
                )
        if self.prior is not None:
            try:
                prior = tuple(float(p) for p in self.prior)
            except (TypeError, ValueError) as exc:
                raise AssistError(
                    f"BayesConfig.prior must be a sequence of numbers, got {self.prior!r}"
                ) from exc
            if not prior or not all(math.isfinite(p) and p > 0 for p in prior):
                raise AssistError(
                    f"BayesConfig.prior must hold finite weights > 0, got {list(prior)}"
                )
            object.__setattr__(self, "prior", prior)


def _require(name: str, value: Any, ok: Any, expected: str) -> None:
    """Raise an :class:`AssistError` naming ``BayesConfig.<name>`` unless ``ok(value)``."""
    if isinstance(value, bool) or not isinstance(value, int | float | np.number):
        raise AssistError(f"BayesConfig.{name} must be a number {expected}, got {value!r}")
    if not ok(float(value)):
        raise AssistError(f"BayesConfig.{name} must be {expected}, got {value}")


class Bayes(Assistant):
    """Infers one of a known set of goals and blends in a straight-line motion to it.

    Args:
        goals: End-effector goal points (G, 3) [m] with ``kinematics``, else goal
            configurations (G, 7) [rad].
        names: One distinct, non-empty name per goal.
        config: Settings (defaults when None).
        kinematics: The arm's kinematics (None: the joint-space variant).
    """

    name = "bayes"

    def __init__(
        self,
        goals: np.ndarray | Sequence[Sequence[float]],
        names: Sequence[str],
        config: BayesConfig | None = None,
        kinematics: Kinematics | None = None,
    ) -> None:
        dim = 3 if kinematics is not None else _DOF
        try:
            arr = np.array(goals, dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise AssistError(f"Bayes: goals must be numbers of shape (G, {dim}): {exc}") from exc
        if arr.ndim != 2 or arr.shape[1] != dim or arr.shape[0] == 0:
            raise AssistError(
                f"Bayes: goals must have shape (G, {dim}) with G >= 1, got {arr.shape}"
            )
        if not np.all(np.isfinite(arr)):
            raise AssistError("Bayes: goals must be finite")
        names = list(names) if not isinstance(names, str) else [names]
        if len(names) != len(arr):
            raise AssistError(f"Bayes: {len(arr)} goals but {len(names)} names ({names})")
        if not all(isinstance(n, str) and n for n in names) or len(set(names)) != len(names):
            raise AssistError(f"Bayes: goal names must be distinct non-empty strings, got {names}")
        cfg = config if config is not None else BayesConfig()
        n_goals = len(arr)
        if cfg.prior is not None and len(cfg.prior) != n_goals:
            raise AssistError(
                f"BayesConfig.prior has {len(cfg.prior)} weights for {n_goals} goals ({names})"
            )
        c0 = cfg.confidence_zero if cfg.confidence_zero is not None else 1.0 / n_goals
        if not cfg.confidence_full > c0:
            raise AssistError(
                f"BayesConfig.confidence_full must exceed the confidence where beta starts "
                f"({c0:g} = 1/G for {n_goals} goals unless confidence_zero is set), "
                f"got {cfg.confidence_full}"
            )
        arr.setflags(write=False)
        self._kin = kinematics
        self._goals = arr
        self._names = tuple(names)
        self._config = cfg
        self._c0 = c0
        self._slope = cfg.beta_max / (cfg.confidence_full - c0)
        prior = np.ones(n_goals) if cfg.prior is None else np.array(cfg.prior)
        self._log_prior = np.log(prior / prior.sum())
        self.reset()

    # -- read-only views -------------------------------------------------------------

    @property
    def goals(self) -> np.ndarray:
        """Goal points (G, 3) [m] or configurations (G, 7) [rad] (read-only)."""
        return self._goals

    @property
    def goal_names(self) -> tuple[str, ...]:
        """Goal names, in the order of :attr:`goals`."""
        return self._names

    @property
    def config(self) -> BayesConfig:
        """The settings in use."""
        return self._config

    @property
    def posterior(self) -> np.ndarray:
        """Goal posterior (G,) after the last step (the prior before the first)."""
        return np.exp(self._log_post)

    @property
    def most_likely(self) -> str:
        """Name of the goal with the highest posterior (first one on ties)."""
        return self._names[int(np.argmax(self._log_post))]

    @property
    def confidence(self) -> float:
        """Largest posterior probability after the last step."""
        return float(np.exp(self._log_post.max()))

    @property
    def path_cost(self) -> float:
        """Length of this trial's path so far [m] ([rad] in joint space)."""
        return self._path_cost

    @property
    def steps(self) -> int:
        """Number of :meth:`act` calls since the last :meth:`reset`."""
        return self._steps

    # -- the assistant ---------------------------------------------------------------

    def reset(self) -> None:
        """Forget the trial: the next :meth:`act` sets the start configuration."""
        self._q0: np.ndarray | None = None
        self._q_prev: np.ndarray | None = None
        self._v0 = np.zeros(len(self._goals))
        self._path_cost = 0.0
        self._steps = 0
        self._log_post = self._log_prior.copy()
        self._log_evidence = np.zeros(len(self._goals))

    def act(self, q: np.ndarray, a_h: np.ndarray) -> tuple[np.ndarray, float]:
        """Update the goal posterior and propose a straight motion to the likeliest goal.

        Args:
            q: Joint positions (7,) [rad].
            a_h: The human's command (7,) [rad/s]; zero when idle.

        Returns:
            ``a_R`` (7,) [rad/s] and ``beta`` in [0, beta_max].
        """
        q = _vector("q", q)
        a_h = _vector("a_h", a_h)
        cfg = self._config
        kin = self._kin
        x = kin.position(q) if kin is not None else q
        if self._q0 is None or self._q_prev is None:
            self._q0 = x
            self._v0 = np.linalg.norm(self._goals - x, axis=1)
        else:
            self._path_cost += float(np.linalg.norm(x - self._q_prev))
        self._q_prev = x
        self._steps += 1

        to_goals = self._goals - x
        v = np.linalg.norm(to_goals, axis=1)
        if kin is not None and cfg.evidence == "command":
            if np.any(a_h != 0.0):
                # max-ent likelihood of the command: lam * (its progress towards each goal)
                u = kin.velocity(q, a_h)
                heading = to_goals / np.maximum(v, 1e-9)[:, None]
                self._log_evidence += cfg.rationality * cfg.dt * (heading @ u)
            logits = self._log_evidence + self._log_prior
        else:
            # the state's progress: -lam * (C + V_g(x)) + lam * V_g(x0); C drops out
            logits = cfg.rationality * (self._v0 - v) + self._log_prior
        self._log_post = logits - _logsumexp(logits)

        best = int(np.argmax(self._log_post))
        dist = float(v[best])
        step = to_goals[best] * min(cfg.speed / dist, cfg.gain) if dist > 0.0 else 0.0 * x
        a_r = kin.to_joint(q, step) if kin is not None else step

        if self._steps <= cfg.warmup:
            beta = 0.0
        else:
            conf = float(np.exp(self._log_post[best]))
            beta = float(np.clip(self._slope * (conf - self._c0), 0.0, cfg.beta_max))
        return np.asarray(a_r, dtype=float), beta

    def fit(self, interactions: Sequence[Interaction]) -> FitReport:
        """Nothing to learn: the goals are given. Reports how many interactions were offered."""
        return FitReport(interactions=len(interactions))

    # -- persistence -----------------------------------------------------------------

    def metadata(self) -> dict[str, Any]:
        """Kind, goal names, goals (lists of [rad]) and the configuration."""
        cfg = asdict(self._config)
        if cfg["prior"] is not None:
            cfg["prior"] = list(cfg["prior"])
        return {
            "kind": self.name,
            "goal_names": list(self._names),
            "goals": self._goals.tolist(),
            "space": "end_effector" if self._kin is not None else "joint",
            "config": cfg,
        }

    @classmethod
    def load(cls, path: str | Path, kinematics: Kinematics | None = None) -> Bayes:
        """Read an assistant written by :meth:`save` (an end-effector one needs ``kinematics``).

        Raises:
            AssistError: The file is unreadable, not JSON, not a Bayes assistant, or invalid.
        """
        try:
            meta = json.loads(Path(path).read_text())
        except (OSError, ValueError) as exc:
            raise AssistError(f"cannot read assistant file {path}: {exc}") from exc
        if not isinstance(meta, dict):
            raise AssistError(f"{path}: expected a JSON object, got {type(meta).__name__}")
        if meta.get("kind") != cls.name:
            raise AssistError(f"{path} holds a {meta.get('kind')!r} assistant, not {cls.name!r}")
        missing = [k for k in ("goal_names", "goals", "config") if k not in meta]
        if missing:
            raise AssistError(f"{path}: missing {missing} (expected goal_names, goals, config)")
        if not isinstance(meta["config"], dict):
            raise AssistError(f"{path}: config must be an object, got {meta['config']!r}")
        try:
            config = BayesConfig(**meta["config"])
        except TypeError as exc:
            raise AssistError(f"{path}: bad config: {exc}") from exc
        if not isinstance(meta["goal_names"], list):
            raise AssistError(f"{path}: goal_names must be a list, got {meta['goal_names']!r}")
        return cls(meta["goals"], meta["goal_names"], config, kinematics)


def _vector(name: str, x: np.ndarray) -> np.ndarray:
    """``x`` as a finite float (7,) array, or an :class:`AssistError`."""
    try:
        arr = np.array(x, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise AssistError(f"Bayes.act: {name} must be 7 numbers: {exc}") from exc
    if arr.shape != (_DOF,):
        raise AssistError(f"Bayes.act: {name} must have shape (7,), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise AssistError(f"Bayes.act: {name} must be finite, got {arr}")
    return arr


def _logsumexp(x: np.ndarray) -> float:
    """``log(sum(exp(x)))`` without overflow."""
    m = float(x.max())
    return m + math.log(float(np.exp(x - m).sum()))
