"""Oscillatory shear of a viscoelastic paste: moduli, viscosities, phase shift and power laws.

Under an oscillatory strain ``gamma = gamma_0 sin(omega t)`` (3.8), shear rate
``gamma_0 omega cos(omega t)`` (3.9), the stress of a linear viscoelastic material is
``tau = gamma_0 [G' sin(omega t) + G'' cos(omega t)]`` (3.10), with the storage modulus ``G'``
and the loss modulus ``G''``. From them (3.11)–(3.13):

.. math::

    G^* = G' + i G'', \\qquad
    \\eta^* = \\eta' - i\\eta'' = \\frac{G^*}{i\\omega}
            = \\frac{G''}{\\omega} - i\\frac{G'}{\\omega}, \\qquad
    \\zeta = \\arctan\\frac{\\eta'}{\\eta''} = \\arctan\\frac{G''}{G'}

so the dynamic viscosity is ``eta' = G''/omega``, the out-of-phase component
``eta'' = G'/omega``, the modulus of the complex viscosity ``|eta*| = |G*|/omega`` and
``eta' = |eta*| sin(zeta)``, ``eta'' = |eta*| cos(zeta)`` (4.1.4). Frequencies are given in Hz,
as the thesis' measurements are; every formula uses the angular frequency ``omega = 2 pi f``
[rad/s] (the thesis mixes the two: Table 4.1 in Hz, (3.8)–(3.17) and Figure 3.8 in rad/s).

The thesis' (3.14)–(3.17) take ``log G`` linear in ``log omega`` over a range of frequency,
``C G = omega^b``; :func:`power_law_fit` fits ``G = a omega^b`` (``a = 1/C``) by least squares
in log space, with standard errors.

:func:`thesis_4_1_4` and :func:`thesis_4_1_4_readings` load the thesis' measured values
(sections 4.1.3–4.1.5, Table 4.1), shipped as ``solderpaste/rheology/data/thesis_4_1_4.csv``.
"""

from __future__ import annotations

import csv
import io
import math
from typing import Any, NamedTuple

import numpy as np

from solderpaste.core.errors import ParameterError

__all__ = [
    "READING_PRECISION", "PowerLawFit", "Reading", "StrainAmplitudeOverflowWarning",
    "angular_frequency", "complex_modulus", "complex_viscosity_modulus", "dynamic_viscosity",
    "loss_tangent", "out_of_phase_viscosity", "oscillatory_response", "phase_shift",
    "power_law_fit", "strain_amplitude", "stress_response", "thesis_4_1_4",
    "thesis_4_1_4_readings",
]

#: The relative precision [1] to which this project takes the values the thesis reads off its
#: log-axis figures and rounds to two figures ("about 63 kPa", "about 170 Pa.s").
READING_PRECISION = 0.05


# -- validation ---------------------------------------------------------------------------------
def _array(value: Any, name: str, *, positive: bool) -> np.ndarray:
    try:
        x = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ParameterError(f"{name} must be real numbers ({exc}).") from None
    bad = ~np.isfinite(x) | ((x <= 0.0) if positive else (x < 0.0))
    if bad.any():
        first = float(x[bad].flat[0]) if x.ndim else float(x)
        allowed = "finite and > 0" if positive else "finite and >= 0"
        raise ParameterError(f"{name} = {first!r} is not allowed; every value must be {allowed}.")
    return x


def _frequency(frequency: Any) -> np.ndarray:
    return _array(frequency, "frequency [Hz]", positive=True)


def _modulus(value: Any, name: str) -> np.ndarray:
    return _array(value, f"{name} [Pa]", positive=False)


def _out(x: np.ndarray):
    return float(x) if np.ndim(x) == 0 else x


# -- (3.10)-(3.13) ------------------------------------------------------------------------------
def angular_frequency(frequency):
    """``omega = 2 pi f`` [rad/s] of a frequency ``f`` [Hz].

    Examples
    --------
    >>> round(angular_frequency(50.0), 4)
    314.1593
    """
    return _out(2.0 * math.pi * _frequency(frequency))


def dynamic_viscosity(frequency, loss_modulus):
    """Dynamic viscosity ``eta' = G''/omega`` [Pa s] (3.12, 3.16).

    Parameters
    ----------
    frequency : float or array_like [Hz]
        Oscillation frequency ``f > 0``; ``omega = 2 pi f``.
    loss_modulus : float or array_like [Pa]
        ``G'' >= 0``.

    Examples
    --------
    >>> round(dynamic_viscosity(50.0, 63e3), 1)     # thesis 4.1.4, 500 Pa, 50 Hz
    200.5
    """
    return _out(_modulus(loss_modulus, "loss_modulus") / (2.0 * math.pi * _frequency(frequency)))


