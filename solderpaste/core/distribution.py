"""The ``SizeDistribution`` interface: the distribution of particle radii in a powder.

Every size in this interface is a **radius** in metres [m] (SI), because the packing works with
radii; powder practice (sieves, laser diffraction, J-STD-005, the Morris rule) speaks of
**diameters**, and every method that takes or returns a diameter says so in its name or by a
``size="diameter"`` keyword.

As in ``scipy.stats``, the public methods on the base class validate and broadcast their
inputs, wrap xarray objects and handle the edges of the support; a distribution implements
only small kernels that receive plain float arrays already inside its support:

==========================  ==========================================================  =========
kernel                      what                                                        required
==========================  ==========================================================  =========
``_support()``              ``(low, high)`` [m], ``high`` may be ``inf``                yes
``_pdf(r)``                 density [1/m] for ``low <= r <= high`` (``inf`` at atoms)   yes
``_cdf(r)``                 ``P(R <= r)`` for ``low <= r < high``                       yes
``_sf(r)``                  ``P(R > r)``; default ``1 - _cdf``                          no
``_ppf(q)``                 quantile for ``0 < q < 1``; default: bracketed bisection    no
``_isf(p)``                 quantile ``ppf(1 - p)`` accurate for tiny ``p``             no
``_partial_moment``         ``∫_0^r s^k f(s) ds`` [m^k]; default: quadrature            no
``_upper_partial_moment``   ``∫_r^high s^k f(s) ds`` [m^k]; default E[R^k] minus it     no
``_weighted_cdf``, ``_sf``  cdf, sf of the ``r^k``-weighted view; default over E[R^k]   no
``_moment(k)``              ``E[R^k]`` [m^k]; default ``_partial_moment(k, high)``      no
``_atoms()``                point masses ``(radii, probabilities)``; default none       no
``_sample(n, rng)``         ``n`` radii; default ``ppf(rng.random(n))``                  no
``_volume_weighted``        the volume-weighted view; default a generic reweighting     no
==========================  ==========================================================  =========

The kernels are never given NaN; a NaN they return (a density, a probability, a quantile)
is refused with a :class:`~solderpaste.core.errors.PluginError` naming the distribution and
the kernel (a bisection comparing with NaN would end at a bound of the support).

A distribution with point masses (``equal``, ``bimodal``) has a density that is a sum of Dirac
deltas: :meth:`SizeDistribution.pdf` is ``inf`` on an atom and 0 elsewhere, and
:meth:`SizeDistribution.atoms` gives the atoms and their probabilities.

The number-weighted distribution (what :meth:`SizeDistribution.pdf` describes: the probability
that a *particle* picked at random has radius ``r``) and the volume-weighted one (the fraction
of the powder's *volume*, i.e. mass for one alloy, in particles of radius ``r``: what sieve
analysis and laser diffraction report) are related by

.. math:: f_V(r) = \\frac{r^3 f(r)}{E[R^3]} .

References
----------
.. [1] X. Yang (thesis), section 5.3.1, equations (5.8)–(5.16), Figures 5.9–5.11.
.. [2] IPC J-STD-005, Requirements for Soldering Pastes (powder types by particle size).
.. [3] J. R. Morris and T. Wojcik, thesis section 2.1.1: the largest particle diameter at most
   half the stencil thickness.
"""

from __future__ import annotations

import math
import numbers
import sys
from typing import TYPE_CHECKING, Any, ClassVar

from solderpaste.core.errors import ParameterError, PluginError
from solderpaste.core.model import Model
from solderpaste.core.parameters import as_integer, broadcast_together, real_array

if TYPE_CHECKING:  # pragma: no cover
    import numpy as np

    from solderpaste.core.powder import MorrisRule, PowderType

__all__ = ["SizeDistribution", "WeightedView", "SIZE_MEASURES", "WEIGHTINGS"]

#: How a size is measured: the radius (what the packing uses) or the diameter (powder practice).
SIZE_MEASURES = ("radius", "diameter")
#: What a fraction counts: particles (number) or their volume (= mass for one alloy).
WEIGHTINGS = ("number", "volume")

#: The default upper tail probability for :meth:`SizeDistribution.max_radius`.
MAX_RADIUS_TAIL = 1e-12
#: The probability that any of ``n`` particles exceeds ``max_radius(n)``.
MAX_RADIUS_SAMPLE_TAIL = 1e-6


def radius_power(radius: float, k: float) -> float:
    """``radius ** k`` [m^k] for a radius ``>= 0``: ``inf`` where it overflows and 0 where it
    underflows (Python's float power raises OverflowError there, e.g. ``2e-5 ** -1e300``)."""
    import numpy as np

    with np.errstate(over="ignore", divide="ignore"):
        return float(np.float64(radius) ** k)


def _is_xarray(x: Any) -> bool:
    # An xarray object can only exist if xarray was imported: never import it ourselves here.
    xr = sys.modules.get("xarray")
    return xr is not None and isinstance(x, (xr.DataArray, xr.Dataset, xr.Variable))


def as_real(value: Any) -> float | None:
    """``value`` as a float if it is one real number, else None.

    Accepted: Python and NumPy numbers (``numbers.Real``: ``np.float32(0.99)``,
    ``np.int64(3)``), 0-d arrays and 0-d xarray objects of them. Refused (None): bools
    (``True`` is no number here), complex numbers, strings, arrays with more than one value.
    """
    import numpy as np

    if _is_xarray(value) and hasattr(value, "ndim") and hasattr(value, "values"):
        value = value.values
    if isinstance(value, np.ndarray):
        if value.ndim != 0 or value.dtype.kind not in "iuf":
            return None
        value = value[()]
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        return None
    return float(value)


