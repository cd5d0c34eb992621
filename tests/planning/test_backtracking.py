"""Backtracking for the goal-stack planner (2.3.4): its choice points, cycles, limits, Sussman."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from symbiont.planning.backtracking import BacktrackingPlanner
from symbiont.planning.goalstack import GoalStackPlanner
from symbiont.planning.problem import Limits, PlanningProblem, PlanResult, PlanStatus
from symbiont.planning.validate import validate_plan

from conftest import CRANFIELD_SEED, EXAMPLES, ProblemFactory, load_example, make_problem

PLANNER = BacktrackingPlanner()
FAITHFUL = GoalStackPlanner()


def assert_valid(problem: PlanningProblem, result: PlanResult) -> None:
    assert result.solved, result.reason
    validation = validate_plan(problem, [s.name for s in result.steps])
    assert validation.ok, validation.reason


# The Sussman anomaly


SUSSMAN_PLAN = (
    "Unstack(C,A)",
    "Putdown(C)",
    "Pickup(A)",
    "Stack(A,B)",  # On(A,B) is achieved first...
    "Unstack(A,B)",  # ...and undone to achieve On(B,C)
    "Putdown(A)",
    "Pickup(B)",
    "Stack(B,C)",
    "Pickup(A)",  # 2.3.4: On(A,B) is pushed again and re-achieved
    "Stack(A,B)",
    "Achieve_tower(A,B,C)",
)


def test_faithful_planner_needs_backtracking_on_the_sussman_anomaly() -> None:
    result = FAITHFUL.plan(load_example("sussman").problem)
    assert result.status is PlanStatus.NEEDS_BACKTRACKING
    assert result.reason.startswith(
        "step 9: Achieve_tower(A,B,C) cannot be applied: its precondition On(A,B)"
    )
    assert result.plan == SUSSMAN_PLAN[:8]


def test_backtracking_solves_the_sussman_anomaly() -> None:
    problem = load_example("sussman").problem
    result = PLANNER.plan(problem)
    assert_valid(problem, result)
    assert result.planner == "backtrack" and str(result.goal) == "Tower(A,B,C)"
    # 10 block moves and the tower step; the optimum is 6 + 1 (see the module docstring)
    assert result.plan == SUSSMAN_PLAN


# Where the faithful planner succeeds, the same plan


@pytest.mark.parametrize("example", ["cranfield", "cranfield-disassembly", "pin-kitting"])
def test_same_plan_as_the_faithful_planner(example: str) -> None:
    problem = load_example(example).problem
    faithful = FAITHFUL.plan(problem)
    result = PLANNER.plan(problem)
    assert faithful.solved
    assert_valid(problem, result)
    assert result.plan == faithful.plan
    assert result.goal == faithful.goal


def test_cranfield_assembly_is_still_appendix_b() -> None:
    expected = (CRANFIELD_SEED / "expected-plan-assembled.txt").read_text().split()
    assert len(expected) == 119
    assert list(PLANNER.plan(load_example("cranfield").problem).plan) == expected


RULE_CHOICE = """
Via_a PRECONDITIONS: Hard Soft_1 Soft_2 END DELETE_LIST: END ADD_LIST: G END
Via_b PRECONDITIONS: Easy_1 Easy_2 END DELETE_LIST: END ADD_LIST: G END
Make_1 PRECONDITIONS: END DELETE_LIST: END ADD_LIST: Soft_1 END
Make_2 PRECONDITIONS: END DELETE_LIST: END ADD_LIST: Soft_2 END
"""


@pytest.mark.parametrize("difficulties", ["Hard", ""])
def test_same_rule_selection_as_the_faithful_planner(
    problem_from: ProblemFactory, difficulties: str
) -> None:
    p = problem_from(RULE_CHOICE, "Hard Easy_1 Easy_2", "G", difficulties=difficulties)
    assert PLANNER.plan(p).plan == FAITHFUL.plan(p).plan


# Each choice point, where the report's own choice leads to a dead end


def test_a_later_world_match_binds_the_goal(problem_from: ProblemFactory) -> None:
    # Have(*tool) is true first of Tool_1 (2.3.1, world order); Sharp(Tool_1) cannot be met.
    rules = (
        "Cut(*tool) PRECONDITIONS: Have(*tool) Sharp(*tool) END DELETE_LIST: END ADD_LIST: Cut END"
    )
    p = problem_from(rules, "Have(Tool_1) Have(Tool_2) Sharp(Tool_2)", "Cut")
    faithful = FAITHFUL.plan(p)
    assert faithful.status is PlanStatus.NEEDS_BACKTRACKING
    assert "Sharp(Tool_1)" in faithful.reason
    result = PLANNER.plan(p)
    assert_valid(p, result)
    assert result.plan == ("Cut(Tool_2)",)


def test_a_later_object_of_the_type_is_chosen(problem_from: ProblemFactory) -> None:
    # Fetch(#Knife) takes the first knife of the types input unless that is a dead end (2.2.4).
    rules = """
