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

The Monitor is one object in four modules: ``monitor_state`` (its state; how it reads the
plan and judges a condition on the sensors), ``monitor_world`` (the world model against the
readings, 3.2.3), ``monitor_decisions`` (the questions to the human and the recoveries,
3.2.1 and 3.3) and this one (detection: the handlers on the bus).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from functools import partial

from symbiont.allocation.learning import Observation, observation_of
from symbiont.bus.bus import Bus
from symbiont.bus.clock import Clock
from symbiont.bus.messages import (
    AUTOMATED_MONITOR,
    ActualReading,
    Discrepancy,
    Dispatch,
    ExpectedReading,
    GoalCheckRequested,
    Message,
    Overrun,
    PlanReady,
    Reading,
    SensorReading,
    SubtaskCompleted,
    SubtaskFailed,
    SubtaskInterrupted,
    WorldModelUpdated,
)
from symbiont.execution.cell import Scheduler
from symbiont.execution.monitor_decisions import Decisions
from symbiont.execution.monitor_state import (
    Incident,
    MonitorOptions,
    Running,
    Sensors,
    parse_action,
)
from symbiont.execution.numbering import Numbering
from symbiont.execution.questions import (
    sensor_checks,
)
from symbiont.job import Job
from symbiont.language.terms import Condition
from symbiont.monitoring.diagnosis import SensorFault
from symbiont.monitoring.intake import LatestReadings
from symbiont.monitoring.sensor_model import SensorModel
from symbiont.planning.steps import PlanStep, apply_lists, deleted_by
from symbiont.planning.task_tree import Subtask, build_task_tree
from symbiont.planning.validate import validate_plan
from symbiont.planning.world import WorldModel
from symbiont.recovery.fixes import PlanFixes
from symbiont.recovery.repair import Recovery

__all__ = ["AutomatedMonitor", "Incident", "MonitorOptions", "Sensors"]


_CHECK_WORDS = {
    "precondition": "the precondition",
    "continuing": "the continuing condition",
    "add": "the ADD LIST condition",
    "goal": "the goal",
}


class AutomatedMonitor(Decisions):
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
        self.running: Running | None = None
        self.incidents: list[Incident] = []
        self.numbering = Numbering()
        self._previewed: tuple[object, Recovery] | None = None
        self.continuing_of: dict[int, list[Condition]] = {}
        self.candidates: tuple[Condition, ...] = ()
        self.set_aside: frozenset[str] = frozenset()
        self.in_a_row = 0
        self.recoveries = 0
        self.run_bound = options.max_run_recoveries
        self.fix_subtasks: set[int] = set()
        self.intake = sensors if isinstance(sensors, LatestReadings) else None
        self._awaiting: SubtaskCompleted | None = None
        self._instant_over = False
        self._settled: SubtaskCompleted | None = None
        self._check_due = False
        if self.intake is not None:
            self.intake.listen(self._reading)
        bus.subscribe(PlanReady, self.plan_ready)
        bus.subscribe(Dispatch, self.dispatched)
        bus.subscribe(SubtaskCompleted, self.completed)
        bus.subscribe(SubtaskFailed, self.failed)
        bus.respond(GoalCheckRequested, self.goal_check)

    def plan_ready(self, m: PlanReady) -> None:
        validation = validate_plan(self.job.problem, [parse_action(a) for a in m.plan])
        steps = list(validation.steps)
        tree = build_task_tree(self.job.name, steps, self.job.groupings)
        if self.run_bound is None:
            self.run_bound = 3 + len(tree.subtasks) // 10
        self.numbering.start(tree)
        self._adopt(tree, steps)

    def _reading(self, m: SensorReading, changed: bool) -> None:
        """A pushed reading: the ADD LIST that waited for it, or a change while running."""
        if self._awaiting is not None:
            if self._instant_over:
                self._settle()
            return
        run = self.running
        if changed and run is not None and not run.stopped and not self._check_due:
            self._check_due = True  # once the frame is in: at this instant, after the others
            self.scheduler.after(0.0, partial(self._changed, run))

    def _changed(self, run: Running) -> None:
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

    def dispatched(self, d: Dispatch) -> None:
        found = self._subtask(d.subtask_id)
        if found is None:
            return
        subtask, steps = found
        self.running = Running(d, subtask, steps, self.clock.now())
        run = self.running
        if self._check("precondition", steps[0].preconditions) and self.running is run:
            self._check_model(run, steps[0])
        if self.running is run and not run.stopped:
            self._schedule_sample(run)

    def _check_model(self, run: Running, step: PlanStep) -> None:
        """A precondition the world model says is false, though no sensor can tell: after an
        ignored problem, an earlier step did not happen (``_took_effect``), and this one
        cannot either. Asked like a discrepancy; nothing is read."""
        for p in step.preconditions:
            if str(p) in run.asked or self._monitorable(p) or deleted_by(p, self.world):
                continue
            run.asked.add(str(p))
            if self._problem(run, "precondition", p, {}, in_model=True) != "ignore":
                return

    def _continuing(self, run: Running) -> list[Condition]:
        """The monitorable conditions continuing through every element of the subtask."""
        return self.continuing_of.get(run.subtask.id, [])

    def _schedule_sample(self, run: Running) -> None:
        self.scheduler.after(self.options.sample_s, partial(self._sample, run))

    def _sample(self, run: Running) -> None:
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

    def _problem(
        self,
        run: Running,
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

    def _overrun(self, run: Running, elapsed: float) -> None:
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
            self.scheduler.after(wait, partial(self._stop_waiting, m))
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


def _reading(value: object) -> bool | int | float | str | tuple[float, ...]:
    if isinstance(value, bool | int | float | str):
        return value
    if isinstance(value, tuple | list):
        return tuple(float(v) for v in value)
    return str(value)
