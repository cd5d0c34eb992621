"""Plan steps: instantiated operators, and applying them to a world model (2.3.2).

A step keeps the instantiated header (the task description of Appendix B) and the
instantiated PRECONDITIONS, ADD and DELETE lists -- exactly what an EMT row needs
(2.3.3, 3.2.3). DELETE conditions may keep ``-`` (``Inserted(Casing1,-)``).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping

from symbiont.language.terms import (
    Condition,
    ObjectTypes,
    Operator,
    Param,
    Variable,
    VarRef,
    Wildcard,
)
from symbiont.planning.unify import Bindings, resolve_condition
from symbiont.planning.world import WorldModel
from symbiont.values import frozen


@frozen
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


@frozen
class OperatorUse:
    """An operator rule with its parameters substituted for one use of it (2.3.7).

    Conditions are in the use's own variables: those the goal did not instantiate are
    renamed apart from every other use, so bindings never leak between two uses of a rule.
    """

    operator: Operator
    header: Condition
    preconditions: tuple[Condition, ...]
    add_list: tuple[Condition, ...]
    delete_list: tuple[Condition, ...]


def substitute(c: Condition, local: Mapping[Variable, Param]) -> Condition:
    """Replace the rule variables of ``c`` by their values in ``local`` (2.3.7)."""
    args = c.args
    if not args:
        return c
    out: list[Param] = []
    changed = False
    for a in args:
        if type(a) is VarRef:
            value = local.get(a.variable)
            if value is not None:
                changed = True
                if type(value) is str:
                    a = value + a.suffix
                elif a.suffix:
                    a = VarRef(value.variable, value.suffix + a.suffix)  # type: ignore[union-attr]
                else:
                    a = value
        out.append(a)
    return Condition(c.name, tuple(out)) if changed else c


def use_of(operator: Operator, local: Mapping[Variable, Param]) -> OperatorUse:
    """The operator with ``local`` substituted for its variables in every list."""
    return OperatorUse(
        operator,
        substitute(operator.header, local),
        tuple(substitute(c, local) for c in operator.preconditions),
        tuple(substitute(c, local) for c in operator.add_list),
        tuple(substitute(c, local) for c in operator.delete_list),
    )


def instantiate(
    use: OperatorUse, bindings: Bindings, types: ObjectTypes
) -> tuple[PlanStep, dict[Variable, str]]:
    """The plan step of ``use`` under ``bindings``; also the objects it chose.

    A ``#Type`` variable still free takes the first object of that type in the types input
    (2.2.4); a free ``*`` variable, or a ``-`` in the header or ADD list, raises
    ``UninstantiableError``.
    """
    chosen: dict[Variable, str] = {}

    def ground(c: Condition, allow_wildcard: bool) -> Condition:
        c = resolve_condition(c, bindings)
        if chosen:
            c = resolve_condition(c, chosen)
        free = [a for a in c.args if type(a) is VarRef]
        if free:
            for a in free:
                v = a.variable
                objects = types.objects_of.get(v.type, ()) if v.type else ()
                if not objects:
                    header = resolve_condition(use.header, bindings)
                    raise UninstantiableError(header, str(a))
                chosen.setdefault(v, objects[0])
            c = resolve_condition(c, chosen)
        if not allow_wildcard and Wildcard.ANY in c.args:
            raise UninstantiableError(c, "'-'")
        return c

    name = ground(use.header, False)
    pre = tuple(ground(c, True) for c in use.preconditions)
    add = tuple(ground(c, False) for c in use.add_list)
    dele = tuple(ground(c, True) for c in use.delete_list)
    return PlanStep(use.operator, name, pre, add, dele), chosen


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
