"""Plan validation: replay a plan against the rules from the job's environmental state.

Each action is matched to an operator rule of its name (2.2.1) whose header it instantiates;
variables the header leaves free are bound from the world model by the preconditions, in
order, as 2.3.1 binds them. Its preconditions must hold; then its DELETE and ADD lists are
applied (2.3.2). After the last action the goal must hold. The replay is independent of how
the plan was found, so it checks every planner alike.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from symbiont.language.terms import Condition, Param, Variable
from symbiont.planning.problem import PlanningProblem
from symbiont.planning.steps import (
    PlanStep,
    UninstantiableError,
    apply_step,
    instantiate,
    use_of,
)
from symbiont.planning.unify import Unifier, resolve_condition
from symbiont.planning.world import WorldModel, satisfy


@dataclass(frozen=True, slots=True)
class Validation:
    """The outcome of a replay: ``ok``, or the first action that fails and why."""

    ok: bool
    steps: tuple[PlanStep, ...]
    """The actions replayed successfully, instantiated."""
    failed_step: int = 0
    """1-based number of the failing action; ``len(plan) + 1`` when only the goal fails."""
    condition: Condition | None = None
    """The precondition (or goal) that does not hold."""
    reason: str = ""
    final_state: frozenset[Condition] = frozenset()


def validate_plan(problem: PlanningProblem, actions: Sequence[Condition]) -> Validation:
    """Replay ``actions`` (ground operator headers) from the problem's state."""
    world = WorldModel(problem.state)
    unifier = Unifier(problem.types)
    done: list[PlanStep] = []
    for k, action in enumerate(actions, 1):
        operators = problem.rules.named(action.name)
        if not operators:
            return Validation(
                False, tuple(done), k, None, f"no operator rule is named {action.name}"
            )
        failure: tuple[Condition | None, str] | None = None
        first: tuple[Condition | None, str] = (None, f"no rule named {action.name} applies")
        for op in operators:
            bindings = unifier.unify(action, op.header, {})
            if bindings is None:
                failure = failure or (None, f"{action} does not match the rule {op.header}")
                continue
            unmet = _bind_preconditions(op.preconditions, world, unifier, bindings)
            if unmet is not None:
                failure = failure or (unmet, f"precondition {unmet} of {action} does not hold")
                continue
            try:
                step, _ = instantiate(use_of(op, {}), bindings, problem.types)
            except UninstantiableError as e:
                failure = failure or (None, str(e))
                continue
            apply_step(step, world)
            done.append(step)
            break
        else:
            condition, why = failure or first
            return Validation(False, tuple(done), k, condition, f"step {k}: {why}")
    if satisfy(world, problem.goal, unifier, {}) is None:
        return Validation(
            False,
            tuple(done),
            len(actions) + 1,
            problem.goal,
            f"after the last step the goal {problem.goal} does not hold",
            world.snapshot(),
        )
    return Validation(True, tuple(done), final_state=world.snapshot())


def _bind_preconditions(
    preconditions: Sequence[Condition],
    world: WorldModel,
    unifier: Unifier,
    bindings: dict[Variable, Param],
) -> Condition | None:
    """Bind ``bindings`` further so every precondition holds; the first that cannot, else None."""
    for p in preconditions:
        extra = satisfy(world, p, unifier, bindings)
        if extra is None:
            return resolve_condition(p, bindings)
        bindings.update(extra)
    return None
