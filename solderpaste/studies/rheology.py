"""Paste rheology studies: oscillatory shear (3.10–3.17, 4.1.4), superposed steady and
oscillatory shear (Jomha et al., Figure 3.9) with its work-precision, and flow-curve fits."""

from __future__ import annotations

import json
import math
import time
from typing import Any

from solderpaste.core.errors import SceneError
from solderpaste.core.parameters import Parameter
from solderpaste.core.study import ModelSlot, Output, Study
from solderpaste.studies.scene import Scene
from solderpaste.studies.sweep import map_points

__all__ = ["FlowCurveFit", "OscillatoryShear", "SuperposedShear", "SuperposedShearWorkPrecision"]

_LABEL = Parameter("label", None, "", "the curve's label in the Dataset's model coordinate",
                   kind="str", optional=True)
_WALL = Output("wall_time", "s", "wall-clock time of the computation",
               "what the computation cost, for error against run time")


def _model_entries(choices) -> list[tuple[str, str, dict[str, Any]]]:
    """One ``(label, name, parameters)`` per model and swept-parameter point: the ``model``
    dimension (swept parameters are spelled out in the label)."""
    out = []
    for choice in choices:
        for point in choice.points():
            swept = {k: point[k] for k in choice.sweeps}
            label = choice.label()
            if swept:
                label += " (" + ", ".join(f"{k}={v:g}" for k, v in swept.items()) + ")"
            out.append((label, choice.name, point))
    labels = [e[0] for e in out]
    if len(set(labels)) != len(labels):
        raise SceneError(f"flow curves {labels} are not distinct; give each a distinct label.")
    return out


def _model_coords(entries) -> dict[str, Any]:
    return {
        "model": ("model", [e[0] for e in entries], {"long_name": "flow curve"}),
        "model_name": ("model", [e[1] for e in entries],
                       {"long_name": "registry name of the flow curve",
                        "description": "the plugin name the flow curve was loaded by"}),
        "model_parameters": ("model", [json.dumps(e[2], sort_keys=True) for e in entries],
                             {"long_name": "flow-curve parameters (JSON)",
                              "description": "the parameters the flow curve was evaluated "
                              "with, by name, in their registry units"}),
    }


# == oscillatory shear ===========================================================================
_OSC = {o.name: o for o in (
    Output("storage_modulus", "Pa", "storage modulus G'", "the data: in-phase modulus (3.10)"),
    Output("loss_modulus", "Pa", "loss modulus G''", "the data: out-of-phase modulus (3.10)"),
    Output("complex_modulus", "Pa", "modulus of the complex modulus |G*|", "sqrt(G'^2 + G''^2)"),
    Output("dynamic_viscosity", "Pa s", "dynamic viscosity eta' = G''/omega", "(3.12), (3.16)"),
    Output("out_of_phase_viscosity", "Pa s", "out-of-phase viscosity eta'' = G'/omega",
           "(3.12), (3.17)"),
    Output("complex_viscosity_modulus", "Pa s", "modulus of the complex viscosity |eta*|",
           "|G*|/omega (3.12)"),
    Output("phase_shift", "rad", "phase shift arctan(G''/G')", "(3.13)"),
    Output("loss_tangent", "1", "loss tangent G''/G'", "tan of the phase shift"),
    Output("strain_amplitude", "1", "strain amplitude tau_0/|G*|",
           "of a stress-controlled test (4.1.4); needs the stress amplitude"),
    Output("quoted_complex_viscosity_modulus", "Pa s",
           "modulus of the complex viscosity quoted by the thesis",
           "as read off Figures 4.4, 4.5 (thesis data only)"),
    Output("complex_viscosity_discrepancy", "1",
           "relative difference of |eta*| from G', G'' and the quoted |eta*|",
           "(computed - quoted)/quoted; the thesis' reading precision is about 5 %"),
    Output("power_law_coefficient", "Pa", "power-law coefficient a of G = a omega^b",
           "the modulus at omega = 1 rad/s, a = 1/C of (3.14), (3.15)"),
    Output("power_law_coefficient_standard_error", "Pa", "standard error of a",
           "a times the standard error of ln a; NaN with two frequencies"),
    Output("power_law_exponent", "1", "power-law exponent b of G = a omega^b",
           "b_1 (G'') and b_2 (G') of (3.14), (3.15)"),
    Output("power_law_exponent_standard_error", "1", "standard error of b",
           "NaN with two frequencies (no residual degrees of freedom)"),
    _WALL,
)}
_RESPONSE = ("storage_modulus", "loss_modulus", "complex_modulus", "dynamic_viscosity",
             "out_of_phase_viscosity", "complex_viscosity_modulus", "phase_shift", "loss_tangent")
_POWER = ("power_law_coefficient", "power_law_coefficient_standard_error", "power_law_exponent",
          "power_law_exponent_standard_error")


def _oscillatory_point(frequency, storage, loss, stress_amplitude, fits: bool, *, seed=None):
    import numpy as np

    from solderpaste.rheology import oscillatory as osc

    start = time.perf_counter()
    f = np.asarray(frequency, dtype=float)
    g1 = np.asarray(storage, dtype=float)
    g2 = np.asarray(loss, dtype=float)
    out: dict[str, Any] = {name: np.asarray(values, dtype=float)
                           for name, values, _, _ in osc._response_columns(f, g1, g2)}
    out["strain_amplitude"] = (np.full(f.shape, np.nan) if stress_amplitude is None
                               else np.asarray(osc.strain_amplitude(stress_amplitude, g1, g2)))
    if fits:
        # A modulus of 0 (a purely viscous reading, G' = 0) is a valid reading but has no
        # power law (ln G): its four outputs are NaN, and the parent process warns.
        fields = ("coefficient", "coefficient_standard_error", "exponent",
                  "exponent_standard_error")
        values = {k: np.full(2, np.nan) for k in fields}
        out["power_law_undefined"] = []
        for j, (name, g) in enumerate((("storage_modulus", g1), ("loss_modulus", g2))):
            if (g == 0.0).any():
                out["power_law_undefined"].append((name, f[g == 0.0].tolist()))
                continue
            law = osc.power_law_fit(f, g, name=name)
            for k in fields:
                values[k][j] = getattr(law, k)
        for k in fields:
            out["power_law_" + k] = values[k]
        out["residual_dof"] = f.size - 2
    out["wall_time"] = time.perf_counter() - start
    return out


