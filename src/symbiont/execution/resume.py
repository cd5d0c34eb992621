"""Resuming a run from its journal (``symbiont resume``): replay, check, go on.

The journal (``symbiont.bus.log``) holds every message the run sent, in order, each
``Dispatch`` durable before its subtask reached the cell. A run is deterministic given its
header (job files, options, seed) and the human's answers, which the journal holds too, so
``resume_job`` rebuilds the run by running it again from the start against the journal:

* every message the modules send is compared with the journal's next line (type and
  content; times too, unless the run kept real time) and not written again; a difference
  is refused at the journal line (``FILE:LINE:1: the run does not replay: ...``);
* the human is not asked again what the journal already holds the answer to (approval,
  decisions: the replies by correlation id);
* so the plan and its revisions, the allocation and the overrides, the world model, the
  capability parameters learned, the incidents and decisions, the clock, and the
  simulated cell -- its true world and the state of every random draw -- are what they were
  when the run stopped.

It replays one delivery or timed event at a time and stops at the first boundary: the end
of the journal, or a ``RunInterrupted`` / ``RunResumed`` record of an earlier stop. There
the run crosses the stop (``_cross``): the process that ran the modules is gone, the cell
is not. A subtask the resource was doing is finished by it (its effects happen in the cell
at its drawn end; the report is lost); then the Automated Monitor judges the subtask that
was dispatched and not reported done from fresh readings (3.2.3): ``done`` -- it is
recorded completed (the resource's report taken); ``not done`` -- it is dispatched again;
``cannot tell`` -- the human is asked (``done`` or ``redo``). A subtask interrupted by a
second Ctrl-C was stopped, not finished. The journal gets a ``RunResumed`` record and the
run goes on, appending to the same journal. A later resume replays an earlier crossing
the same way, so a run can stop and resume any number of times.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

from symbiont.allocation.exploration import Explorer
from symbiont.allocation.learning import Learner, Observation
from symbiont.allocation.resources import Resources
from symbiont.bus.bus import InProcessBus
from symbiont.bus.clock import ReplayClock
from symbiont.bus.errors import EventLogError
from symbiont.bus.log import DEFAULT_SYNC, EventLog, JournalContents, SyncPolicy
from symbiont.bus.messages import (
    AUTOMATED_MONITOR,
    EXECUTIVE,
    RESUME_DECISIONS,
    AllocationApproved,
    ApprovalRequested,
    Checkpoint,
    Dispatch,
    HumanDecision,
    HumanDecisionRequested,
    Message,
    Override,
    Reply,
    RunInterrupted,
    RunResumed,
    RunStarted,
    SubtaskCompleted,
    WorldModelUpdated,
)
from symbiont.execution.checkpoint import (
    Checkpointer,
    Loaded,
    checkpointable,
    latest,
    learned_by,
    load,
    outside,
    outside_of,
)
from symbiont.execution.modules import Approver, Decider, replan
from symbiont.execution.run import (
    Interrupts,
    Monitoring,
    RunSummary,
    Wiring,
    drive,
    interrupt_subtask,
    summarize,
    wire,
)
from symbiont.job import Job
from symbiont.planning.problem import Limits

_MARKERS = (RunInterrupted, RunResumed)
_VOLATILE = frozenset({"latency_s", "started_utc"})
"""Fields that differ from run to run of the same thing: wall time spent, wall-clock start."""


@dataclass(frozen=True, slots=True)
class ResumeSetup:
    """How the run was started (from its header), to wire it again."""

    job: Job
    resources: Resources
    policy: str
    planner: str
    seed: int
    monitoring: Monitoring | None
    approver: Approver
    decider: Decider | None
    """The live human for the Monitor's questions; ``None``: the scenario's answers."""
    realtime: float | None = None
    limits: Limits | None = None
    forced: bool = False
    """The job files changed since the run began, and ``--force`` accepts that."""
    learner: Learner | None = None
    """What was learned before the run began (3.1); the replay learns the run's part again."""
    explorer: Explorer | None = None
    truth: Resources | None = None
    observed: tuple[Observation, ...] = ()
    """This run's own observations that its observation log holds, in the order taken: a
    resume from a checkpoint gives the learner those taken before it."""


