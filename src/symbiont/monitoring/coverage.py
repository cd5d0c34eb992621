"""Monitoring coverage: which EMT conditions the sensor model can see (3.2.1).

A condition type with no set V of valid readings -- the report's ``Found``, ``Positioned``
and ``Inserted``, which only vision could verify -- is unmonitorable, and ``symbiont check``
says so row by row rather than pretending to check it. Row numbers are plan numbers, as in
Appendices B and C.

``monitoring_coverage`` counts, for every row of the EMT and for every condition type (a
condition name, as the report names them: ``Grasped``, ``Found``), how many of the
PRECONDITIONS, CONTINUING CONDITIONS and ADD LIST conditions the model can check, and says
why the rest cannot be; a condition counts once for each list of each row it is on, as the
Monitor checks it there. ``coverage_report`` is the same as lines of text.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from enum import Enum

from symbiont.language.terms import Condition
from symbiont.monitoring.sensor_model import SensorModel
from symbiont.planning.emt import ExecutionMonitoringTable

_LISTS = ("preconditions", "continuing", "add_list")


class Unmonitorable(Enum):
    """Why the sensor model cannot check a condition."""

    NO_TYPE = "no condition type"
    """No condition type of C matches it: the sensors file does not mention it."""
    NO_SETS = "no V sets"
    """Its condition type has no set V of valid readings: no sensor of S can see it."""
    OPEN_PARAMETER = "open parameter"
    """Its sets need a parameter that the condition leaves open (a ``-``)."""


def unmonitorable_reason(model: SensorModel, condition: Condition) -> Unmonitorable | None:
    """Why ``model`` cannot check ``condition``; ``None`` if it can."""
    if model.monitorable(condition):
        return None
    found = model.condition_type(condition)
    if found is None:
        return Unmonitorable.NO_TYPE
    if not found[0].sets:
        return Unmonitorable.NO_SETS
    return Unmonitorable.OPEN_PARAMETER


@dataclass(frozen=True, slots=True)
class Counts:
    """How many conditions of one list of an EMT row the model can check."""

    monitorable: int
    total: int

    def __str__(self) -> str:
        return f"{self.monitorable}/{self.total}"

    def __add__(self, other: Counts) -> Counts:
        return Counts(self.monitorable + other.monitorable, self.total + other.total)


def _sum(counts: Iterable[Counts]) -> Counts:
    return sum(counts, Counts(0, 0))


@dataclass(frozen=True, slots=True)
class RowCoverage:
    """The coverage of one EMT row."""

    number: int
    """The plan number of the row's subtask, from 1."""
    subtask: Condition
    preconditions: Counts
    continuing: Counts
    add_list: Counts
    unmonitorable: tuple[Condition, ...]
    """The row's conditions the model cannot check, each once, in row order."""

    @property
    def total(self) -> Counts:
        return self.preconditions + self.continuing + self.add_list


@dataclass(frozen=True, slots=True)
class TypeCoverage:
    """The coverage of one condition type over the whole EMT."""

    name: str
    """The condition name: ``Grasped``, ``At``, ``Found``."""
    preconditions: Counts
    continuing: Counts
    add_list: Counts
    reasons: tuple[Unmonitorable, ...]
    """Why its unmonitorable conditions are so, each reason once, in order of appearance."""

    @property
    def total(self) -> Counts:
        return self.preconditions + self.continuing + self.add_list


