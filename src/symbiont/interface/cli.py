"""The ``symbiont`` command: thin argument parsing over the library.

    symbiont plan JOB [--emt] [--tree] [--format text|json] [-o FILE]
    symbiont plan --rules F --state F --goal 'COND' [--types F] [--difficulties F]
    symbiont check JOB [--coverage rows|summary|none] [--planner NAME]
    symbiont schema [-o FILE]
    symbiont serve MODULE JOB --bus zenoh [--connect ENDPOINT]
    symbiont allocate JOB ...; symbiont run JOB ...; symbiont capabilities JOB ...

Exit status: ``symbiont.exitcodes.ExitCode`` (docs/exit-codes.md): 0 success, 1 no plan found
or a run aborted, 2 bad input (one ``FILE:LINE:COL: ...`` line), 3 the environment failed,
130/143 interrupted.
"""

from __future__ import annotations

import os
import sys

TYPE_CHECKING = False  # not typing's: ``symbiont --version`` imports nothing (issue 9)
if TYPE_CHECKING:
    import argparse
    from collections.abc import Sequence
    from pathlib import Path

    from symbiont.job import Job
    from symbiont.language.terms import Condition

# Start-up (issue 9, ``benchmarks/startup.py``): this module imports nothing at its own import;
# ``--version`` is printed before any parser is made, ``build_parser`` adds the arguments of the
# one command being run (``--help`` lists the commands from ``COMMANDS`` without importing their
# modules), and each command imports what it uses when it runs.


def __getattr__(name: str) -> object:
    """``EXIT_OK``, ``EXIT_NO_PLAN``, ``EXIT_BAD_INPUT``: old names of three ``ExitCode``
    members (use ``symbiont.exitcodes`` in new code), made when asked for."""
    old = {"EXIT_OK": "OK", "EXIT_NO_PLAN": "NO_PLAN", "EXIT_BAD_INPUT": "BAD_INPUT"}
    if name not in old:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    from symbiont.exitcodes import ExitCode

    return ExitCode[old[name]]


COMMANDS = {
    "plan": "plan a job; print the plan, EMT and task tree",
    "validate": "replay a plan against the rules from the job's state: ok, or why not",
    "check": "load a job's inputs, warn about suspicious rules, say what the sensors can monitor",
    "allocate": "plan a job and allocate its subtasks to the human and the robot",
    "capabilities": "the resources' capability parameters: the resources file's and what was"
    " learned",
    "export-pddl": "write a job's ground task as PDDL: domain, problem, names.json",
    "import-pddl": "write a PDDL domain and problem as a job",
    "run": "execute a job in the simulated cell",
    "schema": "print the JSON Schema of every message the modules exchange",
    "serve": "run one module (cell, robot, sensors, human, monitor, planner, allocator,"
    " executive) as its own process on Zenoh",
    "log": "print a run's timeline from its event log (incidents, decisions, recoveries)",
    "resume": "continue a run from its event log after a crash, a kill or Ctrl-C",
    "runs": "list the runs in a folder and their state",
}
"""Each subcommand and its help line, in the order ``symbiont --help`` lists them: the listing
is made from here, each command's own parser by its module (``ADDED_BY_THEIR_MODULES``); a
test checks that the two say the same. ``build_parser`` can build each of these alone."""

ADDED_BY_THEIR_MODULES = {
    "allocate": ("allocate_command", "add_allocate_command"),
    "capabilities": ("capabilities_command", "add_capabilities_command"),
    "export-pddl": ("pddl_commands", "add_export_command"),
    "import-pddl": ("pddl_commands", "add_import_command"),
    "run": ("run_command", "add_run_command"),
    "schema": ("bus_commands", "add_schema_command"),
    "serve": ("bus_commands", "add_serve_command"),
    "log": ("log_command", "add_log_command"),
    "resume": ("resume_command", "add_resume_command"),
    "runs": ("resume_command", "add_runs_command"),
}
"""Command -> (module of ``symbiont.interface``, the function adding it): imported only when
that command is wanted."""

DESCRIPTION = """\
Plan a human-robot job from action operator rules (Parker, ORNL 1989), allocate it between
the human and the robot, and run it in a simulated cell under the Automated Monitor."""

