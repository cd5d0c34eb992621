"""The ground task a search planner explores: numbered atoms and the actions over them.

``planning/grounding.py`` makes it from a job (2.3: the operator rules instantiated over a
finite universe of terms), ``planning/numbering.py`` numbers it, and the search planners,
heuristics and the PDDL export read it.
"""

from __future__ import annotations

from symbiont.language.terms import Condition
from symbiont.planning.steps import PlanStep
from symbiont.values import frozen


@frozen
class GroundAction:
    """A ground operator over the task's atom numbers."""

    step: PlanStep
    pre: tuple[int, ...]
    add: tuple[int, ...]
    delete: tuple[int, ...]
    cost: float = 1.0

    def __str__(self) -> str:
        return str(self.step.name)


@frozen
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
    universe: int = 0
    """How many ground terms the parameters ranged over."""
    complete: bool = False
    """True when every plan of the job has its parameters in the universe, so that the ground
    task having no plan proves the job has none (no rule builds names, every ``*`` variable
    occurs in a precondition)."""

    def index(self) -> dict[Condition, int]:
        return {a: i for i, a in enumerate(self.atoms)}
