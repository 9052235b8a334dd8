"""Squeegee studies: the printing stroke (Figures 3.2–3.4, 3.12, 3.13), aperture levelling
(Figures 3.14–3.16, condition (3.24)), the process window (Figure 4.20), the error against run
time of a sampled stroke analysis, and the forces on the paste roll ((2.6), (2.7), (3.6),
(3.7)).

The motion law is a ``[models] motion`` entry (the ``sinusoidal`` law by default); each of its
parameters given as a list or grid (``amplitude = ["0.15 mm", "0.25 mm"]``) becomes a
dimension named after it (``amplitude``, ``frequency``, ``speed``) and is swept through
:func:`~solderpaste.studies.sweep.map_points`.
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

__all__ = ["ApertureLevelling", "PasteRollForces", "ProcessWindowMap", "SqueegeeStroke",
           "StrokeEventAccuracy"]

#: The Dataset's time dimension. Not "time": CF (and its checkers) take a variable of that
#: name for a calendar time axis with units "s since <epoch>"; this is elapsed time [s].
TIME = "elapsed_time"

_MOTION = ModelSlot("motion", many=False, required=False, default=({"name": "sinusoidal"},),
                    description="the squeegee motion law; list-valued parameters are swept")
#: One law, unswept (stroke-event-accuracy sweeps its own time_step only).
_ONE_MOTION = dataclasses.replace(_MOTION, swept_dimensions=False,
                                  description="the squeegee motion law (single values)")

_REGIME_ATTRS = {"flag_values": [-1, 0, 1, 2],
                 "flag_meanings": "unknown always_forward instantaneous_stop backward"}
#: The description of a velocity_regime output (with _REGIME_ATTRS).
_REGIME_DESCRIPTION = "V_min regime of Figures 3.2, 3.3: sign of V0 - A omega"
_WALL = Output("wall_time", "s", "wall-clock time of the computation",
               "what the computation cost, for error against run time")


_attrs = Output.attrs  # units, long_name, description and extra attributes


def _vibration_params(law) -> tuple[float, float, float] | None:
    """(V0, A, f) for laws parametrised like the sinusoidal one, else None."""
    p = law.params
    if all(k in p for k in ("speed", "amplitude", "frequency")):
        return float(p["speed"]), float(p["amplitude"]), float(p["frequency"])
    return None


def _regime_code(law) -> int:
    vmin = law.minimum_velocity()
    if vmin is None:
        return -1
    return 0 if vmin > 0 else 1 if vmin == 0 else 2


class _LawSweep:
    """The scene's motion law and the dimensions its swept parameters span."""

    def __init__(self, scene: Scene, study: str, *, allow_sweeps: bool = True) -> None:
        from solderpaste.core.registry import get_registry

        self.choice = scene.models["motion"][0]
        cls = get_registry().load_class("motion", self.choice.name)
        specs = {p.name: p for p in cls.parameters}
        if self.choice.sweeps and not allow_sweeps:
            raise SceneError(f"{study}: the motion law sweeps {', '.join(self.choice.sweeps)}; "
                             "this study analyses one law — give single values.")
        # A swept parameter named like something of the study's Dataset was refused when the
        # scene was loaded (Study.taken_names).
        self.dims = {k: (list(s.values), specs[k]) for k, s in self.choice.sweeps.items()}
        self.points = self.choice.points()
        self.shape = tuple(len(v) for v, _ in self.dims.values())

    def coords(self) -> dict[str, Any]:
        import numpy as np

        out = {}
        for d, (values, spec) in self.dims.items():
            out[d] = (d, np.asarray(values, dtype=float),
                      {"units": spec.units or "1", "long_name": spec.description or d})
        return out

    def attrs(self) -> dict[str, Any]:
        fixed = {k: v for k, v in self.choice.params.items() if not hasattr(v, "values")}
        return {"motion_law": self.choice.name, "motion_parameters": json.dumps(fixed,
                                                                                sort_keys=True)}

    def stack(self, results: list[dict[str, Any]], key: str, tail: tuple[int, ...] = (),
              dtype=float, fill=math.nan):
        import numpy as np

        arr = np.full((len(results), *tail), fill, dtype=dtype)
        for i, r in enumerate(results):
            value = np.asarray(r[key])
            if tail and value.shape != tail:  # ragged event lists, padded
                arr[(i, *(slice(0, n) for n in value.shape))] = value
            else:
                arr[i] = value
        return arr.reshape((*self.shape, *tail))


# -- squeegee-stroke ------------------------------------------------------------------------
def _stroke_point(name: str, params: dict[str, Any], times, wanted: tuple[str, ...],
                  reference_positions, tip_height, *, seed=None) -> dict[str, Any]:
    """One law: tip and paste motion on the time grid, the paste roll's events."""
    import numpy as np

    from solderpaste.core.registry import get_registry
    from solderpaste.squeegee import stroke

    law = get_registry().load("motion", name, **params)
    start = time.perf_counter()
    t = np.asarray(times, dtype=float)
    t0, t1 = float(t.min()), float(t.max())
    out: dict[str, Any] = {}
    if "displacement" in wanted:
        out["displacement"] = law.displacement(t)
    if "velocity" in wanted:
        out["velocity"] = law.velocity(t)
    if "acceleration" in wanted:
        out["acceleration"] = law.acceleration(t)
    if "shear_strain" in wanted:
        out["shear_strain"] = law.displacement(t) / tip_height
    if "shear_rate" in wanted:
        out["shear_rate"] = law.velocity(t) / tip_height
    roll = stroke.PasteRoll.analyse(law, t0, t1)
    if "paste_displacement" in wanted:
        out["paste_displacement"] = roll.displacement(t)
    if "paste_velocity" in wanted:
        out["paste_velocity"] = roll.velocity(t)
    if "in_contact" in wanted:
        out["in_contact"] = roll.in_contact(t).astype(np.int64)
    out["separation_time"] = roll.separation_times
    out["recontact_time"] = roll.recontact_times
    out["separation_acceleration"] = roll.separation_acceleration
    out["time_in_contact"] = roll.time_in_contact
    out["contact_fraction"] = roll.contact_fraction
    vib = _vibration_params(law)
    if vib is not None:
        v0, a, f = vib
        out["separation_acceleration_thesis"] = stroke.separation_acceleration_thesis(v0, a, f)
        out["modulus_approximation_error"] = stroke.modulus_approximation_error(v0, a, f)
        out["acceleration_modulus"] = stroke.acceleration_modulus(a, f)
        out["vibration_speed"] = stroke.vibration_speed(a, f)
    else:
        for key in ("separation_acceleration_thesis", "modulus_approximation_error",
                    "acceleration_modulus", "vibration_speed"):
            out[key] = math.nan
    vmin = law.minimum_velocity()
    out["minimum_velocity"] = math.nan if vmin is None else vmin
    out["velocity_regime"] = _regime_code(law)
    if reference_positions is not None:
        fwd, bwd = law.crossing_counts(np.asarray(reference_positions, dtype=float), t0, t1)
        out["forward_crossings"], out["backward_crossings"] = fwd, bwd
    out["wall_time"] = time.perf_counter() - start
    return out


