"""The Jeffrey-Onishi series' convergence estimate is honest: at least the error it estimates.

The error is measured against the same series at 400 terms (the most the coefficients are
computed to); the 400-term sum differs from the exact bispherical solution for equal spheres by
1.5e-10 relative at ``xi = 1e-4`` (tests/test_jeffrey_onishi.py has that solution). The estimate
used before (the change over the last 3/8 of the terms) was up to 18 times too small here, so
a result that missed ``rtol`` gave no warning (audit three, D1).
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import solderpaste
from solderpaste.core.resistance import SeriesConvergenceWarning
from solderpaste.hydrodynamics import X11A
from solderpaste.hydrodynamics import jeffrey_onishi as jo

TERMS = [8, 10, 12, 14, 16, 20, 22, 24, 32, 36, 44, 48, 56, 64, 72, 96, 128, 144, 160, 200,
         240]
LAM = np.geomspace(0.01, 20.0, 23)[None, :]
XI = np.geomspace(1e-4, 10.0, 29)[:, None]


@pytest.mark.parametrize("function", jo.FUNCTIONS)
def test_estimate_is_at_least_the_error_against_400_terms(function):
    reference, _ = jo.resistance(function, XI, LAM, terms=400)
    worst = 0.0
    for terms in TERMS:
        value, estimate = jo.resistance(function, XI, LAM, terms=terms)
        error = np.abs(value - reference)
        resolved = error > 1e-14 * np.abs(reference)
        worst = max(worst, float(np.max(error[resolved] / estimate[resolved])))
    assert worst <= 0.85  # 0.80 at the worst point of a finer grid (terms 8..240 by 2)


@pytest.mark.parametrize("function", jo.FUNCTIONS)
def test_the_contact_constant_estimate_covers_its_error(function):
    lam = LAM.ravel()
    reference, _ = jo.contact_constant(function, lam, terms=400)
    for terms in (16, 32, 64, 128, 240):
        constant, estimate = jo.contact_constant(function, lam, terms=terms)
        assert np.all(np.abs(constant - reference) <= estimate)


@pytest.mark.parametrize("rtol", [1e-3, 1e-4, 1e-5])
def test_a_result_that_misses_rtol_always_warns(rtol):
    reference, _ = jo.resistance("Y11A", XI, LAM, terms=400)
    for terms in (16, 24, 32, 64):
        model = solderpaste.load("resistance", "jeffrey-onishi", terms=terms, rtol=rtol,
                                 unconverged="ignore")
        value = model.shear(XI, LAM)
        missed = np.abs(value / reference - 1.0) > rtol
        flagged = model.error_estimate(XI, LAM, which="shear") > rtol * np.abs(value)
        assert np.all(flagged[missed])


def test_the_audits_case_warns():
    # audit three D1: 16 terms at lam = 0.1 are 1.8e-4 off at 11 of 40 gaps, and the old
    # estimate (3.3e-5 at most) let them pass rtol = 1e-4 silently
    xi = np.geomspace(1e-4, 2, 40)
    reference, _ = jo.resistance("X11A", xi, 0.1, terms=400)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        value = X11A(xi, 0.1, terms=16, rtol=1e-4)
    assert np.sum(np.abs(value / reference - 1.0) > 1e-4) == 11
    assert any(issubclass(w.category, SeriesConvergenceWarning) for w in caught)


def test_the_default_converges_to_rtol_between_lam_002_and_13():
    # the honest estimate at the default 240 terms: below 1e-4 at every gap for this range
    xi = np.logspace(-6, 1, 57)[:, None]
    lam = np.array([0.02, 0.05, 0.3, 1.0, 3.0, 8.0, 13.0])[None, :]
    for function in jo.FUNCTIONS:
        value, estimate = jo.resistance(function, xi, lam)
        assert np.all(estimate <= 1e-4 * np.abs(value))


def test_work_precision_records_its_reference_and_the_references_own_error():
    ds = solderpaste.run({
        "study": "resistance-work-precision",
        "parameters": {"terms": [16, 64], "size_ratio": [0.1, 1.0],
                       "gap": [1e-4, 1e-3, 0.01, 0.1, 1.0], "repeats": 1},
        "outputs": {"variables": ["max_relative_error", "reference_error_estimate"]}})
    assert ds.attrs["reference_terms"] == 400 and "400 terms" in ds.attrs["reference"]
    own = ds["reference_error_estimate"]
    assert own.dims == ("function", "size_ratio")
    assert float(own.max()) < 3e-6               # 400 terms at lam = 0.1 and 1, xi >= 1e-4
    # every error measured here is resolved: above the reference's own error
    assert bool((ds["max_relative_error"] > 10 * own).all())
