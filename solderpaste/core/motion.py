"""The ``MotionLaw`` interface: the squeegee tip's displacement against time, its turning
points, and the exact instants at which it passes a position.

A motion law implements four small kernels on plain float arrays — :meth:`_displacement`,
:meth:`_velocity`, :meth:`_acceleration` and :meth:`_turning_points` (the instants where the
velocity changes sign) — and gets everything else from this base class (template method):
validation, xarray wrapping, the cutting of a stroke into monotone pieces, the level
crossings of any position found by guaranteed bracketing, crossing counts for many positions
at once, and the vectorised root finder the printing-stroke analysis uses. A kernel's NaN at
a finite time is refused as the law's defect (:class:`~solderpaste.core.errors.PluginError`);
a value beyond the floats as the time's (:class:`~solderpaste.core.errors.ParameterError`).

Why turning points are enough: between two consecutive turning points the displacement is
monotone, so a piece holds at most one crossing of any level, and whether it holds one is
decided by the displacement at the piece's two ends alone. No grid is sampled anywhere.

Crossing convention
-------------------
A *crossing* of position ``x`` is an instant at which ``S(t) - x`` changes sign: the tip passes
``x``, forward (+1) or backward (-1). Consequently

* a **tangential touch** — the tip reaches ``x`` exactly at a turning point and goes back, so
  ``S - x`` keeps its sign — is *not* a crossing;
* a **stop without reversal** exactly on ``x`` (the sinusoidal law with ``V0 = A omega``,
  thesis Figure 3.3, curve 2: the velocity touches zero but keeps its sign) *is* one crossing;
* a crossing exactly at a breakpoint is reported once;
* the analysis interval ``[t0, t1]`` is closed: a crossing exactly at ``t0`` or ``t1`` (the law
  being defined on the whole time axis) is reported, so two adjacent intervals both report a
  crossing at their shared end.

Every breakpoint carries a *tie side*, the side (+1 past, -1 short of) that a position exactly
equal to the displacement there is taken to be on — chosen so that the rules above hold — and a
crossing is a change of side between the two ends of a piece. Hence, for every law and every
position, crossing directions alternate, and forward minus backward crossings equals the net
passage ``(side(t1) - side(t0))/2``, exactly and in floating point.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from typing import Any, ClassVar

from solderpaste.core.errors import ParameterError, PluginError
from solderpaste.core.model import Model
from solderpaste.core.parameters import broadcast_together, real_array

__all__ = ["MonotonePieces", "MotionLaw"]

#: Iteration cap of the bracketed Newton-bisection solver; bisection alone needs about 60
#: halvings from a piece's width to the tolerance, so this is never reached in practice.
_MAX_ITERATIONS = 200


def _is_xarray(x: Any) -> bool:
    xr = sys.modules.get("xarray")
    return xr is not None and isinstance(x, (xr.DataArray, xr.Variable))


@dataclass(frozen=True)
class MonotonePieces:
    """A stroke ``[t0, t1]`` cut at the turning points into pieces of monotone displacement.

    Attributes
    ----------
    breakpoints : numpy.ndarray [s]
        ``t0``, the turning points strictly inside ``(t0, t1)``, ``t1`` (``m + 1`` values).
    displacements : numpy.ndarray [m]
        The displacement at each breakpoint, from the law's own :meth:`MotionLaw.displacement`.
    directions : numpy.ndarray of int8
        Direction of each of the ``m`` pieces: +1 forward, -1 backward, 0 at rest.
    tie_sides : numpy.ndarray of int8
        For each breakpoint, the side (+1 past, -1 short of) on which a position exactly equal
        to the displacement there is counted: at a crest -1 and at a trough +1 (so a touch is
        no crossing), at ``t0`` the side the tip comes from, at ``t1`` the side it goes to.
    """

    breakpoints: Any
    displacements: Any
    directions: Any
    tie_sides: Any

    @property
    def count(self) -> int:
        """Number of monotone pieces."""
        return int(self.directions.size)

    def sides(self, position: float):
        """The tip's side of ``position`` [m] at each breakpoint: +1 past it, -1 short of it."""
        import numpy as np

        diff = self.displacements - position
        side = np.sign(diff).astype(np.int8)
        return np.where(side == 0, self.tie_sides, side).astype(np.int8)