class SqueegeeStroke(Study):
    """Tip and paste-roll motion against time over grids of the motion law's parameters.

    The thesis' Figures 3.2 (velocity for three amplitudes: always forward, a stop, backward
    motion), 3.3 (displacement), 3.4 (tip and paste roll: the paste advances with the tip and
    waits while it retreats), 3.12 (the effect of amplitude) and 3.13 (of frequency). Events of
    the paste roll (separation, re-contact, the acceleration at separation exactly and by
    (3.5)) are exact; with ``reference_positions`` (the horizontal lines ``a``, ``b`` of
    Figures 3.12, 3.13) the study counts how often the tip passes each, forward and backward;
    with ``tip_height`` it gives the shear strain and rate beneath the tip (3.18, 3.19).

    Dimensions: the swept motion parameters (e.g. ``amplitude``, ``frequency``), ``time``,
    ``event`` (the paste roll's events, NaN-padded), ``reference_position``.
    """

    name = "squeegee-stroke"
    summary = "Tip and paste-roll displacement, velocity and events against time"
    title = "The vibrating-squeegee printing stroke (thesis Figures 3.2-3.4, 3.12, 3.13)"
    model_slots = (_MOTION,)
    dataset_names = (TIME, "event", "reference_position")
    parameters = (
        Parameter("time", {"start": 0.0, "stop": 0.03, "num": 601}, "s",
                  "times at which the motion is given; their range is the analysed stroke"),
        Parameter("reference_positions", None, "m", "positions (lines a, b of Figures 3.12, "
                  "3.13) whose crossings are counted", kind="floats", optional=True),
        Parameter("tip_height", None, "m", "height of the tip above the substrate, for the "
                  "shear strain and rate (3.18, 3.19)", low=0.0, low_inclusive=False,
                  optional=True),
    )
    sweepable = frozenset({"time"})
    outputs = (
        Output("displacement", "m", "squeegee tip displacement", "S(t), (3.1) for the "
               "sinusoidal law"),
        Output("velocity", "m/s", "squeegee tip velocity", "dS/dt, (3.2)"),
        Output("acceleration", "m/s2", "squeegee tip acceleration", "d2S/dt2, (3.3)"),
        Output("paste_displacement", "m", "paste roll displacement",
               "running maximum of the tip displacement (3.1.2, Figure 3.4)"),
        Output("paste_velocity", "m/s", "paste roll velocity",
               "the tip's velocity while they touch, else zero"),
        Output("in_contact", "1", "tip in contact with the paste roll",
               "1 while the tip pushes the paste roll (Figure 3.4), 0 while it is separated "
               "from it"),
        Output("shear_strain", "1", "shear strain beneath the tip", "S/delta_h (3.18)"),
        Output("shear_rate", "1/s", "shear rate beneath the tip", "V/delta_h (3.19)"),
        Output("separation_time", "s", "instant of separation of tip and paste",
               "crests that are new maxima; NaN-padded"),
        Output("recontact_time", "s", "instant of re-contact of tip and paste",
               "first forward crossing of the separation level; NaN-padded"),
        Output("separation_acceleration", "m/s2", "tip acceleration at separation",
               "the law's own acceleration at each exact separation instant"),
        Output("separation_acceleration_thesis", "m/s2",
               "tip acceleration at separation by (3.5)", "-A omega^2 sqrt(1 - alpha^2)"),
        Output("modulus_approximation_error", "1",
               "relative error of the acceleration modulus as separation acceleration",
               "1/sqrt(1 - alpha^2) - 1: the thesis' 'alpha < 1/3' approximation"),
        Output("acceleration_modulus", "m/s2", "acceleration modulus", "A omega^2 (3.3)"),
        Output("vibration_speed", "m/s", "vibration velocity amplitude", "A omega (3.2)"),
        Output("minimum_velocity", "m/s", "minimum tip velocity", "V_min = V0 - A omega"),
        Output("velocity_regime", "1", "velocity regime", _REGIME_DESCRIPTION),
        Output("time_in_contact", "s", "time the tip pushes the paste roll",
               "total length of the contact intervals over the analysed stroke"),
        Output("contact_fraction", "1", "fraction of the stroke in contact",
               "time_in_contact over the length of the analysed stroke"),
        Output("forward_crossings", "1", "forward passes of the reference position",
               "how often the tip passes the position moving forward (lines a, b of Figures "
               "3.12, 3.13)"),
        Output("backward_crossings", "1", "backward passes of the reference position",
               "how often the tip passes the position moving backward (lines a, b of Figures "
               "3.12, 3.13)"),
        _WALL,
    )
    default_outputs = ("displacement", "velocity", "paste_displacement", "paste_velocity",
                       "separation_time", "recontact_time", "separation_acceleration",
                       "separation_acceleration_thesis", "acceleration_modulus",
                       "velocity_regime", "time_in_contact")
    plots = {"displacement": "solderpaste.plot.squeegee:plot_stroke_displacement",
             "velocity": "solderpaste.plot.squeegee:plot_stroke_velocity"}

    def run(self, scene: Scene, *, executor, progress: bool = False):
        import numpy as np
        import xarray as xr

        sweep = _LawSweep(scene, self.name)
        times = np.asarray(scene.values("time"), dtype=float)
        refs = scene.parameters["reference_positions"]
        tip = scene.parameters["tip_height"]
        wants_refs = scene.wants("forward_crossings") or scene.wants("backward_crossings")
        if wants_refs and refs is None:
            raise SceneError(f"{self.name}: forward/backward_crossings need "
                             "reference_positions = [...] (metres).")
        if (scene.wants("shear_strain") or scene.wants("shear_rate")) and tip is None:
            raise SceneError(f"{self.name}: shear_strain and shear_rate need tip_height "
                             "(e.g. \"0.15 mm\", the stencil thickness).")
        wanted = tuple(scene.outputs)
        tasks = [(sweep.choice.name, p, times, wanted, refs if wants_refs else None, tip)
                 for p in sweep.points]
        results = map_points(_stroke_point, tasks, executor=executor, seed=scene.seed,
                             progress=progress, description="squeegee stroke")
        sdims = tuple(sweep.dims)
        n_event = max(1, max(max(r["separation_time"].size, r["recontact_time"].size)
                             for r in results))
        data_vars: dict[str, Any] = {}
        series = ("displacement", "velocity", "acceleration", "paste_displacement",
                  "paste_velocity", "shear_strain", "shear_rate")
        for key in series:
            if scene.wants(key):
                data_vars[key] = ((*sdims, TIME), sweep.stack(results, key, (times.size,)),
                                  _attrs(self.output(key)))
        if scene.wants("in_contact"):
            data_vars["in_contact"] = ((*sdims, TIME),
                                       sweep.stack(results, "in_contact", (times.size,),
                                                   dtype=np.int64, fill=0),
                                       _attrs(self.output("in_contact"), flag_values=[0, 1],
                                              flag_meanings="separated in_contact"))
        for key in ("separation_time", "recontact_time", "separation_acceleration"):
            if scene.wants(key):
                data_vars[key] = ((*sdims, "event"), sweep.stack(results, key, (n_event,)),
                                  _attrs(self.output(key)))
        for key in ("separation_acceleration_thesis", "modulus_approximation_error",
                    "acceleration_modulus", "vibration_speed", "minimum_velocity",
                    "time_in_contact", "contact_fraction", "wall_time"):
            if scene.wants(key) or key == "wall_time":
                data_vars[key] = (sdims, sweep.stack(results, key), _attrs(self.output(key)))
        if scene.wants("velocity_regime"):
            data_vars["velocity_regime"] = (sdims, sweep.stack(results, "velocity_regime",
                                                               dtype=np.int64, fill=-1),
                                            _attrs(self.output("velocity_regime"),
                                                   **_REGIME_ATTRS))
        coords = sweep.coords()
        coords[TIME] = (TIME, times, {"units": "s",
                                      "long_name": "time since the start of the stroke"})
        if any(k in data_vars for k in ("separation_time", "recontact_time",
                                        "separation_acceleration")):
            coords["event"] = ("event", np.arange(n_event), {"units": "1",
                                                              "long_name": "event number"})
        if wants_refs:
            coords["reference_position"] = ("reference_position", np.asarray(refs, float),
                                            {"units": "m", "long_name": "reference position"})
            for key in ("forward_crossings", "backward_crossings"):
                if scene.wants(key):
                    data_vars[key] = ((*sdims, "reference_position"),
                                      sweep.stack(results, key, (len(refs),), dtype=np.int64,
                                                  fill=0), _attrs(self.output(key)))
        ds = xr.Dataset(data_vars, coords=coords)
        ds.attrs.update(sweep.attrs())
        if tip is not None:
            ds.attrs["tip_height"] = float(tip)
        return ds


