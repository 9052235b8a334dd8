"""The distribution-work-precision study, its mpmath references and the family's quality
module (extreme cases and report scenes)."""

from __future__ import annotations

import math

import mpmath
import numpy as np
import pytest
import xarray as xr

import solderpaste
from solderpaste import io
from solderpaste.core.distribution import SizeDistribution
from solderpaste.core.errors import ParameterError, SceneError
from solderpaste.studies.distributions import (_EmpiricalReference, _LognormalReference,
                                               _NormalReference, _reference, _Weighted)

TYPE4 = {"sizes": [15e-6, 20e-6, 25e-6, 30e-6, 38e-6, 45e-6],
         "passing": [0, 5, 30, 65, 97, 100]}


def _scene(**parameters):
    return {"study": "distribution-work-precision", "seed": 3,
            "models": {"distribution": [
                {"name": "normal", "mean": 1.0, "std": 0.2},
                {"name": "bimodal", "label": "two sizes", "size_ratio": 0.5,
                 "number_fraction": 0.2}]},
            "parameters": {"orders": [0.5, 3.0], "probabilities": [1e-6, 0.5, 0.999],
                           "n_samples": [100, 10000], "replicates": 6, "repeats": 1,
                           **parameters}}


@pytest.fixture(scope="module")
def small():
    return solderpaste.run(_scene())


def test_the_dataset_round_trips_through_an_archive(small, tmp_path):
    assert dict(small.sizes) == {"distribution": 2, "weighting": 2, "order": 2,
                                 "probability": 3, "sample_size": 2}
    assert "mpmath at 30 digits" in small.attrs["reference"]
    group = io.save(small, tmp_path / "wp.nc")
    xr.testing.assert_identical(io.open_study(tmp_path / "wp.nc", group), small)


def test_moments_and_quantiles_of_the_normal_are_near_the_rounding(small):
    row = small.sel(distribution="normal(mean=1, std=0.2)")
    assert float(row["moment_relative_error"].max()) < 1e-15
    assert float(row["quantile_relative_error"].sel(weighting="number").max()) < 1e-14
    assert float(row["tail_probability_relative_error"].sel(weighting="number").max()) < 1e-13
    # an atomic powder's moments and quantiles are exact
    atoms = small.sel(distribution="two sizes")
    assert float(atoms["moment_relative_error"].max()) < 1e-15
    assert float(atoms["quantile_relative_error"].max()) == 0.0
    assert (small["moment_wall_time"] > 0).all() and (small["sampling_wall_time"] > 0).all()


def test_the_sampling_error_falls_as_the_sample_grows(small):
    ks = small["ks_distance"]
    for dist in small["distribution"].values:
        few, many = ks.sel(distribution=dist).values
        assert many < 0.3 * few  # 1/sqrt(n): a tenth, for 100 times the radii
        assert many < 3.0 * 0.87 / math.sqrt(10000)
    # an unbiased sampler's mean is within a few standard errors, at any n
    assert float(small["sample_mean_deviation"].max()) < 4.0


def test_the_sampling_error_says_when_a_sampler_is_wrong(monkeypatch):
    # a sampler 1 % too high: the sample mean is 16 standard errors off at n = 1e5
    from solderpaste.distributions.parametric import NormalDistribution

    monkeypatch.setattr(NormalDistribution, "_sample",
                        lambda self, n, rng: 1.01 * self.ppf(rng.random(n)))
    scene = _scene(n_samples=[100, 100000], replicates=2)
    scene["models"]["distribution"] = [{"name": "normal", "mean": 1.0, "std": 0.2}]
    scene["outputs"] = {"variables": ["sample_mean_deviation"]}
    ds = solderpaste.run(scene)
    few, many = ds["sample_mean_deviation"].isel(distribution=0).values
    assert many > 10.0 and many > 5 * few


def test_the_normal_reference_is_mpmath_quadrature():
    for mean, std in ((1.0, 0.2), (1.0, 1e3)):
        ref = _NormalReference(mean, std, 30)
        mu, sigma = mpmath.mpf(mean), mpmath.mpf(std)
        with mpmath.workdps(40):
            def f(s, k):
                return s ** k * mpmath.npdf(s, mu, sigma) / mpmath.ncdf(mu / sigma)

            edges = [0, *[mu + j * sigma for j in (-8, 0, 8) if mu + j * sigma > 0], mpmath.inf]
            for k in (0.5, 3.0):
                exact = mpmath.quad(lambda s: f(s, k), edges)
                assert abs(ref.moment(k) / exact - 1) < 1e-25
            # the cdf and the partial moment of order 3: the Hermite series near r = 0 and
            # the Phi difference and z-moments away from it
            for r in (mpmath.mpf("1e-40") * sigma, 0.5 * sigma / (mu / sigma + 1), mu):
                # over [0, 1] in s/r and scaled to 1: mpmath's quad has an absolute
                # tolerance (1e-10 off for an integral of 3e-169)
                cdf = r * f(r, 0) * mpmath.quad(lambda u: f(r * u, 0) / f(r, 0), [0, 1])
                assert abs(ref.cdf(r) / cdf - 1) < 1e-25
                part = r * f(r, 3) * mpmath.quad(lambda u: f(r * u, 3) / f(r, 3), [0, 1])
                assert abs(ref.partial(3, r) / part - 1) < 1e-25
                assert abs(ref.partial(3, r) + ref.upper(3, r) - ref.moment(3)) \
                    < 1e-28 * ref.moment(3)


