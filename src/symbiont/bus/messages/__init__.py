"""Every message the symbiont's modules send one another (Section 4), and its JSON form.

The report's modules cooperate "by the sending and receiving of messages" (Section 4; pipes
under OS-9). Each message is a frozen ``msgspec`` struct of plain data -- str, int, float, bool,
None, tuples, and small frozen records -- so that it crosses a process or a network
unchanged: ``to_json`` and ``from_json`` round-trip every one exactly, the class named by a
``"type"`` field (the registry ``MESSAGE_TYPES``; ``schema()`` is their JSON Schema).
The messages are split by concern: ``planning`` (the Job Planner, Section 2), ``allocation``
(the DTA), ``execution`` (the executive and the resources), ``monitoring`` (the Automated
Monitor and recovery, Section 3), ``interface`` (what a person did at the human
interface), ``cell`` (the simulated cell's true world, issue 11); ``base`` holds what every
message carries and ``codec`` the JSON form. Conditions and actions travel as their canonical
strings (``Grasped(Lever)``, ``Move_Arm(Curr_Loc,Lever:Hover_pos)``).

Every message carries ``time_s``, the clock time it was sent, and ``sender``, the module that
sent it. A ``Request`` goes to the one module that answers its type and is answered by a
``Reply`` with the same ``correlation_id`` (``REPLY_TYPES`` lists the replies each request
may get); every other message is published to whoever subscribes.

Every run begins with ``RunStarted``, its header: what was run, with which options and files
(the first line of every event log).

The program flows of the reasoning modules, as Figs. 5-7 would draw them (the report
describes them but does not show them)::

    Job Planner (Fig. 5)
      wait for GoalGiven (human), PlanRequested (executive) or ReplanRequested (Monitor, 3.3)
        plan to the goal (2.3); build the EMT (2.3.3) and the DTA task tree (2.3.8)
        reply PlanReady(plan, EMT, task tree), or PlanFailed(reason)
      on WorldModelUpdated: apply its ADD/DELETE lists to the world model (3.2.3)
      until JobCompleted or JobAborted

    Dynamic Task Allocator (Fig. 6)
      wait for AllocationRequested(task tree, policy) -- a new plan, or a plan fix (3.3)
        allocate every subtask; reply AllocationProposed(assignments, expected makespan)
      wait for AllocationOverridden (the human's overrides, before execution)
        pin the overridden subtasks, recompute the rest; reply AllocationProposed
      wait for ReallocateRequested (the human said "reallocate", 3.2.1)
        give the subtask to the other resource, recompute the rest; reply AllocationProposed
      until JobCompleted or JobAborted

    Automated Monitor (Fig. 7)
      on PlanReady: keep the EMT (3.2.1)
      on Dispatch: note the expected seconds (3.2.2); check the subtask's PRECONDITIONS
      while the subtask runs (SubtaskStarted ..): sample its CONTINUING CONDITIONS, watch
        the elapsed time against the expected
      on SubtaskCompleted: check its ADD LIST; publish WorldModelUpdated(ADD, DELETE) (3.2.3)
      on a condition that fails, an overrun or a SubtaskFailed: publish Discrepancy or
        Overrun, then request HumanDecisionRequested -> HumanDecision (3.2.1):
          ignore      carry on
          reallocate  ReallocateRequested to the DTA; the subtask starts anew
          replan      insert the plan fix and AllocationRequested for its subtasks (3.3),
                      or, with no fix, ReplanRequested to the Job Planner
      on GoalCheckRequested (the plan ran out): the goal must hold; if not, a Discrepancy
        and the human's decision as above (ignore ends the job aborted); reply GoalChecked
      until JobCompleted or JobAborted

The executive and the human interface (Presenter/Interpreter) close the loop: the human
interface sends GoalGiven and answers ApprovalRequested and HumanDecisionRequested; the
executive asks for the plan and its allocation, asks the human to approve it ("Once human
approval is obtained, task execution begins", 3.3), sends AllocationOverridden when the human
changed it, then Dispatches the subtasks in plan order, one at a time on the one arm, waiting
for each SubtaskCompleted, and ends with JobCompleted or JobAborted.
"""

