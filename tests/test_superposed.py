"""Superposed steady and oscillatory shear (Jomha et al., thesis 3.2.2, Figure 3.9): the mean
stress over a period against an independent mpmath quadrature, closed forms and Jensen."""

from __future__ import annotations

import math

import mpmath as mp
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from solderpaste.core.errors import ParameterError
from solderpaste.rheology.flow_curves import (
    CarreauCurve,
    CassonCurve,
    CrossCurve,
    HerschelBulkleyCurve,
    NewtonianCurve,
    PowerLawCurve,
)
from solderpaste.rheology.superposed import mean_stress, phase_breakpoints, work_precision

mp.mp.dps = 30


def _mp_sign(x):
    return (x > 0) - (x < 0)


# Flow curves written again in mpmath, independently of solderpaste's kernels.
def _mp_power_law(k, n):
    return lambda g: _mp_sign(g) * k * abs(g) ** mp.mpf(n)


def _mp_casson(tau0, eta):
    return lambda g: _mp_sign(g) * (mp.sqrt(tau0) + mp.sqrt(eta * abs(g))) ** 2


def _mp_herschel_bulkley(tau0, k, n):
    return lambda g: _mp_sign(g) * (tau0 + k * abs(g) ** mp.mpf(n))


def _mp_carreau(eta0, eta_inf, lam, n):
    exponent = (mp.mpf(n) - 1) / 2
    return lambda g: g * (eta_inf + (eta0 - eta_inf) * (1 + (lam * g) ** 2) ** exponent)


def _reference(tau, g0, ga):
    """(1/pi) int_0^pi tau(g0 + ga cos(theta)) dtheta by mpmath's tanh-sinh, split where the
    rate changes sign (acos(-g0/ga)) — the jump of a yield stress and the cusp of a power law."""
    g0, ga = mp.mpf(g0), mp.mpf(ga)
    points = [mp.mpf(0)]
    if ga > abs(g0):
        points.append(mp.acos(-g0 / ga))
    points.append(mp.pi)
    return mp.quad(lambda th: tau(g0 + ga * mp.cos(th)), points) / mp.pi


CASES = [
    (1.0, 0.5),       # the rate keeps its sign
    (1.0, 2.0),       # it changes sign
    (1.0, 1.0),       # it touches zero, tangentially
    (2.0, 2.0000001),  # it just crosses zero
    (1e-3, 30.0),     # nearly pure oscillation
    (0.0, 5.0),       # pure oscillation
    (-1.5, 4.0),      # a negative steady rate
    (7.0, 1e-7),      # a tiny oscillation
]
CURVES = [
    (PowerLawCurve(consistency=1000.0, power_law_index=0.3), _mp_power_law(1000, 0.3)),
    (PowerLawCurve(consistency=2.0, power_law_index=1.7), _mp_power_law(2, 1.7)),
    (CassonCurve(yield_stress=300.0, infinite_shear_viscosity=20.0), _mp_casson(300, 20)),
    (HerschelBulkleyCurve(yield_stress=80.0, consistency=30.0, power_law_index=0.45),
     _mp_herschel_bulkley(80, 30, 0.45)),
    (CarreauCurve(zero_shear_viscosity=500.0, infinite_shear_viscosity=2.0, time_constant=0.5,
                  power_law_index=0.35), _mp_carreau(500, 2, mp.mpf(0.5), 0.35)),
]


@pytest.mark.parametrize("g0, ga", CASES)
@pytest.mark.parametrize("curve, tau", CURVES, ids=lambda c: getattr(c, "name", ""))
def test_quad_matches_an_independent_mpmath_quadrature(curve, tau, g0, ga):
    """Relative agreement 1e-11 at tolerance 1e-12 (absolute, against the stress scale, where
    the mean itself vanishes: g0 = 0)."""
    exact = _reference(tau, g0, ga)
    got = mean_stress(curve, g0, ga, method="quad", tolerance=1e-12)
    scale = float(abs(tau(mp.mpf(abs(g0) + ga))))
    assert abs(got.mean_stress - float(exact)) <= 1e-11 * max(abs(float(exact)), 1e-3 * scale)
    assert got.converged


