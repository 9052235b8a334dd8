"""Hydrodynamics studies: how good are the lubrication asymptotes (against the exact
resistance), what the exact series costs, the thesis' unequal-pair comparison (Figures 6.12-6.14),
the sphere-wall resistance of the squeegee (3.6, 3.7), the balance of forces on a particle
(6.18-6.20, 6.27, 6.28) and the three-particle argument (4.1).

Resistance models are ``[models] resistance`` entries; each becomes a value of the ``model``
dimension (a ``label = "..."`` names it). Asymptotes are evaluated beyond their declared range
too, silently here, and a ``within_declared_range`` flag says where that happened.
"""

from __future__ import annotations

import dataclasses
import json
import math
import time
from typing import Any

from solderpaste.core.errors import SceneError
from solderpaste.core.parameters import Parameter
from solderpaste.core.study import ModelSlot, Output, Study
from solderpaste.studies.scene import Scene
from solderpaste.studies.sweep import map_points

__all__ = ["ForceBalance", "ForceRatio", "LubricationAccuracy", "ResistanceWorkPrecision",
           "ThreeParticle", "WallResistance"]

_LABEL = Parameter("label", None, "", "the model's label in the Dataset's model coordinate",
                   kind="str", optional=True)
_WALL = Output("wall_time", "s", "wall-clock time of the evaluation",
               "what the evaluation cost, for error against run time")
_RANGE = Output("within_declared_range", "1", "inside the model's declared range",
                "1 where the point is inside the model's domain and below its declared max_gap, "
                "0 where an asymptote was evaluated beyond it")


def _range_attrs(output: Output = _RANGE) -> dict[str, Any]:
    import numpy as np

    # CF: flag_values of the variable's own type (int8)
    return _attrs(output, flag_values=np.array([0, 1], dtype=np.int8),
                  flag_meanings="beyond_declared_range within_declared_range")


_attrs = Output.attrs  # units, long_name, description and extra attributes


def _quietly(func, *args, **kwargs):
    """``func(*args, **kwargs)`` with the range warnings of asymptotes silenced: the studies
    flag those points instead."""
    import warnings

    from solderpaste.core.resistance import LubricationRangeWarning

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", LubricationRangeWarning)
        return func(*args, **kwargs)


def _model_coords(choices) -> dict[str, Any]:
    fixed = [json.dumps(c.params, sort_keys=True) for c in choices]
    return {
        "model": ("model", [c.label() for c in choices], {"long_name": "resistance model"}),
        "model_name": ("model", [c.name for c in choices],
                       {"long_name": "registry name of the resistance model",
                        "description": "the plugin name the resistance model was loaded by"}),
        "model_parameters": ("model", fixed, {"long_name": "model parameters (JSON)",
                                              "description": "the model's fixed parameters, "
                                              "by name, in their registry units"}),
    }


def _fixed_choices(scene: Scene, study: str):
    choices = scene.models["resistance"]
    for choice in choices:
        if choice.sweeps:
            raise SceneError(f"{study}: resistance model {choice.label()!r} sweeps "
                             f"{', '.join(choice.sweeps)}; list the variants as separate models "
                             "with labels instead.")
    return choices


def _load(name: str, params: dict[str, Any]):
    from solderpaste.core.registry import get_registry

    return get_registry().load("resistance", name, **params)


# -- lubrication-accuracy ------------------------------------------------------------------------
def _resistance_grid(name: str, params: dict[str, Any], xi, lam, repeats: int, *, seed=None):
    """One model's X11A, Y11A over the (gap, size_ratio) grid, its range flags and timing."""
    import numpy as np

    model = _load(name, params)
    grid_xi, grid_lam = np.meshgrid(np.asarray(xi, float), np.asarray(lam, float), indexing="ij")
    # one untimed pass first: a series model computes its coefficients once per process, which
    # is set-up, not the cost of an evaluation (resistance-work-precision reports it)
    _quietly(model.squeeze, grid_xi[:1, :1], grid_lam[:1, :1], errors="nan")
    _quietly(model.shear, grid_xi[:1, :1], grid_lam[:1, :1], errors="nan")
    best = math.inf
    for _ in range(repeats):
        start = time.perf_counter()
        squeeze = _quietly(model.squeeze, grid_xi, grid_lam, errors="nan")
        shear = _quietly(model.shear, grid_xi, grid_lam, errors="nan")
        best = min(best, time.perf_counter() - start)
    inside = (model.in_declared_range(grid_xi, grid_lam, which="squeeze")
              & model.in_declared_range(grid_xi, grid_lam, which="shear"))
    out = {"squeeze": squeeze, "shear": shear, "inside": inside.astype(np.int8),
           "wall_time": best}
    if model.name == "jeffrey-onishi":
        for which in ("squeeze", "shear"):
            value = squeeze if which == "squeeze" else shear
            out[which + "_error"] = model.error_estimate(grid_xi, grid_lam, which=which,
                                                         errors="nan") / np.abs(value)
    return out


_GAP = Parameter("gap", {"start": 1e-4, "stop": 2.0, "num": 41, "spacing": "log"}, "1",
                 "scaled surface gap xi = 2 delta/(a1 + a2)", low=0.0, low_inclusive=False)
