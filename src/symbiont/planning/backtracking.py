"""The goal-stack Job Planner with the backtracking that 2.3.4 asks for.

The planner is outline A-C of 2.3 as ``goalstack`` runs it, made a depth-first search: where
the report makes a choice, every alternative is kept in a choice point, the report's own choice
first, and a dead end resumes the most recent choice point that has an alternative left.

Choice points, each tried in this order:

* the operator for a goal that is not true (B.2.c): every operator of 2.3.5, by highest PD,
  then PA, then file order (2.3.6);
* the binding that makes a goal true (B.1, 2.3.1): every world condition that matches it, in
  world order; and, when an operator is applied, each object of the type of a ``#Type``
  variable still free (2.2.4), in the order of the types input;
* the order of an operator's preconditions (B.2.e): first as written; another order only when
  2.3.4's case arises;
* 2.3.4's case itself -- the last precondition of an operator is true but an earlier one was
  undone while achieving the later ones (B.1.a.1.b). Two alternatives are opened: the undone
  preconditions are pushed again to be re-achieved before the operator is verified again
  (STRIPS does this), tried at once; and the operator's precondition choice point gets the
  order that achieves the undone preconditions after the others, tried when everything since
  has failed.

A dead end is anything the faithful planner stops at: an operator that cannot be instantiated,
a goal no operator achieves, a goal that recurs among its own ancestors (infinite regress), an
applied operator that did not make its goal true, a goal stack deeper than ``max_depth``.

2.3.4 asks that the planner "recognise previously attempted planning paths": every planning
state -- the world model and the goal stack, resolved under the bindings with variables renamed
canonically -- is remembered by its 64-bit hash, and a state met again is a dead end (it is
either an ancestor, a cycle, or was explored and failed). So the search always ends: with a
plan; with ``LIMIT`` at ``max_iterations`` goal-stack cycles or ``max_seconds``; or with
``NO_PLAN`` when every alternative is exhausted. Where the faithful planner solves a job, it
never meets a dead end, and this planner returns the very same plan.

Why the Sussman anomaly (examples/sussman) needs the re-achieving alternative: reordering alone
cannot solve it. The goal stack achieves each precondition completely before the next, and
with C on A, achieving On(A,B) first is undone by achieving On(B,C) (A must come off B), while
On(B,C) first is undone by achieving On(A,B) (B, now on C, must come off for C to come off A).
Pushing the undone On(A,B) again after On(B,C) succeeds: 10 block moves and the tower step. The
6-move optimum interleaves the two goals (C is moved off A for On(A,B) before On(B,C) is
achieved), which no order of a goal stack's goals produces -- the reason the report points to
NOAH's critics and MOLGEN's constraints.
"""

from __future__ import annotations

import copy
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from functools import partial

from symbiont.language.terms import Condition, Param, Variable, VarRef, Wildcard
from symbiont.planning.goalstack import _pattern_key, _Run
from symbiont.planning.problem import Limits, PlanningProblem, PlanResult, PlanStatus
from symbiont.planning.selection import Candidate, score
from symbiont.planning.steps import OperatorUse
from symbiont.planning.unify import resolve_condition
from symbiont.planning.world import matches, satisfy

Alternative = Callable[["_State"], str | None]
"""One branch of a choice point: changes the state, and returns why it is a dead end, or None."""


@dataclass(frozen=True, slots=True)
class _Push:
    """One pushing of an operator's preconditions: the order used and its choice point."""

    order: tuple[int, ...]
    """Indexes into the operator's preconditions, in the order they are achieved."""
    choice: _Choice | None


@dataclass(frozen=True, slots=True, eq=False)
class _Entry:
    """A goal on the stack, as in ``goalstack``; immutable, so states can share entries."""

    condition: Condition
    owner: OperatorUse | None
    parent: _Entry | None
    last: bool
    chosen: OperatorUse | None = None
    push: _Push | None = None


class _State(_Run):
    """The faithful planner's state (world model, bindings, plan, its 2.3.1/2.3.5/2.3.7
    steps) with a goal stack of immutable entries, so that it can be forked at a choice point."""

    stack: list[_Entry]

    def fork(self) -> _State:
        new = copy.copy(self)  # shares the problem, unifier, scope counter and rule cache
        new.world = self.world.copy()
        new.bindings = dict(self.bindings)
        new.steps = list(self.steps)
        new.stack = list(self.stack)
        return new


