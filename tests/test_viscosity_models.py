"""Behaviour of the closed-form viscosity models: values, domain, vectorisation, properties."""

from __future__ import annotations

import doctest
import math
import re

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from solderpaste.core.errors import ParameterError
from solderpaste.core.viscosity import ViscosityModel, ViscosityOverflowWarning
from solderpaste.viscosity import closed_form as cf

LOG_MAX = math.log(np.finfo(float).max)  # 709.78...: exp overflows above it
EPS = np.finfo(float).eps

ALL = [cf.EinsteinModel, cf.ArrheniusModel, cf.BallRichmondModel, cf.MooneyModel,
       cf.KriegerDoughertyModel, cf.MaronPierceModel, cf.FrankelAcrivosModel,
       cf.SengunProbsteinModel, cf.ModifiedNModel, cf.ChongModel, cf.StormsModel,
       cf.ThomasModel, cf.PowerSeriesModel]
BY_NAME = {cls.name: cls for cls in ALL}


def _pm(model, phi_m=0.6):
    return phi_m if model.uses_max_packing else None


# -- declarations --------------------------------------------------------------------------------

def test_every_builtin_viscosity_target_is_a_model_with_its_registry_name():
    from solderpaste.viscosity._provides import PROVIDES

    targets = {p.name: p.target for p in PROVIDES if p.kind == "viscosity"}
    closed = {n: t for n, t in targets.items() if "closed_form" in t}
    assert sorted(closed) == sorted(BY_NAME)
    for name, target in closed.items():
        cls = getattr(cf, target.partition(":")[2])
        assert issubclass(cls, ViscosityModel) and cls.name == name


@pytest.mark.parametrize("cls", ALL, ids=lambda c: c.name)
def test_declarations_are_complete(cls):
    assert cls.summary and cls.references
    for p in cls.parameters:
        assert p.units == "1" and p.description
        p.validate(p.default, cls.name)  # every default is valid
    doc = cls.__doc__
    for section in (".. math::", "References", "Examples"):
        assert section in doc, f"{cls.name}: no {section}"
    for p in cls.parameters:
        assert re.search(rf"^\s*{p.name} : .*\[1\]", doc, re.M), f"{cls.name}: {p.name}"


