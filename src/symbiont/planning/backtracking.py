"""The goal-stack Job Planner with the backtracking that 2.3.4 asks for.

Outline A-C of 2.3, run as ``goalstack`` runs it, made a depth-first search: at each choice the
report makes, every alternative is kept in a choice point, the report's own choice first, and a
dead end resumes the latest choice point that has an alternative left. The choice points, each
tried in this order:

* the operator for a goal that is not true (B.2.c): every operator of 2.3.5, by highest PD,
  then PA, then file order (2.3.6);
* the binding that makes a goal true (B.1, 2.3.1): every world condition that matches it, in
  world order; and, when an operator is applied, each object of the type of a ``#Type``
  variable still free (2.2.4), in the order of the types input;
* the order of an operator's preconditions (B.2.e): as written, and other orders only as
  2.3.4's case gives them;
* 2.3.4's case itself -- the operator's last precondition is true but one met earlier was
  undone while achieving the others (B.1.a.1.b). At once, the undone preconditions are pushed
  again, to be re-achieved before the operator is verified again (as STRIPS does); and the
  operator's precondition-order choice point is given the order that achieves the undone ones
  after the others, tried when everything since has failed.

A dead end is anything the faithful planner stops at: an operator that cannot be instantiated,
a goal no operator achieves, a goal recurring among its own ancestors (infinite regress), an
applied operator that did not make its goal true, a goal stack deeper than ``max_depth``.

2.3.4 asks the planner to "recognize previously attempted planning paths": each planning state
-- the world model and the goal stack, resolved under the bindings, variables numbered in order
of appearance -- is remembered by its 64-bit hash, and a state met again is a dead end (an
ancestor, so a cycle, or explored and failed). So the search always ends: with a plan; with
``LIMIT`` at ``max_iterations`` goal-stack cycles or ``max_seconds``; or with ``NO_PLAN`` when
every alternative has been tried -- "no plan found", never "unsolvable": a goal stack achieves
one goal at a time, so a plan that must interleave goals is beyond it (issue 9). Where the
faithful planner solves a job it meets no dead end, and this planner returns the very same plan.

The Sussman anomaly (examples/sussman) is why re-achieving is needed; reordering alone cannot
solve it. A goal stack achieves each precondition completely before the next. With C on A,
achieving On(A,B) first is undone by achieving On(B,C) (A must come off B), and On(B,C) first
is undone by achieving On(A,B) (B, now on C, must come off for C to come off A). Pushing the
undone On(A,B) again after On(B,C) works: 10 block moves and the tower step. The 6-move optimum
interleaves the goals -- C is moved off A, towards On(A,B), before On(B,C) is achieved -- which
no order of a goal stack's goals gives: the report's pointer to NOAH's critics and MOLGEN's
constraint posting.
"""

from __future__ import annotations

import copy
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import partial

from symbiont.language.terms import Condition, Param, Variable, VarRef, Wildcard
from symbiont.planning.goalstack import PlanningState
from symbiont.planning.problem import Limits, PlanningProblem, PlanResult, PlanStatus
from symbiont.planning.selection import Candidate, score
from symbiont.planning.steps import OperatorUse, PlanStep, deleted_by
from symbiont.planning.unify import resolve_condition
from symbiont.planning.world import WorldModel, matches, satisfy

Alternative = Callable[["_State"], str | None]
"""One branch of a choice point: it changes the state and returns why it is a dead end, or None."""


@dataclass(frozen=True, slots=True)
class _Push:
    """One pushing of an operator's preconditions: the order used and its choice point."""

    use: OperatorUse
    order: tuple[int, ...]
    """Indexes into the operator's preconditions, in the order they are achieved."""
    choice: _Choice | None
    use_key: int | None
    """The hash of the operator use if it has no variables (so it never changes), else None."""


@dataclass(frozen=True, slots=True, eq=False)
class _Entry:
    """A goal on the stack, as in ``goalstack``; immutable, so that states can share entries.

    The stack below an entry never changes while the entry is on it, so ``prefix``, the hash of
    the stack up to and including this entry, is computed once if none of it has variables.
    """

    condition: Condition
    push: _Push | None
    """The pushing that made this a precondition of an operator; None for the job's goal."""
    parent: _Entry | None
    last: bool
    depth: int
    """The entry's position in the stack."""
    chosen: OperatorUse | None = None
    prefix: int | None = None

    @property
    def owner(self) -> OperatorUse | None:
        return None if self.push is None else self.push.use


