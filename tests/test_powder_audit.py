"""The user audit of the powder size distributions: views reweighted twice, the empirical
quantile at a flat step, blends by mass, what the J-STD-005 classification checks, NumPy
scalars, percentages given as fractions, micrometres given as metres and the legend of the
type 4 example."""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from hypothesis import given, settings
from hypothesis import strategies as st

import solderpaste
from solderpaste.core import powder
from solderpaste.core.errors import ParameterError
from solderpaste.core.powder import classify, morris_rule, types_for_stencil
from solderpaste.distributions.composite import ComponentsParameter, MixtureDistribution
from solderpaste.distributions.empirical import EmpiricalDistribution
from solderpaste.distributions.parametric import (EqualDistribution, LognormalDistribution,
                                                  NormalDistribution)

UM = 1e-6
SCENE = Path(__file__).parents[1] / "examples" / "scenes" / "distribution_sieve_type4.toml"


# == 1: a volume-weighted view answers as its base powder ======================================
@pytest.mark.parametrize("base", [LognormalDistribution(mean=15.5 * UM, std=4.5 * UM),
                                  NormalDistribution(mean=15 * UM, std=2 * UM)],
                         ids=["lognormal", "normal"])
def test_a_volume_view_is_not_reweighted_a_second_time(base):
    v = base.volume_weighted()
    assert v.volume_weighted() is v and v.weighted("volume") is v
    assert v.weighted("number") is base
    # E[R^4]/E[R^3], not E[R^7]/E[R^6]
    assert v.volume_weighted().mean == pytest.approx(base.moment(4) / base.moment(3),
                                                     rel=1e-12)
    assert v.fraction_within(20 * UM, 45 * UM, size="diameter", weighting="volume") == \
        pytest.approx(base.fraction_within(20 * UM, 45 * UM, size="diameter",
                                           weighting="volume"), rel=1e-12)
    assert v.powder_type().fractions == pytest.approx(base.powder_type().fractions, rel=1e-12)
    for weighting in ("number", "volume"):
        ours = v.morris_rule(102 * UM, weighting=weighting)
        theirs = base.morris_rule(102 * UM, weighting=weighting)
        assert ours.largest_diameter == pytest.approx(theirs.largest_diameter, rel=1e-12)
        assert f"by {weighting}" in str(ours)


def test_the_figure_6_10_lognormal_view_has_the_bases_type():
    d = solderpaste.load("distribution", "lognormal", mean=15.5e-6, std=4.5e-6)
    v = d.volume_weighted()
    assert d.powder_type().fractions[3] == pytest.approx(0.654, abs=5e-4)
    assert v.powder_type().fractions[3] == pytest.approx(0.654, abs=5e-4)  # was 2: 53.9 %
    assert v.fraction_within(20e-6, 45e-6, size="diameter", weighting="volume") == \
        pytest.approx(0.7132, abs=1e-4)                                   # was 0.3986
    # by number the base's 0.999 quantile (was the view's own, a volume quantile)
    assert v.morris_rule(102e-6).largest_diameter == pytest.approx(
        2 * d.ppf(0.999), rel=1e-12)


# == 2: the empirical quantile at the start of a flat step =====================================
def test_the_empirical_quantile_at_a_flat_step_is_its_start():
    e = EmpiricalDistribution(sizes=[10e-6, 20e-6, 30e-6, 40e-6], passing=[0, 50, 50, 100],
                              size="radius", weighting="number", interpolation="linear")
    assert e.ppf(0.5) == pytest.approx(20e-6, rel=1e-14)   # was 1.98093e-05
    assert e.cdf(e.ppf(0.5)) >= 0.5
    v = EmpiricalDistribution(sizes=["20 um", "40 um", "60 um", "80 um"],
                              passing=[0, 50, 50, 100]).volume_weighted()
    assert v.median == pytest.approx(20e-6, rel=1e-14)


_tables = st.lists(st.integers(0, 4), min_size=3, max_size=7).map(
    lambda steps: steps if sum(steps) else steps[:-1] + [1])