@pytest.mark.parametrize("g0, ga", CASES)
@pytest.mark.parametrize("curve, tau", CURVES, ids=lambda c: getattr(c, "name", ""))
def test_graded_gauss_legendre_matches_mpmath_and_its_estimate_bounds_its_error(curve, tau, g0,
                                                                               ga):
    """128 nodes per piece, grading 2: within 1e-9 relative of mpmath even for the
    |rate|^0.3 cusp (the hardest case; 1e-13 for Casson's sqrt, made smooth by the grading)."""
    exact = float(_reference(tau, g0, ga))
    got = mean_stress(curve, g0, ga, method="gauss-legendre", order=128, grading=2.0)
    scale = max(abs(exact), 1e-3 * float(abs(tau(mp.mpf(abs(g0) + ga)))))
    error = abs(got.mean_stress - exact)
    assert error <= 1e-9 * scale
    assert error <= got.error_estimate + 1e-13 * scale


def test_casson_gauss_legendre_is_spectrally_accurate_once_graded():
    curve, tau = CURVES[2]
    exact = float(_reference(tau, 1.0, 2.0))
    graded = mean_stress(curve, 1.0, 2.0, method="gauss-legendre", order=16, grading=2.0)
    plain = mean_stress(curve, 1.0, 2.0, method="gauss-legendre", order=16, grading=1.0)
    assert abs(graded.mean_stress - exact) < 1e-12 * exact
    assert abs(plain.mean_stress - exact) > 1e3 * abs(graded.mean_stress - exact)


@pytest.mark.parametrize("n", [0.3, 0.5, 0.8, 1.6])
@pytest.mark.parametrize("ratio", [0.1, 0.5, 0.9, 0.999])
def test_power_law_mean_is_the_hypergeometric_closed_form(n, ratio):
    """For ga < g0, (1/pi) int_0^pi (1 + r cos t)^n dt = 2F1(-n/2, (1-n)/2; 1; r^2)."""
    exact = 3.0 * 2.0 ** n * float(mp.hyp2f1(-mp.mpf(n) / 2, (1 - mp.mpf(n)) / 2, 1, ratio ** 2))
    got = mean_stress(PowerLawCurve(consistency=3.0, power_law_index=n), 2.0, 2.0 * ratio,
                      tolerance=1e-12)
    assert got.mean_stress == pytest.approx(exact, rel=1e-11)


@settings(max_examples=40, deadline=None)
@given(g0=st.floats(-1e4, 1e4, allow_subnormal=False), ga=st.floats(0.0, 1e4),
       eta=st.floats(1e-3, 1e4), method=st.sampled_from(["quad", "gauss-legendre"]))
def test_newtonian_mean_stress_is_the_steady_stress(g0, ga, eta, method):
    """tau is linear: the mean is eta g0 exactly, here to rounding of the quadrature sum (and
    to a few subnormal units where the rates underflow)."""
    curve = NewtonianCurve(viscosity=eta)
    got = mean_stress(curve, g0, ga, method=method, order=8).mean_stress
    assert abs(got - eta * g0) <= 1e-14 * eta * (abs(g0) + ga) + 1e-300


@settings(max_examples=40, deadline=None)
@given(n=st.floats(0.05, 0.95), ratio=st.floats(0.01, 0.99), g0=st.floats(1e-3, 1e3))
def test_shear_thinning_lowers_the_mean_stress_while_the_rate_keeps_its_sign(n, ratio, g0):
    """Jomha et al. (Figure 3.9): the mean superposed stress is below the steady stress; for a
    concave flow curve (n < 1) that is Jensen's inequality when ga < g0."""
    curve = PowerLawCurve(consistency=10.0, power_law_index=n)
    assert mean_stress(curve, g0, ratio * g0).mean_stress < curve.shear_stress(g0)


@settings(max_examples=40, deadline=None)
@given(ratio=st.floats(0.01, 50.0),
       curve=st.sampled_from([CassonCurve(), HerschelBulkleyCurve(),
                              PowerLawCurve(power_law_index=0.4)]))
def test_yield_stress_and_power_law_pastes_lose_stress_at_every_amplitude(ratio, curve):
    """With the rate changing sign too (ga > g0), the mean stays below the steady stress for
    these curves — the thesis' "for most of values of steady shear rates"."""
    assert mean_stress(curve, 1.0, ratio).mean_stress < curve.shear_stress(1.0)


