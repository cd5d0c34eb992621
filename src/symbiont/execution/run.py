"""One run of a job in the simulated cell: the modules wired on a bus, and what happened.

``run_job`` wires the Job Planner, the DTA, the human interface, the executive and one
simulated resource per resource of the job on a bus (``symbiont.execution.wiring``), runs
the discrete-event loop to the end of the job (``drive``), and returns a ``RunSummary``
(``summarize``). Every message goes to the event log (``runs/<time>-<job>.jsonl``), the
run's journal (``symbiont.bus.log``), from which ``symbiont.execution.resume`` continues a
run that stopped; ``replay_world`` rebuilds the world model from a log.

With a ``learner`` the run learns the resources' capabilities (3.1): each finished subtask
is an ``Observation`` -- from the Automated Monitor when it runs, else from the
``SubtaskCompleted`` itself -- stamped with the run's id and the number of the message it
was read from (its line in the event log, the journal's own records not counted), and the
DTA allocates by what has been learned so far, this run included. ``explorer`` makes the
first allocation explore (3.1, ``exploration.py``); ``truth`` gives the simulated resources
capabilities other than the estimates the DTA sees, so that learning can be tested.
"""

from __future__ import annotations

import os
import socket
import uuid
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path

from symbiont.allocation.exploration import Explorer
from symbiont.allocation.learning import Learner
from symbiont.allocation.resources import Resources
from symbiont.bus.bus import Transport
from symbiont.bus.clock import Clock, VirtualClock
from symbiont.bus.log import DEFAULT_SYNC, EventLog, SyncPolicy
from symbiont.bus.messages import (
    EXECUTIVE,
    Dispatch,
    JobAborted,
    JobCompleted,
    Message,
    ProcessData,
    RunInterrupted,
    SubtaskInterrupted,
    WorldModelUpdated,
)
from symbiont.execution.cell import Inbox
from symbiont.execution.checkpoint import Checkpointer, checkpointable, learned_by, outside_of
from symbiont.execution.convert import conditions_from, patterns_from
from symbiont.execution.header import run_started
from symbiont.execution.modules import Approver, Decider, approve_all
from symbiont.execution.monitor import Incident
from symbiont.execution.person import PersonResource
from symbiont.execution.scenario import FaultEvent
from symbiont.execution.timeline import Timeline
from symbiont.execution.wiring import (
    MODULES,
    TIME_BOUND,
    Bar,
    Monitoring,
    Wiring,
    resource_seeds,
    wire,
)
from symbiont.exitcodes import Outcome
from symbiont.job import Job
from symbiont.planning.problem import Limits
from symbiont.planning.steps import apply_lists
from symbiont.planning.task_tree import TaskTree
from symbiont.planning.unify import Unifier
from symbiont.planning.world import WorldModel, satisfy

__all__ = [
    "MODULES",
    "TIME_BOUND",
    "Bar",
    "Interrupts",
    "Monitoring",
    "RunSummary",
    "drive",
    "interrupt_subtask",
    "replay_world",
    "resource_seeds",
    "run_job",
    "summarize",
]


