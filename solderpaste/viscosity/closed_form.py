r"""Closed-form viscosity models of suspensions of rigid spheres (thesis section 6.1).

Every model is a :class:`~solderpaste.core.viscosity.ViscosityModel`: the base class validates
and broadcasts ``phi`` and ``phi_m``, applies the error policy and wraps xarray objects; the
classes here implement only the kernels, on float arrays already inside the domain.

Numerics common to the kernels
------------------------------
* ``1 - phi/phi_m`` is always the exact difference
  :func:`~solderpaste.core.viscosity.one_minus_ratio` and ``ln(1 - phi/phi_m)`` is
  :func:`~solderpaste.core.viscosity.log1m_ratio`, so every model keeps full relative
  accuracy as ``phi -> phi_m``.
* ``1 - u^(1/3)`` (Frankel–Acrivos, Sengun) is ``(1 - u)/(1 + c + c^2)`` with
  ``c = u^(1/3)``: the numerator is the exact difference and the denominator a sum of
  positive terms, so there is no cancellation at either end and no branch.
* Power laws are evaluated directly (``np.power``), not as ``exp`` of their logarithm: their
  condition number with respect to the exactly computed base is the exponent (order one),
  while ``exp(log)`` would multiply the error of the logarithm by ``|ln eta_r|``. Where the
  exponent is huge (``[eta] phi_m``, ``[eta]/k``, ``3.3 phi_m`` beyond 32, e.g. ``1e300``)
  and ``ln eta_r`` is not, the power multiplied the rounding of its base (``1 + t`` loses
  ``t`` below 1e-16) into a wrong ``eta_r`` (1 where it is ``e``): there ``exp`` of the log
  kernel is taken instead (:func:`_exp_where_power_loses`).
* Models whose ``eta_r`` is an exponential (Arrhenius, Mooney, modified-n) use ``exp`` of the
  accurate logarithm, which overflows to ``inf`` only where ``ln eta_r`` exceeds
  ``ln(max float64) = 709.78``; ``log_relative_viscosity`` stays finite there.
* At extreme parameters (1e300, 1e-300, the largest float) no log kernel forms a quantity
  beyond the floats before taking its logarithm: where ``C u/(1 - u)`` (Chong),
  ``R phi/(1 - u)`` (Storms), ``C_1 (3 pi/8) c B`` (Sengun) or a power series' partial sums
  overflow, the logarithm is taken of the factors (``ln C + ln phi - ln(1 - u)``, or of the
  series scaled by a power of two), and where a product underflows into the subnormals it is
  taken scaled (:func:`_product`; also the coefficient ``[eta] phi_m`` or ``[eta]/k`` of
  Krieger-Dougherty, Ball-Richmond and Sudduth where it is subnormal, below 2.2e-308:
  :func:`_coefficient_times`). The points mended are found from the floating-point
  flags, free on the ordinary path, and chosen per point: ordinary inputs give the plain
  formulas bit for bit. ``1 - k phi`` stays error-free up to ``k`` = the largest float.
  Measured against mpmath over parameters 1e-300 to the largest float, ``phi_m`` from 1e-300
  to 1 and ``phi`` from 0 to ``phi_m (1 - 1e-15)``: ``ln eta_r`` within 15 eps (modified-n,
  n = 2 near ``phi_m``; the others 2 eps), ``inf`` only where it is beyond the floats, and no
  numpy warning (``tests/test_log_kernels_extreme.py``). ``eta_r`` of Storms,
  Krieger-Dougherty and Ball-Richmond over the same grid: within 4 eps
  ``max(1, ln eta_r)``.
"""

from __future__ import annotations

import functools
import math
from typing import ClassVar

import numpy as np

from solderpaste.core.errors import ParameterError
from solderpaste.core.floats import two_product_error
from solderpaste.core.parameters import Parameter
from solderpaste.core.viscosity import ViscosityModel, log1m_ratio, one_minus_ratio

__all__ = [
    "EinsteinModel", "ArrheniusModel", "BallRichmondModel", "MooneyModel",
    "KriegerDoughertyModel", "MaronPierceModel", "FrankelAcrivosModel",
    "SengunProbsteinModel", "ModifiedNModel", "ChongModel", "StormsModel", "ThomasModel",
    "PowerSeriesModel",
]

_THESIS = ("Modelling and computer simulation of the behaviour of solder paste in stencil "
           "printing for surface mount assembly (PhD thesis), section 6.1")
_EINSTEIN = ("Einstein, A. (1906) Eine neue Bestimmung der Moleküldimensionen, Ann. Phys. 19, "
             "289-306; correction (1911) Ann. Phys. 34, 591-592, doi:10.1002/andp.19113390313")
_BALL = ("Ball, R. C. and Richmond, P. (1980) Dynamics of colloidal dispersions, Phys. Chem. "
         "Liq. 9, 99-116, doi:10.1080/00319108008084770")
_KD = ("Krieger, I. M. and Dougherty, T. J. (1959) A mechanism for non-Newtonian flow in "
       "suspensions of rigid spheres, Trans. Soc. Rheol. 3, 137-152, doi:10.1122/1.548848")
_SUDDUTH = ("Sudduth, R. D. (1993) A generalized model to predict the viscosity of solutions "
            "with suspended particles. I, J. Appl. Polym. Sci. 48, 25-36, "
            "doi:10.1002/app.1993.070480104")
_MOONEY = ("Mooney, M. (1951) The viscosity of a concentrated suspension of spherical "
           "particles, J. Colloid Sci. 6, 162-170, doi:10.1016/0095-8522(51)90036-0")
_SHAPIRO = ("Shapiro, A. P. and Probstein, R. F. (1992) Random packings of spheres and fluidity "
            "limits of monodisperse and bidisperse suspensions, Phys. Rev. Lett. 68, 1422-1425, "
            "doi:10.1103/PhysRevLett.68.1422")


def _intrinsic(default: float = 2.5) -> Parameter:
    return Parameter("intrinsic_viscosity", default, "1",
                     "intrinsic viscosity [eta] of the particles (2.5 for rigid spheres)",
                     low=0.0, low_inclusive=False)


def _kernel(func):
    """Run a kernel on 1-element arrays when ``phi`` is 0-d, so that kernels can work in
    place (``out=``) without meeting numpy scalars, and give the 0-d shape back."""

    @functools.wraps(func)
    def wrapper(self, phi, phi_m):
        if np.ndim(phi) == 0:
            pm = None if phi_m is None else np.reshape(phi_m, (1,))
            return np.reshape(func(self, np.reshape(phi, (1,)), pm), ())
        return func(self, phi, phi_m)

    return wrapper


def _cube_root_beta(phi, phi_m):
    """``(c, beta)`` with ``c = (phi/phi_m)^(1/3)`` and ``beta = c/(1 - c)``.

    ``1 - c = (1 - u)/(1 + c + c^2)``: the exact difference over a sum of positive terms, so
    ``beta`` keeps full relative accuracy both as ``u -> 0`` and as ``u -> 1``.
    """
    c = np.cbrt(phi / phi_m)
    beta = c * (1.0 + c * (1.0 + c))
    beta /= one_minus_ratio(phi, phi_m)
    return c, beta


#: Beyond this crowding factor Veltkamp's split of ``k`` nears overflow (``2^995``):
#: :func:`_one_minus_product` scales ``k`` and ``phi`` by powers of two first.
_HUGE_FACTOR = 2.0 ** 900


def _one_minus_product(k: float, phi):
    """``1 - k*phi`` to full relative accuracy, also as ``k*phi -> 1``.

    The product is split error-free (Dekker's two-product), ``k*phi = p + e`` exactly; then
    ``1 - p`` is exact by Sterbenz' lemma where ``p`` is in [1/2, 2] and the result is
    rounded once. A ``k`` beyond ``2^900`` (up to the largest float, where Veltkamp's split
    of ``k`` overflows and gave NaN) is split as ``(k 2^-500) (phi 2^500)``: both scalings
    are exact (``phi < 1/k`` is at most ``2^-900``, also in the subnormals), so the product
    and its error are those of ``k*phi``, bit for bit where both forms are exact.
    """
    if k > _HUGE_FACTOR:
        k, phi = math.ldexp(k, -500), np.ldexp(phi, 500)
    p = k * phi
    return (1.0 - p) - two_product_error(k, phi, p)


def _log1m_product(k: float, phi):
    """``ln(1 - k*phi)``: ``log1p`` when dilute, the error-free difference when dense."""
    p = k * phi
    with np.errstate(divide="ignore"):
        return np.where(p < 0.5, np.log1p(-p),
                        np.log(np.maximum(_one_minus_product(k, phi), 0.0)))


