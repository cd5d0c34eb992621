"""Exploration: letting a resource show what it can do, at a cost the human bounds (3.1).

The DTA allocates by expected value: each resource's capability parameters are the
posterior means (``Learner.resources``). A resource that loses a task on a wrong estimate is
then never given it again, and can never show that it is better -- a bandit with pure
exploitation. ``explore`` lets the team learn, by Thompson sampling within a budget:

1. the exploiting allocation ``A*`` of the posterior means, and its expected makespan ``M*``;
2. one draw of every resource's capabilities from the posteriors (``Learner.sampled``,
   seeded by the caller), and the allocation ``A~`` that would be best if the draw were true;
3. the subtasks that ``A~`` gives to another resource than ``A*`` are candidates, the one the
   draw favours most first (its expected seconds under the draw, ``A*``'s resource minus
   ``A~``'s; plan order among equals). Each is pinned to ``A~``'s resource in turn, the rest
   re-allocated by the policy around the pins, and kept if the expected makespan under the
   posterior means stays within ``M* + budget``.

The budget is the human's (``--explore``): a fraction of ``M*`` (``0.02``) or seconds
(``15s``), the most the exploration may cost per job, in expectation. The subtasks pinned are
marked ``learning`` with the reason, so the approval table shows them. ``regret`` judges
an allocation by capabilities it did not see: the expected makespan of the exploiting
allocation under the truth against that of the allocation computed from the truth.
"""

from __future__ import annotations

import random
import re
from dataclasses import dataclass, replace

from symbiont.allocation.allocator import Allocation, allocate
from symbiont.allocation.estimates import actions_of, estimate
from symbiont.allocation.learning import Learner
from symbiont.allocation.policies import DEFAULT_POLICY
from symbiont.allocation.resources import Resources
from symbiont.errors import CapabilityError
from symbiont.planning.task_tree import Subtask, TaskTree

_BUDGET = re.compile(r"\s*(?P<number>\d+(?:\.\d*)?|\.\d+)\s*(?P<seconds>s)?\s*\Z")


@dataclass(frozen=True, slots=True)
class Budget:
    """The most exploration may cost per job: a fraction of the expected makespan, or
    seconds."""

    value: float
    in_seconds: bool = False

    def __post_init__(self) -> None:
        if not (0 <= self.value < float("inf")):
            raise CapabilityError(f"an exploration budget must be at least 0, not {self.value}")
        if not self.in_seconds and self.value >= 1:
            raise CapabilityError(
                f"an exploration budget as a fraction of the makespan must be below 1, not"
                f" {self.value} (write seconds as {self.value:g}s)"
            )

    def seconds(self, makespan_s: float) -> float:
        return self.value if self.in_seconds else self.value * makespan_s

    def __str__(self) -> str:
        return f"{self.value:g} s" if self.in_seconds else f"{self.value * 100:g} % of the makespan"


def parse_budget(text: str) -> Budget:
    """``0.02`` (a fraction of the expected makespan) or ``15s`` (seconds)."""
    m = _BUDGET.match(text)
    if m is None:
        raise CapabilityError(
            f"expected a fraction of the expected makespan such as 0.02, or seconds such as"
            f" 15s, found {text!r}"
        )
    return Budget(float(m["number"]), m["seconds"] is not None)


@dataclass(frozen=True, slots=True)
class Exploration:
    """An allocation that explores, and what it costs."""

    allocation: Allocation
    """Marked: its ``learning`` assignments are the subtasks given to a resource to learn."""
    exploiting: Allocation
    """The allocation of the posterior means, without exploring."""
    budget_s: float
    cost_s: float
    """Expected seconds the exploring allocation adds to the exploiting one's makespan."""

    @property
    def learning(self) -> tuple[int, ...]:
        return tuple(a.subtask_id for a in self.allocation.assignments if a.learning)


class Explorer:
    """Thompson sampling for one job: one draw from the learner's posteriors, made at the
    first allocation and kept, so that the human's overrides re-allocate around the same
    exploration; ``last`` is the latest ``Exploration``."""

    def __init__(self, learner: Learner, budget: Budget, rng: random.Random) -> None:
        self.learner, self.budget, self.rng = learner, budget, rng
        self.drawn: Resources | None = None
        self.last: Exploration | None = None

    def __call__(
        self, tree: TaskTree, policy: str = DEFAULT_POLICY, overrides: dict[int, str] | None = None
    ) -> Allocation:
        if self.drawn is None:
            actions = {a for s in tree.subtasks for a in actions_of(s)}
            self.drawn = self.learner.sampled(self.rng, actions)
        means = self.learner.resources()
        self.last = explore(tree, means, self.drawn, self.budget, policy, overrides)
        return self.last.allocation


