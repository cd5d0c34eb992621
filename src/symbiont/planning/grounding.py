"""Goal-directed grounding: the finite task that a search planner explores.

The report's language lets ``Find(*object)`` find anything and ``Move_Arm`` go anywhere, and
builds names from strings (``Casing1:Hover_pos``), so its ground task is infinite: rules that
append and strip text after a variable can even count. The search planners therefore plan over
a finite **universe of ground terms** (``universe``, defined in ``docs/decisions.md``): the
constants written in the state, the goal, the rules and the object types, every name that
stripping a rule's text off one of them leaves, and those names with one rule text appended.

The ground task has three passes, each sound over the universe:

1. **Relevance**, lifted, backward from the goal and complete before anything else: an operator
   is relevant when an ADD LIST condition unifies with a relevant pattern (2.3.5); what the
   match binds instantiates the rule (2.3.7) and each precondition becomes a relevant pattern,
   its free variables ranging over anything (so an order of preconditions never matters).
2. **Reachability**, forward and delete-relaxed from the environmental state, over the relevant
   operator uses only: variables are bound by joining every precondition against the reachable
   conditions (2.3.1); a variable that no precondition binds ranges over the universe, a
   ``#Type`` variable over the objects of its type (2.2.4). Every value is a term of the universe.
3. **Ground relevance** (``planning/numbering.py``, which numbers the task too): the actions
   that add no condition the goal or a kept action needs are dropped. A precondition with
   ``-`` becomes one ground action per condition that can witness it; a DELETE condition with
   ``-`` deletes every tracked condition it matches (2.3.2).
4. **Pruning** (``planning/prune.py``): actions that only make a detour through a fact mutually
   exclusive with what they undo (``Grasp(x)`` then ``Release(x)`` of a part no goal needs), and
   then what only they needed. Every plan of the task stays a plan without them.

What is proved (``docs/decisions.md``): an action of the job whose parameters are terms of the
universe and that some plan needs is in the ground task, so the ground task has a plan exactly
when the job has a plan whose parameters are terms of the universe. When no rule builds names
and every ``*`` variable of every rule occurs in a precondition (every imported PDDL task), every
plan's parameters are terms of the universe (``GroundTask.complete``), and "no ground plan" is
a proof that the job has no plan.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterator, Mapping, Sequence

from symbiont.errors import SymbiontError
from symbiont.language.terms import (
    Condition,
    ObjectTypes,
    Operator,
    Param,
    Variable,
    VarRef,
    Wildcard,
)
from symbiont.planning.ground_task import GroundAction as GroundAction  # the task's, here too
from symbiont.planning.ground_task import GroundTask
from symbiont.planning.numbering import number
from symbiont.planning.problem import PlanningProblem
from symbiont.planning.prune import prune
from symbiont.planning.steps import (
    OperatorUse,
    PlanStep,
    UninstantiableError,
    instantiate,
)
from symbiont.planning.unify import Unifier, resolve, resolve_condition
from symbiont.planning.universe import Universe, universe
from symbiont.planning.world import WorldModel
from symbiont.values import frozen

OUTSIDE = "a plan with parameters outside the universe may exist: docs/decisions.md"
"""Said when a ground task over a universe that may not hold every plan has no plan."""


class GroundingError(SymbiontError):
    """The relevant part of the task is larger than the grounding limit."""


def ground(
    problem: PlanningProblem,
    max_atoms: int = 2_000_000,
    costs: dict[str, float] | None = None,
    pruned: bool = True,
) -> GroundTask:
    """The relevant, reachable ground task of ``problem`` over its universe.

    ``pruned``: without the detours of ``planning/prune.py`` (no plan needs them).
    """
    terms = universe(problem)
    unifier = Unifier(problem.types)
    uses = _relevant_uses(problem, terms, unifier, max_atoms)
    steps, skipped, reach = _reachable_steps(problem, uses, terms, unifier, max_atoms)
    # every step is made when its preconditions are reached (``_join``): all are reachable
    task = number(problem, steps, reach, tuple(skipped), costs or {}, terms)
    return prune(task, relevant=True) if pruned else task  # ``number`` kept only the relevant


@frozen
class _Use:
    """A relevant use of an operator: the pattern one of its ADD conditions unifies with."""

    op: Operator
    add: int
    pattern: Condition
    fixed: tuple[tuple[Variable, str], ...]


_PATTERN_SCOPE = -2


def _canonical(c: Condition, texts: frozenset[str]) -> Condition:
    """``c`` with its variables renamed in order of appearance, unknown texts generalised: a
    pattern ``*x`` + text matches what ends with the text; a text the rules do not write is
    shortened to the longest written text it ends with (a weaker pattern), so patterns are
    finitely many."""
    names: dict[Variable, Variable] = {}
    args: list[Param] = []
    for a in c.args:
        if type(a) is VarRef:
            v = names.get(a.variable)
            if v is None:
                v = names[a.variable] = Variable(f"_{len(names)}", a.variable.type, _PATTERN_SCOPE)
            suffix = a.suffix
            if suffix and suffix not in texts:
                suffix = max((t for t in texts if suffix.endswith(t)), key=len, default="")
            a = VarRef(v, suffix)
        args.append(a)
    return Condition(c.name, tuple(args))


def _relevant_uses(
    problem: PlanningProblem, terms: Universe, unifier: Unifier, max_atoms: int
) -> list[_Use]:
    """Backward from the goal: every operator use whose ADD condition meets a relevant pattern."""
    goal = _canonical(problem.goal, terms.texts)
    relevant: dict[Condition, None] = {goal: None}
    queue = [goal]
    uses: dict[tuple[int, int, Condition], _Use] = {}
    by_name = problem.rules.by_added_name
    variables_of: dict[int, tuple[Variable, ...]] = {}
    first_of: dict[int, dict[Condition, int]] = {}
    while queue:
        g = queue.pop()
        for op, add in by_name.get(g.name, ()):
            bound = unifier.unify(g, add, {})
            if bound is None:
                continue
            fixed: dict[Variable, str] = {}
            variables = variables_of.get(op.index)
            if variables is None:
                variables = variables_of[op.index] = op.variables()
            for v in variables:
                value = bound.get(v)  # resolved: resolve(VarRef(v), bound), without the VarRef
                if value is not None and type(value) is not str:
                    value = resolve(value, bound)
                if type(value) is str:
                    fixed[v] = value
            if any(value not in terms.terms for value in fixed.values()):
                continue  # no instance over the universe
            first = first_of.get(op.index)
            if first is None:  # each ADD condition's first place, once per rule (not .index)
                first = first_of[op.index] = {
                    c: k for k, c in reversed(tuple(enumerate(op.add_list)))
                }
            k = first[add]
            uses.setdefault((op.index, k, g), _Use(op, k, g, tuple(fixed.items())))
            for p in op.preconditions:
                q = _canonical(resolve_condition(p, bound), terms.texts)
                if q not in relevant:
                    relevant[q] = None
                    queue.append(q)
            if len(relevant) > max_atoms:
                raise GroundingError(
                    f"grounding {problem.goal} needs more than {max_atoms} relevant conditions"
                )
    return list(uses.values())


class _Made:
    """A step made by ``_reachable_steps``: its ADD list at once (reachability needs it), the
    rest when ground relevance keeps it (most Cranfield steps are dropped; issue 9)."""

    __slots__ = ("use", "binding", "add_list", "made", "conditions")

    def __init__(
        self, use: OperatorUse, binding: Mapping[Variable, Param], add_list: tuple[Condition, ...],
        conditions: _Conditions, made: PlanStep | None = None,
    ) -> None:  # fmt: skip
        self.use, self.binding, self.add_list, self.made = use, binding, add_list, made
        self.conditions = conditions

    def step(self) -> PlanStep:
        if self.made is None:
            self.made = _step(self.use, self.binding, self.add_list, self.conditions)
        return self.made


def _reachable_steps(
    problem: PlanningProblem,
    uses: Sequence[_Use],
    terms: Universe,
    unifier: Unifier,
    max_atoms: int,
) -> tuple[list[_Made], dict[str, None], WorldModel]:
    """Forward, delete-relaxed: the instances of relevant uses whose preconditions are reached,
    and the conditions reached (the state and what the steps add)."""
    reach = WorldModel(problem.state)
    made_: _Conditions = {(c.name, c.args): c for c in reach}  # one object per condition
    steps: list[_Made] = []
    seen: set[tuple[int, tuple[Param, ...]]] = set()
    skipped: dict[str, None] = {}
    ops = {u.op.index: u.op for u in uses}
    names_of = {i: {p.name for p in op.preconditions} for i, op in ops.items()}
    needs = [names_of[u.op.index] for u in uses]
    lifted = {i: _interned(op) for i, op in ops.items()}
    variables_of = {i: op.variables() for i, op in ops.items()}
    fast = {i: _groundable(use) for i, use in lifted.items()}
    match_ground = unifier.match_ground
    # a use whose pattern is distinct untyped variables (Found(*_0)) has every instance, and
    # so has a ground pattern whose every variable the use fixes (Found(Peg)): no check
    checked = [not _general(u.pattern) and not _fixed(u, lifted[u.op.index]) for u in uses]
    domains = [_Domains(u, lifted[u.op.index].add_list[u.add], terms, problem) for u in uses]
    changed: set[str] | None = None  # None: the first round, every use
    while True:
        grown: set[str] = set()
        for u, names, check, free in zip(uses, needs, checked, domains, strict=True):
            if changed is not None and not (names & changed):
                continue
            op = u.op
            variables = variables_of[op.index]
            use = lifted[op.index]  # its variables are the binding's keys: found by identity
            added = use.add_list[u.add]
            pre = use.preconditions
            for binding in _instances(u, variables, pre, reach, unifier, terms, free, made_):
                key = (op.index, tuple(map(binding.__getitem__, variables)))
                if key in seen:
                    continue
                if check and match_ground(u.pattern, _fill(added, binding, made_), {}) is None:
                    continue  # another use's instance, or none
                seen.add(key)
                if fast[op.index]:
                    add_list = tuple([_fill(c, binding, made_) for c in use.add_list])
                    made = _Made(use, binding, add_list, made_)
                else:
                    try:
                        step, _ = instantiate(use, binding, problem.types)
                    except UninstantiableError as e:
                        skipped.setdefault(str(e))
                        continue
                    made = _Made(use, binding, step.add_list, made_, step)
                steps.append(made)
                for a in made.add_list:
                    if reach.add(a):
                        grown.add(a.name)
                if len(steps) + len(reach) > max_atoms:
                    raise GroundingError(
                        f"grounding {problem.goal} needs more than {max_atoms} conditions"
                        f" and actions (at {made.step().name})"
                    )
        if not grown:
            return steps, skipped, reach
        changed = grown


def _general(pattern: Condition) -> bool:
    """True when ``pattern``'s parameters are distinct ``*`` variables with no text after them:
    it matches every condition of its name and arity."""
    refs = [
        a for a in pattern.args if type(a) is VarRef and not a.suffix and a.variable.type is None
    ]
    return len(refs) == len(pattern.args) == len({a.variable for a in refs})


def _fixed(use: _Use, lifted: OperatorUse) -> bool:
    """True when ``use``'s pattern is ground and the use fixes every variable of its ADD
    condition: every instance adds the pattern itself (``_relevant_uses`` unified them)."""
    if any(type(a) is not str for a in use.pattern.args):
        return False
    fixed = {v for v, _ in use.fixed}
    return all(v in fixed for v in lifted.add_list[use.add].variables())


class _Domains:
    """What a variable no precondition binds ranges over in ``use``'s instances: its type's
    objects or the universe (2.2.4), less the values under which the ADD condition cannot match
    the use's pattern (a text it ends with, or a constant it is): instances it would refuse."""

    __slots__ = ("use", "added", "terms", "problem", "made")

    def __init__(
        self, use: _Use, added: Condition, terms: Universe, problem: PlanningProblem
    ) -> None:
        self.use, self.added, self.terms, self.problem = use, added, terms, problem
        self.made: dict[Variable, Sequence[str]] = {}

    def of(self, v: Variable) -> Sequence[str]:
        found = self.made.get(v)
        if found is None:
            every = self.problem.types.objects_of.get(v.type, ()) if v.type else self.terms.ordered
            tests: list[tuple[str, Param]] = []
            for a, p in zip(self.added.args, self.use.pattern.args, strict=True):
                if type(a) is VarRef and a.variable == v and p is not Wildcard.ANY:
                    tests.append((a.suffix, p))
            found = self.made[v] = (
                [t for t in every if all(_may_match(t + s, p) for s, p in tests)]
                if tests
                else every
            )
        return found