class _Replayer:
    """The journal's sink while it is replayed: compares, then appends what is new."""

    def __init__(self, journal: JournalContents, live: EventLog, exact_time: bool) -> None:
        self.name = str(journal.path)
        self.expected = journal.events
        self.live = live
        self.exact_time = exact_time
        self.i = 0
        self.replies = {
            m.correlation_id: m for m in journal.events if isinstance(m, Reply) and m.correlation_id
        }

    @property
    def replaying(self) -> bool:
        self._skip()
        return self.i < len(self.expected)

    def _skip(self) -> None:
        """Past the checkpoint records: written beside the bus, not sent on it."""
        while self.i < len(self.expected) and isinstance(self.expected[self.i], Checkpoint):
            self.i += 1

    def boundary(self) -> Message | None:
        """The marker the replay has reached, or ``None``; ``self.expected`` ends: END."""
        self._skip()
        if self.i < len(self.expected) and isinstance(self.expected[self.i], _MARKERS):
            return self.expected[self.i]
        return None

    def __call__(self, m: Message) -> None:
        self._skip()
        if self.i >= len(self.expected):
            self.live.write(m)
            return
        e = self.expected[self.i]
        if not _same(m, e, self.exact_time):
            raise EventLogError(
                self.name,
                self.i + 1,
                1,
                f"the run does not replay: the journal has {_brief(e)}, the run now sends"
                f" {_brief(m)} (changed job files or another Symbiont version)",
            )
        self.i += 1

    write = __call__
    """What a checkpoint of the run (not resumed) names its journal's writer by."""

    def diverged(self, why: str) -> EventLogError:
        e = self.expected[self.i]
        return EventLogError(
            self.name, self.i + 1, 1, f"the run does not replay: the journal has {_brief(e)}, {why}"
        )


def _same(m: Message, e: Message, exact_time: bool) -> bool:
    if type(m) is not type(e):
        return False
    for name in m.__struct_fields__:
        if name in _VOLATILE or (name == "time_s" and not exact_time):
            continue
        if not exact_time and isinstance(getattr(m, name), float):
            continue  # in real time, every duration measured differs a little
        if getattr(m, name) != getattr(e, name):
            return False
    return True


def _brief(m: Message) -> str:
    what = type(m).__name__
    sid = getattr(m, "subtask_id", None)
    return f"{what} (subtask {sid}) at {m.time_s:.1f} s" if sid else f"{what} at {m.time_s:.1f} s"


def resume_job(
    journal: JournalContents,
    setup: ResumeSetup,
    *,
    sync: SyncPolicy = DEFAULT_SYNC,
    interrupts: Interrupts | None = None,
    watch: Callable[[Message], None] | None = None,
    crash_after: int | None = None,
    warn: Callable[[str], None] | None = None,
) -> RunSummary:
    """Rebuild the run of ``journal`` and go on with it to its end (see the docstring):
    from its latest checkpoint if it has one that loads (``symbiont.execution.checkpoint``;
    else ``warn`` is told why, in a line), replaying only the journal after it.

    ``journal`` must begin with its ``RunStarted`` and must not end the job already."""
    header = journal.events[0]
    assert isinstance(header, RunStarted)
    live = EventLog.append_to(
        journal.path, len(journal.events), journal.size, sync, crash_after=crash_after
    )
    replayer = _Replayer(journal, live, exact_time=not _realtime_run(header))
    tell = warn or _untold
    try:
        w, clock, approver, loaded = _rebuild(journal, setup, replayer, watch, tell)
        start = replayer.i
        try:
            _replay_journal(w, replayer)
        except EventLogError as e:
            if loaded is None:
                raise
            tell(f"{journal.path.parent / loaded.record.file}: warning: the run from it does"
                 f" not replay ({e.message}); replaying the whole journal")  # fmt: skip
            replayer.i = 0
            w, clock, approver, loaded = _rebuild(journal, setup, replayer, watch, tell, False)
            start = 0
            _replay_journal(w, replayer)
        if not replayer.exact_time:  # a real-time run: its clock had gone on as the wall's
            clock.advance_to(max(clock.now(), journal.events[-1].time_s))
        clock.go_live(setup.realtime)
        _cross(w, len(journal.events), setup.forced, _interrupted_before(replayer))
        checkpoints = None
        if _may_checkpoint(setup, header) and checkpointable(w):
            names = outside_of(w, replayer, watch, setup.decider, setup.learner)
            checkpoints = Checkpointer(
                w, live, lambda: names, lambda: learned_by(setup.learner, header.run_id)
            )
        drive(w, interrupts or Interrupts(), live.write, checkpoints)
        if checkpoints is not None:
            checkpoints.ended()
    finally:
        live.close()
    summary = summarize(w, journal.path)
    return replace(
        summary,
        replayed=len(journal.events) - start,
        checkpoint=loaded.record.file if loaded is not None else "",
    )


