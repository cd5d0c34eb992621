"""Symbiont's exceptions.

One root, subclasses that carry where the problem is::

    SymbiontError
    ├── InputError              bad user input; str() is 'FILE:LINE:COL: message'
    │   ├── RuleSyntaxError     the action operator rules (2.2.1)
    │   ├── ConditionSyntaxError  environmental state (2.2.3) and goal (2.2.2)
    │   ├── TypesSyntaxError    object types (2.2.4)
    │   ├── DifficultiesSyntaxError  condition difficulties (2.2.5)
    │   ├── JobFileError        job.toml and the files it names
    │   ├── ResourcesError      the resources file: the DTA's capability parameters
    │   ├── LearnedCapabilitiesError  the capabilities learned by earlier runs (3.1)
    │   ├── SensorModelError    the sensors file: the suite S and the valid readings V (3.2.1)
    │   └── RecoveryFileError   recovery.toml: problem events P and plan fixes FX (3.3)
    ├── BusError                the message bus, clocks, event logs (symbiont.bus.errors)
    ├── CapabilityError         a resource or capability built in code with impossible
    │                           values (also a ValueError); files raise ResourcesError
    └── AllocationError         no allocation meets the constraints (cannot, must,
        │                       overrides); carries the subtask
        └── AllocationRefused   the only resource that may do a subtask is expected to
                                need more attempts than the bound: a run that could not
                                end is refused (exit 1, not bad input)

Planning failures are not exceptions: planners return a result object
(``symbiont.planning.problem.PlanResult``) whose ``reason`` says what went wrong.
The CLI prints an ``InputError`` or ``AllocationError`` as its one line and exits with
status 2.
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


class ResourcesError(InputError):
    """The resources file (who may do a job's subtasks, and how well) is malformed."""


class LearnedCapabilitiesError(InputError):
    """The file of capability parameters learned by earlier runs is malformed."""


class SensorModelError(InputError):
    """The sensors file (the sensor suite S and the valid readings V of each condition type,
    3.2.1) is malformed."""


class RecoveryFileError(InputError):
    """The recovery file (problem events P and their plan fixes FX, 3.3) is malformed."""


class CapabilityError(SymbiontError, ValueError):
    """A ``Capability``, ``Resource`` or ``Resources`` value that cannot be: a duration that
    is not positive, a probability outside (0, 1], an action both cannot and must."""


class AllocationError(SymbiontError):
    """No allocation of the task tree meets the constraints: a subtask that no resource may
    do, contradictory ``must`` entries, or an override naming an unknown subtask or resource.

    ``subtask`` is the id of the subtask concerned, when there is one.
    """

    def __init__(self, message: str, subtask: int | None = None) -> None:
        self.message = message
        self.subtask = subtask
        super().__init__(message)


class AllocationRefused(AllocationError):
    """A subtask's only permitted resource is expected to need more than
    ``MAX_ATTEMPTS`` attempts per success: the run could not be expected to end, so it is
    refused with the reason (exit status 1, issue 15)."""