def _entry(
    stack: list[_Entry],
    condition: Condition,
    push: _Push | None,
    parent: _Entry | None,
    last: bool,
    chosen: OperatorUse | None = None,
) -> _Entry:
    """The entry that goes on top of ``stack``."""
    below = stack[-1].prefix if stack else 0
    use_key = None if push is None else push.use_key
    prefix = None
    if below is not None and _is_fixed(condition) and (push is None or use_key is not None):
        where = -1 if parent is None else parent.depth
        prefix = hash((below, condition, last, chosen is not None, use_key, where))
    return _Entry(condition, push, parent, last, len(stack), chosen, prefix)


class _State(PlanningState):
    """The faithful planner's state -- world model, bindings, plan, and its 2.3.1, 2.3.2,
    2.3.5 and 2.3.7 steps -- with a goal stack of immutable entries and the world model's hash."""

    def __init__(self, problem: PlanningProblem) -> None:
        super().__init__(problem)
        self.stack: list[_Entry] = []
        self.stack.append(_entry(self.stack, self.goal, None, None, True))
        self.world_hash = 0
        """The XOR of the hashes of the world's conditions, kept as they are added and deleted."""
        for c in self.world:
            self.world_hash ^= hash(c)

    def change_world(self, step: PlanStep) -> None:
        """2.3.2 as ``goalstack`` applies it, keeping the world's hash."""
        world = self.world
        for d in step.delete_list:  # the DELETE list first, as apply_step does
            for c in deleted_by(d, world):
                world.remove(c)
                self.world_hash ^= hash(c)
        for a in step.add_list:
            if world.add(a):
                self.world_hash ^= hash(a)


@dataclass(frozen=True, slots=True)
class _Snapshot:
    """A state kept at a choice point. The world model is kept as its conditions, in order,
    and is built again only when the state is resumed."""

    base: _State
    world: tuple[Condition, ...]
    world_hash: int
    bindings: dict[Variable, Param]
    steps: tuple[PlanStep, ...]
    stack: tuple[_Entry, ...]

    @classmethod
    def of(cls, s: _State) -> _Snapshot:
        return cls(
            s, tuple(s.world), s.world_hash, dict(s.bindings), tuple(s.steps), tuple(s.stack)
        )

    def resume(self) -> _State:
        s = copy.copy(self.base)  # shares the problem, unifier, scope counter and rule cache
        s.world = WorldModel(self.world)
        s.world_hash = self.world_hash
        s.bindings = dict(self.bindings)
        s.steps = list(self.steps)
        s.stack = list(self.stack)
        return s


@dataclass(slots=True, eq=False)
class _Choice:
    """A choice point: the state before it, and the alternatives not yet tried."""

    snapshot: _Snapshot
    pending: deque[Alternative]
    orders: set[tuple[int, ...]] = field(default_factory=set)
    """For a precondition-order choice point: every order tried or pending."""


class BacktrackingPlanner:
    """Outline A-C of 2.3 as a depth-first search over its choices, with 2.3.4's backtracking."""

    name = "backtrack"

    def plan(self, problem: PlanningProblem, limits: Limits | None = None) -> PlanResult:
        return _Search(problem, limits or Limits()).run()


