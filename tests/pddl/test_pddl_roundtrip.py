"""Round trip: export a job, import that PDDL, plan the imported job.

The imported job is the ground task written as rules without parameters, so a planner that
searches it finds plans as long as the original's. The goal-stack planner does on Cranfield;
on pin-kitting the ground rules fix at selection time what the lifted rules let the goal stack
bind later (which small pin, 2.3.6 with its difficulty, which the export does not carry), so
there it only has to find a valid plan.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from symbiont.job import Job, load_job, read_job_file
from symbiont.pddl.export import export_pddl
from symbiont.pddl.files import write_pddl
from symbiont.pddl.importer import import_pddl
from symbiont.planners import PLANNERS
from symbiont.planning.problem import Limits, PlanResult
from symbiont.planning.validate import validate_plan

from conftest import load_example


def _round_trip(example: str, folder: Path) -> tuple[Job, Job]:
    job = load_example(example)
    domain, problem, _ = write_pddl(export_pddl(job.problem, job.name), folder / "pddl")
    import_pddl(domain, problem, folder / "job")
    return job, load_job(read_job_file(folder / "job"))


def _plan(job: Job, planner: str) -> PlanResult:
    result = PLANNERS[planner].plan(job.problem, Limits(max_seconds=120))
    assert result.solved, result.reason
    replay = validate_plan(job.problem, [s.name for s in result.steps])
    assert replay.ok, replay.reason
    return result


@pytest.mark.parametrize(
    ("example", "planner"),
    [
        ("cranfield", "goalstack"),
        ("cranfield", "search"),
        ("pin-kitting", "search"),
        ("pin-kitting", "optimal"),
    ],
)
def test_round_trip_plans_have_the_same_length(example: str, planner: str, tmp_path: Path) -> None:
    original, imported = _round_trip(example, tmp_path)
    assert len(_plan(imported, planner).steps) == len(_plan(original, planner).steps)


def test_round_trip_cranfield_keeps_appendix_b(tmp_path: Path) -> None:
    original, imported = _round_trip("cranfield", tmp_path)
    plan = _plan(imported, "goalstack").plan
    assert len(plan) == 119
    assert plan[0] == "Find--Casing1" and plan[-1] == "Complete_Assembly--Benchmark"
    assert str(imported.problem.goal) == "Assembled(Benchmark)"


def test_round_trip_pin_kitting_goal_stack_plan_is_valid(tmp_path: Path) -> None:
    _, imported = _round_trip("pin-kitting", tmp_path)
    _plan(imported, "goalstack")
