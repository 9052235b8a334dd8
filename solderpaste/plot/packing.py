"""Figures of the packing studies (thesis Figures 5.16-5.21), drawn from Datasets alone.

Each function takes a Dataset and returns a matplotlib Figure. A figure whose variables the
scene did not ask for says so on an empty axis, rather than failing.
"""

from __future__ import annotations

from solderpaste.plot._common import axis_label as _label, not_computed as _missing, place_legend

#: The thesis' packing density of equal spheres, 0.602 (section 5.4.1 A; also the plateau of
#: Figure 5.16 for many particles, section 5.3.4).
THESIS_EQUAL_DENSITY = 0.602
#: The thesis' packing densities against the relative standard deviation of the radii, as
#: ``(relative std, density)``: 0.602 for equal spheres (section 5.4.1 A), and the maximum
#: solid fractions 0.62 and 0.63 that section 6.1.3 B reads off Figure 5.18 for 0.22, 0.30.
THESIS_DENSITY_BY_SPREAD = ((0.0, 0.602), (0.22, 0.62), (0.30, 0.63))
#: The thesis' mean contact number of equal spheres, 6.04 (section 5.4.1 B, Figure 5.19).
THESIS_EQUAL_CONTACT_NUMBER = 6.04
#: Table 5.1 (section 5.4.1): 3000 normal radii, mean 1, standard deviation 0.15 ...
THESIS_TABLE_5_1_SPREAD = 0.15
#: ... its packing density ...
THESIS_TABLE_5_1_DENSITY = 0.6093
#: ... and its particles per contact number, ``{contacts: particles}`` (1306 counted: the
#: particles at the packing's surface are left out, section 5.3.4).
THESIS_TABLE_5_1_CONTACTS = {3: 80, 4: 176, 5: 311, 6: 279, 7: 233, 8: 129, 9: 62, 10: 21,
                             11: 13, 12: 1, 13: 1}
#: A relative spread below this is the rounding noise of equal radii, drawn as 0.
_ZERO_SPREAD = 1e-12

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


def _models(ds) -> list:
    """The Dataset's size-distribution models (``distribution_models``), ``[]`` if unknown."""
    import json

    try:
        models = json.loads(ds.attrs.get("distribution_models", "[]"))
    except (TypeError, ValueError):
        return []
    return models if isinstance(models, list) else []


def _powder_text(ds) -> str:
    """Which packing a single-packing figure shows: the powder and the seed."""
    names = []
    for m in _models(ds):
        if not isinstance(m, dict):
            continue
        name, label = str(m.get("name", "")), str(m.get("label") or m.get("name"))
        par = m.get("parameters") or {}
        if label.startswith(name + "(") and par:  # an automatic label: SI parameters
            label = name + " (" + ", ".join(
                f"{k} {float(v) * 1e6:g} µm" if isinstance(v, (int, float)) and v < 1e-3
                else f"{k} {v}" for k, v in par.items()) + ")"
        names.append(label)
    powder = ", ".join(names) or str(ds.attrs.get("distribution", "powder ?"))
    seed = ds.attrs.get("solderpaste_seed")
    return f"{powder}, seed {seed}" if seed is not None else powder


def _reproduces_table_5_1(ds) -> bool:
    """Whether the packing is Table 5.1's: one normal powder of relative spread 0.15."""
    models = _models(ds)
    if len(models) != 1 or not isinstance(models[0], dict) or models[0].get("name") != "normal":
        return False
    par = models[0].get("parameters", {})
    try:
        spread = float(par["std"]) / float(par["mean"])
    except (KeyError, TypeError, ValueError, ZeroDivisionError):
        return False
    return abs(spread - THESIS_TABLE_5_1_SPREAD) < 0.01


