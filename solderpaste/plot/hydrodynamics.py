"""Figures of the hydrodynamics studies (thesis Figures 6.12-6.14, (3.6), (4.1), and the
accuracy of the lubrication asymptotes). Each takes the study's Dataset only."""

from __future__ import annotations

from solderpaste.plot._common import (axis_label as _label, not_computed as _missing,
                                      not_shown as _not_shown_note)

__all__ = ["plot_force_balance", "plot_force_ratio", "plot_lubrication_accuracy",
           "plot_pair_forces", "plot_resistance_work_precision", "plot_three_particle",
           "plot_wall_resistance"]

_STYLES = ("-", "--", ":", "-.")

#: The force ratios the thesis reads off its Figure 6.14 (epsilon = 0.15), each
#: (alpha, f_par, f_perp): "if alpha equals 0.9 ... f_par is about 0.88 and f_perp is about
#: 0.92, and if alpha equals 0.8, then f_par is about 0.64 and f_perp is about 0.74"
#: (thesis section 6.2.2 B, the text below Figure 6.14).
THESIS_FIGURE_6_14 = {"gap_ratio": 0.15, "section": "6.2.2 B",
                      "points": ((0.9, 0.88, 0.92), (0.8, 0.64, 0.74))}

#: The legend entry of the parts of a curve outside its model's declared range.
_BEYOND = "beyond the declared range (dotted)"


def _in_range(ds, at, shape, direction=None):
    """``within_declared_range`` at ``at`` as booleans (all True where the Dataset lacks it).

    With ``direction`` ("parallel", "normal"), that direction's own flag
    ``within_declared_range_<direction>``; a Dataset without it (an archive written before
    the flag was per direction) falls back to the combined flag.
    """
    import numpy as np

    name = f"within_declared_range_{direction}"
    if direction is None or name not in ds:
        name = "within_declared_range"
    if name not in ds:
        return np.ones(shape, dtype=bool)
    return np.asarray(ds[name].sel(at).values, dtype=bool).reshape(shape)


def _split_plot(ax, x, y, inside, style, **kw):
    """Plot ``y`` against ``x``: solid style where ``inside``, dotted and faded outside (the
    dotted part joins its solid neighbour). Returns whether any point was outside."""
    import numpy as np

    y = np.asarray(y, dtype=float)
    ax.plot(x, np.where(inside, y, np.nan), style, **kw)
    if inside.all():
        return False
    outside = ~inside  # widened by a point each side, so the dotted part joins the solid one
    outside[1:] |= ~inside[:-1]
    outside[:-1] |= ~inside[1:]
    kw = {k: v for k, v in kw.items() if k not in ("label", "alpha")}
    ax.plot(x, np.where(outside, y, np.nan), ":", alpha=0.6, **kw)
    return True


def _finish(fig, ax, ds, legend_size=7):
    ax.grid(True, which="both", alpha=0.3)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=legend_size)
    fig.suptitle(ds.attrs.get("title", ""), fontsize=10)
    fig.tight_layout()
    return fig


