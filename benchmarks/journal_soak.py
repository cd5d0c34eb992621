"""The crash soak of issue 12: 200 random kill points, each resumed, each checked.

Not a timing benchmark: a robustness census. Runs the Cranfield job to the end twice --
fault-free and with ``examples/cranfield/scenarios/drop-lever.toml`` -- then, for each of
``--points`` kill points drawn at random (seeded) over both runs' journals, resumes the
journal a SIGKILL after that message leaves, beside the checkpoint file it leaves
(``symbiont.execution.crash_points``), through ``symbiont resume`` in process, and checks
the end: the job completed, the same world model
as the uninterrupted run, every subtask completed exactly once, the journal read whole.
Every ``--every``-th point is a real process killed by ``SYMBIONT_CRASH_AFTER_MESSAGE`` and
resumed by another process. Prints the census and writes
``benchmarks/results/journal_soak.json``; exit status 1 if any point broke a promise.

    .venv/bin/python benchmarks/journal_soak.py [--points 200] [--seed 12] [--every 20]
"""

from __future__ import annotations

import argparse
import collections
import contextlib
import io
import os
import random
import subprocess
import sys
import tempfile
from pathlib import Path

from rich.console import Console

from symbiont.bus.log import CRASH_ENV, read_events
from symbiont.bus.messages import RunResumed
from symbiont.execution.checkpoint import KEEP_ENV
from symbiont.execution.crash_points import Finished, killed_at, problems
from symbiont.interface.cli import main as symbiont

from _common import machine, write_results

ROOT = Path(__file__).resolve().parent.parent
CRANFIELD = ROOT / "examples" / "cranfield"
SCENARIOS = {"fault-free": None, "drop-lever": CRANFIELD / "scenarios" / "drop-lever.toml"}


def run_argv(runs: Path, scenario: Path | None) -> list[str]:
    argv = ["run", str(CRANFIELD), "--approve", "--no-learning", "--runs", str(runs)]
    return argv + (["--scenario", str(scenario)] if scenario else [])


def quiet(argv: list[str], out: io.StringIO | None = None) -> int:
    stdout = out if out is not None else io.StringIO()
    with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(io.StringIO()):
        return symbiont(argv)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=200)
    ap.add_argument("--seed", type=int, default=12)
    ap.add_argument("--every", type=int, default=20, help="every N-th point a real process")
    ap.add_argument("--output", type=Path, default=ROOT / "benchmarks/results/journal_soak.json")
    args = ap.parse_args()
    console = Console(highlight=False)
    rng = random.Random(args.seed)
    failures: list[str] = []
    findings: collections.Counter[str] = collections.Counter()
    checkpointed = 0
    with tempfile.TemporaryDirectory() as name:
        tmp = Path(name)
        whole: dict[str, Finished] = {}
        os.environ[KEEP_ENV] = "1"  # so that a kill at k is left the checkpoint it had then
        for label, scenario in SCENARIOS.items():
            assert quiet(run_argv(tmp / label, scenario)) == 0
            (log,) = (tmp / label).glob("*.jsonl")
            whole[label] = Finished.of(log)
        del os.environ[KEEP_ENV]
        for i in range(args.points):
            label = rng.choice(sorted(SCENARIOS))
            run = whole[label]
            k = rng.randrange(2, len(run.lines))
            folder = tmp / f"p{i}"
            real = args.every > 0 and i % args.every == args.every - 1
            if real:
                folder.mkdir()
                env = {**os.environ, CRASH_ENV: str(k)}
                command = [sys.executable, "-m", "symbiont.interface.cli"]
                killed = subprocess.run(
                    [*command, *run_argv(folder, SCENARIOS[label])], env=env, capture_output=True
                )
                (log,) = folder.glob("*.jsonl")
                if killed.returncode != -9 or len(log.read_bytes().splitlines()) != k:
                    failures.append(f"{label} k={k}: the kill left {killed.returncode}")
                    continue
                resumed = subprocess.run(
                    [*command, "resume", str(log)], capture_output=True, text=True
                )
                rc, said = resumed.returncode, resumed.stdout
            else:
                log = killed_at(run, k, folder)
                out = io.StringIO()
                rc, said = quiet(["resume", str(log)], out), out.getvalue()
            checkpointed += "from checkpoint" in said
            found = problems(log, run) if rc == 0 else [f"resume exited {rc}"]
            failures += [f"{label} k={k}{' (process)' if real else ''}: {p}" for p in found]
            if not found:
                findings.update(
                    m.finding or "none in flight"
                    for m in read_events(log)
                    if isinstance(m, RunResumed)
                )
    console.print(
        f"{args.points} kill points (seed {args.seed}), {len(failures)} failed, {checkpointed}"
        " resumed from a checkpoint; what the Monitor found of the subtask in flight:"
        f" {dict(sorted(findings.items()))}"
    )
    for f in failures[:20]:
        console.print(f"  {f}")
    write_results(
        args.output,
        {
            "machine": machine(),
            "points": args.points,
            "seed": args.seed,
            "failures": failures,
            "findings": dict(findings),
            "resumed_from_a_checkpoint": checkpointed,
        },
    )
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
