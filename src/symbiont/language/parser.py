"""Parsers for the five inputs of the Job Planner (2.2).

* ``parse_rules``   action operator rules, the BNF of 2.2.1
* ``parse_state``   environmental state, ``(condition)1+`` (2.2.3); conditions are ground
* ``parse_goal``    goal condition, one ``condition`` (2.2.2)
* ``parse_types``   object types (2.2.4): one ``OBJECT TYPE`` pair per line (our format;
                    the report gives none)
* ``parse_difficulties``  condition difficulties, ``(identifier)0+`` (2.2.5)

Each takes a ``Source`` and returns domain values; a malformed input raises the matching
``InputError`` subclass with ``FILE:LINE:COL: expected ..., found ...``.

Variables inside a rule: the name of ``*loc>Hover_pos`` is the longest name of another
``*`` parameter of the same rule that begins it (``*loc``), and the rest is literal text --
exactly the "replace only the exact character string" of 2.3.7. Names are compared
case-insensitively (Appendix A writes ``Grasped(*Object)`` for the variable ``*object``).
A ``#`` parameter names a type of the object types input, followed optionally by text.
"""

from __future__ import annotations

from symbiont.errors import (
    ConditionSyntaxError,
    DifficultiesSyntaxError,
    InputError,
    RuleSyntaxError,
    TypesSyntaxError,
)
from symbiont.language.lexer import (
    Source,
    Token,
    TokenKind,
    describe_char,
    forbidden_char,
    forbidden_reason,
)
from symbiont.language.terms import (
    Condition,
    ObjectTypes,
    Occurrence,
    Operator,
    Param,
    RuleSet,
    SourcePlace,
    Variable,
    VarRef,
    Wildcard,
)
from symbiont.values import frozen

KEYWORDS = ("PRECONDITIONS:", "DELETE_LIST:", "ADD_LIST:", "END")
_WORD, _LPAREN, _COMMA, _RPAREN, _EOF = (
    TokenKind.WORD, TokenKind.LPAREN, TokenKind.COMMA, TokenKind.RPAREN, TokenKind.EOF
)  # fmt: skip
_LISTS = ("PRECONDITIONS", "DELETE_LIST", "ADD_LIST")


_RawParam = Token
"""A parameter as read: its token (its ``text`` and ``offset``)."""


@frozen
class _RawCondition:
    name: str
    params: tuple[_RawParam, ...]
    offset: int


class _Reader:
    """Recursive descent over the tokens of one source."""

    def __init__(self, source: Source, error: type[InputError]) -> None:
        self.source = source
        self.error_kind = error
        self.tokens = source.tokens()
        self.i = 0

    @property
    def peek(self) -> Token:
        return self.tokens[self.i]

    def advance(self) -> Token:
        tok = self.tokens[self.i]
        if tok.kind is not TokenKind.EOF:
            self.i += 1
        return tok

    def fail(self, offset: int, message: str) -> InputError:
        return self.source.error(self.error_kind, offset, message)

    def expected(self, what: str, tok: Token | None = None) -> InputError:
        tok = tok or self.peek
        return self.fail(tok.offset, f"expected {what}, found {tok.describe()}")

    def identifier(self, tok: Token, what: str) -> str:
        text = tok.text
        bad = forbidden_char(text)
        if bad >= 0:
            raise self.fail(
                tok.offset + bad,
                f"expected {what}, found the character {describe_char(text[bad])}"
                f" in {text!r} ({forbidden_reason(text[bad])})",
            )
        return text

    def parameter(self, tok: Token) -> _RawParam:
        text = tok.text
        if text == "-":
            return tok
        start = 1 if text[0] in "*#" else 0
        if start and len(text) == 1:
            raise self.fail(tok.offset, f"expected a name after {text!r}, found nothing")
        bad = forbidden_char(text, start)
        if bad >= 0:
            raise self.fail(
                tok.offset + bad,
                f"expected a parameter, found the character {describe_char(text[bad])}"
                f" in {text!r} ({forbidden_reason(text[bad], in_parameter=True)})",
            )
        return tok

    def condition(self, what: str = "a condition") -> _RawCondition:
        # the reader's position kept in a local, read and moved as ``peek``/``advance`` do
        # (the hot loop of reading the rules: start-up, issue 9)
        tokens = self.tokens
        i = self.i
        tok = tokens[i]
        if tok.kind is not _WORD or tok.text in KEYWORDS:
            raise self.expected(what)
        self.i = i = i + 1
        name = self.identifier(tok, what)
        params: list[_RawParam] = []
        if tokens[i].kind is _LPAREN:
            i += 1
            while True:
                p = tokens[i]
                if p.kind is not _WORD:
                    self.i = i
                    raise self.expected(f"a parameter of {name}")
                if p.text in KEYWORDS:  # 'B( END': not a parameter but an unclosed '('
                    raise self.fail(
                        p.offset, f"expected a parameter of {name}, found the keyword {p.text!r}"
                    )
                i += 1
                params.append(self.parameter(p))
                sep = tokens[i]
                if sep.kind is _RPAREN:
                    i += 1
                    break
                if sep.kind is not _COMMA:
                    self.i = i if sep.kind is _EOF else i + 1
                    raise self.expected(f"',' or ')' in the parameters of {name}", sep)
                i += 1
            self.i = i
            if tokens[i].kind is _LPAREN:
                raise self.expected(f"the end of {name}(...)")
        return _RawCondition(name, tuple(params), tok.offset)

    def keyword(self, word: str, context: str) -> Token:
        tok = self.peek
        if tok.kind is not TokenKind.WORD or tok.text != word:
            raise self.expected(f"{word!r} {context}")
        return self.advance()

    def conditions_until_end(self, list_name: str, header: str) -> list[_RawCondition]:
        out: list[_RawCondition] = []
        tokens = self.tokens
        what = ""
        while True:
            tok = tokens[self.i]
            if tok.kind is _WORD and tok.text == "END":
                self.i += 1
                return out
            if tok.kind is _EOF or (tok.kind is _WORD and tok.text in KEYWORDS):
                raise self.expected(f"'END' to close the {list_name} of {header}")
            what = what or f"a condition or 'END' in the {list_name} of {header}"
            out.append(self.condition(what))