def _length_scale(var) -> tuple[float, str]:
    """``(factor, unit)`` to draw a length variable in: µm for metres, else as it is."""
    units = var.attrs.get("units", "")
    return (1e6, "µm") if units == "m" else (1.0, units or "1")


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
    thesis = (f" (thesis Table 5.1: {THESIS_TABLE_5_1_DENSITY:.4f})"
              if _reproduces_table_5_1(ds) else "")
    return _finish(fig, ax, ds, f"cross-section z = H/2 of {_powder_text(ds)}: "
                   f"{int(cut.sum())} particles cut,\npacking density {rho:.4f}{thesis}")


def plot_contact_histogram(ds):
    """Percentage of particles with each contact number (Figure 5.20); for Table 5.1's packing
    (normal radii of relative spread 0.15) the thesis' percentages as markers."""
    fig, ax = _figure()
    if "contact_frequency" not in ds:
        _missing(ax, "contact_frequency")
        return _finish(fig, ax, ds, "contact numbers")
    freq = ds["contact_frequency"].values.astype(float)
    ax.bar(ds["contacts"].values, 100.0 * freq / max(freq.sum(), 1.0), color="0.5",
           label=f"this packing ({int(freq.sum())} particles)")
    if _reproduces_table_5_1(ds):
        k = list(THESIS_TABLE_5_1_CONTACTS)
        n = list(THESIS_TABLE_5_1_CONTACTS.values())
        ax.plot(k, [100.0 * v / sum(n) for v in n], "D", color="C3", ms=5,
                label=f"thesis (section 5.4.1, Table 5.1, {sum(n)} particles)")
    ax.set_xlabel(_label(ds["contacts"]))
    ax.set_ylabel("particles [%]")
    place_legend(ax)
    z = float(ds["contact_number"]) if "contact_number" in ds else float("nan")
    return _finish(fig, ax, ds, f"contact number histogram, mean {z:.3f}")


def plot_radius_by_contacts(ds):
    """Mean radius of the particles with each contact number (Figure 5.21), each point
    labelled with its particle count; where the Dataset holds the radii and the counts, bars
    of the standard error the powder's spread gives a group of that count (the standard
    deviation of all radii over the square root of the count: the Dataset holds no spread
    within a group, which is no wider than the powder's)."""
    import numpy as np

    fig, ax = _figure()
    if "mean_radius_by_contacts" not in ds:
        _missing(ax, "mean_radius_by_contacts")
        return _finish(fig, ax, ds, "mean radius per contact number")
    var = ds["mean_radius_by_contacts"]
    factor, unit = _length_scale(var)
    k = ds["contacts"].values
    mean = var.values * factor
    counts = (ds["contact_frequency"].values.astype(float) if "contact_frequency" in ds
              else None)
    if counts is not None and "radius" in ds:
        with np.errstate(divide="ignore", invalid="ignore"):
            err = float(np.nanstd(ds["radius"].values)) * factor / np.sqrt(counts)
        err = np.where(counts > 0, err, np.nan)
        ax.errorbar(k, mean, yerr=err, fmt="o-", ms=4, capsize=3,
                    label="mean radius; bars: powder std / sqrt(count)")
    else:
        ax.plot(k, mean, "o-", label="mean radius")
    if counts is not None:
        for ki, mi, ni in zip(k, mean, counts):
            if np.isfinite(mi) and ni > 0:
                ax.annotate(f"n={int(ni)}", (ki, mi), fontsize=6, textcoords="offset points",
                            xytext=(4, -9))
    ax.set_xlabel(_label(ds["contacts"]))
    ax.set_ylabel(f"{var.attrs.get('long_name')} [{unit}]")
    ax.grid(True, alpha=0.3)
    place_legend(ax)
    return _finish(fig, ax, ds, "mean radius against contact number (n: particles)")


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
        ax2.plot(ds["sweep"].values, rho.values, color="C1", lw=1.0,
                 label=f"{rho.attrs.get('long_name', rho.name)} (right axis)")
        ax2.set_ylabel(_label(rho), color="C1")
        handles, labels = ax.get_legend_handles_labels()
        more, names = ax2.get_legend_handles_labels()
        ax2.legend(handles + more, labels + names, fontsize=7, loc="best")
    else:
        ax.legend(fontsize=7, loc="best")
    return _finish(fig, ax, ds, "relaxation history")


