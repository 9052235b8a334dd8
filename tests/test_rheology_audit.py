"""Defects found by a user audit of the rheology and viscosity families, each pinned down.

flow-curve-fit warning about (and recording) a fit that did not converge; viscosity-curves and
viscosity-ratio recording the phi_m each model used; oscillatory-shear with a purely viscous
reading (G' = 0); the fit-specific domain messages of viscosity.fit.fit; and Figure 6.2's
eleven models drawn in eleven distinct line styles.
"""

from __future__ import annotations

import json
import math
import tomllib
import warnings
from pathlib import Path

import matplotlib
import numpy as np
import pytest

import solderpaste
from solderpaste.core.errors import ParameterError, UndefinedStatisticWarning
from solderpaste.core.resistance import SeriesConvergenceWarning

matplotlib.use("Agg")

EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "scenes"
FLOW_CURVE_FIT = EXAMPLES / "rheology_flow_curve_fit.toml"


def _readings():
    """The example scene's illustrative readings (a Casson paste, tau_0 = 300 Pa)."""
    with FLOW_CURVE_FIT.open("rb") as f:
        p = tomllib.load(f)["parameters"]
    return p["shear_rate"], p["shear_stress"]


#: Cross with every parameter free (rate exponent too) on the example's readings: the yield
#: stress sends eta_0 and lambda off to infinity, and scipy stops at its 400 evaluations.
RUNAWAY_CROSS = {"name": "cross", "zero_shear_viscosity": 3e4,
                 "infinite_shear_viscosity": 20.0, "time_constant": 100.0}


@pytest.fixture(scope="module")
def runaway():
    rate, stress = _readings()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        ds = solderpaste.run({"study": "flow-curve-fit",
                              "models": {"flow-curve": ["casson", RUNAWAY_CROSS]},
                              "parameters": {"shear_rate": rate, "shear_stress": stress}})
    return ds, caught


# -- 1. flow-curve-fit: a fit that did not converge -------------------------------------------
def test_an_unconverged_flow_curve_fit_warns_naming_the_curve_and_the_optimiser_message(
        runaway):
    ds, caught = runaway
    said = [str(w.message) for w in caught if issubclass(w.category, SeriesConvergenceWarning)]
    assert len(said) == 1
    assert "1 of 2 fits did not converge" in said[0]
    assert "'cross'" in said[0]
    assert "The maximum number of function evaluations is exceeded" in said[0]
    assert "casson" not in said[0]   # the converged fit is not named


def test_the_optimiser_message_evaluations_and_at_bound_are_in_the_dataset(runaway):
    ds, _ = runaway
    assert ds["fit_success"].values.tolist() == [1, 0]
    assert "maximum number of function evaluations" in ds["fit_message"].sel(model="cross").item()
    assert "termination condition is satisfied" in ds["fit_message"].sel(model="casson").item()
    assert ds["fit_evaluations"].sel(model="cross").item() == 400   # scipy's 100 p, p = 4
    assert json.loads(ds["at_bound_parameters"].sel(model="cross").item()) == []


def test_at_bound_parameters_names_a_yield_stress_pressed_on_zero():
    from solderpaste.rheology.flow_curves import NewtonianCurve

    rate = np.geomspace(0.1, 100.0, 10)
    stress = NewtonianCurve(viscosity=20.0).shear_stress(rate)
    ds = solderpaste.run({"study": "flow-curve-fit", "models": {"flow-curve": ["casson"]},
                          "parameters": {"shear_rate": rate.tolist(),
                                         "shear_stress": stress.tolist()}})
    assert json.loads(ds["at_bound_parameters"].item()) == ["yield_stress"]


def test_the_model_label_does_not_present_starting_values_as_the_fitted_curve(runaway):
    ds, _ = runaway
    # the scene gives only starting values: the label is the curve's name
    assert list(ds["model"].values) == ["casson", "cross"]
    assert json.loads(ds["model_parameters"].sel(model="cross").item()) == {
        "infinite_shear_viscosity": 20.0, "time_constant": 100.0,
        "zero_shear_viscosity": 30000.0}
    assert "starting values" in ds["model_parameters"].attrs["long_name"]


