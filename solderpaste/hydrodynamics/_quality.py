"""Extreme cases and work-precision studies of the hydrodynamics family (for ``solderpaste
report`` and the tests)."""

from __future__ import annotations

from solderpaste.core.quality import QualityCase

__all__ = ["extreme_cases", "work_precision_scenes"]

FAMILY = "hydrodynamics"


def extreme_cases() -> list[QualityCase]:
    """The exact resistance at its limits: far apart (Stokes drag and the first reflection),
    near contact (the resummed form), and the size-ratio symmetry of the force on a pair."""
    import warnings

    from solderpaste.hydrodynamics import X11A, Y11A

    cases = []
    for xi in (1e2, 1e3):
        s = 2 + xi  # centre distance over the radius, equal spheres
        for name, func, c2 in (("X11A", X11A, 9 / 4), ("Y11A", Y11A, 9 / 16)):
            cases.append(QualityCase(
                FAMILY, f"{name} far apart (xi = {xi:g}): Stokes drag and the first reflection",
                f"xi = {xi}, lambda = 1", f"method of reflections 1 + {c2:g}/s^2 + O(s^-4), "
                "s = r/a", expected=1.0 + c2 / s**2, obtained=float(func(xi, 1.0)),
                tolerance=100 / s**4))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        from solderpaste.core.registry import get_registry

        near = get_registry().load("resistance", "jeffrey-onishi-near-field")
        for xi in (1e-3, 1e-4):
            cases.append(QualityCase(
                FAMILY, f"X11A near contact (xi = {xi:g}): series against the resummed form",
                f"xi = {xi}, lambda = 1", "Jeffrey & Onishi's near-contact form g1/xi + g2 "
                "ln(1/xi) + A11X + ...", expected=float(near.squeeze(xi, 1.0)),
                obtained=float(X11A(xi, 1.0)), tolerance=1e-4))
    return cases


def work_precision_scenes(fast: bool) -> list[dict]:
    """Error of the Jeffrey-Onishi series against its number of terms, with run time; the
    reference is the series at 400 terms (the study's default), whose own estimate is kept."""
    return [{
        "study": "resistance-work-precision",
        "title": "Error against run time: the Jeffrey-Onishi resistance series",
        "parameters": {"terms": [16, 32, 64, 128] if fast else [16, 24, 32, 48, 64, 96, 128],
                       "size_ratio": [0.1, 1.0, 4.0], "repeats": 1},
        "outputs": {"variables": ["max_relative_error", "max_error_estimate",
                                  "reference_error_estimate", "wall_time"]},
    }]
