"""Gamba's analytical estimates of the random packing density (thesis 5.2.1, (5.2)-(5.4)) by
cubature, with each rule's error against its run time (:mod:`solderpaste.packing.gamba`)."""

from __future__ import annotations

import math
import time
import warnings
from typing import Any

from solderpaste.core.parameters import Parameter
from solderpaste.core.study import Output, Study
from solderpaste.studies.scene import Scene
from solderpaste.studies.sweep import map_points

__all__ = ["GambaEstimate"]

#: The estimates, as in :data:`solderpaste.packing.gamba.ESTIMATES` (not imported here: the
#: scene is parsed before any model module is).
_ESTIMATES = ("two-dimensional", "as-printed", "cosine-volume", "cosine-density",
              "angle-volume", "angle-density")
#: Each rule's prefix in the Dataset's variable names, and the knob it is swept over.
_RULES = {"gauss-legendre": ("gauss_legendre", "order"), "quadpack": ("quadpack", "tolerance"),
          "genz-malik": ("genz_malik", "tolerance")}
_RULE_NAMES = {"gauss-legendre": "product Gauss-Legendre", "quadpack": "QUADPACK nquad",
               "genz-malik": "Genz-Malik"}
#: A timed repeat lasts at least this long: a call of microseconds is looped (as timeit's
#: autorange does), so the clock's resolution and call overhead do not set the time.
_MIN_REPEAT_TIME = 1e-3


_attrs = Output.attrs  # units, long_name, description and extra attributes


def _rule_outputs(rule: str) -> tuple[Output, ...]:
    prefix, knob = _RULES[rule]
    name = _RULE_NAMES[rule]
    per = "points per axis" if knob == "order" else "relative tolerance"
    outs = [
        Output(f"{prefix}_density", "1", f"{name}: packing density",
               f"the estimate by the rule, against its {per}"),
        Output(f"{prefix}_error", "1", f"{name}: relative error of the packing density",
               "against packing_density (pi^2/12, or mpmath to 30 digits); exactly 0 where "
               "the rule gives the reference's double"),
        Output(f"{prefix}_wall_time", "s", f"{name}: wall-clock time",
               f"best of repeats, after one untimed call; a call under {_MIN_REPEAT_TIME:g} s "
               "is repeated within a timing and the time divided"),
        Output(f"{prefix}_evaluations", "1", f"{name}: integrand evaluations",
               "points at which the rule evaluated the integrand: its cost in calls, "
               f"against its {per}"),
    ]
    if knob == "tolerance":
        outs.insert(2, Output(f"{prefix}_error_estimate", "1",
                              f"{name}: the rule's own relative error estimate",
                              "its absolute estimate over the integral"))
        outs.append(Output(f"{prefix}_converged", "1", f"{name}: whether it met its tolerance",
                           "1 if the rule reports meeting its tolerance, else 0"))
    return tuple(outs)


_REFERENCE = Output("packing_density", "1", "packing density of the estimate",
                    "pi^2/12 in two dimensions (5.3); each averaging's value to 30 digits by "
                    "mpmath in three (solderpaste.packing.gamba.REFERENCE_DIGITS)")


def _timed(call, repeats: int) -> tuple[Any, float]:
    """``(result, seconds)``: the result of a first, untimed call (imports, caches), and the
    best of ``repeats`` timings of the call."""
    result = call()
    start = time.perf_counter()
    call()
    first = time.perf_counter() - start
    loops = 1 if first >= _MIN_REPEAT_TIME else min(1000, math.ceil(
        _MIN_REPEAT_TIME / max(first, 1e-9)))
    best = first if loops == 1 else math.inf
    for _ in range(repeats - (1 if loops == 1 else 0)):
        start = time.perf_counter()
        for _ in range(loops):
            call()
        best = min(best, (time.perf_counter() - start) / loops)
    return result, best


def _estimate_point(estimate: str, orders, tolerances, rules, repeats: int, *, seed=None):
    """Every wanted rule at every order or tolerance, for one estimate."""
    from solderpaste.packing import gamba

    reference = gamba.reference_density(estimate)
    out: dict[str, Any] = {"reference": reference}
    for rule in rules:
        _, knob = _RULES[rule]
        settings = orders if knob == "order" else tolerances
        rows = []
        for value in settings:
            if rule == "genz-malik" and estimate == "two-dimensional":
                rows.append(None)  # a one-dimensional integral: the rule needs two axes
                continue
            options = {"order": value} if knob == "order" else {"tolerance": value}
            res, seconds = _timed(lambda: gamba.cubature(estimate, rule, **options), repeats)
            rows.append((res, seconds))
        out[rule] = rows
    return out


