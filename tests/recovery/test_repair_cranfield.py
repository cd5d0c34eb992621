"""Recovery on the Cranfield job (3.3): the report's dropped Lever, other fixes, kernel
resumption and complete replanning, each repaired plan checked by replay."""

from __future__ import annotations

from dataclasses import replace

import pytest
from recovery_examples import CRANFIELD, FIXES, GOAL, PLAN, cond, replays, world_after

from symbiont.planning.problem import Limits
from symbiont.planning.validate import validate_plan
from symbiont.recovery.fixes import ConditionCheck, PlanFixes
from symbiont.recovery.repair import Recovery, RecoveryKind, recover

JIG_AXIS_MOVE = 11
"""Step 12 of Appendix B, ``Move_Arm(Curr_Loc,Jig_axis>Hover_pos)``, 0-based."""


def names(steps: object) -> list[str]:
    return [str(s) for s in steps]  # type: ignore[attr-defined]


def assert_reaches_goal(r: Recovery, world: tuple[object, ...]) -> None:
    """The new remainder replays from the world to the goal, and is the replay's own."""
    here = replace(CRANFIELD, state=world)
    v = validate_plan(here, [s.name for s in r.actions])
    assert v.ok, v.reason
    assert v.steps == r.actions
    assert GOAL in v.final_state


def test_the_plan_is_appendix_b() -> None:
    assert len(PLAN) == 119
    assert str(PLAN[JIG_AXIS_MOVE].name) == "Move_Arm(Curr_Loc,Jig_axis>Hover_pos)"
    assert names(PLAN[7:10]) == [
        "Find(Lever)",
        "Move_Arm(Curr_Loc,Lever:Hover_pos)",
        "Grasp(Lever)",
    ]


@pytest.mark.parametrize("as_set", [False, True], ids=["tuple", "frozenset"])
def test_the_dropped_lever_is_fixed_as_the_report_says(as_set: bool) -> None:
    """3.3: the Lever drops while moving to the jig axis; Grasped(Lever) stops holding."""
    world = world_after(JIG_AXIS_MOVE, remove=["Grasped(Lever)"], add=["Handempty"])
    r = recover(
        CRANFIELD,
        frozenset(world) if as_set else world,
        PLAN,
        JIG_AXIS_MOVE,
        cond("Grasped(Lever)"),
        FIXES,
    )
    assert r.kind is RecoveryKind.FIX and r.recovered
    assert r.event == "dropped(Lever)"
    assert names(r.inserted) == [
        "Find(Lever)",
        "Move_Arm(Curr_Loc,Lever:Hover_pos)",
        "Grasp(Lever)",
    ]
    # inserted before the interrupted Move_Arm, which is then redone: the rest is unchanged
    assert r.actions == (*r.inserted, *PLAN[JIG_AXIS_MOVE:])
    assert r.resume_at == JIG_AXIS_MOVE
    assert r.plan[3] == "Move_Arm(Curr_Loc,Jig_axis>Hover_pos)"
    assert_reaches_goal(r, world)
    assert "dropped(Lever)" in r.reason and "step 12" in r.reason
    assert r.seconds > 0


def test_a_missed_grasp_retries_the_approach() -> None:
    """Grasp(Lever) ran, but its ADD LIST Grasped(Lever) does not hold: execution stands at
    the next step, the fix goes before it and stands for the failed Grasp."""
    grasp = 9
    assert str(PLAN[grasp].name) == "Grasp(Lever)"
    world = world_after(grasp + 1, remove=["Grasped(Lever)"], add=["Handempty"])
    violated = cond("Grasped(Lever)")
    r = recover(CRANFIELD, world, PLAN, grasp + 1, violated, FIXES, check=ConditionCheck.ADD_LIST)
    assert (r.kind, r.event) == (RecoveryKind.FIX, "missed(Lever)")
    assert names(r.inserted) == ["Move_Arm(Curr_Loc,Lever:Hover_pos)", "Grasp(Lever)"]
    assert r.actions == (*r.inserted, *PLAN[grasp + 1 :])
    assert r.resume_at == grasp + 1
    assert_reaches_goal(r, world)


def test_an_object_stuck_in_the_gripper_is_released_again() -> None:
    """Handempty has no parameters: the object is bound from the interrupted Release."""
    release = 13
    assert str(PLAN[release].name) == "Release(Lever)"
    world = world_after(release + 1, remove=["Handempty"], add=["Grasped(Lever)"])
    add = ConditionCheck.ADD_LIST
    r = recover(CRANFIELD, world, PLAN, release + 1, cond("Handempty"), FIXES, check=add)
    assert (r.kind, r.event) == (RecoveryKind.FIX, "stuck(Lever)")
    assert names(r.inserted) == ["Release(Lever)"]
    assert r.actions == (*r.inserted, *PLAN[release + 1 :])
    assert_reaches_goal(r, world)
    # the last step's ADD LIST: execution stands at the end of the plan
    ended = world_after(len(PLAN), remove=["Assembled(Benchmark)"])
    r = recover(CRANFIELD, ended, PLAN, len(PLAN), GOAL, None, check=add)
    assert (r.kind, r.event, r.resume_at) == (RecoveryKind.KERNEL, "", len(PLAN) - 1)


