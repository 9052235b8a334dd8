"""Paste microstructure and the powder -> packing -> viscosity chain (thesis 5.4.2, 6.1.3).

- ``microstructure`` — random packings of powders separated to a solid fraction (5.24)-(5.28):
  per-particle and per-pair variables of the first packing (Figure 5.22 as a cross-section),
  and for every powder and seed the neighbour number and mean gap for any neighbour
  thresholds (Figures 5.23, 5.24 against the spread of the radii), the gap distribution and
  the radial distribution function;
- ``powder-viscosity`` — for a list of powders, packings over seeds, the maximum solid
  fraction of each viscosity model from each packing (rho for (6.17), rho/1.145 for Sengun's
  fluidity limit) and the relative viscosity with its uncertainty from the spread of rho
  (Figures 6.8, 6.9 and Table 6.1 from simulated packings);
- ``powder-design`` — Figure 6.10: powders inside a size window (fraction outside, packing
  density, viscosity at a target solid fraction) and a coarse optimiser over mixtures of two
  narrow normal powders, with the packing-noise limit on what it can tell apart.

Packings are computed by :func:`solderpaste.studies.packing.pack_point` (the ``packing``
study's own code). Within one scene a packing for the same (powder, N, seed, algorithm,
settings) is computed once: the tasks are de-duplicated before :func:`map_points`, and a
small in-process memo keyed by the same and the point's seed keeps them for re-use.
"""

from __future__ import annotations

import json
import math
import time
import warnings
from collections import OrderedDict
from typing import Any

from solderpaste.core.errors import SceneError
from solderpaste.core.parameters import Parameter
from solderpaste.core.random import DEFAULT_SEEDING
from solderpaste.core.study import ModelSlot, Output, Study
from solderpaste.studies.packing import (_BOUNDARY, _MAX_SWEEPS, _RHO0, _SEEDS, _SHAPE, _TOL,
                                         AXES, _model_attrs, _settings,
                                         check_packing_size, convergence_verdict,
                                         joined_advice, pack_point, warn_starts,
                                         warn_unconverged, warn_undefined)
from solderpaste.studies.scene import Scene
from solderpaste.studies.sweep import map_points

__all__ = ["MicrostructureStudy", "PowderDesign", "PowderViscosity", "microstructure_point",
           "packing_point"]

# -- packings, computed once --------------------------------------------------------------------
#: The in-process memo of packings: (powder, relaxation, N, settings, seed) -> result.
_MEMO: OrderedDict[str, dict[str, Any]] = OrderedDict()
#: At most this many packings are kept, and only those of at most MEMO_MAX_N particles.
MEMO_SIZE = 256
MEMO_MAX_N = 100_000


def _key(*parts: Any) -> str:
    return json.dumps(parts, sort_keys=True, default=str)


def packing_point(dist, relax, n_particles: int, settings: dict[str, Any], *, seed=None):
    """One packing (:func:`pack_point`), memoised by powder, algorithm, N, settings and seed.

    Returns the packing's state, its history and the sampled radii.
    """
    seed_key = None if seed is None else (seed.entropy, tuple(seed.spawn_key))
    key = _key(dist, relax, int(n_particles), settings, seed_key)
    if key in _MEMO:
        _MEMO.move_to_end(key)
        return _MEMO[key]
    res = pack_point(dist, relax, n_particles, settings, (), seed=seed)
    out = {k: res[k] for k in ("state", "history", "sampled", "wall_time", "advice", "start")}
    if n_particles <= MEMO_MAX_N:
        _MEMO[key] = out
        while len(_MEMO) > MEMO_SIZE:
            _MEMO.popitem(last=False)
    return out


def _powder_key(dist) -> str:
    """A powder as a key value: what it is (registry name and parameters, exactly), not its
    label, so that equal powders under two labels are one packing, as de-duplicated."""
    return _key(dist)


def _unique_map(func, tasks: list[tuple], *, executor, seed: int, progress: bool,
                description: str, needed=None, keys=None,
                seeding: str = DEFAULT_SEEDING) -> list[Any]:
    """``map_points`` over the distinct tasks only; results in the order of ``tasks``.

    ``needed`` (a flag per task): each distinct task is given, as its last argument, whether
    any of its tasks is needed, so that ``func`` skips the others; they stay points of the
    map, so that every task keeps its seed (its key's, or positionally point ``i``'s)
    whichever are needed. ``keys`` (one per task, ``seeding="keyed"``): a task's stream; tasks
    are one point only where their keys are equal too, and two distinct tasks with one key
    are refused (:func:`~solderpaste.studies.sweep.map_points`)."""
    from solderpaste.core.random import canonical_key

    keyed = keys is not None and seeding != "positional"
    index: dict[str, int] = {}
    unique: list[tuple] = []
    unique_keys: list[Any] = []
    where = []
    for i, t in enumerate(tasks):
        k = _key(*t)
        if keyed:
            k += "|" + canonical_key(keys[i])
        if k not in index:
            index[k] = len(unique)
            unique.append(t)
            unique_keys.append(keys[i] if keyed else None)
        where.append(index[k])
    if needed is not None:
        flags = [False] * len(unique)
        for w, n in zip(where, needed):
            flags[w] = flags[w] or bool(n)
        unique = [(*t, n) for t, n in zip(unique, flags)]
    results = map_points(func, unique, executor=executor, seed=seed, progress=progress,
                         description=description, keys=unique_keys if keyed else None,
                         seeding=seeding)
    return [results[i] for i in where]


def _powder_settings(scene: Scene) -> dict[str, Any]:
    s = _settings(scene)
    return {k: s[k] for k in ("boundary", "initial_density", "tolerance", "box_shape",
                              "max_sweeps")}


def _check_unconverged(converged, labels, policy: str, study: str, verdicts=()):
    """Apply ``unconverged``: 'raise' on any, 'exclude' (all of a powder excluded: raise).
    ``verdicts``: each packing's :func:`~solderpaste.studies.packing.convergence_verdict`,
    whose advice the refusals give; packings left out ('exclude') or used unconverged
    ('include') are said in one warning (:func:`~solderpaste.studies.packing.warn_unconverged`)."""
    import numpy as np

    conv = np.asarray(converged, dtype=bool)
    todo = joined_advice(verdicts) or "raise max_sweeps or loosen the tolerance"
    bad = [labels[i] for i in range(conv.shape[0]) if not conv[i].all()]
    if policy == "raise" and bad:
        raise SceneError(f"{study}: the packing of powder {bad[0]!r} did not converge for "
                         f"{int((~conv[labels.index(bad[0])]).sum())} of {conv.shape[1]} seeds "
                         f"({todo}; or set unconverged = 'exclude' or 'include').")
    if policy == "exclude":
        none = [labels[i] for i in range(conv.shape[0]) if not conv[i].any()]
        if none:
            raise SceneError(f"{study}: no packing of powder {none[0]!r} converged, so it has "
                             f"no packing density ({todo}; or set unconverged = 'include' to "
                             "use the unconverged packings).")
    what = "left out of" if policy == "exclude" else "used in"
    warn_unconverged(study, verdicts, consequence=f"those of {', '.join(map(repr, bad))} were "
                     f"{what} the statistics, unconverged = {policy!r}")
    warn_starts(study, verdicts)
    return conv if policy == "exclude" else np.ones_like(conv)


