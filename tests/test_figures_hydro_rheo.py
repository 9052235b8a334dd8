"""The hydrodynamics, pair-forces and rheology figures say what their Datasets hold: thesis
values as markers, uncertainties as bands or bars, results beyond a model's declared range
dotted, exact zeros at the axis floor, plain tick labels on narrow log axes, and legends
that name what they draw. Each test reads the figure object, not its picture."""

from __future__ import annotations

import json

import matplotlib
import numpy as np
import pytest
import xarray as xr

matplotlib.use("Agg", force=True)
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import PolyCollection  # noqa: E402
from matplotlib.ticker import LogFormatterSciNotation, ScalarFormatter  # noqa: E402

from solderpaste.plot import hydrodynamics, pair_forces, rheology  # noqa: E402
from solderpaste.plot._common import plain_log_ticks  # noqa: E402


@pytest.fixture(autouse=True)
def _close():
    yield
    plt.close("all")


def _labels(ax):
    legend = ax.get_legend()
    return [t.get_text() for t in legend.get_texts()] if legend else []


def _fig_labels(fig):
    return [t.get_text() for ax in fig.axes for t in (ax.get_legend().get_texts()
                                                     if ax.get_legend() else [])] + \
        [t.get_text() for leg in fig.legends for t in leg.get_texts()]


# -- hydrodynamics: Figures 6.12-6.14 ---------------------------------------------------------
def _ratio_ds(gaps, alphas=(0.5, 0.8, 0.9, 1.0)):
    gaps, alphas = np.asarray(gaps, float), np.asarray(alphas, float)
    shape = (2, gaps.size, alphas.size)
    value = np.broadcast_to(alphas, shape).copy()
    return xr.Dataset(
        {"force_ratio_along": (("model", "gap_ratio", "size_ratio"), value),
         "force_ratio_across": (("model", "gap_ratio", "size_ratio"), value ** 0.5)},
        coords={"model": ["thesis", "exact"], "gap_ratio": gaps, "size_ratio": alphas},
        attrs={"title": "Thesis Figure 6.14"})


def test_thesis_figure_6_14_values_are_the_thesis_text():
    # section 6.2.2 B: alpha 0.9 -> f_par 0.88, f_perp 0.92; alpha 0.8 -> 0.64, 0.74
    assert hydrodynamics.THESIS_FIGURE_6_14["gap_ratio"] == 0.15
    assert hydrodynamics.THESIS_FIGURE_6_14["points"] == ((0.9, 0.88, 0.92),
                                                          (0.8, 0.64, 0.74))


def test_force_ratio_draws_the_thesis_values_as_markers():
    ax = hydrodynamics.plot_force_ratio(_ratio_ds([0.15])).axes[0]
    thesis = {line.get_label(): line for line in ax.lines if "thesis (section" in
              line.get_label()}
    assert len(thesis) == 2
    par = next(v for k, v in thesis.items() if k.startswith("f_par"))
    perp = next(v for k, v in thesis.items() if k.startswith("f_perp"))
    assert par.get_linestyle() == "None" and par.get_marker() == "D"
    np.testing.assert_allclose(par.get_xydata(), [[0.9, 0.88], [0.8, 0.64]])
    np.testing.assert_allclose(perp.get_xydata(), [[0.9, 0.92], [0.8, 0.74]])
    assert any("thesis (section 6.2.2 B" in t for t in _labels(ax))


def test_force_ratio_leaves_out_the_thesis_values_at_another_gap():
    ax = hydrodynamics.plot_force_ratio(_ratio_ds([0.3])).axes[0]
    assert not any("thesis (section" in line.get_label() for line in ax.lines)


def test_force_ratio_marks_the_points_of_a_coarse_alpha_grid():
    ax = hydrodynamics.plot_force_ratio(_ratio_ds([0.3], alphas=(0.8, 1.0))).axes[0]
    assert all(line.get_marker() == "o" for line in ax.lines)