def out_of_phase_viscosity(frequency, storage_modulus):
    """Out-of-phase component of the complex viscosity ``eta'' = G'/omega`` [Pa s] (3.12, 3.17).

    Examples
    --------
    >>> round(out_of_phase_viscosity(50.0, 23e3), 2)
    73.21
    """
    return _out(_modulus(storage_modulus, "storage_modulus")
                / (2.0 * math.pi * _frequency(frequency)))


def complex_modulus(storage_modulus, loss_modulus):
    """Modulus of the complex modulus ``|G*| = sqrt(G'^2 + G''^2)`` [Pa] (3.11), without
    overflow (``numpy.hypot``).

    Examples
    --------
    >>> round(complex_modulus(23e3, 63e3))         # the thesis' 67000 Pa (4.1.4)
    67067
    """
    return _out(np.hypot(_modulus(storage_modulus, "storage_modulus"),
                         _modulus(loss_modulus, "loss_modulus")))


def complex_viscosity_modulus(frequency, storage_modulus, loss_modulus):
    """Modulus of the complex viscosity ``|eta*| = |G*|/omega`` [Pa s] (3.12).

    Examples
    --------
    >>> round(complex_viscosity_modulus(50.0, 23e3, 63e3), 1)   # thesis: 220 Pa s
    213.5
    """
    return _out(np.hypot(_modulus(storage_modulus, "storage_modulus"),
                         _modulus(loss_modulus, "loss_modulus"))
                / (2.0 * math.pi * _frequency(frequency)))


def phase_shift(storage_modulus, loss_modulus):
    """Phase shift ``zeta = arctan(G''/G')`` [rad] (3.13), in ``[0, pi/2]``.

    Computed as ``atan2(G'', G')``: ``pi/2`` for a purely viscous response (``G' = 0``),
    ``0`` for a purely elastic one; NaN where both moduli are zero.

    Examples
    --------
    >>> round(math.degrees(phase_shift(23e3, 63e3)), 1)    # thesis 4.1.4: about 70 degrees
    69.9
    """
    g1 = _modulus(storage_modulus, "storage_modulus")
    g2 = _modulus(loss_modulus, "loss_modulus")
    out = np.arctan2(g2, g1)
    return _out(np.where((g1 == 0) & (g2 == 0), np.nan, out))


def loss_tangent(storage_modulus, loss_modulus):
    """``tan(zeta) = G''/G'`` [1]; ``inf`` where ``G' = 0 < G''``.

    Examples
    --------
    >>> round(loss_tangent(17e3, 63e3), 2)      # thesis 4.1.4: G''/G' about 3.7
    3.71
    """
    g1 = _modulus(storage_modulus, "storage_modulus")
    g2 = _modulus(loss_modulus, "loss_modulus")
    with np.errstate(divide="ignore", invalid="ignore"):
        return _out(g2 / g1)


class StrainAmplitudeOverflowWarning(RuntimeWarning):
    """``gamma_0 = tau_0/|G*|`` is beyond the largest float64 (about 1.8e308) at some of the
    points a :func:`strain_amplitude` call was asked for, with ``tau_0`` and ``|G*| > 0``
    finite: those values are ``inf``, the true ratio rounded to the floats. Given once per
    call, naming how many values overflowed and the largest ``log10 gamma_0`` among them."""


