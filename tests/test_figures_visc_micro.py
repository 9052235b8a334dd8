"""The viscosity and microstructure figures: panel titles kept, an axis cut where one curve
runs to 1e38 (and the cut curve named), the thesis' values of Table 6.1 and of Figures 5.23,
5.24 drawn as markers, the powders' ratios grouped and coloured on a log axis, the design
map's indistinguishable points outlined and its NaN points noted, the cross-section saying
which packing it shows, "µm", and :func:`draw` refusing by name what it cannot draw."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import xarray as xr

import matplotlib

matplotlib.use("Agg", force=True)
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.colors import to_hex  # noqa: E402
from matplotlib.ticker import StrMethodFormatter  # noqa: E402

import solderpaste  # noqa: E402
from solderpaste.core.errors import ParameterError  # noqa: E402
from solderpaste.plot import draw  # noqa: E402
from solderpaste.plot.microstructure import THESIS_NEIGHBOURS  # noqa: E402
from solderpaste.plot.viscosity import THESIS_TABLE_6_1, VISCOSITY_AXIS_TOP  # noqa: E402

SIGMAS = ["sigma=0.00", "sigma=0.22", "sigma=0.30"]
MODELS = ["Sengun (6.12)", "Eq. (6.17)"]

#: Table 6.1 of the thesis as printed (section 6.1.3 B), in the order the bars are drawn:
#: model, fraction 0.50 then 0.48, pairs 0.00/0.22, 0.00/0.30, 0.22/0.30.
TABLE_6_1 = {("Sengun (6.12)", 0.50): (1.78, 2.28, 1.28),
             ("Sengun (6.12)", 0.48): (1.46, 1.71, 1.18),
             ("Eq. (6.17)", 0.50): (1.49, 1.76, 1.18), ("Eq. (6.17)", 0.48): (1.37, 1.55, 1.14)}


@pytest.fixture(autouse=True)
def _close():
    yield
    plt.close("all")


def _legend(ax) -> list[str]:
    legend = ax.get_legend()
    return [t.get_text() for t in legend.get_texts()] if legend else []


def _line(ax, label):
    return next(line for line in ax.lines if line.get_label() == label)


def _ratio_ds(values: np.ndarray, study="powder-viscosity", stds=(0.0, 0.23, 0.31)):
    """A powder-viscosity Dataset with viscosity ratios ``values`` (model, numerator,
    denominator, compare_phi) and error ``0.1 * values``."""
    coords = {"model": MODELS, "distribution": SIGMAS, "numerator": SIGMAS,
              "denominator": SIGMAS, "compare_phi": [0.5, 0.48], "phi": [0.0, 0.5]}
    dims = ("model", "numerator", "denominator", "compare_phi")
    return xr.Dataset(
        {"viscosity_ratio": (dims, values, {"units": "1", "long_name": "ratio"}),
         "viscosity_ratio_error": (dims, 0.1 * values),
         "radius_relative_std": (("distribution",), np.array(stds)),
         "relative_viscosity": (("model", "distribution", "phi"), np.ones((2, 3, 2)))},
        coords=coords, attrs={"solderpaste_study": study, "title": "test powders"})


def _table_values(scale: float = 1.0) -> np.ndarray:
    """Ratios whose upper pairs are the thesis' times ``scale`` (lower pairs their inverse)."""
    values = np.ones((2, 3, 3, 2))
    for (model, phi), row in TABLE_6_1.items():
        m, p = MODELS.index(model), [0.5, 0.48].index(phi)
        for (a, b), value in zip([(0, 1), (0, 2), (1, 2)], row):
            values[m, a, b, p] = value * scale
            values[m, b, a, p] = 1 / (value * scale)
    return values


# -- 1: the panels of the powders' viscosity keep their model titles ---------------------------

def test_powder_viscosity_keeps_model_titles_and_puts_study_title_above():
    ds = _ratio_ds(_table_values())
    fig = draw(ds, "curves")
    assert [ax.get_title() for ax in fig.axes] == MODELS
    assert fig._suptitle is not None
    assert "relative viscosity of simulated powders" in fig._suptitle.get_text()
    assert "test powders" in fig._suptitle.get_text()


