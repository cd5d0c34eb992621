"""Benchmark: monitoring throughput -- sensor frames checked per second against EMT rows.

Not a test. It plans the Cranfield assembly (``examples/cranfield``, 119 steps), builds its
EMT, reads ``examples/cranfield/sensors.toml`` (the report's sensor suite, 3.2.1) and
replays the plan on a world model so that each row has the true state before and after its
step. For a row, frames are what ``SimulatedSensors`` reads from those true states, with
noise of a tenth of each sensor's tolerance; checking a frame means evaluating every
monitorable condition of the row -- its preconditions, continuing conditions and ADD list
-- against it with ``SensorModel.holds`` (no early exit), which is what the Monitor does
at most per sample. Workloads:

* ``row 12``: Move_Arm(Curr_Loc,Jig_axis>Hover_pos), the lever held (Grasped(Lever)
  continuing, At(Hand,Jig_axis>Hover_pos) added): the report's 3.3 example. The target,
  at least 20,000 frames/s on one core, is for this row.
* ``row 12, dropped``: the same row, frames read after the lever was dropped, so
  Grasped(Lever) fails every set (the slow path: every alternative is tried).
* ``heaviest row``: the row with the most monitorable conditions.
* ``every row``: each frame checked against its own row, all 119 rows in turn.
* ``read + check row 12``: a fresh ``SimulatedSensors.read()`` per frame, then the check:
  what one Monitor sample costs with the simulator in the loop.

The first check of a condition instantiates and compiles its sets; that is done before the
timing (and reported separately as ``compile µs/condition``, on a fresh model).

Each figure is the median of R timed runs (``time.perf_counter``) of F frames after one
warm-up run, the garbage collector collected before and disabled during each run
(``--keep-gc`` to leave it on). It prints a table and writes
``benchmarks/results/monitoring.json``.

    .venv/bin/python benchmarks/monitoring.py
    .venv/bin/python benchmarks/monitoring.py --frames 50000 --repeats 21
"""

from __future__ import annotations

import argparse
import random
import statistics
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from rich.console import Console
from rich.table import Table

from symbiont.bus.messages import Reading
from symbiont.job import load_job, read_job_file
from symbiont.language.terms import Condition
from symbiont.monitoring.sensors import SensorModel, read_sensor_model
from symbiont.monitoring.simulated import SimulatedSensors
from symbiont.planning.emt import EmtRow, build_emt
from symbiont.planning.goalstack import GoalStackPlanner
from symbiont.planning.steps import apply_step
from symbiont.planning.validate import validate_plan
from symbiont.planning.world import WorldModel

from _common import machine, measure, write_results

ROOT = Path(__file__).resolve().parent.parent
EXAMPLE = ROOT / "examples" / "cranfield"
DEFAULT_OUTPUT = ROOT / "benchmarks" / "results" / "monitoring.json"
TARGET_FPS = 20_000
TARGET_ROW = "Move_Arm(Curr_Loc,Jig_axis>Hover_pos)"
DISTINCT_FRAMES = 500
Frame = dict[str, Reading]


def monitorable(model: SensorModel, row: EmtRow) -> tuple[Condition, ...]:
    """Every monitorable condition of the row, each once, in row order."""
    out: dict[Condition, None] = {}
    for c in (*row.preconditions, *row.continuing, *row.add_list):
        if model.monitorable(c):
            out.setdefault(c)
    return tuple(out)


