"""Every message the symbiont's modules send one another (Section 4), and its JSON form.

The report's modules cooperate "by the sending and receiving of messages" (Section 4; pipes
under OS-9). Each message here is a frozen dataclass of plain data -- str, int, float, bool,
None, tuples, and the small frozen records below -- so that it crosses a process or a network
unchanged: ``to_json`` and ``from_json`` round-trip every one exactly, the class named by a
``"type"`` field looked up in the registry ``MESSAGE_TYPES``. Conditions and actions travel
as their canonical strings (``Grasped(Lever)``, ``Move_Arm(Curr_Loc,Lever:Hover_pos)``).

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
      until JobCompleted or JobAborted

The executive and the human interface (Presenter/Interpreter) close the loop: the human
interface sends GoalGiven and answers ApprovalRequested and HumanDecisionRequested; the
executive asks for the plan and its allocation, asks the human to approve it ("Once human
approval is obtained, task execution begins", 3.3), sends AllocationOverridden when the human
changed it, then Dispatches the subtasks in plan order, one at a time on the one arm, waiting
for each SubtaskCompleted, and ends with JobCompleted or JobAborted.
"""

from __future__ import annotations

import json
import math
import types
import typing
from dataclasses import MISSING, dataclass, fields, is_dataclass
from typing import Any

from symbiont.bus.errors import BusError, MessageDecodeError

# The modules of the symbiont (Fig. 1), as they sign their messages.
JOB_PLANNER = "job_planner"
DYNAMIC_TASK_ALLOCATOR = "dynamic_task_allocator"
AUTOMATED_MONITOR = "automated_monitor"
EXECUTIVE = "executive"
HUMAN_INTERFACE = "human_interface"

DECISIONS = ("ignore", "reallocate", "replan")
"""The human's answers to a suspected problem (3.2.1, 3.2.2)."""

CHECKS = ("precondition", "continuing", "add", "sensor")
"""When the Monitor found a discrepancy: before, during or after the subtask (3.2.1); or
``sensor``: a condition failed on readings that no state of the cell explains, and
``suspects`` are the sensors that disagree (``symbiont.monitoring.diagnosis``)."""


def _require(ok: bool, what: str) -> None:
    if not ok:
        raise BusError(what)


def _check_seconds(owner: object, name: str) -> None:
    value = getattr(owner, name)
    _require(
        isinstance(value, int | float)
        and not isinstance(value, bool)
        and math.isfinite(value)
        and value >= 0,
        f"{type(owner).__name__}.{name}: expected seconds >= 0, found {value!r}",
    )


# -- records carried inside messages ------------------------------------------------------


@dataclass(frozen=True, slots=True)
class EmtRowData:
    """One row of the Execution Monitoring Table (2.3.3) as canonical condition strings."""

    subtask: str
    preconditions: tuple[str, ...]
    continuing: tuple[str, ...]
    add: tuple[str, ...]
    delete: tuple[str, ...]


@dataclass(frozen=True, slots=True)
class SubtaskData:
    """A subtask of the DTA task tree (2.3.8): its elemental actions, canonical strings."""

    id: int
    name: str
    elements: tuple[str, ...]


@dataclass(frozen=True, slots=True)
class TaskTreeData:
    """The DTA task tree (2.3.8): job -> subtasks -> elemental sub-subtasks."""

    job: str
    subtasks: tuple[SubtaskData, ...]


@dataclass(frozen=True, slots=True)
class Assignment:
    """The DTA's allocation of one subtask, with the time the Monitor will hold it to (3.2.2).

    ``alternative`` is the best other resource and ``alternative_s`` its expected seconds
    (both ``None`` when no other resource can do the subtask); ``reason`` says why this
    resource was chosen (the policy's criterion, a constraint, or the human's override).
    """

    subtask_id: int
    resource: str
    expected_s: float
    alternative: str | None
    alternative_s: float | None
    reason: str


