"""The Dynamic Task Allocator: which resource does each subtask of the task tree.

Input: the task tree of the Job Planner (2.3.8), the resources and their capability
parameters (3.1), a policy by name, and the human's overrides -- subtask id to resource --
made while reviewing the recommendation ("Once human approval is obtained, task execution
begins"). Output: an ``Allocation``, one ``Assignment`` per subtask with its expected
completion time, which the Automated Monitor compares with the elapsed time (3.2.2).

Constraints come first: a resource that ``cannot`` do an action of a subtask never gets it, a
resource that ``must`` do one always does, and an override is obeyed. Within them the policy's
cost is minimised exactly over the whole sequence: the arm is one, so the subtasks run one
after another and each change of resource costs a handover; a dynamic programme over
subtasks x resources (O(n·R²)) finds the best sequence, not a greedy one.

``reallocate`` is the human's "reallocate" decision (3.2.1): the current subtask goes to the
resource named, and the rest is allocated again from the resource holding the arm.
"""

from __future__ import annotations

import operator
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from symbiont.allocation.estimates import Estimate, actions_of, estimate
from symbiont.allocation.policies import DEFAULT_POLICY, POLICIES, AllocationPolicy, Cost
from symbiont.allocation.resources import Resources
from symbiont.errors import AllocationError, AllocationRefused
from symbiont.planning.task_tree import Subtask, TaskTree


@dataclass(frozen=True, slots=True)
class Assignment:
    """One subtask given to one resource."""

    subtask_id: int
    subtask_name: str
    resource: str
    expected_s: float
    """Expected completion time, retries included: what the Automated Monitor expects."""
    alternative: str | None
    """The best other resource able to do the subtask, by the policy; ``None`` if none."""
    alternative_s: float | None
    """The alternative's expected completion time."""
    p_success: float
    """Probability that every element succeeds at its first attempt."""
    reason: str
    """Why this resource: a constraint, or the policy's comparison with the alternative."""
    spread_s: float
    """Standard deviation of the completion time."""
    start_s: float
    """Expected start on the arm, after any handover, from the allocation's start."""
    finish_s: float
    learning: bool = False
    """Given to this resource to learn what it can do (``exploration.py``), not because it
    is expected to be best."""


@dataclass(frozen=True, slots=True)
class Allocation:
    """The DTA's recommendation: every subtask, in plan order, on the one arm."""

    policy: str
    assignments: tuple[Assignment, ...]
    expected_makespan_s: float
    """Expected time from the first subtask's start to the last one's end, handovers included."""
    handovers: int
    """How many times control of the arm passes between resources."""
    handover_s: float
    resources: tuple[str, ...]
    """Every resource, in the order of the resources file."""
    holder_of_arm: str | None = None
    """Who held the arm before the first subtask (a reallocation's), or ``None``."""
    overrides: tuple[tuple[int, str], ...] = ()
    """The human's overrides, subtask id to resource, which a reallocation keeps."""

    def assignment(self, subtask_id: int) -> Assignment:
        for a in self.assignments:
            if a.subtask_id == subtask_id:
                return a
        raise KeyError(subtask_id)

    def subtasks_per_resource(self) -> dict[str, int]:
        counts = dict.fromkeys(self.resources, 0)
        for a in self.assignments:
            counts[a.resource] += 1
        return counts

    def time_per_resource(self) -> dict[str, float]:
        """Expected seconds each resource holds the arm working (handovers not included)."""
        times = dict.fromkeys(self.resources, 0.0)
        for a in self.assignments:
            times[a.resource] += a.expected_s
        return times


def allocate(
    tree: TaskTree,
    resources: Resources,
    policy: str | AllocationPolicy = DEFAULT_POLICY,
    overrides: Mapping[int, str] | None = None,
    holder_of_arm: str | None = None,
) -> Allocation:
    """Allocate every subtask of ``tree``; ``AllocationError`` if the constraints conflict."""
    return _allocate(
        tree.subtasks, resources, _policy(policy), dict(overrides or {}), holder_of_arm
    )


def reallocate(
    allocation: Allocation,
    tree: TaskTree,
    resources: Resources,
    from_subtask_id: int,
    resource_for_it: str,
    holder_of_arm: str | None,
) -> Allocation:
    """The allocation of the rest of the job, from ``from_subtask_id`` on (3.2.1).

    That subtask goes to ``resource_for_it``; the human's earlier overrides of later subtasks
    still hold; every other later subtask is allocated again by the allocation's policy,
    starting from ``holder_of_arm``. Times are counted from the reallocation.
    """
    ids = {a.subtask_id for a in allocation.assignments}
    if from_subtask_id not in ids:
        raise AllocationError(
            f"reallocate {from_subtask_id}={resource_for_it}: expected a subtask of the"
            f" allocation ({_id_range(sorted(ids))}), found none with id {from_subtask_id}",
            from_subtask_id,
        )
    rest = [s for s in tree.subtasks if s.id >= from_subtask_id]
    overrides = {k: v for k, v in allocation.overrides if k > from_subtask_id}
    overrides[from_subtask_id] = resource_for_it
    return _allocate(rest, resources, _policy(allocation.policy), overrides, holder_of_arm)


