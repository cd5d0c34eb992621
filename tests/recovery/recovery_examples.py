"""The Cranfield job, its plan and the worlds along it; a replay oracle for kernels."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import replace

from symbiont.language.lexer import Source
from symbiont.language.parser import parse_goal
from symbiont.language.terms import Condition
from symbiont.planning.goalstack import GoalStackPlanner
from symbiont.planning.problem import PlanningProblem
from symbiont.planning.steps import PlanStep, apply_step
from symbiont.planning.validate import validate_plan
from symbiont.planning.world import WorldModel
from symbiont.recovery.fixes import read_plan_fixes

from conftest import EXAMPLES, load_example

CRANFIELD = load_example("cranfield").problem
PLAN = GoalStackPlanner().plan(CRANFIELD).steps
"""Appendix B: 119 steps, 0-based here (step 12 of the report is ``PLAN[11]``)."""
FIXES = read_plan_fixes(EXAMPLES / "cranfield" / "recovery.toml", CRANFIELD.types, CRANFIELD.rules)
GOAL = CRANFIELD.goal


def cond(text: str) -> Condition:
    return parse_goal(Source("test", text))


def world_after(
    k: int,
    remove: Iterable[str] = (),
    add: Iterable[str] = (),
    problem: PlanningProblem = CRANFIELD,
    plan: Sequence[PlanStep] = PLAN,
) -> tuple[Condition, ...]:
    """The world model after the first ``k`` steps of ``plan``, then changed."""
    world = WorldModel(problem.state)
    for step in plan[:k]:
        apply_step(step, world)
    for c in remove:
        if not world.remove(cond(c)):
            raise ValueError(f"{c} is not in the world after {k} steps")
    for c in add:
        world.add(cond(c))
    return tuple(world)


def replays(
    problem: PlanningProblem, world: Iterable[Condition], actions: Sequence[PlanStep]
) -> bool:
    """Whether ``actions`` replay from ``world`` to the goal (``validate_plan``)."""
    here = replace(problem, state=tuple(world))
    return validate_plan(here, [s.name for s in actions]).ok


def brute_force_kernel(
    problem: PlanningProblem, world: Iterable[Condition], plan: Sequence[PlanStep]
) -> int | None:
    """The latest k whose suffix ``plan[k:]`` replays to the goal: every suffix replayed."""
    here = replace(problem, state=tuple(world))
    names = [s.name for s in plan]
    for k in range(len(plan), -1, -1):
        if validate_plan(here, names[k:]).ok:
            return k
    return None
