"""Accuracy of every closed-form viscosity kernel against the thesis' formulas in mpmath.

Each formula is evaluated exactly as written in the thesis (section 6.1), at 50 significant
digits, on the very float inputs the model receives (``mpmath.mpf(float)`` is exact), over
``phi/phi_m`` from 1e-12 to 1 - 1e-12. The reference is then the correctly rounded value of
the formula at those inputs, so what is measured is the error of the kernel alone, not the
(unbounded, as phi -> phi_m) conditioning of the formula with respect to its inputs.
"""

from __future__ import annotations

import math

import mpmath
import numpy as np
import pytest

from solderpaste.viscosity import closed_form as cf
from solderpaste.viscosity.reference import CASES, M, modified_n_formula, sengun_formula
from solderpaste.viscosity.reference import relative_errors as _relative_errors

EPS = np.finfo(float).eps
PHI_MS = (0.524, 0.6, 0.637)
# log-spaced towards both ends of the domain, plus the points where kernels switch branch
# (u = 1/2 in log1m_ratio, u = 1/27 i.e. beta = 1/2, Sengun's former series/direct switch)
# and either side; Sengun's present switch, u = 0.512, is in SENGUN_RATIOS below.
_R = np.logspace(-12, math.log10(0.5), 40)
RATIOS = np.unique(np.concatenate([
    _R, 1.0 - _R,
    [1 / 27, 1 / 27 * (1 - 1e-15), 1 / 27 * (1 + 1e-15), 0.5 * (1 - 1e-15), 0.5 * (1 + 1e-15),
     0.01, 0.03, 0.05, 0.1, 0.2, 0.3, 0.4, 0.6, 0.7, 0.8, 0.9],
]))
TOL_LOG = 1e-13


def _errors(model, formula, phi_ms=PHI_MS, ratios=RATIOS, dps=50):
    return _relative_errors(model, formula, phi_ms=phi_ms, ratios=ratios, dps=dps)


# Errors observed (max over the grid, relative, ln eta_r): einstein, arrhenius, ball-richmond,
# mooney, krieger-dougherty, maron-pierce, chong, storms, thomas, power-series and modified-n
# (n near 1) 1e-16..3e-16; modified-n n=1.5 1e-15 and n=2 2e-15 (expm1 of x = -ln(1-u) near
# phi_m multiplies the error of x by a x ~ 28); sengun 5e-16 (series up to c = 0.8, the
# direct form above; see test_sengun_is_accurate_to_ulps_from_1e_300_to_phi_m). All under
# TOL_LOG = 1e-13.
@pytest.mark.parametrize("name", [n for n in CASES if n != "frankel-acrivos"])
def test_log_relative_viscosity_matches_thesis_formula_at_50_digits(name):
    model, formula = CASES[name]
    err_log, _, _ = _errors(model, formula)
    assert err_log.max() <= TOL_LOG, f"{name}: max relative error of ln eta_r {err_log.max():.3g}"


def test_frankel_acrivos_log_is_accurate_except_for_the_zero_crossing():
    # ln eta_r of (6.11) crosses zero at (phi/phi_m)^(1/3) = 1/(1 + C) = 8/17: there a
    # relative error of ln eta_r is unbounded for any float evaluation (eta_r itself is fine);
    # the bound is therefore on the error relative to max(|ln eta_r|, 1), i.e. absolute near 0.
    model, formula = CASES["frankel-acrivos"]
    ratios = np.concatenate([RATIOS, [(8 / 17) ** 3 * (1 + d) for d in (-1e-6, 1e-9, 1e-6)]])
    err_log, err_eta, size = _errors(model, formula, ratios=ratios)
    assert (err_log * size / np.maximum(size, 1.0)).max() <= TOL_LOG
    assert err_eta.max() <= TOL_LOG


# eta_r: models evaluated as a power (Krieger-Dougherty family, Chong, Storms), a sum
# (Einstein, Thomas, power series, Sengun) or a quotient (Frankel-Acrivos) are accurate to a
# few ulps. Models that are exponentials (Arrhenius, Mooney, modified-n) return exp of the
# accurate log: the relative error of eta_r is then |ln eta_r| times that of the log
# (d eta/eta = d ln eta), which is the condition number of exp and reaches 709 * eps near
# overflow; the bound is 1e-13 + 4 eps |ln eta_r|.
@pytest.mark.parametrize("name", list(CASES))
def test_relative_viscosity_matches_thesis_formula_where_finite(name):
    model, formula = CASES[name]
    _, err_eta, size = _errors(model, formula)
    exponential = name in ("arrhenius", "mooney") or name.startswith("modified-n")
    bound = TOL_LOG + (4 * EPS * size if exponential else 0.0)
    assert (err_eta <= bound).all(), f"{name}: worst eta_r error {err_eta.max():.3g}"


def test_ball_richmond_with_crowding_factor_is_accurate_as_k_phi_tends_to_1():
    # 1 - k phi is computed error-free (two-product); a rounded 1/k would lose all digits of
    # 1 - k phi at k phi = 1 - 1e-12 (|1/k - fl(1/k)| ~ 1e-17 against 1/k - phi ~ 6e-13).
    worst = 0.0
    for k in (1 / 0.6, 1 / 0.637, 1.9, 1.0):
        model = cf.BallRichmondModel(crowding_factor=k)
        phi = RATIOS / k
        phi = phi[phi < model.max_solid_fraction(None)]
        got = model.log_relative_viscosity(phi)
        with mpmath.workdps(50):
            for p, lg in zip(phi, got):
                exact = mpmath.log((1 - M(k) * M(p)) ** (-M(2.5) / M(k)))
                worst = max(worst, float(abs((M(lg) - exact) / exact)))
    assert worst <= TOL_LOG