def _place(source: Source, offset: int) -> SourcePlace:
    line, col = source.place(offset)
    return SourcePlace(source.name, line, col)


class _ParamBuilder:
    """Turns raw parameter text into ``Param`` values for one rule (or one goal)."""

    def __init__(
        self,
        source: Source,
        error: type[InputError],
        raws: list[_RawParam],
        types: ObjectTypes | None,
    ) -> None:
        self.source = source
        self.error = error
        self.types = types
        names = {r.text[1:].casefold() for r in raws if r.text.startswith("*")}
        # A name is a variable of its own unless another name of the rule begins it (2.3.7).
        self.bases = sorted(
            (n for n in names if not any(o != n and n.startswith(o) for o in names)),
            key=len,
            reverse=True,
        )
        self.type_names = sorted(types.objects_of, key=len, reverse=True) if types else []

    def build(self, raw: _RawParam) -> tuple[Param, str]:
        """The parameter and, for a variable, the spelling of its name."""
        text = raw.text
        first = text[0]
        if first != "*" and first != "#" and text != "-":
            return text, ""  # a constant: most parameters
        if text == "-":
            return Wildcard.ANY, ""
        if first == "*":
            ident = text[1:]
            folded = ident.casefold()
            base = next(b for b in self.bases if folded.startswith(b))
            spelling = ident[: len(base)]
            var = Variable(base, None, 0, spelling)
            return VarRef(var, ident[len(base) :]), spelling
        if text[0] == "#":
            ident = text[1:]
            if self.types is None or not self.types:
                why = "none was given" if self.types is None else "it names no types"
                raise self.source.error(
                    self.error,
                    raw.offset,
                    f"expected a constant or '*' variable, found {text!r}: '#' parameters"
                    f" need an object types input (2.2.4), and {why}",
                )
            typ = next((t for t in self.type_names if ident.startswith(t)), None)
            if typ is None:
                known = ", ".join(sorted(self.types.objects_of)[:8])
                raise self.source.error(
                    self.error,
                    raw.offset,
                    f"expected a known object type after '#', found {ident!r} (types: {known})",
                )
            return VarRef(Variable(typ, typ, 0, typ), ident[len(typ) :]), typ
        return text, ""


def _build_condition(
    raw: _RawCondition, builder: _ParamBuilder, part: str, occurrences: list[Occurrence]
) -> Condition:
    args: list[Param] = []
    for rp in raw.params:
        param, spelling = builder.build(rp)
        if isinstance(param, VarRef):
            occurrences.append(
                Occurrence(param.variable, spelling, _place(builder.source, rp.offset), part)
            )
        args.append(param)
    return Condition(raw.name, tuple(args))


def parse_rules(source: Source, types: ObjectTypes | None = None) -> RuleSet:
    """Parse ``operator_rules ::= {operator_decl}1+`` (2.2.1)."""
    r = _Reader(source, RuleSyntaxError)
    operators: list[Operator] = []
    if r.peek.kind is TokenKind.EOF:
        raise r.expected("an operator declaration")
    while r.peek.kind is not TokenKind.EOF:
        raw_header = r.condition("an operator name")
        header_text = f"{raw_header.name}" + (
            f"({','.join(p.text for p in raw_header.params)})" if raw_header.params else ""
        )
        if r.peek.kind is TokenKind.WORD and r.peek.text == ":":
            r.advance()  # 2.3.7 writes 'Place(*object,*loc):  PRECONDITIONS:'
        r.keyword("PRECONDITIONS:", f"after the operator name {header_text}")
        lists = [r.conditions_until_end("PRECONDITIONS list", header_text)]
        r.keyword("DELETE_LIST:", f"after the PRECONDITIONS of {header_text}")
        lists.append(r.conditions_until_end("DELETE_LIST", header_text))
        r.keyword("ADD_LIST:", f"after the DELETE_LIST of {header_text}")
        lists.append(r.conditions_until_end("ADD_LIST", header_text))

        raws = [*raw_header.params, *(p for lst in lists for c in lst for p in c.params)]
        builder = _ParamBuilder(source, RuleSyntaxError, raws, types)
        occ: list[Occurrence] = []
        header = _build_condition(raw_header, builder, "header", occ)
        pre, dele, add = (
            tuple(_build_condition(c, builder, part, occ) for c in lst)
            for lst, part in zip(lists, _LISTS, strict=True)
        )
        operators.append(
            Operator(
                header,
                pre,
                dele,
                add,
                len(operators),
                _place(source, raw_header.offset),
                tuple(occ),
            )
        )
    return RuleSet(tuple(operators))


