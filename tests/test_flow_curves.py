"""Flow curves (kind ``flow-curve``): Casson (2.1), Herschel–Bulkley, power law, Cross, Carreau,
Newtonian — their formulas against mpmath, their extremes, symmetry and errors."""

from __future__ import annotations

import math

import mpmath as mp
import numpy as np
import pytest
import xarray as xr
from hypothesis import given, settings
from hypothesis import strategies as st

import flow_reference
import solderpaste
from solderpaste.core.errors import ParameterError
from solderpaste.core.flow_curve import FlowCurve
from solderpaste.rheology.flow_curves import (
    CarreauCurve,
    CassonCurve,
    CrossCurve,
    HerschelBulkleyCurve,
    NewtonianCurve,
    PowerLawCurve,
)

NAMES = ("casson", "herschel-bulkley", "power-law", "cross", "carreau", "newtonian")
#: Rates across the whole float range: the formulas must stay accurate at both ends.
EXTREME_RATES = np.array([1e-300, 1e-200, 1e-30, 1e-8, 1e-3, 0.5, 1.0, 7.0, 1e3, 1e8, 1e30,
                          1e200, 1e290])
mp.mp.dps = 40


def _mp_casson(tau0, eta, rate):
    return (mp.sqrt(tau0) + mp.sqrt(mp.mpf(eta) * rate)) ** 2


def _rel(got, exact):
    return abs(mp.mpf(float(got)) - exact) / abs(exact)


def test_every_flow_curve_is_registered_and_is_a_flow_curve():
    names = {e.name for e in solderpaste.registry("flow-curve")}
    assert set(NAMES) <= names
    for name in NAMES:
        curve = solderpaste.load("flow-curve", name)
        assert isinstance(curve, FlowCurve) and curve.kind == "flow-curve"


def test_casson_is_equation_2_1_against_mpmath_over_the_float_range():
    curve = CassonCurve(yield_stress=300.0, infinite_shear_viscosity=20.0)
    stress = curve.shear_stress(EXTREME_RATES)
    eta = curve.viscosity(EXTREME_RATES)
    for rate, tau, visc in zip(EXTREME_RATES, stress, eta):
        exact = _mp_casson(300, 20, mp.mpf(float(rate)))  # (2.1) squared
        assert _rel(tau, exact) < 4e-16, rate
        assert _rel(visc, exact / mp.mpf(float(rate))) < 4e-16, rate


def test_casson_worked_value():
    # sqrt(tau) = sqrt(100) + sqrt(4 * 25) = 20 (2.1): tau = 400 Pa, eta = 16 Pa s
    curve = CassonCurve(yield_stress=100.0, infinite_shear_viscosity=4.0)
    assert curve.shear_stress(25.0) == 400.0
    assert curve.viscosity(25.0) == 16.0


def test_casson_at_rest_has_infinite_viscosity_and_the_odd_stress_zero():
    curve = CassonCurve(yield_stress=300.0, infinite_shear_viscosity=20.0)
    assert curve.viscosity(0.0) == math.inf
    assert curve.zero_shear_viscosity == math.inf
    assert curve.shear_stress(0.0) == 0.0
    # the one-sided limits are +-tau_0 (the yield stress), reached continuously
    assert curve.yield_stress == 300.0
    assert curve.shear_stress(1e-300) == pytest.approx(300.0, rel=1e-14)
    assert curve.shear_stress(-1e-300) == pytest.approx(-300.0, rel=1e-14)
    assert curve.kinks() == (0.0,)


def test_casson_with_zero_yield_stress_is_newtonian_and_smooth():
    curve = CassonCurve(yield_stress=0.0, infinite_shear_viscosity=20.0)
    rates = np.array([-3.0, 1e-250, 0.7, 1e250])
    np.testing.assert_allclose(curve.shear_stress(rates), 20.0 * rates, rtol=4e-16)
    assert curve.viscosity(0.0) == 20.0
    assert curve.kinks() == ()


def test_herschel_bulkley_against_mpmath_and_its_zero_yield_limit():
    curve = HerschelBulkleyCurve(yield_stress=50.0, consistency=12.0, power_law_index=0.37)
    for rate, tau, visc in zip(EXTREME_RATES[:-1], curve.shear_stress(EXTREME_RATES[:-1]),
                               curve.viscosity(EXTREME_RATES[:-1])):
        r = mp.mpf(float(rate))
        exact = 50 + 12 * r ** mp.mpf(0.37)
        assert _rel(tau, exact) < 1e-15 and _rel(visc, exact / r) < 1e-15, rate
    zero = HerschelBulkleyCurve(yield_stress=0.0, consistency=12.0, power_law_index=0.37)
    plain = PowerLawCurve(consistency=12.0, power_law_index=0.37)
    np.testing.assert_array_equal(zero.shear_stress(EXTREME_RATES),
                                  plain.shear_stress(EXTREME_RATES))


