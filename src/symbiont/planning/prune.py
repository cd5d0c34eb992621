"""Sound pruning of a ground task: relevance and detours through mutually exclusive facts.

The grounding (``planning/grounding.py``) keeps every action whose ADD list meets a relevant
condition. In the report's Cranfield job (2.4, Appendix A) that includes ``Release(x)`` for
every term ``x`` of the universe, since it adds ``Handempty`` (a precondition of ``Grasp``),
and with it ``Grasp(x)``, ``Find(x)`` and ``Move_Arm(Curr_Loc,x:Hover_pos)``: 268 actions
where 120 can matter. Picking up a casing's home position only to put it down again is a
*detour*: it ends where it began. This module removes such detours, and only what no plan
needs, so that the pruned task has a plan exactly when the task has one, and its cheapest
plans cost the same (``docs/decisions.md``, "Pruning the ground task").

Two facts are **mutually exclusive** when they lie in one *mutex group*, a set of facts of
which at most one holds in every reachable state. A group is proved as Fast Downward's
translator proves its invariants (Helmert 2009, "Concise finite-domain representations for
PDDL planning tasks", section 5), here on the ground task: at most one member holds
initially, and every action that adds a member adds only one and either deletes a member it
requires or deletes every other member. ``{Handempty, Grasped(x) for every x}`` is one.

**Detour.** Let ``w`` be a fact that neither the initial state nor the goal holds, ``A`` the
actions that add it and ``C`` the others that require it. ``w`` is a detour through ``f``
when every action of ``A`` adds nothing but ``w`` (of the facts the task tracks) and requires
``f`` or ``w``; every action of ``C`` adds nothing but ``f``; and every other action that
deletes ``f`` without adding it requires a fact mutually exclusive with ``w``. Then any plan
that uses ``A`` or ``C`` stays a plan, and is shorter, with every action of ``A`` and ``C``
left out: step by step, the shortened plan's state holds every fact of the original's but
``w``, and holds ``f`` whenever the original holds ``w`` (actions have positive preconditions
only). So the actions of ``A`` and ``C`` can be dropped; then relevance drops what only they
needed.

**Relevance.** An action that adds no fact the goal or a kept action requires can be left out
of any plan (leaving it out only leaves more facts true), so it is dropped, repeatedly.
"""

from __future__ import annotations

from collections.abc import Sequence

from symbiont.values import replace

TYPE_CHECKING = False  # not typing's: ``symbiont plan`` does not import typing (issue 9)

if TYPE_CHECKING:
    from symbiont.planning.ground_task import GroundAction, GroundTask


def prune(task: GroundTask, relevant: bool = False) -> GroundTask:
    """``task`` without detours and without the actions no kept action or goal needs.

    ``relevant``: every action of ``task`` adds a fact the goal or another action requires
    already (the grounding's ground relevance), so the first pass of relevance is skipped."""
    actions = list(task.actions) if relevant else _relevant(task.actions, task.goal)
    while True:
        drop = _Detours(actions, task.init, task.goal).find()
        if not drop:
            break
        actions = _relevant([a for i, a in enumerate(actions) if i not in drop], task.goal)
    if len(actions) == len(task.actions):
        return task
    return _renumber(task, actions)


def _relevant(actions: Sequence[GroundAction], goal: Sequence[int]) -> list[GroundAction]:
    """The actions that add a fact the goal or another such action requires."""
    adders: dict[int, list[int]] = {}
    for i, a in enumerate(actions):
        for q in a.add:
            adders.setdefault(q, []).append(i)
    needed = set(goal)
    queue = list(needed)
    kept: set[int] = set()
    while queue:
        for i in adders.get(queue.pop(), ()):
            if i not in kept:
                kept.add(i)
                for p in actions[i].pre:
                    if p not in needed:
                        needed.add(p)
                        queue.append(p)
    return [a for i, a in enumerate(actions) if i in kept]


