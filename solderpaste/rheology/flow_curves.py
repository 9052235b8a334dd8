"""Steady flow curves of solder paste: Casson (2.1), Herschel–Bulkley, Cross, Carreau(–Yasuda),
power law and Newtonian, each a :class:`~solderpaste.core.flow_curve.FlowCurve`.

Every curve is written so that it stays accurate at both ends of the shear-rate range: sums of
positive terms only (no cancellation), and powers of ``lambda gamma_dot`` that would overflow or
underflow taken from their logarithm (Cross) or from the exact mantissa and exponent of
``lambda gamma_dot`` (Carreau, to a few ulps from 5e-324/s to 1.7e308/s). The parameters have the
same names across curves (``yield_stress``, ``infinite_shear_viscosity``,
``zero_shear_viscosity``, ``consistency``, ``power_law_index``, ``time_constant``).

The consistency ``K`` of the power-law curves multiplies ``(gamma_dot / 1 s^-1)^n``: it is the
power-law viscosity at a shear rate of 1/s, in Pa s (the same number as the usual ``K`` in
Pa s^n), so every parameter has a fixed SI unit.

The default parameter values are illustrative, of the order of a solder paste's (a yield stress
of some hundreds of pascals, viscosities of tens to thousands of Pa s); they are not
measurements.
"""

from __future__ import annotations

import math
from typing import ClassVar

import numpy as np

from solderpaste.core.errors import ParameterError
from solderpaste.core.floats import two_product_error
from solderpaste.core.flow_curve import FlowCurve
from solderpaste.core.parameters import Parameter

__all__ = ["CassonCurve", "HerschelBulkleyCurve", "CrossCurve", "CarreauCurve",
           "NewtonianCurve", "PowerLawCurve"]

_YIELD = Parameter("yield_stress", 500.0, "Pa", "yield stress tau_0: the stress as the shear "
                   "rate tends to 0", low=0.0)
_ETA_INF = Parameter("infinite_shear_viscosity", 50.0, "Pa s", "viscosity eta_inf as the shear "
                     "rate tends to infinity", low=0.0)
_ETA_0 = Parameter("zero_shear_viscosity", 1.0e4, "Pa s", "viscosity eta_0 as the shear rate "
                   "tends to 0", low=0.0)
_ETA_INF_CC = Parameter("infinite_shear_viscosity", 10.0, "Pa s", "viscosity eta_inf as the "
                        "shear rate tends to infinity", low=0.0)
_LAMBDA = Parameter("time_constant", 10.0, "s", "time constant lambda: 1/lambda is the shear "
                    "rate where the viscosity leaves its low-rate plateau", low=0.0)
_K = Parameter("consistency", 500.0, "Pa s", "consistency K: the power-law viscosity at a shear "
               "rate of 1/s (K in Pa s^n)", low=0.0)
_N = Parameter("power_law_index", 0.5, "1", "power-law index n (< 1 shear thinning, > 1 shear "
               "thickening)", low=0.0, low_inclusive=False)


def _even_integer(x: float) -> bool:
    return float(x).is_integer() and int(x) % 2 == 0


_TINY = float(np.finfo(float).tiny)


def _normal(x):
    """Where ``x`` is a normal float or zero: no overflow, and no digits lost to underflow."""
    x = np.abs(x)
    return (x == 0.0) | ((x >= _TINY) & (x < np.inf))


#: The range of factors and products where two_product_error is exact (no overflow, no
#: underflow).
_SPLIT_SAFE = 2.0 ** 995
_PRODUCT_SAFE = (2.0 ** -900, 2.0 ** 995)


def _product_error(c: float, rate, x):
    """``(c rate - x)/x`` for ``x = fl(c rate)``: the relative rounding error of the product
    (Dekker's two-product, by Veltkamp's split), 0 where a factor or the product is too large
    or too small for the split to be exact. Raised to a power ``m``, ``x`` alone is off by
    ``m`` times its rounding error (up to 3e-12 at ``m = 28709``); ``x^m exp(m rel)`` is not."""
    rate = np.asarray(rate, dtype=float)
    with np.errstate(over="ignore", under="ignore", invalid="ignore"):
        err = two_product_error(c, rate, x)
        ax = np.abs(x)
        safe = ((abs(c) < _SPLIT_SAFE) & (np.abs(rate) < _SPLIT_SAFE)
                & (ax >= _PRODUCT_SAFE[0]) & (ax < _PRODUCT_SAFE[1]))
        return np.where(safe, err / np.where(safe, x, 1.0), 0.0)


