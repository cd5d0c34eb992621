"""Whether a goal can be reached at all: the delete relaxation (a check before planning).

Ignoring every DELETE list (2.3.2), the conditions that can ever hold grow monotonically
from the state; if the goal is not among them, no planner can reach it, whatever it does.
``symbiont check`` says so before anyone waits for a planner to give up.
"""

from __future__ import annotations

from symbiont.planning.grounding import GroundingError, ground
from symbiont.planning.problem import PlanningProblem


def relaxed_reachable(problem: PlanningProblem) -> bool | None:
    """``False`` if no plan can reach the goal even with DELETE lists ignored; ``True`` if a
    relaxed plan does (a real plan may still not); ``None`` if it cannot tell: the task is
    too large to ground (``GroundingError``), or grounding left operators out."""
    try:
        task = ground(problem)
    except GroundingError:
        return None
    if task.skipped:  # operators left out of the grounding: the relaxation is incomplete
        return None if not task.goal else True
    return bool(task.goal)
