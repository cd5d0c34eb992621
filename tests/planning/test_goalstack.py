"""The goal-stack planner of 2.3: rule selection, typed rules, where it must stop, and Cranfield."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from symbiont.planning.goalstack import GoalStackPlanner
from symbiont.planning.problem import Limits, PlanStatus
from symbiont.planning.validate import validate_plan

from conftest import CRANFIELD_SEED, ProblemFactory, load_example

PLANNER = GoalStackPlanner()

# 2.3.6: Via_a has PA 33% but PD 100% (its one met precondition is difficult);
# Via_b has PA 100% but PD 0%.
CHOICE = """
Via_a PRECONDITIONS: Hard Soft_1 Soft_2 END DELETE_LIST: END ADD_LIST: G END
Via_b PRECONDITIONS: Easy_1 Easy_2 END DELETE_LIST: END ADD_LIST: G END
Make_1 PRECONDITIONS: END DELETE_LIST: END ADD_LIST: Soft_1 END
Make_2 PRECONDITIONS: END DELETE_LIST: END ADD_LIST: Soft_2 END
"""


def test_highest_percent_difficult_wins_over_percent_achieved(problem_from: ProblemFactory) -> None:
    p = problem_from(CHOICE, "Hard Easy_1 Easy_2", "G", difficulties="Hard")
    assert PLANNER.plan(p).plan == ("Make_1", "Make_2", "Via_a")


def test_percent_achieved_decides_when_percent_difficult_ties(problem_from: ProblemFactory) -> None:
    p = problem_from(CHOICE, "Hard Easy_1 Easy_2", "G")
    assert PLANNER.plan(p).plan == ("Via_b",)


def test_first_rule_in_file_wins_a_full_tie(problem_from: ProblemFactory) -> None:
    rules = """
First PRECONDITIONS: A END DELETE_LIST: END ADD_LIST: G END
Second PRECONDITIONS: A END DELETE_LIST: END ADD_LIST: G END
"""
    assert PLANNER.plan(problem_from(rules, "A", "G")).plan == ("First",)


def test_percent_difficult_counts_only_met_preconditions(problem_from: ProblemFactory) -> None:
    # Via_x: met {Hard, Easy_1} -> PD 50%; Via_y: met {Hard} -> PD 100%, though PA is lower.
    rules = """
Via_x PRECONDITIONS: Hard Easy_1 END DELETE_LIST: END ADD_LIST: G END
Via_y PRECONDITIONS: Hard Hard_2 Soft_1 END DELETE_LIST: END ADD_LIST: G END
Make_1 PRECONDITIONS: END DELETE_LIST: END ADD_LIST: Soft_1 END
Make_h PRECONDITIONS: END DELETE_LIST: END ADD_LIST: Hard_2 END
"""
    p = problem_from(rules, "Hard Easy_1", "G", difficulties="Hard Hard_2")
    assert PLANNER.plan(p).plan == ("Make_h", "Make_1", "Via_y")


def test_typed_rule_selection_and_object_choice() -> None:
    job = load_example("pin-kitting")
    result = PLANNER.plan(job.problem)
    assert result.solved, result.reason
    # 'Presented' is difficult and met for the feeder's Small_pin_2: the feeder rule wins
    # for the #S_pin; a #L_pin goal cannot use it and Grasp takes the first L_pin object.
    assert result.plan[:2] == (
        "Move_Arm(Curr_Loc,Feeder:Hover_pos)",
        "Pick_from_feeder(Small_pin_2)",
    )
    assert "Grasp(Large_pin_1)" in result.plan
    assert not any("Pick_from_feeder(Large" in a for a in result.plan)
    assert result.plan[-1] == "Complete_Kit(Tray)"
    assert validate_plan(job.problem, [s.name for s in result.steps]).ok


def test_without_difficulties_percent_achieved_picks_the_feeder_too(
    problem_from: ProblemFactory,
) -> None:
    rules = Path(load_example("pin-kitting").inputs.rules or "").read_text()
    types = "Small_pin_1 S_pin\nSmall_pin_2 S_pin\nLarge_pin_1 L_pin\nGauge_1 Gauge\n"
    p = problem_from(
        rules, "Handempty Presented(Small_pin_2) Powered(Gauge_1)", "Grasped(#S_pin)", types
    )
    # Feeder: 2 of 3 preconditions met; Grasp: 1 of 3.
    assert PLANNER.plan(p).plan == (
        "Move_Arm(Curr_Loc,Feeder:Hover_pos)",
        "Pick_from_feeder(Small_pin_2)",
    )


def test_operator_without_preconditions_is_applied_at_once(problem_from: ProblemFactory) -> None:
    rules = "Find(*object) PRECONDITIONS: END DELETE_LIST: END ADD_LIST: Found(*object) END"
    result = PLANNER.plan(problem_from(rules, "Handempty", "Found(Lever)"))
    assert result.solved and result.plan == ("Find(Lever)",)


def test_goal_already_true_gives_empty_plan(problem_from: ProblemFactory) -> None:
    result = PLANNER.plan(
        problem_from("A PRECONDITIONS: END DELETE_LIST: END ADD_LIST: B END", "B", "B")
    )
    assert result.solved and result.plan == ()


def test_goal_variable_is_bound_by_the_plan(problem_from: ProblemFactory) -> None:
    rules = "Find(*object) PRECONDITIONS: END DELETE_LIST: END ADD_LIST: Found(*object) END"
    result = PLANNER.plan(problem_from(rules, "Found(Casing1)", "Found(*what)"))
    assert result.solved and str(result.goal) == "Found(Casing1)"


def test_undone_precondition_stops_naming_goal_operator_and_step(
    problem_from: ProblemFactory,
) -> None:
    rules = """
