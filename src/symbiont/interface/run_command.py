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
from symbiont.interface.run_outputs import (
    check_output,
    finish_run,
    on_stdout,
    save_learning,
    web_finish,
)

if TYPE_CHECKING:
    from rich.console import Console

    from symbiont.bus.messages import ApprovalRequested, Override
    from symbiont.execution.modules import Decider
    from symbiont.execution.run import Monitoring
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
    web = add_page_arguments(p)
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


def add_page_arguments(p: argparse.ArgumentParser) -> Any:
    """``--web``, ``--host``, ``--port``, ``--token`` (``run`` and ``serve human``); the group."""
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
    return web


def check_page_flags(args: argparse.Namespace) -> None:
    """Bad input placed at a page flag given without ``--web``."""
    web = [f for f, given in (("--host", args.host != HOST_DEFAULT), ("--port", args.port !=
           PORT_DEFAULT), ("--token", args.token is not None)) if given]  # fmt: skip
    if web and not args.web:
        raise _flag(web[0], f"{web[0]} has no effect: no web page is served (--web)")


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
    external = tuple(m for m in args.external.split(",") if m)
    asked = "human" not in external  # else the served human is asked (symbiont serve human)
    if asked and not (args.approve or args.override or args.web or sys.stdin.isatty()):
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
    elif args.approve or not asked:
        approver = approve_all
    elif web is not None:
        approver = web.human.approve
    else:
        approver = progress.paused(terminal_approver(console))
    decider = _decider(args, monitoring, console, progress, web) if asked else None
    if external and args.bus != "zenoh":
        print("symbiont: --external needs --bus zenoh", file=sys.stderr)
        return ExitCode.BAD_INPUT
    if "monitor" in external and not {"sensors", "cell"} & set(external):
        print("symbiont: --external monitor needs sensors too (it reads pushed readings)",
              file=sys.stderr)  # fmt: skip
        return ExitCode.BAD_INPUT
    bus = open_bus(args, job.name)
    if bus is None:
        return ExitCode.ENVIRONMENT
    extra = {m: f" --scenario {args.scenario}" for m in ("cell", "human")} if args.scenario else {}
    if external and not wait_for_modules(bus, external, args.wait, job.name, extra):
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
        web_finish(args, web, summary, learner, console)
    return status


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
    check_page_flags(args)
    if "human" in args.external.split(","):  # the served human approves and decides
        given = [f for f, on in (("--approve", args.approve), ("--override", args.override),
                 ("--decide", args.decide), ("--web", args.web)) if on]  # fmt: skip
        if given:
            raise _flag(
                given[0],
                f"{given[0]} has no effect: the human interface is served elsewhere (--external"
                " human); give it to symbiont serve human",
            )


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