def strain_amplitude(stress_amplitude, storage_modulus, loss_modulus):
    """Strain amplitude ``gamma_0 = tau_0/|G*|`` [1] of a stress-controlled test (4.1.4).

    ``tau_0`` and the two moduli are each split into a mantissa and a power of two first, so
    neither ``|G*|`` (``hypot`` of moduli near 1.8e308) nor the division overflows or
    underflows on the way: the result is the ratio rounded once or twice, and ``inf`` only
    where ``gamma_0`` itself is beyond the largest float64 (an extreme stress over a tiny
    ``|G*|``), with one :class:`StrainAmplitudeOverflowWarning` for the call. ``|G*| = 0``
    gives ``inf`` (``tau_0 > 0``: no stiffness to hold the stress; no warning, the value is
    exact) or NaN (``tau_0 = 0``).

    Parameters
    ----------
    stress_amplitude : float or array_like [Pa]
        The controlled stress amplitude ``tau_0 >= 0``.
    storage_modulus, loss_modulus : float or array_like [Pa]
        ``G' >= 0`` and ``G'' >= 0``; broadcast against ``stress_amplitude``.

    Returns
    -------
    float or numpy.ndarray [1]

    Examples
    --------
    >>> round(strain_amplitude(500.0, 23e3, 63e3), 5)    # thesis: about 7.5e-3
    0.00746
    """
    tau = _array(stress_amplitude, "stress_amplitude [Pa]", positive=False)
    g1 = _modulus(storage_modulus, "storage_modulus")
    g2 = _modulus(loss_modulus, "loss_modulus")
    # |G*| = hypot(G', G'') = 2^e hypot(G'/2^e, G''/2^e) with the larger modulus scaled into
    # [1/2, 1), and tau_0 = m 2^k: the quotient m/h is of order one, and ldexp rounds only
    # where the result itself leaves the normal floats.
    _, e = np.frexp(np.maximum(g1, g2))
    h = np.hypot(np.ldexp(g1, -e), np.ldexp(g2, -e))
    m, k = np.frexp(tau)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        quotient = m / h
        out = np.ldexp(quotient, k - e)
    over = np.isposinf(out) & (h > 0.0)
    if over.any():
        _warn_strain_overflow(over, np.broadcast_to(quotient, over.shape),
                              np.broadcast_to(k - e, over.shape),
                              np.broadcast_to(tau, over.shape))
    return _out(out)


def _warn_strain_overflow(over, quotient, exponent, tau):
    """One :class:`StrainAmplitudeOverflowWarning` for the ``over`` points of a call, with the
    largest ``log10 gamma_0 = log10(m/h) + (k - e) log10(2)`` among them (exact to rounding,
    from the split of :func:`strain_amplitude`)."""
    import warnings

    log10 = np.log10(quotient[over]) + exponent[over] * math.log10(2.0)
    i = int(np.argmax(log10))
    count, total = int(over.sum()), over.size
    where = "" if total == 1 else f" at {count} of {total} values"
    largest = "" if count == 1 else "the largest, "
    warnings.warn(
        f"strain_amplitude: gamma_0 = tau_0/|G*| is beyond the largest float64 (1.8e308) and is "
        f"inf{where}; {largest}log10 gamma_0 = {log10[i]:.6g} at stress_amplitude = "
        f"{float(tau[over][i])!r} Pa. tau_0 and |G*| (complex_modulus) are finite there: take "
        "their ratio in logarithms, log10(tau_0) - log10(|G*|), where it is needed.",
        StrainAmplitudeOverflowWarning, stacklevel=3)


def stress_response(time, strain_amplitude, frequency, storage_modulus, loss_modulus):
    """The stress ``tau(t) = gamma_0 [G' sin(omega t) + G'' cos(omega t)]`` [Pa] (3.10).

    Parameters
    ----------
    time : float or array_like [s]
    strain_amplitude : float [1]
        ``gamma_0 >= 0`` of the strain ``gamma_0 sin(omega t)`` (3.8).
    frequency : float [Hz]
    storage_modulus, loss_modulus : float [Pa]

    Examples
    --------
    >>> stress_response(0.0, 0.01, 50.0, 23e3, 63e3)
    630.0
    """
    t = np.asarray(time, dtype=float)
    g0 = _array(strain_amplitude, "strain_amplitude", positive=False)
    phase = 2.0 * math.pi * _frequency(frequency) * t
    return _out(g0 * (_modulus(storage_modulus, "storage_modulus") * np.sin(phase)
                      + _modulus(loss_modulus, "loss_modulus") * np.cos(phase)))


