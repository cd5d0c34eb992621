"""One module of the cell in a process of its own: ``symbiont serve robot|sensors JOB``.

The run's process (``symbiont run JOB --bus zenoh --external robot``) leaves the named
resource out of its simulated cell; this process plays it: it answers the ``Dispatch``es
for its resource with ``SubtaskStarted`` and ``SubtaskCompleted`` (``SimulatedResource``),
drawing each attempt from the same seed it would have had in the run's process
(``resource_seeds``), and follows the executive's clock (``ClockFollower``). The effects of
its subtasks on the true world happen in the cell, which stays in the run's process.

``serve sensors`` (the run given ``--external sensors``) plays the job's simulated sensor
suite (``SimulatedSensors``, its noise drawn from ``seed``) over a world of its own: the
state the run starts from (``PlanRequested``), changed by the EMT rows of each subtask
completed (``PlanReady``/``PlanRevised``, ``SubtaskCompleted``) and by a dropped part
(``FaultInjected`` ``drop``). It pushes a ``SensorReading`` of every sensor every
``period_s`` of job time and whenever that world changes (sensors are pushed: the Monitor's
``symbiont.monitoring.intake``).
"""

from __future__ import annotations

import random
from collections.abc import Callable, Iterable

from symbiont.allocation.resources import Resources
from symbiont.bus.clock import VirtualClock
from symbiont.bus.errors import BusError
from symbiont.bus.messages import (
    FaultInjected,
    JobAborted,
    JobCompleted,
    Message,
    PlanReady,
    PlanRequested,
    PlanRevised,
    SensorReading,
    SubtaskCompleted,
)
from symbiont.bus.zenoh import ZenohBus
from symbiont.execution.cell import Scheduler, SimulatedResource, SimulatedWorld
from symbiont.execution.convert import conditions_from, patterns_from
from symbiont.execution.monitor import AutomatedMonitor, MonitorOptions
from symbiont.execution.run import resource_seeds
from symbiont.execution.sync import ClockFollower
from symbiont.execution.wiring import who_else
from symbiont.job import Job
from symbiont.monitoring.intake import LatestReadings
from symbiont.monitoring.sensor_model import SensorModel
from symbiont.monitoring.simulated import SimulatedSensors
from symbiont.planning.steps import deleted_by
from symbiont.recovery.fixes import PlanFixes


def serve_resource(
    bus: ZenohBus,
    resources: Resources,
    name: str,
    seed: int = 0,
    *,
    say: Callable[[str], None] = lambda _: None,
    idle_rounds: int | None = None,
) -> str:
    """Play resource ``name`` on ``bus`` until the job ends; how it ended, in a line.

    ``idle_rounds`` stops after that many 50 ms waits with nothing arriving (for tests);
    ``None`` serves until the job ends.
    """
    chosen = [r for r in resources if r.name == name]
    if not chosen:
        raise BusError(f"no resource {name!r} in the job (resources: {', '.join(resources.names)})")
    clock = VirtualClock()
    scheduler = Scheduler(clock, bus)
    seeds = resource_seeds(resources, random.Random(seed))
    ended: list[Message] = []

    def follow(m: Message) -> None:  # the executive's clock: its messages say what time it is
        if m.time_s > clock.now():
            clock.advance_to(m.time_s)
        if isinstance(m, JobCompleted | JobAborted):
            ended.append(m)

    bus.subscribe(Message, follow)
    SimulatedResource(chosen[0], bus, scheduler, random.Random(seeds[name]), lambda _: None)
    return _serve(bus, name, clock, scheduler, ended, say, idle_rounds)


