r"""Sudduth's (1993) general differential viscosity model (thesis eq. 6.10), integrated
numerically.

scipy is imported only when the model is evaluated.
"""

from __future__ import annotations

import math
import warnings
from typing import ClassVar

import numpy as np

from solderpaste.core.errors import ParameterError, SolderpasteError
from solderpaste.core.parameters import Parameter
from solderpaste.core.viscosity import ViscosityModel, log1m_ratio
from solderpaste.viscosity.closed_form import (CrowdingFactorMixin, _coefficient_times, _kernel,
                                              _log1m_product)

__all__ = ["SudduthModel"]

#: Below this s the integral y(s) equals s to double precision (see SudduthModel.integral).
_LINEAR = 1e-17

#: The factor each method's ``rtol`` is multiplied by before it goes to solve_ivp, so that the
#: error against the closed forms stays below ``rtol`` (measured: see SudduthModel, Accuracy).
#: RK45 reads the values between its steps off its 4th-order interpolant, whose error is 21
#: times the solver's tolerance at 1e-3 (11 at 1e-4, 4.7 at 1e-12; its step values are within
#: 0.1 tolerance for n >= 1, 1.1 for n < 1); LSODA's error accumulates over its steps to 3.2
#: times its tolerance, and its interpolant adds 4e-13 whatever the tolerance.
_TIGHTEN = {"DOP853": 1.0 / 3.0, "RK45": 1.0 / 25.0, "Radau": 1.0, "LSODA": 1.0 / 10.0}
#: The smallest ``rtol`` each method meets (RK45 and LSODA: see _TIGHTEN; solve_ivp takes no
#: tolerance below 100 eps = 2.2e-14).
_FINEST = {"DOP853": 1e-13, "RK45": 1e-12, "Radau": 1e-13, "LSODA": 1e-12}
#: Radau (scipy) sizes its steps by a 3rd-order error estimate: about
#: 0.4 max(1, (n - 1) s_max) rtol^(-1/4) steps of 0.3-0.8 ms each (measured, n in [0, 5],
#: s_max up to 30). Beyond this many (a few seconds) it warns.
_RADAU_STEPS = 5_000


def _outside_stacklevel() -> int:
    """The ``stacklevel``, for a warning given by the caller of this function, of the first
    frame outside solderpaste: the warning points at the user's call, however deep the
    model's evaluation chain is."""
    import sys

    frame, level = sys._getframe(1), 1
    while frame is not None and frame.f_globals.get("__name__", "").startswith("solderpaste."):
        frame, level = frame.f_back, level + 1
    return level