def _may_match(value: str, p: Param) -> bool:
    """False if no binding makes the pattern parameter ``p`` (a constant, or the text after
    a variable) give ``value``."""
    if type(p) is str:
        return value == p
    s = p.suffix  # type: ignore[union-attr]  # a VarRef: '-' is no test
    return not s or (len(value) > len(s) and value.endswith(s))


def _groundable(use: OperatorUse) -> bool:
    """True when a full binding of the rule's variables grounds ``use`` (``_step``): no ``-``
    in its header or ADD list, which ``instantiate`` refuses."""
    return all(Wildcard.ANY not in c.args for c in (use.header, *use.add_list))


_Conditions = dict[tuple[str, tuple[Param, ...]], Condition]
"""The conditions made, by name and parameters: each once, so that dictionaries find them by
identity, without ``Condition.__eq__`` (grounding's hot loop, issue 9)."""


def _fill(c: Condition, binding: Mapping[Variable, Param], made: _Conditions) -> Condition:
    """``c`` under a binding of every one of its variables to a constant (2.3.7)."""
    args = c.args
    for a in args:
        if type(a) is VarRef:
            values = [f"{binding[x.variable]}{x.suffix}" if type(x) is VarRef else x for x in args]
            key = (c.name, tuple(values))
            found = made.get(key)
            if found is None:
                found = made[key] = Condition(*key)
            return found
    return c


