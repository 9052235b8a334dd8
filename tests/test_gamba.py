"""Gamba's analytical estimates (thesis 5.2.1, (5.2)-(5.4)): the stored values against mpmath
to 30 digits, the cubature rules against them, the gamba-estimate study and its figure, and
the refusals."""

from __future__ import annotations

import itertools
import math
import time

import mpmath
import numpy as np
import pytest
import xarray as xr

import solderpaste
from solderpaste import io
from solderpaste.core.errors import ParameterError, SceneError
from solderpaste.packing import gamba
from solderpaste.studies import gamba as gamba_study

SMALL = {"order": [1, 2, 4, 8, 12], "tolerance": [1e-2, 1e-6], "repeats": 1}


@pytest.fixture(scope="module")
def small():
    """The study at SMALL, run once for the tests that only read it."""
    return solderpaste.run({"study": "gamba-estimate", "parameters": SMALL})


# -- mpmath references ---------------------------------------------------------------------------
def _mp_gauss_legendre(n: int, a, b):
    """Gauss-Legendre nodes and weights on [a, b] at mpmath's precision: numpy's nodes refined
    by Newton's method on the Legendre recurrence."""
    out = []
    for guess in np.polynomial.legendre.leggauss(n)[0]:
        x = mpmath.mpf(float(guess))
        for _ in range(4):
            p0, p1 = mpmath.mpf(1), x
            for k in range(2, n + 1):
                p0, p1 = p1, ((2 * k - 1) * x * p1 - (k - 1) * p0) / k
            dp = n * (x * p1 - p0) / (x * x - 1)
            x -= p1 / dp
        half = (b - a) / 2
        out.append((a + half * (x + 1), half * 2 / ((1 - x * x) * dp * dp)))
    return out


def _mp_angle_integral(power: int, n: int = 24):
    """The integral over the angles [pi/3, pi/2]^3 of f (power 1) or 1/f (-1), by product
    Gauss-Legendre (24 points per axis reach 1e-36; the integrand is symmetric, so each
    unordered triple of nodes is evaluated once)."""
    c = [(mpmath.cos(t), w) for t, w in _mp_gauss_legendre(n, mpmath.pi / 3, mpmath.pi / 2)]
    total = mpmath.mpf(0)
    for i, j, k in itertools.combinations_with_replacement(range(n), 3):
        copies = 6 if i < j < k else (1 if i == j == k else 3)
        (x, wx), (y, wy), (z, wz) = c[i], c[j], c[k]
        gram = (1 - x * x) * (1 - y * y) - (z - x * y) ** 2
        total += copies * wx * wy * wz * (mpmath.sqrt(gram) if power > 0
                                          else 1 / mpmath.sqrt(gram))
    return total


def _mp_cosine_integral(power: int, n: int = 24):
    """The integral over the cosines [0, 1/2]^3 of f or 1/f: in z in closed form (f^2 is
    C - (z - B)^2, C = (1 - x^2)(1 - y^2), B = xy), in x and y by Gauss-Legendre."""
    half = mpmath.mpf(1) / 2
    nodes = _mp_gauss_legendre(n, mpmath.mpf(0), half)
    total = mpmath.mpf(0)
    for (x, wx), (y, wy) in itertools.product(nodes, nodes):
        c, b = (1 - x * x) * (1 - y * y), x * y
        root = mpmath.sqrt(c)
        if power > 0:
            def primitive(u):
                return (u * mpmath.sqrt(c - u * u) + c * mpmath.asin(u / root)) / 2
        else:
            def primitive(u):
                return mpmath.asin(u / root)
        total += wx * wy * (primitive(half - b) - primitive(-b))
    return total


def _mp_density(estimate: str):
    pi, sixth = mpmath.pi, mpmath.pi / 6
    return {"two-dimensional": lambda: pi ** 2 / 12,
            "as-printed": lambda: 4 * pi / 3 * _mp_cosine_integral(1),
            "cosine-volume": lambda: pi / (48 * _mp_cosine_integral(1)),
            "cosine-density": lambda: 4 * pi / 3 * _mp_cosine_integral(-1),
            "angle-volume": lambda: sixth ** 4 / _mp_angle_integral(1),
            "angle-density": lambda: _mp_angle_integral(-1) / sixth ** 2}[estimate]()


