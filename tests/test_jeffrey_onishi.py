"""The exact two-sphere resistance X11A, Y11A (Jeffrey & Onishi 1984) against independent values.

Independent references used here:
- the exact bispherical-coordinate solutions for two equal spheres: Stimson & Jeffery (1926)
  for spheres moving together along their line of centres (X11A + X12A) and Brenner (1961) for
  a sphere approaching a free surface, i.e. two spheres approaching each other (X11A - X12A);
- the method of reflections far away (Happel & Brenner 1965; Kim & Karrila 1991, ch. 8);
- lubrication theory's near-contact coefficients g1, g2 (JO (3.17), (4.16); the thesis' (6.21)
  and (6.23) are the same coefficients);
- the Lamb's-method tables of Wilson (2013), as tabulated by Townsend in his Stokesian-dynamics
  code (find_resistance_scalars/scalars_pairs_resistance_text_midfield.txt);
- the same recurrence in exact rational arithmetic, and mpmath for the removable singularity.
"""

from __future__ import annotations

import warnings

import mpmath
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import solderpaste
from solderpaste.core.errors import ParameterError
from solderpaste.core.resistance import SeriesConvergenceWarning
from solderpaste.hydrodynamics import X11A, Y11A
from solderpaste.hydrodynamics import jeffrey_onishi as jo


def bispherical_equal_spheres(xi):
    """``(X11A, X12A)`` of two equal spheres from the exact bispherical solutions.

    Stimson & Jeffery (1926) give ``X11A + X12A`` (same velocity), Brenner (1961, the free
    surface) ``X11A - X12A`` (opposite velocities); each term is written with
    ``E = exp(-(2n+1) alpha)`` so nothing overflows, ``cosh alpha = s/2 = 1 + xi/2``.
    """
    alpha = np.log1p(xi / 2 + np.sqrt(xi / 2 * (2 + xi / 2)))
    n = np.arange(1, int(40 / alpha) + 10, dtype=float)
    k = 2 * n + 1
    e = np.exp(-k * alpha)
    s1, s2 = np.sinh(alpha), np.sinh(2 * alpha)
    weight = n * (n + 1) / ((2 * n - 1) * (2 * n + 3))
    same = 1 - ((1 - e) ** 2 - k**2 * s1**2 * e) / ((1 - e**2) + k * s2 * e)
    apart = ((1 + e) ** 2 + k**2 * s1**2 * e) / ((1 - e**2) - k * s2 * e) - 1
    together = 4 / 3 * s1 * np.sum(weight * same)
    approach = 4 / 3 * s1 * np.sum(weight * apart)
    return (together + approach) / 2, (together - approach) / 2


# -- the recurrence ------------------------------------------------------------------------------
@pytest.mark.parametrize("function", jo.FUNCTIONS)
def test_vectorised_recurrence_equals_the_exact_rational_one(function):
    table = jo.coefficient_table(function, 160)
    for k in range(0, 15):
        exact = np.array([float(a) for a in jo.exact_coefficients(function, k)])
        np.testing.assert_allclose(2.0**k * table[k, :k + 1], exact, rtol=1e-13, atol=0)


@pytest.mark.parametrize("function", jo.FUNCTIONS)
def test_a_longer_table_starts_with_the_shorter_one_bit_for_bit(function):
    # coefficient_table serves a shorter request from a longer table it has kept, so a row must
    # not depend on how far the table goes, or results would depend on what ran before.
    short, long = jo._recurrence(function, 40), jo._recurrence(function, 203)
    assert np.array_equal(short, long[:41, :41])
    assert np.array_equal(jo.coefficient_table(function, 9), long[:10, :10])


def test_first_coefficients_are_jeffrey_and_onishis():
    # JO (3.15) and (4.12): f0 = 1, f1 = 3 lam, f2 = 9 lam for X; f1 = 3/2 lam, f2 = 9/4 lam for Y
    assert [str(a) for a in jo.exact_coefficients("X11A", 2)] == ["0", "9", "0"]
    assert [str(a) for a in jo.exact_coefficients("Y11A", 1)] == ["0", "3/2"]
    assert [str(a) for a in jo.exact_coefficients("Y11A", 2)] == ["0", "9/4", "0"]


