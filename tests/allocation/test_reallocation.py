"""The human's overrides before execution, and reallocation at run time (3.2.1)."""

from __future__ import annotations

import pytest
from allocation_examples import cap, resource, resources, tree

from symbiont.allocation.allocator import Allocation, allocate, reallocate
from symbiont.allocation.policies import POLICIES
from symbiont.errors import AllocationError

# human: A 10 s, B 4 s; robot: A 12 s, B 2 s; 5 s per handover (as in the policies' tests)
RESOURCES = resources(
    resource("human", {"A": cap(10.0), "B": cap(4.0)}),
    resource("robot", {"A": cap(12.0), "B": cap(2.0)}, cannot=["C"]),
    handover_s=5.0,
)
JOB = tree("A", "B", "A", "B")


def resources_of(allocation: Allocation) -> list[str]:
    return [a.resource for a in allocation.assignments]


@pytest.mark.parametrize("policy", list(POLICIES))
def test_every_policy_honours_the_overrides(policy: str) -> None:
    allocation = allocate(JOB, RESOURCES, policy, {1: "robot", 4: "human"})
    assert resources_of(allocation)[0] == "robot"
    assert resources_of(allocation)[3] == "human"
    assert allocation.assignment(1).reason == "override: the human chose robot"
    assert allocation.assignment(1).alternative == "human"
    assert allocation.overrides == ((1, "robot"), (4, "human"))


def test_the_rest_is_allocated_around_an_override() -> None:
    # With subtask 1 forced to the robot (12 s), keeping the arm there is best: B 2, A 12,
    # B 2 = 28 s in all, against 12 + 5 + 4 + 10 + 4 = 35 s handing it back to the human.
    # (Without the override, all human is 10 + 4 + 10 + 4 = 28 s too.)
    allocation = allocate(JOB, RESOURCES, "min-time-handover", {1: "robot"})
    assert resources_of(allocation) == ["robot", "robot", "robot", "robot"]
    assert allocation.expected_makespan_s == 28.0
    assert allocate(JOB, RESOURCES, "min-time-handover").expected_makespan_s == 28.0


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        ({9: "human"}, r"override 9=human: expected a subtask id \(1\.\.4\), found 9"),
        ({2: "crane"}, "override 2=crane: expected a resource of human, robot, found 'crane'"),
    ],
)
def test_an_override_must_name_a_subtask_and_a_resource(
    overrides: dict[int, str], message: str
) -> None:
    with pytest.raises(AllocationError, match=message):
        allocate(JOB, RESOURCES, "min-time", overrides)


def test_an_override_cannot_break_cannot_or_must() -> None:
    with pytest.raises(AllocationError, match="override 1=robot: robot cannot do C") as e:
        allocate(tree("C"), RESOURCES, "min-time", {1: "robot"})
    assert e.value.subtask == 1
    strict = resources(resource("human", {}, must=["A"]), resource("robot", {}))
    with pytest.raises(AllocationError, match="override 1=robot: human must do A"):
        allocate(tree("A"), strict, "min-time", {1: "robot"})


def test_reallocation_gives_the_subtask_to_the_resource_and_recomputes_the_rest() -> None:
    before = allocate(JOB, RESOURCES, "min-time-handover")
    assert resources_of(before) == ["human"] * 4
    # The human, holding the arm, has trouble with subtask 3 and asks for the robot.
    after = reallocate(before, JOB, RESOURCES, 3, "robot", holder_of_arm="human")
    assert [a.subtask_id for a in after.assignments] == [3, 4]
    # subtask 3 goes to the robot; subtask 4 is recomputed: robot B 2 s beats 5 + 4 s
    assert resources_of(after) == ["robot", "robot"]
    assert after.assignment(3).reason == "override: the human chose robot"
    assert (after.handovers, after.expected_makespan_s) == (1, 5.0 + 12.0 + 2.0)
    assert after.assignment(3).start_s == 5.0  # the handover from the human comes first
    assert after.holder_of_arm == "human" and after.policy == "min-time-handover"


def test_reallocation_keeps_the_humans_earlier_overrides_of_later_subtasks() -> None:
    before = allocate(JOB, RESOURCES, "min-time-handover", {4: "human"})
    after = reallocate(before, JOB, RESOURCES, 3, "robot", holder_of_arm="human")
    assert resources_of(after) == ["robot", "human"]
    assert after.overrides == ((3, "robot"), (4, "human"))
    assert (after.handovers, after.expected_makespan_s) == (2, 5.0 + 12.0 + 5.0 + 4.0)


def test_reallocation_starts_from_the_holder_of_the_arm() -> None:
    before = allocate(tree("A", "B", "A", "B", "A"), RESOURCES, "min-time-handover")
    job = tree("A", "B", "A", "B", "A")
    # The robot holds the arm after failing subtask 2; the human takes subtask 2 back.
    after = reallocate(before, job, RESOURCES, 2, "human", holder_of_arm="robot")
    assert resources_of(after) == ["human", "human", "human", "human"]
    assert after.handovers == 1
    # If the robot keeps subtask 2, it keeps the arm: B 2, A 12, B 2, A 12 = 28 s against
    # 2 + 5 + 10 + 4 + 10 = 31 s handing the rest back to the human.
    kept = reallocate(before, job, RESOURCES, 2, "robot", holder_of_arm="robot")
    assert resources_of(kept)[0] == "robot" and kept.handovers == 0
    assert resources_of(kept) == ["robot", "robot", "robot", "robot"]


def test_reallocating_a_subtask_outside_the_allocation_is_an_error() -> None:
    before = allocate(JOB, RESOURCES)
    with pytest.raises(AllocationError, match=r"reallocate 7=human: expected a subtask"):
        reallocate(before, JOB, RESOURCES, 7, "human", holder_of_arm=None)
    with pytest.raises(AllocationError, match="override 2=crane"):
        reallocate(before, JOB, RESOURCES, 2, "crane", holder_of_arm=None)
