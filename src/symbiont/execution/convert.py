"""Between domain values and the plain data that messages carry (Section 4).

Messages carry conditions and actions as their canonical strings, so that they cross a
process or a network unchanged; the modules turn them back into domain values with the
report's own parsers.
"""

from __future__ import annotations

from collections.abc import Iterable

from symbiont.allocation.allocator import Allocation
from symbiont.bus.messages import (
    Assignment,
    ContinuingSpan,
    EmtRowData,
    SubtaskData,
    TaskTreeData,
)
from symbiont.execution.numbering import Numbering
from symbiont.language.lexer import Source
from symbiont.language.parser import parse_goal, parse_state
from symbiont.language.terms import Condition, Operator
from symbiont.planning.emt import ExecutionMonitoringTable
from symbiont.planning.steps import PlanStep
from symbiont.planning.task_tree import Subtask, TaskTree


def strings(conditions: Iterable[Condition]) -> tuple[str, ...]:
    return tuple(str(c) for c in conditions)


def emt_data(emt: ExecutionMonitoringTable) -> tuple[EmtRowData, ...]:
    """The EMT's rows without their continuing conditions (``spans_data`` carries those)."""
    return tuple(
        EmtRowData(
            subtask=str(s.name),
            preconditions=strings(s.preconditions),
            add=strings(s.add_list),
            delete=strings(s.delete_list),
        )
        for s in emt.steps
    )


def spans_data(emt: ExecutionMonitoringTable) -> tuple[ContinuingSpan, ...]:
    """Each continuing condition of the EMT once, with its first and last plan number."""
    return tuple(
        ContinuingSpan(condition=str(s.condition), first=s.numbers[0], last=s.numbers[1])
        for s in emt.continuing_spans()
    )


def tree_data(tree: TaskTree, numbering: Numbering | None = None) -> TaskTreeData:
    """The task tree as messages carry it; with ``numbering``, each subtask's revision."""
    return TaskTreeData(
        job=tree.job,
        subtasks=tuple(
            SubtaskData(
                id=s.id,
                name=s.name,
                elements=strings(e.name for e in s.elements),
                revision_of=numbering.revision_of.get(s.id) if numbering else None,
                label=numbering.label(s.id) if numbering and s.id in numbering.revision_of else "",
            )
            for s in tree.subtasks
        ),
    )


def tree_from_data(data: TaskTreeData) -> TaskTree:
    """The task tree as the DTA reads it: subtasks whose elements are named actions.

    An element is known by its instantiated header only (what the DTA's capability
    parameters are keyed on), so its lists are empty.
    """
    subtasks: list[Subtask] = []
    step = 1
    for s in data.subtasks:
        elements = []
        for text in s.elements:
            action = parse_goal(Source(f"task tree subtask {s.id}", text))
            elements.append(PlanStep(Operator(action, (), (), (), -1), action, (), (), ()))
        subtasks.append(Subtask(s.id, step, tuple(elements)))
        step += len(elements)
    return TaskTree(data.job, tuple(subtasks))


def conditions_from(texts: Iterable[str], where: str) -> tuple[Condition, ...]:
    texts = tuple(texts)
    if not texts:
        return ()
    return parse_state(Source(where, "\n".join(texts)))


def patterns_from(texts: Iterable[str], where: str) -> tuple[Condition, ...]:
    """Conditions that may hold the place-holder ``-``: DELETE lists (2.3.2)."""
    return tuple(parse_goal(Source(where, t)) for t in texts)


def assignments_data(
    allocation: Allocation, tree: TaskTreeData | None = None
) -> tuple[Assignment, ...]:
    """The allocation as messages carry it; with ``tree``, each subtask's name and label."""
    shown = {s.id: s for s in tree.subtasks} if tree is not None else {}
    return tuple(
        Assignment(
            subtask_id=a.subtask_id,
            resource=a.resource,
            expected_s=a.expected_s,
            alternative=a.alternative,
            alternative_s=a.alternative_s,
            reason=a.reason,
            learning=a.learning,
            name=shown[a.subtask_id].name if a.subtask_id in shown else "",
            label=shown[a.subtask_id].label if a.subtask_id in shown else "",
        )
        for a in allocation.assignments
    )
