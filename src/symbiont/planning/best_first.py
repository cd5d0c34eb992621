"""The search engines of the planners (``search``, ``optimal``) over a ground task.

``Successors`` indexes the applicable actions of a state; ``Budget`` counts expansions and
seconds for every stage of one planning run and reports progress; ``greedy`` is lazy greedy
best-first search with h_FF and preferred operators (Fast Downward's ``lazy_greedy``),
``astar`` A* (optimal with an admissible heuristic; over orbits with a ``Symmetry``), and
``uniform_cost`` a blind least-cost search over bit masks for a small projected focus. Each
returns an ``Outcome``: the path (action numbers) or why there is none, and whether a limit
stopped it. ``symbiont.planning.search`` builds the planners on them.
"""

from __future__ import annotations

import heapq
import itertools
import time
from collections.abc import Callable, Iterable, Iterator, Sequence

from symbiont.planning.grounding import (
    GroundAction,
)
from symbiont.planning.heuristics import INF, Estimate, Goal, RelaxedTask, h_ff, h_lmcut
from symbiont.planning.problem import (
    Limits,
    SearchProgress,
)
from symbiont.values import frozen

TYPE_CHECKING = False  # not typing's: ``symbiont plan`` does not import typing (issue 9)
if TYPE_CHECKING:  # the optimal planner's: ``search`` does not import it (start-up)
    from symbiont.planning.symmetry import Symmetry

State = frozenset[int]
Heuristic = Callable[[RelaxedTask, State], Estimate]


class Successors:
    """Applicable actions and their results, indexed by each action's first precondition."""

    def __init__(self, actions: Sequence[GroundAction]) -> None:
        self.actions = actions
        self.pre = [frozenset(a.pre) for a in actions]
        self.add = [frozenset(a.add) for a in actions]
        shared: dict[int, frozenset[int]] = {}  # actions share their delete tuples
        self.delete = [
            shared.get(id(a.delete)) or shared.setdefault(id(a.delete), frozenset(a.delete))
            for a in actions
        ]
        self.free: list[int] = []
        self.by_first: dict[int, list[int]] = {}
        for i, a in enumerate(actions):
            if a.pre:
                self.by_first.setdefault(min(a.pre), []).append(i)
            else:
                self.free.append(i)

    def applicable(self, s: State) -> Iterator[int]:
        yield from self.free
        pre, by_first = self.pre, self.by_first
        for p in s:
            for a in by_first.get(p, ()):
                if pre[a] <= s:
                    yield a

    def apply(self, s: State, a: int) -> State:
        return (s - self.delete[a]) | self.add[a]


def holds(goal: Goal, s: State) -> bool:
    return any(alternative <= s for alternative in goal)


class Budget:
    """Expansions and seconds left, shared by every stage of one planning run.

    ``next_report`` is the number of seconds after ``start`` when ``Limits.progress`` is called
    next. (A plain class: the ``search`` planner's start-up imports no ``dataclasses``.)"""

    __slots__ = ("limits", "start", "expanded", "planner", "next_report")

    def __init__(
        self,
        limits: Limits,
        start: float | None = None,
        expanded: int = 0,
        planner: str = "",
        next_report: float = 1.0,
    ) -> None:
        self.limits = limits
        self.start = time.perf_counter() if start is None else start
        self.expanded = expanded
        self.planner = planner
        self.next_report = next_report

    def exceeded(self, f_bound: float | None = None) -> str:
        """Why the search must stop now, or ``""``; reports progress with ``f_bound``."""
        if self.expanded > self.limits.max_iterations:
            return f"gave up after {self.limits.max_iterations} expansions"
        elapsed = time.perf_counter() - self.start
        seconds = self.limits.max_seconds
        if seconds is not None and elapsed > seconds:
            return f"gave up after {seconds:g} s ({self.expanded} expansions)"
        if elapsed >= self.next_report and f_bound is not None and self.limits.progress:
            self.next_report = elapsed + 1.0
            self.limits.progress(SearchProgress(self.planner, self.expanded, f_bound, elapsed))
        return ""


@frozen
class Outcome:
    """A search's result: the path (action numbers) or why there is none."""

    path: tuple[int, ...] | None
    reason: str = ""
    limit: bool = False


def _path(parents: dict[State, tuple[State | None, int]], s: State) -> tuple[int, ...]:
    return tuple(a for _, a in _steps(parents, s))


def _steps(parents: dict[State, tuple[State | None, int]], s: State) -> list[tuple[State, int]]:
    """The states on the path to ``s`` and the action taken in each."""
    steps: list[tuple[State, int]] = []
    while True:
        parent, a = parents[s]
        if parent is None:
            break
        steps.append((parent, a))
        s = parent
    steps.reverse()
    return steps


