"""A run's modules wired on a bus, with the simulated cell they drive (``wire``).

``wire`` builds the Job Planner, the DTA, the human interface, the executive, the Automated
Monitor (with sensors), one simulated resource per resource of the job (or a person, or a
resource in a process of its own) and the fault injector, on one bus and one scheduler;
nothing runs yet. ``symbiont.execution.run`` runs what it returns to the end of the job and
``symbiont.execution.resume`` replays it against a journal. The ``Recorder`` watches the
bus for the Gantt chart's bars and how the job ended.
"""

from __future__ import annotations

import random
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field, replace
from functools import partial
from typing import TYPE_CHECKING

from symbiont.allocation.exploration import Explorer
from symbiont.allocation.learning import Learner, Observation, observation_of
from symbiont.allocation.resources import Resource, Resources
from symbiont.bus.bus import Bus, InProcessBus, Transport
from symbiont.bus.clock import Clock, VirtualClock
from symbiont.bus.errors import BusError
from symbiont.bus.messages import (
    EXECUTIVE,
    AllocationProposed,
    ApprovalRequested,
    Dispatch,
    FaultInjected,
    JobAborted,
    JobCompleted,
    Message,
    PlanReady,
    PlanRevised,
    SubtaskCompleted,
    SubtaskInterrupted,
    SubtaskStarted,
)
from symbiont.errors import ResourcesError
from symbiont.execution.cell import Barrier, Inbox, Scheduler, SimulatedResource, SimulatedWorld
from symbiont.execution.cell_module import (
    CellModule,
    Rows,
    WorldMirror,
    perform_subtask,
    rows_in,
)
from symbiont.execution.cell_module import holds_true as holds_true  # resume.py's, with rows_of
from symbiont.execution.convert import tree_from_data
from symbiont.execution.executive import Executive, ExecutiveOptions
from symbiont.execution.modules import (
    AllocatorModule,
    Approver,
    Decider,
    HumanInterface,
    JobPlannerModule,
    approve_all,
)
from symbiont.execution.monitor import AutomatedMonitor, MonitorOptions
from symbiont.execution.person import PersonResource
from symbiont.execution.scenario import FaultEvent, FaultInjector, Scenario, ScriptedHuman
from symbiont.execution.timeline import TimelineBuilder
from symbiont.job import Job
from symbiont.language.terms import Condition
from symbiont.monitoring.intake import LatestReadings
from symbiont.monitoring.sensor_model import SensorModel
from symbiont.monitoring.simulated import SimulatedSensors
from symbiont.planning.problem import Limits
from symbiont.planning.task_tree import TaskTree
from symbiont.planning.unify import Unifier
from symbiont.planning.world import WorldModel, satisfy
from symbiont.recovery.fixes import PlanFixes

if TYPE_CHECKING:
    from symbiont.bus.zenoh import ZenohBus
    from symbiont.execution.sync import ClockFollower

MODULES = ("planner", "allocator", "executive", "human", "cell", "robot", "sensors")
"""The modules of a run that ``symbiont serve`` can also run alone, as they announce
themselves (``monitor`` too, when the Automated Monitor watches the run). The resources and
the sensor suite are the cell's: with ``cell`` external they are where the cell is, unless
named too (``symbiont.execution.serve_cell``)."""
HUMAN = "human"
"""The human interface's module name (``symbiont serve human``; issue 11, settled: "the
simulated human resource belongs to ``serve cell``"). A resource of the job may have that
name too; it is never the one elsewhere: the run's process or the cell plays it."""
TIME_BOUND = 20.0
"""A run ends when its simulated time passes this many times the expected makespan."""


@dataclass(frozen=True, slots=True)
class Bar:
    """One subtask on the arm: who did it, from when to when (for the Gantt chart)."""

    subtask_id: int
    name: str
    resource: str
    start_s: float
    end_s: float
    expected_s: float
    outcome: str


@dataclass(frozen=True, slots=True)
class Monitoring:
    """What the Automated Monitor needs: the sensor model, the plan fixes, the options."""

    model: SensorModel
    fixes: PlanFixes | None = None
    """The plan fixes; none: every replan is complete."""
    options: MonitorOptions = MonitorOptions()
    scenario: Scenario = Scenario()
    watch: bool = True
    """``False``: the scenario's faults are injected but no Monitor watches (``--no-monitor``
    with ``--scenario``: what the faults do to an unmonitored cell)."""


