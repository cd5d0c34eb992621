"""Deriving a new or revised plan after a task execution problem (3.3).

Called once the human has told the Monitor to replan (3.2.1), with the current world model,
the whole current plan, the subtask that was interrupted and the EMT condition that failed.
The remedies, in order:

1. **FIX** (3.3): the problem event p_k of P that the violated condition is, its plan fix F_k
   instantiated from that condition's arguments and inserted into the plan "prior to the
   subtask during which the event occurred"; accepted only if the repaired remainder replays
   from the current world to the goal. When several events match, the first (in the
   recovery file's order) whose repaired remainder replays is used.
2. **KERNEL** (beyond the report, ``kernel``): the latest step of the existing plan from which
   its remainder is still valid in the current world -- later than the interrupted step when
   the world is already further on, earlier when work must be redone.
3. **REPLAN**: a new plan from the current world model, by a planner of ``PLANNERS``: first
   to the kernel of the interrupted step -- a plan that puts back what the rest of the old
   plan needs (``kernel.kernel_of``), followed by that rest, re-using all of it (3.1: "to the
   fullest extent possible") and far cheaper than planning the whole job again; else a
   complete plan to the goal.

The interrupted step is where execution stands: the first step of the plan not completed. A
violated PRECONDITION or CONTINUING CONDITION stops that step, so the fix goes before it and
the step is then redone. A violated ADD LIST condition is found after a step ended without
achieving it, so the interrupted step is the one after it; the fix goes before that one and
stands for the failed step (``missed(*object)`` re-does the Grasp). Either way the fix goes
"prior to" the interrupted step, and ``during`` patterns are matched against the step in
which the event occurred: the interrupted one, or for an ADD LIST failure the one before.

"Replays" is always the verdict of ``validate_plan`` from the current world, but the old
plan's part of a repaired plan, and a planner's new plan, are judged by their kernel
(``kernel.replay_suffix``), which gives that verdict in a fraction of the time.

Pure: no bus, no printing, no clock but ``time.perf_counter`` for ``Recovery.seconds``.
"""

from __future__ import annotations

import enum
import time
from collections.abc import Sequence, Set
from dataclasses import dataclass, replace

from symbiont.language.terms import Condition, Operator, RuleSet
from symbiont.planners import PLANNERS
from symbiont.planning.problem import Limits, Planner, PlanningProblem
from symbiont.planning.steps import PlanStep, matches_pattern
from symbiont.planning.unify import Unifier
from symbiont.planning.validate import validate_plan
from symbiont.planning.world import WorldModel
from symbiont.recovery.fixes import ConditionCheck, PlanFixes, RecognisedEvent
from symbiont.recovery.kernel import kernel_of, last_undetermined, latest_kernel, replay_suffix


class RecoveryKind(enum.Enum):
    """How the plan was recovered."""

    FIX = "fix"
    """3.3: the plan fix of a recognised problem event was inserted and the repaired plan
    replays to the goal; ``inserted`` holds its subtasks."""
    KERNEL = "kernel"
    """No fix applied (or none replayed): the existing plan resumes at ``resume_at``, the
    latest step from which it is still valid in the current world."""
    REPLAN = "replan"
    """No fix and no valid remainder: a complete plan from the current world model."""
    FAILED = "failed"
    """Nothing reaches the goal from the current world: ``reason`` says why."""


@dataclass(frozen=True, slots=True)
class Recovery:
    """The outcome of a recovery: the new remainder of the plan and how it was found."""

    kind: RecoveryKind
    actions: tuple[PlanStep, ...]
    """The new remainder of the plan, from now to the goal, instantiated by the replay."""
    inserted: tuple[PlanStep, ...] = ()
    """FIX: the fix's subtasks, the first ``len(inserted)`` of ``actions``."""
    resume_at: int | None = None
    """KERNEL: 0-based index in the old plan where execution resumes (``len(plan)`` if the
    goal already holds). FIX: where the old plan continues after the inserted subtasks (the
    interrupted step)."""
    event: str = ""
    """The problem event recognised, instantiated (``dropped(Lever)``); '' if none."""
    reason: str = ""
    seconds: float = 0.0
    """Time from the call to the repaired plan being ready (wall clock)."""

    @property
    def recovered(self) -> bool:
        return self.kind is not RecoveryKind.FAILED

    @property
    def plan(self) -> tuple[str, ...]:
        """The task descriptions of the new remainder, as in Appendix B."""
        return tuple(str(s.name) for s in self.actions)


