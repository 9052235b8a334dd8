"""A plugin's kernels that return NaN, the wrong shape or the wrong object are refused by name.

The plugin-author audit found that the base classes trusted what a plugin's kernels return: a
viscosity kernel's NaN or wrong shape was a silent wrong result, a size distribution whose
cdf is NaN packed equal spheres (every bisection against NaN ends at the support's lower end),
a relaxation returning None failed far away in the packing study, and a motion law's NaN was
reported as the user's overflow. A base kernel left unimplemented raised a bare
NotImplementedError. Each case here is a small plugin registered for one test.
"""

from __future__ import annotations

import types
from typing import ClassVar

import numpy as np
import pytest

import solderpaste
from solderpaste.core.distribution import SizeDistribution
from solderpaste.core.errors import ParameterError, PluginError
from solderpaste.core.hookspecs import Provides, hookimpl
from solderpaste.core.motion import MotionLaw
from solderpaste.core.relaxation import PackingState, RelaxationAlgorithm, generate_collective
from solderpaste.core.viscosity import DomainError, ViscosityModel, log1m_ratio
from solderpaste.testing import registered


# -- the plugin's models ----------------------------------------------------------------------
class NanViscosity(ViscosityModel):
    """NaN at every phi above 0.2: a kernel bug, not a declared undefined region."""

    name: ClassVar[str] = "nan-viscosity"

    def _log_relative_viscosity(self, phi, phi_m):
        return np.where(phi > 0.2, np.nan, -2.0 * log1m_ratio(phi, phi_m))


class DeclaredUndefinedViscosity(NanViscosity):
    name: ClassVar[str] = "declared-undefined"
    may_be_undefined: ClassVar[bool] = True


class ThreeValuesViscosity(ViscosityModel):
    name: ClassVar[str] = "three-values"

    def _log_relative_viscosity(self, phi, phi_m):
        return np.array([1.0, 2.0, 3.0])


class NoKernelViscosity(ViscosityModel):
    name: ClassVar[str] = "no-kernel"


class NanCdfDistribution(SizeDistribution):
    """Uniform on [1, 2] um, but the cdf is NaN (a kernel bug)."""

    name: ClassVar[str] = "nan-cdf"

    def _support(self):
        return 1e-6, 2e-6

    def _pdf(self, r):
        return np.full(np.shape(r), 1e6)

    def _cdf(self, r):
        return np.full(np.shape(r), np.nan)


class NanPdfDistribution(NanCdfDistribution):
    """A good cdf, a NaN density: every moment from quadrature was NaN."""

    name: ClassVar[str] = "nan-pdf"

    def _pdf(self, r):
        return np.full(np.shape(r), np.nan)

    def _cdf(self, r):
        return (r - 1e-6) * 1e6


class NanPpfDistribution(NanPdfDistribution):
    name: ClassVar[str] = "nan-ppf"

    def _pdf(self, r):
        return np.full(np.shape(r), 1e6)

    def _ppf(self, q):
        return np.full(np.shape(q), np.nan)


class UnboundedNanCdf(SizeDistribution):
    """An exponential tail whose cdf turns NaN beyond 1 um: the bracket of an infinite
    support grows through it."""

    name: ClassVar[str] = "unbounded-nan-cdf"

    def _support(self):
        return 0.0, np.inf

    def _pdf(self, r):
        return np.exp(-r / 1e-6) / 1e-6

    def _cdf(self, r):
        return np.where(r > 1e-6, np.nan, -np.expm1(-r / 1e-6))

    def _central_radius(self):
        return 0.4e-6


class NoKernelDistribution(SizeDistribution):
    name: ClassVar[str] = "no-kernel-distribution"


def _overlap_free(state):
    # Centres on a grid with one diameter and a bit between them: no overlap at all.
    n = state.n_particles
    spacing = 2.2 * float(state.radii.max())
    side = int(np.ceil(n ** (1 / 3)))
    idx = np.array([(i, j, k) for i in range(side) for j in range(side)
                    for k in range(side)][:n], dtype=float)
    centres = (idx + 0.5) * spacing
    return PackingState(state.radii, centres, np.full(3, side * spacing), state.boundary)


