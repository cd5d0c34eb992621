"""The header of a run: what was run, with which options and files (the event log's first line)."""

from __future__ import annotations

from symbiont.bus.messages.base import Message, Record


class JobFileData(Record, frozen=True):
    """One file a run read: its role in the job, its path and the SHA-256 of its content."""

    role: str
    """``job`` (job.toml), ``rules``, ``state``, ``goal_file``, ``types``, ``difficulties``,
    ``resources``, ``sensors``, ``recovery``, ``scenario``, ..."""
    path: str
    sha256: str
    """The hex digest of the bytes read, so a log says which version of the file it ran."""


class OptionData(Record, frozen=True):
    """One option a run was started with, by its flag's name, its value as text."""

    name: str
    value: str


class ProcessData(Record, frozen=True):
    """One process that took part in a run: its ``pid`` (0 if not known here) and modules."""

    pid: int
    modules: tuple[str, ...]
    host: str = ""


class RunStarted(Message, frozen=True, kw_only=True):
    """The run itself -> all: the header of a run, the first line of every event log.

    Says what was run and how, so a log can be understood (and the run repeated) on its
    own: the Symbiont ``version``, the random ``seed``, the ``planner`` and allocation
    ``policy``, the ``options`` given, every file of the job with the SHA-256 of its content,
    and ``started_utc``, the wall-clock start (ISO 8601, UTC; ``time_s`` is the run clock's).
    Later concerns extend this message with fields of their own, each with a default, rather
    than adding headers: a log written before a field existed still reads.
    ``monitored``: whether the Automated Monitor watches the run (a sensor model and no
    ``--no-monitor``). ``run_id``: what the run's capability observations name it by (3.1;
    the event log's name without ``.jsonl``, unless the caller gives one), so that a resumed
    run goes on learning as the same run. ``transport``: ``in-process``, or ``zenoh`` with
    the cell and its endpoints; ``processes``: which process ran which modules (issue 11).
    """

    job: str
    version: str
    seed: int
    planner: str
    policy: str
    started_utc: str
    files: tuple[JobFileData, ...] = ()
    options: tuple[OptionData, ...] = ()
    monitored: bool = False
    run_id: str = ""
    transport: str = "in-process"
    processes: tuple[ProcessData, ...] = ()


# The journal (docs/decisions.md, "The event log as a journal")


class RunInterrupted(Message, frozen=True, kw_only=True):
    """The run -> the journal: stopped by a signal (``SIGINT``, ``SIGTERM``) at a safe point.

    ``subtask_id`` is the subtask the second signal interrupted through the Monitor (0: the
    run stopped between subtasks). ``symbiont resume`` continues the run from here.
    """

    job: str
    signal: str
    subtask_id: int = 0


class RunResumed(Message, frozen=True, kw_only=True):
    """``symbiont resume`` -> all: the run goes on from its journal (``lines`` lines long).

    ``subtask_id`` is the subtask that was dispatched and not done when it stopped (0: none)
    and ``finding`` what the Monitor made of it from fresh readings (3.2.3): ``done``,
    ``not done`` (it is dispatched again) or ``cannot tell`` (the human is asked).
    ``forced``: the job files changed since the run began and ``--force`` accepted them.
    """

    job: str
    lines: int
    subtask_id: int = 0
    finding: str = ""
    forced: bool = False


class Checkpoint(Message, frozen=True, kw_only=True):
    """The run -> the journal: the whole run's state at a safe point, saved beside it.

    Written beside the bus (not sent on it), like ``RunInterrupted``, once the state after
    the journal's first ``lines`` lines is durable in ``file`` (a name in the journal's
    folder) with SHA-256 ``sha256``; ``messages``: the messages the run had sent by then.
    ``symbiont resume`` starts from the latest checkpoint whose file matches and replays only
    the journal after it (``symbiont.execution.checkpoint``); without one, the whole run.
    """

    file: str
    sha256: str
    lines: int
    messages: int
    version: str = ""
