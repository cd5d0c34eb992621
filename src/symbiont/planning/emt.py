"""The Execution Monitoring Table (2.3.3, 3.2.1).

For each task t_k of the plan the EMT holds

* PRECONDITIONS P_k of t_k, instantiated;
* CONTINUING CONDITIONS: the ADD LIST conditions of t_1..t_{k-1} that have not yet
  appeared on the PRECONDITIONS list or DELETE LIST of a later task, up to and including
  t_k (3.2.1) -- newest first, each once (Appendix C's order);
* the ADD and DELETE LIST conditions of t_k, instantiated (3.2.3).

A condition "appears" on a PRECONDITIONS or DELETE list when it matches there as in 2.3.2
(``Positioned(Lever,-)`` on Grasp's DELETE LIST ends ``Positioned(Lever,Jig_axis)``).
An ADD condition added again while still continuing is continued from its newest step.

Building is linear in the total size of the P, A and D lists: each ADD occurrence becomes a
*span* (the step that added it, the first row it no longer appears in), found through an
index of the live conditions. Rows are materialised only when asked for, so a table over
a long plan costs memory in proportion to the plan, not to plan length x live conditions.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence

from symbiont.language.terms import Condition, Wildcard
from symbiont.planning.steps import PlanStep, deleted_by
from symbiont.planning.world import WorldModel
from symbiont.values import frozen


@frozen
class EmtRow:
    """One row of the EMT: a subtask and the conditions the Monitor checks for it."""

    subtask: Condition
    preconditions: tuple[Condition, ...]
    continuing: tuple[Condition, ...]
    add_list: tuple[Condition, ...]
    delete_list: tuple[Condition, ...]


@frozen
class Span:
    """An ADD LIST condition of step ``added_by``, continuing in rows ``added_by+1 .. until-1``."""

    condition: Condition
    added_by: int
    until: int

    @property
    def rows(self) -> range:
        """The rows (0-based) in which the condition is a continuing condition; may be empty."""
        return range(self.added_by + 1, self.until)

    @property
    def numbers(self) -> tuple[int, int]:
        """The plan numbers (1-based) of its first and last continuing row (a span that
        continues in at least one row: ``continuing_spans``)."""
        return self.added_by + 2, self.until


@frozen
class ExecutionMonitoringTable:
    """The EMT of a plan: its steps and the span of every ADD LIST condition."""

    steps: tuple[PlanStep, ...]
    spans: tuple[Span, ...]
    """In order of the step that added them (and ADD list order within a step)."""

    def __len__(self) -> int:
        return len(self.steps)

    def continuing_spans(self) -> tuple[Span, ...]:
        """The spans that continue in at least one row: each continuing condition once, with
        its rows -- the linear form of the table's CONTINUING CONDITIONS column, which
        ``continuing`` and iteration expand row by row."""
        return tuple(s for s in self.spans if s.until > s.added_by + 1)

    def continuing(self, k: int) -> tuple[Condition, ...]:
        """The continuing conditions of row ``k`` (0-based), newest first."""
        if not 0 <= k < len(self.steps):
            raise IndexError(k)
        spans = self.spans
        live = {
            i: spans[i].condition
            for i in range(_first_span_after(spans, k - 1))
            if spans[i].until > k
        }
        return _newest_first(spans, live)

    def row(self, k: int) -> EmtRow:
        """Row ``k`` (0-based) of the table."""
        step = self.steps[k]
        return EmtRow(
            step.name, step.preconditions, self.continuing(k), step.add_list, step.delete_list
        )

    def __iter__(self) -> Iterator[EmtRow]:
        """All rows in plan order, by one sweep (time proportional to the output)."""
        live: dict[int, Condition] = {}
        spans = self.spans
        ends: dict[int, list[int]] = {}
        for i, s in enumerate(spans):
            ends.setdefault(s.until, []).append(i)
        nxt = 0
        for k, step in enumerate(self.steps):
            while nxt < len(spans) and spans[nxt].added_by < k:
                live[nxt] = spans[nxt].condition
                nxt += 1
            for i in ends.get(k, ()):
                live.pop(i, None)
            yield EmtRow(
                step.name,
                step.preconditions,
                _newest_first(spans, live),
                step.add_list,
                step.delete_list,
            )


def _newest_first(spans: Sequence[Span], live: dict[int, Condition]) -> tuple[Condition, ...]:
    """Live spans by step, newest step first, ADD list order within a step."""
    ids = list(live)
    out: list[Condition] = []
    i = len(ids) - 1
    while i >= 0:
        j = i
        start = spans[ids[i]].added_by
        while j >= 0 and spans[ids[j]].added_by == start:
            j -= 1
        out.extend(live[x] for x in ids[j + 1 : i + 1])
        i = j
    return tuple(out)


def _first_span_after(spans: Sequence[Span], step: int) -> int:
    """Index of the first span added by a step later than ``step``."""
    lo, hi = 0, len(spans)
    while lo < hi:
        mid = (lo + hi) // 2
        if spans[mid].added_by <= step:
            lo = mid + 1
        else:
            hi = mid
    return lo


def build_emt(steps: Sequence[PlanStep]) -> ExecutionMonitoringTable:
    """Build the EMT of a plan (2.3.3) in one pass over its steps."""
    n = len(steps)
    live = WorldModel()
    open_span: dict[Condition, int] = {}
    spans: list[list[object]] = []
    for k, step in enumerate(steps):
        for c in (*step.preconditions, *step.delete_list):
            if Wildcard.ANY not in c.args:  # deleted_by's ground case, without the call
                if c in live:
                    spans[open_span.pop(c)][2] = k
                    live.remove(c)
                continue
            for hit in deleted_by(c, live):
                spans[open_span.pop(hit)][2] = k
                live.remove(hit)
        for a in step.add_list:
            old = open_span.get(a)
            if old is not None:
                if spans[old][1] == k:  # listed twice in one ADD list
                    continue
                spans[old][2] = k + 1
            else:
                live.add(a)
            open_span[a] = len(spans)
            spans.append([a, k, n])
    return ExecutionMonitoringTable(
        tuple(steps),
        tuple(Span(c, k, until) for c, k, until in spans),  # type: ignore[arg-type]
    )