@pytest.mark.parametrize("estimate", gamba.ESTIMATES)
def test_the_stored_digits_are_the_mpmath_value_to_30_digits(estimate):
    with mpmath.workdps(36):
        exact = _mp_density(estimate)
        stored = mpmath.mpf(gamba.REFERENCE_DIGITS[estimate])
        assert len(gamba.REFERENCE_DIGITS[estimate]) == 32  # "0." and 30 digits
        assert abs(stored - exact) <= mpmath.mpf("5.01e-31")  # correctly rounded


def test_the_stored_integral_is_mpmath_to_30_digits():
    with mpmath.workdps(36):
        assert abs(mpmath.mpf(gamba.INTEGRAL_DIGITS) - _mp_cosine_integral(1)) \
            <= mpmath.mpf("5.01e-31")


# -- the closed and near-closed values ------------------------------------------------------------
def test_gamba_2d_is_pi_squared_over_12():
    assert gamba.gamba_2d() == math.pi ** 2 / 12
    assert round(gamba.gamba_2d(), 4) == 0.8225  # (5.3)


def test_the_default_averaging_gives_the_quoted_0596_and_the_printed_formula_does_not():
    assert gamba.DEFAULT_AVERAGING == "cosine-density"
    assert round(gamba.gamba_3d(), 3) == 0.596  # thesis 5.2.1 B
    assert round(gamba.gamba_3d("angle-volume"), 3) == 0.596
    assert round(gamba.gamba_3d("as-printed"), 4) == 0.4618  # (5.4) as printed, with 2xyz
    for averaging in ("as-printed", "cosine-volume", "angle-density"):
        assert round(gamba.gamba_3d(averaging), 3) != 0.596


def test_the_as_printed_value_is_four_thirds_pi_times_the_integral():
    integral = float(gamba.INTEGRAL_DIGITS)
    assert gamba.gamba_3d("as-printed") == pytest.approx(4 * math.pi / 3 * integral, rel=1e-15)
    assert gamba.gamba_3d("cosine-volume") == pytest.approx(math.pi / (48 * integral),
                                                             rel=1e-15)


@pytest.mark.parametrize("averaging", gamba.AVERAGINGS)
def test_gamba_3d_is_the_stored_value_as_a_double(averaging):
    assert gamba.gamba_3d(averaging) == float(gamba.REFERENCE_DIGITS[averaging])


def test_the_study_names_the_same_estimates_as_the_module():
    assert gamba_study._ESTIMATES == gamba.ESTIMATES
    assert gamba.DEFAULT_AVERAGING in gamba.AVERAGINGS


# -- the cubature rules ---------------------------------------------------------------------------
@pytest.mark.parametrize("estimate", gamba.ESTIMATES)
def test_gauss_legendre_reaches_the_reference_to_rounding(estimate):
    reference = gamba.reference_density(estimate)
    for order in (12, 16, 48):
        got = gamba.gauss_legendre(estimate, order)
        assert got.density == pytest.approx(reference, rel=3e-15, abs=0)
        assert got.evaluations == order ** (1 if estimate == "two-dimensional" else 3)
        assert math.isnan(got.error_estimate) and got.converged


@pytest.mark.parametrize("estimate", gamba.ESTIMATES)
def test_the_gauss_legendre_error_falls_with_the_order(estimate):
    reference = gamba.reference_density(estimate)
    errors = [abs(gamba.gauss_legendre(estimate, n).density / reference - 1)
              for n in (1, 2, 3, 4, 6)]
    assert all(later < earlier / 5 for earlier, later in zip(errors, errors[1:])), errors
    assert errors[0] > 1e-2


@pytest.mark.parametrize("estimate", gamba.ESTIMATES)
def test_quadpack_meets_its_tolerance_at_the_first_pass(estimate):
    reference = gamba.reference_density(estimate)
    for tolerance in (1e-2, 1e-10):
        got = gamba.quadpack(estimate, tolerance)
        assert got.density == pytest.approx(reference, rel=2e-15, abs=0)
        assert got.converged and got.error_estimate < 1e-13
        assert got.evaluations == (21 if estimate == "two-dimensional" else 21 ** 3)


@pytest.mark.parametrize("averaging", gamba.AVERAGINGS)
def test_genz_malik_error_falls_with_the_tolerance_and_stays_near_it(averaging):
    from scipy import integrate

    if not hasattr(integrate, "cubature"):
        pytest.skip("scipy.integrate.cubature needs scipy 1.15")
    reference = gamba.reference_density(averaging)
    errors = []
    for tolerance in (1e-4, 1e-6, 1e-8):
        got = gamba.genz_malik(averaging, tolerance)
        errors.append(abs(got.density / reference - 1))
        assert got.converged and got.error_estimate <= tolerance
        assert errors[-1] <= 3 * tolerance
    assert errors[0] > errors[1] > errors[2]


