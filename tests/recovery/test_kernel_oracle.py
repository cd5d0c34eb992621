"""Plan kernels against their oracle: the latest suffix of the plan that replays, found by
replaying every suffix with ``validate_plan`` -- on the Cranfield plan, and on a small job
with ``-`` in PRECONDITIONS and DELETE lists, a goal with a variable, a DELETE that guards
the goal, and (in one variant) a rule whose variables the header does not bind."""

from __future__ import annotations

from collections.abc import Sequence

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from recovery_examples import CRANFIELD, PLAN, brute_force_kernel, cond, replays, world_after

from symbiont.language.terms import Condition
from symbiont.planning.problem import PlanningProblem
from symbiont.planning.steps import PlanStep, instantiate, use_of
from symbiont.planning.unify import Unifier
from symbiont.planning.validate import validate_plan
from symbiont.recovery.kernel import last_undetermined, latest_kernel, replay_suffix

from conftest import make_problem

BOLTS_RULES = """
Move(*to)  PRECONDITIONS: END
           DELETE_LIST: At(Hand,-) END
           ADD_LIST: At(Hand,*to) END
Grasp(*o)  PRECONDITIONS: Handempty At(Hand,*o) On_table(*o,-) END
           DELETE_LIST: Handempty On_table(*o,-) END
           ADD_LIST: Grasped(*o) END
Fit(*o,*hole) PRECONDITIONS: Grasped(*o) At(Hand,*hole) Clear(*hole) END
           DELETE_LIST: Grasped(*o) Clear(*hole) END
           ADD_LIST: Fitted(*o,*hole) Handempty END
{tighten}
Check(*o)  PRECONDITIONS: Tight(*o) Fitted(*o,-) END
           DELETE_LIST: END
           ADD_LIST: Finished(*o) END
Unfinish(*o) PRECONDITIONS: Finished(*o) END
           DELETE_LIST: Finished(*o) END
           ADD_LIST: Reopened(*o) END
"""
DETERMINED = """
Tighten(*o,*w) PRECONDITIONS: Fitted(*o,-) Wrench(*w) END
           DELETE_LIST: Wrench(*w) END
           ADD_LIST: Tight(*o) Worn(*w) END
"""
UNDETERMINED = """
Tighten(*o) PRECONDITIONS: Fitted(*o,-) Wrench(*w) END
           DELETE_LIST: Wrench(*w) END
           ADD_LIST: Tight(*o) Worn(*w) END
"""
BOLTS_STATE = (
    "Handempty At(Hand,Start) On_table(B1,Tray) On_table(B2,Tray) Clear(H1) Clear(H2)"
    " Wrench(W1) Wrench(W2) Wrench(W3)"
)
BOLTS_PLAN = [
    "Move(B1)",
    "Grasp(B1)",
    "Move(H1)",
    "Fit(B1,H1)",
    "Tighten(B1{w1})",
    "Check(B1)",
    "Move(B2)",
    "Grasp(B2)",
    "Move(H2)",
    "Fit(B2,H2)",
    "Tighten(B2{w2})",
    "Check(B2)",
    "Unfinish(B1)",  # the goal Finished(*x) must then be met by another object
]


def bolts(determined: bool) -> tuple[PlanningProblem, tuple[PlanStep, ...]]:
    rules = BOLTS_RULES.format(tighten=DETERMINED if determined else UNDETERMINED)
    problem = make_problem(rules, BOLTS_STATE, "Finished(*x)")
    w1, w2 = (",W1", ",W2") if determined else ("", "")
    actions = [cond(a.format(w1=w1, w2=w2)) for a in BOLTS_PLAN]
    v = validate_plan(problem, actions)
    assert v.ok, v.reason
    return problem, v.steps


JOBS = {
    "cranfield": (CRANFIELD, PLAN),
    "bolts": bolts(determined=True),
    "bolts-undetermined": bolts(determined=False),
}


def pool(problem: PlanningProblem, plan: Sequence[PlanStep]) -> list[Condition]:
    """Every condition of every world along the plan: what a fault may add back."""
    seen: dict[Condition, None] = {}
    for k in range(len(plan) + 1):
        seen.update(dict.fromkeys(world_after(k, problem=problem, plan=plan)))
    return sorted(seen, key=str)


POOLS = {name: pool(*job) for name, job in JOBS.items()}


@st.composite
def fault_worlds(draw: st.DrawFn, job: str) -> tuple[Condition, ...]:
    """A world along the plan with a few conditions deleted and a few added."""
    problem, plan = JOBS[job]
    k = draw(st.integers(0, len(plan)))
    world = list(world_after(k, problem=problem, plan=plan))
    for _ in range(draw(st.integers(0, 3))):
        if world:
            world.remove(draw(st.sampled_from(world)))
    world.extend(draw(st.lists(st.sampled_from(POOLS[job]), max_size=3)))
    return tuple(dict.fromkeys(world))


def test_which_steps_are_determined_by_their_headers() -> None:
    assert last_undetermined(CRANFIELD.rules, PLAN) == -1
    assert last_undetermined(JOBS["bolts"][0].rules, JOBS["bolts"][1]) == -1
    problem, plan = JOBS["bolts-undetermined"]
    assert last_undetermined(problem.rules, plan) == 10  # Tighten(B2) binds *w from the world


