"""One participant's calibration: the motor parameters, the rule, the fit's check, as a document.

:func:`calibrate` reads a participant's recorded trials from a run folder,
fits the motor parameters on the No Assist trials
(:func:`~study.calibrate.motor.fit_motor`), then the intervention rule on all
trials in the order they ran (:func:`~study.calibrate.rule.fit_rule`; the
intervals of the rule parameters told only through a motor parameter are
widened by its interval, :func:`~study.calibrate.nuisance.widen`), and checks
the fit against the recorded No Assist trials
(:func:`~study.calibrate.goodness.goodness_of_fit`). The trial-to-trial spreads
(``speed_cv``, ``delay_cv``, ``hesitation``) come from the No Assist trials' own
values with the fitted patience (:mod:`study.calibrate.spread`), the path spread
and practice and fatigue from their via points and the course of their cruise
levels (:mod:`study.calibrate.spread_streams`). The document it returns
is what ``sari calibrate`` writes (:mod:`study.people.files` reads it back).
"""

from __future__ import annotations

from dataclasses import asdict, fields
from pathlib import Path
from typing import Any

from analysis.load import Run, load
from study.calibrate.goodness import goodness_of_fit
from study.calibrate.motor import fit_motor
from study.calibrate.nuisance import widen
from study.calibrate.rule import RANGES, fit_rule
from study.calibrate.spread import STOP_LEVEL, fit_spread, trial_values
from study.calibrate.spread_streams import path_and_course
from study.calibrate.streams import streams_of
from study.errors import UsageError
from study.people.config import SimulatedConfig
from study.people.files import FORMAT
from study.store.provenance import code_revision
from study.trial.teleop import InterfaceConfig


def config_dict(config: SimulatedConfig) -> dict[str, Any]:
    """A participant config as plain JSON-ready values."""
    out = asdict(config)
    out["styles"] = dict(config.styles)
    return out


def _interface(run: Run) -> InterfaceConfig:
    speed = run.protocol.get("interface", {}).get("max_speed")
    return InterfaceConfig() if speed is None else InterfaceConfig(max_speed=float(speed))


def calibrate(
    run: str | Path | Run,
    participant: str,
    *,
    seed: int = 0,
    check: bool = True,
    n_random: int = 160,
) -> dict[str, Any]:
    """Calibrate a simulated participant to one participant's recordings.

    Args:
        run: The run folder, or the loaded run.
        participant: The participant's pseudonym.
        seed: Seed of the rule's search and bootstrap and of the fit check's trials.
        check: Run the goodness-of-fit trials.
        n_random: Random candidates of the rule's search.

    Returns:
        The calibration document (see :data:`FORMAT`).

    Raises:
        UsageError: If the participant has no No Assist trial.
    """
    loaded = run if isinstance(run, Run) else load(run)
    streams = streams_of(loaded, participant)
    noassist = [s for s in streams if s.noassist]
    if not noassist:
        raise UsageError(
            f"{loaded.folder}: participant {participant!r} has no No Assist trial "
            "(the motor parameters are fitted on them)"
        )
    interface = _interface(loaded)
    base = SimulatedConfig()
    motor = fit_motor(noassist, base, interface.max_speed)
    with_motor = motor.config(base)
    rule = fit_rule(streams, with_motor, interface, motor.lag, seed=seed, n_random=n_random)
    fitted = rule.config(with_motor)
    told = widen(rule.estimates, motor.estimates, streams, fitted, interface, RANGES)
    read = {
        s.trial_id: trial_values(s.u, s.dt, s.task, fitted.patience)
        for s in noassist
        if s.active.any()
    }
    # the stop caps the speed before the cautious style slows it: judged on the fitted speed
    at_stop = fitted.speed > STOP_LEVEL
    spread = fit_spread(list(read.values()), noassist[0].dt, at_stop=at_stop)
    spread.update(path_and_course(streams, read, fitted, motor.lag))
    estimates = {**motor.estimates, **told, **spread}
    doc: dict[str, Any] = {
        "format": FORMAT,
        "run": str(loaded.folder),
        "run_protocol_sha256": loaded.meta.get("protocol_sha256"),
        "participant": participant,
        "code_revision": code_revision(),
        "interface": {"max_speed": interface.max_speed},
        "trials": {"noassist": len(noassist), "all": len(streams)},
        "parameters": {k: e.to_dict() for k, e in estimates.items()},
        "styles": dict(motor.styles),
        "style_probability": motor.style_probability,
        "fixed": sorted(
            f.name
            for f in fields(SimulatedConfig)
            if f.name not in estimates and f.name not in ("style", "styles")
        ),
        "config": config_dict(fitted),
        "fit": {
            "motor": {
                "loglik": motor.loglik,
                "active_steps": motor.n_steps,
                "lag": motor.lag,
                "profile": motor.profile,
            },
            "rule": {
                "mismatch_steps": rule.mismatch,
                "hand_off_recorded_replayed": [list(p) for p in rule.hand_off],
                "trial_ids": [s.trial_id for s in streams],
                "candidates": rule.evaluated,
            },
        },
    }
    if check:
        doc["goodness_of_fit"] = goodness_of_fit(
            streams, fitted, interface, loaded.protocol, seed=seed
        )
    return doc
