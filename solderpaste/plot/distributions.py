"""Figures of the size-distribution study (thesis Figures 5.10, 5.11 and 6.10).

Radii of real powders (below a millimetre) are plotted in micrometres, the unit a powder is
spoken of in; the thesis' dimensionless radii (mean 1) as they are. The axis labels say which.
A Dataset with a diameter window (the attributes ``window_low_diameter`` and
``window_high_diameter``, Figure 6.10) is drawn against the diameter, as the thesis and the
powder's labels give it, with the tails outside the window shaded and each powder's fraction
inside the window in the legend.
"""

from __future__ import annotations

__all__ = ["plot_size_density", "plot_size_cumulative"]

#: Legend entries longer than this many characters are wrapped onto lines of this width...
_LEGEND_WIDTH = 40
#: ... and cut (with an ellipsis) after this many lines, so that an automatic label (a
#: model's whole parameter list) cannot crowd out the axes.
_LEGEND_LINES = 2


#: A largest radius at least this [m] is taken as the thesis' dimensionless radii (mean 1).
_DIMENSIONLESS_FROM = 1e-3


def _scale(ds) -> tuple[float, str]:
    """``(factor, unit)`` for the radius axis: micrometres for real powders, ``"1"`` for the
    thesis' dimensionless radii."""
    import numpy as np

    largest = float(np.nanmax(ds["radius"].values))
    return (1e6, "µm") if largest < _DIMENSIONLESS_FROM else (1.0, "1")


def _window(ds):
    """The diameter window ``(low, high)`` [m] of the Dataset's attributes, or ``None``."""
    try:
        low, high = (float(ds.attrs[k]) for k in ("window_low_diameter",
                                                  "window_high_diameter"))
    except (KeyError, TypeError, ValueError):
        return None
    return (low, high) if 0 <= low < high else None


def _axis(ds) -> tuple[float, str, str]:
    """``(factor, unit, quantity)``: a radius [m] times ``factor`` is the x value in ``unit``;
    ``quantity`` is ``"radius"`` or, with a diameter window, ``"diameter"`` (factor doubled)."""
    factor, unit = _scale(ds)
    if _window(ds) is not None:
        return 2.0 * factor, unit, "diameter"
    return factor, unit, "radius"


def _xlabel(ds) -> str:
    factor, unit, quantity = _axis(ds)
    if unit == "1":
        return f"{quantity} (the thesis' dimensionless units, mean 1) [1]"
    return f"particle {quantity} [{unit}]"


def _shade_window(ds, ax, factor: float) -> None:
    """Shade the diameters outside the window (the tails the thesis' Figure 6.10 shades)."""
    window = _window(ds)
    if window is None:
        return
    low, high = (w * factor / 2.0 for w in window)  # factor already doubled for diameters
    left, right = ax.get_xlim()
    ax.axvspan(left, low, color="0.88", zorder=0,
               label=f"outside the {low:g}-{high:g} window")
    ax.axvspan(high, right, color="0.88", zorder=0)
    ax.set_xlim(left, right)


#: The longest line of a legend entry [characters]: a longer one crushes the axes.
LEGEND_LINE = 60


def _joined(label: str, suffix: str) -> str:
    """``label + suffix``, the suffix on a line of its own where the label's last line would
    grow beyond :data:`LEGEND_LINE` with it."""
    last = label.split("\n")[-1]
    if len(last) + len(suffix) <= LEGEND_LINE:
        return label + suffix
    return label + "\n" + suffix.strip()


def _in_window(ds, i: int, weighting: str = "number") -> str:
    """`` in window 93.3 %`` from ``fraction_in_window``, or ``""``."""
    if "fraction_in_window" not in ds or _window(ds) is None:
        return ""
    frac = ds["fraction_in_window"].isel(distribution=i)
    if "weighting" in frac.dims:
        frac = frac.sel(weighting=weighting)
    return f", {float(frac):.1%} in window"


def _legend_label(text: str) -> str:
    """``text`` wrapped to :data:`_LEGEND_WIDTH` characters a line, at most
    :data:`_LEGEND_LINES` lines (the rest cut to an ellipsis)."""
    import textwrap

    lines = textwrap.wrap(str(text), _LEGEND_WIDTH, break_long_words=True,
                          break_on_hyphens=False)
    if len(lines) > _LEGEND_LINES:
        lines = lines[:_LEGEND_LINES]
        lines[-1] = lines[-1][:_LEGEND_WIDTH - 1].rstrip() + "…"
    return "\n".join(lines) or str(text)


def _legend(ax) -> None:
    """The legend (of entries shortened by :func:`_legend_label`); beyond four entries it
    goes below the axes, where it cannot cover the curves."""
    handles, labels = ax.get_legend_handles_labels()
    if not handles:
        return
    if len(labels) <= 4:
        ax.legend(handles, labels, fontsize=7)
    else:
        ax.legend(handles, labels, fontsize=7, loc="upper center",
                  bbox_to_anchor=(0.5, -0.14), ncol=2, frameon=False)


