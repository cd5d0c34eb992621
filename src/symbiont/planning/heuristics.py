"""Delete-relaxation heuristics over a ground task: h_add, h_max, h_FF and LM-cut.

* ``h_add`` and ``h_max`` (Bonet & Geffner): the cost of an atom is that of its cheapest
  achiever plus the sum (h_add) or the maximum (h_max) of its preconditions' costs.
* ``h_FF`` (Hoffmann & Nebel): the cost of a relaxed plan extracted from h_add's best
  supporters; its actions applicable in the state are the *preferred operators*.
* ``LM-cut`` (Helmert & Domshlak): repeated cuts of the h_max justification graph; admissible,
  and the usual choice for optimal planning.

h_max and LM-cut are admissible (never above the true cost); A* with them finds optimal plans.
All work in time linear in the size of the task per evaluation (LM-cut per cut).
"""

from __future__ import annotations

import heapq
from collections.abc import Iterable, Sequence

from symbiont.planning.grounding import GroundAction, GroundTask
from symbiont.values import frozen

INF = float("inf")


@frozen
class Estimate:
    """A heuristic value and, for h_FF, the preferred operators of the state."""

    value: float
    preferred: tuple[int, ...] = ()


Goal = tuple[frozenset[int], ...]
"""A goal in disjunctive normal form: it holds when every atom of some alternative does."""


class RelaxedTask:
    """Actions over numbered atoms, arranged for relaxed exploration toward one goal.

    The goal becomes an artificial atom (number ``n_atoms - 1``) added by one zero-cost
    artificial action per alternative, so every heuristic aims at a single atom. Actions are
    numbered as given; the artificial ones come after them (``n_real`` and up).
    """

    def __init__(self, n_atoms: int, actions: Sequence[GroundAction], goal: Goal) -> None:
        self.actions = actions
        self.n_real = len(actions)
        self.n_atoms = n_atoms + 1
        target = n_atoms
        self.pre: list[tuple[int, ...]] = [a.pre for a in actions]
        self.add: list[tuple[int, ...]] = [a.add for a in actions]
        self.cost: list[float] = [a.cost for a in actions]
        for alternative in goal:
            self.pre.append(tuple(sorted(alternative)))
            self.add.append((target,))
            self.cost.append(0.0)
        self.pre_count = [len(p) for p in self.pre]
        self.pre_of: list[list[int]] = [[] for _ in range(self.n_atoms)]
        for i, pre in enumerate(self.pre):
            for p in pre:
                self.pre_of[p].append(i)
        self.free = [i for i, p in enumerate(self.pre) if not p]
        self.pre_atoms = [p for p, users in enumerate(self.pre_of) if users]
        self.adders: list[list[int]] = [[] for _ in range(self.n_atoms)]
        for i, adds in enumerate(self.add):
            for q in adds:
                self.adders[q].append(i)
        self.goal = (target,)
        self.goal_set = frozenset(self.goal)

    @classmethod
    def of(cls, task: GroundTask) -> RelaxedTask:
        """The whole task, toward its own goal."""
        return cls(len(task.atoms), task.actions, tuple(frozenset((g,)) for g in task.goal))

    def explore(
        self, state: Iterable[int], combine_max: bool, stop_at_goal: bool = True
    ) -> tuple[list[float], list[int]]:
        """Atom costs (h_add, or h_max if ``combine_max``) and each atom's best supporter.

        With ``stop_at_goal`` the exploration ends when the cheapest goal alternative is
        settled; every atom a relaxed plan for it needs is settled by then.
        """
        n = self.n_atoms
        cost = [INF] * n
        supporter = [-1] * n
        unsat = self.pre_count[:]
        acc = [0.0] * len(unsat)
        pre_atoms = self.pre_atoms
        if not isinstance(state, (set, frozenset)) or len(pre_atoms) > len(state):
            zero = [p for p in state if pre_of_any(self.pre_of, p)]
        else:
            zero = [p for p in pre_atoms if p in state]
        # only atoms some action needs matter; those true now cost nothing
        heap: list[tuple[float, int]] = []
        for p in zero:
            cost[p] = 0.0
            heap.append((0.0, p))
        add, action_cost = self.add, self.cost
        push, pop = heapq.heappush, heapq.heappop
        for a in self.free:
            c = action_cost[a]
            for q in add[a]:
                if c < cost[q]:
                    cost[q] = c
                    supporter[q] = a
                    heap.append((c, q))
        heapq.heapify(heap)
        goal = self.goal_set
        pre_of = self.pre_of
        if not stop_at_goal:
            goal = frozenset()
        while heap:
            c, p = pop(heap)
            if c > cost[p]:
                continue
            if p in goal:
                break
            for a in pre_of[p]:
                if combine_max:
                    if c > acc[a]:
                        acc[a] = c
                else:
                    acc[a] += c
                left = unsat[a] - 1
                unsat[a] = left
                if not left:
                    new = acc[a] + action_cost[a]
                    for q in add[a]:
                        if new < cost[q]:
                            cost[q] = new
                            supporter[q] = a
                            push(heap, (new, q))
        return cost, supporter

    def goal_cost(self, cost: list[float]) -> tuple[float, int]:
        best, atom = INF, -1
        for g in self.goal:
            if cost[g] < best:
                best, atom = cost[g], g
        return best, atom


