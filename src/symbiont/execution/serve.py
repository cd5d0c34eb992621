"""One module of the run in a process of its own: ``symbiont serve MODULE JOB`` (issue 11).

Every served module follows the executive's clock (``ClockFollower``: its messages say what
time it is; it answers the barrier when it is quiescent), announces itself (a liveliness
token) and serves until the job ends.

``serve cell`` is the simulated cell (``symbiont.execution.cell_module``): the true world,
the seeded draws and the fault injection. When the run starts (``RunStarted``) it plays every
resource and the sensor suite that no other process announces -- the simulated human, and
the robot and the sensors unless ``serve robot``/``serve sensors`` play them (a ``human``
token is the human interface's, never the resource's) -- drawing what
the run's own cell would (``cell_draws``), and performs the subtasks of the resources served
elsewhere when they report them done. ``serve robot`` answers the ``Dispatch``es for its
resource with ``SubtaskStarted`` and ``SubtaskCompleted`` (``SimulatedResource``), drawing
each attempt from the same seed; the cell, wherever it is, performs what it did.

``serve sensors`` plays the job's simulated sensor suite over the cell's world as the cell
tells it: it asks for the whole state (``CellStateRequested``) once it hears the run -- at
the start, or when it joins again after a restart -- and follows each ``CellChanged``. It
pushes a ``SensorReading`` of every sensor every ``period_s`` of job time and whenever the
world changes (sensors are pushed: ``symbiont.monitoring.intake``).

``serve human`` is the human interface (issue 11, settled): it approves the allocation and
answers the Automated Monitor's questions (``serve_human``) -- at its terminal, at the web
page or by the scenario's script, as ``symbiont.interface.bus_commands`` chooses -- while the
simulated human *resource* stays with the cell or the run's process.

``serve planner`` and ``serve allocator`` are the Job Planner and the DTA, answering their
requests (``PlanRequested``; ``AllocationRequested``, ``AllocationOverridden``,
``ReallocateRequested``) as request/reply messages with correlation ids.
"""

from __future__ import annotations

import random
from collections.abc import Callable

from symbiont.allocation.resources import Resources
from symbiont.bus.clock import VirtualClock
from symbiont.bus.errors import BusError
from symbiont.bus.messages import (
    SIMULATED_CELL,
    CellState,
    CellStateRequested,
    Dispatch,
    JobAborted,
    JobCompleted,
    Message,
    PlanReady,
    RunStarted,
)
from symbiont.bus.zenoh import ZenohBus
from symbiont.errors import JobFileError
from symbiont.execution.cell import Scheduler, SimulatedResource, SimulatedWorld
from symbiont.execution.cell_module import (
    CellModule,
    PlanRows,
    RemoteEffects,
    SensorPusher,
    WorldMirror,
    perform_subtask,
)
from symbiont.execution.modules import (
    AllocatorModule,
    Approver,
    Decider,
    HumanInterface,
    JobPlannerModule,
    approve_all,
)
from symbiont.execution.monitor import AutomatedMonitor, MonitorOptions
from symbiont.execution.scenario import FaultInjector, Scenario
from symbiont.execution.sync import ClockFollower
from symbiont.execution.wiring import HUMAN, resource_seeds, who_else
from symbiont.job import Job
from symbiont.monitoring.intake import LatestReadings
from symbiont.monitoring.sensor_model import SensorModel
from symbiont.monitoring.simulated import SimulatedSensors
from symbiont.planning.problem import Limits
from symbiont.recovery.fixes import PlanFixes

Say = Callable[[str], None]


def _quiet(_: str) -> None:
    """Say nothing (the default ``say``)."""


def cell_draws(
    resources: Resources, seed: int
) -> tuple[dict[str, float], random.Random, random.Random]:
    """The seeds of each resource's draws, the sensor suite's and the fault injector's
    generators: what the run's own cell draws from ``seed`` (``wiring.wire``), in its order."""
    rng = random.Random(seed)
    seeds = resource_seeds(resources, rng)
    return seeds, random.Random(rng.random()), random.Random(rng.random())


def _follow(
    bus: ZenohBus, clock: VirtualClock | None = None
) -> tuple[VirtualClock, Scheduler, list[Message]]:
    """A clock (``clock``, or a new one) that follows the executive's (its messages say what
    time it is), a scheduler on it, and the list that the job's end is put in."""
    clock = clock or VirtualClock()
    ended: list[Message] = []

    def follow(m: Message) -> None:
        if m.time_s > clock.now():
            clock.advance_to(m.time_s)
        if isinstance(m, JobCompleted | JobAborted):
            ended.append(m)

    bus.subscribe(Message, follow)  # first: the clock is at the message's time
    return clock, Scheduler(clock, bus), ended


