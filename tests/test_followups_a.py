"""Follow-ups of the audit "three insistences": the packing studies' tolerance error against an
estimated limit with its uncertainty (D2), untimed warm-ups of the work-precision studies
(D4) and grids validated as a whole (D8)."""

from __future__ import annotations

import math
import time
import warnings

import numpy as np
import pytest
import xarray as xr

import solderpaste
from solderpaste.core.errors import SceneError
from solderpaste.core.parameters import Parameter
from solderpaste.studies.packing import tolerance_reference
from solderpaste.studies.scene import _repeats, _sweep, load_scene

QUICK = {"name": "relocation", "first_pass_blocks": 3, "blocks_per_round": 3,
         "settle_rounds": 2, "settle_blocks": 3}
TOLS = np.array([1e-2, 3e-3, 1e-3, 3e-4, 1e-4])


def synthetic(tol, seeds=3, p=1.2, chaos=2e-5, rise=0.0, rng=0):
    """rho(tol, seed) = 0.6 + seed offset + 0.05 tol^p + chaos (+ a rise at the tightest)."""
    gen = np.random.default_rng(rng)
    offsets = gen.normal(0.0, 1e-3, seeds)
    y = 0.6 + offsets[None, :] + 0.05 * (tol[:, None] / tol[0]) ** p \
        + gen.normal(0.0, chaos, (tol.size, seeds))
    y[-1] += rise
    return y, offsets


# -- D2: the reference of the tolerance error ----------------------------------------------------
def test_the_limit_is_extrapolated_and_the_tightest_error_is_not_zero():
    y, offsets = synthetic(TOLS)
    ref, unc, power = tolerance_reference(y, np.ones_like(y), TOLS)
    assert power == pytest.approx(1.2, abs=0.1)
    truth = 0.6 + offsets
    assert np.all(np.abs(ref - truth) < 4 * unc)  # within its uncertainty
    assert unc < 1e-4
    error = np.abs(y - ref)
    tail = 0.05 * (TOLS[-1] / TOLS[0]) ** 1.2  # 8e-4, far above the chaos
    np.testing.assert_allclose(error[-1], tail, rtol=0.1)  # was 0 against the tightest


def test_the_same_packing_has_the_same_error_whichever_tolerances_are_listed():
    y, _ = synthetic(TOLS, chaos=0.0)
    full, _, _ = tolerance_reference(y, np.ones_like(y), TOLS)
    part, _, _ = tolerance_reference(y[:3], np.ones_like(y[:3]), TOLS[:3])
    # the 1e-3 packing: |y - ref| the same from three or five tolerances (0 vs 1.8e-3 before)
    np.testing.assert_allclose(np.abs(y[2] - part), np.abs(y[2] - full), rtol=1e-6)


def test_two_tolerances_fall_back_to_the_tightest_with_the_last_step_as_uncertainty():
    y, _ = synthetic(TOLS[:2])
    ref, unc, power = tolerance_reference(y, np.ones_like(y), TOLS[:2])
    np.testing.assert_array_equal(ref, y[-1])
    assert math.isnan(power)
    step = abs(y[1].mean() - y[0].mean())
    assert step <= unc <= 1.01 * step + 1e-4


def test_a_density_that_rises_again_at_the_tightest_is_not_extrapolated():
    # 3000 walled equal spheres: the density rises by 5-6e-4 from 3e-4 to 1e-4 in both seeds
    y, _ = synthetic(TOLS, seeds=2, rise=1.2e-3)  # a step of 6.5e-4 on the falling curve
    ref, unc, power = tolerance_reference(y, np.ones_like(y), TOLS)
    assert math.isnan(power)
    np.testing.assert_array_equal(ref, y[-1])
    assert unc >= 5e-4  # the last step is in the uncertainty


def test_unconverged_tolerances_are_left_out_of_the_fit():
    y, _ = synthetic(TOLS)
    conv = np.ones_like(y)
    conv[-1, 0] = 0  # one seed stopped by max_rounds at 1e-4: the fit uses 1e-2 ... 3e-4
    y_bad = y.copy()
    y_bad[-1] -= 0.01
    ref, _, power = tolerance_reference(y_bad, conv, TOLS)
    ref4, _, _ = tolerance_reference(y[:4], conv[:4], TOLS[:4])
    assert np.isfinite(power)
    np.testing.assert_allclose(ref, ref4)


def test_the_seed_spread_between_tolerances_is_the_floor_of_the_uncertainty():
    y, _ = synthetic(TOLS, chaos=3e-4)
    _, unc, _ = tolerance_reference(y, np.ones_like(y), TOLS)
    assert unc >= 1.5e-4  # a floor of about 3e-4; with no chaos it is below 1e-4


def convergence_scene(tolerance):
    return {"study": "packing-convergence", "seed": 4,
            "models": {"distribution": "equal", "relaxation": QUICK},
            "parameters": {"n_particles": [60], "tolerance": tolerance, "seeds": 2}}