def _seed_stats(values, use):
    """Mean and standard error over the seeds (last axis) of the used values."""
    import numpy as np

    v = np.where(use, values, np.nan)
    n = np.sum(use, axis=-1)
    mean = np.nanmean(v, axis=-1)
    with warnings.catch_warnings():  # one used seed: no spread (NaN), not a warning
        warnings.simplefilter("ignore", RuntimeWarning)
        se = np.where(n > 1, np.nanstd(v, axis=-1, ddof=1) / np.sqrt(np.maximum(n, 1)), np.nan)
    return mean, se


# -- parameters ---------------------------------------------------------------------------------
_N = Parameter("n_particles", 3000, "1", "particles per packing (3000 in the thesis, 5.3.4)",
               kind="int", low=2, high=10 ** 8)
_PHI = Parameter("solid_fraction", 0.5, "1", "solid volume fraction of the paste (0.5 in the "
                 "thesis, 5.4.2)", low=0.0, high=1.0, low_inclusive=False,
                 high_inclusive=False)
_UNCONVERGED = Parameter("unconverged", "exclude", "", "packings whose relaxation did not "
                         "converge: 'exclude' them from the statistics (flagged in "
                         "converged), 'raise', or 'include' them (still flagged)", kind="str",
                         choices=("exclude", "raise", "include"))
_LABEL = Parameter("label", None, "", "the model's label in the Dataset", kind="str",
                   optional=True)
_RELAX_SLOT = ModelSlot("relaxation", swept_dimensions=False,
                        many=False, required=False, default=("relocation",),
                        description="the relaxation algorithm")


def _o(name, units, long_name, description):
    return Output(name, units, long_name, description)


def _relax(scene: Scene) -> tuple[str, dict[str, Any]]:
    choice = scene.models["relaxation"][0]
    if choice.sweeps:
        raise SceneError(f"this study takes one relaxation; {choice.label()!r} sweeps "
                         f"{', '.join(choice.sweeps)}.")
    return choice.name, dict(choice.params)


def _powders(scene: Scene) -> list[tuple[str, tuple[str, dict[str, Any]]]]:
    out = []
    for choice in scene.models["distribution"]:
        if choice.sweeps:
            raise SceneError(f"powder {choice.label()!r} sweeps {', '.join(choice.sweeps)}; "
                             "list the powders one by one instead.")
        out.append((choice.label(), (choice.name, dict(choice.params))))
    return out


# -- microstructure -------------------------------------------------------------------------------
#: The microstructure's per-particle and per-pair variables (of the first paste, at
#: pair_threshold) and its means over the thresholds; with centre, box, gap_density,
#: overlap_pairs and rdf they need a paste, the rest (packing_density, converged,
#: radius_relative_std, separation_factor, radius, wall_time) the packing only.
_FIRST_OUTPUTS = frozenset({"neighbour_number", "particle_mean_gap", "counted", "pair_first",
                            "pair_second", "pair_gap", "pair_relative_gap"})
_MEAN_OUTPUTS = frozenset({"mean_neighbour_number", "mean_gap"})


def microstructure_point(dist, relax, n_particles: int, settings: dict[str, Any],
                         options: dict[str, Any], keep: bool, *, seed=None) -> dict[str, Any]:
    """One microstructure: a packing (memoised), dispersed, with its statistics.

    Only what ``options["wanted"]`` (the outputs; every one if absent) needs is computed:
    no dispersal for the packing's own variables, the neighbour statistics of the thresholds
    only for their means, those of ``pair_threshold`` only for the gap distribution and the
    kept per-particle and per-pair variables. ``keep`` returns the packing state, and the
    paste state and the per-pair arrays (the first packing's) where computed."""
    import numpy as np

    from solderpaste.core.errors import UndefinedStatisticWarning
    from solderpaste.core.random import generator
    from solderpaste.packing import microstructure as pm
    from solderpaste.packing import paste_statistics as ps

    start = time.perf_counter()
    want = set(options["wanted"]) if "wanted" in options else \
        {o.name for o in MicrostructureStudy.outputs}
    if "state" in options:  # from an archive
        packed = {"state": options["state"], "converged": options["converged"],
                  "sampled": options["state"].radii,
                  # a stored packing says whether it converged, not by how much, nor
                  # whether its start set its density
                  "verdict": (bool(options["converged"]), math.nan, math.nan, "", "")}
    else:
        res = packing_point(dist, relax, n_particles, settings, seed=seed)
        packed = {"state": res["state"], "converged": bool(res["history"].converged),
                  "sampled": res["sampled"], "verdict": convergence_verdict(res)}
    state = packed["state"]
    out: dict[str, Any] = {
        "packing_density": state.packing_density, "converged": packed["converged"],
        "verdict": packed["verdict"],
        # of the powder as sampled (the 'grow' step enlarges a few loose particles)
        "radius_relative_std": float(np.std(packed["sampled"]) / np.mean(packed["sampled"])),
        "undefined": [],
    }
    if keep:
        out["state"] = state
    means = bool(want & _MEAN_OUTPUTS)
    need_first = "gap_density" in want or (keep and bool(want & _FIRST_OUTPUTS))
    if not (means or need_first or options["rdf"] or "overlap_pairs" in want
            or (keep and want & {"centre", "box"})):
        out["wall_time"] = time.perf_counter() - start
        return out
    # the disturbance draws from a stream of its own, so it never shifts the packing's
    rng = generator(np.random.SeedSequence(0) if seed is None else seed.spawn(1)[0])
    stats, first = [], None
    with warnings.catch_warnings():
        # said once by the parent, for all the results (see _warn_overlaps, warn_undefined):
        # a warning in a process or dask worker would not reach the user
        warnings.simplefilter("ignore", pm.PasteOverlapWarning)
        warnings.simplefilter("ignore", UndefinedStatisticWarning)
        paste = pm.disperse(state, options["solid_fraction"], rng,
                            direction=options["direction"])
        if means:
            stats = [ps.neighbour_statistics(paste, threshold=t,
                                             wall_margin=options["wall_margin"])
                     for t in options["thresholds"]]
        if need_first:
            first = next((st for st, t in zip(stats, options["thresholds"])
                          if t == options["pair_threshold"]), None) or \
                ps.neighbour_statistics(paste, threshold=options["pair_threshold"],
                                        wall_margin=options["wall_margin"])
    pairs, walls, deepest = pm.paste_overlaps(paste)
    s_factor = pm.separation_factor(state.packing_density, options["solid_fraction"])
    out.update({
        "overlap_pairs": pairs,
        # the parent's warning: (pairs, walls, deepest, S, the message)
        "overlaps": (pairs, walls, deepest, s_factor,
                     pm.overlap_message(paste, pairs, walls, deepest, s_factor)
                     if pairs or walls else ""),
    })
    if means:
        out["mean_neighbour_number"] = [s.mean_neighbours for s in stats]
        out["mean_gap"] = [s.mean_gap for s in stats]
    if "gap_density" in want:
        # One range for every paste, so that every seed's classes are the coordinate's: a
        # paste has no overlaps; those it has anyway are counted apart (overlap_pairs).
        out["gap_density"], out["gap_edges"] = ps.gap_distribution(
            first, bins=options["gap_bins"], gap_range=(0.0, options["pair_threshold"]))
    out["undefined"] = _undefined(paste, stats, first, options, want)
    if options["rdf"]:
        try:
            out["rdf_r"], out["rdf"], _ = ps.radial_distribution(
                paste, r_max=options["rdf_max"], bins=options["rdf_bins"])
        except Exception as exc:  # a box too small for the reach: say so in the result
            raise SceneError(f"microstructure: {exc}") from exc
    if keep:
        out["paste"] = paste
        if first is not None:
            out["stats"] = first
    out["wall_time"] = time.perf_counter() - start
    return out


