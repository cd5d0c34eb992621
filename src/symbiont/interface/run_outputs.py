"""What a run says and writes at its end (``symbiont run`` and ``symbiont resume``).

The summary on the terminal (the outcome first, then each incident: what happened, when it
was detected, what the human decided and what the recovery did, 3.2.1 and 3.3), what was
learned (3.1), the report JSON (``--report``, ``--format json``) and the Gantt chart
(``--gantt``); an output that cannot be written is named after the outcome was said (exit
3), and ``check_output`` finds it before the run. With ``--web`` the page shows the end.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from rich.console import Console

    from symbiont.execution.run import RunSummary
    from symbiont.interface.web import WebInterface


def save_learning(state: Any, resources: Any) -> Any:
    """What a run learned is in the observation log already; rewrite its summary."""
    if state is None:
        return None
    from symbiont.allocation.learning_store import rewrite_summary
    from symbiont.allocation.learning_summary import format_summary

    return rewrite_summary(state, resources, format_summary)


def finish_run(
    args: argparse.Namespace,
    console: Console,
    summary: RunSummary,
    learner: Any,
    state: Any,
    explorer: Any = None,
    truth: Any = None,
) -> int:
    """Print the summary and what was learned, draw and write what was asked (``run`` and
    ``resume``); the exit status."""
    import json

    from symbiont.exitcodes import ExitCode
    from symbiont.interface.interrupts import interrupted_line

    to_stdout = any(flag != "--gantt -" for flag in on_stdout(args))  # the report there
    print_summary(console, summary)
    if explorer is not None and explorer.last is not None:
        e = explorer.last
        ids = ", ".join(map(str, e.learning)) or "none"
        console.print(
            f"explored: subtasks given to a resource to learn: {ids}; expected cost"
            f" {e.cost_s:.1f} s of a budget of {e.budget_s:.1f} s ({args.explore})"
        )
    if learner is not None and state is not None:
        print_learning(console, learner, state.summary)
    if truth is not None and learner is not None and summary.task_tree is not None:
        from symbiont.allocation.exploration import regret

        r = regret(summary.task_tree, learner.resources(), truth, args.policy)
        console.print(
            f"regret under the truth ({args.truth}): the exploiting allocation's expected"
            f" makespan {r.makespan_s:.1f} s vs {r.best_s:.1f} s best, {r.fraction:.1%}"
        )
    failed = False  # an output that cannot be written is named; the outcome was said first
    if args.gantt:
        from symbiont.interface.gantt import draw_gantt

        if str(args.gantt) == "-":  # the PNG on standard output, everything else on stderr
            draw_gantt(summary, sys.stdout.buffer)
        elif write_output(lambda: draw_gantt(summary, args.gantt), args.gantt, "Gantt chart"):
            console.print(f"Gantt chart: {args.gantt}")
        else:
            failed = True
    asked = args.report is not None or to_stdout  # made only if asked for (0.4 s at N=500)
    report = json.dumps(report_json(summary), indent=1) + "\n" if asked else ""
    if args.report is not None and str(args.report) != "-":
        if write_output(lambda: args.report.write_text(report), args.report, "report"):
            console.print(f"report: {args.report}")
        else:
            failed = True
    if to_stdout:
        sys.stdout.write(report)
    if failed and not summary.interrupted:
        return ExitCode.ENVIRONMENT
    if summary.interrupted:
        import signal

        print(interrupted_line(summary.interrupted, summary.log), file=sys.stderr)
        return summary.outcome.exit_code(getattr(signal, summary.interrupted, signal.SIGINT))
    return ExitCode.OK if summary.completed else ExitCode.ABORTED


def on_stdout(args: argparse.Namespace) -> list[str]:
    """The outputs asked for on standard output (then everything else goes to standard
    error): the report (``--format json``, ``--report -``) or the Gantt PNG (``--gantt -``)."""
    asked = [("--format json", getattr(args, "format", "text") == "json")]
    asked += [
        (f"{flag} -", str(getattr(args, flag[2:], "")) == "-") for flag in ("--report", "--gantt")
    ]
    return [flag for flag, given in asked if given]


def write_output(write: Any, path: Path, what: str) -> bool:
    """Write an output; if it cannot be written (a full disk), say which file and why."""
    try:
        write()
    except OSError as e:
        print(f"{path}: cannot write the {what}: {e.strerror or e}", file=sys.stderr)
        return False
    return True


def web_finish(
    args: argparse.Namespace, web: WebInterface, summary: RunSummary, learner: Any, console: Console
) -> None:
    """Show the end in the page, and serve it until it is closed there (or Ctrl-C)."""
    data = report_json(summary)
    data["learned"] = [
        {
            "resource": c.resource, "action": c.action, "mean_before": c.before.mean_s,
            "mean_after": c.after.mean_s, "p_before": c.before.p_success,
            "p_after": c.after.p_success,
        }
        for c in (learner.changes() if learner is not None else ())
    ]  # fmt: skip
    files = {"log": str(summary.log)} if summary.log else {}
    if args.gantt:
        files["gantt"] = str(args.gantt)
    if args.report:
        files["report"] = str(args.report)
    web.finish(data, files)
    console.print("web: the run has ended; close it in the page, or press Ctrl-C")
    sys.stdout.flush()
    try:
        web.wait_closed()
    except KeyboardInterrupt:  # the job's outcome stands: it ended before this
        pass


def check_output(path: Path) -> None:
    """An output that cannot be written is found before the run, not after it (exit 3)."""
    import errno
    import os

    folder = path.parent if str(path.parent) else Path(".")
    if path.is_dir():
        raise OSError(errno.EISDIR, "is a folder, not a file", str(path))
    if not folder.is_dir():
        raise OSError(errno.ENOENT, "no such folder to write into", str(path))
    if not os.access(folder, os.W_OK) or (path.exists() and not os.access(path, os.W_OK)):
        raise OSError(errno.EACCES, "cannot be written", str(path))


def print_learning(console: Console, learner: Any, path: Path) -> None:
    changes = learner.changes()
    if not changes:
        return
    console.print(f"capability parameters learned this run (summary: {path.name}):")
    for c in changes[:12]:
        console.print(
            f"  {c.resource} {c.action}: mean {c.before.mean_s:.1f} -> {c.after.mean_s:.1f} s,"
            f" p {c.before.p_success:.3f} -> {c.after.p_success:.3f}"
        )
    if len(changes) > 12:
        console.print(f"  ... and {len(changes) - 12} more")


def print_summary(console: Console, s: RunSummary) -> None:
    from rich.table import Table

    state = "completed" if s.completed else f"{s.outcome.value}: {s.reason}"
    if s.interrupted:
        state = f"interrupted by {s.interrupted}"
    console.print(f"{s.job}: {state}")
    table = Table(show_header=True, title_justify="left")
    for col in ("resource", "subtasks", "busy s"):
        table.add_column(col, justify="right" if col != "resource" else "left")
    busy = s.timeline.busy_s() if s.timeline else s.seconds_per_resource()  # every attempt
    for r, n in s.subtasks_per_resource().items():
        table.add_row(r, str(n), f"{busy[r]:.1f}")
    console.print(table)
    took = "makespan" if s.completed else f"{s.outcome.value} after"  # no makespan unfinished
    console.print(
        f"{took} {s.makespan_s:.1f} s (expected {s.expected_makespan_s:.1f} s),"
        f" {s.handovers} handovers, {len(s.bars)} subtasks, {s.messages} messages, seed {s.seed}"
    )
    for line in incident_lines(s):
        console.print(line)
    if s.log is not None:
        from symbiont.interface.interrupts import shown

        console.print(f"event log: {shown(s.log)}")


def incident_lines(s: RunSummary) -> list[str]:
    """Every fault, detection, decision and recovery, with its latency; subtasks as shown
    (``8.1``), and who decided (the human, the scenario's script, or the system)."""
    lines = []
    if not s.monitored and s.faults:
        lines.append("unmonitored (--no-monitor): the faults were injected and nobody watched")
    for f in s.faults:
        seen = next((i for i in s.incidents if i.time_s >= f.time_s), None)
        detected = (
            f"detected {seen.time_s - f.time_s:.1f} s later ({what_happened(seen)})"
            if seen
            else "not detected"
        )
        detail = f" {f.detail}" if f.detail else ""
        where = f"in subtask {s.label(f.subtask_id)}" if f.subtask_id else "from the start"
        lines.append(f"fault at {f.time_s:.1f} s {where}: {f.kind}{detail}; {detected}")
    lines.extend(f"scenario: {why}" for why in s.faults_not_happened)
    for i in s.incidents:
        recovery = f"; {i.recovery}" if i.recovery else ""
        if i.recovery and i.latency_s:
            recovery += f" ({i.latency_s * 1000:.1f} ms)"
        lines.append(
            f"problem at {i.time_s:.1f} s in subtask {s.label(i.subtask_id)}: {what_happened(i)}"
            f"; {i.decided_by or 'human'}: {i.decision or '-'}{recovery}"
        )
    if s.set_aside:
        lines.append(
            f"sensors set aside as faulty: {', '.join(s.set_aside)}; what only they could see"
            " was taken from the plan"
            + (f" (not checked at the end: {', '.join(s.unobservable)})" if s.unobservable else "")
        )
    if s.disagreements:
        lines.append(f"world model disagrees with the cell on: {', '.join(s.disagreements)}")
    return lines


def what_happened(i: Any) -> str:
    """An incident in words: ``continuing Grasped(Lever)``, ``overrun (70.1 s elapsed)``."""
    if i.check == "time":
        return f"overrun ({i.detail})" if i.detail else "overrun"
    what = f"{i.check} {i.condition}".strip()
    return f"{what} ({i.detail})" if i.detail else what


def report_json(s: RunSummary) -> dict[str, Any]:
    """The run as JSON: its outcome, every attempt, every incident with its readings and
    decision, per-resource totals, and the time waited for the human apart from work."""
    t = s.timeline
    busy = t.busy_s() if t else s.seconds_per_resource()
    done = t.done() if t else s.subtasks_per_resource()
    attempts = t.attempts if t else ()
    return {
        "job": s.job,
        "outcome": s.outcome.value,
        "completed": s.completed,
        "reason": s.reason,
        "monitored": s.monitored,
        "makespan_s": s.makespan_s,
        "expected_makespan_s": s.expected_makespan_s,
        "work_s": sum(busy.values()),
        "waiting_for_human_s": t.waiting_s if t else 0.0,
        "handovers": s.handovers,
        "seed": s.seed,
        "messages": s.messages,
        "log": str(s.log) if s.log else None,
        "per_resource": {
            r: {
                "subtasks": done.get(r, 0),
                "attempts": sum(1 for a in attempts if a.resource == r),
                "busy_s": busy.get(r, 0.0),
            }
            for r in s.resources
        },
        "attempts": [
            {
                "id": a.subtask_id,
                "label": a.label,
                "name": a.name,
                "resource": a.resource,
                "attempt": a.attempt,
                "start_s": a.start_s,
                "end_s": a.end_s,
                "expected_s": a.expected_s,
                "outcome": a.outcome,
            }
            for a in attempts
        ],
        "faults": [
            {
                "time_s": f.time_s,
                "kind": f.kind,
                "subtask": f.subtask_id,
                "label": s.label(f.subtask_id),
                "detail": f.detail,
            }
            for f in s.faults
        ],
        "faults_not_happened": list(s.faults_not_happened),
        "incidents": [
            {
                "time_s": i.time_s,
                "subtask": i.subtask_id,
                "label": s.label(i.subtask_id),
                "check": i.check,
                "condition": i.condition,
                "detail": i.detail,
                "readings": [
                    {
                        "sensor": r.sensor,
                        "expected": r.expected,
                        "actual": r.actual,
                        "agrees": r.agrees,
                    }
                    for r in i.readings
                ],  # fmt: skip
                "decision": i.decision,
                "decided_by": i.decided_by,
                "recovery": i.recovery,
                "recovery_latency_s": i.latency_s,
            }
            for i in s.incidents
        ],
        "handovers_at": [
            {"time_s": h.time_s, "from": h.from_resource, "to": h.to_resource}
            for h in (t.handovers if t else ())
        ],
        "disagreements": list(s.disagreements),
        "sensors_set_aside": list(s.set_aside),
        "unobservable": list(s.unobservable),
        "goal_reached_in_cell": s.goal_reached,
        "subtasks": [
            {
                "id": b.subtask_id,
                "label": s.label(b.subtask_id),
                "name": b.name,
                "resource": b.resource,
                "start_s": b.start_s,
                "end_s": b.end_s,
                "expected_s": b.expected_s,
                "outcome": b.outcome,
            }
            for b in s.bars
        ],
    }
