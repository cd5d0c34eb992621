"""The planning world model (2.2.3): ground conditions, indexed so nothing is scanned.

Conditions are kept in insertion order (so the first match is reproducible) and indexed by
``(name, arity)`` and by ``(name, arity, position, constant)``. A pattern with some
constant parameters is answered from the smallest index set among them; an exact ground
condition is a set lookup.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator

from symbiont.language.terms import Condition, Param, Variable
from symbiont.planning.unify import Bindings, Unifier, resolve_condition

_NONE: dict[Condition, None] = {}


class WorldModel:
    """A mutable set of ground conditions with argument indexes.

    Planners own one while they plan; results carry ``frozenset`` snapshots.
    """

    __slots__ = ("_all", "_by_name", "_by_arg")

    def __init__(self, conditions: Iterable[Condition] = ()) -> None:
        self._all: dict[Condition, None]
        self._by_name: dict[tuple[str, int], dict[Condition, None]]
        self._by_arg: dict[tuple[str, int, int, str], dict[Condition, None]]
        if type(conditions) is WorldModel:  # a copy: its indexes copied, not rebuilt
            self._all = dict(conditions._all)
            self._by_name = {k: dict(v) for k, v in conditions._by_name.items()}
            self._by_arg = {k: dict(v) for k, v in conditions._by_arg.items()}
            return
        self._all, self._by_name, self._by_arg = {}, {}, {}
        for c in conditions:
            self.add(c)

    def __contains__(self, c: object) -> bool:
        return c in self._all

    def __iter__(self) -> Iterator[Condition]:
        return iter(self._all)

    def __len__(self) -> int:
        return len(self._all)

    def add(self, c: Condition) -> bool:
        """Add a ground condition; False if it was already there."""
        if c in self._all:
            return False
        self._all[c] = None
        n = len(c.args)
        self._by_name.setdefault((c.name, n), {})[c] = None
        if n > 1:  # a pattern over one parameter is either ground or uses the name index
            by_arg = self._by_arg
            for i, a in enumerate(c.args):
                by_arg.setdefault((c.name, n, i, a), {})[c] = None  # type: ignore[arg-type]
        return True

    def remove(self, c: Condition) -> bool:
        """Remove a ground condition; False if it was not there."""
        if c not in self._all:
            return False
        del self._all[c]
        n = len(c.args)
        del self._by_name[(c.name, n)][c]
        if n > 1:
            for i, a in enumerate(c.args):
                del self._by_arg[(c.name, n, i, a)][c]  # type: ignore[index]
        return True

    def candidates(self, name: str, args: tuple[Param, ...]) -> Iterable[Condition]:
        """Conditions named ``name`` with ``len(args)`` parameters that agree with every
        constant of ``args`` at the smallest index; other parameters are not checked."""
        n = len(args)
        best = self._by_name.get((name, n), _NONE)
        if len(best) <= 1 or n <= 1:
            return best
        by_arg = self._by_arg
        for i, a in enumerate(args):
            if type(a) is str:
                s = by_arg.get((name, n, i, a), _NONE)
                if len(s) < len(best):
                    best = s
                    if len(s) <= 1:
                        break
        return best

    def named(self, name: str, arity: int) -> Iterable[Condition]:
        """The conditions named ``name`` with ``arity`` parameters, in insertion order."""
        return self._by_name.get((name, arity), _NONE)

    def snapshot(self) -> frozenset[Condition]:
        return frozenset(self._all)

    def copy(self) -> WorldModel:
        return WorldModel(self)


def satisfy(
    world: WorldModel,
    pattern: Condition,
    unifier: Unifier,
    bindings: Bindings,
    extra: Bindings | None = None,
) -> dict[Variable, Param] | None:
    """2.3.1: new bindings under which ``pattern`` is a condition of ``world``, or ``None``.

    a) an exact match; b) a ``*`` variable instantiated to a parameter of a world condition;
    c) a ``#Type`` variable instantiated to a world object of that type. The first world
    condition that matches (in insertion order) decides.
    """
    p = (
        resolve_condition(pattern, bindings, extra)
        if extra
        else resolve_condition(pattern, bindings)
    )
    if p in world:
        return {}
    args = p.args
    if all(type(a) is str for a in args):
        return None
    for atom in world.candidates(p.name, args):
        found = unifier.match_ground(p, atom, bindings)
        if found is not None:
            return found
    return None


def matches(
    world: WorldModel, pattern: Condition, unifier: Unifier, bindings: Bindings
) -> Iterator[dict[Variable, Param]]:
    """Every set of new bindings under which ``pattern`` is a condition of ``world``."""
    p = resolve_condition(pattern, bindings)
    if all(type(a) is str for a in p.args):
        if p in world:
            yield {}
        return
    for atom in list(world.candidates(p.name, p.args)):
        found = unifier.match_ground(p, atom, bindings)
        if found is not None:
            yield found
