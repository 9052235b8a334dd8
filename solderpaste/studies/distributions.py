"""The ``size-distribution`` study: a powder's size distribution, described and sampled.

For each distribution of the scene (and each point of its swept parameters): the density and
cdf of the radius, number- and volume-weighted, on a radius grid; quantiles; mean, standard
deviation and moments; the fraction inside a diameter window and in each J-STD-005 band, the
powder type and the Morris rule; and ``n_samples`` radii drawn at the scene's seed, as a
histogram against the density with a goodness-of-fit p-value -- the thesis' Figures 5.10 and
5.11 (3 000 draws), and Figure 6.10's two powders.
"""

from __future__ import annotations

import json
import time
from typing import Any

from solderpaste.core.errors import SceneError
from solderpaste.core.parameters import Parameter
from solderpaste.core.study import ModelSlot, Output, Study
from solderpaste.studies.scene import Scene
from solderpaste.studies.sweep import map_points

__all__ = ["SizeDistributionStudy", "goodness_of_fit"]

_WEIGHTINGS = ("number", "volume")
_QUANTILES = (0.001, 0.01, 0.1, 0.25, 0.5, 0.75, 0.9, 0.99, 0.999)

_OUTPUTS = (
    Output("probability_density", "1/m", "probability density of the radius",
           "number- or volume-weighted density of the particle radius; inf at an atom (a "
           "powder of one size, or a degenerate distribution: a Dirac delta)"),
    Output("cumulative_probability", "1", "cumulative probability of the radius",
           "fraction (of the particles or of their volume) with radius at most r"),
    Output("quantile_radius", "m", "radius quantile",
           "the radius below which the given fraction lies"),
    Output("mean_radius", "m", "mean radius", "E[R], number- or volume-weighted (5.13)"),
    Output("std_radius", "m", "standard deviation of the radius", "(5.14)"),
    Output("second_moment", "m2", "second raw moment of the radius", "E[R^2]"),
    Output("third_moment", "m3", "third raw moment of the radius",
           "E[R^3]; the powder's volume is N (4/3) pi E[R^3]"),
    Output("sauter_mean_radius", "m", "Sauter mean radius", "E[R^3] / E[R^2]"),
    Output("component_density", "1/m", "weighted density of each mixture component",
           "w_i f_i(r): the components of a mixture, summing to its density"),
    Output("fraction_in_window", "1", "fraction inside the diameter window",
           "fraction of the particles (number) or of their volume with diameter in the window"),
    Output("band_fraction", "1", "fraction inside each J-STD-005 band",
           "volume (mass) fraction with diameter inside the type's nominal band"),
    Output("powder_type", "1", "J-STD-005 powder type",
           "the finest type whose band holds >= 80 % by volume; 0 where none does"),
    Output("band_qualifies", "1", "the type's band holds enough",
           "1 where the J-STD-005 band holds >= 80 % by volume, else 0: a narrow powder "
           "qualifies for a coarser type too"),
    Output("fraction_below_type", "1", "fraction finer than the powder type's band",
           "volume (mass) fraction below the chosen type's smallest diameter; NaN where no "
           "type applies"),
    Output("fraction_above_type", "1", "fraction coarser than the powder type's band",
           "volume (mass) fraction above the chosen type's largest diameter (J-STD-005's "
           "oversize limits are not checked: this says how much); NaN where no type applies"),
    Output("largest_diameter", "m", "largest particle diameter",
           "twice the radius at the Morris quantile (number-weighted)"),
    Output("morris_rule_holds", "1", "Morris rule holds",
           "1 if the largest diameter is at most half the stencil thickness, else 0"),
    Output("sample_density", "1/m", "histogram density of the sampled radii",
           "count in the bin / (n_samples * bin width)"),
    Output("expected_bin_density", "1/m", "bin-averaged probability density",
           "(F(high) - F(low)) / bin width: what the histogram should show"),
    Output("sample_mean", "m", "mean of the sampled radii"),
    Output("sample_std", "m", "standard deviation of the sampled radii"),
    Output("sample_min", "m", "smallest sampled radius"),
    Output("sample_max", "m", "largest sampled radius"),
    Output("goodness_of_fit_statistic", "1", "goodness-of-fit statistic of the sample",
           "Kolmogorov-Smirnov D for continuous distributions, chi-squared otherwise"),
    Output("goodness_of_fit_p_value", "1", "goodness-of-fit p-value of the sample",
           "probability of a worse fit if the sample came from the distribution"),
    Output("wall_time", "s", "wall-clock time of the evaluation and sampling"),
)

