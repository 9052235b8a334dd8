"""Extreme cases and work-precision studies of the size-distribution family (for
``solderpaste report`` and the tests).

The expected values come from the mpmath references of the ``distribution-work-precision``
study (:mod:`solderpaste.studies.distributions`), computed from each distribution's
parameters at 30 digits, never from its own kernels.
"""

from __future__ import annotations

from solderpaste.core.errors import ParameterError, SolderpasteError
from solderpaste.core.quality import QualityCase

__all__ = ["extreme_cases", "work_precision_scenes"]

FAMILY = "distributions"
#: Digits of the mpmath references.
DPS = 30
#: A type-4 powder by laser diffraction (volume % undersize against diameter, as in the docs).
TYPE4_SIZES = [15e-6, 20e-6, 25e-6, 30e-6, 38e-6, 45e-6]
TYPE4_PASSING = [0, 5, 30, 65, 97, 100]
#: A counted table with a flat step: no particle with a diameter between 20 and 30 um.
FLAT_SIZES = [10e-6, 20e-6, 30e-6, 40e-6]
FLAT_PASSING = [0, 30, 30, 100]


def _error_case(name: str, inputs: str, func) -> QualityCase:
    try:
        func()
        raised = ""
    except SolderpasteError as exc:
        raised = "ParameterError" if isinstance(exc, ParameterError) else type(exc).__name__
    return QualityCase(FAMILY, name, inputs, "the domain of the method",
                       expected_error="ParameterError", obtained_error=raised)


def extreme_cases() -> list[QualityCase]:
    """Moments of the truncated normal far from and close to its truncation, a log-normal of
    sigma(ln r) = 3, quantiles and cdf at q = 1e-300 and 1 - 1e-16, an empirical table with a
    flat step, and the errors for probabilities outside [0, 1]."""
    import mpmath

    from solderpaste.core.registry import get_registry
    from solderpaste.studies.distributions import _reference, _Weighted

    reg = get_registry()
    cases: list[QualityCase] = []

    def ref_of(model, weighting="number"):
        return _Weighted(_reference(model, DPS), weighting)

    # -- truncated normal: mean/std = 1e-3 (nearly a half-normal) and 1e3 (no truncation) ----
    for ratio in (1e-3, 1e3):
        model = reg.load("distribution", "normal", mean=1.0, std=1.0 / ratio)
        ref = ref_of(model)
        for k in (0.5, 1.0, 3.0, 12.5):
            cases.append(QualityCase(
                FAMILY, f"normal E[R^{k:g}] at mean/std = {ratio:g}",
                f"mean = 1, std = {1.0 / ratio:g}, k = {k:g}",
                f"mpmath, {DPS} digits: sigma^k Gamma(k+1) exp(-m^2/4) D_(-k-1)(-m) / "
                "(sqrt(2 pi) Phi(m))", expected=float(ref.moment(k)),
                obtained=model.moment(k), tolerance=1e-13))
    # -- quantiles and tails of the thesis' N(1, 0.2^2) at q = 1e-300 and 1 - 1e-16 -----------
    normal = reg.load("distribution", "normal", mean=1.0, std=0.2)
    ref = ref_of(normal)
    for q in (1e-300, 1.0 - 1e-16):
        r = float(normal.ppf(q))
        exact = ref.ppf(q, r)
        cases.append(QualityCase(
            FAMILY, f"normal ppf at q = {q!r}", f"mean = 1, std = 0.2, q = {q!r}",
            f"root of the mpmath cdf ({DPS} digits)", expected=float(exact), obtained=r,
            tolerance=1e-13))
        if q < 0.5:
            cases.append(QualityCase(
                FAMILY, f"normal cdf(ppf(q)) round trip at q = {q!r}",
                f"mean = 1, std = 0.2, r = ppf(q) = {r!r}", "mpmath cdf at that radius",
                expected=float(ref.cdf(mpmath.mpf(r))), obtained=float(normal.cdf(r)),
                tolerance=1e-13))
        else:
            cases.append(QualityCase(
                FAMILY, f"normal sf(ppf(q)) round trip at q = {q!r}",
                f"mean = 1, std = 0.2, r = ppf(q) = {r!r}", "mpmath sf at that radius",
                expected=float(ref.sf(mpmath.mpf(r))), obtained=float(normal.sf(r)),
                tolerance=1e-13))
    # -- a very wide log-normal: sigma(ln r) = 3 -------------------------------------------
    wide = reg.load("distribution", "lognormal", log_mean=0.0, log_std=3.0)
    ref = ref_of(wide)
    for k in (1.0, 3.0, 6.0):
        cases.append(QualityCase(
            FAMILY, f"lognormal sigma(ln r) = 3: E[R^{k:g}]", f"log_mean = 0, log_std = 3, k = "
            f"{k:g}", "exp(k t + k^2 s^2 / 2) in mpmath", expected=float(ref.moment(k)),
            obtained=wide.moment(k), tolerance=1e-14))
    for q in (1e-300, 1.0 - 1e-16):
        cases.append(QualityCase(
            FAMILY, f"lognormal sigma(ln r) = 3: ppf at q = {q!r}",
            f"log_mean = 0, log_std = 3, q = {q!r}", f"root of the mpmath cdf ({DPS} digits)",
            expected=float(ref.ppf(q, float(wide.ppf(q)))), obtained=float(wide.ppf(q)),
            tolerance=1e-13))
    volume = wide.volume_weighted()
    cases.append(QualityCase(
        FAMILY, "lognormal sigma(ln r) = 3: volume-weighted median",
        "log_mean = 0, log_std = 3", "exp(t + 3 s^2) (Hatch-Choate), mpmath",
        expected=float(mpmath.exp(27)), obtained=float(volume.ppf(0.5)), tolerance=1e-14))
    # -- an empirical table with a flat step ----------------------------------------------
    flat = reg.load("distribution", "empirical", sizes=FLAT_SIZES, passing=FLAT_PASSING,
                    weighting="number")
    cases.append(QualityCase(
        FAMILY, "empirical table with a flat step: ppf at the step's level",
        "diameters 10, 20, 30, 40 um passing 0, 30, 30, 100 % (number), q = 0.3",
        "the generalised inverse: the step's start, radius 10 um", expected=10e-6,
        obtained=float(flat.ppf(0.3)), tolerance=1e-15))
    cases.append(QualityCase(
        FAMILY, "empirical table with a flat step: ppf just above the step's level",
        "the same table, q = 0.3 + 1e-9", "the root of the interpolant in mpmath, just past "
        "the step's end (radius 15 um)",
        expected=float(ref_of(flat).ppf(0.3 + 1e-9, float(flat.ppf(0.3 + 1e-9)))),
        obtained=float(flat.ppf(0.3 + 1e-9)), tolerance=1e-12))
    cases.append(QualityCase(
        FAMILY, "empirical table with a flat step: cdf on the step",
        "the same table, r = 12.5 um", "the table: 30 %", expected=0.3,
        obtained=float(flat.cdf(12.5e-6)), tolerance=1e-15))
    cases.append(QualityCase(
        FAMILY, "empirical table with a flat step: E[R^3]", "the same table",
        "the interpolant's pieces integrated exactly in mpmath",
        expected=float(ref_of(flat).moment(3.0)), obtained=flat.moment(3), tolerance=1e-14))
    type4 = reg.load("distribution", "empirical", sizes=TYPE4_SIZES, passing=TYPE4_PASSING)
    cases.append(QualityCase(
        FAMILY, "empirical laser-diffraction table: number-weighted E[R^-0.5]",
        "type-4 table (volume %), k = -0.5", "the interpolant's pieces integrated exactly "
        "in mpmath", expected=float(ref_of(type4).moment(-0.5)), obtained=type4.moment(-0.5),
        tolerance=1e-14))
    # -- probabilities outside [0, 1] are refused ------------------------------------------
    for q in (-1e-300, 1.0 + 2.3e-16, float("nan")):
        cases.append(_error_case(f"ppf refuses q = {q!r}", f"normal(1, 0.2), q = {q!r}",
                                 lambda q=q: normal.ppf(q)))
    cases.append(_error_case("moment refuses an infinite order", "normal(1, 0.2), k = inf",
                             lambda: normal.moment(float("inf"))))
    return cases


