"""Interchangeable objects of a ground task, and A* over one state per orbit (``optimal``).

Two objects are *interchangeable* when swapping their names everywhere maps the ground task
onto itself: every atom to an atom, the initial state and the goal to themselves, and every
action to an action with the same cost. The swaps found this way generate, on each class of
mutually interchangeable objects, the whole symmetric group of the class (transpositions
generate it), and the classes together a group of symmetries of the task. States in one
orbit of that group have the same cost to the goal, so A* may keep one state per orbit
(*orbit search*: Pochter, Zohar & Rosenschein 2011; Domshlak, Katz & Shleyfman 2012) and
stays optimal and complete. Gripper's balls, the report's identical pins (2.2.4: objects of
one type), the spare grippers of a robot: a task with k interchangeable objects has up to k!
states per orbit that A* with LM-cut would otherwise expand one by one.

``canonical`` maps a state to a member of its orbit: per class, each object's *profile*
(the atoms of the state it occurs in, with it blanked out) is computed, and the objects are
renamed in the order of their profiles. A class is used only when no atom mentions two of
its objects (``on(b1,b2)`` among interchangeable blocks would need graph canonisation); the
classes are renamed one after another, so two members of an orbit can still get different
representatives when atoms join two classes (``carry(ball,gripper)``) -- fewer states are
merged, never states of different orbits. A plan found among representatives is mapped back
to the task's own objects step by step (``real_path``).
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Sequence

from symbiont.language.terms import Condition, Param
from symbiont.planning.grounding import GroundAction
from symbiont.values import frozen

State = frozenset[int]
Goal = tuple[frozenset[int], ...]
Renaming = dict[str, str]
"""A permutation of objects: each moved object's new name."""

_Key = tuple[str, tuple[Param, ...]]
"""An atom by its name and parameters."""
_Signature = tuple[frozenset[int], frozenset[int], frozenset[int], float]


@frozen
class _Class:
    """One class of interchangeable objects, arranged for renaming states."""

    members: tuple[str, ...]
    """In name order: the representative gives the i-th profile the i-th name."""
    member_of: dict[int, int]
    """For each atom that mentions a member: which (its index in ``members``)."""
    template: dict[int, int]
    """For each such atom: a number for the atom with its member blanked out."""
    swapped: dict[int, tuple[int, ...]]
    """For each such atom: the atom with its member replaced by each member in turn."""


class Symmetry:
    """The interchangeable objects of a task (``find``), and states renamed by them."""

    def __init__(
        self,
        atoms: Sequence[Condition],
        actions: Sequence[GroundAction],
        classes: Sequence[_Class],
        index: dict[_Key, int],
    ) -> None:
        """``index``: each atom's number by its name and parameters (``find``'s)."""
        self.atoms = atoms
        self.actions = actions
        self.classes = tuple(classes)
        self._index = index
        self._by_signature: dict[_Signature, int] = {}
        for i, a in enumerate(actions):
            self._by_signature.setdefault(_signature(a), i)

    @property
    def objects(self) -> tuple[tuple[str, ...], ...]:
        """The classes of interchangeable objects, each in name order."""
        return tuple(c.members for c in self.classes)

    def canonical(self, s: State) -> tuple[State, Renaming]:
        """A member of the orbit of ``s``, and the renaming that takes ``s`` to it."""
        renaming: Renaming = {}
        for c in self.classes:
            member_of, template = c.member_of, c.template
            profiles: list[list[int]] = [[] for _ in c.members]
            mentioning = [p for p in s if p in member_of]
            if not mentioning:
                continue
            for p in mentioning:
                profiles[member_of[p]].append(template[p])
            order = sorted(range(len(c.members)), key=lambda m: sorted(profiles[m]))
            target = [0] * len(order)
            for new, old in enumerate(order):
                target[old] = new
            if all(target[m] == m for m in range(len(target))):
                continue
            swapped = c.swapped
            s = frozenset(swapped[p][target[member_of[p]]] if p in member_of else p for p in s)
            for old, new in enumerate(target):
                if old != new:
                    renaming[c.members[old]] = c.members[new]
        return s, renaming

    def rename_action(self, a: int, renaming: Renaming) -> int:
        """The action ``a`` with its objects renamed (one of the same effects and cost)."""
        if not renaming:
            return a
        act = self.actions[a]
        signature = (
            frozenset(self._rename_atom(p, renaming) for p in act.pre),
            frozenset(self._rename_atom(p, renaming) for p in act.add),
            frozenset(self._rename_atom(p, renaming) for p in act.delete),
            act.cost,
        )
        return self._by_signature[signature]

    def _rename_atom(self, p: int, renaming: Renaming) -> int:
        atom = self.atoms[p]
        args = tuple(renaming.get(x, x) if type(x) is str else x for x in atom.args)
        return self._index[(atom.name, args)]

    def real_path(
        self,
        init: State,
        steps: Sequence[tuple[State, int]],
        apply: Callable[[State, int], State],
    ) -> tuple[int, ...]:
        """The task's own actions for a path among representatives: ``steps`` are the
        representative states and the action taken in each, from ``canonical(init)``;
        ``apply(state, action)`` gives a successor."""
        _, first = self.canonical(init)
        back: Renaming = _inverse(first)  # representative -> the task's objects
        plan = []
        for state, a in steps:
            plan.append(self.rename_action(a, back))
            _, further = self.canonical(apply(state, a))
            back = _compose(_inverse(further), back)
        return tuple(plan)


