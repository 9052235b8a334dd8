"""The packing, size-distribution, squeegee and relaxation-comparison figures: the thesis'
values drawn where a figure reproduces them, legends clear of the data, units and labels that
say what is drawn, and refusals (on the axis) of sweep figures with nothing to sweep."""

from __future__ import annotations

import json

import numpy as np
import pytest
import xarray as xr

import matplotlib

matplotlib.use("Agg", force=True)
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.ticker import LogFormatter, NullFormatter, ScalarFormatter  # noqa: E402

from solderpaste.plot import distributions as dist  # noqa: E402
from solderpaste.plot import packing as pack  # noqa: E402
from solderpaste.plot import relaxation_comparison as rc  # noqa: E402
from solderpaste.plot import squeegee as sq  # noqa: E402


@pytest.fixture(autouse=True)
def _close():
    yield
    plt.close("all")


def _texts(fig):
    return [t.get_text() for ax in fig.axes for t in ax.texts]


def _legend_labels(ax):
    legend = ax.get_legend()
    return [t.get_text() for t in legend.get_texts()] if legend else []


def _outside(fig, ax) -> bool:
    """Whether the legend of ``ax`` lies wholly outside the axes' box."""
    fig.canvas.draw()
    leg = ax.get_legend().get_window_extent()
    box = ax.get_window_extent()
    return (leg.x0 >= box.x1 or leg.x1 <= box.x0 or leg.y0 >= box.y1 or leg.y1 <= box.y0)


# -- packing --------------------------------------------------------------------------------------
def _sweep(spreads, *, relative=True, title="Thesis Figures 5.18, 5.19"):
    """A packing-sweep Dataset: 2 powders x len(spreads) std x 1 N x 2 seeds."""
    std = np.asarray(spreads, dtype=float) * 15e-6
    shape = (2, len(std), 1, 2)
    rho = 0.56 + 0.05 * np.broadcast_to(np.asarray(spreads)[None, :, None, None], shape)
    ds = xr.Dataset(
        {"packing_density": (("distribution", "std", "n_particles", "seed"), rho.copy(),
                             {"units": "1", "long_name": "packing density"}),
         "contact_number": (("distribution", "std", "n_particles", "seed"),
                            6.0 - rho + 0.56, {"units": "1", "long_name": "contact number"})},
        coords={"distribution": ["normal", "log-normal"], "std": ("std", std, {"units": "m"}),
                "n_particles": ("n_particles", [300], {"long_name": "number of particles"}),
                "seed": [0, 1]},
        attrs={"title": title, "solderpaste_study": "packing-sweep"})
    if relative:
        ds["radius_relative_std"] = (("distribution", "std", "n_particles", "seed"),
                                     np.broadcast_to(np.asarray(spreads, float)
                                                     [None, :, None, None], shape).copy())
    return ds


def test_sweep_density_draws_the_thesis_values_with_their_source():
    fig = pack.plot_sweep_density(_sweep([0.0, 0.1, 0.2, 0.3]))
    ax = fig.axes[0]
    thesis = [ln for ln in ax.lines if ln.get_label().startswith("thesis (")]
    assert len(thesis) == 1
    assert thesis[0].get_label() == "thesis (section 5.4.1 A, 6.1.3 B)"
    np.testing.assert_allclose(thesis[0].get_xdata(), [0.0, 0.22, 0.30])
    np.testing.assert_allclose(thesis[0].get_ydata(), [0.602, 0.62, 0.63])
    assert pack.THESIS_DENSITY_BY_SPREAD == ((0.0, 0.602), (0.22, 0.62), (0.30, 0.63))
    assert "thesis (section 5.4.1 A, 6.1.3 B)" in _legend_labels(ax)


def test_sweep_contact_number_draws_the_thesis_6_04():
    ax = pack.plot_sweep_contact_number(_sweep([0.0, 0.1, 0.2])).axes[0]
    (thesis,) = [ln for ln in ax.lines if ln.get_label() == "thesis (section 5.4.1 B)"]
    assert list(thesis.get_xydata()[0]) == [0.0, pack.THESIS_EQUAL_CONTACT_NUMBER] == [0.0, 6.04]


def test_sweep_snaps_rounding_noise_of_equal_radii_to_zero():
    ds = _sweep([0.0, 0.1])
    ds["radius_relative_std"][:, 0] = 3.4e-16
    ax = pack.plot_sweep_density(ds).axes[0]
    xs = np.concatenate([c.get_xdata() for c in ax.lines if not c.get_label().startswith(
        "thesis")])
    assert xs.min() == 0.0
    assert ax.xaxis.get_major_formatter().get_offset() == ""