# -- aperture-levelling ---------------------------------------------------------------------
def _levelling_point(name: str, params: dict[str, Any], positions, t0: float,
                     t1: float | None, n_needed: int, *, seed=None) -> dict[str, Any]:
    from solderpaste.core.registry import get_registry
    from solderpaste.squeegee import levelling as lv

    law = get_registry().load("motion", name, **params)
    start = time.perf_counter()
    counts = lv.levelling_counts(law, positions, t0, t1)
    wall = time.perf_counter() - start
    b = counts.backward
    out: dict[str, Any] = {
        "forward_count": counts.forward, "backward_count": b, "levelling_count": counts.total,
        "fewest_backward_count": int(b.min()), "most_backward_count": int(b.max()),
        "mean_backward_count": float(b.mean()), "end_time": counts.t1, "wall_time": wall,
    }
    vib = _vibration_params(law)
    nan = math.nan
    if vib is not None:
        v0, a, f = vib
        w_exact = lv.backward_strokes_exact(v0, a, f)
        w_thesis = lv.backward_strokes_thesis(v0, a, f)
        out.update({
            "strokes_per_position_exact": w_exact, "strokes_per_position_thesis": w_thesis,
            "strokes_per_position_error": w_thesis - w_exact,
            "fewest_backward_strokes_exact": float(lv.fewest_backward_strokes(w_exact))
            if math.isfinite(w_exact) else nan,
            "fewest_backward_strokes_thesis": float(lv.fewest_backward_strokes(w_thesis))
            if math.isfinite(w_thesis) else nan,
            "condition_thesis": int(lv.backward_stroke_condition(v0, a, f, n_needed)),
            "condition_exact": int(lv.backward_stroke_condition_exact(v0, a, f, n_needed)),
        })
    else:
        out.update({k: nan for k in ("strokes_per_position_exact", "strokes_per_position_thesis",
                                      "strokes_per_position_error",
                                      "fewest_backward_strokes_exact",
                                      "fewest_backward_strokes_thesis")})
        out.update({"condition_thesis": -1, "condition_exact": -1})
    out["condition_counted"] = int(b.min() >= n_needed)
    return out


_CONDITION_ATTRS = {"flag_values": [-1, 0, 1], "flag_meanings": "not_applicable false true"}