def _crowding_limit(k: float) -> float:
    """The smallest float ``x`` with ``1 - k*x <= 0`` exactly, i.e. the float rounding of
    ``1/k`` on the safe side: every ``phi`` below it has ``1 - k*phi > 0``."""
    x = 1.0 / k
    while _one_minus_product(k, x) > 0.0:
        x = math.nextafter(x, math.inf)
    while _one_minus_product(k, math.nextafter(x, -math.inf)) <= 0.0:
        x = math.nextafter(x, -math.inf)
    return x


#: The smallest normal float64: below it a result keeps fewer than 53 significant bits.
_TINY = float(np.finfo(float).tiny)


def _flagged(op, *args):
    """``(op(*args), flagged)``: a numpy operation's value, and whether the floating-point
    unit flagged it as overflowing (a result rounded to ``inf``) or underflowing (a result
    rounded into the subnormals or to 0, losing significant bits).

    numpy reads these flags after every operation anyway, so asking costs nothing on the
    ordinary path; a flagged operation is evaluated a second time, without the flags, and
    the kernel then mends the points where it matters. ``op`` must not work in place.
    """
    try:
        with np.errstate(over="raise", under="raise"):
            return op(*args), False
    except FloatingPointError:
        with np.errstate(over="ignore", under="ignore"):
            return op(*args), True


def _flagged_in_place(op, a, b) -> bool:
    """``op(a, b, out=a)``, and whether it was flagged as :func:`_flagged` says; where it was,
    ``a`` is left undefined and the caller starts again from scratch."""
    try:
        with np.errstate(over="raise", under="raise"):
            op(a, b, out=a)
    except FloatingPointError:
        return True
    return False


def _product(*factors, divisor=None):
    """The product of non-negative float arrays (over ``divisor``) with no intermediate
    overflow or underflow.

    The significands (``frexp``, in [1/2, 1)) are multiplied and the exponents added, so the
    result is scaled once, exactly, by ``ldexp`` at the end: it is within a few roundings of
    the true product wherever that is a normal float, and ``inf`` or 0 (or a subnormal)
    only where the true product is beyond the floats.
    """
    mant, expo = 1.0, 0
    for factor in factors:
        m, e = np.frexp(factor)
        mant = mant * m
        expo = expo + e
    if divisor is not None:
        m, e = np.frexp(divisor)
        mant = mant / m
        expo = expo - e
    with np.errstate(over="ignore", under="ignore"):
        return np.ldexp(mant, expo)


def _coefficient_times(eta: float, phi_m, k, x):
    """``a x`` for ``x >= 0``, with ``a = [eta] phi_m`` (``k`` None) or ``[eta]/k``: ``ln eta_r``
    of Krieger-Dougherty and Ball-Richmond (``x = -ln(1 - phi/phi_m)``, ``-ln(1 - k phi)``)
    and of Sudduth's (6.10) (``x`` its integral).

    Where ``a`` falls into the subnormals (below 2.2e-308: ``[eta] ~ 1e-300`` with a small
    ``phi_m``, or ``k`` near the largest float) it has lost significant bits, up to all of
    them; there the product is taken scaled (:func:`_product`), accurate wherever ``a x`` is
    a normal float. Elsewhere it is the plain product, bit for bit; ``inf`` only where
    ``a x`` itself is beyond the floats, without numpy's overflow warning.
    """
    a, flagged = _flagged(np.multiply, eta, phi_m) if k is None else _flagged(np.divide, eta, k)
    with np.errstate(over="ignore"):  # inf only where ln eta_r itself is beyond the floats
        out = a * x
    if flagged:  # a underflowed (it cannot overflow: phi_m <= 1, k >= 1)
        lost = np.broadcast_to(a < _TINY, out.shape) & (x > 0.0)
        if lost.any():
            if k is None:
                out[lost] = _product(eta, np.broadcast_to(phi_m, out.shape)[lost],
                                     np.broadcast_to(x, out.shape)[lost])
            else:
                out[lost] = _product(eta, np.broadcast_to(x, out.shape)[lost], divisor=k)
    return out


#: The exponent beyond which :func:`_exp_where_power_loses` looks at a power law's points.
_LARGE_EXPONENT = 32.0


def _exp_where_power_loses(model, out, a, phi, phi_m):
    """Mend ``out``, a power law's ``eta_r = base^(+-a)`` evaluated by ``np.power``, where
    ``exp(ln eta_r)`` is the more accurate: where ``a`` is large and ``ln eta_r`` is not.

    The power multiplies the rounding of its base (half an ulp: ``1 + t`` loses ``t`` below
    1e-16) by ``a``, a relative error of ``eta_r`` up to ``a eps/2`` (with ``a = 1e300`` and
    ``t = 1e-300``, ``1^a = 1`` where ``eta_r = e^(a t)``); ``exp`` of the log kernel (within
    2 eps, relative) errs by about ``(2 ln eta_r + 1/2) eps``. Where ``a > 32`` and
    ``a > 4 max(1, ln eta_r)`` the exp form is taken (the log kernel is evaluated at the
    points with ``a > 32`` only): ``eta_r`` is then within about ``max(17, 2 ln eta_r)``
    eps. Points with ``a <= 32`` (every ordinary parameter: ``[eta] phi_m``, ``[eta]/k``,
    ``3.3 phi_m`` are a few units) keep the plain power, bit for bit.
    """
    if out.size == 0 or np.max(a) <= _LARGE_EXPONENT:
        return out
    big = np.broadcast_to(a > _LARGE_EXPONENT, out.shape)
    at_pm = None if phi_m is None else np.broadcast_to(phi_m, out.shape)[big]
    log_eta = model._log_relative_viscosity(np.broadcast_to(phi, out.shape)[big], at_pm)
    better = np.broadcast_to(a, out.shape)[big] > 4.0 * np.maximum(log_eta, 1.0)
    mend = np.zeros(out.shape, dtype=bool)
    mend[big] = better
    with np.errstate(over="ignore"):  # inf where eta_r is beyond the floats
        out[mend] = np.exp(log_eta[better])
    return out


# -- dilute limits -------------------------------------------------------------------------------

class EinsteinModel(ViscosityModel):
    r"""Einstein's (1906, 1911) viscosity of an infinitely dilute suspension of spheres.

    .. math::

        \eta_r = 1 + [\eta]\,\phi \qquad \text{(thesis eq. 6.1)}

    A single isolated sphere raises the viscosity of the liquid linearly in the solid volume
    fraction; valid only for :math:`\phi \lesssim 0.02`, it is the limit every other model
    must meet as :math:`\phi \to 0`. Defined for :math:`0 \le \phi \le 1`; ``phi_m`` is not
    used.

    Parameters
    ----------
    intrinsic_viscosity : float [1], default 2.5
        :math:`[\eta]`, Einstein's 5/2 for rigid spheres; in (0, inf).

    References
    ----------
    .. [1] A. Einstein, "Eine neue Bestimmung der Moleküldimensionen", Ann. Phys. 19, 289–306
       (1906); correction Ann. Phys. 34, 591–592 (1911).
    .. [2] The thesis, section 6.1.1 A, eq. (6.1).

    Examples
    --------
    >>> EinsteinModel().relative_viscosity(0.1)
    1.25
    >>> round(EinsteinModel().log_relative_viscosity(1e-12), 20)
    2.5e-12
    """

    name: ClassVar[str] = "einstein"
    summary: ClassVar[str] = "Einstein (1911) dilute limit 1 + [eta] phi (6.1)"
    references: ClassVar[tuple[str, ...]] = (_EINSTEIN, _THESIS + ", eq. (6.1)")
    parameters: ClassVar[tuple[Parameter, ...]] = (_intrinsic(),)
    uses_max_packing: ClassVar[bool] = False

    @_kernel
    def _log_relative_viscosity(self, phi, phi_m):
        return np.log1p(self._params["intrinsic_viscosity"] * phi)

    @_kernel
    def _relative_viscosity(self, phi, phi_m):
        out = self._params["intrinsic_viscosity"] * phi
        out += 1.0
        return out


class ArrheniusModel(ViscosityModel):
    r"""Ball & Richmond's (1980) differential Einstein model, the "Arrhenius" form.

    Adding particles one small portion at a time to a suspension of viscosity
    :math:`\eta_s`, :math:`d\eta_s = \eta_s [\eta]\,d\phi` (6.6), integrates to

    .. math::

        \eta_r = \exp([\eta]\,\phi) \qquad \text{(thesis eq. 6.7)}

    It neglects crowding, so it has no divergence; it is Sudduth's form (6.10) with
    :math:`n = 0`. Defined for :math:`0 \le \phi \le 1`; ``phi_m`` is not used.

    Parameters
    ----------
    intrinsic_viscosity : float [1], default 2.5
        :math:`[\eta]`; in (0, inf).

    References
    ----------
    .. [1] R. C. Ball and P. Richmond, "Dynamics of colloidal dispersions", Phys. Chem. Liq.
       9, 99–116 (1980).
    .. [2] The thesis, section 6.1.1 A, eqs. (6.6), (6.7).

    Examples
    --------
    >>> round(ArrheniusModel().relative_viscosity(0.4), 12)  # e
    2.718281828459
    """

    name: ClassVar[str] = "arrhenius"
    summary: ClassVar[str] = "Arrhenius / Ball-Richmond differential Einstein exp([eta] phi) (6.7)"
    references: ClassVar[tuple[str, ...]] = (_BALL, _THESIS + ", eqs. (6.6), (6.7)")
    parameters: ClassVar[tuple[Parameter, ...]] = (_intrinsic(),)
    uses_max_packing: ClassVar[bool] = False

    @_kernel
    def _log_relative_viscosity(self, phi, phi_m):
        return self._params["intrinsic_viscosity"] * phi