@pytest.mark.parametrize("lam", [0.1, 0.25, 0.5, 2.0, 5.0])
@pytest.mark.parametrize("function", jo.FUNCTIONS)
def test_far_field_coefficients_tend_to_the_lubrication_coefficients(function, lam):
    # c_k -> g1 + 2 g2/k - 4 g3/(k(k+2)) for large k: the lubrication singularity g1/xi +
    # g2 ln(1/xi) + g3 xi ln(1/xi), whose g1, g2, g3 come from lubrication theory (JO (3.17),
    # (4.16)), not from the recurrence. This tests every coefficient P_{1,k-q,q}, not only
    # their sum at lam = 1.
    c = jo.series_coefficients(function, lam, 160)[:, 0]
    g1, g2, g3 = jo.lubrication_coefficients(function, lam)
    k = np.arange(140, 161, 2)
    log_term = 2 * g2 / k
    # g1 is the limit, and what is left is the logarithm's 2 g2/k to within 3 % ...
    np.testing.assert_allclose((c[k] - g1) / log_term, 1.0, atol=0.03)
    # ... and to within 0.5 % of it once the g3 term is taken off too
    remainder = c[k] - g1 - log_term + 4 * g3 / (k * (k + 2))
    assert np.max(np.abs(remainder / log_term)) < 5e-3


# -- independent exact values ---------------------------------------------------------------------
@pytest.mark.parametrize("xi", [1e-5, 1e-4, 1e-3, 0.01, 0.05, 0.1, 0.5, 2.0, 10.0])
def test_equal_spheres_match_the_exact_bispherical_solutions(xi):
    x11, _ = bispherical_equal_spheres(xi)
    assert X11A(xi, 1.0) == pytest.approx(x11, rel=2e-8)  # 240 terms (2.2e-7 with 160)


@pytest.mark.parametrize("lam", [0.008, 0.01, 0.02, 0.05, 1.0, 13.0, 16.0, 20.0])
def test_the_default_terms_converge_to_rtol_over_the_declared_size_ratios(lam):
    # 160 terms gave estimates up to 1.9e-4 at lam = 16 (a false alarm: the error was 4e-5),
    # so the default model warned inside its own range; 240 terms stayed below 8.6e-5 up to
    # lam = 20 by the old estimate, which was up to 18 times too small. By the honest one
    # (tests/test_resistance_error_estimate.py) 240 terms reach 1e-4 for about
    # 0.02 <= lam <= 14; the default terms = "auto" takes more beyond (up to 400: enough
    # down to lam = 0.0075), so it no longer warns anywhere in 0.008 <= lam <= 20.
    model = solderpaste.load("resistance", "jeffrey-onishi")
    xi = np.logspace(-6, 1, 57)
    with warnings.catch_warnings():
        warnings.simplefilter("error", SeriesConvergenceWarning)
        for which in ("squeeze", "shear"):
            value = getattr(model, which)(xi, lam)
            assert np.all(model.error_estimate(xi, lam, which=which) <= 1e-4 * value)


@pytest.mark.parametrize("lam", [0.01, 16.0, 20.0])
def test_beyond_that_240_terms_warn_and_400_terms_converge(lam):
    xi = np.logspace(-6, 1, 57)
    with pytest.warns(SeriesConvergenceWarning, match=r"raise terms \(up to 400\)"):
        solderpaste.load("resistance", "jeffrey-onishi", terms=240).shear(xi, lam)
    model = solderpaste.load("resistance", "jeffrey-onishi", terms=400)
    with warnings.catch_warnings():
        warnings.simplefilter("error", SeriesConvergenceWarning)
        for which in ("squeeze", "shear"):
            value = getattr(model, which)(xi, lam)
            assert np.all(model.error_estimate(xi, lam, which=which) <= 1e-4 * value)


def test_x12a_far_field_matches_the_bispherical_solutions():
    for xi in (0.3, 0.5, 2.0):
        _, x12 = bispherical_equal_spheres(xi)
        assert jo.far_field_x12a(xi, 1.0, terms=160) == pytest.approx(x12, rel=1e-9)


def test_equal_sphere_contact_constant_is_the_bispherical_one():
    # A11X(1) = lim X11A - 1/(4 xi) - (9/40) ln(1/xi) - g3 xi ln(1/xi), from the exact solution
    xi = 1e-5
    x11, _ = bispherical_equal_spheres(xi)
    g1, g2, g3 = jo.lubrication_coefficients("X11A", 1.0)
    expected = x11 - g1 / xi - g2 * np.log(1 / xi) - g3 * xi * np.log(1 / xi)
    constant, error = jo.contact_constant("X11A", 1.0)
    assert constant == pytest.approx(expected, abs=2e-5)
    assert error < 1e-4
    assert round(constant, 4) == 0.9954  # as Jeffrey & Onishi quote it


# Wilson's (2013) Lamb's-method values (s', lam, X11A, Y11A); lam = 10 is his X22A/lam, Y22A/lam
# of the lam = 0.1 rows. Their own accuracy is about 1e-6 at s' >= 2.5 (against the exact
# bispherical values at lam = 1), a few 1e-5 at lam = 10.
WILSON = [
    (2.5, 1.0, 1.72266492, 1.16486474), (3.0, 1.0, 1.36847902, 1.09210175),
    (2.5, 0.1, 1.10764080, 1.04612491), (3.0, 0.1, 1.07325253, 1.02744645),
    (2.5, 10.0, 1.32903121, 1.10656255), (3.0, 10.0, 1.14889423, 1.04674336),
]


