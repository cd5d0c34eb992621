"""What happened in a run, in time: the one data model of every chart and report.

A ``Timeline`` is built from the run's messages alone (``TimelineBuilder`` is a bus sink,
``timeline_of`` reads an event log), so the Gantt PNG, the JSON report, ``symbiont log``
and a live chart all show the same thing:

* ``attempts``: every time a resource held the arm for a subtask -- the ones that
  succeeded, failed, were interrupted by the Monitor, were redone after their ADD LIST
  did not come true, or are still running;
* ``marks``: the incidents, each a fault (the simulated cell's), a detection (the
  Monitor's Discrepancy or Overrun), a decision (who answered what) and a recovery (the
  plan revised: how);
* ``handovers``: the arm passing from one resource to another (2.3.8's handover cost).

Times are on the run's clock (``time_s`` of the messages). ``waiting_s`` is the time the
run waited for the human's answers on that clock: 0 in virtual time, where an answer takes
no simulated time.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field, replace

from symbiont.bus.messages import (
    AllocationApproved,
    AllocationRejected,
    ApprovalRequested,
    Discrepancy,
    Dispatch,
    FaultInjected,
    HumanDecision,
    HumanDecisionRequested,
    JobAborted,
    JobCompleted,
    Message,
    Overrun,
    PlanReady,
    PlanRevised,
    SubtaskCompleted,
    SubtaskFailed,
    SubtaskInterrupted,
    SubtaskStarted,
)
from symbiont.bus.messages.run import RunInterrupted, RunResumed

ATTEMPT_OUTCOMES = ("success", "failure", "interrupted", "redone", "running")
MARK_KINDS = ("fault", "detection", "decision", "recovery", "journal")
"""``journal``: the run stopped (a signal) or was resumed from its journal (issue 12)."""


@dataclass(frozen=True, slots=True)
class Attempt:
    """One resource's hold of the arm for one subtask."""

    subtask_id: int
    label: str
    """``8`` or ``8.1`` (``symbiont.execution.numbering``)."""
    name: str
    resource: str
    attempt: int
    start_s: float
    end_s: float
    expected_s: float
    outcome: str
    """``ATTEMPT_OUTCOMES``: ``redone`` -- it ended, but the Monitor found its ADD LIST false
    and the human had it redone or replanned."""


@dataclass(frozen=True, slots=True)
class Mark:
    """An incident's moment: a fault, a detection, a decision or a recovery."""

    time_s: float
    kind: str
    subtask_id: int
    label: str
    text: str


@dataclass(frozen=True, slots=True)
class Handover:
    """The arm passes from one resource to the other."""

    time_s: float
    from_resource: str
    to_resource: str


@dataclass(frozen=True, slots=True)
class Timeline:
    """A run in time (see the module docstring)."""

    attempts: tuple[Attempt, ...]
    marks: tuple[Mark, ...]
    handovers: tuple[Handover, ...]
    resources: tuple[str, ...]
    end_s: float
    outcome: str
    """``completed``, ``aborted`` or ``running``."""
    reason: str = ""
    waiting_s: float = 0.0

    def busy_s(self) -> dict[str, float]:
        """Seconds each resource held the arm, every attempt counted."""
        out = dict.fromkeys(self.resources, 0.0)
        for a in self.attempts:
            out[a.resource] = out.get(a.resource, 0.0) + a.end_s - a.start_s
        return out

    def done(self) -> dict[str, int]:
        """Subtasks each resource completed."""
        out = dict.fromkeys(self.resources, 0)
        for a in self.attempts:
            if a.outcome == "success":
                out[a.resource] = out.get(a.resource, 0) + 1
        return out


