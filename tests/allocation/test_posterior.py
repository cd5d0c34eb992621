"""The conjugate posteriors of capability learning (3.1) and the distributions behind them."""

from __future__ import annotations

import math
import random
import statistics

import pytest
from allocation_examples import cap
from hypothesis import given, settings
from hypothesis import strategies as st

from symbiont.allocation.distributions import beta_quantile, betainc, t_cdf, t_quantile
from symbiont.allocation.posterior import (
    DEFAULT_PRIOR_STRENGTH,
    CapabilityPosterior,
    DurationPosterior,
    SuccessPosterior,
)
from symbiont.errors import CapabilityError

# -- the distribution functions, against published tables -----------------------------------


@pytest.mark.parametrize(
    ("q", "dof", "t"),
    [
        (0.975, 1, 12.7062047),
        (0.975, 10, 2.2281389),
        (0.95, 5, 2.0150484),
        (0.975, 1000, 1.9623391),
    ],
)
def test_t_quantiles_are_the_tables(q: float, dof: float, t: float) -> None:
    assert t_quantile(q, dof) == pytest.approx(t, abs=1e-6)
    assert t_quantile(1 - q, dof) == pytest.approx(-t, abs=1e-6)


@pytest.mark.parametrize(
    ("a", "b", "x", "value"),
    [
        (0.5, 0.5, 0.3, 0.369010119565545),
        (2, 3, 0.4, 0.5248),
        (1, 1, 0.25, 0.25),
        (5, 1, 0.5, 1 / 32),
    ],
)
def test_the_incomplete_beta_is_its_closed_forms(
    a: float, b: float, x: float, value: float
) -> None:
    assert betainc(a, b, x) == pytest.approx(value, abs=1e-12)


@settings(max_examples=100, deadline=None, derandomize=True)
@given(a=st.floats(0.05, 500), b=st.floats(0.05, 500), q=st.floats(0.001, 0.999))
def test_the_beta_quantile_inverts_the_distribution_function(a: float, b: float, q: float) -> None:
    # 1e-6: the bisection's tolerance at very skewed shapes (a=3, b=0.0625 gave 1.2e-7)
    assert betainc(a, b, beta_quantile(q, a, b)) == pytest.approx(q, abs=1e-6)


@settings(max_examples=100, deadline=None)
@given(dof=st.floats(1.0, 1000.0), q=st.floats(0.001, 0.999))
def test_the_t_quantile_inverts_the_distribution_function(dof: float, q: float) -> None:
    assert t_cdf(t_quantile(q, dof), dof) == pytest.approx(q, abs=1e-9)


# -- the prior ---------------------------------------------------------------------------------


def test_the_prior_has_the_resources_files_figures() -> None:
    p = CapabilityPosterior.prior(cap(6.0, 0.7, 2.0), 10.0)
    assert p.capability() == cap(6.0, 0.7, 2.0)
    assert (p.success.alpha, p.success.beta) == pytest.approx((7.0, 3.0))
    assert (p.duration.kappa, p.duration.alpha) == (10.0, 5.0)
    assert (p.observations, p.attempts, p.successes) == (0, 0.0, 0.0)


def test_a_certain_prior_stays_certain_until_it_fails() -> None:
    p = CapabilityPosterior.prior(cap(3.0, 1.0, 0.0), 10.0)
    assert p.p_success == pytest.approx(1.0, abs=1e-3) and p.spread_s == 0.0
    assert p.updated(3.0, 2, 1).p_success < 0.995  # as 100 attempts, the most a figure claims
    assert p.updated(30.0, 20, 10).p_success < 0.95


@pytest.mark.parametrize("strength", [0.0, 2.0, -1.0, math.inf, math.nan])
def test_the_prior_strength_is_a_number_of_attempts_above_two(strength: float) -> None:
    with pytest.raises(CapabilityError, match="prior strength must be a number of attempts"):
        CapabilityPosterior.prior(cap(6.0), strength)