class _Finishing(RelaxationAlgorithm):
    def _finish(self, recorder):
        recorder.finish(converged=True, final_mean_overlap=0.0, final_max_overlap=0.0,
                        final_overlap_pairs=0)


class NoneRelaxation(_Finishing):
    name: ClassVar[str] = "none-relaxation"

    def _relax(self, state, rng, *, tolerance, recorder):
        self._finish(recorder)
        return None


class DroppingRelaxation(_Finishing):
    name: ClassVar[str] = "dropping-relaxation"

    def _relax(self, state, rng, *, tolerance, recorder):
        self._finish(recorder)
        spread = _overlap_free(state)
        return PackingState(spread.radii[:-1], spread.centres[:-1], spread.box, state.boundary)


class PeriodicRelaxation(_Finishing):
    name: ClassVar[str] = "periodic-relaxation"

    def _relax(self, state, rng, *, tolerance, recorder):
        self._finish(recorder)
        spread = _overlap_free(state)
        return PackingState(spread.radii, spread.centres, spread.box, "periodic")


class UnfinishedRelaxation(RelaxationAlgorithm):
    name: ClassVar[str] = "unfinished-relaxation"

    def _relax(self, state, rng, *, tolerance, recorder):
        return state


class NoKernelRelaxation(RelaxationAlgorithm):
    name: ClassVar[str] = "no-kernel-relaxation"


class NanAfterOneSecond(MotionLaw):
    """S = V0 t until 1 s, then a kernel bug: NaN."""

    name: ClassVar[str] = "nan-after-one-second"

    def _displacement(self, t):
        return np.where(t > 1.0, np.nan, 0.02 * t)

    def _velocity(self, t):
        return np.where(t > 1.0, np.nan, np.full_like(t, 0.02))

    def _acceleration(self, t):
        return np.zeros_like(t)

    def _turning_points(self, t0, t1):
        return np.empty(0)


class CubicLaw(MotionLaw):
    """S = t^2 - t^3 [m]: at 1e200 s both terms overflow and their difference is NaN, a real
    overflow of the user's time, not a defect."""

    name: ClassVar[str] = "cubic-law"

    def _displacement(self, t):
        return t * t - t * t * t

    def _velocity(self, t):
        return 2.0 * t - 3.0 * t * t

    def _acceleration(self, t):
        return 2.0 - 6.0 * t

    def _turning_points(self, t0, t1):
        return np.array([x for x in (0.0, 2.0 / 3.0) if t0 <= x <= t1])


class NoKernelLaw(MotionLaw):
    name: ClassVar[str] = "no-kernel-law"


def _plugin():
    module = types.ModuleType("kernel_audit_plugin")
    provides = [
        Provides("viscosity", "nan-viscosity", f"{__name__}:NanViscosity", "test"),
        Provides("viscosity", "three-values", f"{__name__}:ThreeValuesViscosity", "test"),
        Provides("distribution", "nan-cdf", f"{__name__}:NanCdfDistribution", "test"),
        Provides("relaxation", "none-relaxation", f"{__name__}:NoneRelaxation", "test"),
        Provides("motion", "nan-after-one-second", f"{__name__}:NanAfterOneSecond", "test"),
    ]

    @hookimpl
    def solderpaste_register():
        return provides

    module.solderpaste_register = solderpaste_register
    return module


@pytest.fixture
def plugin(clean_registry):
    with registered(_plugin(), distribution="kernel-audit-plugin", version="0.3.1") as reg:
        yield reg


# -- viscosity --------------------------------------------------------------------------------
def test_a_nan_viscosity_kernel_is_a_plugin_error_naming_model_distribution_and_kernel(plugin):
    model = solderpaste.load("viscosity", "nan-viscosity")
    # Was nan under the default errors="raise".
    with pytest.raises(PluginError, match=r"relative_viscosity of viscosity 'nan-viscosity' "
                                          r"\(class .*NanViscosity, from distribution "
                                          r"'kernel-audit-plugin' 0\.3\.1\): its kernel "
                                          r"_log_relative_viscosity \(through the default "
                                          r"_relative_viscosity\) returned NaN at phi = 0\.3, "
                                          r"phi_m = 0\.6 \(1 of 1 values\)"):
        model.relative_viscosity(0.3, 0.6)
    with pytest.raises(PluginError, match=r"its kernel _log_relative_viscosity returned NaN at "
                                          r"phi = 0\.25.* \(2 of 3 values\)"):
        model.log_relative_viscosity([0.1, 0.25, 0.3], 0.6)


