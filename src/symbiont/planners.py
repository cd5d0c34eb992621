"""The planners Symbiont knows, by name: the one registry the CLI's ``--planner`` choices, the
Job Planner module on the bus and recovery's complete replan all look planners up in.

It lives above ``planning/`` and ``pddl/`` so that neither imports the other to be listed: the
report's goal-stack planner (2.3) and the search planners are in ``planning/``, Fast Downward's
glue in ``pddl/``. Each entry is an explicit factory that imports its planner's module the first
time the planner is asked for, so naming the planners (``sorted(PLANNERS)``, ``--help``) imports
none of them, and ``symbiont plan`` loads only the planner it runs.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping

TYPE_CHECKING = False  # not typing's: ``symbiont plan`` does not import typing (issue 9)
if TYPE_CHECKING:
    from symbiont.planning.problem import Planner


def _goalstack() -> Planner:
    from symbiont.planning.goalstack import GoalStackPlanner

    return GoalStackPlanner()


def _backtrack() -> Planner:
    from symbiont.planning.backtracking import BacktrackingPlanner

    return BacktrackingPlanner()


def _search() -> Planner:
    from symbiont.planning.search import SearchPlanner

    return SearchPlanner()


def _optimal() -> Planner:
    from symbiont.planning.search import OptimalPlanner

    return OptimalPlanner()


def _fd() -> Planner:
    from symbiont.pddl.fast_downward import FD_PLANNERS

    return FD_PLANNERS["fd"]


def _fd_optimal() -> Planner:
    from symbiont.pddl.fast_downward import FD_PLANNERS

    return FD_PLANNERS["fd-optimal"]


class PlannerRegistry(Mapping[str, "Planner"]):
    """A read-only mapping from planner names to planners, each made on first look-up."""

    def __init__(self, factories: Mapping[str, Callable[[], Planner]]) -> None:
        self._factories = dict(factories)
        self._made: dict[str, Planner] = {}

    def __getitem__(self, name: str) -> Planner:
        planner = self._made.get(name)
        if planner is None:
            planner = self._factories[name]()  # KeyError for an unknown name, as a dict
            self._made[name] = planner
        return planner

    def __iter__(self) -> Iterator[str]:
        return iter(self._factories)

    def __len__(self) -> int:
        return len(self._factories)

    def __contains__(self, name: object) -> bool:
        return name in self._factories


PLANNERS = PlannerRegistry(
    {
        "goalstack": _goalstack,
        "backtrack": _backtrack,
        "search": _search,
        "optimal": _optimal,
        "fd": _fd,
        "fd-optimal": _fd_optimal,
    }
)
"""Every planner by its ``name``; the CLI's ``--planner`` choices are ``sorted(PLANNERS)``."""

DEFAULT_SECONDS: dict[str, float] = {"optimal": 60.0, "fd-optimal": 60.0}
"""``symbiont plan``'s default ``--time-limit`` for planners that may search for a long time
(an optimal plan of a 17-part job is beyond both); the others have none."""
