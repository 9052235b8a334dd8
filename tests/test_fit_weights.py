"""Weighted (sigma, absolute_sigma) and robust (loss, f_scale) least-squares fits."""

import warnings

import numpy as np
import pytest
from scipy.optimize import curve_fit

from solderpaste.core.errors import ParameterError
from solderpaste.core.registry import get_registry
from solderpaste.rheology.fit import fit
from solderpaste.rheology.flow_curves import CassonCurve
from solderpaste.viscosity.fit import fit as vfit

#: The default fits' results from the code before sigma and loss were added (same problems as
#: test_default_unchanged_bit_for_bit), saved then.
BEFORE = {
    "casson_log": {"est": [299.55713562846813, 19.890622233180046],
                   "se": [3.8228010773483283, 0.4181749654051552], "aic": -108.165943574215},
    "kd": {"est": [2.712920266287587, 0.6215583924423375],
           "se": [0.022300516548335522, 0.0018056773195561393], "aic": -95.32205885429101},
}
TRUTH = np.array([300.0, 20.0])
RATE = np.geomspace(0.01, 350.0, 16)
TAU = CassonCurve(yield_stress=300.0, infinite_shear_viscosity=20.0).shear_stress(RATE)


def _log_casson(x, t0, e):
    return np.log(CassonCurve(yield_stress=t0, infinite_shear_viscosity=e).shear_stress(x))


def _coverage(fitter, truth, draws):
    hits = np.zeros(truth.size)
    for y in draws:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            r = fitter(y)
        hits += np.abs(r.estimate.values - truth) < 1.96 * r.standard_error.values
    return hits / len(draws)


def test_casson_heteroscedastic_coverage_with_sigma():
    sig = np.where(RATE < 0.5, 0.10, 0.01)  # low-rate readings 10 %, the others 1 %
    rng = np.random.default_rng(5)
    draws = [TAU * np.exp(rng.normal(0.0, sig)) for _ in range(40)]
    cover = _coverage(lambda y: fit(CassonCurve(), RATE, y, sigma=sig, absolute_sigma=True),
                      TRUTH, draws)
    assert (cover >= 0.9).all(), cover
    plain = _coverage(lambda y: fit(CassonCurve(), RATE, y), TRUTH, draws)
    assert plain[0] < 0.85, plain  # unweighted: the audit's 0.76 for tau0


def test_krieger_dougherty_heteroscedastic_coverage_with_sigma():
    kd = get_registry().load_class("viscosity", "krieger-dougherty")
    phi = np.linspace(0.05, 0.58, 14)
    eta = kd(intrinsic_viscosity=2.7).relative_viscosity(phi, 0.62)
    sig = np.where(phi > 0.5, 0.15, 0.01)
    rng = np.random.default_rng(2)
    draws = [eta * np.exp(rng.normal(0.0, sig)) for _ in range(40)]
    truth = np.array([2.7, 0.62])
    free = ["intrinsic_viscosity", "phi_m"]
    cover = _coverage(lambda y: vfit(kd(), phi, y, free=free, sigma=sig, absolute_sigma=True),
                      truth, draws)
    assert (cover >= 0.9).all(), cover
    plain = _coverage(lambda y: vfit(kd(), phi, y, free=free), truth, draws)
    assert (plain < 0.85).all(), plain  # unweighted: the audit's 0.66 and 0.42


@pytest.mark.parametrize("absolute_sigma", [False, True])
def test_weighted_casson_matches_curve_fit(absolute_sigma):
    sig = np.where(RATE < 0.5, 0.10, 0.01)
    y = TAU * np.exp(np.random.default_rng(7).normal(0.0, sig))
    r = fit(CassonCurve(), RATE, y, sigma=sig, absolute_sigma=absolute_sigma)
    popt, pcov = curve_fit(_log_casson, RATE, np.log(y), p0=[500.0, 50.0], sigma=sig,
                           absolute_sigma=absolute_sigma, bounds=([0, 0], [np.inf, np.inf]),
                           ftol=1e-14, xtol=1e-14, gtol=1e-14)
    np.testing.assert_allclose(r.estimate.values, popt, rtol=1e-6)
    np.testing.assert_allclose(r.standard_error.values, np.sqrt(np.diag(pcov)), rtol=1e-6)
    chi2 = float(np.sum(((np.log(y) - _log_casson(RATE, *popt)) / sig) ** 2))
    assert r.attrs["reduced_chi_square"] == pytest.approx(chi2 / (RATE.size - 2), rel=1e-6)
    assert r.attrs["weighted"] == 1 and r.attrs["absolute_sigma"] == int(absolute_sigma)
    np.testing.assert_allclose(r.weighted_residual.values, r.residual.values / sig)


