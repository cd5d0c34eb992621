"""``symbiont check``: warnings about rules that load but probably do not mean what they say.

* a variable written with different capitals in one rule (Appendix A's ``Grasped(*Object)``
  for ``*object``): names match case-insensitively, so it works, but say so;
* a ``*`` variable that appears in one place only (``-`` says "anything" more plainly);
* a variable read as a shorter variable plus text (``*object`` where the rule also has
  ``*obj`` is ``*obj`` followed by ``ect``, by the substring rule of 2.3.7);
* an effect that can never be instantiated: a ``-`` in an ADD LIST, or a ``*`` variable of
  the header, ADD or DELETE LIST that neither the matched goal nor any precondition binds
  when the rule is chosen for one of its ADD conditions; a rule with an empty ADD LIST,
  which no goal can ever select;
* a difficult condition (2.2.5) that no rule mentions;
* a condition of the state (2.2.3) or the goal whose name no rule mentions
  (``unknown_conditions``: ``Handemtpy`` for ``Handempty``), with the nearest name a rule
  does use.
"""

from __future__ import annotations

import difflib
import re
from collections.abc import Iterable
from dataclasses import dataclass

from symbiont.language.lexer import Source
from symbiont.language.terms import (
    Condition,
    Occurrence,
    Operator,
    RuleSet,
    SourcePlace,
    Variable,
    VarRef,
    Wildcard,
)


@dataclass(frozen=True, slots=True)
class LintWarning:
    place: SourcePlace | None
    rule: str
    message: str

    def __str__(self) -> str:
        where = f"{self.place}: " if self.place else ""
        return f"{where}warning: {self.rule}: {self.message}"


def _vars(conditions: Iterable[Condition]) -> set[Variable]:
    return {v for c in conditions for v in c.variables()}


def lint_rules(rules: RuleSet, difficulties: Iterable[str] = ()) -> list[LintWarning]:
    out: list[LintWarning] = []
    for op in rules:
        out.extend(_lint_operator(op))
    mentioned = {c.name for op in rules for c in (*op.preconditions, *op.add_list, *op.delete_list)}
    for d in difficulties:
        if d not in mentioned:
            out.append(LintWarning(None, "difficulties", f"{d!r} is not a condition of any rule"))
    return out


def unknown_conditions(
    rules: RuleSet, conditions: Iterable[Condition], source: Source | None, what: str
) -> list[LintWarning]:
    """A warning for each condition whose name no rule mentions (in a header's conditions,
    PRECONDITIONS, ADD or DELETE LIST): no rule can use it or change it, so it is probably
    a typo; placed at its first occurrence in ``source`` (``what`` names the input: state,
    goal)."""
    mentioned = {c.name for op in rules for c in (*op.preconditions, *op.add_list, *op.delete_list)}
    lowered = {m.lower(): m for m in mentioned}
    out: list[LintWarning] = []
    for name in dict.fromkeys(c.name for c in conditions):
        if name in mentioned:
            continue
        near = lowered.get(name.lower()) or next(
            iter(difflib.get_close_matches(name, sorted(mentioned), n=1, cutoff=0.75)), None
        )
        hint = f" (did you mean {near}?)" if near else ""
        place = None
        if source is not None:
            found = re.search(rf"(?<![A-Za-z0-9_]){re.escape(name)}(?![A-Za-z0-9_])", source.text)
            if found is not None:
                line, col = source.place(found.start())
                place = SourcePlace(source.name, line, col)
        message = f"no rule mentions the condition {name}: no rule can use or change it{hint}"
        out.append(LintWarning(place, what, message))
    return out


