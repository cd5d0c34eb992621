"""The finite universe of ground terms of a job (``docs/decisions.md``), which the grounding
(``planning/grounding.py``) and the breadth-first referee of the differential tests range over.

The report's language builds names from strings (2.3.7: ``*loc>Hover_pos``), so its ground
task is infinite; the universe is the constants written in the state, the goal, the rules and
the object types (2.2.4), every name that stripping a rule's text off one of them leaves, and
those names with one rule text appended.
"""

from __future__ import annotations

from collections.abc import Iterator

from symbiont.language.terms import Condition, VarRef
from symbiont.planning.problem import PlanningProblem
from symbiont.values import frozen


@frozen
class Universe:
    """The finite universe of ground terms of a job (``docs/decisions.md``)."""

    terms: frozenset[str]
    texts: frozenset[str]
    """The literal texts the rules write after variables, and what is left of one such text
    after another is taken off its end."""
    complete: bool
    """No rule builds names and every ``*`` variable occurs in a precondition."""
    ordered: tuple[str, ...] = ()
    """``terms`` sorted: what a free variable ranges over, in an order that does not depend on
    the interpreter's string hashing, so that every planner is deterministic."""


def universe(problem: PlanningProblem) -> Universe:
    """The constants of the job, what stripping rule texts leaves of them, plus one text more."""
    constants: dict[str, None] = {}
    written: dict[str, None] = {}
    complete = True
    for c in _conditions(problem):
        for a in c.args:
            if type(a) is str:
                constants.setdefault(a)
            elif type(a) is VarRef and a.suffix:
                written.setdefault(a.suffix)
                complete = False
    for objects in problem.types.objects_of.values():
        constants.update(dict.fromkeys(objects))
    for op in problem.rules:
        in_pre = {v for p in op.preconditions for v in p.variables()}
        if any(v.type is None and v not in in_pre for v in op.variables()):
            complete = False
    texts = set(written)
    texts.update(s[: len(s) - len(t)] for s in written for t in written if s != t and s.endswith(t))
    stripped: set[str] = set()
    todo = list(constants)
    while todo:
        name = todo.pop()
        if name in stripped:
            continue
        stripped.add(name)
        todo.extend(
            name[: len(name) - len(t)] for t in texts if len(name) > len(t) and name.endswith(t)
        )
    terms = stripped | {c + t for c in stripped for t in texts}
    return Universe(frozenset(terms), frozenset(texts), complete, tuple(sorted(terms)))


def _conditions(problem: PlanningProblem) -> Iterator[Condition]:
    yield from problem.state
    yield problem.goal
    for op in problem.rules:
        yield op.header
        yield from op.preconditions
        yield from op.add_list
        yield from op.delete_list
