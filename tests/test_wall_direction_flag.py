"""The wall-resistance range flag per direction: the sphere-wall model's Goldman-Cox-Brenner
parallel series is declared for small gaps only, Brenner's normal series for every gap, so
its normal curve is solid where the squeeze range holds (before, the combined flag dotted it
at 24 of the 61 default gaps while the identical Faxen-Brenner normal curve was solid)."""

from __future__ import annotations

import matplotlib
import numpy as np
import pytest

import solderpaste

matplotlib.use("Agg", force=True)
import matplotlib.pyplot as plt  # noqa: E402

from solderpaste.plot import hydrodynamics  # noqa: E402

GCB = "Goldman-Cox-Brenner, Brenner"


@pytest.fixture(autouse=True)
def _close():
    yield
    plt.close("all")


@pytest.fixture(scope="module")
def ds():
    return solderpaste.run({"study": "wall-resistance"})


def _curve(ax, label):
    """The solid (labelled) line of a curve and the dotted lines of its colour."""
    solid = next(line for line in ax.lines if line.get_label() == label)
    dotted = [line for line in ax.lines if line.get_linestyle() == ":"
              and line.get_color() == solid.get_color() and line.get_label().startswith("_")]
    return solid, dotted


def test_each_direction_has_its_own_flag_and_the_combined_one_is_their_and(ds):
    par = ds["within_declared_range_parallel"].sel(model=GCB).values
    normal = ds["within_declared_range_normal"].sel(model=GCB).values
    assert normal.tolist() == [1] * 61                  # Brenner: every gap
    assert int((par == 0).sum()) == 24                  # Goldman-Cox-Brenner: small gaps only
    assert (ds["within_declared_range"].values
            == (ds["within_declared_range_parallel"].values
                & ds["within_declared_range_normal"].values)).all()
    for name in ("within_declared_range_parallel", "within_declared_range_normal"):
        attrs = ds[name].attrs
        assert ds[name].dims == ("model", "gap_ratio") and ds[name].dtype == np.int8
        assert attrs["units"] == "1" and attrs["long_name"] and attrs["description"]
        assert attrs["flag_values"].tolist() == [0, 1]
        assert attrs["flag_meanings"] == ds["within_declared_range"].attrs["flag_meanings"]


def test_the_brenner_normal_curve_is_solid_where_its_squeeze_range_holds(ds):
    ax = hydrodynamics.plot_wall_resistance(ds).axes[0]
    solid, dotted = _curve(ax, f"normal, {GCB}")
    assert np.isfinite(solid.get_ydata()).all()          # solid at every one of the 61 gaps
    normal = ds["normal_resistance"].sel(model=GCB).values
    assert not any(np.allclose(line.get_ydata(), normal, equal_nan=True)
                   or np.isin(line.get_ydata(), normal).any() for line in dotted)
    # the parallel curve is still dotted where its own range ends
    label = next(t for t in (line.get_label() for line in ax.lines)
                 if t.startswith(f"parallel, {GCB}"))
    solid_par, dotted_par = _curve(ax, label)
    assert int(np.isnan(solid_par.get_ydata()).sum()) == 24 and dotted_par


def test_an_archive_without_the_direction_flags_falls_back_to_the_combined_one(ds):
    old = ds.drop_vars(["within_declared_range_parallel", "within_declared_range_normal"])
    ax = hydrodynamics.plot_wall_resistance(old).axes[0]
    solid, dotted = _curve(ax, f"normal, {GCB}")
    assert int(np.isnan(solid.get_ydata()).sum()) == 24  # the combined flag, as before
    normal = ds["normal_resistance"].sel(model=GCB).values
    assert any(np.isin(line.get_ydata(), normal).any() for line in dotted)
    bare = old.drop_vars("within_declared_range")         # no flag at all: all solid
    solid, _ = _curve(hydrodynamics.plot_wall_resistance(bare).axes[0], f"normal, {GCB}")
    assert np.isfinite(solid.get_ydata()).all()
