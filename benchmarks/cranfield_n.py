"""Benchmark: the Cranfield Benchmark assembly (report 2.4, Appendices A and B) scaled to N parts.

Not a test. For each size N it

1. writes a Cranfield-like job folder (rules, state, job.toml with the goal
   ``Assembled(Benchmark)``) into a temporary directory, in the report's language. N=17 is
   exactly the report's job: the generated rules and state are checked byte for byte against
   ``examples/cranfield`` (Appendix A and Section 2.2.3). Larger N repeat the report's 17-part
   mix (4 parts Placed at a location, 13 Inserted into a hole) in copies ``B2_``, ``B3_``, ...
   of the benchmark; the Complete_Assembly and Complete_Disassembly rules get N preconditions,
   and the generic Place/Grasp/Insert/Move_Arm/Release/Find rules are Appendix A's, verbatim;
2. plans it once and checks the plan loudly: solved, exactly the expected action sequence
   (7 actions per part, minus the final Release, plus Complete_Assembly = 7N), for N=17 equal
   to Appendix B (``expected-plan-assembled.txt``), one EMT row per step, 5N task-tree subtasks;
3. times the whole in-process pipeline -- parse (job.toml + every input), plan, EMT, task
   tree -- with ``time.perf_counter``, the garbage collector disabled during each timed run
   (``gc.collect()`` before it; ``--keep-gc`` to leave it on), after one untimed warm-up run;
4. prints a table (rich) and writes ``benchmarks/results/cranfield_n.json`` with the machine.

    .venv/bin/python benchmarks/cranfield_n.py                     # N = 17 100 500 2000
    .venv/bin/python benchmarks/cranfield_n.py --sizes 17 1000 --repeats 20
    .venv/bin/python benchmarks/cranfield_n.py --compare old.json  # against another revision
    .venv/bin/python benchmarks/cranfield_n.py --profile 17 2000   # cProfile hotspots
"""

from __future__ import annotations

import argparse
import cProfile
import gc
import json
import pstats
import sys
import tempfile
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from rich.console import Console
from rich.table import Table

from symbiont.job import load_job, read_job_file
from symbiont.planning.emt import build_emt
from symbiont.planning.goalstack import GoalStackPlanner
from symbiont.planning.task_tree import build_task_tree

from _common import machine, measure, stats, write_results

ROOT = Path(__file__).resolve().parent.parent
EXAMPLE = ROOT / "examples" / "cranfield"
SEED = Path("/work/shared/seed/cranfield")
FIXTURES = ROOT / "tests" / "fixtures" / "cranfield"
DEFAULT_EXPECTED_PLAN = next(
    (
        d / "expected-plan-assembled.txt"
        for d in (SEED, FIXTURES)
        if (d / "expected-plan-assembled.txt").is_file()
    ),
    SEED / "expected-plan-assembled.txt",
)
"""Appendix B (as corrected in the seed README): the seed's copy, else the tests' copy."""
DEFAULT_OUTPUT = ROOT / "benchmarks" / "results" / "cranfield_n.json"
DEFAULT_SIZES = (17, 100, 500, 2000)
PHASES = ("parse", "plan", "emt", "tree")

TARGET_N17_MS = 5.0
"""Target: the report's job (N=17), parse to task tree, under 5 ms."""
TARGET_FLAT_RATIO = 1.5
"""Target: time per plan step at any N at most this many times the per-step time at N=17."""

# --------------------------------------------------------------------------------------------
# The family of jobs
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Part:
    """A part of the benchmark: where it is at home, and how and where it is assembled."""

    name: str
    condition: str
    """``Positioned`` (Placed at a location) or ``Inserted`` (Inserted into a hole)."""
    target: str
    home: str


def _p(name: str, target: str, home: str) -> Part:
    return Part(name, "Positioned", target, home)


def _i(name: str, target: str, home: str) -> Part:
    return Part(name, "Inserted", target, home)