def _policy(policy: str | AllocationPolicy) -> AllocationPolicy:
    if not isinstance(policy, str):
        return policy
    found = POLICIES.get(policy)
    if found is None:
        raise AllocationError(f"expected a policy of {', '.join(POLICIES)}, found {policy!r}")
    return found


def _id_range(ids: Sequence[int]) -> str:
    return f"{ids[0]}..{ids[-1]}" if ids else "none"


def _describe(s: Subtask) -> str:
    return f"subtask {s.id} ({s.name})"


@dataclass(frozen=True, slots=True)
class _Choices:
    """Every resource's estimate for a subtask, which resources the constraints allow, and
    the policy's cost of each allowed one. Subtasks of the same actions (and no override)
    share one: they differ only in their objects."""

    estimates: tuple[Estimate, ...]
    allowed: tuple[bool, ...]
    constraint: str | None
    """Why only one resource is allowed, when the constraints decide."""
    costs: tuple[Cost | None, ...]
    """The policy's cost of each resource; ``None`` where the constraints forbid it."""


def _choices(
    subtask: Subtask,
    actions: tuple[str, ...],
    resources: Resources,
    policy: AllocationPolicy,
    override: str | None,
) -> _Choices:
    estimates = tuple(estimate(subtask, r) for r in resources)
    names = resources.names

    def choices(allowed: tuple[bool, ...], constraint: str | None) -> _Choices:
        costs = tuple(
            policy.step_cost(e) if ok else None for e, ok in zip(estimates, allowed, strict=True)
        )
        return _Choices(estimates, allowed, constraint, costs)

    forced: dict[str, str] = {}  # resource -> the action it must do
    for r in resources:
        for action in actions:
            if action in r.must:
                forced.setdefault(r.name, action)
    if len(forced) > 1:
        who = " and ".join(f"{r} must do {a}" for r, a in forced.items())
        raise AllocationError(f"{_describe(subtask)}: {who}", subtask.id)
    must = next(iter(forced), None)
    if override is not None:
        if must is not None and must != override:
            raise AllocationError(
                f"override {subtask.id}={override}: {must} must do {forced[must]}", subtask.id
            )
        e = estimates[names.index(override)]
        if not e.able:
            raise AllocationError(
                f"override {subtask.id}={override}: {override} cannot do {e.blocked_by}",
                subtask.id,
            )
        return choices(tuple(n == override for n in names), f"override: the human chose {override}")
    if must is not None:
        e = estimates[names.index(must)]
        if not e.able:
            error = AllocationRefused if e.refused else AllocationError
            raise error(
                f"{_describe(subtask)}: {must} must do {forced[must]} but cannot do {e.blocked_by}",
                subtask.id,
            )
        return choices(tuple(n == must for n in names), f"{must} must do {forced[must]}")
    allowed = tuple(e.able for e in estimates)
    if not any(allowed):
        why = "; ".join(f"{e.resource} cannot do {e.blocked_by}" for e in estimates)
        error = AllocationRefused if any(e.refused for e in estimates) else AllocationError
        raise error(f"no resource may do {_describe(subtask)}: {why}", subtask.id)
    constraint = None
    if sum(allowed) == 1 and len(estimates) > 1:
        only = names[allowed.index(True)]
        why = "; ".join(f"{e.resource} cannot do {e.blocked_by}" for e in estimates if not e.able)
        constraint = f"only {only} can: {why}"
    return choices(allowed, constraint)


def _allocate(
    subtasks: Sequence[Subtask],
    resources: Resources,
    policy: AllocationPolicy,
    overrides: dict[int, str],
    holder_of_arm: str | None,
) -> Allocation:
    names = resources.names
    ids = [s.id for s in subtasks]
    known = set(ids)
    for sid, name in sorted(overrides.items()):
        if sid not in known:
            raise AllocationError(
                f"override {sid}={name}: expected a subtask id ({_id_range(ids)}), found {sid}",
                sid,
            )
        if name not in names:
            raise AllocationError(
                f"override {sid}={name}: expected a resource of {', '.join(names)}, found {name!r}",
                sid,
            )
    if holder_of_arm is not None and holder_of_arm not in names:
        raise AllocationError(
            f"expected the holder of the arm to be one of {', '.join(names)},"
            f" found {holder_of_arm!r}"
        )
    choices = []
    shared: dict[tuple[str, ...], _Choices] = {}
    for s in subtasks:
        actions = actions_of(s)
        override = overrides.get(s.id)
        c = shared.get(actions) if override is None else None
        if c is None:
            c = _choices(s, actions, resources, policy, override)
            if override is None:
                shared[actions] = c
        choices.append(c)
    start = None if holder_of_arm is None else names.index(holder_of_arm)
    path = solve([c.costs for c in choices], policy.handover_cost(resources.handover_s), start)
    return _allocation(subtasks, choices, path, resources, policy, overrides, holder_of_arm)