def _undefined(paste, stats, first, options, want) -> list[tuple[str, str]]:
    """(statistics, why) of the wanted statistics NaN in one microstructure, for the parent's
    :func:`~solderpaste.studies.packing.warn_undefined` (``stats``, ``first``: the neighbour
    statistics computed, of the thresholds and of pair_threshold; [] and None if not)."""
    import numpy as np

    from solderpaste.packing import paste_statistics as ps

    means = [n for n in ("mean_neighbour_number", "mean_gap") if n in want and stats]
    density = "gap_density" in want
    some = stats[0] if stats else first
    if some is None:
        return []
    if paste.n_particles and not some.counted.any():  # the same particles at every threshold
        names = means + (["gap_density"] if density else [])
        return [(", ".join(names), ps.no_counted_reason(paste, options["wall_margin"]))] \
            if names else []
    out = []
    empty = [t for t, st in zip(options["thresholds"], stats) if math.isnan(st.mean_gap)]
    if empty and "mean_gap" in want:
        out.append(("mean_gap", "no counted pair of neighbours is closer than "
                    f"neighbour_threshold = {', '.join(f'{t:g}' for t in empty)} mean radii; "
                    "use a larger neighbour_threshold"))
    if density and not np.any(first.pair_gap[first.pair_counted] >= 0.0):
        out.append(("gap_density", "no counted pair of neighbours has a gap in [0, "
                    f"pair_threshold = {options['pair_threshold']:g}] mean radii; use a larger "
                    "pair_threshold"))
    return out


def _warn_overlaps(results) -> None:
    """One :class:`~solderpaste.packing.microstructure.PasteOverlapWarning` for the pastes of
    the study that still have overlaps, if any: how many, the worst and what to do. Given by
    the parent process, as :func:`~solderpaste.studies.packing.warn_unconverged` is."""
    from solderpaste.packing.microstructure import PasteOverlapWarning

    bad = [r["overlaps"] for r in results if "overlaps" in r and r["overlaps"][4]]
    if not bad:
        return
    worst = max(bad, key=lambda o: o[2])
    warnings.warn(f"microstructure: {len(bad)} of {len(results)} pastes have overlaps (their "
                  "negative gaps are in mean_gap and pair_gap, and left out of gap_density; "
                  f"overlap_pairs counts them); the worst: {worst[4]}.", PasteOverlapWarning,
                  stacklevel=3)


def _read_archive(path: str, group: str | None):
    """A packing state from an archive written by the ``packing`` study: the state, whether
    it converged, its powder's label and the archive's attributes."""
    import numpy as np

    from solderpaste import io
    from solderpaste.core.relaxation import PackingState

    try:
        ds = io.open_study(path, group)
    except Exception as exc:
        raise SceneError(f"packing_archive = {path!r}, packing_group = {group!r}: {exc}") from exc
    missing = [v for v in ("radius", "centre", "box") if v not in ds]
    if missing:
        raise SceneError(f"packing_archive = {path!r}: the group lacks {missing}; write it with "
                         "the packing study asking for radius, centre and box.")
    state = PackingState(ds["radius"].values, ds["centre"].values, ds["box"].values,
                         str(ds.attrs.get("boundary", "walls")))
    converged = bool(np.all(ds["converged"].values)) if "converged" in ds else True
    return state, converged, str(ds.attrs.get("distribution", "archive")), dict(ds.attrs)


#: What an archive's packing was, written as the microstructure's ``packing_*`` attributes
#: (where the archive has them): its own attribute -> ours.
_ARCHIVE_ATTRS = {"distribution_models": "packing_distribution_models",
                  "relaxation_models": "packing_relaxation_models",
                  "solderpaste_seed": "packing_seed", "solderpaste_seeding": "packing_seeding",
                  "tolerance": "packing_tolerance",
                  "n_particles": "packing_n_particles"}


def _archive_conflicts(scene: Scene, n_archive: int, archived: dict[str, Any]) -> list[str]:
    """The keys of a scene that an archive's packing would silently override: a powder, an
    algorithm, more seeds, or a packing setting given explicitly that differs from the
    archive's (or that the archive does not record)."""
    import numpy as np

    given = scene.source.get("parameters", {}) or {}
    models = scene.source.get("models", {}) or {}
    out = [f"[models] {kind}" for kind in ("distribution", "relaxation") if kind in models]
    if scene.parameters["seeds"] > 1:
        out.append(f"seeds = {scene.parameters['seeds']}")
    if "n_particles" in given and scene.parameters["n_particles"] != n_archive:
        out.append(f"n_particles = {scene.parameters['n_particles']}")
    for key in ("boundary", "initial_density", "tolerance", "box_shape", "max_sweeps"):
        if key not in given:
            continue
        ours, theirs = scene.parameters[key], archived.get(key)
        if isinstance(ours, str) or isinstance(theirs, str):
            same = str(ours) == str(theirs)
        else:
            try:
                same = theirs is not None and np.array_equal(np.asarray(ours, dtype=float),
                                                             np.asarray(theirs, dtype=float))
            except (TypeError, ValueError):
                same = False
        if not same:
            plain = theirs.tolist() if hasattr(theirs, "tolist") else theirs  # numpy -> python
            out.append(f"{key} = {ours!r} (the archive's packing: "
                       + ("not recorded" if theirs is None else repr(plain)) + ")")
    return out