def oscillatory_response(frequency, storage_modulus, loss_modulus, *, stress_amplitude=None):
    """Everything (3.10)–(3.13) gives from ``G'(f)`` and ``G''(f)``, as an ``xarray.Dataset``.

    Parameters
    ----------
    frequency : array_like [Hz]
        1-D, the dimension ``frequency``.
    storage_modulus, loss_modulus : array_like [Pa]
        Same shape as ``frequency``.
    stress_amplitude : float [Pa], optional
        The controlled stress of a stress-controlled test: adds ``strain_amplitude``.

    Returns
    -------
    xarray.Dataset
        ``storage_modulus``, ``loss_modulus``, ``complex_modulus``, ``dynamic_viscosity``,
        ``out_of_phase_viscosity``, ``complex_viscosity_modulus``, ``phase_shift`` [rad],
        ``loss_tangent`` and (with ``stress_amplitude``) ``strain_amplitude``, against
        ``frequency`` with the coordinate ``angular_frequency``.
    """
    import xarray as xr

    f = np.atleast_1d(_frequency(frequency))
    g1 = np.atleast_1d(_modulus(storage_modulus, "storage_modulus"))
    g2 = np.atleast_1d(_modulus(loss_modulus, "loss_modulus"))
    if f.ndim != 1 or g1.shape != f.shape or g2.shape != f.shape:
        raise ParameterError(
            f"frequency (shape {f.shape}), storage_modulus (shape {g1.shape}) and loss_modulus "
            f"(shape {g2.shape}) must be 1-D and of the same length: one G', G'' per frequency.")
    data = {name: ("frequency", np.asarray(values, dtype=float), {"units": u, "long_name": ln})
            for name, values, u, ln in _response_columns(f, g1, g2)}
    if stress_amplitude is not None:
        data["strain_amplitude"] = ("frequency", np.atleast_1d(
            strain_amplitude(stress_amplitude, g1, g2)),
            {"units": "1", "long_name": "strain amplitude tau_0/|G*|"})
    return xr.Dataset(data, coords={
        "frequency": ("frequency", f, {"units": "Hz", "long_name": "oscillation frequency"}),
        "angular_frequency": ("frequency", 2.0 * math.pi * f,
                              {"units": "rad/s", "long_name": "angular frequency 2 pi f"})})


def _response_columns(f, g1, g2):
    return (
        ("storage_modulus", g1, "Pa", "storage modulus G'"),
        ("loss_modulus", g2, "Pa", "loss modulus G''"),
        ("complex_modulus", complex_modulus(g1, g2), "Pa", "modulus of the complex modulus |G*|"),
        ("dynamic_viscosity", dynamic_viscosity(f, g2), "Pa s",
         "dynamic viscosity eta' = G''/omega"),
        ("out_of_phase_viscosity", out_of_phase_viscosity(f, g1), "Pa s",
         "out-of-phase viscosity eta'' = G'/omega"),
        ("complex_viscosity_modulus", complex_viscosity_modulus(f, g1, g2), "Pa s",
         "modulus of the complex viscosity |eta*|"),
        ("phase_shift", phase_shift(g1, g2), "rad", "phase shift arctan(G''/G')"),
        ("loss_tangent", loss_tangent(g1, g2), "1", "loss tangent G''/G'"),
    )


# -- (3.14)-(3.17) ------------------------------------------------------------------------------
class PowerLawFit(NamedTuple):
    """A least-squares fit of ``G = a omega^b`` (3.14, 3.15), ``omega = 2 pi f`` [rad/s].

    ``coefficient`` is ``a`` [Pa], the modulus the power law gives at ``omega = 1 rad/s``
    (the thesis' ``C = 1/a``); ``exponent`` is ``b`` [1]. Standard errors come from the
    residuals of ``ln G`` (``s^2 (X^T X)^-1``, ``s^2 = SSR/(m - 2)``); they are NaN when
    ``residual_dof = m - 2`` is 0 (two frequencies: the line passes through both points).
    ``coefficient_standard_error`` is ``a`` times the standard error of ``ln a``.
    """

    coefficient: float
    exponent: float
    coefficient_standard_error: float
    exponent_standard_error: float
    log_coefficient_standard_error: float
    correlation: float
    residual_dof: int
    rms_log_residual: float

    def modulus(self, frequency):
        """The fitted modulus ``a omega^b`` [Pa] at ``frequency`` [Hz]."""
        return self.coefficient * (2.0 * math.pi * np.asarray(frequency, dtype=float)) \
            ** self.exponent

    def viscosity(self, frequency):
        """The viscosity the fit gives by (3.16)/(3.17), ``a omega^(b - 1)`` [Pa s] (``eta'``
        for a fit of ``G''``, ``eta''`` for one of ``G'``)."""
        return self.coefficient * (2.0 * math.pi * np.asarray(frequency, dtype=float)) \
            ** (self.exponent - 1.0)