@dataclass(frozen=True, slots=True)
class Override:
    """The human's choice of resource for one subtask, against the DTA's recommendation."""

    subtask_id: int
    resource: str


@dataclass(frozen=True, slots=True)
class ExpectedReading:
    """One element v_ij of a set V of valid sensor readings (3.2.1), as written in the job.

    ``expected`` is a value (``1``), a comparison (``>0``), ``-`` (does not matter) or the
    reading it stands for once the condition's parameters are known (a pose for ``*loc``).
    """

    sensor: str
    expected: str


Reading = bool | int | float | str | tuple[float, ...]
"""A sensor reading r_j: binary, scalar, a name, or a pose (x, y, z and three angles)."""


@dataclass(frozen=True, slots=True)
class SensorReading:
    """The actual reading r_j of one sensor of the suite S (3.2.1)."""

    sensor: str
    value: Reading


@dataclass(frozen=True, slots=True)
class JobFileData:
    """One file a run read: its role in the job, its path and the SHA-256 of its content."""

    role: str
    """``job`` (job.toml), ``rules``, ``state``, ``goal_file``, ``types``, ``difficulties``,
    ``resources``, ``sensors``, ``recovery``, ``scenario``, ..."""
    path: str
    sha256: str
    """The hex digest of the bytes read, so a log says which version of the file it ran."""


@dataclass(frozen=True, slots=True)
class OptionData:
    """One option a run was started with, by its flag's name, its value as text."""

    name: str
    value: str


# -- messages -------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True, kw_only=True)
class Message:
    """What every message carries: when it was sent, and by which module."""

    time_s: float
    """The virtual or real clock time, in seconds, at which it was sent."""
    sender: str

    def __post_init__(self) -> None:
        _check_seconds(self, "time_s")
        _require(
            isinstance(self.sender, str) and self.sender != "",
            f"{type(self).__name__}.sender: expected a module name, found {self.sender!r}",
        )


@dataclass(frozen=True, slots=True, kw_only=True)
class Request(Message):
    """A message that one responder answers with a ``Reply``."""

    correlation_id: str = ""
    """Names the conversation; empty asks the bus to assign one when it sends the request."""


@dataclass(frozen=True, slots=True, kw_only=True)
class Reply(Message):
    """The answer to a ``Request``, carrying the request's ``correlation_id``."""

    correlation_id: str

    def __post_init__(self) -> None:
        Message.__post_init__(self)
        _require(
            isinstance(self.correlation_id, str) and self.correlation_id != "",
            f"{type(self).__name__}.correlation_id: a reply names the request it answers",
        )


# The start of a run


@dataclass(frozen=True, slots=True, kw_only=True)
class RunStarted(Message):
    """The run itself -> all: the header of a run, the first line of every event log.

    Says what was run and how, so a log can be understood (and the run repeated) on its
    own: the Symbiont ``version``, the random ``seed``, the ``planner`` and allocation
    ``policy``, the ``options`` given, every file of the job with the SHA-256 of its content,
    and ``started_utc``, the wall-clock start (ISO 8601, UTC; ``time_s`` is the run clock's).
    Later concerns extend this message with fields of their own, each with a default, rather
    than adding headers: a log written before a field existed still reads.
    """

    job: str
    version: str
    seed: int
    planner: str
    policy: str
    started_utc: str
    files: tuple[JobFileData, ...] = ()
    options: tuple[OptionData, ...] = ()
    monitored: bool = False
    """Whether the Automated Monitor watches the run (a sensor model and no ``--no-monitor``)."""


# Planning (Section 2)


@dataclass(frozen=True, slots=True, kw_only=True)
class GoalGiven(Request):
    """Human interface -> Job Planner: the human states the job's goal (2.2.2).

    The Job Planner plans from its own world model; it answers PlanReady or PlanFailed.
    """

    job: str
    goal: tuple[str, ...]