REPORT_PARTS: tuple[Part, ...] = (
    # Appendix A's Complete_Assembly order (which is the order of the Appendix B plan).
    _p("Casing1", "Jig_lower_center", "Casing1_home"),
    _p("Lever", "Jig_axis", "Lever_home"),
    _p("Spacer", "Casing_1_bottom_edge", "Spacer_home"),
    _i("Large_pin_1", "Casing_1_bottom_left_hole", "L_pin1_home"),
    _i("Large_pin_2", "Casing_1_bottom_right_hole", "L_pin2_home"),
    _i("Large_pin_3", "Casing_1_top_left_hole", "L_pin3_home"),
    _i("Large_pin_4", "Casing_1_top_right_hole", "L_pin4_home"),
    _i("Peg", "Casing_1_center_hole", "Peg_home"),
    _p("Casing2", "Jig_upper_center", "Casing2_home"),
    _i("Small_pin_1", "Casing_1_bottom_side_left_hole", "S_pin1_home"),
    _i("Small_pin_2", "Casing_1_bottom_side_right_hole", "S_pin2_home"),
    _i("Small_pin_3", "Casing_1_top_side_left_hole", "S_pin3_home"),
    _i("Small_pin_4", "Casing_1_top_side_right_hole", "S_pin4_home"),
    _i("Small_pin_5", "Casing_2_bottom_side_left_hole", "S_pin5_home"),
    _i("Small_pin_6", "Casing_2_bottom_side_right_hole", "S_pin6_home"),
    _i("Small_pin_7", "Casing_2_top_side_left_hole", "S_pin7_home"),
    _i("Small_pin_8", "Casing_2_top_side_right_hole", "S_pin8_home"),
)
REPORT_STATE_ORDER = (
    # The order of the environment of Section 2.2.3 (examples/cranfield/initial-disassembled.txt).
    "Casing1", "Casing2", "Lever", "Spacer", "Peg",
    "Large_pin_1", "Large_pin_2", "Large_pin_3", "Large_pin_4",
    *(f"Small_pin_{k}" for k in range(1, 9)),
)  # fmt: skip
_STATE_RANK = {name: i for i, name in enumerate(REPORT_STATE_ORDER)}

GENERIC_RULES = """\
Place(*object,*loc)      PRECONDITIONS:  Grasped(*object)
                          Found(*loc)
                          At(Hand,*loc>Hover_pos)
                          END
                          DELETE_LIST:  END
                          ADD_LIST:    Positioned(*object,*loc)
                          END

Grasp(*object)           PRECONDITIONS:  Handempty
                          Found(*object)
                          At(Hand,*object:Hover_pos)
                          END
                          DELETE_LIST:  Handempty
                          Inserted(*object,-)
                          Positioned(*object,-)
                          END
                          ADD_LIST:    Grasped(*Object)
                          END

Insert(*object,*loc)    PRECONDITIONS:  Grasped(*object)
                          Found(*loc>Hover_pos)
                          At(Hand,*loc>Hover_pos)
                          END
                          DELETE_LIST:  END
                          ADD_LIST:    Inserted(*object,*loc)
                          END

Move_Arm(Curr_Loc,*to_loc) PRECONDITIONS:  END
                          DELETE_LIST:  At(Hand,-)
                          END
                          ADD_LIST:    At(Hand,*to_loc)
                          END

Release(*object)        PRECONDITIONS:  Grasped(*object)
                          END
                          DELETE_LIST:  Grasped(*object)
                          END
                          ADD_LIST:    Handempty
                          END

Find(*object)           PRECONDITIONS:  END
                          DELETE_LIST:  END
                          ADD_LIST:    Found(*object)
                          END
"""
"""Appendix A's generic rules, verbatim (typos included: ``Grasped(*Object)``)."""


