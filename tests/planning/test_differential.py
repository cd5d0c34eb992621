"""Differential tests of every planner (issue 9): random small jobs, a breadth-first referee.

Random jobs in the report's language (string-built names, ``-`` parameters, ``#Type`` and free
variables) and random STRIPS PDDL tasks read by ``symbiont.pddl``'s importer. For each:

* every plan any planner returns validates (``planning/validate.py``);
* no planner proves unsolvable (``PlanStatus.UNSOLVABLE``) what another planner solves;
* the referee -- a breadth-first search over the whole ground task, every rule instantiated with
  every term of the job's universe (``grounding.universe``), written here apart from the
  grounding -- decides tiny tasks: when it finds a plan, ``search`` and ``optimal`` find one (the
  grounding lost nothing), ``optimal``'s is as short as the referee's; when it finds none, no
  planner may plan within the universe, and with a complete universe none may plan at all.

``SYMBIONT_DIFFERENTIAL_EXAMPLES`` sets how many jobs of each kind (``make fuzz`` runs many).
"""

from __future__ import annotations

import itertools
import os
import tempfile
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from symbiont.language.terms import Condition, ObjectTypes, RuleSet, Variable, VarRef, Wildcard
from symbiont.pddl.fast_downward import FD_PLANNERS, fast_downward_available
from symbiont.pddl.importer import read_pddl
from symbiont.planning.backtracking import BacktrackingPlanner
from symbiont.planning.goalstack import GoalStackPlanner
from symbiont.planning.grounding import universe
from symbiont.planning.problem import Limits, PlanningProblem, PlanResult, PlanStatus
from symbiont.planning.search import OptimalPlanner, SearchPlanner
from symbiont.planning.steps import matches_pattern
from symbiont.planning.unify import Unifier
from symbiont.planning.validate import validate_plan

from conftest import make_problem

EXAMPLES = int(os.environ.get("SYMBIONT_DIFFERENTIAL_EXAMPLES", "2000"))
PDDL_EXAMPLES = int(os.environ.get("SYMBIONT_DIFFERENTIAL_PDDL", "30"))
FD_SAMPLE = int(os.environ.get("SYMBIONT_DIFFERENTIAL_FD", "25"))
LIMITS = Limits(max_iterations=600, max_depth=60)
PLANNERS = (GoalStackPlanner(), BacktrackingPlanner(), SearchPlanner(), OptimalPlanner())
REFEREE_STATES = 20_000

OBJECTS = ("A", "B", "C")
PREDICATES = (("P", 1), ("Q", 1), ("R", 2), ("S", 0), ("T", 2))
TEXT = ">h"  # the one string-built name: *x>h


# -- the referee: breadth-first search over the whole ground task -------------------------


@dataclass(frozen=True, slots=True)
class _Action:
    header: Condition
    pre: tuple[Condition, ...]
    add: tuple[Condition, ...]
    delete: tuple[Condition, ...]


def _value(arg: object, binding: dict[Variable, str]) -> object:
    if type(arg) is VarRef:
        return binding[arg.variable] + arg.suffix
    return arg


def _instances(problem: PlanningProblem, terms: frozenset[str]) -> list[_Action]:
    """Every rule under every assignment of universe terms to its variables."""
    actions = []
    ordered = sorted(terms)
    for op in problem.rules:
        variables = op.variables()
        domains = [
            problem.types.objects_of.get(v.type, ()) if v.type else ordered for v in variables
        ]
        for values in itertools.product(*domains):
            b = dict(zip(variables, values, strict=True))

            def inst(c: Condition, b: dict[Variable, str] = b) -> Condition:
                return Condition(c.name, tuple(_value(a, b) for a in c.args))  # type: ignore[misc]

            header = inst(op.header)
            add = tuple(map(inst, op.add_list))
            if Wildcard.ANY in header.args or any(Wildcard.ANY in a.args for a in add):
                continue
            actions.append(
                _Action(
                    header,
                    tuple(map(inst, op.preconditions)),
                    add,
                    tuple(map(inst, op.delete_list)),
                )
            )
    return actions


def _holds(p: Condition, state: frozenset[Condition]) -> bool:
    if Wildcard.ANY not in p.args:
        return p in state
    return any(matches_pattern(p, c) for c in state)


