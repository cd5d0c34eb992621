"""The goal-directed grounding is sound: issue 9's two minimal jobs and the constructs of 2.2.

Every job here has a plan; each planner over the ground task (``search``, ``optimal``, Fast
Downward on the export) must find one that validates, and ``export-pddl`` must write its actions.
"""

from __future__ import annotations

import pytest

from symbiont.pddl.export import export_pddl
from symbiont.pddl.fast_downward import FD_PLANNERS, fast_downward_available
from symbiont.planning.grounding import ground, universe
from symbiont.planning.problem import Limits, PlanningProblem, PlanStatus
from symbiont.planning.search import OptimalPlanner, SearchPlanner
from symbiont.planning.validate import validate_plan

from conftest import make_problem


def rule(header: str, pre: str, add: str, delete: str = "") -> str:
    return f"{header} PRECONDITIONS: {pre} END DELETE_LIST: {delete} END ADD_LIST: {add} END\n"


# issue 9, cause 1: relevance waited on reachability (standing_on(*r) is not reachable yet)
CLIMB = (
    rule("climb(*r)", "standing_on(*r)", "At_top")
    + rule("mount(*r)", "rung(*r)", "standing_on(*r)"),
    "rung(R1)",
    "At_top",
    ["mount(R1)", "climb(R1)"],
)
# issue 9, cause 2: two ADD conditions of one name (the done-key did not say which matched)
LINK = (
    rule("link(*a,*b)", "rung(*a) rung(*b)", "linked(*a,*a) linked(*a,*b)"),
    "rung(R1) rung(R2)",
    "linked(R1,R2)",
    ["link(R1,R2)"],
)
JOBS = {
    "climb": CLIMB,
    "link": LINK,
    # the same as climb with the precondition that binds *r written last
    "climb-late-binding": (
        rule("climb(*r,*s)", "standing_on(*r) rung(*s) next(*s,*r)", "At_top")
        + rule("mount(*r)", "rung(*r)", "standing_on(*r)"),
        "rung(R1) rung(R2) next(R1,R2)",
        "At_top",
        ["mount(R2)", "climb(R2,R1)"],
    ),
    # a chain of static facts binds the variable only through other variables
    "static-chain": (
        rule("go(*a,*c)", "at(*a) road(*a,*b) road(*b,*c) open(*c)", "at(*c)", "at(*a)")
        + rule("unlock(*c)", "key(*c)", "open(*c)"),
        "at(X) road(X,Y) road(Y,Z) key(Z)",
        "at(Z)",
        ["unlock(Z)", "go(X,Z)"],
    ),
    # a variable that no goal and no precondition binds ranges over the universe
    "free-variable": (
        rule("pick(*o)", "", "held(*o)") + rule("win", "held(*o) prize(*o)", "Won"),
        "prize(Cup)",
        "Won",
        ["pick(Cup)", "win"],
    ),
    # string-built names (2.3.7) both ways: built from a bound name, stripped from the goal
    "string-built": (
        rule("move(*to)", "", "at(*to)", "at(-)")
        + rule("grasp(*o)", "at(*o:Hover) seen(*o)", "grasped(*o)")
        + rule("look(*p)", "at(*p>Cam)", "seen(*p)"),
        "at(Start)",
        "grasped(Peg)",
        ["move(Peg>Cam)", "look(Peg)", "move(Peg:Hover)", "grasp(Peg)"],
    ),
    # typed parameters (2.2.4) and a '-' precondition
    "typed-wildcard": (
        rule("load(#Box,*t)", "on_floor(#Box) truck(*t) parked(*t,-)", "in(#Box,*t)")
        + rule("park(*t)", "truck(*t)", "parked(*t,Dock)"),
        "on_floor(B1) truck(T1)",
        "in(B1,T1)",
        ["park(T1)", "load(B1,T1)"],
    ),
}
TYPES = {"typed-wildcard": "B1 Box\n"}


