"""A person performing subtasks at the cell, reporting each one done or failed.

The human of the report teleoperates the arm (2.3.8); with a person at a human interface
(``symbiont run --human web``) the human's subtasks are not simulated. ``PersonResource``
answers the Dispatch messages for its resource's name:

    on Dispatch for it: publish SubtaskStarted; hold the run open; the job time now runs at
      the wall clock's pace (the person's time is real time)
    done(subtask) -- the person says it is done: its effects happen in the cell (the person
      is trusted: the sensors then read what they did); publish SubtaskCompleted
    failed(subtask) -- the person says it failed: nothing happens in the cell; publish
      SubtaskFailed, which the Automated Monitor asks the human about (3.2.1)
    on SubtaskInterrupted for it: the subtask is no longer theirs to report

``done`` and ``failed`` run on the run's thread (posted to the ``Inbox`` by the interface).
"""

from __future__ import annotations

from collections.abc import Callable

from symbiont.allocation.resources import Resource
from symbiont.bus.bus import Bus
from symbiont.bus.clock import PacedClock
from symbiont.bus.messages import (
    Dispatch,
    SubtaskCompleted,
    SubtaskFailed,
    SubtaskInterrupted,
    SubtaskStarted,
)
from symbiont.execution.cell import Scheduler


class PersonResource:
    """The resource ``resource.name``, performed by a person (see the module docstring)."""

    def __init__(
        self,
        resource: Resource,
        bus: Bus,
        scheduler: Scheduler,
        on_done: Callable[[Dispatch], None],
    ) -> None:
        self.resource, self.bus, self.scheduler, self.on_done = resource, bus, scheduler, on_done
        self.current: Dispatch | None = None
        self.started_s = 0.0
        bus.subscribe(Dispatch, self.handle)
        bus.subscribe(SubtaskInterrupted, self.interrupt)

    @property
    def name(self) -> str:
        return self.resource.name

    def _pace(self, person: bool) -> None:
        clock = self.scheduler.clock
        if isinstance(clock, PacedClock):
            clock.set_live(person)

    def handle(self, d: Dispatch) -> None:
        if d.resource != self.name:
            return
        self._pace(True)
        self.current = d
        self.started_s = self.scheduler.clock.now()
        self.scheduler.hold()
        self.bus.publish(
            SubtaskStarted(
                time_s=self.started_s, sender=self.name, subtask_id=d.subtask_id, resource=self.name
            )
        )

    def _end(self, subtask_id: int) -> Dispatch | None:
        d = self.current
        if d is None or d.subtask_id != subtask_id:
            return None
        self.current = None
        self.scheduler.release()
        self._pace(False)
        return d

    def done(self, subtask_id: int) -> bool:
        """The person did the subtask; False if it is not theirs now."""
        d = self._end(subtask_id)
        if d is None:
            return False
        self.on_done(d)
        now = self.scheduler.clock.now()
        self.bus.publish(
            SubtaskCompleted(
                time_s=now, sender=self.name, subtask_id=subtask_id, resource=self.name,
                actual_s=now - self.started_s,
            )
        )  # fmt: skip
        return True

    def failed(self, subtask_id: int, reason: str = "") -> bool:
        """The person could not do the subtask; False if it is not theirs now."""
        if self._end(subtask_id) is None:
            return False
        self.bus.publish(
            SubtaskFailed(
                time_s=self.scheduler.clock.now(), sender=self.name, subtask_id=subtask_id,
                resource=self.name, reason=reason or "the person reported it failed",
            )
        )  # fmt: skip
        return True

    def interrupt(self, m: SubtaskInterrupted) -> None:
        if self.current is not None and m.resource == self.name:
            self._end(self.current.subtask_id)
