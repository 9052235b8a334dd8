"""Figures of the squeegee studies (thesis Figures 3.2–3.4, 3.12–3.16, 4.20), drawn from the
Dataset alone."""

from __future__ import annotations

from solderpaste.plot._common import (axis_label as _label, label_sparse_log, log_floor,
                                      not_computed as _missing, place_legend, plain_log_ticks)

import itertools

__all__ = ["plot_event_accuracy", "plot_levelling_condition", "plot_levelling_counts",
           "plot_paste_roll_forces", "plot_process_window", "plot_stroke_displacement",
           "plot_stroke_velocity"]

#: The settings of the thesis' photographs of the vibrating squeegee, ``(frequency [Hz],
#: amplitude [m], figure)``: Figures 4.11-4.19 (section 4.2.3; docs/squeegee.rst lists how
#: each is classified).
THESIS_PHOTOGRAPHED_SETTINGS = (
    (50.0, 0.35e-3, "4.11"), (80.0, 0.31e-3, "4.12"), (100.0, 0.21e-3, "4.13"),
    (100.0, 0.26e-3, "4.14"), (120.0, 0.30e-3, "4.15"), (150.0, 0.23e-3, "4.16"),
    (200.0, 0.15e-3, "4.17"), (150.0, 0.38e-3, "4.18"), (200.0, 0.24e-3, "4.19"))
#: The thesis' liquid-rich-layer case (section 3.1.3): gaps of 0.3 r with vibration against
#: 0.2 r without make the blade's resistance "about 20 % smaller" by (3.7), i.e. a ratio 0.8.
THESIS_LAYER_GAP_RATIO = 0.3
THESIS_LAYER_RESISTANCE_RATIO = 0.8

#: Engineering units for axes: (factor, label) by SI unit.
_ENGINEERING = {"m": (1e3, "mm"), "m/s": (1e3, "mm/s"), "s": (1e3, "ms")}


def _scaled(var):
    factor, units = _ENGINEERING.get(var.attrs.get("units", ""), (1.0, None))
    return factor, units


def _combos(ds, var, skip):
    """Every combination of the variable's other dimensions: (index dict, label)."""
    other = [d for d in var.dims if d not in skip]
    for combo in itertools.product(*[range(ds.sizes[d]) for d in other]):
        sel = dict(zip(other, combo))
        label = ", ".join(_coord_text(ds, d, i) for d, i in sel.items())
        yield sel, label


def _coord_text(ds, dim: str, i: int) -> str:
    coord = ds[dim]
    value = float(coord.values[i])
    factor, units = _scaled(coord)
    units = units or coord.attrs.get("units", "")
    return f"{dim} = {value * factor:g} {units}".strip()


def _series_figure(ds, tip: str, paste: str, title_extra: str):
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.0, 4.6))
    t = ds["elapsed_time"]
    tf, tu = _scaled(t)
    main = ds[tip] if tip in ds else ds[paste]
    yf, yu = _scaled(main)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for k, (sel, label) in enumerate(_combos(ds, main, ("elapsed_time",))):
        colour = colours[k % len(colours)]
        if tip in ds:
            ax.plot(t.values * tf, ds[tip].isel(sel).values * yf, color=colour,
                    label=f"tip{', ' + label if label else ''}")
        if paste in ds:
            ax.plot(t.values * tf, ds[paste].isel(sel).values * yf, color=colour,
                    linestyle="--", linewidth=1.2,
                    label=f"paste roll{', ' + label if label else ''}")
    if tip == "displacement" and "reference_position" in ds.coords:
        positions = ds["reference_position"].values
        for i, x in enumerate(positions):
            ax.axhline(x * yf, color="0.5", linewidth=0.8, linestyle=":",
                       label=("reference positions " + ", ".join(
                           f"{v * yf:g}" for v in positions) + f" {yu or ''}".rstrip())
                       if i == 0 else None)
    if tip == "velocity":
        ax.axhline(0.0, color="0.3", linewidth=0.6)
    ax.set_xlabel(_label(t, tu))
    if tip in ds and paste in ds:  # one axis for the tip and the paste roll
        ax.set_ylabel(f"{tip.replace('_', ' ')} [{yu or main.attrs.get('units', '')}]")
    else:
        ax.set_ylabel(_label(main, yu))
    ax.set_title((ds.attrs.get("title", "") + title_extra).strip(), fontsize=10)
    ax.grid(True, alpha=0.3)
    place_legend(ax, most_inside=0)  # periodic curves leave no corner free ("best" covers)
    fig.tight_layout()
    return fig