def recover(
    problem: PlanningProblem,
    current_world: Set[Condition] | Sequence[Condition],
    plan: Sequence[PlanStep],
    interrupted: int,
    violated: Condition | None,
    fixes: PlanFixes | None,
    planner: str = "search",
    limits: Limits | None = None,
    *,
    check: ConditionCheck | None = None,
    max_redo: int | None = None,
    step_names: Sequence[str] | None = None,
) -> Recovery:
    """Recover from a problem with execution at ``plan[interrupted]``.

    ``interrupted`` (0-based) is the first step not completed: the step a PRECONDITION or
    CONTINUING CONDITION failure stopped, or the step after the one whose ADD LIST failed
    (``len(plan)`` after the last step). ``violated`` is the EMT condition that failed, or
    ``None`` (an overrun, or the human's own judgement): then no event is recognised.
    ``check`` says which check found it; without it, it is PRECONDITION if ``violated`` is a
    precondition of the interrupted step, else CONTINUING -- pass ``ADD_LIST`` explicitly.
    ``fixes`` ``None`` is an empty P. ``planner`` and ``limits`` are for a complete replan.
    ``max_redo`` bounds how many steps before the interrupted one a kernel resumption may
    repeat (``None``: any); a kernel further back is not used, and the plan is made again.
    ``step_names`` say how the reason names each step of ``plan`` (a run's stable numbering,
    ``step 27`` or ``subtask 8.1's``); without them, by its 1-based place in ``plan``.
    """
    start = time.perf_counter()
    if not 0 <= interrupted <= len(plan):
        raise IndexError(f"interrupted step {interrupted} is not in a plan of {len(plan)} steps")
    state = _state(current_world)
    here = replace(problem, state=state)
    world = WorldModel(state)
    notes: list[str] = []

    def done(
        kind: RecoveryKind,
        actions: Sequence[PlanStep],
        inserted: tuple[PlanStep, ...] = (),
        resume_at: int | None = None,
    ) -> Recovery:
        seconds = time.perf_counter() - start
        return Recovery(kind, tuple(actions), inserted, resume_at, event, "; ".join(notes), seconds)

    event = ""
    if violated is not None:
        check = check or _check_of(plan, interrupted, violated)
        during = interrupted - 1 if check is ConditionCheck.ADD_LIST else interrupted
        subtask = plan[during].name if 0 <= during < len(plan) else None
        unifier = Unifier(problem.types)
        for recognised in (fixes or PlanFixes()).recognise(violated, check, subtask, unifier):
            event = event or str(recognised.name)
            resume = interrupted
            outcome = _try_fix(here, plan, resume, recognised, step_names)
            if isinstance(outcome, str):
                notes.append(outcome)
                continue
            inserted, actions = outcome
            where = _step(plan, resume, step_names)
            notes.append(
                f"{recognised.name}: plan fix {', '.join(map(str, recognised.fix))}"
                f" inserted before {where} replays to {problem.goal}"
            )
            event = str(recognised.name)
            return done(RecoveryKind.FIX, actions, inserted, resume)
        if not event:
            notes.append(f"{violated} ({check.value}) is no problem event of {_file(fixes)}")
    resumption = latest_kernel(problem, world, plan)
    if (
        resumption is not None
        and max_redo is not None
        and interrupted - resumption.index > max_redo
    ):
        notes.append(
            f"the plan is valid again only from {_step(plan, resumption.index, step_names)},"
            f" {interrupted - resumption.index} steps back (more than {max_redo})"
        )
        resumption = None
    elif resumption is None:
        notes.append("no remainder of the plan is valid in the current world")
    if resumption is not None:
        k = resumption.index
        if k == len(plan):
            notes.append(f"{problem.goal} already holds: nothing is left to do")
        else:
            delta = k - interrupted
            how = (
                f"skipping {delta} step{'s' * (delta != 1)} already done"
                if delta > 0
                else f"redoing {-delta} step{'s' * (delta != -1)}"
                if delta < 0
                else "at the interrupted step"
            )
            notes.append(
                f"the plan is still valid from {_step(plan, k, step_names)}: resuming there, {how}"
            )
        return done(RecoveryKind.KERNEL, resumption.steps, resume_at=k)
    chosen = PLANNERS.get(planner)
    if chosen is None:
        notes.append(f"no planner is named {planner!r} (known: {', '.join(PLANNERS)})")
        return done(RecoveryKind.FAILED, ())
    repaired = _plan_to_kernel(here, plan, interrupted, chosen, limits, step_names)
    if not isinstance(repaired, str):
        made, rest = repaired
        notes.append(
            f"{planner} planned {made} steps to the kernel of"
            f" {_step(plan, interrupted, step_names)};"
            f" the plan goes on from there"
        )
        return done(RecoveryKind.REPLAN, rest)
    notes.append(repaired)
    result = chosen.plan(here, limits)
    if not result.solved:
        notes.append(f"{planner} found no plan from the current world: {result.reason}")
        return done(RecoveryKind.FAILED, ())
    replayed = replay_suffix(here, world, result.steps)
    if replayed is None:
        reason = validate_plan(here, [s.name for s in result.steps]).reason
        notes.append(f"{planner}'s new plan does not replay: {reason}")
        return done(RecoveryKind.FAILED, ())
    notes.append(f"{planner} planned {len(result.steps)} steps from the current world")
    return done(RecoveryKind.REPLAN, replayed)