EPILOG = """\
exit status: 0 success (a run completed), 1 no plan or a run aborted, 2 bad input,
3 the environment failed, 130/143 interrupted (docs/exit-codes.md).
'symbiont COMMAND --help' shows each command's options."""


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The ``symbiont`` parser, every command with its arguments.

    With ``command``, the parser needed to parse that command line, built faster (argparse
    parsers are slow to make, and some arguments need modules imported): for one of
    ``COMMANDS`` that command alone; for anything else (``""`` for ``symbiont --help``) every
    command with its help line (from ``COMMANDS``) but no arguments, which is all the listing
    and the error for an unknown command need."""
    from symbiont import __version__
    from symbiont.interface.arguments import Parser, RawDescriptionFormatter

    def wanted(name: str) -> bool:
        return command is None or command not in COMMANDS or command == name

    def arguments(name: str) -> bool:
        return command is None or command == name

    parser = Parser(
        prog="symbiont",
        description=DESCRIPTION,
        epilog=EPILOG,
        formatter_class=RawDescriptionFormatter,
    )
    parser.add_argument("--version", action="version", version=f"symbiont {__version__}")
    sub = parser.add_subparsers(
        dest="command", required=True, parser_class=Parser, metavar="COMMAND"
    )
    for name, help_line in COMMANDS.items():
        if not wanted(name):
            continue
        if not arguments(name):  # the listing's line alone: no module imported for it
            sub.add_parser(name, help=help_line)
        elif name in ADDED_BY_THEIR_MODULES:
            import importlib  # only for another command than plan, validate, check

            module, function = ADDED_BY_THEIR_MODULES[name]
            add = getattr(importlib.import_module(f"symbiont.interface.{module}"), function)
            add(sub, arguments=True)
        else:
            _add_planning_command(name, sub.add_parser(name, help=help_line))
    return parser


def _add_planning_command(command: str, p: argparse.ArgumentParser) -> None:
    """The arguments of ``command``: ``plan``, ``validate`` or ``check``."""
    from symbiont.interface.job_args import (
        add_format_argument,
        add_job_arguments,
        add_planner_argument,
    )
    from symbiont.paths import as_path  # pathlib only for a path given

    add_job_arguments(p)
    if command == "plan":
        add_planner_argument(p, "how the plan is found")
        add_format_argument(p, "the plan as text, or one JSON object (plan, EMT, task tree)")
        p.add_argument("--emt", action="store_true", help="print the Execution Monitoring Table")
        p.add_argument("--tree", action="store_true", help="print the task tree for the DTA")
        p.add_argument(
            "--emt-rows",
            action="store_true",
            help="JSON: each EMT row lists its continuing conditions too (beside"
            " continuing_spans; quadratic in plan length)",
        )
        p.add_argument(
            "-o", "--output", type=as_path, help="write the output to this file (- for stdout)"
        )
        p.add_argument(
            "--time-limit",
            type=float,
            metavar="SECONDS",
            help="stop planning after this long (0: no limit; default: none, 60 s for optimal"
            " and fd-optimal)",
        )
        p.add_argument(
            "--max-iterations", type=int, metavar="N", help="goal-stack cycles or search expansions"
        )
    elif command == "validate":
        p.add_argument(
            "plan_file",
            type=as_path,
            metavar="PLANFILE",
            help="one action per line (symbiont plan's text or JSON output also reads);"
            " - for standard input",
        )
        add_format_argument(p, "ok or the first failing step as text, or one JSON object")
    else:
        p.add_argument(
            "--coverage",
            choices=("rows", "summary", "none"),
            default="summary",
            help="monitoring coverage of the plan's EMT (3.2.1): per row, per condition type,"
            " or not",
        )
        add_planner_argument(p, "the planner whose plan's EMT the coverage is of")
        p.add_argument(
            "--scenario",
            type=as_path,
            action="append",
            default=[],
            help="a scenario file to read too (the job folder's scenarios/*.toml always are)",
        )
        add_format_argument(
            p, "text, or one JSON object on standard output (warnings go to standard error)"
        )


def _write(text: str, output: Path | None) -> None:
    """Print (``output`` none or ``-``), or replace ``output`` atomically so a failed write
    loses nothing."""
    if output is None or str(output) == "-":
        sys.stdout.write(text)
        return
    import tempfile
    from pathlib import Path

    try:
        fd, tmp = tempfile.mkstemp(dir=output.parent, prefix=f".{output.name}.")
    except OSError as e:  # name the output, not the temporary file beside it
        raise OSError(e.errno, e.strerror, str(output)) from None
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        os.chmod(tmp, _mode_for(output))
        os.replace(tmp, output)
    except BaseException as e:
        Path(tmp).unlink(missing_ok=True)
        if isinstance(e, OSError):
            raise OSError(e.errno, e.strerror, str(output)) from None
        raise


def _mode_for(output: Path) -> int:
    """The mode ``output`` has, or that a new file gets (mkstemp's own is 0o600)."""
    try:
        return output.stat().st_mode & 0o7777
    except FileNotFoundError:
        umask = os.umask(0)
        os.umask(umask)
        return 0o666 & ~umask


def _plan(args: argparse.Namespace, as_command: bool = False) -> int:
    """``symbiont plan``; ``as_command``: run as the process's own command (``main()``)."""
    from symbiont.exitcodes import ExitCode
    from symbiont.interface import render
    from symbiont.interface.job_args import job_from_args
    from symbiont.interface.progress import ProgressLine
    from symbiont.planners import DEFAULT_SECONDS, PLANNERS
    from symbiont.planning.emt import build_emt
    from symbiont.planning.problem import Limits
    from symbiont.planning.task_tree import build_task_tree

    job = job_from_args(args)
    if as_command:
        import gc

        # Start-up (issue 9, docs/decisions.md): what the interpreter, the imports and the job
        # made lives until the process ends; frozen, the collector's passes while planning, and
        # its last one at exit, skip it. Not when ``main(argv)`` is called in a process that
        # goes on (a test): that process's collector is left as it was.
        gc.freeze()
    args.planner = args.planner or job.inputs.planner or "goalstack"  # the flag, the job's
    if args.output is not None and str(args.output) != "-":
        from symbiont.interface.run_outputs import check_output

        check_output(args.output)  # before planning, not after
    defaults = Limits()
    seconds = args.time_limit if args.time_limit is not None else DEFAULT_SECONDS.get(args.planner)
    progress = ProgressLine.for_stream(sys.stderr)
    limits = Limits(
        max_iterations=(
            defaults.max_iterations if args.max_iterations is None else args.max_iterations
        ),
        max_seconds=seconds or None,  # --time-limit 0: no limit
        progress=progress,
    )
    try:
        result = PLANNERS[args.planner].plan(job.problem, limits)
    finally:
        if progress is not None:
            progress.close()
    if not result.solved:
        print(f"symbiont: no plan for {result.goal}: {result.reason}", file=sys.stderr)
        return ExitCode.NO_PLAN
    emt = build_emt(result.steps)
    tree = build_task_tree(job.name, result.steps, job.groupings)
    if args.format == "json":
        text = render.json_text(render.plan_json(result, emt, tree, args.emt_rows)) + "\n"
    else:
        parts = [render.plan_text(result)]
        if args.emt:
            parts.append(render.emt_text(emt))
        if args.tree:
            parts.append(render.tree_text(tree))
        text = "\n".join(parts)
    _write(text, args.output)
    return ExitCode.OK


def _read_plan(path: Path) -> tuple[Condition, ...]:
    import json

    from symbiont.errors import ConditionSyntaxError, JobFileError
    from symbiont.language.lexer import Source
    from symbiont.language.parser import parse_plan

    if str(path) == "-":
        source = Source("<stdin>", sys.stdin.read())
    else:
        source = Source.read(path, ConditionSyntaxError, JobFileError)
    if source.text.lstrip().startswith("{"):
        try:
            data = json.loads(source.text)
        except json.JSONDecodeError as e:
            msg = f"expected JSON, {e.msg}"
            raise ConditionSyntaxError(source.name, e.lineno, e.colno, msg) from None
        actions = data.get("plan") if isinstance(data, dict) else None
        if not isinstance(actions, list) or not all(isinstance(a, str) for a in actions):
            raise ConditionSyntaxError(source.name, 1, 1, 'expected {"plan": ["Action", ...]}')
        source = Source(source.name, "\n".join(actions))
    return parse_plan(source)


def _validate(args: argparse.Namespace) -> int:
    from symbiont.exitcodes import ExitCode
    from symbiont.interface.job_args import job_from_args
    from symbiont.planning.validate import validate_plan

    job = job_from_args(args)
    result = validate_plan(job.problem, _read_plan(args.plan_file))
    if args.format == "json":
        import json

        data = {
            "ok": result.ok,
            "actions": len(result.steps),
            "goal": str(job.problem.goal),
            "reason": "" if result.ok else result.reason,
        }
        print(json.dumps(data, indent=1))
        return ExitCode.OK if result.ok else ExitCode.NO_PLAN
    if result.ok:
        print(f"ok: {len(result.steps)} actions reach {job.problem.goal}")
        return ExitCode.OK
    print(result.reason)
    return ExitCode.NO_PLAN


def _check(args: argparse.Namespace) -> int:
    """Every file the job names, read; warnings about rules, state conditions no rule
    mentions, and a goal no planner can reach (delete-relaxed); then monitoring coverage.
    Warnings are information: the exit status is 0 (bad input: 2)."""
    import json

    from symbiont.errors import ConditionSyntaxError, JobFileError
    from symbiont.exitcodes import ExitCode
    from symbiont.interface.job_args import job_from_args
    from symbiont.language.lexer import Source
    from symbiont.language.lint import lint_rules, unknown_conditions
    from symbiont.namecheck import shared_file_warnings
    from symbiont.planning.reachability import relaxed_reachable

    job = job_from_args(args)
    problem = job.problem
    warnings = lint_rules(problem.rules, problem.difficulties)
    if job.inputs.state is not None:  # load_job requires it
        state = Source.read(job.inputs.state, ConditionSyntaxError, JobFileError)
        warnings += unknown_conditions(problem.rules, problem.state, state, "state")
    as_json = args.format == "json"
    out = sys.stderr if as_json else sys.stdout
    i = job.inputs
    names = shared_file_warnings(problem, i.resources, i.sensors, i.recovery)
    for w in [*map(str, warnings), *names]:  # before a malformed file ends the check
        print(w, file=out)
    read = _read_other_files(job, args.scenario)
    reachable = relaxed_reachable(problem)
    if reachable is False:
        file, line, col = i.goal_place if i.goal_file is None else (str(i.goal_file), 1, 1)
        names.append(
            f"{file}:{line}:{col}: warning: the goal {problem.goal} cannot be reached from the"
            " state, not even with every DELETE list ignored: no planner can find a plan"
        )
        print(names[-1], file=out)
    count = len(warnings) + len(names)
    summary = (
        f"{job.inputs.rules}: {len(problem.rules)} operator rules, {len(problem.state)} state"
        f" conditions, goal {problem.goal}; {count} warning{'' if count == 1 else 's'}"
    )
    if as_json:
        data = {
            "rules": len(problem.rules),
            "state": len(problem.state),
            "goal": str(problem.goal),
            "goal_reachable": reachable,
            "warnings": [
                {"place": str(w.place) if w.place else None, "rule": w.rule, "message": w.message}
                for w in warnings
            ]
            + [{"place": n.split(": warning: ")[0], "rule": None, "message": n} for n in names],
            "files": [{"role": role, "path": path, "what": what} for role, path, what in read],
        }
        sys.stdout.write(json.dumps(data, indent=1) + "\n")
    else:
        print(summary)
        if read:
            print("also read: " + "; ".join(f"{path} ({what})" for _, path, what in read))
        if args.coverage != "none":
            planner = args.planner or job.inputs.planner or "goalstack"
            _print_coverage(job, planner, per_row=args.coverage == "rows")
    return ExitCode.OK


def _read_other_files(job: Job, scenarios: Sequence[Path]) -> list[tuple[str, str, str]]:
    """Read the resources, sensors, recovery and scenario files (the job folder's
    ``scenarios/*.toml`` and ``--scenario``): the first malformed one is bad input."""
    inputs, problem = job.inputs, job.problem
    out: list[tuple[str, str, str]] = []
    if inputs.resources is not None:  # each reader is imported only for a file it reads
        from symbiont.allocation.resources import read_resources

        resources = read_resources(inputs.resources)
        out.append(("resources", str(inputs.resources), _count(len(resources), "resource")))
    if inputs.sensors is not None:
        from symbiont.monitoring.sensors import read_sensor_model

        model = read_sensor_model(inputs.sensors)
        out.append(("sensors", str(inputs.sensors), _count(len(model.sensors), "sensor")))
    if inputs.recovery is not None:
        from symbiont.recovery.fixes import read_plan_fixes

        fixes = read_plan_fixes(inputs.recovery, problem.types, problem.rules)
        out.append(("recovery", str(inputs.recovery), _count(len(fixes), "problem event")))
    from pathlib import Path

    folder = Path(inputs.job_file).parent / "scenarios" if inputs.job_file is not None else None
    found = sorted(folder.glob("*.toml")) if folder is not None and folder.is_dir() else []
    for path in dict.fromkeys([*found, *scenarios]):
        from symbiont.execution.scenario import read_scenario

        scenario = read_scenario(path)
        out.append(("scenario", str(path), _count(len(scenario.faults), "fault")))
    return out


def _count(n: int, what: str) -> str:
    return f"{n} {what}" if n == 1 else f"{n} {what}s"


def _print_coverage(job: Job, planner: str, per_row: bool) -> None:
    """3.2.1: which conditions of the plan's EMT the job's sensor model can check. This is
    information, not a verdict: only a malformed sensors file (bad input) changes the exit."""
    from symbiont.interface import render
    from symbiont.monitoring.coverage import monitoring_coverage
    from symbiont.monitoring.sensors import read_sensor_model
    from symbiont.planners import PLANNERS
    from symbiont.planning.emt import build_emt
    from symbiont.planning.problem import Limits

    if job.inputs.sensors is None:
        print("no sensor model: nothing is monitored")
        return
    model = read_sensor_model(job.inputs.sensors)
    result = PLANNERS[planner].plan(job.problem, Limits())
    if not result.solved:
        print(
            f"monitoring coverage not computed: no plan for {result.goal}"
            f" ({result.planner}): {result.reason}"
        )
        return
    coverage = monitoring_coverage(model, build_emt(result.steps))
    sys.stdout.write(render.coverage_text(coverage, per_row))


def _command_in(argv: Sequence[str]) -> str:
    """The subcommand named in ``argv`` (its first word not an option), or ``""``."""
    return next((a for a in argv if not a.startswith("-")), "")


def main(argv: Sequence[str] | None = None) -> int:
    as_command = argv is None  # the console script's call, ``symbiont ...``
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv[:1] == ["--version"]:  # what argparse's version action does, without a parser
        from symbiont import __version__

        sys.stdout.write(f"symbiont {__version__}\n")
        raise SystemExit(0)
    args = None
    if argv[:1] == ["plan"]:  # a plain ``plan`` line is read without argparse (start-up, issue 9)
        from symbiont.interface.plainargs import plain_plan_args

        args = plain_plan_args(argv)
    if args is None:
        import argparse

        parser = build_parser(_command_in(argv))
        args, extra = parser.parse_known_args(argv)
        if extra:  # the command's own usage, not the top level's
            commands = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
            commands.choices[args.command].error(f"unrecognized arguments: {' '.join(extra)}")
    from symbiont.errors import AllocationRefused, SymbiontError
    from symbiont.exitcodes import ExitCode
    from symbiont.interface.flags import check_flags

    try:
        check_flags(args)
        if args.command == "plan":
            return _plan(args, as_command)
        if args.command == "validate":
            return _validate(args)
        if args.command == "allocate":
            from symbiont.interface.allocate_command import run_allocate

            return run_allocate(args)
        if args.command == "run":
            from symbiont.interface.run_command import run_run

            return run_run(args)
        if args.command == "capabilities":
            from symbiont.interface.capabilities_command import run_capabilities

            return run_capabilities(args)
        if args.command == "log":
            from symbiont.interface.log_command import run_log

            return run_log(args)
        if args.command in ("resume", "runs"):
            from symbiont.interface.resume_command import run_resume, run_runs

            return (run_resume if args.command == "resume" else run_runs)(args)
        if args.command == "schema":
            from symbiont.interface.bus_commands import run_schema

            return run_schema(args)
        if args.command == "serve":
            from symbiont.interface.bus_commands import run_serve

            return run_serve(args)
        from symbiont.interface.pddl_commands import PDDL_COMMANDS

        if args.command in PDDL_COMMANDS:
            return PDDL_COMMANDS[args.command](args)
        return _check(args)
    except AllocationRefused as e:  # a run that could not end: refused, not bad input
        print(f"symbiont: refused: {e}", file=sys.stderr)
        return ExitCode.ABORTED
    except SymbiontError as e:
        print(e, file=sys.stderr)
        # bad input, unless the error says the environment failed (a full disk under the log)
        return ExitCode(getattr(e, "exit_status", ExitCode.BAD_INPUT))
    except BrokenPipeError:  # the reader went away (``| head``): say nothing more to it
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())  # no flush error at exit
        return ExitCode.ENVIRONMENT
    except OSError as e:  # an output that cannot be written, a full disk: not the input's fault
        print(f"{e.filename or 'symbiont'}:1:1: {e.strerror}", file=sys.stderr)
        return ExitCode.ENVIRONMENT
    except ModuleNotFoundError as e:
        print(f"symbiont: the module {e.name} is not installed", file=sys.stderr)
        return ExitCode.ENVIRONMENT
    except KeyboardInterrupt:
        print("symbiont: interrupted", file=sys.stderr)
        return ExitCode.SIGINT


if __name__ == "__main__":
    sys.exit(main())
