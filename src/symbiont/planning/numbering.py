"""Ground relevance and numbering: the last passes of grounding (``planning/grounding.py``).

Of the steps reachability made, the ones that add a condition the goal or a kept step needs
are kept (the grounding's pass 3, ground relevance); their conditions and the steps are then
numbered into a ``GroundTask``. A precondition with ``-`` becomes one ground action per
condition that can witness it; a DELETE condition with ``-`` deletes every tracked condition
it matches (2.3.2).
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Sequence

from symbiont.language.terms import Condition, Wildcard
from symbiont.planning.ground_task import GroundAction, GroundTask
from symbiont.planning.problem import PlanningProblem
from symbiont.planning.steps import PlanStep, matches_pattern
from symbiont.planning.unify import Unifier, resolve_condition
from symbiont.planning.universe import Universe
from symbiont.planning.world import WorldModel, matches

TYPE_CHECKING = False  # not typing's: ``symbiont plan`` does not import typing (issue 9)
if TYPE_CHECKING:
    from symbiont.planning.grounding import _Made


def _witnesses(
    p: Condition, reachable: WorldModel, cache: dict[Condition, list[Condition]]
) -> list[Condition]:
    """The reachable conditions that can stand for precondition ``p`` (itself unless ``-``)."""
    if Wildcard.ANY not in p.args:
        return [p]
    w = cache.get(p)
    if w is None:
        found = reachable.candidates(p.name, p.args)
        w = cache[p] = [c for c in found if matches_pattern(p, c)]
    return w


def _needed(
    steps: Sequence[_Made],
    goal_atoms: Iterable[Condition],
    reachable: WorldModel,
    cache: dict[Condition, list[Condition]],
) -> tuple[list[PlanStep], dict[Condition, None]]:
    """Ground relevance: the steps that add a condition the goal or a needed step needs."""
    achievers: dict[Condition, list[int]] = {}
    for i, s in enumerate(steps):
        for a in s.add_list:
            achievers.setdefault(a, []).append(i)
    needed: dict[Condition, None] = dict.fromkeys(goal_atoms)
    queue = list(needed)
    kept: set[int] = set()
    while queue:
        q = queue.pop()
        for i in achievers.get(q, ()):
            if i in kept:
                continue
            kept.add(i)
            for p in steps[i].step().preconditions:
                for w in _witnesses(p, reachable, cache) if Wildcard.ANY in p.args else (p,):
                    if w not in needed:
                        needed[w] = None
                        queue.append(w)
    return [s.step() for i, s in enumerate(steps) if i in kept], needed


def number(
    problem: PlanningProblem,
    made: list[_Made],
    reachable: WorldModel,
    skipped: tuple[str, ...],
    costs: dict[str, float],
    terms: Universe,
) -> GroundTask:
    """Number the conditions some needed step needs (or the goal asks for), and the steps.

    ``reachable``: the state and every condition the steps add."""
    unifier = Unifier(problem.types)
    goal_atoms = list(
        dict.fromkeys(
            resolve_condition(problem.goal, extra)
            for extra in matches(reachable, problem.goal, unifier, {})
        )
    )
    witnesses: dict[Condition, list[Condition]] = {}
    steps, needed = _needed(made, goal_atoms, reachable, witnesses)
    atoms = tuple(needed)
    index = {a: i for i, a in enumerate(atoms)}
    actions: list[GroundAction] = []
    deleted: dict[Condition, tuple[int, ...]] = {}

    def deletes(d: Condition) -> tuple[int, ...]:
        """The tracked atoms a DELETE condition removes, computed once per condition."""
        hit = deleted.get(d)
        if hit is None:
            if Wildcard.ANY in d.args:  # the tracked atoms it matches, in the atoms' order
                found = reachable.candidates(d.name, d.args)  # the atoms are reachable
                hit = tuple(sorted(index[c] for c in found if c in index and matches_pattern(d, c)))
            else:
                hit = (index[d],) if d in index else ()
            deleted[d] = hit
        return hit

    wild: dict[int, bool] = {}
    for s in steps:
        add = tuple([i for i in map(index.get, s.add_list) if i is not None])
        parts = [p for p in map(deletes, s.delete_list) if p]
        # one shared tuple when a single condition deletes (Move_Arm's At(Hand,-)): the
        # task stays linear in size; deleting then adding (2.3.2) keeps what is also added
        delete = parts[0] if len(parts) == 1 else tuple(dict.fromkeys(i for p in parts for i in p))
        cost = costs.get(s.name.name, 1.0)
        if id(s.operator) not in wild:  # a precondition of the rule has '-', so has the step's
            wild[id(s.operator)] = any(Wildcard.ANY in p.args for p in s.operator.preconditions)
        if not wild[id(s.operator)]:  # each precondition its own witness: one action
            pre = tuple(dict.fromkeys([index[p] for p in s.preconditions]))
            actions.append(GroundAction(s, pre, add, delete, cost))
            continue
        choices = [
            [index[w] for w in witnesses_of]
            for witnesses_of in (_witnesses(p, reachable, witnesses) for p in s.preconditions)
        ]
        for pre in itertools.product(*choices):
            actions.append(GroundAction(s, tuple(dict.fromkeys(pre)), add, delete, cost))
    init = frozenset(index[c] for c in problem.state if c in index)
    return GroundTask(
        atoms,
        tuple(actions),
        init,
        tuple(index[g] for g in goal_atoms),
        skipped,
        len(terms.terms),
        terms.complete,
    )
