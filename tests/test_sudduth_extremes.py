"""Sudduth's (6.10), integrated numerically, at extreme parameters: ``[eta]`` at 1e300, 1e-300
and the largest float, ``phi_m`` down to 1e-300 or ``k`` up to the largest float, ``n`` at its
bounds and within 1e-15 of 1, ``phi/phi_m`` from 0 and 1e-300 up to 1 - 1e-15, against
``ln eta_r = a expm1((n - 1) s)/(n - 1)`` in mpmath (``a = [eta] phi_m`` or ``[eta]/k``,
``s = -ln(1 - phi/phi_m)`` or ``-ln(1 - k phi)``).

Before, ``k`` beyond about ``2^995`` gave NaN in ``1 - k phi`` (Veltkamp's split overflowed)
and solve_ivp refused ("Values in t_eval are not within t_span"); ``a`` in the subnormals
(``[eta] = 1e-300`` with ``phi_m = 1e-20``, or ``k = 1e20``) had lost up to all of its digits
while ``ln eta_r`` is a normal float; ``[eta]`` near the largest float with ``n = 0`` gave
``inf`` for a finite ``ln eta_r`` (the solver's error crossed ``y``'s bound ``1/(1 - n)``);
and numpy's "overflow encountered in multiply" leaked where ``ln eta_r`` is beyond the floats.
Measured now (DOP853): ``ln eta_r`` within 0.05 ``rtol`` at the default 1e-10 (0.23 at 1e-13).
"""

from __future__ import annotations

import math
import warnings

import mpmath
import numpy as np
import pytest

from solderpaste.core.viscosity import ViscosityOverflowWarning
from solderpaste.viscosity.sudduth import SudduthModel

BIG = float(np.finfo(float).max)
TINY = float(np.finfo(float).tiny)
RATIOS = np.array([0.0, 1e-300, 1e-250, 1e-100, 1e-17, 1e-16, 1e-8, 0.3, 0.5 * (1 + 1e-15),
                   0.9, 1 - 1e-8, 1 - 1e-15])
NS = (0.0, 1 - 1e-8, 1 - 1e-15, 1.0, 1 + 1e-15, 1 + 1e-8, 1.5, 2.0, 5.0)
ETAS = (2.5, 1e300, 1e-300, BIG)
# (phi_m, k): phi_m with k = 1/phi_m, or k set (phi_m unused)
DOMAINS = [(pm, None) for pm in (1.0, 0.6, 1e-8, 1e-20, 1e-300)] + \
          [(None, k) for k in (1.0, 3.0, 1e20, 1e300, BIG)]


def M(x):
    return mpmath.mpf(float(x))


def _exact(n, eta, pm, k, phi):
    """``ln eta_r`` at the very floats given, in mpmath (60 digits: log1p and expm1 need no
    more at 1e-300)."""
    with mpmath.workdps(60):
        u = M(phi) / M(pm) if k is None else M(k) * M(phi)
        s = -mpmath.log1p(-u)
        rate = M(n) - 1
        y = mpmath.expm1(rate * s) / rate if rate else s
        return (M(eta) * M(pm) if k is None else M(eta) / M(k)) * y


def _check(model, phi, pm, k, with_eta_r=True):
    rtol = model.rtol
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no numpy RuntimeWarning may leak
        got = model.log_relative_viscosity(phi, pm)
    eta_r = np.full(phi.shape, np.nan)
    if with_eta_r:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            eta_r = model.relative_viscosity(phi, pm)
        assert all(isinstance(w.message, ViscosityOverflowWarning) for w in caught), \
            [str(w.message) for w in caught]
        assert bool(caught) == bool(np.isinf(eta_r).any())
    for p, value, e in zip(phi, got, eta_r):
        exact = _exact(model.n, model.intrinsic_viscosity, pm, k, p)
        where = f"{dict(model._params)} at phi = {p!r}, phi_m = {pm!r}"
        if exact > BIG * (1 + rtol):
            assert value == math.inf, where
        elif exact >= BIG * (1 - rtol):  # within rtol of the largest float: either side
            assert value >= BIG * (1 - 2 * rtol), where
        elif exact >= TINY:
            err = float(abs(M(value) / exact - 1))
            assert err <= rtol, f"{where}: relative error {err:.3g} of ln eta_r = {exact}"
        else:  # below the normal floats: within rtol, or a few units of the smallest
            assert abs(M(value) - exact) <= rtol * exact + 4 * 5e-324, where
        if not with_eta_r:
            continue
        # eta_r = exp(ln eta_r): its relative error is ln eta_r's absolute one
        with mpmath.workdps(60):
            if exact > 709.79 * (1 + rtol):
                assert e == math.inf, where
            elif exact < 709.78 * (1 - rtol):
                err = float(abs(M(e) / mpmath.exp(exact) - 1))
                assert err <= 1.01 * rtol * float(exact) + 4 * 2.0 ** -52, where


