"""Errors raised for bad mechanisms and bad mechanism files.

Every error is a :class:`ValueError` subclass whose message names the
problem: which joint (by its name or its position in the file) and which
field.  The command line prints the message on one line and exits with
status 2; it never shows a traceback for these errors.
"""

from __future__ import annotations


class MechanismError(ValueError):
    """A mechanism that cannot be analysed as given (topology or geometry)."""


class MechanismFileError(MechanismError):
    """A mechanism file that cannot be read (syntax, unknown keys, wrong types)."""
