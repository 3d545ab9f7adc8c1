"""The simulated participant's parameters, each defined once: default, bounds, unit, ranges.

:data:`PARAMETERS` is the one table of the participant's numeric parameters
(:class:`~study.people.parameter.Parameter` per row, in the config's field
order). Everything else reads it: :class:`~study.people.config.SimulatedConfig`
(defaults and checks), the protocol schema
(:class:`~study.protocol.participants.SimulatedSpec`: defaults and constraints),
the plausible bounds (:mod:`study.protocol.bounds`), the calibration fitter's
search ranges (:data:`study.calibrate.rule.RANGES`), the calibrated population's
clip ranges (:data:`study.people.population.BOUNDS`) and the parameter recovery's
draws (:data:`study.calibrate.recovery.MOTOR_DRAWS`). Changing a row changes all
of them (``tests/test_people.py``).

Two checks join values and are not one parameter's: ``probe_max`` is at least
``probe_after``, and ``impatience`` is 0 (off) or at least 1
(:data:`JOINT_CHECKS`). The non-numeric parameters are the styles
(:data:`STYLES`): ``style`` (for tasks not listed) and ``styles`` (per task).
"""

from __future__ import annotations

import math

from study.people.parameter import ANY, Interval, Parameter, closed

STYLES = ("direct", "arc", "cautious")
"""Personal ways of doing a task: a straight line; rising over the table clutter
first; slowly, descending onto the target from above."""

DEFAULT_STYLE = "direct"
"""``style``'s default: the straight line, the simplest path to a goal."""

_DEFLECTION = "full deflection"
_FLOOR = "the table top is at 0 m, the reach ends about 0.8 m above it"
_TIMEOUT = "trials time out after 25 s"
_OPEN_LOW = Interval(0.0, math.inf, low_open=True)  # > 0


