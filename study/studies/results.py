"""What a study of studies shows: the verdict table, the smallest n, the figure, the text.

:func:`summarize` turns the journaled records of a plan into the verdict table
(:func:`analysis.power.verdict_table`, Wilson 95 % intervals) and the
smallest-n table (:func:`analysis.power.smallest_n`), and writes them into the
results folder as ``table.csv`` and ``table.json`` with the figure:
``power.png`` (the power curve of a power run) or ``verdict_map.png`` (a
sweep over one or two keys; more keys get the table only). Every file is
written atomically, so a rerun of a finished plan rewrites them identically.

A plan sized by its precision counts at each (point, n) only the studies up
to where that cell stopped (:mod:`study.studies.rounds`); its table adds
``stopped`` (``precision`` or ``cap``) and ``half_width`` (the widest "+-" of
the cell's intervals), and its text says how many studies each cell took.
"""

from __future__ import annotations

import io
import json
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from study.store import atomic_write_bytes, atomic_write_json
from study.studies.plan import StudiesPlan

TARGET = 0.8
"""The target power of the smallest-n rule."""

NESTING_NOTE = (
    "each study ran once with max(n) participants and was analysed on its first n: "
    "the curve's points share participants (common random numbers)"
)
"""What the output says about the nested design."""

ROUNDS_NOTE = (
    "each study ran once with the largest n still open and was analysed on its first n "
    "at every open n: the curve's points share participants (common random numbers)"
)
"""The same of a plan sized by its precision."""


@dataclass(frozen=True)
class Summary:
    """The tables of a plan's records and the files written.

    Attributes:
        table: The verdict table.
        needs: The smallest n reaching :data:`TARGET` per point and hypothesis.
        files: The files written (tables, figure).
        note: Why there is no figure, or "".
        paired: A sweep's points against its reference point, study by study
            (:func:`analysis.power.paired.paired_table`; empty for a power run).
    """

    table: pd.DataFrame
    needs: pd.DataFrame
    files: tuple[Path, ...]
    note: str = ""
    paired: pd.DataFrame | None = None


def _figure(plan: StudiesPlan, table: pd.DataFrame, out: Path) -> tuple[Path | None, str]:
    from analysis.figures import figure_png, power_curve_figure, verdict_map_figure

    keys = plan.keys
    per = "n" if plan.kind == "power" else "grid point"
    count = (
        f"{plan.studies}"
        if plan.precision is None
        else f"up to {plan.studies} (to +-{plan.precision:g})"
    )
    title = f"{Path(plan.source).name}: {count} simulated studies per {per}, seed {plan.seed}"
    if plan.kind == "power" or not keys:
        fig, name = power_curve_figure(table, TARGET, title=title), "power.png"
    elif len(keys) <= 2:
        fig, name = verdict_map_figure(table, keys, title=title), "verdict_map.png"
    else:
        return None, f"{len(keys)} varied keys: the verdict map draws at most 2 (see the table)"
    path = out / name
    atomic_write_bytes(path, figure_png(fig, dpi=120))
    return path, ""


def _paired_figure(plan: StudiesPlan, paired: pd.DataFrame, out: Path) -> Path:
    from analysis.figures import figure_png, paired_power_figure

    names = {i: ", ".join(label.values()) or f"point {i}" for i, label in plan.labels().items()}
    reference = names.get(int(paired["reference"].iloc[0]), "the reference")
    title = f"{Path(plan.source).name}: each setting against {reference}, on the same study seeds"
    path = out / "paired.png"
    atomic_write_bytes(path, figure_png(paired_power_figure(paired, names, title), dpi=120))
    return path


def summarize(
    plan: StudiesPlan,
    records: Sequence[dict[str, Any]],
    out: str | Path,
    figure: bool = True,
    reference: int = 0,
    prefixes: bool = False,
) -> Summary:
    """The tables of ``records``, written into the results folder ``out`` with the figure.

    With ``prefixes`` (a report of a run still open), an open cell of a plan sized
    by its precision counts every study of its whole prefix, not only up to its
    last round end (:func:`analysis.power.precision.with_prefixes`).

    A sweep of two or more points also gets ``paired.csv``: every point's
    P(supported) against point ``reference``'s on the study seeds both ran.

    Raises:
        analysis.power.SimulatedPowerError: For no records or a malformed one, or
            a reference point that is not in the plan.
    """
    from analysis.power import SimulatedPowerError, smallest_n, verdict_table
    from analysis.power.paired import paired_table

    if plan.kind == "sweep" and not 0 <= reference < len(plan.points):
        raise SimulatedPowerError(
            f"reference point {reference} is not in the sweep (points 0..{len(plan.points) - 1})"
        )

    out = Path(out)
    stops = None
    if plan.precision is not None:
        from analysis.power.precision import counted, with_prefixes
        from study.studies.rounds import stops_of

        stops = stops_of(plan, list(records))
        if prefixes:
            stops = with_prefixes(records, stops)
        records = counted(records, stops)
    table = verdict_table(records, labels=plan.labels() if plan.keys else None)
    if stops is not None:
        cells = list(zip(table["point"], table["n"], strict=True))
        table["stopped"] = [stops[int(p), int(n)].reason or "open" for p, n in cells]
        table["half_width"] = [stops[int(p), int(n)].widest for p, n in cells]
    needs = smallest_n(table, TARGET)
    csv = io.StringIO()
    table.to_csv(csv, index=False, float_format="%.4f")
    atomic_write_bytes(out / "table.csv", csv.getvalue().encode())
    document = {
        "kind": plan.kind,
        "protocol": plan.source,
        "studies": plan.studies,
        "seed": plan.seed,
        "ns": list(plan.ns),
        "points": [dict(p) for p in plan.points],
        **(
            {}
            if plan.precision is None
            else {"precision": plan.precision, "round": plan.batch, "max_studies": plan.studies}
        ),
        "interval": "Wilson 95 %",
        "target": TARGET,
        "nesting": NESTING_NOTE if plan.precision is None else ROUNDS_NOTE,
        "table": json.loads(table.to_json(orient="records")),
        "smallest_n": json.loads(needs.to_json(orient="records")),
    }
    files = [out / "table.csv", out / "table.json"]
    paired = None
    if plan.kind == "sweep" and len(plan.points) > 1:
        paired = paired_table(records, reference)
        text = io.StringIO()
        paired.to_csv(text, index=False, float_format="%.4f")
        atomic_write_bytes(out / "paired.csv", text.getvalue().encode())
        document["paired"] = {
            "reference": reference,
            "interval": "Tango 95 % score interval (paired)",
            "test": "McNemar exact, Holm over the table",
            "table": json.loads(paired.to_json(orient="records")),
        }
        files.append(out / "paired.csv")
    atomic_write_json(out / "table.json", document)
    note = ""
    if figure:
        path, note = _figure(plan, table, out)
        if path is not None:
            files.append(path)
        if paired is not None and len(paired):
            files.append(_paired_figure(plan, paired, out))
    return Summary(table, needs, tuple(files), note, paired)


