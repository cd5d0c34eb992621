"""``symbiont run JOB``: plan, allocate, approve and execute a job in the simulated cell.

    symbiont run JOB [--approve] [--policy NAME] [--planner NAME] [--seed N]
                     [--realtime SPEED] [--gantt FILE.png] [--report FILE.json] [--runs DIR]
                     [--scenario F] [--decide {ask,script}] [--no-monitor]
                     [--learn FILE] [--no-learning] [--force] [--explore BUDGET] [--truth F]
                     [--bus {in-process,zenoh}] [--cell NAME] [--listen EP] [--connect EP]

Without ``--approve`` the allocation is shown and the human is asked in the terminal; with
no terminal to ask, ``--approve`` is required. The Automated Monitor's questions (3.2.1:
ignore, reallocate or replan) are answered by ``--decide``: ``ask`` puts each one to the
human in the terminal (``TerminalHuman``; without a terminal the answers are read from
standard input, one a line), ``script`` takes the scenario's answers, then its default. The
default is ``ask`` when the allocation is approved in the terminal (no ``--approve``) and the
scenario scripts no answers, else ``script``.

Capability learning (3.1, ``capabilities_command``): the run says on standard error which
capabilities it uses; a job that learns appends each observation to its log as it is taken
and rewrites the learned summary at the end. ``--explore BUDGET`` lets the first allocation
give subtasks to a resource to learn, within BUDGET (a fraction of the expected makespan,
``0.02``, or seconds, ``15s``), by Thompson draws seeded from ``--seed``. ``--truth FILE``
gives the simulated human and robot the capabilities of another resources file; the DTA
sees only the job's and what was learned, and the run reports the regret of the exploiting
allocation under the truth. Exit 0 when the job completes, 1 when it is aborted, 2 on bad
input.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar

from symbiont.interface.bus_args import (
    add_bus_arguments,
    add_external_arguments,
    open_bus,
    wait_for_modules,
)
from symbiont.interface.job_args import add_job_arguments, job_from_args

if TYPE_CHECKING:
    from rich.console import Console

    from symbiont.execution.modules import Decider
    from symbiont.execution.run import Monitoring, RunSummary
    from symbiont.interface.terminal import Progress

Parser = TypeVar("Parser", bound=argparse.ArgumentParser)


def add_run_command(subparsers: argparse._SubParsersAction[Parser], arguments: bool = True) -> None:
    """Add ``run``; its arguments (which need the allocation policies) only if asked."""
    p = subparsers.add_parser("run", help="execute a job in the simulated cell")
    if not arguments:
        return
    from symbiont.allocation.policies import DEFAULT_POLICY, POLICIES
    from symbiont.interface.capabilities_command import add_learning_arguments, budget
    from symbiont.planners import PLANNERS

    add_job_arguments(p)
    p.add_argument("--approve", action="store_true", help="approve the allocation as proposed")
    p.add_argument("--policy", choices=list(POLICIES), default=DEFAULT_POLICY)
    p.add_argument("--planner", choices=sorted(PLANNERS), default="goalstack")
    p.add_argument("--resources", type=Path, help="resources file (default: the job's)")
    p.add_argument("--seed", type=int, default=0, help="random seed of the simulation")
    p.add_argument(
        "--realtime", type=float, metavar="SPEED", help="run on the wall clock, SPEED times fast"
    )
    p.add_argument("--gantt", type=Path, metavar="FILE.png", help="draw who did what when")
    p.add_argument("--report", type=Path, metavar="FILE.json", help="write the summary")
    p.add_argument("--runs", type=Path, default=Path("runs"), help="folder of event logs")
    p.add_argument("--scenario", type=Path, help="faults to inject and the human's answers")
    p.add_argument(
        "--decide",
        choices=("ask", "script"),
        help="who answers the Automated Monitor: the human in the terminal, or the scenario"
        " (default: ask without --approve when the scenario scripts no answers, else script)",
    )
    p.add_argument("--no-monitor", action="store_true", help="run without the Automated Monitor")
    add_bus_arguments(p)
    add_external_arguments(p)
    add_learning_arguments(p)
    p.add_argument(
        "--explore",
        type=budget,
        metavar="BUDGET",
        help="give subtasks to a resource to learn what it can do, at an expected cost of at"
        " most BUDGET: a fraction of the expected makespan (0.02) or seconds (15s)",
    )
    p.add_argument(
        "--truth",
        type=Path,
        metavar="FILE",
        help="a resources file of the simulated human's and robot's true capabilities",
    )


def run_run(args: argparse.Namespace) -> int:
    from rich.console import Console

    from symbiont.allocation.resources import read_resources
    from symbiont.bus.clock import RealClock, VirtualClock
    from symbiont.errors import JobFileError
    from symbiont.execution.modules import approve_all
    from symbiont.execution.run import run_job
    from symbiont.exitcodes import ExitCode
    from symbiont.interface.capabilities_command import open_learned, say_capabilities
    from symbiont.interface.terminal import Progress, terminal_approver

    job = job_from_args(args)
    path = args.resources or job.inputs.resources
    if path is None:
        raise JobFileError(
            str(job.inputs.rules or "job"), 1, 1, "expected a resources file, found none"
        )
    resources = read_resources(path)
    truth = read_resources(args.truth) if args.truth else None
    console = Console(highlight=False)
    if not args.approve and not sys.stdin.isatty():
        print(
            "symbiont: run needs the human's approval (3.3): pass --approve, or run it in a"
            " terminal to be asked",
            file=sys.stderr,
        )
        return ExitCode.BAD_INPUT
    if args.explore is not None and (args.no_learning or not (args.learn or job.inputs.learned)):
        print(
            "symbiont: --explore learns for the next runs: name a learned file (--learn FILE,"
            ' or learned = "learned.toml" in job.toml)',
            file=sys.stderr,
        )
        return ExitCode.BAD_INPUT
    clock = RealClock(args.realtime) if args.realtime else VirtualClock()
    monitoring = _monitoring(args, job)
    state = open_learned(args, job, resources, Path(path), write=True)
    learner = explorer = None
    if state is not None:
        from symbiont.allocation.learning_store import append_observation

        log = state.log
        learner = state.learner(resources, record=lambda o: append_observation(log, o))
        if args.explore is not None:
            import random

            from symbiont.allocation.exploration import Explorer

            explorer = Explorer(learner, args.explore, random.Random(f"explore:{args.seed}"))
    say_capabilities(state, Path(path))
    progress = Progress(console, bool(args.realtime))
    approver = approve_all if args.approve else progress.paused(terminal_approver(console))
    decider = _decider(args, monitoring, console, progress)
    external = tuple(m for m in args.external.split(",") if m)
    if external and args.bus != "zenoh":
        print("symbiont: --external needs --bus zenoh", file=sys.stderr)
        return ExitCode.BAD_INPUT
    bus = open_bus(args, job.name)
    if bus is None:
        return ExitCode.ENVIRONMENT
    if external and not wait_for_modules(bus, external, args.wait, job.name):
        bus.close()
        return ExitCode.ENVIRONMENT
    try:
        with progress, bus:
            summary = run_job(
                job,
                resources,
                policy=args.policy,
                planner=args.planner,
                seed=args.seed,
                clock=clock,
                approver=approver,
                runs=args.runs,
                watch=progress.watch,
                monitoring=monitoring,
                decider=decider,
                options=_options(args),
                files=_files(args, path, state),
                learner=learner,
                explorer=explorer,
                truth=truth,
                bus=bus,
                external=external,
            )
    finally:
        if state is not None:  # what a run learned is in the log already; the summary of it
            from symbiont.allocation.learning_store import rewrite_summary
            from symbiont.allocation.learning_summary import format_summary

            state = rewrite_summary(state, resources, format_summary)
    _print_summary(console, summary)
    if explorer is not None and explorer.last is not None:
        e = explorer.last
        ids = ", ".join(map(str, e.learning)) or "none"
        console.print(
            f"explored: subtasks given to a resource to learn: {ids}; expected cost"
            f" {e.cost_s:.1f} s of a budget of {e.budget_s:.1f} s ({args.explore})"
        )
    if learner is not None and state is not None:
        _print_learning(console, learner, state.summary)
    if truth is not None and learner is not None and summary.task_tree is not None:
        from symbiont.allocation.exploration import regret

        r = regret(summary.task_tree, learner.resources(), truth, args.policy)
        console.print(
            f"regret under the truth ({args.truth}): the exploiting allocation's expected"
            f" makespan {r.makespan_s:.1f} s vs {r.best_s:.1f} s best, {r.fraction:.1%}"
        )
    if args.gantt:
        from symbiont.interface.gantt import draw_gantt

        draw_gantt(summary, args.gantt)
        console.print(f"Gantt chart: {args.gantt}")
    if args.report:
        import json

        args.report.write_text(json.dumps(report_json(summary), indent=1) + "\n")
        console.print(f"report: {args.report}")
    return ExitCode.OK if summary.completed else ExitCode.ABORTED


def _options(args: argparse.Namespace) -> dict[str, object]:
    """The flags of this run, for its header (``RunStarted.options``)."""
    return {k: v for k, v in sorted(vars(args).items()) if k != "command"}


def _files(args: argparse.Namespace, resources: Path, state: Any) -> list[tuple[str, Path]]:
    """The files read beside the job's own, for the header (``RunStarted.files``)."""
    files = [("resources", resources)]
    if args.scenario is not None:
        files.append(("scenario", args.scenario))
    if args.truth is not None:
        files.append(("truth", args.truth))
    if state is not None:
        files.append(("learned", state.log))
    return files