def _step(
    use: OperatorUse,
    binding: Mapping[Variable, Param],
    add_list: tuple[Condition, ...],
    made: _Conditions,
) -> PlanStep:
    """``instantiate``'s step when ``binding`` gives every variable a constant: the same
    conditions, substituted directly (grounding's hot loop, issue 9)."""
    return PlanStep(
        use.operator,
        _fill(use.header, binding, made),
        tuple([_fill(c, binding, made) for c in use.preconditions]),
        add_list,
        tuple([_fill(c, binding, made) for c in use.delete_list]),
    )


def _interned(op: Operator) -> OperatorUse:
    """``op``'s lists with one ``Variable`` object per variable, those of ``op.variables()``:
    each occurrence is parsed apart, and a binding looked up with an equal but other object
    costs a comparison (grounding's hot loop, issue 9)."""
    canon = {v: v for v in op.variables()}

    def one(c: Condition) -> Condition:
        if all(type(a) is not VarRef for a in c.args):
            return c
        args = [VarRef(canon[a.variable], a.suffix) if type(a) is VarRef else a for a in c.args]
        return Condition(c.name, tuple(args))

    return OperatorUse(
        op,
        one(op.header),
        tuple(map(one, op.preconditions)),
        tuple(map(one, op.add_list)),
        tuple(map(one, op.delete_list)),
    )