def test_fixed_values_name_the_curve_and_start_values_only_tell_apart_twins():
    rate, stress = _readings()
    free = ["zero_shear_viscosity", "infinite_shear_viscosity", "time_constant"]
    twins = [{"name": "cross", "rate_exponent": 1.0, "free": free, "time_constant": t}
             for t in (100.0, 300.0)]
    ds = solderpaste.run({"study": "flow-curve-fit", "models": {"flow-curve": twins},
                          "parameters": {"shear_rate": rate, "shear_stress": stress}})
    assert list(ds["model"].values) == ["cross(rate_exponent=1) (start: time_constant=100)",
                                        "cross(rate_exponent=1) (start: time_constant=300)"]


def test_the_example_scene_fits_converge_without_a_warning():
    with warnings.catch_warnings():
        warnings.simplefilter("error", SeriesConvergenceWarning)
        ds = solderpaste.run(str(FLOW_CURVE_FIT))
    assert ds["fit_success"].values.tolist() == [1, 1, 1]
    cross = ds.sel(model="cross(rate_exponent=1)")
    # m = 1 held fixed: a finite optimum, with finite standard errors (measured: 8.9e4 Pa s,
    # 36 Pa s, 205 s in 9 evaluations)
    assert cross["zero_shear_viscosity"].item() == pytest.approx(8.86e4, rel=0.01)
    assert cross["time_constant"].item() == pytest.approx(205.0, rel=0.01)
    assert np.isfinite(cross["zero_shear_viscosity_standard_error"].item())
    assert cross["fit_evaluations"].item() < 50


def test_the_fit_figure_dashes_an_unconverged_curve_and_says_so(runaway):
    from solderpaste.plot.rheology import plot_flow_curve_fit

    ds, _ = runaway
    lines = {ln.get_label(): ln.get_linestyle() for ln in plot_flow_curve_fit(ds).axes[0].lines}
    # (the labels go on with the fitted values and the rms)
    casson = [style for label, style in lines.items() if label.startswith("casson fitted")]
    cross = [style for label, style in lines.items() if label.startswith("cross fitted")]
    assert casson == ["-"] and cross == ["--"]
    assert any(label.startswith("cross fitted (not converged)") for label in lines)


# -- 2. viscosity studies: each model's own phi_m ---------------------------------------------
OWN_PHI_M = {"study": "viscosity-curves",
             "models": {"viscosity": ["krieger-dougherty", {"name": "sengun", "phi_m": 0.524},
                                      "einstein"]},
             "parameters": {"phi": [0.3, 0.5], "phi_m": 0.6},
             "outputs": {"variables": ["relative_viscosity"]}}


def test_viscosity_curves_record_the_phi_m_each_model_used():
    ds = solderpaste.run(OWN_PHI_M)
    used = ds["model_phi_m"]
    assert used.dims == ("model",)
    assert used.sel(model="krieger-dougherty").item() == 0.6
    assert used.sel(model="sengun").item() == 0.524
    assert np.isnan(used.sel(model="einstein").item())     # Einstein takes no phi_m
    # and the values are those at 0.524 (the audit's 2.859, 63.96)
    sengun = solderpaste.load("viscosity", "sengun")
    np.testing.assert_allclose(ds["relative_viscosity"].sel(model="sengun").values,
                               sengun.relative_viscosity(np.array([0.3, 0.5]), 0.524),
                               rtol=1e-15)