def _monitoring(args: argparse.Namespace, job: Any) -> Any:
    """The Automated Monitor's set-up from the job and the flags (none without sensors)."""
    if args.no_monitor or job.inputs.sensors is None:
        return None
    from symbiont.execution.monitor import MonitorOptions
    from symbiont.execution.run import Monitoring
    from symbiont.execution.scenario import Scenario, read_scenario
    from symbiont.monitoring.sensors import read_sensor_model

    model = read_sensor_model(job.inputs.sensors)
    fixes: Any = None
    if job.inputs.recovery is not None:
        from symbiont.recovery.fixes import read_plan_fixes

        fixes = read_plan_fixes(job.inputs.recovery, job.problem.types, job.problem.rules)
    scenario = read_scenario(args.scenario) if args.scenario else Scenario()
    options = MonitorOptions(planner=args.planner if args.planner != "goalstack" else "search")
    return Monitoring(model, fixes, options, scenario)


def _decider(
    args: argparse.Namespace, monitoring: Monitoring | None, console: Console, progress: Progress
) -> Decider | None:
    """The human in the terminal (``--decide ask``), or None: the scenario's answers (3.2.1)."""
    if monitoring is None:
        return None
    scripted = args.approve or bool(monitoring.scenario.answers)
    if (args.decide or ("script" if scripted else "ask")) == "script":
        return None
    from symbiont.interface.decide import TerminalHuman

    return progress.paused(TerminalHuman(console))


