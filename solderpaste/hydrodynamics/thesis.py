"""The thesis' model of the forces between neighbouring particles, exactly as it stands.

Section 6.2: the lubrication forces along (6.21), (6.22) and across (6.23)-(6.26) the line of
centres, the equivalent radius (6.24), the equal-volume, equal-centre-distance comparison of an
unequal pair with an equal pair (6.29)-(6.32, Figure 6.14), the electrostatic double-layer
repulsion (6.27), (6.28), Stokes' drag (6.20) and the Peclet and Reynolds numbers (6.18),
(6.19). Chapter 3.1.3: the squeegee blade's resistance on a particle (3.6) and on the paste
roll (3.7). Chapter 4.3.2: the three-particle argument (4.1).

Forces are returned as magnitudes directed against the relative velocity (the thesis' minus
signs give that direction); all quantities SI.

What the text gets wrong, and what is done here
------------------------------------------------
- 6.2.2 A derives ``r2 = (2 - alpha^2)^(1/3) r`` from ``2 r^3 = r1^3 + r2^3``; it is
  ``(2 - alpha^3)^(1/3)``. Figure 6.14 was drawn with the correct form: it reproduces the
  readings f_par = 0.88, f_perp = 0.92 at alpha = 0.9 and 0.64, 0.74 at alpha = 0.8 to 0.01,
  while the printed one gives 0.75, 0.84 and 0.53, 0.66 (tested).
- (6.25) is reprinted in 6.2.2 without its minus sign.
- (6.30)-(6.32) use (6.25), not (6.23): the force across drops the
  ``3(r1 - r2)^2/(5(r1 + r2)^2)`` term. :func:`force_ratio_across` offers both.
- (6.23) with (6.24) as ``r2 -> inf`` is exactly the sphere-wall (3.6), including its
  ``ln(2r/delta)``: the thesis' wall resistance is its own pair formula's limit, and so
  lacks the O(1) constant Goldman, Cox & Brenner found (:mod:`solderpaste.hydrodynamics.wall`).
"""

from __future__ import annotations

import math
from typing import ClassVar

from solderpaste.core.errors import ParameterError
from solderpaste.core.floats import two_product_error
from solderpaste.core.parameters import Parameter
from solderpaste.core.resistance import (
    BEYOND_MAX_GAP,
    PairResistance,
    checked_quantity,
    max_gap_parameter,
)

__all__ = [
    "BOLTZMANN", "ThesisAsymptote", "dimensionless_forces", "electrostatic_amplitude",
    "electrostatic_crossover_gap", "electrostatic_negligible_gap", "electrostatic_repulsion",
    "equal_distance_gap_ratio",
    "equivalent_radius", "flow_regime", "force_ratio_across", "force_ratio_along",
    "lubrication_force_across", "lubrication_force_across_equal", "lubrication_force_along",
    "lubrication_force_along_equal", "partner_size_ratio", "peclet_number", "reynolds_number",
    "squeegee_resistance", "squeegee_resistance_ratio", "stokes_drag", "three_particle_force",
    "wall_resistance",
]

#: Boltzmann's constant [J/K] (exact in the 2019 SI).
BOLTZMANN = 1.380649e-23
_FORMS = ("6.23", "6.25")
_REF = ("The thesis, section 6.2.1 B: (6.21)-(6.26), after Frankel & Acrivos (1967), "
        "Cox (1967, 1974), O'Neill et al. (1967)",)


def _out(x):
    import numpy as np

    return float(x) if np.ndim(x) == 0 else x


def _form(form: str, owner: str) -> str:
    if form not in _FORMS:
        raise ParameterError(f"{owner}: form = {form!r} is not allowed; it must be '6.23' (with "
                             "the 3(r1-r2)^2/(5(r1+r2)^2) term) or '6.25' (without).")
    return form


# -- lubrication forces (6.21)-(6.26) ---------------------------------------------------------
def equivalent_radius(radius_1, radius_2):
    """Equivalent radius ``r_e = 2 (1/r1 + 1/r2)^-1`` [m] of an unequal pair (6.24).

    ``r_e = r`` for equal spheres and ``2 r1`` for a wall (``radius_2 = inf``).

    .. math:: r_e = 2\\left(\\frac{1}{r_1} + \\frac{1}{r_2}\\right)^{-1} \\qquad (6.24)

    Examples
    --------
    >>> equivalent_radius(10e-6, 10e-6)
    1e-05
    """
    r1 = checked_quantity(radius_1, "radius_1", "equivalent_radius", "m")
    r2 = checked_quantity(radius_2, "radius_2", "equivalent_radius", "m", allow_inf=True)
    return _out(2.0 / (1.0 / r1 + 1.0 / r2))


