"""The PDDL commands of ``symbiont``, thin over ``symbiont.pddl``::

    symbiont export-pddl JOB OUTDIR      (or --rules F --state F --goal 'COND' ... OUTDIR)
    symbiont import-pddl DOMAIN PROBLEM OUTDIR

Each prints one summary line. Bad input is a ``PddlError`` or another ``InputError``, which
``cli.main`` prints as its one ``FILE:LINE:COL`` line with exit status 2.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from pathlib import Path
from typing import TypeVar

from symbiont.interface.job_args import add_job_arguments, job_from_args

Parser = TypeVar("Parser", bound=argparse.ArgumentParser)


def add_export_command(
    subparsers: argparse._SubParsersAction[Parser], arguments: bool = True
) -> None:
    """Add ``export-pddl``; its arguments only if asked (``cli.build_parser``)."""
    export = subparsers.add_parser(
        "export-pddl", help="write a job's ground task as PDDL: domain, problem, names.json"
    )
    if arguments:
        add_job_arguments(export)
        export.add_argument("outdir", type=Path, help="folder for the PDDL files")


def add_import_command(
    subparsers: argparse._SubParsersAction[Parser], arguments: bool = True
) -> None:
    """Add ``import-pddl``; its arguments only if asked (``cli.build_parser``)."""
    imp = subparsers.add_parser("import-pddl", help="write a PDDL domain and problem as a job")
    if arguments:
        imp.add_argument("domain", type=Path, help="PDDL domain file")
        imp.add_argument("problem", type=Path, help="PDDL problem file")
        imp.add_argument("outdir", type=Path, help="folder for the job (job.toml, rules.txt, ...)")


def _export(args: argparse.Namespace) -> int:
    from symbiont.exitcodes import ExitCode
    from symbiont.pddl.export import export_pddl  # the pddl package loads only when needed
    from symbiont.pddl.files import write_pddl

    job = job_from_args(args)
    export = export_pddl(job.problem, job.name)
    domain, problem, names = write_pddl(export, args.outdir)
    n = export.names
    print(
        f"{domain}, {problem}, {names}: {len(n.actions)} ground actions,"
        f" {len(n.predicates)} predicates, {len(n.objects)} objects"
    )
    return ExitCode.OK


def _import(args: argparse.Namespace) -> int:
    from symbiont.exitcodes import ExitCode
    from symbiont.pddl.files import write_job
    from symbiont.pddl.importer import read_pddl

    job = read_pddl(args.domain, args.problem)
    folder = write_job(job, args.outdir)
    print(
        f"{folder / 'job.toml'}: {len(job.rules)} operator rules, {len(job.state)} state"
        f" conditions, goal {job.goal}"
    )
    return ExitCode.OK


PDDL_COMMANDS: dict[str, Callable[[argparse.Namespace], int]] = {
    "export-pddl": _export,
    "import-pddl": _import,
}
"""What ``cli.main`` runs for each PDDL command."""
