"""``symbiont resume RUNLOG`` and ``symbiont runs [DIR]``: a run survives a crash.

    symbiont resume RUNLOG [--force] [--sync POLICY]
    symbiont runs [DIR]

``resume`` reads the journal (a torn last line is left out with a warning at its place;
anything else unreadable is refused at its place, exit 2), rebuilds the run from its header
-- the job files by their absolute paths, refused if their SHA-256 changed unless
``--force``, the flags, the seed, the observations learned before it began -- and
continues it (``symbiont.execution.resume``), appending to the same journal; then prints,
saves and writes what ``run`` would. A completed run says so and exits 0; an aborted one
says so and exits 1. ``runs`` lists a folder's journals with their state.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar

if TYPE_CHECKING:
    from symbiont.bus.log import JournalContents
    from symbiont.bus.messages import Message, RunResumed, RunStarted

Parser = TypeVar("Parser", bound=argparse.ArgumentParser)


def add_resume_command(
    subparsers: argparse._SubParsersAction[Parser], arguments: bool = True
) -> None:
    p = subparsers.add_parser(
        "resume", help="continue a run from its event log after a crash, a kill or Ctrl-C"
    )
    if not arguments:
        return
    p.add_argument("log", type=Path, metavar="RUNLOG", help="the run's event log (runs/*.jsonl)")
    p.add_argument(
        "--force", action="store_true", help="resume even though the job's files have changed"
    )
    p.add_argument(
        "--sync",
        metavar="dispatch|every|batch:MS|none",
        help="when the event log is made durable from here on (default: as the run did)",
    )


def add_runs_command(
    subparsers: argparse._SubParsersAction[Parser], arguments: bool = True
) -> None:
    r = subparsers.add_parser("runs", help="list the runs in a folder and their state")
    if arguments:
        r.add_argument(
            "folder", nargs="?", type=Path, default=Path("runs"), metavar="DIR",
            help="the folder of event logs (default runs)",
        )  # fmt: skip


def run_resume(args: argparse.Namespace) -> int:
    from rich.console import Console

    from symbiont.bus.errors import EventLogError, JournalWriteError
    from symbiont.bus.log import SyncPolicy, read_journal
    from symbiont.execution.resume import journal_state
    from symbiont.exitcodes import ExitCode
    from symbiont.interface.interrupts import journal_failed, shown

    journal = read_journal(args.log)
    if journal.torn:
        print(journal.torn, file=sys.stderr)
    header = _header(journal)
    console = Console(highlight=False, soft_wrap=not sys.stdout.isatty())  # as run's
    state = journal_state(journal)
    if state == "completed":
        console.print(f"{header.job}: completed already ({shown(journal.path)}); nothing to resume")
        return ExitCode.OK
    if state == "aborted":
        console.print(f"{header.job}: aborted ({_reason(journal)}); nothing to resume")
        return ExitCode.ABORTED
    changed = _changed(header)
    if changed and not args.force:
        raise EventLogError(
            str(args.log),
            1,
            1,
            f"the job's files changed since the run began ({', '.join(changed)}): resume"
            " with --force to go on with them",
        )
    run_args = run_arguments(header)
    run_args.force = run_args.force or args.force
    if run_args.human == "web":
        raise EventLogError(
            str(args.log), 1, 1, "a run whose human was the person at the web page"
            " (--human web) cannot be resumed here: run it again",
        )  # fmt: skip
    if run_args.web:  # the terminal stands in for the page from here on
        run_args.web = False
        run_args.decide = None if run_args.decide == "web" else run_args.decide
    if args.sync:
        try:
            run_args.sync = SyncPolicy.parse(args.sync)
        except ValueError as e:
            raise EventLogError("--sync", 1, 1, str(e)) from None
    try:
        return _resume(journal, header, run_args, console, bool(changed))
    except JournalWriteError as e:
        return journal_failed(e)


def _header(journal: JournalContents) -> RunStarted:
    from symbiont.bus.errors import EventLogError
    from symbiont.bus.messages import RunStarted

    if not journal.events or not isinstance(journal.events[0], RunStarted):
        found = type(journal.events[0]).__name__ if journal.events else "an empty file"
        raise EventLogError(
            str(journal.path),
            1,
            1,
            f"expected a run's journal, beginning with RunStarted, found {found}",
        )
    return journal.events[0]


def _reason(journal: JournalContents) -> str:
    from symbiont.bus.messages import JobAborted

    return next((m.reason for m in journal.events if isinstance(m, JobAborted)), "")


def _changed(header: RunStarted) -> list[str]:
    """The job's files whose content is not what the run began with (``role path``)."""
    from symbiont.execution.header import sha256_of

    return [
        f"{f.role} {f.path}"
        for f in header.files
        if f.role != "learned" and sha256_of(Path(f.path)) != f.sha256  # a log that grows
    ]


