"""Engineering units at the edges: ``"20 mm/s"``, ``"0.2 mm"``, ``"150 Hz"``, ``"23 um"``.

Inside the code every quantity is SI. A scene (or a keyword argument) may give a physical
parameter as a number in its SI unit or as a string with a unit; the string is converted here,
once. Only units of the parameter's own dimension are accepted, so ``speed = "0.2 mm"`` is an
error that says which units would do.

The conversion is correctly rounded: ``"15 um"`` is the float nearest to 15e-6, the same as
``"0.015 mm"`` and ``1.5e-5`` (the product ``15 * 1e-6`` is one ulp below it, and a packing,
being chaotic, then relaxes to another state). The number and the unit's factor are taken as
exact fractions and rounded once; only the degree, whose factor ``pi/180`` is irrational, is a
float product.

A parameter declares its unit as the coherent SI unit (:func:`declared_unit_problem` says
which strings are). For a key of :data:`UNITS`, or a spelling of one (``"s-1"`` for
``"1/s"``), a value may be written in any of the units listed there; for any other SI unit
(``"kg"``, ``"W/m/K"``, ``"F/m"``), in that unit itself only (``"1 kg"``): no conversion is
known.
"""

from __future__ import annotations

import functools
import math
import re
from fractions import Fraction

from solderpaste.core.errors import ParameterError

__all__ = ["SI_SYMBOLS", "UNITS", "accepted_units", "declared_unit_problem", "split_quantity",
           "to_si"]

_ONE = Fraction(1)
_MILLI = Fraction(1, 10**3)
_PREFIX = {"G": Fraction(10**9), "M": Fraction(10**6), "k": Fraction(10**3), "": _ONE,
           "c": Fraction(1, 10**2), "m": _MILLI, "u": Fraction(1, 10**6),
           "µ": Fraction(1, 10**6), "μ": Fraction(1, 10**6), "n": Fraction(1, 10**9)}
_DEGREE = math.pi / 180.0


def _family(base: str, prefixes: str,
            extra: dict[str, Fraction] | None = None) -> dict[str, Fraction]:
    out = {p + base: _PREFIX[p] for p in [""] + list(prefixes)}
    out.update(extra or {})
    return out


#: For each SI unit string a parameter may declare: the unit strings accepted, with their
#: exact factors (a :class:`~fractions.Fraction`; the degree's ``pi/180`` is a float).
UNITS: dict[str, dict[str, Fraction | float]] = {
    "m": _family("m", "kcmuµμn"),
    "s": _family("s", "mµμun", {"min": Fraction(60), "h": Fraction(3600)}),
    "Hz": _family("Hz", "kM"),
    "rad/s": {"rad/s": _ONE},
    "m/s": {**{f"{u}/s": f for u, f in _family("m", "kcmuµμ").items()},
            **{f"{u}/min": f / 60 for u, f in _family("m", "cm").items()}},
    "m/s2": {"m/s2": _ONE, "m/s^2": _ONE, "m s-2": _ONE, "mm/s2": _MILLI, "mm/s^2": _MILLI},
    "Pa": _family("Pa", "kMG"),
    "Pa s": {"Pa s": _ONE, "Pa.s": _ONE, "Pa*s": _ONE, "mPa s": _MILLI, "mPa.s": _MILLI,
             "cP": _MILLI, "P": Fraction(1, 10)},
    "1/s": {"1/s": _ONE, "s-1": _ONE, "/s": _ONE},
    "N": _family("N", "kmuµμn"),
    "rad": {"rad": _ONE, "deg": _DEGREE, "°": _DEGREE},
    "V": _family("V", "kmuµμ"),
    "K": {"K": _ONE},
    "kg/m3": {"kg/m3": _ONE, "kg/m^3": _ONE, "g/cm3": Fraction(10**3), "g/cm^3": Fraction(10**3)},
    "N/m": {"N/m": _ONE, "mN/m": _MILLI},
}

#: Every spelling in :data:`UNITS` with factor 1 (``"s-1"``, ``"m/s^2"``, ``"Pa.s"``), and the
#: table key it spells.
_SPELLING = {alias: key for key, family in UNITS.items() for alias, factor in family.items()
             if factor == 1}

#: The symbols a declared unit is built from: the SI base units (the kilogram, not the gram),
#: the SI derived units with special names, and ``percent`` (UDUNITS' dimensionless 0.01, for
#: tables given in percent).
SI_SYMBOLS = frozenset({
    "m", "kg", "s", "A", "K", "mol", "cd",
    "rad", "sr", "Hz", "N", "Pa", "J", "W", "C", "V", "F", "ohm", "Ω", "S", "Wb", "T", "H",
    "lm", "lx", "Bq", "Gy", "Sv", "kat", "percent",
})

