"""The report's goal-stack Job Planner (2.3, outline A-C), faithfully.

A. Push the goal onto an empty goal stack.
B. While the stack is not empty, look at the top goal:

   1. If it is true in the planning world model (2.3.1, binding its variables):
      a. if it is the last precondition needed for an operator, verify the operator's other
         preconditions are still true; if so apply its DELETE and ADD lists (2.3.2), add it
         to the plan and pop the goal; if not, backtracking would be needed (2.3.4);
      b. otherwise pop it.
   2. Otherwise find the operators whose ADD list matches it (2.3.5); none: backtracking
      would be needed; more than one: select the best by PD, then PA, then file order
      (2.3.6); instantiate it to the goal (2.3.7) and push its preconditions, the first
      precondition on top. An operator with no preconditions is applied at once.

C. The plan goes to the EMT builder and the task tree (2.3.3, 2.3.8).

The report does not backtrack ("A backtracking technique has not been implemented"); where
it would have to, this planner stops with ``PlanStatus.NEEDS_BACKTRACKING`` and a reason that
names the goal, the operator and the step. It always terminates: a goal that is not true
and recurs among its own ancestors on the stack (infinite regress) stops it, an operator that
was applied but did not make its goal true stops it, and ``Limits`` bound the rest.
"""

from __future__ import annotations

import itertools
import time

from symbiont.language.terms import Condition, Operator, Param, Variable, VarRef
from symbiont.planning.problem import Limits, PlanningProblem, PlanResult, PlanStatus
from symbiont.planning.selection import Candidate, select_best
from symbiont.planning.steps import (
    OperatorUse,
    PlanStep,
    UninstantiableError,
    apply_step,
    instantiate,
    substitute,
    use_of,
)
from symbiont.planning.unify import Unifier, resolve, resolve_condition
from symbiont.planning.world import WorldModel, satisfy

TYPE_CHECKING = False  # not typing's: ``symbiont plan`` does not import typing (issue 9)
if TYPE_CHECKING:
    from typing import Protocol

    class GoalEntry(Protocol):
        """What ``PlanningState.recurrence`` reads of a goal-stack entry, of either goal stack."""

        @property
        def condition(self) -> Condition: ...

        @property
        def parent(self) -> GoalEntry | None:
            """The goal whose operator this goal is a precondition of; None for the job's
            goal."""
            ...


class _Entry:
    """A goal on the stack: a condition, the operator it is a precondition of, if any.

    ``parent`` is the goal that operator was chosen for; following parents gives the goal's
    ancestors. Nothing points back down, so finished entries are freed at once. ``chosen`` is
    the operator chosen to achieve this goal, once the goal has been expanded. (A plain class,
    not a dataclass: ``symbiont plan`` does not import ``dataclasses``, issue 9.)
    """

    __slots__ = ("condition", "owner", "parent", "last", "chosen")

    def __init__(
        self,
        condition: Condition,
        owner: OperatorUse | None,
        parent: _Entry | None,
        last: bool,
        chosen: OperatorUse | None = None,
    ) -> None:
        self.condition = condition
        self.owner = owner
        self.parent = parent
        self.last = last
        self.chosen = chosen


def _pattern_key(c: Condition) -> tuple[object, ...]:
    """The condition up to a renaming of its unbound variables (a variant): ``At(*from)`` and
    ``At(*to)``, both unbound, are one goal. A goal that recurs only with fresh variables
    (``At_robby(*to)`` <- ``Move(*from,*to)`` <- ``At_robby(*from)`` <- ...) is an infinite
    regress too (2.3.4); comparing the written names missed it, and the stack grew for
    ever, each cycle walking all of it (issue 15)."""
    numbers: dict[object, int] = {}
    key: list[object] = [c.name]
    for a in c.args:
        if isinstance(a, VarRef):
            key.append((numbers.setdefault(a.variable, len(numbers)), a.suffix))
        else:
            key.append(str(a))
    return tuple(key)


class GoalStackPlanner:
    """Outline A-C of 2.3, with PD/PA rule selection (2.3.6) and no backtracking."""

    name = "goalstack"

    def plan(self, problem: PlanningProblem, limits: Limits | None = None) -> PlanResult:
        return _Run(problem, limits or Limits()).run()


