"""Study protocols: the YAML files that say who does which trials, in what order.

Inside: ``schema`` (the models :class:`Protocol`, :class:`Phase`,
:class:`Survey`, :class:`Display`), ``participants`` (:class:`SimulatedSpec`, :class:`RealSpec`,
:class:`InterfaceSpec`), ``scene`` (the scene section resolved), ``names``
(the vocabularies and validated names), ``base`` and ``errors`` (the strict
model base, :class:`ProtocolError`), ``loader`` (:func:`load_protocol`,
:func:`parse_protocol`), ``identity`` (:func:`protocol_sha256`),
``overrides`` (:func:`with_overrides`), ``kinds`` (the registry of assistant
kinds: config, preset and factory of each), ``assistants`` (variants and the
override builder :func:`~study.protocol.assistants.learner_config`),
``schedule`` (:func:`condition_order`, :func:`trial_schedule`,
:func:`balanced_latin_square`) and ``describe`` (the summary ``sari validate``
prints). What a phase means for the runner is told in :mod:`study.protocol.schema`.
"""

from __future__ import annotations

from analysis.schema import CONDITIONS, MODEL_CONDITIONS
from study.protocol.describe import describe
from study.protocol.errors import ProtocolError
from study.protocol.identity import protocol_sha256
from study.protocol.loader import load_protocol, parse_protocol
from study.protocol.names import (
    DATA_SCOPES,
    GOAL_TASKS,
    INPUTS,
    ORDERS,
    PAPER_SCALES,
    PHASE_KINDS,
    ConditionName,
    GoalName,
    InputName,
    Name,
    OrderName,
    PhaseKind,
    Pseudonym,
    ScopeName,
    StyleName,
    TaskName,
)
from study.protocol.overrides import with_overrides
from study.protocol.participants import InterfaceSpec, Participants, RealSpec, SimulatedSpec
from study.protocol.schedule import balanced_latin_square, condition_order, trial_schedule
from study.protocol.schema import Display, Phase, Protocol, Survey

__all__ = [
    "CONDITIONS",
    "DATA_SCOPES",
    "GOAL_TASKS",
    "INPUTS",
    "MODEL_CONDITIONS",
    "ORDERS",
    "PAPER_SCALES",
    "PAPER_SCALES",
    "PHASE_KINDS",
    "ConditionName",
    "Display",
    "GoalName",
    "InputName",
    "InterfaceSpec",
    "Name",
    "OrderName",
    "Participants",
    "Phase",
    "PhaseKind",
    "Protocol",
    "ProtocolError",
    "Pseudonym",
    "RealSpec",
    "ScopeName",
    "SimulatedSpec",
    "StyleName",
    "Survey",
    "TaskName",
    "balanced_latin_square",
    "condition_order",
    "describe",
    "load_protocol",
    "parse_protocol",
    "protocol_sha256",
    "trial_schedule",
    "with_overrides",
]