def referee(problem: PlanningProblem) -> tuple[int, ...] | None:
    """Length of a shortest plan over the universe, ``()`` if none, ``None`` if undecided."""
    actions = _instances(problem, universe(problem).terms)
    unifier = Unifier(problem.types)

    def goal(s: frozenset[Condition]) -> bool:
        g = problem.goal
        return any(
            c.name == g.name
            and len(c.args) == len(g.args)
            and unifier.match_ground(g, c, {}) is not None
            for c in s
        )

    start = frozenset(problem.state)
    depth = {start: 0}
    queue = deque([start])
    while queue:
        s = queue.popleft()
        if goal(s):
            return (depth[s],)
        for a in actions:
            if all(_holds(p, s) for p in a.pre):
                gone = {c for d in a.delete for c in s if matches_pattern(d, c)}
                t = (s - gone) | frozenset(a.add)
                if t not in depth:
                    depth[t] = depth[s] + 1
                    if len(depth) > REFEREE_STATES:
                        return None
                    queue.append(t)
    return ()


# -- random jobs in the report's language --------------------------------------------------


@st.composite
def report_jobs(draw: st.DrawFn) -> tuple[str, str, str, str | None]:
    """Rules, state, goal and types texts of a small random job."""
    objects = OBJECTS[: draw(st.integers(1, 3))]
    built = draw(st.booleans())
    typed = draw(st.booleans())
    predicates = PREDICATES[: draw(st.integers(2, 5))]

    def atom(variables: Sequence[str], wildcard: bool, constants: Sequence[str]) -> str:
        name, arity = draw(st.sampled_from(predicates))
        if not arity:
            return name
        choices = list(variables) + list(constants)
        if built:
            choices += [v + TEXT for v in variables if v.startswith("*")]
        if wildcard:
            choices.append("-")
        args = [draw(st.sampled_from(choices)) for _ in range(arity)]
        return f"{name}({','.join(args)})"

    rules = []
    for i in range(draw(st.integers(1, 4))):
        variables = ["*x", "*y"][: draw(st.integers(0, 2))]
        if typed and variables and draw(st.booleans()):
            variables[0] = "#Thing"
        header = f"Op{i}({','.join(variables)})" if variables else f"Op{i}"
        pre = [atom(variables, True, objects) for _ in range(draw(st.integers(0, 3)))]
        add = [atom(variables, False, objects) for _ in range(draw(st.integers(1, 2)))]
        delete = [atom(variables, True, objects) for _ in range(draw(st.integers(0, 2)))]
        rules.append(
            f"{header} PRECONDITIONS: {' '.join(pre)} END DELETE_LIST: {' '.join(delete)} END"
            f" ADD_LIST: {' '.join(add)} END"
        )
    state_objects = list(objects) + ([o + TEXT for o in objects] if built else [])
    state = {atom((), False, state_objects) for _ in range(draw(st.integers(1, 4)))}
    goal_objects = state_objects + ([o + TEXT + TEXT for o in objects] if built else [])
    goal = atom(["*g"] if draw(st.booleans()) else [], False, goal_objects)
    types = "\n".join(f"{o} Thing" for o in objects[:2]) if typed else None
    return "\n".join(rules), "\n".join(sorted(state)), goal, types


# -- random STRIPS PDDL, through the importer ----------------------------------------------