def serve_resource(
    bus: ZenohBus,
    resources: Resources,
    name: str,
    seed: int = 0,
    *,
    say: Say = _quiet,
    idle_rounds: int | None = None,
) -> str:
    """Play resource ``name`` on ``bus`` until the job ends; how it ended, in a line.

    ``idle_rounds`` stops after that many 50 ms waits with nothing arriving (for tests);
    ``None`` serves until the job ends.
    """
    chosen = [r for r in resources if r.name == name]
    if not chosen:
        raise BusError(f"no resource {name!r} in the job (resources: {', '.join(resources.names)})")
    clock, scheduler, ended = _follow(bus)
    seeds = resource_seeds(resources, random.Random(seed))
    SimulatedResource(chosen[0], bus, scheduler, random.Random(seeds[name]), _nothing)
    return _serve(bus, (name,), scheduler, ended, say, idle_rounds)


def _nothing(_: object) -> None:
    """A resource served alone changes no world here: the cell performs what it reports."""


def serve_cell(
    bus: ZenohBus,
    job: Job,
    resources: Resources,
    model: SensorModel | None,
    scenario: Scenario | None = None,
    seed: int = 0,
    *,
    period_s: float = 1.0,
    say: Say = _quiet,
    idle_rounds: int | None = None,
) -> str:
    """The simulated cell in a process of its own until the job ends (see the docstring)."""
    clock, scheduler, ended = _follow(bus)
    world = SimulatedWorld(job.problem.state)
    cell = CellModule(bus, clock, world)
    plan = PlanRows(bus)
    seeds, sensor_rng, injector_rng = cell_draws(resources, seed)
    played: dict[str, SimulatedResource] = {}
    injector: list[FaultInjector] = []
    suite: list[SimulatedSensors] = []
    started: list[RunStarted] = []

    def missed(subtask_id: int) -> bool:
        return bool(injector) and injector[0].missed(subtask_id)

    def perform(d: Dispatch) -> None:
        perform_subtask(world, plan.rows(d.subtask_id), missed(d.subtask_id))

    def start(m: RunStarted) -> None:
        """The run has started, every module it waited for present: play the rest."""
        if started:
            return
        started.append(m)
        run = {name for p in m.processes for name in p.modules}
        present = bus.announced()  # as the run saw them: a token may not have reached us yet
        for r in resources:  # "human" announced is the human interface, never the resource
            if r.name not in present or r.name in run or r.name == HUMAN:
                played[r.name] = SimulatedResource(
                    r, bus, scheduler, random.Random(seeds[r.name]), perform
                )
        RemoteEffects(bus, world, plan.rows, lambda name: name not in played, missed)
        if model is not None:
            suite.append(SimulatedSensors(model, lambda: tuple(world.true_state), sensor_rng))
            bus.subscribe(PlanReady, planned)
        if model is not None and ("sensors" not in present or "sensors" in run):
            pusher = SensorPusher(bus, scheduler, suite[0], "sensors", period_s)
            cell.listeners.append(pusher.push)
            pusher.tick()
        say(f"cell: playing {', '.join([*played, *(['sensors'] if cell.listeners else [])])}")

    def planned(m: PlanReady) -> None:
        """The first plan: the faults are placed in it (``FaultInjector.plan_ready``); a
        fault at a step the plan does not have aborts the job, said in one line."""
        if injector or ended:
            return
        faults = FaultInjector(
            scenario or Scenario(), bus, scheduler, world, suite[0], played, injector_rng,
            actions=[r.name for r in job.problem.rules],
        )  # fmt: skip
        injector.append(faults)
        try:
            faults.plan_ready(m)
        except JobFileError as e:
            say(f"symbiont: {e}")
            bus.publish(
                JobAborted(time_s=clock.now(), sender=SIMULATED_CELL, job=job.name, reason=str(e))
            )

    bus.subscribe(RunStarted, start)
    return _serve(bus, ("cell",), scheduler, ended, say, idle_rounds)


def serve_sensors(
    bus: ZenohBus,
    model: SensorModel,
    seed: int = 0,
    *,
    resources: Resources | None = None,
    period_s: float = 1.0,
    say: Say = _quiet,
    idle_rounds: int | None = None,
) -> str:
    """Push the readings of the simulated suite of ``model`` until the job ends (see above);
    with the job's ``resources`` its noise is drawn as the run's own cell draws it."""
    name = "sensors"
    clock, scheduler, ended = _follow(bus)
    rng = cell_draws(resources, seed)[1] if resources is not None else random.Random(seed)
    mirror = WorldMirror(bus)
    suite = SimulatedSensors(model, mirror.state, rng)
    pusher = SensorPusher(bus, scheduler, suite, name, period_s)
    mirror.listeners.append(pusher.push)
    heard: list[bool] = []

    def hear(m: Message) -> None:
        if m.sender != name and not heard:
            heard.append(True)

    def join() -> None:
        """Once the run is heard (its start, or that this suite is back), ask the cell."""
        if mirror.world is not None or not heard or not bus.responding(CellStateRequested):
            return
        cid = f"{name}@{bus.id}#1"  # a restarted suite's question is a new one (not sensors#1)
        reply = bus.request(CellStateRequested(time_s=clock.now(), sender=name, correlation_id=cid))
        if isinstance(reply, CellState):
            if reply.time_s > clock.now():
                clock.advance_to(reply.time_s)
            mirror.start(reply)
            pusher.tick()

    bus.subscribe(Message, hear)
    return _serve(bus, (name,), scheduler, ended, say, idle_rounds, join)


