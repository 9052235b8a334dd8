"""Conformance tests of the solderpaste-farris plugin: discovery, loading, the physics of
Farris (1968), accuracy near the divergence, validation, the error policy, xarray, pickling.

Run after ``pip install -e plugins/solderpaste-farris``:

    python -m pytest plugins/solderpaste-farris/tests -q
"""

from __future__ import annotations

import doctest
import importlib.util
import json
import pickle
import subprocess
import sys
import types
from fractions import Fraction
from importlib import metadata
from pathlib import Path

import numpy as np
import pytest

import solderpaste
import solderpaste_farris
import solderpaste_farris.plugin
from solderpaste import ParameterError, PluginWarning
from solderpaste.core.hookspecs import Provides, hookimpl
from solderpaste.core.registry import Registry
from solderpaste.core.viscosity import ViscosityModel
from solderpaste.testing import registered

DISTRIBUTION = "solderpaste-farris"
PLUGIN_ROOT = Path(__file__).resolve().parents[1]
EPS = np.finfo(float).eps

COMPOSITIONS = [(0.7, 0.3), (0.75, 0.25), (0.5, 0.5), (0.9, 0.1), (0.1, 0.9),
                (0.6, 0.3, 0.1), (0.5, 0.2, 0.2, 0.1)]
PHI_MS = [0.37, 0.6, 0.637, 0.74, 1.0]


def _installed() -> bool:
    try:
        metadata.distribution(DISTRIBUTION)
    except metadata.PackageNotFoundError:
        return False
    return True


def farris(**params):
    return solderpaste.load("viscosity", "farris", **params)


# -- independent references --------------------------------------------------------------------
def kd_closed_form(phi, phi_m, intrinsic=2.5):
    """Krieger-Dougherty (1 - phi/phi_m)^(-[eta] phi_m), with 1 - phi/phi_m as the exact
    difference (phi_m - phi)/phi_m."""
    phi = np.asarray(phi, dtype=float)
    return ((phi_m - phi) / phi_m) ** (-intrinsic * phi_m)


def direct_product(phi, phi_m, fractions, intrinsic=2.5):
    """The product rule written out directly, class by class, in plain float arithmetic."""
    eta = 1.0
    coarser = 0.0
    for xi in fractions:
        phi_i = xi * phi / (1.0 - phi * coarser)
        eta *= (1.0 - phi_i / phi_m) ** (-intrinsic * phi_m)
        coarser += xi
    return eta


def mp_log_eta(phi, phi_m, fractions, intrinsic=2.5):
    """ln eta_r at 50 digits from the exact values of the float inputs."""
    import mpmath as mp

    with mp.workdps(50):
        phi, phi_m = mp.mpf(float(phi)), mp.mpf(float(phi_m))
        coarser, total = mp.mpf(0), mp.mpf(0)
        for xi in map(mp.mpf, fractions):
            total += mp.log(1 - xi * phi / (1 - phi * coarser) / phi_m)
            coarser += xi
        return -mp.mpf(intrinsic) * phi_m * total


# -- discovery and loading ---------------------------------------------------------------------
@pytest.mark.skipif(not _installed(), reason="needs `pip install -e plugins/solderpaste-farris`")
def test_discovered_through_entry_point():
    eps = [ep for ep in metadata.entry_points(group="solderpaste") if ep.name == "farris"]
    assert [ep.value for ep in eps] == ["solderpaste_farris.plugin"]
    (entry,) = [e for e in solderpaste.registry("viscosity") if e.name == "farris"]
    assert entry.distribution == DISTRIBUTION
    assert entry.version == metadata.version(DISTRIBUTION) == solderpaste_farris.__version__
    assert entry.target == "solderpaste_farris.model:FarrisModel"
    assert entry.plugin == "farris"
    assert entry.summary