@dataclass(slots=True)
class Recorder:
    """Watches the bus: the bars of the Gantt chart and how the job ended."""

    names: dict[int, str] = field(default_factory=dict)
    expected: dict[int, float] = field(default_factory=dict)
    started: dict[int, tuple[str, float]] = field(default_factory=dict)
    bars: list[Bar] = field(default_factory=list)
    end: JobCompleted | JobAborted | None = None
    count: int = 0
    expected_makespan_s: float = 0.0
    tree: TaskTree | None = None
    learning: tuple[int, ...] | None = None
    numbers: dict[Message, int] = field(default_factory=dict)
    """The message number of each SubtaskCompleted and SubtaskInterrupted not yet learned
    from, by the message's value (a transport may deliver a decoded copy of what was sent)."""

    labels: dict[int, str] = field(default_factory=dict)

    def __call__(self, m: Message) -> None:
        self.count += 1
        if isinstance(m, PlanReady | PlanRevised):
            for s in m.task_tree.subtasks:
                if s.label:
                    self.labels[s.id] = s.label
        if isinstance(m, SubtaskCompleted | SubtaskInterrupted):
            self.numbers[m] = self.count
        if isinstance(m, PlanReady) and self.tree is None:
            self.tree = tree_from_data(m.task_tree)
        if self.learning is None and isinstance(m, AllocationProposed):
            self.learning = tuple(a.subtask_id for a in m.assignments if a.learning)
        if isinstance(m, Dispatch):
            self.names[m.subtask_id] = " + ".join(m.elements)
            self.expected[m.subtask_id] = m.expected_s
        elif isinstance(m, SubtaskStarted):
            self.started[m.subtask_id] = (m.resource, m.time_s)
        elif isinstance(m, SubtaskCompleted):
            resource, start = self.started.pop(m.subtask_id)
            self.bars.append(
                Bar(
                    m.subtask_id,
                    self.names.get(m.subtask_id, ""),
                    resource,
                    start,
                    m.time_s,
                    self.expected.get(m.subtask_id, 0.0),
                    m.outcome,
                )
            )
        elif isinstance(m, JobCompleted | JobAborted) and self.end is None:
            self.end = m
        if isinstance(m, ApprovalRequested) and m.sender == EXECUTIVE:
            self.expected_makespan_s = m.expected_makespan_s  # the last asked is executed


@dataclass(slots=True)
class Wiring:
    """One run's modules on their bus, and the simulated cell they drive."""

    job: Job
    resources: Resources
    seed: int
    monitoring: Monitoring | None
    clock: Clock
    bus: Transport
    scheduler: Scheduler
    recorder: Recorder
    timeline: TimelineBuilder
    executive: Executive
    world: SimulatedWorld
    simulated: dict[str, SimulatedResource]
    injector: FaultInjector | None
    monitor: AutomatedMonitor | None
    sensors: SimulatedSensors | None
    run_id: str = ""
    sync: Barrier | None = None
    """The clock barrier across processes, when resources run in processes of their own."""
    watching: bool = False
    """Whether the Automated Monitor watches the run."""
    interrupted: str = ""
    """The signal that stopped the run (``SIGINT``, ``SIGTERM``), if one did."""
    follower: ClockFollower | None = None
    """The run's side of the clock barrier when the executive is a process of its own."""
    faults_seen: list[FaultEvent] = field(default_factory=list)
    """The faults the cell said happened (``FaultInjected``), when it is a process of its own."""
    human: HumanInterface | None = None
    """The human's side: its approver and decider belong to the process, not the run."""