# -- 2: the axis of the viscosity curves is cut, the cut curve named ---------------------------

def test_viscosity_curves_cut_at_axis_top_and_name_the_curve_cut_off():
    ds = solderpaste.run({"study": "viscosity-curves",
                          "models": {"viscosity": ["mooney", "krieger-dougherty"]},
                          "parameters": {"phi": {"start": 0.0, "stop": 0.59, "num": 60},
                                         "phi_m": 0.6}})
    ax = draw(ds, "curves").axes[0]
    assert ax.get_yscale() == "log"
    assert ax.get_ylim()[1] == VISCOSITY_AXIS_TOP
    labels = _legend(ax)
    mooney = float(ds["relative_viscosity"].sel(model="mooney").max())
    assert 1e38 < mooney < 1e39
    assert f"mooney -> {mooney:.0e}".replace("e+", "e") + " at phi = 0.59 (off the axis)" \
        in labels
    assert "krieger-dougherty" in labels  # below the top: not marked
    # a triangle where Mooney leaves the axis, at its top
    assert len(ax.lines) == 2  # the curves alone
    marks = [c.get_offsets() for c in ax.collections]
    assert len(marks) == 1 and marks[0][0][1] == VISCOSITY_AXIS_TOP
    assert 0.5 < marks[0][0][0] < 0.55  # where Mooney crosses 1e4
    # the bottom follows the curves, not 38 decades of autoscaling
    assert ax.get_ylim()[0] > 0.5


def test_viscosity_curves_below_the_top_are_not_cut():
    ds = solderpaste.run({"study": "viscosity-curves", "models": {"viscosity": ["mooney"]},
                          "parameters": {"phi": {"start": 0.0, "stop": 0.4, "num": 20},
                                         "phi_m": 0.6}})
    ax = draw(ds, "curves").axes[0]
    assert ax.get_ylim()[1] < VISCOSITY_AXIS_TOP
    assert _legend(ax) == ["mooney"]


# -- 3: the thesis' values of Table 6.1 --------------------------------------------------------

def test_table_6_1_constant_is_the_thesis_table():
    for (model, phi), row in TABLE_6_1.items():
        key = "sengun" if "Sengun" in model else "eq-6.17"
        assert tuple(THESIS_TABLE_6_1[key][phi].values()) == row


def test_viscosity_ratio_draws_table_6_1_as_markers():
    ds = solderpaste.run({
        "study": "viscosity-ratio",
        "models": {"viscosity": [
            {"label": "Sengun (6.12)", "name": "sengun", "phi_m": [0.524, 0.541, 0.55]},
            {"label": "Eq. (6.17)", "n": 1.5, "name": "modified-n"}]},
        "outputs": {"variables": ["relative_viscosity", "viscosity_ratio"]},
        "parameters": {"packing_density": [0.6, 0.62, 0.63], "phi": [0.5, 0.48],
                       "powder": SIGMAS}})
    ax = draw(ds, "ratios").axes[0]
    thesis = _line(ax, "thesis (Table 6.1, section 6.1.3)")
    assert "thesis (Table 6.1, section 6.1.3)" in _legend(ax)
    # the markers sit on their bars: bar k of group j at x = j + k * width
    x, y = thesis.get_xdata(), thesis.get_ydata()
    width = 0.8 / 3
    expected = {}
    for j, (model, phi) in enumerate(TABLE_6_1):
        for k, value in enumerate(TABLE_6_1[(model, phi)]):
            expected[round(j + k * width, 9)] = value
    assert {round(float(a), 9): float(b) for a, b in zip(x, y)} == expected


def test_viscosity_ratio_without_thesis_powders_draws_no_thesis_markers():
    ds = solderpaste.run({
        "study": "viscosity-ratio", "models": {"viscosity": ["krieger-dougherty"]},
        "outputs": {"variables": ["viscosity_ratio"]},
        "parameters": {"packing_density": [0.55, 0.7], "phi": [0.4], "powder": ["a", "b"]}})
    ax = draw(ds, "ratios").axes[0]
    assert not any(label.startswith("thesis") for label in _legend(ax))


# -- 4 and 3: the powders' ratios grouped, coloured, on a log axis, with Table 6.1 -------------