@dataclass(frozen=True, slots=True)
class RunSummary:
    """What a run did: how it ended (``outcome``, and the ``reason`` when aborted), how long
    it took and who did what."""

    job: str
    outcome: Outcome
    reason: str
    makespan_s: float
    expected_makespan_s: float
    bars: tuple[Bar, ...]
    handovers: int
    resources: tuple[str, ...]
    seed: int
    messages: int
    log: Path | None
    world_model: frozenset[str]
    true_world: frozenset[str]
    incidents: tuple[Incident, ...] = ()
    faults: tuple[FaultEvent, ...] = ()
    faults_not_happened: tuple[str, ...] = ()
    """The scenario's faults that did not happen, each with why (``FaultInjector``)."""
    disagreements: tuple[str, ...] = ()
    """Monitorable conditions on which the world model and a perfect reading of the simulated
    world differ."""
    unobservable: tuple[str, ...] = ()
    """Monitorable conditions the sensors still believed cannot tell at the end, because the
    Monitor set sensors aside as faulty (``set_aside``): not compared."""
    set_aside: tuple[str, ...] = ()
    """The sensors the Monitor found faulty during the run."""
    labels: tuple[tuple[int, str], ...] = ()
    """How subtasks a recovery added are shown (``8.1``), by id; the others by their id."""
    monitored: bool = False
    """Whether the Automated Monitor watched the run."""
    timeline: Timeline | None = None
    """Every attempt, incident and handover in time: what the Gantt chart and report show."""
    goal_reached: bool = False
    """Whether the job's goal holds in the simulated cell itself (not in the world model)."""
    run_id: str = ""
    """What the run's observations name it by (3.1): the event log's name without
    ``.jsonl``, unless given."""
    task_tree: TaskTree | None = None
    """The task tree of the job's first plan."""
    learning: tuple[int, ...] = ()
    """The subtasks the first allocation gave to a resource to learn (exploration)."""
    interrupted: str = ""
    """The signal that stopped the run (``SIGINT``, ``SIGTERM``; outcome ``interrupted``)."""
    replayed: int = 0
    """A resumed run: how many lines of its journal the resume replayed (after the
    checkpoint it started from, or all of them)."""
    checkpoint: str = ""
    """A resumed run: the checkpoint file it started from, if any."""

    @property
    def completed(self) -> bool:
        """The goal holds, in the world model and in the simulated cell."""
        return self.outcome is Outcome.COMPLETED

    def label(self, subtask_id: int) -> str:
        """``8`` or ``8.1`` (``symbiont.execution.numbering``)."""
        return dict(self.labels).get(subtask_id, str(subtask_id))

    def seconds_per_resource(self) -> dict[str, float]:
        out = dict.fromkeys(self.resources, 0.0)
        for b in self.bars:
            out[b.resource] += b.end_s - b.start_s
        return out

    def subtasks_per_resource(self) -> dict[str, int]:
        out = dict.fromkeys(self.resources, 0)
        for b in self.bars:
            out[b.resource] += 1
        return out


@dataclass(slots=True)
class Interrupts:
    """The signals a run was sent (SIGINT, SIGTERM), counted by the CLI's handlers.

    The first stops the run at the next safe point (the running subtask finishes); the
    second interrupts the running subtask through the Monitor and stops at once."""

    count: int = 0
    signal: str = ""

    def received(self, name: str) -> None:
        self.count += 1
        self.signal = self.signal or name