Cut(#Knife)   PRECONDITIONS: Have(#Knife) Sharp(#Knife) END DELETE_LIST: END ADD_LIST: Cut END
Fetch(#Knife) PRECONDITIONS: END DELETE_LIST: END ADD_LIST: Have(#Knife) END
"""
    types = "Knife_1 Knife\nKnife_2 Knife\n"
    p = problem_from(rules, "Sharp(Knife_2)", "Cut", types)
    assert FAITHFUL.plan(p).plan == ("Fetch(Knife_1)",)
    result = PLANNER.plan(p)
    assert_valid(p, result)
    assert result.plan == ("Fetch(Knife_2)", "Cut(Knife_2)")


def test_a_later_operator_is_used(problem_from: ProblemFactory) -> None:
    # Via_a has the higher PA (2.3.6) but Missing cannot be achieved; Via_b can.
    rules = """
Via_a PRECONDITIONS: Easy Missing END DELETE_LIST: END ADD_LIST: G END
Via_b PRECONDITIONS: Other END DELETE_LIST: END ADD_LIST: G END
Make_other PRECONDITIONS: END DELETE_LIST: END ADD_LIST: Other END
"""
    p = problem_from(rules, "Easy", "G")
    faithful = FAITHFUL.plan(p)
    assert faithful.status is PlanStatus.NEEDS_BACKTRACKING and "Missing" in faithful.reason
    result = PLANNER.plan(p)
    assert_valid(p, result)
    assert result.plan == ("Make_other", "Via_b")


def test_an_undone_precondition_is_achieved_again(problem_from: ProblemFactory) -> None:
    # 2.3.4's case: Make_q undoes P; P is pushed again and re-achieved, as in STRIPS.
    rules = """
Both PRECONDITIONS: P Q END DELETE_LIST: END ADD_LIST: G END
Make_p PRECONDITIONS: END DELETE_LIST: END ADD_LIST: P END
Make_q PRECONDITIONS: END DELETE_LIST: P END ADD_LIST: Q END
"""
    p = problem_from(rules, "Start", "G")
    assert FAITHFUL.plan(p).status is PlanStatus.NEEDS_BACKTRACKING
    result = PLANNER.plan(p)
    assert_valid(p, result)
    assert result.plan == ("Make_p", "Make_q", "Make_p", "Both")


def test_preconditions_are_tried_in_another_order(problem_from: ProblemFactory) -> None:
    # Make_q undoes P, and P cannot be re-achieved (Make_p used up Fuel): Q must come first.
    rules = """
Both PRECONDITIONS: P Q END DELETE_LIST: END ADD_LIST: G END
Make_p PRECONDITIONS: Fuel END DELETE_LIST: Fuel END ADD_LIST: P END
Make_q PRECONDITIONS: END DELETE_LIST: P END ADD_LIST: Q END
"""
    p = problem_from(rules, "Fuel", "G")
    assert FAITHFUL.plan(p).status is PlanStatus.NEEDS_BACKTRACKING
    result = PLANNER.plan(p)
    assert_valid(p, result)
    assert result.plan == ("Make_q", "Make_p", "Both")


# Termination: cycles, an exhausted search, limits


def test_a_cycle_of_undoing_is_recognised_and_ends_with_no_plan(
    problem_from: ProblemFactory,
) -> None:
    # Each of Make_p and Make_q undoes the other: re-achieving them would go on for ever.
    rules = """
Both PRECONDITIONS: P Q END DELETE_LIST: END ADD_LIST: G END
Make_p PRECONDITIONS: END DELETE_LIST: Q END ADD_LIST: P END
Make_q PRECONDITIONS: END DELETE_LIST: P END ADD_LIST: Q END
"""
    result = PLANNER.plan(problem_from(rules, "Start", "G"))
    assert result.status is PlanStatus.NO_PLAN
    assert result.reason.startswith(
        "no plan found for G: every alternative of the goal stack was tried (2.3.4)"
    )
    assert "the first: step 4: the world model and goal stack are as before" in result.reason
    assert result.plan == () and result.iterations < 100


def test_exhausted_search_names_the_root_goal(problem_from: ProblemFactory) -> None:
    rules = "Op PRECONDITIONS: Missing(X) END DELETE_LIST: END ADD_LIST: Goal(Y) END"
    result = PLANNER.plan(problem_from(rules, "Start", "Goal(Y)"))
    assert result.status is PlanStatus.NO_PLAN
    assert result.reason == (
        "no plan found for Goal(Y): every alternative of the goal stack was tried (2.3.4)"
        " after 2 goal-stack cycles and 1 dead end; the first: step 1: no operator has an ADD"
        " LIST condition matching the goal Missing(X) (a precondition of Op); the goal stack is"
        " incomplete (2.3), so a plan may still exist (--planner search)"
    )


def test_infinite_regress_is_a_dead_end(problem_from: ProblemFactory) -> None:
    rules = (CRANFIELD_SEED / "rules.txt").read_text()
    result = PLANNER.plan(problem_from(rules, "At(Hand,Starting_Loc)", "Grasped(Lever)"))
    assert result.status is PlanStatus.NO_PLAN
    assert "recurs on its own goal stack" in result.reason


def test_node_limit(problem_from: ProblemFactory) -> None:
    result = PLANNER.plan(load_example("sussman").problem, Limits(max_iterations=10))
    assert result.status is PlanStatus.LIMIT
    assert result.reason.startswith("gave up after 10 goal-stack cycles")
    assert result.reason.endswith("without a plan for Tower(A,B,C)")
    assert result.iterations == 10


# Every Have(*x) is true of 20 objects and Last(*a) fails at the end: 20^4 bindings to try.
WIDE = """
Use(*a,*b,*c,*d) PRECONDITIONS: Have(*a) Have(*b) Have(*c) Have(*d) Last(*a) END
                 DELETE_LIST: END ADD_LIST: Used END
"""


def test_time_limit(problem_from: ProblemFactory) -> None:
    state = " ".join(f"Have(O{i})" for i in range(20))
    limits = Limits(max_iterations=10**9, max_seconds=0.2)
    result = PLANNER.plan(problem_from(WIDE, state, "Used"), limits)
    assert result.status is PlanStatus.LIMIT
    assert result.reason.startswith("gave up after 0.2 s (")
    assert "without a plan for Used" in result.reason


def test_depth_limit_prunes_and_says_so() -> None:
    result = PLANNER.plan(load_example("sussman").problem, Limits(max_depth=3))
    assert result.status is PlanStatus.LIMIT
    assert "keeps the goal stack within 3 goals (Limits.max_depth)" in result.reason


# Property: every blocks-world tower of three of four blocks is planned, the plan validates, and
# it is the faithful planner's plan whenever that planner finds one

BLOCKS = "ABCD"


@st.composite
def towers(draw: st.DrawFn) -> list[list[str]]:
    blocks = draw(st.permutations(BLOCKS))
    cuts = sorted(draw(st.sets(st.integers(1, len(BLOCKS) - 1))))
    bounds = [0, *cuts, len(BLOCKS)]
    return [list(blocks[i:j]) for i, j in zip(bounds, bounds[1:], strict=False)]


@settings(max_examples=40, deadline=None)
@given(towers(), st.permutations(BLOCKS))
def test_blocks_world_plans_validate(state: list[list[str]], goal: list[str]) -> None:
    conditions = ["Handempty"]
    for tower in state:  # bottom first
        conditions.append(f"Ontable({tower[0]})")
        conditions += [f"On({x},{y})" for y, x in zip(tower, tower[1:], strict=False)]
        conditions.append(f"Clear({tower[-1]})")
    rules = (EXAMPLES / "sussman" / "rules.txt").read_text()
    p = make_problem(rules, " ".join(conditions), f"Tower({goal[0]},{goal[1]},{goal[2]})")
    result = PLANNER.plan(p, Limits(max_iterations=20_000))
    assert_valid(p, result)
    faithful = FAITHFUL.plan(p)
    if faithful.solved:
        assert result.plan == faithful.plan
