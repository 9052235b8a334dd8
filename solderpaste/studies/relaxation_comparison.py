"""Study ``relaxation-comparison``: the relaxation algorithms side by side (thesis 5.2.2 B).

For the same powders, the same seeds (so the same initial collective packings) and the same
particle number, every algorithm of ``[models] relaxation`` (by default the thesis'
``relocation``, ``jodrey-tory``, ``clarke-wiley`` and ``force-biased``) relaxes the packing to
every tolerance of ``tolerance``; the Dataset holds, per powder, algorithm, tolerance and seed,
the packing density (5.22), the mean contact number (gap below ``contact_gap`` radii, 5.4.1 B),
the overlap left (mean and largest relative overlap of the final packing), the sweeps and the
wall time. The error against run time is the density's distance from its estimated limit of
zero tolerance, same powder, algorithm and seed (``density_tolerance_error``), plotted against
the wall time. The limit (``density_reference``) is extrapolated by
``rho(tol) = rho_inf + c tol^p`` where three or more converged tolerances allow a sound fit
(``density_reference_exponent`` is then p), else it is the density at the tightest
tolerance, where the error is then 0 by construction; ``density_reference_uncertainty`` is
its uncertainty, which includes the chaotic scatter of one packing between tolerances, the
floor of what can be resolved (:func:`solderpaste.studies.packing.tolerance_reference`).

The tolerance means what each algorithm's stopping rule makes of it: the thesis' mean relative
overlap for ``relocation``, the largest relative overlap for ``clarke-wiley``, the relative gap
between the outer and inner diameters for ``jodrey-tory`` and ``force-biased`` (whose packings
are then free of overlap). The literature for equal spheres (thesis 5.2.2 B): Jodrey–Tory
0.642, Clarke–Wiley 0.64, Nolan–Kavanagh 0.509–0.638, the thesis' own about 0.60 (Figure
5.16); see ``docs/relaxation.rst`` for what ours reach and why.
"""

from __future__ import annotations

import json
import math
from typing import Any

from solderpaste.core.parameters import Parameter
from solderpaste.core.study import ModelSlot, Output, Study
from solderpaste.studies.packing import density_reference_outputs, density_tolerance_error_output
from solderpaste.studies.scene import Scene
from solderpaste.studies.sweep import map_points

__all__ = ["RelaxationComparison", "comparison_point"]

DEFAULT_ALGORITHMS = ("relocation", "jodrey-tory", "clarke-wiley", "force-biased")
_SCALARS = ("packing_density", "contact_number", "final_mean_overlap", "final_max_overlap",
            "wall_time", "sweeps", "converged")


def _o(name: str, units: str, long_name: str, description: str = "") -> Output:
    return Output(name, units, long_name, description)


def comparison_point(dist, algorithms, n_particles: int, tolerances, settings, want_contacts,
                     *, seed=None) -> list[list[dict[str, Any]]]:
    """One (powder, seed) point: every algorithm relaxes the same initial packing (the stream
    restarts from ``seed`` for each algorithm and tolerance) to every tolerance."""
    from solderpaste.studies.packing import convergence_verdict, pack_point

    wanted = ("contact_number",) if want_contacts else ()
    rows = []
    for relax in algorithms:
        per_tol = []
        for tol in tolerances:
            res = pack_point(dist, relax, n_particles, {**settings, "tolerance": tol}, wanted,
                             seed=seed)
            hist = res["history"]
            per_tol.append({
                "packing_density": res["packing_density"],
                "contact_number": res.get("contact_number", math.nan),
                "final_mean_overlap": hist.final_mean_overlap,
                "final_max_overlap": hist.final_max_overlap,
                "wall_time": res["wall_time"],  # after the kernels' loading (warm_up)
                "sweeps": hist.sweeps, "converged": int(hist.converged),
                "undefined": res["undefined"], "verdict": convergence_verdict(res)})
        rows.append(per_tol)
    return rows


