"""The simulated participant's config: its styles and its numeric parameters, checked.

The numeric fields, their defaults and their checks come from the parameter
table (:data:`study.people.table.PARAMETERS`: unit and meaning of each there);
a field here names a row and its type, nothing more. ``tests/test_people.py``
holds the fields to the table's rows.

Units: joystick deflection is a fraction of full deflection (1 = the
interface's top speed, :attr:`study.trial.teleop.InterfaceConfig.max_speed`), so
``sigma`` = 0.1 is Gaussian noise of 10 % of full deflection on each axis,
i.e. ``a_H ~ N(a*, sigma)`` in the paper's notation after the linear map.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

from study.errors import StudyError
from study.people.table import DEFAULT_STYLE, PARAMETERS, STYLES, out_of_range
from study.trial.tasks import TASKS

_D = {name: p.default for name, p in PARAMETERS.items()}


@dataclass(frozen=True)
class SimulatedConfig:
    """Everything that makes one simulated participant (protocols set these).

    Attributes:
        style: Style for tasks not listed in ``styles`` (one of
            :data:`~study.people.table.STYLES`).
        styles: Style per task name.
        sigma: (and every other numeric field) the row of
            :data:`~study.people.table.PARAMETERS` of its name.
    """

    style: str = DEFAULT_STYLE
    styles: Mapping[str, str] = field(default_factory=dict)
    sigma: float = _D["sigma"]
    deadband: float = _D["deadband"]
    delay: float = _D["delay"]
    speed: float = _D["speed"]
    gain: float = _D["gain"]
    agree_cos: float = _D["agree_cos"]
    agree_speed: float = _D["agree_speed"]
    probe_after: float = _D["probe_after"]
    probe_backoff: float = _D["probe_backoff"]
    probe_max: float = _D["probe_max"]
    patience: float = _D["patience"]
    arc_rise: float = _D["arc_rise"]
    cautious_speed: float = _D["cautious_speed"]
    cautious_height: float = _D["cautious_height"]
    trust_rate: float = _D["trust_rate"]
    trust_max: float = _D["trust_max"]
    impatience: float = _D["impatience"]
    speed_cv: float = _D["speed_cv"]
    delay_cv: float = _D["delay_cv"]
    via_sd: float = _D["via_sd"]
    lateral_sd: float = _D["lateral_sd"]
    hesitation: float = _D["hesitation"]
    practice_gain: float = _D["practice_gain"]
    practice_rate: float = _D["practice_rate"]
    fatigue_onset: float = _D["fatigue_onset"]
    fatigue_rate: float = _D["fatigue_rate"]

    def __post_init__(self) -> None:
        """Validate names and ranges (the table's valid values and joint checks)."""
        for task, style in {"(default)": self.style, **dict(self.styles)}.items():
            if style not in STYLES:
                raise StudyError(f"unknown style {style!r} for {task} (known: {', '.join(STYLES)})")
        unknown = sorted(set(self.styles) - set(TASKS))
        if unknown:
            raise StudyError(
                f"styles given for unknown tasks {unknown} (known: {', '.join(TASKS)})"
            )
        bad = out_of_range({name: getattr(self, name) for name in PARAMETERS})
        if bad:
            raise StudyError(f"SimulatedConfig: out of range: {', '.join(bad)} ({self})")

    def style_for(self, task: str) -> str:
        """The style this participant uses for ``task``."""
        return self.styles.get(task, self.style)