def plot_wall_density(ds):
    """Packing density against the distance from the nearest wall, with the core density."""
    fig, ax = _figure()
    if "wall_density" not in ds:
        _missing(ax, "wall_density")
        return _finish(fig, ax, ds, "density near the walls")
    factor, unit = _length_scale(ds["wall_distance"])
    d = ds["wall_distance"].values * factor
    ax.plot(d, ds["wall_density"].values, "o-", ms=3, label="layer density")
    if "core_packing_density" in ds:
        ax.axhline(float(ds["core_packing_density"]), color="k", ls="--", lw=0.8,
                   label="core density")
    if "packing_density" in ds:
        ax.axhline(float(ds["packing_density"]), color="C1", ls=":", lw=0.8,
                   label="box density")
    ax.set_xlabel(f"distance from the nearest wall [{unit}]")
    ax.set_ylabel(f"packing density of the layer [{ds['wall_density'].attrs.get('units', '1')}]")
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
    """(label, x, mean over seeds, std over seeds) per powder and n_particles; ``x`` is the
    relative std of the radii, or without ``radius_relative_std`` the one swept parameter
    itself (e.g. ``std``). Only for Datasets with one of them (:func:`_plot_sweep` refuses
    the others on the axis), so no ``x`` is ever a placeholder."""
    import numpy as np

    out = []
    other = [d for d in var.dims if d not in ("distribution", "seed", "n_particles")]
    has_spread = "radius_relative_std" in ds
    for dist in ds["distribution"].values:
        for n in ds["n_particles"].values:
            sub = var.sel(distribution=dist, n_particles=n)
            spread = ds["radius_relative_std"].sel(distribution=dist, n_particles=n) \
                if has_spread else None
            if other:
                stacked = sub.stack(point=other).transpose("point", "seed")
                if spread is not None:
                    x = spread.stack(point=other).transpose("point", "seed").mean("seed").values
                else:  # the swept parameter itself (e.g. std), labelled so on the axis
                    x = np.asarray(ds[other[0]].values, dtype=float)
                y = stacked.values
            else:
                x = np.array([float(spread.mean())])
                y = sub.values[None, :]
            label = str(dist) + (f", N={int(n)}" if ds.sizes["n_particles"] > 1 else "")
            mean, std = _nanstats(y)
            if spread is not None:  # equal radii: 3e-16 of rounding noise is no spread
                x = np.where(np.abs(x) < _ZERO_SPREAD, 0.0, x)
            keep = np.isfinite(mean) & np.isfinite(x)
            order = np.argsort(x[keep])
            out.append((label, x[keep][order], mean[keep][order], std[keep][order]))
    return out


def _one_point(ax, values) -> None:
    """Say on an empty axis that a sweep figure needs two spreads or more."""
    ax.text(0.5, 0.5, "nothing to draw against the spread: every powder has the relative\n"
            f"standard deviation {', '.join(f'{v:.3g}' for v in values)}; sweep the spread "
            "(two values or more),\nor draw figure 'density-vs-number' or "
            "'contact-histogram' instead", ha="center", va="center", fontsize=8,
            transform=ax.transAxes)
    ax.set_axis_off()


