"""Reading PDDL files with the ``pddl`` package, every failure a placed ``PddlError``.

PDDL is case-insensitive, the package's grammar is not: keywords are lower-cased first
(``(:INIT`` in the IPC blocks tasks), which keeps every offset. Many IPC domains declare
``(:types ...)`` without ``:typing`` (miconic), which Fast Downward accepts; so does this reader,
by adding ``:typing`` to the requirements; and it writes out the empty precondition or effect
of an action that has none, which the package cannot read. A syntax error is placed where the
package's parser (lark) found it; a missing requirement names the construct that needs it;
anything else the package raises is placed at ``FILE:1:1``.
"""

from __future__ import annotations

import re
import sys
from collections.abc import Callable
from functools import cache
from typing import Any

from lark.exceptions import UnexpectedCharacters, UnexpectedInput, UnexpectedToken
from pddl.exceptions import PDDLMissingRequirementError
from pddl.parser import GRAMMAR_FILE
from pddl.parser.domain import DomainParser
from pddl.parser.problem import ProblemParser

from symbiont.language.lexer import Source
from symbiont.limits import limits, too_deep
from symbiont.pddl.errors import PddlError
from symbiont.pddl.places import PddlText

_WORD = re.compile(r"[^\s();]+")
_KEYWORD_WORDS = frozenset(
    """define domain problem and or not imply exists forall when either object number oneof
    assign increase decrease scale-up scale-down minimize maximize total-cost""".split()
)

REQUIREMENT_CONSTRUCTS: dict[str, tuple[str, tuple[str, ...]]] = {
    "typing": ("types", (":types",)),
    "equality": ("equality (= ...)", ("=",)),
    "negative-preconditions": ("negative preconditions (not ...)", ("not",)),
    "disjunctive-preconditions": ("disjunctive preconditions (or ...)", ("or", "imply")),
    "universal-preconditions": ("universal preconditions (forall ...)", ("forall",)),
    "existential-preconditions": ("existential preconditions (exists ...)", ("exists",)),
    "conditional-effects": ("conditional effects (when ...)", ("when",)),
    "non-deterministic": ("non-deterministic effects (oneof ...)", ("oneof",)),
    "numeric-fluents": ("numeric fluents", ("<", ">", "<=", ">=", "=", "increase", "decrease")),
    "action-costs": ("action costs (total-cost)", ("total-cost", ":functions")),
    "derived-predicates": ("derived predicates (:derived ...)", (":derived",)),
}
"""What each requirement the package may find missing allows: a description and the list
heads that write it, to place the error."""


def parse_domain(source: Source) -> Any:
    """The ``pddl.core.Domain`` of a domain file."""
    return _parse(source, DomainParser, _repaired(_lower_keywords(source.text)))


def parse_problem(source: Source) -> Any:
    """The ``pddl.core.Problem`` of a problem file."""
    return _parse(source, ProblemParser, _lower_keywords(source.text))


def _lower_keywords(text: str) -> str:
    def lower(m: re.Match[str]) -> str:
        word = m.group()
        folded = word.lower()
        return folded if word[0] == ":" or folded in _KEYWORD_WORDS else word

    return _WORD.sub(lower, text)


def _repaired(text: str) -> str:
    """``text`` with what Fast Downward takes and the package does not written out.

    ``:typing`` is added to the requirements when ``(:types`` is declared, and an action
    without ``:precondition`` or ``:effect`` gets an empty one (the package fails on it).
    Insertions keep every line; only columns after one on its line move.
    """
    lists = PddlText(Source("", text))
    inserts: list[tuple[int, str]] = []
    types = lists.section(":types")
    req = lists.section(":requirements")
    if types is not None and req is None:
        inserts.append((types.start, "(:requirements :typing) "))
    elif types is not None and req is not None:
        if not any(w.text in (":typing", ":adl") for w in req.words()):
            inserts.append((req.end - 1, " :typing"))
    for action in (s for s in lists.sections() if s.head == ":action"):
        keywords = {w.text: w.offset for w in action.words() if w.text.startswith(":")}
        if ":precondition" not in keywords:
            inserts.append((keywords.get(":effect", action.end - 1), ":precondition (and) "))
        if ":effect" not in keywords:
            inserts.append((action.end - 1, " :effect (and)"))
    for at, insert in sorted(inserts, reverse=True):
        text = text[:at] + insert + text[at:]
    return text


def _parse(source: Source, parser: Callable[[], Callable[[str], Any]], text: str) -> Any:
    # The package sets sys.tracebacklimit while it parses and may leave it set: restore it.
    depth = limits().max_nesting
    deep = too_deep(source.text, "pddl", depth)
    if deep is not None:
        raise source.error(
            PddlError,
            deep,
            f"expected lists nested at most {depth} deep, found deeper"
            " (SYMBIONT_MAX_NESTING sets the limit)",
        )
    saved = getattr(sys, "tracebacklimit", None)
    try:
        return parser()(text)
    except UnexpectedInput as e:
        raise _syntax_error(source, e) from None
    except PDDLMissingRequirementError as e:
        requirement = str(getattr(e.requirement, "value", e.requirement))
        what, heads = REQUIREMENT_CONSTRUCTS.get(requirement, (requirement, ()))
        lists = PddlText(source)
        raise lists.error(
            lists.find(heads, lists.root),
            f"unsupported PDDL: {what} (Symbiont reads STRIPS with typing)",
        ) from None
    except Exception as e:  # the package's own checks raise many kinds: none may escape
        message = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        raise PddlError(source.name, 1, 1, f"expected valid PDDL: {message}") from None
    finally:
        if saved is None:
            if hasattr(sys, "tracebacklimit"):
                del sys.tracebacklimit
        else:
            sys.tracebacklimit = saved


def _syntax_error(source: Source, e: UnexpectedInput) -> PddlError:
    line, col = e.line, e.column
    if not isinstance(line, int) or line < 1:
        line, col = source.place(len(source.text))
    if isinstance(e, UnexpectedToken):
        found = "end of file" if e.token.type == "$END" else repr(str(e.token))
        expected = e.expected
    elif isinstance(e, UnexpectedCharacters):
        m = _WORD.match(source.text, e.pos_in_stream or 0)
        found = repr(m.group() if m else e.char)
        expected = e.allowed or set()
    else:
        found, expected = "end of file", getattr(e, "expected", set()) or set()
    alternatives = sorted({_terminal_text(t) for t in expected})
    shown = ", ".join(alternatives[:6]) + (", ..." if len(alternatives) > 6 else "")
    want = f"one of {shown}" if len(alternatives) > 1 else shown or "valid PDDL"
    return PddlError(source.name, line, col, f"expected {want}, found {found}")


def _terminal_text(name: str) -> str:
    special = {"NAME": "a name", "NUMBER": "a number", "$END": "end of file"}
    if name in special:
        return special[name]
    literal = _terminals().get(name)
    return repr(literal) if literal is not None else name.lower()


@cache
def _terminals() -> dict[str, str]:
    """Terminal names of the package's grammar and the literal text each stands for."""
    text = GRAMMAR_FILE.read_text(encoding="utf-8")
    return dict(re.findall(r'^([A-Z_]+)\s*:\s*"([^"]*)"', text, re.MULTILINE))