def test_viscosity_curves_record_the_phi_m_taken_from_a_swept_packing_density():
    ds = solderpaste.run({"study": "viscosity-curves",
                          "models": {"viscosity": ["krieger-dougherty", "sengun"]},
                          "parameters": {"phi": [0.3], "packing_density": [0.6, 0.63]}})
    used = ds["model_phi_m"]
    assert used.dims == ("model", "packing_density")
    np.testing.assert_allclose(used.sel(model="krieger-dougherty").values, [0.6, 0.63])
    np.testing.assert_allclose(used.sel(model="sengun").values,
                               [0.6 / 1.145, 0.63 / 1.145], rtol=1e-15)


def test_viscosity_ratio_records_the_phi_m_of_each_model_and_powder():
    ds = solderpaste.run({"study": "viscosity-ratio", "models": {"viscosity": [
        "krieger-dougherty", "sengun",
        {"name": "sengun", "label": "sengun (thesis)", "phi_m": [0.524, 0.541, 0.550]}]}})
    used = ds["model_phi_m"]
    assert used.dims == ("model", "powder")
    np.testing.assert_allclose(used.sel(model="krieger-dougherty").values, [0.6, 0.62, 0.63])
    np.testing.assert_allclose(used.sel(model="sengun").values,
                               np.array([0.6, 0.62, 0.63]) / 1.145, rtol=1e-15)
    np.testing.assert_allclose(used.sel(model="sengun (thesis)").values, [0.524, 0.541, 0.55])


def test_the_curves_legend_gives_a_models_own_phi_m_where_it_differs():
    from solderpaste.plot.viscosity import plot_viscosity_curves

    labels = [ln.get_label() for ln in
              plot_viscosity_curves(solderpaste.run(OWN_PHI_M)).axes[0].lines]
    assert labels == ["krieger-dougherty", "sengun (phi_m=0.524)", "einstein"]


# -- 3. oscillatory-shear with a purely viscous reading ---------------------------------------
VISCOUS = {"study": "oscillatory-shear",
           "parameters": {"data": "scene", "frequency": [1.0, 2.0, 5.0],
                          "storage_modulus": [0.0, 10.0, 20.0],
                          "loss_modulus": [100.0, 150.0, 200.0]}}


def test_a_storage_modulus_of_zero_leaves_its_power_law_nan_with_a_warning():
    from solderpaste.rheology.oscillatory import power_law_fit

    with pytest.warns(UndefinedStatisticWarning,
                      match=r"needs G > 0 at every frequency.*storage_modulus of experiment "
                            r"'scene' is 0 at frequency = 1 Hz") as caught:
        ds = solderpaste.run(VISCOUS)
    assert len([w for w in caught if issubclass(w.category, UndefinedStatisticWarning)]) == 1
    for var in ("power_law_coefficient", "power_law_exponent",
                "power_law_coefficient_standard_error", "power_law_exponent_standard_error"):
        assert np.isnan(ds[var].sel(modulus="storage").item())
    loss = power_law_fit([1.0, 2.0, 5.0], [100.0, 150.0, 200.0])
    assert ds["power_law_exponent"].sel(modulus="loss").item() == loss.exponent
    assert ds["power_law_coefficient"].sel(modulus="loss").item() == loss.coefficient
    assert ds.attrs["power_law_residual_dof"] == 1
    # the rest of the study holds: G' = 0 is a phase shift of pi/2 (3.13)
    assert ds["phase_shift"].values[0, 0] == math.pi / 2


def test_power_law_fit_names_the_modulus_and_the_frequency_of_a_zero():
    from solderpaste.rheology.oscillatory import power_law_fit

    with pytest.raises(ParameterError, match=r"storage_modulus \[Pa\] = 0\.0 at frequency = "
                                             r"1\.0 Hz .*needs every G > 0"):
        power_law_fit([1.0, 2.0, 5.0], [0.0, 10.0, 20.0], name="storage_modulus")


def test_the_moduli_figure_draws_a_purely_viscous_reading():
    from solderpaste.plot.rheology import plot_oscillatory_moduli

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UndefinedStatisticWarning)
        ds = solderpaste.run(VISCOUS)
    assert len(plot_oscillatory_moduli(ds).axes[0].lines) == 4   # G', G'' and two fits