def test_the_lognormal_and_empirical_references_are_mpmath_quadrature():
    ln = _LognormalReference({"mean": 1.0, "std": 0.25}, 30)
    with mpmath.workdps(40):
        s2 = mpmath.log(1 + mpmath.mpf(0.25) ** 2)
        t = -s2 / 2
        pdf = lambda r: mpmath.npdf(mpmath.log(r), t, mpmath.sqrt(s2)) / r  # noqa: E731
        assert abs(ln.moment(1) - 1) < 1e-28
        assert abs(ln.partial(3, mpmath.mpf(0.8)) / mpmath.quad(
            lambda r: r ** 3 * pdf(r), [0, 0.5, 0.8]) - 1) < 1e-25
    model = solderpaste.load("distribution", "empirical", **TYPE4)
    ref = _EmpiricalReference(model, 30)
    curve = model._tables()["curve"]
    with mpmath.workdps(40):
        def g(s):  # the cumulative curve's derivative, in mpmath
            i = min(int(np.searchsorted(curve.x, float(s), side="right")) - 1, 4)
            x0, c = mpmath.mpf(curve.x[i]), [mpmath.mpf(v) for v in curve.c[:, i]]
            return 3 * c[0] * (s - x0) ** 2 + 2 * c[1] * (s - x0) + c[2]

        knots = [mpmath.mpf(v) for v in curve.x]
        norm = mpmath.quad(lambda s: s ** -3 * g(s), knots)
        m_half = mpmath.quad(lambda s: s ** -2.5 * g(s), knots) / norm
        assert abs(ref.moment(0.5) / m_half - 1) < 1e-25
        r = mpmath.mpf(13e-6)
        cdf = mpmath.quad(lambda s: s ** -3 * g(s), [*knots[:3], r]) / norm
        assert abs(ref.cdf(r) / cdf - 1) < 1e-25


def test_the_reference_quantile_is_the_root_whatever_the_start():
    view = _Weighted(_NormalReference(1.0, 0.2, 30), "volume")
    with mpmath.workdps(40):
        a, b = view.ppf(1e-6, 0.5), view.ppf(1e-6, 1e-3)
        assert abs(a / b - 1) < 1e-24
        assert abs(view.cdf(a) / mpmath.mpf(1e-6) - 1) < 1e-24
        top = view.ppf(1.0 - 1e-16, 1.0)
        assert abs(view.sf(top) / (1 - mpmath.mpf(1.0 - 1e-16)) - 1) < 1e-24


def test_bad_input_is_refused_naming_the_value():
    with pytest.raises(ParameterError, match="1.5"):
        solderpaste.run(_scene(probabilities=[0.5, 1.5]))
    with pytest.raises(ParameterError, match="-2"):
        solderpaste.run(_scene(orders=[-2.0]))
    with pytest.raises(SceneError, match="0.5 twice"):
        solderpaste.run(_scene(probabilities=[0.5, 0.5]))
    scene = _scene()
    scene["models"]["distribution"] = [
        {"name": "normal", "mean": 1.0, "std": 0.2, "label": "a"},
        {"name": "normal", "mean": 1.0, "std": 0.3, "label": "a"}]
    with pytest.raises(SceneError, match="'a' twice"):
        solderpaste.run(scene)

    class Uniform(SizeDistribution):
        name = "uniform-plugin"

        def _support(self):
            return 1.0, 2.0

        def _pdf(self, r):
            return np.ones(np.shape(r))

        def _cdf(self, r):
            return np.asarray(r) - 1.0

    with pytest.raises(SceneError, match="'uniform-plugin' has no mpmath reference"):
        _reference(Uniform(), 30)


def test_the_figure_draws_exact_zeros_at_the_axis_floor(small):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from solderpaste.plot.distributions_quality import plot_distribution_work_precision

    fig = plot_distribution_work_precision(small)
    try:
        assert len(fig.axes) == 3
        quantiles = fig.axes[1]
        floor = quantiles.get_ylim()[0]
        zeros = [line for line in quantiles.lines if line.get_marker() == "v"
                 and len(line.get_ydata())]
        assert zeros and all(np.all(line.get_ydata() == floor) for line in zeros)
    finally:
        plt.close(fig)


def test_the_quality_module_gives_cases_and_a_fast_scene():
    from solderpaste.distributions import _quality

    cases = _quality.extreme_cases()
    assert {c.family for c in cases} == {"distributions"}
    failed = [(c.name, c.error) for c in cases if not c.passed]
    assert not failed
    (scene,) = _quality.work_precision_scenes(True)
    assert scene["study"] == "distribution-work-precision"
    assert len(_quality.work_precision_scenes(False)[0]["models"]["distribution"]) == 4
