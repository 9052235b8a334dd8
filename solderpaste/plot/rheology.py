"""Figures of the rheology studies: oscillatory shear (Figures 3.8, 4.3–4.5), superposed shear
(Figure 3.9), its work-precision, and flow-curve fits (Figure 2.4)."""

from __future__ import annotations

from solderpaste.plot._common import axis_label as _label, label_points, log_floor
from solderpaste.plot._common import plain_log_ticks as _plain_ticks

import itertools

__all__ = ["plot_flow_curve_fit", "plot_oscillatory_moduli", "plot_phase_shift",
           "plot_superposed_mean_stress", "plot_superposed_stress_ratio",
           "plot_superposed_work_precision"]


def _finish(fig, ax, ds, legend=True):
    ax.set_title(ds.attrs.get("title", ""), fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    if legend and ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def _positive(values):
    import numpy as np

    v = np.asarray(values, dtype=float)
    return np.where(v > 0, v, np.nan)


def _experiment_label(ds, exp) -> str:
    """``second (500 Pa)``: the experiment with its stress amplitude, where the Dataset has it."""
    if "stress_amplitude" in ds.coords and "experiment" in ds["stress_amplitude"].dims:
        return f"{exp} ({float(ds['stress_amplitude'].sel(experiment=exp)):g} Pa)"
    return str(exp)


def plot_oscillatory_moduli(ds):
    """G' and G'' (with their power-law fits) and the viscosities against frequency, log-log
    (the layout of the thesis' Figures 4.4 and 4.5). Each experiment is named with its stress
    amplitude; markers of equal values of different experiments are drawn smaller on top of
    larger ones so that both show; each fit line's legend entry gives its exponent b of
    G = a omega^b. An axis spanning at most two decades has plain tick labels."""
    import matplotlib.pyplot as plt
    import numpy as np

    fig, (left, right) = plt.subplots(1, 2, figsize=(11.0, 4.8))
    f = ds["frequency"].values
    fine = np.geomspace(f.min(), f.max(), 50) if f.size > 1 else f
    colours = itertools.cycle(plt.rcParams["axes.prop_cycle"].by_key()["color"])
    experiments = list(ds["experiment"].values)
    sizes = np.linspace(9.0, 5.0, len(experiments)) if len(experiments) > 1 else [6.0]
    for k, exp in enumerate(experiments):
        colour = next(colours)
        tag = _experiment_label(ds, exp)
        sub = ds.sel(experiment=exp)
        for name, marker, key in (("storage_modulus", "s", "storage"),
                                  ("loss_modulus", "o", "loss")):
            if name not in ds:
                continue
            left.loglog(f, sub[name].values, marker, color=colour, ms=sizes[k],
                        label=f"{tag}: {ds[name].attrs['long_name']}",
                        fillstyle="none" if key == "storage" else "full", zorder=3 + k)
            if "power_law_exponent" in ds and "power_law_coefficient" in ds:
                a = float(sub["power_law_coefficient"].sel(modulus=key))
                b = float(sub["power_law_exponent"].sel(modulus=key))
                left.loglog(fine, a * (2 * np.pi * fine) ** b, "-" if key == "loss" else "--",
                            color=colour, lw=0.8,
                            label=f"{tag}: fit {'G' + chr(39) * (1 if key == 'storage' else 2)}"
                                  f" = a omega^b, b = {b:.3f}")
        for name, style in (("complex_viscosity_modulus", "o-"), ("dynamic_viscosity", "^--"),
                            ("out_of_phase_viscosity", "v:")):
            if name in ds:
                right.loglog(f, sub[name].values, style, color=colour, ms=sizes[k] - 2,
                             label=f"{tag}: {ds[name].attrs['long_name']}", zorder=3 + k)
        if "quoted_complex_viscosity_modulus" in ds:
            right.loglog(f, sub["quoted_complex_viscosity_modulus"].values, "x", color=colour,
                         ms=9, label=f"{tag}: |eta*| quoted by the thesis")
    left.set_xlabel(_label(ds["frequency"]))
    left.set_ylabel("modulus [Pa]")
    right.set_xlabel(_label(ds["frequency"]))
    right.set_ylabel("viscosity [Pa s]")
    for ax in (left, right):
        ax.grid(True, which="both", alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=6)
        _plain_ticks(ax.xaxis)
        _plain_ticks(ax.yaxis)
    fig.suptitle(ds.attrs.get("title", ""), fontsize=10)
    fig.tight_layout()
    return fig


def plot_phase_shift(ds):
    """The phase shift ``arctan(G''/G')`` in degrees against frequency (log axis)."""
    import matplotlib.pyplot as plt
    import numpy as np

    fig, ax = plt.subplots(figsize=(6.4, 4.5))
    f = ds["frequency"].values
    if "phase_shift" in ds:
        for exp in ds["experiment"].values:
            ax.semilogx(f, np.degrees(ds["phase_shift"].sel(experiment=exp).values), "o-",
                        label=_experiment_label(ds, exp))
    ax.set_xlabel(_label(ds["frequency"]))
    ax.set_ylabel("phase shift arctan(G''/G') [degree]")
    ax.set_ylim(0.0, 90.0)
    _plain_ticks(ax.xaxis)
    return _finish(fig, ax, ds)


def _amplitude_dim(ds) -> str:
    return "strain_amplitude" if "strain_amplitude" in ds.dims else "rate_amplitude"


def _amplitude_text(ds, amp: str, value) -> str:
    """``strain amplitude 0.5`` (with the units, where they are not 1) for a legend."""
    units = ds[amp].attrs.get("units", "")
    return f"{amp.replace('_', ' ')} {value:g}" + (f" {units}" if units not in ("", "1") else "")


def _illustrative_title(ax, ds) -> None:
    """A scene reproducing a thesis figure with stand-in flow curves (no ``data`` attribute:
    no measured curve) says so under its title."""
    title = ds.attrs.get("title", "")
    if title.startswith("Thesis Figure") and "data" not in ds.attrs:
        ax.set_title(f"{title}\n(illustrative flow curves, not the thesis' paste)", fontsize=9)


def plot_superposed_mean_stress(ds):
    """Mean superposed and steady shear stress against the steady shear rate, log-log (the
    comparison of the thesis' Figure 3.9); non-positive values are left out of the log axes."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    rate = ds["steady_rate"].values
    amp = _amplitude_dim(ds)
    colours = itertools.cycle(plt.rcParams["axes.prop_cycle"].by_key()["color"])
    for model in ds["model"].values:
        colour = next(colours)
        sub = ds.sel(model=model)
        if "steady_stress" in ds:
            ax.loglog(_positive(rate), _positive(sub["steady_stress"].isel({amp: 0}).values),
                      "-", color=colour, lw=2, label=f"{model}: steady")
        if "mean_stress" in ds:
            for k, a in enumerate(ds[amp].values):
                ax.loglog(_positive(rate), _positive(sub["mean_stress"].isel({amp: k}).values),
                          ["o--", "s:", "^-.", "v--"][k % 4], color=colour, ms=4,
                          label=f"{model}: mean, {_amplitude_text(ds, amp, a)}")
    ax.set_xlabel(_label(ds["steady_rate"]))
    ax.set_ylabel("shear stress [Pa]")
    _finish(fig, ax, ds)
    _illustrative_title(ax, ds)
    return fig


def plot_superposed_stress_ratio(ds):
    """Mean superposed over steady stress against the steady rate (below 1: the oscillation
    lowers the stress)."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    rate = ds["steady_rate"].values
    amp = _amplitude_dim(ds)
    if "stress_ratio" in ds:
        for model in ds["model"].values:
            for k, a in enumerate(ds[amp].values):
                ax.semilogx(_positive(rate),
                            ds["stress_ratio"].sel(model=model).isel({amp: k}).values, "o-",
                            ms=3, label=f"{model}, {_amplitude_text(ds, amp, a)}")
    ax.axhline(1.0, color="k", lw=0.8)
    ax.set_xlabel(_label(ds["steady_rate"]))
    ax.set_ylabel(_label(ds["stress_ratio"]) if "stress_ratio" in ds else "stress ratio [1]")
    _finish(fig, ax, ds)
    _illustrative_title(ax, ds)
    return fig


def plot_superposed_work_precision(ds):
    """Absolute error against wall time of both quadratures, one pair of lines per flow curve
    (log-log), each point of the first flow curve labelled with its order (Gauss-Legendre) or
    tolerance (quad). The quadratures' own error estimates (``*_error_estimate``) are drawn
    open and dotted at the same wall times. An error of exactly 0 (the reference's double)
    is drawn at the axis floor (a decade below the smallest positive error) as an open
    downward triangle, and the legend counts them."""
    import matplotlib.pyplot as plt
    import numpy as np
    from matplotlib.ticker import NullFormatter

    fig, ax = plt.subplots(figsize=(8.4, 4.8))
    colours = itertools.cycle(plt.rcParams["axes.prop_cycle"].by_key()["color"])
    rules = [(prefix, style, name, knob, fmt) for prefix, style, name, knob, fmt in (
        ("gauss_legendre", "o-", "Gauss-Legendre", "order", "{:d}"),
        ("quad", "s--", "quad", "tolerance", "{:.0e}"))
        if f"{prefix}_error" in ds and f"{prefix}_wall_time" in ds]
    errors = np.concatenate([np.ravel(ds[f"{r[0]}_error"].values) for r in rules]
                            + [np.ravel(ds[f"{r[0]}_error_estimate"].values) for r in rules
                               if f"{r[0]}_error_estimate" in ds]) if rules else np.array([])
    floor = log_floor(np.abs(errors))
    zeros, estimated = 0, False
    for m, model in enumerate(ds["model"].values):
        colour = next(colours)
        sub = ds.sel(model=model)
        for prefix, style, name, knob, fmt in rules:
            err = np.asarray(sub[f"{prefix}_error"].values, dtype=float)
            wall = np.asarray(sub[f"{prefix}_wall_time"].values, dtype=float)
            zero = err == 0
            y = np.where(zero, floor if floor is not None else np.nan, err)
            ax.loglog(wall, _positive(y), style, color=colour, ms=4, label=f"{model}: {name}")
            if zero.any() and floor is not None:
                zeros += int(zero.sum())
                ax.plot(wall[zero], np.full(zero.sum(), floor), "v", color=colour, ms=8,
                        fillstyle="none", clip_on=False, zorder=4)
            if f"{prefix}_error_estimate" in ds:
                estimated = True
                ax.loglog(wall, _positive(np.abs(sub[f"{prefix}_error_estimate"].values)),
                          style[0] + ":", color=colour, ms=3, lw=0.7, fillstyle="none")
            if m == 0:
                label_points(ax, [fmt.format(v.item()) for v in ds[knob].values], wall,
                              _positive(y))
    if estimated:
        ax.plot([], [], "k:", marker="o", ms=3, lw=0.7, fillstyle="none",
                label="error estimate of the quadrature (open, dotted)")
    if zeros:
        ax.plot([], [], "v", color="0.3", fillstyle="none", ms=8,
                label=f"error exactly 0 ({zeros}; drawn at the axis floor)")
    if rules:
        ax.plot([], [], " ", label=f"numbers ({ds['model'].values[0]}): order, tolerance")
    if floor is not None:
        ax.set_ylim(bottom=floor)
    ax.xaxis.set_minor_formatter(NullFormatter())  # the labelled minor ticks overlap
    ax.set_xlabel("wall-clock time [s]")
    ax.set_ylabel("absolute error of the mean stress [Pa]")
    _finish(fig, ax, ds, legend=False)
    ax.legend(fontsize=6, loc="upper left", bbox_to_anchor=(1.02, 1.0))
    fig.tight_layout()
    return fig


def _fitted_curve(ds, model):
    """The fitted flow curve of ``model`` rebuilt from the Dataset (its registry name, the
    scene's parameters and the fitted values of the free ones); ``None`` where the Dataset
    does not say enough."""
    import json
    import math

    from solderpaste.core.registry import get_registry

    if not all(n in ds.coords for n in ("model_name", "model_parameters", "free_parameters")):
        return None
    sub = ds.sel(model=model)
    try:
        params = json.loads(str(sub["model_parameters"].values))
        free = json.loads(str(sub["free_parameters"].values))
        for name in free:
            params[name] = float(sub[name])
        if not all(math.isfinite(params[n]) for n in free):
            return None
        return get_registry().load("flow-curve", str(sub["model_name"].values), **params)
    except (KeyError, ValueError, TypeError):
        return None


def _fitted_text(ds, model) -> str:
    """``yield_stress = 303 Pa, ..., rms 0.0205`` for a legend entry."""
    import json

    parts = []
    if "free_parameters" in ds.coords:
        for name in json.loads(str(ds["free_parameters"].sel(model=model).values)):
            if name in ds:
                units = ds[name].attrs.get("units", "")
                value = float(ds[name].sel(model=model))
                parts.append(f"{name} = {value:.4g}"
                             + (f" {units}" if units not in ("", "1") else ""))
    if "rms_residual" in ds:
        parts.append(f"rms {float(ds['rms_residual'].sel(model=model)):.3g}")
    return ", ".join(parts)


def plot_flow_curve_fit(ds):
    """Measured shear stress and each fitted flow curve against shear rate, log-log. Each
    fitted curve is drawn on a fine grid of rates (rebuilt from its fitted parameters; where
    the Dataset cannot rebuild it, through the measured rates) and its legend entry gives the
    fitted parameters and the rms residual. A fit whose optimiser did not converge
    (``fit_success`` 0) is dashed and says so in the legend: its curve is where the optimiser
    stopped."""
    import matplotlib.pyplot as plt
    import numpy as np

    fig, ax = plt.subplots(figsize=(7.4, 6.4))
    rate = ds["shear_rate"].values
    order = np.argsort(rate)
    ax.loglog(_positive(rate), _positive(ds["measured_shear_stress"].values), "ko",
              label="measured", zorder=4)
    positive = rate[np.isfinite(rate) & (rate > 0)]
    fine = np.geomspace(positive.min(), positive.max(), 200) if positive.size > 1 else positive
    if "fitted_shear_stress" in ds:
        for model in ds["model"].values:
            converged = ("fit_success" not in ds
                         or bool(ds["fit_success"].sel(model=model).item()))
            curve = _fitted_curve(ds, model)
            x, y = rate[order], ds["fitted_shear_stress"].sel(model=model).values[order]
            if curve is not None:
                x, y = fine, np.asarray(curve.shear_stress(fine), dtype=float)
            text = _fitted_text(ds, model)
            ax.loglog(_positive(x), _positive(y), "-" if converged else "--",
                      label=f"{model} fitted" + ("" if converged else " (not converged)")
                            + (f": {text}" if text else ""))
    ax.set_xlabel(_label(ds["shear_rate"]))
    ax.set_ylabel("shear stress [Pa]")
    _finish(fig, ax, ds, legend=False)
    ax.legend(fontsize=6, loc="upper center", bbox_to_anchor=(0.5, -0.14))
    fig.tight_layout()
    return fig
