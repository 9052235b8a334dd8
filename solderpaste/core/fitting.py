"""What the least-squares fits share: covariance, the at-bound flag, the checks and warnings.

:func:`solderpaste.viscosity.fit.fit` and :func:`solderpaste.rheology.fit.fit` both minimise a
sum of squared residuals with :func:`scipy.optimize.least_squares` inside the parameters'
bounds; :func:`assess` turns the optimiser's result into what both report:

- the covariance ``s^2 (J^T J)^+`` on the subspace of parameters the data determine, NaN only
  in the rows and columns of a parameter they do not (a Jacobian column of zeros: the model
  does not depend on it; or a direction of the parameters along which the residuals do not
  change, e.g. two parameters that enter only as a product);
- the at-bound flag, independent of the parameters' units: an estimate within
  ``1e-6 max(|bound|, |estimate|)`` of a bound, or whose unconstrained Gauss-Newton step from
  the solution ends that near the bound or beyond it (the least-squares minimum lies there)
  or, heading for it (by at least 1e-3 of the distance), within 2 SE of it, or that the
  optimiser reports as pressed on a bound;
- stationarity, measured without units: the cosine between each Jacobian column and the
  residual vector (``|g_i| / (||J_i|| ||r||)`` with ``g = J^T r``) must be below
  :data:`STATIONARY_COSINE` for a parameter inside its bounds (and point out of the box for one
  on a bound), unless the part of the residuals it could remove is below 1e-6 of the data's
  scale (rms; an exact fit stops there on the optimiser's tolerance); ``success`` is 1 only
  when the optimiser stopped on a tolerance *and* this holds (a fit stuck where the Jacobian
  vanishes stops "successfully" after a few evaluations);
- a :class:`FitConvergenceWarning` for no convergence or a stop short of stationarity, and a
  :class:`FitWarning` for a parameter the data do not determine, a standard error ten times
  the estimate, or two estimates correlated beyond ``|r| > 0.99``.

Weighted and robust fits share the checks of :func:`check_sigma` and :func:`check_loss`: the
residuals are divided by the per-point standard deviation ``sigma`` (``r_i / sigma_i``, the
"weighted residuals"), and ``absolute_sigma`` chooses, as in
:func:`scipy.optimize.curve_fit`, between the covariance scaled by the reduced chi-square
(``s^2 = SSR_w/(m - p)``) and ``s^2 = 1`` (sigma taken as absolute). With a robust ``loss``
(``soft_l1``, ``huber``, ``cauchy``, ``arctan``, passed to
:func:`scipy.optimize.least_squares` with ``f_scale``) :func:`linearised` builds the
linearised weighted problem at the robust solution: rows scaled by ``sqrt(rho'(z_i))``,
``z_i = (r_i/(sigma_i f_scale))^2``, the weights of iteratively reweighted least squares, whose
gradient is the robust cost's; its covariance ``s^2 (J_w^T J_w)^+`` is an approximation.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from solderpaste.core.errors import ParameterError
from solderpaste.core.resistance import SeriesConvergenceWarning

__all__ = ["FitConvergenceWarning", "FitFailedError", "FitWarning", "LOSSES",
           "STATIONARY_COSINE", "assess", "check_loss", "check_sigma", "covariance", "goodness",
           "linearised", "weighting_attrs"]

#: The losses of :func:`scipy.optimize.least_squares` a fit accepts (``linear``: least squares).
LOSSES = ("linear", "soft_l1", "huber", "cauchy", "arctan")

#: Largest ``|g_i| / (||J_i|| ||r||)`` at a solution inside the bounds (a least-squares minimum
#: has 0; the optimiser's ``ftol`` stop leaves about 1e-5 on the fits of the test suite).
STATIONARY_COSINE = 1e-3
#: Singular values of the column-scaled Jacobian below this fraction of the largest are
#: directions the data do not determine (a 3-point finite difference is good to ~1e-10).
RANK_RTOL = 1e-9
#: A standard error above this multiple of ``|estimate|`` is warned about.
SE_RATIO = 10.0
#: A correlation of two estimates beyond this is warned about.
CORRELATION = 0.99


class FitWarning(UserWarning):
    """A least-squares fit whose estimates the data do not pin down (a parameter undetermined,
    a standard error far above its estimate, two estimates almost perfectly correlated), or
    whose data look wrong; the base of :class:`FitConvergenceWarning`."""


class FitConvergenceWarning(FitWarning, SeriesConvergenceWarning):
    """A least-squares fit that did not converge, stopped short of a stationary point, or
    found no admissible solution: also a
    :class:`~solderpaste.core.resistance.SeriesConvergenceWarning`, the package's category for
    a computation that stopped short of its aim."""


class FitFailedError(ParameterError):
    """A fit whose optimiser ended where the model refuses its parameters (no admissible
    least-squares solution from the start given); the message names the values."""


def covariance(jac: np.ndarray, s2: float) -> tuple[np.ndarray, np.ndarray]:
    """``s2 (J^T J)^+`` on the parameters the data determine, and which they do not.

    Parameters
    ----------
    jac : ndarray, shape (m, p)
        Jacobian of the residuals at the solution.
    s2 : float
        Residual variance ``SSR / (m - p)``.

    Returns
    -------
    cov : ndarray, shape (p, p)
        The covariance; NaN in the rows and columns of an undetermined parameter.
    undetermined : ndarray of bool, shape (p,)
        True for a parameter along which (alone or with others) the residuals do not change.
    """
    jac = np.asarray(jac, dtype=float)
    p = jac.shape[1]
    cov = np.full((p, p), np.nan)
    bad = ~np.isfinite(jac).all(axis=0)
    norms = np.linalg.norm(np.where(np.isfinite(jac), jac, 0.0), axis=0)
    top = norms[~bad].max() if (~bad).any() else 0.0
    bad |= norms <= top * 1e-300 if top > 0 else np.ones(p, dtype=bool)
    while True:
        keep = np.flatnonzero(~bad)
        if keep.size == 0:
            return cov, bad
        scaled = jac[:, keep] / norms[keep]  # unit columns: the rank test has no units
        _, sv, vt = np.linalg.svd(scaled, full_matrices=False)
        null = sv <= sv[0] * RANK_RTOL
        if not null.any() and sv.size == keep.size:
            break
        weights = np.abs(vt[null]).max(axis=0) if null.any() else np.zeros(keep.size)
        # the parameters that take part in a null direction (every one, if none stands out)
        part = weights >= 1e-2 * weights.max() if weights.max() > 0 else np.ones(keep.size,
                                                                                 dtype=bool)
        bad[keep[part]] = True
    vs = vt.T / sv
    sub = s2 * (vs @ vs.T) / np.outer(norms[keep], norms[keep])
    cov[np.ix_(keep, keep)] = sub
    return cov, bad


def _at_bound(x, lower, upper, se, active, step) -> np.ndarray:
    flag = np.asarray(active) != 0
    for i, (xi, lo, hi) in enumerate(zip(x, lower, upper)):
        tiny = 1e-6 * max(abs(lo) if math.isfinite(lo) else 0.0,
                          abs(hi) if math.isfinite(hi) else 0.0, abs(xi))
        for bound, dist, toward in ((lo, xi - lo, -step[i]), (hi, hi - xi, step[i])):
            if not math.isfinite(bound):
                continue
            # on it; or the unconstrained minimum the Gauss-Newton step predicts is on it,
            # beyond it, or within 2 SE of it with the step heading for it (a parameter the
            # data hardly determine, far off with a huge SE and no step, is not "at" it)
            heading = toward > 0 and toward >= 1e-3 * dist
            if (dist <= tiny or dist - toward <= tiny
                    or (heading and math.isfinite(se[i]) and dist - toward <= 2.0 * se[i])):
                flag[i] = True
    return flag.astype(np.int8)


def check_sigma(sigma: Any, shape: tuple[int, ...], *, what: str = "fit",
                units: str = "1", data: str = "the data") -> np.ndarray | None:
    """The per-point standard deviations ``sigma``, flattened to the data's size (None: none).

    Parameters
    ----------
    sigma : float or array_like, optional
        A scalar (every point the same) or an array of ``shape``; every value finite and > 0.
    shape : tuple of int
        The shape of the data (before flattening).
    what : str
        The caller, at the head of the message.
    units : str
        The residuals' units, for the message.
    data : str
        What the data are called, for the message.

    Raises
    ------
    ParameterError
        A non-numeric sigma, one of another shape, or a value not finite and > 0.
    """
    if sigma is None:
        return None
    if isinstance(sigma, (bool, np.bool_)):
        raise ParameterError(f"{what}: sigma = {sigma!r} is not allowed; give the standard "
                             f"deviation of each residual [{units}]: a number > 0 or an array "
                             f"of {data}'s shape {shape}.")
    try:
        s = np.asarray(sigma, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ParameterError(f"{what}: sigma = {sigma!r} is not allowed; it must be a real "
                             f"number > 0 or an array of them [{units}] ({exc}).") from None
    size = int(np.prod(shape))
    if s.ndim == 0:
        s = np.full(size, float(s))
    elif s.shape != tuple(shape):
        raise ParameterError(f"{what}: sigma (shape {s.shape}) is not allowed; give one "
                             f"standard deviation [{units}] per point, an array of {data}'s "
                             f"shape {tuple(shape)}, or a scalar for all.")
    s = s.ravel()
    bad = ~(np.isfinite(s) & (s > 0.0))
    if bad.any():
        i = int(np.argmax(bad))
        raise ParameterError(f"{what}: sigma = {float(s[i])!r} (point {i}) is not allowed; "
                             f"every standard deviation must be finite and > 0 [{units}] "
                             "(leave a point out rather than give it sigma = 0 or inf).")
    return s


def check_loss(loss: Any, f_scale: Any, absolute_sigma: Any, *,
               what: str = "fit") -> tuple[str, float, bool]:
    """Check ``loss`` (one of :data:`LOSSES`), ``f_scale`` (finite, > 0) and
    ``absolute_sigma`` (a bool), naming a bad value; returns them."""
    from solderpaste.core.errors import one_of

    if not isinstance(loss, str) or loss not in LOSSES:
        raise ParameterError(f"{what}: loss = {loss!r} is not allowed; "
                             f"{one_of(str(loss), LOSSES)}")
    if (isinstance(f_scale, (bool, np.bool_)) or not isinstance(f_scale, (int, float,
                                                                           np.number))
            or not (math.isfinite(float(f_scale)) and float(f_scale) > 0.0)):
        raise ParameterError(f"{what}: f_scale = {f_scale!r} is not allowed; the soft margin "
                             "between inliers and outliers, in units of the weighted residual, "
                             "must be a finite number > 0 (e.g. 1 with sigma given).")
    if not isinstance(absolute_sigma, (bool, np.bool_)):
        raise ParameterError(f"{what}: absolute_sigma = {absolute_sigma!r} is not allowed; it "
                             "must be True (sigma is absolute: the covariance is not scaled) "
                             "or False (scaled by the reduced chi-square).")
    return loss, float(f_scale), bool(absolute_sigma)


def _rho_prime(z: np.ndarray, loss: str) -> np.ndarray:
    """``rho'(z)`` of scipy's losses (``z = (f/f_scale)^2``): the IRLS weights, in (0, 1]."""
    if loss == "soft_l1":
        return 1.0 / np.sqrt(1.0 + z)
    if loss == "huber":
        return np.where(z <= 1.0, 1.0, 1.0 / np.sqrt(np.maximum(z, 1.0)))
    if loss == "cauchy":
        return 1.0 / (1.0 + z)
    if loss == "arctan":
        return 1.0 / (1.0 + z * z)
    return np.ones_like(z)


def linearised(result: Any, fun: Any, lower: Sequence[float], upper: Sequence[float],
               loss: str, f_scale: float) -> Any:
    """The linearised weighted problem at a robust solution, for :func:`assess`.

    The Jacobian ``J`` of the weighted residuals ``f`` at ``result.x`` (3-point, as the fit's)
    and both scaled by ``sqrt(rho'(z))``, ``z = (f/f_scale)^2``: the weighted least-squares
    problem whose solution is the robust one (``J_w^T f_w = J^T rho' f``, the robust cost's
    gradient), so its covariance ``s^2 (J_w^T J_w)^+`` approximates the estimates'.

    Parameters
    ----------
    result : scipy.optimize.OptimizeResult
        The robust ``least_squares`` result.
    fun : callable
        The weighted residuals of the parameters.
    lower, upper : sequence of float
        The bounds.
    loss : str
        The robust loss (one of :data:`LOSSES` other than ``linear``).
    f_scale : float
        Its soft margin.

    Returns
    -------
    scipy.optimize.OptimizeResult
        ``result`` with ``fun`` and ``jac`` replaced by the scaled ones, and ``irls_weight``.
    """
    from scipy.optimize import OptimizeResult, least_squares

    # max_nfev = 1: the residuals and Jacobian at the solution, with no step taken
    at = least_squares(fun, np.asarray(result.x, dtype=float), jac="3-point",
                       bounds=(np.asarray(lower, dtype=float), np.asarray(upper, dtype=float)),
                       x_scale="jac", method="trf", max_nfev=1)
    f = np.asarray(at.fun, dtype=float)
    w = _rho_prime((f / f_scale) ** 2, loss)
    root = np.sqrt(w)
    out = OptimizeResult(dict(result))
    out["fun"] = root * f
    out["jac"] = root[:, None] * np.asarray(at.jac, dtype=float)
    out["irls_weight"] = w
    return out


def assess(result: Any, names: Sequence[str], lower: Sequence[float],
           upper: Sequence[float], owner: str, *, scale: float = 1.0, what: str = "fit",
           stacklevel: int = 3, absolute_sigma: bool = False) -> dict[str, Any]:
    """Covariance, at-bound flags, success and warnings of a ``least_squares`` result.

    Parameters
    ----------
    result : scipy.optimize.OptimizeResult
        The optimiser's result (``x``, ``fun``, ``jac``, ``status``, ``active_mask``,
        ``message``).
    names : sequence of str
        The free parameters, in the order of ``result.x``.
    lower, upper : sequence of float
        Their bounds (``-inf``/``inf`` where unbounded).
    owner : str
        What was fitted, for the warning (e.g. ``"flow curve 'casson'"``).
    scale : float
        Typical size of the fitted quantity (1 for residuals of a logarithm): a gradient whose
        removable part of the residuals is below ``1e-6 scale`` (rms) is not called a stop
        short of the solution (an exact fit ends so on the optimiser's tolerance).
    what : str
        The caller, at the head of the warning (``"fit"``).
    stacklevel : int
        Of the warning, counted from the caller of :func:`assess`'s caller.
    absolute_sigma : bool
        True: the covariance is ``(J^T J)^+`` (the residuals are weighted by absolute
        standard deviations); False: ``s^2 (J^T J)^+`` with ``s^2 = SSR/(m - p)``.

    Returns
    -------
    dict
        ``covariance``, ``standard_error``, ``correlation`` (ndarrays), ``at_bound`` (int8),
        ``undetermined`` (names), ``stationary`` (bool), ``success`` (0/1), ``message`` (the
        optimiser's, with what the checks found appended), ``ssr``, ``dof`` (``m - p``),
        ``stops`` and ``problems`` (lists of str: the clauses of the two warnings).
    """
    import warnings

    x = np.asarray(result.x, dtype=float)
    r = np.asarray(result.fun, dtype=float)
    jac = np.asarray(result.jac, dtype=float)
    m, p = r.size, x.size
    ssr = float(r @ r)
    dof = m - p
    s2 = 1.0 if absolute_sigma else (ssr / dof if dof > 0 else math.nan)
    cov, undetermined = covariance(jac, s2)
    se = np.sqrt(np.diag(cov))
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = cov / np.outer(se, se)
    # the unconstrained Gauss-Newton step from the solution (minimum-norm where J is deficient)
    step = -(np.linalg.pinv(jac, rcond=RANK_RTOL) @ r) if np.isfinite(jac).all() else \
        np.zeros(p)
    at_bound = _at_bound(x, lower, upper, se, getattr(result, "active_mask", np.zeros(p)),
                         step)
    grad = jac.T @ r
    norms = np.linalg.norm(jac, axis=0)
    rnorm = math.sqrt(ssr)
    stuck = []
    for i, name in enumerate(names):
        if rnorm == 0.0 or norms[i] == 0.0 or not math.isfinite(grad[i]):
            continue
        cosine = abs(grad[i]) / (norms[i] * rnorm)
        # what a step along it could still remove, as an rms residual: below 1e-6 of the data's
        # scale it is the optimiser's tolerance at work on a (nearly) exact fit, not a stop
        if cosine <= STATIONARY_COSINE or cosine * rnorm <= 1e-6 * scale * math.sqrt(m):
            continue
        # on a bound the cost may still fall outward (grad > 0: it falls as x decreases)
        on_lower = x[i] - lower[i] <= upper[i] - x[i]
        if at_bound[i] and (grad[i] > 0) == on_lower:
            continue
        stuck.append(f"{name} (gradient cosine {cosine:.2g})")
    converged = int(result.status) > 0
    stationary = not stuck
    success = int(converged and stationary)
    problems, stops = [], []
    if not converged:
        stops.append(f"the optimiser did not converge ({str(result.message).rstrip('.')}, "
                        f"nfev = {int(result.nfev)}); raise max_nfev or give starting values "
                        "nearer the data")
    elif not stationary:
        stops.append("the optimiser stopped where the residuals still fall along "
                        f"{', '.join(stuck)} (not a least-squares solution: success = 0); "
                        "give other starting values")
    gone = [n for n, u in zip(names, undetermined) if u]
    if gone:
        problems.append(f"the data do not determine {', '.join(gone)} (the residuals do not "
                        "change along it; standard error NaN): fix it, or fit data that depend "
                        "on it")
    big = [f"{n} = {x[i]:.3g} +- {se[i]:.3g}" for i, n in enumerate(names)
           if not at_bound[i] and math.isfinite(se[i]) and se[i] > SE_RATIO * abs(x[i])]
    if big:
        problems.append(f"standard error above {SE_RATIO:g} times the estimate: "
                        f"{', '.join(big)} (the data hardly determine it)")
    pairs = [f"{names[i]} and {names[j]} (r = {corr[i, j]:.4f})"
             for i in range(p) for j in range(i + 1, p)
             if math.isfinite(corr[i, j]) and abs(corr[i, j]) > CORRELATION]
    if pairs:
        problems.append(f"estimates correlated beyond |r| > {CORRELATION:g}: "
                        f"{', '.join(pairs)} (the data determine a combination of them, not "
                        "each; consider fixing one)")
    message = str(result.message)
    if not stationary and converged:
        message += " (but not stationary: " + ", ".join(stuck) + ")"
    if stops:
        warnings.warn(f"{what}: {owner}: " + "; ".join(stops) + ".", FitConvergenceWarning,
                      stacklevel=stacklevel)
    if problems:
        warnings.warn(f"{what}: {owner}: " + "; ".join(problems) + ".", FitWarning,
                      stacklevel=stacklevel)
    return {"covariance": cov, "standard_error": se, "correlation": corr,
            "at_bound": at_bound, "undetermined": gone, "stationary": stationary,
            "success": success, "message": message, "ssr": ssr, "dof": dof,
            "stops": stops, "problems": problems}


def goodness(ssr: float, m: int, p: int) -> dict[str, float]:
    """Goodness-of-fit numbers comparable across models fitted to the same data.

    ``SSR`` is the sum of the squared weighted residuals ``(r_i/sigma_i)^2`` (``sigma = 1``
    for an unweighted fit): ``reduced_chi_square = SSR/(m - p)`` (the residual variance
    ``s^2``; about 1 for a right model and right sigma), and the Gaussian
    information criteria ``AIC = m ln(SSR/m) + 2p`` and ``BIC = m ln(SSR/m) + p ln m`` (lower
    is better; only differences between models mean anything). ``-inf`` for an exact fit.
    """
    with np.errstate(divide="ignore"):
        base = m * float(np.log(ssr / m)) if m > 0 else math.nan
    return {"reduced_chi_square": ssr / (m - p) if m > p else math.nan,
            "aic": base + 2.0 * p, "bic": base + p * math.log(m)}


def weighting_attrs(weighted: bool, absolute_sigma: bool, loss: str,
                     f_scale: float) -> dict[str, Any]:
    """What a fit's weighting and loss were, and how its standard errors were found."""
    how = ("(J_w^T J_w)^+ (sigma absolute)" if absolute_sigma else
           "s^2 (J_w^T J_w)^+, s^2 = SSR_w/(m - p)")
    if loss != "linear":
        how += (f" of the linearised weighted problem at the robust ({loss}) solution, rows "
                "weighted by sqrt(rho'): approximate")
    return {"weighted": int(weighted), "absolute_sigma": int(absolute_sigma), "loss": loss,
            "f_scale": f_scale, "standard_error_method": how,
            "goodness_of_fit": "reduced_chi_square, aic and bic from the weighted residuals "
                               "r/sigma (sigma = 1 when not given)"}