class ApertureLevelling(Study):
    """How many times each position of an aperture is levelled, forward and backward
    (Figures 3.14, 3.15), and the backward-stroke condition (3.24) against the exact count.

    Positions are the centres of ``num_positions`` equal cells across the aperture
    ``[aperture_start, aperture_start + aperture_width]``. The stroke runs from
    ``start_time`` until the tip has passed the aperture for good (or to ``end_time``). For
    laws parametrised like the sinusoidal one, the study adds the mean number of backward
    strokes per position exactly and by the thesis' approximation, and the condition (3.24)
    for ``backward_strokes_needed`` strokes — thesis, exact, and as counted.
    """

    name = "aperture-levelling"
    summary = "How often each position of an aperture is levelled, and condition (3.24)"
    title = "Aperture levelling by a vibrating squeegee (thesis Figures 3.14-3.16, (3.24))"
    model_slots = (_MOTION,)
    dataset_names = ("position",)
    parameters = (
        Parameter("aperture_start", 2e-3, "m", "position of the aperture's leading edge"),
        Parameter("aperture_width", 0.4e-3, "m", "width of the aperture along the stroke",
                  low=0.0, low_inclusive=False),
        Parameter("num_positions", 200, "1", "positions across the aperture", kind="int",
                  low=1, high=10**7),
        Parameter("start_time", 0.0, "s", "start of the stroke"),
        Parameter("end_time", None, "s", "end of the stroke (default: once the tip has passed "
                  "the aperture for good)", optional=True),
        Parameter("backward_strokes_needed", 1, "1", "n in condition (3.24)", kind="int",
                  low=0, high=10**6),
    )
    outputs = (
        Output("forward_count", "1", "forward levellings", "forward passes of the tip"),
        Output("backward_count", "1", "backward levellings", "backward passes of the tip"),
        Output("levelling_count", "1", "total levellings", "forward plus backward passes"),
        Output("fewest_backward_count", "1", "fewest backward levellings in the aperture",
               "the smallest backward_count over the positions (Figures 3.14, 3.15)"),
        Output("most_backward_count", "1", "most backward levellings in the aperture",
               "the largest backward_count over the positions"),
        Output("mean_backward_count", "1", "mean backward levellings in the aperture",
               "backward_count averaged over the positions"),
        Output("strokes_per_position_exact", "1", "mean backward strokes per position, exact",
               "(s - arctan s)/pi, s = sqrt((A omega/V0)^2 - 1)"),
        Output("strokes_per_position_thesis", "1",
               "mean backward strokes per position, thesis (3.24)", "A omega/(V0 pi) - 1/2"),
        Output("strokes_per_position_error", "1", "error of the thesis' estimate",
               "thesis minus exact"),
        Output("fewest_backward_strokes_exact", "1", "fewest backward strokes, exact",
               "ceil(w) - 1 with the exact w"),
        Output("fewest_backward_strokes_thesis", "1", "fewest backward strokes by (3.24)",
               "largest n with A omega/(V0 pi) > n + 1/2"),
        Output("condition_thesis", "1", "condition (3.24) for the needed backward strokes",
               "A omega/(V0 pi) > n + 1/2 with n = backward_strokes_needed: 1 true, 0 false, "
               "-1 for a law not parametrised like the sinusoidal one"),
        Output("condition_exact", "1", "exact condition for the needed backward strokes",
               "the fewest backward strokes from the exact strokes per position reach "
               "backward_strokes_needed: 1 true, 0 false, -1 not applicable"),
        Output("condition_counted", "1", "needed backward strokes reached at every position",
               "fewest_backward_count >= backward_strokes_needed, as counted: 1 true, 0 false"),
        Output("end_time", "s", "end of the stroke",
               "the scene's end_time, or the instant after which the tip has passed the "
               "aperture for good"),
        _WALL,
    )
    default_outputs = ("forward_count", "backward_count", "levelling_count",
                       "fewest_backward_count", "most_backward_count", "mean_backward_count",
                       "strokes_per_position_exact", "strokes_per_position_thesis",
                       "strokes_per_position_error", "fewest_backward_strokes_exact",
                       "fewest_backward_strokes_thesis", "condition_thesis", "condition_exact",
                       "condition_counted")
    plots = {"counts": "solderpaste.plot.squeegee:plot_levelling_counts",
             "condition": "solderpaste.plot.squeegee:plot_levelling_condition"}

    def run(self, scene: Scene, *, executor, progress: bool = False):
        import numpy as np
        import xarray as xr

        from solderpaste.squeegee.levelling import aperture_positions

        sweep = _LawSweep(scene, self.name)
        p = scene.parameters
        positions = aperture_positions(p["aperture_start"], p["aperture_width"],
                                       p["num_positions"])
        if p["end_time"] is not None and p["end_time"] < p["start_time"]:
            raise SceneError(f"{self.name}: end_time = {p['end_time']!r} s is before "
                             f"start_time = {p['start_time']!r} s.")
        if p["end_time"] is None:
            from solderpaste.core.registry import get_registry

            for point in sweep.points:
                law = get_registry().load("motion", sweep.choice.name, **point)
                if law.passage_bound(float(positions.max())) is None:
                    raise SceneError(f"{self.name}: the motion law {law!r} never passes the "
                                     "aperture for good (no printing speed?); give end_time.")
        tasks = [(sweep.choice.name, pt, positions, p["start_time"], p["end_time"],
                  p["backward_strokes_needed"]) for pt in sweep.points]
        results = map_points(_levelling_point, tasks, executor=executor, seed=scene.seed,
                             progress=progress, description="aperture levelling")
        sdims = tuple(sweep.dims)
        data_vars: dict[str, Any] = {}
        for key in ("forward_count", "backward_count", "levelling_count"):
            if scene.wants(key):
                data_vars[key] = ((*sdims, "position"),
                                  sweep.stack(results, key, (positions.size,), dtype=np.int64,
                                              fill=0), _attrs(self.output(key)))
        for key in ("fewest_backward_count", "most_backward_count"):
            if scene.wants(key):
                data_vars[key] = (sdims, sweep.stack(results, key, dtype=np.int64, fill=0),
                                  _attrs(self.output(key)))
        for key in ("mean_backward_count", "strokes_per_position_exact",
                    "strokes_per_position_thesis", "strokes_per_position_error",
                    "fewest_backward_strokes_exact", "fewest_backward_strokes_thesis",
                    "end_time", "wall_time"):
            if scene.wants(key) or key == "wall_time":
                data_vars[key] = (sdims, sweep.stack(results, key), _attrs(self.output(key)))
        for key in ("condition_thesis", "condition_exact", "condition_counted"):
            if scene.wants(key):
                data_vars[key] = (sdims, sweep.stack(results, key, dtype=np.int64, fill=-1),
                                  _attrs(self.output(key), **_CONDITION_ATTRS))
        coords = sweep.coords()
        coords["position"] = ("position", positions, {"units": "m",
                                                      "long_name": "position in the aperture"})
        ds = xr.Dataset(data_vars, coords=coords)
        ds.attrs.update(sweep.attrs())
        ds.attrs.update({"aperture_start": float(p["aperture_start"]),
                         "aperture_width": float(p["aperture_width"]),
                         "start_time": float(p["start_time"]),
                         "backward_strokes_needed": int(p["backward_strokes_needed"])})
        return ds


