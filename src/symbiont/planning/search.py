"""Complete forward search over the goal-directed ground task.

* ``search`` (satisficing): lazy greedy best-first search with h_FF and preferred operators, in
  the manner of Fast Downward's ``lazy_greedy([ff], preferred=[ff])``: a state is evaluated when
  it is expanded, its successors wait in two queues under its value (the preferred operators'
  queue and the rest), the queues alternate, and the preferred one is boosted after progress.
* ``optimal``: A* with LM-cut (admissible), so the plan has least total cost: the fewest
  operators by default, least total expected time when the job gives action durations.

Both search the ground task of ``grounding.ground``, recognise repeated states, and stop at
``Limits.max_iterations`` expansions with a reason. Plans are returned as ``PlanStep``s, so the
EMT and the task tree are built as for the goal-stack planner.
"""

from __future__ import annotations

import heapq
import itertools
from collections.abc import Callable, Iterator
from dataclasses import dataclass

from symbiont.planning.grounding import GroundingError, GroundTask, ground
from symbiont.planning.heuristics import INF, Estimate, RelaxedTask, h_ff, h_lmcut
from symbiont.planning.problem import Limits, PlanningProblem, PlanResult, PlanStatus

State = frozenset[int]
Heuristic = Callable[[RelaxedTask, State], Estimate]


class Successors:
    """Applicable actions and their results, indexed by each action's first precondition."""

    def __init__(self, task: GroundTask) -> None:
        self.task = task
        self.pre = [frozenset(a.pre) for a in task.actions]
        self.add = [frozenset(a.add) for a in task.actions]
        self.delete = [frozenset(a.delete) for a in task.actions]
        self.free: list[int] = []
        self.by_first: dict[int, list[int]] = {}
        for i, a in enumerate(task.actions):
            if a.pre:
                self.by_first.setdefault(min(a.pre), []).append(i)
            else:
                self.free.append(i)
        self.goal = frozenset(task.goal)

    def applicable(self, s: State) -> Iterator[int]:
        yield from self.free
        pre, by_first = self.pre, self.by_first
        for p in s:
            for a in by_first.get(p, ()):
                if pre[a] <= s:
                    yield a

    def apply(self, s: State, a: int) -> State:
        return (s - self.delete[a]) | self.add[a]

    def is_goal(self, s: State) -> bool:
        return not self.goal.isdisjoint(s)


@dataclass(frozen=True, slots=True)
class SearchStats:
    expanded: int
    evaluated: int
    seconds: float


def _result(
    name: str,
    problem: PlanningProblem,
    task: GroundTask,
    plan: list[int] | None,
    reason: str,
    status: PlanStatus,
    expanded: int,
) -> PlanResult:
    steps = tuple(task.actions[a].step for a in plan) if plan is not None else ()
    return PlanResult(status, name, problem.goal, steps, reason, expanded)


def _path(parents: dict[State, tuple[State | None, int]], s: State) -> list[int]:
    plan: list[int] = []
    while True:
        parent, a = parents[s]
        if parent is None:
            break
        plan.append(a)
        s = parent
    plan.reverse()
    return plan


def _ground(problem: PlanningProblem) -> GroundTask | str:
    try:
        return ground(problem, costs=problem.cost_of())
    except GroundingError as e:
        return str(e)


