"""Profile-likelihood intervals: one coordinate fixed on a grid, the others re-maximized.

A Wald interval reads the curvature at the maximum; where the likelihood has
a kink (the motor model's ``min(cruise, gain * distance)``: a step changes
regime as the gain moves) or is flat on one side (no step near the goal, so
every gain above a bound explains the data), that curvature says nothing about
how far the likelihood stays high. The profile does: for each value of the
coordinate the other coordinates are fitted again, and the 95 % interval is
the set where the profile log-likelihood is within ``chi2_1(0.95) / 2`` of its
maximum (Wilks).

:func:`profile_interval` searches a coarse grid over the whole range first,
then bisects for each end between the last grid point inside and the first
outside, so an interval is found both when it is narrow and when it reaches the
range's end (the profile is then *open* there). A discrete nuisance (the motor
model's reaction lag) is profiled out by :func:`union`: the intervals at each
of its values, all cut at the overall maximum, joined.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from scipy import optimize, stats

CHI2_HALF = 0.5 * float(stats.chi2.ppf(0.95, 1))
"""Drop of the log-likelihood that bounds a 95 % profile interval."""


@dataclass(frozen=True)
class Profile:
    """The profile of one coordinate.

    Attributes:
        best: The coordinate's value at the highest likelihood found.
        best_x: The full parameter vector there.
        loglik: The highest log-likelihood found (at least the start's).
        low: Lower end of the 95 % interval (in the coordinate's units).
        high: Upper end of the 95 % interval.
        open_low: The profile is still within the threshold at the range's lower end.
        open_high: The profile is still within the threshold at the range's upper end.
    """

    best: float
    best_x: np.ndarray
    loglik: float
    low: float
    high: float
    open_low: bool
    open_high: bool


def _refit(
    nll: Callable[[np.ndarray], float],
    start: np.ndarray,
    i: int,
    value: float,
    bounds: Sequence[tuple[float, float]],
) -> tuple[np.ndarray, float]:
    others = [j for j in range(len(start)) if j != i]

    def sub(y: np.ndarray) -> float:
        x = start.copy()
        x[others] = y
        x[i] = value
        return nll(x)

    res = optimize.minimize(
        sub, start[others], method="L-BFGS-B", bounds=[bounds[j] for j in others]
    )
    x = start.copy()
    x[others] = res.x
    x[i] = value
    return x, -float(res.fun)


def _scan(
    nll: Callable[[np.ndarray], float],
    x: np.ndarray,
    i: int,
    grid: np.ndarray,
    bounds: Sequence[tuple[float, float]],
) -> tuple[np.ndarray, list[np.ndarray]]:
    """Profile log-likelihood on ``grid``, warm-started outward from the grid point nearest x[i]."""
    ll = np.full(len(grid), -np.inf)
    xs: list[np.ndarray] = [x] * len(grid)
    mid = int(np.argmin(np.abs(grid - x[i])))
    for order in (range(mid, len(grid)), range(mid - 1, -1, -1)):
        start = x.copy()
        for k in order:
            xs[k], ll[k] = _refit(nll, start, i, float(grid[k]), bounds)
            start = xs[k]
    return ll, xs


def _bisect(
    nll: Callable[[np.ndarray], float],
    inside: tuple[float, np.ndarray],
    outside: float,
    i: int,
    cut: float,
    bounds: Sequence[tuple[float, float]],
    steps: int,
) -> float:
    """The crossing of ``cut`` between an inside value (with its fit) and an outside one."""
    a, xa = inside
    b = outside
    for _ in range(steps):
        mid = 0.5 * (a + b)
        xm, ll = _refit(nll, xa, i, mid, bounds)
        if ll >= cut:
            a, xa = mid, xm
        else:
            b = mid
    return 0.5 * (a + b)


def profile_interval(
    nll: Callable[[np.ndarray], float],
    x: np.ndarray,
    i: int,
    bounds: Sequence[tuple[float, float]],
    *,
    coarse: int = 17,
    steps: int = 14,
    top: float | None = None,
) -> Profile:
    """The 95 % profile interval of coordinate ``i`` of a negative log-likelihood.

    Args:
        nll: Negative log-likelihood of the full vector.
        x: The maximum-likelihood vector (the start of every refit).
        i: The coordinate profiled.
        bounds: Bounds of every coordinate (the profile's range is ``bounds[i]``).
        coarse: Grid points over the whole range.
        steps: Bisection steps for each end (the end is found to ``2**-steps`` of a grid step).
        top: A higher maximum found elsewhere (another value of a discrete nuisance):
            the threshold is taken from it; if this profile never reaches it, the
            interval is empty (``low`` and ``high`` are NaN).

    Returns:
        The profile (if it finds a higher likelihood than at ``x``, its maximum moves there).
    """
    lo, hi = bounds[i]
    x = np.asarray(x, dtype=float)
    grid = np.union1d(np.linspace(lo, hi, coarse), [float(np.clip(x[i], lo, hi))])
    ll, xs = _scan(nll, x, i, grid, bounds)
    k = int(np.argmax(ll))
    best_x = xs[k] if ll[k] > -nll(x) else x
    own = max(float(ll[k]), -nll(x))
    top = own if top is None else max(own, top)
    cut = top - CHI2_HALF
    if own < cut:
        nan = float("nan")
        return Profile(float(best_x[i]), best_x, own, nan, nan, False, False)
    ends: list[tuple[float, bool]] = []
    for side in (-1, 1):
        j = k
        while 0 <= j + side < len(grid) and ll[j + side] >= cut:
            j += side
        if not 0 <= j + side < len(grid):
            ends.append((float(grid[j]), True))
            continue
        start = (float(grid[j]), xs[j]) if j != k else (float(best_x[i]), best_x)
        ends.append((_bisect(nll, start, float(grid[j + side]), i, cut, bounds, steps), False))
    (low, open_low), (high, open_high) = ends
    return Profile(float(best_x[i]), best_x, own, low, high, open_low, open_high)


def union(main: Profile, others: Sequence[Profile]) -> Profile:
    """``main`` with its interval joined with the non-empty intervals of ``others``."""
    parts = [p for p in (main, *others) if np.isfinite(p.low)]
    return Profile(
        main.best,
        main.best_x,
        main.loglik,
        min(p.low for p in parts),
        max(p.high for p in parts),
        any(p.open_low for p in parts),
        any(p.open_high for p in parts),
    )
