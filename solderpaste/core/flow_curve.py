"""The ``FlowCurve`` interface: steady shear stress of a paste against shear rate.

A flow curve relates the steady shear stress ``tau`` [Pa] to the shear rate ``gamma_dot``
[1/s] of a generalised Newtonian (inelastic) fluid, such as Casson's law (2.1) that Lapasin et
al. fitted to solder paste. The public methods on the base class validate and broadcast their
inputs, wrap xarray objects, extend the curve to negative rates and settle the value at
``gamma_dot = 0``; a curve implements only the small kernel :meth:`FlowCurve._shear_stress`
(and, where a direct formula is more accurate, :meth:`FlowCurve._viscosity`), which receives a
float array of strictly positive, finite shear rates.

Conventions (the same for every curve, so that any curve can be used under a superposed
oscillation, where the rate changes sign):

- The stress is odd in the rate, ``tau(-gamma_dot) = -tau(gamma_dot)``: reversing the shear
  reverses the stress. The apparent viscosity ``eta = tau/gamma_dot`` is even.
- At ``gamma_dot = 0`` exactly the stress is ``0`` — the value that keeps it odd. For a
  yield-stress fluid the stress at rest is indeterminate in ``[-tau_0, tau_0]``; the one-sided
  limits ``tau(0+) = tau_0`` and ``tau(0-) = -tau_0`` are given by :attr:`FlowCurve.yield_stress`.
- The viscosity at ``gamma_dot = 0`` is the limit :attr:`FlowCurve.zero_shear_viscosity`:
  ``inf`` for a yield-stress fluid (Casson, Herschel–Bulkley) and for a shear-thinning power
  law, ``eta_0`` for Cross and Carreau.
- :meth:`FlowCurve.kinks` lists the shear rates at which the stress is not a smooth function
  of the rate (``0`` for most curves: a jump of ``2 tau_0`` for a yield stress, a ``|rate|^n``
  cusp for a power law), so that quadratures can split their intervals there.
"""

from __future__ import annotations

import sys
from typing import Any, ClassVar

from solderpaste.core.errors import ParameterError
from solderpaste.core.model import Model
from solderpaste.core.parameters import real_array

__all__ = ["FlowCurve"]

_ERRORS = ("raise", "nan")


def _is_xarray(x: Any) -> bool:
    # An xarray object can only exist if xarray was imported: never import it ourselves here.
    xr = sys.modules.get("xarray")
    return xr is not None and isinstance(x, (xr.DataArray, xr.Dataset, xr.Variable))


