"""Benchmark: recovery latency on the Cranfield job (3.3), violation detected -> plan ready.

Not a test. It plans the Cranfield assembly (``examples/cranfield``, goal-stack: Appendix B's
119 steps), reads ``examples/cranfield/recovery.toml`` and times ``recover(...)`` -- the whole
call, from the violated condition to the new remainder of the plan -- on these faults:

* **fix**: the report's dropped Lever during step 12 ``Move_Arm(Curr_Loc,Jig_axis>Hover_pos)``
  (``Grasped(Lever)`` stops holding): the plan fix ``Find(Lever)
  Move_Arm(Curr_Loc,Lever:Hover_pos) Grasp(Lever)`` is inserted and the repaired plan
  checked from the current world. Target: under 5 ms. For comparison, the same check done
  by ``validate_plan`` over the whole repaired remainder (what the kernel check replaces)
  is timed too.
* **kernel**: the jig axis is lost during step 12 (``Found(Jig_axis)``), no event of P:
  resume at the latest step whose kernel holds (step 11, ``Find(Jig_axis)``).
* **replan**: Casing1 knocked off the jig (during step 12, and during step 83 with a pin in
  the hand), no event, no valid remainder: a complete replan with each planner, against
  the original planning time of the same planner on the job (from the initial state).
  Target: the replan under it. The planner's own time for a complete plan from the current
  world is shown too: a replan first plans to the kernel of the interrupted step and goes on
  with the rest of the old plan (3.1, "to the fullest extent possible"), so it can come out
  well under that.

Each figure is the median of R timed runs (``time.perf_counter``) after one warm-up run,
the garbage collector collected before and disabled during each run (``--keep-gc`` leaves
it on). It prints a table and writes ``benchmarks/results/recovery.json``.

    .venv/bin/python benchmarks/recovery.py [--repeats 200] [--planners goalstack backtrack search]
"""

from __future__ import annotations

import argparse
import functools
import statistics
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

from rich.console import Console
from rich.table import Table

from symbiont.job import load_job, read_job_file
from symbiont.language.terms import Condition
from symbiont.planners import PLANNERS
from symbiont.planning.goalstack import GoalStackPlanner
from symbiont.planning.problem import PlanningProblem
from symbiont.planning.steps import PlanStep, apply_step
from symbiont.planning.validate import validate_plan
from symbiont.planning.world import WorldModel
from symbiont.recovery.fixes import PlanFixes, read_plan_fixes
from symbiont.recovery.repair import Recovery, RecoveryKind, recover

from _common import machine, measure, stats, write_results

ROOT = Path(__file__).resolve().parent.parent
EXAMPLE = ROOT / "examples" / "cranfield"
DEFAULT_OUTPUT = ROOT / "benchmarks" / "results" / "recovery.json"
DEFAULT_PLANNERS = ("goalstack", "backtrack", "search")
MOVE_TO_JIG_AXIS = 11
"""Step 12 of Appendix B, 0-based."""
LATE = 82
"""Step 83, ``Insert(Small_pin_3,Casing_1_top_side_left_hole)``: a pin in the hand."""
FIX_TARGET_S = 0.005


def world_after(
    problem: PlanningProblem,
    plan: Sequence[PlanStep],
    k: int,
    remove: Sequence[Condition] = (),
    add: Sequence[Condition] = (),
) -> tuple[Condition, ...]:
    world = WorldModel(problem.state)
    for step in plan[:k]:
        apply_step(step, world)
    for c in remove:
        world.remove(c)
    for c in add:
        world.add(c)
    return tuple(world)


