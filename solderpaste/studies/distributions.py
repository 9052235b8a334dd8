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
    Output("sample_mean", "m", "mean of the sampled radii",
           "of the n_samples radii drawn at the scene's seed: compare with mean_radius"),
    Output("sample_std", "m", "standard deviation of the sampled radii",
           "population standard deviation (ddof 0) of the n_samples radii drawn: compare "
           "with std_radius"),
    Output("sample_min", "m", "smallest sampled radius",
           "the smallest of the n_samples radii drawn at the scene's seed"),
    Output("sample_max", "m", "largest sampled radius",
           "the largest of the n_samples radii drawn at the scene's seed"),
    Output("goodness_of_fit_statistic", "1", "goodness-of-fit statistic of the sample",
           "Kolmogorov-Smirnov D for continuous distributions, chi-squared otherwise"),
    Output("goodness_of_fit_p_value", "1", "goodness-of-fit p-value of the sample",
           "probability of a worse fit if the sample came from the distribution"),
    Output("wall_time", "s", "wall-clock time of the evaluation and sampling",
           "what describing the distribution cost: its pdf, cdf, quantiles, moments, "
           "classification and sample, as far as the asked outputs need them"),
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
    model_slots = (ModelSlot("distribution", swept_dimensions=False, many=True, required=True,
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
        def labelled(exact: bool):
            out = []  # (label, name, params, key)
            for choice in scene.models["distribution"]:
                for point in choice.points():
                    label = choice.label()
                    if choice.sweeps:
                        inner = ", ".join(
                            f"{k}={point[k]!r}" if exact and isinstance(point[k], float)
                            else f"{k}={point[k]:g}" if isinstance(point[k], float)
                            else f"{k}={point[k]}" for k in choice.sweeps)
                        label = f"{label} [{inner}]"
                    # the stream's key: the powder and its swept values exactly (not as the
                    # label rounds them)
                    key = (("distribution", choice.label()),
                           *((f"swept {k}", point[k]) for k in choice.sweeps))
                    out.append((label, choice.name, point, key))
            return out

        entries = labelled(False)
        if len({e[0] for e in entries}) != len(entries):
            entries = labelled(True)  # swept values that agree to 6 digits, told apart
        labels = [e[0] for e in entries]
        if len(set(labels)) != len(labels):
            raise SceneError("size-distribution: two distributions have the same label; give "
                             "each a distinct label = \"...\".")
        models = [reg.load("distribution", name, **params) for _, name, params, _ in entries]
        if p["radius"] is not None:
            radius = np.asarray(scene.values("radius"), dtype=float)
        else:
            radius = _radius_grid(models, p["num_radii"])
        quantiles = np.asarray(p["quantiles"], dtype=float)
        wanted = tuple(o.name for o in self.outputs if scene.wants(o.name))
        tasks = [(name, params, radius, quantiles, p["n_samples"], window,
                  p["stencil_thickness"], p["morris_quantile"], wanted)
                 for _, name, params, _ in entries]
        # each powder's sample from its own stream, keyed by its powder and swept values
        results = map_points(_describe, tasks, executor=executor, seed=scene.seed,
                             progress=progress, description="size distributions",
                             keys=[key for *_, key in entries],
                             seeding=scene.seeding)

        data_vars: dict[str, Any] = {}

        def put(var: str, dims: tuple[str, ...], arr) -> None:
            data_vars[var] = (dims, np.asarray(arr), self.output(var).attrs())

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
            **_distribution_coords(labels, entries, models),
            "radius": ("radius", radius, {"units": "m", "long_name": "particle radius"}),
            "probability": ("probability", quantiles,
                            {"units": "1", "long_name": "cumulative probability level"}),
        }
        if any("powder_classification" in res for res in results):
            coords["powder_classification"] = (
                "distribution", [res.get("powder_classification", "") for res in results],
                {"long_name": "J-STD-005 classification, in words (type, band, fractions "
                              "below and above, coarser types, notes)",
                 "description": "the powder type of powder_type, said in full for a "
                                "reader of the archive"})
        if "band_fraction" in data_vars or "band_qualifies" in data_vars:
            types = list(POWDER_TYPES)
            coords["powder_type_band"] = ("powder_type_band", np.asarray(types),
                                          {"units": "1", "long_name": "J-STD-005 powder type"})
            coords["band_low_diameter"] = ("powder_type_band",
                                           np.array([POWDER_TYPES[t][0] for t in types]),
                                           {"units": "m", "long_name": "smallest diameter of "
                                                                       "the type's band",
                                            "description": "J-STD-005's lower diameter of "
                                                           "the band that must hold 80 % of "
                                                           "the powder"})
            coords["band_high_diameter"] = ("powder_type_band",
                                            np.array([POWDER_TYPES[t][1] for t in types]),
                                            {"units": "m", "long_name": "largest diameter of "
                                                                        "the type's band",
                                             "description": "J-STD-005's upper diameter of "
                                                            "the band that must hold 80 % of "
                                                            "the powder"})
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
                                              {"long_name": "goodness-of-fit test",
                                               "description": "the test of the sample "
                                               "against the distribution: Kolmogorov-Smirnov "
                                               "where the distribution has no atoms, Pearson's "
                                               "chi-squared otherwise"})
            coords["bin"] = ("bin", 0.5 * (edges[:-1] + edges[1:]),
                             {"units": "m", "long_name": "centre of the histogram bin "
                                                        "(radius)"})
            coords["bin_low"] = ("bin", edges[:-1], {
                "units": "m", "long_name": "lower edge of the bin",
                "description": "bins equal in radius from the smallest to the largest radius "
                "sampled of every powder"})
            coords["bin_high"] = ("bin", edges[1:], {
                "units": "m", "long_name": "upper edge of the bin",
                "description": "bins equal in radius from the smallest to the largest radius "
                "sampled of every powder"})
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