#: Below this exponent the product's rounding, raised to it, costs at most a few ulps, and
#: :func:`_log_product` leaves it out (it took Cross and Carreau 1.4-1.8 times as long).
_EXACT_PRODUCT_ABOVE = 2.0


def _log_product(c: float, rate, exponent: float = 1.0):
    """``(c rate, ln(c rate), rel)`` for ``c >= 0`` and positive rates, the product to be
    raised to ``exponent``: above :data:`_EXACT_PRODUCT_ABOVE` the logarithm is that of the
    exact product (its rounding error ``rel``, :func:`_product_error`, added back; else
    ``rel = 0.0``), and it is ``ln c + ln rate`` where the product overflows or underflows (a
    time constant of 1e7 s at a rate of 1e303/s)."""
    with np.errstate(over="ignore", under="ignore", divide="ignore"):
        x = c * np.asarray(rate, dtype=float)
        log_x = np.log(x)
        rel = 0.0
        if exponent > _EXACT_PRODUCT_ABOVE:
            rel = _product_error(c, rate, x)
            log_x += rel
        if c > 0.0:
            off = ~_normal(x) | (x == 0.0)
            if off.any():
                log_x[off] = math.log(c) + np.log(rate[off])
    return x, log_x, rel


#: The largest ``|q|`` that :func:`_product_power` takes: the mantissa's power ``m^q``, ``m`` in
#: [1/4, 1), stays a normal float.
_POWER_SAFE = 64.0
_LN2 = math.log(2.0)


def _product_power(c: float, rate, q: float, q_lo: float = 0.0, *, scaled: bool = False):
    """``(c rate)^(q + q_lo)`` [1] for ``c > 0``, positive finite ``rate`` (an array),
    ``|q| <= 64`` and ``|q_lo| <= ulp(q)``, to a few ulps wherever it is a float, also where
    ``c rate`` overflows or underflows (a rate of 1.7e308 times 10 s).

    ``q_lo`` is what an exponent such as ``n - 1`` lost to rounding: at ``|ln(c rate)|`` up
    to 745 that loss would cost ``|q_lo ln(c rate)|``, up to 40 ulps.

    ``exp(q ln(c rate))`` would multiply the rounding of the logarithm by ``|q ln(c rate)|``
    (up to 700 ulps); instead ``c rate = m 2^e`` by the exact mantissas and exponents
    (:func:`numpy.frexp`), ``m = m_c m_r`` in [1/4, 1) with its rounding error from a
    two-product, and ``e q = t + t_err`` exactly (a two-product again), so
    ``(c rate)^q = m^q 2^(t - floor t) exp(q dm/m + t_err ln 2) 2^floor(t)``: each factor
    to an ulp, the last one an exact scaling (:func:`numpy.ldexp`). With ``scaled``, that
    scaling is left to the caller: ``(y, k)``, the power being ``y 2^k``, ``y`` a normal float
    (within ``2^+-130``) even where the power is not.
    """
    mc, ec = math.frexp(c)
    mr, er = np.frexp(rate)
    m = mc * mr
    dm = two_product_error(mc, mr, m)           # mantissas: no overflow, no underflow
    e = (er + ec).astype(float)
    t = e * q
    with np.errstate(over="ignore", under="ignore", invalid="ignore"):
        t_err = two_product_error(e, q, t)
        # (below 2^-969 the split is not exact, and exp(t_err ln 2) = 1 there anyway)
        t_err = np.where(np.abs(t) > 2.0 ** -900, t_err, 0.0)
        k = np.floor(t)
        log_x = np.log(m) + _LN2 * e  # to a relative 1e-16: it only multiplies q_lo
        y = m**q * np.exp2(t - k) * np.exp(q * (dm / m) + _LN2 * t_err + q_lo * log_x)
        k = np.clip(k, -3000, 3000).astype(np.int64)
        return (y, k) if scaled else np.ldexp(y, k)


def _scaled_term(c: float, weight, weight_exp, rate=None):
    """``c weight 2^weight_exp`` (times ``rate``) by mantissas and exponents: one rounding
    per product and an exact scaling, where the product or a factor leaves the floats."""
    mc, ec = math.frexp(c)
    mw, ew = np.frexp(weight)
    mant, expo = mc * mw, ew + ec + weight_exp
    if rate is not None:
        mr, er = np.frexp(rate)
        mant, expo = mant * mr, expo + er
    return np.ldexp(mant, np.clip(expo, -3000, 3000))


