"""One realistic message of every type: a stretch of a Cranfield run, in the order sent."""

from __future__ import annotations

from symbiont.bus.messages import (
    AUTOMATED_MONITOR,
    DYNAMIC_TASK_ALLOCATOR,
    EXECUTIVE,
    HUMAN_INTERFACE,
    JOB_PLANNER,
    SIMULATED_CELL,
    ActualReading,
    AllocationApproved,
    AllocationOverridden,
    AllocationProposed,
    AllocationRejected,
    AllocationRequested,
    ApprovalRequested,
    Assignment,
    CellChanged,
    CellState,
    CellStateRequested,
    Checkpoint,
    Choice,
    ContinuingSpan,
    Discrepancy,
    Dispatch,
    EmtRowData,
    ExpectedReading,
    FaultInjected,
    GoalChecked,
    GoalCheckRequested,
    GoalGiven,
    HumanDecision,
    HumanDecisionRequested,
    JobAborted,
    JobCompleted,
    JobFileData,
    Message,
    ModuleStatus,
    OperatorAction,
    OptionData,
    Override,
    Overrun,
    PlanFailed,
    PlanReady,
    PlanRequested,
    PlanRevised,
    ReallocateRequested,
    ReplanRequested,
    RunInterrupted,
    RunResumed,
    RunStarted,
    SensorCheck,
    SensorReading,
    SubtaskCompleted,
    SubtaskData,
    SubtaskFailed,
    SubtaskInterrupted,
    SubtaskStarted,
    TaskTreeData,
    WorldModelUpdated,
)

GOAL = ("Assembled(Lever,Jig_axis)",)
STATE = ("Handempty", "At(Hand,Home)", "Positioned(Lever,Tray)")
PLAN = (
    "Find(Lever)",
    "Move_Arm(Home,Lever:Hover_pos)",
    "Grasp(Lever)",
    "Move_Arm(Lever:Hover_pos,Jig_axis)",
)
TREE = TaskTreeData(
    job="cranfield",
    subtasks=(
        SubtaskData(id=1, name="Find + Move_Arm", elements=PLAN[:2]),
        SubtaskData(id=2, name="Grasp", elements=(PLAN[2],)),
        SubtaskData(id=3, name="Move_Arm", elements=(PLAN[3],)),
    ),
)
EMT = (
    EmtRowData(
        subtask="Grasp(Lever)",
        preconditions=("Handempty", "At(Hand,Lever:Hover_pos)"),
        add=("Grasped(Lever)",),
        delete=("Handempty", "Positioned(Lever,-)"),
    ),
    EmtRowData(
        subtask="Move_Arm(Lever:Hover_pos,Jig_axis)",
        preconditions=(),
        add=("At(Hand,Jig_axis)",),
        delete=("At(Hand,-)",),
    ),
)
SPANS = (
    ContinuingSpan(condition="Found(Lever)", first=1, last=1),
    ContinuingSpan(condition="Grasped(Lever)", first=2, last=2),
)
ASSIGNMENTS = (
    Assignment(
        subtask_id=1,
        resource="human",
        expected_s=14.0,
        alternative="robot",
        alternative_s=21.5,
        reason="minimum expected time",
    ),
    Assignment(
        subtask_id=2,
        resource="robot",
        expected_s=6.25,
        alternative=None,
        alternative_s=None,
        reason="the human cannot Grasp at this site",
    ),
)
GRASPED_V = ((ExpectedReading("tactile", "1"), ExpectedReading("gripper_width", ">0")),)
READINGS = (
    ActualReading("tactile", 0),
    ActualReading("gripper_width", 0.0),
    ActualReading("position", (3.0, 4.0, 5.0, 90.0, 45.0, 60.0)),
    ActualReading("stuck", False),
    ActualReading("label", "Lever"),
)

