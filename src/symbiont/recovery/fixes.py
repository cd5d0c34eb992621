"""Problem events P and plan fixes FX (3.3), read from a job's ``recovery.toml``.

The report: let P = {p_1 .. p_j} be the problem events the Automated Monitor can detect and
recover from, and FX = {F_1 .. F_j} their plan fixes, F_i = {t_i0, t_i1, ...} "the list of
subtasks to be instantiated, then inserted into the plan". The file lists the events in
order; recovery uses the first one recognised whose repaired plan replays::

    [[events]]
    name = "dropped(*object)"                # the problem event p_i
    when = "Grasped(*object)"                # recognised when this EMT condition fails ...
    check = ["continuing", "precondition"]   # ... at these checks (default: all three)
    fix = ["Find(*object)", "Move_Arm(Curr_Loc,*object:Hover_pos)", "Grasp(*object)"]  # F_i

    [[events]]
    name = "missed(*object)"
    when = "Grasped(*object)"
    check = "add"                            # the ADD LIST does not hold after the subtask
    during = "Grasp(*object)"                # optional: only in a subtask matching this
    fix = ["Move_Arm(Curr_Loc,*object:Hover_pos)", "Grasp(*object)"]

Every string is a condition in the report's language (2.2.1), read by its parser. The ``*``
variables of one event are one scope, as those of one rule: ``*object:Hover_pos`` is the
variable ``*object`` followed by ``:Hover_pos`` because the event also writes ``*object``
(2.3.7). Recognising an event binds the variables of ``when`` from the violated condition's
parameters (``Unifier.match_ground``, as 2.3.1 binds a goal to the world), then those of
``during`` from the interrupted subtask; the fix and the event's name are instantiated with
``resolve_condition`` -- every occurrence at once, as 2.3.7 instantiates a rule. So every
variable of ``name`` and ``fix`` must occur in ``when`` or ``during``, and a fix's subtasks
cannot hold ``-``. A malformed file raises ``RecoveryFileError`` at its place.
"""

from __future__ import annotations

import enum
import re
import tomllib
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

from symbiont.errors import ConditionSyntaxError, RecoveryFileError
from symbiont.language.lexer import Source
from symbiont.language.parser import parse_goal
from symbiont.language.terms import (
    Condition,
    ObjectTypes,
    Param,
    RuleSet,
    SourcePlace,
    Variable,
    VarRef,
    Wildcard,
)
from symbiont.planning.unify import Bindings, Unifier, resolve_condition


class ConditionCheck(enum.Enum):
    """Which check of an EMT row found a condition not holding (3.2.1)."""

    PRECONDITION = "precondition"
    """Before the subtask starts: one of its PRECONDITIONS does not hold."""
    CONTINUING = "continuing"
    """While the subtask runs: one of its CONTINUING CONDITIONS stops holding."""
    ADD_LIST = "add"
    """After the subtask ends: one of its ADD LIST conditions does not hold (it ran, but did
    not achieve it -- "object not grasped as expected")."""


ALL_CHECKS = frozenset(ConditionCheck)


@dataclass(frozen=True, slots=True)
class PlanFix:
    """F_i: the subtasks to instantiate and insert into the plan, in order (3.3)."""

    actions: tuple[Condition, ...]

    def instantiate(self, bindings: Bindings) -> tuple[Condition, ...]:
        """The subtasks with the event's bindings substituted (2.3.7)."""
        return tuple(resolve_condition(a, bindings) for a in self.actions)

    def __str__(self) -> str:
        return ", ".join(map(str, self.actions))