def test_pair_forces_panels_name_figures_6_12_and_6_13():
    gaps, alphas = np.linspace(0.02, 0.5, 5), np.array([1.0, 0.8])
    dims = ("model", "gap_ratio", "size_ratio")
    value = np.ones((1, 5, 2))
    ds = xr.Dataset({f"force_{k}_{p}": (dims, value) for k in ("along", "across")
                     for p in ("equal", "unequal")},
                    coords={"model": ["thesis"], "gap_ratio": gaps, "size_ratio": alphas})
    titles = [ax.get_title() for ax in hydrodynamics.plot_pair_forces(ds).axes]
    assert titles[0].startswith("Figure 6.12") and titles[1].startswith("Figure 6.13")


def test_one_gap_ratio_draws_the_ratios_against_alpha_and_says_so():
    ds = _ratio_ds([0.15])
    ax = hydrodynamics.plot_pair_forces(ds).axes[0]  # ratios only: drawn against the gap
    assert "one gap ratio only (epsilon = 0.15)" in ax.get_title()
    curves = [line for line in ax.lines if line.get_label().endswith("epsilon = 0.15")]
    assert curves and all(np.array_equal(line.get_xdata(), ds["size_ratio"].values)
                          for line in curves)


def test_ratios_against_a_gap_grid_have_one_colour_per_alpha():
    ds = _ratio_ds(np.linspace(0.02, 0.5, 25), alphas=(0.5, 0.6, 0.7, 0.8, 0.9, 1.0))
    ax = hydrodynamics.plot_pair_forces(ds).axes[0]
    colours = {line.get_label().split("alpha = ")[1]: line.get_color() for line in ax.lines}
    assert len(set(colours.values())) == len(colours) == 3
    assert {line.get_marker() for line in ax.lines} == {"", "o"}  # one marker per model


# -- hydrodynamics: lubrication accuracy, wall resistance, work-precision ------------------
def _lubrication_ds():
    gap = np.geomspace(1e-4, 2.0, 12)
    lam = np.array([0.5, 1.0])
    base = np.broadcast_to(gap[:, None], (12, 2))
    squeeze = np.stack([0.5 * base, 0.5 * base, 1e-5 * base])
    shear = squeeze.copy()
    shear[0, -2:, :] = np.nan
    inside = np.ones((3, 12, 2), dtype=np.int8)
    inside[2, -4:, :] = 0
    return xr.Dataset(
        {"squeeze_relative_error": (("model", "gap", "size_ratio"), squeeze),
         "shear_relative_error": (("model", "gap", "size_ratio"), shear * [[[1]], [[2]],
                                                                             [[1]]]),
         "exact_relative_error_estimate": (("gap", "size_ratio"), np.full((12, 2), 1e-6)),
         "within_declared_range": (("model", "gap", "size_ratio"), inside)},
        coords={"model": ["a", "b", "c"], "gap": gap, "size_ratio": lam},
        attrs={"title": "lubrication"})


def test_lubrication_accuracy_draws_the_reference_band_and_greys_errors_below_it():
    fig = hydrodynamics.plot_lubrication_accuracy(_lubrication_ds())
    left = fig.axes[0]
    assert any(isinstance(c, PolyCollection) for c in left.collections)
    assert any("reference accuracy" in t for t in _fig_labels(fig))
    grey = [line for line in left.lines if line.get_color() == "0.6"
            and np.isfinite(line.get_ydata()).any()]
    assert grey and all(np.nanmax(line.get_ydata()) < 1e-6 for line in grey)
    coloured = [line for line in left.lines if line.get_color() != "0.6"
                and line.get_color() != "grey"]
    assert all(np.nanmin(np.asarray(line.get_ydata(), float)) >= 1e-6 for line in coloured
               if np.isfinite(np.asarray(line.get_ydata(), float)).any())


def test_lubrication_accuracy_dots_beyond_the_declared_range_and_counts_the_gaps():
    fig = hydrodynamics.plot_lubrication_accuracy(_lubrication_ds())
    right = fig.axes[1]
    dotted = [line for line in right.lines if line.get_linestyle() == ":"
              and np.isfinite(line.get_ydata()).any() and line.get_color() != "grey"]
    assert dotted
    assert any("beyond the declared range" in t for t in _fig_labels(fig))
    notes = [t.get_text() for t in right.texts]
    assert any(n.startswith("4 points undefined") for n in notes)  # 2 gaps x 2 size ratios


