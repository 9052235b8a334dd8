"""Parametric size distributions: equal spheres, the truncated normal, the log-normal.

All sizes are particle **radii** [m] (thesis section 5.3.1 works with radii: "the mean radius
and standard deviation of spheres", Appendix 1). The thesis' own examples are dimensionless
(mean radius 1): a packing is scale-free, so ``mean = 1.0`` is as good as ``mean = "15 um"``.

References
----------
.. [1] Thesis section 5.3.1: normal density (5.8) and Box–Muller sampling (5.9, 5.10);
   log-normal density (5.11)–(5.16); Figures 5.10 (N(1, 0.2²), 3 000 draws) and 5.11
   (log-normal with mean 1 and standard deviation 0.25 of r, 3 000 draws).
.. [2] Appendix 1, subroutine GENERATE: flag 1 equal, flag 2 normal with negative radii
   redrawn (``goto 8``), flag 3 log-normal ``exp(r + xigma * N(0, 1))``.
"""

from __future__ import annotations

import math
import sys
from typing import ClassVar

from solderpaste.core.distribution import SizeDistribution, WeightedView, radius_power
from solderpaste.core.errors import ParameterError
from solderpaste.core.parameters import Parameter

__all__ = ["EqualDistribution", "NormalDistribution", "LognormalDistribution"]

_SQRT_2PI = math.sqrt(2.0 * math.pi)
#: ``ln`` of the largest float: ``exp(x)`` overflows for ``x`` above it.
_LOG_FLOAT_MAX = math.log(sys.float_info.max)
#: The normal's ``std`` where none is given, with the ``mean`` of 1 only (Figure 5.10).
_FIGURE_5_10_STD = 0.2
#: ``ln 2``: ``exp(t)`` is split into a power of two and a factor near 1 (:func:`_power_exp`).
_LN2 = math.log(2.0)
#: Where ``d (m + d/2) <= 1``, ``d = r/std`` and ``m = mean/std``, the normal's cdf at ``r``
#: is integrated directly, ``f(0) std ∫_0^d exp(m t - t²/2) dt``: there ``Phi(z) - Phi(-m)``
#: and ``1 - Phi(z)/Phi(-m)`` cancel (to a relative error ``1e-16 std/r``).
_NEAR = 1.0
#: Gauss–Legendre nodes for that integral: its exponent varies by at most ``_NEAR`` over it,
#: which 12 nodes resolve to an ulp (the node error is below 1e-20).
_NEAR_NODES = 12
#: Half-width [1] of the window, in standard deviations, that the normal's fractional moments
#: are integrated over: the integrand outside is below ``exp(-38²/2) = 1e-314`` of its peak.
_WINDOW = 38.0
#: Below this ``mean / std`` the truncated normal is the half-normal to the last digit (it
#: differs by a relative ``m sqrt(k)`` or so): its fractional moments are the closed form.
_HALF_NORMAL = 1e-20
#: The nodes and weights of Gauss–Legendre on ``[0, 1]``, by number of nodes, built on
#: first use (numpy is imported lazily).
_GAUSS_LEGENDRE: dict = {}
#: The integer-order partial moment's recurrence is kept where its running error bound is
#: below this (relative); elsewhere, while ``s^k f(s)`` still rises at ``r``, it subtracts
#: the boundary term ``r^j f(r)`` from a larger sum (measured against mpmath for N(1, 0.2²):
#: ``k = 3`` 2e-5 off at ``r = mean/1000``, 2e-13 at ``0.3 mean``; ``k = 64`` 3e-3 at half
#: the peak of ``s^k f(s)``; below 3e-15 from that peak up), and the partial moment is
#: integrated instead (:meth:`NormalDistribution._rising_moment`). The bound overestimates
#: by up to 10 times: a lower one sends more radii to the quadrature (2.5 times the cost
#: of the volume-weighted cdf at 5e-15) for no digit.
_RECURRENCE_TOLERANCE = 1e-14
#: The pieces of :meth:`NormalDistribution._rising_moment`'s integral: the exponent drop
#: ``u`` [1] at each piece's end and its Gauss–Legendre nodes (below ``exp(-40)`` = 4e-18 of
#: the integrand's largest value nothing is left). Four pieces of 12 nodes, and none past
#: ``y = 1`` (mostly two or three are left): the volume-weighted cdf of 1e5 radii is 2.2-2.8
#: times faster than with the eight 12-node pieces to ``u = 50`` used before, and as
#: accurate against mpmath (``3e-14 + 2 z² eps``; tests/test_normal_volume_cdf.py).
_RISING_PIECES = ((3.0, 12), (9.0, 12), (20.0, 12), (40.0, 12))


def _gauss_legendre(n: int = _NEAR_NODES):
    if n not in _GAUSS_LEGENDRE:
        import numpy as np

        nodes, weights = np.polynomial.legendre.leggauss(n)
        _GAUSS_LEGENDRE[n] = (0.5 * (nodes + 1.0), 0.5 * weights)
    return _GAUSS_LEGENDRE[n]


def _power_exp(x: float, k: float, t: float) -> float:
    """``x^k exp(t)`` for ``x > 0``, rounded once even where ``x^k`` or ``exp(t)`` alone is
    beyond the floats or subnormal (``(1e-5)^63.5 = 1e-318`` times ``exp(200)``): ``x^k`` is
    taken as ``mant^k 2^(e k)`` (``x = mant 2^e``) and the powers of two are applied last."""
    import numpy as np

    with np.errstate(over="ignore", under="ignore"):
        power = radius_power(x, k)
        if sys.float_info.min <= power <= sys.float_info.max and abs(t) < _LOG_FLOAT_MAX:
            return power * float(np.exp(t))  # both normal: one rounding each, as before
        if not math.isfinite(t):
            return 0.0 if t < 0.0 else math.inf
        mant, e = math.frexp(x)
        ek = e * k
        n = math.floor(ek)
        j = math.floor(t / _LN2)
        head = mant ** k * 2.0 ** (ek - n) * math.exp(t - j * _LN2)  # in [2^-64, 8)
        return float(np.ldexp(head, n + j))  # inf beyond the floats, 0 below them


def _power_exp_array(x, k: float, t):
    """``x^k exp(t)`` elementwise for arrays ``x > 0`` (or 0) and ``t``: the product where both
    factors are normal floats, :func:`_power_exp` (rounded once) where one alone under- or
    overflows (``(1e-300)^4`` times a density)."""
    import numpy as np

    x, t = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(t, dtype=float))
    with np.errstate(over="ignore", under="ignore", divide="ignore", invalid="ignore"):
        power = x ** k
        out = power * np.exp(t)
    odd = ~((power >= sys.float_info.min) & (power <= sys.float_info.max)
            & (np.abs(t) < _LOG_FLOAT_MAX))
    if odd.any():
        out[odd] = [0.0 if a == 0.0 else _power_exp(float(a), k, float(b))
                    for a, b in zip(x[odd], t[odd])]
    return out