class Cell:
    """The Cranfield plan replayed: per row, its monitorable conditions and true states."""

    def __init__(self, model: SensorModel, seed: int) -> None:
        job = load_job(read_job_file(EXAMPLE))
        planned = GoalStackPlanner().plan(job.problem)
        replay = validate_plan(job.problem, [s.name for s in planned.steps])
        if not (planned.solved and replay.ok):
            raise SystemExit(f"the Cranfield job did not plan and replay: {replay.reason}")
        self.model = model
        self.steps = replay.steps
        self.rows = list(build_emt(self.steps))
        self.conditions = [monitorable(model, r) for r in self.rows]
        world = WorldModel(job.problem.state)
        self.states: list[tuple[list[Condition], list[Condition]]] = []
        for step in self.steps:
            before = list(world)
            apply_step(step, world)
            self.states.append((before, list(world)))
        self.rng = random.Random(seed)

    def index_of(self, subtask: str) -> int:
        return next(k for k, s in enumerate(self.steps) if str(s.name) == subtask)

    def sensors(self, state: list[Condition]) -> SimulatedSensors:
        sensors = SimulatedSensors(self.model, lambda: state, self.rng)
        sensors.set_noise("gripper_width", 0.001)  # a tenth of each tolerance
        sensors.set_noise("position", 0.05)
        return sensors

    def frames(self, k: int, n: int, drop: Condition | None = None) -> list[Frame]:
        """``n`` frames of row ``k``, alternately before and after its step."""
        before, after = self.states[k]
        if drop is not None:
            before = [c for c in before if c != drop]
            after = [c for c in after if c != drop]
        a, b = self.sensors(before), self.sensors(after)
        return [(a if i % 2 == 0 else b).read() for i in range(n)]


def check_frames(
    model: SensorModel, work: Sequence[tuple[tuple[Condition, ...], Frame]], frames: int
) -> Callable[[], int]:
    """A run: ``frames`` frames, cycling through ``work``; returns the conditions that held."""
    holds = model.holds
    n = len(work)

    def run() -> int:
        held = 0
        for i in range(frames):
            conditions, frame = work[i % n]
            for c in conditions:
                held += holds(c, frame)
        return held

    return run


