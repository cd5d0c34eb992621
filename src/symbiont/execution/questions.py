"""What the Automated Monitor's question to the human holds (3.2.1), as data.

The report's Monitor asks "whether the discrepancy is a problem, and if so, whether to
reallocate or replan"; to answer, the human needs what the Monitor knows. ``sensor_checks``
gives each sensor's expected and actual reading, from the valid-reading set V that comes
closest; the ``*_choice`` functions say what each answer would do, and ``can_act`` which
answers can do anything at all: reallocate only when another resource can do the subtask
and the problem is the resource's (an overrun, an ADD LIST that did not come true), replan
only when a recovery exists. The Monitor puts them in ``HumanDecisionRequested``, so every
interface shows the same.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from symbiont.bus.messages import Choice, Reading, SensorCheck
from symbiont.language.terms import Condition
from symbiont.monitoring.expectations import format_number
from symbiont.monitoring.sensor_model import SensorModel
from symbiont.recovery.repair import Recovery, RecoveryKind

REALLOCATE_HELPS = ("time", "add", "failed")
"""The checks whose problem may be the resource's: another resource may do better."""

_IGNORE = {
    "precondition": "carry on: start the subtask as it is",
    "continuing": "carry on with the subtask; the world model follows the sensors",
    "add": "accept the subtask as done; the world model follows the sensors",
    "sensor": "carry on, judging on the sensors not set aside",
    "time": "let the subtask run on",
    "failed": "try the subtask again on the same resource",
    "goal": "end the run: aborted, the goal not reached",
}


def sensor_checks(
    model: SensorModel, condition: Condition, readings: Mapping[str, Reading]
) -> tuple[SensorCheck, ...]:
    """Each sensor that matters to ``condition``: the reading its closest set V expects, and
    the reading it gave. Empty for an unmonitorable condition."""
    m = model.monitor(condition)
    if m is None:
        return ()
    best: tuple[int, int] | None = None
    for k, checks in enumerate(m.checks):
        agree = sum(1 for sensor, check in checks if _agrees(check, readings, sensor))
        if best is None or agree - len(checks) > best[1]:
            best = (k, agree - len(checks))
    if best is None:
        return ()
    k = best[0]
    closest = dict(m.checks[k])
    return tuple(
        SensorCheck(
            e.sensor,
            e.expected,
            _text(readings.get(e.sensor)),
            _agrees(closest[e.sensor], readings, e.sensor),
        )
        for e in m.expected[k]
        if e.sensor in closest
    )


def _agrees(check: object, readings: Mapping[str, Reading], sensor: str) -> bool:
    try:
        return bool(check(readings[sensor]))  # type: ignore[operator]
    except (KeyError, TypeError, ValueError):
        return False


def _text(value: object) -> str:
    if value is None:
        return "no reading"
    if isinstance(value, bool):
        return str(int(value))
    if isinstance(value, float):
        return format_number(value)
    if isinstance(value, tuple | list):
        return "(" + ", ".join(format_number(float(v)) for v in value) + ")"
    return str(value)


def ignore_choice(check: str) -> Choice:
    return Choice("ignore", _IGNORE.get(check, "carry on"))


def reallocate_choice(check: str, others: Sequence[str]) -> Choice | None:
    """Move the subtask to the first of ``others`` that can do it; none if it cannot help."""
    if check not in REALLOCATE_HELPS or not others:
        return None
    return Choice(
        "reallocate",
        f"stop the subtask and start it anew on {others[0]}",
        to_resource=others[0],
    )


def replan_choice(recovery: Recovery | None) -> Choice | None:
    """What a replan would do: the plan fix by name and its steps, the plan resumed, or a
    complete replan; none if nothing reaches the goal."""
    if recovery is None or recovery.kind is RecoveryKind.FAILED:
        return None
    new = tuple(str(s.name) for s in recovery.actions)
    if recovery.kind is RecoveryKind.FIX:
        inserted = tuple(str(s.name) for s in recovery.inserted)
        event = f" for {recovery.event}" if recovery.event else ""
        return Choice(
            "replan", f"insert the plan fix{event} ({len(inserted)} steps), then go on", inserted
        )
    if recovery.kind is RecoveryKind.KERNEL:
        redo = len(new)
        return Choice("replan", f"resume the plan at a still-valid point ({redo} steps left)")
    return Choice("replan", f"plan again completely from the world model ({len(new)} steps)", new)
