"""The task tree for the DTA (2.3.8): groupings are data in the job."""

from __future__ import annotations

from symbiont.planning.goalstack import GoalStackPlanner
from symbiont.planning.task_tree import Grouping, build_task_tree

from conftest import load_example


def cranfield_steps():  # type: ignore[no-untyped-def]
    return GoalStackPlanner().plan(load_example("cranfield").problem).steps


def test_find_and_its_move_arm_are_one_subtask() -> None:
    job = load_example("cranfield")
    tree = build_task_tree(job.name, cranfield_steps(), job.groupings)
    assert tree.job == "Cranfield Benchmark assembly"
    # 17 parts, each with a Find+Move_Arm to the part and one to its target: 34 groups
    assert len(tree.subtasks) == 119 - 34
    first = tree.subtasks[0]
    assert first.id == 1 and first.first_step == 1
    assert [str(e) for e in first.elements] == [
        "Find(Casing1)",
        "Move_Arm(Curr_Loc,Casing1:Hover_pos)",
    ]
    assert first.name == "Find(Casing1) + Move_Arm(Curr_Loc,Casing1:Hover_pos)"
    second = tree.subtasks[1]
    assert (second.id, second.first_step, second.name) == (2, 3, "Grasp(Casing1)")
    assert [s.id for s in tree.subtasks] == list(range(1, len(tree.subtasks) + 1))
    flat = [str(e) for s in tree.subtasks for e in s.elements]
    assert flat == [str(s) for s in cranfield_steps()]


def test_without_groupings_every_operator_is_a_subtask() -> None:
    tree = build_task_tree("job", cranfield_steps())
    assert len(tree.subtasks) == 119
    assert all(len(s.elements) == 1 for s in tree.subtasks)


def test_groupings_are_configurable_and_tried_in_order() -> None:
    steps = cranfield_steps()
    tree = build_task_tree(
        "job",
        steps,
        [Grouping(("Grasp", "Find", "Move_Arm", "Place")), Grouping(("Find", "Move_Arm"))],
    )
    names = [s.name for s in tree.subtasks[:3]]
    assert names == [
        "Find(Casing1) + Move_Arm(Curr_Loc,Casing1:Hover_pos)",
        "Grasp(Casing1) + Find(Jig_lower_center) + Move_Arm(Curr_Loc,Jig_lower_center>Hover_pos)"
        " + Place(Casing1,Jig_lower_center)",
        "Release(Casing1)",
    ]


def test_a_grouping_needs_consecutive_steps() -> None:
    steps = cranfield_steps()
    tree = build_task_tree("job", steps, [Grouping(("Find", "Grasp"))])
    assert len(tree.subtasks) == 119
