"""The simulated cell's messages: its true world as the modules that act and read in it see it.

Not messages of the report's symbiont, whose cell was the hardware itself: they let the parts
of the simulated cell run in processes of their own (issue 11, "the simulated cell is one
module"). The cell (``symbiont serve cell``, or the run's process) holds the true world; a
resource acts in it by reporting its subtask done (a successful ``SubtaskCompleted``: the
cell performs the subtask's EMT rows), and a sensor suite reads it from ``CellState`` (asked
for when the suite joins, or joins again) and each ``CellChanged`` after.
"""

from __future__ import annotations

from symbiont.bus.messages.base import Message, Reply, Request


class CellChanged(Message, frozen=True, kw_only=True):
    """Simulated cell -> sensor suites (and all): its true world changed.

    ``cause`` is ``effects`` (a subtask done: its EMT rows happened) or ``drop`` (a scenario's
    fault); ``added`` and ``deleted`` the conditions that became true and false. Sent before
    the ``SubtaskCompleted`` of the subtask whose effects they are, when the cell plays the
    resource.
    """

    added: tuple[str, ...]
    deleted: tuple[str, ...]
    cause: str = "effects"


class CellStateRequested(Request, frozen=True, kw_only=True):
    """A sensor suite -> the simulated cell: what is the true world now? (on (re)joining)."""


class CellState(Reply, frozen=True, kw_only=True):
    """The simulated cell -> the suite that asked: every condition true in the cell now."""

    conditions: tuple[str, ...]
