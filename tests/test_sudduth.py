"""Sudduth's differential form (6.10), integrated numerically, against its closed forms."""

from __future__ import annotations

import sys
import warnings

import mpmath
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from solderpaste.core.errors import ParameterError
from solderpaste.core.viscosity import log1m_ratio
from solderpaste.viscosity import closed_form as cf
from solderpaste.viscosity.sudduth import SudduthModel

PHI_M = (0.524, 0.6, 0.637)
# phi/phi_m from 1e-12 to 1 - 1e-9, log-spaced towards both ends
RATIOS = np.concatenate([np.logspace(-12, np.log10(0.5), 25),
                         1.0 - np.logspace(np.log10(0.5), -9, 25)])

CLOSED = {  # n: the closed form (6.10) integrates to, with k = 1/phi_m and [eta] = 2.5
    0.0: cf.ArrheniusModel(),           # (6.7): exp([eta] phi), whatever k
    1.0: cf.KriegerDoughertyModel(),    # (6.4)
    1.5: cf.ModifiedNModel(n=1.5),      # (6.14) / (6.17)
    2.0: cf.MooneyModel(),              # (6.3)
}


def _max_rel_error(model, reference, phi_ms=PHI_M):
    phi = np.outer(RATIOS, phi_ms)
    pm = np.asarray(phi_ms)
    got = model.log_relative_viscosity(phi, pm)
    want = reference.log_relative_viscosity(phi, pm if reference.uses_max_packing else None)
    return np.max(np.abs(got / want - 1.0))


# s = -ln(1 - phi/phi_m) at 230 phi/phi_m from 1e-12 to 1 - 1e-13 (s up to 29.9)
S_230 = -log1m_ratio(0.6 * np.concatenate([np.logspace(-12, np.log10(0.5), 115),
                                           1.0 - np.logspace(np.log10(0.5), -13, 115)]), 0.6)


def _integral_error(model, s=S_230):
    """Max relative error of ``model.integral(s)`` against ``expm1((n-1) s)/(n-1)`` in mpmath
    (50 digits), at the very float ``s``."""
    rate = mpmath.mpf(model.n) - 1
    with mpmath.workdps(50):
        exact = np.array([float(mpmath.expm1(rate * x) / rate) if rate else x
                          for x in map(mpmath.mpf, s)])
    return np.max(np.abs(model.integral(s) / exact - 1.0))


@pytest.mark.parametrize("n", sorted(CLOSED))
def test_meets_its_closed_form(n):
    # DOP853 (at rtol/3): observed 0.06 rtol at n = 1.5 and 2, 0.03 at n = 0, exact at n = 1
    model = SudduthModel(n=n)
    assert _max_rel_error(model, CLOSED[n]) <= model.rtol


@pytest.mark.parametrize("method", ["RK45", "LSODA", "Radau"])
def test_every_method_meets_the_closed_form(method):
    model = SudduthModel(n=1.5, rtol=1e-8, method=method)
    assert _max_rel_error(model, CLOSED[1.5], phi_ms=(0.6,)) <= model.rtol


@pytest.mark.parametrize(("method", "n", "rtol"), [
    # the worst cases of solve_ivp given rtol itself (audit of 230 phi up to 1 - 1e-13):
    ("RK45", 1.5, 1e-3),      # 21 rtol: its 4th-order interpolant between steps
    ("RK45", 5.0, 1e-4),      # 11 rtol
    ("RK45", 0.5, 1e-12),     # 4.6 rtol
    ("LSODA", 0.5, 1e-10),    # 2.7 rtol: error accumulated over its steps
    ("LSODA", 1.0, 1e-12),    # y = s, yet 4e-13 from LSODA's interpolant: hence rtol >= 1e-12
    ("DOP853", 2.0, 1e-2),    # 1.8 rtol
    ("DOP853", 5.0, 1e-13),   # 0.34 rtol, rounding: DOP853 meets rtol down to 1e-13
])
def test_error_stays_below_rtol_for_every_method(method, n, rtol):
    assert _integral_error(SudduthModel(n=n, rtol=rtol, method=method)) <= rtol


