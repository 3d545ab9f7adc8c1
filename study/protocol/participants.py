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
the files (:mod:`study.people.population`) with the participant's seed. A
parameter a file did not identify keeps this section's value. On load the
files' fitted values are copied into ``people``, so a run's recorded protocol
holds them and resumes without the files.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import Field, ValidationInfo, model_serializer, model_validator

from study.errors import StudyError, UsageError
from study.people.config import SimulatedConfig
from study.people.files import CalibrationFileError, identified, read_calibration, twin_config
from study.people.population import fit_population
from study.people.table import DEFAULT_STYLE, JOINT_CHECKS, OMITTED_WHEN_DEFAULT, PARAMETERS
from study.protocol.base import StrictModel, first_duplicate
from study.protocol.errors import Problem, ProtocolError
from study.protocol.names import InputName, Pseudonym, StyleName, TaskName, one_of
from study.trial.teleop import AUTHORS_SPEED, MAPPINGS, InterfaceConfig, interface_config

_SOURCE = "source"  # the validation context's key of the protocol's file (schema.SOURCE)


def _field(name: str) -> Any:
    """The schema field of a participant parameter.

    Its default, valid values (as constraints) and meaning are its table row's.
    """
    row = PARAMETERS[name]
    return Field(default=row.default, description=row.meaning, **row.valid.constraints())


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

    Each numeric field is a row of the parameter table
    (:data:`study.people.table.PARAMETERS`: its default, its valid values as the
    field's constraints, its unit and meaning); this class only names it. The
    spread, practice and fatigue settings (:data:`~study.people.table.OMITTED_WHEN_DEFAULT`)
    are off at their defaults: see :mod:`study.people.variation` and
    docs/participants.md for the values with published reasons.

    Attributes:
        count: Number of participants.
        style: Style for tasks not listed in ``styles`` (unless drawn from ``style_pool``).
        styles: Style per task.
        style_pool: Styles from which each participant's default style is drawn.
        calibrated: Participants calibrated to recorded people (:class:`CalibratedSpec`).
    """

    bounds_prefix = "participants.simulated."  # rows in study/protocol/bounds.py
    count: int = Field(ge=1)
    style: StyleName = DEFAULT_STYLE
    styles: dict[TaskName, StyleName] = {}
    style_pool: list[StyleName] | None = Field(default=None, min_length=1)
    sigma: float = _field("sigma")
    deadband: float = _field("deadband")
    delay: float = _field("delay")
    speed: float = _field("speed")
    gain: float = _field("gain")
    agree_cos: float = _field("agree_cos")
    agree_speed: float = _field("agree_speed")
    probe_after: float = _field("probe_after")
    probe_backoff: float = _field("probe_backoff")
    probe_max: float = _field("probe_max")
    patience: float = _field("patience")
    arc_rise: float = _field("arc_rise")
    cautious_speed: float = _field("cautious_speed")
    cautious_height: float = _field("cautious_height")
    trust_rate: float = _field("trust_rate")
    trust_max: float = _field("trust_max")
    impatience: float = _field("impatience")
    speed_cv: float = _field("speed_cv")
    delay_cv: float = _field("delay_cv")
    via_sd: float = _field("via_sd")
    lateral_sd: float = _field("lateral_sd")
    hesitation: float = _field("hesitation")
    practice_gain: float = _field("practice_gain")
    practice_rate: float = _field("practice_rate")
    fatigue_onset: float = _field("fatigue_onset")
    fatigue_rate: float = _field("fatigue_rate")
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
            for name in OMITTED_WHEN_DEFAULT:
                if name in data and data[name] == PARAMETERS[name].default:
                    data.pop(name)
        return data

    @model_validator(mode="after")
    def _consistent(self) -> SimulatedSpec:
        if self.probe_max < self.probe_after:
            rule = JOINT_CHECKS["probe_max"]  # must be >= probe_after
            raise Problem(f"{rule} ({self.probe_after}), got {self.probe_max}", "probe_max")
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