@dataclass(frozen=True, slots=True)
class ProblemEvent:
    """p_i: a problem event, how the Monitor recognises it, and its plan fix F_i."""

    name: Condition
    """The event, ``dropped(*object)``; instantiated it names what happened."""
    when: Condition
    """Recognised when an EMT condition matching this pattern does not hold."""
    fix: PlanFix
    checks: frozenset[ConditionCheck] = ALL_CHECKS
    """The checks at which a failing ``when`` means this event."""
    during: Condition | None = None
    """If given, recognised only while a subtask matching this pattern is interrupted."""
    place: SourcePlace | None = field(default=None, compare=False)

    def __post_init__(self) -> None:
        problem = event_problem(self.name, self.when, self.during, self.fix.actions, self.checks)
        if problem is not None:
            where = self.place or SourcePlace("<ProblemEvent>", 1, 1)
            raise RecoveryFileError(where.file, where.line, where.col, problem[0])

    def recognise(
        self,
        violated: Condition,
        check: ConditionCheck,
        subtask: Condition | None,
        unifier: Unifier,
    ) -> dict[Variable, Param] | None:
        """The bindings under which ``violated`` at ``check`` during ``subtask`` is this
        event, or ``None`` if it is not."""
        if check not in self.checks or not _same_shape(self.when, violated):
            return None
        bindings = unifier.match_ground(self.when, violated, {})
        if bindings is None or self.during is None:
            return bindings
        if subtask is None or not _same_shape(self.during, subtask):
            return None
        more = unifier.match_ground(self.during, subtask, bindings)
        return None if more is None else {**bindings, **more}


@dataclass(frozen=True, slots=True)
class RecognisedEvent:
    """An event of P recognised from a violated condition, with its fix instantiated."""

    event: ProblemEvent
    name: Condition
    """The event's name, instantiated: ``dropped(Lever)``."""
    fix: tuple[Condition, ...]
    """Its plan fix, instantiated: ``Find(Lever)``, ``Move_Arm(Curr_Loc,Lever:Hover_pos)``, ..."""

    @property
    def ground(self) -> bool:
        """Whether every subtask of the fix is a ground action (a ``-`` in the violated
        condition can leave a variable unbound)."""
        return all(a.is_ground for a in self.fix)


@dataclass(frozen=True, slots=True)
class PlanFixes:
    """P and FX: the problem events the Monitor can recover from, in file order (3.3)."""

    events: tuple[ProblemEvent, ...] = ()
    source: str = ""

    def __iter__(self) -> Iterator[ProblemEvent]:
        return iter(self.events)

    def __len__(self) -> int:
        return len(self.events)

    def recognise(
        self,
        violated: Condition,
        check: ConditionCheck,
        subtask: Condition | None,
        unifier: Unifier,
    ) -> Iterator[RecognisedEvent]:
        """Every event that ``violated`` at ``check`` during ``subtask`` is, in file order."""
        for event in self.events:
            bindings = event.recognise(violated, check, subtask, unifier)
            if bindings is not None:
                name = resolve_condition(event.name, bindings)
                yield RecognisedEvent(event, name, event.fix.instantiate(bindings))


def event_problem(
    name: Condition,
    when: Condition,
    during: Condition | None,
    fix: tuple[Condition, ...],
    checks: frozenset[ConditionCheck],
) -> tuple[str, Condition, str] | None:
    """What is wrong with an event, if anything: the message, the condition concerned and
    the text to point at in it (``''`` for the whole condition)."""
    if not fix:
        return "expected at least one subtask in the plan fix, found none", name, ""
    if not checks:
        return "expected at least one check, found none", name, ""
    bound = {v for c in (when, during) if c is not None for v in c.variables()}
    for c in (name, *fix):
        for v in c.variables():
            if v not in bound:
                where = "'when' or 'during'" if during is not None else "'when'"
                return (
                    f"expected {v} in {c} to occur in {where}, from which it is bound,"
                    f" found it only here",
                    c,
                    str(v),
                )
    for c in fix:
        if Wildcard.ANY in c.args:
            return f"expected a ground action in the plan fix, found '-' in {c}", c, "-"
    return None


def _same_shape(pattern: Condition, atom: Condition) -> bool:
    return pattern.name == atom.name and len(pattern.args) == len(atom.args)


def one_scope(conditions: list[Condition]) -> list[Condition]:
    """Read the ``*`` parameters of several conditions as those of one rule (2.3.7).

    The parser reads each condition on its own, so ``*object:Hover_pos`` alone is one
    variable; with ``*object`` written elsewhere in the event it is ``*object`` followed by
    ``:Hover_pos`` -- the parser's own rule: a parameter's variable is the longest name of
    another ``*`` parameter that begins it.
    """
    written = {
        _written(a)
        for c in conditions
        for a in c.args
        if type(a) is VarRef and a.variable.type is None
    }
    names = {w.casefold() for w in written}
    bases = sorted(
        (n for n in names if not any(o != n and n.startswith(o) for o in names)),
        key=len,
        reverse=True,
    )

    def split(a: Param) -> Param:
        if type(a) is not VarRef or a.variable.type is not None:
            return a
        ident = _written(a)
        base = next(b for b in bases if ident.casefold().startswith(b))
        return VarRef(Variable(base, None, 0, ident[: len(base)]), ident[len(base) :])

    return [Condition(c.name, tuple(split(a) for a in c.args)) for c in conditions]


