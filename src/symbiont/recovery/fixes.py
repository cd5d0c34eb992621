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
from symbiont.tomlfile import Path as KeyPath
from symbiont.tomlfile import TomlFile, toml_kind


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
    toml = TomlFile(source, RecoveryFileError)
    data = toml.data
    events = data.get("events", [])
    places = _Places(toml, len(events) if isinstance(events, list) else 0)
    for key in data:
        if key not in _TOP_KEYS:
            raise places.error(
                places.top_key(key), f"expected [[events]] tables, found the key {key!r}"
            )
    if not isinstance(events, list):
        raise places.error(
            places.top_key("events"), f"expected [[events]] tables, found {toml_kind(events)}"
        )
    out: list[ProblemEvent] = []
    seen: dict[str, int] = {}
    for i, table in enumerate(events):
        if not isinstance(table, dict):
            raise places.error(
                places.table(i), f"expected a table for each event, found {toml_kind(table)}"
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
                at, f"expected a condition string for {key!r}, found {toml_kind(value)}"
            )
        return self.parse(value, self.places.strings(self.i, key, value)[0])

    def fix(self) -> list[Condition]:
        value = self.table["fix"]
        at = self.places.value(self.i, "fix")
        if not isinstance(value, list):
            raise self.places.error(
                at, f'expected fix = ["Action(...)", ...], found {toml_kind(value)}'
            )
        if not value:
            raise self.places.error(at, "expected at least one subtask in the plan fix, found none")
        out = []
        for item, literal in zip(value, self.places.strings(self.i, "fix", value), strict=True):
            if not isinstance(item, str):
                raise self.places.error(
                    literal[0],
                    f"expected an action string in the plan fix, found {toml_kind(item)}",
                )
            out.append(self.parse(item, literal))
        return out

    def checks(self) -> frozenset[ConditionCheck]:
        if "check" not in self.table:
            return ALL_CHECKS
        value = self.table["check"]
        at = self.places.value(self.i, "check")
        items = value if isinstance(value, list) else [value]
        literals = self.places.strings(self.i, "check", value)
        if not items:
            raise self.places.error(at, "expected at least one check, found none")
        known = ", ".join(repr(k) for k in _CHECKS)
        out = set()
        for item, (offset, _) in zip(items, literals, strict=True):
            check = _CHECKS.get(item) if isinstance(item, str) else None
            if check is None:
                found = repr(item) if isinstance(item, str) else toml_kind(item)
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


class _Places:
    """Where the parts of a recovery file are written, as offsets into its text.

    An event written as an ``[[events]]`` table is placed at the start of its header, its
    keys and strings where they are written. Events written another way (an inline
    ``events = [...]``) are all placed at ``events``.
    """

    def __init__(self, toml: TomlFile[RecoveryFileError], count: int) -> None:
        self.toml = toml
        self.source = toml.source
        self.places = toml.places
        heads = [self.places.header(("events", i)) for i in range(count)]
        self.by_header = None not in heads
        inline = self.top_key("events")
        self.tables = [inline if at is None else at for at in heads]

    def error(self, offset: int, message: str) -> RecoveryFileError:
        return self.toml.error_at(offset, message)

    def top_key(self, key: str) -> int:
        """The offset of a top-level key, or of its name in a table header, else 0."""
        return self.places.name((key,))

    def table(self, i: int) -> int:
        return self.tables[i]

    def _path(self, i: int, key: str) -> KeyPath | None:
        path = ("events", i, key)
        return path if self.by_header and self.places.written(path) else None

    def key(self, i: int, key: str) -> int:
        path = self._path(i, key)
        return self.table(i) if path is None else self.places.key(path)

    def value(self, i: int, key: str) -> int:
        path = self._path(i, key)
        return self.table(i) if path is None else self.places.value(path)

    def strings(self, i: int, key: str, value: object) -> list[tuple[int, str | None]]:
        """The entries of ``value``, that of ``key`` in event ``i`` (itself, or each of an
        array's): where each begins and, for a string on one line, its raw text between
        the quotes."""
        path = self._path(i, key)
        n = len(value) if isinstance(value, list) else 1
        if path is None:
            return [(self.table(i), None)] * n
        entries = [(*path, k) for k in range(n)] if isinstance(value, list) else [path]
        return [(self.places.value(e), self.places.raw_string(e)) for e in entries]