def serve_sensors(
    bus: ZenohBus,
    model: SensorModel,
    seed: int = 0,
    *,
    period_s: float = 1.0,
    say: Callable[[str], None] = lambda _: None,
    idle_rounds: int | None = None,
) -> str:
    """Push the readings of the simulated suite of ``model`` until the job ends (see above)."""
    name = "sensors"
    clock = VirtualClock()
    scheduler = Scheduler(clock, bus)
    ended: list[Message] = []
    world: list[SimulatedWorld] = []
    rows: dict[int, list[tuple[tuple[str, ...], tuple[str, ...], tuple[str, ...]]]] = {}
    suite = SimulatedSensors(
        model, lambda: world[0].true_state if world else (), random.Random(seed)
    )

    def push() -> None:
        if world:
            for sensor, value in suite.read().items():
                bus.publish(
                    SensorReading(time_s=clock.now(), sender=name, sensor=sensor, value=value)
                )

    def tick() -> None:  # the suite's rate, in job time
        push()
        scheduler.after(period_s, tick)

    def follow(m: Message) -> None:
        if m.time_s > clock.now():
            clock.advance_to(m.time_s)
        if isinstance(m, JobCompleted | JobAborted):
            ended.append(m)
        elif isinstance(m, PlanRequested) and not world:
            world.append(SimulatedWorld(conditions_from(m.state, "PlanRequested.state")))
            tick()
        elif isinstance(m, PlanReady | PlanRevised):
            emt = iter(m.emt)
            for sub in m.task_tree.subtasks:
                rows[sub.id] = [
                    (r.preconditions, r.add, r.delete) for r in (next(emt) for _ in sub.elements)
                ]
        elif isinstance(m, SubtaskCompleted) and m.outcome != "failure" and world:
            _perform(world[0], rows.get(m.subtask_id, ()))
            push()
        elif isinstance(m, FaultInjected) and m.kind == "drop" and world:
            world[0].drop()
            push()

    bus.subscribe(Message, follow)
    return _serve(bus, name, clock, scheduler, ended, say, idle_rounds)


def serve_monitor(
    bus: ZenohBus,
    job: Job,
    resources: Resources,
    model: SensorModel,
    fixes: PlanFixes,
    options: MonitorOptions | None = None,
    *,
    say: Callable[[str], None] = lambda _: None,
    idle_rounds: int | None = None,
) -> str:
    """The Automated Monitor (Section 3) in a process of its own, on pushed readings.

    It needs the sensors in a process of their own too (``serve sensors``): it judges their
    ``SensorReading``s (``monitoring.intake``), asks the human and the DTA across the bus,
    and answers the executive's ``GoalCheckRequested``. The cell cannot be inspected from
    here: the goal is checked in the world model."""
    name = "monitor"
    clock = VirtualClock()
    scheduler = Scheduler(clock, bus)
    ended: list[Message] = []

    def follow(m: Message) -> None:
        if m.time_s > clock.now():
            clock.advance_to(m.time_s)
        if isinstance(m, JobCompleted | JobAborted):
            ended.append(m)

    bus.subscribe(Message, follow)  # first: the clock is at the message's time
    options = options or MonitorOptions()
    intake = LatestReadings(bus, clock, model, options.stale_s)
    AutomatedMonitor(
        bus, clock, scheduler, job, model, intake, fixes, options,
        who_else=lambda elements, now_on: who_else(resources, elements, now_on),
    )  # fmt: skip
    return _serve(bus, name, clock, scheduler, ended, say, idle_rounds)


def _perform(
    world: SimulatedWorld,
    rows: Iterable[tuple[tuple[str, ...], tuple[str, ...], tuple[str, ...]]],
) -> None:
    """A subtask done: its rows change the world, up to one that cannot happen in it."""
    for pre, add, delete in rows:
        if not all(deleted_by(p, world.true_state) for p in patterns_from(pre, "EMT")):
            return
        world.perform(patterns_from(delete, "EMT"), conditions_from(add, "EMT"))


def _serve(
    bus: ZenohBus,
    name: str,
    clock: VirtualClock,
    scheduler: Scheduler,
    ended: list[Message],
    say: Callable[[str], None],
    idle_rounds: int | None,
) -> str:
    """Announce ``name``, follow the executive's clock until the job ends; how it ended."""
    follower = ClockFollower(bus, scheduler, (name,))
    bus.announce(name)
    say(f"{name}: serving on {bus.describe()}")
    quiet = 0
    while not ended and not follower.ended:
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
