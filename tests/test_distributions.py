"""Size distributions (thesis 5.3.1): the interface, the parametric and composite models, the
size-distribution study."""

from __future__ import annotations

import doctest
import math
import pickle

import mpmath
import numpy as np
import pytest
import xarray as xr
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import integrate, stats

import solderpaste
from solderpaste import io
from solderpaste.core.distribution import SizeDistribution, WeightedView
from solderpaste.core.errors import ParameterError
from solderpaste.distributions import composite, parametric
from solderpaste.distributions.composite import BimodalDistribution, MixtureDistribution
from solderpaste.distributions.parametric import (EqualDistribution, LognormalDistribution,
                                                  NormalDistribution)

UM = 1e-6
SEED = 20240531


def _thesis_mixture(**extra):
    # Thesis 6.1.3: 2 400 of N(23, 2^2) um and 600 of N(42, 2^2) um -- diameters; radii halved.
    return MixtureDistribution(components=[
        {"name": "normal", "count": 2400, "mean": 11.5 * UM, "std": 1.0 * UM, **extra},
        {"name": "normal", "count": 600, "mean": 21.0 * UM, "std": 1.0 * UM}])


def _empirical():
    from solderpaste.distributions.empirical import EmpiricalDistribution

    return EmpiricalDistribution(sizes=[15 * UM, 20 * UM, 25 * UM, 30 * UM, 38 * UM, 45 * UM],
                                 passing=[0, 5, 30, 65, 97, 100])


#: Continuous distributions (no atoms), by a readable id.
CONTINUOUS = {
    "normal-fig-5.10": lambda: NormalDistribution(mean=1.0, std=0.2),
    "normal-truncated": lambda: NormalDistribution(mean=1.0, std=1.0),
    "lognormal-fig-5.11": lambda: LognormalDistribution(mean=1.0, std=0.25),
    "lognormal-wide": lambda: LognormalDistribution(log_mean=0.0, log_std=1.0),
    "mixture-6.1.3": _thesis_mixture,
    "mixture-weights": lambda: MixtureDistribution(components=[
        {"name": "lognormal", "weight": 0.3, "mean": 1.0, "std": 0.3},
        {"name": "normal", "weight": 0.7, "params": {"mean": 2.0, "std": 0.2}}]),
    "empirical": _empirical,
}
ATOMIC = {
    "equal": lambda: EqualDistribution(radius=1.0),
    "bimodal-appendix-1": lambda: BimodalDistribution(radius=1.0, size_ratio=0.5,
                                                      number_fraction=0.2),
}
ALL = {**CONTINUOUS, **ATOMIC}


def _quad_moment(dist: SizeDistribution, k: float) -> float:
    """E[R^k] by adaptive quadrature of r^k f(r) over the support, split at the breakpoints."""
    low, high = dist.support
    # Split at quantiles so that quad sees each narrow component of a mixture.
    levels = [1e-14, 1e-9, 0.01, 0.1, 0.3, 0.5]
    points = sorted({*dist._breakpoints(), *(float(x) for x in dist.ppf(levels)),
                     *(float(x) for x in dist.isf(levels))})
    edges = [low, *[p for p in points if low < p < high], high]
    total = 0.0
    for a, b in zip(edges[:-1], edges[1:]):
        total += integrate.quad(lambda r: r ** k * float(dist.pdf(r)), a, b, limit=400,
                                epsabs=0.0, epsrel=1e-12)[0]
    return total


# -- the interface -------------------------------------------------------------------------------

def test_every_builtin_distribution_is_registered_under_its_name():
    from solderpaste.core.registry import get_registry
    from solderpaste.distributions._provides import PROVIDES

    names = [e.name for e in PROVIDES if e.kind == "distribution"]
    assert sorted(names) == ["bimodal", "empirical", "equal", "lognormal", "mixture", "normal"]
    for name in names:
        cls = get_registry().load_class("distribution", name)
        assert issubclass(cls, SizeDistribution) and cls.name == name


