"""Import a STRIPS+typing PDDL domain and problem as a job in the report's language.

Program flow: both files are parsed with the ``pddl`` package (``reading``), anything beyond
STRIPS with typing is refused with its place (``PddlError``), and the lifted domain is written
as operator rules (2.2.1):

* each action becomes ``name(*p1,*p2,...)`` with its parameters as ``*`` variables, its
  precondition atoms as PRECONDITIONS, its negative effects as the DELETE_LIST and its positive
  effects as the ADD_LIST; constants stay constants;
* a typed parameter gets a type precondition after the action's own, ``Is_block(*x)``, and the
  state holds ``Is_block(a)`` for every object of that type or a subtype. (Not ``#block``: a
  ``#Type`` is one object throughout a rule, so two blocks could not both be one, and a free
  ``#`` parameter ranges over its type before the preconditions bind it.) An untyped parameter
  that no precondition mentions gets ``Is_object(*x)``, as PDDL lets it range over every object;
* a variable whose name begins another of the same rule (``?f`` beside ``?f1``) gets a ``'``
  (``*f'``), as the report reads ``*f1`` as ``*f`` followed by ``1`` (2.3.7);
* the goal stays one condition if it is one atom; a conjunction becomes a goal operator, as the
  report's ``Complete_Assembly``: ``Reach_goal(P)`` with the goal atoms as PRECONDITIONS and
  ``Goal_reached(P)`` as its ADD_LIST, ``P`` the problem's name, and the job's goal is
  ``Goal_reached(P)``.

Names keep their PDDL spelling (as first written: PDDL ignores case, the report does not), so
``LOAD-TRUCK`` stays ``LOAD-TRUCK``. The file order of actions, objects and facts is kept (it is
the report's order of preference, 2.3.1 and 2.3.6). The type of every object and its supertypes
go to the object types input (2.2.4) as a record; the rules need only the type facts.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pddl.logic import Constant, Predicate
from pddl.logic import Variable as PddlVariable

from symbiont.language.lexer import Source
from symbiont.language.terms import Condition, Operator, Param, Variable, VarRef
from symbiont.pddl.errors import PddlError
from symbiont.pddl.files import write_job
from symbiont.pddl.names import ReportNames
from symbiont.pddl.places import PddlText, SList
from symbiont.pddl.reading import parse_domain, parse_problem

ROOT_TYPE = "object"

_UNSUPPORTED: dict[str, tuple[str, tuple[str, ...]]] = {
    "Not": ("negative preconditions (not ...)", ("not",)),
    "Or": ("disjunctive preconditions (or ...)", ("or",)),
    "Imply": ("implications (imply ...)", ("imply",)),
    "ExistsCondition": ("existential preconditions (exists ...)", ("exists",)),
    "ForallCondition": ("universal preconditions (forall ...)", ("forall",)),
    "EqualTo": ("equality (= ...)", ("=",)),
    "When": ("conditional effects (when ...)", ("when",)),
    "Forall": ("universal effects (forall ...)", ("forall",)),
    "OneOf": ("non-deterministic effects (oneof ...)", ("oneof",)),
}
_NUMERIC = ("numeric fluents", ("<", ">", "<=", ">=", "=", "increase", "decrease", "assign"))


@dataclass(frozen=True, slots=True)
class ImportedJob:
    """A PDDL domain and problem in the report's terms: the job's inputs (2.2)."""

    name: str
    rules: tuple[Operator, ...]
    state: tuple[Condition, ...]
    goal: Condition
    types: tuple[tuple[str, str], ...]
    """``(object, type)`` pairs for the object types input, empty for untyped PDDL."""
    domain_file: str
    problem_file: str


def import_pddl(domain_path: Path, problem_path: Path, outdir: Path) -> Path:
    """Read a PDDL domain and problem and write them as a job folder ``outdir``."""
    return write_job(read_pddl(domain_path, problem_path), outdir)


def read_pddl(domain_path: Path, problem_path: Path) -> ImportedJob:
    """The job of a PDDL domain and problem; unsupported PDDL raises ``PddlError``."""
    return _Translation(
        Source.read(domain_path, PddlError), Source.read(problem_path, PddlError)
    ).job()


class _Translation:
    def __init__(self, domain_source: Source, problem_source: Source) -> None:
        self.dtext = PddlText(domain_source)
        self.ptext = PddlText(problem_source)
        self.domain = parse_domain(domain_source)
        self.problem = parse_problem(problem_source)
        self.names = ReportNames()
        for lists in (self.dtext, self.ptext):  # each name spelt as first written
            for w in (w for lst in lists.root.walk() for w in lst.words()):
                if w.text[0].isalpha():
                    self.names.of(w.text)
        self.declared: dict[str, int] = {}  # the order constants and objects are declared in
        for section in (self.dtext.section(":constants"), self.ptext.section(":objects")):
            for w in section.words() if section else ():
                self.declared.setdefault(w.text.casefold(), len(self.declared))
        self.parents = {str(t).casefold(): p for t, p in self.domain.types.items()}
        self.type_predicates: dict[frozenset[str], str] = {}
        self.fluents = {  # predicates some effect changes; the others are static
            str(p.name).casefold()
            for a in self.domain.actions
            for e in _conjuncts(a.effect)
            if (p := _effect_atom(e)) is not None
        }

    def job(self) -> ImportedJob:
        self.check_names()
        self.check_domain()
        objects = sorted(
            {
                str(c.name).casefold(): c for c in (*self.problem.objects, *self.domain.constants)
            }.values(),
            key=lambda c: self.declared.get(str(c.name).casefold(), len(self.declared)),
        )
        actions = sorted(self.domain.actions, key=self.written_at)
        rules = [self.operator(a, i) for i, a in enumerate(actions)]
        goal, goal_rule = self.goal(len(rules))
        if goal_rule is not None:
            rules.append(goal_rule)
        state = self.initial_facts() + self.type_facts(objects)
        if not state:  # the report's state holds one condition or more (2.2.3)
            state = [Condition(self.names.fresh("Loaded"), (self.names.of(self.problem.name),))]
        types = tuple(
            (self.names.of(c.name), self.names.of(t)) for c in objects for t in self.types_of(c)
        )
        return ImportedJob(
            f"{self.names.of(self.domain.name)}: {self.names.of(self.problem.name)}",
            tuple(rules),
            tuple(dict.fromkeys(state)),
            goal,
            types,
            self.dtext.source.name,
            self.ptext.source.name,
        )

    def written_at(self, action: Any) -> int:
        found = self.dtext.action(str(action.name))
        return found.start if found else len(self.dtext.source.text)

    def check_names(self) -> None:
        if str(self.problem.domain_name).casefold() != str(self.domain.name).casefold():
            section = self.ptext.section(":domain")
            at = section.words()[-1].offset if section and section.words() else 0
            raise self.ptext.error(
                at,
                f"expected the domain {self.domain.name!s} of {self.dtext.source.name},"
                f" found {self.problem.domain_name!s}",
            )

    def check_domain(self) -> None:
        costs = all(str(f.name).casefold() == "total-cost" for f in self.domain.functions)
        functions = "action costs (total-cost)" if costs else "numeric fluents (:functions ...)"
        for head, what in (
            (":derived", "derived predicates (:derived ...)"),
            (":functions", functions),
        ):
            section = self.dtext.section(head)
            if section is not None:
                raise self.dtext.error(section.start, _unsupported(what))
        if self.problem.metric is not None:
            section = self.ptext.section(":metric")
            at = section.start if section else 0
            raise self.ptext.error(at, _unsupported("action costs or a metric (:metric ...)"))

    def unsupported(self, formula: Any, within: SList, span: tuple[int, int]) -> PddlError:
        """The error for ``formula`` in the domain, placed in ``span`` of ``within``."""
        kind = type(formula).__name__
        numeric = type(formula).__module__.endswith("functions")
        what, heads = _NUMERIC if numeric else _UNSUPPORTED.get(kind, (kind, ()))
        return self.dtext.error(self.dtext.find(heads, within, *span), _unsupported(what))

    def types_of(self, c: Constant) -> list[str]:
        """The declared type of a constant or object and its supertypes, nearest first."""
        out: list[str] = []
        t = c.type_tag
        while t is not None and str(t).casefold() not in {ROOT_TYPE, *(o.casefold() for o in out)}:
            out.append(str(t))
            t = self.parents.get(str(t).casefold())
        return out

    def type_predicate(self, tags: frozenset[str]) -> str:
        name = self.type_predicates.get(tags)
        if name is None:
            spelt = sorted(self.names.of(t) for t in tags)
            name = self.names.fresh("Is_" + "_or_".join(spelt))
            self.type_predicates[tags] = name
        return name

    def operator(self, action: Any, index: int) -> Operator:
        lists = self.dtext
        where = lists.action(str(action.name)) or lists.root
        params: Sequence[PddlVariable] = action.parameters
        variables = _distinct_variables([str(p.name) for p in params])
        refs = {str(p.name).casefold(): VarRef(v) for p, v in zip(params, variables, strict=True)}

        def term(t: Any) -> Param:
            if isinstance(t, Constant):
                return self.names.of(t.name)
            ref = refs.get(str(t.name).casefold())
            if ref is None:  # the package does not check that a variable is a parameter
                name = str(t.name)
                shown = name if len(name) <= 40 else name[:37] + "..."
                raise lists.error(
                    where.start,
                    f"expected a parameter of {action.name} for the variable ?{shown},"
                    " found it undeclared",
                )
            return ref

        def condition(p: Predicate) -> Condition:
            return Condition(self.names.of(p.name), tuple(term(t) for t in p.terms))

        pre_span = lists.part(where, ":precondition")
        atoms = []
        for f in _conjuncts(action.precondition):
            if not isinstance(f, Predicate):
                raise self.unsupported(f, where, pre_span)
            atoms.append(f)
        atoms.sort(key=lambda f: str(f.name).casefold() in self.fluents)  # statics first
        pre = [condition(f) for f in atoms]
        add: list[Condition] = []
        delete: list[Condition] = []
        effect_span = lists.part(where, ":effect")
        for e in _conjuncts(action.effect):
            atom = _effect_atom(e)
            if atom is None:
                raise self.unsupported(e, where, effect_span)
            (add if atom is e else delete).append(condition(atom))
        mentioned = {v for c in pre for v in c.variables()}
        for p, v in zip(params, variables, strict=True):
            tags = frozenset(str(t).casefold() for t in p.type_tags)
            if tags and ROOT_TYPE not in tags:  # (either object t) is any object
                pre.append(Condition(self.type_predicate(tags), (VarRef(v),)))
            elif v not in mentioned:
                pre.append(Condition(self.type_predicate(frozenset({ROOT_TYPE})), (VarRef(v),)))
        header = Condition(self.names.of(action.name), tuple(VarRef(v) for v in variables))
        return Operator(
            header,
            tuple(dict.fromkeys(pre)),
            tuple(dict.fromkeys(delete)),
            tuple(dict.fromkeys(add)),
            index,
        )

    def ground(self, p: Predicate) -> Condition:
        return Condition(self.names.of(p.name), tuple(self.names.of(t.name) for t in p.terms))

    def goal(self, index: int) -> tuple[Condition, Operator | None]:
        section = self.ptext.section(":goal") or self.ptext.root
        atoms = []
        for f in _conjuncts(self.problem.goal):
            if not isinstance(f, Predicate):
                what, heads = _UNSUPPORTED.get(type(f).__name__, (type(f).__name__, ()))
                what = "negative goals (not ...)" if type(f).__name__ == "Not" else what
                raise self.ptext.error(self.ptext.find(heads, section), _unsupported(what))
            atoms.append(self.ground(f))
        if len(atoms) == 1:
            return atoms[0], None
        name = self.names.of(self.problem.name)
        reached = Condition(self.names.fresh("Goal_reached"), (name,))
        header = Condition(self.names.fresh("Reach_goal"), (name,))
        return reached, Operator(header, tuple(dict.fromkeys(atoms)), (), (reached,), index)

    def initial_facts(self) -> list[Condition]:
        section = self.ptext.section(":init")
        order: dict[tuple[str, ...], int] = {}
        if section is not None:
            for lst in section.lists():
                key = tuple(w.text.casefold() for w in lst.words())
                order.setdefault(key, len(order))
        facts = []
        for f in self.problem.init:
            if isinstance(f, Predicate):
                key = (str(f.name).casefold(), *(str(t.name).casefold() for t in f.terms))
                facts.append((order.get(key, len(order)), self.ground(f)))
            elif type(f).__name__ != "Not":  # (not p) in :init says what the closed world does
                what, heads = _NUMERIC
                at = self.ptext.find(heads, section) if section else 0
                raise self.ptext.error(at, _unsupported(what))
        return [c for _, c in sorted(facts, key=lambda kc: (kc[0], str(kc[1])))]

    def type_facts(self, objects: Iterable[Constant]) -> list[Condition]:
        out = []
        for tags, predicate in self.type_predicates.items():
            for c in objects:
                if ROOT_TYPE in tags or tags & {t.casefold() for t in self.types_of(c)}:
                    out.append(Condition(predicate, (self.names.of(c.name),)))
        return out


def _conjuncts(formula: Any) -> list[Any]:
    """The operands of a conjunction, flattened; ``[]`` for none or an empty one.

    The package reads an empty ``()`` precondition or effect as an ``Or`` of nothing."""
    if formula is None or (type(formula).__name__ == "Or" and not formula.operands):
        return []
    if type(formula).__name__ == "And":
        return [g for f in formula.operands for g in _conjuncts(f)]
    return [formula]


def _effect_atom(effect: Any) -> Predicate | None:
    """The atom an effect adds or deletes, or ``None`` for what STRIPS has not."""
    if isinstance(effect, Predicate):
        return effect
    argument = getattr(effect, "argument", None)
    if type(effect).__name__ == "Not" and isinstance(argument, Predicate):
        return argument
    return None


def _distinct_variables(names: list[str]) -> list[Variable]:
    """The rule's variables, spelt so that none begins another (2.3.7): ``f`` becomes ``f'``."""
    folded = [n.casefold() for n in names]
    out = []
    for n, f in zip(names, folded, strict=True):
        if any(o != f and o.startswith(f) for o in folded):
            n, f = n + "'", f + "'"
        out.append(Variable(f, None, 0, n))
    return out


def _unsupported(what: str) -> str:
    return f"unsupported PDDL: {what} (Symbiont reads STRIPS with typing)"
