"""Classic STRIPS domains in the report's language (2.2.1): gripper and blocksworld.

Each example mirrors a PDDL task in ``tests/fixtures/classic/`` whose optimal plan length is
known (derived in the example's ``job.toml``, and found by Fast Downward's A* with LM-cut). The
report's goal is one condition (2.2.2), so each example ends with a goal operator, as Cranfield
ends with ``Complete_Assembly``: our plans are one step longer than the PDDL plans.
"""

from __future__ import annotations

import importlib.util
import re
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

from symbiont.planners import PLANNERS
from symbiont.planning.problem import Limits, PlanningProblem, PlanResult, PlanStatus
from symbiont.planning.validate import validate_plan

from conftest import REPO, load_example, make_problem

PDDL = REPO / "tests" / "fixtures" / "classic"
LIMITS = Limits(max_seconds=120)


@dataclass(frozen=True, slots=True)
class Classic:
    example: str
    domain: str
    task: str
    optimal: int
    """Actions in an optimal PDDL plan; our optimal plan adds the goal operator."""
    goal_operator: str


GRIPPER_4 = Classic("gripper", "gripper-domain.pddl", "gripper-4.pddl", 11, "Deliver_All")
GRIPPER_6 = Classic("gripper-6", "gripper-domain.pddl", "gripper-6.pddl", 17, "Deliver_All")
BLOCKS_8 = Classic("blocksworld", "blocks-domain.pddl", "blocks-8-1.pddl", 20, "Complete_Stacking")

slow = pytest.mark.slow
CLASSICS = [
    pytest.param(GRIPPER_4, id="gripper"),
    pytest.param(GRIPPER_6, id="gripper-6", marks=slow),  # optimal: ~1,250 expansions
    pytest.param(BLOCKS_8, id="blocksworld", marks=slow),  # optimal ~1,050, search ~180,000
]
SOLVED_BY = [
    pytest.param(GRIPPER_4, "goalstack", id="gripper-goalstack"),
    pytest.param(GRIPPER_4, "search", id="gripper-search"),
    pytest.param(GRIPPER_4, "optimal", id="gripper-optimal"),
    pytest.param(GRIPPER_6, "goalstack", id="gripper-6-goalstack"),
    pytest.param(GRIPPER_6, "search", id="gripper-6-search"),
    pytest.param(GRIPPER_6, "optimal", id="gripper-6-optimal", marks=slow),
    pytest.param(BLOCKS_8, "search", id="blocksworld-search", marks=slow),
    pytest.param(BLOCKS_8, "optimal", id="blocksworld-optimal", marks=slow),
]


class Runs:
    """Each planner's result on each example, planned once for the whole module."""

    def __init__(self) -> None:
        self._done: dict[tuple[str, str], tuple[PlanningProblem, PlanResult]] = {}

    def __call__(self, classic: Classic, planner: str) -> tuple[PlanningProblem, PlanResult]:
        key = (classic.example, planner)
        if key not in self._done:
            problem = load_example(classic.example).problem
            self._done[key] = (problem, PLANNERS[planner].plan(problem, LIMITS))
        return self._done[key]


@pytest.fixture(scope="module")
def runs() -> Runs:
    return Runs()


@pytest.mark.parametrize("classic", CLASSICS)
def test_optimal_plan_has_the_known_length(classic: Classic, runs: Runs) -> None:
    _, result = runs(classic, "optimal")
    assert result.solved, result.reason
    assert len(result.steps) == classic.optimal + 1
    assert result.steps[-1].name.name == classic.goal_operator


@pytest.mark.parametrize("classic", CLASSICS)
def test_search_solves(classic: Classic, runs: Runs) -> None:
    _, result = runs(classic, "search")
    assert result.solved, result.reason
    assert len(result.steps) >= classic.optimal + 1


@pytest.mark.parametrize(("classic", "planner"), SOLVED_BY)
def test_every_plan_validates(classic: Classic, planner: str, runs: Runs) -> None:
    problem, result = runs(classic, planner)
    assert result.solved, result.reason
    validation = validate_plan(problem, [s.name for s in result.steps])
    assert validation.ok, validation.reason


@pytest.mark.parametrize(("classic", "balls"), [(GRIPPER_4, 4), (GRIPPER_6, 6)], ids=["4", "6"])
def test_goal_stack_carries_one_ball_per_trip(classic: Classic, balls: int, runs: Runs) -> None:
    # The goal stack takes Deliver_All's preconditions one at a time (2.3): pick, move, drop and
    # move back for each ball but the last, 4n - 1 actions, and the goal operator.
    _, result = runs(classic, "goalstack")
    assert result.solved, result.reason
    assert len(result.steps) == 4 * balls - 1 + 1
    assert [s.name.name for s in result.steps[:4]] == ["Pick", "Move", "Drop", "Move"]


