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
