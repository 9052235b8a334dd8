"""Figures of the viscosity studies (thesis Figures 6.2, 6.3, 6.7 and Table 6.1)."""

from __future__ import annotations

from solderpaste.plot._common import axis_label as _label, not_shown as _not_shown

import itertools

__all__ = ["THESIS_TABLE_6_1", "VISCOSITY_AXIS_TOP", "plot_viscosity_curves",
           "plot_viscosity_ratio", "plot_work_precision"]


#: Thesis Table 6.1 (section 6.1.3 B, "Comparison of viscosity of dense suspensions of
#: different particle standard deviations"): the ratio eta_a / eta_b of the relative
#: viscosities of powders whose radii have the relative standard deviations a and b, by model
#: (``"sengun"``: Sengun's (6.12); ``"eq-6.17"``: the modified model (6.17), n = 1.5) and
#: solid volume fraction, as ``{model: {phi: {(a, b): ratio}}}``. The powders pack at the loose
#: random densities 0.60, 0.62 and 0.63 (section 6.1.3 B).
THESIS_TABLE_6_1: dict[str, dict[float, dict[tuple[float, float], float]]] = {
    "sengun": {0.50: {(0.00, 0.22): 1.78, (0.00, 0.30): 2.28, (0.22, 0.30): 1.28},
               0.48: {(0.00, 0.22): 1.46, (0.00, 0.30): 1.71, (0.22, 0.30): 1.18}},
    "eq-6.17": {0.50: {(0.00, 0.22): 1.49, (0.00, 0.30): 1.76, (0.22, 0.30): 1.18},
                0.48: {(0.00, 0.22): 1.37, (0.00, 0.30): 1.55, (0.22, 0.30): 1.14}},
}

#: The packing densities of the thesis' powders of Table 6.1 by the relative standard
#: deviation of their radii (section 6.1.3 B: 0.6, 0.62, 0.63 for 0.0, 0.22, 0.30).
_TABLE_6_1_DENSITY = {0.60: 0.00, 0.62: 0.22, 0.63: 0.30}

#: The top of the relative-viscosity axis of :func:`plot_viscosity_curves` when a curve
#: climbs beyond it (Mooney's reaches 1e38 at phi = 0.59): the pastes of the thesis lie below
#: 1e3, and above 1e4 the other models would be squashed into the bottom decades. A curve cut
#: off says so in the legend, with its largest value.
VISCOSITY_AXIS_TOP = 1e4


#: Line styles taken in turn each time the colours of the property cycle wrap round, so that no
#: two lines of one figure look the same (Figure 6.2 has 11 models, the default cycle 10 colours).
LINE_STYLES = ("-", "--", ":", "-.")