def test_sweep_with_one_spread_is_refused_on_the_axis():
    ds = _sweep([0.0])
    ds["radius_relative_std"][:] = 3.4e-16  # equal spheres: rounding noise, no spread
    fig = pack.plot_sweep_density(ds)
    (text,) = _texts(fig)
    assert "nothing to draw against the spread" in text
    assert "'density-vs-number'" in text and "deviation 0;" in text
    assert not fig.axes[0].lines and not fig.axes[0].axison


def test_sweep_without_the_spread_is_refused_where_nothing_is_swept():
    # Figure 5.20's scene: two powders, no swept parameter, no radius_relative_std; both were
    # drawn at a placeholder x = 0 on a "grid point" axis, titled "1 seeds".
    ds = _sweep([0.0], relative=False).isel(std=0, seed=[0]).drop_vars("std")
    fig = pack.plot_sweep_density(ds)
    assert "not computed: add 'radius_relative_std'" in _texts(fig)[0]
    assert not fig.axes[0].lines
    # one swept parameter: drawn against it, without the thesis' (relative) values
    ds = _sweep([0.0, 0.1, 0.2], relative=False).isel(seed=[0])
    ax = pack.plot_sweep_density(ds).axes[0]
    assert ax.get_xlabel().startswith("std [m]")
    assert not [ln for ln in ax.lines if ln.get_label().startswith("thesis")]
    assert ax.get_title().startswith("packing density against size dispersion (1 seed: no "
                                     "spread)")


def test_density_vs_number_draws_one_line_per_spread_and_the_plateau():
    ds = _sweep([0.0, 0.1, 0.2])
    ds = xr.concat([ds, ds.assign_coords(n_particles=[600])], "n_particles")
    ds["packing_density"][1, 0] = np.nan  # log-normal has no zero spread
    ax = pack.plot_density_vs_number(ds).axes[0]
    labels = _legend_labels(ax)
    assert "normal, std = 0 µm" in labels and "normal, std = 3 µm" in labels
    assert "log-normal, std = 0 µm" not in labels  # NaN: not listed
    assert sum(label.startswith(("normal", "log-normal")) for label in labels) == 5
    assert "thesis equal spheres 0.602 (section 5.4.1 A)" in labels
    assert any(np.allclose(ln.get_ydata(), 0.602) for ln in ax.lines)


def _packing(std=2.25e-6, seed="51"):
    rng = np.random.default_rng(0)
    n = 40
    counts = np.array([0, 0, 0, 3, 8, 10, 9, 6, 3, 1, 0])
    return xr.Dataset(
        {"radius": ("particle", rng.normal(15e-6, 2e-6, n), {"units": "m"}),
         "centre": (("particle", "axis"), rng.uniform(0, 1e-4, (n, 3)), {"units": "m"}),
         "box": ("axis", [1e-4, 1e-4, 1e-4], {"units": "m"}),
         "packing_density": ((), 0.59),
         "contact_frequency": ("contacts", counts, {"units": "1"}),
         "mean_radius_by_contacts": ("contacts", np.linspace(13e-6, 18e-6, counts.size),
                                     {"units": "m", "long_name": "mean radius"}),
         "mean_relative_overlap": ("sweep", np.logspace(-1, -4, 5),
                                   {"units": "1", "long_name": "mean relative overlap"}),
         "sweep_packing_density": ("sweep", np.linspace(0.8, 0.6, 5),
                                   {"units": "1", "long_name": "packing density"}),
         "wall_density": ("wall_distance", [0.2, 0.7, 0.6], {"units": "1"}),
         },
        coords={"contacts": ("contacts", np.arange(counts.size),
                             {"units": "1", "long_name": "contact number"}),
                "sweep": ("sweep", np.arange(5), {"units": "1", "long_name": "sweep"}),
                "wall_distance": ("wall_distance", [2e-6, 6e-6, 10e-6], {"units": "m"})},
        attrs={"title": "Thesis Table 5.1", "solderpaste_seed": seed,
               "distribution_models": json.dumps([{
                   "label": f"normal(mean=1.5e-05, std={std})", "name": "normal",
                   "parameters": {"mean": 1.5e-5, "std": std}}])})