def lubrication_force_along(radius_1, radius_2, gap, velocity, viscosity):
    """Lubrication force [N] between two spheres approaching along their line of centres (6.21).

    .. math:: F_\\parallel = 6\\pi\\eta_0 u_\\parallel \\frac{r_1^2 r_2^2}{(r_1 + r_2)^2}
              \\frac{1}{\\delta}, \\qquad \\delta \\ll r_1, r_2 \\qquad (6.21)

    Parameters
    ----------
    radius_1, radius_2 : float or array_like [m]
        Radii (``radius_2 = inf``: a plane wall, ``6 pi eta u r1^2/delta``).
    gap : float or array_like [m]
        Gap ``delta`` between the surfaces.
    velocity : float or array_like [m/s]
        Relative velocity ``u_par`` along the line of centres (approach positive).
    viscosity : float or array_like [Pa s]
        Liquid viscosity ``eta_0``.

    Examples
    --------
    >>> f = lubrication_force_along(10e-6, 10e-6, 1e-6, 1e-3, 1.0)
    >>> round(f / lubrication_force_along_equal(10e-6, 1e-6, 1e-3, 1.0), 12)   # (6.22)
    1.0
    """
    owner = "lubrication_force_along"
    r1 = checked_quantity(radius_1, "radius_1", owner, "m")
    r2 = checked_quantity(radius_2, "radius_2", owner, "m", allow_inf=True)
    d = checked_quantity(gap, "gap", owner, "m")
    u = checked_quantity(velocity, "velocity", owner, "m/s", positive=False)
    eta = checked_quantity(viscosity, "viscosity", owner, "Pa s")
    # r1 r2/(r1 + r2) written as r1/(1 + r1/r2) so a wall (r2 = inf) needs no special case.
    reduced = r1 / (1.0 + r1 / r2)
    return _out(6.0 * math.pi * eta * u * reduced**2 / d)


def lubrication_force_along_equal(radius, gap, velocity, viscosity):
    """Lubrication force [N] along the line of centres of two equal spheres (6.22).

    .. math:: F_\\parallel = 1.5\\pi\\eta_0 u_\\parallel \\frac{r^2}{\\delta} \\qquad (6.22)
    """
    owner = "lubrication_force_along_equal"
    r = checked_quantity(radius, "radius", owner, "m")
    d = checked_quantity(gap, "gap", owner, "m")
    u = checked_quantity(velocity, "velocity", owner, "m/s", positive=False)
    eta = checked_quantity(viscosity, "viscosity", owner, "Pa s")
    return _out(1.5 * math.pi * eta * u * r**2 / d)


def _log_inverse_gap_ratio(gap_ratio, owner: str):
    import numpy as np

    eps = np.asarray(gap_ratio, dtype=float)
    if np.any(eps >= 1.0):
        bad = eps[eps >= 1.0].flat[0] if eps.ndim else float(eps)
        raise ParameterError(
            f"{owner}: the gap ratio epsilon = delta/r_e = {bad!r} is outside the lubrication "
            "range epsilon < 1 of (6.23)-(6.26), where -ln(epsilon) is no longer positive; use "
            "the exact resistance (model 'jeffrey-onishi') at such gaps.")
    return -np.log(eps)