def _rebuild(
    journal: JournalContents,
    setup: ResumeSetup,
    replayer: _Replayer,
    watch: Callable[[Message], None] | None,
    warn: Callable[[str], None],
    checkpoint: bool = True,
) -> tuple[Wiring, ReplayClock, Approver, Loaded | None]:
    """The run at its latest checkpoint that loads (the replayer moved past its record), or
    wired afresh to replay from the start."""
    header = journal.events[0]
    assert isinstance(header, RunStarted)
    clock = ReplayClock()
    approver = _approver(replayer, setup.approver)
    loaded = None
    if checkpoint and _may_checkpoint(setup, header):
        loaded, why = load(journal, _objects(setup, replayer, clock, approver, watch))
        if loaded is not None and (gap := _relearn(loaded, setup)):
            why = f"{journal.path.parent / loaded.record.file}: warning: {gap}; replaying"
            why += " the whole journal"
            loaded, clock = None, ReplayClock()
            approver = _approver(replayer, setup.approver)
        if why:
            warn(why)
    elif checkpoint and latest(journal.events) is not None:
        warn(f"{journal.path}: warning: the job files changed (--force): its checkpoints"
             " are not used; replaying the whole journal")  # fmt: skip
    if loaded is not None:
        w = loaded.wiring
        replayer.i = loaded.index + 1
        _rejoin(w, replayer, setup, watch)
        return w, clock, approver, loaded
    sinks = [s for s in (replayer, watch) if s is not None]
    human = JournalDecider(replayer, _live_decider(setup), setup.decider is not None)
    w = wire(
        setup.job, setup.resources, policy=setup.policy, planner=setup.planner,
        seed=setup.seed, clock=clock, approver=approver, sinks=sinks,
        limits=setup.limits, monitoring=setup.monitoring, decider=human,
        learner=setup.learner, explorer=setup.explorer, truth=setup.truth,
        run_id=header.run_id, header=header,
        decided_by="human" if setup.decider is not None else "script",
    )  # fmt: skip
    human.wiring = w
    w.scheduler.after(0.0, w.executive.start)
    return w, clock, approver, None


def _replay_journal(w: Wiring, replayer: _Replayer) -> None:
    """Replay to the journal's end, crossing the earlier stops it records."""
    while True:
        marker = _replay(w, replayer)
        if marker is None:
            return
        if isinstance(marker, RunInterrupted):
            replayer.i += 1  # written beside the bus, not sent on it
            if marker.subtask_id and w.executive.in_flight is not None:
                interrupt_subtask(w, w.executive.in_flight, f"interrupted by {marker.signal}")
                w.bus.run_until_idle()  # as drive did: the resource has stopped
        elif isinstance(marker, RunResumed):
            _cross(w, marker.lines, marker.forced, interrupted=_interrupted_before(replayer))


def _may_checkpoint(setup: ResumeSetup, header: RunStarted) -> bool:
    """Checkpoints are used, and taken, unless the job files changed (``--force``: the
    state saved is of the old files), the run explores (the explorer belongs to the
    command, which reports it), or it keeps real time."""
    return (
        not setup.forced
        and setup.explorer is None
        and not _realtime_run(header)
        and setup.realtime is None
    )