Both PRECONDITIONS: P Q END DELETE_LIST: END ADD_LIST: G END
Make_p PRECONDITIONS: END DELETE_LIST: END ADD_LIST: P END
Make_q PRECONDITIONS: END DELETE_LIST: P END ADD_LIST: Q END
"""
    result = PLANNER.plan(problem_from(rules, "Start", "G"))
    assert result.status is PlanStatus.NEEDS_BACKTRACKING
    assert result.plan == ("Make_p", "Make_q")
    assert result.reason.startswith("step 3: Both cannot be applied: its precondition P")
    assert "while achieving Q" in result.reason and "2.3.4" in result.reason


def test_no_operator_for_a_goal(problem_from: ProblemFactory) -> None:
    rules = "Op PRECONDITIONS: Missing(X) END DELETE_LIST: END ADD_LIST: G END"
    result = PLANNER.plan(problem_from(rules, "Start", "G"))
    assert result.status is PlanStatus.NEEDS_BACKTRACKING
    assert result.reason == (
        "step 1: no operator has an ADD LIST condition matching the goal Missing(X)"
        " (a precondition of Op)"
    )
    result = PLANNER.plan(problem_from(rules, "Start", "Other"))
    assert result.status is PlanStatus.NO_PLAN


def test_infinite_regress_is_detected(problem_from: ProblemFactory) -> None:
    # Nothing is grasped and the hand is not empty: Handempty needs Release, which needs a
    # grasped object, which needs Grasp, which needs Handempty again.
    rules = (CRANFIELD_SEED / "rules.txt").read_text()
    result = PLANNER.plan(problem_from(rules, "At(Hand,Starting_Loc)", "Grasped(Lever)"))
    assert result.status is PlanStatus.NEEDS_BACKTRACKING
    assert "recurs on its own goal stack" in result.reason
    assert "Handempty <- Grasped(*object) <- Handempty" in result.reason


def test_limits_end_planning_with_a_reason(problem_from: ProblemFactory) -> None:
    rules = (CRANFIELD_SEED / "rules.txt").read_text()
    state = (CRANFIELD_SEED / "initial-disassembled.txt").read_text()
    result = PLANNER.plan(
        problem_from(rules, state, "Assembled(Benchmark)"), Limits(max_iterations=50)
    )
    assert result.status is PlanStatus.LIMIT and "50 goal-stack cycles" in result.reason


def test_release_binds_its_object_from_the_world_model() -> None:
    # Handempty is achieved by Release(*object); Grasped(*object) is true of Casing1 (2.3.1 b)
    result = PLANNER.plan(load_example("cranfield").problem)
    assert result.plan[6] == "Release(Casing1)"


# The Cranfield oracles (Appendices B and C, corrected as in the seed README)


def test_cranfield_assembly_plan_is_appendix_b() -> None:
    result = PLANNER.plan(load_example("cranfield").problem)
    assert result.solved
    expected = (CRANFIELD_SEED / "expected-plan-assembled.txt").read_text().split()
    assert len(expected) == 119
    assert list(result.plan) == expected


def test_cranfield_rules_are_appendix_a_verbatim() -> None:
    from conftest import EXAMPLES

    assert (EXAMPLES / "cranfield" / "rules.txt").read_bytes() == (
        CRANFIELD_SEED / "rules.txt"
    ).read_bytes()


@pytest.mark.parametrize("example", ["cranfield", "cranfield-disassembly", "pin-kitting"])
def test_example_plans_are_valid(example: str) -> None:
    job = load_example(example)
    result = PLANNER.plan(job.problem)
    assert result.solved, result.reason
    validation = validate_plan(job.problem, [s.name for s in result.steps])
    assert validation.ok, validation.reason


def test_cranfield_disassembly_from_assembled_state() -> None:
    job = load_example("cranfield-disassembly")
    result = PLANNER.plan(job.problem)
    assert result.plan[-1] == "Complete_Disassembly(Benchmark)"
    assert len(result.plan) == 119
    final = validate_plan(job.problem, [s.name for s in result.steps]).final_state
    assert "Disassembled(Benchmark)" in map(str, final)
    assert "Assembled(Benchmark)" not in map(str, final)


def test_cranfield_emt_first_rows_are_appendix_c() -> None:
    from symbiont.interface.render import emt_json
    from symbiont.planning.emt import build_emt

    expected = json.loads((CRANFIELD_SEED / "expected-emt-appendix-c.json").read_text())
    rows = emt_json(build_emt(PLANNER.plan(load_example("cranfield").problem).steps), rows=True)
    got = [{k: r[k] for k in ("subtask", "preconditions", "continuing")} for r in rows[:14]]
    assert got == expected
