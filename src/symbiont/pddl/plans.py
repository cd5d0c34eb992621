"""PDDL plans read back into the job's actions, through the names of the export.

A plan file holds one ``(action arg ...)`` per step, as Fast Downward and pyperplan write them,
in any case, with ``;`` comments (Fast Downward's ``; cost = 119 (unit cost)``). The actions of an
export have no parameters, so a step with arguments, or a name the export did not make, is an
error at its place. Goal actions stand for no step of the job and are dropped.
"""

from __future__ import annotations

import re

from symbiont.language.lexer import Source
from symbiont.pddl.errors import PddlError
from symbiont.pddl.export import ExportedAction, ExportNames

_STEP = re.compile(r"\(\s*([^\s()]+)([^()]*)\)")


def read_plan(source: Source, names: ExportNames) -> tuple[ExportedAction, ...]:
    """The job's actions of a PDDL plan, in order."""
    text = re.sub(r";[^\n]*", lambda m: " " * len(m.group()), source.text)
    out: list[ExportedAction] = []
    at = 0
    for m in _STEP.finditer(text):
        _check_between(source, text, at, m.start())
        at = m.end()
        action = names.action(m.group(1))
        if action is None:
            raise source.error(
                PddlError, m.start(1), f"expected an action of the export, found {m.group(1)!r}"
            )
        if m.group(2).strip():
            arg = m.start(2) + len(m.group(2)) - len(m.group(2).lstrip())
            raise source.error(
                PddlError, arg, f"expected ')' after {m.group(1)} (it has no parameters)"
            )
        if action.header is not None:
            out.append(action)
    _check_between(source, text, at, len(text))
    return tuple(out)


def _check_between(source: Source, text: str, start: int, end: int) -> None:
    gap = text[start:end]
    if gap.strip():
        offset = start + len(gap) - len(gap.lstrip())
        raise source.error(PddlError, offset, f"expected '(action)', found {gap.strip()[:20]!r}")
