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
from typing import ClassVar

from solderpaste.core.distribution import SizeDistribution, WeightedView, radius_power
from solderpaste.core.errors import ParameterError
from solderpaste.core.parameters import Parameter

__all__ = ["EqualDistribution", "NormalDistribution", "LognormalDistribution"]

_SQRT_2PI = math.sqrt(2.0 * math.pi)


def _is_integer_order(k: float) -> bool:
    return float(k).is_integer() and 0 <= k <= 64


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
    down to upper-tail probabilities of 1e-300. ``std = 0`` is the ``equal`` distribution.

    Parameters
    ----------
    mean : float [m]
        Mean radius of the untruncated parent, ``mu`` (default 1, Figure 5.10).
    std : float [m]
        Standard deviation of the untruncated parent, ``sigma >= 0`` (default 0.2,
        Figure 5.10). The truncated distribution's own :attr:`mean` and :attr:`std` differ
        from these by the truncation (negligibly for ``std < mean / 4``).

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
    parameters: ClassVar[tuple[Parameter, ...]] = (
        Parameter("mean", 1.0, "m", "mean radius of the untruncated normal parent", low=0.0,
                  low_inclusive=False),
        Parameter("std", 0.2, "m", "standard deviation of the untruncated normal parent",
                  low=0.0),
    )

    def _check_parameters(self) -> None:
        # The parameters are read through _mu and _sigma: ``mean`` and ``std`` are the
        # interface's properties (the truncated distribution's own mean and std).
        object.__setattr__(self, "_mu", self._params["mean"])
        object.__setattr__(self, "_sigma", self._params["std"])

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
        return np.exp(-0.5 * z * z - self._log_mass) / (self._sigma * _SQRT_2PI)

    def _cdf(self, r):
        import numpy as np
        from scipy import special

        if self._degenerate:
            return np.zeros(np.shape(r))
        z = self._z(r)
        log_mass = self._log_mass
        with np.errstate(divide="ignore", invalid="ignore"):
            # Lower half: (Phi(z) - Phi(a)) / Z without cancellation in the far lower tail.
            lower = np.exp(special.log_ndtr(z) - log_mass) * -np.expm1(
                special.log_ndtr(self._a) - special.log_ndtr(z))
        upper = 1.0 - special.ndtr(-z) / math.exp(log_mass)
        return np.where(z <= 0.0, lower, upper)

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
        mass = math.exp(self._log_mass)
        low_part = special.ndtri(special.ndtr(self._a) + q * mass)
        with np.errstate(divide="ignore"):
            upper = -special.ndtri_exp(np.log1p(-q) + self._log_mass)
        z = np.where(q <= 0.5, low_part, upper)
        return np.maximum(self._mu + self._sigma * z, 0.0)

    def _isf(self, p):
        import numpy as np
        from scipy import special

        if self._degenerate:
            return np.full(np.shape(p), self._mu)
        z = -special.ndtri_exp(np.log(p) + self._log_mass)
        r = self._mu + self._sigma * z
        return np.where(p < 0.5, r, self._ppf(1.0 - p))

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
        """``∫_0^r s^k f(s) ds`` by the recurrence that integration by parts gives for the
        Gaussian, ``P_{j+1} = mu P_j + sigma² (j P_{j-1} - r^j f(r) + 0^j f(0))``, started
        from ``P_0 = F(r)`` (every term positive for ``r >> 0``: no cancellation)."""
        import numpy as np

        if self._degenerate:
            return np.where(r >= self._mu, radius_power(self._mu, k), 0.0)
        if not _is_integer_order(k):
            return super()._partial_moment(k, r)
        r = np.asarray(r, dtype=float)
        f_r = self._pdf(r)
        f_0 = float(self._pdf(np.asarray(0.0)))
        mu, var = self._mu, self._sigma ** 2
        prev = np.zeros(r.shape)
        cur = self._cdf(r)
        with np.errstate(over="ignore", invalid="ignore"):
            # Where the density has underflowed to 0, r^j f(r) is 0 even if r^j overflows
            # (r near the largest float), not inf * 0 = NaN.
            tails = [np.where(f_r == 0.0, 0.0, r ** j * f_r) for j in range(int(k))]
        for j in range(int(k)):
            boundary = (f_0 if j == 0 else 0.0) - tails[j]
            nxt = mu * cur + var * (j * prev + boundary)
            prev, cur = cur, nxt
        return cur

    def _positive_at_zero(self) -> bool:
        # The truncated normal's density at 0 is positive, however far below it lies (it
        # underflows beyond mean/std ~ 38).
        return not self._degenerate

    def _moment(self, k: float) -> float:
        if self._degenerate:
            return radius_power(self._mu, k)
        if not _is_integer_order(k):
            return super()._moment(k)
        import numpy as np

        f_0 = float(self._pdf(np.asarray(0.0)))
        mu, var = self._mu, self._sigma ** 2
        prev, cur = 0.0, 1.0
        for j in range(int(k)):
            nxt = mu * cur + var * (j * prev + (f_0 if j == 0 else 0.0))
            prev, cur = cur, nxt
        return cur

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
            sigma2 = self._params["log_std"] ** 2
            mu = self._params["log_mean"]
        else:
            given = [n for n in ("mean", "std", "log_mean", "log_std")
                     if self._params[n] is not None]
            raise ParameterError(
                f"{self._owner()}: give exactly one pair of parameters: mean and std (of the "
                "radius r, in m) or log_mean and log_std (of ln r); given: "
                + (", ".join(given) if given else "none") + ".")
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
        equivalent = LognormalDistribution(log_mean=self._mu + 3.0 * self._sigma ** 2,
                                           log_std=self._sigma)
        return WeightedView(self, 3.0, equivalent=equivalent)