def test_cubature_dispatches_to_each_rule():
    for rule, func, option in (("gauss-legendre", gamba.gauss_legendre, 6),
                               ("quadpack", gamba.quadpack, 1e-6)):
        got = gamba.cubature("angle-volume", rule, order=6, tolerance=1e-6)
        expected = func("angle-volume", option)
        assert (got.density, got.evaluations) == (expected.density, expected.evaluations)


# -- the cell volume ------------------------------------------------------------------------------
def test_the_cell_volume_keeps_its_accuracy_for_nearly_coplanar_edges():
    alpha, beta, gamma = 1.0, 1.0, 2.0 - 1e-12
    with mpmath.workdps(50):
        a, b, c = (mpmath.cos(mpmath.mpf(v)) for v in (alpha, beta, gamma))
        exact = float(mpmath.sqrt(1 - a * a - b * b - c * c + 2 * a * b * c))
    got = float(gamba.parallelepiped_volume(alpha, beta, gamma))
    assert got == pytest.approx(exact, rel=1e-14)
    ca, cb, cc = math.cos(alpha), math.cos(beta), math.cos(gamma)
    cosine_form = math.sqrt(1 - ca * ca - cb * cb - cc * cc + 2 * ca * cb * cc)
    assert abs(cosine_form / exact - 1) > 1e-6  # why the product form is used


def test_the_cell_volume_of_the_cube_and_of_the_regular_corner():
    volume = gamba.parallelepiped_volume([math.pi / 2, math.pi / 3], [math.pi / 2, math.pi / 3],
                                         [math.pi / 2, math.pi / 3])
    np.testing.assert_allclose(volume, [1.0, math.sqrt(0.5)], rtol=1e-15)
    assert gamba.parallelepiped_volume(0.0, 0.0, 0.0) == 0.0  # three edges on one line


# -- the study ------------------------------------------------------------------------------------
def test_the_study_round_trips_through_an_archive(small, tmp_path):
    ds = small
    group = io.save(ds, tmp_path / "gamba.nc")
    xr.testing.assert_identical(io.open_study(tmp_path / "gamba.nc", group), ds)
    for name, var in ds.variables.items():
        assert "long_name" in var.attrs, name
    assert ds["estimate"].values.tolist() == list(gamba.ESTIMATES)
    assert ds["gauss_legendre_error"].dims == ("estimate", "order")
    assert ds["genz_malik_error"].dims == ("estimate", "tolerance")


def test_the_study_compares_each_rule_with_the_stored_values(small):
    ds = small
    np.testing.assert_array_equal(ds["packing_density"].values,
                                  [gamba.reference_density(e) for e in gamba.ESTIMATES])
    got = ds["gauss_legendre_density"].sel(estimate="cosine-density", order=4).item()
    assert got == gamba.gauss_legendre("cosine-density", 4).density
    error = ds["gauss_legendre_error"].sel(estimate="cosine-density", order=4).item()
    assert error == pytest.approx(abs(got / gamba.gamba_3d() - 1), rel=1e-12)
    assert ds["gauss_legendre_evaluations"].sel(estimate="angle-volume").values.tolist() \
        == [1, 8, 64, 512, 1728]
    assert ds["gauss_legendre_evaluations"].sel(estimate="two-dimensional").values.tolist() \
        == [1, 2, 4, 8, 12]
    assert np.all(ds["gauss_legendre_error"].sel(order=12) < 3e-15)
    assert np.all(ds["quadpack_error"] < 2e-15)
    two_d = ds["genz_malik_error"].sel(estimate="two-dimensional")
    assert np.isnan(two_d).all()  # a one-dimensional integral: not the rule's
    assert np.isfinite(ds["genz_malik_error"].sel(estimate="as-printed")).all()
    assert np.all(ds["gauss_legendre_wall_time"] > 0) and np.all(ds["quadpack_wall_time"] > 0)
    assert ds.attrs["default_averaging"] == "cosine-density"


def test_the_study_runs_only_the_rules_asked_for():
    ds = solderpaste.run({"study": "gamba-estimate", "parameters": SMALL,
                          "outputs": {"variables": ["gauss_legendre_error",
                                                    "gauss_legendre_wall_time"]}})
    assert set(ds.data_vars) == {"gauss_legendre_error", "gauss_legendre_wall_time"}
    assert ds.attrs["rules"] == "gauss-legendre"