def greedy(
    actions: Sequence[GroundAction],
    n_atoms: int,
    init: State,
    goal: Goal,
    budget: Budget,
    guide: Goal | None = None,
    boost: int = 1000,
) -> Outcome:
    """Lazy GBFS with h_FF and preferred operators from ``init`` to ``goal``.

    ``guide`` is the goal the heuristic aims at, by default ``goal`` itself.
    """
    relaxed = RelaxedTask(n_atoms, actions, guide or goal)
    succ = Successors(actions)
    parents: dict[State, tuple[State | None, int]] = {}
    counter = itertools.count()
    preferred: list[tuple[float, int, State, int]] = []
    regular: list[tuple[float, int, State, int]] = [(0.0, next(counter), init, -1)]
    best_h = INF
    priority = 0
    turn = 0
    while preferred or regular:
        turn += 1
        use_pref = bool(preferred) and (priority > 0 or not regular or turn % 2 == 0)
        if use_pref and priority > 0:
            priority -= 1
        _, _, parent, a = heapq.heappop(preferred if use_pref else regular)
        s, parent_state = (parent, None) if a == -1 else (succ.apply(parent, a), parent)
        if s in parents:
            continue
        parents[s] = (parent_state, a)
        if holds(goal, s):
            return Outcome(_path(parents, s))
        budget.expanded += 1
        reason = budget.exceeded()
        if reason:
            return Outcome(None, reason, limit=True)
        est = h_ff(relaxed, s)
        h = est.value
        if h == INF:
            continue
        if h < best_h:
            best_h = h
            priority += boost
        pref = set(est.preferred)
        for b in succ.applicable(s):
            heapq.heappush(preferred if b in pref else regular, (h, next(counter), s, b))
    return Outcome(None, "the search space is exhausted")


def astar(
    actions: Sequence[GroundAction],
    n_atoms: int,
    init: State,
    goal: Goal,
    budget: Budget,
    heuristic: Heuristic = h_lmcut,
    guide: Goal | None = None,
    symmetry: Symmetry | None = None,
) -> Outcome:
    """A* from ``init`` to ``goal``; optimal when ``heuristic`` is admissible.

    ``guide``, a goal implied by ``goal`` (a subset of its conditions), keeps it admissible.
    With ``symmetry`` it keeps one state per orbit (``symbiont.planning.symmetry``).
    """
    relaxed = RelaxedTask(n_atoms, actions, guide or goal)
    succ = Successors(actions)
    cost = [a.cost for a in actions]
    real_init = init
    if symmetry is not None:
        init = symmetry.canonical(init)[0]
    h0 = heuristic(relaxed, init).value
    if h0 == INF:
        return Outcome(None, "the goal is not reachable even with deletes ignored")
    g_best: dict[State, float] = {init: 0.0}
    parents: dict[State, tuple[State | None, int]] = {init: (None, -1)}
    h_cache: dict[State, float] = {init: h0}
    counter = itertools.count()
    open_list = [(h0, h0, next(counter), init)]
    closed: set[State] = set()
    f_bound = h0
    while open_list:
        f, _, _, s = heapq.heappop(open_list)
        if s in closed:
            continue
        if holds(goal, s):
            if symmetry is None:
                return Outcome(_path(parents, s))
            return Outcome(symmetry.real_path(real_init, _steps(parents, s), succ.apply))
        closed.add(s)
        budget.expanded += 1
        f_bound = max(f_bound, f)
        reason = budget.exceeded(f_bound)
        if reason:
            return Outcome(None, reason, limit=True)
        g = g_best[s]
        for a in succ.applicable(s):
            t = succ.apply(s, a)
            if symmetry is not None:
                t = symmetry.canonical(t)[0]
            if t in closed:
                continue
            ng = g + cost[a]
            if ng >= g_best.get(t, INF):
                continue
            g_best[t] = ng
            parents[t] = (s, a)
            h = h_cache.get(t)
            if h is None:
                h = h_cache[t] = heuristic(relaxed, t).value
            if h < INF:
                heapq.heappush(open_list, (ng + h, h, next(counter), t))
    return Outcome(None, "the search space is exhausted")


BLIND_CAP = 256
"""States a stage's uniform-cost search may expand before A* with LM-cut takes over."""
BLIND_ACTIONS = 64
"""Foci with more actions than this go to A* with LM-cut directly."""


def _mask(atoms: Iterable[int]) -> int:
    m = 0
    for q in atoms:
        m |= 1 << q
    return m


def uniform_cost(
    actions: Sequence[GroundAction], init: State, goal: Goal, budget: Budget, cap: int
) -> Outcome | None:
    """Uniform-cost (blind) search: a plan of least cost, or ``None`` after ``cap`` expansions.

    For a small projected focus (``_project``): states are bit masks over its few atoms, and
    every action is tried in every state. A Cranfield stage's focus has about 30 reachable
    states: expanding them all costs less than LM-cut's first few evaluations (issue 9), and
    the plan is as cheap as A*'s.
    """
    pre = [_mask(a.pre) for a in actions]
    add = [_mask(a.add) for a in actions]
    keep = [~_mask(a.delete) for a in actions]
    cost = [a.cost for a in actions]
    goals = [_mask(alternative) for alternative in goal]
    numbered = list(enumerate(pre))
    start = _mask(init)
    parents: dict[int, tuple[int, int]] = {start: (-1, -1)}
    g_best: dict[int, float] = {start: 0.0}
    counter = itertools.count()
    open_list = [(0.0, 0, start)]
    closed: set[int] = set()
    push, pop = heapq.heappush, heapq.heappop
    while open_list:
        g, _, s = pop(open_list)
        if s in closed:
            continue
        for m in goals:  # not any(...): a generator per state costs more than the test
            if m & s == m:
                path: list[int] = []
                while True:
                    s, a = parents[s]
                    if a < 0:
                        return Outcome(tuple(reversed(path)))
                    path.append(a)
        if len(closed) >= cap:
            return None
        closed.add(s)
        budget.expanded += 1
        reason = budget.exceeded()
        if reason:
            return Outcome(None, reason, limit=True)
        for a, need in numbered:
            if need & s == need:
                t = (s & keep[a]) | add[a]
                ng = g + cost[a]
                if t not in closed and ng < g_best.get(t, INF):
                    g_best[t] = ng
                    parents[t] = (s, a)
                    push(open_list, (ng, next(counter), t))
    return Outcome(None, "the search space is exhausted")