def _log_ratio(x: float, y: float) -> float:
    """``ln(x / y)`` for ``x, y > 0``: of the quotient where it is a normal float (one rounding
    fewer than ``ln x - ln y``), of each apart where it is subnormal or beyond the floats."""
    ratio = x / y
    if sys.float_info.min <= ratio <= sys.float_info.max:
        return math.log(ratio)
    return math.log(x) - math.log(y)


def _is_integer_order(k: float) -> bool:
    return float(k).is_integer() and 0 <= k <= 64


def _length_text(length: float) -> str:
    """A length [m] as a short string with a unit, e.g. ``'1.5 um'`` (for error messages)."""
    for unit, scale in (("m", 1.0), ("mm", 1e-3), ("um", 1e-6), ("nm", 1e-9)):
        if length >= scale:
            return f"{length / scale:.3g} {unit}"
    return f"{length:.3g} m"


class EqualDistribution(SizeDistribution):
    """Equal (monodisperse) spheres: every radius is ``radius``.

    The density is a Dirac delta at ``radius``: :meth:`pdf` is ``inf`` there and 0 elsewhere,
    :meth:`atoms` gives ``([radius], [1])``.

    Parameters
    ----------
    radius : float [m]
        The radius of every particle (default 1: the thesis' dimensionless unit radius).

    Examples
    --------
    >>> from solderpaste.distributions.parametric import EqualDistribution
    >>> d = EqualDistribution(radius=15e-6)
    >>> d.mean, d.std, d.cdf(15e-6)
    (1.5e-05, 0.0, 1.0)
    """

    name: ClassVar[str] = "equal"
    summary: ClassVar[str] = "Equal (monodisperse) spheres of one radius"
    references: ClassVar[tuple[str, ...]] = ("Thesis 5.3.1; Appendix 1, flag 1",)
    parameters: ClassVar[tuple[Parameter, ...]] = (
        Parameter("radius", 1.0, "m", "radius of every particle", low=0.0,
                  low_inclusive=False),
    )

    def _support(self):
        return self.radius, self.radius

    def _pdf(self, r):
        import numpy as np

        return np.where(r == self.radius, np.inf, 0.0)

    def _cdf(self, r):  # only reached for r < radius
        import numpy as np

        return np.zeros(np.shape(r))

    def _ppf(self, q):
        import numpy as np

        return np.full(np.shape(q), self.radius)

    def _isf(self, p):
        return self._ppf(p)

    def _atoms(self):
        import numpy as np

        return np.array([self.radius]), np.array([1.0])

    def _has_density(self) -> bool:
        return False

    def _moment(self, k: float) -> float:
        return radius_power(self.radius, k)

    def _partial_moment(self, k, r):
        import numpy as np

        return np.where(r >= self.radius, radius_power(self.radius, k), 0.0)

    @property
    def variance(self) -> float:
        return 0.0

    def _sample(self, n, rng):
        import numpy as np

        # Consumes no random numbers, as Appendix 1's flag 1 (x(1,i) = r).
        return np.full(n, self.radius)

    def _volume_weighted(self):
        return WeightedView(self, 3.0, equivalent=self)

    def _central_radius(self) -> float:
        return self.radius


