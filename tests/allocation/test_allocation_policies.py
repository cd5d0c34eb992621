"""Each allocation policy on small examples checked by hand."""

from __future__ import annotations

import math

import pytest
from allocation_examples import cap, resource, resources, tree

from symbiont.allocation.allocator import allocate
from symbiont.allocation.estimates import estimate
from symbiont.allocation.policies import POLICIES
from symbiont.errors import AllocationError


def test_the_registry_names_the_three_policies() -> None:
    assert list(POLICIES) == ["min-time", "max-success", "min-time-handover"]
    assert all(POLICIES[name].name == name for name in POLICIES)


def test_a_grouped_subtask_sums_expected_times_and_multiplies_probabilities() -> None:
    human = resource("human", {"Find": cap(4.0, 0.8, 1.0), "Move_Arm": cap(9.0, 0.9, 2.0)})
    (unit,) = tree(("Find", "Move_Arm")).subtasks
    e = estimate(unit, human)
    assert e.expected_s == pytest.approx(4.0 / 0.8 + 9.0 / 0.9)  # 5 + 10: retries counted
    assert e.p_success == pytest.approx(0.72)
    # geometric retries: Var = s²/p + m²(1-p)/p² per element, elements independent
    variance = 1.0 / 0.8 + 16.0 * 0.2 / 0.64 + 4.0 / 0.9 + 81.0 * 0.1 / 0.81
    assert e.spread_s == pytest.approx(math.sqrt(variance))


def test_an_action_not_listed_takes_the_default() -> None:
    robot = resource("robot", {}, default=cap(5.0, 0.5))
    (only,) = tree("Anything").subtasks
    assert estimate(only, robot).expected_s == pytest.approx(10.0)


def test_min_time_counts_expected_retries() -> None:
    # One attempt of the robot is faster (4 s vs 6 s), but it succeeds half the time:
    # 4 / 0.5 = 8 s expected, so the sure human at 6 s is the minimum expected time.
    rs = resources(
        resource("human", {"Insert": cap(6.0, 1.0)}), resource("robot", {"Insert": cap(4.0, 0.5)})
    )
    (a,) = allocate(tree("Insert"), rs, "min-time").assignments
    assert (a.resource, a.expected_s, a.alternative, a.alternative_s) == (
        "human",
        6.0,
        "robot",
        8.0,
    )
    assert a.reason == "fastest: 6.0 s vs 8.0 s for robot"


def test_max_success_prefers_the_likelier_resource_even_if_slower() -> None:
    rs = resources(
        resource("human", {"Insert": cap(10.0, 0.99)}), resource("robot", {"Insert": cap(3.0, 0.9)})
    )
    job = tree("Insert")
    assert allocate(job, rs, "min-time").assignments[0].resource == "robot"  # 3.33 s < 10.1 s
    (a,) = allocate(job, rs, "max-success").assignments
    assert (a.resource, a.p_success, a.alternative) == ("human", 0.99, "robot")
    assert a.reason == "likeliest to succeed: p 0.990 vs 0.900 for robot"


def test_max_success_breaks_ties_by_expected_time() -> None:
    rs = resources(
        resource("human", {"Grasp": cap(5.0, 0.95)}), resource("robot", {"Grasp": cap(2.5, 0.95)})
    )
    (a,) = allocate(tree("Grasp"), rs, "max-success").assignments
    assert a.resource == "robot"
    assert a.reason == "as likely to succeed as human; fastest: 2.6 s vs 5.3 s for human"