def _written(a: VarRef) -> str:
    """The text of a ``*`` parameter after the ``*``, as written."""
    return (a.variable.spelling or a.variable.name) + a.suffix


# Reading the file ------------------------------------------------------------------------

_TOP_KEYS = ("events",)
_EVENT_KEYS = ("name", "when", "check", "during", "fix")
_CHECKS = {c.value: c for c in ConditionCheck}


def read_plan_fixes(
    path: Path | str, types: ObjectTypes | None = None, rules: RuleSet | None = None
) -> PlanFixes:
    """Read a recovery file; a malformed one raises ``RecoveryFileError`` at its place.

    With ``rules``, every subtask of a fix (and every ``during``) must name an operator
    rule and have as many parameters as its header.
    """
    return parse_plan_fixes(Source.read(path, RecoveryFileError), types, rules)


def parse_plan_fixes(
    source: Source, types: ObjectTypes | None = None, rules: RuleSet | None = None
) -> PlanFixes:
    try:
        data = tomllib.loads(source.text)
    except tomllib.TOMLDecodeError as e:
        m = re.search(r"\(at line (\d+), column (\d+)\)$", str(e))
        line, col = (int(m.group(1)), int(m.group(2))) if m else source.place(len(source.text))
        msg = re.sub(r"\s*\(at (line \d+, column \d+|end of document)\)$", "", str(e))
        raise RecoveryFileError(source.name, line, col, f"expected valid TOML: {msg}") from None
    events = data.get("events", [])
    places = _Places(source, len(events) if isinstance(events, list) else 0)
    for key in data:
        if key not in _TOP_KEYS:
            raise places.error(
                places.top_key(key), f"expected [[events]] tables, found the key {key!r}"
            )
    if not isinstance(events, list):
        raise places.error(
            places.top_key("events"), f"expected [[events]] tables, found {_kind(events)}"
        )
    out: list[ProblemEvent] = []
    seen: dict[str, int] = {}
    for i, table in enumerate(events):
        if not isinstance(table, dict):
            raise places.error(
                places.table(i), f"expected a table for each event, found {_kind(table)}"
            )
        event = _Event(places, i, table, types, rules).build()
        first = seen.setdefault(str(event.name), i)
        if first != i:
            line = source.place(places.table(first))[0]
            raise places.error(
                places.value(i, "name"),
                f"expected each event once, found {event.name} again (first at line {line})",
            )
        out.append(event)
    return PlanFixes(tuple(out), source.name)