def lubrication_force_across(radius_1, radius_2, gap, velocity, viscosity, *,
                             form: str = "6.23"):
    """Lubrication force [N] on sphere 1 moving across the line of centres (6.23) or (6.25).

    .. math:: F_\\perp = -\\frac{2\\pi\\eta_0 u_\\perp r_1 r_2}{r_1 + r_2}
              \\left[\\frac{3(r_1 - r_2)^2}{5(r_1 + r_2)^2} + 1\\right]\\ln\\epsilon,
              \\qquad \\epsilon = \\delta/r_e \\ll 1 \\qquad (6.23)

    with ``r_e`` from (6.24); ``form="6.25"`` drops the bracketed correction, as the thesis
    does from 6.2.2 on. ``epsilon >= 1`` is outside the lubrication range: a
    :class:`ParameterError`.
    """
    import numpy as np

    owner = "lubrication_force_across"
    _form(form, owner)
    r1 = checked_quantity(radius_1, "radius_1", owner, "m")
    r2 = checked_quantity(radius_2, "radius_2", owner, "m", allow_inf=True)
    d = checked_quantity(gap, "gap", owner, "m")
    u = checked_quantity(velocity, "velocity", owner, "m/s", positive=False)
    eta = checked_quantity(viscosity, "viscosity", owner, "Pa s")
    reduced = r1 / (1.0 + r1 / r2)                     # r1 r2/(r1 + r2); r1 for a wall
    eps = d / (2.0 * reduced)                           # delta/r_e
    log_inv = _log_inverse_gap_ratio(eps, owner)
    factor = 1.0
    if form == "6.23":
        with np.errstate(invalid="ignore"):
            # (r1 - r2)/(r1 + r2) -> -1 for a wall
            diff = np.where(np.isinf(r2), -1.0, (r1 - r2) / (r1 + np.where(np.isinf(r2), 0, r2)))
        factor = 1.0 + 0.6 * diff**2
    return _out(2.0 * math.pi * eta * u * reduced * factor * log_inv)


def lubrication_force_across_equal(radius, gap, velocity, viscosity):
    """Lubrication force [N] across the line of centres of two equal spheres (6.26).

    .. math:: F_\\perp = -\\pi\\eta_0 u_\\perp r\\ln\\epsilon, \\qquad \\epsilon = \\delta/r
              \\qquad (6.26)
    """
    owner = "lubrication_force_across_equal"
    r = checked_quantity(radius, "radius", owner, "m")
    d = checked_quantity(gap, "gap", owner, "m")
    u = checked_quantity(velocity, "velocity", owner, "m/s", positive=False)
    eta = checked_quantity(viscosity, "viscosity", owner, "Pa s")
    return _out(math.pi * eta * u * r * _log_inverse_gap_ratio(d / r, owner))


# -- the equal-volume, equal-centre-distance comparison (6.29)-(6.32) --------------------------
_ALPHA_MAX = 2.0 ** (1.0 / 3.0)


def partner_size_ratio(alpha):
    """``beta = r2/r`` [1] of the partner of a sphere ``r1 = alpha r`` at equal total volume.

    From ``2 r^3 = r1^3 + r2^3``: ``beta = (2 - alpha^3)^(1/3)``. (The thesis prints
    ``(2 - alpha^2)^(1/3)``, a misprint: its Figure 6.14 was drawn with the cube.)
    ``0 < alpha < 2^(1/3)``.

    ``2 - alpha^3`` cancels as ``alpha -> 2^(1/3)`` (at ``2^(1/3) - 1e-12`` a rounded cube
    leaves three correct digits); it is evaluated error-free instead, by
    :func:`_two_minus_cube`, so ``beta`` keeps full relative accuracy up to the end of the
    range (tested against mpmath within 1e-15 of ``2^(1/3)``).

    Examples
    --------
    >>> round(partner_size_ratio(0.8), 6)
    1.141653
    """
    import numpy as np

    a = checked_quantity(alpha, "alpha", "partner_size_ratio", "1")
    if np.any(a >= _ALPHA_MAX):
        raise ParameterError(f"partner_size_ratio: alpha = {float(np.max(a))!r} is not "
                             f"allowed; at equal total volume alpha < 2^(1/3) = {_ALPHA_MAX:.6f}.")
    return _out(np.cbrt(_two_minus_cube(a)))


def _two_minus_cube(a):
    """``2 - a^3`` for floats ``0 < a < 2^(1/3)``, to within about an ulp however close ``a``
    is to ``2^(1/3)``.

    ``a^2 = p1 + e1`` and ``a p1 = p + e2`` exactly (Dekker's two-product), so
    ``a^3 = p + e2 + a e1``; ``2 - p`` is exact by Sterbenz' lemma where it cancels
    (``a >= 1``, ``p`` in [1, 2]), and the small ``e2 + a e1`` is subtracted last. What is
    lost is the rounding of ``a e1`` and of that sum, below ``2^-105 a^3`` together, against
    ``2 - a^3 >= 9e-16`` for every float ``a`` below ``2^(1/3)``.
    """
    p1 = a * a
    e1 = two_product_error(a, a, p1)
    p = a * p1
    e2 = two_product_error(a, p1, p)
    return (2.0 - p) - (e2 + a * e1)