@st.composite
def pddl_tasks(draw: st.DrawFn) -> tuple[str, str]:
    """A domain and a problem text: untyped or typed STRIPS."""
    objects = [o.lower() for o in OBJECTS[: draw(st.integers(1, 3))]]
    typed = draw(st.booleans())
    predicates = [(n.lower(), a) for n, a in PREDICATES[: draw(st.integers(2, 5))]]

    def atom(terms: Sequence[str]) -> str:
        name, arity = draw(st.sampled_from(predicates))
        return f"({' '.join([name, *(draw(st.sampled_from(terms)) for _ in range(arity))])})"

    actions = []
    for i in range(draw(st.integers(1, 4))):
        params = ["?x", "?y"][: draw(st.integers(0, 2))]
        terms = params or objects
        pre = [atom(terms) for _ in range(draw(st.integers(0, 3)))]
        add = [atom(terms) for _ in range(draw(st.integers(1, 2)))]
        delete = [f"(not {atom(terms)})" for _ in range(draw(st.integers(0, 2)))]
        typing = " - thing" if typed else ""
        actions.append(
            f"(:action a{i} :parameters ({' '.join(params)}{typing if params else ''})"
            f" :precondition (and {' '.join(pre)}) :effect (and {' '.join(add + delete)}))"
        )
    decl = " ".join(f"({n}{''.join(f' ?v{k}' for k in range(a))})" for n, a in predicates)
    requirements = "(:requirements :strips :typing)" if typed else "(:requirements :strips)"
    types = "(:types thing)" if typed else ""
    objs = " ".join(objects) + (" - thing" if typed else "")
    domain = (
        f"(define (domain d) {requirements} {types} (:constants {objs}) (:predicates {decl})"
        f" {' '.join(actions)})"
    )
    init = {atom(objects) for _ in range(draw(st.integers(1, 4)))}
    goal = [atom(objects) for _ in range(draw(st.integers(1, 2)))]
    problem = (
        f"(define (problem p) (:domain d) (:init {' '.join(sorted(init))})"
        f" (:goal (and {' '.join(goal)})))"
    )
    return domain, problem


def imported(domain: str, problem: str) -> PlanningProblem:
    with tempfile.TemporaryDirectory() as tmp:
        d, p = Path(tmp) / "domain.pddl", Path(tmp) / "problem.pddl"
        d.write_text(domain)
        p.write_text(problem)
        job = read_pddl(d, p)
    return PlanningProblem(
        RuleSet(job.rules), job.state, job.goal, ObjectTypes.from_pairs(list(job.types))
    )


# -- the properties -------------------------------------------------------------------------


def check(problem: PlanningProblem, planners: Sequence[object] = PLANNERS) -> None:
    results: list[PlanResult] = [p.plan(problem, LIMITS) for p in planners]  # type: ignore[attr-defined]
    solved = [r for r in results if r.solved]
    for r in solved:
        replay = validate_plan(problem, [s.name for s in r.steps])
        assert replay.ok, f"{r.planner}'s plan {r.plan} does not validate: {replay.reason}"
    for r in results:
        if r.status is PlanStatus.UNSOLVABLE:
            assert not solved, f"{r.planner}: {r.reason}; but {solved[0].planner}: {solved[0].plan}"
    terms = universe(problem)
    best = referee(problem)
    if best is None:
        return
    by_name = {r.planner: r for r in results}
    if best:
        for name in ("search", "optimal"):
            if name in by_name and by_name[name].status is not PlanStatus.LIMIT:
                assert by_name[name].solved, f"{name}: {by_name[name].reason}; referee: {best}"
        if "optimal" in by_name and by_name["optimal"].solved:
            assert len(by_name["optimal"].steps) == best[0]
    else:
        for r in solved:
            within = all(
                type(a) is not str or a in terms.terms for s in r.steps for a in s.name.args
            )
            assert not within and not terms.complete, f"{r.planner} solved {r.plan}"


SETTINGS = settings(
    max_examples=EXAMPLES,
    deadline=None,
    database=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)


@SETTINGS
@given(report_jobs())
def test_planners_agree_on_report_jobs(job: tuple[str, str, str, str | None]) -> None:
    check(make_problem(*job))


@settings(SETTINGS, max_examples=PDDL_EXAMPLES)  # the pddl package's parser takes ~1 s a task
@given(pddl_tasks())
def test_planners_agree_on_imported_pddl(task: tuple[str, str]) -> None:
    check(imported(*task))


needs_fd = pytest.mark.skipif(not fast_downward_available(), reason="Fast Downward not installed")
FD_SETTINGS = settings(SETTINGS, max_examples=FD_SAMPLE)
WITH_FD = (*PLANNERS, FD_PLANNERS["fd"], FD_PLANNERS["fd-optimal"])


@needs_fd
@FD_SETTINGS
@given(report_jobs())
def test_fast_downward_agrees_on_report_jobs(job: tuple[str, str, str, str | None]) -> None:
    check(make_problem(*job), WITH_FD)


@needs_fd
@FD_SETTINGS
@given(pddl_tasks())
def test_fast_downward_agrees_on_imported_pddl(task: tuple[str, str]) -> None:
    check(imported(*task), WITH_FD)