def _reached(n: int | None, row: pd.Series) -> str:
    return f"from n = {n}" if n is not None else f"not reached up to n = {row['n_max']}"


def _sizes(plan: StudiesPlan, table: pd.DataFrame) -> list[str]:
    """How many studies each (point, n) took, and why it stopped."""
    lines = [
        f"precision: studies added in rounds of {plan.batch} until every interval at a point "
        f"and n is at most +-{plan.precision:g} (half the Wilson 95 % interval's width), "
        f"or {plan.studies} studies"
    ]
    for _, rows in table.groupby(["point", "n"], sort=True):
        first = rows.iloc[0]
        point, n = int(first["point"]), int(first["n"])
        why = {
            "precision": f"every interval within +-{first['half_width']:.3f}",
            "cap": f"the cap; widest +-{first['half_width']:.3f}",
        }.get(first["stopped"], f"open: widest +-{first['half_width']:.3f} so far")
        where = f"point {point}, " if plan.keys else ""
        lines.append(f"  {where}n = {n:>3}: {int(first['studies'])} studies ({why})")
    return lines


def _paired_lines(paired: pd.DataFrame) -> list[str]:
    """Each point against the reference, on the studies both ran."""
    reference = int(paired["reference"].iloc[0])
    lines = [f"against point {reference}, study by study (the same seeds at both points):"]
    for _, r in paired.iterrows():
        lines.append(
            f"  point {int(r['point'])} n = {int(r['n']):>3} {r['hypothesis']:>7}: "
            f"{r['difference']:+.2f} [{r['ci_low']:+.2f}, {r['ci_high']:+.2f}] "
            f"({int(r['only_point'])} only here, {int(r['only_reference'])} only there, "
            f"of {int(r['studies'])}; McNemar p = {r['p']:.3f}, Holm {r['p_holm']:.3f})"
        )
    lines.append("  intervals: Tango's 95 % score interval for paired proportions")
    return lines


def render_text(plan: StudiesPlan, summary: Summary) -> str:
    """The tables in words, as the commands print them."""
    table, keys = summary.table, plan.keys
    lines = []
    for point, rows in table.groupby("point", sort=True):
        if keys:
            label = ", ".join(f"{k}={rows[k].iloc[0]}" for k in keys)
            lines.append(f"point {point}: {label}")
        for _, r in rows.iterrows():
            counts = ", ".join(
                f"{int(r[c])} {c.replace('_', ' ')}"
                for c in ("supported", "not_supported", "not_evaluable", "not_evidence")
                if r[c]
            )
            lines.append(
                f"  n = {int(r['n']):>3} {r['hypothesis']:>7}: P(supported) = "
                f"{r['p_supported']:.2f} [{r['ci_low']:.2f}, {r['ci_high']:.2f}] "
                f"({counts} of {int(r['studies'])})"
            )
        if plan.kind == "power":
            for _, r in summary.needs[summary.needs["point"] == point].iterrows():
                lines.append(
                    f"  {r['hypothesis']:>7}: {TARGET:.0%} power {_reached(r['n_target'], r)} "
                    f"(by the interval's lower bound: {_reached(r['n_target_low'], r)})"
                )
    if plan.precision is not None:
        lines.extend(_sizes(plan, table))
    if plan.kind == "power" and len(plan.ns) > 1:
        lines.append(f"note: {NESTING_NOTE if plan.precision is None else ROUNDS_NOTE}")
    if plan.kind == "sweep":
        lines.append(
            "note: every point ran the same study seeds (common random numbers across points)"
        )
    if summary.paired is not None and len(summary.paired):
        lines.extend(_paired_lines(summary.paired))
    lines.append("intervals: Wilson 95 %; not evaluable and not evidence count as not supported")
    if summary.note:
        lines.append(f"figure: {summary.note}")
    lines.extend(f"wrote {path}" for path in summary.files)
    return "\n".join(lines)