def _choice(value: str, allowed: tuple[str, ...], name: str, owner: str) -> str:
    if not isinstance(value, str) or value not in allowed:
        raise ParameterError(f"{owner}: {name} = {value!r} is not allowed; it must be one of "
                             + ", ".join(repr(a) for a in allowed) + ".")
    return value


class SizeDistribution(Model):
    """Distribution of particle radii ``R`` [m] of a powder (registry kind ``distribution``).

    Public methods (all sizes are radii in metres unless a name or keyword says diameter):

    - :meth:`pdf` [1/m], :meth:`cdf` [1], :meth:`sf` [1], :meth:`ppf` [m], :meth:`isf` [m]
      -- vectorised over numpy arrays and xarray objects;
    - :meth:`sample` -- ``n`` radii from a :class:`numpy.random.Generator`;
    - :attr:`mean`, :attr:`std`, :attr:`variance`, :meth:`moment`, :meth:`partial_moment`,
      :attr:`support`, :meth:`max_radius`, :meth:`atoms`;
    - :meth:`number_weighted`, :meth:`volume_weighted` -- views;
    - :meth:`fraction_within`, :meth:`powder_type`, :meth:`morris_rule` -- powder practice.
    """

    kind: ClassVar[str] = "distribution"

    @property
    def weighted_by(self) -> str:
        """``"number"`` for a distribution of particles, ``"volume"`` for a volume-weighted
        view (what its pdf and cdf count)."""
        return "number"

    # -- kernels a distribution implements ---------------------------------------------------
    def _support(self) -> tuple[float, float]:
        """``(low, high)`` [m] with ``0 <= low <= high <= inf``."""
        raise NotImplementedError(self._missing_kernel(
            "_support(self)", "return (low, high), the smallest and largest radius [m], "
            "0 <= low <= high <= inf"))

    def _pdf(self, r):
        """Density [1/m] on a float array with ``low <= r <= high``."""
        raise NotImplementedError(self._missing_kernel(
            "_pdf(self, r)", "return the density [1/m] as a float array of r's shape, for "
            "radii r [m] given as a float array inside the support (inf on an atom)"))

    def _cdf(self, r):
        """``P(R <= r)`` on a float array with ``low <= r < high``."""
        raise NotImplementedError(self._missing_kernel(
            "_cdf(self, r)", "return P(R <= r) [1] as a float array of r's shape, for radii "
            "r [m] given as a float array with low <= r < high"))


    # -- kernels with safe defaults ----------------------------------------------------------
    def _sf(self, r):
        """``P(R > r)``; override where ``1 - cdf`` loses the upper tail."""
        return 1.0 - self._cdf(r)

    def _ppf(self, q):
        """Quantile for ``0 < q < 1``: the generalised inverse ``inf{r : F(r) >= q}``,
        found by bisection between the support's ends (exact to a few ulps): of the cdf for
        ``q <= 1/2``, of :meth:`_sf` for ``S(r) = 1 - q`` above (``1 - cdf`` would lose the
        upper tail's digits; ``1 - q`` is exact there)."""
        return self._invert_either(q)

    def _isf(self, p):
        """``ppf(1 - p)`` for ``0 < p < 1``, found from :meth:`_sf` so that tiny ``p`` keep
        their relative accuracy (from the cdf, ``F(r) = 1 - p``, for ``p > 1/2``)."""
        import numpy as np

        p = np.asarray(p, dtype=float)
        return self._invert_either(1.0 - p, lower_tail=p)

    def _invert_either(self, q, lower_tail=None):
        """The quantile of ``q`` by bisection of the cdf where ``q <= 1/2`` and of the sf
        (at ``1 - q``) above; ``lower_tail``, where given, is ``1 - q`` exactly (``isf``'s
        ``p``) and is inverted with the sf where ``q > 1/2``."""
        import numpy as np

        q = np.asarray(q, dtype=float)
        if type(self)._sf is SizeDistribution._sf:
            # 1 - _cdf: the same comparisons as the cdf's own (1 - F is exact for F >= 1/2)
            return (self._invert(q, upper=False) if lower_tail is None
                    else self._invert(lower_tail, upper=True))
        upper = q > 0.5
        if lower_tail is None:
            if not upper.any():
                return self._invert(q, upper=False)
            tail = 1.0 - q  # exact for q > 1/2 (Sterbenz)
        else:
            tail = np.asarray(lower_tail, dtype=float)
            # q = 1 - p rounds for p < 1/2: the cdf is inverted only where p > 1/2
            upper = tail < 0.5
        out = np.empty(q.shape)
        if upper.any():
            out[upper] = self._invert(tail[upper], upper=True)
        if (~upper).any():
            out[~upper] = self._invert(q[~upper], upper=False)
        return out

    def _atoms(self):
        """Point masses: ``(radii [m], probabilities [1])`` as float arrays (empty if none)."""
        import numpy as np

        return np.empty(0), np.empty(0)

    def _breakpoints(self) -> tuple[float, ...]:
        """Radii [m] where the density has a kink, jump or peak (help for quadrature)."""
        return ()

    def _partial_moment(self, k: float, r):
        """``∫_low^r s^k f(s) ds`` [m^k] on a float array with ``low <= r <= high``, atoms
        at or below ``r`` included. Default: adaptive quadrature (override where closed)."""
        import numpy as np
        from scipy import integrate

        low, high = self.support
        radii, probs = self.atoms()
        out = np.empty(np.shape(r))
        flat = np.ravel(r)
        res = out.reshape(-1)
        edges = self._quadrature_edges() if self._has_density() else [low]
        integrand = self._integrand(k)
        # ∫_0^r s^k ds diverges for k <= -1: where the density is positive at r = 0, so does
        # the moment, for every r > 0 (quadrature would return a finite, or negative, number).
        diverges = k <= -1.0 and low == 0.0 and self._has_density() \
            and self._positive_at_zero()
        for i, x in enumerate(flat):
            with np.errstate(over="ignore", divide="ignore"):
                total = float(np.sum(probs[radii <= x] * radii[radii <= x] ** k)) \
                    if radii.size else 0.0
            if diverges and x > low:
                total = math.inf
            elif x > low and self._has_density():
                # Quantiles and kinks split the range, so that quad sees every peak (a narrow
                # component of a mixture is easily missed by one infinite-range map).
                cuts = [e for e in edges if e < x] + [x]
                for a, b in zip(cuts[:-1], cuts[1:]):
                    if a == 0.0 and k < 0.0:
                        # s^k is singular at 0 (and overflows for subnormal s): integrate
                        # f over u = s^(k+1)/(k+1) instead (du = s^k ds), a bounded integrand.
                        # For k near -1, u crowds s's decades into the top of its range
                        # (k = -0.999: s = 0.5 b at 0.9993 of it): split at s = b 10^-j. Where
                        # f itself is subnormal (a narrow normal's f(0)), 1e-300 is enough.
                        p = k + 1.0
                        ups = sorted({0.0, *(u for u in ((b * 10.0 ** -j) ** p / p
                                                         for j in (0, 1, 2, 4, 8)) if u > 0.0)})
                        singular = self._singular_integrand(k)
                        total += math.fsum(integrate.quad(singular, u0, u1, limit=200,
                                                          epsabs=1e-300, epsrel=1e-12)[0]
                                           for u0, u1 in zip(ups[:-1], ups[1:]))
                        continue
                    total += integrate.quad(integrand, a, b, limit=200, epsabs=0.0,
                                            epsrel=1e-12)[0]
            res[i] = total
        return out

    def _positive_at_zero(self) -> bool:
        """Whether the density is positive at r = 0 (where negative moments of order <= -1
        diverge); by default as computed, which a distribution whose density there is
        positive but underflows overrides."""
        import numpy as np

        at_zero = np.asarray([0.0])
        return float(self._checked(self._pdf(at_zero), "_pdf", "r", at_zero)[0]) > 0.0

    def _quadrature_edges(self) -> list[float]:
        cache = self._moment_cache()
        if "quadrature_edges" not in cache:
            import numpy as np

            low, high = self.support
            levels = np.array([1e-14, 1e-9, 1e-4, 0.01, 0.1, 0.25, 0.5])
            tails = np.array([1e-14, 1e-9, 1e-4, 0.01, 0.1, 0.25])
            points = {low, *self._breakpoints(), *(float(x) for x in self._ppf(levels)),
                      *(float(x) for x in self._isf(tails))}
            cache["quadrature_edges"] = sorted(p for p in points if low <= p <= high)
        return cache["quadrature_edges"]

    def _has_density(self) -> bool:
        """Whether there is a continuous part (False for purely atomic distributions)."""
        _, probs = self.atoms()
        return not (probs.size and abs(float(probs.sum()) - 1.0) < 1e-14)

    def _integrand(self, k: float):
        import numpy as np

        def f(s: float) -> float:
            d = float(self._pdf(np.asarray([s]))[0])
            if d != d:  # a NaN density would make every moment NaN, silently
                self._checked(np.asarray([d]), "_pdf", "r", np.asarray([s]))
            with np.errstate(over="ignore"):
                # numpy's power overflows to inf where Python's raises OverflowError
                return 0.0 if d == 0.0 else float(np.float64(s) ** k) * d

        return f

    def _singular_integrand(self, k: float):
        # f(s(u)) with s = ((k+1) u)^(1/(k+1)), for -1 < k < 0 near s = 0.
        import numpy as np

        p = k + 1.0

        def f(u: float) -> float:
            with np.errstate(over="ignore", under="ignore"):
                s = np.float64(p * u) ** (1.0 / p)
            d = float(self._pdf(np.asarray([s]))[0])
            if d != d:
                self._checked(np.asarray([d]), "_pdf", "r", np.asarray([s]))
            return d

        return f

    def _upper_partial_moment(self, k: float, r):
        """``∫_r^high s^k f(s) ds`` [m^k] on a float array with ``low <= r < high``, atoms
        above ``r`` included. Default ``E[R^k]`` minus :meth:`_partial_moment`, which loses
        the upper tail's digits: override where it can be computed directly."""
        import numpy as np

        return np.maximum(self.moment(k) - self._partial_moment(k, r), 0.0)

    def _weighted_cdf(self, k: float, r):
        """The cdf [1] of the ``r^k``-weighted view, ``∫_low^r s^k f(s) ds / E[R^k]``, for
        ``low <= r < high``. Default :meth:`_partial_moment` over :meth:`moment`; override
        where the partial moment alone is subnormal while its share is not (``k = 3`` for
        radii of micrometres)."""
        return self._partial_moment(k, r) / self.moment(k)

    def _weighted_sf(self, k: float, r):
        """The sf [1] of the ``r^k``-weighted view, ``∫_r^high s^k f(s) ds / E[R^k]``, for
        ``low <= r < high``; default :meth:`_upper_partial_moment` over :meth:`moment`."""
        return self._upper_partial_moment(k, r) / self.moment(k)

    def _moment(self, k: float) -> float:
        """``E[R^k]`` [m^k]; default the partial moment over the whole support."""
        import numpy as np

        return float(self._partial_moment(k, np.asarray([self.support[1]]))[0])

    def _sample(self, n: int, rng: np.random.Generator):
        """``n`` radii [m]; default inverse transform sampling (thesis Figure 5.9)."""
        return self.ppf(rng.random(n))

    def _volume_weighted(self) -> SizeDistribution:
        """The volume-weighted view; override where it is again a closed form."""
        return WeightedView(self, 3.0)

    # -- public API: distribution functions --------------------------------------------------
    @property
    def support(self) -> tuple[float, float]:
        """``(low, high)`` [m]: the smallest and largest possible radius (``high`` may be inf)."""
        low, high = self._support()
        return float(low), float(high)

    def pdf(self, r):
        """Probability density [1/m] of the radius at ``r`` [m] (0 outside the support,
        ``inf`` on an atom).

        Parameters
        ----------
        r : float, array_like or xarray.DataArray [m]
            Radius.
        """
        return self._apply(self._pdf_all, r, "probability_density", "1/m", "pdf", "r")

    def cdf(self, r):
        """Cumulative distribution ``P(R <= r)`` [1] at radius ``r`` [m]."""
        return self._apply(self._cdf_all, r, "cumulative_probability", "1", "cdf", "r")

    def sf(self, r):
        """Survival function ``P(R > r)`` [1] at radius ``r`` [m], accurate in the upper tail."""
        return self._apply(self._sf_all, r, "survival_probability", "1", "sf", "r")

    def ppf(self, q):
        """Quantile (inverse cdf) [m]: the smallest radius ``r`` with ``P(R <= r) >= q``.

        Parameters
        ----------
        q : float, array_like or xarray.DataArray [1]
            Probability in ``[0, 1]``; ``ppf(0)`` and ``ppf(1)`` are the ends of the support.

        Raises
        ------
        ParameterError
            If any ``q`` is outside ``[0, 1]`` or NaN.
        """
        return self._apply(self._ppf_all, q, "radius", "m", "ppf", "q")

    def isf(self, p):
        """Inverse survival function ``ppf(1 - p)`` [m], accurate for tiny ``p`` [1]."""
        return self._apply(self._isf_all, p, "radius", "m", "isf", "p")

    def atoms(self):
        """Point masses of the distribution: ``(radii [m], probabilities [1])`` arrays."""
        import numpy as np

        radii, probs = self._atoms()
        return np.asarray(radii, dtype=float), np.asarray(probs, dtype=float)

    # -- public API: moments -----------------------------------------------------------------
    def moment(self, k: float) -> float:
        """Raw moment ``E[R^k]`` [m^k] (``k`` a real number, e.g. 1, 2, 3 or 1.5).

        ``E[R^3]`` is what the volume of a powder of ``N`` particles needs:
        ``N (4/3) pi E[R^3]``.
        """
        order = as_real(k)
        if order is None or not math.isfinite(order):
            raise ParameterError(f"moment of {self._owner()}: order k = {k!r} is not allowed; "
                                 "it must be a finite real number.")
        k = order
        if k == 0.0:
            return 1.0
        cache = self._moment_cache()
        if k not in cache:
            cache[k] = float(self._moment(k))
        return cache[k]

    def partial_moment(self, k: float, r):
        """Partial moment ``E[R^k; R <= r] = ∫_0^r s^k f(s) ds`` [m^k] at radius ``r`` [m].

        ``partial_moment(3, r) / moment(3)`` is the volume fraction of the powder in
        particles of radius at most ``r``: the volume-weighted cdf.
        """
        order = as_real(k)
        if order is None or not math.isfinite(order):
            raise ParameterError(f"partial_moment of {self._owner()}: order k = {k!r} is not "
                                 "allowed; it must be a finite real number.")
        return self._apply(lambda x: self._partial_moment_all(order, x), r,
                           "partial_moment", f"m{order:g}", "partial_moment", "r")

    @property
    def mean(self) -> float:
        """Mean radius ``E[R]`` [m] (thesis (5.13))."""
        return self.moment(1)

    @property
    def variance(self) -> float:
        """Variance of the radius [m2], ``E[R^2] - E[R]^2`` (overridden where cancellation
        would lose it); ``inf`` where ``E[R^2]`` overflows (not ``inf - inf = nan``)."""
        m1, m2 = self.mean, self.moment(2)
        if m2 == math.inf:
            return math.inf
        return max(m2 - m1 * m1, 0.0)

    @property
    def std(self) -> float:
        """Standard deviation of the radius [m] (thesis (5.14))."""
        return math.sqrt(self.variance)

    @property
    def median(self) -> float:
        """Median radius [m]."""
        return float(self.ppf(0.5))

    def max_radius(self, n: int | None = None, *, quantile: float | None = None) -> float:
        """A practical largest radius [m], e.g. for sizing the cells of a neighbour search.

        The upper end of the support where it is finite. Otherwise the radius exceeded with
        probability ``1 - quantile``; without ``quantile``, the radius exceeded with
        probability ``1e-12`` by one particle, or, given ``n``, by any of ``n`` independent
        particles with probability ``1e-6`` (upper tail ``1e-6 / n``: the same as the default
        at ``n = 10^6``). Wide distributions have long tails, so this can be far above the
        largest radius of an actual sample: a packing should size its cells from
        ``radii.max()`` of its own sample and use this as a sanity bound.
        """
        low, high = self.support
        if quantile is not None:
            level = as_real(quantile)
            if level is None or not 0.0 < level <= 1.0:
                raise ParameterError(f"max_radius of {self._owner()}: quantile = {quantile!r} "
                                     "is not allowed; it must be a number in (0, 1].")
            tail = 1.0 - level
        elif n is not None:
            count = as_integer(n)
            if count is None or count < 1:
                raise ParameterError(f"max_radius of {self._owner()}: n = {n!r} is not "
                                     "allowed; it must be a positive integer.")
            tail = MAX_RADIUS_SAMPLE_TAIL / count
        else:
            tail = MAX_RADIUS_TAIL
        if tail <= 0.0 or (math.isfinite(high) and quantile is None):
            return high
        return float(self.isf(tail))

    # -- public API: sampling ----------------------------------------------------------------
    def sample(self, n: int, rng: np.random.Generator):
        """``n`` radii [m] drawn independently (float64 array, every radius > 0).

        The result depends only on ``n`` and the state of ``rng``.

        Parameters
        ----------
        n : int
            Number of particles, ``n >= 0``.
        rng : numpy.random.Generator
            The random stream (see :func:`solderpaste.core.random.generator`).
        """
        import numpy as np

        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 0:
            raise ParameterError(f"sample of {self._owner()}: n = {n!r} is not allowed; it must "
                                 "be an integer >= 0.")
        if not isinstance(rng, np.random.Generator):
            raise ParameterError(f"sample of {self._owner()}: rng = {rng!r} is not allowed; it "
                                 "must be a numpy.random.Generator (numpy.random.default_rng"
                                 "(seed) or solderpaste.core.random.generator).")
        n = int(n)
        if n == 0:
            return np.empty(0)
        too_many = (f"sample of {self._owner()}: n = {n!r} is not allowed; {n:.3g} radii need "
                    f"{8.0 * n / 2**30:.3g} GiB of memory, more than this machine gives")
        if n > np.iinfo(np.intp).max // 8:  # beyond what any array can address
            raise ParameterError(too_many + "; draw fewer.")
        try:
            out = np.ascontiguousarray(self._sample(n, rng), dtype=np.float64).reshape(n)
        except MemoryError:
            raise ParameterError(too_many + "; draw fewer.") from None
        if not np.all(out > 0.0) or not np.all(np.isfinite(out)):
            bad = out[~((out > 0.0) & np.isfinite(out))][0]
            if np.isnan(bad):
                self._checked(out, "_sample", "n", np.full(out.shape, n))
            raise ParameterError(f"sample of {self._owner()}: drew the radius {bad!r}; radii "
                                 "must be finite and > 0 (is the distribution's support "
                                 "bounded away from 0?).")
        return out

    # -- public API: views -------------------------------------------------------------------
    def number_weighted(self) -> SizeDistribution:
        """The number-weighted distribution: the distribution of a particle picked at random
        (``self`` for a distribution of particles)."""
        return self

    def volume_weighted(self) -> SizeDistribution:
        """The volume-weighted (= mass-weighted for one alloy) distribution, with density
        ``r^3 f(r) / E[R^3]`` [1/m]: what sieve analysis and laser diffraction report.

        A :class:`SizeDistribution` with its own cdf, ppf and moments; its
        :meth:`number_weighted` gives ``self`` back. A volume-weighted view is already by
        volume: its ``volume_weighted()`` is the view itself (not a second ``r^3``
        reweighting), so every method of a view answers as its base powder does.
        """
        cache = self._moment_cache()
        if "volume_weighted" not in cache:
            cache["volume_weighted"] = self._volume_weighted()
        return cache["volume_weighted"]

    def weighted(self, weighting: str, owner: str | None = None) -> "SizeDistribution":
        """The number- or volume-weighted view (``weighting``: "number" or "volume"); where
        the volume-weighted view does not exist (E[R^3] under- or overflows at extreme radii),
        the error names ``weighting`` (as a parameter of ``owner``)."""
        owner = owner or self._owner()
        _choice(weighting, WEIGHTINGS, "weighting", owner)
        if weighting == "number":
            return self.number_weighted()
        try:
            return self.volume_weighted()
        except ParameterError as exc:
            raise ParameterError(f"{owner}: weighting = 'volume' is not possible here: {exc} "
                                 "Use weighting = 'number'.") from exc

    # -- public API: powder practice ---------------------------------------------------------
    def fraction_within(self, low, high, *, size: str = "radius",
                        weighting: str = "number"):
        """Fraction [1] of the powder with sizes in ``[low, high]``.

        Parameters
        ----------
        low, high : float or array_like [m]
            The window's ends, radii or diameters according to ``size``.
        size : {"radius", "diameter"}
            What ``low`` and ``high`` measure.
        weighting : {"number", "volume"}
            Fraction of the particles, or of their volume (= mass for one alloy: what a sieve
            analysis reports).
        """
        import numpy as np

        owner = f"fraction_within of {self._owner()}"
        _choice(size, SIZE_MEASURES, "size", owner)
        dist = self.weighted(weighting, owner)  # (checks weighting)
        lo, hi = broadcast_together({"low": real_array(low, "low", owner, "m"),
                                     "high": real_array(high, "high", owner, "m")}, owner)
        if np.any(~(lo <= hi)) or np.any(lo < 0):
            raise ParameterError(f"{owner}: the window [low, high] = [{low!r}, {high!r}] is not "
                                 "allowed; it needs 0 <= low <= high.")
        factor = 0.5 if size == "diameter" else 1.0
        # P(lo <= R <= hi) = F(hi) - F(lo^-): the atom at lo counts. A window in the upper
        # half is S(lo^-) - S(hi) instead: the difference of two cdfs near 1 loses the upper
        # tail (0 for [mu + 10 sigma, mu + 11 sigma] of a normal, whose fraction is 7.6e-24).
        start = np.nextafter(lo * factor, -np.inf).clip(0.0) if dist.atoms()[0].size \
            else lo * factor
        below = np.asarray(dist.cdf(start), dtype=float)
        out = np.asarray(dist.cdf(hi * factor) - below, dtype=float)
        upper = below > 0.5
        if np.any(upper):
            tail = np.asarray(dist.sf(start) - dist.sf(hi * factor), dtype=float)
            out = np.where(upper, tail, out)
        out = out.clip(0.0, 1.0)
        return float(out) if out.ndim == 0 else out

    def powder_type(self, *, weighting: str = "volume", required_fraction: float = 0.8
                    ) -> PowderType:
        """The IPC J-STD-005 powder type of this powder.

        A type qualifies when at least ``required_fraction`` of the powder lies in its nominal
        band (by particle **diameter**: type 3 25–45 µm, type 4 20–38 µm, type 5 15–25 µm,
        type 6 5–15 µm, ...); the finest qualifying type is returned, with the fraction in
        every band, the fractions below and above the chosen band and the other qualifying
        types (no oversize limit is checked). J-STD-005 states the percentages by mass, hence
        the default ``weighting="volume"``. See :func:`solderpaste.core.powder.classify`.
        """
        # Lazy: the standard's table lives with the distributions, which core never imports
        # at module level.
        from solderpaste.core.powder import classify

        return classify(self, weighting=weighting, required_fraction=required_fraction)

    def morris_rule(self, stencil_thickness: float, *, quantile: float = 0.999,
                    weighting: str = "number") -> MorrisRule:
        """Morris et al.'s rule (thesis 2.1.1): the **diameter** of the largest particle at
        most half the stencil thickness.

        Parameters
        ----------
        stencil_thickness : float [m]
            E.g. ``102e-6`` (the thesis' example: largest particle below 51 µm).
        quantile : float [1]
            Which quantile is "the largest particle" (``1`` uses the support's upper end).
        weighting : {"number", "volume"}
            The quantile by particle count or by volume (mass), of :meth:`weighted`: for a
            volume-weighted view, as of its base powder.

        Returns
        -------
        MorrisRule
            ``bool(result)`` says whether the rule holds; the result carries the numbers.
        """
        from solderpaste.core.powder import morris_rule

        return morris_rule(self, stencil_thickness, quantile=quantile, weighting=weighting)

    # -- machinery ---------------------------------------------------------------------------
    def _moment_cache(self) -> dict:
        cache = self.__dict__.get("_cache")
        if cache is None:
            cache = {}
            object.__setattr__(self, "_cache", cache)
        return cache

    def _apply(self, func, x, name: str, units: str, what: str, arg: str):
        # ``what``: the public method; ``arg``: its argument, as error messages name them.
        if _is_xarray(x):
            import xarray as xr

            out = xr.apply_ufunc(func, x, keep_attrs=False)
            out.name = name
            out.attrs.update({"units": units, "long_name": name.replace("_", " ")})
            return out
        import numpy as np

        arr = real_array(x, arg, f"{what} of {self._owner()}",
                         "1" if what in ("ppf", "isf") else "m")
        out = np.asarray(func(arr), dtype=float)
        return float(out) if arr.ndim == 0 else out

    def _pdf_all(self, r):
        import numpy as np

        r = np.asarray(r, dtype=float)
        low, high = self.support
        out = np.zeros(r.shape)
        out[np.isnan(r)] = np.nan
        # r = inf is never inside: the density there is 0 even for an unbounded support.
        inside = (r >= low) & (r <= high) & (r < math.inf)
        if inside.any():
            out[inside] = self._checked(self._pdf(r[inside]), "_pdf", "r", r[inside])
        return out

    def _cdf_all(self, r):
        import numpy as np

        r = np.asarray(r, dtype=float)
        low, high = self.support
        out = np.where(r >= high, 1.0, 0.0)
        out[np.isnan(r)] = np.nan
        inside = (r >= low) & (r < high)
        if inside.any():
            out[inside] = np.clip(self._checked(self._cdf(r[inside]), "_cdf", "r", r[inside]),
                                  0.0, 1.0)
        return out + 0.0  # no -0.0 from a clipped cancellation

    def _sf_all(self, r):
        import numpy as np

        r = np.asarray(r, dtype=float)
        low, high = self.support
        out = np.where(r >= high, 0.0, 1.0)
        out[np.isnan(r)] = np.nan
        inside = (r >= low) & (r < high)
        if inside.any():
            out[inside] = np.clip(self._checked(self._sf(r[inside]), "_sf", "r", r[inside]),
                                  0.0, 1.0)
        return out + 0.0

    def _check_probability(self, q, what: str, arg: str):
        import numpy as np

        q = np.asarray(q, dtype=float)
        bad = ~((q >= 0.0) & (q <= 1.0))
        if bad.any():
            value = float(q[bad].flat[0]) if q.ndim else float(q)
            raise ParameterError(f"{what} of {self._owner()}: probability {arg} = {value!r} "
                                 f"is not allowed ({int(bad.sum())} of {q.size} values); it "
                                 "must be in [0, 1].")
        return q

    def _ppf_all(self, q):
        import numpy as np

        q = self._check_probability(q, "ppf", "q")
        low, high = self.support
        out = np.where(q <= 0.0, low, high).astype(float)
        inside = (q > 0.0) & (q < 1.0)
        if inside.any():
            out[inside] = self._checked(self._ppf(q[inside]), "_ppf", "q", q[inside])
        return out

    def _isf_all(self, p):
        import numpy as np

        p = self._check_probability(p, "isf", "p")
        low, high = self.support
        out = np.where(p >= 1.0, low, high).astype(float)
        inside = (p > 0.0) & (p < 1.0)
        if inside.any():
            out[inside] = self._checked(self._isf(p[inside]), "_isf", "p", p[inside])
        return out

    def _partial_moment_all(self, k: float, r):
        import numpy as np

        r = np.asarray(r, dtype=float)
        low, high = self.support
        out = np.zeros(r.shape)
        out[np.isnan(r)] = np.nan
        above = r >= high
        if above.any():
            out[above] = self.moment(k)
        inside = (r >= low) & (r < high)
        if inside.any():
            # s^k f(s) >= 0: clip the rounding of a recurrence or quadrature near r = low.
            out[inside] = np.maximum(self._partial_moment(k, r[inside]), 0.0)
        return out

    def _upper_partial_moment_all(self, k: float, r):
        import numpy as np

        r = np.asarray(r, dtype=float)
        low, high = self.support
        out = np.zeros(r.shape)
        out[np.isnan(r)] = np.nan
        below = r < low
        if below.any():
            out[below] = self.moment(k)
        inside = (r >= low) & (r < high)
        if inside.any():
            out[inside] = np.maximum(self._upper_partial_moment(k, r[inside]), 0.0)
        return out

    def _invert(self, q, *, upper: bool):
        """Vectorised bisection for ``F(r) = q`` (or ``S(r) = q`` when ``upper``): the
        generalised inverse, robust for jumps (atoms) and flat stretches of the cdf.

        A NaN from the kernel is refused (:class:`PluginError`): every comparison with it is
        false, which would move the bracket to one end and return a bound of the support."""
        import numpy as np

        kernel = "_sf" if upper else "_cdf"
        q = np.asarray(q, dtype=float)
        low, high = self.support
        lo = np.full(q.shape, low)
        if math.isfinite(high):
            hi = np.full(q.shape, high)
        else:
            # Grow an upper bracket from a central radius until it holds the quantile.
            scale = max(self._central_radius(), low, 1e-300)
            hi = np.full(q.shape, max(2.0 * scale, low + scale))
            for _ in range(2100):
                values = self._sf(hi) if upper else self._cdf(hi)
                if np.isnan(values).any():
                    # only where hi is still a radius: past the floats it is outside the support
                    finite = np.isfinite(hi)
                    self._checked(np.where(finite, values, 0.0), kernel, "r", hi)
                short = (values > q) if upper else (values < q)
                if not short.any():
                    break
                hi = np.where(short, hi * 2.0, hi)
        for _ in range(2200):
            mid = lo + 0.5 * (hi - lo)
            done = (mid <= lo) | (mid >= hi)
            if done.all():
                break
            # invariant: F(lo) < q <= F(hi); for upper: S(lo) > q >= S(hi)
            values = self._sf(mid) if upper else self._cdf(mid)
            if np.isnan(values).any():
                # (a finished point's mid may be the support's end, outside the kernel's domain)
                self._checked(np.where(done, 0.0, values), kernel, "r", mid)
            go_up = (values > q) if upper else (values < q)
            lo = np.where(go_up & ~done, mid, lo)
            hi = np.where(go_up | done, hi, mid)
        return hi

    def _central_radius(self) -> float:
        """A radius [m] of typical size, to start a bracket from (override if moments are
        costly)."""
        return self.moment(1)

    def _checked(self, values, kernel: str, arg: str, at):
        """``values``, returned by ``kernel`` at ``arg = at`` (non-NaN inputs), or
        :class:`PluginError` where one of them is NaN: a NaN cdf packs equal spheres (every
        bisection against it ends at the lower end of the support) and a NaN density gives NaN
        moments, silently."""
        import numpy as np

        values = np.asarray(values, dtype=float)
        nan = np.isnan(values)
        if not nan.any():
            return values
        nan, at = np.broadcast_arrays(nan, np.asarray(at, dtype=float))
        value = float(at[nan].flat[0])
        if kernel == "_sf" and type(self)._sf is SizeDistribution._sf:
            kernel = "_cdf (through the default _sf, 1 - _cdf)"
        elif kernel in ("_ppf", "_isf") and getattr(type(self), kernel) is \
                getattr(SizeDistribution, kernel):
            kernel = f"_cdf (through the default {kernel})"
        low, high = self.support
        where = (f"at a probability {arg} = {value!r} in (0, 1)" if arg in ("q", "p") else
                 f"when asked for n = {int(value)} radii" if arg == "n" else
                 f"at r = {value!r} m, inside the support [{low!r}, {high!r}] m")
        raise PluginError(
            f"{self._kernel_owner()}: its kernel {kernel} returned NaN {where} "
            f"({int(nan.sum())} of {nan.size} values). A distribution's kernels must give "
            "numbers everywhere in its support; this is a defect of the distribution: fix the "
            "kernel (or tell its authors).")



