"""A whole simulated Cranfield run, in virtual time: plan + allocate + execute + event log.

    .venv/bin/python benchmarks/run_cranfield.py [--repeats 30]

Prints the median and fastest wall time of ``symbiont.execution.run.run_job`` (the event log
written to a temporary folder) and writes ``benchmarks/results/run_cranfield.json``.
Target (issue 4): under 0.5 s.
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import sys
import tempfile
import time
from datetime import UTC, datetime
from pathlib import Path

from symbiont.allocation.resources import read_resources
from symbiont.execution.run import run_job
from symbiont.job import load_job, read_job_file

HERE = Path(__file__).resolve().parent
JOB = HERE.parent / "examples" / "cranfield"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=30)
    ap.add_argument("--output", type=Path, default=HERE / "results" / "run_cranfield.json")
    args = ap.parse_args()
    times = []
    summary = None
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(args.repeats):
            start = time.perf_counter()
            job = load_job(read_job_file(JOB))
            assert job.inputs.resources is not None
            resources = read_resources(job.inputs.resources)
            summary = run_job(job, resources, seed=i, runs=Path(tmp))
            times.append(time.perf_counter() - start)
            if not summary.completed:
                print(f"run {i} did not complete: {summary.reason}", file=sys.stderr)
                return 1
    assert summary is not None
    median, fastest = statistics.median(times), min(times)
    print(
        f"Cranfield, parse + plan + allocate + execute + log, {args.repeats} seeds:"
        f" median {median * 1000:.1f} ms, fastest {fastest * 1000:.1f} ms"
        f" ({len(summary.bars)} subtasks, {summary.messages} messages per run);"
        f" target < 500 ms: {'met' if median < 0.5 else 'NOT met'}"
    )
    args.output.parent.mkdir(parents=True, exist_ok=True)
    args.output.write_text(
        json.dumps(
            {
                "date": datetime.now(UTC).isoformat(timespec="seconds"),
                "python": platform.python_version(),
                "platform": platform.platform(),
                "repeats": args.repeats,
                "median_s": median,
                "fastest_s": fastest,
                "subtasks": len(summary.bars),
                "messages": summary.messages,
            },
            indent=1,
        )
        + "\n"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