class SearchPlanner:
    """Lazy greedy best-first search with h_FF and preferred operators (satisficing)."""

    name = "search"

    def __init__(self, boost: int = 1000) -> None:
        self.boost = boost

    def plan(self, problem: PlanningProblem, limits: Limits | None = None) -> PlanResult:
        limits = limits or Limits()
        task = _ground(problem)
        if isinstance(task, str):
            return PlanResult(PlanStatus.LIMIT, self.name, problem.goal, reason=task)
        relaxed = RelaxedTask(task)
        succ = Successors(task)
        init = frozenset(task.init)
        if not task.goal:
            return _result(
                self.name, problem, task, None,
                f"{problem.goal} is not reachable from the environmental state",
                PlanStatus.NO_PLAN, 0,
            )  # fmt: skip
        parents: dict[State, tuple[State | None, int]] = {}
        counter = itertools.count()
        preferred: list[tuple[float, int, State, int]] = []
        regular: list[tuple[float, int, State, int]] = []
        # the initial state is reached by a pseudo-entry with no parent
        regular.append((0.0, next(counter), init, -1))
        best_h = INF
        priority = 0  # > 0: preferred queue boosted
        expanded = 0
        turn = 0
        while preferred or regular:
            turn += 1
            use_pref = bool(preferred) and (priority > 0 or not regular or turn % 2 == 0)
            queue = preferred if use_pref else regular
            if use_pref and priority > 0:
                priority -= 1
            _, _, parent, a = heapq.heappop(queue)
            if a == -1:
                s, parent_state = parent, None
            else:
                s, parent_state = succ.apply(parent, a), parent
            if s in parents:
                continue
            parents[s] = (parent_state, a)
            if succ.is_goal(s):
                return _result(
                    self.name, problem, task, _path(parents, s), "", PlanStatus.SOLVED, expanded
                )
            expanded += 1
            if expanded > limits.max_iterations:
                return _result(
                    self.name, problem, task, None,
                    f"gave up after {limits.max_iterations} expansions",
                    PlanStatus.LIMIT, expanded,
                )  # fmt: skip
            est = h_ff(relaxed, s)
            h = est.value
            if h == INF:
                continue
            if h < best_h:
                best_h = h
                priority += self.boost
            pref = set(est.preferred)
            for b in succ.applicable(s):
                entry = (h, next(counter), s, b)
                heapq.heappush(preferred if b in pref else regular, entry)
        return _result(
            self.name, problem, task, None,
            f"the search space is exhausted: {problem.goal} cannot be reached",
            PlanStatus.NO_PLAN, expanded,
        )  # fmt: skip


class OptimalPlanner:
    """A* with LM-cut: a plan of least total cost (operators, or expected time)."""

    name = "optimal"

    def __init__(self, heuristic: Heuristic = h_lmcut) -> None:
        self.heuristic = heuristic

    def plan(self, problem: PlanningProblem, limits: Limits | None = None) -> PlanResult:
        limits = limits or Limits()
        task = _ground(problem)
        if isinstance(task, str):
            return PlanResult(PlanStatus.LIMIT, self.name, problem.goal, reason=task)
        relaxed = RelaxedTask(task)
        succ = Successors(task)
        cost = [a.cost for a in task.actions]
        init = frozenset(task.init)
        h0 = self.heuristic(relaxed, init).value
        if h0 == INF:
            return _result(
                self.name, problem, task, None,
                f"{problem.goal} is not reachable from the environmental state",
                PlanStatus.NO_PLAN, 0,
            )  # fmt: skip
        g_best: dict[State, float] = {init: 0.0}
        parents: dict[State, tuple[State | None, int]] = {init: (None, -1)}
        h_cache: dict[State, float] = {init: h0}
        counter = itertools.count()
        open_list = [(h0, h0, next(counter), init)]
        closed: set[State] = set()
        expanded = 0
        while open_list:
            _, _, _, s = heapq.heappop(open_list)
            if s in closed:
                continue
            if succ.is_goal(s):
                return _result(
                    self.name, problem, task, _path(parents, s), "", PlanStatus.SOLVED, expanded
                )
            closed.add(s)
            expanded += 1
            if expanded > limits.max_iterations:
                return _result(
                    self.name, problem, task, None,
                    f"gave up after {limits.max_iterations} expansions",
                    PlanStatus.LIMIT, expanded,
                )  # fmt: skip
            g = g_best[s]
            for a in succ.applicable(s):
                t = succ.apply(s, a)
                if t in closed:
                    continue
                ng = g + cost[a]
                if ng >= g_best.get(t, INF):
                    continue
                g_best[t] = ng
                parents[t] = (s, a)
                h = h_cache.get(t)
                if h is None:
                    h = h_cache[t] = self.heuristic(relaxed, t).value
                if h == INF:
                    continue
                heapq.heappush(open_list, (ng + h, h, next(counter), t))
        return _result(
            self.name, problem, task, None,
            f"the search space is exhausted: {problem.goal} cannot be reached",
            PlanStatus.NO_PLAN, expanded,
        )  # fmt: skip


__all__ = ["OptimalPlanner", "SearchPlanner", "SearchStats", "Successors"]
