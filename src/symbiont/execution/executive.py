"""The executive: asks for the plan and its allocation, gets approval, runs the subtasks.

Program flow::

    start
      request PlanRequested(goal, environmental state)    -> PlanReady | PlanFailed (abort)
      request AllocationRequested(task tree, policy)      -> AllocationProposed
      request ApprovalRequested(allocation)               -> AllocationApproved | Rejected (abort)
        with overrides: request AllocationOverridden      -> AllocationProposed
      publish WorldModelUpdated(the environmental state)  -- the log's starting point
      for each subtask in plan order, one at a time on the one arm:
        (after handover_s when the arm passes to another resource)
        publish Dispatch(subtask, resource, expected time)
        wait for SubtaskCompleted
          success: apply its EMT ADD/DELETE lists to the world model (3.2.3),
                   publish WorldModelUpdated
          failure: publish JobAborted
      the plan ran out: with a Monitor, request GoalCheckRequested -> GoalChecked (it may
        revise the plan: carry on; or abort); without, the goal must hold in the world model
      the goal holds: publish JobCompleted(makespan), else JobAborted

The Automated Monitor (issue 5) takes over the world-model updates and the checks; until then
the executive keeps the world model from each subtask's EMT row.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import partial

import msgspec

from symbiont.bus.bus import Bus
from symbiont.bus.clock import Clock
from symbiont.bus.messages import (
    EXECUTIVE,
    AllocationApproved,
    AllocationOverridden,
    AllocationProposed,
    AllocationRequested,
    ApprovalRequested,
    Assignment,
    Dispatch,
    EmtRowData,
    GoalChecked,
    GoalCheckRequested,
    JobAborted,
    JobCompleted,
    ModuleStatus,
    Override,
    PlanReady,
    PlanRequested,
    PlanRevised,
    SubtaskCompleted,
    SubtaskData,
    SubtaskFailed,
    SubtaskInterrupted,
    WorldModelUpdated,
)
from symbiont.execution.cell import Scheduler
from symbiont.execution.convert import conditions_from, patterns_from
from symbiont.job import Job
from symbiont.planning.steps import apply_lists
from symbiont.planning.unify import Unifier
from symbiont.planning.world import WorldModel, satisfy

MAX_APPROVAL_ROUNDS = 50
"""How many times the human may revise the allocation before approving it as it stands."""


@dataclass(frozen=True, slots=True)
class ExecutiveOptions:
    planner: str = "goalstack"
    policy: str = ""
    handover_s: float = 0.0
    monitored: bool = False
    """With an Automated Monitor the executive waits for its WorldModelUpdated after each
    subtask, and follows its SubtaskInterrupted and PlanRevised (3.2.1, 3.3)."""
    resources: tuple[str, ...] = ()
    """The resources' names, which an override may give."""


