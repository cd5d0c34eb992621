"""The simulated cell as one module, whatever process holds it (issue 11, settled).

The cell is the true world, the seeded draws and the fault injection. The resources and the
sensor suite act and read through it, wherever they run: a resource in another process acts
by its successful ``SubtaskCompleted`` (the cell performs the subtask's EMT rows,
``perform_subtask``), and a sensor suite in another process reads the world from the cell's
``CellState`` and ``CellChanged`` (``bus/messages/cell.py``). Program flow of ``CellModule``::

    on a change of the true world (a subtask's effects, a dropped part):
      publish CellChanged(added, deleted, cause)
    on CellStateRequested (a sensor suite joins, or joins again): reply CellState(conditions)

``WorldMirror`` is the other side: a world kept from the cell's messages, which a sensor
suite (``symbiont serve sensors``) reads and the run's summary compares with the world model
when the cell is a process of its own (``symbiont serve cell``). ``SensorPusher`` publishes
a suite's ``SensorReading``s at its rate and on every change (sensors are pushed).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable

from symbiont.bus.bus import Bus
from symbiont.bus.clock import Clock
from symbiont.bus.messages import (
    SIMULATED_CELL,
    CellChanged,
    CellState,
    CellStateRequested,
    Dispatch,
    EmtRowData,
    PlanReady,
    PlanRevised,
    Reply,
    SensorReading,
    SubtaskCompleted,
    SubtaskData,
)
from symbiont.execution.cell import Scheduler, SimulatedWorld
from symbiont.execution.convert import conditions_from, patterns_from
from symbiont.language.terms import Condition
from symbiont.monitoring.simulated import SimulatedSensors
from symbiont.planning.steps import deleted_by

Rows = Iterable[tuple[tuple[str, ...], tuple[str, ...], tuple[str, ...]]]
"""A subtask's (PRECONDITIONS, ADD, DELETE) lists, one per element, from the EMT."""


def rows_in(subtasks: Iterable[SubtaskData], emt: tuple[EmtRowData, ...], subtask_id: int) -> Rows:
    """The EMT rows of one subtask of a task tree (its elements', in plan order)."""
    first = 0
    for s in subtasks:
        if s.id == subtask_id:
            rows = emt[first : first + len(s.elements)]
            return [(r.preconditions, r.add, r.delete) for r in rows]
        first += len(s.elements)
    return ()


def perform_subtask(world: SimulatedWorld, rows: Rows, missed: bool = False) -> None:
    """A subtask succeeded: its rows happen in the world, up to one that cannot (a dropped
    part is not placed). ``missed``: the grasp closed on nothing (nothing is grasped, the
    hand stays empty)."""
    for pre, add, delete in rows:
        if not all(holds_true(p, world) for p in pre):
            return
        adds = conditions_from(add, "EMT")
        deletes = patterns_from(delete, "EMT")
        if missed:
            adds = tuple(a for a in adds if a.name != "Grasped")
            deletes = tuple(x for x in deletes if x.name != "Handempty")
        world.perform(deletes, adds)


def holds_true(text: str, world: SimulatedWorld) -> bool:
    """Whether a condition of the EMT holds in the simulated cell's true world."""
    (p,) = patterns_from((text,), "EMT")
    return bool(deleted_by(p, world.true_state))


class CellModule:
    """The simulated cell's world as other processes see it (see the module docstring)."""

    def __init__(self, bus: Bus, clock: Clock, world: SimulatedWorld) -> None:
        self.bus, self.clock, self.world = bus, clock, world
        self.listeners: list[Callable[[], None]] = []
        """Told after each change is published (the cell's own sensor suite pushes)."""
        world.on_change = self.changed
        bus.respond(CellStateRequested, self.state)

    def changed(self, added: tuple[str, ...], deleted: tuple[str, ...], cause: str) -> None:
        self.bus.publish(
            CellChanged(
                time_s=self.clock.now(),
                sender=SIMULATED_CELL,
                added=added,
                deleted=deleted,
                cause=cause,
            )
        )
        for listener in self.listeners:
            listener()

    def state(self, request: CellStateRequested) -> Reply:
        return CellState(
            time_s=self.clock.now(),
            sender=SIMULATED_CELL,
            correlation_id=request.correlation_id,
            conditions=tuple(sorted(self.world.conditions())),
        )


