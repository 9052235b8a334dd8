"""Least-squares fits of flow curves to measured (shear rate, shear stress) data.

:func:`fit` adjusts any subset of a flow curve's float parameters — Casson's ``tau_0`` and
``eta_inf`` (2.1), Herschel–Bulkley's ``tau_0``, ``K`` and ``n``, Cross's or Carreau's plateaus
and time constant — to a measured flow curve, and reports each estimate with its standard
error. By default the residuals are those of ``ln tau``: a rheometer's stress error is a
fraction of the reading, and a flow curve spans decades of shear rate, so in the logarithm the
errors are even and every point weighs the same (in ``tau`` itself the few highest-rate points
would decide the fit). ``residuals="absolute"`` fits ``tau`` itself.

Readings of unequal precision are weighted with ``sigma`` (each residual divided by its
standard deviation: a relative error with ``"log"``, Pa with ``"absolute"``), and outliers
tamed with a robust ``loss`` (``soft_l1``, ``huber``, ``cauchy``, ``arctan``, with ``f_scale``
in units of the weighted residual); see :func:`fit`.

The approach is that of :mod:`solderpaste.viscosity.fit` (trust-region reflective
:func:`scipy.optimize.least_squares` inside the parameters' declared bounds, covariance
``s^2 (J^T J)^+`` from the Jacobian at the solution, the checks and warnings of
:mod:`solderpaste.core.fitting`); scipy.optimize and xarray are imported
only when :func:`fit` is called.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from solderpaste.core.errors import ParameterError, did_you_mean
from solderpaste.core.flow_curve import FlowCurve

__all__ = ["RESIDUALS", "default_free", "fit"]

RESIDUALS = ("log", "absolute")


def _curve(curve: Any) -> FlowCurve:
    if isinstance(curve, FlowCurve):
        return curve
    if isinstance(curve, str):
        from solderpaste.core.registry import get_registry

        return get_registry().load("flow-curve", curve)
    raise ParameterError(f"fit: curve = {curve!r} is not allowed; give a flow curve instance or "
                         "the registry name of one (e.g. 'casson').")


def default_free(curve: FlowCurve) -> list[str]:
    """The parameters a fit frees by default: ``curve.fit_parameters``, or every float one."""
    if curve.fit_parameters:
        return list(curve.fit_parameters)
    return [p.name for p in curve.parameters if p.kind == "float"]


def _data(rate: Any, stress: Any, residuals: str) -> tuple[np.ndarray, np.ndarray,
                                                           tuple[int, ...]]:
    try:
        x = np.asarray(rate, dtype=float)
        y = np.asarray(stress, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ParameterError(f"fit: shear_rate and shear_stress must be arrays of real numbers "
                             f"({exc}).") from None
    if x.shape != y.shape:  # before flattening: a (2, 3) and a (3, 2) array do not pair up
        raise ParameterError(f"fit: shear_rate (shape {x.shape}) and shear_stress (shape "
                             f"{y.shape}) must have the same shape, not only the same "
                             "length: one stress per shear rate.")
    shape = x.shape
    x, y = x.ravel(), y.ravel()
    for name, v in (("shear_rate", x), ("shear_stress", y)):
        bad = ~np.isfinite(v)
        if bad.any():
            raise ParameterError(f"fit: {name} = {float(v[bad][0])!r} is not allowed; every "
                                 "value must be a finite number.")
    if residuals == "log":
        bad = ~((x > 0) & (y > 0))
        if bad.any():
            i = int(np.argmax(bad))
            raise ParameterError(
                f"fit: the point (shear_rate = {float(x[i])!r}, shear_stress = {float(y[i])!r}) "
                "is not allowed with residuals='log'; rates and stresses must be > 0 (or pass "
                "residuals='absolute').")
    zero = x == 0.0
    if zero.any():
        i = int(np.argmax(zero))
        raise ParameterError(
            f"fit: shear_rate = 0.0 is not allowed ({int(zero.sum())} of {x.size} points, e.g. "
            f"point {i} with shear_stress = {float(y[i])!r}); a flow curve's stress at rest is 0 "
            "by convention (tau(0) = 0, below any yield stress), so such a point says nothing "
            "the curve can fit: leave the points at rest out.")
    wrong = ((x < 0) & (y > 0)) | ((x > 0) & (y < 0))
    if wrong.any():
        i = int(np.argmax(wrong))
        raise ParameterError(
            f"fit: the point (shear_rate = {float(x[i])!r}, shear_stress = {float(y[i])!r}) is "
            f"not allowed ({int(wrong.sum())} of {x.size} points); a flow curve's stress has "
            "the sign of its shear rate (tau(-rate) = -tau(rate)): correct the sign of the "
            "rate or of the stress.")
    return x, y, shape


def fit(curve, shear_rate, shear_stress, *, free: Sequence[str] | None = None,
        start: Mapping[str, float] | None = None, residuals: str = "log",
        max_nfev: int | None = None, sigma=None, absolute_sigma: bool = False,
        loss: str = "linear", f_scale: float = 1.0):
    """Least-squares fit of a flow curve's parameters to a measured flow curve.

    Parameters
    ----------
    curve : FlowCurve or str
        The flow curve, or its registry name (then with its default parameters).
    shear_rate : array_like [1/s]
        Measured shear rates.
    shear_stress : array_like [Pa]
        Measured steady shear stresses at those rates, same length.
    free : sequence of str, optional
        The parameters to fit (float parameters of ``curve``); default
        :func:`default_free` (e.g. ``yield_stress`` and ``infinite_shear_viscosity`` for
        Casson). The others stay at ``curve``'s values.
    start : mapping, optional
        Starting values of some free parameters (default: ``curve``'s values).
    residuals : {"log", "absolute"}
        ``ln tau_measured - ln tau_fitted`` (rates and stresses must be > 0), or
        ``tau_measured - tau_fitted`` [Pa]. With ``"absolute"`` a negative rate is allowed
        (its stress must be negative too); a rate of 0 is refused with either.
    max_nfev : int, optional
        Most residual evaluations of the optimiser (default: scipy's, ``100 p``).
    sigma : float or array_like, optional
        Standard deviation of each residual, in the fit's space: the relative error of the
        stress [1] with ``residuals="log"`` (0.05 for 5 %), the stress's error [Pa] with
        ``"absolute"``; a scalar for all points or an array of the data's shape, finite and
        > 0. The fit minimises ``sum (r_i/sigma_i)^2`` (default: every ``sigma_i = 1``).
    absolute_sigma : bool
        As in :func:`scipy.optimize.curve_fit`: False (default) scales the covariance by the
        reduced chi-square ``SSR_w/(m - p)`` (only the ratios of ``sigma`` matter); True takes
        ``sigma`` as absolute, covariance ``(J_w^T J_w)^+``.
    loss : {"linear", "soft_l1", "huber", "cauchy", "arctan"}
        Of :func:`scipy.optimize.least_squares`: ``"linear"`` is least squares; the others
        lessen the pull of outliers. With a robust loss the standard errors are those of the
        linearised weighted problem at the robust solution (rows weighted by
        ``sqrt(rho'(z_i))``, see :mod:`solderpaste.core.fitting`): approximate.
    f_scale : float
        The robust loss's soft margin between inliers and outliers, in units of the weighted
        residual (``r/sigma``; with no sigma, of ``r``: e.g. 0.02 for 1 % scatter with
        ``"log"``). Default 1.

    Returns
    -------
    xarray.Dataset
        Dimension ``observation``: ``shear_rate``, ``shear_stress`` (measured),
        ``fitted_shear_stress`` and ``residual`` (unweighted; with ``sigma``, also ``sigma``
        and ``weighted_residual`` ``residual/sigma``). Dimension ``parameter`` (the free names,
        twin ``parameter2``; coordinate ``parameter_units``): ``estimate``, ``standard_error``,
        ``at_bound`` (1 where the estimate sits on a bound of its parameter, where the
        standard error means little: on it to 1e-6, or the unconstrained Gauss-Newton step
        heading for it and ending on it, beyond it or within 2 SE of it; independent of units,
        see :mod:`solderpaste.core.fitting`),
        ``covariance`` (``s^2 (J^T J)^+``, ``s^2 = SSR/(m - p)``, on the parameters the data
        determine; NaN only in the rows and columns of one they do not) and ``correlation``.
        Attributes: the fitted curve's provenance (``model_kind``, ``model_name``,
        ``model_parameters``), ``free_parameters``, ``fixed_parameters`` (JSON),
        ``residuals``, ``rms_residual``, ``cost``, ``nfev``, ``n_observations``,
        ``degrees_of_freedom`` (``m - p``), ``reduced_chi_square`` (``SSR/(m - p)``),
        ``aic``, ``bic`` (Gaussian, ``m ln(SSR/m) + 2p`` and ``+ p ln m``; SSR of the
        weighted residuals ``r_i/sigma_i``), ``success`` (0/1: the optimiser converged *and*
        the solution is stationary), ``message``, ``weighted`` (0/1: sigma given),
        ``absolute_sigma`` (0/1), ``loss``, ``f_scale``, ``standard_error_method``.

    Warns
    -----
    FitConvergenceWarning
        (:mod:`solderpaste.core.fitting`, a ``SeriesConvergenceWarning``) when the fit did not
        converge or is not stationary.
    FitWarning
        (its base) when the data do not determine a parameter, a standard error exceeds ten
        times its estimate, or two estimates are correlated beyond ``|r| > 0.99``.

    Raises
    ------
    ParameterError
        Bad data (shapes differ, non-finite values, a rate of 0, a stress whose sign is not
        its rate's, values <= 0 with ``residuals="log"``), a ``sigma`` not finite and > 0 or
        of another shape, an unknown ``loss``, ``f_scale <= 0``, a non-bool
        ``absolute_sigma``, unknown or non-float names in
        ``free``, no more points than free parameters, or a solution the curve refuses (e.g.
        a Carreau start with ``eta_0 < eta_inf`` and ``n > 1``, where every trial nearby is
        refused too): the message names the values and what to change.

    Examples
    --------
    >>> import numpy as np
    >>> from solderpaste.rheology.flow_curves import CassonCurve
    >>> rate = np.geomspace(0.1, 100.0, 12)
    >>> stress = CassonCurve(yield_stress=300.0, infinite_shear_viscosity=20.0).shear_stress(rate)
    >>> result = fit(CassonCurve(), rate, stress)
    >>> [round(float(v), 6) for v in result.estimate.values]
    [300.0, 20.0]
    """
    import xarray as xr
    from scipy.optimize import least_squares

    curve = _curve(curve)
    if residuals not in RESIDUALS:
        from solderpaste.core.errors import one_of

        raise ParameterError(f"fit: residuals = {residuals!r} is not allowed; "
                             f"{one_of(str(residuals), RESIDUALS)}")
    x, y, shape = _data(shear_rate, shear_stress, residuals)
    from solderpaste.core.fitting import check_loss, check_sigma

    res_units = "1" if residuals == "log" else "Pa"
    weights = check_sigma(sigma, shape, units=res_units, data="shear_stress")
    loss, f_scale, absolute_sigma = check_loss(loss, f_scale, absolute_sigma)
    specs = {p.name: p for p in curve.parameters}
    allowed = [name for name, p in specs.items() if p.kind == "float" and p.fittable]
    free = default_free(curve) if free is None else ([free] if isinstance(free, str)
                                                     else list(free))
    if not free:
        raise ParameterError(f"fit: free = [] is not allowed; name at least one of "
                             f"{', '.join(map(repr, allowed))}.")
    for name in free:
        if not isinstance(name, str) or name not in allowed:
            why = (f"parameter {name!r} of {curve._owner()} is not a real number"
                   if name in specs else f"{curve._owner()} has no parameter {name!r}")
            raise ParameterError(f"fit: free = {free!r} is not allowed; {why}. Free names can "
                                 f"be {', '.join(map(repr, allowed))}."
                                 + did_you_mean(str(name), allowed))
    if len(set(free)) != len(free):
        raise ParameterError(f"fit: free = {free!r} is not allowed; a name is repeated.")
    start = dict(start or {})
    for name in start:
        if name not in free:
            raise ParameterError(f"fit: start names {name!r}, which is not a free parameter "
                                 f"({', '.join(free)}).")
    m, p = x.size, len(free)
    if m <= p:
        raise ParameterError(f"fit: {m} data points are too few for {p} free parameters "
                             f"({', '.join(free)}); a fit with standard errors needs more points "
                             "than parameters.")
    lower, upper, x0 = [], [], []
    for name in free:
        lo, hi = specs[name].closed_bounds()
        value = float(start.get(name, curve.params[name]))
        specs[name].validate(value, f"fit: start of {curve._owner()}")
        lower.append(lo)
        upper.append(hi)
        x0.append(min(max(value, lo), hi))
    fixed = {k: v for k, v in curve.params.items() if k not in free}
    target = np.log(y) if residuals == "log" else y
    scale = 1.0 if residuals == "log" else float(np.sqrt(np.mean(y * y)))
    wscale = scale if weights is None else float(np.sqrt(np.mean(
        (1.0 / weights if residuals == "log" else y / weights) ** 2)))
    # an inadmissible trial (one the curve refuses, e.g. Carreau with eta_0 < eta_inf and
    # n > 1) is far off: a large finite residual steers away, as for tau <= 0
    penalty = np.full(m, 745.0 if residuals == "log" else 1e3 * max(scale, 1.0))

    def evaluate(theta):
        trial = curve.replace(**dict(zip(free, (float(t) for t in theta))))
        return trial, np.asarray(trial.shear_stress(x), dtype=float)

    def model_residuals(theta):
        try:
            tau = evaluate(theta)[1]
        except ParameterError:
            return penalty
        if residuals == "log":
            with np.errstate(divide="ignore"):
                # a trial that gives tau <= 0 is far off: a large finite residual steers away
                return np.where(tau > 0, np.log(np.where(tau > 0, tau, 1.0)), -745.0) - target
        return tau - target

    from solderpaste.core.fitting import assess, goodness, linearised, weighting_attrs

    if weights is None:
        objective = model_residuals
    else:
        def objective(theta):
            return model_residuals(theta) / weights

    result = least_squares(objective, np.array(x0), jac="3-point",
                           bounds=(np.array(lower), np.array(upper)), x_scale="jac",
                           method="trf", max_nfev=max_nfev, loss=loss, f_scale=f_scale)
    try:
        fitted_curve, tau_fit = evaluate(result.x)
    except ParameterError as exc:
        from solderpaste.core.fitting import FitFailedError

        found = ", ".join(f"{n} = {float(v):.6g}" for n, v in zip(free, result.x))
        raise FitFailedError(
            f"fit: {curve._owner()} has no admissible least-squares solution from this start: "
            f"the optimiser stopped at {found}, which the curve refuses ({exc}). Start from "
            "values the curve accepts, nearer the data (start={...}), or fix a parameter "
            "(free=[...]).") from None
    with np.errstate(divide="ignore"):
        res = target - (np.log(tau_fit) if residuals == "log" else tau_fit)
    if loss != "linear":
        result_se = linearised(result, objective, lower, upper, loss, f_scale)
    else:
        result_se = result
    found = assess(result_se, free, lower, upper, curve._owner(), scale=wscale,
                   absolute_sigma=absolute_sigma)
    cov = found["covariance"]
    if weights is None and loss == "linear":
        ssr = ssr_w = found["ssr"]
    else:
        ssr = float(res @ res)
        ssr_w = ssr if weights is None else float((res / weights) @ (res / weights))
    names = np.array(free, dtype=str)
    units = np.array([specs[n].units for n in free], dtype=str)
    at_bound = found["at_bound"]
    ds = xr.Dataset(
        data_vars={
            "shear_rate": ("observation", x, {"units": "1/s", "long_name": "shear rate"}),
            "shear_stress": ("observation", y,
                             {"units": "Pa", "long_name": "measured shear stress"}),
            "fitted_shear_stress": ("observation", tau_fit,
                                    {"units": "Pa",
                                     "long_name": "shear stress of the fitted flow curve"}),
            "residual": ("observation", res, {
                "units": res_units,
                "long_name": ("ln measured minus ln fitted shear stress" if residuals == "log"
                              else "measured minus fitted shear stress")}),
            "estimate": ("parameter", result.x.astype(float),
                         {"long_name": "least-squares estimate of the free parameter"}),
            "standard_error": ("parameter", np.sqrt(np.diag(cov)),
                               {"long_name": "standard error of the estimate"}),
            "at_bound": ("parameter", at_bound,
                         {"units": "1", "long_name": "estimate on a bound of its parameter"}),
            "covariance": (("parameter", "parameter2"), cov,
                           {"long_name": "covariance of the estimates, s^2 (J^T J)^+",
                            "description": "NaN in the rows of a parameter the data do not "
                                           "determine"}),
            "correlation": (("parameter", "parameter2"), found["correlation"],
                            {"units": "1", "long_name": "correlation of the estimates"}),
        },
        coords={"parameter": ("parameter", names, {"long_name": "free parameter"}),
                "parameter2": ("parameter2", names.copy(), {"long_name": "free parameter"}),
                "parameter_units": ("parameter", units,
                                    {"long_name": "units of the free parameter"})},
    )
    if weights is not None:
        ds["sigma"] = ("observation", weights, {
            "units": res_units, "long_name": "standard deviation of the residual",
            "description": "relative error of the stress" if residuals == "log" else
                           "error of the stress"})
        ds["weighted_residual"] = ("observation", res / weights, {
            "units": "1", "long_name": "residual / sigma"})
    if len(set(units.tolist())) == 1:  # one unit for all: say it on the variables too
        for var in ("estimate", "standard_error"):
            ds[var].attrs["units"] = str(units[0])
    ds.attrs.update(fitted_curve.to_attrs())
    ds.attrs.update({
        "fit_method": f"scipy.optimize.least_squares (trf) on {residuals} residuals of the "
                      "shear stress",
        "free_parameters": json.dumps(free),
        "fixed_parameters": json.dumps(fixed, sort_keys=True),
        "residuals": residuals,
        "rms_residual": math.sqrt(ssr / m),
        "cost": float(result.cost),
        "nfev": int(result.nfev),
        "n_observations": m,
        "degrees_of_freedom": m - p,
        **goodness(ssr_w, m, p),
        "success": found["success"],
        "message": found["message"],
        **weighting_attrs(weights is not None, absolute_sigma, loss, f_scale),
    })
    return ds