def test_a_fix_that_does_not_replay_falls_back_to_the_kernel() -> None:
    """The drop is found only before Place(Lever,Jig_axis): the fix re-grasps the Lever but
    leaves the hand away from the jig axis, so Place cannot follow; the existing plan is
    resumed where it moves to the Lever again."""
    place = 12
    assert str(PLAN[place].name) == "Place(Lever,Jig_axis)"
    world = world_after(place, remove=["Grasped(Lever)"], add=["Handempty"])
    r = recover(CRANFIELD, world, PLAN, place, cond("Grasped(Lever)"), FIXES)
    assert r.kind is RecoveryKind.KERNEL
    assert r.event == "dropped(Lever)"  # recognised, but its fix was rejected
    assert "does not replay" in r.reason
    assert r.resume_at == 8 and str(PLAN[8].name) == "Move_Arm(Curr_Loc,Lever:Hover_pos)"
    assert r.actions == PLAN[8:] and r.inserted == ()
    assert_reaches_goal(r, world)


def test_a_check_the_event_does_not_name_is_not_that_event() -> None:
    """dropped(*object) is for continuing conditions and preconditions, not ADD lists."""
    only_dropped = PlanFixes(FIXES.events[:1])
    world = world_after(JIG_AXIS_MOVE, remove=["Grasped(Lever)"], add=["Handempty"])
    args = (CRANFIELD, world, PLAN, JIG_AXIS_MOVE, cond("Grasped(Lever)"), only_dropped)
    assert recover(*args, check=ConditionCheck.ADD_LIST).event == ""
    assert recover(*args, check=ConditionCheck.CONTINUING).kind is RecoveryKind.FIX


def test_a_violation_with_no_fix_resumes_at_the_kernel() -> None:
    """The vision system loses the jig axis during the move to it: no event of P; the
    plan is valid again from its Find(Jig_axis), one step back."""
    world = world_after(JIG_AXIS_MOVE, remove=["Found(Jig_axis)"])
    r = recover(CRANFIELD, world, PLAN, JIG_AXIS_MOVE, cond("Found(Jig_axis)"), FIXES)
    assert (r.kind, r.event) == (RecoveryKind.KERNEL, "")
    assert r.resume_at == 10 and str(PLAN[10].name) == "Find(Jig_axis)"
    assert r.actions == PLAN[10:]
    assert "no problem event" in r.reason and "redoing 1 step" in r.reason
    assert_reaches_goal(r, world)


def test_kernel_resumption_skips_work_already_done() -> None:
    """Interrupted at Find(Lever) (the human said replan), but the world is already past
    the next two steps: the Lever found and the hand above it. Resume at the Grasp."""
    find = 7
    world = world_after(find + 2)
    r = recover(CRANFIELD, world, PLAN, find, None, FIXES)
    assert r.kind is RecoveryKind.KERNEL
    assert r.resume_at == find + 2 and str(PLAN[find + 2].name) == "Grasp(Lever)"
    assert r.actions == PLAN[find + 2 :]
    assert "skipping 2 steps already done" in r.reason
    assert_reaches_goal(r, world)


def test_nothing_is_left_when_the_goal_already_holds() -> None:
    world = world_after(len(PLAN))
    r = recover(CRANFIELD, world, PLAN, 100, None, FIXES)
    assert (r.kind, r.resume_at, r.actions) == (RecoveryKind.KERNEL, len(PLAN), ())


@pytest.mark.parametrize("planner", ["search", "goalstack", "backtrack"])
def test_no_fix_and_no_valid_remainder_replans_completely(planner: str) -> None:
    """Casing1 knocked off the jig while the Lever is carried: no event, and no suffix of
    the plan puts it back (its Grasp needs the hand empty): a complete replan, which
    completes."""
    world = world_after(JIG_AXIS_MOVE, remove=["Positioned(Casing1,Jig_lower_center)"])
    violated = cond("Positioned(Casing1,Jig_lower_center)")
    r = recover(CRANFIELD, world, PLAN, JIG_AXIS_MOVE, violated, FIXES, planner=planner)
    assert r.kind is RecoveryKind.REPLAN, r.reason
    assert r.resume_at is None and r.inserted == ()
    assert "no remainder of the plan is valid" in r.reason
    assert_reaches_goal(r, world)
    assert "Release(Lever)" in r.plan  # the hand must be emptied first
    # planned to the kernel of the interrupted step, then the old plan from there (3.1)
    assert "steps to the kernel of step 12" in r.reason
    new = len(r.actions) - (len(PLAN) - JIG_AXIS_MOVE)
    assert 0 < new <= 10
    assert r.plan[new:] == tuple(str(s.name) for s in PLAN[JIG_AXIS_MOVE:])