class MicrostructureStudy(Study):
    """The microstructure of a paste (thesis 5.4.2, Figures 5.22-5.24).

    Each powder (``[models] distribution``, one or a list) is packed ``seeds`` times and each
    packing dispersed to ``solid_fraction`` (5.24)-(5.28). Variables per powder, threshold and
    seed: ``mean_neighbour_number``, ``mean_gap`` (gaps in mean radii; neighbours closer than
    ``neighbour_threshold`` mean radii, 0.3 in the thesis; any list of thresholds), the dry
    ``packing_density``, ``separation_factor``, ``converged``; the gap distribution and
    ``rdf`` (g(r); a walled box restricted to its core) per powder and seed. Of the first
    packing, for neighbours closer than ``pair_threshold``: per particle ``radius``,
    ``centre``, ``neighbour_number``, ``particle_mean_gap``,
    ``counted``; per neighbour pair ``pair_first``, ``pair_second`` (particle indices),
    ``pair_gap``, ``pair_relative_gap``.

    ``packing_archive`` (and ``packing_group``) start from a packing stored by the
    ``packing`` study instead of packing a powder: one paste of the archive's packing, its
    powder's label as the ``distribution``; a scene that also names a ``[models]``
    distribution or relaxation, ``seeds > 1`` or an ``n_particles`` other than the
    archive's is refused (the archive's packing would override them), and the attributes
    ``packing_distribution_models`` etc. say what the archive's packing was.

    A paste that still has overlaps (a packing whose leftover overlaps are deeper than the
    separation clears) is said in one
    :class:`~solderpaste.packing.microstructure.PasteOverlapWarning`; ``gap_density`` takes
    the gaps in ``[0, pair_threshold]`` for every paste (one set of classes) and
    ``overlap_pairs`` counts the overlaps. Statistics with nothing to average (no particle
    ``wall_margin`` radii from the walls) are NaN, said in one
    :class:`~solderpaste.core.errors.UndefinedStatisticWarning` (of the statistics asked).

    Only what ``[outputs] variables`` need is computed (:func:`microstructure_point`): the
    packing's own variables (``packing_density``, ``converged``, ``radius_relative_std``,
    ``separation_factor``, ``radius``) need no dispersal, the rest only the statistics they
    are made of; the variables asked for are those of a run of every output.
    """

    name = "microstructure"
    summary = "A paste's microstructure: separation, disturbance, neighbours, gaps, g(r)"
    title = "Microstructure of a dense suspension (thesis 5.4.2, Figures 5.22-5.24)"
    model_slots = (
        ModelSlot("distribution", swept_dimensions=False, many=True, required=False,
                  description="the powders (or packing_archive)"),
        _RELAX_SLOT,
    )
    model_options = (_LABEL,)
    parameters = (
        _N, _PHI, _BOUNDARY, _RHO0, _TOL, _SHAPE, _MAX_SWEEPS,
        Parameter("seeds", 1, "1", "independent packings per powder (a seed dimension)",
                  kind="int", low=1, high=10 ** 4),
        Parameter("direction", "thesis", "", "direction law of the disturbance: 'thesis' "
                  "(5.28) as printed, or 'isotropic'", kind="str",
                  choices=("thesis", "isotropic")),
        Parameter("neighbour_threshold", [0.3], "1", "neighbour thresholds of the means: gap "
                  "below this many mean radii (0.3 in the thesis); any list", low=0.0),
        Parameter("pair_threshold", 0.3, "1", "neighbour threshold of the per-particle and "
                  "per-pair variables and of the gap distribution", low=0.0),
        Parameter("wall_margin", 1.75, "1", "in a walled box only particles this many own "
                  "radii from every wall count", low=0.0),
        Parameter("gap_bins", 30, "1", "classes of the gap distribution", kind="int", low=1,
                  high=10 ** 5),
        Parameter("rdf_max", 4.0, "1", "reach of g(r) in mean radii", low=0.0,
                  low_inclusive=False),
        Parameter("rdf_bins", 60, "1", "shells of g(r)", kind="int", low=1, high=10 ** 5),
        Parameter("packing_archive", None, "", "start from a packing in this archive (written "
                  "by the packing study with radius, centre, box)", kind="str", optional=True),
        Parameter("packing_group", None, "", "the archive's group (optional when it holds one "
                  "study)", kind="str", optional=True),
        _UNCONVERGED,
    )
    sweepable = frozenset({"neighbour_threshold"})
    outputs = (
        _o("radius", "m", "particle radius",
           "of each particle of the first packing (first powder, seed 0); the dispersal "
           "keeps the radii"),
        _o("centre", "m", "particle centre in the paste",
           "of each particle of the first paste: the packing's centres moved apart by the "
           "separation factor (5.24)-(5.28)"),
        _o("box", "m", "box of the paste", "the packing's box times the separation factor"),
        _o("neighbour_number", "1", "neighbour number of each particle",
           "neighbours closer than pair_threshold (5.4.2 A)"),
        _o("particle_mean_gap", "1", "mean gap of each particle to its neighbours",
           "in mean radii; NaN without neighbours"),
        _o("counted", "1", "whether the particle counts in the means",
           "1 if at least wall_margin own radii from every wall"),
        _o("pair_first", "1", "first particle of the neighbour pair", "index, < pair_second"),
        _o("pair_second", "1", "second particle of the neighbour pair", "index"),
        _o("pair_gap", "1", "gap of the neighbour pair in mean radii",
           "(l_ij - r_i - r_j) / mean radius"),
        _o("pair_relative_gap", "1", "gap of the neighbour pair over its mean radius",
           "(l_ij - r_i - r_j) / ((r_i + r_j)/2)"),
        _o("mean_neighbour_number", "1", "average neighbour number", "Figure 5.23"),
        _o("mean_gap", "1", "average gap between neighbours in mean radii", "Figure 5.24"),
        _o("packing_density", "1", "packing density of the dry random packing", "(5.22)"),
        _o("separation_factor", "1", "separation factor", "(rho/phi)^(1/3), (5.24)"),
        _o("radius_relative_std", "1", "relative standard deviation of the radii",
           "the x axis of Figures 5.23, 5.24 (mean radius 1)"),
        _o("gap_density", "1", "probability density of the neighbour gaps",
           "per mean radius, counted neighbour pairs with a gap in [0, pair_threshold] "
           "(overlaps left out: see overlap_pairs); NaN where none"),
        _o("overlap_pairs", "1", "overlapping particle pairs of the paste",
           "pairs with a gap < 0, left out of gap_density (0 for a paste)"),
        _o("rdf", "1", "radial distribution function g(r)",
           "periodic box: all particles; walled box: reference particles rdf_max mean radii "
           "from every wall, normalised by the density of their core region"),
        _o("converged", "1", "whether the packing converged",
           "1 if the relaxation met its tolerance"),
        _o("wall_time", "s", "wall-clock time of the packing and microstructure",
           "the dispersal and statistics where the asked outputs need them"),
    )
    default_outputs = ("radius", "centre", "box", "neighbour_number", "pair_first",
                       "pair_second", "pair_gap", "mean_neighbour_number",
                       "mean_gap", "packing_density", "separation_factor", "gap_density", "rdf",
                       "converged", "wall_time")
    plots = {
        "cross-section": "solderpaste.plot.microstructure:plot_paste_cross_section",
        "neighbours": "solderpaste.plot.microstructure:plot_neighbours",
        "gaps": "solderpaste.plot.microstructure:plot_gap_distribution",
        "rdf": "solderpaste.plot.microstructure:plot_rdf",
    }

    def run(self, scene: Scene, *, executor, progress: bool = False):
        import numpy as np
        import xarray as xr

        from solderpaste.packing.microstructure import separation_factor

        p = scene.parameters
        settings = _powder_settings(scene)
        relax = _relax(scene)
        thresholds = sorted({float(t) for t in scene.values("neighbour_threshold")})
        options = {"pair_threshold": float(p["pair_threshold"]),
                   "solid_fraction": p["solid_fraction"], "direction": p["direction"],
                   "thresholds": thresholds, "wall_margin": p["wall_margin"],
                   "gap_bins": p["gap_bins"], "rdf": scene.wants("rdf"),
                   "rdf_max": p["rdf_max"], "rdf_bins": p["rdf_bins"],
                   # each microstructure computes only what these need (microstructure_point)
                   "wanted": sorted(scene.outputs)}
        n_seeds = p["seeds"]
        archive_attrs: dict[str, Any] = {}
        if p["packing_archive"]:
            state, conv, label, archive_attrs = _read_archive(p["packing_archive"],
                                                              p["packing_group"])
            conflicts = _archive_conflicts(scene, state.n_particles, archive_attrs)
            if conflicts:
                raise SceneError(
                    f"microstructure: packing_archive = {p['packing_archive']!r} gives the "
                    f"packing (its {state.n_particles} particles of powder {label!r}, one "
                    f"seed), which would override {', '.join(conflicts)}; leave "
                    f"{'them' if len(conflicts) > 1 else 'it'} out to disperse the archive's "
                    "packing, or leave out packing_archive to pack the powder.")
            powders = [(label, ("archive", {}))]
            n_seeds = 1
            tasks = [(None, relax, state.n_particles, settings,
                      {**options, "state": state, "converged": conv}, True)]
            keys = [(("distribution", _powder_key(None)), ("seed", 0))]
        else:
            if "distribution" not in scene.models:
                raise SceneError("microstructure: name [models] distribution or "
                                 "packing_archive.")
            powders = _powders(scene)
            check_packing_size([p["n_particles"]])
            keys = [(("distribution", _powder_key(dist)), ("seed", k))
                    for _, dist in powders for k in range(n_seeds)]
            if scene.seeding == "positional":
                kept = [pi == 0 and k == 0 for pi in range(len(powders))
                        for k in range(n_seeds)]
            else:  # the first powder's equals share its stream, so its packing: kept alike
                kept = [key == keys[0] for key in keys]
            tasks = [(dist, relax, p["n_particles"], settings, options,
                      kept[pi * n_seeds + k])
                     for pi, (_, dist) in enumerate(powders) for k in range(n_seeds)]
        # Each task carries its seed index: only equal (powder, seed index) tasks are one
        # point; without it every seed but the first would repeat one packing.
        indexed = [(t, i % n_seeds) for i, t in enumerate(tasks)]
        start = time.perf_counter()
        results = _unique_map(_indexed_microstructure, indexed, executor=executor,
                              seed=scene.seed, progress=progress, description="microstructures",
                              keys=keys, seeding=scene.seeding)
        labels = [lab for lab, _ in powders]
        shape = (len(powders), n_seeds)
        grid = lambda key: np.array([r[key] for r in results], dtype=float).reshape(
            *shape, *np.shape(results[0][key]))
        conv = grid("converged").astype(bool)
        _check_unconverged(conv, labels, p["unconverged"], "microstructure",
                           [r["verdict"] for r in results])
        _warn_overlaps(results)
        warn_undefined("microstructure", [r["undefined"] for r in results])
        data: dict[str, Any] = {}

        def put(name, dims, value):
            data[name] = (dims, value, self.output(name).attrs())

        first = results[0]
        # the packing's state (the paste has its radii, boundary and number of particles);
        # the paste and its statistics where the outputs needed them
        state, paste, stats = first["state"], first.get("paste"), first.get("stats")
        for name, dims, value in (
                ("radius", ("particle",), lambda: state.radii),
                ("centre", ("particle", "axis"), lambda: paste.centres),
                ("box", ("axis",), lambda: paste.box),
                ("neighbour_number", ("particle",), lambda: stats.neighbours),
                ("particle_mean_gap", ("particle",), lambda: stats.particle_mean_gap),
                ("counted", ("particle",), lambda: stats.counted.astype(np.int8)),
                ("pair_first", ("pair",), lambda: stats.pair_i),
                ("pair_second", ("pair",), lambda: stats.pair_j),
                ("pair_gap", ("pair",), lambda: stats.pair_gap),
                ("pair_relative_gap", ("pair",), lambda: stats.pair_relative_gap)):
            if scene.wants(name):
                put(name, dims, value())
        dims = ("distribution", "seed")
        rho = grid("packing_density")
        for name, value in (("packing_density", lambda: rho),
                            ("converged", lambda: conv.astype(np.int8)),
                            ("radius_relative_std", lambda: grid("radius_relative_std")),
                            ("overlap_pairs", lambda: grid("overlap_pairs").astype(np.int64)),
                            ("wall_time", lambda: grid("wall_time"))):
            if scene.wants(name):
                put(name, dims, value())
        if scene.wants("separation_factor"):
            put("separation_factor", dims,
                np.vectorize(lambda r: separation_factor(r, p["solid_fraction"]))(rho))
        for name in ("mean_neighbour_number", "mean_gap"):
            if scene.wants(name):
                put(name, (*dims, "neighbour_threshold"), grid(name))
        if scene.wants("gap_density"):
            put("gap_density", (*dims, "gap"), grid("gap_density"))
        if scene.wants("rdf"):
            put("rdf", (*dims, "distance"), grid("rdf"))
        coords: dict[str, Any] = {
            "distribution": ("distribution", labels, {"long_name": "powder"}),
            "seed": ("seed", np.arange(n_seeds), {"units": "1", "long_name": "seed index"}),
            "neighbour_threshold": ("neighbour_threshold", np.asarray(thresholds), {
                "units": "1", "long_name": "neighbour threshold in mean radii"}),
        }
        used = {d for v in data.values() for d in v[0]}
        if "particle" in used:
            coords["particle"] = ("particle", np.arange(state.n_particles),
                                  {"units": "1", "long_name": "particle index"})
        if "axis" in used:
            coords["axis"] = ("axis", list(AXES), {"long_name": "axis"})
        if "pair" in used:
            coords["pair"] = ("pair", np.arange(stats.pair_i.size),
                              {"units": "1", "long_name": "neighbour pair index"})
        if "gap" in used:
            edges = first["gap_edges"]
            coords["gap"] = ("gap", 0.5 * (edges[1:] + edges[:-1]),
                             {"units": "1", "long_name": "gap between neighbours in mean "
                                                         "radii (class centre)"})
        if "distance" in used:
            coords["distance"] = ("distance", first["rdf_r"], {
                "units": "1", "long_name": "centre distance in mean radii (shell centre)"})
        ds = xr.Dataset(data, coords=coords)
        ds.attrs.update({
            "solid_fraction": float(p["solid_fraction"]), "direction": p["direction"],
            "boundary": state.boundary, "n_particles": int(state.n_particles),
            "mean_radius": float(state.mean_radius),
            "dry_packing_density": float(rho[0, 0]),
            "total_wall_time": time.perf_counter() - start,
            "unconverged": p["unconverged"],
        })
        if p["packing_archive"]:
            # the scene names no powder nor relaxation (refused above): say the archive's
            ds.attrs["packing_archive"] = str(p["packing_archive"])
            ds.attrs.update({ours: archive_attrs[theirs] for theirs, ours in
                             _ARCHIVE_ATTRS.items() if theirs in archive_attrs})
        else:
            ds.attrs.update(_model_attrs(scene))
        return ds


