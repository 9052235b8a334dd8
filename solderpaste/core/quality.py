"""Numerical-quality cases: what a family promises at its extremes, checked and tabulated.

Each family may offer a ``solderpaste.<family>._quality`` module with

- ``extreme_cases() -> list[QualityCase]``: stiff and extreme inputs, each with the value
  expected, where that value comes from (closed form, mpmath, series, a limit) and the value
  obtained; and
- ``work_precision_scenes(fast: bool) -> list[dict]``: scenes of studies that report error
  against run time.

``solderpaste report`` runs them all and writes an archive and an HTML page; the test suite
runs the same cases.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["QualityCase", "relative_error"]


def relative_error(obtained: float, expected: float) -> float:
    """``|obtained - expected| / |expected|`` (absolute where ``expected == 0``); 0 when both
    are the same infinity, inf when only one is infinite or either is NaN."""
    if math.isinf(expected) or math.isinf(obtained):
        return 0.0 if obtained == expected else math.inf
    if math.isnan(expected) or math.isnan(obtained):
        return math.inf
    scale = abs(expected) if expected != 0 else 1.0
    return abs(obtained - expected) / scale


@dataclass(frozen=True)
class QualityCase:
    """One checked case.

    Parameters
    ----------
    family : str
        The model family (``"viscosity"``, ...).
    name : str
        What is checked, e.g. ``"mooney ln eta_r at phi/phi_m = 1 - 1e-12"``.
    input : str
        The inputs, as text.
    source : str
        Where the expected value comes from (``"mpmath, 50 digits, (6.3)"``, ...).
    expected, obtained : float
        The values; for error cases, NaN (see ``expected_error``).
    tolerance : float
        The relative error allowed.
    expected_error, obtained_error : str
        For cases that must raise: the exception type expected and the one raised ("" none).
    """

    family: str
    name: str
    input: str
    source: str
    expected: float = math.nan
    obtained: float = math.nan
    tolerance: float = 0.0
    expected_error: str = ""
    obtained_error: str = ""

    @property
    def error(self) -> float:
        if self.expected_error:
            return 0.0 if self.obtained_error == self.expected_error else math.inf
        return relative_error(self.obtained, self.expected)

    @property
    def passed(self) -> bool:
        return self.error <= self.tolerance

    def expected_text(self) -> str:
        """The expected value (17 significant digits), or the error expected instead."""
        return self.expected_error or f"{self.expected:.17g}"

    def obtained_text(self) -> str:
        """The obtained value (17 significant digits), or the error obtained where an error
        was expected (``"(no error)"`` if none was raised)."""
        if self.expected_error:
            return self.obtained_error or "(no error)"
        return f"{self.obtained:.17g}"
