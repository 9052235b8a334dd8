"""Superposed steady and oscillatory shear (Jomha et al., thesis 3.2.2, Figure 3.9).

A paste sheared at ``gamma_dot(t) = gamma_dot_0 + gamma_dot_a cos(omega t)`` — the shear rate
under a vibrating squeegee (3.19), with ``gamma_dot_0 = V_0/delta_h`` and
``gamma_dot_a = A omega/delta_h``, or that of an oscillatory strain of amplitude ``gamma_a``
superposed on a steady shear, ``gamma_dot_a = gamma_a omega`` (3.9) — carries, for an inelastic
flow curve ``tau(gamma_dot)``, the mean stress over one period

.. math::

    \\bar\\tau = \\frac{1}{T}\\int_0^T
                 \\tau\\big(\\dot\\gamma_0 + \\dot\\gamma_a\\cos\\omega t\\big)\\,\\mathrm{d}t
               = \\frac{1}{\\pi}\\int_0^\\pi
                 \\tau\\big(\\dot\\gamma_0 + \\dot\\gamma_a\\cos\\theta\\big)\\,\\mathrm{d}\\theta ,

independent of ``omega`` (``cos`` is even about ``theta = pi``, which halves the interval).
Jomha et al. found the mean superposed stress of a shear-thinning CMC solution below the
steady stress ``tau(gamma_dot_0)`` "for most of values of steady shear rates" (Figure 3.9); for
a flow curve concave in the rate, Jensen's inequality gives ``mean < steady`` whenever the rate
keeps its sign (``gamma_dot_a < gamma_dot_0``).

The integrand is not smooth where the rate crosses a kink of the flow curve
(:meth:`~solderpaste.core.flow_curve.FlowCurve.kinks`) — above all where it changes sign,
``cos(theta*) = -gamma_dot_0/gamma_dot_a`` when ``gamma_dot_a > |gamma_dot_0|``: there a
yield stress jumps by ``2 tau_0`` and a power law has a ``|theta - theta*|^n`` cusp. The
quadrature splits ``[0, pi]`` at every such phase (computed as
``2 atan2(sqrt(gamma_dot_a + gamma_dot_0 - k), sqrt(gamma_dot_a - gamma_dot_0 + k))``, accurate
when the crossing is tangential), and evaluates the rate near each split relative to the kink,
``gamma_dot = k - 2 gamma_dot_a sin(theta_k + delta/2) sin(delta/2)``, so that no digits are
lost to cancellation where the integrand is least smooth. Each smooth piece is integrated by

- ``"quad"``: QUADPACK's adaptive Gauss–Kronrod with extrapolation (:func:`scipy.integrate.quad`),
  which copes with the algebraic end-point singularities; accuracy knob ``tolerance``
  (relative), error estimate the sum of QUADPACK's;
- ``"gauss-legendre"``: an ``order``-point Gauss–Legendre rule in ``t`` with
  ``delta = L t^grading`` on the side of a kink, which turns a ``delta^(1/2)`` cusp (Casson)
  into a smooth integrand at ``grading = 2``; accuracy knob ``order``, error estimate the
  difference from the rule of half the order (conservative).

Exact shortcuts: ``gamma_dot_a = 0`` gives ``tau(gamma_dot_0)``; ``gamma_dot_0 = 0`` gives 0,
since the stress is odd in the rate; a negative ``gamma_dot_0`` gives minus the mean at
``|gamma_dot_0|``.
"""

from __future__ import annotations

import functools
import math
import time
from typing import Any, NamedTuple

import numpy as np

from solderpaste.core.errors import ParameterError
from solderpaste.core.flow_curve import FlowCurve

__all__ = ["METHODS", "SuperposedMean", "mean_stress", "phase_breakpoints", "work_precision"]

METHODS = ("quad", "gauss-legendre")


class SuperposedMean(NamedTuple):
    """The mean stress over one period of a superposed shear, with what it cost.

    Attributes
    ----------
    mean_stress : float [Pa]
    error_estimate : float [Pa]
        The quadrature's own estimate of its absolute error.
    wall_time : float [s]
    evaluations : int
        Number of flow-curve evaluations.
    breakpoints : tuple of float [rad]
        The phases in ``[0, pi]`` at which the interval was split (its ends included).
    converged : bool
        False when QUADPACK warned that it could not reach the tolerance.
    """

    mean_stress: float
    error_estimate: float
    wall_time: float
    evaluations: int
    breakpoints: tuple[float, ...]
    converged: bool = True


