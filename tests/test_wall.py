"""A sphere and a plane wall: Brenner's exact normal resistance, Goldman-Cox-Brenner parallel."""

from __future__ import annotations

import math
import warnings

import mpmath
import numpy as np
import pytest

import solderpaste
from solderpaste.core.errors import ParameterError
from solderpaste.core.resistance import LubricationRangeWarning
from solderpaste.hydrodynamics import jeffrey_onishi as jo
from solderpaste.hydrodynamics import thesis, wall

INF = float("inf")


def brenner_mpmath(eps, dps=30):
    """Brenner's (1961) series for a sphere moving towards a wall, in mpmath as printed."""
    mpmath.mp.dps = dps
    alpha = mpmath.acosh(1 + mpmath.mpf(eps))
    total, n = mpmath.mpf(0), 1
    while True:
        k = 2 * n + 1
        bracket = ((2 * mpmath.sinh(k * alpha) + k * mpmath.sinh(2 * alpha))
                   / (4 * mpmath.sinh((n + mpmath.mpf(1) / 2) * alpha) ** 2
                      - k**2 * mpmath.sinh(alpha) ** 2) - 1)
        term = mpmath.mpf(n * (n + 1)) / ((2 * n - 1) * (2 * n + 3)) * bracket
        total += term
        n += 1
        if abs(term) < mpmath.mpf(10) ** (-dps + 5) * abs(total):
            return float(mpmath.mpf(4) / 3 * mpmath.sinh(alpha) * total)


@pytest.mark.parametrize("eps, rel", [(3e-5, 1e-10), (1e-3, 3e-12), (0.05, 1e-13),
                                      (0.5431, 1e-13), (2.0, 1e-13), (30.0, 1e-13)])
def test_exact_normal_resistance_is_brenners_series(eps, rel):
    # float64 against mpmath: the early terms cancel to O(alpha^2), costing digits near contact
    assert wall.normal_resistance_exact(eps) == pytest.approx(brenner_mpmath(eps), rel=rel)


# Brenner (1961), Table 1: lambda against alpha (cosh alpha = h/a), as reprinted in Happel &
# Brenner (1965), Table 7-4.1.
BRENNER_TABLE = [(0.5, 9.2518), (1.0, 3.0361), (1.5, 1.8375), (2.0, 1.4129), (3.0, 1.1252)]


@pytest.mark.parametrize("alpha, value", BRENNER_TABLE)
def test_exact_normal_resistance_reproduces_brenners_table(alpha, value):
    assert wall.normal_resistance_exact(math.cosh(alpha) - 1) == pytest.approx(value, abs=1.5e-4)


def test_normal_resistance_near_contact_is_cox_and_brenners():
    # F* - 1/eps - (1/5) ln(1/eps) -> 0.971264 (Cox & Brenner 1967) as eps -> 0, from the
    # exact series; the difference is O(eps ln eps)
    gaps = np.array([1e-2, 1e-3, 1e-4])
    constant = wall.normal_resistance_exact(gaps) - 1 / gaps - np.log(1 / gaps) / 5
    assert abs(constant[-1] - wall.COX_BRENNER_CONSTANT) < 1e-4
    assert np.all(np.diff(np.abs(constant - wall.COX_BRENNER_CONSTANT)) < 0)
    # the printed form is within 1.6e-5 eps of the series: 1.7e-11 relative at 1e-6
    assert wall.normal_resistance_near(1e-6) == pytest.approx(brenner_mpmath(1e-6), rel=2e-11)


@pytest.mark.parametrize("eps, rel", [(3e-7, 1e-15), (3e-6, 1e-15), (1e-5, 1e-15),
                                      (5e-5, 2e-14), (1.99e-4, 1e-12), (2.01e-4, 1e-12)])
def test_exact_normal_resistance_near_contact_is_the_series_to_rounding(eps, rel):
    # Below 2e-4 the exact path is the series' own near-contact expansion, with its constant
    # 0.9712799 (Cox & Brenner print 0.971264) and the terms eps ln(1/eps)/21 + 0.167017 eps;
    # it meets the float64 series at 2e-4 within 1e-12 on either side.
    assert wall.normal_resistance_exact(eps) == pytest.approx(brenner_mpmath(eps), rel=rel)


def test_the_series_constant_is_cox_and_brenners_corrected():
    # F* - 1/eps - (1/5) ln(1/eps) - eps ln(1/eps)/21 of the exact series (mpmath) tends to
    # BRENNER_CONTACT_CONSTANT + 0.167017 eps; Cox & Brenner's 0.971264 is 1.6e-5 below it
    for eps in (1e-5, 3e-6):
        rest = brenner_mpmath(eps, dps=40) - 1 / eps - math.log(1 / eps) / 5
        rest -= eps * math.log(1 / eps) / 21 + 0.16701700399 * eps
        assert rest == pytest.approx(wall.BRENNER_CONTACT_CONSTANT, abs=1e-9)
    assert wall.BRENNER_CONTACT_CONSTANT - wall.COX_BRENNER_CONSTANT == pytest.approx(
        1.6e-5, abs=1e-6)