def test_lubrication_accuracy_merges_equal_models_and_spells_out_the_size_ratio():
    labels = _fig_labels(hydrodynamics.plot_lubrication_accuracy(_lubrication_ds()))
    assert "b (squeeze = a: wide line)" in labels
    assert "size ratio 0.5" in labels and not any("lam" in t for t in labels)


def test_wall_resistance_dots_beyond_range_and_merges_identical_curves():
    eps = np.geomspace(1e-3, 2.0, 10)
    par = np.stack([1.0 / eps, 2.0 / eps, 3.0 / eps])
    par[0, -1] = 0.0
    normal = np.stack([1.0 / eps, 5.0 / eps, 5.0 / eps])
    inside = np.ones((3, 10), dtype=np.int8)
    inside[1, 6:] = 0
    ds = xr.Dataset(
        {"parallel_resistance": (("model", "gap_ratio"), par),
         "normal_resistance": (("model", "gap_ratio"), normal),
         "squeegee_resistance_ratio": ("model", [0.8, 0.9, 0.95]),
         "within_declared_range": (("model", "gap_ratio"), inside)},
        coords={"model": ["thesis", "gcb", "faxen"], "gap_ratio": eps},
        attrs={"title": "wall", "reference_gap_ratio": float(eps[7])})
    ax = hydrodynamics.plot_wall_resistance(ds).axes[0]
    labels = _labels(ax)
    assert "parallel, gcb ((3.7) ratio 0.900, beyond the declared range)" in labels
    assert "normal, faxen (= gcb: wide line)" in labels
    assert any("beyond the declared range (dotted)" == t for t in labels)
    gcb = [line for line in ax.lines if line.get_linestyle() == ":"]
    assert gcb and all(np.isnan(line.get_ydata()[:5]).all() for line in gcb)
    assert any("1 value(s) <= 0" in t.get_text() for t in ax.texts)


def test_resistance_work_precision_draws_the_estimates_against_terms():
    terms = np.array([16, 32, 64])
    err = np.array([[[1e-3, 1e-4, 1e-5]]])
    ds = xr.Dataset(
        {"max_relative_error": (("function", "size_ratio", "terms"), err),
         "max_error_estimate": (("function", "size_ratio", "terms"), 10 * err),
         "wall_time": (("function", "size_ratio", "terms"), np.full((1, 1, 3), 3e-4)),
         "reference_error_estimate": (("function", "size_ratio"), [[2e-6]])},
        coords={"function": ["X11A"], "size_ratio": [1.0], "terms": terms},
        attrs={"title": "wp", "reference_terms": "160"})
    fig = hydrodynamics.plot_resistance_work_precision(ds)
    error_axis = fig.axes[0]
    assert [t.get_text() for t in error_axis.get_xticklabels()] == ["16", "32", "64"]
    estimate = [line for line in error_axis.lines if line.get_linestyle() == ":"
                and len(line.get_xdata())]
    np.testing.assert_allclose(estimate[0].get_ydata(), [1e-2, 1e-3, 1e-4])
    assert any(np.allclose(line.get_ydata(), 2e-6) for line in error_axis.lines)
    labels = _fig_labels(fig)
    assert "reference estimate (160 terms; grey, the function's style)" in labels
    assert "X11A, size ratio 1" in labels


# -- pair forces ------------------------------------------------------------------------------
def _class_ds(scale):
    # (distribution, seed, size_class): the seeds' means differ by 0.1e-9 and 0.2e-9
    along = np.array([[[1.0, 1.2 * scale], [1.1, 1.4 * scale]]]) * 1e-9
    return xr.Dataset(
        {"class_mean_force_along": (("distribution", "seed", "size_class"), along),
         "class_mean_force_across": (("distribution", "seed", "size_class"), along / 2)},
        coords={"distribution": ["equal"], "seed": [0, 1], "size_class": [0, 1],
                "size_class_lower": ("size_class", [0.0, 1.0]),
                "size_class_upper": ("size_class", [1.0, 2.0])},
        attrs={"title": "pairs", "solid_fraction": 0.5})


