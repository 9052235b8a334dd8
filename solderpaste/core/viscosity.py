"""The ``ViscosityModel`` interface: relative viscosity of a suspension against solid fraction.

The public methods on the base class validate and broadcast their inputs, wrap xarray objects
and apply the error policy; a model implements only the small kernel
:meth:`ViscosityModel._log_relative_viscosity` (and, where a direct formula is more accurate,
:meth:`ViscosityModel._relative_viscosity`), which receives plain float arrays already inside
the model's domain. A kernel's result of another shape than ``phi``'s, or NaN inside the
domain from a model that does not declare :attr:`ViscosityModel.may_be_undefined`, is refused
with a :class:`~solderpaste.core.errors.PluginError` naming the model, its distribution and the
kernel. Where ``eta_r`` itself is beyond the largest float64 (``ln eta_r > 709.78``, close to
the divergence or at extreme parameters), :meth:`ViscosityModel.relative_viscosity` returns
``inf`` there and says so in one :class:`ViscosityOverflowWarning` per call.
"""

from __future__ import annotations

import sys
from typing import Any, ClassVar

from solderpaste.core.errors import ParameterError, PluginError
from solderpaste.core.model import Model
from solderpaste.core.parameters import broadcast_together, real_array

__all__ = ["DomainError", "ViscosityModel", "ViscosityOverflowWarning", "log1m_ratio",
           "one_minus_ratio"]

_ERRORS = ("raise", "nan")

#: What a Python caller is told to do about values outside a model's domain.
NAN_ADVICE = "pass errors='nan' to get NaN there instead."


class DomainError(ParameterError):
    """``phi`` outside a model's domain, or where the model is undefined, under
    ``errors="raise"``.

    A :class:`~solderpaste.core.errors.ParameterError` whose message is ``detail`` followed by
    ``advice`` (by default: pass ``errors='nan'``). Callers that expose the policy under
    another name rephrase the advice from ``detail``: the scene studies say
    ``outside_domain = "nan"``.

    Parameters
    ----------
    detail : str
        The model, the first bad value, the domain and how many values are outside it.
    advice : str
        What to do instead.
    """

    def __init__(self, detail: str, advice: str = NAN_ADVICE) -> None:
        super().__init__(f"{detail}; {advice}")
        self.detail, self.advice = detail, advice

    def __reduce__(self):  # pickled through process pools with both parts
        return type(self), (self.detail, self.advice)


class ViscosityOverflowWarning(RuntimeWarning):
    """``eta_r`` is beyond the largest float64 (about 1.8e308, ``ln eta_r > 709.78``) at some
    of the points a :meth:`ViscosityModel.relative_viscosity` call was asked for: they are
    ``inf``, the true value rounded to the floats. Given once per call, naming the model, how
    many points overflowed and the largest ``ln eta_r`` among them (with its ``phi``);
    :meth:`ViscosityModel.log_relative_viscosity` gives ``ln eta_r`` there, finite. numpy's
    own overflow warnings of the kernel are not given in addition."""


#: ln of the largest float64: exp of anything above it is inf.
_LN_MAX = 709.782712893384


def _caller_level() -> int:
    """The ``stacklevel`` of the first frame outside this module and xarray (whose
    ``apply_ufunc`` calls back into it): a warning names the line that asked for the
    values."""
    frame, level = sys._getframe(1), 1
    while frame is not None and (frame.f_globals.get("__name__") == __name__
                                 or frame.f_globals.get("__name__", "").startswith("xarray.")):
        frame, level = frame.f_back, level + 1
    return level


def _is_xarray(x: Any) -> bool:
    # An xarray object can only exist if xarray was imported: never import it ourselves here.
    xr = sys.modules.get("xarray")
    return xr is not None and isinstance(x, (xr.DataArray, xr.Dataset, xr.Variable))


