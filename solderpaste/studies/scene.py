"""Scenes: a TOML file (or the equivalent dict) naming a study, its models, parameters and
outputs.

.. code-block:: toml

    study = "viscosity-curves"
    seed = 0
    seeding = "keyed"
    title = "Figure 6.2: comparison of viscosity models"

    [models]
    viscosity = ["mooney", {name = "modified-n", n = 1.5}, {name = "sengun", phi_m = 0.524}]

    [parameters]
    phi = {start = 0.0, stop = 0.59, num = 60}
    phi_m = 0.6

    [outputs]
    variables = ["relative_viscosity"]
    plots = ["curves"]

A parameter is a scalar, a list, or a ``{start, stop, num}`` grid (``spacing = "log"`` for a
geometric one); each list or grid of a sweepable parameter becomes a dimension of the Dataset,
so its values must differ (after conversion to SI units). Everything is validated before any
work starts; an unknown study, model, parameter or output is refused with the valid ones
listed and a did-you-mean suggestion, a sweep that repeats a value with the value named, a
swept model parameter whose name the study's Dataset uses already (an output, a dimension)
with the name and what holds it. ``seeding`` (``"keyed"``, the default, or ``"positional"``)
says how ``seed`` becomes each sweep point's random stream (:mod:`solderpaste.core.random`).
"""

from __future__ import annotations

import math
import numbers
import os
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from solderpaste.core.errors import ParameterError, SceneError, did_you_mean, one_of
from solderpaste.core.parameters import Parameter
from solderpaste.core.random import DEFAULT_SEEDING, SEEDINGS

__all__ = ["ModelChoice", "Scene", "Sweep", "load_scene", "MAX_SWEEP_POINTS"]

TOP_LEVEL_KEYS = ("study", "seed", "seeding", "title", "models", "parameters", "outputs")
OUTPUT_KEYS = ("variables", "plots")
#: Refuse scenes whose sweeps would have more points than this, before any work starts.
MAX_SWEEP_POINTS = 10**6
MAX_GRID_NUM = 10**8


@dataclass(frozen=True)
class Sweep:
    """A list or grid of values for one parameter: a dimension of the Dataset."""

    values: tuple[Any, ...]
    spec: Any = None  # the scene's own form ({start, stop, num} or the list), for provenance

    def __len__(self) -> int:
        return len(self.values)


@dataclass(frozen=True)
class ModelChoice:
    """One model named in a scene: its kind, registry name, parameters and study options."""

    kind: str
    name: str
    params: dict[str, Any] = field(default_factory=dict)
    options: dict[str, Any] = field(default_factory=dict)

    @property
    def sweeps(self) -> dict[str, Sweep]:
        return {k: v for k, v in self.params.items() if isinstance(v, Sweep)}

    def label(self) -> str:
        """The choice's label: its ``label`` option, else the model's name with its fixed
        (unswept) parameters, ``"name(k=v, ...)"``."""
        if self.options.get("label"):
            return str(self.options["label"])
        fixed = {k: v for k, v in self.params.items() if not isinstance(v, Sweep)}
        if not fixed:
            return self.name
        inner = ", ".join(f"{k}={_fmt(v)}" for k, v in sorted(fixed.items()))
        return f"{self.name}({inner})"

    def points(self) -> list[dict[str, Any]]:
        """Every combination of this model's swept parameters (grid order, last fastest)."""
        fixed = {k: v for k, v in self.params.items() if not isinstance(v, Sweep)}
        combos: list[dict[str, Any]] = [dict(fixed)]
        for key, sweep in self.sweeps.items():
            combos = [{**c, key: v} for c in combos for v in sweep.values]
        return combos


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:g}"
    if isinstance(v, (list, tuple)):
        return "[" + ",".join(_fmt(x) for x in v) + "]"
    return str(v)


