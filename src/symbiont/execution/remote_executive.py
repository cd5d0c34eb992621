"""The executive in a process of its own: ``symbiont serve executive JOB`` (issue 11).

The clock across processes belongs to the executive (settled): its process is the clock's
master (``ClockMaster``) and every other process follows. ``serve_executive`` waits for the
run (``RunStarted``: the run's process announced its modules and wrote its header), takes
the modules its header lists and those announced then as the ones the clock waits for,
and drives the job as the executive of ``symbiont run`` does (Section 4's program flow,
``executive.py``): it asks for the plan, the allocation and the approval across the bus,
dispatches, and stops dispatching while a module is gone.

``symbiont run JOB --external executive`` is then a follower (``follow``): its modules run
on the executive's clock, and ``ExecutiveView`` keeps what the run's summary and its cell
ask of an executive -- the subtask in flight, the plan's EMT rows, the world model, whether
the job is over -- from the messages.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from symbiont.allocation.resources import Resources
from symbiont.bus.bus import Bus, Unsubscribe
from symbiont.bus.clock import Clock, VirtualClock
from symbiont.bus.messages import (
    Dispatch,
    JobAborted,
    JobCompleted,
    Message,
    PlanReady,
    PlanRevised,
    RunStarted,
    SubtaskCompleted,
    WorldModelUpdated,
)
from symbiont.bus.zenoh import ZenohBus
from symbiont.execution.cell import Scheduler
from symbiont.execution.convert import conditions_from, patterns_from
from symbiont.execution.executive import Executive, ExecutiveOptions
from symbiont.execution.sync import ClockFollower, ClockMaster
from symbiont.job import Job
from symbiont.planning.steps import apply_lists


class _Unsubscribed:
    """A bus that takes no subscriptions: ``Executive.__init__`` without its handlers."""

    def __init__(self, bus: Bus) -> None:
        self.bus = bus

    def subscribe(self, kind: object, handler: object) -> Unsubscribe:
        return lambda: None


class ExecutiveView(Executive):
    """What the run's process knows of an executive elsewhere, kept from the messages; it
    dispatches nothing and starts nothing (see the module docstring)."""

    def __init__(
        self, bus: Bus, clock: Clock, scheduler: Scheduler, job: Job, options: ExecutiveOptions
    ) -> None:
        Executive.__init__(self, _Unsubscribed(bus), clock, scheduler, job, options)  # type: ignore[arg-type]
        self.bus = bus
        bus.subscribe(PlanReady, self._planned)
        bus.subscribe(PlanRevised, self._revised)
        bus.subscribe(Dispatch, self._dispatched)
        bus.subscribe(SubtaskCompleted, self._completed)
        bus.subscribe(WorldModelUpdated, self._recorded)
        bus.subscribe(JobCompleted, self._over)
        bus.subscribe(JobAborted, self._over)

    def start(self) -> None:
        """The executive elsewhere starts the job."""

    def module_lost(self, module: str) -> None:
        """The executive elsewhere stops dispatching."""

    def module_back(self, module: str, resources: tuple[str, ...] = ()) -> None:
        """The executive elsewhere carries on."""

    def _planned(self, m: PlanReady) -> None:
        if self.plan is None:  # the executive's plan; a replan's reply goes to the Monitor
            self.plan, self.emt, self.subtasks = m, m.emt, m.task_tree.subtasks

    def _revised(self, m: PlanRevised) -> None:
        self.emt, self.subtasks = m.emt, m.task_tree.subtasks

    def _dispatched(self, d: Dispatch) -> None:
        self.in_flight = d

    def _completed(self, m: SubtaskCompleted) -> None:
        if self.in_flight is not None and self.in_flight.subtask_id == m.subtask_id:
            self.in_flight = None

    def _recorded(self, m: WorldModelUpdated) -> None:
        apply_lists(
            patterns_from(m.deleted, "WorldModelUpdated.deleted"),
            conditions_from(m.added, "WorldModelUpdated.added"),
            self.world,
        )

    def _over(self, m: Message) -> None:
        self.finished = True


def follow_clock(bus: Bus, clock: Clock) -> None:
    """The process's clock follows the executive's: each message says what time it is."""

    def follow(m: Message) -> None:
        if m.time_s > clock.now():
            clock.advance_to(m.time_s)

    bus.subscribe(Message, follow)


def follow(follower: ClockFollower, over: Callable[[], bool], bus: Any) -> None:
    """Follow the executive's clock until the job is over (the run's process, issue 11)."""
    while not over() and not follower.ended:
        follower.step()
    for _ in range(40):  # "over" may overtake the last messages (another key): take them in
        if over():
            break
        bus.wait(0.05)
        bus.run_until_idle()


def serve_executive(
    bus: ZenohBus,
    job: Job,
    resources: Resources,
    *,
    planner: str = "goalstack",
    policy: str = "",
    say: Callable[[str], None] = print,
) -> str:
    """The executive in a process of its own until the job ends (see the module docstring)."""
    from symbiont.execution.wiring import bound, follow_presence

    clock = VirtualClock()
    scheduler = Scheduler(clock, bus)
    started: list[RunStarted] = []
    ended: list[Message] = []
    bus.subscribe(RunStarted, started.append)
    bus.subscribe(JobCompleted, ended.append)
    bus.subscribe(JobAborted, ended.append)
    bus.announce("executive")
    say(f"executive: serving on {bus.describe()}; waiting for the run")
    while not started:
        bus.wait(0.1)
        bus.run_until_idle()
    # the run's own modules as its header lists them, and whatever else is announced
    run = {module for p in started[0].processes for module in p.modules}
    others = (bus.announced() | run) - {"executive"}
    monitored = "monitor" in others
    options = ExecutiveOptions(planner, policy, resources.handover_s, monitored, resources.names)
    executive = Executive(bus, clock, scheduler, job, options)
    bound(bus, scheduler, executive, clock)

    follow_presence(bus, executive, frozenset(others))
    master = ClockMaster(bus, others, lambda: bool(ended))
    say(f"executive: running {job.name} with {', '.join(sorted(others))}")
    scheduler.after(0.0, executive.start)
    scheduler.run(sync=master)
    end = ended[0] if ended else None
    if isinstance(end, JobCompleted):
        return f"executive: job completed at {end.time_s:.1f} s"
    if isinstance(end, JobAborted):
        return f"executive: job aborted: {end.reason}"
    return "executive: the run ended"