def _objects(
    setup: ResumeSetup,
    replayer: _Replayer,
    clock: ReplayClock,
    approver: Approver,
    watch: Callable[[Message], None] | None,
) -> dict[str, object]:
    """What a checkpoint names and this resume gives: the objects of this process."""
    return outside(
        journal=replayer, clock=clock, job=setup.job, resources=setup.resources,
        monitoring=setup.monitoring, watch=watch if watch is not None else _unwatched,
        approver=approver, decider=setup.decider, learner=setup.learner,
    )  # fmt: skip


def _relearn(loaded: Loaded, setup: ResumeSetup) -> str:
    """Give the command's learner this run's observations the checkpoint's run had taken
    (from the observation log); why not, if the log does not hold them all."""
    learned = int(loaded.extra.get("learned", 0))
    if setup.learner is None:
        return "" if not learned else "it learned, this resume does not"
    if len(setup.observed) < learned:
        return f"the observation log holds {len(setup.observed)} of its {learned} observations"
    for o in setup.observed[:learned]:
        setup.learner.observe(o)
    return ""


def _untold(line: str) -> None:
    """Where warnings go when the caller wants none."""


def _unwatched(m: Message) -> None:
    """The place of a run's watcher when the resume has none."""


def _rejoin(
    w: Wiring, replayer: _Replayer, setup: ResumeSetup, watch: Callable[[Message], None] | None
) -> None:
    """A run loaded from a checkpoint: its human answers from the journal, then live."""
    assert w.human is not None
    decider = w.human.decider
    live = decider.live if isinstance(decider, JournalDecider) else decider
    human = JournalDecider(replayer, live, setup.decider is not None)
    human.wiring = w
    w.human.decider = human
    bus = _in_process(w)
    if watch is None:
        bus._sinks = [s for s in bus._sinks if s is not _unwatched]
    elif watch not in bus._sinks:
        bus._sinks.append(watch)


def _realtime_run(header: RunStarted) -> bool:
    return any(o.name == "realtime" and o.value not in ("", "0") for o in header.options)


def _interrupted_before(replayer: _Replayer) -> bool:
    """Whether the last stop before this point was a second Ctrl-C that interrupted the
    subtask (so it was stopped, not finished by its resource)."""
    for m in reversed(replayer.expected[: replayer.i]):
        if isinstance(m, RunInterrupted):
            return bool(m.subtask_id)
        if isinstance(m, RunResumed | Dispatch):
            return False
    return False


def _replay(w: Wiring, replayer: _Replayer) -> Message | None:
    """Run one delivery or timed event at a time until the journal's next line is a marker
    (returned) or the journal is used up (``None``)."""
    bus = _in_process(w)
    while replayer.replaying:
        marker = replayer.boundary()
        if marker is not None:
            return marker
        if bus.pending:
            bus.step()
        elif not w.scheduler.step():
            raise replayer.diverged("and the run has nothing more to do")
    return None


def _in_process(w: Wiring) -> InProcessBus:
    """A resume replays on the in-process bus, one delivery at a time."""
    assert isinstance(w.bus, InProcessBus)
    return w.bus