def test_a_nan_viscosity_kernel_fails_the_viscosity_curves_scene(plugin):
    scene = {"study": "viscosity-curves", "models": {"viscosity": ["nan-viscosity"]},
             "parameters": {"phi": {"start": 0.0, "stop": 0.5, "num": 6}, "phi_m": 0.6},
             "outputs": {"variables": ["relative_viscosity"]}}
    # Was an all-but-one NaN relative_viscosity, with no warning.
    with pytest.raises(PluginError, match="nan-viscosity.*returned NaN"):
        solderpaste.run(scene)


def test_errors_nan_is_about_phi_outside_the_domain_not_a_kernels_nan():
    # errors="nan" gives NaN where phi is outside the domain, and still refuses a NaN inside
    # it (a viscosity-curves scene runs with outside_domain = "nan" by default).
    with pytest.raises(PluginError, match=r"returned NaN at phi = 0\.3, phi_m = 0\.6 "
                                          r"\(1 of 2 values\)"):
        NanViscosity().relative_viscosity([0.1, 0.3, 0.7], 0.6, errors="nan")
    out = NanViscosity().relative_viscosity([0.1, 0.7], 0.6, errors="nan")
    assert out[0] == pytest.approx((1 - 0.1 / 0.6) ** -2, rel=1e-15) and np.isnan(out[1])
    # A model that declares may_be_undefined keeps its NaN there, and its DomainError under
    # errors="raise".
    out = DeclaredUndefinedViscosity().relative_viscosity([0.1, 0.3], 0.6, errors="nan")
    assert np.isnan(out[1]) and out[0] == pytest.approx((1 - 0.1 / 0.6) ** -2, rel=1e-15)
    with pytest.raises(DomainError, match="the model gives no value there at phi = 0.3"):
        DeclaredUndefinedViscosity().relative_viscosity(0.3, 0.6)


def test_a_viscosity_kernel_of_the_wrong_shape_is_a_plugin_error(plugin):
    model = solderpaste.load("viscosity", "three-values")
    # Was array([2.718, 7.389, 20.09]) for one phi.
    with pytest.raises(PluginError, match=r"viscosity 'three-values' \(class .*, from "
                                          r"distribution 'kernel-audit-plugin' 0\.3\.1\): its "
                                          r"kernel .* returned an array of shape \(3,\) for "
                                          r"phi of shape \(\)"):
        model.relative_viscosity(0.3, 0.6)
    # Under errors="nan" the in-domain part is checked too (was a raw numpy ValueError).
    with pytest.raises(PluginError, match=r"shape \(3,\) for phi of shape \(2,\)"):
        model.relative_viscosity([0.1, 0.2, 0.9, 0.95], 0.6, errors="nan")


# -- size distributions -----------------------------------------------------------------------
def test_a_nan_cdf_is_a_plugin_error_not_a_packing_of_equal_spheres(plugin):
    d = solderpaste.load("distribution", "nan-cdf")
    named = (r"distribution 'nan-cdf' \(class .*NanCdfDistribution, from distribution "
             r"'kernel-audit-plugin' 0\.3\.1\): its kernel _cdf")
    # Was [nan], 1e-06, and three radii of 1e-06.
    with pytest.raises(PluginError, match=named + r" returned NaN at r = 1\.5e-06 m, inside "
                                                  r"the support \[1e-06, 2e-06\] m"):
        d.cdf([1.5e-6])
    with pytest.raises(PluginError, match=named + " returned NaN at r = 1.5e-06 m"):
        d.ppf([0.5])
    with pytest.raises(PluginError, match=named):
        d.sample(3, np.random.default_rng(0))
    with pytest.raises(PluginError, match=r"its kernel _cdf \(through the default _sf, "
                                          r"1 - _cdf\) returned NaN"):
        d.sf(1.5e-6)