@pytest.mark.parametrize("method", ["RK45", "LSODA"])
def test_rk45_and_lsoda_refuse_rtol_they_cannot_meet(method):
    with pytest.raises(ParameterError, match=rf"'rtol' = 5e-13 is not allowed with method = "
                                             rf"'{method}'.*rtol >= 1e-12.*'DOP853'"):
        SudduthModel(rtol=5e-13, method=method)
    assert SudduthModel(rtol=1e-12, method=method).rtol == 1e-12
    assert SudduthModel(rtol=1e-13, method="DOP853").rtol == 1e-13


def test_radau_warns_before_an_integration_of_many_steps():
    # about 0.4 (n - 1) s_max rtol^(-1/4) = 0.4 * 4 * 29.9 * 1e3 = 48 000 steps, ~20 s: the
    # warning comes before the first step (made an error here, so none is taken).
    model = SudduthModel(n=5.0, rtol=1e-12, method="Radau")
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        with pytest.raises(RuntimeWarning, match=r"'Radau' at rtol = 1e-12 and n = 5.0 takes "
                                                 r"about 4\.\d+e\+04 steps.*'DOP853'"):
            model.integral(S_230)
        model.replace(method="DOP853").integral(S_230)            # no warning
        SudduthModel(n=1.5, rtol=1e-6, method="Radau").integral(S_230)


def test_error_decreases_with_rtol():
    errors = [_max_rel_error(SudduthModel(n=1.5, rtol=rtol), CLOSED[1.5], phi_ms=(0.6,))
              for rtol in (1e-4, 1e-6, 1e-8, 1e-10, 1e-12)]
    assert all(b < a for a, b in zip(errors, errors[1:])), errors
    assert errors[-1] < 1e-11


def test_crowding_factor_replaces_phi_m():
    k = 1 / 0.6
    model = SudduthModel(n=1.5, crowding_factor=k)
    phi = 0.6 * RATIOS
    phi = phi[phi < model.max_solid_fraction(None)]
    got = model.log_relative_viscosity(phi)           # phi_m not needed
    want = cf.ModifiedNModel(n=1.5).log_relative_viscosity(phi, 0.6)
    np.testing.assert_allclose(got, want, rtol=1e-8)


def test_n_zero_is_arrhenius_for_any_crowding_factor():
    phi = np.linspace(0.0, 0.49, 11)
    for k in (1.0, 2.0):
        got = SudduthModel(n=0.0, crowding_factor=k).relative_viscosity(phi)
        np.testing.assert_allclose(got, np.exp(2.5 * phi), rtol=1e-9)


def test_integral_in_s_is_exact_for_n_one():
    s = np.array([0.0, 1e-300, 1e-12, 1.0, 30.0, 1.0])
    np.testing.assert_allclose(SudduthModel(n=1.0).integral(s), s, rtol=1e-14, atol=0)


def test_refuses_parameters_outside_their_ranges():
    for bad in ({"n": -0.1}, {"n": 5.5}, {"rtol": 1e-15}, {"rtol": 0.1},
                {"method": "BDF"}, {"crowding_factor": 0.9}):
        (name, value), = bad.items()
        with pytest.raises(ParameterError, match=rf"'{name}' = {value!r}"):
            SudduthModel(**bad)


def test_domain_is_checked_by_the_base_class():
    with pytest.raises(ParameterError, match="phi = 0.6 is outside the domain"):
        SudduthModel().relative_viscosity([0.1, 0.6], 0.6)
    out = SudduthModel().relative_viscosity([0.1, 0.6, np.nan], 0.6, errors="nan")
    assert np.isfinite(out[0]) and np.isnan(out[1:]).all()


def test_scipy_is_imported_only_when_evaluated():
    import subprocess

    code = ("import sys; from solderpaste.viscosity.sudduth import SudduthModel; "
            "SudduthModel(); print('scipy' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


@settings(max_examples=25, deadline=None)
@given(n=st.floats(0.0, 5.0), pm=st.floats(0.05, 1.0),
       r=st.lists(st.floats(0.0, 1.0 - 1e-9), min_size=2, max_size=6))
def test_log_is_finite_nonnegative_and_monotone(n, pm, r):
    phi = np.sort(np.array(r)) * pm
    log = SudduthModel(n=n, rtol=1e-8).log_relative_viscosity(phi, pm)
    assert np.isfinite(log).all() and (log >= 0).all()
    assert (np.diff(log) >= -1e-7 * np.abs(log[1:])).all()