def test_when_the_kernel_cannot_be_reached_the_goal_is_planned_for() -> None:
    """The hand jams (nothing grasped, not empty): no plan reaches the kernel of step 12,
    so a complete replan is tried before recovery gives up, and the reason says both."""
    world = world_after(JIG_AXIS_MOVE, remove=["Grasped(Lever)"])
    r = recover(CRANFIELD, world, PLAN, JIG_AXIS_MOVE, None, FIXES, planner="goalstack")
    assert r.kind is RecoveryKind.FAILED
    assert "no plan to the kernel of step 12" in r.reason
    assert "goalstack found no plan from the current world" in r.reason


def test_recovery_fails_with_a_reason_when_nothing_reaches_the_goal() -> None:
    """The gripper jams: the Lever is gone and the hand is not empty either. The fix's
    Grasp cannot run, no suffix works, and no plan exists."""
    world = world_after(JIG_AXIS_MOVE, remove=["Grasped(Lever)"])
    r = recover(CRANFIELD, world, PLAN, JIG_AXIS_MOVE, cond("Grasped(Lever)"), FIXES)
    assert r.kind is RecoveryKind.FAILED and not r.recovered
    assert r.actions == ()
    assert "its plan fix does not replay" in r.reason
    assert "search found no plan" in r.reason


def test_replanning_limits_and_unknown_planners_fail_with_a_reason() -> None:
    world = world_after(JIG_AXIS_MOVE, remove=["Positioned(Casing1,Jig_lower_center)"])
    args = (CRANFIELD, world, PLAN, JIG_AXIS_MOVE, None, FIXES)
    r = recover(*args, planner="goalstack", limits=Limits(max_iterations=1))
    assert r.kind is RecoveryKind.FAILED
    assert "goalstack found no plan from the current world: step 1: gave up after 1" in r.reason
    r = recover(*args, planner="no-such-planner")
    assert r.kind is RecoveryKind.FAILED and "no planner is named 'no-such-planner'" in r.reason


def test_the_interrupted_step_must_be_in_the_plan() -> None:
    with pytest.raises(IndexError, match="not in a plan of 119 steps"):
        recover(CRANFIELD, world_after(0), PLAN, 120, None, FIXES)


def test_recovery_leaves_its_inputs_alone() -> None:
    world = world_after(JIG_AXIS_MOVE, remove=["Grasped(Lever)"], add=["Handempty"])
    before = (world, tuple(PLAN), CRANFIELD.state)
    recover(CRANFIELD, world, PLAN, JIG_AXIS_MOVE, cond("Grasped(Lever)"), FIXES)
    assert (world, tuple(PLAN), CRANFIELD.state) == before
    assert replays(CRANFIELD, CRANFIELD.state, PLAN)


def test_a_kernel_too_far_back_can_be_refused_for_a_replan() -> None:
    """Casing1 knocked off after step 70 with the hand empty: the plan is valid again only
    from its second step (Casing1 is still found) -- redoing 69 steps, every part moved
    again -- while a new plan needs fewer. ``max_redo`` bounds the steps a resumption may repeat."""
    at = 70
    world = world_after(at, remove=["Positioned(Casing1,Jig_lower_center)"])
    violated = cond("Positioned(Casing1,Jig_lower_center)")
    far = recover(CRANFIELD, world, PLAN, at, violated, FIXES)
    assert (far.kind, far.resume_at) == (RecoveryKind.KERNEL, 1)
    assert "redoing 69 steps" in far.reason
    r = recover(CRANFIELD, world, PLAN, at, violated, FIXES, max_redo=10)
    assert r.kind is RecoveryKind.REPLAN
    assert (
        "only from step 2 Move_Arm(Curr_Loc,Casing1:Hover_pos), 69 steps back (more than 10)"
        in r.reason
    )
    assert len(r.actions) < len(far.actions)
    assert_reaches_goal(r, world)
    near = recover(
        CRANFIELD,
        world_after(JIG_AXIS_MOVE, remove=["Found(Jig_axis)"]),
        PLAN,
        JIG_AXIS_MOVE,
        cond("Found(Jig_axis)"),
        FIXES,
        max_redo=1,
    )
    assert (near.kind, near.resume_at) == (RecoveryKind.KERNEL, 10)