@pytest.mark.parametrize("n, expected", [(0.5, math.inf), (1.0, 7.0), (1.5, 0.0)])
def test_power_law_viscosity_at_rest_is_the_limit(n, expected):
    curve = PowerLawCurve(consistency=7.0, power_law_index=n)
    assert curve.viscosity(0.0) == expected == curve.zero_shear_viscosity
    assert curve.kinks() == (() if n == 1.0 else (0.0,))


def test_cross_is_accurate_at_both_plateaus_against_mpmath():
    curve = CrossCurve(zero_shear_viscosity=5e3, infinite_shear_viscosity=2.0,
                       time_constant=3.0, rate_exponent=0.8)
    for rate, visc, tau in zip(EXTREME_RATES, curve.viscosity(EXTREME_RATES),
                               curve.shear_stress(EXTREME_RATES)):
        r = mp.mpf(float(rate))
        exact = 2 + (5000 - 2) / (1 + (3 * r) ** mp.mpf(0.8))
        assert _rel(visc, exact) < 2e-15 and _rel(tau, exact * r) < 2e-15, rate
    assert curve.viscosity(0.0) == 5e3


def test_carreau_factor_does_not_overflow_where_the_viscosity_is_representable():
    # (lambda gamma_dot)^2 = 1e400 overflows, yet eta = eta_0 (lambda gamma_dot)^(n-1) = 1e-60.
    curve = CarreauCurve(zero_shear_viscosity=1e20, infinite_shear_viscosity=0.0,
                         time_constant=1.0, power_law_index=0.6)
    for rate in (1e150, 1e200, 1e250, 1e300):
        r = mp.mpf(rate)
        exact = mp.mpf(1e20) * (1 + r ** 2) ** ((mp.mpf(0.6) - 1) / 2)
        assert _rel(curve.viscosity(rate), exact) < 1e-13, rate
        assert _rel(curve.shear_stress(rate), exact * r) < 1e-13, rate


@pytest.mark.parametrize("a", [2.0, 0.7, 3.5])
def test_carreau_yasuda_against_mpmath_over_the_float_range(a):
    curve = CarreauCurve(zero_shear_viscosity=3e3, infinite_shear_viscosity=1.5,
                         time_constant=4.0, power_law_index=0.35, yasuda_exponent=a)
    for rate, visc in zip(EXTREME_RATES, curve.viscosity(EXTREME_RATES)):
        r = mp.mpf(float(rate))
        exact = mp.mpf(1.5) + (3000 - mp.mpf(1.5)) * (1 + (4 * r) ** a) ** ((mp.mpf(0.35) - 1) / a)
        assert _rel(visc, exact) < 5e-14, (a, rate)
    assert curve.kinks() == (() if a == 2.0 else (0.0,))


#: From the smallest subnormal to the largest float, with the ends and both sides of where
#: lambda rate leaves the floats (at lambda = 10 s) among them.
FULL_RATES = np.unique(np.concatenate([
    np.logspace(-323.3, 308.2, 120), [5e-324, 1e-320, 2.3e-308, 1.7e307, 1.8e307, 1.7e308,
                                      np.finfo(float).max]]))


@pytest.mark.parametrize("a", [0.5, 2.0])
@pytest.mark.parametrize("params", [
    # shear thinning to eta_inf = 0: at 1.7e308/s eta = 3.5e-213, |ln f| = 490, and
    # exp(ln f) was off by 400 ulps (9e-14); with n = 0 the weight is subnormal there
    dict(zero_shear_viscosity=1e4, infinite_shear_viscosity=0.0, power_law_index=0.3),
    dict(zero_shear_viscosity=1e4, infinite_shear_viscosity=0.0, power_law_index=0.0),
    dict(zero_shear_viscosity=3e3, infinite_shear_viscosity=1.5, power_law_index=0.35),
    # shear thickening from eta_0 = 0: 1 - f ~ (1 - n)/a (lambda rate)^a, subnormal at low rates
    dict(zero_shear_viscosity=0.0, infinite_shear_viscosity=10.0, power_law_index=0.5),
], ids=["thinning", "n=0", "two-plateaus", "thickening"])
def test_carreau_is_accurate_to_a_few_ulps_from_the_smallest_to_the_largest_rate(params, a):
    curve = CarreauCurve(time_constant=10.0, yasuda_exponent=a, **params)
    eps = np.finfo(float).eps
    worst = 0.0
    for stress in (False, True):
        got = (curve.shear_stress if stress else curve.viscosity)(FULL_RATES)
        for rate, value in zip(FULL_RATES, got):
            want = flow_reference.exact(curve, float(rate), stress)
            if flow_reference.UNDER * 2**53 <= want <= flow_reference.MAX:  # normal floats
                worst = max(worst, float(_rel(value, want)))
            else:
                assert flow_reference.agrees(value, want), (rate, value, want)
    assert worst <= 4 * eps, worst / eps  # measured 1.9 ulps at most


