"""Gamba's analytical estimates of the random packing density (thesis 5.2.1, (5.2)-(5.4)).

Two dimensions (5.2), (5.3): four touching discs of radius r put their centres at the corners
of a rhombus of side 2r and angle alpha, of area 4 r^2 sin(alpha). With alpha uniform on
[pi/3, pi/2] the mean area is 12 r^2 / pi, and the disc area over it is pi^2/12 = 0.8225.

Three dimensions (5.4): a sphere and three touching neighbours put the centres at the corners
of a parallelepiped of edge 2r whose edges meet at angles alpha, beta, gamma in [pi/3, pi/2],
with cosines x, y, z in [0, 1/2]. Its volume is (2r)^3 f(x, y, z) with

.. math::

    f(x, y, z) = \\sqrt{1 - x^2 - y^2 - z^2 + 2xyz}

(the square root of the Gram determinant of unit edges; the thesis prints "2xyx", a
misprint of 2xyz). The
density of the cell is the sphere's volume over the cell's, :math:`\\pi / (6 f)`. The thesis
prints

.. math::

    \\rho_3 = \\frac{4}{3}\\pi \\int_0^{1/2}\\!\\int_0^{1/2}\\!\\int_0^{1/2} f\\, dx\\, dy\\, dz

and quotes 0.596, but the formula as printed gives 0.4618 (and with "2xyx" read literally,
0.4649). Which averages give 0.596? Five readings (``averaging``), each a packing density:

``"as-printed"``
    (5.4) as printed, with 2xyz: :math:`\\tfrac43\\pi\\, I`, I the integral of f over the
    cube of cosines: 0.46182.
``"cosine-volume"``
    the cosines uniform on [0, 1/2], the sphere's volume over the mean cell volume
    :math:`8 r^3 \\cdot 8 I`: :math:`\\pi / (48 I)` = 0.59364.
``"cosine-density"`` (the default)
    the cosines uniform on [0, 1/2], the mean of the cell density :math:`\\pi / (6 f)`:
    :math:`\\tfrac43\\pi \\int\\!\\int\\!\\int f^{-1}` = 0.59620.
``"angle-volume"``
    the angles uniform on [pi/3, pi/2] (as alpha is in (5.2)), the sphere's volume over the
    mean cell volume — the direct three-dimensional analogue of (5.2), (5.3): 0.59644.
``"angle-density"``
    the angles uniform, the mean cell density: 0.59906.

Why ``"cosine-density"`` is the default: the printed prefactor is exactly that reading's.
The mean of :math:`\\pi/(6 f)` over the cube of cosines, of volume 1/8, is
:math:`8 \\cdot \\tfrac{\\pi}{6} \\int\\!\\int\\!\\int f^{-1} = \\tfrac43\\pi \\int\\!\\int\\!\\int
f^{-1}`: (5.4) with the exponent -1/2 printed as 1/2. The domain (cosines on [0, 1/2]), the
prefactor 4 pi / 3 and the quoted 0.596 then all agree. ``"angle-volume"`` (0.5964) rounds to
0.596 too, but needs another formula: a ratio, over the angles. Each averaging is available.

The values are stored to 30 digits (:data:`REFERENCE_DIGITS`); :func:`gauss_legendre`,
:func:`quadpack` and :func:`genz_malik` evaluate the integrals by cubature, for the
``gamba-estimate`` study's error against run time. Every integrand is analytic on its cube
(:math:`f^2 \\ge 1/2` there), so product Gauss-Legendre converges geometrically: one to two
digits per point per axis, within 2e-15 of the reference from 10 points per axis.

References
----------
.. [1] Thesis 5.2.1 B, (5.2)-(5.4).
.. [2] A. Gamba, "Random packing of equal spheres", Nature 256 (1975) 521 (the thesis'
   reference list).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from solderpaste.core.errors import ParameterError, one_of

__all__ = ["AVERAGINGS", "CubatureResult", "DEFAULT_AVERAGING", "ESTIMATES", "INTEGRAL_DIGITS",
           "REFERENCE_DIGITS", "RULES", "cubature", "gamba_2d", "gamba_3d", "gauss_legendre",
           "genz_malik", "parallelepiped_volume", "quadpack", "reference_density"]

#: The readings of Gamba's averaging in three dimensions (see the module's docstring).
AVERAGINGS = ("as-printed", "cosine-volume", "cosine-density", "angle-volume", "angle-density")
#: The reading the printed (5.4) is, with its exponent's sign restored.
DEFAULT_AVERAGING = "cosine-density"
#: Every estimate: the two-dimensional (5.3) and each three-dimensional averaging.
ESTIMATES = ("two-dimensional", *AVERAGINGS)
#: The cubature rules of :func:`cubature`.
RULES = ("gauss-legendre", "quadpack", "genz-malik")

#: Each estimate's packing density to 30 significant digits. pi^2/12 for two dimensions; the
#: others computed with mpmath at 45 digits by product Gauss-Legendre with 40 and with 48
#: points per axis (nodes by Newton's method on the Legendre polynomials), the two agreeing to
#: 40 digits; the cosine readings also by tanh-sinh quadrature (``mpmath.quad``) over the
#: closed-form integral in z, agreeing to 40 digits (tests/test_gamba.py recomputes them).
REFERENCE_DIGITS: dict[str, str] = {
    "two-dimensional": "0.822467033424113218236207583323",
    "as-printed": "0.461822662260361049041114689377",
    "cosine-volume": "0.593638424901455824083425284603",
    "cosine-density": "0.596200624639897420848868409083",
    "angle-volume": "0.596441438897515886449292180405",
    "angle-density": "0.599063297490309716974313056246",
}
#: I, the integral of f over the cube of cosines [0, 1/2]^3, to 30 digits (as above).
INTEGRAL_DIGITS = "0.110252039295893043800481743154"

_COSINES = (0.0, 0.5)
_ANGLES = (math.pi / 3, math.pi / 2)
_SIXTH = math.pi / 6  # the sphere's volume over its circumscribed cube's; the angles' range


@dataclass(frozen=True)
class _Estimate:
    """An estimate as one integral: over ``dimension`` axes of ``interval``, of the cell's
    volume (``power`` 1) or its reciprocal (-1), in cosines or angles; ``density`` turns the
    integral into the packing density."""

    dimension: int
    interval: tuple[float, float]
    angles: bool
    power: int
    density: Callable[[float], float]


_ESTIMATES: dict[str, _Estimate] = {
    # (5.2), (5.3): mean of sin(alpha) = J / (pi/6); rho = pi r^2 / (4 r^2 mean) = pi^2/(24 J)
    "two-dimensional": _Estimate(1, _ANGLES, True, 1, lambda j: math.pi ** 2 / (24.0 * j)),
    "as-printed": _Estimate(3, _COSINES, False, 1, lambda i: 4.0 * math.pi / 3.0 * i),
    "cosine-volume": _Estimate(3, _COSINES, False, 1, lambda i: math.pi / (48.0 * i)),
    "cosine-density": _Estimate(3, _COSINES, False, -1, lambda i: 4.0 * math.pi / 3.0 * i),
    # mean volume (2r)^3 I / (pi/6)^3; rho = (pi/6) / (I / (pi/6)^3)
    "angle-volume": _Estimate(3, _ANGLES, True, 1, lambda i: _SIXTH ** 4 / i),
    "angle-density": _Estimate(3, _ANGLES, True, -1, lambda i: i / _SIXTH ** 2),
}


def _estimate(name: Any, owner: str) -> _Estimate:
    if not isinstance(name, str) or name not in _ESTIMATES:
        raise ParameterError(f"{owner}: estimate {name!r} is not known; "
                             f"{one_of(str(name), ESTIMATES)}")
    return _ESTIMATES[name]


# -- the closed and near-closed values ------------------------------------------------------------
def gamba_2d() -> float:
    """Gamba's packing density of equal discs, (5.3): pi^2/12 [-].

    The disc's area over the mean area 12 r^2/pi (5.2) of the rhombus of four touching discs,
    its angle uniform on [pi/3, pi/2].

    Returns
    -------
    float
        :math:`\\pi^2/12` = 0.8224670334241132 [-].

    Examples
    --------
    >>> from solderpaste.packing.gamba import gamba_2d
    >>> round(gamba_2d(), 4)
    0.8225
    """
    return math.pi ** 2 / 12.0


def gamba_3d(averaging: str = DEFAULT_AVERAGING) -> float:
    """Gamba's packing density of equal spheres, (5.4), under one reading of its averaging [-].

    Parameters
    ----------
    averaging : {"cosine-density", "as-printed", "cosine-volume", "angle-volume", \
"angle-density"}
        The reading (the module's docstring gives each and why the default is the default).

    Returns
    -------
    float
        The packing density, from the 30-digit :data:`REFERENCE_DIGITS` (correctly rounded
        to a double).

    Raises
    ------
    ParameterError
        For an averaging not in :data:`AVERAGINGS`.

    Examples
    --------
    >>> from solderpaste.packing.gamba import gamba_3d
    >>> round(gamba_3d(), 4), round(gamba_3d("angle-volume"), 4)
    (0.5962, 0.5964)
    >>> round(gamba_3d("as-printed"), 4)
    0.4618
    """
    if not isinstance(averaging, str) or averaging not in AVERAGINGS:
        raise ParameterError(f"gamba_3d: averaging {averaging!r} is not known; "
                             f"{one_of(str(averaging), AVERAGINGS)} (the two-dimensional "
                             "estimate is gamba_2d()).")
    return float(REFERENCE_DIGITS[averaging])


def reference_density(estimate: str) -> float:
    """The packing density of ``estimate`` (one of :data:`ESTIMATES`) from
    :data:`REFERENCE_DIGITS` [-]; the reference of the cubature errors."""
    _estimate(estimate, "reference_density")
    return float(REFERENCE_DIGITS[estimate])


def parallelepiped_volume(alpha, beta, gamma):
    """Volume of the parallelepiped of unit edges meeting at angles ``alpha``, ``beta``,
    ``gamma`` [-] (times (2r)^3: Gamba's cell of four touching spheres).

    Parameters
    ----------
    alpha, beta, gamma : float or array [rad]
        The angles between the edge pairs, in [0, pi], broadcast together.

    Returns
    -------
    ndarray [1]
        :math:`\\sqrt{4 \\sin s \\sin(s - \\alpha) \\sin(s - \\beta) \\sin(s - \\gamma)}`,
        :math:`s = (\\alpha + \\beta + \\gamma)/2`: the Gram determinant
        :math:`1 - \\cos^2\\alpha - \\cos^2\\beta - \\cos^2\\gamma + 2\\cos\\alpha\\cos\\beta
        \\cos\\gamma` as a product, which keeps its relative accuracy where the edges are
        nearly coplanar (at alpha = beta = 1, gamma = 2 - 1e-12 the volume is 1.13e-6; the
        cosine form is 1.1e-4 off there, the product 5e-17, against mpmath).

    Raises
    ------
    ParameterError
        For an angle outside [0, pi] or NaN, or angles no three edges meet at (one larger
        than the sum of the others, or a sum above 2 pi), naming the first such triple.

    Examples
    --------
    >>> import math
    >>> from solderpaste.packing.gamba import parallelepiped_volume
    >>> round(float(parallelepiped_volume(*[math.pi / 2] * 3)), 15)  # the unit cube
    1.0
    >>> round(float(parallelepiped_volume(*[math.pi / 3] * 3)) ** 2, 12)  # regular corner
    0.5
    """
    a, b, c = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (alpha, beta, gamma)))
    bad = ~((a >= 0) & (a <= math.pi) & (b >= 0) & (b <= math.pi) & (c >= 0) & (c <= math.pi))
    if bad.any():
        i = tuple(np.argwhere(bad)[0]) if bad.ndim else ()
        raise ParameterError(
            f"parallelepiped_volume: angles ({float(a[i])!r}, {float(b[i])!r}, "
            f"{float(c[i])!r}) rad: each angle must be in [0, pi]; give them in radians.")
    s = 0.5 * (a + b + c)
    with np.errstate(invalid="ignore"):
        # each factor is written in the inputs directly, so a near-zero factor is exact-ish
        gram = 4.0 * np.sin(s) * np.sin(0.5 * (b + c - a)) * np.sin(0.5 * (a + c - b)) \
            * np.sin(0.5 * (a + b - c))
    # a product a few ulps below 0 for coplanar edges is 0; beyond that, no such three edges
    impossible = gram < -8.0 * np.finfo(float).eps
    if impossible.any():
        i = tuple(np.argwhere(impossible)[0]) if impossible.ndim else ()
        raise ParameterError(
            f"parallelepiped_volume: no three edges meet at angles ({float(a[i])!r}, "
            f"{float(b[i])!r}, {float(c[i])!r}) rad: each angle must be at most the sum of "
            "the other two, and their sum at most 2 pi.")
    return np.sqrt(np.maximum(gram, 0.0))


# -- the integrands -------------------------------------------------------------------------------
def _cell(x, y, z, power: int):
    """f (power 1) or 1/f (-1) at cosines x, y, z (broadcast); the Gram determinant as
    (1 - x^2)(1 - y^2) - (z - xy)^2, no cancellation on the cube (it is at least 1/2)."""
    gram = (1.0 - x * x) * (1.0 - y * y) - (z - x * y) ** 2
    return np.sqrt(gram) if power > 0 else 1.0 / np.sqrt(gram)


def _integrand(spec: _Estimate) -> Callable[..., Any]:
    """The integrand of ``spec`` at points given as separate coordinates (broadcast)."""
    if spec.dimension == 1:
        return np.sin  # the rhombus' area over 4 r^2, (5.2)
    if spec.angles:
        return lambda a, b, c: _cell(np.cos(a), np.cos(b), np.cos(c), spec.power)
    return lambda x, y, z: _cell(x, y, z, spec.power)


@dataclass(frozen=True)
class CubatureResult:
    """An estimate evaluated by cubature.

    Attributes
    ----------
    density : float [1]
        The packing density.
    integral : float [1]
        The integral it comes from (see :func:`cubature`).
    error_estimate : float [1]
        The rule's own estimate of the density's relative error; NaN for a rule without
        one (Gauss-Legendre).
    evaluations : int
        Integrand evaluations.
    converged : bool
        Whether the rule reports meeting its tolerance (always True for Gauss-Legendre).
    """

    density: float
    integral: float
    error_estimate: float
    evaluations: int
    converged: bool


def _result(spec: _Estimate, integral: float, abserr: float, evaluations: int,
            converged: bool) -> CubatureResult:
    # every density is c * I or c / I: its relative error is that of the integral
    return CubatureResult(float(spec.density(integral)), float(integral),
                          float(abserr / abs(integral)), int(evaluations), bool(converged))


def _order(order: Any, owner: str) -> int:
    if isinstance(order, bool) or not isinstance(order, (int, np.integer)) \
            or not 1 <= order <= 200:
        raise ParameterError(f"{owner}: order {order!r} is not allowed; it must be a whole "
                             "number of Gauss-Legendre points per axis in [1, 200] (from 10 "
                             "the rule is within 2e-15 of the reference already).")
    return int(order)


def _tolerance(tolerance: Any, owner: str) -> float:
    if isinstance(tolerance, bool) or not isinstance(tolerance, (int, float, np.floating)) \
            or not 1e-12 <= tolerance <= 0.1:
        raise ParameterError(f"{owner}: tolerance {tolerance!r} is not allowed; it must be a "
                             "relative tolerance in [1e-12, 0.1] (QUADPACK refuses tighter "
                             "than about 1e-14; Genz-Malik takes seconds from 1e-12).")
    return float(tolerance)


def gauss_legendre(estimate: str, order: int) -> CubatureResult:
    """``estimate`` by the product Gauss-Legendre rule of ``order`` points per axis.

    Parameters
    ----------
    estimate : str
        One of :data:`ESTIMATES`.
    order : int
        Points per axis, 1 to 200 (``order ** dimension`` evaluations).

    Returns
    -------
    CubatureResult
        ``error_estimate`` is NaN: the rule has none of its own (the study compares it with
        :data:`REFERENCE_DIGITS`).

    Examples
    --------
    >>> from solderpaste.packing.gamba import gauss_legendre
    >>> round(gauss_legendre("cosine-density", 12).density, 12)
    0.59620062464
    """
    spec = _estimate(estimate, "gauss_legendre")
    n = _order(order, "gauss_legendre")
    nodes, weights = np.polynomial.legendre.leggauss(n)
    lo, hi = spec.interval
    half = 0.5 * (hi - lo)
    t, w = lo + half * (nodes + 1.0), half * weights
    func = _integrand(spec)
    if spec.dimension == 1:
        return _result(spec, float(w @ func(t)), math.nan, n, True)
    if spec.angles:  # the cosines of the nodes once per axis, not once per point
        t, func = np.cos(t), (lambda x, y, z: _cell(x, y, z, spec.power))
    # slabs of at most 2^20 points: an n^3 array of order 200 would take 64 MB per temporary
    rows = max(1, 2 ** 20 // (n * n))
    total = 0.0
    for first in range(0, n, rows):
        x = t[first:first + rows, None, None]
        values = func(x, t[None, :, None], t[None, None, :])
        # numpy's pairwise summation: einsum's running sum lost 8e-15 at 16^3 points
        values *= w[first:first + rows, None, None] * (w[:, None] * w[None, :])
        total += float(np.sum(values))
    return _result(spec, total, math.nan, n ** 3, True)


def quadpack(estimate: str, tolerance: float) -> CubatureResult:
    """``estimate`` by nested adaptive QUADPACK quadrature (``scipy.integrate.nquad``) to the
    relative ``tolerance`` (no absolute one).

    QUADPACK's first 21-point Gauss-Kronrod pass on each axis already meets any tolerance on
    these smooth integrands (9261 evaluations in three dimensions): its error is at the
    rounding level whatever the tolerance.

    Parameters
    ----------
    estimate : str
        One of :data:`ESTIMATES`.
    tolerance : float
        Relative tolerance, 1e-12 to 0.1 (``epsrel`` on every axis).

    Returns
    -------
    CubatureResult
        ``error_estimate`` is QUADPACK's absolute estimate over the integral; ``converged``
        is False where QUADPACK warned (an ``IntegrationWarning``).
    """
    import warnings

    from scipy import integrate

    spec = _estimate(estimate, "quadpack")
    tol = _tolerance(tolerance, "quadpack")
    func = _integrand(spec)
    count = [0]

    def scalar(*point: float) -> float:
        count[0] += 1
        return float(func(*point))

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", integrate.IntegrationWarning)
        value, abserr = integrate.nquad(scalar, [spec.interval] * spec.dimension,
                                        opts={"epsabs": 0.0, "epsrel": tol})
    converged = not any(issubclass(w.category, integrate.IntegrationWarning) for w in caught)
    return _result(spec, value, abserr, count[0], converged)


def genz_malik(estimate: str, tolerance: float) -> CubatureResult:
    """``estimate`` by adaptive Genz-Malik cubature (``scipy.integrate.cubature``, degree 7,
    embedded degree 5 for its error estimate) to the relative ``tolerance``.

    The rule the tolerance visibly steers: on these integrands its error is 1e-6 to 1e-5 at
    tolerance 1e-2 and within three times the tolerance below that, its time from 0.2 ms to
    seconds (cosine-volume at 1e-12: an error of 5e-15 in 3.3 s).

    Parameters
    ----------
    estimate : str
        One of the three-dimensional :data:`AVERAGINGS` (the rule needs at least two axes).
    tolerance : float
        Relative tolerance, 1e-12 to 0.1 (no absolute one).

    Returns
    -------
    CubatureResult

    Raises
    ------
    ParameterError
        For ``"two-dimensional"`` (a one-dimensional integral), or where scipy has no
        ``scipy.integrate.cubature`` (before scipy 1.15).
    """
    from scipy import integrate

    spec = _estimate(estimate, "genz_malik")
    tol = _tolerance(tolerance, "genz_malik")
    if spec.dimension < 2:
        raise ParameterError(f"genz_malik: estimate {estimate!r} is a one-dimensional "
                             "integral, and the Genz-Malik rule needs at least two axes; use "
                             "gauss_legendre or quadpack for it.")
    if not hasattr(integrate, "cubature"):
        import scipy

        raise ParameterError(f"genz_malik needs scipy.integrate.cubature (scipy 1.15 or "
                             f"later); this is scipy {scipy.__version__}: upgrade scipy, or "
                             "use gauss_legendre or quadpack.")
    func = _integrand(spec)
    count = [0]

    def batch(points):
        count[0] += points.shape[0]
        return func(points[:, 0], points[:, 1], points[:, 2])

    lo, hi = spec.interval
    res = integrate.cubature(batch, [lo] * 3, [hi] * 3, rule="genz-malik", rtol=tol, atol=0.0)
    return _result(spec, float(res.estimate), float(res.error), count[0],
                   res.status == "converged")


_RULES: dict[str, Callable[..., CubatureResult]] = {
    "gauss-legendre": gauss_legendre, "quadpack": quadpack, "genz-malik": genz_malik}


def cubature(estimate: str = DEFAULT_AVERAGING, rule: str = "gauss-legendre", *,
             order: int = 12, tolerance: float = 1e-10) -> CubatureResult:
    """``estimate`` evaluated by the cubature ``rule``.

    Parameters
    ----------
    estimate : str
        One of :data:`ESTIMATES` (default: the default averaging).
    rule : {"gauss-legendre", "quadpack", "genz-malik"}
        :func:`gauss_legendre` (with ``order``), :func:`quadpack` or :func:`genz_malik` (with
        ``tolerance``).
    order : int
        Gauss-Legendre points per axis.
    tolerance : float
        Relative tolerance of the adaptive rules.

    Returns
    -------
    CubatureResult

    Examples
    --------
    >>> from solderpaste.packing.gamba import cubature
    >>> round(cubature("angle-volume", "quadpack", tolerance=1e-8).density, 12)
    0.596441438898
    """
    if rule not in _RULES:
        raise ParameterError(f"cubature: rule {rule!r} is not known; {one_of(str(rule), RULES)}")
    if rule == "gauss-legendre":
        return gauss_legendre(estimate, order)
    return _RULES[rule](estimate, tolerance)
