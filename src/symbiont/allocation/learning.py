"""Capability learning: the Automated Monitor's fourth duty (3.1).

"The final responsibility of the Automated Monitor is to observe the actual performances of
the resources (human and robot) during task execution and adjust the resource capability
parameters as necessary to reflect the true resource capabilities. This function is
significant for the Dynamic Task Allocator, since it uses the capability parameters to
derive appropriate task allocation recommendations." The report says no more; this module
is our reading of it.

Program flow: the Monitor turns each finished subtask into an ``Observation`` (which
resource, the operator names of its elements, the seconds it took, the attempts it made and
whether it succeeded, and -- so that the same observation is never counted twice -- the run
and the number of the message it was read from; ``observation_of`` reads one from a
``Dispatch`` and its ``SubtaskCompleted``) and gives it to ``Learner.observe``.
``Learner.resources()`` is then the resources with their capability parameters adjusted,
for the DTA's next allocation; ``Learner.sampled`` draws them from the posteriors, for
exploration; ``Learner.changes()`` says what moved, for the run summary; ``learning_store``
keeps the observations in an append-only log and folds it into a learner for the next run.

What is believed of one resource at one action is a conjugate posterior of one *attempt*
(``posterior.CapabilityPosterior``: Beta for success, Normal-Inverse-Gamma for duration),
its prior the resources file's figure at ``prior_strength`` attempts. An observation of a
subtask of one action is taken exactly: ``a`` attempts of ``T`` seconds in all, one success
(or none, if it failed).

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
action all three rules are the exact conjugate update.
"""

from __future__ import annotations

import math
import random
import re
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from types import MappingProxyType
from typing import TYPE_CHECKING

from symbiont.allocation.posterior import DEFAULT_PRIOR_STRENGTH, CapabilityPosterior
from symbiont.allocation.resources import Capability, Resource, Resources
from symbiont.errors import CapabilityError

if TYPE_CHECKING:
    from collections.abc import Mapping

    from symbiont.bus.messages import Dispatch, SubtaskCompleted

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
    run: str = ""
    """The run it was observed in (``run_job``'s ``run_id``): with ``message``, what makes
    it this observation and no other, so that merging and resuming never count it twice."""
    message: int = 0
    """The number of the message it was read from in that run's event log (1 for the
    first message), the ``SubtaskCompleted`` or the Monitor's ``SubtaskInterrupted``."""

    def __post_init__(self) -> None:
        if not isinstance(self.run, str):
            raise CapabilityError(f"observation: expected a run id, found {self.run!r}")
        if isinstance(self.message, bool) or not isinstance(self.message, int) or self.message < 0:
            raise CapabilityError(
                f"observation: expected a message number >= 0, found {self.message!r}"
            )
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


def observation_of(
    dispatch: Dispatch, completed: SubtaskCompleted, run: str = "", message: int = 0
) -> Observation:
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
    return Observation(
        completed.resource, actions, completed.actual_s, attempts, success, run, message
    )


def cut_short(dispatch: Dispatch, seconds: float, run: str = "", message: int = 0) -> Observation:
    """The observation of a subtask the Monitor interrupted after ``seconds`` (an overrun the
    human reallocated or replanned): it took at least that long, and did not get done."""
    actions = _actions_of(dispatch)
    return Observation(dispatch.resource, actions, seconds, len(actions), False, run, message)


def _actions_of(dispatch: Dispatch) -> tuple[str, ...]:
    """The operator names of a dispatched subtask's elements (``Find``, not ``Find(Nut)``)."""
    return tuple(e.split("(", 1)[0] for e in dispatch.elements)


