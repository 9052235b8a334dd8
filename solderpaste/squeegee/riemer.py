"""Riemer's paste-roll pressures and lift force (thesis 2.2, equations (2.6), (2.7)).

Riemer's Newtonian corner flow in the wedge of angle ``alpha`` between squeegee and screen,
driven by the screen moving at ``V`` relative to the squeegee, gives at distance ``r`` from the
contact line the pressures

.. math::

    p_{sq} = \\frac{1}{r}\\,\\frac{2\\alpha\\sin\\alpha}{\\alpha^2 - \\sin^2\\alpha}\\,\\eta V,
    \\qquad
    p_{sc} = \\frac{1}{r}\\,\\frac{2\\sin^2\\alpha}{\\alpha^2 - \\sin^2\\alpha}\\,\\eta V
    \\qquad (2.6)

on the squeegee and on the screen, and the lift on the squeegee (per unit length)

.. math:: F_{lift} = \\int_0^Q p_{sq}\\,dr
          = f(Q)\\,\\frac{2\\alpha\\sin\\alpha}{\\alpha^2-\\sin^2\\alpha}\\,\\eta V \\qquad (2.7)

with ``f(Q)`` a dimensionless factor growing with the quantity ``Q`` of ink or paste (the
integral of ``1/r`` diverges at the contact line; ``f(Q)`` is its logarithm between a cut-off
and the roll size, e.g. :func:`roll_factor`).

Numerics: as ``alpha -> 0`` the denominator ``alpha^2 - sin^2 alpha = alpha^4/3 - ...``
cancels catastrophically (direct evaluation loses half the digits at ``alpha = 1e-4``
and all of them at ``1e-8``). It is
computed as ``(alpha - sin alpha)(alpha + sin alpha)`` with ``alpha - sin alpha`` from its
series, and the coefficients in scaled form, so they keep full precision down to angles whose
coefficient ``~ 6/alpha^2`` overflows (below ``alpha ~ 1.8e-154``), where they are ``inf``.
The pressures and the lift are not taken as that coefficient times ``eta V/r``: each factor is
split into its mantissa and its power of two and the powers are summed, so a product is
``inf`` or ``0`` only where its exact value is beyond the floats (``alpha = 1e-155`` with
``eta V/r = 1e-3`` gives ``6e307`` Pa, not ``inf``), zero speed gives exactly zero at any
angle, and no RuntimeWarning escapes; the tests compare them with mpmath from ``1e-300`` rad.
"""

from __future__ import annotations

import math

from solderpaste.core.errors import ParameterError
from solderpaste.core.parameters import broadcast_together

__all__ = ["riemer_coefficients", "riemer_lift_force", "riemer_pressures", "roll_factor"]

#: Up to this angle [rad] ``alpha - sin(alpha)`` is summed as its series.
_SERIES_UP_TO = 1.0
_SERIES_TERMS = 11  # (2k+1)! grows so fast that 11 terms reach 1e-21 relative at alpha = 1


