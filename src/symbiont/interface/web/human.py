"""The person at the web page as the run sees them: approver, decider and performer.

``WebHuman`` is the web's Presenter/Interpreter on the run's thread. The page's actions come
in as callbacks on the run's ``Inbox`` (posted by the ``Hub``); each valid one is first an
``OperatorAction`` on the bus -- what was done and from which browser, in the event log --
and then what it leads to:

    approve(ApprovalRequested)    waits for the page's approve (with overrides) or reject
    decide(HumanDecisionRequested) waits for the page's ignore, reallocate or replan
    a person's subtask (PersonResource, --human web): done or failed

While it waits, job time stands still with the human simulated (``--web``: virtual time
pauses), and runs with the wall clock with a person in the cell (``--human web``).
"""

from __future__ import annotations

from typing import Any

from symbiont.bus.bus import Transport
from symbiont.bus.clock import Clock, PacedClock
from symbiont.bus.messages import (
    DECISIONS,
    HUMAN_INTERFACE,
    ApprovalRequested,
    HumanDecisionRequested,
    OperatorAction,
    Override,
)
from symbiont.execution.cell import Inbox
from symbiont.execution.person import PersonResource


class WebHuman:
    """The page's answers, on the run's thread (see the module docstring)."""

    def __init__(
        self, inbox: Inbox, clock: Clock, hub: Any, live: bool, resources: tuple[str, ...]
    ) -> None:
        self.inbox, self.clock, self.hub = inbox, clock, hub
        self.resource_names = resources
        self.live = live
        """Whether job time runs with the wall clock while a question waits."""
        self.bus: Transport | None = None
        self.person: PersonResource | None = None
        self.waiting: str = ""
        """What the run waits for: "approval", "decision" or nothing."""
        self._answer: Any = None
        hub.on_action = lambda session, action: inbox.post(lambda: self.act(session, action))

    def attach(self, bus: Transport) -> None:
        """The run's bus: every message goes to the page, and the page's actions onto it."""
        self.bus = bus
        bus.add_sink(self.hub.sink)

    def perform_by(self, person: PersonResource) -> None:
        self.person = person

    # -- waiting for the page ----------------------------------------------------------------

    def _wait(self, what: str) -> Any:
        clock = self.clock
        was = clock.live if isinstance(clock, PacedClock) else None
        if isinstance(clock, PacedClock):
            clock.set_live(self.live)
        self.waiting, self._answer = what, None
        try:
            while self._answer is None:
                callback = self.inbox.wait(None)
                if callback is not None:
                    callback()
            return self._answer
        finally:
            self.waiting = ""
            if isinstance(clock, PacedClock) and was is not None:
                clock.set_live(was)

    def approve(self, request: ApprovalRequested) -> tuple[bool, tuple[Override, ...]]:
        answer: tuple[bool, tuple[Override, ...]] = self._wait("approval")
        return answer

    def decide(self, request: HumanDecisionRequested) -> str:
        answer: str = self._wait("decision")
        return answer

    # -- the page's actions, on the run's thread ---------------------------------------------

    def act(self, session: str, action: dict[str, Any]) -> None:
        kind = str(action.get("action", ""))
        sid = action.get("subtask")
        subtask = sid if isinstance(sid, int) and not isinstance(sid, bool) else 0
        detail = ""
        answer: Any = None
        if kind == "take-control":
            pass
        elif kind in ("approve", "reject") and self.waiting == "approval":
            overrides = _overrides(action.get("overrides"), self.resource_names)
            if overrides is None:
                self.hub.notify(session, "overrides must be subtask ids and resource names")
                return
            detail = " ".join(f"{o.subtask_id}={o.resource}" for o in overrides)
            answer = (kind == "approve", overrides if kind == "approve" else ())
        elif kind == "decide" and self.waiting == "decision":
            detail = str(action.get("decision", ""))
            if detail not in DECISIONS:
                self.hub.notify(session, f"expected one of {', '.join(DECISIONS)}")
                return
            answer = detail
        elif kind in ("done", "failed") and self.person is not None:
            current = self.person.current
            if current is None or current.subtask_id != subtask:
                self.hub.notify(session, f"subtask {subtask} is not the person's to report now")
                return
        else:
            self.hub.notify(session, f"{kind or 'that'} is not possible now")
            return
        if self.bus is not None:
            self.bus.publish(
                OperatorAction(
                    time_s=self.clock.now(), sender=HUMAN_INTERFACE, action=kind,
                    source=f"web:{session[:8]}", subtask_id=subtask, detail=detail,
                )
            )  # fmt: skip
        if kind == "done" and self.person is not None:
            self.person.done(subtask)
        elif kind == "failed" and self.person is not None:
            self.person.failed(subtask, "reported failed at the page")
        elif answer is not None:
            self._answer = answer


def _overrides(data: object, resources: tuple[str, ...]) -> tuple[Override, ...] | None:
    if data is None:
        return ()
    if not isinstance(data, dict):
        return None
    out = []
    for k, v in data.items():
        if not (isinstance(k, str) and k.isdigit() and isinstance(v, str) and v in resources):
            return None
        out.append(Override(subtask_id=int(k), resource=v))
    return tuple(out)