def test_one_failure_moves_a_reliable_resource_by_a_sensible_amount() -> None:
    """A Place believed 98 % sure -- one failure in 50 attempts, so it counts as 50 -- retried
    once: it is believed 96 % sure, not 81 % (five pseudo-attempts) nor still 98 %; an
    Insert believed 70 % sure counts as the default 10 attempts and moves further."""
    assert DEFAULT_PRIOR_STRENGTH == 10.0
    p = CapabilityPosterior.prior(cap(3.0, 0.98, 0.4), DEFAULT_PRIOR_STRENGTH)
    assert (p.success.alpha, p.success.beta) == pytest.approx((49.0, 1.0))
    after = p.updated(3.0, 2, 1)
    assert after.p_success == pytest.approx(50 / 52)
    low, high = after.success.interval()
    assert low < 0.9 and high > 0.98  # and the posterior says how unsure that is
    insert = CapabilityPosterior.prior(cap(6.0, 0.7, 2.0), DEFAULT_PRIOR_STRENGTH)
    assert insert.updated(6.0, 2, 1).p_success == pytest.approx(8 / 12)


# -- the updates, against the closed forms -----------------------------------------------------


def test_sequential_duration_updates_are_the_batch_normal_inverse_gamma() -> None:
    m0, k0, a0, b0 = 10.0, 4.0, 3.0, 20.0
    xs = [12.0, 9.5, 14.2, 11.1, 13.3, 8.7]
    d = DurationPosterior(m0, k0, a0, b0)
    for x in xs:
        d = d.updated(x, 1)
    n, mean = len(xs), statistics.fmean(xs)
    ss = sum((x - mean) ** 2 for x in xs)
    assert d.kappa == k0 + n
    assert d.m == pytest.approx((k0 * m0 + n * mean) / (k0 + n))
    assert d.alpha == a0 + n / 2
    assert d.beta == pytest.approx(b0 + ss / 2 + k0 * n * (mean - m0) ** 2 / (2 * (k0 + n)))


def test_an_observation_of_several_attempts_weighs_as_many() -> None:
    """Three attempts that took 36 s in all: one observation of 12 s, weight 3 (12 s ~
    Normal(mu, sigma² / 3))."""
    d = DurationPosterior(10.0, 10.0, 5.0, 16.0).updated(12.0, 3)
    assert d.kappa == 13.0 and d.m == pytest.approx((100 + 36) / 13)
    assert d.alpha == 5.5 and d.beta == pytest.approx(16.0 + 10 * 3 * 4 / (2 * 13))


def test_successes_and_failures_count_on_the_beta() -> None:
    s = SuccessPosterior(7.0, 3.0).updated(1, 2)
    assert (s.alpha, s.beta) == (8.0, 5.0) and s.mean == pytest.approx(8 / 13)


# -- calibration: with the prior true, the credible intervals cover the truth 95 % of the time


def test_duration_intervals_are_calibrated_when_the_prior_is_true() -> None:
    rng = random.Random(7)
    prior = DurationPosterior(10.0, 3.0, 4.0, 12.0)
    hits, trials = 0, 600
    for _ in range(trials):
        mu, sigma = prior.sample(rng)
        d = prior
        for _ in range(8):
            d = d.updated(rng.gauss(mu, sigma), 1)
        low, high = d.interval()
        hits += low <= mu <= high
    assert abs(hits / trials - 0.95) < 0.03


def test_success_intervals_are_calibrated_when_the_prior_is_true() -> None:
    rng = random.Random(8)
    prior = SuccessPosterior(4.0, 2.0)
    hits, trials = 0, 600
    for _ in range(trials):
        p = prior.sample(rng)
        wins = sum(rng.random() < p for _ in range(15))
        low, high = prior.updated(wins, 15 - wins).interval()
        hits += low <= p <= high
    assert abs(hits / trials - 0.95) < 0.03


def test_draws_follow_the_posterior() -> None:
    """Thompson draws: their means are the posterior means."""
    rng = random.Random(3)
    p = CapabilityPosterior.prior(cap(6.0, 0.7, 2.0), 10.0).updated(5.0, 4, 3)
    draws = [p.sample(rng) for _ in range(4000)]
    assert statistics.fmean(c.mean_s for c in draws) == pytest.approx(p.mean_s, rel=0.01)
    assert statistics.fmean(c.p_success for c in draws) == pytest.approx(p.p_success, abs=0.01)