@dataclass(slots=True, eq=False)
class _Choice:
    """A choice point: the state before it, and the alternatives not yet tried."""

    snapshot: _State
    pending: deque[Alternative]
    orders: set[tuple[int, ...]] = field(default_factory=set)
    """For a precondition-order choice point: every order tried or pending."""


class BacktrackingPlanner:
    """Outline A-C of 2.3 as a depth-first search over its choices, with 2.3.4's backtracking."""

    name = "backtrack"

    def plan(self, problem: PlanningProblem, limits: Limits | None = None) -> PlanResult:
        return _Search(problem, limits or Limits()).run()


class _Search:
    def __init__(self, problem: PlanningProblem, limits: Limits) -> None:
        self.problem = problem
        self.limits = limits
        self.choices: list[_Choice] = []
        self.seen: set[int] = set()
        self.dead_ends = 0
        self.first_dead_end = ""
        self.too_deep = False
        self.iterations = 0

    def run(self) -> PlanResult:
        limits = self.limits
        state: _State | None = _State(self.problem, limits)
        assert state is not None
        state.stack = [_Entry(state.goal, None, None, True)]
        root = state.goal
        deadline = None if limits.max_seconds is None else time.monotonic() + limits.max_seconds
        while True:
            if self.iterations >= limits.max_iterations:
                return self.give_up(
                    state, root, f"gave up after {limits.max_iterations} goal-stack cycles"
                )
            if deadline is not None and time.monotonic() >= deadline:
                return self.give_up(
                    state,
                    root,
                    f"gave up after {limits.max_seconds:g} seconds"
                    f" ({self.iterations} goal-stack cycles)",
                )
            self.iterations += 1
            if state is None:  # backtrack: the next alternative of the latest choice point
                if not self.choices:
                    return self.exhausted(root)
                choice = self.choices[-1]
                if not choice.pending:
                    self.choices.pop()
                    continue
                state = choice.snapshot.fork()
                state = self.attempt(state, choice.pending.popleft()(state))
                continue
            if not state.stack:
                goal = resolve_condition(state.goal, state.bindings)
                return self.result(PlanStatus.SOLVED, goal, state)
            key = _state_key(state)
            if key in self.seen:
                state = self.attempt(state, "a planning state was met again (2.3.4: cycling)")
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

    def branch(self, state: _State, alternatives: list[Alternative]) -> str | None:
        """Open a choice point and take its first alternative."""
        if len(alternatives) > 1:
            self.choices.append(_Choice(state.fork(), deque(alternatives[1:])))
        return alternatives[0](state)

    # One goal-stack cycle (2.3, B)

    def cycle(self, s: _State) -> str | None:
        entry = s.stack[-1]
        c = entry.condition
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
        owner = entry.owner
        if owner is None or not entry.last:  # B.1.b
            s.stack.pop()
            return None
        for p in owner.preconditions:  # B.1.a.1
            if not s.holds(p):
                return self.undone(s, entry, owner)
        return self.apply(owner, True, s)

    def undone(self, s: _State, entry: _Entry, owner: OperatorUse) -> str | None:
        """2.3.4: preconditions of ``owner`` met earlier became false while achieving the rest."""
        pre = owner.preconditions
        push = entry.push
        order = push.order if push is not None else tuple(range(len(pre)))
        false = [i for i in order if satisfy(s.world, pre[i], s.unifier, s.bindings) is None]
        if push is not None and push.choice is not None:  # achieve the undone ones last
            later = tuple(i for i in order if i not in false) + tuple(false)
            choice = push.choice
            if later not in choice.orders:
                choice.orders.add(later)
                choice.pending.append(partial(self.push, owner, later, choice))
        s.stack.pop()  # re-achieve the undone ones, then verify the operator again
        s.stack.append(_Entry(entry.condition, owner, entry.parent, True, push=push))
        for i in reversed(false):
            condition = resolve_condition(pre[i], s.bindings)
            s.stack.append(_Entry(condition, owner, entry.parent, False, push=push))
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
        chain = _recurrence(s, entry)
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
            keys = {}
            for c in candidates:
                m = score(c, s.world, s.unifier, s.bindings, s.problem.difficulties)
                keys[id(c)] = (-m.percent_difficult, -m.percent_achieved)
            candidates.sort(key=lambda c: keys[id(c)])
        return self.branch(s, [partial(self.choose, c) for c in candidates])

    def choose(self, candidate: Candidate, s: _State) -> str | None:
        """B.2.d-e: instantiate the operator to the goal and push its preconditions."""
        s.bindings.update(candidate.bindings)
        use = candidate.use
        s.stack[-1] = replace(s.stack[-1], chosen=use)
        n = len(use.preconditions)
        if not n:  # applied at once, as by goalstack
            return self.apply(use, False, s)
        order = tuple(range(n))
        choice = None
        if n > 1:  # its alternatives come from 2.3.4's case, as it arises
            choice = _Choice(s.fork(), deque(), {order})
            self.choices.append(choice)
        return self.push(use, order, choice, s)

    def push(
        self, use: OperatorUse, order: tuple[int, ...], choice: _Choice | None, s: _State
    ) -> str | None:
        """B.2.e: push the preconditions, the first of ``order`` on top."""
        goal = s.stack[-1]
        push = _Push(order, choice)
        pre = use.preconditions
        last = len(order) - 1
        for k in range(last, -1, -1):
            condition = resolve_condition(pre[order[k]], s.bindings)
            s.stack.append(_Entry(condition, use, goal, k == last, push=push))
        return None

    # Results

    def result(
        self, status: PlanStatus, goal: Condition, s: _State | None, reason: str = ""
    ) -> PlanResult:
        steps = tuple(s.steps) if s is not None else ()
        return PlanResult(status, BacktrackingPlanner.name, goal, steps, reason, self.iterations)

    def give_up(self, s: _State | None, root: Condition, why: str) -> PlanResult:
        reason = f"{why} ({self.dead_ends} dead ends backtracked from) without a plan for {root}"
        return self.result(PlanStatus.LIMIT, root, s, reason)

    def exhausted(self, root: Condition) -> PlanResult:
        tried = (
            f"after {self.iterations} goal-stack cycles and {self.dead_ends} dead ends;"
            f" the first: {self.first_dead_end}"
        )
        if self.too_deep:
            reason = (
                f"no plan for {root} was found where the goal stack stays within"
                f" {self.limits.max_depth} goals (Limits.max_depth), {tried}"
            )
            return self.result(PlanStatus.LIMIT, root, None, reason)
        reason = f"no plan achieves {root}: every alternative was tried (2.3.4), {tried}"
        return self.result(PlanStatus.NO_PLAN, root, None, reason)


