"""The Automated Monitor's shared state, and how it reads the plan and the sensors (3.2.1).

``MonitorState`` is the state every part of the Monitor works on (``AutomatedMonitor``,
``symbiont.execution.monitor``, sets it up): the plan with its task tree and the
continuing conditions of each subtask (from the EMT, 3.2.1), the world model (3.2.3), the
running subtask, the incidents; and the judgments every check makes of a condition on a
frame of readings (only what the sensor model can see is monitorable; sensors set aside
or stale are unknown; a frame no state explains is diagnosed as a sensor fault). The parts
built on it: ``monitor_world`` (the world model against the readings, 3.2.3),
``monitor_decisions`` (the human's three decisions and the recovery, 3.2.1 and 3.3), and
``monitor`` (detection: the module on the bus).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

from symbiont.allocation.learning import Observation
from symbiont.bus.bus import Bus
from symbiont.bus.clock import Clock
from symbiont.bus.messages import (
    Dispatch,
    Message,
    Reading,
    SensorCheck,
    SubtaskCompleted,
)
from symbiont.execution.cell import Scheduler
from symbiont.execution.numbering import Numbering
from symbiont.job import Job
from symbiont.language.terms import Condition
from symbiont.monitoring.diagnosis import SensorFault, diagnose
from symbiont.monitoring.intake import DEFAULT_STALE_S, LatestReadings
from symbiont.monitoring.sensor_model import SensorModel
from symbiont.planning.emt import build_emt
from symbiont.planning.steps import PlanStep
from symbiont.planning.task_tree import Subtask, TaskTree
from symbiont.planning.world import WorldModel
from symbiont.recovery.fixes import PlanFixes
from symbiont.recovery.repair import Recovery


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


@dataclass(slots=True)
class Running:
    """The subtask the Monitor watches: its dispatch, its steps, what was asked of it."""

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


class MonitorState:
    """What the parts of the Monitor share; ``AutomatedMonitor.__init__`` sets it up."""

    bus: Bus
    clock: Clock
    scheduler: Scheduler
    job: Job
    model: SensorModel
    sensors: Sensors
    fixes: PlanFixes
    options: MonitorOptions
    learn: Callable[[Observation, Message], None] | None
    who_else: Callable[[tuple[str, ...], str], tuple[str, ...]] | None
    inspect: Callable[[Condition], bool | None] | None
    world: WorldModel
    subtasks: list[Subtask]
    steps: list[PlanStep]
    first_step: dict[int, int]
    """Each subtask's first step in ``steps``."""
    running: Running | None
    incidents: list[Incident]
    numbering: Numbering
    _previewed: tuple[object, Recovery] | None
    """The last question's replan, by what it was computed from (reused if chosen)."""
    continuing_of: dict[int, list[Condition]]
    candidates: tuple[Condition, ...]
    """The conditions of the plan, whose instances may explain a frame (diagnosis)."""
    set_aside: frozenset[str]
    """Sensors found faulty: not believed for the rest of the run."""
    in_a_row: int
    recoveries: int
    """Reallocations and replans in the whole run (bounded by ``run_bound``)."""
    run_bound: int | None
    fix_subtasks: set[int]
    """The subtasks of a plan fix: their completing is not progress (issue 15)."""
    intake: LatestReadings | None
    _awaiting: SubtaskCompleted | None
    """A completion whose ADD LIST waits for readings taken after it (pushed sensors)."""
    _instant_over: bool
    """Whether the instant of the awaited completion is over (every process has seen it)."""
    _settled: SubtaskCompleted | None
    _check_due: bool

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
                self.model.monitorable_of(c for c in rows[0] if c in common) if rows else []
            )

    def _subtask(self, subtask_id: int) -> tuple[Subtask, tuple[PlanStep, ...]] | None:
        for s in self.subtasks:
            if s.id == subtask_id:
                i = self.first_step[s.id]
                return s, tuple(self.steps[i : i + len(s.elements)])
        return None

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


def parse_action(text: str) -> Condition:
    """A condition or action as a message carries it (its text), parsed."""
    from symbiont.language.lexer import Source
    from symbiont.language.parser import parse_goal

    return parse_goal(Source("message", text))
