"""A sphere near a plane wall: exact normal resistance, and the parallel one near contact.

A sphere of radius ``a`` whose surface is ``delta`` from a plane wall, ``epsilon = delta/a``,
moving at ``U`` in a liquid of viscosity ``mu``; the force is ``6 pi mu a U F*``.

Normal to the wall, Brenner's (1961) exact bispherical solution

.. math::

    F^*_\\perp = \\frac{4}{3}\\sinh\\alpha\\sum_{n=1}^\\infty\\frac{n(n+1)}{(2n-1)(2n+3)}
    \\left[\\frac{2\\sinh(2n+1)\\alpha + (2n+1)\\sinh 2\\alpha}
    {4\\sinh^2(n+\\frac12)\\alpha - (2n+1)^2\\sinh^2\\alpha} - 1\\right],
    \\qquad \\cosh\\alpha = 1 + \\epsilon,

and its near-contact form (Cox & Brenner 1967)
``F* = 1/epsilon + (1/5) ln(1/epsilon) + 0.971264``. The constant of Brenner's series itself
is 0.9712799 (:data:`BRENNER_CONTACT_CONSTANT`, computed from it in mpmath), 1.6e-5 above
the printed one; the exact path continues the series below ``epsilon = 2e-4`` with it and the
next two terms, ``epsilon ln(1/epsilon)/21 + 0.167017 epsilon``.

Parallel to the wall (translation without rotation), Goldman, Cox & Brenner (1967) from
O'Neill's (1964) exact solution:

.. math::

    F^*_\\parallel = \\frac{8}{15}\\ln\\frac{1}{\\epsilon} + 0.9588 + O(\\epsilon\\ln\\epsilon)

(they write it with the force's sign, ``(8/15) ln(delta/a) - 0.9588``; the resistance is the
magnitude). The thesis' (3.6) is ``(8/15) ln(2/epsilon)``: its constant is
``(8/15) ln 2 = 0.370`` instead of 0.9588, so at ``delta = 0.2 a`` it is 32 % low, and the
liquid-rich layer of 3.1.3 (``0.2 a -> 0.3 a``) lowers the resistance by 12 % rather than 18 %.
Far from the wall the method of reflections gives Faxen's
``F* = [1 - 9/16 k + 1/8 k^3 - 45/256 k^4 - 1/16 k^5]^-1``, ``k = a/(a + delta)``.

The constants are checked in the tests against independent theory: Brenner's series at small
gaps tends to Cox & Brenner's form (its constant to 1e-4), and the Jeffrey-Onishi two-sphere
constants, continued to ``lam -> inf``, tend to 8/15 and 0.9588.

References
----------
H. Brenner, Chem. Eng. Sci. 16, 242-251 (1961).
R. G. Cox and H. Brenner, Chem. Eng. Sci. 22, 1753-1777 (1967).
A. J. Goldman, R. G. Cox and H. Brenner, Chem. Eng. Sci. 22, 637-651 (1967).
M. E. O'Neill and K. Stewartson, J. Fluid Mech. 27, 705-724 (1967).
J. Happel and H. Brenner, *Low Reynolds number hydrodynamics* (1965), 7-4 (Faxen).
"""

from __future__ import annotations

import math
from typing import ClassVar

from solderpaste.core.parameters import Parameter
from solderpaste.core.resistance import (
    BEYOND_MAX_GAP,
    PairResistance,
    checked_quantity,
    max_gap_parameter,
)

__all__ = [
    "BRENNER_CONTACT_CONSTANT", "COX_BRENNER_CONSTANT", "GOLDMAN_COX_BRENNER_CONSTANT",
    "SphereWall", "THESIS_WALL_CONSTANT",
    "normal_resistance_exact", "normal_resistance_near", "parallel_resistance_far",
    "parallel_resistance_near",
]

