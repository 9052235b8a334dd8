"""Viscosity studies: curves against solid fraction (Figures 6.2, 6.3, 6.7), ratios between
powders (Table 6.1), and the work-precision of the integrated differential form (6.10)."""

from __future__ import annotations

import bisect
import json
import math
import time
from collections.abc import Sequence
from typing import Any

from solderpaste.core.errors import ParameterError, SceneError
from solderpaste.core.parameters import Parameter
from solderpaste.core.study import ModelSlot, Output, Study
from solderpaste.core.viscosity import DomainError
from solderpaste.studies.scene import Scene
from solderpaste.studies.sweep import PointFailure, map_points

__all__ = ["ViscosityCurves", "ViscosityRatio", "ViscosityWorkPrecision"]

_PHI = Parameter("phi", {"start": 0.0, "stop": 0.59, "num": 60}, "1",
                 "solid volume fraction of the particles", low=0.0, high=1.0)
_PHI_M = Parameter("phi_m", None, "1", "maximum solid volume fraction (0.6 when neither phi_m "
                   "nor packing_density is given: the thesis' loose random packing)",
                   low=0.0, high=1.0, low_inclusive=False, optional=True)
_RHO = Parameter("packing_density", None, "1", "random loose packing density of the powder; "
                 "each model takes its own phi_m from it (phi_m = rho for (6.17), rho/1.145 for "
                 "Sengun's fluidity limit)", low=0.0, high=1.0, low_inclusive=False, optional=True)
_OUTSIDE = Parameter("outside_domain", "nan", "", "what to do at solid fractions outside a "
                     "model's domain (phi >= phi_m): 'nan' marks them NaN, 'raise' refuses",
                     kind="str", choices=("nan", "raise"))
#: What a scene user is told to do about values outside a model's domain.
_SCENE_NAN_ADVICE = ("set outside_domain = \"nan\" in the scene's [parameters] to get NaN "
                     "there instead.")
_LABEL = Parameter("label", None, "", "the model's label in the Dataset's model coordinate",
                   kind="str", optional=True)

_ETA = Output("relative_viscosity", "1", "relative viscosity",
              "suspension viscosity over liquid viscosity, eta_s/eta_0")
_LOG_ETA = Output("log_relative_viscosity", "1", "natural logarithm of the relative viscosity",
                  "ln(eta_s/eta_0): finite up to phi_m, where eta_r may overflow")
_MAX = Output("max_solid_fraction", "1", "maximum solid fraction used by the model",
              "the solid fraction at which the model's viscosity diverges (NaN if it does not)")
_WALL = Output("wall_time", "s", "wall-clock time of the evaluation",
               "what the evaluation cost, for error against run time")


def _evaluate_model(kind: str, name: str, params: dict[str, Any], phi, max_packing,
                    from_density: bool, wanted: tuple[str, ...], errors: str, *, seed=None):
    """One sweep point: a model's curves over ``phi`` (last axis) for each ``max_packing``.

    ``max_packing`` is a 1-D array of phi_m values, or of packing densities when
    ``from_density``; runs in a worker process, so it loads the model by name.
    """
    import numpy as np

    from solderpaste.core.registry import get_registry

    model = get_registry().load(kind, name, **params)
    start = time.perf_counter()
    pm = np.asarray(max_packing, dtype=float)
    if from_density:
        pm = np.asarray(model.max_packing_from_density(pm), dtype=float)
    used = pm if model.uses_max_packing else None
    grid_phi = np.asarray(phi, dtype=float)[None, :]
    grid_pm = None if used is None else used[:, None]
    out: dict[str, Any] = {}
    try:
        if "relative_viscosity" in wanted:
            eta = model.relative_viscosity(grid_phi, grid_pm, errors=errors)
            out["relative_viscosity"] = np.broadcast_to(eta, (pm.size, grid_phi.size))
        if "log_relative_viscosity" in wanted:
            log_eta = model.log_relative_viscosity(grid_phi, grid_pm, errors=errors)
            out["log_relative_viscosity"] = np.broadcast_to(log_eta, (pm.size, grid_phi.size))
    except DomainError as exc:
        # The core advises errors='nan', a Python keyword; a scene sets outside_domain. A plain
        # ParameterError, so that point_error reads as it always did.
        raise ParameterError(f"{exc.detail}; {_SCENE_NAN_ADVICE}") from None
    limit = model.max_solid_fraction(used)
    out["max_solid_fraction"] = (np.full(pm.size, np.nan) if limit is None
                                 else np.broadcast_to(np.asarray(limit, float), (pm.size,)).copy())
    # the phi_m the model was given, for the model_phi_m coordinate (NaN: it takes none, or a
    # crowding factor of its own sets its limit)
    out["phi_m_used"] = (pm.copy() if model.uses_max_packing and model._needs_phi_m()
                         else np.full(pm.size, np.nan))
    out["wall_time"] = time.perf_counter() - start
    return out