def equal_distance_gap_ratio(alpha, gap_ratio):
    """``Delta = delta_12/r`` [1]: the unequal pair's gap at the equal pair's centre distance.

    ``Delta = epsilon + (2 - alpha - beta)``. The bracket vanishes quadratically at
    ``alpha = 1`` and subtracting nearly equal numbers would lose its digits there; it is
    evaluated in the exact factored form

    .. math:: 2 - \\alpha - \\beta = \\frac{2(1-\\alpha)^2(1+\\alpha+\\alpha^2)(1+\\alpha+\\beta)}
              {(1+\\beta+\\beta^2)(\\alpha^2+\\alpha\\beta+\\beta^2)}

    (from ``1 - beta^3 = alpha^3 - 1``), which keeps full relative accuracy (tested against
    mpmath).

    Examples
    --------
    >>> round(equal_distance_gap_ratio(0.9, 0.15), 6)
    0.166784
    """
    a = checked_quantity(alpha, "alpha", "equal_distance_gap_ratio", "1")
    eps = checked_quantity(gap_ratio, "gap_ratio", "equal_distance_gap_ratio", "1")
    b = partner_size_ratio(a)
    excess = (2.0 * (1.0 - a) ** 2 * (1.0 + a + a * a) * (1.0 + a + b)
              / ((1.0 + b + b * b) * (a * a + a * b + b * b)))
    return _out(eps + excess)


def dimensionless_forces(alpha, gap_ratio, *, form: str = "6.25"):
    """The four forces of Figures 6.12, 6.13 [1], divided by ``pi eta_0 u r``.

    ``along_equal = 1.5/epsilon`` (6.22); ``along_unequal = 6 alpha^2 beta^2/((alpha +
    beta)^2 Delta)`` (6.29); ``across_equal = -ln(epsilon)`` (6.26); ``across_unequal =
    -2 alpha beta/(alpha + beta) ln[Delta/2 (1/alpha + 1/beta)]`` (6.30, from (6.25); with
    ``form="6.23"`` times ``1 + 3(alpha - beta)^2/(5(alpha + beta)^2)``).

    Returns
    -------
    dict of str to float or numpy.ndarray [1]
    """
    import numpy as np

    owner = "dimensionless_forces"
    _form(form, owner)
    a = checked_quantity(alpha, "alpha", owner, "1")
    eps = checked_quantity(gap_ratio, "gap_ratio", owner, "1")
    a, eps = np.broadcast_arrays(a, eps)
    b = partner_size_ratio(a)
    big_delta = equal_distance_gap_ratio(a, eps)
    reduced = a * b / (a + b)
    factor = 1.0 + 0.6 * ((a - b) / (a + b)) ** 2 if form == "6.23" else 1.0
    return {
        "along_equal": _out(1.5 / eps),
        "along_unequal": _out(6.0 * reduced**2 / big_delta),
        "across_equal": _out(_log_inverse_gap_ratio(eps, owner)),
        "across_unequal": _out(2.0 * reduced * factor
                               * _log_inverse_gap_ratio(big_delta / (2.0 * reduced), owner)),
    }


def force_ratio_along(alpha, gap_ratio):
    """``f_par = F_par12/F_par`` [1]: unequal over equal pair along the line of centres (6.31).

    .. math:: f_\\parallel = \\frac{4\\alpha^2\\beta^2\\epsilon}{(\\alpha+\\beta)^2\\Delta}
              \\qquad (6.31)

    Examples
    --------
    >>> round(force_ratio_along(0.9, 0.15), 3)    # Figure 6.14 reads about 0.88
    0.869
    """
    import numpy as np

    a = checked_quantity(alpha, "alpha", "force_ratio_along", "1")
    eps = checked_quantity(gap_ratio, "gap_ratio", "force_ratio_along", "1")
    b = np.asarray(partner_size_ratio(a))
    big_delta = equal_distance_gap_ratio(a, eps)
    return _out(4.0 * a**2 * b**2 * eps / ((a + b) ** 2 * big_delta))