def _distribution_coords(labels, entries, models) -> dict[str, Any]:
    """The coordinates both studies give their ``distribution`` and ``weighting`` dimensions:
    the label, registry name and parameters (JSON, SI units) of each distribution."""
    return {
        "distribution": ("distribution", labels, {"long_name": "size distribution"}),
        "distribution_name": ("distribution", [e[1] for e in entries],
                              {"long_name": "registry name of the size distribution",
                               "description": "the plugin name the distribution was loaded "
                               "by"}),
        "distribution_parameters": ("distribution",
                                    [json.dumps(m.params, sort_keys=True) for m in models],
                                    {"long_name": "parameters of the size distribution "
                                                  "(JSON, SI units)",
                                     "description": "the parameters the distribution was "
                                     "evaluated with, by name"}),
        "weighting": ("weighting", list(_WEIGHTINGS),
                      {"long_name": "what the distribution counts: particles or volume"}),
    }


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


# -- distribution-work-precision ------------------------------------------------------------------
#: The moment orders ``k`` of ``E[R^k]`` measured by default: fractional orders (quadrature for
#: the normal), integer ones (its recurrence) and high orders, whose integrand peaks far out.
_WP_ORDERS = (-0.5, 0.5, 1.0, 1.5, 2.0, 3.0, 4.5, 6.0, 12.5, 32.5, 63.5)
#: The quantile levels measured by default: the far tails on both sides and the body.
_WP_PROBABILITIES = (1e-300, 1e-100, 1e-12, 1e-6, 1e-3, 0.1, 0.5, 0.9, 0.999, 1.0 - 1e-6,
                     1.0 - 1e-12, 1.0 - 1e-16)
#: The distributions the study has an mpmath reference for.
_WP_REFERENCES = ("equal", "normal", "lognormal", "bimodal", "mixture", "empirical")

_WP_OUTPUTS = (
    Output("moment_relative_error", "1", "relative error of the raw moment",
           "|moment(k) - E[R^k]| / E[R^k] against the mpmath reference (0 where both overflow "
           "to inf); up to 1.1e-16 for a correctly rounded result"),
    Output("moment_wall_time", "s", "wall-clock time of one moment",
           "best of repeats of moment(k) on a freshly built distribution (no cached moments)"),
    Output("quantile_relative_error", "1", "relative error of the quantile",
           "|ppf(q) - r_q| / r_q against the mpmath root of the reference cdf (sf above the "
           "median); below 1e-25, the root's resolution, it reads 0"),
    Output("quantile_wall_time", "s", "wall-clock time of one quantile",
           "best of repeats of ppf(q) for one q on a freshly built distribution"),
    Output("reference_quantile_radius", "m", "reference quantile radius",
           "r_q: the smallest radius with F(r) >= q, in mpmath, rounded to a float"),
    Output("tail_probability_relative_error", "1", "relative error of the tail probability",
           "cdf below the median, sf above it, at the float radius nearest r_q, against "
           "mpmath at that radius"),
    Output("ks_distance", "1", "Kolmogorov-Smirnov distance of the sample",
           "sup |F_n - F| of n_samples radii against the distribution's cdf (atoms counted "
           "exactly), root mean square over the replicates; about 0.87/sqrt(n) for a sound "
           "sampler of a continuous distribution"),
    Output("sample_mean_deviation", "1", "error of the sample mean in standard errors",
           "|mean of n radii - E[R]| / (std(R) / sqrt(n)) with E[R] and std(R) from mpmath, "
           "root mean square over the replicates: about 1 for an unbiased sampler, growing "
           "as sqrt(n) for a biased one"),
    Output("sampling_wall_time", "s", "wall-clock time of drawing the sample",
           "best over the replicates of sample(n_samples) on a freshly built distribution"),
)


def _mp():
    import mpmath

    return mpmath


def _careful(func, dps: int):
    """``func()`` evaluated in mpmath at ``dps + 20`` digits and more, until two precisions
    agree to ``dps - 5`` digits: a difference of nearly equal terms (``Phi(z) - Phi(a)`` near
    ``r = 0``) is then resolved however much it cancels."""
    mp = _mp()
    extra, previous = 20, None
    while extra <= 4000:
        with mp.workdps(dps + extra):
            value = func()
        if previous is not None and (value == previous or abs(value - previous)
                                     <= abs(value) * mp.mpf(10) ** (5 - dps)):
            return value
        previous, extra = value, 2 * extra
    raise ArithmeticError("mpmath reference did not settle to its precision")