_PHI_M_USED_NAME = "maximum solid fraction phi_m each model was evaluated with"
_PHI_M_USED_DESCRIPTION = ("the model's own phi_m where its table gives one, else the study's "
                           "(from packing_density by the model's rule where that is given); "
                           "NaN where the model takes no phi_m")


class _PhiMUsed:
    """The phi_m each model of a study was evaluated with, gathered from the points' results
    (``phi_m_used``, one value per phi_m or powder): one row per model. A row whose points
    disagree (a swept parameter, such as Sengun's ``fluidity_ratio``, changes the phi_m taken
    from a packing density) is NaN and counted in :attr:`varies`."""

    def __init__(self, n_models: int, n_pm: int) -> None:
        import numpy as np

        self.values = np.full((n_models, n_pm), np.nan)
        self.seen = np.zeros(n_models, dtype=bool)
        self.varies = np.zeros(n_models, dtype=bool)

    def add(self, model: int, used) -> None:
        import numpy as np

        used = np.broadcast_to(np.asarray(used, dtype=float), self.values.shape[1:])
        if not self.seen[model]:
            self.values[model], self.seen[model] = used, True
        elif not np.array_equal(self.values[model], used, equal_nan=True):
            self.varies[model] = True

    def coordinate(self, dims: tuple[str, ...]):
        values = self.values.copy()
        values[self.varies] = float("nan")
        if len(dims) == 1:
            values = values[:, 0]
        description = _PHI_M_USED_DESCRIPTION
        if self.varies.any():
            description += ("; also NaN for a model whose phi_m changes along its swept "
                            "parameters (see max_solid_fraction)")
        return (dims, values, {"units": "1", "long_name": _PHI_M_USED_NAME,
                               "description": description})


class _ViscosityStudy(Study):
    model_slots = (ModelSlot("viscosity", many=True, required=True,
                             description="the viscosity models to evaluate"),)

    @staticmethod
    def _model_coords(choices, registry) -> dict[str, Any]:
        labels = [c.label() for c in choices]
        fixed = [json.dumps({k: v for k, v in c.params.items() if not hasattr(v, "values")},
                            sort_keys=True) for c in choices]
        return {
            "model": ("model", labels, {"long_name": "viscosity model"}),
            "model_name": ("model", [c.name for c in choices],
                           {"long_name": "registry name of the viscosity model",
                            "description": "the plugin name the model was loaded by"}),
            "model_parameters": ("model", fixed,
                                 {"long_name": "fixed model parameters (JSON)",
                                  "description": "the model's parameters that are not swept, "
                                  "by name, in their registry units"}),
        }


