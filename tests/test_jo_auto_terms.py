"""``terms = "auto"`` of the Jeffrey-Onishi models: the terms chosen from the size ratio.

240 terms (the old default) reach ``rtol = 1e-4`` for about ``0.018 <= lam <= 14``; beyond it
the old default warned and asked for more terms. ``"auto"`` takes 240 there (the same values,
bit for bit) and up to 400 beyond, from a table of size-ratio bounds measured per tolerance
level (:data:`~solderpaste.hydrodynamics.jeffrey_onishi._AUTO_TERMS`); these tests check that
table against the convergence estimate itself.
"""

from __future__ import annotations

import json
import warnings

import numpy as np
import pytest
import xarray as xr

import solderpaste
from solderpaste import io
from solderpaste.core.errors import ParameterError
from solderpaste.core.resistance import SeriesConvergenceWarning
from solderpaste.hydrodynamics import X11A, Y11A
from solderpaste.hydrodynamics import jeffrey_onishi as jo

XI = np.geomspace(1e-8, 1e2, 121)[:, None]


@pytest.fixture(autouse=True, scope="module")
def _tables():
    for function in jo.FUNCTIONS:  # once (2 s each): every shorter table is a slice of it
        jo.coefficient_table(function, jo.MAX_TERMS)


def _worst(lam, terms):
    """The largest relative convergence estimate over ``XI`` and both functions, per lam."""
    lam = np.atleast_1d(np.asarray(lam, dtype=float))[None, :]
    worst = np.zeros(lam.shape[1])
    for function in jo.FUNCTIONS:
        value, error = jo.resistance(function, XI, lam, terms=terms)
        worst = np.maximum(worst, np.max(error / np.abs(value), axis=0))
    return worst


@pytest.mark.parametrize("level", sorted(jo._AUTO_TERMS))
def test_every_band_of_the_table_meets_its_tolerance(level):
    # each candidate at its own bounds and across its band (for 240 terms the band is the
    # common case: were it wider than measured, e.g. up to lam = 20, this fails)
    for count, low, high in jo._AUTO_TERMS[level]:
        lam = np.unique(np.concatenate([[low, high], np.geomspace(low, high, 9)]))
        assert np.all(_worst(lam, count) <= level), (level, count)
    # and no band is much narrower than its count reaches (each lies a grid step, 2.5 %,
    # inside the measured one): 15 % beyond a bound the count misses the level
    for count, low, high in jo._AUTO_TERMS[level]:
        outside = [x for x in (0.85 * low, 1.15 * high) if x <= 20.0]
        assert np.all(_worst(outside, count) > level), (level, count)


def test_auto_is_the_old_default_bit_for_bit_in_the_common_case():
    model = solderpaste.load("resistance", "jeffrey-onishi")
    assert model.terms == "auto"
    xi = np.geomspace(1e-6, 10.0, 57)[:, None]
    lam = np.geomspace(0.02, 13.0, 9)[None, :]
    for function, which in (("X11A", "squeeze"), ("Y11A", "shear")):
        old, old_error = jo.resistance(function, xi, lam, terms=240)
        assert np.array_equal(getattr(model, which)(xi, lam), old)
        assert np.array_equal(model.error_estimate(xi, lam, which=which), old_error)
    assert X11A(0.1, 1.0) == jo.resistance("X11A", 0.1, 1.0, terms=240)[0]


def test_beyond_it_auto_takes_more_terms_per_size_ratio_and_does_not_warn():
    lam = np.array([0.005, 0.01, 0.1, 1.0, 16.0, 20.0])
    assert jo.auto_terms(lam).tolist() == [400, 360, 240, 240, 280, 320]
    xi = np.geomspace(1e-6, 10.0, 29)
    grid_xi, grid_lam = np.meshgrid(xi, [0.01, 1.0, 16.0, 20.0], indexing="ij")
    with warnings.catch_warnings():
        warnings.simplefilter("error", SeriesConvergenceWarning)
        value = Y11A(grid_xi, grid_lam)  # one call, three counts of terms
    for j, count in enumerate(jo.auto_terms(grid_lam[0])):
        alone = jo.resistance("Y11A", xi, grid_lam[0, j], terms=int(count))[0]
        np.testing.assert_allclose(value[:, j], alone, rtol=1e-15)
    # at lam = 16 the old default's 240 terms are 2.1e-5 off the 400-term sum, auto's 280
    # terms 2.6e-6
    reference = jo.resistance("Y11A", xi, 16.0, terms=400)[0]
    assert np.max(np.abs(value[:, 2] / reference - 1)) < 5e-6
    assert np.max(np.abs(jo.resistance("Y11A", xi, 16.0, terms=240)[0] / reference - 1)) > 2e-5


