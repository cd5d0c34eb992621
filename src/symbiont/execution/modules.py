"""The Job Planner, the Dynamic Task Allocator and the human interface as bus modules.

Each module talks only through messages (Section 4); its program flow is its docstring.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

from symbiont.allocation.allocator import Allocation, allocate, reallocate
from symbiont.allocation.exploration import Explorer
from symbiont.allocation.policies import DEFAULT_POLICY
from symbiont.allocation.resources import Resources
from symbiont.bus.bus import Bus
from symbiont.bus.clock import Clock
from symbiont.bus.messages import (
    DYNAMIC_TASK_ALLOCATOR,
    HUMAN_INTERFACE,
    JOB_PLANNER,
    AllocationApproved,
    AllocationOverridden,
    AllocationProposed,
    AllocationRejected,
    AllocationRequested,
    ApprovalRequested,
    HumanDecision,
    HumanDecisionRequested,
    Override,
    PlanFailed,
    PlanReady,
    PlanRequested,
    ReallocateRequested,
    Reply,
    TaskTreeData,
)
from symbiont.errors import AllocationError, SymbiontError
from symbiont.execution.convert import (
    assignments_data,
    conditions_from,
    emt_data,
    spans_data,
    tree_data,
    tree_from_data,
)
from symbiont.job import Job
from symbiont.planners import PLANNERS
from symbiont.planning.emt import build_emt
from symbiont.planning.problem import Limits
from symbiont.planning.task_tree import TaskTree, build_task_tree


class JobPlannerModule:
    """The Job Planner (Fig. 5).

    waits for PlanRequested(goal, state, planner)
      plans from that state with the job's rules, types and difficulties (2.3)
      builds the EMT (2.3.3) and the task tree (2.3.8)
      replies PlanReady(plan, EMT, task tree), or PlanFailed(reason)
    """

    def __init__(self, bus: Bus, clock: Clock, job: Job, limits: Limits) -> None:
        self.bus, self.clock, self.job, self.limits = bus, clock, job, limits
        bus.respond(PlanRequested, self.plan)

    def plan(self, request: PlanRequested) -> Reply:
        now = self.clock.now()
        cid = request.correlation_id
        try:
            state = conditions_from(request.state, "PlanRequested.state")
        except SymbiontError as e:
            return PlanFailed(time_s=now, sender=JOB_PLANNER, correlation_id=cid, reason=str(e))
        problem = replace(self.job.problem, state=state)
        planner = PLANNERS.get(request.planner or "goalstack")
        if planner is None:
            reason = f"no planner named {request.planner!r}"
            return PlanFailed(time_s=now, sender=JOB_PLANNER, correlation_id=cid, reason=reason)
        result = planner.plan(problem, self.limits)
        if not result.solved:
            return PlanFailed(
                time_s=now, sender=JOB_PLANNER, correlation_id=cid, reason=result.reason
            )
        tree = build_task_tree(self.job.name, result.steps, self.job.groupings)
        emt = build_emt(result.steps)
        return PlanReady(
            time_s=now,
            sender=JOB_PLANNER,
            correlation_id=cid,
            plan=result.plan,
            emt=emt_data(emt),
            task_tree=tree_data(tree),
            continuing_spans=spans_data(emt),
        )


class AllocatorModule:
    """The Dynamic Task Allocator (Fig. 6).

    waits for AllocationRequested(task tree, policy)
      allocates every subtask by the policy; replies AllocationProposed
    waits for AllocationOverridden(overrides) -- the human's changes before execution
      pins them, recomputes the rest; replies AllocationProposed
    waits for ReallocateRequested(subtask, resource) -- the human's "reallocate" (3.2.1)
      gives the subtask to that (or the other) resource, recomputes the rest of the job
      from the resource holding the arm; replies AllocationProposed for the rest

    With an ``explorer`` (``exploration.Explorer``), the job's first allocation and the
    human's overrides of it explore within the budget; every later one exploits.
    """

    def __init__(
        self,
        bus: Bus,
        clock: Clock,
        resources: Resources | Callable[[], Resources],
        policy: str,
        explorer: Explorer | None = None,
    ):
        """``resources`` may be a function giving the current capability parameters (a
        ``Learner``'s, 3.1), asked at every allocation."""
        self.bus, self.clock = bus, clock
        self._resources = resources
        self.policy = policy or DEFAULT_POLICY
        self.explorer = explorer
        self._exploring = False
        self.tree: TaskTree | None = None
        self.tree_data: TaskTreeData | None = None
        self.allocation: Allocation | None = None
        self.holder: str | None = None
        bus.respond(AllocationRequested, self.allocate)
        bus.respond(AllocationOverridden, self.override)
        bus.respond(ReallocateRequested, self.reallocate)

    @property
    def resources(self) -> Resources:
        r = self._resources
        return r if isinstance(r, Resources) else r()

    def _proposed(self, cid: str, allocation: Allocation, refused: str = "") -> AllocationProposed:
        self.allocation = allocation
        return AllocationProposed(
            time_s=self.clock.now(),
            sender=DYNAMIC_TASK_ALLOCATOR,
            correlation_id=cid,
            assignments=assignments_data(allocation, self.tree_data),
            expected_makespan_s=allocation.expected_makespan_s,
            policy=allocation.policy,
            refused=refused,
        )

    def allocate(self, request: AllocationRequested) -> Reply:
        first = self.tree is None
        self.tree_data = request.task_tree
        self.tree = tree_from_data(request.task_tree)
        policy = request.policy or self.policy
        self._exploring = first and self.explorer is not None
        if self._exploring and self.explorer is not None:
            allocation = self.explorer(self.tree, policy)
        else:
            allocation = allocate(self.tree, self.resources, policy)
        return self._proposed(request.correlation_id, allocation)

    def override(self, request: AllocationOverridden) -> Reply:
        if self.tree is None or self.allocation is None:
            raise SymbiontError("AllocationOverridden before any AllocationRequested")
        overrides = {o.subtask_id: o.resource for o in request.overrides}
        try:
            if self._exploring and self.explorer is not None:
                allocation = self.explorer(self.tree, self.allocation.policy, overrides)
            else:
                allocation = allocate(self.tree, self.resources, self.allocation.policy, overrides)
        except AllocationError as e:  # the allocation stands; the human is told why
            return self._proposed(request.correlation_id, self.allocation, str(e))
        return self._proposed(request.correlation_id, allocation)

    def reallocate(self, request: ReallocateRequested) -> Reply:
        if self.tree is None or self.allocation is None:
            raise SymbiontError("ReallocateRequested before any AllocationRequested")
        current = self.allocation.assignment(request.subtask_id).resource
        resources = self.resources
        to = request.to_resource or next((r for r in resources.names if r != current), current)
        try:
            allocation = reallocate(
                self.allocation, self.tree, resources, request.subtask_id, to, self.holder
            )
        except AllocationError:  # the other resource cannot do it: it starts anew where it was
            allocation = reallocate(
                self.allocation, self.tree, resources, request.subtask_id, current, self.holder
            )
        return self._proposed(request.correlation_id, allocation)


Approver = Callable[[ApprovalRequested], tuple[bool, tuple[Override, ...]]]
"""The human's answer to an allocation: approve or not, and any overrides."""


Decider = Callable[[HumanDecisionRequested], str]
"""The human's answer to a suspected problem: ignore, reallocate or replan (3.2.1)."""


class NoAnswer(Exception):  # noqa: N818 -- the event, not an error of the program
    """A decider can get no answer (piped answers ran out): the job is aborted, with this
    as the reason."""


class HumanInterface:
    """The Presenter/Interpreter: the human's side of the conversation.

    waits for ApprovalRequested(allocation)
      presents it; replies AllocationApproved(overrides) or AllocationRejected
    waits for HumanDecisionRequested(problem) from the Automated Monitor
      presents it; replies HumanDecision(ignore | reallocate | replan)
    """

    def __init__(
        self,
        bus: Bus,
        clock: Clock,
        approver: Approver,
        decider: Decider | None = None,
        decided_by: str = "human",
    ) -> None:
        self.bus, self.clock, self.approver = bus, clock, approver
        self.decider = decider or replan
        self.decided_by = decided_by
        bus.respond(ApprovalRequested, self.approve)
        bus.respond(HumanDecisionRequested, self.decide)

    def decide(self, request: HumanDecisionRequested) -> Reply:
        """The decider's answer; the only option, if there is one only (the system's); abort
        when the decider has no more answers (``NoAnswer``)."""
        now, cid = self.clock.now(), request.correlation_id
        if len(request.options) == 1:
            return HumanDecision(
                time_s=now,
                sender=HUMAN_INTERFACE,
                correlation_id=cid,
                decision=request.options[0],
                decided_by="system",
                reason="the only choice that can act",
            )
        try:
            decision = self.decider(request)  # then the time: the answer is sent when given
        except NoAnswer as e:
            return HumanDecision(
                time_s=self.clock.now(),
                sender=HUMAN_INTERFACE,
                correlation_id=cid,
                decision="abort",
                decided_by=self.decided_by,
                reason=str(e),
            )
        return HumanDecision(
            time_s=self.clock.now(),
            sender=HUMAN_INTERFACE,
            correlation_id=cid,
            decision=decision,
            decided_by=self.decided_by,
        )

    def approve(self, request: ApprovalRequested) -> Reply:
        ok, overrides = self.approver(request)
        now, cid = self.clock.now(), request.correlation_id
        if not ok:
            return AllocationRejected(
                time_s=now, sender=HUMAN_INTERFACE, correlation_id=cid, reason="the human said no"
            )
        return AllocationApproved(
            time_s=now, sender=HUMAN_INTERFACE, correlation_id=cid, overrides=overrides
        )


def replan(request: HumanDecisionRequested) -> str:
    """With no decider: every problem is replanned."""
    return "replan"


def approve_all(request: ApprovalRequested) -> tuple[bool, tuple[Override, ...]]:
    """``--approve``: the human accepts every recommendation as it stands."""
    return True, ()