class _Reference:
    """A number-weighted distribution in mpmath: ``cdf``, ``sf``, partial moments below and
    above ``r`` and raw moments, from the distribution's parameters (not its kernels)."""

    atomic = False  # purely atomic: its quantiles are the exact generalised inverse

    def __init__(self, dps: int) -> None:
        self.dps = dps
        self._moments: dict = {}

    def moment(self, k):
        if k not in self._moments:
            self._moments[k] = self._moment(k)
        return self._moments[k]

    def atoms(self) -> list:
        return []


class _AtomicReference(_Reference):
    atomic = True

    def __init__(self, radii, probs, dps: int) -> None:
        super().__init__(dps)
        mp = _mp()
        self._atoms = [(mp.mpf(float(r)), mp.mpf(float(p))) for r, p in zip(radii, probs)
                       if p > 0.0]

    def atoms(self):
        return self._atoms

    def cdf(self, r):
        return _mp().fsum(p for x, p in self._atoms if x <= r)

    def sf(self, r):
        return _mp().fsum(p for x, p in self._atoms if x > r)

    def partial(self, k, r):
        return _mp().fsum(p * x ** k for x, p in self._atoms if x <= r)

    def upper(self, k, r):
        return _mp().fsum(p * x ** k for x, p in self._atoms if x > r)

    def _moment(self, k):
        return self.partial(k, _mp().inf)


class _NormalReference(_Reference):
    """The normal N(mean, std²) truncated to ``r > 0``: ``(Phi(z) - Phi(-m)) / Phi(m)``
    (``m = mean/std``), its moments by the parabolic cylinder function,

    .. math:: E[R^k] = \\sigma^k \\Gamma(k+1) e^{-m^2/4} D_{-k-1}(-m)
              / (\\sqrt{2\\pi}\\,\\Phi(m)),

    and its integer partial moments by ``∫ z^j phi(z) dz`` recurrences."""

    def __init__(self, mean: float, std: float, dps: int) -> None:
        super().__init__(dps)
        mp = _mp()
        self.mu, self.sigma = mp.mpf(mean), mp.mpf(std)

    def _z(self, r):
        return (r - self.mu) / self.sigma

    def _is_near(self, r) -> bool:
        """Whether ``d (m + 1) <= 1`` (``d = r/std``, ``m = mean/std``): there ``Phi(z) -
        Phi(-m)`` cancels, and the series :meth:`_near` is used instead."""
        return r / self.sigma * (self.mu / self.sigma + 1) <= 1

    def _near(self, k, r):
        """``∫_0^r s^k f(s) ds`` near ``s = 0`` by the Hermite series
        ``exp(m t - t²/2) = sum_n He_n(m) t^n / n!`` (``t = s/std``), integrated term by
        term: ``std^k phi(m)/Phi(m) sum_n He_n(m) d^(n+k+1) / (n! (n+k+1))``, free of
        cancellation for ``d (m + 1) <= 1``."""
        mp = _mp()
        m, d = self.mu / self.sigma, r / self.sigma
        he_prev, he, total, n = mp.mpf(0), mp.mpf(1), mp.mpf(0), 0
        power, factorial = d ** (k + 1), mp.mpf(1)
        tiny = mp.mpf(2) ** (-mp.mp.prec - 10)
        while True:
            term = he * power / (factorial * (n + k + 1))
            total += term
            if n > 4 and abs(term) <= tiny * abs(total):
                break
            he_prev, he = he, m * he - n * he_prev
            n += 1
            power *= d
            factorial *= n
        return self.sigma ** k * mp.npdf(m) / mp.ncdf(m) * total

    def _extra(self, r) -> int:
        """Digits that ``z = -m + r/std`` loses to the rounding of ``-m``."""
        mp = _mp()
        d = r / self.sigma
        m = self.mu / self.sigma
        return max(0, int(mp.ceil(mp.log10(max(m, 1) / d)))) if d > 0 else 0

    def cdf(self, r):
        mp = _mp()
        if r <= 0:
            return mp.mpf(0)
        if r == mp.inf:
            return mp.mpf(1)
        if self._is_near(r):
            return _careful(lambda: self._near(0, r), self.dps)

        def f():
            a = -self.mu / self.sigma
            return (mp.ncdf(a + r / self.sigma) - mp.ncdf(a)) / mp.ncdf(-a)

        return _careful(f, self.dps + self._extra(r))

    def sf(self, r):
        mp = _mp()
        if r <= 0:
            return mp.mpf(1)
        return _careful(lambda: mp.ncdf(-self._z(r)) / mp.ncdf(self.mu / self.sigma), self.dps)

    def _moment(self, k):
        mp = _mp()
        if k <= -1:
            return mp.inf

        def f():
            mu, sigma = self.mu, self.sigma
            m = mu / sigma
            return (sigma ** k * mp.gamma(k + 1) * mp.exp(-m * m / 4) * mp.pcfd(-k - 1, -m)
                    / (mp.sqrt(2 * mp.pi) * mp.ncdf(m)))

        return _careful(f, self.dps)

    def _z_moments(self, j_max: int, lo, hi):
        """``∫_lo^hi z^j phi(z) dz`` for ``j = 0..j_max`` (``hi`` may be inf)."""
        mp = _mp()

        def edge(x, j):
            return mp.mpf(0) if mp.isinf(x) else x ** j * mp.npdf(x)

        out = [mp.ncdf(hi) - mp.ncdf(lo), mp.npdf(lo) - (0 if mp.isinf(hi) else mp.npdf(hi))]
        for j in range(2, j_max + 1):
            out.append((j - 1) * out[j - 2] + edge(lo, j - 1) - edge(hi, j - 1))
        return out

    def _binomial(self, k, lo, hi):
        mp = _mp()
        if not (float(k).is_integer() and k >= 0):
            raise ArithmeticError("the normal reference has integer partial moments only")
        k = int(k)
        moments = self._z_moments(k, lo, hi)
        total = mp.fsum(mp.binomial(k, j) * self.mu ** (k - j) * self.sigma ** j * moments[j]
                        for j in range(k + 1))
        return total / mp.ncdf(self.mu / self.sigma)

    def partial(self, k, r):
        mp = _mp()
        if r <= 0:
            return mp.mpf(0)
        if self._is_near(r):
            return _careful(lambda: self._near(k, r), self.dps)
        return _careful(lambda: self._binomial(k, -self.mu / self.sigma, self._z(r)),
                        self.dps + (int(k) + 1) * self._extra(r))

    def upper(self, k, r):
        mp = _mp()
        lo = -self.mu / self.sigma if r <= 0 else self._z(r)
        return _careful(lambda: self._binomial(k, lo, mp.inf), self.dps)


