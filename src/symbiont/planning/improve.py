"""Plan improvement after a satisficing search: shorter plans from the same ground task.

``search`` decomposes the job as the goal stack does (2.3) and so may commit to an order of its
goals that costs steps (blocksworld: a block put down only to be picked up again). Two cheap
repairs, both keeping the plan valid:

* **Greedy action elimination** (Fink and Yang; Nakhost and Müller's ``Aras``): for each step,
  replay the plan without it, skipping every later step that is no longer applicable; if the
  goal still holds at the end, the step and the skipped ones go. Repeated until nothing goes.
* **A second opinion** (``SearchPlanner.plan``): when the plan is much longer than the relaxed
  plan of the initial state, greedy best-first search over the whole task, bounded by a number
  of expansions, may find a shorter one; the shorter plan wins.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

from symbiont.planning.grounding import GroundAction

State = frozenset[int]
Goal = tuple[frozenset[int], ...]


def _holds(goal: Goal, s: State) -> bool:
    return any(alternative <= s for alternative in goal)


def eliminate(
    actions: Sequence[GroundAction], init: State, goal: Goal, path: Sequence[int]
) -> tuple[int, ...]:
    """``path`` with every step whose removal (and that of the steps it enables) keeps it a plan."""
    pre = {a: frozenset(actions[a].pre) for a in path}
    add = {a: frozenset(actions[a].add) for a in path}
    delete = {a: frozenset(actions[a].delete) for a in path}
    plan = list(path)
    changed = True
    while changed:
        changed = False
        state = init
        i = 0
        while i < len(plan):
            s = state
            kept: list[int] = []
            for a in plan[i + 1 :]:
                if pre[a] <= s:
                    s = (s - delete[a]) | add[a]
                    kept.append(a)
            if _holds(goal, s):
                plan[i:] = kept
                changed = True
                continue
            a = plan[i]
            state = (state - delete[a]) | add[a]
            i += 1
    return tuple(plan)


def shortcut(
    actions: Sequence[GroundAction],
    init: State,
    goal: Goal,
    path: Sequence[int],
    search: Callable[[State, frozenset[int], int], Sequence[int] | None],
    window: int = 10,
) -> tuple[int, ...]:
    """``path`` with windows replaced by shorter paths to what the rest of the plan needs.

    The plan is regressed from the goal: before step k the plan's remainder needs ``need[k]``
    (STRIPS regression), so any path from the state before step i to a state holding
    ``need[j]`` may replace steps i..j-1. ``search(state, target, longest)`` looks for one of
    at most ``longest`` steps.
    """
    plan = list(path)
    i = 0
    while i + 2 < len(plan):
        states = [init]
        for a in plan:
            s = states[-1]
            states.append((s - frozenset(actions[a].delete)) | frozenset(actions[a].add))
        final = states[-1]
        need = next(alt for alt in goal if alt <= final)
        needs = [need]
        for a in reversed(plan):
            need = (need - frozenset(actions[a].add)) | frozenset(actions[a].pre)
            needs.append(need)
        needs.reverse()
        j = min(len(plan), i + window)
        found = search(states[i], needs[j], j - i - 1)
        if found is not None and len(found) < j - i:
            plan[i:j] = found
            continue
        i += max(1, window // 2)
    return tuple(plan)