@pytest.mark.parametrize("n", NS)
def test_ln_eta_r_and_eta_r_are_right_at_extreme_parameters(n):
    for eta in ETAS:
        for pm, k in DOMAINS:
            model = SudduthModel(n=n, intrinsic_viscosity=eta, crowding_factor=k)
            top = pm if k is None else model.max_solid_fraction(None)
            # (eta_r is exp(ln eta_r) whatever [eta]: checked at the two that matter, to keep
            # the file fast; each call integrates afresh)
            _check(model, RATIOS * top, pm, k, with_eta_r=eta in (2.5, BIG))


@pytest.mark.parametrize("method, rtol", [("RK45", 1e-10), ("LSODA", 1e-12),
                                          ("DOP853", 1e-13), ("DOP853", 1e-2)])
def test_the_other_methods_and_tolerances_are_right_there_too(method, rtol):
    for n in (0.0, 5.0):
        for eta in (2.5, 1e-300):
            for pm, k in ((1e-20, None), (None, BIG)):
                model = SudduthModel(n=n, intrinsic_viscosity=eta, crowding_factor=k,
                                     method=method, rtol=rtol)
                top = pm if k is None else model.max_solid_fraction(None)
                _check(model, RATIOS * top, pm, k)


def test_a_crowding_factor_near_the_largest_float_is_integrated():
    # 1 - k phi was NaN (Veltkamp's split of k overflowed) and solve_ivp refused
    model = SudduthModel(n=2.0, crowding_factor=BIG)
    limit = model.max_solid_fraction(None)
    assert limit == pytest.approx(1 / BIG, rel=1e-15)
    phi = np.array([0.3, 0.9, 1 - 1e-15]) * limit
    got = model.log_relative_viscosity(phi)
    want = [float(_exact(2.0, 2.5, None, BIG, p)) for p in phi]
    assert got == pytest.approx(want, rel=1e-10, abs=0.0)


@pytest.mark.parametrize("pm, k", [(1e-20, None), (None, 1e20)])
def test_a_subnormal_coefficient_keeps_its_digits(pm, k):
    # [eta] phi_m = [eta]/k = 1e-320 keeps 3 digits; ln eta_r = 1e-320 e^(4 s)/4 ~ 1e-261 at
    # n = 5 is a normal float: the product is taken scaled (it was off by 4e-6)
    model = SudduthModel(n=5.0, intrinsic_viscosity=1e-300, crowding_factor=k)
    top = pm if k is None else model.max_solid_fraction(None)
    phi = np.array([1 - 1e-8, 1 - 1e-15]) * top
    got = model.log_relative_viscosity(phi, pm)
    assert (got > 1e-290).all()
    for p, value in zip(phi, got):
        exact = _exact(5.0, 1e-300, pm, k, p)
        assert float(abs(M(value) / exact - 1)) <= model.rtol


def test_ln_eta_r_near_the_largest_float_is_not_inf():
    # n = 0: ln eta_r = [eta] phi_m (1 - e^-s) = 1.8e308 (1 - 1e-15) is finite; the solver's
    # error put y above its bound 1 (= 1/(1 - n)) and gave inf
    for pm, k in ((1.0, None), (None, 1.0)):
        model = SudduthModel(n=0.0, intrinsic_viscosity=BIG, crowding_factor=k)
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            got = model.log_relative_viscosity(1 - 1e-15, pm)
        assert got == pytest.approx(BIG * (1 - 1e-15), rel=1e-14)


def test_no_numpy_warning_where_ln_eta_r_is_beyond_the_floats():
    # [eta] phi_m y = 1e300 * 0.6 * 1e15: inf, and "overflow encountered in multiply" leaked
    model = SudduthModel(n=2.0, intrinsic_viscosity=1e300)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert model.log_relative_viscosity(0.6 * (1 - 1e-15), 0.6) == math.inf
    with pytest.warns(ViscosityOverflowWarning):
        assert model.relative_viscosity(0.6 * (1 - 1e-15), 0.6) == math.inf


def test_ordinary_inputs_are_unchanged_bit_for_bit():
    # the plain [eta] phi_m y, [eta]/k y (the scaled product is taken only where the
    # coefficient underflowed; y is bounded only where the solver crossed 1/(1 - n))
    phi = np.linspace(0.0, 0.99 * 0.6, 501)
    for n in (0.0, 0.5, 1.0, 1.5, 2.0, 5.0):
        model = SudduthModel(n=n)
        s = -np.log1p(-phi / 0.6)
        dense = phi / 0.6 >= 0.5
        s[dense] = -np.log((0.6 - phi[dense]) / 0.6)
        assert (model.log_relative_viscosity(phi, 0.6)
                == (2.5 * 0.6) * model.integral(s)).all(), n
