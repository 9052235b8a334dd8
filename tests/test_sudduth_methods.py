"""The method axis of the viscosity-work-precision study: Sudduth's form (6.10) integrated by
several scipy integrators, with the points a method refuses or would take seconds over left
NaN and said why."""

from __future__ import annotations

import warnings

import mpmath
import numpy as np
import pytest
import xarray as xr

import solderpaste
from solderpaste import io
from solderpaste.core.errors import SceneError

METHODS = ["DOP853", "RK45", "LSODA", "Radau"]


def _run(models=None, **parameters):
    scene = {"study": "viscosity-work-precision",
             "parameters": {"num_phi": 20, "repeats": 1, **parameters}}
    if models is not None:
        scene["models"] = {"viscosity": models}
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)  # no slow-Radau warning escapes
        return solderpaste.run(scene)


@pytest.fixture(scope="module")
def four():
    return _run(n=[0.0, 1.5, 2.0], rtol=[1e-3, 1e-6, 1e-13], integrator=METHODS)


def test_a_method_list_adds_the_method_dimension_first_with_its_coordinate(four):
    for name in ("max_relative_error", "wall_time"):
        assert four[name].dims == ("integrator", "n", "rtol")
    assert four["integrator"].dims == ("integrator",)
    assert list(four["integrator"].values) == METHODS
    assert list(four["reference_model"].values) == ["arrhenius", "modified-n", "mooney"]


def test_without_a_method_list_the_dataset_keeps_its_dimensions_and_names_the_method():
    ds = _run(n=[1.5], rtol=[1e-4])
    assert ds["max_relative_error"].dims == ("n", "rtol")
    assert ds["integrator"].dims == () and str(ds["integrator"].values) == "DOP853"
    assert "skip_reason" not in ds and ds.attrs["skipped_points"] == 0
    own = _run({"name": "sudduth", "method": "LSODA"}, n=[1.5], rtol=[1e-4])
    assert str(own["integrator"].values) == "LSODA"
    one = _run(n=[1.5], rtol=[1e-4], integrator=["LSODA"])  # a list, even of one: a dimension
    assert one["max_relative_error"].dims == ("integrator", "n", "rtol")


def test_each_method_gives_the_one_method_study_values_bit_for_bit(four):
    for method in METHODS:
        alone = _run({"name": "sudduth", "method": method}, n=[0.0, 1.5, 2.0],
                     rtol=[1e-3, 1e-6, 1e-13] if method in ("DOP853", "Radau") else
                     [1e-3, 1e-6])
        got = four.sel({"integrator": method, "rtol": alone["rtol"]})
        ok = np.isfinite(alone["max_relative_error"].values)
        assert ok.sum() >= 6
        np.testing.assert_array_equal(got["max_relative_error"].values[ok],
                                      alone["max_relative_error"].values[ok])
        assert (got["max_relative_error"].values[ok] > 0).all()
        assert (got["max_relative_error"].values < got["rtol"].values)[ok].all()


def test_a_refused_method_and_rtol_is_nan_with_its_reason_not_a_failed_scene(four):
    for method in ("RK45", "LSODA"):
        at = four.sel({"integrator": method, "rtol": 1e-13})
        assert np.isnan(at["max_relative_error"]).all() and np.isnan(at["wall_time"]).all()
        for reason in at["skip_reason"].values:
            assert reason.startswith("refused: ") and "1e-12" in reason and method in reason
        fine = four.sel({"integrator": method, "rtol": [1e-3, 1e-6]})
        assert np.isfinite(fine["max_relative_error"]).all()
        assert (fine["skip_reason"] == "").all()
    assert (four["skip_reason"].sel({"integrator": "DOP853"}) == "").all()
    assert np.isfinite(four["max_relative_error"].sel({"integrator": "DOP853"})).all()


def test_a_slow_radau_point_is_skipped_with_the_models_warning_as_its_reason():
    # About 1.05e4 steps at n = 5 and rtol = 1e-10 up to s = 20.7 (seconds): the model
    # warns before its first step, and the study skips the point instead of waiting.
    ds = _run(n=[5.0], rtol=[1e-4, 1e-10], integrator=["Radau"])
    at = {"integrator": "Radau", "n": 5.0}
    err, reason = ds["max_relative_error"].sel(at), ds["skip_reason"].sel(at)
    assert np.isfinite(err.sel(rtol=1e-4)) and str(reason.sel(rtol=1e-4).values) == ""
    assert np.isnan(err.sel(rtol=1e-10))
    text = str(reason.sel(rtol=1e-10).values)
    assert text.startswith("skipped as slow: ") and "steps" in text
    assert "allow_slow_radau = true" in text
    assert ds.attrs["skipped_points"] == 1


def test_allow_slow_radau_runs_the_points_the_model_warns_of(monkeypatch):
    # A threshold of 50 steps (instead of 5 000) makes rtol = 1e-4 at n = 2 "slow" (83 steps)
    # at no cost: skipped by default, computed (and equal to its unchecked value) if allowed.
    import solderpaste.viscosity.sudduth as sudduth

    reference = _run(n=[2.0], rtol=[1e-4], integrator=["Radau"])
    monkeypatch.setattr(sudduth, "_RADAU_STEPS", 50)
    skipped = _run(n=[2.0], rtol=[1e-4], integrator=["Radau"])
    assert np.isnan(skipped["max_relative_error"]).all()
    allowed = _run(n=[2.0], rtol=[1e-4], integrator=["Radau"], allow_slow_radau=True)
    assert "skip_reason" not in allowed and allowed.attrs["skipped_points"] == 0
    np.testing.assert_array_equal(allowed["max_relative_error"].values,
                                  reference["max_relative_error"].values)