def test_tighter_tolerances_take_more_terms():
    lam = np.array([0.05, 1.0, 5.0])
    assert jo.auto_terms(lam, 1e-3).tolist() == [240, 240, 240]
    assert jo.auto_terms(lam, 3e-5).tolist() == [400, 240, 320]   # the 1e-5 level
    assert jo.auto_terms(lam, 1e-6).tolist() == [400, 400, 400]
    model = solderpaste.load("resistance", "jeffrey-onishi", rtol=1e-5)
    with warnings.catch_warnings():
        warnings.simplefilter("error", SeriesConvergenceWarning)
        model.shear(np.geomspace(1e-6, 10.0, 29)[:, None], lam[None, :])


def test_below_lam_0_0075_even_400_terms_miss_rtol_and_it_says_so():
    with pytest.warns(SeriesConvergenceWarning, match=r"terms = 'auto' \(400 there, the most\)"
                      r".*no more terms"):
        Y11A(np.geomspace(1e-6, 10.0, 29), 0.005)
    with pytest.raises(ParameterError, match="raise rtol"):
        solderpaste.load("resistance", "jeffrey-onishi", unconverged="raise").shear(1e-3, 0.005)


@pytest.mark.parametrize("bad", ["automatic", 7, 401, 240.5, True, None, [240]])
def test_terms_is_an_integer_from_8_to_400_or_auto(bad):
    with pytest.raises(ParameterError, match=r"'terms' = .*integer in \[8, 400\], or 'auto'"):
        solderpaste.load("resistance", "jeffrey-onishi", terms=bad)
    with pytest.raises(ParameterError, match="or 'auto'"):
        solderpaste.load("resistance", "jeffrey-onishi-near-field", terms=bad)


def test_terms_given_as_auto_or_an_integer():
    for given, stored in (("auto", "auto"), (" AUTO ", "auto"), (240, 240), ("320", 320),
                          (96.0, 96)):
        assert solderpaste.load("resistance", "jeffrey-onishi", terms=given).terms == stored
    # an explicit count is used at every size ratio, as before
    model = solderpaste.load("resistance", "jeffrey-onishi", terms=240, unconverged="ignore")
    assert model.shear(0.01, 16.0) == jo.resistance("Y11A", 0.01, 16.0, terms=240)[0]


def test_the_near_field_form_takes_its_constant_with_auto_terms():
    model = solderpaste.load("resistance", "jeffrey-onishi-near-field")
    assert model.terms == "auto"
    lam = np.array([1.0, 16.0])
    got = model.shear(1e-3, lam)
    for j, count in enumerate((240, 280)):
        assert got[j] == jo.near_field("Y11A", 1e-3, lam[j], terms=count)
    # 240 terms left the constant A11Y 3.5e-3 off at lam = 16 (280: 6e-4)
    exact, _ = jo.contact_constant("Y11A", 16.0, terms=400)
    assert abs(jo.contact_constant("Y11A", 16.0, terms=240)[0] / exact - 1) > 3e-3
    assert abs(jo.contact_constant("Y11A", 16.0, terms=280)[0] / exact - 1) < 1e-3


def test_auto_is_recorded_as_a_string_and_survives_netcdf(tmp_path):
    model = solderpaste.load("resistance", "jeffrey-onishi")
    assert json.loads(model.to_attrs()["model_parameters"])["terms"] == "auto"
    ds = solderpaste.run({
        "study": "lubrication-accuracy",
        "models": {"resistance": [{"name": "jeffrey-onishi", "terms": "auto", "label": "auto"},
                                  {"name": "jeffrey-onishi", "terms": 240, "label": "240",
                                   "unconverged": "ignore"}]},
        "parameters": {"gap": [1e-3, 0.1], "size_ratio": [1.0, 16.0], "reference_terms": 400,
                       "repeats": 1}})
    group = io.save(ds, tmp_path / "auto.nc")
    back = io.open_study(tmp_path / "auto.nc", group)
    xr.testing.assert_identical(back, ds)
    recorded = [json.loads(p) for p in back["model_parameters"].values]
    assert [p["terms"] for p in recorded] == ["auto", 240]
    # auto is the 400-term reference to 2.6e-6 at lam = 16, where 240 terms are 2.1e-5 off
    errors = abs(back["shear_relative_error"].sel(size_ratio=16.0))
    assert float(errors.sel(model="auto").max()) < 5e-6
    assert float(errors.sel(model="240").max()) > 2e-5
