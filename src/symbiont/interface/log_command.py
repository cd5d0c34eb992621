"""``symbiont log RUNLOG``: a run's timeline from its event log, while it runs or after.

    symbiont log RUNLOG [--format text|json] [--follow]

Prints the run's header (``RunStarted``: version, seed, planner, policy, files), then every
incident as it happened -- each fault, detection, decision and recovery, from the run's
``Timeline`` -- and how the run ended. ``--follow`` keeps reading as the run appends to the
log (a run in another terminal), until the run ends; ``-`` reads the log from standard
input. ``--format json`` prints one object: ``header``, ``events`` (``time_s``, ``kind``,
``subtask``, ``label``, ``text``), ``attempts``, ``outcome``, ``reason``, ``end_s``.
Exit status: 0 when the run completed, 1 when it was aborted or has not ended, 2 for a log
that is not one (``RUNLOG:LINE:COL: ...``).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import IO, Any, TypeVar

Parser = TypeVar("Parser", bound=argparse.ArgumentParser)


def add_log_command(subparsers: argparse._SubParsersAction[Parser], arguments: bool = True) -> None:
    p = subparsers.add_parser(
        "log", help="print a run's timeline from its event log (incidents, decisions, recoveries)"
    )
    if not arguments:
        return
    p.add_argument("runlog", metavar="RUNLOG", help="the run's event log (runs/*.jsonl), or -")
    p.add_argument(
        "--format", choices=("text", "json"), default="text", help="text lines, or one JSON object"
    )
    p.add_argument(
        "--follow", action="store_true", help="keep reading as the run writes, until it ends"
    )


def _lines(stream: IO[str], follow: bool, poll_s: float = 0.2) -> Iterator[str]:
    """Complete lines; following, waits for more until the caller stops."""
    partial = ""
    while True:
        chunk = stream.readline()
        if chunk:
            partial += chunk
            if partial.endswith("\n"):
                yield partial[:-1]
                partial = ""
            continue
        if not follow:
            if partial:
                yield partial
            return
        time.sleep(poll_s)


def run_log(args: argparse.Namespace) -> int:
    from symbiont.bus.errors import EventLogError, MessageDecodeError
    from symbiont.bus.log import decode_line
    from symbiont.bus.messages import JobAborted, JobCompleted, RunStarted
    from symbiont.execution.timeline import TimelineBuilder
    from symbiont.exitcodes import ExitCode

    name = "<stdin>" if args.runlog == "-" else args.runlog
    if args.runlog == "-":
        stream: IO[str] = sys.stdin
    else:
        try:
            stream = Path(args.runlog).open(encoding="utf-8")
        except OSError as e:
            raise EventLogError(name, 1, 1, f"cannot read the log: {e.strerror}") from None
    builder = TimelineBuilder()
    header: RunStarted | None = None
    shown = 0
    text = args.format == "text"
    with stream:
        for number, line in enumerate(_lines(stream, args.follow), start=1):
            if not line.strip():
                raise EventLogError(name, number, 1, "expected a message, found an empty line")
            try:
                messages = decode_line(line)  # a batch of readings: each one
            except MessageDecodeError as e:
                col = 1 if e.pos is None else e.pos + 1
                raise EventLogError(name, number, col, str(e)) from None
            for m in messages:
                builder(m)
                if isinstance(m, RunStarted):
                    header = m
                    if text:
                        _print_header(m)
            if text:
                for mark in builder.marks[shown:]:
                    print(f"{mark.time_s:8.1f} s  {mark.kind:<9}  {mark.label:>5}  {mark.text}")
                sys.stdout.flush()
            shown = len(builder.marks)
            if isinstance(messages[-1], JobCompleted | JobAborted):
                break
    t = builder.timeline(())
    if text:
        ended = {"completed": "completed", "aborted": f"aborted: {t.reason}"}
        print(f"{t.end_s:8.1f} s  {ended.get(t.outcome, 'not ended (the log stops here)')}")
    else:
        print(json.dumps(_json(header, t), indent=1))
    return ExitCode.OK if t.outcome == "completed" else ExitCode.ABORTED


def _print_header(m: Any) -> None:
    print(
        f"{m.job}: symbiont {m.version}, started {m.started_utc}, seed {m.seed},"
        f" planner {m.planner}, policy {m.policy or 'default'}"
        + ("" if m.monitored else ", unmonitored")
    )
    for f in m.files:
        print(f"  {f.role}: {f.path} (sha256 {f.sha256[:12]})")


def _json(header: Any, t: Any) -> dict[str, Any]:
    from symbiont.bus.messages import to_json

    return {
        "header": json.loads(to_json(header)) if header is not None else None,
        "events": [
            {
                "time_s": m.time_s,
                "kind": m.kind,
                "subtask": m.subtask_id,
                "label": m.label,
                "text": m.text,
            }
            for m in t.marks
        ],  # fmt: skip
        "attempts": [
            {
                "id": a.subtask_id,
                "label": a.label,
                "resource": a.resource,
                "attempt": a.attempt,
                "start_s": a.start_s,
                "end_s": a.end_s,
                "outcome": a.outcome,
            }
            for a in t.attempts
        ],  # fmt: skip
        "outcome": t.outcome,
        "reason": t.reason,
        "end_s": t.end_s,
    }
