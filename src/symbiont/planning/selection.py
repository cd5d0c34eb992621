"""Selecting the "best" rule when more than one achieves a goal (2.3.6).

PA, percent-achieved: the share of the rule's preconditions already met in the planning
world model. PD, percent-difficult: the share of those met preconditions whose condition
name is in the difficult-conditions input (2.2.5). The rule with the highest PD wins; on a
tie the highest PA; on a tie again the rule found first in the rules file.

Each precondition is judged on its own, instantiated as far as the goal instantiates the
rule. A rule without preconditions has PA 100% and PD 0% (no met precondition is difficult).
"""

from __future__ import annotations

from collections.abc import Sequence

from symbiont.language.terms import Param, Variable
from symbiont.planning.steps import OperatorUse
from symbiont.planning.unify import Bindings, Unifier
from symbiont.planning.world import WorldModel, satisfy
from symbiont.values import frozen


@frozen
class Candidate:
    """An operator whose ADD list matches the goal, with the bindings that match it (2.3.5)."""

    use: OperatorUse
    """The rule with what matching the goal binds in it substituted."""
    bindings: dict[Variable, Param]
    """What matching binds outside the rule (in the goal's variables)."""


@frozen
class Score:
    """The two measures of 2.3.6, in percent."""

    percent_difficult: float
    percent_achieved: float


def score(
    candidate: Candidate,
    world: WorldModel,
    unifier: Unifier,
    bindings: Bindings,
    difficulties: frozenset[str],
) -> Score:
    pre = candidate.use.preconditions
    if not pre:
        return Score(0.0, 100.0)
    met = [p for p in pre if satisfy(world, p, unifier, bindings, candidate.bindings) is not None]
    achieved = 100.0 * len(met) / len(pre)
    if not met:
        return Score(0.0, achieved)
    difficult = sum(1 for p in met if p.name in difficulties)
    return Score(100.0 * difficult / len(met), achieved)


def select_best(
    candidates: Sequence[Candidate],
    world: WorldModel,
    unifier: Unifier,
    bindings: Bindings,
    difficulties: frozenset[str],
) -> Candidate:
    """Highest PD, then highest PA, then first in file order (2.3.6)."""
    best, best_key = candidates[0], (-1.0, -1.0)
    for c in candidates:
        s = score(c, world, unifier, bindings, difficulties)
        key = (s.percent_difficult, s.percent_achieved)
        if key > best_key:  # strictly better: an equal later rule never displaces an earlier one
            best, best_key = c, key
    return best
