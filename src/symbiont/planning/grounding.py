"""Goal-directed grounding: the finite task that a search planner explores.

The report's language lets ``Find(*object)`` find anything and ``Move_Arm`` go anywhere, and
builds names from strings (``Casing1:Hover_pos``), so the ground task is not the cross product
of rules and objects; it is derived from the goal. Two analyses run to a common fixpoint:

* **relevance**, backward from the goal: an operator is relevant when an ADD LIST condition
  matches a relevant condition (2.3.5); what that match binds instantiates the rule (2.3.7), and
  its preconditions become relevant in turn;
* **reachability**, forward and delete-relaxed from the environmental state: variables the
  match leaves free are bound by joining the preconditions against the reachable conditions
  (2.3.1); a ``#Type`` variable still free ranges over the objects of its type (2.2.4).

An operator that neither analysis can instantiate (a ``*`` variable bound by nothing) is left out
and listed in ``GroundTask.skipped``. Actions whose preconditions are not relaxed-reachable are
pruned, then relevance is recomputed over what remains, so a state need only track the
conditions some kept action needs or the goal asks for. A precondition with ``-`` becomes one
ground action per condition that can witness it; a DELETE condition with ``-`` deletes every
tracked condition it matches (2.3.2).

Removing actions that add no relevant condition keeps every plan valid (STRIPS preconditions are
positive), so the ground task has a plan exactly when the problem has one.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterator, Sequence
from dataclasses import dataclass

from symbiont.errors import SymbiontError
from symbiont.language.terms import Condition, Operator, Param, Variable, VarRef, Wildcard
from symbiont.planning.problem import PlanningProblem
from symbiont.planning.steps import (
    PlanStep,
    UninstantiableError,
    instantiate,
    matches_pattern,
    substitute,
    use_of,
)
from symbiont.planning.unify import Unifier, resolve_condition
from symbiont.planning.world import WorldModel, matches


class GroundingError(SymbiontError):
    """The relevant part of the task is larger than the grounding limit."""


@dataclass(frozen=True, slots=True)
class GroundAction:
    """A ground operator over the task's atom numbers."""

    step: PlanStep
    pre: tuple[int, ...]
    add: tuple[int, ...]
    delete: tuple[int, ...]
    cost: float = 1.0

    def __str__(self) -> str:
        return str(self.step.name)


@dataclass(frozen=True, slots=True)
class GroundTask:
    """A STRIPS task: numbered atoms, actions over them, the initial atoms and the goal.

    ``goal`` lists alternatives: the goal holds when any of them does (a goal with variables
    may be met by several conditions; a ground goal has one).
    """

    atoms: tuple[Condition, ...]
    actions: tuple[GroundAction, ...]
    init: frozenset[int]
    goal: tuple[int, ...]
    skipped: tuple[str, ...] = ()

    def index(self) -> dict[Condition, int]:
        return {a: i for i, a in enumerate(self.atoms)}


def ground(
    problem: PlanningProblem,
    max_atoms: int = 2_000_000,
    costs: dict[str, float] | None = None,
) -> GroundTask:
    """The relevant, reachable ground task of ``problem``."""
    steps, skipped = _candidate_steps(problem, max_atoms)
    steps = _reachable(steps, problem.state)
    return _number(problem, steps, skipped, costs or {})


def _candidate_steps(
    problem: PlanningProblem, max_atoms: int
) -> tuple[list[PlanStep], tuple[str, ...]]:
    """Relevance and reachability to a common fixpoint (ground steps, not yet pruned)."""
    unifier = Unifier(problem.types)
    reach = WorldModel(problem.state)
    own = {v: VarRef(Variable(v.name, v.type, -1, v.spelling)) for v in problem.goal.variables()}
    relevant: dict[Condition, None] = {substitute(problem.goal, own): None}
    steps: dict[tuple[int, Condition, tuple[Condition, ...]], PlanStep] = {}
    skipped: dict[str, None] = {}
    done: set[tuple[Condition, int, int]] = set()
    rules = problem.rules
    while True:
        grown = False
        for g in list(relevant):
            for op, add in rules.by_added_name.get(g.name, ()):
                # A (goal, rule) pair is worth redoing while reachability still grows.
                key = (g, op.index, len(reach))
                if key in done:
                    continue
                done.add(key)
                bound = unifier.unify(g, add, {})
                if bound is None:
                    continue
                local: dict[Variable, Param] = {
                    k: v for k, v in bound.items() if k.scope == 0 and type(v) is str
                }
                for step in _extend(op, local, reach, unifier, problem, skipped):
                    k = (op.index, step.name, step.preconditions)
                    if k in steps:
                        continue
                    steps[k] = step
                    grown = True
                    for p in step.preconditions:
                        relevant.setdefault(p)
                    for a in step.add_list:
                        reach.add(a)
                    if len(relevant) + len(reach) > max_atoms:
                        raise GroundingError(
                            f"grounding {problem.goal} needs more than {max_atoms} conditions"
                            f" (at {step.name}); the rules may build names without end"
                        )
        if not grown:
            return list(steps.values()), tuple(skipped)


