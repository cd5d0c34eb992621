"""The executive's and the resources' messages: dispatch, progress, world model, job end."""

from __future__ import annotations

from symbiont.bus.messages.base import Message, Seconds, check_seconds


class Dispatch(Message, frozen=True, kw_only=True):
    """Executive -> the assigned resource (and the Monitor): perform this subtask now.

    ``elements`` are its elemental actions; ``expected_s`` the DTA's expected completion
    time, which the Monitor holds the subtask to (3.2.2); ``attempt`` counts restarts after
    a reallocation.
    """

    subtask_id: int
    elements: tuple[str, ...]
    resource: str
    expected_s: Seconds
    attempt: int = 1
    label: str = ""
    """How the subtask is shown (``8.1`` for a revision, ``SubtaskData.label``; empty: the
    id)."""

    def __post_init__(self) -> None:
        Message.__post_init__(self)
        check_seconds(self, "expected_s")


class SubtaskStarted(Message, frozen=True, kw_only=True):
    """Resource -> executive and Monitor: it has begun the dispatched subtask."""

    subtask_id: int
    resource: str


class SubtaskCompleted(Message, frozen=True, kw_only=True):
    """Resource -> executive and Monitor: the subtask ended after ``actual_s`` seconds.

    ``outcome`` is the resource's word for how it went ("success"); the Monitor checks the
    ADD LIST and compares ``actual_s`` with the expected time (3.1, fourth duty).
    """

    subtask_id: int
    resource: str
    actual_s: Seconds
    outcome: str = "success"

    def __post_init__(self) -> None:
        Message.__post_init__(self)
        check_seconds(self, "actual_s")


class SubtaskFailed(Message, frozen=True, kw_only=True):
    """Resource -> executive and Monitor: the resource gave up the subtask; ``reason`` why."""

    subtask_id: int
    resource: str
    reason: str


class SubtaskInterrupted(Message, frozen=True, kw_only=True):
    """Automated Monitor -> executive and the resource: stop the subtask now (3.2.1).

    Sent when the human answers "reallocate" or "replan" to a problem found while the subtask
    runs; ``reason`` is the decision and the problem.
    """

    subtask_id: int
    resource: str
    reason: str


class WorldModelUpdated(Message, frozen=True, kw_only=True):
    """Automated Monitor -> Job Planner (and all): the world model changed (3.2.3).

    After a subtask succeeds: its ADD and DELETE lists (``subtask_id`` set). After a fault:
    the correction read from the sensors (``subtask_id`` the subtask it happened in).
    """

    added: tuple[str, ...]
    deleted: tuple[str, ...]
    subtask_id: int | None = None


class FaultInjected(Message, frozen=True, kw_only=True):
    """Simulated cell -> all: a scenario's fault happened (``symbiont.execution.scenario``).

    Not a message of the report's symbiont: the record, in the log, of what the simulation
    did, so that a timeline shows the fault beside its detection. ``subtask_id`` 0: from the
    start of the run (a slow resource).
    """

    kind: str
    subtask_id: int
    detail: str = ""


class JobCompleted(Message, frozen=True, kw_only=True):
    """Executive -> all: every subtask is done and the goal holds; ``makespan_s`` it took."""

    job: str
    makespan_s: float


class JobAborted(Message, frozen=True, kw_only=True):
    """Executive (or any module that cannot go on) -> all: the job stops; ``reason`` why."""

    job: str
    reason: str


class ModuleStatus(Message, frozen=True, kw_only=True):
    """Executive -> human interface (and all): a module of the cell went away or came back.

    Modules announce themselves on a networked bus (``symbiont.bus.zenoh``); while one the run
    needs is gone the executive dispatches nothing and virtual time stands still, and when it
    is back a subtask it had not finished is dispatched again (``attempt`` + 1).
    """

    module: str
    present: bool
