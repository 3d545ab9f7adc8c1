"""Participant and trial ids: the one rule for each, shared by protocols, sessions and the store.

Two rules:

- A **pseudonym** (:data:`PSEUDONYM`) is how a protocol lists, a session names
  and a run folder files a participant: 1-3 capital letters and 2-4 digits, like
  ``P07``, so that a name or an e-mail address can never be typed in its place.
  Simulated participants are ``S01``, ``S02``... It names folders, and holds no
  ``/``, ``.`` or space.
- A **trial id** (:data:`TRIAL_ID`) names a trial's files within its
  participant: a letter or digit, then up to 63 letters, digits, ``_`` or ``-``.

Each rule is a full match of the whole string (a trailing newline is not part
of an id). This module imports only the standard library, so any module may use it.
"""

from __future__ import annotations

import re
from typing import TypeGuard

PSEUDONYM = re.compile(r"[A-Z]{1,3}[0-9]{2,4}")
"""A person's pseudonym: 1-3 capital letters, then 2-4 digits (``P07``)."""

TRIAL_ID = re.compile(r"[A-Za-z0-9][A-Za-z0-9_-]{0,63}")
"""A trial id: a letter or digit, then up to 63 letters, digits, ``_`` or ``-``."""


def is_pseudonym(value: object) -> TypeGuard[str]:
    """Whether ``value`` is a string that is a pseudonym (:data:`PSEUDONYM`)."""
    return isinstance(value, str) and PSEUDONYM.fullmatch(value) is not None


def is_trial_id(value: object) -> TypeGuard[str]:
    """Whether ``value`` is a string that is a trial id (:data:`TRIAL_ID`)."""
    return isinstance(value, str) and TRIAL_ID.fullmatch(value) is not None
