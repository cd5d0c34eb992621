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

Beyond the report: when a condition fails on readings that no state of the cell explains
(``symbiont.monitoring.diagnosis``: a stuck or noisy sensor), the disagreeing sensors are
set aside for the rest of the run before the human is asked (a ``sensor`` Discrepancy), and
the conditions are judged on the other sensors alone; what they cannot tell is taken from
the plan. And a run that needs more than ``max_recoveries`` reallocations or replans in a
row, with no subtask completing in between, stops with that reason rather than retrying for
ever (a sensor nobody can diagnose, a resource too slow for every attempt).

Sensors are pushed (issue 11): with sensors in processes of their own the Monitor's sensors
are a ``LatestReadings`` (``symbiont.monitoring.intake``) fed by ``SensorReading`` messages.
A sensor without a fresh reading is unknown (judged as one set aside); a reading that
changes while a subtask runs is checked at once, not at the next sample; and a subtask's
ADD LIST waits for readings taken after its completion. The in-process simulation's sensors
are read at the instant of each check, as before.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any, Protocol

from symbiont.allocation.learning import Observation, cut_short, observation_of
from symbiont.bus.bus import Bus
from symbiont.bus.clock import Clock
from symbiont.bus.messages import (
    AUTOMATED_MONITOR,
    ActualReading,
    AllocationApproved,
    AllocationOverridden,
    AllocationProposed,
    AllocationRequested,
    ApprovalRequested,
    Assignment,
    Choice,
    Discrepancy,
    Dispatch,
    ExpectedReading,
    GoalChecked,
    GoalCheckRequested,
    HumanDecision,
    HumanDecisionRequested,
    JobAborted,
    Message,
    Overrun,
    PlanReady,
    PlanRevised,
    Reading,
    ReallocateRequested,
    SensorCheck,
    SensorReading,
    SubtaskCompleted,
    SubtaskFailed,
    SubtaskInterrupted,
    WorldModelUpdated,
)
from symbiont.execution.cell import Scheduler
from symbiont.execution.convert import emt_data, spans_data, tree_data
from symbiont.execution.numbering import Numbering
from symbiont.execution.questions import (
    ignore_choice,
    reallocate_choice,
    replan_choice,
    sensor_checks,
)
from symbiont.job import Job
from symbiont.language.terms import Condition
from symbiont.monitoring.diagnosis import SensorFault, diagnose
from symbiont.monitoring.intake import DEFAULT_STALE_S, LatestReadings
from symbiont.monitoring.sensor_model import SensorModel
from symbiont.planning.emt import build_emt
from symbiont.planning.steps import PlanStep, apply_lists, deleted_by
from symbiont.planning.task_tree import Subtask, TaskTree, build_task_tree
from symbiont.planning.unify import Unifier
from symbiont.planning.validate import validate_plan
from symbiont.planning.world import WorldModel, satisfy
from symbiont.recovery.fixes import ConditionCheck, PlanFixes
from symbiont.recovery.repair import Recovery, recover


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
    decided_by: str = ""
    """``human``, ``script`` or ``system`` (the only choice that could act)."""
    readings: tuple[SensorCheck, ...] = ()
    """Each sensor's expected and actual reading when it was found."""


_CHECK_WORDS = {
    "precondition": "the precondition",
    "continuing": "the continuing condition",
    "add": "the ADD LIST condition",
    "goal": "the goal",
}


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
    max_recoveries: int = 5
    """Reallocations and replans in a row, without a subtask of the plan completing (a
    fix's own subtasks do not count), before giving up: the bound per incident."""
    max_run_recoveries: int | None = None
    """Reallocations and replans in the whole run before giving up; by default 3 + N/10
    for the N subtasks of the first plan (issue 15)."""
    stale_s: float = DEFAULT_STALE_S
    """A pushed reading older than this (job seconds) is unknown (``monitoring.intake``)."""


