"""Extreme cases and work-precision studies of the viscosity family (for ``solderpaste
report`` and the tests)."""

from __future__ import annotations

import math
import warnings

from solderpaste.core.errors import ParameterError, SolderpasteError
from solderpaste.core.quality import QualityCase
from solderpaste.core.viscosity import ViscosityOverflowWarning

__all__ = ["extreme_cases", "work_precision_scenes"]

FAMILY = "viscosity"
PHI_M = 0.6
RATIOS = (1e-12, 0.5, 1.0 - 1e-12)
TOL = 1e-13


def _mp_log(formula, phi: float, phi_m: float) -> float:
    import mpmath

    from solderpaste.viscosity.reference import M

    with mpmath.workdps(50):
        return float(mpmath.log(formula(M(phi), M(phi_m))))


def extreme_cases() -> list[QualityCase]:
    """ln eta_r of every closed form against its formula in mpmath at the ends of the domain,
    the limits that tie the models together, overflow honesty, and the domain errors."""
    import numpy as np

    from solderpaste.core.registry import get_registry
    from solderpaste.viscosity.reference import CASES

    cases: list[QualityCase] = []
    for label, (model, formula) in CASES.items():
        for ratio in RATIOS:
            phi = PHI_M * ratio
            pm = PHI_M if model.uses_max_packing else None
            if not model.min_solid_fraction_inclusive and phi == 0:
                continue
            cases.append(QualityCase(
                FAMILY, f"{label}: ln eta_r at phi/phi_m = {ratio:.12g}",
                f"phi = {phi!r}, phi_m = {PHI_M}", "the thesis' formula in mpmath, 50 digits",
                expected=_mp_log(formula, phi, PHI_M), obtained=float(
                    model.log_relative_viscosity(phi, pm)), tolerance=TOL))
    reg = get_registry()
    phi = PHI_M * 0.9
    kd = reg.load("viscosity", "krieger-dougherty")
    for n in (1 + 1e-12, 1 + 1e-8):
        cases.append(QualityCase(
            FAMILY, f"modified-n at n = {n!r} meets Krieger-Dougherty", f"phi = {phi!r}, phi_m = 0.6",
            "the limit n -> 1 of (6.14) is (6.4); the difference is O(n - 1)",
            expected=float(kd.log_relative_viscosity(phi, PHI_M)),
            obtained=float(reg.load("viscosity", "modified-n", n=n).log_relative_viscosity(
                phi, PHI_M)), tolerance=10 * (n - 1) + 1e-15))
    cases.append(QualityCase(
        FAMILY, "modified-n at n = 2 equals Mooney", f"phi = {phi!r}, phi_m = 0.6",
        "(6.14) at n = 2 is (6.3)",
        expected=float(reg.load("viscosity", "mooney").log_relative_viscosity(phi, PHI_M)),
        obtained=float(reg.load("viscosity", "modified-n", n=2.0).log_relative_viscosity(
            phi, PHI_M)), tolerance=1e-14))
    for n, closed in ((0.0, "arrhenius"), (1.0, "krieger-dougherty"), (1.5, "modified-n"),
                      (2.0, "mooney")):
        near = PHI_M * (1 - 1e-9)
        params = {"n": 1.5} if closed == "modified-n" else {}
        cases.append(QualityCase(
            FAMILY, f"sudduth (6.10) integrated at n = {n:g}, rtol = 1e-10, near phi_m",
            f"phi = {near!r}, phi_m = 0.6", f"closed form {closed}",
            expected=float(reg.load("viscosity", closed, **params).log_relative_viscosity(
                near, PHI_M)),
            obtained=float(reg.load("viscosity", "sudduth", n=n, rtol=1e-10)
                           .log_relative_viscosity(near, PHI_M)), tolerance=1e-8))
    mooney = reg.load("viscosity", "mooney")
    for ratio in (1 - 1e-3, 1 - 1e-12):
        log_eta = float(mooney.log_relative_viscosity(PHI_M * ratio, PHI_M))
        expected = math.inf if log_eta > math.log(np.finfo(float).max) else math.exp(log_eta)
        with warnings.catch_warnings():  # the overflow is what this case checks, not news
            warnings.simplefilter("ignore", ViscosityOverflowWarning)
            obtained = float(mooney.relative_viscosity(PHI_M * ratio, PHI_M))
        cases.append(QualityCase(
            FAMILY, f"mooney eta_r overflows only where float64 does (phi/phi_m = {ratio!r})",
            f"phi = {PHI_M * ratio!r}, phi_m = 0.6", "exp of the accurate ln eta_r",
            expected=expected, obtained=obtained, tolerance=1e-12))
    for phi, what in ((0.6, "phi = phi_m"), (0.7, "phi > phi_m"), (-1e-300, "phi < 0"),
                      (math.nan, "phi = NaN")):
        try:
            mooney.relative_viscosity(phi, PHI_M)
            raised = ""
        except SolderpasteError as exc:
            # (a DomainError is the domain's ParameterError, with the advice apart)
            raised = "ParameterError" if isinstance(exc, ParameterError) else type(exc).__name__
        cases.append(QualityCase(FAMILY, f"mooney refuses {what}", f"phi = {phi!r}, phi_m = 0.6",
                                 "the domain 0 <= phi < phi_m", expected_error="ParameterError",
                                 obtained_error=raised))
    return cases


def work_precision_scenes(fast: bool) -> list[dict]:
    """The integrated differential form (6.10) against its closed forms."""
    return [{
        "study": "viscosity-work-precision",
        "title": "Error against run time: Sudduth's form (6.10) integrated numerically",
        "parameters": {
            "n": [0.0, 1.0, 1.5, 2.0],
            "rtol": {"start": 1e-3, "stop": 1e-12, "num": 4 if fast else 10, "spacing": "log"},
            "num_phi": 40 if fast else 200, "repeats": 1 if fast else 3,
        },
    }]
