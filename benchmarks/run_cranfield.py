"""A whole simulated Cranfield run, in virtual time: plan + allocate + execute + event log.

    .venv/bin/python benchmarks/run_cranfield.py [--repeats 30]

Prints the median and fastest wall time of ``symbiont.execution.run.run_job`` (the event log
written to a temporary folder), one seed a run after one warm-up run, the garbage collector on
as in a real run, and writes ``benchmarks/results/run_cranfield.json``.
Target (issue 4): under 0.5 s.
"""

from __future__ import annotations

import argparse
import itertools
import statistics
import sys
import tempfile
from pathlib import Path

from symbiont.allocation.resources import read_resources
from symbiont.execution.run import RunSummary, run_job
from symbiont.job import load_job, read_job_file

from _common import machine, measure, write_results

HERE = Path(__file__).resolve().parent
JOB = HERE.parent / "examples" / "cranfield"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=30)
    ap.add_argument("--output", type=Path, default=HERE / "results" / "run_cranfield.json")
    args = ap.parse_args()
    summaries: list[RunSummary] = []
    with tempfile.TemporaryDirectory() as tmp:
        seeds = itertools.count()  # seed 0 is the warm-up, the timed runs are seeds 1 to R

        def run() -> None:
            job = load_job(read_job_file(JOB))
            if job.inputs.resources is None:
                raise SystemExit(f"{JOB}/job.toml names no resources file")
            resources = read_resources(job.inputs.resources)
            seed = next(seeds)
            summary = run_job(job, resources, seed=seed, runs=Path(tmp))
            if not summary.completed:
                raise SystemExit(f"run {seed} did not complete: {summary.reason}")
            summaries.append(summary)

        # the collector stays on, as in a real run
        times = measure(run, args.repeats, keep_gc=True)
    summary = summaries[-1]
    median, fastest = statistics.median(times), min(times)
    print(
        f"Cranfield, parse + plan + allocate + execute + log, {args.repeats} seeds:"
        f" median {median * 1000:.1f} ms, fastest {fastest * 1000:.1f} ms"
        f" ({len(summary.bars)} subtasks, {summary.messages} messages per run);"
        f" target < 500 ms: {'met' if median < 0.5 else 'NOT met'}"
    )
    m = machine()
    write_results(
        args.output,
        {
            "date": m["date"],
            "python": m["python"],
            "platform": m["platform"],
            "machine": m,
            "repeats": args.repeats,
            "median_s": median,
            "fastest_s": fastest,
            "subtasks": len(summary.bars),
            "messages": summary.messages,
        },
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