def test_goal_stack_regresses_with_pddl_precondition_order() -> None:
    # PDDL's Move tests (room ?from) first. With Room(*from) first the goal stack binds *from
    # to the first room of the world model, Rooma (2.3.1), so bringing the robot back to Rooma
    # from Roomb needs At_robby(Rooma) itself: an infinite regress, which it must stop at.
    folder = REPO / "examples" / "gripper"
    rules = (folder / "rules.txt").read_text()
    written = re.search(r"Move\(\*from,\*to\)\s+PRECONDITIONS:.*?END", rules, re.S)
    assert written, rules
    pddl_order = "Move(*from,*to) PRECONDITIONS: Room(*from) Room(*to) At_robby(*from) END"
    rules = rules.replace(written[0], pddl_order)
    problem = make_problem(
        rules,
        (folder / "state.txt").read_text(),
        "Delivered(Balls)",
        (folder / "types.txt").read_text(),
    )
    assert [str(p) for p in problem.rules.named("Move")[0].preconditions] == [
        "Room(*from)",
        "Room(*to)",
        "At_robby(*from)",
    ]
    result = PLANNERS["goalstack"].plan(problem, LIMITS)
    assert result.status is PlanStatus.NEEDS_BACKTRACKING
    assert re.search(r"At_robby\(Rooma\).*infinite regress", result.reason), result.reason
    assert result.plan == ("Pick(Ball1,Rooma,Left)", "Move(Rooma,Roomb)", "Drop(Ball1,Roomb,Left)")
    assert PLANNERS["search"].plan(problem, LIMITS).solved


def test_goal_stack_needs_backtracking_on_blocksworld(runs: Runs) -> None:
    # E sits on C, which ends at the top of the tower. Taking the goals bottom up, the goal
    # stack builds A..D on E, then must clear C for On(C,D) and takes the tower down: On(A,E)
    # is undone before Complete_Stacking applies, and it does not backtrack (2.3.4).
    problem, result = runs(BLOCKS_8, "goalstack")
    assert result.status is PlanStatus.NEEDS_BACKTRACKING
    assert re.search(
        r"Complete_Stacking\(Goal\).*On\(A,E\).*false.*On\(C,D\).*2\.3\.4", result.reason
    ), result.reason
    # the partial plan is executable; only the goal does not hold after it
    validation = validate_plan(problem, [s.name for s in result.steps])
    assert validation.failed_step == len(result.steps) + 1, validation.reason
    assert validation.condition == problem.goal


def _pddl_action(step: str) -> str:
    """``Pick_up(C)`` as PDDL names it: ``(pick-up c)``."""
    match = re.fullmatch(r"(\w+)\((.*)\)", step)
    assert match, step
    words = [match[1].replace("_", "-"), *match[2].split(",")]
    return f"({' '.join(words).lower()})"


@pytest.mark.parametrize(("classic", "planner"), SOLVED_BY)
def test_every_plan_solves_the_pddl_task(classic: Classic, planner: str, runs: Runs) -> None:
    pytest.importorskip("pyperplan")
    from pyperplan import grounding
    from pyperplan.pddl.parser import Parser

    parser = Parser(str(PDDL / classic.domain), str(PDDL / classic.task))
    task = grounding.ground(parser.parse_problem(parser.parse_domain()))
    operators = {o.name: o for o in task.operators}
    _, result = runs(classic, planner)
    state = task.initial_state
    for step in result.plan[:-1]:
        operator = operators[_pddl_action(step)]
        assert operator.applicable(state), step
        state = operator.apply(state)
    assert task.goal_reached(state)


@pytest.mark.parametrize("classic", [GRIPPER_4, GRIPPER_6, BLOCKS_8], ids=lambda c: c.example)
def test_fast_downward_finds_the_same_optimum(classic: Classic, tmp_path: Path) -> None:
    spec = importlib.util.find_spec("up_fast_downward")
    if spec is None or spec.origin is None:
        pytest.skip("Fast Downward (the 'fd' extra) is not installed")
    driver = Path(spec.origin).parent / "downward" / "fast-downward.py"
    plan = tmp_path / "plan"
    subprocess.run(
        [
            sys.executable,
            str(driver),
            "--plan-file",
            str(plan),
            str(PDDL / classic.domain),
            str(PDDL / classic.task),
            "--search",
            "astar(lmcut())",
        ],
        cwd=tmp_path,
        check=True,
        capture_output=True,
    )
    actions = [line for line in plan.read_text().splitlines() if not line.startswith(";")]
    assert len(actions) == classic.optimal
