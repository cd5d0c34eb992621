"""Capability learning: the Automated Monitor's fourth duty (3.1).

"The final responsibility of the Automated Monitor is to observe the actual performances of
the resources (human and robot) during task execution and adjust the resource capability
parameters as necessary to reflect the true resource capabilities. This function is
significant for the Dynamic Task Allocator, since it uses the capability parameters to
derive appropriate task allocation recommendations." The report says no more; this module
is our reading of it.

Program flow: the Monitor turns each finished subtask into an ``Observation`` (which
resource, the operator names of its elements, the seconds it took, the attempts it made and
whether it succeeded; ``observation_of`` reads one from a ``Dispatch`` and its
``SubtaskCompleted``) and gives it to ``Learner.observe``. ``Learner.resources()`` is then
the resources with their capability parameters adjusted, for the DTA's next allocation;
``Learner.changes()`` says what moved, for the run summary; ``learning_store`` saves the
estimates with the job's state and loads them for the next run.

The estimate of one resource at one action (``CapabilityEstimate``) is a running one, of
one *attempt*, as a ``Capability`` is:

* the prior from the resources file counts as ``prior_weight`` pseudo-observations of one
  attempt each, at its ``mean_s``, ``spread_s`` and ``p_success``: a few runs move the
  figures, but do not overturn them;
* the mean and spread of the duration of an attempt are Welford's running mean and sum of
  squared deviations, each observation weighted by its attempts (a subtask seen only as
  its total time over ``a`` attempts gives their mean, whose variance is ``spread²/a``);
  ``spread_s² = M2 / n``, ``n`` counting the prior's pseudo-observations and the
  observations;
* ``p_success = successes / attempts``, prior pseudo-attempts included.

A subtask of several actions (a grouped ``Find`` + ``Move_Arm``, 2.3.8) is observed only as a
whole, and its observation is split among its actions by their current estimates:

* each action succeeded once (if the subtask failed, one of them never did: the successes
  are ``k - 1`` of ``k`` actions, shared equally); the failed attempts go to the actions in
  proportion to the failures each is expected to make before succeeding,
  ``(1 - p) / p`` (equally when none is expected to fail);
* the seconds go to the actions in proportion to their current mean estimates times the
  attempts given them: every action's per-attempt sample is its current mean scaled by the
  same factor, observed seconds over the seconds the current means predict;
* the squared deviation of the observed seconds from that prediction goes to the actions in
  proportion to their current variances times their attempts (as the variances of
  independent attempts add), so the spread of the whole is learned too. (Splitting it by
  the means instead would leave each action only the shared relative deviation, and
  underestimate every spread.)

So a grouped subtask teaches the ratios of its actions' figures nothing -- the observations
cannot tell them apart -- but scales them, within those ratios, to what the subtask is seen
to take; an action also seen alone (a ``Move_Arm`` outside a group) learns its own. For one
action all three rules are the plain running estimates.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import TYPE_CHECKING

from symbiont.allocation.resources import Capability, Resource, Resources
from symbiont.errors import CapabilityError

if TYPE_CHECKING:
    from symbiont.bus.messages import Dispatch, SubtaskCompleted

DEFAULT_PRIOR_WEIGHT = 5.0
"""How many observations the resources file's figures count for."""

Key = tuple[str, str]
"""(resource name, action name)."""