class PlanningState:
    """What a goal-stack planner works on besides its goal stack, and the steps of 2.3 on it.

    The planning world model (the job's state), the bindings of variables, the plan so far and
    the job's goal with its variables renamed to a scope of their own (-1), apart from the
    rules' (0) and each operator use's (1, 2, ...; 2.3.7). Its steps: whether a goal is true,
    binding its variables (2.3.1); applying an operator (2.3.2); the operators that match a
    goal (2.3.5), instantiated to it (2.3.7); a goal recurring among its ancestors (2.3.4).
    ``goalstack`` runs one; ``backtrack`` adds an immutable goal stack and copies the state at
    its choice points.
    """

    def __init__(self, problem: PlanningProblem) -> None:
        self.problem = problem
        self.unifier = Unifier(problem.types)
        self.world = WorldModel(problem.state)
        self.bindings: dict[Variable, Param] = {}
        self.steps: list[PlanStep] = []
        self.scopes = itertools.count(1)
        self.variables: dict[int, tuple[Variable, ...]] = {}
        own = {
            v: VarRef(Variable(v.name, v.type, -1, v.spelling)) for v in problem.goal.variables()
        }
        self.goal = substitute(problem.goal, own)

    def show(self, c: Condition) -> str:
        return str(resolve_condition(c, self.bindings))

    def header(self, use: OperatorUse) -> str:
        return self.show(use.header)

    def holds(self, c: Condition) -> bool:
        if c in self.world:
            return True
        extra = satisfy(self.world, c, self.unifier, self.bindings)
        if extra is None:
            return False
        self.bindings.update(extra)
        return True

    def apply(self, use: OperatorUse) -> str | None:
        """Apply an operator to the world model and the plan; a reason if it cannot be."""
        try:
            step, chosen = instantiate(use, self.bindings, self.problem.types)
        except UninstantiableError as e:
            return f"cannot apply {e.operator}: {e}"
        self.bindings.update(chosen)
        self.change_world(step)
        self.steps.append(step)
        return None

    def change_world(self, step: PlanStep) -> None:
        """2.3.2: the step's DELETE list, then its ADD list, applied to the world model."""
        apply_step(step, self.world)

    def candidates(self, goal: Condition) -> list[Candidate]:
        """2.3.5: each operator with an ADD LIST condition matching ``goal``, in file order.

        The goal never holds a rule's own variables (uses are renamed apart), so it is
        unified with the rule's ADD condition as written; what that binds in the rule is
        substituted into every list of the rule at once (2.3.7), and the rule's remaining
        variables are renamed to a fresh scope for this use.
        """
        out: list[Candidate] = []
        seen: set[int] = set()
        resolved = resolve_condition(goal, self.bindings)
        for operator, add in self.problem.rules.by_added_name.get(goal.name, ()):
            if operator.index in seen or len(add.args) != len(goal.args):
                continue
            extra = self.unifier.unify(resolved, add, self.bindings)
            if extra is None:
                continue
            seen.add(operator.index)
            out.append(self.candidate(operator, extra))
        return out

    def candidate(self, operator: Operator, extra: dict[Variable, Param]) -> Candidate:
        variables = self.variables.get(operator.index)
        if variables is None:
            variables = self.variables[operator.index] = operator.variables()
        if all(type(extra.get(v)) is str for v in variables):  # the goal instantiates it all
            return Candidate(use_of(operator, extra), {})
        fresh: dict[Variable, Param] = {}
        scope = 0

        def final(p: Param) -> Param:
            """Follow ``extra``; a rule variable left free becomes this use's own."""
            nonlocal scope
            p = resolve(p, {}, extra)
            if type(p) is VarRef and p.variable.scope == 0:
                v = p.variable
                if v not in fresh:
                    scope = scope or next(self.scopes)
                    fresh[v] = VarRef(Variable(v.name, v.type, scope, v.spelling))
                return substitute_param(p, fresh)
            return p

        local = {v: final(VarRef(v)) for v in variables}
        outer = {k: final(v) for k, v in extra.items() if k.scope != 0}
        return Candidate(use_of(operator, local), outer)

    def recurrence(self, entry: GoalEntry) -> str:
        """The chain of ancestors if ``entry``'s goal is one of them, else ''."""
        goal = resolve_condition(entry.condition, self.bindings)
        chain = [entry]
        e = entry.parent
        while e is not None:
            chain.append(e)
            c = e.condition
            if c.name == goal.name and len(c.args) == len(goal.args):
                if _pattern_key(resolve_condition(c, self.bindings)) == _pattern_key(goal):
                    return " <- ".join(self.show(x.condition) for x in chain)
            e = e.parent
        return ""