def test_the_timing_leaves_out_the_first_call_and_loops_short_calls():
    calls = []

    def call():
        calls.append(None)
        if len(calls) == 1:
            time.sleep(0.2)  # a first call that imports
        return len(calls)

    result, seconds = gamba_study._timed(call, 1)  # one repeat: no best-of to hide it
    assert result == 1 and seconds < 0.01
    assert len(calls) > 3  # a call of microseconds is looped within each timing


def test_the_figure_draws_exact_zeros_at_the_axis_floor(small):
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    from solderpaste.plot import draw

    ds = small
    fig = draw(ds, "work-precision")
    assert len(fig.axes) == 3
    gauss = fig.axes[0]
    floor = gauss.get_ylim()[0]
    errors = np.concatenate([np.ravel(ds[f"{r}_error"].values)
                             for r in ("gauss_legendre", "quadpack", "genz_malik")])
    smallest = errors[np.isfinite(errors) & (errors > 0)].min()
    assert floor == 10.0 ** (math.floor(math.log10(smallest)) - 1)
    zeros = int((ds["gauss_legendre_error"] == 0).sum())
    assert zeros > 0  # the two-dimensional estimate is exact from 8 points
    marks = [line for line in gauss.lines if line.get_marker() == "v" and len(line.get_ydata())]
    assert sum(len(m.get_ydata()) for m in marks) == zeros
    assert all(y == floor for m in marks for y in m.get_ydata())
    legend = [t.get_text() for t in gauss.get_legend().get_texts()]
    assert any("exactly 0" in t and "axis floor" in t for t in legend)
    assert "cosine-density (default)" in legend
    plt.close(fig)


# -- refusals -------------------------------------------------------------------------------------
@pytest.mark.parametrize("call, words", [
    (lambda: gamba.gamba_3d("cosine"), ["'cosine'", "'cosine-density'", "gamba_2d"]),
    (lambda: gamba.gamba_3d("two-dimensional"), ["'two-dimensional'", "gamba_2d"]),
    (lambda: gamba.gauss_legendre("angle", 4), ["estimate 'angle'", "'angle-volume'"]),
    (lambda: gamba.gauss_legendre("as-printed", 0), ["order 0", "[1, 200]"]),
    (lambda: gamba.gauss_legendre("as-printed", 2.5), ["order 2.5", "whole number"]),
    (lambda: gamba.gauss_legendre("as-printed", 201), ["order 201", "[1, 200]"]),
    (lambda: gamba.quadpack("as-printed", 1e-14), ["tolerance 1e-14", "[1e-12, 0.1]"]),
    (lambda: gamba.genz_malik("two-dimensional", 1e-6), ["one-dimensional", "quadpack"]),
    (lambda: gamba.cubature("as-printed", "simpson"), ["rule 'simpson'", "'genz-malik'"]),
    (lambda: gamba.parallelepiped_volume(0.1, 0.2, 3.0), ["(0.1, 0.2, 3.0)", "sum"]),
    (lambda: gamba.parallelepiped_volume(4.0, 1.0, 1.0), ["4.0", "[0, pi]"]),
    (lambda: gamba.parallelepiped_volume(float("nan"), 1.0, 1.0), ["nan", "[0, pi]"]),
])
def test_bad_input_is_refused_naming_the_value_and_what_is_allowed(call, words):
    with pytest.raises(ParameterError) as info:
        call()
    for word in words:
        assert word in str(info.value), str(info.value)


@pytest.mark.parametrize("parameters, words", [
    ({"estimate": ["gamba"]}, ["'estimate'", "'gamba'", "'cosine-density'"]),
    ({"estimate": "cosine"}, ["'estimate'", "'cosine'", "'angle-volume'"]),
    ({"order": [0, 4]}, ["'order'", "0", "[1, 200]"]),
    ({"tolerance": [1e-14]}, ["'tolerance'", "1e-14", "[1e-12, 0.1]"]),
    ({"repeats": 0}, ["'repeats'", "0"]),
])
def test_a_bad_scene_is_refused_before_any_work(parameters, words):
    with pytest.raises(SceneError) as info:
        solderpaste.run({"study": "gamba-estimate", "parameters": {**SMALL, **parameters}})
    for word in words:
        assert word in str(info.value), str(info.value)
