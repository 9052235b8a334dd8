"""The figure of the ``gamba-estimate`` study, drawn from its Dataset alone."""

from __future__ import annotations

from solderpaste.plot._common import label_points, log_floor

__all__ = ["plot_work_precision"]

#: The rules, each (variable prefix, panel title, knob coordinate, label format).
_RULES = (("gauss_legendre", "product Gauss-Legendre (points per axis)", "order", "{:d}"),
          ("quadpack", "QUADPACK nquad (tolerance)", "tolerance", "{:.0e}"),
          ("genz_malik", "Genz-Malik (tolerance)", "tolerance", "{:.0e}"))






def plot_work_precision(ds):
    """Relative error of each estimate's packing density against the wall time (log-log), one
    panel per cubature rule, one colour per estimate, on shared axes.

    An error of exactly 0 (the rule gives the reference's double) has no place on a log axis:
    it is drawn at the axis floor (a decade below the smallest positive error of every panel)
    as an open downward triangle, and the legend says so; where every error is 0 the axis is
    linear with the zeros at 0. NaN (Genz-Malik in two dimensions) is left out. The points of
    the default averaging are labelled with their order or tolerance.
    """
    import matplotlib.pyplot as plt
    import numpy as np
    from matplotlib.ticker import NullFormatter

    rules = [r for r in _RULES if f"{r[0]}_error" in ds and f"{r[0]}_wall_time" in ds]
    fig, axes = plt.subplots(1, max(1, len(rules)), figsize=(4.4 * max(1, len(rules)), 4.4),
                             squeeze=False, sharex=True, sharey=True)
    errors = np.concatenate([np.ravel(ds[f"{r[0]}_error"].values) for r in rules]) \
        if rules else np.array([])
    floor = log_floor(errors)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    default = ds.attrs.get("default_averaging")
    estimates = [str(e) for e in ds["estimate"].values]
    for ax, (prefix, title, knob, fmt) in zip(axes[0], rules):
        ax.set_xscale("log")
        if floor is not None:
            ax.set_yscale("log")
        at = floor if floor is not None else 0.0
        zero_count = 0
        for k, estimate in enumerate(estimates):
            err = np.asarray(ds[f"{prefix}_error"].sel(estimate=estimate).values, float)
            wall = np.asarray(ds[f"{prefix}_wall_time"].sel(estimate=estimate).values, float)
            colour = colours[k % len(colours)]
            positive = np.isfinite(err) & (err > 0) & np.isfinite(wall)
            zero = (err == 0) & np.isfinite(wall)
            shown = positive | zero
            if not shown.any():
                continue
            y = np.where(zero, at, err)
            ax.plot(wall[shown], y[shown], "-", color=colour, alpha=0.5, linewidth=1)
            ax.plot(wall[positive], err[positive], "o", color=colour, markersize=4)
            ax.plot([], [], "o-", color=colour, markersize=4,
                    label=estimate + (" (default)" if estimate == default else ""))
            if zero.any():
                zero_count += int(zero.sum())
                ax.plot(wall[zero], np.full(zero.sum(), at), "v", color=colour,
                        fillstyle="none", markersize=7, clip_on=False)
            if estimate == default:
                label_points(ax, [fmt.format(v.item()) for v in ds[knob].values[shown]],
                              wall[shown], y[shown])
        if zero_count:
            ax.plot([], [], "v", color="0.3", fillstyle="none", markersize=7,
                    label=f"error exactly 0 ({zero_count}; "
                          + ("drawn at the axis floor)" if floor is not None else "at 0)"))
        if floor is None:
            ax.set_ylim(0.0, 1.0)
        else:
            ax.set_ylim(bottom=floor)
        ax.xaxis.set_minor_formatter(NullFormatter())  # the labelled minor ticks overlap
        ax.set_title(title, fontsize=9)
        ax.set_xlabel("wall-clock time [s]")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=6)
    axes[0][0].set_ylabel("relative error of the packing density [1]")
    fig.suptitle(ds.attrs.get("title", ""), fontsize=10)
    fig.tight_layout()
    return fig