# -- the power laws of Sudduth's family (6.10) ----------------------------------------------------

class CrowdingFactorMixin:
    """For models with an optional ``crowding_factor`` k: the viscosity diverges at
    ``phi = 1/k`` when k is set (phi_m is then not needed), else at ``phi_m``."""

    def _check_parameters(self) -> None:
        k = self._params["crowding_factor"]
        object.__setattr__(self, "_limit", None if k is None else _crowding_limit(k))

    def max_solid_fraction(self, phi_m):
        """``1/k`` [1] when ``crowding_factor`` is set (rounded so that ``1 - k phi > 0``
        below it), else ``phi_m``."""
        return phi_m if self._limit is None else self._limit

    def _needs_phi_m(self) -> bool:
        return self._limit is None


class BallRichmondModel(CrowdingFactorMixin, ViscosityModel):
    r"""Ball & Richmond's (1980) differential model with crowding.

    Particles already present crowd the volume available to those added, which replaces
    :math:`d\phi` by :math:`d\phi/(1 - k\phi)` in (6.6); integrating
    :math:`(1 - k\phi)\,d\eta_s = \eta_s [\eta]\,d\phi` (6.8) from :math:`\eta_r(0) = 1` gives

    .. math::

        \eta_r = (1 - k\phi)^{-[\eta]/k} \qquad \text{(thesis eq. 6.9)}

    which diverges at :math:`\phi = 1/k`. With :math:`k = 1/\phi_m` it is exactly the
    Krieger–Dougherty model (6.4). When ``crowding_factor`` is given the model does not need
    ``phi_m`` (one given is checked and ignored) and its domain is
    :math:`0 \le \phi < 1/k`; otherwise :math:`k = 1/\phi_m`.

    ``1 - k*phi`` is evaluated error-free (Dekker's two-product and Sterbenz' lemma), so the
    model keeps full relative accuracy as :math:`k\phi \to 1`; the domain's upper end is the
    float rounding of :math:`1/k` below which :math:`1 - k\phi > 0` holds exactly. At extreme
    parameters (:math:`[\eta]` or :math:`k` up to the largest float, :math:`[\eta]/k` or
    :math:`[\eta]\phi_m` in the subnormals, a huge exponent on a base that rounds to 1)
    see the module's numerics: ``ln eta_r`` within 2 eps, ``eta_r`` within 4 eps
    :math:`\max(1, \ln\eta_r)`.

    Parameters
    ----------
    intrinsic_viscosity : float [1], default 2.5
        :math:`[\eta]`, 5/2 in the thesis' (6.9); in (0, inf).
    crowding_factor : float [1], optional
        :math:`k`, in [1, inf); unset (default) means :math:`k = 1/\phi_m`.

    References
    ----------
    .. [1] R. C. Ball and P. Richmond, "Dynamics of colloidal dispersions", Phys. Chem. Liq.
       9, 99–116 (1980).
    .. [2] The thesis, section 6.1.1 A, eqs. (6.8), (6.9).

    Examples
    --------
    >>> round(BallRichmondModel(crowding_factor=2.0).relative_viscosity(0.25), 12)  # 2^1.25
    2.378414230005
    >>> BallRichmondModel(crowding_factor=2.0).max_solid_fraction(None)
    0.5
    >>> round(BallRichmondModel().relative_viscosity(0.3, 0.6), 6)  # = Krieger-Dougherty
    2.828427
    """

    name: ClassVar[str] = "ball-richmond"
    summary: ClassVar[str] = "Ball-Richmond crowding (1 - k phi)^(-[eta]/k) (6.9)"
    references: ClassVar[tuple[str, ...]] = (_BALL, _THESIS + ", eqs. (6.8), (6.9)")
    parameters: ClassVar[tuple[Parameter, ...]] = (
        _intrinsic(),
        Parameter("crowding_factor", None, "1",
                  "crowding factor k; the viscosity diverges at phi = 1/k (unset: k = 1/phi_m)",
                  low=1.0, optional=True),
    )

    @_kernel
    def _log_relative_viscosity(self, phi, phi_m):
        eta = self._params["intrinsic_viscosity"]
        k = self._params["crowding_factor"]
        x = -log1m_ratio(phi, phi_m) if k is None else -_log1m_product(k, phi)
        return _coefficient_times(eta, phi_m, k, x)

    @_kernel
    def _relative_viscosity(self, phi, phi_m):
        eta = self._params["intrinsic_viscosity"]
        k = self._params["crowding_factor"]
        base = one_minus_ratio(phi, phi_m) if k is None else _one_minus_product(k, phi)
        a = eta * phi_m if k is None else eta / k
        with np.errstate(over="ignore", divide="ignore"):  # inf where eta_r is beyond floats
            out = np.power(base, -a, out=base)
        return _exp_where_power_loses(self, out, a, phi, phi_m)


class MooneyModel(ViscosityModel):
    r"""Mooney's (1951) viscosity of a concentrated suspension of spheres.

    .. math::

        \eta_r = \exp\left(\frac{[\eta]\,\phi}{1 - \phi/\phi_m}\right)
        \qquad \text{(thesis eq. 6.3)}

    Sudduth's form (6.10) with :math:`n = 2`, :math:`k = 1/\phi_m`. ``eta_r`` overflows to
    ``inf`` where :math:`\ln\eta_r > 709.78`, close to :math:`\phi_m`; the logarithm stays
    finite up to :math:`\phi_m`.

    Parameters
    ----------
    intrinsic_viscosity : float [1], default 2.5
        :math:`[\eta]`, 5/2 in the thesis; in (0, inf).

    References
    ----------
    .. [1] M. Mooney, "The viscosity of a concentrated suspension of spherical particles",
       J. Colloid Sci. 6, 162–170 (1951).
    .. [2] The thesis, section 6.1.1 A, eq. (6.3).

    Examples
    --------
    >>> round(MooneyModel().relative_viscosity(0.3, 0.6), 6)  # exp(1.5)
    4.481689
    """

    name: ClassVar[str] = "mooney"
    summary: ClassVar[str] = "Mooney (1951) exp([eta] phi / (1 - phi/phi_m)) (6.3)"
    references: ClassVar[tuple[str, ...]] = (_MOONEY, _THESIS + ", eq. (6.3)")
    parameters: ClassVar[tuple[Parameter, ...]] = (_intrinsic(),)

    @_kernel
    def _log_relative_viscosity(self, phi, phi_m):
        eta = self._params["intrinsic_viscosity"]
        out, flagged = _flagged(np.multiply, eta, phi)
        # where [eta] phi lost bits in the subnormals ([eta] ~ 1e-300), it is taken scaled
        lost = ((out < _TINY) & (phi > 0.0)) if flagged else None
        w = one_minus_ratio(phi, phi_m)
        with np.errstate(over="ignore"):  # inf only where ln eta_r itself is beyond the floats
            out /= w
        if lost is not None and lost.any():
            out[lost] = _product(eta, phi[lost], divisor=w[lost])
        return out

    @_kernel
    def _relative_viscosity(self, phi, phi_m):
        out = self._log_relative_viscosity(phi, phi_m)
        with np.errstate(over="ignore"):
            return np.exp(out, out=out)