# -- process-window -------------------------------------------------------------------------
def _window_parameters() -> tuple[Parameter, ...]:
    from solderpaste.squeegee.window import ProcessWindow

    return tuple(ProcessWindow.parameters)


def _window_point(speed: float, frequency, amplitude, window_params: dict[str, Any], *,
                  seed=None) -> dict[str, Any]:
    import numpy as np

    from solderpaste.squeegee.window import ProcessWindow

    start = time.perf_counter()
    window = ProcessWindow(**window_params)
    f = np.asarray(frequency, dtype=float)[:, None]
    a = np.asarray(amplitude, dtype=float)[None, :]
    classes, reasons = window.classify(f, a, speed)
    omega = 2.0 * np.pi * f
    vs = a * omega
    with np.errstate(divide="ignore"):
        ratio = vs / speed if speed > 0 else np.full(vs.shape, np.inf)
    regime = np.where(speed > vs, 0, np.where(speed == vs, 1, 2)).astype(np.int64)
    return {"window_class": classes, "window_reason": reasons, "vibration_speed_ratio": ratio,
            "velocity_regime": regime, "wall_time": time.perf_counter() - start}


class ProcessWindowMap(Study):
    """The vibrating-squeegee process window of Figure 4.20 mapped over frequency and
    amplitude at given printing speeds, with iso-lines of the acceleration modulus
    ``A omega^2`` and of the speed ratio ``A omega / V0``.

    **The window is the thesis' experiment for one paste** (4.2.3, 4.2.4): see
    :mod:`solderpaste.squeegee.window` for how its band is read from the thesis. Every bound
    is a parameter, for another paste's window.
    """

    name = "process-window"
    summary = "The experimental vibration window of Figure 4.20 over frequency and amplitude"
    title = "Process window of the vibrating squeegee (thesis Figure 4.20, one paste)"
    parameters = (
        Parameter("frequency", {"start": 30.0, "stop": 300.0, "num": 91, "spacing": "log"},
                  "Hz", "vibration frequency f", low=0.0),
        Parameter("amplitude", {"start": 0.05e-3, "stop": 1.2e-3, "num": 91, "spacing": "log"},
                  "m", "vibration amplitude A", low=0.0),
        Parameter("speed", 0.02, "m/s", "printing speed V0", low=0.0),
        *_window_parameters(),
    )
    sweepable = frozenset({"frequency", "amplitude", "speed"})
    outputs = (
        Output("window_class", "1", "process window class",
               "the setting against the experimental window of Figure 4.20: 0 too weak, 1 "
               "suitable, 2 too strong"),
        Output("window_reason", "1", "reasons for the class",
               "bit mask of the window's bounds the setting misses (flag_masks, "
               "flag_meanings); 0 inside every bound"),
        Output("acceleration_modulus", "m/s2", "acceleration modulus", "A omega^2"),
        Output("vibration_speed", "m/s", "vibration velocity amplitude", "A omega"),
        Output("vibration_speed_ratio", "1", "vibration speed over printing speed",
               "A omega / V0: above 1 the tip moves backward in each cycle"),
        Output("velocity_regime", "1", "velocity regime", _REGIME_DESCRIPTION),
        _WALL,
    )
    default_outputs = ("window_class", "window_reason", "acceleration_modulus",
                       "vibration_speed", "vibration_speed_ratio", "velocity_regime")
    plots = {"window": "solderpaste.plot.squeegee:plot_process_window"}

    def run(self, scene: Scene, *, executor, progress: bool = False):
        import numpy as np
        import xarray as xr

        from solderpaste.squeegee.window import (CLASSES, REASONS, SOURCE, THESIS_CORNERS,
                                                 ProcessWindow)

        f = np.asarray(scene.values("frequency"), dtype=float)
        a = np.asarray(scene.values("amplitude"), dtype=float)
        speeds = [float(v) for v in scene.values("speed")]
        names = [p.name for p in ProcessWindow.parameters]
        window_params = {k: scene.parameters[k] for k in names}
        try:
            window = ProcessWindow(**window_params)
        except Exception as exc:
            raise SceneError(f"{self.name}: {exc}") from exc
        tasks = [(v, f, a, window_params) for v in speeds]
        results = map_points(_window_point, tasks, executor=executor, seed=scene.seed,
                             progress=progress, description="process window")
        swept = scene.is_sweep("speed")
        lead = ("speed",) if swept else ()

        def stack(key, dtype=float):
            arr = np.stack([np.asarray(r[key], dtype=dtype) for r in results])
            return arr if swept else arr[0]

        omega = 2.0 * np.pi * f[:, None]
        data_vars: dict[str, Any] = {}
        if scene.wants("window_class"):
            data_vars["window_class"] = ((*lead, "frequency", "amplitude"),
                                         stack("window_class", np.int64),
                                         _attrs(self.output("window_class"), flag_values=[0, 1, 2],
                                                flag_meanings=" ".join(c.replace("-", "_")
                                                                       for c in CLASSES),
                                                window_source=SOURCE))
        if scene.wants("window_reason"):
            data_vars["window_reason"] = ((*lead, "frequency", "amplitude"),
                                          stack("window_reason", np.int64),
                                          _attrs(self.output("window_reason"),
                                                 flag_masks=sorted(REASONS),
                                                 flag_meanings=" ".join(
                                                     REASONS[k].replace("-", "_")
                                                     for k in sorted(REASONS))))
        if scene.wants("acceleration_modulus"):
            data_vars["acceleration_modulus"] = (("frequency", "amplitude"),
                                                 a[None, :] * omega * omega,
                                                 _attrs(self.output("acceleration_modulus")))
        if scene.wants("vibration_speed"):
            data_vars["vibration_speed"] = (("frequency", "amplitude"), a[None, :] * omega,
                                            _attrs(self.output("vibration_speed")))
        if scene.wants("vibration_speed_ratio"):
            data_vars["vibration_speed_ratio"] = ((*lead, "frequency", "amplitude"),
                                                  stack("vibration_speed_ratio"),
                                                  _attrs(self.output("vibration_speed_ratio")))
        if scene.wants("velocity_regime"):
            data_vars["velocity_regime"] = ((*lead, "frequency", "amplitude"),
                                            stack("velocity_regime", np.int64),
                                            _attrs(self.output("velocity_regime"),
                                                   **_REGIME_ATTRS))
        data_vars["wall_time"] = (lead, stack("wall_time"), _attrs(self.output("wall_time")))
        coords = {"frequency": ("frequency", f, {"units": "Hz",
                                                 "long_name": "vibration frequency"}),
                  "amplitude": ("amplitude", a, {"units": "m",
                                                 "long_name": "vibration amplitude"})}
        if swept:
            coords["speed"] = ("speed", np.asarray(speeds), {"units": "m/s",
                                                             "long_name": "printing speed"})
        ds = xr.Dataset(data_vars, coords=coords)
        ds.attrs.update({"window_source": SOURCE,
                         "window_note": "the window is the thesis' experiment for one paste; "
                                        "another paste has another window",
                         "window_corner_frequency": [c[0] for c in THESIS_CORNERS],
                         "window_corner_amplitude": [c[1] for c in THESIS_CORNERS]})
        ds.attrs.update({k: float(v) for k, v in window.params.items()})
        if not swept:
            ds.attrs["speed"] = speeds[0]
        return ds