# fmt: off
_ROWS = [
    # ---------------------------------------------------------------- motor
    Parameter(
        "sigma", 0.1, _DEFLECTION,
        "standard deviation of the noise on each joystick axis",
        "10 % of full deflection: a_H ~ N(a*, sigma) after the linear map, as in the paper's "
        "noisy human",
        valid=closed(0), plausible=closed(0, 2), usual=(0, 0.5),
        plausible_why="the stick is clipped to +-1 per axis",
        group="motor", clip=(0.0, 1.0), draw=(0.03, 0.25),
    ),
    Parameter(
        "deadband", 0.05, _DEFLECTION,
        "radial joystick deadband: smaller input reads as none",
        "a small deadband as a gamepad driver has; well below the cruise deflection",
        valid=Interval(0, 1, high_open=True), plausible=Interval(0, 1, high_open=True),
        usual=(0, 0.2), plausible_why="a deadband of 1 swallows every push",
        group="motor", clip=(0.0, 0.5), draw=(0.0, 0.15),
    ),
    Parameter(
        "delay", 0.2, "s",
        "reaction delay: decisions use what was seen this long ago",
        "a typical human visual reaction time (0.1 to 1 s)",
        valid=closed(0), plausible=closed(0, 5), usual=(0, 1),
        plausible_why="human reaction times are 0.1 to 1 s",
        group="motor", clip=(0.0, 0.5), draw=(0.06, 0.4),
    ),
    Parameter(
        "speed", 1.0, _DEFLECTION,
        "cruise deflection in (0, 1]",
        "full deflection: the interface's top speed is the participant's cruise speed",
        valid=Interval(0, 1, low_open=True), plausible=Interval(0, 1, low_open=True),
        usual=(0.2, 1), plausible_why="a cruise deflection; the stick ends at 1",
        group="motor", clip=(0.05, 1.0), draw=(0.5, 1.0),
    ),
    Parameter(
        "gain", 2.0, "1/s",
        "approach gain: the wanted speed is min(cruise, gain * distance)",
        "slows down over the last 5 cm at the default top speed (0.5 s time constant)",
        valid=_OPEN_LOW, plausible=closed(0.05, 100), usual=(0.5, 10),
        plausible_why="approach rate near the target; 1/gain is a time constant",
        group="motor", clip=(0.2, 30.0), draw=(1.0, 4.0),
    ),
    # ---------------------------------------------------------------- intervention rule
    Parameter(
        "agree_cos", 0.8, "cosine",
        "smallest cosine between the robot's motion and the wanted one that counts as agreeing",
        "about 37 degrees off the wanted direction still counts as going the right way",
        valid=closed(-1, 1), plausible=closed(-1, 1), usual=(0, 1), plausible_why="a cosine",
        group="rule", search=(0.3, 0.98),
    ),
    Parameter(
        "agree_speed", 0.5, "share of the wanted speed",
        "smallest share of the wanted speed that counts as progress",
        "half the participant's own speed is slow but still help",
        valid=closed(0), plausible=closed(0, 10), usual=(0, 2),
        plausible_why="the robot is capped at the hand's speed",
        group="rule", search=(0.1, 1.0),
    ),
    Parameter(
        "probe_after", 0.6, "s",
        "time pushing before letting go to watch the robot",
        "long enough for the assistant to see a few steps of input, short against a trial",
        valid=_OPEN_LOW, plausible=Interval(0, 60, low_open=True), usual=(0.1, 5),
        plausible_why=_TIMEOUT, group="rule", search=(0.2, 2.0),
    ),
    Parameter(
        "probe_backoff", 2.0, "factor",
        "factor on probe_after after a probe that found no help",
        "doubling: a person who found no help waits twice as long before looking again",
        valid=closed(1), plausible=closed(1, 100), usual=(1, 5),
        plausible_why="a factor on probe_after", group="rule", search=(1.0, 3.0),
    ),
    Parameter(
        "probe_max", 4.0, "s",
        "longest time between probes (at least probe_after)",
        "a participant without help still looks again a few times per trial",
        valid=_OPEN_LOW, plausible=Interval(0, 120, low_open=True), usual=(0.5, 20),
        plausible_why=_TIMEOUT, group="rule", search=(1.0, 6.0),
    ),
    Parameter(
        "patience", 0.1, "s",
        "time the robot may disagree before the participant pushes again",
        "five control steps: a brief look, as people take over quickly from a wrong motion",
        valid=closed(0), plausible=closed(0, 60), usual=(0, 5),
        plausible_why=_TIMEOUT, group="rule", search=(0.0, 0.6),
    ),
    # ---------------------------------------------------------------- styles' shapes
    Parameter(
        "arc_rise", 0.12, "m",
        "arc style: height of the via point above the higher end of the path",
        "clears the table clutter (objects up to about 10 cm tall)",
        valid=ANY, plausible=closed(0, 0.6), usual=(0.02, 0.3), plausible_why=_FLOOR,
        group="style",
    ),
    Parameter(
        "cautious_speed", 0.5, "factor",
        "cautious style: factor on the cruise speed",
        "half speed: the cautious participant is clearly slower than the direct one",
        valid=Interval(0, 1, low_open=True), plausible=closed(0.02, 1), usual=(0.1, 1),
        plausible_why="a factor on the cruise deflection", group="style",
    ),
    Parameter(
        "cautious_height", 0.12, "m",
        "cautious style: height above the target where the descent starts",
        "as arc_rise: above the clutter before descending",
        valid=ANY, plausible=closed(0, 0.6), usual=(0.03, 0.3), plausible_why=_FLOOR,
        group="style",
    ),
    # ---------------------------------------------------------------- co-adaptation
    Parameter(
        "trust_rate", 0.0, "share",
        "co-adaptation: share of the remaining trust gained per assisted success",
        "off: the paper's participants are not modelled as adapting",
        valid=closed(0, 1), plausible=closed(0, 1), usual=(0, 0.5),
        plausible_why="a share of the remaining trust", group="trust", search=(0.0, 0.5),
    ),
    Parameter(
        "trust_max", 0.6, "share",
        "largest trust, in [0, 1)",
        "trust never reaches full: a trusting participant still looks",
        valid=Interval(0, 1, high_open=True), plausible=Interval(0, 1, high_open=True),
        usual=(0, 0.9), plausible_why="full trust never lets go", group="trust",
    ),
    Parameter(
        "impatience", 1.5, "times own time",
        "slow help is accepted while the task's progress keeps up with a schedule this many "
        "times the participant's own time; 0 turns it off",
        "within 20 % of what the participant takes alone in every style and task, plus margin",
        valid=closed(0), plausible=closed(0, 100), usual=(0, 10),
        plausible_why="0: slow help is accepted until the timeout",
        group="rule", search=(0.0, 3.0),
    ),
    # ---------------------------------------------------------------- trial-to-trial spread
    Parameter(
        "speed_cv", 0.0, "SD of log speed",
        "trial-to-trial spread of the cruise speed: SD of its log",
        "off: the participant of before; docs/participants.md gives the values with reasons",
        valid=closed(0), plausible=closed(0, 0.5), usual=(0, 0.2),
        plausible_why="movement time varies 5-15 % within a person", group="spread",
    ),
    Parameter(
        "delay_cv", 0.0, "SD of log delay",
        "trial-to-trial spread of the reaction delay: SD of its log",
        "off, as speed_cv",
        valid=closed(0), plausible=closed(0, 1), usual=(0, 0.3),
        plausible_why="a person's reaction time varies 10-20 % per trial", group="spread",
    ),
    Parameter(
        "via_sd", 0.0, "m",
        "trial-to-trial SD of the via point's height (arc, cautious)",
        "off, as speed_cv",
        valid=closed(0), plausible=closed(0, 0.1), usual=(0, 0.05),
        plausible_why="a via point wanders centimetres, not decimetres", group="spread",
    ),
    Parameter(
        "lateral_sd", 0.0, "m",
        "trial-to-trial SD of the via point's sideways offset",
        "off, as speed_cv",
        valid=closed(0), plausible=closed(0, 0.1), usual=(0, 0.05),
        plausible_why="as via_sd, sideways", group="spread",
    ),
    Parameter(
        "hesitation", 0.0, "s",
        "mean extra wait before a trial's first input (exponential)",
        "off, as speed_cv",
        valid=closed(0), plausible=closed(0, 3), usual=(0, 1),
        plausible_why="a mean wait before the first push; trials last 25 s", group="spread",
    ),
    # ---------------------------------------------------------------- practice and fatigue
    Parameter(
        "practice_gain", 0.0, "factor",
        "power law of practice: the first trial of a task takes 1 + practice_gain times the "
        "practised time",
        "off: no figure for this interface (docs/participants.md)",
        valid=closed(0), plausible=closed(0, 2), usual=(0, 1),
        plausible_why="a first trial at most 3 times the practised time", group="course",
    ),
    Parameter(
        "practice_rate", 0.5, "exponent",
        "its exponent: trial k of a task takes 1 + practice_gain * k ** -practice_rate times as "
        "long",
        "a mid-range exponent of the power law of practice; matters only with a gain",
        valid=closed(0), plausible=closed(0, 2), usual=(0.2, 1),
        plausible_why="power-law exponents of practice", group="course",
    ),
    Parameter(
        "fatigue_onset", 0.0, "trials",
        "trials of the session before fatigue sets in",
        "off with the rate",
        valid=closed(0), plausible=closed(0, 10_000), usual=(0, 200),
        plausible_why="trials of the session before fatigue sets in", group="course",
    ),
    Parameter(
        "fatigue_rate", 0.0, "1/trial",
        "fatigue: each trial after the onset adds this to the factor on the time needed",
        "off: no figure for a 75-trial, 20-minute session",
        valid=closed(0), plausible=closed(0, 0.1), usual=(0, 0.02),
        plausible_why="added to the time factor per trial after the onset", group="course",
    ),
]
# fmt: on

