"""Extreme cases and work-precision studies of the packing family (for ``solderpaste report``
and the tests): Gamba's analytical estimates (5.2)-(5.4) and the random packing's convergence
with its overlap tolerance and particle number."""

from __future__ import annotations

import math

from solderpaste.core.errors import SolderpasteError
from solderpaste.core.quality import QualityCase

__all__ = ["extreme_cases", "work_precision_scenes"]

FAMILY = "packing"
#: The thesis' value of (5.4), to the three digits it quotes (5.2.1 B).
THESIS_GAMBA_3D = 0.596


def _raised(func, *args) -> str:
    try:
        func(*args)
    except SolderpasteError as exc:
        return type(exc).__name__
    return ""


def _flat_volume(alpha: float, beta: float, gamma: float) -> float:
    """The unit parallelepiped's volume in mpmath (50 digits) from the cosine form, exact for
    the doubles given."""
    import mpmath

    with mpmath.workdps(50):
        a, b, c = (mpmath.mpf(v) for v in (alpha, beta, gamma))
        ca, cb, cc = mpmath.cos(a), mpmath.cos(b), mpmath.cos(c)
        return float(mpmath.sqrt(1 - ca ** 2 - cb ** 2 - cc ** 2 + 2 * ca * cb * cc))


def extreme_cases() -> list[QualityCase]:
    """Gamba's estimates by cubature against pi^2/12 and the 30-digit mpmath values, the
    thesis' quoted 0.596, the cell volume of nearly coplanar edges, and the refusals."""
    from solderpaste.packing import gamba

    digits = "mpmath, 30 digits (solderpaste.packing.gamba.REFERENCE_DIGITS)"
    cases = [QualityCase(
        FAMILY, "Gamba two-dimensional (5.3): Gauss-Legendre, 8 points, against pi^2/12",
        "estimate = two-dimensional, order = 8", "closed form pi^2/12 (5.3)",
        expected=math.pi ** 2 / 12, obtained=gamba.gauss_legendre("two-dimensional", 8).density,
        tolerance=1e-15)]
    for averaging in gamba.AVERAGINGS:
        expected = float(gamba.REFERENCE_DIGITS[averaging])
        cases.append(QualityCase(
            FAMILY, f"Gamba (5.4) {averaging}: Gauss-Legendre, 16 points per axis",
            f"averaging = {averaging}, order = 16", digits, expected=expected,
            obtained=gamba.gauss_legendre(averaging, 16).density, tolerance=5e-15))
    for averaging in ("as-printed", "angle-density"):
        expected = float(gamba.REFERENCE_DIGITS[averaging])
        cases.append(QualityCase(
            FAMILY, f"Gamba (5.4) {averaging}: QUADPACK nquad at tolerance 1e-10",
            f"averaging = {averaging}, tolerance = 1e-10", digits, expected=expected,
            obtained=gamba.quadpack(averaging, 1e-10).density, tolerance=2e-15))
    cases.append(QualityCase(
        FAMILY, "Gamba (5.4), default averaging: the thesis' 0.596 to its three digits",
        f"averaging = {gamba.DEFAULT_AVERAGING}",
        "thesis 5.2.1 B: 'Numerical integration solution of Eq. (5.4) is 0.596' (half a "
        "unit of the third digit allowed)", expected=THESIS_GAMBA_3D,
        obtained=gamba.gamba_3d(), tolerance=0.0005 / THESIS_GAMBA_3D))
    for angles, what in (((1.0, 1.0, 2.0 - 1e-12), "nearly coplanar edges"),
                         ((math.pi / 3,) * 3, "the regular tetrahedron's corner")):
        cases.append(QualityCase(
            FAMILY, f"parallelepiped volume of unit edges, {what}",
            "angles = (" + ", ".join(f"{a!r}" for a in angles) + ") rad",
            "mpmath, 50 digits, sqrt of the Gram determinant", expected=_flat_volume(*angles),
            obtained=float(gamba.parallelepiped_volume(*angles)), tolerance=1e-14))
    for name, func, args in (
            ("gamba_3d of the two-dimensional estimate", gamba.gamba_3d, ("two-dimensional",)),
            ("Genz-Malik of a one-dimensional integral", gamba.genz_malik,
             ("two-dimensional", 1e-6)),
            ("Gauss-Legendre with 0 points", gamba.gauss_legendre, ("as-printed", 0)),
            ("edges that cannot meet", gamba.parallelepiped_volume, (0.1, 0.2, 3.0))):
        cases.append(QualityCase(FAMILY, f"refused: {name}", repr(args), "a clear error",
                                 expected_error="ParameterError",
                                 obtained_error=_raised(func, *args)))
    return cases


def work_precision_scenes(fast: bool) -> list[dict]:
    """Gamba's estimates by three cubature rules, and the random packing against its overlap
    tolerance and particle number (fast: 200 and 400 equal spheres, three tolerances, the
    fewest that let the study extrapolate the limit, two seeds; a few seconds)."""
    gamba = {
        "study": "gamba-estimate",
        "title": "Error against run time: Gamba's estimates (5.3), (5.4) by cubature",
        "parameters": ({"order": [1, 2, 4, 8, 12], "tolerance": [1e-2, 1e-6], "repeats": 1}
                       if fast else {"order": [1, 2, 3, 4, 6, 8, 10, 12, 16],
                                     "tolerance": [1e-2, 1e-4, 1e-6, 1e-8, 1e-10],
                                     "repeats": 3}),
    }
    convergence = {
        "study": "packing-convergence",
        "title": "Error against run time: the random packing's tolerance and particle number",
        "seed": 7,
        "models": {"distribution": {"name": "equal", "radius": "15 um"},
                   "relaxation": "relocation"},
        "parameters": ({"n_particles": [200, 400], "tolerance": [1e-2, 3e-3, 1e-3],
                        "seeds": 2}
                       if fast else {"n_particles": [300, 1000, 3000],
                                     "tolerance": [1e-2, 1e-3, 1e-4], "seeds": 3}),
    }
    return [gamba, convergence]