@dataclass(frozen=True, slots=True)
class MonitoringCoverage:
    """The coverage of an EMT by a sensor model: per row, per condition type, in total."""

    rows: tuple[RowCoverage, ...]
    """In plan order."""
    types: tuple[TypeCoverage, ...]
    """In order of first appearance in the EMT (by row, then PRECONDITIONS, CONTINUING, ADD)."""

    @property
    def preconditions(self) -> Counts:
        return _sum(r.preconditions for r in self.rows)

    @property
    def continuing(self) -> Counts:
        return _sum(r.continuing for r in self.rows)

    @property
    def add_list(self) -> Counts:
        return _sum(r.add_list for r in self.rows)

    @property
    def total(self) -> Counts:
        return _sum(r.total for r in self.rows)

    @property
    def monitored_types(self) -> tuple[str, ...]:
        """The condition types every one of whose conditions is monitorable."""
        return tuple(t.name for t in self.types if t.total.monitorable == t.total.total)

    @property
    def partly_monitored_types(self) -> tuple[str, ...]:
        return tuple(t.name for t in self.types if 0 < t.total.monitorable < t.total.total)

    @property
    def unmonitorable_types(self) -> tuple[str, ...]:
        """The condition types none of whose conditions is monitorable."""
        return tuple(t.name for t in self.types if t.total.monitorable == 0)


def monitoring_coverage(model: SensorModel, emt: ExecutionMonitoringTable) -> MonitoringCoverage:
    """Which conditions of ``emt`` the ``model`` can check, row by row and type by type."""
    reasons: dict[Condition, Unmonitorable | None] = {}

    def reason(c: Condition) -> Unmonitorable | None:
        if c not in reasons:
            reasons[c] = unmonitorable_reason(model, c)
        return reasons[c]

    rows = []
    # per type name: [monitorable, total] for each of the three lists, and its reasons
    by_type: dict[str, tuple[list[list[int]], dict[Unmonitorable, None]]] = {}
    for k, row in enumerate(emt, 1):
        seen: dict[Condition, None] = {}
        counts = []
        for i, part in enumerate(_LISTS):
            conditions: tuple[Condition, ...] = getattr(row, part)
            yes = 0
            for c in conditions:
                why = reason(c)
                tally, whys = by_type.setdefault(c.name, ([[0, 0], [0, 0], [0, 0]], {}))
                tally[i][1] += 1
                if why is None:
                    yes += 1
                    tally[i][0] += 1
                else:
                    seen.setdefault(c)
                    whys.setdefault(why)
            counts.append(Counts(yes, len(conditions)))
        rows.append(RowCoverage(k, row.subtask, counts[0], counts[1], counts[2], tuple(seen)))
    types = tuple(
        TypeCoverage(name, Counts(*tally[0]), Counts(*tally[1]), Counts(*tally[2]), tuple(whys))
        for name, (tally, whys) in by_type.items()
    )
    return MonitoringCoverage(tuple(rows), types)


def row_coverage(model: SensorModel, emt: ExecutionMonitoringTable) -> tuple[RowCoverage, ...]:
    """The coverage of every row of ``emt``, in plan order."""
    return monitoring_coverage(model, emt).rows


def coverage_report(model: SensorModel, emt: ExecutionMonitoringTable) -> list[str]:
    """One line per EMT row -- how many of its preconditions, continuing and ADD conditions
    are monitorable -- then one line of totals naming the unmonitorable condition types::

        12 Move_Arm(Curr_Loc,Jig_axis>Hover_pos): preconditions 0/0, continuing 1/3, ADD 1/1
        ...
        monitorable: preconditions 84/135, continuing 66/1052, ADD 67/119; no V sets:
        Found, Positioned, Inserted, Assembled
    """
    coverage = monitoring_coverage(model, emt)
    rows = coverage.rows
    width = len(str(len(rows)))
    lines = [
        f"{r.number:>{width}} {r.subtask}: preconditions {r.preconditions},"
        f" continuing {r.continuing}, ADD {r.add_list}"
        for r in rows
    ]
    summary = (
        f"monitorable: preconditions {coverage.preconditions},"
        f" continuing {coverage.continuing}, ADD {coverage.add_list}"
    )
    for why in Unmonitorable:
        names = [t.name for t in coverage.types if why in t.reasons]
        if names:
            summary += f"; {why.value}: {', '.join(names)}"
    return [*lines, summary]
