"""Figures of the packing studies (thesis Figures 5.16-5.21), drawn from Datasets alone.

Each function takes a Dataset and returns a matplotlib Figure. A figure whose variables the
scene did not ask for says so on an empty axis, rather than failing.
"""

from __future__ import annotations

from solderpaste.plot._common import axis_label as _label, not_computed as _missing

__all__ = [
    "error_with_uncertainty", "plot_contact_histogram", "plot_convergence",
    "plot_convergence_vs_number", "plot_cross_section", "plot_density_vs_number",
    "plot_history", "plot_radius_by_contacts", "plot_sweep_contact_histogram",
    "plot_sweep_contact_number", "plot_sweep_density", "plot_wall_density",
]


def _figure(size=(6.4, 4.8)):
    import matplotlib.pyplot as plt

    return plt.subplots(figsize=size)


def _finish(fig, ax, ds, title: str):
    ax.set_title(title + "\n" + ds.attrs.get("title", ""), fontsize=9)
    fig.tight_layout()
    return fig


# -- the packing study------------------------------------------------------------------------------
def plot_cross_section(ds):
    """The particles cut by the middle plane z = H/2, as circles (Figure 5.17)."""
    import numpy as np
    from matplotlib.patches import Circle, Rectangle

    fig, ax = _figure((6.4, 6.4))
    if not all(v in ds for v in ("radius", "centre", "box")):
        _missing(ax, "radius", "centre", "box")
        return _finish(fig, ax, ds, "cross-section")
    box = ds["box"].values
    centre = ds["centre"].values
    radius = ds["radius"].values
    z0 = box[2] / 2.0
    dz = centre[:, 2] - z0
    cut = np.abs(dz) < radius
    scale = 1e3  # mm, engineering units at the edge
    for (x, y, _), r, d in zip(centre[cut], radius[cut], dz[cut]):
        ax.add_patch(Circle((x * scale, y * scale), np.sqrt(r * r - d * d) * scale,
                            facecolor="0.75", edgecolor="0.2", linewidth=0.5))
    ax.add_patch(Rectangle((0, 0), box[0] * scale, box[1] * scale, fill=False, edgecolor="k",
                           linewidth=1.0))
    ax.set_xlim(-0.02 * box[0] * scale, 1.02 * box[0] * scale)
    ax.set_ylim(-0.02 * box[1] * scale, 1.02 * box[1] * scale)
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    rho = float(ds["packing_density"]) if "packing_density" in ds else float("nan")
    return _finish(fig, ax, ds, f"cross-section z = H/2: {int(cut.sum())} particles cut, "
                   f"packing density {rho:.4f}")


def plot_contact_histogram(ds):
    """Percentage of particles with each contact number (Figure 5.20)."""
    fig, ax = _figure()
    if "contact_frequency" not in ds:
        _missing(ax, "contact_frequency")
        return _finish(fig, ax, ds, "contact numbers")
    freq = ds["contact_frequency"].values.astype(float)
    ax.bar(ds["contacts"].values, 100.0 * freq / max(freq.sum(), 1.0), color="0.5")
    ax.set_xlabel(_label(ds["contacts"]))
    ax.set_ylabel("particles [%]")
    z = float(ds["contact_number"]) if "contact_number" in ds else float("nan")
    return _finish(fig, ax, ds, f"contact number histogram, mean {z:.3f}")


def plot_radius_by_contacts(ds):
    """Mean radius of the particles with each contact number (Figure 5.21)."""
    fig, ax = _figure()
    if "mean_radius_by_contacts" not in ds:
        _missing(ax, "mean_radius_by_contacts")
        return _finish(fig, ax, ds, "mean radius per contact number")
    var = ds["mean_radius_by_contacts"]
    ax.plot(ds["contacts"].values, var.values * 1e6, "o-")
    ax.set_xlabel(_label(ds["contacts"]))
    ax.set_ylabel(f"{var.attrs.get('long_name')} [um]")
    ax.grid(True, alpha=0.3)
    return _finish(fig, ax, ds, "mean radius against contact number")