def _warn_power_law_undefined(experiments, results) -> None:
    """One :class:`~solderpaste.core.errors.UndefinedStatisticWarning` for the power-law fits
    left NaN because a modulus is 0 at some frequencies. Given by the parent process: a
    warning in a worker would not reach the user."""
    import warnings

    from solderpaste.core.errors import UndefinedStatisticWarning

    said = [f"{name} of experiment {exp!r} is 0 at frequency = "
            f"{', '.join(f'{v:g}' for v in at)} Hz"
            for exp, r in zip(experiments, results)
            for name, at in r.get("power_law_undefined", ())]
    if said:
        warnings.warn(
            f"oscillatory-shear: the power-law fit G = a omega^b (3.14, 3.15) needs G > 0 at "
            f"every frequency (it is a straight line in ln G), but {'; '.join(said)}: its "
            "power_law_coefficient, power_law_exponent and their standard errors are NaN. The "
            "other outputs hold (a phase shift of pi/2 where G' = 0); to fit a power law, give "
            "only the frequencies where the modulus is > 0.",
            UndefinedStatisticWarning, stacklevel=3)


class OscillatoryShear(Study):
    """eta', eta'', |eta*|, the phase shift and power-law fits from G'(f), G''(f).

    The data are the thesis' stress-controlled sweeps of 4.1.4 B (``data = "thesis-4.1.4"``,
    the default: the "second" and "third" experiments of Table 4.1, at 500 and 1000 Pa, with
    the quoted |eta*| beside the one computed from G' and G'') or the scene's own
    (``data = "scene"`` with ``frequency``, ``storage_modulus`` and ``loss_modulus`` lists, and
    optionally ``stress_amplitude`` and ``label``). Dimensions ``experiment`` and
    ``frequency`` (``omega = 2 pi f`` as a coordinate); the power-law fits (3.14)–(3.17) of G'
    and G'' of each experiment along ``modulus`` = ``storage``, ``loss``. A modulus that is 0
    at some frequency (a purely viscous reading, G' = 0) has no power law (the fit is on
    ``ln G``): its fit is NaN, with an
    :class:`~solderpaste.core.errors.UndefinedStatisticWarning`; the positive points alone are
    not fitted, as a power law through part of a sweep would read as one of the whole.
    """

    name = "oscillatory-shear"
    summary = "eta', eta'', |eta*| and phase shift from G'(f), G''(f), with power-law fits"
    title = "Oscillatory shear of solder paste (thesis 3.2.1, 4.1.4)"
    parameters = (
        Parameter("data", None, "", "where G' and G'' come from: 'thesis-4.1.4' (the default "
                  "without moduli in the scene) or 'scene'", kind="str",
                  choices=("thesis-4.1.4", "scene"), optional=True),
        Parameter("experiment", None, "", "thesis experiments of Table 4.1 to use ('second': "
                  "500 Pa, 'third': 1000 Pa)", kind="strs", optional=True),
        Parameter("frequency", None, "Hz", "frequencies of the scene's data", kind="floats",
                  low=0.0, low_inclusive=False, optional=True),
        Parameter("storage_modulus", None, "Pa", "G' at each frequency", kind="floats",
                  low=0.0, optional=True),
        Parameter("loss_modulus", None, "Pa", "G'' at each frequency", kind="floats",
                  low=0.0, optional=True),
        Parameter("stress_amplitude", None, "Pa", "controlled stress amplitude of the scene's "
                  "data (gives the strain amplitude)", low=0.0, optional=True),
        Parameter("label", None, "", "name of the scene's experiment", kind="str",
                  optional=True),
    )
    outputs = tuple(_OSC.values())
    default_outputs = (*_RESPONSE, "strain_amplitude", "quoted_complex_viscosity_modulus",
                       "complex_viscosity_discrepancy", *_POWER)
    plots = {"moduli": "solderpaste.plot.rheology:plot_oscillatory_moduli",
             "phase-shift": "solderpaste.plot.rheology:plot_phase_shift"}

    def _experiments(self, scene: Scene):
        import numpy as np

        p = scene.parameters
        given = [k for k in ("frequency", "storage_modulus", "loss_modulus") if p[k] is not None]
        data = p["data"] or ("scene" if given else "thesis-4.1.4")
        if data == "thesis-4.1.4":
            extra = given + [k for k in ("stress_amplitude", "label") if p[k] is not None]
            if extra:
                raise SceneError(f"oscillatory-shear: data = 'thesis-4.1.4' takes no "
                                 f"{', '.join(extra)}; set data = 'scene' to use your own.")
            from solderpaste.core.errors import ParameterError
            from solderpaste.rheology.oscillatory import THESIS_SWEEPS, thesis_4_1_4

            try:
                ds = thesis_4_1_4(p["experiment"] or THESIS_SWEEPS)
            except ParameterError as exc:
                raise SceneError(f"oscillatory-shear: {exc}") from None
            return data, ds
        if p["experiment"] is not None:
            raise SceneError("oscillatory-shear: experiment names thesis experiments; with "
                             "data = 'scene' name yours with label = \"...\".")
        missing = [k for k in ("frequency", "storage_modulus", "loss_modulus") if p[k] is None]
        if missing:
            raise SceneError(f"oscillatory-shear: data = 'scene' needs {', '.join(missing)} "
                             "(one value per frequency).")
        f, g1, g2 = (np.asarray(p[k], dtype=float)
                     for k in ("frequency", "storage_modulus", "loss_modulus"))
        if not (f.size == g1.size == g2.size):
            raise SceneError(f"oscillatory-shear: frequency ({f.size}), storage_modulus "
                             f"({g1.size}) and loss_modulus ({g2.size}) must have one value per "
                             "frequency.")
        if np.unique(f).size != f.size:
            raise SceneError(f"oscillatory-shear: frequency = {f.tolist()} repeats a value.")
        order = np.argsort(f)
        import xarray as xr

        label = p["label"] or "scene"
        ds = xr.Dataset(
            {"storage_modulus": (("experiment", "frequency"), g1[order][None, :]),
             "loss_modulus": (("experiment", "frequency"), g2[order][None, :])},
            coords={"experiment": ("experiment", [label]), "frequency": ("frequency", f[order])})
        if p["stress_amplitude"] is not None:
            ds = ds.assign_coords(stress_amplitude=("experiment", [p["stress_amplitude"]]))
        return data, ds

    def run(self, scene: Scene, *, executor, progress: bool = False):
        import numpy as np
        import xarray as xr

        data, source = self._experiments(scene)
        experiments = [str(e) for e in source["experiment"].values]
        f = source["frequency"].values
        amplitude = (source["stress_amplitude"].values if "stress_amplitude" in source.coords
                     else [None] * len(experiments))
        tasks = [(f, source["storage_modulus"].values[i], source["loss_modulus"].values[i],
                  None if amplitude[i] is None else float(amplitude[i]),
                  any(scene.wants(v) for v in _POWER))
                 for i in range(len(experiments))]
        results = map_points(_oscillatory_point, tasks, executor=executor, seed=scene.seed,
                             progress=progress, description="oscillatory shear")
        _warn_power_law_undefined(experiments, results)
        wanted = [o for o in _OSC if scene.wants(o)]
        data_vars: dict[str, Any] = {}
        for name in wanted:
            if name in ("quoted_complex_viscosity_modulus", "complex_viscosity_discrepancy"):
                continue
            if name == "strain_amplitude" and amplitude[0] is None:
                continue
            if name == "wall_time":
                data_vars[name] = ("experiment", np.array([r[name] for r in results]),
                                   _OSC[name].attrs())
                continue
            dims = ("experiment", "modulus") if name in _POWER else ("experiment", "frequency")
            data_vars[name] = (dims, np.stack([r[name] for r in results]), _OSC[name].attrs())
        if "wall_time" not in data_vars:
            data_vars["wall_time"] = ("experiment", np.array([r["wall_time"] for r in results]),
                                      _WALL.attrs())
        if data == "thesis-4.1.4":
            quoted = source["quoted_complex_viscosity_modulus"].values
            computed = np.stack([r["complex_viscosity_modulus"] for r in results])
            if scene.wants("quoted_complex_viscosity_modulus"):
                data_vars["quoted_complex_viscosity_modulus"] = (
                    ("experiment", "frequency"), quoted,
                    _OSC["quoted_complex_viscosity_modulus"].attrs())
            if scene.wants("complex_viscosity_discrepancy"):
                data_vars["complex_viscosity_discrepancy"] = (
                    ("experiment", "frequency"), (computed - quoted) / quoted,
                    _OSC["complex_viscosity_discrepancy"].attrs())
        coords: dict[str, Any] = {
            "experiment": ("experiment", experiments,
                           {"long_name": "experiment (thesis Table 4.1)" if data != "scene"
                            else "experiment"}),
            "frequency": ("frequency", np.asarray(f, dtype=float),
                          {"units": "Hz", "long_name": "oscillation frequency"}),
            "angular_frequency": ("frequency", 2.0 * math.pi * np.asarray(f, dtype=float),
                                  {"units": "rad/s", "long_name": "angular frequency 2 pi f",
                                   "description": "omega of (3.10)-(3.17): the moduli over "
                                   "omega give the dynamic viscosities"}),
        }
        if any(name in data_vars for name in _POWER):
            coords["modulus"] = ("modulus", ["storage", "loss"],
                                 {"long_name": "modulus fitted by the power law"})
        if amplitude[0] is not None:
            coords["stress_amplitude"] = ("experiment", np.asarray(amplitude, dtype=float),
                                          {"units": "Pa",
                                           "long_name": "controlled shear stress amplitude",
                                           "description": "tau_0 of the stress-controlled "
                                           "experiment: the strain amplitude is tau_0/|G*|"})
        ds = xr.Dataset(data_vars, coords=coords)
        ds.attrs["data"] = data
        if "residual_dof" in results[0]:
            ds.attrs["power_law_residual_dof"] = int(results[0]["residual_dof"])
        if data == "thesis-4.1.4":
            ds.attrs["data_source"] = str(source.attrs["source"])
        return ds