# -- stroke-event-accuracy ------------------------------------------------------------------
def _exact_events(law, positions, t0: float, t1: float) -> dict[str, Any]:
    import numpy as np

    from solderpaste.squeegee.stroke import PasteRoll

    roll = PasteRoll.analyse(law, t0, t1)
    forward, backward = law.crossing_counts(positions, t0, t1)
    return {"separation_time": roll.separation_times, "time_in_contact": roll.time_in_contact,
            "forward": forward, "backward": backward,
            "separations": np.asarray(roll.separation_times.size)}


def _sampled_events(law, positions, t0: float, t1: float, dt: float) -> dict[str, Any]:
    """The naive reading: sample ``S`` every ``dt``, count sign changes between samples,
    take sampled crests that are new maxima as separations and samples at the running
    maximum as contact."""
    import numpy as np

    n = int(math.floor((t1 - t0) / dt)) + 1
    t = t0 + dt * np.arange(n)
    if t[-1] < t1:
        t = np.append(t, t1)
    s = np.asarray(law.displacement(t), dtype=float)
    xs = np.sort(np.asarray(positions, dtype=float))
    order = np.argsort(np.asarray(positions, dtype=float), kind="stable")
    a, b = s[:-1], s[1:]
    # Segment [a, b] crosses x forward when a <= x < b, backward when b <= x < a.
    lo_f = np.searchsorted(xs, a, side="left")
    hi_f = np.searchsorted(xs, b, side="left")
    lo_b = np.searchsorted(xs, b, side="left")
    hi_b = np.searchsorted(xs, a, side="left")
    m = xs.size

    def cover(lo, hi):
        valid = hi > lo
        return np.cumsum(np.bincount(lo[valid], minlength=m + 1)
                         - np.bincount(hi[valid], minlength=m + 1))[:m]

    fwd_sorted, bwd_sorted = cover(lo_f, hi_f), cover(lo_b, hi_b)
    forward = np.empty(m, dtype=np.int64)
    backward = np.empty(m, dtype=np.int64)
    forward[order], backward[order] = fwd_sorted, bwd_sorted
    running = np.maximum.accumulate(s)
    crest = np.zeros(s.size, dtype=bool)
    crest[1:-1] = (s[1:-1] > s[:-2]) & (s[1:-1] >= s[2:])
    prior = np.concatenate(([-np.inf], running[:-1]))
    separations = t[crest & (s > prior)]
    at_paste = s[:-1] >= running[:-1]
    pushing = at_paste & (b > a)
    contact = float(np.sum(np.diff(t)[pushing]))
    return {"separation_time": separations, "time_in_contact": contact,
            "forward": forward, "backward": backward}


def _accuracy_point(name: str, params: dict[str, Any], dt: float, positions, t0: float,
                    t1: float, exact: dict[str, Any], repeats: int, *, seed=None):
    import numpy as np

    from solderpaste.core.registry import get_registry

    law = get_registry().load("motion", name, **params)
    # untimed: the first call loads what the law's evaluation needs (see the exact one in run)
    _sampled_events(law, positions, t0, min(t1, t0 + 2.0 * dt), dt)
    best = math.inf
    for _ in range(repeats):
        start = time.perf_counter()
        got = _sampled_events(law, positions, t0, t1, dt)
        best = min(best, time.perf_counter() - start)
    count_error = float(np.mean(np.abs(got["forward"] - exact["forward"])
                                + np.abs(got["backward"] - exact["backward"])))
    te, ts = exact["separation_time"], got["separation_time"]
    if te.size and ts.size:
        k = np.clip(np.searchsorted(ts, te), 1, ts.size - 1) if ts.size > 1 else np.zeros(
            te.size, dtype=int)
        nearest = np.minimum(np.abs(ts[k] - te), np.abs(ts[np.maximum(k - 1, 0)] - te))
        sep_error = float(nearest.max())
    else:
        sep_error = math.nan if te.size else 0.0
    return {"count_error": count_error, "separation_time_error": sep_error,
            "separation_count_error": float(abs(ts.size - te.size)),
            "contact_time_error": abs(got["time_in_contact"] - exact["time_in_contact"]),
            "wall_time": best}