def force_ratio_across(alpha, gap_ratio, *, form: str = "6.25"):
    """``f_perp = F_perp12/F_perp`` [1]: unequal over equal pair across the line of centres
    (6.32; ``form="6.23"`` keeps the unequal-radius term the thesis drops).

    .. math:: f_\\perp = \\frac{2\\alpha\\beta}{\\alpha+\\beta}
              \\frac{\\ln[\\frac{\\Delta}{2}(\\frac{1}{\\alpha}+\\frac{1}{\\beta})]}{\\ln\\epsilon}
              \\qquad (6.32)

    ``epsilon`` and ``Delta/r_e`` must both be below 1.

    Examples
    --------
    >>> round(force_ratio_across(0.9, 0.15), 3)   # Figure 6.14 reads about 0.92
    0.919
    """
    forces = dimensionless_forces(alpha, gap_ratio, form=form)
    import numpy as np

    return _out(np.asarray(forces["across_unequal"]) / np.asarray(forces["across_equal"]))


# -- the squeegee: a sphere and a plane (3.6), (3.7) -------------------------------------------
def wall_resistance(radius, gap, velocity, viscosity):
    """Resistance [N] of a plate on a sphere moving parallel to it (3.6), Cox (1967, 1974).

    .. math:: F = -\\frac{16}{5}\\pi\\eta_0 r V_\\parallel\\ln\\frac{2r}{\\delta},
              \\qquad r \\gg \\delta \\qquad (3.6)

    The magnitude is returned (the force opposes ``velocity``). It is (6.23) with (6.24) in the
    limit ``r2 -> inf``; Goldman, Cox & Brenner's constant is missing
    (:func:`solderpaste.hydrodynamics.wall.parallel_resistance_near`). ``gap < 2 radius``.
    The formula is :func:`solderpaste.core.blade.blade_resistance`, shared with the squeegee.
    """
    from solderpaste.core.blade import blade_resistance

    return _out(-blade_resistance(viscosity, radius, velocity, gap, owner="wall_resistance"))


def squeegee_resistance(radii, gaps, velocity, viscosity):
    """Total resistance [N] of the squeegee on the ``m`` particles at its face (3.7).

    .. math:: R = -\\frac{16}{5}\\pi\\eta_0 \\sum_{i=1}^{m} r_i V_\\parallel
              \\ln\\frac{2 r_i}{\\delta_i} \\qquad (3.7)

    ``radii`` and ``gaps`` [m] broadcast together; the magnitude is returned.
    """
    import numpy as np

    return float(np.sum(wall_resistance(radii, gaps, velocity, viscosity)))


def squeegee_resistance_ratio(gap_ratio, reference_gap_ratio=0.2):
    """``R(g)/R(g_ref)`` [1] from (3.7) when every gap is ``g r_i``: ``ln(2/g)/ln(2/g_ref)``,
    whatever the radii. The thesis' liquid-rich layer, 0.3 r against 0.2 r: 0.824, "about
    20 %" less.

    Examples
    --------
    >>> round(squeegee_resistance_ratio(0.3, 0.2), 4)
    0.8239
    """
    from solderpaste.core.blade import blade_resistance_ratio

    return _out(blade_resistance_ratio(gap_ratio, reference_gap_ratio,
                                       owner="squeegee_resistance_ratio"))


