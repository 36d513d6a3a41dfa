"""Exceptions of roorient.  The CLI turns them into one-line messages.

Exit codes (see the README):
    0  every model was adjusted
    1  at least one model failed (bad rows, too few points, undetermined geometry)
    2  usage error, or input that cannot be read as a parallax file at all
"""

from __future__ import annotations

#: the most characters of a user's value that a message quotes (``shown``)
SHOWN = 40


def shown(value: object, limit: int = SHOWN) -> str:
    """A user's value as a message quotes it: its repr, cut to ``limit`` characters and
    saying how long it was (``'99999...' (5000 characters)``), so that a 5000-digit number
    makes a readable message."""
    text = str(value)
    if len(text) <= limit:
        return repr(text)
    return f"{text[:limit - 3]!r}... ({len(text)} characters)"


class RoorientError(Exception):
    """Base class of every error roorient raises on purpose."""

    exit_code = 2

    def __init__(
        self,
        message: str,
        *,
        source: str | None = None,
        line: int | None = None,
        column: int | None = None,
    ) -> None:
        super().__init__(message)
        self.message = message
        self.source = source
        self.line = line
        self.column = column

    def __str__(self) -> str:
        where = ""
        if self.source is not None:
            where = self.source
            if self.line is not None:
                where += f":{self.line}"
                if self.column is not None:
                    where += f":{self.column}"
            where += ": "
        return f"{where}{self.message}"


class InputError(RoorientError):
    """The input cannot be read as a parallax file at all (exit code 2)."""

    exit_code = 2


class ConfigError(RoorientError):
    """A configuration file or value is unusable (exit code 2)."""

    exit_code = 2


class ModelError(RoorientError):
    """One model cannot be adjusted; a batch goes on with the others (exit code 1)."""

    exit_code = 1

    def __init__(self, message: str, *, model: str | None = None, **kw: object) -> None:
        super().__init__(message, **kw)  # type: ignore[arg-type]
        self.model = model


class GeometryError(ModelError):
    """The point layout leaves an element of orientation undetermined."""