@pytest.mark.parametrize("job", list(JOBS))
def test_every_world_along_a_valid_plan_resumes_where_it_is(job: str) -> None:
    """In the world after k steps, the plan resumes at k -- or later, where the steps after
    k change nothing the rest needs (the oracle says which)."""
    problem, plan = JOBS[job]
    for k in range(len(plan) + 1):
        world = world_after(k, problem=problem, plan=plan)
        found = latest_kernel(problem, world, plan)
        assert found is not None and found.index >= k
        assert found.index == brute_force_kernel(problem, world, plan)
        assert replays(problem, world, found.steps)


@pytest.mark.slow
@settings(max_examples=60, deadline=None)
@given(st.data())
def test_the_cranfield_kernel_is_the_latest_suffix_that_replays(data: st.DataObject) -> None:
    world = data.draw(fault_worlds("cranfield"))
    found = latest_kernel(CRANFIELD, world, PLAN)
    assert (None if found is None else found.index) == brute_force_kernel(CRANFIELD, world, PLAN)
    if found is not None:
        assert found.steps == PLAN[found.index :]


@pytest.mark.parametrize("job", ["bolts", "bolts-undetermined"])
@settings(max_examples=300, deadline=None)
@given(data=st.data())
def test_the_kernel_of_patterns_and_guards_is_the_latest_suffix_that_replays(
    job: str, data: st.DataObject
) -> None:
    problem, plan = JOBS[job]
    world = data.draw(fault_worlds(job))
    found = latest_kernel(problem, world, plan)
    assert (None if found is None else found.index) == brute_force_kernel(problem, world, plan)
    if found is not None:
        assert replays(problem, world, found.steps)


@pytest.mark.parametrize("job", list(JOBS))
@settings(max_examples=150, deadline=None)
@given(data=st.data())
def test_a_suffix_replays_exactly_when_validate_plan_says_so(job: str, data: st.DataObject) -> None:
    problem, plan = JOBS[job]
    world = data.draw(fault_worlds(job))
    start = data.draw(st.integers(0, len(plan)))
    replayed = replay_suffix(problem, world, plan, start)
    assert (replayed is not None) == replays(problem, world, plan[start:])
    if replayed is not None:
        assert [s.name for s in replayed] == [s.name for s in plan[start:]]


def test_a_delete_that_guards_the_goal_is_respected() -> None:
    """Before Unfinish(B1) only a Finished object other than B1 meets the goal."""
    problem, plan = JOBS["bolts"]
    last = len(plan) - 1
    base = world_after(last, problem=problem, plan=plan, remove=["Finished(B2)"])
    assert latest_kernel(problem, base, plan) is not None
    assert replay_suffix(problem, base, plan, last) is None  # only Finished(B1): deleted
    again = (*base, cond("Finished(B2)"))
    assert replay_suffix(problem, again, plan, last) is not None


def step_of(problem: PlanningProblem, action: Condition) -> PlanStep:
    """The plan step of a ground action whose rule's variables are all in its header."""
    (op,) = problem.rules.named(action.name)
    bindings = Unifier(problem.types).unify(action, op.header, {})
    assert bindings is not None
    return instantiate(use_of(op, {}), bindings, problem.types)[0]


BOLTS_ACTIONS = [
    *(f"Move({x})" for x in ("Start", "B1", "B2", "H1", "H2")),
    *(f"Grasp({b})" for b in ("B1", "B2")),
    *(f"Fit({b},{h})" for b in ("B1", "B2") for h in ("H1", "H2")),
    *(f"Tighten({b},{w})" for b in ("B1", "B2") for w in ("W1", "W2", "W3")),
    *(f"Check({b})" for b in ("B1", "B2")),
    *(f"Unfinish({b})" for b in ("B1", "B2")),
]


@settings(max_examples=400, deadline=None)
@given(
    plan=st.lists(st.sampled_from(BOLTS_ACTIONS), max_size=12),
    world=st.sets(st.sampled_from(POOLS["bolts"])),
)
def test_the_kernel_of_any_action_sequence_is_the_latest_suffix_that_replays(
    plan: list[str], world: set[Condition]
) -> None:
    """Plans that need not work anywhere: a DELETE can destroy what a later step needs."""
    problem = JOBS["bolts"][0]
    steps = tuple(step_of(problem, cond(a)) for a in plan)
    state = tuple(sorted(world, key=str))
    found = latest_kernel(problem, state, steps)
    assert (None if found is None else found.index) == brute_force_kernel(problem, state, steps)
    start = len(steps) // 2
    assert (replay_suffix(problem, state, steps, start) is not None) == replays(
        problem, state, steps[start:]
    )


def test_a_step_that_destroys_what_a_later_step_needs_ends_the_search() -> None:
    """Move(H1) deletes At(Hand,-), which the Grasp after it needs: no suffix that holds the
    Move can work, although Move(B1) before it adds At(Hand,B1) and the rest would hold."""
    problem = JOBS["bolts"][0]
    plan = ["Move(B1)", "Move(H1)", "Grasp(B1)", "Move(H1)", "Fit(B1,H1)", "Tighten(B1,W1)"]
    steps = tuple(step_of(problem, cond(a)) for a in (*plan, "Check(B1)"))
    world = tuple(
        cond(c)
        for c in ("Handempty", "On_table(B1,Tray)", "At(Hand,Start)", "Clear(H1)", "Wrench(W1)")
    )
    assert brute_force_kernel(problem, world, steps) is None
    assert latest_kernel(problem, world, steps) is None
    assert replay_suffix(problem, world, steps, 0) is None
    fixed = (steps[0], *steps[2:])  # without the Move(H1) that spoils it
    found = latest_kernel(problem, world, fixed)
    assert found is not None and found.index == brute_force_kernel(problem, world, fixed) == 0
