"""Exceptions raised by the assist package."""

from __future__ import annotations


class AssistError(Exception):
    """Root of every error raised by :mod:`assist`."""
