"""The figure of the ``distribution-work-precision`` study: error against run time of a size
distribution's moments, quantiles and sampling. It takes the study's Dataset only."""

from __future__ import annotations

from solderpaste.plot._common import axis_label as _label, log_floor

__all__ = ["plot_distribution_work_precision"]

#: The panels: (title, error variable, time variable, the coordinate that marks the points).
_PANELS = (
    ("moments E[R^k]", "moment_relative_error", "moment_wall_time", "order"),
    ("quantiles ppf(q)", "quantile_relative_error", "quantile_wall_time", "probability"),
    ("sampling (KS distance)", "ks_distance", "sampling_wall_time", "sample_size"),
)
_STYLES = ("-", "--")




def plot_distribution_work_precision(ds):
    """Error against wall time (log-log), one panel each for the moments, the quantiles and
    the sampling; one colour per distribution, solid for number- and dashed for
    volume-weighted. The moments and quantiles are points of a grid of inputs (the orders
    ``k``, the levels ``q``), not of a knob, so they are drawn as markers; the sampling error
    falls along the sample sizes, drawn as a line, with the ``0.87/sqrt(n)`` of a sound
    sampler dotted.

    An error of exactly 0 (a closed form correctly rounded, an atom) has no place on a log
    axis: it is drawn at the panel's floor, a decade below its smallest positive error, as an
    open downward triangle, and the legend says how many there are. NaN is left out.
    """
    import matplotlib.pyplot as plt
    import numpy as np

    panels = [p for p in _PANELS if p[1] in ds and p[2] in ds]
    fig, axes = plt.subplots(1, max(1, len(panels)), figsize=(4.6 * max(1, len(panels)), 4.4),
                             squeeze=False)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for ax, (title, err_name, time_name, marker_dim) in zip(axes[0], panels):
        err_all = np.asarray(ds[err_name].values, dtype=float)
        floor = log_floor(err_all)
        zeros = 0
        for d, dist in enumerate(ds["distribution"].values):
            colour = colours[d % len(colours)]
            sub = ds.sel(distribution=dist)
            weightings = (list(ds["weighting"].values) if "weighting" in ds[err_name].dims
                          else [None])
            for w, weighting in enumerate(weightings):
                pick = sub if weighting is None else sub.sel(weighting=weighting)
                err = np.asarray(pick[err_name].values, dtype=float)
                wall = np.asarray(pick[time_name].values, dtype=float)
                positive = np.isfinite(err) & (err > 0) & np.isfinite(wall) & (wall > 0)
                zero = (err == 0) & np.isfinite(wall) & (wall > 0)
                zeros += int(zero.sum())
                label = str(dist) if weighting is None else f"{dist}, {weighting}"
                style = ("o" + _STYLES[w % 2]) if marker_dim == "sample_size" else "o"
                ax.plot(wall[positive], err[positive], style, color=colour, ms=4,
                        fillstyle="full" if w == 0 else "none", label=label)
                if zero.any() and floor is not None:
                    ax.plot(wall[zero], np.full(zero.sum(), floor), "v", color=colour,
                            fillstyle="none", ms=6, clip_on=False)
            if marker_dim == "sample_size":
                n = np.asarray(ds["sample_size"].values, dtype=float)
                wall = np.asarray(sub[time_name].values, dtype=float)
                ok = np.isfinite(wall) & (wall > 0)
                ax.plot(wall[ok], 0.87 / np.sqrt(n[ok]), ":", color=colour, lw=0.8)
                for x, y, size in zip(wall[ok], np.asarray(sub[err_name].values)[ok], n[ok]):
                    if np.isfinite(y) and y > 0:
                        ax.annotate(f"n={size:.0e}", (x, y), fontsize=6,
                                    textcoords="offset points", xytext=(3, 3))
        ax.set_xscale("log")
        if floor is not None:
            ax.set_yscale("log")
            if zeros:
                ax.set_ylim(bottom=floor)
                ax.plot([], [], "v", color="grey", fillstyle="none",
                        label=f"error exactly 0 ({zeros}; drawn at the axis floor)")
        ax.set_xlabel(_label(ds[time_name]))
        ax.set_ylabel(_label(ds[err_name]))
        ax.set_title(title, fontsize=9)
        ax.grid(True, which="both", alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=6)
    fig.suptitle(ds.attrs.get("title", ""), fontsize=10)
    fig.tight_layout()
    return fig