class NormalDistribution(SizeDistribution):
    """Normal radii (5.8) truncated to ``r > 0``.

    The thesis draws ``r = E(r) + sigma x`` with ``x`` standard normal (5.9, 5.10) and
    Appendix 1 redraws a negative radius, so the radii follow the parent ``N(mean, std²)``
    conditioned on ``r > 0``:

    .. math::

        f(r) = \\frac{\\varphi\\left((r-\\mu)/\\sigma\\right)}{\\sigma\\,\\Phi(\\mu/\\sigma)},
        \\qquad r > 0,

    with :math:`\\varphi`, :math:`\\Phi` the standard normal density and cdf. The truncation is
    in every function (pdf, cdf, quantiles, moments); it matters only when ``std`` is a
    sizeable fraction of ``mean`` (``Phi(-mean/std) = 2.9e-7`` for the thesis' N(1, 0.2²)).
    Tails are computed with ``log_ndtr``/``ndtri_exp`` so that the quantiles stay accurate
    down to upper-tail probabilities of 1e-300; near ``r = 0`` the cdf and its quantiles are
    ``f(0)`` times an integral, free of the cancellation of ``Phi(z) - Phi(-mean/std)``, so
    that they keep their relative accuracy (the cdf within ``4e-15 + z² eps`` of mpmath's,
    ``z = (r - mean)/std``, its quantiles within 2e-13) for ``mean/std`` from 1e-3 to 1e300.
    ``std = 0`` is the ``equal`` distribution.

    Parameters
    ----------
    mean : float [m]
        Mean radius of the untruncated parent, ``mu`` (default 1, Figure 5.10).
    std : float [m]
        Standard deviation of the untruncated parent, ``sigma >= 0``. Required with any
        ``mean`` but 1: only the thesis' dimensionless N(1, 0.2²) of Figure 5.10 has a
        default (0.2), so that ``mean = "15 um"`` alone is refused rather than given a 0.2 m
        spread. The truncated distribution's own :attr:`mean` and :attr:`std` differ from
        these by the truncation (negligibly for ``std < mean / 4``).

    Raises
    ------
    ParameterError
        If ``std`` is left out with a ``mean`` other than 1, or if ``E[R^2]`` (about
        ``mean² + std²``) overflows the floats (``mean`` or ``std`` above about 1.3e154 m).

    Examples
    --------
    >>> from solderpaste.distributions.parametric import NormalDistribution
    >>> d = NormalDistribution(mean=1.0, std=1.0)
    >>> d.cdf(0.0), round(d.mean, 10)   # mean = 1 + phi(1)/Phi(1)
    (0.0, 1.2875999709)
    """

    name: ClassVar[str] = "normal"
    summary: ClassVar[str] = "Normal radii (5.8) truncated at r > 0"
    references: ClassVar[tuple[str, ...]] = (
        "Thesis 5.3.1, (5.8)-(5.10), Figure 5.10; Appendix 1, flag 2",)
    shadowed_parameters: ClassVar[tuple[str, ...]] = ("mean", "std")  # the properties
    parameters: ClassVar[tuple[Parameter, ...]] = (
        Parameter("mean", 1.0, "m", "mean radius of the untruncated normal parent", low=0.0,
                  low_inclusive=False),
        Parameter("std", None, "m", "standard deviation of the untruncated normal parent; "
                  "required unless mean = 1 (then 0.2, Figure 5.10)", low=0.0, optional=True),
    )

    def _check_parameters(self) -> None:
        # The parameters are read through _mu and _sigma: ``mean`` and ``std`` are the
        # interface's properties (the truncated distribution's own mean and std).
        mean, std = self._params["mean"], self._params["std"]
        if std is None:
            if mean != 1.0:
                raise ParameterError(
                    f"{self._owner()}: parameter 'std' is not given; its default 0.2 m "
                    "belongs only with mean = 1 m (the thesis' dimensionless N(1, 0.2²), "
                    f"Figure 5.10), not with mean = {mean:.6g} m: give std too, e.g. std = "
                    f"{_length_text(0.1 * mean)!r} (a tenth of the mean).")
            std = _FIGURE_5_10_STD
            self._params["std"] = std  # what was used, for provenance and equality
        object.__setattr__(self, "_mu", mean)
        object.__setattr__(self, "_sigma", std)
        second = self._moment(2.0)
        if not math.isfinite(second):
            raise ParameterError(
                f"{self._owner()}: parameters mean = {mean!r} m and std = {std!r} m are not "
                f"allowed: they give E[R^2] = {second!r} m², beyond the floats; mean² + std² "
                f"must stay below {sys.float_info.max:.4g} m² (mean and std below about "
                "1.3e154 m). Give the radii in metres, e.g. mean = '15 um', std = '2 um'.")

    # -- helpers -----------------------------------------------------------------------------
    @property
    def _degenerate(self) -> bool:
        return self._sigma == 0.0

    @property
    def _a(self) -> float:
        """The truncation point ``0`` in standard units: ``a = -mean/std``."""
        return -self._mu / self._sigma

    @property
    def _log_mass(self) -> float:
        """``ln Phi(mean/std)``: the log of the parent's probability of ``r > 0``."""
        from scipy import special

        return float(special.log_ndtr(self._mu / self._sigma))

    def _z(self, r):
        import numpy as np

        # A radius near the largest float over a small std is beyond the floats: z = inf is
        # the right answer for every kernel (a density and tail of 0), not a warning.
        with np.errstate(over="ignore"):
            return (r - self._mu) / self._sigma

    def _standard_density(self, r):
        """``std f(r) = phi(z) / Phi(mean/std)`` [1]: the density per standard deviation,
        finite where ``f`` itself overflows (``std`` below 1e-308)."""
        import numpy as np

        z = self._z(r)
        with np.errstate(over="ignore"):  # z^2 beyond the floats: exp(-inf) = 0, exactly so
            return np.exp(-0.5 * z * z - self._log_mass) / _SQRT_2PI

    # -- kernels -----------------------------------------------------------------------------
    def _support(self):
        if self._degenerate:
            return self._mu, self._mu
        return 0.0, math.inf

    def _pdf(self, r):
        import numpy as np

        if self._degenerate:
            return np.where(r == self._mu, np.inf, 0.0)
        z = self._z(r)
        with np.errstate(over="ignore"):  # z^2 beyond the floats: exp(-inf) = 0, exactly so
            return np.exp(-0.5 * z * z - self._log_mass) / (self._sigma * _SQRT_2PI)

    def _cdf(self, r):
        import numpy as np
        from scipy import special

        if self._degenerate:
            return np.zeros(np.shape(r))
        r = np.asarray(r, dtype=float)
        z = self._z(r)
        delta = self._delta(r)
        # 0 at r = 0, and wherever Phi(z) is below exp(-1.8e308) (ln Phi(z) = -inf: a mean
        # 1e160 std above r, where the log-space difference below would be -inf + inf)
        out = np.zeros(r.shape)
        near = self._is_near(delta)
        if near.any():
            integral = self._near_integral(delta[near])
            out[near] = np.exp(self._log_density_at_zero() + np.log(integral))
        upper = ~near & (z > 0.0)
        if upper.any():
            out[upper] = 1.0 - special.ndtr(-z[upper]) / math.exp(self._log_mass)
        lower = ~near & (z <= 0.0) & (delta > 0.0)
        if lower.any():
            # (Phi(z) - Phi(a)) / Z without cancellation in the far lower tail
            log_z = special.log_ndtr(z[lower])
            inside = log_z > -math.inf
            part = np.zeros(log_z.shape)
            log_z = log_z[inside]
            part[inside] = np.exp(log_z - self._log_mass) * -np.expm1(
                special.log_ndtr(self._a) - log_z)
            out[lower] = part
        return out

    def _sf(self, r):
        import numpy as np
        from scipy import special

        if self._degenerate:
            return np.ones(np.shape(r))
        # P(R > r) = Phi(-z)/Phi(mu/sigma) exactly: no subtraction anywhere.
        return np.exp(special.log_ndtr(-self._z(r)) - self._log_mass)

    def _ppf(self, q):
        import numpy as np
        from scipy import special

        if self._degenerate:
            return np.full(np.shape(q), self._mu)
        q = np.asarray(q, dtype=float)
        mass = math.exp(self._log_mass)
        low_part = special.ndtri(special.ndtr(self._a) + q * mass)
        with np.errstate(divide="ignore"):
            upper = -special.ndtri_exp(np.log1p(-q) + self._log_mass)
        z = np.where(q <= 0.5, low_part, upper)
        out = np.maximum(self._mu + self._sigma * z, 0.0)
        out[q <= 0.0] = 0.0  # (from _isf's ppf(1 - p), where mu + sigma a need not round to 0)
        near = self._near_quantile_region(q)
        if near.any():
            out[near] = self._sigma * self._near_quantile(q[near], out[near] / self._sigma)
        return out

    def _isf(self, p):
        import numpy as np
        from scipy import special

        if self._degenerate:
            return np.full(np.shape(p), self._mu)
        z = -special.ndtri_exp(np.log(p) + self._log_mass)
        r = self._mu + self._sigma * z
        return np.where(p < 0.5, r, self._ppf(1.0 - p))

    def _delta(self, r):
        """``d = r / std`` [1]: ``z - a`` without the cancellation of ``z + mean/std``."""
        import numpy as np

        with np.errstate(over="ignore"):  # r/std beyond the floats: inf, far from r = 0
            return np.asarray(r, dtype=float) / self._sigma

    def _is_near(self, delta):
        """Where ``0 < d`` and ``d (m + d/2) <= 1`` (``m = mean/std``): the radii whose cdf
        :meth:`_near_integral` gives (the exponent of its integrand stays within 1)."""
        import numpy as np

        m = self._mu / self._sigma
        with np.errstate(over="ignore", invalid="ignore"):  # inf * 0 only where delta = 0
            return (delta > 0.0) & (delta * (m + 0.5 * delta) <= _NEAR)

    def _near_integral(self, delta):
        """``∫_0^d exp(m t - t²/2) dt`` [1] for radii :meth:`_is_near`, ``m = mean/std``, by
        Gauss–Legendre: ``F(r) = std f(0)`` times it, exactly (no cancellation)."""
        import numpy as np

        nodes, weights = _gauss_legendre()
        t = np.multiply.outer(delta, nodes)
        return delta * (np.exp(t * (self._mu / self._sigma - 0.5 * t)) @ weights)

    def _log_density_at_zero(self) -> float:
        """``ln(std f(0)) = -m²/2 - ln sqrt(2 pi) - ln Phi(m)``, ``m = mean/std`` (``-inf``
        where ``m²`` overflows: the density at 0 is then below every float)."""
        m = self._mu / self._sigma
        return -0.5 * m * m - math.log(_SQRT_2PI) - self._log_mass

    def _near_limit(self) -> float:
        """The largest ``d`` that :meth:`_is_near`, the root of ``d (m + d/2) = 1``."""
        m = self._mu / self._sigma
        if m > 1e150:  # its cdf is below exp(-1e300): no probability is there
            return 0.0
        return 2.0 * _NEAR / (m + math.sqrt(m * m + 2.0 * _NEAR))

    def _near_quantile_limit(self) -> float:
        """The largest ``d`` whose quantile :meth:`_near_quantile` finds: below it
        ``mu + sigma ndtri(Phi(a) + q Phi(-a))`` cancels (to ``eps max(m, 1) / d``: 2e-14 at
        ``d = max(m, 1) / 100``); above, that is kept (one ndtri per draw, not Newton's)."""
        return min(self._near_limit(), 0.01 * max(1.0, self._mu / self._sigma))

    def _near_quantile_region(self, q):
        """Where the quantile of ``q`` lies at a ``d`` below :meth:`_near_quantile_limit`."""
        import numpy as np

        limit = self._near_quantile_limit()
        if limit == 0.0:
            return np.zeros(np.shape(q), dtype=bool)
        top = self._log_density_at_zero() + math.log(float(self._near_integral(limit)))
        with np.errstate(divide="ignore"):
            return (q > 0.0) & (np.log(q) <= top)

    def _near_quantile(self, q, start):
        """``d`` [1] with ``std f(0) ∫_0^d exp(m t - t²/2) dt = q``, by Newton's method in
        ``ln d`` (nearly linear there: the integral is ``d`` times a factor within ``e^±1``),
        started from ``start`` (the quantile from ``Phi(z) = Phi(a) + q Phi(-a)``: close,
        but far off or 0 for the smallest ``q``) or, where it is 0, ``d = q / (std f(0))``,
        and one step in ``d`` to finish."""
        import numpy as np

        m = self._mu / self._sigma
        target = np.log(q) - self._log_density_at_zero()
        limit = math.log(self._near_quantile_limit())
        with np.errstate(divide="ignore"):
            log_d = np.minimum(np.where(start > 0.0, np.log(start), target), limit)
        # converged once a step is within the rounding of the target (-ln q up to 745)
        tolerance = 8.0 * sys.float_info.epsilon * (1.0 + np.abs(target))
        for _ in range(12):  # (2 from a close start, 6 from a factor e or a subnormal d)
            delta = np.exp(log_d)
            integral = self._near_integral(delta)
            step = (np.log(integral) - target) * integral / (
                delta * np.exp(delta * (m - 0.5 * delta)))
            log_d = log_d - step
            if np.all(np.abs(step) <= tolerance):
                break
        delta = np.exp(log_d)
        log_f0 = self._log_density_at_zero()
        if log_f0 > -700.0:
            # a last step in d itself: ln q carries an ulp of up to 745 (1.6e-13 of d for
            # q = 1e-300), q / (std f(0)) only that of ln f(0)
            with np.errstate(under="ignore"):
                residual = q * math.exp(-log_f0) - self._near_integral(delta)
            delta = delta + residual / np.exp(delta * (m - 0.5 * delta))
        return delta

    def _atoms(self):
        import numpy as np

        if self._degenerate:
            return np.array([self._mu]), np.array([1.0])
        return super()._atoms()

    def _has_density(self) -> bool:
        return not self._degenerate

    def _breakpoints(self):
        return (self._mu,)

    def _partial_moment(self, k, r):
        """``∫_0^r s^k f(s) ds``: for integer ``k`` by the recurrence that integration by parts
        gives for the Gaussian, ``P_{j+1} = mu P_j + sigma² (j P_{j-1} - r^j f(r) + 0^j f(0))``,
        started from ``P_0 = F(r)`` (every term positive for ``r >> 0``: no cancellation),
        with a running bound of its rounding error; where that bound exceeds
        :data:`_RECURRENCE_TOLERANCE` and ``s^k f(s)`` still rises at ``r`` (the recurrence
        then cancels: near ``r = 0`` it lost every digit) by :meth:`_rising_moment`, within
        ``3e-14 + 2 z² eps`` of mpmath (``z = (r - mean)/std``) for ``r`` from 1e-300 up and
        ``k`` up to 64; for fractional ``-1 < k <= 64`` in the standard variable
        (:meth:`_standard_moment`), for other orders by the quadrature in ``r``."""
        import numpy as np

        if self._degenerate:
            return np.where(r >= self._mu, radius_power(self._mu, k), 0.0)
        if not _is_integer_order(k):
            if not self._is_standard_order(k):
                return super()._partial_moment(k, r)
            r = np.asarray(r, dtype=float)
            return np.reshape([self._standard_moment(k, float(x)) for x in r.flat], r.shape)
        r = np.asarray(r, dtype=float)
        cur, bound = self._moment_recurrence(int(k), r)
        if k >= 1:
            m = self._mu / self._sigma
            # where s^k f(s) peaks, in s/std: the root of t² - m t - k = 0
            peak = m if m > 1e150 else 0.5 * m + math.sqrt(0.25 * m * m + k)
            with np.errstate(invalid="ignore"):
                rising = (bound > _RECURRENCE_TOLERANCE) & (self._delta(r) < peak)
            if rising.any():
                cur[rising] = self._rising_moment(int(k), r[rising])
        return cur

    def _moment_recurrence(self, k: int, r):
        """The recurrence of :meth:`_partial_moment` for ``P_k(r)``, and a bound [1] on its
        relative rounding error (the cdf it starts from taken as 4 ulps off: its ``z² eps``
        is shared by every method)."""
        import numpy as np

        # sigma² f = sigma (sigma f): the density in z, sigma f <= 0.8, never overflows (f
        # itself does for std = 1e-320, and sigma² = 0 then: 0 * inf = NaN)
        g_r = self._standard_density(r)
        g_0 = float(self._standard_density(np.asarray(0.0)))
        mu, sigma = self._mu, self._sigma
        var = sigma * sigma
        prev = np.zeros(r.shape)
        cur = self._cdf(r)
        err_prev, err = np.zeros(r.shape), np.full(r.shape, 4.0)  # in units of eps
        with np.errstate(over="ignore", invalid="ignore"):
            # Where the density has underflowed to 0, r^j f(r) is 0 even if r^j overflows
            # (r near the largest float), not inf * 0 = NaN.
            tails = [np.where(g_r == 0.0, 0.0, r ** j * g_r) for j in range(k)]
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            for j in range(k):
                edge = g_0 if j == 0 else 0.0
                first, second = mu * cur, var * (j * prev)
                nxt = first + second + sigma * (edge - tails[j])
                # each term's own error and rounding, and the additions (f(0) - f(r) near
                # r = 0 is itself a cancellation: the two are counted apart; a cancelled
                # P_j may have come out negative)
                size = np.abs(first) * (err + 3.0) + np.abs(second) * (err_prev + 4.0) \
                    + (6.0 * sigma) * (edge + tails[j])
                err_prev, err = err, size / np.abs(nxt)
                prev, cur = cur, nxt
        return cur, err * (0.5 * sys.float_info.epsilon)

    def _rising_moment(self, k: int, r):
        """``∫_0^r s^k f(s) ds`` [m^k] for integer ``k >= 1`` where ``s^k f(s)`` rises up to
        ``r`` (``r/std`` below its peak), without cancellation: with ``s = r (1 - y)``,

        .. math::

            r^{k+1} f(r) \\int_0^1 (1 - y)^k \\exp(-A y - B y^2)\\,dy, \\qquad
            A = -z\\,d, \\quad B = d^2/2,

        ``d = r/std``, ``z = (r - mean)/std``: a positive, decreasing integrand (``A + k >=
        0`` below the peak), below ``exp(-(A + k) y - B y²)``. That bound falls by the drops
        of :data:`_RISING_PIECES` at the ends of the pieces, each integrated by Gauss–Legendre
        (only where it begins before ``y = 1``: near ``r = 0``, where the integrand is nearly
        ``(1 - y)^k``, the first piece alone); ``r^{k+1}`` and ``f(r)`` are multiplied
        without an intermediate under- or overflow (:func:`_power_exp_array`, ``r`` =
        1e-300)."""
        import numpy as np

        r = np.asarray(r, dtype=float)
        out = np.zeros(r.shape)
        z, d = self._z(r), self._delta(r)
        with np.errstate(over="ignore", invalid="ignore"):
            slope = -z * d  # A
            keep = np.isfinite(slope) & (self._standard_density(r) > 0.0)
        if not keep.any():
            return out
        z, d, slope = z[keep], d[keep], slope[keep]
        rate = np.maximum(slope + k, 0.0)
        integral = np.zeros(z.shape)
        start = np.zeros(z.shape)  # y where the piece begins
        for drop, n in _RISING_PIECES:
            # the piece's end y(u): the root of rate y + (d y)²/2 = u, without overflow
            end = np.minimum(2.0 * drop / (rate + np.hypot(rate, math.sqrt(2.0 * drop) * d)),
                             1.0)
            width = end - start
            live = np.flatnonzero(width > 0.0)  # (none once the pieces are past y = 1)
            if live.size == 0:
                break
            nodes, weights = _gauss_legendre(n)
            y = start[live, None] + width[live, None] * nodes
            with np.errstate(divide="ignore", over="ignore", under="ignore"):
                dy = d[live, None] * y
                values = np.exp(k * np.log1p(-y) - slope[live, None] * y - 0.5 * dy * dy)
            integral[live] += width[live] * (values @ weights)
            start = end
        with np.errstate(divide="ignore"):
            log_rest = (np.log(integral) - 0.5 * z * z - self._log_mass - math.log(_SQRT_2PI)
                        - math.log(self._sigma))
        out[keep] = _power_exp_array(r[keep], k + 1.0, log_rest)
        return out

    def _upper_partial_moment(self, k, r):
        """``∫_r^inf s^k f(s) ds``: for integer ``k`` by the recurrence ``U_{j+1} = mu U_j +
        sigma² (j U_{j-1} + r^j f(r))`` from ``U_0 = S(r)``, every term positive for ``r >=
        0`` (no cancellation: within ``k`` ulps or so); otherwise ``E[R^k]`` minus the
        partial moment."""
        import numpy as np

        if self._degenerate:
            return np.where(r < self._mu, radius_power(self._mu, k), 0.0)
        if not _is_integer_order(k):
            return super()._upper_partial_moment(k, r)
        r = np.asarray(r, dtype=float)
        g_r = self._standard_density(r)  # sigma f, as in _moment_recurrence
        mu, sigma = self._mu, self._sigma
        var = sigma * sigma
        prev, cur = np.zeros(r.shape), self._sf(r)
        for j in range(int(k)):
            with np.errstate(over="ignore", invalid="ignore"):
                tail = np.where(g_r == 0.0, 0.0, r ** j * g_r)
            prev, cur = cur, mu * cur + var * (j * prev) + sigma * tail
        return cur

    def _unit_twin(self):
        """This normal in units of ``max(mean, std)`` (mean and std at most 1), and that
        unit [m]: its weighted cdf and sf keep partial moments of order 3 of micrometre radii
        (1e-15 m³ and below, subnormal from a share of 1e-293 on) away from the subnormals."""
        cache = self._moment_cache()
        if "unit_twin" not in cache:
            scale, twin = max(self._mu, self._sigma), self
            if scale != 1.0:
                try:
                    twin = NormalDistribution(mean=self._mu / scale, std=self._sigma / scale)
                except ParameterError:  # mean/std below the floats (1e-200 over 1e200)
                    scale = 1.0
            cache["unit_twin"] = (twin, scale)
        return cache["unit_twin"]

    def _weighted_cdf(self, k, r):
        twin, scale = self._unit_twin()
        if twin is self or self._degenerate:
            return super()._weighted_cdf(k, r)
        return twin._partial_moment(k, r / scale) / twin.moment(k)

    def _weighted_sf(self, k, r):
        twin, scale = self._unit_twin()
        if twin is self or self._degenerate:
            return super()._weighted_sf(k, r)
        return twin._upper_partial_moment(k, r / scale) / twin.moment(k)

    def _positive_at_zero(self) -> bool:
        # The truncated normal's density at 0 is positive, however far below it lies (it
        # underflows beyond mean/std ~ 38).
        return not self._degenerate

    def _moment(self, k: float) -> float:
        if self._degenerate:
            return radius_power(self._mu, k)
        if not _is_integer_order(k):
            if self._is_standard_order(k):
                return self._standard_moment(k, math.inf)
            return super()._moment(k)
        import numpy as np

        g_0 = float(self._standard_density(np.asarray(0.0)))  # sigma f(0), as above
        mu, sigma = self._mu, self._sigma
        var = sigma * sigma
        prev, cur = 0.0, 1.0
        for j in range(int(k)):
            nxt = mu * cur + var * (j * prev) + (sigma * g_0 if j == 0 else 0.0)
            prev, cur = cur, nxt
        return cur

    def _is_standard_order(self, k: float) -> bool:
        """Whether ``E[R^k]`` is integrated in the standard variable: a convergent order
        ``-1 < k <= 64`` (a larger order's integrand peaks far out, where the recurrence or
        quadrature in ``r`` take over), of a normal of any width."""
        return -1.0 < k <= 64.0

    def _peak(self, k: float) -> float:
        """``z*``: where ``(1 + c z)^k phi(z)`` peaks, ``c = std/mean``, the root near 0 of
        ``c z² + z - k c = 0`` (written without cancellation, and without ``c²`` for a wide
        normal); for ``k < 0``, where ``1 + c z`` is singular at ``z = -1/c``, the local
        maximum beside it, or 0 where there is none (``4 |k| c² >= 1``)."""
        c = self._sigma / self._mu
        if c <= 1.0:
            disc = 1.0 + 4.0 * k * c * c
            return 2.0 * k * c / (1.0 + math.sqrt(disc)) if disc > 0.0 else 0.0
        m = self._mu / self._sigma
        disc = m * m + 4.0 * k
        return 2.0 * k / (m + math.sqrt(disc)) if disc > 0.0 else 0.0

    def _standard_moment(self, k: float, r: float) -> float:
        """``∫_0^r s^k f(s) ds`` [m^k] for ``-1 < k <= 64``, integrated in
        ``z = (s - mu)/sigma``:

        .. math::

            \\mu^k \\int_L^U (1 + c z)^k \\varphi(z)\\,dz \\,/\\, \\Phi(\\mu/\\sigma),
            \\qquad c = \\sigma/\\mu,

        over ``top ± 38`` around the integrand's largest value at ``top = min(z*, U)`` (the
        rest lies below 1e-314 of it), ``U`` the window's end or ``(r - mu)/sigma``, ``L``
        no lower than ``-1/c`` (``s = 0``). In ``r`` the density of ``std = 1e-9 mean`` is
        resolved only to ``ulp(mean)/std`` (2e-7), which gave ``E[R^0.5] = 1 + 1.5e-9`` for
        N(1, 1e-18); and the quadrature in ``r`` of a wide normal's high order missed the
        peak of ``s^k f(s)``, beyond the last quantile it splits at (``E[R^63.5]`` of
        N(15 um, (15 um)²) was 0.41 low, and 15-40 ms to compute). Where ``|k| c <= 0.1``,
        ``U >= 0`` and ``L > -1/c`` the integrand is split as ``(1 + k c z + h(z)) phi(z)``,
        the first two integrated exactly, so that the departure from ``mu^k``
        (``k (k - 1) c²/2``: ``-1.25e-19`` for ``k = 0.5``, ``c = 1e-9``) keeps its sign;
        elsewhere it is integrated scaled by its largest value, next to ``s = 0`` with the
        weight ``(z + 1/c)^k`` integrated exactly (:meth:`_log_edge_integral`). Against
        mpmath the whole moment is within 1e-14 for ``1e-12 <= c <= 10`` and ``k`` up to 64,
        a partial moment within ``3e-14 + z² eps`` (``z = (r - mu)/sigma``, whose rounding
        that is: 2e-13 at ``z = -36``).
        """
        import numpy as np
        from scipy import integrate, special

        if r <= 0.0:
            return 0.0
        mu, sigma = self._mu, self._sigma
        c, m = sigma / mu, mu / sigma
        if m < _HALF_NORMAL:
            # the half-normal's E[R^k] = sigma^k 2^(k/2) Gamma((k+1)/2)/sqrt(pi), and its
            # share below r the regularised incomplete gamma function
            log_whole = 0.5 * k * _LN2 + math.lgamma(0.5 * (k + 1.0)) - 0.5 * math.log(math.pi)
            share = 1.0 if r == math.inf else float(
                special.gammainc(0.5 * (k + 1.0), 0.5 * (r / sigma) ** 2))
            return _power_exp(sigma, k, log_whole) * share if share > 0.0 else 0.0
        z_r = math.inf if r == math.inf else float(self._z(r))
        if m == math.inf or z_r == -math.inf:
            # mean/std or (r - mean)/std beyond the floats: 1 + c z = 1 to every digit on the
            # window (c below 1e-308), so the moment is mean^k times the probability (0 here
            # for z = -inf)
            return radius_power(mu, k) * float(self._cdf(np.asarray([r]))[0])
        peak = self._peak(k)
        top = min(peak, z_r)
        edge = top - _WINDOW <= -m  # the window reaches s = 0
        z_lo = -m if edge else top - _WINDOW
        z_hi = min(peak + _WINDOW, z_r)
        steps = (-8.0, -3.0, 0.0, 3.0, 8.0)
        if top < peak:  # the window ends below the peak, where the integrand is steep
            steps += tuple(top - peak - d for d in (1e-3, 1e-2, 0.1, 1.0))
        # top - (-1/c) = top + m, without the cancellation where top = z_r lies near s = 0
        reach = r / sigma if top == z_r else top + m
        # no cut within a std of s = 0 (nor a tenth of reach): the edge's weight (z + m)^k is
        # steep there, and singular for k < 0 (1e17 at z = 0 for m = 1e-19, k = -0.9)
        near = -m + max(0.1 * reach, 1.0) if edge else z_lo
        cuts = sorted({z_lo, z_hi, *(peak + d for d in steps if near < peak + d < z_hi)})
        pieces = list(zip(cuts[:-1], cuts[1:]))
        mass = math.exp(self._log_mass)
        if abs(k) * c <= 0.1 and z_hi >= 0.0 and not edge:
            def h(z: float) -> float:  # (1 + c z)^k - 1 - k c z, times exp(-z²/2)
                return (math.expm1(k * math.log1p(c * z)) - k * c * z) * math.exp(-0.5 * z * z)

            # |J| below 1e-17 is below an ulp of the rest (>= 0.46): no further refining
            rest = math.fsum(integrate.quad(h, a, b, limit=200, epsabs=1e-17, epsrel=1e-13)[0]
                             for a, b in pieces) / _SQRT_2PI
            ends = float(special.ndtr(z_hi) - special.ndtr(z_lo))
            linear = k * c * (math.exp(-0.5 * z_lo * z_lo)
                              - math.exp(-0.5 * z_hi * z_hi)) / _SQRT_2PI
            return radius_power(mu, k) * ((ends + linear + rest) / mass)
        # the integrand's largest value on [z_lo, z_hi] (for k < 0 beside the singularity),
        # with 1 + c top = reach/m: ln(r/mu) where top = z_r lies near s = 0
        if reach >= 0.5 * m:
            base = math.log1p(c * top)
        else:
            base = _log_ratio(r, mu) if top == z_r else math.log(reach / m)
        g_top = k * base - 0.5 * top * top
        if g_top == -math.inf:  # exp(-top²/2) below every float (top = -5e159): no moment
            return 0.0

        def scaled(z: float) -> float:
            return math.exp(k * math.log1p(c * z) - 0.5 * z * z - g_top)

        log_edge = -math.inf
        if edge:
            # (no piece where r is too small to move z off -m: [-m, z_r] all the same)
            b = pieces.pop(0)[1] if pieces else z_r
            width = r / sigma if b == z_r else b + m
            log_width = _log_ratio(r, sigma) if b == z_r else math.log(width)
            log_reach = _log_ratio(r, sigma) if top == z_r else math.log(reach)
            log_edge = self._log_edge_integral(k, width, log_width, log_reach, top)
        if pieces:
            parts = [integrate.quad(scaled, a, b, limit=200, epsabs=0.0, epsrel=1e-13)[0]
                     for a, b in pieces]
            total = math.fsum([*parts, math.exp(log_edge)])
            if total <= 0.0:
                return 0.0
            log_total = math.log(total)
        else:  # the edge alone, kept in logs: r/std and its integral may be subnormal
            log_total = log_edge
        # mu^k apart (k ln mu would carry its rounding, 1e-13 for 15 um and k = 63.5, into
        # the result), and applied last where it under- or overflows alone
        # (the small terms summed first: g_top, 250 for c = 10, is rounded in once)
        return _power_exp(mu, k, g_top + (log_total - math.log(_SQRT_2PI) - self._log_mass))

    def _log_edge_integral(self, k: float, width: float, log_width: float, log_reach: float,
                           top: float) -> float:
        """``ln ∫_{-m}^{-m+w} (1 + c z)^k exp(-z²/2 - g_top) dz`` next to ``s = 0``
        (``z = -m``, ``m = mean/std``, ``w`` = ``width``), where ``g_top = k ln(1 + c top) -
        top²/2``. With ``z = -m + w x`` the integral is

        .. math::

            w \\rho^k \\int_0^1 x^k \\exp\\left(\\frac{(top - z)(top + z)}{2}\\right) dx,
            \\qquad \\rho = \\frac{w}{top + m},

        whose weight ``x^k`` (singular for ``k < 0``, not smooth for fractional ``k > 0``)
        QUADPACK's QAWS integrates exactly; ``log_width`` and ``log_reach`` are ``ln w`` and
        ``ln(top + m)``, taken apart where ``w`` is subnormal (``r = 5e-324``)."""
        from scipy import integrate

        start = -self._mu / self._sigma

        def smooth(x: float) -> float:
            z = start + width * x
            return math.exp(0.5 * (top - z) * (top + z))

        integral = integrate.quad(smooth, 0.0, 1.0, weight="alg", wvar=(k, 0.0), limit=200,
                                  epsabs=0.0, epsrel=1e-13)[0]
        if integral <= 0.0:  # (underflowed: none of the moment lies there)
            return -math.inf
        return log_width + k * (log_width - log_reach) + math.log(integral)

    @property
    def variance(self) -> float:
        """``sigma² (1 + a lambda - lambda²)``, ``lambda = phi(a)/Phi(-a)``: the truncated
        variance without the cancellation of ``E[R²] - E[R]²`` when ``std << mean``."""
        if self._degenerate:
            return 0.0
        a = self._a
        if a < -38.0:  # phi(a) < 1e-313: the truncation changes no digit (and a may be -inf)
            return self._sigma ** 2
        lam = math.exp(-0.5 * a * a - self._log_mass) / _SQRT_2PI
        return self._sigma ** 2 * max(1.0 + a * lam - lam * lam, 0.0)

    def _central_radius(self) -> float:
        return self._mu + self._sigma

    def _volume_weighted(self):
        if self._degenerate:
            return WeightedView(self, 3.0, equivalent=EqualDistribution(radius=self._mu))
        return WeightedView(self, 3.0)


