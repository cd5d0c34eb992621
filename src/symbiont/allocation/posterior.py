"""What is believed of one resource at one action: a conjugate Bayesian posterior (3.1).

A ``Capability`` is one attempt at an action (``resources.py``): its duration and whether it
succeeds. ``CapabilityPosterior`` is the belief about that attempt after the evidence so far:

* **success** -- each attempt succeeds independently with probability ``p``;
  ``p ~ Beta(alpha, beta)`` (``SuccessPosterior``): a success adds one to ``alpha``, a
  failure one to ``beta``, and ``p_success`` is the posterior mean ``alpha / (alpha + beta)``;
* **duration** -- an attempt takes ``x ~ Normal(mu, sigma²)`` seconds (the simulated cell draws
  from the same family, ``cell.draw_attempts``), and ``(mu, sigma²)`` is Normal-Inverse-Gamma
  (``DurationPosterior``): ``sigma² ~ InvGamma(alpha, beta)`` and ``mu | sigma² ~ Normal(m,
  sigma² / kappa)``. ``mean_s`` is the posterior mean of ``mu``; ``spread_s`` is the square
  root of the posterior mean of ``sigma²``, ``beta / (alpha - 1)``: the spread is the
  posterior's, prior and evidence together.

The Monitor sees a subtask's total time, not each attempt's (3.1): ``a`` attempts that took
``T`` seconds in all are one observation ``T / a ~ Normal(mu, sigma² / a)``, which the
Normal-Inverse-Gamma takes exactly, with weight ``a`` (``kappa += a``, ``alpha += 1/2``).

**The prior** is the resources file's figure counted as ``strength`` attempts
(``DEFAULT_PRIOR_STRENGTH``): ``m = mean_s``, ``kappa = strength``, ``alpha = strength / 2``,
``beta = spread_s² · (alpha - 1)``, and ``Beta(n·p, n·(1-p))`` with ``n`` the ``strength``, or
as many attempts as the figure itself claims when more: a ``p_success`` of 0.98 says that one
attempt in 50 fails, so it counts for 50 (``n = 1 / (1 - p)``, at most 100). The prior's
means are the file's figures; a Beta prior never has fewer than one pseudo-failure unless
the file says the action (almost) never fails, so a reliable resource is not believed
certain; one failure in its first two attempts moves a ``p_success`` of 0.98 to 0.96, and
tens of attempts outweigh a wrong estimate (see ``docs/decisions.md``).

The 95 % credible intervals are the posterior's: of ``p`` the Beta's quantiles, of ``mu`` the
Student t with ``2·alpha`` degrees of freedom, location ``m`` and scale
``sqrt(beta / (alpha·kappa))``. ``sample`` draws one capability from the posterior, for
Thompson sampling (``exploration.py``).
"""

from __future__ import annotations

import math
import random
from dataclasses import dataclass

from symbiont.allocation.distributions import beta_quantile, t_quantile
from symbiont.allocation.resources import Capability
from symbiont.errors import CapabilityError

DEFAULT_PRIOR_STRENGTH = 10.0
"""How many attempts the resources file's figures count for."""

CREDIBLE = 0.95
"""The credible level of the intervals shown and tested."""

_CERTAIN = 1e-3
"""Pseudo-failures of a prior ``p_success`` of 1: a Beta needs some, and this many leaves
the prior's mean at 1 to three decimals for any strength of 1 or more."""

_MOST_CLAIMED = 100.0
"""The most attempts a prior ``p_success`` counts for (a ``p_success`` of 1 claims no failure
in any number of attempts)."""

_FASTEST = 0.01
"""A drawn mean duration is at least this fraction of the posterior's (a draw from a wide
posterior can fall below zero; a duration cannot)."""


def _positive(value: float) -> bool:
    return math.isfinite(value) and value > 0


def _claimed(p: float, strength: float) -> float:
    """The attempts a ``p_success`` of ``p`` counts for: ``strength``, or as many as it takes
    to have seen one failure (one success) at that rate, when more -- 0.98 says one attempt in
    50 fails, which fewer than 50 attempts cannot show -- up to ``_MOST_CLAIMED``."""
    rarer = min(p, 1 - p)
    return min(max(strength, 1 / rarer if rarer > 0 else _MOST_CLAIMED), _MOST_CLAIMED)


@dataclass(frozen=True, slots=True)
class SuccessPosterior:
    """Beta(alpha, beta) over the probability that one attempt succeeds."""

    alpha: float
    beta: float

    def __post_init__(self) -> None:
        if not (_positive(self.alpha) and _positive(self.beta)):
            raise CapabilityError(
                f"a Beta needs alpha > 0 and beta > 0, not {self.alpha} and {self.beta}"
            )

    @property
    def mean(self) -> float:
        return self.alpha / (self.alpha + self.beta)

    def interval(self, level: float = CREDIBLE) -> tuple[float, float]:
        tail = (1 - level) / 2
        return (
            beta_quantile(tail, self.alpha, self.beta),
            beta_quantile(1 - tail, self.alpha, self.beta),
        )

    def updated(self, successes: float, failures: float) -> SuccessPosterior:
        return SuccessPosterior(self.alpha + successes, self.beta + failures)

    def sample(self, rng: random.Random) -> float:
        return rng.betavariate(self.alpha, self.beta)


