"""Symbiont's exceptions.

One root, subclasses that carry where the problem is::

    SymbiontError
    └── InputError              bad user input; str() is 'FILE:LINE:COL: message'
        ├── RuleSyntaxError     the action operator rules (2.2.1)
        ├── ConditionSyntaxError  environmental state (2.2.3) and goal (2.2.2)
        ├── TypesSyntaxError    object types (2.2.4)
        ├── DifficultiesSyntaxError  condition difficulties (2.2.5)
        └── JobFileError        job.toml and the files it names

Planning failures are not exceptions: planners return a result object
(``symbiont.planning.problem.PlanResult``) whose ``reason`` says what went wrong.
The CLI prints an ``InputError`` as its one line and exits with status 2.
"""

from __future__ import annotations


class SymbiontError(Exception):
    """Root of every exception Symbiont raises on purpose."""


class InputError(SymbiontError):
    """Bad input, with its place: file, 1-based line and column."""

    def __init__(self, file: str, line: int, col: int, message: str) -> None:
        self.file = file
        self.line = line
        self.col = col
        self.message = message
        super().__init__(f"{file}:{line}:{col}: {message}")


class RuleSyntaxError(InputError):
    """The action operator rules do not follow the BNF of 2.2.1."""


class ConditionSyntaxError(InputError):
    """An environmental state or goal condition is malformed (2.2.2, 2.2.3)."""


class TypesSyntaxError(InputError):
    """The object types file is malformed (2.2.4)."""


class DifficultiesSyntaxError(InputError):
    """The condition difficulties file is malformed (2.2.5)."""


class JobFileError(InputError):
    """job.toml is malformed or names a file that cannot be read."""