def problem_of(name: str) -> PlanningProblem:
    rules, state, goal, _ = JOBS[name]
    return make_problem(rules, state, goal, TYPES.get(name))


def check(problem: PlanningProblem, steps: tuple[object, ...], length: int) -> None:
    names = [s.name for s in steps]  # type: ignore[attr-defined]
    assert validate_plan(problem, names).ok, names
    assert len(names) == length


@pytest.mark.parametrize("name", sorted(JOBS))
def test_every_relevant_action_is_ground(name: str) -> None:
    problem = problem_of(name)
    task = ground(problem)
    headers = {str(a.step.name) for a in task.actions}
    assert set(JOBS[name][3]) <= headers


@pytest.mark.parametrize("planner", [SearchPlanner(), OptimalPlanner()], ids=["search", "optimal"])
@pytest.mark.parametrize("name", sorted(JOBS))
def test_search_planners_solve_them(name: str, planner: SearchPlanner) -> None:
    problem = problem_of(name)
    result = planner.plan(problem, Limits(max_iterations=10_000))
    assert result.status is PlanStatus.SOLVED, result.reason
    check(problem, result.steps, len(JOBS[name][3]))


@pytest.mark.skipif(not fast_downward_available(), reason="Fast Downward not installed")
@pytest.mark.parametrize("planner", ["fd", "fd-optimal"])
@pytest.mark.parametrize("name", ["climb", "link", "string-built"])
def test_fast_downward_solves_them(name: str, planner: str) -> None:
    problem = problem_of(name)
    result = FD_PLANNERS[planner].plan(problem)
    assert result.status is PlanStatus.SOLVED, result.reason
    check(problem, result.steps, len(JOBS[name][3]))


@pytest.mark.parametrize("name", ["climb", "link"])
def test_export_writes_the_actions(name: str) -> None:
    export = export_pddl(problem_of(name))
    for action in JOBS[name][3]:
        assert f"(:action {action.replace('(', '--').replace(',', '--').rstrip(')')}" in (
            export.domain_text
        )


def test_the_universe_strips_and_builds_names() -> None:
    terms = universe(problem_of("string-built"))
    assert {"Start", "Peg", "Peg:Hover", "Peg>Cam", "Start>Cam"} <= terms.terms
    assert terms.texts == {":Hover", ">Cam"}
    assert not terms.complete  # rules build names, and move's *to is bound by no precondition
    assert universe(problem_of("link")).complete


def test_names_the_rules_could_build_without_end_stay_finite() -> None:
    # nest(*a) adds box(*a>in) for ever; the universe holds what a plan over it needs
    problem = make_problem(rule("nest(*a)", "box(*a)", "box(*a>in)"), "box(A)", "box(A>in>in)")
    task = ground(problem)
    assert {str(a.step.name) for a in task.actions} == {"nest(A)", "nest(A>in)"}
    result = SearchPlanner().plan(problem)
    assert result.solved and [str(s.name) for s in result.steps] == ["nest(A)", "nest(A>in)"]


def test_unsolvable_is_said_only_when_proved() -> None:
    # every variable in a precondition, no built names: the ground task decides
    closed = make_problem(
        rule("link(*a,*b)", "rung(*a) rung(*b)", "linked(*a,*b)"), "rung(R1)", "linked(R1,R2)"
    )
    result = SearchPlanner().plan(closed)
    assert result.status is PlanStatus.UNSOLVABLE
    assert "cannot be reached" in result.reason
    # pick(*o) can pick anything: no plan over the universe is no proof
    open_ = make_problem(
        rule("pick(*o)", "", "held(*o)") + rule("win", "held(*o) prize(*o)", "Won"),
        "rung(R1)",
        "Won",
    )
    for planner in (SearchPlanner(), OptimalPlanner()):
        result = planner.plan(open_)
        assert result.status is PlanStatus.NO_PLAN, result.reason
        assert "no plan found for Won over its universe of 1 terms" in result.reason