class _LognormalReference(_Reference):
    """``ln r`` normal: ``Phi((ln r - t)/s)``, ``E[R^k] = exp(k t + k² s²/2)`` and the partial
    moments ``E[R^k] Phi((ln r - t - k s²)/s)``; ``t``, ``s`` from the scene's parameters in
    mpmath (``s² = ln(1 + std²/mean²)`` for mean and std)."""

    def __init__(self, params: dict, dps: int) -> None:
        super().__init__(dps)
        mp = _mp()
        with mp.workdps(dps + 20):
            if params.get("log_mean") is not None:
                self.t, self.s = mp.mpf(params["log_mean"]), mp.mpf(params["log_std"])
            else:
                mean, std = mp.mpf(params["mean"]), mp.mpf(params["std"])
                s2 = mp.log1p((std / mean) ** 2)
                self.t, self.s = mp.log(mean) - s2 / 2, mp.sqrt(s2)

    def cdf(self, r):
        mp = _mp()
        with mp.workdps(self.dps + 20):
            return mp.mpf(0) if r <= 0 else mp.ncdf((mp.log(r) - self.t) / self.s)

    def sf(self, r):
        mp = _mp()
        with mp.workdps(self.dps + 20):
            return mp.mpf(1) if r <= 0 else mp.ncdf((self.t - mp.log(r)) / self.s)

    def _moment(self, k):
        mp = _mp()
        with mp.workdps(self.dps + 20):
            return mp.exp(k * self.t + k * k * self.s ** 2 / 2)

    def partial(self, k, r):
        mp = _mp()
        with mp.workdps(self.dps + 20):
            if r <= 0:
                return mp.mpf(0)
            return self.moment(k) * mp.ncdf((mp.log(r) - self.t - k * self.s ** 2) / self.s)

    def upper(self, k, r):
        mp = _mp()
        with mp.workdps(self.dps + 20):
            if r <= 0:
                return self.moment(k)
            return self.moment(k) * mp.ncdf((self.t + k * self.s ** 2 - mp.log(r)) / self.s)


class _EmpiricalReference(_Reference):
    """A table's interpolant: the cumulative curve's polynomial pieces (the PCHIP or linear
    coefficients the distribution interpolates with: the definition of the distribution),
    their derivative ``g`` and the integrals ``∫ s^p g(s) ds`` taken exactly piece by piece
    in mpmath (powers of ``s`` expanded binomially; ``ln`` for ``s^-1``)."""

    def __init__(self, model, dps: int) -> None:
        super().__init__(dps)
        mp = _mp()
        curve = model._tables()["curve"]
        self.x = [mp.mpf(float(v)) for v in curve.x]
        coefficients = curve.c  # (degree + 1, pieces), highest power first
        degree = coefficients.shape[0] - 1
        # g on piece i: sum over n of e[i][n] (s - x_i)^n (exact: (n + 1) c needs 55 bits)
        with mp.workdps(dps + 20):
            self.e = [[mp.mpf(float(coefficients[degree - n - 1, i])) * (n + 1)
                       for n in range(degree)] for i in range(coefficients.shape[1])]
        self.shift = -3 if model.weighting == "volume" else 0
        self._pieces: dict = {}

    def _piece(self, i: int, p, a, b):
        """``∫_a^b s^p g(s) ds`` inside piece ``i``."""
        mp = _mp()
        if b <= a:
            return mp.mpf(0)
        xi = self.x[i]
        total = []
        for n, e in enumerate(self.e[i]):
            if e == 0:
                continue
            for l in range(n + 1):
                q = p + l + 1
                power = (mp.log(b / a) if q == 0 else (b ** q - a ** q) / q)
                total.append(e * mp.binomial(n, l) * (-xi) ** (n - l) * power)
        return mp.fsum(total)

    def _integral(self, p, lo, hi):
        """``∫_lo^hi s^p g(s) ds`` over the table."""
        mp = _mp()

        def f():
            parts = []
            for i in range(len(self.e)):
                a, b = max(lo, self.x[i]), min(hi, self.x[i + 1])
                if b <= a:
                    continue
                if a == self.x[i] and b == self.x[i + 1]:  # a whole piece: computed once
                    key = (i, p, mp.mp.prec)
                    if key not in self._pieces:
                        self._pieces[key] = self._piece(i, p, a, b)
                    parts.append(self._pieces[key])
                else:
                    parts.append(self._piece(i, p, a, b))
            return mp.fsum(parts)

        return _careful(f, self.dps)

    def _whole(self, p):
        if p not in self._pieces:
            self._pieces[p] = self._integral(p, self.x[0], self.x[-1])
        return self._pieces[p]

    def cdf(self, r):
        return self.partial(0, r)

    def sf(self, r):
        return self.upper(0, r)

    def partial(self, k, r):
        mp = _mp()
        p = k + self.shift
        if r <= self.x[0]:
            return mp.mpf(0)
        return self._integral(p, self.x[0], min(r, self.x[-1])) / self._whole(self.shift)

    def upper(self, k, r):
        mp = _mp()
        p = k + self.shift
        if r >= self.x[-1]:
            return mp.mpf(0)
        return self._integral(p, max(r, self.x[0]), self.x[-1]) / self._whole(self.shift)

    def _moment(self, k):
        return self._whole(k + self.shift) / self._whole(self.shift)