_SIZE_RATIO = Parameter("size_ratio", [0.1, 0.25, 0.5, 0.75, 1.0], "1",
                        "size ratio lam = a2/a1 of the pair", low=0.0, high=20.0,
                        low_inclusive=False)


class LubricationAccuracy(Study):
    """Relative error of each lubrication asymptote against the exact resistance.

    Each ``[models] resistance`` entry (by default the thesis' forms and Jeffrey & Onishi's
    near-contact form to three orders) is evaluated over the ``gap`` x ``size_ratio`` grid and
    compared with the exact ``jeffrey-onishi`` resistance with ``reference_terms`` terms:
    ``relative_error = asymptote/exact - 1``, dims ``model``, ``gap``, ``size_ratio``, with the
    run time of each model (list ``jeffrey-onishi`` itself, e.g. with fewer terms, to time the
    exact function too).
    """

    name = "lubrication-accuracy"
    summary = "Relative error of each lubrication asymptote against the exact resistance"
    title = "Accuracy of the lubrication asymptotes against the exact two-sphere resistance"
    model_slots = (ModelSlot("resistance", swept_dimensions=False,
                             many=True, required=False, default=(
        {"name": "thesis-asymptote", "label": "thesis (6.21), (6.23)"},
        {"name": "thesis-asymptote", "across": "6.25", "label": "thesis (6.21), (6.25)"},
        {"name": "jeffrey-onishi-near-field", "order": "logarithm", "label": "JO g1, g2"},
        {"name": "jeffrey-onishi-near-field", "order": "constant", "label": "JO g1, g2, A"},
        {"name": "jeffrey-onishi-near-field", "label": "JO g1, g2, A, g3"},
    ), description="the asymptotes (or any resistance models) to assess"),)
    model_options = (_LABEL,)
    parameters = (
        _GAP, _SIZE_RATIO,
        Parameter("reference_terms", 400, "1", "terms of the exact jeffrey-onishi reference",
                  kind="int", low=8, high=400),
        Parameter("repeats", 3, "1", "timing repeats (the best is kept)", kind="int", low=1,
                  high=100),
    )
    sweepable = frozenset({"gap", "size_ratio"})
    outputs = (
        Output("squeeze_relative_error", "1", "relative error of X11A",
               "asymptote over exact jeffrey-onishi X11A, minus one; NaN where the asymptote "
               "is no longer positive (far beyond its declared range: no resistance)"),
        Output("shear_relative_error", "1", "relative error of Y11A",
               "asymptote over exact jeffrey-onishi Y11A, minus one; NaN where the asymptote "
               "is no longer positive (far beyond its declared range: no resistance)"),
        Output("squeeze_resistance", "1", "squeeze resistance X11A of the model",
               "the model's resistance to the pair's approach along the line of centres, "
               "scaled by 6 pi mu a1, at each gap and size ratio"),
        Output("shear_resistance", "1", "shear resistance Y11A of the model",
               "the model's resistance to the pair's relative motion across the line of "
               "centres, scaled by 6 pi mu a1, at each gap and size ratio"),
        Output("exact_squeeze_resistance", "1", "exact squeeze resistance X11A",
               "jeffrey-onishi with reference_terms terms"),
        Output("exact_shear_resistance", "1", "exact shear resistance Y11A",
               "jeffrey-onishi with reference_terms terms"),
        Output("exact_relative_error_estimate", "1",
               "convergence estimate of the exact reference, relative",
               "largest of the X11A and Y11A estimates"),
        _RANGE,
        _WALL,
    )
    default_outputs = ("squeeze_relative_error", "shear_relative_error",
                       "exact_squeeze_resistance", "exact_shear_resistance",
                       "exact_relative_error_estimate", "within_declared_range", "wall_time")
    plots = {"relative-error": "solderpaste.plot.hydrodynamics:plot_lubrication_accuracy"}

    def run(self, scene: Scene, *, executor, progress: bool = False):
        import numpy as np
        import xarray as xr

        choices = _fixed_choices(scene, self.name)
        xi = np.asarray(scene.values("gap"), dtype=float)
        lam = np.asarray(scene.values("size_ratio"), dtype=float)
        repeats = scene.parameters["repeats"]
        reference = ("jeffrey-onishi", {"terms": scene.parameters["reference_terms"],
                                        "unconverged": "ignore"})
        tasks = [(c.name, c.params, xi, lam, repeats) for c in choices]
        tasks.append((*reference, xi, lam, repeats))
        results = map_points(_resistance_grid, tasks, executor=executor, seed=scene.seed,
                             progress=progress, description="lubrication accuracy")
        exact = results.pop()
        dims = ("model", "gap", "size_ratio")
        data: dict[str, Any] = {}

        def put(name, dims_, values, **extra):
            if scene.wants(name):
                data[name] = (dims_, values, _attrs(self.output(name), **extra))

        for which in ("squeeze", "shear"):
            model_values = np.stack([r[which] for r in results])
            with np.errstate(invalid="ignore", divide="ignore"):
                put(f"{which}_relative_error", dims, model_values / exact[which][None] - 1.0)
            put(f"{which}_resistance", dims, model_values)
            put(f"exact_{which}_resistance", dims[1:], exact[which])
        put("exact_relative_error_estimate", dims[1:],
            np.fmax(exact["squeeze_error"], exact["shear_error"]))
        if scene.wants("within_declared_range"):
            data["within_declared_range"] = (dims, np.stack([r["inside"] for r in results]),
                                             _range_attrs())
        data["wall_time"] = (("model",), np.array([r["wall_time"] for r in results]),
                             _attrs(_WALL, description="best of repeats, both functions over the "
                                    "whole grid"))
        coords = _model_coords(choices)
        coords["gap"] = ("gap", xi, {"units": "1", "long_name": "scaled surface gap xi",
                                     "description": "2 delta/(a1 + a2)"})
        coords["size_ratio"] = ("size_ratio", lam, {"units": "1",
                                                    "long_name": "size ratio lam = a2/a1"})
        ds = xr.Dataset(data, coords=coords)
        ds.attrs["reference_terms"] = int(scene.parameters["reference_terms"])
        return ds