def wire(
    job: Job,
    resources: Resources,
    *,
    policy: str = "",
    planner: str = "goalstack",
    seed: int = 0,
    clock: Clock | None = None,
    approver: Approver = approve_all,
    sinks: Iterable[Callable[[Message], None]] = (),
    limits: Limits | None = None,
    monitoring: Monitoring | None = None,
    decider: Decider | None = None,
    learner: Learner | None = None,
    explorer: Explorer | None = None,
    truth: Resources | None = None,
    run_id: str = "",
    bus: Transport | None = None,
    external: tuple[str, ...] = (),
    inbox: Inbox | None = None,
    people: Mapping[str, Callable[[PersonResource], None]] = {},  # noqa: B006 -- read only
    attach: Callable[[Transport], None] | None = None,
    header: Message | Callable[[Transport, tuple[str, ...]], Message] | None = None,
    decided_by: str = "",
) -> Wiring:
    """Build a run's modules on ``bus`` (an ``InProcessBus`` if none) and its simulated cell;
    nothing runs yet. ``sinks`` see every message (the event log first). ``header``, the
    run's ``RunStarted`` (or a function of the bus and the modules' names that makes it), is
    the first message sent. ``external`` names resources of the cell that run in processes
    of their own (``symbiont serve robot``) on a ``ZenohBus``: they are not simulated here,
    the clock waits for them (``symbiont.execution.sync``) and dispatching stops while one
    is gone. ``human`` in ``external`` is the human interface (``symbiont serve human``): it
    approves and decides there, so ``approver`` and ``decider`` are not used; the simulated
    human resource stays here (or in the cell). ``people`` names the resources a person
    performs (``PersonResource``, each passed to its function to be told Done or Failed);
    ``inbox`` is how what they say reaches the run; ``attach`` is given the run's bus first
    (a human interface that publishes on it). ``decided_by``: who the answers are said to
    come from (default: the human with a ``decider``, else the scenario's ``script``)."""
    clock = clock or VirtualClock()
    watching = monitoring is not None and monitoring.watch
    bus = bus if bus is not None else InProcessBus()
    if attach is not None:
        attach(bus)
    hosted = (*MODULES, *(("monitor",) if watching else ()))
    remote_cell = "cell" in external  # the true world, the resources and the sensors elsewhere
    elsewhere = set(external) | ({"robot", "sensors"} if remote_cell else set())
    modules = tuple(m for m in hosted if m not in elsewhere)
    interface = HUMAN not in external  # else approval and decisions are the served human's
    elsewhere.discard(HUMAN)  # the simulated human is played here (or by the cell)
    announce = getattr(bus, "announce", None)
    if announce is not None:
        for module in modules:
            announce(module)
    recorder = Recorder()
    bus.add_sink(recorder)
    timeline = TimelineBuilder()
    bus.add_sink(timeline)
    for sink in sinks:
        bus.add_sink(sink)
    learn = None if learner is None else _Learning(learner, recorder, run_id)
    if truth is not None:
        _same_resources(truth, resources)
    if header is not None:
        bus.publish(header if isinstance(header, Message) else header(bus, modules))

    def performed(m: SubtaskCompleted) -> None:
        """A subtask an external resource did: its effects happen in the true world here."""
        if m.resource in external and m.resource != HUMAN and m.outcome != "failure":
            dispatched = executive.in_flight
            if dispatched is not None and dispatched.subtask_id == m.subtask_id:
                perform(dispatched)

    led = "executive" in external  # the executive elsewhere owns the clock: follow it
    if led:
        from symbiont.execution.remote_executive import follow_clock

        follow_clock(bus, clock)  # first: the clock is at each message's time
    if external and not remote_cell:
        bus.subscribe(SubtaskCompleted, performed)  # first: the world changes, then it is seen
    scheduler = Scheduler(clock, bus, inbox)
    world = SimulatedWorld(job.problem.state)
    faults_seen: list[FaultEvent] = []
    if remote_cell:  # the cell's true world and faults, as its messages say (for the summary)
        WorldMirror(bus, world)
        bus.subscribe(FaultInjected, lambda m: faults_seen.append(
            FaultEvent(m.time_s, m.kind, m.subtask_id, m.detail)
        ))  # fmt: skip
    elif "sensors" in external:  # a suite elsewhere reads the world through the cell
        CellModule(bus, clock, world)
    unifier = Unifier(job.problem.types)
    rng = random.Random(seed)
    if "planner" not in external:
        JobPlannerModule(bus, clock, job, limits or Limits())
    if "allocator" not in external:
        # with a learner, the DTA allocates by what has been learned so far, this run included
        AllocatorModule(bus, clock, learner.resources if learner else resources, policy, explorer)
    answered_by = "human"
    if decider is None and monitoring is not None and monitoring.watch:
        decider, answered_by = ScriptedHuman(monitoring.scenario), "script"
    human = None
    if interface:
        human = HumanInterface(bus, clock, approver, decider, decided_by or answered_by)
    settings = ExecutiveOptions(planner, policy, resources.handover_s, watching, resources.names)
    if led:
        from symbiont.execution.remote_executive import ExecutiveView

        executive: Executive = ExecutiveView(bus, clock, scheduler, job, settings)
    else:
        executive = Executive(bus, clock, scheduler, job, settings)
    injector: FaultInjector | None = None
    monitor: AutomatedMonitor | None = None
    sensors: SimulatedSensors | None = None

    perform = Performer(world, executive)
    cell = truth if truth is not None else resources
    seeds = resource_seeds(cell, rng)
    simulated = {
        r.name: SimulatedResource(r, bus, scheduler, random.Random(seeds[r.name]), perform)
        for r in cell
        if r.name not in elsewhere and r.name not in people and not remote_cell
    }
    for r in cell:
        if r.name in people:
            people[r.name](PersonResource(r, bus, scheduler, perform))
    if monitoring is not None and remote_cell:  # a perfect suite, for the summary only
        sensors = SimulatedSensors(monitoring.model, lambda: tuple(world.true_state), rng)
    elif monitoring is not None:
        sensors = SimulatedSensors(
            monitoring.model,
            partial(_true_world, world),
            random.Random(rng.random()),
        )
        injector = FaultInjector(
            monitoring.scenario,
            bus,
            scheduler,
            world,
            sensors,
            simulated,
            random.Random(rng.random()),
            actions=[r.name for r in job.problem.rules],
        )
        perform.injector = injector
    if "monitor" in external and "sensors" not in elsewhere:
        raise BusError("--external monitor needs --external sensors: it reads pushed readings")
    if monitoring is not None and sensors is not None and watching and "monitor" not in external:
        # sensors in a process of their own push their readings (monitoring.intake)
        read: SimulatedSensors | LatestReadings = sensors
        if "sensors" in elsewhere:
            read = LatestReadings(bus, clock, monitoring.model, monitoring.options.stale_s)
        monitor = AutomatedMonitor(
            bus, clock, scheduler, job, monitoring.model, read,
            monitoring.fixes or PlanFixes(), monitoring.options, learn,
            who_else=partial(who_else, resources),
            inspect=None if read is not sensors else partial(_holds_in_cell, world, unifier),
            # the cell is inspected where its sensors are
        )  # fmt: skip
    elif learn is not None:
        _observe_completions(bus, learn)
    sync = None
    follower = None
    if led:
        from symbiont.execution.sync import ClockFollower

        follower = ClockFollower(bus, scheduler, modules)  # type: ignore[arg-type]
        bus.subscribe(JobAborted, lambda m: scheduler.stop())
    elif external:
        from symbiont.bus.zenoh import ZenohBus
        from symbiont.execution.sync import ClockMaster

        assert isinstance(bus, ZenohBus), "external modules need a networked bus"

        follow_presence(bus, executive, frozenset(external))
        sync = ClockMaster(bus, frozenset(external), lambda: recorder.end is not None)
    if not led:
        bound(bus, scheduler, executive, clock)
    return Wiring(
        job, resources, seed, monitoring, clock, bus, scheduler, recorder, timeline, executive,
        world, simulated, injector, monitor, sensors, run_id=run_id, sync=sync,
        watching=watching, faults_seen=faults_seen, human=human, follower=follower,
    )  # fmt: skip