def explore(
    tree: TaskTree,
    means: Resources,
    drawn: Resources,
    budget: Budget,
    policy: str = DEFAULT_POLICY,
    overrides: dict[int, str] | None = None,
) -> Exploration:
    """The exploring allocation of ``tree`` (the module's docstring): ``means`` are the
    posterior means, ``drawn`` one draw from the posteriors; ``overrides`` are the human's,
    kept as they are."""
    human = dict(overrides or {})
    exploiting = allocate(tree, means, policy, human)
    budget_s = budget.seconds(exploiting.expected_makespan_s)
    dreamt = allocate(tree, drawn, policy, human)  # the constraints do not depend on figures
    by_id = {s.id: s for s in tree.subtasks}
    candidates = []
    for a, b in zip(exploiting.assignments, dreamt.assignments, strict=True):
        if a.resource == b.resource or a.subtask_id in human:
            continue
        s = by_id[a.subtask_id]
        gain = _expected(s, drawn, a.resource) - _expected(s, drawn, b.resource)
        candidates.append((-gain, a.subtask_id, b.resource))
    candidates.sort()
    pins: dict[int, str] = {}
    chosen = exploiting
    for _, sid, resource in candidates:
        trial = allocate(tree, means, policy, human | pins | {sid: resource})
        if trial.expected_makespan_s - exploiting.expected_makespan_s <= budget_s:
            pins[sid] = resource
            chosen = trial
    marked = _marked(chosen, pins, tree, drawn)
    cost = chosen.expected_makespan_s - exploiting.expected_makespan_s
    return Exploration(marked, exploiting, budget_s, cost)


def _expected(subtask: Subtask, resources: Resources, name: str) -> float:
    r = resources.get(name)
    if r is None:
        raise CapabilityError(
            f"expected a resource of {', '.join(resources.names)}, found {name!r}"
        )
    return estimate(subtask, r).expected_s


def _marked(
    allocation: Allocation, pins: dict[int, str], tree: TaskTree, drawn: Resources
) -> Allocation:
    by_id = {s.id: s for s in tree.subtasks}
    out = []
    for a in allocation.assignments:
        if a.subtask_id in pins:
            s = by_id[a.subtask_id]
            draw = _expected(s, drawn, a.resource)
            other = f", vs {a.alternative} {a.alternative_s:.1f} s" if a.alternative else ""
            a = replace(
                a,
                learning=True,
                reason=f"to learn: {a.resource} {a.expected_s:.1f} s expected{other};"
                f" a draw of its posterior says {draw:.1f} s",
            )
        out.append(a)
    kept = tuple((k, v) for k, v in allocation.overrides if k not in pins)
    return replace(allocation, assignments=tuple(out), overrides=kept)


def expected_makespan(allocation: Allocation, tree: TaskTree, resources: Resources) -> float:
    """The expected makespan of ``allocation`` if ``resources`` were the capabilities: each
    subtask's expected time for its resource, and ``resources.handover_s`` per handover."""
    by_id = {s.id: s for s in tree.subtasks}
    total = 0.0
    previous = allocation.holder_of_arm
    for a in allocation.assignments:
        if previous is not None and previous != a.resource:
            total += resources.handover_s
        total += _expected(by_id[a.subtask_id], resources, a.resource)
        previous = a.resource
    return total


@dataclass(frozen=True, slots=True)
class Regret:
    """How much worse an allocation is than the best, both judged by the truth."""

    makespan_s: float
    """The allocation's expected makespan under the truth."""
    best_s: float
    """The expected makespan of the allocation computed from the truth."""

    @property
    def fraction(self) -> float:
        return (self.makespan_s - self.best_s) / self.best_s if self.best_s > 0 else 0.0


def regret(
    tree: TaskTree, believed: Resources, truth: Resources, policy: str = DEFAULT_POLICY
) -> Regret:
    """The regret of the exploiting allocation of ``believed`` under ``truth``."""
    exploiting = allocate(tree, believed, policy)
    best = allocate(tree, truth, policy)
    return Regret(expected_makespan(exploiting, tree, truth), expected_makespan(best, tree, truth))
