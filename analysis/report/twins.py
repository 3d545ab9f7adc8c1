"""Agreement: the people of a run next to their simulated twins in the same protocol.

``sari report RUN --twins TWIN_RUN`` adds this section: TWIN_RUN is a run of
the people's calibrated twins (``sari calibrate RUN --out DIR``, then
``sari run DIR/twins.yaml``). Per phase and condition, each group's effort
(participant means, then their mean with a 95 % t interval) side by side, and
the paired difference twin minus person (twin ``i`` is the twin of the
``i``-th calibrated person, in the order of the twin run's protocol) with its
95 % t interval: an interval that excludes 0 says the participant model,
even fitted to these people, does not behave like them there.
"""

from __future__ import annotations

import html
from typing import Any

import numpy as np
import pandas as pd
from scipy import stats as sps

from analysis.load import Run

DV = "effort"
"""The measure compared."""


def _ci(values: np.ndarray) -> tuple[float, float, float]:
    """Mean and 95 % t interval (NaN bounds with fewer than two values)."""
    v = values[np.isfinite(values)]
    if len(v) == 0:
        return float("nan"), float("nan"), float("nan")
    mean = float(np.mean(v))
    if len(v) < 2:
        return mean, float("nan"), float("nan")
    half = float(sps.t.ppf(0.975, len(v) - 1) * np.std(v, ddof=1) / np.sqrt(len(v)))
    return mean, mean - half, mean + half


def _means(run: Run) -> pd.DataFrame:
    trials = run.trials[np.isfinite(run.trials[DV].astype(float))]
    return (
        trials.groupby(["phase", "condition", "participant"], sort=False)[DV].mean().reset_index()
    )


def pairing(twins: Run) -> dict[str, str]:
    """Twin pseudonym -> the calibrated person's pseudonym (from the twin run's protocol)."""
    spec = twins.protocol.get("participants", {}).get("simulated", {}) or {}
    people = (spec.get("calibrated") or {}).get("people", [])
    names = [str(p.get("participant")) for p in people]
    if not names:
        return {}
    return {f"S{i + 1:02d}": names[i % len(names)] for i in range(int(spec.get("count", 0)))}


def agreement_table(people: Run, twins: Run) -> pd.DataFrame:
    """Effort per phase and condition: people, twins, and the paired difference, with 95 % CIs."""
    mp, mt = _means(people), _means(twins)
    pair = pairing(twins)
    rows: list[dict[str, Any]] = []
    keys = list(dict.fromkeys(zip(mp["phase"], mp["condition"], strict=True)))
    for phase, cond in keys:
        p = mp[(mp["phase"] == phase) & (mp["condition"] == cond)]
        t = mt[(mt["phase"] == phase) & (mt["condition"] == cond)]
        pm, plo, phi = _ci(p[DV].to_numpy(float))
        tm, tlo, thi = _ci(t[DV].to_numpy(float))
        by_person = dict(zip(p["participant"], p[DV], strict=True))
        diffs = np.array(
            [
                v - by_person[pair[s]]
                for s, v in zip(t["participant"], t[DV], strict=True)
                if s in pair and pair[s] in by_person
            ],
            dtype=float,
        )
        dm, dlo, dhi = _ci(diffs)
        rows.append(
            {
                "phase": phase,
                "condition": cond,
                "people_n": len(p),
                "people": pm,
                "people_low": plo,
                "people_high": phi,
                "twins_n": len(t),
                "twins": tm,
                "twins_low": tlo,
                "twins_high": thi,
                "pairs": len(diffs),
                "difference": dm,
                "difference_low": dlo,
                "difference_high": dhi,
                "agree": bool(np.isfinite(dlo) and dlo <= 0.0 <= dhi),
            }
        )
    return pd.DataFrame(rows)


def agreement_figure(table: pd.DataFrame) -> Any:
    """Grouped bars: people and twins per phase and condition, with 95 % intervals."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    labels = [f"{r.phase}\n{r.condition}" for r in table.itertuples()]
    x = np.arange(len(table))
    fig, ax = plt.subplots(figsize=(max(5.0, 1.1 * len(table) + 2), 3.6))
    for offset, group, color in ((-0.2, "people", "tab:orange"), (0.2, "twins", "tab:blue")):
        mean = table[group].to_numpy(float)
        err = np.vstack(
            [
                mean - table[f"{group}_low"].to_numpy(float),
                table[f"{group}_high"].to_numpy(float) - mean,
            ]
        )
        ax.bar(x + offset, mean, 0.4, color=color, label=group, yerr=np.nan_to_num(err), capsize=3)
    ax.set_xticks(x, labels, fontsize=8)
    ax.set_ylabel("effort (mean, 95 % CI)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def agreement_section(people: Run, twins: Run) -> str:
    """The report's HTML section for ``people`` next to their twins in ``twins``."""
    import base64

    from analysis.figures import figure_png

    table = agreement_table(people, twins)
    png = base64.b64encode(figure_png(agreement_figure(table), 110)).decode("ascii")
    alt = "Effort of the participants and of their calibrated twins"
    image = (
        f'<figure><img src="data:image/png;base64,{png}" alt="{alt}">'
        f"<figcaption>{alt}</figcaption></figure>"
    )
    head = "".join(f"<th>{html.escape(str(c))}</th>" for c in table.columns)
    body = "".join(
        "<tr>" + "".join(f"<td>{_cell(v)}</td>" for v in row) + "</tr>"
        for row in table.itertuples(index=False)
    )
    return (
        "<h2>Agreement: the participants and their simulated twins</h2>"
        f"<p>Twins' run: {html.escape(str(twins.folder))} ({len(twins.participants)} twins of "
        f"{len(people.participants)} participants). Effort per phase and condition "
        "(participant means; mean and 95 % t interval), and the paired difference twin "
        "minus person with its 95 % t interval; <em>agree</em>: the interval holds 0.</p>"
        f"{image}<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"
    )


def _cell(value: Any) -> str:
    if isinstance(value, bool | np.bool_):
        return "yes" if value else "no"
    if isinstance(value, float | np.floating):
        return "–" if not np.isfinite(value) else f"{float(value):.3g}"
    return html.escape(str(value))