def test_forces_by_class_draws_the_spread_over_the_seeds():
    fig = pair_forces.plot_forces_by_class(_class_ds(1.0))
    ax = fig.axes[0]
    (container,) = ax.containers
    segments = container.lines[2][0].get_segments()
    np.testing.assert_allclose([s[:, 1] for s in segments],
                               [[1.0e-9, 1.1e-9], [1.2e-9, 1.4e-9]])
    assert "2 seeds" in ax.get_legend().get_title().get_text()


def test_forces_by_class_axis_is_linear_under_a_decade_and_log_over():
    assert pair_forces.plot_forces_by_class(_class_ds(1.0)).axes[1].get_yscale() == "linear"
    assert pair_forces.plot_forces_by_class(_class_ds(100.0)).axes[1].get_yscale() == "log"


# -- rheology ---------------------------------------------------------------------------------
def _oscillatory_ds():
    f = np.array([50.0, 90.0])
    loss = np.array([[6.3e4, 9.5e4], [6.3e4, 9.5e4]])
    return xr.Dataset(
        {"storage_modulus": (("experiment", "frequency"), loss / 3,
                             {"long_name": "storage modulus G'"}),
         "loss_modulus": (("experiment", "frequency"), loss,
                          {"long_name": "loss modulus G''"}),
         "phase_shift": (("experiment", "frequency"), np.full((2, 2), 1.2)),
         "power_law_coefficient": (("experiment", "modulus"), [[500.0, 1100.0],
                                                               [270.0, 1100.0]]),
         "power_law_exponent": (("experiment", "modulus"), [[0.665, 0.699], [0.723, 0.699]])},
        coords={"experiment": ["second", "third"],
                "stress_amplitude": ("experiment", [500.0, 1000.0]),
                "frequency": ("frequency", f, {"units": "Hz"}),
                "modulus": ["storage", "loss"]},
        attrs={"title": "Thesis 4.1.4"})


def test_moduli_legend_names_the_amplitudes_and_the_fit_exponents():
    fig = rheology.plot_oscillatory_moduli(_oscillatory_ds())
    labels = _labels(fig.axes[0])
    assert "second (500 Pa): loss modulus G''" in labels
    assert "third (1000 Pa): fit G' = a omega^b, b = 0.723" in labels
    loss = [line for line in fig.axes[0].lines if line.get_label().endswith("G''")
            and line.get_marker() == "o"]
    assert loss[0].get_markersize() > loss[1].get_markersize()  # both show where they meet


def test_moduli_and_phase_shift_have_plain_ticks_on_a_narrow_axis():
    ax = rheology.plot_oscillatory_moduli(_oscillatory_ds()).axes[0]
    assert isinstance(ax.xaxis.get_minor_formatter(), ScalarFormatter)
    ax.figure.canvas.draw()
    shown = [t.get_text() for t in ax.get_xticklabels(minor=True) if t.get_text()]
    assert "60" in shown and not any("10^" in t or "times" in t for t in shown)
    phase = rheology.plot_phase_shift(_oscillatory_ds()).axes[0]
    assert isinstance(phase.xaxis.get_minor_formatter(), ScalarFormatter)
    assert _labels(phase) == ["second (500 Pa)", "third (1000 Pa)"]


def test_plain_log_ticks_keeps_powers_of_ten_on_a_wide_axis():
    fig, ax = plt.subplots()
    ax.loglog([1.0, 1e5], [1.0, 2.0])
    plain_log_ticks(ax.xaxis)
    assert isinstance(ax.xaxis.get_major_formatter(), LogFormatterSciNotation)
    ax.set_xlim(30.0, 300.0)
    plain_log_ticks(ax.xaxis)
    assert isinstance(ax.xaxis.get_major_formatter(), ScalarFormatter)


