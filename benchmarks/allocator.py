"""Benchmark: the Dynamic Task Allocator on task trees of 10^2 to 10^5 subtasks.

Not a test. It plans the Cranfield assembly once (``examples/cranfield``: 119 steps, 85
subtasks with Find + Move_Arm grouped), then builds synthetic task trees of N subtasks by
repeating those 85 subtasks -- real ``PlanStep`` values, renumbered -- and times, for every
policy, ``allocate(tree, resources, policy)`` with the Cranfield resources (human and robot,
a 4 s handover), plus one ``reallocate`` from the middle of the tree (min-time-handover).
The allocator's work is linear in N (a DP over subtasks x resources), so the time per
subtask should stay flat.

Each figure is the median of R timed runs (``time.perf_counter``) after one warm-up run,
the garbage collector collected before and disabled during each run (``--keep-gc`` to
leave it on). It prints a table and writes ``benchmarks/results/allocator.json``.

    .venv/bin/python benchmarks/allocator.py                      # N = 100 1000 10000 100000
    .venv/bin/python benchmarks/allocator.py --sizes 100 1000 --repeats 21
"""

from __future__ import annotations

import argparse
import functools
import statistics
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from rich.console import Console
from rich.table import Table

from symbiont.allocation.allocator import Allocation, allocate, reallocate
from symbiont.allocation.policies import POLICIES
from symbiont.allocation.resources import Resources, read_resources
from symbiont.job import load_job, read_job_file
from symbiont.planning.goalstack import GoalStackPlanner
from symbiont.planning.task_tree import Subtask, TaskTree, build_task_tree

from _common import machine, measure, stats, write_results

ROOT = Path(__file__).resolve().parent.parent
EXAMPLE = ROOT / "examples" / "cranfield"
DEFAULT_OUTPUT = ROOT / "benchmarks" / "results" / "allocator.json"
DEFAULT_SIZES = (100, 1_000, 10_000, 100_000)
REALLOCATE = "reallocate (half)"


def cranfield_tree() -> tuple[TaskTree, Resources]:
    job = load_job(read_job_file(EXAMPLE))
    result = GoalStackPlanner().plan(job.problem)
    if not result.solved:
        raise SystemExit(f"the Cranfield job did not plan: {result.reason}")
    tree = build_task_tree(job.name, result.steps, job.groupings)
    if job.inputs.resources is None:
        raise SystemExit("examples/cranfield/job.toml names no resources file")
    return tree, read_resources(job.inputs.resources)


def synthetic_tree(base: TaskTree, n: int) -> TaskTree:
    """``n`` subtasks: the base tree's subtasks over and over, renumbered."""
    subtasks = []
    step = 1
    for i in range(n):
        elements = base.subtasks[i % len(base.subtasks)].elements
        subtasks.append(Subtask(i + 1, step, elements))
        step += len(elements)
    return TaskTree(f"{base.job} x {n / len(base.subtasks):.1f}", tuple(subtasks))


def default_repeats(n: int) -> int:
    return max(5, min(51, 200_000 // n))


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=list(DEFAULT_SIZES))
    parser.add_argument("--repeats", type=int, help="timed runs per size (default: by size)")
    parser.add_argument("--keep-gc", action="store_true", help="leave the collector on")
    parser.add_argument("--output", type=Path, default=DEFAULT_OUTPUT)
    parser.add_argument("--no-output", action="store_true")
    args = parser.parse_args(argv)

    base, resources = cranfield_tree()
    operations: list[str] = [*POLICIES, REALLOCATE]
    rows: list[dict[str, Any]] = []
    for n in args.sizes:
        tree = synthetic_tree(base, n)
        repeats = args.repeats or default_repeats(n)
        planned: Allocation = allocate(tree, resources, "min-time-handover")
        if len(planned.assignments) != n:
            raise SystemExit(f"expected {n} assignments, found {len(planned.assignments)}")
        middle = n // 2 + 1
        holder = planned.assignment(middle).resource
        for op in operations:
            if op == REALLOCATE:
                subtasks = n - middle + 1
                run = functools.partial(
                    reallocate, planned, tree, resources, middle, "human", holder
                )
            else:
                subtasks = n
                run = functools.partial(allocate, tree, resources, op)
            samples = measure(run, repeats, args.keep_gc)
            median = statistics.median(samples)
            result = run()
            rows.append(
                {
                    "n": n,
                    "operation": op,
                    "subtasks_allocated": subtasks,
                    **stats(samples),
                    "us_per_subtask": median * 1e6 / subtasks,
                    "expected_makespan_s": result.expected_makespan_s,
                    "handovers": result.handovers,
                    "samples_ms": [s * 1e3 for s in samples],
                }
            )

    first_n = args.sizes[0]
    reference = {r["operation"]: r["us_per_subtask"] for r in rows if r["n"] == first_n}
    table = Table(title=f"Dynamic Task Allocator, Cranfield resources ({len(resources)} resources)")
    for name in (
        "N",
        "operation",
        "repeats",
        "median ms",
        "min ms",
        "µs/subtask",
        f"÷ N={first_n}",
    ):
        table.add_column(name, justify="left" if name == "operation" else "right")
    for r in rows:
        ratio = r["us_per_subtask"] / reference[r["operation"]]
        table.add_row(
            str(r["n"]),
            r["operation"],
            str(r["repeats"]),
            f"{r['median_ms']:.3f}",
            f"{r['min_ms']:.3f}",
            f"{r['us_per_subtask']:.2f}",
            f"{ratio:.2f}×",
        )
    Console(highlight=False, width=120).print(table)

    if not args.no_output:
        out = {
            "benchmark": "allocator",
            "workload": (
                "allocate(tree, Cranfield resources, policy) on the Cranfield task tree's 85"
                " subtasks repeated to N; reallocate from subtask N//2+1 to the human"
            ),
            "settings": {
                "timer": "time.perf_counter",
                "keep_gc": args.keep_gc,
                "warmup_runs": 1,
                "statistic": "median",
            },
            "resources": list(resources.names),
            "handover_s": resources.handover_s,
            "machine": machine(),
            "results": rows,
        }
        write_results(args.output, out)
        print(f"wrote {args.output}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