def run_job(
    job: Job,
    resources: Resources,
    *,
    policy: str = "",
    planner: str = "goalstack",
    seed: int = 0,
    clock: Clock | None = None,
    approver: Approver = approve_all,
    runs: Path | None = Path("runs"),
    watch: Callable[[Message], None] | None = None,
    limits: Limits | None = None,
    monitoring: Monitoring | None = None,
    decider: Decider | None = None,
    options: Mapping[str, object] = {},  # noqa: B006 -- read only
    files: Iterable[tuple[str, Path]] = (),
    learner: Learner | None = None,
    explorer: Explorer | None = None,
    truth: Resources | None = None,
    run_id: str | None = None,
    bus: Transport | None = None,
    external: tuple[str, ...] = (),
    inbox: Inbox | None = None,
    people: Mapping[str, Callable[[PersonResource], None]] = {},  # noqa: B006 -- read only
    attach: Callable[[Transport], None] | None = None,
    sync: SyncPolicy = DEFAULT_SYNC,
    interrupts: Interrupts | None = None,
    crash_after: int | None = None,
) -> RunSummary:
    """Plan, allocate, approve and execute ``job`` in the simulated cell.

    ``decider`` answers the Automated Monitor's questions (3.2.1); without it the scenario's
    scripted answers do (``ScriptedHuman``). ``options`` (the flags given) and ``files``
    (role, path: files read beside the job's, such as ``scenario``) go into the run's
    header, ``RunStarted``, the first message sent and the first line of the event log.
    ``learner``, ``explorer`` and ``truth``: see the module's docstring; ``run_id`` names
    the run in its observations and its header (default: the event log's name, or a fresh
    one without a log). ``bus`` is the transport the modules talk on (an ``InProcessBus`` if
    none: a ``ZenohBus`` runs them all on Zenoh in this process, each announced by its module
    name); ``external``, ``people``, ``inbox`` and ``attach``: see ``wire``. The log is the
    run's journal, under ``runs`` (none: no log), made durable as ``sync`` says;
    ``interrupts`` counts the signals that stop it (``drive``); ``crash_after`` (tests)
    raises ``SimulatedCrash`` once that many lines are written."""
    started = datetime.now(UTC)
    log = (
        EventLog.create(job.name, runs, started, sync=sync, crash_after=crash_after)
        if runs is not None
        else None
    )
    if run_id is None:
        run_id = log.path.stem if log is not None else f"run-{uuid.uuid4().hex[:12]}"
    watching = monitoring is not None and monitoring.watch

    def header(transport: Transport, modules: tuple[str, ...]) -> Message:
        return run_started(
            job,
            seed=seed,
            planner=planner,
            policy=policy,
            options=options,
            files=files,
            monitored=watching,
            started=started,
            time_s=(clock or VirtualClock()).now(),
            run_id=run_id,
            transport=transport.describe(),
            processes=(ProcessData(os.getpid(), modules, socket.gethostname()),),
        )

    sinks = [s for s in (log.write if log else None, watch) if s is not None]
    try:
        w = wire(
            job, resources, policy=policy, planner=planner, seed=seed, clock=clock,
            approver=approver, sinks=sinks, limits=limits, monitoring=monitoring,
            decider=decider, learner=learner, explorer=explorer, truth=truth, run_id=run_id,
            bus=bus, external=external, inbox=inbox, people=people, attach=attach,
            header=header,
        )  # fmt: skip
        w.scheduler.after(0.0, w.executive.start)
        checkpoints = None
        # not with a human interface attached to the bus (the page's): it is the process's
        if log is not None and explorer is None and attach is None and checkpointable(w):
            names = outside_of(w, log, watch, decider, learner)
            checkpoints = Checkpointer(w, log, lambda: names, lambda: learned_by(learner, run_id))
        drive(w, interrupts or Interrupts(), log.write if log else None, checkpoints)
        if checkpoints is not None:
            checkpoints.ended()
    finally:
        if log is not None:
            log.close()
    return summarize(w, log.path if log is not None else None)


def drive(
    w: Wiring,
    interrupts: Interrupts,
    write: Callable[[Message], None] | None,
    safe_point: Callable[[], None] | None = None,
) -> None:
    """Run to the end of the job, or to the safe point a signal asks for: with one signal,
    between subtasks; with two, at once, the running subtask interrupted (3.2.1). An
    interrupted run's journal ends with a ``RunInterrupted`` record. ``safe_point`` is
    called at every safe point (``symbiont.execution.checkpoint``)."""
    executive = w.executive
    if w.follower is not None:  # the executive is a process of its own: follow its clock
        from symbiont.execution.remote_executive import follow

        follow(w.follower, lambda: w.recorder.end is not None, w.bus)
        return

    def stop() -> bool:
        if not interrupts.count or executive.finished:
            return False
        return interrupts.count >= 2 or executive.in_flight is None

    w.scheduler.run(sync=w.sync, stop=stop, safe_point=safe_point)
    if not stop():
        return
    d = executive.in_flight
    w.interrupted = interrupts.signal or "SIGINT"
    record = RunInterrupted(
        time_s=w.clock.now(),
        sender=EXECUTIVE,
        job=w.job.name,
        signal=w.interrupted,
        subtask_id=d.subtask_id if d is not None else 0,
    )
    if write is not None:
        write(record)
    if d is not None:
        interrupt_subtask(w, d, f"interrupted by {w.interrupted}")
        w.bus.run_until_idle()