class KriegerDoughertyModel(ViscosityModel):
    r"""Krieger & Dougherty's (1959) viscosity of a suspension of rigid spheres.

    .. math::

        \eta_r = \left(1 - \frac{\phi}{\phi_m}\right)^{-[\eta]\,\phi_m}
        \qquad \text{(thesis eq. 6.4)}

    Sudduth's form (6.10) with :math:`n = 1`, :math:`k = 1/\phi_m`; the Ball–Richmond model
    (6.9) with :math:`k = 1/\phi_m`. Where :math:`[\eta]\phi_m` falls into the subnormals
    (below 2.2e-308) ``ln eta_r`` is formed scaled and keeps every bit; where it is huge
    (:math:`[\eta] = 10^{300}`) and ``ln eta_r`` is not, ``eta_r`` is ``exp(ln eta_r)``
    (the power would lose ``phi/phi_m`` in ``1 - phi/phi_m``): ``eta_r`` within 4 eps
    :math:`\max(1, \ln\eta_r)` (see the module's numerics).

    Parameters
    ----------
    intrinsic_viscosity : float [1], default 2.5
        :math:`[\eta]`, the intrinsic viscosity; 2.5 to 2.67 for rigid spheres, depending on
        whether the particles are charged (thesis, after 6.4); in (0, inf).

    References
    ----------
    .. [1] I. M. Krieger and T. J. Dougherty, "A mechanism for non-Newtonian flow in
       suspensions of rigid spheres", Trans. Soc. Rheol. 3, 137–152 (1959).
    .. [2] The thesis, section 6.1.1 A, eq. (6.4).

    Examples
    --------
    >>> round(KriegerDoughertyModel().relative_viscosity(0.3, 0.6), 6)  # 2^1.5
    2.828427
    """

    name: ClassVar[str] = "krieger-dougherty"
    summary: ClassVar[str] = "Krieger-Dougherty (1959) (1 - phi/phi_m)^(-[eta] phi_m) (6.4)"
    references: ClassVar[tuple[str, ...]] = (_KD, _THESIS + ", eq. (6.4)")
    parameters: ClassVar[tuple[Parameter, ...]] = (_intrinsic(),)

    @_kernel
    def _log_relative_viscosity(self, phi, phi_m):
        return _coefficient_times(self._params["intrinsic_viscosity"], phi_m, None,
                                  -log1m_ratio(phi, phi_m))

    @_kernel
    def _relative_viscosity(self, phi, phi_m):
        out = one_minus_ratio(phi, phi_m)
        a = self._params["intrinsic_viscosity"] * phi_m
        with np.errstate(over="ignore"):  # inf where eta_r is beyond the floats
            out = np.power(out, -a, out=out)
        return _exp_where_power_loses(self, out, a, phi, phi_m)


class MaronPierceModel(ViscosityModel):
    r"""The Maron–Pierce (1956) / Kitano et al. (1981) viscosity of a suspension.

    .. math::

        \eta_r = \left(1 - \frac{\phi}{\phi_m}\right)^{-2}
        \qquad \text{(thesis eq. 6.5)}

    Sudduth's form (6.10) with :math:`n = 1`, :math:`k = 1/\phi_m` and :math:`[\eta]`
    replaced by :math:`2/\phi_m`. It has no parameters besides ``phi_m``.

    References
    ----------
    .. [1] S. H. Maron and P. E. Pierce, "Application of Ree-Eyring generalized flow theory to
       suspensions of spherical particles", J. Colloid Sci. 11, 80–95 (1956).
    .. [2] T. Kitano, T. Kataoka and T. Shirota, "An empirical equation of the relative
       viscosity of polymer melts filled with various inorganic fillers", Rheol. Acta 20,
       207–209 (1981).
    .. [3] The thesis, section 6.1.1 A, eq. (6.5).

    Examples
    --------
    >>> MaronPierceModel().relative_viscosity(0.3, 0.6)
    4.0
    """

    name: ClassVar[str] = "maron-pierce"
    summary: ClassVar[str] = "Maron-Pierce-Kitano (1 - phi/phi_m)^-2 (6.5)"
    references: ClassVar[tuple[str, ...]] = (
        "Maron, S. H. and Pierce, P. E. (1956) Application of Ree-Eyring generalized flow "
        "theory to suspensions of spherical particles, J. Colloid Sci. 11, 80-95, "
        "doi:10.1016/0095-8522(56)90023-X",
        "Kitano, T., Kataoka, T. and Shirota, T. (1981) An empirical equation of the relative "
        "viscosity of polymer melts filled with various inorganic fillers, Rheol. Acta 20, "
        "207-209, doi:10.1007/BF01513064",
        _THESIS + ", eq. (6.5)",
    )
    parameters: ClassVar[tuple[Parameter, ...]] = ()

    @_kernel
    def _log_relative_viscosity(self, phi, phi_m):
        return -2.0 * log1m_ratio(phi, phi_m)

    @_kernel
    def _relative_viscosity(self, phi, phi_m):
        w = one_minus_ratio(phi, phi_m)
        w *= w
        return np.reciprocal(w, out=w)


# -- lubrication (cell) models -------------------------------------------------------------------

class FrankelAcrivosModel(ViscosityModel):
    r"""Frankel & Acrivos' (1967) asymptote for a concentrated suspension of spheres.

    The viscous dissipation in the thin gaps between neighbouring spheres of a regular array
    gives, as :math:`\phi \to \phi_m`,

    .. math::

        \eta_r = C\,\frac{(\phi/\phi_m)^{1/3}}{1 - (\phi/\phi_m)^{1/3}}
        \qquad \text{(thesis eq. 6.11)}

    This is an asymptote valid only near :math:`\phi_m`: it does not meet Einstein's limit,
    and at :math:`\phi = 0` it gives :math:`\eta_r = 0` (and :math:`\eta_r < 1` for
    :math:`\phi/\phi_m < (1 + C)^{-3}`), so :math:`\phi = 0` is outside its domain,
    :math:`0 < \phi < \phi_m`.

    ``1 - (phi/phi_m)^(1/3)`` is evaluated as ``(1 - phi/phi_m)/(1 + c + c^2)`` with the
    exact difference in the numerator, accurate at both ends without a branch.

    Parameters
    ----------
    coefficient : float [1], default 9/8
        :math:`C`, 9/8 in Frankel & Acrivos' derivation (the thesis: "a constant of the
        magnitude of one unit dependent on the average neighbour number"); in (0, inf).

    References
    ----------
    .. [1] N. A. Frankel and A. Acrivos, "On the viscosity of a concentrated suspension of
       solid spheres", Chem. Eng. Sci. 22, 847–853 (1967).
    .. [2] The thesis, section 6.1.1 A, eq. (6.11).

    Examples
    --------
    >>> round(FrankelAcrivosModel().relative_viscosity(0.075, 0.6), 12)  # (1/8)^(1/3) = 1/2
    1.125
    """

    name: ClassVar[str] = "frankel-acrivos"
    summary: ClassVar[str] = ("Frankel-Acrivos (1967) dense asymptote C u/(1-u), "
                              "u = (phi/phi_m)^(1/3) (6.11)")
    references: ClassVar[tuple[str, ...]] = (
        "Frankel, N. A. and Acrivos, A. (1967) On the viscosity of a concentrated suspension "
        "of solid spheres, Chem. Eng. Sci. 22, 847-853, doi:10.1016/0009-2509(67)80149-0",
        _THESIS + ", eq. (6.11)",
    )
    parameters: ClassVar[tuple[Parameter, ...]] = (
        Parameter("coefficient", 9.0 / 8.0, "1",
                  "coefficient C of the asymptote (9/8, Frankel and Acrivos 1967)",
                  low=0.0, low_inclusive=False),
    )
    min_solid_fraction_inclusive: ClassVar[bool] = False

    @_kernel
    def _log_relative_viscosity(self, phi, phi_m):
        _, beta = _cube_root_beta(phi, phi_m)
        out = np.log(beta, out=beta)
        out += math.log(self._params["coefficient"])
        return out

    @_kernel
    def _relative_viscosity(self, phi, phi_m):
        _, beta = _cube_root_beta(phi, phi_m)
        beta *= self._params["coefficient"]
        return beta


# Coefficients (k - 2)/(k + 1), k = 3, 4, ..., of the Maclaurin series in c = beta/(1 + beta)
# of Sengun's bracket: B = sum_k (k - 2)/(k + 1) c^k. (In beta the same series reads
# sum_{k>=3} (-1)^(k+1) (1/2 - 3/(k(k+1))) beta^k; in c it converges faster, c < beta.)
_SENGUN_SERIES = np.array([(k - 2.0) / (k + 1.0) for k in range(3, 3 + 192)])
# The series is used for c < 0.8 (phi/phi_m < 0.512, at most 188 terms); above it the direct
# form's largest term is at most 5.4 times the bracket, and it loses at most 2.5 ulps. (Below,
# the direct form cancelled up to 200-fold at c = 1/3 and 20-fold at c = 0.6.)
_SENGUN_C_SWITCH = 0.8


def _sengun_terms(cmax: float) -> int:
    """Terms enough for ``c <= cmax``: the tail after ``N`` of them is below
    ``c^N/(1 - c)``, against a leading term 1/4, so ``4 cmax^N/(1 - cmax) < 2^-56``."""
    need = (56.0 * math.log(2.0) + math.log(4.0 / (1.0 - cmax))) / -math.log(cmax)
    return min(len(_SENGUN_SERIES), math.ceil(need))


# Classes of c, each summed with the terms its upper end needs (37, 59, 96, 188): a point's
# value depends on its own c only, not on the others it is evaluated with.
_SENGUN_CLASSES = tuple((hi, _sengun_terms(hi)) for hi in (1.0 / 3.0, 0.5, 0.65, 0.8))