@settings(max_examples=40, deadline=None)
@given(steps=_tables, interpolation=st.sampled_from(["linear", "pchip"]),
       weighting=st.sampled_from(["number", "volume"]), u=st.floats(0.0, 1.0))
def test_the_empirical_quantile_is_the_generalised_inverse(steps, interpolation, weighting, u):
    # Tables with flat steps (a step of 0), the quantile at every level of the table.
    passing = np.concatenate([[0.0], 100.0 * np.cumsum(steps) / sum(steps)])
    passing[-1] = 100.0
    sizes = [10e-6 * (1 + i) for i in range(passing.size)]
    e = EmpiricalDistribution(sizes=sizes, passing=passing.tolist(), size="radius",
                              weighting=weighting, interpolation=interpolation)
    table = e.volume_weighted() if weighting == "volume" else e  # the table's own cdf
    levels = np.unique(passing[1:-1] / 100.0)
    levels = levels[(levels > 0) & (levels < 1)]
    q = np.concatenate([levels, [u]]).clip(1e-12, 1 - 1e-12)
    for dist in (table, e):
        r = dist.ppf(q)
        assert np.all(dist.cdf(r) >= q - 1e-14)
        # no smaller radius reaches q: the cdf just below (a few ulps) is below it
        assert np.all(dist.cdf(r * (1 - 1e-9)) < q + 1e-14)
    low, high = table.support
    radii = np.array([r for r in sizes if low <= r <= high])  # ppf(0) is the support's end
    back = table.ppf(table.cdf(radii))
    assert np.all(back <= radii * (1 + 1e-12))
    # at a level of the table, the smallest size with that level
    for level in levels:
        first = np.array(sizes)[np.flatnonzero(np.isclose(passing / 100.0, level, rtol=0,
                                                atol=1e-15))[0]]
        assert table.ppf(level) == pytest.approx(first, rel=1e-9)


# == 3: a blend by mass ========================================================================
def _normal_third_moment(mu: float, sigma: float) -> float:
    return mu ** 3 + 3.0 * mu * sigma ** 2  # E[R^3] of N(mu, sigma^2), untruncated


def test_a_mixture_by_mass_has_the_stated_mass_fractions():
    comps = [{"name": "normal", "weight": 0.7, "mean": "14.5 um", "std": "1.5 um"},
             {"name": "normal", "weight": 0.3, "mean": "5 um", "std": "1 um"}]
    by_number = solderpaste.load("distribution", "mixture", components=comps)
    by_mass = solderpaste.load("distribution", "mixture", components=comps, weighting="volume")
    assert by_number.weights == (0.7, 0.3)  # the default, as before
    e1, e2 = _normal_third_moment(14.5e-6, 1.5e-6), _normal_third_moment(5e-6, 1e-6)
    fine = (0.3 / e2) / (0.7 / e1 + 0.3 / e2)
    # the normals are truncated at r = 0: 3 sigma of 5 sigma -- 3e-7 of the fine one's mass
    assert by_mass.weights[1] == pytest.approx(fine, rel=1e-6)
    assert by_mass.volume_fractions == pytest.approx((0.7, 0.3), rel=1e-12)
    # 30 % of the mass below 20 um diameter (the coarse one holds 1e-4 there), not 1.9 %
    fines = by_mass.fraction_within(0, 20e-6, size="diameter", weighting="volume")
    assert fines == pytest.approx(0.3, abs=1e-3)
    assert by_number.fraction_within(0, 20e-6, size="diameter", weighting="volume") < 0.02


def test_a_mixture_of_two_sizes_by_mass_is_exact():
    mix = MixtureDistribution(weighting="volume", components=[
        {"name": "equal", "weight": 7, "radius": 14.5e-6},
        {"name": "equal", "weight": 3, "radius": 5e-6}])
    small = (3 / 5.0 ** 3) / (7 / 14.5 ** 3 + 3 / 5.0 ** 3)
    assert mix.weights[1] == pytest.approx(small, rel=1e-14)
    assert mix.fraction_within(0, 6e-6, weighting="volume") == pytest.approx(0.3, rel=1e-13)