class MotionLaw(Model):
    """Displacement ``S(t)`` [m] of the squeegee tip along the stroke against time ``t`` [s].

    A subclass implements the kernels :meth:`_displacement`, :meth:`_velocity`,
    :meth:`_acceleration` (float arrays in, float arrays out) and :meth:`_turning_points`;
    optionally :meth:`_inverse` (an analytic inverse on a monotone piece),
    :meth:`minimum_velocity` and :meth:`passage_bound`. The public methods validate, broadcast
    and wrap xarray inputs, and need nothing else.

    Examples
    --------
    >>> import solderpaste
    >>> law = solderpaste.load("motion", "sinusoidal", speed="20 mm/s", amplitude="0.15 mm",
    ...                        frequency="100 Hz")
    >>> times, directions = law.crossings(0.3e-3, 0.0, 0.03)
    >>> directions.tolist()
    [1, -1, 1]
    """

    kind: ClassVar[str] = "motion"

    # -- kernels a law implements ------------------------------------------------------------
    def _displacement(self, t):
        """``S(t)`` [m] on a float array of times [s]."""
        raise NotImplementedError(self._missing_kernel(
            "_displacement(self, t)", "return the displacement S [m] of the tip as a float array "
            "of t's shape, for times t [s] given as a float array"))

    def _velocity(self, t):
        """``dS/dt`` [m/s] on a float array of times [s]."""
        raise NotImplementedError(self._missing_kernel(
            "_velocity(self, t)", "return the velocity dS/dt [m/s] as a float array of t's "
            "shape, for times t [s] given as a float array"))

    def _acceleration(self, t):
        """``d2S/dt2`` [m/s2] on a float array of times [s]."""
        raise NotImplementedError(self._missing_kernel(
            "_acceleration(self, t)", "return the acceleration d2S/dt2 [m/s2] as a float array "
            "of t's shape, for times t [s] given as a float array"))

    def _turning_points(self, t0: float, t1: float):
        """Sorted times in the closed interval ``[t0, t1]`` at which the velocity changes sign.

        Between two consecutive ones (and the interval's ends) the displacement must be
        monotone. A zero of the velocity without a change of sign (a stop) is not a turning
        point. ``t0 <= t1`` are finite floats; return a 1-D float array (possibly empty).
        """
        raise NotImplementedError(self._missing_kernel(
            "_turning_points(self, t0, t1)", "return the sorted times [s] in [t0, t1] at which "
            "the velocity changes sign, as a 1-D float array (empty if there are none)"))



    # -- hooks with safe defaults ------------------------------------------------------------
    def _inverse(self, level, lo, hi):
        """Times in ``[lo, hi]`` at which ``S = level`` on monotone brackets, or ``None``.

        Override with an analytic inverse where the law has one; the default ``None`` makes
        the base class use its bracketed Newton-bisection solver.
        """
        return None

    def minimum_velocity(self) -> float | None:
        """The least velocity [m/s] the tip ever has (the thesis' ``V_min``), if known.

        Its sign gives the regime of Figures 3.2, 3.3: always forward (> 0), an instantaneous
        stop (= 0) or a backward motion in each cycle (< 0). ``None`` when the law cannot say.
        """
        return None

    def passage_bound(self, position: float) -> float | None:
        """A time [s] after which the tip stays past ``position`` [m] for good, or ``None``.

        Used to end a stroke once an aperture has been passed; ``None`` when the law never
        passes the position for good or cannot say.
        """
        return None

    # -- public API (template methods) -------------------------------------------------------
    def displacement(self, t):
        """Displacement ``S`` [m] of the tip at times ``t`` [s] (float, array or DataArray).

        Parameters
        ----------
        t : float, array_like or xarray.DataArray [s]
            Times, each finite.

        Returns
        -------
        float, numpy.ndarray or xarray.DataArray [m]
        """
        return self._apply(self._displacement, t, "displacement", "m",
                           "squeegee tip displacement")

    def velocity(self, t):
        """Velocity ``dS/dt`` [m/s] of the tip at times ``t`` [s].

        Parameters
        ----------
        t : float, array_like or xarray.DataArray [s]
            Times, each finite.

        Returns
        -------
        float, numpy.ndarray or xarray.DataArray [m/s]
        """
        return self._apply(self._velocity, t, "velocity", "m/s", "squeegee tip velocity")

    def acceleration(self, t):
        """Acceleration ``d2S/dt2`` [m/s2] of the tip at times ``t`` [s].

        Parameters
        ----------
        t : float, array_like or xarray.DataArray [s]
            Times, each finite.

        Returns
        -------
        float, numpy.ndarray or xarray.DataArray [m/s2]
        """
        return self._apply(self._acceleration, t, "acceleration", "m/s2",
                           "squeegee tip acceleration")

    def turning_points(self, t0: float, t1: float):
        """Sorted times [s] in ``[t0, t1]`` at which the velocity changes sign.

        The crests (forward to backward) and troughs (backward to forward) of the
        displacement, alternating.
        """
        t0, t1 = self._interval(t0, t1, "turning_points")
        return self._checked_turning_points(t0, t1)

    def pieces(self, t0: float, t1: float) -> MonotonePieces:
        """Cut ``[t0, t1]`` [s] into pieces on which the displacement is monotone."""
        t0, t1 = self._interval(t0, t1, "pieces")
        return self._pieces(t0, t1)

    def crossings(self, position: float, t0: float, t1: float):
        """Every instant in ``[t0, t1]`` [s] at which the tip passes ``position`` [m].

        Found exactly: the monotone piece holding each crossing is known from the
        displacement at the turning points, and the instant is found inside it by an analytic
        inverse or a bracketed Newton-bisection iteration to a few units in the last place.
        See the module documentation for the convention on touches, stops and ends.

        Parameters
        ----------
        position : float [m]
            The position along the stroke (e.g. a point inside an aperture).
        t0, t1 : float [s]
            The analysed interval, ``t0 <= t1``.

        Returns
        -------
        times : numpy.ndarray of float [s]
            Sorted crossing instants.
        directions : numpy.ndarray of int8
            +1 where the tip passes forward, -1 where it passes backward; they alternate.
        """
        import numpy as np

        t0, t1 = self._interval(t0, t1, "crossings")
        x = self._position(position, "crossings")
        pieces = self._pieces(t0, t1)
        if pieces.count == 0:
            return np.empty(0), np.empty(0, dtype=np.int8)
        side = pieces.sides(x)
        where = np.flatnonzero(side[1:] != side[:-1])
        directions = ((side[where + 1] - side[where]) // 2).astype(np.int8)
        b, v = pieces.breakpoints, pieces.displacements
        times = self._locate(np.full(where.size, x), b[where], b[where + 1],
                             v[where] - x, v[where + 1] - x)
        return times, directions

    def crossing_counts(self, positions, t0: float, t1: float):
        """Forward and backward crossing counts of many positions over ``[t0, t1]`` [s].

        The same crossings as :meth:`crossings`, counted without locating them: each
        monotone piece adds one to every position between its end displacements (ends open or
        closed by their tie sides), through a difference array over the sorted positions —
        ``O((pieces + positions) log positions)``, so ten thousand positions over a stroke of
        a hundred thousand vibration cycles take milliseconds.

        Parameters
        ----------
        positions : array_like [m]
            Positions along the stroke, any shape.
        t0, t1 : float [s]

        Returns
        -------
        forward, backward : numpy.ndarray of int64
            Counts with the shape of ``positions``.
        """
        import numpy as np

        t0, t1 = self._interval(t0, t1, "crossing_counts")
        owner = f"crossing_counts of {self._owner()}"
        xs = real_array(positions, "positions", owner, "m")
        if not np.all(np.isfinite(xs)):
            raise ParameterError(f"{owner}: positions = {float(xs[~np.isfinite(xs)].flat[0])!r} "
                                 "is not allowed; every position must be a finite number [m].")
        shape = xs.shape
        flat = xs.ravel()
        order = np.argsort(flat, kind="stable")
        sorted_x = flat[order]
        n = sorted_x.size
        pieces = self._pieces(t0, t1)
        forward = np.zeros(n, dtype=np.int64)
        backward = np.zeros(n, dtype=np.int64)
        if pieces.count and n:
            v, tau = pieces.displacements, pieces.tie_sides
            va, vb, ta, tb = v[:-1], v[1:], tau[:-1], tau[1:]

            def index(values, inclusive_left):
                # First sorted position >= value (inclusive) or > value (exclusive).
                left = np.searchsorted(sorted_x, values, side="left")
                right = np.searchsorted(sorted_x, values, side="right")
                return np.where(inclusive_left, left, right)

            def end_index(values, inclusive_right):
                left = np.searchsorted(sorted_x, values, side="left")
                right = np.searchsorted(sorted_x, values, side="right")
                return np.where(inclusive_right, right, left)

            # Forward: short of x at the start, past it at the end.
            lo = index(va, ta == -1)
            hi = end_index(vb, tb == 1)
            forward = _interval_counts(lo, hi, n)
            # Backward: past x at the start, short of it at the end.
            lo = index(vb, tb == -1)
            hi = end_index(va, ta == 1)
            backward = _interval_counts(lo, hi, n)
        out_f = np.empty(n, dtype=np.int64)
        out_b = np.empty(n, dtype=np.int64)
        out_f[order], out_b[order] = forward, backward
        return out_f.reshape(shape), out_b.reshape(shape)

    def time_at(self, level, lo, hi):
        """The instant in ``[lo, hi]`` [s] at which the displacement equals ``level`` [m].

        Vectorised over arrays of brackets. Each bracket must lie inside one monotone piece
        and hold the level (``S(lo) - level`` and ``S(hi) - level`` of opposite signs, or one
        of them zero); otherwise :class:`ParameterError`.
        """
        import numpy as np

        owner = f"time_at of {self._owner()}"
        level, lo, hi = broadcast_together(
            {"level": real_array(level, "level", owner, "m"),
             "lo": real_array(lo, "lo", owner, "s"), "hi": real_array(hi, "hi", owner, "s")},
            owner)
        scalar, shape = level.ndim == 0, level.shape
        level, lo, hi = (np.atleast_1d(a).ravel() for a in (level, lo, hi))
        for name, arr in (("level", level), ("lo", lo), ("hi", hi)):
            if not np.all(np.isfinite(arr)):
                raise ParameterError(f"{owner}: {name} = {float(arr[~np.isfinite(arr)][0])!r} "
                                     "is not allowed; levels [m] and brackets lo, hi [s] must "
                                     "be finite.")
        if np.any(lo > hi):
            raise ParameterError(f"{owner}: every bracket needs lo <= hi.")
        with np.errstate(over="ignore"):
            hlo = self._finite(self._displacement, lo, "time_at displacement") - level
            hhi = self._finite(self._displacement, hi, "time_at displacement") - level
        if np.any(np.sign(hlo) * np.sign(hhi) > 0):
            raise ParameterError(f"time_at of {self._owner()}: a bracket does not hold its level "
                                 "(the displacement minus the level has one sign at both ends).")
        out = self._locate(level, lo, hi, hlo, hhi)
        return float(out[0]) if scalar else out.reshape(shape)

    # -- machinery ---------------------------------------------------------------------------
    def _apply(self, kernel, t, what: str, units: str, long_name: str):
        if _is_xarray(t):
            import xarray as xr

            out = xr.apply_ufunc(lambda a: self._evaluate(kernel, a, what), t, keep_attrs=False)
            out.name = what
            out.attrs.update({"units": units, "long_name": long_name})
            return out
        return self._evaluate(kernel, t, what)

    def _evaluate(self, kernel, t, what: str):
        import numpy as np

        arr = real_array(t, "t", f"{what} of {self._owner()}", "s")
        if not np.all(np.isfinite(arr)):
            bad = float(arr[~np.isfinite(arr)].flat[0]) if arr.ndim else float(arr)
            raise ParameterError(f"{what} of {self._owner()}: t = {bad!r} is not allowed; every "
                                 "time must be a finite number of seconds.")
        out = self._finite(kernel, arr, what)
        return float(out) if arr.ndim == 0 else out

    def _finite(self, kernel, t, what: str):
        """``kernel(t)`` broadcast to ``t``'s shape, or :class:`ParameterError` where a finite
        time gives a value beyond the floats (``S = V0 t`` at 1e308 s and 2 m/s): refused,
        not a silent inf.

        A NaN is an overflow too where the kernel overflows on the way to it (``inf - inf``);
        otherwise the kernel gave no number at a time it was given, and that is the law's
        defect (:class:`PluginError`), not the user's time."""
        import numpy as np

        with np.errstate(over="ignore", invalid="ignore"):
            out = np.asarray(kernel(t), dtype=float)
        out = np.broadcast_to(out, np.shape(t)) if out.shape != np.shape(t) else out
        if not np.all(np.isfinite(out)):
            times = np.broadcast_to(t, out.shape)
            nan = np.isnan(out)
            if nan.any() and not self._overflows(kernel, times[nan]):
                name = getattr(kernel, "__name__", repr(kernel))
                raise PluginError(
                    f"{what} of {self._kernel_owner()}: its kernel {name} returned NaN at "
                    f"t = {float(times[nan].flat[0])!r} s ({int(nan.sum())} of {nan.size} "
                    "values), a finite time at which it overflows nowhere. A motion law's "
                    "kernels must give a number at every finite time; this is a defect of the "
                    "law: fix the kernel (or tell its authors).")
            bad = float(times[~np.isfinite(out)].flat[0])
            raise ParameterError(f"{what} of {self._owner()}: t = {bad!r} s is not allowed; the "
                                 f"{what.split()[-1]} overflows there (it is beyond the largest "
                                 "float). Shift the time origin closer to the stroke.")
        return out

    @staticmethod
    def _overflows(kernel, t) -> bool:
        """Whether ``kernel(t)`` overflows a float on the way (numpy's overflow flag, or
        Python's OverflowError): a NaN it then gives (``inf - inf``, ``sin(inf)``) comes from
        the times, not from a defect. An overflow the kernel hides under its own
        ``np.errstate(over="ignore")`` is not seen."""
        import numpy as np

        try:
            with np.errstate(over="raise", invalid="ignore", divide="ignore", under="ignore"):
                kernel(np.array(t, dtype=float))
        except (FloatingPointError, OverflowError):
            return True
        return False

    def _interval(self, t0: Any, t1: Any, what: str) -> tuple[float, float]:
        import math

        a, b = (self._scalar(v, name, what, "s") for v, name in ((t0, "t0"), (t1, "t1")))
        if not (math.isfinite(a) and math.isfinite(b)) or a > b:
            raise ParameterError(f"{what} of {self._owner()}: the interval [t0, t1] = [{t0!r}, "
                                 f"{t1!r}] is not allowed; it needs finite t0 <= t1 [s].")
        return a, b

    def _scalar(self, value: Any, name: str, what: str, units: str) -> float:
        arr = real_array(value, name, f"{what} of {self._owner()}", units)
        if arr.ndim:
            raise ParameterError(f"{what} of {self._owner()}: {name} = {value!r} is not allowed; "
                                 f"it must be a single number [{units}], not an array of shape "
                                 f"{arr.shape}.")
        return float(arr)

    def _position(self, position: Any, what: str) -> float:
        import math

        x = self._scalar(position, "position", what, "m")
        if not math.isfinite(x):
            raise ParameterError(f"{what} of {self._owner()}: position = {position!r} is not "
                                 "allowed; it must be a finite number of metres.")
        return x

    def _checked_turning_points(self, t0: float, t1: float):
        import numpy as np

        tp = np.asarray(self._turning_points(t0, t1), dtype=float).ravel()
        tp = tp[(tp >= t0) & (tp <= t1)]
        if tp.size > 1:
            if not np.all(np.isfinite(tp)):
                raise PluginError(f"{self._owner()}: _turning_points returned non-finite times.")
            tp = np.sort(tp)
            if np.any(np.diff(tp) == 0.0):
                raise PluginError(f"{self._owner()}: _turning_points returned a time twice; a "
                                  "turning point is a single change of sign of the velocity.")
        return tp

    def _pieces(self, t0: float, t1: float) -> MonotonePieces:
        import numpy as np

        if t0 == t1:
            empty8 = np.empty(0, dtype=np.int8)
            t = np.array([t0])
            return MonotonePieces(t, self._finite(self._displacement, t, "pieces displacement"),
                                  empty8, np.ones(1, dtype=np.int8))
        tp = self._checked_turning_points(t0, t1)
        start_turns = bool(tp.size and tp[0] == t0)
        end_turns = bool(tp.size and tp[-1] == t1)
        inner = tp[(tp > t0) & (tp < t1)]
        b = np.concatenate(([t0], inner, [t1]))
        v = self._finite(self._displacement, b, "pieces displacement")
        m = b.size - 1
        # The direction of the piece with the largest displacement change is the best
        # resolved; the others follow by alternation (each turning point is one change of
        # sign), which stays right even for pieces too short to resolve in floating point.
        dv = np.diff(v)
        ref = int(np.argmax(np.abs(dv)))
        d_ref = int(np.sign(dv[ref]))
        parity = np.where((np.arange(m) - ref) % 2 == 0, 1, -1)
        d = (d_ref * parity).astype(np.int8)
        tau = np.ones(m + 1, dtype=np.int8)
        if d_ref != 0:
            tau[1:-1] = -d[:-1]  # crest after a forward piece: -1; trough: +1
            tau[0] = d[0] if start_turns else -d[0]
            tau[-1] = -d[-1] if end_turns else d[-1]
        return MonotonePieces(b, v, d, tau)

    def _locate(self, level, lo, hi, hlo, hhi):
        """Roots on brackets known to hold them; the analytic inverse where the law has one."""
        import numpy as np

        out = np.full(level.shape, np.nan)
        at_lo = hlo == 0.0
        at_hi = (hhi == 0.0) & ~at_lo
        out[at_lo], out[at_hi] = lo[at_lo], hi[at_hi]
        todo = ~(at_lo | at_hi)
        if np.any(todo):
            inverse = self._inverse(level[todo], lo[todo], hi[todo])
            if inverse is not None:
                out[todo] = np.clip(np.asarray(inverse, dtype=float), lo[todo], hi[todo])
            else:
                out[todo] = self._bracketed_newton(level[todo], lo[todo], hi[todo],
                                                   hlo[todo], hhi[todo])
        return out

    def _bracketed_newton(self, level, lo, hi, hlo, hhi):
        """Vectorised safeguarded Newton iteration (``rtsafe``): a Newton step is taken when it
        stays inside the bracket and shrinks faster than half the step before last, a
        bisection otherwise, and the bracket shrinks around the root at every step. Stops when
        ``S - level`` is exactly zero, the step falls below a few units in the last place, or
        no float is left strictly inside the bracket."""
        import numpy as np

        lo, hi = lo.copy(), hi.copy()
        up = hlo < 0.0  # S - level rises from lo to hi
        with np.errstate(divide="ignore", invalid="ignore"):
            t = lo - hlo * (hi - lo) / (hhi - hlo)  # regula falsi start
        t = np.where((t > lo) & (t < hi), t, 0.5 * (lo + hi))
        root = np.full(level.shape, np.nan)
        idx = np.arange(level.size)
        tol = 4.0 * np.finfo(float).eps * np.maximum(np.maximum(np.abs(lo), np.abs(hi)), hi - lo)
        step = hi - lo
        step_before = step.copy()
        for _ in range(_MAX_ITERATIONS):
            h = np.asarray(self._displacement(t), dtype=float) - level
            exact = h == 0.0
            on_lo_side = (h < 0.0) == up
            lo = np.where(on_lo_side & ~exact, t, lo)
            hi = np.where(~on_lo_side & ~exact, t, hi)
            done = exact | (np.abs(step) <= tol) | (hi - lo <= tol)
            if np.any(done):
                root[idx[done]] = t[done]
                keep = ~done
                idx, t, h, lo, hi, level, up, tol, step, step_before = (
                    a[keep] for a in (idx, t, h, lo, hi, level, up, tol, step, step_before))
                if idx.size == 0:
                    break
            v = np.asarray(self._velocity(t), dtype=float)
            with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
                newton = h / v
                candidate = t - newton
                slow = np.abs(2.0 * h) > np.abs(step_before * v)
            converged = np.isfinite(newton) & (np.abs(newton) <= tol)  # below an ulp or so
            if np.any(converged):
                root[idx[converged]] = t[converged]
                keep = ~converged
                idx, t, h, v, newton, candidate, slow, lo, hi, level, up, tol, step, \
                    step_before = (a[keep] for a in (idx, t, h, v, newton, candidate, slow, lo,
                                                     hi, level, up, tol, step, step_before))
                if idx.size == 0:
                    break
            bisect = ~(np.isfinite(candidate) & (candidate > lo) & (candidate < hi)) | slow
            step_before = step
            step = np.where(bisect, 0.5 * (hi - lo), newton)
            new = np.where(bisect, 0.5 * (lo + hi), candidate)
            stalled = (new <= lo) | (new >= hi)  # adjacent floats: nothing left to split
            if np.any(stalled):
                root[idx[stalled]] = t[stalled]
                keep = ~stalled
                idx, new, lo, hi, level, up, tol, step, step_before = (
                    a[keep] for a in (idx, new, lo, hi, level, up, tol, step, step_before))
                if idx.size == 0:
                    break
            t = new
        if idx.size:
            root[idx] = t
        return root


def _interval_counts(lo, hi, n: int):
    """How many of the index ranges ``[lo_i, hi_i)`` cover each of ``0 .. n-1``."""
    import numpy as np

    valid = hi > lo
    starts = np.bincount(lo[valid], minlength=n + 1)
    ends = np.bincount(hi[valid], minlength=n + 1)
    return np.cumsum(starts - ends)[:n].astype(np.int64)
