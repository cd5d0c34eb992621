"""The exceptions of the message bus.

::

    SymbiontError                 (symbiont.errors)
    └── BusError                  a message, the bus or a clock was misused
        ├── MessageDecodeError    text that is not a message; ``pos`` is where, when known
        ├── NoResponderError      a request type with no responder registered
        ├── ClockError            a clock asked to run backwards or at a speed <= 0
        └── EventLogError         also an InputError: 'FILE:LINE:COL: message' (an event log)
"""

from __future__ import annotations

from symbiont.errors import InputError, SymbiontError


class BusError(SymbiontError):
    """A message that cannot be built, encoded or delivered, or a bus used out of its rules."""


class MessageDecodeError(BusError):
    """``from_json`` was given text that is not a message.

    ``pos`` is the 0-based character offset of the problem in the text when it is known
    (malformed JSON), else ``None``.
    """

    def __init__(self, message: str, pos: int | None = None) -> None:
        self.pos = pos
        super().__init__(message)


class NoResponderError(BusError):
    """A request was sent for a type that no module answers."""


class ClockError(BusError):
    """A virtual clock asked to go backwards, or a real clock given a speed <= 0."""


class EventLogError(BusError, InputError):
    """An event log line that is not a message, with its place in the log."""


class JournalWriteError(BusError):
    """The event log could not be written (a full disk, an unwritable folder): the
    environment failed, not the input (exit status 3). ``path`` is the journal."""

    exit_status = 3  # symbiont.exitcodes.ExitCode.ENVIRONMENT

    def __init__(self, path: str, reason: str) -> None:
        self.path = path
        self.reason = reason
        super().__init__(f"{path}: cannot write the event log: {reason}")


class SimulatedCrash(BaseException):  # noqa: N818 - not an error: the test hook's kill
    """Raised by an event log built with ``crash_after=k`` once message k is written: the
    in-process stand-in for the SIGKILL of ``SYMBIONT_CRASH_AFTER_MESSAGE`` (tests)."""