#: One factor of a declared unit: a symbol (or the 1 of "1/s") with an optional integer
#: exponent, UDUNITS style ("m2", "m^2", "s-1", "m^-3").
_FACTOR = re.compile(r"^(?P<symbol>[A-Za-zΩ]+|1)(?P<exponent>\^?-?\d+)?$")
_SEPARATOR = re.compile(r"\s*[/.*]\s*|\s+")


@functools.lru_cache(maxsize=None)
def declared_unit_problem(units: str) -> str | None:
    """Why ``units`` cannot be a parameter's declared unit, or ``None`` if it can.

    A declared unit is ``"1"`` (or ``""``) for a dimensionless parameter, else a product of
    :data:`SI_SYMBOLS` with integer exponents, joined by spaces, ``.``, ``*`` or ``/``
    (``"m/s2"``, ``"Pa s"``, ``"kg/m3"``, ``"W/m/K"``): the coherent SI unit, in which the
    code computes and the datasets record. A prefixed or non-SI unit (``"mm"``, ``"cP"``,
    ``"deg"``) is refused with the SI unit to declare instead.
    """
    if not isinstance(units, str):
        return f"units = {units!r} is not a string; give one such as 'm' or '1'"
    if units in ("", "1") or units in UNITS or units in _SPELLING:
        return None
    for key, family in UNITS.items():
        if units in family:
            return (f"units = {units!r} is not the SI unit; declare {key!r} (a scene may still "
                    f"give '1 {units}', converted to {key} once)")
    bad = [f for f in _SEPARATOR.split(units) if not _is_si_factor(f)]
    if bad:
        shown = ", ".join(repr(f) if f else "an empty factor (a stray space or separator)"
                          for f in bad)
        return (f"units = {units!r} is not a coherent SI unit: {shown} "
                f"{'is' if len(bad) == 1 else 'are'} not one of the symbols "
                f"{', '.join(sorted(SI_SYMBOLS))} with an integer exponent; declare the SI unit, "
                "e.g. 'm', 'kg/m3', 'W/m/K', or '1' when dimensionless")
    return None


def _is_si_factor(factor: str) -> bool:
    match = _FACTOR.match(factor)
    if match is None:
        return False
    if match.group("symbol") == "1":
        return not match.group("exponent")
    return match.group("symbol") in SI_SYMBOLS


def accepted_units(units: str) -> dict[str, Fraction | float]:
    """The unit strings a value of a parameter declared in ``units`` may be given in, with
    their factors to ``units``: the whole family of :data:`UNITS` for a unit in the table (or
    one of its spellings), else ``units`` itself alone."""
    key = _SPELLING.get(units, units)
    return UNITS.get(key) or {units: _ONE}


_QUANTITY = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(.*?)\s*$")


def split_quantity(text: str) -> tuple[Fraction | float, str] | None:
    """``"20 mm/s"`` as ``(Fraction(20), "mm/s")``: the number exactly (a float only where its
    exponent passes 400, when it is 0 or inf either way and no huge power of ten is built),
    and the unit as written (``""`` if none); ``None`` if ``text`` does not start with a
    number."""
    match = _QUANTITY.match(text)
    if match is None:
        return None
    number = match.group(1)
    exponent = number.lower().partition("e")[2]
    exact = float(number) if exponent and abs(int(exponent)) > 400 else Fraction(number)
    return exact, match.group(2)


def to_si(text: str, units: str, *, name: str, owner: str) -> float:
    """Convert ``text`` such as ``"20 mm/s"`` to a float in the SI unit ``units``.

    Raises :class:`ParameterError` naming the parameter, the value and the accepted units.
    """
    accepted = accepted_units(units)
    parsed = split_quantity(text)
    if parsed is None:
        raise ParameterError(f"{owner}: parameter {name!r} = {text!r} is not allowed; give "
                             f"a number in {units} or a string with "
                             + (f"one of the units {', '.join(accepted)}" if len(accepted) > 1
                                else f"the unit, e.g. '1 {units}'") + ".")
    number, unit = parsed[0], parsed[1] or units
    if unit not in accepted:
        raise ParameterError(
            f"{owner}: parameter {name!r} = {text!r} has unit {unit!r}, which is not a unit of "
            f"{units}" + (f"; use one of {', '.join(accepted)}." if len(accepted) > 1 else
                          f" solderpaste converts; give the value in {units} ('1 {units}')."))
    factor = accepted[unit]
    try:
        if isinstance(factor, Fraction) and isinstance(number, Fraction):
            value = float(number * factor)  # exact, then one rounding
        else:  # the degree's float factor, or a number that is 0 or inf anyway
            value = float(number) * float(factor)
    except OverflowError:
        value = math.inf
    if math.isinf(value):
        raise ParameterError(f"{owner}: parameter {name!r} = {text!r} is beyond the largest "
                             f"float ({units}); give a finite value.")
    return value