def work_precision_scenes(fast: bool) -> list[dict]:
    """Error of moments, quantiles and sampling against run time, against mpmath."""
    distributions = [
        {"name": "normal", "mean": 1.0, "std": 0.2, "label": "normal(1, 0.2^2)"},
        {"name": "lognormal", "log_mean": 0.0, "log_std": 3.0, "label": "lognormal, s = 3"},
        {"name": "empirical", "sizes": TYPE4_SIZES, "passing": TYPE4_PASSING,
         "label": "type-4 laser table"},
    ]
    if fast:
        parameters = {"orders": [0.5, 1.0, 3.0, 12.5],
                      "probabilities": [1e-300, 1e-6, 0.5, 1.0 - 1e-6, 1.0 - 1e-16],
                      "n_samples": [100, 1000, 10000], "replicates": 4, "repeats": 1}
    else:
        distributions.append({"name": "mixture", "label": "80 % N(1, 0.1^2) + 20 % N(2, 0.1^2)",
                              "components": [
                                  {"name": "normal", "count": 80, "mean": 1.0, "std": 0.1},
                                  {"name": "normal", "count": 20, "mean": 2.0, "std": 0.1}]})
        parameters = {"n_samples": [100, 1000, 10000, 100000], "replicates": 8, "repeats": 3}
    return [{
        "study": "distribution-work-precision",
        "title": "Error against run time: size distributions (moments, quantiles, sampling)",
        "models": {"distribution": distributions},
        "parameters": parameters,
    }]
