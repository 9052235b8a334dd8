"""Tails of the size distributions against the mpmath references of the
``distribution-work-precision`` study: the volume-weighted normal near ``r = 0`` (the
integer-order partial-moment recurrence cancelled there), quantiles near ``q = 1`` (found from
the sf, not ``1 - cdf``) and a table's high-order volume-weighted moment."""

from __future__ import annotations

import math
from typing import ClassVar

import mpmath
import numpy as np
import pytest

import solderpaste
from solderpaste.core.distribution import SizeDistribution
from solderpaste.studies.distributions import _NormalReference, _reference, _rel, _Weighted

TYPE4 = {"sizes": [15e-6, 20e-6, 25e-6, 30e-6, 38e-6, 45e-6],
         "passing": [0, 5, 30, 65, 97, 100]}
MIXTURE = [{"name": "normal", "count": 80, "mean": 1.0, "std": 0.1},
           {"name": "normal", "count": 20, "mean": 2.0, "std": 0.1}]
EPS = 2.0 ** -52


def _view(model, weighting):
    return model.weighted(weighting), _Weighted(_reference(model, 30), weighting)


# -- 1: the volume-weighted normal near r = 0 ---------------------------------------------------
@pytest.mark.parametrize("r", [2.79e-74, 1e-20, 1e-6, 1e-3, 0.1, 0.3, 0.6, 0.9])
def test_the_volume_weighted_normal_cdf_near_zero_is_mpmaths(r):
    # Was 2.0e-79 at r = 2.79e-74 (mpmath: 1.0e-300): the recurrence's f(0) - f(r) cancelled.
    view, ref = _view(solderpaste.load("distribution", "normal", mean=1.0, std=0.2), "volume")
    assert _rel(float(view.cdf(r)), ref.cdf(mpmath.mpf(r))) < 1e-14


@pytest.mark.parametrize("q", [1e-300, 1e-100, 1e-12, 1e-6])
def test_the_volume_weighted_normal_quantile_near_zero_is_mpmaths(q):
    # Was 1.4e-4 for q = 1e-300 (its true cdf 6.4e-22) and 3.9e-11 off at q = 1e-12.
    view, ref = _view(solderpaste.load("distribution", "normal", mean=1.0, std=0.2), "volume")
    r = float(view.ppf(q))
    assert _rel(r, ref.ppf(q, r)) < 1e-14


def test_the_volume_weighted_quantile_of_micrometre_radii_avoids_subnormals():
    # E[R^3] = 3.5e-15 m^3: a share of 1e-300 is a partial moment of 3.5e-315, subnormal
    # (1e-9 of its digits) unless computed in units of the mean.
    model = solderpaste.load("distribution", "normal", mean=15e-6, std=2e-6)
    view, ref = _view(model, "volume")
    r = float(view.ppf(1e-300))
    assert _rel(r, ref.ppf(1e-300, r)) < 1e-14
    assert _rel(float(view.cdf(r)), ref.cdf(mpmath.mpf(r))) < 1e-14


@pytest.mark.parametrize("ratio", [1e-3, 1.0, 5.0, 30.0])
@pytest.mark.parametrize("k", [1, 2, 4, 12, 64])
def test_integer_partial_moments_keep_their_digits_from_r_1e_300_up(ratio, k):
    # mean/std = ratio; radii from 1e-300 to twice the peak of s^k f(s): the recurrence alone
    # lost every digit near r = 0 (5e+07 relative for k = 64 at a third of the peak)
    std = 1.0 / ratio
    model = solderpaste.load("distribution", "normal", mean=1.0, std=std)
    ref = _NormalReference(1.0, std, 30)
    peak = std * (0.5 * ratio + math.sqrt(0.25 * ratio ** 2 + k))
    radii = np.array([1e-300, 1e-20, 1e-3 * std, *(peak * f for f in (0.01, 0.3, 0.6, 0.8,
                                                                      0.9, 1.0, 2.0))])
    values = model.partial_moment(k, radii)
    for r, value in zip(radii, values):
        exact = ref.partial(k, mpmath.mpf(r))
        if exact < 1e-300:  # below the floats (r^(k+1) for r = 1e-300)
            assert value < 1e-290
            continue
        z = (r - 1.0) / std
        assert _rel(float(value), exact) < 3e-14 + 2.0 * z * z * EPS, (r, value)