#: O(1) constant of the normal resistance near contact (Cox & Brenner 1967).
COX_BRENNER_CONSTANT = 0.971264
#: The same constant of Brenner's exact series: ``F* - 1/epsilon - (1/5) ln(1/epsilon)`` as
#: ``epsilon -> 0``, from the series in 40-digit mpmath at ``epsilon = 3e-7 ... 1e-5`` fitted
#: with the next terms below (stable to 1e-11 between fits on different gaps). Cox & Brenner
#: printed 0.971264: 1.6e-5 lower, a relative error of 1.6e-5 epsilon in ``F*``.
BRENNER_CONTACT_CONSTANT = 0.971279931036
#: The next two terms of the near-contact expansion of Brenner's series, ``a epsilon
#: ln(1/epsilon) + b epsilon``: ``a = 1/21`` (the fit gives 0.0476193), ``b`` fitted with it.
_BRENNER_NEXT = (1.0 / 21.0, 0.16701700399)
#: Below this ``epsilon`` the exact path uses the near-contact expansion: its relative error
#: against mpmath, 6e-13 at 2e-4, 8e-14 at 1e-4 and 1e-16 at 1e-5, is there below the float64
#: series' (whose early terms cancel to ``O(alpha^2)``: 3e-12 at 1e-4).
_EXPANSION_BELOW = 2e-4
#: O(1) constant of the parallel (translational) resistance near contact (GCB 1967).
GOLDMAN_COX_BRENNER_CONSTANT = 0.9588


def _out(x):
    import numpy as np

    return float(x) if np.ndim(x) == 0 else x


