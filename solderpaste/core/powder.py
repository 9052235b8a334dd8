"""Powder practice: IPC J-STD-005 powder types and the Morris stencil rule.

Powder practice speaks of particle **diameters** (sieve openings, laser-diffraction channels,
the J-STD-005 bands, the Morris rule); the distributions describe **radii**. Every name here
says which it is.

References
----------
.. [1] IPC J-STD-005A, Requirements for Soldering Pastes (2012), Table 3-2: powder types by
   the particle size range holding at least 80 % of the powder (by mass).
.. [2] Morris et al. (1991), as cited in thesis section 2.1.1: the diameter of the largest
   particle should not exceed one half of the stencil thickness ("for a 102 µm thick stencil,
   the largest solder particles should be smaller than 51 µm").
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from solderpaste.core.errors import ParameterError

if TYPE_CHECKING:  # pragma: no cover
    from solderpaste.core.distribution import SizeDistribution

__all__ = ["POWDER_TYPES", "REQUIRED_FRACTION", "PowderType", "MorrisRule", "classify",
           "morris_rule", "largest_allowed_diameter", "types_for_stencil"]

#: J-STD-005 powder types: type -> (smallest, largest) particle **diameter** [m] of the band
#: that must hold at least 80 % of the powder. Types 3–6 as in the issue; 1, 2 and 7 from the
#: same table of the standard.
POWDER_TYPES: dict[int, tuple[float, float]] = {
    1: (75e-6, 150e-6),
    2: (45e-6, 75e-6),
    3: (25e-6, 45e-6),
    4: (20e-6, 38e-6),
    5: (15e-6, 25e-6),
    6: (5e-6, 15e-6),
    7: (2e-6, 11e-6),
}

#: The fraction of the powder its type's band must hold.
REQUIRED_FRACTION = 0.8

#: Above this fraction outside its band on the coarse side, a powder's description
#: (``str(PowderType)``) says how much is oversize. A reporting threshold of this package, not
#: a J-STD-005 oversize limit (those are not part of this package's specification).
OVERSIZE_NOTE = 0.02

#: A stencil thicker than this [m] is no stencil: most likely micrometres given as metres.
_THICKEST_STENCIL = 1e-2
#: A powder whose largest diameter is below this [m] is a real powder in metres (not one of
#: the thesis' scale-free powders of mean radius 1).
_REAL_POWDER = 1e-3

#: Relative slack in the Morris comparison: "76 um" converted to metres and halved must still
#: admit a 38 um particle (rounding of unit conversions, not a physical tolerance).
_ROUNDING = 1e-12


@dataclass(frozen=True)
class PowderType:
    """The J-STD-005 classification of a powder.

    ``str()`` names the type and band, the fractions below and above it, the coarser types
    the powder qualifies for too and, above ``OVERSIZE_NOTE`` (2 %), the oversize fraction.

    Attributes
    ----------
    type : int or None
        The finest type whose band holds at least ``required_fraction`` of the powder, or
        None if no band does.
    fraction : float [1]
        The fraction of the powder inside that type's band (NaN when ``type`` is None).
    fractions : dict of int to float [1]
        The fraction inside every type's band.
    qualifying : tuple of int
        Every type whose band holds enough.
    weighting : {"volume", "number"}
        What the fractions count.
    required_fraction : float [1]
    fraction_below, fraction_above : float [1]
        The fraction of the powder finer than the chosen band's smallest diameter and coarser
        than its largest (by the same ``weighting``; ``fraction_below + fraction +
        fraction_above = 1``), NaN when ``type`` is None. Only the nominal band is checked:
        J-STD-005's limits on oversize particles are not, so a powder of type 4 may still
        have several percent above 38 µm -- ``fraction_above`` says how much.
    notes : tuple of str
        Remarks on the input, e.g. that the sizes look like micrometres given as metres.
    """

    type: int | None
    fraction: float
    fractions: dict[int, float] = field(repr=False)
    qualifying: tuple[int, ...]
    weighting: str
    required_fraction: float
    fraction_below: float = float("nan")
    fraction_above: float = float("nan")
    notes: tuple[str, ...] = ()

    @property
    def coarser_qualifying(self) -> tuple[int, ...]:
        """The coarser types (smaller numbers) whose band holds enough too."""
        return tuple(t for t in self.qualifying if self.type is not None and t < self.type)

    def __str__(self) -> str:
        by = f"by {self.weighting}"
        if self.type is None:
            best = max(self.fractions, key=self.fractions.get)
            text = (f"no J-STD-005 type (best: type {best} with "
                    f"{100 * self.fractions[best]:.1f} % {by} in {_band(best)})")
        else:
            text = (f"type {self.type}: {100 * self.fraction:.1f} % {by} in "
                    f"{_band(self.type)}, {100 * self.fraction_below:.1f} % below, "
                    f"{100 * self.fraction_above:.1f} % above")
            coarser = self.coarser_qualifying
            if coarser:
                text += ("; also qualifies as type " + ", ".join(str(t) for t in coarser)
                         + " (coarser)")
            if self.fraction_above > OVERSIZE_NOTE:
                largest = POWDER_TYPES[self.type][1] * 1e6
                text += (f"; more than {100 * OVERSIZE_NOTE:g} % oversize (above {largest:g} "
                         "µm; the standard's oversize limits are not checked)")
        return "; ".join((text, *self.notes))


@dataclass(frozen=True)
class MorrisRule:
    """The Morris rule for one powder and stencil: largest diameter <= stencil thickness / 2.

    ``bool(result)`` is :attr:`holds`.

    Attributes
    ----------
    holds : bool
    largest_diameter : float [m]
        The diameter at the stated quantile (twice the radius quantile).
    limit : float [m]
        Half the stencil thickness: the largest diameter the rule allows.
    stencil_thickness : float [m]
    quantile : float [1]
        Which quantile was taken as "the largest particle".
    weighting : {"number", "volume"}
    margin : float [m]
        ``limit - largest_diameter`` (negative when the rule fails).
    """

    holds: bool
    largest_diameter: float
    limit: float
    stencil_thickness: float
    quantile: float
    weighting: str

    @property
    def margin(self) -> float:
        return self.limit - self.largest_diameter

    def __bool__(self) -> bool:
        return self.holds

    def __str__(self) -> str:
        verdict = "holds" if self.holds else "fails"
        return (f"Morris rule {verdict}: largest diameter {self.largest_diameter * 1e6:.4g} µm "
                f"(the {self.quantile:g} quantile by {self.weighting}) against "
                f"{self.limit * 1e6:.4g} µm, half the {self.stencil_thickness * 1e6:.4g} µm "
                "stencil")


def _band(t: int) -> str:
    lo, hi = POWDER_TYPES[t]
    return f"{lo * 1e6:g}–{hi * 1e6:g} µm diameter"


def _check_fraction(value: float, name: str, where: str, *, low_open: bool = True) -> float:
    from solderpaste.core.distribution import as_real

    number = as_real(value)  # numpy scalars and 0-d arrays too; bools refused
    if number is None or not ((0.0 < number <= 1.0) if low_open else (0.0 <= number <= 1.0)):
        raise ParameterError(f"{where}: {name} = {value!r} is not allowed; it must be a "
                             f"number in {'(0' if low_open else '[0'}, 1].")
    return number


def classify(distribution: SizeDistribution, *, weighting: str = "volume",
             required_fraction: float = REQUIRED_FRACTION) -> PowderType:
    """The J-STD-005 type of a powder: the finest type whose **diameter** band holds at least
    ``required_fraction`` of it.

    When several types qualify (a narrow powder of 26–37 µm is inside both the type 3 and the
    type 4 band), the finest is returned and the coarser ones are listed
    (:attr:`PowderType.coarser_qualifying`). Only the nominal band is checked -- the fraction
    it must hold, not J-STD-005's limits on oversize particles -- so the result also reports
    the fractions below and above the chosen band (:attr:`PowderType.fraction_above`: a
    normal powder of diameters 33 ± 3 µm is type 4 with 7.9 % by mass above 38 µm). J-STD-005
    counts by mass, hence ``weighting="volume"``.

    Where every band holds nothing and the median diameter is above 1 mm, the result's notes
    say that the sizes look like micrometres given as metres (give them with a unit,
    ``"15 um"``); scale-free sizes (the thesis' mean radius 1) are allowed and classify as no
    type.

    Examples
    --------
    >>> import solderpaste
    >>> from solderpaste.core.powder import classify
    >>> powder = solderpaste.load("distribution", "normal", mean=17.5e-6, std=2e-6)
    >>> classify(powder).type   # diameters 35 ± 4 µm
    3
    """
    import numpy as np

    where = "powder_type"
    required_fraction = _check_fraction(required_fraction, "required_fraction", where)
    dist = distribution.weighted(weighting, where)  # (checks weighting)
    fractions = {t: float(distribution.fraction_within(lo, hi, size="diameter",
                                                       weighting=weighting))
                 for t, (lo, hi) in POWDER_TYPES.items()}
    qualifying = tuple(t for t, f in fractions.items() if f >= required_fraction)
    best = max(qualifying) if qualifying else None
    below = above = float("nan")
    if best is not None:
        lo, hi = POWDER_TYPES[best]
        # strictly below the band (an atom at its lower edge is inside it) and above it
        start = float(np.nextafter(0.5 * lo, 0.0)) if dist.atoms()[0].size else 0.5 * lo
        below, above = float(dist.cdf(start)), float(dist.sf(0.5 * hi))
    notes: list[str] = []
    if not any(fractions.values()):
        median = 2.0 * dist.median
        if median > _REAL_POWDER:
            notes.append(f"the sizes look like micrometres given as metres (median diameter "
                         f"{median:.3g} m by {weighting}): give them with a unit, e.g. "
                         "\"15 um\"")
    return PowderType(type=best, fraction=fractions[best] if best is not None else float("nan"),
                      fractions=fractions, qualifying=qualifying, weighting=weighting,
                      required_fraction=required_fraction, fraction_below=below,
                      fraction_above=above, notes=tuple(notes))


def largest_allowed_diameter(stencil_thickness: float) -> float:
    """The largest particle **diameter** [m] the Morris rule allows: half the stencil
    thickness [m] (a number: NumPy scalars and 0-d arrays too; scale-free thicknesses, for the
    thesis' powders of mean radius 1, are allowed here)."""
    from solderpaste.core.distribution import as_real

    thickness = as_real(stencil_thickness)
    if thickness is None or not 0.0 < thickness < math.inf:
        raise ParameterError(f"morris_rule: stencil_thickness = {stencil_thickness!r} is not "
                             "allowed; it must be a finite thickness > 0 in m (e.g. 102e-6).")
    return 0.5 * thickness


def _not_a_stencil(stencil_thickness: float, where: str, what: str) -> ParameterError:
    return ParameterError(
        f"{where}: stencil_thickness = {stencil_thickness!r} m is not allowed {what}: a "
        f"stencil is thinner than {_THICKEST_STENCIL * 100:g} cm (are these micrometres "
        "given as metres?); give it in metres, e.g. 102e-6, or with a unit, e.g. \"0.1 mm\".")


def morris_rule(distribution: SizeDistribution, stencil_thickness: float, *,
                quantile: float = 0.999, weighting: str = "number") -> MorrisRule:
    """Whether the powder's largest particle **diameter** is at most half the stencil
    thickness (Morris et al., thesis 2.1.1).

    Parameters
    ----------
    distribution : SizeDistribution
        The powder (radii).
    stencil_thickness : float [m]
    quantile : float [1]
        The quantile of the radius taken as the largest particle (``1``: the upper end of the
        support, infinite for normal and log-normal powders).
    weighting : {"number", "volume"}
        Quantile of the particles or of the powder's volume (mass):
        ``distribution.weighted(weighting)``, so that a volume-weighted view answers as its
        base powder does.

    Raises
    ------
    ParameterError
        For a thickness that is not finite and positive, and for a thickness above 1 cm
        against a real powder (largest diameter below 1 mm): no stencil is that thick, so
        the sizes are most likely micrometres given as metres. Scale-free powders (the
        thesis' mean radius 1) may have any thickness.

    Examples
    --------
    >>> import solderpaste
    >>> from solderpaste.core.powder import morris_rule
    >>> powder = solderpaste.load("distribution", "equal", radius=25e-6)
    >>> bool(morris_rule(powder, 102e-6))   # 50 µm against the thesis' 51 µm
    True
    """
    from solderpaste.core.distribution import WEIGHTINGS, _choice

    limit = largest_allowed_diameter(stencil_thickness)
    quantile = _check_fraction(quantile, "quantile", "morris_rule")
    _choice(weighting, WEIGHTINGS, "weighting", "morris_rule")
    dist = distribution.weighted(weighting, "morris_rule")
    largest = 2.0 * float(dist.ppf(quantile))
    if 2.0 * limit > _THICKEST_STENCIL and largest < _REAL_POWDER:
        raise _not_a_stencil(stencil_thickness, "morris_rule",
                             f"for a powder of {largest * 1e6:.4g} µm particles")
    return MorrisRule(holds=largest <= limit * (1.0 + _ROUNDING), largest_diameter=largest,
                      limit=limit, stencil_thickness=2.0 * limit, quantile=quantile,
                      weighting=weighting)


def types_for_stencil(stencil_thickness: float) -> tuple[int, ...]:
    """The J-STD-005 types whose whole band satisfies the Morris rule for this stencil
    thickness [m] (largest band diameter <= half the thickness). The bands are in metres, so
    a thickness above 1 cm (no stencil; micrometres given as metres?) is refused."""
    limit = largest_allowed_diameter(stencil_thickness)
    if 2.0 * limit > _THICKEST_STENCIL:
        raise _not_a_stencil(stencil_thickness, "types_for_stencil", "against the J-STD-005 "
                             "bands")
    return tuple(t for t, (_, hi) in POWDER_TYPES.items() if hi <= limit * (1.0 + _ROUNDING))