# == superposed shear ============================================================================
_SUP = {o.name: o for o in (
    Output("mean_stress", "Pa", "mean superposed shear stress",
           "mean over one period of tau(gamma_dot_0 + gamma_dot_a cos(omega t))"),
    Output("steady_stress", "Pa", "steady shear stress", "tau(gamma_dot_0)"),
    Output("stress_ratio", "1", "mean superposed over steady shear stress",
           "below 1: the oscillation lowers the stress (Jomha, Figure 3.9); NaN where the "
           "steady stress is 0 (at rate 0, or for a curve of no stress there)"),
    Output("mean_viscosity", "Pa s", "mean superposed viscosity",
           "mean superposed stress over the steady shear rate (thesis 3.2.2)"),
    Output("steady_viscosity", "Pa s", "steady apparent viscosity", "tau(gamma_dot_0)/gamma_dot_0"),
    Output("quadrature_error", "Pa", "error estimate of the mean stress",
           "the quadrature's own estimate of its absolute error"),
    Output("evaluations", "1", "flow-curve evaluations of the quadrature", "its cost in calls"),
    _WALL,
)}
_NEEDS_MEAN = ("mean_stress", "stress_ratio", "mean_viscosity", "quadrature_error", "evaluations")


def _superposed_point(name: str, params: dict[str, Any], steady_rates, amplitudes,
                      options: dict[str, Any], mean: bool, *, seed=None):
    import numpy as np

    from solderpaste.core.registry import get_registry
    from solderpaste.rheology.superposed import mean_stress

    curve = get_registry().load("flow-curve", name, **params)
    g0 = np.asarray(steady_rates, dtype=float)
    ga = np.asarray(amplitudes, dtype=float)
    shape = (g0.size, ga.size)
    out = {k: np.full(shape, np.nan) for k in ("mean_stress", "quadrature_error", "evaluations",
                                                "wall_time")}
    converged = True
    for i, rate in enumerate(g0):
        for j, amp in enumerate(ga):
            if mean:
                res = mean_stress(curve, float(rate), float(amp), **options)
                out["mean_stress"][i, j] = res.mean_stress
                out["quadrature_error"][i, j] = res.error_estimate
                out["evaluations"][i, j] = res.evaluations
                out["wall_time"][i, j] = res.wall_time
                converged = converged and res.converged
            else:
                out["wall_time"][i, j] = 0.0
    start = time.perf_counter()
    out["steady_stress"] = np.asarray(curve.shear_stress(g0), dtype=float)
    out["steady_viscosity"] = np.asarray(curve.viscosity(g0), dtype=float)
    out["wall_time"] += (time.perf_counter() - start) / max(g0.size * ga.size, 1)
    out["converged"] = converged
    return out


_METHOD = Parameter("method", "quad", "", "quadrature on each smooth piece: 'quad' (adaptive "
                    "QUADPACK) or 'gauss-legendre'", kind="str", choices=("quad", "gauss-legendre"))
_GRADING = Parameter("grading", 2.0, "1", "Gauss-Legendre grading exponent towards a kink "
                     "(delta = L t^grading)", low=1.0, high=10.0)


