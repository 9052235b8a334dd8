"""What a plugin author is told, and when: parameters shadowed by the interface (refused when the
class is defined), kernels missing or declared with the wrong signature (refused at load), a
class named other than its registry key, a hook returning one Provides, and units outside the
table of conversions (audit of plugin authoring, defects 1, 5, 8, 11 and 12a)."""

from __future__ import annotations

import inspect
import subprocess
import sys
import warnings

import numpy as np
import pytest

import solderpaste
from solderpaste.core.distribution import SizeDistribution
from solderpaste.core.errors import ParameterError, PluginError, PluginWarning
from solderpaste.core.hookspecs import Provides
from solderpaste.core.motion import MotionLaw
from solderpaste.core.parameters import Parameter
from solderpaste.core.registry import HOOKS, KINDS, REQUIRED_KERNELS, Registry
from solderpaste.core.relaxation import RelaxationAlgorithm
from solderpaste.core.units import declared_unit_problem
from solderpaste.core.viscosity import ViscosityModel
from solderpaste.testing import registered

from fake_plugins import FakeEntryPoint, plugin_module

DIST = "solderpaste-authoring"


def _provide(kind, name, cls):
    return Provides(kind, name, f"{__name__}:{cls.__name__}", "for a test")


def _load(kind, name, cls):
    """Load ``cls`` registered as ``kind``/``name`` by a plugin of distribution DIST (listed
    first: listing imports and checks nothing)."""
    with registered(plugin_module("authoring_plugin", [_provide(kind, name, cls)]),
                    name="authoring", distribution=DIST, version="0.1"):
        assert name in [e.name for e in solderpaste.registry(kind)]
        return solderpaste.load(kind, name)


# -- 1: a parameter named like an attribute of the interface ---------------------------------
@pytest.mark.parametrize("interface, name, attribute", [
    (MotionLaw, "acceleration", "MotionLaw.acceleration (a method)"),
    (SizeDistribution, "mean", "SizeDistribution.mean (a property)"),
    (SizeDistribution, "support", "SizeDistribution.support (a property)"),
    (RelaxationAlgorithm, "boundaries", "RelaxationAlgorithm.boundaries (a tuple)"),
    (ViscosityModel, "name", "Model.name (a str)"),
    (ViscosityModel, "params", "Model.params (a property)"),
])
def test_a_parameter_the_attribute_would_hide_is_refused_when_the_class_is_defined(
        interface, name, attribute):
    # Model.__getattr__ runs only where ordinary lookup fails: self.acceleration was the
    # method (TypeError: float / method), self.mean of a triangle the property (RecursionError).
    with pytest.raises(TypeError) as info:
        type("Shadowing", (interface,), {"parameters": (Parameter(name, 1.0, "m"),)})
    message = str(info.value)
    assert message.startswith("Shadowing: parameter ")
    assert f"{name!r} has the name of {attribute}" in message
    assert f"self._params[{name!r}]" in message and f"model.params[{name!r}]" in message
    assert f"shadowed_parameters = ({name!r},)" in message


class Triangular(SizeDistribution):
    """Triangular radii on [mean - width, mean + width]: ``mean`` knowingly shadowed."""

    name = "authoring-triangular"
    parameters = (Parameter("mean", 15e-6, "m", "centre radius", low=0.0, low_inclusive=False),
                  Parameter("width", 5e-6, "m", "half width", low=0.0, low_inclusive=False))
    shadowed_parameters = ("mean",)

    def _support(self):
        return self._params["mean"] - self.width, self._params["mean"] + self.width

    def _pdf(self, r):
        return np.maximum(0.0, 1 - np.abs(r - self._params["mean"]) / self.width) / self.width

    def _cdf(self, r):
        z = (r - self._params["mean"]) / self.width
        return np.where(z < 0, 0.5 * (1 + z) ** 2, 1 - 0.5 * (1 - z) ** 2)