def normal_resistance_exact(gap_ratio, *, rtol: float = 1e-13):
    """Brenner's (1961) exact resistance ``F*`` [1] of a sphere moving normal to a wall.

    Summed until the terms fall below ``rtol`` of the total (they decay like
    ``exp(-(2n+1) alpha)``, so about ``15/alpha`` terms, ``alpha ~ sqrt(2 epsilon)``). Each
    term, times ``sinh alpha`` and with its ``- 1`` done by hand, is written in
    ``q = exp(-alpha)`` and ``expm1`` instead of the hyperbolic functions, every factor at
    most 1: nothing overflows at large ``n`` or large gaps, and the far field is Lorentz's
    ``1 + 9/(8 (1 + epsilon))`` to full precision. The early terms cancel to ``O(alpha^2)``,
    so in float64 the sum loses accuracy as the gap closes (1e-10 relative at
    ``epsilon = 3e-5``, tested against mpmath); below ``2e-4`` the series' near-contact
    expansion
    ``1/epsilon + (1/5) ln(1/epsilon) + 0.9712799 + epsilon ln(1/epsilon)/21 + 0.167017
    epsilon`` (:data:`BRENNER_CONTACT_CONSTANT`), whose relative error is 6e-13 at ``2e-4``
    and falls as ``epsilon^3 ln^2(1/epsilon)`` (1e-16 at ``1e-5``), is used instead.

    Parameters
    ----------
    gap_ratio : float or array_like [1]
        ``epsilon = delta/a > 0``.
    rtol : float [1]
        The series stops where its terms fall below ``rtol`` of the total (default 1e-13).

    Returns
    -------
    float or numpy.ndarray [1]

    Examples
    --------
    >>> round(normal_resistance_exact(1.0), 4)     # h/a = 2; Brenner's table: 2.1255
    2.1255
    """
    import numpy as np

    eps = checked_quantity(gap_ratio, "gap_ratio", "normal_resistance_exact", "1",
                           allow_inf=True)
    flat = np.atleast_1d(eps).astype(float).ravel()
    out = np.ones_like(flat)                               # epsilon = inf: Stokes' drag
    near = flat < _EXPANSION_BELOW
    e = flat[near]
    log_inv = -np.log(e)
    a, b = _BRENNER_NEXT
    out[near] = 1.0 / e + (0.2 * log_inv + BRENNER_CONTACT_CONSTANT
                           + e * (a * log_inv + b))
    series = ~near & np.isfinite(flat)
    if series.any():
        e = flat[series]
        # alpha = acosh(1 + e) without the cancellation of acosh near 1
        # as ln((1 + e)(1 + sqrt(e (2 + e))/(1 + e))): e (2 + e) overflows past e = 1e154,
        # 1 + e + sqrt(...) past 9e307
        alpha = (np.log1p(e) + np.log1p(np.sqrt(e / (1.0 + e)) * np.sqrt((2.0 + e) / (1.0 + e)))
                 )[None, :]
        # sinh(alpha) [bracket - 1] with the bracket's "- 1" done by hand, in q = exp(-alpha):
        # with om(j) = 1 - q^j = -expm1(-j alpha), sinh(alpha) = om(2)/(2q) and
        # sinh(alpha) [bracket - 1] = q^(k-3) om(2)/2 (2 q^2 om(k) + k om(4)/2 + k^2 om(2)^2/4)
        #                             / (om(k)^2 - k^2 om(2)^2 q^(k-2)/4),
        # every factor at most 1 (k = 2n + 1 >= 3): nothing overflows or cancels to rounding
        # noise at large gaps (sinh(alpha) times a difference of nearly equal numbers did:
        # F* = 0 at delta/a = 1e50, and NaN, a loop that never ended, past 1e154).
        om2, om4, q2 = -np.expm1(-2.0 * alpha), -np.expm1(-4.0 * alpha), np.exp(-2.0 * alpha)
        total = np.zeros(e.shape)
        n0 = 1
        block = 512
        while True:
            n = np.arange(n0, n0 + block, dtype=float)[:, None]
            k = 2.0 * n + 1.0
            omk = -np.expm1(-k * alpha)
            numerator = np.exp(-(k - 3.0) * alpha) * 0.5 * om2 * (
                2.0 * q2 * omk + 0.5 * k * om4 + 0.25 * k**2 * om2**2)
            denominator = omk**2 - 0.25 * k**2 * om2**2 * np.exp(-(k - 2.0) * alpha)
            term = n * (n + 1.0) / ((2.0 * n - 1.0) * (2.0 * n + 3.0)) * (
                numerator / denominator)
            total += term.sum(axis=0)
            if np.all(np.abs(term[-1]) <= rtol * np.abs(total)):
                break
            n0 += block
        out[series] = 4.0 / 3.0 * total
    return _out(out.reshape(np.shape(eps)))


def normal_resistance_near(gap_ratio):
    """Cox & Brenner's (1967) near-contact normal resistance ``F*`` [1]:
    ``1/epsilon + (1/5) ln(1/epsilon) + 0.971264``, as they print it (its relative error,
    ``1.6e-5 epsilon`` from the constant, is 1.7e-11 at ``epsilon = 1e-6``;
    :func:`normal_resistance_exact` is exact at every gap)."""
    import numpy as np

    eps = checked_quantity(gap_ratio, "gap_ratio", "normal_resistance_near", "1")
    return _out(1.0 / eps - 0.2 * np.log(eps) + COX_BRENNER_CONSTANT)


def parallel_resistance_near(gap_ratio):
    """Goldman, Cox & Brenner's (1967) near-contact resistance ``F*`` [1] of a sphere
    translating (not rotating) parallel to a wall: ``(8/15) ln(1/epsilon) + 0.9588``."""
    import numpy as np

    eps = checked_quantity(gap_ratio, "gap_ratio", "parallel_resistance_near", "1")
    return _out(-8.0 / 15.0 * np.log(eps) + GOLDMAN_COX_BRENNER_CONSTANT)