def find(
    atoms: Sequence[Condition],
    actions: Sequence[GroundAction],
    init: State,
    goal: Goal,
) -> Symmetry | None:
    """The interchangeable objects of a task (``None``: none are)."""
    index = {(a.name, a.args): i for i, a in enumerate(atoms)}
    mentions: dict[str, list[int]] = {}
    for i, a in enumerate(atoms):
        for x in set(a.args):
            if type(x) is not str:
                return None  # not a ground task of constants: no renaming is safe
            mentions.setdefault(x, []).append(i)
    goal_atoms = {p for alternative in goal for p in alternative}
    # what a renaming cannot change: where an object occurs in the atoms, the initial state,
    # the goal, and the actions (by name, place and cost); only objects alike are tried
    seen: dict[str, Counter[tuple[object, ...]]] = {x: Counter() for x in mentions}
    for x, where in mentions.items():
        seen[x].update(
            (atoms[i].name, atoms[i].args.index(x), i in init, i in goal_atoms) for i in where
        )
    for act in actions:
        header = act.step.name
        for place, x in enumerate(header.args):
            if type(x) is str and x in seen:
                seen[x][(header.name, place, act.cost, len(act.pre), len(act.add))] += 1
    invariant = {x: tuple(sorted(c.items(), key=repr)) for x, c in seen.items()}
    signatures = {_signature(a) for a in actions}
    touching: dict[int, list[int]] = {}
    for k, act in enumerate(actions):
        for p in {*act.pre, *act.add, *act.delete}:
            touching.setdefault(p, []).append(k)
    goal_set = set(goal)
    groups: dict[tuple[object, ...], list[str]] = {}
    for x in sorted(mentions):
        groups.setdefault(invariant[x], []).append(x)
    classes: list[list[str]] = []
    for candidates in groups.values():
        found: list[list[str]] = []
        for x in candidates:
            for cls in found:
                if _is_symmetry(
                    x, cls[0], atoms, index, mentions, touching, actions, signatures, init, goal_set
                ):
                    cls.append(x)
                    break
            else:
                found.append([x])
        classes += [c for c in found if len(c) > 1]
    arranged = [c for c in (_arrange(members, atoms, index) for members in classes) if c]
    return Symmetry(atoms, actions, arranged, index) if arranged else None


def _is_symmetry(
    x: str,
    y: str,
    atoms: Sequence[Condition],
    index: dict[_Key, int],
    mentions: dict[str, list[int]],
    touching: dict[int, list[int]],
    actions: Sequence[GroundAction],
    signatures: set[_Signature],
    init: State,
    goal: set[frozenset[int]],
) -> bool:
    """Whether swapping ``x`` and ``y`` maps the task onto itself (only the atoms that
    mention them, and the actions over those atoms, can move)."""
    swap = {x: y, y: x}
    image: dict[int, int] = {}
    for i in (*mentions[x], *mentions[y]):
        a = atoms[i]
        j = index.get((a.name, tuple(swap.get(v, v) if type(v) is str else v for v in a.args)))
        if j is None or (i in init) != (j in init):
            return False
        image[i] = j
    moved = image.keys()
    if any(not moved.isdisjoint(alternative) for alternative in goal):
        mapped = {frozenset(image.get(p, p) for p in alternative) for alternative in goal}
        if mapped != goal:
            return False
    for k in {k for i in moved for k in touching.get(i, ())}:
        act = actions[k]
        signature = (
            frozenset(image.get(p, p) for p in act.pre),
            frozenset(image.get(p, p) for p in act.add),
            frozenset(image.get(p, p) for p in act.delete),
            act.cost,
        )
        if signature not in signatures:
            return False
    return True


def _arrange(
    members: list[str],
    atoms: Sequence[Condition],
    index: dict[_Key, int],
) -> _Class | None:
    """A class arranged for renaming, or ``None`` when an atom mentions two of its members."""
    position = {x: m for m, x in enumerate(members)}
    member_of: dict[int, int] = {}
    template: dict[int, int] = {}
    swapped: dict[int, tuple[int, ...]] = {}
    templates: dict[tuple[str, tuple[Param | None, ...]], int] = {}
    for i, a in enumerate(atoms):
        inside = [x for x in a.args if x in position]
        if not inside:
            continue
        if len(set(inside)) > 1:
            return None
        x = inside[0]
        member_of[i] = position[x]
        blank: tuple[str, tuple[Param | None, ...]] = (
            a.name,
            tuple(None if v == x else v for v in a.args),
        )
        template[i] = templates.setdefault(blank, len(templates))
        row = []
        for y in members:
            j = index.get((a.name, tuple(y if v == x else v for v in a.args)))
            if j is None:
                return None
            row.append(j)
        swapped[i] = tuple(row)
    return _Class(tuple(members), member_of, template, swapped)


def _signature(a: GroundAction) -> _Signature:
    return frozenset(a.pre), frozenset(a.add), frozenset(a.delete), a.cost


def _inverse(r: Renaming) -> Renaming:
    return {new: old for old, new in r.items()}


def _compose(first: Renaming, then: Renaming) -> Renaming:
    """The renaming ``then`` after ``first``."""
    out = {x: then.get(y, y) for x, y in first.items()}
    out.update({x: y for x, y in then.items() if x not in first})
    return {x: y for x, y in out.items() if x != y}