@pytest.mark.parametrize("module", ["closed_form", "sudduth", "fit"])
def test_docstring_examples_run(module):
    import importlib

    mod = importlib.import_module(f"solderpaste.viscosity.{module}")
    result = doctest.testmod(mod, extraglobs=vars(mod), optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0 and result.failed == 0


# -- hand values ---------------------------------------------------------------------------------

@pytest.mark.parametrize("model, phi, phi_m, expected", [
    (cf.EinsteinModel(), 0.1, None, 1.25),                                     # 1 + 2.5 * 0.1
    (cf.EinsteinModel(intrinsic_viscosity=4.0), 0.25, None, 2.0),
    (cf.ArrheniusModel(), 0.4, None, math.e),                                  # exp(2.5 * 0.4)
    (cf.ArrheniusModel(), 0.0, None, 1.0),
    (cf.MooneyModel(), 0.3, 0.6, math.exp(1.5)),                               # 2.5*0.3/0.5
    (cf.KriegerDoughertyModel(), 0.3, 0.6, 2.0**1.5),                          # 0.5^-1.5
    (cf.BallRichmondModel(), 0.3, 0.6, 2.0**1.5),                              # k = 1/phi_m
    (cf.BallRichmondModel(crowding_factor=2.0), 0.25, None, 2.0**1.25),        # 0.5^-(2.5/2)
    (cf.MaronPierceModel(), 0.3, 0.6, 4.0),                                    # 0.5^-2
    (cf.FrankelAcrivosModel(), 0.075, 0.6, 1.125),                             # (1/8)^(1/3)=1/2
    (cf.FrankelAcrivosModel(coefficient=2.0), 0.6 * 0.729, 0.6, 18.0),         # 0.9/0.1 * 2
    (cf.ChongModel(), 0.3, 0.6, 3.0625),                                       # (1 + 0.75)^2
    (cf.ChongModel(), 0.4, 0.6, 6.25),                                         # (1 + 0.75*2)^2
    (cf.StormsModel(), 0.3, 0.6, 1.6**1.98),                                   # R=1, 3.3*0.6
    (cf.StormsModel(coefficient=0.7, exponent_factor=2.0), 0.3, 0.5, 1.525),   # (1+.21/.4)^1
    (cf.ThomasModel(), 0.0, None, 1.00273),                                    # b e^0
    (cf.ThomasModel(), 0.1, None, 1.3505 + 0.00273 * math.exp(1.66)),
    (cf.ThomasModel(a2=0.0, b=0.0), 0.2, None, 1.5),
    (cf.PowerSeriesModel(coefficients=[2.5, 10.05]), 0.2, None, 1.902),
    (cf.ModifiedNModel(), 0.45, 0.6, math.exp(3.0)),                          # (6.17): 5*.6*(2-1)
    (cf.ModifiedNModel(n=1.0), 0.3, 0.6, 2.0**1.5),                            # = K-D
    (cf.SengunProbsteinModel(), 0.0, 0.524, 1.0),
])
def test_hand_value(model, phi, phi_m, expected):
    assert model.relative_viscosity(phi, phi_m) == pytest.approx(expected, rel=1e-14)
    assert model.log_relative_viscosity(phi, phi_m) == pytest.approx(math.log(expected),
                                                                     rel=1e-13, abs=1e-16)


def test_sengun_at_beta_one_by_hand():
    # beta = 1 <=> (phi/phi_m)^(1/3) = 1/2: eta_r = 1 + (3 pi/8)(1/2)[8.5/2 - 6 ln 2]
    expected = 1 + 3 * math.pi / 16 * (4.25 - 6 * math.log(2))
    assert cf.SengunProbsteinModel().relative_viscosity(0.6 / 8, 0.6) == pytest.approx(
        expected, rel=1e-13)


def test_thomas_does_not_meet_einstein_at_zero():
    assert cf.ThomasModel().relative_viscosity(0.0) == 1.00273


def test_frankel_acrivos_excludes_phi_zero():
    model = cf.FrankelAcrivosModel()
    with pytest.raises(ParameterError, match=r"phi = 0\.0 .*0 < phi"):
        model.relative_viscosity(0.0, 0.6)
    assert model.relative_viscosity(1e-300, 0.6) > 0.0


def test_frankel_acrivos_is_below_one_when_dilute():
    # the asymptote gives eta_r < 1 below u = (1 + C)^-3 (C = 9/8: u < 0.104)
    model = cf.FrankelAcrivosModel()
    assert model.relative_viscosity(0.06, 0.6) < 1.0 < model.relative_viscosity(0.066, 0.6)


# -- the thesis' Table 6.1 -----------------------------------------------------------------------

SENGUN_PM = (0.524, 0.541, 0.550)  # fluidity limits for sigma = 0, 0.22, 0.30 (section 6.1.3)
MOD_PM = (0.60, 0.62, 0.63)        # random loose packing densities rho for the same powders


def _ratios(model, phi, pms):
    eta = [model.relative_viscosity(phi, pm) for pm in pms]
    return eta[0] / eta[1], eta[0] / eta[2], eta[1] / eta[2]


def test_table_6_1_sengun_phi_0_50_reproduced_entry():
    # thesis: eta_0.00/eta_0.30 = 2.28 (C1 = 1 with the thesis' phi_m); ours 2.2775
    _, r02, _ = _ratios(cf.SengunProbsteinModel(), 0.50, SENGUN_PM)
    assert r02 == pytest.approx(2.28, abs=0.005)


def test_table_6_1_sengun_phi_0_50_entries_the_formula_does_not_reproduce():
    # The thesis prints 1.78 and 1.28; its own two are consistent (1.78 * 1.28 = 2.28) but
    # (6.12) gives 1.817 and 1.253 (their product, 2.2775, is the reproduced 2.28): the
    # thesis' split of 2.28 between the two powders is off by +0.037 / -0.027.
    r01, r02, r12 = _ratios(cf.SengunProbsteinModel(), 0.50, SENGUN_PM)
    assert r01 == pytest.approx(1.8169, abs=5e-4)
    assert r12 == pytest.approx(1.2535, abs=5e-4)
    assert r01 - 1.78 == pytest.approx(0.037, abs=0.001)
    assert r12 - 1.28 == pytest.approx(-0.0265, abs=0.001)
    assert r01 * r12 == pytest.approx(r02, rel=1e-12)


def test_table_6_1_sengun_phi_0_48_reproduced():
    # thesis 1.46, 1.71, 1.18; ours 1.4557, 1.7084, 1.1736 (the last is 1.17 to two
    # decimals: the thesis' 1.18 is within its rounding of a ratio of rounded values)
    r01, r02, r12 = _ratios(cf.SengunProbsteinModel(), 0.48, SENGUN_PM)
    assert r01 == pytest.approx(1.46, abs=0.005)
    assert r02 == pytest.approx(1.71, abs=0.005)
    assert r12 == pytest.approx(1.18, abs=0.01)


def test_table_6_1_eq_6_17_phi_0_50_reproduced():
    # thesis 1.49, 1.76, 1.18; ours 1.4949, 1.7578, 1.1758
    r01, r02, r12 = _ratios(cf.ModifiedNModel(n=1.5), 0.50, MOD_PM)
    assert r01 == pytest.approx(1.49, abs=0.005)
    assert r02 == pytest.approx(1.76, abs=0.005)
    assert r12 == pytest.approx(1.18, abs=0.005)


def test_table_6_1_eq_6_17_phi_0_48_is_not_reproduced():
    # thesis 1.37, 1.55, 1.14; (6.17) gives 1.329, 1.496, 1.125 -- the thesis' row at 0.48
    # is 0.04, 0.05 and 0.015 too high (no phi_m convention we know of reproduces it).
    r01, r02, r12 = _ratios(cf.ModifiedNModel(n=1.5), 0.48, MOD_PM)
    assert (r01, r02, r12) == pytest.approx((1.3291, 1.4957, 1.1254), abs=5e-4)
    assert r01 - 1.37 == pytest.approx(-0.041, abs=0.001)
    assert r02 - 1.55 == pytest.approx(-0.054, abs=0.001)
    assert r12 - 1.14 == pytest.approx(-0.015, abs=0.001)


def test_sengun_fluidity_limit_from_packing_density():
    model = cf.SengunProbsteinModel()
    assert model.max_packing_from_density(0.6) == pytest.approx(0.524, abs=5e-4)
    assert model.max_packing_from_density(0.63) == pytest.approx(0.550, abs=5e-4)
    assert cf.ModifiedNModel().max_packing_from_density(0.62) == 0.62  # (6.17): phi_m = rho


# -- the modified model's limits -----------------------------------------------------------------

PHI_GRID = 0.6 * np.concatenate([np.logspace(-12, -0.3, 40), 1 - np.logspace(-12, -0.3, 40)])


def test_modified_n_at_one_is_krieger_dougherty_exactly():
    got = cf.ModifiedNModel(n=1.0).log_relative_viscosity(PHI_GRID, 0.6)
    want = cf.KriegerDoughertyModel().log_relative_viscosity(PHI_GRID, 0.6)
    np.testing.assert_array_equal(got, want)


def test_modified_n_tends_continuously_to_krieger_dougherty():
    # expm1(a x)/a = x (1 + a x/2 + ...): at n = 1 + 1e-9 the relative gap is a x/2 <= 1.4e-8
    # (x = -ln(1 - phi/phi_m) <= 27.6 on the grid), and it shrinks linearly with n - 1.
    kd = cf.KriegerDoughertyModel().log_relative_viscosity(PHI_GRID, 0.6)
    x = kd / (2.5 * 0.6)
    for a in (1e-6, 1e-9, 1e-12):
        got = cf.ModifiedNModel(n=1.0 + a).log_relative_viscosity(PHI_GRID, 0.6)
        gap = got / kd - 1.0
        a_exact = (1.0 + a) - 1.0
        assert np.all(gap >= -4 * EPS)
        np.testing.assert_allclose(gap, a_exact * x / 2, rtol=1e-5 if a == 1e-6 else 0,
                                   atol=(a * x.max()) ** 2 + 4 * EPS)
    gap9 = cf.ModifiedNModel(n=1 + 1e-9).log_relative_viscosity(PHI_GRID, 0.6) / kd - 1
    assert np.abs(gap9).max() < 2e-8


def test_modified_n_at_two_is_mooney():
    got = cf.ModifiedNModel(n=2.0).log_relative_viscosity(PHI_GRID, 0.6)
    want = cf.MooneyModel().log_relative_viscosity(PHI_GRID, 0.6)
    np.testing.assert_allclose(got, want, rtol=1e-14, atol=0)


def test_modified_n_refuses_n_outside_one_two():
    for n in (0.999, 2.0000001, -1.0):
        with pytest.raises(ParameterError, match=rf"'n' = {re.escape(repr(n))} .*\[1, 2\]"):
            cf.ModifiedNModel(n=n)


# -- overflow honesty ----------------------------------------------------------------------------

@pytest.mark.parametrize("model", [
    cf.MooneyModel(), cf.ModifiedNModel(n=2.0), cf.ModifiedNModel(n=1.5),
    cf.ModifiedNModel(n=1.2), cf.KriegerDoughertyModel(intrinsic_viscosity=50.0),
    cf.StormsModel(exponent_factor=40.0),
], ids=repr)
def test_eta_overflows_exactly_where_its_log_exceeds_the_float_range(model):
    phi = 0.6 * (1.0 - np.logspace(-1, -15.5, 4000))
    log = model.log_relative_viscosity(phi, 0.6)
    with pytest.warns(ViscosityOverflowWarning, match="use log_relative_viscosity"):
        eta = model.relative_viscosity(phi, 0.6)
    assert np.isfinite(log).all() and (log > LOG_MAX).any() and (log < LOG_MAX).any()
    # power-law kernels round their own way: allow a few ulps of ln eta_r at the threshold
    near = np.abs(log - LOG_MAX) <= 8 * EPS * LOG_MAX
    np.testing.assert_array_equal(np.isinf(eta)[~near], (log > LOG_MAX)[~near])
    ok = np.isfinite(eta) & ~near
    np.testing.assert_allclose(np.log(eta[ok]), log[ok], rtol=4 * EPS, atol=4 * EPS)


# -- domain and error policy ---------------------------------------------------------------------

@pytest.mark.parametrize("cls", [c for c in ALL if c.uses_max_packing], ids=lambda c: c.name)
def test_phi_at_or_above_phi_m_is_refused_with_its_value(cls):
    model = cls()
    for bad in (0.6, 0.7):
        with pytest.raises(ParameterError, match=rf"phi = {bad!r} is outside the domain.*0\.6"):
            model.relative_viscosity([0.1, bad], 0.6)


@pytest.mark.parametrize("model, phi, phi_m", [
    (cf.BallRichmondModel(crowding_factor=1.5), 0.6666666666666667, None),   # limit = phi
    (cf.BallRichmondModel(crowding_factor=1.5), 0.6666667, None),
    (cf.BallRichmondModel(crowding_factor=1e3), 0.001, None),
    (cf.KriegerDoughertyModel(), 0.6000000000000001, 0.6000000000000001),
    (cf.MaronPierceModel(), 0.52400001, 0.5240000001)])
def test_the_domain_message_prints_the_limit_in_full(model, phi, phi_m):
    # a limit printed to 6 digits read "phi = 0.6666666666666667 is outside the domain
    # 0 <= phi < 0.666667", as if phi were inside; the repr shows why it is not.
    limit = model.max_solid_fraction(phi_m)
    assert not phi < limit
    with pytest.raises(ParameterError) as info:
        model.relative_viscosity(phi, phi_m)
    message = str(info.value)
    assert f"phi = {phi!r} is outside the domain" in message
    assert re.search(rf"phi < {re.escape(repr(float(limit)))} \(the maximum", message), message


@pytest.mark.parametrize("cls", ALL, ids=lambda c: c.name)
def test_negative_and_nan_phi_are_refused(cls):
    model = cls()
    for bad, text in ((-0.1, r"-0\.1"), (np.nan, "nan"), (np.inf, "inf")):
        with pytest.raises(ParameterError, match=rf"phi = {text} is outside the domain"):
            model.log_relative_viscosity([0.2, bad], _pm(model))


@pytest.mark.parametrize("cls", [c for c in ALL if c.uses_max_packing], ids=lambda c: c.name)
def test_phi_m_outside_zero_one_is_refused(cls):
    for bad in (0.0, -0.5, 1.5, np.nan):
        with pytest.raises(ParameterError, match=rf"phi_m = {re.escape(repr(float(bad)))}"):
            cls().relative_viscosity(0.1, bad)
    with pytest.raises(ParameterError, match="phi_m .* is required"):
        cls().relative_viscosity(0.1)


@pytest.mark.parametrize("cls", ALL, ids=lambda c: c.name)
def test_errors_nan_gives_nan_only_at_the_bad_points(cls):
    model = cls()
    phi = np.array([0.1, -0.2, 0.3, np.nan, 0.65 if model.uses_max_packing else 1.5, 0.05])
    out = model.relative_viscosity(phi, _pm(model), errors="nan")
    bad = np.array([False, True, False, True, True, False])
    assert np.isnan(out[bad]).all() and np.isfinite(out[~bad]).all()
    np.testing.assert_array_equal(out[~bad], model.relative_viscosity(phi[~bad], _pm(model)))


def test_unknown_parameter_is_refused_with_a_suggestion():
    with pytest.raises(ParameterError, match="Did you mean 'intrinsic_viscosity'"):
        cf.MooneyModel(intrinsic_viscosty=2.5)


def test_power_series_negative_viscosity_is_refused_naming_coefficients_and_phi():
    model = cf.PowerSeriesModel(coefficients=[2.5, -10.0])   # 1 + 2.5 phi - 10 phi^2 < 0 at 0.5
    assert model.relative_viscosity(0.2) == pytest.approx(1.1)
    with pytest.raises(ParameterError, match=r"coefficients = \[2\.5, -10\.0\].*phi = 0\.5"):
        model.relative_viscosity([0.2, 0.5, 0.6])
    with pytest.raises(ParameterError, match=r"phi = 0\.5"):
        model.log_relative_viscosity(0.5)
    out = model.relative_viscosity([0.2, 0.5, 0.6, -1.0], errors="nan")
    np.testing.assert_array_equal(np.isnan(out), [False, True, True, True])


def test_ball_richmond_with_crowding_factor_needs_no_phi_m():
    model = cf.BallRichmondModel(crowding_factor=1 / 0.6)
    limit = model.max_solid_fraction(None)
    assert limit == pytest.approx(0.6, rel=2 * EPS)
    # every admitted phi has 1 - k phi > 0 exactly: finite just below the limit
    assert np.isfinite(model.log_relative_viscosity(np.nextafter(limit, 0)))
    with pytest.raises(ParameterError, match="outside the domain"):
        model.relative_viscosity(limit)
    phi = np.linspace(0, 0.59, 7)
    np.testing.assert_allclose(model.relative_viscosity(phi),
                               cf.KriegerDoughertyModel().relative_viscosity(phi, 0.6),
                               rtol=1e-14)


def test_ball_richmond_refuses_crowding_factor_below_one():
    with pytest.raises(ParameterError, match="'crowding_factor' = 0.5"):
        cf.BallRichmondModel(crowding_factor=0.5)


# -- vectorisation -------------------------------------------------------------------------------

@pytest.mark.parametrize("cls", ALL, ids=lambda c: c.name)
def test_numpy_broadcasting(cls):
    model = cls()
    phi = np.linspace(0.05, 0.45, 5).reshape(5, 1)
    pm = np.array([0.5, 0.6, 0.637])
    if model.uses_max_packing:
        out = model.relative_viscosity(phi, pm)
        assert out.shape == (5, 3)
        for j, p in enumerate(pm):
            np.testing.assert_array_equal(out[:, j], model.relative_viscosity(phi[:, 0], p))
    else:
        assert model.relative_viscosity(phi).shape == (5, 1)
    assert isinstance(model.relative_viscosity(0.2, _pm(model)), float)


@pytest.mark.parametrize("cls", ALL, ids=lambda c: c.name)
def test_xarray_inputs_keep_dims_and_coords(cls):
    xr = pytest.importorskip("xarray")
    model = cls()
    phi = xr.DataArray(np.linspace(0.05, 0.45, 4), dims="phi",
                       coords={"phi": np.linspace(0.05, 0.45, 4)})
    pm = xr.DataArray([0.5, 0.6, 0.637], dims="phi_m", coords={"phi_m": [0.5, 0.6, 0.637]})
    out = model.log_relative_viscosity(phi, pm if model.uses_max_packing else None)
    if model.uses_max_packing:
        assert out.dims == ("phi", "phi_m") and out.shape == (4, 3)
        np.testing.assert_array_equal(out.phi_m.values, pm.values)
        np.testing.assert_allclose(out.sel(phi_m=0.6).values,
                                   model.log_relative_viscosity(phi.values, 0.6), rtol=0)
    else:
        assert out.dims == ("phi",)
    np.testing.assert_array_equal(out.phi.values, phi.values)
    assert out.attrs["units"] == "1"


def test_zero_size_input_gives_zero_size_output():
    for cls in ALL:
        model = cls()
        x = np.array([], dtype=float) + (1e-3 if not model.min_solid_fraction_inclusive else 0)
        assert model.relative_viscosity(x, _pm(model)).shape == (0,)


# -- property tests ------------------------------------------------------------------------------

positive = st.floats(0.05, 10.0)
PARAMS = {
    "einstein": {"intrinsic_viscosity": positive},
    "arrhenius": {"intrinsic_viscosity": positive},
    "ball-richmond": {"intrinsic_viscosity": positive,
                      "crowding_factor": st.one_of(st.none(), st.floats(1.0, 20.0))},
    "mooney": {"intrinsic_viscosity": positive},
    "krieger-dougherty": {"intrinsic_viscosity": positive},
    "maron-pierce": {},
    "frankel-acrivos": {"coefficient": positive},
    "sengun": {"coefficient": positive, "fluidity_ratio": st.floats(1.0, 2.0)},
    "modified-n": {"n": st.floats(1.0, 2.0), "intrinsic_viscosity": positive},
    "chong": {"coefficient": positive},
    "storms": {"coefficient": positive, "exponent_factor": positive},
    "thomas": {"a2": st.floats(0.0, 20.0), "b": st.floats(0.0, 0.01), "c": st.floats(0.0, 30.0)},
    "power-series": {"coefficients": st.lists(st.floats(0.0, 20.0), min_size=1, max_size=7)},
}


@st.composite
def valid_case(draw, name):
    model = BY_NAME[name](**{k: draw(s) for k, s in PARAMS[name].items()})
    pm = draw(st.floats(0.01, 1.0)) if model.uses_max_packing else None
    limit = model.max_solid_fraction(pm)
    r1, r2 = sorted([draw(st.floats(0.0, 1.0)), draw(st.floats(0.0, 1.0))])
    top = 1.0 if limit is None else limit
    phi = np.array([r1, r2]) * top
    if limit is not None:  # r -> 1 may round phi onto the (excluded) limit
        phi = np.minimum(phi, np.nextafter(limit, 0.0))
    return model, pm, phi


@pytest.mark.parametrize("name", [n for n in BY_NAME if n != "frankel-acrivos"])
@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_log_is_finite_nonnegative_and_monotone(name, data):
    model, pm, phi = data.draw(valid_case(name))
    log = model.log_relative_viscosity(phi, pm)
    assert np.isfinite(log).all()
    assert (log >= 0.0).all()
    # non-decreasing in phi, up to the rounding of the two evaluations
    assert log[1] >= log[0] * (1.0 - 8 * EPS)


@settings(max_examples=60, deadline=None)
@given(data=st.data())
def test_frankel_acrivos_is_finite_and_monotone(data):
    model, pm, phi = data.draw(valid_case("frankel-acrivos"))
    assume(phi[0] > 0.0)
    log = model.log_relative_viscosity(phi, pm)
    assert np.isfinite(log).all()
    assert log[1] >= log[0] - 8 * EPS * max(1.0, abs(log[0]))


anything = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True), st.integers(-10**6, 10**6), st.none(),
    st.booleans(), st.text(max_size=5), st.lists(st.floats(allow_nan=True), max_size=3),
)


