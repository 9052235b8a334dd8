"""Values beyond float64 are inf *and said so* (audit D9): ``relative_viscosity`` of every
built-in viscosity model that can overflow, and ``strain_amplitude``; one warning per call,
naming the model, the count and the largest (finite) logarithm, and no numpy warning besides."""

from __future__ import annotations

import math
import re
import warnings

import mpmath
import numpy as np
import pytest

import solderpaste
from solderpaste.core.viscosity import ViscosityOverflowWarning
from solderpaste.rheology.oscillatory import StrainAmplitudeOverflowWarning, strain_amplitude

PHI_M = 0.64
NEAR = PHI_M * (1.0 - np.logspace(-16, -1, 7))  # up to 1e-16 of phi_m

# (model, parameters, phi, phi_m, how many of phi overflow): found by evaluating every built-in
# model near phi_m and at extreme parameters (the values overflow with the log form finite).
OVERFLOWING = [
    ("mooney", {}, NEAR, PHI_M, 6),
    ("modified-n", {}, NEAR, PHI_M, 5),
    ("modified-n", {"n": 1.0, "intrinsic_viscosity": 1e3}, NEAR, PHI_M, 7),
    ("krieger-dougherty", {"intrinsic_viscosity": 1e3}, NEAR, PHI_M, 7),
    ("krieger-dougherty", {"intrinsic_viscosity": 1e300}, NEAR, PHI_M, 7),
    ("ball-richmond", {"intrinsic_viscosity": 1e3}, NEAR, PHI_M, 7),
    ("storms", {"exponent_factor": 1e3}, NEAR, PHI_M, 7),
    ("frankel-acrivos", {"coefficient": 1e300}, NEAR, PHI_M, 4),
    ("sudduth", {}, NEAR, PHI_M, 5),
    ("arrhenius", {"intrinsic_viscosity": 1e3}, np.array([0.5, 0.9, 1.0]), None, 2),
    ("thomas", {"c": 1e3}, np.array([0.5, 0.9, 1.0]), None, 2),
]


def _ids(case):
    return f"{case[0]}{case[1] or ''}"


def _one_warning(call):
    """Run ``call`` with every warning recorded; return its value and the warnings."""
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        value = call()
    return value, seen


@pytest.mark.parametrize("case", OVERFLOWING, ids=[_ids(c) for c in OVERFLOWING])
def test_relative_viscosity_warns_once_where_it_overflows(case):
    name, params, phi, phi_m, count = case
    model = solderpaste.load("viscosity", name, **params)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # where every value is finite, nothing is said
        grid = np.concatenate([[1e-300], np.linspace(0.01, 1.0, 100) * phi.max()])
        log_eta = model.log_relative_viscosity(grid, phi_m)
        assert np.isfinite(log_eta).all()
        below = grid[log_eta < 700.0]
        assert below.size and np.isfinite(model.relative_viscosity(below, phi_m)).all()
    eta, seen = _one_warning(lambda: model.relative_viscosity(phi, phi_m))
    assert int(np.isposinf(eta).sum()) == count
    assert [w.category for w in seen] == [ViscosityOverflowWarning], \
        [str(w.message) for w in seen]  # ours only: numpy's own overflow warnings do not leak
    message = str(seen[0].message)
    assert f"viscosity {name!r}" in message and f"at {count} of {phi.size} values" in message
    # the largest ln eta_r among the overflowed points, as log_relative_viscosity gives it
    log_eta = model.log_relative_viscosity(phi, phi_m)[np.isposinf(eta)]
    assert np.isfinite(log_eta).all() and log_eta.min() > math.log(np.finfo(float).max)
    told = float(re.search(r"ln eta_r = ([-+0-9.e]+) \(", message).group(1))
    assert told == pytest.approx(log_eta.max(), rel=1e-5)
    assert "use log_relative_viscosity" in message
    assert seen[0].filename == __file__  # it names the line that asked for the values


def test_the_logarithm_told_is_the_true_one_against_mpmath():
    # Mooney (6.3) at phi = 0.6399, phi_m = 0.64: ln eta_r = 2.5 phi / (1 - phi/phi_m)
    model = solderpaste.load("viscosity", "mooney")
    with pytest.warns(ViscosityOverflowWarning) as seen:
        assert model.relative_viscosity(0.6399, 0.64) == math.inf
    mpmath.mp.prec = 100
    exact = float(mpmath.mpf(2.5) * 0.6399 / (1 - mpmath.mpf(0.6399) / mpmath.mpf(0.64)))
    message = str(seen[0].message)
    assert "ln eta_r = 10238.4 " in message and f"{exact:.6g}" == "10238.4"
    assert f"10^{exact / math.log(10.0):.6g}" in message       # eta_r = 10^4446.48
    assert "phi = 0.6399, phi_m = 0.64" in message