class _Run(PlanningState):
    """One run of the faithful planner: the state, its limits, and the goal stack in ``run``."""

    def __init__(self, problem: PlanningProblem, limits: Limits) -> None:
        super().__init__(problem)
        self.limits = limits

    def result(self, status: PlanStatus, reason: str = "", iterations: int = 0) -> PlanResult:
        goal = resolve_condition(self.goal, self.bindings)
        return PlanResult(
            status, GoalStackPlanner.name, goal, tuple(self.steps), reason, iterations
        )

    def stop(self, status: PlanStatus, reason: str, iterations: int) -> PlanResult:
        return self.result(status, f"step {len(self.steps) + 1}: {reason}", iterations)

    def run(self) -> PlanResult:
        stack = [_Entry(self.goal, None, None, True)]
        limits = self.limits
        start = time.perf_counter()
        deadline = None if limits.max_seconds is None else start + limits.max_seconds
        iterations = 0
        while stack:
            iterations += 1
            if iterations > limits.max_iterations:
                return self.stop(
                    PlanStatus.LIMIT,
                    f"gave up after {limits.max_iterations} goal-stack cycles",
                    iterations,
                )
            if deadline is not None and iterations % 1024 == 0 and time.perf_counter() > deadline:
                return self.stop(
                    PlanStatus.LIMIT, f"gave up after {limits.max_seconds:g} s", iterations
                )
            entry = stack[-1]
            if self.holds(entry.condition):  # B.1
                owner = entry.owner
                if owner is not None and entry.last:  # B.1.a
                    for p in owner.preconditions:
                        if not self.holds(p):  # B.1.a.1.b: 2.3.4
                            return self.stop(
                                PlanStatus.NEEDS_BACKTRACKING,
                                f"{self.header(owner)} cannot"
                                f" be applied: its precondition {self.show(p)} was met but"
                                f" became false while achieving {self.show(entry.condition)};"
                                " this needs backtracking (2.3.4), which the goalstack"
                                " planner does not do (try --planner backtrack or search)",
                                iterations,
                            )
                    failure = self.apply(owner)
                    if failure:
                        return self.stop(PlanStatus.NO_PLAN, failure, iterations)
                stack.pop()
                continue

            # B.2: the top goal is not true.
            goal_text = self.show(entry.condition)
            if entry.chosen is not None:
                op = self.header(entry.chosen)
                return self.stop(
                    PlanStatus.NEEDS_BACKTRACKING,
                    f"{op} was applied to achieve {goal_text}, but {goal_text} is not true"
                    " afterwards; this needs backtracking (2.3.4)",
                    iterations,
                )
            recurrence = self.recurrence(entry)
            if recurrence:
                return self.stop(
                    PlanStatus.NEEDS_BACKTRACKING,
                    f"the goal {goal_text} recurs on its own goal stack ({recurrence});"
                    " achieving it would never end (infinite regress, 2.3.4)",
                    iterations,
                )
            if len(stack) > limits.max_depth:
                return self.stop(
                    PlanStatus.LIMIT,
                    f"the goal stack is deeper than {limits.max_depth} while achieving {goal_text}",
                    iterations,
                )
            candidates = self.candidates(entry.condition)  # B.2.a
            if not candidates:  # B.2.b
                needed = f" (a precondition of {self.header(entry.owner)})" if entry.owner else ""
                status = (
                    PlanStatus.NO_PLAN if entry.owner is None else PlanStatus.NEEDS_BACKTRACKING
                )
                return self.stop(
                    status,
                    f"no operator has an ADD LIST condition matching the goal {goal_text}{needed}",
                    iterations,
                )
            best = (  # B.2.c
                candidates[0]
                if len(candidates) == 1
                else select_best(
                    candidates,
                    self.world,
                    self.unifier,
                    self.bindings,
                    self.problem.difficulties,
                )
            )
            self.bindings.update(best.bindings)  # B.2.d
            chosen = entry.chosen = best.use
            preconditions = chosen.preconditions
            if not preconditions:  # applied at once (seed README, item 9)
                failure = self.apply(chosen)
                if failure:
                    return self.stop(PlanStatus.NO_PLAN, failure, iterations)
                continue
            last = len(preconditions) - 1  # B.2.e: first precondition on top
            bindings = self.bindings
            for i in range(last, -1, -1):
                pre = resolve_condition(preconditions[i], bindings)
                stack.append(_Entry(pre, chosen, entry, i == last))
        return self.result(PlanStatus.SOLVED, iterations=iterations)


def substitute_param(p: VarRef, local: dict[Variable, Param]) -> Param:
    value = local[p.variable]
    if type(value) is str:
        return value + p.suffix
    assert type(value) is VarRef
    return VarRef(value.variable, value.suffix + p.suffix) if p.suffix else value