@dataclass(frozen=True, slots=True)
class Observation:
    """What the Automated Monitor observed of one subtask's execution (3.1)."""

    resource: str
    actions: tuple[str, ...]
    """The operator names of the subtask's elements, in order (``Find``, not ``Find(Nut)``)."""
    seconds: float
    """How long the subtask took, every attempt of every element included."""
    attempts: int
    """Attempts made over all its elements: one per element when nothing was retried."""
    success: bool

    def __post_init__(self) -> None:
        if not isinstance(self.resource, str) or not self.resource:
            raise CapabilityError(f"observation: expected a resource name, found {self.resource!r}")
        if not isinstance(self.actions, tuple) or not self.actions:
            raise CapabilityError(
                f"observation of {self.resource}: expected the subtask's action names,"
                f" found {self.actions!r}"
            )
        for action in self.actions:
            if not isinstance(action, str) or not action or "(" in action:
                raise CapabilityError(
                    f"observation of {self.resource}: expected an operator name such as"
                    f" 'Find', found {action!r}"
                )
        seconds = self.seconds
        if isinstance(seconds, bool) or not isinstance(seconds, int | float):
            raise CapabilityError(f"observation of {self.resource}: seconds {seconds!r}")
        if not (math.isfinite(seconds) and seconds >= 0):
            raise CapabilityError(
                f"observation of {self.resource}: seconds must be at least 0, not {seconds}"
            )
        least = len(self.actions) if self.success else 1
        if isinstance(self.attempts, bool) or not isinstance(self.attempts, int):
            raise CapabilityError(
                f"observation of {self.resource}: expected a whole number of attempts,"
                f" found {self.attempts!r}"
            )
        if self.attempts < least:
            raise CapabilityError(
                f"observation of {self.resource}: expected at least {least} attempts"
                f" ({'one per action of a successful subtask' if self.success else 'one'}),"
                f" found {self.attempts}"
            )


_RETRIED = re.compile(r"success after (\d+) attempts?\Z")


def observation_of(dispatch: Dispatch, completed: SubtaskCompleted) -> Observation:
    """The observation of a dispatched subtask from the message that ended it.

    Its outcome is ``success`` (one attempt per element), ``success after N attempts`` or
    ``failure``; a failure does not say how many attempts were made, so it counts one per
    element until the Monitor observes each attempt.
    """
    actions = _actions_of(dispatch)
    outcome = completed.outcome
    retried = _RETRIED.match(outcome)
    if outcome == "success":
        attempts, success = len(actions), True
    elif retried:
        attempts, success = int(retried.group(1)), True
    elif outcome == "failure":
        attempts, success = len(actions), False
    else:
        raise CapabilityError(
            f"subtask {completed.subtask_id}: expected the outcome 'success', 'success after N"
            f" attempts' or 'failure', found {outcome!r}"
        )
    return Observation(completed.resource, actions, completed.actual_s, attempts, success)


def cut_short(dispatch: Dispatch, seconds: float) -> Observation:
    """The observation of a subtask the Monitor interrupted after ``seconds`` (an overrun the
    human reallocated or replanned): it took at least that long, and did not get done."""
    actions = _actions_of(dispatch)
    return Observation(dispatch.resource, actions, seconds, len(actions), False)


def _actions_of(dispatch: Dispatch) -> tuple[str, ...]:
    """The operator names of a dispatched subtask's elements (``Find``, not ``Find(Nut)``)."""
    return tuple(e.split("(", 1)[0] for e in dispatch.elements)


def _positive(value: float) -> bool:
    return math.isfinite(value) and value > 0