# -- resistance-work-precision --------------------------------------------------------------------
def _work_precision_point(function: str, terms: int, lam: float, xi, reference, repeats: int,
                          *, seed=None):
    import numpy as np

    from solderpaste.hydrodynamics import jeffrey_onishi as jo

    jo.coefficient_table(function, terms)
    best = math.inf
    for _ in range(repeats):
        start = time.perf_counter()
        value, error = jo.resistance(function, xi, lam, terms=terms)
        best = min(best, time.perf_counter() - start)
    return {"error": float(np.max(np.abs(value / reference - 1.0))),
            "estimate": float(np.max(error / np.abs(value))), "wall_time": best}


def _setup_point(function: str, terms: int, *, seed=None) -> float:
    """Seconds to compute the coefficient table from scratch (bypassing the cache)."""
    from solderpaste.hydrodynamics import jeffrey_onishi as jo

    start = time.perf_counter()
    jo._recurrence(function, terms)
    return time.perf_counter() - start


class ResistanceWorkPrecision(Study):
    """Error against run time of the Jeffrey-Onishi series for the number of terms.

    For each function (``X11A``, ``Y11A``), size ratio and number of ``terms``: the largest
    relative error over the ``gap`` grid against the series at ``reference_terms`` terms (by
    default 400, the most the coefficients are computed to), the series' own convergence
    estimate, the evaluation time with the coefficients cached, and the one-off time to compute
    the coefficients (``setup_time``). The reference is not exact near contact: its largest
    relative convergence estimate over the gaps is recorded as ``reference_error_estimate``
    (with 400 terms over ``xi = 1e-4 ... 2``: at most 2.1e-6 for ``0.1 <= lam <= 2``, 6e-5 at
    ``lam = 0.01``, 3.8e-5 at ``lam = 16``), and an error below it is not resolved.
    """

    name = "resistance-work-precision"
    summary = "Error against run time of the Jeffrey-Onishi series for the number of terms"
    title = "Work-precision of the Jeffrey-Onishi resistance series"
    parameters = (
        Parameter("terms", [16, 24, 32, 48, 64, 96, 128, 160], "1", "terms of the series",
                  kind="int", low=8, high=400),
        dataclasses.replace(_SIZE_RATIO, default=[0.1, 0.5, 1.0, 2.0]),
        Parameter("gap", {"start": 1e-4, "stop": 2.0, "num": 40, "spacing": "log"}, "1",
                  "scaled gaps xi over which the largest error is taken", low=0.0,
                  low_inclusive=False),
        Parameter("reference_terms", 400, "1", "terms of the reference series (its own "
                  "convergence estimate is recorded as reference_error_estimate)", kind="int",
                  low=8, high=400),
        Parameter("repeats", 3, "1", "timing repeats (the best is kept)", kind="int", low=1,
                  high=100),
    )
    sweepable = frozenset({"terms", "size_ratio", "gap"})
    outputs = (
        Output("max_relative_error", "1", "largest relative error over the gaps",
               "against the series with reference_terms terms; not resolved where below "
               "reference_error_estimate"),
        Output("reference_error_estimate", "1", "largest relative convergence estimate of "
               "the reference over the gaps", "the reference's own error: the floor below which "
               "max_relative_error is not resolved"),
        Output("max_error_estimate", "1", "largest relative convergence estimate over the gaps",
               "the truncated series' own estimate of its error over its value, largest over "
               "the gaps: what the series would report without a reference"),
        _WALL,
        Output("setup_time", "s", "time to compute the coefficients from scratch",
               "one-off cost per process of the recurrence for this many terms (a timing, "
               "like wall_time: it differs between runs)"),
    )
    default_outputs = ("max_relative_error", "max_error_estimate", "reference_error_estimate",
                       "wall_time")
    plots = {"work-precision": "solderpaste.plot.hydrodynamics:plot_resistance_work_precision"}

    def run(self, scene: Scene, *, executor, progress: bool = False):
        import numpy as np
        import xarray as xr

        from solderpaste.hydrodynamics import jeffrey_onishi as jo

        terms = [int(t) for t in scene.values("terms")]
        lam = np.asarray(scene.values("size_ratio"), dtype=float)
        xi = np.asarray(scene.values("gap"), dtype=float)
        ref_terms = scene.parameters["reference_terms"]
        if max(terms) > ref_terms:
            raise SceneError(f"{self.name}: terms up to {max(terms)} exceed reference_terms = "
                             f"{ref_terms}; the reference must be the longest series.")
        functions = list(jo.FUNCTIONS)
        tasks = []
        reference_error = np.empty((len(functions), lam.size))
        for f, function in enumerate(functions):
            for i, lv in enumerate(lam):
                reference, estimate = jo.resistance(function, xi, lv, terms=ref_terms)
                reference_error[f, i] = np.max(estimate / np.abs(reference))
                for t in terms:
                    tasks.append((function, t, float(lv), xi, reference,
                                  scene.parameters["repeats"]))
        results = map_points(_work_precision_point, tasks, executor=executor, seed=scene.seed,
                             progress=progress, description="resistance work-precision")
        shape = (len(functions), lam.size, len(terms))
        dims = ("function", "size_ratio", "terms")
        data = {}
        for name, key in (("max_relative_error", "error"), ("max_error_estimate", "estimate"),
                          ("wall_time", "wall_time")):
            if name == "wall_time" or scene.wants(name):
                values = np.array([r[key] for r in results]).reshape(shape)
                data[name] = (dims, values, _attrs(self.output(name)))
        data["reference_error_estimate"] = (dims[:2], reference_error,
                                            _attrs(self.output("reference_error_estimate")))
        if scene.wants("setup_time"):
            setup = map_points(_setup_point, [(f, t) for f in functions for t in terms],
                               executor=executor, seed=scene.seed, progress=progress,
                               description="coefficient set-up")
            data["setup_time"] = (("function", "terms"),
                                  np.array(setup).reshape(len(functions), len(terms)),
                                  _attrs(self.output("setup_time")))
        coords = {
            "function": ("function", functions, {"long_name": "resistance function"}),
            "size_ratio": ("size_ratio", lam, {"units": "1", "long_name": "size ratio a2/a1"}),
            "terms": ("terms", np.asarray(terms), {"units": "1",
                                                   "long_name": "terms of the series"}),
        }
        ds = xr.Dataset(data, coords=coords)
        ds.attrs.update({"reference": f"the same resummed series at {int(ref_terms)} terms "
                         "(jeffrey_onishi.resistance); its own error: reference_error_estimate",
                         "reference_terms": int(ref_terms), "gap_min": float(xi.min()),
                         "gap_max": float(xi.max()), "num_gaps": int(xi.size)})
        return ds