def test_powder_ratios_are_grouped_coloured_and_logarithmic_when_they_span_decades():
    values = _table_values()
    values[0, 0, 1, 0] = 17.0  # the simulated Sengun ratio near its fluidity limit
    ax = draw(_ratio_ds(values), "ratios").axes[0]
    colours = {to_hex(p.get_facecolor()) for p in ax.patches}
    assert len(colours) == 3  # one colour per pair of powders
    assert len(ax.patches) == 12
    assert ax.get_yscale() == "log"
    assert isinstance(ax.yaxis.get_major_formatter(), StrMethodFormatter)
    labels = [t.get_text() for t in ax.get_xticklabels()]
    assert labels == [f"{m}\nphi={p:g}" for m in MODELS for p in (0.5, 0.48)]
    assert all(t.get_rotation() == 0 for t in ax.get_xticklabels())
    thesis = _line(ax, "thesis (Table 6.1, section 6.1.3)")
    assert sorted(thesis.get_ydata()) == sorted(v for row in TABLE_6_1.values() for v in row)
    assert {"sigma=0.00 / sigma=0.22", "sigma=0.00 / sigma=0.30",
            "sigma=0.22 / sigma=0.30"} <= set(_legend(ax))


def test_powder_ratios_stay_linear_when_they_span_little_and_skip_other_powders():
    ax = draw(_ratio_ds(_table_values(), stds=(0.0, 0.5, 0.8)), "ratios").axes[0]
    assert ax.get_yscale() == "linear"
    assert not any(label.startswith("thesis") for label in _legend(ax))


# -- 5, 15: the design map ---------------------------------------------------------------------

def _design_ds():
    eta = np.array([[191.6, 163.5], [np.nan, np.nan]])
    dims = ("size_ratio", "large_fraction")
    return xr.Dataset(
        {"design_viscosity": (dims, eta, {"units": "1", "long_name":
                                          "relative viscosity of the mixture at target_phi"}),
         "design_viscosity_error": (dims, np.array([[0.5, 12.0], [np.nan, np.nan]])),
         "indistinguishable": (dims, np.array([[0, 1], [0, 0]], dtype=np.int8))},
        coords={"size_ratio": [1.0, 1.6], "large_fraction": [0.2, 0.4]},
        attrs={"solderpaste_study": "powder-design", "title": "design", "target_phi": 0.5,
               "best_size_ratio": 1.0, "best_viscosity": 163.5, "design_noise": 12.0})


def test_design_map_outlines_the_indistinguishable_points_and_notes_nan():
    ax = draw(_design_ds(), "design").axes[0]
    outline = _line(ax, "within the packing noise of the lowest (±12)")
    assert list(outline.get_xdata()) == [1.0] and list(outline.get_ydata()) == [163.5]
    assert outline.get_marker() == "s"
    assert "lowest" in _legend(ax)
    assert ax.get_ylabel() == "relative viscosity of the mixture at phi = 0.5 [1]"
    notes = [t.get_text() for t in ax.texts]
    assert "size ratio 1.6: no value (NaN), not drawn" in notes


# -- 10, 3: the neighbours ---------------------------------------------------------------------

def _micro_ds(thresholds=(0.3, 0.5)):
    rng = np.random.default_rng(1)
    shape = (3, 2, len(thresholds))
    dims = ("distribution", "seed", "neighbour_threshold")
    n = 20
    return xr.Dataset(
        {"mean_neighbour_number": (dims, 7 + rng.random(shape)),
         "mean_gap": (dims, 0.15 + 0.01 * rng.random(shape)),
         "radius_relative_std": (("distribution", "seed"),
                                 np.array([[0.0, 0.0], [0.22, 0.23], [0.46, 0.45]])),
         "radius": (("particle",), np.full(n, 1e-5)),
         "centre": (("particle", "axis"), rng.random((n, 3)) * 1e-4),
         "box": (("axis",), np.full(3, 1e-4))},
        coords={"distribution": ["equal", "ln 0.22", "ln 0.47"], "seed": [0, 1],
                "neighbour_threshold": list(thresholds)},
        attrs={"solderpaste_study": "microstructure", "title": "micro", "solid_fraction": 0.5})


