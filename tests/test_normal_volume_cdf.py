"""The volume-weighted normal's cdf against mpmath over a grid of ``mean/std`` and radii from
1e-300 up, and the cheaper integral below the peak of ``s^3 f(s)`` that keeps it so.

Where the partial-moment recurrence cancels (below the peak), ``P_3(r)`` is an integral of
``(1 - y)^3 exp(-A y - B y²)`` over pieces ending where its bound has fallen by 3, 9, 20 and 40
(:data:`~solderpaste.distributions.parametric._RISING_PIECES`): four 12-node Gauss–Legendre
rules, only those that begin before ``y = 1``, instead of eight to a fall of 50.
"""

from __future__ import annotations

import math

import mpmath
import numpy as np
import pytest

import solderpaste
from solderpaste.distributions import parametric
from solderpaste.studies.distributions import _NormalReference, _rel

EPS = 2.0 ** -52


def _radii(mean: float, std: float, k: int = 3):
    """Radii from 1e-300 to six std above the peak of ``s^k f(s)``, dense below it."""
    ratio = mean / std
    peak = std * (0.5 * ratio + math.sqrt(0.25 * ratio ** 2 + k))
    return np.unique(np.concatenate([[1e-300, 1e-200, 1e-100, 1e-40, 1e-20, 1e-8],
                                     peak * np.geomspace(1e-4, 1.0, 10),
                                     peak * np.linspace(0.05, 0.99, 8),
                                     peak + std * np.array([0.5, 2.0, 6.0])]))


@pytest.mark.parametrize("ratio", [1e-3, 0.3, 1.0, 5.0, 30.0])
def test_the_volume_weighted_cdf_is_mpmaths_from_r_1e_300_up(ratio):
    # The accuracy the partial moment's docstring claims, 3e-14 + 2 z² eps (z = (r - mean)/std,
    # whose rounding the second term is), for its ratio to E[R^3]
    std = 1.0 / ratio
    model = solderpaste.load("distribution", "normal", mean=1.0, std=std)
    view = model.volume_weighted()
    ref = _NormalReference(1.0, std, 30)
    whole = ref.moment(3)
    radii = _radii(1.0, std)
    values = view.cdf(radii)
    for r, value in zip(radii, values):
        exact = ref.partial(3, mpmath.mpf(r)) / whole
        if exact < 1e-300:  # below the floats: r^4 for r = 1e-100
            assert value < 1e-290
            continue
        z = (r - 1.0) / std
        assert _rel(float(value), exact) < 3e-14 + 2.0 * z * z * EPS, (r, value, exact)


@pytest.mark.parametrize("k", [1, 16, 64])
def test_high_order_partial_moments_below_the_peak_are_mpmaths(k):
    # every piece of the integral is reached here: a wide normal's high order has its peak
    # far out, where the integrand falls by more than 40 over y in [0, 1]
    model = solderpaste.load("distribution", "normal", mean=1.0, std=10.0)
    ref = _NormalReference(1.0, 10.0, 30)
    radii = _radii(1.0, 10.0, k)
    for r, value in zip(radii, model.partial_moment(k, radii)):
        exact = ref.partial(k, mpmath.mpf(r))
        if exact < 1e-300:
            continue
        z = (r - 1.0) / 10.0
        assert _rel(float(value), exact) < 3e-14 + 2.0 * z * z * EPS, (r, value, exact)


def test_near_r_0_it_is_the_flat_densitys_r4_f0_over_4():
    # the integrand is (1 - y)^3 times a factor within r/std of 1: P_3 = r^4 f(0)/4 (1 + O(r))
    model = parametric.NormalDistribution(mean=1.0, std=0.2)
    r = np.geomspace(1e-74, 1e-20, 30)  # (r^4 f(0) is below the floats under 1e-75)
    flat = np.array([float(mpmath.mpf(x) ** 4 * mpmath.mpf(float(model.pdf(0.0))) / 4)
                     for x in r])
    got = model._rising_moment(3, r)
    keep = flat > 1e-300
    assert keep.sum() > 25
    assert np.max(np.abs(got[keep] / flat[keep] - 1.0)) < 1e-14
