"""Goal-directed grounding and the search planners (issue 3)."""

from __future__ import annotations

from pathlib import Path

import pytest

from symbiont.job import load_job, read_job_file
from symbiont.planning.best_first import Budget, astar, uniform_cost
from symbiont.planning.grounding import GroundAction, ground
from symbiont.planning.heuristics import RelaxedTask, h_add, h_ff, h_lmcut, h_max
from symbiont.planning.problem import Limits, PlanStatus
from symbiont.planning.search import OptimalPlanner, SearchPlanner
from symbiont.planning.validate import validate_plan

from conftest import CRANFIELD_SEED, EXAMPLES, ProblemFactory, load_example


def test_cranfield_grounds_what_the_goal_may_need() -> None:
    task = ground(load_example("cranfield").problem)
    names = {str(a) for a in task.atoms}
    # string-built names of 2.3.7 are found from the goal
    assert "At(Hand,Casing_1_center_hole>Hover_pos)" in names
    assert "Found(Casing_1_center_hole>Hover_pos)" in names
    assert "At(Hand,Peg:Hover_pos)" in names
    kinds: dict[str, int] = {}
    for a in task.actions:
        kinds[a.step.name.name] = kinds.get(a.step.name.name, 0) + 1
    # the goal fixes what is Placed and Inserted; Release adds Handempty, which Grasp needs, so
    # every name of the job's 55 that Find and Move_Arm can reach may be grasped and released,
    # but picking up what no goal needs and putting it down is a detour (planning/prune.py):
    # the 17 parts are grasped, their 17 places and 17 holes found and moved to
    assert task.universe == 165 and not task.complete
    assert kinds == {
        "Find": 34,
        "Move_Arm": 34,
        "Grasp": 17,
        "Release": 17,
        "Place": 4,
        "Insert": 13,
        "Complete_Assembly": 1,
    }
    assert [str(task.atoms[g]) for g in task.goal] == ["Assembled(Benchmark)"]


def test_wildcard_delete_removes_every_tracked_match() -> None:
    task = ground(load_example("cranfield").problem)
    move = next(a for a in task.actions if a.step.name.name == "Move_Arm")
    deleted = {str(task.atoms[i]) for i in move.delete}
    assert len(deleted) == 34 and all(d.startswith("At(Hand,") for d in deleted)


def test_typed_variables_range_over_their_objects() -> None:
    task = ground(load_example("pin-kitting").problem)
    picks = sorted(str(a) for a in task.actions if a.step.name.name == "Pick_from_feeder")
    # only the presented small pin can be picked from the feeder; no large pin ever
    assert picks == ["Pick_from_feeder(Small_pin_2)"]
    kits = {str(a) for a in task.actions if a.step.name.name == "Complete_Kit"}
    assert kits == {"Complete_Kit(Tray)"}


def test_heuristics_on_the_initial_state() -> None:
    task = ground(load_example("cranfield").problem)
    relaxed = RelaxedTask.of(task)
    s = frozenset(task.init)
    assert h_max(relaxed, s).value == 4  # Find/Move_Arm, Grasp, Insert, Complete_Assembly
    assert h_lmcut(relaxed, s).value == h_ff(relaxed, s).value == 103
    assert h_add(relaxed, s).value >= h_ff(relaxed, s).value
    assert h_ff(relaxed, s).preferred  # Find and Move_Arm are applicable at once


def test_search_plans_cranfield_in_the_optimal_length() -> None:
    job = load_example("cranfield")
    result = SearchPlanner().plan(job.problem)
    assert result.solved and len(result.steps) == 119
    assert validate_plan(job.problem, [s.name for s in result.steps]).ok


@pytest.mark.parametrize("example", ["cranfield", "cranfield-disassembly", "pin-kitting"])
def test_search_plans_validate(example: str) -> None:
    job = load_example(example)
    result = SearchPlanner().plan(job.problem)
    assert result.solved, result.reason
    assert validate_plan(job.problem, [s.name for s in result.steps]).ok


def test_optimal_pin_kitting() -> None:
    job = load_example("pin-kitting")
    result = OptimalPlanner().plan(job.problem)
    assert result.solved and len(result.steps) == 12
    assert validate_plan(job.problem, [s.name for s in result.steps]).ok


