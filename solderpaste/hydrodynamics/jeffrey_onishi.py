"""Exact resistance functions of two unequal spheres: ``X11A`` and ``Y11A`` (Jeffrey & Onishi).

Jeffrey & Onishi (1984) write the resistance of two spheres as a series in powers of ``1/s``,
``s = 2r/(a1 + a2) = 2 + xi`` the scaled centre distance:

.. math::

    X^A_{11} = \\sum_{k\\,\\mathrm{even}} \\frac{f_k(\\lambda)}{(1+\\lambda)^k s^k}, \\qquad
    f_k(\\lambda) = 2^k \\sum_{q=0}^{k} P_{1,k-q,q} \\lambda^q,

with the numbers ``P_{n,p,q}`` (and ``V``, ``Q`` for ``Y11A``) from their recurrence (JO
(3.6)-(3.9), (4.6)-(4.11), as corrected by Townsend 2018). The series converges for every
``s > 2`` but ever more slowly as the gap closes: the coefficients
``c_k = f_k/(2(1+lam))^k`` tend to the lubrication form ``g1 + 2 g2/k - 4 g3/(k(k+2)) + ...``,
whose sum is the near-contact singularity ``g1/xi + g2 ln(1/xi) + ...``.

Here the singular part is summed in closed form and only the remainder is summed term by term
(Jeffrey & Onishi's own device for their O(1) constants, applied at every gap):

.. math::

    X^A_{11} = 1 + g_1\\frac{x}{1-x} - g_2\\ln(1-x) - g_3 h(x)
               + \\sum_{j\\ge1} d_{2j} x^j, \\qquad x = (2/s)^2,

``h(x) = sum_j x^j/(j(j+1)) = 1 + (1-x) ln(1-x)/x`` and ``d_k = c_k - g1 - 2g2/k + 4g3/(k(k+2))``.
This form is exact (not an asymptote) from contact to infinity: at ``x = 1`` it gives the
near-contact form ``g1/xi + g2 ln(1/xi) + A11X + g3 xi ln(1/xi)`` with the constant
``A11X = 1 - g1/4 - g3 + sum d`` computed from the series, as Jeffrey & Onishi do, not typed in.

The numbers ``P`` are computed once per process in float64 by a vectorised reading of the
recurrence (:func:`coefficient_table`, 0.1-1 s for 240 terms, 2 s for 400) and
checked in the tests against the same recurrence in exact rational arithmetic
(:func:`exact_coefficients`). Every evaluation checks its own convergence: the estimate
(:func:`resistance`) is the spread of the remainder's partial sums over the last half of the
terms plus a geometric bound on the slow tail of an unequal pair, at least the error against
400 terms for every ``terms`` from 8 to 240, ``lam`` from 0.01 to 20 and ``xi`` from ``1e-4``
to 10.

With 240 terms the error against the exact bispherical solutions for equal spheres
(Stimson & Jeffery 1926, Brenner 1961) is below 2e-8 relative at every gap from ``1e-6`` to
``10`` (2.2e-7 with 160). The convergence estimate stays below the default ``rtol`` of 1e-4 at
every gap (``xi`` from 1e-8 to 100) for size ratios from 0.0174 to 14.5 (``Y11A``: 7.5e-5 at
``lam = 0.02``, 4.7e-5 at 13); beyond, 240 terms warn: ``Y11A``'s estimate is 1.3e-4 at
``lam = 16``, 1.4e-4 at 20 and 2.7e-4 at 0.01 (the error against 400 terms there is 2e-5 to
4e-5: the estimate is cautious, by a factor of up to 4). The series needs ``terms >>
max(lam, 1/lam)``, so the models' default ``terms = "auto"`` (:func:`auto_terms`) takes at
each size ratio the fewest of 240, 280, 320, 360 and 400 terms that reach ``rtol`` there
(280 reach 1e-4 for 0.0136 <= lam <= 17.2, 320 for 0.0106-20, 360 for 0.0089-20, 400 for
0.0075-20): 240, the same values bit for bit, for ``0.018 <= lam <= 14``, and no warning for
``0.0075 <= lam <= 20``. Beyond ``lam = 20`` the small sphere sees the large one as a wall
(use the ``sphere-wall`` model there), and below ``lam ~ 0.0075`` the near-contact tail of a
vanishing partner is not summed to ``rtol`` even by 400 terms (at ``xi = 1e-6`` the value of
``Y11A`` at ``lam = 1e-6``, 0.9993, even dips below Stokes' drag of 1): the estimate says so,
and the default ``unconverged = "warn"`` warns.

References
----------
D. J. Jeffrey and Y. Onishi, J. Fluid Mech. 139, 261-290 (1984).
A. K. Townsend, "Generating, from scratch, the near-field asymptotic forms of scalar resistance
functions for two unequal rigid spheres in low-Reynolds-number flow", arXiv:1802.08226 (2018).
S. Kim and S. J. Karrila, *Microhydrodynamics*, Butterworth-Heinemann (1991), ch. 11.
"""

from __future__ import annotations

import threading
import warnings
from fractions import Fraction
from functools import lru_cache
from math import comb
from typing import Any, ClassVar

from solderpaste.core.errors import ParameterError
from solderpaste.core.parameters import Parameter
from solderpaste.core.resistance import (
    BEYOND_MAX_GAP,
    PairResistance,
    SeriesConvergenceWarning,
    max_gap_parameter,
)

__all__ = [
    "FUNCTIONS", "JeffreyOnishi", "JeffreyOnishiNearField", "X11A", "Y11A", "auto_terms",
    "coefficient_table", "contact_constant", "exact_coefficients", "far_field", "far_field_x12a",
    "lubrication_coefficients", "near_field", "resistance", "series_coefficients",
]

#: The resistance functions provided, by Jeffrey & Onishi's names.
FUNCTIONS = ("X11A", "Y11A")
DEFAULT_TERMS = 240
MAX_TERMS = 400
_REFERENCES = (
    "D. J. Jeffrey and Y. Onishi, J. Fluid Mech. 139, 261-290 (1984)",
    "A. K. Townsend, arXiv:1802.08226 (2018): the recurrences and constants, corrected",
)


