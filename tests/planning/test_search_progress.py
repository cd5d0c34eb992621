"""The optimal search's progress reports: expansions and an f-bound that never decreases, at
the moments the budget says (here at every expansion, so nothing depends on the clock)."""

from __future__ import annotations

from symbiont.planning.best_first import Budget, astar
from symbiont.planning.grounding import ground
from symbiont.planning.problem import Limits, SearchProgress

from conftest import load_example


def test_a_star_reports_expansions_and_a_rising_f_bound() -> None:
    task = ground(load_example("gripper").problem)
    reports: list[SearchProgress] = []
    budget = Budget(Limits(progress=reports.append), planner="optimal")
    budget.next_report = float("-inf")  # report at every expansion
    goal = tuple(frozenset((g,)) for g in task.goal)
    outcome = astar(task.actions, len(task.atoms), task.init, goal, budget)
    assert outcome.path is not None
    assert reports
    assert [r.expansions for r in reports] == sorted({r.expansions for r in reports})
    bounds = [r.f_bound for r in reports]
    assert bounds == sorted(bounds)
    assert bounds[-1] <= len(outcome.path)  # A* with an admissible h: f never passes the optimum
    assert {r.planner for r in reports} == {"optimal"}


def test_without_a_callback_nothing_is_reported() -> None:
    task = ground(load_example("gripper").problem)
    budget = Budget(Limits(), planner="optimal")
    budget.next_report = float("-inf")
    goal = tuple(frozenset((g,)) for g in task.goal)
    assert astar(task.actions, len(task.atoms), task.init, goal, budget).path is not None
