"""Least-squares fits of viscosity models to measured relative viscosities.

:func:`fit` adjusts any subset of a model's float parameters, and the maximum solid fraction
``phi_m``, to measurements of ``eta_r`` against ``phi``. The residuals are those of
``ln eta_r``: measurement errors of viscosity are multiplicative (a few per cent of the value,
across decades of ``eta_r``), so in the logarithm they are homoscedastic and every point weighs
the same; in ``eta_r`` itself the few points nearest ``phi_m`` would dominate the fit.
Readings of unequal precision (e.g. 15 % scatter near ``phi_m``, 1 % in the dilute range) are
weighted with ``sigma``, the relative error of each ``eta_r``, and outliers tamed with a robust
``loss``; see :func:`fit`.

scipy.optimize and xarray are imported only when :func:`fit` is called.
"""

from __future__ import annotations

import json
import math
import numbers
import warnings
from typing import Any

import numpy as np

from solderpaste.core.errors import ParameterError, did_you_mean
from solderpaste.core.viscosity import ViscosityModel

__all__ = ["fit"]

PHI_M = "phi_m"


def _model(model: Any) -> ViscosityModel:
    if isinstance(model, ViscosityModel):
        return model
    if isinstance(model, str):
        from solderpaste.core.registry import get_registry

        return get_registry().load("viscosity", model)
    raise ParameterError(
        f"fit: model = {model!r} is not allowed; give a viscosity model instance or the "
        "registry name of one (e.g. 'modified-n')."
    )


