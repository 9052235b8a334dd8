"""The base class of every pluggable model: declared parameters, validation, provenance."""

from __future__ import annotations

import json
from typing import Any, ClassVar

from solderpaste.core.errors import ParameterError, did_you_mean
from solderpaste.core.parameters import Parameter

__all__ = ["Model"]


def _rebuild(cls: type, params: dict[str, Any]) -> Model:
    return cls(**params)


def _check_shadowing(cls: type) -> None:
    """Refuse a parameter that ``self.<name>`` cannot read (``__getattr__`` only runs where
    ordinary lookup fails), unless the class declares it in ``shadowed_parameters``."""
    names = [getattr(p, "name", None) for p in cls.parameters]
    declared = cls.shadowed_parameters
    if isinstance(declared, str) or not all(isinstance(d, str) for d in declared):
        raise TypeError(f"{cls.__qualname__}.shadowed_parameters = {declared!r} must be a tuple "
                        "of parameter names (strings).")
    if "shadowed_parameters" in vars(cls):
        stray = [d for d in declared if d not in names]
        if stray:
            raise TypeError(f"{cls.__qualname__}.shadowed_parameters names "
                            f"{', '.join(map(repr, stray))}, which "
                            f"{'is' if len(stray) == 1 else 'are'} not among its "
                            f"parameters ({', '.join(map(repr, names)) or 'none'}).")
    for name in names:
        if not isinstance(name, str) or name in declared:
            continue
        owners = [k for k in cls.__mro__ if name in vars(k)]
        if not owners:
            continue
        owner = owners[-1]  # where the name comes from: the interface, for an override
        what = type(vars(owner)[name]).__name__
        what = {"function": "a method", "property": "a property"}.get(what, f"a {what}")
        raise TypeError(
            f"{cls.__qualname__}: parameter {name!r} has the name of {owner.__qualname__}."
            f"{name} ({what}), so self.{name} reads that, not the parameter's value. Rename "
            f"the parameter, or read it as self._params[{name!r}] in the class (and as "
            f"model.params[{name!r}] outside) and declare it: shadowed_parameters = "
            f"({name!r},).")


def plugin_origin(model: Any) -> str:
    """Where the class of ``model`` (an instance or a class) comes from, for the messages
    that blame a kernel: ``"class my_plugin.models.NanModel, from distribution 'my-plugin'
    1.0"``.

    The distribution is the one the process-wide registry lists for the class; where the
    class is registered under no entry (made in a session, not loaded by name), only its
    module and name are given.
    """
    cls = model if isinstance(model, type) else type(model)
    label = f"class {cls.__module__}.{cls.__qualname__}"
    try:
        from solderpaste.core import registry

        target = f"{cls.__module__}:{cls.__qualname__}"
        for entry in registry.get_registry().entries(getattr(cls, "kind", "") or None):
            if entry.target == target or registry._class_cache.get(entry) is cls:
                return f"{label}, from distribution {entry.distribution!r} {entry.version}"
    except Exception:  # an error message must not fail for want of a registry
        pass
    return label



class Model:
    """A named, parametrised model: the common base of every plugin family.

    Subclasses set the class variables ``kind``, ``name`` (the kebab-case registry key),
    ``summary`` (one line), ``references`` and ``parameters`` (a tuple of
    :class:`~solderpaste.core.parameters.Parameter`). Instances are immutable; parameters are
    given as keywords, validated on construction and readable as attributes
    (``model.fractions``) and as :attr:`params`.

    A parameter named like an attribute of the class or of its family's interface (``mean`` of
    a size distribution, ``acceleration`` of a motion law, ``name``, ``params``) cannot be read
    as an attribute: the attribute wins. Such a class is refused with a :class:`TypeError` when
    it is defined, unless it lists the parameter in ``shadowed_parameters``, saying that it
    reads the value as ``self._params[...]`` (the built-in ``normal`` distribution does, for
    its ``mean`` and ``std``).
    """

    kind: ClassVar[str] = ""
    name: ClassVar[str] = ""
    summary: ClassVar[str] = ""
    references: ClassVar[tuple[str, ...]] = ()
    parameters: ClassVar[tuple[Parameter, ...]] = ()
    #: Parameters whose names the class knowingly gives to another attribute (a property or
    #: method of the interface): read as ``self._params[name]``, never ``self.<name>``.
    shadowed_parameters: ClassVar[tuple[str, ...]] = ()

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        _check_shadowing(cls)

    def __init__(self, **params: Any) -> None:
        specs = {p.name: p for p in self.parameters}
        for key in params:
            if key not in specs:
                valid = ", ".join(sorted(specs)) or "none"
                raise ParameterError(
                    f"{self._owner()}: unknown parameter {key!r}; valid parameters are {valid}."
                    + did_you_mean(key, specs)
                )
        values = {}
        for spec in self.parameters:
            values[spec.name] = spec.validate(params.get(spec.name, spec.default), self._owner())
        object.__setattr__(self, "_params", values)
        self._check_parameters()

    def _check_parameters(self) -> None:
        """Cross-parameter checks; raise :class:`ParameterError`. Override when needed."""

    @classmethod
    def _owner(cls) -> str:
        return f"{cls.kind or 'model'} {cls.name!r}" if cls.name else cls.__name__

    def _kernel_owner(self) -> str:
        """The model and where its class comes from, for the messages that blame a kernel."""
        return f"{self._owner()} ({plugin_origin(self)})"

    def _missing_kernel(self, signature: str, what: str) -> str:
        """The message of a base kernel left unimplemented: which class, which method
        (``signature``), and ``what`` it must do, naming the family's interface (the base
        right below :class:`Model`)."""
        mro = type(self).__mro__
        interface = mro[mro.index(Model) - 1].__name__
        return (f"{self._kernel_owner()} does not implement {signature}, which every "
                f"{interface} must: {what}.")

    def __getattr__(self, item: str) -> Any:
        params = self.__dict__.get("_params")
        if params is not None and item in params:
            return params[item]
        raise AttributeError(f"{type(self).__name__!s} has no attribute {item!r}")

    def __setattr__(self, key: str, value: Any) -> None:
        raise AttributeError(f"{self._owner()} is immutable; build a new one with other parameters")

    @property
    def params(self) -> dict[str, Any]:
        """The validated parameter values, by name."""
        return dict(self._params)

    def replace(self, **changes: Any) -> Model:
        """A copy with some parameters changed (validated again)."""
        return type(self)(**{**self._params, **changes})

    def to_attrs(self) -> dict[str, str]:
        """Provenance attributes: kind, name and the parameters as JSON."""
        return {
            "model_kind": self.kind,
            "model_name": self.name,
            "model_parameters": json.dumps(self._params, sort_keys=True),
        }

    def __reduce__(self):  # pickled by class and parameters, so executors can ship models
        return _rebuild, (type(self), self._params)

    def __eq__(self, other: object) -> bool:
        return type(other) is type(self) and other._params == self._params  # type: ignore[attr-defined]

    def __hash__(self) -> int:
        return hash((type(self), tuple(sorted(self._params.items()))))

    def __repr__(self) -> str:
        args = ", ".join(f"{k}={v!r}" for k, v in self._params.items())
        return f"{type(self).__name__}({args})"
