"""The recovery's report: the markdown tables and the true-vs-recovered figure."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd


def figure(table: pd.DataFrame, path: Path) -> None:
    """True vs. recovered with the 95 % intervals, one panel per parameter."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    params = [p for p in dict.fromkeys(table["parameter"]) if not str(p).startswith("style:")]
    cols = 4
    rows = int(np.ceil(len(params) / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 3.0 * rows), squeeze=False)
    for ax, param in zip(axes.flat, params, strict=False):
        sub = table[table["parameter"] == param]
        for ident, color in ((True, "tab:blue"), (False, "0.65")):
            part = sub[sub["identifiable"] == ident]
            if part.empty:
                continue
            x, y = part["truth"].astype(float), part["estimate"].astype(float)
            err = np.vstack([y - part["low"].astype(float), part["high"].astype(float) - y])
            ax.errorbar(
                x,
                y,
                yerr=np.clip(err, 0, None),
                fmt="o",
                ms=3,
                color=color,
                lw=0.8,
                label="identified" if ident else "not identifiable",
            )
        lo = float(min(sub["truth"].min(), sub["estimate"].min()))
        hi = float(max(sub["truth"].max(), sub["estimate"].max()))
        ax.plot([lo, hi], [lo, hi], "k--", lw=0.7)
        ax.set_title(param, fontsize=9)
        ax.set_xlabel("true", fontsize=8)
        ax.set_ylabel("recovered (95 % interval)", fontsize=8)
        ax.tick_params(labelsize=7)
    for ax in list(axes.flat)[len(params) :]:
        ax.axis("off")
    axes.flat[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def markdown(summary: pd.DataFrame, table: pd.DataFrame, seed: int | None = None) -> str:
    """The recovery's tables: the coverage test per parameter, and why some were not identified."""
    lines = [
        f"Parameter recovery{'' if seed is None else f', seed {seed}'}: "
        f"{table['participant'].nunique()} simulated participants. Identified or not is "
        "decided per participant by the fit's rule (see each note), never by coverage.",
        "",
        "| parameter | participants | identified | covered | coverage | 95 % CI (Clopper-Pearson)"
        " | p (coverage < 0.95) | verdict | median abs error |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in summary.to_dict(orient="records"):
        coverage, error = float(r["coverage"]), float(r["median_abs_error"])
        if np.isnan(coverage):
            cov = ci = p = "n/a"
        else:
            cov = f"{coverage:.2f}"
            ci = f"[{float(r['ci_low']):.2f}, {float(r['ci_high']):.2f}]"
            p = f"{float(r['p_below']):.3g}"
        err = "" if np.isnan(error) else f"{error:.3g}"
        lines.append(
            f"| {r['parameter']} | {r['participants']} | {r['identified']} | {r['covered']} "
            f"| {cov} | {ci} | {p} | {r['verdict']} | {err} |"
        )
    lines += ["", "| parameter | not identified | why (participants) |", "|---|---|---|"]
    numeric = table[~table["parameter"].astype(str).str.startswith("style:")]
    for param, rows in numeric.groupby("parameter", sort=False):
        out = rows[~rows["identifiable"].astype(bool)]
        if out.empty:
            continue
        why = out["note"].fillna("").astype(str).str.split(";").str[0].value_counts()
        text = "; ".join(f"{k or 'n/a'} ({v})" for k, v in why.items())
        lines.append(f"| {param} | {len(out)} | {text} |")
    return "\n".join(lines) + "\n"