def _cross(w: Wiring, lines: int, forced: bool, interrupted: bool) -> None:
    """Go on after a stop: finish, judge and settle the subtask that was in flight."""
    executive, monitor = w.executive, w.monitor
    d = executive.in_flight
    settled = {
        (type(m), getattr(m, "subtask_id", None))
        for m in _in_process(w).queued()
        if isinstance(m, Dispatch | SubtaskCompleted | WorldModelUpdated)
    }
    drawn = None
    unfinished = False
    if d is not None and not executive.finished:
        resource = w.simulated.get(d.resource)
        queued = {(Dispatch, d.subtask_id), (SubtaskCompleted, d.subtask_id)} & settled
        if resource is not None and resource.current is d:
            drawn = resource.finish_unreported()
            unfinished = True
        elif interrupted and not queued:
            unfinished = True
    finding = ""
    if d is not None and unfinished:
        finding = monitor.judge_unfinished(d) if monitor is not None else "cannot tell"
    sender = AUTOMATED_MONITOR if monitor is not None else EXECUTIVE
    w.bus.publish(
        RunResumed(
            time_s=w.clock.now(),
            sender=sender,
            job=w.job.name,
            lines=lines,
            subtask_id=d.subtask_id if d is not None and unfinished else 0,
            finding=finding,
            forced=forced,
        )
    )
    w.bus.run_until_idle()
    if d is None or not unfinished:
        return
    answer = finding
    if finding == "cannot tell":
        reply = w.bus.request(
            HumanDecisionRequested(
                time_s=w.clock.now(),
                sender=sender,
                subtask_id=d.subtask_id,
                resource=d.resource,
                problem=(
                    f"{' + '.join(d.elements)} was dispatched when the run stopped and the"
                    " sensors cannot tell whether it was done"
                ),
                options=RESUME_DECISIONS,
            )
        )
        done = isinstance(reply, HumanDecision) and reply.decision == "done"
        answer = "done" if done else "not done"
    if answer == "done":
        if monitor is not None:
            monitor.carry_on(d)
        w.bus.publish(
            SubtaskCompleted(
                time_s=w.clock.now(),
                sender=d.resource,
                subtask_id=d.subtask_id,
                resource=d.resource,
                actual_s=drawn.seconds if drawn else max(0.0, w.clock.now() - d.time_s),
                outcome=drawn.outcome if drawn and drawn.success else "success",
            )
        )
        return
    if not interrupted:
        interrupt_subtask(w, d, "not done when the run stopped: dispatched again")
    w.bus.run_until_idle()
    executive.redispatch()


def _approver(replayer: _Replayer, live: Approver) -> Approver:
    """The human's approvals: the journal's while it lasts, then the live human's."""

    def approve(request: ApprovalRequested) -> tuple[bool, tuple[Override, ...]]:
        reply = replayer.replies.get(request.correlation_id) if replayer.replaying else None
        if reply is None:
            return live(request)
        if isinstance(reply, AllocationApproved):
            return True, reply.overrides
        return False, ()

    return approve


def _live_decider(setup: ResumeSetup) -> Decider:
    from symbiont.execution.scenario import ScriptedHuman

    if setup.decider is not None:
        return setup.decider
    return ScriptedHuman(setup.monitoring.scenario) if setup.monitoring else replan


class JournalDecider:
    """The human's decisions: the journal's while it lasts; then the live human's, and for
    the question of a resume with no human at the terminal, the simulated human's, who
    looks at the cell: done if every ADD list of the subtask holds in it.

    ``live`` is the human's (``asks``: a person, at the terminal) or the scenario's script,
    whose answers are run state: a checkpoint keeps them."""

    def __init__(self, replayer: _Replayer, live: Decider, asks: bool) -> None:
        self.replayer, self.live, self.asks = replayer, live, asks
        self.wiring: Wiring | None = None

    def __call__(self, request: HumanDecisionRequested) -> str:
        replayer, live = self.replayer, self.live
        reply = replayer.replies.get(request.correlation_id) if replayer.replaying else None
        if isinstance(reply, HumanDecision):
            if not self.asks and request.options != RESUME_DECISIONS:
                live(request)  # the script's answers go on from where the run was
            return reply.decision
        if request.options != RESUME_DECISIONS:
            return live(request)
        if self.asks:
            answer = live(request)
            return answer if answer in RESUME_DECISIONS else "redo"
        assert self.wiring is not None
        return "done" if _done_in_cell(self.wiring, request.subtask_id) else "redo"


def _done_in_cell(w: Wiring, subtask_id: int) -> bool:
    from symbiont.execution.wiring import holds_true, rows_of

    rows = list(rows_of(w.executive, subtask_id))
    return bool(rows) and all(holds_true(a, w.world) for _, add, _ in rows for a in add)


def journal_state(journal: JournalContents) -> str:
    """``completed``, ``aborted``, ``interrupted`` (a signal stopped it) or ``stopped`` (it
    ended with no closing record: a crash, a kill); the last two resume."""
    from symbiont.bus.messages import JobAborted, JobCompleted

    if any(isinstance(m, JobCompleted) for m in journal.events):
        return "completed"
    if any(isinstance(m, JobAborted) for m in journal.events):
        return "aborted"
    if journal.events and isinstance(journal.events[-1], RunInterrupted):
        return "interrupted"
    return "stopped"