def test_a_declared_shadow_is_read_through_params_and_the_rest_as_attributes(clean_registry):
    d = _load("distribution", "authoring-triangular", Triangular)
    assert d.params["mean"] == 15e-6 and d.width == 5e-6  # the attribute the docs promise
    assert d.cdf(15e-6) == 0.5  # was a RecursionError through self.mean
    assert d.ppf(0.125) == pytest.approx(12.5e-6, rel=1e-12)  # (1 + z)^2 / 2 = 1/8: z = -1/2


def test_a_declared_shadow_that_is_no_parameter_is_refused():
    with pytest.raises(TypeError, match=r"Typo\.shadowed_parameters names 'means', which is "
                                        r"not among its parameters \('mean', 'width'\)"):
        type("Typo", (Triangular,), {"shadowed_parameters": ("means",)})


def test_a_subclass_inherits_the_declaration_of_its_base():
    class Narrow(Triangular):
        name = "authoring-narrow"

    assert Narrow(width=1e-6).params["mean"] == 15e-6


def _builtin_classes():
    return [e.load_class() for e in solderpaste.registry() if e.distribution == "solderpaste"
            and e.kind != "study"]


def test_every_builtin_declares_exactly_the_parameters_it_shadows():
    declared = {}
    for cls in _builtin_classes():
        names = [p.name for p in cls.parameters]
        hidden = {n for n in names if any(n in vars(k) for k in cls.__mro__)}
        assert set(cls.shadowed_parameters) == hidden, cls
        if hidden:
            declared[cls.name] = tuple(sorted(hidden))
    assert declared["normal"] == declared["lognormal"] == ("mean", "std")
    assert declared["newtonian"] == ("viscosity",)
    assert declared["casson"] == declared["herschel-bulkley"] == ("yield_stress",)
    assert declared["cross"] == declared["carreau"] == ("zero_shear_viscosity",)


def test_every_builtin_parameter_not_declared_shadowed_reads_as_an_attribute():
    checked = 0
    for cls in _builtin_classes():
        try:
            model = cls()
        except ParameterError:
            continue  # no defaults for a required parameter
        for spec in cls.parameters:
            if spec.name not in cls.shadowed_parameters:
                assert getattr(model, spec.name) == model.params[spec.name], (cls, spec.name)
                checked += 1
    assert checked > 100


# -- 5: kernels checked at load ---------------------------------------------------------------
class NoKernel(ViscosityModel):
    name = "authoring-no-kernel"


class OneArgumentKernel(ViscosityModel):
    name = "authoring-one-argument"

    def _log_relative_viscosity(self, phi):
        return 2.5 * phi


class StaticKernel(ViscosityModel):
    name = "authoring-static"
    uses_max_packing = False

    @staticmethod
    def _log_relative_viscosity(phi, phi_m, *extra):
        return 2.5 * phi


class StillLaw(MotionLaw):
    """Every kernel but _turning_points."""

    name = "authoring-still"

    def _displacement(self, t):
        return np.zeros_like(t)

    _velocity = _acceleration = _displacement


class PositionalRelaxation(RelaxationAlgorithm):
    name = "authoring-positional"

    def _relax(self, state, rng):
        return state


class OneArgumentSample(Triangular):
    name = "authoring-one-argument-sample"

    def _sample(self, n):
        return np.full(n, 15e-6)