# -- three particles on a line (4.1) ---------------------------------------------------------
def three_particle_force(radius, mean_gap, offset, velocity, viscosity):
    """Lubrication force [N] on the middle one of three equal particles on a line (4.1).

    Its gaps to the neighbours are ``h + dh`` and ``h - dh``:

    .. math:: F = \\pi\\eta_0 u r\\left[\\ln\\left(1 + \\frac{r}{h + \\delta h}\\right)
              + \\ln\\left(1 + \\frac{r}{h - \\delta h}\\right)\\right]
              = \\pi\\eta_0 u r\\ln\\left[1 + \\frac{r(2h + r)}{h^2 - \\delta h^2}\\right]
              \\qquad (4.1)

    smallest at ``dh = 0``: evenly spaced particles feel the least force. Computed from the
    second (product) form, with ``h^2 - dh^2 = (h - dh)(h + dh)``; ``|offset| < mean_gap``.

    (4.1) is as the thesis prints it in 4.1 ("detail see Chapter 6"): each term is a
    regularised form of the force *across* the line of centres, (6.26)
    ``pi eta_0 u r ln(r/delta)``, although three particles on a line moving along it squeeze
    their gaps, where the squeeze force (6.22) ``1.5 pi eta_0 u r^2 / delta`` applies
    (:func:`lubrication_force_along_equal`): summed over the two gaps it is
    ``1.5 pi eta_0 u r^2 2h / (h^2 - dh^2)``, also smallest at ``dh = 0``. The thesis'
    conclusion holds either way, but the magnitudes of (4.1) are not those of (6.22): cite
    them as (4.1).
    """
    import numpy as np

    owner = "three_particle_force"
    r = checked_quantity(radius, "radius", owner, "m")
    h = checked_quantity(mean_gap, "mean_gap", owner, "m")
    dh = checked_quantity(offset, "offset", owner, "m", positive=False)
    u = checked_quantity(velocity, "velocity", owner, "m/s", positive=False)
    eta = checked_quantity(viscosity, "viscosity", owner, "Pa s")
    if np.any(np.abs(dh) >= h):
        raise ParameterError(f"{owner}: offset must satisfy |offset| < mean_gap (both gaps "
                             "h - dh and h + dh positive); a particle would touch its neighbour.")
    product = (h - dh) * (h + dh)
    return _out(math.pi * eta * u * r * np.log1p(r * (2.0 * h + r) / product))


# -- other forces (6.20), (6.27), (6.28) -------------------------------------------------------
def stokes_drag(radius, velocity, viscosity):
    """Stokes' drag [N] of a sphere moving through the liquid (6.20): ``6 pi eta_0 u_r r``."""
    owner = "stokes_drag"
    r = checked_quantity(radius, "radius", owner, "m")
    u = checked_quantity(velocity, "velocity", owner, "m/s", positive=False)
    eta = checked_quantity(viscosity, "viscosity", owner, "Pa s")
    return _out(6.0 * math.pi * eta * u * r)


def electrostatic_amplitude(permittivity, surface_potential):
    """Amplitude ``|F0| = 2 pi nu Psi^2`` [N] of the double-layer repulsion (6.28).

    Parameters
    ----------
    permittivity : float or array_like [F/m]
        Absolute electrical permittivity ``nu`` of the liquid (``epsilon_r epsilon_0``).
    surface_potential : float or array_like [V]
        Surface potential ``Psi`` of the particles (far apart).
    """
    owner = "electrostatic_amplitude"
    nu = checked_quantity(permittivity, "permittivity", owner, "F/m")
    psi = checked_quantity(surface_potential, "surface_potential", owner, "V", positive=False)
    return _out(2.0 * math.pi * nu * psi**2)


def electrostatic_repulsion(radius, gap, debye_length, surface_potential, permittivity):
    """Double-layer repulsion [N] between two equal particles (6.27), Takamura et al. (1981).

    .. math:: F_{rep} = F_0\\frac{\\tau e^{-\\tau\\epsilon}}{1 - e^{-\\tau\\epsilon}}
              = \\frac{F_0 \\tau}{e^{\\tau\\epsilon} - 1}, \\qquad
              \\tau = \\kappa r, \\ \\epsilon = \\delta/r \\qquad (6.27)

    with ``F0`` from (6.28) and ``kappa^-1`` the Debye length. Evaluated with ``expm1``, so it
    keeps full accuracy at small ``tau epsilon`` (where it tends to ``F0/epsilon``).
    """
    import numpy as np

    owner = "electrostatic_repulsion"
    r = checked_quantity(radius, "radius", owner, "m")
    d = checked_quantity(gap, "gap", owner, "m")
    debye = checked_quantity(debye_length, "debye_length", owner, "m")
    f0 = electrostatic_amplitude(permittivity, surface_potential)
    tau = r / debye
    with np.errstate(over="ignore"):
        return _out(f0 * tau / np.expm1(d / debye))


def electrostatic_negligible_gap(debye_length):
    """Gap [m] beyond which the repulsion is negligible against the hydrodynamic force:
    ``epsilon > 4.5/tau``, i.e. ``delta > 4.5`` Debye lengths (6.2.1 C)."""
    return _out(4.5 * checked_quantity(debye_length, "debye_length",
                                       "electrostatic_negligible_gap", "m"))