@dataclass(frozen=True)
class Scene:
    """A validated scene."""

    study: str
    seed: int
    title: str | None
    models: dict[str, list[ModelChoice]]
    parameters: dict[str, Any]
    outputs: tuple[str, ...]
    plots: tuple[str, ...]
    source: dict[str, Any]  # the scene as given (normalised to plain data): provenance
    #: How the seed becomes per-point streams: "keyed" (from each point's coordinates) or
    #: "positional" (point i gets child i; archives written before seeding was recorded).
    seeding: str = DEFAULT_SEEDING

    def parameter(self, name: str) -> Any:
        """The study parameter ``name`` as given: a value or a :class:`Sweep`."""
        return self.parameters[name]

    def values(self, name: str) -> tuple[Any, ...]:
        """A parameter's values as a tuple (one element for a scalar)."""
        v = self.parameters[name]
        return v.values if isinstance(v, Sweep) else (v,)

    def is_sweep(self, name: str) -> bool:
        """Whether the study parameter ``name`` is swept (a :class:`Sweep`)."""
        return isinstance(self.parameters.get(name), Sweep)

    def wants(self, variable: str) -> bool:
        """Whether the scene's outputs include the Dataset variable ``variable``."""
        return variable in self.outputs


# -- reading ------------------------------------------------------------------------------------
def read_scene_source(source: Any) -> tuple[dict[str, Any], str]:
    """Return ``(scene dict, where)`` from a path, TOML text or dict."""
    if isinstance(source, Scene):
        return source.source, "scene"
    if isinstance(source, dict):
        return source, "scene dict"
    if isinstance(source, (str, os.PathLike)):
        text_like = isinstance(source, str) and ("\n" in source or "=" in source)
        path = Path(source)
        if not text_like:
            if not path.is_file():
                raise SceneError(f"scene file {str(path)!r} does not exist; give the path of a "
                                 "TOML scene (see examples/ for some).")
            try:
                text = path.read_text(encoding="utf-8")
            except (OSError, UnicodeDecodeError) as exc:
                raise SceneError(f"scene file {str(path)!r} cannot be read: {exc}") from exc
            where = str(path)
        else:
            text, where = source, "scene text"
        try:
            return tomllib.loads(text), where
        except tomllib.TOMLDecodeError as exc:
            raise SceneError(f"{where} is not valid TOML: {exc}. Fix the line named above.") \
                from exc
    raise SceneError(f"a scene must be a TOML file path, TOML text or a dict, not "
                     f"{type(source).__name__}.")


def load_scene(source: Any) -> Scene:
    """Parse and validate a scene against the registry and the study it names."""
    from solderpaste.core.registry import get_registry

    if isinstance(source, Scene):
        return source
    raw, where = read_scene_source(source)
    for key in raw:
        if key not in TOP_LEVEL_KEYS:
            raise SceneError(f"{where}: unknown top-level key {key!r}; {one_of(key, TOP_LEVEL_KEYS)}")
    if "study" not in raw:
        raise SceneError(f"{where}: the scene names no study; add e.g. "
                         f"study = \"viscosity-curves\" (see `solderpaste list study`).")
    reg = get_registry()
    study_name = raw["study"]
    if not isinstance(study_name, str):
        raise SceneError(f"{where}: study = {study_name!r} must be a string naming a study.")
    try:
        study = reg.load_class("study", study_name)
    except Exception as exc:
        raise SceneError(f"{where}: {exc}") from exc

    seed = _check_seed(raw.get("seed", 0), where)
    seeding = _check_seeding(raw.get("seeding", DEFAULT_SEEDING), where)
    title = raw.get("title")
    if title is not None and not isinstance(title, str):
        raise SceneError(f"{where}: title = {title!r} must be a string.")

    models = _parse_models(raw.get("models", {}), study, reg, where)
    _check_swept_names(study, models, where)
    parameters = _parse_parameters(raw.get("parameters", {}), study, where)
    outputs, plots = _parse_outputs(raw.get("outputs", {}), study, where)

    points = 1
    for choices in models.values():
        for choice in choices:
            for sweep in choice.sweeps.values():
                points *= len(sweep)
    for value in parameters.values():
        if isinstance(value, Sweep):
            points *= len(value)
    if points > MAX_SWEEP_POINTS:
        raise SceneError(f"{where}: the sweeps ask for about {points:.3g} grid points, more "
                         f"than the {MAX_SWEEP_POINTS:.0e} allowed in one scene; split the "
                         "scene or use coarser grids.")
    return Scene(study=study_name, seed=seed, title=title, models=models, parameters=parameters,
                 outputs=outputs, plots=plots, source=_plain(raw), seeding=seeding)