def compile_cost(cell: Cell, repeats: int) -> float:
    """Median µs to instantiate and compile one condition's sets, on fresh models."""
    conditions = list(dict.fromkeys(c for cs in cell.conditions for c in cs))
    samples = []
    for _ in range(repeats):
        fresh = read_sensor_model(EXAMPLE / "sensors.toml")
        start = time.perf_counter()
        for c in conditions:
            fresh.monitor(c)
        samples.append((time.perf_counter() - start) / len(conditions))
    return statistics.median(samples) * 1e6


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=20_000, help="frames per timed run")
    parser.add_argument("--repeats", type=int, default=15, help="timed runs per workload")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--keep-gc", action="store_true", help="leave the collector on")
    parser.add_argument("--output", type=Path, default=DEFAULT_OUTPUT)
    parser.add_argument("--no-output", action="store_true")
    parser.add_argument("--strict", action="store_true", help="exit 1 if the target is missed")
    args = parser.parse_args(argv)

    model = read_sensor_model(EXAMPLE / "sensors.toml")
    cell = Cell(model, args.seed)
    k12 = cell.index_of(TARGET_ROW)
    lever = next(c for c in cell.rows[k12].continuing if str(c) == "Grasped(Lever)")
    heaviest = max(range(len(cell.rows)), key=lambda k: (len(cell.conditions[k]), -k))

    def row_work(
        k: int, drop: Condition | None = None
    ) -> list[tuple[tuple[Condition, ...], Frame]]:
        return [(cell.conditions[k], f) for f in cell.frames(k, DISTINCT_FRAMES, drop)]

    every: list[tuple[tuple[Condition, ...], Frame]] = []
    for k in range(len(cell.rows)):
        every.extend((cell.conditions[k], f) for f in cell.frames(k, 4))

    workloads: list[tuple[str, int, list[tuple[tuple[Condition, ...], Frame]]]] = [
        (f"row {k12 + 1}", k12, row_work(k12)),
        (f"row {k12 + 1}, dropped", k12, row_work(k12, lever)),
        (f"heaviest row ({heaviest + 1})", heaviest, row_work(heaviest)),
        ("every row", -1, every),
    ]
    for _, _, work in workloads:  # instantiate and compile every condition before timing
        for conditions, frame in work:
            for c in conditions:
                model.holds(c, frame)

    results: list[dict[str, Any]] = []
    for name, k, work in workloads:
        run = check_frames(model, work, args.frames)
        samples = measure(run, args.repeats, args.keep_gc)
        median = statistics.median(samples)
        checks = sum(len(work[i % len(work)][0]) for i in range(args.frames))
        held = run()
        results.append(
            {
                "workload": name,
                "row": None if k < 0 else k + 1,
                "subtask": None if k < 0 else str(cell.rows[k].subtask),
                "conditions": None if k < 0 else [str(c) for c in cell.conditions[k]],
                "frames": args.frames,
                "condition_checks": checks,
                "held_fraction": held / checks,
                "repeats": args.repeats,
                "median_s": median,
                "min_s": min(samples),
                "frames_per_s": args.frames / median,
                "us_per_frame": median * 1e6 / args.frames,
                "us_per_condition": median * 1e6 / checks,
                "samples_s": samples,
            }
        )

    # one Monitor sample with the simulator in the loop: read a frame, then check it
    conditions12 = cell.conditions[k12]
    sensors = cell.sensors(cell.states[k12][0])
    holds = model.holds

    def read_and_check() -> int:
        held = 0
        for _ in range(args.frames):
            frame = sensors.read()
            for c in conditions12:
                held += holds(c, frame)
        return held

    samples = measure(read_and_check, args.repeats, args.keep_gc)
    median = statistics.median(samples)
    results.append(
        {
            "workload": f"read + check row {k12 + 1}",
            "row": k12 + 1,
            "subtask": TARGET_ROW,
            "conditions": [str(c) for c in conditions12],
            "frames": args.frames,
            "condition_checks": args.frames * len(conditions12),
            "repeats": args.repeats,
            "median_s": median,
            "min_s": min(samples),
            "frames_per_s": args.frames / median,
            "us_per_frame": median * 1e6 / args.frames,
            "us_per_condition": median * 1e6 / (args.frames * len(conditions12)),
            "samples_s": samples,
        }
    )
    compile_us = compile_cost(cell, args.repeats)

    table = Table(title=f"Monitoring throughput, Cranfield EMT ({len(cell.rows)} rows), median")
    for col in ("workload", "conditions/frame", "frames/s", "µs/frame", "µs/condition", "held"):
        table.add_column(col, justify="left" if col == "workload" else "right")
    for r in results:
        per_frame = r["condition_checks"] / r["frames"]
        fps = r["frames_per_s"]
        colour = "green" if fps >= TARGET_FPS else "red"
        held = f"{r['held_fraction']:.0%}" if "held_fraction" in r else ""
        table.add_row(
            r["workload"],
            f"{per_frame:.2f}",
            f"[{colour}]{fps:,.0f}[/{colour}]",
            f"{r['us_per_frame']:.2f}",
            f"{r['us_per_condition']:.3f}",
            held,
        )
    console = Console(highlight=False, width=120)
    console.print(table)
    console.print(f"compile (instantiate the sets of a condition): {compile_us:.1f} µs/condition")
    target = results[0]["frames_per_s"]
    met = target >= TARGET_FPS
    console.print(
        f"target >= {TARGET_FPS:,} frames/s on row {k12 + 1} ({TARGET_ROW}):"
        f" {target:,.0f} -- {'met' if met else 'MISSED'}"
    )

    if not args.no_output:
        out = {
            "benchmark": "monitoring",
            "workload": (
                "SensorModel.holds on every monitorable condition of a Cranfield EMT row"
                " (preconditions, continuing, ADD) per frame; frames from SimulatedSensors on"
                " the true states before and after the step, noise a tenth of the tolerance"
            ),
            "settings": {
                "timer": "time.perf_counter",
                "keep_gc": args.keep_gc,
                "warmup_runs": 1,
                "statistic": "median",
                "frames_per_run": args.frames,
                "distinct_frames_per_row": DISTINCT_FRAMES,
                "seed": args.seed,
            },
            "target_frames_per_s": TARGET_FPS,
            "target_met": met,
            "compile_us_per_condition": compile_us,
            "machine": machine(),
            "results": results,
        }
        write_results(args.output, out)
        print(f"wrote {args.output}")
    return 1 if args.strict and not met else 0


if __name__ == "__main__":
    raise SystemExit(main())