@dataclass(slots=True)
class TimelineBuilder:
    """Builds a ``Timeline`` from messages as they are sent (add it to a bus as a sink)."""

    attempts: list[Attempt] = field(default_factory=list)
    marks: list[Mark] = field(default_factory=list)
    handovers: list[Handover] = field(default_factory=list)
    resources: list[str] = field(default_factory=list)
    names: dict[int, str] = field(default_factory=dict)
    labels: dict[int, str] = field(default_factory=dict)
    open: dict[int, int] = field(default_factory=dict)
    """Subtask id -> index in ``attempts`` of its running attempt."""
    dispatched: dict[int, Dispatch] = field(default_factory=dict)
    holder: str | None = None
    now: float = 0.0
    end: JobCompleted | JobAborted | None = None
    asked_at: float | None = None
    waiting_s: float = 0.0
    pending: int = 0
    """The subtask of the question being answered."""

    def label(self, subtask_id: int) -> str:
        return self.labels.get(subtask_id, str(subtask_id))

    def __call__(self, m: Message) -> None:
        self.now = max(self.now, m.time_s)
        if isinstance(m, PlanReady | PlanRevised):
            for s in m.task_tree.subtasks:
                self.names[s.id] = s.name
                self.labels[s.id] = s.shown
        if isinstance(m, PlanRevised):
            text = m.reason if m.reason.startswith(m.kind) else f"{m.kind}: {m.reason}"
            self._mark(m.time_s, "recovery", self.pending, text if m.reason else m.kind)
        elif isinstance(m, Dispatch):
            self._resource(m.resource)
            self.dispatched[m.subtask_id] = m
            if self.holder is not None and m.resource != self.holder:
                self.handovers.append(Handover(m.time_s, self.holder, m.resource))
            self.holder = m.resource
        elif isinstance(m, SubtaskStarted):
            d = self.dispatched.get(m.subtask_id)
            self.open[m.subtask_id] = len(self.attempts)
            self.attempts.append(
                Attempt(
                    m.subtask_id,
                    self.label(m.subtask_id),
                    self.names.get(m.subtask_id, " + ".join(d.elements) if d else ""),
                    m.resource,
                    d.attempt if d else 1,
                    m.time_s,
                    m.time_s,
                    d.expected_s if d else 0.0,
                    "running",
                )
            )
        elif isinstance(m, SubtaskCompleted):
            self._close(m.subtask_id, m.time_s, "failure" if m.outcome == "failure" else "success")
        elif isinstance(m, SubtaskFailed):
            self._close(m.subtask_id, m.time_s, "failure")
        elif isinstance(m, SubtaskInterrupted):
            if m.subtask_id in self.open:
                self._close(m.subtask_id, m.time_s, "interrupted")
            else:  # it had ended: the Monitor found its ADD LIST false afterwards
                for k in range(len(self.attempts) - 1, -1, -1):
                    if self.attempts[k].subtask_id == m.subtask_id:
                        self.attempts[k] = replace(self.attempts[k], outcome="redone")
                        break
        elif isinstance(m, FaultInjected):
            self._mark(m.time_s, "fault", m.subtask_id, f"{m.kind} {m.detail}".strip())
        elif isinstance(m, Discrepancy):
            self._mark(m.time_s, "detection", m.subtask_id, f"{m.check} {m.condition}")
        elif isinstance(m, Overrun):
            text = f"overrun: {m.elapsed_s:.1f} s of {m.expected_s:.1f} s expected"
            self._mark(m.time_s, "detection", m.subtask_id, text)
        elif isinstance(m, HumanDecisionRequested | ApprovalRequested):
            self.asked_at = m.time_s
            if isinstance(m, HumanDecisionRequested):
                self.pending = m.subtask_id
        elif isinstance(m, HumanDecision | AllocationApproved | AllocationRejected):
            if self.asked_at is not None:
                self.waiting_s += m.time_s - self.asked_at
                self.asked_at = None
            if isinstance(m, HumanDecision):
                text = f"{m.decided_by}: {m.decision}"
                self._mark(m.time_s, "decision", self.pending, text)
        elif isinstance(m, RunInterrupted):
            self._mark(m.time_s, "journal", m.subtask_id, f"interrupted by {m.signal}")
        elif isinstance(m, RunResumed):
            found = f": subtask in flight {m.finding}" if m.subtask_id else ""
            self._mark(m.time_s, "journal", m.subtask_id, f"resumed after line {m.lines}{found}")
        elif isinstance(m, JobCompleted | JobAborted) and self.end is None:
            self.end = m
            for sid in list(self.open):
                self._close(sid, m.time_s, "interrupted")

    def _resource(self, name: str) -> None:
        if name and name not in self.resources:
            self.resources.append(name)

    def _mark(self, time_s: float, kind: str, subtask_id: int, text: str) -> None:
        self.marks.append(Mark(time_s, kind, subtask_id, self.label(subtask_id), text))

    def _close(self, subtask_id: int, time_s: float, outcome: str) -> None:
        k = self.open.pop(subtask_id, None)
        if k is not None:
            self.attempts[k] = replace(self.attempts[k], end_s=time_s, outcome=outcome)

    def timeline(self, resources: Iterable[str] = ()) -> Timeline:
        """The timeline so far; ``resources`` first, in their order (lanes with no work too)."""
        lanes = list(dict.fromkeys((*resources, *self.resources)))
        attempts = tuple(
            replace(a, end_s=self.now) if a.outcome == "running" else a for a in self.attempts
        )
        end = self.end
        outcome = "completed" if isinstance(end, JobCompleted) else "aborted" if end else "running"
        return Timeline(
            attempts,
            tuple(self.marks),
            tuple(self.handovers),
            tuple(lanes),
            end.time_s if end is not None else self.now,
            outcome,
            end.reason if isinstance(end, JobAborted) else "",
            self.waiting_s,
        )


def timeline_of(events: Iterable[Message], resources: Iterable[str] = ()) -> Timeline:
    """The timeline of a run's messages (an event log read back)."""
    builder = TimelineBuilder()
    for m in events:
        builder(m)
    return builder.timeline(resources)