def family(n: int) -> list[list[Part]]:
    """The N parts, in blocks of (at most) 17: copy 1 is the report's, copy k names ``Bk_...``.

    Every block keeps the report's mix and order (4 Positioned, 13 Inserted); a last,
    partial block takes the first parts of the report's order.
    """
    if n < 1:
        raise ValueError(f"N must be at least 1, got {n}")
    blocks: list[list[Part]] = []
    for b in range((n + len(REPORT_PARTS) - 1) // len(REPORT_PARTS)):
        pre = "" if b == 0 else f"B{b + 1}_"
        take = min(len(REPORT_PARTS), n - b * len(REPORT_PARTS))
        blocks.append(
            [
                Part(pre + p.name, p.condition, pre + p.target, pre + p.home)
                for p in REPORT_PARTS[:take]
            ]
        )
    return blocks


def _complete(name: str, conditions: Sequence[str], deletes: str, adds: str) -> str:
    """A Complete_* rule in Appendix A's layout."""
    pre = "".join(f"    {c}\n" for c in conditions)
    return (
        f"{name}PRECONDITIONS:\n{pre}    END\n"
        f"DELETE_LIST:  {deletes}\n              END\n"
        f"ADD_LIST:     {adds}\n              END\n\n\n\n"
    )


def rules_text(blocks: list[list[Part]]) -> str:
    parts = [p for block in blocks for p in block]
    return (
        _complete(
            "Complete_Assembly(Benchmark)  ",
            [f"{p.condition}({p.name},{p.target})" for p in parts],
            "Disassembled(Benchmark)",
            "Assembled(Benchmark)",
        )
        + _complete(
            "Complete_Disassembly(Benchmark) ",
            [f"{p.condition}({p.name},{p.home})" for p in parts],
            "Assembled(Benchmark)",
            "Disassembled(Benchmark)",
        )
        + GENERIC_RULES
    )


def state_text(blocks: list[list[Part]]) -> str:
    """Section 2.2.3's disassembled environment: hand empty at Starting_Loc, parts at home."""
    lines = ["At(Hand, Starting_Loc)", "Handempty"]
    for block in blocks:
        rank = {p.name: _STATE_RANK[REPORT_PARTS[i].name] for i, p in enumerate(block)}
        for p in sorted(block, key=lambda p: rank[p.name]):
            lines.append(f"{p.condition}({p.name}, {p.home})")
    return "".join(line + "\n" for line in lines)


def job_toml(n: int) -> str:
    name = (
        "Cranfield Benchmark assembly"
        if n == len(REPORT_PARTS)
        else f"Cranfield-like assembly, {n} parts"
    )
    return (
        f"# Generated by benchmarks/cranfield_n.py: N={n} parts (report 2.4, Appendix A).\n"
        f'name = "{name}"\n'
        'rules = "rules.txt"\n'
        'state = "initial-disassembled.txt"\n'
        'goal = "Assembled(Benchmark)"\n'
        "\n"
        "# 2.3.8: a Find and the Move_Arm after it are done by the same resource.\n"
        "[[task_tree.groups]]\n"
        'actions = ["Find", "Move_Arm"]\n'
    )


def write_job(folder: Path, n: int) -> Path:
    blocks = family(n)
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "rules.txt").write_text(rules_text(blocks), encoding="utf-8")
    (folder / "initial-disassembled.txt").write_text(state_text(blocks), encoding="utf-8")
    (folder / "job.toml").write_text(job_toml(n), encoding="utf-8")
    return folder


