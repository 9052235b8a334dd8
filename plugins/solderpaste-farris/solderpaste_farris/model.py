"""The Farris (1968) model of the viscosity of a multimodal suspension.

Imported only when the model is asked for (``solderpaste.load("viscosity", "farris")``); the
plugin module :mod:`solderpaste_farris.plugin` names it by its dotted path.
"""

from __future__ import annotations

import math
import sys
from fractions import Fraction
from functools import cached_property
from typing import ClassVar

import numpy as np

from solderpaste.core.errors import ParameterError
from solderpaste.core.parameters import Parameter
from solderpaste.core.viscosity import ViscosityModel

__all__ = ["FarrisModel"]

#: How far from 1 the volume fractions of the size classes may sum.
SUM_TOLERANCE = 1e-9


class FarrisModel(ViscosityModel):
    r"""Farris (1968) viscosity of a suspension of widely separated size classes.

    Size classes far apart in size act independently: each class is suspended in a continuum
    made of the liquid and all the finer classes, and contributes the unimodal relative
    viscosity :math:`H` of its own solid fraction in that medium. With total solid fraction
    :math:`\phi` and the volume composition :math:`\xi_i` of the solids (the fraction of the
    solid volume in class :math:`i`, classes ordered coarse to fine, :math:`\sum_i \xi_i = 1`),
    the solid fraction of class :math:`i` in its own medium is

    .. math::

        \phi_i = \frac{\xi_i \phi}{1 - \phi \sum_{j<i} \xi_j},
        \qquad
        1 - \phi = \prod_i (1 - \phi_i),

    and the relative viscosity is the product of the unimodal ones,

    .. math::

        \eta_r = \prod_i H(\phi_i),
        \qquad
        H(x) = \left(1 - \frac{x}{\phi_m}\right)^{-[\eta]\,\phi_m},

    with :math:`H` the Krieger–Dougherty (1959) form, :math:`[\eta]` the intrinsic viscosity
    and :math:`\phi_m` the unimodal maximum solid fraction of each class (the ``phi_m``
    argument). The viscosity diverges at the total solid fraction where the first class jams,

    .. math::

        \phi^\ast = \min_i \frac{\phi_m}{\xi_i + \phi_m \sum_{j<i} \xi_j},

    which lies above :math:`\phi_m` for any mixture of two or more classes: at the same total
    solid fraction a multimodal powder flows more easily than a unimodal one (Farris' main
    result). With one class, ``fractions=(1.0,)``, the model is exactly Krieger–Dougherty.

    The kernel evaluates :math:`1 - \phi_i/\phi_m` as the exact difference

    .. math::

        1 - \frac{\phi_i}{\phi_m}
        = \frac{\phi_m - \phi\,(\xi_i + \phi_m \sum_{j<i}\xi_j)}
               {\phi_m\,(1 - \phi \sum_{j<i}\xi_j)},

    whose numerator is computed in double-double arithmetic (the sums :math:`\sum_{j<i}\xi_j`
    exactly), so :math:`\ln\eta_r` keeps full relative accuracy right up to
    :math:`\phi^\ast`; :math:`\eta_r` is the product of direct powers of these ratios, not
    :math:`\exp\ln\eta_r`. :meth:`max_solid_fraction` is the smallest float at which that
    numerator is no longer positive, so every ``phi`` the domain check admits is finite. With
    one class both kernels reproduce the core's ``"krieger-dougherty"`` bit for bit.

    Parameters
    ----------
    fractions : sequence of float [1], default (1.0,)
        :math:`\xi_i`, the volume fraction of the solids in each size class, ordered from the
        coarsest class to the finest; each in (0, 1], summing to 1 within 1e-9.
    intrinsic_viscosity : float [1], default 2.5
        :math:`[\eta]`, the intrinsic viscosity of each class (2.5 for rigid spheres,
        Einstein 1911).

    Notes
    -----
    Validity: the classes must be far apart in size, a size ratio of about 10 or more between
    neighbouring classes, so that each fine class is small next to the coarser ones and acts
    on them as part of a continuous medium. For size ratios nearer 1 the model overestimates
    the reduction of viscosity (it tends to the infinite-ratio limit); the ordering of
    ``fractions`` (coarse to fine) matters and is not checked. For bimodal powders of
    comparable sizes, such as solder powders, the thesis' correlations of Chong et al. (6.15,
    core model ``"chong"``) and Storms et al. (6.16, core model ``"storms"``) are the
    alternatives in the core.

    References
    ----------
    .. [1] R. J. Farris, "Prediction of the viscosity of multimodal suspensions from unimodal
       viscosity data", Trans. Soc. Rheol. 12(2), 281–301 (1968).
       https://doi.org/10.1122/1.549109
    .. [2] I. M. Krieger and T. J. Dougherty, "A mechanism for non-Newtonian flow in
       suspensions of rigid spheres", Trans. Soc. Rheol. 3, 137–152 (1959).
       https://doi.org/10.1122/1.548848

    Examples
    --------
    >>> import solderpaste
    >>> bimodal = solderpaste.load("viscosity", "farris", fractions=[0.7, 0.3])
    >>> round(bimodal.relative_viscosity(0.5, 0.6), 3)
    7.702
    >>> unimodal = solderpaste.load("viscosity", "farris")
    >>> round(unimodal.relative_viscosity(0.5, 0.6), 3)
    14.697
    >>> round(bimodal.max_solid_fraction(0.6), 6)  # 0.6 / (0.3 + 0.6 * 0.7)
    0.833333
    >>> bimodal.relative_viscosity([0.5, 0.9], 0.6, errors="nan")
    array([7.70188289,        nan])
    """

    name: ClassVar[str] = "farris"
    summary: ClassVar[str] = ("Farris (1968) multimodal suspension: product of Krieger-Dougherty "
                              "over widely separated size classes")
    references: ClassVar[tuple[str, ...]] = (
        "Farris, R. J. (1968) Trans. Soc. Rheol. 12, 281-301, doi:10.1122/1.549109",
        "Krieger, I. M. and Dougherty, T. J. (1959) Trans. Soc. Rheol. 3, 137-152, "
        "doi:10.1122/1.548848",
    )
    parameters: ClassVar[tuple[Parameter, ...]] = (
        Parameter("fractions", (1.0,), "1",
                  "volume fraction of the solids in each size class, coarse to fine; sum 1",
                  kind="floats", low=0.0, high=1.0, low_inclusive=False),
        Parameter("intrinsic_viscosity", 2.5, "1",
                  "intrinsic viscosity [eta] of each size class (2.5 for spheres)",
                  low=0.0, low_inclusive=False),
    )

    def _check_parameters(self) -> None:
        fractions = self._params["fractions"]
        total = math.fsum(fractions)
        if abs(total - 1.0) > SUM_TOLERANCE:
            raise ParameterError(
                f"{self._owner()}: parameter 'fractions' = {list(fractions)!r} is not allowed; "
                f"the volume fractions of the size classes must sum to 1 (within "
                f"{SUM_TOLERANCE:g}), but they sum to {total!r}."
            )

    # -- constants of the composition --------------------------------------------------------
    @cached_property
    def _classes(self) -> tuple[tuple[float, float, float], ...]:
        """Per class ``(xi_i, S_hi, S_lo)``: the exact sum of the coarser fractions
        ``S_i = sum_{j<i} xi_j`` as a double-double. Not pickled: rebuilt from the parameters."""
        out = []
        coarser = Fraction(0)
        for xi in self._params["fractions"]:
            hi = float(coarser)
            lo = float(coarser - Fraction(hi))
            out.append((xi, hi, lo))
            coarser += Fraction(xi)
        return tuple(out)

    # -- public helpers ----------------------------------------------------------------------
    def class_solid_fractions(self, phi):
        """The solid fraction [1] of each class in its own medium, ``phi_i``.

        Parameters
        ----------
        phi : float or array_like [1]
            The total solid fraction, in [0, 1).

        Returns
        -------
        numpy.ndarray [1]
            Shape ``(len(fractions),) + shape(phi)``; ``1 - phi = prod(1 - phi_i)`` to rounding.
        """
        phi = np.asarray(phi, dtype=float)
        return np.stack([xi * phi / _one_minus_dd(phi, s_hi, s_lo)
                         for xi, s_hi, s_lo in self._classes])

    def max_solid_fraction(self, phi_m):
        """The total solid fraction [1] at which the first size class jams, given ``phi_m``.

        :math:`\\min_i \\phi_m / (\\xi_i + \\phi_m \\sum_{j<i} \\xi_j)`, rounded to the
        smallest float at which the exact numerator of :math:`1 - \\phi_i/\\phi_m` is no
        longer positive, and at most 1. Vectorised over ``phi_m`` (float, array_like or
        xarray.DataArray [1]); ``None`` gives ``None``.
        """
        if phi_m is None:
            return None
        xr = sys.modules.get("xarray")
        if xr is not None and isinstance(phi_m, (xr.DataArray, xr.Variable)):
            out = xr.apply_ufunc(self.max_solid_fraction, phi_m)
            out.attrs.update({"units": "1", "long_name": "maximum solid fraction"})
            return out
        pm = np.asarray(phi_m, dtype=float)
        limit = np.full(pm.shape, 1.0)
        # Where phi_m / c overflows (phi_m = 1e308: a class limit beyond the floats, whose
        # splits then give NaN) the limit is far above 1, and the cap at 1 decides: those
        # overflows say nothing (they warned, and the NaN they left made the result NaN).
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            return self._limit(pm, limit)

    def _limit(self, pm, limit):
        for xi, s_hi, s_lo in self._classes:
            # first guess, within two ulps of the exact phi_m / (xi + phi_m S)
            c_hi, _ = _coefficient(pm, xi, s_hi, s_lo)
            x = pm / c_hi
            # move to the smallest float where the exact numerator is <= 0
            for _ in range(8):
                up = _numerator(x, pm, xi, s_hi, s_lo) > 0.0
                if not up.any():
                    break
                x = np.where(up, np.nextafter(x, np.inf), x)
            for _ in range(8):
                below = np.nextafter(x, -np.inf)
                down = _numerator(below, pm, xi, s_hi, s_lo) <= 0.0
                if not down.any():
                    break
                x = np.where(down, below, x)
            limit = np.fmin(limit, x)  # a class limit beyond the floats (NaN) leaves the cap
        limit = np.where(np.isnan(pm), np.nan, limit)
        return float(limit) if limit.ndim == 0 else limit

    # -- kernels -----------------------------------------------------------------------------
    def _log_relative_viscosity(self, phi, phi_m):
        # ln eta_r = -[eta] phi_m sum_i ln(1 - phi_i/phi_m), with ln(1 - u) by log1p when
        # dilute and from the exact numerator when dense (as solderpaste's log1m_ratio does).
        total = np.zeros(np.broadcast(phi, phi_m).shape)
        for xi, s_hi, s_lo in self._classes:
            medium = phi_m * _one_minus_dd(phi, s_hi, s_lo)          # phi_m (1 - phi S_i)
            u = (xi * phi) / medium                                    # phi_i / phi_m
            with np.errstate(divide="ignore"):
                dense = np.log(_numerator(phi, phi_m, xi, s_hi, s_lo) / medium)
            total = total + np.where(u < 0.5, np.log1p(-np.minimum(u, 0.5)), dense)
        return -(self._params["intrinsic_viscosity"] * phi_m) * total

    def _relative_viscosity(self, phi, phi_m):
        # prod_i (1 - phi_i/phi_m)^(-[eta] phi_m) by direct powers of the exact-difference
        # ratios: a relative error of a few ulps per class however large eta_r is, where
        # exp(ln eta_r) would lose |ln eta_r| ulps near the divergence. Every factor is >= 1,
        # so the product overflows only where eta_r itself exceeds the largest float.
        exponent = -(self._params["intrinsic_viscosity"] * phi_m)
        eta = np.ones(np.broadcast(phi, phi_m).shape)
        with np.errstate(over="ignore"):
            for xi, s_hi, s_lo in self._classes:
                medium = phi_m * _one_minus_dd(phi, s_hi, s_lo)
                ratio = _numerator(phi, phi_m, xi, s_hi, s_lo) / medium
                eta = eta * np.power(ratio, exponent)
        return eta