def interrupt_subtask(w: Wiring, d: Dispatch, reason: str) -> None:
    """Stop the subtask ``d`` now: through the Monitor, or the executive without one."""
    if w.monitor is not None:
        w.monitor.stop_running(reason)
        return
    w.bus.publish(
        SubtaskInterrupted(
            time_s=w.clock.now(), sender=EXECUTIVE, subtask_id=d.subtask_id,
            resource=d.resource, reason=reason,
        )
    )  # fmt: skip


def summarize(w: Wiring, log: Path | None) -> RunSummary:
    """What the run did, from its modules and its simulated cell: how it ended (one
    ``Outcome``), who did what, and where the world model and the cell disagree."""
    job, monitoring, monitor, sensors = w.job, w.monitoring, w.monitor, w.sensors
    executive, world, recorder, clock = w.executive, w.world, w.recorder, w.clock
    injector, resources, seed, run_id = w.injector, w.resources, w.seed, w.run_id
    end = recorder.end
    goal_reached = (
        satisfy(world.true_state, job.problem.goal, Unifier(job.problem.types), {}) is not None
    )
    outcome, reason = Outcome.ABORTED, end.reason if isinstance(end, JobAborted) else ""
    if isinstance(end, JobCompleted) and goal_reached:
        outcome = Outcome.COMPLETED
    elif isinstance(end, JobCompleted):  # unmonitored: nobody saw the faults
        reason = f"the goal {job.problem.goal} does not hold in the simulated cell (unmonitored)"
    elif w.interrupted:
        outcome, reason = Outcome.INTERRUPTED, f"interrupted by {w.interrupted}"
    elif end is None:
        reason = "the run ended without completing or aborting"  # a bug; the soak reports it
    disagreements: list[str] = []
    unobservable: list[str] = []
    aside = monitor.set_aside if monitor is not None else frozenset()
    if monitoring is not None and sensors is not None:
        # 3.2.3: on every condition the sensors can see, the model says what a perfect
        # reading of the true cell says (they cannot tell which object the gripper holds);
        # what only a sensor set aside as faulty could tell is no longer seen
        readings = sensors.true_readings()
        model = monitoring.model
        for c in sorted(frozenset(executive.world) | frozenset(world.true_state), key=str):
            if not model.monitorable(c):
                continue
            seen = model.judge(c, readings, aside)
            if seen is None:
                unobservable.append(str(c))
            elif (c in executive.world) != seen:
                disagreements.append(str(c))
    bars = tuple(recorder.bars)
    handovers = sum(1 for a, b in zip(bars, bars[1:], strict=False) if a.resource != b.resource)
    return RunSummary(
        job=job.name,
        outcome=outcome,
        reason=reason,
        makespan_s=end.makespan_s if isinstance(end, JobCompleted) else clock.now(),
        expected_makespan_s=recorder.expected_makespan_s,
        bars=bars,
        handovers=handovers,
        resources=resources.names,
        seed=seed,
        messages=recorder.count,
        log=log,
        world_model=frozenset(str(c) for c in executive.world),
        true_world=world.conditions(),
        incidents=tuple(monitor.incidents) if monitor else (),
        faults=tuple(injector.events) if injector else tuple(w.faults_seen),
        faults_not_happened=tuple(injector.not_happened()) if injector else (),
        disagreements=tuple(disagreements),
        unobservable=tuple(unobservable),
        set_aside=tuple(sorted(aside)),
        goal_reached=goal_reached,
        labels=tuple(sorted(recorder.labels.items())),
        monitored=w.watching,
        timeline=w.timeline.timeline(resources.names),
        run_id=run_id,
        task_tree=recorder.tree,
        learning=recorder.learning or (),
        interrupted=w.interrupted,
    )


def replay_world(events: Iterable[Message]) -> frozenset[str]:
    """The world model a log's WorldModelUpdated messages build, from nothing."""
    world = WorldModel()
    for m in events:
        if isinstance(m, WorldModelUpdated):
            apply_lists(
                patterns_from(m.deleted, "WorldModelUpdated.deleted"),
                conditions_from(m.added, "WorldModelUpdated.added"),
                world,
            )
    return frozenset(str(c) for c in world)