def run_arguments(header: RunStarted) -> argparse.Namespace:
    """The ``symbiont run`` flags of the header, typed again as ``run`` parses them."""
    from symbiont.interface.run_command import add_run_command

    parser = argparse.ArgumentParser()
    add_run_command(parser.add_subparsers(), arguments=True)
    (run,) = (
        a.choices["run"] for a in parser._actions if isinstance(a, argparse._SubParsersAction)
    )
    given = {o.name: o.value for o in header.options}
    args = argparse.Namespace(command="run")
    for action in run._actions:
        if action.dest == "help":
            continue
        if action.dest not in given:
            setattr(args, action.dest, action.default)
        elif isinstance(action, argparse._StoreTrueAction):
            setattr(args, action.dest, given[action.dest] == "true")
        elif isinstance(action, argparse._AppendAction):  # written as a Python list
            import ast

            setattr(args, action.dest, list(ast.literal_eval(given[action.dest] or "[]")))
        elif given[action.dest] == "":
            setattr(args, action.dest, None)
        else:
            convert: Any = action.type or str
            setattr(args, action.dest, convert(given[action.dest]))
    return args


def _resume(
    journal: JournalContents,
    header: RunStarted,
    args: argparse.Namespace,
    console: Any,
    forced: bool,
) -> int:
    from symbiont.allocation.resources import read_resources
    from symbiont.bus.messages import RunResumed
    from symbiont.errors import JobFileError
    from symbiont.execution.modules import approve_all
    from symbiont.execution.resume import ResumeSetup, resume_job
    from symbiont.execution.run import Interrupts
    from symbiont.interface.capabilities_command import open_learned
    from symbiont.interface.interrupts import signals_to
    from symbiont.interface.job_args import job_from_args
    from symbiont.interface.run_command import _decider, _monitoring, scripted_overrides
    from symbiont.interface.run_outputs import finish_run, save_learning
    from symbiont.interface.terminal import Progress, terminal_approver

    job = job_from_args(args)
    path = args.resources or job.inputs.resources
    if path is None:
        raise JobFileError(str(journal.path), 1, 1, "the run's header names no resources file")
    resources = read_resources(path)
    truth = read_resources(args.truth) if args.truth else None
    monitoring = _monitoring(args, job)
    state = open_learned(args, job, resources, Path(path), write=True)
    learner, observed = _learner(state, resources, header) if state is not None else (None, ())
    explorer = None
    if learner is not None and args.explore is not None:
        import random

        from symbiont.allocation.exploration import Explorer

        explorer = Explorer(learner, args.explore, random.Random(f"explore:{args.seed}"))
    progress = Progress(console, bool(args.realtime))
    if args.override:
        approver: Any = scripted_overrides(tuple(args.override))
    elif args.approve:
        approver = approve_all
    else:
        approver = progress.paused(terminal_approver(console))
    setup = ResumeSetup(
        job, resources, args.policy, args.planner, args.seed, monitoring, approver,
        _decider(args, monitoring, console, progress, None), args.realtime, forced=forced,
        learner=learner, explorer=explorer, truth=truth, observed=observed,
    )  # fmt: skip
    interrupts = Interrupts()
    crossings: list[RunResumed] = []

    def watch(m: Message) -> None:
        progress.watch(m)
        if isinstance(m, RunResumed) and m.lines == len(journal.events):
            crossings.append(m)

    with signals_to(interrupts):  # to the end: a late Ctrl-C does not cut the saves
        try:
            with progress:
                summary = resume_job(
                    journal,
                    setup,
                    sync=args.sync,
                    interrupts=interrupts,
                    watch=watch,
                    warn=_warn,
                )
        finally:
            state = save_learning(state, resources)
        if summary.checkpoint:
            console.print(
                f"replayed the last {summary.replayed} of {len(journal.events)} lines, from"
                f" checkpoint {summary.checkpoint}", soft_wrap=True,
            )  # fmt: skip
        for m in crossings:
            console.print(_crossing_line(m, journal), soft_wrap=True)
        return finish_run(args, console, summary, learner, state, explorer, truth)


