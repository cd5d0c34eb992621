"""Export a job to PDDL: the ground task of ``grounding.ground`` as STRIPS (with typing).

The report's language is not PDDL's: rules build names from strings (``*loc>Hover_pos``), a
``*`` variable may be bound by nothing but the goal (``Find(*object)``), and a DELETE condition
with ``-`` removes every condition it matches (2.3.2). The ground task has none of that: each
ground action becomes a PDDL action without parameters whose precondition and effects are
ground atoms, and its ``-`` deletes are already the atoms they match. So the export is exact:
a PDDL plan is a plan of the job and the other way round. (STRIPS may delete an atom that is
false, which is what a ``-`` delete that matches nothing does.)

Every report name -- condition names by arity, objects (``Casing1:Hover_pos`` among them),
object types and actions -- gets a unique legal PDDL name from ``names.PddlNames``, one
namespace for all of them; ``ExportNames`` keeps the map to read a PDDL plan back. Objects of
exactly one type (2.2.4) are typed with it. The goal is its one ground condition; a goal that
several conditions can meet (one with variables) gets a goal action per alternative, each
adding a fresh ``Goal_reached``, which is the PDDL goal.

The ``pddl`` package builds and prints the PDDL (``pddl.core``, ``pddl.formatter``).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any, NamedTuple

from pddl.action import Action
from pddl.core import Domain, Problem
from pddl.formatter import domain_to_string, problem_to_string
from pddl.logic import Constant, Predicate, Variable
from pddl.logic.base import And, Not
from pddl.requirements import Requirements

from symbiont.language.terms import Condition, ObjectTypes
from symbiont.pddl.names import PddlNames, pddl_spelling
from symbiont.planning.grounding import GroundTask, ground
from symbiont.planning.problem import PlanningProblem
from symbiont.planning.steps import PlanStep

GOAL_PREDICATE = "Goal_reached"
GOAL_ACTION = "Reach_goal"


@dataclass(frozen=True, slots=True)
class ExportedAction:
    """What one PDDL action of an export stands for."""

    header: Condition | None
    """The ground operator header, the task description of Appendix B; ``None`` for a goal
    action, which stands for no step of the job."""
    step: PlanStep | None = field(default=None, compare=False)
    """The plan step, when the export was made in this process (not read from JSON)."""


@dataclass(frozen=True, slots=True)
class ExportNames:
    """The names of an export, PDDL name to report name, to read PDDL plans back."""

    objects: Mapping[str, str]
    predicates: Mapping[str, tuple[str, int]]
    """PDDL predicate to the report condition name and its number of parameters."""
    types: Mapping[str, str]
    actions: Mapping[str, ExportedAction]
    _folded: dict[str, ExportedAction] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        folded = {k.casefold(): v for k, v in self.actions.items()}
        object.__setattr__(self, "_folded", folded)

    def action(self, pddl_name: str) -> ExportedAction | None:
        """The action a PDDL name stands for, in any case (planners print lower case)."""
        return self._folded.get(pddl_name.casefold())

    def to_json(self) -> dict[str, Any]:
        def header(a: ExportedAction) -> dict[str, Any] | None:
            if a.header is None:
                return None
            return {"name": a.header.name, "args": [str(p) for p in a.header.args]}

        return {
            "objects": dict(self.objects),
            "predicates": {k: {"name": n, "arity": a} for k, (n, a) in self.predicates.items()},
            "types": dict(self.types),
            "actions": {k: header(a) for k, a in self.actions.items()},
        }

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> ExportNames:
        def action(h: Mapping[str, Any] | None) -> ExportedAction:
            if h is None:
                return ExportedAction(None)
            return ExportedAction(Condition(str(h["name"]), tuple(str(a) for a in h["args"])))

        return cls(
            {str(k): str(v) for k, v in data["objects"].items()},
            {str(k): (str(v["name"]), int(v["arity"])) for k, v in data["predicates"].items()},
            {str(k): str(v) for k, v in data["types"].items()},
            {str(k): action(v) for k, v in data["actions"].items()},
        )


class PddlExport(NamedTuple):
    """The PDDL texts of a job and the names to read its plans back."""

    domain_text: str
    problem_text: str
    names: ExportNames


def export_pddl(problem: PlanningProblem, name: str = "") -> PddlExport:
    """The PDDL domain and problem of ``problem``'s ground task; ``name`` names the domain."""
    return export_task(ground(problem), problem, name)