class _Search:
    """One planning run: the choice points, the states seen, and what the dead ends were."""

    def __init__(self, problem: PlanningProblem, limits: Limits) -> None:
        self.problem = problem
        self.limits = limits
        self.choices: list[_Choice] = []
        self.seen: set[int] = set()
        self.iterations = 0
        self.dead_ends = 0
        self.first_dead_end = ""
        self.too_deep = False

    def run(self) -> PlanResult:
        limits = self.limits
        root = self.problem.goal
        deadline = None if limits.max_seconds is None else time.monotonic() + limits.max_seconds
        state: _State | None = _State(self.problem)
        while True:
            if self.iterations >= limits.max_iterations:
                why = f"gave up after {limits.max_iterations} goal-stack cycles"
                return self.give_up(state, root, why)
            if deadline is not None and time.monotonic() >= deadline:
                why = (
                    f"gave up after {limits.max_seconds:g} s ({self.iterations} goal-stack cycles)"
                )
                return self.give_up(state, root, why)
            if state is None:  # backtrack: the next alternative of the latest choice point
                if not self.choices:
                    return self.exhausted(root)
                choice = self.choices[-1]
                if not choice.pending:
                    self.choices.pop()
                    continue
                self.iterations += 1
                state = choice.snapshot.resume()
                state = self.attempt(state, choice.pending.popleft()(state))
                continue
            if not state.stack:
                goal = resolve_condition(state.goal, state.bindings)
                return PlanResult(
                    PlanStatus.SOLVED,
                    BacktrackingPlanner.name,
                    goal,
                    tuple(state.steps),
                    iterations=self.iterations,
                )
            self.iterations += 1
            key = _state_key(state)
            if key in self.seen:
                state = self.attempt(
                    state, "the world model and goal stack are as before: cycling (2.3.4)"
                )
                continue
            self.seen.add(key)
            state = self.attempt(state, self.cycle(state))

    def attempt(self, state: _State, dead_end: str | None) -> _State | None:
        """The state, or None (backtrack) if it is a dead end."""
        if dead_end is None:
            return state
        self.dead_ends += 1
        if not self.first_dead_end:
            self.first_dead_end = f"step {len(state.steps) + 1}: {dead_end}"
        return None

    def branch(self, s: _State, alternatives: list[Alternative]) -> str | None:
        """Open a choice point and take its first alternative."""
        if len(alternatives) > 1:
            self.choices.append(_Choice(_Snapshot.of(s), deque(alternatives[1:])))
        return alternatives[0](s)

    def cycle(self, s: _State) -> str | None:
        c = s.stack[-1].condition
        if c in s.world:
            return self.true(s)
        options = list(matches(s.world, c, s.unifier, s.bindings))  # 2.3.1, in world order
        if options:
            return self.branch(s, [partial(self.bind_true, o) for o in options])
        return self.expand(s)

    def bind_true(self, extra: dict[Variable, Param], s: _State) -> str | None:
        s.bindings.update(extra)
        return self.true(s)

    def true(self, s: _State) -> str | None:
        """B.1: the top goal is true."""
        entry = s.stack[-1]
        push = entry.push
        if push is None or not entry.last:  # B.1.b
            s.stack.pop()
            return None
        for p in push.use.preconditions:  # B.1.a.1
            if not s.holds(p):
                return self.undone(s, entry, push)
        return self.apply(push.use, True, s)

    def undone(self, s: _State, entry: _Entry, push: _Push) -> str | None:
        """2.3.4: preconditions met earlier became false while the rest were achieved."""
        pre = push.use.preconditions
        false = [i for i in push.order if satisfy(s.world, pre[i], s.unifier, s.bindings) is None]
        choice = push.choice
        if choice is not None:  # later: the undone ones achieved after the others
            later = tuple(i for i in push.order if i not in false) + tuple(false)
            if later not in choice.orders:
                choice.orders.add(later)
                choice.pending.append(partial(self.push, push.use, later, choice))
        stack = s.stack  # now: re-achieve the undone ones, then verify the operator again
        stack.pop()
        stack.append(_entry(stack, entry.condition, push, entry.parent, True))
        for i in reversed(false):
            condition = resolve_condition(pre[i], s.bindings)
            stack.append(_entry(stack, condition, push, entry.parent, False))
        return None

    def apply(self, use: OperatorUse, pop: bool, s: _State) -> str | None:
        """Apply an operator; a ``#Type`` variable still free is a choice of object (2.2.4)."""
        free = _free_typed(use, s)
        if free is not None:
            objects = s.problem.types.objects_of.get(free.type or "", ())
            if objects:
                return self.branch(
                    s, [partial(self.bind_object, free, o, use, pop) for o in objects]
                )
        failure = s.apply(use)
        if failure is None and pop:
            s.stack.pop()
        return failure

    def bind_object(
        self, v: Variable, obj: str, use: OperatorUse, pop: bool, s: _State
    ) -> str | None:
        s.bindings[v] = obj
        return self.apply(use, pop, s)

    def expand(self, s: _State) -> str | None:
        """B.2: the top goal is not true."""
        entry = s.stack[-1]
        goal = s.show(entry.condition)
        if entry.chosen is not None:
            return f"{s.header(entry.chosen)} was applied to achieve {goal}, but {goal} is not true"
        chain = s.recurrence(entry)
        if chain:
            return f"the goal {goal} recurs on its own goal stack ({chain})"
        if len(s.stack) > self.limits.max_depth:
            self.too_deep = True
            return f"the goal stack is deeper than {self.limits.max_depth} at {goal}"
        candidates = s.candidates(entry.condition)  # B.2.a
        if not candidates:  # B.2.b
            needed = f" (a precondition of {s.header(entry.owner)})" if entry.owner else ""
            return f"no operator has an ADD LIST condition matching the goal {goal}{needed}"
        if len(candidates) > 1:  # B.2.c, 2.3.6: highest PD, then PA, then file order
            rank: dict[int, tuple[float, float]] = {}
            for c in candidates:
                m = score(c, s.world, s.unifier, s.bindings, s.problem.difficulties)
                rank[id(c)] = (-m.percent_difficult, -m.percent_achieved)
            candidates.sort(key=lambda c: rank[id(c)])  # stable: file order breaks ties
        return self.branch(s, [partial(self.choose, c) for c in candidates])

    def choose(self, candidate: Candidate, s: _State) -> str | None:
        """B.2.d-e: instantiate the operator to the goal and push its preconditions."""
        s.bindings.update(candidate.bindings)
        use = candidate.use
        stack = s.stack
        top = stack.pop()
        stack.append(_entry(stack, top.condition, top.push, top.parent, top.last, use))
        n = len(use.preconditions)
        if not n:  # applied at once, as by goalstack
            return self.apply(use, False, s)
        order = tuple(range(n))
        choice = None
        if n > 1:  # other orders are added by 2.3.4's case, as it arises
            choice = _Choice(_Snapshot.of(s), deque(), {order})
            self.choices.append(choice)
        return self.push(use, order, choice, s)

    def push(
        self, use: OperatorUse, order: tuple[int, ...], choice: _Choice | None, s: _State
    ) -> str | None:
        """B.2.e: push the preconditions in ``order``, its first on top."""
        stack = s.stack
        goal = stack[-1]
        lists = (use.header, *use.preconditions, *use.add_list, *use.delete_list)
        use_key = hash((use.operator.index, lists)) if all(map(_is_fixed, lists)) else None
        push = _Push(use, order, choice, use_key)
        pre = use.preconditions
        last = len(order) - 1
        for k in range(last, -1, -1):
            condition = resolve_condition(pre[order[k]], s.bindings)
            stack.append(_entry(stack, condition, push, goal, k == last))
        return None

    def give_up(self, s: _State | None, root: Condition, why: str) -> PlanResult:
        reason = f"{why} and {_dead_ends(self.dead_ends)}, without a plan for {root}"
        steps = tuple(s.steps) if s is not None else ()
        return PlanResult(
            PlanStatus.LIMIT, BacktrackingPlanner.name, root, steps, reason, self.iterations
        )

    def exhausted(self, root: Condition) -> PlanResult:
        tried = (
            f"after {self.iterations} goal-stack cycles and {_dead_ends(self.dead_ends)};"
            f" the first: {self.first_dead_end}"
        )
        status = PlanStatus.NO_PLAN
        # not a proof: a goal stack cannot choose a free * variable (2.3) nor interleave goals
        reason = (
            f"no plan found for {root}: every alternative of the goal stack was tried (2.3.4)"
            f" {tried}; the goal stack is incomplete (2.3), so a plan may still exist"
            " (--planner search)"
        )
        if self.too_deep:
            status = PlanStatus.LIMIT
            reason = (
                f"no plan for {root} keeps the goal stack within {self.limits.max_depth} goals"
                f" (Limits.max_depth) {tried}"
            )
        return PlanResult(status, BacktrackingPlanner.name, root, (), reason, self.iterations)