def test_durations_make_optimal_minimise_time(tmp_path: Path) -> None:
    folder = tmp_path / "kit"
    folder.mkdir()
    for f in (EXAMPLES / "pin-kitting").iterdir():
        (folder / f.name).write_bytes(f.read_bytes())
    with (folder / "job.toml").open("a") as toml:
        toml.write("\n[durations]\nPick_from_feeder = 30\nMove_Arm = 2\nGrasp = 2\n")
    job = load_job(read_job_file(folder))
    result = OptimalPlanner().plan(job.problem)
    assert result.solved
    # the slow feeder is avoided: a small pin comes from its bin (Find, Move_Arm, Grasp); the
    # sound grounding (issue 9) can Find either small pin, so which one is a tie
    assert not any(a.startswith("Pick_from_feeder") for a in result.plan)
    assert any(a.startswith("Grasp(Small_pin_") for a in result.plan)
    seconds = sum(dict(job.problem.durations).get(s.name.name, 1.0) for s in result.steps)
    # 13 actions: 4 Move_Arm and 2 Grasp at 2 s, 7 others at 1 s; the feeder costs 32 s more
    assert len(result.steps) == 13 and seconds == 4 * 2 + 2 * 2 + 7 * 1


def test_unreachable_goal_is_no_plan(problem_from: ProblemFactory) -> None:
    rules = (CRANFIELD_SEED / "rules.txt").read_text()
    problem = problem_from(rules, "At(Hand,Start)", "Grasped(Lever)")
    for planner in (SearchPlanner(), OptimalPlanner()):
        result = planner.plan(problem)
        assert result.status is PlanStatus.NO_PLAN
        assert "Grasped(Lever)" in result.reason


def test_dead_end_of_the_stages_falls_back_to_whole_search(problem_from: ProblemFactory) -> None:
    # Both goals share one resource that the first stage would use up if it took Use_a.
    rules = """
Goal PRECONDITIONS: A B END DELETE_LIST: END ADD_LIST: Done END
Use_a PRECONDITIONS: Token END DELETE_LIST: Token END ADD_LIST: A END
Cheap_b PRECONDITIONS: Token END DELETE_LIST: Token END ADD_LIST: B END
Slow_a1 PRECONDITIONS: END DELETE_LIST: END ADD_LIST: A1 END
Slow_a PRECONDITIONS: A1 END DELETE_LIST: END ADD_LIST: A END
"""
    problem = problem_from(rules, "Token", "Done")
    result = SearchPlanner().plan(problem)
    assert result.solved
    assert validate_plan(problem, [s.name for s in result.steps]).ok
    assert result.plan[-1] == "Goal"


def test_limits_stop_search_with_a_reason() -> None:
    job = load_example("cranfield")
    result = OptimalPlanner().plan(job.problem, Limits(max_iterations=3))
    assert result.status is PlanStatus.LIMIT and "3 expansions" in result.reason
    result = OptimalPlanner().plan(job.problem, Limits(max_seconds=0.2))
    assert result.status is PlanStatus.LIMIT and "0.2 s" in result.reason


def test_uniform_cost_finds_the_cheapest_plan_of_a_focus() -> None:
    """The stages' blind search (issue 9): least cost, not fewest steps; a cap gives up."""
    step = SearchPlanner().plan(load_example("cranfield").problem).steps[0]
    # atoms 0 (start), 1, 2 (goal): 0 -> 2 directly costs 5, through 1 costs 1 + 1
    actions = [
        GroundAction(step, (0,), (2,), (0,), 5.0),
        GroundAction(step, (0,), (1,), (0,), 1.0),
        GroundAction(step, (1,), (2,), (1,), 1.0),
    ]
    goal = (frozenset((2,)),)
    found = uniform_cost(actions, frozenset((0,)), goal, Budget(Limits()), 256)
    assert found is not None and found.path == (1, 2)
    best = astar(actions, 3, frozenset((0,)), goal, Budget(Limits()))
    assert best.path == found.path
    assert uniform_cost(actions, frozenset((0,)), goal, Budget(Limits()), 1) is None
    assert uniform_cost(actions[1:2], frozenset((0,)), goal, Budget(Limits()), 256).path is None