def _sengun_bracket_series(c):
    """``B / c^3`` by Horner on the series, for ``0 <= c < 0.8``, with the terms of the
    class of ``c`` (:data:`_SENGUN_CLASSES`). The terms are positive: no cancellation, and
    Horner's roundings stay within about an ulp (1.6 ulps at worst, measured)."""
    out = np.empty_like(c)
    lo = -np.inf
    for hi, terms in _SENGUN_CLASSES:
        where = (c >= lo) & (c < hi) if hi < _SENGUN_C_SWITCH else c >= lo
        lo = hi
        if not where.any():
            continue
        x = c[where]
        acc = np.full_like(x, _SENGUN_SERIES[terms - 1])
        for a in _SENGUN_SERIES[terms - 2::-1]:
            acc *= x
            acc += a
        out[where] = acc
    return out


def _cube_root_defect(phi, phi_m, c):
    """``delta`` with ``(phi/phi_m)^(1/3) = c (1 + delta)`` to first order, for the float
    ``c = cbrt(fl(phi/phi_m))`` (two roundings: ``|delta|`` up to about 1e-16).

    ``delta = r/3`` for the residual ``r = (phi - phi_m c^3)/(phi_m c^3)``, which is taken
    error-free: ``c``, ``phi_m`` and ``phi`` are first scaled by exact powers of two
    (``c = m 2^e``, ``phi_m = p 2^f``, ``phi 2^(-3e - f)``, all of order one, so nothing
    underflows even at ``phi = 1e-300``), ``m^3 = t + t_e + s_e m`` and ``p t = q + q_e`` by
    Dekker's two-product, and ``phi' - q`` is exact (Sterbenz: ``q`` is within ulps of
    ``phi'``). Where ``c = 0``, ``delta = 0``.
    """
    phi, phi_m, c = np.broadcast_arrays(np.asarray(phi, dtype=float),
                                        np.asarray(phi_m, dtype=float), c)
    m, e = np.frexp(c)
    p, f = np.frexp(phi_m)
    scaled = np.ldexp(phi, -3 * e - f)
    sq = m * m
    sq_e = two_product_error(m, m, sq)
    t = sq * m
    t_e = two_product_error(sq, m, t)
    q = p * t
    q_e = two_product_error(p, t, q)
    with np.errstate(invalid="ignore", divide="ignore"):
        r = ((scaled - q) - q_e - p * (t_e + sq_e * m)) / q
    return np.where(c > 0.0, r / 3.0, 0.0)


class SengunProbsteinModel(ViscosityModel):
    r"""Sengun & Probstein's (1989) lubrication model of a concentrated suspension.

    The ratio of the energy dissipated in the gaps between neighbouring spheres to that in the
    pure liquid gives

    .. math::

        \eta_r = 1 + C_1\,\frac{3\pi}{8}\,\frac{\beta}{\beta + 1}
        \left[\frac{3 + 4.5\beta + \beta^2}{\beta + 1}
              - 3\left(1 + \frac{1}{\beta}\right)\ln(1 + \beta)\right],
        \qquad
        \beta = \frac{(\phi/\phi_m)^{1/3}}{1 - (\phi/\phi_m)^{1/3}}
        \qquad \text{(thesis eq. 6.12)}

    defined for :math:`0 \le \phi < \phi_m`. Here :math:`\phi_m` is Shapiro & Probstein's
    (1992) *fluidity limit*, 0.524 for equal spheres, not the random loose packing density
    :math:`\rho` = 0.6 of the other models: :meth:`max_packing_from_density` returns
    :math:`\rho/1.145` (``fluidity_ratio``, 0.6/0.524; thesis section 6.1.3).

    Numerics: with :math:`c = (\phi/\phi_m)^{1/3}`, :math:`\beta/(\beta+1) = c` exactly and
    :math:`\beta = c(1 + c + c^2)/(1 - \phi/\phi_m)`, accurate as :math:`\phi \to \phi_m`.
    The bracket :math:`B(\beta) \approx \beta^3/4` cancels catastrophically for dilute
    suspensions (its two terms are near 3 each), and still 200-fold at :math:`c = 1/3`, 20-fold
    at :math:`c = 0.6`; for :math:`c < 0.8` (:math:`\phi/\phi_m < 0.512`) it is summed from
    its series :math:`B = \sum_{k\ge 3} (-1)^{k+1}(1/2 - 3/(k(k+1)))\,\beta^k
    = \sum_{k\ge3} \frac{k-2}{k+1} c^k` (positive terms, at most 188 of them), with the
    rounding of :math:`c` itself added back to first order (the series' condition number
    with respect to :math:`c` is 4 to 9); above, where its largest term is at most 5.4 times
    it, as :math:`\beta + 3 + c/2 - (3/c)\ln(1+\beta)`. ``log_relative_viscosity`` is
    ``log1p`` of the increment. Measured against the formula in mpmath on a dense grid of
    :math:`\phi/\phi_m` from 1e-300 to :math:`1 - 10^{-15}`: within 3 ulps of
    :math:`\ln\eta_r` everywhere (where it is a normal float: below
    :math:`\phi/\phi_m \approx 10^{-230}` it underflows).

    Parameters
    ----------
    coefficient : float [1], default 1.0
        :math:`C_1`, "a constant of the magnitude of one unit" (thesis); with 1.0 and the
        thesis' :math:`\phi_m` the ratios 2.28, 1.46 and 1.71 of its Table 6.1 are
        reproduced; in (0, inf).
    fluidity_ratio : float [1], default 1.145
        Ratio of the random loose packing density to the fluidity limit,
        :math:`\rho/\phi_m` (0.6/0.524, Shapiro's convention; thesis section 6.1.3); used
        only by :meth:`max_packing_from_density`; in [1, inf): the fluidity limit lies at or
        below the random loose packing (a ratio below 1 would put it above, and above 1 for
        a loose packing past 0.5).

    References
    ----------
    .. [1] M. Z. Sengun and R. F. Probstein, "High-shear-limit viscosity and the maximum
       packing fraction in concentrated monomodal suspensions", PhysicoChem. Hydrodyn. 11,
       229–241 (1989).
    .. [2] M. Z. Sengun and R. F. Probstein, "Bimodal model of slurry viscosity with
       application to coal-slurries. Part 1. Theory and experiment", Rheol. Acta 28, 382–393
       (1989).
    .. [3] A. P. Shapiro and R. F. Probstein, "Random packings of spheres and fluidity limits
       of monodisperse and bidisperse suspensions", Phys. Rev. Lett. 68, 1422–1425 (1992).
    .. [4] The thesis, sections 6.1.1 A, eq. (6.12), and 6.1.3.

    Examples
    --------
    >>> model = SengunProbsteinModel()
    >>> round(model.relative_viscosity(0.5, 0.524), 3)
    63.962
    >>> round(model.max_packing_from_density(0.6), 4)
    0.524
    """

    name: ClassVar[str] = "sengun"
    summary: ClassVar[str] = "Sengun-Probstein (1989) lubrication dissipation model (6.12)"
    references: ClassVar[tuple[str, ...]] = (
        "Sengun, M. Z. and Probstein, R. F. (1989) High-shear-limit viscosity and the maximum "
        "packing fraction in concentrated monomodal suspensions, PhysicoChem. Hydrodyn. 11, "
        "229-241",
        "Sengun, M. Z. and Probstein, R. F. (1989) Bimodal model of slurry viscosity with "
        "application to coal-slurries. Part 1. Theory and experiment, Rheol. Acta 28, 382-393, "
        "doi:10.1007/BF01336805",
        _SHAPIRO,
        _THESIS + ", eq. (6.12) and section 6.1.3",
    )
    parameters: ClassVar[tuple[Parameter, ...]] = (
        Parameter("coefficient", 1.0, "1",
                  "coefficient C1 of the dissipation (of the magnitude of one unit)",
                  low=0.0, low_inclusive=False),
        Parameter("fluidity_ratio", 1.145, "1",
                  "random loose packing density over the fluidity limit phi_m (0.6/0.524)",
                  low=1.0),
    )

    def max_packing_from_density(self, packing_density):
        """The fluidity limit ``rho / fluidity_ratio`` [1] (Shapiro & Probstein's convention,
        thesis section 6.1.3) for a powder of random loose packing density ``rho`` [1]."""
        return packing_density / self._params["fluidity_ratio"]

    def _increment(self, phi, phi_m):
        """``eta_r - 1 = C_1 (3 pi/8) c B``.

        Where the series is used, ``c B`` is a function of ``c`` alone whose condition number
        is 4 as ``c -> 0`` and 9 at ``c = 0.8``: the rounding of ``c = cbrt(phi/phi_m)``
        (up to an ulp) would cost that many ulps. It is added back to first order,
        ``d(c B)/dc = c^3/(1 - c)^2``, from :func:`_cube_root_defect`. (The direct form,
        where ``beta`` comes from the exact ``1 - phi/phi_m``, is far less sensitive to
        ``c``.)

        Where ``c B`` itself is below the normal floats (``phi/phi_m < 1e-231``: ``c^4``
        underflows) but ``C_1`` is large enough for the increment to be a normal float
        (``C_1 ~ 1e300``), the increment is taken scaled,
        ``C_1 (3 pi/8) c^4 (B/c^3 + delta/(1 - c)^2)`` by :func:`_product`; it overflows to
        ``inf`` only where it is beyond the floats (the log kernel then takes logarithms).
        """
        out = self._cb(phi, phi_m)
        lost = (out < _TINY) & (phi > 0.0)
        coefficient = self._params["coefficient"]
        scale = coefficient * (3.0 * math.pi / 8.0)
        with np.errstate(over="ignore"):  # inf where eta_r - 1 is beyond the floats
            if math.isinf(scale):  # C_1 near the largest float: never form C_1 3 pi/8
                out = _product(coefficient, 3.0 * math.pi / 8.0, out)
            else:
                out *= scale
        if lost.any():
            phi_l, pm_l = (a[lost] for a in np.broadcast_arrays(phi, phi_m))
            c = np.cbrt(phi_l / pm_l)
            series = _sengun_bracket_series(c)
            with np.errstate(under="ignore"):
                series += _cube_root_defect(phi_l, pm_l, c) / ((1.0 - c) * (1.0 - c))
            out[lost] = _product(coefficient, 3.0 * math.pi / 8.0, series, c, c, c, c)
        return out

    def _cb(self, phi, phi_m):
        """``c B``, the increment without its factor ``C_1 (3 pi/8)``."""
        c, beta = _cube_root_beta(phi, phi_m)
        dilute = c < _SENGUN_C_SWITCH
        if dilute.all():
            return self._series_cb(c, _cube_root_defect(phi, phi_m, c))
        with np.errstate(divide="ignore", invalid="ignore"):  # c = 0 is in `dilute`
            out = self._direct_bracket(c, beta)
        out *= c
        if dilute.any():
            phi_d, pm_d = np.broadcast_arrays(phi, phi_m)
            cd = c[dilute]
            out[dilute] = self._series_cb(
                cd, _cube_root_defect(phi_d[dilute], pm_d[dilute], cd))
        return out

    @staticmethod
    def _series_cb(c, delta):
        """``c B`` from the series at ``c (1 + delta)``: ``c B(c) + c^4/(1 - c)^2 delta``."""
        c3 = c * c * c
        out = _sengun_bracket_series(c)
        out *= c3
        out *= c
        with np.errstate(under="ignore"):
            out += (c3 * c) / ((1.0 - c) * (1.0 - c)) * delta
        return out

    @staticmethod
    def _direct_bracket(c, beta):
        # (3 + 4.5 b + b^2)/(b + 1) = b + 3 + c/2 and 3 (1 + 1/b) = 3/c; written this way
            # nothing squares beta (no overflow as phi -> phi_m).
        bracket = np.log1p(beta)
        bracket *= -3.0
        bracket /= c
        bracket += beta
        bracket += 3.0
        bracket += 0.5 * c
        return bracket

    @_kernel
    def _log_relative_viscosity(self, phi, phi_m):
        out = self._increment(phi, phi_m)
        np.log1p(out, out=out)
        if out.size and out.max() == math.inf:
            # eta_r beyond the floats: ln C_1 + ln(3 pi/8) + ln(c B), the neglected
            # ln(1 + 1/increment) being below 1e-308
            over = np.isinf(out)
            phi_o, pm_o = (a[over] for a in np.broadcast_arrays(phi, phi_m))
            out[over] = np.log(self._cb(phi_o, pm_o))
            out[over] += math.log(self._params["coefficient"]) + math.log(3.0 * math.pi / 8.0)
        return out

    @_kernel
    def _relative_viscosity(self, phi, phi_m):
        out = self._increment(phi, phi_m)
        out += 1.0
        return out


