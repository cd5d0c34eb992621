"""Allocation policies, by name: what the Dynamic Task Allocator minimises.

A policy scores each (subtask, resource) pair and each handover of the arm with a cost vector,
compared lexicographically; the allocator minimises the sum over the whole sequence exactly
(``allocator.py``). The CLI's ``--policy`` choices come from ``POLICIES``:

* ``min-time`` -- minimum expected time, retries counted (the policy 3.2.2 names); ties go to
  fewer handovers;
* ``max-success`` -- maximum probability that every subtask succeeds at its first attempt
  (the product over subtasks, so the sum of ``-log p``); ties by expected time, then fewer
  handovers;
* ``min-time-handover`` -- minimum expected makespan on the one arm: expected time plus
  ``handover_s`` each time control of the arm passes between resources.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

from symbiont.allocation.estimates import Estimate

Cost = tuple[float, ...]


class AllocationPolicy(Protocol):
    @property
    def name(self) -> str: ...

    @property
    def description(self) -> str: ...

    def step_cost(self, estimate: Estimate) -> Cost:
        """The cost of giving one subtask to one resource."""
        ...

    def handover_cost(self, handover_s: float) -> Cost:
        """The cost of passing the arm from one resource to another."""
        ...

    def why(self, chosen: Estimate, alternative: Estimate, handovers_saved: int) -> str:
        """Why ``chosen`` rather than ``alternative``; ``handovers_saved`` is how many more
        handovers the alternative would cost here, with its neighbours' resources kept."""
        ...


def _fastest(chosen: Estimate, alternative: Estimate) -> str | None:
    c, a = chosen.expected_s, alternative.expected_s
    if c < a:
        return f"fastest: {c:.1f} s vs {a:.1f} s for {alternative.resource}"
    if c == a:
        return f"as fast as {alternative.resource}"
    return None


def _keeps_arm(chosen: Estimate, alternative: Estimate, saved: int) -> str:
    slower = chosen.expected_s - alternative.expected_s
    s = "" if saved == 1 else "s"
    if saved > 0:
        return (
            f"keeps the arm: {slower:.1f} s slower than {alternative.resource},"
            f" saves {saved} handover{s}"
        )
    return f"keeps the arm for a run: {slower:.1f} s slower than {alternative.resource}"


@dataclass(frozen=True, slots=True)
class MinimumTime:
    name: str = "min-time"
    description: str = "minimum expected time, retries counted"

    def step_cost(self, estimate: Estimate) -> Cost:
        return (estimate.expected_s, 0.0)

    def handover_cost(self, handover_s: float) -> Cost:
        return (0.0, 1.0)

    def why(self, chosen: Estimate, alternative: Estimate, handovers_saved: int) -> str:
        return _fastest(chosen, alternative) or _keeps_arm(chosen, alternative, handovers_saved)


@dataclass(frozen=True, slots=True)
class MaximumSuccess:
    name: str = "max-success"
    description: str = "maximum probability of success; ties by expected time"

    def step_cost(self, estimate: Estimate) -> Cost:
        return (-math.log(estimate.p_success), estimate.expected_s, 0.0)

    def handover_cost(self, handover_s: float) -> Cost:
        return (0.0, 0.0, 1.0)

    def why(self, chosen: Estimate, alternative: Estimate, handovers_saved: int) -> str:
        c, a = chosen.p_success, alternative.p_success
        if c > a:
            return f"likeliest to succeed: p {c:.3f} vs {a:.3f} for {alternative.resource}"
        fastest = _fastest(chosen, alternative)
        if c == a and fastest:
            return f"as likely to succeed as {alternative.resource}; {fastest}"
        return f"as likely to succeed as {alternative.resource}; keeps the arm"


@dataclass(frozen=True, slots=True)
class MinimumTimeWithHandover:
    name: str = "min-time-handover"
    description: str = "minimum expected time plus handover_s per handover of the arm"

    def step_cost(self, estimate: Estimate) -> Cost:
        return (estimate.expected_s, 0.0)

    def handover_cost(self, handover_s: float) -> Cost:
        return (handover_s, 1.0)

    def why(self, chosen: Estimate, alternative: Estimate, handovers_saved: int) -> str:
        return _fastest(chosen, alternative) or _keeps_arm(chosen, alternative, handovers_saved)


POLICIES: dict[str, AllocationPolicy] = {
    p.name: p for p in (MinimumTime(), MaximumSuccess(), MinimumTimeWithHandover())
}

DEFAULT_POLICY = MinimumTimeWithHandover().name
"""The makespan on the one arm is what a job's expected time is, handovers and all."""