# -- powder -> packing -> viscosity ----------------------------------------------------------------
def _density_point(dist, relax, n_particles, settings, *, seed=None) -> dict[str, Any]:
    import numpy as np

    res = packing_point(dist, relax, n_particles, settings, seed=seed)
    r = res["sampled"]
    return {"packing_density": res["state"].packing_density,
            "converged": bool(res["history"].converged), "wall_time": res["wall_time"],
            "radius_relative_std": float(np.std(r) / np.mean(r)),
            "verdict": convergence_verdict(res)}


def _pack_powders(scene, powders, relax, settings, n_particles, n_seeds, *, executor, progress,
                  extra=(), needed=None):
    """Packings of every powder (and of ``extra`` powders) over the seeds; with ``needed``
    (a flag per powder) only those of the needed powders, the others NaN (``converged``
    0, ``verdicts`` None), each packing with the seed it has when every powder is packed."""
    import numpy as np

    check_packing_size([n_particles])
    every = list(powders) + list(extra)
    tasks = [(dist, relax, n_particles, settings) for _, dist in every for _ in range(n_seeds)]
    # the task carries its seed index: equal (powder, seed index) tasks are one packing
    indexed = [(t, i % n_seeds) for i, t in enumerate(tasks)]
    flags = None if needed is None else np.repeat(np.asarray(needed, bool), n_seeds)
    keys = [(("distribution", _powder_key(dist)), ("seed", k))
            for _, dist in every for k in range(n_seeds)]
    results = _unique_map(_indexed_density, [(t, k) for t, k in indexed], executor=executor,
                          seed=scene.seed, progress=progress, description="packings",
                          needed=flags, keys=keys, seeding=scene.seeding)
    shape = (len(every), n_seeds)
    skipped = {"packing_density": math.nan, "converged": 0.0, "wall_time": math.nan,
               "radius_relative_std": math.nan, "verdict": None}
    results = [skipped if r is None else r for r in results]
    out = {k: np.array([r[k] for r in results], dtype=float).reshape(shape)
           for k in ("packing_density", "converged", "wall_time", "radius_relative_std")}
    out["verdicts"] = [r["verdict"] for r in results]
    return out


