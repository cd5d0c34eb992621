"""``symbiont allocate``: plan a job, then allocate its task tree to the resources::

    symbiont allocate JOB [--policy NAME] [--override ID=RESOURCE ...] [--format text|json]
                          [--planner NAME] [--resources FILE]
                          [--learn FILE] [--no-learning] [--force] [--explore BUDGET] [--seed N]

Prints the allocation table -- subtask, resource, expected time, the alternative's time and
why -- and the expected makespan and handovers; ``--format json`` prints one object. It
uses the capabilities ``symbiont run`` would, learned ones included (``capabilities_command``),
and says which on standard error; with ``--explore`` it shows the exploring allocation of
``run --explore --seed N``, the subtasks given to learn marked.
Exit status as ``symbiont plan``: 1 no plan, 2 bad input (a one-line ``FILE:LINE:COL``
error, or the allocation's constraints in conflict).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar

from symbiont.interface.job_args import (
    add_format_argument,
    add_job_arguments,
    add_planner_argument,
    job_from_args,
    resources_file,
)
from symbiont.planners import PLANNERS

if TYPE_CHECKING:
    from rich.console import OverflowMethod

    from symbiont.allocation.allocator import Allocation
    from symbiont.allocation.resources import Resources
    from symbiont.planning.task_tree import TaskTree

Parser = TypeVar("Parser", bound=argparse.ArgumentParser)


def add_allocate_command(
    subparsers: argparse._SubParsersAction[Parser], arguments: bool = True
) -> None:
    """Add ``allocate``; its arguments (which need the allocation policies) only if asked."""
    p = subparsers.add_parser(
        "allocate", help="plan a job and allocate its subtasks to the human and the robot"
    )
    if not arguments:
        return
    from symbiont.allocation.policies import DEFAULT_POLICY, POLICIES
    from symbiont.interface.capabilities_command import add_learning_arguments, budget

    add_job_arguments(p)
    add_planner_argument(p, "how the plan is found")
    p.add_argument(
        "--policy",
        choices=list(POLICIES),
        default=DEFAULT_POLICY,
        help=f"allocation policy (default {DEFAULT_POLICY})",
    )
    p.add_argument(
        "--override",
        action="append",
        default=[],
        type=_override,
        metavar="ID=RESOURCE",
        help="give subtask ID to RESOURCE whatever the policy says (repeatable)",
    )
    p.add_argument("--resources", type=Path, help="resources file (default: the job's)")
    add_format_argument(p, "the allocation as a table, or one JSON object")
    add_learning_arguments(p)
    p.add_argument(
        "--explore",
        type=budget,
        metavar="BUDGET",
        help="explore as run --explore would: a fraction of the makespan (0.02) or seconds (15s)",
    )
    p.add_argument("--seed", type=int, default=0, help="seed of the exploration's draws")


def _override(text: str) -> tuple[int, str]:
    sid, sep, resource = text.partition("=")
    if not sep or not sid.strip().isdigit() or not resource.strip():
        raise argparse.ArgumentTypeError(f"expected ID=RESOURCE, e.g. 3=human, found {text!r}")
    return int(sid), resource.strip()


def run_allocate(args: argparse.Namespace) -> int:
    import json
    import shutil

    from symbiont.allocation.allocator import allocate
    from symbiont.allocation.learning import Learner
    from symbiont.allocation.resources import read_resources
    from symbiont.errors import AllocationError
    from symbiont.exitcodes import ExitCode
    from symbiont.interface.capabilities_command import open_learned, say_capabilities
    from symbiont.planning.problem import Limits
    from symbiont.planning.task_tree import build_task_tree

    job = job_from_args(args)
    path = resources_file(args, job)
    resources = read_resources(path)
    state = open_learned(args, job, resources, path, write=False)
    learner = state.learner(resources) if state is not None else None
    if learner is not None:
        resources = learner.resources()
    from symbiont.namecheck import shared_file_warnings

    for w in shared_file_warnings(job.problem, resources=path):
        print(w, file=sys.stderr)
    overrides: dict[int, str] = {}
    for sid, resource in args.override:
        if sid in overrides and overrides[sid] != resource:
            raise AllocationError(
                f"override {sid}={resource}: expected one resource for subtask {sid},"
                f" found {overrides[sid]} and {resource}",
                sid,
            )
        overrides[sid] = resource
    result = PLANNERS[args.planner or job.inputs.planner or "goalstack"].plan(job.problem, Limits())
    if not result.solved:
        print(f"symbiont: no plan for {result.goal}: {result.reason}", file=sys.stderr)
        return ExitCode.NO_PLAN
    tree = build_task_tree(job.name, result.steps, job.groupings)
    if args.explore is not None:
        import random

        from symbiont.allocation.exploration import Explorer

        explorer = Explorer(
            learner or Learner(resources), args.explore, random.Random(f"explore:{args.seed}")
        )
        allocation = explorer(tree, args.policy, overrides)
    else:
        allocation = allocate(tree, resources, args.policy, overrides)
    say_capabilities(state, path)
    if args.format == "json":
        print(json.dumps(allocation_json(allocation, tree, resources), indent=1))
    else:
        width = shutil.get_terminal_size().columns if sys.stdout.isatty() else None
        sys.stdout.write(allocation_text(allocation, tree, width))
    return ExitCode.OK


def allocation_json(allocation: Allocation, tree: TaskTree, resources: Resources) -> dict[str, Any]:
    counts = allocation.subtasks_per_resource()
    times = allocation.time_per_resource()
    return {
        "job": tree.job,
        "policy": allocation.policy,
        "resources_file": resources.source,
        "expected_makespan_s": allocation.expected_makespan_s,
        "handovers": allocation.handovers,
        "handover_s": allocation.handover_s,
        "overrides": {str(k): v for k, v in allocation.overrides},
        "resources": {
            name: {"subtasks": counts[name], "expected_s": times[name]}
            for name in allocation.resources
        },
        "assignments": [
            {
                "id": a.subtask_id,
                "subtask": a.subtask_name,
                "resource": a.resource,
                "expected_s": a.expected_s,
                "spread_s": a.spread_s,
                "p_success": a.p_success,
                "start_s": a.start_s,
                "finish_s": a.finish_s,
                "alternative": a.alternative,
                "alternative_s": a.alternative_s,
                "reason": a.reason,
                "learning": a.learning,
            }
            for a in allocation.assignments
        ],
    }


def allocation_text(allocation: Allocation, tree: TaskTree, width: int | None = None) -> str:
    """The allocation table and its summary; ``width`` folds long cells (a terminal's width),
    ``None`` keeps one line per subtask, for pipes and files."""
    import io

    from rich import box  # rich loads only for what it draws
    from rich.console import Console
    from rich.table import Table

    table = Table(
        title=f"{tree.job}: allocation by {allocation.policy}",
        box=box.SIMPLE_HEAD,
        title_justify="left",
    )
    fold: OverflowMethod = "fold" if width is not None else "ignore"
    table.add_column("#", justify="right")
    table.add_column("subtask", overflow=fold, no_wrap=width is None)
    table.add_column("resource")
    table.add_column("expected s", justify="right")
    table.add_column("finish s", justify="right")
    table.add_column("alternative", justify="right")
    table.add_column("why", overflow=fold, no_wrap=width is None)
    for a in allocation.assignments:
        alternative = "-" if a.alternative is None else f"{a.alternative} {a.alternative_s:.1f}"
        table.add_row(
            str(a.subtask_id),
            a.subtask_name,
            a.resource,
            f"{a.expected_s:.1f}",
            f"{a.finish_s:.1f}",
            alternative,
            a.reason,
        )
    buffer = io.StringIO()
    console = Console(
        file=buffer, width=width or 10_000, color_system=None, highlight=False, emoji=False
    )
    console.print(table, markup=False)
    lines = [line.rstrip() for line in buffer.getvalue().splitlines()]
    makespan = allocation.expected_makespan_s
    minutes, seconds = divmod(round(makespan), 60)
    lines.append(
        f"expected makespan {makespan:.1f} s ({minutes} min {seconds} s) on the one arm;"
        f" {allocation.handovers} handovers of {allocation.handover_s:g} s"
    )
    counts = allocation.subtasks_per_resource()
    times = allocation.time_per_resource()
    lines += [
        f"  {name}: {counts[name]} subtasks, {times[name]:.1f} s" for name in allocation.resources
    ]
    return "\n".join(lines) + "\n"