@dataclass(frozen=True, slots=True, kw_only=True)
class PlanRequested(Request):
    """Executive (or any module) -> Job Planner: plan from ``state`` to ``goal`` (2.3).

    Sent at the start of a run with the job's environmental conditions (2.2.3); ``planner``
    names one of the planners of ``symbiont.planners`` ("" for the job's default).
    Answered by PlanReady or PlanFailed.
    """

    job: str
    goal: tuple[str, ...]
    state: tuple[str, ...]
    planner: str = ""


@dataclass(frozen=True, slots=True, kw_only=True)
class PlanReady(Reply):
    """Job Planner -> requester (and every subscriber): the job plan, its EMT and task tree.

    ``plan`` is the list of actions t_1..t_n (2.3); ``emt`` one row per action (2.3.3), which
    the Automated Monitor keeps; ``task_tree`` what the DTA allocates (2.3.8).
    """

    plan: tuple[str, ...]
    emt: tuple[EmtRowData, ...]
    task_tree: TaskTreeData


@dataclass(frozen=True, slots=True, kw_only=True)
class PlanFailed(Reply):
    """Job Planner -> requester: no plan reaches the goal; ``reason`` says why."""

    reason: str


@dataclass(frozen=True, slots=True, kw_only=True)
class ReplanRequested(Request):
    """Automated Monitor -> Job Planner: replan completely from the current world model (3.3).

    Sent after the human said "replan" and no plan fix applies (or the fixed plan does not
    replay). ``state`` is the Monitor's corrected world model, ``subtask_id`` the interrupted
    subtask, ``reason`` the problem. Answered by PlanReady or PlanFailed.
    """

    job: str
    state: tuple[str, ...]
    subtask_id: int
    reason: str


# Allocation (the DTA, 2.3.8 and [10-12])


@dataclass(frozen=True, slots=True, kw_only=True)
class AllocationRequested(Request):
    """Executive or Automated Monitor -> DTA: allocate the subtasks of this task tree.

    Sent for a new plan, or for the subtasks of a plan fix (3.3). ``policy`` names an
    allocation policy ("" for the job's default). Answered by AllocationProposed.
    """

    task_tree: TaskTreeData
    policy: str = ""


@dataclass(frozen=True, slots=True, kw_only=True)
class AllocationProposed(Reply):
    """DTA -> requester: the recommended resource and expected time of every subtask.

    ``expected_makespan_s`` is the expected completion time of the whole allocation.
    """

    assignments: tuple[Assignment, ...]
    expected_makespan_s: float
    policy: str

    def __post_init__(self) -> None:
        Reply.__post_init__(self)
        _check_seconds(self, "expected_makespan_s")


@dataclass(frozen=True, slots=True, kw_only=True)
class ApprovalRequested(Request):
    """Executive -> human interface: approve this allocation before execution begins (3.3).

    Answered by AllocationApproved (possibly with overrides) or AllocationRejected.
    """

    assignments: tuple[Assignment, ...]
    expected_makespan_s: float


@dataclass(frozen=True, slots=True, kw_only=True)
class AllocationApproved(Reply):
    """Human interface -> executive: the human approves; ``overrides`` are the changes made.

    Empty ``overrides`` approve the recommendation as it stands.
    """

    overrides: tuple[Override, ...] = ()


@dataclass(frozen=True, slots=True, kw_only=True)
class AllocationRejected(Reply):
    """Human interface -> executive: the human refuses the allocation; the job stops."""

    reason: str


@dataclass(frozen=True, slots=True, kw_only=True)
class AllocationOverridden(Request):
    """Executive -> DTA: the human overrode these subtasks' resources before execution.

    The DTA pins them and recomputes the allocation of the rest (a handover cost may move
    others too); answered by AllocationProposed, the allocation executed.
    """

    overrides: tuple[Override, ...]


@dataclass(frozen=True, slots=True, kw_only=True)
class ReallocateRequested(Request):
    """Automated Monitor -> DTA: the human said "reallocate" this subtask (3.2.1, 3.2.2).

    ``to_resource`` is the resource the human chose ("" for the DTA's choice of another
    resource). The DTA reallocates it and recomputes the rest; answered by AllocationProposed
    for this subtask and those after it. The subtask then starts anew.
    """

    subtask_id: int
    to_resource: str = ""


