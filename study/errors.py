"""Exceptions raised by the study package."""

from __future__ import annotations


class StudyError(Exception):
    """Root of every error raised by :mod:`study`."""


class UsageError(StudyError):
    """A command-line or API argument is invalid (a bad path, an unknown name...)."""
