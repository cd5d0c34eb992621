"""The EMT's size and time against plan length: ``symbiont plan --format json`` on Cranfield-N.

For each N (default 200 and 2,000 parts; the jobs come from ``cranfield_n.py``) it

1. plans the job once in process (goal-stack planner) and times, over repeats, building the
   EMT and writing the JSON of ``plan --format json`` -- with the continuing conditions once
   each as ``continuing_spans`` (the default) and per row as ``--emt-rows`` does -- and counts
   the bytes and the condition strings of each;
2. runs ``symbiont plan JOB --format json -o FILE`` as a whole process, median of repeats;
3. prints a table with each figure's ratio to the smallest N, and writes
   ``benchmarks/results/emt_scaling.json``.

The target (issue 9): at N = 2,000 at most 12x the N = 200 figures (10x the steps).

    .venv/bin/python benchmarks/emt_scaling.py [--sizes 200 2000] [--repeats 5] [--quick]
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from symbiont.interface.render import plan_json
from symbiont.job import load_job, read_job_file
from symbiont.planning.emt import build_emt
from symbiont.planning.goalstack import GoalStackPlanner
from symbiont.planning.task_tree import build_task_tree

import cranfield_n
from _common import ROOT, machine, measure, write_results

OUTPUT = ROOT / "benchmarks" / "results" / "emt_scaling.json"
SYMBIONT = [sys.executable, "-m", "symbiont"]


def _whole_process(job: Path, repeats: int, out: Path) -> float:
    cmd = [*SYMBIONT, "plan", str(job), "--format", "json", "-o", str(out)]
    samples = []
    for _ in range(repeats):
        start = time.perf_counter()
        subprocess.run(cmd, check=True, cwd=ROOT)
        samples.append(time.perf_counter() - start)
    return statistics.median(samples) * 1e3


def bench(n: int, repeats: int, work: Path, whole: bool, rows_too: bool) -> dict[str, Any]:
    folder = cranfield_n.write_job(work / f"cranfield-{n}", n)
    job = load_job(read_job_file(folder))
    result = GoalStackPlanner().plan(job.problem)
    if not result.solved:
        raise SystemExit(f"Cranfield-{n}: no plan: {result.reason}")
    tree = build_task_tree(job.name, result.steps, job.groupings)
    row: dict[str, Any] = {"n": n, "steps": len(result.steps)}
    for label, rows in (("spans", False), ("rows", True))[: 2 if rows_too else 1]:
        texts: list[str] = []

        def emit(rows: bool = rows, texts: list[str] = texts) -> None:
            emt = build_emt(result.steps)
            texts[:] = [json.dumps(plan_json(result, emt, tree, rows), indent=1)]

        ms = statistics.median(measure(emit, repeats)) * 1e3
        data = json.loads(texts[0])
        strings = sum(len(r.get("continuing", ())) for r in data["emt"])
        strings += len(data["continuing_spans"])
        row[label] = {"ms": ms, "bytes": len(texts[0]) + 1, "continuing_strings": strings}
    if whole:
        row["whole_process_ms"] = _whole_process(folder, repeats, work / f"plan-{n}.json")
    return row


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="*", default=[200, 2000])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--quick", action="store_true", help="3 repeats, no whole-process runs")
    ap.add_argument("--no-rows", action="store_true", help="leave out --emt-rows (quadratic)")
    ap.add_argument("--output", type=Path, default=OUTPUT)
    args = ap.parse_args(argv)
    repeats = 3 if args.quick else args.repeats
    with tempfile.TemporaryDirectory() as tmp:
        rows = [bench(n, repeats, Path(tmp), not args.quick, not args.no_rows) for n in args.sizes]
    base = rows[0]
    print("EMT JSON (plan --format json) on Cranfield-N; ratios to the first N")
    head = f"{'N':>6} {'steps':>6}  {'spans ms':>9} {'×':>5} {'spans MB':>9} {'×':>5}"
    head += f"  {'rows ms':>9} {'×':>6} {'rows MB':>9} {'×':>6}  {'process ms':>10} {'×':>5}"
    print(head)
    for r in rows:
        cells = [f"{r['n']:>6} {r['steps']:>6}"]
        for label, w in (("spans", 5), ("rows", 6)):
            if label not in r:
                cells.append(" " * 34)
                continue
            ms, mb = r[label]["ms"], r[label]["bytes"] / 1e6
            cells.append(
                f"{ms:>9.1f} {ms / base[label]['ms']:>{w}.1f} {mb:>9.2f}"
                f" {r[label]['bytes'] / base[label]['bytes']:>{w}.1f}"
            )
        if "whole_process_ms" in r:
            p = r["whole_process_ms"]
            cells.append(f"{p:>10.0f} {p / base['whole_process_ms']:>5.1f}")
        print("  ".join(cells))
    m = machine()
    write_results(args.output, {"date": m["date"], "machine": m, "repeats": repeats, "rows": rows})
    print(f"wrote {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
