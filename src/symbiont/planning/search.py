"""Complete forward search over the goal-directed ground task.

``search`` (satisficing) plans the way the report's goal stack decomposes a job, but searches
where the goal stack commits:

1. **Goal agenda.** When one action achieves the goal (Cranfield's ``Complete_Assembly``), its
   preconditions are the agenda, taken in their written order, as the goal stack takes them.
2. **Focused stages.** Each stage reaches the next agenda condition while keeping the earlier
   ones. It searches only the *focus*: the actions found by walking back from the stage's false
   goal conditions through their cheapest achievers under h_add from the current state (the
   best supporters of a relaxed plan). In Cranfield that is the seven actions that move one
   part, not the thousands that could move any part. A stage that fails in its focus widens it
   once; if it still fails, the agenda's order does not work for this task (achieving the next
   condition must undo an earlier one, as in blocksworld) and the stages are abandoned.
3. **Within a stage**, a least-cost plan of the focus: uniform-cost search when the focus is
   small (``uniform_cost``, up to ``BLIND_CAP`` expansions), else A* with LM-cut; greedy
   best-first search when that grows large: lazy GBFS with h_FF and preferred operators, as
   Fast Downward's ``lazy_greedy([ff], preferred=[ff])`` -- a state is evaluated when expanded,
   its successors wait under its value in two queues (preferred operators and the rest), the
   queues alternate and the preferred one is boosted after progress.
4. **Completeness.** If the stages are abandoned, GBFS over the whole task from the initial state
   decides; it recognises repeated states and so finds a plan whenever one exists.

``optimal``: A* with LM-cut over the whole task; the plan has least total cost (the fewest
operators, or least total expected time when the job gives durations). Where objects are
interchangeable (gripper's balls) it keeps one state per orbit (``planning.symmetry``).

Both stop at ``Limits.max_iterations`` expansions or ``Limits.max_seconds`` with a reason. Plans
are ``PlanStep``s, so the EMT and the task tree are built as for the goal-stack planner.
"""

from __future__ import annotations

import heapq
import itertools
import time
from collections.abc import Callable, Iterable, Iterator, Sequence

from symbiont.planning.grounding import (
    OUTSIDE,
    GroundAction,
    GroundingError,
    GroundTask,
    ground,
)
from symbiont.planning.heuristics import INF, Estimate, Goal, RelaxedTask, h_ff, h_lmcut
from symbiont.planning.improve import eliminate, shortcut
from symbiont.planning.problem import (
    Limits,
    PlanningProblem,
    PlanResult,
    PlanStatus,
    SearchProgress,
)
from symbiont.planning.symmetry import Symmetry
from symbiont.planning.symmetry import find as find_symmetry
from symbiont.values import frozen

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
    numbered = range(len(actions))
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
        if any(m & s == m for m in goals):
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
        for a in numbered:
            if pre[a] & s == pre[a]:
                t = (s & keep[a]) | add[a]
                ng = g + cost[a]
                if t not in closed and ng < g_best.get(t, INF):
                    g_best[t] = ng
                    parents[t] = (s, a)
                    push(open_list, (ng, next(counter), t))
    return Outcome(None, "the search space is exhausted")


def _task_goal(task: GroundTask) -> Goal:
    return tuple(frozenset((g,)) for g in task.goal)


def _finish(
    name: str, problem: PlanningProblem, task: GroundTask, outcome: Outcome, budget: Budget
) -> PlanResult:
    if outcome.path is not None:
        steps = tuple(task.actions[a].step for a in outcome.path)
        return PlanResult(PlanStatus.SOLVED, name, problem.goal, steps, "", budget.expanded)
    if outcome.limit:
        return PlanResult(PlanStatus.LIMIT, name, problem.goal, (), outcome.reason, budget.expanded)
    return _no_plan(name, problem, task, outcome.reason, budget.expanded)


def _no_plan(
    name: str, problem: PlanningProblem, task: GroundTask, why: str, expanded: int = 0
) -> PlanResult:
    """Unsolvable when the ground task is complete (a proof), else "no plan found" (2.3)."""
    if task.complete:
        reason = f"{problem.goal} cannot be reached from the environmental state: {why}"
        return PlanResult(PlanStatus.UNSOLVABLE, name, problem.goal, (), reason, expanded)
    reason = (
        f"no plan found for {problem.goal} over its universe of {task.universe} terms: {why};"
        f" {OUTSIDE}"
    )
    return PlanResult(PlanStatus.NO_PLAN, name, problem.goal, (), reason, expanded)