class Executive:
    """Drives one job through the bus (see the module docstring)."""

    def __init__(
        self,
        bus: Bus,
        clock: Clock,
        scheduler: Scheduler,
        job: Job,
        options: ExecutiveOptions,
    ) -> None:
        self.bus, self.clock, self.scheduler = bus, clock, scheduler
        self.job, self.options = job, options
        self.world = WorldModel(job.problem.state)
        self.subtasks: tuple[SubtaskData, ...] = ()
        self.rows: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {}
        self.assignments: dict[int, Assignment] = {}
        self.index = 0
        self.holder: str | None = None
        self.started_at = 0.0
        self.finished = False
        self.plan: PlanReady | None = None
        self.emt: tuple[EmtRowData, ...] = ()
        self.attempt = 1
        self.missing: set[str] = set()
        """Modules of the cell that went away: nothing is dispatched until they are back."""
        self.held: Callable[[], None] | None = None
        self.in_flight: Dispatch | None = None
        self.attempts: dict[int, int] = {}
        """Dispatches of each subtask so far: a subtask that a recovery re-uses is tried again
        under its own id (``symbiont.execution.numbering``)."""
        bus.subscribe(SubtaskCompleted, self.completed)
        bus.subscribe(SubtaskFailed, self.gave_up)
        if options.monitored:
            bus.subscribe(WorldModelUpdated, self.recorded)
            bus.subscribe(SubtaskInterrupted, self.interrupted)
            bus.subscribe(PlanRevised, self.revised)

    def _now(self) -> float:
        return self.clock.now()

    def abort(self, reason: str) -> None:
        self.finished = True
        self.in_flight = None
        self.bus.publish(
            JobAborted(time_s=self._now(), sender=EXECUTIVE, job=self.job.name, reason=reason)
        )

    def start(self) -> None:
        now = self._now()
        reply = self.bus.request(
            PlanRequested(
                time_s=now,
                sender=EXECUTIVE,
                job=self.job.name,
                goal=(str(self.job.problem.goal),),
                state=tuple(str(c) for c in self.job.problem.state),
                planner=self.options.planner,
            )
        )
        if not isinstance(reply, PlanReady):
            self.abort(f"no plan: {getattr(reply, 'reason', reply)}")
            return
        self.plan = reply
        self.emt = reply.emt
        self.subtasks = reply.task_tree.subtasks
        # each element's EMT row, by its position in the plan
        self.rows = {}
        proposal = self.bus.request(
            AllocationRequested(
                time_s=now, sender=EXECUTIVE, task_tree=reply.task_tree, policy=self.options.policy
            )
        )
        assert isinstance(proposal, AllocationProposed)
        # 3.3: "once human approval is obtained"; overrides are shown revised and asked again
        overrides: dict[int, Override] = {}
        note = ""
        for revision in range(MAX_APPROVAL_ROUNDS + 1):
            if revision == MAX_APPROVAL_ROUNDS:  # answers that revise for ever (decisions.md)
                self.abort(
                    f"the allocation was not approved as it stands after"
                    f" {MAX_APPROVAL_ROUNDS} revisions"
                )
                return
            answer = self.bus.request(
                ApprovalRequested(
                    time_s=now,
                    sender=EXECUTIVE,
                    assignments=proposal.assignments,
                    expected_makespan_s=proposal.expected_makespan_s,
                    resources=self.options.resources,
                    note=note,
                )
            )
            if not isinstance(answer, AllocationApproved):
                self.abort(f"the allocation was not approved ({getattr(answer, 'reason', '')})")
                return
            fresh = [o for o in answer.overrides if overrides.get(o.subtask_id) != o]
            if not fresh:  # approved as it stands (overrides already applied are no change)
                break
            overrides.update({o.subtask_id: o for o in fresh})
            before = {a.subtask_id: a.resource for a in proposal.assignments}
            proposal = self.bus.request(
                AllocationOverridden(
                    time_s=now, sender=EXECUTIVE, overrides=tuple(overrides.values())
                )
            )
            assert isinstance(proposal, AllocationProposed)
            changed = ", ".join(f"{o.subtask_id}={o.resource}" for o in fresh)
            asked = {o.subtask_id for o in fresh}
            moved = [
                f"{a.label or a.subtask_id} to {a.resource}"
                for a in proposal.assignments
                if a.subtask_id not in asked and before.get(a.subtask_id) != a.resource
            ]  # the DTA re-allocates around an override (a handover saved): said, not silent
            note = (
                f"not applied ({changed}): {proposal.refused}"
                if proposal.refused
                else f"revised with {changed}"
                + (f"; the allocator also moved {', '.join(moved)}" if moved else "")
            )
            if proposal.refused:
                for o in fresh:
                    overrides.pop(o.subtask_id, None)
        self.assignments = {a.subtask_id: a for a in proposal.assignments}
        self.bus.publish(
            WorldModelUpdated(
                time_s=now,
                sender=EXECUTIVE,
                added=tuple(str(c) for c in self.job.problem.state),
                deleted=(),
            )
        )
        self.started_at = now
        self.dispatch_next()

    def dispatch_next(self) -> None:
        if self.index >= len(self.subtasks):
            self.finish()
            return
        subtask = self.subtasks[self.index]
        assignment = self.assignments[subtask.id]
        delay = 0.0
        if self.holder is not None and assignment.resource != self.holder:
            delay = self.options.handover_s
        self.holder = assignment.resource

        self.scheduler.after(delay, partial(self._send, subtask, assignment))

    def _send(self, subtask: SubtaskData, assignment: Assignment) -> None:
        self.attempts[subtask.id] = self.attempts.get(subtask.id, 0) + 1
        self.in_flight = Dispatch(
            time_s=self._now(),
            sender=EXECUTIVE,
            subtask_id=subtask.id,
            elements=subtask.elements,
            resource=assignment.resource,
            expected_s=assignment.expected_s,
            attempt=self.attempts[subtask.id],
            label=subtask.label,
        )
        self.bus.publish(self.in_flight)

    def module_lost(self, module: str) -> None:
        """A module of the cell went away: stop dispatching and tell the human."""
        if self.finished or module in self.missing:
            return
        self.missing.add(module)
        self.bus.publish(
            ModuleStatus(time_s=self._now(), sender=EXECUTIVE, module=module, present=False)
        )

    def module_back(self, module: str, resources: tuple[str, ...] = ()) -> None:
        """A module came back: tell the human; carry on, dispatching again what it had."""
        if module not in self.missing:
            return
        self.missing.discard(module)
        self.bus.publish(
            ModuleStatus(time_s=self._now(), sender=EXECUTIVE, module=module, present=True)
        )
        if self.missing or self.finished:
            return
        if self.held is not None:
            held, self.held = self.held, None
            held()
        elif self.in_flight is not None and self.in_flight.resource in resources:
            self.attempt = self.in_flight.attempt + 1  # its work died with the module
            self.in_flight = msgspec.structs.replace(
                self.in_flight, time_s=self._now(), attempt=self.attempt
            )
            self.bus.publish(self.in_flight)

    def completed(self, message: SubtaskCompleted) -> None:
        if self.in_flight is not None and message.subtask_id == self.in_flight.subtask_id:
            self.in_flight = None
        if self.finished or self.index >= len(self.subtasks):
            return
        subtask = self.subtasks[self.index]
        if message.subtask_id != subtask.id:
            return
        if message.outcome == "failure":
            self.abort(f"subtask {subtask.id} {subtask.name} failed on {message.resource}")
            return
        if self.options.monitored:
            return  # the Monitor checks the ADD LIST and records the world model
        first = sum(len(s.elements) for s in self.subtasks[: self.index])
        added: list[str] = []
        deleted: list[str] = []
        for row in self.emt[first : first + len(subtask.elements)]:
            apply_lists(
                patterns_from(row.delete, "EMT"), conditions_from(row.add, "EMT"), self.world
            )
            added += row.add
            deleted += row.delete
        self.bus.publish(
            WorldModelUpdated(
                time_s=self._now(),
                sender=EXECUTIVE,
                added=tuple(added),
                deleted=tuple(deleted),
                subtask_id=subtask.id,
            )
        )
        self.index += 1
        self.dispatch_next()

    def gave_up(self, message: SubtaskFailed) -> None:
        """A resource gave the subtask up: the Monitor asks the human what now (3.2.1);
        without a Monitor the job stops."""
        if self.finished or self.options.monitored or self.index >= len(self.subtasks):
            return
        subtask = self.subtasks[self.index]
        if message.subtask_id == subtask.id:
            self.abort(f"subtask {subtask.id} {subtask.name} failed on {message.resource}")

    def recorded(self, message: WorldModelUpdated) -> None:
        """The Monitor accepted the current subtask and updated the world model."""
        if message.sender == EXECUTIVE:
            return
        apply_lists(
            patterns_from(message.deleted, "WorldModelUpdated"),
            conditions_from(message.added, "WorldModelUpdated"),
            self.world,
        )
        if self.finished or self.index >= len(self.subtasks):
            return
        if message.subtask_id != self.subtasks[self.index].id:
            return  # a correction from the readings (3.2.3), not the end of a subtask
        self.in_flight = None
        self.index += 1
        self.dispatch_next()

    def interrupted(self, message: SubtaskInterrupted) -> None:
        """The Monitor stopped the current subtask; a PlanRevised follows, or the job ends."""

    def revised(self, message: PlanRevised) -> None:
        """Carry on with the Monitor's remainder of the job (3.3)."""
        if self.finished:
            return
        self.in_flight = None
        self.subtasks = message.task_tree.subtasks
        self.emt = message.emt
        self.assignments.update({a.subtask_id: a for a in message.assignments})
        self.index = 0
        self.world = WorldModel(self.world)
        self.dispatch_next()

    def redispatch(self) -> None:
        """The subtask in flight was not done (found on resuming the run): send it again
        (its attempt + 1)."""
        self.in_flight = None
        self.dispatch_next()

    def finish(self) -> None:
        """The plan has run out: with a Monitor, it checks the goal (and may revise the plan
        or abort the job); without one, the world model must hold the goal."""
        goal = self.job.problem.goal
        if self.options.monitored:
            reply = self.bus.request(
                GoalCheckRequested(time_s=self._now(), sender=EXECUTIVE, job=self.job.name)
            )
            verdict = reply.verdict if isinstance(reply, GoalChecked) else "aborted"
            if verdict != "holds":
                self.finished = verdict == "aborted"  # else a PlanRevised follows
                return
        elif satisfy(self.world, goal, Unifier(self.job.problem.types), {}) is None:
            self.abort(f"the plan ran out with the goal {goal} false in the world model")
            return
        self.finished = True
        self.bus.publish(
            JobCompleted(
                time_s=self._now(),
                sender=EXECUTIVE,
                job=self.job.name,
                makespan_s=self._now() - self.started_at,
            )
        )