EXAMPLES: tuple[Message, ...] = (
    RunStarted(
        time_s=0.0,
        sender=EXECUTIVE,
        job="cranfield",
        version="0.1.0",
        seed=7,
        planner="goalstack",
        policy="min-time-handover",
        started_utc="2026-12-16T20:45:01.123Z",
        files=(JobFileData("rules", "examples/cranfield/rules.txt", "ab" * 32),),
        options=(OptionData("approve", "true"), OptionData("realtime", "")),
        monitored=True,
    ),
    GoalGiven(time_s=0.0, sender=HUMAN_INTERFACE, correlation_id="h#1", job="cranfield", goal=GOAL),
    PlanRequested(
        time_s=0.0,
        sender=EXECUTIVE,
        correlation_id="executive#1",
        job="cranfield",
        goal=GOAL,
        state=STATE,
        planner="goal-stack",
    ),
    PlanReady(
        time_s=0.0,
        sender=JOB_PLANNER,
        correlation_id="executive#1",
        plan=PLAN,
        emt=EMT,
        task_tree=TREE,
        continuing_spans=SPANS,
    ),
    PlanFailed(
        time_s=0.0,
        sender=JOB_PLANNER,
        correlation_id="h#1",
        reason="no operator adds Assembled(Lever,Jig_axis)",
    ),
    AllocationRequested(
        time_s=0.0,
        sender=EXECUTIVE,
        correlation_id="executive#2",
        task_tree=TREE,
        policy="handover",
    ),
    AllocationProposed(
        time_s=0.0,
        sender=DYNAMIC_TASK_ALLOCATOR,
        correlation_id="executive#2",
        assignments=ASSIGNMENTS,
        expected_makespan_s=20.25,
        policy="handover",
    ),
    ApprovalRequested(
        time_s=0.0,
        sender=EXECUTIVE,
        correlation_id="executive#3",
        assignments=ASSIGNMENTS,
        expected_makespan_s=20.25,
    ),
    AllocationApproved(
        time_s=3.5,
        sender=HUMAN_INTERFACE,
        correlation_id="executive#3",
        overrides=(Override(subtask_id=1, resource="robot"),),
    ),
    AllocationRejected(
        time_s=3.5, sender=HUMAN_INTERFACE, correlation_id="executive#3", reason="not today"
    ),
    AllocationOverridden(
        time_s=3.5,
        sender=EXECUTIVE,
        correlation_id="executive#4",
        overrides=(Override(subtask_id=1, resource="robot"),),
    ),
    Dispatch(
        time_s=3.5,
        sender=EXECUTIVE,
        subtask_id=1,
        elements=PLAN[:2],
        resource="robot",
        expected_s=21.5,
    ),
    SubtaskStarted(time_s=3.5, sender="robot", subtask_id=1, resource="robot"),
    SubtaskCompleted(time_s=24.0, sender="robot", subtask_id=1, resource="robot", actual_s=20.5),
    WorldModelUpdated(
        time_s=24.0,
        sender=AUTOMATED_MONITOR,
        added=("Found(Lever)", "At(Hand,Lever:Hover_pos)"),
        deleted=("At(Hand,Home)",),
        subtask_id=1,
    ),
    Discrepancy(
        time_s=31.25,
        sender=AUTOMATED_MONITOR,
        subtask_id=3,
        resource="robot",
        check="continuing",
        condition="Grasped(Lever)",
        expected=GRASPED_V,
        actual=READINGS,
    ),
    Overrun(
        time_s=40.0,
        sender=AUTOMATED_MONITOR,
        subtask_id=3,
        resource="robot",
        elapsed_s=16.0,
        expected_s=8.0,
    ),
    HumanDecisionRequested(
        time_s=31.25,
        sender=AUTOMATED_MONITOR,
        correlation_id="automated_monitor#1",
        subtask_id=3,
        resource="robot",
        problem="Grasped(Lever) no longer holds while moving to Jig_axis",
        condition="Grasped(Lever)",
        options=("replan", "ignore"),
        label="3",
        name="Move_Arm(Lever:Hover_pos,Jig_axis)",
        check="continuing",
        readings=(
            SensorCheck("tactile", "1", "0", False),
            SensorCheck("gripper_width", ">0", "8", True),
        ),
        elapsed_s=4.5,
        expected_s=8.0,
        choices=(
            Choice(
                "replan",
                "insert the plan fix for dropped(Lever) (3 steps), then go on",
                ("Find(Lever)", "Move_Arm(Curr_Loc,Lever:Hover_pos)", "Grasp(Lever)"),
            ),
            Choice("ignore", "carry on with the subtask; the world model follows the sensors"),
        ),
    ),
    HumanDecision(
        time_s=33.0,
        sender=HUMAN_INTERFACE,
        correlation_id="automated_monitor#1",
        decision="replan",
        decided_by="script",
    ),
    OperatorAction(
        time_s=33.0,
        sender=HUMAN_INTERFACE,
        action="decide",
        source="web:3f2a9c1e",
        subtask_id=8,
        detail="replan",
    ),
    ReallocateRequested(
        time_s=33.0,
        sender=AUTOMATED_MONITOR,
        correlation_id="automated_monitor#2",
        subtask_id=3,
        to_resource="human",
    ),
    ReplanRequested(
        time_s=33.0,
        sender=AUTOMATED_MONITOR,
        correlation_id="automated_monitor#3",
        job="cranfield",
        state=("Handempty", "At(Hand,Jig_axis)", "Positioned(Lever,Floor)"),
        subtask_id=3,
        reason="dropped(Lever) has no plan fix",
    ),
    SubtaskFailed(
        time_s=50.0, sender="human", subtask_id=4, resource="human", reason="gave up after 3 tries"
    ),
    SubtaskInterrupted(
        time_s=51.0,
        sender="automated_monitor",
        subtask_id=4,
        resource="robot",
        reason="replan: Grasped(Lever) no longer holds",
    ),
    PlanRevised(
        time_s=51.0,
        sender="automated_monitor",
        kind="fix",
        plan=PLAN,
        emt=EMT,
        task_tree=TREE,
        assignments=ASSIGNMENTS,
        reason="dropped(Lever): Find(Lever), Move_Arm(Curr_Loc,Lever:Hover_pos), Grasp(Lever)",
        latency_s=0.002,
        continuing_spans=SPANS,
    ),
    SensorReading(
        time_s=54.5, sender="sensors", sensor="position", value=(3.0, 4.0, 5.0, 90.0, 45.0, 60.0)
    ),
    FaultInjected(
        time_s=55.0, sender=SIMULATED_CELL, kind="drop", subtask_id=8, detail="dropped(Lever)"
    ),
    GoalCheckRequested(
        time_s=120.5, sender=EXECUTIVE, correlation_id="executive#9", job="cranfield"
    ),
    GoalChecked(
        time_s=120.5, sender=AUTOMATED_MONITOR, correlation_id="executive#9", verdict="holds"
    ),
    JobCompleted(time_s=120.5, sender=EXECUTIVE, job="cranfield", makespan_s=120.5),
    JobAborted(time_s=120.5, sender=EXECUTIVE, job="cranfield", reason="the human stopped it"),
    CellChanged(
        time_s=55.0,
        sender=SIMULATED_CELL,
        added=("Handempty",),
        deleted=("Grasped(Lever)",),
        cause="drop",
    ),  # fmt: skip
    CellStateRequested(time_s=56.0, sender="sensors", correlation_id="sensors#1"),
    CellState(
        time_s=56.0,
        sender=SIMULATED_CELL,
        correlation_id="sensors#1",
        conditions=("At(Lever,Parts_tray)", "Handempty"),
    ),  # fmt: skip
    ModuleStatus(time_s=55.0, sender=EXECUTIVE, module="robot", present=False),
    RunInterrupted(time_s=130.0, sender=EXECUTIVE, job="cranfield", signal="SIGINT", subtask_id=12),
    RunResumed(
        time_s=130.0, sender=EXECUTIVE, job="cranfield", lines=212, subtask_id=12, finding="done"
    ),
    Checkpoint(
        time_s=120.0,
        sender=EXECUTIVE,
        file="x.200.checkpoint",
        sha256="ab" * 32,
        lines=200,
        messages=200,
        version="0.1.0",
    ),
)
