"""The Job Planner's messages (Section 2): goals, plans, their EMT and task tree, replans."""

from __future__ import annotations

from symbiont.bus.messages.base import Record, Reply, Request


class EmtRowData(Record, frozen=True):
    """One row of the Execution Monitoring Table (2.3.3) as canonical condition strings; its
    CONTINUING CONDITIONS travel once per condition, as ``ContinuingSpan``s beside the rows."""

    subtask: str
    preconditions: tuple[str, ...]
    add: tuple[str, ...]
    delete: tuple[str, ...]


class ContinuingSpan(Record, frozen=True):
    """A CONTINUING CONDITION of the EMT (3.2.1) and the rows it continues in: plan numbers
    ``first`` to ``last`` (1-based, inclusive) of the plan it comes with. Row k's continuing
    conditions are the spans covering k, newest (greatest ``first``) first."""

    condition: str
    first: int
    last: int


class SubtaskData(Record, frozen=True):
    """A subtask of the DTA task tree (2.3.8): its elemental actions, canonical strings.

    ``id`` is stable for the whole run; a subtask a recovery added has ``revision_of``, the
    id of the subtask whose problem it answers, and is shown as ``label`` (``8.1``;
    ``symbiont.execution.numbering``). An empty ``label`` is ``str(id)``.
    """

    id: int
    name: str
    elements: tuple[str, ...]
    revision_of: int | None = None
    label: str = ""

    @property
    def shown(self) -> str:
        """How every display names the subtask: ``8`` or ``8.1``."""
        return self.label or str(self.id)


class TaskTreeData(Record, frozen=True):
    """The DTA task tree (2.3.8): job -> subtasks -> elemental sub-subtasks."""

    job: str
    subtasks: tuple[SubtaskData, ...]


class GoalGiven(Request, frozen=True, kw_only=True):
    """Human interface -> Job Planner: the human states the job's goal (2.2.2).

    The Job Planner plans from its own world model; it answers PlanReady or PlanFailed.
    """

    job: str
    goal: tuple[str, ...]


class PlanRequested(Request, frozen=True, kw_only=True):
    """Executive (or any module) -> Job Planner: plan from ``state`` to ``goal`` (2.3).

    Sent at the start of a run with the job's environmental conditions (2.2.3); ``planner``
    names one of the planners of ``symbiont.planners`` ("" for the job's default).
    Answered by PlanReady or PlanFailed.
    """

    job: str
    goal: tuple[str, ...]
    state: tuple[str, ...]
    planner: str = ""


class PlanReady(Reply, frozen=True, kw_only=True):
    """Job Planner -> requester (and every subscriber): the job plan, its EMT and task tree.

    ``plan`` is the list of actions t_1..t_n (2.3); ``emt`` one row per action (2.3.3), which
    the Automated Monitor keeps, its continuing conditions once each in ``continuing_spans``;
    ``task_tree`` what the DTA allocates (2.3.8).
    """

    plan: tuple[str, ...]
    emt: tuple[EmtRowData, ...]
    task_tree: TaskTreeData
    continuing_spans: tuple[ContinuingSpan, ...] = ()


class PlanFailed(Reply, frozen=True, kw_only=True):
    """Job Planner -> requester: no plan reaches the goal; ``reason`` says why."""

    reason: str


class ReplanRequested(Request, frozen=True, kw_only=True):
    """Automated Monitor -> Job Planner: replan completely from the current world model (3.3).

    Sent after the human said "replan" and no plan fix applies (or the fixed plan does not
    replay). ``state`` is the Monitor's corrected world model, ``subtask_id`` the interrupted
    subtask, ``reason`` the problem. Answered by PlanReady or PlanFailed.
    """

    job: str
    state: tuple[str, ...]
    subtask_id: int
    reason: str
