"""The plugin registry: discovery through pluggy over the ``solderpaste`` entry-point group.

Listing what is installed imports only the small plugin modules that answer the
``solderpaste_register`` hook (they return descriptions); a model's own module is imported the
first time something asks for that model. A plugin that fails to import, raises in its hook, or
claims a name already taken is reported in one :class:`~solderpaste.core.errors.PluginWarning`
naming the entry point and its distribution, and every other plugin still works.

Plugins are told apart by distribution *and* entry-point name (``"DIST:NAME"``, the pluggy
plugin name), so two distributions may use the same entry-point name (``farris``, or even
``builtins``) and both load; only the models they register must have distinct names.
"""

from __future__ import annotations

import importlib
import inspect
import re
import sys
import threading
import warnings
from collections.abc import Iterable
from dataclasses import dataclass
from importlib import metadata
from typing import Any

import pluggy

from solderpaste.core import hookspecs
from solderpaste.core.errors import PluginError, PluginWarning, one_of

__all__ = ["KINDS", "PluginEntry", "Registry", "get_registry", "reset_registry"]

ENTRY_POINT_GROUP = "solderpaste"
BUILTIN_PLUGIN = "solderpaste.builtins"

#: The plugin families, each with the interface its implementations must subclass.
KINDS: dict[str, str] = {
    "distribution": "solderpaste.core.distribution:SizeDistribution",
    "relaxation": "solderpaste.core.relaxation:RelaxationAlgorithm",
    "viscosity": "solderpaste.core.viscosity:ViscosityModel",
    "motion": "solderpaste.core.motion:MotionLaw",
    "flow-curve": "solderpaste.core.flow_curve:FlowCurve",
    "resistance": "solderpaste.core.resistance:PairResistance",
    "study": "solderpaste.core.study:Study",
}

#: The kernels each family's interface calls and leaves to its implementations (the methods of
#: the interface that raise NotImplementedError): a class must override every one. Checked,
#: with the signatures, when a model is loaded (never when listing).
REQUIRED_KERNELS: dict[str, tuple[str, ...]] = {
    "distribution": ("_support", "_pdf", "_cdf"),
    "relaxation": ("_relax",),
    "viscosity": ("_log_relative_viscosity",),
    "motion": ("_displacement", "_velocity", "_acceleration", "_turning_points"),
    "flow-curve": ("_shear_stress",),
    "resistance": ("_squeeze", "_shear"),
    "study": ("run",),
}

#: The hooks with safe defaults each interface calls: their signatures are checked where a
#: class overrides them.
HOOKS: dict[str, tuple[str, ...]] = {
    "distribution": ("_sf", "_ppf", "_isf", "_atoms", "_breakpoints", "_partial_moment",
                     "_moment", "_sample", "_volume_weighted", "_positive_at_zero"),
    "relaxation": ("expected_sweeps", "unconverged_advice", "start_advice"),
    "viscosity": ("_relative_viscosity", "max_solid_fraction", "max_packing_from_density"),
    "motion": ("_inverse", "minimum_velocity", "passage_bound"),
    "flow-curve": ("_viscosity", "kinks"),
    "resistance": ("_error", "_gap_measure", "lubrication_limit"),
    "study": (),
}

_KEBAB = re.compile(r"^[a-z0-9]+(-[a-z0-9]+)*$")


@dataclass(frozen=True)
class PluginEntry:
    """One registered implementation, as listed by :func:`solderpaste.registry`."""

    kind: str
    name: str
    summary: str
    target: str
    plugin: str
    distribution: str
    version: str

    def load_class(self) -> type:
        """Import and return the implementation class (checked against its interface)."""
        return _import_target(self, _registry)


def _import_object(path: str) -> Any:
    module, _, attr = path.partition(":")
    obj = importlib.import_module(module)
    for part in attr.split("."):
        obj = getattr(obj, part)
    return obj


_class_cache: dict[PluginEntry, type] = {}


def _import_target(entry: PluginEntry, registry: Registry | None = None) -> type:
    """The class ``entry`` names, checked: a subclass of its family's interface, with the
    family's kernels implemented and callable as the interface calls them, and named by its
    registry key; else :class:`PluginError` naming the entry point and the distribution."""
    if entry in _class_cache:
        return _class_cache[entry]
    try:
        cls = _import_object(entry.target)
    except Exception as exc:  # a broken plugin must say which one it is
        raise PluginError(
            f"{entry.kind} {entry.name!r} from distribution {entry.distribution!r} "
            f"(entry point {entry.plugin!r}) could not be imported from {entry.target!r}: "
            f"{type(exc).__name__}: {exc}"
        ) from exc
    interface_path = KINDS[entry.kind]
    try:
        interface = _import_object(interface_path)
    except (ImportError, AttributeError):
        interface = None  # family interface not present in this version
    if interface is not None and not (isinstance(cls, type) and issubclass(cls, interface)):
        raise PluginError(
            f"{entry.kind} {entry.name!r} from distribution {entry.distribution!r}: "
            f"{entry.target!r} is not a subclass of {interface_path}."
        )
    if interface is not None:
        _check_kernels(entry, cls, interface)
    _check_name(entry, cls, registry)
    _class_cache[entry] = cls
    return cls


