"""A complete replan (3.3): when neither a fix, nor the old plan, nor its kernel serves."""

from __future__ import annotations

from dataclasses import replace

import pytest

from symbiont.language.lexer import Source
from symbiont.language.parser import parse_goal
from symbiont.language.terms import Condition
from symbiont.planning.goalstack import GoalStackPlanner
from symbiont.planning.steps import apply_step
from symbiont.planning.validate import validate_plan
from symbiont.planning.world import WorldModel
from symbiont.recovery.repair import RecoveryKind, recover

from conftest import load_example

KITTING = load_example("pin-kitting")
PLAN = GoalStackPlanner().plan(KITTING.problem).steps


def cond(text: str) -> Condition:
    return parse_goal(Source("test", text))


@pytest.mark.parametrize("planner", ["backtrack", "search"])
def test_a_dropped_feeder_pin_is_replaced_by_a_complete_replan(planner: str) -> None:
    """Small_pin_2 slips out on the way to the tray (step 3). The feeder presented it only
    once, so no suffix of the plan works again, and its kernel cannot be planned to (the
    plan's Complete_Kit picks its pins by type, so the kernel is not exact): the job is
    planned again from the current world, with a small pin from the bin. (The faithful
    goal-stack planner cannot: PD/PA pick Pick_from_feeder, whose Presented nothing adds,
    and it does not backtrack, 2.3.4.)"""
    assert str(PLAN[2].name) == "Move_Arm(Curr_Loc,Tray:Hover_pos)"
    world = WorldModel(KITTING.problem.state)
    for step in PLAN[:2]:
        apply_step(step, world)
    world.remove(cond("Grasped(Small_pin_2)"))
    world.add(cond("Handempty"))
    r = recover(KITTING.problem, world, PLAN, 2, None, None, planner=planner)
    assert r.kind is RecoveryKind.REPLAN, r.reason
    assert "no remainder of the plan is valid" in r.reason
    assert "no kernel of step 3" in r.reason
    assert f"{planner} planned {len(r.actions)} steps from the current world" in r.reason
    here = replace(KITTING.problem, state=tuple(world))
    assert validate_plan(here, [s.name for s in r.actions]).ok
    assert "Grasp(Small_pin_1)" in r.plan or "Grasp(Small_pin_3)" in r.plan