def parse_state(source: Source) -> tuple[Condition, ...]:
    """Parse ``environmental_state ::= (condition)1+`` (2.2.3); every parameter a constant."""
    r = _Reader(source, ConditionSyntaxError)
    if r.peek.kind is TokenKind.EOF:
        raise r.expected("a condition")
    out: dict[Condition, None] = {}
    while r.peek.kind is not TokenKind.EOF:
        raw = r.condition()
        for p in raw.params:
            if p.text == "-" or p.text[0] in "*#":
                raise r.fail(
                    p.offset,
                    f"expected a constant in the environmental state, found {p.text!r}",
                )
        out.setdefault(Condition(raw.name, tuple(p.text for p in raw.params)))
    return tuple(out)


def parse_goal(source: Source, types: ObjectTypes | None = None) -> Condition:
    """Parse ``goal_condition ::= condition`` (2.2.2): exactly one condition."""
    r = _Reader(source, ConditionSyntaxError)
    raw = r.condition("a goal condition")
    if r.peek.kind is not TokenKind.EOF:
        raise r.expected("the end of the goal (a goal is one condition)")
    builder = _ParamBuilder(source, ConditionSyntaxError, list(raw.params), types)
    return _build_condition(raw, builder, "goal", [])


def parse_types(source: Source) -> ObjectTypes:
    """Parse the object types: one ``OBJECT TYPE`` pair per line, blank lines allowed."""
    pairs: list[tuple[str, str]] = []
    offset = 0
    for line_text in source.text.splitlines(keepends=True):
        words = line_text.split()
        if words:
            start = offset + (len(line_text) - len(line_text.lstrip()))
            if len(words) != 2:
                raise source.error(
                    TypesSyntaxError,
                    start,
                    f"expected 'OBJECT TYPE' (two identifiers), found {len(words)}"
                    f" word{'s' if len(words) != 1 else ''}",
                )
            for w in words:
                bad = forbidden_char(w)
                if bad >= 0:
                    at = offset + line_text.index(w) + bad
                    raise source.error(
                        TypesSyntaxError,
                        at,
                        f"expected an identifier, found the character {describe_char(w[bad])}"
                        f" in {w!r} ({forbidden_reason(w[bad])})",
                    )
            pairs.append((words[0], words[1]))
        offset += len(line_text)
    return ObjectTypes.from_pairs(pairs)


def parse_difficulties(source: Source) -> tuple[str, ...]:
    """Parse ``difficult_conditions ::= (identifier)0+`` (2.2.5): condition names."""
    r = _Reader(source, DifficultiesSyntaxError)
    out: dict[str, None] = {}
    while r.peek.kind is not TokenKind.EOF:
        tok = r.advance()
        if tok.kind is TokenKind.LPAREN:
            raise r.expected("the name of a difficult condition (no parameters)", tok)
        if tok.kind is not TokenKind.WORD:
            raise r.expected("the name of a difficult condition", tok)
        out.setdefault(r.identifier(tok, "the name of a difficult condition"))
    return tuple(out)


def parse_plan(source: Source) -> tuple[Condition, ...]:
    """A plan: one action (a ground operator header) per line, as in Appendix B.

    A leading plan number and the header line ``Plan Number  Task Description`` that
    ``symbiont plan`` prints are skipped, so its text output reads back as it is.
    """
    out: list[Condition] = []
    offset = 0
    for line_text in source.text.splitlines(keepends=True):
        body = line_text.strip()
        start = offset + len(line_text) - len(line_text.lstrip())
        offset += len(line_text)
        if not body or body.split() == ["Plan", "Number", "Task", "Description"]:
            continue
        number, _, rest = body.partition(" ")
        if number.isdigit() and rest.strip():
            start += len(line_text.lstrip()) - len(line_text.lstrip()[len(number) :].lstrip())
            body = rest.strip()
        line, col = source.place(start)
        try:  # the line alone: padding it to its place made reading a plan quadratic
            action = parse_goal(Source(source.name, body))
        except ConditionSyntaxError as e:
            raise ConditionSyntaxError(
                e.file, line + e.line - 1, (col + e.col - 1) if e.line == 1 else e.col, e.message
            ) from None
        if not action.is_ground:
            raise source.error(
                ConditionSyntaxError, start, f"expected a ground action, found {action}"
            )
        out.append(action)
    return tuple(out)