@pytest.mark.parametrize("kind, cls, needs", [
    ("viscosity", NoKernel, "does not implement _log_relative_viscosity, a kernel every "
                            "viscosity must implement (ViscosityModel calls it and has no "
                            "default); add def _log_relative_viscosity(self, phi, phi_m)."),
    ("motion", StillLaw, "does not implement _turning_points, a kernel every motion must "
                         "implement (MotionLaw calls it and has no default); add def "
                         "_turning_points(self, t0, t1)."),
    ("viscosity", OneArgumentKernel,
     ": _log_relative_viscosity(self, phi) cannot be called as ViscosityModel calls it, "
     "_log_relative_viscosity(phi, phi_m) (too many positional arguments); define it as def "
     "_log_relative_viscosity(self, phi, phi_m)."),
    ("relaxation", PositionalRelaxation,
     ": _relax(self, state, rng) cannot be called as RelaxationAlgorithm calls it, "
     "_relax(state, rng, tolerance=..., recorder=...) (got an unexpected keyword argument "
     "'tolerance'); define it as def _relax(self, state, rng, *, tolerance, recorder)."),
    ("distribution", OneArgumentSample,
     ": _sample(self, n) cannot be called as SizeDistribution calls it, _sample(n, rng)"),
])
def test_a_kernel_missing_or_with_the_wrong_signature_is_refused_at_load_naming_the_plugin(
        clean_registry, kind, cls, needs):
    # Was a bare NotImplementedError or "takes 2 positional arguments but 3 were given" at the
    # first use, naming no plugin.
    key = cls.name
    with pytest.raises(PluginError) as info:
        _load(kind, key, cls)
    message = str(info.value)
    assert message.startswith(f"{kind} {key!r} from distribution {DIST!r} (entry point "
                              f"'authoring'): class '{__name__}:{cls.__name__}'")
    assert needs in message


class PropertySupport(Triangular):
    name = "authoring-property-support"

    @property
    def _support(self):
        return (10e-6, 20e-6)


def test_a_kernel_that_is_a_property_is_refused_at_load(clean_registry):
    with pytest.raises(PluginError, match=r"_support is a property, not a method; "
                                          r"SizeDistribution calls it, as def _support\(self\)"):
        _load("distribution", PropertySupport.name, PropertySupport)


def test_a_static_kernel_with_extra_optional_arguments_loads(clean_registry):
    assert _load("viscosity", "authoring-static", StaticKernel).log_relative_viscosity(0.2) \
        == 0.5


def test_the_required_kernels_are_those_the_interfaces_leave_unimplemented():
    for kind, path in KINDS.items():
        module, _, attr = path.partition(":")
        interface = getattr(__import__(module, fromlist=[attr]), attr)
        unimplemented = set(getattr(interface, "__abstractmethods__", ())) | {
            name for name, value in vars(interface).items() if inspect.isfunction(value)
            and "raise NotImplementedError" in inspect.getsource(value)}
        assert set(REQUIRED_KERNELS[kind]) == unimplemented, kind
        for hook in HOOKS[kind]:
            assert inspect.isfunction(vars(interface).get(hook)), (kind, hook)