def _is_fixed(c: Condition) -> bool:
    """True when no parameter of ``c`` is a variable."""
    return all(type(a) is str or a is Wildcard.ANY for a in c.args)


def _free_typed(use: OperatorUse, s: _State) -> Variable | None:
    """The first ``#Type`` variable of ``use`` left free, in the order ``instantiate`` meets it."""
    for c in (use.header, *use.preconditions, *use.add_list, *use.delete_list):
        for a in resolve_condition(c, s.bindings).args:
            if type(a) is VarRef and a.variable.type is not None:
                return a.variable
    return None


def _state_key(s: _State) -> int:
    """The hash of a planning state: the world model and the goal stack, resolved.

    Each entry counts with its goal, whether it is its operator's last precondition, whether
    an operator was chosen for it, its operator use and where its parent is. Variables are
    numbered in order of appearance, so states that differ only in the names that renaming
    apart gave them (2.3.7) are one. Below the topmost entry with a ``prefix``, nothing has
    to be looked at again.
    """
    stack = s.stack
    j = len(stack)
    while j and stack[j - 1].prefix is None:
        j -= 1
    names: dict[Variable, int] = {}
    bindings = s.bindings

    def canon(c: Condition) -> object:
        c = resolve_condition(c, bindings)
        if _is_fixed(c):
            return c
        args = tuple(
            (names.setdefault(a.variable, len(names)), a.variable.type, a.suffix)
            if type(a) is VarRef
            else a
            for a in c.args
        )
        return (c.name, args)

    uses: dict[int, object] = {}
    entries: list[object] = [s.world_hash, stack[j - 1].prefix if j else 0]
    for e in stack[j:]:
        push = e.push
        use_key: object = None
        if push is not None:
            use_key = push.use_key
            if use_key is None:
                use_key = uses.get(id(push.use))
                if use_key is None:
                    u = push.use
                    lists = (u.header, *u.preconditions, *u.add_list, *u.delete_list)
                    use_key = uses[id(u)] = (u.operator.index, tuple(map(canon, lists)))
        where = -1 if e.parent is None else e.parent.depth
        entries.append((canon(e.condition), e.last, e.chosen is not None, use_key, where))
    return hash(tuple(entries))


def _dead_ends(n: int) -> str:
    return f"{n} dead end" if n == 1 else f"{n} dead ends"