class SuperposedShear(Study):
    """Mean stress of a superposed steady and oscillatory shear against the steady stress.

    For each flow curve (dimension ``model``; a swept curve parameter adds one entry per
    value), steady shear rate ``steady_rate`` and oscillation amplitude, the mean stress over
    a period of ``gamma_dot_0 + gamma_dot_a cos(omega t)`` against ``tau(gamma_dot_0)`` — the
    comparison of Jomha et al.'s Figure 3.9. The amplitude is given as a shear rate
    (``rate_amplitude`` [1/s]) or as a strain amplitude with a frequency
    (``strain_amplitude``, ``frequency`` [Hz]: ``gamma_dot_a = gamma_a 2 pi f``, (3.9); Jomha's
    0.5 at 50 rad/s is 7.958 Hz). Each point carries its quadrature error estimate and wall
    time.
    """

    name = "superposed-shear"
    summary = "Mean stress of steady + oscillatory shear against the steady stress (Figure 3.9)"
    title = "Superposed steady and oscillatory shear (Jomha et al., thesis Figure 3.9)"
    model_slots = (ModelSlot("flow-curve", swept_dimensions=False,
                             many=True, required=True, default=("casson",),
                             description="the flow curves to shear"),)
    model_options = (_LABEL,)
    parameters = (
        Parameter("steady_rate", {"start": 0.01, "stop": 100.0, "num": 9, "spacing": "log"},
                  "1/s", "steady shear rate gamma_dot_0"),
        Parameter("rate_amplitude", None, "1/s", "amplitude gamma_dot_a of the oscillatory "
                  "shear rate", low=0.0, optional=True),
        Parameter("strain_amplitude", None, "1", "amplitude gamma_a of the oscillatory strain "
                  "(with frequency)", low=0.0, optional=True),
        Parameter("frequency", None, "Hz", "frequency of the oscillation (with "
                  "strain_amplitude)", low=0.0, low_inclusive=False, optional=True),
        _METHOD,
        Parameter("tolerance", 1e-10, "1", "relative tolerance of 'quad'", low=1e-13, high=0.1),
        Parameter("order", 32, "1", "Gauss-Legendre nodes per smooth piece", kind="int", low=2,
                  high=10**5),
        _GRADING,
    )
    sweepable = frozenset({"steady_rate", "rate_amplitude", "strain_amplitude"})
    outputs = tuple(_SUP.values())
    default_outputs = ("mean_stress", "steady_stress", "stress_ratio", "quadrature_error",
                       "wall_time")
    plots = {"mean-stress": "solderpaste.plot.rheology:plot_superposed_mean_stress",
             "stress-ratio": "solderpaste.plot.rheology:plot_superposed_stress_ratio"}

    def run(self, scene: Scene, *, executor, progress: bool = False):
        import numpy as np
        import xarray as xr

        p = scene.parameters
        if p["rate_amplitude"] is not None and p["strain_amplitude"] is not None:
            raise SceneError("superposed-shear: give rate_amplitude or strain_amplitude (with "
                             "frequency), not both.")
        if p["rate_amplitude"] is None and p["strain_amplitude"] is None:
            raise SceneError("superposed-shear: give the oscillation's amplitude: "
                             "rate_amplitude [1/s], or strain_amplitude with frequency [Hz].")
        by_strain = p["strain_amplitude"] is not None
        if by_strain and p["frequency"] is None:
            raise SceneError("superposed-shear: strain_amplitude needs frequency [Hz] "
                             "(gamma_dot_a = strain_amplitude * 2 pi frequency, (3.9)).")
        if not by_strain and p["frequency"] is not None:
            raise SceneError("superposed-shear: frequency is used only with strain_amplitude; "
                             "the mean stress of an inelastic flow curve does not depend on it.")
        g0 = np.asarray(scene.values("steady_rate"), dtype=float)
        if by_strain:
            strain = np.asarray(scene.values("strain_amplitude"), dtype=float)
            ga = strain * 2.0 * math.pi * p["frequency"]
        else:
            ga = np.asarray(scene.values("rate_amplitude"), dtype=float)
        options = ({"method": "quad", "tolerance": p["tolerance"]} if p["method"] == "quad"
                   else {"method": "gauss-legendre", "order": p["order"],
                         "grading": p["grading"]})
        mean = any(scene.wants(v) for v in _NEEDS_MEAN)
        entries = _model_entries(scene.models["flow-curve"])
        tasks = [(name, params, g0, ga, options, mean) for _, name, params in entries]
        results = map_points(_superposed_point, tasks, executor=executor, seed=scene.seed,
                             progress=progress, description="superposed shear")
        amp_dim = "strain_amplitude" if by_strain else "rate_amplitude"
        dims = ("model", "steady_rate", amp_dim)
        stack = {k: np.stack([r[k] for r in results]) for k in
                 ("mean_stress", "quadrature_error", "evaluations", "wall_time")}
        steady = np.stack([np.broadcast_to(r["steady_stress"][:, None], (g0.size, ga.size))
                           for r in results])
        steady_eta = np.stack([np.broadcast_to(r["steady_viscosity"][:, None],
                                               (g0.size, ga.size)) for r in results])
        with np.errstate(divide="ignore", invalid="ignore"):
            derived = {
                "stress_ratio": np.where(steady != 0, stack["mean_stress"] / steady, np.nan),
                "mean_viscosity": np.where(g0[None, :, None] != 0,
                                           stack["mean_stress"] / g0[None, :, None], np.nan),
            }
        values = {**stack, **derived, "steady_stress": steady, "steady_viscosity": steady_eta}
        data_vars = {name: (dims, values[name], out.attrs()) for name, out in _SUP.items()
                     if scene.wants(name) or name == "wall_time"}
        coords = _model_coords(entries)
        coords["steady_rate"] = ("steady_rate", g0, {"units": "1/s",
                                                     "long_name": "steady shear rate"})
        if by_strain:
            coords["strain_amplitude"] = ("strain_amplitude", strain, {
                "units": "1", "long_name": "amplitude of the oscillatory strain"})
            coords["rate_amplitude"] = ("strain_amplitude", ga, {
                "units": "1/s", "long_name": "amplitude of the oscillatory shear rate",
                "description": "gamma_dot_a = 2 pi f gamma_0 of each strain amplitude gamma_0"})
        else:
            coords["rate_amplitude"] = ("rate_amplitude", ga, {
                "units": "1/s", "long_name": "amplitude of the oscillatory shear rate"})
        ds = xr.Dataset(data_vars, coords=coords)
        ds.attrs.update({"method": p["method"], "converged": int(all(r["converged"]
                                                                     for r in results))})
        if p["method"] == "quad":
            ds.attrs["tolerance"] = float(p["tolerance"])
        else:
            ds.attrs.update({"order": int(p["order"]), "grading": float(p["grading"])})
        if by_strain:
            ds.attrs["frequency"] = float(p["frequency"])
        return ds


def _work_precision_point(name: str, params: dict[str, Any], steady_rate: float,
                          rate_amplitude: float, orders, tolerances, grading: float,
                          repeats: int, *, seed=None):
    from solderpaste.core.registry import get_registry
    from solderpaste.rheology.superposed import mean_stress, work_precision

    curve = get_registry().load("flow-curve", name, **params)
    # One untimed Gauss-Legendre evaluation first: the first in a process builds the rule
    # (3.2 ms against 0.33 ms for the same call again), which the first order's wall time
    # would otherwise carry when repeats is 1. (quad is warmed by work_precision's untimed
    # reference, which imports scipy.integrate.)
    mean_stress(curve, steady_rate, rate_amplitude, method="gauss-legendre",
                order=min(orders), grading=grading)
    start = time.perf_counter()
    ds = work_precision(curve, steady_rate, rate_amplitude, orders=orders,
                        tolerances=tolerances, grading=grading, repeats=repeats)
    return {k: ds[k].values for k in ds.data_vars} | {"total": time.perf_counter() - start}


