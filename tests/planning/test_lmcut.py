"""LM-cut with incremental h_max: admissible (never above the true cost to the goal) and at
least h_max, checked on every reachable state of small tasks against breadth-first distances."""

from __future__ import annotations

from collections import deque

import pytest

from symbiont.planning.best_first import Successors
from symbiont.planning.grounding import ground
from symbiont.planning.heuristics import INF, RelaxedTask, h_lmcut, h_max

from conftest import load_example


def _distances(task_name: str) -> tuple[RelaxedTask, dict[frozenset[int], float]]:
    """Every reachable state and its true (unit) cost to the goal, by BFS backwards."""
    task = ground(load_example(task_name).problem)
    succ = Successors(task.actions)
    edges: dict[frozenset[int], list[frozenset[int]]] = {}
    frontier, seen = deque([task.init]), {task.init}
    while frontier:
        s = frontier.popleft()
        for a in succ.applicable(s):
            t = succ.apply(s, a)
            edges.setdefault(t, []).append(s)
            if t not in seen:
                seen.add(t)
                frontier.append(t)
    goal = set(task.goal)
    dist = {s: 0.0 for s in seen if goal <= s}
    queue = deque(dist)
    while queue:
        t = queue.popleft()
        for s in edges.get(t, ()):
            if s not in dist:
                dist[s] = dist[t] + 1
                queue.append(s)
    return RelaxedTask.of(task), {s: dist.get(s, INF) for s in seen}


@pytest.mark.parametrize("example", ["sussman", "gripper"])
def test_lmcut_is_admissible_and_dominates_h_max(example: str) -> None:
    relaxed, distances = _distances(example)
    assert len(distances) > 1
    for state, true_cost in distances.items():
        h = h_lmcut(relaxed, state).value
        assert h <= true_cost, (sorted(state), h, true_cost)
        assert h >= h_max(relaxed, state).value