def _try_fix(
    here: PlanningProblem,
    plan: Sequence[PlanStep],
    resume: int,
    recognised: RecognisedEvent,
    step_names: Sequence[str] | None = None,
) -> tuple[tuple[PlanStep, ...], tuple[PlanStep, ...]] | str:
    """The fix's steps and the repaired remainder, or why the repair does not replay.

    The fix is replayed from the current world by ``validate_plan``; the old plan from
    ``resume`` on is then judged by its kernel in the world after the fix -- the verdict a
    replay of the whole would give (``kernel``). A remainder with a step the kernel cannot
    judge is replayed with the fix in one go instead."""
    name = recognised.name
    if not recognised.ground:
        return f"{name}: its plan fix {', '.join(map(str, recognised.fix))} is not ground"
    fix = recognised.fix
    if last_undetermined(here.rules, plan) >= resume:  # replay fix and remainder in one go
        v = validate_plan(here, [*fix, *(s.name for s in plan[resume:])])
        if not v.ok:
            return f"{name}: the repaired plan does not replay: {v.reason}"
        return v.steps[: len(fix)], v.steps
    v = validate_plan(here, fix)
    if not v.ok and v.failed_step <= len(fix):
        return f"{name}: its plan fix does not replay: {v.reason}"
    rest = replay_suffix(here, v.final_state, plan, resume)
    if rest is None:
        where = _step(plan, resume, step_names)
        return f"{name}: the plan does not replay from {where} after its plan fix"
    return v.steps, (*v.steps, *rest)


KERNEL_GOAL = Condition("Kernel_holds", ())
"""The goal of a plan to a kernel: added by an operator whose preconditions are the kernel."""


def _plan_to_kernel(
    here: PlanningProblem,
    plan: Sequence[PlanStep],
    k: int,
    chosen: Planner,
    limits: Limits | None,
    step_names: Sequence[str] | None = None,
) -> tuple[int, tuple[PlanStep, ...]] | str:
    """A plan from the current world to K_k, then ``plan[k:]``, as it replays: the number of
    new steps and the whole remainder; or why there is none."""
    where = _step(plan, k, step_names)
    kernel = kernel_of(here, plan, k) if k < len(plan) else None
    if not kernel:
        return f"no kernel of {where} to plan to"
    wanted = tuple(dict.fromkeys(r.pattern for r in kernel))
    reach = Operator(Condition("Reach_kernel", ()), wanted, (), (KERNEL_GOAL,), len(here.rules))
    to_kernel = replace(here, rules=RuleSet((*here.rules, reach)), goal=KERNEL_GOAL)
    result = chosen.plan(to_kernel, limits)
    if not result.solved:
        return f"no plan to the kernel of {where}: {result.reason}"
    names = [s.name for s in result.steps if s.operator is not reach]
    v = validate_plan(here, names)
    if not v.ok and v.failed_step <= len(names):
        return f"the plan to the kernel of {where} does not replay: {v.reason}"
    reached, unifier = WorldModel(v.final_state), Unifier(here.types)
    if not all(r.holds(reached, unifier) for r in kernel):  # a guard the plan went against
        return f"the plan to the kernel of {where} leaves it unmet"
    return len(names), (*v.steps, *plan[k:])


def _check_of(plan: Sequence[PlanStep], interrupted: int, violated: Condition) -> ConditionCheck:
    if interrupted < len(plan):
        if any(matches_pattern(p, violated) for p in plan[interrupted].preconditions):
            return ConditionCheck.PRECONDITION
    return ConditionCheck.CONTINUING


def _state(world: Set[Condition] | Sequence[Condition]) -> tuple[Condition, ...]:
    """A world model as a planning state; an unordered set in a reproducible order."""
    if isinstance(world, Set):
        return tuple(sorted(world, key=str))
    return tuple(dict.fromkeys(world))


def _step(plan: Sequence[PlanStep], k: int, names: Sequence[str] | None = None) -> str:
    """How a reason names step ``k`` (0-based) of the old plan: by ``names[k]``, else by its
    1-based number."""
    if k >= len(plan):
        return "the end of the plan"
    return f"{names[k] if names is not None else f'step {k + 1}'} {plan[k].name}"


def _file(fixes: PlanFixes | None) -> str:
    return fixes.source if fixes is not None and fixes.source else "the plan fixes"