def _curve(curve: Any) -> FlowCurve:
    if isinstance(curve, FlowCurve):
        return curve
    if isinstance(curve, str):
        from solderpaste.core.registry import get_registry

        return get_registry().load("flow-curve", curve)
    raise ParameterError(f"curve = {curve!r} is not allowed; give a flow curve or the registry "
                         "name of one (e.g. 'casson').")


def _rates(steady_rate: Any, rate_amplitude: Any) -> tuple[float, float]:
    out = []
    for name, value in (("steady_rate", steady_rate), ("rate_amplitude", rate_amplitude)):
        if isinstance(value, bool):
            raise ParameterError(f"{name} = {value!r} must be a real number [1/s].")
        try:
            x = float(value)
        except (TypeError, ValueError):
            raise ParameterError(f"{name} = {value!r} must be a real number [1/s].") from None
        if not math.isfinite(x):
            raise ParameterError(f"{name} = {value!r} is not allowed; it must be finite [1/s].")
        out.append(x)
    if out[1] < 0.0:
        raise ParameterError(f"rate_amplitude = {rate_amplitude!r} is not allowed; the amplitude "
                             "of the oscillatory shear rate must be >= 0 [1/s].")
    return out[0], out[1]


class _Point(NamedTuple):
    theta: float
    rate: float   # the rate there, exact at a kink
    kink: bool


def _points(curve: FlowCurve, g0: float, ga: float) -> list[_Point]:
    """The phases splitting ``[0, pi]``: its ends, the sign change of the rate (always: even
    a smooth curve turns sharply there when its low-rate plateau is narrow) and every crossing
    of a kink of the curve. ``kink`` marks the points where the curve itself is not smooth."""
    kinks = set(float(k) for k in curve.kinks())
    ends = [_Point(0.0, g0 + ga, (g0 + ga) in kinks), _Point(math.pi, g0 - ga, (g0 - ga) in kinks)]
    inner = []
    for k in sorted(kinks | {0.0}):
        s, d = ga + g0 - k, ga - g0 + k  # 1 - cos(theta_k) and 1 + cos(theta_k), times ga
        if s > 0.0 and d > 0.0:
            inner.append(_Point(2.0 * math.atan2(math.sqrt(s), math.sqrt(d)), k, k in kinks))
    points = sorted(ends + inner, key=lambda p: p.theta)
    merged: list[_Point] = []
    for p in points:
        if merged and p.theta <= merged[-1].theta:  # a crossing rounded onto its neighbour
            q = merged[-1]
            merged[-1] = p if p.kink and not q.kink else q
            continue
        merged.append(p)
    return merged


def phase_breakpoints(curve, steady_rate, rate_amplitude) -> tuple[float, ...]:
    """The phases ``theta`` [rad] in ``[0, pi]`` where the quadrature splits the half period:
    ``0``, ``pi``, the phase where the rate ``gamma_dot_0 + gamma_dot_a cos(theta)`` changes
    sign, and every phase at which it crosses a kink of the flow curve.

    Examples
    --------
    >>> from solderpaste.rheology.flow_curves import CassonCurve
    >>> [round(t, 6) for t in phase_breakpoints(CassonCurve(), 1.0, 2.0)]  # cos = -1/2
    [0.0, 2.094395, 3.141593]
    """
    curve = _curve(curve)
    g0, ga = _rates(steady_rate, rate_amplitude)
    return tuple(p.theta for p in _points(curve, abs(g0), ga))


class _Piece(NamedTuple):
    anchor_rate: float    # the rate at the anchor phase
    anchor_theta: float
    direction: int        # +1: delta grows from the anchor towards larger theta; -1: smaller
    length: float
    graded: bool          # the anchor is a kink: grade the nodes towards it


