"""The terms of the report's action-object language (2.2.1).

A condition is ``identifier`` or ``identifier(parameter, ...)``. A parameter is one of
the four kinds of the NOTE under 2.2.1:

* a constant, ``Casing1`` -- kept as a plain ``str``;
* a ``*`` variable, ``*object``, matched to anything but equal in every occurrence in a rule;
* a ``#`` variable, ``#S_pin``, matched only to an object of that type (2.2.4);
* the place-holder ``-``, which matches anything (2.3.2) -- ``Wildcard.ANY``.

Variables may be followed by literal text: ``*loc>Hover_pos`` is the variable ``*loc``
followed by ``>Hover_pos``, so instantiating ``*loc`` to ``Site_1`` gives ``Site_1>Hover_pos``
(the partial instantiation of 2.3.7). That is a ``VarRef(variable, suffix)``.

Canonical printing is ``Name(a,b)`` with no spaces, and ``Name`` for a condition without
parameters.
"""

from __future__ import annotations

import enum
from collections.abc import Iterator

from symbiont.values import field, frozen


class Wildcard(enum.Enum):
    """The place-holder parameter ``-``."""

    ANY = "-"
    """Matches any parameter (2.2.1 NOTE, 2.3.2); never instantiated to a value."""

    def __str__(self) -> str:
        return "-"


@frozen
class Variable:
    """An uninstantiated parameter.

    ``type`` is ``None`` for a ``*`` variable and the object type for a ``#`` variable.
    ``name`` is case-folded (``*Object`` and ``*object`` are one variable); ``spelling``
    keeps the text as written. ``scope`` is 0 in a rule and a fresh number in each use
    of the rule during planning, so that two uses never share a variable.
    """

    name: str
    type: str | None = None
    scope: int = 0
    spelling: str = field(default="", compare=False)
    _hash: int = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "_hash", hash((self.name, self.type, self.scope)))

    def __hash__(self) -> int:  # variables are dictionary keys on every binding lookup
        return self._hash

    def __reduce__(self) -> tuple[object, tuple[object, ...]]:
        # pickled without its hash: a string's hash is another in another process
        return Variable, (self.name, self.type, self.scope, self.spelling)

    @property
    def prefix(self) -> str:
        return "*" if self.type is None else "#"

    def __str__(self) -> str:
        return self.prefix + (self.spelling or self.name)


@frozen
class VarRef:
    """A parameter that is a variable, possibly followed by literal text (2.3.7)."""

    variable: Variable
    suffix: str = ""

    def __str__(self) -> str:
        return f"{self.variable}{self.suffix}"


Param = str | VarRef | Wildcard
"""A parameter: a constant (``str``), a variable reference, or the place-holder."""


@frozen(eq=False)
class Condition:
    """A condition: an identifier with zero or more parameters."""

    name: str
    args: tuple[Param, ...] = ()
    _hash: int = field(default=0, init=False, repr=False, compare=False)

    def __hash__(self) -> int:  # conditions key every index of the world model: hash once
        h = self._hash
        if not h:
            h = hash((self.name, self.args)) or 1
            object.__setattr__(self, "_hash", h)
        return h

    def __reduce__(self) -> tuple[type[Condition], tuple[str, tuple[Param, ...]]]:
        # pickled without its hash: a string's hash is another in another process
        return Condition, (self.name, self.args)

    def __eq__(self, other: object) -> bool:
        if self is other:
            return True
        if type(other) is not Condition:
            return NotImplemented
        return self.name == other.name and self.args == other.args

    def __str__(self) -> str:
        if not self.args:
            return self.name
        return f"{self.name}({','.join(map(str, self.args))})"

    @property
    def is_ground(self) -> bool:
        """True when every parameter is a constant."""
        return all(type(a) is str for a in self.args)

    def variables(self) -> tuple[Variable, ...]:
        """The variables of this condition, in order of first appearance."""
        seen: dict[Variable, None] = {}
        for a in self.args:
            if isinstance(a, VarRef):
                seen.setdefault(a.variable)
        return tuple(seen)


