"""``symbiont run JOB``: plan, allocate, approve and execute a job in the simulated cell.

    symbiont run JOB [--approve] [--policy NAME] [--planner NAME] [--seed N]
                     [--realtime SPEED] [--gantt FILE.png] [--report FILE.json] [--runs DIR]
                     [--scenario F] [--decide {ask,script,web}] [--no-monitor]
                     [--web [--host H] [--port N] [--token T] [--human {sim,web}]]
                     [--learn FILE] [--no-learning] [--force] [--explore BUDGET] [--truth F]
                     [--bus {in-process,zenoh}] [--cell NAME] [--listen EP] [--connect EP]
                     [--sync {dispatch,every,batch:MS,none}]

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
allocation under the truth.

``--web`` makes a web page the human interface (``symbiont.interface.web``): it approves,
answers the Monitor (``--decide web``, the default with ``--web``) and, with ``--human
web``, performs the human's subtasks (Done / Failed), on the wall clock with the simulated
resources ``--realtime`` times fast.

The event log is the run's journal (``--sync``: when it is made durable). Ctrl-C or SIGTERM
stops the run at the next safe point, a second one interrupts the running subtask
(``symbiont.interface.interrupts``); ``symbiont resume`` continues it. Exit 0 when the job
completes, 1 when it is aborted, 2 on bad input, 3 when the journal or an output cannot be
written, 130/143 when interrupted.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar

from symbiont.errors import InputError
from symbiont.interface.bus_args import (
    WAIT_DEFAULT_S,
    add_bus_arguments,
    add_external_arguments,
    open_bus,
    wait_for_modules,
)
from symbiont.interface.job_args import (
    add_format_argument,
    add_job_arguments,
    add_planner_argument,
    job_from_args,
    resources_file,
)

if TYPE_CHECKING:
    from rich.console import Console

    from symbiont.bus.messages import ApprovalRequested, Override
    from symbiont.execution.modules import Decider
    from symbiont.execution.run import Monitoring, RunSummary
    from symbiont.interface.terminal import Progress
    from symbiont.interface.web import WebInterface

Parser = TypeVar("Parser", bound=argparse.ArgumentParser)
HOST_DEFAULT, PORT_DEFAULT = "127.0.0.1", 8765  # the page's (--host, --port)


def add_run_command(subparsers: argparse._SubParsersAction[Parser], arguments: bool = True) -> None:
    """Add ``run``; its arguments (which need the allocation policies) only if asked."""
    p = subparsers.add_parser("run", help="execute a job in the simulated cell")
    if not arguments:
        return
    from symbiont.allocation.policies import DEFAULT_POLICY, POLICIES
    from symbiont.interface.capabilities_command import add_learning_arguments, budget

    add_job_arguments(p)
    p.add_argument("--approve", action="store_true", help="approve the allocation as proposed")
    p.add_argument(
        "--override",
        action="append",
        default=[],
        metavar="ID=RESOURCE",
        help="give subtask ID to RESOURCE, then approve the revised allocation (repeatable)",
    )
    p.add_argument(
        "--policy",
        choices=list(POLICIES),
        default=DEFAULT_POLICY,
        help=f"allocation policy of the DTA (default {DEFAULT_POLICY})",
    )
    add_planner_argument(p, "the Job Planner's planner")
    add_format_argument(
        p, "the summary as text, or the report as one JSON object on standard output"
    )
    p.add_argument("--resources", type=Path, help="resources file (default: the job's)")
    p.add_argument("--seed", type=int, default=0, help="random seed of the simulation")
    p.add_argument(
        "--realtime", type=float, metavar="SPEED", help="run on the wall clock, SPEED times fast"
    )
    p.add_argument(
        "--gantt",
        type=Path,
        metavar="FILE.png",
        help="draw who did what when; - for standard output",
    )
    p.add_argument(
        "--report",
        type=Path,
        metavar="FILE.json",
        help="write the report (every attempt and incident) as JSON; - for standard output",
    )
    p.add_argument("--runs", type=Path, default=Path("runs"), help="folder of event logs")
    p.add_argument("--scenario", type=Path, help="faults to inject and the human's answers")
    p.add_argument(
        "--decide",
        choices=("ask", "script", "web"),
        help="who answers the Automated Monitor: the human in the terminal, the scenario, or"
        " the web page (default: web with --web; else ask without --approve when the scenario"
        " scripts no answers, else script)",
    )
    web = p.add_argument_group("the web page (pip install 'symbiont[web]')")
    web.add_argument(
        "--web", action="store_true", help="the human interface is a web page: print its URL"
    )
    web.add_argument(
        "--host", default=HOST_DEFAULT, help="address to serve on (another than loopback needs"
        " the token)",
    )  # fmt: skip
    web.add_argument(
        "--port", type=int, default=PORT_DEFAULT, help="port to serve on (0: any free)"
    )
    web.add_argument(
        "--token", help="the page's access token (default $SYMBIONT_TOKEN; generated for a"
        " non-loopback host)",
    )  # fmt: skip
    web.add_argument(
        "--human",
        choices=("sim", "web"),
        default="sim",
        help="who performs the human's subtasks: the simulated human, or the person at the"
        " page (Done / Failed; wall clock, the simulated resources scaled by --realtime)",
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
    from symbiont.interface.interrupts import add_sync_argument

    add_sync_argument(p)


def run_run(args: argparse.Namespace) -> int:
    web: list[WebInterface] = []  # the page's server, stopped however the run ends
    try:
        return _run_run(args, web)
    finally:
        for w in web:
            w.stop()


def _run_run(args: argparse.Namespace, web_of_run: list[WebInterface]) -> int:
    from rich.console import Console

    from symbiont.allocation.resources import read_resources
    from symbiont.bus.clock import RealClock, VirtualClock
    from symbiont.bus.errors import JournalWriteError
    from symbiont.execution.modules import approve_all
    from symbiont.execution.run import Interrupts, run_job
    from symbiont.exitcodes import ExitCode
    from symbiont.interface.capabilities_command import open_learned, say_capabilities
    from symbiont.interface.interrupts import journal_failed, signals_to
    from symbiont.interface.terminal import Progress, terminal_approver

    job = job_from_args(args)
    args.planner = args.planner or job.inputs.planner or "goalstack"
    to_stdout = on_stdout(args)
    if len(to_stdout) > 1:
        print(f"{to_stdout[-1].split()[0]}:1:1: {' and '.join(to_stdout)}: one output only on"
              " standard output",
              file=sys.stderr)  # fmt: skip
        return ExitCode.BAD_INPUT
    if args.runs is not None and any(
        o is not None and Path(o).parent == args.runs for o in (args.gantt, args.report)
    ):
        args.runs.mkdir(parents=True, exist_ok=True)  # the run makes it anyway: outputs may go in
    for output in (args.gantt, args.report):
        if output is not None and str(output) != "-":
            check_output(output)
    path = resources_file(args, job)
    resources = read_resources(path)
    truth = read_resources(args.truth) if args.truth else None
    from symbiont.namecheck import shared_file_warnings

    sensors = None if args.no_monitor else job.inputs.sensors
    for w in shared_file_warnings(job.problem, path, sensors, job.inputs.recovery):
        print(w, file=sys.stderr)
    # piped: no wrapping; with the report on standard output, everything else on standard error
    stream = sys.stderr if to_stdout else sys.stdout
    console = Console(file=stream, highlight=False, soft_wrap=not stream.isatty())
    _check_web_flags(args, resources.names)  # bad input placed at the flag (issue 15)
    check_refused(args, job)
    if not args.approve and not args.override and not args.web and not sys.stdin.isatty():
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
    clock: Any = RealClock(args.realtime) if args.realtime else VirtualClock()
    monitoring = _monitoring(args, job)
    web = _web(args, job.name, resources.names) if args.web else None
    if web is not None:
        web_of_run.append(web)
        clock = web.human.clock
        console.print(f"web: {web.start()}")
        sys.stdout.flush()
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
    if args.override:
        approver: Any = scripted_overrides(tuple(args.override))
    elif args.approve:
        approver = approve_all
    elif web is not None:
        approver = web.human.approve
    else:
        approver = progress.paused(terminal_approver(console))
    decider = _decider(args, monitoring, console, progress, web)
    external = tuple(m for m in args.external.split(",") if m)
    if external and args.bus != "zenoh":
        print("symbiont: --external needs --bus zenoh", file=sys.stderr)
        return ExitCode.BAD_INPUT
    if "monitor" in external and "sensors" not in external:
        print("symbiont: --external monitor needs sensors too (it reads pushed readings)",
              file=sys.stderr)  # fmt: skip
        return ExitCode.BAD_INPUT
    bus = open_bus(args, job.name)
    if bus is None:
        return ExitCode.ENVIRONMENT
    if external and not wait_for_modules(bus, external, args.wait, job.name):
        bus.close()
        return ExitCode.ENVIRONMENT
    interrupts = Interrupts()
    with signals_to(interrupts):  # to the end: a late Ctrl-C does not cut the saves short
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
                    inbox=web.inbox if web is not None else None,
                    people={"human": web.human.perform_by} if web and args.human == "web" else {},
                    attach=web.human.attach if web is not None else None,
                    sync=args.sync,
                    interrupts=interrupts,
                )
        except JournalWriteError as e:
            return journal_failed(e)
        finally:
            state = save_learning(state, resources)
        status = finish_run(args, console, summary, learner, state, explorer, truth)
    if web is not None:
        _web_finish(args, web, summary, learner, console)
    return status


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
    failed = False  # an output that cannot be written is named; the outcome was said first
    if args.gantt:
        from symbiont.interface.gantt import draw_gantt

        if str(args.gantt) == "-":  # the PNG on standard output, everything else on stderr
            draw_gantt(summary, sys.stdout.buffer)
        elif _output(lambda: draw_gantt(summary, args.gantt), args.gantt, "Gantt chart"):
            console.print(f"Gantt chart: {args.gantt}")
        else:
            failed = True
    report = json.dumps(report_json(summary), indent=1) + "\n"
    if args.report is not None and str(args.report) != "-":
        if _output(lambda: args.report.write_text(report), args.report, "report"):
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


def _output(write: Any, path: Path, what: str) -> bool:
    """Write an output; if it cannot be written (a full disk), say which file and why."""
    try:
        write()
    except OSError as e:
        print(f"{path}: cannot write the {what}: {e.strerror or e}", file=sys.stderr)
        return False
    return True


def _check_web_flags(args: argparse.Namespace, resources: tuple[str, ...]) -> None:
    """Bad input placed at the flag when the web flags do not go together."""
    if args.human == "web" and not args.web:
        raise _flag(
            "--human", "--human web needs --web (the person reports Done / Failed at the page)"
        )
    if args.decide == "web" and not args.web:
        raise _flag("--decide", "--decide web needs --web")
    if args.human == "web" and "human" not in resources:
        raise _flag(
            "--human", f"--human web: the resources ({', '.join(resources)}) have no 'human'"
        )


def _flag(flag: str, message: str) -> InputError:
    """Bad input placed at a flag: ``--decide:1:1: --decide has no effect: ...``."""
    return InputError(flag, 1, 1, message)


def _web(args: argparse.Namespace, job: str, resources: tuple[str, ...]) -> WebInterface:
    """The page as the human interface: job time held while it asks (stopped with the
    human simulated; at the wall clock's pace with a person performing, whose subtasks
    are wall time while the simulated resources run --realtime times fast)."""
    from symbiont.bus.clock import PacedClock, VirtualClock
    from symbiont.interface.web import WebInterface

    person = args.human == "web"
    clock: Any = PacedClock(args.realtime or 1.0) if person or args.realtime else VirtualClock()
    config = {
        "job": job,
        "human_web": person,
        "person": "human" if person else "",
        "resources": list(resources),
        "approve": bool(args.approve),
        "decide": args.decide or "web",
    }
    return WebInterface(
        host=args.host, port=args.port, token=args.token, clock=clock,
        live=person, config=config, resources=resources,
    )  # fmt: skip


def _web_finish(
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


def _options(args: argparse.Namespace) -> dict[str, object]:
    """The flags of this run, for its header (``RunStarted.options``)."""
    return {k: v for k, v in sorted(vars(args).items()) if k not in ("command", "token")}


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


_FILE_FLAGS = ("rules", "state", "goal_file", "types", "difficulties", "resources", "scenario",
               "truth", "learn")  # fmt: skip


def check_refused(args: argparse.Namespace, job: Any) -> None:
    """Bad input placed at the first flag given that cannot take effect with the others and
    the job."""
    piped = [name for name in _FILE_FLAGS if str(getattr(args, name, None)) == "-"]
    if piped:
        flag = "--" + piped[0].replace("_", "-")
        raise _flag(
            flag,
            f"{flag} - cannot be used with run: its journal names every input file so that"
            " 'symbiont resume' can read it again, and standard input cannot be; save it to a"
            " file",
        )
    monitored = not args.no_monitor and job.inputs.sensors is not None
    if args.decide and not monitored:
        why = "--no-monitor" if args.no_monitor else "the job has no sensor model (sensors = ...)"
        raise _flag(
            "--decide", f"--decide has no effect: no Automated Monitor asks anything ({why})"
        )
    if args.scenario and job.inputs.sensors is None:
        raise _flag(
            "--scenario",
            "--scenario needs the job's sensor model (sensors = ...) to simulate the faults",
        )
    zenoh = [f for f, given in (("--cell", args.cell is not None), ("--listen", args.listen),
                                ("--connect", args.connect)) if given]  # fmt: skip
    if zenoh and args.bus != "zenoh":
        raise _flag(
            zenoh[0],
            f"{zenoh[0]} has no effect: the modules are on one in-process bus (--bus zenoh)",
        )
    if args.wait != WAIT_DEFAULT_S and not args.external:
        raise _flag("--wait", "--wait has no effect: no module is external (--external MODULES)")
    web = [f for f, given in (("--host", args.host != HOST_DEFAULT), ("--port", args.port !=
           PORT_DEFAULT), ("--token", args.token is not None)) if given]  # fmt: skip
    if web and not args.web:
        raise _flag(web[0], f"{web[0]} has no effect: no web page is served (--web)")


def _monitoring(args: argparse.Namespace, job: Any) -> Any:
    """The Automated Monitor's set-up from the job and the flags (none without sensors);
    ``--no-monitor`` with ``--scenario`` injects the faults with no Monitor watching."""
    if job.inputs.sensors is None or (args.no_monitor and not args.scenario):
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
    if args.no_monitor:
        return Monitoring(model, None, MonitorOptions(), scenario, watch=False)
    options = MonitorOptions(planner=args.planner if args.planner != "goalstack" else "search")
    return Monitoring(model, fixes, options, scenario)


def _decider(
    args: argparse.Namespace,
    monitoring: Monitoring | None,
    console: Console,
    progress: Progress,
    web: WebInterface | None,
) -> Decider | None:
    """The page (``--decide web``, the default with ``--web``), the human in the terminal
    (``--decide ask``), or None: the scenario's answers (3.2.1)."""
    if monitoring is None or not monitoring.watch:
        return None
    if web is not None and args.decide in (None, "web"):
        return web.human.decide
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


def scripted_overrides(text: tuple[str, ...]) -> Any:
    """``--override ID=RESOURCE``: applied at the first approval, then approved as revised;
    a subtask or resource that does not exist is bad input."""
    from symbiont.errors import JobFileError
    from symbiont.interface.terminal import parse_overrides

    done = False

    def approver(request: ApprovalRequested) -> tuple[bool, tuple[Override, ...]]:
        nonlocal done
        if done:
            if request.note.startswith("not applied"):
                raise JobFileError("--override", 1, 1, request.note)
            return True, ()
        done = True
        ids = {a.label or str(a.subtask_id): a.subtask_id for a in request.assignments}
        parsed = parse_overrides(" ".join(text), ids, request.resources)
        if isinstance(parsed, str):
            raise JobFileError("--override", 1, 1, parsed)
        return True, parsed

    return approver


def _print_summary(console: Console, s: RunSummary) -> None:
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
            f"detected {seen.time_s - f.time_s:.1f} s later ({_what(seen)})"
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
            f"problem at {i.time_s:.1f} s in subtask {s.label(i.subtask_id)}: {_what(i)}"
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


def _what(i: Any) -> str:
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
