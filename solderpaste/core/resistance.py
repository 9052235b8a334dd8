"""The ``PairResistance`` interface: the hydrodynamic resistance of two spheres near each other.

Two rigid spheres of radii ``a1`` and ``a2`` with surfaces ``delta`` apart, in a liquid of
viscosity ``mu``. Sphere 1 moves at speed ``U`` and sphere 2 is held still. The force on
sphere 1 is written, in the normalisation of Jeffrey & Onishi (1984), as

.. math::

    F_\\parallel = 6\\pi\\mu a_1 U X^A_{11}(\\xi, \\lambda), \\qquad
    F_\\perp = 6\\pi\\mu a_1 U Y^A_{11}(\\xi, \\lambda), \\qquad
    \\xi = \\frac{2\\delta}{a_1 + a_2}, \\quad \\lambda = \\frac{a_2}{a_1},

for motion along the line of centres (squeeze, :meth:`PairResistance.squeeze`) and across it
(shear, :meth:`PairResistance.shear`). An isolated sphere has ``X = Y = 1`` (Stokes' drag); as
the gap closes ``X ~ 1/xi`` and ``Y ~ ln(1/xi)``.

A plane wall is a sphere 2 of infinite radius: pass ``lam = inf`` (or ``radius_2 = inf`` to the
dimensional helpers). Because ``xi`` vanishes in that limit, for ``lam = inf`` the gap argument
is ``delta/a1``, the limit of ``xi (1 + lam)/2``; :func:`scaled_gap` does this for you.

The public methods validate and broadcast their inputs (numpy arrays, or xarray objects by
dimension name), apply the error policies and wrap xarray results; a model implements only the
small kernels :meth:`PairResistance._squeeze` and :meth:`PairResistance._shear`, which receive
float arrays already inside the model's domain.

Domain and policies
-------------------
- ``xi > 0`` always (``xi = inf`` is an isolated pair); a non-positive, NaN gap, or a size
  ratio outside the model's declared range is a :class:`~solderpaste.core.errors.ParameterError`
  (or NaN with ``errors="nan"``).
- A stated floor ``min_gap``: a positive ``xi`` below it is refused (``below_min_gap =
  "raise"``) or evaluated at the floor (``"clamp"``, a regularisation standing in for surface
  roughness; a gap that small is a contact, not a lubrication film).
- An asymptote declares the largest gap it is meant for (``max_gap``, in the measure the
  model names in :attr:`PairResistance.gap_measure`); beyond it the model warns
  (:class:`LubricationRangeWarning`, the default), raises, or returns NaN
  (``beyond_max_gap``). Wherever it is evaluated, a truncated expansion that is no longer
  positive there (``ln(1/epsilon)`` past ``epsilon = 1``) is no resistance: refused with a
  :class:`~solderpaste.core.errors.ParameterError` naming ``xi``, or NaN with
  ``errors="nan"``, never returned as a number.
- A series evaluation checks its own convergence and reports an error estimate
  (:meth:`PairResistance.error_estimate`); one that misses its tolerance warns
  (:class:`SeriesConvergenceWarning`) or raises, per its model's parameters.

References
----------
D. J. Jeffrey and Y. Onishi, "Calculation of the resistance and mobility functions for two
unequal rigid spheres in low-Reynolds-number flow", J. Fluid Mech. 139, 261-290 (1984).
"""

from __future__ import annotations

import math
import sys
import warnings
from typing import Any, ClassVar

from solderpaste.core.errors import ParameterError
from solderpaste.core.model import Model
from solderpaste.core.parameters import Parameter, broadcast_together, real_array

__all__ = [
    "BELOW_MIN_GAP", "BEYOND_MAX_GAP", "LubricationRangeWarning", "MIN_GAP", "PairResistance",
    "SeriesConvergenceWarning", "checked_quantity", "max_gap_parameter", "scaled_gap",
]