# -- the thesis' modified model ------------------------------------------------------------------

class ModifiedNModel(ViscosityModel):
    r"""The thesis' modified model: Sudduth's form (6.10) with a real exponent :math:`n`.

    Integrating :math:`(1 - \phi/\phi_m)^n\,d\eta_s = \eta_s [\eta]\,d\phi` with
    :math:`1 < n \le 2` from :math:`\eta_r(0) = 1` gives

    .. math::

        \ln\eta_r = \frac{[\eta]\,\phi_m}{n - 1}
        \left[\left(1 - \frac{\phi}{\phi_m}\right)^{1-n} - 1\right]
        \qquad \text{(thesis eq. 6.14, with } [\eta] = 5/2\text{)}

    and with the thesis' fitted :math:`n = 1.5`,
    :math:`\eta_r = \exp\{5\phi_m[(1 - \phi/\phi_m)^{-1/2} - 1]\}` (6.17). :math:`n = 2` is
    Mooney's model (6.3) and the limit :math:`n \to 1` is Krieger–Dougherty's (6.4), which
    :math:`n = 1` gives exactly.

    Numerics: with :math:`x = -\ln(1 - \phi/\phi_m) \ge 0` (accurate at both ends) and
    :math:`a = n - 1`, :math:`\ln\eta_r = [\eta]\phi_m\,\mathrm{expm1}(a x)/a`, which has no
    cancellation as :math:`n \to 1` and meets :math:`[\eta]\phi_m x` continuously.
    ``eta_r`` overflows to ``inf`` only where :math:`\ln\eta_r > 709.78`.

    Parameters
    ----------
    n : float [1], default 1.5
        The exponent of the crowding term, in [1, 2] (thesis: :math:`1 < n \le 2`; 1.5 from
        its fit to Shapiro's and Chang & Powell's data, eq. 6.17).
    intrinsic_viscosity : float [1], default 2.5
        :math:`[\eta]`, 5/2 in the thesis; in (0, inf).

    References
    ----------
    .. [1] The thesis, section 6.1.2, eqs. (6.14), (6.14a), and 6.1.3 B, eq. (6.17).
    .. [2] R. D. Sudduth, "A generalized model to predict the viscosity of solutions with
       suspended particles. I", J. Appl. Polym. Sci. 48, 25–36 (1993).

    Examples
    --------
    >>> round(ModifiedNModel().relative_viscosity(0.5, 0.6), 2)  # (6.17)
    77.36
    >>> round(ModifiedNModel(n=2.0).relative_viscosity(0.3, 0.6), 6)  # Mooney, exp(1.5)
    4.481689
    """

    name: ClassVar[str] = "modified-n"
    summary: ClassVar[str] = ("The thesis' modified model, exponent n in [1, 2], n = 1.5 by "
                              "default (6.14, 6.17)")
    references: ClassVar[tuple[str, ...]] = (
        _THESIS + ", eqs. (6.14), (6.14a), (6.17)", _SUDDUTH,
    )
    parameters: ClassVar[tuple[Parameter, ...]] = (
        Parameter("n", 1.5, "1", "exponent n of the crowding term (1.5 fitted, eq. 6.17)",
                  low=1.0, high=2.0),
        _intrinsic(),
    )

    @_kernel
    def _log_relative_viscosity(self, phi, phi_m):
        x = log1m_ratio(phi, phi_m)
        a = self._params["n"] - 1.0
        scale = self._params["intrinsic_viscosity"] * phi_m
        with np.errstate(over="ignore"):  # inf only where ln eta_r itself is beyond the floats
            if a == 0.0:
                return -scale * x
            y, lost = x, None
            if _flagged_in_place(np.multiply, y, -a):
                # a x lost bits in the subnormals (n - 1 ~ 1e-15, phi ~ 1e-300): there
                # expm1(a x) = a x to 1e-300, and ln eta_r is the limit -[eta] phi_m x
                x = log1m_ratio(phi, phi_m)
                with np.errstate(under="ignore"):
                    y = x * -a
                lost = (y < _TINY) & (x != 0.0)
            np.expm1(y, out=y)
            factor = scale / a
            huge = np.isinf(factor)
            if huge.any():  # [eta] phi_m/(n - 1) is beyond the floats: never form it
                with np.errstate(invalid="ignore"):  # inf * 0, discarded by the where
                    y = np.where(huge, y * scale / a, y * factor)
            else:
                y *= factor
            if lost is not None and lost.any():
                y[lost] = -(np.broadcast_to(scale, x.shape)[lost] * x[lost])
        return y

    @_kernel
    def _relative_viscosity(self, phi, phi_m):
        out = self._log_relative_viscosity(phi, phi_m)
        with np.errstate(over="ignore"):
            return np.exp(out, out=out)


# -- bimodal correlations ------------------------------------------------------------------------