# Execution


@dataclass(frozen=True, slots=True, kw_only=True)
class Dispatch(Message):
    """Executive -> the assigned resource (and the Monitor): perform this subtask now.

    ``elements`` are its elemental actions; ``expected_s`` the DTA's expected completion
    time, which the Monitor holds the subtask to (3.2.2); ``attempt`` counts restarts after
    a reallocation.
    """

    subtask_id: int
    elements: tuple[str, ...]
    resource: str
    expected_s: float
    attempt: int = 1

    def __post_init__(self) -> None:
        Message.__post_init__(self)
        _check_seconds(self, "expected_s")


@dataclass(frozen=True, slots=True, kw_only=True)
class SubtaskStarted(Message):
    """Resource -> executive and Monitor: it has begun the dispatched subtask."""

    subtask_id: int
    resource: str


@dataclass(frozen=True, slots=True, kw_only=True)
class SubtaskCompleted(Message):
    """Resource -> executive and Monitor: the subtask ended after ``actual_s`` seconds.

    ``outcome`` is the resource's word for how it went ("success"); the Monitor checks the
    ADD LIST and compares ``actual_s`` with the expected time (3.1, fourth duty).
    """

    subtask_id: int
    resource: str
    actual_s: float
    outcome: str = "success"

    def __post_init__(self) -> None:
        Message.__post_init__(self)
        _check_seconds(self, "actual_s")


@dataclass(frozen=True, slots=True, kw_only=True)
class SubtaskFailed(Message):
    """Resource -> executive and Monitor: the resource gave up the subtask; ``reason`` why."""

    subtask_id: int
    resource: str
    reason: str


@dataclass(frozen=True, slots=True, kw_only=True)
class WorldModelUpdated(Message):
    """Automated Monitor -> Job Planner (and all): the world model changed (3.2.3).

    After a subtask succeeds: its ADD and DELETE lists (``subtask_id`` set). After a fault:
    the correction read from the sensors (``subtask_id`` the subtask it happened in).
    """

    added: tuple[str, ...]
    deleted: tuple[str, ...]
    subtask_id: int | None = None


# Monitoring (Section 3)


@dataclass(frozen=True, slots=True, kw_only=True)
class Discrepancy(Message):
    """Automated Monitor -> human interface (and all): an expected condition does not hold.

    ``check`` says when it was found (``CHECKS``: before the subtask, while it ran, or after
    it on its ADD LIST); ``expected`` the alternative sets V_i^1, V_i^2, ... of valid readings
    for ``condition`` and ``actual`` the readings R that matched none of them (3.2.1).
    """

    subtask_id: int
    resource: str
    check: str
    condition: str
    expected: tuple[tuple[ExpectedReading, ...], ...]
    actual: tuple[SensorReading, ...]
    suspects: tuple[str, ...] = ()
    """``check`` ``sensor``: the sensors set aside as faulty."""

    def __post_init__(self) -> None:
        Message.__post_init__(self)
        _require(
            self.check in CHECKS,
            f"Discrepancy.check: expected one of {', '.join(CHECKS)}, found {self.check!r}",
        )


@dataclass(frozen=True, slots=True, kw_only=True)
class Overrun(Message):
    """Automated Monitor -> human interface (and all): a subtask runs past its expected time.

    ``elapsed_s`` exceeded ``expected_s`` (the DTA's figure) beyond the tolerance (3.2.2).
    """

    subtask_id: int
    resource: str
    elapsed_s: float
    expected_s: float


@dataclass(frozen=True, slots=True, kw_only=True)
class HumanDecisionRequested(Request):
    """Automated Monitor -> human interface: is this a problem, and what to do (3.2.1)?

    ``problem`` describes the discrepancy, overrun or failure in a line; ``condition`` is the
    condition that failed ("" for an overrun or a failure). Answered by HumanDecision.
    """

    subtask_id: int
    resource: str
    problem: str
    condition: str = ""
    options: tuple[str, ...] = DECISIONS