def _minus_one_error(n: float) -> float:
    """``(n - 1) - fl(n - 1)``, exactly (Knuth's two-sum)."""
    s = n - 1.0
    b = s - n
    return (n - (s - b)) + (-1.0 - b)


def _scaled_power(k: float, rate, n: float):
    """``k rate^n`` on positive rates: 0 for ``k = 0`` (not ``0 * inf``), and from logs where
    ``rate^n`` or the product overflows or underflows (a consistency of 1e-6 with
    ``rate^n = 1e310``, or a subnormal stress at a small rate); directly, to the last digit,
    everywhere else."""
    if k == 0.0:
        return np.zeros(np.shape(rate))
    with np.errstate(over="ignore", under="ignore"):
        power = np.asarray(rate, dtype=float) ** n
        out = k * power
        off = ~(_normal(power) & _normal(out)) | (out == 0.0)
        if off.any():
            out[off] = np.exp(math.log(k) + n * np.log(rate[off]))
    return out


def _between(low: float, high: float, weight, log_weight, rate=None, weight_exp=None):
    """``(low + (high - low) w)``, times ``rate`` where one is given, for ``low <= high`` and a
    weight ``w >= 0`` (``log_weight`` its logarithm): a sum of non-negative terms, so no digits
    are lost however far apart the two plateaus are. Directly where every step is a normal
    float; where one overflows or underflows (a weight of 1e-320, or a viscosity beyond the
    floats whose stress is not) from ``weight_exp``, the weight then being
    ``weight 2^weight_exp`` with ``weight`` a normal float (an exact scaling, to an ulp), or
    else from logs (whose rounding ``exp`` multiplies by the size of the logarithm)."""
    with np.errstate(over="ignore", under="ignore", invalid="ignore", divide="ignore"):
        mantissa = np.asarray(weight, dtype=float)
        weight = mantissa if weight_exp is None else np.ldexp(mantissa, weight_exp)
        term = (high - low) * weight
        out = low + term
        if rate is not None:
            out = out * rate
        # Below the normal floats, zeros included, the sum is taken again from logs (a zero
        # there may be an underflow); so is every weight or term that left them.
        off = ~(out >= _TINY) | np.isinf(out)
        if high > low:
            nonzero = log_weight > -np.inf
            off |= (np.isinf(weight) | np.isinf(term)
                    | (nonzero & ((weight < _TINY) | (term < _TINY))))
        if off.any():
            base = low if rate is None else low * rate[off]
            log_scale = 0.0 if rate is None else np.log(rate[off])
            out[off] = base + (np.exp(math.log(high - low) + log_weight[off] + log_scale)
                               if high > low else 0.0)
            if high > low and weight_exp is not None:
                exact = off & _normal(mantissa) & (mantissa > 0.0)
                if exact.any():
                    base = low if rate is None else low * rate[exact]
                    out[exact] = base + _scaled_term(high - low, mantissa[exact],
                                                     weight_exp[exact],
                                                     None if rate is None else rate[exact])
    return out


class CassonCurve(FlowCurve):
    """Casson's flow curve (2.1), which Lapasin et al. fitted to solder paste.

    .. math::

        \\sqrt{\\tau} = \\sqrt{\\tau_0} + \\sqrt{\\eta_\\infty \\dot\\gamma}, \\qquad
        \\eta = \\frac{\\tau}{\\dot\\gamma}
              = \\left(\\sqrt{\\tau_0/\\dot\\gamma} + \\sqrt{\\eta_\\infty}\\right)^2

    ``tau_0`` is the yield stress (the stress as ``gamma_dot -> 0``) and ``eta_inf`` the
    viscosity as ``gamma_dot -> infinity`` (thesis 2.1.2). The apparent viscosity is infinite
    at rest (``viscosity(0) = inf``) and falls as ``tau_0/gamma_dot`` at low rates.

    Parameters
    ----------
    yield_stress : float [Pa]
        ``tau_0 >= 0``; 0 gives a Newtonian fluid of viscosity ``eta_inf``.
    infinite_shear_viscosity : float [Pa s]
        ``eta_inf >= 0``.

    References
    ----------
    N. Casson, "A flow equation for pigment-oil suspensions of the printing ink type", in
    Rheology of Disperse Systems, Pergamon (1959) 84-104.
    R. Lapasin, "Rheological characterization of solder pastes", J. Electronic Materials 23
    (1994) 525.

    Examples
    --------
    >>> curve = CassonCurve(yield_stress=100.0, infinite_shear_viscosity=4.0)
    >>> curve.shear_stress(25.0)      # (10 + 10)^2
    400.0
    >>> curve.viscosity(0.0)
    inf
    """

    name = "casson"
    summary = "Casson (1959) sqrt(tau) = sqrt(tau_0) + sqrt(eta_inf gamma_dot) (2.1)"
    references = ("Casson (1959)", "Lapasin (1994), J. Electronic Materials 23, 525",
                  "thesis (2.1)")
    parameters = (_YIELD, _ETA_INF)
    shadowed_parameters = ("yield_stress",)  # read through the property below

    def _shear_stress(self, rate):
        # sqrt(eta) sqrt(rate): the product eta rate may overflow or underflow where its root
        # does not.
        return (math.sqrt(self.yield_stress)
                + math.sqrt(self.infinite_shear_viscosity) * np.sqrt(rate)) ** 2

    def _viscosity(self, rate):
        return (np.sqrt(self.yield_stress / rate) + math.sqrt(self.infinite_shear_viscosity)) ** 2

    @property
    def yield_stress(self) -> float:  # type: ignore[override]
        return self._params["yield_stress"]

    @property
    def zero_shear_viscosity(self) -> float:  # type: ignore[override]
        return math.inf if self.yield_stress > 0 else self.infinite_shear_viscosity

    def kinks(self) -> tuple[float, ...]:
        return (0.0,) if self.yield_stress > 0 else ()