class AutomatedMonitor:
    """Detection, the human's decisions, recovery and the world model (see the docstring)."""

    def __init__(
        self,
        bus: Bus,
        clock: Clock,
        scheduler: Scheduler,
        job: Job,
        model: SensorModel,
        sensors: Sensors,
        fixes: PlanFixes,
        options: MonitorOptions,
        learn: Callable[[Observation, Message], None] | None = None,
        who_else: Callable[[tuple[str, ...], str], tuple[str, ...]] | None = None,
        inspect: Callable[[Condition], bool | None] | None = None,
    ) -> None:
        """``who_else(elements, resource)``: the other resources that can do a subtask (for a
        reallocation that can act); ``inspect(goal)``: whether the goal holds in the cell at
        the end of the plan (``None``: the cell cannot be inspected)."""
        self.bus, self.clock, self.scheduler = bus, clock, scheduler
        self.job, self.model, self.sensors, self.fixes = job, model, sensors, fixes
        self.options = options
        self.learn = learn
        self.who_else, self.inspect = who_else, inspect
        self.world = WorldModel(job.problem.state)
        self.subtasks: list[Subtask] = []
        self.steps: list[PlanStep] = []
        self.first_step: dict[int, int] = {}
        self.running: _Running | None = None
        self.incidents: list[Incident] = []
        self.numbering = Numbering()
        self._previewed: tuple[object, Recovery] | None = None
        """The last question's replan, by what it was computed from (reused if chosen)."""
        self.continuing_of: dict[int, list[Condition]] = {}
        self.candidates: tuple[Condition, ...] = ()
        """The conditions of the plan, whose instances may explain a frame (diagnosis)."""
        self.set_aside: frozenset[str] = frozenset()
        """Sensors found faulty: not believed for the rest of the run."""
        self.in_a_row = 0
        self.recoveries = 0
        """Reallocations and replans in the whole run (bounded by ``run_bound``)."""
        self.run_bound = options.max_run_recoveries
        self.fix_subtasks: set[int] = set()
        """The subtasks of a plan fix: their completing is not progress (issue 15)."""
        self.intake = sensors if isinstance(sensors, LatestReadings) else None
        self._awaiting: SubtaskCompleted | None = None
        """A completion whose ADD LIST waits for readings taken after it (pushed sensors)."""
        self._instant_over = False
        """Whether the instant of the awaited completion is over (every process has seen it)."""
        self._settled: SubtaskCompleted | None = None
        self._check_due = False
        if self.intake is not None:
            self.intake.listen(self._reading)
        bus.subscribe(PlanReady, self.plan_ready)
        bus.subscribe(Dispatch, self.dispatched)
        bus.subscribe(SubtaskCompleted, self.completed)
        bus.subscribe(SubtaskFailed, self.failed)
        bus.respond(GoalCheckRequested, self.goal_check)

    # -- the plan -----------------------------------------------------------------------------

    def plan_ready(self, m: PlanReady) -> None:
        validation = validate_plan(self.job.problem, [_action(a) for a in m.plan])
        steps = list(validation.steps)
        tree = build_task_tree(self.job.name, steps, self.job.groupings)
        if self.run_bound is None:
            self.run_bound = 3 + len(tree.subtasks) // 10
        self.numbering.start(tree)
        self._adopt(tree, steps)

    def _adopt(self, tree: TaskTree, steps: Sequence[PlanStep]) -> None:
        self.subtasks = list(tree.subtasks)
        self.steps = list(steps)
        self.first_step = {}
        i = 0
        for s in self.subtasks:
            self.first_step[s.id] = i
            i += len(s.elements)
        emt = build_emt(self.steps)
        self.candidates = tuple(
            dict.fromkeys(c for st in self.steps for c in (*st.preconditions, *st.add_list))
        )
        self.continuing_of = {}
        continuing = [row.continuing for row in emt]  # the per-row view, in one sweep
        for s in self.subtasks:
            first = self.first_step[s.id]
            rows = continuing[first : first + len(s.elements)]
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
        return self.model.monitorable(c)

    def _judge(
        self, c: Condition, readings: Mapping[str, Reading], aside: frozenset[str] | None = None
    ) -> bool | None:
        """Whether ``c`` holds on the sensors believed; ``None``: they cannot tell. A sensor
        without a reading in ``readings`` (stale) is unknown, as one set aside."""
        aside = self.set_aside if aside is None else aside
        return self.model.judge(c, readings, aside | self._missing(readings))

    def _missing(self, readings: Mapping[str, Reading]) -> frozenset[str]:
        if self.intake is None or len(readings) == len(self.intake.names):
            return frozenset()
        return frozenset(s for s in self.intake.names if s not in readings)

    def _reading(self, m: SensorReading, changed: bool) -> None:
        """A pushed reading: the ADD LIST that waited for it, or a change while running."""
        if self._awaiting is not None:
            if self._instant_over:
                self._settle()
            return
        run = self.running
        if changed and run is not None and not run.stopped and not self._check_due:
            self._check_due = True  # once the frame is in: at this instant, after the others
            self.scheduler.after(0.0, lambda: self._changed(run))

    def _changed(self, run: _Running) -> None:
        self._check_due = False
        if self.running is run and not run.stopped and self._awaiting is None:
            self._check("continuing", self._continuing(run))

    def _stop_waiting(self, m: SubtaskCompleted) -> None:
        """The sensors have not all reported since ``m``: judge its ADD LIST without them."""
        if self._awaiting is m:
            self._awaiting, self._instant_over, self._settled = None, False, m
            self.completed(m)

    def _settle(self) -> None:
        """The instant of a completion is over (an event at the same time runs after every
        process has seen it, ``execution.sync``): judge its ADD LIST once every sensor has
        reported since the completion."""
        self._instant_over = True
        m = self._awaiting
        if m is None or self.intake is None or not self.intake.fresh_since(m.time_s):
            return
        self._awaiting, self._instant_over, self._settled = None, False, m
        self.completed(m)

    def _violated(
        self, conditions: Sequence[Condition]
    ) -> tuple[Condition, Mapping[str, Reading]] | None:
        readings = self.sensors.read()
        for c in conditions:
            if self._monitorable(c) and self._judge(c, readings) is False:
                return c, readings
        return None

    def _diagnose(
        self, readings: Mapping[str, Reading], expected: Iterable[Condition] | None = None
    ) -> SensorFault | None:
        return diagnose(
            self.model,
            readings,
            self.world if expected is None else expected,
            (*self.candidates, *self.world),
            self.set_aside | self._missing(readings),
        )

    def dispatched(self, d: Dispatch) -> None:
        found = self._subtask(d.subtask_id)
        if found is None:
            return
        subtask, steps = found
        self.running = _Running(d, subtask, steps, self.clock.now())
        run = self.running
        if self._check("precondition", steps[0].preconditions) and self.running is run:
            self._check_model(run, steps[0])
        if self.running is run and not run.stopped:
            self._schedule_sample(run)

    def _check_model(self, run: _Running, step: PlanStep) -> None:
        """A precondition the world model says is false, though no sensor can tell: after an
        ignored problem, an earlier step did not happen (``_took_effect``), and this one
        cannot either. Asked like a discrepancy; nothing is read."""
        for p in step.preconditions:
            if str(p) in run.asked or self._monitorable(p) or deleted_by(p, self.world):
                continue
            run.asked.add(str(p))
            if self._problem(run, "precondition", p, {}, in_model=True) != "ignore":
                return

    def _continuing(self, run: _Running) -> list[Condition]:
        """The monitorable conditions continuing through every element of the subtask."""
        return self.continuing_of.get(run.subtask.id, [])

    def _schedule_sample(self, run: _Running) -> None:
        def sample() -> None:
            if self.running is not run or run.stopped or self._awaiting is not None:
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

    def _check(
        self, check: str, conditions: Sequence[Condition], expected: Iterable[Condition] = ()
    ) -> bool:
        """Whether the run may go on: no condition fails, or the human said ignore.

        ``expected`` is the state the model expects (default: the world model), for telling
        a change of the world from a faulty sensor."""
        run = self.running
        if run is None:
            return True
        state = tuple(expected) or None
        while True:
            pending = [c for c in conditions if str(c) not in run.asked]
            found = self._violated(pending)
            if found is None:
                return True
            condition, readings = found
            fault = self._diagnose(readings, state)
            if fault is None:
                run.asked.add(str(condition))
                if self._problem(run, check, condition, readings) != "ignore":
                    return False
                # carry on, as the human says; the model still follows the sensors (3.2.3)
                self._correct_world()
                return True
            self.set_aside |= frozenset(fault.sensors)
            if self._problem(run, check, condition, readings, fault) != "ignore":
                return False
            # set aside, the suspects no longer decide: judge the conditions again

    # -- problems -----------------------------------------------------------------------------

    def _problem(
        self,
        run: _Running,
        check: str,
        condition: Condition,
        readings: Mapping[str, Reading],
        fault: SensorFault | None = None,
        in_model: bool = False,
    ) -> str:
        """Tell everyone, ask the human; ``in_model``: the world model, not a reading, says
        the condition is false."""
        now = self.clock.now()
        sets = self.model.expected_sets(condition) or ()
        self.bus.publish(
            Discrepancy(
                time_s=now,
                sender=AUTOMATED_MONITOR,
                subtask_id=run.subtask.id,
                resource=run.dispatch.resource,
                check="sensor" if fault else check,
                condition=str(condition),
                expected=tuple(
                    tuple(ExpectedReading(e.sensor, e.expected) for e in s) for s in sets
                ),
                actual=tuple(ActualReading(k, _reading(v)) for k, v in readings.items()),
                suspects=fault.sensors if fault else (),
            )
        )
        problem = f"{_CHECK_WORDS.get(check, check)} {condition} does not hold"
        if in_model:
            problem += " in the world model (an earlier step did not take effect)"
        if fault is None:
            incident = Incident(now, run.subtask.id, check, str(condition))
        else:
            names = ", ".join(fault.sensors)
            incident = Incident(now, run.subtask.id, "sensor", str(condition), detail=str(fault))
            problem += f", but {fault}: {names} set aside as faulty"
        incident.readings = sensor_checks(self.model, condition, readings)
        self.incidents.append(incident)
        # a sensor fault is no event of the world: a replan is from the model, no plan fix
        return self._ask(
            run, incident, problem, "" if fault else str(condition), after=check == "add"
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

    def _choices(
        self, run: _Running | None, check: str, condition: str, after: bool
    ) -> tuple[Choice, ...]:
        """The answers that can act on this problem, each with what it will do."""
        choices = []
        if check != "goal" or condition:
            replan = replan_choice(self._recovery(run, check, condition, after, preview=True))
            if replan is not None:
                choices.append(replan)
        if run is not None and self.who_else is not None:
            elements = tuple(str(s.name) for s in run.steps)
            move = reallocate_choice(check, self.who_else(elements, run.dispatch.resource))
            if move is not None:
                choices.append(move)
        choices.append(ignore_choice(check))
        return tuple(choices)

    def _ask(
        self,
        run: _Running | None,
        incident: Incident,
        problem: str,
        condition: str,
        after: bool = False,
    ) -> str:
        """Ask the human about ``problem``; ``after``: found after the subtask ended; ``run``
        ``None``: at the end of the plan (the goal check)."""
        choices = self._choices(run, incident.check, condition, after)
        subtask = run.subtask if run is not None else (self.subtasks[-1] if self.subtasks else None)
        sid = subtask.id if subtask is not None else 0
        elapsed = self.clock.now() - run.start_s if run is not None else 0.0
        reply = self.bus.request(
            HumanDecisionRequested(
                time_s=self.clock.now(),
                sender=AUTOMATED_MONITOR,
                subtask_id=sid,
                resource=run.dispatch.resource if run is not None else "",
                problem=problem,
                condition=condition,
                options=tuple(c.decision for c in choices),
                label=self.numbering.label(sid),
                name=subtask.name if subtask is not None else "",
                check=incident.check,
                readings=incident.readings,
                elapsed_s=elapsed,
                expected_s=run.dispatch.expected_s if run is not None else 0.0,
                choices=choices,
            )
        )
        decision = reply.decision if isinstance(reply, HumanDecision) else "ignore"
        by = reply.decided_by if isinstance(reply, HumanDecision) else "system"
        if decision not in (*(c.decision for c in choices), "abort"):
            decision = choices[0].decision  # a scripted answer that cannot act: the first that can
        incident.decision, incident.decided_by = decision, by
        if decision == "abort":
            why = reply.reason if isinstance(reply, HumanDecision) and reply.reason else "no reason"
            incident.recovery = "aborted"
            self._abort(f"stopped by the {by}: {why}", run)
            return decision
        if decision == "ignore":
            if run is None:  # the end of the plan: nothing more will happen
                incident.recovery = "aborted"
                self._abort(
                    f"goal not reached, accepted by the {by}"
                    if by != "system"
                    else f"goal not reached: {problem}; no recovery can act",
                    run,
                )
            return decision
        started = time.perf_counter()
        if run is not None:
            run.stopped = True
            interrupted = SubtaskInterrupted(
                time_s=self.clock.now(),
                sender=AUTOMATED_MONITOR,
                subtask_id=run.subtask.id,
                resource=run.dispatch.resource,
                reason=f"{decision}: {problem}",
            )
            self.bus.publish(interrupted)
            if incident.check == "time" and self.learn is not None:
                self.learn(cut_short(run.dispatch, self.clock.now() - run.start_s), interrupted)
        self.in_a_row += 1
        self.recoveries += 1
        bound = self.run_bound if self.run_bound is not None else 3
        if self.in_a_row > self.options.max_recoveries or self.recoveries > bound:
            incident.recovery = "gave up"
            if self.in_a_row > self.options.max_recoveries:
                why = (
                    f"gave up after {self.options.max_recoveries} recoveries in a row with"
                    " no subtask completing (a plan fix's own subtasks do not count)"
                )
            else:
                why = f"gave up after {bound} recoveries in this run (3 + 1 per 10 subtasks)"
            self._abort(
                f"{why}; the last problem: {problem}",
                run,
            )
            return decision
        if decision == "reallocate" and run is not None:
            self._reallocate(run, incident, started, reply)
        else:
            self._replan(run, incident, started, condition, after)
        return decision

    def _abort(self, reason: str, run: _Running | None) -> None:
        if run is not None:
            run.stopped = True
        self.running = None
        self.bus.publish(
            JobAborted(
                time_s=self.clock.now(), sender=AUTOMATED_MONITOR, job=self.job.name, reason=reason
            )
        )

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
        now_on = proposal.assignments[0].resource
        incident.recovery = (
            f"reallocated to {now_on}"
            if now_on != run.dispatch.resource
            else f"restarted on {now_on}: no other resource can do it"
        )
        incident.latency_s = time.perf_counter() - started
        self._revise("reallocate", tree, steps, proposal, incident)

    def _recovery(
        self, run: _Running | None, check: str, condition: str, after: bool, preview: bool
    ) -> Recovery | None:
        """The recovery a replan makes (3.3) from the world model corrected by the readings;
        ``preview``: on a copy, to say what it would do (nothing is changed or sent)."""
        world = WorldModel(self.world) if preview else self.world
        quiet = world if preview else None  # the real world model's corrections are sent
        self._correct_world(quiet)
        if run is None:
            interrupted = len(self.steps)
        else:
            first = self.first_step[run.subtask.id]
            interrupted = first + len(run.steps) if after else first
            if after:  # the subtask was done; its other effects happened
                probe = WorldModel(world)
                for s in self._took_effect(run.steps, probe):
                    apply_lists(s.delete_list, [a for a in s.add_list if self._confirmed(a)], world)
                self._correct_world(quiet)
        key = (run.subtask.id if run else 0, interrupted, check, condition, frozenset(world))
        if self._previewed is not None and self._previewed[0] == key:
            return self._previewed[1]  # what the question said a replan would do, it does
        violated = _action(condition) if condition else None
        problem = replace(self.job.problem, state=tuple(world))
        kind = {
            "precondition": ConditionCheck.PRECONDITION,
            "continuing": ConditionCheck.CONTINUING,
            "add": ConditionCheck.ADD_LIST,
        }.get(check)
        result = recover(
            problem,
            tuple(world),
            self.steps,
            interrupted,
            violated if kind is not None else None,
            self.fixes,
            planner=self.options.planner,
            check=kind,
            step_names=self.numbering.step_names(self.subtasks),
        )
        self._previewed = (key, result) if preview else None
        return result

    def _replan(
        self,
        run: _Running | None,
        incident: Incident,
        started: float,
        condition: str,
        after: bool,
    ) -> None:
        result = self._recovery(run, incident.check, condition, after, preview=False)
        assert result is not None
        incident.latency_s = time.perf_counter() - started
        kind = result.kind.name.lower()
        incident.recovery = f"{kind}: {result.reason}" if result.reason else kind
        if kind == "failed":
            self._abort(f"no recovery from {condition or 'the overrun'}: {result.reason}", run)
            return
        steps = list(result.actions)
        tree = build_task_tree(self.job.name, steps, self.job.groupings)
        start = self.subtasks.index(run.subtask) if run is not None else len(self.subtasks)
        last = self.subtasks[-1].id if self.subtasks else 0
        tree = self.numbering.revise(
            self.subtasks[start:], tree, run.subtask.id if run is not None else last
        )
        fixed, at = len(result.inserted), 0
        for sub in tree.subtasks:
            if at + len(sub.elements) <= fixed:
                self.fix_subtasks.add(sub.id)
            at += len(sub.elements)
        proposal = self.bus.request(
            AllocationRequested(
                time_s=self.clock.now(),
                sender=AUTOMATED_MONITOR,
                task_tree=tree_data(tree, self.numbering),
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
            self._abort("the human did not approve the revised plan", run)
            return
        assert isinstance(proposal, AllocationProposed)
        self._revise(kind, tree, steps, proposal, incident)

    def _revise(
        self,
        kind: str,
        tree: TaskTree,
        steps: Sequence[PlanStep],
        proposal: AllocationProposed | tuple[Assignment, ...],
        incident: Incident,
    ) -> None:
        assignments = proposal if isinstance(proposal, tuple) else proposal.assignments
        self._adopt(tree, steps)
        self.running = None
        emt = build_emt(steps)
        self.bus.publish(
            PlanRevised(
                time_s=self.clock.now(),
                sender=AUTOMATED_MONITOR,
                kind=kind,
                plan=tuple(str(s.name) for s in steps),
                emt=emt_data(emt),
                task_tree=tree_data(tree, self.numbering),
                assignments=assignments,
                continuing_spans=spans_data(emt),
                reason=incident.recovery,
                latency_s=incident.latency_s,
            )
        )

    # -- the end of the plan ----------------------------------------------------------------

    def goal_check(self, request: GoalCheckRequested) -> GoalChecked:
        """The end of the plan is a check like any other: the goal must hold in the world
        model and, where the cell can be inspected, in the cell. If not, a Discrepancy, and
        the human decides (replan, or ignore: the run ends aborted)."""
        goal = self.job.problem.goal
        in_model = satisfy(self.world, goal, Unifier(self.job.problem.types), {}) is not None
        inspected = self.inspect(goal) if self.inspect is not None else None
        if in_model and inspected is not False:
            return self._checked(request, "holds")
        now = self.clock.now()
        last = self.subtasks[-1] if self.subtasks else None
        where = "in the world model" if not in_model else "in the cell (on inspection)"
        actual = () if inspected is None else (ActualReading("inspection", inspected),)
        self.bus.publish(
            Discrepancy(
                time_s=now,
                sender=AUTOMATED_MONITOR,
                subtask_id=last.id if last else 0,
                resource="",
                check="goal",
                condition=str(goal),
                expected=(),
                actual=actual,
            )
        )
        incident = Incident(now, last.id if last else 0, "goal", str(goal), detail=where)
        if inspected is not None:
            incident.readings = (SensorCheck("inspection", "1", str(int(inspected)), inspected),)
        self.incidents.append(incident)
        problem = f"at the end of the plan, the goal {goal} does not hold {where}"
        # with the goal in the model, the model cannot say what is wrong: no replan can act
        self._ask(None, incident, problem, "" if in_model else str(goal))
        return self._checked(request, "revised" if incident.decision == "replan" else "aborted")

    def _checked(self, request: GoalCheckRequested, verdict: str) -> GoalChecked:
        return GoalChecked(
            time_s=self.clock.now(),
            sender=AUTOMATED_MONITOR,
            correlation_id=request.correlation_id,
            verdict=verdict,
        )

    # -- the world model (3.2.3) -----------------------------------------------------------------

    def _confirmed(self, c: Condition) -> bool:
        """Not contradicted by the sensors believed (the plan decides what they cannot see)."""
        if not self._monitorable(c):
            return True
        return self._judge(c, self.sensors.read()) is not False

    def _correct_world(self, world: WorldModel | None = None) -> None:
        """Make the world model agree with the readings on every monitorable condition (3.2.3),
        and tell the other modules what changed; ``world``: correct that copy, telling no one."""
        target = self.world if world is None else world
        readings = self.sensors.read()
        removed, added = self._corrections(readings, self.set_aside, target)
        if removed or added:
            fault = self._diagnose(readings, target)
            if fault is not None:  # readings no state explains correct nothing they cannot
                # explain (setting sensors aside only ever takes corrections away)
                aside = self.set_aside | frozenset(fault.sensors)
                removed, added = self._corrections(readings, aside, target)
        if removed or added:
            apply_lists(removed, added, target)
            if world is not None:
                return
            self.bus.publish(
                WorldModelUpdated(
                    time_s=self.clock.now(),
                    sender=AUTOMATED_MONITOR,
                    added=tuple(str(c) for c in added),
                    deleted=tuple(str(c) for c in removed),
                )
            )

    def _corrections(
        self, readings: Mapping[str, Reading], aside: frozenset[str], world: WorldModel
    ) -> tuple[list[Condition], list[Condition]]:
        """What the readings, without the sensors ``aside``, contradict in ``world``, and the
        conditions without parameters they confirm that it lacks."""
        removed = [
            c for c in world if self._monitorable(c) and self._judge(c, readings, aside) is False
        ]
        added = [
            t.pattern
            for t in self.model.condition_types
            if not t.pattern.args
            and t.pattern not in world
            and self.model.monitorable(t.pattern)
            and self._judge(t.pattern, readings, aside)
        ]
        return removed, added

    def _took_effect(self, steps: Sequence[PlanStep], world: WorldModel) -> tuple[PlanStep, ...]:
        """The elements of a finished subtask that can have happened, their lists applied to
        ``world``: up to the first with a precondition the model says is false.
        An action does not happen in a world where it cannot (the simulated cell's rule):
        after an ignored precondition failure, a Place without a grasped part places
        nothing, and the model must not say it did."""
        done = []
        for s in steps:
            if any(not deleted_by(p, world) for p in s.preconditions):
                break
            apply_lists(s.delete_list, s.add_list, world)
            done.append(s)
        return tuple(done)

    def failed(self, m: SubtaskFailed) -> None:
        """A resource gave the subtask up (a person at the page said Failed): a problem the
        human decides on, like a discrepancy (3.2.1). ``ignore`` tries it again as it is;
        ``reallocate`` gives it to another resource; ``replan`` reads the cell and recovers
        from the start of the subtask (3.3)."""
        run = self.running
        if run is None or run.stopped or m.subtask_id != run.subtask.id:
            return
        elapsed = self.clock.now() - run.start_s
        if self.learn is not None:
            self.learn(
                observation_of(
                    run.dispatch,
                    SubtaskCompleted(
                        time_s=self.clock.now(), sender=AUTOMATED_MONITOR,
                        subtask_id=m.subtask_id, resource=m.resource, actual_s=elapsed,
                        outcome="failure",
                    ),
                ),
                m,
            )  # fmt: skip
        incident = Incident(self.clock.now(), run.subtask.id, "failed", "", detail=m.reason)
        self.incidents.append(incident)
        problem = f"subtask {run.subtask.id} failed on {m.resource}" + (
            f": {m.reason}" if m.reason else ""
        )
        if self._ask(run, incident, problem, "") != "ignore":
            return
        # try again: the same subtask on the same resource, from where the cell is now
        self._correct_world()
        first = self.first_step[run.subtask.id]
        index = self.subtasks.index(run.subtask)
        tree = TaskTree(self.job.name, tuple(self.subtasks[index:]))
        d = run.dispatch
        again = Assignment(d.subtask_id, d.resource, d.expected_s, None, None, "tried again")
        incident.recovery = f"tried again on {d.resource}"
        self._revise("retry", tree, self.steps[first:], (again,), incident)

    def judge_unfinished(self, d: Dispatch) -> str:
        """The subtask ``d`` was dispatched and not reported done when the run stopped: was
        it done? From fresh readings (3.2.3): ``done`` when its ADD list evidently holds and
        what it deletes evidently no longer does (readings that fit the world before and
        after alike, the same pose, are no evidence), ``not done`` when it evidently does
        not and its preconditions evidently still do (so it can be dispatched again), else
        ``cannot tell`` (the human is asked)."""
        found = self._subtask(d.subtask_id)
        if found is None:
            return "cannot tell"
        _, steps = found
        expected = WorldModel(self.world)
        done = self._took_effect(steps, expected)
        added = [a for s in done for a in s.add_list if a in expected and self._monitorable(a)]
        gone = [c for c in self.world if c not in expected and self._monitorable(c)]
        readings = self.sensors.read()
        seen = [self._judge(a, readings) for a in added]
        if seen and all(v is True for v in seen):
            if any(self._judge(c, readings) is True for c in gone):
                return "cannot tell"
            return "done"
        before = [p for p in steps[0].preconditions if self._monitorable(p)] if steps else []
        if (
            any(v is False for v in seen)
            and before
            and all(self._judge(p, readings) is True for p in before)
        ):
            return "not done"
        return "cannot tell"

    def carry_on(self, d: Dispatch) -> None:
        """The human says the interrupted subtask ``d`` was done after all: take its report."""
        if self.running is not None and self.running.dispatch is d:
            self.running.stopped = False

    def stop_running(self, reason: str) -> None:
        """Interrupt the subtask that runs, if any (a second Ctrl-C, 3.2.1)."""
        run = self.running
        if run is None or run.stopped:
            return
        run.stopped = True
        self.bus.publish(
            SubtaskInterrupted(
                time_s=self.clock.now(),
                sender=AUTOMATED_MONITOR,
                subtask_id=run.subtask.id,
                resource=run.dispatch.resource,
                reason=reason,
            )
        )

    def completed(self, m: SubtaskCompleted) -> None:
        run = self.running
        if run is None or run.stopped or m.subtask_id != run.subtask.id:
            return
        if self.intake is not None and m is not self._settled:
            self._awaiting = m  # judged when the sensors have reported since (``_settle``)
            self.scheduler.after(0.0, self._settle)
            # a sensor that never reports again (its process gone) is unknown by then
            wait = self.options.stale_s + self.options.sample_s
            self.scheduler.after(wait, lambda: self._stop_waiting(m))
            return
        self._settled = None
        if self.learn is not None:
            self.learn(observation_of(run.dispatch, m), m)
        if m.outcome == "failure":
            return
        expected = WorldModel(self.world)
        done = self._took_effect(run.steps, expected)
        added = [a for s in done for a in s.add_list if a in expected]
        if not self._check("add", added, expected):
            return
        for s in self._took_effect(run.steps, self.world):
            apply_lists(s.delete_list, s.add_list, self.world)
        self.running = None
        if run.subtask.id not in self.fix_subtasks:
            self.in_a_row = 0
        self.bus.publish(
            WorldModelUpdated(
                time_s=self.clock.now(),
                sender=AUTOMATED_MONITOR,
                added=tuple(str(a) for s in done for a in s.add_list),
                deleted=tuple(str(d) for s in done for d in s.delete_list),
                subtask_id=run.subtask.id,
            )
        )
        # then the model follows the sensors wherever they see (3.2.3): after an ignored
        # problem the plan's lists alone would leave it wrong (published after the lists,
        # so that whoever applies both in order gets the monitor's model)
        self._correct_world()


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