def _extend(
    op: Operator,
    local: dict[Variable, Param],
    reach: WorldModel,
    unifier: Unifier,
    problem: PlanningProblem,
    skipped: dict[str, None],
) -> Iterator[PlanStep]:
    """Every instantiation of ``op`` that extends ``local`` over the reachable conditions."""
    use = use_of(op, local)
    conditions = (use.header, *use.preconditions, *use.add_list, *use.delete_list)
    variables = list(dict.fromkeys(v for c in conditions for v in c.variables()))
    typed = [v for v in variables if v.type is not None]
    domains = [problem.types.objects_of.get(v.type or "", ()) for v in typed]
    for objects in itertools.product(*domains):
        chosen: dict[Variable, Param] = dict(zip(typed, objects, strict=True))
        for binding in _join(use.preconditions, 0, reach, unifier, chosen):
            free = [v for v in variables if v not in binding]
            if free:
                skipped.setdefault(f"{op.header}: {free[0]} is bound by no goal or condition")
                continue
            try:
                step, _ = instantiate(use, binding, problem.types)
            except UninstantiableError as e:
                skipped.setdefault(str(e))
                continue
            yield step


def _join(
    preconditions: Sequence[Condition],
    i: int,
    reach: WorldModel,
    unifier: Unifier,
    binding: dict[Variable, Param],
) -> Iterator[dict[Variable, Param]]:
    """Bindings for the free variables of ``preconditions[i:]`` from reachable conditions."""
    while i < len(preconditions) and not _has_variable(preconditions[i], binding):
        i += 1
    if i == len(preconditions):
        yield binding
        return
    for extra in matches(reach, preconditions[i], unifier, binding):
        yield from _join(preconditions, i + 1, reach, unifier, {**binding, **extra})


def _has_variable(c: Condition, binding: dict[Variable, Param]) -> bool:
    return any(type(a) is VarRef and a.variable not in binding for a in c.args)


def _reachable(steps: list[PlanStep], state: Sequence[Condition]) -> list[PlanStep]:
    """The steps whose preconditions are reachable from ``state``, delete-relaxed."""
    reached = WorldModel(state)
    waiting: dict[Condition, list[int]] = {}
    missing = []
    ready = []
    for i, s in enumerate(steps):
        need = [p for p in s.preconditions if not _holds_relaxed(p, reached)]
        missing.append(len(need))
        for p in need:
            waiting.setdefault(p, []).append(i)
        if not need:
            ready.append(i)
    patterns = [p for p in waiting if Wildcard.ANY in p.args]
    kept: list[int] = []
    while ready:
        i = ready.pop()
        kept.append(i)
        for a in steps[i].add_list:
            if not reached.add(a):
                continue
            woken = list(waiting.pop(a, ()))
            for p in patterns:
                if p in waiting and matches_pattern(p, a):
                    woken += waiting.pop(p)
            for j in woken:
                missing[j] -= 1
                if missing[j] == 0:
                    ready.append(j)
    return [steps[i] for i in sorted(kept)]


def _holds_relaxed(p: Condition, reached: WorldModel) -> bool:
    if Wildcard.ANY not in p.args:
        return p in reached
    return any(matches_pattern(p, c) for c in reached.candidates(p.name, p.args))


def _number(
    problem: PlanningProblem,
    steps: list[PlanStep],
    skipped: tuple[str, ...],
    costs: dict[str, float],
) -> GroundTask:
    """Number the conditions some kept step needs (or the goal asks for), and the steps."""
    reachable = WorldModel(problem.state)
    for s in steps:
        for a in s.add_list:
            reachable.add(a)
    unifier = Unifier(problem.types)
    goal_atoms = list(
        dict.fromkeys(
            resolve_condition(problem.goal, extra)
            for extra in matches(reachable, problem.goal, unifier, {})
        )
    )
    needed: dict[Condition, None] = dict.fromkeys(goal_atoms)
    witnesses: dict[Condition, list[Condition]] = {}
    for s in steps:
        for p in s.preconditions:
            if Wildcard.ANY in p.args:
                w = witnesses.get(p)
                if w is None:
                    w = witnesses[p] = [
                        c for c in reachable.candidates(p.name, p.args) if matches_pattern(p, c)
                    ]
                needed.update(dict.fromkeys(w))
            else:
                needed.setdefault(p)
    atoms = tuple(needed)
    index = {a: i for i, a in enumerate(atoms)}
    tracked = WorldModel(atoms)
    actions: list[GroundAction] = []
    deleted: dict[Condition, tuple[int, ...]] = {}

    def deletes(d: Condition) -> tuple[int, ...]:
        """The tracked atoms a DELETE condition removes, computed once per condition."""
        hit = deleted.get(d)
        if hit is None:
            if Wildcard.ANY in d.args:
                found = tracked.candidates(d.name, d.args)
                hit = tuple(index[c] for c in found if matches_pattern(d, c))
            else:
                hit = (index[d],) if d in index else ()
            deleted[d] = hit
        return hit

    for s in steps:
        add = tuple(index[a] for a in s.add_list if a in index)
        parts = [deletes(d) for d in s.delete_list]
        parts = [p for p in parts if p]
        # one shared tuple when a single condition deletes (Move_Arm's At(Hand,-)): the
        # task stays linear in size; deleting then adding (2.3.2) keeps what is also added
        delete = parts[0] if len(parts) == 1 else tuple(dict.fromkeys(i for p in parts for i in p))
        choices = [
            [index[w] for w in witnesses[p]] if Wildcard.ANY in p.args else [index[p]]
            for p in s.preconditions
        ]
        cost = costs.get(s.name.name, 1.0)
        for pre in itertools.product(*choices):
            actions.append(GroundAction(s, tuple(dict.fromkeys(pre)), add, delete, cost))
    init = frozenset(index[c] for c in problem.state if c in index)
    return GroundTask(atoms, tuple(actions), init, tuple(index[g] for g in goal_atoms), skipped)
