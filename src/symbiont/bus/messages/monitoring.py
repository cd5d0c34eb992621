"""The Automated Monitor's messages (Section 3): readings, discrepancies, decisions, revisions."""

from __future__ import annotations

from symbiont.bus.messages.allocation import Assignment
from symbiont.bus.messages.base import Message, Record, Reply, Request, require
from symbiont.bus.messages.planning import ContinuingSpan, EmtRowData, TaskTreeData

DECISIONS = ("ignore", "reallocate", "replan", "abort")
"""The human's answers to a suspected problem (3.2.1, 3.2.2); ``abort``, beyond the report,
stops the job (an interface that can get no answer: piped answers that ran out)."""

DECIDED_BY = ("human", "script", "system")
"""Who answered: the human, a scenario's script, or the system itself when only one choice
could act."""

RESUME_DECISIONS = ("done", "redo")
"""The human's answers on resuming a run, about the subtask that was dispatched when it
stopped and that the sensors cannot judge: it was done, or it must be done again."""

CHECKS = ("precondition", "continuing", "add", "sensor", "goal")
"""When the Monitor found a discrepancy: before, during or after the subtask (3.2.1); or
``sensor``: a condition failed on readings that no state of the cell explains, and
``suspects`` are the sensors that disagree (``symbiont.monitoring.diagnosis``); or ``goal``:
at the end of the plan, the goal does not hold (in the world model, or on the cell's
inspection)."""


class ExpectedReading(Record, frozen=True):
    """One element v_ij of a set V of valid sensor readings (3.2.1), as written in the job.

    ``expected`` is a value (``1``), a comparison (``>0``), ``-`` (does not matter) or the
    reading it stands for once the condition's parameters are known (a pose for ``*loc``).
    """

    sensor: str
    expected: str


Reading = bool | int | float | str | tuple[float, ...]
"""A sensor reading r_j: binary, scalar, a name, or a pose (x, y, z and three angles)."""


class ActualReading(Record, frozen=True):
    """The actual reading r_j of one sensor of the suite S (3.2.1), inside a Discrepancy."""

    sensor: str
    value: Reading


class SensorReading(Message, frozen=True, kw_only=True):
    """A sensor -> all: the reading r_j of one sensor of the suite S, pushed at its rate.

    Sensors are pushed (issue 11): a sensor driver publishes each reading as it takes it,
    ``time_s`` the job time it was taken; the Automated Monitor keeps the latest of each
    sensor with its age and treats one older than its staleness limit as unknown
    (``symbiont.monitoring.intake``, 3.2.1). Not sent by the in-process simulation, whose
    sensors the Monitor reads at the instant it checks.
    """

    sensor: str
    value: Reading


class SensorCheck(Record, frozen=True):
    """One sensor in a question to the human: what it should read and what it read (3.2.1).

    ``expected`` is its element of the set V closest to the readings, ``actual`` its reading
    as text, ``agrees`` whether the two match.
    """

    sensor: str
    expected: str
    actual: str
    agrees: bool


class Choice(Record, frozen=True):
    """One answer the human may give, and what it will do.

    ``effect`` says it in a line; ``steps`` are the actions a replan would insert or plan
    (a plan fix's, named in ``effect``); ``to_resource`` whom a reallocation moves it to.
    """

    decision: str
    effect: str
    steps: tuple[str, ...] = ()
    to_resource: str = ""


class Discrepancy(Message, frozen=True, kw_only=True):
    """Automated Monitor -> human interface (and all): an expected condition does not hold.

    ``check`` says when it was found (``CHECKS``: before the subtask, while it ran, or after
    it on its ADD LIST); ``expected`` the alternative sets V_i^1, V_i^2, ... of valid readings
    for ``condition`` and ``actual`` the readings R that matched none of them (3.2.1).
    ``suspects``: for ``check`` ``sensor``, the sensors set aside as faulty.
    """

    subtask_id: int
    resource: str
    check: str
    condition: str
    expected: tuple[tuple[ExpectedReading, ...], ...]
    actual: tuple[ActualReading, ...]
    suspects: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        Message.__post_init__(self)
        require(
            self.check in CHECKS,
            f"Discrepancy.check: expected one of {', '.join(CHECKS)}, found {self.check!r}",
        )