def plot_history(ds):
    """Mean relative overlap per sweep (log scale) and the packing density."""
    fig, ax = _figure()
    if "mean_relative_overlap" not in ds:
        _missing(ax, "mean_relative_overlap")
        return _finish(fig, ax, ds, "relaxation history")
    var = ds["mean_relative_overlap"]
    ax.semilogy(ds["sweep"].values, var.values, lw=0.8, label=var.attrs["long_name"])
    if "final_mean_overlap" in ds:
        tol = ds["final_mean_overlap"].attrs.get("tolerance")
        if tol:
            ax.axhline(tol, color="r", ls="--", lw=0.8, label="tolerance")
    ax.set_xlabel(_label(ds["sweep"]))
    ax.set_ylabel(_label(var))
    if "sweep_packing_density" in ds:
        ax2 = ax.twinx()
        rho = ds["sweep_packing_density"]
        ax2.plot(ds["sweep"].values, rho.values, color="C1", lw=1.0)
        ax2.set_ylabel(_label(rho), color="C1")
    ax.legend(fontsize=7, loc="upper right")
    return _finish(fig, ax, ds, "relaxation history")


def plot_wall_density(ds):
    """Packing density against the distance from the nearest wall, with the core density."""
    fig, ax = _figure()
    if "wall_density" not in ds:
        _missing(ax, "wall_density")
        return _finish(fig, ax, ds, "density near the walls")
    d = ds["wall_distance"].values * 1e6
    ax.plot(d, ds["wall_density"].values, "o-", ms=3, label="layer density")
    if "core_packing_density" in ds:
        ax.axhline(float(ds["core_packing_density"]), color="k", ls="--", lw=0.8,
                   label="core density")
    if "packing_density" in ds:
        ax.axhline(float(ds["packing_density"]), color="C1", ls=":", lw=0.8,
                   label="box density")
    ax.set_xlabel("distance from the nearest wall [um]")
    ax.set_ylabel(_label(ds["wall_density"]))
    ax.legend(fontsize=7)
    ax.grid(True, alpha=0.3)
    return _finish(fig, ax, ds, "density near the walls")


# -- the sweep -------------------------------------------------------------------------------------
def _nanstats(y):
    """Mean and spread over the last axis, NaN (without warnings) where all are NaN."""
    import warnings

    import numpy as np

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return np.nanmean(y, axis=-1), np.nanstd(y, axis=-1)


def _series(ds, var):
    """(label, x = relative std, mean over seeds, std over seeds) per powder and n_particles."""
    import numpy as np

    out = []
    other = [d for d in var.dims if d not in ("distribution", "seed", "n_particles")]
    for dist in ds["distribution"].values:
        for n in ds["n_particles"].values:
            sub = var.sel(distribution=dist, n_particles=n)
            spread = ds["radius_relative_std"].sel(distribution=dist, n_particles=n) \
                if "radius_relative_std" in ds else None
            if other:
                stacked = sub.stack(point=other).transpose("point", "seed")
                if spread is not None:
                    x = spread.stack(point=other).transpose("point", "seed").mean("seed").values
                elif len(other) == 1:  # the swept parameter itself (e.g. std)
                    x = np.asarray(ds[other[0]].values, dtype=float)
                else:
                    x = np.arange(stacked.sizes["point"], dtype=float)
                y = stacked.values
            else:
                x = np.array([float(spread.mean()) if spread is not None else 0.0])
                y = sub.values[None, :]
            label = str(dist) + (f", N={int(n)}" if ds.sizes["n_particles"] > 1 else "")
            mean, std = _nanstats(y)
            keep = np.isfinite(mean) & np.isfinite(x)
            order = np.argsort(x[keep])
            out.append((label, x[keep][order], mean[keep][order], std[keep][order]))
    return out


