"""Plausible values of every number a protocol or a command line takes: one table, with units.

Each row of :data:`BOUNDS` names one parameter (a protocol key path, ``[]``
for any list item and ``*`` for any key of a mapping, or a command-line flag)
and gives its :class:`Bound`: the unit, the range outside which a value
cannot be meant (refused, with the range and the unit in the message), the
range inside which values are usual (outside it: a warning, see
:mod:`study.protocol.plausible`), and why. The simulated participant's rows
come from its parameter table (:data:`study.people.table.PARAMETERS`). The
plausible range is written as an interval: ``(0, 2]`` leaves 0 out. A new
numeric parameter joins by adding a row; a test refuses a numeric protocol field without one. Every
number is also refused when it is not finite (``.inf``, ``.nan``), row or not.

The table is printed by ``sari validate --bounds`` (and kept in
``docs/validation.md``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from study.people.parameter import Parameter
from study.people.table import PARAMETERS

MAX_TRIALS = 1_000_000
"""Most trials one run may hold (participants times trials per participant): at about a
second of computing per simulated trial, more would not finish in days."""


@dataclass(frozen=True)
class Bound:
    """The plausible range of one parameter.

    Attributes:
        unit: Unit of the value, as written in messages (``m/s``, ``s``...).
        low: Smallest value that can be meant.
        high: Largest value that can be meant.
        usual: Range of values that need no warning.
        why: What the bounds rest on.
        low_open: ``low`` itself is refused too.
        high_open: ``high`` itself is refused too.
    """

    unit: str
    low: float
    high: float
    usual: tuple[float, float]
    why: str
    low_open: bool = False
    high_open: bool = False

    def allowed(self) -> str:
        """The refusal range as written in messages, e.g. ``(0, 2] m/s``."""
        left, right = "(" if self.low_open else "[", ")" if self.high_open else "]"
        return _unit(f"{left}{_num(self.low)}, {_num(self.high)}{right}", self.unit)

    def usual_range(self) -> str:
        """The usual range as written in messages, e.g. ``0.05 to 0.5 m/s``."""
        return _unit(f"{_num(self.usual[0])} to {_num(self.usual[1])}", self.unit)

    def refusal(self, value: float) -> str | None:
        """Why ``value`` cannot be meant (None: it can)."""
        if not math.isfinite(value):
            return f"expected a finite number{_unit('', self.unit, ' in ')}, got {value!r}"
        below = value < self.low or (self.low_open and value == self.low)
        above = value > self.high or (self.high_open and value == self.high)
        if below or above:
            got = _unit(_num(value), self.unit)
            return f"{got} is outside {self.allowed()}, the plausible range ({self.why})"
        return None

    def remark(self, value: float) -> str | None:
        """Why ``value`` is unusual though possible (None: it is usual)."""
        lo, hi = self.usual
        if lo <= value <= hi:
            return None
        return (
            f"{_unit(_num(value), self.unit)} is unusual (usual: {self.usual_range()}; {self.why})"
        )


def _num(value: float) -> str:
    """A number as written in messages: integers in full, floats in ``%g``."""
    if isinstance(value, int) or (value.is_integer() and abs(value) < 1e15):
        return str(int(value))
    return f"{value:g}"


def _unit(text: str, unit: str, sep: str = " ") -> str:
    return f"{text}{sep}{unit}" if unit else text


_SIM = "participants.simulated."
_RESPONDER = "survey.responder."
_LIKERT_SD = Bound("Likert points", 0, 10, (0, 2), "a spread of 10 points covers any Likert scale")
_LIKERT_GAIN = Bound("Likert points", 0, 100, (0, 10), "per unit of the experience measure")


def _participant_bound(p: Parameter) -> Bound:
    """The plausible range of a participant parameter, from its row of the table."""
    r = p.plausible
    return Bound(p.unit, r.low, r.high, p.usual, p.plausible_why, r.low_open, r.high_open)


BOUNDS: dict[str, Bound] = {
    # ---------------------------------------------------------------- the run
    "seed": Bound("", 0, 2**63 - 1, (0, 2**63 - 1), "a seed is a non-negative 64-bit integer"),
    # ---------------------------------------------------------------- interface
    "interface.max_speed": Bound(
        "m/s",
        0.005,
        2.0,
        (0.05, 0.5),
        "the Panda's hand moves at most 1.7 m/s; at 5 mm/s a 25 s trial moves it 12 cm",
    ),
    # ---------------------------------------------------------------- simulated participants
    _SIM + "count": Bound(
        "participants", 1, 10_000, (1, 200), "cap: 10000 participants take weeks of computing"
    ),
    # every parameter of the participant model, from its table (study/people/table.py)
    **{_SIM + name: _participant_bound(p) for name, p in PARAMETERS.items()},
    # ---------------------------------------------------------------- phases
    "phases[].trials_per_task": Bound("trials", 1, 1000, (1, 50), "per task and condition"),
    "phases[].retrain_every": Bound("trials", 0, 1000, (0, 50), "at most trials_per_task"),
    # ---------------------------------------------------------------- survey
    "survey.scales.*": Bound("items", 1, 50, (1, 10), "questions per scale"),
    "survey.low": Bound("Likert points", -100, 100, (0, 1), "the lowest answer"),
    "survey.high": Bound("Likert points", -100, 100, (5, 11), "the highest answer"),
    _RESPONDER + "bias_sd": _LIKERT_SD,
    _RESPONDER + "noise_sd": _LIKERT_SD,
    _RESPONDER + "effort_gain": _LIKERT_GAIN,
    _RESPONDER + "conflict_gain": _LIKERT_GAIN,
    _RESPONDER + "wait_gain": _LIKERT_GAIN,
    _RESPONDER + "improve_gain": _LIKERT_GAIN,
    # ---------------------------------------------------------------- scene
    "scene.*.x": Bound("m", -3, 3, (-0.3, 1.0), "the table spans -0.3 to 1.0 m by default"),
    "scene.*.y": Bound("m", -3, 3, (-0.8, 0.8), "the table spans -0.8 to 0.8 m by default"),
    "scene.*.yaw": Bound("rad", -2 * math.pi, 2 * math.pi, (-math.pi, math.pi), "radians"),
    "scene.table_x[]": Bound("m", -3, 3, (-1, 1.5), "the arm reaches about 0.85 m"),
    "scene.table_y[]": Bound("m", -3, 3, (-1.5, 1.5), "the arm reaches about 0.85 m"),
    "scene.approach_height": Bound(
        "m", 0, 0.3, (0.02, 0.15), "the hand's target above a goal's top; below it is inside"
    ),
    "scene.clearance": Bound("m", 0, 0.3, (0.005, 0.1), "gap between two objects"),
    "scene.path_separation": Bound("m", 0, 0.5, (0.02, 0.2), "targets on a 1.6 m table"),
    "scene.view.distance": Bound("m", 0.05, 10, (0.5, 3), "camera to target"),
    "scene.view.yaw": Bound("deg", -360, 360, (-180, 180), "degrees"),
    "scene.view.pitch": Bound(
        "deg", -90, 90, (-89, 10), "degrees; -90 looks straight down", low_open=True, high_open=True
    ),
    "scene.view.target[]": Bound("m", -3, 3, (-1, 1.5), "a point near the table"),
    # ---------------------------------------------------------------- command-line flags
    "--workers": Bound("processes", 1, 1024, (1, 64), "worker processes"),
    "--participants": Bound("participants", 1, 10_000, (1, 200), "as participants.simulated.count"),
    "--fps": Bound("frames/s", 0, 120, (1, 60), "pictures per second of trial", low_open=True),
    "--countdown": Bound("s", 0, 60, (0, 10), "wait before a trial"),
    "--hold": Bound("s", 0, 60, (0, 10), "end message on screen"),
    "--rate": Bound("times real time", 0.01, 100, (0.1, 10), "replay pace"),
    "--studies": Bound("studies", 1, 10_000, (1, 200), "simulated studies per cell"),
    "--seeds": Bound("seeds", 1, 1000, (1, 50), "evaluation or tuning seeds"),
    "--trials": Bound("configurations", 1, 1000, (1, 100), "tried by the search"),
    "--width": Bound("pixels", 16, 4096, (64, 1920), "picture size"),
    "--height": Bound("pixels", 16, 4096, (64, 1080), "picture size"),
    "--recovery": Bound("participants", 1, 10_000, (1, 200), "simulated for recovery"),
}
"""Every bounded parameter: protocol key paths, then command-line flags."""


def bound_of(path: str) -> Bound | None:
    """The row of ``path`` (list indices as ``[]``), trying ``*`` for the next-to-last key."""
    if path in BOUNDS:
        return BOUNDS[path]
    head, sep, last = path.rpartition(".")
    if sep:
        parent, dot, _ = head.rpartition(".")
        star = f"{parent}{dot}*.{last}"
        if star in BOUNDS:
            return BOUNDS[star]
        if f"{head}.*" in BOUNDS:  # a mapping's values: survey.scales.recognize
            return BOUNDS[f"{head}.*"]
    return None


def markdown_table() -> str:
    """The table as Markdown (``sari validate --bounds``, ``docs/validation.md``)."""
    lines = [
        "| parameter | unit | plausible (refused outside) | usual (warned outside) | why |",
        "|---|---|---|---|---|",
    ]
    for key, b in BOUNDS.items():
        refused = b.allowed().removesuffix(b.unit).strip()
        usual = b.usual_range().removesuffix(b.unit).strip()
        lines.append(f"| `{key}` | {b.unit} | {refused} | {usual} | {b.why} |")
    return "\n".join(lines)