def test_a_nan_density_is_a_plugin_error_not_a_nan_mean():
    d = NanPdfDistribution()
    with pytest.raises(PluginError, match=r"its kernel _pdf returned NaN at r = 1\.5e-06 m"):
        d.pdf(1.5e-6)
    # The mean came from quadrature of the density: it was nan.
    with pytest.raises(PluginError, match="its kernel _pdf returned NaN at r = "):
        d.mean


def test_a_nan_quantile_kernel_is_a_plugin_error():
    with pytest.raises(PluginError, match=r"its kernel _ppf returned NaN at a probability "
                                          r"q = 0\.25 in \(0, 1\) \(2 of 2 values\)"):
        NanPpfDistribution().ppf([0.25, 0.5])


def test_the_bracket_of_an_unbounded_support_does_not_stop_at_a_nan_cdf():
    # The cdf is NaN beyond 1 um: growing the bracket from 0.8 um met it at 1.6 um, the
    # comparison with NaN ended the growth, and the bisection ran down to where the NaN
    # starts: ppf(0.9) was 1e-06 (with a good cdf, ln(10) um).
    d = UnboundedNanCdf()
    assert d.ppf(0.5) == pytest.approx(-1e-6 * np.log(0.5), rel=1e-14)  # found below 1 um
    with pytest.raises(PluginError, match=r"_cdf returned NaN at r = 1\.6e-06 m"):
        d.ppf(0.9)


# -- relaxation algorithms --------------------------------------------------------------------
def _start(boundary="walls"):
    return generate_collective(np.full(8, 1e-5), np.random.default_rng(1), boundary=boundary)


def test_a_relaxation_returning_none_is_a_plugin_error_naming_the_algorithm(plugin):
    algorithm = solderpaste.load("relaxation", "none-relaxation")
    # Was (None, history), and an AttributeError in the packing study.
    with pytest.raises(PluginError, match=r"relaxation 'none-relaxation' \(class "
                                          r".*NoneRelaxation, from distribution "
                                          r"'kernel-audit-plugin' 0\.3\.1\): _relax returned "
                                          r"NoneType \(None\), not the final PackingState"):
        algorithm.relax(_start(), np.random.default_rng(2))


def test_a_relaxation_returning_other_particles_or_another_boundary_is_a_plugin_error():
    with pytest.raises(PluginError, match=r"'dropping-relaxation'.*a PackingState of 7 "
                                          r"particles for a start of 8"):
        DroppingRelaxation().relax(_start(), np.random.default_rng(2))
    with pytest.raises(PluginError, match=r"'periodic-relaxation'.*boundary 'periodic' for a "
                                          r"start with boundary 'walls'"):
        PeriodicRelaxation().relax(_start(), np.random.default_rng(2))


def test_a_relaxation_that_never_finishes_its_history_is_a_plugin_error():
    with pytest.raises(PluginError, match=r"'unfinished-relaxation'.*without calling "
                                          r"recorder\.finish"):
        UnfinishedRelaxation().relax(_start(), np.random.default_rng(2))


# -- motion laws ------------------------------------------------------------------------------
def test_a_nan_motion_kernel_is_a_plugin_error_not_the_users_overflow(plugin):
    law = solderpaste.load("motion", "nan-after-one-second")
    assert law.displacement(0.5) == 0.01
    # Was ParameterError "t = 2.0 s is not allowed; the displacement overflows there".
    with pytest.raises(PluginError, match=r"displacement of motion 'nan-after-one-second' "
                                          r"\(class .*, from distribution "
                                          r"'kernel-audit-plugin' 0\.3\.1\): its kernel "
                                          r"_displacement returned NaN at t = 2\.0 s \(1 of 2 "
                                          r"values\)"):
        law.displacement([0.5, 2.0])
    with pytest.raises(PluginError, match="its kernel _velocity returned NaN at t = 3.0 s"):
        law.velocity(3.0)
    with pytest.raises(PluginError, match="pieces displacement.*_displacement returned NaN"):
        law.crossings(0.01, 0.0, 2.0)