def test_weighted_absolute_residuals_match_curve_fit():
    sig = 0.02 * TAU + 1.0  # [Pa]
    y = TAU + np.random.default_rng(3).normal(0.0, sig)
    r = fit(CassonCurve(), RATE, y, residuals="absolute", sigma=sig, absolute_sigma=True)

    def tau(x, t0, e):
        return CassonCurve(yield_stress=t0, infinite_shear_viscosity=e).shear_stress(x)

    popt, pcov = curve_fit(tau, RATE, y, p0=[500.0, 50.0], sigma=sig, absolute_sigma=True,
                           bounds=([0, 0], [np.inf, np.inf]), ftol=1e-14, xtol=1e-14,
                           gtol=1e-14)
    np.testing.assert_allclose(r.estimate.values, popt, rtol=1e-6)
    np.testing.assert_allclose(r.standard_error.values, np.sqrt(np.diag(pcov)), rtol=1e-6)
    assert r.sigma.attrs["units"] == "Pa"


def test_weighted_viscosity_matches_curve_fit():
    kd = get_registry().load_class("viscosity", "krieger-dougherty")
    phi = np.linspace(0.05, 0.58, 14)
    sig = np.where(phi > 0.5, 0.15, 0.01)
    eta = kd(intrinsic_viscosity=2.7).relative_viscosity(phi, 0.62)
    y = eta * np.exp(np.random.default_rng(4).normal(0.0, sig))
    r = vfit(kd(), phi, y, free=["intrinsic_viscosity", "phi_m"], sigma=sig)

    def log_kd(x, k, pm):
        return kd(intrinsic_viscosity=k).log_relative_viscosity(x, pm)

    popt, pcov = curve_fit(log_kd, phi, np.log(y), p0=[2.5, 0.6], sigma=sig,
                           bounds=([0.0, np.nextafter(0.58, 1)], [np.inf, 1.0]),
                           ftol=1e-14, xtol=1e-14, gtol=1e-14)
    np.testing.assert_allclose(r.estimate.values, popt, rtol=1e-6)
    np.testing.assert_allclose(r.standard_error.values, np.sqrt(np.diag(pcov)), rtol=1e-6)


def test_outlier_recovered_with_soft_l1():
    y = TAU * np.exp(np.random.default_rng(9).normal(0.0, 0.01, RATE.size))
    y[3] *= 3.0
    plain = fit(CassonCurve(), RATE, y)
    assert abs(plain.estimate.values[0] - 300.0) > 30.0  # the audit's 347 Pa
    robust = fit(CassonCurve(), RATE, y, loss="soft_l1", f_scale=0.02)
    assert abs(robust.estimate.values[0] - 300.0) < 3.0
    assert robust.attrs["success"] == 1 and robust.attrs["loss"] == "soft_l1"
    assert "approximate" in robust.attrs["standard_error_method"]
    # with sigma the margin is in units of sigma
    weighted = fit(CassonCurve(), RATE, y, sigma=0.01, loss="soft_l1", f_scale=2.0,
                   absolute_sigma=True)
    assert abs(weighted.estimate.values[0] - 300.0) < 3.0
    assert (np.abs(weighted.estimate.values - TRUTH) < 3 * weighted.standard_error.values).all()


@pytest.mark.parametrize("sigma, words", [
    (0.0, "sigma = 0.0"), (-1.0, "sigma = -1.0"), (np.inf, "sigma = inf"),
    ([0.1, 0.2], "shape (2,)"), ("a", "sigma = 'a'"), (True, "sigma = True")])
def test_bad_sigma_refused(sigma, words):
    with pytest.raises(ParameterError, match=words.replace("(", r"\(").replace(")", r"\)")):
        fit(CassonCurve(), RATE, TAU, sigma=sigma)
    with pytest.raises(ParameterError, match="sigma"):
        vfit("krieger-dougherty", [0.1, 0.2, 0.3], [1.3, 1.8, 2.5], free=["phi_m"],
             sigma=sigma)


