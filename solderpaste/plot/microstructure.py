"""Figures of the microstructure and powder studies (thesis Figures 5.22-5.24, 6.8-6.10,
Table 6.1), drawn from Datasets alone."""

from __future__ import annotations

from solderpaste.plot._common import not_shown as _not_shown
from solderpaste.plot.packing import _figure, _finish, _label, _missing

__all__ = ["THESIS_NEIGHBOURS", "plot_design_map", "plot_design_sizes",
           "plot_gap_distribution", "plot_neighbours", "plot_paste_cross_section",
           "plot_powder_ratios", "plot_powder_viscosity", "plot_rdf"]


#: The thesis' values of Figures 5.23 and 5.24 (section 5.4.2 A and B), for pastes of solid
#: fraction 0.5 whose neighbours are the particles closer than 0.3 mean radii: points
#: (relative standard deviation of the radii, value). The average neighbour number of equal
#: spheres is "above seven" (a lower bound); the average gap, in mean radii, "increases from
#: 0.147 to about 0.215" as the standard deviation goes from 0 to 0.477.
THESIS_NEIGHBOURS: dict[str, object] = {
    "neighbour_threshold": 0.3,
    "solid_fraction": 0.5,
    "mean_neighbour_number": ((0.0, 7.0),),
    "mean_gap": ((0.0, 0.147), (0.477, 0.215)),
}


def _finish_figure(fig, ds, title: str):
    """The title and the scene's title over the whole figure (not over its first panel)."""
    fig.suptitle(title + "\n" + ds.attrs.get("title", ""), fontsize=9)
    fig.tight_layout()
    return fig


def _first_packing(ds) -> str:
    """Which packing the per-particle variables are of: the study keeps the first powder's
    first seed (``"powder equal, seed 0 (the first of 3 powders x 2 seeds)"``), or ``""``
    where the Dataset has one packing."""
    found = [(dim, word) for dim, word in (("distribution", "powder"), ("seed", "seed"))
             if dim in ds.coords and ds[dim].size > 1]
    if not found:
        return ""
    return (", ".join(f"{word} {ds[dim].values[0]}" for dim, word in found)
            + " (the first of " + " x ".join(f"{ds[dim].size} {word}s" for dim, word in found)
            + ")")


def plot_paste_cross_section(ds):
    """The particles of the paste cut by the middle plane z = H/2 (Figure 5.22). The study
    keeps the particles of its first packing (first powder, first seed): the title says
    which."""
    import numpy as np
    from matplotlib.patches import Circle, Rectangle

    fig, ax = _figure((6.4, 6.4))
    if not all(v in ds for v in ("radius", "centre", "box")):
        _missing(ax, "radius", "centre", "box")
        return _finish(fig, ax, ds, "paste cross-section")
    box, centre, radius = ds["box"].values, ds["centre"].values, ds["radius"].values
    dz = centre[:, 2] - box[2] / 2.0
    cut = np.abs(dz) < radius
    scale = 1e3
    for (x, y, _), r, d in zip(centre[cut], radius[cut], dz[cut]):
        ax.add_patch(Circle((x * scale, y * scale), np.sqrt(r * r - d * d) * scale,
                            facecolor="0.7", edgecolor="0.2", linewidth=0.5))
    ax.add_patch(Rectangle((0, 0), box[0] * scale, box[1] * scale, fill=False, edgecolor="k"))
    ax.set_xlim(-0.02 * box[0] * scale, 1.02 * box[0] * scale)
    ax.set_ylim(-0.02 * box[1] * scale, 1.02 * box[1] * scale)
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    phi = ds.attrs.get("solid_fraction", float("nan"))
    which = _first_packing(ds)
    return _finish(fig, ax, ds, f"paste cross-section z = H/2, solid fraction {phi:g}: "
                   f"{int(cut.sum())} particles cut" + (f"\n{which}" if which else ""))