class HerschelBulkleyCurve(FlowCurve):
    """The Herschel–Bulkley flow curve: a yield stress plus a power law.

    .. math::

        \\tau = \\tau_0 + K \\dot\\gamma_1 \\left(\\frac{\\dot\\gamma}{\\dot\\gamma_1}\\right)^n,
        \\qquad \\dot\\gamma_1 = 1\\ \\mathrm{s^{-1}}

    Parameters
    ----------
    yield_stress : float [Pa]
        ``tau_0 >= 0``; 0 gives the power law.
    consistency : float [Pa s]
        ``K >= 0``, the power-law viscosity at 1/s.
    power_law_index : float [1]
        ``n > 0``.

    References
    ----------
    W. H. Herschel and R. Bulkley, "Konsistenzmessungen von Gummi-Benzollösungen",
    Kolloid-Zeitschrift 39 (1926) 291-300.

    Examples
    --------
    >>> HerschelBulkleyCurve(yield_stress=50.0, consistency=10.0, power_law_index=0.5) \\
    ...     .shear_stress([-4.0, 0.0, 4.0]).tolist()
    [-70.0, 0.0, 70.0]
    """

    name = "herschel-bulkley"
    summary = "Herschel-Bulkley (1926) tau = tau_0 + K gamma_dot^n"
    references = ("Herschel & Bulkley (1926), Kolloid-Zeitschrift 39, 291",)
    parameters = (_YIELD, _K, _N)
    shadowed_parameters = ("yield_stress",)  # read through the property below

    def _shear_stress(self, rate):
        return self.yield_stress + _scaled_power(self.consistency, rate, self.power_law_index)

    def _viscosity(self, rate):
        return (self.yield_stress / rate
                + _scaled_power(self.consistency, rate, self.power_law_index - 1.0))

    @property
    def yield_stress(self) -> float:  # type: ignore[override]
        return self._params["yield_stress"]

    @property
    def zero_shear_viscosity(self) -> float:  # type: ignore[override]
        if self.yield_stress > 0:
            return math.inf
        if self.consistency == 0 or self.power_law_index > 1.0:
            return 0.0
        return self.consistency if self.power_law_index == 1.0 else math.inf

    def kinks(self) -> tuple[float, ...]:
        smooth = self.yield_stress == 0 and (
            self.consistency == 0 or self.power_law_index == 1.0)
        return () if smooth else (0.0,)