def test_bad_sigma_names_the_point():
    sig = np.full(RATE.size, 0.01)
    sig[4] = np.nan
    with pytest.raises(ParameterError, match=r"sigma = nan \(point 4\)"):
        fit(CassonCurve(), RATE, TAU, sigma=sig)


@pytest.mark.parametrize("kw, words", [
    ({"loss": "l1"}, "loss = 'l1'"), ({"loss": "soft_l1", "f_scale": 0.0}, "f_scale = 0.0"),
    ({"f_scale": -2}, "f_scale = -2"), ({"absolute_sigma": "yes"}, "absolute_sigma = 'yes'")])
def test_bad_loss_refused(kw, words):
    with pytest.raises(ParameterError, match=words):
        fit(CassonCurve(), RATE, TAU, **kw)
    with pytest.raises(ParameterError, match=words):
        vfit("krieger-dougherty", [0.1, 0.2, 0.3], [1.3, 1.8, 2.5], free=["phi_m"], **kw)


def test_default_unchanged_bit_for_bit():
    # values of the code before sigma/loss were added, on the same problem (saved then)
    y = TAU * np.exp(np.random.default_rng(5).normal(0, 0.03, RATE.size))
    r = fit(CassonCurve(), RATE, y)
    assert r.estimate.values.tolist() == BEFORE["casson_log"]["est"]
    assert r.standard_error.values.tolist() == BEFORE["casson_log"]["se"]
    assert r.attrs["aic"] == BEFORE["casson_log"]["aic"]
    kd = get_registry().load_class("viscosity", "krieger-dougherty")
    phi = np.linspace(0.05, 0.58, 14)
    eta = kd(intrinsic_viscosity=2.7).relative_viscosity(phi, 0.62)
    yv = eta * np.exp(np.random.default_rng(2).normal(0, 0.03, phi.size))
    r = vfit(kd(), phi, yv, free=["intrinsic_viscosity", "phi_m"])
    assert r.estimate.values.tolist() == BEFORE["kd"]["est"]
    assert r.standard_error.values.tolist() == BEFORE["kd"]["se"]
    assert r.attrs["aic"] == BEFORE["kd"]["aic"]
    assert r.attrs["weighted"] == 0 and r.attrs["loss"] == "linear"
    assert "sigma" not in r


def test_study_takes_and_records_sigma_and_loss():
    import solderpaste
    from solderpaste.core.errors import SceneError

    rate = np.geomspace(0.1, 100.0, 10)
    sig = np.where(rate < 1.0, 0.10, 0.01)
    y = CassonCurve().shear_stress(rate) * np.exp(np.random.default_rng(1).normal(0.0, sig))
    scene = {"study": "flow-curve-fit", "models": {"flow-curve": [{"name": "casson"}]},
             "parameters": {"shear_rate": rate.tolist(), "shear_stress": y.tolist(),
                            "sigma": sig.tolist(), "absolute_sigma": True}}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = solderpaste.run(scene)
        direct = fit(CassonCurve(), rate, y, sigma=sig, absolute_sigma=True)
    assert float(ds["yield_stress"][0]) == float(direct.estimate[0])
    assert float(ds["yield_stress_standard_error"][0]) == float(direct.standard_error[0])
    np.testing.assert_array_equal(ds["sigma"].values, sig)
    assert ds["sigma"].attrs["units"] == "1"
    assert ds.attrs["weighted"] == 1 and ds.attrs["absolute_sigma"] == 1
    assert float(ds["reduced_chi_square"][0]) == direct.attrs["reduced_chi_square"]
    scene["parameters"].update(sigma=0.05, loss="cauchy", f_scale=2.0, absolute_sigma=False)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = solderpaste.run(scene)
        direct = fit(CassonCurve(), rate, y, sigma=0.05, loss="cauchy", f_scale=2.0)
    assert float(ds["yield_stress"][0]) == float(direct.estimate[0])
    assert (ds["sigma"].values == 0.05).all() and ds.attrs["loss"] == "cauchy"
    assert "approximate" in ds.attrs["standard_error_method"]
    for bad, words in (({"sigma": 0.0}, "sigma' = 0.0"), ({"sigma": [0.1, 0.2]}, "2 values"),
                       ({"loss": "l1"}, "loss' = 'l1'"), ({"f_scale": -1.0}, "f_scale")):
        scene["parameters"].update({"sigma": 0.05, "loss": "linear", "f_scale": 1.0, **bad})
        with pytest.raises(SceneError, match=words):
            solderpaste.run(scene)
