"""The thesis' viscosity formulas verbatim in mpmath: the references of the accuracy tests
and of ``solderpaste report``.

Each formula is written exactly as printed in the thesis (section 6.1) and evaluated at high
precision on the very float inputs a model receives (``mpmath.mpf(float)`` is exact), so the
comparison measures the error of a model's kernel alone, not the conditioning of the formula.
mpmath is imported here only, on first use (it comes with the ``test`` extra).
"""

from __future__ import annotations

import math
import warnings

import mpmath
import numpy as np

from solderpaste.core.viscosity import ViscosityOverflowWarning
from solderpaste.viscosity import closed_form as cf

__all__ = ["CASES", "M", "relative_errors", "sengun_formula", "modified_n_formula"]


def M(x) -> mpmath.mpf:
    """``x`` as an mpmath number, through ``float`` (exact: the very float a model sees)."""
    return mpmath.mpf(float(x))


# -- the thesis' formulas, verbatim -------------------------------------------------------------

def sengun_formula(phi, pm, c1=1.0):
    """Sengun and Probstein's ``eta_r`` [1] (6.12) as printed, in mpmath.

    Parameters
    ----------
    phi : mpmath.mpf [1]
        Solid volume fraction, ``0 < phi < pm``.
    pm : mpmath.mpf [1]
        Maximum solid volume fraction ``phi_m``.
    c1 : float [1]
        The coefficient in front of the formula (1 as printed).

    Returns
    -------
    mpmath.mpf [1]
    """
    beta = mpmath.cbrt(phi / pm) / (1 - mpmath.cbrt(phi / pm))
    return 1 + M(c1) * 3 * mpmath.pi / 8 * beta / (beta + 1) * (
        (3 + M(4.5) * beta + beta**2) / (beta + 1) - 3 * (1 + 1 / beta) * mpmath.log(beta + 1))


def modified_n_formula(n):
    """The modified-n ``eta_r(phi, pm)`` [1] (6.14) as printed, as a function of the
    exponent ``n`` [1] (an mpmath function of ``phi`` [1] and ``pm`` [1])."""
    n = M(n)
    return lambda phi, pm: mpmath.exp(5 * pm / (2 * (n - 1)) * ((1 - phi / pm) ** (1 - n) - 1))


CASES = {
    # name: (model, formula(phi, phi_m) in mpmath, thesis equation)
    "einstein": (cf.EinsteinModel(), lambda p, pm: 1 + M(2.5) * p),                       # 6.1
    "arrhenius": (cf.ArrheniusModel(), lambda p, pm: mpmath.exp(M(5) / 2 * p)),            # 6.7
    "ball-richmond": (cf.BallRichmondModel(),                                              # 6.9
                      lambda p, pm: (1 - (1 / pm) * p) ** (-M(5) / (2 * (1 / pm)))),
    "mooney": (cf.MooneyModel(), lambda p, pm: mpmath.exp(M(5) / 2 * p / (1 - p / pm))),   # 6.3
    "krieger-dougherty": (cf.KriegerDoughertyModel(),                                      # 6.4
                          lambda p, pm: (1 - p / pm) ** (-M(2.5) * pm)),
    "maron-pierce": (cf.MaronPierceModel(), lambda p, pm: (1 - p / pm) ** -2),             # 6.5
    "frankel-acrivos": (cf.FrankelAcrivosModel(),                                          # 6.11
                        lambda p, pm: M(9 / 8) * mpmath.cbrt(p / pm) / (1 - mpmath.cbrt(p / pm))),
    "sengun": (cf.SengunProbsteinModel(), sengun_formula),                                 # 6.12
    "sengun C1=1.3": (cf.SengunProbsteinModel(coefficient=1.3),
                      lambda p, pm: sengun_formula(p, pm, 1.3)),
    "chong": (cf.ChongModel(),                                                             # 6.15
              lambda p, pm: (1 + M(0.75) * (p / pm) / (1 - p / pm)) ** 2),
    "storms": (cf.StormsModel(),                                                           # 6.16
               lambda p, pm: (1 + M(1.0) * p / (1 - p / pm)) ** (M(3.3) * pm)),
    "thomas": (cf.ThomasModel(),                                               # Thomas 1965
               lambda p, pm: (1 + M(2.5) * p + M(10.05) * p**2
                              + M(0.00273) * mpmath.exp(M(16.6) * p))),
    "power-series": (cf.PowerSeriesModel(coefficients=[2.5, 10.05, -3.0, 7.0]),            # 6.13
                     lambda p, pm: 1 + M(2.5) * p + M(10.05) * p**2 - 3 * p**3 + 7 * p**4),
    **{f"modified-n n={n!r}": (cf.ModifiedNModel(n=n), modified_n_formula(n))             # 6.14
       for n in (1 + 1e-12, 1 + 1e-8, 1.5, 2.0)},
}


def relative_errors(model, formula, phi_ms=(0.524, 0.6, 0.637), ratios=None, dps=50):
    """(relative errors of ln eta_r, relative errors of eta_r, exact |ln eta_r|) per point.

    Parameters
    ----------
    model : ViscosityModel
        The model whose kernel is measured.
    formula : callable
        ``formula(phi, pm)`` in mpmath, the exact ``eta_r`` [1] (see :data:`CASES`).
    phi_ms : sequence of float [1]
        The maximum solid fractions ``phi_m`` evaluated at.
    ratios : array_like [1], optional
        The ratios ``phi/phi_m`` evaluated at, below 1 (default: 24 from 1e-12 up, log-spaced).
    dps : int
        mpmath's working precision in decimal digits.

    Returns
    -------
    tuple of three numpy.ndarray [1]
        One value per point, ``phi_m`` by ``phi_m``.
    """
    ratios = np.logspace(-12, 0, 25)[:-1] if ratios is None else ratios
    with mpmath.workdps(dps):
        return _errors_at_precision(model, formula, phi_ms, ratios)


def _errors_at_precision(model, formula, phi_ms, ratios):
    err_log, err_eta, size = [], [], []
    for pm in phi_ms:
        phi = pm * ratios  # floats below pm; the same floats go to both sides
        got_log = model.log_relative_viscosity(phi, pm if model.uses_max_packing else None)
        with warnings.catch_warnings():  # inf beyond the floats is compared as such below
            warnings.simplefilter("ignore", ViscosityOverflowWarning)
            got_eta = model.relative_viscosity(phi, pm if model.uses_max_packing else None)
        for p, lg, et in zip(phi, got_log, got_eta):
            exact = formula(M(p), M(pm))
            exact_log = mpmath.log(exact)
            err_log.append(float(abs((M(lg) - exact_log) / exact_log)))
            err_eta.append(float(abs((M(et) - exact) / exact)) if math.isfinite(et) else 0.0)
            size.append(float(abs(exact_log)))
    return np.array(err_log), np.array(err_eta), np.array(size)