def _print_learning(console: Console, learner: Any, path: Path) -> None:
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


def _print_summary(console: Console, s: RunSummary) -> None:
    from rich.table import Table

    state = "completed" if s.completed else f"aborted: {s.reason}"
    console.print(f"{s.job}: {state}")
    table = Table(show_header=True, title_justify="left")
    for col in ("resource", "subtasks", "busy s"):
        table.add_column(col, justify="right" if col != "resource" else "left")
    busy = s.seconds_per_resource()
    for r, n in s.subtasks_per_resource().items():
        table.add_row(r, str(n), f"{busy[r]:.1f}")
    console.print(table)
    console.print(
        f"makespan {s.makespan_s:.1f} s (expected {s.expected_makespan_s:.1f} s),"
        f" {s.handovers} handovers, {len(s.bars)} subtasks, {s.messages} messages, seed {s.seed}"
    )
    for line in incident_lines(s):
        console.print(line)
    if s.log is not None:
        console.print(f"event log: {s.log}")


def incident_lines(s: RunSummary) -> list[str]:
    """Every fault, detection, decision and recovery, with its latency."""
    lines = []
    for f in s.faults:
        seen = next((i for i in s.incidents if i.time_s >= f.time_s), None)
        detected = (
            f"detected {seen.time_s - f.time_s:.1f} s later ({seen.check} {seen.condition})"
            if seen
            else "not detected"
        )
        lines.append(
            f"fault at {f.time_s:.1f} s in subtask {f.subtask_id}: {f.kind} {f.detail}; {detected}"
        )
    for i in s.incidents:
        what = f"{i.check} {i.condition}".strip()
        recovery = f"; {i.recovery} ({i.latency_s * 1000:.1f} ms)" if i.recovery else ""
        lines.append(
            f"problem at {i.time_s:.1f} s in subtask {i.subtask_id}: {what} {i.detail}".rstrip()
            + f"; human: {i.decision or '-'}{recovery}"
        )
    if s.set_aside:
        lines.append(
            f"sensors set aside as faulty: {', '.join(s.set_aside)}; what only they could see"
            " was taken from the plan"
            + (f" (not checked at the end: {', '.join(s.unobservable)})" if s.unobservable else "")
        )
    if s.disagreements:
        lines.append(f"world model disagrees with the cell on: {', '.join(s.disagreements)}")
    if s.completed and not s.goal_reached:
        lines.append("the goal does not hold in the simulated cell: a fault went unseen")
    return lines


def report_json(s: RunSummary) -> dict[str, Any]:
    return {
        "job": s.job,
        "completed": s.completed,
        "reason": s.reason,
        "makespan_s": s.makespan_s,
        "expected_makespan_s": s.expected_makespan_s,
        "handovers": s.handovers,
        "seed": s.seed,
        "messages": s.messages,
        "log": str(s.log) if s.log else None,
        "per_resource": {
            r: {"subtasks": s.subtasks_per_resource()[r], "busy_s": s.seconds_per_resource()[r]}
            for r in s.resources
        },
        "faults": [
            {"time_s": f.time_s, "kind": f.kind, "subtask": f.subtask_id, "detail": f.detail}
            for f in s.faults
        ],
        "incidents": [
            {
                "time_s": i.time_s,
                "subtask": i.subtask_id,
                "check": i.check,
                "condition": i.condition,
                "decision": i.decision,
                "recovery": i.recovery,
                "recovery_latency_s": i.latency_s,
            }
            for i in s.incidents
        ],
        "disagreements": list(s.disagreements),
        "sensors_set_aside": list(s.set_aside),
        "unobservable": list(s.unobservable),
        "goal_reached_in_cell": s.goal_reached,
        "subtasks": [
            {
                "id": b.subtask_id,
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
