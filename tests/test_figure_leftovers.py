"""Figure leftovers: relative viscosities <= 0 counted on the log axes that cannot show them
(viscosity curves, the powders' viscosity and their ratios), and the neighbours figure refusing
a Dataset without ``radius_relative_std`` as the packing-sweep figures do, naming only what is
missing."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

import matplotlib

matplotlib.use("Agg", force=True)
import matplotlib.pyplot as plt  # noqa: E402

from solderpaste.plot import microstructure, packing, viscosity  # noqa: E402


@pytest.fixture(autouse=True)
def _close():
    yield
    plt.close("all")


def _texts(ax) -> list[str]:
    return [t.get_text() for t in ax.texts]


def _curves_ds(bad_model_values):
    """A viscosity-curves Dataset: a model rising over four decades, and ``bad`` with
    ``bad_model_values``."""
    phi = np.linspace(0.0, 0.5, 6)
    good = np.geomspace(1.0, 1e4 * 0.99, phi.size)
    eta = np.stack([good, np.asarray(bad_model_values, dtype=float)])
    return xr.Dataset(
        {"relative_viscosity": (("model", "phi"), eta,
                                {"units": "1", "long_name": "relative viscosity"})},
        coords={"model": ["good", "bad"], "phi": ("phi", phi, {"units": "1"})},
        attrs={"title": "curves", "solderpaste_study": "viscosity-curves"})


def test_viscosity_curves_count_the_values_a_log_axis_cannot_show():
    # a plugin's curve that turns negative at phi = 0.3 and 0.5 (and NaN at 0.4: outside its
    # domain, not counted); on the log axis those points vanish
    ds = _curves_ds([1.0, 1.5, 2.0, -3.0, np.nan, -1.0])
    ax = viscosity.plot_viscosity_curves(ds).axes[0]
    assert ax.get_yscale() == "log"
    assert _texts(ax) == ["2 relative viscosities <= 0 (no place on a log axis): not shown "
                          "(bad: 2 from phi = 0.3)"]


def test_viscosity_curves_say_nothing_where_every_value_is_drawn():
    ax = viscosity.plot_viscosity_curves(_curves_ds([1.0, 1.5, 2.0, 3.0, np.nan, 9.0])).axes[0]
    assert ax.get_yscale() == "log" and _texts(ax) == []
    # a zero is <= 0 too
    ax = viscosity.plot_viscosity_curves(_curves_ds([1.0, 1.5, 0.0, 3.0, 4.0, 9.0])).axes[0]
    assert _texts(ax) == ["1 relative viscosities <= 0 (no place on a log axis): not shown "
                          "(bad: 1 from phi = 0.2)"]


def _powder_ds(eta_bad):
    phi = np.array([0.1, 0.3, 0.5])
    eta = np.stack([np.stack([[1.3, 2.5, 9.0], eta_bad])])  # model, distribution, phi
    return xr.Dataset(
        {"relative_viscosity": (("model", "distribution", "phi"), eta,
                                {"units": "1", "long_name": "relative viscosity"}),
         "relative_viscosity_error": (("model", "distribution", "phi"), 0.1 * np.abs(eta))},
        coords={"model": ["plugin"], "distribution": ["equal", "wide"], "phi": phi},
        attrs={"title": "powders", "solderpaste_study": "powder-viscosity"})


def test_powder_viscosity_counts_the_values_a_log_axis_cannot_show():
    ax = microstructure.plot_powder_viscosity(_powder_ds([1.2, -0.5, -2.0])).axes[0]
    assert ax.get_yscale() == "log"
    assert _texts(ax) == ["2 relative viscosities <= 0 (no place on a log axis): not shown "
                          "(wide: 2 from phi = 0.3)"]
    # no band of the packing noise round the hidden points: it would reach down to 1e-300
    assert ax.get_ylim()[0] > 1e-3


def test_powder_ratios_count_the_ratios_a_log_axis_cannot_show():
    # pairs a/b, a/c, b/c: 50, -2 (of a relative viscosity <= 0), 1
    powders = ["a", "b", "c"]
    ratio = np.ones((1, 3, 3, 1))  # model, numerator, denominator, phi
    ratio[0, 0, 1, 0], ratio[0, 0, 2, 0] = 50.0, -2.0
    ds = xr.Dataset(
        {"viscosity_ratio": (("model", "numerator", "denominator", "phi"), ratio,
                             {"units": "1", "long_name": "ratio"})},
        coords={"model": ["plugin"], "powder": powders, "numerator": powders,
                "denominator": powders, "phi": [0.5]},
        attrs={"title": "ratios", "solderpaste_study": "viscosity-ratio"})
    ax = viscosity.plot_viscosity_ratio(ds).axes[0]
    assert ax.get_yscale() == "log"
    assert _texts(ax) == ["1 ratios <= 0 (no place on a log axis): not shown"]


def _micro_ds(with_spread: bool):
    shape = (2, 2, 1)
    dims = ("distribution", "seed", "neighbour_threshold")
    data = {"mean_neighbour_number": (dims, np.full(shape, 7.2)),
            "mean_gap": (dims, np.full(shape, 0.15))}
    if with_spread:
        data["radius_relative_std"] = (("distribution", "seed"), [[0.0, 0.0], [0.2, 0.2]])
    return xr.Dataset(data, coords={"distribution": ["equal", "wide"], "seed": [0, 1],
                                    "neighbour_threshold": [0.3]},
                      attrs={"solderpaste_study": "microstructure", "title": "micro"})


def test_neighbours_without_the_spread_are_refused_naming_only_what_is_missing():
    # The powders of the microstructure study are a list, not a swept parameter: without
    # radius_relative_std there is nothing to draw them against. The refusal names the one
    # variable missing (it listed all three, the two present among them) and where to add it,
    # as the packing-sweep figure's refusal does.
    fig = microstructure.plot_neighbours(_micro_ds(with_spread=False))
    assert _texts(fig.axes[0]) == ["not computed: add 'radius_relative_std'\n"
                                   "to [outputs] variables"]
    assert not fig.axes[0].lines and not fig.axes[1].axison
    sweep = xr.Dataset(
        {"packing_density": (("distribution", "n_particles", "seed"), np.full((2, 1, 2), 0.6))},
        coords={"distribution": ["equal", "wide"], "n_particles": [300], "seed": [0, 1]},
        attrs={"solderpaste_study": "packing-sweep", "title": "sweep"})
    (text,) = _texts(packing.plot_sweep_density(sweep).axes[0])
    assert text == _texts(fig.axes[0])[0]
    # with the spread, both panels are drawn against it
    fig = microstructure.plot_neighbours(_micro_ds(with_spread=True))
    assert fig.axes[0].get_xlabel().startswith("radius_relative_std") and fig.axes[0].lines