def _positive(value: float) -> bool:
    return math.isfinite(value) and value > 0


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
    means predict: ``attempts · (seconds_per_attempt - mean_s)²`` for a subtask of one
    action."""


def split_observation(
    observation: Observation, estimates: Iterable[CapabilityPosterior]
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
    """The posteriors of every resource's capabilities, from the observations so far.

    ``observations`` are what earlier runs saw (``learning_store`` reads them from the
    log), folded in the order given; a pair (resource, action) never observed is the
    resources file's capability at ``prior_strength`` attempts. ``record`` is called with
    every new observation ``observe`` takes (the log's append), never with one already
    taken: observing an observation that names its run is idempotent, whichever way it
    comes back (a resumed run's journal, a log merged twice). One without a run id cannot
    be told from another alike, and counts each time.
    """

    def __init__(
        self,
        resources: Resources,
        prior_strength: float = DEFAULT_PRIOR_STRENGTH,
        observations: Iterable[Observation] = (),
        record: Callable[[Observation], None] | None = None,
    ) -> None:
        if isinstance(prior_strength, bool) or not (
            _positive(prior_strength) and prior_strength > 2
        ):
            raise CapabilityError(
                f"prior_strength must be a number of attempts above 2, not {prior_strength}"
            )
        self.prior_strength = float(prior_strength)
        self._resources = resources
        self._posteriors: dict[Key, CapabilityPosterior] = {}
        self._seen: set[Observation] = set()
        self._observations: list[Observation] = []
        self._record: Callable[[Observation], None] | None = None
        for o in observations:
            self.observe(o)
        self._record = record
        self._start = {key: p.capability() for key, p in self._posteriors.items()}
        self._before = {key: p.observations for key, p in self._posteriors.items()}

    @property
    def prior_resources(self) -> Resources:
        """The resources as the resources file gave them."""
        return self._resources

    @property
    def observations(self) -> tuple[Observation, ...]:
        """Every observation taken, in the order taken."""
        return tuple(self._observations)

    @property
    def posteriors(self) -> Mapping[Key, CapabilityPosterior]:
        """The posteriors of what was observed, by resource in the resources file's order,
        then action name."""
        order = {name: i for i, name in enumerate(self._resources.names)}
        keys = sorted(self._posteriors, key=lambda k: (order[k[0]], k[1]))
        return MappingProxyType({k: self._posteriors[k] for k in keys})

    def prior(self, resource: str, action: str) -> CapabilityPosterior:
        r = self._resource(resource, f"an estimate of {resource} at {action}")
        return CapabilityPosterior.prior(r.capability(action), self.prior_strength)

    def posterior(self, resource: str, action: str) -> CapabilityPosterior:
        """The current belief: learned, or the prior."""
        learned = self._posteriors.get((resource, action))
        return learned if learned is not None else self.prior(resource, action)

    def observe(self, observation: Observation) -> bool:
        """Take one observation; ``False`` (and nothing changes) if it was taken before."""
        if observation.run and observation in self._seen:
            return False
        self._resource(observation.resource, f"an observation of {observation.resource}")
        current = [self.posterior(observation.resource, a) for a in observation.actions]
        for share in split_observation(observation, current):
            key = (observation.resource, share.action)
            self._posteriors[key] = self.posterior(*key).updated(
                share.seconds_per_attempt, share.attempts, share.successes, share.squared_deviation
            )
        if observation.run:
            self._seen.add(observation)
        self._observations.append(observation)
        if self._record is not None:
            self._record(observation)
        return True

    def resources(self) -> Resources:
        """The resources with the posterior means as their capability parameters: same
        resources, kinds, defaults, ``cannot`` and ``must``; an action learned gets its own
        capability."""
        return self._with({key: p.capability() for key, p in self._posteriors.items()})

    def sampled(self, rng: random.Random, actions: Iterable[str]) -> Resources:
        """The resources with capabilities of ``actions`` drawn from the posteriors, one
        draw per resource and action, in a fixed order (Thompson sampling)."""
        names = sorted(set(actions))
        return self._with(
            {(r, a): self.posterior(r, a).sample(rng) for r in self._resources.names for a in names}
        )

    def _with(self, capabilities: Mapping[Key, Capability]) -> Resources:
        out = []
        for r in self._resources:
            own = {a: c for (name, a), c in capabilities.items() if name == r.name}
            if not own:
                out.append(r)
                continue
            actions = dict(r.actions) | own
            out.append(Resource(r.name, r.kind, r.default, actions, r.cannot, r.must))
        return Resources(tuple(out), self._resources.handover_s, self._resources.source)

    def changes(self) -> list[Change]:
        """Every capability that moved since the learner started, in the order of
        ``posteriors``."""
        out = []
        for (name, action), p in self.posteriors.items():
            before = self._start.get((name, action))
            if before is None:
                before = self._resource(name, "").capability(action)
            after = p.capability()
            if after != before:
                seen = p.observations - self._before.get((name, action), 0)
                out.append(Change(name, action, before, after, seen))
        return out

    def _resource(self, name: str, what: str) -> Resource:
        r = self._resources.get(name)
        if r is None:
            raise CapabilityError(
                f"{what}: expected a resource of {', '.join(self._resources.names)}, found {name!r}"
            )
        return r
