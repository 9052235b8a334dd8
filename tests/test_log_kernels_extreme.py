"""``log_relative_viscosity`` of every closed-form model at extreme parameters (1e300, 1e-300,
the largest float), ``phi`` from 0 and 1e-300 up to ``phi_m (1 - 1e-15)`` and ``phi_m`` from
1 down to 1e-300, against the thesis' formulas in mpmath.

Before, Chong (``C = 1e300``), Storms (``R = 1e300``), Sengun (``C_1 = 1e300``) and the power
series (coefficients near 1e308) formed a quantity beyond the floats before taking its
logarithm and gave ``inf`` where ``ln eta_r`` is a few hundred; modified-n with ``n - 1``
tiny and ``[eta] = 1e300`` gave NaN at ``phi = 0``; products that underflowed lost every digit
(Storms with ``R = 1e-300``, Sengun with ``C_1 = 1e300`` at ``phi/phi_m < 1e-231``); and
numpy's overflow warnings leaked (Mooney, modified-n, Ball-Richmond, Krieger-Dougherty,
Thomas). Measured now: the relative error of ``ln eta_r`` is at most 3.4e-15 (15 eps) over the
grid (modified-n, n = 2 near phi_m, where expm1 multiplies the rounding of ``-ln(1 - u)`` by
``a x ~ 37``), every other model 4.1e-16 (1.8 eps, Sengun), and a subnormal ``ln eta_r`` is
within one unit of the smallest subnormal.
"""

from __future__ import annotations

import math
import warnings

import mpmath
import numpy as np
import pytest

from solderpaste.core.floats import two_product_error
from solderpaste.core.viscosity import ViscosityOverflowWarning
from solderpaste.viscosity import closed_form as cf
from solderpaste.viscosity.reference import sengun_formula

TOL = 1e-14  # measured worst: 3.4e-15 (modified-n n=2); every other model <= 4.1e-16
TINY = float(np.finfo(float).tiny)
BIG = float(np.finfo(float).max)
RATIOS = np.array([0.0, 1e-300, 1e-250, 1e-200, 1e-100, 1e-16, 1e-8, 0.3, 0.5 * (1 + 1e-15),
                   0.9, 1 - 1e-8, 1 - 1e-15])
PHI_MS = (0.6, 1.0, 1e-8, 1e-300)


def M(x):
    return mpmath.mpf(float(x))


def _ball(e, k):
    return lambda p, pm: (1 - M(k) * p) ** (-M(e) / M(k))


def _modified(e, n):
    def formula(p, pm):
        if n == 1.0:
            return (1 - p / pm) ** (-M(e) * pm)
        return mpmath.exp(M(e) * pm / (M(n) - 1) * ((1 - p / pm) ** (1 - M(n)) - 1))
    return formula