class WeightedView(SizeDistribution):
    """The distribution of ``base`` reweighted by ``r^power``: density
    ``r^p f(r) / E[R^p]`` (``power = 3``: the volume-weighted view).

    Built by :meth:`SizeDistribution.volume_weighted`; not in the registry. For
    ``power = 3`` its :meth:`number_weighted` is ``base`` and its :meth:`volume_weighted` is
    the view itself, so that ``weighted("number")`` / ``weighted("volume")`` and every method
    built on them (:meth:`fraction_within`, :meth:`powder_type`, :meth:`morris_rule`) answer
    as ``base`` does. Where the reweighted distribution
    is again of a known family (a log-normal stays log-normal, ``equal`` stays itself), the
    base passes that distribution as ``equivalent`` and every kernel is delegated to it;
    otherwise the kernels come from the base's partial moments (the cdf from those below
    ``r``, the sf from those above: :meth:`SizeDistribution._weighted_cdf` and
    :meth:`~SizeDistribution._weighted_sf`), and the quantile is found by bisection (of the
    sf above the median).
    """

    name: ClassVar[str] = ""
    summary: ClassVar[str] = "a distribution reweighted by a power of the radius"

    def __init__(self, base: SizeDistribution, power: float = 3.0, *,
                 equivalent: SizeDistribution | None = None) -> None:
        if not isinstance(base, SizeDistribution):
            raise ParameterError(f"WeightedView: base = {base!r} is not a SizeDistribution.")
        object.__setattr__(self, "_params", {})
        object.__setattr__(self, "base", base)
        object.__setattr__(self, "power", float(power))
        object.__setattr__(self, "equivalent", equivalent)
        norm = base.moment(self.power)
        if not (norm > 0.0 and math.isfinite(norm)):
            raise ParameterError(f"the r^{power:g}-weighted view of {base!r} does not exist: "
                                 f"E[R^{power:g}] = {norm!r} is not finite and positive.")
        object.__setattr__(self, "_norm", norm)

    @property
    def weighted_by(self) -> str:
        return "volume" if self.power == 3.0 else f"r^{self.power:g}"

    def __reduce__(self):
        return _rebuild_view, (self.base, self.power, self.equivalent)

    def __eq__(self, other: object) -> bool:
        return (type(other) is WeightedView and other.base == self.base  # type: ignore
                and other.power == self.power)  # type: ignore[attr-defined]

    def __hash__(self) -> int:
        return hash((WeightedView, self.base, self.power))

    def __repr__(self) -> str:
        return f"WeightedView({self.base!r}, power={self.power:g})"

    def to_attrs(self) -> dict[str, str]:
        attrs = self.base.to_attrs()
        attrs["model_weighted_by"] = self.weighted_by
        return attrs

    def number_weighted(self) -> SizeDistribution:
        if self.power == 3.0:
            return self.base
        raise ParameterError(f"{self!r} is not a volume-weighted view; use .base.")

    def _volume_weighted(self) -> SizeDistribution:
        # Already by volume: reweighting by r^3 again would give the r^6 view labelled
        # "volume" (E[R^7]/E[R^6] as its mean).
        if self.power == 3.0:
            return self
        return WeightedView(self.base, self.power + 3.0)

    def _support(self):
        return (self.equivalent or self.base).support

    def _pdf(self, r):
        if self.equivalent is not None:
            return self.equivalent._pdf(r)
        import numpy as np

        density = self.base._pdf(r)
        with np.errstate(over="ignore", invalid="ignore"):
            # 0 where the base density has underflowed, even if r^p overflows (not inf * 0).
            return np.where(density == 0.0, 0.0, r ** self.power * density) / self._norm

    def _cdf(self, r):
        if self.equivalent is not None:
            return self.equivalent._cdf(r)
        return self.base._weighted_cdf(self.power, r)

    def _sf(self, r):
        # from the upper partial moment: 1 - cdf would lose the upper tail
        if self.equivalent is not None:
            return self.equivalent._sf(r)
        return self.base._weighted_sf(self.power, r)

    def _ppf(self, q):
        if self.equivalent is not None:
            return self.equivalent._ppf(q)
        return super()._ppf(q)

    def _isf(self, p):
        if self.equivalent is not None:
            return self.equivalent._isf(p)
        return super()._isf(p)

    def _sample(self, n, rng):
        if self.equivalent is not None:
            return self.equivalent._sample(n, rng)
        return super()._sample(n, rng)

    def _atoms(self):
        import numpy as np

        radii, probs = self.base.atoms()
        if not radii.size:
            return radii, probs
        # (at most 1: a lone atom's r^k over the norm's own r^k may round above it)
        weighted = np.minimum(probs * radii ** self.power / self._norm, 1.0)
        keep = weighted > 0.0  # an atom whose weight underflows holds none of the view
        return radii[keep], weighted[keep]

    def _has_density(self) -> bool:
        return self.base._has_density()

    def _kernel_owner(self) -> str:
        return f"the r^{self.power:g}-weighted view of {self.base._kernel_owner()}"

    def _breakpoints(self):
        return self.base._breakpoints()

    def _moment(self, k: float) -> float:
        # The equivalent's own moment: E[R^(k+p)] of the base may be subnormal where the
        # ratio is not (E[R^66.5] = 1e-305 of a table of micrometre radii, 2e-12 lost).
        if self.equivalent is not None:
            return self.equivalent.moment(k)
        return self.base.moment(k + self.power) / self._norm

    def _partial_moment(self, k: float, r):
        if self.equivalent is not None:
            return self.equivalent._partial_moment(k, r)
        return self.base._partial_moment(k + self.power, r) / self._norm

    def _upper_partial_moment(self, k: float, r):
        if self.equivalent is not None:
            return self.equivalent._upper_partial_moment(k, r)
        return self.base._upper_partial_moment(k + self.power, r) / self._norm

    def _central_radius(self) -> float:
        central = self.base.moment(self.power + 1.0) / self._norm
        # where E[R^(p+1)] overflows, the base's own typical radius starts the bracket
        return central if math.isfinite(central) else self.base._central_radius()


def _rebuild_view(base: SizeDistribution, power: float,
                  equivalent: SizeDistribution | None) -> WeightedView:
    return WeightedView(base, power, equivalent=equivalent)