@pytest.mark.parametrize("name", list(BY_NAME))
@settings(max_examples=60, deadline=None)
@given(data=st.data())
def test_invalid_input_raises_parameter_error_and_nothing_else(name, data):
    cls = BY_NAME[name]
    names = [p.name for p in cls.parameters] + ["not_a_parameter"]
    params = {data.draw(st.sampled_from(names)): data.draw(anything)}
    phi = data.draw(st.floats(allow_nan=True, allow_infinity=True))
    pm = data.draw(st.one_of(st.none(), st.floats(allow_nan=True, allow_infinity=True)))
    try:
        model = cls(**params)
        model.relative_viscosity(phi, pm)
        model.log_relative_viscosity([phi, 0.1 * abs(phi) if math.isfinite(phi) else 0.0], pm)
    except ParameterError:
        pass


def test_power_series_refusal_also_applies_to_xarray_inputs():
    xr = pytest.importorskip("xarray")
    model = cf.PowerSeriesModel(coefficients=[2.5, -10.0])
    phi = xr.DataArray([0.1, 0.5], dims="phi")
    with pytest.raises(ParameterError, match=r"phi = 0\.5"):
        model.relative_viscosity(phi)
    out = model.relative_viscosity(phi, errors="nan")
    assert out.dims == ("phi",) and np.isnan(out.values[1]) and np.isfinite(out.values[0])


def test_importing_the_models_imports_no_heavy_library():
    import subprocess
    import sys

    code = ("import sys; import solderpaste.viscosity; light = 'numpy' not in sys.modules; "
            "import solderpaste.viscosity.closed_form; "
            "heavy = [m for m in ('scipy', 'matplotlib', 'numba', 'dask', 'xarray') "
            "if m in sys.modules]; print(light, heavy)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "True []"
