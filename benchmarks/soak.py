"""Benchmark: the fault soak of issue 5 -- outcome counts over seeded random fault scenarios.

Not a timing benchmark so much as a robustness census. Runs the Cranfield assembly
(``examples/cranfield``) N times in the simulated cell with the Automated Monitor, each run
with its own seed and random faults (``symbiont.execution.soak``: drops, missed grasps, slow
resources, stuck sensors; scripted answers of the human), and prints how the runs ended,
what faults happened, what the Monitor found and how long runs took. Writes
``benchmarks/results/soak.json``. Exit status 1 if any run broke the soak's promise (an
exception, no reason for a stop, a model that disagrees with the cell, an unverified
success without a sensor set aside).

    .venv/bin/python benchmarks/soak.py [--runs 500] [--seed 2026]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

from rich.console import Console
from rich.progress import Progress
from rich.table import Table

from symbiont.allocation.resources import read_resources
from symbiont.execution.run import Monitoring
from symbiont.execution.soak import SoakRun, soak
from symbiont.job import load_job, read_job_file
from symbiont.monitoring.sensors import read_sensor_model
from symbiont.recovery.fixes import read_plan_fixes

from _common import machine, write_results

ROOT = Path(__file__).resolve().parent.parent
CRANFIELD = ROOT / "examples" / "cranfield"
DEFAULT_OUTPUT = ROOT / "benchmarks" / "results" / "soak.json"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--runs", type=int, default=500)
    p.add_argument("--seed", type=int, default=2026)
    p.add_argument("--output", type=Path, default=DEFAULT_OUTPUT)
    args = p.parse_args(argv)
    console = Console()
    job = load_job(read_job_file(CRANFIELD))
    assert job.inputs.resources is not None
    resources = read_resources(job.inputs.resources)
    model = read_sensor_model(CRANFIELD / "sensors.toml")
    fixes = read_plan_fixes(CRANFIELD / "recovery.toml", job.problem.types, job.problem.rules)
    start = time.perf_counter()
    with Progress(console=console, transient=True) as progress:
        task = progress.add_task("soak", total=args.runs)

        def advance(run: SoakRun) -> None:
            progress.advance(task)

        report = soak(
            job, resources, Monitoring(model, fixes), runs=args.runs, seed=args.seed,
            progress=advance,
        )  # fmt: skip
    wall = time.perf_counter() - start

    outcomes = Table(title=f"Fault soak: {args.runs} seeded runs of the Cranfield assembly")
    outcomes.add_column("outcome")
    outcomes.add_column("runs", justify="right")
    for outcome, n in report.counts().most_common():
        outcomes.add_row(outcome, str(n))
    console.print(outcomes)
    found = Table(title="Faults injected and what the Monitor found")
    found.add_column("faults (kind)")
    found.add_column("n", justify="right")
    found.add_column("incidents (check)")
    found.add_column("n", justify="right")
    faults = report.fault_counts().most_common()
    incidents = report.incident_counts().most_common()
    for k in range(max(len(faults), len(incidents))):
        f = faults[k] if k < len(faults) else ("", "")
        i = incidents[k] if k < len(incidents) else ("", "")
        found.add_row(f[0], str(f[1]), i[0], str(i[1]))
    console.print(found)
    seconds = [r.seconds for r in report.runs]
    console.print(
        f"wall {wall:.1f} s; per run median {statistics.median(seconds) * 1000:.0f} ms,"
        f" max {max(seconds) * 1000:.0f} ms"
    )
    for r in report.problems:
        console.print(f"[red]run {r.index}: {r.problem}[/red]")

    write_results(
        args.output,
        {
            "benchmark": "soak",
            "machine": machine(),
            "runs": args.runs,
            "seed": args.seed,
            "outcomes": dict(report.counts()),
            "faults": dict(report.fault_counts()),
            "incidents": dict(report.incident_counts()),
            "wall_s": wall,
            "run_s": {"median": statistics.median(seconds), "max": max(seconds)},
            "problems": [{"run": r.index, "problem": r.problem} for r in report.problems],
        },
    )
    console.print(f"wrote {args.output}")
    return 1 if report.problems else 0


if __name__ == "__main__":
    sys.exit(main())
