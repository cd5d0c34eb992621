"""The Execution Monitoring Table (2.3.3, 3.2.1): a hand-checked plan and a brute-force oracle."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from symbiont.language.terms import Condition, Operator, Wildcard
from symbiont.planning.emt import build_emt
from symbiont.planning.goalstack import GoalStackPlanner
from symbiont.planning.steps import PlanStep, matches_pattern

from conftest import ProblemFactory

# A hand-checked job: pick a bolt, fit it, then tighten it.
RULES = """
Fit(*bolt) PRECONDITIONS: Grasped(*bolt) At(Hand,Hole) END
           DELETE_LIST: Grasped(*bolt) END
           ADD_LIST: Fitted(*bolt) Handempty END
Grasp(*o)  PRECONDITIONS: Handempty At(Hand,*o) END
           DELETE_LIST: Handempty On_table(*o,-) END
           ADD_LIST: Grasped(*o) END
Move(*to)  PRECONDITIONS: END
           DELETE_LIST: At(Hand,-) END
           ADD_LIST: At(Hand,*to) END
Tighten(*bolt) PRECONDITIONS: Fitted(*bolt) Handempty END
           DELETE_LIST: END
           ADD_LIST: Tight(*bolt) Checked(*bolt) END
Done(*bolt) PRECONDITIONS: Tight(*bolt) END
           DELETE_LIST: END
           ADD_LIST: Finished(*bolt) END
"""


def test_hand_checked_table(problem_from: ProblemFactory) -> None:
    p = problem_from(RULES, "Handempty At(Hand,Start) On_table(Bolt,Tray)", "Finished(Bolt)")
    result = GoalStackPlanner().plan(p)
    assert result.plan == (
        "Move(Bolt)",
        "Grasp(Bolt)",
        "Move(Hole)",
        "Fit(Bolt)",
        "Tighten(Bolt)",
        "Done(Bolt)",
    )
    rows = [
        (str(r.subtask), [str(c) for c in r.preconditions], [str(c) for c in r.continuing])
        for r in build_emt(result.steps)
    ]
    assert rows == [
        ("Move(Bolt)", [], []),
        # At(Hand,Bolt) was added by step 1
        ("Grasp(Bolt)", ["Handempty", "At(Hand,Bolt)"], []),
        # Grasped(Bolt) continues; Move's DELETE At(Hand,-) would end any At(Hand,...)
        ("Move(Hole)", [], ["Grasped(Bolt)"]),
        ("Fit(Bolt)", ["Grasped(Bolt)", "At(Hand,Hole)"], []),
        # Fit added Fitted(Bolt) and Handempty (ADD list order within one step)
        ("Tighten(Bolt)", ["Fitted(Bolt)", "Handempty"], []),
        # Tighten added Tight and Checked; Done needs Tight, Checked is a side effect that stays
        ("Done(Bolt)", ["Tight(Bolt)"], ["Checked(Bolt)"]),
    ]


def test_rows_carry_instantiated_add_and_delete_lists(problem_from: ProblemFactory) -> None:
    p = problem_from(RULES, "Handempty At(Hand,Start) On_table(Bolt,Tray)", "Finished(Bolt)")
    row = build_emt(GoalStackPlanner().plan(p).steps).row(1)
    assert [str(c) for c in row.add_list] == ["Grasped(Bolt)"]
    assert [str(c) for c in row.delete_list] == ["Handempty", "On_table(Bolt,-)"]


# Brute force: the definition of 3.2.1 read literally, quadratic, against the linear build.

NAMES = ["A", "B", "C"]
ARGS = ["x", "y"]
conditions = st.builds(
    lambda n, a: Condition(n, (a,)), st.sampled_from(NAMES), st.sampled_from(ARGS)
)
patterns = st.builds(
    lambda n, a: Condition(n, (a,)), st.sampled_from(NAMES), st.sampled_from([*ARGS, Wildcard.ANY])
)
_OP = Operator(Condition("Op"), (), (), (), 0)
steps = st.builds(
    lambda i, p, a, d: PlanStep(_OP, Condition(f"Step_{i}"), tuple(p), tuple(a), tuple(d)),
    st.integers(0, 999),
    st.lists(patterns, max_size=3),
    st.lists(conditions, max_size=3),
    st.lists(patterns, max_size=2),
)


def brute_force_continuing(plan: list[PlanStep], k: int) -> list[Condition]:
    """ADD conditions of steps before k not on a PRECONDITIONS/DELETE list of a later step
    up to and including k; newest step first, ADD order within a step, each once."""
    out: list[Condition] = []
    for i in range(k - 1, -1, -1):
        for a in plan[i].add_list:
            ended = any(
                matches_pattern(c, a)
                for j in range(i + 1, k + 1)
                for c in (*plan[j].preconditions, *plan[j].delete_list)
            )
            readded = any(a in plan[j].add_list for j in range(i + 1, k))
            if not ended and not readded and a not in out:
                out.append(a)
    return out


@settings(max_examples=300, deadline=None)
@given(st.lists(steps, max_size=12))
def test_linear_build_equals_the_definition(plan: list[PlanStep]) -> None:
    emt = build_emt(plan)
    rows = list(emt)
    assert len(rows) == len(plan)
    for k, row in enumerate(rows):
        expected = brute_force_continuing(plan, k)
        assert list(row.continuing) == expected
        assert list(emt.continuing(k)) == expected  # random access agrees with the sweep


@settings(max_examples=200, deadline=None)
@given(st.lists(steps, max_size=12))
def test_the_continuing_spans_are_the_rows_each_condition_continues_in(
    plan: list[PlanStep],
) -> None:
    emt = build_emt(plan)
    rows = [row.continuing for row in emt]
    spans = emt.continuing_spans()
    for k, row in enumerate(rows):
        covering = [s for s in spans if k in s.rows]
        assert sorted(map(str, row)) == sorted(str(s.condition) for s in covering)
    assert sum(len(s.rows) for s in spans) == sum(len(r) for r in rows)
    assert all(s.rows for s in spans)