# -- 4. viscosity.fit.fit: messages that fit fit() --------------------------------------------
@pytest.mark.parametrize("model, phi, eta, free, phi_m, match", [
    ("krieger-dougherty", [-0.1, 0.1, 0.2, 0.3], [0.9, 1.3, 1.7, 2.8], ["intrinsic_viscosity"],
     0.6, r"^fit: phi = -0\.1 is not allowed \(1 of 4 points\).*'krieger-dougherty', 0 <= phi"
          r": a solid fraction cannot be negative"),
    ("frankel-acrivos", [0.0, 0.1, 0.3, 0.5], [1.0, 1.2, 2.0, 9.0], ["coefficient"], 0.6,
     r"^fit: phi = 0\.0 is not allowed.*0 < phi: .*asymptote.*Leave the phi = 0 points out"),
    ("frankel-acrivos", [0.0, 0.1, 0.3, 0.5], [1.0, 1.2, 2.0, 9.0], ["coefficient", "phi_m"],
     None, r"^fit: phi = 0\.0 is not allowed.*0 < phi"),
    ("einstein", [0.1, 0.2, 1.5], [1.2, 1.5, 4.0], ["intrinsic_viscosity"], None,
     r"^fit: phi = 1\.5 is not allowed.*'einstein', phi <= 1: a solid fraction cannot exceed "
     r"1"),
])
def test_fit_refuses_solid_fractions_outside_the_domain_with_advice_fit_can_take(
        model, phi, eta, free, phi_m, match):
    from solderpaste.viscosity.fit import fit

    with pytest.raises(ParameterError, match=match) as err:
        fit(model, phi, eta, free=free, phi_m=phi_m)
    assert "errors=" not in str(err.value)   # fit() has no errors argument


def test_fit_refuses_data_beyond_a_fixed_crowding_limit_before_the_optimiser():
    from solderpaste.viscosity.fit import fit

    model = solderpaste.load("viscosity", "ball-richmond", crowding_factor=2.5)  # limit 0.4
    with pytest.raises(ParameterError, match=r"^fit: phi = 0\.45 is not allowed.*phi < 0\.4 .*"
                                             r"put 'crowding_factor' in free"):
        fit(model, [0.1, 0.2, 0.3, 0.45], [1.3, 1.6, 2.2, 3.5], free=["intrinsic_viscosity"])


def test_fit_says_when_a_model_has_nothing_it_can_adjust():
    from solderpaste.viscosity.fit import fit

    with pytest.raises(ParameterError, match=r"'power-series' has nothing fit\(\) can adjust.*"
                                             r"'coefficients' \(a list of numbers\)") as err:
        fit("power-series", [0.1, 0.2, 0.3], [1.2, 1.5, 2.0], free=["coefficients"])
    assert "can be ." not in str(err.value)


# -- 5. Figure 6.2: eleven models, eleven distinct lines ---------------------------------------
def test_figure_6_2_draws_every_model_in_a_line_style_of_its_own():
    from solderpaste.plot.viscosity import plot_viscosity_curves

    ds = solderpaste.run({**tomllib.loads((EXAMPLES / "figure_6_2.toml").read_text()),
                          "parameters": {"phi": [0.1, 0.3, 0.5], "phi_m": 0.6}})
    lines = plot_viscosity_curves(ds).axes[0].lines
    assert len(lines) == 11     # more than the 10 colours of the default cycle
    looks = [(matplotlib.colors.to_hex(ln.get_color()), ln.get_linestyle()) for ln in lines]
    assert len(set(looks)) == 11
    by_model = dict(zip([ln.get_label() for ln in lines], looks))
    assert by_model["einstein"][0] == by_model["thomas"][0]    # the colours wrap round...
    assert by_model["einstein"][1] != by_model["thomas"][1]    # ...and the style changes
