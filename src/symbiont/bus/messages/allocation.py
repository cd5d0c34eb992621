"""The Dynamic Task Allocator's messages (2.3.8 and [10-12]): allocations, approval, overrides."""

from __future__ import annotations

from symbiont.bus.messages.base import Record, Reply, Request, Seconds, check_seconds
from symbiont.bus.messages.planning import TaskTreeData


class Assignment(Record, frozen=True):
    """The DTA's allocation of one subtask, with the time the Monitor will hold it to (3.2.2).

    ``alternative`` is the best other resource and ``alternative_s`` its expected seconds
    (both ``None`` when no other resource can do the subtask); ``reason`` says why this
    resource was chosen (the policy's criterion, a constraint, or the human's override);
    ``learning`` marks a subtask given to a resource to learn what it can do (3.1).
    """

    subtask_id: int
    resource: str
    expected_s: float
    alternative: str | None
    alternative_s: float | None
    reason: str
    learning: bool = False
    name: str = ""
    """The subtask's name (its actions), so that an interface can show what is allocated."""
    label: str = ""
    """How the subtask is shown (``8.1``); empty: its id."""


class Override(Record, frozen=True):
    """The human's choice of resource for one subtask, against the DTA's recommendation."""

    subtask_id: int
    resource: str


class AllocationRequested(Request, frozen=True, kw_only=True):
    """Executive or Automated Monitor -> DTA: allocate the subtasks of this task tree.

    Sent for a new plan, or for the subtasks of a plan fix (3.3). ``policy`` names an
    allocation policy ("" for the job's default). Answered by AllocationProposed.
    """

    task_tree: TaskTreeData
    policy: str = ""


class AllocationProposed(Reply, frozen=True, kw_only=True):
    """DTA -> requester: the recommended resource and expected time of every subtask.

    ``expected_makespan_s`` is the expected completion time of the whole allocation.
    """

    assignments: tuple[Assignment, ...]
    expected_makespan_s: Seconds
    policy: str
    refused: str = ""
    """Why overrides asked for could not be applied ('' if all were)."""

    def __post_init__(self) -> None:
        Reply.__post_init__(self)
        check_seconds(self, "expected_makespan_s")


class ApprovalRequested(Request, frozen=True, kw_only=True):
    """Executive -> human interface: approve this allocation before execution begins (3.3).

    Answered by AllocationApproved (possibly with overrides) or AllocationRejected.
    """

    assignments: tuple[Assignment, ...]
    expected_makespan_s: float
    resources: tuple[str, ...] = ()
    """The names an override may give."""
    note: str = ""
    """What changed since the last question: overrides applied, or refused and why. After
    overrides the revised allocation is asked about again, until approved as it stands."""


class AllocationApproved(Reply, frozen=True, kw_only=True):
    """Human interface -> executive: the human approves; ``overrides`` are the changes made.

    Empty ``overrides`` approve the recommendation as it stands.
    """

    overrides: tuple[Override, ...] = ()


class AllocationRejected(Reply, frozen=True, kw_only=True):
    """Human interface -> executive: the human refuses the allocation; the job stops."""

    reason: str


class AllocationOverridden(Request, frozen=True, kw_only=True):
    """Executive -> DTA: the human overrode these subtasks' resources before execution.

    The DTA pins them and recomputes the allocation of the rest (a handover cost may move
    others too); answered by AllocationProposed, the allocation executed.
    """

    overrides: tuple[Override, ...]


class ReallocateRequested(Request, frozen=True, kw_only=True):
    """Automated Monitor -> DTA: the human said "reallocate" this subtask (3.2.1, 3.2.2).

    ``to_resource`` is the resource the human chose ("" for the DTA's choice of another
    resource). The DTA reallocates it and recomputes the rest; answered by AllocationProposed
    for this subtask and those after it. The subtask then starts anew.
    """

    subtask_id: int
    to_resource: str = ""
