"""Matching and instantiation of conditions (2.3.1, 2.3.2, 2.3.5, 2.3.7).

A binding maps a ``Variable`` to a parameter: a constant, or another variable with
literal text after it (``*g`` bound to ``*loc>Hover_pos`` while ``*loc`` is still free).
Parameters only ever have the shape *variable + suffix* or *constant*, because the report's
grammar lets ``*`` and ``#`` begin a parameter only, so two parameters unify exactly when

* either is ``-`` (matches anything, binds nothing);
* both are constants and equal;
* one is ``*v`` + ``s`` and the other a constant ending in ``s``: ``*v`` takes the rest
  (``*loc>Hover_pos`` against ``Site_1>Hover_pos`` binds ``*loc`` to ``Site_1``, 2.3.7);
* both are variables whose suffixes end one another.

A ``#Type`` variable binds only to an object of that type (2.2.4, 2.3.1 c, 2.3.5 c),
or to another ``#`` variable of the same type; a ``#S_pin`` never unifies with ``#L_pin``.
"""

from __future__ import annotations

from collections.abc import Mapping

from symbiont.language.terms import Condition, ObjectTypes, Param, Variable, VarRef, Wildcard

Bindings = Mapping[Variable, Param]

_EMPTY: dict[Variable, Param] = {}


def resolve(p: Param, bindings: Bindings, extra: Bindings = _EMPTY) -> Param:
    """The parameter with every bound variable replaced by its value."""
    if not isinstance(p, VarRef):
        return p
    ref = p
    suffix = ""
    while True:
        v = ref.variable
        value = extra.get(v)
        if value is None:
            value = bindings.get(v)
        if value is None:
            return VarRef(v, ref.suffix + suffix) if suffix else ref
        suffix = ref.suffix + suffix
        if isinstance(value, VarRef):
            ref = value
        else:
            return f"{value}{suffix}"


def resolve_condition(c: Condition, bindings: Bindings, extra: Bindings = _EMPTY) -> Condition:
    """The condition with every bound variable replaced (2.3.7: all occurrences at once)."""
    args = c.args
    for a in args:
        if type(a) is VarRef:
            return Condition(c.name, tuple(resolve(x, bindings, extra) for x in args))
    return c


class Unifier:
    """Unification of conditions under one object types input."""

    __slots__ = ("types",)

    def __init__(self, types: ObjectTypes) -> None:
        self.types = types

    def _bind(self, v: Variable, value: Param, extra: dict[Variable, Param]) -> bool:
        typ = v.type
        if typ is not None:
            if type(value) is str:
                if not self.types.has_type(value, typ):
                    return False
            else:
                assert type(value) is VarRef
                w = value.variable
                if value.suffix:
                    return False
                if w.type is None:
                    extra[w] = VarRef(v)  # the free '*' variable takes the typed one
                    return True
                if w.type != typ:
                    return False
        extra[v] = value
        return True

    def unify_params(
        self, p: Param, q: Param, bindings: Bindings, extra: dict[Variable, Param]
    ) -> bool:
        """Unify two parameters, recording new bindings in ``extra``."""
        if p is Wildcard.ANY or q is Wildcard.ANY:
            return True
        p = resolve(p, bindings, extra)
        q = resolve(q, bindings, extra)
        if type(p) is str:
            if type(q) is str:
                return p == q
            p, q = q, p
        assert type(p) is VarRef
        if type(q) is str:
            s = p.suffix
            if s:
                if len(q) <= len(s) or not q.endswith(s):
                    return False
                return self._bind(p.variable, q[: len(q) - len(s)], extra)
            return self._bind(p.variable, q, extra)
        assert type(q) is VarRef
        if p.variable == q.variable:
            return p.suffix == q.suffix
        s1, s2 = p.suffix, q.suffix
        if s1 == s2:
            if p.variable.type is None:
                return self._bind(p.variable, VarRef(q.variable), extra)
            return self._bind(q.variable, VarRef(p.variable), extra)
        if s1.endswith(s2):  # v2 + s2 = v1 + x + s2
            return self._bind(q.variable, VarRef(p.variable, s1[: len(s1) - len(s2)]), extra)
        if s2.endswith(s1):
            return self._bind(p.variable, VarRef(q.variable, s2[: len(s2) - len(s1)]), extra)
        return False

    def unify(self, a: Condition, b: Condition, bindings: Bindings) -> dict[Variable, Param] | None:
        """New bindings that make ``a`` and ``b`` equal, or ``None`` if none exist."""
        if a.name != b.name or len(a.args) != len(b.args):
            return None
        extra: dict[Variable, Param] = {}
        for p, q in zip(a.args, b.args, strict=True):
            if not self.unify_params(p, q, bindings, extra):
                return None
        return extra

    def match_ground(
        self, pattern: Condition, atom: Condition, bindings: Bindings
    ) -> dict[Variable, Param] | None:
        """Bindings that make ``pattern`` equal the ground ``atom`` (2.3.1), or ``None``."""
        extra: dict[Variable, Param] = {}
        for p, q in zip(pattern.args, atom.args, strict=True):
            if type(p) is str:
                if p != q:
                    return None
            elif p is Wildcard.ANY:
                continue
            elif not self.unify_params(p, q, bindings, extra):
                return None
        return extra