#: Seeds are stored as an unsigned 64-bit netCDF attribute: 0 <= seed < 2**64.
SEED_LIMIT = 2**64


def _check_seed(seed: Any, where: str) -> int:
    """The scene's ``seed`` as an int in ``[0, 2**64)``, or a SceneError saying what to give."""
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) \
            or not 0 <= seed < SEED_LIMIT:
        raise SceneError(f"{where}: seed = {seed!r} is not allowed; it must be an integer in "
                         "[0, 2**64) (0 <= seed <= 18446744073709551615), which the dataset "
                         "stores as an unsigned 64-bit attribute. Give e.g. seed = 0, or "
                         "reduce a larger seed modulo 2**64.")
    return int(seed)


def _check_seeding(seeding: Any, where: str) -> str:
    """The scene's ``seeding``, or a SceneError naming the value and the two allowed."""
    if not isinstance(seeding, str) or seeding not in SEEDINGS:
        raise SceneError(f"{where}: seeding = {seeding!r} is not allowed; it must be 'keyed' "
                         "(the default: each sweep point's random stream is made from its "
                         "coordinates, so it stays when the grid grows) or 'positional' "
                         "(point i of the grid gets child i of the seed, as in archives "
                         "written before seeding was recorded). Give seeding = \"keyed\" or "
                         "leave it out.")
    return seeding


def _plain(value: Any) -> Any:
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if hasattr(value, "isoformat"):
        return value.isoformat()
    return value


def _parse_models(table: Any, study: type, reg: Any, where: str) -> dict[str, list[ModelChoice]]:
    if not isinstance(table, dict):
        raise SceneError(f"{where}: [models] must be a table of kind = name(s).")
    slots = {s.kind: s for s in study.model_slots}
    for kind in table:
        if kind not in slots:
            raise SceneError(f"{where}: study {study.name!r} uses no {kind!r} models; "
                             f"{one_of(kind, slots)}")
    options = {p.name: p for p in study.model_options}
    out: dict[str, list[ModelChoice]] = {}
    for kind, slot in slots.items():
        given = table.get(kind)
        if given is None:
            if slot.required and not slot.default:
                names = ", ".join(reg.names(kind)) or "(none installed)"
                raise SceneError(f"{where}: study {study.name!r} needs [models] {kind} = ...; "
                                 f"installed {kind} models: {names}.")
            given = list(slot.default)
            if not given:
                continue
        items = given if isinstance(given, list) else [given]
        if not items:
            raise SceneError(f"{where}: [models] {kind} is an empty list; name at least one.")
        if not slot.many and len(items) > 1:
            raise SceneError(f"{where}: study {study.name!r} takes one {kind} model, not "
                             f"{len(items)}.")
        choices = [_parse_model(item, kind, reg, options, where) for item in items]
        labels = [c.label() for c in choices]
        dupes = sorted({x for x in labels if labels.count(x) > 1})
        if dupes:
            raise SceneError(f"{where}: [models] {kind} names {dupes[0]!r} twice; give each a "
                             "distinct label = \"...\" or distinct parameters.")
        out[kind] = choices
    return out


def _check_swept_names(study: type, models: dict[str, list[ModelChoice]], where: str) -> None:
    """Refuse a swept model parameter whose name the study's Dataset uses already.

    A swept model parameter becomes a dimension named after it (unless its slot says
    otherwise), and one Dataset cannot have a dimension and an output variable, or two
    dimensions, of one name: found only after every point was computed, the clash would lose
    the work."""
    taken = study.taken_names()
    for slot in study.model_slots:
        if not slot.swept_dimensions:
            continue
        for choice in models.get(slot.kind, ()):
            for key in choice.sweeps:
                if key not in taken:
                    continue
                instead = (" or list one model per value, each with its own label = \"...\","
                           if slot.many else " (to compare values, run one scene per value),")
                raise SceneError(
                    f"{where}: {slot.kind} model {choice.label()!r} sweeps its parameter "
                    f"{key!r}, but study {study.name!r} has {taken[key]} named {key!r} "
                    "already: a swept model parameter becomes a Dataset dimension named after "
                    f"it, and one Dataset cannot hold both. Give {key} one value{instead} "
                    "or rename the parameter in the plugin that declares it.")