# -- force-ratio (Figures 6.12-6.14) -------------------------------------------------------------
def _force_ratio_point(name: str, params: dict[str, Any], alpha, eps, *, seed=None):
    """One model's dimensionless forces ``F/(pi eta u r)`` for the grid (gap_ratio, size_ratio)."""
    import numpy as np

    from solderpaste.hydrodynamics import thesis

    model = _load(name, params)
    a, e = np.meshgrid(np.asarray(alpha, float), np.asarray(eps, float), indexing="xy")
    beta = thesis.partner_size_ratio(a)
    big_delta = thesis.equal_distance_gap_ratio(a, e)
    xi_u = 2.0 * big_delta / (a + beta)
    lam_u = beta / a
    one = np.ones_like(e)
    start = time.perf_counter()
    out = {
        # F = 6 pi mu a1 U X, a1 = alpha r: F/(pi mu U r) = 6 alpha X
        "force_along_equal": 6.0 * _quietly(model.squeeze, e, one, errors="nan"),
        "force_along_unequal": 6.0 * a * _quietly(model.squeeze, xi_u, lam_u, errors="nan"),
        "force_across_equal": 6.0 * _quietly(model.shear, e, one, errors="nan"),
        "force_across_unequal": 6.0 * a * _quietly(model.shear, xi_u, lam_u, errors="nan"),
    }
    out["wall_time"] = time.perf_counter() - start
    inside = (model.in_declared_range(e, one, which="shear")
              & model.in_declared_range(xi_u, lam_u, which="shear")
              & model.in_declared_range(e, one) & model.in_declared_range(xi_u, lam_u))
    out["inside"] = inside.astype(np.int8)
    out["beta"], out["delta"] = beta, big_delta
    return out