def test_the_figure_draws_a_legend_entry_per_method(four):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from solderpaste.plot.viscosity import plot_work_precision

    fig = plot_work_precision(four)
    ax = fig.axes[0]
    legends = {lg.get_title().get_text(): [t.get_text() for t in lg.get_texts()]
               for lg in ax.findobj(matplotlib.legend.Legend)}
    assert legends["integrator"] == METHODS
    assert legends["exponent"] == ["n = 0 vs arrhenius", "n = 1.5 vs modified-n",
                                   "n = 2 vs mooney"]
    styles = {line.get_linestyle() for line in ax.get_lines()}
    assert len(styles) == 4 and len(ax.get_lines()) == 4 * 3
    plt.close(fig)
    only = _run(n=[1.5], rtol=[1e-13], integrator=["DOP853", "RK45"])
    fig = plot_work_precision(only)
    texts = [t.get_text() for lg in fig.axes[0].findobj(matplotlib.legend.Legend)
             if lg.get_title().get_text() == "integrator" for t in lg.get_texts()]
    assert texts == ["DOP853", "RK45 (none computed)"]
    plt.close(fig)


def test_the_dataset_survives_a_netcdf_round_trip(four, tmp_path):
    group = io.save(four, tmp_path / "four.nc")
    back = io.open_study(tmp_path / "four.nc", group)
    xr.testing.assert_identical(back, four)
    reason = back["skip_reason"].sel({"integrator": "RK45", "rtol": 1e-13, "n": 2.0}).item()
    assert reason.startswith("refused: ")
    one = _run(n=[1.5], rtol=[1e-4])
    group = io.save(one, tmp_path / "one.nc")
    xr.testing.assert_identical(io.open_study(tmp_path / "one.nc", group), one)


def test_the_method_axis_streams_into_an_archive_as_it_is_held_in_memory(tmp_path):
    from solderpaste.core.dataset import strip_timings
    from solderpaste.studies.runner import run_scene

    scene = {"study": "viscosity-work-precision",
             "parameters": {"n": [1.5], "rtol": [1e-4, 1e-13], "integrator": ["DOP853", "RK45"],
                            "num_phi": 20, "repeats": 1}}
    memory = run_scene(scene)
    run_scene(scene, archive=tmp_path / "s.nc", stream=True)
    stored = io.open_study(tmp_path / "s.nc")
    xr.testing.assert_identical(strip_timings(stored), strip_timings(memory))
    assert np.isnan(stored["max_relative_error"].sel({"integrator": "RK45", "rtol": 1e-13})).all()


def test_the_methods_are_given_in_one_place():
    with pytest.raises(SceneError, match="method = 'RK45'.*in \\[parameters\\] only"):
        _run({"name": "sudduth", "method": "RK45"}, n=[1.5], rtol=[1e-4], integrator=["DOP853"])


def test_exponents_beyond_the_closed_forms_compare_with_the_exact_integral():
    ds = _run(n=[0.5, 3.0, 5.0], rtol=[1e-4, 1e-10], integrator=["DOP853", "LSODA"])
    assert list(ds["reference_model"].values) == ["exact-integral"] * 3
    err = ds["max_relative_error"]
    assert np.isfinite(err).all() and (err > 0).all() and (err < ds["rtol"]).all()
    with pytest.raises(SceneError, match="'n'"):
        _run(n=[5.5], rtol=[1e-4])


def test_the_exact_integral_is_accurate_to_a_few_ulp_against_mpmath():
    from solderpaste.core.viscosity import log1m_ratio
    from solderpaste.studies.viscosity import _exact_log_relative_viscosity

    phi_m = 0.6
    phi = phi_m * (1.0 - np.geomspace(1.0, 1e-13, 60)[1:])
    s = -log1m_ratio(phi, phi_m)
    mpmath.mp.dps = 50
    worst = {}
    for n in (0.0, 0.3, 1.0, 1.5, 2.7, 3.7, 4.5, 5.0):
        a = n - 1.0
        got = _exact_log_relative_viscosity(n, 2.5, phi, phi_m)
        exact = [mpmath.mpf(2.5) * mpmath.mpf(phi_m)
                 * (mpmath.expm1(mpmath.mpf(a) * mpmath.mpf(x)) / mpmath.mpf(a) if a
                    else mpmath.mpf(x)) for x in s]
        worst[n] = max(float(abs((g - e) / e)) for g, e in zip(got, exact))
    assert max(worst.values()) < 2 * 2.2e-16, worst  # measured 3.1e-16 (1.4 ulp)
    # Rounding a s alone (no two-product) errs by up to a s/2 ulp: 7e-15 (32 ulp) at n = 4.5.
    naive = 2.5 * phi_m * np.expm1(3.5 * s) / 3.5
    exact = [2.5 * phi_m * mpmath.expm1(mpmath.mpf(3.5) * mpmath.mpf(x)) / mpmath.mpf(3.5)
             for x in s]
    assert max(float(abs((g - e) / e)) for g, e in zip(naive, exact)) > 10 * worst[4.5]
