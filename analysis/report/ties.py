"""Why paired efforts tie: exact ties counted in the run, and the probe that makes them.

A simulated participant (``study.people.simulated``) pushes the joystick for
``probe_after`` seconds, then lets go to watch the robot; when the robot goes
the right way they keep watching, otherwise they push again and wait longer
before the next probe (``probe_backoff`` times as long, at most ``probe_max``).
An assistant that does the rest after the first probe leaves the same input
time in every such trial, whichever assistant it is, so two conditions'
participant means are often exactly equal. The report counts those ties and
says where they come from, so that a reader does not take them for a bug.
"""

from __future__ import annotations

import html
from itertools import combinations

import numpy as np
import pandas as pd

from analysis.load import Run

COMMON_SHOWN = 3
"""How many of the most frequent input times the note lists."""


def paired_ties(trials: pd.DataFrame) -> tuple[int, int]:
    """Exactly equal paired means: (ties, pairs) over participants, phases, condition pairs.

    Args:
        trials: Trials with ``participant``, ``phase``, ``condition`` and ``effort``.

    Returns:
        How many (participant, phase, two conditions) pairs of mean efforts are
        exactly equal, and how many pairs there are.
    """
    means = trials.groupby(["phase", "participant", "condition"])["effort"].mean()
    ties = pairs = 0
    for _, by_phase in means.groupby(level="phase"):
        table = by_phase.droplevel("phase").unstack("condition")
        for a, b in combinations(table.columns, 2):
            both = table[[a, b]].dropna()
            pairs += len(both)
            ties += int(np.sum(both[a].to_numpy() == both[b].to_numpy()))
    return ties, pairs


def ties_note(run: Run) -> str:
    """The report's paragraph on exact ties (empty when no pair ties)."""
    trials = run.trials
    needed = {"participant", "phase", "condition", "effort", "input_time_s"}
    if trials.empty or not needed <= set(trials.columns):
        return ""
    ties, pairs = paired_ties(trials)
    if ties == 0:
        return ""
    counts = trials["input_time_s"].astype(float).round(6).value_counts().head(COMMON_SHOWN)
    common = ", ".join(f"{value:g} s in {n} trials" for value, n in counts.items())
    simulated = ((run.protocol.get("participants") or {}).get("simulated")) or {}
    if simulated:
        probe = simulated.get("probe_after")
        backoff = simulated.get("probe_backoff")
        why = (
            "The participants are simulated: each pushes the joystick for "
            f"probe_after = {probe} s, then lets go to watch the robot; when the robot then "
            "does the rest, the trial's input time is that one probe whatever the assistant, "
            f"and each later probe waits probe_backoff = {backoff} times longer. Input times "
            "therefore repeat exactly"
        )
    else:
        why = "Input times repeat exactly"
    return (
        '<p class="note"><strong>Why paired efforts tie.</strong> '
        f"{ties} of {pairs} paired means (one participant, one phase, two conditions) are "
        f"exactly equal. {html.escape(why)} (most frequent: {html.escape(common)}). A tie is "
        "a zero difference: a t-test counts it, a Wilcoxon signed-rank test drops it "
        "(scipy's default zero method).</p>"
    )