def test_a_nan_that_follows_an_overflow_keeps_its_parameter_error_beside_a_kernels_nan():
    # t^2 - t^3 at 1e200 s: inf - inf = NaN after an overflow, the user's time.
    with pytest.raises(ParameterError, match=r"t = 1e\+200 s is not allowed; the displacement "
                                             r"overflows there") as caught:
        CubicLaw().displacement(1e200)
    assert not isinstance(caught.value, PluginError)
    assert CubicLaw().displacement(2.0) == -4.0
    # The same kernel's NaN without an overflow is the law's (was the same ParameterError).
    with pytest.raises(PluginError, match="_displacement returned NaN at t = 2.0 s"):
        NanAfterOneSecond().displacement(2.0)


def _no_kernel_classes():
    from solderpaste.core.flow_curve import FlowCurve
    from solderpaste.core.resistance import PairResistance

    class NoKernelResistance(PairResistance):
        name = "no-kernel-resistance"

    class NoKernelCurve(FlowCurve):
        name = "no-kernel-curve"

    return NoKernelResistance, NoKernelCurve


_NoKernelResistance, _NoKernelCurve = _no_kernel_classes()


# -- base kernels not implemented -------------------------------------------------------------
@pytest.mark.parametrize("call, message", [
    (lambda: NoKernelViscosity().relative_viscosity(0.3, 0.6),
     r"viscosity 'no-kernel' \(class .*NoKernelViscosity\) does not implement "
     r"_log_relative_viscosity\(self, phi, phi_m\), which every ViscosityModel must: return "
     r"ln eta_r"),
    (lambda: NoKernelDistribution().cdf(1e-6),
     r"distribution 'no-kernel-distribution' \(class .*NoKernelDistribution\) does not "
     r"implement _support\(self\), which every SizeDistribution must"),
    (lambda: SizeDistribution._pdf(NanCdfDistribution(), np.ones(1)),
     r"distribution 'nan-cdf' .* does not implement _pdf\(self, r\)"),
    (lambda: SizeDistribution._cdf(NanCdfDistribution(), np.ones(1)),
     r"does not implement _cdf\(self, r\), which every SizeDistribution must: return "
     r"P\(R <= r\)"),
    (lambda: NoKernelRelaxation().relax(_start(), np.random.default_rng(0)),
     r"relaxation 'no-kernel-relaxation' \(class .*NoKernelRelaxation\) does not implement "
     r"_relax\(self, state, rng, \*, tolerance, recorder\), which every RelaxationAlgorithm "
     r"must"),
    (lambda: NoKernelLaw().displacement(0.0),
     r"motion 'no-kernel-law' \(class .*NoKernelLaw\) does not implement "
     r"_displacement\(self, t\), which every MotionLaw must: return the displacement"),
    (lambda: NoKernelLaw().velocity(0.0), r"does not implement _velocity\(self, t\)"),
    (lambda: NoKernelLaw().acceleration(0.0), r"does not implement _acceleration\(self, t\)"),
    (lambda: NoKernelLaw().turning_points(0.0, 1.0),
     r"does not implement _turning_points\(self, t0, t1\), which every MotionLaw must"),
    (lambda: _NoKernelResistance()._squeeze(np.ones(1), np.ones(1)),
     r"resistance 'no-kernel-resistance' \(class .*NoKernelResistance\) does not implement "
     r"_squeeze\(self, xi, lam\), which every PairResistance must: return the dimensionless "
     r"resistance X11A"),
    (lambda: _NoKernelResistance()._shear(np.ones(1), np.ones(1)),
     r"does not implement _shear\(self, xi, lam\), which every PairResistance must"),
    (lambda: _NoKernelCurve()._shear_stress(np.ones(1)),
     r"flow-curve 'no-kernel-curve' \(class .*NoKernelCurve\) does not implement "
     r"_shear_stress\(self, rate\), which every FlowCurve must: return the shear stress"),
])
def test_a_base_kernel_left_unimplemented_names_the_class_and_what_to_implement(call, message):
    # Was a NotImplementedError with an empty message.
    with pytest.raises(NotImplementedError, match=message):
        call()