def _finite(values):
    import numpy as np

    return np.where(np.isfinite(values), values, np.nan)


def plot_size_density(ds):
    """The number-weighted density of each distribution with the histogram of its sampled
    radii (Figures 5.10, 5.11) and, dashed, the weighted components of mixtures
    (Figure 6.10); the goodness-of-fit p-value in the legend."""
    import matplotlib.pyplot as plt
    import numpy as np

    fig, ax = plt.subplots(figsize=(6.4, 4.8 if _window(ds) is None else 6.4))
    factor, unit, quantity = _axis(ds)
    radius_um = ds["radius"].values * factor
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for i, full in enumerate(ds["distribution"].values):
        colour = colours[i % len(colours)]
        label = _legend_label(full)  # the suffixes below stay whole
        text = label
        if "goodness_of_fit_p_value" in ds:
            p = float(ds["goodness_of_fit_p_value"].isel(distribution=i))
            text = _joined(text, f" (p = {p:.3g}{_in_window(ds, i)})")
        elif _in_window(ds, i):
            text = _joined(text, f" ({_in_window(ds, i)[2:]})")
        if "sample_density" in ds:
            width = (ds["bin_high"].values - ds["bin_low"].values) * factor
            ax.bar(ds["bin_low"].values * factor,
                   ds["sample_density"].isel(distribution=i).values / factor, width=width,
                   align="edge", alpha=0.3, color=colour, edgecolor=colour,
                   label=f"{ds.attrs.get('n_samples', '')} sampled radii: {label}")
        if "probability_density" in ds:
            pdf = ds["probability_density"].isel(distribution=i).sel(weighting="number")
            ax.plot(radius_um, _finite(pdf.values) / factor, color=colour, lw=1.0, label=text,
                    zorder=3)
            if "expected_bin_density" in ds:  # what the histogram should match, bin by bin
                ax.step(ds["bin"].values * factor,
                        ds["expected_bin_density"].isel(distribution=i).values / factor,
                        where="mid", color=colour, lw=0.8, ls="-.",
                        label="bin-averaged expected density (-.)" if i == 0 else None)
        elif "expected_bin_density" in ds:
            ax.step(ds["bin"].values * factor,
                    ds["expected_bin_density"].isel(distribution=i).values / factor,
                    where="mid", color=colour, label=text)
        if "component_density" in ds:
            comp = ds["component_density"].isel(distribution=i)
            for name in ds["component"].values:
                values = comp.sel(component=name).values
                if (values == values).any():  # wide and pale, under the mixture's thin line
                    values = _finite(values)
                    with np.errstate(invalid="ignore"):  # not its zero tails: a band at 0
                        values = np.where(values > 1e-3 * np.nanmax(values), values, np.nan)
                    ax.plot(radius_um, values / factor, "-", color=colour, lw=5,
                            alpha=0.3, solid_capstyle="butt",
                            label=f"component {_legend_label(name)} (wide, pale)")
    _shade_window(ds, ax, factor)
    ax.set_xlabel(_xlabel(ds))
    per = "1" if unit == "1" else f"1/{unit}"
    ax.set_ylabel(f"probability density of the {quantity} [{per}]")
    ax.set_title(ds.attrs.get("title", ""), fontsize=10)
    ax.grid(True, alpha=0.3)
    _legend(ax)
    fig.tight_layout()
    return fig


def plot_size_cumulative(ds):
    """Cumulative distribution of the radius, number-weighted (solid) and volume-weighted
    (dashed, what sieves and laser diffraction report), with the quantiles marked."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    factor, unit, quantity = _axis(ds)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    quantiles_named = False
    for i, full in enumerate(ds["distribution"].values):
        colour = colours[i % len(colours)]
        label = _legend_label(full)  # "(number)" and "(volume)" stay whole
        for weighting, style in (("number", "-"), ("volume", "--")):
            if "cumulative_probability" in ds:
                cdf = ds["cumulative_probability"].isel(distribution=i).sel(weighting=weighting)
                ax.plot(ds["radius"].values * factor, cdf.values, style, color=colour,
                        label=_joined(label, f" ({weighting}{_in_window(ds, i, weighting)})"))
            if "quantile_radius" in ds:
                q = ds["quantile_radius"].isel(distribution=i).sel(weighting=weighting)
                levels = ", ".join(f"{v:g}" for v in ds["probability"].values)
                if len(levels) > LEGEND_LINE - len("quantiles at "):
                    values = ds["probability"].values
                    levels = f"{values.size} levels, {values.min():g} ... {values.max():g}"
                ax.plot(q.values * factor, ds["probability"].values, "o", ms=3, color=colour,
                        label=None if quantiles_named else f"quantiles at {levels}")
                quantiles_named = True
    _shade_window(ds, ax, factor)
    ax.set_xlabel(_xlabel(ds))
    ax.set_ylabel(f"cumulative probability of the {quantity} [1]")
    ax.set_title(ds.attrs.get("title", ""), fontsize=10)
    ax.grid(True, alpha=0.3)
    _legend(ax)
    fig.tight_layout()
    return fig