class _MixtureReference(_Reference):
    """``sum_i w_i F_i``: the components' references, weighted by their number fractions
    (exact ratios of the counts where the mixture was given by counts)."""

    def __init__(self, model, dps: int) -> None:
        super().__init__(dps)
        mp = _mp()
        counts = model.counts
        total = sum(counts) if counts else None
        with mp.workdps(dps + 20):  # (count / total: not rounded to a float's 53 bits)
            self.parts = [(mp.mpf(counts[i]) / total if counts else mp.mpf(float(w)),
                           _reference(m, dps))
                          for i, (w, m) in enumerate(zip(model.weights,
                                                         model.component_models))
                          if w > 0.0]
        self.atomic = all(ref.atomic for _, ref in self.parts)

    def atoms(self):
        return [(x, w * p) for w, ref in self.parts for x, p in ref.atoms()]

    def cdf(self, r):
        return _mp().fsum(w * ref.cdf(r) for w, ref in self.parts)

    def sf(self, r):
        return _mp().fsum(w * ref.sf(r) for w, ref in self.parts)

    def partial(self, k, r):
        return _mp().fsum(w * ref.partial(k, r) for w, ref in self.parts)

    def upper(self, k, r):
        return _mp().fsum(w * ref.upper(k, r) for w, ref in self.parts)

    def _moment(self, k):
        return _mp().fsum(w * ref.moment(k) for w, ref in self.parts)


def _reference(model, dps: int) -> _Reference:
    """The mpmath reference of a built-in distribution ``model`` (number-weighted)."""
    name = getattr(model, "name", "")
    params = dict(model.params)
    if name == "normal" and params.get("std"):
        return _NormalReference(params["mean"], params["std"], dps)
    if name == "lognormal" and not model._degenerate:
        return _LognormalReference(params, dps)
    if name == "empirical":
        return _EmpiricalReference(model, dps)
    if name == "mixture":
        return _MixtureReference(model, dps)
    if name in ("equal", "bimodal", "normal", "lognormal"):
        if name == "equal":
            return _AtomicReference([params["radius"]], [1.0], dps)
        if name == "normal":  # std = 0: one size
            return _AtomicReference([params["mean"]], [1.0], dps)
        radii, probs = model.atoms()
        return _AtomicReference(radii, probs, dps)
    raise SceneError(
        f"distribution-work-precision: distribution {name!r} has no mpmath reference here; "
        f"the study measures {', '.join(repr(n) for n in _WP_REFERENCES)} (and mixtures of "
        "them): list one of those instead.")


