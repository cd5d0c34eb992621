"""Fast Downward as a Job Planner: plans as PlanSteps, and every failure a clear reason."""

from __future__ import annotations

import importlib.util
from importlib.machinery import ModuleSpec

import pytest

from symbiont.pddl.fast_downward import (
    FD_PLANNERS,
    NOT_INSTALLED,
    FastDownwardPlanner,
    fast_downward_available,
)
from symbiont.planners import PLANNERS
from symbiont.planning.emt import build_emt
from symbiont.planning.problem import Limits, PlanStatus
from symbiont.planning.task_tree import build_task_tree
from symbiont.planning.validate import validate_plan

from conftest import ProblemFactory, load_example

needs_fd = pytest.mark.skipif(
    not fast_downward_available(), reason="Fast Downward (up-fast-downward) not installed"
)


@needs_fd
@pytest.mark.parametrize("example", ["cranfield", "pin-kitting"])
def test_fd_plans_a_job_and_the_emt_and_task_tree_follow(example: str) -> None:
    job = load_example(example)
    result = FD_PLANNERS["fd"].plan(job.problem, Limits(max_seconds=300))
    assert result.status is PlanStatus.SOLVED, result.reason
    assert result.planner == "fd"
    assert validate_plan(job.problem, [s.name for s in result.steps]).ok
    assert len(build_emt(result.steps)) == len(result.steps)
    assert build_task_tree(job.name, result.steps, job.groupings).subtasks


@needs_fd
def test_fd_optimal_matches_the_optimal_planner() -> None:
    job = load_example("pin-kitting")
    fd = FD_PLANNERS["fd-optimal"].plan(job.problem, Limits(max_seconds=300))
    ours = PLANNERS["optimal"].plan(job.problem)
    assert fd.solved and ours.solved
    assert len(fd.steps) == len(ours.steps) == 12


@needs_fd
def test_an_unsolvable_job_is_unsolvable_with_fast_downwards_reason(
    problem_from: ProblemFactory,
) -> None:
    problem = problem_from(
        "Open(*door) PRECONDITIONS: Unlocked(*door) END DELETE_LIST: END"
        " ADD_LIST: Opened(*door) END\n"
        "Lock(*door) PRECONDITIONS: Opened(*door) END DELETE_LIST: Unlocked(*door) END"
        " ADD_LIST: END",
        "Closed(Door)",
        "Opened(Door)",
    )
    result = FD_PLANNERS["fd"].plan(problem)
    # every variable is bound by a precondition and no rule builds names: a proof (issue 9)
    assert result.status is PlanStatus.UNSOLVABLE
    assert "unsolvable" in result.reason


@needs_fd
def test_the_time_limit_stops_fast_downward() -> None:
    result = FD_PLANNERS["fd"].plan(load_example("cranfield").problem, Limits(max_seconds=0.05))
    assert result.status is PlanStatus.LIMIT
    assert "gave up after 0.05 s" in result.reason


def test_without_fast_downward_the_reason_says_how_to_install(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    real = importlib.util.find_spec

    def find_spec(name: str, package: str | None = None) -> ModuleSpec | None:
        return None if name == "up_fast_downward" else real(name, package)

    monkeypatch.setattr(importlib.util, "find_spec", find_spec)
    assert not fast_downward_available()
    result = FastDownwardPlanner("fd", alias="lama-first").plan(load_example("pin-kitting").problem)
    assert result.status is PlanStatus.NO_PLAN
    assert (
        result.reason
        == NOT_INSTALLED
        == ("Fast Downward is not installed: pip install 'symbiont[fd]'")
    )