class ForceRatio(Study):
    """The thesis' unequal pair against an equal pair of the same volume and centre distance.

    ``r1 = alpha r``, ``r2 = beta r`` with ``beta = (2 - alpha^3)^(1/3)`` and gap
    ``Delta r = (2 + epsilon - alpha - beta) r`` against two spheres ``r`` at gap
    ``epsilon r``: the forces along and across the line of centres, divided by
    ``pi eta u r`` (Figures 6.12, 6.13), and their ratios ``f_par``, ``f_perp`` (6.31), (6.32),
    Figure 6.14), for each resistance model: the thesis' own (6.21), (6.25) by default, and the
    exact resistance, on which the comparison can be repeated beyond the thesis.
    """

    name = "force-ratio"
    summary = "Unequal against equal pair at equal volume and centre distance (Figs 6.12-6.14)"
    title = "Effect of the size ratio on the forces between neighbours (thesis Figures 6.12-6.14)"
    model_slots = (ModelSlot("resistance", swept_dimensions=False,
                             many=True, required=False, default=(
        {"name": "thesis-asymptote", "across": "6.25", "label": "thesis (6.21), (6.25)"},
        {"name": "jeffrey-onishi", "label": "exact (Jeffrey & Onishi)"},
    ), description="the resistance models compared"),)
    model_options = (_LABEL,)
    parameters = (
        Parameter("size_ratio", {"start": 0.5, "stop": 1.0, "num": 51}, "1",
                  "alpha = r1/r of the smaller sphere of the unequal pair", low=0.0,
                  high=1.25, low_inclusive=False),
        Parameter("gap_ratio", 0.15, "1", "epsilon = delta/r of the equal pair (0.15: the mean "
                  "gap at phi = 0.5, chapter 5)", low=0.0, low_inclusive=False),
    )
    sweepable = frozenset({"size_ratio", "gap_ratio"})
    outputs = (
        Output("force_ratio_along", "1", "force ratio f_par along the line of centres",
               "F_par12/F_par (6.31)"),
        Output("force_ratio_across", "1", "force ratio f_perp across the line of centres",
               "F_perp12/F_perp (6.32)"),
        Output("force_along_equal", "1", "force along the line of centres, equal pair",
               "F_par/(pi eta u r) (6.22)"),
        Output("force_along_unequal", "1", "force along the line of centres, unequal pair",
               "F_par12/(pi eta u r) (6.29)"),
        Output("force_across_equal", "1", "force across the line of centres, equal pair",
               "F_perp/(pi eta u r) (6.26)"),
        Output("force_across_unequal", "1", "force across the line of centres, unequal pair",
               "F_perp12/(pi eta u r) (6.30)"),
        Output("partner_size_ratio", "1", "beta = r2/r of the larger sphere",
               "(2 - alpha^3)^(1/3), equal total volume"),
        Output("unequal_gap_ratio", "1", "Delta = delta_12/r of the unequal pair",
               "2 + epsilon - alpha - beta, equal centre distance"),
        _RANGE,
        _WALL,
    )
    default_outputs = ("force_ratio_along", "force_ratio_across", "force_along_equal",
                       "force_along_unequal", "force_across_equal", "force_across_unequal",
                       "partner_size_ratio", "unequal_gap_ratio", "within_declared_range",
                       "wall_time")
    plots = {"figure-6-14": "solderpaste.plot.hydrodynamics:plot_force_ratio",
             "figures-6-12-6-13": "solderpaste.plot.hydrodynamics:plot_pair_forces"}

    def run(self, scene: Scene, *, executor, progress: bool = False):
        import numpy as np
        import xarray as xr

        choices = _fixed_choices(scene, self.name)
        alpha = np.asarray(scene.values("size_ratio"), dtype=float)
        eps = np.asarray(scene.values("gap_ratio"), dtype=float)
        if np.any(alpha >= 2.0 ** (1.0 / 3.0)):
            raise SceneError(f"{self.name}: size_ratio must stay below 2^(1/3) (equal volume).")
        tasks = [(c.name, c.params, alpha, eps) for c in choices]
        results = map_points(_force_ratio_point, tasks, executor=executor, seed=scene.seed,
                             progress=progress, description="force ratio")
        dims = ("model", "gap_ratio", "size_ratio")
        data: dict[str, Any] = {}

        def stack(key):
            return np.stack([r[key] for r in results])

        with np.errstate(invalid="ignore", divide="ignore"):
            derived = {
                "force_ratio_along": stack("force_along_unequal") / stack("force_along_equal"),
                "force_ratio_across": stack("force_across_unequal") / stack("force_across_equal"),
            }
        for key in ("force_along_equal", "force_along_unequal", "force_across_equal",
                    "force_across_unequal"):
            derived[key] = stack(key)
        for key, values in derived.items():
            if scene.wants(key):
                data[key] = (dims, values, _attrs(self.output(key)))
        if scene.wants("partner_size_ratio"):
            data["partner_size_ratio"] = (("size_ratio",), results[0]["beta"][0],
                                          _attrs(self.output("partner_size_ratio")))
        if scene.wants("unequal_gap_ratio"):
            data["unequal_gap_ratio"] = (("gap_ratio", "size_ratio"), results[0]["delta"],
                                         _attrs(self.output("unequal_gap_ratio")))
        if scene.wants("within_declared_range"):
            data["within_declared_range"] = (dims, stack("inside"), _range_attrs())
        if scene.wants("wall_time"):
            data["wall_time"] = (("model",), np.array([r["wall_time"] for r in results]),
                                 _attrs(_WALL))
        coords = _model_coords(choices)
        coords["size_ratio"] = ("size_ratio", alpha, {"units": "1",
                                                      "long_name": "size ratio alpha = r1/r"})
        coords["gap_ratio"] = ("gap_ratio", eps, {"units": "1",
                                                  "long_name": "gap ratio epsilon = delta/r"})
        return xr.Dataset(data, coords=coords)


