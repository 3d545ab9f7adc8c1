"""The features of a LeRobot export, built from the recording schema (:data:`STEP_FIELDS`).

Every step field of :mod:`analysis.schema` becomes a feature under its own
name (``q``, ``u_h``, ``a_h``, ``a_r``, ``beta``, ``a``, ``a_safe``,
``filter_status``, ``ee``, ``progress``, ``grasped``, ``button``), with the
recorded values unchanged; ``t`` becomes LeRobot's ``timestamp``. Two more
follow LeRobot's naming, so a policy trainer finds what it expects:

- ``observation.state``: the joint positions at the *start* of the step, the
  state the command was chosen in (the trial's ``q_start`` for the first
  frame, the previous step's ``q`` after it). The recorded ``q`` is the state
  *after* the step; pairing it with that step's command would be off by one.
- ``action``: ``a_safe``, the command that reached the arm.

``next.done`` is true on the last frame of an episode. A frame's
``timestamp`` is the start of its step, ``frame_index / fps`` exactly.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

import numpy as np

from analysis.schema import N_JOINTS, STEP_FIELDS, Field, field, vector_columns

INDEX_FEATURES: Mapping[str, str] = MappingProxyType(
    {
        "timestamp": "float32",
        "frame_index": "int64",
        "episode_index": "int64",
        "index": "int64",
        "task_index": "int64",
    }
)
"""The per-frame bookkeeping every LeRobot dataset has, with its dtypes."""

STATE, ACTION, DONE = "observation.state", "action", "next.done"
"""LeRobot's names for the policy's input, its output and the end of an episode."""

TIME_FIELD = "t"
"""The step field that becomes ``timestamp`` rather than a feature of its own."""


@dataclass(frozen=True)
class Feature:
    """One exported feature: its LeRobot description and where its values come from.

    Attributes:
        name: The feature's key in ``info.json`` and the frames' column.
        dtype: LeRobot's dtype string (``float64``, ``bool``, ``int8``...).
        names: A name per component (the recording's column names).
        source: The step field the values come from.
        doc: What the feature is, with its unit.
    """

    name: str
    dtype: str
    names: tuple[str, ...]
    source: str
    doc: str

    @property
    def shape(self) -> tuple[int]:
        """LeRobot's shape: ``(width,)``, ``(1,)`` for a scalar."""
        return (len(self.names),)

    @property
    def columns(self) -> tuple[str, ...]:
        """The step-table columns the values are read from."""
        return field(self.source).columns

    def info(self) -> dict[str, Any]:
        """The feature's entry in ``info.json``."""
        return {"dtype": self.dtype, "shape": list(self.shape), "names": list(self.names)}


def _dtype(f: Field) -> str:
    return np.dtype(f.dtype).name


def _doc(f: Field) -> str:
    return f"{f.doc} [{f.unit}]" if f.unit else f.doc


def _from_field(f: Field) -> Feature:
    return Feature(f.name, _dtype(f), f.columns, f.name, _doc(f))


def step_features() -> tuple[Feature, ...]:
    """The exported features, LeRobot's two first, then one per step field but ``t``."""
    q, a_safe = field("q"), field("a_safe")
    state = Feature(
        STATE,
        _dtype(q),
        vector_columns("q", N_JOINTS),
        "q",
        "joint positions at the start of the step [rad]",
    )
    action = Feature(ACTION, _dtype(a_safe), a_safe.columns, "a_safe", _doc(a_safe))
    recorded = tuple(_from_field(f) for f in STEP_FIELDS if f.name != TIME_FIELD)
    return (state, action, *recorded)


FEATURES: tuple[Feature, ...] = step_features()
"""Every exported feature of the steps, in column order."""

DONE_FEATURE = Feature(DONE, "bool", (DONE,), "", "true on the last frame of the episode")
"""The end-of-episode flag (computed, not recorded)."""


def info_features() -> dict[str, dict[str, Any]]:
    """The ``features`` mapping of ``info.json``: the step features, ``next.done``, the indices."""
    out = {f.name: f.info() for f in (*FEATURES, DONE_FEATURE)}
    for name, dtype in INDEX_FEATURES.items():
        out[name] = {"dtype": dtype, "shape": [1], "names": None}
    return out