def _cases():
    for e in (1e300, 1e-300, BIG, 2.5):
        yield cf.EinsteinModel(intrinsic_viscosity=e), lambda p, pm, e=e: 1 + M(e) * p
        yield cf.ArrheniusModel(intrinsic_viscosity=e), lambda p, pm, e=e: mpmath.exp(M(e) * p)
        yield (cf.BallRichmondModel(intrinsic_viscosity=e),
               lambda p, pm, e=e: (1 - p / pm) ** (-M(e) * pm))
        for k in (3.0, 1e300, BIG):
            yield cf.BallRichmondModel(intrinsic_viscosity=e, crowding_factor=k), _ball(e, k)
        yield (cf.MooneyModel(intrinsic_viscosity=e),
               lambda p, pm, e=e: mpmath.exp(M(e) * p / (1 - p / pm)))
        yield (cf.KriegerDoughertyModel(intrinsic_viscosity=e),
               lambda p, pm, e=e: (1 - p / pm) ** (-M(e) * pm))
        for n in (1.0, 1 + 1e-15, 1 + 1e-8, 1.5, 2.0):
            yield cf.ModifiedNModel(intrinsic_viscosity=e, n=n), _modified(e, n)
    yield cf.MaronPierceModel(), lambda p, pm: (1 - p / pm) ** -2
    for c in (1e300, 1e-300, BIG, 1.0):
        yield (cf.FrankelAcrivosModel(coefficient=c), lambda p, pm, c=c:
               M(c) * mpmath.cbrt(p / pm) / (1 - mpmath.cbrt(p / pm)))
        yield cf.SengunProbsteinModel(coefficient=c), lambda p, pm, c=c: sengun_formula(p, pm, c)
        yield (cf.ChongModel(coefficient=c),
               lambda p, pm, c=c: (1 + M(c) * (p / pm) / (1 - p / pm)) ** 2)
        for f in (1e300, 1e-300, 3.3):
            yield (cf.StormsModel(coefficient=c, exponent_factor=f),
                   lambda p, pm, c=c, f=f: (1 + M(c) * p / (1 - p / pm)) ** (M(f) * pm))
    for a2, b, c in ((1e300, 1e300, 1e300), (1e-300, 1e-300, 1e-300), (BIG, BIG, 0.0),
                     (10.05, 1e-300, 1e300), (0.0, 0.0, 0.0), (10.05, 0.00273, 16.6)):
        yield (cf.ThomasModel(a2=a2, b=b, c=c), lambda p, pm, a2=a2, b=b, c=c:
               1 + M(2.5) * p + M(a2) * p**2 + M(b) * mpmath.exp(M(c) * p))
    for co in ([1e300], [1e-300], [1e308, 1e308], [1e300] * 5, [1e-300, 1e300],
               [2.5, 1e300], [BIG] * 3, [2.5, 10.05, -3.0, 7.0]):
        yield (cf.PowerSeriesModel(coefficients=co), lambda p, pm, co=tuple(co):
               1 + sum(M(a) * p ** (i + 1) for i, a in enumerate(co)))


CASES = list(_cases())


def _ids():
    return [f"{m.name}{dict(m._params)}" for m, _ in CASES]


def _grid(model):
    """(phi, phi_m) pairs inside the domain: phi_m from 1 to 1e-300 and phi/phi_m from 0 to
    1 - 1e-15 for models that use it, phi from 0 to 1 for the others."""
    limit = model.max_solid_fraction(None) if not model._needs_phi_m() else None
    if model.uses_max_packing and limit is None:
        pairs = [(r * pm, pm) for pm in PHI_MS for r in RATIOS]
    else:
        top = 1.0 if limit is None else limit
        pairs = [(r * top, None) for r in np.append(RATIOS, 1.0)]
        if limit is not None:
            pairs = [(p, pm) for p, pm in pairs if p < limit]
    if not model.min_solid_fraction_inclusive:
        pairs = [(p, pm) for p, pm in pairs if p > 0.0]
    return pairs


@pytest.mark.parametrize("case", CASES, ids=_ids())
def test_log_relative_viscosity_is_accurate_at_extreme_parameters(case):
    model, formula = case
    pairs = _grid(model)
    phi = np.array([p for p, _ in pairs])
    pm = None if pairs[0][1] is None else np.array([q for _, q in pairs])
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no numpy RuntimeWarning may leak from a log kernel
        got = model.log_relative_viscosity(phi, pm)
    # 1 + 1e-300 must be resolved (350 digits); Sengun's bracket moreover cancels ~300 digits
    # at phi/phi_m = 1e-300, where it is ~1e-400, and Storms' base is 1 + 6e-601 (700)
    with mpmath.workdps(700 if model.name in ("sengun", "storms") else 350):
        for (p, q), value in zip(pairs, got):
            if p == 0.0 and model.name == "sengun":  # (6.12) gives eta_r = 1 only as a limit
                assert value == 0.0
                continue
            exact = mpmath.log(formula(M(p), None if q is None else M(q)))
            where = f"{model.name}{dict(model._params)} at phi = {p!r}, phi_m = {q!r}"
            if abs(exact) > BIG:
                assert value == math.inf, where
            elif abs(exact) < TINY:  # subnormal: a few units of the smallest one
                assert abs(M(value) - exact) <= 4 * 5e-324, where
            else:
                err = float(abs((M(value) - exact) / exact))
                assert err <= TOL, f"{where}: relative error {err:.3g}, ln eta_r = {exact}"