def _ground(name: str, problem: PlanningProblem) -> GroundTask | PlanResult:
    try:
        task = ground(problem, costs=problem.cost_of())
    except GroundingError as e:
        return PlanResult(PlanStatus.LIMIT, name, problem.goal, reason=str(e))
    if not task.goal:
        return _no_plan(name, problem, task, "no condition that meets it is reachable")
    return task


class Focus:
    """The focus of a stage: best supporters under h_add, walked back from the false goals."""

    def __init__(self, task: GroundTask) -> None:
        self.task = task
        self.relaxed = RelaxedTask.of(task)
        self.achievers: list[list[int]] = [[] for _ in task.atoms]
        for i, a in enumerate(task.actions):
            for q in a.add:
                self.achievers[q].append(i)

    def actions(self, state: State, goals: Sequence[int], slack: float) -> list[GroundAction]:
        cost, _ = self.relaxed.explore(state, combine_max=False, stop_at_goal=False)
        actions = self.task.actions
        keep: dict[int, None] = {}
        stack = [g for g in goals if g not in state]
        seen = set(stack)
        while stack:
            q = stack.pop()
            for a in self.achievers[q]:
                if a in keep:
                    continue
                value = actions[a].cost + sum(cost[p] for p in actions[a].pre)
                if value <= cost[q] + slack:
                    keep[a] = None
                    for p in actions[a].pre:
                        if p not in state and p not in seen:
                            seen.add(p)
                            stack.append(p)
        return [actions[a] for a in keep]


class SearchPlanner:
    """Goal agenda, focused stages and lazy GBFS with h_FF (satisficing, complete)."""

    name = "search"

    def __init__(
        self,
        slacks: Sequence[float] = (0.0, 2.0),
        stage_cap: int = 2000,
        second_opinion: float = 1.25,
    ) -> None:
        self.slacks = tuple(slacks)
        self.stage_cap = stage_cap
        self.second_opinion = second_opinion
        self.window_cap = 200
        """A plan longer than this many times h_FF of the start (+2) gets a whole-task search."""

    def focused(
        self,
        actions: Sequence[GroundAction],
        n: int,
        state: State,
        goal: Goal,
        guide: Goal,
        budget: Budget,
    ) -> Outcome:
        return _focused_search(actions, n, state, goal, guide, budget, self.stage_cap)

    def plan(self, problem: PlanningProblem, limits: Limits | None = None) -> PlanResult:
        budget = Budget(limits or Limits())
        task = _ground(self.name, problem)
        if isinstance(task, PlanResult):
            return task
        staged = self.staged(task, budget)
        goal = _task_goal(task)
        if staged.path is None and not staged.limit:
            # a dead end of the stages: search the whole task from the start
            staged = greedy(task.actions, len(task.atoms), task.init, goal, budget)
        if staged.path is None:
            return _finish(self.name, problem, task, staged, budget)
        path: tuple[int, ...] = staged.path
        relaxed = h_ff(RelaxedTask.of(task), task.init).value
        limit, seconds = budget.limits.max_iterations, budget.limits.max_seconds
        if len(path) > self.second_opinion * relaxed + 2 and budget.expanded < limit:
            # much longer than the relaxed plan: the agenda's order may have cost steps
            path = eliminate(task.actions, task.init, goal, path)
            # A* with h_FF over the whole task, bounded by expansions, may find a shorter plan
            cap = min(10 * len(path) + 100, limit - budget.expanded)
            local = Budget(Limits(cap, budget.limits.max_depth, seconds), budget.start)
            other = astar(task.actions, len(task.atoms), task.init, goal, local, h_ff)
            budget.expanded += local.expanded
            if other.path is not None:
                shorter = eliminate(task.actions, task.init, goal, other.path)
                if len(shorter) < len(path):
                    path = shorter
            if budget.expanded < limit:
                path = shortcut(task.actions, task.init, goal, path, self._window(task, budget))
        return _finish(self.name, problem, task, Outcome(path), budget)

    def _window(
        self, task: GroundTask, budget: Budget
    ) -> Callable[[State, frozenset[int], int], Sequence[int] | None]:
        """A* with h_FF to a window's target, bounded by ``window_cap`` expansions."""
        limits = budget.limits

        def search(state: State, target: frozenset[int], longest: int) -> Sequence[int] | None:
            cap = min(self.window_cap, limits.max_iterations - budget.expanded)
            if cap <= 0:
                return None
            local = Budget(Limits(cap, longest, limits.max_seconds), budget.start)
            found = astar(task.actions, len(task.atoms), state, (target,), local, h_ff)
            budget.expanded += local.expanded
            return found.path

        return search

    def staged(self, task: GroundTask, budget: Budget) -> Outcome:
        index = {id(a): i for i, a in enumerate(task.actions)}
        focus = Focus(task)
        n = len(task.atoms)
        stages: list[tuple[list[int], Goal]] = []
        achievers = [a for a in task.actions if set(a.add) & set(task.goal)]
        if len(task.goal) == 1 and len(achievers) == 1:
            agenda = list(achievers[0].pre)
            stages = [(agenda[: k + 1], (frozenset(agenda[: k + 1]),)) for k in range(len(agenda))]
        stages.append((list(task.goal), _task_goal(task)))
        state: State = task.init
        path: list[int] = []
        for goals, goal in stages:
            if holds(goal, state):
                continue
            # the heuristic aims at the goals still false; the test wants them all
            guide = tuple(frozenset(g for g in alt if g not in state) for alt in goal)
            outcome = Outcome(None)
            actions: Sequence[GroundAction] = ()
            for slack in self.slacks:
                actions = focus.actions(state, goals, slack)
                outcome = self.focused(actions, n, state, goal, guide, budget)
                if outcome.path is not None or outcome.limit:
                    break
            if outcome.path is None:
                return outcome
            succ = Successors(actions)
            for a in outcome.path:
                state = succ.apply(state, a)
                path.append(index[id(actions[a])])
        return Outcome(tuple(path))