class ViscosityCurves(_ViscosityStudy):
    """Relative viscosity against solid fraction for any list of viscosity models.

    The thesis' Figures 6.2 (model comparison), 6.3 (the effect of n in (6.14)) and 6.7
    ((6.17) against Sengun's model). Dimensions: ``model``, ``phi``, any swept model parameter
    (e.g. ``n``), and ``phi_m`` or ``packing_density`` when those are swept.

    A model table may carry ``label`` and ``phi_m`` (that model's own maximum solid fraction,
    as the thesis gives Sengun's model 0.524 beside 0.6 for the others in Figure 6.2). The
    coordinate ``model_phi_m`` (along ``model``, and ``phi_m`` or ``packing_density`` when
    swept) records the phi_m each model was evaluated with: its own, the study's, or the one
    it takes from ``packing_density``; NaN for a model without phi_m.
    """

    name = "viscosity-curves"
    summary = "Relative viscosity against solid fraction for any list of models"
    title = "Relative viscosity of dense suspensions against solid fraction"
    model_options = (_LABEL, Parameter("phi_m", None, "1", "this model's own maximum solid "
                                       "fraction", low=0.0, high=1.0, low_inclusive=False,
                                       optional=True))
    parameters = (_PHI, _PHI_M, _RHO, _OUTSIDE)
    sweepable = frozenset({"phi", "phi_m", "packing_density"})
    dataset_names = ("model", "model_name", "model_parameters", "model_phi_m", "point_error")
    outputs = (_ETA, _LOG_ETA, _MAX, _WALL)
    default_outputs = ("relative_viscosity", "max_solid_fraction")
    plots = {"curves": "solderpaste.plot.viscosity:plot_viscosity_curves"}
    #: Writes its variables as the sweep goes when run into an archive (see run_scene).
    streams = True

    def run(self, scene: Scene, *, executor, progress: bool = False, sink=None):
        """The Dataset (or, with a streaming ``sink``, the spooled study: see
        :mod:`solderpaste.io.stream`)."""
        import numpy as np

        from solderpaste.core.registry import get_registry
        from solderpaste.io.stream import open_grid

        reg = get_registry()
        phi = np.asarray(scene.values("phi"), dtype=float)
        if scene.parameters["phi_m"] is not None and scene.parameters["packing_density"] is not None:
            raise SceneError("viscosity-curves: give phi_m or packing_density, not both.")
        from_density = scene.parameters["packing_density"] is not None
        pm_name = "packing_density" if from_density else "phi_m"
        pm_values = scene.values(pm_name) if scene.parameters[pm_name] is not None else (0.6,)
        pm_dim = scene.is_sweep(pm_name)
        wanted = tuple(v for v in ("relative_viscosity", "log_relative_viscosity")
                       if scene.wants(v))
        choices = scene.models["viscosity"]

        for choice in choices:
            if choice.options.get("phi_m") is not None and pm_dim:
                raise SceneError(f"viscosity-curves: model {choice.label()!r} has its own phi_m "
                                 f"but {pm_name} is swept; drop one of them.")
        sweep_dims = _union_sweeps(choices, reg)
        shape = [len(v) for v, _ in sweep_dims.values()]
        n_pm = len(pm_values)
        # The tasks (and where each goes in the grid) are made when submitted, a chunk at a
        # time: a sweep of 10^5 points streamed to an archive never holds them all.
        tasks = _CurveTasks(choices, tuple(sweep_dims), phi, pm_values, from_density, wanted,
                            scene.parameters["outside_domain"])
        keys = tasks.keys

        # The variables are filled as the points come, in memory or into the archive's spool
        # (solderpaste.io.stream): the same writes either way.
        grid = open_grid(sink, len(tasks))
        dims_sweep = tuple(sweep_dims)
        extra = ("max_solid_fraction",) if scene.wants("max_solid_fraction") else ()
        variables = (*wanted, *extra, "wall_time")
        for var in variables:
            out = self.output(var)
            tail = {"wall_time": (), "max_solid_fraction": ("pm",)}.get(var, ("pm", "phi"))
            sizes = {"pm": n_pm, "phi": phi.size}
            if not pm_dim:  # one phi_m: no dimension for it
                tail = tuple(d for d in tail if d != "pm")
            dims = tuple(pm_name if d == "pm" else d for d in ("model", *dims_sweep, *tail))
            grid.add(var, dims, (len(choices), *shape, *(sizes[d] for d in tail)),
                     out.attrs())
        errors_at: list[tuple[tuple[Any, ...], str]] = []  # (key, why): failures only
        phi_m_used = _PhiMUsed(len(choices), n_pm)

        def consume(first: int, chunk: list[Any]) -> None:
            for key, res in zip(keys(first, first + len(chunk)), chunk):
                if isinstance(res, PointFailure):
                    errors_at.append((key, res.describe()))
                    continue  # its values stay NaN; point_error says why
                phi_m_used.add(key[0], res["phi_m_used"])
                for var in variables:
                    value = np.asarray(res[var], dtype=float)
                    if var != "wall_time":
                        if value.shape[0] != n_pm:  # own phi_m: one row
                            value = np.broadcast_to(value, (n_pm, *value.shape[1:]))
                        if not pm_dim:
                            value = value[0]
                    grid.write(var, key, value)

        map_points(_evaluate_model, tasks, executor=executor, seed=scene.seed,
                   progress=progress, description="viscosity curves", failures="record",
                   consumer=consume)
        data_vars = {}
        failed = 0
        if errors_at:
            # Only the failures are kept while the sweep runs; the full table is built here.
            table = np.full((len(choices), *shape), "", dtype=object)
            for key, message in errors_at:
                table[key] = message
            failed = int(np.count_nonzero(table != ""))
            data_vars["point_error"] = (("model", *dims_sweep), table.astype(str),
                                        {"long_name": "error at this sweep point (empty: none)",
                                         "description": "why the model failed at the point: "
                                         "its variables there are NaN"})
        coords = self._model_coords(choices, reg)
        coords["model_phi_m"] = phi_m_used.coordinate(("model", pm_name) if pm_dim
                                                      else ("model",))
        coords["phi"] = ("phi", phi, {"units": "1", "long_name": "solid volume fraction"})
        for d, (values, spec) in sweep_dims.items():
            if spec.kind in ("floats", "strs"):
                # A swept list (e.g. series coefficients) is labelled by its JSON text.
                coords[d] = (d, [json.dumps(list(v)) for v in values],
                             {"long_name": (spec.description or d) + " (JSON)"})
            else:
                coords[d] = (d, np.asarray(values), {"units": spec.units or "1",
                                                      "long_name": spec.description or d})
        spec = _RHO if from_density else _PHI_M
        if pm_dim:
            coords[pm_name] = (pm_name, np.asarray(pm_values, float),
                               {"units": "1", "long_name": spec.description.split(";")[0]})
        attrs = {"outside_domain": scene.parameters["outside_domain"], "failed_points": failed}
        if not pm_dim:
            attrs[pm_name] = float(pm_values[0])
        return grid.finish(coords=coords, attrs=attrs, data_vars=data_vars)