def plot_stroke_displacement(ds):
    """Tip (solid) and paste-roll (dashed) displacement against time, one colour per swept
    setting, with the reference positions as dotted lines (Figures 3.3, 3.4, 3.12, 3.13)."""
    return _series_figure(ds, "displacement", "paste_displacement", "")


def plot_stroke_velocity(ds):
    """Tip (solid) and paste-roll (dashed) velocity against time (Figures 3.2, 3.4)."""
    return _series_figure(ds, "velocity", "paste_velocity", "")


def plot_levelling_counts(ds):
    """Forward and backward levellings against position in the aperture, one panel per swept
    setting (Figures 3.14, 3.15)."""
    import matplotlib.pyplot as plt

    key = next(k for k in ("forward_count", "backward_count", "levelling_count") if k in ds)
    var = ds[key]
    combos = list(_combos(ds, var, ("position",)))
    fig, axes = plt.subplots(len(combos), 1, figsize=(7.0, 1.0 + 1.9 * len(combos)),
                             sharex=True, squeeze=False)
    x = ds["position"]
    xf, xu = _scaled(x)
    for ax, (sel, label) in zip(axes[:, 0], combos):
        if "forward_count" in ds:
            ax.step(x.values * xf, ds["forward_count"].isel(sel).values, where="mid",
                    label="forward")
        if "backward_count" in ds:
            ax.step(x.values * xf, ds["backward_count"].isel(sel).values, where="mid",
                    label="backward")
        if "levelling_count" in ds:
            ax.step(x.values * xf, ds["levelling_count"].isel(sel).values, where="mid",
                    color="0.3", linewidth=0.8, label="total")
        ax.set_ylabel("levellings [1]")
        ax.set_title(label, fontsize=8)
        ax.yaxis.set_major_locator(plt.MaxNLocator(integer=True))
        ax.grid(True, alpha=0.3)
    place_legend(axes[0, 0])
    axes[-1, 0].set_xlabel(_label(x, xu))
    fig.suptitle(ds.attrs.get("title", ""), fontsize=10)
    fig.tight_layout()
    return fig


def plot_levelling_condition(ds):
    """Backward strokes per position — exact mean, the thesis' estimate from (3.24), and the
    counted fewest and most — against each sweep point (Figure 3.16, condition (3.24))."""
    import matplotlib.pyplot as plt

    keys = [k for k in ("strokes_per_position_exact", "strokes_per_position_thesis",
                        "fewest_backward_count", "most_backward_count", "mean_backward_count")
            if k in ds]
    fig, ax = plt.subplots(figsize=(6.6, 4.4))
    ref = ds[keys[0]] if keys else None
    dims = list(ref.dims) if ref is not None else []
    if dims:
        xdim = dims[-1]
        xcoord = ds[xdim]
        xf, xu = _scaled(xcoord)
        xs = xcoord.values * xf
        colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
        styles = dict(zip(keys, ("-", "--", "v:", "^:", "o")))
        for k, (sel, label) in enumerate(_combos(ds, ref, (xdim,))):
            colour = colours[k % len(colours)]
            for key in keys:  # colour: the setting; line style: the quantity
                ax.plot(xs, ds[key].isel(sel).values, styles[key], color=colour, markersize=4,
                        label=ds[key].attrs["long_name"] if k == 0 else None)
            if label:
                ax.plot([], [], color=colour, linewidth=6, alpha=0.5, label=label)
        ax.set_xlabel(_label(xcoord, xu))
    else:
        for i, key in enumerate(keys):
            ax.bar(i, float(ds[key].values), label=ds[key].attrs["long_name"])
        ax.set_xticks([])
    ax.set_ylabel("backward strokes per position [1]")
    ax.set_title(ds.attrs.get("title", ""), fontsize=10)
    ax.grid(True, alpha=0.3)
    place_legend(ax)
    fig.tight_layout()
    return fig