def _indexed_microstructure(task, seed_index, *, seed=None):
    """A microstructure task with its seed index (so that equal tasks are equal points)."""
    return microstructure_point(*task, seed=seed)


def _indexed_density(task, seed_index, needed=True, *, seed=None):
    """A packing task with its seed index (so that equal tasks are equal points); None for
    one not ``needed``."""
    return _density_point(*task, seed=seed) if needed else None


def _viscosity_of(model_choice, phi, rho_mean, rho_se):
    """Relative viscosity at ``phi`` (last axis) for each powder's rho, with the error
    propagated from rho's standard error: sigma_eta = |eta(rho+se) - eta(rho-se)| / 2."""
    import numpy as np

    from solderpaste.core.registry import get_registry

    model = get_registry().load("viscosity", model_choice.name, **model_choice.params)
    pm = np.asarray(model.max_packing_from_density(np.asarray(rho_mean, float)), float)

    def eta(rho):
        m = np.asarray(model.max_packing_from_density(np.asarray(rho, float)), float)
        used = m[..., None] if model.uses_max_packing else None
        return np.asarray(model.relative_viscosity(np.asarray(phi, float)[None, :], used,
                                                   errors="nan"), float)

    value = np.broadcast_to(eta(rho_mean), (np.size(rho_mean), np.size(phi))).copy()
    se = np.nan_to_num(np.asarray(rho_se, float), nan=0.0)
    hi = np.broadcast_to(eta(np.minimum(rho_mean + se, 1.0)), value.shape)
    lo = np.broadcast_to(eta(np.maximum(rho_mean - se, 1e-12)), value.shape)
    err = 0.5 * np.abs(hi - lo)
    err = np.where(np.isfinite(np.asarray(rho_se, float))[:, None], err, np.nan)
    limit = model.max_solid_fraction(pm if model.uses_max_packing else None)
    limit = np.full(pm.shape, np.nan) if limit is None else \
        np.broadcast_to(np.asarray(limit, float), pm.shape).copy()
    return value, err, limit


_VISC_SLOT = ModelSlot("viscosity", swept_dimensions=False, many=True, required=False,
                       default=({"name": "sengun"}, {"name": "modified-n", "n": 1.5}),
                       description="viscosity models that take phi_m from the packing density")


class PowderViscosity(Study):
    """Relative viscosity of pastes of simulated powders (thesis 6.1.3, Figures 6.8, 6.9,
    Table 6.1 from simulated packings).

    Each powder is packed ``seeds`` times; its packing density is the mean over the
    converged packings, with its standard error. Each viscosity model takes its own
    :math:`\\phi_m` from it (``max_packing_from_density``: :math:`\\rho` for (6.17),
    :math:`\\rho/1.145` for Sengun's fluidity limit), and gives
    :math:`\\eta_r(\\phi)` with the error propagated from the standard error of :math:`\\rho`;
    ``viscosity_ratio`` compares the powders at ``compare_phi`` (Table 6.1), its error the
    relative errors added in quadrature. The curves and the ratio table are computed only
    where one of their outputs is asked.
    """

    name = "powder-viscosity"
    summary = "Relative viscosity from simulated packings of powders (Figures 6.8, 6.9, Table 6.1)"
    title = "Powder -> packing -> viscosity (thesis Figures 6.8, 6.9, Table 6.1)"
    model_slots = (
        ModelSlot("distribution", swept_dimensions=False,
                  many=True, required=True, description="the powders"),
        _RELAX_SLOT, _VISC_SLOT,
    )
    model_options = (_LABEL,)
    parameters = (
        _N, _SEEDS, _BOUNDARY, _RHO0, _TOL, _SHAPE, _MAX_SWEEPS, _UNCONVERGED,
        Parameter("phi", {"start": 0.0, "stop": 0.55, "num": 56}, "1", "solid fractions of "
                  "the curves", low=0.0, high=1.0),
        Parameter("compare_phi", (0.5, 0.48), "1", "solid fractions of the ratio table "
                  "(Table 6.1: 0.50, 0.48)", kind="floats", low=0.0, high=1.0),
    )
    sweepable = frozenset({"phi"})
    outputs = (
        _o("packing_density", "1", "packing density of each packing", "(5.22)"),
        _o("converged", "1", "whether the packing converged", "1 if it met its tolerance"),
        _o("radius_relative_std", "1", "relative standard deviation of the radii",
           "standard deviation over the mean of the packed radii, averaged over the seeds: "
           "how wide the powder is"),
        _o("mean_packing_density", "1", "mean packing density over the used seeds",
           "the powder's packing density rho (5.22): the mean over the packings the "
           "unconverged setting keeps; each model's phi_m is taken from it"),
        _o("packing_density_standard_error", "1", "standard error of the packing density",
           "over the used seeds"),
        _o("max_solid_fraction", "1", "maximum solid fraction of the model from the packing",
           "phi_m: rho for (6.17), rho/1.145 for Sengun"),
        _o("relative_viscosity", "1", "relative viscosity", "eta_s/eta_0"),
        _o("relative_viscosity_error", "1", "uncertainty of the relative viscosity",
           "propagated from the standard error of the packing density"),
        _o("viscosity_ratio", "1", "ratio of relative viscosities",
           "numerator powder over denominator powder at compare_phi (Table 6.1)"),
        _o("viscosity_ratio_error", "1", "uncertainty of the viscosity ratio",
           "relative errors in quadrature"),
        _o("wall_time", "s", "wall-clock time of each packing",
           "what each packing cost to generate and relax"),
    )
    default_outputs = tuple(o.name for o in outputs)
    plots = {
        "curves": "solderpaste.plot.microstructure:plot_powder_viscosity",
        "ratios": "solderpaste.plot.microstructure:plot_powder_ratios",
    }

    def run(self, scene: Scene, *, executor, progress: bool = False):
        import numpy as np
        import xarray as xr

        p = scene.parameters
        powders = _powders(scene)
        labels = [lab for lab, _ in powders]
        relax = _relax(scene)
        settings = _powder_settings(scene)
        n_seeds = p["seeds"]
        packs = _pack_powders(scene, powders, relax, settings, p["n_particles"], n_seeds,
                              executor=executor, progress=progress)
        conv = packs["converged"].astype(bool)
        use = _check_unconverged(conv, labels, p["unconverged"], "powder-viscosity",
                                 packs["verdicts"])
        rho_mean, rho_se = _seed_stats(packs["packing_density"], use)
        phi = np.asarray(scene.values("phi"), float)
        cmp_phi = np.asarray(p["compare_phi"], float)
        models = scene.models["viscosity"]
        # the curves and the ratio table only where their outputs are asked
        curves = any(scene.wants(v) for v in ("max_solid_fraction", "relative_viscosity",
                                               "relative_viscosity_error"))
        table = scene.wants("viscosity_ratio") or scene.wants("viscosity_ratio_error")
        eta, err, lim, r_eta, r_err = [], [], [], [], []
        for choice in models:
            if curves:
                e, s, m = _viscosity_of(choice, phi, rho_mean, rho_se)
                eta.append(e), err.append(s), lim.append(m)
            if table:
                ce, cs, _ = _viscosity_of(choice, cmp_phi, rho_mean, rho_se)
                r_eta.append(ce[:, None, :] / ce[None, :, :])
                with np.errstate(invalid="ignore", divide="ignore"):
                    rel = cs / ce
                r_err.append(r_eta[-1] * np.sqrt(rel[:, None, :] ** 2 + rel[None, :, :] ** 2))
        data: dict[str, Any] = {}

        def put(name, dims, value):
            if scene.wants(name):
                data[name] = (dims, value(), self.output(name).attrs())

        pd = ("distribution", "seed")
        put("packing_density", pd, lambda: packs["packing_density"])
        put("converged", pd, lambda: conv.astype(np.int8))
        put("wall_time", pd, lambda: packs["wall_time"])
        put("radius_relative_std", ("distribution",),
            lambda: packs["radius_relative_std"].mean(axis=1))
        put("mean_packing_density", ("distribution",), lambda: rho_mean)
        put("packing_density_standard_error", ("distribution",), lambda: rho_se)
        put("max_solid_fraction", ("model", "distribution"), lambda: np.array(lim))
        put("relative_viscosity", ("model", "distribution", "phi"), lambda: np.array(eta))
        put("relative_viscosity_error", ("model", "distribution", "phi"), lambda: np.array(err))
        put("viscosity_ratio", ("model", "numerator", "denominator", "compare_phi"),
            lambda: np.array(r_eta))
        put("viscosity_ratio_error", ("model", "numerator", "denominator", "compare_phi"),
            lambda: np.array(r_err))
        coords: dict[str, Any] = {
            "distribution": ("distribution", labels, {"long_name": "powder"}),
            "seed": ("seed", np.arange(n_seeds), {"units": "1", "long_name": "seed index"}),
            "model": ("model", [c.label() for c in models], {"long_name": "viscosity model"}),
            "phi": ("phi", phi, {"units": "1", "long_name": "solid volume fraction"}),
            "compare_phi": ("compare_phi", cmp_phi, {"units": "1", "long_name":
                                                     "solid volume fraction of the comparison"}),
            "numerator": ("numerator", labels, {"long_name": "numerator powder"}),
            "denominator": ("denominator", labels, {"long_name": "denominator powder"}),
        }
        used = {d for v in data.values() for d in v[0]}
        coords = {k: v for k, v in coords.items() if k in used}
        ds = xr.Dataset(data, coords=coords)
        ds.attrs.update({"n_particles": int(p["n_particles"]), "boundary": settings["boundary"],
                         "tolerance": float(settings["tolerance"]),
                         "unconverged": p["unconverged"], **_model_attrs(scene)})
        return ds


