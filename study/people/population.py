"""A population fitted over calibrated people, and new simulated participants drawn from it.

Per parameter, the people whose calibration identified it give its
distribution: a normal with their mean and standard deviation (one person:
that person's value), clipped to the parameter's range (:data:`BOUNDS`, the
parameter table's clip ranges). A
parameter no one's data identified keeps the base config's value. Each task's
style is drawn with the frequencies the people used it. Every draw comes from
the generator it is given, in a fixed order, so a seed gives one participant.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from study.people.config import SimulatedConfig
from study.people.files import identified
from study.people.table import STYLES, clip_ranges

BOUNDS: dict[str, tuple[float, float]] = clip_ranges()
"""Range each drawn parameter is clipped to (a motor parameter's clip range, a rule
parameter's search range)."""


@dataclass(frozen=True)
class Population:
    """Parameter distributions over calibrated people.

    Attributes:
        values: Per parameter, the identified values over the people.
        styles: Per task, how many people used each style.
        people: Number of people.
    """

    values: dict[str, list[float]]
    styles: dict[str, dict[str, int]]
    people: int

    def draw(self, rng: np.random.Generator, base: SimulatedConfig) -> SimulatedConfig:
        """A new participant: ``base`` with every fitted parameter drawn from ``rng``."""
        drawn: dict[str, Any] = {}
        for name in sorted(self.values):
            vals = np.asarray(self.values[name], dtype=float)
            sd = float(np.std(vals, ddof=1)) if len(vals) > 1 else 0.0
            lo, hi = BOUNDS.get(name, (-np.inf, np.inf))
            drawn[name] = float(np.clip(rng.normal(float(np.mean(vals)), sd), lo, hi))
        if "impatience" in drawn and 0.0 < drawn["impatience"] < 1.0:
            drawn["impatience"] = 0.0 if drawn["impatience"] < 0.5 else 1.0
        after = drawn.get("probe_after", base.probe_after)
        drawn["probe_max"] = max(drawn.get("probe_max", base.probe_max), after)
        styles = dict(base.styles)
        for task in sorted(self.styles):
            counts = self.styles[task]
            names = [s for s in STYLES if counts.get(s, 0) > 0]
            p = np.array([counts[s] for s in names], dtype=float)
            styles[task] = names[int(rng.choice(len(names), p=p / p.sum()))]
        return replace(base, styles=styles, **drawn)


def fit_population(docs: Sequence[dict[str, Any]]) -> Population:
    """The population of calibration documents (:func:`~study.people.files.read_calibration`)."""
    values: dict[str, list[float]] = {}
    styles: dict[str, dict[str, int]] = {}
    for doc in docs:
        for name, value in identified(doc).items():
            values.setdefault(name, []).append(value)
        for task, style in dict(doc.get("styles", {})).items():
            counts = styles.setdefault(str(task), {})
            counts[str(style)] = counts.get(str(style), 0) + 1
    return Population(values, styles, len(docs))
