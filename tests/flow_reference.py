"""The built-in flow curves in mpmath: the reference that tests compare them with at any
parameters of their domains and any shear rate (the curves' own formulas, at 60 digits, with
``log1p``/``expm1`` where 60 digits would not be enough: ``1 + 1e-300`` is 1 at any working
precision mpmath can afford)."""

from __future__ import annotations

import mpmath as mp

DPS = 60
#: The largest float, and half the smallest subnormal: beyond these a float result is inf or 0.
MAX = mp.mpf(1.7976931348623157e308)
#: Where rounding to nearest overflows: values from MAX up to here round to MAX, not inf.
OVER = mp.mpf(2) ** 1024 - mp.mpf(2) ** 970
UNDER = mp.mpf(2) ** -1075


def _cross(p, g):
    e0, ei = mp.mpf(p["zero_shear_viscosity"]), mp.mpf(p["infinite_shear_viscosity"])
    x_m = (p["time_constant"] * g) ** mp.mpf(p["rate_exponent"])
    return ei + (e0 - ei) / (1 + x_m) if e0 >= ei else e0 + (ei - e0) * x_m / (1 + x_m)


def _carreau(p, g):
    e0, ei = mp.mpf(p["zero_shear_viscosity"]), mp.mpf(p["infinite_shear_viscosity"])
    a, n = mp.mpf(p["yasuda_exponent"]), mp.mpf(p["power_law_index"])
    log_f = (n - 1) * mp.log1p((p["time_constant"] * g) ** a) / a if n != 1 else mp.mpf(0)
    return ei + (e0 - ei) * mp.exp(log_f) if e0 >= ei else e0 + (ei - e0) * -mp.expm1(log_f)


#: Each curve's apparent viscosity eta(rate) [Pa s] at a positive rate, from its parameters.
VISCOSITY = {
    "casson": lambda p, g: (mp.sqrt(p["yield_stress"] / g)
                            + mp.sqrt(p["infinite_shear_viscosity"])) ** 2,
    "herschel-bulkley": lambda p, g: (p["yield_stress"] / g
                                      + p["consistency"] * g ** (mp.mpf(p["power_law_index"]) - 1)),
    "power-law": lambda p, g: p["consistency"] * g ** (mp.mpf(p["power_law_index"]) - 1),
    "newtonian": lambda p, g: mp.mpf(p["viscosity"]),
    "cross": _cross,
    "carreau": _carreau,
}


def exact(curve, rate: float, stress: bool):
    """The exact stress [Pa] (``stress``) or viscosity [Pa s] of a built-in ``curve`` at a
    positive ``rate`` [1/s], or None for a curve this module does not know."""
    formula = VISCOSITY.get(curve.name)
    if formula is None:
        return None
    with mp.workdps(DPS):
        g = mp.mpf(rate)
        eta = formula(curve.params, g)
        return +(eta * g if stress else eta)


def agrees(got: float, want, rtol: float = 1e-12) -> bool:
    """A float against the exact value: inf beyond the floats (MAX for the values above it
    that round to it), 0 below half the smallest subnormal, and otherwise within ``rtol``
    (plus a few subnormal ulps, where a subnormal keeps fewer digits). Within ``rtol`` of half the smallest subnormal, where rounding to 0
    or to that subnormal hangs on digits the float formula cannot keep (a stress
    5e-324 * (0.5 - 2.6e-43) is 5.2e-43 below the tie), either is right."""
    if want > MAX:  # inf from OVER on, MAX below it; either within rtol of OVER
        if want >= OVER * (1 + rtol):
            return got == float("inf")
        return got == float(MAX) or (want >= OVER * (1 - rtol) and got == float("inf"))
    if want < UNDER * (1 - rtol):
        return got == 0.0
    return abs(mp.mpf(got) - want) <= rtol * want + 4 * mp.mpf(2) ** -1074