class _CurveTasks(Sequence):
    """The tasks of a viscosity-curves sweep, made on demand: every model's points in turn
    (grid order of :meth:`ModelChoice.points`, last swept parameter fastest)."""

    def __init__(self, choices, sweep_dims: tuple[str, ...], phi, pm_values,
                 from_density: bool, wanted: tuple[str, ...], errors: str) -> None:
        self.choices, self.sweep_dims = choices, sweep_dims
        self.phi, self.pm_values = phi, pm_values
        self.from_density, self.wanted, self.errors = from_density, wanted, errors
        self.sizes = [[len(s.values) for s in c.sweeps.values()] for c in choices]
        counts = [math.prod(sizes) for sizes in self.sizes]
        self.starts = [sum(counts[:i]) for i in range(len(counts) + 1)]

    def __len__(self) -> int:
        return self.starts[-1]

    def _locate(self, k: int) -> tuple[int, list[int]]:
        """Model ``ci`` and the position along each of its swept parameters of task ``k``."""
        ci = bisect.bisect_right(self.starts, k) - 1
        rest, digits = k - self.starts[ci], []
        for size in reversed(self.sizes[ci]):
            rest, d = divmod(rest, size)
            digits.append(d)
        return ci, digits[::-1]

    def _task(self, k: int):
        ci, digits = self._locate(k)
        choice = self.choices[ci]
        point = {key: v for key, v in choice.params.items() if key not in choice.sweeps}
        for (key, sweep), d in zip(choice.sweeps.items(), digits):
            point[key] = sweep.values[d]
        own = choice.options.get("phi_m")
        return (choice.kind, choice.name, point, self.phi,
                (own,) if own is not None else self.pm_values,
                self.from_density and own is None, self.wanted, self.errors)

    def __getitem__(self, item):
        if isinstance(item, slice):
            return [self._task(k) for k in range(*item.indices(len(self)))]
        if not -len(self) <= item < len(self):
            raise IndexError(item)
        return self._task(item % len(self))

    def keys(self, a: int, b: int) -> list[tuple[Any, ...]]:
        """Where tasks ``a`` to ``b - 1`` go: (model, position along each swept dimension, or
        every position of a dimension the model does not sweep)."""
        out = []
        for k in range(a, b):
            ci, digits = self._locate(k)
            at = dict(zip(self.choices[ci].sweeps, digits))
            out.append((ci, *(at.get(d, slice(None)) for d in self.sweep_dims)))
        return out


def _union_sweeps(choices, reg) -> dict[str, tuple[list[Any], Parameter]]:
    dims: dict[str, tuple[list[Any], Parameter]] = {}
    for choice in choices:
        cls = reg.load_class(choice.kind, choice.name)
        specs = {p.name: p for p in cls.parameters}
        for key, sweep in choice.sweeps.items():
            values = list(sweep.values)
            if key in dims and dims[key][0] != values:
                raise SceneError(f"models sweep parameter {key!r} over different values "
                                 f"({dims[key][0]} and {values}); one dimension needs one set.")
            dims[key] = (values, specs[key])
    return dims