def _angles(angle, owner: str):
    import numpy as np

    try:
        a = np.asarray(angle, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(f"{owner}: angle = {angle!r} must be a number of radians.") from None
    bad = ~np.isfinite(a) | (a <= 0.0) | (a > math.pi)
    if np.any(bad):
        first = a[bad].flat[0] if a.ndim else float(a)
        raise ParameterError(f"{owner}: wedge angle = {first!r} rad is not allowed; it must be "
                             "in (0, pi] (the angle between squeegee and screen).")
    return a


def _scaled_parts(a):
    """``sin(a)/a``, ``(a - sin a)/a^3`` and ``(a + sin a)/a``, accurate for small ``a``."""
    import numpy as np

    sinc = np.sin(a) / a
    q = np.empty_like(a)
    small = a <= _SERIES_UP_TO
    if np.any(small):
        x2 = a[small] ** 2
        # (a - sin a)/a^3 = sum_k (-1)^k a^(2k) / (2k+3)!
        term = np.full_like(x2, 1.0 / 6.0)
        total = np.zeros_like(x2)
        for k in range(_SERIES_TERMS):
            total += term
            term = -term * x2 / ((2 * k + 4) * (2 * k + 5))
        q[small] = total
    big = ~small
    q[big] = (a[big] - np.sin(a[big])) / a[big] ** 3
    p = 1.0 + sinc
    return sinc, q, p


def _coefficient_parts(angle, owner: str):
    """``(alpha, c, s)``, arrays of the shape of ``angle``: the squeegee factor is
    ``c/alpha^2`` and the screen factor ``c s/alpha^2``."""
    import numpy as np

    a = _angles(angle, owner)
    sinc, q, p = _scaled_parts(np.atleast_1d(a))
    # alpha^2 - sin^2 alpha = alpha^4 q p, so the factors are (2 sinc / (q p)) / alpha^2 times
    # 1 (squeegee) or sinc (screen): no cancellation, no underflow of alpha^4.
    return a, (2.0 * sinc / (q * p)).reshape(a.shape), sinc.reshape(a.shape)


def _product(numerators, denominators):
    """``prod(numerators)/prod(denominators)``, each factor a non-negative float array, ``inf``
    or ``0`` only where the exact value is beyond the floats: the mantissas (in [1/2, 1)) are
    multiplied and the powers of two summed, so no partial product over- or underflows.
    Rounded once per factor, and once more where the result is subnormal."""
    import numpy as np

    mantissa, exponent = 1.0, 0
    for x in numerators:
        m, e = np.frexp(x)
        mantissa, exponent = mantissa * m, exponent + e
    for x in denominators:
        m, e = np.frexp(x)
        mantissa, exponent = mantissa / m, exponent - e
    with np.errstate(over="ignore", under="ignore"):
        return np.ldexp(mantissa, exponent)


def _shaped(out):
    import numpy as np

    out = np.asarray(out, dtype=float)
    return float(out) if out.ndim == 0 else out


def riemer_coefficients(angle):
    """The angular factors of (2.6): ``2 alpha sin(alpha)/(alpha^2 - sin^2 alpha)`` (squeegee)
    and ``2 sin^2(alpha)/(alpha^2 - sin^2 alpha)`` (screen) [1].

    Parameters
    ----------
    angle : float or array_like [rad]
        Wedge angle ``alpha`` in ``(0, pi]``.

    Returns
    -------
    squeegee, screen : float or numpy.ndarray [1]
        Full precision (mpmath, 1e-14) wherever they are below the largest float; ``inf``
        (no warning) below ``alpha ~ 1.8e-154`` rad, where ``~ 6/alpha^2`` is beyond it.

    Examples
    --------
    As ``alpha -> 0`` the factors approach ``6/alpha^2 - 1/5`` and ``6/alpha^2 - 6/5``:

    >>> sq, sc = riemer_coefficients(1e-3)
    >>> round(sq - 6e6, 6), round(sc - 6e6, 6)
    (-0.2, -1.2)
    """
    a, base, sinc = _coefficient_parts(angle, "riemer_coefficients")
    return _shaped(_product((base,), (a, a))), _shaped(_product((base, sinc), (a, a)))


def riemer_pressures(angle, viscosity, speed, distance):
    """Riemer's pressures (2.6) [Pa] on the squeegee and on the screen.

    Parameters
    ----------
    angle : float or array_like [rad]
        Wedge angle ``alpha``.
    viscosity : float or array_like [Pa s]
        Newtonian viscosity ``eta`` of the ink or paste.
    speed : float or array_like [m/s]
        Squeegee speed ``V``.
    distance : float or array_like [m]
        Distance ``r > 0`` from the squeegee–screen contact line.

    Returns
    -------
    p_squeegee, p_screen : float or numpy.ndarray [Pa]
        Exactly 0 where ``eta V = 0``; ``inf`` only where the exact pressure is beyond the
        largest float. Not the coefficient times ``eta V/r``, which would be ``inf`` wherever
        the coefficient alone overflows (``alpha < 1.8e-154`` rad, ``6e307`` Pa at
        ``alpha = 1e-155``, ``eta V/r = 1e-3``) and NaN at zero speed there.
    """
    import numpy as np

    from solderpaste.squeegee.motion import checked

    eta = checked(viscosity, "viscosity", "riemer_pressures", units="Pa s")
    v = checked(speed, "speed", "riemer_pressures", units="m/s")
    r = checked(distance, "distance", "riemer_pressures", positive=True, units="m")
    a, base, sinc = _coefficient_parts(angle, "riemer_pressures")
    a_b, eta, v, r = broadcast_together(
        {"angle": a, "viscosity": eta, "speed": v, "distance": r}, "riemer_pressures")
    a, base, sinc = (np.broadcast_to(x, a_b.shape) for x in (a, base, sinc))
    p_sq = _product((base, eta, v), (r, a, a))
    p_sc = _product((base, sinc, eta, v), (r, a, a))
    return _shaped(p_sq), _shaped(p_sc)


def riemer_lift_force(angle, viscosity, speed, roll_factor=1.0):
    """Riemer's lift force (2.7) [N/m] on the squeegee, per unit length of the blade.

    ``roll_factor`` is the thesis' ``f(Q)`` [1], growing with the quantity of paste in front
    of the squeegee (see :func:`roll_factor`). Like :func:`riemer_pressures`, exactly 0 where
    ``f(Q) eta V = 0`` and ``inf`` only where the exact force is beyond the largest float.
    """
    import numpy as np

    from solderpaste.squeegee.motion import checked

    eta = checked(viscosity, "viscosity", "riemer_lift_force", units="Pa s")
    v = checked(speed, "speed", "riemer_lift_force", units="m/s")
    fq = checked(roll_factor, "roll_factor", "riemer_lift_force")
    a, base, _ = _coefficient_parts(angle, "riemer_lift_force")
    a_b, eta, v, fq = broadcast_together(
        {"angle": a, "viscosity": eta, "speed": v, "roll_factor": fq}, "riemer_lift_force")
    a, base = (np.broadcast_to(x, a_b.shape) for x in (a, base))
    return _shaped(_product((fq, base, eta, v), (a, a)))


def roll_factor(roll_size, cutoff):
    """``f(Q) = ln(roll_size/cutoff)`` [1]: the integral of ``1/r`` in (2.7) from a cut-off
    distance (e.g. the paste's largest particle, below which the continuum fails) to the size
    of the roll. Our reading of ``f(Q)``; the thesis does not define it further."""
    import numpy as np

    from solderpaste.squeegee.motion import checked

    q = checked(roll_size, "roll_size", "roll_factor", positive=True, units="m")
    c = checked(cutoff, "cutoff", "roll_factor", positive=True, units="m")
    if np.any(c > q):
        raise ParameterError("roll_factor: the cut-off must not exceed the roll size.")
    out = np.log(q / c)
    return float(out) if out.ndim == 0 else out
