"""The allocator's dynamic programme equals brute force over all R^n allocations.

The oracle here is written from the definitions, not from the allocator: every assignment of
a resource to each subtask is enumerated, those breaking a constraint (cannot, must,
override) are dropped, and each policy's objective is computed from the raw capabilities.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence

import pytest
from allocation_examples import resource, resources, tree
from hypothesis import given, settings
from hypothesis import strategies as st

from symbiont.allocation.allocator import allocate
from symbiont.allocation.resources import Capability, Resource, Resources
from symbiont.errors import AllocationError
from symbiont.planning.task_tree import TaskTree

ACTIONS = ("A", "B", "C")
NAMES = ("human", "robot", "crane")
TOLERANCE = 1e-9

means = st.one_of(st.integers(1, 20).map(float), st.floats(0.1, 30.0))
probabilities = st.sampled_from([1.0, 0.5, 0.25, 0.8, 0.95, 0.3])
capabilities = st.builds(lambda m, p: Capability(m, 0.0, p), means, probabilities)


@st.composite
def instances(draw: st.DrawFn) -> tuple[TaskTree, Resources, dict[int, str], str | None]:
    r = draw(st.integers(2, 3))
    n = draw(st.integers(1, 7))
    units = [
        tuple(draw(st.lists(st.sampled_from(ACTIONS), min_size=1, max_size=2))) for _ in range(n)
    ]
    cannot = [draw(st.frozensets(st.sampled_from(ACTIONS), max_size=2)) for _ in range(r)]
    must: list[set[str]] = [set() for _ in range(r)]
    for action in ACTIONS:  # each action a "must" of at most one resource
        owner = draw(st.one_of(st.none(), st.integers(0, r - 1)))
        if owner is not None and action not in cannot[owner] and draw(st.booleans()):
            must[owner].add(action)
    members = [
        resource(
            NAMES[i],
            {a: draw(capabilities) for a in draw(st.sets(st.sampled_from(ACTIONS)))},
            default=draw(capabilities),
            cannot=sorted(cannot[i]),
            must=sorted(must[i]),
        )
        for i in range(r)
    ]
    handover = draw(st.one_of(st.sampled_from([0.0, 1.0, 5.0]), st.floats(0.0, 10.0)))
    ids = draw(st.sets(st.integers(1, n), max_size=2))
    overrides = {i: NAMES[draw(st.integers(0, r - 1))] for i in sorted(ids)}
    holder = draw(st.one_of(st.none(), st.sampled_from(NAMES[:r])))
    return tree(*units), resources(*members, handover_s=handover), overrides, holder


def _allowed(actions: Sequence[str], r: Resource, rs: Resources, override: str | None) -> bool:
    if any(a in r.cannot for a in actions):
        return False
    forced = {x.name for x in rs for a in actions if a in x.must}
    if len(forced) > 1 or (forced and r.name not in forced):
        return False
    return override is None or override == r.name


def _objective(
    policy: str, choice: Sequence[Resource], job: TaskTree, rs: Resources, holder: str | None
) -> tuple[float, ...]:
    expected = log_p = 0.0
    for s, r in zip(job.subtasks, choice, strict=True):
        for e in s.elements:
            c = r.capability(e.name.name)
            expected += c.mean_s / c.p_success
            log_p -= math.log(c.p_success)
    names = [holder] if holder is not None else []
    names += [r.name for r in choice]
    handovers = sum(a != b for a, b in itertools.pairwise(names))
    if policy == "min-time":
        return (expected, handovers)
    if policy == "max-success":
        return (log_p, expected, handovers)
    return (expected + rs.handover_s * handovers, handovers)


def _close(x: float, y: float) -> bool:
    return abs(x - y) <= TOLERANCE * 100 * max(1.0, abs(x), abs(y))


def _lexicographic_best(values: list[tuple[float, ...]]) -> tuple[float, ...]:
    """The best objective: the least first component, then among those (up to rounding)
    the least second, and so on."""
    for k in range(len(values[0])):
        least = min(v[k] for v in values)
        values = [v for v in values if _close(v[k], least)]
    return values[0]


@settings(max_examples=300, deadline=None)
@given(instances(), st.sampled_from(["min-time", "max-success", "min-time-handover"]))
def test_the_dynamic_programme_equals_brute_force(
    instance: tuple[TaskTree, Resources, dict[int, str], str | None], policy: str
) -> None:
    job, rs, overrides, holder = instance
    options = [
        [r for r in rs if _allowed([e.name.name for e in s.elements], r, rs, overrides.get(s.id))]
        for s in job.subtasks
    ]
    feasible = list(itertools.product(*options))
    if not feasible:
        with pytest.raises(AllocationError):
            allocate(job, rs, policy, overrides, holder)
        return
    best = _lexicographic_best([_objective(policy, c, job, rs, holder) for c in feasible])
    allocation = allocate(job, rs, policy, overrides, holder)
    chosen = [r for a in allocation.assignments for r in rs if r.name == a.resource]
    assert tuple(chosen) in feasible  # the constraints, overrides included, hold
    got = _objective(policy, chosen, job, rs, holder)
    assert all(_close(g, b) for g, b in zip(got, best, strict=True)), (got, best)
    # the makespan and handovers it reports are those of its assignments
    expected_work = sum(a.expected_s for a in allocation.assignments)
    makespan = expected_work + rs.handover_s * allocation.handovers
    assert allocation.expected_makespan_s == pytest.approx(makespan)
    assert allocation.assignments[-1].finish_s == pytest.approx(makespan)
    assert allocation.handovers == _objective("min-time", chosen, job, rs, holder)[1]