def _line_styles(n: int):
    """``n`` (colour, line style) pairs: the property cycle's colours, with the next line style
    each time they wrap round."""
    import matplotlib.pyplot as plt

    colours = plt.rcParams["axes.prop_cycle"].by_key().get("color") or ["C0"]
    return [(colours[k % len(colours)], LINE_STYLES[(k // len(colours)) % len(LINE_STYLES)])
            for k in range(n)]


def _own_phi_m(ds, model, at: dict[str, int]) -> str:
    """``", phi_m=0.524"`` where the model was evaluated with a phi_m other than the study's
    (its own, or one taken from the packing density by its own rule), else ``""``."""
    import numpy as np

    if "model_phi_m" not in ds.coords:
        return ""
    used = ds["model_phi_m"].sel(model=model)
    study = None
    for dim in ("phi_m", "packing_density"):
        if dim in used.dims:
            used, study = used.isel({dim: at[dim]}), float(ds[dim].values[at[dim]])
        elif study is None and dim in ds.attrs:
            study = float(ds.attrs[dim])
    value = float(used)
    if not np.isfinite(value) or (study is not None and np.isclose(value, study, rtol=1e-12)):
        return ""
    return f"phi_m={value:g}"


def _short(value: float) -> str:
    """``value`` to one significant figure, exponent without plus sign or zeros: ``3e38``."""
    import re

    return re.sub(r"e([+-])0*(\d)", lambda m: "e" + m.group(1).replace("+", "") + m.group(2),
                  f"{value:.1g}")


def plot_viscosity_curves(ds):
    """Relative viscosity against solid fraction, one line per model and swept value, on a
    logarithmic axis (the viscosity spans decades as phi approaches phi_m). A model evaluated
    with a phi_m other than the study's says so in the legend (``model_phi_m``); once the
    colours of the property cycle wrap round, the lines are dashed, then dotted, ...

    Where a curve climbs above :data:`VISCOSITY_AXIS_TOP` the axis is cut there, the curve is
    marked by a triangle where it leaves the axis and its legend entry gives its largest value
    ("mooney -> 3e38 at phi = 0.59 (off the axis)"). Relative viscosities <= 0 (a plugin's
    or an archive's; no physical suspension has them) have no place on the log axis: a note
    counts them, per curve from the smallest phi where they occur."""
    import matplotlib.pyplot as plt
    import numpy as np

    var_name = "relative_viscosity" if "relative_viscosity" in ds else "log_relative_viscosity"
    var = ds[var_name]
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    other = [d for d in var.dims if d not in ("model", "phi")]
    lines = [(model, combo) for model in ds["model"].values
             for combo in itertools.product(*[range(ds.sizes[d]) for d in other])]
    values = var.values[np.isfinite(var.values)]
    positive = values[values > 0]
    log = (var_name == "relative_viscosity" and positive.size > 0
           and positive.max() / positive.min() > 20)
    top = VISCOSITY_AXIS_TOP if log and positive.max() > VISCOSITY_AXIS_TOP else None
    phi = ds["phi"].values
    hidden, details = 0, []
    for (model, combo), (colour, style) in zip(lines, _line_styles(len(lines))):
        sub = var.sel(model=model)
        at = dict(zip(other, combo))
        line = (sub.isel(at) if other else sub).values
        extra = [f"{d}={ds[d].values[i]:g}" for d, i in at.items()]
        own = _own_phi_m(ds, model, at)
        extra += [own] if own else []
        label = f"{model}" + (f" ({', '.join(extra)})" if extra else "")
        above = np.isfinite(line) & (line > top) if top is not None else None
        clipped = above is not None and above.any()
        if clipped:
            k = int(np.nanargmax(np.where(np.isfinite(line), line, -np.inf)))
            label += f" -> {_short(line[k])} at phi = {phi[k]:g} (off the axis)"
        ax.plot(phi, line, color=colour, linestyle=style, label=label)
        non_positive = ~np.isnan(line) & ~(line > 0)
        if log and non_positive.any():
            hidden += int(non_positive.sum())
            details.append(f"{label}: {int(non_positive.sum())} from phi = "
                           f"{phi[non_positive].min():g}")
        if clipped:  # a triangle where the curve leaves the axis (a collection, not a line)
            ax.scatter([phi[int(np.argmax(above))]], [top], marker="^", color=colour, s=36,
                       clip_on=False, zorder=3)
    if log:
        ax.set_yscale("log")
        _not_shown(ax, hidden, "relative viscosities", "<= 0 (no place on a log axis)",
                   details, corner="lower right")
    if top is not None:  # the bottom too: autoscaling over 1e38 would leave decades empty
        ax.set_ylim(positive.min() / 1.5, top)
    ax.set_xlabel(_label(ds["phi"]))
    ax.set_ylabel(_label(var))
    ax.set_title(ds.attrs.get("title", ""), fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def _thesis_model(ds, model) -> str | None:
    """The key of :data:`THESIS_TABLE_6_1` the model ``model`` of ``ds`` is, or ``None``."""
    import json

    name, params = str(model), {}
    if "model_name" in ds.coords:
        name = str(ds["model_name"].sel(model=model).values)
        if "model_parameters" in ds.coords:
            try:
                params = json.loads(str(ds["model_parameters"].sel(model=model).values))
            except ValueError:
                params = {}
    name = name.lower()
    if "sengun" in name:
        return "sengun"
    if "6.17" in name or (name == "modified-n" and params.get("n") == 1.5):
        return "eq-6.17"
    return None


def _thesis_sigma(ds, dim: str, powder) -> float | None:
    """The relative standard deviation of the radii (0.0, 0.22 or 0.30) of the thesis powder of
    Table 6.1 that powder ``powder`` (along ``dim``) of ``ds`` is, or ``None``: from the
    radii's spread where the Dataset has it, else from the packing density."""
    import numpy as np

    sigmas = sorted({s for table in THESIS_TABLE_6_1.values() for pairs in table.values()
                     for pair in pairs for s in pair})
    if "radius_relative_std" in ds and ds["radius_relative_std"].dims == (dim,):
        value = float(ds["radius_relative_std"].sel({dim: powder}))
        near = min(sigmas, key=lambda s: abs(s - value))
        return near if abs(near - value) <= 0.03 else None
    if "packing_density" in ds.coords and ds["packing_density"].dims == (dim,):
        value = float(ds["packing_density"].sel({dim: powder}))
        for rho, sigma in _TABLE_6_1_DENSITY.items():
            if np.isclose(value, rho, atol=2e-3):
                return sigma
    return None


def _thesis_ratio(ds, dim: str, model, phi: float, a, b) -> float | None:
    """The Table 6.1 value of ratio ``a / b`` of model ``model`` at ``phi``, or ``None``."""
    key = _thesis_model(ds, model)
    table = THESIS_TABLE_6_1.get(key, {}) if key else {}
    row = next((v for p, v in table.items() if abs(p - float(phi)) < 1e-9), None)
    if row is None:
        return None
    return row.get((_thesis_sigma(ds, dim, a), _thesis_sigma(ds, dim, b)))


def _ratio_bars(ax, ds, powder_dim: str, phi_dim: str) -> None:
    """Bars of ``viscosity_ratio`` grouped by (model, solid fraction), one colour per pair of
    powders, with error bars from ``viscosity_ratio_error`` where the Dataset has it and the
    thesis' Table 6.1 values as markers where the powders, models and fractions are its own;
    a logarithmic axis where the ratios span more than a factor of five, with a note counting
    the ratios <= 0 it cannot show (of relative viscosities <= 0)."""
    import numpy as np
    from matplotlib.ticker import LogLocator, NullFormatter, StrMethodFormatter

    ratio = ds["viscosity_ratio"]
    error = ds["viscosity_ratio_error"] if "viscosity_ratio_error" in ds else None
    powders = list(ds[powder_dim].values)
    pairs = [(a, b) for i, a in enumerate(powders) for b in powders[i + 1:]]
    groups = [(m, p) for m in ds["model"].values for p in ds[phi_dim].values]
    width = 0.8 / max(len(pairs), 1)
    x = np.arange(len(groups))
    heights_all, thesis_x, thesis_y = [], [], []
    for k, (a, b) in enumerate(pairs):
        at = [dict(model=m, numerator=a, denominator=b, **{phi_dim: p}) for m, p in groups]
        heights = np.array([float(ratio.sel(**sel)) for sel in at])
        errors = (np.nan_to_num(np.array([float(error.sel(**sel)) for sel in at]))
                  if error is not None else None)
        ax.bar(x + k * width, heights, width, yerr=errors, capsize=3 if errors is not None
               else 0, label=f"{a} / {b}", color=f"C{k % 10}")
        heights_all.extend(heights)
        for j, (m, p) in enumerate(groups):
            value = _thesis_ratio(ds, powder_dim, m, p, a, b)
            if value is not None:
                thesis_x.append(x[j] + k * width)
                thesis_y.append(value)
    if thesis_x:
        ax.plot(thesis_x, thesis_y, linestyle="none", marker="D", markersize=6,
                markerfacecolor="white", markeredgecolor="k", zorder=5,
                label="thesis (Table 6.1, section 6.1.3)")
    values = np.array(heights_all + thesis_y, dtype=float)
    values = values[np.isfinite(values) & (values > 0)]
    if values.size and values.max() / values.min() > 5:
        ax.set_yscale("log")
        heights_all = np.array(heights_all, dtype=float)
        _not_shown(ax, int((~np.isnan(heights_all) & ~(heights_all > 0)).sum()), "ratios",
                   "<= 0 (no place on a log axis)")
        ax.yaxis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
        ax.yaxis.set_major_formatter(StrMethodFormatter("{x:g}"))
        ax.yaxis.set_minor_formatter(NullFormatter())
    ax.set_xticks(x + width * (len(pairs) - 1) / 2,
                  [f"{m}\nphi={p:g}" for m, p in groups], fontsize=7)
    ax.set_ylabel(_label(ratio))
    ax.legend(fontsize=7)
    ax.grid(True, axis="y", alpha=0.3)


def plot_viscosity_ratio(ds):
    """Viscosity ratios between powders, grouped by model and solid fraction, with the
    thesis' values (Table 6.1) as markers where the powders, models and fractions are its
    own."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.0, 4.5))
    _ratio_bars(ax, ds, "powder", "phi")
    ax.set_title(ds.attrs.get("title", ""), fontsize=10)
    fig.tight_layout()
    return fig


def plot_work_precision(ds):
    """Maximum relative error against wall time, one line per exponent n (log-log).

    With an ``integrator`` dimension (a study comparing integrators) the colour is the exponent and
    the line style and marker the method: one legend for each. Points a method did not
    compute (NaN: see the Dataset's ``skip_reason``) leave gaps; a method none of whose
    points was computed keeps its legend entry, marked "(none computed)"."""
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    if "integrator" not in ds.dims:
        for n in ds["n"].values:
            sub = ds.sel(n=n)
            ax.loglog(sub["wall_time"].values, sub["max_relative_error"].values, "o-",
                      label=f"n = {n:g} vs {str(sub['reference_model'].values)}")
        ax.legend(fontsize=7)
    else:
        import numpy as np

        colours = [c for c, _ in _line_styles(ds.sizes["n"])]
        markers = ("o", "s", "^", "D", "v", "P", "X", "*")
        methods = [str(m) for m in ds["integrator"].values]
        for a, method in enumerate(methods):
            style, marker = LINE_STYLES[a % len(LINE_STYLES)], markers[a % len(markers)]
            for i, n in enumerate(ds["n"].values):
                sub = ds.isel(integrator=a, n=i)
                ax.loglog(sub["wall_time"].values, sub["max_relative_error"].values,
                          linestyle=style, marker=marker, color=colours[i], markersize=4)
        by_n = [Line2D([], [], color=colours[i], marker="o",
                       label=f"n = {n:g} vs {str(ds['reference_model'].values[i])}")
                for i, n in enumerate(ds["n"].values)]
        computed = np.isfinite(ds["max_relative_error"].values).reshape(len(methods), -1)
        by_method = [Line2D([], [], color="0.3", linestyle=LINE_STYLES[a % len(LINE_STYLES)],
                            marker=markers[a % len(markers)],
                            label=method + ("" if computed[a].any() else " (none computed)"))
                     for a, method in enumerate(methods)]
        first = ax.legend(handles=by_n, fontsize=7, loc="upper right", title="exponent",
                          title_fontsize=7)
        ax.add_artist(first)
        ax.legend(handles=by_method, fontsize=7, loc="lower left", title="integrator",
                  title_fontsize=7)
    ax.set_xlabel(_label(ds["wall_time"]))
    ax.set_ylabel(_label(ds["max_relative_error"]))
    ax.set_title(ds.attrs.get("title", ""), fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    return fig