class ViscosityRatio(_ViscosityStudy):
    """Ratios of relative viscosity between powders of different packing density (Table 6.1).

    Each powder is given by its random loose packing density ``rho``; each model takes its own
    ``phi_m`` from it (:meth:`ViscosityModel.max_packing_from_density`: ``rho`` for (6.17),
    ``rho/1.145`` for Sengun's fluidity limit), unless the model table gives ``phi_m`` as a list,
    one value per powder (the thesis' 0.524, 0.541, 0.550 for Sengun's model). The coordinate
    ``model_phi_m`` (``model``, ``powder``) records the phi_m each model took for each powder.
    """

    name = "viscosity-ratio"
    summary = "Ratios of relative viscosity between powders of different phi_m (Table 6.1)"
    title = "Relative viscosity ratios between powders (thesis Table 6.1)"
    model_slots = (ModelSlot("viscosity", many=True, required=True, swept_dimensions=False,
                             description="the viscosity models to compare (single values)"),)
    model_options = (_LABEL, Parameter("phi_m", None, "1", "this model's phi_m for each powder "
                                       "(one per powder)", kind="floats", low=0.0, high=1.0,
                                       low_inclusive=False, optional=True))
    parameters = (
        Parameter("phi", [0.5, 0.48], "1", "solid volume fractions at which to compare",
                  low=0.0, high=1.0),
        Parameter("packing_density", (0.6, 0.62, 0.63), "1", "random loose packing density of "
                  "each powder", kind="floats", low=0.0, high=1.0, low_inclusive=False),
        Parameter("powder", None, "", "a label for each powder (default: its packing density)",
                  kind="strs", optional=True),
        _OUTSIDE,
    )
    sweepable = frozenset({"phi"})
    outputs = (_ETA, Output("viscosity_ratio", "1", "ratio of relative viscosities",
                            "relative viscosity of the numerator powder over that of the "
                            "denominator powder"), _MAX, _WALL)
    default_outputs = ("relative_viscosity", "viscosity_ratio", "max_solid_fraction")
    plots = {"ratios": "solderpaste.plot.viscosity:plot_viscosity_ratio"}

    def run(self, scene: Scene, *, executor, progress: bool = False):
        import numpy as np
        import xarray as xr

        from solderpaste.core.registry import get_registry

        phi = np.asarray(scene.values("phi"), dtype=float)
        rho = np.asarray(scene.parameters["packing_density"], dtype=float)
        labels = scene.parameters["powder"] or tuple(f"rho={r:g}" for r in rho)
        if len(labels) != rho.size or len(set(labels)) != len(labels):
            raise SceneError(f"viscosity-ratio: powder = {list(labels)} must give one distinct "
                             f"label per packing density ({rho.size}).")
        choices = scene.models["viscosity"]
        tasks = []
        for choice in choices:
            if choice.sweeps:
                raise SceneError(f"viscosity-ratio: model {choice.label()!r} sweeps "
                                 f"{', '.join(choice.sweeps)}; use viscosity-curves for sweeps.")
            own = choice.options.get("phi_m")
            if own is not None and len(own) != rho.size:
                raise SceneError(f"viscosity-ratio: model {choice.label()!r} gives {len(own)} "
                                 f"phi_m values for {rho.size} powders.")
            tasks.append((choice.kind, choice.name, choice.params, phi,
                          own if own is not None else rho, own is None,
                          ("relative_viscosity",), scene.parameters["outside_domain"]))
        results = map_points(_evaluate_model, tasks, executor=executor, seed=scene.seed,
                             progress=progress, description="viscosity ratios")
        eta = np.stack([r["relative_viscosity"] for r in results])  # model, powder, phi
        limit = np.stack([r["max_solid_fraction"] for r in results])
        wall = np.array([r["wall_time"] for r in results])
        phi_m_used = _PhiMUsed(len(choices), rho.size)
        for i, r in enumerate(results):
            phi_m_used.add(i, r["phi_m_used"])
        data_vars = {}

        def put(name, dims, arr):
            data_vars[name] = (dims, arr, self.output(name).attrs())

        if scene.wants("relative_viscosity"):
            put("relative_viscosity", ("model", "powder", "phi"), eta)
        if scene.wants("viscosity_ratio"):
            ratio = eta[:, :, None, :] / eta[:, None, :, :]
            put("viscosity_ratio", ("model", "numerator", "denominator", "phi"), ratio)
        if scene.wants("max_solid_fraction"):
            put("max_solid_fraction", ("model", "powder"), limit)
        put("wall_time", ("model",), wall)
        coords = self._model_coords(choices, get_registry())
        coords.update({
            "powder": ("powder", list(labels), {"long_name": "powder"}),
            "packing_density": ("powder", rho, {"units": "1",
                                                "long_name": "random loose packing density",
                                                "description": "the powder's packing density "
                                                "rho; each model takes its own phi_m from it "
                                                "(model_phi_m)"}),
            "phi": ("phi", phi, {"units": "1", "long_name": "solid volume fraction"}),
            "model_phi_m": phi_m_used.coordinate(("model", "powder")),
        })
        if scene.wants("viscosity_ratio"):
            coords["numerator"] = ("numerator", list(labels), {"long_name": "numerator powder"})
            coords["denominator"] = ("denominator", list(labels),
                                     {"long_name": "denominator powder"})
        ds = xr.Dataset(data_vars, coords=coords)
        ds.attrs["outside_domain"] = scene.parameters["outside_domain"]
        return ds


#: The reference named for an exponent without a closed form in the catalogue: the integral
#: of (6.10) in closed form (see _exact_log_relative_viscosity).
_EXACT_INTEGRAL = "exact-integral"
#: The integrators the work-precision study compares (SudduthModel's ``method`` choices).
_METHODS = ("DOP853", "RK45", "LSODA", "Radau")
#: The start of SudduthModel's warning before a Radau run of more than 5 000 steps (a regular
#: expression, matched from the start of the message, which names the model first).
_SLOW_RADAU = r".*method = 'Radau' at rtol"