class GambaEstimate(Study):
    """Gamba's packing densities (5.3), (5.4) for each reading of its averaging, and the error
    against run time of three cubature rules evaluating them.

    For each ``estimate`` (the two-dimensional pi^2/12 and the five readings of (5.4): see
    :mod:`solderpaste.packing.gamba`): the packing density (``packing_density``, pi^2/12 or
    the 30-digit mpmath value), and for product Gauss-Legendre over ``order`` (points per
    axis), QUADPACK's nested adaptive quadrature and Genz-Malik's adaptive cubature over
    ``tolerance``: the density, its relative error against ``packing_density``, the wall time
    (best of ``repeats`` after an untimed call) and the integrand evaluations; the adaptive
    rules also give their own error estimate and whether they met the tolerance. Genz-Malik is
    NaN for the two-dimensional estimate, a one-dimensional integral. Only the rules whose
    variables the scene asks for are run.
    """

    name = "gamba-estimate"
    summary = ("Gamba's analytical packing densities (5.2)-(5.4) by cubature, with error "
               "against run time")
    title = "Gamba's estimates of the random packing density (5.3), (5.4): error against run time"
    parameters = (
        Parameter("estimate", list(_ESTIMATES), "", "the estimates: 'two-dimensional' (5.3) "
                  "and the readings of (5.4)'s averaging (default reading 'cosine-density')",
                  kind="str", choices=_ESTIMATES),
        Parameter("order", [1, 2, 3, 4, 6, 8, 10, 12, 16], "1", "Gauss-Legendre points per "
                  "axis", kind="int", low=1, high=200),
        Parameter("tolerance", [1e-2, 1e-4, 1e-6, 1e-8], "1", "relative tolerances of "
                  "QUADPACK and Genz-Malik (Genz-Malik takes seconds from 1e-10)", low=1e-12,
                  high=0.1),
        Parameter("repeats", 3, "1", "timing repeats (the best is kept)", kind="int", low=1,
                  high=100),
    )
    sweepable = frozenset({"estimate", "order", "tolerance"})
    outputs = (_REFERENCE, *(o for rule in _RULES for o in _rule_outputs(rule)))
    default_outputs = tuple(o.name for o in outputs)
    plots = {"work-precision": "solderpaste.plot.gamba:plot_work_precision"}

    def run(self, scene: Scene, *, executor, progress: bool = False):
        import numpy as np
        import xarray as xr

        estimates = list(scene.values("estimate"))
        orders = [int(o) for o in scene.values("order")]
        tolerances = [float(t) for t in scene.values("tolerance")]
        rules = [r for r in _RULES if any(scene.wants(o.name) for o in _rule_outputs(r))]
        if "genz-malik" in rules:
            from scipy import integrate

            if not hasattr(integrate, "cubature"):
                import scipy

                warnings.warn(f"{self.name}: Genz-Malik needs scipy.integrate.cubature (scipy "
                              f"1.15 or later), and this is scipy {scipy.__version__}: its "
                              "variables are left out; upgrade scipy to have them.",
                              UserWarning, stacklevel=2)
                rules.remove("genz-malik")
        tasks = [(e, orders, tolerances, rules, scene.parameters["repeats"]) for e in estimates]
        results = map_points(_estimate_point, tasks, executor=executor, seed=scene.seed,
                             progress=progress, description="gamba cubature")
        data: dict[str, Any] = {}
        if scene.wants("packing_density"):
            data["packing_density"] = ("estimate", np.array([r["reference"] for r in results]),
                                       _attrs(_REFERENCE))
        for rule in rules:
            prefix, knob = _RULES[rule]
            n = len(orders) if knob == "order" else len(tolerances)
            fields = {"density": np.full((len(estimates), n), np.nan),
                      "error": np.full((len(estimates), n), np.nan),
                      "error_estimate": np.full((len(estimates), n), np.nan),
                      "wall_time": np.full((len(estimates), n), np.nan),
                      "evaluations": np.zeros((len(estimates), n), np.int64),
                      "converged": np.zeros((len(estimates), n), np.int8)}
            for i, res in enumerate(results):
                for j, row in enumerate(res[rule]):
                    if row is None:
                        continue
                    cub, seconds = row
                    fields["density"][i, j] = cub.density
                    fields["error"][i, j] = abs(cub.density - res["reference"]) / res["reference"]
                    fields["error_estimate"][i, j] = cub.error_estimate
                    fields["wall_time"][i, j] = seconds
                    fields["evaluations"][i, j] = cub.evaluations
                    fields["converged"][i, j] = int(cub.converged)
            for out in _rule_outputs(rule):
                if not scene.wants(out.name):
                    continue
                field = out.name[len(prefix) + 1:]
                extra = ({"flag_values": np.array([0, 1], dtype=np.int8),
                          "flag_meanings": "not_converged converged"}
                         if field == "converged" else {})
                data[out.name] = (("estimate", knob), fields[field], _attrs(out, **extra))
        coords = {
            "estimate": ("estimate", estimates, {"long_name": "Gamba's estimate: the "
                                                 "two-dimensional (5.3) or a reading of (5.4)"}),
            "dimension": ("estimate", np.array([2 if e == "two-dimensional" else 3
                                                for e in estimates], np.int64),
                          {"units": "1", "long_name": "dimension of the packing",
                           "description": "2 for the two-dimensional estimate (5.3), 3 for "
                           "the readings of (5.4)"}),
            "order": ("order", np.asarray(orders, np.int64),
                      {"units": "1", "long_name": "Gauss-Legendre points per axis"}),
            "tolerance": ("tolerance", np.asarray(tolerances, float),
                          {"units": "1", "long_name": "relative tolerance of the adaptive rules"}),
        }
        ds = xr.Dataset(data, coords=coords)
        from solderpaste.packing.gamba import DEFAULT_AVERAGING

        ds.attrs.update({"default_averaging": DEFAULT_AVERAGING,
                         "repeats": int(scene.parameters["repeats"]),
                         "rules": " ".join(rules)})
        return ds
