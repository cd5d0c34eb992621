"""Benchmark: plan quality of ``search`` against Fast Downward lama-first on the IPC tasks.

Not a test. Each task of ``/work/shared/ipc`` (or ``--ipc DIR``) is imported as a job
(``symbiont.pddl``), planned by ``search`` in-process and by Fast Downward's lama-first on the
job's export, and both plans are validated. The table gives both lengths (a job's plan counts the
``Reach_goal`` step of a conjunctive goal, for both planners alike), their ratio, and the
expansions ``search`` used; ``benchmarks/results/plan_quality.json`` keeps the rows.

    .venv/bin/python benchmarks/plan_quality.py
    .venv/bin/python benchmarks/plan_quality.py --domains gripper blocks
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any

from rich.console import Console
from rich.table import Table

from symbiont.language.terms import ObjectTypes, RuleSet
from symbiont.pddl.fast_downward import FD_PLANNERS
from symbiont.pddl.importer import read_pddl
from symbiont.planning.problem import Limits, PlanningProblem
from symbiont.planning.search import SearchPlanner
from symbiont.planning.validate import validate_plan

from _common import machine, write_results

IPC = Path("/work/shared/ipc")
RESULTS = Path(__file__).resolve().parent / "results" / "plan_quality.json"


def job_of(domain: Path, task: Path) -> PlanningProblem:
    job = read_pddl(domain, task)
    return PlanningProblem(
        RuleSet(job.rules), job.state, job.goal, ObjectTypes.from_pairs(list(job.types))
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ipc", type=Path, default=IPC)
    parser.add_argument("--domains", nargs="*", default=None)
    args = parser.parse_args(argv)
    rows: list[dict[str, Any]] = []
    domains = sorted(d for d in args.ipc.iterdir() if (d / "domain.pddl").is_file())
    for d in domains:
        if args.domains and d.name not in args.domains:
            continue
        for task in sorted(d.glob("task*.pddl")):
            problem = job_of(d / "domain.pddl", task)
            start = time.perf_counter()
            ours = SearchPlanner().plan(problem, Limits(max_iterations=200_000))
            seconds = time.perf_counter() - start
            fd = FD_PLANNERS["fd"].plan(problem, Limits(max_seconds=600))
            row: dict[str, Any] = {
                "task": f"{d.name}/{task.stem}",
                "search": len(ours.steps) if ours.solved else None,
                "search_status": ours.status.value,
                "expansions": ours.iterations,
                "search_seconds": round(seconds, 3),
                "lama_first": len(fd.steps) if fd.solved else None,
            }
            for r in (ours, fd):
                if r.solved and not validate_plan(problem, [s.name for s in r.steps]).ok:
                    print(f"{row['task']}: {r.planner}'s plan does not validate", file=sys.stderr)
                    return 1
            if row["search"] and row["lama_first"]:
                row["ratio"] = round(row["search"] / row["lama_first"], 3)
            rows.append(row)
            print(row, file=sys.stderr)
    table = Table(title="search vs Fast Downward lama-first: plan length (IPC tasks)")
    for col in ("task", "search", "lama-first", "ratio", "expansions"):
        table.add_column(col, justify="left" if col == "task" else "right")
    for r in rows:
        table.add_row(
            r["task"],
            str(r["search"]),
            str(r["lama_first"]),
            f"{r.get('ratio', float('nan')):.2f}",
            str(r["expansions"]),
        )
    Console().print(table)
    write_results(RESULTS, {"machine": machine(), "rows": rows})
    return 0


if __name__ == "__main__":
    sys.exit(main())