@dataclass(frozen=True, slots=True)
class CapabilityEstimate:
    """The running estimate of one resource's capability at one action: one attempt.

    The state is what the learned-capabilities file holds: Welford's sum of squared
    deviations ``M2`` is kept as ``spread_s = sqrt(M2 / n)``, so that a saved and loaded
    estimate is the same one, to the bit.
    """

    n: float
    """Observations so far, the prior's ``prior_weight`` pseudo-observations included."""
    mean_s: float
    """Mean duration of an attempt, weighted by attempts."""
    spread_s: float
    """Standard deviation of the duration of an attempt."""
    attempts: float
    """Attempts so far, prior pseudo-attempts included (fractional where a grouped subtask
    was split among its actions)."""
    successes: float

    def __post_init__(self) -> None:
        if not _positive(self.n):
            raise CapabilityError(f"n must be a positive count, not {self.n}")
        if not _positive(self.mean_s):
            raise CapabilityError(f"mean_s must be a positive number of seconds, not {self.mean_s}")
        if not (math.isfinite(self.spread_s) and self.spread_s >= 0):
            raise CapabilityError(f"spread_s must be at least 0 seconds, not {self.spread_s}")
        if not _positive(self.attempts):
            raise CapabilityError(f"attempts must be a positive count, not {self.attempts}")
        if not (_positive(self.successes) and self.successes <= self.attempts):
            raise CapabilityError(
                f"successes must be above 0 and at most the attempts ({self.attempts}),"
                f" not {self.successes}"
            )

    @classmethod
    def prior(cls, capability: Capability, weight: float) -> CapabilityEstimate:
        """The resources file's figures as ``weight`` observations of one attempt each."""
        return cls(
            weight, capability.mean_s, capability.spread_s, weight, weight * capability.p_success
        )

    @property
    def m2(self) -> float:
        """Welford's sum of squared deviations (attempt-weighted)."""
        return self.n * self.spread_s**2

    @property
    def p_success(self) -> float:
        return min(1.0, self.successes / self.attempts)

    def capability(self) -> Capability:
        return Capability(self.mean_s, self.spread_s, self.p_success)

    def updated(
        self,
        seconds_per_attempt: float,
        attempts: float,
        successes: float,
        squared_deviation: float | None = None,
    ) -> CapabilityEstimate:
        """With one more observation: ``attempts`` attempts that took ``seconds_per_attempt``
        each on average, ``successes`` of them successful.

        ``squared_deviation`` is the observation's ``attempts * (seconds_per_attempt -
        mean_s)²``, Welford's term, unless a split of a grouped subtask gives it otherwise.
        """
        total = self.attempts + attempts
        delta = seconds_per_attempt - self.mean_s
        mean = self.mean_s + delta * attempts / total
        if squared_deviation is None:
            squared_deviation = attempts * delta**2
        # Welford: attempts * delta * (x - mean') = attempts * delta² * (old total / total)
        m2 = self.m2 + squared_deviation * self.attempts / total
        n = self.n + 1
        if not mean > 0:  # every sample is >= 0 and the prior's mean > 0; rounding aside
            mean = self.mean_s
        return CapabilityEstimate(
            n, mean, math.sqrt(max(m2, 0.0) / n), total, self.successes + successes
        )


@dataclass(frozen=True, slots=True)
class Change:
    """How one resource's capability at one action moved (for the run summary)."""

    resource: str
    action: str
    before: Capability
    """At the learner's start: the resources file's, or what earlier runs had learned."""
    after: Capability
    observations: int = 0
    """Observations of it since the start (a grouped subtask counts for each action)."""


@dataclass(frozen=True, slots=True)
class Share:
    """One action's part of an observation of a subtask."""

    action: str
    seconds_per_attempt: float
    attempts: float
    successes: float
    squared_deviation: float
    """Its part of the squared deviation of the subtask's seconds from what the current
    means predict, in Welford's terms: ``attempts * (seconds_per_attempt - mean_s)²`` for a
    subtask of one action."""


def split_observation(
    observation: Observation, estimates: Iterable[CapabilityEstimate]
) -> tuple[Share, ...]:
    """Each action's share of an observation, by the current ``estimates`` of its actions
    (in the same order): see the module's docstring."""
    current = list(estimates)
    k = len(observation.actions)
    if len(current) != k:
        raise CapabilityError(f"expected {k} estimates, one per action, found {len(current)}")
    successes = k if observation.success else min(k - 1, observation.attempts - 1)
    failures = observation.attempts - successes
    retries = [(1 - e.p_success) / e.p_success for e in current]
    total_retries = sum(retries)
    weights = [r / total_retries for r in retries] if total_retries > 0 else [1 / k] * k
    attempts = [successes / k + failures * w for w in weights]
    predicted = sum(e.mean_s * a for e, a in zip(current, attempts, strict=True))
    scale = observation.seconds / predicted if predicted > 0 else 0.0
    deviation = observation.seconds - predicted
    variance = sum(e.spread_s**2 * a for e, a in zip(current, attempts, strict=True))
    shares = []
    for action, e, a in zip(observation.actions, current, attempts, strict=True):
        if a <= 0:
            continue
        x = e.mean_s * scale
        if variance > 0:
            squared = e.spread_s**2 * deviation**2 / variance
        else:  # no spread to go by (every prior spread 0): the means' split
            squared = a * (x - e.mean_s) ** 2
        shares.append(Share(action, x, a, successes / k, squared))
    return tuple(shares)


