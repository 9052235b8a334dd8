"""The hydrodynamics studies: labelled Datasets that survive an archive, and what they show."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

import solderpaste
from solderpaste import io
from solderpaste.core.errors import SceneError
from solderpaste.hydrodynamics import jeffrey_onishi as jo
from solderpaste.hydrodynamics import thesis, wall

SMALL = {
    "lubrication-accuracy": {"gap": [1e-3, 0.01, 0.1, 1.5], "size_ratio": [0.25, 1.0],
                             "reference_terms": 240, "repeats": 1},
    "resistance-work-precision": {"terms": [16, 32, 64], "size_ratio": [0.5, 1.0],
                                  "gap": [1e-3, 0.01, 0.1, 1.0], "reference_terms": 160,
                                  "repeats": 1},
    "force-ratio": {"size_ratio": [0.8, 0.9, 1.0], "gap_ratio": [0.05, 0.15]},
    "wall-resistance": {"gap_ratio": [0.01, 0.2, 0.3, 1.0]},
    "force-balance": {"gap_ratio": [1e-3, 0.01, 0.1]},
    "three-particle": {"mean_gap_ratio": [0.15], "offset_ratio": [-0.5, 0.0, 0.5]},
}


def run(study, **parameters):
    return solderpaste.run({"study": study, "parameters": {**SMALL[study], **parameters}})


@pytest.mark.parametrize("study", sorted(SMALL))
def test_dataset_round_trips_through_an_archive(study, tmp_path):
    extra = {"outputs": {"variables": [o.name for o in solderpaste.core.registry.get_registry()
                                       .load_class("study", study).outputs]}}
    ds = solderpaste.run({"study": study, "parameters": SMALL[study], **extra})
    group = io.save(ds, tmp_path / "hydro.nc")
    xr.testing.assert_identical(io.open_study(tmp_path / "hydro.nc", group), ds)
    for name, var in ds.variables.items():
        assert "long_name" in var.attrs, name


def test_lubrication_accuracy_is_the_models_against_the_exact_function():
    ds = run("lubrication-accuracy")
    assert ds["squeeze_relative_error"].dims == ("model", "gap", "size_ratio")
    thesis_model = thesis.ThesisAsymptote()
    got = ds["squeeze_relative_error"].sel(model="thesis (6.21), (6.23)", gap=0.1,
                                           size_ratio=1.0)
    exact = jo.X11A(0.1, 1.0, terms=240)  # the scene's reference_terms
    assert float(got) == pytest.approx(thesis_model.squeeze(0.1, 1.0) / exact - 1, rel=1e-9)
    assert float(got) == pytest.approx(-0.380, abs=1e-3)     # "about 40 % low"
    # each order of Jeffrey & Onishi's near-contact form helps at xi = 1e-3
    errors = [abs(float(ds["shear_relative_error"].sel(model=m, gap=1e-3, size_ratio=0.25)))
              for m in ("JO g1, g2", "JO g1, g2, A", "JO g1, g2, A, g3")]
    assert errors[0] > 10 * errors[1] > 10 * errors[2]
    # the thesis' across form is beyond its declared range at xi = 1.5 (epsilon >= 1) ...
    flags = ds["within_declared_range"].sel(model="thesis (6.21), (6.23)", size_ratio=1.0)
    assert flags.values.tolist() == [1, 1, 1, 0]
    # ... and the reference itself is converged far beyond the errors it measures
    assert float(ds["exact_relative_error_estimate"].max()) < 1e-5
    assert (ds["wall_time"] > 0).all()


def test_work_precision_error_falls_with_terms_and_the_estimate_covers_it():
    ds = solderpaste.run({
        "study": "resistance-work-precision", "parameters": SMALL["resistance-work-precision"],
        "outputs": {"variables": ["max_relative_error", "max_error_estimate", "wall_time",
                                  "setup_time"]}})
    error = ds["max_relative_error"]
    assert error.dims == ("function", "size_ratio", "terms")
    assert (error.isel(terms=-1) < error.isel(terms=0)).all()
    assert (ds["max_error_estimate"] >= 0.3 * error).all()
    assert ds["setup_time"].dims == ("function", "terms")
    assert float(ds["setup_time"].sel(function="X11A", terms=64)) > 0


def test_force_ratio_of_the_thesis_model_is_6_31_and_6_32():
    ds = run("force-ratio")
    thesis_ratio = ds["force_ratio_along"].sel(model="thesis (6.21), (6.25)", gap_ratio=0.15)
    np.testing.assert_allclose(thesis_ratio.values, thesis.force_ratio_along([0.8, 0.9, 1.0], 0.15),
                               rtol=1e-9)
    across = ds["force_ratio_across"].sel(model="thesis (6.21), (6.25)", gap_ratio=0.15)
    np.testing.assert_allclose(across.values, thesis.force_ratio_across([0.8, 0.9, 1.0], 0.15),
                               rtol=1e-9)
    # Figure 6.14's readings at alpha = 0.8 (0.64, 0.74), from the Dataset
    assert float(thesis_ratio.sel(size_ratio=0.8)) == pytest.approx(0.64, abs=0.015)
    assert float(across.sel(size_ratio=0.8)) == pytest.approx(0.74, abs=0.015)
    # dimensionless forces are (6.22), (6.26) for the equal pair
    equal = ds["force_along_equal"].sel(model="thesis (6.21), (6.25)", size_ratio=1.0)
    np.testing.assert_allclose(equal.values, 1.5 / np.array([0.05, 0.15]), rtol=1e-13)
    np.testing.assert_allclose(ds["partner_size_ratio"].values,
                               thesis.partner_size_ratio(np.array([0.8, 0.9, 1.0])))


def test_exact_resistance_keeps_the_trend_of_figure_6_14_but_weaker():
    ds = run("force-ratio", size_ratio=[0.6, 0.7, 0.8, 1.0])
    exact = ds["force_ratio_along"].sel(model="exact (Jeffrey & Onishi)", gap_ratio=0.15)
    asym = ds["force_ratio_along"].sel(model="thesis (6.21), (6.25)", gap_ratio=0.15)
    assert np.all(np.diff(exact.values) > 0)                 # still falls as alpha leaves 1
    assert np.all(exact.values[:-1] > asym.values[:-1])      # but less than the thesis says
    assert float(exact.sel(size_ratio=1.0)) == 1.0


def test_wall_resistance_shows_the_layer_effect_by_each_model():
    ds = run("wall-resistance")
    ratio = ds["squeegee_resistance_ratio"]
    assert float(ratio.sel(model="thesis (3.6)")) == pytest.approx(0.8239, abs=1e-4)
    assert float(ratio.sel(model="Goldman-Cox-Brenner, Brenner")) == pytest.approx(0.8809,
                                                                                  abs=1e-4)
    normal = ds["normal_resistance"].sel(model="Goldman-Cox-Brenner, Brenner")
    np.testing.assert_allclose(normal.values,
                               wall.normal_resistance_exact(np.array([0.01, 0.2, 0.3, 1.0])),
                               rtol=1e-14)
    assert float(normal.sel(gap_ratio=1.0)) == pytest.approx(2.1255, abs=1e-4)   # Brenner, h = 2a
    flags = ds["within_declared_range"].sel(model="Goldman-Cox-Brenner, Brenner")
    assert flags.values.tolist() == [1, 0, 0, 0]


def test_wall_resistance_refuses_a_model_without_a_wall_limit():
    with pytest.raises(SceneError, match="has no wall limit"):
        solderpaste.run({"study": "wall-resistance", "models": {"resistance": "jeffrey-onishi"},
                         "parameters": SMALL["wall-resistance"]})


def test_swept_model_parameters_are_refused_with_a_hint():
    with pytest.raises(SceneError, match="list the variants as separate models"):
        solderpaste.run({"study": "force-ratio", "parameters": SMALL["force-ratio"],
                         "models": {"resistance": {"name": "jeffrey-onishi",
                                                   "terms": [40, 80]}}})


def test_force_balance_regime_and_scales():
    ds = run("force-balance")
    assert float(ds["peclet_number"]) > 1e6 and float(ds["reynolds_number"]) < 1e-2
    assert ds.attrs["brownian_motion"].startswith("negligible")
    assert float(ds["negligible_gap"]) == pytest.approx(4.5 * 10e-9)
    ratio = ds["electrostatic_to_lubrication"].values
    assert np.all(np.diff(ratio) < 0)
    assert float(ds["lubrication_force_along"].isel(gap_ratio=0)) == pytest.approx(
        thesis.lubrication_force_along_equal(15e-6, 15e-9, 1e-4, 1.0))


def test_three_particle_force_is_least_when_evenly_spaced():
    ds = run("three-particle")
    values = ds["force_over_even"].sel(mean_gap_ratio=0.15).values
    assert values[1] == 1.0 and values[0] > 1 and values[2] == pytest.approx(values[0])


def test_the_doc_page_examples_run():
    import doctest
    from pathlib import Path

    page = Path(__file__).parents[1] / "docs" / "hydrodynamics.rst"
    result = doctest.testfile(str(page), module_relative=False,
                              optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0 and result.failed == 0