def plot_neighbours(ds):
    """Mean neighbour number and mean gap against the spread of the radii (Figures 5.23,
    5.24), mean and spread over seeds, one line per neighbour threshold; the thesis' values
    (:data:`THESIS_NEIGHBOURS`) as markers where the Dataset has its threshold, 0.3 mean
    radii, and its solid fraction, 0.5.

    Without ``radius_relative_std`` the figure is refused on the axis, naming the variables
    missing and where to ask for them, as the packing-sweep figures refuse where no parameter
    is swept: the study's powders are a list, not a swept parameter, so there is no other
    axis to draw them against."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10, 4.5))
    need = ("mean_neighbour_number", "mean_gap", "radius_relative_std")
    if not all(v in ds for v in need):
        _missing(axes[0], *(v for v in need if v not in ds))
        axes[1].set_axis_off()
        return _finish_figure(fig, ds, "neighbours")
    x = ds["radius_relative_std"].mean("seed").values
    thesis = (THESIS_NEIGHBOURS["neighbour_threshold"] in ds["neighbour_threshold"].values
              and abs(float(ds.attrs.get("solid_fraction", THESIS_NEIGHBOURS["solid_fraction"]))
                      - THESIS_NEIGHBOURS["solid_fraction"]) < 1e-9)
    order = x.argsort()
    for ax, name in zip(axes, ("mean_neighbour_number", "mean_gap")):
        var = ds[name]
        for t in ds["neighbour_threshold"].values:
            v = var.sel(neighbour_threshold=t)
            mean = v.mean("seed").values
            spread = v.std("seed").values if v.sizes["seed"] > 1 else 0 * mean
            ax.errorbar(x[order], mean[order], yerr=spread[order], marker="o", capsize=3,
                        label=f"gap < {t:g} mean radii")
        if thesis:
            points = THESIS_NEIGHBOURS[name]
            bound = name == "mean_neighbour_number"
            ax.plot([p[0] for p in points], [p[1] for p in points], linestyle="none",
                    marker="^" if bound else "D", markersize=8, markerfacecolor="white",
                    markeredgecolor="k", zorder=5,
                    label="thesis (section 5.4.2 A): > 7 for equal spheres, gap < 0.3"
                    if bound else "thesis (section 5.4.2 B): 0.147 -> 0.215, gap < 0.3")
        ax.set_xlabel(_label(ds["radius_relative_std"]))
        ax.set_ylabel(_label(var))
        low, high = ax.get_ylim()  # headroom for the legend above the points
        ax.set_ylim(low, high + 0.35 * (high - low))
        ax.legend(fontsize=7, loc="upper center")
    return _finish_figure(fig, ds, "neighbour number and gap (Figures 5.23, 5.24)")


def plot_gap_distribution(ds):
    """Probability density of the gaps between neighbours, per powder."""
    fig, ax = _figure()
    if "gap_density" not in ds:
        _missing(ax, "gap_density")
        return _finish(fig, ax, ds, "gap distribution")
    for lab in ds["distribution"].values:
        ax.plot(ds["gap"], ds["gap_density"].sel(distribution=lab).mean("seed"), label=lab)
    ax.set_xlabel(_label(ds["gap"]))
    ax.set_ylabel(_label(ds["gap_density"]))
    ax.legend(fontsize=8)
    return _finish(fig, ax, ds, "distribution of the gaps between neighbours")


def plot_rdf(ds):
    """The radial distribution function g(r), per powder."""
    fig, ax = _figure()
    if "rdf" not in ds:
        _missing(ax, "rdf")
        return _finish(fig, ax, ds, "g(r)")
    for lab in ds["distribution"].values:
        ax.plot(ds["distance"], ds["rdf"].sel(distribution=lab).mean("seed"), label=lab)
    ax.axhline(1.0, color="0.5", linewidth=0.5)
    ax.set_xlabel(_label(ds["distance"]))
    ax.set_ylabel(_label(ds["rdf"]))
    ax.legend(fontsize=8)
    return _finish(fig, ax, ds, "radial distribution function")


def plot_powder_viscosity(ds):
    """Relative viscosity against solid fraction per powder, one panel per model, with the
    band of the packing noise (Figures 6.8, 6.9). Relative viscosities <= 0 have no place on
    the log axis: a note on the panel counts them, per powder."""
    import matplotlib.pyplot as plt
    import numpy as np

    if "relative_viscosity" not in ds:
        fig, ax = _figure()
        _missing(ax, "relative_viscosity")
        return _finish(fig, ax, ds, "relative viscosity")
    models = ds["model"].values
    fig, axes = plt.subplots(1, len(models), figsize=(5.5 * len(models), 4.5), squeeze=False)
    for ax, m in zip(axes[0], models):
        hidden, details = 0, []
        for lab in ds["distribution"].values:
            eta = ds["relative_viscosity"].sel(model=m, distribution=lab).values
            line, = ax.semilogy(ds["phi"], eta, label=lab)
            non_positive = ~np.isnan(eta) & ~(eta > 0)
            if non_positive.any():
                hidden += int(non_positive.sum())
                details.append(f"{lab}: {int(non_positive.sum())} from phi = "
                               f"{ds['phi'].values[non_positive].min():g}")
            if "relative_viscosity_error" in ds:
                e = ds["relative_viscosity_error"].sel(model=m, distribution=lab).values
                ok = np.isfinite(e) & np.isfinite(eta) & (eta > 0)  # no band round a hidden point
                ax.fill_between(ds["phi"].values[ok], (eta - e)[ok].clip(1e-300), (eta + e)[ok],
                                color=line.get_color(), alpha=0.25)
        _not_shown(ax, hidden, "relative viscosities", "<= 0 (no place on a log axis)",
                   details, corner="lower right")
        ax.set_title(str(m), fontsize=9)
        ax.set_xlabel(_label(ds["phi"]))
        ax.set_ylabel(_label(ds["relative_viscosity"]))
        ax.legend(fontsize=8)
    return _finish_figure(fig, ds, "relative viscosity of simulated powders")


def plot_powder_ratios(ds):
    """Ratios of relative viscosity between the powders at the comparison fractions, with
    their error bars, grouped by model and fraction, one colour per pair of powders, on a
    logarithmic axis where they span more than a factor of five; the thesis' values (Table
    6.1, :data:`~solderpaste.plot.viscosity.THESIS_TABLE_6_1`) as markers where the powders
    spread their radii as the thesis' (0, 0.22, 0.30)."""
    from solderpaste.plot.viscosity import _ratio_bars

    fig, ax = _figure((7.5, 4.8))
    if "viscosity_ratio" not in ds:
        _missing(ax, "viscosity_ratio")
        return _finish(fig, ax, ds, "viscosity ratios")
    powders = "distribution" if "distribution" in ds.dims else "numerator"
    _ratio_bars(ax, ds, powders, "compare_phi")
    return _finish(fig, ax, ds, "viscosity ratios between powders (Table 6.1)")