def plot_process_window(ds):
    """The window's classes over frequency and amplitude (log axes), with iso-lines of the
    acceleration modulus and of ``A omega / V0`` and the thesis' corners (Figure 4.20)."""
    import matplotlib.pyplot as plt
    import numpy as np
    from matplotlib.colors import ListedColormap

    cls = ds["window_class"]
    if "speed" in cls.dims:
        cls = cls.isel(speed=0)
    f = ds["frequency"].values
    a = ds["amplitude"].values * 1e3
    fig, ax = plt.subplots(figsize=(6.8, 5.2))
    cmap = ListedColormap(["#c6dbef", "#74c476", "#fc9272"])
    ax.pcolormesh(f, a, cls.values.T, cmap=cmap, vmin=-0.5, vmax=2.5, shading="nearest")
    if "acceleration_modulus" in ds:
        acc = ds["acceleration_modulus"].values.T
        levels = sorted({10.0, 30.0, 100.0, 300.0, 1000.0,
                         round(float(ds.attrs.get("minimum_acceleration_modulus", 93.5)), 1),
                         round(float(ds.attrs.get("maximum_acceleration_modulus", 158)), 1)})
        lines = ax.contour(f, a, acc, levels=levels, colors="k", linewidths=0.7)
        ax.clabel(lines, fmt=lambda v: f"{v:g} m/s²", fontsize=6)
    if "vibration_speed_ratio" in ds:
        ratio = ds["vibration_speed_ratio"]
        if "speed" in ratio.dims:
            ratio = ratio.isel(speed=0)
        lines = ax.contour(f, a, ratio.values.T, levels=[1.0, 2.0, 5.0, 10.0, 20.0],
                           colors="0.35", linewidths=0.7, linestyles="--")
        ax.clabel(lines, fmt=lambda v: f"Aω/V₀ = {v:g}", fontsize=6)
    handles = [plt.Rectangle((0, 0), 1, 1, color=c) for c in cmap.colors]
    names = ["too weak", "suitable", "too strong"]
    corners_f = np.atleast_1d(ds.attrs.get("window_corner_frequency", []))
    corners_a = np.atleast_1d(ds.attrs.get("window_corner_amplitude", [])) * 1e3
    if corners_f.size:
        (star,) = ax.plot(corners_f, corners_a, "k*", markersize=9)
        handles.append(star)
        names.append("thesis' corners (4.2.3 A)")
    pf, pa, pn = zip(*THESIS_PHOTOGRAPHED_SETTINGS)
    inside = [(fi, ai * 1e3, n) for fi, ai, n in zip(pf, pa, pn)
              if f.min() <= fi <= f.max() and a.min() <= ai * 1e3 <= a.max()]
    if inside:
        (photo,) = ax.plot([p[0] for p in inside], [p[1] for p in inside], "o", color="k",
                           mfc="w", markersize=6, mew=1.2)
        for fi, ai, n in inside:
            ax.annotate(n, (fi, ai), fontsize=6, textcoords="offset points", xytext=(4, 3))
        handles.append(photo)
        names.append("thesis' photographs (section 4.2.3,\nFigures 4.11-4.19)")
    place_legend(ax, handles, names, most_inside=0)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlim(f.min(), f.max())
    ax.set_ylim(a.min(), a.max())
    for axis in (ax.xaxis, ax.yaxis):
        plain_log_ticks(axis)
        label_sparse_log(axis)
    ax.set_xlabel(_label(ds["frequency"]))
    ax.set_ylabel(_label(ds["amplitude"], "mm"))
    speed = ds.attrs.get("speed")
    extra = f" at V0 = {float(speed) * 1e3:g} mm/s" if speed is not None else ""
    ax.set_title(ds.attrs.get("title", "") + extra + "\n" + ds.attrs.get("window_note", ""),
                 fontsize=8)
    fig.tight_layout()
    return fig