@settings(max_examples=30, deadline=None)
@given(n=st.floats(1.05, 3.0), ratio=st.floats(0.01, 0.99))
def test_shear_thickening_raises_the_mean_stress(n, ratio):
    """The reverse of Jensen for a convex curve (Jomha also tested shear-thickening
    suspensions): the oscillation's effect comes from the curvature of the flow curve."""
    curve = PowerLawCurve(consistency=1.0, power_law_index=n)
    assert mean_stress(curve, 1.0, ratio).mean_stress > curve.shear_stress(1.0)


def test_cross_curve_at_high_rates_is_convex_and_the_oscillation_raises_its_stress():
    """Not every shear-thinning paste loses stress everywhere: past Cross's (m = 2) plateau the
    stress eta_inf g + (eta_0 - eta_inf)/(lambda^2 g) is convex — hence "most" values only."""
    curve = CrossCurve(zero_shear_viscosity=1e3, infinite_shear_viscosity=1.0,
                       time_constant=1.0, rate_exponent=2.0)
    assert mean_stress(curve, 0.3, 0.1).mean_stress < curve.shear_stress(0.3)
    assert mean_stress(curve, 100.0, 30.0).mean_stress > curve.shear_stress(100.0)


def test_small_oscillations_shift_the_mean_by_the_curvature():
    """mean - steady = (ga^2/4) tau''(g0) + O(ga^4): for K g^n, K n (n - 1) g0^(n-2) ga^2/4."""
    k, n, g0, ga = 5.0, 0.4, 2.0, 1e-3
    curve = PowerLawCurve(consistency=k, power_law_index=n)
    shift = mean_stress(curve, g0, ga, tolerance=1e-13).mean_stress - curve.shear_stress(g0)
    assert shift == pytest.approx(k * n * (n - 1) * g0 ** (n - 2) * ga ** 2 / 4, rel=1e-5)


def test_exact_shortcuts_no_oscillation_no_steady_shear_and_oddness():
    curve = CassonCurve()
    steady = mean_stress(curve, 3.0, 0.0)
    assert steady.mean_stress == curve.shear_stress(3.0) and steady.error_estimate == 0.0
    assert mean_stress(curve, 0.0, 5.0).mean_stress == 0.0
    for method in ("quad", "gauss-legendre"):
        plus = mean_stress(curve, 1.3, 2.1, method=method).mean_stress
        assert mean_stress(curve, -1.3, 2.1, method=method).mean_stress == -plus


def test_breakpoints_are_at_the_sign_change_and_accurate_near_tangency():
    curve = CassonCurve()
    assert phase_breakpoints(curve, 1.0, 2.0) == pytest.approx((0.0, 2 * math.pi / 3, math.pi))
    assert phase_breakpoints(curve, 1.0, 0.5) == (0.0, math.pi)   # no sign change
    assert phase_breakpoints(curve, 1.0, 1.0) == (0.0, math.pi)   # touches zero at pi
    # ga = g0 (1 + 1e-12): theta* = acos(-1/(1 + 1e-12)), close to pi, to full accuracy
    ga = 1.0 + 1e-12
    theta = phase_breakpoints(curve, 1.0, ga)[1]
    exact = mp.acos(-1 / mp.mpf(ga))
    assert abs(mp.mpf(theta) - exact) / (mp.pi - exact) < 1e-3   # its distance from pi
    assert abs(theta - float(exact)) < 4e-16


def test_a_newtonian_curve_splits_only_at_the_sign_change():
    assert len(phase_breakpoints(NewtonianCurve(), 1.0, 3.0)) == 3