def expected_plan(n: int) -> list[str]:
    """Appendix B's pattern for N parts: 7 actions per part, no final Release, Complete_Assembly."""
    plan: list[str] = []
    previous: Part | None = None
    for p in (p for block in family(n) for p in block):
        if previous is not None:  # Grasp needs Handempty: the part held is released first
            plan.append(f"Release({previous.name})")
        plan += [f"Find({p.name})", f"Move_Arm(Curr_Loc,{p.name}:Hover_pos)", f"Grasp({p.name})"]
        if p.condition == "Positioned":
            plan += [f"Find({p.target})", f"Move_Arm(Curr_Loc,{p.target}>Hover_pos)"]
            plan.append(f"Place({p.name},{p.target})")
        else:
            plan += [f"Find({p.target}>Hover_pos)", f"Move_Arm(Curr_Loc,{p.target}>Hover_pos)"]
            plan.append(f"Insert({p.name},{p.target})")
        previous = p
    plan.append("Complete_Assembly(Benchmark)")
    return plan


# --------------------------------------------------------------------------------------------
# Running and checking
# --------------------------------------------------------------------------------------------


class BenchmarkError(SystemExit):
    """A check failed: the numbers would be meaningless."""

    def __init__(self, message: str) -> None:
        super().__init__(f"cranfield_n: FAILED: {message}")


def pipeline(folder: Path) -> tuple[list[float], Any, Any, Any, Any]:
    """One run of parse + plan + EMT + task tree; the perf_counter at each phase boundary."""
    t0 = time.perf_counter()
    inputs = read_job_file(folder)  # job.toml
    job = load_job(inputs)  # parse all inputs
    t1 = time.perf_counter()
    result = GoalStackPlanner().plan(job.problem)
    t2 = time.perf_counter()
    emt = build_emt(result.steps)
    t3 = time.perf_counter()
    tree = build_task_tree(job.name, result.steps, job.groupings)
    t4 = time.perf_counter()
    return [t0, t1, t2, t3, t4], job, result, emt, tree


def _first_difference(got: Sequence[str], want: Sequence[str]) -> str:
    for k, (g, w) in enumerate(zip(got, want, strict=False)):
        if g != w:
            return f"step {k + 1} is {g}, expected {w}"
    return f"{len(got)} steps, expected {len(want)}"


def check_report_job(folder: Path) -> None:
    """N=17 must be the report's job, byte for byte."""
    for generated, original in (
        ("rules.txt", EXAMPLE / "rules.txt"),
        ("initial-disassembled.txt", EXAMPLE / "initial-disassembled.txt"),
        ("rules.txt", SEED / "rules.txt"),
        ("initial-disassembled.txt", SEED / "initial-disassembled.txt"),
        ("rules.txt", FIXTURES / "rules.txt"),
        ("initial-disassembled.txt", FIXTURES / "initial-disassembled.txt"),
    ):
        if not original.is_file():
            if original.is_relative_to(EXAMPLE):
                raise BenchmarkError(f"{original} is missing")
            continue  # the seed's and the tests' copies are optional
        if (folder / generated).read_bytes() != original.read_bytes():
            raise BenchmarkError(f"the generated N=17 {generated} differs from {original}")
    for goal_file in (SEED / "goal-assembled.txt", FIXTURES / "goal-assembled.txt"):
        if goal_file.is_file() and goal_file.read_text().strip() != "Assembled(Benchmark)":
            raise BenchmarkError(f"{goal_file} is not the goal Assembled(Benchmark)")