def _pieces(points: list[_Point]) -> list[_Piece]:
    out = []
    for a, b in zip(points[:-1], points[1:]):
        length = b.theta - a.theta
        if length <= 0.0:
            continue
        if a.kink and b.kink:
            half = 0.5 * length
            out.append(_Piece(a.rate, a.theta, 1, half, True))
            out.append(_Piece(b.rate, b.theta, -1, length - half, True))
        elif b.kink:
            out.append(_Piece(b.rate, b.theta, -1, length, True))
        else:
            out.append(_Piece(a.rate, a.theta, 1, length, a.kink))
    return out


def _rate_at(piece: _Piece, ga: float, delta):
    """The rate at ``theta = anchor + direction * delta``, relative to the anchor's rate:
    ``cos(t + e) - cos(t) = -2 sin(t + e/2) sin(e/2)`` keeps full accuracy near a kink."""
    e = piece.direction * delta
    return piece.anchor_rate - 2.0 * ga * np.sin(piece.anchor_theta + 0.5 * e) * np.sin(0.5 * e)


@functools.lru_cache(maxsize=64)
def _nodes(order: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre nodes and weights on [0, 1] (cached: computing them costs more than a
    few flow-curve evaluations)."""
    t, w = np.polynomial.legendre.leggauss(order)
    t, w = 0.5 * (t + 1.0), 0.5 * w
    t.flags.writeable = False
    w.flags.writeable = False
    return t, w


def _gauss_legendre(curve, ga, piece, order, grading):
    t, w = _nodes(int(order))
    if piece.graded and grading != 1.0:
        delta = piece.length * t ** grading
        weight = w * piece.length * grading * t ** (grading - 1.0)
    else:
        delta = piece.length * t
        weight = w * piece.length
    return float(weight @ np.asarray(curve.shear_stress(_rate_at(piece, ga, delta)), dtype=float))


def mean_stress(curve, steady_rate, rate_amplitude, *, method: str = "quad",
                tolerance: float = 1e-10, order: int = 32, grading: float = 2.0,
                limit: int = 200) -> SuperposedMean:
    """Mean stress over one period of ``gamma_dot_0 + gamma_dot_a cos(omega t)`` for a flow
    curve (Jomha et al., Figure 3.9).

    Parameters
    ----------
    curve : FlowCurve or str
        Any flow curve, or its registry name (then with its default parameters).
    steady_rate : float [1/s]
        The steady shear rate ``gamma_dot_0`` (either sign).
    rate_amplitude : float [1/s]
        The amplitude ``gamma_dot_a >= 0`` of the oscillatory shear rate.
    method : {"quad", "gauss-legendre"}
        The quadrature on each smooth piece (see the module docstring).
    tolerance : float [1]
        ``"quad"``: the relative tolerance per piece, in ``[1e-13, 0.1]``.
    order : int
        ``"gauss-legendre"``: the number of nodes per piece, ``>= 2``.
    grading : float [1]
        ``"gauss-legendre"``: the exponent ``p >= 1`` of ``delta = L t^p`` on the side of a
        kink (1: no grading).
    limit : int
        ``"quad"``: the largest number of subintervals per piece.

    Returns
    -------
    SuperposedMean

    Examples
    --------
    >>> from solderpaste.rheology.flow_curves import NewtonianCurve, PowerLawCurve
    >>> round(mean_stress(NewtonianCurve(viscosity=2.0), 3.0, 10.0).mean_stress, 13)  # tau(3)
    6.0
    >>> m = mean_stress(PowerLawCurve(consistency=1.0, power_law_index=0.5), 1.0, 0.5)
    >>> round(m.mean_stress, 10)   # 2F1(-1/4, 1/4; 1; 1/4): below the steady stress 1
    0.9833426508
    """
    curve = _curve(curve)
    g0, ga = _rates(steady_rate, rate_amplitude)
    if method not in METHODS:
        from solderpaste.core.errors import one_of

        raise ParameterError(f"method = {method!r} is not allowed; {one_of(str(method), METHODS)}")
    if method == "quad":
        if isinstance(tolerance, bool) or not isinstance(tolerance, (int, float)) \
                or not 1e-13 <= tolerance <= 0.1:
            raise ParameterError(f"tolerance = {tolerance!r} is not allowed; the relative "
                                 "tolerance of 'quad' must be in [1e-13, 0.1].")
        if isinstance(limit, bool) or not isinstance(limit, int) or limit < 1:
            raise ParameterError(f"limit = {limit!r} is not allowed; it must be an integer >= 1.")
    else:
        if isinstance(order, bool) or not isinstance(order, (int, np.integer)) or order < 2:
            raise ParameterError(f"order = {order!r} is not allowed; the Gauss-Legendre order "
                                 "must be an integer >= 2.")
        if isinstance(grading, bool) or not isinstance(grading, (int, float)) \
                or not 1.0 <= grading <= 10.0:
            raise ParameterError(f"grading = {grading!r} is not allowed; it must be in [1, 10].")
    start = time.perf_counter()
    if ga == 0.0:
        value = float(curve.shear_stress(g0))
        _representable(curve, value, 0.0, g0, ga)
        return SuperposedMean(value, 0.0, time.perf_counter() - start, 1, (0.0, math.pi))
    if g0 == 0.0:  # the stress is odd: the two halves of the period cancel exactly
        return SuperposedMean(0.0, 0.0, time.perf_counter() - start, 0, (0.0, math.pi))
    sign = 1.0 if g0 > 0 else -1.0
    points = _points(curve, abs(g0), ga)
    pieces = _pieces(points)
    total = error = 0.0
    evaluations = 0
    converged = True
    if method == "quad":
        from scipy.integrate import quad

        for piece in pieces:
            def integrand(delta, piece=piece):
                return float(curve.shear_stress(float(_rate_at(piece, ga, delta))))

            # full_output: QUADPACK's complaint comes back as a message, not a warning
            result = quad(integrand, 0.0, piece.length, epsabs=0.0, epsrel=tolerance,
                          limit=limit, full_output=1)
            value, err, info = result[:3]
            converged = converged and len(result) == 3
            total += value
            error += err
            evaluations += int(info["neval"])
    else:
        coarse = max(order // 2, 1)
        for piece in pieces:
            fine_value = _gauss_legendre(curve, ga, piece, order, grading)
            coarse_value = _gauss_legendre(curve, ga, piece, coarse, grading)
            total += fine_value
            error += abs(fine_value - coarse_value)
            evaluations += order + coarse
    _representable(curve, total, error, g0, ga)
    return SuperposedMean(sign * total / math.pi, error / math.pi, time.perf_counter() - start,
                          evaluations, tuple(p.theta for p in points), converged)


def _representable(curve: FlowCurve, total: float, error: float, g0: float, ga: float) -> None:
    """Refuse a mean whose integrand (or sum) is beyond the floats: a stress of inf on part of
    the period gives an integral of inf or NaN and an error estimate of NaN, not a result."""
    if math.isfinite(total) and math.isfinite(error):
        return
    top = abs(g0) + ga
    with np.errstate(over="ignore"):
        at_top = float(curve.shear_stress(top))
    raise ParameterError(
        f"mean_stress of {curve._owner()}: steady_rate = {g0!r} 1/s with rate_amplitude = "
        f"{ga!r} 1/s is not allowed; the shear stress over the period is beyond the largest "
        f"float (tau({top:.6g}/s) = {at_top:.6g} Pa), so its mean cannot be computed. Use "
        "smaller rates, or a curve whose stress stays within the floats there.")


def work_precision(curve, steady_rate, rate_amplitude, *, orders=(2, 4, 8, 16, 32, 64),
                   tolerances=(1e-2, 1e-4, 1e-6, 1e-8, 1e-10, 1e-12), grading: float = 2.0,
                   repeats: int = 3):
    """Error against run time of both quadratures for one superposed shear.

    The reference is ``"quad"`` at a relative tolerance of 1e-13 (QUADPACK's floor is 50
    machine epsilons) with up to 1000 subintervals (its own error estimate is kept as
    ``reference_error_estimate``).

    Parameters
    ----------
    curve : FlowCurve or str
    steady_rate, rate_amplitude : float [1/s]
    orders : sequence of int
        Gauss–Legendre orders (dimension ``order``).
    tolerances : sequence of float [1]
        ``quad`` relative tolerances (dimension ``tolerance``).
    grading : float [1]
        Gauss–Legendre grading exponent.
    repeats : int
        Timing repeats; the best wall time is kept.

    Returns
    -------
    xarray.Dataset
        Along ``order``: ``gauss_legendre_error`` (absolute, against the reference) [Pa],
        ``gauss_legendre_error_estimate`` [Pa], ``gauss_legendre_wall_time`` [s],
        ``gauss_legendre_evaluations``; along ``tolerance`` the same for ``quad_``; scalars
        ``reference_mean_stress`` [Pa], ``reference_error_estimate`` [Pa] and
        ``steady_stress`` [Pa].

    Examples
    --------
    >>> ds = work_precision("casson", 1.0, 2.0, orders=(4, 16), tolerances=(1e-4, 1e-10))
    >>> bool(ds.gauss_legendre_error[-1] < ds.gauss_legendre_error[0])
    True
    """
    import xarray as xr

    curve = _curve(curve)
    if isinstance(repeats, bool) or not isinstance(repeats, int) or repeats < 1:
        raise ParameterError(f"repeats = {repeats!r} is not allowed; it must be an integer >= 1.")
    orders = [int(o) for o in orders]
    tolerances = [float(t) for t in tolerances]
    if not orders or not tolerances:
        raise ParameterError("orders and tolerances must each name at least one value.")
    reference = mean_stress(curve, steady_rate, rate_amplitude, method="quad", tolerance=1e-13,
                            limit=1000)

    def best(**options):
        runs = [mean_stress(curve, steady_rate, rate_amplitude, **options)
                for _ in range(repeats)]
        return runs[0], min(r.wall_time for r in runs)

    columns: dict[str, list[float]] = {}
    for prefix, knob, values in (("gauss_legendre", "order", orders),
                                 ("quad", "tolerance", tolerances)):
        for value in values:
            options = ({"method": "gauss-legendre", "order": value, "grading": grading}
                       if knob == "order" else {"method": "quad", "tolerance": value})
            result, wall = best(**options)
            columns.setdefault(f"{prefix}_mean_stress", []).append(result.mean_stress)
            columns.setdefault(f"{prefix}_error", []).append(
                abs(result.mean_stress - reference.mean_stress))
            columns.setdefault(f"{prefix}_error_estimate", []).append(result.error_estimate)
            columns.setdefault(f"{prefix}_wall_time", []).append(wall)
            columns.setdefault(f"{prefix}_evaluations", []).append(float(result.evaluations))
    labels = {"gauss_legendre": "Gauss-Legendre", "quad": "QUADPACK quad"}
    what = {"mean_stress": ("Pa", "mean superposed shear stress"),
            "error": ("Pa", "absolute error against the reference"),
            "error_estimate": ("Pa", "error estimate of the quadrature"),
            "wall_time": ("s", "wall-clock time (best of repeats)"),
            "evaluations": ("1", "flow-curve evaluations")}
    data = {}
    for name, values in columns.items():
        prefix = "gauss_legendre" if name.startswith("gauss_legendre") else "quad"
        suffix = name[len(prefix) + 1:]
        units, long_name = what[suffix]
        dim = "order" if prefix == "gauss_legendre" else "tolerance"
        data[name] = (dim, np.asarray(values, dtype=float),
                      {"units": units, "long_name": f"{labels[prefix]}: {long_name}"})
    data["reference_mean_stress"] = ((), reference.mean_stress, {
        "units": "Pa", "long_name": "reference mean stress (quad at tolerance 1e-13)"})
    data["reference_error_estimate"] = ((), reference.error_estimate, {
        "units": "Pa", "long_name": "error estimate of the reference"})
    data["steady_stress"] = ((), float(curve.shear_stress(float(steady_rate))), {
        "units": "Pa", "long_name": "steady shear stress at the steady rate"})
    ds = xr.Dataset(data, coords={
        "order": ("order", np.asarray(orders, dtype=np.int64),
                  {"units": "1", "long_name": "Gauss-Legendre nodes per smooth piece"}),
        "tolerance": ("tolerance", np.asarray(tolerances, dtype=float),
                      {"units": "1", "long_name": "relative tolerance of quad"})})
    ds.attrs.update({"steady_rate": float(steady_rate), "rate_amplitude": float(rate_amplitude),
                     "grading": float(grading)})
    return ds