def test_a_mixture_by_mass_refuses_counts_and_says_what_weight_means():
    with pytest.raises(ParameterError, match="weighting = 'volume'.*count"):
        MixtureDistribution(weighting="volume", components=[
            {"name": "equal", "count": 7, "radius": 1.0},
            {"name": "equal", "count": 3, "radius": 0.5}])
    allowed = ComponentsParameter("components", None, "", "").allowed()
    assert "number fraction" in allowed and "mass" in allowed
    doc = MixtureDistribution.__doc__
    assert "number fraction" in doc and "by mass" in doc
    page = (Path(__file__).parents[1] / "docs" / "distributions.rst").read_text()
    assert 'weighting = "volume"' in page and "by mass" in page


# == 4: what the classification checks =========================================================
def test_the_classification_reports_oversize_and_coarser_types():
    p = NormalDistribution(mean=16.5 * UM, std=1.5 * UM)  # diameters 33 +/- 3 um
    kind = classify(p)
    assert kind.type == 4 and kind.qualifying == (3, 4) and kind.coarser_qualifying == (3,)
    above = p.fraction_within(38 * UM, np.inf, size="diameter", weighting="volume")
    below = p.fraction_within(0.0, 20 * UM, size="diameter", weighting="volume")
    assert kind.fraction_above == pytest.approx(above, rel=1e-9)
    assert kind.fraction_above == pytest.approx(0.0786, abs=1e-4)
    assert kind.fraction_below == pytest.approx(below, abs=1e-15)
    assert kind.fraction_below + kind.fraction + kind.fraction_above == pytest.approx(1, 1e-12)
    text = str(kind)
    assert "also qualifies as type 3" in text and "oversize" in text and "7.9 % above" in text
    # no false claim that an oversize limit was met
    assert "stricter oversize limit" not in classify.__doc__
    assert "oversize" in classify.__doc__ and "fraction_above" in classify.__doc__


def test_a_powder_without_oversize_says_nothing_about_it():
    narrow = EqualDistribution(radius=15 * UM)  # 30 um: types 3 and 4
    kind = narrow.powder_type()
    assert kind.type == 4 and kind.fraction_above == 0.0 and kind.fraction_below == 0.0
    assert "oversize" not in str(kind) and "also qualifies as type 3" in str(kind)
    fine = NormalDistribution(mean=20 * UM, std=1 * UM)  # 40 +/- 2 um: type 3 only
    assert str(fine.powder_type()).startswith("type 3") and "also" not in \
        str(fine.powder_type())


# == 5: NumPy scalars and 0-d arrays are numbers ===============================================
@pytest.mark.parametrize("wrap", [np.float32, np.float64, np.asarray,
                                  lambda x: xr.DataArray(x)],
                         ids=["float32", "float64", "0-d array", "0-d DataArray"])
def test_numpy_scalars_are_numbers(wrap):
    n = NormalDistribution(mean=15 * UM, std=2 * UM)
    plain = n.morris_rule(102 * UM, quantile=0.99)
    assert n.morris_rule(102 * UM, quantile=wrap(0.99)).largest_diameter == pytest.approx(
        plain.largest_diameter, rel=1e-6)
    assert n.morris_rule(wrap(102e-6)).limit == pytest.approx(51e-6, rel=1e-6)
    assert n.powder_type(required_fraction=wrap(0.8)).required_fraction == \
        pytest.approx(0.8, rel=1e-6)
    assert n.max_radius(quantile=wrap(0.99)) == pytest.approx(n.isf(0.01), rel=1e-6)
    assert n.moment(wrap(3.0)) == pytest.approx(n.moment(3), rel=1e-12)
    assert n.partial_moment(wrap(3.0), 15 * UM) == pytest.approx(n.partial_moment(3, 15 * UM))


