"""Monitoring coverage: which EMT conditions the sensor model can see (3.2.1).

A condition type with no set V of valid readings -- the report's ``Found``, ``Positioned``
and ``Inserted``, which only vision could verify -- is unmonitorable, and ``symbiont check``
says so row by row rather than pretending to check it. Row numbers are plan numbers, as in
Appendices B and C.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from symbiont.language.terms import Condition
from symbiont.monitoring.sensor_model import SensorModel
from symbiont.planning.emt import ExecutionMonitoringTable


@dataclass(frozen=True, slots=True)
class Counts:
    """How many conditions of one list of an EMT row the model can check."""

    monitorable: int
    total: int

    def __str__(self) -> str:
        return f"{self.monitorable}/{self.total}"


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


def _counts(model: SensorModel, conditions: Iterable[Condition]) -> Counts:
    conditions = tuple(conditions)
    return Counts(sum(model.monitorable(c) for c in conditions), len(conditions))


def row_coverage(model: SensorModel, emt: ExecutionMonitoringTable) -> tuple[RowCoverage, ...]:
    """The coverage of every row of ``emt``, in plan order."""
    out = []
    for k, row in enumerate(emt, 1):
        seen: dict[Condition, None] = {}
        for c in (*row.preconditions, *row.continuing, *row.add_list):
            if not model.monitorable(c):
                seen.setdefault(c)
        out.append(
            RowCoverage(
                k,
                row.subtask,
                _counts(model, row.preconditions),
                _counts(model, row.continuing),
                _counts(model, row.add_list),
                tuple(seen),
            )
        )
    return tuple(out)


def coverage_report(model: SensorModel, emt: ExecutionMonitoringTable) -> list[str]:
    """One line per EMT row -- how many of its preconditions, continuing and ADD conditions
    are monitorable -- then one line of totals naming the unmonitorable condition types::

        12 Move_Arm(Curr_Loc,Jig_axis>Hover_pos): preconditions 0/0, continuing 1/3, ADD 1/1
        ...
        monitorable: preconditions 95/204, continuing 120/390, ADD 67/119; no V sets:
        Found, Positioned, Inserted, Assembled
    """
    rows = row_coverage(model, emt)
    width = len(str(len(rows)))
    lines = [
        f"{r.number:>{width}} {r.subtask}: preconditions {r.preconditions},"
        f" continuing {r.continuing}, ADD {r.add_list}"
        for r in rows
    ]
    totals = [
        Counts(
            sum(getattr(r, part).monitorable for r in rows),
            sum(getattr(r, part).total for r in rows),
        )
        for part in ("preconditions", "continuing", "add_list")
    ]
    no_sets: dict[str, None] = {}
    no_type: dict[str, None] = {}
    for r in rows:
        for c in r.unmonitorable:
            found = model.condition_type(c)
            (no_type if found is None else no_sets).setdefault(c.name)
    summary = f"monitorable: preconditions {totals[0]}, continuing {totals[1]}, ADD {totals[2]}"
    if no_sets:
        summary += f"; no V sets: {', '.join(no_sets)}"
    if no_type:
        summary += f"; no condition type: {', '.join(no_type)}"
    return [*lines, summary]