@pytest.mark.parametrize("kwargs, match", [
    ({"steady_rate": 1.0, "rate_amplitude": -1.0}, r"rate_amplitude = -1\.0 is not allowed"),
    ({"steady_rate": float("nan"), "rate_amplitude": 1.0}, r"steady_rate = nan"),
    ({"steady_rate": 1.0, "rate_amplitude": 1.0, "method": "simpson"},
     r"method = 'simpson'"),
    ({"steady_rate": 1.0, "rate_amplitude": 1.0, "tolerance": 1e-16}, r"tolerance = 1e-16"),
    ({"steady_rate": 1.0, "rate_amplitude": 1.0, "method": "gauss-legendre", "order": 1},
     r"order = 1"),
    ({"steady_rate": 1.0, "rate_amplitude": 1.0, "method": "gauss-legendre",
      "grading": 0.5}, r"grading = 0\.5"),
])
def test_bad_arguments_are_refused(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        mean_stress(CassonCurve(), **kwargs)


def test_curves_load_by_name():
    assert mean_stress("newtonian", 2.0, 1.0).mean_stress == pytest.approx(200.0, rel=1e-14)
    with pytest.raises(ParameterError, match="curve = 3"):
        mean_stress(3, 1.0, 1.0)


def test_error_falls_as_the_order_and_tolerance_tighten():
    ds = work_precision(PowerLawCurve(power_law_index=0.3), 1.0, 2.0,
                        orders=(2, 8, 32, 128), tolerances=(1e-3, 1e-6, 1e-9, 1e-12),
                        repeats=1)
    gl = ds["gauss_legendre_error"].values
    qd = ds["quad_error"].values
    assert ds["gauss_legendre_error"].dims == ("order",)
    assert ds["quad_error"].dims == ("tolerance",)
    assert np.all(np.diff(gl) < 0) and gl[-1] < 1e-9 * gl[0]
    assert qd[-1] < 1e-6 * ds["reference_mean_stress"].values
    assert qd[-1] <= qd[0]
    assert np.all(np.diff(ds["gauss_legendre_evaluations"].values) > 0)
    assert (ds["gauss_legendre_wall_time"].values > 0).all()
    assert float(ds["steady_stress"]) == PowerLawCurve(power_law_index=0.3).shear_stress(1.0)


class _Bilinear(NewtonianCurve):
    """A third party's curve with kinks away from zero: slope 1 below |rate| = 1, 3 above."""

    name = "bilinear-test"

    def _shear_stress(self, rate):
        return np.where(rate < 1.0, rate, 3.0 * rate - 2.0)

    def _viscosity(self, rate):
        return self._shear_stress(rate) / rate

    def kinks(self):
        return (-1.0, 0.0, 1.0)


@pytest.mark.parametrize("g0, ga", [(1.5, 1.0), (0.5, 2.0), (1.0, 0.2)])
@pytest.mark.parametrize("method", ["quad", "gauss-legendre"])
def test_kinks_away_from_zero_are_split_at_too(g0, ga, method):
    def tau(g):
        return g if abs(g) < 1 else _mp_sign(g) * (3 * abs(g) - 2)

    g0m, gam = mp.mpf(g0), mp.mpf(ga)
    points = sorted({mp.mpf(0), mp.pi} | {mp.acos((k - g0m) / gam) for k in (-1, 0, 1)
                                          if abs(k - g0m) < gam})
    exact = mp.quad(lambda th: tau(g0m + gam * mp.cos(th)), points) / mp.pi
    got = mean_stress(_Bilinear(), g0, ga, method=method, order=16)
    assert got.mean_stress == pytest.approx(float(exact), rel=1e-12)
    assert len(got.breakpoints) == len(points)


@pytest.mark.parametrize("method", ["quad", "gauss-legendre"])
@pytest.mark.parametrize("amplitude", [0.0, 10.0])
def test_regression_a_mean_stress_beyond_the_floats_is_refused_by_name(method, amplitude):
    # A power law of index 5e4 at 38/s: tau = inf over part of the period gave a mean of inf
    # (or NaN) with an error estimate of NaN, which the superposed-shear study passed on.
    curve = PowerLawCurve(consistency=1.0, power_law_index=5e4)
    with pytest.raises(ParameterError, match=r"steady_rate = 38.0 1/s with rate_amplitude = "
                                             r".* is not allowed; the shear stress over the "
                                             r"period is beyond the largest float"):
        mean_stress(curve, 38.0, amplitude, method=method)
    # ... while one whose stress stays within the floats is computed.
    assert math.isfinite(mean_stress(PowerLawCurve(power_law_index=50.0), 38.0, 10.0,
                                     method=method).mean_stress)