# -- double-double helpers (error-free transformations, vectorised) ----------------------------
_SPLITTER = 134217729.0  # 2**27 + 1, Dekker's split of a float64 into two 26-bit halves


def _two_sum(a, b):
    s = a + b
    bb = s - a
    return s, (a - (s - bb)) + (b - bb)


def _fast_two_sum(a, b):  # |a| >= |b|
    s = a + b
    return s, b - (s - a)


def _split(a):
    t = _SPLITTER * a
    hi = t - (t - a)
    return hi, a - hi


def _two_prod(a, b):
    p = a * b
    ah, al = _split(a)
    bh, bl = _split(b)
    return p, ((ah * bh - p) + ah * bl + al * bh) + al * bl


def _dd_mul(ah, al, bh, bl):
    p, e = _two_prod(ah, bh)
    return _fast_two_sum(p, e + (ah * bl + al * bh))


def _dd_add(ah, al, bh, bl):
    s, e = _two_sum(ah, bh)
    return _fast_two_sum(s, e + (al + bl))


def _coefficient(phi_m, xi, s_hi, s_lo):
    """``xi + phi_m S`` as a double-double."""
    t_hi, t_lo = _dd_mul(phi_m, 0.0, s_hi, s_lo)
    return _dd_add(t_hi, t_lo, xi, 0.0)


def _numerator(phi, phi_m, xi, s_hi, s_lo):
    """``phi_m - phi (xi + phi_m S)``, exact but for a relative error of order eps**2 of its
    terms: the exact difference behind ``1 - phi_i/phi_m``."""
    c_hi, c_lo = _coefficient(phi_m, xi, s_hi, s_lo)
    q_hi, q_lo = _dd_mul(phi, 0.0, c_hi, c_lo)
    n_hi, n_lo = _dd_add(phi_m, 0.0, -q_hi, -q_lo)
    return n_hi + n_lo


def _one_minus_dd(phi, s_hi, s_lo):
    """``1 - phi S`` with ``S`` a double-double."""
    p_hi, p_lo = _dd_mul(phi, 0.0, s_hi, s_lo)
    m_hi, m_lo = _dd_add(1.0, 0.0, -p_hi, -p_lo)
    return m_hi + m_lo
