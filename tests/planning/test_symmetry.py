"""Interchangeable objects and A* over orbits (``symbiont.planning.symmetry``, issue 9).

Bounded by expansions, never by time. The optimal lengths are Fast Downward A* + LM-cut's on
the same tasks (``benchmarks/README.md``), plus the ``Reach_goal`` step of a conjunctive goal.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from symbiont.language.terms import ObjectTypes, RuleSet
from symbiont.pddl.importer import read_pddl
from symbiont.planning.best_first import Budget, Successors, astar
from symbiont.planning.grounding import GroundTask, ground
from symbiont.planning.heuristics import Goal
from symbiont.planning.problem import Limits, PlanningProblem
from symbiont.planning.search import OptimalPlanner
from symbiont.planning.symmetry import Symmetry, find
from symbiont.planning.validate import validate_plan

from conftest import ProblemFactory, make_problem

IPC = Path(__file__).resolve().parent.parent / "fixtures" / "ipc"
FD_OPTIMAL = {"gripper/task01": 11, "gripper/task02": 17, "gripper/task03": 23,
              "gripper/task04": 29, "gripper/task05": 35, "logistics/task04": 27}  # fmt: skip


def _ipc(name: str) -> PlanningProblem:
    domain, task = name.split("/")
    job = read_pddl(IPC / domain / "domain.pddl", IPC / domain / f"{task}.pddl")
    return PlanningProblem(
        RuleSet(job.rules), job.state, job.goal, ObjectTypes.from_pairs(list(job.types))
    )


def _task(problem: PlanningProblem) -> tuple[GroundTask, Goal]:
    task = ground(problem, costs=problem.cost_of())
    return task, tuple(frozenset((g,)) for g in task.goal)


def _symmetry(problem: PlanningProblem) -> tuple[GroundTask, Goal, Symmetry | None]:
    task, goal = _task(problem)
    return task, goal, find(task.atoms, task.actions, task.init, goal)


def test_the_balls_and_the_grippers_of_gripper_are_interchangeable() -> None:
    _, _, symmetry = _symmetry(_ipc("gripper/task01"))
    assert symmetry is not None
    assert set(symmetry.objects) == {("ball1", "ball2", "ball3", "ball4"), ("left", "right")}


def test_states_that_differ_by_a_renaming_have_one_representative() -> None:
    task, _, symmetry = _symmetry(_ipc("gripper/task02"))
    assert symmetry is not None
    succ = Successors(task.actions)
    successors = [succ.apply(task.init, a) for a in succ.applicable(task.init)]
    picks = [str(task.actions[a]) for a in succ.applicable(task.init)]
    assert sum(p.startswith("pick(") for p in picks) == 12  # 6 balls, 2 grippers
    representatives = {symmetry.canonical(s)[0] for s in successors}
    assert len(set(successors)) == 14  # 12 picks, the move, the move to where it is
    assert len(representatives) == 3  # a ball in a gripper, the other room, no change


def test_an_atom_joining_two_objects_keeps_them_apart(problem_from: ProblemFactory) -> None:
    """Swapping A and B maps this task onto itself, but ``on(A,B)`` mentions both: a class
    whose renaming would need graph canonisation is not used."""
    problem = problem_from(
        """stack(*a,*b)
    PRECONDITIONS: clear(*a) clear(*b) END
    DELETE_LIST: clear(*b) END
    ADD_LIST: on(*a,*b) END
tower(*a,*b)
    PRECONDITIONS: on(*a,*b) END
    DELETE_LIST: END
    ADD_LIST: Tower END
""",
        "clear(A)\nclear(B)\n",
        "Tower",
    )
    _, _, symmetry = _symmetry(problem)
    assert symmetry is None
    result = OptimalPlanner().plan(problem, Limits(max_iterations=100))
    assert result.solved and len(result.steps) == 2


def test_an_object_a_rule_names_is_not_interchangeable(problem_from: ProblemFactory) -> None:
    problem = problem_from(
        """carry(*x)
    PRECONDITIONS: here(*x) END
    DELETE_LIST: here(*x) END
    ADD_LIST: there(*x) END
lift(Box2)
    PRECONDITIONS: here(Box2) END
    DELETE_LIST: here(Box2) END
    ADD_LIST: there(Box2) END
finish
    PRECONDITIONS: there(Box1) there(Box2) there(Box3) END
    DELETE_LIST: END
    ADD_LIST: Done END