def _where(entry: PluginEntry) -> str:
    return (f"{entry.kind} {entry.name!r} from distribution {entry.distribution!r} (entry point "
            f"{entry.plugin!r}): class {entry.target!r}")


def _plain(sig: inspect.Signature) -> str:
    """A signature as the author writes it, without (string) annotations."""
    params = [p.replace(annotation=inspect.Parameter.empty) for p in sig.parameters.values()]
    return str(sig.replace(parameters=params, return_annotation=inspect.Signature.empty))


def _check_kernels(entry: PluginEntry, cls: type, interface: type) -> None:
    """Refuse, at load, a required kernel left unimplemented, or a kernel (or overridden hook)
    whose signature does not accept the arguments the interface passes: found otherwise only
    at first use, as a bare NotImplementedError or TypeError naming no plugin."""
    required = REQUIRED_KERNELS.get(entry.kind, ())
    for name in (*required, *HOOKS.get(entry.kind, ())):
        base = inspect.getattr_static(interface, name, None)
        if base is None:
            continue  # not in this version's interface
        own = inspect.getattr_static(cls, name)
        base_sig = inspect.signature(base)
        shown = f"def {name}{_plain(base_sig)}"
        if own is base:
            if name in required:
                raise PluginError(
                    f"{_where(entry)} does not implement {name}, a kernel every {entry.kind} "
                    f"must implement ({interface.__name__} calls it and has no default); add "
                    f"{shown}.")
            continue
        if isinstance(own, staticmethod):
            function, bound = own.__func__, False
        elif isinstance(own, classmethod):
            function, bound = own.__func__, True
        elif inspect.isfunction(own):
            function, bound = own, True
        elif isinstance(own, property) or not (callable(own) or hasattr(own, "__get__")):
            raise PluginError(f"{_where(entry)}: {name} is a {type(own).__name__}, not a "
                              f"method; {interface.__name__} calls it, as {shown}.")
        else:
            continue  # a callable or descriptor of its own making (partialmethod, a jit)
        try:
            sig = inspect.signature(function)
        except (TypeError, ValueError):
            continue  # a signature Python cannot read (a compiled function)
        # The interface passes its own parameters after self: positional ones positionally,
        # keyword-only ones by keyword (e.g. _relax(state, rng, *, tolerance, recorder)).
        passed = [p for p in list(base_sig.parameters.values())[1:]
                  if p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)]
        args = [p.name for p in passed if p.kind != p.KEYWORD_ONLY]
        kwargs = [p.name for p in passed if p.kind == p.KEYWORD_ONLY]
        try:
            sig.bind(*([cls] if bound else []), *args, **dict.fromkeys(kwargs))
        except TypeError as exc:
            call = ", ".join([*args, *(f"{k}=..." for k in kwargs)])
            raise PluginError(
                f"{_where(entry)}: {name}{_plain(sig)} cannot be called as "
                f"{interface.__name__} calls it, {name}({call}) ({exc}); define it as "
                f"{shown}.") from None


def _check_name(entry: PluginEntry, cls: type, registry: Registry | None) -> None:
    """Refuse a class whose ``name`` is not its registry key: datasets record ``cls.name``,
    and a name that loads nothing (or another model) cannot be run again. A class registered
    under a second key is allowed where its own name loads it, here or among the built-ins."""
    own = getattr(cls, "name", None)
    if own == entry.name:
        return
    known: list[tuple[str, str, str]] = []  # (kind, name, target)
    if registry is not None:
        known += [(e.kind, e.name, e.target) for e in registry._entries.values()]
    if isinstance(own, str) and own:
        known += _builtin_provides()
    for kind, name, target in known:
        if (kind, name) == (entry.kind, own) and _names_class(target, cls):
            return
    raise PluginError(
        f"{_where(entry)} has name = {own!r}, not its registry key {entry.name!r}; datasets "
        f"record the class's name and load the model by it again, so set name = "
        f"{entry.name!r} in the class (the same as in its Provides).")


