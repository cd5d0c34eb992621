"""What every job command shares: the job arguments and the job they name.

    JOB                          a job folder, or its job.toml
    --rules --state --goal --goal-file --types --difficulties
                                 each overrides the job folder's input of that name (2.2)

The command modules (``plan``, ``check``, ``allocate``, ``run``, the PDDL commands) and the
human interfaces (the terminal, the web page) take these from here; none of them imports
``cli``, which only puts the commands together.
"""

from __future__ import annotations

from symbiont.paths import file_path

TYPE_CHECKING = False  # not typing's: ``symbiont plan`` does not import typing (issue 9)
if TYPE_CHECKING:
    import argparse
    from pathlib import Path

    from symbiont.job import Job


def add_job_arguments(p: argparse.ArgumentParser) -> None:
    """The job folder and the flags that override its inputs (2.2.1-2.2.5), each a path as
    text (``symbiont.paths``: no ``pathlib`` on the plan path, issue 9)."""
    p.add_argument("job", nargs="?", type=file_path, help="job folder (or its job.toml)")
    p.add_argument("--rules", type=file_path, help="action operator rules (2.2.1)")
    p.add_argument("--state", type=file_path, help="environmental state (2.2.3)")
    p.add_argument("--goal", help="goal condition, e.g. 'Assembled(Benchmark)' (2.2.2)")
    p.add_argument("--goal-file", type=file_path, help="file holding the goal condition")
    p.add_argument(
        "--types", type=file_path, help="object types, one 'OBJECT TYPE' per line (2.2.4)"
    )
    p.add_argument("--difficulties", type=file_path, help="difficult condition names (2.2.5)")


def job_from_args(args: argparse.Namespace) -> Job:
    """The job the arguments name: the folder's inputs with the flags' overrides, loaded."""
    from symbiont.job import JobInputs, load_job, override, read_job_file

    inputs = read_job_file(args.job) if args.job else JobInputs()
    inputs = override(
        inputs,
        rules=args.rules,
        state=args.state,
        goal=args.goal,
        goal_file=args.goal_file,
        types=args.types,
        difficulties=args.difficulties,
    )
    return load_job(inputs)


def resources_file(args: argparse.Namespace, job: Job) -> Path:
    """The resources file: ``--resources``, else the job's; with neither, bad input placed at
    the job.toml that does not name one (or at ``--resources`` without a job folder)."""
    from pathlib import Path

    from symbiont.errors import JobFileError
    from symbiont.paths import is_dir, joined

    if getattr(args, "resources", None) is not None:
        return Path(args.resources)
    if job.inputs.resources is not None:
        return Path(job.inputs.resources)
    if args.job is not None:
        where = joined(args.job, "job.toml") if is_dir(args.job) else args.job
        message = 'expected resources = "FILE" naming the resources file, found none'
        raise JobFileError(str(where), 1, 1, message)
    raise JobFileError("--resources", 1, 1, "expected a resources file, found none")


def add_planner_argument(p: argparse.ArgumentParser, what: str) -> None:
    """``--planner``, one of the registry's (``symbiont.planners``); ``what`` is its help,
    and the default is the job's ``planner = ...``, else goalstack."""
    from symbiont.planners import PLANNERS

    p.add_argument(
        "--planner",
        choices=sorted(PLANNERS),
        default=None,
        help=f"{what} (default: the job's planner = ..., else goalstack)",
    )


def add_format_argument(p: argparse.ArgumentParser, what: str) -> None:
    """``--format text|json``; ``what`` says what each gives."""
    p.add_argument("--format", choices=("text", "json"), default="text", help=what)