@pytest.mark.parametrize("name, params, phi, phi_m, expected", [
    # 2 ln(1 + C u/(1 - u)) with C u/(1 - u) = 6e314: 2 ln(6e314)
    ("chong", {"coefficient": 1e300}, 0.6 * (1 - 1e-15), 0.6, 1450.7841),
    ("storms", {"coefficient": 1e300}, 0.6 * (1 - 1e-15), 0.6, 1435.2649),
    ("sengun", {"coefficient": 1e300}, 0.6 * (1 - 1e-15), 0.6, 726.65458),
    ("power-series", {"coefficients": [1e308, 1e308]}, 0.9, None, 709.7327),
    # 3.3 phi_m R phi/(1 - u) = 1e300 * 0.6 * 1e-300 * 6e-301 = 3.6e-301, not 0
    ("storms", {"coefficient": 1e-300, "exponent_factor": 1e300}, 6e-301, 0.6, 3.6e-301),
    # the a -> 0 limit [eta] phi_m x where a x underflows: 2.5e-300, not 2.5e-300 * (1 - 6e-10)
    ("modified-n", {"n": 1 + 1e-15}, 1e-300, 1.0, 2.5e-300),
    ("modified-n", {"n": 1 + 1e-15, "intrinsic_viscosity": 1e300}, 0.0, 0.6, 0.0),
])
def test_the_reported_cases_are_finite_and_right(name, params, phi, phi_m, expected):
    import solderpaste

    model = solderpaste.load("viscosity", name, **params)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        got = model.log_relative_viscosity(phi, phi_m)
    # (the expected values are mpmath's, to the digits shown)
    assert got == pytest.approx(expected, rel=1e-14 if expected < 1.0 else 1e-7, abs=0.0)


POWER_LAWS = ("storms", "krieger-dougherty", "ball-richmond")


@pytest.mark.parametrize("case", [c for c in CASES if c[0].name in POWER_LAWS],
                         ids=[i for i, c in zip(_ids(), CASES) if c[0].name in POWER_LAWS])
def test_eta_r_of_the_power_laws_is_accurate_at_extreme_parameters(case):
    # np.power multiplied the rounding of its base by the exponent: with exponent_factor,
    # [eta] or [eta]/k ~ 1e300, 1 + t, 1 - u lost t, u and eta_r was 1 where it is e^(a t)
    model, formula = case
    pairs = _grid(model)
    phi = np.array([p for p, _ in pairs])
    pm = None if pairs[0][1] is None else np.array([q for _, q in pairs])
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        got = model.relative_viscosity(phi, pm)
    assert all(isinstance(w.message, ViscosityOverflowWarning) for w in caught), \
        [str(w.message) for w in caught]
    assert bool(caught) == bool(np.isinf(got).any())
    eps = 2.0 ** -52
    with mpmath.workdps(700 if model.name == "storms" else 350):
        for (p, q), value in zip(pairs, got):
            exact = formula(M(p), None if q is None else M(q))
            where = f"{model.name}{dict(model._params)} at phi = {p!r}, phi_m = {q!r}"
            if exact > BIG * (1 + eps):
                assert value == math.inf, where
            elif exact < BIG * (1 - eps):
                err = float(abs(M(value) / exact - 1))
                bound = 4 * eps * max(1.0, float(mpmath.log(exact)))
                assert err <= bound, f"{where}: relative error {err:.3g}, eta_r = {exact}"