def bound(bus: Transport, scheduler: Scheduler, executive: Executive, clock: Clock) -> None:
    """No run that cannot end (issue 15): an aborted job stops the simulation, whoever
    aborted it, and simulated (virtual) time is bounded by 20 times the first expected
    makespan."""
    bus.subscribe(JobAborted, partial(_stop, scheduler))
    virtual = bool(getattr(clock, "virtual", False))
    bus.add_sink(Deadline(scheduler, executive, clock, virtual))  # a reply: sinks see it


def _stop(scheduler: Scheduler, m: JobAborted) -> None:
    scheduler.stop()


@dataclass(slots=True)
class Deadline:
    """Sets the simulated-time bound at the first allocation's expected makespan."""

    scheduler: Scheduler
    executive: Executive
    clock: Clock
    virtual: bool

    def __call__(self, m: Message) -> None:
        if not isinstance(m, AllocationProposed) or m.expected_makespan_s <= 0:
            return
        scheduler = self.scheduler
        # on a real clock, time is the wall's: at a high speed, computing counts too
        if scheduler.deadline is None and not scheduler.stopped and self.virtual:
            bound = TIME_BOUND * m.expected_makespan_s
            scheduler.deadline = self.clock.now() + bound
            scheduler.on_deadline = partial(
                self.executive.abort,
                f"simulated time passed {TIME_BOUND:g} times the expected makespan"
                f" ({bound:.0f} s of {m.expected_makespan_s:.0f} s expected)",
            )