_ERRORS = ("raise", "nan")
_WHICH = ("squeeze", "shear")


class LubricationRangeWarning(UserWarning):
    """An asymptote was evaluated beyond the largest gap it declares itself fit for."""


class SeriesConvergenceWarning(UserWarning):
    """A series did not reach its stated tolerance with the terms it was given."""


#: The stated gap floor every resistance model has (a scaled gap ``xi``).
MIN_GAP = Parameter(
    "min_gap", 1e-6, "1", "smallest scaled gap xi = 2 delta/(a1 + a2) evaluated; below it the "
    "surfaces touch for any real particle (1e-6 of a 25 um radius is 25 pm)",
    low=1e-300, high=1e-2, low_inclusive=True)
#: What to do with a positive gap below ``min_gap``.
BELOW_MIN_GAP = Parameter(
    "below_min_gap", "raise", "", "gaps below min_gap: 'raise' refuses them, 'clamp' evaluates "
    "them at min_gap (a roughness regularisation)", kind="str", choices=("raise", "clamp"))
#: What an asymptote does beyond its declared largest gap.
BEYOND_MAX_GAP = Parameter(
    "beyond_max_gap", "warn", "", "gaps beyond max_gap: 'warn' evaluates the formula and warns "
    "(a value that is no positive resistance is still refused, or NaN with errors='nan'), "
    "'raise' refuses, 'nan' returns NaN", kind="str", choices=("warn", "raise", "nan"))


def max_gap_parameter(default: float, measure: str, high: float = 1e3) -> Parameter:
    """The ``max_gap`` parameter of an asymptote, bounding the gap measured as ``measure``
    (at most ``high``: where the formula is known to stop being a resistance)."""
    return Parameter("max_gap", default, "1", f"largest gap the asymptote is meant for, as "
                     f"{measure}", low=0.0, high=high, low_inclusive=False)


def _is_xarray(x: Any) -> bool:
    xr = sys.modules.get("xarray")
    return xr is not None and isinstance(x, (xr.DataArray, xr.Dataset, xr.Variable))


def checked_quantity(value: Any, name: str, owner: str, units: str, *, allow_inf: bool = False,
                     positive: bool = True):
    """``value`` as a float array, or :class:`ParameterError` naming the first bad entry.

    ``positive``: every entry must be ``> 0`` (else merely finite); ``allow_inf``: ``+inf``
    is allowed too (a wall's radius).
    """
    import numpy as np

    arr = real_array(value, name, owner, units)
    ok = np.isfinite(arr) | (allow_inf & (arr == np.inf))
    if positive:
        ok &= arr > 0
    if not ok.all():
        bad = arr[~ok].flat[0] if arr.ndim else float(arr)
        what = "positive" if positive else "finite"
        if np.isinf(bad) and positive:
            what = "positive and finite"  # +inf is positive; what it is not is finite
        extra = " (inf for a plane wall)" if allow_inf else ""
        raise ParameterError(
            f"{owner}: {name} = {bad!r} [{units}] is not allowed ({int((~ok).sum())} of "
            f"{arr.size} values); it must be {what}{extra}.")
    return arr