#: The outputs of the J-STD-005 classification (one call of ``powder_type`` gives them all).
_TYPE_VARS = ("band_fraction", "band_qualifies", "powder_type", "fraction_below_type",
              "fraction_above_type")

_SAMPLE_VARS = ("sample_density", "expected_bin_density", "sample_mean", "sample_std",
                "sample_min", "sample_max", "goodness_of_fit_statistic",
                "goodness_of_fit_p_value")


def goodness_of_fit(distribution, sample) -> tuple[str, float, float]:
    """``(test, statistic, p_value)`` of ``sample`` against ``distribution``.

    Kolmogorov–Smirnov (``scipy.stats.kstest``) where the distribution has no atoms;
    otherwise Pearson's chi-squared over the atoms and, for the continuous part, 20 bins of
    equal probability, classes with fewer than 5 expected merged into their neighbours.
    """
    import numpy as np
    from scipy import stats

    sample = np.asarray(sample, dtype=float)
    n = sample.size
    radii, probs = distribution.atoms()
    if not radii.size:
        res = stats.kstest(sample, distribution.cdf)
        return "kolmogorov-smirnov", float(res.statistic), float(res.pvalue)
    observed = [np.count_nonzero(sample == a) for a in radii]
    expected = list(n * probs)
    rest = sample[~np.isin(sample, radii)]
    continuous = 1.0 - probs.sum()
    if continuous > 1e-12:
        edges = np.unique(distribution.ppf(np.linspace(0.0, 1.0, 21)))
        cdf = distribution.cdf(edges)
        atom_cdf = np.array([probs[radii <= e].sum() for e in edges])
        cont_cdf = cdf - atom_cdf
        expected += list(n * np.diff(cont_cdf))
        observed += list(np.histogram(rest, bins=edges)[0])
    elif rest.size:
        return "chi-squared", float("inf"), 0.0
    observed, expected = _merge_small(np.asarray(observed, float), np.asarray(expected, float))
    if observed.size < 2:
        return "chi-squared", 0.0, 1.0
    res = stats.chisquare(observed, expected * observed.sum() / expected.sum())
    return "chi-squared", float(res.statistic), float(res.pvalue)


def _merge_small(observed, expected, minimum: float = 5.0):
    import numpy as np

    obs, exp = list(observed), list(expected)
    i = 0
    while i < len(exp) and len(exp) > 1:
        if exp[i] < minimum:
            j = i + 1 if i + 1 < len(exp) else i - 1
            exp[j] += exp[i]
            obs[j] += obs[i]
            del exp[i], obs[i]
            i = max(min(i, j) - 1, 0) if j < i else i
        else:
            i += 1
    return np.asarray(obs), np.asarray(exp)


def _describe(name: str, params: dict[str, Any], radius, quantiles, n_samples: int,
              window, stencil_thickness, morris_quantile: float, wanted: tuple[str, ...], *,
              seed=None) -> dict[str, Any]:
    """One distribution: everything the scene wants except the common histogram."""
    import numpy as np

    from solderpaste.core.random import generator
    from solderpaste.core.registry import get_registry
    from solderpaste.core.powder import POWDER_TYPES

    start = time.perf_counter()
    dist = get_registry().load("distribution", name, **params)
    views = (dist.number_weighted(), dist.volume_weighted())
    out: dict[str, Any] = {}
    r = np.asarray(radius, dtype=float)
    if "probability_density" in wanted:
        with np.errstate(invalid="ignore"):
            out["probability_density"] = np.stack([v.pdf(r) for v in views])
    if "cumulative_probability" in wanted:
        out["cumulative_probability"] = np.stack([v.cdf(r) for v in views])
    if "quantile_radius" in wanted:
        out["quantile_radius"] = np.stack([v.ppf(np.asarray(quantiles)) for v in views])
    if "mean_radius" in wanted:
        out["mean_radius"] = np.array([v.mean for v in views])
    if "std_radius" in wanted:
        out["std_radius"] = np.array([v.std for v in views])
    for var, k in (("second_moment", 2), ("third_moment", 3)):
        if var in wanted:
            out[var] = np.array([v.moment(k) for v in views])
    if "sauter_mean_radius" in wanted:
        out["sauter_mean_radius"] = dist.moment(3) / dist.moment(2)
    if "component_density" in wanted and hasattr(dist, "component_models"):
        out["component_density"] = {
            label: w * m.pdf(r) for label, w, m in
            zip(dist.component_labels, dist.weights, dist.component_models)}
    if "fraction_in_window" in wanted and window is not None:
        out["fraction_in_window"] = np.array([
            dist.fraction_within(window[0], window[1], size="diameter", weighting=w)
            for w in _WEIGHTINGS])
    if any(v in wanted for v in _TYPE_VARS):
        kind = dist.powder_type()
        out["band_fraction"] = np.array([kind.fractions[t] for t in POWDER_TYPES])
        out["band_qualifies"] = np.array([int(t in kind.qualifying) for t in POWDER_TYPES])
        out["powder_type"] = int(kind.type or 0)
        out["fraction_below_type"] = kind.fraction_below
        out["fraction_above_type"] = kind.fraction_above
        out["powder_classification"] = str(kind)
    if stencil_thickness is not None and ("largest_diameter" in wanted
                                          or "morris_rule_holds" in wanted):
        rule = dist.morris_rule(stencil_thickness, quantile=morris_quantile)
        out["largest_diameter"] = rule.largest_diameter
        out["morris_rule_holds"] = int(rule.holds)
    if n_samples and any(v in wanted for v in _SAMPLE_VARS):
        sample = dist.sample(n_samples, generator(seed))
        out["sample"] = sample
        test, stat, p = goodness_of_fit(dist, sample)
        out["goodness_of_fit_test"] = test
        out["goodness_of_fit_statistic"] = stat
        out["goodness_of_fit_p_value"] = p
    out["wall_time"] = time.perf_counter() - start
    return out