def plot_design_sizes(ds):
    """Size densities of the compared powders with the window shaded (Figure 6.10)."""
    fig, ax = _figure()
    if "size_density" not in ds:
        _missing(ax, "size_density")
        return _finish(fig, ax, ds, "size distributions")
    d = ds["diameter"].values * 1e6
    for lab in ds["distribution"].values:
        extra = ""
        if "fraction_outside" in ds:
            extra += f", {100 * float(ds['fraction_outside'].sel(distribution=lab)):.1f} % out"
        if "relative_viscosity" in ds:
            extra += f", eta_r {float(ds['relative_viscosity'].sel(distribution=lab)):.3g}"
        ax.plot(d, ds["size_density"].sel(distribution=lab).values * 1e-6, label=lab + extra)
    lo, hi = (v * 1e6 for v in ds.attrs.get("window", (0.0, 0.0)))
    ax.axvspan(lo, hi, color="0.9", zorder=0)
    ax.set_xlabel("particle diameter [µm]")
    ax.set_ylabel("number density of the diameter [1/µm]")
    ax.legend(fontsize=7)
    return _finish(fig, ax, ds, "powders in the size window (Figure 6.10)")


def plot_design_map(ds):
    """The optimiser's grid: viscosity of each mixture against the size ratio, one line per
    large fraction, the best marked by a star, the points inside the packing noise of the best
    (``indistinguishable``) outlined by a square; points with no value (NaN) are listed in a
    note on the axes."""
    import numpy as np

    fig, ax = _figure()
    if "design_viscosity" not in ds:
        _missing(ax, "design_viscosity")
        return _finish(fig, ax, ds, "design")
    eta = ds["design_viscosity"]
    ratios = ds["size_ratio"].values
    for f in ds["large_fraction"].values:
        v = eta.sel(large_fraction=f)
        e = ds["design_viscosity_error"].sel(large_fraction=f) if "design_viscosity_error" \
            in ds else 0 * v
        ax.errorbar(ratios, v.values, yerr=np.nan_to_num(e.values), marker="o", capsize=3,
                    label=f"large fraction {f:g}")
    if "indistinguishable" in ds:
        inside = ds["indistinguishable"].transpose("size_ratio", "large_fraction").values
        values = eta.transpose("size_ratio", "large_fraction").values
        i, j = np.nonzero((inside != 0) & np.isfinite(values))
        if i.size:
            noise = ds.attrs.get("design_noise")
            ax.plot(ratios[i], values[i, j], linestyle="none", marker="s", markersize=15,
                    markerfacecolor="none", markeredgecolor="k", markeredgewidth=1.2,
                    label="within the packing noise of the lowest"
                    + (f" (±{float(noise):.3g})" if noise is not None else ""))
    if "best_size_ratio" in ds.attrs:
        ax.plot([ds.attrs["best_size_ratio"]], [ds.attrs["best_viscosity"]], "k*",
                markersize=14, label="lowest")
    missing = [f"{r:g}" for r in ratios
               if not np.isfinite(eta.sel(size_ratio=r).values).any()]
    partly = [f"{r:g}" for r in ratios if f"{r:g}" not in missing
              and not np.isfinite(eta.sel(size_ratio=r).values).all()]
    note = ([f"size ratio {', '.join(missing)}: no value (NaN), not drawn"] if missing else []) \
        + ([f"size ratio {', '.join(partly)}: some fractions NaN"] if partly else [])
    if note:
        ax.text(0.02, 0.02, "\n".join(note), transform=ax.transAxes, fontsize=8,
                ha="left", va="bottom", color="0.3")
    label = _label(eta)
    if "target_phi" in ds.attrs:
        label = label.replace("target_phi", f"phi = {float(ds.attrs['target_phi']):g}")
    ax.set_xlabel(_label(ds["size_ratio"]))
    ax.set_ylabel(label)
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=2)
    return _finish(fig, ax, ds, "two-powder mixtures: viscosity at the target fraction")
