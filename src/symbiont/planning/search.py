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

The search engines (``greedy``, ``astar``, ``uniform_cost``, the ``Budget``) are in
``planning.best_first``. Both stop at ``Limits.max_iterations`` expansions or
``Limits.max_seconds`` with a reason. Plans
are ``PlanStep``s, so the EMT and the task tree are built as for the goal-stack planner.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

from symbiont.planning.best_first import (
    BLIND_ACTIONS,
    BLIND_CAP,
    Budget,
    Heuristic,
    Outcome,
    State,
    Successors,
    astar,
    greedy,
    holds,
    uniform_cost,
)
from symbiont.planning.grounding import (
    OUTSIDE,
    GroundAction,
    GroundingError,
    GroundTask,
    ground,
)
from symbiont.planning.heuristics import Goal, RelaxedTask, h_ff, h_lmcut
from symbiont.planning.problem import (
    Limits,
    PlanningProblem,
    PlanResult,
    PlanStatus,
)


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
        # the task's achievers of each atom, in action order (its goal atom's come last)
        self.achievers: list[list[int]] = self.relaxed.adders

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
        focus = Focus(task)
        staged = self.staged(task, budget, focus)
        goal = _task_goal(task)
        if staged.path is None and not staged.limit:
            # a dead end of the stages: search the whole task from the start
            staged = greedy(task.actions, len(task.atoms), task.init, goal, budget)
        if staged.path is None:
            return _finish(self.name, problem, task, staged, budget)
        path: tuple[int, ...] = staged.path
        relaxed = h_ff(focus.relaxed, task.init).value  # the whole task's, as the focus's
        limit, seconds = budget.limits.max_iterations, budget.limits.max_seconds
        if len(path) > self.second_opinion * relaxed + 2 and budget.expanded < limit:
            # much longer than the relaxed plan: the agenda's order may have cost steps
            from symbiont.planning.improve import eliminate, shortcut  # only then (start-up)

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

    def staged(self, task: GroundTask, budget: Budget, focus: Focus | None = None) -> Outcome:
        index = {id(a): i for i, a in enumerate(task.actions)}
        focus = focus or Focus(task)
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
        from symbiont.planning.symmetry import find as find_symmetry  # optimal's alone

        symmetry = find_symmetry(task.atoms, task.actions, task.init, goal)
        outcome = astar(
            task.actions, len(task.atoms), task.init, goal, budget, self.heuristic,
            symmetry=symmetry,
        )  # fmt: skip
        return _finish(self.name, problem, task, outcome, budget)