def _free_typed(use: OperatorUse, s: _State) -> Variable | None:
    """The first ``#Type`` variable of ``use`` left free, in the order ``instantiate`` meets it."""
    for c in (use.header, *use.preconditions, *use.add_list, *use.delete_list):
        for a in resolve_condition(c, s.bindings).args:
            if type(a) is VarRef and a.variable.type is not None:
                return a.variable
    return None


def _recurrence(s: _State, entry: _Entry) -> str:
    """The chain of ancestors if ``entry``'s goal is one of them, else '' (as ``goalstack``)."""
    goal = resolve_condition(entry.condition, s.bindings)
    chain = [entry]
    e = entry.parent
    while e is not None:
        chain.append(e)
        c = e.condition
        if c.name == goal.name and len(c.args) == len(goal.args):
            if _pattern_key(resolve_condition(c, s.bindings)) == _pattern_key(goal):
                return " <- ".join(s.show(x.condition) for x in chain)
        e = e.parent
    return ""


def _state_key(s: _State) -> int:
    """A hash of the planning state: world model and goal stack, variables renamed canonically.

    Each entry contributes its resolved goal, whether it is the last precondition, whether an
    operator was chosen for it, its operator use (resolved) and where its parent is.
    """
    names: dict[Variable, int] = {}
    bindings = s.bindings

    def canon(c: Condition) -> object:
        c = resolve_condition(c, bindings)
        if all(type(a) is str or a is Wildcard.ANY for a in c.args):
            return c
        args = tuple(
            (names.setdefault(a.variable, len(names)), a.variable.type, a.suffix)
            if type(a) is VarRef
            else a
            for a in c.args
        )
        return (c.name, args)

    uses: dict[int, object] = {}
    position: dict[int, int] = {}
    entries = []
    for i, e in enumerate(s.stack):
        position[id(e)] = i
        owner = e.owner
        use_key = None
        if owner is not None:
            use_key = uses.get(id(owner))
            if use_key is None:
                lists = (owner.header, *owner.preconditions, *owner.add_list, *owner.delete_list)
                use_key = uses[id(owner)] = (owner.operator.index, tuple(map(canon, lists)))
        parent = -1 if e.parent is None else position.get(id(e.parent), -2)
        entries.append((canon(e.condition), e.last, e.chosen is not None, use_key, parent))
    return hash((s.world.snapshot(), tuple(entries)))