def plot_lubrication_accuracy(ds):
    """|Relative error| of each asymptote against the scaled gap (log-log), squeeze and shear
    side by side; one colour per model, one line style per size ratio (the first, middle and
    last). Dotted grey: 1 %.

    The grey band is the accuracy of the exact reference (``exact_relative_error_estimate``,
    its largest over the size ratios drawn): an error inside it is below what the reference
    resolves and is drawn grey. Parts of a curve outside its model's declared range
    (``within_declared_range`` 0) are dotted; a model whose errors equal another's to 1e-12
    shares that model's legend entry; a note counts the points not shown (NaN or 0).
    """
    import matplotlib.pyplot as plt
    import numpy as np
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.6), sharey=True)
    lams = ds["size_ratio"].values
    pick = sorted({0, len(lams) // 2, len(lams) - 1})
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    gap = ds["gap"].values
    band = None
    if "exact_relative_error_estimate" in ds:
        band = np.nanmax(np.abs(ds["exact_relative_error_estimate"].isel(
            size_ratio=pick).values), axis=1)
    notes, beyond = {}, False
    for ax, which in zip(axes, ("squeeze", "shear")):
        if f"{which}_relative_error" not in ds:
            _missing(ax, f"{which}_relative_error")
            continue
        var = ds[f"{which}_relative_error"]
        ax.set_xscale("log")
        ax.set_yscale("log")
        if band is not None:
            ax.fill_between(gap, np.full_like(band, 1e-300), band, color="0.85", lw=0,
                            zorder=0)
        hidden, drawn = 0, []
        for m, model in enumerate(ds["model"].values):
            err_m = np.abs(var.sel(model=model).values)
            same = next((k for k, e in drawn if np.allclose(e, err_m, rtol=1e-12, atol=0,
                                                            equal_nan=True)), None)
            drawn.append((m, err_m))
            # a curve equal to an earlier model's is drawn wide and faint beneath it
            wide = {} if same is None else {"lw": 4.0, "alpha": 0.35, "zorder": 1}
            if same is not None:
                notes.setdefault(m, []).append(f"{which} = {ds['model'].values[same]}")
            colour = colours[m % len(colours)]
            for s, li in enumerate(pick):
                err = err_m[:, li]
                shown = np.isfinite(err) & (err > 0)
                hidden += int((~shown).sum())
                y = np.where(shown, err, np.nan)
                inside = _in_range(ds, {"model": model}, err_m.shape)[:, li]
                resolved = y if band is None else np.where(y >= band, y, np.nan)
                beyond |= _split_plot(ax, gap, resolved, inside, _STYLES[s % len(_STYLES)],
                                      color=colour, **wide)
                if band is not None:  # below the reference's accuracy: grey
                    below = np.where(y < band, y, np.nan)
                    ax.plot(gap, below, _STYLES[s % len(_STYLES)], color="0.6", lw=1)
        ax.axhline(0.01, color="grey", ls=":", lw=0.8)
        _not_shown_note(ax, hidden)
        ax.set_xlabel(_label(ds["gap"]))
        ax.set_ylabel(f"|{_label(var)}|")
        ax.set_title(f"{which} ({'X11A' if which == 'squeeze' else 'Y11A'})", fontsize=9)
        ax.grid(True, which="both", alpha=0.3)
    entries = [(Line2D([], [], color=colours[m % len(colours)]),
                f"{model}" + (f" ({'; '.join(notes[m])}: wide line)" if m in notes else ""))
               for m, model in enumerate(ds["model"].values)]
    entries += [(Line2D([], [], color="k", ls=_STYLES[s % len(_STYLES)]),
                 f"size ratio {lams[li]:g}") for s, li in enumerate(pick)]
    if band is not None:
        entries.append((Patch(color="0.85"), "reference accuracy (errors below it grey)"))
    if beyond:
        entries.append((Line2D([], [], color="k", ls=":", alpha=0.6), _BEYOND))
    axes[1].legend(*zip(*entries), fontsize=6, loc="center left", bbox_to_anchor=(1.02, 0.5))
    errors = np.abs(np.concatenate([np.ravel(ds[f"{w}_relative_error"].values)
                                    for w in ("squeeze", "shear") if f"{w}_relative_error" in ds]))
    errors = errors[np.isfinite(errors) & (errors > 0)]
    if errors.size:  # the axis is the errors'; the band is cut to it
        axes[0].set_ylim(bottom=errors.min() / 3.0, top=errors.max() * 3.0)
    fig.suptitle(ds.attrs.get("title", ""), fontsize=10)
    fig.tight_layout()
    return fig


def plot_resistance_work_precision(ds):
    """Work and precision against the number of terms of the series, one line per function
    and size ratio. Left (log-log): the largest relative error (solid, filled) and its
    convergence estimate (``max_error_estimate``, dotted, open); grey dash-dotted: the
    reference's own estimate (``reference_error_estimate``, largest over the size ratios)
    per function. Right: the wall time, whose sub-millisecond values are close to the
    timer's resolution (drawn against the error they zig-zag)."""
    import matplotlib.pyplot as plt

    fig, (ax, right) = plt.subplots(1, 2, figsize=(11, 4.6), sharex=True)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    terms = ds["terms"].values
    c = 0
    for f, function in enumerate(ds["function"].values):
        for lam in ds["size_ratio"].values:
            sub = ds.sel(function=function, size_ratio=lam)
            colour = colours[c % len(colours)]
            c += 1
            style = "o" + _STYLES[f % len(_STYLES)]
            ax.loglog(terms, sub["max_relative_error"].values, style, ms=3, color=colour,
                      label=f"{function}, size ratio {lam:g}")
            if "max_error_estimate" in ds:
                ax.loglog(terms, sub["max_error_estimate"].values, ":", marker="o", ms=3,
                          fillstyle="none", color=colour, lw=0.8)
            right.loglog(terms, sub["wall_time"].values, style, ms=3, color=colour)
        if "reference_error_estimate" in ds:
            ax.axhline(float(ds["reference_error_estimate"].sel(function=function).max()),
                       color="0.5", ls=_STYLES[f % len(_STYLES)], lw=0.8)
    if "max_error_estimate" in ds:
        ax.plot([], [], "k:", marker="o", ms=3, fillstyle="none", lw=0.8,
                label="convergence estimate (dotted, open)")
    if "reference_error_estimate" in ds:
        ax.plot([], [], color="0.5", lw=0.8,
                label=f"reference estimate ({ds.attrs.get('reference_terms', '?')} terms; "
                      "grey, the function's style)")
    for a in (ax, right):
        a.set_xlabel(_label(ds["terms"]))
        a.grid(True, which="both", alpha=0.3)
        a.set_xticks(terms, [str(t) for t in terms])
        a.xaxis.set_minor_formatter(plt.NullFormatter())
    ax.set_ylabel(_label(ds["max_relative_error"]))
    right.set_ylabel(_label(ds["wall_time"]))
    right.set_title("wall time (sub-millisecond: near the timer's resolution)", fontsize=9)
    ax.set_title("error and its estimates", fontsize=9)
    fig.legend(*ax.get_legend_handles_labels(), fontsize=6, loc="center left",
               bbox_to_anchor=(1.0, 0.5))
    fig.suptitle(ds.attrs.get("title", ""), fontsize=10)
    fig.tight_layout()
    return fig


def _ratios(ds):
    """f_par, f_perp from the Dataset, or from its forces when only those were asked for."""
    if "force_ratio_along" in ds and "force_ratio_across" in ds:
        return ds["force_ratio_along"], ds["force_ratio_across"]
    return (ds["force_along_unequal"] / ds["force_along_equal"],
            ds["force_across_unequal"] / ds["force_across_equal"])


def plot_force_ratio(ds):
    """Figure 6.14: the force ratios f_par and f_perp against the size ratio alpha, one line
    style per ratio, one colour per model (and gap ratio); markers on the points where alpha
    has few values. Where the Dataset holds the thesis' gap ratio (0.15), the values the
    thesis reads off its figure (:data:`THESIS_FIGURE_6_14`) are drawn as black markers."""
    import matplotlib.pyplot as plt
    import numpy as np

    along, across = _ratios(ds)
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    c = 0
    gaps = list(ds["gap_ratio"].values)
    if len(gaps) > 3:  # a fine epsilon grid (Figures 6.12, 6.13's scene): three of them here
        gaps = [gaps[0], gaps[len(gaps) // 2], gaps[-1]]
    alpha = ds["size_ratio"].values
    marker = "o" if alpha.size <= 8 else ""
    for model in ds["model"].values:
        for eps in gaps:
            at = {"model": model, "gap_ratio": eps}
            tag = f"{model}, epsilon = {eps:g}"
            ax.plot(alpha, along.sel(at).values, "-" + marker, ms=4,
                    color=colours[c % len(colours)], label=f"f_par, {tag}")
            ax.plot(alpha, across.sel(at).values, "--" + marker, ms=4, fillstyle="none",
                    color=colours[c % len(colours)], label=f"f_perp, {tag}")
            c += 1
    thesis = THESIS_FIGURE_6_14
    if any(np.isclose(e, thesis["gap_ratio"]) for e in gaps):
        a, f_par, f_perp = np.array(thesis["points"]).T
        where = f"thesis (section {thesis['section']}, epsilon = {thesis['gap_ratio']:g})"
        ax.plot(a, f_par, "kD", ms=7, label=f"f_par, {where}", zorder=5)
        ax.plot(a, f_perp, "ks", ms=7, fillstyle="none", mew=1.5, label=f"f_perp, {where}",
                zorder=5)
    ax.set_xlabel(_label(ds["size_ratio"]))
    ax.set_ylabel("force ratio [1]")
    return _finish(fig, ax, ds)


def plot_pair_forces(ds):
    """Figures 6.12 and 6.13: the dimensionless forces along and across the line of centres
    against the gap ratio, equal pair (solid) and unequal pair (dashed, per alpha). A Dataset
    with the ratios only draws the ratios against the gap ratio instead."""
    import matplotlib.pyplot as plt

    if not all(name in ds for name in ("force_along_equal", "force_along_unequal",
                                       "force_across_equal", "force_across_unequal")):
        return _plot_ratios_against_gap(ds)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.6))
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    eps = ds["gap_ratio"].values
    alphas = [a for a in ds["size_ratio"].values if a != 1.0]
    if len(alphas) > 3:  # a fine alpha grid (Figure 6.14's scene): three of them suffice here
        alphas = [alphas[0], alphas[len(alphas) // 2], alphas[-1]]
    marker = "-o" if eps.size == 1 else "-"
    for ax, kind in zip(axes, ("along", "across")):
        for m, model in enumerate(ds["model"].values):
            colour = colours[m % len(colours)]
            equal = ds[f"force_{kind}_equal"].sel(model=model).isel(size_ratio=0)
            ax.plot(eps, equal.values, marker, color=colour, label=f"{model}, equal")
            for a, alpha in enumerate(alphas):
                unequal = ds[f"force_{kind}_unequal"].sel(model=model, size_ratio=alpha)
                ax.plot(eps, unequal.values, _STYLES[1 + a % 3] + ("o" if eps.size == 1 else ""),
                        color=colour, label=f"{model}, alpha = {alpha:g}")
        ax.set_yscale("log")
        ax.set_title("Figure 6.12: along the line of centres" if kind == "along" else
                     "Figure 6.13: across the line of centres", fontsize=9)
        ax.set_xlabel(_label(ds["gap_ratio"]))
        ax.set_ylabel(f"F_{'par' if kind == 'along' else 'perp'}/(pi eta u r) [1]")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=6)
    fig.suptitle(ds.attrs.get("title", ""), fontsize=10)
    fig.tight_layout()
    return fig


def _plot_ratios_against_gap(ds):
    """The ratios against the gap ratio, one colour per alpha, one marker per model; with a
    single gap ratio there is no curve against it: the ratios are drawn against alpha at that
    gap, and the title says so."""
    import matplotlib.pyplot as plt

    if ds.sizes["gap_ratio"] == 1:
        fig = plot_force_ratio(ds)
        eps = float(ds["gap_ratio"].values[0])
        fig.axes[0].set_title(f"one gap ratio only (epsilon = {eps:g}): the ratios against "
                              "alpha, not against epsilon", fontsize=8)
        return fig
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    alphas = [a for a in ds["size_ratio"].values if a != 1.0]
    if len(alphas) > 3:
        alphas = [alphas[0], alphas[len(alphas) // 2], alphas[-1]]
    markers = ("", "o", "s", "^")
    for m, model in enumerate(ds["model"].values):
        for k, alpha in enumerate(alphas):
            at = {"model": model, "size_ratio": alpha}
            style = dict(color=colours[k % len(colours)], marker=markers[m % len(markers)],
                         ms=3, markevery=max(1, ds.sizes["gap_ratio"] // 8))
            ax.plot(ds["gap_ratio"].values, ds["force_ratio_along"].sel(at).values, "-",
                    label=f"f_par, {model}, alpha = {alpha:g}", **style)
            ax.plot(ds["gap_ratio"].values, ds["force_ratio_across"].sel(at).values, "--",
                    label=f"f_perp, {model}, alpha = {alpha:g}", **style)
    ax.set_xlabel(_label(ds["gap_ratio"]))
    ax.set_ylabel("force ratio [1]")
    return _finish(fig, ax, ds, legend_size=6)


def plot_wall_resistance(ds):
    """Parallel (solid) and normal (dashed) resistance of a wall on a sphere against the gap
    ratio (log-log), one colour per model. Parts outside the declared range of that direction
    (``within_declared_range_parallel`` or ``_normal`` 0; the combined
    ``within_declared_range`` for archives without them) are dotted and faded, and a (3.7)
    ratio computed beyond the parallel range says so; a curve equal to an earlier model's is
    drawn wide and faint beneath it and its legend entry says which; a note counts the values
    <= 0 (not on a log axis)."""
    import matplotlib.pyplot as plt
    import numpy as np

    fig, ax = plt.subplots(figsize=(9.6, 4.8))
    ax.set_xscale("log")
    ax.set_yscale("log")
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    eps = ds["gap_ratio"].values
    layer = ds.attrs.get("reference_gap_ratio")
    drawn, beyond, hidden = {}, False, []
    for m, model in enumerate(ds["model"].values):
        colour = colours[m % len(colours)]
        for name, style, kind in (("parallel_resistance", "-", "parallel"),
                                  ("normal_resistance", "--", "normal")):
            if name not in ds:
                continue
            inside = _in_range(ds, {"model": model}, eps.shape, kind)
            values = np.asarray(ds[name].sel(model=model).values, dtype=float)
            label = f"{kind}, {model}"
            if kind == "parallel" and "squeegee_resistance_ratio" in ds:
                value = float(ds["squeegee_resistance_ratio"].sel(model=model))
                outside = layer is not None and not inside[np.argmin(np.abs(eps - layer))]
                label += f" ((3.7) ratio {value:.3f}" + (", beyond the declared range)"
                                                          if outside else ")")
            same = next((other for other, v in drawn.get(kind, [])
                         if np.allclose(v, values, rtol=1e-12, equal_nan=True)), None)
            drawn.setdefault(kind, []).append((model, values))
            wide = {}
            if same is not None:
                wide = {"lw": 4.0, "alpha": 0.35, "zorder": 1}
                label += f" (= {same}: wide line)"
            bad = ~(values > 0)
            if bad.any():
                hidden.append(f"{kind}, {model}: {int(bad.sum())} value(s) <= 0 from "
                              f"gap ratio {eps[bad].min():.3g}")
            beyond |= _split_plot(ax, eps, np.where(bad, np.nan, values), inside, style,
                                  color=colour, label=label, **wide)
    if beyond:
        ax.plot([], [], ":", color="k", alpha=0.6, label=_BEYOND)
    if hidden:
        ax.text(0.01, 0.01, "not shown (log axis): " + "; ".join(hidden),
                transform=ax.transAxes, fontsize=6, va="bottom", color="0.3", wrap=True)
    ax.set_xlabel(_label(ds["gap_ratio"]))
    ax.set_ylabel("resistance F/(6 pi eta a V) [1]")
    _finish(fig, ax, ds)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0))
    fig.tight_layout()
    return fig


def plot_force_balance(ds):
    """The forces on a particle against the gap ratio (log-log): lubrication along and
    across, the double-layer repulsion, Stokes' drag; the negligible and crossover gaps."""
    import matplotlib.pyplot as plt
    import numpy as np

    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    eps = ds["gap_ratio"].values
    top = 0.0
    for name, style in (("lubrication_force_along", "-"), ("lubrication_force_across", "--"),
                        ("electrostatic_force", "-.")):
        if name in ds:
            values = ds[name].values
            top = max(top, float(np.nanmax(values)))
            ax.loglog(eps, np.where(values > 0, values, np.nan), style,
                      label=ds[name].attrs["long_name"])
    if "stokes_drag" in ds:
        ax.axhline(float(ds["stokes_drag"]), color="grey", lw=0.8, label="Stokes drag (6.20)")
    radius = ds.attrs.get("radius")
    for name, style in (("negligible_gap", ":"), ("crossover_gap", "-")):
        if name in ds and radius and float(ds[name]) > 0:
            ax.axvline(float(ds[name]) / radius, color="k", ls=style, lw=0.7,
                       label=ds[name].attrs["long_name"])
    if top > 0:  # the repulsion dies exponentially; six decades below the largest force suffice
        ax.set_ylim(bottom=top * 1e-6, top=top * 3)
    ax.set_xlabel(_label(ds["gap_ratio"]))
    ax.set_ylabel("force [N]")
    return _finish(fig, ax, ds, legend_size=6)


def plot_three_particle(ds):
    """(4.1): force on the middle particle over its evenly spaced value, against the offset,
    one line per mean gap."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    var = ds["force_over_even"] if "force_over_even" in ds else ds["force"]
    for h in ds["mean_gap_ratio"].values:
        ax.plot(ds["offset_ratio"].values, var.sel(mean_gap_ratio=h).values,
                label=f"h/r = {h:g}")
    ax.set_xlabel(_label(ds["offset_ratio"]))
    ax.set_ylabel(_label(var))
    return _finish(fig, ax, ds)