class _Event:
    """One ``[[events]]`` table being read."""

    def __init__(
        self,
        places: _Places,
        index: int,
        table: dict[str, object],
        types: ObjectTypes | None,
        rules: RuleSet | None,
    ) -> None:
        self.places = places
        self.i = index
        self.table = table
        self.types = types
        self.rules = rules
        self.written: list[tuple[int, bool]] = []
        """For each condition parsed, in order: the offset of its string, and whether it is
        written verbatim there (so that a column in it is a column in the file)."""
        self.scoped: list[Condition] = []

    def build(self) -> ProblemEvent:
        places, i, table = self.places, self.i, self.table
        for key in table:
            if key not in _EVENT_KEYS:
                raise places.error(
                    places.key(i, key),
                    f"expected one of {', '.join(_EVENT_KEYS)} in an event, found the key {key!r}",
                )
        for key in ("name", "when", "fix"):
            if key not in table:
                raise places.error(places.table(i), f"expected {key!r} in the event, found none")
        name = self.condition("name")
        when = self.condition("when")
        during = self.condition("during") if "during" in table else None
        fix = self.fix()
        checks = self.checks()
        parts = [name, when, *([during] if during is not None else []), *fix]
        scoped = self.scoped = one_scope(parts)
        name, when = scoped[0], scoped[1]
        during = scoped[2] if during is not None else None
        fix = scoped[len(scoped) - len(fix) :]
        if self.rules is not None:
            for c in (*([during] if during is not None else []), *fix):
                self.check_action(c)
        problem = event_problem(name, when, during, tuple(fix), checks)
        if problem is not None:
            message, condition, needle = problem
            raise self.places.error(self.at(condition, needle), message)
        line, col = places.source.place(places.table(i))
        return ProblemEvent(
            name,
            when,
            PlanFix(tuple(fix)),
            checks,
            during,
            SourcePlace(places.source.name, line, col),
        )

    def condition(self, key: str) -> Condition:
        value = self.table[key]
        at = self.places.value(self.i, key)
        if not isinstance(value, str):
            raise self.places.error(
                at, f"expected a condition string for {key!r}, found {_kind(value)}"
            )
        literals = self.places.strings(at)
        return self.parse(value, literals[0] if literals else (at, None))

    def fix(self) -> list[Condition]:
        value = self.table["fix"]
        at = self.places.value(self.i, "fix")
        if not isinstance(value, list):
            raise self.places.error(
                at, f'expected fix = ["Action(...)", ...], found {_kind(value)}'
            )
        if not value:
            raise self.places.error(at, "expected at least one subtask in the plan fix, found none")
        literals = self.places.strings(at)
        if len(literals) != len(value):
            literals = [(at, None)] * len(value)
        out = []
        for item, literal in zip(value, literals, strict=True):
            if not isinstance(item, str):
                raise self.places.error(
                    literal[0], f"expected an action string in the plan fix, found {_kind(item)}"
                )
            out.append(self.parse(item, literal))
        return out

    def checks(self) -> frozenset[ConditionCheck]:
        if "check" not in self.table:
            return ALL_CHECKS
        value = self.table["check"]
        at = self.places.value(self.i, "check")
        items = value if isinstance(value, list) else [value]
        literals = self.places.strings(at)
        if len(literals) != len(items):
            literals = [(at, None)] * len(items)
        if not items:
            raise self.places.error(at, "expected at least one check, found none")
        known = ", ".join(repr(k) for k in _CHECKS)
        out = set()
        for item, (offset, _) in zip(items, literals, strict=True):
            check = _CHECKS.get(item) if isinstance(item, str) else None
            if check is None:
                found = repr(item) if isinstance(item, str) else _kind(item)
                raise self.places.error(offset, f"expected a check among {known}, found {found}")
            out.add(check)
        return frozenset(out)

    def parse(self, text: str, literal: tuple[int, str | None]) -> Condition:
        """Parse one condition string written at ``literal`` (its opening quote, and its
        raw text if it is written on one line)."""
        quote, raw = literal
        source = self.places.source
        verbatim = raw == text
        try:
            if verbatim:
                line, col = source.place(quote + 1)
                padded = "\n" * (line - 1) + " " * (col - 1) + text
                c = parse_goal(Source(source.name, padded), self.types)
            else:
                c = parse_goal(Source(source.name, text), self.types)
        except ConditionSyntaxError as e:
            if verbatim:
                raise RecoveryFileError(e.file, e.line, e.col, e.message) from None
            where = f"(at {e.line}:{e.col} of the string)"
            raise self.places.error(quote, f"{e.message} {where}") from None
        self.written.append((quote, verbatim))
        return c

    def at(self, condition: Condition, needle: str) -> int:
        """The offset of ``needle`` in the string of ``condition``, or of the string."""
        k = next(k for k, c in enumerate(self.scoped) if c is condition)
        quote, verbatim = self.written[k]
        if not verbatim or not needle:
            return quote
        text = self.places.source.text
        end = text.find("\n", quote)
        found = text.find(needle, quote + 1, len(text) if end < 0 else end)
        return quote if found < 0 else found

    def check_action(self, c: Condition) -> None:
        assert self.rules is not None
        operators = self.rules.named(c.name)
        if not operators:
            raise self.places.error(
                self.at(c, ""),
                f"expected an action of the rules, found {c}: no rule is named {c.name}",
            )
        if all(len(op.header.args) != len(c.args) for op in operators):
            header = operators[0].header
            n = len(header.args)
            raise self.places.error(
                self.at(c, ""),
                f"expected {n} parameter{'s' if n != 1 else ''} as in the rule {header},"
                f" found {len(c.args)} in {c}",
            )