class SizeDistributionStudy(Study):
    """Describe and sample particle size distributions (thesis 5.3.1, Figures 5.10, 5.11, 6.10).

    Dimensions: ``distribution`` (one entry per model and swept parameter point),
    ``weighting`` (``number``, ``volume``), ``radius`` (the grid, [m]), ``probability`` (the
    quantile levels), ``powder_type_band`` (J-STD-005 types), ``bin`` (the histogram of the
    sampled radii, common to all distributions) and ``component`` (the components of mixtures).

    Every size in the Dataset is a **radius**, except ``largest_diameter``, the window and the
    J-STD-005 band edges, which are **diameters** as powder practice states them.
    """

    name = "size-distribution"
    summary = "pdf, cdf, quantiles, moments, powder type and a sampled histogram"
    title = "Particle size distribution"
    model_slots = (ModelSlot("distribution", many=True, required=True,
                             description="the size distributions to describe"),)
    model_options = (Parameter("label", None, "", "the distribution's label in the Dataset",
                               kind="str", optional=True),)
    parameters = (
        Parameter("radius", None, "m", "the radius grid (default: num_radii points spanning "
                  "the 0.01 %-99.99 % quantiles of every distribution)", optional=True,
                  low=0.0),
        Parameter("num_radii", 241, "1", "points of the automatic radius grid", kind="int",
                  low=2, high=10**6),
        Parameter("quantiles", _QUANTILES, "1", "probabilities at which to give the radius",
                  kind="floats", low=0.0, high=1.0),
        Parameter("n_samples", 3000, "1", "radii to draw at the scene's seed (0: none; the "
                  "thesis' Figures 5.10 and 5.11 use 3 000)", kind="int", low=0, high=10**8),
        Parameter("bins", 30, "1", "bins of the histogram of the sampled radii", kind="int",
                  low=1, high=10**5),
        Parameter("window", None, "m", "a diameter window [low, high] for fraction_in_window "
                  "(e.g. the thesis' 20-45 um)", kind="floats", optional=True, low=0.0),
        Parameter("stencil_thickness", None, "m", "stencil thickness for the Morris rule",
                  optional=True, low=0.0, low_inclusive=False),
        Parameter("morris_quantile", 0.999, "1", "the quantile taken as the largest particle "
                  "for the Morris rule", low=0.0, high=1.0, low_inclusive=False),
    )
    sweepable = frozenset({"radius"})
    outputs = _OUTPUTS
    default_outputs = ("probability_density", "cumulative_probability", "quantile_radius",
                       "mean_radius", "std_radius", "third_moment", "component_density",
                       "fraction_in_window", "band_fraction", "band_qualifies",
                       "powder_type", "fraction_below_type", "fraction_above_type",
                       "largest_diameter", "morris_rule_holds", "sample_density",
                       "expected_bin_density", "sample_mean", "sample_std", "sample_min",
                       "sample_max", "goodness_of_fit_statistic", "goodness_of_fit_p_value")
    plots = {"density": "solderpaste.plot.distributions:plot_size_density",
             "cumulative": "solderpaste.plot.distributions:plot_size_cumulative"}

    def run(self, scene: Scene, *, executor, progress: bool = False):
        import numpy as np
        import xarray as xr

        from solderpaste.core.registry import get_registry
        from solderpaste.core.powder import POWDER_TYPES

        reg = get_registry()
        p = scene.parameters
        window = p["window"]
        if window is not None and (len(window) != 2 or not window[0] < window[1]):
            raise SceneError(f"size-distribution: window = {list(window)} must be two "
                             "diameters [low, high] with low < high.")
        entries = []  # (label, name, params)
        for choice in scene.models["distribution"]:
            points = choice.points()
            for point in points:
                label = choice.label()
                if choice.sweeps:
                    inner = ", ".join(f"{k}={point[k]:g}" if isinstance(point[k], float)
                                      else f"{k}={point[k]}" for k in choice.sweeps)
                    label = f"{label} [{inner}]"
                entries.append((label, choice.name, point))
        labels = [e[0] for e in entries]
        if len(set(labels)) != len(labels):
            raise SceneError("size-distribution: two distributions have the same label; give "
                             "each a distinct label = \"...\".")
        models = [reg.load("distribution", name, **params) for _, name, params in entries]
        if p["radius"] is not None:
            radius = np.asarray(scene.values("radius"), dtype=float)
        else:
            radius = _radius_grid(models, p["num_radii"])
        quantiles = np.asarray(p["quantiles"], dtype=float)
        wanted = tuple(o.name for o in self.outputs if scene.wants(o.name))
        tasks = [(name, params, radius, quantiles, p["n_samples"], window,
                  p["stencil_thickness"], p["morris_quantile"], wanted)
                 for _, name, params in entries]
        results = map_points(_describe, tasks, executor=executor, seed=scene.seed,
                             progress=progress, description="size distributions")

        data_vars: dict[str, Any] = {}

        def put(var: str, dims: tuple[str, ...], arr) -> None:
            o = self.output(var)
            attrs = {"units": o.units, "long_name": o.long_name}
            if o.description:
                attrs["description"] = o.description
            data_vars[var] = (dims, np.asarray(arr), attrs)

        D, W = ("distribution",), ("weighting",)
        for var, dims in (("probability_density", D + W + ("radius",)),
                          ("cumulative_probability", D + W + ("radius",)),
                          ("quantile_radius", D + W + ("probability",)),
                          ("mean_radius", D + W), ("std_radius", D + W),
                          ("second_moment", D + W), ("third_moment", D + W),
                          ("sauter_mean_radius", D), ("fraction_in_window", D + W),
                          ("band_fraction", D + ("powder_type_band",)),
                          ("band_qualifies", D + ("powder_type_band",)),
                          ("powder_type", D), ("fraction_below_type", D),
                          ("fraction_above_type", D), ("largest_diameter", D),
                          ("morris_rule_holds", D)):
            if var in wanted and all(var in res for res in results):
                put(var, dims, np.stack([np.asarray(res[var]) for res in results]))
        component_labels: list[str] = []
        if "component_density" in wanted:
            for res in results:
                for label in res.get("component_density", {}):
                    if label not in component_labels:
                        component_labels.append(label)
            if component_labels:
                arr = np.full((len(results), len(component_labels), radius.size), np.nan)
                for i, res in enumerate(results):
                    for label, values in res.get("component_density", {}).items():
                        arr[i, component_labels.index(label)] = values
                put("component_density", D + ("component", "radius"), arr)
        sampled = all("sample" in res for res in results) and results
        coords: dict[str, Any] = {
            "distribution": ("distribution", labels, {"long_name": "size distribution"}),
            "distribution_name": ("distribution", [e[1] for e in entries],
                                  {"long_name": "registry name of the size distribution"}),
            "distribution_parameters": ("distribution",
                                        [json.dumps(m.params, sort_keys=True) for m in models],
                                        {"long_name": "parameters of the size distribution "
                                                      "(JSON, SI units)"}),
            "weighting": ("weighting", list(_WEIGHTINGS),
                          {"long_name": "what the distribution counts: particles or volume"}),
            "radius": ("radius", radius, {"units": "m", "long_name": "particle radius"}),
            "probability": ("probability", quantiles,
                            {"units": "1", "long_name": "cumulative probability level"}),
        }
        if any("powder_classification" in res for res in results):
            coords["powder_classification"] = (
                "distribution", [res.get("powder_classification", "") for res in results],
                {"long_name": "J-STD-005 classification, in words (type, band, fractions "
                              "below and above, coarser types, notes)"})
        if "band_fraction" in data_vars or "band_qualifies" in data_vars:
            types = list(POWDER_TYPES)
            coords["powder_type_band"] = ("powder_type_band", np.asarray(types),
                                          {"units": "1", "long_name": "J-STD-005 powder type"})
            coords["band_low_diameter"] = ("powder_type_band",
                                           np.array([POWDER_TYPES[t][0] for t in types]),
                                           {"units": "m", "long_name": "smallest diameter of "
                                                                       "the type's band"})
            coords["band_high_diameter"] = ("powder_type_band",
                                            np.array([POWDER_TYPES[t][1] for t in types]),
                                            {"units": "m", "long_name": "largest diameter of "
                                                                        "the type's band"})
        if component_labels:
            coords["component"] = ("component", component_labels,
                                   {"long_name": "mixture component"})
        if sampled:
            samples = [res["sample"] for res in results]
            lo = min(float(s.min()) for s in samples)
            hi = max(float(s.max()) for s in samples)
            if hi <= lo:  # every radius equal: one bin around it
                lo, hi = lo * 0.95, hi * 1.05
            edges = np.linspace(lo, hi, p["bins"] + 1)
            width = np.diff(edges)
            if "sample_density" in wanted:
                put("sample_density", D + ("bin",),
                    np.stack([np.histogram(s, bins=edges)[0] / (s.size * width)
                              for s in samples]))
            if "expected_bin_density" in wanted:
                put("expected_bin_density", D + ("bin",),
                    np.stack([_bin_mass(m, edges) / width for m in models]))
            for var, func in (("sample_mean", np.mean), ("sample_std", np.std),
                              ("sample_min", np.min), ("sample_max", np.max)):
                if var in wanted:
                    put(var, D, np.array([float(func(s)) for s in samples]))
            for var in ("goodness_of_fit_statistic", "goodness_of_fit_p_value"):
                if var in wanted:
                    put(var, D, np.array([res[var] for res in results]))
            coords["goodness_of_fit_test"] = ("distribution",
                                              [res["goodness_of_fit_test"] for res in results],
                                              {"long_name": "goodness-of-fit test"})
            coords["bin"] = ("bin", 0.5 * (edges[:-1] + edges[1:]),
                             {"units": "m", "long_name": "centre of the histogram bin "
                                                        "(radius)"})
            coords["bin_low"] = ("bin", edges[:-1], {"units": "m",
                                                     "long_name": "lower edge of the bin"})
            coords["bin_high"] = ("bin", edges[1:], {"units": "m",
                                                     "long_name": "upper edge of the bin"})
        put("wall_time", D, np.array([res["wall_time"] for res in results]))
        ds = xr.Dataset(data_vars, coords=coords)
        ds.attrs["n_samples"] = int(p["n_samples"])
        if window is not None:
            ds.attrs["window_low_diameter"] = float(window[0])
            ds.attrs["window_high_diameter"] = float(window[1])
        if p["stencil_thickness"] is not None:
            ds.attrs["stencil_thickness"] = float(p["stencil_thickness"])
            ds.attrs["morris_quantile"] = float(p["morris_quantile"])
        return ds


def _bin_mass(dist, edges):
    """``P(low < R <= high)`` for each bin, the first bin closed on the left (as
    ``numpy.histogram`` counts)."""
    import numpy as np

    cdf = np.asarray(dist.cdf(edges), dtype=float)
    mass = np.diff(cdf)
    radii, probs = dist.atoms()
    # numpy.histogram's first bin includes its left edge, and its last bin its right edge.
    mass[0] += float(probs[radii == edges[0]].sum())
    return mass


def _radius_grid(models, num: int):
    import numpy as np

    lows, highs = [], []
    for m in models:
        for view in (m.number_weighted(), m.volume_weighted()):
            lows.append(float(view.ppf(1e-4)))
            highs.append(float(view.ppf(1.0 - 1e-4)))
    lo, hi = min(lows), max(highs)
    pad = 0.05 * (hi - lo) if hi > lo else 0.05 * hi
    return np.linspace(max(lo - pad, 0.0), hi + pad, num)
