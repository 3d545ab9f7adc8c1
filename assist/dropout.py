"""DropoutDAgger (Menda et al. 2017): DAgger that returns control when it is unsure.

:class:`DropoutDAgger` is :class:`assist.dagger.DAgger` with dropout kept on at
run time: each step it draws several action samples, and when their spread (the
policy's own uncertainty) is below a threshold it takes ``beta_max`` of the
control, otherwise it returns control. The threshold is calibrated on the
training data as a quantile of the spread there (by default the 95th
percentile), so the policy trusts itself wherever it is as sure as it was on
95 % of what it was trained on.
"""

from __future__ import annotations

import numpy as np
import torch

from assist.dagger import DAgger, DaggerConfig
from assist.errors import AssistError


class DropoutDAgger(DAgger):
    """DAgger whose arbitration follows the spread of Monte-Carlo dropout samples."""

    name = "dropout"

    def __init__(self, config: DaggerConfig | None = None) -> None:
        super().__init__(config)
        self.spread = float("nan")
        self._gen = torch.Generator().manual_seed(self.config.seed)

    def reset(self) -> None:
        """A new interaction (the dropout sample stream restarts too: trials are reproducible)."""
        super().reset()
        self._gen = torch.Generator().manual_seed(self.config.seed)

    def _spread(self, x: torch.Tensor, gen: torch.Generator) -> torch.Tensor:
        """Mean over joints of the std over dropout samples, per input row."""
        self.policy.train()
        with torch.no_grad(), torch.random.fork_rng(devices=[]):
            torch.manual_seed(int(torch.randint(2**31 - 1, (1,), generator=gen)))
            samples = torch.stack([self.policy(x) for _ in range(self.config.samples)])
        self.policy.eval()
        return samples.std(dim=0).mean(dim=-1)

    def _calibrate(self, x: torch.Tensor, gen: torch.Generator) -> dict[str, float]:
        self.training_spread = self._spread(x, gen).numpy()
        self.threshold = float(np.quantile(self.training_spread, self.config.quantile))
        return {"threshold": self.threshold}

    def set_quantile(self, quantile: float) -> None:
        """Re-calibrate the threshold at another quantile of the last training spread."""
        spread = getattr(self, "training_spread", None)
        if spread is None:
            raise AssistError(
                "set_quantile: fit first (the training spread is not kept in checkpoints)"
            )
        if not 0 < quantile <= 1:
            raise AssistError(f"set_quantile: quantile must be in (0, 1], got {quantile}")
        self.threshold = float(np.quantile(spread, quantile))

    def _beta(self, q: np.ndarray, a_h: np.ndarray) -> float:
        if self.inputs < self.config.warmup:
            return 0.0
        x = torch.as_tensor(self._inputs(q), dtype=torch.float32)[None, :]
        self.spread = float(self._spread(x, self._gen)[0])
        return self.config.beta_max if self.spread <= self.threshold else 0.0
