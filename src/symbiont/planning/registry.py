"""The planners Symbiont knows, by name; the CLI's ``--planner`` choices come from here."""

from __future__ import annotations

from symbiont.pddl.fast_downward import FD_PLANNERS
from symbiont.planning.backtracking import BacktrackingPlanner
from symbiont.planning.goalstack import GoalStackPlanner
from symbiont.planning.problem import Planner
from symbiont.planning.search import OptimalPlanner, SearchPlanner

PLANNERS: dict[str, Planner] = {
    GoalStackPlanner.name: GoalStackPlanner(),
    BacktrackingPlanner.name: BacktrackingPlanner(),
    SearchPlanner.name: SearchPlanner(),
    OptimalPlanner.name: OptimalPlanner(),
    **FD_PLANNERS,
}
