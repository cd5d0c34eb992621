"""The Automated Monitor (Section 3) as a module on the bus.

Program flow (Fig. 7)::

    on PlanReady: keep the plan, its EMT (3.2.1) and its task tree
    on Dispatch: note the expected time (3.2.2); check the subtask's PRECONDITIONS
    every sample_s while it runs: check its CONTINUING CONDITIONS and the elapsed time
      against the expected time times (1 + tolerance)
    on SubtaskCompleted: check its ADD LIST ("object not grasped as expected", 3.4);
      learn from the resource's performance (3.1, fourth duty); if all is well, apply its
      ADD and DELETE lists to the world model and publish WorldModelUpdated (3.2.3)
    on a condition that fails or an overrun: publish Discrepancy or Overrun and ask the
      human (HumanDecisionRequested -> HumanDecision, 3.2.1):
        ignore      carry on
        reallocate  interrupt the subtask, ReallocateRequested to the DTA, PlanRevised:
                    the subtask starts anew on the other resource
        replan      interrupt the subtask, correct the world model from the readings
                    (3.2.3), recover (3.3: a plan fix, else the latest still-valid point of
                    the plan, else a complete replan), allocate the new subtasks, ask for
                    approval, PlanRevised

Only conditions the sensor model can see are checked (a condition type without V sets is
unmonitorable, 3.2.1). Each discrepancy is asked about once per subtask.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any, Protocol

from symbiont.bus.bus import InProcessBus
from symbiont.bus.clock import Clock
from symbiont.bus.messages import (
    AUTOMATED_MONITOR,
    AllocationApproved,
    AllocationOverridden,
    AllocationProposed,
    AllocationRequested,
    ApprovalRequested,
    Discrepancy,
    Dispatch,
    ExpectedReading,
    HumanDecision,
    HumanDecisionRequested,
    JobAborted,
    Overrun,
    PlanReady,
    PlanRevised,
    ReallocateRequested,
    SensorReading,
    SubtaskCompleted,
    SubtaskInterrupted,
    WorldModelUpdated,
)
from symbiont.execution.cell import Scheduler
from symbiont.execution.convert import emt_data, tree_data
from symbiont.job import Job
from symbiont.language.terms import Condition
from symbiont.planning.emt import build_emt
from symbiont.planning.steps import PlanStep, apply_lists
from symbiont.planning.task_tree import Subtask, TaskTree, build_task_tree
from symbiont.planning.validate import validate_plan
from symbiont.planning.world import WorldModel
from symbiont.recovery.fixes import ConditionCheck
from symbiont.recovery.repair import recover


class Sensors(Protocol):
    """What the Monitor needs of the sensor suite: one frame of readings (3.2.1)."""

    def read(self) -> Mapping[str, Any]: ...


@dataclass(slots=True)
class Incident:
    """One problem of a run: what happened, what the Monitor saw, what the human said."""

    time_s: float
    subtask_id: int
    check: str
    condition: str
    decision: str = ""
    recovery: str = ""
    latency_s: float = 0.0
    detail: str = ""


@dataclass(slots=True)
class _Running:
    dispatch: Dispatch
    subtask: Subtask
    steps: tuple[PlanStep, ...]
    start_s: float
    asked: set[str] = field(default_factory=set)
    over: bool = False
    stopped: bool = False


@dataclass(frozen=True, slots=True)
class MonitorOptions:
    sample_s: float = 1.0
    time_tolerance: float = 4.0
    """An overrun is elapsed > expected * (1 + tolerance). Retries are geometric, so a
    fault-free subtask takes over 3x its expected time now and then; 5x is a real problem."""
    planner: str = "search"


class AutomatedMonitor:
    """Detection, the human's decisions, recovery and the world model (see the docstring)."""

    def __init__(
        self,
        bus: InProcessBus,
        clock: Clock,
        scheduler: Scheduler,
        job: Job,
        model: object,
        sensors: Sensors,
        fixes: object,
        options: MonitorOptions,
        learn: Callable[[SubtaskCompleted, Dispatch], None] | None = None,
    ) -> None:
        self.bus, self.clock, self.scheduler = bus, clock, scheduler
        self.job, self.model, self.sensors, self.fixes = job, model, sensors, fixes
        self.options = options
        self.learn = learn
        self.world = WorldModel(job.problem.state)
        self.subtasks: list[Subtask] = []
        self.steps: list[PlanStep] = []
        self.first_step: dict[int, int] = {}
        self.running: _Running | None = None
        self.incidents: list[Incident] = []
        self.next_id = 1
        self.continuing_of: dict[int, list[Condition]] = {}
        bus.subscribe(PlanReady, self.plan_ready)
        bus.subscribe(Dispatch, self.dispatched)
        bus.subscribe(SubtaskCompleted, self.completed)

    # -- the plan -----------------------------------------------------------------------------

    def plan_ready(self, m: PlanReady) -> None:
        validation = validate_plan(self.job.problem, [_action(a) for a in m.plan])
        steps = list(validation.steps)
        tree = build_task_tree(self.job.name, steps, self.job.groupings)
        self._adopt(tree, steps)

    def _adopt(self, tree: TaskTree, steps: Sequence[PlanStep]) -> None:
        self.subtasks = list(tree.subtasks)
        self.steps = list(steps)
        self.first_step = {}
        i = 0
        for s in self.subtasks:
            self.first_step[s.id] = i
            i += len(s.elements)
        self.next_id = max((s.id for s in self.subtasks), default=0) + 1
        emt = build_emt(self.steps)
        self.continuing_of = {}
        for s in self.subtasks:
            first = self.first_step[s.id]
            rows = [emt.continuing(first + k) for k in range(len(s.elements))]
            common = set.intersection(*(set(r) for r in rows)) if rows else set()
            self.continuing_of[s.id] = (
                [c for c in rows[0] if c in common and self._monitorable(c)] if rows else []
            )

    def _subtask(self, subtask_id: int) -> tuple[Subtask, tuple[PlanStep, ...]] | None:
        for s in self.subtasks:
            if s.id == subtask_id:
                i = self.first_step[s.id]
                return s, tuple(self.steps[i : i + len(s.elements)])
        return None

    # -- checks -------------------------------------------------------------------------------

    def _monitorable(self, c: Condition) -> bool:
        return self.model.expected_sets(c) is not None  # type: ignore[attr-defined]

    def _violated(
        self, conditions: Sequence[Condition]
    ) -> tuple[Condition, Mapping[str, object]] | None:
        readings = self.sensors.read()
        for c in conditions:
            if self._monitorable(c) and not self.model.holds(c, readings):  # type: ignore[attr-defined]
                return c, readings
        return None

    def dispatched(self, d: Dispatch) -> None:
        found = self._subtask(d.subtask_id)
        if found is None:
            return
        subtask, steps = found
        self.running = _Running(d, subtask, steps, self.clock.now())
        run = self.running
        self._check("precondition", steps[0].preconditions)
        if self.running is run and not run.stopped:
            self._schedule_sample(run)

    def _continuing(self, run: _Running) -> list[Condition]:
        """The monitorable conditions continuing through every element of the subtask."""
        return self.continuing_of.get(run.subtask.id, [])

    def _schedule_sample(self, run: _Running) -> None:
        def sample() -> None:
            if self.running is not run or run.stopped:
                return
            self._check("continuing", self._continuing(run))
            if self.running is not run or run.stopped:
                return
            elapsed = self.clock.now() - run.start_s
            limit = run.dispatch.expected_s * (1 + self.options.time_tolerance)
            if not run.over and elapsed > limit:
                run.over = True
                self._overrun(run, elapsed)
            if self.running is run and not run.stopped:
                self._schedule_sample(run)

        self.scheduler.after(self.options.sample_s, sample)

    def _check(self, check: str, conditions: Sequence[Condition]) -> bool:
        run = self.running
        if run is None:
            return True
        pending = [c for c in conditions if str(c) not in run.asked]
        found = self._violated(pending)
        if found is None:
            return True
        condition, readings = found
        run.asked.add(str(condition))
        return self._problem(run, check, condition, readings) == "ignore"

    # -- problems -----------------------------------------------------------------------------

    def _problem(
        self, run: _Running, check: str, condition: Condition, readings: Mapping[str, object]
    ) -> str:
        now = self.clock.now()
        sets = self.model.expected_sets(condition) or ()  # type: ignore[attr-defined]
        self.bus.publish(
            Discrepancy(
                time_s=now,
                sender=AUTOMATED_MONITOR,
                subtask_id=run.subtask.id,
                resource=run.dispatch.resource,
                check=check,
                condition=str(condition),
                expected=tuple(
                    tuple(ExpectedReading(e.sensor, e.expected) for e in s) for s in sets
                ),
                actual=tuple(SensorReading(k, _reading(v)) for k, v in readings.items()),
            )
        )
        incident = Incident(now, run.subtask.id, check, str(condition))
        self.incidents.append(incident)
        return self._ask(
            run, incident, f"{check} condition {condition} does not hold", str(condition)
        )

    def _overrun(self, run: _Running, elapsed: float) -> None:
        now = self.clock.now()
        self.bus.publish(
            Overrun(
                time_s=now,
                sender=AUTOMATED_MONITOR,
                subtask_id=run.subtask.id,
                resource=run.dispatch.resource,
                elapsed_s=elapsed,
                expected_s=run.dispatch.expected_s,
            )
        )
        incident = Incident(now, run.subtask.id, "time", "", detail=f"{elapsed:.1f} s elapsed")
        self.incidents.append(incident)
        self._ask(
            run, incident, f"{elapsed:.1f} s elapsed, {run.dispatch.expected_s:.1f} s expected", ""
        )

    def _ask(self, run: _Running, incident: Incident, problem: str, condition: str) -> str:
        reply = self.bus.request(
            HumanDecisionRequested(
                time_s=self.clock.now(),
                sender=AUTOMATED_MONITOR,
                subtask_id=run.subtask.id,
                resource=run.dispatch.resource,
                problem=problem,
                condition=condition,
            )
        )
        decision = reply.decision if isinstance(reply, HumanDecision) else "ignore"
        incident.decision = decision
        if decision == "ignore":
            return decision
        started = time.perf_counter()
        run.stopped = True
        self.bus.publish(
            SubtaskInterrupted(
                time_s=self.clock.now(),
                sender=AUTOMATED_MONITOR,
                subtask_id=run.subtask.id,
                resource=run.dispatch.resource,
                reason=f"{decision}: {problem}",
            )
        )
        after = incident.check == "add"
        if decision == "reallocate":
            self._reallocate(run, incident, started, reply)
        else:
            self._replan(run, incident, started, condition, after)
        return decision

    def _reallocate(self, run: _Running, incident: Incident, started: float, reply: object) -> None:
        to = getattr(reply, "to_resource", "")
        proposal = self.bus.request(
            ReallocateRequested(
                time_s=self.clock.now(),
                sender=AUTOMATED_MONITOR,
                subtask_id=run.subtask.id,
                to_resource=to,
            )
        )
        assert isinstance(proposal, AllocationProposed)
        first = self.first_step[run.subtask.id]
        index = self.subtasks.index(run.subtask)
        rest = self.subtasks[index:]
        steps = self.steps[first:]
        tree = TaskTree(self.job.name, tuple(rest))
        incident.recovery = f"reallocated to {proposal.assignments[0].resource}"
        incident.latency_s = time.perf_counter() - started
        self._revise("reallocate", tree, steps, proposal, incident)

    def _replan(
        self, run: _Running, incident: Incident, started: float, condition: str, after: bool
    ) -> None:
        self._correct_world()
        first = self.first_step[run.subtask.id]
        interrupted = first + len(run.steps) if after else first
        if after:  # the subtask was done; its other effects happened
            done = run.steps
            for s in done:
                apply_lists(
                    s.delete_list, [a for a in s.add_list if self._confirmed(a)], self.world
                )
            self._correct_world()
        violated = _action(condition) if condition else None
        problem = replace(self.job.problem, state=tuple(self.world))
        check = {
            "precondition": ConditionCheck.PRECONDITION,
            "continuing": ConditionCheck.CONTINUING,
            "add": ConditionCheck.ADD_LIST,
        }.get(incident.check)
        result = recover(
            problem,
            tuple(self.world),
            self.steps,
            interrupted,
            violated if check is not None else None,
            self.fixes,  # type: ignore[arg-type]
            planner=self.options.planner,
            check=check,
        )
        incident.latency_s = time.perf_counter() - started
        kind = result.kind.name.lower()
        incident.recovery = f"{kind}: {result.reason}" if result.reason else kind
        if kind == "failed":
            self.bus.publish(
                JobAborted(
                    time_s=self.clock.now(),
                    sender=AUTOMATED_MONITOR,
                    job=self.job.name,
                    reason=f"no recovery from {condition or 'the overrun'}: {result.reason}",
                )
            )
            return
        steps = list(result.actions)
        tree = build_task_tree(self.job.name, steps, self.job.groupings)
        tree = _renumber(tree, self.next_id)
        proposal = self.bus.request(
            AllocationRequested(
                time_s=self.clock.now(), sender=AUTOMATED_MONITOR, task_tree=tree_data(tree)
            )
        )
        assert isinstance(proposal, AllocationProposed)
        answer = self.bus.request(
            ApprovalRequested(
                time_s=self.clock.now(),
                sender=AUTOMATED_MONITOR,
                assignments=proposal.assignments,
                expected_makespan_s=proposal.expected_makespan_s,
            )
        )
        if isinstance(answer, AllocationApproved) and answer.overrides:
            proposal = self.bus.request(
                AllocationOverridden(
                    time_s=self.clock.now(), sender=AUTOMATED_MONITOR, overrides=answer.overrides
                )
            )
        if not isinstance(answer, AllocationApproved):
            self.bus.publish(
                JobAborted(
                    time_s=self.clock.now(),
                    sender=AUTOMATED_MONITOR,
                    job=self.job.name,
                    reason="the human did not approve the revised plan",
                )
            )
            return
        assert isinstance(proposal, AllocationProposed)
        self._revise(kind, tree, steps, proposal, incident)

    def _revise(
        self,
        kind: str,
        tree: TaskTree,
        steps: Sequence[PlanStep],
        proposal: AllocationProposed,
        incident: Incident,
    ) -> None:
        self._adopt(tree, steps)
        self.running = None
        self.bus.publish(
            PlanRevised(
                time_s=self.clock.now(),
                sender=AUTOMATED_MONITOR,
                kind=kind,
                plan=tuple(str(s.name) for s in steps),
                emt=emt_data(build_emt(steps)),
                task_tree=tree_data(tree),
                assignments=proposal.assignments,
                reason=incident.recovery,
                latency_s=incident.latency_s,
            )
        )

    # -- the world model (3.2.3) -----------------------------------------------------------------

    def _confirmed(self, c: Condition) -> bool:
        if not self._monitorable(c):
            return True
        return bool(self.model.holds(c, self.sensors.read()))  # type: ignore[attr-defined]

    def _correct_world(self) -> None:
        """Make the world model agree with the readings on every monitorable condition (3.2.3),
        and tell the other modules what changed."""
        readings = self.sensors.read()
        removed = []
        for c in list(self.world):
            if self._monitorable(c) and not self.model.holds(c, readings):  # type: ignore[attr-defined]
                self.world.remove(c)
                removed.append(c)
        added = []
        for t in self.model.condition_types:  # type: ignore[attr-defined]
            c = t.pattern
            if c.args or c in self.world or not self.model.monitorable(c):  # type: ignore[attr-defined]
                continue
            if self.model.holds(c, readings):  # type: ignore[attr-defined]
                self.world.add(c)  # a condition without parameters the sensors confirm
                added.append(c)
        if removed or added:
            self.bus.publish(
                WorldModelUpdated(
                    time_s=self.clock.now(),
                    sender=AUTOMATED_MONITOR,
                    added=tuple(str(c) for c in added),
                    deleted=tuple(str(c) for c in removed),
                )
            )

    def completed(self, m: SubtaskCompleted) -> None:
        run = self.running
        if run is None or run.stopped or m.subtask_id != run.subtask.id:
            return
        if self.learn is not None:
            self.learn(m, run.dispatch)
        if m.outcome == "failure":
            return
        expected = WorldModel(self.world)
        for s in run.steps:
            apply_lists(s.delete_list, s.add_list, expected)
        added = [a for s in run.steps for a in s.add_list if a in expected]
        if not self._check("add", added):
            return
        for s in run.steps:
            apply_lists(s.delete_list, s.add_list, self.world)
        self.running = None
        # the model follows the sensors wherever they see (3.2.3): after an ignored problem
        # the plan's lists alone would leave it wrong
        self._correct_world()
        self.bus.publish(
            WorldModelUpdated(
                time_s=self.clock.now(),
                sender=AUTOMATED_MONITOR,
                added=tuple(str(a) for s in run.steps for a in s.add_list),
                deleted=tuple(str(d) for s in run.steps for d in s.delete_list),
                subtask_id=run.subtask.id,
            )
        )


def _action(text: str) -> Condition:
    from symbiont.language.lexer import Source
    from symbiont.language.parser import parse_goal

    return parse_goal(Source("message", text))


def _reading(value: object) -> bool | int | float | str | tuple[float, ...]:
    if isinstance(value, bool | int | float | str):
        return value
    if isinstance(value, tuple | list):
        return tuple(float(v) for v in value)
    return str(value)


def _renumber(tree: TaskTree, first_id: int) -> TaskTree:
    subtasks = tuple(
        Subtask(first_id + i, s.first_step, s.elements) for i, s in enumerate(tree.subtasks)
    )
    return TaskTree(tree.job, subtasks)