def _data(phi: Any, eta_r: Any) -> tuple[np.ndarray, np.ndarray]:
    try:
        x = np.asarray(phi, dtype=float)
        y = np.asarray(eta_r, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ParameterError(
            f"fit: phi and eta_r must be arrays of real numbers ({exc})."
        ) from None
    if x.shape != y.shape:
        raise ParameterError(
            f"fit: phi (shape {x.shape}) and eta_r (shape {y.shape}) must have the same shape: "
            "one measured relative viscosity per solid fraction."
        )
    x, y = x.ravel(), y.ravel()
    bad = ~np.isfinite(x)
    if bad.any():
        raise ParameterError(f"fit: phi = {float(x[bad][0])!r} is not allowed; every solid "
                             "fraction must be a finite number.")
    bad = ~(np.isfinite(y) & (y > 0.0))
    if bad.any():
        raise ParameterError(
            f"fit: eta_r = {float(y[bad][0])!r} (at phi = {float(x[bad][0])!r}) is not allowed; "
            "every measured relative viscosity must be finite and > 0 (the fit is on ln eta_r)."
        )
    low = y < 1.0
    if low.any():
        import warnings

        from solderpaste.core.fitting import FitWarning

        warnings.warn(
            f"fit: eta_r < 1 at {int(low.sum())} of {y.size} points (e.g. eta_r = "
            f"{float(y[low][0])!r} at phi = {float(x[low][0])!r}): a suspension is no less "
            "viscous than its liquid; were absolute viscosities given instead of relative "
            "ones? Divide them by the liquid's viscosity.", FitWarning, stacklevel=3)
    return x, y


def _clip_start(x0: float, lo: float, hi: float) -> float:
    # least_squares accepts a start on a bound (and moves it strictly inside itself)
    return min(max(x0, lo), hi)


def fit(model, phi, eta_r, *, free, phi_m=None, max_nfev=None, sigma=None,
        absolute_sigma=False, loss="linear", f_scale=1.0):
    """Least-squares fit of a viscosity model's parameters to measured relative viscosity.

    Minimises ``sum (ln eta_r,measured - ln eta_r,model)^2`` (multiplicative measurement
    error, see the module docstring) with :func:`scipy.optimize.least_squares` (trust-region
    reflective, bounded), starting from the model's current parameter values.

    Parameters
    ----------
    model : ViscosityModel or str
        The model, or its registry name (then with its default parameters).
    phi : array_like [1]
        Measured solid volume fractions (any shape; flattened).
    eta_r : array_like [1]
        Measured relative viscosities at ``phi``, same shape, all > 0.
    free : sequence of str
        Names of the parameters to fit: float parameters of ``model`` and/or ``"phi_m"``
        (the maximum solid fraction, bounded to ``(max(phi), 1]``). The others stay fixed.
    phi_m : float [1], optional
        The maximum solid fraction: fixed value when ``"phi_m"`` is not free (required then by
        models that use it), starting value when it is (default ``1.05 max(phi)``, at most 1).
        Given to a model that does not use it (e.g. Einstein's), it is ignored with a warning.
    max_nfev : int, optional
        Most residual evaluations of the optimiser (default: scipy's, ``100 p``).
    sigma : float or array_like [1], optional
        Standard deviation of each residual of ``ln eta_r``: the relative error of each
        measured ``eta_r`` (0.05 for 5 %); a scalar for all points or an array of ``eta_r``'s
        shape, finite and > 0. The fit minimises ``sum (r_i/sigma_i)^2`` (default: every
        ``sigma_i = 1``).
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
        residual (``r/sigma``; with no sigma, of ``ln eta_r``: e.g. 0.02 for 1 % scatter).
        Default 1.

    Returns
    -------
    xarray.Dataset
        Dimension ``observation``: ``solid_fraction``, ``relative_viscosity`` (measured),
        ``fitted_relative_viscosity`` and ``residual`` (``ln`` measured minus ``ln`` fitted,
        unweighted; with ``sigma``, also ``sigma`` and ``weighted_residual``
        ``residual/sigma``).
        Dimension ``parameter`` (string coordinate of the free names, and its twin
        ``parameter2``): ``estimate``, ``standard_error``, ``at_bound``, ``covariance`` and
        ``correlation``. The covariance is ``s^2 (J^T J)^+`` from the Jacobian ``J`` of the
        residuals at the solution with ``s^2 = SSR/(m - p)``, on the parameters the data
        determine; NaN only in the rows and columns of one they do not (see
        :mod:`solderpaste.core.fitting`, which also defines ``at_bound``: 1 where the estimate
        is on a bound of its range, where its standard error means little). Attributes: the
        model's provenance (``model_kind``, ``model_name``, ``model_parameters`` with the
        fitted values), ``fixed_parameters`` (JSON), ``rms_log_residual``, ``cost``, ``nfev``,
        ``n_observations``, ``degrees_of_freedom`` (``m - p``), ``reduced_chi_square``,
        ``aic``, ``bic`` (these three from the weighted residuals ``r_i/sigma_i``),
        ``success`` (0/1: converged *and* stationary), ``message``, ``weighted`` (0/1: sigma
        given), ``absolute_sigma`` (0/1), ``loss``, ``f_scale``, ``standard_error_method``.

    Warns
    -----
    FitConvergenceWarning
        (:mod:`solderpaste.core.fitting`, a ``SeriesConvergenceWarning``) when the fit did not
        converge or is not stationary.
    FitWarning
        (its base) when a parameter is not determined by the data, a standard error exceeds
        ten times its estimate, or two estimates are correlated beyond ``|r| > 0.99``; also
        for ``eta_r < 1`` (absolute viscosities given by mistake?) and an ignored ``phi_m``.

    Raises
    ------
    ParameterError
        Bad data (shapes differ, non-finite values, ``eta_r <= 0``, solid fractions outside
        the model's domain: ``phi < 0``, ``phi = 0`` for an asymptote such as
        Frankel-Acrivos, ``phi`` at or above the model's maximum solid fraction, ``phi > 1``),
        unknown or non-float names in ``free``, a numerical setting in ``free`` (Sudduth's
        ``rtol``), ``phi_m`` and ``crowding_factor`` free together (with ``k`` set the model
        does not depend on ``phi_m``), a model with no float parameter and no
        ``phi_m`` (nothing to fit), ``phi_m`` missing or outside the data, no more data
        points than free parameters, a ``sigma`` not finite and > 0 or of another shape, an
        unknown ``loss``, ``f_scale <= 0`` or a non-bool ``absolute_sigma``. The solid
        fractions are checked before the optimiser starts.

    Examples
    --------
    >>> import numpy as np
    >>> from solderpaste.viscosity.closed_form import ModifiedNModel
    >>> phi = np.linspace(0.05, 0.55, 11)
    >>> eta = ModifiedNModel(n=1.7).relative_viscosity(phi, 0.62)
    >>> result = fit(ModifiedNModel(), phi, eta, free=["n", "phi_m"])
    >>> [round(float(v), 6) for v in result.estimate.values]
    [1.7, 0.62]
    """
    import xarray as xr
    from scipy.optimize import least_squares

    from solderpaste.core.fitting import check_loss, check_sigma

    model = _model(model)
    x, y = _data(phi, eta_r)
    weights = check_sigma(sigma, np.shape(eta_r), data="eta_r")
    loss, f_scale, absolute_sigma = check_loss(loss, f_scale, absolute_sigma)
    if isinstance(free, str):
        free = [free]
    free = list(free)
    specs = {p.name: p for p in model.parameters}
    uses_phi_m = model.uses_max_packing and model._needs_phi_m()
    allowed = [name for name, p in specs.items() if p.kind == "float" and p.fittable]
    allowed += [PHI_M] if uses_phi_m else []
    if not allowed:
        # e.g. a power series: its one parameter is a list, and it has no phi_m
        kinds = {"floats": "a list of numbers", "strs": "a list of strings", "str": "a string",
                 "int": "an integer"}
        has = ", ".join(f"{n!r} ({kinds.get(p.kind, p.kind)})" for n, p in specs.items())
        raise ParameterError(
            f"fit: free = {free!r} is not allowed; {model._owner()} has nothing fit() can "
            "adjust: fit() adjusts real-number parameters and phi_m, and this model has no "
            f"real-number parameter (its parameters: {has or 'none'}) and does not depend on "
            "phi_m. Fit a model with real-number parameters instead (e.g. "
            "'krieger-dougherty' or 'thomas')."
        )
    if not free:
        raise ParameterError(f"fit: free = [] is not allowed; name at least one of "
                             f"{', '.join(map(repr, allowed))}.")
    for name in free:
        if not isinstance(name, str) or name not in allowed:
            if name == PHI_M:
                why = f"{model._owner()} does not depend on phi_m"
            elif name in specs and specs[name].kind == "float":
                why = (f"parameter {name!r} of {model._owner()} is a numerical setting "
                       f"({specs[name].description}), not a property of the suspension; set "
                       "it on the model instead")
            elif name in specs:
                why = f"parameter {name!r} of {model._owner()} is not a real number"
            else:
                why = f"{model._owner()} has no parameter {name!r}"
            raise ParameterError(
                f"fit: free = {free!r} is not allowed; {why}. Free names can be "
                f"{', '.join(map(repr, allowed))}." + did_you_mean(str(name), allowed)
            )
    if len(set(free)) != len(free):
        raise ParameterError(f"fit: free = {free!r} is not allowed; a name is repeated.")
    if PHI_M in free and "crowding_factor" in free:
        raise ParameterError(
            f"fit: free = {free!r} is not allowed; with the crowding factor k set, "
            f"{model._owner()} does not depend on phi_m (k replaces 1/phi_m), so the data "
            "cannot determine both. Free one of 'crowding_factor' and 'phi_m'.")
    if phi_m is not None and (isinstance(phi_m, bool) or not isinstance(phi_m, numbers.Real)):
        raise ParameterError(f"fit: phi_m = {phi_m!r} is not allowed; the maximum solid "
                             "fraction must be a real number in (max(phi), 1].")
    m, p = x.size, len(free)
    if m <= p:
        raise ParameterError(
            f"fit: {m} data points are too few for {p} free parameters ({', '.join(free)}); "
            "a fit with standard errors needs more points than parameters."
        )

    # -- starting point and bounds -------------------------------------------------------------
    phi_max = float(np.max(x))
    _check_fractions(model, x)
    if uses_phi_m:
        if phi_m is None and PHI_M not in free:
            raise ParameterError(
                f"fit: {model._owner()} needs phi_m (the maximum solid fraction); pass "
                "phi_m=... or put 'phi_m' in free."
            )
        if phi_m is not None:
            phi_m = float(phi_m)
            if not (0.0 < phi_m <= 1.0) or (PHI_M not in free and phi_m <= phi_max):
                raise ParameterError(
                    f"fit: phi_m = {phi_m!r} is not allowed; the maximum solid fraction must "
                    f"be in (max(phi), 1] = ({phi_max!r}, 1]."
                )
    elif phi_m is not None:
        from solderpaste.core.fitting import FitWarning

        warnings.warn(f"fit: phi_m = {phi_m!r} is ignored: {model._owner()} does not depend on "
                      "the maximum solid fraction (leave phi_m out).", FitWarning, stacklevel=2)
        phi_m = float(phi_m)
    _check_domain(model, x, phi_m if uses_phi_m else None, free)
    start, lower, upper = [], [], []
    for name in free:
        if name == PHI_M:
            lo, hi = math.nextafter(phi_max, math.inf), 1.0
            if lo > hi:
                raise ParameterError(
                    f"fit: phi = {phi_max!r} is not allowed when fitting phi_m; the solid "
                    "fractions must be below 1."
                )
            x0 = phi_m if phi_m is not None else min(1.05 * phi_max, 1.0)
        else:
            lo, hi = specs[name].closed_bounds()
            x0 = model.params[name]
            if x0 is None:
                if name != "crowding_factor":
                    raise ParameterError(
                        f"fit: parameter {name!r} is unset; give a starting value, e.g. "
                        f"model.replace({name}=...)."
                    )
                # start the crowding factor from 1/phi_m: the Krieger-Dougherty point
                x0 = 1.0 / (phi_m if phi_m is not None else min(1.05 * phi_max, 1.0))
            if name == "crowding_factor":
                hi = min(hi, math.nextafter(1.0 / phi_max, -math.inf)) if phi_max > 0 else hi
        start.append(_clip_start(float(x0), lo, hi))
        lower.append(lo)
        upper.append(hi)
    fixed = {k: v for k, v in model.params.items() if k not in free}
    if uses_phi_m and PHI_M not in free:
        fixed[PHI_M] = phi_m
    log_y = np.log(y)

    def evaluate(theta):
        values = dict(zip(free, (float(t) for t in theta)))
        pm = values.pop(PHI_M, phi_m)
        trial = model.replace(**values) if values else model
        return trial, trial.log_relative_viscosity(x, pm if uses_phi_m else None)

    def residuals(theta):
        return evaluate(theta)[1] - log_y

    from solderpaste.core.fitting import assess, goodness, linearised, weighting_attrs

    if weights is None:
        objective = residuals
    else:
        def objective(theta):
            return residuals(theta) / weights

    result = least_squares(objective, np.array(start), jac="3-point",
                           bounds=(np.array(lower), np.array(upper)), x_scale="jac",
                           method="trf", max_nfev=max_nfev, loss=loss, f_scale=f_scale)
    fitted_model, log_fit = evaluate(result.x)
    res = log_y - log_fit
    result_se = result if loss == "linear" else linearised(result, objective, lower, upper,
                                                           loss, f_scale)
    found = assess(result_se, free, lower, upper, model._owner(),
                   scale=1.0 if weights is None else float(np.sqrt(np.mean(weights ** -2))),
                   absolute_sigma=absolute_sigma)
    cov = found["covariance"]
    if weights is None and loss == "linear":
        ssr = ssr_w = found["ssr"]
    else:
        ssr = float(res @ res)
        ssr_w = ssr if weights is None else float((res / weights) @ (res / weights))

    estimate = result.x.astype(float)
    names = np.array(free, dtype=str)
    units = np.array(["1" if n == PHI_M else specs[n].units for n in free], dtype=str)
    with np.errstate(over="ignore"):
        fitted = np.exp(log_fit)
    ds = xr.Dataset(
        data_vars={
            "solid_fraction": ("observation", x,
                               {"units": "1", "long_name": "solid volume fraction"}),
            "relative_viscosity": ("observation", y,
                                   {"units": "1", "long_name": "measured relative viscosity"}),
            "fitted_relative_viscosity": (
                "observation", fitted,
                {"units": "1", "long_name": "relative viscosity of the fitted model"}),
            "residual": ("observation", res,
                         {"units": "1",
                          "long_name": "ln measured minus ln fitted relative viscosity"}),
            "estimate": ("parameter", estimate,
                         {"long_name": "least-squares estimate of the free parameter"}),
            "standard_error": ("parameter", np.sqrt(np.diag(cov)),
                               {"long_name": "standard error of the estimate"}),
            "at_bound": ("parameter", found["at_bound"],
                         {"units": "1", "long_name": "estimate on a bound of its parameter",
                          "description": "on a bound to 1e-6, or the Gauss-Newton step "
                                         "heading for one and ending on it, beyond it or "
                                         "within 2 SE of it"}),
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
            "units": "1", "long_name": "standard deviation of the residual",
            "description": "relative error of the measured relative viscosity"})
        ds["weighted_residual"] = ("observation", res / weights, {
            "units": "1", "long_name": "residual / sigma"})
    if (units == "1").all():  # the usual case: every free parameter is dimensionless
        for var in ("estimate", "standard_error", "covariance"):
            ds[var].attrs["units"] = "1"
    ds.attrs.update(fitted_model.to_attrs())
    ds.attrs.update({
        "fit_method": "scipy.optimize.least_squares (trf) on residuals of ln eta_r",
        "free_parameters": json.dumps(free),
        "fixed_parameters": json.dumps(fixed, sort_keys=True),
        "rms_log_residual": math.sqrt(ssr / m),
        "cost": float(result.cost),
        "nfev": int(result.nfev),
        "n_observations": m,
        "degrees_of_freedom": m - p,
        **goodness(ssr_w, m, p),
        "success": found["success"],
        "message": found["message"],
        **weighting_attrs(weights is not None, absolute_sigma, loss, f_scale),
    })
    if uses_phi_m and PHI_M not in free:
        ds.attrs["phi_m"] = phi_m
    return ds


def _points(bad: np.ndarray) -> str:
    """``at index 3`` or ``at indices 0, 4, 7, 9, 12 and 2 more`` (of the flattened data)."""
    where = np.flatnonzero(bad)
    listed = ", ".join(str(i) for i in where[:5])
    more = f" and {where.size - 5} more" if where.size > 5 else ""
    return f"at ind{'ex' if where.size == 1 else 'ices'} {listed}{more}"


def _check_fractions(model: ViscosityModel, x: np.ndarray) -> None:
    """Refuse solid fractions that no model allows (``phi < 0``, ``phi > 1``; ``phi = 0`` for
    an asymptote), naming the points, before anything is said of ``phi_m``."""
    owner = model._owner()
    inclusive = model.min_solid_fraction_inclusive
    low = (x < 0.0) if inclusive else (x <= 0.0)
    if low.any():
        if inclusive:
            why = "a solid fraction cannot be negative"
            advice = "correct or remove those measurements"
        else:
            why = (f"{owner} is an asymptote that is undefined at phi = 0 (eta_r = 1 there by "
                   "definition)")
            advice = "leave the phi = 0 points out of the fit"
        allowed = "0 <= phi" if inclusive else "0 < phi"
        raise ParameterError(
            f"fit: phi = {float(x[low][0])!r} is not allowed ({int(low.sum())} of {x.size} "
            f"points), {_points(low)}; the "
            f"measured solid fractions must lie in the domain of {owner}, {allowed}: {why}. "
            f"{advice[0].upper()}{advice[1:]}."
        )
    high = x > 1.0
    if high.any():
        raise ParameterError(
            f"fit: phi = {float(x[high][0])!r} is not allowed ({int(high.sum())} of {x.size} "
            f"points), {_points(high)}; the measured solid fractions must lie in the domain of "
            f"{owner}, phi <= 1: a solid fraction cannot exceed 1; correct or remove those "
            "measurements (were they given in per cent?)."
        )


def _check_domain(model: ViscosityModel, x: np.ndarray, phi_m: float | None, free) -> None:
    """Refuse solid fractions outside ``model``'s domain before the optimiser starts.

    ``phi < max_solid_fraction`` (the bounds ``0 <= phi <= 1`` are checked first, by
    :func:`_check_fractions`). An upper
    limit that the fit itself moves (``phi_m`` or ``crowding_factor`` free) is kept above the
    data by the bounds instead.
    """
    owner = model._owner()
    if PHI_M in free or "crowding_factor" in free:
        return
    limit = model.max_solid_fraction(phi_m)
    if limit is None:
        return  # phi <= 1 is checked by _check_fractions
    limit = float(limit)
    high, allowed = x >= limit, f"phi < {limit!r} (the model's maximum solid fraction)"
    advice = ("put 'crowding_factor' in free or lower it" if model.params.get(
        "crowding_factor") is not None else "give a larger phi_m or put 'phi_m' in free")
    if high.any():
        raise ParameterError(
            f"fit: phi = {float(x[high][0])!r} is not allowed ({int(high.sum())} of {x.size} "
            f"points); the measured solid fractions must lie in the domain of {owner}, "
            f"{allowed}: {advice}."
        )
