"""Error types shared by every layer.

`InputError` is the one users see: the CLI prints its message on one line and exits with code 2.
Its message must name the file, line or field at fault and what was expected.
"""

from __future__ import annotations


class EquigaitError(Exception):
    """Base class of every error equigait raises on purpose."""


class InputError(EquigaitError):
    """Bad user input: a file, a field, an argument. Printed without a traceback, exit code 2."""

    def __init__(self, message: str, *, source: str | None = None) -> None:
        self.source = source
        super().__init__(f"{source}: {message}" if source else message)