def test_plugin_module_imports_nothing_heavy():
    # A fresh interpreter: answering the hook must import neither numpy nor the model module.
    code = (
        "import sys; sys.path.insert(0, sys.argv[1])\n"
        "import solderpaste_farris.plugin as p\n"
        "(item,) = p.solderpaste_register()\n"
        "heavy = [m for m in ('numpy', 'solderpaste_farris.model') if m in sys.modules]\n"
        "assert not heavy, heavy\n"
        "print(item.kind, item.name, item.target)\n"
    )
    if _installed():  # and listing through the real registry imports no implementation
        code += ("import solderpaste\n"
                 "assert 'farris' in [e.name for e in solderpaste.registry('viscosity')]\n"
                 "assert 'solderpaste_farris.model' not in sys.modules\n")
    out = subprocess.run([sys.executable, "-c", code, str(PLUGIN_ROOT)], capture_output=True,
                         text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["viscosity", "farris", "solderpaste_farris.model:FarrisModel"]


def test_load_bimodal():
    model = farris(fractions=[0.7, 0.3])
    assert isinstance(model, ViscosityModel)
    assert type(model).__name__ == "FarrisModel" and model.name == "farris"
    assert model.fractions == (0.7, 0.3) and model.intrinsic_viscosity == 2.5
    eta = model.relative_viscosity(0.5, 0.6)
    assert isinstance(eta, float)
    assert eta == pytest.approx(direct_product(0.5, 0.6, (0.7, 0.3)), rel=1e-14)
    attrs = model.to_attrs()
    assert attrs["model_name"] == "farris"
    assert json.loads(attrs["model_parameters"]) == {"fractions": [0.7, 0.3],
                                                     "intrinsic_viscosity": 2.5}


def test_registered_fixture_route():
    # The route of a plugin author's own tests before (or without) installing: register a
    # module object for the length of a block.
    fixture = types.ModuleType("farris_fixture_plugin")

    @hookimpl
    def solderpaste_register():
        return [Provides("viscosity", "farris-fixture", "solderpaste_farris.model:FarrisModel",
                         "the Farris model under a second name")]

    fixture.solderpaste_register = solderpaste_register
    want = farris(fractions=[0.7, 0.3]).relative_viscosity(0.5, 0.6)
    with registered(fixture, distribution="farris-fixture", version="9.9"):
        (entry,) = [e for e in solderpaste.registry("viscosity") if e.name == "farris-fixture"]
        assert (entry.distribution, entry.version) == ("farris-fixture", "9.9")
        model = solderpaste.load("viscosity", "farris-fixture", fractions=[0.7, 0.3])
        assert model.relative_viscosity(0.5, 0.6) == want
    assert "farris-fixture" not in [e.name for e in solderpaste.registry("viscosity")]

    # The real plugin module the same way: listed with the distribution given.
    with registered(solderpaste_farris.plugin, distribution=DISTRIBUTION,
                    version=solderpaste_farris.__version__):
        (entry,) = [e for e in solderpaste.registry("viscosity") if e.name == "farris"]
        assert entry.distribution == DISTRIBUTION


def test_taken_name_is_refused_with_a_warning_and_the_first_kept():
    impostor = types.ModuleType("farris_impostor")

    @hookimpl
    def solderpaste_register():
        return [Provides("viscosity", "farris", "nowhere:Nothing", "an impostor")]

    impostor.solderpaste_register = solderpaste_register
    plugins = [(solderpaste_farris.plugin, "farris", DISTRIBUTION, "0.1.0"),
               (impostor, "impostor", "impostor-dist", "1.0")]
    with pytest.warns(PluginWarning, match="already taken"):
        reg = Registry(entry_points=[], extra_plugins=plugins)
    assert reg.get("viscosity", "farris").distribution == DISTRIBUTION


# -- physics -----------------------------------------------------------------------------------
PHI_GRID = np.concatenate([np.linspace(0.0, 0.59, 60), 0.6 - np.logspace(-2, -15, 14),
                           [np.nextafter(0.6, 0.0)]])


def test_one_fraction_is_krieger_dougherty_closed_form():
    model = farris()
    assert model.fractions == (1.0,)
    assert model.max_solid_fraction(0.6) == 0.6
    np.testing.assert_allclose(model.relative_viscosity(PHI_GRID, 0.6),
                               kd_closed_form(PHI_GRID, 0.6), rtol=1e-14, atol=0)
    three = farris(intrinsic_viscosity=3.0)
    np.testing.assert_allclose(three.relative_viscosity(PHI_GRID * 0.5 / 0.6, 0.5),
                               kd_closed_form(PHI_GRID * 0.5 / 0.6, 0.5, 3.0), rtol=1e-14)


@pytest.mark.skipif(importlib.util.find_spec("solderpaste.viscosity.closed_form") is None,
                    reason="the core's krieger-dougherty (solderpaste.viscosity.closed_form) "
                           "is not written yet")
def test_one_fraction_is_core_krieger_dougherty():
    kd = solderpaste.load("viscosity", "krieger-dougherty")
    model = farris()
    for phi_m in (0.37, 0.6, 0.74, 1.0):
        phi = PHI_GRID * phi_m / 0.6
        np.testing.assert_allclose(model.relative_viscosity(phi, phi_m),
                                   kd.relative_viscosity(phi, phi_m), rtol=1e-14, atol=0)
        np.testing.assert_allclose(model.log_relative_viscosity(phi, phi_m),
                                   kd.log_relative_viscosity(phi, phi_m), rtol=1e-14, atol=1e-300)
        assert model.max_solid_fraction(phi_m) == kd.max_solid_fraction(phi_m)


@pytest.mark.parametrize("fractions", COMPOSITIONS)
def test_product_rule_against_direct_computation(fractions):
    model = farris(fractions=fractions)
    for phi_m in (0.6, 0.74):
        phi = np.linspace(0.0, 0.9 * model.max_solid_fraction(phi_m), 40)
        want = np.array([direct_product(p, phi_m, fractions) for p in phi])
        np.testing.assert_allclose(model.relative_viscosity(phi, phi_m), want, rtol=1e-12)


@pytest.mark.parametrize("fractions", COMPOSITIONS)
def test_class_fractions_fill_the_volume(fractions):
    # 1 - phi = prod_i (1 - phi_i): each class fills part of what the coarser ones leave.
    phi = np.linspace(0.0, 0.95, 20)
    phi_i = farris(fractions=fractions).class_solid_fractions(phi)
    assert phi_i.shape == (len(fractions), phi.size)
    np.testing.assert_allclose(np.prod(1.0 - phi_i, axis=0), 1.0 - phi, rtol=1e-14)
    np.testing.assert_allclose(phi_i[0], fractions[0] * phi, rtol=1e-15)


@pytest.mark.parametrize("fractions", [(0.7, 0.3), (0.75, 0.25), (0.5, 0.5), (0.6, 0.3, 0.1)])
def test_multimodal_is_less_viscous_than_unimodal(fractions):
    phi = np.linspace(0.05, 0.59, 55)
    multi = farris(fractions=fractions).relative_viscosity(phi, 0.6)
    uni = farris().relative_viscosity(phi, 0.6)
    assert np.all(multi < uni)
    assert multi[-1] < 0.1 * uni[-1]  # and by far, near the unimodal divergence


# -- the divergence ----------------------------------------------------------------------------
def test_divergence_moves_above_phi_m():
    model = farris(fractions=[0.7, 0.3])
    # class 1 jams at 0.6/0.7 = 0.857, class 2 at 0.6/(0.3 + 0.6*0.7) = 0.833: the latter
    assert model.max_solid_fraction(0.6) == pytest.approx(0.6 / 0.72, rel=1e-15)
    assert np.isfinite(model.relative_viscosity(0.7, 0.6))
    with pytest.raises(ParameterError, match="outside the domain"):
        farris().relative_viscosity(0.7, 0.6)
    for fractions in COMPOSITIONS:
        m = farris(fractions=fractions)
        for phi_m in PHI_MS[:-1]:
            assert m.max_solid_fraction(phi_m) > phi_m


def test_max_solid_fraction_is_vectorised():
    model = farris(fractions=[0.6, 0.3, 0.1])
    pm = np.array([[0.37, 0.5, 0.6], [0.637, 0.74, 1.0]])
    limits = model.max_solid_fraction(pm)
    assert isinstance(limits, np.ndarray) and limits.shape == pm.shape
    assert limits.tolist() == [[model.max_solid_fraction(float(p)) for p in row] for row in pm]
    formula = np.min([pm / (xi + pm * s) for xi, s in ((0.6, 0.0), (0.3, 0.6), (0.1, 0.9))],
                     axis=0)
    np.testing.assert_allclose(limits, np.minimum(formula, 1.0), rtol=2 * EPS)
    assert model.max_solid_fraction(None) is None


@pytest.mark.parametrize("fractions", [(1.0,), *COMPOSITIONS])
def test_max_solid_fraction_is_the_exact_float_limit(fractions):
    # The limit is the smallest float where the exact numerator phi_m - phi (xi + phi_m S) of
    # 1 - phi_i/phi_m stops being positive for some class, so every phi below it is finite.
    model = farris(fractions=fractions)
    xs = [Fraction(x) for x in fractions]

    def numerators(phi, pm):
        phi, pm, out, s = Fraction(phi), Fraction(pm), [], Fraction(0)
        for xi in xs:
            out.append(pm - phi * (xi + pm * s))
            s += xi
        return out

    for pm in PHI_MS:
        limit = model.max_solid_fraction(pm)
        below = float(np.nextafter(limit, 0.0))
        assert min(numerators(below, pm)) > 0
        assert limit == 1.0 or min(numerators(limit, pm)) <= 0
        assert np.isfinite(model.log_relative_viscosity(below, pm))


@pytest.mark.parametrize("fractions", [(1.0,), *COMPOSITIONS])
def test_mpmath_agreement_near_the_divergence(fractions):
    mp = pytest.importorskip("mpmath")
    model = farris(fractions=fractions)
    for pm in PHI_MS:
        limit = model.max_solid_fraction(pm)
        last = float(np.nextafter(limit, 0.0))
        phi = np.array([limit * (1 - 10.0 ** -k) for k in range(1, 16)]
                       + [last, float(np.nextafter(last, 0.0)), 0.5 * limit, 1e-3, 1e-9])
        got_log = model.log_relative_viscosity(phi, pm)
        got = model.relative_viscosity(phi, pm)
        for p, g_log, g in zip(phi, got_log, got):
            ref = mp_log_eta(p, pm, fractions)
            # ln eta_r to a few ulps, however close to the divergence (seen: <= 1.3 eps)
            assert abs(g_log - float(ref)) <= 4 * EPS * abs(float(ref)), (p, pm)
            with mp.workdps(50):
                eta_ref = mp.exp(ref)
                rel = float(abs((mp.mpf(float(g)) - eta_ref) / eta_ref))
            # eta_r: a few ulps per class from the powers, plus |ln eta_r| eps / 2 from the
            # rounding of the exponent -[eta] phi_m, which the core's Krieger-Dougherty shares
            assert rel <= EPS * (abs(float(ref)) + 8 * len(fractions)), (p, pm, rel)


# -- validation and the error policy -----------------------------------------------------------
@pytest.mark.parametrize("bad, shown", [
    ([0.5, 0.4], "[0.5, 0.4]"),                  # sums to 0.9
    ([0.7, 0.3, 0.1], "[0.7, 0.3, 0.1]"),        # sums to 1.1
    ([1.2, -0.2], "-0.2"),                       # negative (and above 1)
    ([0.0, 1.0], "[0.0, 1.0]"),                  # an empty class
    ([], "[]"),                                  # no class at all
    ([0.5, float("nan")], "nan"),
    ("0.7, 0.3", "'0.7, 0.3'"),                  # a string, not a list
    (0.7, "0.7"),                                # a number, not a list
])
def test_bad_fractions_are_refused(bad, shown):
    with pytest.raises(ParameterError, match="'fractions'") as info:
        farris(fractions=bad)
    assert shown in str(info.value)


def test_fraction_sum_message_names_value_and_rule():
    with pytest.raises(ParameterError) as info:
        farris(fractions=[0.5, 0.4])
    text = str(info.value)
    assert "'fractions'" in text and "[0.5, 0.4]" in text
    assert "sum to 1" in text and "1e-09" in text and "0.9" in text
    farris(fractions=[0.7, 0.3 + 5e-10])  # within the tolerance


def test_bad_intrinsic_viscosity_is_refused():
    with pytest.raises(ParameterError, match="'intrinsic_viscosity'"):
        farris(intrinsic_viscosity=0.0)
    with pytest.raises(ParameterError, match="unknown parameter 'fraction'.*'fractions'"):
        farris(fraction=[1.0])


def test_errors_nan_beyond_the_limit():
    model = farris(fractions=[0.75, 0.25])
    limit = model.max_solid_fraction(0.6)
    assert limit == pytest.approx(0.8, rel=1e-15)
    phi = np.array([0.5, np.nextafter(limit, 0.0), limit, 0.95, -0.1])
    eta = model.relative_viscosity(phi, 0.6, errors="nan")
    assert np.isfinite(eta[:2]).all() and np.isnan(eta[2:]).all()
    assert np.isnan(model.relative_viscosity(0.9, 0.6, errors="nan"))
    pm = np.array([0.5, 0.6])  # the limit follows phi_m element by element
    eta = model.relative_viscosity(0.75, pm, errors="nan")
    assert np.isnan(eta[0]) and np.isfinite(eta[1])
    with pytest.raises(ParameterError, match="phi = 0.95 is outside the domain"):
        model.relative_viscosity([0.5, 0.95], 0.6)
    with pytest.raises(ParameterError, match="phi_m"):
        model.relative_viscosity(0.5)


def test_xarray_keeps_dims():
    xr = pytest.importorskip("xarray")
    model = farris(fractions=[0.7, 0.3])
    phi = xr.DataArray(np.linspace(0.0, 0.8, 9), dims="phi")
    pm = xr.DataArray([0.5, 0.6, 0.7], dims="phi_m")
    eta = model.relative_viscosity(phi, pm, errors="nan")
    assert isinstance(eta, xr.DataArray)
    assert eta.dims == ("phi", "phi_m") and eta.shape == (9, 3)
    assert eta.name == "relative_viscosity" and eta.attrs["units"] == "1"
    np.testing.assert_array_equal(
        eta.isel(phi_m=1).values, model.relative_viscosity(phi.values, 0.6, errors="nan"))
    limit = model.max_solid_fraction(pm)
    assert isinstance(limit, xr.DataArray) and limit.dims == ("phi_m",)
    np.testing.assert_array_equal(limit.values, model.max_solid_fraction(pm.values))


def test_pickles_for_process_pools():
    model = farris(fractions=[0.6, 0.3, 0.1], intrinsic_viscosity=2.7)
    model.relative_viscosity(0.5, 0.6)  # caches derived constants, which must not matter
    clone = pickle.loads(pickle.dumps(model))
    assert clone == model and hash(clone) == hash(model)
    assert clone.relative_viscosity(0.5, 0.6) == model.relative_viscosity(0.5, 0.6)
    assert clone != farris(fractions=[0.6, 0.3, 0.1])
    assert model.replace(fractions=[1.0]) == farris(intrinsic_viscosity=2.7)


def test_docstring_examples_run():
    import solderpaste_farris.model as module

    result = doctest.testmod(module, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0 and result.failed == 0


def test_a_limit_beyond_the_floats_leaves_the_cap_at_one_without_a_warning():
    # At phi_m = 1e308 the first guess phi_m / c overflowed: RuntimeWarnings leaked and the
    # NaN its splits left made the limit NaN, where the cap at 1 decides.
    import warnings

    model = solderpaste.load("viscosity", "farris", fractions=[0.5, 0.5])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert model.max_solid_fraction(1e308) == 1.0
        out = model.max_solid_fraction(np.array([0.6, 1e308, np.nan]))
    assert out[0] == model.max_solid_fraction(0.6) and out[1] == 1.0 and np.isnan(out[2])