def electrostatic_crossover_gap(radius, debye_length, surface_potential, permittivity,
                                velocity, viscosity, *, fraction: float = 1.0):
    """Gap [m] beyond which the repulsion (6.27) is below ``fraction`` times the lubrication
    force along the line of centres (6.22) of the same pair.

    Both forces grow like ``1/delta`` as the gap closes, so their ratio falls from
    ``R0 = F0/(1.5 pi eta u r)`` at contact as ``z/(e^z - 1)``, ``z = delta/debye_length``;
    the crossing solves ``z/(e^z - 1) = fraction/R0`` in closed form,
    ``z = -c - W_{-1}(-c e^{-c})`` with ``c = fraction/R0`` (Lambert's W). Zero when the
    repulsion is below ``fraction`` of the lubrication force at every gap (``c >= 1``).
    """
    import numpy as np
    from scipy.special import lambertw

    owner = "electrostatic_crossover_gap"
    r = checked_quantity(radius, "radius", owner, "m")
    debye = checked_quantity(debye_length, "debye_length", owner, "m")
    u = checked_quantity(velocity, "velocity", owner, "m/s")
    eta = checked_quantity(viscosity, "viscosity", owner, "Pa s")
    frac = checked_quantity(fraction, "fraction", owner, "1")
    f0 = electrostatic_amplitude(permittivity, surface_potential)
    c = frac * 1.5 * math.pi * eta * u * r / f0
    c, debye = np.broadcast_arrays(np.asarray(c, dtype=float), debye)
    z = np.zeros_like(c)
    inside = c < 1.0
    ci = c[inside]
    z[inside] = (-ci - lambertw(-ci * np.exp(-ci), k=-1).real)
    return _out(z * debye)


# -- dimensionless numbers (6.18), (6.19) -----------------------------------------------------
def peclet_number(diameter, shear_rate, viscosity, temperature):
    """Peclet number ``Pe = eta_0 d^3 gamma'/(k T)`` [1] (6.18), as the thesis writes it
    (without the 6 pi/8 of ``6 pi eta a^3 gamma'/kT``)."""
    owner = "peclet_number"
    d = checked_quantity(diameter, "diameter", owner, "m")
    g = checked_quantity(shear_rate, "shear_rate", owner, "1/s")
    eta = checked_quantity(viscosity, "viscosity", owner, "Pa s")
    t = checked_quantity(temperature, "temperature", owner, "K")
    return _out(eta * d**3 * g / (BOLTZMANN * t))


def reynolds_number(diameter, shear_rate, viscosity, density):
    """Particle Reynolds number ``Re = rho_0 gamma' d^2/eta_0`` [1] (6.19)."""
    owner = "reynolds_number"
    d = checked_quantity(diameter, "diameter", owner, "m")
    g = checked_quantity(shear_rate, "shear_rate", owner, "1/s")
    eta = checked_quantity(viscosity, "viscosity", owner, "Pa s")
    rho = checked_quantity(density, "density", owner, "kg/m3")
    return _out(rho * g * d**2 / eta)


def flow_regime(diameter, shear_rate, viscosity, temperature, density, *,
                brownian_below: float = 1.0, inertial_above: float = 1.0) -> dict:
    """Peclet and Reynolds numbers of a paste at a shear rate, and the regime they imply.

    Brownian motion matters where ``Pe < brownian_below`` (the thesis: where "much lower than
    one"), particle inertia where ``Re > inertial_above``.

    Returns
    -------
    dict
        ``peclet_number``, ``reynolds_number`` [1], ``brownian`` and ``inertial`` (bool).

    Examples
    --------
    >>> r = flow_regime(50e-6, 100.0, 1.0, 298.15, 1000.0)
    >>> r["brownian"], r["inertial"], f"{r['peclet_number']:.2e}"
    (False, False, '3.04e+09')
    """
    import numpy as np

    pe = peclet_number(diameter, shear_rate, viscosity, temperature)
    re = reynolds_number(diameter, shear_rate, viscosity, density)
    return {"peclet_number": pe, "reynolds_number": re,
            "brownian": bool(np.all(np.asarray(pe) < brownian_below)),
            "inertial": bool(np.all(np.asarray(re) > inertial_above))}


