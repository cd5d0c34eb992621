"""The few distribution functions the capability posteriors need (``posterior.py``).

The credible intervals of a Beta and of a Student t are quantiles of the regularised
incomplete beta function ``I_x(a, b)``: it is evaluated by its continued fraction (Lentz's
method, as in *Numerical Recipes* 6.4) and inverted by bisection, which is slow only by
microseconds and never fails to converge. Draws use the standard library's generators
(``random.betavariate``, ``random.gammavariate``, ``random.gauss``), seeded by the caller.
"""

from __future__ import annotations

import math

_EPSILON = 1e-15
_TINY = 1e-300


def betainc(a: float, b: float, x: float) -> float:
    """The regularised incomplete beta function ``I_x(a, b)``, for ``a, b > 0``."""
    if not (a > 0 and b > 0):
        raise ValueError(f"betainc needs a > 0 and b > 0, not a = {a}, b = {b}")
    if x <= 0:
        return 0.0
    if x >= 1:
        return 1.0
    log_front = (
        math.lgamma(a + b) - math.lgamma(a) - math.lgamma(b) + a * math.log(x) + b * math.log1p(-x)
    )
    # the continued fraction converges fast for x < (a + 1) / (a + b + 2); use the symmetry
    # I_x(a, b) = 1 - I_{1-x}(b, a) on the other side
    if x < (a + 1) / (a + b + 2):
        return math.exp(log_front) * _fraction(a, b, x) / a
    return 1.0 - math.exp(log_front) * _fraction(b, a, 1.0 - x) / b


def _fraction(a: float, b: float, x: float) -> float:
    """The continued fraction of ``I_x(a, b)`` by the modified Lentz method."""
    c, d = 1.0, 1.0 - (a + b) * x / (a + 1)
    d = 1.0 / (d if abs(d) > _TINY else _TINY)
    h = d
    for m in range(1, 500):
        for numerator in (
            m * (b - m) * x / ((a + 2 * m - 1) * (a + 2 * m)),
            -(a + m) * (a + b + m) * x / ((a + 2 * m) * (a + 2 * m + 1)),
        ):
            d = 1.0 + numerator * d
            d = 1.0 / (d if abs(d) > _TINY else _TINY)
            c = 1.0 + numerator / c
            c = c if abs(c) > _TINY else _TINY
            h *= d * c
        if abs(d * c - 1.0) < _EPSILON:
            break
    return h


def beta_quantile(q: float, a: float, b: float) -> float:
    """The ``q`` quantile of Beta(a, b): the ``x`` with ``I_x(a, b) = q``."""
    if not 0 <= q <= 1:
        raise ValueError(f"a quantile needs 0 <= q <= 1, not {q}")
    low, high = 0.0, 1.0
    while high - low > 1e-15 * high:  # relative precision: a quantile may be near 0
        mid = (low + high) / 2
        if mid in (low, high):
            break
        if betainc(a, b, mid) < q:
            low = mid
        else:
            high = mid
    return (low + high) / 2


def t_cdf(t: float, dof: float) -> float:
    """The distribution function of Student's t with ``dof`` degrees of freedom."""
    tail = 0.5 * betainc(dof / 2, 0.5, dof / (dof + t * t))
    return 1.0 - tail if t > 0 else tail


def t_quantile(q: float, dof: float) -> float:
    """The ``q`` quantile of Student's t with ``dof`` degrees of freedom (``0 < q < 1``)."""
    if not 0 < q < 1:
        raise ValueError(f"a t quantile needs 0 < q < 1, not {q}")
    if q < 0.5:
        return -t_quantile(1 - q, dof)
    high = 1.0
    while t_cdf(high, dof) < q:
        high *= 2
    low = 0.0
    for _ in range(200):
        mid = (low + high) / 2
        if t_cdf(mid, dof) < q:
            low = mid
        else:
            high = mid
        if high - low < 1e-12 * max(1.0, high):
            break
    return (low + high) / 2