_WP_VARS = ("gauss_legendre_mean_stress", "gauss_legendre_error",
            "gauss_legendre_error_estimate", "gauss_legendre_wall_time",
            "gauss_legendre_evaluations", "quad_mean_stress", "quad_error", "quad_error_estimate",
            "quad_wall_time", "quad_evaluations", "reference_mean_stress",
            "reference_error_estimate", "steady_stress")


class SuperposedShearWorkPrecision(Study):
    """Error against run time of the superposed-shear quadratures, for each flow curve.

    Gauss–Legendre over ``order`` and QUADPACK over ``tolerance``, each against a reference
    (``quad`` at tolerance 1e-13), for one steady rate and amplitude (by default 1/s and 2/s:
    the rate changes sign, where a yield stress jumps and a power law has a cusp).
    """

    name = "superposed-shear-work-precision"
    summary = "Error against run time of the superposed-shear quadratures"
    title = "Work-precision of the superposed-shear quadratures"
    model_slots = SuperposedShear.model_slots
    model_options = (_LABEL,)
    parameters = (
        Parameter("steady_rate", 1.0, "1/s", "steady shear rate gamma_dot_0"),
        Parameter("rate_amplitude", 2.0, "1/s", "amplitude gamma_dot_a of the oscillatory "
                  "shear rate", low=0.0),
        Parameter("order", [2, 4, 8, 16, 32, 64], "1", "Gauss-Legendre nodes per smooth piece",
                  kind="int", low=2, high=10**5),
        Parameter("tolerance", {"start": 1e-2, "stop": 1e-12, "num": 6, "spacing": "log"}, "1",
                  "relative tolerances of 'quad'", low=1e-13, high=0.1),
        _GRADING,
        Parameter("repeats", 3, "1", "timing repeats (the best is kept)", kind="int", low=1,
                  high=100),
    )
    sweepable = frozenset({"order", "tolerance"})
    outputs = (
        Output("gauss_legendre_error", "Pa", "Gauss-Legendre: absolute error",
               "against the reference"),
        Output("gauss_legendre_error_estimate", "Pa", "Gauss-Legendre: error estimate",
               "difference from the rule of half the order"),
        Output("gauss_legendre_wall_time", "s", "Gauss-Legendre: wall-clock time",
               "best of repeats"),
        Output("gauss_legendre_evaluations", "1", "Gauss-Legendre: flow-curve evaluations",
               "points the flow curve was evaluated at, by the rule and by its half-order "
               "check, over every smooth piece: the cost in calls"),
        Output("quad_error", "Pa", "QUADPACK quad: absolute error", "against the reference"),
        Output("quad_error_estimate", "Pa", "QUADPACK quad: error estimate", "QUADPACK's own"),
        Output("quad_wall_time", "s", "QUADPACK quad: wall-clock time", "best of repeats"),
        Output("quad_evaluations", "1", "QUADPACK quad: flow-curve evaluations",
               "QUADPACK's neval summed over the smooth pieces: the cost in calls"),
        Output("reference_mean_stress", "Pa", "reference mean superposed stress",
               "quad at tolerance 1e-13"),
        _WALL,
    )
    default_outputs = ("gauss_legendre_error", "gauss_legendre_error_estimate",
                       "gauss_legendre_wall_time", "quad_error", "quad_error_estimate",
                       "quad_wall_time", "reference_mean_stress")
    plots = {"work-precision": "solderpaste.plot.rheology:plot_superposed_work_precision"}

    def run(self, scene: Scene, *, executor, progress: bool = False):
        import numpy as np
        import xarray as xr

        p = scene.parameters
        orders = [int(o) for o in scene.values("order")]
        tolerances = [float(t) for t in scene.values("tolerance")]
        entries = _model_entries(scene.models["flow-curve"])
        tasks = [(name, params, p["steady_rate"], p["rate_amplitude"], orders, tolerances,
                  p["grading"], p["repeats"]) for _, name, params in entries]
        results = map_points(_work_precision_point, tasks, executor=executor, seed=scene.seed,
                             progress=progress, description="work-precision")
        outs = {o.name: o for o in self.outputs}
        data_vars = {}
        for name in _WP_VARS:
            if name not in outs or not (scene.wants(name) or name == "wall_time"):
                continue
            arr = np.stack([np.asarray(r[name], dtype=float) for r in results])
            dim = ("order",) if name.startswith("gauss") else (
                ("tolerance",) if name.startswith("quad") else ())
            data_vars[name] = (("model", *dim), arr, outs[name].attrs())
        data_vars["wall_time"] = ("model", np.array([r["total"] for r in results]),
                                  _WALL.attrs())
        coords = _model_coords(entries)
        coords["order"] = ("order", np.asarray(orders, dtype=np.int64),
                           {"units": "1", "long_name": "Gauss-Legendre nodes per smooth piece"})
        coords["tolerance"] = ("tolerance", np.asarray(tolerances, dtype=float),
                               {"units": "1", "long_name": "relative tolerance of quad"})
        ds = xr.Dataset(data_vars, coords=coords)
        ds.attrs.update({"steady_rate": float(p["steady_rate"]),
                         "rate_amplitude": float(p["rate_amplitude"]),
                         "grading": float(p["grading"]), "repeats": int(p["repeats"])})
        return ds


# == flow-curve fits =============================================================================
_FIT_FIXED = ("measured_shear_stress", "fitted_shear_stress", "residual", "rms_residual",
              "wall_time", "shear_rate", "model", "model_name", "model_parameters", "observation",
              "fit_success", "fit_message", "fit_evaluations", "at_bound_parameters",
              "free_parameters", "parameter", "parameter2", "correlation", "n_observations",
              "degrees_of_freedom", "reduced_chi_square", "aic", "bic", "fit_warning", "sigma")