def h_add(relaxed: RelaxedTask, state: frozenset[int]) -> Estimate:
    cost, _ = relaxed.explore(state, combine_max=False)
    return Estimate(relaxed.goal_cost(cost)[0])


def h_max(relaxed: RelaxedTask, state: frozenset[int]) -> Estimate:
    cost, _ = relaxed.explore(state, combine_max=True)
    return Estimate(relaxed.goal_cost(cost)[0])


def h_ff(relaxed: RelaxedTask, state: frozenset[int]) -> Estimate:
    """The cost of a relaxed plan built from h_add's best supporters, and its applicable actions."""
    cost, supporter = relaxed.explore(state, combine_max=False)
    best, goal_atom = relaxed.goal_cost(cost)
    if best == INF:
        return Estimate(INF)
    plan: dict[int, None] = {}
    stack = [goal_atom]
    seen = set(stack)
    pre = relaxed.pre
    while stack:
        p = stack.pop()
        if p in state:
            continue
        a = supporter[p]
        if a in plan:
            continue
        plan[a] = None
        for q in pre[a]:
            if q not in seen:
                seen.add(q)
                stack.append(q)
    value = sum(relaxed.cost[a] for a in plan)
    n_real = relaxed.n_real
    preferred = tuple(a for a in plan if a < n_real and state.issuperset(pre[a]))
    return Estimate(value, preferred)


def h_lmcut(relaxed: RelaxedTask, state: frozenset[int]) -> Estimate:
    """LM-cut: the sum of the costs of disjunctive action landmarks found by h_max cuts.

    As Fast Downward's ``lmcut``: one full h_max exploration, then after each cut only the
    atoms whose h_max falls with the cut actions' reduced costs are updated (h_max can only
    fall), instead of exploring again from the state.
    """
    costs = relaxed.cost[:]
    hmax, pcf, chosen_by = _hmax_pcf(relaxed, state, costs)
    start = [p for p in relaxed.pre_atoms if p in state]
    total = 0.0
    target = relaxed.goal[0]
    while True:
        g = hmax[target]
        if g == INF:
            return Estimate(INF)
        if g == 0:
            return Estimate(total)
        cut = _cut(relaxed, start, chosen_by, _goal_zone(relaxed, target, pcf, costs))
        if not cut:
            return Estimate(total)
        m = min(costs[a] for a in cut)
        if m <= 0:  # a zero-cost landmark adds nothing (and would never end)
            return Estimate(total)
        total += m
        for a in cut:
            costs[a] -= m
        _lower_hmax(relaxed, hmax, pcf, chosen_by, costs, cut)