def test_packing_convergence_stores_its_reference_and_labels_it():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = solderpaste.run(convergence_scene([1e-2, 3e-3, 1e-3]))
    rho, ref = ds["packing_density"], ds["density_reference"]
    assert ref.dims == ("n_particles", "seed")
    assert ds["density_reference_uncertainty"].dims == ("n_particles",)
    assert ds["contact_number_reference_exponent"].dims == ("n_particles",)
    np.testing.assert_allclose(ds["density_tolerance_error"], np.abs(rho - ref))
    np.testing.assert_allclose(ds["contact_number_tolerance_error"],
                               np.abs(ds["contact_number"] - ds["contact_number_reference"]))
    assert np.all(np.isfinite(ds["density_reference_uncertainty"]))
    desc = ds["density_tolerance_error"].attrs["description"]
    assert "density_reference" in desc and "tightest" in desc
    assert "0 at the largest N by construction" in ds["density_number_error"].attrs[
        "description"]


def test_relaxation_comparison_stores_its_reference():
    scene = {"study": "relaxation-comparison", "seed": 3,
             "models": {"distribution": {"name": "equal", "radius": "15 um"},
                        "relaxation": [{"name": "jodrey-tory", "contraction_rate": 50.0}]},
             "parameters": {"n_particles": 60, "tolerance": [1e-2, 3e-3, 1e-3], "seeds": 2}}
    ds = solderpaste.run(scene)
    rho, ref = ds["packing_density"], ds["density_reference"]
    assert ref.dims == ("distribution", "algorithm", "seed")
    expect, unc, _ = tolerance_reference(rho.values, ds["converged"].values,
                                         ds["tolerance"].values)
    np.testing.assert_allclose(ref.values, expect)
    np.testing.assert_allclose(ds["density_reference_uncertainty"].values, unc)
    np.testing.assert_allclose(ds["density_tolerance_error"], np.abs(rho - ref))


def fake_convergence(error_at_tightest):
    tol = [1e-2, 1e-3, 1e-4]
    err = np.array([[[3e-3, 3e-3], [4e-4, 4e-4], [error_at_tightest] * 2]])
    return xr.Dataset({
        "density_tolerance_error": (("n_particles", "tolerance", "seed"), err,
                                    {"units": "1", "long_name": "error"}),
        "density_reference_uncertainty": (("n_particles",), [2.5e-4], {"units": "1"}),
        "wall_time": (("n_particles", "tolerance", "seed"),
                      np.array([[[0.1, 0.1], [0.2, 0.2], [0.4, 0.4]]]),
                      {"units": "s", "long_name": "wall time"}),
    }, coords={"n_particles": [100], "tolerance": tol, "seed": [0, 1]})


@pytest.mark.parametrize("plot", ["packing", "relaxation"])
def test_the_figure_draws_the_tightest_point_at_its_uncertainty(plot):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from solderpaste.plot.packing import plot_convergence
    from solderpaste.plot.relaxation_comparison import plot_error_vs_time

    ds = fake_convergence(0.0)
    if plot == "relaxation":
        ds = ds.rename(n_particles="algorithm").expand_dims(distribution=["d"])
        fig = plot_error_vs_time(ds)
    else:
        fig = plot_convergence(ds)
    drawn = [(x, y) for line in fig.axes[0].get_lines()
             for x, y in zip(np.ravel(line.get_xdata()), np.ravel(line.get_ydata()))]
    assert any(x == pytest.approx(0.4) and y == pytest.approx(2.5e-4) for x, y in drawn)
    plt.close(fig)


# -- D4: warm-ups before timing -------------------------------------------------------------------
def slow_first(function, seconds=0.3):
    """``function``, but its first call in this process sleeps ``seconds`` first (an import)."""
    calls = []

    def wrapped(*args, **kwargs):
        if not calls:
            time.sleep(seconds)
        calls.append(1)
        return function(*args, **kwargs)

    return wrapped


def test_viscosity_work_precision_times_no_first_call(monkeypatch):
    from solderpaste.core.registry import get_registry

    Sudduth = get_registry().load_class("viscosity", "sudduth")
    monkeypatch.setattr(Sudduth, "log_relative_viscosity",
                        slow_first(Sudduth.log_relative_viscosity))
    ds = solderpaste.run({"study": "viscosity-work-precision",
                          "parameters": {"n": [0.0], "rtol": [1e-3], "num_phi": 20,
                                         "repeats": 1}})
    assert float(ds["wall_time"].max()) < 0.2


def test_stroke_event_accuracy_times_no_first_call(monkeypatch):
    from solderpaste.studies import squeegee

    monkeypatch.setattr(squeegee, "_exact_events", slow_first(squeegee._exact_events))
    monkeypatch.setattr(squeegee, "_sampled_events", slow_first(squeegee._sampled_events))
    ds = solderpaste.run({"study": "stroke-event-accuracy",
                          "parameters": {"time_step": [1e-3], "duration": 0.01,
                                         "num_positions": 20, "repeats": 1}})
    assert float(ds["exact_wall_time"]) < 0.2
    assert float(ds["wall_time"].max()) < 0.2


