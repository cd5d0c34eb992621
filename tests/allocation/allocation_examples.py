"""Small task trees and resources built directly, for hand-checked allocations."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from symbiont.allocation.resources import Capability, Resource, Resources
from symbiont.language.terms import Condition, Operator
from symbiont.planning.steps import PlanStep
from symbiont.planning.task_tree import Subtask, TaskTree


def step(action: str, obj: str = "Part") -> PlanStep:
    """A plan step of the operator ``action`` on ``obj``; only its name matters to the DTA."""
    operator = Operator(Condition(action), (), (), (), 0)
    return PlanStep(operator, Condition(action, (obj,)), (), (), ())


def tree(*subtasks: str | Sequence[str]) -> TaskTree:
    """A task tree: each argument an action name, or a sequence of them (one grouped unit)."""
    out = []
    first = 1
    for i, s in enumerate(subtasks, 1):
        actions = (s,) if isinstance(s, str) else tuple(s)
        out.append(Subtask(i, first, tuple(step(a) for a in actions)))
        first += len(actions)
    return TaskTree("test job", tuple(out))


def cap(mean_s: float, p_success: float = 1.0, spread_s: float = 0.0) -> Capability:
    return Capability(mean_s, spread_s, p_success)


def resource(
    name: str,
    actions: Mapping[str, Capability],
    default: Capability | None = None,
    cannot: Sequence[str] = (),
    must: Sequence[str] = (),
    kind: str = "autonomous",
) -> Resource:
    return Resource(
        name, kind, default or cap(10.0), dict(actions), frozenset(cannot), frozenset(must)
    )


def resources(*members: Resource, handover_s: float = 0.0) -> Resources:
    return Resources(tuple(members), handover_s, "test")