def _parse_model(item: Any, kind: str, reg: Any, options: dict[str, Parameter],
                 where: str) -> ModelChoice:
    if isinstance(item, str):
        item = {"name": item}
    if not isinstance(item, dict) or "name" not in item:
        raise SceneError(f"{where}: a {kind} model is a name or a table {{name = \"...\", "
                         f"<parameters>}}, not {item!r}.")
    name = item["name"]
    if not isinstance(name, str):
        raise SceneError(f"{where}: {kind} model name {name!r} must be a string.")
    try:
        cls = reg.load_class(kind, name)
    except Exception as exc:
        raise SceneError(f"{where}: {exc}") from exc
    specs = {p.name: p for p in getattr(cls, "parameters", ())}
    params: dict[str, Any] = {}
    opts: dict[str, Any] = {}
    owner = f"{where}: {kind} model {name!r}"
    for key, value in item.items():
        if key == "name":
            continue
        if key in specs:
            params[key] = _parse_value(value, specs[key], owner, sweepable=True)
        elif key in options:
            try:
                opts[key] = options[key].validate(value, owner)
            except ParameterError as exc:
                raise SceneError(str(exc)) from exc
        else:
            valid = sorted(set(specs) | set(options))
            raise SceneError(f"{owner}: unknown parameter {key!r}; valid ones are "
                             f"{', '.join(valid) or '(none)'}.{did_you_mean(key, valid)}")
    # Every value was checked on its own above. An unswept model is built now, so a bad
    # combination of its parameters fails before any work starts; in a sweep, a combination
    # that is invalid fails at its own point, is recorded, and the rest of the sweep runs.
    choice = ModelChoice(kind, name, params, opts)
    if not choice.sweeps:
        try:
            cls(**choice.params)
        except ParameterError as exc:
            raise SceneError(f"{where}: {exc}") from exc
    return choice


def _parse_value(value: Any, spec: Parameter, owner: str, *, sweepable: bool) -> Any:
    """A scalar (validated), or a :class:`Sweep` of validated values."""
    try:
        return _parse_value_unchecked(value, spec, owner, sweepable=sweepable)
    except SceneError:
        raise
    except ParameterError as exc:
        raise SceneError(str(exc)) from exc


def _parse_value_unchecked(value: Any, spec: Parameter, owner: str, *, sweepable: bool) -> Any:
    list_kind = spec.kind in ("floats", "strs")
    if isinstance(value, dict):
        if not sweepable:
            raise SceneError(f"{owner}: parameter {spec.name!r} cannot be swept; give one value.")
        return _sweep(_grid_array(value, spec, owner), value, spec, owner)
    if isinstance(value, list) and not list_kind:
        if not sweepable:
            raise SceneError(f"{owner}: parameter {spec.name!r} cannot be swept; give one value.")
        if not value:
            raise SceneError(f"{owner}: parameter {spec.name!r} is an empty list.")
        return _sweep(value, value, spec, owner)
    if isinstance(value, list) and list_kind and value and isinstance(value[0], list):
        if not sweepable:
            raise SceneError(f"{owner}: parameter {spec.name!r} cannot be swept.")
        return _sweep(value, value, spec, owner)
    return spec.validate(value, owner)