class LognormalDistribution(SizeDistribution):
    """Log-normal radii: ``ln r`` is normal with mean ``t̄`` and standard deviation ``σ_t``.

    The density is the thesis' (5.12), which integrates to one (unlike Konakawa's (5.15),
    which lacks the ``1/r``):

    .. math::

        f(r) = \\frac{1}{\\sqrt{2\\pi}\\,\\sigma_t\\, r}
               \\exp\\left(-\\frac{(\\ln r - \\bar t)^2}{2\\sigma_t^2}\\right), \\qquad r > 0.

    Give exactly one pair: ``mean`` and ``std`` of the radius ``r`` (the thesis' Figure 5.11
    and Figure 5.18 parametrisation), or ``log_mean`` and ``log_std`` of ``ln r`` (what
    Appendix 1's flag 3 reads in as "mean radius and standard deviation"). They are related by

    .. math::

        \\sigma_t^2 = \\ln\\left(1 + \\frac{\\sigma_r^2}{\\bar r^2}\\right), \\qquad
        \\bar t = \\ln \\bar r - \\frac{\\sigma_t^2}{2} .

    Parameters
    ----------
    mean : float [m], optional
        Mean radius ``E[R]`` (5.13).
    std : float [m], optional
        Standard deviation of the radius (5.14), ``>= 0``.
    log_mean : float [1], optional
        Mean of ``ln(r / 1 m)`` (radius in metres: ``ln(15e-6) = -11.1``).
    log_std : float [1], optional
        Standard deviation of ``ln r``, ``>= 0`` (1 gives a size ratio above 100 between the
        0.1 % and 99.9 % quantiles).

    Raises
    ------
    ParameterError
        If not exactly one pair is given, or if ``E[R^2] = exp(2 (t̄ + σ_t²))`` overflows
        the floats (``log_mean + log_std² > 354.89``, or ``mean² + std² > 1.8e308 m²``):
        the mean, standard deviation and sampled radii are then finite.

    Examples
    --------
    >>> from solderpaste.distributions.parametric import LognormalDistribution
    >>> d = LognormalDistribution(mean=1.0, std=0.25)
    >>> round(d.mean, 12), round(d.std, 12)
    (1.0, 0.25)
    """

    name: ClassVar[str] = "lognormal"
    summary: ClassVar[str] = "Log-normal radii, density (5.12), by mean/std of r or of ln r"
    references: ClassVar[tuple[str, ...]] = (
        "Thesis 5.3.1, (5.11)-(5.16), Figure 5.11; Appendix 1, flag 3",)
    shadowed_parameters: ClassVar[tuple[str, ...]] = ("mean", "std")  # the properties
    parameters: ClassVar[tuple[Parameter, ...]] = (
        Parameter("mean", None, "m", "mean radius E[R]", low=0.0, low_inclusive=False,
                  optional=True),
        Parameter("std", None, "m", "standard deviation of the radius", low=0.0,
                  optional=True),
        Parameter("log_mean", None, "1", "mean of ln(r / 1 m)", optional=True),
        Parameter("log_std", None, "1", "standard deviation of ln r", low=0.0, optional=True),
    )

    def _check_parameters(self) -> None:
        linear = (self._params["mean"] is not None, self._params["std"] is not None)
        log = (self._params["log_mean"] is not None, self._params["log_std"] is not None)
        if all(linear) and not any(log):
            mean, std = self._params["mean"], self._params["std"]
            ratio = std / mean
            if ratio < 1e150:
                sigma2 = math.log1p(ratio * ratio)
            else:  # (std/mean)^2 would overflow: ln(1 + x^2) = 2 ln x + ln(1 + 1/x^2)
                log_ratio = math.log(std) - math.log(mean)
                sigma2 = 2.0 * log_ratio + math.log1p(math.exp(-2.0 * log_ratio))
            mu = math.log(mean) - 0.5 * sigma2
        elif all(log) and not any(linear):
            sigma2 = self._params["log_std"] * self._params["log_std"]  # inf, not an error
            mu = self._params["log_mean"]
        else:
            given = [n for n in ("mean", "std", "log_mean", "log_std")
                     if self._params[n] is not None]
            raise ParameterError(
                f"{self._owner()}: give exactly one pair of parameters: mean and std (of the "
                "radius r, in m) or log_mean and log_std (of ln r); given: "
                + (", ".join(given) if given else "none") + ".")
        # E[R^2] = exp(2 (t̄ + σ_t²)) must be a float: the mean, std and sampled radii then are.
        if not 2.0 * (mu + sigma2) <= _LOG_FLOAT_MAX:
            if all(linear):
                raise ParameterError(
                    f"{self._owner()}: parameters mean = {self._params['mean']!r} m and std = "
                    f"{self._params['std']!r} m are not allowed: E[R^2] = mean² + std² "
                    f"overflows the floats; it must stay below {sys.float_info.max:.4g} m² "
                    "(mean and std below about 1.3e154 m). Give the radii in metres, e.g. "
                    "mean = '15 um', std = '2 um'.")
            raise ParameterError(
                f"{self._owner()}: parameters log_mean = {self._params['log_mean']!r} and "
                f"log_std = {self._params['log_std']!r} are not allowed: E[R^2] = exp(2 "
                f"(log_mean + log_std²)) = exp({2.0 * (mu + sigma2):.6g}) overflows the floats; "
                f"log_mean + log_std² must be at most {0.5 * _LOG_FLOAT_MAX:.6g} (log_mean is "
                "the mean of ln(r / 1 m): ln(15e-6) = -11.1 for a 15 µm radius).")
        object.__setattr__(self, "_mu", mu)
        object.__setattr__(self, "_sigma", math.sqrt(sigma2))

    @property
    def log_location(self) -> float:
        """``t̄``, the mean of ``ln(r / 1 m)`` [1]."""
        return self._mu

    @property
    def log_scale(self) -> float:
        """``σ_t``, the standard deviation of ``ln r`` [1]."""
        return self._sigma

    @property
    def _degenerate(self) -> bool:
        return self._sigma == 0.0

    def _support(self):
        if self._degenerate:
            r = math.exp(self._mu)
            return r, r
        return 0.0, math.inf

    def _t(self, r):
        import numpy as np

        with np.errstate(divide="ignore"):
            return (np.log(r) - self._mu) / self._sigma

    def _pdf(self, r):
        import numpy as np

        if self._degenerate:
            return np.where(r == math.exp(self._mu), np.inf, 0.0)
        t = self._t(r)
        with np.errstate(divide="ignore", invalid="ignore"):
            top = np.exp(-0.5 * t * t)
            out = top / (_SQRT_2PI * self._sigma * r)
        # far in the tails both may underflow: the density is 0 there, not 0/0
        return np.where((r > 0.0) & (top > 0.0), out, 0.0)

    def _cdf(self, r):
        import numpy as np
        from scipy import special

        if self._degenerate:
            return np.zeros(np.shape(r))
        return special.ndtr(self._t(r))

    def _sf(self, r):
        import numpy as np
        from scipy import special

        if self._degenerate:
            return np.ones(np.shape(r))
        return special.ndtr(-self._t(r))

    def _ppf(self, q):
        import numpy as np
        from scipy import special

        if self._degenerate:  # the atom itself (numpy's exp of mu may differ by an ulp)
            return np.full(np.shape(q), math.exp(self._mu))
        return np.exp(self._mu + self._sigma * special.ndtri(q))

    def _isf(self, p):
        import numpy as np
        from scipy import special

        if self._degenerate:
            return np.full(np.shape(p), math.exp(self._mu))
        return np.exp(self._mu - self._sigma * special.ndtri(p))

    def _atoms(self):
        import numpy as np

        if self._degenerate:
            return np.array([math.exp(self._mu)]), np.array([1.0])
        return super()._atoms()

    def _has_density(self) -> bool:
        return not self._degenerate

    def _log_moment(self, k: float) -> float:
        # k (t̄ + k σ_t²/2), not k t̄ + k² σ_t²/2: -inf + inf = NaN for k near 1.8e308.
        return k * (self._mu + 0.5 * k * self._sigma ** 2)

    def _moment(self, k: float) -> float:
        import numpy as np

        with np.errstate(over="ignore"):
            return float(np.exp(self._log_moment(k)))  # inf past 1e308 (math.exp raises)

    def _partial_moment(self, k, r):
        """``E[R^k] Phi((ln r - t̄ - k σ_t²)/σ_t)``: the log-normal's partial moments."""
        import numpy as np
        from scipy import special

        if self._degenerate:
            return np.where(r >= math.exp(self._mu), self._moment(k), 0.0)
        with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
            t = (np.log(r) - self._mu - k * self._sigma ** 2) / self._sigma
            share = special.ndtr(t)
            whole = np.exp(self._log_moment(k))  # inf past 1e308
            # none of the distribution below r is none of its moment, even where E[R^k]
            # overflows (inf * 0 would be nan)
            return np.where(share > 0.0, whole * share, 0.0)

    @property
    def variance(self) -> float:
        """``E[R]² (exp(σ_t²) - 1)`` with ``expm1``: accurate for narrow powders."""
        return self._moment(1.0) ** 2 * math.expm1(self._sigma ** 2)

    def _central_radius(self) -> float:
        return math.exp(self._mu)

    def _volume_weighted(self):
        # r^3 f(r) is again log-normal, with t̄ shifted by 3 σ_t² (the Hatch–Choate relation).
        log_mean = self._mu + 3.0 * self._sigma ** 2
        if 2.0 * (log_mean + self._sigma ** 2) > _LOG_FLOAT_MAX:
            # that log-normal's E[R^2] = E[R^5]/E[R^3] overflows, which its constructor
            # refuses: the generic view (with E[R^3] checked, and an infinite variance)
            return WeightedView(self, 3.0)
        equivalent = LognormalDistribution(log_mean=log_mean, log_std=self._sigma)
        return WeightedView(self, 3.0, equivalent=equivalent)