class ChongModel(ViscosityModel):
    r"""Chong, Christiansen & Baer's (1971) correlation for (bimodal) suspensions.

    .. math::

        \eta_r = \left[1 + 0.75\,\frac{\phi/\phi_m}{1 - \phi/\phi_m}\right]^2
        \qquad \text{(thesis eq. 6.15)}

    with :math:`\phi_m` determined empirically for each size ratio and composition.
    :math:`(\phi/\phi_m)/(1 - \phi/\phi_m) = \phi/(\phi_m - \phi)`, one exact difference.

    Parameters
    ----------
    coefficient : float [1], default 0.75
        The coefficient 0.75 of (6.15); in (0, inf).

    References
    ----------
    .. [1] J. S. Chong, E. B. Christiansen and A. D. Baer, "Rheology of concentrated
       suspensions", J. Appl. Polym. Sci. 15, 2007–2021 (1971).
    .. [2] The thesis, section 6.1.3 A, eq. (6.15).

    Examples
    --------
    >>> ChongModel().relative_viscosity(0.3, 0.6)  # (1 + 0.75)^2
    3.0625
    """

    name: ClassVar[str] = "chong"
    summary: ClassVar[str] = "Chong et al. (1971) [1 + 0.75 u/(1-u)]^2, u = phi/phi_m (6.15)"
    references: ClassVar[tuple[str, ...]] = (
        "Chong, J. S., Christiansen, E. B. and Baer, A. D. (1971) Rheology of concentrated "
        "suspensions, J. Appl. Polym. Sci. 15, 2007-2021, doi:10.1002/app.1971.070150818",
        _THESIS + ", eq. (6.15)",
    )
    parameters: ClassVar[tuple[Parameter, ...]] = (
        Parameter("coefficient", 0.75, "1", "coefficient of u/(1 - u) (0.75, Chong et al.)",
                  low=0.0, low_inclusive=False),
    )

    def _ratio(self, phi, phi_m):
        out = phi / (phi_m - phi)
        out *= self._params["coefficient"]
        return out

    @_kernel
    def _log_relative_viscosity(self, phi, phi_m):
        coefficient = self._params["coefficient"]
        out = phi / (phi_m - phi)  # u/(1 - u): finite and normal for every normal phi
        flagged = _flagged_in_place(np.multiply, out, coefficient)
        if flagged:  # C r beyond the floats or in the subnormals (C ~ 1e300 or 1e-300)
            r = phi / (phi_m - phi)
            with np.errstate(over="ignore", under="ignore"):
                out = r * coefficient
            over, lost = np.isinf(out), (out < _TINY) & (r > 0.0)
        np.log1p(out, out=out)
        out *= 2.0
        if flagged:
            # 2 ln(1 + C r) = 2 (ln C + ln r) + 2 ln(1 + 1/(C r)), the last below 1e-308
            out[over] = 2.0 * (np.log(r[over]) + math.log(coefficient))
            # = 2 C r to 1e-308 (log1p(t) = t - t^2/2), with 2 C r taken scaled
            out[lost] = _product(2.0, coefficient, r[lost])
        return out

    @_kernel
    def _relative_viscosity(self, phi, phi_m):
        out = self._ratio(phi, phi_m)
        out += 1.0
        return np.square(out, out=out)


class StormsModel(ViscosityModel):
    r"""Storms, Ramarao & Weiland's (1990) low-shear viscosity of bimodal suspensions.

    .. math::

        \eta_r = \left(1 + \frac{R\,\phi}{1 - \phi/\phi_m}\right)^{3.3\,\phi_m}
        \qquad \text{(thesis eq. 6.16)}

    with :math:`R` and :math:`\phi_m` depending on the size ratio and the composition of the
    powder. With a huge ``exponent_factor`` (:math:`3.3\,\phi_m` beyond 32, e.g. 1e300) and
    a small ratio, ``1 + t`` loses ``t`` and the power gave 1 where
    :math:`\eta_r = e^{3.3 \phi_m \ln(1 + t)}`: there ``eta_r`` is ``exp`` of the log
    kernel (``log1p``), within 4 eps :math:`\max(1, \ln\eta_r)` (see the module's numerics).

    Parameters
    ----------
    coefficient : float [1], default 1.0
        :math:`R`, from 0.7 to 1.25 depending on the size ratio and the fraction of small
        particles (thesis); in (0, inf).
    exponent_factor : float [1], default 3.3
        The factor 3.3 of the exponent :math:`3.3\,\phi_m`; in (0, inf).

    References
    ----------
    .. [1] R. F. Storms, B. V. Ramarao and R. H. Weiland, "Low shear rate viscosity of
       bimodally dispersed suspensions", Powder Technol. 63, 247–259 (1990).
    .. [2] The thesis, section 6.1.3 A, eq. (6.16).

    Examples
    --------
    >>> round(StormsModel().relative_viscosity(0.3, 0.6), 6)  # 1.6^1.98
    2.536049
    """

    name: ClassVar[str] = "storms"
    summary: ClassVar[str] = "Storms et al. (1990) (1 + R phi/(1 - phi/phi_m))^(3.3 phi_m) (6.16)"
    references: ClassVar[tuple[str, ...]] = (
        "Storms, R. F., Ramarao, B. V. and Weiland, R. H. (1990) Low shear rate viscosity of "
        "bimodally dispersed suspensions, Powder Technol. 63, 247-259, "
        "doi:10.1016/0032-5910(90)80050-L",
        _THESIS + ", eq. (6.16)",
    )
    parameters: ClassVar[tuple[Parameter, ...]] = (
        Parameter("coefficient", 1.0, "1",
                  "coefficient R (0.7 to 1.25 depending on size ratio and composition)",
                  low=0.0, low_inclusive=False),
        Parameter("exponent_factor", 3.3, "1", "factor of phi_m in the exponent (3.3)",
                  low=0.0, low_inclusive=False),
    )

    def _ratio(self, phi, phi_m):
        out = self._params["coefficient"] * phi
        with np.errstate(over="ignore"):  # inf beyond the floats (R ~ 1e300 near phi_m)
            out /= one_minus_ratio(phi, phi_m)
        return out

    @_kernel
    def _log_relative_viscosity(self, phi, phi_m):
        coefficient, factor = self._params["coefficient"], self._params["exponent_factor"]
        out, flagged = _flagged(np.multiply, coefficient, phi)
        w = one_minus_ratio(phi, phi_m)
        flagged = flagged or _flagged_in_place(np.divide, out, w)
        if flagged:  # R phi/(1 - u) beyond the floats or in the subnormals: from scratch
            with np.errstate(over="ignore", under="ignore"):
                rp = coefficient * phi
                out = rp / w
            over, lost = np.isinf(out), (rp < _TINY) & (phi > 0.0)
        np.log1p(out, out=out)
        with np.errstate(over="ignore"):  # inf only where ln eta_r itself is beyond the floats
            out *= factor * phi_m
            if flagged:
                phi_o, pm_o = (a[over] for a in np.broadcast_arrays(phi, phi_m))
                # ln(1 + t) = ln R phi - ln(1 - u) + ln(1 + 1/t), the last below 1e-308
                out[over] = (factor * pm_o) * (np.log(rp[over]) - log1m_ratio(phi_o, pm_o))
                # = t to 1e-292 (log1p(t) = t - t^2/2): 3.3 phi_m R phi/(1 - u), scaled
                phi_l, pm_l = (a[lost] for a in np.broadcast_arrays(phi, phi_m))
                out[lost] = _product(factor, pm_l, coefficient, phi_l, divisor=w[lost])
        return out

    @_kernel
    def _relative_viscosity(self, phi, phi_m):
        out = self._ratio(phi, phi_m)
        over = np.isinf(out) if out.size and out.max() == math.inf else None
        out += 1.0
        with np.errstate(over="ignore"):  # inf where eta_r is beyond the floats
            out = np.power(out, self._params["exponent_factor"] * phi_m, out=out)
        if over is not None:  # R phi/(1 - u) beyond the floats, eta_r maybe not: exp(ln)
            phi_o, pm_o = (a[over] for a in np.broadcast_arrays(phi, phi_m))
            with np.errstate(over="ignore"):
                out[over] = np.exp(self._log_relative_viscosity(phi_o, pm_o))
        # a huge exponent (exponent_factor ~ 1e300) on 1 + t, which lost t: exp(ln)
        return _exp_where_power_loses(self, out, self._params["exponent_factor"] * phi_m, phi,
                                      phi_m)


# -- empirical series ----------------------------------------------------------------------------