@pytest.mark.parametrize("s, lam, x11a, y11a", WILSON)
def test_lamb_method_tables_of_wilson(s, lam, x11a, y11a):
    assert X11A(s - 2, lam) == pytest.approx(x11a, rel=3e-5)
    assert Y11A(s - 2, lam) == pytest.approx(y11a, rel=1e-5)


@pytest.mark.parametrize("lam", [0.3, 1.0, 3.0])
def test_far_field_is_the_method_of_reflections(lam):
    # X11A - 1 ~ (9/4) a1 a2/r^2 and Y11A - 1 ~ (9/16) a1 a2/r^2 (one Stokeslet reflected
    # off the other sphere); r = s (a1 + a2)/2 in units of a1
    xi = 1e3
    r = (2 + xi) * (1 + lam) / 2
    assert (X11A(xi, lam) - 1) * r**2 / lam == pytest.approx(9 / 4, rel=1e-3)
    assert (Y11A(xi, lam) - 1) * r**2 / lam == pytest.approx(9 / 16, rel=1e-3)


# -- limits and symmetries ---------------------------------------------------------------------
def test_stokes_limit_far_apart():
    assert X11A(np.inf, 0.5) == 1.0 and Y11A(np.inf, 0.5) == 1.0
    far = np.array([1e4, 1e6, 1e8])
    assert np.all(np.abs(X11A(far, 1.0) - 1) < 3e-8 * (1e4 / far) ** 2 * 10)
    assert np.all(np.diff(X11A(far, 1.0)) < 0) and np.all(Y11A(far, 1.0) >= 1)


def test_vanishing_partner_leaves_stokes_drag():
    # lam -> 0: sphere 2 disappears; the correction falls linearly with lam (f4 = -24 lam + ...)
    small = X11A(0.5, 1e-3) - 1, X11A(0.5, 1e-6) - 1
    assert small[1] / small[0] == pytest.approx(1e-3, rel=1e-2)
    assert X11A(0.5, 1e-12) == pytest.approx(1.0, abs=1e-11)
    # near contact a vanishing partner needs terms >> 1/lam: the series falls short by its g3
    # tail (about 1e-3) and the convergence check says so rather than returning it silently
    with pytest.warns(SeriesConvergenceWarning, match="lam = 1e-09"):
        close = Y11A(1e-3, 1e-9)
    assert close == pytest.approx(1.0, abs=2e-3)


@pytest.mark.parametrize("lam", [0.2, 0.5, 3.0])
def test_x12a_is_symmetric_under_inverting_the_size_ratio(lam):
    # reciprocity, X12A = X21A, with X21A(lam) = X12A(1/lam) (JO section 2)
    xi = np.array([0.3, 1.0, 3.0])
    np.testing.assert_allclose(jo.far_field_x12a(xi, lam), jo.far_field_x12a(xi, 1 / lam),
                               rtol=1e-12)


@pytest.mark.parametrize("lam", [0.25, 0.5, 2.0])
def test_lubrication_force_is_the_same_on_either_sphere(lam):
    # 6 pi mu a1 U X11A(xi, lam) against 6 pi mu a2 U X11A(xi, 1/lam): equal at leading order
    # in xi (Newton's third law for the gap's pressure), the O(1) Stokes parts differ
    ratio = X11A(1e-6, lam) / (lam * X11A(1e-6, 1 / lam))
    assert ratio == pytest.approx(1.0, rel=1e-4)
    assert abs(X11A(1e-3, lam) / (lam * X11A(1e-3, 1 / lam)) - 1) > abs(ratio - 1)
    # across, the logarithm's coefficient is the symmetric part: equal growth per decade of gap
    grow = Y11A(1e-6, lam) - Y11A(1e-4, lam)
    assert grow == pytest.approx(lam * (Y11A(1e-6, 1 / lam) - Y11A(1e-4, 1 / lam)), rel=1e-4)


def test_far_and_near_fields_agree_where_both_converge():
    # the plain series in 1/s converges down to xi ~ 0.1 with 200 terms, the near-contact form
    # is good to O(xi): they overlap to within a per cent there, and tell each other's error
    for lam in (0.25, 1.0):
        for function in jo.FUNCTIONS:
            far, tail = jo.far_field(function, 0.1, lam, terms=200)
            near = jo.near_field(function, 0.1, lam)
            assert tail / far < 1e-4
            assert far == pytest.approx(near, rel=1e-2)
            exact = jo.resistance(function, 0.1, lam)[0]
            assert abs(far - exact) <= 2 * tail
            # closer to contact the near field wins, further out the far field
            assert abs(jo.near_field(function, 0.01, lam) / jo.resistance(function, 0.01, lam)[0]
                       - 1) < abs(near / exact - 1)