PARAMETERS: dict[str, Parameter] = {row.name: row for row in _ROWS}
"""Every numeric parameter of the simulated participant, in the config's field order."""

SPREADS = tuple(n for n, p in PARAMETERS.items() if p.group == "spread")
"""The trial-to-trial spread parameters (:mod:`study.people.variation`)."""

COURSE = tuple(n for n, p in PARAMETERS.items() if p.group == "course")
"""The practice and fatigue parameters."""

OMITTED_WHEN_DEFAULT = SPREADS + COURSE
"""Left out of the resolved protocol at their defaults (off): they came after the first
recorded protocols, which hash as before."""

SEARCH_ORDER = (
    "probe_after",
    "probe_backoff",
    "probe_max",
    "patience",
    "impatience",
    "agree_cos",
    "agree_speed",
    "trust_rate",
)
"""The order the calibration fitter searches the parameters with a search range in (its
seeded random design draws them in this order)."""

MOTOR_DRAW_ORDER = ("sigma", "delay", "deadband", "speed", "gain")
"""The order the parameter recovery draws the motor parameters in (from one generator)."""

JOINT_CHECKS = {
    "probe_max": "must be >= probe_after",
    "impatience": "must be 0 (off) or >= 1",
}
"""Checks that join values: the parameter, and what it must be."""


def defaults() -> dict[str, float]:
    """Every numeric parameter's default."""
    return {name: p.default for name, p in PARAMETERS.items()}


def search_ranges() -> dict[str, tuple[float, float]]:
    """The calibration fitter's search range per parameter, in :data:`SEARCH_ORDER`."""
    out: dict[str, tuple[float, float]] = {}
    for name in SEARCH_ORDER:
        search = PARAMETERS[name].search
        assert search is not None, name  # the order names only searched parameters
        out[name] = search
    return out


def clip_ranges() -> dict[str, tuple[float, float]]:
    """A calibrated population's clip range per parameter that has one."""
    return {
        name: p.clip_range
        for name, p in PARAMETERS.items()
        if p.clip is not None or p.search is not None
    }


def motor_draws() -> dict[str, tuple[float, float]]:
    """The parameter recovery's uniform draw range per motor parameter, in draw order."""
    out: dict[str, tuple[float, float]] = {}
    for name in MOTOR_DRAW_ORDER:
        draw = PARAMETERS[name].draw_range
        assert draw is not None, name
        out[name] = draw
    return out


def out_of_range(values: dict[str, float]) -> list[str]:
    """The parameters of ``values`` outside their valid values, joint checks included.

    Args:
        values: Every numeric parameter's value.

    Returns:
        Their names, in table order (empty: all valid).
    """
    bad = []
    for name, p in PARAMETERS.items():
        value = values[name]
        ok = p.valid.holds(value)
        if name == "probe_max":
            ok = ok and value >= values["probe_after"]
        elif name == "impatience":
            ok = ok and (value == 0 or value >= 1)
        if not ok:
            bad.append(name)
    return bad


if sorted(SEARCH_ORDER) != sorted(n for n, p in PARAMETERS.items() if p.search is not None):
    raise AssertionError("SEARCH_ORDER must name every parameter with a search range")
