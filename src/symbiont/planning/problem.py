"""What a planner is given, what it returns, and the interface every planner implements.

The Job Planner's task (2.3): given the environmental conditions E, the goal g and the
operator rules T, find actions t_1..t_n after which g is true. ``PlanningProblem`` holds the
five inputs of 2.2; ``PlanResult`` is the outcome, a plan or the reason there is none.
"""

from __future__ import annotations

import enum
from collections.abc import Callable

from symbiont.language.terms import Condition, ObjectTypes, RuleSet
from symbiont.planning.steps import PlanStep
from symbiont.values import field, frozen

TYPE_CHECKING = False  # not typing's: ``symbiont plan`` does not import typing (issue 9)
if TYPE_CHECKING:
    from typing import Protocol
else:
    Protocol = object  # ``Planner`` is only ever an annotation: no isinstance, no subclass


@frozen
class PlanningProblem:
    """The five inputs of the Job Planner (2.2)."""

    rules: RuleSet
    state: tuple[Condition, ...]
    goal: Condition
    types: ObjectTypes = field(default_factory=ObjectTypes)
    difficulties: frozenset[str] = frozenset()
    durations: tuple[tuple[str, float], ...] = ()
    """Expected duration of each action, by operator name: the cost an optimal plan minimises
    (the report's "time (the plan quickest to execute)", 2.3). Without it every action costs 1."""

    def cost_of(self) -> dict[str, float]:
        return dict(self.durations)


@frozen
class SearchProgress:
    """How far a search has got: what a progress line shows while it runs."""

    planner: str
    expansions: int
    f_bound: float
    """The greatest f = g + h expanded so far (A*: a lower bound on the optimal cost)."""
    elapsed_s: float


@frozen
class Limits:
    """Bounds that make every planner terminate."""

    max_iterations: int = 1_000_000
    """Goal-stack cycles (or search expansions) before giving up."""
    max_depth: int = 100_000
    """Deepest goal stack allowed."""
    max_seconds: float | None = None
    """Wall-clock time allowed, or no limit."""
    progress: Callable[[SearchProgress], None] | None = None
    """Called about once a second while an optimal search runs (``optimal``, ``fd-optimal``);
    planning itself never prints."""


class PlanStatus(enum.Enum):
    SOLVED = "solved"
    """A plan was found; after its last step the goal is true."""
    NO_PLAN = "no-plan"
    """No plan was found, and none was proved impossible: the planner is incomplete (the goal
    stack, 2.3.4), or it searched a finite universe of terms that may not hold every plan."""
    UNSOLVABLE = "unsolvable"
    """Proved: a complete planner over a sound grounding, with no limit hit, found that no
    plan reaches the goal."""
    NEEDS_BACKTRACKING = "needs-backtracking"
    """2.3.4: the faithful goal-stack planner reached a point where backtracking is needed."""
    LIMIT = "limit"
    """A limit of ``Limits`` was reached first."""


@frozen
class PlanResult:
    """The outcome of planning: status, plan (possibly partial), reason and counters."""

    status: PlanStatus
    planner: str
    goal: Condition
    steps: tuple[PlanStep, ...] = ()
    reason: str = ""
    iterations: int = 0

    @property
    def solved(self) -> bool:
        return self.status is PlanStatus.SOLVED

    @property
    def plan(self) -> tuple[str, ...]:
        """The task descriptions, as in Appendix B."""
        return tuple(str(s.name) for s in self.steps)


class Planner(Protocol):
    """A Job Planner: anything that turns a ``PlanningProblem`` into a ``PlanResult``."""

    name: str

    def plan(self, problem: PlanningProblem, limits: Limits | None = None) -> PlanResult: ...