def check(n: int, folder: Path, expected_plan_file: Path | None) -> dict[str, int]:
    """Plan the job once and fail loudly unless the plan, EMT and task tree are as expected."""
    if n == len(REPORT_PARTS):
        check_report_job(folder)
    _, job, result, emt, tree = pipeline(folder)
    if not result.solved:
        raise BenchmarkError(f"N={n}: not solved: {result.status.value}: {result.reason}")
    plan = list(result.plan)
    want = expected_plan(n)
    if len(plan) != 7 * n:
        raise BenchmarkError(f"N={n}: {len(plan)} plan steps, expected 7N = {7 * n}")
    if plan != want:
        raise BenchmarkError(f"N={n}: unexpected plan: {_first_difference(plan, want)}")
    if n == len(REPORT_PARTS):
        if expected_plan_file is None or not expected_plan_file.is_file():
            raise BenchmarkError(
                f"Appendix B's plan {expected_plan_file} is missing: pass --expected-plan FILE"
            )
        appendix_b = [line.strip() for line in expected_plan_file.read_text().splitlines()]
        appendix_b = [line for line in appendix_b if line]
        if plan != appendix_b:
            raise BenchmarkError(
                f"N=17: the plan differs from {expected_plan_file}:"
                f" {_first_difference(plan, appendix_b)}"
            )
    if len(emt) != len(plan):
        raise BenchmarkError(f"N={n}: the EMT has {len(emt)} rows for {len(plan)} steps")
    if len(tree.subtasks) != 5 * n:  # each part's two Find+Move_Arm pairs are one subtask each
        raise BenchmarkError(f"N={n}: {len(tree.subtasks)} task-tree subtasks, expected 5N")
    return {
        "steps": len(plan),
        "iterations": result.iterations,
        "emt_rows": len(emt),
        "emt_spans": len(emt.spans),
        "subtasks": len(tree.subtasks),
        "rules_bytes": (folder / "rules.txt").stat().st_size,
        "state_bytes": (folder / "initial-disassembled.txt").stat().st_size,
        "rules": len(job.problem.rules),
        "placed_parts": sum(p.condition == "Positioned" for b in family(n) for p in b),
        "inserted_parts": sum(p.condition == "Inserted" for b in family(n) for p in b),
    }


def default_repeats(n: int) -> int:
    """About 200 runs at N=17, fewer as N grows (at least 7 for a meaningful median)."""
    return max(7, min(200, round(200 * 17 / n)))


def time_pipeline(folder: Path, repeats: int, keep_gc: bool) -> dict[str, Any]:
    """Median, quartiles and extremes of the total and of each phase over ``repeats`` runs."""
    boundaries: list[list[float]] = []

    def run() -> None:
        t, *_ = pipeline(folder)
        boundaries.append(t)

    measure(run, repeats, keep_gc)
    timed = boundaries[1:]  # the first run is measure's untimed warm-up
    samples = {"total": [t[4] - t[0] for t in timed]}
    for i, phase in enumerate(PHASES):
        samples[phase] = [t[i + 1] - t[i] for t in timed]
    out: dict[str, Any] = {"repeats": repeats}
    for phase, xs in samples.items():
        out[phase] = {k: v for k, v in stats(xs).items() if k != "repeats"}
    out["total"]["samples_ms"] = [round(x * 1e3, 6) for x in samples["total"]]
    return out


# --------------------------------------------------------------------------------------------
# Reporting
# --------------------------------------------------------------------------------------------


def per_step_us(row: dict[str, Any]) -> float:
    return float(1e3 * row["total"]["median_ms"] / row["steps"])


