"""Pruning the ground task (``planning/prune.py``): detours go, nothing a plan needs does.

Cranfield's ground task loses the pick-ups of names no goal needs (268 actions to 120); jobs
where the same pattern is needed keep it; and on random jobs built around a hand (a mutex
group) and random rules that may break it, a breadth-first search over the pruned ground task
finds plans exactly as short as over the unpruned one.
"""

from __future__ import annotations

import os
from collections import deque
from collections.abc import Sequence

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from symbiont.planning.grounding import GroundTask, ground
from symbiont.planning.problem import PlanningProblem
from symbiont.planning.search import SearchPlanner
from symbiont.planning.validate import validate_plan

from conftest import load_example, make_problem

EXAMPLES = int(os.environ.get("SYMBIONT_PRUNE_EXAMPLES", "300"))

HAND = (
    "grab(*x) PRECONDITIONS: free token(*x) END DELETE_LIST: free END ADD_LIST: held(*x) END\n"
    "drop(*x) PRECONDITIONS: held(*x) END DELETE_LIST: held(*x) END ADD_LIST: free END\n"
)


def rule(header: str, pre: str, add: str, delete: str = "") -> str:
    return f"{header} PRECONDITIONS: {pre} END DELETE_LIST: {delete} END ADD_LIST: {add} END\n"


def shortest(task: GroundTask, limit: int = 20_000) -> int | None:
    """Length of a shortest plan of ``task`` by breadth-first search, -1 if it has none."""
    goal = set(task.goal)
    depth = {task.init: 0}
    queue = deque([task.init])
    while queue:
        s = queue.popleft()
        if goal & s:
            return depth[s]
        for a in task.actions:
            if set(a.pre) <= s:
                t = (s - frozenset(a.delete)) | frozenset(a.add)
                if t not in depth:
                    depth[t] = depth[s] + 1
                    if len(depth) > limit:
                        return None
                    queue.append(t)
    return -1


def names(task: GroundTask, operator: str) -> set[str]:
    return {str(a.step.name) for a in task.actions if a.step.name.name == operator}


def test_cranfield_keeps_the_parts_only() -> None:
    problem = load_example("cranfield").problem
    full, pruned = ground(problem, pruned=False), ground(problem)
    assert (len(full.actions), len(pruned.actions)) == (268, 120)
    parts = {str(c.args[0]) for c in problem.state if c.name in ("Positioned", "Inserted")}
    assert names(pruned, "Grasp") == {f"Grasp({p})" for p in parts}
    assert names(pruned, "Release") == {f"Release({p})" for p in parts}
    assert len(names(full, "Grasp")) == 55


def test_a_held_name_is_released_first() -> None:
    # the hand holds Junk at the start: releasing it is no detour (held(Junk) holds initially)
    problem = make_problem(
        HAND + rule("use(*x)", "held(*x) wanted(*x)", "done(*x)"),
        "held(Junk) token(Junk) token(Part) wanted(Part)",
        "done(Part)",
    )
    result = SearchPlanner().plan(problem)
    assert result.solved and [str(s.name) for s in result.steps] == [
        "drop(Junk)",
        "grab(Part)",
        "use(Part)",
    ]


def test_a_detour_that_something_needs_stays() -> None:
    # spoil deletes free without requiring it: the hand must hold something while it runs,
    # so grab(J) ... drop(J) is needed; free and held(J) are mutually exclusive, but spoil's
    # delete is not guarded by the group
    problem = make_problem(
        HAND + rule("spoil", "", "spoiled", "free") + rule("win", "spoiled free", "Won"),
        "free token(J)",
        "Won",
    )
    task = ground(problem)
    assert {"grab(J)", "drop(J)"} <= names(task, "grab") | names(task, "drop")
    result = SearchPlanner().plan(problem)
    assert result.solved and validate_plan(problem, [s.name for s in result.steps]).ok
    assert [str(s.name) for s in result.steps] == ["grab(J)", "spoil", "drop(J)", "win"]


def test_a_hand_that_can_be_emptied_freely_is_no_mutex_group() -> None:
    # reset adds free without requiring a member: {free, held(*)} is no invariant, no pruning
    problem = make_problem(
        HAND + rule("reset", "", "free") + rule("use(*x)", "held(*x) wanted(*x)", "done(*x)"),
        "free token(A) token(B) wanted(A)",
        "done(A)",
    )
    assert len(ground(problem).actions) == len(ground(problem, pruned=False).actions)


@st.composite
def hand_jobs(draw: st.DrawFn) -> tuple[str, str, str]:
    """The hand of ``HAND``, a use of what it holds, and random rules over them and P, Q, R."""
    objects = ["A", "B", "C"][: draw(st.integers(2, 3))]
    predicates = [("free", 0), ("held", 1), ("token", 1), ("P", 1), ("Q", 0), ("R", 2)]

    def atom(variables: Sequence[str], wildcard: bool) -> str:
        name, arity = draw(st.sampled_from(predicates))
        choices = list(variables) + objects + (["-"] if wildcard else [])
        args = [draw(st.sampled_from(choices)) for _ in range(arity)]
        return f"{name}({','.join(args)})" if arity else name

    rules = [HAND, rule("use(*x)", "held(*x) P(*x)", "done(*x)")]
    for i in range(draw(st.integers(0, 3))):
        variables = ["*x", "*y"][: draw(st.integers(0, 2))]
        header = f"Op{i}({','.join(variables)})" if variables else f"Op{i}"
        pre = " ".join(atom(variables, True) for _ in range(draw(st.integers(0, 3))))
        add = " ".join(atom(variables, False) for _ in range(draw(st.integers(1, 2))))
        delete = " ".join(atom(variables, True) for _ in range(draw(st.integers(0, 2))))
        rules.append(rule(header, pre, add, delete))
    state = {atom((), False) for _ in range(draw(st.integers(1, 4)))}
    state |= {f"token({o})" for o in objects} | {"free"}
    if draw(st.booleans()):  # something held, or the hand neither free nor holding
        state.discard("free")
        state |= {f"held({objects[0]})"} if draw(st.booleans()) else set()
    goal = f"done({objects[-1]})" if draw(st.booleans()) else atom([], False)
    return "".join(rules), " ".join(sorted(state)), goal


@settings(
    max_examples=EXAMPLES,
    deadline=None,
    database=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)
@given(hand_jobs())
def test_pruning_keeps_every_shortest_plan_length(job: tuple[str, str, str]) -> None:
    problem: PlanningProblem = make_problem(*job)
    full, pruned = ground(problem, pruned=False), ground(problem)
    assert len(pruned.actions) <= len(full.actions)
    assert shortest(pruned) == shortest(full)