""",
        "here(Box1)\nhere(Box2)\nhere(Box3)\n",
        "Done",
    )
    _, _, symmetry = _symmetry(problem)
    assert symmetry is not None
    assert symmetry.objects == (("Box1", "Box3"),)


@pytest.mark.parametrize("name", ["gripper/task01", "gripper/task02"])
def test_orbit_search_finds_an_optimal_plan_with_fewer_expansions(name: str) -> None:
    problem = _ipc(name)
    task, goal, symmetry = _symmetry(problem)
    assert symmetry is not None
    runs = {}
    for sym in (None, symmetry):
        budget = Budget(Limits(max_iterations=5_000))
        outcome = astar(task.actions, len(task.atoms), task.init, goal, budget, symmetry=sym)
        assert outcome.path is not None
        plan = [task.actions[a].step.name for a in outcome.path]
        assert validate_plan(problem, plan).ok
        runs[sym is not None] = (len(plan), budget.expanded)
    assert runs[True][0] == runs[False][0] == FD_OPTIMAL[name] + 1
    assert runs[True][1] * 3 < runs[False][1]  # 16 for 83; 28 for 1,250


@pytest.mark.parametrize("name", ["gripper/task03", "gripper/task04", "gripper/task05",
                                  "logistics/task04"])  # fmt: skip
def test_optimal_solves_what_it_could_not_before(name: str) -> None:
    """Without symmetry gripper task03 took 10,305 expansions, task04/05 over 60,000."""
    problem = _ipc(name)
    result = OptimalPlanner().plan(problem, Limits(max_iterations=1_000))
    assert result.solved, result.reason
    assert validate_plan(problem, [s.name for s in result.steps]).ok
    assert len(result.steps) == FD_OPTIMAL[name] + 1


# -- random tasks with interchangeable objects: orbit search against plain A* ---------------

_LITERALS = ("P(*x)", "Q(*x)", "R(*x)", "P(*y)", "Q(*y)", "R(*y)", "S(*x,*y)", "Hold", "Free")


@st.composite
def symmetric_jobs(draw: st.DrawFn) -> tuple[str, str, str]:
    """Rules without constants, a state and a goal alike for every object: the objects are
    interchangeable unless the rules join them (``S(*x,*y)``)."""
    objects = [f"O{i}" for i in range(1, draw(st.integers(2, 4)) + 1)]
    rules = []
    for n in range(draw(st.integers(1, 3))):
        pre, delete, add = (
            draw(st.lists(st.sampled_from(_LITERALS), min_size=low, max_size=3, unique=True))
            for low in (0, 0, 1)
        )
        params = "(*x,*y)" if any("*y" in c for c in (*pre, *delete, *add)) else "(*x)"
        rules.append(
            f"Op{n}{params} PRECONDITIONS: {' '.join(pre)} END"
            f" DELETE_LIST: {' '.join(delete)} END ADD_LIST: {' '.join(add)} END"
        )
    goal_of = draw(st.sampled_from(("P", "Q", "R")))
    rules.append(
        "Finish PRECONDITIONS: "
        + " ".join(f"{goal_of}({o})" for o in objects)
        + " END DELETE_LIST: END ADD_LIST: Done END"
    )
    held = draw(st.lists(st.sampled_from(("P", "Q", "R")), unique=True))
    state = [f"{p}({o})" for p in held for o in objects]
    state += ["Cell_ready", *draw(st.lists(st.sampled_from(("Hold", "Free")), unique=True))]
    return "\n".join(rules), "\n".join(state), "Done"


@settings(max_examples=300, deadline=None, database=None, derandomize=True)
@given(symmetric_jobs())
def test_orbit_search_agrees_with_plain_a_star(job: tuple[str, str, str]) -> None:
    problem = make_problem(*job)
    task, goal, symmetry = _symmetry(problem)
    lengths = []
    for sym in (None, symmetry):
        budget = Budget(Limits(max_iterations=3_000))
        outcome = astar(task.actions, len(task.atoms), task.init, goal, budget, symmetry=sym)
        if outcome.limit:
            return
        if outcome.path is not None:
            plan = [task.actions[a].step.name for a in outcome.path]
            assert validate_plan(problem, plan).ok, plan
        lengths.append(None if outcome.path is None else len(outcome.path))
    assert lengths[0] == lengths[1]