def _plot_sweep(ds, name: str, title: str):
    fig, ax = _figure()
    if name not in ds:
        _missing(ax, name)
        return _finish(fig, ax, ds, title)
    for label, x, mean, std in _series(ds, ds[name]):
        ax.errorbar(x, mean, yerr=std, fmt="o-", ms=4, capsize=3, label=label)
    other = [d for d in ds[name].dims if d not in ("distribution", "seed", "n_particles")]
    if "radius_relative_std" in ds:
        ax.set_xlabel("relative standard deviation of the radii [1]")
    elif len(other) == 1:
        ax.set_xlabel(_label(ds[other[0]]))
    else:
        ax.set_xlabel("grid point (add radius_relative_std to the outputs for the spread)")
    ax.set_ylabel(_label(ds[name]))
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7)
    return _finish(fig, ax, ds, title + f" (mean and spread over {ds.sizes['seed']} seeds)")


def plot_sweep_density(ds):
    """Packing density against the spread of the radii (Figure 5.18)."""
    return _plot_sweep(ds, "packing_density", "packing density against size dispersion")


def plot_sweep_contact_number(ds):
    """Mean contact number against the spread of the radii (Figure 5.19)."""
    return _plot_sweep(ds, "contact_number", "contact number against size dispersion")


def plot_density_vs_number(ds):
    """Packing density against the particle number (Figure 5.16), one line per powder."""
    import numpy as np

    fig, ax = _figure()
    if "packing_density" not in ds:
        _missing(ax, "packing_density")
        return _finish(fig, ax, ds, "packing density against particle number")
    var = ds["packing_density"]
    other = [d for d in var.dims if d not in ("distribution", "seed", "n_particles")]
    n = ds["n_particles"].values
    for dist in ds["distribution"].values:
        sub = var.sel(distribution=dist)
        if other:
            sub = sub.isel({d: 0 for d in other})
        mean, std = _nanstats(sub.transpose("n_particles", "seed").values)
        ax.errorbar(n, mean, yerr=std, fmt="o-", ms=4, capsize=3, label=str(dist))
    ax.set_xscale("log")
    ax.set_xlabel(_label(ds["n_particles"]))
    ax.set_ylabel(_label(var))
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    return _finish(fig, ax, ds, "packing density against particle number")


def plot_sweep_contact_histogram(ds):
    """Percentage of particles with each contact number, per powder (Figure 5.20)."""
    fig, ax = _figure()
    if "contact_frequency" not in ds:
        _missing(ax, "contact_frequency")
        return _finish(fig, ax, ds, "contact number histograms")
    import itertools

    import numpy as np

    var = ds["contact_frequency"]
    # The seeds of one powder are pooled; every other grid dimension (a swept std, the
    # particle number) is a powder of its own and gets its own bars.
    var = var.sum("seed", min_count=1) if "seed" in var.dims else var
    other = [d for d in var.dims if d not in ("distribution", "contacts")]
    k = ds["contacts"].values
    series = []
    for dist in ds["distribution"].values:
        for point in itertools.product(*(range(var.sizes[d]) for d in other)):
            sub = var.sel(distribution=dist).isel(dict(zip(other, point)))
            freq = np.nan_to_num(sub.values.astype(float))
            if freq.sum() > 0:  # NaN: a value this powder does not take
                label = ", ".join([str(dist)] + [f"{d}={ds[d].values[i]:g}"
                                                 for d, i in zip(other, point)
                                                 if var.sizes[d] > 1])
                series.append((label, freq))
    width = 0.8 / max(len(series), 1)
    for i, (label, freq) in enumerate(series):
        ax.bar(k + (i - (len(series) - 1) / 2) * width, 100.0 * freq / freq.sum(), width,
               label=label)
    ax.set_xlabel(_label(ds["contacts"]))
    ax.set_ylabel("particles [%]")
    ax.legend(fontsize=7)
    return _finish(fig, ax, ds, "contact number histograms")


