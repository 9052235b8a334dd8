"""The printing stroke: velocity regimes (Figures 3.2, 3.3) and the paste roll's motion in
front of a vibrating squeegee (thesis 3.1.2, Figure 3.4).

The thesis takes the paste roll as a point mass that moves with the tip while the tip
advances and stays where it is while the tip retreats (the tack force being far below the
inertial force ``m A omega^2``). Its displacement is therefore the running maximum of the
tip's displacement,

.. math:: P(t) = \\max_{t_0 \\le s \\le t} S(s),

its velocity is the tip's while they touch and zero otherwise. The tip *separates* from the
paste at each crest that is a new maximum, and *re-contacts* it at the first forward crossing
of that crest's level (a crest that only reaches the level again is a touch, not a
re-contact, as in :mod:`solderpaste.core.motion`). All events are exact, for any motion law.

Note: 3.1.2 writes "the condition V_min >= V_0" for the always-forward case; it means
``V_min >= 0`` (Figure 3.2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from solderpaste.core.errors import ParameterError
from solderpaste.core.motion import MotionLaw
from solderpaste.core.parameters import broadcast_together
from solderpaste.squeegee.motion import checked

__all__ = [
    "REGIMES", "PasteRoll", "acceleration_modulus", "minimum_velocity",
    "separation_acceleration_thesis", "modulus_approximation_error", "velocity_regime",
    "velocity_regime_code", "vibration_speed",
]

#: The V_min regimes of Figures 3.2 and 3.3, by code 0, 1, 2 (-1: the law cannot say).
REGIMES = ("always-forward", "instantaneous-stop", "backward")


def _omega(frequency):
    return 2.0 * math.pi * frequency


def vibration_speed(amplitude, frequency):
    """Vibration velocity amplitude ``V_s = A omega`` [m/s] (3.2), ``omega = 2 pi f``.

    Parameters
    ----------
    amplitude : float or array_like [m]
    frequency : float or array_like [Hz]

    Examples
    --------
    >>> round(float(vibration_speed(0.3e-3, 100.0)), 4)   # thesis 3.2.4: 0.1884 m/s
    0.1885
    """
    return _scalar(_finite_modulus(amplitude, frequency, 1, "vibration_speed", "m/s"))


def acceleration_modulus(amplitude, frequency):
    """Acceleration modulus ``A omega^2`` [m/s2] (3.3), ``omega = 2 pi f``.

    .. math:: a_{\\max} = A\\omega^2 = A (2\\pi f)^2

    Examples
    --------
    >>> round(float(acceleration_modulus(0.2e-3, 150.0)), 1)   # thesis 3.2.4: 177.5 m/s^2
    177.7
    """
    return _scalar(_finite_modulus(amplitude, frequency, 2, "acceleration_modulus", "m/s2"))


def _modulus(a, f, power: int):
    """``A omega^power`` (``power`` 1 or 2) as ``(A omega) omega``: no intermediate overflow
    (``omega^2`` alone overflows from ``f ~ 2e153 Hz`` whatever ``A``), so the result is
    ``inf`` only where ``A omega^power`` itself exceeds the largest float."""
    import numpy as np

    omega = _omega(f)
    with np.errstate(over="ignore"):
        out = a * omega
        return out * omega if power == 2 else out


def _finite_modulus(amplitude, frequency, power: int, owner: str, units: str):
    """:func:`_modulus` of checked inputs, refused with :class:`ParameterError` where it is
    beyond the largest float (an ``inf`` would pass silently into every later result)."""
    import numpy as np

    a = checked(amplitude, "amplitude", owner, units="m")
    f = checked(frequency, "frequency", owner, units="Hz")
    out = _modulus(a, f, power)
    if not np.all(np.isfinite(out)):
        a_b, f_b = np.broadcast_arrays(a, f)
        bad = ~np.isfinite(np.broadcast_to(out, a_b.shape))
        what = "A omega" if power == 1 else "A omega^2"
        raise ParameterError(
            f"{owner}: amplitude = {float(a_b[bad].flat[0])!r} m with frequency = "
            f"{float(f_b[bad].flat[0])!r} Hz is not allowed: {what} overflows (it exceeds the "
            f"largest float, {np.finfo(float).max:.3g} {units}); give a smaller amplitude or "
            "frequency.")
    return out


def minimum_velocity(speed, amplitude, frequency):
    """``V_min = V0 - A omega`` [m/s], the least tip velocity (Figure 3.2)."""
    v0 = checked(speed, "speed", "minimum_velocity", units="m/s")
    return _scalar(v0 - _finite_modulus(amplitude, frequency, 1, "minimum_velocity", "m/s"))


def velocity_regime_code(speed, amplitude, frequency):
    """The regime code of each ``(V0, A, f)``: 0 always forward (``V0 > A omega``),
    1 an instantaneous stop (``V0 = A omega`` exactly), 2 backward motion (``V0 < A omega``).

    Vectorised; the comparison is exact, so ``V0 = A omega`` is a stop only when the two
    floats are equal.
    """
    import numpy as np

    v0 = checked(speed, "speed", "velocity_regime", units="m/s")
    # A omega beyond the largest float is inf here, which still compares right (backward)
    vs = np.asarray(_modulus(checked(amplitude, "amplitude", "velocity_regime", units="m"),
                             checked(frequency, "frequency", "velocity_regime", units="Hz"), 1),
                    dtype=float)
    code = np.where(v0 > vs, 0, np.where(v0 == vs, 1, 2)).astype(np.int8)
    return int(code) if code.ndim == 0 else code


def velocity_regime(law_or_speed: Any, amplitude=None, frequency=None) -> str:
    """The regime name of a motion law, or of ``(V0, A, f)``: one of :data:`REGIMES`, or
    ``"unknown"`` for a law without :meth:`~solderpaste.core.motion.MotionLaw.minimum_velocity`.

    Examples
    --------
    >>> velocity_regime(0.02, 0.15e-3, 100.0)
    'backward'
    >>> velocity_regime(0.02, 0.02e-3, 100.0)
    'always-forward'
    """
    if isinstance(law_or_speed, MotionLaw):
        vmin = law_or_speed.minimum_velocity()
        if vmin is None:
            return "unknown"
        return REGIMES[0] if vmin > 0 else REGIMES[1] if vmin == 0 else REGIMES[2]
    return REGIMES[int(velocity_regime_code(law_or_speed, amplitude, frequency))]


def _scaled_speeds(speed, amplitude, frequency, owner: str):
    """``V_s = A omega`` and ``V0`` on a common power-of-two scale: ``(m, w, k, mw, ew)`` with
    ``V_s = m 2^k``, ``V0 = w 2^k``, ``omega = mw 2^ew``, ``m, mw`` in ``[1/2, 1)`` (or 0).

    ``m`` is the mantissa of ``fl(A omega)`` (the same rounding as :func:`vibration_speed`
    wherever that is a normal float, so ``w < m`` exactly where ``V0 < V_s`` there), but it
    exists where ``A omega`` or ``omega`` itself under- or overflows. ``w`` is exact unless
    ``alpha = w/m`` is below about ``1e-308`` (``w`` subnormal, its square negligible), and
    ``inf`` (so not below ``m``) where ``V0`` is beyond ``2^1024 V_s``.
    """
    import numpy as np

    v0 = checked(speed, "speed", owner, units="m/s")
    a = checked(amplitude, "amplitude", owner, units="m")
    f = checked(frequency, "frequency", owner, units="Hz")
    v0, a, f = broadcast_together({"speed": v0, "amplitude": a, "frequency": f}, owner)
    mf, ef = np.frexp(f)
    mw, ew = np.frexp(2.0 * math.pi * mf)  # fl(2 pi f) is this times 2^ef: omega never inf
    ew = ew + ef
    ma, ea = np.frexp(a)
    m, k = np.frexp(ma * mw)
    k = k + ea + ew
    with np.errstate(over="ignore", under="ignore"):
        w = np.ldexp(v0, -k)
    return m, w, k, mw, ew


def separation_acceleration_thesis(speed, amplitude, frequency):
    """The tip's acceleration [m/s2] at the moment it starts to move backward, (3.4)–(3.5).

    .. math::

        \\cos(\\omega t) = -\\frac{V_0}{A\\omega} = -\\alpha, \\qquad
        a_t = -A\\omega^2\\sqrt{1-\\alpha^2} = -\\omega V_s \\sqrt{1 - \\alpha^2}
            = -\\omega\\sqrt{(V_s - V_0)(V_s + V_0)}

    NaN where ``alpha >= 1`` (no backward motion, so no separation). For the sinusoidal law
    this is exact; :class:`PasteRoll` evaluates the acceleration of any law at its exact
    separation instants, and the tests show the two agree.

    Evaluated in the last form with ``V_s``, ``V0`` and ``omega`` scaled by powers of two, so
    that nothing under- or overflows before the result does: to a few ulps (mpmath) wherever
    ``|a_t|`` is a normal float, ``-0.0`` or ``-inf`` (no warning) only where its exact value
    is beyond the floats. As ``alpha -> 1`` the rounding of ``V_s = A omega`` (one ulp) limits
    the relative accuracy to about ``1e-16/(1 - alpha)``, which is the problem's own condition.
    """
    import numpy as np

    m, w, k, mw, ew = _scaled_speeds(speed, amplitude, frequency,
                                     "separation_acceleration_thesis")
    backward = w < m
    with np.errstate(over="ignore", under="ignore", invalid="ignore"):
        # omega sqrt(Vs^2 - V0^2) = mw sqrt((m - w)(m + w)) 2^(ew + k): (m - w)(m + w) lies
        # in [2^-53, 1) (w < m in [1/2, 1)), and the scale is applied once, at the end.
        root = np.sqrt((m - w) * (m + w))
        out = np.where(backward, -np.ldexp(mw * root, ew + k), np.nan)
    return _scalar(out)


def modulus_approximation_error(speed, amplitude, frequency):
    """Relative error [1] of taking the acceleration modulus ``A omega^2`` for the
    acceleration at separation, as 3.1.2 does "if alpha < 1/3":
    ``1/sqrt(1 - alpha^2) - 1`` (6.1 % at alpha = 1/3); NaN where ``alpha >= 1``.

    Evaluated as ``alpha^2/(s (1 + s))``, ``s = sqrt(1 - alpha^2)``, from ``V_s`` and ``V0``
    scaled by a common power of two (as :func:`separation_acceleration_thesis`): no
    cancellation at small ``alpha``, exactly 0 at ``V0 = 0``, and accurate (mpmath) wherever
    ``alpha`` is, even where ``V_s^2`` or ``V0^2`` under- or overflows.
    """
    import numpy as np

    m, w, _, _, _ = _scaled_speeds(speed, amplitude, frequency, "modulus_approximation_error")
    backward = w < m
    with np.errstate(under="ignore", divide="ignore", invalid="ignore"):
        s = np.sqrt((m - w) * (m + w)) / m
        u = (w / m) ** 2
        out = np.where(backward, u / (s * (1.0 + s)), np.nan)
    return _scalar(out)


def _scalar(arr):
    import numpy as np

    arr = np.asarray(arr)
    return float(arr) if arr.ndim == 0 else arr


@dataclass(frozen=True)
class PasteRoll:
    """The paste roll in front of the tip of any motion law over ``[t0, t1]`` (Figure 3.4).

    The paste starts at rest against the tip at ``t0``. Build with :meth:`analyse`.

    Attributes
    ----------
    law : MotionLaw
        The motion of the tip.
    t0, t1 : float [s]
        The interval analysed (as the breakpoints of ``law.pieces(t0, t1)`` give it).
    separation_times : numpy.ndarray [s]
        Instants at which the tip leaves the paste (crests that are new maxima; ``t0`` when
        the tip starts by moving backward).
    separation_levels : numpy.ndarray [m]
        The paste position at each separation.
    recontact_times : numpy.ndarray [s]
        Instants at which the tip reaches the paste again (one per separation, except
        possibly the last, whose re-contact may fall after ``t1``).
    separation_acceleration : numpy.ndarray [m/s2]
        The tip's acceleration at each separation instant, from the law itself.
    """

    law: MotionLaw
    t0: float
    t1: float
    separation_times: Any
    separation_levels: Any
    recontact_times: Any
    separation_acceleration: Any

    @classmethod
    def analyse(cls, law: MotionLaw, t0: float, t1: float) -> PasteRoll:
        """Find every separation and re-contact of ``law`` over ``[t0, t1]`` [s], exactly."""
        import numpy as np

        if not isinstance(law, MotionLaw):
            raise ParameterError(f"PasteRoll needs a MotionLaw, not {type(law).__name__}.")
        pieces = law.pieces(t0, t1)
        t0, t1 = float(pieces.breakpoints[0]), float(pieces.breakpoints[-1])
        b, v, d = pieces.breakpoints, pieces.displacements, pieces.directions
        if pieces.count == 0 or not np.any(d):
            empty = np.empty(0)
            return cls(law, t0, t1, empty, empty, empty, empty)
        # Crests: breakpoints ending a forward piece and starting a backward one; t0 also
        # separates when the tip starts by retreating.
        crest = np.zeros(b.size, dtype=bool)
        crest[1:-1] = (d[:-1] > 0) & (d[1:] < 0)
        crest[0] = d[0] < 0
        idx = np.flatnonzero(crest)
        levels = v[idx]
        # A crest separates only if it is a strict new maximum: the tip is then pushing the
        # paste; lower or equal crests never reach it (equal ones touch it).
        previous_max = np.maximum.accumulate(np.concatenate(([v[0]], levels)))[:-1]
        record = levels > previous_max
        if idx.size and idx[0] == 0:
            record[0] = True
        sep_idx = idx[record]
        sep_levels = v[sep_idx]
        # Re-contact after separation j: the forward crossing of its level inside the forward
        # piece that ends at the next separating crest (the piece starting at the trough just
        # before it), or inside the last piece if the tip passes the level before t1.
        starts = sep_idx[1:] - 1  # forward piece [b[k], b[k+1]] ending at the next crest
        lo = list(b[starts])
        hi = list(b[starts + 1])
        lv = list(sep_levels[:-1])
        last = sep_idx[-1] if sep_idx.size else None
        if last is not None and v[-1] > sep_levels[-1] and d[-1] > 0 and b.size - 2 >= last:
            lo.append(b[-2])
            hi.append(b[-1])
            lv.append(sep_levels[-1])
        elif last is not None and v[-1] == sep_levels[-1] and d[-1] > 0 and \
                pieces.tie_sides[-1] > 0 and last != b.size - 1:
            lo.append(b[-1])  # reaches the paste exactly at t1: a crossing at t1
            hi.append(b[-1])
            lv.append(sep_levels[-1])
        lo, hi, lv = (np.asarray(a, dtype=float) for a in (lo, hi, lv))
        if lo.size:
            hlo = np.asarray(law.displacement(lo)) - lv
            hhi = np.asarray(law.displacement(hi)) - lv
            # A drop lost to rounding (the trough evaluates at or above the crest): the tip
            # never really left, and re-contacts at the trough.
            recon = np.where(hlo >= 0.0, lo,
                             law._locate(lv, lo, hi, np.minimum(hlo, 0.0), hhi))
        else:
            recon = np.empty(0)
        sep_t = b[sep_idx]
        acc = np.asarray(law.acceleration(sep_t), dtype=float) if sep_t.size else np.empty(0)
        return cls(law, t0, t1, sep_t, sep_levels, recon, acc)

    # -- summaries ---------------------------------------------------------------------------
    @property
    def contact_intervals(self):
        """``(n, 2)`` array of the intervals [s] during which tip and paste touch."""
        import numpy as np

        starts = [self.t0] if not (self.separation_times.size and
                                   self.separation_times[0] == self.t0) else []
        starts = np.concatenate((starts, self.recontact_times))
        if self.separation_times.size and self.separation_times[0] == self.t0:
            ends = self.separation_times[1:]
        else:
            ends = self.separation_times
        ends = np.concatenate((ends, [self.t1])) if starts.size > ends.size else ends
        return np.column_stack((starts[: ends.size], ends)).reshape(-1, 2)

    @property
    def time_in_contact(self) -> float:
        """Total time [s] the tip spends pushing the paste over ``[t0, t1]``."""
        iv = self.contact_intervals
        return float((iv[:, 1] - iv[:, 0]).sum()) if iv.size else 0.0

    @property
    def contact_fraction(self) -> float:
        """Fraction [1] of ``[t0, t1]`` spent in contact (1 for a stroke of zero length)."""
        span = self.t1 - self.t0
        return self.time_in_contact / span if span > 0 else 1.0

    # -- the paste's motion ------------------------------------------------------------------
    def _times(self, t):
        import numpy as np

        arr = np.asarray(t, dtype=float)
        if not np.all(np.isfinite(arr)) or np.any(arr < self.t0) or np.any(arr > self.t1):
            raise ParameterError(f"PasteRoll: times must lie in the analysed stroke "
                                 f"[{self.t0:g}, {self.t1:g}] s.")
        return arr

    def in_contact(self, t):
        """Whether tip and paste touch at times ``t`` [s] (a boolean array)."""
        import numpy as np

        arr = self._times(t)
        iv = self.contact_intervals
        if iv.size == 0:
            return np.zeros(arr.shape, dtype=bool)
        k = np.searchsorted(iv[:, 0], arr, side="right") - 1
        inside = (k >= 0) & (arr <= iv[np.clip(k, 0, None), 1])
        return inside

    def displacement(self, t):
        """Paste displacement ``P(t)`` [m]: the running maximum of the tip displacement."""
        import numpy as np

        arr = self._times(t)
        level0 = float(self.law.displacement(self.t0))
        levels = np.concatenate(([level0], self.separation_levels))
        k = np.searchsorted(self.separation_times, arr, side="right")
        held = levels[k]
        out = np.maximum(held, np.asarray(self.law.displacement(arr), dtype=float))
        out = np.where(self.in_contact(arr), out, held)
        return float(out) if np.ndim(out) == 0 else out

    def velocity(self, t):
        """Paste velocity [m/s]: the tip's while they touch and it advances, else zero."""
        import numpy as np

        arr = self._times(t)
        vt = np.asarray(self.law.velocity(arr), dtype=float)
        out = np.where(self.in_contact(arr) & (vt > 0.0), vt, 0.0)
        return float(out) if np.ndim(out) == 0 else out