def test_contact_histogram_draws_table_5_1_for_its_powder_only():
    ax = pack.plot_contact_histogram(_packing()).axes[0]
    (thesis,) = [ln for ln in ax.lines if ln.get_label().startswith("thesis (section 5.4.1")]
    table = pack.THESIS_TABLE_5_1_CONTACTS
    assert sum(table.values()) == 1306 and table[5] == 311
    np.testing.assert_allclose(thesis.get_xdata(), list(table))
    np.testing.assert_allclose(thesis.get_ydata()[2], 100 * 311 / 1306)
    ax = pack.plot_contact_histogram(_packing(std=0.0)).axes[0]  # equal: not Table 5.1
    assert not [ln for ln in ax.lines if ln.get_label().startswith("thesis")]


def test_cross_section_says_which_powder_and_seed_and_table_5_1_density():
    title = pack.plot_cross_section(_packing()).axes[0].get_title()
    assert "normal (mean 15 µm, std 2.25 µm), seed 51" in title
    assert "(thesis Table 5.1: 0.6093)" in title and "0.5900" in title
    assert "Table 5.1:" not in pack.plot_cross_section(_packing(std=4e-6)).axes[0].get_title()


def test_radius_by_contacts_has_counts_bars_and_micrometres():
    ds = _packing()
    ax = pack.plot_radius_by_contacts(ds).axes[0]
    assert ax.get_ylabel() == "mean radius [µm]"
    counts = [t.get_text() for t in ax.texts]
    assert counts == ["n=3", "n=8", "n=10", "n=9", "n=6", "n=3", "n=1"]
    (bars,) = ax.containers
    segments = bars.lines[2][0].get_segments()
    lengths = [seg[1, 1] - seg[0, 1] for seg in map(np.asarray, segments)
               if seg.ndim == 2 and np.isfinite(seg).all()]
    spread = np.std(ds["radius"].values) * 1e6
    np.testing.assert_allclose(lengths[0], 2 * spread / np.sqrt(3))
    np.testing.assert_allclose(lengths[-1], 2 * spread)


def test_history_legend_lists_the_twin_axis_density_and_wall_density_units():
    fig = pack.plot_history(_packing())
    labels = _legend_labels(fig.axes[1])
    assert "mean relative overlap" in labels and "packing density (right axis)" in labels
    ax = pack.plot_wall_density(_packing()).axes[0]
    assert ax.get_xlabel() == "distance from the nearest wall [µm]"
    assert ax.get_ylabel() == "packing density of the layer [1]"
    np.testing.assert_allclose(ax.lines[0].get_xdata(), [2, 6, 10])


# -- size distributions ---------------------------------------------------------------------------
def _sizes(scale=1.0, window=False):
    r = np.linspace(0.2, 2.0, 50) * scale
    pdf = np.exp(-0.5 * ((r / scale - 1) / 0.2) ** 2) / scale
    cdf = np.cumsum(pdf) / np.sum(pdf)
    ds = xr.Dataset(
        {"probability_density": (("distribution", "weighting", "radius"),
                                 np.stack([pdf, pdf])[None]),
         "cumulative_probability": (("distribution", "weighting", "radius"),
                                    np.stack([cdf, cdf])[None]),
         "quantile_radius": (("distribution", "weighting", "probability"),
                             np.full((1, 2, 3), scale) * [0.8, 1.0, 1.2]),
         "expected_bin_density": (("distribution", "bin"), pdf[None, ::5]),
         "fraction_in_window": (("distribution", "weighting"), [[0.933, 0.9]])},
        coords={"distribution": ["N(23, 2^2) um diameter"], "weighting": ["number", "volume"],
                "radius": r, "probability": [0.1, 0.5, 0.9], "bin": r[::5]},
        attrs={"title": "t"})
    if window:
        ds.attrs.update(window_low_diameter=2.0 * 0.8 * scale, window_high_diameter=2.4 * scale)
    return ds


def test_dimensionless_radii_are_labelled_so():
    ax = dist.plot_size_density(_sizes()).axes[0]
    assert ax.get_xlabel() == "radius (the thesis' dimensionless units, mean 1) [1]"
    assert ax.get_ylabel() == "probability density of the radius [1]"
    ax = dist.plot_size_cumulative(_sizes(15e-6)).axes[0]
    assert ax.get_xlabel() == "particle radius [µm]"