@settings(max_examples=40, deadline=None)
@given(xi=st.floats(1e-4, 1e2), lam=st.floats(0.05, 10.0))
def test_resistance_is_at_least_stokes_and_squeeze_beats_shear(xi, lam):
    x, y = X11A(xi, lam), Y11A(xi, lam)
    assert 1.0 < y < x
    assert X11A(xi * 1.1, lam) < x and Y11A(xi * 1.1, lam) < y


# -- the claims of the issue, checked -------------------------------------------------------------
def test_leading_order_asymptotes_are_far_from_exact_at_paste_gaps():
    # equal spheres: 1/(4 xi) (the thesis' (6.22) in this normalisation) is several per cent
    # low at xi = 0.01 (-7.5 %) and about 40 % low at xi = 0.1 (-38 %) ...
    assert 1 / (4 * 0.01) / X11A(0.01, 1.0) - 1 == pytest.approx(-0.0752, abs=5e-4)
    assert 1 / (4 * 0.1) / X11A(0.1, 1.0) - 1 == pytest.approx(-0.380, abs=1e-3)
    # ... and ln(1/xi)/6 across, without its O(1) term, is about half even at xi = 0.001
    assert np.log(1e3) / 6 / Y11A(1e-3, 1.0) == pytest.approx(0.5356, abs=5e-4)


# -- numerics ----------------------------------------------------------------------------------
def test_removable_singularity_of_h_against_mpmath():
    mpmath.mp.dps = 40
    for x in (1e-15, 1e-8, 1e-3, 0.0999, 0.1, 0.5, 0.999999):
        xm = mpmath.mpf(x)
        exact = 1 + (1 - xm) * mpmath.log(1 - xm) / xm
        assert float(jo._h(np.array([x]))[0]) == pytest.approx(float(exact), rel=1e-14)


def test_geometry_keeps_the_one_over_xi_term_at_tiny_gaps():
    mpmath.mp.dps = 60
    for xi in (1e-14, 1e-9, 0.3, 50.0):
        x, ratio, log_1mx = jo._geometry(np.array([xi]))
        xm = mpmath.mpf(xi)
        xx = 4 / (2 + xm) ** 2
        assert float(ratio[0]) == pytest.approx(float(xx / (1 - xx)), rel=1e-14)
        assert float(log_1mx[0]) == pytest.approx(float(mpmath.log(1 - xx)), rel=1e-14)


def test_tiny_gaps_stay_finite_and_accurate():
    model = solderpaste.load("resistance", "jeffrey-onishi", min_gap=1e-300)
    value = model.squeeze(1e-300, 1.0)
    assert value == pytest.approx(0.25e300, rel=1e-12)
    assert np.isfinite(model.shear(1e-300, 1.0))


def test_error_estimate_is_conservative_for_equal_spheres():
    for terms in (40, 80, 160):
        model = solderpaste.load("resistance", "jeffrey-onishi", terms=terms,
                                 unconverged="ignore")
        for xi in (1e-4, 0.01, 0.1):
            actual = abs(model.squeeze(xi, 1.0) - bispherical_equal_spheres(xi)[0])
            assert actual <= model.error_estimate(xi, 1.0)


def test_too_few_terms_warn_or_raise_per_policy():
    model = solderpaste.load("resistance", "jeffrey-onishi", terms=16, rtol=1e-8)
    with pytest.warns(SeriesConvergenceWarning, match="has not converged"):
        model.squeeze(0.01, 1.0)
    strict = model.replace(unconverged="raise")
    with pytest.raises(ParameterError, match="raise terms"):
        strict.shear(0.01, 1.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        model.replace(unconverged="ignore").squeeze(0.01, 1.0)


def test_size_ratio_beyond_the_declared_range_is_refused():
    with pytest.raises(ParameterError, match=r"size ratio lam = a2/a1 = 25\.0 is outside"):
        X11A(0.1, 25.0)
    out = X11A(0.1, np.array([1.0, 25.0, 0.0]), errors="nan")
    assert np.isfinite(out[0]) and np.isnan(out[1:]).all()


def test_xarray_inputs_broadcast_by_name():
    xr = pytest.importorskip("xarray")
    xi = xr.DataArray([0.01, 0.1], dims="gap")
    lam = xr.DataArray([0.5, 1.0, 2.0], dims="size_ratio")
    out = X11A(xi, lam)
    assert out.dims == ("gap", "size_ratio") and out.attrs["units"] == "1"
    assert float(out.isel(size_ratio=1, gap=1)) == pytest.approx(X11A(0.1, 1.0))