def _hmax_pcf(
    relaxed: RelaxedTask, state: frozenset[int], costs: list[float]
) -> tuple[list[float], list[int], dict[int, set[int]]]:
    """h_max under ``costs``; each action's precondition choice function: a precondition of
    greatest h_max (the last one settled; -1 for an action unreached or with none); and for
    each atom the actions that chose it."""
    n = relaxed.n_atoms
    hmax = [INF] * n
    pcf = [-1] * len(costs)
    chosen_by: dict[int, set[int]] = {}  # only the atoms reached: a focus is small
    unsat = relaxed.pre_count[:]
    pre_of, add = relaxed.pre_of, relaxed.add
    heap: list[tuple[float, int]] = []
    for p in relaxed.pre_atoms:
        if p in state:
            hmax[p] = 0.0
            heap.append((0.0, p))
    for a in relaxed.free:
        c = costs[a]
        for q in add[a]:
            if c < hmax[q]:
                hmax[q] = c
                heap.append((c, q))
    heapq.heapify(heap)
    push, pop = heapq.heappush, heapq.heappop
    while heap:
        c, p = pop(heap)
        if c > hmax[p]:
            continue
        for a in pre_of[p]:
            unsat[a] -= 1
            if unsat[a] == 0:  # p is settled last: its h_max is the greatest
                pcf[a] = p
                chosen_by.setdefault(p, set()).add(a)
                new = c + costs[a]
                for q in add[a]:
                    if new < hmax[q]:
                        hmax[q] = new
                        push(heap, (new, q))
    return hmax, pcf, chosen_by


def _lower_hmax(
    relaxed: RelaxedTask,
    hmax: list[float],
    pcf: list[int],
    chosen_by: dict[int, set[int]],
    costs: list[float],
    cut: set[int],
) -> None:
    """Update ``hmax``, ``pcf`` and ``chosen_by`` in place after the costs of ``cut`` fell:
    propagate the decreases from the cut actions' effects (Fast Downward's incremental
    exploration)."""
    add, pre = relaxed.add, relaxed.pre
    heap: list[tuple[float, int]] = []
    for a in cut:
        s = pcf[a]
        new = (hmax[s] if s >= 0 else 0.0) + costs[a]
        for q in add[a]:
            if new < hmax[q]:
                hmax[q] = new
                heap.append((new, q))
    heapq.heapify(heap)
    push, pop = heapq.heappush, heapq.heappop
    while heap:
        c, p = pop(heap)
        if c > hmax[p]:
            continue
        users = chosen_by.get(p)
        if not users:
            continue  # p is no action's greatest precondition: no h_max changes through it
        for a in list(users):
            best, supported = p, c
            for x in pre[a]:
                hx = hmax[x]
                if hx > supported:
                    best, supported = x, hx
            if best != p:
                pcf[a] = best
                users.discard(a)
                chosen_by.setdefault(best, set()).add(a)
            new = supported + costs[a]
            for q in add[a]:
                if new < hmax[q]:
                    hmax[q] = new
                    push(heap, (new, q))


def _goal_zone(relaxed: RelaxedTask, target: int, pcf: list[int], costs: list[float]) -> set[int]:
    """Atoms from which the goal is reached by zero-cost justification-graph edges."""
    zone = {target}
    stack = [target]
    adders = relaxed.adders
    while stack:
        q = stack.pop()
        for a in adders[q]:
            src = pcf[a]
            if src >= 0 and costs[a] == 0 and src not in zone:
                zone.add(src)
                stack.append(src)
    return zone


def _cut(
    relaxed: RelaxedTask, start: list[int], chosen_by: dict[int, set[int]], zone: set[int]
) -> set[int]:
    """The actions entering the goal zone from the atoms reached before it: from the state's
    atoms ``start``, along each action's precondition choice, not through the zone (Fast
    Downward's cut)."""
    add = relaxed.add
    reached = set(start)
    stack = start[:]
    cut: set[int] = set()
    acts: Iterable[int] = relaxed.free
    isdisjoint = zone.isdisjoint
    while True:
        for a in acts:
            effects = add[a]
            if not isdisjoint(effects):
                cut.add(a)
                continue
            for r in effects:
                if r not in reached:
                    reached.add(r)
                    stack.append(r)
        if not stack:
            return cut
        acts = chosen_by.get(stack.pop(), ())


def pre_of_any(pre_of: list[list[int]], p: int) -> bool:
    return bool(pre_of[p])


HEURISTICS = {"hff": h_ff, "hadd": h_add, "hmax": h_max, "lmcut": h_lmcut}