class _Weighted:
    """The number- or volume-weighted view of a reference (the volume view from the partial
    moments of order 3)."""

    def __init__(self, ref: _Reference, weighting: str) -> None:
        self.ref, self.volume = ref, weighting == "volume"
        self.atomic = ref.atomic

    def cdf(self, r):
        if not self.volume:
            return self.ref.cdf(r)
        return self.ref.partial(3, r) / self.ref.moment(3)

    def sf(self, r):
        if not self.volume:
            return self.ref.sf(r)
        return self.ref.upper(3, r) / self.ref.moment(3)

    def moment(self, k):
        if not self.volume:
            return self.ref.moment(k)
        return self.ref.moment(k + 3) / self.ref.moment(3)

    def atoms(self):
        atoms = self.ref.atoms()
        if not self.volume:
            return atoms
        return [(x, p * x ** 3 / self.ref.moment(3)) for x, p in atoms]

    def ppf(self, q: float, start: float):
        """The smallest radius with ``F(r) >= q`` (``S(r) <= 1 - q`` above the median, with
        ``1 - q`` exact): the atom for a purely atomic distribution, else the root of
        ``ln F(r) - ln q`` (``ln(1 - q) - ln S(r)``) in ``ln r`` to ``dps - 5`` digits, by
        a safeguarded regula falsi in a bracket grown around ``start`` (where the bracket
        begins changes no digit of the root, only how soon it is found)."""
        import math

        mp = _mp()
        with mp.workdps(self.ref.dps + 10):
            q_mp = mp.mpf(q)
            upper = q > 0.5
            p = 1 - q_mp  # exact: q is a float
            if self.atomic:
                total = mp.mpf(0)
                atoms = sorted(self.atoms())
                for x, w in atoms:
                    total += w
                    if total >= q_mp or (upper and mp.fsum(v for y, v in atoms if y > x) <= p):
                        return x
                return atoms[-1][0]

            def g(x):  # increasing in x = ln r; >= 0 at and above the quantile
                r = mp.exp(x)
                value = self.sf(r) if upper else self.cdf(r)
                if value <= 0:
                    return mp.inf if upper else -mp.inf
                return mp.log(p) - mp.log(value) if upper else mp.log(value) - mp.log(q_mp)

            x0 = mp.log(start) if start > 0.0 and math.isfinite(start) else mp.mpf(0)
            step = mp.log(2)
            lo = x0 - step
            while g(lo) >= 0:
                step *= 2
                lo -= step
            step = mp.log(2)
            hi = x0 + step
            while g(hi) < 0:
                step *= 2
                hi += step
            g_lo, g_hi = g(lo), g(hi)
            # Illinois' regula falsi, a bisection where it stalls or meets an infinity (a
            # cdf of 0 below the support): the bracket lo < root <= hi shrinks to the
            # tolerance, also onto a jump (an atom) or the start of a flat stretch.
            tolerance = mp.mpf(10) ** (5 - self.ref.dps)
            side, count, width = 0, 0, hi - lo
            while hi - lo > tolerance:
                mid = (lo + hi) / 2
                x = mid
                if mp.isfinite(g_lo) and mp.isfinite(g_hi) and g_hi > g_lo and count < 3:
                    x = hi - g_hi * (hi - lo) / (g_hi - g_lo)
                    if not lo < x < hi:
                        x = mid
                count += 1
                if x == mid or hi - lo <= width / 2:
                    count, width = 0, hi - lo
                g_x = g(x)
                if g_x >= 0:
                    hi, g_hi = x, g_x
                    if side == 1:
                        g_lo /= 2
                    side = 1
                else:
                    lo, g_lo = x, g_x
                    if side == -1:
                        g_hi /= 2
                    side = -1
            return mp.exp(hi)


#: Relative differences below this are below the references' resolution (their quantiles are
#: roots found to ``10^(5 - reference_digits)``, at least 1e-25 here) and read as 0.
_RESOLUTION = 1e-25


def _rel(obtained: float, reference) -> float:
    """``|obtained - reference| / |reference|`` in mpmath (the reference not rounded first),
    0 where both are the same infinity (an overflow where float64 overflows) and where the
    difference is below the reference's resolution, :data:`_RESOLUTION`."""
    import math

    mp = _mp()
    if mp.isinf(reference) or math.isinf(obtained) or math.isnan(obtained):
        return 0.0 if float(reference) == obtained else math.inf
    if float(reference) == math.inf:  # the true value is beyond the floats
        return 0.0 if obtained == math.inf else math.inf
    with mp.workdps(40):
        if reference == 0:
            return float(abs(mp.mpf(obtained)))
        error = float(abs(mp.mpf(obtained) - reference) / abs(reference))
    return 0.0 if error < _RESOLUTION else error


def _best_time(build, call, repeats: int) -> tuple[Any, float]:
    """``call(build())`` once untimed (imports, first-use tables), then ``repeats`` times on
    a fresh ``build()`` each, timed: the last value and the best time [s]."""
    import math

    call(build())
    best, value = math.inf, None
    for _ in range(repeats):
        target = build()
        start = time.perf_counter()
        value = call(target)
        best = min(best, time.perf_counter() - start)
    return value, best


def _ks_distance(dist, sample) -> float:
    """``sup |F_n - F|`` of ``sample`` against ``dist.cdf``, on both sides of every distinct
    sample value (``F(x-) = F(x)`` minus the atom at ``x``): exact with atoms too."""
    import numpy as np

    x, counts = np.unique(np.asarray(sample, dtype=float), return_counts=True)
    n = counts.sum()
    right = np.cumsum(counts) / n
    left = right - counts / n
    f = np.asarray(dist.cdf(x), dtype=float)
    radii, probs = dist.atoms()
    jump = np.zeros(x.shape)
    if radii.size:
        idx = np.searchsorted(x, radii)
        hit = (idx < x.size) & (x[np.minimum(idx, x.size - 1)] == radii)
        np.add.at(jump, idx[hit], probs[hit])
    return float(max(np.max(np.abs(right - f)), np.max(np.abs(left - (f - jump)))))