class Learner:
    """The running estimates of every resource's capabilities, from the observations so far.

    ``estimates`` are what earlier runs learned (``learning_store.load_learned``); a pair
    (resource, action) without one starts from the resources file's capability as
    ``prior_weight`` pseudo-observations.
    """

    def __init__(
        self,
        resources: Resources,
        prior_weight: float = DEFAULT_PRIOR_WEIGHT,
        estimates: Mapping[Key, CapabilityEstimate] | None = None,
    ) -> None:
        if isinstance(prior_weight, bool) or not _positive(prior_weight):
            raise CapabilityError(f"prior_weight must be a positive count, not {prior_weight}")
        self.prior_weight = float(prior_weight)
        self._resources = resources
        self._estimates: dict[Key, CapabilityEstimate] = {}
        for (name, action), e in (estimates or {}).items():
            self._resource(name, f"a learned capability of {name} at {action}")
            self._estimates[(name, action)] = e
        self._start = {key: e.capability() for key, e in self._estimates.items()}
        self._observed: dict[Key, int] = {}

    @property
    def prior_resources(self) -> Resources:
        """The resources as the resources file gave them."""
        return self._resources

    @property
    def estimates(self) -> Mapping[Key, CapabilityEstimate]:
        """The learned estimates (observed or loaded), by resource in the resources file's
        order, then action name."""
        order = {name: i for i, name in enumerate(self._resources.names)}
        keys = sorted(self._estimates, key=lambda k: (order[k[0]], k[1]))
        return MappingProxyType({k: self._estimates[k] for k in keys})

    def estimate(self, resource: str, action: str) -> CapabilityEstimate:
        """The current estimate: learned, or the prior."""
        learned = self._estimates.get((resource, action))
        if learned is not None:
            return learned
        r = self._resource(resource, f"an estimate of {resource} at {action}")
        return CapabilityEstimate.prior(r.capability(action), self.prior_weight)

    def observe(self, observation: Observation) -> None:
        self._resource(observation.resource, f"an observation of {observation.resource}")
        current = [self.estimate(observation.resource, a) for a in observation.actions]
        for share in split_observation(observation, current):
            key = (observation.resource, share.action)
            self._estimates[key] = self.estimate(*key).updated(
                share.seconds_per_attempt, share.attempts, share.successes, share.squared_deviation
            )
            self._observed[key] = self._observed.get(key, 0) + 1

    def resources(self) -> Resources:
        """The resources with their learned capability parameters: same resources, kinds,
        defaults, ``cannot`` and ``must``; an action learned gets its own capability."""
        out = []
        for r in self._resources:
            learned = {a: e.capability() for (name, a), e in self._estimates.items()
                       if name == r.name}  # fmt: skip
            if not learned:
                out.append(r)
                continue
            actions = dict(r.actions) | learned
            out.append(Resource(r.name, r.kind, r.default, actions, r.cannot, r.must))
        return Resources(tuple(out), self._resources.handover_s, self._resources.source)

    def changes(self) -> list[Change]:
        """Every capability that moved since the learner started, in the order of
        ``estimates``."""
        out = []
        for (name, action), e in self.estimates.items():
            before = self._start.get((name, action))
            if before is None:
                before = self._resource(name, "").capability(action)
            after = e.capability()
            if after != before:
                out.append(
                    Change(name, action, before, after, self._observed.get((name, action), 0))
                )
        return out

    def _resource(self, name: str, what: str) -> Resource:
        r = self._resources.get(name)
        if r is None:
            raise CapabilityError(
                f"{what}: expected a resource of {', '.join(self._resources.names)}, found {name!r}"
            )
        return r
