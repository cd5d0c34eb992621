"""The one table of exit statuses, and the three ways a run ends.

Every ``symbiont`` command exits with one of ``ExitCode`` (``docs/exit-codes.md`` is the
same table for users); a script can tell from the status alone what happened:

====  ================  ========================================================================
 0    ``OK``            the command did what it was asked; for ``run``: the job completed
 1    ``ABORTED``       a run was aborted (its reason is printed), or no plan was found
 2    ``BAD_INPUT``     bad input, one ``FILE:LINE:COL: message`` line saying where
 3    ``ENVIRONMENT``   the environment failed: disk full, unwritable output, a missing module
 130  ``SIGINT``        interrupted by Ctrl-C (128 + SIGINT)
 143  ``SIGTERM``       interrupted by SIGTERM (128 + SIGTERM)
====  ================  ========================================================================

A run ends as exactly one ``Outcome``: ``completed`` (the goal holds in the world model
and, in simulation, in the cell), ``aborted`` (with a reason), or ``interrupted`` (by a
signal). Only ``completed`` exits 0.
"""

from __future__ import annotations

from enum import IntEnum, StrEnum

_SIGINT, _SIGTERM = 2, 15
"""``signal.SIGINT`` and ``signal.SIGTERM`` (the same on every platform Python runs on;
``tests/test_exitcodes.py`` checks): ``signal`` makes three enums at import, which every
command would pay for at start-up (issue 9)."""


class ExitCode(IntEnum):
    """The exit status of every ``symbiont`` command."""

    OK = 0
    """Success; for ``run``, the job completed (its goal holds)."""
    ABORTED = 1
    """A run was aborted (with its reason), or no plan was found."""
    NO_PLAN = 1
    """Alias of ``ABORTED``: the planner found no plan (``plan``, ``allocate``, ``validate``)."""
    BAD_INPUT = 2
    """Bad input: an input file, a flag or an answer that cannot be used, with its place."""
    ENVIRONMENT = 3
    """The environment failed: disk full, an unwritable output, a module not installed."""
    SIGINT = 128 + _SIGINT
    """Interrupted by SIGINT (Ctrl-C): 130."""
    SIGTERM = 128 + _SIGTERM
    """Interrupted by SIGTERM: 143."""

    @classmethod
    def interrupted_by(cls, signum: int) -> ExitCode:
        """The status of a run interrupted by signal ``signum`` (SIGTERM for any other)."""
        return cls.SIGINT if signum == _SIGINT else cls.SIGTERM


class Outcome(StrEnum):
    """How a run ended: exactly one of these."""

    COMPLETED = "completed"
    """Every subtask done and the goal holds (in the world model and, simulated, in the cell)."""
    ABORTED = "aborted"
    """The run stopped before the goal held; the run's ``reason`` says why."""
    INTERRUPTED = "interrupted"
    """A signal stopped the run (SIGINT or SIGTERM)."""

    def exit_code(self, signum: int = _SIGINT) -> ExitCode:
        """The exit status of a run that ended so (``signum``: the signal that interrupted)."""
        if self is Outcome.COMPLETED:
            return ExitCode.OK
        if self is Outcome.ABORTED:
            return ExitCode.ABORTED
        return ExitCode.interrupted_by(signum)