def test_window_draws_diameters_shades_the_tails_and_gives_the_fraction():
    ax = dist.plot_size_density(_sizes(15e-6, window=True)).axes[0]
    assert ax.get_xlabel() == "particle diameter [µm]"
    assert ax.get_ylabel() == "probability density of the diameter [1/µm]"
    labels = _legend_labels(ax)
    assert any("93.3% in window" in label for label in labels)
    assert "outside the 24-36 window" in labels
    assert "bin-averaged expected density (-.)" in labels
    np.testing.assert_allclose(ax.lines[0].get_xdata()[[0, -1]], [6.0, 60.0])
    spans = [p for p in ax.patches if p.get_label() == "outside the 24-36 window"]
    assert len(spans) == 1


def test_cumulative_explains_the_quantile_dots():
    ax = dist.plot_size_cumulative(_sizes(15e-6)).axes[0]
    labels = _legend_labels(ax)
    assert labels.count("quantiles at 0.1, 0.5, 0.9") == 1


# -- squeegee -------------------------------------------------------------------------------------
def _stroke():
    t = np.linspace(0, 0.03, 61)
    tip = np.stack([a * np.sin(628 * t) + 0.02 * t for a in (1.5e-4, 2.5e-4)])
    return xr.Dataset(
        {"displacement": (("amplitude", "elapsed_time"), tip,
                          {"units": "m", "long_name": "squeegee tip displacement"}),
         "paste_displacement": (("amplitude", "elapsed_time"), tip * 0.5,
                                {"units": "m", "long_name": "paste roll displacement"})},
        coords={"amplitude": ("amplitude", [1.5e-4, 2.5e-4], {"units": "m"}),
                "elapsed_time": ("elapsed_time", t, {"units": "s", "long_name": "time"}),
                "reference_position": ("reference_position", [1e-4, 3e-4], {"units": "m"})},
        attrs={"title": "stroke"})


def test_stroke_label_covers_both_curves_and_reference_positions_are_listed():
    fig = sq.plot_stroke_displacement(_stroke())
    ax = fig.axes[0]
    assert ax.get_ylabel() == "displacement [mm]"
    labels = _legend_labels(ax)
    assert "reference positions 0.1, 0.3 mm" in labels
    assert _outside(fig, ax)


def _window():
    f = np.geomspace(30, 300, 21)
    a = np.geomspace(5e-5, 1.1e-3, 21)
    acc = (2 * np.pi * f[:, None]) ** 2 * a[None, :]
    cls = np.where(acc < 93.5, 0, np.where(acc < 158, 1, 2))
    return xr.Dataset(
        {"window_class": (("frequency", "amplitude"), cls),
         "acceleration_modulus": (("frequency", "amplitude"), acc)},
        coords={"frequency": ("frequency", f, {"units": "Hz", "long_name": "frequency"}),
                "amplitude": ("amplitude", a, {"units": "m", "long_name": "amplitude"})},
        attrs={"title": "window", "window_corner_frequency": [80.0, 200.0],
               "window_corner_amplitude": [3.7e-4, 1e-4]})


def test_process_window_marks_the_photographed_settings_outside_legend_plain_ticks():
    fig = sq.plot_process_window(_window())
    ax = fig.axes[0]
    settings = sq.THESIS_PHOTOGRAPHED_SETTINGS
    assert (150.0, 0.23e-3, "4.16") in settings and (200.0, 0.24e-3, "4.19") in settings
    (photos,) = [ln for ln in ax.lines if ln.get_marker() == "o"]
    np.testing.assert_allclose(photos.get_xdata(), [s[0] for s in settings])
    np.testing.assert_allclose(photos.get_ydata(), [s[1] * 1e3 for s in settings])
    assert {t.get_text() for t in ax.texts} >= {f"4.{i}" for i in range(11, 20)}
    assert any("photographs" in label for label in _legend_labels(ax))
    assert _outside(fig, ax)
    for axis in (ax.xaxis, ax.yaxis):
        assert isinstance(axis.get_minor_formatter(), ScalarFormatter)
    fig.canvas.draw()
    minor = [t.get_text() for t in ax.xaxis.get_minorticklabels() if t.get_text()]
    assert {"30", "50", "200", "300"} <= set(minor)