def _kind(value: object) -> str:
    """How an error message names the TOML type of ``value``."""
    kinds = {bool: "a boolean", int: "an integer", float: "a float", str: "a string"}
    kinds |= {list: "an array", dict: "a table"}
    return kinds.get(type(value), "a date or time")


_EVENTS_HEADER = re.compile(r"^[ \t]*\[\[[ \t]*events[ \t]*\]\]", re.MULTILINE)


class _Places:
    """Where the parts of a recovery file are written, as offsets into its text.

    Each ``[[events]]`` header starts a table; a key is found as ``key =`` at the start of
    a line of its table, and the strings of a value by scanning its TOML literals. Events
    written another way (an inline ``events = [...]``) are all placed at ``events``.
    """

    def __init__(self, source: Source, count: int) -> None:
        self.source = source
        text = source.text
        heads = [m.start() for m in _EVENTS_HEADER.finditer(text)]
        if len(heads) == count:
            self.tables = list(zip(heads, [*heads[1:], len(text)][:count], strict=True))
        else:
            at = self.top_key("events")
            self.tables = [(at, at)] * count

    def error(self, offset: int, message: str) -> RecoveryFileError:
        line, col = self.source.place(offset)
        return RecoveryFileError(self.source.name, line, col, message)

    def top_key(self, key: str) -> int:
        """The offset of a top-level key (before the first table), else 0."""
        text = self.source.text
        first = min((m.start() for m in re.finditer(r"^[ \t]*\[", text, re.M)), default=len(text))
        m = re.compile(rf"^[ \t]*(\"?{re.escape(key)}\"?)[ \t]*=", re.M).search(text, 0, first)
        if m is not None:
            return m.start(1)
        m = re.compile(rf"^[ \t]*\[+[ \t]*({re.escape(key)})\b", re.M).search(text)
        return m.start(1) if m else 0

    def table(self, i: int) -> int:
        return self.tables[i][0]

    def _key(self, i: int, key: str) -> re.Match[str] | None:
        start, end = self.tables[i]
        pattern = re.compile(rf"^[ \t]*([\"']?{re.escape(key)}[\"']?)[ \t]*=[ \t]*", re.M)
        return pattern.search(self.source.text, start, end)

    def key(self, i: int, key: str) -> int:
        m = self._key(i, key)
        return m.start(1) if m else self.table(i)

    def value(self, i: int, key: str) -> int:
        m = self._key(i, key)
        return m.end() if m else self.table(i)

    def strings(self, at: int) -> list[tuple[int, str | None]]:
        """The entries of the value at ``at`` (one value, or each of an array's): where
        each begins and, for a string on one line, its raw text between the quotes."""
        text = self.source.text
        if not text.startswith("[", at):
            return [_entry_at(text, at)[0]]
        out = []
        i = at + 1
        while i < len(text) and text[i] != "]":
            ch = text[i]
            if ch == "#":
                nl = text.find("\n", i)
                i = len(text) if nl < 0 else nl
            elif ch in " \t\r\n,":
                i += 1
            else:
                entry, i = _entry_at(text, i)
                out.append(entry)
        return out


def _entry_at(text: str, i: int) -> tuple[tuple[int, str | None], int]:
    """The TOML value that begins at ``i``: (``i``, raw text of a one-line string or
    ``None``), and where it ends."""
    if text[i : i + 1] in ("'", '"'):
        return _string_at(text, i)
    depth = 0
    j = i
    while j < len(text):
        ch = text[j]
        if ch in "[{":
            depth += 1
        elif ch in "]}":
            if depth == 0:
                break
            depth -= 1
        elif ch in ",\n" and depth == 0:
            break
        j += 1
    return (i, None), j


def _string_at(text: str, i: int) -> tuple[tuple[int, str | None], int]:
    """The TOML string literal opening at ``i``: (offset, raw one-line text), and where it
    ends."""
    q = text[i]
    if text.startswith(q * 3, i):
        end = text.find(q * 3, i + 3)
        return (i, None), (len(text) if end < 0 else end + 3)
    j = i + 1
    while j < len(text) and text[j] != q and text[j] != "\n":
        j += 2 if q == '"' and text[j] == "\\" else 1
    return (i, text[i + 1 : j]), j + 1
