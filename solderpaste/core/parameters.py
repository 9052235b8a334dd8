"""Declared, validated parameters of models and studies.

A model declares its parameters as a tuple of :class:`Parameter` (name, default, units, range);
construction validates every value against its declaration, so a bad value is refused with a
message that names the parameter, the value and what is allowed.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

from solderpaste.core.errors import ParameterError
from solderpaste.core.units import accepted_units, declared_unit_problem

__all__ = ["Parameter", "broadcast_together", "real_array"]

_KINDS = ("float", "int", "str", "bool", "floats", "strs")


@dataclass(frozen=True)
class Parameter:
    """Declaration of one parameter.

    Parameters
    ----------
    name : str
        The keyword the parameter is given by (snake_case, the field's words).
    default : object
        Value used when none is given; ``None`` with ``optional=True`` means "not set".
    units : str
        UDUNITS string of the coherent SI unit (``"1"`` for dimensionless), as written to
        datasets: SI symbols with integer exponents (``"m/s2"``, ``"kg/m3"``, ``"W/m/K"``);
        a prefixed or non-SI unit (``"mm"``, ``"cP"``) is refused (``ValueError``). A value
        may be given as a string in any unit of :data:`solderpaste.core.units.UNITS` for a
        unit in that table (``"20 mm/s"``), in the declared unit itself for any other.
    description : str
        One line, for docs, ``solderpaste list`` and error messages.
    kind : {"float", "int", "str", "bool", "floats"}
        The value's type; ``"floats"`` is a sequence of real numbers (e.g. series coefficients).
    low, high : float, optional
        Bounds of the allowed range; ``None`` means unbounded on that side.
    low_inclusive, high_inclusive : bool
        Whether each bound itself is allowed.
    choices : tuple of str, optional
        For ``kind="str"``: the allowed values.
    optional : bool
        Whether ``None`` is allowed.
    fittable : bool
        Whether a least-squares fit may adjust it (default True); False for a numerical
        setting that is no property of the material (a solver's tolerance).
    """

    name: str
    default: Any
    units: str = "1"
    description: str = ""
    kind: str = "float"
    low: float | None = None
    high: float | None = None
    low_inclusive: bool = True
    high_inclusive: bool = True
    choices: tuple[str, ...] | None = None
    optional: bool = False
    fittable: bool = True

    def __post_init__(self) -> None:
        if self.kind not in _KINDS:
            raise ValueError(f"Parameter kind must be one of {_KINDS}, not {self.kind!r}")
        problem = (declared_unit_problem(self.units) if isinstance(self.units, str) else
                   f"units = {self.units!r} is not a string; give one such as 'm' or '1'")
        if problem is not None:
            raise ValueError(f"Parameter {self.name!r}: {problem}.")

    # -- description -------------------------------------------------------------------------
    def allowed(self) -> str:
        """Human-readable description of the allowed values."""
        if self.kind == "str":
            text = "one of " + ", ".join(repr(c) for c in self.choices) if self.choices else "a string"
        elif self.kind == "bool":
            text = "true or false"
        elif self.kind == "strs":
            text = "a non-empty list of non-empty strings"
        else:
            what = {"float": "a finite real number", "int": "an integer",
                    "floats": "a list of finite real numbers"}[self.kind]
            text = what + self._range_text()
            if self.kind in ("float", "floats") and self.units not in ("", "1"):
                # Only a unit in the table converts; any other is given in itself alone.
                some = "a unit, e.g." if len(accepted_units(self.units)) > 1 else "the unit,"
                text += f" in {self.units} (or a string with {some} '1 {self.units}')"
        return text + (" (or unset)" if self.optional else "")

    def _range_text(self) -> str:
        lo, hi = self.low, self.high
        if lo is None and hi is None:
            return ""
        left = "[" if self.low_inclusive else "("
        right = "]" if self.high_inclusive else ")"
        lo_s = "-inf" if lo is None else f"{lo:g}"
        hi_s = "inf" if hi is None else f"{hi:g}"
        if lo is None:
            left = "("
        if hi is None:
            right = ")"
        return f" in {left}{lo_s}, {hi_s}{right}"

    # -- validation --------------------------------------------------------------------------
    def validate(self, value: Any, owner: str) -> Any:
        """Return ``value`` converted to the declared kind, or raise :class:`ParameterError`.

        ``owner`` names what the parameter belongs to (e.g. ``"viscosity model 'mooney'"``).
        """
        if value is None:
            if self.optional:
                return None
            self._fail(value, owner)
        if self.kind == "str":
            if not isinstance(value, str) or (self.choices and value not in self.choices):
                self._fail(value, owner)
            return value
        if self.kind == "bool":
            if isinstance(value, str):
                self._fail(value, owner, "a string is not a boolean: write true or false "
                                         "without quotes")
            if not isinstance(value, bool):
                self._fail(value, owner, _is_a(value))
            return value
        if self.kind == "strs":
            if isinstance(value, (str, bytes)) or not isinstance(value, Sequence) or len(value) == 0 \
                    or not all(isinstance(v, str) and v for v in value):
                self._fail(value, owner)
            return tuple(value)
        if self.kind == "floats":
            if hasattr(value, "tolist") and getattr(value, "ndim", 1) == 1:
                value = value.tolist()  # a 1-D numpy array is a list of numbers too
            if isinstance(value, (str, bytes)) or not isinstance(value, Sequence) or len(value) == 0:
                self._fail(value, owner)
            return tuple(self._number(v, value, owner) for v in value)
        if self.kind == "int":
            given = value
            if isinstance(value, str):
                value = self._from_string(value, value, owner)
            if isinstance(value, bool) or not isinstance(value, numbers.Real):
                self._fail(given, owner, _is_a(given))
            if not isinstance(value, numbers.Integral):
                if not (isinstance(value, Fraction) and value.denominator == 1) and not (
                        isinstance(value, float) and value.is_integer()):
                    self._fail(given, owner, f"{given!r} is beyond the largest float"
                               if isinstance(given, str) and math.isinf(value)
                               else f"{given!r} is not a whole number")
            value = int(value)
            self._check_range(value, given, owner)  # an int beyond the floats compares too
            return value
        return self._number(value, value, owner)

    def validate_many(self, values: Any, owner: str) -> tuple[Any, ...]:
        """``tuple(self.validate(v, owner) for v in values)``, vectorised for a 1-D float array
        (the values of a ``{start, stop, num}`` grid) of a ``"float"`` or ``"int"`` parameter.

        The same values come back (Python floats or ints) and a refused value raises the same
        :class:`ParameterError` as :meth:`validate` does for the first one refused: finiteness,
        the range and, for ``"int"``, whole numbers are checked with numpy, and the first value
        that fails goes through :meth:`validate` for its message. Anything else (other kinds,
        bounds no float holds exactly) is validated value by value.
        """
        import numpy as np

        arr = values if isinstance(values, np.ndarray) else None
        exact = all(b is None or (isinstance(b, numbers.Real) and float(b) == b)
                    for b in (self.low, self.high))
        if (arr is None or arr.ndim != 1 or arr.dtype != np.float64
                or self.kind not in ("float", "int") or not exact):
            items = values.tolist() if isinstance(values, np.ndarray) else values
            return tuple(self.validate(v, owner) for v in items)  # Python numbers, as given
        ok = np.isfinite(arr)
        with np.errstate(invalid="ignore"):
            if self.low is not None:
                ok &= arr >= self.low if self.low_inclusive else arr > self.low
            if self.high is not None:
                ok &= arr <= self.high if self.high_inclusive else arr < self.high
            if self.kind == "int":
                ok &= np.floor(arr) == arr
        bad = np.flatnonzero(~ok)
        if bad.size:
            self.validate(float(arr[bad[0]]), owner)  # raises: the scalar path's message
            return tuple(self.validate(v, owner) for v in arr.tolist())  # (not reached)
        if self.kind == "float":
            return tuple(arr.tolist())
        if arr.size and np.abs(arr).max() < 2.0 ** 63:
            return tuple(arr.astype(np.int64).tolist())
        return tuple(int(v) for v in arr.tolist())

    def _from_string(self, text: str, whole: Any, owner: str) -> Fraction | float:
        """A number given as a string: ``"20 mm/s"`` converted to SI by
        :func:`~solderpaste.core.units.to_si`; for a dimensionless parameter a plain number
        (``"1.5"``, ``"2e-3"``), read by the same rule and exactly, as a fraction (the float
        nearest to it is what ``to_si`` gives too)."""
        from solderpaste.core.units import split_quantity, to_si

        if self.units not in ("", "1"):
            # Engineering units at the edge ("20 mm/s"), converted to SI once, here.
            return to_si(text, self.units, name=self.name, owner=owner)
        parsed = split_quantity(text)
        if parsed is None:
            self._fail(whole, owner, f"{text!r} is not a number")
        number, unit = parsed
        if unit:
            self._fail(whole, owner, f"{self.name!r} is dimensionless: give the number "
                                     f"{text.strip()[:-len(unit)].strip()} without the unit "
                                     f"{unit!r}")
        return number

    def _number(self, item: Any, whole: Any, owner: str) -> float:
        given = item
        if isinstance(item, str):
            item = self._from_string(item, whole, owner)
        if isinstance(item, bool) or not isinstance(item, numbers.Real):
            self._fail(whole, owner, _is_a(item))
        try:
            x = float(item)
        except OverflowError:
            x = math.inf
        if not math.isfinite(x):
            self._fail(whole, owner, f"{given!r} is beyond the largest float"
                       if isinstance(given, str) and not math.isnan(x) else "")
        self._check_range(x, whole, owner)
        return x

    def _check_range(self, x: float | int, whole: Any, owner: str) -> None:
        lo, hi = self.low, self.high
        if lo is not None and (x < lo or (x == lo and not self.low_inclusive)):
            self._fail(whole, owner)
        if hi is not None and (x > hi or (x == hi and not self.high_inclusive)):
            self._fail(whole, owner)

    def _fail(self, value: Any, owner: str, reason: str = "") -> None:
        raise ParameterError(
            f"{owner}: parameter {self.name!r} = {value!r} is not allowed; "
            f"it must be {self.allowed()}"
            + (f" [{self.units}]" if self.units not in ("", "1") and self.kind == "int" else "")
            + (f"; {reason}" if reason else "")
            + "."
        )

    def closed_bounds(self) -> tuple[float, float]:
        """``(low, high)`` as a closed interval for an optimiser such as
        ``scipy.optimize.least_squares``, which keeps iterates inside closed bounds: an
        excluded bound is moved one float inwards; a missing one is infinite."""
        lo = -math.inf if self.low is None else float(self.low)
        hi = math.inf if self.high is None else float(self.high)
        if self.low is not None and not self.low_inclusive:
            lo = math.nextafter(lo, math.inf)
        if self.high is not None and not self.high_inclusive:
            hi = math.nextafter(hi, -math.inf)
        return lo, hi

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready description (for docs and ``solderpaste list --verbose``)."""
        return {
            "name": self.name, "default": self.default, "units": self.units,
            "description": self.description, "allowed": self.allowed(),
        }


def as_integer(value: Any) -> int | None:
    """``value`` as an int if it is an integer (numpy's included; not a bool), else None."""
    import operator

    if isinstance(value, bool):
        return None
    try:
        return operator.index(value)
    except TypeError:
        return None


def _is_a(value: Any) -> str:
    """``"[1, 2] is a list"``: what a refused value is, for the end of a message."""
    kind = type(value).__name__
    return f"{value!r} is {'an' if kind[:1] in 'aeiou' else 'a'} {kind}"


def real_array(value: Any, name: str, owner: str, units: str = ""):
    """``value`` as a float64 numpy array, or :class:`ParameterError` naming ``name``.

    The argument check every family's public methods share: a real number or a (possibly
    empty, any-dimensional) array of real numbers is accepted, NaN and infinities included
    (each family applies its own finiteness and range policy afterwards). Refused, instead of
    being coerced by numpy: ``None`` (which numpy turns into NaN), strings and bytes (which
    numpy parses), bools, complex numbers and arrays (whose imaginary part numpy would drop),
    ragged lists and objects.
    """
    import numpy as np

    if isinstance(value, numbers.Integral) and not isinstance(value, (bool, np.bool_)):
        try:
            value = float(value)  # a Python int beyond int64 is still a real number
        except OverflowError:
            pass
    arr = None
    if value is not None and not isinstance(value, (str, bytes, bool, np.bool_)):
        try:
            arr = np.asarray(value)
        except (TypeError, ValueError):  # ragged nested sequences
            arr = None
    if arr is None or arr.dtype.kind not in "iuf":
        unit = f" [{units}]" if units else ""
        shown = repr(value)
        shown = shown if len(shown) <= 80 else shown[:77] + "..."
        raise ParameterError(f"{owner}: {name} = {shown} is not allowed; it must be a real "
                             f"number or an array of real numbers{unit}, not "
                             f"{type(value).__name__}"
                             + (f" of {arr.dtype}" if arr is not None and arr.ndim else "")
                             + ".")
    return np.asarray(arr, dtype=np.float64)


def broadcast_together(arrays: dict[str, Any], owner: str) -> list:
    """The arrays ``{name: array}`` broadcast against each other, or :class:`ParameterError`
    naming them and their shapes."""
    import numpy as np

    try:
        return list(np.broadcast_arrays(*arrays.values()))
    except ValueError:
        shapes = ", ".join(f"{k} {np.shape(v)}" for k, v in arrays.items())
        raise ParameterError(f"{owner}: the shapes of {shapes} do not broadcast together; "
                             "give arrays of one shape, or shapes numpy can broadcast.") from None