def _work_precision_point(name: str, params: dict[str, Any], orders, probabilities, sizes,
                          repeats: int, replicates: int, dps: int, wanted: tuple[str, ...],
                          keyed: bool = False, *, seed=None) -> dict[str, Any]:
    """One distribution: its moments, quantiles and samples against the mpmath reference.

    The samples of size ``n`` draw from a stream of ``seed``'s own: with ``keyed``, keyed by
    ``n`` (so another size in the list leaves this one's samples as they were), else the
    ``j``-th of ``seed.spawn(len(sizes))`` (the positional seeding); replicate ``i`` from
    that stream's ``i``-th child."""
    import math

    import numpy as np

    from solderpaste.core.random import generator
    from solderpaste.core.registry import get_registry

    reg = get_registry()

    def build():
        return reg.load("distribution", name, **params)

    model = build()
    ref = _reference(model, dps)
    views = {w: _Weighted(ref, w) for w in _WEIGHTINGS}
    out: dict[str, Any] = {}
    shape = (len(_WEIGHTINGS), len(orders))
    if any(v in wanted for v in ("moment_relative_error", "moment_wall_time")):
        err, wall = np.full(shape, np.nan), np.full(shape, np.nan)
        for i, w in enumerate(_WEIGHTINGS):
            for j, k in enumerate(orders):
                value, wall[i, j] = _best_time(lambda: build().weighted(w),
                                               lambda d: d.moment(k), repeats)
                err[i, j] = _rel(value, views[w].moment(k))
        out["moment_relative_error"], out["moment_wall_time"] = err, wall
    quantile_vars = ("quantile_relative_error", "quantile_wall_time",
                     "reference_quantile_radius", "tail_probability_relative_error")
    if any(v in wanted for v in quantile_vars):
        shape = (len(_WEIGHTINGS), len(probabilities))
        err, wall, radius, tail = (np.full(shape, np.nan) for _ in range(4))
        for i, w in enumerate(_WEIGHTINGS):
            view = model.weighted(w)
            for j, q in enumerate(probabilities):
                value, wall[i, j] = _best_time(lambda: build().weighted(w),
                                               lambda d: float(d.ppf(q)), repeats)
                exact = views[w].ppf(q, value)
                err[i, j] = _rel(value, exact)
                radius[i, j] = float(exact)
                r = radius[i, j]
                if q <= 0.5:
                    tail[i, j] = _rel(float(view.cdf(r)), views[w].cdf(_mp().mpf(r)))
                else:
                    tail[i, j] = _rel(float(view.sf(r)), views[w].sf(_mp().mpf(r)))
        out.update(quantile_relative_error=err, quantile_wall_time=wall,
                   reference_quantile_radius=radius, tail_probability_relative_error=tail)
    sample_vars = ("ks_distance", "sample_mean_deviation", "sampling_wall_time")
    if any(v in wanted for v in sample_vars):
        mp = _mp()
        mean_ref = ref.moment(1)
        with mp.workdps(dps + 20):
            std_ref = mp.sqrt(max(ref.moment(2) - mean_ref ** 2, 0))
        model.sample(16, generator(np.random.SeedSequence(0)))  # untimed: first use
        ks, dev, wall = (np.full(len(sizes), np.nan) for _ in range(3))
        if seed is None:
            streams = [None] * len(sizes)
        elif keyed:
            from solderpaste.core.random import key_words

            streams = [np.random.SeedSequence(seed.entropy, spawn_key=(
                *seed.spawn_key, *key_words((("sample_size", int(n)),)))) for n in sizes]
        else:
            streams = seed.spawn(len(sizes))
        for j, n in enumerate(sizes):
            best, d_sq, z_sq = math.inf, [], []
            children = (streams[j].spawn(replicates) if streams[j] is not None
                        else [np.random.SeedSequence(j * 1000 + i) for i in range(replicates)])
            for child in children:
                target, rng = build(), generator(child)
                start = time.perf_counter()
                sample = target.sample(int(n), rng)
                best = min(best, time.perf_counter() - start)
                d_sq.append(_ks_distance(model, sample) ** 2)
                with mp.workdps(dps + 20):
                    # (fsum: the float sum correctly rounded, 1e-16 of a standard error)
                    gap = abs(mp.mpf(math.fsum(sample)) / n - mean_ref)
                    z = gap / (std_ref / mp.sqrt(n)) if std_ref > 0 else (
                        mp.mpf(0) if gap == 0 else mp.inf)
                z_sq.append(float(z) ** 2)
            ks[j], dev[j], wall[j] = math.sqrt(np.mean(d_sq)), math.sqrt(np.mean(z_sq)), best
        out.update(ks_distance=ks, sample_mean_deviation=dev, sampling_wall_time=wall)
    return out