def _function(function: str) -> str:
    if function not in FUNCTIONS:
        raise ParameterError(f"function = {function!r} is not allowed; it must be one of "
                             f"{', '.join(FUNCTIONS)}.")
    return function


# -- the recurrence in exact arithmetic: the plain reading the fast one is tested against -----
@lru_cache(maxsize=None)
def _p_x(n: int, p: int, q: int) -> Fraction:
    if p < 0 or q < 0:
        return Fraction(0)
    if p == 0 and q == 0:
        return Fraction(int(n == 1))
    total = Fraction(0)
    for s in range(1, q + 1):
        total += comb(n + s, n) * (
            Fraction(n * (2 * n + 1) * (2 * n * s - n - s + 2),
                     2 * (n + 1) * (2 * s - 1) * (n + s)) * _p_x(s, q - s, p - n + 1)
            - Fraction(n * (2 * n - 1), 2 * (n + 1)) * _p_x(s, q - s, p - n - 1)
            - Fraction(n * (4 * n * n - 1), 2 * (n + 1) * (2 * s + 1)) * _v_x(s, q - s - 2,
                                                                              p - n + 1))
    return total


@lru_cache(maxsize=None)
def _v_x(n: int, p: int, q: int) -> Fraction:
    if p < 0 or q < 0:
        return Fraction(0)
    if p == 0 and q == 0:
        return Fraction(int(n == 1))
    return _p_x(n, p, q) - Fraction(2 * n, (n + 1) * (2 * n + 3)) * sum(
        (comb(n + s, n) * _p_x(s, q - s, p - n - 1) for s in range(1, q + 1)), Fraction(0))


@lru_cache(maxsize=None)
def _p_y(n: int, p: int, q: int) -> Fraction:
    if p < 0 or q < 0:
        return Fraction(0)
    if p == 0 and q == 0:
        return Fraction(int(n == 1))
    total = Fraction(0)
    for s in range(1, q + 1):
        total += comb(n + s, n + 1) * (
            Fraction(2 * n + 1, 2 * (n + 1))
            * Fraction(3 * (n + s) - (n * s + 1) * (2 * n * s - s - n + 2),
                       s * (n + s) * (2 * s - 1)) * _p_y(s, q - s, p - n + 1)
            + Fraction(n * (2 * n - 1), 2 * (n + 1)) * _p_y(s, q - s, p - n - 1)
            + Fraction(n * (4 * n * n - 1), 2 * (n + 1) * (2 * s + 1))
            * _v_y(s, q - s - 2, p - n + 1)
            - Fraction(2 * (4 * n * n - 1), 3 * (n + 1)) * _q_y(s, q - s - 1, p - n + 1))
    return total


@lru_cache(maxsize=None)
def _q_y(n: int, p: int, q: int) -> Fraction:
    if p < 0 or q < 0 or (p == 0 and q == 0):
        return Fraction(0)
    total = Fraction(0)
    for s in range(1, q + 1):
        total += comb(n + s, n + 1) * (Fraction(s, n + 1) * _q_y(s, q - s - 1, p - n)
                                       - Fraction(3, 2 * n * s * (n + 1)) * _p_y(s, q - s, p - n))
    return total


@lru_cache(maxsize=None)
def _v_y(n: int, p: int, q: int) -> Fraction:
    if p < 0 or q < 0:
        return Fraction(0)
    if p == 0 and q == 0:
        return Fraction(int(n == 1))
    return _p_y(n, p, q) + Fraction(2 * n, (n + 1) * (2 * n + 3)) * sum(
        (comb(n + s, n + 1) * _p_y(s, q - s, p - n - 1) for s in range(1, q + 1)), Fraction(0))


def exact_coefficients(function: str, k: int) -> list[Fraction]:
    """The coefficients of ``f_k(lam) = sum_q a_q lam^q`` in exact rational arithmetic.

    A plain reading of Jeffrey & Onishi's recurrence (corrected by Townsend 2018, his
    (5)-(9) and JO (4.6)-(4.11)); exponential cost, meant for ``k`` up to about 25, and for
    checking :func:`coefficient_table`.

    Examples
    --------
    >>> [str(a) for a in exact_coefficients("X11A", 3)]
    ['0', '-4', '27', '-4']
    """
    pfun = _p_x if _function(function) == "X11A" else _p_y
    return [2**k * pfun(1, k - q, q) for q in range(k + 1)]


# -- the recurrence, vectorised ---------------------------------------------------------------
def _recurrence_coefficients(is_x: bool, width: int) -> list:
    """The recurrence's coefficients as ``(n, s)`` arrays, ``0 <= n, s < width``."""
    import numpy as np
    from scipy.special import comb as binomial

    n = np.arange(width, dtype=float)[:, None]
    s = np.arange(width, dtype=float)[None, :]
    with np.errstate(divide="ignore", invalid="ignore"):
        if is_x:  # Townsend (2018) (5)-(8)
            C = binomial(n + s, n)
            A1 = C * n * (2*n + 1) * (2*n*s - n - s + 2) / (2 * (n + 1) * (2*s - 1) * (n + s))
            A2 = -C * n * (2*n - 1) / (2 * (n + 1))
            A3 = -C * n * (4*n*n - 1) / (2 * (n + 1) * (2*s + 1))
            B = -C * 2 * n / ((n + 1) * (2*n + 3))
            coefficients = [A1, A2, A3, B]
        else:     # JO (4.6)-(4.11)
            C = binomial(n + s, n + 1)
            A1 = C * (2*n + 1) / (2 * (n + 1)) * (3 * (n + s) - (n*s + 1) * (2*n*s - s - n + 2)) \
                / (s * (n + s) * (2*s - 1))
            A2 = C * n * (2*n - 1) / (2 * (n + 1))
            A3 = C * n * (4*n*n - 1) / (2 * (n + 1) * (2*s + 1))
            A4 = -C * 2 * (4*n*n - 1) / (3 * (n + 1))
            B = C * 2 * n / ((n + 1) * (2*n + 3))
            Q1 = C * s / (n + 1)
            Q2 = -C * 3 / (2 * n * s * (n + 1))
            coefficients = [A1, A2, A3, A4, B, Q1, Q2]
    for a in coefficients:  # n = 0 and s = 0 never occur; clear their inf/nan
        a[~np.isfinite(a)] = 0.0
        a[0, :] = 0.0
        a[:, 0] = 0.0
    return coefficients