def solve(costs: Sequence[Sequence[Cost | None]], handover: Cost, start: int | None) -> list[int]:
    """The resource index of each step minimising the sum of step costs plus ``handover`` for
    each change of resource (from ``start`` too, when given); ``None`` marks a resource a step
    may not have. Cost vectors compare lexicographically (``_better``).

    Dynamic programming: ``best[r]`` is the cheapest cost of the steps so far ending on ``r``;
    each step tries every predecessor ``q`` of every ``r``. O(n·R²) time, O(n·R) memory for
    the back pointers. Every step must allow some resource.
    """
    if not costs:
        return []
    width = len(costs[0])
    best: list[Cost | None] = [
        None if c is None else c if start is None or start == r else _add(c, handover)
        for r, c in enumerate(costs[0])
    ]
    back: list[list[int]] = []
    order = [[r, *(q for q in range(width) if q != r)] for r in range(width)]  # stay first
    for row in costs[1:]:
        here: list[Cost | None] = []
        pointers: list[int] = []
        for r, c in enumerate(row):
            chosen: Cost | None = None
            arg = -1
            if c is not None:
                for q in order[r]:
                    before = best[q]
                    if before is None:
                        continue
                    total = before if q == r else _add(before, handover)
                    if chosen is None or _better(total, chosen):
                        chosen, arg = total, q
            here.append(None if chosen is None or c is None else _add(chosen, c))
            pointers.append(arg)
        back.append(pointers)
        best = here
    last, lowest = -1, None
    for r, final in enumerate(best):
        if final is not None and (lowest is None or _better(final, lowest)):
            last, lowest = r, final
    path = [last]
    for pointers in reversed(back):
        path.append(pointers[path[-1]])
    path.reverse()
    return path


def _add(a: Cost, b: Cost) -> Cost:
    return tuple(map(operator.add, a, b))


_RELATIVE = 1e-9
"""Sums along different paths differ by rounding: within this, components are equal."""


def _better(a: Cost, b: Cost) -> bool:
    """Whether ``a`` is lexicographically less than ``b``, up to rounding."""
    for x, y in zip(a, b, strict=True):
        tolerance = _RELATIVE * max(1.0, abs(x), abs(y))
        if x < y - tolerance:
            return True
        if x > y + tolerance:
            return False
    return False


def _allocation(
    subtasks: Sequence[Subtask],
    choices: Sequence[_Choices],
    path: Sequence[int],
    resources: Resources,
    policy: AllocationPolicy,
    overrides: Mapping[int, str],
    holder_of_arm: str | None,
) -> Allocation:
    names = resources.names
    handover_s = resources.handover_s
    assignments = []
    clock = 0.0
    handovers = 0
    previous = None if holder_of_arm is None else names.index(holder_of_arm)
    for i, (s, c, r) in enumerate(zip(subtasks, choices, path, strict=True)):
        if previous is not None and previous != r:
            clock += handover_s
            handovers += 1
        chosen = c.estimates[r]
        alternative = _alternative(c, r, policy)
        if c.constraint is not None:
            reason = c.constraint
        elif alternative is None:
            reason = "the only resource"
        else:
            following = path[i + 1] if i + 1 < len(path) else None
            saved = _changes(previous, alternative, following) - _changes(previous, r, following)
            reason = policy.why(chosen, c.estimates[alternative], saved)
        other = None if alternative is None else c.estimates[alternative]
        assignments.append(
            Assignment(
                subtask_id=s.id,
                subtask_name=s.name,
                resource=chosen.resource,
                expected_s=chosen.expected_s,
                alternative=None if other is None else other.resource,
                alternative_s=None if other is None else other.expected_s,
                p_success=chosen.p_success,
                reason=reason,
                spread_s=chosen.spread_s,
                start_s=clock,
                finish_s=clock + chosen.expected_s,
            )
        )
        clock += chosen.expected_s
        previous = r
    return Allocation(
        policy=policy.name,
        assignments=tuple(assignments),
        expected_makespan_s=clock,
        handovers=handovers,
        handover_s=handover_s,
        resources=names,
        holder_of_arm=holder_of_arm,
        overrides=tuple(sorted(overrides.items())),
    )


def _alternative(c: _Choices, chosen: int, policy: AllocationPolicy) -> int | None:
    """The best other resource able to do the subtask, by the policy's step cost."""
    best = None
    for r, e in enumerate(c.estimates):
        if r == chosen or not e.able:
            continue
        if best is None or _better(policy.step_cost(e), policy.step_cost(c.estimates[best])):
            best = r
    return best


def _changes(previous: int | None, r: int, following: int | None) -> int:
    """Handovers into and out of ``r`` between its neighbours."""
    return (previous is not None and previous != r) + (following is not None and following != r)