def expect(
    r: Recovery, kind: RecoveryKind, problem: PlanningProblem, world: tuple[Condition, ...]
) -> None:
    """Fail loudly unless the recovery is of ``kind`` and its plan replays to the goal."""
    if r.kind is not kind:
        raise SystemExit(f"expected a {kind.value} recovery, found {r.kind.value}: {r.reason}")
    v = validate_plan(replace(problem, state=world), [s.name for s in r.actions])
    if not v.ok:
        raise SystemExit(f"the {kind.value} recovery does not replay: {v.reason}")


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=200, help="runs of fix and kernel")
    parser.add_argument(
        "--plan-repeats", type=int, default=None, help="runs of each planner (default: by planner)"
    )
    parser.add_argument("--planners", nargs="+", default=list(DEFAULT_PLANNERS))
    parser.add_argument("--keep-gc", action="store_true", help="leave the collector on")
    parser.add_argument("--output", type=Path, default=DEFAULT_OUTPUT)
    parser.add_argument("--no-output", action="store_true")
    args = parser.parse_args(argv)

    job = load_job(read_job_file(EXAMPLE))
    problem = job.problem
    planned = GoalStackPlanner().plan(problem)
    if not planned.solved or len(planned.steps) != 119:
        raise SystemExit(f"the Cranfield job did not plan as Appendix B: {planned.reason}")
    plan = planned.steps
    fixes: PlanFixes = read_plan_fixes(EXAMPLE / "recovery.toml", problem.types, problem.rules)

    def c(name: str, *args: str) -> Condition:
        return Condition(name, args)

    rows: list[dict[str, Any]] = []
    k = MOVE_TO_JIG_AXIS

    # fix: the report's dropped Lever
    grasped = c("Grasped", "Lever")
    dropped = world_after(problem, plan, k, remove=[grasped], add=[c("Handempty")])
    r = recover(problem, dropped, plan, k, grasped, fixes)
    expect(r, RecoveryKind.FIX, problem, dropped)
    samples = measure(
        lambda: recover(problem, dropped, plan, k, grasped, fixes), args.repeats, args.keep_gc
    )
    rows.append(
        {
            "case": "fix: dropped(Lever)",
            "kind": r.kind.value,
            "new_remainder_steps": len(r.actions),
            "target_ms": FIX_TARGET_S * 1e3,
            **stats(samples),
        }
    )
    repaired = [s.name for s in r.actions]
    here = replace(problem, state=dropped)
    samples = measure(lambda: validate_plan(here, repaired), args.repeats, args.keep_gc)
    rows.append(
        {
            "case": "  the same check by validate_plan of the whole",
            "kind": "",
            "new_remainder_steps": len(repaired),
            **stats(samples),
        }
    )

    # kernel: the jig axis lost
    found = c("Found", "Jig_axis")
    lost = world_after(problem, plan, k, remove=[found])
    r = recover(problem, lost, plan, k, found, fixes)
    expect(r, RecoveryKind.KERNEL, problem, lost)
    samples = measure(
        lambda: recover(problem, lost, plan, k, found, fixes), args.repeats, args.keep_gc
    )
    rows.append(
        {
            "case": f"kernel: resume at step {r.resume_at + 1 if r.resume_at is not None else '-'}",
            "kind": r.kind.value,
            "new_remainder_steps": len(r.actions),
            **stats(samples),
        }
    )

    # replan: Casing1 knocked off the jig, during step 12 and during step 83
    positioned = c("Positioned", "Casing1", "Jig_lower_center")
    for name in args.planners:
        planner = PLANNERS[name]
        repeats = args.plan_repeats or (15 if name not in ("goalstack", "backtrack") else 51)
        original = planner.plan(problem)
        if not original.solved:
            raise SystemExit(f"{name} did not plan the Cranfield job: {original.reason}")
        base = measure(functools.partial(planner.plan, problem), repeats, args.keep_gc)
        rows.append(
            {
                "case": f"original plan: {name}",
                "kind": "plan",
                "new_remainder_steps": len(original.steps),
                **stats(base),
            }
        )
        for at in (k, LATE):
            knocked = world_after(problem, plan, at, remove=[positioned])
            here = replace(problem, state=knocked)
            alone = measure(functools.partial(planner.plan, here), repeats, args.keep_gc)
            r = recover(problem, knocked, plan, at, positioned, fixes, planner=name)
            expect(r, RecoveryKind.REPLAN, problem, knocked)
            run = functools.partial(
                recover, problem, knocked, plan, at, positioned, fixes, planner=name
            )
            samples = measure(run, repeats, args.keep_gc)
            rows.append(
                {
                    "case": f"  {name} alone, from the world at step {at + 1}",
                    "kind": "plan",
                    "new_remainder_steps": len(r.actions),
                    **stats(alone),
                }
            )
            rows.append(
                {
                    "case": f"replan at step {at + 1}: {name}",
                    "kind": r.kind.value,
                    "new_remainder_steps": len(r.actions),
                    "target_ms": statistics.median(base) * 1e3,
                    **stats(samples),
                }
            )

    table = Table(title="Recovery latency on the Cranfield job (median of R runs)")
    for col in ("case", "steps", "R", "median ms", "p25–p75 ms", "min ms", "target ms", "met"):
        table.add_column(col, justify="left" if col == "case" else "right")
    for row in rows:
        target = row.get("target_ms")
        met = None if target is None else row["median_ms"] < target
        row["met"] = met
        table.add_row(
            row["case"],
            str(row["new_remainder_steps"]),
            str(row["repeats"]),
            f"{row['median_ms']:.3f}",
            f"{row['p25_ms']:.3f}–{row['p75_ms']:.3f}",
            f"{row['min_ms']:.3f}",
            "" if target is None else f"< {target:.3f}",
            "" if met is None else ("[green]yes[/]" if met else "[red]no[/]"),
        )
    Console(highlight=False, width=130).print(table)

    if not args.no_output:
        out = {
            "benchmark": "recovery",
            "workload": (
                "recover(...) on the Cranfield plan (goal-stack, 119 steps) with a fault during"
                " step 12 Move_Arm(Curr_Loc,Jig_axis>Hover_pos): dropped Lever (fix), lost"
                " jig axis (kernel), Casing1 knocked off the jig during step 12 and during step"
                " 83 (replan per planner, against that planner's time for the original job)"
            ),
            "settings": {
                "timer": "time.perf_counter",
                "keep_gc": args.keep_gc,
                "warmup_runs": 1,
                "statistic": "median",
            },
            "machine": machine(),
            "rows": rows,
        }
        write_results(args.output, out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