def _fit_point(name: str, params: dict[str, Any], free, rate, stress, residuals: str,
               weighting: dict[str, Any] | None = None, *, seed=None):
    from solderpaste.core.registry import get_registry
    from solderpaste.rheology.fit import fit

    import warnings

    import numpy as np

    from solderpaste.core.fitting import FitFailedError, FitWarning

    curve = get_registry().load("flow-curve", name, **params)
    start = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        # recorded and given again by the parent: a warning in a worker would not reach it
        warnings.simplefilter("always", FitWarning)
        try:
            ds = fit(curve, rate, stress, free=free, residuals=residuals, **(weighting or {}))
        except FitFailedError as exc:
            nan = np.full(len(free), np.nan)
            return {"parameters": list(free), "estimate": nan, "standard_error": nan,
                    "correlation": np.full((len(free), len(free)), np.nan),
                    "fitted": np.full(np.size(rate), np.nan),
                    "residual": np.full(np.size(rate), np.nan), "rms": math.nan,
                    "success": 0, "failed": True, "message": str(exc), "nfev": 0,
                    "at_bound": [], "n_observations": int(np.size(rate)),
                    "degrees_of_freedom": int(np.size(rate)) - len(free),
                    "reduced_chi_square": math.nan, "aic": math.nan, "bic": math.nan,
                    "warning": "", "wall_time": time.perf_counter() - start}
    for w in caught:
        if not issubclass(w.category, FitWarning):
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    said = "; ".join(str(w.message) for w in caught if issubclass(w.category, FitWarning))
    return {"parameters": [str(n) for n in ds["parameter"].values],
            "correlation": ds["correlation"].values, "failed": False, "warning": said,
            "n_observations": int(ds.attrs["n_observations"]),
            "degrees_of_freedom": int(ds.attrs["degrees_of_freedom"]),
            "reduced_chi_square": float(ds.attrs["reduced_chi_square"]),
            "aic": float(ds.attrs["aic"]), "bic": float(ds.attrs["bic"]),
            "units": [str(u) for u in ds["parameter_units"].values],
            "estimate": ds["estimate"].values, "standard_error": ds["standard_error"].values,
            "fitted": ds["fitted_shear_stress"].values, "residual": ds["residual"].values,
            "rms": float(ds.attrs["rms_residual"]), "success": int(ds.attrs["success"]),
            "message": str(ds.attrs["message"]), "nfev": int(ds.attrs["nfev"]),
            "at_bound": [str(n) for n, b in zip(ds["parameter"].values, ds["at_bound"].values)
                         if b],
            "wall_time": time.perf_counter() - start}


def _fit_labels(choices, frees) -> list[str]:
    """The ``model`` label of each fitted curve: its ``label`` option, else its name with the
    values it holds fixed (``cross(rate_exponent=1)``). Starting values do not name the
    fitted curve (the fit moves them); they are added, as ``start: ...``, only to tell apart
    curves that would otherwise share a label."""
    from solderpaste.studies.scene import _fmt

    def spelled(values: dict[str, Any]) -> str:
        return ", ".join(f"{k}={_fmt(v)}" for k, v in sorted(values.items()))

    labels, starts = [], []
    for choice, free in zip(choices, frees):
        if choice.options.get("label"):
            labels.append(str(choice.options["label"]))
            starts.append("")
            continue
        fixed = {k: v for k, v in choice.params.items() if k not in free}
        labels.append(choice.name + (f"({spelled(fixed)})" if fixed else ""))
        start = {k: v for k, v in choice.params.items() if k in free}
        starts.append(f"start: {spelled(start)}" if start else "")
    out = [label + (f" ({start})" if start and labels.count(label) > 1 else "")
           for label, start in zip(labels, starts)]
    if len(set(out)) != len(out):
        raise SceneError(f"flow-curve-fit: flow curves {out} are not distinct; give each a "
                         "distinct label (label = \"...\").")
    return out


def _warn_unconverged_fits(labels, names, results) -> None:
    """The fits' warnings, given by the parent process (a warning in a worker would not reach
    the user): a :class:`~solderpaste.core.fitting.FitConvergenceWarning` (a
    :class:`~solderpaste.core.resistance.SeriesConvergenceWarning`) for the fits that failed
    (no admissible solution; NaN values) and one for those that did not converge or stopped
    short of a stationary point, with the optimiser's words; a
    :class:`~solderpaste.core.fitting.FitWarning` for what :func:`solderpaste.rheology.fit.fit`
    said of converged fits (undetermined or correlated parameters)."""
    import warnings

    from solderpaste.core.fitting import FitConvergenceWarning, FitWarning

    def who(label, name):
        return repr(label) if label == name else f"{label!r} (flow curve {name!r})"

    failed = [f"{who(label, name)}: {r['message']}" for label, name, r in
              zip(labels, names, results) if r.get("failed")]
    if failed:
        warnings.warn(
            f"flow-curve-fit: {len(failed)} of {len(results)} fits failed, their values are "
            f"NaN (fit_message says why): {' '.join(failed)}", FitConvergenceWarning,
            stacklevel=3)
    said = [f"{who(label, name)}: {r['warning']}" for label, name, r in
            zip(labels, names, results) if r.get("warning") and r["success"]]
    if said:
        warnings.warn(f"flow-curve-fit: {' '.join(said)} (fit_warning in the Dataset)",
                      FitWarning, stacklevel=3)
    bad = [who(label, name) + f": {r['message'].rstrip('.')} (nfev = {r['nfev']})"
           for label, name, r in zip(labels, names, results)
           if not r["success"] and not r.get("failed")]
    if bad:
        warnings.warn(
            f"flow-curve-fit: {len(bad)} of {len(results)} fits did not converge, "
            f"{'; '.join(bad)}. Such estimates are where the optimiser stopped, not a least-"
            "squares solution (fit_success = 0, with fit_message, in the Dataset; the standard "
            "errors are NaN where the data do not determine a parameter). Give starting values "
            "nearer the data, or fix a parameter the data do not determine (free = [...]; e.g. "
            "a curve without a yield stress fitted to a paste with one runs its zero-shear "
            "plateau off to infinity).", FitConvergenceWarning, stacklevel=3)


class _ScalarOrFloats(Parameter):
    """A ``floats`` parameter that also takes one number (for every point): ``sigma``."""

    def validate(self, value: Any, owner: str) -> Any:
        import numbers

        if isinstance(value, (numbers.Real, str)) and not isinstance(value, bool):
            from solderpaste.core.errors import ParameterError

            try:
                return super().validate([value], owner)
            except ParameterError:
                self._fail(value, owner)
        return super().validate(value, owner)

    def allowed(self) -> str:
        return "a finite real number > 0, or a list of them, one per point (or unset)"