def _names_class(target: str, cls: type) -> bool:
    """Whether ``target`` ("module:Class") is ``cls``, without importing anything new."""
    module, _, attr = target.partition(":")
    obj = sys.modules.get(module)
    for part in attr.split("."):
        obj = getattr(obj, part, None)
    return obj is cls


_builtins: list[tuple[str, str, str]] | None = None


def _builtin_provides() -> list[tuple[str, str, str]]:
    """The built-ins' (kind, name, target), which every installation of this version has."""
    global _builtins
    if _builtins is None:
        from solderpaste import builtins

        _builtins = [(p.kind, p.name, p.target) for p in builtins.solderpaste_register()]
    return _builtins


class Registry:
    """What is installed, by kind and name.

    Parameters
    ----------
    entry_points : iterable of importlib.metadata.EntryPoint, optional
        The entry points to load; by default those of the ``solderpaste`` group. Tests pass
        fakes here to prove that a broken plugin is reported and the others still work.
    extra_plugins : iterable of (module, name, distribution, version), optional
        Plugin objects registered directly, as :func:`solderpaste.testing.registered` does.
    """

    def __init__(self, entry_points: Iterable[Any] | None = None,
                 extra_plugins: Iterable[tuple[Any, str, str, str]] = ()) -> None:
        self._pm = pluggy.PluginManager(hookspecs.PROJECT)
        self._pm.add_hookspecs(hookspecs)
        self._origin: dict[str, tuple[str, str]] = {}
        self._entries: dict[tuple[str, str], PluginEntry] = {}
        if entry_points is None:
            entry_points = metadata.entry_points(group=ENTRY_POINT_GROUP)
        default = _is_default(entry_points)
        # The built-ins go first, so a plugin cannot take a built-in name by being found first
        # on disk; the order of the rest is the order of discovery.
        entry_points = sorted(entry_points, key=lambda ep: ep.value != BUILTIN_PLUGIN)
        self.extra_plugins = tuple(extra_plugins)
        seen_builtin = False
        for ep in entry_points:
            dist, version = _distribution_of(ep)
            try:
                module = ep.load()
            except Exception as exc:
                warnings.warn(
                    f"solderpaste plugin entry point {ep.name!r} ({ep.value}) from distribution "
                    f"{dist!r} failed to import and was skipped: {type(exc).__name__}: {exc}",
                    PluginWarning, stacklevel=2)
                continue
            seen_builtin = seen_builtin or getattr(module, "__name__", "") == BUILTIN_PLUGIN
            self._add_plugin(module, ep.name, dist, version, entry_point=True)
        if not seen_builtin and default:
            # Running from a source tree that was never installed: the built-ins still answer
            # through the same hook, so nothing downstream differs.
            from solderpaste import __version__, builtins

            self._add_plugin(builtins, "builtins", "solderpaste", __version__)
        for module, name, dist, version in self.extra_plugins:
            self._add_plugin(module, name, dist, version)

    def _add_plugin(self, module: Any, name: str, dist: str, version: str, *,
                    entry_point: bool = False) -> None:
        # The pluggy name is unique per distribution, so that two distributions may use the
        # same entry-point name; PluginEntry.plugin keeps the entry-point name itself.
        key = f"{dist}:{name}"
        where = f"solderpaste plugin entry point {name!r} from distribution {dist!r}"
        if self._pm.is_registered(module):
            # The same module twice: solderpaste.testing.registered() re-adding an installed
            # plugin keeps the installed entry quietly; a second entry point naming a module
            # already registered under another one is said.
            first = self._pm.get_name(module)
            if entry_point and first != key:
                first_dist, _, first_name = (first or "").partition(":")
                label = getattr(module, "__name__", repr(module))
                warnings.warn(f"{where} names the plugin module {label!r}, already registered "
                              f"by entry point {first_name!r} from distribution "
                              f"{first_dist!r}; skipped (its models stay listed under the "
                              "first).", PluginWarning, stacklevel=3)
            return
        if key in self._origin:
            warnings.warn(f"{where} is registered twice (two plugin modules with the same "
                          "entry-point name in one distribution); the second was skipped. "
                          "Give each plugin module its own entry-point name.", PluginWarning,
                          stacklevel=3)
            return
        try:
            self._pm.register(module, name=key)
        except Exception as exc:  # pluggy validation of the hook implementations
            warnings.warn(f"{where} could not be registered and was skipped: {exc}",
                          PluginWarning, stacklevel=3)
            return
        self._origin[key] = (dist, version)
        impls = [i for i in self._pm.hook.solderpaste_register.get_hookimpls()
                 if i.plugin_name == key]
        for impl in impls:
            try:
                provided = impl.function()
            except Exception as exc:
                warnings.warn(f"solderpaste plugin entry point {name!r} from distribution "
                              f"{dist!r} raised in solderpaste_register and was skipped: "
                              f"{type(exc).__name__}: {exc}", PluginWarning, stacklevel=3)
                continue
            if provided is None:
                provided = []
            if isinstance(provided, hookspecs.Provides) or not isinstance(provided,
                                                                         (list, tuple)):
                # One Provides is a tuple too: iterated, it gave a warning per field.
                what = ("a single Provides" if isinstance(provided, hookspecs.Provides)
                        else f"{type(provided).__name__} {provided!r}"[:120])
                warnings.warn(f"{where}: solderpaste_register returned {what}; return a list "
                              "of Provides (e.g. [Provides(kind, name, target, summary)]). "
                              "Nothing of it was registered.", PluginWarning, stacklevel=3)
                continue
            for item in provided:
                self._add_entry(item, name, dist, version)

    def _add_entry(self, item: Any, plugin: str, dist: str, version: str) -> None:
        try:
            if isinstance(item, dict):
                item = hookspecs.Provides(**item)
            kind, key, target, summary = item
        except Exception:
            warnings.warn(f"solderpaste plugin entry point {plugin!r} from distribution {dist!r} "
                          f"returned {item!r}, which is not a Provides(kind, name, target, "
                          "summary); ignored.", PluginWarning, stacklevel=4)
            return
        where = f"solderpaste plugin entry point {plugin!r} from distribution {dist!r}"
        if kind not in KINDS:
            warnings.warn(f"{where} registers {key!r} under unknown kind {kind!r}; ignored "
                          f"({one_of(kind, KINDS)})", PluginWarning, stacklevel=4)
            return
        if not isinstance(key, str) or not _KEBAB.match(key):
            warnings.warn(f"{where} registers {kind} name {key!r}, which is not kebab-case "
                          "(lower-case words joined by '-'); ignored.", PluginWarning, stacklevel=4)
            return
        taken = self._entries.get((kind, key))
        if taken is not None:
            warnings.warn(f"{where} registers {kind} {key!r}, a name already taken by entry "
                          f"point {taken.plugin!r} from distribution {taken.distribution!r}; "
                          "the new one is ignored.", PluginWarning, stacklevel=4)
            return
        self._entries[(kind, key)] = PluginEntry(kind, key, str(summary), str(target), plugin,
                                                 dist, version)

    # -- queries -----------------------------------------------------------------------------
    def entries(self, kind: str | None = None) -> list[PluginEntry]:
        """Every registered implementation (of one ``kind``), sorted by kind and name."""
        if kind is not None and kind not in KINDS:
            raise PluginError(f"unknown kind {kind!r}; {one_of(kind, KINDS)}")
        found = [e for e in self._entries.values() if kind is None or e.kind == kind]
        return sorted(found, key=lambda e: (e.kind, e.name))

    def names(self, kind: str) -> list[str]:
        """The names of the installed entries of ``kind``, in :meth:`entries`' order."""
        return [e.name for e in self.entries(kind)]

    def get(self, kind: str, name: str) -> PluginEntry:
        """The entry for ``kind``/``name``, or :class:`PluginError` listing the valid names."""
        if kind not in KINDS:
            raise PluginError(f"unknown kind {kind!r}; {one_of(kind, KINDS)}")
        try:
            return self._entries[(kind, name)]
        except KeyError:
            raise PluginError(f"unknown {kind} {name!r}; {one_of(name, self.names(kind))}") from None

    def load_class(self, kind: str, name: str) -> type:
        """Import and return the class of ``kind``/``name``, checked against its interface
        (:class:`PluginError` for an unknown name, as :meth:`get`)."""
        return _import_target(self.get(kind, name), self)

    def load(self, kind: str, name: str, /, **params: Any) -> Any:
        """An instance of ``kind``/``name`` with validated parameters."""
        return self.load_class(kind, name)(**params)


def _distribution_of(ep: Any) -> tuple[str, str]:
    dist = getattr(ep, "dist", None)
    if dist is None:
        return "unknown", "unknown"
    return dist.metadata["Name"] or dist.name, dist.version


def _is_default(entry_points: Any) -> bool:
    return isinstance(entry_points, metadata.EntryPoints)


_lock = threading.Lock()
_registry: Registry | None = None


def get_registry() -> Registry:
    """The process-wide registry, built on first use."""
    global _registry
    with _lock:
        if _registry is None:
            _registry = Registry()
        return _registry


def reset_registry(registry: Registry | None = None) -> None:
    """Forget the process-wide registry (or install ``registry``); for tests and notebooks."""
    global _registry
    with _lock:
        _registry = registry
    _class_cache.clear()