@dataclass(slots=True)
class _Learning:
    """What the run learns from: an observation read from ``message``, stamped with the run
    id and the message's number."""

    learner: Learner
    recorder: Recorder
    run_id: str

    def __call__(self, observation: Observation, message: Message) -> None:
        number = self.recorder.numbers.pop(message, 0)
        self.learner.observe(replace(observation, run=self.run_id, message=number))


@dataclass(slots=True)
class _Completions:
    """Without the Automated Monitor, each completed subtask is observed as it reports."""

    learn: Callable[[Observation, Message], None]
    dispatched: dict[int, Dispatch] = field(default_factory=dict)

    def dispatch(self, d: Dispatch) -> None:
        self.dispatched[d.subtask_id] = d

    def completed(self, m: SubtaskCompleted) -> None:
        d = self.dispatched.pop(m.subtask_id, None)
        if d is not None:
            self.learn(observation_of(d, m), m)


def _observe_completions(bus: Bus, learn: Callable[[Observation, Message], None]) -> None:
    completions = _Completions(learn)
    bus.subscribe(Dispatch, completions.dispatch)
    bus.subscribe(SubtaskCompleted, completions.completed)


def _same_resources(truth: Resources, resources: Resources) -> None:
    """The truth of a simulated cell is of the job's resources, no more, no fewer."""
    if set(truth.names) != set(resources.names):
        raise ResourcesError(
            truth.source, 1, 1,
            f"expected the resources of {resources.source} ({', '.join(resources.names)}),"
            f" found {', '.join(truth.names)}",
        )  # fmt: skip


def follow_presence(bus: ZenohBus, executive: Executive, modules: frozenset[str]) -> None:
    """Tell ``executive`` each time one of ``modules`` (in processes of their own) goes or
    comes back (liveliness, issue 11): it stops dispatching, and goes on when it is back."""

    def presence(module: str, alive: bool) -> None:
        if module in modules:
            if alive:
                executive.module_back(module, served_resources(module))
            else:
                executive.module_lost(module)

    bus.on_presence(presence)


def served_resources(module: str) -> tuple[str, ...]:
    """The resources a module served elsewhere performs: its own name's, unless it is the
    human interface (which performs none; the simulated human is not where it is)."""
    return () if module == HUMAN else (module,)


def resource_seeds(cell: Iterable[Resource], rng: random.Random) -> dict[str, float]:
    """The seed of each simulated resource's draws, in the cell's order, from the run's rng.

    ``symbiont serve robot`` draws the same seeds, so a resource in a process of its own
    draws what it would have drawn in the run's process."""
    return {r.name: rng.random() for r in cell}


def who_else(resources: Resources, elements: tuple[str, ...], now_on: str) -> tuple[str, ...]:
    """The resources other than ``now_on`` that may do a subtask of these actions."""
    names = {e.split("(", 1)[0] for e in elements}
    out = []
    for r in resources:
        if r.name == now_on or names & r.cannot:
            continue
        if any(names & o.must for o in resources if o.name != r.name):
            continue
        out.append(r.name)
    return tuple(out)


def rows_of(executive: Executive, subtask_id: int) -> Rows:
    """The (PRECONDITIONS, ADD, DELETE) lists of a subtask's elements, from the current EMT."""
    return rows_in(executive.subtasks, executive.emt, subtask_id)


@dataclass(slots=True)
class Performer:
    """A subtask succeeded in the cell: its effects happen in the true world (unless the
    action cannot happen in it, or the fault injector made the grasp miss)."""

    world: SimulatedWorld
    executive: Executive
    injector: FaultInjector | None = None

    def __call__(self, d: Dispatch) -> None:
        injector = self.injector
        missed = injector is not None and injector.missed(d.subtask_id)
        perform_subtask(self.world, rows_of(self.executive, d.subtask_id), missed)


def _true_world(world: SimulatedWorld) -> WorldModel:
    return world.true_state


def _holds_in_cell(world: SimulatedWorld, unifier: Unifier, goal: Condition) -> bool:
    return satisfy(world.true_state, goal, unifier, {}) is not None