def test_numpy_integers_are_numbers_and_bools_are_not():
    n = NormalDistribution(mean=15 * UM, std=2 * UM)
    assert n.moment(np.int64(3)) == n.moment(3)
    assert n.max_radius(np.int64(1000)) == n.max_radius(1000)
    for bad in (True, np.True_, np.array([0.9, 0.99])):
        with pytest.raises(ParameterError, match="quantile"):
            n.morris_rule(102 * UM, quantile=bad)
    with pytest.raises(ParameterError, match="order k"):
        n.moment(np.True_)
    with pytest.raises(ParameterError, match="required_fraction"):
        n.powder_type(required_fraction=True)


# == 6: percentages given as fractions =========================================================
def test_a_passing_column_in_fractions_is_recognised():
    with pytest.raises(ParameterError, match=r"fractions.*multiply it by 100"):
        EmpiricalDistribution(sizes=["15 um", "20 um", "25 um", "30 um", "38 um", "45 um"],
                              passing=[0, .05, .3, .65, .97, 1])
    with pytest.raises(ParameterError) as info:  # a percentage table short of 100 %: no hint
        EmpiricalDistribution(sizes=["15 um", "20 um"], passing=[0, 90])
    assert "fractions" not in str(info.value)


# == 7: micrometres given as metres ============================================================
def test_bare_micrometres_are_called_out():
    e = EmpiricalDistribution(sizes=[15, 20, 25, 30, 38, 45], passing=[0, 5, 30, 65, 97, 100])
    kind = e.powder_type()
    assert kind.type is None and kind.notes
    assert "micrometres given as metres" in str(kind) and '"15 um"' in str(kind)
    # a scale-free powder (the thesis' mean radius 1) is no type, and says nothing more
    assert not NormalDistribution(mean=1.0, std=0.2).powder_type().notes
    assert "micrometres" not in str(NormalDistribution(mean=1.0, std=0.2).powder_type())


def test_a_stencil_thicker_than_a_centimetre_is_refused_for_a_real_powder():
    n = NormalDistribution(mean=15 * UM, std=2 * UM)
    with pytest.raises(ParameterError, match=r"stencil_thickness = 102 .*\"0.1 mm\""):
        n.morris_rule(102)
    with pytest.raises(ParameterError, match="stencil_thickness"):
        morris_rule(n, np.float64(0.02))
    with pytest.raises(ParameterError, match="stencil_thickness"):
        types_for_stencil(102)
    assert n.morris_rule(1e-2)  # a centimetre is still allowed
    # scale-free powders may have scale-free stencils
    assert NormalDistribution(mean=1.0, std=0.2).morris_rule(8.0)
    assert powder.largest_allowed_diameter(102) == 51


# == 8: the legend of the type 4 example =======================================================
def _sieve_scene(label: bool) -> dict:
    scene = tomllib.loads(SCENE.read_text())
    if not label:
        scene["models"]["distribution"].pop("label", None)
    scene["parameters"]["n_samples"] = 200
    return scene


def test_the_type_4_example_has_a_label():
    label = tomllib.loads(SCENE.read_text())["models"]["distribution"]["label"]
    assert 0 < len(label) <= 40


@pytest.mark.parametrize("label", [True, False], ids=["labelled", "automatic label"])
def test_a_long_label_cannot_crush_the_axes(label):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from solderpaste.plot.distributions import plot_size_cumulative, plot_size_density

    ds = solderpaste.run(_sieve_scene(label))
    for plot in (plot_size_cumulative, plot_size_density):
        fig = plot(ds)
        try:
            fig.canvas.draw()
            ax = fig.axes[0]
            legend = ax.get_legend()
            # was 1.85 times as wide as the axes, which tight_layout squeezed to 60 %
            assert legend.get_window_extent().width <= ax.get_window_extent().width
            assert ax.get_position().width > 0.75
            texts = [t.get_text() for t in legend.get_texts()]
            assert all(len(line) <= 60 for t in texts for line in t.split("\n"))
            if plot is plot_size_cumulative:  # the two curves still told apart
                # (looked up by what they say: the quantiles have an entry of their own, and
                # the fraction in the window, where there is one, follows the weighting)
                assert sum("(number" in t for t in texts) == 1
                assert sum("(volume" in t for t in texts) == 1
        finally:
            plt.close(fig)