#: The errors of the sampled analysis, one panel each, in this order.
_EVENT_ERRORS = ("count_error", "separation_count_error", "separation_time_error",
                 "contact_time_error")




def plot_event_accuracy(ds):
    """Error of the sampled stroke analysis against its wall time (log-log), one panel per
    error, the exact analysis' wall time as a vertical line.

    An error of exactly 0 has no place on a log axis: it is drawn at the axis floor (a decade
    below the panel's smallest positive error) as an open downward triangle, and the legend
    says so; a panel whose errors are all 0 has a linear axis with the zeros at 0. NaN (an
    error that is not defined) is left out.
    """
    import matplotlib.pyplot as plt
    import numpy as np
    from matplotlib.ticker import NullFormatter

    keys = [k for k in _EVENT_ERRORS if k in ds]
    fig, axes = plt.subplots(1, max(1, len(keys)), figsize=(4.0 * max(1, len(keys)), 4.0),
                             squeeze=False)
    wall = ds["wall_time"].values
    steps = ds["time_step"].values
    for ax, key in zip(axes[0], keys):
        err = np.asarray(ds[key].values, dtype=float)
        floor = log_floor(err)
        ax.set_xscale("log")
        positive = np.isfinite(err) & (err > 0)
        zero = err == 0
        if floor is not None:
            ax.set_yscale("log")
            ax.plot(wall[positive], err[positive], "o-", label="sampled")
        at = floor if floor is not None else 0.0
        if zero.any():
            ax.plot(wall[zero], np.full(zero.sum(), at), "v", color="C1", fillstyle="none",
                    markersize=7, clip_on=False,
                    label=f"sampled, error exactly 0 ({zero.sum()} of {err.size}; "
                          + ("drawn at the axis floor)" if floor is not None else "at 0)"))
        for w, e, dt in zip(wall[positive], err[positive], steps[positive]):
            ax.annotate(f"{dt:.0e} s", (w, e), fontsize=6, textcoords="offset points",
                        xytext=(3, 3), annotation_clip=False)
        # the zeros share the floor: their steps stand upright, where they cannot overlap
        for w, dt in zip(wall[zero], steps[zero]):
            ax.annotate(f"{dt:.0e} s", (w, at), fontsize=6, textcoords="offset points",
                        xytext=(0, 6), rotation=90, ha="center", va="bottom",
                        annotation_clip=False)
        if floor is None:
            ax.set_ylim(0.0, 1.0)
        elif zero.any():
            ax.set_ylim(bottom=floor)
        if "exact_wall_time" in ds:
            ax.axvline(float(ds["exact_wall_time"]), color="k", linestyle="--",
                       label="exact (error 0)")
        ax.xaxis.set_minor_formatter(NullFormatter())  # the labelled minor ticks overlap
        ax.set_xlabel(_label(ds["wall_time"]))
        ax.set_ylabel(_label(ds[key]))
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=6, loc="upper center", bbox_to_anchor=(0.5, -0.16), frameon=False)
    fig.suptitle(ds.attrs.get("title", ""), fontsize=10)
    fig.tight_layout()
    return fig