@pytest.mark.parametrize("model, phi, phi_m, expected", [
    # [eta] phi_m = 1.0002e-309 and [eta]/k = 9.92e-310 are subnormal (fl() of them erred by
    # 2.5e-15, relative, at these phi_m and k, chosen where it errs most), ln eta_r is not:
    # the products are taken scaled
    (cf.KriegerDoughertyModel(intrinsic_viscosity=1e-300), 1.000215107553776e-09,
     1.000215107553777e-09, "3.4513002551892244049081246230873955e-308"),
    (cf.BallRichmondModel(intrinsic_viscosity=1e-300), 1.000215107553776e-09,
     1.000215107553777e-09, "3.4513002551892244049081246230873955e-308"),
    (cf.BallRichmondModel(intrinsic_viscosity=1e-300, crowding_factor=1007798899.4497249),
     9.92261452702534e-10, None, "3.4292147642688064372175907801323666e-308"),
])
def test_a_subnormal_coefficient_keeps_every_bit(model, phi, phi_m, expected):
    got = model.log_relative_viscosity(phi, phi_m)
    assert abs(M(got) / mpmath.mpf(expected) - 1) <= 2.0 ** -52


def _storms(r, f):
    return lambda p, pm: (1 + M(r) * p / (1 - p / pm)) ** (M(f) * pm)


@pytest.mark.parametrize("model, phi, phi_m, formula", [
    # (1 + t)^(3.3 phi_m) with exponent_factor = 1e300 and t = 1e-300: 1 + t = 1, and
    # 1^(1e300) = 1 where eta_r = e^(1e300 log1p(1e-300)) = e
    (cf.StormsModel(exponent_factor=1e300), 1e-300, 1.0, _storms(1.0, 1e300)),
    (cf.StormsModel(coefficient=1e-300, exponent_factor=1e300), 0.5, 1.0,
     _storms(1e-300, 1e300)),
    # (1 - u)^(-[eta] phi_m), (1 - k phi)^(-[eta]/k) with [eta] = 1e300: likewise
    (cf.KriegerDoughertyModel(intrinsic_viscosity=1e300), 1e-300, 1.0, _ball(1e300, 1.0)),
    (cf.BallRichmondModel(intrinsic_viscosity=1e300), 1e-300, 1.0, _ball(1e300, 1.0)),
    (cf.BallRichmondModel(intrinsic_viscosity=1e300, crowding_factor=3.0), 1e-300, None,
     _ball(1e300, 3.0)),
    # [eta]/k = 1.8e8 on 1 - k phi = 1 - 1e-8 (k = 1e300): 2.3e7 eps off before
    (cf.BallRichmondModel(intrinsic_viscosity=BIG, crowding_factor=1e300), 1e-308, None,
     _ball(BIG, 1e300)),
])
def test_a_huge_exponent_no_longer_loses_the_base(model, phi, phi_m, formula):
    with mpmath.workdps(700):
        exact = formula(M(phi), None if phi_m is None else M(phi_m))
        bound = 4 * 2.0 ** -52 * max(1.0, float(mpmath.log(exact)))
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            got = model.relative_viscosity(phi, phi_m)
        assert float(abs(M(got) / exact - 1)) <= bound
    assert got > 2.0  # e, e, e, e, e and 6.04: it was 1.0


def test_a_point_does_not_depend_on_the_others_it_is_evaluated_with():
    # the mended points (overflow, underflow) are chosen per point, not per call
    for model, pm in ((cf.ChongModel(coefficient=1e300), 0.6),
                      (cf.StormsModel(coefficient=1e300), 0.6),
                      (cf.StormsModel(coefficient=1e-300, exponent_factor=1e300), 0.6),
                      (cf.SengunProbsteinModel(coefficient=1e300), 0.6),
                      (cf.MooneyModel(intrinsic_viscosity=1e-300), 1e-8),
                      (cf.ModifiedNModel(n=1 + 1e-15), 0.6),
                      (cf.PowerSeriesModel(coefficients=[1e308, 1e308]), None)):
        phi = np.array([0.0, 1e-300, 1e-240, 0.1, 0.5, 0.59, 0.6 * (1 - 1e-15)]) * (pm or 1.0)
        together = model.log_relative_viscosity(phi, pm)
        alone = [model.log_relative_viscosity(p, pm) for p in phi]
        assert together.tolist() == alone, model.name
        assert np.isfinite(together).all(), model.name