def _closed_form_for(n: float, intrinsic: float):
    """The closed form of (6.10) with k = 1/phi_m at exponent ``n``: (name, parameters) of a
    catalogue model, or (``"exact-integral"``, None) for the other n in [0, 5], which are
    compared with :func:`_exact_log_relative_viscosity`."""
    if n == 0.0:
        return "arrhenius", {"intrinsic_viscosity": intrinsic}
    if n == 2.0:
        return "mooney", {"intrinsic_viscosity": intrinsic}
    if n == 1.0:
        return "krieger-dougherty", {"intrinsic_viscosity": intrinsic}
    if 1.0 < n < 2.0:
        return "modified-n", {"n": n, "intrinsic_viscosity": intrinsic}
    if 0.0 <= n <= 5.0:
        return _EXACT_INTEGRAL, None
    raise SceneError(f"viscosity-work-precision: exponent n = {n!r} is outside [0, 5], the "
                     "range of the sudduth model; give n in [0, 5].")


def _two_product(a: float, b):
    """``(p, e)``: ``p = fl(a b)`` and ``p + e = a b`` exactly (Dekker's product; Python 3.11
    has no fma), for a float ``a`` and a float array ``b`` with ``|a b| < 1e300``."""
    split = 134217729.0  # 2^27 + 1: splits a double into two 26-bit halves

    def halves(x):
        c = split * x
        high = c - (c - x)
        return high, x - high

    p = a * b
    a_hi, a_lo = halves(a)
    b_hi, b_lo = halves(b)
    return p, ((a_hi * b_hi - p) + a_hi * b_lo + a_lo * b_hi) + a_lo * b_lo


def _exact_log_relative_viscosity(n: float, intrinsic: float, phi, phi_m: float):
    r"""``ln eta_r`` [1] of (6.10) with :math:`k = 1/\phi_m` in closed form, for any n:
    :math:`[\eta]\phi_m\,\mathrm{expm1}(a s)/a` with :math:`a = n - 1` and
    :math:`s = -\ln(1 - \phi/\phi_m)` (``[eta] phi_m s`` at a = 0), the integral
    :math:`y(s)` of :class:`~solderpaste.viscosity.sudduth.SudduthModel` times
    :math:`[\eta]\phi_m`, at the same ``s`` and the same float ``a`` as the model's.

    :math:`a s` is carried as the exact sum ``p + e`` of :func:`_two_product`, and
    :math:`\mathrm{expm1}(p + e) = \mathrm{expm1}(p) + e\,e^p` to within :math:`e^2`: the
    relative error is 1.4 ulp at most (measured against mpmath, n in [0, 5], ``phi/phi_m`` up
    to 1 - 1e-13), where rounding :math:`a s` alone would cost up to :math:`a s/2` ulp: 32 ulp,
    7e-15, at n = 4.5 within 1e-9 of ``phi_m``, 7 % of the finest ``rtol``.
    """
    import numpy as np

    from solderpaste.core.viscosity import log1m_ratio

    s = -np.asarray(log1m_ratio(np.asarray(phi, dtype=float), phi_m), dtype=float)
    a = n - 1.0
    scale = intrinsic * phi_m
    if a == 0.0:
        return scale * s
    p, e = _two_product(a, s)
    return scale * ((np.expm1(p) + e * np.exp(p)) / a)


def _work_precision_point(params: dict[str, Any], method: str, n: float, rtol: float, phi,
                          phi_m: float, repeats: int, allow_slow: bool, *, seed=None):
    import warnings

    import numpy as np

    from solderpaste.core.registry import get_registry

    reg = get_registry()
    model = reg.load("viscosity", "sudduth", **{**params, "method": method, "n": n,
                                                "rtol": rtol})
    ref_name, ref_params = _closed_form_for(n, model.intrinsic_viscosity)
    phi = np.asarray(phi, dtype=float)
    best = np.inf
    with warnings.catch_warnings():
        # The model warns before the first step of a Radau run that would take seconds: as
        # an error here the point is skipped at no cost, unless the scene allows it.
        warnings.filterwarnings("ignore" if allow_slow else "error", message=_SLOW_RADAU,
                                category=RuntimeWarning)
        try:
            # One untimed evaluation first: the first call in a process imports
            # scipy.integrate and builds the integrator (0.6-1.6 s against 1-10 ms), which
            # ``wall_time`` would otherwise charge to the first timed point when ``repeats``
            # is 1.
            model.log_relative_viscosity(phi[:1], phi_m)
            for _ in range(repeats):
                start = time.perf_counter()
                got = model.log_relative_viscosity(phi, phi_m)
                best = min(best, time.perf_counter() - start)
        except RuntimeWarning as slow:
            return {"max_relative_error": math.nan, "wall_time": math.nan,
                    "reference": ref_name,
                    "skipped": f"skipped as slow: {slow} Set allow_slow_radau = true in the "
                               "scene's [parameters] to run it."}
    if ref_params is None:
        exact = _exact_log_relative_viscosity(n, model.intrinsic_viscosity, phi, phi_m)
    else:
        exact = reg.load("viscosity", ref_name, **ref_params).log_relative_viscosity(phi, phi_m)
    with np.errstate(invalid="ignore", divide="ignore"):
        rel = np.abs(got - exact) / np.where(exact == 0, 1.0, np.abs(exact))
    return {"max_relative_error": float(np.max(rel)), "wall_time": best,
            "reference": ref_name, "skipped": ""}