def _focused_search(
    actions: Sequence[GroundAction],
    n: int,
    state: State,
    goal: Goal,
    guide: Goal,
    budget: Budget,
    cap: int,
) -> Outcome:
    """A* with LM-cut in a small focus (the stage's cheapest plan); GBFS if it grows large.

    Both search the focus alone, over the atoms its actions and the goals mention, numbered
    anew (``_project``): a state, a heuristic's arrays and a step then cost the size of the
    focus, not of the task (Cranfield-N: seven actions, not 7N).
    """
    actions, n, state, goal, guide = _project(actions, state, goal, guide)
    if len(actions) <= BLIND_ACTIONS:
        exact = uniform_cost(actions, state, goal, budget, BLIND_CAP)
        if exact is not None:
            return exact
    local = Budget(Limits(cap, budget.limits.max_depth, budget.limits.max_seconds), budget.start)
    outcome = astar(actions, n, state, goal, local, guide=guide)
    budget.expanded += local.expanded
    if outcome.limit and not budget.exceeded():
        return greedy(actions, n, state, goal, budget, guide)
    return outcome


def _project(
    actions: Sequence[GroundAction], state: State, goal: Goal, guide: Goal
) -> tuple[list[GroundAction], int, State, Goal, Goal]:
    """``actions``, ``state`` and the goals over the atoms the actions and goals mention only.

    No other atom is required, added or tested, so the projection has the same state space and
    the same plans (in the same action numbers); only ties may be broken in another order.
    """
    number: dict[int, int] = {}
    for a in actions:
        for q in a.pre:
            number.setdefault(q, len(number))
        for q in a.add:
            number.setdefault(q, len(number))
    for alternative in (*goal, *guide):
        for q in alternative:
            number.setdefault(q, len(number))
    deletes: dict[int, tuple[int, ...]] = {}  # actions share delete tuples (Move_Arm's)

    def deleted(d: tuple[int, ...]) -> tuple[int, ...]:
        hit = deletes.get(id(d))
        if hit is None:
            hit = deletes[id(d)] = tuple(number[q] for q in d if q in number)
        return hit

    local = [
        GroundAction(
            a.step,
            tuple(number[q] for q in a.pre),
            tuple(number[q] for q in a.add),
            deleted(a.delete),
            a.cost,
        )
        for a in actions
    ]

    def mapped(g: Goal) -> Goal:
        return tuple(frozenset(number[q] for q in alternative) for alternative in g)

    inside = frozenset(number[q] for q in state if q in number)
    return local, len(number), inside, mapped(goal), mapped(guide)


class OptimalPlanner:
    """A* with LM-cut: a plan of least total cost (operators, or expected time)."""

    name = "optimal"

    def __init__(self, heuristic: Heuristic = h_lmcut) -> None:
        self.heuristic = heuristic

    def plan(self, problem: PlanningProblem, limits: Limits | None = None) -> PlanResult:
        budget = Budget(limits or Limits(), planner=self.name)
        task = _ground(self.name, problem)
        if isinstance(task, PlanResult):
            return task
        goal = _task_goal(task)
        symmetry = find_symmetry(task.atoms, task.actions, task.init, goal)
        outcome = astar(
            task.actions, len(task.atoms), task.init, goal, budget, self.heuristic,
            symmetry=symmetry,
        )  # fmt: skip
        return _finish(self.name, problem, task, outcome, budget)