def test_superposed_work_precision_times_no_first_gauss_legendre_rule(monkeypatch):
    from solderpaste.rheology import superposed

    monkeypatch.setattr(superposed, "_gauss_legendre", slow_first(superposed._gauss_legendre))
    ds = solderpaste.run({"study": "superposed-shear-work-precision",
                          "models": {"flow-curve": ["power-law"]},
                          "parameters": {"order": [2, 4], "tolerance": [1e-3],
                                         "repeats": 1}})
    assert float(ds["gauss_legendre_wall_time"].max()) < 0.2


# -- D8: grids validated as a whole ---------------------------------------------------------------
SPECS = [Parameter("x", 0.0, "1", "x"),
         Parameter("x", 0.5, "1", "x", low=0.0, high=1.0, low_inclusive=False),
         Parameter("x", 0.5, "1", "x", low=0.0, high=1.0, high_inclusive=False),
         Parameter("x", 5, "1", "x", kind="int", low=2, high=10 ** 8),
         Parameter("x", 1e-3, "s", "x", low=0.0),
         # validated value by value: a bound no float holds, a kind numpy does not check
         Parameter("x", 5, "1", "x", kind="int", low=2, high=2 ** 63 + 1),
         Parameter("x", "a", "", "x", kind="str", choices=("a",))]
GRIDS = [(0.0, 1.0, 5), (-1.0, 0.5, 7), (0.0, 0.999, 4), (2.0, 12.0, 6), (1.0, 2.0, 3),
         (2.0, 1e9, 3), (0.5, 1.5, 3), (-1.0, -2.0, 2)]


def scalar_path(spec, values):
    try:
        return tuple(spec.validate(v, "owner") for v in values.tolist())
    except Exception as exc:  # noqa: BLE001 - the message is compared
        return type(exc), str(exc)


@pytest.mark.parametrize("spec", SPECS, ids=lambda s: f"{s.kind}-{s.low}-{s.high}")
@pytest.mark.parametrize("start, stop, num", GRIDS)
def test_a_grid_validated_as_a_whole_gives_the_values_and_messages_of_each(spec, start, stop,
                                                                          num):
    values = np.linspace(start, stop, num)
    try:
        got = spec.validate_many(values, "owner")
    except Exception as exc:  # noqa: BLE001
        got = type(exc), str(exc)
    want = scalar_path(spec, values)
    assert got == want
    if isinstance(want, tuple) and want and not isinstance(want[0], type):
        assert [type(v) for v in got] == [type(v) for v in want]


def test_a_grid_is_not_validated_value_by_value(monkeypatch):
    calls = []
    original = Parameter.validate

    def counted(self, value, owner):
        calls.append(1)
        return original(self, value, owner)

    monkeypatch.setattr(Parameter, "validate", counted)
    scene = load_scene({"study": "squeegee-stroke", "models": {"motion": "sinusoidal"},
                        "parameters": {"time": {"start": 0.0, "stop": 0.03, "num": 100001}}})
    assert len(scene.values("time")) == 100001
    assert len(calls) < 100  # was one call per grid value


def test_a_400001_point_grid_loads_quickly():
    scene = {"study": "squeegee-stroke", "models": {"motion": "sinusoidal"},
             "parameters": {"time": {"start": 0.0, "stop": 0.03, "num": 400001}}}
    best = math.inf
    for _ in range(2):
        start = time.perf_counter()
        load_scene(scene)
        best = min(best, time.perf_counter() - start)
    assert best < 0.5  # 1.46 s value by value, 0.07 s as a whole (2-core machine)


def test_an_int_grid_names_its_first_fractional_value():
    with pytest.raises(SceneError, match=r"'n_particles' = 2.5 is not allowed.*2.5 is not a "
                                         r"whole number"):
        load_scene({"study": "packing-convergence", "models": {"distribution": "equal"},
                    "parameters": {"n_particles": {"start": 2, "stop": 4, "num": 5}}})


def test_a_grid_out_of_range_names_its_first_value_out_of_range():
    with pytest.raises(SceneError, match=r"'n_particles' = 1.0 is not allowed; it must be an "
                                         r"integer in \[2, 1e\+08\]"):
        load_scene({"study": "packing-convergence", "models": {"distribution": "equal"},
                    "parameters": {"n_particles": {"start": 1, "stop": 0, "num": 2}}})


@pytest.mark.parametrize("values", [[-0.0, 0.0], [0.0, 1.0, 2.0, 1.0, 2.0], [3.0, 2.0, 3.0],
                                    [1.0, 2.0, 3.0]])
def test_a_grids_repeat_is_found_as_in_a_list(values):
    spec = Parameter("x", 0.0, "1", "x")
    arr = np.asarray(values)
    want = _repeats(tuple(values))
    if not want:
        assert len(_sweep(arr, {"start": 0, "stop": 1, "num": arr.size}, spec, "o")) == arr.size
        return
    j, i = want[0]
    with pytest.raises(SceneError, match=rf"points {j + 1} and {i + 1} of {arr.size}"):
        _sweep(arr, {"start": 0, "stop": 1, "num": arr.size}, spec, "o")