def test_the_handover_cost_changes_the_optimal_allocation() -> None:
    """A, B, A on one arm, 5 s per handover.

    human: A 10 s, B 4 s; robot: A 12 s, B 2 s (all sure to succeed).
    min-time looks at each subtask alone: human, robot, human = 22 s of work, but the arm
    changes hands twice, so the makespan is 22 + 2 * 5 = 32 s.
    min-time-handover weighs the handovers: all human = 24 s, no handover (all robot is 26 s,
    human-robot-human 32 s): the robot's 2 s saving on B does not pay for 10 s of handovers.
    """
    rs = resources(
        resource("human", {"A": cap(10.0), "B": cap(4.0)}),
        resource("robot", {"A": cap(12.0), "B": cap(2.0)}),
        handover_s=5.0,
    )
    job = tree("A", "B", "A")
    greedy = allocate(job, rs, "min-time")
    assert [a.resource for a in greedy.assignments] == ["human", "robot", "human"]
    assert (greedy.handovers, greedy.expected_makespan_s) == (2, 32.0)
    exact = allocate(job, rs, "min-time-handover")
    assert [a.resource for a in exact.assignments] == ["human", "human", "human"]
    assert (exact.handovers, exact.expected_makespan_s) == (0, 24.0)
    b = exact.assignments[1]
    assert (b.alternative, b.alternative_s) == ("robot", 2.0)
    assert b.reason == "keeps the arm: 2.0 s slower than robot, saves 2 handovers"
    # the arm's timeline: start and finish of each subtask, handovers between them
    assert [(a.start_s, a.finish_s) for a in greedy.assignments] == [
        (0.0, 10.0),
        (15.0, 17.0),
        (22.0, 32.0),
    ]


def test_min_time_handover_changes_hands_when_it_pays() -> None:
    # A 1 s handover and the robot's B at 1 s: switching saves 3 s on B for 2 s of
    # handovers, 10 + 1 + 1 + 1 + 10 = 23 s against 24 s all human.
    rs = resources(
        resource("human", {"A": cap(10.0), "B": cap(4.0)}),
        resource("robot", {"A": cap(12.0), "B": cap(1.0)}),
        handover_s=1.0,
    )
    a = allocate(tree("A", "B", "A"), rs, "min-time-handover")
    assert [x.resource for x in a.assignments] == ["human", "robot", "human"]
    assert (a.handovers, a.expected_makespan_s) == (2, 23.0)
    # With the robot's B at 2 s, switching gives 10 + 1 + 2 + 1 + 10 = 24 s, the same as all
    # human: the tie goes to fewer handovers.
    tie = resources(
        resource("human", {"A": cap(10.0), "B": cap(4.0)}),
        resource("robot", {"A": cap(12.0), "B": cap(2.0)}),
        handover_s=1.0,
    )
    t = allocate(tree("A", "B", "A"), tie, "min-time-handover")
    assert (t.handovers, t.expected_makespan_s) == (0, 24.0)


def test_cannot_makes_a_resource_impossible_and_must_forces_one() -> None:
    rs = resources(
        resource("human", {"Insert": cap(15.0)}, must=["Complete_Assembly"]),
        resource("robot", {"Insert": cap(1.0), "Complete_Assembly": cap(1.0)}, cannot=["Find"]),
    )
    job = tree(("Find", "Move_Arm"), "Insert", "Complete_Assembly")
    for policy in POLICIES:
        first, insert, last = allocate(job, rs, policy).assignments
        assert first.resource == "human" and first.alternative is None
        assert first.reason == "only human can: robot cannot do Find"
        assert insert.resource == "robot"
        assert last.resource == "human" and last.reason == "human must do Complete_Assembly"
        assert (last.alternative, last.alternative_s) == ("robot", 1.0)  # shown, not allowed


def test_no_resource_able_is_an_allocation_error_naming_the_subtask() -> None:
    rs = resources(resource("human", {}, cannot=["Weld"]), resource("robot", {}, cannot=["Weld"]))
    with pytest.raises(AllocationError, match=r"no resource may do subtask 2 \(Weld\(Part\)\)"):
        allocate(tree("Grasp", "Weld"), rs)


def test_two_musts_in_one_grouped_subtask_conflict() -> None:
    rs = resources(resource("human", {}, must=["Find"]), resource("robot", {}, must=["Move_Arm"]))
    with pytest.raises(AllocationError, match="human must do Find and robot must do Move_Arm"):
        allocate(tree(("Find", "Move_Arm")), rs)


def test_a_single_resource_does_everything() -> None:
    rs = resources(resource("robot", {"A": cap(2.0, 0.5)}), handover_s=9.0)
    a = allocate(tree("A", "A"), rs, "max-success")
    assert [x.resource for x in a.assignments] == ["robot", "robot"]
    assert a.assignments[0].reason == "the only resource"
    assert (a.expected_makespan_s, a.handovers) == (8.0, 0)


def test_an_unknown_policy_is_an_allocation_error() -> None:
    rs = resources(resource("robot", {}))
    with pytest.raises(AllocationError, match="expected a policy of min-time, max-success"):
        allocate(tree("A"), rs, "fastest")