def _warn(line: str) -> None:
    print(line, file=sys.stderr)


def _crossing_line(m: RunResumed, journal: JournalContents) -> str:
    """What the resume found where the run had stopped."""
    from symbiont.bus.messages import Dispatch

    where = f"resumed after line {m.lines} at {m.time_s:.1f} s"
    if not m.subtask_id:
        return f"{where}: no subtask was in flight"
    d = next(
        (
            e
            for e in reversed(journal.events)
            if isinstance(e, Dispatch) and e.subtask_id == m.subtask_id
        ),
        None,
    )
    what = f"subtask {m.subtask_id}" + (f" {' + '.join(d.elements)} ({d.resource})" if d else "")
    said = {
        "done": "the Monitor saw it done: recorded completed",
        "not done": "the Monitor saw it not done: dispatched again",
        "cannot tell": "the sensors could not tell: the human was asked",
    }
    return f"{where}: {what} was in flight; {said.get(m.finding, m.finding)}"


def _learner(state: Any, resources: Any, header: RunStarted) -> tuple[Any, tuple[Any, ...]]:
    """The learner the run started with: the observations of other runs logged before it
    began (3.1); and this run's own that the log holds, in the order taken. The replay (or
    the resume from a checkpoint) takes this run's own again, in order; those already in the
    log are not appended twice."""
    from symbiont.allocation.learning import Learner
    from symbiont.allocation.learning_store import append_observation, read_log

    started = header.started_utc[:19]
    names = set(resources.names)
    before: list[Any] = []
    mine: dict[Any, None] = {}
    for o, t in read_log(state.log).observations:
        if o.run == header.run_id:
            mine[o] = None
        elif o.resource in names and (not t or t[:19] <= started):
            before.append(o)
    before.sort(key=lambda o: (o.run, o.message))

    def record(o: Any) -> None:
        if o not in mine:
            append_observation(state.log, o)

    return Learner(resources, state.prior_strength, before, record), tuple(mine)


def run_runs(args: argparse.Namespace) -> int:
    """``symbiont runs [DIR]``: every journal in the folder, its job and its state."""
    from rich.console import Console
    from rich.table import Table

    from symbiont.bus.errors import EventLogError
    from symbiont.bus.log import read_journal
    from symbiont.bus.messages import Checkpoint
    from symbiont.execution.resume import journal_state
    from symbiont.exitcodes import ExitCode

    folder: Path = args.folder
    if not folder.is_dir():
        print(f"{folder}:1:1: expected a folder of runs, found none", file=sys.stderr)
        return ExitCode.BAD_INPUT
    table = Table(show_header=True, title_justify="left", box=None)
    for col in ("run", "job", "state", "messages", "time s"):
        table.add_column(col, justify="right" if col in ("messages", "time s") else "left")
    logs = sorted(p for p in folder.glob("*.jsonl") if not p.name.endswith(".observations.jsonl"))
    for log in logs:
        try:
            journal = read_journal(log)
        except EventLogError as e:
            table.add_row(log.stem, "", f"unreadable: {e}", "", "")
            continue
        events = journal.events
        job = getattr(events[0], "job", "") if events else ""
        state = journal_state(journal)
        if state in ("interrupted", "stopped"):
            state += ", resumable"
        if journal.torn:
            state += " (torn last line)"
        end = f"{events[-1].time_s:.1f}" if events else ""
        messages = sum(not isinstance(m, Checkpoint) for m in events)  # a line of its own
        table.add_row(log.stem, job, state, str(messages), end)
    console = Console(highlight=False, width=200)
    if not logs:
        console.print(f"no runs in {folder}")
        return ExitCode.OK
    console.print(table)
    return ExitCode.OK
