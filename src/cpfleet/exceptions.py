"""Exceptions and warnings raised by cpfleet.

Every error caused by what a user gave cpfleet (a mission, a file, a command-line
value) is a :class:`CpfleetInputError` or a subclass of it. It carries where the
problem is (file, line, column, field) so that the command line can print one
clear line, and programs can react to it.
"""

from __future__ import annotations

from pathlib import Path

__all__ = [
    "CpfleetError",
    "CpfleetInputError",
    "CpfleetWarning",
    "IgnoredInputWarning",
    "MissingFluentError",
    "MissionError",
    "MissionFormatError",
    "PddlSyntaxError",
    "PlanFormatError",
    "UnsupportedPddlError",
]


class CpfleetError(Exception):
    """Base class of all cpfleet errors."""


class CpfleetInputError(CpfleetError, ValueError):
    """Bad user input: a value, a reference or a file that cannot be used.

    Parameters
    ----------
    message
        What is wrong, naming the object, field and offending value.
    source
        The file (or a description such as ``"<string>"``) the input came from.
    line, column
        1-based position inside ``source`` when known.
    field
        Dotted path of the offending field when known (``"auvs[1].speed"``).
    """

    def __init__(
        self,
        message: str,
        *,
        source: str | Path | None = None,
        line: int | None = None,
        column: int | None = None,
        field: str | None = None,
    ) -> None:
        self.message = message
        self.source = str(source) if source is not None else None
        self.line = line
        self.column = column
        self.field = field
        super().__init__(self._render())

    def _render(self) -> str:
        where = ""
        if self.source is not None:
            where = self.source
            if self.line is not None:
                where += f":{self.line}"
                if self.column is not None:
                    where += f":{self.column}"
            where += ": "
        elif self.line is not None:
            where = f"line {self.line}: "
        prefix = f"{self.field}: " if self.field and self.field not in self.message else ""
        return f"{where}{prefix}{self.message}"

    def with_source(self, source: str | Path) -> CpfleetInputError:
        """Return a copy of this error that names ``source`` (keeps line and field)."""
        err = type(self).__new__(type(self))
        CpfleetInputError.__init__(
            err,
            self.message,
            source=source,
            line=self.line,
            column=self.column,
            field=self.field,
        )
        return err


class MissionError(CpfleetInputError):
    """A mission (or one of its parts) holds an invalid value or reference."""


class MissingFluentError(MissionError):
    """A fluent the domain reads is not initialised in the problem's ``:init``.

    Under PDDL the actions that read it could never be applied, so cpfleet
    neither plans with an invented value nor reports such a plan valid.
    :attr:`field` is the fluent, e.g. ``"(time-addition-factor)"``.
    """


class MissionFormatError(CpfleetInputError):
    """A mission JSON document is malformed.

    Bad JSON syntax, a wrong schema or version, or a key that is missing,
    unknown, duplicated or of the wrong JSON type.
    """


class PddlSyntaxError(CpfleetInputError):
    """A PDDL file is malformed: the message says what was expected and where."""


class UnsupportedPddlError(CpfleetInputError):
    """A PDDL construct outside the fragment cpfleet supports (never silently ignored)."""


class PlanFormatError(CpfleetInputError):
    """A timed-plan file is malformed."""


class CpfleetWarning(UserWarning):
    """Base class of cpfleet warnings."""


class IgnoredInputWarning(CpfleetWarning):
    """Part of an input was not used (e.g. objects of a type the domain lacks)."""