def test_event_accuracy_zero_annotations_stand_upright_legend_below():
    steps = np.array([1e-3, 3e-4, 1e-4, 3e-5])
    ds = xr.Dataset({"count_error": ("time_step", [0.2, 0.0, 0.0, 0.0], {"units": "1"}),
                     "wall_time": ("time_step", [1e-4, 2e-4, 3e-4, 5e-4], {"units": "s"})},
                    coords={"time_step": steps})
    fig = sq.plot_event_accuracy(ds)
    ax = fig.axes[0]
    upright = [t for t in ax.texts if t.get_rotation() == 90]
    assert [t.get_text() for t in upright] == ["3e-04 s", "1e-04 s", "3e-05 s"]
    assert [t.get_text() for t in ax.texts if t.get_rotation() == 0] == ["1e-03 s"]
    assert _outside(fig, ax)


def test_paste_roll_forces_draws_pressures_and_the_thesis_0_3_r_case():
    angle = np.radians(np.linspace(5, 90, 10))
    g = np.linspace(0.1, 1.0, 10)
    ds = xr.Dataset(
        {"squeegee_pressure_factor": ("wedge_angle", 1 / angle, {"long_name": "sq factor"}),
         "squeegee_pressure": ("wedge_angle", 1e4 / angle, {"units": "Pa",
                                                            "long_name": "pressure (2.6)"}),
         "lift_force": ("wedge_angle", 10 / angle, {"units": "N/m", "long_name": "lift"}),
         "resistance_ratio": ("gap_ratio", 0.2 / g, {"units": "1", "long_name": "ratio"})},
        coords={"wedge_angle": angle,
                "gap_ratio": ("gap_ratio", g, {"units": "1", "long_name": "gap"})},
        attrs={"title": "pressures", "speed": 0.02, "viscosity": 200.0})
    fig = sq.plot_paste_roll_forces(ds)
    middle, right = fig.axes[1], fig.axes[2]
    assert middle.get_ylabel() == "pressure [Pa]"
    assert "lift (right axis)" in _legend_labels(middle)
    (thesis,) = [ln for ln in right.lines if ln.get_label().startswith("thesis (section 3.1.3)")]
    assert list(thesis.get_xydata()[0]) == [0.3, 0.8]
    assert "0.3 r: 0.667" in _legend_labels(right)


# -- relaxation comparison ------------------------------------------------------------------------
def test_relaxation_comparison_minor_ticks_unlabelled_or_plain_and_legend_best():
    shape = (1, 2, 2, 2)
    ds = xr.Dataset(
        {"packing_density": (("distribution", "algorithm", "tolerance", "seed"),
                             np.full(shape, 0.6), {"units": "1"}),
         "wall_time": (("distribution", "algorithm", "tolerance", "seed"),
                       np.broadcast_to([[[0.03, 0.05]], [[0.3, 0.5]]],
                                       (1, 2, 2, 2)).copy() * np.ones(shape),
                       {"units": "s"})},
        coords={"distribution": ["equal"], "algorithm": ["relocation", "jodrey-tory"],
                "tolerance": [1e-3, 1e-4], "seed": [0, 1]})
    ax = rc.plot_comparison(ds).axes[0]
    minor = ax.xaxis.get_minor_formatter()
    assert isinstance(minor, (ScalarFormatter, NullFormatter))
    assert not isinstance(minor, LogFormatter)
    assert ax.get_legend()._loc == 0  # "best"


def test_levelling_legends_leave_the_data_free():
    x = np.linspace(0, 1e-3, 11)
    f = np.array([100.0, 150.0])
    ds = xr.Dataset(
        {"forward_count": ("position", np.arange(11) % 3, {"units": "1"}),
         "backward_count": ("position", np.arange(11) % 2, {"units": "1"}),
         **{k: (("amplitude", "frequency"), [[1.0, 1.8], [2.0, 3.3]],
                {"long_name": k.replace("_", " ")})
            for k in ("strokes_per_position_exact", "strokes_per_position_thesis",
                      "fewest_backward_count", "most_backward_count")}},
        coords={"position": ("position", x, {"units": "m"}),
                "amplitude": ("amplitude", [1.5e-4, 2.5e-4], {"units": "m"}),
                "frequency": ("frequency", f, {"units": "Hz"})},
        attrs={"title": "levelling"})
    ax = sq.plot_levelling_counts(ds).axes[0]
    assert ax.get_legend()._loc == 0  # "best", not the "upper right" over the counts
    fig = sq.plot_levelling_condition(ds)
    assert len(_legend_labels(fig.axes[0])) == 6 and _outside(fig, fig.axes[0])