# -- wall-resistance ((3.6), (3.7)) --------------------------------------------------------------
def _wall_point(name: str, params: dict[str, Any], eps, layer: float, reference: float, *,
                seed=None):
    import numpy as np

    model = _load(name, params)
    lam = np.full_like(np.asarray(eps, float), np.inf)
    start = time.perf_counter()
    parallel = _quietly(model.shear, eps, lam, errors="nan")
    normal = _quietly(model.squeeze, eps, lam, errors="nan")
    wall_time = time.perf_counter() - start
    pair = _quietly(model.shear, np.array([layer, reference]), np.array([np.inf, np.inf]),
                    errors="nan")
    inside_parallel = model.in_declared_range(eps, lam, which="shear")
    inside_normal = model.in_declared_range(eps, lam, which="squeeze")
    return {"parallel": parallel, "normal": normal, "ratio": float(pair[0] / pair[1]),
            "inside": (inside_parallel & inside_normal).astype(np.int8),
            "inside_parallel": inside_parallel.astype(np.int8),
            "inside_normal": inside_normal.astype(np.int8), "wall_time": wall_time}


_RANGE_PARALLEL = Output(
    "within_declared_range_parallel", "1",
    "inside the model's declared range for motion parallel to the wall",
    "1 where the point is inside the domain of the model's parallel (shear) resistance and "
    "below its declared max_gap, 0 where an asymptote was evaluated beyond it")
_RANGE_NORMAL = Output(
    "within_declared_range_normal", "1",
    "inside the model's declared range for motion normal to the wall",
    "1 where the point is inside the domain of the model's normal (squeeze) resistance and "
    "below its declared max_gap, 0 where an asymptote was evaluated beyond it")


class WallResistance(Study):
    """A sphere near a plane wall (the squeegee blade): the thesis' (3.6) against Goldman, Cox
    & Brenner (parallel) and Brenner's exact normal resistance, and the liquid-rich-layer
    effect of (3.7): ``R(layer_gap_ratio)/R(reference_gap_ratio)`` when every particle's gap
    is that fraction of its radius (independent of the radii).

    Resistances are ``F/(6 pi eta a V)``; every model must accept ``lam = inf``.
    ``within_declared_range_parallel`` and ``within_declared_range_normal`` flag each
    direction's own range (a model may declare its parallel series for small gaps only and
    its normal resistance for every gap); ``within_declared_range`` is their AND.
    """

    name = "wall-resistance"
    summary = "Sphere-wall resistance: (3.6) against Goldman-Cox-Brenner and Brenner; (3.7)"
    title = "Resistance of a plane wall on a sphere: the squeegee's (3.6), (3.7) against theory"
    model_slots = (ModelSlot("resistance", swept_dimensions=False,
                             many=True, required=False, default=(
        {"name": "thesis-asymptote", "label": "thesis (3.6)"},
        {"name": "sphere-wall", "label": "Goldman-Cox-Brenner, Brenner"},
        {"name": "sphere-wall", "parallel": "faxen", "label": "Faxen, Brenner"},
    ), description="sphere-wall resistance models (lam = inf)"),)
    model_options = (_LABEL,)
    parameters = (
        Parameter("gap_ratio", {"start": 1e-3, "stop": 2.0, "num": 61, "spacing": "log"}, "1",
                  "delta/a, gap over particle radius", low=0.0, low_inclusive=False),
        Parameter("reference_gap_ratio", 0.2, "1", "gap ratio without vibration (3.1.3)",
                  low=0.0, low_inclusive=False),
        Parameter("layer_gap_ratio", 0.3, "1", "gap ratio with the liquid-rich layer (3.1.3)",
                  low=0.0, low_inclusive=False),
    )
    sweepable = frozenset({"gap_ratio"})
    outputs = (
        Output("parallel_resistance", "1", "resistance to motion parallel to the wall",
               "F/(6 pi eta a V)"),
        Output("normal_resistance", "1", "resistance to motion normal to the wall",
               "F/(6 pi eta a V)"),
        Output("squeegee_resistance_ratio", "1", "resistance with the liquid-rich layer over "
               "without", "(3.7) with gaps layer_gap_ratio r_i over reference_gap_ratio r_i"),
        _RANGE,
        _RANGE_PARALLEL,
        _RANGE_NORMAL,
        _WALL,
    )
    default_outputs = ("parallel_resistance", "normal_resistance", "squeegee_resistance_ratio",
                       "within_declared_range", "within_declared_range_parallel",
                       "within_declared_range_normal", "wall_time")
    plots = {"wall-resistance": "solderpaste.plot.hydrodynamics:plot_wall_resistance"}

    def run(self, scene: Scene, *, executor, progress: bool = False):
        import numpy as np
        import xarray as xr

        from solderpaste.core.registry import get_registry

        choices = _fixed_choices(scene, self.name)
        for c in choices:
            cls = get_registry().load_class("resistance", c.name)
            if not (cls.wall_only or cls.max_size_ratio == math.inf):
                raise SceneError(f"{self.name}: resistance model {c.name!r} has no wall limit "
                                 f"(its size ratios end at {cls.max_size_ratio:g}); use "
                                 "'sphere-wall' or 'thesis-asymptote'.")
        eps = np.asarray(scene.values("gap_ratio"), dtype=float)
        p = scene.parameters
        tasks = [(c.name, c.params, eps, p["layer_gap_ratio"], p["reference_gap_ratio"])
                 for c in choices]
        results = map_points(_wall_point, tasks, executor=executor, seed=scene.seed,
                             progress=progress, description="wall resistance")
        data: dict[str, Any] = {}
        for name, key in (("parallel_resistance", "parallel"), ("normal_resistance", "normal")):
            if scene.wants(name):
                data[name] = (("model", "gap_ratio"), np.stack([r[key] for r in results]),
                              _attrs(self.output(name)))
        if scene.wants("squeegee_resistance_ratio"):
            data["squeegee_resistance_ratio"] = (
                ("model",), np.array([r["ratio"] for r in results]),
                _attrs(self.output("squeegee_resistance_ratio")))
        for output, key in ((_RANGE, "inside"), (_RANGE_PARALLEL, "inside_parallel"),
                            (_RANGE_NORMAL, "inside_normal")):
            if scene.wants(output.name):
                data[output.name] = (("model", "gap_ratio"),
                                     np.stack([r[key] for r in results]), _range_attrs(output))
        if scene.wants("wall_time"):
            data["wall_time"] = (("model",), np.array([r["wall_time"] for r in results]),
                                 _attrs(_WALL))
        coords = _model_coords(choices)
        coords["gap_ratio"] = ("gap_ratio", eps, {"units": "1",
                                                  "long_name": "gap over particle radius"})
        ds = xr.Dataset(data, coords=coords)
        ds.attrs.update({"reference_gap_ratio": float(p["reference_gap_ratio"]),
                         "layer_gap_ratio": float(p["layer_gap_ratio"])})
        return ds