@frozen
class SourcePlace:
    """Where something was written: file, 1-based line and column."""

    file: str
    line: int
    col: int

    def __str__(self) -> str:
        return f"{self.file}:{self.line}:{self.col}"


@frozen
class Occurrence:
    """One written occurrence of a variable in a rule, kept for ``symbiont check``."""

    variable: Variable
    spelling: str
    place: SourcePlace
    part: str
    """'header', 'PRECONDITIONS', 'DELETE_LIST' or 'ADD_LIST'."""


@frozen
class Operator:
    """An action operator rule (2.2.1): a header and its three condition lists."""

    header: Condition
    preconditions: tuple[Condition, ...]
    delete_list: tuple[Condition, ...]
    add_list: tuple[Condition, ...]
    index: int
    """Position in the rules file, 0-based: the last tie-break of 2.3.6."""
    place: SourcePlace | None = field(default=None, compare=False)
    occurrences: tuple[Occurrence, ...] = field(default=(), compare=False)

    @property
    def name(self) -> str:
        return self.header.name

    def variables(self) -> tuple[Variable, ...]:
        """Every variable of the rule, in order of first appearance."""
        seen: dict[Variable, None] = {}
        for c in (self.header, *self.preconditions, *self.delete_list, *self.add_list):
            for v in c.variables():
                seen.setdefault(v)
        return tuple(seen)

    def __str__(self) -> str:
        def block(conds: tuple[Condition, ...]) -> str:
            return "".join(f" {c}" for c in conds)

        return (
            f"{self.header} PRECONDITIONS:{block(self.preconditions)} END"
            f" DELETE_LIST:{block(self.delete_list)} END"
            f" ADD_LIST:{block(self.add_list)} END"
        )


@frozen
class RuleSet:
    """The action operator rules, in file order, indexed by the names their ADD lists add."""

    operators: tuple[Operator, ...]
    by_added_name: dict[str, tuple[tuple[Operator, Condition], ...]] = field(
        init=False, compare=False, repr=False
    )

    def __post_init__(self) -> None:
        index: dict[str, list[tuple[Operator, Condition]]] = {}
        for op in self.operators:
            for add in dict.fromkeys(op.add_list):  # a condition written twice is one entry
                index.setdefault(add.name, []).append((op, add))
        object.__setattr__(self, "by_added_name", {k: tuple(v) for k, v in index.items()})

    def __iter__(self) -> Iterator[Operator]:
        return iter(self.operators)

    def __len__(self) -> int:
        return len(self.operators)

    def named(self, name: str) -> tuple[Operator, ...]:
        """The operators whose header has this name, in file order."""
        return tuple(op for op in self.operators if op.name == name)


@frozen
class ObjectTypes:
    """The object types input (2.2.4): which objects are of which type."""

    types_of: dict[str, frozenset[str]] = field(default_factory=dict)
    objects_of: dict[str, tuple[str, ...]] = field(default_factory=dict)

    @classmethod
    def from_pairs(cls, pairs: list[tuple[str, str]]) -> ObjectTypes:
        types_of: dict[str, set[str]] = {}
        objects_of: dict[str, dict[str, None]] = {}
        for obj, typ in pairs:
            types_of.setdefault(obj, set()).add(typ)
            objects_of.setdefault(typ, {}).setdefault(obj)
        return cls(
            {o: frozenset(t) for o, t in types_of.items()},
            {t: tuple(o) for t, o in objects_of.items()},
        )

    def has_type(self, obj: str, typ: str) -> bool:
        return typ in self.types_of.get(obj, ())

    def __contains__(self, typ: object) -> bool:
        return typ in self.objects_of

    def __bool__(self) -> bool:
        return bool(self.objects_of)