def test_eta_r_is_finite_where_only_an_intermediate_overflowed():
    # 1 + 1e308 * 0.9 + 1e308 * 0.81 = 1.71e308: Horner's partial sum 1.9e308 overflowed
    series = cf.PowerSeriesModel(coefficients=[1e308, 1e308])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert series.relative_viscosity(0.9) == pytest.approx(1.71e308, rel=1e-15)
    # (1 + R phi/(1 - u))^(3.3 phi_m) with R phi/(1 - u) = 1e316 but 3.3 phi_m = 0.033
    storms = cf.StormsModel(coefficient=1e300)
    phi = 0.01 * (1 - 1e-15)
    with mpmath.workdps(60):
        exact = (1 + M(1e300) * M(phi) / (1 - M(phi) / M(0.01))) ** (M(3.3) * M(0.01))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert storms.relative_viscosity(phi, 0.01) == pytest.approx(float(exact), rel=1e-13)


def test_ordinary_inputs_take_the_plain_formulas_bit_for_bit():
    # the mending never touches points of order-one parameters and 0 <= phi <= 0.99 phi_m,
    # where the plain formulas are right; it is needed where they are not
    near = np.array([0.6 * (1 - 1e-15)])
    with np.errstate(over="ignore"):
        assert np.isinf(2.0 * np.log1p(near / (0.6 - near) * 1e300)).all()
    assert np.isfinite(cf.ChongModel(coefficient=1e300).log_relative_viscosity(near, 0.6)).all()
    phi = np.linspace(0.0, 0.99 * 0.6, 2001)
    w = (0.6 - phi) / 0.6
    assert (cf.ChongModel().log_relative_viscosity(phi, 0.6)
            == 2.0 * np.log1p(phi / (0.6 - phi) * 0.75)).all()
    assert (cf.StormsModel().log_relative_viscosity(phi, 0.6)
            == np.log1p(1.0 * phi / w) * (3.3 * 0.6)).all()
    assert (cf.MooneyModel().log_relative_viscosity(phi, 0.6) == 2.5 * phi / w).all()
    x = cf.log1m_ratio(phi, 0.6)
    assert (cf.ModifiedNModel().log_relative_viscosity(phi, 0.6)
            == np.expm1(x * -0.5) * (2.5 * 0.6 / 0.5)).all()
    # eta_r of the power laws: np.power of the plain base (their exponents are below 32)
    assert (cf.StormsModel().relative_viscosity(phi, 0.6)
            == np.power(1.0 * phi / w + 1.0, 3.3 * 0.6)).all()
    assert (cf.KriegerDoughertyModel().relative_viscosity(phi, 0.6)
            == np.power(w, -(2.5 * 0.6))).all()
    assert (cf.BallRichmondModel().relative_viscosity(phi, 0.6)
            == np.power(w, -(2.5 * 0.6))).all()
    for k in (3.0, 1e300):  # 1 - k phi: Dekker's two-product, unscaled below k = 2^900
        at = phi / 0.6 * cf.BallRichmondModel(crowding_factor=k).max_solid_fraction(None)
        p = k * at
        plain = (1.0 - p) - two_product_error(k, at, p)
        assert (cf.BallRichmondModel(crowding_factor=k).relative_viscosity(at)
                == np.power(plain, -(2.5 / k))).all()
    phi = np.linspace(0.0, 1.0, 2001)
    assert (cf.PowerSeriesModel(coefficients=[2.5, 10.05]).relative_viscosity(phi)
            == (10.05 * phi + 2.5) * phi + 1.0).all()