def test_newtonian_is_linear_and_smooth():
    curve = NewtonianCurve(viscosity=2.5)
    np.testing.assert_array_equal(curve.shear_stress([-2.0, 0.0, 4.0]), [-5.0, 0.0, 10.0])
    np.testing.assert_array_equal(curve.viscosity([-2.0, 0.0, 4.0]), [2.5, 2.5, 2.5])
    assert curve.kinks() == ()


@pytest.mark.parametrize("params, kinks", [
    ({"rate_exponent": 2.0}, ()), ({"rate_exponent": 1.0}, (0.0,)),
    ({"rate_exponent": 1.0, "time_constant": 0.0}, ())])
def test_cross_declares_a_kink_only_where_its_rate_power_is_not_smooth(params, kinks):
    assert CrossCurve(**params).kinks() == kinks


CURVES = st.sampled_from([
    CassonCurve(yield_stress=300.0, infinite_shear_viscosity=20.0),
    HerschelBulkleyCurve(yield_stress=80.0, consistency=30.0, power_law_index=0.4),
    PowerLawCurve(consistency=10.0, power_law_index=1.6),
    CrossCurve(), CarreauCurve(), CarreauCurve(yasuda_exponent=0.8), NewtonianCurve(),
])
RATES = st.floats(min_value=-1e12, max_value=1e12, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(curve=CURVES, rate=RATES)
def test_stress_is_odd_and_viscosity_even_in_the_rate(curve, rate):
    assert curve.shear_stress(-rate) == -curve.shear_stress(rate)
    assert curve.viscosity(-rate) == curve.viscosity(rate)


@settings(max_examples=60, deadline=None)
@given(curve=CURVES, rate=st.floats(min_value=1e-9, max_value=1e9))
def test_viscosity_is_stress_over_rate(curve, rate):
    assert curve.viscosity(rate) == pytest.approx(curve.shear_stress(rate) / rate, rel=1e-13)


@settings(max_examples=60, deadline=None)
@given(tau0=st.floats(0.0, 1e4), eta=st.floats(0.0, 1e4),
       r1=st.floats(0.0, 1e6), r2=st.floats(0.0, 1e6))
def test_casson_stress_rises_with_the_rate(tau0, eta, r1, r2):
    curve = CassonCurve(yield_stress=tau0, infinite_shear_viscosity=eta)
    lo, hi = sorted((r1, r2))
    assert curve.shear_stress(lo) <= curve.shear_stress(hi)


@pytest.mark.parametrize("cls, name", [
    (CassonCurve, "yield_stress"), (CassonCurve, "infinite_shear_viscosity"),
    (HerschelBulkleyCurve, "consistency"), (HerschelBulkleyCurve, "power_law_index"),
    (PowerLawCurve, "power_law_index"), (CrossCurve, "time_constant"),
    (CrossCurve, "rate_exponent"), (CarreauCurve, "zero_shear_viscosity"),
    (CarreauCurve, "yasuda_exponent"), (NewtonianCurve, "viscosity")])
def test_negative_parameters_are_refused_naming_the_parameter(cls, name):
    with pytest.raises(ParameterError, match=rf"'{name}' = -1\.0 is not allowed"):
        cls(**{name: -1.0})


def test_a_zero_power_law_index_is_refused_and_unit_strings_are_converted():
    with pytest.raises(ParameterError, match="'power_law_index' = 0.0"):
        PowerLawCurve(power_law_index=0.0)
    assert CassonCurve(yield_stress="0.3 kPa").yield_stress == 300.0
    assert NewtonianCurve(viscosity="500 mPa s").params["viscosity"] == 0.5


def test_non_finite_rates_raise_or_give_nan():
    curve = CassonCurve()
    with pytest.raises(ParameterError, match=r"shear_rate = nan is not allowed"):
        curve.shear_stress([1.0, float("nan")])
    with pytest.raises(ParameterError, match=r"shear_rate = inf"):
        curve.viscosity(float("inf"))
    out = curve.shear_stress([1.0, float("inf")], errors="nan")
    assert np.isfinite(out[0]) and np.isnan(out[1])
    with pytest.raises(ParameterError, match="errors = 'ignore'"):
        curve.shear_stress(1.0, errors="ignore")


def test_xarray_rates_give_labelled_data_arrays():
    rate = xr.DataArray([0.0, 1.0, 10.0], dims="shear_rate")
    tau = CassonCurve().shear_stress(rate)
    eta = CassonCurve().viscosity(rate)
    assert tau.dims == ("shear_rate",) and tau.attrs["units"] == "Pa"
    assert eta.attrs["units"] == "Pa s" and eta.attrs["long_name"] == "apparent viscosity"
    np.testing.assert_array_equal(tau.values, CassonCurve().shear_stress(rate.values))


def test_scalars_stay_scalars_and_arrays_keep_their_shape():
    curve = CarreauCurve()
    assert isinstance(curve.shear_stress(2.0), float)
    assert curve.viscosity(np.ones((2, 3))).shape == (2, 3)


# -- at parameters drawn from the whole of their domains ------------------------------------------
def _parameter(spec):
    """Values of one float parameter: its lower bound, and from 1e-6 to 1e6 times its default."""
    low = spec.low if spec.low_inclusive else math.nextafter(spec.low, math.inf)
    scaled = st.floats(-6.0, 6.0).map(lambda e: max(spec.default * 10.0 ** e, low))
    # (1 and 2: the exponents where a curve takes a special branch -- n = 1, a = 2 ...)
    return st.one_of(st.just(low), st.sampled_from([1.0, 2.0]), scaled,
                     st.floats(low, spec.default * 1e6))


_RATES = st.one_of(st.floats(-323.0, 308.0).map(lambda e: 10.0 ** e),
                   st.sampled_from([5e-324, 2.2250738585072014e-308, 1.0, 1.7976931348623157e308]))


@settings(max_examples=1500, deadline=None)
@given(st.sampled_from(NAMES), st.data(), _RATES, st.booleans())
def test_every_curve_against_mpmath_at_parameters_across_its_domain(name, data, rate, stress):
    # The exact stress or viscosity to 1e-12 wherever it is a normal float, inf beyond the
    # floats and 0 below them: no 0 * inf, no overflow of an intermediate (lambda rate,
    # x^m, eta before its rate) where the result is representable, and no cancellation
    # between plateaus (a shear-thickening Cross or Carreau curve, eta_0 < eta_inf).
    spec = solderpaste.load("flow-curve", name).parameters
    params = data.draw(st.fixed_dictionaries({p.name: _parameter(p) for p in spec}))
    try:
        curve = solderpaste.load("flow-curve", name, **params)
    except ParameterError as exc:  # Carreau's eta_0 < eta_inf with n > 1 only
        assert name == "carreau" and "power_law_index" in str(exc)
        return
    got = (curve.shear_stress if stress else curve.viscosity)(rate)
    want = flow_reference.exact(curve, rate, stress)
    assert flow_reference.agrees(got, want), (got, float(want))


def test_regression_a_zero_consistency_is_zero_however_large_rate_to_the_n():
    # 0 * inf was NaN: rate^n overflows for n = 4e5 at a rate of 3.5/s.
    assert PowerLawCurve(consistency=0.0, power_law_index=4e5).shear_stress(3.5) == 0.0
    curve = HerschelBulkleyCurve(yield_stress=7e4, consistency=0.0, power_law_index=6e4)
    assert curve.shear_stress(2.1) == 7e4 and curve.viscosity(2.1) == 7e4 / 2.1


def test_regression_a_small_consistency_times_an_overflowing_power_is_finite():
    # rate^n = 1e310 overflows; K rate^n = 1e304 does not.
    tau = PowerLawCurve(consistency=1e-6, power_law_index=310.0).shear_stress(10.0)
    assert _rel(tau, mp.mpf(10) ** 304) < 1e-13
    # ... and a subnormal stress keeps its digits (rate^n alone underflows).
    tiny = PowerLawCurve(consistency=1e10, power_law_index=2.0).shear_stress(1e-165)
    assert abs(tiny - 1e-320) <= 2 * 5e-324


def test_regression_a_stress_just_below_the_underflow_tie_may_round_to_the_subnormal():
    # Found by the test above: a Cross curve from 0 to 1 with m = 1.4e-45 has eta = 0.5 -
    # 2.6e-43 at the smallest rate, so its stress lies 5.2e-43 (relative) below half the
    # smallest subnormal. 5e-324 is one subnormal ulp from the exact value, as close as the
    # rest of the subnormal range is asked to be; the check asked for exactly 0.
    curve = solderpaste.load("flow-curve", "cross", zero_shear_viscosity=0.0,
                             infinite_shear_viscosity=1.0, time_constant=1.0,
                             rate_exponent=1.401298464324817e-45)
    want = flow_reference.exact(curve, 5e-324, True)
    assert 0 < flow_reference.UNDER - want < flow_reference.UNDER * mp.mpf("1e-40")
    assert curve.shear_stress(5e-324) in (0.0, 5e-324)
    assert flow_reference.agrees(curve.shear_stress(5e-324), want)
    assert not flow_reference.agrees(5e-324, flow_reference.UNDER / 2)  # well below: 0 only


def test_regression_a_stress_just_above_the_largest_float_rounds_to_it():
    # Found by the test above: this Cross curve's stress at the largest rate is MAX times
    # (1 + 1e-40 or so), which rounds to MAX, not to inf; the check asked for inf.
    curve = solderpaste.load("flow-curve", "cross", zero_shear_viscosity=2.0,
                             infinite_shear_viscosity=1.175494351e-38, time_constant=1.0,
                             rate_exponent=5e-324)
    rate = 1.7976931348623157e308
    want = flow_reference.exact(curve, rate, True)
    assert flow_reference.MAX < want < flow_reference.OVER
    assert curve.shear_stress(rate) == rate
    assert flow_reference.agrees(curve.shear_stress(rate), want)


def test_regression_carreau_that_would_turn_negative_is_refused():
    with pytest.raises(ParameterError, match="power_law_index = 1.5 > 1") as info:
        CarreauCurve(zero_shear_viscosity=1.0, infinite_shear_viscosity=10.0,
                     power_law_index=1.5)
    assert "zero_shear_viscosity = 1.0" in str(info.value)
    # Shear thickening with n <= 1 stays allowed: eta rises from eta_0 to eta_inf.
    curve = CarreauCurve(zero_shear_viscosity=1.0, infinite_shear_viscosity=10.0,
                         time_constant=1.0, power_law_index=0.5)
    eta = curve.viscosity(np.array([1e-8, 1.0, 1e300]))
    assert eta[0] == pytest.approx(1.0) and np.all(np.diff(eta) > 0) and eta[-1] <= 10.0


@pytest.mark.parametrize("curve", [
    CrossCurve(zero_shear_viscosity=0.0, infinite_shear_viscosity=0.4, time_constant=6.6,
               rate_exponent=196.65),
    CarreauCurve(zero_shear_viscosity=0.0, infinite_shear_viscosity=5.8e6, time_constant=1112.0,
                 power_law_index=1.3e-5, yasuda_exponent=1.59)])
def test_regression_shear_thickening_keeps_its_digits_near_eta_0(curve):
    # eta_inf + (eta_0 - eta_inf) w lost every digit here (eta = 1e-282 against eta_inf 0.4).
    rate = 0.0056 if curve.name == "cross" else 9.6e-42
    for stress in (False, True):
        got = (curve.shear_stress if stress else curve.viscosity)(rate)
        assert flow_reference.agrees(got, flow_reference.exact(curve, rate, stress)), got


@pytest.mark.parametrize("params, rate", [
    # Carreau with n > 1: eta = 1e314 overflows, its stress 1.4e280 does not.
    (dict(zero_shear_viscosity=6.6e9, infinite_shear_viscosity=0.006, time_constant=3.46e6,
          power_law_index=272140.0, yasuda_exponent=0.129), 3.6e-34),
    # a Yasuda exponent of 5e-324 at lambda = 0: (n - 1)/a * 0 was inf * 0.
    (dict(zero_shear_viscosity=1.2e6, infinite_shear_viscosity=3.9e3, time_constant=0.0,
          power_law_index=0.0, yasuda_exponent=5e-324), 1.2e171),
    # lambda rate = 1e313 overflowed to inf; ln(lambda rate) does not.
    (dict(zero_shear_viscosity=1.42, infinite_shear_viscosity=0.0, time_constant=1.85e6,
          power_law_index=0.0298, yasuda_exponent=1.6e6), 6.7e307),
])
def test_regression_carreau_beyond_the_floats_on_the_way(params, rate):
    curve = CarreauCurve(**params)
    for stress in (False, True):
        got = (curve.shear_stress if stress else curve.viscosity)(rate)
        assert flow_reference.agrees(got, flow_reference.exact(curve, rate, stress)), got


def test_regression_cross_where_lambda_rate_leaves_the_floats():
    # lambda rate overflowed (1e310) or underflowed (1e-325) though x^m = 1.01 or 0.995.
    for params, rate in [((7.6e9, 6.3e6, 9.6e6, 2.0e-5), 6.5e303),
                         ((3.7e9, 1.9e5, 1.7e-5, 7.3e-6), 7.7e-321)]:
        curve = CrossCurve(**dict(zip(("zero_shear_viscosity", "infinite_shear_viscosity",
                                       "time_constant", "rate_exponent"), params)))
        for stress in (False, True):
            got = (curve.shear_stress if stress else curve.viscosity)(rate)
            assert flow_reference.agrees(got, flow_reference.exact(curve, rate, stress)), got


@pytest.mark.parametrize("curve", [
    CarreauCurve(zero_shear_viscosity=1.0, infinite_shear_viscosity=10.0, power_law_index=1.0),
    CarreauCurve(zero_shear_viscosity=1.0, infinite_shear_viscosity=10.0, time_constant=0.0)])
def test_regression_a_shear_thickening_carreau_of_factor_one_is_its_eta_0(curve):
    # ln f = 0 exactly (n = 1, or lambda = 0): 1 - f = 0 took the tiny-(1 - f) branch, whose
    # ln(1 - n) raised a math domain error at n = 1 (found reviewing the change).
    assert curve.viscosity([0.0, 1.0, 1e300]).tolist() == [1.0, 1.0, 1.0]
    assert curve.shear_stress(2.0) == 2.0


@pytest.mark.parametrize("params, rate", [
    # Found by the mpmath test (hypothesis seed 8): lambda rate = 0.1 * 5e-324 underflows to
    # 0 and so does ln f = -ln(1 + x), so 1 - f was taken as 0; the exact viscosity is
    # 100 x / (1 + x) = 4.9e-323 (ten subnormal ulps), and the stress 0 (below the tie).
    (dict(zero_shear_viscosity=0.0, infinite_shear_viscosity=100.0, time_constant=0.1,
          power_law_index=0.0, yasuda_exponent=1.0), 5e-324),
    # 1 - f = (1 - n) ln(1 + x^a) / a below the floats with x^a = 1, found reviewing the fix:
    # ln(ln 2) is not a ln x = 0 (the value was 5.0e-309 against 3.47e-309).
    (dict(zero_shear_viscosity=0.0, infinite_shear_viscosity=1.0, time_constant=1.0,
          power_law_index=0.5, yasuda_exponent=1e308), 1.0),
])
def test_regression_a_shear_thickening_carreau_whose_one_minus_f_leaves_the_floats(params, rate):
    curve = CarreauCurve(**params)
    assert curve.viscosity(rate) > 0.0
    for stress in (False, True):
        got = (curve.shear_stress if stress else curve.viscosity)(rate)
        assert flow_reference.agrees(got, flow_reference.exact(curve, rate, stress)), got


@pytest.mark.parametrize("curve", [
    # Found by the mpmath test (hypothesis seed 117): x = lambda rate = 0.98658 rounded, and
    # x^m with m = 28709 is m times as far off as x (1.0e-12 against the exact 6.07e-169).
    CrossCurve(zero_shear_viscosity=0.0, infinite_shear_viscosity=1.0,
               time_constant=9.821718891880378, rate_exponent=28709.0),
    # the same product inside Carreau's bracket (1 + x^a)^((n - 1)/a)
    CarreauCurve(zero_shear_viscosity=0.0, infinite_shear_viscosity=1.0,
                 time_constant=9.821718891880378, power_law_index=0.5, yasuda_exponent=28709.0),
])
def test_regression_a_large_exponent_does_not_magnify_the_rounding_of_lambda_rate(curve):
    rate = 0.10045073642544625
    for stress in (False, True):
        got = (curve.shear_stress if stress else curve.viscosity)(rate)
        want = flow_reference.exact(curve, rate, stress)
        assert abs(mp.mpf(got) - want) <= 1e-14 * want, (got, float(want))