@dataclass(frozen=True, slots=True)
class DurationPosterior:
    """Normal-Inverse-Gamma over the mean ``mu`` and variance ``sigma²`` of an attempt's
    duration in seconds."""

    m: float
    """The posterior mean of ``mu``."""
    kappa: float
    """Attempts' worth of evidence on ``mu`` (the prior's included)."""
    alpha: float
    beta: float

    def __post_init__(self) -> None:
        if not _positive(self.m):
            raise CapabilityError(f"a mean duration must be positive, not {self.m}")
        if not (_positive(self.kappa) and math.isfinite(self.alpha) and self.alpha > 1):
            raise CapabilityError(
                f"a Normal-Inverse-Gamma needs kappa > 0 and alpha > 1, not {self.kappa}"
                f" and {self.alpha}"
            )
        if not (math.isfinite(self.beta) and self.beta >= 0):
            raise CapabilityError(f"a Normal-Inverse-Gamma needs beta >= 0, not {self.beta}")

    @property
    def mean_s(self) -> float:
        return self.m

    @property
    def spread_s(self) -> float:
        """The square root of the posterior mean of ``sigma²``."""
        return math.sqrt(self.beta / (self.alpha - 1))

    def interval(self, level: float = CREDIBLE) -> tuple[float, float]:
        """The credible interval of ``mu``: Student t, ``2·alpha`` degrees of freedom."""
        scale = math.sqrt(self.beta / (self.alpha * self.kappa))
        half = t_quantile(1 - (1 - level) / 2, 2 * self.alpha) * scale
        return (self.m - half, self.m + half)

    def updated(
        self, mean_s: float, attempts: float, squared_deviation: float | None = None
    ) -> DurationPosterior:
        """With one observation: ``attempts`` attempts whose mean duration was ``mean_s``.

        ``squared_deviation`` is the observation's ``attempts · (mean_s - m)²`` unless the
        split of a grouped subtask gives it otherwise (``learning.split_observation``).
        """
        if squared_deviation is None:
            squared_deviation = attempts * (mean_s - self.m) ** 2
        kappa = self.kappa + attempts
        m = self.m + attempts * (mean_s - self.m) / kappa
        if not m > 0:  # every duration is > 0 and so is the prior's mean; rounding aside
            m = self.m
        beta = self.beta + self.kappa * squared_deviation / (2 * kappa)
        return DurationPosterior(m, kappa, self.alpha + 0.5, beta)

    def sample(self, rng: random.Random) -> tuple[float, float]:
        """One ``(mu, sigma)`` from the posterior."""
        variance = self.beta / rng.gammavariate(self.alpha, 1.0)
        mu = rng.gauss(self.m, math.sqrt(variance / self.kappa))
        return max(mu, _FASTEST * self.m), math.sqrt(variance)


@dataclass(frozen=True, slots=True)
class CapabilityPosterior:
    """What is believed of one attempt of one resource at one action, and the evidence."""

    success: SuccessPosterior
    duration: DurationPosterior
    observations: int = 0
    """Observations taken (a grouped subtask counts for each of its actions)."""
    attempts: float = 0.0
    """Attempts observed, the prior not included (fractional where a grouped subtask's
    were split among its actions)."""
    successes: float = 0.0

    @classmethod
    def prior(cls, capability: Capability, strength: float) -> CapabilityPosterior:
        """The resources file's figure as ``strength`` attempts."""
        if isinstance(strength, bool) or not (_positive(strength) and strength > 2):
            raise CapabilityError(
                f"the prior strength must be a number of attempts above 2, not {strength}"
            )
        p = capability.p_success
        alpha = strength / 2
        attempts = _claimed(p, strength)
        return cls(
            SuccessPosterior(attempts * p, max(attempts * (1 - p), _CERTAIN)),
            DurationPosterior(
                capability.mean_s, strength, alpha, capability.spread_s**2 * (alpha - 1)
            ),
        )

    @property
    def mean_s(self) -> float:
        return self.duration.mean_s

    @property
    def spread_s(self) -> float:
        return self.duration.spread_s

    @property
    def p_success(self) -> float:
        return self.success.mean

    def capability(self) -> Capability:
        """The posterior means, as the DTA's capability parameters."""
        return Capability(self.mean_s, self.spread_s, self.p_success)

    def updated(
        self,
        seconds_per_attempt: float,
        attempts: float,
        successes: float,
        squared_deviation: float | None = None,
    ) -> CapabilityPosterior:
        """With one observation of ``attempts`` attempts, ``successes`` of them successful,
        that took ``seconds_per_attempt`` each on average."""
        return CapabilityPosterior(
            self.success.updated(successes, max(attempts - successes, 0.0)),
            self.duration.updated(seconds_per_attempt, attempts, squared_deviation),
            self.observations + 1,
            self.attempts + attempts,
            self.successes + successes,
        )

    def sample(self, rng: random.Random) -> Capability:
        """One capability drawn from the posterior (Thompson sampling)."""
        mu, sigma = self.duration.sample(rng)
        p = self.success.sample(rng)
        return Capability(mu, sigma, min(max(p, 1e-6), 1.0))