def export_task(task: GroundTask, problem: PlanningProblem, name: str = "") -> PddlExport:
    """The PDDL of a ground task of ``problem`` (the planner grounds once and keeps the task)."""
    names = PddlNames()
    predicate_of: dict[tuple[str, int], str] = {}
    for atom in task.atoms:
        key = (atom.name, len(atom.args))
        if key not in predicate_of:
            predicate_of[key] = names.name(("predicate", *key), atom.name)
    object_names = list(dict.fromkeys(str(p) for atom in task.atoms for p in atom.args))
    object_of = {o: names.name(("object", o), o) for o in object_names}
    type_of = _object_types(object_names, problem.types)
    pddl_type = {t: names.name(("type", t), t) for t in dict.fromkeys(type_of.values())}

    def atom_formula(i: int) -> Predicate:
        atom = task.atoms[i]
        pred = predicate_of[(atom.name, len(atom.args))]
        return Predicate(pred, *(Constant(object_of[str(p)]) for p in atom.args))

    actions: dict[str, ExportedAction] = {}
    pddl_actions = []
    for i, a in enumerate(task.actions):
        header = a.step.name
        text = "--".join([header.name, *(str(p) for p in header.args)])
        action_name = names.name(("action", i), text)
        actions[action_name] = ExportedAction(header, a.step)
        # DELETE then ADD (2.3.2): an atom both deleted and added stays, so only add it
        kept = [j for j in a.delete if j not in a.add]
        effects = [atom_formula(j) for j in a.add] + [Not(atom_formula(j)) for j in kept]
        pddl_actions.append(
            Action(
                action_name,
                [],
                precondition=And(*(atom_formula(j) for j in a.pre)),
                effect=And(*effects),
            )
        )

    goal_predicates: list[Predicate] = []
    if len(task.goal) == 1:
        goal = atom_formula(task.goal[0])
    else:  # several alternatives, or none reachable (no goal action: unsolvable)
        reached = names.name(("goal",), GOAL_PREDICATE)  # apart from the job's own names
        goal = Predicate(reached)
        goal_predicates.append(Predicate(reached))
        for k, g in enumerate(task.goal, 1):
            action_name = names.name(("goal", k), f"{GOAL_ACTION}-{k}")
            actions[action_name] = ExportedAction(None)
            pddl_actions.append(Action(action_name, [], precondition=atom_formula(g), effect=goal))

    requirements = [Requirements.STRIPS] + ([Requirements.TYPING] if pddl_type else [])
    domain_name = PddlNames().name("domain", pddl_spelling(name or str(problem.goal)).strip("-"))
    domain = Domain(
        domain_name,
        requirements=requirements,
        types={pddl_type[t]: None for t in pddl_type},
        constants=[
            Constant(object_of[o], pddl_type[type_of[o]] if o in type_of else None)
            for o in object_names
        ],
        predicates=[
            Predicate(p, *(Variable(f"x{k}") for k in range(1, arity + 1)))
            for (_, arity), p in predicate_of.items()
        ]
        + goal_predicates,
        actions=pddl_actions,
    )
    pddl_problem = Problem(  # by domain name: pyperplan reads no :requirements in a problem
        f"{domain_name}-problem",
        domain_name=domain.name,
        init=[atom_formula(i) for i in sorted(task.init)],
        goal=goal,
    )
    pddl_problem.check(domain)
    export_names = ExportNames(
        {v: k for k, v in object_of.items()},
        {v: k for k, v in predicate_of.items()},
        {v: k for k, v in pddl_type.items()},
        actions,
    )
    return PddlExport(
        domain_to_string(domain) + "\n", problem_to_string(pddl_problem) + "\n", export_names
    )


def _object_types(objects: Iterable[str], types: ObjectTypes) -> dict[str, str]:
    """The type of each object that has exactly one in the object types input (2.2.4)."""
    out = {}
    for o in objects:
        of = types.types_of.get(o, frozenset())
        if len(of) == 1:
            out[o] = next(iter(of))
    return out
