"""One numbering of a run's subtasks, kept through every recovery (issue 10).

Subtask ids are integers, stable for the whole run: the first plan's task tree numbers its
subtasks 1..n (2.3.8), and a subtask keeps its id when a recovery re-uses it (3.3: "re-use the
existing job plan to the fullest extent possible"). A subtask a recovery adds gets the next
unused id and ``revision_of``, the id of the subtask whose problem it answers; it is shown as
that subtask's root number and a revision count, ``8.1``, ``8.2``, ... (a revision of ``8.1``
is ``8.3``: revisions count per original subtask). Scenario files place faults by plan step
of the first plan (``step = 12`` is a step inside subtask 8), which these ids keep meaning.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, field

from symbiont.planning.task_tree import Subtask, TaskTree


@dataclass(slots=True)
class Numbering:
    """The ids of a run's subtasks and how they are shown."""

    next_id: int = 1
    revision_of: dict[int, int] = field(default_factory=dict)
    labels: dict[int, str] = field(default_factory=dict)
    first_step: dict[int, int] = field(default_factory=dict)
    """The first plan's subtasks: the 1-based plan step number of each one's first element."""
    _revisions: Counter[int] = field(default_factory=Counter)

    def start(self, tree: TaskTree) -> None:
        """The first plan's subtasks keep the task tree's own ids."""
        for s in tree.subtasks:
            self.labels.setdefault(s.id, str(s.id))
            self.first_step.setdefault(s.id, s.first_step)
        self.next_id = max(self.next_id, max((s.id for s in tree.subtasks), default=0) + 1)

    def label(self, subtask_id: int) -> str:
        """``8`` or ``8.1``."""
        return self.labels.get(subtask_id, str(subtask_id))

    def root(self, subtask_id: int) -> int:
        """The first plan's subtask a revised subtask descends from."""
        while subtask_id in self.revision_of:
            subtask_id = self.revision_of[subtask_id]
        return subtask_id

    def step_names(self, subtasks: Sequence[Subtask]) -> list[str]:
        """How messages name each step of the plan made of ``subtasks``: a step of the first
        plan by its number there (``step 12``, as scenario files place faults), one a recovery
        added by its subtask (``subtask 8.1's``)."""
        out = []
        for s in subtasks:
            first = self.first_step.get(s.id) if s.id not in self.revision_of else None
            for j in range(len(s.elements)):
                out.append(
                    f"subtask {self.label(s.id)}'s" if first is None else f"step {first + j}"
                )
        return out

    def revise(self, remaining: Sequence[Subtask], tree: TaskTree, interrupted: int) -> TaskTree:
        """``tree``, a recovery's remainder of the job, numbered: the subtasks that are the
        old ``remaining`` ones (the same actions, the same place from the end) keep their
        ids; the others get new ids, revisions of ``interrupted``."""
        new = list(tree.subtasks)
        kept: dict[int, int] = {}
        i, j = len(new) - 1, len(remaining) - 1
        while i >= 0 and j >= 0 and _same(new[i], remaining[j]):
            kept[i] = remaining[j].id
            i, j = i - 1, j - 1
        root = self.root(interrupted)
        out = []
        for k, s in enumerate(new):
            if k in kept:
                out.append(Subtask(kept[k], s.first_step, s.elements))
                continue
            sid = self.next_id
            self.next_id += 1
            self.revision_of[sid] = interrupted
            self._revisions[root] += 1
            self.labels[sid] = f"{root}.{self._revisions[root]}"
            out.append(Subtask(sid, s.first_step, s.elements))
        return TaskTree(tree.job, tuple(out))


def _same(a: Subtask, b: Subtask) -> bool:
    return [str(e.name) for e in a.elements] == [str(e.name) for e in b.elements]