# -- force-balance ---------------------------------------------------------------------------------
class ForceBalance(Study):
    """The forces on a solder particle in a paste (6.2.1): lubrication along (6.22) and across
    (6.26) the line of centres of an equal pair, the double-layer repulsion (6.27), (6.28) and
    Stokes' drag (6.20); the Peclet (6.18) and Reynolds (6.19) numbers and the regime they imply.

    The electrostatic parameters are illustrative: the thesis notes their values are not known
    for solder pastes. ``negligible_gap`` is the thesis' ``4.5`` Debye lengths;
    ``crossover_gap`` is where the repulsion falls below ``negligible_fraction`` of the
    lubrication force along the line of centres.
    """

    name = "force-balance"
    summary = "Lubrication, electrostatic and Stokes forces; Peclet and Reynolds numbers"
    title = "Forces on a particle in a solder paste (thesis 6.2.1)"
    parameters = (
        Parameter("radius", 15e-6, "m", "particle radius", low=0.0, low_inclusive=False),
        Parameter("gap_ratio", {"start": 1e-3, "stop": 0.9, "num": 60, "spacing": "log"}, "1",
                  "epsilon = delta/r", low=0.0, high=1.0, low_inclusive=False,
                  high_inclusive=False),
        Parameter("relative_velocity", 1e-4, "m/s", "relative velocity of neighbours",
                  low=0.0, low_inclusive=False),
        Parameter("shear_rate", 100.0, "1/s", "shear rate of the paste", low=0.0,
                  low_inclusive=False),
        Parameter("viscosity", 1.0, "Pa s", "viscosity of the flux/vehicle", low=0.0,
                  low_inclusive=False),
        Parameter("temperature", 298.15, "K", "absolute temperature", low=0.0,
                  low_inclusive=False),
        Parameter("liquid_density", 1000.0, "kg/m3", "density of the flux/vehicle", low=0.0,
                  low_inclusive=False),
        Parameter("debye_length", 10e-9, "m", "Debye length 1/kappa", low=0.0,
                  low_inclusive=False),
        Parameter("surface_potential", 0.05, "V", "surface potential of the particles"),
        Parameter("permittivity", 20 * 8.8541878128e-12, "F/m", "absolute permittivity of "
                  "the liquid (20 epsilon_0 by default)", low=0.0, low_inclusive=False),
        Parameter("negligible_fraction", 0.01, "1", "a force below this fraction of another "
                  "is negligible", low=0.0, high=1.0, low_inclusive=False),
    )
    sweepable = frozenset({"gap_ratio"})
    outputs = (
        Output("lubrication_force_along", "N", "lubrication force along the line of centres",
               "(6.22)"),
        Output("lubrication_force_across", "N", "lubrication force across the line of centres",
               "(6.26)"),
        Output("electrostatic_force", "N", "double-layer repulsion", "(6.27), (6.28)"),
        Output("electrostatic_to_lubrication", "1", "repulsion over lubrication force along",
               "electrostatic_force (6.27), (6.28) over lubrication_force_along (6.22) at each "
               "gap: where it is small, the double layer does not matter"),
        Output("stokes_drag", "N", "Stokes drag at the relative velocity", "(6.20)"),
        Output("peclet_number", "1", "Peclet number", "(6.18)"),
        Output("reynolds_number", "1", "particle Reynolds number", "(6.19)"),
        Output("negligible_gap", "m", "gap beyond which the repulsion is negligible",
               "4.5 Debye lengths (6.2.1 C)"),
        Output("crossover_gap", "m", "gap beyond which the repulsion is below "
               "negligible_fraction of the lubrication force along",
               "the surface gap where electrostatic_to_lubrication falls to "
               "negligible_fraction, for the given radius, Debye length, surface potential, "
               "relative velocity and viscosity (0: below it at every gap)"),
    )
    default_outputs = tuple(o.name for o in outputs)
    plots = {"forces": "solderpaste.plot.hydrodynamics:plot_force_balance"}

    def run(self, scene: Scene, *, executor, progress: bool = False):
        import numpy as np
        import xarray as xr

        from solderpaste.hydrodynamics import thesis

        p = scene.parameters
        eps = np.asarray(scene.values("gap_ratio"), dtype=float)
        r, u, eta = p["radius"], p["relative_velocity"], p["viscosity"]
        gap = eps * r
        values = {
            "lubrication_force_along": thesis.lubrication_force_along_equal(r, gap, u, eta),
            "lubrication_force_across": thesis.lubrication_force_across_equal(r, gap, u, eta),
            "electrostatic_force": thesis.electrostatic_repulsion(
                r, gap, p["debye_length"], p["surface_potential"], p["permittivity"]),
        }
        values["electrostatic_to_lubrication"] = (values["electrostatic_force"]
                                                  / values["lubrication_force_along"])
        regime = thesis.flow_regime(2 * r, p["shear_rate"], eta, p["temperature"],
                                    p["liquid_density"])
        scalars = {
            "stokes_drag": thesis.stokes_drag(r, u, eta),
            "peclet_number": regime["peclet_number"],
            "reynolds_number": regime["reynolds_number"],
            "negligible_gap": thesis.electrostatic_negligible_gap(p["debye_length"]),
            "crossover_gap": thesis.electrostatic_crossover_gap(
                r, p["debye_length"], p["surface_potential"], p["permittivity"], u, eta,
                fraction=p["negligible_fraction"]),
        }
        data: dict[str, Any] = {}
        for key, value in values.items():
            if scene.wants(key):
                data[key] = (("gap_ratio",), np.asarray(value, float), _attrs(self.output(key)))
        for key, value in scalars.items():
            if scene.wants(key):
                data[key] = ((), float(value), _attrs(self.output(key)))
        coords = {"gap_ratio": ("gap_ratio", eps, {"units": "1",
                                                   "long_name": "gap ratio epsilon = delta/r"})}
        ds = xr.Dataset(data, coords=coords)
        ds.attrs.update({
            "brownian_motion": "important" if regime["brownian"] else "negligible (Pe >> 1)",
            "particle_inertia": "important" if regime["inertial"] else "negligible (Re << 1)",
            "radius": float(r), "relative_velocity": float(u), "viscosity": float(eta),
        })
        return ds