def scaled_gap(radius_1, radius_2, gap):
    """The scaled gap ``xi`` [1] and size ratio ``lam`` [1] of a pair, as the resistance
    functions take them.

    ``xi = 2 gap/(radius_1 + radius_2)`` and ``lam = radius_2/radius_1``; for a plane wall
    (``radius_2 = inf``) ``lam = inf`` and ``xi = gap/radius_1``, the limit of
    ``xi (1 + lam)/2``.

    Parameters
    ----------
    radius_1, radius_2 : float or array_like [m]
        Radii of sphere 1 (the one the force acts on) and sphere 2 (``inf``: a wall).
    gap : float or array_like [m]
        Distance between the two surfaces.

    Returns
    -------
    xi, lam : numpy.ndarray [1]

    Examples
    --------
    >>> xi, lam = scaled_gap(10e-6, 30e-6, 1e-6)
    >>> round(xi, 12), lam
    (0.05, 3.0)
    >>> xi, lam = scaled_gap(10e-6, float("inf"), 1e-6)
    >>> round(xi, 12), lam
    (0.1, inf)
    """
    import numpy as np

    a1 = checked_quantity(radius_1, "radius_1", "scaled_gap", "m")
    a2 = checked_quantity(radius_2, "radius_2", "scaled_gap", "m", allow_inf=True)
    d = checked_quantity(gap, "gap", "scaled_gap", "m")
    a1, a2, d = np.broadcast_arrays(a1, a2, d)
    wall = np.isinf(a2)
    with np.errstate(invalid="ignore"):
        lam = a2 / a1
        xi = np.where(wall, d / a1, 2.0 * d / (a1 + np.where(wall, 0.0, a2)))
    if xi.ndim == 0:
        return float(xi), float(lam)
    return xi, lam