class PowerLawCurve(FlowCurve):
    """The Ostwald–de Waele power law.

    .. math::

        \\tau = K \\dot\\gamma_1 \\left(\\frac{\\dot\\gamma}{\\dot\\gamma_1}\\right)^n, \\qquad
        \\eta = K \\left(\\frac{\\dot\\gamma}{\\dot\\gamma_1}\\right)^{n-1}

    The viscosity at rest is ``inf`` for ``n < 1`` (shear thinning), ``K`` for ``n = 1`` and
    ``0`` for ``n > 1`` (shear thickening).

    Parameters
    ----------
    consistency : float [Pa s]
        ``K >= 0``, the viscosity at 1/s.
    power_law_index : float [1]
        ``n > 0``.

    References
    ----------
    W. Ostwald, Kolloid-Zeitschrift 36 (1925) 99-117; A. de Waele, J. Oil Colour Chem. Assoc.
    6 (1923) 33-88.

    Examples
    --------
    >>> PowerLawCurve(consistency=2.0, power_law_index=0.5).shear_stress(16.0)
    8.0
    """

    name = "power-law"
    summary = "Ostwald-de Waele power law tau = K gamma_dot^n"
    references = ("Ostwald (1925)", "de Waele (1923)")
    parameters = (Parameter("consistency", 1000.0, "Pa s", _K.description, low=0.0), _N)

    def _shear_stress(self, rate):
        return _scaled_power(self.consistency, rate, self.power_law_index)

    def _viscosity(self, rate):
        return _scaled_power(self.consistency, rate, self.power_law_index - 1.0)

    @property
    def zero_shear_viscosity(self) -> float:  # type: ignore[override]
        if self.consistency == 0 or self.power_law_index > 1.0:
            return 0.0
        return self.consistency if self.power_law_index == 1.0 else math.inf

    def kinks(self) -> tuple[float, ...]:
        return () if self.power_law_index == 1.0 or self.consistency == 0 else (0.0,)


class NewtonianCurve(FlowCurve):
    """A Newtonian liquid: ``tau = eta gamma_dot`` (the flux/vehicle of a paste).

    Parameters
    ----------
    viscosity : float [Pa s]
        ``eta >= 0``.

    Examples
    --------
    >>> NewtonianCurve(viscosity=2.0).shear_stress(-3.0)
    -6.0
    """

    name = "newtonian"
    summary = "Newtonian liquid tau = eta gamma_dot"
    references = ("Newton (1687)",)
    parameters = (Parameter("viscosity", 100.0, "Pa s", "the constant viscosity eta", low=0.0),)
    shadowed_parameters = ("viscosity",)  # FlowCurve.viscosity is the public method

    def _shear_stress(self, rate):
        return self._params["viscosity"] * rate

    def _viscosity(self, rate):
        return np.full(np.shape(rate), self._params["viscosity"])

    @property
    def zero_shear_viscosity(self) -> float:  # type: ignore[override]
        return self._params["viscosity"]

    def kinks(self) -> tuple[float, ...]:
        return ()


class CrossCurve(FlowCurve):
    """Cross's flow curve between two Newtonian plateaus.

    .. math::

        \\eta = \\eta_\\infty + \\frac{\\eta_0 - \\eta_\\infty}{1 + (\\lambda\\dot\\gamma)^m},
        \\qquad \\tau = \\eta \\dot\\gamma

    Accurate at both ends: the fractions ``1/(1 + x^m)`` and ``x^m/(1 + x^m)``
    (``x = lambda gamma_dot``) are taken directly, and from ``log x`` (``numpy.logaddexp``)
    where ``x`` or ``x^m`` would leave the floats, and the viscosity is summed up from the
    lower plateau (positive terms only),
    so a shear-thickening curve (``eta_0 < eta_inf``) loses no digits near ``eta_0`` either.

    Parameters
    ----------
    zero_shear_viscosity : float [Pa s]
        ``eta_0 >= 0``, the low-rate plateau.
    infinite_shear_viscosity : float [Pa s]
        ``eta_inf >= 0``, the high-rate plateau.
    time_constant : float [s]
        ``lambda >= 0``.
    rate_exponent : float [1]
        ``m > 0``.

    References
    ----------
    M. M. Cross, "Rheology of non-Newtonian fluids: a new flow equation for pseudoplastic
    systems", J. Colloid Science 20 (1965) 417-437.

    Examples
    --------
    >>> c = CrossCurve(zero_shear_viscosity=100.0, infinite_shear_viscosity=0.0,
    ...                time_constant=1.0, rate_exponent=1.0)
    >>> c.viscosity(1.0), c.viscosity(0.0)
    (50.0, 100.0)
    """

    name = "cross"
    summary = "Cross (1965) eta = eta_inf + (eta_0 - eta_inf)/(1 + (lambda gamma_dot)^m)"
    references = ("Cross (1965), J. Colloid Sci. 20, 417",)
    shadowed_parameters = ("zero_shear_viscosity",)  # read through the property below
    parameters = (_ETA_0, _ETA_INF_CC, _LAMBDA,
                  Parameter("rate_exponent", 1.0, "1", "exponent m of the rate", low=0.0,
                            low_inclusive=False))

    def _viscosity(self, rate, times=None):
        # The curve is written from its lower plateau up (positive terms only, whichever
        # plateau is lower), with the weights 1/(1 + x^m) and x^m/(1 + x^m) = 1/(1 + x^-m)
        # directly, and from log x (no overflow of x^m) where they leave the normal floats.
        eta_0, eta_inf = self.zero_shear_viscosity, self.infinite_shear_viscosity
        m = self.rate_exponent
        x, log_x, rel = _log_product(self.time_constant, rate, m)
        with np.errstate(divide="ignore", over="ignore", under="ignore", invalid="ignore"):
            m_log_x = m * log_x
            normal = _normal(x) & (x > 0.0)
            x_m = np.where(normal, x, np.inf) ** m
            beyond = ~normal  # lambda rate left the floats (or is 0): x^m from its log
            if m > _EXACT_PRODUCT_ABOVE:
                # x^m of the exact product: lambda rate's rounding error, raised to m, is m
                # times as large in x^m (rel = 0 where lambda rate is exact). Where m rel is
                # not small (m > 1e15), x^m is a float only for x within 1e-13 of 1, and it
                # is taken from the logarithm (no 0 * inf).
                m_rel = m * rel
                x_m *= np.exp(m_rel)
                beyond |= ~(np.abs(m_rel) < 0.5)
            x_m[beyond] = np.exp(m_log_x[beyond])
            if eta_0 >= eta_inf:
                return _between(eta_inf, eta_0, 1.0 / (1.0 + x_m),
                                -np.logaddexp(0.0, m_log_x), times)
            return _between(eta_0, eta_inf, 1.0 / (1.0 + 1.0 / x_m),
                            -np.logaddexp(0.0, -m_log_x), times)

    def _shear_stress(self, rate):
        return self._viscosity(rate, times=rate)

    @property
    def zero_shear_viscosity(self) -> float:  # type: ignore[override]
        return self._params["zero_shear_viscosity"]

    def kinks(self) -> tuple[float, ...]:
        smooth = (_even_integer(self.rate_exponent) or self.time_constant == 0
                  or self._params["zero_shear_viscosity"] == self.infinite_shear_viscosity)
        return () if smooth else (0.0,)