class Overrun(Message, frozen=True, kw_only=True):
    """Automated Monitor -> human interface (and all): a subtask runs past its expected time.

    ``elapsed_s`` exceeded ``expected_s`` (the DTA's figure) beyond the tolerance (3.2.2).
    """

    subtask_id: int
    resource: str
    elapsed_s: float
    expected_s: float


class HumanDecisionRequested(Request, frozen=True, kw_only=True):
    """Automated Monitor -> human interface: is this a problem, and what to do (3.2.1)?

    ``problem`` describes the discrepancy, overrun or failure in a line; ``condition`` is the
    condition that failed ("" for an overrun or a failure). The rest is what an interface
    shows so the human can answer: the subtask's ``label`` (``8.1``) and ``name``, the
    ``check`` that found it (``CHECKS``, or ``time``), each sensor's expected and actual
    reading (``readings``), the elapsed and expected seconds, and ``choices``: each answer
    that can act and what it will do. ``options`` are the choices' decisions; with one
    option only, the system takes it (``HumanDecision.decided_by`` ``system``). Answered by
    HumanDecision.
    """

    subtask_id: int
    resource: str
    problem: str
    condition: str = ""
    options: tuple[str, ...] = ("ignore", "reallocate", "replan")
    label: str = ""
    name: str = ""
    check: str = ""
    readings: tuple[SensorCheck, ...] = ()
    elapsed_s: float = 0.0
    expected_s: float = 0.0
    choices: tuple[Choice, ...] = ()


class HumanDecision(Reply, frozen=True, kw_only=True):
    """Human interface -> Automated Monitor: ignore, reallocate or replan (3.2.1), or abort.

    ``to_resource`` may name the resource for "reallocate" ("" lets the DTA choose);
    ``decided_by`` says who answered (``DECIDED_BY``); ``reason`` why, for "abort".
    """

    decision: str
    to_resource: str = ""
    decided_by: str = "human"
    reason: str = ""

    def __post_init__(self) -> None:
        Reply.__post_init__(self)
        require(
            self.decision in DECISIONS + RESUME_DECISIONS,
            f"HumanDecision.decision: expected one of {', '.join(DECISIONS + RESUME_DECISIONS)}, "
            f"found {self.decision!r}",
        )
        require(
            self.decided_by in DECIDED_BY,
            f"HumanDecision.decided_by: expected one of {', '.join(DECIDED_BY)}, "
            f"found {self.decided_by!r}",
        )


class GoalCheckRequested(Request, frozen=True, kw_only=True):
    """Executive -> Automated Monitor: the plan has run out; does the goal hold (3.2.1)?

    The end of the plan is checked like any step: the Monitor answers GoalChecked, after
    asking the human about a goal that does not hold.
    """

    job: str


GOAL_VERDICTS = ("holds", "revised", "aborted")
"""``holds``: the job is complete; ``revised``: a PlanRevised follows; ``aborted``: a
JobAborted was sent."""


class GoalChecked(Reply, frozen=True, kw_only=True):
    """Automated Monitor -> executive: the end-of-plan check's verdict (``GOAL_VERDICTS``)."""

    verdict: str

    def __post_init__(self) -> None:
        Reply.__post_init__(self)
        require(
            self.verdict in GOAL_VERDICTS,
            f"GoalChecked.verdict: expected one of {', '.join(GOAL_VERDICTS)}, "
            f"found {self.verdict!r}",
        )


# Recovery (3.3)


class PlanRevised(Message, frozen=True, kw_only=True):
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
    continuing_spans: tuple[ContinuingSpan, ...] = ()
