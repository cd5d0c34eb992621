"""``search`` plans the IPC tasks at most 1.25 times as long as Fast Downward lama-first (issue 9).

The lengths of lama-first's plans are the ones ``benchmarks/plan_quality.py`` measured on the
same imported jobs (``benchmarks/results/plan_quality.json``; a job's plan counts the
``Reach_goal`` step of a conjunctive goal). Bounded by expansions, never by time.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from symbiont.language.terms import ObjectTypes, RuleSet
from symbiont.pddl.importer import read_pddl
from symbiont.planning.problem import Limits, PlanningProblem
from symbiont.planning.search import SearchPlanner
from symbiont.planning.validate import validate_plan

IPC = Path(__file__).resolve().parent.parent / "fixtures" / "ipc"
LAMA_FIRST = {
    "blocks/task01": 7,
    "blocks/task02": 11,
    "blocks/task03": 7,
    "blocks/task04": 13,
    "blocks/task05": 11,
    "gripper/task01": 12,
    "gripper/task02": 18,
    "gripper/task03": 24,
    "gripper/task04": 30,
    "gripper/task05": 36,
    "logistics/task01": 22,
    "logistics/task02": 20,
    "logistics/task03": 16,
    "logistics/task04": 28,
    "logistics/task05": 19,
    "miconic/task01": 4,
    "miconic/task02": 9,
    "miconic/task03": 14,
    "miconic/task04": 16,
    "miconic/task05": 24,
}
SLOW = {"gripper/task04", "gripper/task05"}


def _job(name: str) -> PlanningProblem:
    domain, task = name.split("/")
    job = read_pddl(IPC / domain / "domain.pddl", IPC / domain / f"{task}.pddl")
    return PlanningProblem(
        RuleSet(job.rules), job.state, job.goal, ObjectTypes.from_pairs(list(job.types))
    )


@pytest.mark.parametrize(
    "name", [pytest.param(n, marks=pytest.mark.slow) if n in SLOW else n for n in LAMA_FIRST]
)
def test_search_is_within_a_quarter_of_lama_first(name: str) -> None:
    problem = _job(name)
    result = SearchPlanner().plan(problem, Limits(max_iterations=5_000))
    assert result.solved, result.reason
    assert validate_plan(problem, [s.name for s in result.steps]).ok
    assert len(result.steps) <= 1.25 * LAMA_FIRST[name], (len(result.steps), result.iterations)
