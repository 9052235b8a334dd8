"""The PairResistance interface and the thesis' model of section 6.2, (3.6), (3.7) and (4.1)."""

from __future__ import annotations

import math
import re
import subprocess
import sys
import warnings

import mpmath
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import solderpaste
from solderpaste.core.errors import ParameterError
from solderpaste.core.resistance import LubricationRangeWarning, PairResistance, scaled_gap
from solderpaste.hydrodynamics import jeffrey_onishi as jo
from solderpaste.hydrodynamics import thesis

MU, U, R = 0.8, 2e-4, 12e-6   # an illustrative vehicle viscosity [Pa s], speed [m/s], radius [m]


# -- the interface ---------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["thesis-asymptote", "jeffrey-onishi",
                                  "jeffrey-onishi-near-field", "sphere-wall"])
def test_every_resistance_model_loads_by_name(name):
    model = solderpaste.load("resistance", name)
    assert isinstance(model, PairResistance) and model.kind == "resistance"
    assert name in [e.name for e in solderpaste.registry("resistance")]


def test_listing_and_importing_the_family_stay_light():
    code = ("import sys, solderpaste, solderpaste.hydrodynamics; "
            "solderpaste.registry('resistance'); "
            "print('numpy' in sys.modules, 'solderpaste.hydrodynamics.jeffrey_onishi' in "
            "sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "False"]


def test_scaled_gap_of_a_pair_and_of_a_wall():
    assert scaled_gap(10e-6, 30e-6, 2e-6) == pytest.approx((0.1, 3.0))
    assert scaled_gap(10e-6, np.inf, 2e-6) == (pytest.approx(0.2), np.inf)
    xi, lam = scaled_gap(np.array([1e-6, 2e-6]), 2e-6, 1e-7)
    np.testing.assert_allclose(xi, [2e-7 / 3e-6, 2e-7 / 4e-6])
    with pytest.raises(ParameterError, match="radius_1 = inf"):
        scaled_gap(np.inf, 1e-6, 1e-7)


@pytest.mark.parametrize("bad", [0.0, -0.1, np.nan])
def test_non_positive_or_nan_gap_is_refused(bad):
    model = thesis.ThesisAsymptote()
    with pytest.raises(ParameterError, match="must be > 0"):
        model.squeeze(np.array([0.1, bad]), 1.0)
    assert np.isnan(model.squeeze(np.array([0.1, bad]), 1.0, errors="nan")[1])


def test_unknown_error_policy_is_refused():
    with pytest.raises(ParameterError, match="errors = 'ignore' is not allowed"):
        thesis.ThesisAsymptote().squeeze(0.1, 1.0, errors="ignore")


def test_gaps_below_the_stated_floor_raise_or_clamp():
    model = solderpaste.load("resistance", "jeffrey-onishi", min_gap=1e-5)
    with pytest.raises(ParameterError, match="below the model's floor min_gap = 1e-05"):
        model.squeeze(1e-7, 1.0)
    clamped = model.replace(below_min_gap="clamp")
    assert clamped.squeeze(1e-7, 1.0) == model.squeeze(1e-5, 1.0)
    assert clamped.shear(np.array([1e-9, 1e-3]), 1.0)[0] == model.shear(1e-5, 1.0)


def test_asymptote_beyond_its_declared_gap_warns_raises_or_gives_nan():
    model = thesis.ThesisAsymptote()
    # equal spheres: epsilon = delta/r_e = xi; at 1.5 the logarithm of (6.26) is negative
    with pytest.warns(LubricationRangeWarning, match=r"epsilon = delta/r_e \(6.24\) < 1"):
        value = model.squeeze(1.5, 1.0)
    assert value == pytest.approx(2 * 0.25 / (2 * 1.5))
    # ... but a force across of -ln(1.5)/6 is no resistance: refused, or NaN, even so.
    with pytest.warns(LubricationRangeWarning), \
            pytest.raises(ParameterError, match=r"xi = 1.5 \(lam = 1.0\) is not allowed; the "
                                                r"asymptote gives -0.06758 there"):
        model.shear(1.5, 1.0)
    with pytest.warns(LubricationRangeWarning):
        assert np.isnan(model.shear([0.5, 1.5], 1.0, errors="nan")).tolist() == [False, True]
    with pytest.raises(ParameterError, match="beyond the asymptote's range"):
        model.replace(beyond_max_gap="raise").shear(1.5, 1.0)
    assert np.isnan(model.replace(beyond_max_gap="nan").squeeze(1.5, 1.0))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        model.shear(0.5, 1.0)


def test_in_declared_range_flags_without_raising():
    model = thesis.ThesisAsymptote()
    flags = model.in_declared_range([0.5, 0.99, 1.0, 3.0], 1.0, which="shear")
    assert flags.tolist() == [True, True, False, False]
    assert solderpaste.load("resistance", "jeffrey-onishi").in_declared_range(
        [1e-3, 1e3], [1.0, 30.0]).tolist() == [True, False]


@pytest.mark.parametrize("argument, position", [("radius_1", 0), ("radius_2", 1), ("gap", 2),
                                                ("viscosity", 4)])
@pytest.mark.parametrize("bad", [0.0, -1e-6])
def test_dimensional_forces_refuse_non_positive_inputs(argument, position, bad):
    args = [R, R, 1e-6, U, MU]
    args[position] = bad
    with pytest.raises(ParameterError, match=f"{argument} = "):
        thesis.ThesisAsymptote().force_along(*args)


@pytest.mark.parametrize("name", ["jeffrey-onishi", "thesis-asymptote"])
@pytest.mark.parametrize("bad, what", [(np.inf, "positive and finite"), (0.0, "positive"),
                                       (-1e-6, "positive"), (np.nan, "positive")])
def test_a_refused_gap_is_told_what_it_must_be(name, bad, what):
    # inf is positive: "gap = inf ... it must be positive" contradicted itself.
    model = solderpaste.load("resistance", name)
    with pytest.raises(ParameterError, match=rf"gap = {bad!r} \[m\] is not allowed .*; it "
                                             rf"must be {what}\.$"):
        model.force_along(1e-5, 1e-5, bad, 1.0, 1.0)
    with pytest.raises(ParameterError, match=r"viscosity = inf .* must be positive and finite"):
        model.force_across(1e-5, 1e-5, 1e-6, 1.0, np.inf)
    # a wall's radius may be inf: its message keeps saying so
    with pytest.raises(ParameterError, match=r"radius_2 = -1.0 .* must be positive \(inf for"):
        model.force_along(1e-5, -1.0, 1e-6, 1.0, 1.0)


def test_dimensional_forces_are_vectorised_over_pairs():
    model = solderpaste.load("resistance", "jeffrey-onishi")
    rng = np.random.default_rng(4)
    a1, a2 = rng.uniform(10e-6, 20e-6, 50), rng.uniform(10e-6, 20e-6, 50)
    gap, speed = rng.uniform(1e-8, 4e-6, 50), rng.normal(0, 1e-3, 50)
    forces = model.force_along(a1, a2, gap, speed, MU)
    one = model.force_along(a1[7], a2[7], gap[7], speed[7], MU)
    assert forces.shape == (50,) and forces[7] == pytest.approx(one, rel=1e-14)
    # against the relative velocity: approach is resisted, separation pulled back
    assert np.all(np.sign(forces) == np.sign(speed))
    xi, lam = scaled_gap(a1, a2, gap)
    np.testing.assert_allclose(model.force_across(a1, a2, gap, speed, MU),
                               6 * np.pi * MU * a1 * speed * jo.Y11A(xi, lam), rtol=1e-13)


def test_dimensional_forces_keep_xarray_dimensions():
    xr = pytest.importorskip("xarray")
    gap = xr.DataArray([1e-7, 1e-6], dims="gap")
    radius_2 = xr.DataArray([R, 2 * R], dims="partner")
    out = thesis.ThesisAsymptote().force_along(R, radius_2, gap, U, MU)
    assert set(out.dims) == {"gap", "partner"} and out.attrs["units"] == "N"
    assert float(out.isel(gap=1, partner=0)) == pytest.approx(
        thesis.ThesisAsymptote().force_along(R, R, 1e-6, U, MU))


# -- the thesis' asymptote: (6.21)-(6.26) as X11A, Y11A ---------------------------------------
def test_squeeze_normalisation_is_a_quarter_over_xi_for_equal_spheres():
    # (6.22) F = 1.5 pi eta u r^2/delta is 6 pi eta a U X11A with X11A = 1/(4 xi), xi = delta/r
    model = thesis.ThesisAsymptote()
    assert model.squeeze(0.02, 1.0) == pytest.approx(1 / (4 * 0.02), rel=1e-15)
    f = model.force_along(R, R, 0.02 * R, U, MU)
    assert f == pytest.approx(1.5 * math.pi * MU * U * R**2 / (0.02 * R), rel=1e-14)
    assert f == pytest.approx(thesis.lubrication_force_along_equal(R, 0.02 * R, U, MU), rel=1e-14)


@pytest.mark.parametrize("lam", [0.2, 0.7, 1.0, 3.0])
def test_thesis_forms_are_jeffrey_onishis_leading_coefficients(lam):
    # (6.21) is JO's g1/xi; the coefficient of ln in (6.23) is JO's g2 of Y11A
    model = thesis.ThesisAsymptote()
    g1, _, _ = jo.lubrication_coefficients("X11A", lam)
    _, g2, _ = jo.lubrication_coefficients("Y11A", lam)
    assert model.squeeze(1e-3, lam) == pytest.approx(g1 / 1e-3, rel=1e-14)
    slope = model.shear(1e-4, lam) - model.shear(1e-3, lam)
    assert slope / np.log(10) == pytest.approx(g2, rel=1e-13)


@pytest.mark.parametrize("form", ["6.23", "6.25"])
def test_model_forces_equal_the_printed_unequal_formulas(form):
    model = thesis.ThesisAsymptote(across=form)
    r1, r2, gap = 10e-6, 17e-6, 0.4e-6
    assert model.force_along(r1, r2, gap, U, MU) == pytest.approx(
        thesis.lubrication_force_along(r1, r2, gap, U, MU), rel=1e-13)
    assert model.force_across(r1, r2, gap, U, MU) == pytest.approx(
        thesis.lubrication_force_across(r1, r2, gap, U, MU, form=form), rel=1e-13)
    # (6.23) with the bracket written out by hand
    bracket = 1 + 3 * (r1 - r2) ** 2 / (5 * (r1 + r2) ** 2) if form == "6.23" else 1
    expected = 2 * math.pi * MU * U * r1 * r2 / (r1 + r2) * bracket * -math.log(
        gap / thesis.equivalent_radius(r1, r2))
    assert model.force_across(r1, r2, gap, U, MU) == pytest.approx(expected, rel=1e-13)


def test_equal_sphere_forms_are_the_unequal_ones_at_equal_radii():
    for form in ("6.23", "6.25"):
        assert thesis.lubrication_force_across(R, R, 1e-6, U, MU, form=form) == pytest.approx(
            thesis.lubrication_force_across_equal(R, 1e-6, U, MU), rel=1e-14)   # (6.26)
    assert thesis.equivalent_radius(R, R) == pytest.approx(R)


def test_the_wall_limit_of_6_23_is_the_squeegee_resistance_3_6():
    model = thesis.ThesisAsymptote()
    for gap in (0.05 * R, 0.2 * R, 0.3 * R):
        expected = 16 / 5 * math.pi * MU * R * U * math.log(2 * R / gap)     # (3.6)
        assert model.force_across(R, np.inf, gap, U, MU) == pytest.approx(expected, rel=1e-14)
        assert thesis.wall_resistance(R, gap, U, MU) == pytest.approx(expected, rel=1e-14)
        assert thesis.lubrication_force_across(R, np.inf, gap, U, MU) == pytest.approx(expected,
                                                                                       rel=1e-14)


# -- Figure 6.14 and the equal-volume comparison -----------------------------------------------
# The thesis reads off its Figure 6.14 (epsilon = 0.15): f_par ~ 0.88, f_perp ~ 0.92 at
# alpha = 0.9, and f_par ~ 0.64, f_perp ~ 0.74 at alpha = 0.8 (6.2.2 B). Readings of a small
# printed figure to two decimals: the formulas (6.31), (6.32) give 0.869, 0.919, 0.637, 0.748,
# within 0.011 of every reading, so the tolerance is 0.015.
FIGURE_6_14 = [(0.9, 0.88, 0.92), (0.8, 0.64, 0.74)]


@pytest.mark.parametrize("alpha, f_par, f_perp", FIGURE_6_14)
def test_force_ratios_meet_the_readings_of_figure_6_14(alpha, f_par, f_perp):
    assert thesis.force_ratio_along(alpha, 0.15) == pytest.approx(f_par, abs=0.015)
    assert thesis.force_ratio_across(alpha, 0.15) == pytest.approx(f_perp, abs=0.015)


def test_the_printed_partner_radius_is_a_misprint():
    # with r2 = (2 - alpha^2)^(1/3) r, as 6.2.2 A prints it, f_par(0.9) would be 0.75, not 0.88
    alpha, eps = 0.9, 0.15
    beta = (2 - alpha**2) ** (1 / 3)
    delta = 2 + eps - alpha - beta
    printed = 4 * alpha**2 * beta**2 * eps / ((alpha + beta) ** 2 * delta)
    assert abs(printed - 0.88) > 0.1
    assert thesis.partner_size_ratio(alpha) ** 3 + alpha**3 == pytest.approx(2.0, rel=1e-15)


@pytest.mark.parametrize("alpha", [0.6, 0.8, 0.95])
def test_force_ratios_follow_from_the_dimensional_forces(alpha):
    # (6.31), (6.32) against the ratio of forces computed from radii and gaps (6.21)/(6.22),
    # (6.25)/(6.26): r1 = alpha r, r2 = beta r, same total volume and centre distance
    eps, r = 0.15, R
    beta = thesis.partner_size_ratio(alpha)
    r1, r2 = alpha * r, beta * r
    gap12 = 2 * r + eps * r - r1 - r2
    assert r1**3 + r2**3 == pytest.approx(2 * r**3, rel=1e-14)
    model = thesis.ThesisAsymptote(across="6.25")
    along = model.force_along(r1, r2, gap12, U, MU) / model.force_along(r, r, eps * r, U, MU)
    across = model.force_across(r1, r2, gap12, U, MU) / model.force_across(r, r, eps * r, U, MU)
    assert thesis.force_ratio_along(alpha, eps) == pytest.approx(along, rel=1e-9)
    assert thesis.force_ratio_across(alpha, eps) == pytest.approx(across, rel=1e-9)
    forces = thesis.dimensionless_forces(alpha, eps)
    assert forces["along_equal"] == pytest.approx(1.5 / eps)                       # (6.22)
    assert forces["along_unequal"] / forces["along_equal"] == pytest.approx(along, rel=1e-12)


def test_equal_radii_limit_of_the_comparison_against_mpmath():
    # Delta - epsilon = 2 - alpha - beta vanishes like 2(1 - alpha)^2 at alpha = 1; the
    # factored form keeps its relative accuracy where the subtraction would lose it all
    mpmath.mp.dps = 50
    for alpha in (1 - 1e-9, 1 - 1e-5, 0.999, 0.7, 1 + 1e-7):
        a = mpmath.mpf(alpha)
        exact = 2 - a - mpmath.cbrt(2 - a**3)
        got = thesis.equal_distance_gap_ratio(alpha, 1e-300) - 1e-300
        assert got == pytest.approx(float(exact), rel=1e-13)
    assert thesis.force_ratio_along(1.0, 0.15) == 1.0
    assert thesis.force_ratio_across(1.0, 0.15) == 1.0
    assert thesis.force_ratio_along(1 - 1e-9, 0.15) == pytest.approx(1.0, abs=1e-15)


def test_the_comparison_keeps_its_digits_as_alpha_tends_to_the_cube_root_of_2():
    # beta = (2 - alpha^3)^(1/3): a rounded alpha^3 leaves 2 - alpha^3 = 1e-12 with three
    # correct digits at alpha = 2^(1/3) - 1e-12 (Delta was off by 1.2e-9); it is taken
    # error-free. References: the formulas in mpmath on the same floats.
    top = math.nextafter(2 ** (1 / 3), 0.0)  # the largest float alpha allowed
    alphas = [2 ** (1 / 3) - d for d in np.logspace(-15, -3, 40)] + [top, 1.2599, 1.1, 0.9, 0.3]
    worst = 0.0
    with mpmath.workdps(60):
        for alpha in alphas:
            a = mpmath.mpf(alpha)
            beta = mpmath.cbrt(2 - a**3)
            delta = mpmath.mpf(0.15) + 2 - a - beta
            got_beta = thesis.partner_size_ratio(alpha)
            got_delta = thesis.equal_distance_gap_ratio(alpha, 0.15)
            worst = max(worst, float(abs(got_beta / beta - 1)), float(abs(got_delta / delta - 1)))
    assert worst <= 4 * np.finfo(float).eps   # measured 2.5 ulps
    # vectorised the same
    np.testing.assert_array_equal(thesis.partner_size_ratio(np.array(alphas)),
                                  [thesis.partner_size_ratio(a) for a in alphas])


def test_gap_ratio_of_one_or_more_is_outside_the_lubrication_range():
    with pytest.raises(ParameterError, match="outside the lubrication range epsilon < 1"):
        thesis.force_ratio_across(0.9, 1.0)
    with pytest.raises(ParameterError, match="epsilon < 1"):
        thesis.lubrication_force_across_equal(R, 1.2 * R, U, MU)
    with pytest.raises(ParameterError, match="alpha < 2"):
        thesis.partner_size_ratio(1.3)


# -- (3.7) and (4.1) --------------------------------------------------------------------------
def test_squeegee_resistance_is_the_sum_of_3_6_and_the_layer_gives_about_20_percent():
    radii = np.array([10e-6, 15e-6, 21e-6])
    total = thesis.squeegee_resistance(radii, 0.2 * radii, U, MU)
    assert total == pytest.approx(sum(thesis.wall_resistance(r, 0.2 * r, U, MU) for r in radii))
    # 3.1.3 B: gaps 0.2 r -> 0.3 r, "about 20 %" less: ln(6.67)/ln(10) = 0.824
    ratio = thesis.squeegee_resistance(radii, 0.3 * radii, U, MU) / total
    assert ratio == pytest.approx(math.log(2 / 0.3) / math.log(10), rel=1e-14)
    assert thesis.squeegee_resistance_ratio(0.3, 0.2) == pytest.approx(ratio, rel=1e-14)


def test_three_particle_forms_agree_and_the_even_spacing_is_least():
    h, dh = 0.15 * R, np.array([0.0, 0.3, -0.6, 0.9]) * 0.15 * R
    # (4.1) as a sum of logarithms against its product form, both printed
    summed = math.pi * MU * U * R * (np.log(1 + R / (h + dh)) + np.log(1 + R / (h - dh)))
    np.testing.assert_allclose(thesis.three_particle_force(R, h, dh, U, MU), summed, rtol=1e-13)
    with pytest.raises(ParameterError, match=r"\|offset\| < mean_gap"):
        thesis.three_particle_force(R, h, h, U, MU)


@settings(max_examples=50, deadline=None)
@given(h=st.floats(1e-3, 2.0), frac=st.floats(-0.999, 0.999))
def test_an_evenly_spaced_particle_feels_the_least_force(h, frac):
    even = thesis.three_particle_force(R, h * R, 0.0, U, MU)
    assert thesis.three_particle_force(R, h * R, frac * h * R, U, MU) >= even * (1 - 1e-15)


# -- other forces and the regime ----------------------------------------------------------------
def test_electrostatic_repulsion_against_mpmath_at_small_and_large_gaps():
    mpmath.mp.dps = 40
    nu, psi, debye = 20 * 8.8541878128e-12, 0.05, 10e-9
    f0 = 2 * mpmath.pi * mpmath.mpf(nu) * mpmath.mpf(psi) ** 2                    # (6.28)
    assert thesis.electrostatic_amplitude(nu, psi) == pytest.approx(float(f0), rel=1e-14)
    for gap in (1e-18, 1e-12, 1e-9, 3e-8, 4e-7):
        tau, eps = mpmath.mpf(R) / debye, mpmath.mpf(gap) / R
        exact = f0 * tau * mpmath.exp(-tau * eps) / (1 - mpmath.exp(-tau * eps))   # (6.27)
        got = thesis.electrostatic_repulsion(R, gap, debye, psi, nu)
        assert got == pytest.approx(float(exact), rel=1e-13)


def test_repulsion_is_negligible_beyond_a_few_debye_lengths():
    debye, nu, psi = 10e-9, 20 * 8.8541878128e-12, 0.05
    assert thesis.electrostatic_negligible_gap(debye) == pytest.approx(4.5 * debye)
    # the closed-form crossover against a root found numerically; at this slow relative speed
    # the repulsion is 60 times the lubrication force at contact
    from scipy.optimize import brentq

    slow = 1e-9

    def excess(gap):
        ratio = (thesis.electrostatic_repulsion(R, gap, debye, psi, nu)
                 / thesis.lubrication_force_along_equal(R, gap, slow, MU))
        return ratio - 0.01

    crossover = thesis.electrostatic_crossover_gap(R, debye, psi, nu, slow, MU, fraction=0.01)
    assert crossover == pytest.approx(brentq(excess, 1e-12, 1e-6, xtol=1e-18), rel=1e-9)
    # a repulsion weaker than the lubrication force at contact is never 'dominant'
    assert thesis.electrostatic_crossover_gap(R, debye, psi, nu, 1.0, MU) == 0.0


def test_stokes_drag_and_the_dimensionless_numbers_of_a_solder_paste():
    assert thesis.stokes_drag(R, U, MU) == pytest.approx(6 * math.pi * MU * U * R)
    # 25-75 um particles at room temperature (6.2.1 D): Pe >> 1, Re << 1
    regime = thesis.flow_regime(50e-6, 100.0, 1.0, 298.15, 1000.0)
    assert regime["peclet_number"] == pytest.approx(
        1.0 * (50e-6) ** 3 * 100.0 / (1.380649e-23 * 298.15), rel=1e-14)
    assert regime["reynolds_number"] == pytest.approx(1000 * 100 * (50e-6) ** 2 / 1.0)
    assert regime["brownian"] is False and regime["inertial"] is False
    # a 20 nm colloid in water at a low shear rate is Brownian
    assert thesis.flow_regime(20e-9, 1.0, 1e-3, 298.15, 1000.0)["brownian"] is True


@pytest.mark.parametrize("func, args", [
    (thesis.stokes_drag, (0.0, U, MU)), (thesis.stokes_drag, (R, U, -1.0)),
    (thesis.peclet_number, (50e-6, 100.0, 1.0, 0.0)),
    (thesis.reynolds_number, (50e-6, -1.0, 1.0, 1000.0)),
    (thesis.electrostatic_repulsion, (R, 0.0, 1e-8, 0.05, 1e-10)),
    (thesis.lubrication_force_along, (R, R, -1e-7, U, MU)),
    (thesis.equivalent_radius, (0.0, R)),
])
def test_non_positive_physical_inputs_are_refused(func, args):
    with pytest.raises(ParameterError, match="is not allowed"):
        func(*args)


@pytest.mark.parametrize("module", ["solderpaste.core.resistance", "solderpaste.hydrodynamics",
                                    "solderpaste.hydrodynamics.thesis",
                                    "solderpaste.hydrodynamics.jeffrey_onishi",
                                    "solderpaste.hydrodynamics.wall"])
def test_docstring_examples_run(module):
    import doctest
    import importlib

    result = doctest.testmod(importlib.import_module(module), optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0 and result.failed == 0


def test_regression_the_thesis_asymptote_cannot_be_declared_past_epsilon_1():
    # max_gap = 2 declared ln(1/epsilon) < 0 a resistance (the fuzzer drew it).
    with pytest.raises(ParameterError, match=r"'max_gap' = 2.0 is not allowed; it must be a finite real number in \(0, 1\]"):
        thesis.ThesisAsymptote(max_gap=2.0)


@pytest.mark.parametrize("name, params, xi", [
    ("sphere-wall", {}, 1e300),  # the near-wall parallel series, -367.5 there
    ("jeffrey-onishi-near-field", {"order": "logarithm", "max_gap": 3.0}, 2.0),
])
def test_regression_an_asymptote_that_is_no_longer_positive_is_refused(name, params, xi):
    model = solderpaste.load("resistance", name, **params)
    lam = np.inf if name == "sphere-wall" else 1.0
    which = "shear" if name == "sphere-wall" else "squeeze"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", LubricationRangeWarning)
        with pytest.raises(ParameterError, match=rf"xi = {re.escape(repr(xi))} .*not a positive resistance"):
            getattr(model, which)(xi, lam)
        assert np.isnan(getattr(model, which)(xi, lam, errors="nan"))
