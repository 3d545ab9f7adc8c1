"""Reading the learned assistant's checkpoint: its metadata checked, its weights loaded.

:meth:`assist.sari.SariAssistant.save` writes the weights (``.pt``) and the
metadata beside them (``.json``); :func:`read_checkpoint` reads both back and
refuses a file that is missing, corrupt, of another kind or format, or whose
arbitration needs a control period it does not record.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import torch

from assist.errors import AssistError
from assist.history import Normalizer
from assist.sari.config import FORMAT_VERSION, SariConfig


@dataclass(frozen=True)
class SavedAssistant:
    """What a checkpoint holds, checked.

    Attributes:
        config: The assistant's configuration.
        norm: The normalizer of the training data.
        state: The networks' weights by name (``encoder``, ``decoder``, ``discriminator``).
        trained_on: Interactions the last fit saw.
        dt: The control period [s] of the fit data, recorded when the arbitration needs it.
    """

    config: SariConfig
    norm: Normalizer
    state: dict[str, Any]
    trained_on: int
    dt: float | None


def checkpoint_metadata(
    kind: str, config: SariConfig, norm: Normalizer | None, trained_on: int, dt: float | None
) -> dict[str, Any]:
    """Everything needed to rebuild the networks, without the weights.

    The control period is written only when the arbitration needs it (a
    ``start_delay``), so other checkpoints keep their bytes.
    """
    out = {
        "kind": kind,
        "format": FORMAT_VERSION,
        "config": config.to_dict(),
        "normalizer": norm.to_dict() if norm else None,
        "trained_on": trained_on,
        "torch": torch.__version__,
    }
    if config.arbitration.start_delay > 0:
        out["dt"] = dt
    return out


def read_checkpoint(path: str | Path, kind: str) -> SavedAssistant:
    """Read the checkpoint at ``path`` (weights) and its ``.json`` metadata.

    Raises:
        AssistError: If a file is missing or corrupt, or it holds another kind or
            format, or malformed metadata.
    """
    weights, meta_path = Path(path), Path(path).with_suffix(".json")
    try:
        meta = json.loads(meta_path.read_text())
    except (OSError, ValueError) as exc:
        raise AssistError(f"cannot read checkpoint metadata {meta_path}: {exc}") from exc
    if meta.get("kind") != kind or meta.get("format") != FORMAT_VERSION:
        raise AssistError(
            f"{meta_path}: a {meta.get('kind')!r} checkpoint of format {meta.get('format')}, "
            f"expected {kind!r} format {FORMAT_VERSION}"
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
    dt = meta.get("dt")
    if config.arbitration.start_delay > 0 and not isinstance(dt, float):
        raise AssistError(f"{meta_path}: a start delay needs the control period 'dt'")
    return SavedAssistant(config, norm, state, int(meta.get("trained_on", 0)), dt)