def _sweep(given: Any, spec_form: Any, spec: Parameter, owner: str) -> Sweep:
    """A :class:`Sweep` of the values ``given`` (the scene's list, or a grid's values), each
    validated (so converted to SI units), refused if two of them are the same value.

    A repeated value would make a non-unique coordinate of the Dataset: both points are
    computed, but only one can be selected by its value, and the results collide. ``"1 um"``
    and ``1e-6`` are the same value, as are ``0.0`` and ``-0.0``.
    """
    if isinstance(spec_form, dict):  # a grid: numpy's float array, checked as a whole
        values = spec.validate_many(given, owner)
        repeat = _first_repeat(given)  # the validated values are these floats, or equal ints
        pairs = [] if repeat is None else [repeat]
    else:
        values = tuple(spec.validate(v, owner) for v in given)
        pairs = _repeats(values)
    for j, i in pairs:
        v = values[i]
        shown = repr(values[j]) if isinstance(v, str) else _fmt(values[j])
        if spec.units not in ("", "1") and spec.kind in ("float", "floats", "int"):
            shown += f" {spec.units}"
        if isinstance(spec_form, dict):
            raise SceneError(
                f"{owner}: the grid {_fmt_grid(spec_form)} for parameter {spec.name!r} gives "
                f"the value {shown} more than once (points {j + 1} and {i + 1} of "
                f"{len(values)}); a sweep lists each value once: give distinct start and stop, "
                "or a smaller num.")
        raise SceneError(
            f"{owner}: parameter {spec.name!r} lists the value {shown} more than once: items "
            f"{j + 1} ({given[j]!r}) and {i + 1} ({given[i]!r}); a sweep lists each value "
            "once: remove the repeats.")
    return Sweep(values, spec_form)


def _repeats(values: tuple[Any, ...]):
    """``(j, i)`` for the first value ``i`` that repeats an earlier one, ``j`` (at most one)."""
    first: dict[Any, int] = {}
    for i, v in enumerate(values):
        j = first.setdefault(v, i)
        if j != i:
            return [(j, i)]
    return []


def _first_repeat(values) -> tuple[int, int] | None:
    """:func:`_repeats` of a float array, with numpy: ``(j, i)`` for the smallest ``i`` whose
    value an earlier point ``j`` (the first with that value) has, or None. ``0.0`` and
    ``-0.0`` are the same value, as they are for a dict."""
    import numpy as np

    arr = np.asarray(values, dtype=float)
    if arr.size < 2:
        return None
    order = np.argsort(arr, kind="stable")  # equal values keep their order: first one first
    same = arr[order[1:]] == arr[order[:-1]]
    if not same.any():
        return None
    i = int(order[1:][same].min())
    j = int(np.flatnonzero(arr == arr[i])[0])
    return j, i


def _fmt_grid(table: dict[str, Any]) -> str:
    return "{" + ", ".join(f"{k} = {v!r}" for k, v in table.items()) + "}"


def _grid(table: dict[str, Any], spec: Parameter, owner: str) -> list[float]:
    """The values of a ``{start, stop, num}`` grid (Python floats)."""
    return _grid_array(table, spec, owner).tolist()