def power_law_fit(frequency, modulus, *, name: str = "modulus") -> PowerLawFit:
    """Fit ``G = a omega^b`` to moduli measured at frequencies ``f`` (3.14, 3.15).

    The fit is the straight line ``ln G = ln a + b ln omega`` of (3.14a)/(3.15a), by ordinary
    least squares: measurement errors of a modulus are a fraction of its value, so they are
    even in ``ln G``.

    Parameters
    ----------
    frequency : array_like [Hz]
        At least two distinct frequencies ``f > 0``; ``omega = 2 pi f``.
    modulus : array_like [Pa]
        ``G'`` or ``G''`` at those frequencies, all ``> 0`` (``ln G`` is fitted: a purely
        viscous reading ``G' = 0`` has no power law).
    name : str
        What ``modulus`` is (e.g. ``"storage_modulus"``), for the error messages.

    Returns
    -------
    PowerLawFit

    Raises
    ------
    ParameterError
        Shapes differ, non-positive or non-finite values (the message names ``name``, the
        value and its frequency), fewer than two distinct frequencies.

    Examples
    --------
    >>> fit = power_law_fit([50.0, 90.0], [63e3, 95e3])    # thesis 4.1.4, G''
    >>> round(fit.exponent, 3), fit.residual_dof
    (0.699, 0)
    """
    f = _frequency(frequency).ravel()
    g = _array(modulus, f"{name} [Pa]", positive=False).ravel()
    if f.shape != g.shape:
        raise ParameterError(f"frequency ({f.size} values) and {name} ({g.size} values) must "
                             "have the same length: one modulus per frequency.")
    zero = g == 0.0
    if zero.any():  # a modulus may be 0 (3.13 gives a phase shift of pi/2), not so ln G
        raise ParameterError(
            f"{name} [Pa] = 0.0 at frequency = {float(f[zero][0])!r} Hz is not allowed "
            f"({int(zero.sum())} of {g.size} values); the power-law fit G = a omega^b is a "
            "straight line in ln G and needs every G > 0 (a purely viscous reading, G' = 0, "
            "has no power law): leave those frequencies out of the fit.")
    if np.unique(f).size < 2:
        raise ParameterError(f"frequency = {f.tolist()!r}: a power-law fit needs at least two "
                             "distinct frequencies.")
    x = np.log(2.0 * math.pi * f)
    y = np.log(g)
    m = x.size
    x_mean = x.mean()
    dx = x - x_mean
    sxx = float(dx @ dx)
    b = float(dx @ (y - y.mean())) / sxx
    log_a = float(y.mean() - b * x_mean)
    res = y - (log_a + b * x)
    dof = m - 2
    ssr = float(res @ res)
    if dof > 0:
        s2 = ssr / dof
        se_b = math.sqrt(s2 / sxx)
        se_log_a = math.sqrt(s2 * (1.0 / m + x_mean ** 2 / sxx))
    else:
        se_b = se_log_a = math.nan
    # corr(ln a, b) = -x_mean / sqrt(x_mean^2 + Sxx/m): independent of the noise
    corr = -x_mean / math.sqrt(x_mean ** 2 + sxx / m)
    a = math.exp(log_a)
    return PowerLawFit(coefficient=a, exponent=b, coefficient_standard_error=a * se_log_a,
                       exponent_standard_error=se_b, log_coefficient_standard_error=se_log_a,
                       correlation=corr, residual_dof=dof, rms_log_residual=math.sqrt(ssr / m))


# -- the thesis' measurements (4.1.3-4.1.5, Table 4.1) --------------------------------------------
class Reading(NamedTuple):
    """One value the thesis quotes, in SI units (a range when ``value_low < value_high``)."""

    experiment: str
    control: str
    control_amplitude: float
    control_units: str
    frequency: float  # [Hz]; NaN when the value is not given at one frequency
    condition: str
    quantity: str
    value_low: float
    value_high: float
    units: str
    thesis_text: str
    source: str


_DATA_FILE = "thesis_4_1_4.csv"


def _data_text() -> str:
    from importlib.resources import files

    return (files("solderpaste.rheology") / "data" / _DATA_FILE).read_text(encoding="utf-8")