def render(console: Console, results: dict[str, Any], baseline: dict[str, Any] | None) -> bool:
    rows = results["sizes"]
    ref = next((r for r in rows if r["n"] == 17), rows[0])
    title = (
        "Cranfield-like family: parse + plan + EMT + task tree, ms (median of the repeats;"
        f" min = fastest run; gc {'on' if results['settings']['keep_gc'] else 'off'} in each run)"
    )
    table = Table(title=title)
    for col in ("N", "steps", "repeats", "parse", "plan", "emt", "tree", "total", "min", "µs/step"):
        table.add_column(col, justify="right")
    table.add_column(f"per-step ÷ N={ref['n']}", justify="right")
    old = {r["n"]: r for r in baseline["sizes"]} if baseline else {}
    if baseline:
        table.add_column("total vs baseline", justify="right")
    ok = True
    for r in rows:
        ratio = per_step_us(r) / per_step_us(ref)
        flat = ratio <= TARGET_FLAT_RATIO
        ok &= flat
        cells = [
            str(r["n"]),
            str(r["steps"]),
            str(r["repeats"]),
            *(f"{r[p]['median_ms']:.3f}" for p in PHASES),
            f"{r['total']['median_ms']:.3f}",
            f"{r['total']['min_ms']:.3f}",
            f"{per_step_us(r):.2f}",
            f"[{'green' if flat else 'red'}]{ratio:.2f}×[/]",
        ]
        if baseline:
            o = old.get(r["n"])
            cells.append(f"{r['total']['median_ms'] / o['total']['median_ms']:.2f}×" if o else "—")
        table.add_row(*cells)
    console.print(table)
    n17 = next((r for r in rows if r["n"] == 17), None)
    if n17 is not None:
        t = n17["total"]["median_ms"]
        good = t < TARGET_N17_MS
        ok &= good
        console.print(
            f"target: N=17 total < {TARGET_N17_MS:g} ms: [{'green' if good else 'red'}]"
            f"{t:.3f} ms, {'met' if good else 'NOT met'}[/]"
        )
    worst = max((per_step_us(r) / per_step_us(ref) for r in rows if r is not ref), default=1.0)
    console.print(
        f"target: time per step roughly constant (each N ≤ {TARGET_FLAT_RATIO:g}× N={ref['n']}):"
        f" [{'green' if worst <= TARGET_FLAT_RATIO else 'red'}]worst {worst:.2f}×,"
        f" {'met' if worst <= TARGET_FLAT_RATIO else 'NOT met'}[/]"
    )
    m = results["machine"]
    console.print(
        f"[dim]{m['implementation']} {m['python']} on {m['platform']}, {m['cpu_count']} CPUs,"
        f" {m['date']}, revision {m['git_revision'][:10] or '?'}"
        f"{' (src modified)' if m['git_dirty'] else ''}[/]"
    )
    return ok


def profile(
    console: Console,
    sizes: Sequence[int],
    top: int,
    out_dir: Path | None,
    by: str = "own",
    keep_gc: bool = False,
) -> None:
    """cProfile the pipeline at each size; print the top functions by own or cumulative time.

    As in the timed runs, the GC is off during each run (collected before) unless ``keep_gc``.
    """
    with tempfile.TemporaryDirectory(prefix="cranfield_n-") as tmp:
        for n in sizes:
            folder = write_job(Path(tmp) / f"n{n}", n)
            pipeline(folder)  # warm-up
            runs = max(3, min(100, round(100 * 17 / n)))
            prof = cProfile.Profile()
            for _ in range(runs):
                gc.collect()
                if not keep_gc:
                    gc.disable()
                prof.enable()
                try:
                    pipeline(folder)
                finally:
                    prof.disable()
                    gc.enable()
            profiled = pstats.Stats(prof)
            entries = profiled.stats  # type: ignore[attr-defined]
            # Shares are of the pipeline's own cumulative time (profiler overhead inflates both).
            total = max(
                (v[3] for k, v in entries.items() if k[2] == "pipeline" and k[0] == __file__),
                default=profiled.total_tt,  # type: ignore[attr-defined]
            )
            table = Table(title=f"cProfile, N={n}, {runs} runs: top {top} by {by} time")
            for col in ("own %", "cum %", "calls/run", "function", "where"):
                table.add_column(col, justify="right" if "%" in col or "calls" in col else "left")
            column = 2 if by == "own" else 3
            ranked = sorted(entries.items(), key=lambda kv: kv[1][column], reverse=True)[:top]
            for (file, line, func), (_cc, nc, tt, ct, _callers) in ranked:
                where = f"{_short(file)}:{line}" if line else file
                table.add_row(
                    f"{100 * tt / total:.1f}",
                    f"{100 * ct / total:.1f}",
                    f"{nc / runs:.0f}",
                    func,
                    where,
                )
            console.print(table)
            if out_dir is not None:
                out_dir.mkdir(parents=True, exist_ok=True)
                profiled.dump_stats(str(out_dir / f"cranfield_n{n}.prof"))