from symbiont.bus.messages.allocation import (
    AllocationApproved,
    AllocationOverridden,
    AllocationProposed,
    AllocationRejected,
    AllocationRequested,
    ApprovalRequested,
    Assignment,
    Override,
    ReallocateRequested,
)
from symbiont.bus.messages.base import (
    AUTOMATED_MONITOR,
    DYNAMIC_TASK_ALLOCATOR,
    EXECUTIVE,
    HUMAN_INTERFACE,
    JOB_PLANNER,
    SIMULATED_CELL,
    Message,
    Record,
    Reply,
    Request,
    Seconds,
)
from symbiont.bus.messages.cell import CellChanged, CellState, CellStateRequested
from symbiont.bus.messages.codec import (
    MESSAGE_TYPES,
    REPLY_TYPES,
    AnyMessage,
    encode,
    from_json,
    schema,
    schema_json,
    to_json,
)
from symbiont.bus.messages.execution import (
    Dispatch,
    FaultInjected,
    JobAborted,
    JobCompleted,
    ModuleStatus,
    SubtaskCompleted,
    SubtaskFailed,
    SubtaskInterrupted,
    SubtaskStarted,
    WorldModelUpdated,
)
from symbiont.bus.messages.interface import OPERATOR_ACTIONS, OperatorAction
from symbiont.bus.messages.monitoring import (
    CHECKS,
    DECIDED_BY,
    DECISIONS,
    GOAL_VERDICTS,
    RESUME_DECISIONS,
    ActualReading,
    Choice,
    Discrepancy,
    ExpectedReading,
    GoalChecked,
    GoalCheckRequested,
    HumanDecision,
    HumanDecisionRequested,
    Overrun,
    PlanRevised,
    Reading,
    SensorCheck,
    SensorReading,
)
from symbiont.bus.messages.planning import (
    ContinuingSpan,
    EmtRowData,
    GoalGiven,
    PlanFailed,
    PlanReady,
    PlanRequested,
    ReplanRequested,
    SubtaskData,
    TaskTreeData,
)
from symbiont.bus.messages.run import (
    Checkpoint,
    JobFileData,
    OptionData,
    ProcessData,
    RunInterrupted,
    RunResumed,
    RunStarted,
)

__all__ = [
    "CellChanged",
    "CellState",
    "CellStateRequested",
    "SIMULATED_CELL",
    "FaultInjected",
    "DECIDED_BY",
    "GOAL_VERDICTS",
    "Choice",
    "GoalChecked",
    "GoalCheckRequested",
    "SensorCheck",
    "JobFileData",
    "OptionData",
    "ProcessData",
    "RunStarted",
    "RunInterrupted",
    "RunResumed",
    "Checkpoint",
    "RESUME_DECISIONS",
    "AllocationApproved",
    "AllocationOverridden",
    "AllocationProposed",
    "AllocationRejected",
    "AllocationRequested",
    "ApprovalRequested",
    "Assignment",
    "Override",
    "ReallocateRequested",
    "AUTOMATED_MONITOR",
    "DYNAMIC_TASK_ALLOCATOR",
    "EXECUTIVE",
    "HUMAN_INTERFACE",
    "JOB_PLANNER",
    "Message",
    "Record",
    "Reply",
    "Request",
    "Seconds",
    "MESSAGE_TYPES",
    "REPLY_TYPES",
    "AnyMessage",
    "encode",
    "from_json",
    "schema",
    "schema_json",
    "to_json",
    "Dispatch",
    "JobAborted",
    "JobCompleted",
    "ModuleStatus",
    "SubtaskCompleted",
    "SubtaskFailed",
    "SubtaskInterrupted",
    "SubtaskStarted",
    "WorldModelUpdated",
    "OPERATOR_ACTIONS",
    "OperatorAction",
    "CHECKS",
    "DECISIONS",
    "Discrepancy",
    "ExpectedReading",
    "HumanDecision",
    "HumanDecisionRequested",
    "Overrun",
    "PlanRevised",
    "Reading",
    "SensorReading",
    "ActualReading",
    "ContinuingSpan",
    "EmtRowData",
    "GoalGiven",
    "PlanFailed",
    "PlanReady",
    "PlanRequested",
    "ReplanRequested",
    "SubtaskData",
    "TaskTreeData",
]