class ThomasModel(ViscosityModel):
    r"""Thomas' (1965) correlation of the viscosity of suspensions of uniform spheres.

    .. math::

        \eta_r = 1 + 2.5\,\phi + a_2\,\phi^2 + b\,e^{c\,\phi}

    with :math:`a_2 = 10.05`, :math:`b = 0.00273`, :math:`c = 16.6` from Thomas' least-squares
    fit to the data he collected (the thesis' power series (6.13) cites the same paper). Note
    that it gives :math:`\eta_r = 1.00273`, not 1, at :math:`\phi = 0`: the exponential term
    models the steep rise at high :math:`\phi` and is not meant for the dilute limit. Defined
    for :math:`0 \le \phi \le 1`; ``phi_m`` is not used.

    Parameters
    ----------
    a2 : float [1], default 10.05
        Coefficient of :math:`\phi^2`; in [0, inf).
    b : float [1], default 0.00273
        Amplitude of the exponential term; in [0, inf).
    c : float [1], default 16.6
        Rate of the exponential term; in [0, inf).

    References
    ----------
    .. [1] D. G. Thomas, "Transport characteristics of suspension: VIII. A note on the
       viscosity of Newtonian suspensions of uniform spherical particles", J. Colloid Sci.
       20, 267–277 (1965).
    .. [2] The thesis, section 6.1.1 B.

    Examples
    --------
    >>> ThomasModel().relative_viscosity(0.0)
    1.00273
    >>> round(ThomasModel().relative_viscosity(0.5), 4)  # 1 + 1.25 + 2.5125 + 0.00273 e^8.3
    15.7477
    """

    name: ClassVar[str] = "thomas"
    summary: ClassVar[str] = "Thomas (1965) 1 + 2.5 phi + 10.05 phi^2 + 0.00273 exp(16.6 phi)"
    references: ClassVar[tuple[str, ...]] = (
        "Thomas, D. G. (1965) Transport characteristics of suspension: VIII. A note on the "
        "viscosity of Newtonian suspensions of uniform spherical particles, J. Colloid Sci. 20, "
        "267-277, doi:10.1016/0095-8522(65)90016-4",
        _THESIS + ", section 6.1.1 B",
    )
    parameters: ClassVar[tuple[Parameter, ...]] = (
        Parameter("a2", 10.05, "1", "coefficient of phi^2 (10.05)", low=0.0),
        Parameter("b", 0.00273, "1", "amplitude of the exponential term (0.00273)", low=0.0),
        Parameter("c", 16.6, "1", "rate of the exponential term (16.6)", low=0.0),
    )
    uses_max_packing: ClassVar[bool] = False

    def _increment(self, phi):
        p = self._params
        if p["b"] == 0.0:  # no exponential term (0 * exp(c phi) would be NaN where it is inf)
            return phi * (2.5 + p["a2"] * phi)
        out = p["c"] * phi
        with np.errstate(over="ignore"):  # inf where eta_r is beyond the floats
            np.exp(out, out=out)
            out *= p["b"]
            over = np.isinf(out)
            if over.any():  # exp(c phi) overflowed: b exp(c phi) = exp(c phi + ln b) may not
                out[over] = np.exp(p["c"] * phi[over] + math.log(p["b"]))
            out += phi * (2.5 + p["a2"] * phi)
        return out

    @_kernel
    def _log_relative_viscosity(self, phi, phi_m):
        out = self._increment(phi)
        over = np.isinf(out)
        out = np.log1p(out, out=out)
        if over.any():  # beyond the floats: ln(b) + c phi + ln(1 + (1 + 2.5 phi + a2 phi^2)
            p = self._params  # / (b exp(c phi))), finite
            x = p["c"] * phi[over] + math.log(p["b"])
            rest = 1.0 + phi[over] * (2.5 + p["a2"] * phi[over])
            out[over] = x + np.log1p(rest * np.exp(-x))
        return out

    @_kernel
    def _relative_viscosity(self, phi, phi_m):
        out = self._increment(phi)
        out += 1.0
        return out


class PowerSeriesModel(ViscosityModel):
    r"""The power series of Thomas (1965), with the user's coefficients.

    .. math::

        \eta_r = 1 + A_1\,\phi + A_2\,\phi^2 + \dots + A_k\,\phi^k
        \qquad \text{(thesis eq. 6.13)}

    evaluated by Horner's rule; :math:`A_1 = 2.5` meets Einstein's limit. Defined for
    :math:`0 \le \phi \le 1`; ``phi_m`` is not used. Coefficients of either sign are allowed:
    where the polynomial makes :math:`\eta_r \le 0` the model is undefined, and evaluating
    there raises :class:`~solderpaste.core.errors.ParameterError` naming the coefficients and
    ``phi`` (or gives NaN there with ``errors="nan"``, like any point outside the domain).

    Parameters
    ----------
    coefficients : sequence of float [1], default (2.5,)
        :math:`A_1, A_2, \dots, A_k` (at least one).

    References
    ----------
    .. [1] D. G. Thomas, "Transport characteristics of suspension: VIII. A note on the
       viscosity of Newtonian suspensions of uniform spherical particles", J. Colloid Sci.
       20, 267–277 (1965).
    .. [2] The thesis, section 6.1.1 B, eq. (6.13).

    Examples
    --------
    >>> round(PowerSeriesModel(coefficients=[2.5, 10.05]).relative_viscosity(0.2), 6)
    1.902
    >>> PowerSeriesModel(coefficients=[-4.0]).relative_viscosity([0.1, 0.5], errors="nan")
    array([0.6, nan])
    """

    name: ClassVar[str] = "power-series"
    summary: ClassVar[str] = ("Power series 1 + A1 phi + ... + Ak phi^k with the user's "
                              "coefficients (6.13)")
    references: ClassVar[tuple[str, ...]] = (
        "Thomas, D. G. (1965) Transport characteristics of suspension: VIII. A note on the "
        "viscosity of Newtonian suspensions of uniform spherical particles, J. Colloid Sci. 20, "
        "267-277, doi:10.1016/0095-8522(65)90016-4",
        _THESIS + ", eq. (6.13)",
    )
    parameters: ClassVar[tuple[Parameter, ...]] = (
        Parameter("coefficients", (2.5,), "1",
                  "coefficients A1, A2, ... of phi, phi^2, ... (A1 = 2.5: Einstein)",
                  kind="floats"),
    )
    uses_max_packing: ClassVar[bool] = False

    @staticmethod
    def _horner(coefficients, phi):
        """``A_1 phi + ... + A_k phi^k`` by Horner's rule."""
        out = np.full_like(phi, coefficients[-1])
        for a in coefficients[-2::-1]:
            out *= phi
            out += a
        out *= phi
        return out

    def _increment(self, phi):
        """``(eta_r - 1, over)``: NaN where ``eta_r <= 0``; ``over`` is None, or where
        Horner's rule overflowed (its partial sums are bounded by ``sum |A_i|``, so only
        coefficients near the largest float do: :meth:`_scaled` gives those points)."""
        coefficients = self._params["coefficients"]
        over = None
        try:
            with np.errstate(over="raise", under="ignore"):
                out = self._horner(coefficients, phi)
        except FloatingPointError:
            with np.errstate(over="ignore", under="ignore", invalid="ignore"):
                out = self._horner(coefficients, phi)
            over = ~np.isfinite(out)
        out[out <= -1.0] = np.nan
        return out, over

    def _scaled(self, phi):
        """``(k, s)`` with ``eta_r = 2^k s``: the series of the coefficients scaled by the
        power of two ``2^-k`` that brings ``sum |A_i|`` below 1 (exact, but for coefficients
        below ``2^(k - 1022)``, which are then negligible), so nothing overflows; NaN where
        ``eta_r <= 0``."""
        coefficients = self._params["coefficients"]
        k = math.frexp(max(abs(a) for a in coefficients))[1] + math.ceil(
            math.log2(len(coefficients)))
        with np.errstate(under="ignore"):
            s = self._horner([math.ldexp(a, -k) for a in coefficients], phi)
            s += math.ldexp(1.0, -k)
        s[s <= 0.0] = np.nan
        return k, s

    @_kernel
    def _log_relative_viscosity(self, phi, phi_m):
        out, over = self._increment(phi)
        np.log1p(out, out=out)
        if over is not None and over.any():  # ln eta_r = k ln 2 + ln s, finite
            k, s = self._scaled(phi[over])
            out[over] = np.log(s) + k * math.log(2.0)
        return out

    @_kernel
    def _relative_viscosity(self, phi, phi_m):
        out, over = self._increment(phi)
        out += 1.0
        if over is not None and over.any():  # eta_r = 2^k s, inf only if beyond the floats
            k, s = self._scaled(phi[over])
            with np.errstate(over="ignore"):
                out[over] = np.ldexp(s, k)
        return out

    may_be_undefined = True

    def _undefined_reason(self) -> str:
        # The base class checks only the phi range; the sign of the polynomial is known only
        # after evaluating it: the kernels give NaN where the series is <= 0.
        return (f"with coefficients = {list(self._params['coefficients'])!r} the series gives "
                "eta_r <= 0, where the model is undefined,")