# -- 2: quantiles near q = 1 from the sf ---------------------------------------------------------
def _models():
    return {"mixture": (solderpaste.load("distribution", "mixture", components=MIXTURE),
                        ("number", "volume")),
            "normal": (solderpaste.load("distribution", "normal", mean=1.0, std=0.2),
                       ("volume",)),
            "empirical": (solderpaste.load("distribution", "empirical", **TYPE4),
                          ("number", "volume")),
            "counted table": (solderpaste.load("distribution", "empirical", **TYPE4,
                                               weighting="number"), ("number", "volume"))}


@pytest.mark.parametrize("name", ["mixture", "normal", "empirical", "counted table"])
def test_quantiles_near_one_are_mpmaths(name):
    # Were (ppf(1 - 1e-16)): mixture 2.8e-3, volume-weighted normal 3.2e-3, table 5.9e-9 off.
    model, weightings = _models()[name]
    for weighting in weightings:
        view, ref = _view(model, weighting)
        for q in (0.9, 0.999, 1.0 - 1e-12, 1.0 - 1e-16):
            r = float(view.ppf(q))
            assert _rel(r, ref.ppf(q, r)) < 1e-14, (weighting, q)


@pytest.mark.parametrize("name", ["mixture", "normal", "empirical", "counted table"])
def test_the_sf_keeps_the_upper_tail(name):
    # WeightedView's sf was 1 - cdf, the table had none: both 1 - cdf, 1e-16 absolute.
    model, weightings = _models()[name]
    for weighting in weightings:
        view, ref = _view(model, weighting)
        high = view.support[1]
        for p in (1e-3, 1e-9, 1e-14):
            r = float(ref.ppf(1.0 - p, float(view.isf(p))))
            if math.isfinite(high) and high - r < 1e6 * np.spacing(high):
                continue  # (a cell of a few ulps: its nodes are rounded)
            assert _rel(float(view.sf(r)), ref.sf(mpmath.mpf(r))) < 1e-13, (weighting, p)


def test_a_flat_step_in_the_upper_half_starts_the_quantile():
    # At a table's level the quantile is the smallest size with that level, also above the
    # median where it is found from the sf (1 - level is exact there).
    table = solderpaste.load("distribution", "empirical", sizes=[10e-6, 20e-6, 30e-6, 40e-6],
                             passing=[0, 70, 70, 100], size="radius", weighting="number")
    assert float(table.ppf(0.7)) == pytest.approx(20e-6, rel=1e-12)
    assert float(table.ppf(0.7 + 1e-9)) > 30e-6


class _Exponential(SizeDistribution):
    """An exponential with an accurate sf and no quantile kernels of its own."""

    name: ClassVar[str] = ""

    def _support(self):
        return 0.0, math.inf

    def _pdf(self, r):
        return np.exp(-r)

    def _cdf(self, r):
        return -np.expm1(-r)

    def _sf(self, r):
        return np.exp(-r)

    def _central_radius(self):
        return 1.0


def test_the_default_quantile_uses_the_sf_above_the_median():
    # Bisection of the cdf resolved 1 - q only to an ulp of 1 (1.1e-16): ppf(1 - 1e-16) was
    # -ln(1.1e-16) = 36.7 instead of -ln(1e-16) = 36.8.
    d = _Exponential()
    for q in (0.75, 1.0 - 1e-10, 1.0 - 1e-16):
        assert float(d.ppf(q)) == pytest.approx(-math.log1p(-q), rel=1e-14)
    for p in (0.75, 0.5, 1e-3):  # isf from the cdf where p > 1/2
        assert float(d.isf(p)) == pytest.approx(-math.log(p), rel=1e-14)


# -- 3: a table's volume-weighted moment of high order -------------------------------------------
@pytest.mark.parametrize("k", [12.5, 32.5, 63.5, 64.0])
def test_a_tables_high_order_volume_weighted_moment_is_mpmaths(k):
    # Was 2.3e-12 off for k = 63.5 (1.4e-9 for k = 64): E[R^66.5] = 1e-305 of the number
    # distribution, subnormal, divided by E[R^3], instead of the table's own moment.
    view, ref = _view(solderpaste.load("distribution", "empirical", **TYPE4), "volume")
    assert _rel(view.moment(k), ref.moment(k)) < 1e-14