class FlowCurveFit(Study):
    """Least-squares fits of flow curves to a measured flow curve, with standard errors.

    ``shear_rate`` [1/s] and ``shear_stress`` [Pa] are the measurements; each flow curve
    (dimension ``model``) is fitted with the parameters named in its ``free`` option (default:
    the curve's usual fit parameters, e.g. ``yield_stress`` and ``infinite_shear_viscosity``
    for Casson (2.1)); the curve's parameters given in the scene are the starting values of
    the free ones and the values of the fixed ones. Every fitted parameter becomes a variable
    of its own name with its units (NaN for curves without it), beside
    ``<name>_standard_error``. Along ``model`` too: ``fit_success`` (1: the optimiser
    converged to a stationary point), ``fit_message`` (its reason for stopping),
    ``fit_evaluations``, ``at_bound_parameters`` (JSON list of the estimates on a bound of
    their parameter), ``fit_warning`` (what the fit warned of), ``n_observations``,
    ``degrees_of_freedom`` (``m - p``), ``reduced_chi_square`` (``SSR/(m - p)``), ``aic`` and
    ``bic`` (comparable across the curves: lower is better), and ``correlation`` (dimensions
    ``model``, ``parameter``, ``parameter2``). A fit that did not converge gives a
    :class:`~solderpaste.core.fitting.FitConvergenceWarning` naming the curve, one whose
    estimates the data hardly determine a :class:`~solderpaste.core.fitting.FitWarning`;
    one whose optimiser ends where the curve refuses its parameters (no admissible
    least-squares solution) gives NaN values, its reason in ``fit_message`` and a warning,
    and the other curves are still fitted. A curve's ``model`` label is its ``label``
    option, else its name with the values it holds fixed (``cross(rate_exponent=1)``);
    starting values are in ``model_parameters`` and added to the label (``start: ...``)
    only to tell apart curves that would share one.

    ``sigma`` weights the points (the standard deviation of each residual: a relative error
    [1] with ``residuals = 'log'``, Pa with ``'absolute'``; one number for all or a list, one
    per point), ``absolute_sigma`` says whether it is absolute (as
    :func:`scipy.optimize.curve_fit`), and ``loss``/``f_scale`` choose a robust loss of
    :func:`scipy.optimize.least_squares`; see :func:`solderpaste.rheology.fit.fit`. The
    Dataset records them: the variable ``sigma`` (along ``observation``, with its units) and
    the attributes ``weighted``, ``absolute_sigma``, ``loss``, ``f_scale`` and
    ``standard_error_method`` (with a robust loss the standard errors are approximate, from
    the linearised weighted problem); ``reduced_chi_square``, ``aic`` and ``bic`` are of the
    weighted residuals ``r/sigma``.
    """

    name = "flow-curve-fit"
    summary = "Least-squares fits of flow curves to (shear rate, shear stress) data"
    title = "Flow curves fitted to a measured flow curve"
    model_slots = (ModelSlot("flow-curve", swept_dimensions=False, many=True, required=True,
                             default=("casson", "herschel-bulkley"),
                             description="the flow curves to fit"),)
    model_options = (_LABEL, Parameter("free", None, "", "the parameters to fit (default: the "
                                       "curve's usual ones)", kind="strs", optional=True))
    parameters = (
        Parameter("shear_rate", None, "1/s", "measured shear rates", kind="floats",
                  optional=True),
        Parameter("shear_stress", None, "Pa", "measured steady shear stresses", kind="floats",
                  optional=True),
        Parameter("residuals", "log", "", "fit ln tau ('log': relative errors) or tau itself "
                  "('absolute')", kind="str", choices=("log", "absolute")),
        _ScalarOrFloats("sigma", None, "", "standard deviation of each residual: relative "
                        "error [1] with residuals = 'log', Pa with 'absolute'; one value for "
                        "all points or one per point (default: unweighted)", kind="floats",
                        optional=True, low=0.0, low_inclusive=False),
        Parameter("absolute_sigma", False, "", "sigma is absolute (true: covariance not "
                  "scaled by the reduced chi-square), as scipy's curve_fit", kind="bool"),
        Parameter("loss", "linear", "", "loss of scipy.optimize.least_squares ('linear': "
                  "least squares; the others are robust to outliers)", kind="str",
                  choices=("linear", "soft_l1", "huber", "cauchy", "arctan")),
        Parameter("f_scale", 1.0, "", "soft margin of a robust loss, in units of the weighted "
                  "residual r/sigma", low=0.0, low_inclusive=False),
    )
    outputs = (
        Output("parameters", "", "fitted parameters",
               "one variable per fitted parameter, named by it and in its units, with "
               "<name>_standard_error"),
        Output("fitted_shear_stress", "Pa", "shear stress of the fitted flow curve",
               "the curve with the fitted parameters at each measured shear rate (NaN where "
               "the fit failed)"),
        Output("residual", "1", "residual of the fit",
               "ln measured - ln fitted (residuals = 'log', units 1) or measured - fitted (Pa)"),
        Output("rms_residual", "1", "root-mean-square residual", "units as residual"),
        _WALL,
    )
    default_outputs = ("parameters", "fitted_shear_stress", "residual", "rms_residual")
    plots = {"fit": "solderpaste.plot.rheology:plot_flow_curve_fit"}

    def run(self, scene: Scene, *, executor, progress: bool = False):
        import numpy as np
        import xarray as xr

        from solderpaste.core.registry import get_registry
        from solderpaste.rheology.fit import default_free

        p = scene.parameters
        if p["shear_rate"] is None or p["shear_stress"] is None:
            raise SceneError("flow-curve-fit: give the measurements, shear_rate [1/s] and "
                             "shear_stress [Pa] (one stress per rate).")
        rate = np.asarray(p["shear_rate"], dtype=float)
        stress = np.asarray(p["shear_stress"], dtype=float)
        if rate.size != stress.size:
            raise SceneError(f"flow-curve-fit: shear_rate ({rate.size} values) and shear_stress "
                             f"({stress.size}) must have one stress per rate.")
        sigma = p.get("sigma")
        if sigma is not None:
            sigma = np.asarray(sigma, dtype=float)
            if sigma.size == 1:
                sigma = float(sigma[0])
            elif sigma.size != rate.size:
                raise SceneError(f"flow-curve-fit: sigma ({sigma.size} values) must have one "
                                 f"value per measurement ({rate.size}), or one for all.")
        weighting = {"sigma": sigma, "absolute_sigma": bool(p.get("absolute_sigma", False)),
                     "loss": p.get("loss", "linear"), "f_scale": float(p.get("f_scale", 1.0))}
        choices = scene.models["flow-curve"]
        reg = get_registry()
        tasks, specs = [], {}
        for choice in choices:
            if choice.sweeps:
                raise SceneError(f"flow-curve-fit: curve {choice.label()!r} sweeps "
                                 f"{', '.join(choice.sweeps)}; a fit takes one starting point.")
            cls = reg.load_class("flow-curve", choice.name)
            free = list(choice.options.get("free") or default_free(cls(**choice.params)))
            for name in free:
                if name in _FIT_FIXED or name.endswith("_standard_error"):
                    raise SceneError(f"flow-curve-fit: parameter name {name!r} of "
                                     f"{choice.name!r} clashes with a variable of the study.")
            for spec in cls.parameters:
                if spec.name in free:
                    if spec.name in specs and specs[spec.name].units != spec.units:
                        raise SceneError(
                            f"flow-curve-fit: parameter {spec.name!r} is in "
                            f"{specs[spec.name].units!r} for one curve and in {spec.units!r} "
                            f"for {choice.name!r}; fit them in separate scenes.")
                    specs[spec.name] = spec
            tasks.append((choice.name, choice.params, free, rate, stress, p["residuals"],
                          weighting))
        labels = _fit_labels(choices, [t[2] for t in tasks])
        try:
            results = map_points(_fit_point, tasks, executor=executor, seed=scene.seed,
                                 progress=progress, description="flow-curve fits")
        except SceneError:
            raise
        except Exception as exc:
            from solderpaste.core.errors import ParameterError

            if isinstance(exc, ParameterError):
                raise SceneError(f"flow-curve-fit: {exc}") from None
            raise
        _warn_unconverged_fits(labels, [c.name for c in choices], results)
        res_units = "1" if p["residuals"] == "log" else "Pa"
        outs = {o.name: o for o in self.outputs}
        data_vars: dict[str, Any] = {}
        if scene.wants("parameters"):
            names = list(dict.fromkeys(n for r in results for n in r["parameters"]))
            for name in names:
                est = np.full(len(results), np.nan)
                err = np.full(len(results), np.nan)
                for i, r in enumerate(results):
                    if name in r["parameters"]:
                        k = r["parameters"].index(name)
                        est[i], err[i] = r["estimate"][k], r["standard_error"][k]
                spec = specs[name]
                data_vars[name] = ("model", est, {
                    "units": spec.units or "1", "long_name": spec.description or name,
                    "description": f"least-squares estimate of the flow curve's {name} (NaN "
                    "for a curve that has no such parameter, fixes it or failed to fit)"})
                data_vars[name + "_standard_error"] = ("model", err, {
                    "units": spec.units or "1", "long_name": f"standard error of {name}",
                    "description": "square root of the diagonal of the fit's covariance "
                    "(scaled by the reduced chi-square unless absolute_sigma)"})
        if scene.wants("fitted_shear_stress"):
            data_vars["fitted_shear_stress"] = (("model", "observation"),
                                                np.stack([r["fitted"] for r in results]),
                                                outs["fitted_shear_stress"].attrs())
        if scene.wants("residual"):
            data_vars["residual"] = (("model", "observation"),
                                     np.stack([r["residual"] for r in results]),
                                     outs["residual"].attrs(units=res_units))
        if scene.wants("rms_residual"):
            data_vars["rms_residual"] = ("model", np.array([r["rms"] for r in results]),
                                         outs["rms_residual"].attrs(units=res_units))
        data_vars["measured_shear_stress"] = ("observation", stress, {
            "units": "Pa", "long_name": "measured shear stress",
            "description": "the data fitted: one stress per measured shear rate"})
        data_vars["fit_success"] = ("model", np.array([r["success"] for r in results],
                                                      dtype=np.int8),
                                    {"units": "1", "long_name": "the optimiser converged (1)",
                                     "description": "to a stationary point: a stop where the "
                                                    "residuals still fall is 0"})
        data_vars["fit_message"] = ("model", np.array([r["message"] for r in results], dtype=str),
                                    {"long_name": "the optimiser's message",
                                     "description": "scipy.optimize.least_squares' reason "
                                                    "for stopping"})
        data_vars["fit_evaluations"] = ("model", np.array([r["nfev"] for r in results],
                                                          dtype=np.int64),
                                        {"units": "1",
                                         "long_name": "residual evaluations of the optimiser",
                                         "description": "scipy's nfev: the evaluations of "
                                                        "its finite-difference Jacobian are "
                                                        "not counted"})
        data_vars["at_bound_parameters"] = (
            "model", np.array([json.dumps(r["at_bound"]) for r in results], dtype=str),
            {"long_name": "fitted parameters on a bound of their range (JSON list)",
             "description": "their standard errors mean little (e.g. a yield stress of 0)"})
        names = list(dict.fromkeys(n for r in results for n in r["parameters"]))
        corr = np.full((len(results), len(names), len(names)), np.nan)
        for i, r in enumerate(results):
            at = [names.index(n) for n in r["parameters"]]
            corr[i][np.ix_(at, at)] = r["correlation"]
        data_vars["correlation"] = (("model", "parameter", "parameter2"), corr, {
            "units": "1", "long_name": "correlation of the fitted parameters",
            "description": "NaN for parameters a curve does not fit or the data do not "
                           "determine"})
        data_vars["n_observations"] = ("model", np.array([r["n_observations"] for r in results],
                                                         dtype=np.int64),
                                       {"units": "1", "long_name": "number of measurements m",
                                        "description": "the (shear rate, stress) points the "
                                        "curve was fitted to"})
        data_vars["degrees_of_freedom"] = (
            "model", np.array([r["degrees_of_freedom"] for r in results], dtype=np.int64),
            {"units": "1", "long_name": "residual degrees of freedom m - p",
             "description": "for an interval from few points use Student's t with m - p "
                            "degrees of freedom, not 1.96"})
        chi_units = res_units if res_units == "1" else "Pa2"
        data_vars["reduced_chi_square"] = (
            "model", np.array([r["reduced_chi_square"] for r in results]),
            {"units": "1" if sigma is not None else chi_units,
             "long_name": "residual variance SSR/(m - p)",
             "description": "of the weighted residuals r/sigma (sigma = 1 when not given; on "
                            "the log residuals with residuals = 'log'): comparable across "
                            "curves fitted to the same data"})
        for key, words in (("aic", "Akaike information criterion m ln(SSR/m) + 2p"),
                           ("bic", "Bayesian information criterion m ln(SSR/m) + p ln m")):
            data_vars[key] = ("model", np.array([r[key] for r in results]), {
                "units": "1", "long_name": words,
                "description": "lower is better; only differences between curves fitted to "
                               "the same data mean anything"})
        data_vars["fit_warning"] = ("model", np.array([r["warning"] for r in results],
                                                      dtype=str),
                                    {"long_name": "what the fit warned of (empty: nothing)",
                                     "description": "the fit's warnings (FitWarning), joined "
                                     "by '; ', as they were said during the run"})
        data_vars["wall_time"] = ("model", np.array([r["wall_time"] for r in results]),
                                  _WALL.attrs())
        entries = [(label, c.name, c.params) for label, c in zip(labels, choices)]
        coords = _model_coords(entries)
        coords["model_parameters"][2]["long_name"] = (
            "flow-curve parameters given in the scene (JSON): starting values of the free "
            "ones, values of the fixed ones")
        coords["shear_rate"] = ("observation", rate, {"units": "1/s",
                                                      "long_name": "measured shear rate",
                                                      "description": "the data fitted: the "
                                                      "shear rate of each measurement"})
        coords["free_parameters"] = ("model", [json.dumps(t[2]) for t in tasks],
                                     {"long_name": "fitted parameters (JSON list)",
                                      "description": "the parameters the fit varied; the "
                                      "others keep their model_parameters value"})
        coords["parameter"] = ("parameter", names, {"long_name": "fitted parameter"})
        coords["parameter2"] = ("parameter2", list(names), {"long_name": "fitted parameter"})
        if sigma is not None:
            data_vars["sigma"] = ("observation", np.broadcast_to(sigma, rate.shape).copy(), {
                "units": res_units, "long_name": "standard deviation of the residual",
                "description": "the fit's weights 1/sigma^2 (relative error with residuals = "
                               "'log')"})
        ds = xr.Dataset(data_vars, coords=coords)
        ds.attrs["residuals"] = p["residuals"]
        from solderpaste.core.fitting import weighting_attrs

        ds.attrs.update(weighting_attrs(sigma is not None, weighting["absolute_sigma"],
                                        weighting["loss"], weighting["f_scale"]))
        return ds
