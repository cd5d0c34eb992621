"""Plan steps: instantiated operators, and applying them to a world model (2.3.2).

A step keeps the instantiated header (the task description of Appendix B) and the
instantiated PRECONDITIONS, ADD and DELETE lists -- exactly what an EMT row needs
(2.3.3, 3.2.3). DELETE conditions may keep ``-`` (``Inserted(Casing1,-)``).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from symbiont.language.terms import Condition, ObjectTypes, Operator, Variable, VarRef, Wildcard
from symbiont.planning.unify import Bindings, resolve_condition
from symbiont.planning.world import WorldModel


@dataclass(frozen=True, slots=True)
class PlanStep:
    """One action of a job plan: an operator rule with all its parameters instantiated."""

    operator: Operator
    name: Condition
    preconditions: tuple[Condition, ...]
    add_list: tuple[Condition, ...]
    delete_list: tuple[Condition, ...]

    def __str__(self) -> str:
        return str(self.name)


class UninstantiableError(Exception):
    """An operator had to be applied with a parameter that no goal or condition instantiated."""

    def __init__(self, operator: Condition, parameter: str) -> None:
        self.operator = operator
        self.parameter = parameter
        super().__init__(
            f"{parameter} in {operator} is not instantiated by the goal or by any condition"
        )


def instantiate(
    operator: Operator,
    rename: dict[Variable, Variable] | None,
    bindings: Bindings,
    types: ObjectTypes,
) -> tuple[PlanStep, dict[Variable, str]]:
    """Instantiate ``operator`` under ``bindings``; also return the objects it chose.

    ``rename`` maps the rule's variables to the variables of this use of the rule. A ``#Type``
    variable still free takes the first object of that type in the types input (2.2.4);
    a free ``*`` variable, or a ``-`` in the header or ADD list, raises ``UninstantiableError``.
    """
    chosen: dict[Variable, str] = {}
    header = rename_condition(operator.header, rename) if rename else operator.header

    def ground(c: Condition, allow_wildcard: bool) -> Condition:
        if rename:
            c = rename_condition(c, rename)
        c = resolve_condition(c, bindings, chosen)
        for a in c.args:
            if type(a) is VarRef:
                v = a.variable
                objects = types.objects_of.get(v.type, ()) if v.type else ()
                if not objects:
                    raise UninstantiableError(resolve_condition(header, bindings), str(a))
                chosen[v] = objects[0]
        c = resolve_condition(c, bindings, chosen)
        if not allow_wildcard and Wildcard.ANY in c.args:
            raise UninstantiableError(c, "'-'")
        return c

    name = ground(operator.header, False)
    pre = tuple(ground(c, True) for c in operator.preconditions)
    add = tuple(ground(c, False) for c in operator.add_list)
    dele = tuple(ground(c, True) for c in operator.delete_list)
    return PlanStep(operator, name, pre, add, dele), chosen


def rename_condition(c: Condition, rename: dict[Variable, Variable]) -> Condition:
    if not c.args:
        return c
    return Condition(
        c.name,
        tuple(VarRef(rename[a.variable], a.suffix) if type(a) is VarRef else a for a in c.args),
    )


def matches_pattern(pattern: Condition, atom: Condition) -> bool:
    """2.3.2's match: equal, with ``-`` in the pattern matching any parameter."""
    if pattern.name != atom.name or len(pattern.args) != len(atom.args):
        return False
    return all(p is Wildcard.ANY or p == a for p, a in zip(pattern.args, atom.args, strict=True))


def deleted_by(pattern: Condition, world: WorldModel) -> list[Condition]:
    """The world conditions a DELETE LIST condition removes (2.3.2)."""
    if Wildcard.ANY not in pattern.args:
        return [pattern] if pattern in world else []
    return [c for c in world.candidates(pattern.name, pattern.args) if matches_pattern(pattern, c)]


def apply_step(step: PlanStep, world: WorldModel) -> None:
    """Apply the DELETE then the ADD list of ``step`` to ``world`` (2.3.2).

    Deleting first lets ``Move_Arm`` delete ``At(Hand,-)`` and add ``At(Hand,*to_loc)``.
    """
    apply_lists(step.delete_list, step.add_list, world)


def apply_lists(
    delete_list: Iterable[Condition], add_list: Iterable[Condition], world: WorldModel
) -> None:
    for d in delete_list:
        for c in deleted_by(d, world):
            world.remove(c)
    for a in add_list:
        world.add(a)
