"""Who takes part, and through what: the participants and interface sections of a protocol.

Simulated participants: ``style`` is the style for tasks not in ``styles``.
With ``style_pool``, each participant's default style is instead drawn from
the pool as ``pool[np.random.default_rng(seed).integers(len(pool))]`` with
that participant's seed (:meth:`SimulatedSpec.config`); ``styles`` still wins
per task. Real participants are listed by pseudonym (:mod:`study.ids`), or
given at session time.

Calibrated participants (``simulated.calibrated``, :class:`CalibratedSpec`):
files written by ``sari calibrate`` (paths relative to the protocol file).
``draw: twins`` makes participant ``i`` the simulated twin of file ``i mod n``;
``draw: population`` draws every participant from the population fitted over
the files (:mod:`study.calibrate.population`) with the participant's seed. A
parameter a file did not identify keeps this section's value. On load the
files' fitted values are copied into ``people``, so a run's recorded protocol
holds them and resumes without the files.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import Field, ValidationInfo, model_serializer, model_validator

from study.calibrate.files import CalibrationFileError, identified, read_calibration, twin_config
from study.calibrate.population import fit_population
from study.errors import StudyError, UsageError
from study.protocol.base import StrictModel, first_duplicate
from study.protocol.errors import Problem, ProtocolError
from study.protocol.names import InputName, Pseudonym, StyleName, TaskName, one_of
from study.trial.participants import SimulatedConfig
from study.trial.teleop import AUTHORS_SPEED, MAPPINGS, InterfaceConfig, interface_config
from study.trial.variation import COURSE, SPREADS

_SIM = SimulatedConfig()
_VARIATION = SPREADS + COURSE  # dropped from a dump at their defaults (off)
_SOURCE = "source"  # the validation context's key of the protocol's file (schema.SOURCE)


class CalibratedSpec(StrictModel):
    """Simulated participants calibrated to recorded people.

    Attributes:
        files: Calibration files (``sari calibrate``), relative to the protocol file.
        draw: ``twins`` (participant i is file i mod n's twin) or ``population``.
        people: Per file, what it identified: ``participant``, ``values``
            (parameter -> value) and ``styles`` (task -> style); filled from the
            files on load when not given.
    """

    files: list[str] = Field(min_length=1)
    draw: Literal["twins", "population"] = "twins"
    people: list[dict[str, Any]] = []

    @model_validator(mode="before")
    @classmethod
    def _read_files(cls, data: Any, info: ValidationInfo) -> Any:
        if (
            not isinstance(data, dict)
            or data.get("people")
            or not isinstance(data.get("files"), list)
        ):
            return data
        source = (info.context or {}).get(_SOURCE, "")
        here = Path(source).parent if source and not str(source).startswith("<") else Path()
        people = []
        for i, name in enumerate(data["files"]):
            if not isinstance(name, str):
                continue
            path = Path(name) if Path(name).is_absolute() else here / name
            try:
                doc = read_calibration(path)
            except CalibrationFileError as exc:
                what = exc.reason if not exc.key else f"{exc.key}: {exc.reason}"
                raise Problem(f"{what} ({path})", "files", i) from None
            styles = {str(k): str(v) for k, v in dict(doc.get("styles", {})).items()}
            people.append(
                {
                    "participant": str(doc["participant"]),
                    "values": identified(doc),
                    "styles": styles,
                }
            )
        return {**data, "people": people}

    def _documents(self) -> list[dict[str, Any]]:
        return [
            {
                "participant": p["participant"],
                "styles": p.get("styles", {}),
                "parameters": {
                    k: {"value": v, "identifiable": True} for k, v in dict(p["values"]).items()
                },
            }
            for p in self.people
        ]

    def config(self, base: SimulatedConfig, index: int, seed: int) -> SimulatedConfig:
        """Participant ``index``'s config (a twin, or a draw with ``seed``) over ``base``."""
        docs = self._documents()
        if self.draw == "twins":
            return twin_config(docs[index % len(docs)], base)
        return fit_population(docs).draw(np.random.default_rng(seed), base)


class InterfaceSpec(StrictModel):
    """The teleoperation interface (see :class:`~study.trial.teleop.InterfaceConfig`).

    Attributes:
        max_speed: End-effector speed at full joystick deflection [m/s] (per axis
            with the authors' mapping; its default there is theirs, 0.1).
        mapping: One of :data:`~study.trial.teleop.MAPPINGS`: ``sari`` (the
            default, left out of the resolved protocol) or ``authors`` (their
            scripts' per-axis mapping, see :func:`~study.trial.teleop.interface_config`).
    """

    bounds_prefix = "interface."

    max_speed: float = Field(default=InterfaceConfig().max_speed, gt=0)
    mapping: Annotated[str, one_of("mapping", MAPPINGS)] = "sari"

    omitted_when_default = ("mapping",)

    @model_validator(mode="before")
    @classmethod
    def _authors_speed(cls, data: Any) -> Any:
        # the authors' mapping moves at their speed unless the protocol says otherwise
        if isinstance(data, dict) and data.get("mapping") == "authors" and "max_speed" not in data:
            return {**data, "max_speed": AUTHORS_SPEED}
        return data

    def config(self) -> InterfaceConfig:
        """The interface config the trial loop uses."""
        if self.mapping == "sari":  # as before the mapping existed
            return InterfaceConfig(max_speed=self.max_speed)
        return interface_config(self.mapping, self.max_speed)


class SimulatedSpec(StrictModel):
    """Simulated participants; the fields after ``style_pool`` are :class:`SimulatedConfig`'s.

    Attributes:
        count: Number of participants.
        style: Style for tasks not listed in ``styles`` (unless drawn from ``style_pool``).
        styles: Style per task.
        style_pool: Styles from which each participant's default style is drawn.
        sigma: Joystick noise per axis [full deflection].
        deadband: Radial deadband [full deflection].
        delay: Reaction delay [s].
        speed: Cruise deflection in (0, 1].
        gain: Approach gain [1/s].
        agree_cos: Smallest cosine of robot vs. wanted motion that counts as agreeing.
        agree_speed: Smallest share of the wanted speed that counts as progress.
        probe_after: Time pushing before letting go to watch the robot [s].
        probe_backoff: Factor on ``probe_after`` after a probe that found no help.
        probe_max: Longest time between probes [s].
        patience: Time the robot may disagree before the participant pushes again [s].
        arc_rise: ``arc`` style: via-point height above the path's higher end [m].
        cautious_speed: ``cautious`` style: factor on the cruise speed.
        cautious_height: ``cautious`` style: height where the descent starts [m].
        trust_rate: Co-adaptation: share of the remaining trust gained per assisted success.
        trust_max: Largest trust, in [0, 1).
        impatience: Slow help is accepted while progress keeps up with this many
            times the participant's own time; 0: accepted until the timeout.
        speed_cv: Trial-to-trial spread of the cruise speed, SD of its log [1], in [0, 0.5].
        delay_cv: Trial-to-trial spread of the reaction delay, SD of its log [1], in [0, 1].
        via_sd: Trial-to-trial SD of the via point's height [m], in [0, 0.1].
        lateral_sd: Trial-to-trial SD of the via point's sideways offset [m], in [0, 0.1].
        hesitation: Mean extra wait before a trial's first input [s], in [0, 3].
        practice_gain: First trial of a task takes ``1 + practice_gain`` times the
            practised time [1], in [0, 2].
        practice_rate: Exponent of the power law of practice [1], in [0, 2].
        fatigue_onset: Trials of the session before fatigue sets in [trials], >= 0.
        fatigue_rate: Added to the time factor per trial after the onset [1/trial], in [0, 0.1].
        The nine are off at their defaults (0; ``practice_rate`` 0.5 matters only with a
        gain): see :mod:`study.trial.variation` and docs/participants.md for the values
        with published reasons.
    """

    bounds_prefix = "participants.simulated."  # rows in study/protocol/bounds.py
    count: int = Field(ge=1)
    style: StyleName = _SIM.style
    styles: dict[TaskName, StyleName] = {}
    style_pool: list[StyleName] | None = Field(default=None, min_length=1)
    sigma: float = Field(default=_SIM.sigma, ge=0)
    deadband: float = Field(default=_SIM.deadband, ge=0, lt=1)
    delay: float = Field(default=_SIM.delay, ge=0)
    speed: float = Field(default=_SIM.speed, gt=0, le=1)
    gain: float = Field(default=_SIM.gain, gt=0)
    agree_cos: float = Field(default=_SIM.agree_cos, ge=-1, le=1)
    agree_speed: float = Field(default=_SIM.agree_speed, ge=0)
    probe_after: float = Field(default=_SIM.probe_after, gt=0)
    probe_backoff: float = Field(default=_SIM.probe_backoff, ge=1)
    probe_max: float = Field(default=_SIM.probe_max, gt=0)
    patience: float = Field(default=_SIM.patience, ge=0)
    arc_rise: float = _SIM.arc_rise
    cautious_speed: float = Field(default=_SIM.cautious_speed, gt=0, le=1)
    cautious_height: float = _SIM.cautious_height
    trust_rate: float = Field(default=_SIM.trust_rate, ge=0, le=1)
    trust_max: float = Field(default=_SIM.trust_max, ge=0, lt=1)
    impatience: float = Field(default=_SIM.impatience, ge=0)
    speed_cv: float = Field(default=_SIM.speed_cv, ge=0, le=0.5)
    delay_cv: float = Field(default=_SIM.delay_cv, ge=0, le=1)
    via_sd: float = Field(default=_SIM.via_sd, ge=0, le=0.1)
    lateral_sd: float = Field(default=_SIM.lateral_sd, ge=0, le=0.1)
    hesitation: float = Field(default=_SIM.hesitation, ge=0, le=3)
    practice_gain: float = Field(default=_SIM.practice_gain, ge=0, le=2)
    practice_rate: float = Field(default=_SIM.practice_rate, ge=0, le=2)
    fatigue_onset: float = Field(default=_SIM.fatigue_onset, ge=0)
    fatigue_rate: float = Field(default=_SIM.fatigue_rate, ge=0, le=0.1)
    calibrated: CalibratedSpec | None = None

    @model_serializer(mode="wrap")
    def _dump(self, handler: Any) -> Any:
        """Without ``calibrated`` when not given, nor a variation setting at its default.

        The spread, practice and fatigue settings are dropped at their defaults (off), so
        protocols hash as before these existed.
        """
        data = handler(self)
        if isinstance(data, dict):
            if data.get("calibrated") is None:
                data.pop("calibrated", None)
            for name in _VARIATION:
                if name in data and data[name] == getattr(_SIM, name):
                    data.pop(name)
        return data

    @model_validator(mode="after")
    def _consistent(self) -> SimulatedSpec:
        if self.probe_max < self.probe_after:
            raise Problem(
                f"must be >= probe_after ({self.probe_after}), got {self.probe_max}", "probe_max"
            )
        try:
            self._build(self.style)
        except StudyError as exc:
            raise Problem(str(exc)) from None
        return self

    def _build(self, style: str) -> SimulatedConfig:
        params = self.model_dump(exclude={"count", "style", "styles", "style_pool", "calibrated"})
        return SimulatedConfig(style=style, styles=dict(self.styles), **params)

    def config(self, seed: int | None = None, index: int | None = None) -> SimulatedConfig:
        """The participant config of one simulated participant.

        Args:
            seed: The participant's seed; required with ``style_pool``, from
                which it draws the participant's default style, and with a
                calibrated population, from which it draws the participant.
            index: The participant's 0-based index; required with calibrated twins.

        Raises:
            ProtocolError: If :class:`SimulatedConfig` rejects the values.
            UsageError: With ``style_pool`` or calibrated participants but no seed or index.
        """
        style = self.style
        if self.style_pool:
            if seed is None:
                raise UsageError("participants.simulated.style_pool: pass the participant's seed")
            style = self.style_pool[int(np.random.default_rng(seed).integers(len(self.style_pool)))]
        try:
            base = self._build(style)
            if self.calibrated is None:
                return base
            if seed is None or index is None:
                raise UsageError(
                    "participants.simulated.calibrated: pass the participant's seed and index"
                )
            return self.calibrated.config(base, index, seed)
        except UsageError:
            raise
        except StudyError as exc:
            raise ProtocolError(str(exc), path="participants.simulated") from None


class RealSpec(StrictModel):
    """People at an input device.

    Attributes:
        input: ``joystick`` or ``keyboard`` (keys in the PyBullet window).
        ids: Pseudonyms of the expected participants (e.g. ``P07``); empty when
            they are given at session time.
    """

    input: InputName
    ids: list[Pseudonym] = []

    @model_validator(mode="after")
    def _unique(self) -> RealSpec:
        dup = first_duplicate(self.ids)
        if dup is not None:
            raise Problem(f"duplicate participant id {self.ids[dup]!r}", "ids", dup)
        return self


class Participants(StrictModel):
    """Exactly one of ``simulated`` or ``real``."""

    simulated: SimulatedSpec | None = None
    real: RealSpec | None = None

    @model_validator(mode="after")
    def _exactly_one(self) -> Participants:
        if (self.simulated is None) == (self.real is None):
            got = "both" if self.simulated is not None else "neither"
            raise Problem(f"give exactly one of 'simulated' or 'real' (got {got})")
        return self

    @property
    def count(self) -> int:
        """Number of participants (real: the listed ids, 0 if given at session time)."""
        if self.simulated is not None:
            return self.simulated.count
        return len(self.real.ids) if self.real is not None else 0

    def ids(self) -> list[str]:
        """Pseudonyms: ``S01``, ``S02``... for simulated participants, else the listed ids."""
        if self.simulated is not None:
            return [f"S{i + 1:02d}" for i in range(self.simulated.count)]
        return list(self.real.ids) if self.real is not None else []
