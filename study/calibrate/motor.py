"""The motor parameters by maximum likelihood: noise, speed, gain, reaction delay, style, deadband.

The participant model deflects the joystick by its intended deflection ``w``
(:mod:`study.calibrate.intended`) plus Gaussian noise ``N(0, sigma)`` on each
axis, clipped to [-1, 1]; an input inside the deadband reads as none. On the
active steps of the No Assist trials that gives the likelihood

``sum_interior log N(u; w, sigma) + sum_clipped log P(w + e beyond the clip)``

(censored at the clip). For each reaction lag (a whole number of control
steps, :data:`LAGS`) and each style, ``sigma``, ``speed`` and ``gain`` are fitted
by maximum likelihood (L-BFGS-B); the idle steps between the lag and a trial's
first input add the log-probability that the intended input fell inside the
deadband (at most the smallest active input); the lag is chosen by its profile likelihood
and its 95 % interval is the lags within ``chi2_1(0.95) / 2`` of the best (a lag
that would put input before the reaction time is impossible). Each task's
style is the one with the highest profile likelihood on that task's trials
(its share of the likelihoods is reported as the style's probability). With
the styles and lag fixed, ``sigma``, ``speed`` and ``gain`` are fitted on all
trials together and their intervals are profile-likelihood intervals
(:mod:`study.calibrate.profile`; a Wald interval from the curvature is wrong at the
kink of ``min(cruise, gain * distance)`` and where no step is near enough to the goal
for the gain to matter, so the data only bound it from below). The rule that says a
parameter is not identifiable is :func:`_profiled`'s. The reaction lag is a
nuisance of all three: their intervals join those at every lag inside the
delay's interval (each cut at the overall maximum).

The deadband: an active input is never inside it, so it is at most the
smallest active input; idle steps between active ones that are too short to be
a hand taken off (:func:`~study.calibrate.intended.short_idle`) are inputs that
fell inside it, each with probability ``P(|w + e| < deadband)`` (a noncentral
chi-square). The likelihood grows up to the smallest active input, which is
the estimate; the interval is the profile's. Without such drops the data only
bound it from above, and it is reported as not identifiable.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from functools import partial
from typing import Any

import numpy as np
from scipy import optimize, special, stats

from study.calibrate.estimate import Estimate
from study.calibrate.intended import Geometry, geometry, intended_at, short_idle
from study.calibrate.profile import Profile, profile_interval, union
from study.calibrate.streams import TrialStream
from study.people.config import SimulatedConfig
from study.people.table import STYLES

LAGS = tuple(range(0, 26))
"""Reaction lags tried [control steps]: 0 to 0.5 s at 50 Hz."""

_CHI2_HALF = 0.5 * float(stats.chi2.ppf(0.95, 1))
_BOUNDS = [(np.log(1e-3), np.log(1.0)), (0.05, 1.0), (np.log(0.2), np.log(30.0))]


@dataclass(frozen=True)
class MotorFit:
    """The motor parameters of one participant.

    Attributes:
        estimates: ``sigma``, ``speed``, ``gain``, ``delay``, ``deadband`` by name.
        styles: Style per task.
        style_probability: Per task, each style's share of the profile likelihoods.
        lag: The reaction lag [control steps].
        loglik: Log-likelihood at the estimate.
        n_steps: Active steps used.
        profile: Log-likelihood per lag (None where the lag is impossible).
    """

    estimates: dict[str, Estimate]
    styles: dict[str, str]
    style_probability: dict[str, dict[str, float]]
    lag: int
    loglik: float
    n_steps: int
    profile: list[float | None]

    def config(self, base: SimulatedConfig) -> SimulatedConfig:
        """``base`` with the fitted motor parameters and styles (``base``'s if not identified)."""
        values: dict[str, Any] = {k: e.value for k, e in self.estimates.items()}
        return replace(base, styles=dict(self.styles), **values)


def _negloglik(x: np.ndarray, geo: Geometry) -> float:
    sigma, speed, gain = float(np.exp(x[0])), float(x[1]), float(np.exp(x[2]))
    w = geo.deflection(speed, gain)
    u = geo.u
    upper, lower = u >= 1.0, u <= -1.0
    inner = ~(upper | lower)
    r = (u - w)[inner] / sigma
    ll = -0.5 * float(r @ r) - r.size * (np.log(sigma) + 0.5 * np.log(2 * np.pi))
    ll += float(np.sum(special.log_ndtr((w[upper] - 1.0) / sigma)))
    ll += float(np.sum(special.log_ndtr((-1.0 - w[lower]) / sigma)))
    return -ll


def _nll_of(geo: Geometry, x: np.ndarray) -> float:
    return _negloglik(x, geo)


def _fit(geo: Geometry, start: np.ndarray | None = None) -> tuple[np.ndarray, float]:
    """(x, loglik): x = (log sigma, speed, log gain) at the maximum."""
    x0 = start if start is not None else np.array([np.log(0.1), 0.8, np.log(2.0)])
    res = optimize.minimize(_negloglik, x0, args=(geo,), method="L-BFGS-B", bounds=_BOUNDS)
    return np.asarray(res.x, dtype=float), -float(res.fun)


def _profile(
    streams: Sequence[TrialStream], style_of: dict[str, str], cfg: SimulatedConfig, vmax: float
) -> tuple[
    list[float | None], dict[int, tuple[np.ndarray, Geometry]], dict[tuple[int, int], float]
]:
    """Profile log-likelihood per lag, the fit at each lag, and per (lag, first step - lag)."""
    prof: list[float | None] = []
    fits: dict[int, tuple[np.ndarray, Geometry]] = {}
    classes: dict[tuple[int, int], float] = {}
    start = None
    for lag in LAGS:
        geos = [geometry([s], style_of[s.task], lag, cfg, vmax) for s in streams]
        if any(g is None for g in geos) or not streams:
            prof.append(None)
            continue
        d, r, c, u = (
            np.concatenate([getattr(g, f) for g in geos if g is not None])
            for f in ("direction", "distance", "cruise", "u")
        )
        geo = Geometry(d, r, c, u, vmax)
        x, ll = _fit(geo, start)
        start = x
        for half in (0, 1):
            classes[lag, half] = ll + _late_start(streams, style_of, lag, lag + half, cfg, vmax, x)
        prof.append(max(classes[lag, 0], classes[lag, 1]))
        fits[lag] = (x, geo)
    return prof, fits, classes


def _late_start(
    streams: Sequence[TrialStream],
    style_of: dict[str, str],
    lag: int,
    first_step: int,
    cfg: SimulatedConfig,
    vmax: float,
    x: np.ndarray,
) -> float:
    """Log-likelihood of the idle steps between the first reacting step and each first input.

    Under the model the hand pushes from ``first_step`` on (the first step at or
    after the delay; the lag is the delay rounded to steps, so it is
    ``first_step`` or one less), so those steps fell inside the deadband; it is
    taken at its largest possible value (the smallest active input), which makes
    this an upper bound of their likelihood. Input before ``first_step``: impossible.
    """
    sigma = float(np.exp(x[0]))
    fitted = replace(cfg, speed=float(x[1]), gain=float(np.exp(x[2])))
    smallest = min(
        (float(np.min(np.linalg.norm(s.u[s.active], axis=1))) for s in streams if s.active.any()),
        default=1.0,
    )
    total = 0.0
    for s in streams:
        first = int(np.argmax(s.active)) if s.active.any() else s.n
        if first < first_step:
            return -np.inf
        if first == first_step:
            continue
        w = intended_at(s, style_of[s.task], lag, fitted, vmax, np.arange(first_step, first))
        cdf = stats.ncx2.cdf(smallest**2 / sigma**2, 3, np.sum(w * w, axis=1) / sigma**2)
        total += float(np.sum(np.log(np.maximum(cdf, 1e-300))))
    return total


def _style_of_task(
    streams: Sequence[TrialStream], cfg: SimulatedConfig, vmax: float
) -> tuple[str, dict[str, float]]:
    best: dict[str, float] = {}
    for style in STYLES:
        prof, _, _ = _profile(streams, {s.task: style for s in streams}, cfg, vmax)
        values = [v for v in prof if v is not None]
        best[style] = max(values) if values else -np.inf
    top = max(best.values())
    weights = {k: float(np.exp(v - top)) if np.isfinite(v) else 0.0 for k, v in best.items()}
    total = sum(weights.values()) or 1.0
    prob = {k: w / total for k, w in weights.items()}
    return max(best, key=lambda k: best[k]), prob


MOTOR_RANGES: dict[str, tuple[int, bool, bool, bool]] = {
    "sigma": (0, True, False, True),
    "speed": (1, False, True, False),
    "gain": (2, True, True, True),
}
"""Per parameter: coordinate, fitted in log, and whether the lower / upper end of its
searched range (:data:`_BOUNDS`) is open (the model sets no limit there: a profile
still high at such an end means the data only bound the parameter from one side).
Speed's top is the full deflection and sigma's floor the smallest noise tried."""

WIDE = 0.6
"""Share of the searched range (log range for sigma and gain) above which an interval
says the data do not identify the parameter."""


def _profiles(x: np.ndarray, geo: Geometry) -> dict[str, Profile]:
    """The profile of each of sigma, speed, gain (moved to a higher maximum if one finds it)."""
    profs = {
        k: profile_interval(lambda v: _negloglik(v, geo), x, spec[0], _BOUNDS)
        for k, spec in MOTOR_RANGES.items()
    }
    top = max(profs.values(), key=lambda p: p.loglik)
    if top.loglik > -_negloglik(x, geo) + 1e-6:
        return _profiles(top.best_x, geo)
    return profs


MIN_EVENTS = 30
"""Fewest informative steps for a profile interval to be trusted (Wilks' chi-square is
a large-sample result; for the gain the informative steps are the few near a goal)."""


def informative_steps(x: np.ndarray, geo: Geometry) -> dict[str, int]:
    """Steps that tell each parameter at ``x``.

    All of them for sigma, the cruising ones for speed, and for gain the ones near a
    goal (``gain * distance < cruise``: there the deflection depends on the gain).
    """
    speed, gain = float(x[1]), float(np.exp(x[2]))
    near = gain * geo.distance / geo.max_speed < speed * geo.cruise
    return {"sigma": len(geo.u), "speed": int(np.sum(~near)), "gain": int(np.sum(near))}


def _profiled(name: str, prof: Profile, base: SimulatedConfig, events: int) -> Estimate:
    """A profile-likelihood estimate; the identifiability rule is fixed here, before any result.

    Not identifiable: fewer than :data:`MIN_EVENTS` informative steps
    (:func:`informative_steps`), the profile stays within the 95 % threshold at an
    open end of the searched range (only a one-sided bound), or the interval spans
    more than :data:`WIDE` of the range. Its value is then the base config's, moved
    into the interval (the data rule out what lies outside).
    """
    i, log, open_lo, open_hi = MOTOR_RANGES[name]
    lo, hi = _BOUNDS[i]
    one_sided = (prof.open_low and open_lo) or (prof.open_high and open_hi)
    wide = prof.high - prof.low > WIDE * (hi - lo)

    def back(v: float) -> float:
        return float(np.exp(v)) if log else float(v)

    low, high = back(prof.low), back(prof.high)
    few = events < MIN_EVENTS
    ok = not (one_sided or wide or few)
    if ok:
        return Estimate(name, back(prof.best), low, high, "profile", True, f"{events} steps")
    if one_sided:
        note = f"only bounded {'below' if prof.open_high and open_hi else 'above'} by the data"
    elif wide:
        note = "profile interval spans most of the range"
    else:
        note = f"{events} informative steps (fewer than {MIN_EVENTS})"
    value = float(np.clip(getattr(base, name), low, high))
    return Estimate(name, value, low, high, "profile", False, note)


def _deadband(
    streams: Sequence[TrialStream],
    cfg: SimulatedConfig,
    lag: int,
    vmax: float,
    sigmas: Sequence[float] = (),
) -> Estimate:
    smallest, drops = np.inf, []
    for s in streams:
        active = s.active
        if np.any(active[lag:]):
            smallest = min(smallest, float(np.min(np.linalg.norm(s.u[lag:][active[lag:]], axis=1))))
        steps = np.flatnonzero(short_idle(active, lag))
        if len(steps):
            w = intended_at(s, cfg.style_for(s.task), lag, cfg, vmax, steps)
            drops.append(np.sum(w * w, axis=1))
    if not np.isfinite(smallest):
        return Estimate("deadband", cfg.deadband, 0.0, 1.0, "bound", False, "no active input")
    if not drops or cfg.sigma <= 0:
        return Estimate(
            "deadband",
            min(cfg.deadband, smallest),
            0.0,
            smallest,
            "bound",
            False,
            "no input fell inside it: only bounded above by the smallest active input",
        )
    w2 = np.concatenate(drops)
    grid = np.linspace(smallest / 400, smallest, 400)
    low = smallest
    for sig in sigmas or (cfg.sigma,):  # the noise is a nuisance: the union over its interval
        ll = np.array(
            [
                float(
                    np.sum(
                        np.log(np.maximum(stats.ncx2.cdf((d / sig) ** 2, 3, w2 / sig**2), 1e-300))
                    )
                )
                for d in grid
            ]
        )
        first = int(np.argmax(ll >= ll.max() - _CHI2_HALF))
        low = min(low, float(grid[max(first - 1, 0)]))  # the grid step below: conservative
    return Estimate(
        "deadband", smallest, low, smallest, "profile", True, f"{len(w2)} inputs fell inside it"
    )


def fit_motor(streams: Sequence[TrialStream], base: SimulatedConfig, max_speed: float) -> MotorFit:
    """Fit the motor parameters on ``streams`` (the No Assist trials of one participant).

    Args:
        streams: The trials (No Assist: the arm moves only when the participant pushes).
        base: Where the parameters not fitted here come from (style shapes).
        max_speed: The interface's top speed [m/s].

    Returns:
        The fit.
    """
    tasks = sorted({s.task for s in streams})
    styles, probs = {}, {}
    for task in tasks:
        styles[task], probs[task] = _style_of_task(
            [s for s in streams if s.task == task], base, max_speed
        )
    prof, fits, classes = _profile(streams, styles, base, max_speed)
    best_ll, (lag, half) = max((v, k) for k, v in classes.items())
    x, geo = fits[lag]
    # Several starts at the chosen lag: the likelihood of the gain has kinks.
    for gain in (1.0, 2.0, 4.0, 8.0):
        x2, ll2 = _fit(geo, np.array([x[0], x[1], np.log(gain)]))
        total = ll2 + _late_start(streams, styles, lag, lag + half, base, max_speed, x2)
        if total > best_ll:
            x, best_ll = x2, total
    classes[lag, half] = best_ll
    prof[LAGS.index(lag)] = max(best_ll, prof[LAGS.index(lag)] or -np.inf)
    dt = streams[0].dt
    # A class (lag L, first step L + h) holds the delays in ((L - 0.5 + h/2), L + h/2] steps.
    inside = [lg + 0.5 * h for (lg, h), v in classes.items() if v >= best_ll - _CHI2_HALF]
    delay = Estimate(
        "delay",
        max(0.0, (lag + 0.5 * half - 0.25) * dt),
        max(0.0, (min(inside) - 0.5) * dt),
        max(inside) * dt,
        "profile",
        bool(max(inside) - min(inside) < len(LAGS) // 2),
        "profile likelihood over half control steps (the delay rounded to steps is the lag, "
        "the first step at or after it the first input)",
    )
    profs = _profiles(x, geo)
    for other in sorted({lg for (lg, _), v in classes.items() if v >= best_ll - _CHI2_HALF}):
        if other == lag or other not in fits:  # the lag is a nuisance: join its intervals
            continue
        x_o, geo_o = fits[other]
        late = max(classes.get((other, h), -np.inf) for h in (0, 1)) + _negloglik(x_o, geo_o)
        profs = {
            k: union(
                p,
                [
                    profile_interval(
                        partial(_nll_of, geo_o),
                        x_o,
                        MOTOR_RANGES[k][0],
                        _BOUNDS,
                        top=best_ll - late,
                    )
                ],
            )
            for k, p in profs.items()
        }
    events = informative_steps(profs["gain"].best_x, geo)
    est: dict[str, Estimate] = {k: _profiled(k, p, base, events[k]) for k, p in profs.items()}
    est["delay"] = delay
    fitted = replace(  # the deadband's drops are judged with the fitted noise and path
        base,
        styles=styles,
        sigma=est["sigma"].value,
        speed=est["speed"].value,
        gain=est["gain"].value,
        delay=delay.value,
    )
    sig = est["sigma"]
    est["deadband"] = _deadband(streams, fitted, lag, max_speed, (sig.low, sig.value, sig.high))
    return MotorFit(est, styles, probs, lag, best_ll, len(geo.u), prof)