class _Detours:
    """The actions of every detour of one action set (the module's docstring)."""

    def __init__(
        self, actions: Sequence[GroundAction], init: frozenset[int], goal: Sequence[int]
    ) -> None:
        self.actions = actions
        self.init = init
        self.goal = frozenset(goal)
        self.adders: dict[int, list[int]] = {}
        self.users: dict[int, list[int]] = {}
        for i, a in enumerate(actions):
            for q in a.add:
                self.adders.setdefault(q, []).append(i)
            for p in a.pre:
                self.users.setdefault(p, []).append(i)
        shared: dict[int, frozenset[int]] = {}  # actions share delete tuples (Move_Arm's)
        self.deletes = [
            shared.get(id(a.delete)) or shared.setdefault(id(a.delete), frozenset(a.delete))
            for a in actions
        ]
        self.groups: list[frozenset[int]] = []
        self.failed: set[tuple[int, int]] = set()
        self.guarded: dict[tuple[int, frozenset[int]], tuple[list[int], dict[int, list[int]]]] = {}

    def find(self) -> set[int]:
        drop: set[int] = set()
        needed = self.goal | self.users.keys()  # what is not needed may be added freely
        actions = self.actions
        for w, adders in self.adders.items():
            if w in self.init or w in self.goal or w not in needed:
                continue
            consumers = [i for i in self.users[w] if w not in actions[i].add]
            adds = {q for i in consumers for q in actions[i].add if q in needed}
            if len(adds) != 1:
                continue
            (f,) = adds
            if f == w or not all(
                {q for q in actions[i].add if q in needed} == {w}
                and (f in actions[i].pre or w in actions[i].pre)
                for i in adders
            ):
                continue
            group = self.group(f, w)
            if group is None:
                continue
            detour = set(adders) | set(consumers)
            unguarded, guarded_by = self.guards(f, group)
            if all(i in detour for i in unguarded) and all(
                i in detour for i in guarded_by.get(w, ())
            ):
                drop |= detour
        return drop

    def guards(self, f: int, group: frozenset[int]) -> tuple[list[int], dict[int, list[int]]]:
        """The actions that delete ``f`` without adding it: those that require no member of
        ``group``, and by member, those that require that member of ``group`` only."""
        key = (f, group)
        found = self.guarded.get(key)
        if found is None:
            unguarded: list[int] = []
            guarded_by: dict[int, list[int]] = {}
            for i, d in enumerate(self.deletes):
                if f in d and f not in self.actions[i].add:
                    members = group.intersection(self.actions[i].pre)
                    if not members:
                        unguarded.append(i)
                    elif len(members) == 1:
                        guarded_by.setdefault(next(iter(members)), []).append(i)
            found = self.guarded[key] = (unguarded, guarded_by)
        return found

    def group(self, f: int, w: int) -> frozenset[int] | None:
        """A proved mutex group holding ``f`` and ``w``, or None if none was found."""
        for g in self.groups:
            if f in g and w in g:
                return g
        if (f, w) in self.failed:
            return None
        found = self._grow({f, w})
        if found is None:
            self.failed.add((f, w))
        else:
            self.groups.append(found)
        return found

    def _grow(self, group: set[int]) -> frozenset[int] | None:
        """Grow ``group`` by the facts its adders consume until it is an invariant, or fail."""
        todo = list(group)
        while todo:
            for i in self.adders.get(todo.pop(), ()):
                if self._balanced(i, group):
                    continue
                a = self.actions[i]
                consumed = [p for p in a.pre if p in self.deletes[i] and p not in a.add]
                if not consumed:
                    return None
                group.add(consumed[0])
                todo.append(consumed[0])
        if len(group & self.init) > 1:
            return None
        # growing may have unbalanced an adder checked before: check them all once more
        if not all(self._balanced(i, group) for h in group for i in self.adders.get(h, ())):
            return None
        return frozenset(group)

    def _balanced(self, i: int, group: set[int]) -> bool:
        """Action ``i`` keeps at most one member of ``group`` true."""
        a = self.actions[i]
        added = [q for q in a.add if q in group]
        if len(added) > 1:
            return False
        deleted = self.deletes[i]
        if any(p in group and (p in deleted or p in added) for p in a.pre):
            return True  # it trades a member it requires for the one it adds
        return all(g in deleted for g in group if g not in added)  # it clears the rest


def _renumber(task: GroundTask, actions: list[GroundAction]) -> GroundTask:
    """``task`` with ``actions`` only, over the atoms the goal and those actions require."""
    used = dict.fromkeys(task.goal)
    for a in actions:
        used.update(dict.fromkeys(a.pre))
    old = list(used)
    new = {q: i for i, q in enumerate(old)}
    shared: dict[int, tuple[int, ...]] = {}

    def keep(t: tuple[int, ...]) -> tuple[int, ...]:
        hit = shared.get(id(t))
        if hit is None:
            hit = shared[id(t)] = tuple(new[q] for q in t if q in new)
        return hit

    return replace(
        task,
        atoms=tuple(task.atoms[q] for q in old),
        actions=tuple(
            type(a)(a.step, keep(a.pre), keep(a.add), keep(a.delete), a.cost) for a in actions
        ),
        init=frozenset(new[q] for q in task.init if q in new),
        goal=tuple(new[g] for g in task.goal),
    )