class StrokeEventAccuracy(Study):
    """Error against run time of a *sampled* analysis of the printing stroke, against the
    exact events.

    The sampled analysis evaluates the tip's displacement every ``time_step`` and reads
    crossings off sign changes between samples, separations off sampled crests and contact
    off samples at the running maximum — what one does with a plotted curve. The exact one
    (:meth:`~solderpaste.core.motion.MotionLaw.crossing_counts`,
    :class:`~solderpaste.squeegee.stroke.PasteRoll`) cuts the stroke at the analytic turning
    points. Errors: levelling counts per position, separation instants, number of
    separations and time in contact; both methods' wall times (best of ``repeats``), and the
    exact method's own residual ``max |S(t) - x|`` over located crossings.
    """

    name = "stroke-event-accuracy"
    summary = "Error against run time of a sampled stroke analysis against the exact events"
    title = "Sampled against exact analysis of the printing stroke: error against run time"
    model_slots = (_ONE_MOTION,)
    parameters = (
        Parameter("time_step", {"start": 1e-3, "stop": 1e-6, "num": 7, "spacing": "log"}, "s",
                  "sampling step of the sampled analysis", low=0.0, low_inclusive=False),
        Parameter("start_time", 0.0, "s", "start of the stroke"),
        Parameter("duration", 0.05, "s", "length of the stroke", low=0.0, low_inclusive=False),
        Parameter("aperture_start", 0.2e-3, "m", "first position counted"),
        Parameter("aperture_width", 0.6e-3, "m", "span of the positions counted", low=0.0,
                  low_inclusive=False),
        Parameter("num_positions", 200, "1", "positions counted", kind="int", low=1,
                  high=10**6),
        Parameter("repeats", 3, "1", "timing repeats (the best is kept)", kind="int", low=1,
                  high=100),
    )
    sweepable = frozenset({"time_step"})
    outputs = (
        Output("count_error", "1", "mean levelling-count error per position",
               "sum of |forward| and |backward| count differences, averaged over positions"),
        Output("separation_time_error", "s", "largest separation-instant error",
               "over the exact separations, to the nearest sampled one"),
        Output("separation_count_error", "1", "error in the number of separations",
               "|separations found from the samples - exact separations| over the stroke"),
        Output("contact_time_error", "s", "error in the time in contact",
               "|sampled - exact time_in_contact| over the stroke"),
        _WALL,
        Output("exact_wall_time", "s", "wall-clock time of the exact analysis",
               "best of repeats: the cost the sampled analysis is compared against"),
        Output("exact_residual", "m", "largest residual of the exact crossings",
               "max |S(t) - x| over the located crossings of the positions"),
    )
    default_outputs = ("count_error", "separation_time_error", "separation_count_error",
                       "contact_time_error", "exact_wall_time", "exact_residual")
    plots = {"work-precision": "solderpaste.plot.squeegee:plot_event_accuracy"}

    def run(self, scene: Scene, *, executor, progress: bool = False):
        import numpy as np
        import xarray as xr

        from solderpaste.core.registry import get_registry
        from solderpaste.squeegee.levelling import aperture_positions

        sweep = _LawSweep(scene, self.name, allow_sweeps=False)
        p = scene.parameters
        law = get_registry().load("motion", sweep.choice.name, **sweep.points[0])
        positions = aperture_positions(p["aperture_start"], p["aperture_width"],
                                       p["num_positions"])
        t0 = float(p["start_time"])
        t1 = t0 + float(p["duration"])
        steps = [float(v) for v in scene.values("time_step")]
        for dt in steps:
            if (t1 - t0) / dt > 5e7:
                raise SceneError(f"{self.name}: time_step = {dt:g} s over {t1 - t0:g} s asks for "
                                 "more than 5e7 samples; use a larger step or a shorter stroke.")
        # One untimed analysis first: the first in a process loads the stroke analysis
        # (14-29 ms against 0.8-1.8 ms for the same analysis again), which exact_wall_time
        # would otherwise charge to the exact method when repeats is 1.
        _exact_events(law, positions, t0, t1)
        best = math.inf
        for _ in range(p["repeats"]):
            start = time.perf_counter()
            exact = _exact_events(law, positions, t0, t1)
            best = min(best, time.perf_counter() - start)
        residual = 0.0
        for x in positions[:: max(1, positions.size // 20)]:
            tc, _ = law.crossings(float(x), t0, t1)
            if tc.size:
                residual = max(residual, float(np.max(np.abs(law.displacement(tc) - x))))
        tasks = [(sweep.choice.name, sweep.points[0], dt, positions, t0, t1, exact,
                  p["repeats"]) for dt in steps]
        results = map_points(_accuracy_point, tasks, executor=executor, seed=scene.seed,
                             progress=progress, description="sampled stroke analysis")
        data_vars: dict[str, Any] = {}
        for key in ("count_error", "separation_time_error", "separation_count_error",
                    "contact_time_error", "wall_time"):
            if scene.wants(key) or key == "wall_time":
                data_vars[key] = (("time_step",), np.array([r[key] for r in results], float),
                                  _attrs(self.output(key)))
        # The exact method's cost is always recorded: the figure compares against it.
        data_vars["exact_wall_time"] = ((), best, _attrs(self.output("exact_wall_time")))
        if scene.wants("exact_residual"):
            data_vars["exact_residual"] = ((), residual, _attrs(self.output("exact_residual")))
        coords = {"time_step": ("time_step", np.asarray(steps),
                                {"units": "s", "long_name": "sampling time step"})}
        ds = xr.Dataset(data_vars, coords=coords)
        ds.attrs.update(sweep.attrs())
        ds.attrs.update({"start_time": t0, "end_time": t1,
                         "exact_separations": int(exact["separations"]),
                         "num_positions": int(positions.size)})
        return ds


# -- paste-roll-forces ----------------------------------------------------------------------
def _forces_point(angles, gap_ratios, viscosity: float, speed: float, distance: float,
                  roll: float, reference: float, radius: float, liquid_viscosity: float, *,
                  seed=None) -> dict[str, Any]:
    import numpy as np

    from solderpaste.squeegee import resistance, riemer

    start = time.perf_counter()
    angles = np.asarray(angles, dtype=float)
    g = np.asarray(gap_ratios, dtype=float)
    c_sq, c_sc = riemer.riemer_coefficients(angles)
    p_sq, p_sc = riemer.riemer_pressures(angles, viscosity, speed, distance)
    out = {
        "squeegee_pressure_factor": c_sq, "screen_pressure_factor": c_sc,
        "squeegee_pressure": p_sq, "screen_pressure": p_sc,
        "lift_force": riemer.riemer_lift_force(angles, viscosity, speed, roll),
        "resistance_ratio": resistance.resistance_ratio(g, reference),
        "resistance_reduction": resistance.resistance_reduction(g, reference),
        "particle_resistance": resistance.particle_resistance(liquid_viscosity, radius, speed,
                                                              g * radius),
    }
    out["wall_time"] = time.perf_counter() - start
    return out


class PasteRollForces(Study):
    """Forces on the paste roll: Riemer's pressures and lift force against the wedge angle
    (2.6, 2.7), and the blade's lubrication resistance against the gap of the liquid-rich
    layer (3.6, 3.7), relative to the constant-speed squeegee's gap ``0.2 r``.

    Riemer's coefficients are computed without the cancellation of ``alpha^2 - sin^2 alpha``
    at small angles (see :mod:`solderpaste.squeegee.riemer`).
    """

    name = "paste-roll-forces"
    summary = "Riemer's paste-roll pressures (2.6, 2.7) and the liquid-rich-layer resistance"
    title = "Forces on the paste roll: Riemer (2.6, 2.7) and the liquid-rich layer (3.6, 3.7)"
    parameters = (
        Parameter("wedge_angle", {"start": 0.02, "stop": 1.6, "num": 80}, "rad",
                  "wedge angle between squeegee and screen", low=0.0, high=math.pi,
                  low_inclusive=False),
        Parameter("viscosity", 200.0, "Pa s", "Newtonian viscosity of the paste in Riemer's "
                  "model", low=0.0),
        Parameter("speed", 0.02, "m/s", "squeegee speed", low=0.0),
        Parameter("distance", 1e-3, "m", "distance from the contact line for the pressures",
                  low=0.0, low_inclusive=False),
        Parameter("roll_factor", 1.0, "1", "f(Q) of (2.7)", low=0.0),
        Parameter("gap_ratio", {"start": 0.05, "stop": 1.0, "num": 40}, "1",
                  "gap between blade and particle over the particle radius", low=0.0,
                  high=2.0, low_inclusive=False, high_inclusive=False),
        Parameter("reference_gap_ratio", 0.2, "1", "gap ratio without vibration (thesis 0.2)",
                  low=0.0, high=2.0, low_inclusive=False, high_inclusive=False),
        Parameter("particle_radius", 15e-6, "m", "particle radius for the resistance (3.6)",
                  low=0.0, low_inclusive=False),
        Parameter("liquid_viscosity", 1.0, "Pa s", "viscosity of the flux/vehicle in (3.6)",
                  low=0.0),
    )
    sweepable = frozenset({"wedge_angle", "gap_ratio"})
    outputs = (
        Output("squeegee_pressure_factor", "1", "Riemer squeegee pressure factor",
               "2 alpha sin(alpha)/(alpha^2 - sin^2 alpha) of (2.6)"),
        Output("screen_pressure_factor", "1", "Riemer screen pressure factor",
               "2 sin^2(alpha)/(alpha^2 - sin^2 alpha) of (2.6)"),
        Output("squeegee_pressure", "Pa", "pressure on the squeegee (2.6)",
               "Riemer's pressure of the paste on the squeegee at the given distance from "
               "the contact line: eta V/r times squeegee_pressure_factor"),
        Output("screen_pressure", "Pa", "pressure on the screen (2.6)",
               "Riemer's pressure of the paste on the screen at the given distance from the "
               "contact line: eta V/r times screen_pressure_factor"),
        Output("lift_force", "N/m", "lift force on the squeegee per unit length (2.7)",
               "Riemer's force lifting the squeegee off the screen, per unit length of the "
               "blade, growing with the roll factor f(Q)"),
        Output("resistance_ratio", "1", "blade resistance relative to the reference gap",
               "ln(2/g)/ln(2/g_ref) from (3.7)"),
        Output("resistance_reduction", "1", "reduction of the blade resistance",
               "1 - resistance_ratio"),
        Output("particle_resistance", "N", "resistance on one particle (3.6)",
               "lubrication force of the blade on a particle at the gap gap_ratio x radius "
               "in the liquid-rich layer; negative: against the squeegee's motion"),
        _WALL,
    )
    default_outputs = tuple(o.name for o in outputs if o.name != "wall_time")
    plots = {"forces": "solderpaste.plot.squeegee:plot_paste_roll_forces"}

    def run(self, scene: Scene, *, executor, progress: bool = False):
        import numpy as np
        import xarray as xr

        p = scene.parameters
        angles = np.asarray(scene.values("wedge_angle"), dtype=float)
        gaps = np.asarray(scene.values("gap_ratio"), dtype=float)
        tasks = [(angles, gaps, p["viscosity"], p["speed"], p["distance"], p["roll_factor"],
                  p["reference_gap_ratio"], p["particle_radius"], p["liquid_viscosity"])]
        (res,) = map_points(_forces_point, tasks, executor=executor, seed=scene.seed,
                            progress=progress, description="paste-roll forces")
        data_vars: dict[str, Any] = {}
        for key in ("squeegee_pressure_factor", "screen_pressure_factor", "squeegee_pressure",
                    "screen_pressure", "lift_force"):
            if scene.wants(key):
                data_vars[key] = (("wedge_angle",), np.asarray(res[key], float),
                                  _attrs(self.output(key)))
        for key in ("resistance_ratio", "resistance_reduction", "particle_resistance"):
            if scene.wants(key):
                data_vars[key] = (("gap_ratio",), np.asarray(res[key], float),
                                  _attrs(self.output(key)))
        data_vars["wall_time"] = ((), res["wall_time"], _attrs(self.output("wall_time")))
        coords = {"wedge_angle": ("wedge_angle", angles, {"units": "rad",
                                                          "long_name": "wedge angle"}),
                  "gap_ratio": ("gap_ratio", gaps, {"units": "1",
                                                    "long_name": "gap over particle radius"})}
        ds = xr.Dataset(data_vars, coords=coords)
        ds.attrs.update({k: float(p[k]) for k in ("viscosity", "speed", "distance",
                                                   "roll_factor", "reference_gap_ratio",
                                                   "particle_radius", "liquid_viscosity")})
        return ds
