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

#: Relative slack in the Morris comparison: "76 um" converted to metres and halved must still
#: admit a 38 um particle (rounding of unit conversions, not a physical tolerance).
_ROUNDING = 1e-12


@dataclass(frozen=True)
class PowderType:
    """The J-STD-005 classification of a powder.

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
    """

    type: int | None
    fraction: float
    fractions: dict[int, float] = field(repr=False)
    qualifying: tuple[int, ...]
    weighting: str
    required_fraction: float

    def __str__(self) -> str:
        if self.type is None:
            best = max(self.fractions, key=self.fractions.get)
            return (f"no J-STD-005 type (best: type {best} with {100 * self.fractions[best]:.1f} "
                    f"% by {self.weighting} in {_band(best)})")
        return (f"type {self.type}: {100 * self.fraction:.1f} % by {self.weighting} in "
                f"{_band(self.type)}")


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
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not (
            (0.0 < value <= 1.0) if low_open else (0.0 <= value <= 1.0)):
        raise ParameterError(f"{where}: {name} = {value!r} is not allowed; it must be in "
                             f"{'(0' if low_open else '[0'}, 1].")
    return float(value)


def classify(distribution: SizeDistribution, *, weighting: str = "volume",
             required_fraction: float = REQUIRED_FRACTION) -> PowderType:
    """The J-STD-005 type of a powder: the finest type whose **diameter** band holds at least
    ``required_fraction`` of it.

    When several types qualify (a narrow powder of 26–37 µm is inside both the type 3 and the
    type 4 band), the finest is returned: a powder meeting the finer specification meets the
    stricter oversize limit too. J-STD-005 counts by mass, hence ``weighting="volume"``.

    Examples
    --------
    >>> import solderpaste
    >>> from solderpaste.core.powder import classify
    >>> powder = solderpaste.load("distribution", "normal", mean=17.5e-6, std=2e-6)
    >>> classify(powder).type   # diameters 35 ± 4 µm
    3
    """
    where = "powder_type"
    required_fraction = _check_fraction(required_fraction, "required_fraction", where)
    fractions = {t: float(distribution.fraction_within(lo, hi, size="diameter",
                                                       weighting=weighting))
                 for t, (lo, hi) in POWDER_TYPES.items()}
    qualifying = tuple(t for t, f in fractions.items() if f >= required_fraction)
    best = max(qualifying) if qualifying else None
    return PowderType(type=best, fraction=fractions[best] if best is not None else float("nan"),
                      fractions=fractions, qualifying=qualifying, weighting=weighting,
                      required_fraction=required_fraction)


def largest_allowed_diameter(stencil_thickness: float) -> float:
    """The largest particle **diameter** [m] the Morris rule allows: half the stencil
    thickness [m]."""
    if isinstance(stencil_thickness, bool) or not isinstance(stencil_thickness, (int, float)) \
            or not stencil_thickness > 0 or stencil_thickness == float("inf"):
        raise ParameterError(f"morris_rule: stencil_thickness = {stencil_thickness!r} is not "
                             "allowed; it must be a finite thickness > 0 in m (e.g. 102e-6).")
    return 0.5 * float(stencil_thickness)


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
        Quantile of the particles or of the powder's volume (mass).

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
    dist = distribution.weighted("volume", "morris_rule") if weighting == "volume" \
        else distribution
    largest = 2.0 * float(dist.ppf(quantile))
    return MorrisRule(holds=largest <= limit * (1.0 + _ROUNDING), largest_diameter=largest,
                      limit=limit,
                      stencil_thickness=float(stencil_thickness), quantile=quantile,
                      weighting=weighting)


def types_for_stencil(stencil_thickness: float) -> tuple[int, ...]:
    """The J-STD-005 types whose whole band satisfies the Morris rule for this stencil
    thickness [m] (largest band diameter <= half the thickness)."""
    limit = largest_allowed_diameter(stencil_thickness)
    return tuple(t for t, (_, hi) in POWDER_TYPES.items() if hi <= limit * (1.0 + _ROUNDING))
