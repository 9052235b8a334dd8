"""The fitting APIs' audit: inadmissible trials, the unit-free at-bound flag, the covariance on
the determined parameters, the convergence checks and their warnings, the data checks, and
the flow-curve-fit study's per-curve failures and goodness of fit."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import solderpaste
from solderpaste.core.errors import ParameterError, SceneError
from solderpaste.core.fitting import (FitConvergenceWarning, FitFailedError, FitWarning,
                                      covariance, goodness)
from solderpaste.core.registry import get_registry
from solderpaste.rheology.fit import fit as curve_fit
from solderpaste.rheology.flow_curves import (CarreauCurve, CassonCurve, CrossCurve,
                                               HerschelBulkleyCurve)
from solderpaste.viscosity.fit import fit as visc_fit

REG = get_registry()
KD = REG.load_class("viscosity", "krieger-dougherty")
RATE = np.geomspace(0.1, 1000, 15)


def _quiet(f, *args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FitWarning)
        return f(*args, **kwargs)


def _thickening():
    truth = CarreauCurve(zero_shear_viscosity=1.0, infinite_shear_viscosity=10.0,
                         time_constant=1.0, power_law_index=0.5)
    noise = np.exp(np.random.default_rng(2).normal(0, 0.02, RATE.size))
    return truth.shear_stress(RATE) * noise


# -- 1. inadmissible trials -----------------------------------------------------------------------
@pytest.mark.parametrize("start", [{}, {"zero_shear_viscosity": 1.0,
                                        "infinite_shear_viscosity": 10.0,
                                        "power_law_index": 0.9}])
def test_carreau_fit_to_shear_thickening_data_steers_round_refused_trials(start):
    # the optimiser's trials with eta_0 < eta_inf and n > 1 were refused by the curve and
    # crashed the fit (ParameterError); they are now a large residual it steers away from
    ds = _quiet(curve_fit, CarreauCurve(), RATE, _thickening(), start=start)
    est = dict(zip(ds.parameter.values.tolist(), ds.estimate.values))
    assert ds.attrs["success"] == 1
    assert est["infinite_shear_viscosity"] == pytest.approx(10.0, rel=0.05)
    assert est["zero_shear_viscosity"] == pytest.approx(1.0, rel=0.05)


def test_inadmissible_start_is_reported_as_such():
    # every trial near an inadmissible start is refused: no solution, said so clearly
    start = {"zero_shear_viscosity": 1.0, "infinite_shear_viscosity": 10.0,
             "power_law_index": 1.5}
    with pytest.raises(FitFailedError, match="no admissible least-squares solution.*"
                                             "power_law_index = 1.5"):
        _quiet(curve_fit, CarreauCurve(), RATE, 2 * RATE ** 1.3, start=start)


def test_study_fits_carreau_and_casson_to_shear_thickening_data():
    ds = _quiet(solderpaste.run, {
        "study": "flow-curve-fit",
        "models": {"flow-curve": [{"name": "casson"}, {"name": "carreau"}]},
        "parameters": {"shear_rate": RATE.tolist(), "shear_stress": _thickening().tolist()}})
    assert float(ds["infinite_shear_viscosity"].sel(model="carreau")) == pytest.approx(
        10.0, rel=0.05)


def test_one_failing_fit_gives_nan_and_a_warning_not_a_lost_scene(monkeypatch):
    import solderpaste.rheology.fit as module

    real = module.fit

    def failing(curve, *args, **kwargs):
        if curve.name == "carreau":
            raise FitFailedError("fit: no admissible least-squares solution (test)")
        return real(curve, *args, **kwargs)

    monkeypatch.setattr(module, "fit", failing)
    sr = np.geomspace(0.1, 100, 10)
    with pytest.warns(FitConvergenceWarning, match="1 of 2 fits failed"):
        ds = solderpaste.run({
            "study": "flow-curve-fit",
            "models": {"flow-curve": [{"name": "casson"}, {"name": "carreau"}]},
            "parameters": {"shear_rate": sr.tolist(),
                           "shear_stress": CassonCurve().shear_stress(sr).tolist()}})
    assert math.isnan(float(ds["zero_shear_viscosity"].sel(model="carreau")))
    assert np.isnan(ds["fitted_shear_stress"].sel(model="carreau")).all()
    assert "no admissible" in str(ds["fit_message"].sel(model="carreau").values)
    assert float(ds["yield_stress"].sel(model="casson")) == pytest.approx(500.0, rel=1e-6)


# -- 2. at bound ----------------------------------------------------------------------------------
def test_at_bound_flag_does_not_depend_on_units():
    # a draw whose tau0 ended at 1.04e-8 Pa was unflagged in Pa and flagged in kPa
    rate = np.geomspace(0.1, 100, 12)
    rng = np.random.default_rng(0)
    for _ in range(12):
        y = 500 * rate ** 0.4 * np.exp(rng.normal(0, 0.02, rate.size))
        pa = _quiet(curve_fit, HerschelBulkleyCurve(), rate, y)
        kpa = _quiet(curve_fit, HerschelBulkleyCurve(yield_stress=0.5, consistency=0.5),
                     rate, y / 1000)
        assert pa.at_bound.values[0] == kpa.at_bound.values[0]
        if pa.estimate.values[0] < 0.5:  # no yield stress to speak of: flagged
            assert pa.at_bound.values[0] == 1


def test_yield_stress_of_a_paste_without_one_is_flagged():
    rate = np.geomspace(0.1, 100, 12)
    ds = _quiet(curve_fit, HerschelBulkleyCurve(), rate, 500 * rate ** 0.4)
    assert ds.at_bound.values.tolist() == [1, 0, 0]
    cas = _quiet(curve_fit, CassonCurve(), rate, 300.0 + 0 * rate + 20 * rate)
    assert cas.at_bound.values.tolist() == [0, 0]


def test_viscosity_fit_flags_an_estimate_on_its_bound():
    phi = np.linspace(0.05, 0.57, 14)
    mn = REG.load_class("viscosity", "modified-n")
    eta = mn(n=2.0).relative_viscosity(phi, 0.62) ** 1.2  # wants n > 2, the upper bound
    ds = _quiet(visc_fit, mn(), phi, eta, free=["n", "phi_m"])
    assert ds.estimate.values[0] == pytest.approx(2.0, abs=1e-12)
    assert ds.at_bound.values.tolist() == [1, 0]
    assert ds.at_bound.attrs["units"] == "1"


# -- 3. what may be fitted, and the covariance ----------------------------------------------------
def test_a_solver_tolerance_is_not_fittable():
    phi = np.linspace(0.05, 0.5, 8)
    eta = KD(intrinsic_viscosity=2.7).relative_viscosity(phi, 0.62)
    with pytest.raises(ParameterError, match="'rtol'.*numerical setting"):
        visc_fit(REG.load("viscosity", "sudduth"), phi, eta, free=["rtol", "phi_m"])


def test_only_the_solver_settings_of_the_built_in_models_are_unfittable():
    unfittable = {(kind, name, p.name) for kind in ("viscosity", "flow-curve")
                  for name in REG.names(kind)
                  for p in REG.load_class(kind, name).parameters if not p.fittable}
    assert unfittable == {("viscosity", "sudduth", "rtol")}


def test_phi_m_and_crowding_factor_are_not_fitted_together():
    phi = np.linspace(0.05, 0.5, 8)
    eta = KD(intrinsic_viscosity=2.7).relative_viscosity(phi, 0.62)
    with pytest.raises(ParameterError, match="does not depend on phi_m"):
        visc_fit("ball-richmond", phi, eta,
                 free=["intrinsic_viscosity", "crowding_factor", "phi_m"])


def test_covariance_is_nan_only_for_the_undetermined_parameter():
    phi = np.linspace(0.05, 0.5, 12)
    eta = KD(intrinsic_viscosity=2.7).relative_viscosity(phi, 0.62) * np.exp(
        np.random.default_rng(0).normal(0, 0.02, 12))
    sengun = REG.load("viscosity", "sengun")
    alone = visc_fit(sengun, phi, eta, free=["coefficient"], phi_m=0.62)
    with pytest.warns(FitWarning, match="do not determine fluidity_ratio"):
        both = visc_fit(sengun, phi, eta, free=["coefficient", "fluidity_ratio"], phi_m=0.62)
    se = both.standard_error.values
    assert math.isnan(se[1]) and np.isnan(both.covariance.values[1]).all()
    assert se[0] == pytest.approx(alone.standard_error.values[0], rel=0.1)


def test_covariance_of_a_deficient_jacobian_against_the_reduced_inverse():
    rng = np.random.default_rng(1)
    j = rng.normal(size=(10, 3))
    j[:, 1] = 0.0  # the residuals do not depend on the second parameter
    cov, undetermined = covariance(j, 2.0)
    assert undetermined.tolist() == [False, True, False]
    keep = j[:, [0, 2]]
    np.testing.assert_allclose(cov[np.ix_([0, 2], [0, 2])], 2.0 * np.linalg.inv(keep.T @ keep),
                               rtol=1e-12)
    assert np.isnan(cov[1]).all() and np.isnan(cov[:, 1]).all()
    j[:, 1] = 3.0 * j[:, 0]  # now only a combination of the first two is determined
    _, undetermined = covariance(j, 2.0)
    assert undetermined.tolist() == [True, True, False]


# -- 4. convergence ------------------------------------------------------------------------------
def test_a_stuck_fit_warns_and_is_not_a_success():
    phi = np.linspace(0.05, 0.61, 14)
    eta = KD(intrinsic_viscosity=2.7).relative_viscosity(phi, 0.62)
    thomas = REG.load_class("viscosity", "thomas")
    with pytest.warns(FitConvergenceWarning, match="not a least-squares solution"):
        ds = visc_fit(thomas(a2=0.0, b=0.0, c=0.0), phi, eta, free=["a2", "b", "c"])
    assert ds.attrs["success"] == 0 and ds.attrs["rms_log_residual"] > 1.0


def test_max_nfev_is_passed_and_its_exhaustion_warned():
    rate = np.geomspace(1, 300, 12)
    y = CassonCurve(yield_stress=300.0, infinite_shear_viscosity=20.0).shear_stress(rate)
    with pytest.warns(FitConvergenceWarning, match="did not converge"):
        ds = curve_fit(CassonCurve(yield_stress=1.0, infinite_shear_viscosity=1.0), rate, y,
                       max_nfev=2)
    assert ds.attrs["success"] == 0 and ds.attrs["nfev"] <= 3


def test_correlated_estimates_are_warned():
    rate = np.geomspace(1, 300, 12)
    truth = CrossCurve(zero_shear_viscosity=1e4, infinite_shear_viscosity=10.0,
                       time_constant=10.0, rate_exponent=0.8)
    y = truth.shear_stress(rate) * np.exp(np.random.default_rng(3).normal(0, 0.02, 12))
    with pytest.warns(FitWarning, match="zero_shear_viscosity and time_constant"):
        ds = curve_fit(CrossCurve(rate_exponent=0.8), rate, y,
                       free=["zero_shear_viscosity", "infinite_shear_viscosity",
                             "time_constant"])
    assert abs(float(ds.correlation.values[0, 2])) > 0.99


def test_identifiability_warnings_are_no_convergence_warnings():
    # the example scene's Cross fit (m = 1) converges with eta_0 and lambda correlated at
    # 0.993: warned of, but not as a fit that failed to converge
    from solderpaste.core.resistance import SeriesConvergenceWarning

    assert not issubclass(FitWarning, SeriesConvergenceWarning)
    assert issubclass(FitConvergenceWarning, SeriesConvergenceWarning)
    rate = np.geomspace(1, 300, 12)
    y = CrossCurve(zero_shear_viscosity=1e4, infinite_shear_viscosity=10.0, time_constant=10.0,
                   rate_exponent=0.8).shear_stress(rate)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        curve_fit(CrossCurve(rate_exponent=0.8), rate, y * np.exp(
            np.random.default_rng(3).normal(0, 0.02, 12)),
            free=["zero_shear_viscosity", "infinite_shear_viscosity", "time_constant"])
    assert [w.category for w in caught] == [FitWarning]


def test_a_good_fit_does_not_warn():
    rate = np.geomspace(0.1, 100, 12)
    y = CassonCurve(yield_stress=300.0, infinite_shear_viscosity=20.0).shear_stress(rate)
    with warnings.catch_warnings():
        warnings.simplefilter("error", FitWarning)
        ds = curve_fit(CassonCurve(), rate, y * np.exp(
            np.random.default_rng(4).normal(0, 0.02, 12)))
    assert ds.attrs["success"] == 1


# -- 5-8. data checks -----------------------------------------------------------------------------
def test_phi_above_one_is_blamed_before_phi_m():
    with pytest.raises(ParameterError, match=r"phi = 1\.2 .*at index 2.*cannot exceed 1"):
        visc_fit("krieger-dougherty", [0.1, 0.5, 1.2], [1.2, 2, 5],
                 free=["intrinsic_viscosity"], phi_m=0.64)


def test_flow_curve_shapes_are_compared_before_flattening():
    rate = np.geomspace(0.1, 100, 6)
    with pytest.raises(ParameterError, match=r"shape \(2, 3\).*shape \(3, 2\)"):
        curve_fit(CassonCurve(), rate.reshape(2, 3), CassonCurve().shear_stress(rate)
                  .reshape(3, 2))


def test_rate_zero_and_sign_inconsistent_points_are_refused():
    rate = np.geomspace(0.1, 100, 8)
    tau = CassonCurve().shear_stress(rate)
    with pytest.raises(ParameterError, match="shear_rate = 0.0 is not allowed.*tau\\(0\\) = 0"):
        curve_fit(CassonCurve(), np.r_[0.0, rate], np.r_[300.0, tau], residuals="absolute")
    with pytest.raises(ParameterError, match="sign of its shear rate"):
        curve_fit(CassonCurve(), np.r_[-1.0, rate], np.r_[600.0, tau], residuals="absolute")
    # a negative rate with its negative stress is a point of the curve
    ds = curve_fit(CassonCurve(), np.r_[-1.0, rate],
                   np.r_[-float(CassonCurve().shear_stress(1.0)), tau], residuals="absolute")
    assert ds.estimate.values[0] == pytest.approx(500.0, rel=1e-6)


def test_phi_m_checks_and_warnings():
    phi = np.linspace(0.05, 0.5, 8)
    eta = KD(intrinsic_viscosity=2.7).relative_viscosity(phi, 0.62)
    with pytest.raises(ParameterError, match="phi_m = True"):
        visc_fit(KD(), phi, eta, free=["intrinsic_viscosity"], phi_m=True)
    with pytest.warns(FitWarning, match="phi_m = 0.3 is ignored"):
        visc_fit("einstein", phi, eta, free=["intrinsic_viscosity"], phi_m=0.3)
    with pytest.warns(FitWarning, match="absolute viscosities"):
        visc_fit(KD(), phi, eta * 1e-3, free=["intrinsic_viscosity"], phi_m=0.62)


# -- 9. goodness of fit in the study --------------------------------------------------------------
def test_goodness_numbers():
    g = goodness(0.5, 10, 2)
    assert g["reduced_chi_square"] == 0.5 / 8
    assert g["aic"] == pytest.approx(10 * math.log(0.05) + 4, rel=1e-15)
    assert g["bic"] == pytest.approx(10 * math.log(0.05) + 2 * math.log(10), rel=1e-15)


def test_study_records_correlation_dof_and_information_criteria():
    sr = np.geomspace(0.1, 100, 10)
    y = CassonCurve().shear_stress(sr) * np.exp(np.random.default_rng(5).normal(0, 0.02, 10))
    ds = _quiet(solderpaste.run, {
        "study": "flow-curve-fit",
        "models": {"flow-curve": [{"name": "casson"}, {"name": "herschel-bulkley"}]},
        "parameters": {"shear_rate": sr.tolist(), "shear_stress": y.tolist()}})
    direct = _quiet(curve_fit, CassonCurve(), sr, y)
    np.testing.assert_allclose(ds["correlation"].sel(model="casson").sel(
        parameter=["yield_stress", "infinite_shear_viscosity"],
        parameter2=["yield_stress", "infinite_shear_viscosity"]).values,
        direct.correlation.values, rtol=1e-12)
    assert ds["degrees_of_freedom"].values.tolist() == [8, 7]
    assert ds["n_observations"].values.tolist() == [10, 10]
    for var in ("correlation", "degrees_of_freedom", "reduced_chi_square", "aic", "bic"):
        assert ds[var].attrs["units"] == "1" and ds[var].attrs["long_name"]
    assert float(ds["aic"].sel(model="casson")) == pytest.approx(direct.attrs["aic"])
    assert "t with m - p" in ds["degrees_of_freedom"].attrs["description"].replace(
        "Student's t", "t")


def test_study_refuses_a_clash_with_its_new_variables():
    with pytest.raises(SceneError, match="clashes"):
        solderpaste.run({"study": "flow-curve-fit",
                         "models": {"flow-curve": [{"name": "casson", "free": ["aic"]}]},
                         "parameters": {"shear_rate": [1.0, 2.0, 3.0],
                                        "shear_stress": [1.0, 2.0, 3.0]}})