def test_a_log_kernel_that_overflows_too_is_said_so():
    # Mooney with [eta] = 1e300: ln eta_r = [eta] phi/(1 - phi/phi_m) is itself beyond the
    # floats at the 4 points nearest phi_m, so the log kernel is inf there too (rightly).
    model = solderpaste.load("viscosity", "mooney", intrinsic_viscosity=1e300)
    eta, seen = _one_warning(lambda: model.relative_viscosity(NEAR, PHI_M))
    assert np.isposinf(eta).all()
    assert [w.category for w in seen] == [ViscosityOverflowWarning]
    assert "(4 of them are inf in log form too" in str(seen[0].message)
    eta, seen = _one_warning(lambda: model.relative_viscosity(NEAR[:4], PHI_M))
    assert np.isposinf(eta).all()
    assert [w.category for w in seen] == [ViscosityOverflowWarning]
    assert "gives no finite ln eta_r there either" in str(seen[0].message)


def test_the_count_is_of_every_value_asked_for_with_errors_nan():
    model = solderpaste.load("viscosity", "mooney")
    with pytest.warns(ViscosityOverflowWarning, match=r"at 1 of 3 values"):
        eta = model.relative_viscosity([0.3, 0.6399, 2.0], 0.64, errors="nan")
    assert np.isfinite(eta[0]) and eta[1] == math.inf and np.isnan(eta[2])


def test_xarray_input_warns_once_naming_the_caller():
    import xarray as xr

    model = solderpaste.load("viscosity", "mooney")
    phi = xr.DataArray([0.3, 0.6399], dims="phi")
    phi_m = xr.DataArray([0.64, 0.65], dims="powder")
    eta, seen = _one_warning(lambda: model.relative_viscosity(phi, phi_m))
    assert int(np.isposinf(eta).sum()) == 1
    assert [w.category for w in seen] == [ViscosityOverflowWarning]
    assert "at 1 of 4 values" in str(seen[0].message) and seen[0].filename == __file__


# -- strain_amplitude ----------------------------------------------------------------------------

def test_strain_amplitude_warns_once_where_it_overflows():
    gamma, seen = _one_warning(lambda: strain_amplitude([1e300, 1.0, 1e308],
                                                        [1e-10, 1.0, 1e-300], 0.0))
    assert gamma[0] == gamma[2] == math.inf and gamma[1] == 1.0
    assert [w.category for w in seen] == [StrainAmplitudeOverflowWarning], \
        [str(w.message) for w in seen]  # numpy's "overflow encountered in divide" is gone
    message = str(seen[0].message)
    assert "at 2 of 3 values" in message
    # the largest: log10(1e308/1e-300) = 608, against mpmath
    exact = float(mpmath.log10(mpmath.mpf(1e308) / mpmath.mpf(1e-300)))
    assert f"log10 gamma_0 = {exact:.6g} at stress_amplitude = 1e+308 Pa" in message
    assert seen[0].filename == __file__
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert strain_amplitude(1.0, 0.0, 0.0) == math.inf  # exact: nothing holds the stress
        assert math.isnan(strain_amplitude(0.0, 0.0, 0.0))
        assert strain_amplitude(5e-324, 1e10, 0.0) == 0.0    # underflow is no overflow


def test_strain_amplitude_is_accurate_at_the_ends_of_the_floats():
    # hypot(1.7e308, 1.7e308) overflows: taken directly, gamma_0 was 1.7e308/inf = 0
    assert strain_amplitude(1.7e308, 1.7e308, 1.7e308) == pytest.approx(2 ** -0.5, rel=1e-15)
    rng = np.random.default_rng(7)
    tau, g1, g2 = (10.0 ** rng.uniform(-300, 300, 300) for _ in range(3))
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", StrainAmplitudeOverflowWarning)
        got = strain_amplitude(tau, g1, g2)
    mpmath.mp.prec = 120
    tiny, huge = np.finfo(float).tiny, np.finfo(float).max
    checked = 0
    for t, a, b, x in zip(tau, g1, g2, got):
        exact = mpmath.mpf(t) / mpmath.sqrt(mpmath.mpf(a) ** 2 + mpmath.mpf(b) ** 2)
        if tiny <= exact <= huge:
            assert abs(x - float(exact)) <= 2 * np.spacing(float(exact)), (t, a, b)
            checked += 1
        elif exact > huge:
            assert x == math.inf
    assert checked > 100
