"""What a subtask is expected to cost each resource, from its capability parameters.

A subtask is allocated as one unit (2.3.8: ``Find`` + ``Move_Arm`` go to one resource), so its
estimate for a resource combines the capabilities of its elements, each by its action name
(the resource's ``default`` for an action it does not list):

* a failed attempt at an element is retried until it succeeds, so the number of attempts is
  geometric and the element's expected time is ``mean_s / p_success``; the subtask's
  ``expected_s`` is the sum over its elements -- the expected completion time the
  Automated Monitor compares with the elapsed time (3.2.2);
* ``p_success`` is the product of the elements' probabilities: that every element succeeds
  at its first attempt;
* ``spread_s`` is the standard deviation of the completion time, retries included: for one
  element with ``N ~ Geometric(p)`` attempts of mean ``m`` and deviation ``s``, the variance
  is ``s²/p + m²(1-p)/p²``; elements are independent, so variances add.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from symbiont.allocation.resources import Resource
from symbiont.planning.task_tree import Subtask


@dataclass(frozen=True, slots=True)
class Estimate:
    """One resource on one subtask."""

    resource: str
    expected_s: float
    """Expected time to complete the subtask, retries included."""
    spread_s: float
    """Standard deviation of that time."""
    p_success: float
    """Probability that every element succeeds at its first attempt."""
    blocked_by: str | None = None
    """The action of the subtask that the resource cannot do, if any."""
    refused: bool = False
    """Whether it is blocked because it would need more than ``MAX_ATTEMPTS`` attempts."""

    @property
    def able(self) -> bool:
        return self.blocked_by is None


def actions_of(subtask: Subtask) -> tuple[str, ...]:
    """The action (operator) names of a subtask's elements, in order."""
    return tuple(e.name.name for e in subtask.elements)


MAX_ATTEMPTS = 50.0
"""The most attempts per success (1 / p_success) a resource may be expected to need at an
action: past it, the resource is refused that action, as if it could not do it, with the
reason -- a run that retries 1e9 times never ends (issue 15)."""


def estimate(subtask: Subtask, resource: Resource) -> Estimate:
    expected = variance = 0.0
    p_all = 1.0
    blocked = None
    refused = False
    for action in actions_of(subtask):
        c = resource.capability(action)
        p = c.p_success
        if blocked is None and action in resource.cannot:
            blocked = action
        elif blocked is None and 1.0 / p > MAX_ATTEMPTS:
            refused = True
            blocked = (
                f"{action} (p_success {p:g}: {1.0 / p:.3g} attempts expected per success,"
                f" more than {MAX_ATTEMPTS:g})"
            )
        expected += c.mean_s / p
        variance += c.spread_s**2 / p + (c.mean_s / p) ** 2 * (1 - p)  # p**2 may underflow
        p_all *= p
    return Estimate(resource.name, expected, math.sqrt(variance), p_all, blocked, refused)