def test_sengun_dilute_region_keeps_relative_accuracy():
    # beta -> 0: the bracket of (6.12) is ~beta^3/4 from two terms ~3 each; the direct form
    # would have no correct digit below beta ~ 1e-5. The series keeps ln eta_r to ulps.
    model = cf.SengunProbsteinModel()
    ratios = np.logspace(-36, -1.5, 30)
    # the formula itself cancels 36 digits at phi/phi_m = 1e-36 (beta^3 against 3): 80 digits
    err_log, _, size = _errors(model, sengun_formula, phi_ms=(0.524,), ratios=ratios, dps=80)
    assert size.min() < 1e-12  # really dilute: ln eta_r ~ (3 pi/32) (phi/phi_m)^(4/3)
    assert err_log.max() <= 1e-14


# phi/phi_m from 1e-300 to 1 - 1e-15, denser where the kernel switches (c = 1/3 was the old
# series/direct switch, c = 0.8 the present one) and where the direct form used to cancel.
SENGUN_RATIOS = np.unique(np.concatenate([
    np.logspace(-300, -2, 60), np.linspace(0.01, 0.99, 99), 1.0 - np.logspace(-15, -2, 25),
    np.linspace(1 / 27, 0.06, 24), [1 / 27 * (1 + 1e-15), 0.03766, 0.0377, 0.512 * (1 - 1e-15),
                                    0.512, 0.512 * (1 + 1e-15), 1 - 1e-15],
]))


@pytest.mark.parametrize("pm", [0.524, 0.637])
def test_sengun_is_accurate_to_ulps_from_1e_300_to_phi_m(pm):
    # Above c = (phi/phi_m)^(1/3) = 1/3 the direct form of the bracket cancelled up to
    # 200-fold (4.3e-14, 193 ulps, at phi/phi_m = 0.03766); now the series runs to c = 0.8
    # and the rounding of c is added back. Measured: under 3 ulps. The reference is
    # (6.12) itself, at enough digits for its own cancellation (~ -log10(phi/phi_m) digits in
    # the bracket) and for 1 + (eta_r - 1) to hold eta_r - 1 ~ (phi/phi_m)^(4/3).
    model = cf.SengunProbsteinModel()
    phi = pm * SENGUN_RATIOS
    phi = phi[phi < pm]
    got = model.log_relative_viscosity(phi, pm)         # long arrays: Horner's loop
    one = [model.log_relative_viscosity(p, pm) for p in phi[::3]]   # scalars: a dot product
    worst = 0.0
    for p, lg in [*zip(phi, got), *zip(phi[::3], one)]:
        with mpmath.workdps(40 + int(-4 / 3 * math.log10(p / pm))):
            exact = mpmath.log(sengun_formula(M(p), M(pm)))
            if exact < np.finfo(float).tiny:  # below the normal floats (phi/phi_m < 1e-230)
                assert abs(M(lg) - exact) <= 2 * M(2.0) ** -1074
            else:
                worst = max(worst, float(abs(M(lg) / exact - 1)))
    assert worst <= 4 * EPS, worst / EPS


def test_sengun_cube_root_defect_restores_the_digits_of_c():
    # c = cbrt(fl(phi/phi_m)) is off by up to an ulp, which the series' condition number (4
    # to 9) would multiply; c (1 + delta) is (phi/phi_m)^(1/3) to ~1e-32, down to phi/phi_m
    # = 1e-307 (the residual is taken on values scaled by powers of two; below, phi/phi_m is
    # a subnormal of few digits, and ln eta_r ~ (phi/phi_m)^(4/3) is 0 in floats anyway).
    rng = np.random.default_rng(7)
    phi = np.concatenate([10.0 ** rng.uniform(-307, -0.3, 200), [1e-307, 0.3]])
    for pm in (0.524, 0.637, 1.0):
        c = np.cbrt(phi / pm)
        delta = cf._cube_root_defect(phi, pm, c)
        with mpmath.workdps(60):
            for p, ci, d in zip(phi, c, delta):
                exact = mpmath.cbrt(M(p) / M(pm))
                assert abs((M(ci) + M(ci) * M(d)) / exact - 1) < mpmath.mpf(10) ** -30
                assert abs(M(ci) / exact - 1) < 2 * EPS
    assert cf._cube_root_defect(np.array([0.0]), 0.6, np.array([0.0])).tolist() == [0.0]


def test_sengun_bracket_series_matches_its_closed_form():
    # B(beta) = sum_{k>=3} (-1)^(k+1) (1/2 - 3/(k(k+1))) beta^k, the Maclaurin series of the
    # bracket of (6.12), and in c = beta/(1 + beta) the kernel's sum_{k>=3} (k-2)/(k+1) c^k.
    with mpmath.workdps(60):
        _check_bracket_series()


def _check_bracket_series():
    for beta in (mpmath.mpf("0.001"), mpmath.mpf("0.1"), mpmath.mpf("0.49")):
        bracket = (3 + 4.5 * beta + beta**2) / (beta + 1) - 3 * (1 + 1 / beta) * mpmath.log1p(beta)
        in_beta = mpmath.nsum(lambda k: (-1) ** (k + 1) * (mpmath.mpf(1) / 2 - 3 / (k * (k + 1)))
                              * beta**k, [3, mpmath.inf])
        c = beta / (1 + beta)
        in_c = mpmath.nsum(lambda k: (k - 2) / (k + 1) * c**k, [3, mpmath.inf])
        assert abs(in_beta / bracket - 1) < mpmath.mpf(10) ** -40
        assert abs(in_c / bracket - 1) < mpmath.mpf(10) ** -40
        got = float(cf._sengun_bracket_series(np.array([float(c)]))[0]) * float(c) ** 3
        assert abs(got / float(bracket) - 1) < 4 * EPS