@dataclass(frozen=True, slots=True, kw_only=True)
class HumanDecision(Reply):
    """Human interface -> Automated Monitor: ignore, reallocate or replan (3.2.1).

    ``to_resource`` may name the resource for "reallocate" ("" lets the DTA choose).
    """

    decision: str
    to_resource: str = ""

    def __post_init__(self) -> None:
        Reply.__post_init__(self)
        _require(
            self.decision in DECISIONS,
            f"HumanDecision.decision: expected one of {', '.join(DECISIONS)}, "
            f"found {self.decision!r}",
        )


# Recovery (3.3)


@dataclass(frozen=True, slots=True, kw_only=True)
class SubtaskInterrupted(Message):
    """Automated Monitor -> executive and the resource: stop the subtask now (3.2.1).

    Sent when the human answers "reallocate" or "replan" to a problem found while the subtask
    runs; ``reason`` is the decision and the problem.
    """

    subtask_id: int
    resource: str
    reason: str


@dataclass(frozen=True, slots=True, kw_only=True)
class PlanRevised(Message):
    """Automated Monitor -> executive: carry on with this remainder of the job (3.3).

    ``kind`` says how it was made: ``reallocate`` (the same subtasks, allocated anew),
    ``fix`` (a plan fix inserted before the interrupted subtask), ``kernel`` (the existing
    plan resumed from its latest still-valid point) or ``replan`` (a complete replan from the
    corrected world model). ``plan``, ``emt`` and ``task_tree`` cover the remainder only, its
    subtask ids continuing those already used; ``assignments`` is its approved allocation.
    ``latency_s`` is the wall time from the decision to the revised plan.
    """

    kind: str
    plan: tuple[str, ...]
    emt: tuple[EmtRowData, ...]
    task_tree: TaskTreeData
    assignments: tuple[Assignment, ...]
    reason: str = ""
    latency_s: float = 0.0


# The end of a job


@dataclass(frozen=True, slots=True, kw_only=True)
class JobCompleted(Message):
    """Executive -> all: every subtask is done and the goal holds; ``makespan_s`` it took."""

    job: str
    makespan_s: float


@dataclass(frozen=True, slots=True, kw_only=True)
class JobAborted(Message):
    """Executive (or any module that cannot go on) -> all: the job stops; ``reason`` why."""

    job: str
    reason: str


MESSAGE_TYPES: dict[str, type[Message]] = {
    cls.__name__: cls
    for cls in (
        RunStarted,
        GoalGiven,
        PlanRequested,
        PlanReady,
        PlanFailed,
        ReplanRequested,
        AllocationRequested,
        AllocationProposed,
        ApprovalRequested,
        AllocationApproved,
        AllocationRejected,
        AllocationOverridden,
        ReallocateRequested,
        Dispatch,
        SubtaskStarted,
        SubtaskCompleted,
        SubtaskFailed,
        WorldModelUpdated,
        Discrepancy,
        Overrun,
        HumanDecisionRequested,
        HumanDecision,
        SubtaskInterrupted,
        PlanRevised,
        JobCompleted,
        JobAborted,
    )
}
"""Every message type by its ``"type"`` name in JSON."""

REPLY_TYPES: dict[type[Request], tuple[type[Reply], ...]] = {
    GoalGiven: (PlanReady, PlanFailed),
    PlanRequested: (PlanReady, PlanFailed),
    ReplanRequested: (PlanReady, PlanFailed),
    AllocationRequested: (AllocationProposed,),
    AllocationOverridden: (AllocationProposed,),
    ReallocateRequested: (AllocationProposed,),
    ApprovalRequested: (AllocationApproved, AllocationRejected),
    HumanDecisionRequested: (HumanDecision,),
}
"""The replies each request type may be answered with."""


