"""Path spread, practice and fatigue of one recorded participant, from its trial streams.

:func:`path_and_course` is the part of a participant's calibration
(:func:`study.calibrate.fit.calibrate`) after the speed, delay and hesitation
spreads: every No Assist trial's via point (:func:`~study.calibrate.path_spread.path_values`,
aimed from the position seen the trial's read delay ago, else the motor fit's
lag) gives ``via_sd`` and ``lateral_sd``; the No Assist trials' cruise levels,
each placed by its count among all the participant's trials of its task and
in the session (every condition counts: practice and fatigue do not ask
whether the robot helped), give the practice and fatigue settings
(:func:`~study.calibrate.course.fit_course`). A participant at the joystick's
stop (its fitted ``speed``) has its course reported not identifiable (its levels
are capped); one with too few trials gets none.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from study.calibrate.course import CourseTrial, fit_course
from study.calibrate.estimate import Estimate
from study.calibrate.path_spread import PathValues, fit_path_spread, path_values
from study.calibrate.spread import STOP_LEVEL, TrialValues
from study.calibrate.streams import TrialStream
from study.people.config import SimulatedConfig


def path_and_course(
    streams: Sequence[TrialStream],
    values: dict[str, TrialValues],
    fitted: SimulatedConfig,
    lag: int,
) -> dict[str, Estimate]:
    """``via_sd``, ``lateral_sd`` and the four practice and fatigue settings that can be read.

    Args:
        streams: All the participant's trials in the order they ran.
        values: The No Assist trials' own values by trial id
            (:func:`~study.calibrate.spread.trial_values`).
        fitted: The fitted participant (its styles).
        lag: The motor fit's reaction lag [steps], for trials without a probe.
    """
    paths: list[PathValues] = []
    course: list[CourseTrial] = []
    per_task: dict[str, int] = {}
    for index, stream in enumerate(streams):
        per_task[stream.task] = per_task.get(stream.task, 0) + 1
        value = values.get(stream.trial_id)
        if value is None:
            continue
        steps = lag if math.isnan(value.delay) else int(max(0.0, value.delay) // stream.dt)
        try:
            paths.append(
                path_values(
                    stream.ee,
                    stream.u,
                    stream.target[0],
                    stream.task,
                    fitted.style_for(stream.task),
                    steps,
                )  # fmt: skip
            )
        except ValueError:
            pass  # no first leg to read (e.g. a trial that started on its target)
        course.append(CourseTrial(stream.task, value.level, per_task[stream.task], index + 1))
    out = fit_path_spread(paths)
    if len(course) < len({t.task for t in course}) + 6:
        return out
    fits = fit_course(course)
    if fitted.speed > STOP_LEVEL:  # the stop caps the speed (before a cautious style's slowing)
        note = "at the joystick's stop: the levels are capped, the course is not read"
        fits = {
            k: Estimate(e.name, e.value, e.low, e.high, e.method, False, note)
            for k, e in fits.items()
        }
    out.update(fits)
    return out