class DistributionWorkPrecision(Study):
    """Error against run time of a size distribution's numerical parts, against mpmath.

    For each distribution of the scene (``distribution``, number- and volume-weighted:
    ``weighting``): the relative error and cost of the raw moment ``E[R^k]`` for each moment
    ``order`` (quadrature, recurrences or closed forms, whichever the distribution uses), of
    the quantile ``ppf(q)`` for each ``probability`` (closed forms, Newton's method or
    bisection), with the tail probability (cdf, or sf above the median) at the reference
    quantile; and, for each ``sample_size`` ``n``, the Kolmogorov-Smirnov distance and the
    error of the sample mean in standard errors of ``n`` sampled radii, with the time to draw
    them. A distribution has no accuracy knob, so the error is measured at a grid of inputs.

    The reference is independent of the methods measured: mpmath at ``reference_digits``
    digits from the distribution's parameters (truncated normal: ``Phi`` differences and the
    parabolic cylinder function; log-normal: closed forms; empirical: the interpolant's
    polynomial pieces integrated exactly; mixtures: their components; atoms exactly), its
    quantiles by bisection of the mpmath cdf. Times are the best of ``repeats`` calls, each on
    a freshly built distribution (no cached moments), after one untimed call.
    """

    name = "distribution-work-precision"
    summary = "error against run time of moments, quantiles and sampling, against mpmath"
    title = "Error against run time: size distributions"
    model_slots = (ModelSlot("distribution", swept_dimensions=False, many=True, required=True,
                             description="the size distributions to measure"),)
    model_options = (Parameter("label", None, "", "the distribution's label in the Dataset",
                               kind="str", optional=True),)
    parameters = (
        Parameter("orders", _WP_ORDERS, "1", "moment orders k of E[R^k] (k > -1: a density "
                  "positive at r = 0 has no moment of order <= -1)", kind="floats", low=-1.0,
                  low_inclusive=False, high=200.0),
        Parameter("probabilities", _WP_PROBABILITIES, "1", "quantile levels q of ppf(q)",
                  kind="floats", low=0.0, high=1.0, low_inclusive=False,
                  high_inclusive=False),
        Parameter("n_samples", [100, 1000, 10000, 100000], "1", "sample sizes n to draw",
                  kind="int", low=2, high=10**7),
        Parameter("replicates", 8, "1", "independent samples of each size (their root mean "
                  "square error is given)", kind="int", low=1, high=1000),
        Parameter("repeats", 3, "1", "timing repeats (the best is kept)", kind="int", low=1,
                  high=100),
        Parameter("reference_digits", 30, "1", "decimal digits of the mpmath reference",
                  kind="int", low=20, high=200),
    )
    sweepable = frozenset({"n_samples"})
    outputs = _WP_OUTPUTS
    default_outputs = tuple(o.name for o in _WP_OUTPUTS)
    plots = {"work-precision":
             "solderpaste.plot.distributions_quality:plot_distribution_work_precision"}

    def run(self, scene: Scene, *, executor, progress: bool = False):
        import numpy as np
        import xarray as xr

        p = scene.parameters
        orders = [float(k) for k in p["orders"]]
        probabilities = [float(q) for q in p["probabilities"]]
        sizes = [int(n) for n in scene.values("n_samples")]
        for what, values in (("orders", orders), ("probabilities", probabilities)):
            if len(set(values)) != len(values):
                repeated = next(v for v in values if values.count(v) > 1)
                raise SceneError(f"{self.name}: {what} lists {repeated!r} twice; give each "
                                 "value once.")
        entries = []
        for choice in scene.models["distribution"]:
            if choice.sweeps:
                raise SceneError(f"{self.name}: distribution {choice.label()!r} sweeps "
                                 f"{', '.join(choice.sweeps)}; list the variants as separate "
                                 "distributions with labels instead.")
            entries.append((choice.label(), choice.name, choice.points()[0]))
        labels = [e[0] for e in entries]
        if len(set(labels)) != len(labels):
            raise SceneError(f"{self.name}: two distributions have the same label; give each "
                             "a distinct label = \"...\".")
        from solderpaste.core.registry import get_registry

        models = [get_registry().load("distribution", n, **pp) for _, n, pp in entries]
        for model in models:  # refuse what has no reference before any work
            _reference(model, p["reference_digits"])
        wanted = tuple(o.name for o in self.outputs if scene.wants(o.name))
        tasks = [(n, pp, orders, probabilities, sizes, p["repeats"], p["replicates"],
                  p["reference_digits"], wanted, scene.seeding == "keyed")
                 for _, n, pp in entries]
        results = map_points(_work_precision_point, tasks, executor=executor, seed=scene.seed,
                             progress=progress, description="distribution work-precision",
                             keys=[(("distribution", label),) for label in labels],
                             seeding=scene.seeding)
        D, W = ("distribution",), ("weighting",)
        dims = {"moment_relative_error": D + W + ("order",),
                "moment_wall_time": D + W + ("order",),
                "quantile_relative_error": D + W + ("probability",),
                "quantile_wall_time": D + W + ("probability",),
                "reference_quantile_radius": D + W + ("probability",),
                "tail_probability_relative_error": D + W + ("probability",),
                "ks_distance": D + ("sample_size",),
                "sample_mean_deviation": D + ("sample_size",),
                "sampling_wall_time": D + ("sample_size",)}
        data_vars: dict[str, Any] = {}
        for var in wanted:
            data_vars[var] = (dims[var], np.stack([np.asarray(r[var]) for r in results]),
                              self.output(var).attrs())
        coords: dict[str, Any] = {
            **_distribution_coords(labels, entries, models),
            "order": ("order", np.asarray(orders), {"units": "1",
                                                    "long_name": "moment order k"}),
            "probability": ("probability", np.asarray(probabilities),
                            {"units": "1", "long_name": "quantile level q"}),
            "sample_size": ("sample_size", np.asarray(sizes),
                            {"units": "1", "long_name": "radii drawn n"}),
        }
        ds = xr.Dataset(data_vars, coords=coords)
        ds.attrs.update({
            "reference": f"mpmath at {int(p['reference_digits'])} digits from the "
                         "distributions' parameters (truncated normal: Phi differences and "
                         "parabolic cylinder functions; log-normal: closed forms; empirical: "
                         "the interpolant's pieces integrated exactly; mixtures: their "
                         "components); quantiles by bisection of the mpmath cdf",
            "repeats": int(p["repeats"]), "replicates": int(p["replicates"])})
        return ds


__all__ += ["DistributionWorkPrecision"]