def _lint_operator(op: Operator) -> list[LintWarning]:
    out: list[LintWarning] = []
    rule = str(op.header)
    by_var: dict[Variable, list[Occurrence]] = {}
    for occ in op.occurrences:
        by_var.setdefault(occ.variable, []).append(occ)
    for var, occs in by_var.items():
        first = occs[0]
        for occ in occs[1:]:
            if occ.spelling != first.spelling:
                out.append(
                    LintWarning(
                        occ.place,
                        rule,
                        f"{var.prefix}{occ.spelling} (line {occ.place.line}) and"
                        f" {var.prefix}{first.spelling} (line {first.place.line}) are one"
                        " variable: names are compared ignoring case",
                    )
                )
        if var.type is None and len(occs) == 1:
            out.append(
                LintWarning(
                    first.place,
                    rule,
                    f"*{first.spelling} appears in one place only; if any value will do, write '-'",
                )
            )
    out.extend(_lint_prefixes(op, rule))
    out.extend(_lint_instantiation(op, rule))
    return out


def _lint_prefixes(op: Operator, rule: str) -> list[LintWarning]:
    out = []
    conditions = (op.header, *op.preconditions, *op.delete_list, *op.add_list)
    places = {occ.variable: occ.place for occ in op.occurrences}
    for c in conditions:
        for a in c.args:
            if isinstance(a, VarRef) and a.suffix[:1].isalnum():
                out.append(
                    LintWarning(
                        places.get(a.variable, op.place),
                        rule,
                        f"{a} in {c} is read as {a.variable} followed by {a.suffix!r}"
                        " (2.3.7 replaces the variable's name as a substring)",
                    )
                )
    return out


_SHOWN = 8
"""At most this many conditions or variables named in one warning, then how many more."""


def _some(names: list[str]) -> str:
    """``names`` joined, the first ``_SHOWN`` of a longer list and the number left out."""
    if len(names) <= _SHOWN:
        return ", ".join(names)
    return f"{', '.join(names[:_SHOWN])} and {len(names) - _SHOWN} more"


def _lint_instantiation(op: Operator, rule: str) -> list[LintWarning]:
    if not op.add_list:
        return [LintWarning(op.place, rule, "the ADD_LIST is empty, so no goal selects this rule")]
    out = []
    places: dict[Variable, SourcePlace] = {}
    for occ in op.occurrences:
        places.setdefault(occ.variable, occ.place)
    for a in op.add_list:
        if Wildcard.ANY in a.args:
            out.append(
                LintWarning(
                    op.place,
                    rule,
                    f"the ADD LIST condition {a} can never be instantiated: '-' is not a value",
                )
            )
    pre_vars = _vars(op.preconditions)
    # Each distinct effect's untyped variables that no precondition binds, found once: a rule
    # with thousands of ADD LIST lines (a pasted line repeated) is linted in linear time, and
    # a condition written twice is named once (bad input, issue 15).
    loose: list[tuple[Condition, set[Variable]]] = []
    for c in dict.fromkeys((op.header, *op.add_list, *op.delete_list)):
        unbound = {v for v in c.variables() if v.type is None and v not in pre_vars}
        if unbound:
            loose.append((c, unbound))
    found: dict[frozenset[Variable], tuple[list[Variable], list[str]]] = {}
    for a in dict.fromkeys(op.add_list):
        if Wildcard.ANY in a.args or not loose:
            continue
        key = frozenset(v for v in a.variables() if v.type is None)
        if key not in found:  # what the goal leaves unbound: the same for the same variables
            free: dict[Variable, None] = {}
            stuck: list[str] = []
            for c, unbound in loose:
                if not unbound <= key:
                    stuck.append(str(c))
                    free.update(dict.fromkeys(v for v in c.variables() if v in unbound - key))
            found[key] = (list(free), stuck)
        free_vars, stuck = found[key]
        if free_vars:
            names = _some(list(map(str, free_vars)))
            verb = "is" if len(free_vars) == 1 else "are"
            out.append(
                LintWarning(
                    places.get(free_vars[0], op.place),
                    rule,
                    f"chosen for a goal matching {a}, {names} {verb} bound by neither the goal"
                    f" nor a precondition, so {_some(stuck)} can never be instantiated",
                )
            )
    return out