def one_minus_ratio(phi, phi_m):
    """``1 - phi/phi_m`` computed as ``(phi_m - phi)/phi_m``.

    The subtraction is exact when ``phi`` is within a factor two of ``phi_m`` (Sterbenz), so
    the result keeps full relative accuracy as ``phi -> phi_m``, where ``1 - phi/phi_m``
    would lose it to cancellation.
    """
    return (phi_m - phi) / phi_m


def log1m_ratio(phi, phi_m):
    """``log(1 - phi/phi_m)`` accurate at both ends: ``log1p`` when dilute, the exact
    difference ``phi_m - phi`` when dense."""
    import numpy as np

    u = np.asarray(phi / phi_m)
    out = np.log1p(-u)
    dense = u >= 0.5
    if dense.any():
        # Only the dense points pay for the exact difference (one masked pass, not two full).
        phi_b, pm_b = np.broadcast_arrays(np.asarray(phi, dtype=float),
                                          np.asarray(phi_m, dtype=float))
        with np.errstate(divide="ignore"):
            if out.ndim == 0:
                return np.log(one_minus_ratio(phi_b, pm_b))
            out[dense] = np.log(one_minus_ratio(phi_b[dense], pm_b[dense]))
    return out


class ViscosityModel(Model):
    """Relative viscosity :math:`\\eta_r = \\eta_s/\\eta_0` of a suspension of rigid spheres.

    Attributes
    ----------
    uses_max_packing : bool
        Whether the model depends on the maximum solid fraction ``phi_m``. Models that do are
        defined for ``0 <= phi < phi_m``; the others for ``0 <= phi <= 1``.
    min_solid_fraction_inclusive : bool
        Whether ``phi = 0`` is inside the domain (False for asymptotes such as Frankel–Acrivos).
    """

    kind: ClassVar[str] = "viscosity"
    uses_max_packing: ClassVar[bool] = True
    min_solid_fraction_inclusive: ClassVar[bool] = True

    # -- kernels a model implements ----------------------------------------------------------
    def _log_relative_viscosity(self, phi, phi_m):
        """``ln eta_r`` on float arrays inside the domain. ``phi_m`` is None if unused."""
        raise NotImplementedError(self._missing_kernel(
            "_log_relative_viscosity(self, phi, phi_m)", "return ln eta_r [1] as a float array "
            "of phi's shape, for phi [1] and phi_m [1] (None where the model does not use it) "
            "given as float arrays inside the domain"))

    def _relative_viscosity(self, phi, phi_m):
        """``eta_r`` on float arrays inside the domain; default ``exp`` of the log kernel.

        ``exp`` of a log accurate to a few ulps keeps ``eta_r`` accurate to
        ``|ln eta_r| * eps``, and overflows to ``inf`` only where ``eta_r`` itself exceeds the
        largest float64.
        """
        import numpy as np

        with np.errstate(over="ignore"):
            return np.exp(self._log_relative_viscosity(phi, phi_m))

    # -- hooks with safe defaults ------------------------------------------------------------
    def max_solid_fraction(self, phi_m):
        """The solid fraction [1] at which this model's viscosity diverges, given ``phi_m``.

        Equal to ``phi_m`` for most models; a model of a multimodal powder or with its own
        crowding factor overrides it. ``None`` for models without a divergence.
        """
        return phi_m if self.uses_max_packing else None

    def max_packing_from_density(self, packing_density):
        """The ``phi_m`` [1] this model takes for a powder of random loose packing density
        ``packing_density`` [1]. The thesis takes ``phi_m = rho`` (6.17); Sengun's model
        overrides this with its fluidity limit ``rho/1.145`` (section 6.1.3)."""
        return packing_density

    # -- public API (template methods) -------------------------------------------------------
    def relative_viscosity(self, phi, phi_m=None, *, errors: str = "raise"):
        """Relative viscosity ``eta_r`` [1] at solid volume fraction ``phi`` [1].

        Parameters
        ----------
        phi : float, array_like or xarray.DataArray [1]
            Solid volume fraction of the particles.
        phi_m : float, array_like or xarray.DataArray [1], optional
            Maximum solid volume fraction; broadcast against ``phi`` (by dimension name for
            xarray inputs). Required by models with ``uses_max_packing``.
        errors : {"raise", "nan"}
            What to do where ``phi`` is outside the domain: raise :class:`DomainError` (a
            :class:`ParameterError`), or return NaN there.

        Returns
        -------
        float, numpy.ndarray or xarray.DataArray [1]
            ``inf`` where ``eta_r`` is beyond the largest float64, with one
            :class:`ViscosityOverflowWarning` for the call; :meth:`log_relative_viscosity`
            gives ``ln eta_r`` there.
        """
        return self._apply(self._relative_viscosity, phi, phi_m, errors, "relative_viscosity")

    def log_relative_viscosity(self, phi, phi_m=None, *, errors: str = "raise"):
        """Natural logarithm of the relative viscosity, ``ln eta_r`` [1].

        Finite and accurate right up to ``phi_m``, where ``eta_r`` itself may overflow.
        Parameters as for :meth:`relative_viscosity`.
        """
        return self._apply(self._log_relative_viscosity, phi, phi_m, errors,
                           "log_relative_viscosity")

    # -- machinery ---------------------------------------------------------------------------
    def _apply(self, kernel, phi, phi_m, errors, what):
        if not isinstance(errors, str) or errors not in _ERRORS:
            raise ParameterError(
                f"{what}: errors = {errors!r} is not allowed; it must be one of 'raise', 'nan'."
            )
        if _is_xarray(phi) or _is_xarray(phi_m):
            import xarray as xr

            args = [phi] if phi_m is None else [phi, phi_m]

            def func(*arrays):
                return self._evaluate(kernel, arrays[0], arrays[1] if len(arrays) > 1 else None,
                                      errors, what)

            out = xr.apply_ufunc(func, *args, keep_attrs=False)
            out.name = what
            out.attrs.update({"units": "1", "long_name": what.replace("_", " ")})
            return out
        return self._evaluate(kernel, phi, phi_m, errors, what)

    def _evaluate(self, kernel, phi, phi_m, errors, what):
        import numpy as np

        owner = f"{what} of {self._owner()}"
        phi = real_array(phi, "phi", owner, "1")
        scalar = phi.ndim == 0
        if self.uses_max_packing or phi_m is not None:
            if phi_m is None and self._needs_phi_m():
                raise ParameterError(
                    f"{what} of {self._owner()}: phi_m (the maximum solid fraction) is required; "
                    "pass phi_m=... (e.g. 0.6, the thesis' random loose packing of equal spheres)."
                )
            pm = None if phi_m is None else real_array(phi_m, "phi_m", owner, "1")
            if pm is not None:
                scalar = scalar and pm.ndim == 0
                bad = ~((pm > 0.0) & (pm <= 1.0))
                if np.any(bad):
                    first = pm[bad].flat[0] if pm.ndim else float(pm)
                    raise ParameterError(
                        f"{what} of {self._owner()}: phi_m = {first!r} is not allowed; "
                        "the maximum solid fraction must be in (0, 1]."
                    )
        else:
            pm = None
        # The limit is taken on phi_m as given, before broadcasting: a model with a costly
        # max_solid_fraction pays per phi_m value, not per phi value.
        limit = self.max_solid_fraction(pm)
        if pm is not None and pm.ndim:
            phi, pm = broadcast_together({"phi": phi, "phi_m": pm}, owner)
            if limit is not None:
                limit = np.broadcast_to(limit, phi.shape)
        # NaN and +-inf fail these comparisons, so no separate finiteness pass is needed.
        valid = (phi >= 0.0) if self.min_solid_fraction_inclusive else (phi > 0.0)
        valid &= (phi < limit) if limit is not None else (phi <= 1.0)
        if valid.all():
            out = self._kernel_values(kernel, phi, pm, errors, what)
        elif errors == "raise":
            raise self._domain_error(phi, limit, valid, what)
        else:
            out = np.full(np.broadcast(phi, valid).shape, np.nan)
            sub_pm = pm if pm is None or pm.ndim == 0 else pm[valid]
            if valid.any():
                out[valid] = self._kernel_values(kernel, phi[valid], sub_pm, errors, what,
                                                 total=out.size)
        return float(out) if scalar and out.ndim == 0 else out

    def _kernel_values(self, kernel, phi, pm, errors, what, *, total=None):
        """``kernel(phi, pm)`` at ``phi`` inside the domain, as a float array.

        Refused with :class:`PluginError`: an array of another shape than ``phi``'s (it would
        be broadcast into wrong values, or fail in numpy), and NaN from a model that does not
        declare :attr:`may_be_undefined`, whatever ``errors`` says (that policy is about
        ``phi`` outside the domain). A model that declares it gives :class:`DomainError`
        there under ``errors="raise"``, and NaN under ``errors="nan"``. ``inf`` from the
        ``eta_r`` kernel (overflow) is kept, with one :class:`ViscosityOverflowWarning`
        counting it among ``total`` values (those of the call; default ``phi.size``).
        """
        import numpy as np

        if what == "relative_viscosity":
            # An overflow is reported once, below, by ViscosityOverflowWarning: numpy's
            # "overflow encountered in ..." from inside the kernel would only repeat it.
            with np.errstate(over="ignore"):
                out = np.asarray(kernel(phi, pm), dtype=float)
        else:
            out = np.asarray(kernel(phi, pm), dtype=float)
        if out.shape != phi.shape:
            raise PluginError(
                f"{what} of {self._kernel_owner()}: its kernel "
                f"{self._kernel_name(kernel)} returned an array of shape {out.shape} for phi of "
                f"shape {phi.shape}; a kernel must return one value per phi, in phi's shape. "
                "This is a defect of the model: fix its kernel (or tell its authors).")
        # max propagates NaN and else finds +inf: one reduction, with no mask, on the normal
        # path; the masks are built only where there is a NaN to place or an inf to report.
        top = out.max() if out.size else 0.0
        if np.isnan(top):
            undefined = np.isnan(out)
            if not self.may_be_undefined:
                raise self._kernel_nan_error(kernel, phi, pm, undefined, what)
            if errors == "raise":
                raise self._undefined_error(phi, undefined, what)
            top = np.max(out, initial=0.0, where=~undefined)
        if top == np.inf and what == "relative_viscosity":
            self._warn_overflow(phi, pm, out, what, out.size if total is None else total)
        return out

    def _warn_overflow(self, phi, pm, out, what, total):
        """One :class:`ViscosityOverflowWarning`: how many of ``out`` are ``+inf``, and the
        largest ``ln eta_r`` among them from the log kernel (at those points only)."""
        import warnings

        import numpy as np

        over = np.isposinf(out)
        count = int(over.sum())
        at_phi = np.broadcast_to(phi, over.shape)[over]
        at_pm = None if pm is None else np.broadcast_to(pm, over.shape)[over]
        with np.errstate(all="ignore"):
            log_eta = np.asarray(self._log_relative_viscosity(
                at_phi, None if pm is None else (at_pm if np.ndim(pm) else pm)), dtype=float)
        finite = (np.isfinite(log_eta) if log_eta.shape == at_phi.shape
                  else np.zeros(at_phi.shape, dtype=bool))
        where = "" if total == 1 else f" at {count} of {total} values"
        if finite.any():
            i = np.flatnonzero(finite)[np.argmax(log_eta[finite])]
            with_pm = "" if at_pm is None else f", phi_m = {float(at_pm[i])!r}"
            largest = (f"; {'the largest, ' if count > 1 else ''}"
                       f"ln eta_r = {log_eta[i]:.6g} (eta_r = "
                       f"10^{log_eta[i] / np.log(10.0):.6g}) at phi = {float(at_phi[i])!r}"
                       f"{with_pm}, is finite in log form: use log_relative_viscosity there")
            if not finite.all():
                largest += (f" ({int((~finite).sum())} of them are inf in log form too, "
                            "from the model's log kernel)")
        else:
            first = f"phi = {float(at_phi[0])!r}"
            largest = (f" (from {first}); the model's log kernel gives no finite ln eta_r "
                       "there either")
        warnings.warn(
            f"{what} of {self._owner()}: eta_r is beyond the largest float64 (1.8e308, "
            f"ln eta_r > {_LN_MAX:.2f}) and is inf{where}{largest}.",
            ViscosityOverflowWarning, stacklevel=_caller_level())

    def _kernel_name(self, kernel) -> str:
        name = getattr(kernel, "__name__", repr(kernel))
        if name == "_relative_viscosity" and \
                type(self)._relative_viscosity is ViscosityModel._relative_viscosity:
            return "_log_relative_viscosity (through the default _relative_viscosity)"
        return name

    def _kernel_nan_error(self, kernel, phi, pm, undefined, what):
        import numpy as np

        def first(values):
            at = np.broadcast_to(values, undefined.shape)
            return float(at[undefined].flat[0]) if undefined.ndim else float(at)

        value = first(phi)
        with_pm = "" if pm is None else f", phi_m = {first(pm)!r}"
        return PluginError(
            f"{what} of {self._kernel_owner()}: its kernel "
            f"{self._kernel_name(kernel)} returned NaN at phi = {value!r}{with_pm} "
            f"({int(undefined.sum())} of {undefined.size} values), inside the model's domain. "
            "A model may give NaN there only if it declares may_be_undefined = True (and says "
            "why in _undefined_reason); this is a defect of the model: fix its kernel, or "
            "declare where it is undefined.")

    #: Whether a kernel may return NaN inside the phi domain, where the model itself is
    #: undefined (a power series whose value turns negative). Such NaN is turned into a
    #: :class:`ParameterError` under ``errors="raise"``, never returned silently. A NaN
    #: inside the domain from a model that does not declare this is a defect of its kernel:
    #: :class:`PluginError`, under either ``errors``.
    may_be_undefined: ClassVar[bool] = False

    def _undefined_reason(self) -> str:
        """Why the model is undefined where its kernel returned NaN; override to explain."""
        return "the model gives no value there"

    def _undefined_error(self, phi, undefined, what):
        import numpy as np

        at = np.broadcast_to(phi, undefined.shape)
        value = float(at[undefined].flat[0]) if undefined.ndim else float(at)
        return DomainError(
            f"{what} of {self._owner()}: {self._undefined_reason()} at phi = {value!r} "
            f"({int(undefined.sum())} of {undefined.size} values)")

    def _needs_phi_m(self) -> bool:
        return self.uses_max_packing

    def _domain_error(self, phi, limit, valid, what):
        import numpy as np

        bad = ~valid
        value = float(np.broadcast_to(phi, bad.shape)[bad].flat[0])
        count = int(bad.sum())
        low = "0 <=" if self.min_solid_fraction_inclusive else "0 <"
        if limit is None:
            allowed = f"{low} phi <= 1"
        else:
            lim = np.broadcast_to(limit, bad.shape)[bad].flat[0]
            # repr, not a rounded form: a phi just above the limit must not read as inside
            # it ("phi = 0.6666666666666667 is outside ... phi < 0.666667").
            allowed = f"{low} phi < {float(lim)!r} (the maximum solid fraction of this model)"
        return DomainError(
            f"{what} of {self._owner()}: phi = {value!r} is outside the domain {allowed}"
            f" ({count} of {bad.size} values)")
