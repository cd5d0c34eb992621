"""The task tree for the Dynamic Task Allocator (2.3.8).

job -> subtasks -> elemental sub-subtasks. Each operator of the plan is a subtask with
itself as its only element, except where a configured *grouping* matches: consecutive plan
steps whose operator names are the grouping's names, in order, become one subtask that the
DTA allocates as one unit. The report's case is ``Find`` followed by ``Move_Arm``, which
"must be performed by the same resource and not allocated separately"; it is data in the
job (``[[task_tree.groups]]`` in job.toml), not a rule of the code. Groupings are tried in
the order given, left to right over the plan, and do not overlap.
"""

from __future__ import annotations

from collections.abc import Sequence

from symbiont.planning.steps import PlanStep
from symbiont.values import frozen


@frozen
class Grouping:
    """Operator names that, appearing consecutively in a plan, form one subtask."""

    actions: tuple[str, ...]


@frozen
class Subtask:
    """A unit of allocation: one or more consecutive plan steps."""

    id: int
    """1-based number of the subtask in the tree."""
    first_step: int
    """1-based plan number of its first element."""
    elements: tuple[PlanStep, ...]

    @property
    def name(self) -> str:
        return " + ".join(str(e.name) for e in self.elements)


@frozen
class TaskTree:
    job: str
    subtasks: tuple[Subtask, ...]


def build_task_tree(
    job: str, steps: Sequence[PlanStep], groupings: Sequence[Grouping] = ()
) -> TaskTree:
    names = [s.name.name for s in steps]
    patterns = [g.actions for g in groupings if g.actions]
    subtasks: list[Subtask] = []
    i = 0
    while i < len(steps):
        width = 1
        for actions in patterns:
            if tuple(names[i : i + len(actions)]) == actions:
                width = len(actions)
                break
        subtasks.append(Subtask(len(subtasks) + 1, i + 1, tuple(steps[i : i + width])))
        i += width
    return TaskTree(job, tuple(subtasks))