def test_neighbours_title_over_the_figure_and_thesis_values_drawn():
    fig = draw(_micro_ds(), "neighbours")
    assert [ax.get_title() for ax in fig.axes] == ["", ""]
    assert fig._suptitle.get_text().startswith("neighbour number and gap")
    number, gap = fig.axes
    bound = _line(number, "thesis (section 5.4.2 A): > 7 for equal spheres, gap < 0.3")
    assert list(bound.get_ydata()) == [7.0] and bound.get_marker() == "^"
    gaps = _line(gap, "thesis (section 5.4.2 B): 0.147 -> 0.215, gap < 0.3")
    assert list(zip(gaps.get_xdata(), gaps.get_ydata())) == list(THESIS_NEIGHBOURS["mean_gap"])
    assert list(THESIS_NEIGHBOURS["mean_gap"]) == [(0.0, 0.147), (0.477, 0.215)]


def test_neighbours_without_the_thesis_threshold_draw_no_thesis_values():
    fig = draw(_micro_ds(thresholds=(0.5,)), "neighbours")
    assert not any(label.startswith("thesis") for ax in fig.axes for label in _legend(ax))


# -- 16: the cross-section says which packing --------------------------------------------------

def test_cross_section_says_which_packing_it_shows():
    title = draw(_micro_ds(), "cross-section").axes[0].get_title()
    assert "powder equal, seed 0 (the first of 3 powders x 2 seeds)" in title


# -- 20: µm ------------------------------------------------------------------------------------

def test_design_sizes_spell_micrometre():
    d = np.linspace(0, 6e-5, 20)
    ds = xr.Dataset({"size_density": (("distribution", "diameter"), np.ones((1, 20)) * 1e4)},
                    coords={"distribution": ["a"], "diameter": d},
                    attrs={"solderpaste_study": "powder-design", "window": [2e-5, 4.5e-5]})
    ax = draw(ds, "sizes").axes[0]
    assert ax.get_xlabel() == "particle diameter [µm]"
    assert ax.get_ylabel() == "number density of the diameter [1/µm]"


# -- 21: refusals ------------------------------------------------------------------------------

def test_draw_refuses_a_dataset_without_study_attribute():
    with pytest.raises(ParameterError, match="no 'solderpaste_study' attribute"):
        draw(xr.Dataset())


def test_draw_refuses_an_empty_grid_naming_the_dimension():
    ds = solderpaste.run({"study": "viscosity-curves", "models": {"viscosity": ["mooney"]},
                          "parameters": {"phi": [0.1, 0.2], "phi_m": 0.6}})
    with pytest.raises(ParameterError, match="dimension 'phi' is empty"):
        draw(ds.isel(phi=slice(0, 0)), "curves")


def test_draw_refuses_a_missing_dimension_naming_it():
    with pytest.raises(ParameterError, match="lacks the dimension 'seed'.*isel\\(seed=\\[0\\]\\)"):
        draw(_micro_ds().isel(seed=0), "neighbours")
    draw(_micro_ds().isel(seed=[0]), "neighbours")  # a one-seed selection is drawn


def test_draw_of_all_nan_values_leaks_no_runtime_warning(monkeypatch):
    import solderpaste.plot.viscosity as viscosity

    real = viscosity.plot_viscosity_curves

    def reducing(ds):  # a figure that reduces over all-NaN values, as several do
        np.nanmax(np.full(3, np.nan))
        return real(ds)

    ds = solderpaste.run({"study": "viscosity-curves", "models": {"viscosity": ["mooney"]},
                          "parameters": {"phi": [0.1, 0.2], "phi_m": 0.6}})
    ds["relative_viscosity"][:] = np.nan
    micro = _micro_ds()
    micro["mean_gap"][:] = np.nan
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        draw(ds, "curves")
        draw(micro, "neighbours")
        monkeypatch.setattr(viscosity, "plot_viscosity_curves", reducing)
        draw(ds, "curves")
    assert not [w for w in caught if issubclass(w.category, RuntimeWarning)]
    with pytest.warns(RuntimeWarning, match="All-NaN"):  # outside draw it would warn
        reducing(ds)