def _grid_array(table: dict[str, Any], spec: Parameter, owner: str):
    """The values of a ``{start, stop, num}`` grid, as a float64 numpy array."""
    allowed = ("start", "stop", "num", "spacing")
    for key in table:
        if key not in allowed:
            raise SceneError(f"{owner}: grid for {spec.name!r} has unknown key {key!r}; a grid "
                             f"is {{start, stop, num}} with optional spacing.{did_you_mean(key, allowed)}")
    missing = [k for k in ("start", "stop", "num") if k not in table]
    if missing:
        raise SceneError(f"{owner}: grid for {spec.name!r} lacks {', '.join(missing)}; write "
                         "{start = ..., stop = ..., num = ...}.")
    start, stop, num = table["start"], table["stop"], table["num"]
    bounds = []
    for key, v in (("start", start), ("stop", stop)):
        try:
            ok = not isinstance(v, bool) and isinstance(v, numbers.Real) and math.isfinite(float(v))
        except OverflowError:  # an integer beyond float range
            ok = False
        if not ok:
            raise SceneError(f"{owner}: grid {key} for {spec.name!r} = {v!r} must be a finite "
                             "number.")
        bounds.append(float(v))
    start, stop = bounds
    if isinstance(num, bool) or not isinstance(num, int) or not 1 <= num <= MAX_GRID_NUM:
        raise SceneError(f"{owner}: grid num for {spec.name!r} = {num!r} must be an integer in "
                         f"[1, {MAX_GRID_NUM:.0e}].")
    spacing = table.get("spacing", "linear")
    if spacing not in ("linear", "log"):
        raise SceneError(f"{owner}: grid spacing for {spec.name!r} = {spacing!r}; it must be "
                         "'linear' or 'log'.")
    import numpy as np

    if spacing == "log":
        if start <= 0 or stop <= 0:
            raise SceneError(f"{owner}: a log grid for {spec.name!r} needs start and stop > 0.")
        # From 5e-324 to 1.8e308 numpy's powers overflow on the way, and its values are finite.
        with np.errstate(over="ignore", under="ignore"):
            values = np.geomspace(start, stop, num)
    else:
        # numpy's start + k (stop - start)/(num - 1) overflows where the span leaves the
        # floats (-1e308 to 1e308) or k times the step does (0 to 1.8e308): there the grid is
        # the convex combination (1 - t) start + t stop, which stays within the bounds.
        with np.errstate(over="ignore", invalid="ignore"):
            values = np.linspace(start, stop, num)
        if not np.all(np.isfinite(values)):
            t = np.linspace(0.0, 1.0, num)
            values = np.clip((1.0 - t) * start + t * stop, min(start, stop), max(start, stop))
            values[0], values[-1] = start, (stop if num > 1 else start)
    return values


def _parse_parameters(table: Any, study: type, where: str) -> dict[str, Any]:
    if not isinstance(table, dict):
        raise SceneError(f"{where}: [parameters] must be a table.")
    specs = {p.name: p for p in study.parameters}
    for key in table:
        if key not in specs:
            raise SceneError(f"{where}: study {study.name!r} has no parameter {key!r}; "
                             f"{one_of(key, specs)}")
    out = {}
    owner = f"{where}: study {study.name!r}"
    for name, spec in specs.items():
        if name in table:
            out[name] = _parse_value(table[name], spec, owner, sweepable=name in study.sweepable)
        else:
            default = spec.default
            if isinstance(default, dict):
                out[name] = Sweep(tuple(_grid(default, spec, owner)), default)
            elif isinstance(default, list):
                out[name] = Sweep(tuple(default), default)
            else:
                out[name] = default
    return out


def _parse_outputs(table: Any, study: type, where: str) -> tuple[tuple[str, ...], tuple[str, ...]]:
    if not isinstance(table, dict):
        raise SceneError(f"{where}: [outputs] must be a table with variables = [...].")
    for key in table:
        if key not in OUTPUT_KEYS:
            raise SceneError(f"{where}: [outputs] has unknown key {key!r}; "
                             f"{one_of(key, OUTPUT_KEYS)}")
    names = [o.name for o in study.outputs]
    variables = table.get("variables", list(study.default_outputs))
    if isinstance(variables, str):
        variables = [variables]
    if not isinstance(variables, list) or not variables:
        raise SceneError(f"{where}: outputs.variables must be a non-empty list of names; "
                         f"study {study.name!r} offers {', '.join(names)}.")
    for v in variables:
        if v not in names:
            raise SceneError(f"{where}: study {study.name!r} has no output {v!r}; "
                             f"{one_of(str(v), names)}")
    plots = table.get("plots", [])
    if plots is True:
        plots = list(study.plots)
    if isinstance(plots, str):
        plots = [plots]
    if not isinstance(plots, list):
        raise SceneError(f"{where}: outputs.plots must be a list of figure names.")
    for p in plots:
        if p not in study.plots:
            raise SceneError(f"{where}: study {study.name!r} draws no figure {p!r}; "
                             f"{one_of(str(p), study.plots)}")
    if plots:
        # a figure the outputs cannot draw is refused now, not after the run (no matplotlib
        # is imported for this: the table of what each figure reads is plain data)
        from solderpaste.plot import check_plot_requests

        check_plot_requests(study, variables, plots, where=where)
    return tuple(dict.fromkeys(variables)), tuple(dict.fromkeys(plots))