def parallel_resistance_far(gap_ratio):
    """Faxen's method-of-reflections resistance ``F*`` [1] parallel to a wall, for gaps of
    a radius or more: ``[1 - 9k/16 + k^3/8 - 45k^4/256 - k^5/16]^-1``, ``k = 1/(1 + epsilon)``."""
    eps = checked_quantity(gap_ratio, "gap_ratio", "parallel_resistance_far", "1",
                           allow_inf=True)
    k = 1.0 / (1.0 + eps)
    return _out(1.0 / (1.0 - 9.0 / 16.0 * k + k**3 / 8.0 - 45.0 / 256.0 * k**4 - k**5 / 16.0))


class SphereWall(PairResistance):
    """A sphere and a plane wall: ``lam = inf``, gap argument ``xi = delta/a``.

    Squeeze: Brenner's (1961) exact series (``normal="brenner"``) or Cox & Brenner's
    near-contact form (``"cox-brenner"``, declared for ``delta/a < max_gap``). Shear: Goldman,
    Cox & Brenner's near-contact form (``parallel="goldman-cox-brenner"``, declared for
    ``delta/a < max_gap``, 0.1 by default: a chosen bound, not theirs) or Faxen's reflections
    (``"faxen"``, declared for ``delta/a >= 1``, warned below).

    Examples
    --------
    >>> model = SphereWall()
    >>> round(model.shear(0.01, float("inf")), 4)
    3.4149
    """

    name = "sphere-wall"
    summary = "Sphere and plane wall: Brenner (1961) normal, Goldman-Cox-Brenner (1967) parallel"
    references = ("H. Brenner, Chem. Eng. Sci. 16, 242 (1961)",
                  "A. J. Goldman, R. G. Cox and H. Brenner, Chem. Eng. Sci. 22, 637 (1967)",
                  "R. G. Cox and H. Brenner, Chem. Eng. Sci. 22, 1753 (1967)")
    wall_only: ClassVar[bool] = True
    gap_measure: ClassVar[str] = "delta/a"
    parameters = PairResistance.parameters + (
        Parameter("normal", "brenner", "", "normal resistance: 'brenner' (exact) or "
                  "'cox-brenner' (near contact)", kind="str", choices=("brenner", "cox-brenner")),
        Parameter("parallel", "goldman-cox-brenner", "", "parallel resistance: "
                  "'goldman-cox-brenner' (near contact) or 'faxen' (far)", kind="str",
                  choices=("goldman-cox-brenner", "faxen")),
        max_gap_parameter(0.1, "delta/a (of the near-contact forms)"),
        BEYOND_MAX_GAP,
    )

    def lubrication_limit(self, which: str = "squeeze"):
        if which == "squeeze":
            return None if self.normal == "brenner" else self.max_gap
        return None if self.parallel == "faxen" else self.max_gap

    def _evaluate(self, which, xi, lam, errors, estimate):
        # The base class validates xi first: only then is it safe to compare.
        out = super()._evaluate(which, xi, lam, errors, estimate)
        if which == "shear" and self.parallel == "faxen" and not estimate:
            import warnings

            import numpy as np

            from solderpaste.core.resistance import LubricationRangeWarning

            close = np.asarray(xi, dtype=float) < 1.0
            if np.any(close):
                warnings.warn(f"shear of {self._owner()}: Faxen's reflections are meant for "
                              "gaps of a radius or more; at delta/a < 1 they underestimate the "
                              "resistance.", LubricationRangeWarning, stacklevel=4)
        return out

    def _squeeze(self, xi, lam):
        if self.normal == "brenner":
            return normal_resistance_exact(xi)
        return normal_resistance_near(xi)

    def _shear(self, xi, lam):
        if self.parallel == "faxen":
            return parallel_resistance_far(xi)
        return parallel_resistance_near(xi)

    def _error(self, which, xi, lam):
        import numpy as np

        if which == "squeeze" and self.normal == "brenner":
            return np.abs(normal_resistance_exact(xi)) * 1e-13
        return None


# The O(1) constant of the thesis' (3.6) in the same form, for the comparison in the docs.
THESIS_WALL_CONSTANT = 8.0 / 15.0 * math.log(2.0)
