"""Run folders in the formats robot-learning groups load: LeRobot's v3.0 dataset layout.

Inside: ``features`` (the exported features, built from the recording schema),
``folder`` (:class:`AtomicFolder`: a dataset written whole or not at all, and
:class:`ExportError`), ``lerobot`` (:func:`export_lerobot`, the writer),
``reader`` (:func:`read_lerobot`, a reader of the documented layout that checks
it), ``stats`` (LeRobot's per-feature statistics, quantiles included),
``video`` (episode videos from a frame source, encoded with PyAV) and ``tasks``
(the task sentence of an episode, the replay command of a trial). No robot: the
pictures of rendered videos come from :mod:`study.replay.video`.
"""

from __future__ import annotations

from analysis.export.features import FEATURES, Feature, info_features
from analysis.export.folder import AtomicFolder, ExportError
from analysis.export.lerobot import CODEBASE_VERSION, ExportSummary, export_lerobot
from analysis.export.reader import LeRobotExport, read_lerobot
from analysis.export.tasks import replay_command, task_sentence

__all__ = [
    "CODEBASE_VERSION",
    "FEATURES",
    "AtomicFolder",
    "ExportError",
    "ExportSummary",
    "Feature",
    "LeRobotExport",
    "export_lerobot",
    "info_features",
    "read_lerobot",
    "replay_command",
    "task_sentence",
]