def _recurrence(function: str, terms: int):
    """``P[k, q] = P_{1, k-q, q}`` for ``k <= terms``, in float64.

    A state ``(n, p, q)`` is stored by ``(n, p', q)`` with ``p' = p - n + 1`` (a state with
    ``p' < 0`` vanishes), in row ``(q, m)``, ``m = p' + 2n - 1``, column ``n`` of ``U``. A
    row's states all have the same total ``t = n + p + q = q + m``, and the rows of one total
    are contiguous: block ``t``. A state of total ``t`` sums over ``s`` the row ``(p', q)`` of
    block ``L = t + 1 - 2n`` (and rows of blocks ``L - 1``, ``L - 2``) against row ``n`` of a
    coefficient array. So, once block ``L`` is complete, one matrix product per term gives
    every state that reads it, for every ``n`` at once: the states ``(n, L - q, q)``,
    ``q = 1..L``, of the totals ``L + 2n - 1``. The sums over ``s`` stop at the largest ``n``
    of blocks up to ``L`` (the columns beyond are zero).
    """
    import numpy as np

    is_x = function == "X11A"
    top = terms + 2                     # state totals run to terms + 1
    width = top // 2 + 2                # n and s run to (t + 1) // 2

    def start(total):                   # the first row of block `total`: rows (total - b, b)
        return total * (total + 1) // 2

    rows = start(top + 1)
    UP = np.zeros((rows, width))
    UV = np.zeros((rows, width))
    UQ = None if is_x else np.zeros((rows, width))
    UP[start(1) + 1, 1] = UV[start(1) + 1, 1] = 1.0          # P_{1,0,0} = V_{1,0,0} = 1
    # Every product has the shape it has for MAX_TERMS, so that a row of the table does not
    # depend on how far the table goes (the cache serves shorter requests from a longer one):
    # all n a block serves up to MAX_TERMS, and the sums over s to the block's own largest n.
    coefficients = _recurrence_coefficients(is_x, (MAX_TERMS + 2) // 2 + 2)

    for L in range(1, terms + 1):
        n = np.arange(1, (MAX_TERMS + 2 - L) // 2 + 1)       # t = L + 2n - 1 <= MAX_TERMS + 1
        s = L // 2 + 2                                       # blocks <= L: n <= max(1, L // 2)
        q = np.arange(1, L + 1)

        def rows_of(U, total, q_first, q_last, shift):
            """Line ``q - 1`` holds row ``b = q - shift`` of block ``total`` for
            ``q_first <= q <= q_last``, and zeros for the other ``q`` in ``1..L``."""
            out = np.zeros((L, s))
            if total >= 0 and q_last >= q_first:
                first = start(total) + q_first - shift
                out[q_first - 1:q_last] = U[first:first + q_last - q_first + 1, :s]
            return out

        def times(a):
            return a[n, :s].T

        same = rows_of(UP, L, 1, L, 0)                        # (p', q)
        lower = rows_of(UP, L - 2, 1, L - 2, 0)               # (p' - 2, q)
        Pv = same @ times(coefficients[0]) + lower @ times(coefficients[1]) \
            + rows_of(UV, L - 2, 2, L, 2) @ times(coefficients[2])    # (p', q - 2)
        if is_x:
            B = coefficients[3]
        else:
            A4, B, Q1, Q2 = coefficients[3:]
            Pv += rows_of(UQ, L - 1, 1, L, 1) @ times(A4)                   # (p', q - 1)
            Qv = rows_of(UQ, L - 2, 1, L - 1, 1) @ times(Q1) \
                + rows_of(UP, L - 1, 1, L - 1, 0) @ times(Q2)               # (p'-1, q-1), (p'-1, q)
        Vv = Pv + lower @ times(B)                                            # (L, n)
        for j, nj in enumerate(n[L + 2 * n - 1 <= top - 1]):
            dest = start(L + 2 * nj - 1) + L - q + 2 * nj - 1                # row (q, p' + 2n - 1)
            UP[dest, nj] = Pv[:, j]
            UV[dest, nj] = Vv[:, j]
            if not is_x:
                UQ[dest, nj] = Qv[:, j]
    table = np.zeros((terms + 1, terms + 1))
    for k in range(terms + 1):
        q = np.arange(k + 1)
        table[k, :k + 1] = UP[start(k + 1) + k - q + 1, 1]   # row (q, k - q + 1), n = 1
    return table


_tables: dict[str, Any] = {}
_lock = threading.Lock()


def coefficient_table(function: str, terms: int = DEFAULT_TERMS):
    """``P[k, q] = P_{1,k-q,q}`` [1] for ``0 <= q <= k <= terms``: ``f_k = 2^k sum_q P lam^q``.

    Computed once per process and kept (a longer table serves every shorter request; its
    rows do not depend on how far it goes). Read-only.
    """
    _function(function)
    if not 8 <= int(terms) <= MAX_TERMS:
        raise ParameterError(f"terms = {terms!r} is not allowed; it must be an integer in "
                             f"[8, {MAX_TERMS}].")
    terms = int(terms)
    with _lock:
        table = _tables.get(function)
        if table is None or table.shape[0] <= terms:
            table = _recurrence(function, terms)
            table.setflags(write=False)
            _tables[function] = table
    return table[:terms + 1, :terms + 1]


def lubrication_coefficients(function: str, lam):
    """``(g1, g2, g3)`` [1] of the near-contact form of ``function`` at size ratio ``lam``.

    ``X11A ~ g1/xi + g2 ln(1/xi) + A11X + g3 xi ln(1/xi)`` (JO (3.17), Townsend (10)-(12));
    ``Y11A ~ g2 ln(1/xi) + A11Y + g3 xi ln(1/xi)`` (JO (4.16)), so ``g1 = 0`` for ``Y11A``.
    ``g1`` is the thesis' (6.21) and ``g2`` of ``Y11A`` its (6.23), in this normalisation.

    Examples
    --------
    >>> lubrication_coefficients("X11A", 1.0)
    (0.25, 0.225, 0.026785714285714284)
    """
    import numpy as np

    lam = np.asarray(lam, dtype=float)
    cube = (1.0 + lam) ** 3
    if _function(function) == "X11A":
        g1 = 2.0 * lam**2 / cube
        g2 = lam * (1.0 + 7.0 * lam + lam**2) / (5.0 * cube)
        g3 = (1.0 + 18.0 * lam - 29.0 * lam**2 + 18.0 * lam**3 + lam**4) / (42.0 * cube)
    else:
        g1 = np.zeros_like(lam)
        g2 = 4.0 * lam * (2.0 + lam + 2.0 * lam**2) / (15.0 * cube)
        g3 = 2.0 * (16.0 - 45.0 * lam + 58.0 * lam**2 - 45.0 * lam**3 + 16.0 * lam**4) \
            / (375.0 * cube)
    if lam.ndim == 0:
        return float(g1), float(g2), float(g3)
    return g1, g2, g3


def series_coefficients(function: str, lam, terms: int = DEFAULT_TERMS):
    """``c[k, i] = f_k(lam_i)/(2(1 + lam_i))^k`` [1] for ``k = 0..terms``.

    The series is ``X11A = sum_{k even} c_k (2/s)^k``. Evaluated as
    ``(1+lam)^-k sum_q P[k,q] lam^q`` for ``lam <= 1`` and, for ``lam > 1``, as
    ``(lam/(1+lam))^k sum_q P[k,q] lam^(q-k)``, so no power exceeds 1 (no overflow, and the
    sums are well conditioned: every term is within a factor 2 of the total in the tests).
    """
    import numpy as np

    table = coefficient_table(function, terms)
    lam = np.atleast_1d(np.asarray(lam, dtype=float))
    k = np.arange(table.shape[0])
    out = np.empty((k.size, lam.size))
    small = lam <= 1.0
    if small.any():
        lam_s = lam[small]
        powers = lam_s[None, :] ** k[:, None]
        out[:, small] = (table @ powers) * (1.0 + lam_s)[None, :] ** (-k[:, None])
    if (~small).any():
        lam_b = lam[~small]
        reversed_table = _reversed(function, table.shape[0] - 1)
        powers = (1.0 / lam_b)[None, :] ** k[:, None]
        out[:, ~small] = (reversed_table @ powers) * (lam_b / (1.0 + lam_b))[None, :] ** k[:, None]
    return out


@lru_cache(maxsize=8)
def _reversed(function: str, terms: int):
    import numpy as np

    table = coefficient_table(function, terms)
    out = np.zeros_like(table)
    for k in range(terms + 1):
        out[k, :k + 1] = table[k, k::-1]
    out.setflags(write=False)
    return out


def _remainder_coefficients(function: str, lam, terms: int):
    """``d[j-1, i] = c_{2j} - g1 - g2/j + g3/(j(j+1))`` for ``j = 1..terms//2``."""
    import numpy as np

    c = series_coefficients(function, lam, terms)
    g1, g2, g3 = lubrication_coefficients(function, np.atleast_1d(lam))
    j = np.arange(1, terms // 2 + 1, dtype=float)[:, None]
    return c[2:2 * (terms // 2) + 1:2] - g1 - g2 / j + g3 / (j * (j + 1.0))


def _h(x):
    """``h(x) = sum_j x^j/(j(j+1)) = 1 + (1-x) ln(1-x)/x``, accurate at both ends.

    ``x = 0`` is a removable singularity of the closed form; below 0.1 the series is used (17
    terms reach 1e-17 relative)."""
    import numpy as np

    x = np.asarray(x, dtype=float)
    out = np.empty_like(x)
    small = x < 0.1
    xs = x[small]
    acc = np.zeros_like(xs)
    power = np.ones_like(xs)
    for j in range(1, 18):
        power = power * xs
        acc += power / (j * (j + 1.0))
    out[small] = acc
    xb = x[~small]
    with np.errstate(divide="ignore", invalid="ignore"):
        out[~small] = np.where(xb == 1.0, 1.0, 1.0 + (1.0 - xb) * np.log1p(-xb) / xb)
    return out


def _geometry(xi):
    """``x = (2/s)^2``, ``x/(1-x)`` and ``ln(1-x)`` from ``xi`` without cancellation.

    ``1 - x = xi (4 + xi)/(2 + xi)^2`` exactly; forming it as ``1 - 4/(2+xi)^2`` would lose
    all digits of the dominant ``1/xi`` term at small gaps."""
    import numpy as np

    xi = np.asarray(xi, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        x = 4.0 / (2.0 + xi) ** 2
        ratio = 4.0 / (xi * (4.0 + xi))                    # x/(1-x)
        log_1mx = np.where(xi < 1.0, np.log(xi) + np.log1p(xi / 4.0) + np.log(4.0)
                           - 2.0 * (np.log(2.0) + np.log1p(xi / 2.0)), np.log1p(-x))
    infinite = np.isinf(xi)
    x = np.where(infinite, 0.0, x)
    ratio = np.where(infinite, 0.0, ratio)
    log_1mx = np.where(infinite, 0.0, log_1mx)
    return x, ratio, log_1mx


_CHUNK = 8192
_WINDOW_SUMS = 16     # partial sums sampled over the last half of the terms
_WINDOW_WEIGHT = 0.75  # weights of the estimate's two parts, from the measurement below
_TRANSIENT_WEIGHT = 4.0


def _transient_envelope(d, lam):
    """``(M, rho)``: the last coefficients' envelope ``max_j |d_j| rho^(J-j)``, ``J/2 <= j <=
    J``, and the rate ``rho = (1 + mu)^-2``, ``mu = min(lam, 1/lam)``, at which the
    coefficients of an unequal pair settle onto their lubrication form (the reason the series
    needs ``terms >> max(lam, 1/lam)``)."""
    import numpy as np

    lam = np.atleast_1d(lam)
    J = d.shape[0]
    rho = (1.0 + np.minimum(lam, 1.0 / lam)) ** -2.0
    j = np.arange(J // 2, J + 1, dtype=float)[:, None]
    M = np.max(np.abs(d[J // 2 - 1:J]) * rho[None, :] ** (J - j), axis=0)
    return M, rho


def _window(J: int):
    """The partial sums ``S_m`` (``m`` terms of the remainder) the estimate compares with."""
    import numpy as np

    return np.unique(np.linspace(J / 2, J, _WINDOW_SUMS + 1).astype(int))


def resistance(function: str, xi, lam, *, terms: int = DEFAULT_TERMS):
    """``X11A`` or ``Y11A`` [1] at every gap, with an absolute error estimate [1].

    The resummed series of this module's docstring; ``xi`` and ``lam`` broadcast together
    (``xi > 0``, ``xi = inf`` allowed; ``0 < lam``). No domain checks: use
    :class:`JeffreyOnishi` (or :func:`X11A`, :func:`Y11A`) for a checked evaluation.

    Returns
    -------
    value, error : numpy.ndarray [1]
        ``error`` estimates the truncation error of the remainder sum ``S_J = sum_{j<=J}
        d_{2j} x^j``, ``J = terms/2``, from two parts:

        .. math::

            0.75 \\max_{J/2 \\le m \\le J} |S_m - S_J|
            + 4\\, \\frac{M x^{J+1}}{1 - \\rho x}, \\qquad
            M = \\max_{J/2 \\le j \\le J} |d_{2j}| \\rho^{J-j},

        the spread of 17 partial sums over the last half of the terms (the remainder's
        coefficients oscillate in sign, so the last few partial sums can agree by chance) and
        a geometric bound on the tail of a pair far from equal (``rho = (1 + mu)^-2``,
        ``mu = min(lam, 1/lam)``). A convergence estimate, not a bound: the weights were
        chosen so that it is at least the error against 400 terms at every ``terms`` from 8
        to 240, ``lam`` from 0.01 to 20 and ``xi`` from ``1e-4`` to 10 (with a margin of
        1.35 at the worst point; tests/test_resistance_error_estimate.py). The plain change
        over the last 3/8 of the terms, used before, was up to 12 times too small.
    """
    import numpy as np

    _function(function)
    xi, lam = np.broadcast_arrays(np.asarray(xi, dtype=float), np.asarray(lam, dtype=float))
    shape = xi.shape
    xi, lam = xi.ravel(), lam.ravel()
    unique, inverse = np.unique(lam, return_inverse=True)
    d = _remainder_coefficients(function, unique, terms)       # (J, U)
    g1, g2, g3 = lubrication_coefficients(function, unique)
    envelope, rho = _transient_envelope(d, unique)
    x, ratio, log_1mx = _geometry(xi)
    value = 1.0 + g1[inverse] * ratio - g2[inverse] * log_1mx - g3[inverse] * _h(x)
    error = np.empty_like(value)
    J = d.shape[0]
    marks = {int(m): i for i, m in enumerate(_window(J))}
    for start in range(0, xi.size, _CHUNK):
        sl = slice(start, start + _CHUNK)
        dd = d[:, inverse[sl]]
        xs = x[sl]
        power = np.ones_like(xs)
        acc = np.zeros_like(xs)
        partial = np.empty((len(marks), xs.size))
        for j in range(J):
            power = power * xs
            acc += dd[j] * power
            if j + 1 in marks:
                partial[marks[j + 1]] = acc
        value[sl] += acc
        r = rho[inverse[sl]]
        error[sl] = _WINDOW_WEIGHT * np.max(np.abs(partial - acc[None, :]), axis=0) \
            + _TRANSIENT_WEIGHT * envelope[inverse[sl]] * power * xs / (1.0 - r * xs)
    return value.reshape(shape), error.reshape(shape)


def contact_constant(function: str, lam, *, terms: int = DEFAULT_TERMS):
    """The O(1) constant ``A11X`` or ``A11Y`` [1] of the near-contact form, from the series.

    ``A = 1 - g1/4 - g3 + sum_j d_{2j}`` (JO (3.22), (4.17), as Townsend (14a) writes them),
    with the same convergence estimate as :func:`resistance`.

    Returns
    -------
    constant, error : float or numpy.ndarray [1]

    Examples
    --------
    >>> a, err = contact_constant("X11A", 1.0)
    >>> round(a, 4), err < 1e-4
    (0.9954, True)
    """
    import numpy as np

    lam = np.asarray(lam, dtype=float)
    d = _remainder_coefficients(function, lam.ravel(), terms)
    g1, g2, g3 = lubrication_coefficients(function, lam.ravel())
    sums = np.cumsum(d, axis=0)
    envelope, rho = _transient_envelope(d, lam.ravel())
    partial = sums[_window(d.shape[0]) - 1]
    constant = 1.0 - g1 / 4.0 - g3 + sums[-1]
    error = _WINDOW_WEIGHT * np.max(np.abs(partial - sums[-1]), axis=0) \
        + _TRANSIENT_WEIGHT * envelope / (1.0 - rho)
    if lam.ndim == 0:
        return float(constant[0]), float(error[0])
    return constant.reshape(lam.shape), error.reshape(lam.shape)


def near_field(function: str, xi, lam, *, terms: int = DEFAULT_TERMS,
               order: str = "full"):
    """Jeffrey & Onishi's near-contact form of ``function`` [1], truncated at ``order``.

    ``"leading"``: ``g1/xi`` (``X11A``) or ``g2 ln(1/xi)`` (``Y11A``), the thesis'
    (6.21)/(6.23) in this normalisation; ``"logarithm"``: ``g1/xi + g2 ln(1/xi)``;
    ``"constant"``: plus ``A11X`` (:func:`contact_constant`); ``"full"``: plus
    ``g3 xi ln(1/xi)`` (JO (3.17), (4.15)). An asymptote for ``xi -> 0``.
    """
    import numpy as np

    orders = ("leading", "logarithm", "constant", "full")
    if order not in orders:
        raise ParameterError(f"order = {order!r} is not allowed; it must be one of "
                             f"{', '.join(orders)}.")
    xi, lam = np.broadcast_arrays(np.asarray(xi, dtype=float), np.asarray(lam, dtype=float))
    g1, g2, g3 = lubrication_coefficients(function, lam)
    log_inv = -np.log(xi)
    if _function(function) == "X11A":
        out = g1 / xi
        if order != "leading":
            out = out + g2 * log_inv
    else:
        out = g2 * log_inv
    if order in ("constant", "full"):
        unique, inverse = np.unique(lam.ravel(), return_inverse=True)
        constant, _ = contact_constant(function, unique, terms=terms)
        out = out + np.asarray(constant).ravel()[inverse].reshape(lam.shape)
    if order == "full":
        out = out + g3 * xi * log_inv
    return out


def far_field(function: str, xi, lam, *, terms: int = DEFAULT_TERMS):
    """The plain series ``sum_{k even <= terms} c_k (2/s)^k`` [1] with a tail estimate [1].

    Converges for every ``xi > 0``, but needs ``terms >> 1/xi`` near contact; the resummed
    :func:`resistance` is the one to use. The tail estimate is the geometric bound
    ``max|c| x^(K/2+1)/(1 - x)`` over the last four even coefficients.
    """
    import numpy as np

    xi, lam = np.broadcast_arrays(np.asarray(xi, dtype=float), np.asarray(lam, dtype=float))
    unique, inverse = np.unique(lam.ravel(), return_inverse=True)
    c = series_coefficients(function, unique, terms)[0::2][:, inverse]
    x, ratio, _ = _geometry(xi.ravel())
    powers = x[None, :] ** np.arange(c.shape[0])[:, None]
    value = np.sum(c * powers, axis=0)
    tail = np.max(np.abs(c[-4:]), axis=0) * x ** c.shape[0] * (1.0 + ratio)
    return value.reshape(xi.shape), tail.reshape(xi.shape)


def far_field_x12a(xi, lam, *, terms: int = DEFAULT_TERMS):
    """``X12A`` [1] from the odd terms of the series, ``-(2/(1+lam)) sum_{k odd} c_k (2/s)^k``.

    The force on sphere 2 (held still) when sphere 1 moves along the line of centres is
    ``-3 pi mu (a1 + a2) U X21A`` with ``X21A = X12A``; reciprocity makes ``X12A`` symmetric
    under ``lam -> 1/lam``. Far field only (no resummation): for tests and for checking.
    """
    import numpy as np

    xi, lam = np.broadcast_arrays(np.asarray(xi, dtype=float), np.asarray(lam, dtype=float))
    unique, inverse = np.unique(lam.ravel(), return_inverse=True)
    c = series_coefficients("X11A", unique, terms)[1::2][:, inverse]
    u = 2.0 / (2.0 + xi.ravel())
    powers = u[None, :] ** np.arange(1, 2 * c.shape[0], 2)[:, None]
    out = -2.0 / (1.0 + lam.ravel()) * np.sum(c * powers, axis=0)
    return out.reshape(xi.shape)


# -- the models ---------------------------------------------------------------------------------
#: ``terms = "auto"``: for each tolerance level (the largest level at or below ``rtol`` is
#: used; below 1e-5 every size ratio gets 400 terms), the size ratios ``lo <= lam <= hi`` for
#: which each candidate count's convergence estimate meets the level at every gap: the
#: smallest candidate that does is taken, 400 terms elsewhere. Measured with both functions
#: on 405 size ratios from 1e-3 to 20 and 241 gaps from ``xi = 1e-8`` to 100 (every bound a
#: grid step inside the measured one: 240 terms reach 1e-4 for 0.0174 <= lam <= 14.5, 280
#: for 0.0136-17.2, 320 for 0.0106-20, 360 for 0.0089-20 and 400 for 0.0075-20).
_AUTO_TERMS = {
    1e-3: ((240, 0.0038, 20.0), (280, 0.0032, 20.0), (320, 0.0027, 20.0), (360, 0.0024, 20.0)),
    1e-4: ((240, 0.018, 14.0), (280, 0.014, 16.5), (320, 0.011, 20.0), (360, 0.0092, 20.0)),
    1e-5: ((240, 0.088, 2.35), (280, 0.072, 4.25), (320, 0.059, 5.05), (360, 0.051, 6.0)),
}


def auto_terms(lam, rtol: float = 1e-4):
    """The number of terms ``terms = "auto"`` takes at each size ratio ``lam`` [1].

    The smallest of 240, 280, 320, 360 and 400 whose convergence estimate (:func:`resistance`)
    meets ``rtol`` at every gap for that size ratio, read from a table of size-ratio bounds
    measured at the tolerances 1e-3, 1e-4 and 1e-5 (the tightest level at or above ``rtol``
    is used; below 1e-5, 400 terms throughout). With the default ``rtol = 1e-4``: 240 terms
    for ``0.018 <= lam <= 14`` (the common case, whose values are those of ``terms = 240``),
    280 up to 16.5, 320 up to 20, and 360 or 400 below ``lam = 0.014``; 400 terms reach
    ``rtol`` down to ``lam = 0.0075``, below which the estimate still exceeds it (the
    model warns there).

    Returns
    -------
    numpy.ndarray of int
        The terms at each ``lam``, of ``lam``'s shape.

    Examples
    --------
    >>> auto_terms([0.005, 0.01, 0.1, 1.0, 16.0, 20.0]).tolist()
    [400, 360, 240, 240, 280, 320]
    """
    import numpy as np

    lam = np.asarray(lam, dtype=float)
    levels = [level for level in _AUTO_TERMS if level <= rtol]
    out = np.full(lam.shape, MAX_TERMS, dtype=int)
    if not levels:
        return out
    undecided = np.ones(lam.shape, dtype=bool)
    for count, low, high in _AUTO_TERMS[max(levels)]:
        take = undecided & (lam >= low) & (lam <= high)
        out[take] = count
        undecided &= ~take
    return out


class _Terms(Parameter):
    """``terms``: an integer in [8, 400], or ``"auto"`` (:func:`auto_terms`)."""

    def allowed(self) -> str:
        return (f"an integer in [8, {MAX_TERMS}], or 'auto' (240 to {MAX_TERMS} terms chosen "
                "from the size ratio)")

    def validate(self, value: Any, owner: str) -> Any:
        if isinstance(value, str) and value.strip().lower() == "auto":
            return "auto"
        return super().validate(value, owner)


_TERMS = _Terms("terms", "auto", "1", "highest power of 2/s in the series (even; the "
                "coefficients are computed once per process), or 'auto': 240 where that "
                "converges to rtol (1e-4 for the near-field form), up to 400 beyond",
                kind="int", low=8, high=MAX_TERMS)
_RTOL = Parameter("rtol", 1e-4, "1", "stated relative tolerance of the convergence check",
                  low=1e-15, high=1.0)
_UNCONVERGED = Parameter("unconverged", "warn", "", "when the convergence estimate exceeds "
                         "rtol: 'warn', 'raise' or 'ignore'", kind="str",
                         choices=("warn", "raise", "ignore"))


def _longest_table(function: str, terms: int) -> None:
    """Beyond 240 terms, the coefficients to 400 at once (2 s, once per process): the
    counts ``"auto"`` takes would otherwise rebuild the table for each longer one."""
    if terms > DEFAULT_TERMS:
        coefficient_table(function, MAX_TERMS)


def _by_terms(terms, lam, rtol: float, evaluate):
    """``evaluate(terms, mask)`` for each count of terms among the points (``mask`` None for
    all of them): one count for an integer ``terms``, and for ``"auto"`` those that
    :func:`auto_terms` gives at the ``lam`` (one count, all points, in the common case).
    Returns the values (and estimates), filled in group by group."""
    import numpy as np

    if terms != "auto":
        return evaluate(int(terms), None)
    levels = [level for level in _AUTO_TERMS if level <= rtol]
    if levels and lam.size:
        count, low, high = _AUTO_TERMS[max(levels)][0]
        if low <= lam.min() and lam.max() <= high:  # the common case, at two reductions' cost
            return evaluate(count, None)
    counts = auto_terms(lam, rtol)
    first = int(counts.flat[0]) if counts.size else DEFAULT_TERMS
    if counts.size == 0 or np.all(counts == first):
        return evaluate(first, None)
    out = None
    for count in np.unique(counts):
        mask = counts == count
        part = evaluate(int(count), mask)
        if out is None:
            out = tuple(np.empty(lam.shape) for _ in part)
        for whole, piece in zip(out, part):
            whole[mask] = piece
    return out


class JeffreyOnishi(PairResistance):
    """Exact ``X11A`` and ``Y11A`` of two spheres at any gap (Jeffrey & Onishi 1984).

    The resummed twin-multipole series of :mod:`solderpaste.hydrodynamics.jeffrey_onishi`,
    checked for convergence to ``rtol`` at every point.

    Parameters
    ----------
    terms : int or "auto"
        Highest power of ``2/s`` summed, 8 to 400. ``"auto"`` (the default) takes, at each
        size ratio, the fewest of 240, 280, ..., 400 that converge to ``rtol`` there
        (:func:`auto_terms`): 240 (the same values as ``terms = 240``) for ``0.018 <= lam <=
        14`` at the default ``rtol``, more towards ``lam = 20`` and below 0.018; it warns
        only below ``lam = 0.0075``. An integer is used at every size ratio.
    rtol : float [1]
        Relative tolerance of the convergence check (default 1e-4).
    unconverged : {"warn", "raise", "ignore"}
        What a point whose convergence estimate exceeds ``rtol`` gives.
    min_gap : float [1]
        Smallest scaled gap evaluated, as for :class:`~solderpaste.core.resistance.PairResistance`.
    below_min_gap : {"raise", "clamp"}
        Gaps below ``min_gap``, as for :class:`~solderpaste.core.resistance.PairResistance`.

    Examples
    --------
    >>> import solderpaste
    >>> model = solderpaste.load("resistance", "jeffrey-onishi")
    >>> round(model.squeeze(0.01, 1.0), 3), round(model.shear(0.01, 1.0), 4)
    (27.034, 1.767)
    """

    name = "jeffrey-onishi"
    summary = "Exact two-sphere resistance X11A, Y11A (Jeffrey & Onishi 1984) at any gap"
    references = _REFERENCES
    min_size_ratio: ClassVar[float] = 0.0
    max_size_ratio: ClassVar[float] = 20.0
    parameters = PairResistance.parameters + (_TERMS, _RTOL, _UNCONVERGED)

    def _squeeze(self, xi, lam):
        return self._checked("X11A", xi, lam)

    def _shear(self, xi, lam):
        return self._checked("Y11A", xi, lam)

    def _series(self, function, xi, lam):
        """``(value, error, terms)``: :func:`resistance` with this model's ``terms`` (an
        array of the counts used where ``terms = "auto"`` chose more than one)."""
        import numpy as np

        def evaluate(count, mask):
            _longest_table(function, count)
            if mask is None:
                return (*resistance(function, xi, lam, terms=count),
                        np.broadcast_to(count, xi.shape))
            return (*resistance(function, xi[mask], lam[mask], terms=count),
                    np.full(int(mask.sum()), count))

        return _by_terms(self.terms, lam, self.rtol, evaluate)

    def _error(self, which, xi, lam):
        return self._series("X11A" if which == "squeeze" else "Y11A", xi, lam)[1]

    def _checked(self, function, xi, lam):
        import numpy as np

        value, error, used = self._series(function, xi, lam)
        if self.unconverged != "ignore":
            relative = error / np.abs(value)
            bad = relative > self.rtol
            if bad.any():
                most = int(np.max(used[bad]))
                if self.terms != "auto":
                    advice = "raise terms (up to 400) or rtol."
                    shown = f"terms = {self.terms}"
                elif most < MAX_TERMS:
                    advice = "give terms (up to 400) or raise rtol."
                    shown = f"terms = 'auto' (up to {most} there)"
                else:
                    advice = ("no more terms are available (for lam below about 0.0075 the "
                              "series needs more than 400): raise rtol, or give "
                              "unconverged = 'ignore' to accept the estimate.")
                    shown = f"terms = 'auto' ({most} there, the most)"
                message = (f"{function} of {self._owner()}: the series has not converged to "
                           f"rtol = {self.rtol:g} with {shown} at {int(bad.sum())} "
                           f"of {bad.size} points (worst estimate {float(relative.max()):.2g} at "
                           f"lam = {float(np.broadcast_to(lam, bad.shape)[bad].max()):.4g}); "
                           + advice)
                if self.unconverged == "raise":
                    raise ParameterError(message)
                warnings.warn(message, SeriesConvergenceWarning, stacklevel=6)
        return value


_ORDER = Parameter("order", "full", "", "terms of the near-contact form kept: 'leading' "
                   "(g1/xi; g2 ln(1/xi) across), 'logarithm', 'constant' (+ A11X, A11Y), 'full' "
                   "(+ g3 xi ln(1/xi))", kind="str",
                   choices=("leading", "logarithm", "constant", "full"))


class JeffreyOnishiNearField(PairResistance):
    """Jeffrey & Onishi's near-contact asymptote ``g1/xi + g2 ln(1/xi) + A + g3 xi ln(1/xi)``.

    An asymptote for ``xi -> 0``, declared for ``xi < max_gap`` (0.1 by default); ``order``
    keeps fewer terms, down to the thesis' leading order. The constants ``A11X``, ``A11Y`` are
    computed from the series (:func:`contact_constant`) with ``terms`` terms; ``"auto"`` (the
    default) takes them as :class:`JeffreyOnishi` does at its default ``rtol = 1e-4``
    (:func:`auto_terms`: 240 for ``0.018 <= lam <= 14``; 240 terms left ``A11Y`` 3.5e-3 off
    at ``lam = 16``, 280 leave 6e-4).
    """

    name = "jeffrey-onishi-near-field"
    summary = "Jeffrey & Onishi's near-contact form g1/xi + g2 ln(1/xi) + A + g3 xi ln(1/xi)"
    references = _REFERENCES
    min_size_ratio: ClassVar[float] = 0.0
    max_size_ratio: ClassVar[float] = 20.0
    gap_measure: ClassVar[str] = "xi"
    parameters = PairResistance.parameters + (
        _ORDER, max_gap_parameter(0.1, "xi = 2 delta/(a1 + a2)"), BEYOND_MAX_GAP, _TERMS)

    def _form(self, function, xi, lam):
        def evaluate(count, mask):
            _longest_table(function, count)
            if mask is None:
                return (near_field(function, xi, lam, terms=count, order=self.order),)
            return (near_field(function, xi[mask], lam[mask], terms=count, order=self.order),)

        return _by_terms(self.terms, lam, 1e-4, evaluate)[0]

    def _squeeze(self, xi, lam):
        return self._form("X11A", xi, lam)

    def _shear(self, xi, lam):
        return self._form("Y11A", xi, lam)


@lru_cache(maxsize=16)
def _default_model(terms: int | str, rtol: float) -> JeffreyOnishi:
    return JeffreyOnishi(terms=terms, rtol=rtol)


def _terms_key(terms):
    """``terms`` as the cache key of :func:`_default_model`: ``"auto"`` or an int (a bad
    value is refused by the model, naming it)."""
    if isinstance(terms, str):
        return terms
    try:
        return int(terms) if float(terms) == int(terms) else terms
    except (TypeError, ValueError, OverflowError):
        return terms


def X11A(xi, lam, *, terms: int | str = "auto", rtol: float = 1e-4,  # noqa: N802
         errors: str = "raise"):
    """Exact squeeze resistance ``X11A(xi, lam)`` [1] (Jeffrey & Onishi 1984).

    Force on sphere 1 moving at ``U`` towards sphere 2 held still, along the line of centres:
    ``6 pi mu a1 U X11A``.

    Parameters
    ----------
    xi : float, array_like or xarray.DataArray [1]
        Scaled surface gap ``2 delta/(a1 + a2)``, ``> 0`` (``inf``: isolated spheres).
    lam : float, array_like or xarray.DataArray [1]
        Size ratio ``a2/a1`` in ``(0, 20]``.
    terms, rtol : int or "auto", float
        Series length (8 to 400, or ``"auto"``: chosen from the size ratio,
        :func:`auto_terms`) and the tolerance of its convergence check
        (:class:`JeffreyOnishi`).
    errors : {"raise", "nan"}
        Outside the domain: raise, or return NaN there.

    Examples
    --------
    >>> round(X11A(0.1, 1.0), 4)    # equal spheres: 1/(4 xi) = 2.5 is 38 % low
    4.0321
    """
    return _default_model(_terms_key(terms), float(rtol)).squeeze(xi, lam, errors=errors)


def Y11A(xi, lam, *, terms: int | str = "auto", rtol: float = 1e-4,  # noqa: N802
         errors: str = "raise"):
    """Exact shear resistance ``Y11A(xi, lam)`` [1] (Jeffrey & Onishi 1984): the force on
    sphere 1 translating across the line of centres, sphere 2 still, neither rotating, is
    ``6 pi mu a1 U Y11A``. Parameters as for :func:`X11A`.

    Examples
    --------
    >>> round(Y11A(0.001, 1.0), 4)  # ln(1/xi)/6 = 1.1513 alone is about half of it
    2.1497
    """
    return _default_model(_terms_key(terms), float(rtol)).shear(xi, lam, errors=errors)
