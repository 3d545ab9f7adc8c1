"""Run folders that survive a crash: atomic files, an append-only journal, the run store.

Inside: ``atomic`` (:func:`atomic_write_bytes` and its Parquet and JSON
forms: temp file, fsync, rename), ``encoding`` (tables and objects as bytes),
``layout`` (the folder's file names and part paths), ``journal`` (the line
format, parsing, reading with recovery of a cut-off line), ``meta``
(``meta.json`` and the versions it records), ``checks`` (what the store
accepts: ids, integers, tables, row values), ``reader`` (:class:`RunReader`:
open, verify, build the tables) and ``run_store`` (:class:`RunStore`: record,
resume, finalize), with :class:`RecordingError` in ``errors``. The crash
guarantees are told in :mod:`study.store.run_store`.
"""

from __future__ import annotations

from analysis.layout import JOURNAL, META, MODELS, PARTS, STEPS, SURVEY, TRIALS
from study.ids import PSEUDONYM, TRIAL_ID
from study.store.atomic import atomic_write_bytes, atomic_write_json, atomic_write_parquet
from study.store.encoding import PARQUET_COMPRESSION
from study.store.errors import RecordingError
from study.store.meta import FORMAT_VERSION
from study.store.reader import SURVEY_COLUMNS, RunReader
from study.store.run_store import RunStore

__all__ = [
    "FORMAT_VERSION",
    "JOURNAL",
    "META",
    "MODELS",
    "PARQUET_COMPRESSION",
    "PARTS",
    "PSEUDONYM",
    "STEPS",
    "SURVEY",
    "SURVEY_COLUMNS",
    "TRIALS",
    "TRIAL_ID",
    "RecordingError",
    "RunReader",
    "RunStore",
    "atomic_write_bytes",
    "atomic_write_json",
    "atomic_write_parquet",
]
