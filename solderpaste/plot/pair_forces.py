"""Figures of the ``pair-forces`` study, drawn from its Dataset alone.

A figure whose variables the scene did not ask for says so on an empty axis, rather than
failing.
"""

from __future__ import annotations

from solderpaste.plot._common import axis_label as _label, not_computed as _missing

__all__ = ["plot_forces_by_class", "plot_gap_distribution"]
def plot_forces_by_class(ds):
    """Mean |F_par| and |F_perp| per size class (radius over the mean), one line per powder,
    averaged over the seeds, with bars from the smallest to the largest seed's mean (the
    spread over the seeds, where there are several). Log force axis where the forces span a
    decade or more (they span decades between classes), linear with plain labels where they
    span less (a log axis would hold no labelled tick)."""
    import matplotlib.pyplot as plt
    import numpy as np

    fig, axes = plt.subplots(1, 2, figsize=(10, 4.5))
    names = ("class_mean_force_along", "class_mean_force_across")
    if not all(n in ds for n in names) or "size_class_lower" not in ds.coords:
        for ax in axes:
            _missing(ax, *names)
        return fig
    lower = ds["size_class_lower"].values
    upper = ds["size_class_upper"].values
    # class middles; the open last class is drawn at its lower edge plus the previous width
    mid = np.where(upper > 10.0 * np.maximum(lower, 1.0),
                   lower + np.append(np.diff(lower), 0.1)[: lower.size] / 2.0,
                   (lower + upper) / 2.0)
    seeds = ds.sizes.get("seed", 1)
    for ax, name in zip(axes, names):
        var = ds[name]
        shown = []
        for powder in ds["distribution"].values:
            per_seed = var.sel(distribution=powder)
            if "seed" in per_seed.dims:
                y = per_seed.mean("seed").values
                low = per_seed.min("seed").values
                high = per_seed.max("seed").values
            else:
                y = low = high = per_seed.values
            ok = np.isfinite(y) & (y > 0)  # an empty class is a gap in no line
            if ok.any():
                err = np.vstack([y[ok] - np.where(np.isfinite(low[ok]), low[ok], y[ok]),
                                 np.where(np.isfinite(high[ok]), high[ok], y[ok]) - y[ok]])
                ax.errorbar(mid[ok], y[ok], yerr=err if seeds > 1 else None, marker="o",
                            markersize=8 if ok.sum() == 1 else 5, capsize=3,
                            label=str(powder))
                shown.append(np.concatenate([low[ok], high[ok], y[ok]]))
        values = np.concatenate(shown) if shown else np.array([])
        values = values[np.isfinite(values) & (values > 0)]
        if values.size and values.max() / values.min() >= 10.0:
            ax.set_yscale("log")
        else:
            ax.ticklabel_format(axis="y", style="sci", scilimits=(0, 0))
        ax.set_xlabel("radius over mean radius (size class middle) [1]")
        ax.set_ylabel(_label(var))
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize=8, title=(f"mean over {seeds} seeds; bars: their range"
                                      if seeds > 1 else None), title_fontsize=7)
    fig.suptitle("pair forces per size class, solid fraction "
                 f"{ds.attrs.get('solid_fraction', float('nan')):g}\n"
                 + ds.attrs.get("title", ""), fontsize=9)
    fig.tight_layout()
    return fig


def plot_gap_distribution(ds):
    """Histogram of the scaled gaps of the kept seed's pairs, one per powder."""
    import matplotlib.pyplot as plt
    import numpy as np

    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    if "scaled_gap" not in ds or "pair_powder" not in ds.coords:
        _missing(ax, "scaled_gap")
        return fig
    xi = ds["scaled_gap"].values
    powder = ds["pair_powder"].values
    top = float(ds.attrs.get("max_gap", np.nanmax(xi) if xi.size else 1.0))
    bins = np.linspace(0.0, top, 26)
    for name in ds["distribution"].values:
        sel = xi[powder == name]
        if sel.size:
            ax.hist(sel, bins=bins, histtype="step", density=True, label=str(name))
    ax.set_xlabel(_label(ds["scaled_gap"]))
    ax.set_ylabel("probability density [1]")
    ax.legend(fontsize=8)
    ax.set_title("gaps of the neighbour pairs\n" + ds.attrs.get("title", ""), fontsize=9)
    fig.tight_layout()
    return fig