def test_superposed_work_precision_draws_zeros_at_the_floor_estimates_and_knobs():
    orders, tols = np.array([2, 4]), np.array([1e-2, 1e-4])
    ds = xr.Dataset(
        {"gauss_legendre_error": (("model", "order"), [[1e-2, 1e-8]]),
         "gauss_legendre_error_estimate": (("model", "order"), [[1e-1, 1e-7]]),
         "gauss_legendre_wall_time": (("model", "order"), [[1e-4, 2e-4]]),
         "quad_error": (("model", "tolerance"), [[1e-3, 0.0]]),
         "quad_error_estimate": (("model", "tolerance"), [[1e-2, 1e-9]]),
         "quad_wall_time": (("model", "tolerance"), [[1e-3, 2e-3]])},
        coords={"model": ["casson"], "order": orders, "tolerance": tols},
        attrs={"title": "wp"})
    ax = rheology.plot_superposed_work_precision(ds).axes[0]
    assert ax.get_ylim()[0] == pytest.approx(1e-10)  # a decade below the smallest positive
    floor = [line for line in ax.lines if line.get_marker() == "v" and len(line.get_xdata())]
    np.testing.assert_allclose(floor[0].get_xydata(), [[2e-3, 1e-10]])
    labels = _labels(ax)
    assert "error exactly 0 (1; drawn at the axis floor)" in labels
    assert "error estimate of the quadrature (open, dotted)" in labels
    assert {"2", "4", "1e-02", "1e-04"} <= {t.get_text() for t in ax.texts}


def test_stand_in_flow_curves_say_so_and_amplitudes_are_spelled_out():
    rate = np.array([1.0, 10.0])
    dims = ("model", "steady_rate", "strain_amplitude")
    ds = xr.Dataset(
        {"steady_stress": (dims, np.ones((1, 2, 1))), "mean_stress": (dims, np.ones((1, 2, 1))),
         "stress_ratio": (dims, np.ones((1, 2, 1)))},
        coords={"model": ["Carreau"], "steady_rate": rate,
                "strain_amplitude": ("strain_amplitude", [0.5], {"units": "1"})},
        attrs={"title": "Thesis Figure 3.9: steady and mean"})
    for plot in (rheology.plot_superposed_mean_stress, rheology.plot_superposed_stress_ratio):
        ax = plot(ds).axes[0]
        assert "illustrative flow curves" in ax.get_title()
        assert not any("strain_amplitude" in t for t in _labels(ax))
        assert any("strain amplitude 0.5" in t for t in _labels(ax))
    ds.attrs["data"] = "measured"
    assert "illustrative" not in rheology.plot_superposed_mean_stress(ds).axes[0].get_title()


def test_flow_curve_fit_draws_fits_on_a_fine_grid_with_parameters_and_rms():
    rate = np.geomspace(0.01, 300.0, 6)
    tau0, eta = 300.0, 20.0
    stress = (np.sqrt(tau0) + np.sqrt(eta * rate)) ** 2
    ds = xr.Dataset(
        {"measured_shear_stress": ("observation", stress),
         "fitted_shear_stress": (("model", "observation"), stress[None, :]),
         "yield_stress": ("model", [tau0], {"units": "Pa"}),
         "infinite_shear_viscosity": ("model", [eta], {"units": "Pa s"}),
         "rms_residual": ("model", [0.0205]),
         "fit_success": ("model", np.array([1], dtype=np.int8))},
        coords={"model": ["casson"], "model_name": ("model", ["casson"]),
                "model_parameters": ("model", ["{}"]),
                "free_parameters": ("model", [json.dumps(["yield_stress",
                                                          "infinite_shear_viscosity"])]),
                "shear_rate": ("observation", rate)},
        attrs={"title": "fit"})
    ax = rheology.plot_flow_curve_fit(ds).axes[0]
    fit = next(line for line in ax.lines if line.get_label().startswith("casson fitted"))
    assert len(fit.get_xdata()) == 200
    np.testing.assert_allclose(fit.get_ydata()[[0, -1]], stress[[0, -1]], rtol=1e-12)
    assert fit.get_label() == ("casson fitted: yield_stress = 300 Pa, "
                               "infinite_shear_viscosity = 20 Pa s, rms 0.0205")