class PairResistance(Model):
    """Resistance functions ``X11A`` (squeeze) and ``Y11A`` (shear) of a pair of spheres.

    Parameters
    ----------
    min_gap : float [1]
        Smallest scaled gap ``xi = 2 delta/(a1 + a2)`` evaluated (default 1e-6); below it the
        surfaces touch for any real particle.
    below_min_gap : {"raise", "clamp"}
        Gaps below ``min_gap``: ``"raise"`` (the default) refuses them, ``"clamp"`` evaluates
        them at ``min_gap`` (a roughness regularisation).

    Attributes
    ----------
    min_size_ratio, max_size_ratio : float [1]
        The declared range of ``lam = a2/a1``: ``min_size_ratio < lam <= max_size_ratio``.
        ``inf`` in the range means a plane wall is allowed.
    wall_only : bool
        Whether the model is a sphere-wall model (``lam = inf`` only).
    gap_measure : str
        For an asymptote, what its ``max_gap`` bounds (e.g. ``"xi"`` or
        ``"delta/r_e (6.24)"``); empty for a model valid at every gap.
    """

    kind: ClassVar[str] = "resistance"
    min_size_ratio: ClassVar[float] = 0.0
    max_size_ratio: ClassVar[float] = math.inf
    wall_only: ClassVar[bool] = False
    gap_measure: ClassVar[str] = ""
    parameters: ClassVar[tuple[Parameter, ...]] = (MIN_GAP, BELOW_MIN_GAP)

    # -- kernels a model implements ----------------------------------------------------------
    def _squeeze(self, xi, lam):
        """``X11A`` on float arrays inside the domain (same shape)."""
        raise NotImplementedError(self._missing_kernel(
            "_squeeze(self, xi, lam)", "return the dimensionless resistance X11A [1] as a float "
            "array of the broadcast shape, for gaps xi [1] and size ratios lam [1] given as "
            "float arrays inside the model's domain"))

    def _shear(self, xi, lam):
        """``Y11A`` on float arrays inside the domain (same shape)."""
        raise NotImplementedError(self._missing_kernel(
            "_shear(self, xi, lam)", "return the dimensionless resistance Y11A [1] as a float "
            "array of the broadcast shape, for gaps xi [1] and size ratios lam [1] given as "
            "float arrays inside the model's domain"))

    # -- hooks with safe defaults ------------------------------------------------------------
    def _error(self, which: str, xi, lam):
        """Absolute error estimate of ``which`` at valid points, or None if the model has no
        accuracy knob (a closed form)."""
        return None

    def _gap_measure(self, xi, lam):
        """The gap in the measure ``max_gap`` bounds (default: ``xi`` itself)."""
        return xi

    def lubrication_limit(self, which: str = "squeeze") -> float | None:
        """The largest gap (in :attr:`gap_measure`) this model declares ``which`` fit for, or
        None where the model is valid at every gap."""
        return self._params.get("max_gap")

    # -- public API (template methods) -------------------------------------------------------
    def squeeze(self, xi, lam, *, errors: str = "raise"):
        """``X11A`` [1]: squeeze resistance along the line of centres.

        The force on sphere 1 moving at ``U`` towards sphere 2 held still is
        ``6 pi mu a1 U X11A``.

        Parameters
        ----------
        xi : float, array_like or xarray.DataArray [1]
            Scaled surface gap ``2 delta/(a1 + a2)`` (``delta/a1`` for ``lam = inf``).
        lam : float, array_like or xarray.DataArray [1]
            Size ratio ``a2/a1``; broadcast against ``xi`` (by dimension name for xarray).
        errors : {"raise", "nan"}
            Outside the domain: raise :class:`ParameterError`, or return NaN there.

        Returns
        -------
        float, numpy.ndarray or xarray.DataArray [1]
        """
        return self._apply("squeeze", xi, lam, errors)

    def shear(self, xi, lam, *, errors: str = "raise"):
        """``Y11A`` [1]: shear resistance across the line of centres.

        The force on sphere 1 moving at ``U`` perpendicular to the line of centres, sphere 2
        held still and neither rotating, is ``6 pi mu a1 U Y11A``. Parameters as for
        :meth:`squeeze`.
        """
        return self._apply("shear", xi, lam, errors)

    def error_estimate(self, xi, lam, *, which: str = "squeeze", errors: str = "raise"):
        """Absolute error estimate [1] of :meth:`squeeze` or :meth:`shear` at ``(xi, lam)``.

        NaN for a closed form, whose error against the exact function is not its own to know
        (the ``lubrication-accuracy`` study measures it).
        """
        self._check_which(which, "error_estimate")
        return self._apply(which, xi, lam, errors, estimate=True)

    def force_along(self, radius_1, radius_2, gap, velocity, viscosity, *,
                    errors: str = "raise"):
        """Force [N] on sphere 1 moving along the line of centres: ``6 pi mu a1 U X11A``.

        Vectorised over arrays of pairs (all arguments broadcast together).

        Parameters
        ----------
        radius_1, radius_2 : float or array_like [m]
            Radii of sphere 1 and sphere 2 (``inf``: a plane wall).
        gap : float or array_like [m]
            Distance between the surfaces, ``> 0``.
        velocity : float or array_like [m/s]
            Velocity of sphere 1 relative to sphere 2 along the line of centres, positive
            towards sphere 2.
        viscosity : float or array_like [Pa s]
            Viscosity of the liquid.
        errors : {"raise", "nan"}
            As for :meth:`squeeze`.

        Returns
        -------
        float or numpy.ndarray [N]
            Directed against ``velocity``: positive (pushing sphere 1 back) for approach,
            negative for separation.
        """
        return self._force("squeeze", radius_1, radius_2, gap, velocity, viscosity, errors)

    def force_across(self, radius_1, radius_2, gap, velocity, viscosity, *,
                     errors: str = "raise"):
        """Force [N] on sphere 1 moving across the line of centres: ``6 pi mu a1 U Y11A``,
        directed against ``velocity`` [m/s] (the tangential relative velocity). Parameters as
        for :meth:`force_along`."""
        return self._force("shear", radius_1, radius_2, gap, velocity, viscosity, errors)

    def in_declared_range(self, xi, lam, *, which: str = "squeeze"):
        """Whether each ``(xi, lam)`` lies inside the model's domain and, for an asymptote,
        below its declared ``max_gap``: a boolean array, never an error."""
        import numpy as np

        owner = f"in_declared_range of {self._owner()}"
        self._check_which(which, "in_declared_range")
        xi, lam = broadcast_together({"xi": real_array(xi, "xi", owner, "1"),
                                      "lam": real_array(lam, "lam", owner, "1")}, owner)
        ok = self._valid_size_ratio(lam) & (xi >= self._params.get("min_gap", 0.0))
        limit = self.lubrication_limit(which)
        if limit is not None and ok.any():
            measure = np.full(xi.shape, np.inf)
            measure[ok] = self._gap_measure(xi[ok], lam[ok])
            ok &= measure < limit
        return ok

    # -- machinery ---------------------------------------------------------------------------
    def _force(self, which, radius_1, radius_2, gap, velocity, viscosity, errors):
        import numpy as np

        args = (radius_1, radius_2, gap, velocity, viscosity)
        if any(_is_xarray(a) for a in args):
            import xarray as xr

            out = xr.apply_ufunc(
                lambda *a: self._force(which, *a, errors), *args, keep_attrs=False)
            out.name = f"force_{'along' if which == 'squeeze' else 'across'}"
            out.attrs.update({"units": "N", "long_name": f"lubrication force {which}"})
            return out
        owner = f"force_{'along' if which == 'squeeze' else 'across'} of {self._owner()}"
        a1 = checked_quantity(radius_1, "radius_1", owner, "m")
        checked_quantity(radius_2, "radius_2", owner, "m", allow_inf=True)
        checked_quantity(gap, "gap", owner, "m")
        u = checked_quantity(velocity, "velocity", owner, "m/s", positive=False)
        mu = checked_quantity(viscosity, "viscosity", owner, "Pa s")
        broadcast_together(dict(zip(("radius_1", "radius_2", "gap", "velocity", "viscosity"),
                                    (a1, np.asarray(radius_2, dtype=float), np.asarray(gap),
                                     u, mu))), owner)
        xi, lam = scaled_gap(radius_1, radius_2, gap)
        resistance = self._apply(which, xi, lam, errors)
        with np.errstate(over="ignore", under="ignore", invalid="ignore", divide="ignore"):
            out = np.asarray(6.0 * math.pi * mu * a1 * u * resistance, dtype=float)
            # Where the product overflowed or underflowed on the way (6 pi mu a1 = inf times
            # a resistance that has underflowed to 0 is NaN; 1e300 * 1e10 * 1e-20 is not
            # inf), take it in log space: mu, a1 and u are finite, the resistance may be 0.
            mu_, a1_, u_, r_ = np.broadcast_arrays(mu, a1, u, resistance)
            redo = ~np.isnan(r_) & (u_ != 0.0) & (~np.isfinite(out) | ((out == 0.0) & (r_ != 0.0)))
            if redo.any():
                out = np.array(np.broadcast_to(out, redo.shape))
                log_f = (math.log(6.0 * math.pi) + np.log(mu_[redo]) + np.log(a1_[redo])
                         + np.log(np.abs(u_[redo])) + np.log(np.abs(r_[redo])))
                out[redo] = np.sign(u_[redo]) * np.sign(r_[redo]) * np.exp(log_f)
        # A pair at rest feels no force, even where mu a1 overflows (not inf * 0 = NaN).
        out = np.where((u == 0.0) & ~np.isnan(resistance), 0.0, out)
        return float(out) if np.ndim(out) == 0 else out

    def _check_which(self, which, what: str) -> None:
        if not isinstance(which, str) or which not in _WHICH:
            raise ParameterError(f"{what} of {self._owner()}: which = {which!r} is not allowed; "
                                 "it must be 'squeeze' or 'shear'.")

    def _apply(self, which, xi, lam, errors, estimate=False):
        if not isinstance(errors, str) or errors not in _ERRORS:
            raise ParameterError(f"{which} of {self._owner()}: errors = {errors!r} is not "
                                 "allowed; it must be one of 'raise', 'nan'.")
        if _is_xarray(xi) or _is_xarray(lam):
            import xarray as xr

            out = xr.apply_ufunc(lambda x, y: self._evaluate(which, x, y, errors, estimate),
                                 xi, lam, keep_attrs=False)
            name = ("X11A" if which == "squeeze" else "Y11A")
            out.name = name + ("_error" if estimate else "")
            out.attrs.update({"units": "1", "long_name": (
                f"{'absolute error estimate of ' if estimate else ''}{which} resistance {name}")})
            return out
        return self._evaluate(which, xi, lam, errors, estimate)

    def _valid_size_ratio(self, lam):
        import numpy as np

        if self.wall_only:
            return lam == np.inf
        ok = (lam > self.min_size_ratio) & (lam <= self.max_size_ratio)
        return ok & ~np.isnan(lam)

    def _evaluate(self, which, xi, lam, errors, estimate):
        import numpy as np

        owner = f"{which} of {self._owner()}"
        xi = real_array(xi, "xi", owner, "1")
        lam = real_array(lam, "lam", owner, "1")
        scalar = xi.ndim == 0 and lam.ndim == 0
        xi, lam = broadcast_together({"xi": xi, "lam": lam}, owner)
        floor = self._params.get("min_gap", 0.0)
        ok_lam = self._valid_size_ratio(lam)
        ok_xi = xi > 0.0  # NaN fails too; +inf is an isolated pair
        below = ok_xi & (xi < floor)
        if self._params.get("below_min_gap", "raise") == "clamp":
            xi = np.where(below, floor, xi)
        else:
            ok_xi = ok_xi & ~below
        valid = ok_lam & ok_xi
        if not valid.all() and errors == "raise":
            raise self._domain_error(which, xi, lam, ok_xi, ok_lam, below, floor)
        # An isolated pair (xi = inf) has exactly Stokes' drag, X = Y = 1, for every model:
        # kernels (asymptotes above all) see finite gaps only.
        isolated = valid & np.isinf(xi)
        valid = valid & ~isolated
        limit = self.lubrication_limit(which)
        warn_beyond = None  # (message, mask) of a warning given once the values are known
        if limit is not None and valid.any():
            measure = np.full(xi.shape, np.nan)
            measure[valid] = self._gap_measure(xi[valid], lam[valid])
            beyond = valid & (measure >= limit)
            if beyond.any():
                policy = self._params.get("beyond_max_gap", "warn")
                first = np.flatnonzero(beyond.ravel())[0]
                message = (f"{which} of {self._owner()}: xi = {float(xi.flat[first])!r} (lam = "
                           f"{float(lam.flat[first])!r}) is beyond the asymptote's range "
                           f"{self.gap_measure} < {limit:g}, max_gap = "
                           f"{self._params.get('max_gap')!r}; so are {int(beyond.sum())} of "
                           f"{beyond.size} gaps (largest measure "
                           f"{float(np.max(measure[beyond])):.4g})")
                if policy == "warn":
                    warn_beyond = (message, beyond)
                elif policy == "raise" and errors == "raise":
                    raise ParameterError(message + "; use an exact model (e.g. "
                                         "'jeffrey-onishi') or set beyond_max_gap.")
                else:
                    valid = valid & ~beyond
        out = np.full(xi.shape, np.nan)
        if valid.any():
            sub_xi, sub_lam = (xi, lam) if valid.all() else (xi[valid], lam[valid])
            if estimate:
                err = self._error(which, sub_xi, sub_lam)
                value = np.full(sub_xi.shape, np.nan) if err is None else err
                if warn_beyond is not None:
                    self._warn_beyond(warn_beyond[0]
                                      + "; the error estimate is returned there anyway.")
            else:
                kernel = self._squeeze if which == "squeeze" else self._shear
                value = kernel(sub_xi, sub_lam)
                if warn_beyond is not None:
                    # Say what the caller gets there: the formula's values, except where it
                    # is no positive resistance (refused, or NaN: _positive below).
                    flat = np.asarray(value, dtype=float).reshape(-1)
                    lost = int((warn_beyond[1][valid] & ~(flat >= 0.0)).sum())
                    tail = "; the formula is evaluated there anyway"
                    if lost:
                        tail += (f", but at {lost} of them it gives no positive resistance, "
                                 + ("which is refused" if errors == "raise" else
                                    "so they are NaN") + " (keep to gaps inside the range, or "
                                 "use an exact model, e.g. 'jeffrey-onishi')")
                    self._warn_beyond(warn_beyond[0] + tail + ".")
                if limit is not None:
                    value = self._positive(which, value, sub_xi, sub_lam, errors)
            if valid.all():
                out = np.asarray(value, dtype=float).reshape(xi.shape)
            else:
                out[valid] = value
        if isolated.any():
            out[isolated] = 0.0 if estimate else 1.0
        return float(out) if scalar else out

    @staticmethod
    def _warn_beyond(message: str) -> None:
        # stacklevel: _warn_beyond, _evaluate, _apply, the public method, its caller
        warnings.warn(message, LubricationRangeWarning, stacklevel=5)

    def _positive(self, which, value, xi, lam, errors):
        """An asymptote's values, where each is a resistance (>= 0). Far enough from contact a
        truncated expansion turns negative (``ln(1/epsilon)`` past ``epsilon = 1``, the
        near-field series' logarithm): that is no resistance, so it is refused, or NaN with
        ``errors="nan"``, whatever ``max_gap`` and ``beyond_max_gap`` say."""
        import numpy as np

        value = np.array(value, dtype=float, copy=True).reshape(np.shape(xi))
        bad = ~(value >= 0.0)  # (a 0 is a positive value's underflow: 2 lam^2 at lam = 1e-307)
        if bad.any():
            if errors == "raise":
                first = np.flatnonzero(bad.ravel())[0]
                raise ParameterError(
                    f"{which} of {self._owner()}: xi = {float(xi.flat[first])!r} (lam = "
                    f"{float(lam.flat[first])!r}) is not allowed; the asymptote gives "
                    f"{float(value.flat[first]):.4g} there ({int(bad.sum())} of {bad.size} "
                    "gaps), not a positive resistance: the gap is beyond where the formula "
                    f"holds. Lower max_gap (now {self._params.get('max_gap')!r}) so that such "
                    "gaps fall under beyond_max_gap, pass errors='nan', or use an exact model "
                    "(e.g. 'jeffrey-onishi').")
            value[bad] = np.nan
        return value

    def _domain_error(self, which, xi, lam, ok_xi, ok_lam, below, floor):
        import numpy as np

        owner = f"{which} of {self._owner()}"
        if not ok_lam.all():
            bad = ~ok_lam
            value = float(lam[bad].flat[0])
            if self.wall_only:
                allowed = "lam = inf (this is a sphere-wall model)"
            else:
                hi = self.max_size_ratio
                allowed = (f"{self.min_size_ratio:g} < lam <= {hi:g}"
                           + (" (inf: a plane wall)" if hi == np.inf else ""))
            return ParameterError(
                f"{owner}: size ratio lam = a2/a1 = {value!r} is outside the model's range "
                f"{allowed} ({int(bad.sum())} of {bad.size} values); pass errors='nan' to get "
                "NaN there instead.")
        bad = ~ok_xi
        value = float(xi[bad].flat[0])
        if below[bad].flat[0]:
            return ParameterError(
                f"{owner}: scaled gap xi = {value!r} is below the model's floor min_gap = "
                f"{floor!r} ({int(bad.sum())} of {bad.size} values): the surfaces touch. Set "
                "below_min_gap='clamp' to evaluate such gaps at the floor, or pass errors='nan'.")
        return ParameterError(
            f"{owner}: scaled gap xi = {value!r} is not allowed ({int(bad.sum())} of {bad.size} "
            "values); xi = 2 delta/(a1 + a2) must be > 0 (a gap <= 0 means the spheres touch or "
            "overlap). Pass errors='nan' to get NaN there instead.")