def test_listing_still_imports_no_model_module():
    # The kernel checks need the interfaces and the classes: they run at load only.
    heavy = ["numpy", "solderpaste.core.viscosity", "solderpaste.core.distribution",
             "solderpaste.core.motion", "solderpaste.core.relaxation",
             "solderpaste.viscosity.closed_form", "solderpaste.distributions.parametric",
             "solderpaste.rheology.flow_curves", "solderpaste.squeegee.motion"]
    code = ("import sys\nfrom solderpaste.cli import main\nmain(['list'])\n"
            f"print('LOADED', [m for m in {heavy!r} if m in sys.modules])\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert "LOADED []" in out.stdout, out.stdout


# -- 11: the class's name is its registry key -------------------------------------------------
class Misnamed(ViscosityModel):
    name = "something-else"

    def _log_relative_viscosity(self, phi, phi_m):
        return 2.5 * phi


def test_a_class_named_other_than_its_registry_key_is_refused_at_load(clean_registry):
    # It loaded, and to_attrs() recorded model_name 'something-else', which loads nothing.
    with pytest.raises(PluginError, match=r"viscosity 'authoring-misnamed' from distribution "
                                          r"'solderpaste-authoring' .* has name = "
                                          r"'something-else', not its registry key "
                                          r"'authoring-misnamed'.*set name = "
                                          r"'authoring-misnamed' in the class"):
        _load("viscosity", "authoring-misnamed", Misnamed)


def test_a_builtin_class_under_a_second_key_still_loads_and_records_a_name_that_loads(
        clean_registry):
    alias = plugin_module("alias", [Provides(
        "viscosity", "mooney-alias", "solderpaste.viscosity.closed_form:MooneyModel", "")])
    reg = Registry(entry_points=[FakeEntryPoint("alias", obj=alias)])  # no built-ins here
    model = reg.load("viscosity", "mooney-alias")
    assert model.to_attrs()["model_name"] == "mooney"
    assert solderpaste.load("viscosity", "mooney") == model


# -- 12a: a hook returning one Provides -------------------------------------------------------
@pytest.mark.parametrize("returned, what", [
    (Provides("viscosity", "one-model", "a:B", ""), "a single Provides"),
    ({"kind": "viscosity", "name": "one-model", "target": "a:B"}, "dict"),
    ("viscosity", "str 'viscosity'"),
])
def test_a_hook_returning_no_list_is_one_warning_saying_to_return_a_list(returned, what):
    # A Provides is a tuple: iterated, it gave four warnings, one per field.
    with warnings.catch_warnings(record=True) as record:
        warnings.simplefilter("always")
        reg = Registry(entry_points=[FakeEntryPoint("single", plugin_module("single", returned),
                                                    dist="single-dist")])
    assert len(record) == 1 and record[0].category is PluginWarning
    message = str(record[0].message)
    assert "entry point 'single' from distribution 'single-dist'" in message
    assert f"returned {what}" in message and "return a list of Provides" in message
    assert reg.entries() == []


def test_a_hook_returning_a_tuple_of_provides_is_accepted():
    provides = (Provides("viscosity", "tuple-model", "a:B", ""),)
    reg = Registry(entry_points=[FakeEntryPoint("tuple", plugin_module("tuple", provides))])
    assert reg.names("viscosity") == ["tuple-model"]


# -- 8: units ---------------------------------------------------------------------------------
@pytest.mark.parametrize("units", ["kg", "m2", "J", "W/m/K", "F/m", "W m-1 K-1"])
def test_a_unit_outside_the_table_is_accepted_as_itself(units):
    # "1 kg" was refused with "give a number in kg" after promising "a string with a unit".
    spec = Parameter("quantity", 1.0, units, low=0.0)
    assert spec.validate(f"2.5 {units}", "plugin model") == 2.5
    assert spec.validate("2.5", "plugin model") == 2.5
    assert spec.allowed().endswith(f"in {units} (or a string with the unit, '1 {units}')")
    with pytest.raises(ParameterError, match=rf"'quantity' = '2\.5 g' has unit 'g', which is "
                                             rf"not a unit of {units} solderpaste converts; "
                                             rf"give the value in {units} \('1 {units}'\)"):
        spec.validate("2.5 g", "plugin model")


def test_a_spelling_of_a_table_unit_converts_like_the_unit():
    # "s-1" is UDUNITS for 1/s: declared so, it was not convertible at all.
    spec = Parameter("rate", 1.0, "s-1")
    assert spec.validate("3 1/s", "plugin") == spec.validate("3 s-1", "plugin") == 3.0
    assert Parameter("a", 1.0, "m/s^2").validate("5 mm/s2", "plugin") == 0.005
    assert "e.g. '1 m/s^2'" in Parameter("a", 1.0, "m/s^2").allowed()


@pytest.mark.parametrize("units, says", [
    ("furlongs", "'furlongs' is not one of the symbols"),
    ("mm", "is not the SI unit; declare 'm'"),
    ("cP", "declare 'Pa s'"),
    ("deg", "declare 'rad'"),
    ("g/m3", "'g' is not one of the symbols"),
    ("m/", "an empty factor"),
])
def test_a_unit_that_is_not_coherent_si_is_refused_when_declared(units, says):
    with pytest.raises(ValueError, match=r"Parameter 'length': units = ") as info:
        Parameter("length", 1.0, units)
    assert says in str(info.value)


def test_every_unit_the_builtins_declare_is_accepted():
    specs = [p for cls in _builtin_classes() for p in cls.parameters]
    specs += [p for e in solderpaste.registry("study") for p in e.load_class().parameters]
    units = {p.units for p in specs}
    assert {"m", "m/s", "Pa s", "percent", "F/m", "kg/m3", "1"} <= units
    assert [u for u in units if declared_unit_problem(u) is not None] == []