class PlanRows:
    """The EMT rows of the plan being executed, kept from the messages (a process without the
    executive): the first PlanReady, then each PlanRevised, as the executive takes them."""

    def __init__(self, bus: Bus) -> None:
        self.subtasks: tuple[SubtaskData, ...] = ()
        self.emt: tuple[EmtRowData, ...] = ()
        self.planned = False
        bus.subscribe(PlanReady, self.ready)
        bus.subscribe(PlanRevised, self.revised)

    def ready(self, m: PlanReady) -> None:
        if not self.planned:  # a replan's PlanReady goes to the Monitor, which revises
            self.planned = True
            self.subtasks, self.emt = m.task_tree.subtasks, m.emt

    def revised(self, m: PlanRevised) -> None:
        self.planned = True
        self.subtasks, self.emt = m.task_tree.subtasks, m.emt

    def rows(self, subtask_id: int) -> Rows:
        return rows_in(self.subtasks, self.emt, subtask_id)


class RemoteEffects:
    """What the cell does for resources that run elsewhere (``symbiont serve robot``): their
    successful ``SubtaskCompleted`` of the subtask dispatched to them is performed here."""

    def __init__(
        self,
        bus: Bus,
        world: SimulatedWorld,
        rows: Callable[[int], Rows],
        elsewhere: Callable[[str], bool],
        missed: Callable[[int], bool] = lambda _: False,
    ) -> None:
        self.world, self.rows, self.elsewhere, self.missed = world, rows, elsewhere, missed
        self.dispatched: dict[int, Dispatch] = {}
        bus.subscribe(Dispatch, self.dispatch)
        bus.subscribe(SubtaskCompleted, self.completed)

    def dispatch(self, d: Dispatch) -> None:
        self.dispatched[d.subtask_id] = d

    def completed(self, m: SubtaskCompleted) -> None:
        d = self.dispatched.pop(m.subtask_id, None)
        if d is None or not self.elsewhere(m.resource) or m.outcome == "failure":
            return
        perform_subtask(self.world, self.rows(m.subtask_id), self.missed(m.subtask_id))


class WorldMirror:
    """A world kept from the cell's ``CellState`` and ``CellChanged`` (see the docstring)."""

    def __init__(self, bus: Bus, world: SimulatedWorld | None = None) -> None:
        self.world = world
        self.listeners: list[Callable[[], None]] = []
        bus.subscribe(CellChanged, self.changed)

    def start(self, state: CellState) -> None:
        self.world = SimulatedWorld(conditions_from(state.conditions, "CellState.conditions"))

    def changed(self, m: CellChanged) -> None:
        if self.world is None:
            return
        self.world.perform(
            patterns_from(m.deleted, "CellChanged.deleted"),
            conditions_from(m.added, "CellChanged.added"),
        )
        for listener in self.listeners:
            listener()

    def state(self) -> tuple[Condition, ...]:
        return tuple(self.world.true_state) if self.world is not None else ()


class SensorPusher:
    """Publishes a simulated suite's readings every ``period_s`` of job time and on ``push``."""

    def __init__(
        self,
        bus: Bus,
        scheduler: Scheduler,
        suite: SimulatedSensors,
        name: str = "sensors",
        period_s: float = 1.0,
    ) -> None:
        self.bus, self.scheduler, self.suite = bus, scheduler, suite
        self.name, self.period_s = name, period_s
        self.pushed = 0

    def push(self) -> None:
        now = self.scheduler.clock.now()
        for sensor, value in self.suite.read().items():
            reading = SensorReading(time_s=now, sender=self.name, sensor=sensor, value=value)
            self.bus.publish(reading)
            self.pushed += 1

    def tick(self) -> None:
        """Push now and again every ``period_s`` (the suite's rate, in job time)."""
        self.push()
        self.scheduler.after(self.period_s, self.tick)