class ViscosityWorkPrecision(Study):
    """Error against run time of Sudduth's differential form (6.10) integrated numerically.

    For each integrator ``method``, exponent ``n`` and relative tolerance ``rtol``, the
    integrated ``ln eta_r`` is compared with its closed form (Arrhenius n = 0,
    Krieger–Dougherty n = 1, (6.14) for 1 < n < 2, Mooney n = 2, and for the other n in
    [0, 5] the integral :math:`[\\eta]\\phi_m\\,\\mathrm{expm1}((n-1)s)/(n-1)`,
    :math:`s = -\\ln(1 - \\phi/\\phi_m)`, to a few ulp) over solid fractions reaching to
    ``1 - closeness`` of ``phi_m``, where the integrand is stiffest.

    ``method`` unset integrates with the model's own method (``DOP853`` unless its table
    names another): the Dataset has no ``method`` dimension, only a scalar ``method``
    coordinate. A list (even of one) adds the dimension ``method``, first: the variables are
    ``(method, n, rtol)``, and each method's values are those of a scene naming that method
    alone. A point a method cannot compute is NaN, not a failed scene, and the variable
    ``skip_reason`` (present only then; empty where computed) says why: RK45 and LSODA refuse
    ``rtol < 1e-12``, and a Radau run the model warns would take more than 5 000 steps
    (seconds each) is skipped unless ``allow_slow_radau`` is true. The attribute
    ``skipped_points`` counts them.
    """

    name = "viscosity-work-precision"
    summary = "Error against run time of the integrated form (6.10) against its closed forms"
    title = "Work-precision of the integrated Sudduth form (6.10)"
    model_slots = (ModelSlot("viscosity", many=False, required=False,
                             default=({"name": "sudduth"},), swept_dimensions=False,
                             description="the integrating model (sudduth and its options)"),)
    parameters = (
        Parameter("n", [0.0, 1.0, 1.5, 2.0], "1", "exponent n of (6.10)", low=0.0, high=5.0),
        Parameter("rtol", {"start": 1e-3, "stop": 1e-12, "num": 10, "spacing": "log"}, "1",
                  "relative tolerance of the integrator", low=1e-13, high=1e-2),
        Parameter("integrator", None, "", "scipy.integrate.solve_ivp method(s) compared "
                  "(unset: the model's own; a list adds an integrator dimension)", kind="str",
                  choices=_METHODS, optional=True),
        Parameter("allow_slow_radau", False, "", "run the Radau points the model warns would "
                  "take more than 5000 steps (seconds each) instead of skipping them",
                  kind="bool"),
        Parameter("phi_m", 0.6, "1", "maximum solid fraction", low=0.0, high=1.0,
                  low_inclusive=False),
        Parameter("closeness", 1e-9, "1", "how close to phi_m the solid fractions reach "
                  "(phi/phi_m up to 1 - closeness)", low=1e-14, high=0.5),
        Parameter("num_phi", 200, "1", "number of solid fractions compared", kind="int",
                  low=2, high=10**6),
        Parameter("repeats", 3, "1", "timing repeats (the best is kept)", kind="int",
                  low=1, high=100),
    )
    sweepable = frozenset({"n", "rtol", "integrator"})
    dataset_names = ("reference_model", "skip_reason")
    outputs = (Output("max_relative_error", "1", "maximum relative error of ln eta_r",
                      "against the closed form, over all solid fractions"), _WALL)
    default_outputs = ("max_relative_error",)
    plots = {"work-precision": "solderpaste.plot.viscosity:plot_work_precision"}
    #: Writes its variables as the sweep goes when run into an archive (see run_scene).
    streams = True

    def run(self, scene: Scene, *, executor, progress: bool = False, sink=None):
        """The Dataset (or, with a streaming ``sink``, the spooled study: see
        :mod:`solderpaste.io.stream`)."""
        import numpy as np

        from solderpaste.core.registry import get_registry
        from solderpaste.io.stream import open_grid

        reg = get_registry()
        choice = scene.models["viscosity"][0]
        if choice.name != "sudduth" or choice.sweeps:
            raise SceneError("viscosity-work-precision integrates with the 'sudduth' model "
                             "(no swept parameters); name it or leave [models] out.")
        params = {k: v for k, v in choice.params.items() if k not in ("n", "rtol", "method")}
        if scene.parameters["integrator"] is None:
            own = {p.name: p.default for p in reg.load_class("viscosity", "sudduth").parameters}
            methods = (choice.params.get("method", own["method"]),)
        elif "method" in choice.params:
            raise SceneError(
                f"viscosity-work-precision: the sudduth model's table names method = "
                f"{choice.params['method']!r} and [parameters] integrator = "
                f"{list(scene.values('integrator'))!r}; give the methods in [parameters] only "
                "(a list compares them), or leave that out to use the model's own.")
        else:
            methods = scene.values("integrator")
        by_method = scene.is_sweep("integrator")
        ns, rtols = scene.values("n"), scene.values("rtol")
        refs = [_closed_form_for(n, 2.5)[0] for n in ns]
        # A (method, rtol) the model refuses (RK45 and LSODA below 1e-12) is NaN, not a failed
        # scene: asked here, where building the model costs nothing.
        reasons = np.full((len(methods), len(ns), len(rtols)), "", dtype=object)
        for a, method in enumerate(methods):
            for j, rtol in enumerate(rtols):
                try:
                    reg.load("viscosity", "sudduth", **{**params, "method": method,
                                                        "rtol": rtol})
                except ParameterError as exc:
                    reasons[a, :, j] = f"refused: {exc}"
        phi_m = scene.parameters["phi_m"]
        closeness = scene.parameters["closeness"]
        ratio = 1.0 - np.geomspace(1.0, closeness, scene.parameters["num_phi"])
        phi = phi_m * ratio[ratio > 0]
        where = [(a, i, j) for a in range(len(methods)) for i in range(len(ns))
                 for j in range(len(rtols)) if not reasons[a, i, j]]
        tasks = [(params, methods[a], ns[i], rtols[j], phi, phi_m, scene.parameters["repeats"],
                  scene.parameters["allow_slow_radau"]) for a, i, j in where]
        dims = ("integrator", "n", "rtol") if by_method else ("n", "rtol")
        shape = (len(methods), len(ns), len(rtols))[3 - len(dims):]
        grid = open_grid(sink, reasons.size)
        o_err, o_wall = self.output("max_relative_error"), self.output("wall_time")
        grid.add("max_relative_error", dims, shape, o_err.attrs(units="1"))
        grid.add("wall_time", dims, shape, o_wall.attrs(units="s",
                                                        description="best of repeats"))

        def consume(first: int, chunk: list[Any]) -> None:
            for k, res in enumerate(chunk, start=first):
                key = where[k] if by_method else where[k][1:]
                grid.write("max_relative_error", key, res["max_relative_error"])
                grid.write("wall_time", key, res["wall_time"])
                if res["skipped"]:
                    reasons[where[k]] = res["skipped"]

        if tasks:
            map_points(_work_precision_point, tasks, executor=executor, seed=scene.seed,
                       progress=progress, description="work-precision", consumer=consume)
        skipped = int(np.count_nonzero(reasons != ""))
        data_vars = {}
        if skipped:
            table = (reasons if by_method else reasons[0]).astype(str)
            data_vars["skip_reason"] = (dims, table, {
                "long_name": "why this point was not computed (empty: it was)",
                "description": "the model refused the integrator at this rtol (RK45 and "
                "LSODA below 1e-12), or Radau was skipped as slow (allow_slow_radau)"})
        method_attrs = {"long_name": "scipy.integrate.solve_ivp method of the integration",
                        "description": "the integrator of the integrated form (6.10)"}
        coords = {"integrator": ("integrator", list(methods), method_attrs) if by_method
                  else ((), methods[0], method_attrs),
                  "n": ("n", np.asarray(ns, float), {"units": "1",
                                                     "long_name": "exponent n of (6.10)"}),
                  "rtol": ("rtol", np.asarray(rtols, float),
                           {"units": "1", "long_name": "relative tolerance of the integrator"}),
                  "reference_model": ("n", refs, {
                      "long_name": "closed form compared against",
                      "description": "the catalogue model that is (6.10) in closed form at "
                      "this n, or exact-integral for the other n"})}
        return grid.finish(coords=coords, data_vars=data_vars,
                           attrs={"phi_m": phi_m, "closeness": closeness,
                                  "num_phi": int(phi.size), "skipped_points": skipped})