def _instances(
    use: _Use,
    variables: tuple[Variable, ...],
    preconditions: tuple[Condition, ...],
    reach: WorldModel,
    unifier: Unifier,
    terms: Universe,
    free_values: _Domains,
    made: _Conditions,
) -> Iterator[dict[Variable, str]]:
    """Full bindings of ``use`` over the universe under which every precondition is reached
    (less those whose ADD condition cannot match the use's pattern: ``_Domains``)."""
    join = _join(preconditions, 0, reach, (unifier.types, terms.terms, made), dict(use.fixed))
    for binding in join:
        if len(binding) == len(variables):  # its keys are among ``variables``: all bound
            yield binding
            continue
        free = [v for v in variables if v not in binding]
        domains = [free_values.of(v) for v in free]
        for values in itertools.product(*domains):
            yield {**binding, **dict(zip(free, values, strict=True))}


def _join(
    preconditions: Sequence[Condition],
    i: int,
    reach: WorldModel,
    context: tuple[ObjectTypes, frozenset[str], _Conditions],
    binding: dict[Variable, str],
) -> Iterator[dict[Variable, str]]:
    """Bindings under which every precondition from ``i`` on is a reached condition
    (``context``: the object types, the universe's terms and the conditions made).

    ``world.matches`` inlined (hot loop, issue 9): values bound are constants, reached
    conditions ground, so a variable takes the part of the reached parameter before its text
    (of its type: 2.3.1) or, bound, must give it; ``-`` matches anything. The candidates come
    in the world model's order, so the steps do too.
    """
    if i == len(preconditions):
        yield binding
        return
    types, terms, made = context
    c = preconditions[i]
    args: list[Param] = []
    ground = True
    for a in c.args:
        if type(a) is VarRef:
            value = binding.get(a.variable)
            if value is None:
                ground = False
            else:
                a = value + a.suffix
        elif a is Wildcard.ANY:
            ground = False
        args.append(a)
    if ground:
        key = (c.name, tuple(args))  # the condition made already, if it was: found by identity
        if (made.get(key) or Condition(*key)) in reach:
            yield from _join(preconditions, i + 1, reach, context, binding)
        return
    for atom in list(reach.candidates(c.name, tuple(args))):
        extra: dict[Variable, str] = {}
        values: tuple[str, ...] = atom.args  # type: ignore[assignment]  # reached: ground
        for x, q in zip(args, values, strict=True):
            if type(x) is str:
                if x != q:
                    break
            elif type(x) is VarRef:
                v, suffix = x.variable, x.suffix
                bound = extra.get(v)
                if bound is not None:
                    if bound + suffix != q:
                        break
                    continue
                if suffix:
                    if len(q) <= len(suffix) or not q.endswith(suffix):
                        break
                    q = q[: len(q) - len(suffix)]
                if v.type is not None and not types.has_type(q, v.type):
                    break
                extra[v] = q
        else:
            if not extra:  # a ground precondition that holds, or only '-' left to match
                yield from _join(preconditions, i + 1, reach, context, binding)
            elif all(v in terms for v in extra.values()):
                yield from _join(preconditions, i + 1, reach, context, {**binding, **extra})