# -- the thesis' asymptote as a resistance model ------------------------------------------------
class ThesisAsymptote(PairResistance):
    """The thesis' leading-order lubrication forces written as ``X11A`` and ``Y11A``.

    Along the line of centres (6.21): ``X11A = 2 lam^2/((1 + lam)^3 xi)``, which is Jeffrey &
    Onishi's ``g1/xi``. Across it (6.23) with (6.24):
    ``Y11A = 4 lam (2 + lam + 2 lam^2)/(15 (1 + lam)^3) ln(1/epsilon)``, ``epsilon = delta/r_e
    = xi (1 + lam)^2/(4 lam)``; its coefficient is Jeffrey & Onishi's ``g2``, its logarithm's
    argument differs from theirs (``xi``) by an O(1) factor for unequal spheres.
    ``across="6.25"`` drops the unequal-radius term: ``Y11A = lam/(3(1 + lam))
    ln(1/epsilon)``. For ``lam = inf`` (a wall, ``xi = delta/a1``): ``1/xi`` and
    ``(8/15) ln(2/xi)``, the thesis' (3.6).

    Declared for ``epsilon < max_gap`` (1 by default and at most, where ``ln(1/epsilon)``
    changes sign); a gap where either force is not positive is refused (or NaN with
    ``errors="nan"``), whatever ``beyond_max_gap`` says.

    Examples
    --------
    >>> model = ThesisAsymptote()
    >>> model.squeeze(0.01, 1.0), round(model.shear(0.001, 1.0), 4)
    (25.0, 1.1513)
    """

    name = "thesis-asymptote"
    summary = "The thesis' leading-order lubrication forces (6.21)-(6.26) as X11A, Y11A"
    references = _REF
    gap_measure: ClassVar[str] = "epsilon = delta/r_e (6.24)"
    parameters = PairResistance.parameters + (
        Parameter("across", "6.23", "", "the force across the line of centres: '6.23' (with "
                  "the unequal-radius term) or '6.25' (without, as in (6.30)-(6.32))",
                  kind="str", choices=_FORMS),
        # At most 1: beyond epsilon = 1 the force across, ln(1/epsilon), is negative.
        max_gap_parameter(1.0, "epsilon = delta/r_e, r_e = 2 a1 a2/(a1 + a2) (6.24)",
                          high=1.0),
        BEYOND_MAX_GAP,
    )

    def _squeeze(self, xi, lam):
        import numpy as np

        # 2 lam^2/((1 + lam)^3 xi) as 2 u^2/((1 + lam) xi), u = lam/(1 + lam): no lam^2 to
        # overflow (inf/inf = NaN) for a huge size ratio.
        with np.errstate(invalid="ignore", over="ignore"):
            u = lam / (1.0 + lam)
            finite = 2.0 * u * u / ((1.0 + lam) * xi)
        return np.where(np.isinf(lam), 1.0 / xi, finite)

    def _gap_measure(self, xi, lam):
        import numpy as np

        with np.errstate(invalid="ignore", over="ignore"):
            finite = xi * (1.0 + lam) / (4.0 * (lam / (1.0 + lam)))
        return np.where(np.isinf(lam), xi / 2.0, finite)

    def _shear(self, xi, lam):
        import numpy as np

        wall = np.isinf(lam)
        lam_f = np.where(wall, 1.0, lam)
        # In u = lam/(1 + lam): 4 lam (2 + lam + 2 lam^2)/(15 (1 + lam)^3)
        # = (4/15) u (2 - 3 u/(1 + lam)), with no lam^2 to overflow for a huge size ratio.
        u = lam_f / (1.0 + lam_f)
        if self.across == "6.23":
            factor = np.where(wall, 8.0 / 15.0, 4.0 / 15.0 * u * (2.0 - 3.0 * u / (1.0 + lam_f)))
        else:
            factor = np.where(wall, 1.0 / 3.0, u / 3.0)
        # ln(1/epsilon) = ln 4 + ln lam - 2 ln(1 + lam) - ln(xi), without forming epsilon
        log_inv = np.where(wall, np.log(2.0) - np.log(xi),
                           np.log(4.0) + np.log(lam_f) - 2.0 * np.log1p(lam_f) - np.log(xi))
        return factor * log_inv