def _short(file: str) -> str:
    for marker in ("/src/", "/lib/python"):
        if marker in file:
            return file[file.index(marker) + 1 :]
    return file


# --------------------------------------------------------------------------------------------


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=list(DEFAULT_SIZES), metavar="N")
    ap.add_argument(
        "--repeats",
        type=int,
        default=None,
        help="timed runs per size (default: 200 at N=17, about 200*17/N, at least 7)",
    )
    ap.add_argument("--keep-gc", action="store_true", help="leave the GC on during timed runs")
    ap.add_argument("--output", type=Path, default=DEFAULT_OUTPUT, help="JSON results file")
    ap.add_argument("--no-output", action="store_true", help="do not write the JSON file")
    ap.add_argument("--compare", type=Path, help="a previous results JSON to compare against")
    ap.add_argument(
        "--expected-plan",
        type=Path,
        default=DEFAULT_EXPECTED_PLAN,
        help="Appendix B's plan, one action a line (default: the seed's)",
    )
    ap.add_argument("--jobs-dir", type=Path, help="write the job folders here, not to a temp dir")
    ap.add_argument(
        "--profile", type=int, nargs="*", metavar="N", help="cProfile these sizes instead of timing"
    )
    ap.add_argument("--top", type=int, default=20, help="functions to show with --profile")
    ap.add_argument(
        "--profile-sort", choices=("own", "cum"), default="own", help="rank by own or cumulative"
    )
    ap.add_argument("--profile-dir", type=Path, help="also dump .prof files here")
    ap.add_argument("--strict", action="store_true", help="exit 1 if a target is not met")
    args = ap.parse_args(argv)
    console = Console()
    if not console.is_terminal:  # piped or under make: do not squeeze the table into 80 columns
        console = Console(width=max(console.width, 132))

    if any(n < 1 for n in args.sizes):
        ap.error("sizes must be positive")
    if args.profile is not None:
        sizes = args.profile or [17, 2000]
        profile(console, sizes, args.top, args.profile_dir, args.profile_sort, args.keep_gc)
        return 0
    baseline = json.loads(args.compare.read_text()) if args.compare else None

    with tempfile.TemporaryDirectory(prefix="cranfield_n-") as tmp:
        base = args.jobs_dir or Path(tmp)
        rows = []
        for n in args.sizes:
            folder = write_job(base / f"cranfield-{n}", n)
            facts = check(n, folder, args.expected_plan)
            repeats = args.repeats or default_repeats(n)
            console.print(f"[dim]N={n}: plan checked ({facts['steps']} steps); {repeats} runs…[/]")
            rows.append({"n": n, **facts, **time_pipeline(folder, repeats, args.keep_gc)})
            rows[-1]["per_step_us"] = per_step_us(rows[-1])
        ref = next((r for r in rows if r["n"] == 17), rows[0])
        for r in rows:
            r["per_step_ratio"] = r["per_step_us"] / ref["per_step_us"]
    results = {
        "benchmark": "cranfield_n",
        "pipeline": "read_job_file + load_job, GoalStackPlanner().plan, build_emt, build_task_tree",
        "settings": {
            "timer": "time.perf_counter",
            "keep_gc": args.keep_gc,
            "gc": "enabled" if args.keep_gc else "disabled during each timed run, collected before",
            "warmup_runs": 1,
            "statistic": "median",
            "per_step_ratio_reference_n": ref["n"],
        },
        "targets": {"n17_total_ms": TARGET_N17_MS, "max_per_step_ratio": TARGET_FLAT_RATIO},
        "machine": machine(),
        "sizes": rows,
    }
    ok = render(console, results, baseline)
    if not args.no_output:
        write_results(args.output, results)
        console.print(f"[dim]wrote {args.output}[/]")
    return 1 if args.strict and not ok else 0


if __name__ == "__main__":
    sys.exit(main())