class CarreauCurve(FlowCurve):
    """Carreau's flow curve, with Yasuda's exponent ``a`` (``a = 2``: Carreau's own).

    .. math::

        \\eta = \\eta_\\infty + (\\eta_0 - \\eta_\\infty)
               \\left[1 + (\\lambda\\dot\\gamma)^a\\right]^{(n-1)/a},
        \\qquad \\tau = \\eta\\dot\\gamma

    The bracket ``f`` is never ``exp`` of a large logarithm (which would multiply the
    logarithm's rounding by its size, 400 ulps at a rate of 1.7e308/s): ``y = (lambda
    gamma_dot)^a`` comes from the exact mantissa and exponent of ``lambda gamma_dot``, then
    ``f = exp((n-1)/a log1p(y))`` for ``y <= 1`` and ``f = (lambda gamma_dot)^(n-1)
    exp((n-1)/a log1p(1/y))`` above, with the scale kept apart as a power of two, so that
    nothing overflows where the factor is representable, nor underflows on the way, and
    nothing is lost as ``lambda gamma_dot -> 0``. A shear-thickening curve (``eta_0 <
    eta_inf``, allowed for ``n <= 1`` only: with ``n > 1`` its viscosity would turn negative)
    is summed from ``eta_0`` up, with ``1 - f`` from ``expm1``, so no digits are lost there
    either. Measured against mpmath over rates from 5e-324/s to 1.7e308/s: within 2 ulps for
    ``a`` in {0.5, 2} (viscosity and stress), 4 ulps at ``a = 0.1``: the rounding of ``y`` is
    multiplied by ``|n - 1|/a``. Outside ``2^-60 <= a <= 64``, ``|n - 1| <= 64`` the bracket
    is taken from its logarithm, and its error grows with ``|ln f|`` (about ``|ln f|`` ulps).

    Parameters
    ----------
    zero_shear_viscosity : float [Pa s]
        ``eta_0 >= 0``.
    infinite_shear_viscosity : float [Pa s]
        ``eta_inf >= 0``.
    time_constant : float [s]
        ``lambda >= 0``.
    power_law_index : float [1]
        ``n > 0``; the viscosity falls as ``gamma_dot^(n-1)`` between the plateaus.
    yasuda_exponent : float [1]
        ``a > 0``, the sharpness of the transition (2 for Carreau's curve).

    References
    ----------
    P. J. Carreau, "Rheological equations from molecular network theories", Trans. Soc.
    Rheology 16 (1972) 99-127.
    K. Yasuda, R. C. Armstrong and R. E. Cohen, "Shear flow properties of concentrated
    solutions of linear and star branched polystyrenes", Rheol. Acta 20 (1981) 163-178.

    Examples
    --------
    >>> c = CarreauCurve(zero_shear_viscosity=100.0, infinite_shear_viscosity=0.0,
    ...                  time_constant=1.0, power_law_index=0.0)
    >>> round(float(c.viscosity(1.0)), 12)     # 100 / sqrt(2)
    70.710678118655
    """

    name = "carreau"
    summary = ("Carreau(-Yasuda) eta = eta_inf + (eta_0 - eta_inf)"
               "(1 + (lambda gamma_dot)^a)^((n-1)/a)")
    references = ("Carreau (1972), Trans. Soc. Rheol. 16, 99",
                  "Yasuda, Armstrong & Cohen (1981), Rheol. Acta 20, 163")
    shadowed_parameters = ("zero_shear_viscosity",)  # read through the property below
    parameters = (_ETA_0, _ETA_INF_CC, _LAMBDA,
                  Parameter("power_law_index", 0.3, "1", _N.description, low=0.0),
                  Parameter("yasuda_exponent", 2.0, "1", "exponent a of the transition (2: "
                            "Carreau)", low=0.0, low_inclusive=False))
    fit_parameters: ClassVar[tuple[str, ...]] = (
        "zero_shear_viscosity", "infinite_shear_viscosity", "time_constant", "power_law_index")

    def _check_parameters(self) -> None:
        eta_0, eta_inf = self._params["zero_shear_viscosity"], self._params["infinite_shear_viscosity"]
        n = self._params["power_law_index"]
        if n > 1.0 and eta_0 < eta_inf:
            raise ParameterError(
                f"{self._owner()}: zero_shear_viscosity = {eta_0!r} Pa s is below "
                f"infinite_shear_viscosity = {eta_inf!r} Pa s with power_law_index = {n!r} > 1: "
                "the bracket grows without bound, so the viscosity would turn negative at high "
                "shear rates. Use power_law_index <= 1 (a shear-thickening curve between the two "
                "plateaus), or zero_shear_viscosity >= infinite_shear_viscosity.")

    def _log_factor(self, log_x):
        """``ln [1 + (lambda rate)^a]^((n-1)/a)``, from ``log_x = ln(lambda rate)``; 0 (a
        factor of 1) where ``lambda rate = 0`` or ``n = 1``, however small ``a`` is."""
        a, n = self.yasuda_exponent, self.power_law_index
        if n == 1.0:
            return np.zeros(np.shape(log_x))
        with np.errstate(divide="ignore", over="ignore"):
            # (ln(1 + x^a))/a first: (n - 1)/a alone may overflow where the bracket is 0.
            return (n - 1.0) * (np.logaddexp(0.0, a * log_x) / a)

    def _accurate_path(self) -> bool:
        """Whether :meth:`_scaled_factor` applies: ``lambda > 0``, ``n != 1``, ``2^-60 <= a
        <= 64`` and ``|n - 1| <= 64`` (the powers of :func:`_product_power`)."""
        a, n = self.yasuda_exponent, self.power_law_index
        return (self.time_constant > 0.0 and n != 1.0 and 2.0 ** -60 <= a <= _POWER_SAFE
                and abs(n - 1.0) <= _POWER_SAFE)

    def _scaled_factor(self, rate, log_x):
        """``(f, k, ln f, g, g_k, small)``: ``f 2^k = [1 + y]^((n-1)/a)``, ``y = (lambda
        rate)^a``, with ``f`` a normal float, and ``g 2^g_k = ln(1 + y)/a`` where ``small``
        (``y <= 1``).

        ``exp(ln f)`` alone would carry the rounding of ``ln f`` times ``|ln f|`` (400 ulps at
        ``|ln f| = 500``, a rate of 1.7e308/s). Instead ``y`` is taken to a few ulps from the
        exact scaling of ``lambda rate`` (:func:`_product_power`); then
        ``f = exp((n-1) ln(1 + y)/a)`` where ``y <= 1`` (an exponent of at most
        ``|n-1|/a ln 2``), and ``f = (lambda rate)^(n-1) exp((n-1) ln(1 + 1/y)/a)`` above,
        the power again from :func:`_product_power`, with the rounding of ``n - 1`` added
        back. No large logarithm is exponentiated, and nothing overflows or underflows on the
        way (``k`` carries the scale). ``ln f`` is for the sums that still go through logs.
        """
        a, n, lam = self.yasuda_exponent, self.power_law_index, self.time_constant
        log_f = self._log_factor(log_x)
        y_m, y_k = _product_power(lam, rate, a, scaled=True)
        y = np.ldexp(y_m, y_k)
        small = y <= 1.0
        f, k = np.exp(log_f), np.zeros(np.shape(y), dtype=np.int64)
        g = np.log1p(np.where(small, y, 0.0)) / a
        g_k = np.zeros_like(k)
        # below 2^-60, ln(1 + y) = y to the last bit: y's own scale, no underflow
        below = small & (y < 2.0 ** -60)
        g[below], g_k[below] = y_m[below] / a, y_k[below]
        log_f[small] = (n - 1.0) * np.ldexp(g[small], g_k[small])
        f[small] = np.exp(log_f[small])
        big = ~small
        if big.any():
            f_m, f_k = _product_power(lam, rate[big], n - 1.0, _minus_one_error(n), scaled=True)
            f[big] = f_m * np.exp((n - 1.0) * (np.log1p(1.0 / y[big]) / a))
            k[big] = f_k
        return f, k, log_f, g, g_k, small

    def _viscosity(self, rate, times=None):
        eta_0, eta_inf = self.zero_shear_viscosity, self.infinite_shear_viscosity
        n = self.power_law_index
        log_x = _log_product(self.time_constant, rate, self.yasuda_exponent)[1]
        with np.errstate(over="ignore", under="ignore", divide="ignore", invalid="ignore"):
            accurate = self._accurate_path()
            if accurate:
                f, k, log_f, g, g_k, small = self._scaled_factor(rate, log_x)
            else:
                log_f = self._log_factor(log_x)
                f, k = np.exp(log_f), None
            if eta_0 >= eta_inf:  # eta_inf + (eta_0 - eta_inf) f
                return _between(eta_inf, eta_0, f, log_f, times, weight_exp=k)
            # eta_0 < eta_inf and n <= 1 (checked): eta_0 + (eta_inf - eta_0)(1 - f)
            rest = -np.expm1(log_f)
            rest_k = None
            if accurate:
                # 1 - f = (1 - n) ln(1 + y)/a to the last bit where |ln f| < 2^-60: scaled
                rest_k = np.zeros_like(k)
                linear = small & (np.abs(log_f) < 2.0 ** -60)
                m_n, e_n = math.frexp(1.0 - n)
                rest[linear], rest_k[linear] = m_n * g[linear], g_k[linear] + e_n
            log_rest = np.log(rest) if rest_k is None else np.log(rest) + _LN2 * rest_k
            # 1 - f below the normal floats: ln(1 - f) = ln(-ln f) = ln(1 - n) + ln(z) - ln(a),
            # z = ln(1 + x^a), and ln z = a ln x where z is below the normal floats. That
            # holds where ln f itself underflowed to 0 (lambda rate = 0.1 * 5e-324/s: lambda
            # rate and ln f are 0 in floats, 1 - f is not), so the test is on ln x, not on
            # ln f: 1 - f is exactly 0 only where lambda rate is (ln x = -inf) or n = 1.
            # (A huge a makes 1 - f tiny where x^a is not: a = 1e308 at x = 1, z = ln 2.)
            a = self.yasuda_exponent
            tiny = (~(_normal(rest) & (rest > 0.0)) & (log_x > -np.inf)
                    & (self.power_law_index != 1.0))
            if tiny.any():
                a_log_x = a * log_x[tiny]
                z = np.logaddexp(0.0, a_log_x)
                log_z = np.where(z >= _TINY, np.log(np.maximum(z, _TINY)), a_log_x)
                log_rest[tiny] = math.log1p(-self.power_law_index) + log_z - math.log(a)
            return _between(eta_0, eta_inf, rest, log_rest, times, weight_exp=rest_k)

    def _shear_stress(self, rate):
        # With n > 1 the viscosity may overflow where the stress, eta rate, does not: the
        # rate goes into the logs too.
        return self._viscosity(rate, times=rate)

    @property
    def zero_shear_viscosity(self) -> float:  # type: ignore[override]
        return self._params["zero_shear_viscosity"]

    def kinks(self) -> tuple[float, ...]:
        smooth = (_even_integer(self.yasuda_exponent) or self.time_constant == 0
                  or self.power_law_index == 1.0
                  or self._params["zero_shear_viscosity"] == self.infinite_shear_viscosity)
        return () if smooth else (0.0,)