def plot_paste_roll_forces(ds):
    """Riemer's pressure factors against the wedge angle (log axis), the pressures (2.6) [Pa]
    and the lift force (2.7) [N/m] they give (where the Dataset holds them), and the blade's
    relative resistance against the gap ratio, with the thesis' 0.2 r -> 0.3 r case
    (:data:`THESIS_LAYER_GAP_RATIO`, :data:`THESIS_LAYER_RESISTANCE_RATIO`) marked."""
    import matplotlib.pyplot as plt
    import numpy as np

    pressures = [k for k in ("squeegee_pressure", "screen_pressure") if k in ds]
    panels = 3 if pressures or "lift_force" in ds else 2
    fig, axes = plt.subplots(1, panels, figsize=(5.0 * panels, 4.2))
    left, right = axes[0], axes[-1]
    deg = np.degrees(ds["wedge_angle"].values)
    factors = [k for k in ("squeegee_pressure_factor", "screen_pressure_factor") if k in ds]
    for key in factors:
        left.semilogy(deg, ds[key].values, label=ds[key].attrs["long_name"])
    if factors:
        left.set_xlabel("wedge angle [deg]")
        left.set_ylabel("pressure factor of (2.6) [1]")
        left.set_title("dimensionless factors", fontsize=9)
        left.grid(True, which="both", alpha=0.3)
        place_legend(left)
    else:
        _missing(left, "squeegee_pressure_factor", "screen_pressure_factor")
    if panels == 3:
        mid = axes[1]
        handles = []
        for key in pressures:
            handles += mid.semilogy(deg, ds[key].values, label=ds[key].attrs["long_name"])
        mid.set_xlabel("wedge angle [deg]")
        mid.set_ylabel("pressure [Pa]")
        mid.grid(True, which="both", alpha=0.3)
        if "lift_force" in ds:
            twin = mid.twinx()
            handles += twin.semilogy(deg, ds["lift_force"].values, color="C2", ls="--",
                                     label=ds["lift_force"].attrs["long_name"]
                                     + " (right axis)")
            twin.set_ylabel(f"lift force (2.7) [{ds['lift_force'].attrs.get('units', '')}]",
                            color="C2")
        mid.legend(handles, [h.get_label() for h in handles], fontsize=7, loc="best")
        speed = ds.attrs.get("speed")
        mid.set_title("pressures and lift" + (f" at {float(speed) * 1e3:g} mm/s, "
                                              f"{float(ds.attrs.get('viscosity', 0)):g} Pa s"
                                              if speed is not None else ""), fontsize=9)
    if "resistance_ratio" not in ds:
        _missing(right, "resistance_ratio")
    else:
        g = ds["gap_ratio"].values
        ratio = ds["resistance_ratio"].values
        right.plot(g, ratio, label=ds["resistance_ratio"].attrs["long_name"])
        ref = float(ds.attrs.get("reference_gap_ratio", 0.2))
        right.axvline(ref, color="0.5", linestyle=":", label=f"reference gap {ref:g} r")
        gap = THESIS_LAYER_GAP_RATIO
        if g.min() <= gap <= g.max():
            order = np.argsort(g)
            here = float(np.interp(gap, g[order], ratio[order]))
            right.plot([gap], [here], "o", color="C0", label=f"{gap:g} r: {here:.3f}")
        right.plot([gap], [THESIS_LAYER_RESISTANCE_RATIO], "D", color="k", mfc="none", ms=7,
                   label=f"thesis (section 3.1.3): {gap:g} r, about "
                         f"{1 - THESIS_LAYER_RESISTANCE_RATIO:.0%} smaller")
        right.set_xlabel(_label(ds["gap_ratio"]))
        right.set_ylabel(_label(ds["resistance_ratio"]))
        right.set_title("liquid-rich layer (3.7)", fontsize=9)
        right.grid(True, alpha=0.3)
        place_legend(right)
    fig.suptitle(ds.attrs.get("title", ""), fontsize=10)
    fig.tight_layout()
    return fig