# -- powder design (Figure 6.10) ------------------------------------------------------------------
def _design_powder(d_small: float, ratio: float, fraction: float, rel_std: float):
    """A mixture of two narrow normal powders by diameter: (name, params) in radii."""
    r_s = 0.5 * d_small
    r_l = r_s * ratio
    return ("mixture", {"components": [
        {"name": "normal", "weight": 1.0 - fraction, "mean": r_s, "std": rel_std * r_s},
        {"name": "normal", "weight": fraction, "mean": r_l, "std": rel_std * r_l}]})


class PowderDesign(Study):
    """Powders inside a size window and the two-powder mixture of lowest viscosity
    (thesis 6.1.3, Figure 6.10).

    For each powder of ``[models] distribution`` (the thesis: 2400 of N(23, 2^2) um with 600
    of N(42, 2^2) um diameters, against a log-normal of mean diameter 31 um, std 9 um): the
    number fraction outside the diameter ``window``, the packing density over seeds and the
    relative viscosity at ``target_phi`` (the first viscosity model), with the size density
    for the figure. The optimiser packs mixtures of two narrow normal powders (relative
    standard deviation ``component_relative_std``) on a grid of diameter ratios and number
    fractions of the large powder; the small powder sits ``window_sigmas`` standard
    deviations above the window's lower end, and a ratio that puts the large powder's upper
    tail beyond the window is left out. ``design_noise`` is the standard error of the best
    point's viscosity; ``indistinguishable`` marks the points within twice it (the packing
    noise hides their difference).

    Only what ``[outputs] variables`` need is computed: the powders' packings for their
    packing density and viscosity, the optimiser's (and the attributes ``best_*`` and
    ``design_noise``) for the ``design_*`` outputs but ``design_fraction_outside`` and for
    ``indistinguishable``, the size statistics for their own outputs; each packing has the
    seed it has in a run of every output, so the variables asked for are that run's.
    """

    name = "powder-design"
    summary = "Powders in a size window and the two-powder mixture of lowest viscosity (6.10)"
    title = "Powder design inside a size window (thesis Figure 6.10)"
    model_slots = (
        ModelSlot("distribution", swept_dimensions=False,
                  many=True, required=True, description="powders to compare"),
        _RELAX_SLOT,
        ModelSlot("viscosity", swept_dimensions=False, many=False, required=False,
                  default=({"name": "modified-n", "n": 1.5},),
                  description="the viscosity model ((6.17) by default)"),
    )
    model_options = (_LABEL,)
    parameters = (
        _N, _SEEDS, _BOUNDARY, _RHO0, _TOL, _SHAPE, _MAX_SWEEPS, _UNCONVERGED,
        Parameter("window", (20e-6, 45e-6), "m", "diameter window (20-45 um: fine pitch)",
                  kind="floats", low=0.0),
        Parameter("target_phi", 0.5, "1", "solid fraction of the paste", low=0.0, high=1.0),
        Parameter("size_ratios", (1.0, 1.5, 1.8), "1", "diameter ratios large/small of the "
                  "optimiser's grid", kind="floats", low=1.0),
        Parameter("large_fractions", (0.2, 0.4), "1", "number fractions of the large powder "
                  "of the optimiser's grid", kind="floats", low=0.0, high=1.0),
        Parameter("component_relative_std", 2.0 / 23.0, "1", "relative standard deviation of "
                  "each narrow normal powder (the thesis: 2/23)", low=0.0),
        Parameter("window_sigmas", 2.0, "1", "standard deviations between the window's ends "
                  "and the powders' means", low=0.0),
        Parameter("size_points", 200, "1", "diameters of the size density", kind="int", low=2,
                  high=10 ** 5),
    )
    outputs = (
        _o("fraction_outside", "1", "number fraction outside the diameter window",
           "the share of the powder's particles whose diameter is below or above the "
           "window (1 - the fraction within it)"),
        _o("mean_packing_density", "1", "mean packing density over the used seeds",
           "the powder's packing density rho (5.22): the mean over the packings the "
           "unconverged setting keeps"),
        _o("packing_density_standard_error", "1", "standard error of the packing density",
           "of mean_packing_density, over the used seeds"),
        _o("relative_viscosity", "1", "relative viscosity at target_phi",
           "eta_s/eta_0 of a paste of the powder at target_phi, the model taking its phi_m "
           "from mean_packing_density"),
        _o("relative_viscosity_error", "1", "uncertainty of the relative viscosity",
           "from the standard error of the packing density"),
        _o("size_density", "1/m", "number density of the diameter", "Figure 6.10"),
        _o("design_packing_density", "1", "packing density of the mixture", "mean over seeds"),
        _o("design_viscosity", "1", "relative viscosity of the mixture at target_phi",
           "eta_s/eta_0 of the two-powder mixture of each size ratio and large fraction "
           "(Figure 6.10), phi_m from its mean packing density; NaN where the large powder "
           "does not fit the window"),
        _o("design_viscosity_error", "1", "uncertainty of the mixture's viscosity",
           "propagated from the standard error of the mixture's packing density"),
        _o("design_fraction_outside", "1", "number fraction of the mixture outside the window",
           "the share of the mixture's particles whose diameter is outside the window"),
        _o("indistinguishable", "1", "whether the mixture is within the packing noise of the "
           "best", "1 if its viscosity is within twice the best's error of the best"),
        _o("design_converged", "1", "fraction of the mixture's packings that converged",
           "of its seeds, the share that met the relaxation tolerance"),
        _o("wall_time", "s", "wall-clock time of the packings", "summed over the packings "
           "the asked outputs need"),
    )
    default_outputs = tuple(o.name for o in outputs)
    plots = {
        "sizes": "solderpaste.plot.microstructure:plot_design_sizes",
        "design": "solderpaste.plot.microstructure:plot_design_map",
    }

    def run(self, scene: Scene, *, executor, progress: bool = False):
        import numpy as np
        import xarray as xr

        from solderpaste.core.registry import get_registry

        p = scene.parameters
        lo, hi = (float(v) for v in p["window"]) if len(p["window"]) == 2 else (0.0, 0.0)
        if not 0.0 < lo < hi:
            raise SceneError(f"powder-design: window = {list(p['window'])} must be two "
                             "diameters 0 < low < high [m].")
        c, k = p["component_relative_std"], p["window_sigmas"]
        if k * c >= 1.0:
            raise SceneError("powder-design: window_sigmas * component_relative_std must be "
                             "below 1.")
        d_small = lo / (1.0 - k * c)
        ratios = [float(r) for r in p["size_ratios"]]
        fractions = [float(f) for f in p["large_fractions"]]
        powders = _powders(scene)
        labels = [lab for lab, _ in powders]
        relax = _relax(scene)
        settings = _powder_settings(scene)
        n_seeds = p["seeds"]
        grid = [(f"design ratio={r:g} fraction={f:g}", _design_powder(d_small, r, f, c))
                for r in ratios for f in fractions]
        fits = np.array([r * d_small * (1.0 + k * c) <= hi for r in ratios for f in fractions])
        design = [g for g, ok in zip(grid, fits) if ok]
        m = len(powders)
        # the powders' packings, the optimiser's and the size statistics only where their
        # outputs are asked (the best mixture's attributes with the optimiser's)
        wants = scene.wants
        powder_stats = any(wants(v) for v in ("mean_packing_density", "relative_viscosity",
                                              "packing_density_standard_error",
                                              "relative_viscosity_error"))
        design_stats = any(wants(v) for v in ("design_packing_density", "design_viscosity",
                                              "design_viscosity_error", "design_converged",
                                              "indistinguishable"))
        rows = np.array([powder_stats] * m + [design_stats] * len(design), dtype=bool)
        rho_mean, rho_se, eta, err = (np.full(rows.size, np.nan) for _ in range(4))
        conv = np.zeros((rows.size, n_seeds), bool)
        wall_time = 0.0
        if rows.any():
            packs = _pack_powders(scene, powders, relax, settings, p["n_particles"], n_seeds,
                                  executor=executor, progress=progress, extra=design,
                                  needed=rows)
            conv = packs["converged"].astype(bool)
            wall_time = float(np.nansum(packs["wall_time"]))
            use_all = np.ones_like(conv)
            if powder_stats:
                use_all[:m] = _check_unconverged(conv[:m], labels, p["unconverged"],
                                                 "powder-design", packs["verdicts"][:m * n_seeds])
            # a design point none of whose packings converged is left out (NaN), not raised
            if p["unconverged"] != "include":
                use_all[m:] = conv[m:]
            rho_mean[rows], rho_se[rows] = _seed_stats(packs["packing_density"][rows],
                                                       use_all[rows])
            phi = np.array([float(p["target_phi"])])
            e, s, _ = _viscosity_of(scene.models["viscosity"][0], phi, rho_mean[rows],
                                    rho_se[rows])
            eta[rows], err[rows] = e[:, 0], s[:, 0]
        reg = get_registry()

        def fraction_outside(name, params):
            d = reg.load("distribution", name, **params)
            return 1.0 - d.fraction_within(lo, hi, size="diameter")

        outside = np.full(rows.size, np.nan)
        for i, (_, dist) in enumerate(list(powders) + list(design)):
            if wants("fraction_outside" if i < m else "design_fraction_outside"):
                outside[i] = fraction_outside(*dist)
        diam = np.linspace(0.0, 1.5 * hi, p["size_points"])
        sizes = np.array([0.5 * np.asarray(reg.load("distribution", n, **pr).pdf(0.5 * diam),
                                           float) for _, (n, pr) in powders]) \
            if wants("size_density") else None
        shape = (len(ratios), len(fractions))
        full = {key: np.full(shape, np.nan) for key in
                ("rho", "eta", "err", "outside", "conv")}
        j = 0
        for q, ok in enumerate(fits):
            if ok:
                a, b = divmod(q, len(fractions))
                full["rho"][a, b] = rho_mean[m + j]
                full["eta"][a, b] = eta[m + j]
                full["err"][a, b] = err[m + j]
                full["outside"][a, b] = outside[m + j]
                full["conv"][a, b] = conv[m + j].mean()
                j += 1
        best = np.nanargmin(full["eta"]) if np.isfinite(full["eta"]).any() else None
        if best is not None:
            a, b = np.unravel_index(best, shape)
            noise = float(full["err"][a, b])
            indist = (full["eta"] - full["eta"][a, b] <= 2.0 * np.nan_to_num(noise)) \
                .astype(np.int8)
            best_attrs = {"best_size_ratio": ratios[a], "best_large_fraction": fractions[b],
                          "best_viscosity": float(full["eta"][a, b]), "design_noise": noise}
        else:
            indist = np.zeros(shape, np.int8)
            best_attrs = {}
        data: dict[str, Any] = {}

        def put(name, dims, value):
            if scene.wants(name):
                data[name] = (dims, value, self.output(name).attrs())

        put("fraction_outside", ("distribution",), outside[:m])
        put("mean_packing_density", ("distribution",), rho_mean[:m])
        put("packing_density_standard_error", ("distribution",), rho_se[:m])
        put("relative_viscosity", ("distribution",), eta[:m])
        put("relative_viscosity_error", ("distribution",), err[:m])
        put("size_density", ("distribution", "diameter"), sizes)
        gd = ("size_ratio", "large_fraction")
        put("design_packing_density", gd, full["rho"])
        put("design_viscosity", gd, full["eta"])
        put("design_viscosity_error", gd, full["err"])
        put("design_fraction_outside", gd, full["outside"])
        put("design_converged", gd, full["conv"])
        put("indistinguishable", gd, indist)
        put("wall_time", (), wall_time)
        coords = {
            "distribution": ("distribution", labels, {"long_name": "powder"}),
            "diameter": ("diameter", diam, {"units": "m", "long_name": "particle diameter"}),
            "size_ratio": ("size_ratio", np.asarray(ratios), {
                "units": "1", "long_name": "diameter ratio large/small"}),
            "large_fraction": ("large_fraction", np.asarray(fractions), {
                "units": "1", "long_name": "number fraction of the large powder"}),
        }
        used = {d for v in data.values() for d in v[0]}
        coords = {kk: v for kk, v in coords.items() if kk in used}
        ds = xr.Dataset(data, coords=coords)
        ds.attrs.update({"window": [lo, hi], "target_phi": float(p["target_phi"]),
                         "small_diameter": d_small, "n_particles": int(p["n_particles"]),
                         "viscosity": scene.models["viscosity"][0].label(),
                         "unconverged": p["unconverged"], **best_attrs,
                         **_model_attrs(scene)})
        return ds
