"""Plan kernels: from which step the existing plan still works in a changed world.

Beyond the report. 3.1 asks recovery to "re-use the existing job plan to the fullest extent
possible"; the triangle tables of STRIPS and PLANEX (Fikes, Hart and Nilsson 1972) say how.
The k-th *kernel* K_k of a plan t_0..t_{n-1} is what must hold in the world for
t_k..t_{n-1} to execute and reach the goal; execution resumes at the latest k whose kernel
holds. The kernels come from regressing the goal backwards through the plan, once::

    K_n = { goal }
    K_k = PRECONDITIONS(t_k)  ∪  regress(K_{k+1}, t_k)

What is checked, exactly. A *requirement* is a pattern g with a set G of *guards* (DELETE
LIST patterns of later steps). It holds in a world W when some condition c of W matches g
-- ``-`` and the goal's variables match anything, as ``satisfy`` matches (2.3.1) -- and no
guard matches c, as ``deleted_by`` matches (2.3.2). A step deletes, then adds (2.3.2):
W' = (W - {c : a DELETE pattern of t_k matches c}) ∪ ADD(t_k). So (g, G) holds in W' iff

1. some a in ADD(t_k) matches g and no guard matches a -- it holds whatever W was, and is
   dropped from the kernel; or
2. (g, G ∪ D) holds in W, D being the DELETE patterns of t_k that can match a condition
   that g matches. A ground g (every Cranfield precondition) that a DELETE pattern of t_k
   matches cannot hold in W' at all: no suffix starting at or before t_k can work, and the
   search stops there.

A precondition p of t_k is the requirement (p, {}) on the world before t_k. By induction
from the goal, t_k..t_{n-1} replays to the goal from W exactly when every requirement of
K_k holds in W -- provided the replay instantiates each step as the plan did.
``validate_plan`` instantiates an action from its header and binds what the header leaves
free from the world, so we call a step *determined* when its name has exactly one rule, that
rule is the step's own, and every variable of the rule occurs in its header: its replay is
then the plan's step in every world. Suffixes that hold a step that is not determined are
replayed with ``validate_plan`` instead (the kernels after that step stay exact).
``tests/recovery`` checks both against a replay of every suffix.

Cost: one pass over the plan's lists. Each requirement's truth in W is found once, when it
is made (a set lookup when it is ground), and a count of the unmet ones decides each k.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, replace

from symbiont.language.terms import Condition, RuleSet, Wildcard
from symbiont.planning.problem import PlanningProblem
from symbiont.planning.steps import PlanStep, matches_pattern
from symbiont.planning.unify import Unifier
from symbiont.planning.validate import validate_plan
from symbiont.planning.world import WorldModel


@dataclass(frozen=True, slots=True)
class Requirement:
    """A condition a kernel asks of the world: ``pattern`` matched by a condition that no
    ``guard`` (a DELETE LIST pattern of a later step) matches."""

    pattern: Condition
    guards: frozenset[Condition] = frozenset()

    def holds(self, world: WorldModel, unifier: Unifier) -> bool:
        p = self.pattern
        if p.is_ground:  # a ground requirement never carries guards: see ``_Regression.back``
            return p in world
        return any(self.matched_by(c, unifier) for c in world.candidates(p.name, p.args))

    def matched_by(self, c: Condition, unifier: Unifier) -> bool:
        """Whether the ground condition ``c`` witnesses this requirement."""
        p = self.pattern
        if p.name != c.name or len(p.args) != len(c.args):
            return False
        if unifier.match_ground(p, c, {}) is None:
            return False
        return not any(matches_pattern(d, c) for d in self.guards)


@dataclass(frozen=True, slots=True)
class Resumption:
    """Where the existing plan resumes: its latest suffix that works in the current world."""

    index: int
    """0-based index of the step to resume at; ``len(plan)`` when the goal already holds."""
    steps: tuple[PlanStep, ...]
    """The plan from ``index`` on, as a replay instantiates it."""


def latest_kernel(
    problem: PlanningProblem,
    world: WorldModel | Iterable[Condition],
    plan: Sequence[PlanStep],
) -> Resumption | None:
    """The latest k such that ``plan[k:]`` replays from ``world`` to the goal, or ``None``."""
    wm = world if isinstance(world, WorldModel) else WorldModel(world)
    n = len(plan)
    free = last_undetermined(problem.rules, plan)
    regression = _Regression(problem.goal, wm, Unifier(problem.types))
    if regression.holds:
        return Resumption(n, ())
    for k in range(n - 1, free, -1):
        regression.back(plan[k])
        if regression.impossible:
            return None
        if regression.holds:
            return Resumption(k, tuple(plan[k:]))
    here = replace(problem, state=tuple(wm))
    names = [s.name for s in plan]
    for k in range(free, -1, -1):
        v = validate_plan(here, names[k:])
        if v.ok:
            return Resumption(k, v.steps)
    return None


def replay_suffix(
    problem: PlanningProblem,
    world: WorldModel | Iterable[Condition],
    plan: Sequence[PlanStep],
    start: int = 0,
) -> tuple[PlanStep, ...] | None:
    """``plan[start:]`` as it replays from ``world`` to the goal, or ``None`` if it does not.

    Judged by its kernel when every step of it is determined (the steps are then the plan's
    own); else replayed by ``validate_plan`` from ``world``, in its order.
    """
    wm = world if isinstance(world, WorldModel) else WorldModel(world)
    if last_undetermined(problem.rules, plan) >= start:
        here = replace(problem, state=tuple(wm))
        v = validate_plan(here, [s.name for s in plan[start:]])
        return v.steps if v.ok else None
    regression = _Regression(problem.goal, wm, Unifier(problem.types))
    for k in range(len(plan) - 1, start - 1, -1):
        regression.back(plan[k])
        if regression.impossible:
            return None
    return tuple(plan[start:]) if regression.holds else None


def kernel_of(
    problem: PlanningProblem, plan: Sequence[PlanStep], k: int
) -> tuple[Requirement, ...] | None:
    """K_k, the kernel of ``plan[k:]``: the requirements a world must meet for it to replay
    to the goal, in the order the regression meets them; ``None`` if no world can meet
    them or a step from ``k`` on is not determined (the kernel would not be exact). A plan
    from the current world to a world where every requirement ``holds``, followed by
    ``plan[k:]``, reaches the goal."""
    if last_undetermined(problem.rules, plan) >= k:
        return None
    regression = _Regression(problem.goal, WorldModel(), Unifier(problem.types))
    for j in range(len(plan) - 1, k - 1, -1):
        regression.back(plan[j])
        if regression.impossible:
            return None
    patterns = (r for by_name in regression.patterns.values() for r in by_name)
    return (*(Requirement(c) for c in regression.ground), *patterns)


def last_undetermined(rules: RuleSet, plan: Sequence[PlanStep]) -> int:
    """Index of the last step of ``plan`` that is not determined by its header, else -1."""
    verdict: dict[tuple[str, int], bool] = {}
    for k in range(len(plan) - 1, -1, -1):
        op = plan[k].operator
        key = (op.name, op.index)
        known = verdict.get(key)
        if known is None:
            named = rules.named(op.name)
            header = set(op.header.variables())
            known = verdict[key] = (
                len(named) == 1
                and (named[0] is op or named[0] == op)
                and all(v in header for v in op.variables())
            )
        if not known:
            return k
    return -1


def _may_overlap(delete: Condition, pattern: Condition) -> bool:
    """Whether the DELETE pattern can match a condition that ``pattern`` matches."""
    if delete.name != pattern.name or len(delete.args) != len(pattern.args):
        return False
    return all(
        d is Wildcard.ANY or type(p) is not str or d == p
        for d, p in zip(delete.args, pattern.args, strict=True)
    )


class _Regression:
    """The kernels of a plan from the goal backwards, each judged in one world."""

    __slots__ = ("world", "unifier", "ground", "ground_index", "patterns", "unmet", "impossible")

    def __init__(self, goal: Condition, world: WorldModel, unifier: Unifier) -> None:
        self.world = world
        self.unifier = unifier
        self.ground: dict[Condition, bool] = {}
        """The ground requirements, each with whether it holds in the world ..."""
        self.ground_index = WorldModel()
        """... and indexed by their parameters, to find those a DELETE pattern matches."""
        self.patterns: dict[tuple[str, int], dict[Requirement, bool]] = {}
        """The other requirements by (name, arity), likewise."""
        self.unmet = 0
        self.impossible = False
        self.require(Requirement(goal))

    @property
    def holds(self) -> bool:
        """Whether the current kernel holds in the world."""
        return self.unmet == 0 and not self.impossible

    def require(self, r: Requirement) -> None:
        p = r.pattern
        if p.is_ground:
            self.require_ground(p)
            return
        patterns = self.patterns.setdefault((p.name, len(p.args)), {})
        if r not in patterns:
            ok = patterns[r] = r.holds(self.world, self.unifier)
            self.unmet += not ok

    def require_ground(self, c: Condition) -> None:
        if c not in self.ground:
            ok = self.ground[c] = c in self.world
            self.ground_index.add(c)
            self.unmet += not ok

    def back(self, step: PlanStep) -> None:
        """From K_{k+1} to K_k, ``step`` being t_k."""
        unifier = self.unifier
        ground = self.ground
        for a in step.add_list:  # 1: achieved by t_k
            if a in ground:
                self.unmet -= not ground.pop(a)
                self.ground_index.remove(a)
            patterns = self.patterns.get((a.name, len(a.args)))
            if patterns:
                for r in [r for r in patterns if r.matched_by(a, unifier)]:
                    self.unmet -= not patterns.pop(r)
        for d in step.delete_list:  # 2: must survive t_k's DELETE LIST
            if ground and (
                d in ground
                if d.is_ground
                else any(
                    matches_pattern(d, g) for g in self.ground_index.candidates(d.name, d.args)
                )
            ):
                self.impossible = True
                return
            patterns = self.patterns.get((d.name, len(d.args)))
            if patterns:
                for r in [r for r in patterns if d not in r.guards and _may_overlap(d, r.pattern)]:
                    self.unmet -= not patterns.pop(r)
                    self.require(Requirement(r.pattern, r.guards | {d}))
        for p in step.preconditions:
            if p.is_ground:
                self.require_ground(p)
            else:
                self.require(Requirement(p))