def test_normal_resistance_far_away_is_lorentzs_reflection():
    # F* ~ 1 + (9/8) a/h far from the wall (Lorentz 1907; Happel & Brenner 7-4)
    for eps in (100.0, 1000.0):
        h = 1 + eps
        assert (wall.normal_resistance_exact(eps) - 1) * h == pytest.approx(9 / 8, rel=2e-2)
    assert wall.normal_resistance_exact(INF) == 1.0


def test_parallel_constants_are_the_limit_of_the_two_sphere_resistance():
    # Y11A's lubrication coefficient g2(lam) -> 8/15 as lam -> inf (GCB's 8/15)
    assert jo.lubrication_coefficients("Y11A", 1e9)[1] == pytest.approx(8 / 15, rel=1e-8)
    assert jo.lubrication_coefficients("X11A", 1e9)[1] == pytest.approx(1 / 5, rel=1e-8)
    # ... and the O(1) constant, g2 ln((1+lam)/2) + A11Y(lam) in delta/a1, falls towards
    # GCB's 0.9588 from above: 0.980 at lam = 5, 0.968 at 10, 0.961 at 20 (Jeffrey & Onishi's
    # series; O'Neill's exact wall solution behind GCB is an independent method)
    constants = []
    for lam in (5.0, 10.0, 20.0):
        a, err = jo.contact_constant("Y11A", lam)
        constants.append(jo.lubrication_coefficients("Y11A", lam)[1] * math.log((1 + lam) / 2) + a)
    assert constants[0] > constants[1] > constants[2] > wall.GOLDMAN_COX_BRENNER_CONSTANT
    assert constants[2] - wall.GOLDMAN_COX_BRENNER_CONSTANT < 0.004


def test_thesis_3_6_lacks_the_goldman_cox_brenner_constant():
    # (3.6) = (8/15) ln(2 a/delta): its constant is (8/15) ln 2 = 0.370 instead of 0.9588
    eps = np.array([1e-3, 0.05, 0.2])
    gcb = wall.parallel_resistance_near(eps)
    model = thesis.ThesisAsymptote()
    np.testing.assert_allclose(gcb - model.shear(eps, np.full(3, INF)),
                               0.9588 - 8 / 15 * math.log(2), rtol=1e-13)
    # at the squeegee's delta = 0.2 r the thesis is 32 % low, and the liquid-rich layer
    # (0.2 r -> 0.3 r) lowers the resistance by 12 %, not the thesis' 18 %
    assert model.shear(0.2, INF) / gcb[2] - 1 == pytest.approx(-0.324, abs=1e-3)
    assert 1 - wall.parallel_resistance_near(0.3) / gcb[2] == pytest.approx(0.119, abs=1e-3)
    assert 1 - thesis.squeegee_resistance_ratio(0.3, 0.2) == pytest.approx(0.176, abs=1e-3)


def test_faxen_reflections_far_from_the_wall():
    # [1 - 9k/16 + k^3/8 - 45k^4/256 - k^5/16]^-1, k = a/h: 1 + 9/16 a/h at first order
    assert (wall.parallel_resistance_far(1e3) - 1) * 1001 == pytest.approx(9 / 16, rel=1e-3)
    assert wall.parallel_resistance_far(INF) == 1.0


def test_sphere_wall_model_uses_lam_inf_and_delta_over_a():
    model = solderpaste.load("resistance", "sphere-wall")
    assert model.squeeze(0.05, INF) == pytest.approx(brenner_mpmath(0.05), rel=1e-12)
    assert model.shear(0.01, INF) == pytest.approx(8 / 15 * math.log(100) + 0.9588)
    a, gap, speed, mu = 12e-6, 0.3e-6, 1e-3, 0.8
    assert model.force_along(a, INF, gap, speed, mu) == pytest.approx(
        6 * math.pi * mu * a * speed * wall.normal_resistance_exact(gap / a), rel=1e-13)
    with pytest.raises(ParameterError, match="lam = inf \\(this is a sphere-wall model\\)"):
        model.squeeze(0.1, 1.0)


def test_sphere_wall_declares_where_its_near_contact_forms_hold():
    model = solderpaste.load("resistance", "sphere-wall")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        model.squeeze(5.0, INF)          # Brenner's series is exact at every gap
        model.shear(0.05, INF)
    with pytest.warns(LubricationRangeWarning, match="delta/a < 0.1"):
        model.shear(0.5, INF)
    with pytest.warns(LubricationRangeWarning, match="Faxen"):
        model.replace(parallel="faxen").shear(0.5, INF)
    with pytest.warns(LubricationRangeWarning):
        model.replace(normal="cox-brenner").squeeze(0.5, INF)


@pytest.mark.parametrize("func", [wall.normal_resistance_exact, wall.normal_resistance_near,
                                  wall.parallel_resistance_near, wall.parallel_resistance_far])
@pytest.mark.parametrize("bad", [0.0, -0.1, np.nan])
def test_non_positive_gap_ratio_is_refused(func, bad):
    with pytest.raises(ParameterError, match="gap_ratio"):
        func(bad)