class RelaxationComparison(Study):
    """Density, contact number, overlap left and wall time per relaxation algorithm, against
    the tolerance: error against run time (thesis 5.2.2 B)."""

    name = "relaxation-comparison"
    summary = ("Density, contact number, overlap left and wall time per relaxation algorithm, "
               "with error against run time")
    title = "Relaxation algorithms compared (thesis 5.2.2 B)"
    model_slots = (
        ModelSlot("distribution", many=True, required=True,
                  description="the powders (each packed by every algorithm)"),
        ModelSlot("relaxation", many=True, required=False, default=DEFAULT_ALGORITHMS,
                  description="the relaxation algorithms compared"),
    )
    model_options = (Parameter("label", None, "", "the model's label in its coordinate",
                               kind="str", optional=True),)
    parameters = (
        Parameter("n_particles", 300, "1", "number of particles", kind="int", low=2,
                  high=10 ** 8),
        Parameter("tolerance", [1e-2, 1e-3], "1", "overlap tolerances (each algorithm's own "
                  "stopping rule; three or more let the tolerance error be measured against "
                  "an extrapolated limit, else against the tightest)",
                  low=0.0, high=1.0, low_inclusive=False),
        Parameter("seeds", 2, "1", "independent initial packings (a seed dimension)",
                  kind="int", low=1, high=10 ** 4),
        Parameter("boundary", "periodic", "", "'periodic' (bulk, the literature's setting) or "
                  "'walls' (the thesis' container)", kind="str",
                  choices=("walls", "periodic")),
        Parameter("initial_density", 0.8, "1", "initial density of the collective generation "
                  "(5.18)", low=0.0, high=1.0, low_inclusive=False),
        Parameter("max_sweeps", None, "1", "stop each relaxation after this many sweeps",
                  kind="int", low=0, optional=True),
        Parameter("contact_gap", 1e-2, "1", "two particles touch when their gap is below "
                  "this many radii (5.4.1 B)", low=0.0, high=1.0, high_inclusive=False),
        Parameter("contact_wall_margin", 1.75, "1", "particles within this many own radii "
                  "of a wall are not counted for contacts (Appendix 1)", low=0.0),
    )
    sweepable = frozenset({"tolerance"})
    outputs = (
        _o("packing_density", "1", "packing density", "particle volume over box volume (5.22)"),
        _o("contact_number", "1", "mean contact number",
           "neighbours within a gap of contact_gap radii, particles away from the walls"),
        _o("final_mean_overlap", "1", "final mean relative overlap",
           "the thesis' mean relative overlap (Appendix 1 check) of the final packing"),
        _o("final_max_overlap", "1", "final largest relative overlap",
           "the largest (r_i + r_j - l_ij) / r_i of the final packing"),
        _o("wall_time", "s", "wall-clock time of the packing",
           "generation, relaxation and the contact count"),
        _o("sweeps", "1", "relaxation sweeps", "sweeps (rounds over all particles) taken"),
        _o("converged", "1", "whether the relaxation converged",
           "1 if its stopping rule was met, 0 if max_sweeps stopped it"),
        density_tolerance_error_output("powder, algorithm and seed"),
        *density_reference_outputs("powder, algorithm and seed"),
        _o("density_mean", "1", "packing density, mean over seeds",
           "rho (5.22) of each powder, algorithm and tolerance, averaged over every seed "
           "(converged or not)"),
        _o("density_std", "1", "packing density, standard deviation over seeds",
           "sample standard deviation (ddof 1); NaN for one seed"),
    )
    default_outputs = tuple(o.name for o in outputs)
    plots = {"comparison": "solderpaste.plot.relaxation_comparison:plot_comparison",
             "error-vs-time": "solderpaste.plot.relaxation_comparison:plot_error_vs_time"}

    def run(self, scene: Scene, *, executor, progress: bool = False):
        import numpy as np
        import xarray as xr

        from solderpaste.core.errors import SceneError

        from solderpaste.studies.packing import check_packing_size

        p = scene.parameters
        check_packing_size([p["n_particles"]])
        dists = scene.models["distribution"]
        relaxes = scene.models["relaxation"]
        for choice in (*dists, *relaxes):
            if choice.sweeps:
                raise SceneError(f"relaxation-comparison: {choice.label()!r} sweeps "
                                 f"{', '.join(choice.sweeps)}; list the models instead.")
        tolerances = sorted(scene.values("tolerance"), reverse=True)
        settings = {"initial_density": p["initial_density"], "box_shape": (1.0, 1.0, 1.0),
                    "boundary": p["boundary"], "max_sweeps": p["max_sweeps"],
                    "contact_gap": p["contact_gap"],
                    "contact_wall_margin": p["contact_wall_margin"]}
        algorithms = [(c.name, dict(c.params)) for c in relaxes]
        n_seeds = p["seeds"]
        want_z = scene.wants("contact_number")
        tasks = [((d.name, dict(d.params)), algorithms, p["n_particles"], tolerances, settings,
                  want_z) for d in dists for _ in range(n_seeds)]
        # (every algorithm and tolerance of a point restarts from its stream: same packing)
        keys = [(("distribution", d.label()), ("seed", k)) for d in dists
                for k in range(n_seeds)]
        results = map_points(comparison_point, tasks, executor=executor, seed=scene.seed,
                             progress=progress, description="packings", keys=keys,
                             seeding=scene.seeding)
        from solderpaste.studies.packing import warn_starts, warn_undefined

        packings = [row for per_point in results for per_tol in per_point for row in per_tol]
        warn_undefined(self.name, [row["undefined"] for row in packings])
        warn_starts(self.name, [row["verdict"] for row in packings])
        shape = (len(dists), len(relaxes), len(tolerances), n_seeds)
        arr = {k: np.full(shape, np.nan) for k in _SCALARS}
        for t, rows in enumerate(results):
            di, k = divmod(t, n_seeds)
            for ai, per_tol in enumerate(rows):
                for ti, row in enumerate(per_tol):
                    for key in _SCALARS:
                        arr[key][di, ai, ti, k] = row[key]
        rho = arr["packing_density"]
        dims = ("distribution", "algorithm", "tolerance", "seed")

        def attrs(name):
            return self.output(name).attrs()

        data: dict[str, Any] = {k: (dims, arr[k], attrs(k)) for k in _SCALARS
                                if scene.wants(k)}
        names = ("density_tolerance_error", "density_reference",
                 "density_reference_uncertainty", "density_reference_exponent")
        if any(scene.wants(v) for v in names):
            from solderpaste.studies.packing import tolerance_reference

            ref, unc, power = tolerance_reference(rho, arr["converged"], tolerances)
            for name, dim, value in zip(names, (dims, dims[:2] + dims[3:], dims[:2], dims[:2]),
                                        (np.abs(rho - ref[:, :, None, :]), ref, unc, power)):
                if scene.wants(name):
                    data[name] = (dim, value, attrs(name))
        if scene.wants("density_mean"):
            data["density_mean"] = (dims[:3], rho.mean(axis=3), attrs("density_mean"))
        if scene.wants("density_std"):
            std = rho.std(axis=3, ddof=1) if n_seeds > 1 else np.full(shape[:3], np.nan)
            data["density_std"] = (dims[:3], std, attrs("density_std"))
        coords = {
            "distribution": ("distribution", [c.label() for c in dists],
                             {"long_name": "powder"}),
            "algorithm": ("algorithm", [c.label() for c in relaxes],
                          {"long_name": "relaxation algorithm"}),
            "algorithm_name": ("algorithm", [c.name for c in relaxes],
                               {"long_name": "registry name of the relaxation algorithm",
                                "description": "the plugin name the algorithm was loaded by "
                                "(relaxation_models: its parameters)"}),
            "tolerance": ("tolerance", np.asarray(tolerances, dtype=float),
                          {"units": "1", "long_name": "overlap tolerance"}),
            "seed": ("seed", np.arange(n_seeds), {"units": "1", "long_name": "seed index"}),
        }
        ds = xr.Dataset(data, coords=coords)
        ds.attrs.update({
            "n_particles": int(p["n_particles"]), "boundary": p["boundary"],
            "initial_density": float(p["initial_density"]),
            "literature_density_equal_spheres": json.dumps(
                {"jodrey-tory": 0.642, "clarke-wiley": 0.64, "nolan-kavanagh": [0.509, 0.638],
                 "relocation (thesis Figure 5.16)": 0.60}),
            "relaxation_models": json.dumps(
                [{"name": c.name, "label": c.label(), "parameters": dict(c.params)}
                 for c in relaxes], sort_keys=True, default=str),
        })
        return ds