# -- three-particle (4.1) --------------------------------------------------------------------------
class ThreeParticle(Study):
    """The three-particle argument (4.1): the middle one of three equal particles on a line,
    gaps ``h + dh`` and ``h - dh``, feels the lubrication force
    ``pi eta u r ln[1 + r(2h + r)/(h^2 - dh^2)]``, least when it sits in the middle.
    """

    name = "three-particle"
    summary = "The three-particle argument (4.1): an evenly spaced particle feels the least force"
    title = "Lubrication force on the middle of three particles (thesis (4.1), Figure 4.30)"
    parameters = (
        Parameter("radius", 15e-6, "m", "particle radius", low=0.0, low_inclusive=False),
        Parameter("mean_gap_ratio", [0.1, 0.15, 0.22], "1", "mean gap h over the radius",
                  low=0.0, low_inclusive=False),
        Parameter("offset_ratio", {"start": -0.9, "stop": 0.9, "num": 73}, "1",
                  "offset dh over the mean gap h", low=-1.0, high=1.0, low_inclusive=False,
                  high_inclusive=False),
        Parameter("relative_velocity", 1e-4, "m/s", "relative velocity of the neighbours",
                  low=0.0, low_inclusive=False),
        Parameter("viscosity", 1.0, "Pa s", "viscosity of the vehicle", low=0.0,
                  low_inclusive=False),
    )
    sweepable = frozenset({"mean_gap_ratio", "offset_ratio"})
    outputs = (
        Output("force", "N", "lubrication force on the middle particle", "(4.1)"),
        Output("force_over_even", "1", "force over the force when evenly spaced",
               "F(dh)/F(0) >= 1"),
    )
    default_outputs = ("force", "force_over_even")
    plots = {"three-particle": "solderpaste.plot.hydrodynamics:plot_three_particle"}

    def run(self, scene: Scene, *, executor, progress: bool = False):
        import numpy as np
        import xarray as xr

        from solderpaste.hydrodynamics import thesis

        p = scene.parameters
        h = np.asarray(scene.values("mean_gap_ratio"), dtype=float)[:, None] * p["radius"]
        offset = np.asarray(scene.values("offset_ratio"), dtype=float)[None, :]
        args = (p["relative_velocity"], p["viscosity"])
        force = thesis.three_particle_force(p["radius"], h, offset * h, *args)
        even = thesis.three_particle_force(p["radius"], h, 0.0 * h, *args)
        dims = ("mean_gap_ratio", "offset_ratio")
        data = {}
        if scene.wants("force"):
            data["force"] = (dims, force, _attrs(self.output("force")))
        if scene.wants("force_over_even"):
            data["force_over_even"] = (dims, force / even, _attrs(self.output("force_over_even")))
        coords = {
            "mean_gap_ratio": ("mean_gap_ratio", h[:, 0] / p["radius"],
                               {"units": "1", "long_name": "mean gap over radius h/r"}),
            "offset_ratio": ("offset_ratio", offset[0],
                             {"units": "1", "long_name": "offset over mean gap dh/h"}),
        }
        return xr.Dataset(data, coords=coords)