def thesis_4_1_4_readings() -> list[Reading]:
    """Every value the thesis quotes for its oscillatory-shear tests, with its source.

    Read from the package data file ``solderpaste/rheology/data/thesis_4_1_4.csv``: Table 4.1
    (control, frequency range, measuring points, disc gap, temperature), 4.1.3 (the samples),
    4.1.4 A (strain-controlled sweep, Figure 4.3), 4.1.4 B (stress-controlled sweeps at 500
    and 1000 Pa, Figures 4.4 and 4.5) and 4.1.5 b (phase shifts). Each reading keeps the
    thesis' own words in ``thesis_text``.

    Examples
    --------
    >>> [r.value_low for r in thesis_4_1_4_readings()
    ...  if r.quantity == "storage_modulus" and r.experiment == "third"]
    [17000.0, 26000.0]
    """
    lines = [line for line in _data_text().splitlines() if not line.startswith("#")]
    out = []
    for row in csv.DictReader(io.StringIO("\n".join(lines))):
        out.append(Reading(
            experiment=row["experiment"], control=row["control"],
            control_amplitude=float(row["control_amplitude"]),
            control_units=row["control_units"],
            frequency=float(row["frequency"]) if row["frequency"] else math.nan,
            condition=row["condition"], quantity=row["quantity"],
            value_low=float(row["value_low"]), value_high=float(row["value_high"]),
            units=row["units"], thesis_text=row["thesis_text"], source=row["source"]))
    return out


#: The stress-controlled experiments of Table 4.1 whose G' and G'' the thesis quotes.
THESIS_SWEEPS = ("second", "third")


def thesis_4_1_4(experiments=THESIS_SWEEPS):
    """The stress-controlled sweeps of 4.1.4 B as an ``xarray.Dataset`` (dims ``experiment``,
    ``frequency``).

    The thesis quotes ``G'`` and ``G''`` at the ends of each 50–90 Hz sweep (9 measuring
    points each, Table 4.1, of which only the end values are given in the text), and ``|eta*|``
    as read off Figures 4.4 and 4.5.

    Parameters
    ----------
    experiments : sequence of {"second", "third"}
        The experiments of Table 4.1: "second" at a stress amplitude of 500 Pa, "third" at
        1000 Pa.

    Returns
    -------
    xarray.Dataset
        ``storage_modulus``, ``loss_modulus`` and ``quoted_complex_viscosity_modulus`` [Pa, Pa,
        Pa s] against ``experiment`` and ``frequency`` [Hz], with the coordinate
        ``stress_amplitude`` [Pa] along ``experiment``; the attribute ``source``.

    Examples
    --------
    >>> ds = thesis_4_1_4()
    >>> ds["storage_modulus"].sel(experiment="second").values.tolist()
    [23000.0, 34000.0]
    """
    import xarray as xr

    if isinstance(experiments, str):
        experiments = [experiments]
    experiments = list(experiments)
    for e in experiments:
        if e not in THESIS_SWEEPS:
            from solderpaste.core.errors import one_of

            raise ParameterError(f"experiment = {e!r} has no quoted G', G'' in the thesis; "
                                 f"{one_of(e, THESIS_SWEEPS)}")
    if not experiments or len(set(experiments)) != len(experiments):
        raise ParameterError(f"experiments = {experiments!r} must name each experiment once.")
    readings = thesis_4_1_4_readings()
    freqs = sorted({r.frequency for r in readings
                    if r.experiment in experiments and r.quantity == "loss_modulus"})
    names = {"storage_modulus": "storage modulus G' (thesis 4.1.4 B)",
             "loss_modulus": "loss modulus G'' (thesis 4.1.4 B)",
             "quoted_complex_viscosity_modulus": "modulus of the complex viscosity |eta*| "
                                                 "quoted by the thesis (4.1.4 B)"}
    quantity = {"storage_modulus": "storage_modulus", "loss_modulus": "loss_modulus",
                "quoted_complex_viscosity_modulus": "complex_viscosity_modulus"}
    data = {}
    for var, long_name in names.items():
        values = np.full((len(experiments), len(freqs)), np.nan)
        for r in readings:
            if r.quantity == quantity[var] and r.experiment in experiments \
                    and r.frequency in freqs:
                values[experiments.index(r.experiment), freqs.index(r.frequency)] = r.value_low
        data[var] = (("experiment", "frequency"), values,
                     {"units": "Pa s" if var.startswith("quoted") else "Pa",
                      "long_name": long_name})
    amplitude = [next(r.control_amplitude for r in readings if r.experiment == e)
                 for e in experiments]
    ds = xr.Dataset(data, coords={
        "experiment": ("experiment", experiments, {"long_name": "experiment of Table 4.1"}),
        "stress_amplitude": ("experiment", np.asarray(amplitude, dtype=float),
                             {"units": "Pa", "long_name": "controlled shear stress amplitude"}),
        "frequency": ("frequency", np.asarray(freqs, dtype=float),
                      {"units": "Hz", "long_name": "oscillation frequency"}),
    })
    ds.attrs["source"] = ("thesis 4.1.4 B, Figures 4.4 and 4.5 (values read off log-axis "
                          "figures, about +-5 %)")
    return ds