def serve_human(
    bus: ZenohBus,
    approver: Approver = approve_all,
    decider: Decider | None = None,
    decided_by: str = "human",
    *,
    clock: VirtualClock | None = None,
    attach: Callable[[ZenohBus], None] | None = None,
    say: Say = _quiet,
    idle_rounds: int | None = None,
) -> str:
    """The human interface (the Presenter/Interpreter, 3.3 and 3.2.1) in a process of its own
    until the job ends: it answers ``ApprovalRequested`` with ``approver`` and the Automated
    Monitor's ``HumanDecisionRequested`` with ``decider`` (``HumanInterface``), as
    request/reply messages matched by correlation id. A person's answer is awaited on the
    thread that drives the bus, never in a Zenoh callback; meanwhile the asking module waits
    for the reply and the clock stands still. ``clock``: the one the interface reads (the
    web page's); ``attach`` is given the bus first (the page sees every message)."""
    clock, scheduler, ended = _follow(bus, clock)
    if attach is not None:
        attach(bus)
    HumanInterface(bus, clock, approver, decider, decided_by)
    return _serve(bus, (HUMAN,), scheduler, ended, say, idle_rounds)


def serve_planner(
    bus: ZenohBus,
    job: Job,
    limits: Limits | None = None,
    *,
    say: Say = _quiet,
    idle_rounds: int | None = None,
) -> str:
    """The Job Planner (Fig. 5) in a process of its own: it answers ``PlanRequested``."""
    clock, scheduler, ended = _follow(bus)
    JobPlannerModule(bus, clock, job, limits or Limits())
    return _serve(bus, ("planner",), scheduler, ended, say, idle_rounds)


def serve_allocator(
    bus: ZenohBus,
    resources: Resources,
    policy: str = "",
    *,
    say: Say = _quiet,
    idle_rounds: int | None = None,
) -> str:
    """The Dynamic Task Allocator (Fig. 6) in a process of its own: it answers
    ``AllocationRequested``, ``AllocationOverridden`` and ``ReallocateRequested``."""
    clock, scheduler, ended = _follow(bus)
    AllocatorModule(bus, clock, resources, policy)
    return _serve(bus, ("allocator",), scheduler, ended, say, idle_rounds)


def serve_monitor(
    bus: ZenohBus,
    job: Job,
    resources: Resources,
    model: SensorModel,
    fixes: PlanFixes,
    options: MonitorOptions | None = None,
    *,
    say: Say = _quiet,
    idle_rounds: int | None = None,
) -> str:
    """The Automated Monitor (Section 3) in a process of its own, on pushed readings.

    It needs the sensors in a process of their own too (``serve sensors``): it judges their
    ``SensorReading``s (``monitoring.intake``), asks the human and the DTA across the bus,
    and answers the executive's ``GoalCheckRequested``. The cell cannot be inspected from
    here: the goal is checked in the world model."""
    clock, scheduler, ended = _follow(bus)
    options = options or MonitorOptions()
    intake = LatestReadings(bus, clock, model, options.stale_s)
    AutomatedMonitor(
        bus, clock, scheduler, job, model, intake, fixes, options,
        who_else=lambda elements, now_on: who_else(resources, elements, now_on),
    )  # fmt: skip
    return _serve(bus, ("monitor",), scheduler, ended, say, idle_rounds)


def _serve(
    bus: ZenohBus,
    modules: tuple[str, ...],
    scheduler: Scheduler,
    ended: list[Message],
    say: Say,
    idle_rounds: int | None,
    each: Callable[[], None] | None = None,
) -> str:
    """Announce ``modules``, follow the executive's clock until the job ends (calling
    ``each`` before every step); how it ended, in a line."""
    name = modules[0]
    follower = ClockFollower(bus, scheduler, modules)
    for module in modules:
        bus.announce(module)
    say(f"{name}: serving on {bus.describe()}")
    quiet = 0
    while not ended and not follower.ended:
        if each is not None:
            each()
        before = bus.arrived + len(follower.controls)
        follower.step()
        quiet = 0 if bus.arrived + len(follower.controls) != before else quiet + 1
        if idle_rounds is not None and quiet >= idle_rounds:
            return f"{name}: nothing arrived for a while; stopping"
    for _ in range(40):  # "over" may overtake the last messages (another key): take them in
        if ended:
            break
        bus.wait(0.05)
        bus.run_until_idle()
    end = ended[0] if ended else None
    if isinstance(end, JobCompleted):
        return f"{name}: job completed at {end.time_s:.1f} s"
    if isinstance(end, JobAborted):
        return f"{name}: job aborted: {end.reason}"
    return f"{name}: the run ended"