# -- convergence -----------------------------------------------------------------------------------
def error_with_uncertainty(ax, wall, error, uncertainty, label: str, **style):
    """Error against wall time on log-log axes, with the reference's uncertainty as bars.

    A point whose error is 0 (the tightest tolerance where the limit was not extrapolated: the
    reference is that point itself) is drawn as an upper limit at its uncertainty, rather than
    dropped by the log axis. Returns the line (for its colour).
    """
    import numpy as np

    w, e = np.asarray(wall, dtype=float), np.asarray(error, dtype=float)
    u = np.broadcast_to(np.asarray(uncertainty, dtype=float), e.shape)
    seen = np.isfinite(w) & (w > 0)
    pos = seen & np.isfinite(e) & (e > 0)
    line, = ax.loglog(w[pos], e[pos], "o-", label=label, **style)
    bars = pos & np.isfinite(u) & (u > 0)
    if bars.any():
        below = np.minimum(u[bars], 0.9 * e[bars])  # a bar reaching 0 leaves the log axis
        ax.errorbar(w[bars], e[bars], yerr=[below, u[bars]], fmt="none", capsize=2, lw=0.8,
                    color=line.get_color())
    zero = seen & (e == 0) & np.isfinite(u) & (u > 0)
    if zero.any():
        ax.errorbar(w[zero], u[zero], yerr=0.5 * u[zero], uplims=True, fmt="v", capsize=2,
                    color=line.get_color(),
                    label=f"{label}: reference itself (0), its uncertainty")
    return line


def plot_convergence(ds):
    """Error against run time: the density's tolerance error against the wall time, one line
    per particle number, with the uncertainty of its reference (the estimated limit of zero
    tolerance; where that is the tightest tolerance itself, its point is drawn at its
    uncertainty), and the standard error over seeds."""
    import numpy as np

    fig, ax = _figure()
    needed = ("density_tolerance_error", "density_reference_uncertainty", "wall_time")
    if not all(v in ds for v in needed):
        _missing(ax, *needed)
        return _finish(fig, ax, ds, "error against run time")
    err = ds["density_tolerance_error"].mean("seed")
    wall = ds["wall_time"].mean("seed")
    unc = ds["density_reference_uncertainty"]
    for ni, n in enumerate(ds["n_particles"].values):
        e = err.isel(n_particles=ni).values
        w = wall.isel(n_particles=ni).values
        u = float(unc.isel(n_particles=ni))
        line = error_with_uncertainty(ax, w, e, u, f"N={int(n)}: tolerance error")
        shown = (e > 0) | ((e == 0) & np.isfinite(u) & (u > 0))
        for tol, wi, ei in zip(ds["tolerance"].values[shown], w[shown],
                               np.where(e > 0, e, u)[shown]):
            ax.annotate(f"{tol:.0e}", (wi, ei), fontsize=6, textcoords="offset points",
                        xytext=(3, 3))
        if "density_standard_error" in ds:
            se = ds["density_standard_error"].isel(n_particles=ni).values
            if np.all(np.isfinite(se)) and np.all(se > 0):
                ax.loglog(w, se, ls=":", color=line.get_color(),
                          label=f"N={int(n)}: standard error over seeds")
    ax.set_xlabel(_label(ds["wall_time"]))
    ax.set_ylabel(_label(ds["density_tolerance_error"]))
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    return _finish(fig, ax, ds, "error against run time")


def plot_convergence_vs_number(ds):
    """Packing density (mean and spread over seeds) and wall time against N (Figure 5.16)."""
    import numpy as np

    fig, ax = _figure()
    if "packing_density" not in ds:
        _missing(ax, "packing_density")
        return _finish(fig, ax, ds, "density against particle number")
    n = ds["n_particles"].values
    for ti, tol in enumerate(ds["tolerance"].values):
        # isel: sel(tolerance=...) would be xarray's own matching tolerance, not the dimension
        y = ds["packing_density"].isel(tolerance=ti).transpose("n_particles", "seed").values
        mean, std = _nanstats(y)
        ax.errorbar(n, mean, yerr=std, fmt="o-", ms=4, capsize=3, label=f"tolerance {tol:.0e}")
    ax.set_xscale("log")
    ax.set_xlabel(_label(ds["n_particles"]))
    ax.set_ylabel(_label(ds["packing_density"]))
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, loc="lower right")
    if "wall_time" in ds:
        ax2 = ax.twinx()
        ax2.loglog(n, ds["wall_time"].isel(tolerance=-1).mean("seed").values, "s--",
                   color="0.4", ms=3)
        ax2.set_ylabel(_label(ds["wall_time"]) + " (tightest tolerance)")
    return _finish(fig, ax, ds, "density against particle number")
