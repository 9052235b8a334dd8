"""Figures of the ``relaxation-comparison`` study: the algorithms side by side.

Every function takes the study's Dataset only and returns a matplotlib Figure.
"""

from __future__ import annotations

from solderpaste.plot._common import (axis_label as _label, label_sparse_log,
                                      not_computed as _missing, place_legend, plain_log_ticks)

__all__ = ["plot_comparison", "plot_error_vs_time"]
def plot_comparison(ds):
    """Packing density (mean and spread over seeds) against the wall time per algorithm and
    powder, one point per tolerance; the literature's equal-sphere values as lines."""
    import matplotlib.pyplot as plt
    import numpy as np

    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    if "packing_density" not in ds or "wall_time" not in ds:
        _missing(ax, "packing_density", "wall_time")
        fig.tight_layout()
        return fig
    rho = ds["packing_density"].transpose("distribution", "algorithm", "tolerance", "seed")
    wall = ds["wall_time"].transpose("distribution", "algorithm", "tolerance", "seed")
    for di, dist in enumerate(ds["distribution"].values):
        for ai, alg in enumerate(ds["algorithm"].values):
            y = rho.values[di, ai]
            w = np.nanmean(wall.values[di, ai], axis=1)
            mean = np.nanmean(y, axis=1)
            spread = np.nanstd(y, axis=1) if y.shape[1] > 1 else np.zeros_like(mean)
            ax.errorbar(w, mean, yerr=spread, fmt="o-", ms=4, capsize=3,
                        label=f"{alg} ({dist})" if ds.sizes["distribution"] > 1 else str(alg))
    for value, name in ((0.642, "Jodrey-Tory 1985"), (0.64, "Clarke-Wiley 1987"),
                        (0.60, "thesis Fig. 5.16")):
        ax.axhline(value, color="0.6", lw=0.8, ls=":")
        ax.annotate(name, (1.0, value), xycoords=("axes fraction", "data"), fontsize=6,
                    ha="right", va="bottom", color="0.4")
    ax.set_xscale("log")
    ax.set_xlabel(_label(ds["wall_time"]))
    ax.set_ylabel(_label(ds["packing_density"]))
    ax.grid(True, which="both", alpha=0.3)
    plain_log_ticks(ax.xaxis)  # no labelled minor ticks running into each other
    label_sparse_log(ax.xaxis)
    place_legend(ax)
    ax.set_title("relaxation algorithms: density against run time\n"
                 + ds.attrs.get("title", ""), fontsize=9)
    fig.tight_layout()
    return fig


def plot_error_vs_time(ds):
    """Error against run time: the density's tolerance error (with the uncertainty of its
    reference, the estimated limit of zero tolerance; where that is the tightest tolerance
    itself, its point is drawn at its uncertainty) and the largest overlap left, against the
    wall time, per algorithm."""
    import matplotlib.pyplot as plt

    from solderpaste.plot.packing import error_with_uncertainty

    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    needed = ("density_tolerance_error", "density_reference_uncertainty", "wall_time")
    if not all(v in ds for v in needed):
        _missing(ax, *needed)
        fig.tight_layout()
        return fig
    err = ds["density_tolerance_error"].mean(["distribution", "seed"])
    wall = ds["wall_time"].mean(["distribution", "seed"])
    # the largest over the powders: one bar per algorithm
    unc = ds["density_reference_uncertainty"].max("distribution")
    for ai, alg in enumerate(ds["algorithm"].values):
        e, w = err.isel(algorithm=ai).values, wall.isel(algorithm=ai).values
        line = error_with_uncertainty(ax, w, e, float(unc.isel(algorithm=ai)),
                                      f"{alg}: density error")
        if "final_max_overlap" in ds:
            m = ds["final_max_overlap"].mean(["distribution", "seed"]).isel(algorithm=ai).values
            ok = m > 0
            ax.loglog(w[ok], m[ok], "s:", color=line.get_color(), ms=3,
                      label=f"{alg}: largest overlap left")
    ax.set_xlabel(_label(ds["wall_time"]))
    ax.set_ylabel("error [1]")
    ax.grid(True, which="both", alpha=0.3)
    plain_log_ticks(ax.xaxis)  # no labelled minor ticks running into each other
    plain_log_ticks(ax.yaxis)
    place_legend(ax, fontsize=6)
    ax.set_title("error against run time\n" + ds.attrs.get("title", ""), fontsize=9)
    fig.tight_layout()
    return fig
