"""Capability learning on the command line (3.1): the flags ``run``, ``allocate`` and
``capabilities`` share, and ``symbiont capabilities JOB``::

    symbiont capabilities JOB [--learn FILE] [--no-learning] [--force] [--resources FILE]
                              [--format text|json]

A job learns when its ``job.toml`` names a learned file (``learned = "learned.toml"``) or the
command says ``--learn FILE``; ``--no-learning`` overrides both. Every command that uses
capabilities says which on standard error: the resources file alone, or the learned file
with how many observations from how many runs since when. ``capabilities`` prints, per
resource and action, the resources file's figures beside the posterior's with their 95 %
credible intervals and the evidence. Exit 0; 2 on bad input (a learned file learned against
a resources file that has changed since, without ``--force``, is bad input).
"""

from __future__ import annotations

import argparse
import io
import json
import sys
from pathlib import Path
from typing import TYPE_CHECKING, TypeVar

from symbiont.interface.job_args import (
    add_format_argument,
    add_job_arguments,
    job_from_args,
    resources_file,
)

if TYPE_CHECKING:
    from symbiont.allocation.learning import Learner
    from symbiont.allocation.learning_store import LearningState
    from symbiont.allocation.resources import Resources
    from symbiont.job import Job

Parser = TypeVar("Parser", bound=argparse.ArgumentParser)


def add_learning_arguments(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("capability learning (3.1)")
    g.add_argument(
        "--learn",
        type=Path,
        metavar="FILE",
        help="learn the resources' capabilities across runs in FILE (a TOML summary) and its"
        " observation log beside it (default: the job's learned file, if job.toml names one)",
    )
    g.add_argument(
        "--no-learning",
        action="store_true",
        help="neither use nor update learned capabilities, whatever the job says",
    )
    g.add_argument(
        "--force",
        action="store_true",
        help="use what was learned although the resources file changed since: the observations"
        " are folded over its new figures",
    )


def learned_file(args: argparse.Namespace, job: Job) -> Path | None:
    """The learned file the flags and the job name, or ``None``: not learning."""
    if args.no_learning:
        return None
    learn: Path | None = args.learn
    if learn is None and job.inputs.learned is not None:
        return Path(job.inputs.learned)
    return learn


def open_learned(
    args: argparse.Namespace,
    job: Job,
    resources: Resources,
    resources_file: Path,
    write: bool,
) -> LearningState | None:
    """The learning state the flags and the job say (``None``: not learning); ``write``
    starts a log that does not exist yet (a run)."""
    path = learned_file(args, job)
    if path is None:
        return None
    from symbiont.allocation.learning_store import open_learning

    return open_learning(path, resources, resources_file, force=args.force, write=write)


def say_capabilities(state: LearningState | None, resources_file: Path) -> None:
    """Say on standard error which capabilities are used, once every input has loaded."""
    if state is None:
        print(f"capabilities: {resources_file} (not learning)", file=sys.stderr)
        return
    for warning in state.warnings:
        print(f"symbiont: warning: {warning}", file=sys.stderr)
    if state.skipped:
        print(
            f"symbiont: warning: {state.skipped} observations of resources {resources_file} no"
            " longer has were left out",
            file=sys.stderr,
        )
    print(state.describe(), file=sys.stderr)


def budget(text: str) -> object:
    """``--explore``'s argument: an ``exploration.Budget``."""
    from symbiont.allocation.exploration import parse_budget
    from symbiont.errors import CapabilityError

    try:
        return parse_budget(text)
    except CapabilityError as e:
        raise argparse.ArgumentTypeError(str(e)) from None


def add_capabilities_command(
    subparsers: argparse._SubParsersAction[Parser], arguments: bool = True
) -> None:
    p = subparsers.add_parser(
        "capabilities",
        help="the resources' capability parameters: the resources file's and what was learned",
    )
    if not arguments:
        return
    add_job_arguments(p)
    p.add_argument("--resources", type=Path, help="resources file (default: the job's)")
    add_learning_arguments(p)
    add_format_argument(p, "the capabilities as a table, or one JSON object")


def run_capabilities(args: argparse.Namespace) -> int:
    from symbiont.allocation.learning import Learner
    from symbiont.allocation.learning_summary import capabilities_json
    from symbiont.allocation.resources import read_resources
    from symbiont.exitcodes import ExitCode

    job = job_from_args(args)
    path = resources_file(args, job)
    resources = read_resources(path)
    state = open_learned(args, job, resources, path, write=False)
    learner = state.learner(resources) if state is not None else Learner(resources)
    say_capabilities(state, path)
    if args.format == "json":
        print(json.dumps(capabilities_json(state, learner), indent=1))
    else:
        sys.stdout.write(capabilities_text(learner))
    return ExitCode.OK


def capabilities_text(learner: Learner) -> str:
    """One row per resource and action: the prior, the posterior and the evidence."""
    from rich import box
    from rich.console import Console
    from rich.table import Table

    from symbiont.allocation.learning_summary import capability_rows

    table = Table(box=box.SIMPLE_HEAD, title_justify="left")
    for column, right in (
        ("resource", False),
        ("action", False),
        ("prior mean s", True),
        ("spread", True),
        ("p", True),
        ("learned mean s [95 %]", True),
        ("spread", True),
        ("p [95 %]", True),
        ("obs", True),
        ("attempts", True),
    ):
        table.add_column(column, justify="right" if right else "left", no_wrap=True)
    for row in capability_rows(learner):
        q, p = row.prior, row.posterior
        if row.observed:
            m_low, m_high = p.duration.interval()
            p_low, p_high = p.success.interval()
            learned = (
                f"{p.mean_s:.2f} [{m_low:.2f}, {m_high:.2f}]",
                f"{p.spread_s:.2f}",
                f"{p.p_success:.3f} [{p_low:.3f}, {p_high:.3f}]",
                str(p.observations),
                f"{p.attempts:.1f}",
            )
        else:
            learned = ("-", "-", "-", "0", "0")
        table.add_row(
            row.resource,
            row.action,
            f"{q.mean_s:.2f}",
            f"{q.spread_s:.2f}",
            f"{q.p_success:.3f}",
            *learned,
        )
    buffer = io.StringIO()
    console = Console(file=buffer, width=10_000, color_system=None, highlight=False, emoji=False)
    console.print(table, markup=False)
    lines = [line.rstrip() for line in buffer.getvalue().splitlines()]
    n = len(learner.observations)
    lines.append(
        f"{n} observation{'s' if n != 1 else ''}; prior: the resources file's figures at"
        f" {learner.prior_strength:g} attempts; '-': not observed, still the prior"
    )
    return "\n".join(lines).lstrip("\n") + "\n"