class FlowCurve(Model):
    """Steady shear stress ``tau(gamma_dot)`` [Pa] of an inelastic paste (kind ``flow-curve``).

    Attributes
    ----------
    fit_parameters : tuple of str
        The parameters :func:`solderpaste.rheology.fit.fit` frees by default (all float
        parameters when empty).
    """

    kind: ClassVar[str] = "flow-curve"
    fit_parameters: ClassVar[tuple[str, ...]] = ()

    # -- kernels a curve implements ----------------------------------------------------------
    def _shear_stress(self, rate):
        """``tau`` [Pa] on a float array of shear rates ``0 < rate < inf`` [1/s]."""
        raise NotImplementedError(self._missing_kernel(
            "_shear_stress(self, rate)", "return the shear stress tau [Pa] as a float array of "
            "rate's shape, for shear rates 0 < rate < inf [1/s]"))

    def _viscosity(self, rate):
        """``eta = tau/rate`` [Pa s] on positive rates; override where a direct formula
        avoids overflow or cancellation."""
        return self._shear_stress(rate) / rate

    # -- hooks with safe defaults ------------------------------------------------------------
    @property
    def yield_stress(self) -> float:
        """The yield stress ``tau(0+)`` [Pa]: 0 for a curve without one.

        A property, so that it reads the same whether or not the curve has a parameter of
        that name (Casson, Herschel–Bulkley)."""
        return 0.0

    @property
    def zero_shear_viscosity(self) -> float:
        """The limit of the apparent viscosity as ``gamma_dot -> 0`` [Pa s].

        ``inf`` when the curve has a yield stress; otherwise, by default, the kernel at the
        smallest normal float (a curve whose limit is known overrides this).
        """
        if self.yield_stress > 0.0:
            return float("inf")
        import numpy as np

        with np.errstate(over="ignore", divide="ignore"):
            return float(self._viscosity(np.array([np.finfo(float).tiny]))[0])

    def kinks(self) -> tuple[float, ...]:
        """Shear rates [1/s] at which ``tau`` is not smooth (infinitely differentiable).

        Default ``(0.0,)``: the odd extension of a curve through the origin is smooth there
        only for special exponents, which a curve declares by overriding this.
        """
        return (0.0,)

    # -- public API (template methods) -------------------------------------------------------
    def shear_stress(self, shear_rate, *, errors: str = "raise"):
        """Steady shear stress ``tau`` [Pa] at shear rate ``shear_rate`` [1/s].

        Parameters
        ----------
        shear_rate : float, array_like or xarray.DataArray [1/s]
            Shear rate, of either sign: the stress is odd in the rate, and 0 at rate 0 (see the
            module docstring for yield-stress fluids).
        errors : {"raise", "nan"}
            What to do with non-finite rates: raise :class:`ParameterError`, or return NaN.

        Returns
        -------
        float, numpy.ndarray or xarray.DataArray [Pa]
        """
        return self._apply(self._shear_stress, shear_rate, errors, "shear_stress", odd=True)

    def viscosity(self, shear_rate, *, errors: str = "raise"):
        """Apparent viscosity ``eta = tau/gamma_dot`` [Pa s] at ``shear_rate`` [1/s].

        Even in the rate; at rate 0 it is :attr:`zero_shear_viscosity` (``inf`` for a
        yield-stress fluid). Parameters as for :meth:`shear_stress`.
        """
        return self._apply(self._viscosity, shear_rate, errors, "viscosity", odd=False)

    # -- machinery ---------------------------------------------------------------------------
    _UNITS: ClassVar[dict[str, tuple[str, str]]] = {
        "shear_stress": ("Pa", "shear stress"),
        "viscosity": ("Pa s", "apparent viscosity"),
    }

    def _apply(self, kernel, rate, errors, what, *, odd):
        if not isinstance(errors, str) or errors not in _ERRORS:
            raise ParameterError(
                f"{what}: errors = {errors!r} is not allowed; it must be one of 'raise', 'nan'."
            )
        if _is_xarray(rate):
            import xarray as xr

            out = xr.apply_ufunc(lambda r: self._evaluate(kernel, r, errors, what, odd), rate,
                                 keep_attrs=False)
            out.name = what
            units, long_name = self._UNITS[what]
            out.attrs.update({"units": units, "long_name": long_name})
            return out
        return self._evaluate(kernel, rate, errors, what, odd)

    def _evaluate(self, kernel, rate, errors, what, odd):
        import numpy as np

        rate = real_array(rate, "shear_rate", f"{what} of {self._owner()}", "1/s")
        scalar = rate.ndim == 0
        finite = np.isfinite(rate)
        if not finite.all() and errors == "raise":
            bad = rate[~finite].flat[0] if rate.ndim else float(rate)
            raise ParameterError(
                f"{what} of {self._owner()}: shear_rate = {float(bad)!r} is not allowed; shear "
                f"rates must be finite numbers [1/s] ({int((~finite).sum())} of {rate.size} "
                "values); pass errors='nan' to get NaN there instead."
            )
        magnitude = np.abs(rate)
        moving = finite & (magnitude > 0.0)
        out = np.full(rate.shape, np.nan)
        if odd:
            out[finite & ~moving] = 0.0
        else:
            out[finite & ~moving] = self.zero_shear_viscosity
        if moving.any():
            with np.errstate(over="ignore", divide="ignore", under="ignore"):
                value = np.asarray(kernel(magnitude[moving]), dtype=float)
            out[moving] = np.where(rate[moving] < 0.0, -value, value) if odd else value
        return float(out) if scalar else out