def test_the_family_package_and_its_provides_list_import_no_numpy():
    import subprocess
    import sys

    code = ("import sys; import solderpaste.distributions, solderpaste.distributions._provides;"
            "print('numpy' in sys.modules, 'scipy' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "False"]


@pytest.mark.parametrize("module", [parametric, composite])
def test_docstring_examples_run(module):
    failures, _ = doctest.testmod(module, optionflags=doctest.ELLIPSIS)
    assert failures == 0


def test_the_docs_page_examples_run():
    from pathlib import Path

    page = Path(__file__).parents[1] / "docs" / "distributions.rst"
    result = doctest.testfile(str(page), module_relative=False,
                              optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 10 and result.failed == 0


def test_pdf_cdf_ppf_accept_scalars_arrays_and_xarray():
    d = NormalDistribution(mean=1.0, std=0.2)
    assert isinstance(d.pdf(1.0), float)
    assert d.cdf(np.array([[0.5, 1.0]])).shape == (1, 2)
    r = xr.DataArray([0.8, 1.0, 1.2], dims="radius")
    out = d.cdf(r)
    assert isinstance(out, xr.DataArray) and out.dims == ("radius",)
    assert out.attrs["units"] == "1"
    assert d.pdf(r).attrs["units"] == "1/m"
    assert d.ppf(xr.DataArray([0.5], dims="q")).attrs["units"] == "m"


@pytest.mark.parametrize("q", [-0.1, 1.5, float("nan")])
def test_ppf_outside_zero_one_is_refused(q):
    with pytest.raises(ParameterError, match="probability"):
        NormalDistribution().ppf([0.5, q])


def test_pdf_is_zero_and_cdf_zero_or_one_outside_the_support():
    d = LognormalDistribution(mean=1.0, std=0.25)
    assert d.pdf(-1.0) == 0.0 and d.cdf(-1.0) == 0.0 and d.sf(-1.0) == 1.0
    assert d.cdf(np.inf) == 1.0
    assert np.isnan(d.cdf(np.nan))


@pytest.mark.parametrize("name", sorted(ALL))
def test_sample_is_reproducible_positive_float64_and_depends_only_on_the_rng(name):
    d = ALL[name]()
    a = d.sample(500, np.random.default_rng(SEED))
    b = d.sample(500, np.random.default_rng(SEED))
    assert a.dtype == np.float64 and a.shape == (500,) and np.all(a > 0)
    np.testing.assert_array_equal(a, b)
    assert d.sample(0, np.random.default_rng(1)).shape == (0,)


@pytest.mark.parametrize("n", [-1, 2.5, True])
def test_sample_refuses_a_bad_count(n):
    with pytest.raises(ParameterError, match="n ="):
        EqualDistribution().sample(n, np.random.default_rng(0))


def test_sample_refuses_a_legacy_random_state():
    with pytest.raises(ParameterError, match="Generator"):
        EqualDistribution().sample(3, np.random.RandomState(0))


@pytest.mark.parametrize("name", sorted(ALL))
def test_models_pickle_by_parameters_with_their_volume_views(name):
    d = ALL[name]()
    back = pickle.loads(pickle.dumps(d))
    assert back == d and hash(back) == hash(d)
    view = pickle.loads(pickle.dumps(d.volume_weighted()))
    assert view.number_weighted() == d
    assert view.mean == pytest.approx(d.volume_weighted().mean, rel=1e-14)


def test_max_radius_is_the_support_end_or_a_far_quantile():
    assert EqualDistribution(radius=2.0).max_radius() == 2.0
    assert _empirical().max_radius() == pytest.approx(22.5 * UM)
    d = NormalDistribution(mean=1.0, std=0.2)
    # P(R > r_max) = 1e-12: z = 7.034 (mpmath erfc inverse), Phi(5) ~ 1
    with mpmath.workdps(40):
        z = float(-mpmath.sqrt(2) * mpmath.erfinv(2 * mpmath.mpf("1e-12") * mpmath.ncdf(5) - 1))
    assert d.max_radius() == pytest.approx(1.0 + 0.2 * z, rel=1e-12)
    # given n: exceeded by any of n particles with probability 1e-6 (tail 1e-6/n)
    assert d.max_radius(10**6) == pytest.approx(d.max_radius(), rel=1e-14)
    assert d.max_radius(10**7) > d.max_radius(10**6) > d.max_radius(3000)
    assert d.max_radius(3000) == pytest.approx(float(d.isf(1e-6 / 3000)), rel=1e-14)
    assert d.max_radius(quantile=0.5) == pytest.approx(d.median)


# -- sampling reproduces the density (Figures 5.10, 5.11, with 3 000 draws) --------------------

def _gof(dist, sample):
    from solderpaste.studies.distributions import goodness_of_fit

    return goodness_of_fit(dist, sample)


@pytest.mark.parametrize("name", sorted(ALL))
def test_3000_draws_pass_a_goodness_of_fit_test(name):
    d = ALL[name]()
    sample = d.sample(3000, np.random.default_rng(SEED))
    test, _, p = _gof(d, sample)
    assert test == ("chi-squared" if name in ATOMIC else "kolmogorov-smirnov")
    assert p > 0.01


def test_the_goodness_of_fit_test_rejects_a_shifted_normal():
    # Sampling the Figure 5.10 normal but testing against one shifted by a quarter std.
    sample = NormalDistribution(mean=1.0, std=0.2).sample(3000, np.random.default_rng(SEED))
    _, _, p = _gof(NormalDistribution(mean=1.05, std=0.2), sample)
    assert p < 1e-6


def test_the_goodness_of_fit_test_rejects_a_wrong_bimodal_fraction():
    sample = BimodalDistribution(number_fraction=0.2).sample(3000, np.random.default_rng(SEED))
    _, _, p = _gof(BimodalDistribution(number_fraction=0.25), sample)
    assert p < 1e-6


def test_the_goodness_of_fit_test_rejects_the_wrong_lognormal_parametrisation():
    # Figure 5.11 read as mean and std of ln r instead of r is a different powder.
    sample = LognormalDistribution(mean=1.0, std=0.25).sample(3000, np.random.default_rng(SEED))
    _, _, p = _gof(LognormalDistribution(log_mean=0.0, log_std=0.25), sample)
    assert p < 1e-6


# -- moments against quadrature and closed forms -------------------------------------------------

@pytest.mark.parametrize("name", sorted(CONTINUOUS))
@pytest.mark.parametrize("k", [1, 2, 3, 1.5])
def test_moments_match_quadrature(name, k):
    d = CONTINUOUS[name]()
    assert d.moment(k) == pytest.approx(_quad_moment(d, k), rel=1e-9)


@pytest.mark.parametrize("name", sorted(CONTINUOUS))
def test_the_density_integrates_to_one(name):
    assert _quad_moment(CONTINUOUS[name](), 0.0) == pytest.approx(1.0, abs=1e-10)


def test_truncated_normal_with_mean_1_std_1_integrates_to_one_and_starts_at_zero():
    d = NormalDistribution(mean=1.0, std=1.0)
    assert integrate.quad(lambda r: float(d.pdf(r)), 0.0, np.inf)[0] == pytest.approx(1.0,
                                                                                     abs=1e-12)
    assert d.cdf(0.0) == 0.0
    assert d.pdf(-1e-9) == 0.0


def test_truncated_normal_moments_match_scipy_truncnorm():
    d = NormalDistribution(mean=1.0, std=1.0)
    ref = stats.truncnorm(-1.0, np.inf, loc=1.0, scale=1.0)
    # mean = mu + sigma phi(1)/Phi(1) = 1.2875999709... (closed form of the truncated normal)
    assert d.mean == pytest.approx(1.0 + stats.norm.pdf(1.0) / stats.norm.cdf(1.0), rel=1e-14)
    assert d.std == pytest.approx(ref.std(), rel=1e-12)
    for k in (2, 3, 4):
        assert d.moment(k) == pytest.approx(ref.moment(k), rel=1e-12)


@mpmath.workdps(40)
def test_truncated_normal_tails_match_mpmath():
    d = NormalDistribution(mean=1.0, std=0.2)
    mass = mpmath.ncdf(5)  # Phi(mu/sigma)
    for r in (1e-3, 0.1, 0.5):  # deep lower tail: (Phi(z) - Phi(a)) / Phi(-a)
        z = (mpmath.mpf(r) - 1) / mpmath.mpf("0.2")
        exact = (mpmath.ncdf(z) - mpmath.ncdf(-5)) / mass
        assert d.cdf(r) == pytest.approx(float(exact), rel=1e-9)
    for r in (2.0, 4.0, 7.0):  # upper tail down to 1e-197
        z = (mpmath.mpf(r) - 1) / mpmath.mpf("0.2")
        exact = mpmath.ncdf(-z) / mass
        assert d.sf(r) == pytest.approx(float(exact), rel=1e-12)
        assert d.isf(float(exact)) == pytest.approx(r, rel=1e-12)


def test_lognormal_moments_are_the_closed_form():
    d = LognormalDistribution(log_mean=-11.0, log_std=0.3)
    for k in (1, 2, 3, -1, 0.5):
        assert d.moment(k) == pytest.approx(math.exp(-11.0 * k + 0.5 * k * k * 0.09), rel=1e-14)


def test_lognormal_by_mean_and_std_of_r_has_that_mean_and_std():
    # Figure 5.11: mean 1, standard deviation 0.25 of the radius
    d = LognormalDistribution(mean=1.0, std=0.25)
    assert d.mean == pytest.approx(1.0, rel=1e-14)
    assert d.std == pytest.approx(0.25, rel=1e-13)
    assert d.log_scale == pytest.approx(math.sqrt(math.log(1.0625)), rel=1e-14)


def test_thesis_tail_probabilities_of_section_5_3_3():
    # "the probability that it is greater than E(r) + 3 sigma ... is only about 0.0014" (one
    # side: 0.00135); "for log-normal ... greater than E(r) + 3 sigma is about 0.009".
    normal = NormalDistribution(mean=1.0, std=0.2)
    assert normal.sf(1.6) == pytest.approx(0.0013499, rel=1e-4)
    # "more than 2990 of 3000 particles should fall into E(r) -/+ 3 sigma"
    assert 3000 * normal.fraction_within(0.4, 1.6) > 2990
    lognormal = LognormalDistribution(mean=1.0, std=0.25)
    assert 0.008 < lognormal.sf(1.75) < 0.0095  # 0.0083


def test_konakawa_density_5_15_does_not_integrate_to_one_but_5_12_does():
    # (5.15): f(r) = exp(-(ln r - ln rbar)^2 / (2 ln^2 sigma_g)) / (ln(sigma_g) sqrt(2 pi)),
    # without the 1/r of (5.12); its integral is rbar exp(ln^2(sigma_g)/2), not 1.
    for rbar, sigma_g in ((1.0, 1.5), (2.0, 1.3), (0.5, 2.0)):
        s = math.log(sigma_g)

        def konakawa(r, rbar=rbar, s=s):
            return math.exp(-(math.log(r) - math.log(rbar)) ** 2 / (2 * s * s)) / (
                s * math.sqrt(2 * math.pi))

        total = (integrate.quad(konakawa, 0.0, rbar, limit=200)[0]
                 + integrate.quad(konakawa, rbar, np.inf, limit=200)[0])
        assert total == pytest.approx(rbar * math.exp(s * s / 2), rel=1e-8)
        assert abs(total - 1.0) > 0.05
        ours = LognormalDistribution(log_mean=math.log(rbar), log_std=s)
        ok = (integrate.quad(lambda r: float(ours.pdf(r)), 0.0, rbar, limit=200)[0]
              + integrate.quad(lambda r: float(ours.pdf(r)), rbar, np.inf, limit=200)[0])
        assert ok == pytest.approx(1.0, abs=1e-10)


@pytest.mark.parametrize("name", sorted(ALL))
def test_variance_is_second_central_moment(name):
    d = ALL[name]()
    assert d.variance == pytest.approx(d.moment(2) - d.mean ** 2, rel=1e-9, abs=1e-30)


def test_partial_moments_reach_the_full_moment_and_match_quadrature():
    d = NormalDistribution(mean=1.0, std=0.5)
    for k in (0, 1, 3):
        assert d.partial_moment(k, np.inf) == pytest.approx(d.moment(k), rel=1e-14)
        ref = integrate.quad(lambda s: s ** k * float(d.pdf(s)), 0.0, 0.8, epsrel=1e-13)[0]
        assert d.partial_moment(k, 0.8) == pytest.approx(ref, rel=1e-11)


# -- ppf and cdf are inverse ---------------------------------------------------------------------

@pytest.mark.parametrize("name", sorted(CONTINUOUS))
@settings(max_examples=60, deadline=None)
@given(q=st.floats(1e-9, 1 - 1e-9))
def test_cdf_of_ppf_is_the_identity(name, q):
    d = CONTINUOUS[name]()
    assert float(d.cdf(d.ppf(q))) == pytest.approx(q, rel=1e-9, abs=1e-14)


@pytest.mark.parametrize("name", sorted(CONTINUOUS))
@settings(max_examples=60, deadline=None)
@given(u=st.floats(1e-6, 1 - 1e-6))
def test_ppf_of_cdf_is_the_identity_inside_the_support(name, u):
    d = CONTINUOUS[name]()
    lo, hi = float(d.ppf(1e-7)), float(d.ppf(1 - 1e-7))
    r = lo + u * (hi - lo)
    if d.pdf(r) == 0.0:  # a gap between components: cdf is flat, ppf takes its left end
        return
    assert float(d.ppf(d.cdf(r))) == pytest.approx(r, rel=1e-8)


@pytest.mark.parametrize("name", sorted(CONTINUOUS))
@settings(max_examples=30, deadline=None)
@given(q=st.floats(1e-6, 1 - 1e-6))
def test_volume_view_cdf_of_ppf_is_the_identity(name, q):
    v = CONTINUOUS[name]().volume_weighted()
    assert float(v.cdf(v.ppf(q))) == pytest.approx(q, rel=1e-8, abs=1e-13)


@pytest.mark.parametrize("name", sorted(ATOMIC))
@settings(max_examples=40, deadline=None)
@given(q=st.floats(0.0, 1.0))
def test_ppf_of_an_atomic_distribution_is_the_generalised_inverse(name, q):
    d = ATOMIC[name]()
    radii, probs = d.atoms()
    r = float(d.ppf(q))
    assert r in radii
    assert d.cdf(r) >= q  # the smallest radius whose cdf reaches q
    below = radii[radii < r]
    assert all(d.cdf(b) < q for b in below)


# -- equal, and sigma -> 0 -----------------------------------------------------------------------

def test_equal_is_one_atom():
    d = EqualDistribution(radius=15 * UM)
    radii, probs = d.atoms()
    assert list(radii) == [15 * UM] and list(probs) == [1.0]
    assert d.pdf(15 * UM) == np.inf and d.pdf(14 * UM) == 0.0
    assert d.cdf(15 * UM) == 1.0 and d.cdf(14.999 * UM) == 0.0
    assert d.moment(3) == pytest.approx((15 * UM) ** 3, rel=1e-15)
    assert d.std == 0.0


@pytest.mark.parametrize("make", [lambda s: NormalDistribution(mean=1.0, std=s),
                                  lambda s: LognormalDistribution(mean=1.0, std=s)])
def test_sigma_to_zero_meets_equal(make):
    equal = EqualDistribution(radius=1.0)
    for sigma in (1e-3, 1e-6, 1e-9):
        d = make(sigma)
        assert d.mean == pytest.approx(1.0, rel=1e-5)
        assert d.std == pytest.approx(sigma, rel=1e-5)
        for k in (1, 2, 3):
            assert d.moment(k) == pytest.approx(equal.moment(k), rel=10 * sigma)
        assert d.cdf(1.0 - 10 * sigma) < 1e-20 and d.sf(1.0 + 10 * sigma) < 1e-20
    zero = make(0.0)
    assert zero.support == (1.0, 1.0)
    np.testing.assert_array_equal(zero.sample(5, np.random.default_rng(0)), np.ones(5))
    assert zero.moment(3) == 1.0 and zero.std == 0.0
    assert zero.volume_weighted().mean == 1.0


# -- bad parameters ------------------------------------------------------------------------------

@pytest.mark.parametrize("make, parameter", [
    (lambda: NormalDistribution(mean=1.0, std=-0.1), "'std'"),
    (lambda: NormalDistribution(mean=0.0, std=0.1), "'mean'"),
    (lambda: EqualDistribution(radius=-1.0), "'radius'"),
    (lambda: LognormalDistribution(mean=1.0, std=-0.2), "'std'"),
    (lambda: LognormalDistribution(log_mean=0.0, log_std=-1.0), "'log_std'"),
    (lambda: BimodalDistribution(number_fraction=1.2), "'number_fraction'"),
    (lambda: BimodalDistribution(number_fraction=-0.1), "'number_fraction'"),
    (lambda: BimodalDistribution(size_ratio=1.5), "'size_ratio'"),
    (lambda: BimodalDistribution(size_ratio=0.0), "'size_ratio'"),
    (lambda: MixtureDistribution(components=[]), "'components'"),
    (lambda: MixtureDistribution(components=[{"name": "normal", "weight": -1.0}]),
     "'components'"),
    (lambda: MixtureDistribution(components=[{"name": "normal", "weight": 1.0},
                                             {"name": "equal", "count": 3}]), "'components'"),
    (lambda: MixtureDistribution(components=[{"name": "normal"}]), "'components'"),
    (lambda: MixtureDistribution(components=[{"name": "normal", "weight": 1.0, "std": -1.0}]),
     "'std'"),
    (lambda: MixtureDistribution(components=[{"name": "normall", "weight": 1.0}]), "normal"),
    (lambda: MixtureDistribution(components=[{"name": "equal", "count": 0}]), "'components'"),
])
def test_bad_parameters_are_refused_naming_the_parameter(make, parameter):
    with pytest.raises(ParameterError, match=parameter):
        make()


@pytest.mark.parametrize("params", [{}, {"mean": 1.0}, {"mean": 1.0, "std": 0.1, "log_std": 0.1},
                                    {"log_mean": 0.0}])
def test_lognormal_needs_exactly_one_pair(params):
    with pytest.raises(ParameterError, match="exactly one pair"):
        LognormalDistribution(**params)


def test_engineering_units_are_converted_once():
    d = solderpaste.load("distribution", "normal", mean="11.5 um", std="1 um")
    assert d.params == {"mean": pytest.approx(11.5e-6), "std": pytest.approx(1e-6)}


# -- no default std of another scale; no overflowing parameters ---------------------------------

@pytest.mark.parametrize("given", [{"mean": "15 um"}, {"mean": 2.0}, {"mean": 15e-6, "std": None}])
def test_normal_given_a_mean_but_no_std_is_refused_naming_std(given):
    # std's default 0.2 m silently made N(15 um, (0.2 m)^2), mean 0.16 m: metre-sized spheres
    with pytest.raises(ParameterError, match=r"'std' is not given; its default 0\.2 m") as err:
        solderpaste.load("distribution", "normal", **given)
    assert "give std too, e.g. std = " in str(err.value)
    # in a mixture, or a scene, the component says the same
    with pytest.raises(ParameterError, match="'std' is not given"):
        MixtureDistribution(components=[{"name": "normal", "weight": 1.0, **given}])


def test_normal_error_suggests_a_std_of_the_means_scale():
    with pytest.raises(ParameterError, match=r"mean = 1\.5e-05 m: give std too, e\.g\. "
                                             r"std = '1\.5 um'"):
        solderpaste.load("distribution", "normal", mean="15 um")


def test_normal_without_std_is_the_thesis_dimensionless_figure_5_10_powder():
    default = NormalDistribution()
    assert default == NormalDistribution(mean=1.0, std=0.2) == NormalDistribution(mean=1.0)
    assert default.params == {"mean": 1.0, "std": 0.2}  # what was used, in provenance too
    assert pickle.loads(pickle.dumps(default)) == default
    assert solderpaste.load("distribution", "normal").std == pytest.approx(0.1999993, abs=1e-7)
    # a scene's component that names only the distribution keeps working
    assert MixtureDistribution(components=[{"name": "normal", "weight": 1.0}]).mean == \
        pytest.approx(default.mean, rel=1e-15)


@pytest.mark.filterwarnings("error")
@pytest.mark.parametrize("params, named", [
    ({"mean": 1e300, "std": 1e300}, r"mean = 1e\+300 m and std = 1e\+300 m"),  # OverflowError
    ({"mean": 1.0, "std": 2e154}, r"std = 2e\+154 m"),
    ({"mean": 2e154, "std": 0.0}, r"mean = 2e\+154 m"),
])
def test_normal_whose_second_moment_overflows_is_refused_naming_its_parameters(params, named):
    with pytest.raises(ParameterError, match=named) as err:
        NormalDistribution(**params)
    assert "E[R^2]" in str(err.value) and "1.3e154 m" in str(err.value)


@pytest.mark.filterwarnings("error")
def test_normal_just_inside_the_floats_has_finite_moments_and_radii():
    d = NormalDistribution(mean=1e150, std=1e150)
    assert math.isfinite(d.mean) and math.isfinite(d.std) and math.isfinite(d.moment(2))
    assert np.all(np.isfinite(d.sample(1000, np.random.default_rng(SEED))))


@pytest.mark.filterwarnings("error")  # exp overflowed with a RuntimeWarning, mean = std = inf
@pytest.mark.parametrize("params, named", [
    ({"log_mean": 800.0, "log_std": 1.0}, r"log_mean = 800\.0 and log_std = 1\.0"),
    ({"log_mean": 0.0, "log_std": 19.0}, r"log_mean = 0\.0 and log_std = 19\.0"),
    ({"log_mean": 0.0, "log_std": 1e200}, r"log_std = 1e\+200"),  # log_std ** 2: OverflowError
    ({"mean": 1e300, "std": 1e300}, r"mean = 1e\+300 m and std = 1e\+300 m"),  # OverflowError
])
def test_lognormal_whose_second_moment_overflows_is_refused_naming_its_parameters(params,
                                                                                   named):
    with pytest.raises(ParameterError, match=named) as err:
        LognormalDistribution(**params)
    assert "E[R^2]" in str(err.value)
    if "log_mean" in params:
        assert "log_mean + log_std² must be at most 354.891" in str(err.value)


@pytest.mark.filterwarnings("error")
def test_lognormal_just_inside_the_floats_has_finite_moments_and_radii():
    # log_mean + log_std^2 = 354.81 <= ln(1.8e308)/2 = 354.89
    d = LognormalDistribution(log_mean=354.0, log_std=0.9)
    assert math.isfinite(d.mean) and math.isfinite(d.std)
    assert d.std == pytest.approx(math.exp(354.405) * math.sqrt(math.expm1(0.81)), rel=1e-12)
    assert np.all(np.isfinite(d.sample(1000, np.random.default_rng(SEED))))
    # the smallest radii stay allowed: E[R^2] underflowing is not an overflow
    assert LognormalDistribution(mean=1e-200, std=1e-40).mean == pytest.approx(1e-200, rel=1e-9)


@pytest.mark.filterwarnings("error")
def test_volume_view_of_a_lognormal_whose_view_has_no_finite_variance_still_exists():
    # E[R^3] = exp(450) is a float, the view's E[R^2] = E[R^5]/E[R^3] = exp(800) is not: the
    # shifted log-normal (log_mean 300) is refused by its constructor, so the view is generic
    d = LognormalDistribution(log_mean=0.0, log_std=10.0)
    view = d.volume_weighted()
    assert view.median == pytest.approx(math.exp(300.0), rel=1e-12)  # exp(t̄ + 3 σ_t²)
    assert view.std == math.inf


@pytest.mark.filterwarnings("error")
def test_variance_of_a_view_whose_second_moment_overflows_is_inf_not_nan():
    # E[R^3] = 1e300 is a float, E[R^4] and E[R^5] are not: inf - inf was nan
    view = NormalDistribution(mean=1e100, std=1.0).volume_weighted()
    assert view.mean == math.inf and view.variance == math.inf and view.std == math.inf


# -- non-integer moments of a narrow normal (std down to 1e-12 mean) ----------------------------

def _truncated_normal_moment(c, p):
    """mpmath: E[R^p] of N(1, c²) truncated to r > 0, by the parabolic cylinder function:
    int_0^inf r^p exp(-(r-1)²/(2c²)) dr = c^(p+1) Gamma(p+1) exp(-1/(4c²)) D_{-p-1}(-1/c)."""
    with mpmath.workdps(60):  # 40 digits lose the -1.25e-25 of c = 1e-12 in D's cancellation
        c, p = mpmath.mpf(c), mpmath.mpf(p)
        top = c ** (p + 1) * mpmath.gamma(p + 1) * mpmath.exp(-1 / (4 * c * c)) \
            * mpmath.pcfd(-p - 1, -1 / c)
        return top / (c * mpmath.sqrt(2 * mpmath.pi) * mpmath.ncdf(1 / c))


@pytest.mark.filterwarnings("error")  # an IntegrationWarning leaked at std = 1e-9, 1e-12
@pytest.mark.parametrize("relative_std", [1e-12, 1e-9, 1e-6, 1e-3, 0.01, 0.025, 0.03, 0.1, 0.3,
                                          1.0])
def test_normal_fractional_moments_match_mpmath_from_std_1e_12_mean(relative_std):
    for mean in (1.0, 15e-6):
        d = NormalDistribution(mean=mean, std=relative_std * mean)
        for p in (0.5, 1.5, 2.5):
            exact = _truncated_normal_moment(relative_std, p) * mpmath.mpf(mean) ** p
            # narrow (std <= mean/40): integrated in (r - mean)/std; wider: the generic
            # quadrature in r, to its tolerance
            rel = 4e-15 if relative_std <= 1 / 40 else 2e-12
            assert d.moment(p) == pytest.approx(float(exact), rel=rel, abs=0.0)
        # diverges (the density at r = 0 is positive, if below the floats)
        assert d.moment(-1.0) == math.inf


@pytest.mark.filterwarnings("error")
def test_narrow_normal_fractional_moments_keep_jensens_sign():
    # E[R^p] <= E[R]^p for p < 1 (was 1 + 1.5e-9 for p = 0.5 at std = 1e-9); the departure
    # from mean^p is p (p - 1)/2 (std/mean)^2, resolved where it is above an ulp
    d = NormalDistribution(mean=1.0, std=1e-9)
    assert d.moment(0.5) <= 1.0 <= d.moment(1.5)
    assert d.moment(-0.5) >= 1.0
    for p in (0.5, 1.5, 2.5, -0.5):
        d = NormalDistribution(mean=1.0, std=1e-4)
        assert d.moment(p) - 1.0 == pytest.approx(p * (p - 1) / 2 * 1e-8, rel=1e-6)


def _truncated_normal_partial_moment(c, p, z):
    """mpmath: int_{-1/c}^{z} (1 + c t)^p phi(t) dt / Phi(1/c), as t = z - u (the weight
    exp(z u - u²/2) falls from u = 0, where a lower tail's mass lies)."""
    with mpmath.workdps(30):
        c, p, z = mpmath.mpf(c), mpmath.mpf(p), mpmath.mpf(z)
        top = z + min(1 / c, mpmath.mpf(60))
        pts = sorted({mpmath.mpf(0), *(x for x in (1 / (1 + abs(z)), 10 / (1 + abs(z)), 1, 10,
                                                   30) if x < top), top})
        integral = mpmath.quad(lambda u: mpmath.re(max(1 + c * (z - u), 0) ** p)
                               * mpmath.exp(z * u - u * u / 2), pts)
        return mpmath.npdf(z) * integral / mpmath.ncdf(1 / c)


@pytest.mark.filterwarnings("error")
@pytest.mark.parametrize("relative_std", [1e-12, 1e-9, 1e-3, 0.02])
def test_narrow_normal_fractional_partial_moments_match_mpmath(relative_std):
    d = NormalDistribution(mean=1.0, std=relative_std)
    radii = np.array([1.0 + relative_std * z for z in (-20.0, -5.0, 0.0, 2.0)])
    for p in (0.5, -0.5):
        got = d.partial_moment(p, radii)
        for r, value in zip(radii, got):
            z = (r - 1.0) / relative_std  # the float radius' own z
            exact = float(_truncated_normal_partial_moment(relative_std, p, min(z, 60.0)))
            assert value == pytest.approx(exact, rel=3e-13 if z < -6 else 5e-15, abs=0.0)


# -- the volume-weighted view --------------------------------------------------------------------

@pytest.mark.parametrize("name", sorted(ALL))
def test_volume_weighted_mean_exceeds_number_weighted_mean(name):
    d = ALL[name]()
    v = d.volume_weighted()
    assert isinstance(v, WeightedView) and v.weighted_by == "volume"
    assert v.number_weighted() is d
    if name == "equal":
        assert v.mean == d.mean
    else:
        assert v.mean > d.mean
    # E_V[R] = E[R^4] / E[R^3]
    assert v.mean == pytest.approx(d.moment(4) / d.moment(3), rel=1e-12)


def test_volume_weighted_lognormal_is_lognormal_shifted_by_three_sigma_squared():
    d = LognormalDistribution(log_mean=0.0, log_std=0.5)
    v = d.volume_weighted()
    assert v.median == pytest.approx(math.exp(3 * 0.25), rel=1e-14)  # Hatch-Choate
    r = np.linspace(0.5, 4.0, 9)
    np.testing.assert_allclose(v.pdf(r), r ** 3 * d.pdf(r) / d.moment(3), rtol=1e-13)


def test_generic_volume_view_density_is_r_cubed_f_over_the_third_moment():
    d = NormalDistribution(mean=1.0, std=0.4)
    v = d.volume_weighted()
    r = np.linspace(0.1, 2.5, 7)
    np.testing.assert_allclose(v.pdf(r), r ** 3 * d.pdf(r) / d.moment(3), rtol=1e-14)
    assert integrate.quad(lambda s: float(v.pdf(s)), 0, np.inf)[0] == pytest.approx(1.0)
    assert v.cdf(1.2) == pytest.approx(integrate.quad(lambda s: float(v.pdf(s)), 0, 1.2)[0],
                                       rel=1e-10)


def test_volume_weighted_bimodal_moves_the_fraction_to_the_large_spheres():
    d = BimodalDistribution(radius=1.0, size_ratio=0.5, number_fraction=0.5)
    radii, probs = d.volume_weighted().atoms()
    np.testing.assert_allclose(probs, [1 / 9, 8 / 9], rtol=1e-14)  # 0.5*0.125 vs 0.5*1


def test_fraction_within_by_radius_diameter_number_and_volume():
    d = EqualDistribution(radius=15 * UM)
    assert d.fraction_within(15 * UM, 20 * UM) == 1.0   # the atom at the window's edge counts
    assert d.fraction_within(20 * UM, 25 * UM, size="diameter") == 0.0   # 30 um diameter
    assert d.fraction_within(25 * UM, 30 * UM, size="diameter") == 1.0
    n = NormalDistribution(mean=1.0, std=0.2)
    # (Phi(1) - Phi(-1)) / Phi(5): the truncation at r > 0 renormalises
    assert n.fraction_within(0.8, 1.2) == pytest.approx(0.682689492137 / stats.norm.cdf(5.0),
                                                        rel=1e-11)
    assert n.fraction_within(0.8, 1.2, weighting="volume") < n.fraction_within(1.0, 1.4,
                                                                               weighting="volume")
    with pytest.raises(ParameterError, match="size"):
        n.fraction_within(1, 2, size="width")
    with pytest.raises(ParameterError, match="window"):
        n.fraction_within(2, 1)


# -- bimodal (Appendix 1, flag 4) ----------------------------------------------------------------

def test_bimodal_reproduces_appendix_1_radii():
    # Appendix 1: n = 3000, ns = 600 small with ra = rs/rl = 0.5:
    # small = n ra / (ns ra + n - ns) = 1500/2700, large = n / (ns ra + n - ns) = 3000/2700.
    d = BimodalDistribution(radius=1.0, size_ratio=0.5, number_fraction=600 / 3000)
    assert d.small_radius == pytest.approx(1500 / 2700, rel=1e-15)
    assert d.large_radius == pytest.approx(3000 / 2700, rel=1e-15)
    assert d.mean == pytest.approx(1.0, rel=1e-15)
    large = BimodalDistribution(radius=2.0, size_ratio=0.25, radius_of="large")
    assert (large.small_radius, large.large_radius) == (0.5, 2.0)


def test_bimodal_sample_draws_each_particle_small_with_the_number_fraction():
    d = BimodalDistribution(radius=1.0, size_ratio=0.5, number_fraction=0.2)
    x = d.sample(3000, np.random.default_rng(SEED))
    small = np.count_nonzero(x == d.small_radius)
    assert small + np.count_nonzero(x == d.large_radius) == 3000
    assert abs(small - 600) < 4 * math.sqrt(3000 * 0.2 * 0.8)  # binomial, as Appendix 1


def test_bimodal_with_one_size_is_equal():
    for d in (BimodalDistribution(size_ratio=1.0), BimodalDistribution(number_fraction=0.0),
              BimodalDistribution(number_fraction=1.0, radius=2.0)):
        assert len(d.atoms()[0]) == 1 and d.std == 0.0


# -- mixture (thesis 6.1.3, Figure 6.10) ---------------------------------------------------------

def test_thesis_mixture_draws_exactly_its_counts():
    d = _thesis_mixture()
    np.testing.assert_array_equal(d.component_counts(3000), [2400, 600])
    np.testing.assert_array_equal(d.component_counts(1000), [800, 200])
    np.testing.assert_array_equal(d.component_counts(7), [6, 1])  # 5.6, 1.4: largest remainder
    x = d.sample(3000, np.random.default_rng(SEED))
    # 16.25 um radius lies 4.75 std from both components (P ~ 1e-6 each side).
    assert np.count_nonzero(x < 16.25 * UM) == 2400
    assert not np.all(np.diff(x < 16.25 * UM) == 0)  # shuffled, not in component order


def test_thesis_mixture_mean_and_window_fraction():
    d = _thesis_mixture()
    # mean diameter 0.8 * 23 + 0.2 * 42 = 26.8 um
    assert 2 * d.mean == pytest.approx(26.8 * UM, rel=1e-9)
    # Outside 20-45 um diameter: 0.8 Phi(-1.5) + 0.2 Phi(-1.5) = 6.68 % (thesis: "less than
    # 6 %" in its one sample of 3 000).
    outside = 1 - d.fraction_within(20 * UM, 45 * UM, size="diameter")
    assert outside == pytest.approx(stats.norm.cdf(-1.5), rel=1e-6)


def test_weighted_mixture_is_the_weighted_sum_of_its_components():
    d = CONTINUOUS["mixture-weights"]()
    a, b = d.component_models
    r = np.linspace(0.2, 3.0, 11)
    np.testing.assert_allclose(d.pdf(r), 0.3 * a.pdf(r) + 0.7 * b.pdf(r), rtol=1e-14)
    np.testing.assert_allclose(d.cdf(r), 0.3 * a.cdf(r) + 0.7 * b.cdf(r), rtol=1e-14)
    assert d.moment(3) == pytest.approx(0.3 * a.moment(3) + 0.7 * b.moment(3), rel=1e-14)


def test_mixture_components_may_be_objects_of_any_kind_even_mixtures():
    inner = MixtureDistribution(components=[{"distribution": EqualDistribution(radius=1.0),
                                             "weight": 1.0}])
    outer = MixtureDistribution(components=[
        {"distribution": inner, "weight": 1.0},
        {"name": "bimodal", "weight": 1.0, "radius": 2.0, "size_ratio": 0.5}])
    assert outer.mean == pytest.approx(0.5 * 1.0 + 0.5 * 2.0)
    assert pickle.loads(pickle.dumps(outer)) == outer


def test_mixture_of_equals_with_counts_is_an_exact_two_size_powder():
    d = MixtureDistribution(components=[{"name": "equal", "count": 600, "radius": 0.5},
                                        {"name": "equal", "count": 2400, "radius": 1.0}])
    x = d.sample(3000, np.random.default_rng(SEED))
    assert np.count_nonzero(x == 0.5) == 600
    assert _gof(d, x)[2] == pytest.approx(1.0)


# -- the study -----------------------------------------------------------------------------------

def _study_scene(**parameters):
    return {"study": "size-distribution", "seed": 7,
            "models": {"distribution": [
                {"name": "normal", "mean": 1.0, "std": 0.2},
                {"name": "bimodal", "size_ratio": 0.5, "number_fraction": 0.2},
                {"name": "mixture", "label": "two normals", "components": [
                    {"name": "normal", "count": 80, "mean": 1.0, "std": 0.1, "label": "fine"},
                    {"name": "normal", "count": 20, "mean": 2.0, "std": 0.1,
                     "label": "coarse"}]}]},
            "parameters": {"n_samples": 500, "num_radii": 50, **parameters}}


def test_study_dataset_round_trips_through_an_archive(tmp_path):
    ds = solderpaste.run(_study_scene(window=[1.6, 2.4], stencil_thickness=5.0))
    assert ds.sizes["distribution"] == 3 and ds.sizes["weighting"] == 2
    assert ds.sizes["radius"] == 50 and list(ds["component"].values) == ["fine", "coarse"]
    group = io.save(ds, tmp_path / "d.nc")
    xr.testing.assert_identical(io.open_study(tmp_path / "d.nc", group), ds)


def test_study_values_are_the_models_values():
    ds = solderpaste.run(_study_scene())
    normal = NormalDistribution(mean=1.0, std=0.2)
    row = ds.sel(distribution="normal(mean=1, std=0.2)")
    np.testing.assert_allclose(row["cumulative_probability"].sel(weighting="number"),
                               normal.cdf(ds["radius"].values), rtol=1e-14)
    assert float(row["mean_radius"].sel(weighting="volume")) == pytest.approx(
        normal.volume_weighted().mean)
    assert float(row["goodness_of_fit_p_value"]) > 0.01
    # the mixture's components sum to its density
    mix = ds.sel(distribution="two normals")
    np.testing.assert_allclose(mix["component_density"].sum("component"),
                               mix["probability_density"].sel(weighting="number"), rtol=1e-12)


def test_study_sampling_depends_only_on_the_scene_seed():
    a = solderpaste.run(_study_scene())
    b = solderpaste.run(_study_scene())
    xr.testing.assert_identical(a["sample_density"], b["sample_density"])


def test_study_computes_only_what_is_wanted():
    scene = _study_scene()
    scene["outputs"] = {"variables": ["mean_radius"]}
    ds = solderpaste.run(scene)
    assert "mean_radius" in ds and "sample_density" not in ds and "band_fraction" not in ds


def test_a_normal_far_from_its_truncation_has_no_density_there_and_no_warning():
    # mean/std = 1e160: z^2 at r = 0 overflowed in the density, whose RuntimeWarning leaked
    # from the constructor's moment check (a fuzz run in CI); exp(-inf) = 0 is the answer.
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        d = solderpaste.load("distribution", "normal", mean=1e100, std=1e-60)
        assert d.pdf(0.0) == 0.0 and d.mean == 1e100


def test_study_keeps_the_whole_classification_not_only_the_type():
    # A narrow powder of diameters 33 +- 3 um is type 4, qualifies for type 3 too, and has
    # 7.9 % by mass above 38 um: the study kept only the type and the band fractions, so the
    # oversize and the coarser type were in the classification's words but not in the Dataset.
    scene = {"study": "size-distribution", "seed": 1,
             "models": {"distribution": [{"name": "normal", "mean": "16.5 um",
                                          "std": "1.5 um"},
                                         {"name": "normal", "mean": 1.0, "std": 0.2}]},
             "parameters": {"n_samples": 0, "num_radii": 20}}
    ds = solderpaste.run(scene)
    kind = NormalDistribution(mean=16.5e-6, std=1.5e-6).powder_type()
    row = ds.isel(distribution=0)
    assert int(row["powder_type"]) == kind.type == 4
    assert float(row["fraction_above_type"]) == pytest.approx(kind.fraction_above, rel=1e-12)
    assert float(row["fraction_above_type"]) == pytest.approx(0.079, abs=5e-4)
    assert float(row["fraction_below_type"]) == pytest.approx(kind.fraction_below, rel=1e-12)
    assert row["band_qualifies"].sel(powder_type_band=3) == 1
    assert row["band_qualifies"].sel(powder_type_band=4) == 1
    assert row["band_qualifies"].sel(powder_type_band=5) == 0
    assert str(row["powder_classification"].values) == str(kind)
    # the scale-free powder has no type: no fractions beside it, and a classification saying so
    other = ds.isel(distribution=1)
    assert int(other["powder_type"]) == 0 and np.isnan(float(other["fraction_above_type"]))
    assert str(other["powder_classification"].values).startswith("no J-STD-005 type")
    assert int(other["band_qualifies"].sum()) == 0