class SudduthModel(CrowdingFactorMixin, ViscosityModel):
    r"""Sudduth's (1993) general differential model, integrated numerically.

    Sudduth gave the crowding factor of Ball & Richmond's model (6.8) an exponent:

    .. math::

        (1 - k\phi)^n\,d\eta_s = \eta_s\,[\eta]\,d\phi,
        \qquad \eta_r(0) = 1
        \qquad \text{(thesis eq. 6.10)}

    which contains the closed forms of the thesis as special cases (with
    :math:`k = 1/\phi_m`): :math:`n = 0` Arrhenius (6.7), :math:`n = 1` Krieger–Dougherty
    (6.4), :math:`n = 2` Mooney (6.3), :math:`1 < n \le 2` the modified model (6.14). This
    model integrates (6.10) numerically with :func:`scipy.integrate.solve_ivp`, for any real
    :math:`n` in [0, 5]; it is the reference the closed forms are checked against, and the
    subject of the work-precision study.

    Integration variable: in :math:`\phi` the equation is stiff near :math:`\phi \to 1/k`,
    where its right-hand side diverges. With :math:`s = -\ln(1 - k\phi)` it becomes

    .. math::

        \frac{d \ln\eta_r}{ds} = \frac{[\eta]}{k}\,e^{(n - 1)s},

    smooth for every :math:`s \ge 0`, the singularity moved to :math:`s = \infty`. Integrating
    :math:`y(s) = \int_0^s e^{(n-1)t}\,dt` (``ln eta_r = ([eta]/k) y``), which does not
    depend on :math:`k`, once up to the largest :math:`s` requested, with the solver's output
    at the sorted unique :math:`s`, serves every ``phi`` and every ``phi_m`` of a call at
    once. ``s`` itself is computed accurately near the divergence (the exact difference
    :math:`1 - \phi/\phi_m`, or the error-free :math:`1 - k\phi`); the absolute tolerance is
    set far below the smallest :math:`y` requested, so the error control is relative
    (``rtol``) everywhere, and the first step is no longer than the smallest :math:`s`. Below
    :math:`s = 10^{-17}` the integrand is 1 to a fraction of an ulp and :math:`y = s` needs no
    step (see :meth:`integral`).

    Accuracy: the relative error of ``ln eta_r`` (that of :math:`y`) is below ``rtol`` with
    every method. Measured against :math:`y = \operatorname{expm1}((n - 1)s)/(n - 1)` in
    mpmath, at :math:`n` = 0, 0.5, 1, 1.5, 2, 3, 5, ``rtol`` = 1e-2, 1e-3, ..., 1e-13, and
    :math:`s` up to 30 (:math:`\phi/\phi_m` up to :math:`1 - 10^{-13}`; 230 points, and
    9 000 points for the worst case between steps), the largest error is 0.37 ``rtol`` with
    DOP853 (about 0.2 for ``rtol <= 1e-3``), 0.62 with RK45 (0.37 at 1e-3, 0.2 for
    ``rtol <= 1e-7``), 0.32 with LSODA and 0.27 with Radau. The tolerance handed to
    :func:`~scipy.integrate.solve_ivp` is tighter than ``rtol`` where the solver's own
    control falls short, because its error estimate is local and the values at the
    requested :math:`s` are read off the method's interpolant between steps: RK45 gets
    ``rtol/25`` (given ``rtol`` itself its 4th-order interpolant erred by up to 21 ``rtol``
    at 1e-3, 4.7 at 1e-12), DOP853 ``rtol/3`` (1.8 ``rtol`` at 1e-2), LSODA ``rtol/10``
    (its error accumulates over its steps to 3 ``rtol``), Radau ``rtol``. For the same
    reason RK45 and LSODA refuse ``rtol < 1e-12``: RK45 would need a tolerance below
    solve_ivp's floor of :math:`100\,\epsilon = 2.2\times10^{-14}`, and LSODA's interpolant
    alone errs by :math:`4\times10^{-13}` (at :math:`n = 1`, where :math:`y = s`). The cost:
    DOP853 takes about 1.15 times the steps it took at ``rtol``, RK45 1.9 times, LSODA a few
    more. Radau sizes its steps by a 3rd-order error estimate, about
    :math:`0.4\max(1, (n-1)s)\,\mathrm{rtol}^{-1/4}` of them: at :math:`n = 5` and
    :math:`s = 30` 10 s at ``rtol = 1e-10`` and 30 s at 1e-13, where DOP853 takes 0.1 s;
    it warns beyond 5 000 steps. Its Jacobian, zero (the right-hand side does not depend on
    :math:`y`), is given, which saves only the difference quotients.

    Extreme parameters: over ``[eta]`` = 2.5, 1e300, 1e-300 and the largest float, ``phi_m``
    = 1, 0.6, 1e-8, 1e-20, 1e-300 or ``k`` = 1, 3, 1e20, 1e300 and the largest float,
    :math:`n` = 0, 1 - 1e-8, 1 - 1e-15, 1, 1 + 1e-15, 1 + 1e-8, 1.5, 2, 5 and
    ``phi/phi_m`` from 0 and 1e-300 to 1 - 1e-15, ``ln eta_r`` is within ``rtol`` of mpmath
    (DOP853, measured: 0.05 ``rtol`` at the default 1e-10, 0.23 at 1e-13, 0.12 at 1e-2;
    RK45 0.19 and LSODA 0.27 at 1e-10) wherever it is a normal float, 0 or a subnormal where
    it is below the floats, and ``inf`` only where it is beyond them (within ``rtol`` of
    the largest float, 1.8e308, it may fall on either side), with no numpy warning.
    ``[eta]/k`` (``[eta] phi_m``) is taken scaled where it falls into the subnormals,
    ``1 - k phi`` stays error-free up to ``k`` = the largest float, and for :math:`n < 1`
    :math:`y` is kept below its bound :math:`1/(1 - n)`. ``eta_r`` is ``exp`` of
    ``ln eta_r``: within ``rtol |ln eta_r|`` (and an ulp) of mpmath, ``inf`` with a
    :class:`~solderpaste.core.viscosity.ViscosityOverflowWarning` where it is beyond the
    floats. ``s`` is at most 38 for any float input, so the parameters do not change the
    cost: no evaluation of that grid took more than about 0.2 s with DOP853 (at ``rtol`` = 1e-13),
    0.05 s with LSODA, 1 s with RK45 (at 1e-12); Radau is the slow one, and warns (above).

    Parameters
    ----------
    n : float [1], default 1.5
        The exponent of the crowding term, in [0, 5].
    intrinsic_viscosity : float [1], default 2.5
        :math:`[\eta]`, 5/2 in the thesis; in (0, inf).
    crowding_factor : float [1], optional
        :math:`k`, in [1, inf); unset (default) means :math:`k = 1/\phi_m`, and then
        ``phi_m`` is required. When set, ``phi_m`` is not needed and the domain is
        :math:`0 \le \phi < 1/k`.
    rtol : float [1], default 1e-10
        Relative tolerance: the relative error of ``ln eta_r`` is below it (see Accuracy
        above), in [1e-13, 1e-2] ([1e-12, 1e-2] with RK45 and LSODA).
    method : {"DOP853", "RK45", "Radau", "LSODA"}, default "DOP853"
        The :func:`scipy.integrate.solve_ivp` method.

    References
    ----------
    .. [1] R. D. Sudduth, "A generalized model to predict the viscosity of solutions with
       suspended particles. I", J. Appl. Polym. Sci. 48, 25–36 (1993).
    .. [2] The thesis, section 6.1.1 A, eq. (6.10), and 6.1.2.

    Examples
    --------
    >>> model = SudduthModel(n=1.5)
    >>> round(model.relative_viscosity(0.5, 0.6), 2)  # the closed form (6.17): 77.36
    77.36
    >>> round(SudduthModel(n=2.0).relative_viscosity(0.3, 0.6), 6)  # Mooney, exp(1.5)
    4.481689
    """

    name: ClassVar[str] = "sudduth"
    summary: ClassVar[str] = ("Sudduth (1993) general differential form (6.10), integrated "
                              "numerically")
    references: ClassVar[tuple[str, ...]] = (
        "Sudduth, R. D. (1993) A generalized model to predict the viscosity of solutions with "
        "suspended particles. I, J. Appl. Polym. Sci. 48, 25-36, doi:10.1002/app.1993.070480104",
        "Modelling and computer simulation of the behaviour of solder paste in stencil printing "
        "for surface mount assembly (PhD thesis), section 6.1, eq. (6.10)",
    )
    parameters: ClassVar[tuple[Parameter, ...]] = (
        Parameter("n", 1.5, "1", "exponent n of the crowding term (1 - k phi)^n",
                  low=0.0, high=5.0),
        Parameter("intrinsic_viscosity", 2.5, "1",
                  "intrinsic viscosity [eta] of the particles (2.5 for rigid spheres)",
                  low=0.0, low_inclusive=False),
        Parameter("crowding_factor", None, "1",
                  "crowding factor k; the viscosity diverges at phi = 1/k (unset: k = 1/phi_m)",
                  low=1.0, optional=True),
        Parameter("rtol", 1e-10, "1", "relative tolerance of the integrator",
                  low=1e-13, high=1e-2, fittable=False),
        Parameter("method", "DOP853", "", "scipy.integrate.solve_ivp method", kind="str",
                  choices=("DOP853", "RK45", "Radau", "LSODA")),
    )

    def _check_parameters(self) -> None:
        super()._check_parameters()
        method, rtol = self._params["method"], self._params["rtol"]
        if rtol < _FINEST[method]:
            raise ParameterError(
                f"{self._owner()}: parameter 'rtol' = {rtol!r} is not allowed with method = "
                f"{method!r}: it keeps its error below rtol only for rtol >= "
                f"{_FINEST[method]:g} (in [{_FINEST[method]:g}, 1e-2]). Use method = "
                "'DOP853' for tighter tolerances, or loosen rtol."
            )

    def integral(self, s):
        r"""``y(s) = \int_0^s e^{(n-1)t} dt`` [1] by :func:`scipy.integrate.solve_ivp`, at
        ``s >= 0`` (any shape); ``ln eta_r = ([eta]/k) y``.

        The relative error is below ``rtol`` for every method (see the class's Accuracy).
        For ``s <= 1e-17`` the integrand is 1 to within a quarter ulp over the whole span,
        and ``y = s`` is returned without a solver step.

        Warns
        -----
        RuntimeWarning
            With ``method = "Radau"`` when the integration would take more than 5 000 steps
            (a few seconds): large ``n``, tight ``rtol``, ``s`` far out (``phi`` near
            ``phi_m``). The warning comes before the first step."""
        from scipy.integrate import solve_ivp

        s = np.asarray(s, dtype=float)
        out = np.zeros(s.shape)
        # Over 0 <= t <= s the integrand e^{(n-1)t} is 1 within |n-1| s <= 4 s, so for
        # s <= _LINEAR y = s to within a quarter ulp: no solver step that short is taken
        # (scipy's error norm squares err/(rtol |y|) before scaling by h and overflows there).
        linear = s <= _LINEAR
        out[linear] = s[linear]
        positive = ~linear
        if not positive.any():
            return out
        targets, where = np.unique(s[positive], return_inverse=True)
        rate = self._params["n"] - 1.0
        method = self._params["method"]
        rtol = self._params["rtol"] * _TIGHTEN[method]
        # y >= s * exp(min(0, n - 1) s) > 0 at the smallest target: an atol far below it
        # leaves the error control relative everywhere.
        smallest = targets[0] * math.exp(min(0.0, rate) * targets[0])
        atol = max(1e-6 * rtol * smallest, 5e-324)
        # The first step is given: solve_ivp's initial-step heuristic divides |f| by
        # atol + rtol |y0| = atol, which overflows for so small an atol; from a first step no
        # longer than the smallest target the step grows geometrically (at most 10x a step),
        # a few steps per decade of s.
        first_step = min(float(targets[0]), 1e-2)
        options = {}
        if method == "Radau":
            # The right-hand side does not depend on y: the Jacobian is 0, given rather than
            # estimated by differences (it saves only those evaluations: the step count, set
            # by Radau's 3rd-order error estimate, is what makes it slow).
            options["jac"] = np.zeros((1, 1))
            steps = 0.4 * max(1.0, rate * float(targets[-1])) * rtol ** -0.25
            if steps > _RADAU_STEPS:
                enough = (0.4 * max(1.0, rate * float(targets[-1])) / _RADAU_STEPS) ** 4
                warnings.warn(
                    f"{self._owner()}: method = 'Radau' at rtol = {self._params['rtol']!r} "
                    f"and n = {self._params['n']!r} takes about {steps:.3g} steps up to s = "
                    f"-ln(1 - k phi) = {float(targets[-1]):.4g} (0.3-0.8 ms each); 'DOP853' "
                    f"meets the same rtol in milliseconds, or loosen rtol to {enough:.1g}.",
                    RuntimeWarning, stacklevel=_outside_stacklevel())

        def rhs(t, y):
            return [math.exp(rate * t)]

        sol = solve_ivp(rhs, (0.0, float(targets[-1])), [0.0], method=method, t_eval=targets,
                        rtol=rtol, atol=atol, first_step=first_step, **options)
        if not sol.success or sol.y.shape[1] != targets.size:
            raise SolderpasteError(
                f"{self._owner()}: solve_ivp ({method}) failed integrating "
                f"(6.10) up to s = {targets[-1]!r}: {sol.message}"
            )
        out[positive] = sol.y[0][where]
        if rate < 0.0:
            # For n < 1, y(s) < 1/(1 - n) (the integral up to s = inf). Near the divergence
            # y is within 1e-15 of that bound, and the solver's error (rtol) may cross it: kept
            # below, so that [eta] near the largest float gives ln eta_r = [eta] phi_m y
            # finite, not inf. Points below the bound, all others, are left as they are.
            np.minimum(out, -1.0 / rate, out=out)
        return out

    @_kernel
    def _log_relative_viscosity(self, phi, phi_m):
        k = self._params["crowding_factor"]
        s = -log1m_ratio(phi, phi_m) if k is None else -_log1m_product(k, phi)
        # ([eta]/k) y, [eta] phi_m y with k = 1/phi_m: taken scaled where [eta]/k underflowed
        return _coefficient_times(self._params["intrinsic_viscosity"], phi_m, k,
                                  self.integral(s))