# -- JSON ---------------------------------------------------------------------------------
#
# Encoding and decoding follow each field's type annotation, so that a tuple comes back a
# tuple and a nested record its class; anything the annotations do not allow is a BusError.

JSON = Any

_HINTS: dict[type, tuple[tuple[str, object], ...]] = {}


def _fields_of(cls: type) -> tuple[tuple[str, object], ...]:
    cached = _HINTS.get(cls)
    if cached is None:
        hints = typing.get_type_hints(cls)
        cached = tuple((f.name, hints[f.name]) for f in fields(cls))
        _HINTS[cls] = cached
    return cached


def _defaulted(cls: type) -> frozenset[str]:
    """The fields of ``cls`` that have a default."""
    return frozenset(
        f.name for f in fields(cls) if f.default is not MISSING or f.default_factory is not MISSING
    )


def _is_union(hint: object) -> bool:
    return isinstance(hint, types.UnionType) or typing.get_origin(hint) is typing.Union


def _kind(value: object) -> str:
    return "null" if value is None else type(value).__name__


def _member(hint: object, value: object, path: str) -> object:
    """The member of a union annotation that a value (Python or JSON) belongs to."""
    options = typing.get_args(hint)
    if isinstance(value, bool):
        wanted: tuple[object, ...] = (bool,)
    elif isinstance(value, int):
        wanted = (int, float)
    elif isinstance(value, float):
        wanted = (float,)
    elif value is None:
        wanted = (type(None),)
    elif isinstance(value, str):
        wanted = (str,)
    elif isinstance(value, tuple | list):
        wanted = tuple(o for o in options if typing.get_origin(o) is tuple)
    elif isinstance(value, dict):  # a record, in JSON
        wanted = tuple(o for o in options if isinstance(o, type) and is_dataclass(o))
    else:  # a record
        wanted = tuple(o for o in options if isinstance(o, type) and isinstance(value, o))
    for option in wanted:
        if option in options:
            return option
    raise BusError(f"{path}: expected {hint}, found {_kind(value)}")


def _encode(value: object, hint: object, path: str) -> JSON:
    if _is_union(hint):
        return _encode(value, _member(hint, value, path), path)
    if hint is str or hint is bool or hint is int or hint is type(None):
        if type(value) is not hint:
            raise BusError(f"{path}: expected {_kind_name(hint)}, found {_kind(value)}")
        return value
    if hint is float:
        if not isinstance(value, int | float) or isinstance(value, bool):
            raise BusError(f"{path}: expected float, found {_kind(value)}")
        if not math.isfinite(value):
            raise BusError(f"{path}: {value!r} has no JSON form")
        return float(value)
    if typing.get_origin(hint) is tuple:
        if not isinstance(value, tuple):
            raise BusError(f"{path}: expected tuple, found {_kind(value)}")
        item = _item_hint(hint)
        return [_encode(v, item, f"{path}[{i}]") for i, v in enumerate(value)]
    if isinstance(hint, type) and is_dataclass(hint):
        if type(value) is not hint:
            raise BusError(f"{path}: expected {hint.__name__}, found {_kind(value)}")
        return {
            name: _encode(getattr(value, name), h, f"{path}.{name}") for name, h in _fields_of(hint)
        }
    raise BusError(f"{path}: {hint} is not a message field type")  # a bug in this module


def _item_hint(hint: object) -> object:
    """``X`` of ``tuple[X, ...]``, the only tuples messages hold."""
    args = typing.get_args(hint)
    if len(args) != 2 or args[1] is not Ellipsis:
        raise BusError(f"{hint} is not a message field type")  # a bug in this module
    return args[0]


def _kind_name(hint: object) -> str:
    return "null" if hint is type(None) else getattr(hint, "__name__", str(hint))