def _plot_sweep(ds, name: str, title: str, thesis, source: str):
    """``name`` against the relative spread of the radii, one line per powder (and particle
    number), with the thesis' values ``thesis`` (``(spread, value)`` pairs) as markers.

    Without ``radius_relative_std`` the x axis is the one swept grid parameter (a std in
    metres, no thesis markers: they are at relative spreads); with no such parameter either
    the figure says what to add. Where every powder has one spread, it says so instead.
    """
    import numpy as np

    fig, ax = _figure()
    other = ([d for d in ds[name].dims if d not in ("distribution", "seed", "n_particles")]
             if name in ds else [])
    spread = "radius_relative_std" in ds
    if name not in ds or not (spread or len(other) == 1):
        _missing(ax, *(v for v in (name, "radius_relative_std") if v not in ds))
        return _finish(fig, ax, ds, title)
    series = _series(ds, ds[name])
    spreads = np.unique(np.concatenate([x for _, x, _, _ in series] or [np.zeros(0)]))
    if spreads.size < 2:
        _one_point(ax, spreads)
        return _finish(fig, ax, ds, title)
    for label, x, mean, std in series:
        ax.errorbar(x, mean, yerr=std, fmt="o-", ms=4, capsize=3, label=label)
    if spread:
        tx, ty = zip(*thesis)
        ax.plot(tx, ty, "D", color="k", mfc="none", ms=7, mew=1.2, label=f"thesis ({source})")
        ax.set_xlabel("relative standard deviation of the radii [1]")
    else:
        ax.set_xlabel(_label(ds[other[0]]) + " (add radius_relative_std for the spread and "
                      "the thesis' values)")
    ax.set_ylabel(_label(ds[name]))
    ax.grid(True, alpha=0.3)
    place_legend(ax)
    seeds = ds.sizes.get("seed", 1)
    return _finish(fig, ax, ds, title + (f" (mean and spread over {seeds} seeds)" if seeds > 1
                                         else " (1 seed: no spread)"))


def plot_sweep_density(ds):
    """Packing density against the spread of the radii (Figure 5.18), the thesis' values
    (:data:`THESIS_DENSITY_BY_SPREAD`) as markers; refused on the axis where every powder
    has one spread."""
    return _plot_sweep(ds, "packing_density", "packing density against size dispersion",
                       THESIS_DENSITY_BY_SPREAD, "section 5.4.1 A, 6.1.3 B")


def plot_sweep_contact_number(ds):
    """Mean contact number against the spread of the radii (Figure 5.19), the thesis' 6.04
    of equal spheres as a marker; refused on the axis where every powder has one spread."""
    return _plot_sweep(ds, "contact_number", "contact number against size dispersion",
                       ((0.0, THESIS_EQUAL_CONTACT_NUMBER),), "section 5.4.1 B")


def plot_density_vs_number(ds):
    """Packing density against the particle number (Figure 5.16), one line per powder and
    per value of every other grid dimension (a swept spread), the thesis' equal-sphere
    density (:data:`THESIS_EQUAL_DENSITY`, the plateau of Figure 5.16) as a line. A series
    with no finite value (a value a powder does not take) is left out."""
    import itertools

    import numpy as np

    fig, ax = _figure()
    if "packing_density" not in ds:
        _missing(ax, "packing_density")
        return _finish(fig, ax, ds, "packing density against particle number")
    var = ds["packing_density"]
    other = [d for d in var.dims if d not in ("distribution", "seed", "n_particles")]
    n = ds["n_particles"].values
    for dist in ds["distribution"].values:
        for point in itertools.product(*(range(var.sizes[d]) for d in other)):
            sub = var.sel(distribution=dist).isel(dict(zip(other, point)))
            mean, std = _nanstats(sub.transpose("n_particles", "seed").values)
            if not np.isfinite(mean).any():
                continue
            parts = [str(dist)]
            for d, i in zip(other, point):
                if var.sizes[d] > 1:
                    factor, unit = _length_scale(ds[d])
                    parts.append(f"{d} = {float(ds[d].values[i]) * factor:g} {unit}")
            ax.errorbar(n, mean, yerr=std, fmt="o-", ms=4, capsize=3, label=", ".join(parts))
    ax.axhline(THESIS_EQUAL_DENSITY, color="k", ls="--", lw=0.8,
               label=f"thesis equal spheres {THESIS_EQUAL_DENSITY} (section 5.4.1 A)")
    ax.set_xscale("log")
    ax.set_xlabel(_label(ds["n_particles"]))
    ax.set_ylabel(_label(var))
    ax.grid(True, which="both", alpha=0.3)
    place_legend(ax)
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