def _decode(data: JSON, hint: object, path: str) -> object:
    if _is_union(hint):
        return _decode(data, _member(hint, data, path), path)
    if hint is str or hint is bool or hint is type(None):
        if type(data) is not hint:
            raise BusError(f"{path}: expected {_kind_name(hint)}, found {_json_kind(data)}")
        return data
    if hint is int:
        if type(data) is not int:
            raise BusError(f"{path}: expected int, found {_json_kind(data)}")
        return data
    if hint is float:
        if not isinstance(data, int | float) or isinstance(data, bool):
            raise BusError(f"{path}: expected float, found {_json_kind(data)}")
        return float(data)
    if typing.get_origin(hint) is tuple:
        if not isinstance(data, list):
            raise BusError(f"{path}: expected an array, found {_json_kind(data)}")
        item = _item_hint(hint)
        return tuple(_decode(v, item, f"{path}[{i}]") for i, v in enumerate(data))
    if isinstance(hint, type) and is_dataclass(hint):
        return _build(hint, data, path)
    raise BusError(f"{path}: {hint} is not a message field type")  # a bug in this module


def _json_kind(data: JSON) -> str:
    if data is None:
        return "null"
    if isinstance(data, bool):
        return "a boolean"
    if isinstance(data, int | float):
        return "a number"
    if isinstance(data, str):
        return "a string"
    if isinstance(data, list):
        return "an array"
    return "an object"


def _build(cls: type, data: JSON, path: str, skip: str = "") -> object:
    if not isinstance(data, dict):
        raise BusError(f"{path}: expected an object, found {_json_kind(data)}")
    names = _fields_of(cls)
    known = {name for name, _ in names}
    extra = sorted(k for k in data if k not in known and k != skip)
    if extra:
        raise BusError(f"{path}: unknown field {extra[0]!r}")
    values: dict[str, object] = {}
    for name, hint in names:
        if name not in data:
            if name in _defaulted(cls):
                continue  # a field added later: a record written before it still reads
            raise BusError(f"{path}: missing field {name!r}")
        values[name] = _decode(data[name], hint, f"{path}.{name}")
    return cls(**values)


def to_json(message: Message) -> str:
    """The message as one line of JSON, its class named by ``"type"``.

    A value its field's annotation does not allow (a list for a tuple, NaN, a domain
    object) is a ``BusError``: what is encoded is what ``from_json`` gives back.
    """
    cls = type(message)
    name = cls.__name__
    if MESSAGE_TYPES.get(name) is not cls:
        raise BusError(f"{name} is not a registered message type")
    data: dict[str, JSON] = {"type": name}
    for field_name, hint in _fields_of(cls):
        data[field_name] = _encode(getattr(message, field_name), hint, f"{name}.{field_name}")
    return json.dumps(data, ensure_ascii=False, allow_nan=False, separators=(",", ":"))


def _no_constant(name: str) -> JSON:
    raise MessageDecodeError(f"malformed JSON: {name} is not a JSON number")


def _no_duplicates(pairs: list[tuple[str, JSON]]) -> dict[str, JSON]:
    out: dict[str, JSON] = {}
    for key, value in pairs:
        if key in out:
            raise MessageDecodeError(f"duplicate field {key!r}")
        out[key] = value
    return out


def from_json(text: str) -> Message:
    """The message ``to_json`` wrote; a ``MessageDecodeError`` saying what is wrong if none."""
    try:
        data = json.loads(text, parse_constant=_no_constant, object_pairs_hook=_no_duplicates)
    except json.JSONDecodeError as e:
        raise MessageDecodeError(f"malformed JSON: {e.msg}", e.pos) from None
    if not isinstance(data, dict):
        raise MessageDecodeError(f"expected a JSON object, found {_json_kind(data)}", 0)
    name = data.get("type")
    if not isinstance(name, str):
        raise MessageDecodeError('expected a "type" field naming the message type')
    cls = MESSAGE_TYPES.get(name)
    if cls is None:
        raise MessageDecodeError(f"unknown message type {name!r}")
    try:
        message = _build(cls, data, name, skip="type")
    except MessageDecodeError:
        raise
    except BusError as e:
        raise MessageDecodeError(str(e)) from None
    return typing.cast(Message, message)
